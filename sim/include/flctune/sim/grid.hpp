// Occupancy grid of a Scenario's static obstacles, inflated by the robot
// radius, and the shortest path from start to goal on it.
//
// Model
//   The grid covers [min_corner, max_corner] of the scenario with square cells
//   of side `resolution_m`. A cell is BLOCKED when its centre lies within
//   `robot_radius_m` of a static obstacle (exact point-to-shape distance for
//   boxes, circles and segments), i.e. the grid samples the configuration
//   space of a disc robot at the cell centres. Everything outside the extent
//   is blocked: the robot cannot leave the world's box.
//   Moving obstacles (Obstacle::moving()) are ignored: reachability and the
//   shortest path concern the static part of the world.
//
//   Shortest path: first an O(N) flood fill decides reachability; then Lazy
//   Theta* (Nash, Koenig & Tovey, AAAI 2010), i.e. A* on the 8-connected grid
//   (no corner cutting) where a node may take its grandparent as parent when
//   the straight segment between them crosses only free cells, the check
//   being made once per expanded node. Parents are offered only within 128
//   cells (6.4 m at 0.05 m), which bounds every check; the start-goal
//   straight line is always tried first, whatever its length. The path starts at
//   the exact start point and ends at the exact goal point; the points in
//   between are cell centres.
//
// What `shortest_path_m` measures (honestly)
//   The length of that any-angle path. With no obstacle in the way it is the
//   straight-line distance (exact up to floating point). Around obstacles it
//   can exceed the true continuous shortest path of the inflated disc by a
//   few percent (Theta* is not guaranteed optimal; paths bend at cell
//   centres), and the inflated obstacles are resolved to +-resolution/2.
//   Plain 8-connected A* would overestimate straight runs by up to 8.2 %
//   (at 22.5 deg); we do not use a correction factor.
//
// Bounded work: the grid refuses more than `max_cells` cells; the search
// visits every cell at most once (O(N log N), N <= max_cells), so it always
// terminates.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "flctune/sim/scenario.hpp"

namespace flctune::sim {

struct GridOptions {
  double resolution_m = 0.05;      // cell side; (0, 1]. Finer: more exact, quadratically more cells.
  double robot_radius_m = 0.178;   // inflation (Kobuki disc); [0, 5]
  std::int64_t max_cells = 4'000'000;  // refuse bigger grids (memory and time bound); >= 1
};

// "GridOptions::resolution_m = -1; must be in (0, 1]" or nullopt when valid.
std::optional<std::string> Validate(const GridOptions& options);

class OccupancyGrid {
 public:
  // Rasterises the static obstacles of `scenario` over its extent.
  // Throws std::invalid_argument for invalid options, an empty or non-finite
  // extent, or more than options.max_cells cells (the message gives the count).
  static OccupancyGrid Build(const Scenario& scenario, const GridOptions& options = {});

  int width() const { return width_; }    // cells along x
  int height() const { return height_; }  // cells along y
  double resolution_m() const { return resolution_m_; }
  Vec2 origin() const { return origin_; }  // world position of the lower-left corner of cell (0, 0)

  // Cell (ix, iy) is blocked; out-of-range cells count as blocked.
  bool Blocked(int ix, int iy) const {
    if (ix < 0 || iy < 0 || ix >= width_ || iy >= height_) return true;
    return cells_[static_cast<std::size_t>(iy) * width_ + ix] != 0;
  }
  // Marks one cell (no-op out of range).
  void SetBlocked(int ix, int iy, bool blocked) {
    if (ix < 0 || iy < 0 || ix >= width_ || iy >= height_) return;
    cells_[static_cast<std::size_t>(iy) * width_ + ix] = blocked ? 1 : 0;
  }
  // Cell containing a world point, clamped to [-1, width] ([-1, height]):
  // out of range for a point outside the grid; -1 for NaN.
  int CellX(double x_m) const;
  int CellY(double y_m) const;
  Vec2 CellCentre(int ix, int iy) const;
  std::int64_t BlockedCount() const;

  // True when every cell the segment a-b passes through is free (supercover
  // traversal, Amanatides & Woo 1987; corner crossings need both side cells free).
  bool LineOfSight(Vec2 a, Vec2 b) const;

 private:
  int width_ = 0, height_ = 0;
  double resolution_m_ = 0.05;
  Vec2 origin_;
  std::vector<std::uint8_t> cells_;  // row-major, 1 = blocked
};

// Exact clearance of a point to one obstacle's static shape (negative inside).
double DistanceToObstacle(const Obstacle& obstacle, Vec2 p);
// Minimum over the static obstacles; +infinity when there are none.
double StaticClearance(const std::vector<Obstacle>& obstacles, Vec2 p);

struct PathResult {
  enum class Status { kFound, kStartBlocked, kGoalBlocked, kOutsideGrid, kUnreachable };
  Status status = Status::kUnreachable;
  double length_m = -1.0;       // >= 0 when kFound
  std::vector<Vec2> waypoints;  // start, turning points (cell centres), goal; empty unless kFound
  std::string message;          // human-readable reason when not kFound
  bool found() const { return status == Status::kFound; }
};

const char* ToString(PathResult::Status status);

// Lazy Theta* from `start` to `goal` on `grid`. The start and goal cells are
// searched from/to even if their centres are blocked, as long as the exact
// points themselves are clear of obstacles by the robot radius (checked with
// `obstacles`: pass the scenario's obstacles). Never throws for blocked or
// unreachable points: the status says why.
PathResult ShortestPath(const OccupancyGrid& grid, const std::vector<Obstacle>& obstacles,
                        double robot_radius_m, Vec2 start, Vec2 goal);

// Builds the grid of `scenario` and runs ShortestPath from scenario.start to
// scenario.goal. Throws std::invalid_argument like OccupancyGrid::Build.
PathResult ScenarioShortestPath(const Scenario& scenario, const GridOptions& options = {});

// Sets scenario.shortest_path_m, or throws std::runtime_error
// "<scenario name>: goal unreachable: ..." when start or goal is blocked or
// the goal cannot be reached.
void ComputeShortestPath(Scenario& scenario, const GridOptions& options = {});

}  // namespace flctune::sim
