// The grid layout of StaticScene against its brute-force layout, bit for bit:
// ray casts, distances and region queries on random scenes of 10 to 10,000
// obstacles, adversarial grazing rays, moving obstacles on top, sharing.
#include "flctune/sim/static_scene.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <random>
#include <set>

#include "flctune/sim/episode.hpp"
#include "flctune/sim/geometry.hpp"

namespace flctune::sim {
namespace {

constexpr double kPi = 3.141592653589793;

StaticSceneOptions Brute() {
  StaticSceneOptions o;
  o.grid_min_obstacles = std::numeric_limits<std::size_t>::max();
  return o;
}
StaticSceneOptions Grid(double cell_m = 0.0) {
  StaticSceneOptions o;
  o.grid_min_obstacles = 1;
  o.cell_m = cell_m;
  return o;
}

// Bitwise equality (NaN never occurs; +inf == +inf).
bool Same(float a, float b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// n obstacles in a square of side sqrt(n) * 1.2 m: rotated boxes (some thin
// walls, some long), circles of radius 1 mm to 0.5 m, a few segments.
Scenario RandomScene(int n, std::uint32_t seed) {
  std::mt19937 rng(seed);
  const double side = std::sqrt(static_cast<double>(n)) * 1.2;
  std::uniform_real_distribution<double> pos(0.0, side), unit(0.0, 1.0);
  Scenario s;
  for (int i = 0; i < n; ++i) {
    Obstacle o;
    o.pose = {pos(rng), pos(rng), 0.0};
    const double kind = unit(rng);
    if (kind < 0.45) {
      o.shape = Obstacle::Shape::kBox;
      o.pose.yaw_rad = unit(rng) < 0.5 ? 0.0 : (unit(rng) - 0.5) * 2.0 * kPi;
      o.half_width_m = unit(rng) < 0.2 ? 0.025 : 0.05 + 0.5 * unit(rng);
      o.half_height_m = unit(rng) < 0.1 ? 3.0 * unit(rng) : 0.05 + 0.4 * unit(rng);
    } else if (kind < 0.97) {
      o.shape = Obstacle::Shape::kCircle;
      o.radius_m = unit(rng) < 0.2 ? 0.001 : 0.05 + 0.45 * unit(rng);
    } else {
      o.shape = Obstacle::Shape::kSegment;
      o.a = {o.pose.x_m, o.pose.y_m};
      o.b = {o.pose.x_m + 2.0 * (unit(rng) - 0.5), o.pose.y_m + 2.0 * (unit(rng) - 0.5)};
    }
    s.obstacles.push_back(o);
  }
  return s;
}

struct Ray {
  float ox, oy, dx, dy, max_t;
};

// Random rays from random origins (inside and outside the scene), plus rays
// aimed to graze circles and box corners, plus axis-parallel rays.
std::vector<Ray> Rays(const Scenario& s, int count, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  double lo = 1e9, hi = -1e9;
  for (const Obstacle& o : s.obstacles) {
    lo = std::min({lo, o.pose.x_m, o.pose.y_m});
    hi = std::max({hi, o.pose.x_m, o.pose.y_m});
  }
  const double pad = 3.0, span = hi - lo + 2.0 * pad;
  const float max_ts[] = {0.5f, 4.0f, 5.1f, 12.0f, 19.9f};
  std::vector<Ray> rays;
  for (int k = 0; k < count; ++k) {
    Ray r;
    r.ox = static_cast<float>(lo - pad + span * unit(rng));
    r.oy = static_cast<float>(lo - pad + span * unit(rng));
    double a = 2.0 * kPi * unit(rng);
    const int mode = k % 5;
    if (mode == 1 || mode == 2) {  // aim at a tangent point of a circle or a corner of a box
      const Obstacle& o = s.obstacles[rng() % s.obstacles.size()];
      double tx = o.pose.x_m, ty = o.pose.y_m;
      if (o.shape == Obstacle::Shape::kCircle) {
        const double n = 2.0 * kPi * unit(rng);
        tx += o.radius_m * std::cos(n);
        ty += o.radius_m * std::sin(n);
      } else if (o.shape == Obstacle::Shape::kBox) {
        const double c = std::cos(o.pose.yaw_rad), sn = std::sin(o.pose.yaw_rad);
        const double sx = (rng() & 1) ? 1.0 : -1.0, sy = (rng() & 1) ? 1.0 : -1.0;
        tx += c * sx * o.half_width_m - sn * sy * o.half_height_m;
        ty += sn * sx * o.half_width_m + c * sy * o.half_height_m;
      }
      const double dist = 0.3 + 6.0 * unit(rng);
      r.ox = static_cast<float>(tx - dist * std::cos(a));
      r.oy = static_cast<float>(ty - dist * std::sin(a));
    } else if (mode == 3) {
      a = 0.5 * kPi * static_cast<double>(rng() % 4);  // axis-parallel
    }
    r.dx = static_cast<float>(std::cos(a));
    r.dy = static_cast<float>(std::sin(a));
    if (mode == 3) {
      r.dx = std::round(r.dx);
      r.dy = std::round(r.dy);
    }
    r.max_t = max_ts[rng() % 5];
    rays.push_back(r);
  }
  return rays;
}

class GridVsBrute : public ::testing::TestWithParam<int> {};

TEST_P(GridVsBrute, CastsAndDistancesAreBitIdentical) {
  const int n = GetParam();
  const Scenario s = RandomScene(n, 1000u + static_cast<std::uint32_t>(n));
  const StaticScene brute(s, Brute());
  ASSERT_FALSE(brute.has_grid());
  const int rays = n >= 10000 ? 6000 : 20000;
  for (double cell : {0.0, 0.3, 1.7}) {
    const StaticScene grid(s, Grid(cell));
    ASSERT_TRUE(grid.has_grid());
    int hits = 0, mismatches = 0;
    for (const Ray& r : Rays(s, rays, 7u)) {
      const float a = brute.CastRay(r.ox, r.oy, r.dx, r.dy, r.max_t);
      const float b = grid.CastRay(r.ox, r.oy, r.dx, r.dy, r.max_t);
      // Only hits within max_t are promised; beyond it both must say "> max_t".
      const bool same = a <= r.max_t ? Same(a, b) : !(b <= r.max_t);
      if (!same && ++mismatches <= 5) {
        ADD_FAILURE() << "n=" << n << " cell=" << cell << " ray (" << r.ox << ", " << r.oy << ") dir (" << r.dx
                      << ", " << r.dy << ") max " << r.max_t << ": brute " << a << ", grid " << b;
      }
      hits += a <= r.max_t;
    }
    EXPECT_EQ(mismatches, 0);
    EXPECT_GT(hits, rays / 10) << "the rays should hit something often";
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> p(-5.0f, static_cast<float>(std::sqrt(n) * 1.2 + 5.0));
    for (int k = 0; k < 5000; ++k) {
      const float x = p(rng), y = p(rng);
      const float a = brute.Distance(x, y), b = grid.Distance(x, y);
      ASSERT_TRUE(Same(a, b)) << "n=" << n << " cell=" << cell << " Distance(" << x << ", " << y << "): brute " << a
                              << ", grid " << b;
    }
    EXPECT_TRUE(Same(brute.Distance(-1000.0f, 500.0f), grid.Distance(-1000.0f, 500.0f)));
  }
}

INSTANTIATE_TEST_SUITE_P(Sizes, GridVsBrute, ::testing::Values(10, 100, 1000, 10000));

TEST(StaticScene, LongRaysFallBackToBruteForce) {
  const Scenario s = RandomScene(400, 5);
  const StaticScene brute(s, Brute()), grid(s, Grid());
  for (const Ray& r : Rays(s, 2000, 3)) {
    EXPECT_TRUE(Same(brute.CastRay(r.ox, r.oy, r.dx, r.dy, 100.0f), grid.CastRay(r.ox, r.oy, r.dx, r.dy, 100.0f)));
  }
}

TEST(StaticScene, QueryReturnsEveryObstacleWhoseBoxOverlaps) {
  const Scenario s = RandomScene(2000, 9);
  const StaticScene grid(s, Grid(0.8));
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> p(-2.0, 56.0), size(0.0, 3.0);
  for (int k = 0; k < 300; ++k) {
    const double x0 = p(rng), y0 = p(rng), x1 = x0 + size(rng), y1 = y0 + size(rng);
    std::vector<std::uint32_t> ids;
    grid.Query(x0, y0, x1, y1, &ids);
    const std::set<std::uint32_t> got(ids.begin(), ids.end());
    for (std::size_t id = 0; id < grid.obstacles().size(); ++id) {
      const Obstacle& o = grid.obstacles()[id];
      double ex = o.radius_m, ey = o.radius_m, cx = o.pose.x_m, cy = o.pose.y_m;
      if (o.shape == Obstacle::Shape::kBox) {
        const double c = std::fabs(std::cos(o.pose.yaw_rad)), sn = std::fabs(std::sin(o.pose.yaw_rad));
        ex = c * o.half_width_m + sn * o.half_height_m;
        ey = sn * o.half_width_m + c * o.half_height_m;
      } else if (o.shape == Obstacle::Shape::kSegment) {
        cx = 0.5 * (o.a.x_m + o.b.x_m);
        cy = 0.5 * (o.a.y_m + o.b.y_m);
        ex = 0.5 * std::fabs(o.a.x_m - o.b.x_m);
        ey = 0.5 * std::fabs(o.a.y_m - o.b.y_m);
      }
      const bool overlaps = cx + ex >= x0 && cx - ex <= x1 && cy + ey >= y0 && cy - ey <= y1;
      if (overlaps) {
        ASSERT_EQ(got.count(static_cast<std::uint32_t>(id)), 1u) << "query " << k << " misses " << id;
      }
    }
  }
}

TEST(StaticScene, GridIsSmallAndSkippedForRooms) {
  const Scenario big = RandomScene(5000, 2);
  const StaticScene grid(big);  // default options: 5000 >= 128
  EXPECT_TRUE(grid.has_grid());
  EXPECT_LT(grid.memory_bytes(), 4u << 20) << grid.memory_bytes() << " bytes for 5000 obstacles";
  const StaticScene room(RandomScene(50, 2));
  EXPECT_FALSE(room.has_grid());
  StaticSceneOptions bad;
  bad.cell_m = -1.0;
  EXPECT_TRUE(Validate(bad).has_value());
  EXPECT_THROW(StaticScene(big, bad), std::invalid_argument);
}

// Moving obstacles stay brute force in RayScene, on top of a grid static part.
TEST(StaticScene, MovingObstaclesOverAGridAreExact) {
  Scenario s = RandomScene(1500, 21);
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> p(2.0, 44.0), speed(0.2, 1.0);
  for (int k = 0; k < 12; ++k) {
    Obstacle o;
    o.shape = k % 2 ? Obstacle::Shape::kCircle : Obstacle::Shape::kBox;
    o.radius_m = 0.3;
    o.half_width_m = 0.3;
    o.half_height_m = 0.2;
    o.pose.yaw_rad = 0.3 * k;
    o.waypoints = {{p(rng), p(rng)}, {p(rng), p(rng)}, {p(rng), p(rng)}};
    o.speed_mps = speed(rng);
    o.loop = k % 3 == 0;
    s.obstacles.push_back(o);
  }
  Scenario with_grid = s, brute = s;
  with_grid.static_scene = std::make_shared<const StaticScene>(s, Grid());
  brute.static_scene = std::make_shared<const StaticScene>(s, Brute());
  RayScene a(brute), b(with_grid);
  ASSERT_TRUE(b.static_scene()->has_grid());
  ASSERT_EQ(b.static_scene(), with_grid.static_scene) << "the matching shared scene is used, not rebuilt";
  ASSERT_EQ(a.obstacle_count(), s.obstacles.size());
  int moving_hits = 0;
  for (double t : {0.0, 3.3, 17.0, 101.5}) {
    a.SetTime(t);
    b.SetTime(t);
    for (const Ray& r : Rays(s, 3000, static_cast<std::uint32_t>(t * 10))) {
      const float x = a.CastRay(r.ox, r.oy, r.dx, r.dy, r.max_t), y = b.CastRay(r.ox, r.oy, r.dx, r.dy, r.max_t);
      ASSERT_TRUE(Same(x, y)) << "t=" << t << ": " << x << " vs " << y;
    }
    for (const Vec2& m : a.moving_positions()) {  // rays from just outside each mover, towards it
      const float ox = static_cast<float>(m.x_m - 1.0), oy = static_cast<float>(m.y_m);
      const float x = a.CastRay(ox, oy, 1.0f, 0.0f, 5.1f), y = b.CastRay(ox, oy, 1.0f, 0.0f, 5.1f);
      ASSERT_TRUE(Same(x, y));
      moving_hits += x <= 1.0f;
      ASSERT_TRUE(Same(a.Distance(ox, oy), b.Distance(ox, oy)));
    }
  }
  EXPECT_GT(moving_hits, 20) << "the movers should be hit (they are the nearest surface for these rays)";
}

TEST(StaticScene, SharedAcrossScenariosAndNeverStale) {
  std::vector<Scenario> set(3, RandomScene(600, 13));
  set[2].obstacles[5].pose.x_m += 0.5;  // a different map
  ShareStaticScenes(&set);
  ASSERT_NE(set[0].static_scene, nullptr);
  EXPECT_EQ(set[0].static_scene, set[1].static_scene);
  EXPECT_NE(set[0].static_scene, set[2].static_scene);
  // Editing the obstacles after sharing: the World's scene rebuilds, so rays see the edit.
  Scenario edited = set[0];
  edited.obstacles.clear();
  EXPECT_NE(StaticScene::Fingerprint(edited), edited.static_scene->fingerprint());
  const RayScene scene(edited);
  EXPECT_EQ(scene.obstacle_count(), 0u);
  EXPECT_EQ(scene.Distance(1.0f, 1.0f), std::numeric_limits<float>::infinity());
  // Small scenes are left alone.
  std::vector<Scenario> rooms(2, RandomScene(40, 1));
  ShareStaticScenes(&rooms);
  EXPECT_EQ(rooms[0].static_scene, nullptr);
}

// Episodes on a shared grid scene: the same results for 1, 2 and 3 threads,
// and the same as episodes whose worlds build the scene themselves.
TEST(StaticScene, BatchOnASharedMapIsIndependentOfThreads) {
  Scenario s;
  // A 30 x 30 m hall of pillars: 4 walls, 400 pillars on a lattice with gaps.
  auto wall = [&](double x, double y, double hw, double hh) {
    Obstacle o;
    o.shape = Obstacle::Shape::kBox;
    o.pose = {x, y, 0.0};
    o.half_width_m = hw;
    o.half_height_m = hh;
    s.obstacles.push_back(o);
  };
  wall(15, -0.1, 15.2, 0.1);
  wall(15, 30.1, 15.2, 0.1);
  wall(-0.1, 15, 0.1, 15.2);
  wall(30.1, 15, 0.1, 15.2);
  for (int i = 0; i < 20; ++i) {
    for (int j = 0; j < 20; ++j) {
      Obstacle o;
      o.shape = (i + j) % 2 ? Obstacle::Shape::kCircle : Obstacle::Shape::kBox;
      o.pose = {1.5 + 1.4 * i + 0.1 * (j % 3), 1.5 + 1.4 * j, 0.2 * j};
      o.radius_m = 0.15;
      o.half_width_m = 0.15;
      o.half_height_m = 0.1;
      s.obstacles.push_back(o);
    }
  }
  s.min_corner = {-1, -1};
  s.max_corner = {31, 31};
  s.timeout_s = 20.0;
  std::vector<Scenario> set;
  for (int k = 0; k < 8; ++k) {
    Scenario e = s;
    e.start = {0.8 + 0.7 * (k % 2), 0.8 + 3.5 * k, 0.1 * k};
    e.goal = {28.0, 29.0 - 3.0 * k};
    set.push_back(e);
  }
  const std::vector<Scenario> own = set;  // no shared scene: each World builds one
  ShareStaticScenes(&set);
  ASSERT_NE(set[0].static_scene, nullptr);
  ASSERT_TRUE(set[0].static_scene->has_grid());
  // A controller that steers towards the goal and veers away from the nearest reading.
  struct Veer : Controller {
    Command Act(const Observation& o) override {
      Command c;
      const double near = std::isnan(o.obstacle_distance_m) ? 9.0 : o.obstacle_distance_m;
      c.v_mps = near < 0.5 ? 0.1 : 0.45;
      const double side = (std::isnan(o.sector_left_m) ? 9.0 : o.sector_left_m) -
                          (std::isnan(o.sector_right_m) ? 9.0 : o.sector_right_m);
      c.w_radps = 1.2 * o.goal_heading_rad + (near < 1.0 ? (side > 0 ? 1.0 : -1.0) : 0.0);
      return c;
    }
    void Reset() override {}
  };
  const std::vector<ControllerFactory> factories{[] { return std::make_unique<Veer>(); }};
  BatchOptions b;
  b.noise_seed = 5;
  std::vector<std::vector<EpisodeResult>> runs;
  for (int threads : {1, 2, 3}) {
    b.threads = threads;
    runs.push_back(RunBatch(factories, set, RobotDef{}, SensorDef{}, b));
  }
  b.threads = 2;
  runs.push_back(RunBatch(factories, own, RobotDef{}, SensorDef{}, b));
  int collisions = 0;
  for (std::size_t k = 0; k < set.size(); ++k) {
    collisions += runs[0][k].outcome == Outcome::kCollision;
    for (std::size_t r = 1; r < runs.size(); ++r) {
      EXPECT_EQ(runs[0][k].outcome, runs[r][k].outcome) << k;
      EXPECT_EQ(runs[0][k].time_s, runs[r][k].time_s) << k;
      EXPECT_EQ(runs[0][k].path_length_m, runs[r][k].path_length_m) << k;
      EXPECT_EQ(runs[0][k].min_clearance_m, runs[r][k].min_clearance_m) << k;
      EXPECT_EQ(runs[0][k].final_pose.x_m, runs[r][k].final_pose.x_m) << k;
    }
  }
  EXPECT_GT(runs[0][0].control_steps, 30);
  std::printf("[          ] %d of %zu episodes end in a collision\n", collisions, set.size());
}

}  // namespace
}  // namespace flctune::sim
