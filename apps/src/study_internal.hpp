// Internal to apps: the pieces of `flctune study` shared by its loader,
// runner and report (study.hpp is the public side).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "flctune/apps/statistics.hpp"
#include "flctune/apps/study.hpp"
#include "flctune/sim/scenario.hpp"

namespace flctune::apps::study_internal {

// A resizable family's generators with `count` scenarios split evenly over
// them (the first ones get the remainder; a generator with no share is left out).
std::vector<std::string> SizedSpecs(const std::vector<std::string>& specs, int count);

// The scenarios of a family's test set with `count` scenarios (resizable:
// split evenly over its generators, the first ones getting the remainder;
// fixed: the set as it is, count ignored).
std::vector<sim::Scenario> LoadFamilySet(const StudyConfig& study, const StudyFamily& family,
                                         const std::vector<std::string>& specs, int count);

// One controller's row on one family: per-episode outcome, time and the
// cost under each campaign's weights (costs[w][episode], w = campaign index).
struct EpisodeRow {
  std::string label;
  std::string kind;      // "tuned", "template", "reference"
  std::string campaign;  // tuned: its campaign label
  std::uint64_t seed = 0;  // tuned: its campaign seed
  std::string template_label;  // tuned: the label of its campaign's template row
  std::vector<int> outcome;  // sim::Outcome as int
  std::vector<double> time_s;
  std::vector<std::vector<double>> costs;
};

struct FamilyData {
  std::string name;
  std::vector<std::string> specs;  // as loaded (sized)
  std::size_t episodes = 0;
  std::vector<EpisodeRow> rows;
};

nlohmann::json FamilyToJson(const FamilyData& f);
FamilyData FamilyFromJson(const nlohmann::json& j, const std::string& file);

// The power plan of one family (study.hpp, step 2).
struct PowerPlan {
  bool resizable = false;
  std::size_t pilot_episodes = 0;
  double discordance = 0.0;      // the largest (tuned, template) discordance of the pilot
  std::string discordance_pair;  // which pair
  double planning_alpha = 0.0;   // alpha / m
  long required = 0;             // McNemarSampleSize at planning_alpha
  int count = 0;                 // the test set's size: required clamped to [min, max], or the fixed set's
};
nlohmann::json PlanToJson(const PowerPlan& p);
PowerPlan PlanFromJson(const nlohmann::json& j);

// Refuses overlaps (study.hpp): throws flctune::ParseError at the family's line.
void CheckStudyScenarios(const StudyConfig& study);

// study.md, study.json and the plots from the families' data.
struct StudyOutputs {
  std::string markdown;
  nlohmann::json json;
  std::vector<std::pair<std::string, std::string>> svgs;  // file name, contents
};
StudyOutputs MakeStudyOutputs(const StudyConfig& study, const std::vector<PowerPlan>& plans,
                              const std::vector<FamilyData>& families, int tests_planned);

}  // namespace flctune::apps::study_internal
