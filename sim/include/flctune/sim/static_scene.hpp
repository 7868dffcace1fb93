// The static obstacles of a scenario, prepared once for ray casts, distances
// and region queries, and shared read-only by every episode and thread that
// runs on that scenario (or on any scenario with the same static obstacles).
//
// Model
//   StaticScene s(scenario);               // static obstacles only (moving ones stay in RayScene)
//   t = s.CastRay(o, unit d, max_t)        // exact first hit when it is <= max_t (see below)
//   d = s.Distance(p)                      // exact signed distance to the nearest static surface
//   s.Query(lo, hi, &ids)                  // static obstacles whose box may overlap [lo, hi]
//
// Two layouts, chosen by obstacle count (StaticSceneOptions::grid_min_obstacles):
//   - few obstacles: structure-of-arrays per shape, and every query is a
//     brute-force min over all of them (the pre-grid RayScene, vectorised);
//   - many obstacles (maps, BARN): in addition a uniform grid over their
//     axis-aligned bounding boxes, each inflated by kBinMargin_m. Each cell
//     holds its own copies of the boxes and circles that touch it (so a cell
//     is one contiguous SoA range) and the ids of every static obstacle that
//     touches it. A ray walks the cells it crosses (Amanatides-Woo DDA) and
//     stops once its best hit lies before the current cell's exit; a distance
//     query visits square rings of cells around the point until the nearest
//     unvisited cell is farther than the best distance. Segments (only
//     explicit [[scenario.obstacle]] walls; a handful) stay brute force.
//
// Exactness. Both layouts evaluate every visited obstacle with the same
// single-precision kernel (src/ray_kernels.hpp) and take the minimum, which
// does not depend on order or on duplicates. A grid cast therefore returns
// the brute-force float exactly if it visits the obstacle that attains the
// minimum. It does: the point o + t' d of any computed hit t' lies within
// ~1e-3 t' of that obstacle's exact surface (rounding of the discriminant of
// a grazing ray at a tiny circle is the worst case; boxes are within ~1e-5 m),
// so for t' <= kGridMaxRay_m it is inside the obstacle's inflated box, hence
// in a cell the DDA visits before stopping. Rays longer than kGridMaxRay_m
// (the sensors cast <= 5.1 m) use the brute-force path. A distance is a min
// of per-obstacle floats too, and an unvisited obstacle's float distance is
// at least the distance to its cell minus a 1e-3 m rounding allowance.
// Tests: tests/sim/static_scene_test.cpp compares both layouts bit for bit on
// random scenes of 10 to 10,000 obstacles.
//
// Memory: 24 B per box in the SoA arrays, 24 B per (box, cell) copy and 4 B
// per (obstacle, cell) id, plus a copy of each static Obstacle for Box2D
// fixtures (world.hpp): 1.58 MiB for the bench's 5,093-box office floor,
// once per map and process (memory_bytes()).
//
// Thread safety: immutable after construction; every const member may be
// called concurrently.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "flctune/sim/scenario.hpp"

namespace flctune::sim {

struct StaticSceneOptions {
  // Build the grid when the scene has at least this many static boxes and
  // circles; below it every query is brute force (faster for a room of 54).
  // >= 1; a huge value disables the grid.
  std::size_t grid_min_obstacles = 128;
  // Grid cell size [m]; 0 = automatic: sqrt(area / obstacles), clamped to
  // [0.25, 4] m (about one obstacle per cell). >= 0.
  double cell_m = 0.0;
};

// "StaticSceneOptions::cell_m = -1; must be >= 0" for the first bad field, or nullopt.
std::optional<std::string> Validate(const StaticSceneOptions& options);

// Structure-of-arrays storage of one shape kind (float, as the kernels use).
struct CircleArrays {
  std::vector<float> cx, cy, r;
  std::size_t size() const { return cx.size(); }
};
struct SegmentArrays {
  std::vector<float> ax, ay, ex, ey;  // start, end - start
  std::size_t size() const { return ax.size(); }
};
struct BoxArrays {
  std::vector<float> cx, cy, c, s, hw, hh;  // centre, cos/sin of yaw, half extents
  std::size_t size() const { return cx.size(); }
};

class StaticScene {
 public:
  // Inflation of each obstacle's bounding box when it is binned [m].
  static constexpr double kBinMargin_m = 0.05;
  // Longest ray answered through the grid [m]; longer ones are brute force.
  static constexpr float kGridMaxRay_m = 20.0f;

  // Copies the static obstacles of `scenario` (moving boxes and circles are
  // skipped; a segment is always static). Throws std::invalid_argument for a
  // negative or NaN size and for invalid options.
  explicit StaticScene(const Scenario& scenario, const StaticSceneOptions& options = {});

  // First hit over the static obstacles along the unit direction (dx, dy)
  // from (ox, oy): 0 when the origin is inside one. Exact (the brute-force
  // float) whenever that hit is <= max_t; otherwise some value > max_t or
  // +infinity.
  float CastRay(float ox, float oy, float dx, float dy, float max_t) const;
  // Signed distance to the nearest static surface (negative inside);
  // +infinity when there is none.
  float Distance(float px, float py) const;

  // Appends to `ids` every static obstacle (index into obstacles()) whose
  // bounding box inflated by kBinMargin_m may overlap [min, max]; an id can
  // appear more than once. Without a grid: every obstacle.
  void Query(double min_x, double min_y, double max_x, double max_y, std::vector<std::uint32_t>* ids) const;

  // The static obstacles, in scenario order (fixtures are built from these).
  const std::vector<Obstacle>& obstacles() const { return obstacles_; }
  bool has_grid() const { return nx_ > 0; }
  double cell_m() const { return cell_m_; }
  std::size_t cell_count() const { return static_cast<std::size_t>(nx_) * static_cast<std::size_t>(ny_); }
  std::size_t memory_bytes() const;  // heap bytes held (approximate)

  // Identifies the static obstacles of a scenario (shape, pose, sizes, in
  // order): scenarios with equal fingerprints can share one StaticScene.
  static std::uint64_t Fingerprint(const Scenario& scenario);
  std::uint64_t fingerprint() const { return fingerprint_; }

 private:
  float CastBrute(float ox, float oy, float dx, float dy) const;
  float CastGrid(float ox, float oy, float dx, float dy, float max_t) const;
  float DistanceBrute(float px, float py) const;
  float DistanceGrid(float px, float py) const;
  void Build(const std::vector<std::uint32_t>& box_ids, const std::vector<std::uint32_t>& circle_ids,
             double cell_m);

  std::vector<Obstacle> obstacles_;
  std::uint64_t fingerprint_ = 0;
  // Brute-force layout: every static obstacle.
  CircleArrays circles_;
  SegmentArrays segments_;
  BoxArrays boxes_;
  // Grid layout (nx_ = 0: none). Cell (i, j) covers
  // [x0_ + i h, x0_ + (i+1) h] x [y0_ + j h, y0_ + (j+1) h], index j * nx_ + i.
  int nx_ = 0, ny_ = 0;
  double x0_ = 0.0, y0_ = 0.0, cell_m_ = 0.0, inv_cell_ = 0.0;
  std::vector<std::uint32_t> box_begin_, circle_begin_, id_begin_;  // CSR offsets, cell_count() + 1
  BoxArrays cell_boxes_;
  CircleArrays cell_circles_;
  std::vector<std::uint32_t> cell_ids_;
};

// Gives every scenario with a grid-sized static scene a StaticScene shared
// with all scenarios of the same fingerprint (Scenario::static_scene), built
// once. LoadScenarioSet calls it; call it on hand-made sets before running
// many episodes on a large map. Scenarios below the grid threshold are left
// alone (each World builds its small scene itself).
void ShareStaticScenes(std::vector<Scenario>* scenarios, const StaticSceneOptions& options = {});

}  // namespace flctune::sim
