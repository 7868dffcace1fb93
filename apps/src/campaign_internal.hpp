// Private parts of the campaign (campaign.hpp) shared by the single-process
// and master–worker run (campaign.cpp) and the island run (campaign_islands.cpp).
#pragma once

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "flctune/apps/campaign.hpp"
#include "flctune/apps/run_directory.hpp"
#include "flctune/base/atomic_file.hpp"
#include "flctune/optimizers/islands.hpp"
#include "flctune/optimizers/memetic.hpp"
#include "run_history.hpp"

namespace flctune::apps::internal {

namespace fs = std::filesystem;

inline constexpr const char* kCheckpointFormat = "flctune-campaign-checkpoint";
// 2: the per-generation records are in history.jsonl (run_history.hpp);
// version 1 held them all and is still read.
inline constexpr int kCheckpointVersion = 2;

// j[key] when j is an object holding a string (an integer) there, else
// `otherwise`. For reading files that may be damaged or foreign: nlohmann's
// value() throws type_error when the stored type differs, which escaped as
// an undocumented exception (fuzz_checkpoint: {"format":0e400}).
inline std::string StringField(const nlohmann::json& j, const char* key, const std::string& otherwise = "") {
  if (!j.is_object()) return otherwise;
  const auto it = j.find(key);
  return it != j.end() && it->is_string() ? it->get<std::string>() : otherwise;
}
inline long long IntegerField(const nlohmann::json& j, const char* key, long long otherwise) {
  if (!j.is_object()) return otherwise;
  const auto it = j.find(key);
  return it != j.end() && it->is_number_integer() ? it->get<long long>() : otherwise;
}
inline constexpr const char* kIslandCheckpointFormat = "flctune-island-checkpoint";
inline const double kNaN = std::numeric_limits<double>::quiet_NaN();

inline double Since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// One island's statistics after one generation (islands.csv).
struct IslandRow {
  int generation = 0;
  int island = 0;
  std::uint64_t evaluations = 0;
  double best = 0.0, mean = 0.0, std = 0.0, diversity = 0.0;
};
// One island's side of one migration (migrations.csv).
struct MigrationRow {
  int generation = 0;
  int island = 0;
  std::vector<int> sources;
  int received = 0, accepted = 0;
  double best_received = 0.0;
};

// The validation cache of one population: the last genome validated and its
// cost (an unchanged incumbent is not re-run).
struct ValidationCache {
  std::vector<double> genome;
  double cost = kNaN;
};

// The campaign's own state next to the optimizer's: what a resume needs to
// continue to the same result. In an island run every rank holds the same
// copy (it is built from gathered values only); rank 0 writes it.
struct Bookkeeping {
  double template_validation = kNaN;
  std::vector<double> best_genome;  // validation-best so far
  double best_validation = std::numeric_limits<double>::infinity();
  double best_training = kNaN;
  int best_generation = -1;
  ValidationCache cache;            // single population (islands keep theirs in the island file)
  std::vector<LogRow> log;
  // Single-population runs: the incumbent of each log row, as an index into
  // the distinct incumbents (first-seen order), for their test costs at the
  // end (generalisation.csv). Empty in island runs and old checkpoints.
  std::vector<std::vector<double>> incumbents;
  std::vector<int> row_incumbent;
  std::vector<IslandRow> island_log;    // island runs only
  std::vector<MigrationRow> migrations; // island runs only
  bool finished = false;
  // Island runs, set when finished (the island files keep the states of the
  // last generation, before the end refinements): the archipelago's
  // training best, its island, and the evaluations of all islands.
  double champion_f = kNaN;
  int champion_island = -1;
  std::uint64_t archipelago_evaluations = 0;
  // The records above that are in DIR/history.jsonl (run_history.hpp); the
  // checkpoint holds only the rest.
  HistoryMark history;
  // On a resume, the optimizer records read from history.jsonl, for the
  // optimizer state's FromJson (then released).
  std::vector<opt::GenerationRecord> earlier_generations;

  // A validated genome: kept when strictly better than the best so far (so
  // ties keep the earlier one).
  void Consider(const std::vector<double>& genome, double cost, double training, int generation);

  // Records the incumbent of the log row just added.
  void RecordIncumbent(const std::vector<double>& genome);

  // Copies the reported genome and costs into a result.
  void Report(TuneResult& result) const {
    result.best_genome = best_genome;
    result.best_validation_cost = best_validation;
    result.template_validation_cost = template_validation;
    result.best_generation = best_generation;
  }

  // The checkpoint's "campaign" object: the scalars, the history mark and
  // the records after it. Call AppendHistory first, so that the records
  // already in history.jsonl are not written twice.
  nlohmann::json ToJson() const;
  // Reads what ToJson wrote, or a version-1 object, which holds every record
  // and no mark. The records of history.jsonl are added by ReadHistory.
  static Bookkeeping FromJson(const nlohmann::json& j);
};

// The checkpoint of a campaign run: appends the new records of `book` and of
// the optimizer's `generations` to history.jsonl, then writes `j` with
// j["campaign"] = book.ToJson() and, when `optimizer_json` is given,
// j["optimizer"] = optimizer_json(records in history.jsonl) as
// DIR/checkpoint.json (opt::WriteCheckpointAtomic). Throws std::runtime_error
// naming the file on an I/O error; the previous checkpoint is then intact.
void WriteCampaignCheckpoint(const fs::path& dir, nlohmann::json j, Bookkeeping& book,
                             const std::vector<opt::GenerationRecord>& generations = {},
                             const std::function<nlohmann::json(std::size_t)>& optimizer_json = nullptr);

// Bookkeeping::FromJson of a resumed checkpoint's "campaign", with the
// records of DIR/history.jsonl (ReadHistory).
Bookkeeping ResumeBookkeeping(const fs::path& dir, const nlohmann::json& campaign);

// Writes DIR/log.csv (LogCsv) atomically, in pieces.
void WriteLogCsv(const fs::path& dir, const std::vector<LogRow>& log);

// Writes DIR/name atomically: `header`, then format(row) for every row, in
// pieces (a long run's log is never built as one string).
template <class Row, class Format>
void WriteCsv(const fs::path& dir, const std::string& name, const std::string& header, const std::vector<Row>& rows,
              Format&& format) {
  WriteFileAtomicWith((dir / name).string(), [&](const auto& write) {
    std::string piece = header;
    for (const Row& r : rows) {
      piece += format(r);
      if (piece.size() >= 65536) write(piece.data(), piece.size()), piece.clear();
    }
    write(piece.data(), piece.size());
  });
}

// Validation cost of `genome` on the validation set with the fixed
// validation noise, through `cache`.
double Validate(const NavigationObjective& objective, const CampaignInputs& in, std::uint64_t validation_seed,
                const std::vector<double>& genome, ValidationCache& cache);

// The test-set cost (fitness aggregate, the test noise seed) of each log
// row's incumbent, each distinct incumbent run once in one batch; NaN for
// every row when the incumbents were not recorded (island runs).
std::vector<double> IncumbentTestCosts(const CampaignConfig& c, const CampaignInputs& in,
                                       const NavigationObjective& objective, const Bookkeeping& book);

// The progress line's numbers after `generation`: evaluations counted since
// `session_start_evals`, the pace of this session's `session_generations`.
TuneProgress MakeProgress(const CampaignConfig& c, int generation, double best, double validation_best,
                          std::uint64_t evaluations, std::uint64_t session_start_evals, int session_generations,
                          std::chrono::steady_clock::time_point t0);

// Writes DIR/name atomically.
void Write(const fs::path& dir, const std::string& name, const std::string& text);

// Step 0 of campaign.hpp: a fresh run directory (with campaign.toml) or the
// checkpoint of a run to resume (`*checkpoint`, else null). Throws
// std::runtime_error naming the path and what to do: a parent that cannot
// be written, a directory another run holds (`lock`, run_directory.hpp;
// held on return until the caller releases it), a checkpoint that
// ReadCampaignCheckpoint refuses (a ParseError).
fs::path PrepareRunDirectory(const CampaignConfig& config, const TuneOptions& options, nlohmann::json* checkpoint,
                             RunDirectoryLock& lock);

// The `parallel` object of a checkpoint ({"mode", "islands"}); a checkpoint
// without one is a single-population run (single or master–worker).
nlohmann::json ParallelJson(Parallelism p, int islands);
// Throws std::runtime_error when `checkpoint` was written by a run that
// `parallelism` with `islands` ranks cannot continue (says how to resume it).
void CheckResumable(const nlohmann::json& checkpoint, const fs::path& path, Parallelism parallelism, int islands,
                    const std::string& campaign_file);

// Step 4: fills result's generations..best_generation from `book`, then
// writes best.*, best_genome.json, comparison.*, plots, report.md and
// summary.json (`parallel` goes into summary.json as is).
void WriteOutputs(const CampaignConfig& c, const CampaignInputs& in, const NavigationObjective& objective,
                  const fs::path& dir, const TuneOptions& options, const Bookkeeping& book, double training_best,
                  std::uint64_t session_start_evals, const nlohmann::json& parallel,
                  std::chrono::steady_clock::time_point t0, TuneResult& result);

// Runs `body` where `run_here` holds and tells every rank whether it threw,
// so that all ranks leave together (nobody waits in a collective for a rank
// that gave up): every rank then throws StartError, with the message on the
// lowest rank that failed and "" on the others (one message, not N copies).
template <class F>
void Agreed(opt::Communicator& comm, bool run_here, F&& body) {
  std::string error;
  bool failed = false;
  if (run_here) {
    try {
      body();
    } catch (const std::exception& e) {
      failed = true;
      error = e.what();
    }
  }
  const std::vector<double> all = comm.AllGather({failed ? 1.0 : 0.0});
  for (int r = 0; r < comm.size(); ++r) {
    if (all[static_cast<std::size_t>(r)] != 0.0) throw StartError(r == comm.rank() ? error : std::string());
  }
}

// A fresh run's bookkeeping: the template is the first candidate (the
// tuned controller must beat it on validation to be reported at all).
void StartWithTemplate(const NavigationObjective& objective, const CampaignInputs& in, std::uint64_t validation_seed,
                       Bookkeeping& book);

// The keys every checkpoint.json has: format, version, fingerprint, method,
// generation.
nlohmann::json CheckpointHeader(const CampaignConfig& c, const std::string& fingerprint, int generation);

// What differs between the two kinds of campaign run: one population
// (single process or master–worker, campaign.cpp) and one island of an
// archipelago (one per rank, campaign_islands.cpp). RunPopulation does the
// rest, the same for both: after every generation record, validate, log,
// checkpoint, progress and stop; after the search the end candidates, the
// finished checkpoint and the outputs. In an island run every member that
// says "collective" is called on every rank in the same order.
class PopulationRun {
 public:
  virtual ~PopulationRun() = default;
  // Runs the optimizer to its end, calling `generation` after every one.
  virtual opt::Summary Search(const opt::IslandObserver& generation) = 0;
  // Called once after Search (also when the run had finished before and
  // Search was not called).
  virtual void SearchDone() {}
  // The generation's log row (validation NaN); adds the generation's other
  // records to the book (incumbent, island rows, migrations). Collective.
  virtual LogRow Record(const opt::GenerationRecord& rec, const opt::MigrationReport* migration) = 0;
  // Validates the incumbent(s) as of `generation`, keeping the best in the
  // book; returns the log row's validation value. Collective.
  virtual double ValidateIncumbents(int generation) = 0;
  // Writes log.csv (and the other records) and the checkpoint of the
  // generation just logged; false = stop the search (the write failed and
  // SearchDone throws the error). Collective.
  virtual bool WriteGenerationCheckpoint() = 0;
  // A finished search: the candidates its end produced besides the last
  // incumbent (an end refinement's start point), validated.
  virtual void ValidateEndCandidates(const opt::Summary& /*summary*/) {}
  // A finished search: what the finished checkpoint keeps besides the
  // bookkeeping (the archipelago's champion). Collective.
  virtual void RecordEnd() {}
  // Writes log.csv and the checkpoint marked finished.
  virtual void WriteFinishedCheckpoint() = 0;
  virtual bool started() const = 0;
  virtual int generation() const = 0;
  // Training evaluations of the run so far (all islands). Collective.
  virtual std::uint64_t Evaluations() = 0;
  // The training best the outputs report.
  virtual double TrainingBest() const = 0;
  // summary.json's "parallel" object.
  virtual nlohmann::json Parallel(const TuneResult& result) = 0;
};

// Steps 2-4 of campaign.hpp on `run`, from the state it holds (fresh or
// resumed into `book`): `session_start_evals` are the training evaluations
// before this session (all islands), t0 its start. `result` comes with
// run_dir, writer and islands set; step 4 runs where result.writer holds.
TuneResult RunPopulation(const CampaignConfig& c, const CampaignInputs& in, const TuneOptions& options,
                         const NavigationObjective& objective, const fs::path& dir, Bookkeeping& book,
                         PopulationRun& run, std::uint64_t session_start_evals,
                         std::chrono::steady_clock::time_point t0, TuneResult result);

// The island run (campaign_islands.cpp).
TuneResult RunIslands(const CampaignConfig& c, const CampaignInputs& in, const TuneOptions& options);

}  // namespace flctune::apps::internal
