#include "flctune/optimizers/checkpoint.hpp"

#include "flctune/base/atomic_file.hpp"
#include "flctune/base/json_error_line.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace flctune::opt {

std::string EncodeDouble(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%a", v);
  return buffer;
}

double DecodeDouble(const std::string& text, const std::string& what) {
  if (text.empty()) throw std::invalid_argument(what + ": empty number");
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  // ERANGE for subnormals is fine (the value is exact); only reject junk.
  if (end != text.c_str() + text.size()) throw std::invalid_argument(what + ": '" + text + "' is not a number");
  return v;
}

nlohmann::json EncodeDoubles(const std::vector<double>& v) {
  nlohmann::json j = nlohmann::json::array();
  for (double x : v) j.push_back(EncodeDouble(x));
  return j;
}

std::vector<double> DecodeDoubles(const nlohmann::json& j, const std::string& what) {
  if (!j.is_array()) throw std::invalid_argument(what + ": expected an array of hex-float strings");
  std::vector<double> v;
  v.reserve(j.size());
  for (std::size_t i = 0; i < j.size(); ++i) {
    const std::string item = what + "[" + std::to_string(i) + "]";
    if (j[i].is_string()) {
      v.push_back(DecodeDouble(j[i].get<std::string>(), item));
    } else if (j[i].is_number()) {
      v.push_back(j[i].get<double>());  // hand-written files; exact when written with 17 digits
    } else {
      throw std::invalid_argument(item + ": expected a number or hex-float string");
    }
  }
  return v;
}

nlohmann::json EncodeMatrix(const std::vector<std::vector<double>>& m) {
  nlohmann::json j = nlohmann::json::array();
  for (const auto& row : m) j.push_back(EncodeDoubles(row));
  return j;
}

std::vector<std::vector<double>> DecodeMatrix(const nlohmann::json& j, const std::string& what) {
  if (!j.is_array()) throw std::invalid_argument(what + ": expected an array of arrays");
  std::vector<std::vector<double>> m;
  m.reserve(j.size());
  for (std::size_t i = 0; i < j.size(); ++i) m.push_back(DecodeDoubles(j[i], what + "[" + std::to_string(i) + "]"));
  return m;
}

std::uint64_t Fnv1a64(const char* data, std::size_t size, std::uint64_t state) {
  for (std::size_t i = 0; i < size; ++i) {
    state ^= static_cast<unsigned char>(data[i]);
    state *= 1099511628211ull;
  }
  return state;
}

std::string FormatFnv1a64(std::uint64_t hash) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "fnv1a64:%016llx", static_cast<unsigned long long>(hash));
  return buffer;
}

std::string CheckpointChecksum(const nlohmann::json& j) {
  // FNV-1a over the compact dump, which is canonical (keys sorted, numbers
  // printed to round trip), so parse(file).dump() reproduces what was hashed.
  nlohmann::json body = j;
  if (body.is_object()) body.erase("checksum");
  const std::string text = body.dump();
  return FormatFnv1a64(Fnv1a64(text.data(), text.size()));
}

void WriteCheckpointAtomic(const std::string& path, const nlohmann::json& j) {
  nlohmann::json stamped = j;
  stamped["checksum"] = CheckpointChecksum(j);
  WriteFileAtomic(path, stamped.dump(1) + "\n");
}

nlohmann::json ParseCheckpoint(const std::string& text, const std::string& path, bool verify_checksum) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    // A parse error, or out_of_range for a number too large ("1e400"):
    // the usual "file:line: message", at the line where the parser stopped.
    const int line = JsonErrorLine(text);
    // nlohmann quotes everything read since the last token ("last read: ..."),
    // which for a cut string is most of the file: keep the explanation only.
    std::string what = e.what();
    const std::size_t last_read = what.find("; last read: ");
    if (last_read != std::string::npos) what.resize(last_read);
    throw std::runtime_error(path + ":" + std::to_string(line) + ": invalid JSON: " + what);
  }
  if (!j.is_object()) throw std::runtime_error(path + ": not a checkpoint (expected a JSON object)");
  if (verify_checksum) {
    const auto it = j.find("checksum");
    if (it == j.end() || !it->is_string()) {
      throw std::runtime_error(path + ": no checksum (not written by flctune, or cut short)");
    }
    if (it->get<std::string>() != CheckpointChecksum(j)) {
      throw std::runtime_error(path + ": checksum mismatch (the file was changed or damaged after it was written)");
    }
  }
  j.erase("checksum");
  return j;
}

nlohmann::json ReadCheckpoint(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open checkpoint");
  std::ostringstream os;
  os << in.rdbuf();
  return ParseCheckpoint(os.str(), path);
}

}  // namespace flctune::opt
