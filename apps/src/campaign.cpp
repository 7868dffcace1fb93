#include "flctune/apps/campaign.hpp"


#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <functional>
#include <limits>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "flctune/apps/controller_file.hpp"
#include "flctune/apps/front.hpp"
#include "flctune/apps/run_directory.hpp"
#include "campaign_internal.hpp"
#include "flctune/base/json_integer.hpp"
#include "flctune/base/atomic_file.hpp"
#include "flctune/core/formats.hpp"
#include "flctune/optimizers/checkpoint.hpp"
#include "flctune/optimizers/master_worker.hpp"
#include "flctune/optimizers/memetic.hpp"
#include "flctune/control/fuzzy_controller.hpp"

namespace flctune::apps {

namespace internal {

void Bookkeeping::Consider(const std::vector<double>& genome, double cost, double training, int generation) {
  if (cost < best_validation) {
    best_validation = cost;
    best_genome = genome;
    best_training = training;
    best_generation = generation;
  }
}

void Bookkeeping::RecordIncumbent(const std::vector<double>& genome) {
  std::size_t k = 0;
  while (k < incumbents.size() && incumbents[k] != genome) ++k;
  if (k == incumbents.size()) incumbents.push_back(genome);
  row_incumbent.push_back(static_cast<int>(k));
}

std::vector<double> IncumbentTestCosts(const CampaignConfig& c, const CampaignInputs& in,
                                       const NavigationObjective& objective, const Bookkeeping& book) {
  std::vector<double> per_row(book.log.size(), kNaN);
  if (book.row_incumbent.size() != book.log.size() || book.incumbents.empty() || in.test.empty()) return per_row;
  const std::vector<double> costs =
      objective.AggregatedCosts(book.incumbents, in.test, NoiseSeed(c.seed, NoisePurpose::kTest));
  for (std::size_t r = 0; r < per_row.size(); ++r) per_row[r] = costs[static_cast<std::size_t>(book.row_incumbent[r])];
  return per_row;
}

nlohmann::json Bookkeeping::ToJson() const {
  // Only the records after the history mark: the rest is in history.jsonl.
  nlohmann::json rows = nlohmann::json::array();
  for (std::size_t k = history.log_rows; k < log.size(); ++k) {
    const LogRow& r = log[k];
    rows.push_back({r.generation, r.evaluations, opt::EncodeDouble(r.best), opt::EncodeDouble(r.mean),
                    opt::EncodeDouble(r.std), opt::EncodeDouble(r.validation), opt::EncodeDouble(r.elapsed_s)});
  }
  nlohmann::json incumbents_json = nlohmann::json::array();
  for (std::size_t k = history.incumbents; k < incumbents.size(); ++k) {
    incumbents_json.push_back(opt::EncodeDoubles(incumbents[k]));
  }
  nlohmann::json row_incumbents = nlohmann::json::array();
  for (std::size_t k = history.log_rows; k < row_incumbent.size(); ++k) row_incumbents.push_back(row_incumbent[k]);
  nlohmann::json islands = nlohmann::json::array();
  for (std::size_t k = history.island_rows; k < island_log.size(); ++k) {
    const IslandRow& r = island_log[k];
    islands.push_back({r.generation, r.island, r.evaluations, opt::EncodeDouble(r.best), opt::EncodeDouble(r.mean),
                       opt::EncodeDouble(r.std), opt::EncodeDouble(r.diversity)});
  }
  nlohmann::json migrated = nlohmann::json::array();
  for (std::size_t k = history.migrations; k < migrations.size(); ++k) {
    const MigrationRow& r = migrations[k];
    migrated.push_back({r.generation, r.island, r.sources, r.received, r.accepted, opt::EncodeDouble(r.best_received)});
  }
  return {{"template_validation", opt::EncodeDouble(template_validation)},
          {"best_genome", opt::EncodeDoubles(best_genome)},
          {"best_validation", opt::EncodeDouble(best_validation)},
          {"best_training", opt::EncodeDouble(best_training)},
          {"best_generation", best_generation},
          {"last_genome", opt::EncodeDoubles(cache.genome)},
          {"last_validation", opt::EncodeDouble(cache.cost)},
          {"finished", finished},
          {"history", history.ToJson()},
          {"log", rows},
          {"incumbents", incumbents_json},
          {"row_incumbent", row_incumbents},
          {"island_log", islands},
          {"migrations", migrated},
          {"champion_f", opt::EncodeDouble(champion_f)},
          {"champion_island", champion_island},
          {"archipelago_evaluations", archipelago_evaluations}};
}

Bookkeeping Bookkeeping::FromJson(const nlohmann::json& j) {
  Bookkeeping b;
  b.template_validation = opt::DecodeDouble(j.at("template_validation").get<std::string>(), "template_validation");
  b.best_genome = opt::DecodeDoubles(j.at("best_genome"), "best_genome");
  b.best_validation = opt::DecodeDouble(j.at("best_validation").get<std::string>(), "best_validation");
  b.best_training = opt::DecodeDouble(j.at("best_training").get<std::string>(), "best_training");
  b.best_generation = JsonInteger<int>(j.at("best_generation"));
  b.cache.genome = opt::DecodeDoubles(j.at("last_genome"), "last_genome");
  b.cache.cost = opt::DecodeDouble(j.at("last_validation").get<std::string>(), "last_validation");
  b.finished = j.at("finished").get<bool>();
  if (j.contains("history")) b.history = HistoryMark::FromJson(j.at("history"));  // absent in version 1
  for (const auto& r : j.at("log")) {
    LogRow row;
    row.generation = JsonInteger<int>(r.at(0));
    row.evaluations = JsonInteger<std::uint64_t>(r.at(1));
    row.best = opt::DecodeDouble(r.at(2).get<std::string>());
    row.mean = opt::DecodeDouble(r.at(3).get<std::string>());
    row.std = opt::DecodeDouble(r.at(4).get<std::string>());
    row.validation = opt::DecodeDouble(r.at(5).get<std::string>());
    row.elapsed_s = opt::DecodeDouble(r.at(6).get<std::string>());
    b.log.push_back(row);
  }
  if (j.contains("incumbents")) {  // absent in checkpoints written before generalisation.csv
    for (const auto& g : j.at("incumbents")) b.incumbents.push_back(opt::DecodeDoubles(g, "incumbents"));
    b.row_incumbent = JsonIntegers<int>(j.at("row_incumbent"));
    // Indices count the incumbents in history.jsonl too.
    for (int k : b.row_incumbent) {
      if (k < 0 || static_cast<std::size_t>(k) >= b.history.incumbents + b.incumbents.size()) {
        throw std::runtime_error("row_incumbent: bad index");
      }
    }
  }
  for (const auto& r : j.at("island_log")) {
    IslandRow row;
    row.generation = JsonInteger<int>(r.at(0));
    row.island = JsonInteger<int>(r.at(1));
    row.evaluations = JsonInteger<std::uint64_t>(r.at(2));
    row.best = opt::DecodeDouble(r.at(3).get<std::string>());
    row.mean = opt::DecodeDouble(r.at(4).get<std::string>());
    row.std = opt::DecodeDouble(r.at(5).get<std::string>());
    row.diversity = opt::DecodeDouble(r.at(6).get<std::string>());
    b.island_log.push_back(row);
  }
  b.champion_f = opt::DecodeDouble(j.at("champion_f").get<std::string>(), "champion_f");
  b.champion_island = JsonInteger<int>(j.at("champion_island"));
  b.archipelago_evaluations = JsonInteger<std::uint64_t>(j.at("archipelago_evaluations"));
  for (const auto& r : j.at("migrations")) {
    MigrationRow row;
    row.generation = JsonInteger<int>(r.at(0));
    row.island = JsonInteger<int>(r.at(1));
    row.sources = JsonIntegers<int>(r.at(2));
    row.received = JsonInteger<int>(r.at(3));
    row.accepted = JsonInteger<int>(r.at(4));
    row.best_received = opt::DecodeDouble(r.at(5).get<std::string>());
    b.migrations.push_back(row);
  }
  return b;
}

void WriteCampaignCheckpoint(const fs::path& dir, nlohmann::json j, Bookkeeping& book,
                             const std::vector<opt::GenerationRecord>& generations,
                             const std::function<nlohmann::json(std::size_t)>& optimizer_json) {
  AppendHistory(dir, book, generations);
  if (optimizer_json) j["optimizer"] = optimizer_json(book.history.generations);
  j["campaign"] = book.ToJson();
  opt::WriteCheckpointAtomic((dir / "checkpoint.json").string(), j);
}

Bookkeeping ResumeBookkeeping(const fs::path& dir, const nlohmann::json& campaign) {
  Bookkeeping book = Bookkeeping::FromJson(campaign);
  ReadHistory(dir, book);
  return book;
}

void WriteLogCsv(const fs::path& dir, const std::vector<LogRow>& log) {
  WriteCsv(dir, "log.csv", kLogCsvHeader, log, LogCsvRow);
}

double Validate(const NavigationObjective& objective, const CampaignInputs& in, std::uint64_t validation_seed,
                const std::vector<double>& genome, ValidationCache& cache) {
  if (genome != cache.genome) {
    cache.cost = objective.AggregatedCosts({genome}, in.validation, validation_seed)[0];
    cache.genome = genome;
  }
  return cache.cost;
}

TuneProgress MakeProgress(const CampaignConfig& c, int generation, double best, double validation_best,
                          std::uint64_t evaluations, std::uint64_t session_start_evals, int session_generations,
                          std::chrono::steady_clock::time_point t0) {
  TuneProgress p;
  p.generation = generation;
  p.max_generations = c.optimizer.stopping.max_generations;
  p.best = best;
  p.validation_best = validation_best;
  p.evaluations = evaluations;
  p.elapsed_s = Since(t0);
  p.evaluations_per_s = p.elapsed_s > 0 ? static_cast<double>(evaluations - session_start_evals) / p.elapsed_s : 0.0;
  p.eta_s = session_generations > 0 ? p.elapsed_s / session_generations * std::max(0, p.max_generations - generation)
                                    : kNaN;
  return p;
}

void Write(const fs::path& dir, const std::string& name, const std::string& text) {
  WriteFileAtomic((dir / name).string(), text);
}

namespace {

// A clear error before any work when DIR cannot be written: its parent (the
// first that exists) is read-only, not a directory, or not writable.
void CheckWritableParent(const fs::path& dir) {
  std::error_code ec;
  fs::path parent = fs::absolute(dir, ec).parent_path();
  while (!parent.empty() && !fs::exists(parent, ec) && parent != parent.parent_path()) parent = parent.parent_path();
  if (!fs::is_directory(parent, ec)) {
    throw std::runtime_error(dir.string() + ": cannot create the run directory: " + parent.string() +
                             " is not a directory");
  }
  if (::access(parent.c_str(), W_OK) != 0) {
    throw std::runtime_error(dir.string() + ": cannot create the run directory in " + parent.string() + " (" +
                             std::strerror(errno) + ")");
  }
}

// The "NAME.tmp.PID" files a process killed inside WriteFileAtomic left
// (nobody else writes the directory while its lock is held).
void RemoveTemporaries(const fs::path& dir) {
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    const std::size_t at = name.rfind(".tmp.");
    if (at == std::string::npos || at + 5 >= name.size()) continue;
    if (name.find_first_not_of("0123456789", at + 5) != std::string::npos) continue;
    fs::remove(entry.path(), ec);
  }
}

}  // namespace

fs::path PrepareRunDirectory(const CampaignConfig& config, const TuneOptions& options, nlohmann::json* checkpoint,
                             RunDirectoryLock& lock) {
  if (options.out_dir.empty()) throw std::runtime_error("no run directory (--out DIR)");
  const fs::path dir = fs::path(options.out_dir);
  std::error_code ec;
  if (options.resume) {
    const fs::path cp = dir / "checkpoint.json";
    if (!fs::exists(cp, ec)) {
      throw std::runtime_error(cp.string() + ": nothing to resume (no checkpoint; run without --resume to start)");
    }
    if (::access(dir.c_str(), W_OK) != 0) {
      throw std::runtime_error(dir.string() + ": cannot resume in this directory (" + std::strerror(errno) + ")");
    }
    lock.Acquire(dir.string());  // before reading: the holder may be rewriting the checkpoint
    RemoveTemporaries(dir);
    *checkpoint = ReadCampaignCheckpoint(cp.string());
    if (checkpoint->value("fingerprint", "") != WriteResolvedCampaign(config, false)) {
      throw std::runtime_error(cp.string() + ": the campaign differs from the one this run was started with (compare " +
                               (dir / "campaign.toml").string() + "); resume needs the same campaign and overrides");
    }
    return dir;
  }
  if (fs::exists(dir, ec) && !(fs::is_directory(dir, ec) && fs::is_empty(dir, ec))) {
    if (const long pid = RunDirectoryLock::Holder(dir.string())) {
      throw std::runtime_error(dir.string() + ": in use by process " + std::to_string(pid) +
                               " (another flctune run holds " + (dir / ".lock").string() + "); not replaced, even with --force");
    }
    if (!options.force) {
      throw std::runtime_error(dir.string() + ": exists; use --force to replace it or --resume to continue it");
    }
  }
  CheckWritableParent(dir);
  if (!dir.parent_path().empty()) fs::create_directories(dir.parent_path(), ec);
  const fs::path tmp = fs::path(dir.string() + ".tmp-" + std::to_string(static_cast<long>(::getpid())));
  fs::remove_all(tmp, ec);
  if (!fs::create_directory(tmp, ec)) {
    throw std::runtime_error(dir.string() + ": cannot create the run directory (" + tmp.string() + ": " + ec.message() + ")");
  }
  try {
    Write(tmp, "campaign.toml", WriteResolvedCampaign(config, true));
    if (options.parallelism == Parallelism::kIslands) fs::create_directory(tmp / "islands");
    lock.Acquire(tmp.string());  // the lock is on the file, so it moves with the rename
    if (fs::exists(dir)) fs::remove_all(dir);
    fs::rename(tmp, dir);
  } catch (const std::exception& e) {
    lock.Release();
    fs::remove_all(tmp, ec);
    throw std::runtime_error(dir.string() + ": cannot create the run directory: " + e.what());
  }
  return dir;
}

nlohmann::json ParallelJson(Parallelism p, int islands) {
  return {{"mode", ToString(p)}, {"islands", p == Parallelism::kIslands ? islands : 1}};
}

void CheckResumable(const nlohmann::json& checkpoint, const fs::path& path, Parallelism parallelism, int islands,
                    const std::string& campaign_file) {
  const nlohmann::json parallel = checkpoint.is_object() && checkpoint.contains("parallel") ? checkpoint.at("parallel")
                                                                                              : nlohmann::json();
  const bool was_islands = StringField(parallel, "mode") == "islands";
  const long long was_count = was_islands ? IntegerField(parallel, "islands", 0) : 1;
  const bool is_islands = parallelism == Parallelism::kIslands;
  if (was_islands == is_islands && (!is_islands || was_count == islands)) return;
  const std::string how = was_islands ? "mpirun -np " + std::to_string(was_count) + " flctune tune " + campaign_file +
                                            " --islands --resume ..."
                                      : "flctune tune " + campaign_file + " --resume ... (or with --master-worker)";
  const std::string what = was_islands ? "an island run of " + std::to_string(was_count) + " islands"
                                       : "a single-population run";
  const std::string now = is_islands ? std::to_string(islands) + " islands" : std::string("one population");
  throw std::runtime_error(path.string() + ": written by " + what + "; this run has " + now +
                           " (the islands' states cannot be split or merged); resume it with: " + how);
}

namespace {

std::string Hex(double v) { return opt::EncodeDouble(v); }
nlohmann::json Num(double v) {
  if (std::isnan(v)) return nullptr;
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return v;
}

std::string ReportMarkdown(const CampaignConfig& c, const CampaignInputs& in, const TuneResult& r,
                           const std::vector<std::string>& mf_files, bool constants, int trajectories,
                           const std::string& comparison_md, bool generalisation) {
  std::ostringstream o;
  o << "# Campaign `" << c.name << "`\n\n";
  if (!c.description.empty()) o << c.description << "\n\n";
  o << "- template: `" << fs::path(c.template_path).filename().string() << "` (" << in.codec.dimension()
    << " genes tuned)\n";
  o << "- method: " << opt::ToString(c.optimizer.method) << ", seed " << c.seed << ", " << r.generations
    << " generations, " << r.evaluations << " training evaluations\n";
  o << "- scenarios: train `" << c.train.spec << "` (" << in.train.size() << "), validation `" << c.validation.spec
    << "` (" << in.validation.size() << "), test `" << c.test.spec << "` (" << in.test.size() << ")\n";
  o << "- fitness: " << ToString(c.fitness.aggregate) << " episode cost over the training scenarios"
    << (c.fitness.aggregate == CostAggregate::kCvar ? " (alpha " + std::to_string(c.fitness.cvar_alpha) + ")" : "") << "\n";
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "- validation cost: template %.4f, best %.4f (found at generation %d); the reported controller is "
                "the validation-best genome\n",
                r.template_validation_cost, r.best_validation_cost, r.best_generation);
  o << buf << "\n";
  o << "## Result on the test set (scenarios never used in tuning)\n\n" << comparison_md << "\n";
  o << "## Convergence\n\n![convergence](convergence.svg)\n\n";
  if (generalisation) {
    o << "Training best, validation of the incumbent and, computed at the end, the test cost of each generation's "
         "incumbent (`generalisation.csv`): where validation and test rise while training falls, the search fits the "
         "training scenarios only.\n\n";
  }
  o << "## Membership functions before and after\n\n";
  for (const std::string& f : mf_files) o << "![" << f << "](" << f << ")\n\n";
  if (constants) o << "![constants](constants.svg)\n\n";
  if (trajectories > 0) {
    o << "## Trajectories on test scenarios (hand-made vs tuned)\n\n";
    for (int k = 0; k < trajectories; ++k) o << "![trajectory " << k << "](trajectory_" << k << ".svg)\n\n";
  }
  o << "## Files\n\n"
       "- `best.fll`, `best.fis`, `best.fcl`, `best.json`: the tuned rule set (fuzzylite, MATLAB, IEC 61131-7, flctune JSON)\n"
       "- `best_genome.json`: the genes with names, exact values in `hex`\n"
       "- `log.csv`: generation, evaluations, best, mean, std, validation of the incumbent, elapsed_s\n";
  if (generalisation) o << "- `generalisation.csv`: generation, best, validation, test cost of the generation's incumbent\n";
  o << ""
       "- `comparison.md`, `comparison.json`: the test-set comparison with per-episode results\n"
       "- `checkpoint.json`: optimizer state and campaign bookkeeping (`--resume`)\n"
       "- `campaign.toml`: the campaign as resolved (every default filled in)\n";
  if (r.islands > 1) {
    o << "- `islands.csv`, `migrations.csv`: per-island statistics and every migration (" << r.islands
      << " islands, " << r.migrations << " accepted migrants); `islands/`: each island's checkpoint\n";
  }
  return o.str();
}


// best.* (every rule-set format), best_controller.toml and best_genome.json.
void WriteTunedController(const CampaignConfig& c, const CampaignInputs& in, const fs::path& dir,
                          const Bookkeeping& book, const core::Engine& tuned,
                          const sim::PipelineOptions& tuned_pipeline) {
  core::Engine tuned_named = tuned;
  Write(dir, "best.fll", core::WriteRuleSet(tuned_named, core::RuleSetFormat::kFll));
  Write(dir, "best.json", core::WriteRuleSet(tuned_named, core::RuleSetFormat::kJson));
  Write(dir, "best.fcl", core::WriteRuleSet(tuned_named, core::RuleSetFormat::kFcl));
  try {
    Write(dir, "best.fis", core::WriteRuleSet(tuned_named, core::RuleSetFormat::kFis));
  } catch (const std::invalid_argument& e) {
    // FIS cannot hold every rule (fis.hpp); say so instead of failing the run.
    Write(dir, "best.fis.txt", std::string("best.fis not written: ") + e.what() + "\n");
  }
  Write(dir, "best_controller.toml",
        WriteControllerToml("tuned by flctune campaign '" + c.name + "' from " + c.template_path, "best.fll",
                            tuned_pipeline));
  Write(dir, "best_genome.json",
        BestGenomeJson(in.codec.names(), book.best_genome, book.best_validation, book.best_training, book.best_generation));
}

// The template and the tuned controller on the test set, the first
// `traced` episodes of each traced for the trajectory plots.
Comparison CompareOnTest(const CampaignConfig& c, const CampaignInputs& in, const core::Engine& tuned,
                         const sim::PipelineOptions& tuned_pipeline, int traced) {
  CompareOptions co;
  co.robot = c.robot;
  co.sensor = c.sensor;
  co.world = c.world;
  co.odometry = c.odometry;
  co.sensor_noise = c.fitness.sensor_noise;
  co.seed = NoiseSeed(c.seed, NoisePurpose::kTest);
  co.threads = c.threads;
  co.weights = c.fitness.weights;
  co.traced_scenarios = static_cast<std::size_t>(std::max(0, traced));
  return Compare({{"hand-made", in.template_engine, in.template_pipeline}, {"tuned", tuned, tuned_pipeline}}, in.test,
                 c.test.spec, co);
}

// mf_<variable>.svg for every tuned input (their names returned) and
// constants.svg when constants are tuned.
std::vector<std::string> WriteTunedPlots(const CampaignConfig& c, const CampaignInputs& in, const fs::path& dir,
                                         const core::Engine& tuned) {
  std::vector<std::string> mf_files;
  for (const core::BreakpointGroup& g : c.spec.breakpoints) {
    for (const std::string& v : g.variables) {
      if (in.template_engine.FindInput(v) < 0) continue;
      const std::string f = "mf_" + v + ".svg";
      Write(dir, f, MembershipSvg(in.template_engine, tuned, v));
      mf_files.push_back(f);
    }
  }
  std::vector<std::string> constant_outputs;
  for (const core::ConstantGroup& g : c.spec.constants) constant_outputs.push_back(g.output);
  if (!constant_outputs.empty()) Write(dir, "constants.svg", ConstantsSvg(in.template_engine, tuned, constant_outputs));
  return mf_files;
}

// trajectory_<k>.svg: the hand-made and the tuned controller's traced test
// episodes k (the comparison's own, CompareOnTest).
void WriteTrajectories(const CampaignInputs& in, const fs::path& dir, const Comparison& comparison, int trajectories) {
  for (int k = 0; k < trajectories; ++k) {
    const std::size_t s = static_cast<std::size_t>(k);
    std::vector<TrajectoryTrace> traces;
    for (std::size_t which = 0; which < 2; ++which) {
      const ControllerRow& row = comparison.rows[which];
      traces.push_back(TrajectoryTrace{which == 0 ? "hand-made" : "tuned", which == 0 ? "#7f7f7f" : "#1f77b4",
                                       row.traces[s], row.results[s]});
    }
    Write(dir, "trajectory_" + std::to_string(k) + ".svg", TrajectorySvg(in.test[s], traces));
  }
}

nlohmann::json SummaryJson(const CampaignConfig& c, const CampaignInputs& in, const Bookkeeping& book,
                           const TuneResult& result, double training_best, std::uint64_t session_start_evals,
                           double compare_s, const nlohmann::json& parallel) {
  nlohmann::json s;
  s["format"] = "flctune-campaign-summary";
  s["version"] = 1;
  s["name"] = c.name;
  s["method"] = opt::ToString(c.optimizer.method);
  s["seed"] = c.seed;
  s["genes"] = in.codec.dimension();
  s["termination"] = result.finished_before ? std::string("finished earlier (outputs rewritten)")
                                            : opt::ToString(result.summary.termination);
  s["optimizer_message"] = result.summary.message;
  s["generations"] = result.generations;
  s["evaluations"] = result.evaluations;
  s["training_best_cost"] = Num(training_best);
  s["template_validation_cost"] = Num(book.template_validation);
  s["best_validation_cost"] = Num(book.best_validation);
  s["best_training_cost"] = Num(book.best_training);
  s["best_generation"] = book.best_generation;
  const auto& rows = result.comparison.rows;
  if (rows.size() == 2 && !result.comparison.tests.empty()) {
    s["test"] = {{"episodes", rows[0].episodes},
                 {"handmade_success_rate", rows[0].success.estimate},
                 {"tuned_success_rate", rows[1].success.estimate},
                 {"handmade_mean_cost", rows[0].mean_cost},
                 {"tuned_mean_cost", rows[1].mean_cost},
                 {"wilcoxon_p", result.comparison.tests[0].cost.p_value},
                 {"mcnemar_p", result.comparison.tests[0].success.p_value},
                 {"wilcoxon_p_holm", result.comparison.tests[0].cost_p_adjusted},
                 {"mcnemar_p_holm", result.comparison.tests[0].success_p_adjusted},
                 {"tuned_better", result.comparison.tests[0].second_better},
                 {"verdict", result.comparison.tests[0].verdict}};
  }
  const ObjectiveStats& st = result.stats;
  s["session"] = {{"wall_s", result.total_s},
                  {"episodes", st.episodes},
                  {"rollout_s", st.rollout_s},
                  {"decode_s", st.decode_s},
                  {"objective_s", st.total_s},
                  {"compare_s", compare_s},
                  {"training_evaluations_per_s",
                   result.total_s > 0 ? static_cast<double>(result.evaluations - session_start_evals) / result.total_s : 0.0},
                  {"share_outside_rollouts",
                   result.total_s > 0 ? 1.0 - (st.rollout_s + compare_s) / result.total_s : 0.0}};
  s["parallel"] = parallel;
  return s;
}

}  // namespace

void WriteOutputs(const CampaignConfig& c, const CampaignInputs& in, const NavigationObjective& objective,
                  const fs::path& dir, const TuneOptions& options, const Bookkeeping& book, double training_best,
                  std::uint64_t session_start_evals, const nlohmann::json& parallel,
                  std::chrono::steady_clock::time_point t0, TuneResult& result) {
  book.Report(result);
  // A stop signal (SIGINT/SIGTERM) during the outputs ends the run here as
  // interrupted: the checkpoint is already marked finished, so --resume
  // writes every output again from it. Each file is written atomically, so
  // none is ever half-written.
  const auto stopped = [&] {
    if (!options.stop || !options.stop->load()) return false;
    result.status = TuneStatus::kInterrupted;
    return true;
  };
  const auto status = [&](const char* what) {
    if (options.status) options.status(what);
  };
  if (stopped()) return;
  status("writing the tuned rule set");
  const core::Engine tuned = in.codec.Decode(book.best_genome);
  const sim::PipelineOptions tuned_pipeline = in.codec.DecodePipeline(book.best_genome);
  WriteTunedController(c, in, dir, book, tuned, tuned_pipeline);

  status("comparing hand-made vs tuned on the test set");
  const int trajectories = std::min<int>(c.report_trajectories, static_cast<int>(in.test.size()));
  const auto tc = std::chrono::steady_clock::now();
  result.comparison = CompareOnTest(c, in, tuned, tuned_pipeline, trajectories);
  const double compare_s = Since(tc);
  if (stopped()) return;
  const std::string comparison_md = ComparisonMarkdown(result.comparison);
  Write(dir, "comparison.md", comparison_md);
  Write(dir, "comparison.json", ComparisonJson(result.comparison).dump(1) + "\n");

  if (stopped()) return;
  status("evaluating each generation's incumbent on the test set");
  const std::vector<double> test_costs = IncumbentTestCosts(c, in, objective, book);
  if (stopped()) return;
  const bool generalisation = !book.row_incumbent.empty() && book.row_incumbent.size() == book.log.size();
  if (generalisation) Write(dir, "generalisation.csv", GeneralisationCsv(book.log, test_costs));
  status("writing the report");
  Write(dir, "convergence.svg", ConvergenceSvg(book.log, generalisation ? test_costs : std::vector<double>{}));
  const std::vector<std::string> mf_files = WriteTunedPlots(c, in, dir, tuned);
  WriteTrajectories(in, dir, result.comparison, trajectories);
  if (stopped()) return;
  result.stats = objective.stats();
  result.total_s = Since(t0);
  Write(dir, "report.md", ReportMarkdown(c, in, result, mf_files, !c.spec.constants.empty(), trajectories, comparison_md,
                                          generalisation));
  Write(dir, "summary.json",
        SummaryJson(c, in, book, result, training_best, session_start_evals, compare_s, parallel).dump(1) + "\n");
}

}  // namespace internal

NavigationObjective MakeObjective(const CampaignConfig& c, const CampaignInputs& in) {
  ObjectiveSetup setup;
  setup.codec = std::make_shared<const ControllerCodec>(in.codec);
  setup.train = in.train;
  setup.robot = c.robot;
  setup.sensor = c.sensor;
  setup.world = c.world;
  setup.odometry = c.odometry;
  setup.fitness = c.fitness;
  setup.seed = c.seed;
  setup.threads = c.threads;
  return NavigationObjective(setup);
}

namespace {

using namespace internal;

// What a master–worker run adds to the single-process run on rank 0.
struct Distribution {
  std::function<void()> search_done;        // called once no training batch follows (release the workers)
  std::function<nlohmann::json()> describe; // summary.json's "parallel" object
};

// The single-process run; with kMasterWorker, rank 0's part of it (its
// training batches are evaluated over all ranks).
class SinglePopulation final : public PopulationRun {
 public:
  SinglePopulation(const CampaignConfig& c, const CampaignInputs& in, const fs::path& dir,
                   const nlohmann::json& checkpoint, opt::Problem& problem, const NavigationObjective& objective,
                   const Distribution& distribution, Parallelism parallelism, Bookkeeping& book)
      : c_(c), in_(in), dir_(dir), problem_(problem), objective_(objective), distribution_(distribution),
        parallelism_(parallelism), book_(book), validation_seed_(NoiseSeed(c.seed, NoisePurpose::kValidation)),
        fingerprint_(WriteResolvedCampaign(c, false)), state_(Start(c, in, dir, checkpoint, objective, book)) {
    if (checkpoint.is_null()) StartWithTemplate(objective, in, validation_seed_, book);
  }

  opt::Summary Search(const opt::IslandObserver& generation) override {
    return opt::Optimize(problem_, state_, c_.optimizer,
                         [&](const opt::GenerationRecord& rec) { return generation(rec, nullptr); });
  }
  void SearchDone() override {
    if (distribution_.search_done) distribution_.search_done();  // no training evaluation follows
    if (!write_error_.empty()) throw std::runtime_error(write_error_);
  }
  LogRow Record(const opt::GenerationRecord& rec, const opt::MigrationReport*) override {
    book_.RecordIncumbent(state_.best_x());
    return LogRow{rec.generation, rec.evaluations, rec.best_f, rec.mean_f, rec.std_f, kNaN, rec.elapsed_s};
  }
  double ValidateIncumbents(int generation) override {
    return Consider(state_.best_x(), state_.best_f(), generation);
  }
  bool WriteGenerationCheckpoint() override {
    try {
      WriteLogCsv(dir_, book_.log);
      WriteCheckpoint();
      return true;
    } catch (const std::exception& e) {
      // A full disk or a vanished mount: stop here and say so as it is (the
      // previous checkpoint is intact), not as an optimizer failure.
      write_error_ = e.what();
      return false;
    }
  }
  void ValidateEndCandidates(const opt::Summary& summary) override {
    // With reevaluate_start the end refinement's point is a candidate even
    // when its training value did not beat the stored (luckier) best.
    if (c_.optimizer.nlopt.reevaluate_start && !summary.refined_x.empty()) {
      Consider(summary.refined_x, summary.refined_f, state_.generation());
    }
  }
  void WriteFinishedCheckpoint() override {
    WriteCheckpoint();
    WriteLogCsv(dir_, book_.log);
  }
  bool started() const override { return state_.started(); }
  int generation() const override { return state_.generation(); }
  std::uint64_t Evaluations() override { return state_.evaluations(); }
  double TrainingBest() const override { return state_.started() ? state_.best_f() : kNaN; }
  nlohmann::json Parallel(const TuneResult&) override {
    return distribution_.describe ? distribution_.describe() : ParallelJson(parallelism_, 1);
  }

  // Before this session.
  std::uint64_t SessionStartEvaluations() const { return state_.started() ? state_.evaluations() : 0; }

 private:
  static opt::PopulationState Start(const CampaignConfig& c, const CampaignInputs& in, const fs::path& dir,
                                    const nlohmann::json& checkpoint, const NavigationObjective& objective,
                                    Bookkeeping& book) {
    if (!checkpoint.is_null()) {
      book = ResumeBookkeeping(dir, checkpoint.at("campaign"));
      opt::PopulationState resumed = opt::PopulationState::FromJson(checkpoint.at("optimizer"), book.earlier_generations);
      book.earlier_generations = {};
      return resumed;
    }
    opt::Batch initial;
    if (c.seed_with_template) initial.push_back(in.codec.template_genome());
    return opt::StartState(c.optimizer, objective.bounds(), initial);
  }
  double Consider(const std::vector<double>& genome, double training, int generation) {
    const double cost = Validate(objective_, in_, validation_seed_, genome, book_.cache);
    book_.Consider(genome, cost, training, generation);
    return cost;
  }
  void WriteCheckpoint() {
    nlohmann::json j = CheckpointHeader(c_, fingerprint_, state_.generation());
    j["evaluations"] = state_.evaluations();
    WriteCampaignCheckpoint(dir_, std::move(j), book_, state_.history(),
                            [&](std::size_t from) { return state_.ToJson(from); });
  }

  const CampaignConfig& c_;
  const CampaignInputs& in_;
  const fs::path& dir_;
  opt::Problem& problem_;
  const NavigationObjective& objective_;
  const Distribution& distribution_;
  Parallelism parallelism_;
  Bookkeeping& book_;
  std::uint64_t validation_seed_;
  std::string fingerprint_;
  opt::PopulationState state_;
  std::string write_error_;  // a failed write of the generation step, if any
};

TuneResult RunSingle(const CampaignConfig& c, const CampaignInputs& in, const TuneOptions& options, const fs::path& dir,
                     const nlohmann::json& checkpoint, opt::Problem& problem, const NavigationObjective& objective,
                     const Distribution& distribution = {}) {
  const auto t0 = std::chrono::steady_clock::now();
  TuneResult result;
  result.run_dir = dir.string();
  Bookkeeping book;
  SinglePopulation run(c, in, dir, checkpoint, problem, objective, distribution, options.parallelism, book);
  return RunPopulation(c, in, options, objective, dir, book, run, run.SessionStartEvaluations(), t0, std::move(result));
}

TuneResult RunSinglePopulation(const CampaignConfig& config, const CampaignInputs& inputs, const TuneOptions& options) {
  const bool distributed = options.parallelism == Parallelism::kMasterWorker && options.comm && options.comm->size() > 1;
  nlohmann::json checkpoint;  // null for a fresh run
  fs::path dir;
  RunDirectoryLock lock;  // held until the run returns
  auto prepare = [&] {
    dir = PrepareRunDirectory(config, options, &checkpoint, lock);
    if (!checkpoint.is_null()) CheckResumable(checkpoint, dir / "checkpoint.json", options.parallelism, 1, config.file);
  };
  const NavigationObjective objective = MakeObjective(config, inputs);
  opt::Problem local(objective, "navigation");
  local.set_threads(config.threads);
  if (!distributed) {
    prepare();
    return RunSingle(config, inputs, options, dir, checkpoint, local, objective);
  }
  opt::TimedCommunicator comm(*options.comm);
  Agreed(comm, comm.rank() == 0, prepare);
  if (comm.rank() != 0) {
    opt::ServeEvaluations(local, comm);
    TuneResult r;
    r.writer = false;
    r.run_dir = options.out_dir;
    return r;
  }
  opt::Problem problem = opt::DistributedProblem(local, comm);
  // The workers are released as soon as no training batch is left (the
  // outputs and the test comparison run on rank 0). An exception before
  // that ends the job in the caller (Abort), or the workers would wait.
  Distribution d;
  double search_s = 0.0;
  const auto t0 = std::chrono::steady_clock::now();
  d.search_done = [&] {
    opt::ReleaseWorkers(comm);
    search_s = Since(t0);
  };
  d.describe = [&] {
    nlohmann::json j = ParallelJson(Parallelism::kMasterWorker, 1);
    j["ranks"] = comm.size();
    j["search_s"] = search_s;
    j["rank0_in_collectives_s"] = comm.seconds();
    j["collective_calls"] = comm.calls();
    j["doubles_broadcast"] = comm.doubles_sent();
    return j;
  };
  return RunSingle(config, inputs, options, dir, checkpoint, problem, objective, d);
}

}  // namespace

const char* ToString(Parallelism p) {
  switch (p) {
    case Parallelism::kSingle: return "single";
    case Parallelism::kIslands: return "islands";
    case Parallelism::kMasterWorker: return "master-worker";
  }
  return "single";
}

std::string BestGenomeJson(const std::vector<std::string>& names, const std::vector<double>& genome,
                           double validation_cost, double training_cost, int generation) {
  nlohmann::json genes = nlohmann::json::array();
  for (std::size_t i = 0; i < genome.size(); ++i) {
    genes.push_back({{"name", i < names.size() ? names[i] : "gene" + std::to_string(i)},
                     {"value", genome[i]},
                     {"hex", Hex(genome[i])}});
  }
  nlohmann::json j;
  j["format"] = "flctune-genome";
  j["version"] = 1;
  j["genes"] = genes;
  j["validation_cost"] = Hex(validation_cost);
  j["training_cost"] = Hex(training_cost);
  j["generation"] = generation;
  return j.dump(1) + "\n";
}

TuneResult RunCampaign(const CampaignConfig& config, const CampaignInputs& inputs, const TuneOptions& options) {
  if (options.parallelism != Parallelism::kSingle && options.comm == nullptr) {
    throw std::invalid_argument(std::string("TuneOptions: parallelism ") + ToString(options.parallelism) +
                                " needs a communicator (comm)");
  }
  if (config.optimizer.method == opt::Method::kNsga2 && !config.fitness.objectives.empty()) {
    return RunFrontCampaign(config, inputs, options);
  }
  if (options.parallelism == Parallelism::kIslands) return RunIslands(config, inputs, options);
  return RunSinglePopulation(config, inputs, options);
}

}  // namespace flctune::apps
