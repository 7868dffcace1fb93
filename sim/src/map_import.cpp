// ROS map_server importer (map_import.hpp).
#include "flctune/sim/map_import.hpp"

#include <png.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "flctune/base/error.hpp"

namespace flctune::sim {
namespace {

std::string ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ParseError(path, 0, "cannot open file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string Trim(const std::string& s) {
  const std::size_t b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return "";
  const std::size_t e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

bool ParseDouble(const std::string& text, double* out) {
  const std::string t = Trim(text);
  if (t.empty()) return false;
  char* end = nullptr;
  *out = std::strtod(t.c_str(), &end);
  return end != t.c_str() && *end == '\0' && std::isfinite(*out);
}

// PGM header reader: whitespace-separated tokens with '#' comments.
class PgmHeader {
 public:
  PgmHeader(const std::string& b, const std::string& f) : bytes_(b), file_(f) {}
  std::string Token() {
    for (;;) {
      while (pos_ < bytes_.size() && std::isspace(static_cast<unsigned char>(bytes_[pos_]))) {
        if (bytes_[pos_] == '\n') ++line_;
        ++pos_;
      }
      if (pos_ < bytes_.size() && bytes_[pos_] == '#') {
        while (pos_ < bytes_.size() && bytes_[pos_] != '\n') ++pos_;
        continue;
      }
      break;
    }
    const std::size_t b = pos_;
    while (pos_ < bytes_.size() && !std::isspace(static_cast<unsigned char>(bytes_[pos_])) && bytes_[pos_] != '#') ++pos_;
    return bytes_.substr(b, pos_ - b);
  }
  long Integer(const char* what, long lo, long hi) {
    const int at = line_;
    const std::string t = Token();
    if (t.empty()) throw ParseError(file_, line_, std::string("PGM: missing ") + what + " (file ends in the header)");
    if (t.size() > 9 || !std::all_of(t.begin(), t.end(), ::isdigit)) {
      throw ParseError(file_, line_, std::string("PGM: ") + what + " '" + t + "' is not a non-negative integer");
    }
    const long v = std::stol(t);
    if (v < lo || v > hi) {
      throw ParseError(file_, line_ > at ? line_ : at,
                       std::string("PGM: ") + what + " = " + t + "; must be in [" + std::to_string(lo) + ", " +
                           std::to_string(hi) + "]");
    }
    return v;
  }
  std::size_t pos_ = 0;
  int line_ = 1;

 private:
  const std::string& bytes_;
  const std::string& file_;
};

}  // namespace

GrayImage ParsePgm(const std::string& bytes, const std::string& file, std::int64_t max_pixels) {
  PgmHeader h(bytes, file);
  const std::string magic = h.Token();
  if (magic != "P5" && magic != "P2") {
    throw ParseError(file, 1, "not a PGM image: magic number '" + magic.substr(0, 8) + "', expected P5 or P2");
  }
  const long width = h.Integer("width", 1, 1'000'000);
  const long height = h.Integer("height", 1, 1'000'000);
  const long maxval = h.Integer("maxval", 1, 65535);
  if (width * height > max_pixels) {
    throw ParseError(file, h.line_,
                     "PGM: " + std::to_string(width) + " x " + std::to_string(height) + " pixels exceed the limit of " +
                         std::to_string(max_pixels));
  }
  GrayImage img;
  img.width = static_cast<int>(width);
  img.height = static_cast<int>(height);
  const std::size_t n = static_cast<std::size_t>(width) * height;
  img.value.resize(n);
  auto scale = [maxval](long v) { return static_cast<std::uint8_t>(maxval == 255 ? v : (v * 255 + maxval / 2) / maxval); };
  if (magic == "P5") {
    // Exactly one whitespace byte separates maxval from the raster.
    if (h.pos_ >= bytes.size()) throw ParseError(file, h.line_, "PGM: no pixel data after the header");
    std::size_t p = h.pos_ + 1;
    const int line = h.line_ + (bytes[h.pos_] == '\n' ? 1 : 0);
    const std::size_t bpp = maxval > 255 ? 2 : 1;
    const std::size_t need = n * bpp, have = bytes.size() > p ? bytes.size() - p : 0;
    if (have < need) {
      throw ParseError(file, line,
                       "PGM: pixel data truncated: " + std::to_string(width) + " x " + std::to_string(height) +
                           " pixels need " + std::to_string(need) + " bytes, found " + std::to_string(have));
    }
    for (std::size_t i = 0; i < n; ++i, p += bpp) {
      long v = static_cast<unsigned char>(bytes[p]);
      if (bpp == 2) v = (v << 8) | static_cast<unsigned char>(bytes[p + 1]);
      if (v > maxval) {
        throw ParseError(file, line, "PGM: pixel " + std::to_string(i) + " = " + std::to_string(v) +
                                         " exceeds maxval " + std::to_string(maxval));
      }
      img.value[i] = scale(v);
    }
  } else {
    for (std::size_t i = 0; i < n; ++i) {
      const std::string t = h.Token();
      if (t.empty()) {
        throw ParseError(file, h.line_,
                         "PGM: pixel data truncated: expected " + std::to_string(n) + " values, found " +
                             std::to_string(i));
      }
      if (t.size() > 6 || !std::all_of(t.begin(), t.end(), ::isdigit)) {
        throw ParseError(file, h.line_, "PGM: pixel value '" + t.substr(0, 12) + "' is not a non-negative integer");
      }
      const long v = std::stol(t);
      if (v > maxval) {
        throw ParseError(file, h.line_, "PGM: pixel value " + t + " exceeds maxval " + std::to_string(maxval));
      }
      img.value[i] = scale(v);
    }
  }
  return img;
}

GrayImage ReadPgm(const std::string& path, std::int64_t max_pixels) {
  return ParsePgm(ReadBytes(path), path, max_pixels);
}

namespace {

// A chunk type for a message: bytes outside printable ASCII as '?'.
std::string Printable(std::string s) {
  for (char& c : s) {
    if (c < 0x20 || c > 0x7e) c = '?';
  }
  return s;
}

// The PNG file without its iCCP, zTXt and iTXt chunks. Their contents (an
// ICC profile, compressed text) mean nothing to a map, and libpng inflates
// them in full while reading the header, before the pixel limit can be
// checked. Also refused here: a chunk longer than the rest of the file, for
// which libpng allocates (and clears) the declared length before it finds
// the file cut short: fuzz_png's 65-byte file declared a 1.7 GB zTXt chunk
// and took 23 s and 1.7 GB. Everything else is kept as it is (with its
// CRC) for libpng to decode and check.
std::string WithoutCompressedAncillaryChunks(const std::string& png, const std::string& path) {
  if (png.size() < 8) return png;  // libpng says what is wrong
  std::string kept = png.substr(0, 8);  // the signature
  std::size_t at = 8;
  while (at + 8 <= png.size()) {
    const auto byte = [&](std::size_t k) { return static_cast<std::uint32_t>(static_cast<unsigned char>(png[k])); };
    const std::uint32_t length = byte(at) << 24 | byte(at + 1) << 16 | byte(at + 2) << 8 | byte(at + 3);
    const std::string type = png.substr(at + 4, 4);
    if (static_cast<std::uint64_t>(length) + 12 > png.size() - at) {
      throw ParseError(path, 0,
                       "PNG: chunk '" + Printable(type) + "' at byte " + std::to_string(at) + " declares " +
                           std::to_string(length) + " bytes of data, more than the " +
                           std::to_string(png.size() - at - std::min<std::size_t>(12, png.size() - at)) +
                           " left in the file (cut short?)");
    }
    const std::size_t size = 12 + static_cast<std::size_t>(length);
    if (type != "iCCP" && type != "zTXt" && type != "iTXt") kept.append(png, at, size);
    at += size;
  }
  kept.append(png, at, std::string::npos);
  return kept;
}

}  // namespace

GrayImage ReadPng(const std::string& path, std::int64_t max_pixels) {
  const std::string bytes = WithoutCompressedAncillaryChunks(ReadBytes(path), path);
  png_image image;
  std::memset(&image, 0, sizeof image);
  image.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_memory(&image, bytes.data(), bytes.size())) {
    throw ParseError(path, 0, std::string("PNG: ") + image.message);
  }
  if (static_cast<std::int64_t>(image.width) * image.height > max_pixels) {
    png_image_free(&image);
    throw ParseError(path, 0,
                     "PNG: " + std::to_string(image.width) + " x " + std::to_string(image.height) +
                         " pixels exceed the limit of " + std::to_string(max_pixels));
  }
  image.format = PNG_FORMAT_GA;
  std::vector<std::uint8_t> ga(PNG_IMAGE_SIZE(image));
  if (!png_image_finish_read(&image, nullptr, ga.data(), 0, nullptr)) {
    const std::string message = image.message;
    png_image_free(&image);
    throw ParseError(path, 0, "PNG: " + message);
  }
  GrayImage img;
  img.width = static_cast<int>(image.width);
  img.height = static_cast<int>(image.height);
  const std::size_t n = static_cast<std::size_t>(img.width) * img.height;
  img.value.resize(n);
  img.alpha.resize(n);
  bool any_transparent = false;
  for (std::size_t i = 0; i < n; ++i) {
    img.value[i] = ga[2 * i];
    img.alpha[i] = ga[2 * i + 1];
    any_transparent = any_transparent || img.alpha[i] != 255;
  }
  if (!any_transparent) img.alpha.clear();
  return img;
}

MapMetadata ParseMapYaml(const std::string& text, const std::string& file) {
  // yaml-cpp reads every YAML form map_server reads (block or flow
  // sequences, quoted or plain scalars, comments, documents); the keys are
  // then checked here. Lines are 1-based (yaml-cpp's marks are 0-based).
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw ParseError(file, e.mark.line + 1, "YAML: " + e.msg);
  }
  int last_line = 1;
  for (std::size_t i = 0; i < text.size(); ++i) last_line += text[i] == '\n' && i + 1 < text.size();
  if (!root.IsMap()) {
    throw ParseError(file, root.IsDefined() && !root.IsNull() ? root.Mark().line + 1 : 1,
                     "expected a map of keys (image, resolution, origin, ...)");
  }
  auto line_of = [](const YAML::Node& n) { return n.Mark().line + 1; };
  auto scalar = [&](const YAML::Node& n, const std::string& key) {
    if (!n.IsScalar()) throw ParseError(file, line_of(n), key + ": expected a single value");
    return Trim(n.Scalar());
  };
  auto number = [&](const YAML::Node& n, const std::string& key) {
    const std::string v = scalar(n, key);
    double d;
    if (!ParseDouble(v, &d)) throw ParseError(file, line_of(n), key + ": '" + v + "' is not a number");
    return d;
  };
  MapMetadata meta;
  bool have_image = false, have_resolution = false;
  std::vector<std::string> seen;
  for (const auto& kv : root) {
    const int line = line_of(kv.first);
    if (!kv.first.IsScalar()) throw ParseError(file, line, "expected a key such as 'image'");
    const std::string key = kv.first.Scalar();
    const YAML::Node& value = kv.second;
    if (std::find(seen.begin(), seen.end(), key) != seen.end()) throw ParseError(file, line, "duplicate key '" + key + "'");
    seen.push_back(key);
    const int value_line = value.IsNull() ? line : line_of(value);
    if (key == "image") {
      const std::string path = value.IsNull() ? std::string() : scalar(value, key);
      if (path.empty()) throw ParseError(file, value_line, "image: empty path");
      const std::filesystem::path p(path);
      meta.image_path = p.is_absolute() ? path : (std::filesystem::path(file).parent_path() / p).string();
      have_image = true;
    } else if (key == "resolution") {
      meta.resolution_m = number(value, key);
      if (!(meta.resolution_m > 0.0)) {
        throw ParseError(file, value_line, "resolution = " + value.Scalar() + "; must be > 0 (m/cell)");
      }
      have_resolution = true;
    } else if (key == "origin") {
      if (!value.IsSequence()) {
        throw ParseError(file, value_line,
                         "origin: expected [x, y, yaw], found '" + (value.IsScalar() ? value.Scalar() : std::string()) + "'");
      }
      std::vector<double> v;
      for (const YAML::Node& item : value) v.push_back(number(item, "origin"));
      if (v.size() != 3) {
        throw ParseError(file, value_line, "origin: expected 3 numbers [x, y, yaw], found " + std::to_string(v.size()));
      }
      meta.origin = {v[0], v[1], v[2]};
    } else if (key == "negate") {
      const std::string v = scalar(value, key);
      if (v == "0" || v == "false") meta.negate = false;
      else if (v == "1" || v == "true") meta.negate = true;
      else throw ParseError(file, value_line, "negate: '" + v + "'; expected 0 or 1");
    } else if (key == "occupied_thresh" || key == "free_thresh") {
      const double d = number(value, key);
      if (!(d >= 0.0 && d <= 1.0)) throw ParseError(file, value_line, key + " = " + value.Scalar() + "; must be in [0, 1]");
      (key == "free_thresh" ? meta.free_thresh : meta.occupied_thresh) = d;
    } else if (key == "mode") {
      const std::string v = scalar(value, key);
      if (v != "trinary") throw ParseError(file, value_line, "mode: '" + v + "'; only 'trinary' is supported");
    } else {
      throw ParseError(file, line,
                       "unknown key '" + key +
                           "' (expected image, resolution, origin, negate, occupied_thresh, free_thresh, mode)");
    }
  }
  if (!have_image) throw ParseError(file, last_line, "missing key 'image'");
  if (!have_resolution) throw ParseError(file, last_line, "missing key 'resolution'");
  if (!(meta.free_thresh < meta.occupied_thresh)) {
    throw ParseError(file, last_line,
                     "free_thresh = " + std::to_string(meta.free_thresh) + " must be below occupied_thresh = " +
                         std::to_string(meta.occupied_thresh));
  }
  return meta;
}

MapCells ClassifyCells(const GrayImage& image, const MapMetadata& meta, const MapImportOptions& options) {
  MapCells cells;
  cells.width = image.width;
  cells.height = image.height;
  cells.occupied.resize(image.value.size());
  for (std::size_t i = 0; i < image.value.size(); ++i) {
    const double v = image.value[i];
    const double p = meta.negate ? v / 255.0 : (255.0 - v) / 255.0;
    const bool unknown_alpha = !image.alpha.empty() && image.alpha[i] != 255;
    bool occ;
    if (unknown_alpha) occ = options.unknown_is_occupied;
    else if (p > meta.occupied_thresh) occ = true;
    else if (p < meta.free_thresh) occ = false;
    else occ = options.unknown_is_occupied;
    cells.occupied[i] = occ ? 1 : 0;
  }
  return cells;
}

std::vector<CellRect> MergeCells(const MapCells& cells) {
  const int w = cells.width, h = cells.height;
  std::vector<std::uint8_t> used(cells.occupied.size(), 0);
  auto avail = [&](int c, int r) {
    const std::size_t i = static_cast<std::size_t>(r) * w + c;
    return cells.occupied[i] && !used[i];
  };
  std::vector<CellRect> out;
  for (int r = 0; r < h; ++r) {
    for (int c = 0; c < w; ++c) {
      if (!avail(c, r)) continue;
      int cols = 1;
      while (c + cols < w && avail(c + cols, r)) ++cols;
      int rows = 1;
      for (; r + rows < h; ++rows) {
        bool full = true;
        for (int k = 0; k < cols && full; ++k) full = avail(c + k, r + rows);
        if (!full) break;
      }
      for (int rr = r; rr < r + rows; ++rr) {
        std::fill_n(used.begin() + static_cast<std::ptrdiff_t>(rr) * w + c, cols, std::uint8_t{1});
      }
      out.push_back({c, r, cols, rows});
    }
  }
  return out;
}

ImportedMap ImportMap(const std::string& yaml_path, const MapImportOptions& options) {
  if (options.max_pixels < 1) throw std::invalid_argument("MapImportOptions::max_pixels must be >= 1");
  ImportedMap out;
  out.meta = ParseMapYaml(ReadBytes(yaml_path), yaml_path);
  std::string ext = std::filesystem::path(out.meta.image_path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
  GrayImage img;
  if (ext == ".pgm") {
    img = ReadPgm(out.meta.image_path, options.max_pixels);
  } else if (ext == ".png") {
    img = ReadPng(out.meta.image_path, options.max_pixels);
  } else {
    throw ParseError(yaml_path, 0, "image '" + out.meta.image_path + "': unsupported format (expected .pgm or .png)");
  }
  out.width = img.width;
  out.height = img.height;
  const MapCells cells = ClassifyCells(img, out.meta, options);
  const double res = out.meta.resolution_m;
  const Pose2 org = out.meta.origin;
  const double c = std::cos(org.yaw_rad), s = std::sin(org.yaw_rad);
  auto to_world = [&](double lx, double ly) {
    return Vec2{org.x_m + c * lx - s * ly, org.y_m + s * lx + c * ly};
  };
  for (const CellRect& r : MergeCells(cells)) {
    Obstacle o;
    o.shape = Obstacle::Shape::kBox;
    o.half_width_m = 0.5 * r.cols * res;
    o.half_height_m = 0.5 * r.rows * res;
    const double lx = (r.col + 0.5 * r.cols) * res;
    const double ly = (img.height - r.row - 0.5 * r.rows) * res;
    const Vec2 wc = to_world(lx, ly);
    o.pose = {wc.x_m, wc.y_m, org.yaw_rad};
    out.obstacles.push_back(o);
  }
  const double inf = std::numeric_limits<double>::infinity();
  out.min_corner = {inf, inf};
  out.max_corner = {-inf, -inf};
  for (int k = 0; k < 4; ++k) {
    const Vec2 p = to_world((k & 1) ? img.width * res : 0.0, (k & 2) ? img.height * res : 0.0);
    out.min_corner = {std::min(out.min_corner.x_m, p.x_m), std::min(out.min_corner.y_m, p.y_m)};
    out.max_corner = {std::max(out.max_corner.x_m, p.x_m), std::max(out.max_corner.y_m, p.y_m)};
  }
  return out;
}

}  // namespace flctune::sim
