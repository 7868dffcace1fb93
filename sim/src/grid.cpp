// Occupancy grid and Theta* shortest path (grid.hpp).
#include "flctune/sim/grid.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <queue>
#include <sstream>
#include <stdexcept>

namespace flctune::sim {
namespace {

double Hypot(double x, double y) { return std::sqrt(x * x + y * y); }

// Axis-aligned bounds of an obstacle's static shape, grown by `margin`.
void ShapeBounds(const Obstacle& o, double margin, double* x0, double* y0, double* x1, double* y1) {
  switch (o.shape) {
    case Obstacle::Shape::kCircle:
      *x0 = o.pose.x_m - o.radius_m - margin;
      *x1 = o.pose.x_m + o.radius_m + margin;
      *y0 = o.pose.y_m - o.radius_m - margin;
      *y1 = o.pose.y_m + o.radius_m + margin;
      return;
    case Obstacle::Shape::kBox: {
      const double c = std::abs(std::cos(o.pose.yaw_rad)), s = std::abs(std::sin(o.pose.yaw_rad));
      const double ex = c * o.half_width_m + s * o.half_height_m;
      const double ey = s * o.half_width_m + c * o.half_height_m;
      *x0 = o.pose.x_m - ex - margin;
      *x1 = o.pose.x_m + ex + margin;
      *y0 = o.pose.y_m - ey - margin;
      *y1 = o.pose.y_m + ey + margin;
      return;
    }
    case Obstacle::Shape::kSegment:
      *x0 = std::min(o.a.x_m, o.b.x_m) - margin;
      *x1 = std::max(o.a.x_m, o.b.x_m) + margin;
      *y0 = std::min(o.a.y_m, o.b.y_m) - margin;
      *y1 = std::max(o.a.y_m, o.b.y_m) + margin;
      return;
  }
}

}  // namespace

std::optional<std::string> Validate(const GridOptions& o) {
  std::ostringstream m;
  if (!(o.resolution_m > 0.0 && o.resolution_m <= 1.0)) {
    m << "GridOptions::resolution_m = " << o.resolution_m << "; must be in (0, 1]";
  } else if (!(o.robot_radius_m >= 0.0 && o.robot_radius_m <= 5.0)) {
    m << "GridOptions::robot_radius_m = " << o.robot_radius_m << "; must be in [0, 5]";
  } else if (o.max_cells < 1) {
    m << "GridOptions::max_cells = " << o.max_cells << "; must be >= 1";
  } else {
    return std::nullopt;
  }
  return m.str();
}

double DistanceToObstacle(const Obstacle& o, Vec2 p) {
  switch (o.shape) {
    case Obstacle::Shape::kCircle:
      return Hypot(p.x_m - o.pose.x_m, p.y_m - o.pose.y_m) - o.radius_m;
    case Obstacle::Shape::kBox: {
      const double c = std::cos(o.pose.yaw_rad), s = std::sin(o.pose.yaw_rad);
      const double dx = p.x_m - o.pose.x_m, dy = p.y_m - o.pose.y_m;
      const double lx = std::abs(c * dx + s * dy) - o.half_width_m;
      const double ly = std::abs(-s * dx + c * dy) - o.half_height_m;
      if (lx <= 0.0 && ly <= 0.0) return std::max(lx, ly);
      return Hypot(std::max(lx, 0.0), std::max(ly, 0.0));
    }
    case Obstacle::Shape::kSegment: {
      const double ux = o.b.x_m - o.a.x_m, uy = o.b.y_m - o.a.y_m;
      const double len2 = ux * ux + uy * uy;
      double t = len2 > 0.0 ? ((p.x_m - o.a.x_m) * ux + (p.y_m - o.a.y_m) * uy) / len2 : 0.0;
      t = std::clamp(t, 0.0, 1.0);
      return Hypot(p.x_m - (o.a.x_m + t * ux), p.y_m - (o.a.y_m + t * uy));
    }
  }
  return std::numeric_limits<double>::infinity();
}

double StaticClearance(const std::vector<Obstacle>& obstacles, Vec2 p) {
  double best = std::numeric_limits<double>::infinity();
  for (const Obstacle& o : obstacles) {
    if (!o.moving()) best = std::min(best, DistanceToObstacle(o, p));
  }
  return best;
}

OccupancyGrid OccupancyGrid::Build(const Scenario& sc, const GridOptions& options) {
  if (auto error = Validate(options)) throw std::invalid_argument(*error);
  const double w = sc.max_corner.x_m - sc.min_corner.x_m;
  const double h = sc.max_corner.y_m - sc.min_corner.y_m;
  if (!std::isfinite(w) || !std::isfinite(h) || !(w > 0.0) || !(h > 0.0)) {
    std::ostringstream m;
    m << "scenario '" << sc.name << "': extent [" << sc.min_corner.x_m << ", " << sc.max_corner.x_m << "] x ["
      << sc.min_corner.y_m << ", " << sc.max_corner.y_m << "] is empty or not finite";
    throw std::invalid_argument(m.str());
  }
  const double nx = std::ceil(w / options.resolution_m), ny = std::ceil(h / options.resolution_m);
  if (nx * ny > static_cast<double>(options.max_cells)) {
    std::ostringstream m;
    m << "scenario '" << sc.name << "': occupancy grid of " << nx << " x " << ny << " cells at "
      << options.resolution_m << " m exceeds GridOptions::max_cells = " << options.max_cells
      << " (extent " << w << " x " << h << " m); use a coarser resolution";
    throw std::invalid_argument(m.str());
  }
  OccupancyGrid g;
  g.width_ = static_cast<int>(nx);
  g.height_ = static_cast<int>(ny);
  g.resolution_m_ = options.resolution_m;
  g.origin_ = sc.min_corner;
  g.cells_.assign(static_cast<std::size_t>(g.width_) * g.height_, 0);
  const double r = options.robot_radius_m;
  for (const Obstacle& o : sc.obstacles) {
    if (o.moving()) continue;
    double x0 = 0, y0 = 0, x1 = 0, y1 = 0;
    ShapeBounds(o, r, &x0, &y0, &x1, &y1);
    const int ix0 = std::max(0, g.CellX(x0)), ix1 = std::min(g.width_ - 1, g.CellX(x1));
    const int iy0 = std::max(0, g.CellY(y0)), iy1 = std::min(g.height_ - 1, g.CellY(y1));
    for (int iy = iy0; iy <= iy1; ++iy) {
      for (int ix = ix0; ix <= ix1; ++ix) {
        std::uint8_t& cell = g.cells_[static_cast<std::size_t>(iy) * g.width_ + ix];
        if (!cell && DistanceToObstacle(o, g.CellCentre(ix, iy)) < r) cell = 1;
      }
    }
  }
  return g;
}

namespace {
// floor(f) clamped to [-1, n], so the int conversion is defined; NaN gives
// -1, outside the grid. (std::clamp passes NaN through, and converting NaN
// to int is undefined behaviour: clang's UBSan caught it in the sanitize
// suite, sim.ShortestPath with a NaN goal.)
int ClampedCell(double f, int n) {
  const double cell = std::floor(f);
  if (!(cell >= -1.0)) return -1;
  if (cell > n) return n;
  return static_cast<int>(cell);
}
}  // namespace

int OccupancyGrid::CellX(double x_m) const { return ClampedCell((x_m - origin_.x_m) / resolution_m_, width_); }
int OccupancyGrid::CellY(double y_m) const { return ClampedCell((y_m - origin_.y_m) / resolution_m_, height_); }
Vec2 OccupancyGrid::CellCentre(int ix, int iy) const {
  return {origin_.x_m + (ix + 0.5) * resolution_m_, origin_.y_m + (iy + 0.5) * resolution_m_};
}
std::int64_t OccupancyGrid::BlockedCount() const {
  return std::count(cells_.begin(), cells_.end(), std::uint8_t{1});
}

bool OccupancyGrid::LineOfSight(Vec2 a, Vec2 b) const {
  // Amanatides-Woo traversal in cell units.
  const double ax = (a.x_m - origin_.x_m) / resolution_m_, ay = (a.y_m - origin_.y_m) / resolution_m_;
  const double bx = (b.x_m - origin_.x_m) / resolution_m_, by = (b.y_m - origin_.y_m) / resolution_m_;
  int ix = static_cast<int>(std::floor(ax)), iy = static_cast<int>(std::floor(ay));
  const int ex = static_cast<int>(std::floor(bx)), ey = static_cast<int>(std::floor(by));
  if (Blocked(ix, iy) || Blocked(ex, ey)) return false;
  const double dx = bx - ax, dy = by - ay;
  const int sx = dx > 0 ? 1 : (dx < 0 ? -1 : 0), sy = dy > 0 ? 1 : (dy < 0 ? -1 : 0);
  const double inf = std::numeric_limits<double>::infinity();
  const double tdx = sx != 0 ? std::abs(1.0 / dx) : inf, tdy = sy != 0 ? std::abs(1.0 / dy) : inf;
  double tmx = sx > 0 ? (ix + 1 - ax) * tdx : (sx < 0 ? (ax - ix) * tdx : inf);
  double tmy = sy > 0 ? (iy + 1 - ay) * tdy : (sy < 0 ? (ay - iy) * tdy : inf);
  // The number of steps is bounded by the cell distance; guard anyway.
  const long max_steps = std::labs(ex - ix) + std::labs(ey - iy) + 2;
  for (long step = 0; step < max_steps && (ix != ex || iy != ey); ++step) {
    constexpr double kEps = 1e-12;
    if (std::abs(tmx - tmy) < kEps) {
      // Through a corner: the disc would graze both side cells.
      if (Blocked(ix + sx, iy) || Blocked(ix, iy + sy)) return false;
      ix += sx;
      iy += sy;
      tmx += tdx;
      tmy += tdy;
    } else if (tmx < tmy) {
      ix += sx;
      tmx += tdx;
    } else {
      iy += sy;
      tmy += tdy;
    }
    if (Blocked(ix, iy)) return false;
  }
  return true;
}

const char* ToString(PathResult::Status status) {
  switch (status) {
    case PathResult::Status::kFound: return "found";
    case PathResult::Status::kStartBlocked: return "start blocked";
    case PathResult::Status::kGoalBlocked: return "goal blocked";
    case PathResult::Status::kOutsideGrid: return "outside the world extent";
    case PathResult::Status::kUnreachable: return "goal unreachable";
  }
  return "?";
}

namespace {

std::string PointText(Vec2 p) {
  std::ostringstream m;
  m << "(" << p.x_m << ", " << p.y_m << ")";
  return m.str();
}

// Index and clearance of the static obstacle nearest to p.
std::string NearestText(const std::vector<Obstacle>& obstacles, Vec2 p) {
  int best = -1;
  double d = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < obstacles.size(); ++i) {
    if (obstacles[i].moving()) continue;
    const double di = DistanceToObstacle(obstacles[i], p);
    if (di < d) {
      d = di;
      best = static_cast<int>(i);
    }
  }
  std::ostringstream m;
  if (best >= 0) m << "obstacle #" << best << " is " << d << " m away";
  return m.str();
}

PathResult Unreachable(double robot_radius_m, Vec2 start, Vec2 goal) {
  PathResult out;
  out.status = PathResult::Status::kUnreachable;
  out.message = "no collision-free path for a robot of radius " + std::to_string(robot_radius_m) + " m from start " +
                PointText(start) + " to goal " + PointText(goal);
  return out;
}

// Why no search can start: an end outside the grid, or an end closer to an
// obstacle than the robot radius; nullopt when both ends are usable.
std::optional<PathResult> CheckEnds(const OccupancyGrid& grid, const std::vector<Obstacle>& obstacles,
                                    double robot_radius_m, Vec2 start, Vec2 goal) {
  const int sx = grid.CellX(start.x_m), sy = grid.CellY(start.y_m);
  const int gx = grid.CellX(goal.x_m), gy = grid.CellY(goal.y_m);
  const int w = grid.width(), h = grid.height();
  auto inside = [&](int x, int y) { return x >= 0 && y >= 0 && x < w && y < h; };
  PathResult out;
  if (!inside(sx, sy) || !inside(gx, gy) || !std::isfinite(start.x_m + start.y_m + goal.x_m + goal.y_m)) {
    out.status = PathResult::Status::kOutsideGrid;
    out.message = "start " + PointText(start) + " or goal " + PointText(goal) + " lies outside the world extent";
    return out;
  }
  if (StaticClearance(obstacles, start) < robot_radius_m) {
    out.status = PathResult::Status::kStartBlocked;
    out.message = "start " + PointText(start) + " is closer than the robot radius " + std::to_string(robot_radius_m) +
                  " m to an obstacle (" + NearestText(obstacles, start) + ")";
    return out;
  }
  if (StaticClearance(obstacles, goal) < robot_radius_m) {
    out.status = PathResult::Status::kGoalBlocked;
    out.message = "goal " + PointText(goal) + " is closer than the robot radius " + std::to_string(robot_radius_m) +
                  " m to an obstacle (" + NearestText(obstacles, goal) + ")";
    return out;
  }
  return std::nullopt;
}

// The eight moves of the search: four straight, then four diagonal.
constexpr int kDx[8] = {1, -1, 0, 0, 1, 1, -1, -1};
constexpr int kDy[8] = {0, 0, 1, -1, 1, -1, 1, -1};

// Connectivity, by a plain O(N) flood fill with the search's moves: an
// unreachable goal is then reported without running Theta* (whose
// line-of-sight checks make an exhaustive search much dearer).
bool FloodReaches(const OccupancyGrid& grid, int s_id, int g_id) {
  const int w = grid.width();
  std::vector<std::uint8_t> seen(static_cast<std::size_t>(w) * grid.height(), 0);
  std::vector<int> queue;
  queue.reserve(1024);
  queue.push_back(s_id);
  seen[s_id] = 1;
  bool reached = false;
  for (std::size_t head = 0; head < queue.size() && !reached; ++head) {
    const int c = queue[head], cx = c % w, cy = c / w;
    for (int k = 0; k < 8; ++k) {
      const int nx = cx + kDx[k], ny = cy + kDy[k];
      if (grid.Blocked(nx, ny)) continue;
      if (k >= 4 && (grid.Blocked(cx + kDx[k], cy) || grid.Blocked(cx, cy + kDy[k]))) continue;
      const int nid = ny * w + nx;
      if (seen[nid]) continue;
      seen[nid] = 1;
      if (nid == g_id) reached = true;
      queue.push_back(nid);
    }
  }
  return reached;
}

// Lazy Theta* (Nash, Koenig & Tovey, AAAI 2010): a neighbour is given its
// grandparent as parent optimistically; the line of sight is checked once,
// when the node is expanded, and on failure the best closed neighbour
// becomes its parent. One check per expansion instead of eight.
class LazyThetaStar {
 public:
  LazyThetaStar(const OccupancyGrid& grid, Vec2 start, Vec2 goal, int s_id, int g_id)
      : grid_(grid), w_(grid.width()), start_(start), goal_(goal), s_id_(s_id), g_id_(g_id) {
    const std::size_t n = static_cast<std::size_t>(w_) * grid.height();
    g_.assign(n, std::numeric_limits<double>::infinity());
    parent_.assign(n, -1);
    closed_.assign(n, 0);
  }

  // Runs the search; false when the goal got no parent.
  bool Run() {
    g_[s_id_] = 0.0;
    parent_[s_id_] = s_id_;
    open_.push({Dist(start_, goal_), s_id_});
    while (!open_.empty()) {
      const int s = open_.top().second;
      open_.pop();
      if (closed_[s]) continue;
      const Vec2 ps = Pos(s);
      if (s != s_id_ && parent_[s] != s && !grid_.LineOfSight(Pos(parent_[s]), ps)) Relink(s, ps);
      if (s == g_id_) break;
      closed_[s] = 1;
      Expand(s, ps);
    }
    return parent_[g_id_] >= 0;
  }

  double length_m() const { return g_[g_id_]; }

  // Start, turning points, goal.
  std::vector<Vec2> Waypoints() const {
    std::vector<Vec2> waypoints;
    for (int id = g_id_;; id = parent_[id]) {
      waypoints.push_back(Pos(id));
      if (id == s_id_) break;
    }
    std::reverse(waypoints.begin(), waypoints.end());
    return waypoints;
  }

 private:
  // Parents farther than kMaxParentCells are not offered: it bounds each
  // line-of-sight check (and so the whole search) at the price of a bend
  // point within half a cell of a straight line every ~6 m.
  static constexpr int kMaxParentCells = 128;

  Vec2 Pos(int id) const {
    if (id == s_id_) return start_;
    if (id == g_id_) return goal_;
    return grid_.CellCentre(id % w_, id / w_);
  }
  static double Dist(Vec2 a, Vec2 b) { return Hypot(a.x_m - b.x_m, a.y_m - b.y_m); }
  bool ValidMove(int cx, int cy, int k) const {
    if (grid_.Blocked(cx + kDx[k], cy + kDy[k])) return false;
    return k < 4 || !(grid_.Blocked(cx + kDx[k], cy) || grid_.Blocked(cx, cy + kDy[k]));
  }

  // The optimistic parent of `s` is not in sight: the best closed neighbour
  // becomes its parent.
  void Relink(int s, Vec2 ps) {
    const int cx = s % w_, cy = s / w_;
    double best = std::numeric_limits<double>::infinity();
    int best_parent = -1;
    for (int k = 0; k < 8; ++k) {
      if (!ValidMove(cx, cy, k)) continue;
      const int nid = (cy + kDy[k]) * w_ + (cx + kDx[k]);
      if (!closed_[nid]) continue;
      const double c = g_[nid] + Dist(Pos(nid), ps);
      if (c < best) {
        best = c;
        best_parent = nid;
      }
    }
    g_[s] = best;
    parent_[s] = best_parent;  // exists: s was reached from a closed neighbour
  }

  // Offers `s`'s parent (or `s` itself, when the parent is too far) to every
  // open neighbour.
  void Expand(int s, Vec2 ps) {
    const int cx = s % w_, cy = s / w_;
    const int par = parent_[s];
    const Vec2 pp = Pos(par);
    for (int k = 0; k < 8; ++k) {
      if (!ValidMove(cx, cy, k)) continue;
      const int nid = (cy + kDy[k]) * w_ + (cx + kDx[k]);
      if (closed_[nid]) continue;
      const Vec2 pn = Pos(nid);
      const bool near = std::abs(par % w_ - (cx + kDx[k])) <= kMaxParentCells &&
                        std::abs(par / w_ - (cy + kDy[k])) <= kMaxParentCells;
      const int cand_parent = near ? par : s;
      const double cand = near ? g_[par] + Dist(pp, pn) : g_[s] + Dist(ps, pn);
      if (cand < g_[nid]) {
        g_[nid] = cand;
        parent_[nid] = cand_parent;
        open_.push({cand + Dist(pn, goal_), nid});
      }
    }
  }

  using Entry = std::pair<double, int>;
  const OccupancyGrid& grid_;
  const int w_;
  const Vec2 start_, goal_;
  const int s_id_, g_id_;
  std::vector<double> g_;
  std::vector<int> parent_;
  std::vector<std::uint8_t> closed_;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> open_;
};

}  // namespace

PathResult ShortestPath(const OccupancyGrid& grid_in, const std::vector<Obstacle>& obstacles,
                        double robot_radius_m, Vec2 start, Vec2 goal) {
  if (std::optional<PathResult> refused = CheckEnds(grid_in, obstacles, robot_radius_m, start, goal)) return *refused;
  const int sx = grid_in.CellX(start.x_m), sy = grid_in.CellY(start.y_m);
  const int gx = grid_in.CellX(goal.x_m), gy = grid_in.CellY(goal.y_m);
  const int w = grid_in.width();
  // The exact points are clear; their cells may still be blocked at the centre
  // (discretisation). Free those two cells in a copy so the search can start.
  const OccupancyGrid* grid = &grid_in;
  OccupancyGrid patched;
  if (grid_in.Blocked(sx, sy) || grid_in.Blocked(gx, gy)) {
    patched = grid_in;
    patched.SetBlocked(sx, sy, false);
    patched.SetBlocked(gx, gy, false);
    grid = &patched;
  }
  PathResult out;
  const Vec2 d = {goal.x_m - start.x_m, goal.y_m - start.y_m};
  if ((sx == gx && sy == gy) || grid->LineOfSight(start, goal)) {
    out.status = PathResult::Status::kFound;
    out.length_m = Hypot(d.x_m, d.y_m);
    out.waypoints = {start, goal};
    return out;
  }
  const int s_id = sy * w + sx, g_id = gy * w + gx;
  if (!FloodReaches(*grid, s_id, g_id)) return Unreachable(robot_radius_m, start, goal);
  LazyThetaStar search(*grid, start, goal, s_id, g_id);
  if (!search.Run()) return Unreachable(robot_radius_m, start, goal);
  out.status = PathResult::Status::kFound;
  out.length_m = search.length_m();
  out.waypoints = search.Waypoints();
  return out;
}

PathResult ScenarioShortestPath(const Scenario& scenario, const GridOptions& options) {
  const OccupancyGrid grid = OccupancyGrid::Build(scenario, options);
  return ShortestPath(grid, scenario.obstacles, options.robot_radius_m, {scenario.start.x_m, scenario.start.y_m},
                      scenario.goal);
}

void ComputeShortestPath(Scenario& scenario, const GridOptions& options) {
  const PathResult r = ScenarioShortestPath(scenario, options);
  if (!r.found()) throw std::runtime_error("scenario '" + scenario.name + "': " + ToString(r.status) + ": " + r.message);
  scenario.shortest_path_m = r.length_m;
}

}  // namespace flctune::sim
