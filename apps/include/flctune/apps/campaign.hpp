// A tuning campaign end to end: optimise, validate, export, compare, report.
//
// RunCampaign(config, inputs, options):
//   0. run directory (before any episode):
//        fresh:   DIR must not exist (or --force); DIR.tmp-<pid> is created,
//                 campaign.toml (resolved) written into it, then it is renamed
//                 to DIR (an old DIR is removed just before, with --force).
//        resume:  DIR/checkpoint.json must exist, pass its checksum and
//                 decode (run_directory.hpp), and its fingerprint (the
//                 resolved campaign without `threads`) must equal this
//                 campaign's; the directory is kept.
//        both:    DIR is locked for the run (DIR/.lock, run_directory.hpp):
//                 a directory another process holds is refused with its pid,
//                 even with --force; an output parent that cannot be written
//                 is refused before anything else.
//   1. validation of the template genome (the hand-made controller), once;
//   2. opt::Optimize (memetic.hpp) on NavigationObjective (objective.hpp),
//      the template genome seeding the initial population; after every
//      generation (the optimizer's Observer):
//        every validate_every generations: the incumbent (best training
//          fitness so far) is evaluated on the validation set with the fixed
//          validation noise (cached: an unchanged incumbent is not re-run);
//          the best-on-validation genome so far is kept (strictly lower cost
//          replaces it, so ties keep the earlier one);
//        log.csv rewritten, the generation's records appended to
//          history.jsonl, checkpoint.json written (opt::WriteCheckpointAtomic:
//          optimizer state + the bookkeeping above + the length and hash of
//          history.jsonl it covers), progress callback;
//        the stop flag (Ctrl-C) set -> the run stops here (kInterrupted).
//   3. the end refinement's point (+nlopt methods) is validated too; a final
//      checkpoint marked finished is written (resuming a finished run only
//      rewrites the outputs);
//   4. outputs of the validation-best genome (all written to temp names and
//      renamed): best.fll, best.fis, best.fcl, best.json, best_genome.json,
//      comparison.md + comparison.json (template vs tuned on the TEST set,
//      compare.hpp, noise NoiseSeed(seed, kTest)), plots (convergence.svg,
//      mf_<variable>.svg, constants.svg, trajectory_<k>.svg), report.md,
//      summary.json. The stop flag is checked between them too: set, the
//      run stops there as kInterrupted (each file is whole, the checkpoint
//      says finished, and a resume writes every output again).
//
// Islands (TuneOptions::parallelism = kIslands, N ranks): every rank runs
// step 2 on its island (opt::RunIsland); the observer step is collective:
//   every validate_every generations every island's incumbent is validated
//   (a changed one only; the work of all of them spread over the ranks,
//   validation scenario s on rank s % N, each keeping its noise key, so the
//   costs are those one process would compute), and the best on validation
//   over all islands is kept (ties: lower island); log.csv holds the
//   archipelago's statistics
//   (evaluations summed, best = min, mean of the island means, pooled std,
//   validation = best of the islands' values), islands.csv each island's,
//   migrations.csv every migration (generation, island, sources, received,
//   accepted, best_received); each rank writes its island's checkpoint, all
//   wait (barrier), then rank 0 writes checkpoint.json, which names the
//   generation every island file of it has: a kill at any point resumes.
// Step 3 validates every island's final incumbent; step 4 runs on rank 0.
// With N = 1 the files are those of the single-process run (plus the csv of
// islands and migrations).
//
// Master–worker (kMasterWorker): rank 0 runs exactly the single-process
// campaign, its training batches evaluated over all ranks; validation and
// the test comparison run on rank 0.
//
// Determinism: best_genome.json, best.* and comparison.json are functions of
// the campaign alone (and of N for islands): identical for any thread count, and a run interrupted
// (SIGINT or SIGKILL) at any point and resumed gives the same bytes as an
// uninterrupted run. log.csv's elapsed_s and summary.json's timings are wall
// clock and differ. A wall-time budget is the one non-replayable stop.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "flctune/apps/campaign_config.hpp"
#include "flctune/apps/compare.hpp"
#include "flctune/apps/objective.hpp"
#include "flctune/apps/report.hpp"
#include "flctune/optimizers/communicator.hpp"
#include "flctune/optimizers/types.hpp"

namespace flctune::apps {

struct TuneProgress {
  int generation = 0;
  int max_generations = 0;
  double best = 0.0;             // training best so far
  double validation_best = 0.0;  // best validation cost so far
  std::uint64_t evaluations = 0;
  double evaluations_per_s = 0.0;  // this session
  double elapsed_s = 0.0;          // this session
  double eta_s = 0.0;              // remaining generations at this session's pace (NaN before one)
};

// How the ranks of an MPI job share one campaign.
enum class Parallelism {
  // One process (TuneOptions::comm is ignored).
  kSingle,
  // One island per rank (opt::RunIsland, the [islands] table): island r's
  // state is checkpointed by rank r in DIR/islands/island-<r>-<g % 2>.json,
  // rank 0 writes everything else. A run resumes with the same rank count only.
  kIslands,
  // Rank 0 runs the single-process algorithm; every training batch is
  // evaluated over all ranks (opt::DistributedProblem). Same results, same
  // files as kSingle: such a run may be resumed by either mode.
  kMasterWorker,
};
const char* ToString(Parallelism p);  // "single", "islands", "master-worker"

struct TuneOptions {
  std::string out_dir;   // the run directory
  bool resume = false;   // continue DIR's checkpoint
  bool force = false;    // replace an existing DIR (fresh runs)
  // Polled after every generation; true = stop cleanly (checkpoint, kInterrupted).
  const std::atomic<bool>* stop = nullptr;
  // Called after every generation from the calling thread; may be empty.
  std::function<void(const TuneProgress&)> progress;
  // Called with a status line ("comparing on the test set...") for long steps; may be empty.
  std::function<void(const std::string&)> status;
  Parallelism parallelism = Parallelism::kSingle;
  // The ranks (every rank calls RunCampaign with the same config and
  // options); required unless kSingle. Must outlive the call.
  opt::Communicator* comm = nullptr;
};

enum class TuneStatus { kFinished, kInterrupted };

struct TuneResult {
  TuneStatus status = TuneStatus::kFinished;
  std::string run_dir;
  opt::Summary summary;               // of this session's optimizer run (empty when resuming a finished run)
  bool finished_before = false;       // the run had finished in an earlier session: this one wrote the outputs only
  std::vector<double> best_genome;    // validation-best
  double best_validation_cost = 0.0;
  double template_validation_cost = 0.0;
  int best_generation = -1;           // generation it was validated at (-1: the template)
  int generations = 0;                // last completed generation
  std::uint64_t evaluations = 0;      // training evaluations (optimizer count)
  Comparison comparison;              // template vs tuned on the test set (kFinished)
  ObjectiveStats stats;               // this session (this rank's evaluations)
  double total_s = 0.0;               // this session, wall clock
  // False on ranks other than 0 of an MPI run: they wrote no outputs and
  // hold only status, generations and evaluations (of their island).
  bool writer = true;
  int islands = 1;                    // islands of the run (kIslands), else 1
  std::uint64_t migrations = 0;       // genomes that migrated and were accepted, all islands (kIslands)
  // Multi-objective runs (front.hpp): what to print instead of the comparison; empty otherwise.
  std::string front_summary;
};

// Thrown on EVERY rank of an MPI run when one rank cannot start it (its run
// directory exists, a checkpoint file is missing, ...): all ranks leave
// together, so the caller may end normally instead of aborting the job.
// what() is the message on the rank that failed and "" on the others (print
// it when not empty).
struct StartError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// See the header comment. Throws std::runtime_error for run-directory
// problems (exists without --force, nothing to resume, fingerprint
// mismatch, I/O errors) BEFORE running anything, and for an optimizer
// failure (with its message).
TuneResult RunCampaign(const CampaignConfig& config, const CampaignInputs& inputs, const TuneOptions& options);

// The campaign's training objective (its codec, training set, robot, sensor,
// physics, odometry, fitness, seed and threads): what RunCampaign optimises,
// for optimisers outside flctune (the tuning benchmark's pagmo adapter).
NavigationObjective MakeObjective(const CampaignConfig& config, const CampaignInputs& inputs);

// best_genome.json: {"format": "flctune-genome", "version": 1, "genes":
// [{"name", "value", "hex"}...], "validation_cost", "training_cost",
// "generation"}; "hex" is the exact double (opt::EncodeDouble).
std::string BestGenomeJson(const std::vector<std::string>& names, const std::vector<double>& genome,
                           double validation_cost, double training_cost, int generation);

}  // namespace flctune::apps
