// The C export's NAME_command with the pipeline stages (control/export_c_stages.hpp)
// against the C++ pipeline, step by step, in whole simulated episodes: the
// velocity command and the carrot bit for bit. The C is generated at build
// time by `flctune export --format c` (tests/CMakeLists.txt) and compiled as
// -std=c99 -Wall -Wextra -Werror -pedantic.
//
// Guidance: the C code follows the path it is given. To reproduce an
// episode it is given the C++ Guidance's path after each step, with a new
// version whenever the C++ planned (Guidance::plans()), and no path when the
// C++ had none (no carrot).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

extern "C" {
#include "handmade_map.h"
#include "handmade_memory.h"
#include "handmade_online.h"
#include "sectors_only.h"
}

#include "flctune/apps/controller_file.hpp"
#include "flctune/sim/episode.hpp"
#include "flctune/sim/pipeline.hpp"
#include "flctune/sim/robot_config.hpp"
#include "flctune/sim/scenario_set.hpp"

namespace flctune {
namespace {

bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

template <typename O, typename = void>
struct HasPlan : std::false_type {};
template <typename O>
struct HasPlan<O, std::void_t<decltype(O::plan_xy)>> : std::true_type {};
template <typename O, typename = void>
struct HasRays : std::false_type {};
template <typename O>
struct HasRays<O, std::void_t<decltype(O::ray_m)>> : std::true_type {};

struct Tally {
  int steps = 0, mismatches = 0, carrots = 0, nan_rays = 0;
  std::string first;
};

// Runs the C++ pipeline controller and, on the same observations, the C.
template <typename State, typename Obs>
class Checked : public sim::Controller {
 public:
  Checked(std::unique_ptr<sim::Controller> cpp, void (*reset)(State*), void (*command)(State*, const Obs*, double*, double*),
          Tally* tally)
      : cpp_(std::move(cpp)), reset_(reset), command_(command), state_(std::make_unique<State>()), tally_(tally) {
    pipeline_ = dynamic_cast<sim::PipelineController*>(cpp_.get());
  }
  void Begin(const sim::EpisodeInfo& info) override {
    cpp_->Begin(info);
    reset_(state_.get());
  }
  sim::Command Act(const sim::Observation& o) override {
    const sim::Command want = cpp_->Act(o);
    Obs in;
    std::memset(&in, 0, sizeof in);
    in.goal_distance_m = o.goal_distance_m;
    in.goal_heading_rad = o.goal_heading_rad;
    in.sector_left_m = o.sector_left_m;
    in.sector_center_m = o.sector_center_m;
    in.sector_right_m = o.sector_right_m;
    in.obstacle_distance_m = o.obstacle_distance_m;
    in.time_s = o.time_s;
    in.x_m = o.odom_pose.x_m;
    in.y_m = o.odom_pose.y_m;
    in.yaw_rad = o.odom_pose.yaw_rad;
    if constexpr (HasRays<Obs>::value) {
      in.ray_m = o.ray_m;
      for (int i = 0; i < o.num_rays; ++i) tally_->nan_rays += std::isnan(o.ray_m[i]);
    }
    if constexpr (HasPlan<Obs>::value) {
      in.goal_x_m = o.goal_odom.x_m;
      in.goal_y_m = o.goal_odom.y_m;
      plan_.clear();
      if (!std::isnan(want.carrot_x_m)) {
        for (const sim::Vec2& p : pipeline_->guidance().path()) plan_.insert(plan_.end(), {p.x_m, p.y_m});
      }
      in.plan_xy = plan_.data();
      in.plan_count = static_cast<int>(plan_.size() / 2);
      in.plan_version = static_cast<unsigned long>(pipeline_->guidance().plans()) + 1;
      tally_->carrots += !std::isnan(want.carrot_x_m);
    }
    double v = 0.0, w = 0.0;
    command_(state_.get(), &in, &v, &w);
    bool same = SameBits(v, want.v_mps) && SameBits(w, want.w_radps);
    if constexpr (HasPlan<Obs>::value) {
      same = same && (SameBits(state_->carrot_x_m, want.carrot_x_m) || (std::isnan(state_->carrot_x_m) && std::isnan(want.carrot_x_m))) &&
             (SameBits(state_->carrot_y_m, want.carrot_y_m) || (std::isnan(state_->carrot_y_m) && std::isnan(want.carrot_y_m)));
    }
    ++tally_->steps;
    if (!same && tally_->mismatches++ == 0) {
      char buf[256];
      std::snprintf(buf, sizeof buf, "t = %.17g: C (%.17g, %.17g), C++ (%.17g, %.17g)", o.time_s, v, w, want.v_mps, want.w_radps);
      tally_->first = buf;
    }
    return want;  // the episode runs on the C++ command
  }

 private:
  std::unique_ptr<sim::Controller> cpp_;
  sim::PipelineController* pipeline_ = nullptr;
  void (*reset_)(State*);
  void (*command_)(State*, const Obs*, double*, double*);
  std::unique_ptr<State> state_;
  Tally* tally_;
  std::vector<double> plan_;
};

template <typename State, typename Obs>
Tally RunBoth(const std::string& controller_path, const std::string& scenarios, void (*reset)(State*),
              void (*command)(State*, const Obs*, double*, double*)) {
  const sim::RobotConfig robot;
  const apps::ControllerFile file = apps::LoadControllerFile(controller_path);
  const sim::ControllerFactory factory = apps::MakeControllerFactory(file, robot);
  sim::LoadOptions lo;
  lo.robot_radius_m = robot.robot.radius_m;
  const std::vector<sim::Scenario> set = sim::LoadScenarioSet(scenarios, lo);
  Tally tally;
  for (std::size_t i = 0; i < set.size(); ++i) {
    sim::EpisodeOptions eo;  // with the sensor's noise: NaN readings and cleared memory points happen
    eo.noise_key = i;
    Checked<State, Obs> checked(factory(), reset, command, &tally);
    sim::RunEpisode(set[i], robot.robot, robot.sensor, checked, eo);
  }
  return tally;
}

const std::string kControllers = FLCTUNE_SOURCE_DIR "/configs/controllers/";
const char* kRooms = "room:count=4,seed=3,obstacle_count=20";

TEST(CExportStages, ObstacleMemoryAndCustomSectorsMatchBitForBit) {
  const Tally t = RunBoth(kControllers + "handmade_memory.toml", kRooms, handmade_memory_reset, handmade_memory_command);
  EXPECT_GT(t.steps, 500);
  EXPECT_GT(t.nan_rays, 100) << "NaN readings are part of the check";
  EXPECT_EQ(t.mismatches, 0) << t.first;
}

TEST(CExportStages, CustomSectorsWithoutMemoryMatchBitForBit) {
  const Tally t = RunBoth(FLCTUNE_FIXTURES_DIR "/c_export/sectors_only.toml", kRooms, sectors_only_reset,
                          sectors_only_command);
  EXPECT_GT(t.steps, 500);
  EXPECT_EQ(t.mismatches, 0) << t.first;
}

TEST(CExportStages, MapGuidanceFollowingThePathMatchesBitForBit) {
  const Tally t = RunBoth(kControllers + "handmade_map.toml", kRooms, handmade_map_reset, handmade_map_command);
  EXPECT_GT(t.carrots, t.steps / 2) << "most steps follow a path";
  EXPECT_EQ(t.mismatches, 0) << t.first;
}

TEST(CExportStages, OnlineGuidanceFollowingThePathMatchesBitForBit) {
  const Tally t = RunBoth(kControllers + "handmade_online.toml", "corridor:count=3,seed=5", handmade_online_reset,
                          handmade_online_command);
  EXPECT_GT(t.carrots, t.steps / 2);
  EXPECT_EQ(t.mismatches, 0) << t.first;
}

// The path follower on its own: the fallback without a path, a plan that
// stops short of the goal, a plan too long for the state, non-finite points.
TEST(CExportStages, PathFollowerEdgeCases) {
  auto state = std::make_unique<handmade_map_state>();
  handmade_map_reset(state.get());
  handmade_map_observation o;
  std::memset(&o, 0, sizeof o);
  o.goal_distance_m = 5.0;
  o.goal_x_m = 4.0;
  o.goal_y_m = 3.0;
  o.sector_left_m = o.sector_center_m = o.sector_right_m = o.obstacle_distance_m = NAN;
  double v = 0.0, w = 0.0;
  handmade_map_command(state.get(), &o, &v, &w);
  EXPECT_TRUE(std::isnan(state->carrot_x_m)) << "no path: the goal itself";
  const double plan[] = {0.0, 0.0, NAN, 1.0, 4.0, 0.0, 4.0, 2.0};  // one non-finite point, stops 1 m short
  o.plan_xy = plan;
  o.plan_count = 4;
  o.plan_version = 1;
  handmade_map_command(state.get(), &o, &v, &w);
  ASSERT_EQ(state->path_count, 4);
  EXPECT_EQ(state->path_x_m[3], 4.0);
  EXPECT_EQ(state->path_y_m[3], 3.0);
  EXPECT_DOUBLE_EQ(state->carrot_x_m, 0.8);  // lookahead_m = 0.8 along the path
  EXPECT_DOUBLE_EQ(state->path_remaining_m[0], 7.0);
  std::vector<double> huge(2 * (HANDMADE_MAP_PLAN_CAPACITY + 1), 0.0);
  for (std::size_t k = 0; k < huge.size() / 2; ++k) huge[2 * k] = 0.01 * static_cast<double>(k);
  o.plan_xy = huge.data();
  o.plan_count = HANDMADE_MAP_PLAN_CAPACITY + 1;
  o.plan_version = 2;
  handmade_map_command(state.get(), &o, &v, &w);
  EXPECT_EQ(state->plan_too_long, 1);
  EXPECT_EQ(state->path_count, 0);
  EXPECT_TRUE(std::isnan(state->carrot_x_m));
}

}  // namespace
}  // namespace flctune
