// Gazebo SDF world importer and BARN worlds (sdf_import.hpp).
#include "flctune/sim/sdf_import.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "flctune/base/error.hpp"
#include "xml.hpp"

namespace flctune::sim {
namespace {

using Mat3 = std::array<std::array<double, 3>, 3>;
using Vec3 = std::array<double, 3>;

struct Transform {
  Mat3 r{{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}};
  Vec3 t{0, 0, 0};
};

Vec3 Apply(const Mat3& r, const Vec3& v) {
  return {r[0][0] * v[0] + r[0][1] * v[1] + r[0][2] * v[2], r[1][0] * v[0] + r[1][1] * v[1] + r[1][2] * v[2],
          r[2][0] * v[0] + r[2][1] * v[1] + r[2][2] * v[2]};
}

Transform Compose(const Transform& a, const Transform& b) {
  Transform out;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      out.r[i][j] = a.r[i][0] * b.r[0][j] + a.r[i][1] * b.r[1][j] + a.r[i][2] * b.r[2][j];
    }
  }
  const Vec3 bt = Apply(a.r, b.t);
  out.t = {a.t[0] + bt[0], a.t[1] + bt[1], a.t[2] + bt[2]};
  return out;
}

// SDF: R = Rz(yaw) * Ry(pitch) * Rx(roll).
Transform FromPose(double x, double y, double z, double roll, double pitch, double yaw) {
  const double cr = std::cos(roll), sr = std::sin(roll), cp = std::cos(pitch), sp = std::sin(pitch);
  const double cy = std::cos(yaw), sy = std::sin(yaw);
  Transform t;
  t.r = {{{cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr},
          {sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr},
          {-sp, cp * sr, cp * cr}}};
  t.t = {x, y, z};
  return t;
}

std::vector<double> Numbers(const std::string& text, const std::string& file, int line, const std::string& what,
                            std::size_t expected) {
  std::istringstream in(text);
  std::vector<double> v;
  std::string token;
  while (in >> token) {
    char* end = nullptr;
    const double d = std::strtod(token.c_str(), &end);
    if (end == token.c_str() || *end != '\0') {
      throw ParseError(file, line, what + ": '" + token + "' is not a number");
    }
    if (!std::isfinite(d)) throw ParseError(file, line, what + ": value '" + token + "' is not finite");
    v.push_back(d);
  }
  if (v.size() != expected) {
    throw ParseError(file, line,
                     what + ": expected " + std::to_string(expected) + " numbers, found " + std::to_string(v.size()) +
                         " ('" + text + "')");
  }
  return v;
}

// The <pose> of `el` in the frame of its parent, named `parent_frame`
// ("world" for a world's model, the model for a link or nested model, the
// link for a collision). SDF 1.7+ attributes: degrees="true" takes the
// angles in degrees; relative_to may name that parent frame (the default);
// another frame, and rotation_format other than euler_rpy, are refused
// with file:line (frame graphs are not resolved).
Transform PoseOf(const xml::Element& el, const std::string& file, const std::string& parent_frame) {
  const xml::Element* pose = el.Child("pose");
  if (pose == nullptr) return {};
  const std::string what = "<pose> of <" + el.name + (el.Attribute("name") ? " '" + *el.Attribute("name") + "'" : "") + ">";
  bool degrees = false;
  if (const std::string* d = pose->Attribute("degrees")) {
    if (*d == "true" || *d == "1") degrees = true;
    else if (*d != "false" && *d != "0") throw ParseError(file, pose->line, what + ": degrees='" + *d + "'; expected true or false");
  }
  if (const std::string* f = pose->Attribute("rotation_format")) {
    if (*f != "euler_rpy") {
      throw ParseError(file, pose->line, what + ": rotation_format='" + *f + "' is not supported (only euler_rpy)");
    }
  }
  if (const std::string* r = pose->Attribute("relative_to")) {
    if (!r->empty() && *r != parent_frame && !(*r == "__model__" && el.name == "link")) {
      throw ParseError(file, pose->line,
                       what + ": relative_to='" + *r + "' is not supported: only the parent frame '" + parent_frame +
                           "' (the default) is");
    }
  }
  std::vector<double> p = Numbers(pose->text, file, pose->line, what, 6);
  if (degrees) {
    for (int i = 3; i < 6; ++i) p[static_cast<std::size_t>(i)] *= 3.14159265358979323846 / 180.0;
  }
  return FromPose(p[0], p[1], p[2], p[3], p[4], p[5]);
}

std::string NameOf(const xml::Element& el) {
  const std::string* n = el.Attribute("name");
  return n != nullptr ? *n : std::string("?");
}

// World poses of a saved <state>: model name -> (model pose, link name -> link pose).
struct StatePoses {
  bool has_model = false;
  Transform model;
  std::vector<std::pair<std::string, Transform>> links;
};

struct Context {
  const std::string& file;
  const SdfImportOptions& options;
  SdfWorld& world;
  std::vector<std::pair<std::string, StatePoses>> state;  // empty unless use_state_poses
  const StatePoses* Find(const std::string& model) const {
    for (const auto& kv : state) {
      if (kv.first == model) return &kv.second;
    }
    return nullptr;
  }
};

void Warn(Context& cx, int line, const std::string& message) {
  cx.world.warnings.push_back(ParseError::Format(cx.file, line, message));
}

double PositiveNumber(const xml::Element& parent, const char* child, const std::string& file) {
  const xml::Element* c = parent.Child(child);
  if (c == nullptr) {
    throw ParseError(file, parent.line, "<" + parent.name + "> has no <" + child + ">");
  }
  const double v = Numbers(c->text, file, c->line, std::string("<") + child + ">", 1)[0];
  if (!(v > 0.0)) {
    throw ParseError(file, c->line, std::string("<") + child + "> = " + c->text + "; must be > 0");
  }
  return v;
}

// Footprint of a box (half sizes hx, hy, hz) under transform t; returns false
// (with a warning) when it lies outside [0, ignore_above_m] in height.
void AddBoxFootprint(Context& cx, const Transform& t, double hx, double hy, double hz, int line,
                     const std::string& who) {
  double zmin = std::numeric_limits<double>::infinity(), zmax = -zmin;
  // Yaw of the footprint: the projected local x axis, or local y when x is vertical.
  double yaw = std::atan2(t.r[1][0], t.r[0][0]);
  if (std::hypot(t.r[0][0], t.r[1][0]) < 1e-6) yaw = std::atan2(t.r[1][1], t.r[0][1]) - 1.5707963267948966;
  const double c = std::cos(yaw), s = std::sin(yaw);
  double u0 = zmin, u1 = zmax, v0 = zmin, v1 = zmax;
  for (int k = 0; k < 8; ++k) {
    const Vec3 local{(k & 1) ? hx : -hx, (k & 2) ? hy : -hy, (k & 4) ? hz : -hz};
    const Vec3 w = Apply(t.r, local);
    zmin = std::min(zmin, t.t[2] + w[2]);
    zmax = std::max(zmax, t.t[2] + w[2]);
    const double u = c * w[0] + s * w[1], v = -s * w[0] + c * w[1];
    u0 = std::min(u0, u);
    u1 = std::max(u1, u);
    v0 = std::min(v0, v);
    v1 = std::max(v1, v);
  }
  if (zmin > cx.options.ignore_above_m) {
    std::ostringstream m;
    m << who << ": lowest point at " << zmin << " m is above ignore_above_m = " << cx.options.ignore_above_m
      << " m; skipped";
    Warn(cx, line, m.str());
    return;
  }
  if (zmax < 0.0) {
    Warn(cx, line, who + ": entirely below the ground; skipped");
    return;
  }
  Obstacle o;
  o.shape = Obstacle::Shape::kBox;
  const double cu = 0.5 * (u0 + u1), cv = 0.5 * (v0 + v1);
  o.pose = {t.t[0] + c * cu - s * cv, t.t[1] + s * cu + c * cv, yaw};
  o.half_width_m = 0.5 * (u1 - u0);
  o.half_height_m = 0.5 * (v1 - v0);
  cx.world.obstacles.push_back(o);
}

void AddGeometry(Context& cx, const xml::Element& geometry, const Transform& t, const std::string& who) {
  for (const xml::Element& g : geometry.children) {
    if (g.name == "box") {
      const xml::Element* size = g.Child("size");
      if (size == nullptr) throw ParseError(cx.file, g.line, who + ": <box> has no <size>");
      const std::vector<double> sz = Numbers(size->text, cx.file, size->line, "<box><size>", 3);
      for (double v : sz) {
        if (!(v > 0.0)) throw ParseError(cx.file, size->line, "<box><size> = '" + size->text + "'; every size must be > 0");
      }
      AddBoxFootprint(cx, t, 0.5 * sz[0], 0.5 * sz[1], 0.5 * sz[2], g.line, who);
    } else if (g.name == "cylinder" || g.name == "sphere") {
      const double r = PositiveNumber(g, "radius", cx.file);
      double half_length = r;
      if (g.name == "cylinder") {
        const xml::Element* len = g.Child("length");
        half_length = len != nullptr ? 0.5 * Numbers(len->text, cx.file, len->line, "<cylinder><length>", 1)[0] : 0.5;
        if (half_length < 0.0) throw ParseError(cx.file, len->line, "<cylinder><length> must be >= 0");
      }
      const double axis_z = g.name == "sphere" ? 1.0 : std::abs(t.r[2][2]);
      if (axis_z < std::cos(5.0 * 3.141592653589793 / 180.0)) {
        Warn(cx, g.line, who + ": tilted cylinder approximated by the box bounding it");
        AddBoxFootprint(cx, t, r, r, half_length, g.line, who);
        continue;
      }
      const double zmin = t.t[2] - half_length, zmax = t.t[2] + half_length;
      if (zmin > cx.options.ignore_above_m) {
        std::ostringstream m;
        m << who << ": lowest point at " << zmin << " m is above ignore_above_m = " << cx.options.ignore_above_m
          << " m; skipped";
        Warn(cx, g.line, m.str());
        continue;
      }
      if (zmax < 0.0) {
        Warn(cx, g.line, who + ": entirely below the ground; skipped");
        continue;
      }
      Obstacle o;
      o.shape = Obstacle::Shape::kCircle;
      o.pose = {t.t[0], t.t[1], 0.0};
      o.radius_m = r;
      cx.world.obstacles.push_back(o);
    } else if (g.name == "plane") {
      // The ground: nothing to collide with in 2-D.
    } else if (g.name == "mesh") {
      const xml::Element* uri = g.Child("uri");
      Warn(cx, g.line,
           who + ": <mesh> " + (uri != nullptr ? "'" + uri->text + "' " : std::string()) +
               "cannot be resolved (mesh geometry is not supported); skipped");
    } else {
      Warn(cx, g.line, who + ": <" + g.name + "> geometry is not supported; skipped");
    }
  }
}

void AddModel(Context& cx, const xml::Element& model, const Transform& parent, const std::string& parent_frame,
              int depth) {
  if (depth > 32) throw ParseError(cx.file, model.line, "models nested deeper than 32 levels");
  const std::string model_name = NameOf(model);
  const StatePoses* state = depth == 0 ? cx.Find(model_name) : nullptr;
  const Transform world_model =
      state != nullptr && state->has_model ? state->model : Compose(parent, PoseOf(model, cx.file, parent_frame));
  for (const xml::Element& child : model.children) {
    if (child.name == "model") {
      AddModel(cx, child, world_model, model_name, depth + 1);
    } else if (child.name == "include") {
      const xml::Element* uri = child.Child("uri");
      Warn(cx, child.line,
           "model '" + model_name + "': <include> " + (uri != nullptr ? "'" + uri->text + "' " : std::string()) +
               "cannot be resolved; skipped");
    } else if (child.name == "link") {
      Transform world_link = Compose(world_model, PoseOf(child, cx.file, model_name));
      if (state != nullptr) {
        for (const auto& kv : state->links) {
          if (kv.first == NameOf(child)) world_link = kv.second;
        }
      }
      for (const xml::Element* col : child.Children("collision")) {
        const std::string who = "model '" + model_name + "' link '" + NameOf(child) + "' collision '" + NameOf(*col) + "'";
        const xml::Element* geometry = col->Child("geometry");
        if (geometry == nullptr) throw ParseError(cx.file, col->line, who + ": <collision> has no <geometry>");
        AddGeometry(cx, *geometry, Compose(world_link, PoseOf(*col, cx.file, NameOf(child))), who);
      }
    }
  }
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ParseError(path, 0, "cannot open file");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw ParseError(path, 0, "read error");
  return ss.str();
}

void Bounds(const std::vector<Obstacle>& obstacles, Vec2* lo, Vec2* hi) {
  const double inf = std::numeric_limits<double>::infinity();
  *lo = {inf, inf};
  *hi = {-inf, -inf};
  for (const Obstacle& o : obstacles) {
    double ex = o.radius_m, ey = o.radius_m;
    if (o.shape == Obstacle::Shape::kBox) {
      const double c = std::abs(std::cos(o.pose.yaw_rad)), s = std::abs(std::sin(o.pose.yaw_rad));
      ex = c * o.half_width_m + s * o.half_height_m;
      ey = s * o.half_width_m + c * o.half_height_m;
    }
    lo->x_m = std::min(lo->x_m, o.pose.x_m - ex);
    lo->y_m = std::min(lo->y_m, o.pose.y_m - ey);
    hi->x_m = std::max(hi->x_m, o.pose.x_m + ex);
    hi->y_m = std::max(hi->y_m, o.pose.y_m + ey);
  }
  if (obstacles.empty()) *lo = *hi = {0.0, 0.0};
}

}  // namespace

std::optional<std::string> Validate(const SdfImportOptions& options) {
  if (!(options.ignore_above_m > 0.0) || !std::isfinite(options.ignore_above_m)) {
    return "SdfImportOptions::ignore_above_m = " + std::to_string(options.ignore_above_m) + "; must be finite and > 0";
  }
  return std::nullopt;
}

SdfWorld ParseSdfWorld(const std::string& text, const std::string& file, const SdfImportOptions& options) {
  if (auto error = Validate(options)) throw std::invalid_argument(*error);
  const xml::Element root = xml::Parse(text, file);
  const xml::Element* world_el = nullptr;
  if (root.name == "sdf" || root.name == "gazebo") {
    world_el = root.Child("world");
  } else if (root.name == "world") {
    world_el = &root;
  }
  if (world_el == nullptr) throw ParseError(file, root.line, "no <world> element (root is <" + root.name + ">)");
  SdfWorld world;
  world.world_name = NameOf(*world_el);
  Context cx{file, options, world, {}};
  if (options.use_state_poses) {
    for (const xml::Element* st : world_el->Children("state")) {
      for (const xml::Element* m : st->Children("model")) {
        StatePoses sp;
        sp.has_model = m->Child("pose") != nullptr;
        sp.model = PoseOf(*m, file, "world");
        for (const xml::Element* l : m->Children("link")) {
          if (l->Child("pose") != nullptr) sp.links.emplace_back(NameOf(*l), PoseOf(*l, file, "world"));
        }
        cx.state.emplace_back(NameOf(*m), std::move(sp));
      }
    }
  }
  for (const xml::Element& child : world_el->children) {
    if (child.name == "model") {
      AddModel(cx, child, Transform{}, "world", 0);
    } else if (child.name == "include") {
      const xml::Element* uri = child.Child("uri");
      Warn(cx, child.line,
           "<include> " + (uri != nullptr ? "'" + uri->text + "' " : std::string()) + "cannot be resolved; skipped");
    }
    // <state>, <light>, <physics>, ...: not geometry of the world at rest.
  }
  // Stacked collisions with one footprint (shelf boards, barrier layers)
  // would be the same 2-D obstacle several times: keep the first.
  std::vector<Obstacle> unique;
  for (const Obstacle& o : world.obstacles) {
    const bool dup = std::any_of(unique.begin(), unique.end(), [&](const Obstacle& u) {
      return u.shape == o.shape && u.pose.x_m == o.pose.x_m && u.pose.y_m == o.pose.y_m &&
             u.pose.yaw_rad == o.pose.yaw_rad && u.half_width_m == o.half_width_m &&
             u.half_height_m == o.half_height_m && u.radius_m == o.radius_m;
    });
    if (!dup) unique.push_back(o);
  }
  world.obstacles = std::move(unique);
  Bounds(world.obstacles, &world.min_corner, &world.max_corner);
  return world;
}

SdfWorld ImportSdfWorld(const std::string& path, const SdfImportOptions& options) {
  return ParseSdfWorld(ReadFile(path), path, options);
}

Scenario SdfScenario(const std::string& path, const Pose2& start, const Vec2& goal, double margin_m,
                     const SdfImportOptions& options) {
  SdfWorld w = ImportSdfWorld(path, options);
  Scenario sc;
  sc.name = "sdf/" + std::filesystem::path(path).stem().string();
  sc.source = path;
  sc.start = start;
  sc.goal = goal;
  sc.obstacles = std::move(w.obstacles);
  Vec2 lo = w.min_corner, hi = w.max_corner;
  if (sc.obstacles.empty()) lo = hi = {start.x_m, start.y_m};
  lo = {std::min({lo.x_m, start.x_m, goal.x_m}), std::min({lo.y_m, start.y_m, goal.y_m})};
  hi = {std::max({hi.x_m, start.x_m, goal.x_m}), std::max({hi.y_m, start.y_m, goal.y_m})};
  sc.min_corner = {lo.x_m - margin_m, lo.y_m - margin_m};
  sc.max_corner = {hi.x_m + margin_m, hi.y_m + margin_m};
  return sc;
}

Scenario BarnScenario(const std::string& world_path, const BarnProtocol& protocol) {
  SdfWorld w = ImportSdfWorld(world_path);
  Scenario sc;
  sc.name = "barn/" + std::filesystem::path(world_path).stem().string();
  sc.source = world_path;
  sc.start = protocol.start;
  sc.goal = protocol.goal;
  sc.goal_tolerance_m = protocol.goal_tolerance_m;
  sc.timeout_s = protocol.timeout_s;
  sc.min_corner = protocol.min_corner;
  sc.max_corner = protocol.max_corner;
  sc.obstacles = std::move(w.obstacles);
  return sc;
}

std::vector<std::string> BarnWorldFiles(const std::string& folder) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::directory_iterator it(folder, ec);
  if (ec) throw ParseError(folder, 0, "cannot read folder: " + ec.message());
  std::vector<std::pair<long, std::string>> found;
  for (const fs::directory_entry& e : it) {
    const std::string name = e.path().filename().string();
    if (name.size() < 13 || name.rfind("world_", 0) != 0 || name.substr(name.size() - 6) != ".world") continue;
    const std::string digits = name.substr(6, name.size() - 12);
    if (digits.empty() || digits.size() > 9 || !std::all_of(digits.begin(), digits.end(), ::isdigit)) continue;
    found.emplace_back(std::stol(digits), e.path().string());
  }
  if (found.empty()) throw ParseError(folder, 0, "no world_<N>.world file in this folder");
  std::sort(found.begin(), found.end());
  std::vector<std::string> out;
  for (auto& f : found) out.push_back(std::move(f.second));
  return out;
}

}  // namespace flctune::sim
