// A study: does tuning generalise, and how sure are we?
//
// `flctune study STUDY.toml --out DIR` runs one or more campaigns for K seeds
// each, then evaluates every tuned controller next to reference controllers
// on held-out scenario families, and reports success per family (Wilson
// intervals), the spread over seeds and paired tests with one Holm
// adjustment over the whole study. Reference: configs/studies/README.md.
//
// The study file (every key optional unless marked *):
//
//   name = "general"                       # default: the file's stem
//   description = "..."
//   seeds = [1, 2, 3]                      # campaign seeds (each campaign runs once per seed)
//   threads = 0                            # OpenMP threads (results never depend on it)
//   [[campaign]]                           # * at least one
//   path = "../campaigns/general.toml"     # * relative to this file
//   label = "general"                      # default: the campaign's name
//   [[reference]]                          # controllers every tuned one is compared with,
//   controller = "../controllers/dwa.toml" # * besides its own template ("hand-made")
//   label = "dwa"                          # default: the file's stem
//   [[family]]                             # * held-out scenario families
//   name = "rooms"                         # *
//   test = ["room:seed=9001,obstacle_count=20"]   # * SET shorthands without count (sized
//                                          #   by the power plan below, split evenly over
//                                          #   the list), or ONE scenario TOML / a shorthand
//                                          #   with count (a fixed set: not resized)
//   pilot = ["room:seed=9002,obstacle_count=20"]  # resizable families: the pilot's generators
//   min_count = 200                        # bounds of the planned size
//   max_count = 3000
//   [evaluation]
//   seed = 1                               # sensor-noise seed of every study episode
//   noise = true
//   [power]
//   difference = 0.03                      # success-rate difference to detect
//   power = 0.8
//   alpha = 0.01                           # the study's level, on Holm-adjusted p
//   pilot_count = 200                      # episodes per resizable family's pilot
//
// What RunStudy does, each step skipped when its file already exists (a
// study resumes after a kill at any point, and a finished campaign is
// reused, not rerun):
//   1. every campaign x seed runs into DIR/campaigns/LABEL-seedK (RunCampaign;
//      an interrupted one resumes from its checkpoint);
//   2. pilot: on each resizable family, every tuned controller and its
//      template run `pilot_count` episodes of the pilot generators; the
//      largest discordance of (tuned, template) pairs sizes the test set:
//      n = McNemarSampleSize(pd, difference, alpha / m, power), m = the
//      study's number of tests (Bonferroni, the worst case of Holm), clamped
//      to [min_count, max_count] -> DIR/pilot/FAMILY.json;
//   3. every controller (tuned, templates, references) runs the family's
//      test set on the same episodes -> DIR/families/FAMILY.json;
//   4. tests: for each family, tuned controller T and comparator C (T's own
//      template and every [[reference]]): McNemar on success, Wilcoxon on
//      episode cost (T's campaign weights); Holm over all of them;
//      -> study.md, study.json, success_FAMILY.svg, spread.svg.
// Outputs are functions of the study file alone (no clock in them):
// identical for any thread count and after any interruption.
//
// Refused before anything runs (flctune::ParseError "study.toml:LINE: ..."):
// unknown keys, a campaign or controller that does not load, campaigns
// tuning different robots (a study compares on one robot), and a family
// that shares a scenario (by name) with any campaign's training or
// validation set, at its largest size.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "flctune/apps/campaign_config.hpp"

namespace flctune::apps {

struct StudyCampaign {
  std::string path;   // absolute
  std::string label;
  int line = 0;
  CampaignConfig config;  // as loaded (seed of the file; the study sets it per run)
};

struct StudyReference {
  std::string path;  // absolute
  std::string label;
  int line = 0;
};

struct StudyFamily {
  std::string name;
  std::vector<std::string> test;   // SET specs as written
  std::vector<std::string> pilot;  // idem; empty for a fixed family
  bool resizable = false;          // shorthands without count
  int min_count = 200;
  int max_count = 3000;
  int line = 0;
};

struct StudyConfig {
  std::string file;   // the study file as given
  std::string text;   // its contents (the fingerprint of a resume)
  std::string base_dir;
  std::string name, description;
  std::vector<std::uint64_t> seeds{1, 2, 3};
  int threads = 0;
  std::vector<StudyCampaign> campaigns;
  std::vector<StudyReference> references;
  std::vector<StudyFamily> families;
  std::uint64_t evaluation_seed = 1;
  bool noise = true;
  double difference = 0.03;
  double power = 0.8;
  double alpha = 0.01;
  int pilot_count = 200;
};

// Reads and checks a study (the checks of the header comment, the overlap
// included). Throws flctune::ParseError.
StudyConfig LoadStudy(const std::string& path);

struct StudyOptions {
  std::string out_dir;
  bool resume = false;   // continue DIR (the study file must be unchanged)
  bool force = false;    // replace an existing DIR
  const std::atomic<bool>* stop = nullptr;  // polled between steps and generations
  std::function<void(const std::string&)> status;  // one line per step; may be empty
};

enum class StudyStatus { kFinished, kInterrupted };

struct StudyResult {
  StudyStatus status = StudyStatus::kFinished;
  std::string markdown;  // study.md
  nlohmann::json json;   // study.json
};

// See the header comment. Throws std::runtime_error for run-directory
// problems before running anything.
StudyResult RunStudy(const StudyConfig& config, const StudyOptions& options);

// The spec of a resizable family entry with `count` scenarios:
// "room:seed=1" + 50 -> "room:count=50,seed=1".
std::string SizedSpec(const std::string& spec, int count);

}  // namespace flctune::apps
