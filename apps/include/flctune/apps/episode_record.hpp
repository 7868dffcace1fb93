// The JSON record of a run of episodes: what `flctune eval --json` writes
// and what flctune_ros_sim (ros/) writes to ~result, so both can be compared
// field by field.
//
//   {"controller": ..., "scenarios": ..., "robot": ..., "seed": ..., "sensor_noise": ...,
//    "aggregates": {"episodes", "success_rate", ..., "mean_abs_dw_dt_radps2"},
//    "episodes": [{"index", "name", "outcome", "time_s", "path_length_m", "path_ratio",
//                  "shortest_path_m", "min_clearance_m", "mean_abs_dw_dt_radps2",
//                  "barn_score", "final_goal_distance_m"}, ...]}
// Non-finite numbers are null. "index" is the scenario's index in its set.
#pragma once

#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "flctune/sim/metrics.hpp"
#include "flctune/sim/scenario.hpp"

namespace flctune::apps {

struct EpisodeRecordHeader {
  std::string controller;  // as given
  std::string scenarios;   // the set, as given
  std::string robot;       // RobotConfig::name
  std::uint64_t seed = 1;
  bool sensor_noise = true;
};

struct RecordedEpisode {
  std::size_t index = 0;                       // in the scenario set
  const sim::Scenario* scenario = nullptr;     // not null
  sim::EpisodeResult result;
};

nlohmann::json EpisodeRecordJson(const EpisodeRecordHeader& header, const std::vector<RecordedEpisode>& episodes);

}  // namespace flctune::apps
