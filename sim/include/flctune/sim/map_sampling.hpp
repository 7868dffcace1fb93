// Start/goal sampling on an imported map: N reachable start/goal pairs.
//
// Model (pseudo-code)
//   once per map (MapSampler::MapSampler):
//     path grid      = OccupancyGrid of the map inflated by robot_radius_m
//                      (the grid every scenario's shortest_path_m uses)
//     clear grid     = the same, inflated by robot_radius_m + clearance_m
//     candidates     = cells whose centre is free in the clear grid and at
//                      least robot radius + clearance from the map's edge
//                      (beyond it the grid is blocked; an open map such as
//                      the playground has no wall there)
//     components     = 8-connected components of the path grid (no corner
//                      cutting: ShortestPath's moves); candidates grouped by them
//     no candidate   -> throw "no free space ..." (the map has no room for the robot)
//   scenario `index` (MapSampler::Sample), attempt = 0 .. max_attempts - 1:
//     rng   = Stream({seed, Purpose::kScenario, index, attempt, 4})
//     start = uniform point in a uniformly drawn candidate cell
//     goal  = uniform point in a uniformly drawn candidate cell of the
//             start's component
//     reject unless both points have exact clearance (StaticClearance,
//             grid.hpp, and the distance to the map's edge)
//             >= robot_radius_m + clearance_m,
//             |goal - start| > goal_tolerance_m and <= max_path_m,
//             ShortestPath(path grid) is found with length in [min_path_m, max_path_m]
//     start yaw = U(-pi, pi)
//     timeout_s = options.timeout_s if > 0, else max(60, 4 * path / 0.3)
//   after max_attempts rejections -> throw, naming the scenario, the number of
//   attempts and how many failed for each reason.
//
// Hence start and goal are uniform over the free space with the clearance
// (to the cell resolution), the goal conditioned on being in the start's
// connected component (every other goal would be unreachable).
//
// Determinism: scenario `index` draws only from its own streams, keyed by
// (seed, index, attempt), so it is identical whatever `count` is, whatever
// other scenarios were sampled and on any thread count: the first k
// scenarios of count = 10 are the scenarios of count = k. The key does not
// name the map: two maps sampled with the same seed use the same random
// numbers (e.g. the same start yaws), so give each map its own seed.
//
// Timeout when not given: max(60, 4 * path / 0.3 m/s). The hand-made FLC's
// successful episodes on 20 sampled playground pairs (seed 5) made good
// shortest_path_m / time_s = 0.17-0.48 m/s, median 0.34 m/s; 4 x path / 0.3
// gives the slowest of them 2.3 x its time, room for detours and for slowing
// in doorways, while a stuck robot does not run for ever. The 60 s floor is
// the room/corridor default, so short pairs are judged as rooms are.
//
// Bounded work: two grid builds and one O(N) labelling per map, then per
// attempt two clearance checks over the obstacles and at most one
// ShortestPath (each visits every cell at most once, grid.hpp).
#pragma once

#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "flctune/sim/grid.hpp"
#include "flctune/sim/map_import.hpp"
#include "flctune/sim/scenario.hpp"

namespace flctune::sim {

struct MapSamplingOptions {
  GridOptions grid;              // path grid: resolution and robot radius (the set's LoadOptions)
  std::uint64_t seed = 1;        // stream seed
  double clearance_m = 0.3;      // >= 0: clearance of start and goal beyond the robot radius (obstacles, map edge)
  double min_path_m = 3.0;       // >= 0: shortest path at least this long
  double max_path_m = std::numeric_limits<double>::infinity();  // >= min_path_m; default unlimited
  double goal_tolerance_m = 0.25;  // > 0; copied to every Scenario
  double timeout_s = 0.0;        // > 0: fixed; 0: max(60, 4 * shortest_path_m / 0.3) per scenario
  int max_attempts = 100;        // [1, 10000]: draws per scenario before giving up
  std::string name;              // name prefix; scenario names are "<name>:seed=S/<index>"
};

// "MapSamplingOptions::clearance_m = -1; must be >= 0" or nullopt when valid.
std::optional<std::string> Validate(const MapSamplingOptions& options);

// The timeout of a sampled scenario with the given shortest path when
// MapSamplingOptions::timeout_s is 0: max(60, 4 * path_m / 0.3).
double SampledTimeout(double path_m);

// Everything about one map that does not depend on the scenario index,
// built once and shared by all samples. A copyable value; Sample() is const
// and may be called from several threads.
class MapSampler {
 public:
  // `map` gives the obstacles and the extent; `source` is copied to
  // Scenario::source. Throws std::invalid_argument for invalid options or a
  // grid larger than options.grid.max_cells, and std::runtime_error
  // "no free space ..." when no cell has the robot radius + clearance free.
  MapSampler(const ImportedMap& map, std::string source, const MapSamplingOptions& options);

  // Scenario `index`, with shortest_path_m set. Throws std::runtime_error
  // "<name>: no start/goal pair after N attempts (...)" when every attempt
  // is rejected.
  Scenario Sample(std::uint64_t index) const;

  std::int64_t candidate_cells() const { return static_cast<std::int64_t>(candidates_.size()); }
  const OccupancyGrid& path_grid() const { return path_grid_; }

  // Distance of p to the map's edge (the grid is blocked beyond it), and the
  // smaller of that and StaticClearance(obstacles, p).
  double EdgeClearance(Vec2 p) const;
  double Clearance(Vec2 p) const;

 private:
  MapSamplingOptions options_;
  Scenario base_;                    // obstacles, extent, source; start/goal unset
  OccupancyGrid path_grid_;
  std::vector<int> candidates_;       // cell ids (iy * width + ix), grouped by component
  std::vector<int> candidate_group_;  // group (component with candidates) of candidates_[k]
  std::vector<std::int64_t> group_begin_, group_end_;  // per group: its range in candidates_
};

// Scenarios first .. first + count - 1 of one sampler (count >= 1).
std::vector<Scenario> SampleMapScenarios(const ImportedMap& map, const std::string& source,
                                         const MapSamplingOptions& options, std::uint64_t first, std::uint64_t count);

}  // namespace flctune::sim
