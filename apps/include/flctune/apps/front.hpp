// A multi-objective campaign's outputs (method "nsga2" with [fitness]
// objectives; campaign.hpp): the Pareto front of the training objectives.
//
// Run directory (besides campaign.toml, log.csv, checkpoint.json):
//   front.csv            one row per front member k (sorted by the first
//                        objective): member, rules (front/<k>.fll), then
//                        train_<metric>, validation_<metric>, test_<metric>
//                        for every objective, then one "g:<gene>" column per
//                        gene; numbers with 17 significant digits (exact)
//   front/<k>.fll        the member's rule set
//   front/<k>.toml       the member's controller (rule set + pipeline), what
//                        `flctune eval` and `flctune compare` take
//   front.svg, report.md the front on the test set with the hand-made controller marked
//   summary.json         front size, the hand-made controller's test
//                        objectives, and the members at least as good as it
//                        on every objective on the test set
// Training episodes use one sensor-noise realisation for the whole run
// (NoiseSeed(seed, kTraining, 0)): NSGA-II keeps parents with their old
// values, which must compare with their children's.
// The front is chosen on the training set alone; validation and test values
// are measured once at the end (the test set is used for nothing else).
#pragma once

#include <string>
#include <vector>

#include "flctune/apps/campaign.hpp"
#include "flctune/apps/episode_metrics.hpp"

namespace flctune::apps {

struct FrontRow {
  int member = 0;
  std::string rules;               // "front/<k>.fll"
  std::vector<double> objectives;  // in the order of FrontTable::objective_columns
  std::vector<double> genes;
};

struct FrontTable {
  std::vector<std::string> objective_columns;  // "train_failure_rate", ...
  std::vector<std::string> gene_names;
  std::vector<FrontRow> rows;
};

// front.csv text (header comment). Exact: ReadFrontCsv(WriteFrontCsv(t)) == t.
std::string WriteFrontCsv(const FrontTable& table);
// Throws flctune::ParseError "file:line: message" on a malformed file
// (header, column count, a number that does not parse).
FrontTable ReadFrontCsv(const std::string& text, const std::string& file);

// The multi-objective run of RunCampaign (single process only).
TuneResult RunFrontCampaign(const CampaignConfig& config, const CampaignInputs& inputs, const TuneOptions& options);

}  // namespace flctune::apps
