// The Box2D world: closed-form arcs through the physics step, bumpers,
// moving obstacles, ids.
#include "flctune/sim/world.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace flctune::sim {
namespace {

constexpr double kPi = 3.141592653589793;
constexpr double kH = 1.0 / 60.0;

RobotDef Snappy() {  // no acceleration limit to speak of: the command is reached in one step
  RobotDef d;
  d.max_accel_mps2 = 1e6;
  d.max_alpha_radps2 = 1e6;
  return d;
}

TEST(World, ConstantTwistDrivesTheClosedFormCircle) {
  World world(Scenario{});
  const RobotId id = world.CreateRobot(Snappy(), {1.0, -2.0, 0.3});
  world.SetCommand(id, {0.5, 1.0});  // radius 0.5 m; wheels 0.385 / 0.615 m/s
  const double cx = 1.0 - 0.5 * std::sin(0.3), cy = -2.0 + 0.5 * std::cos(0.3);
  for (int i = 1; i <= 400; ++i) {  // > one full turn (6.28 s = 377 steps)
    world.Step(kH);
    const Pose2 p = world.GetPose(id);
    ASSERT_NEAR(std::hypot(p.x_m - cx, p.y_m - cy), 0.5, 1e-9) << i;
    ASSERT_NEAR(p.yaw_rad, 0.3 + i * kH, 1e-9);
  }
  EXPECT_NEAR(world.time_s(), 400 * kH, 1e-12);
  EXPECT_FALSE(world.HasContact(id));
}

TEST(World, StraightLineWithAccelerationRamp) {
  World world(Scenario{});
  const RobotId id = world.CreateRobot(RobotDef{}, {0.0, 0.0, kPi / 2});
  world.SetCommand(id, {0.6, 0.0});
  for (int i = 0; i < 120; ++i) world.Step(kH);  // 2 s: 0.6 s ramp at 1 m/s^2, then cruise
  const Pose2 p = world.GetPose(id);
  // distance = sum over steps of v_k h with v_k = min(0.6, k h): 0.5 a t^2 + cruise, discretised
  double expect = 0.0;
  for (int k = 1; k <= 120; ++k) expect += std::min(0.6, k * kH) * kH;
  EXPECT_NEAR(p.y_m, expect, 1e-9);
  EXPECT_NEAR(p.x_m, 0.0, 1e-9);
  EXPECT_NEAR(world.GetTwist(id).v_mps, 0.6, 1e-12);
}

TEST(World, BumperFiresOnAWall) {
  Scenario s;
  Obstacle wall;
  wall.shape = Obstacle::Shape::kSegment;
  wall.a = {1.0, -1.0};
  wall.b = {1.0, 1.0};
  s.obstacles.push_back(wall);
  World world(s);
  const RobotId id = world.CreateRobot(RobotDef{}, {0.0, 0.0, 0.0});
  world.SetCommand(id, {0.5, 0.0});
  int hit_step = -1;
  for (int i = 0; i < 300 && hit_step < 0; ++i) {
    world.Step(kH);
    if (world.HasContact(id)) hit_step = i;
  }
  ASSERT_GE(hit_step, 0);
  // Touching happens at x = 1 - 0.178 (Box2D keeps a skin of ~1 cm on edges).
  EXPECT_NEAR(world.GetPose(id).x_m, 1.0 - 0.178, 0.03);
}

TEST(World, MovingObstacleHitsAStandingRobot) {
  Scenario s;
  Obstacle o;
  o.shape = Obstacle::Shape::kBox;
  o.half_width_m = o.half_height_m = 0.2;
  o.waypoints = {{2.0, 0.0}, {-2.0, 0.0}};
  o.speed_mps = 1.0;
  s.obstacles.push_back(o);
  World world(s);
  const RobotId id = world.CreateRobot(RobotDef{}, {0.0, 0.0, 0.0});
  int hit = -1;
  for (int i = 0; i < 240 && hit < 0; ++i) {
    world.Step(kH);
    if (world.HasContact(id)) hit = i;
  }
  ASSERT_GE(hit, 0);
  // Contact when the box face reaches the disc: centre at 0.178 + 0.2 = 0.378, i.e. t = 1.62 s.
  EXPECT_NEAR(hit * kH, 1.62, 0.05);
  EXPECT_NEAR(world.scene().moving_positions()[0].x_m, 2.0 - (hit + 1) * kH, 1e-9);
}

TEST(World, IdsGoStale) {
  World world(Scenario{});
  const RobotId a = world.CreateRobot(RobotDef{}, {});
  EXPECT_TRUE(world.IsValid(a));
  EXPECT_FALSE(world.IsValid(RobotId{}));
  world.DestroyRobot(a);
  EXPECT_FALSE(world.IsValid(a));
  EXPECT_THROW(world.GetPose(a), std::invalid_argument);
  const RobotId b = world.CreateRobot(RobotDef{}, {});
  EXPECT_EQ(b.index1, a.index1);
  EXPECT_NE(b.generation, a.generation);
  EXPECT_TRUE(world.IsValid(b));
}

TEST(World, BadDefsThrow) {
  WorldDef d;
  d.physics_dt_s = 0.0;
  EXPECT_THROW(World(Scenario{}, d), std::invalid_argument);
  EXPECT_EQ(*Validate(d), "WorldDef::physics_dt_s = 0; must be in (0, 0.1]");
  World w(Scenario{});
  RobotDef r;
  r.mass_kg = -2.0;
  EXPECT_THROW(w.CreateRobot(r, {}), std::invalid_argument);
  EXPECT_THROW(w.Step(-1.0), std::invalid_argument);
}

}  // namespace
}  // namespace flctune::sim

namespace flctune::sim {
namespace {

// The contact gate skips Box2D far from obstacles; the bumper must fire at
// the same step as with Box2D stepped every time, static or moving obstacle.
int FirstContactStep(const Scenario& s, const Pose2& start, const Twist& cmd, double gate_m) {
  WorldDef d;
  d.contact_gate_m = gate_m;
  World world(s, d);
  const RobotId id = world.CreateRobot(RobotDef{}, start);
  world.SetCommand(id, cmd);
  for (int i = 0; i < 600; ++i) {
    world.Step(kH);
    if (world.HasContact(id)) return i;
  }
  return -1;
}

TEST(World, ContactGateChangesNothing) {
  Scenario s;
  Obstacle box;
  box.shape = Obstacle::Shape::kBox;
  box.pose = {2.0, 0.3, 0.4};
  box.half_width_m = 0.3;
  box.half_height_m = 0.2;
  Obstacle mover;
  mover.shape = Obstacle::Shape::kCircle;
  mover.radius_m = 0.2;
  mover.waypoints = {{-1.0, 3.0}, {-1.0, -3.0}};
  mover.speed_mps = 0.8;
  s.obstacles = {box, mover};
  const int a = FirstContactStep(s, {0.0, 0.0, 0.0}, {0.5, 0.1}, 0.0);
  const int b = FirstContactStep(s, {0.0, 0.0, 0.0}, {0.5, 0.1}, 0.1);
  ASSERT_GE(a, 0);
  EXPECT_EQ(a, b);
  const int c = FirstContactStep(s, {-1.0, 0.0, 0.0}, {0.0, 0.0}, 0.0);  // the mover walks into it
  const int d = FirstContactStep(s, {-1.0, 0.0, 0.0}, {0.0, 0.0}, 0.1);
  ASSERT_GE(c, 0);
  EXPECT_EQ(c, d);
}


// Large scenes create static fixtures only near the robot. The bumper must
// fire at exactly the same step as with every fixture created up front, for
// wandering robots in a dense field of 700 boxes and cylinders, with and
// without the contact gate.
TEST(World, LazyStaticFixturesChangeNothing) {
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Scenario s;
  for (int i = 0; i < 700; ++i) {
    Obstacle o;
    o.shape = i % 3 ? Obstacle::Shape::kBox : Obstacle::Shape::kCircle;
    o.pose = {30.0 * unit(rng), 30.0 * unit(rng), 3.0 * unit(rng)};
    o.half_width_m = 0.05 + 0.4 * unit(rng);
    o.half_height_m = i % 7 ? 0.05 + 0.3 * unit(rng) : 1.5;
    o.radius_m = 0.05 + 0.3 * unit(rng);
    s.obstacles.push_back(o);
  }
  const RayScene probe(s);
  ASSERT_TRUE(probe.static_scene()->has_grid());
  int contacts = 0, runs = 0;
  std::size_t most_fixtures = 0;
  for (int k = 0; k < 250; ++k) {
    Pose2 start{30.0 * unit(rng), 30.0 * unit(rng), 6.3 * unit(rng)};
    if (probe.Distance(static_cast<float>(start.x_m), static_cast<float>(start.y_m)) < 0.3f) continue;
    std::vector<Twist> commands;
    for (int c = 0; c < 20; ++c) commands.push_back({0.7 * unit(rng), 3.0 * (unit(rng) - 0.5)});
    const double gate = k % 2 ? 0.1 : 0.0;
    int first[2] = {-1, -1};
    for (int lazy = 0; lazy < 2; ++lazy) {
      WorldDef d;
      d.contact_gate_m = gate;
      d.static_fixture_reach_m = lazy ? 1.0 : 0.0;
      World world(s, d);
      const RobotId id = world.CreateRobot(RobotDef{}, start);
      for (int i = 0; i < 1200 && first[lazy] < 0; ++i) {
        if (i % 60 == 0) world.SetCommand(id, commands[static_cast<std::size_t>(i / 60)]);
        world.Step(kH);
        if (world.HasContact(id)) first[lazy] = i;
      }
      if (lazy) {
        most_fixtures = std::max(most_fixtures, world.static_fixture_count());
      } else {
        EXPECT_EQ(world.static_fixture_count(), s.obstacles.size());
      }
    }
    ++runs;
    contacts += first[0] >= 0;
    EXPECT_EQ(first[0], first[1]) << "run " << k << " from (" << start.x_m << ", " << start.y_m << ")";
  }
  EXPECT_GT(runs, 80);
  EXPECT_GT(contacts, runs / 2) << "most wandering robots should hit something";
  EXPECT_LT(most_fixtures, s.obstacles.size() / 3) << "only obstacles near the robot become fixtures";
  WorldDef bad;
  bad.static_fixture_reach_m = 0.5;  // Box2D could pair with an obstacle not yet created
  EXPECT_TRUE(Validate(bad).has_value());
}

}  // namespace
}  // namespace flctune::sim
