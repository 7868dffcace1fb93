// Episodes and batches: outcomes, metrics, determinism across threads.
#include "flctune/sim/episode.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <sstream>

#include "flctune/sim/trace.hpp"

namespace flctune::sim {
namespace {

Obstacle Circle(double x, double y, double r) {
  Obstacle o;
  o.shape = Obstacle::Shape::kCircle;
  o.pose = {x, y, 0.0};
  o.radius_m = r;
  return o;
}
Obstacle Wall(double ax, double ay, double bx, double by) {
  Obstacle o;
  o.shape = Obstacle::Shape::kSegment;
  o.a = {ax, ay};
  o.b = {bx, by};
  return o;
}

// A 6 x 6 room with a few pillars, start bottom-left, goal top-right.
Scenario Room(int variant) {
  Scenario s;
  s.name = "test-room-" + std::to_string(variant);
  s.start = {-2.0, -2.0, 0.0};
  s.goal = {2.0, 2.0};
  s.obstacles = {Wall(-3, -3, 3, -3), Wall(3, -3, 3, 3), Wall(3, 3, -3, 3), Wall(-3, 3, -3, -3),
                 Circle(0.3 * variant, 0.0, 0.3), Circle(-1.0, 1.2, 0.25)};
  s.shortest_path_m = std::hypot(4.0, 4.0);
  s.timeout_s = 30.0;
  return s;
}

std::uint64_t Hash(const std::vector<TraceRow>& rows) {
  std::uint64_t h = 1469598103934665603ull;  // FNV-1a over the bytes
  for (const TraceRow& r : rows) {
    const auto* p = reinterpret_cast<const unsigned char*>(&r);
    for (std::size_t i = 0; i < sizeof(TraceRow); ++i) h = (h ^ p[i]) * 1099511628211ull;
  }
  return h;
}

TEST(Episode, StraightToTheGoalInAnEmptyWorld) {
  Scenario s;
  s.start = {0.0, 0.0, 0.0};
  s.goal = {3.0, 0.0};
  s.shortest_path_m = 3.0;
  FunctionController c([](const Observation&) { return Command{0.7, 0.0}; });
  const EpisodeResult r = RunEpisode(s, RobotDef{}, SensorDef{}, c, EpisodeOptions{});
  EXPECT_EQ(r.outcome, Outcome::kSuccess);
  // 0.7 s ramp covers 0.245 m; the rest (2.75 - 0.245 m) at 0.7 m/s: t = 0.7 + 3.579 = 4.28 s
  EXPECT_NEAR(r.time_s, 0.7 + (2.75 - 0.245) / 0.7, 0.04);
  EXPECT_NEAR(r.path_length_m, 2.75, 0.012);  // within one physics step of the tolerance circle
  EXPECT_NEAR(r.path_ratio, (r.path_length_m + r.final_goal_distance_m) / 3.0, 1e-12);
  EXPECT_NEAR(r.path_ratio, 1.0, 0.005);  // the straight line is the shortest path
  EXPECT_TRUE(std::isinf(r.min_clearance_m));
  EXPECT_DOUBLE_EQ(r.mean_abs_dw_dt_radps2, 0.0);
  const double ot = 3.0 / 0.7;
  EXPECT_NEAR(r.barn_score, ot / std::max(r.time_s, 2 * ot), 1e-12);
}

TEST(Episode, DrivingIntoAWallIsACollision) {
  Scenario s;
  s.start = {0.0, 0.0, 0.0};
  s.goal = {5.0, 0.0};
  s.obstacles = {Wall(2.0, -1.0, 2.0, 1.0)};
  FunctionController c([](const Observation&) { return Command{0.5, 0.0}; });
  const EpisodeResult r = RunEpisode(s, RobotDef{}, SensorDef{}, c, EpisodeOptions{});
  EXPECT_EQ(r.outcome, Outcome::kCollision);
  EXPECT_NEAR(r.final_pose.x_m, 2.0 - 0.178, 0.03);
  EXPECT_LT(r.min_clearance_m, 0.02);
  EXPECT_EQ(r.barn_score, 0.0);
}

TEST(Episode, StandingStillTimesOut) {
  Scenario s;
  s.goal = {2.0, 0.0};
  s.timeout_s = 1.0;
  FunctionController c([](const Observation&) { return Command{}; });
  const EpisodeResult r = RunEpisode(s, RobotDef{}, SensorDef{}, c, EpisodeOptions{});
  EXPECT_EQ(r.outcome, Outcome::kTimeout);
  EXPECT_NEAR(r.time_s, 1.0, 1e-9);
  EXPECT_EQ(r.control_steps, 30);
}

TEST(Episode, ObservationGoalGeometry) {
  double d = 0, h = 0;
  GoalInRobotFrame({1.0, 1.0, 3.141592653589793 / 2}, {0.0, 1.0}, &d, &h);
  EXPECT_DOUBLE_EQ(d, 1.0);
  EXPECT_NEAR(h, 3.141592653589793 / 2, 1e-12);  // goal to the left of a robot facing +y
  GoalInRobotFrame({0.0, 0.0, 0.0}, {-1.0, 0.0}, &d, &h);
  EXPECT_NEAR(h, 3.141592653589793, 1e-12);       // behind: +pi, in (-pi, pi]
}

TEST(Episode, SameSeedBitIdenticalTrace) {
  GoalSeeker c1(GoalSeekerOptions{0.5, 1.5, 0.5, 0.6}), c2(GoalSeekerOptions{0.5, 1.5, 0.5, 0.6});
  std::vector<TraceRow> t1, t2, t3;
  EpisodeOptions o;
  o.noise_seed = 42;
  o.noise_key = 3;
  o.trace = &t1;
  const EpisodeResult r1 = RunEpisode(Room(1), RobotDef{}, SensorDef{}, c1, o);
  o.trace = &t2;
  const EpisodeResult r2 = RunEpisode(Room(1), RobotDef{}, SensorDef{}, c2, o);
  ASSERT_FALSE(t1.empty());
  EXPECT_EQ(t1.size(), static_cast<std::size_t>(r1.control_steps));
  EXPECT_EQ(Hash(t1), Hash(t2));
  EXPECT_EQ(std::memcmp(&r1.final_pose, &r2.final_pose, sizeof(Pose2)), 0);
  o.noise_seed = 43;
  o.trace = &t3;
  RunEpisode(Room(1), RobotDef{}, SensorDef{}, c1, o);
  EXPECT_NE(Hash(t1), Hash(t3));  // the noise matters
}

TEST(Episode, BatchIsBitIdenticalForOneAndTwoThreads) {
  std::vector<Scenario> scenarios;
  for (int i = 0; i < 6; ++i) scenarios.push_back(Room(i));
  const std::vector<ControllerFactory> controllers = {
      [] { return std::make_unique<GoalSeeker>(GoalSeekerOptions{0.5, 1.5, 0.5, 0.6}); },
      [] { return std::make_unique<GoalSeeker>(GoalSeekerOptions{0.7, 2.5, 0.3, 0.0}); }};
  BatchOptions b;
  b.noise_seed = 9;
  b.threads = 1;
  const auto one = RunBatch(controllers, scenarios, RobotDef{}, SensorDef{}, b);
  b.threads = 2;
  const auto two = RunBatch(controllers, scenarios, RobotDef{}, SensorDef{}, b);
  ASSERT_EQ(one.size(), 12u);
  ASSERT_EQ(two.size(), 12u);
  for (std::size_t i = 0; i < one.size(); ++i) {
    EXPECT_EQ(one[i].outcome, two[i].outcome) << i;
    EXPECT_EQ(std::memcmp(&one[i].final_pose, &two[i].final_pose, sizeof(Pose2)), 0) << i;
    EXPECT_EQ(one[i].time_s, two[i].time_s);
    EXPECT_EQ(one[i].path_length_m, two[i].path_length_m);
    EXPECT_EQ(one[i].min_clearance_m, two[i].min_clearance_m);
  }
  // Index = controller * scenarios + scenario: the same as a single run.
  GoalSeeker c(GoalSeekerOptions{0.7, 2.5, 0.3, 0.0});
  EpisodeOptions o;
  o.noise_seed = 9;
  o.noise_key = 4;
  const EpisodeResult single = RunEpisode(scenarios[4], RobotDef{}, SensorDef{}, c, o);
  EXPECT_EQ(single.path_length_m, one[6 + 4].path_length_m);
  const Aggregate a = Summarize(one);
  EXPECT_EQ(a.episodes, 12u);
  EXPECT_NEAR(a.success_rate + a.collision_rate + a.timeout_rate, 1.0, 1e-12);
}

TEST(Episode, BadInputsThrowBeforeRunning) {
  FunctionController c([](const Observation&) { return Command{}; });
  Scenario s;
  s.timeout_s = -1.0;
  EXPECT_THROW(RunEpisode(s, RobotDef{}, SensorDef{}, c, EpisodeOptions{}), std::invalid_argument);
  EpisodeOptions o;
  o.world.physics_dt_s = 0.025;  // does not divide 1/30 s
  EXPECT_THROW(RunEpisode(Scenario{}, RobotDef{}, SensorDef{}, c, o), std::invalid_argument);
  BatchOptions b;
  b.threads = -3;
  EXPECT_THROW(RunBatch({}, {}, RobotDef{}, SensorDef{}, b), std::invalid_argument);
}

TEST(Metrics, BarnScoreClips) {
  EXPECT_DOUBLE_EQ(BarnScore(true, 1.0, 1.0), 0.5);    // faster than 2 OT: clipped
  EXPECT_DOUBLE_EQ(BarnScore(true, 4.0, 1.0), 0.25);
  EXPECT_DOUBLE_EQ(BarnScore(true, 20.0, 1.0), 0.125); // slower than 8 OT: clipped
  EXPECT_DOUBLE_EQ(BarnScore(false, 4.0, 1.0), 0.0);
  EXPECT_DOUBLE_EQ(BarnScore(true, 4.0, -1.0), 0.0);
}

TEST(Trace, CsvRoundTripIsExact) {
  GoalSeeker c(GoalSeekerOptions{0.5, 1.5, 0.5, 0.6});
  std::vector<TraceRow> rows;
  EpisodeOptions o;
  o.trace = &rows;
  RunEpisode(Room(2), RobotDef{}, SensorDef{}, c, o);
  ASSERT_GT(rows.size(), 10u);
  std::stringstream ss;
  WriteTraceCsv(ss, rows);
  const auto back = ReadTraceCsv(ss, "mem.csv");
  ASSERT_EQ(back.size(), rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(back[i].x_m, rows[i].x_m);
    EXPECT_EQ(back[i].yaw_rad, rows[i].yaw_rad);
    EXPECT_EQ(back[i].cmd_w_radps, rows[i].cmd_w_radps);
    EXPECT_EQ(std::isnan(back[i].fusion), std::isnan(rows[i].fusion));
    EXPECT_EQ(std::isnan(back[i].sector_center_m), std::isnan(rows[i].sector_center_m));
    if (!std::isnan(rows[i].sector_center_m)) {
      EXPECT_EQ(back[i].sector_center_m, rows[i].sector_center_m);
    }
    EXPECT_EQ(back[i].odom_x_m, rows[i].odom_x_m);
    EXPECT_EQ(std::isnan(back[i].carrot_x_m), std::isnan(rows[i].carrot_x_m));
  }
  // 20 columns of the paper's Fig. 11 data, then the odometry estimate (3)
  // and the navigation pipeline's carrot and local-controller inputs (8).
  EXPECT_EQ(TraceColumns().size(), 31u);
}

TEST(Trace, BadCsvIsALocatedError) {
  std::stringstream ss("time_s,x_m\n0,1\n0.1,abc\n");
  try {
    ReadTraceCsv(ss, "t.csv");
    FAIL();
  } catch (const ParseError& e) {
    EXPECT_EQ(e.line(), 3);
    EXPECT_NE(std::string(e.what()).find("t.csv:3:"), std::string::npos);
  }
  std::stringstream short_row("time_s,x_m\n0\n");
  EXPECT_THROW(ReadTraceCsv(short_row, "t.csv"), ParseError);
  std::stringstream empty("");
  EXPECT_THROW(ReadTraceCsv(empty, "t.csv"), ParseError);
}

}  // namespace
}  // namespace flctune::sim
