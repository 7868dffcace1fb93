// A costmap-style planning grid and A* on it: the guidance stage's global
// planner (guidance.hpp).
//
// Why not the Lazy Theta* of grid.hpp: that search answers "how long is the
// shortest path" for the path ratio, so its paths touch the inflated
// obstacles. A path for a robot to follow should keep to the middle of a
// passage; costmap planners (ROS navfn, global_planner) get that from a cost
// that falls off with the distance to obstacles, which this grid adds. Both
// grids rasterise the same static shapes (OccupancyGrid::Build).
//
// Model
//   Cells of side resolution_m over [origin, origin + (width, height) * res].
//   An OBSTACLE cell is one that touches an obstacle (static raster) or where
//   the sensor saw hits (the observed layer, guidance.hpp). Every obstacle
//   cell stamps its neighbourhood, by centre-to-centre distance d:
//     d <= robot_radius_m                 LETHAL: the robot's centre cannot be here
//     d <= robot_radius_m + margin_m      cost 253 (inscribed band: passable, avoided)
//     d <  cost_radius_m                  cost 253 (cost_radius - d) / (cost_radius - radius - margin)
//   The cost of a cell is the sum of its stamps, capped at 253 when read, so
//   a passage between two obstacles costs most at its edges and least in its
//   middle. Stamps are counted, so an observed cell can be removed again
//   exactly (a person who walked away).
//   A* (8-connected, no corner cutting through lethal cells) minimises
//     sum over steps of  length * (1 + cost_weight * cost / 253)
//   with the octile distance times heuristic_weight as heuristic (1 =
//   optimal for this cost; larger = faster, at most that factor longer).
//   Lethal cells are impassable, except the goal cell and cells within
//   escape_m of the start (a robot squeezed against a wall must be able to
//   leave); those cost as an inscribed cell times ten.
//
// Memory: 4 + 4 + 1 bytes per cell for the layer and 16 per cell for the
// search, allocated once per grid; Plan() does not allocate once its
// buffers have grown to the grid (Reserve()).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "flctune/sim/scenario.hpp"

namespace flctune::sim {

struct PlannerOptions {
  double resolution_m = 0.10;    // cell side [m]; [0.02, 0.5]
  double robot_radius_m = 0.178; // lethal radius [m]; [0, 2] (the robot's)
  double margin_m = 0.10;        // inscribed band beyond the radius [m]; [0, 2]
  double cost_radius_m = 0.60;   // the cost is 0 from here on [m]; > radius + margin, <= 3
  double cost_weight = 3.0;      // [0, 100]; 0: shortest path on the free cells
  double heuristic_weight = 1.0; // [1, 5]
  double escape_m = 0.30;        // lethal cells this near the start are passable [m]; [0, 2]
};

// "PlannerOptions::resolution_m = 0; must be in [0.02, 0.5]" or nullopt.
std::optional<std::string> Validate(const PlannerOptions& options);

// Obstacle stamps over a grid. One per map (shared, const) or per episode.
class CostLayer {
 public:
  CostLayer() = default;
  // Allocates width x height zero cells. Throws std::invalid_argument for
  // invalid options or sizes (more than 16 million cells).
  CostLayer(Vec2 origin, int width, int height, const PlannerOptions& options);

  // The static shapes of `scenario` over its extent (moving obstacles
  // ignored), as a map server would give them.
  static CostLayer FromScenario(const Scenario& scenario, const PlannerOptions& options);

  // Adds / removes one obstacle cell's stamps (no-op outside the grid).
  void AddObstacle(int ix, int iy);
  void RemoveObstacle(int ix, int iy);
  // Forgets every stamp.
  void Clear();

  int width() const { return width_; }
  int height() const { return height_; }
  double resolution_m() const { return options_.resolution_m; }
  Vec2 origin() const { return origin_; }
  const PlannerOptions& options() const { return options_; }
  bool Inside(int ix, int iy) const { return ix >= 0 && iy >= 0 && ix < width_ && iy < height_; }
  int CellX(double x_m) const;
  int CellY(double y_m) const;
  Vec2 CellCentre(int ix, int iy) const;
  std::size_t Index(int ix, int iy) const { return static_cast<std::size_t>(iy) * width_ + ix; }

  // Raw stamps of a cell (for combining layers): lethal count, cost sum.
  std::uint32_t lethal(std::size_t i) const { return lethal_[i]; }
  std::uint32_t cost(std::size_t i) const { return cost_[i]; }
  bool obstacle(std::size_t i) const { return obstacle_[i] != 0; }

 private:
  struct Stamp {
    int dx, dy;
    bool lethal;
    std::uint32_t cost;
  };
  void Apply(int ix, int iy, int sign);

  Vec2 origin_;
  int width_ = 0, height_ = 0;
  PlannerOptions options_;
  std::vector<Stamp> stencil_;
  std::vector<std::uint32_t> lethal_, cost_;
  std::vector<std::uint8_t> obstacle_;
};

// A cell as the planner sees it through one or two layers on the same grid
// (a static map plus the observed layer, or one layer alone).
inline bool LethalCell(const CostLayer& layer, const CostLayer* extra, std::size_t i) {
  return layer.lethal(i) + (extra ? extra->lethal(i) : 0u) > 0u;
}
// The cell's cost, capped at 253 (the inscribed band's).
inline std::uint32_t CellCost(const CostLayer& layer, const CostLayer* extra, std::size_t i) {
  const std::uint32_t c = layer.cost(i) + (extra ? extra->cost(i) : 0u);
  return c < 253u ? c : 253u;
}

struct PlanResult {
  bool found = false;
  std::vector<Vec2> points;  // start (exact), cell centres, goal (exact)
  double length_m = 0.0;     // Euclidean length of `points`
  std::int64_t expanded = 0; // search effort
};

// A* over one or two layers on the same grid (`extra` may be null: a static
// map plus the observed layer, or the observed layer alone).
class Planner {
 public:
  // Sizes the search buffers for `layer`'s grid.
  void Reserve(const CostLayer& layer);
  // Plans from `start` to `goal` (world metres). Not found when either lies
  // outside the grid or every route is lethal.
  PlanResult Plan(const CostLayer& layer, const CostLayer* extra, Vec2 start, Vec2 goal);
  // As Plan, writing into `out` (reuses its capacity: no allocation).
  void PlanInto(const CostLayer& layer, const CostLayer* extra, Vec2 start, Vec2 goal, PlanResult* out);

 private:
  std::vector<float> g_;
  std::vector<std::int32_t> parent_;
  std::vector<std::uint32_t> seen_;    // search generation that reached the cell
  std::vector<std::uint32_t> closed_;  // search generation that expanded it
  std::vector<std::pair<float, std::int32_t>> heap_;
  std::vector<std::int32_t> cells_;
  std::uint32_t generation_ = 0;
};

}  // namespace flctune::sim
