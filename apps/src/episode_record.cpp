#include "flctune/apps/episode_record.hpp"

#include <cmath>

namespace flctune::apps {
namespace {

nlohmann::json Number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

}  // namespace

nlohmann::json EpisodeRecordJson(const EpisodeRecordHeader& h, const std::vector<RecordedEpisode>& episodes) {
  std::vector<sim::EpisodeResult> results;
  results.reserve(episodes.size());
  for (const RecordedEpisode& e : episodes) results.push_back(e.result);
  const sim::Aggregate g = sim::Summarize(results);
  nlohmann::json j;
  j["controller"] = h.controller;
  j["scenarios"] = h.scenarios;
  j["robot"] = h.robot;
  j["seed"] = h.seed;
  j["sensor_noise"] = h.sensor_noise;
  j["aggregates"] = {{"episodes", g.episodes},
                     {"success_rate", Number(g.success_rate)},
                     {"collision_rate", Number(g.collision_rate)},
                     {"timeout_rate", Number(g.timeout_rate)},
                     {"mean_time", Number(g.mean_time_s)},
                     {"mean_path_ratio", Number(g.mean_path_ratio)},
                     {"mean_barn_score", Number(g.mean_barn_score)},
                     {"mean_min_clearance_m", Number(g.mean_min_clearance_m)},
                     {"mean_abs_dw_dt_radps2", Number(g.mean_abs_dw_dt_radps2)}};
  nlohmann::json eps = nlohmann::json::array();
  for (const RecordedEpisode& e : episodes) {
    const sim::EpisodeResult& r = e.result;
    eps.push_back({{"index", e.index},
                   {"name", e.scenario->name},
                   {"outcome", sim::ToString(r.outcome)},
                   {"time_s", Number(r.time_s)},
                   {"path_length_m", Number(r.path_length_m)},
                   {"path_ratio", Number(r.path_ratio)},
                   {"shortest_path_m", Number(e.scenario->shortest_path_m)},
                   {"min_clearance_m", Number(r.min_clearance_m)},
                   {"mean_abs_dw_dt_radps2", Number(r.mean_abs_dw_dt_radps2)},
                   {"barn_score", Number(r.barn_score)},
                   {"final_goal_distance_m", Number(r.final_goal_distance_m)}});
  }
  j["episodes"] = eps;
  return j;
}

}  // namespace flctune::apps
