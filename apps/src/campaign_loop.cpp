// The campaign's generation loop and end of search (campaign.hpp, steps 2-4),
// shared by the single-population and the island run (PopulationRun,
// campaign_internal.hpp).
#include <cmath>
#include <stdexcept>

#include "campaign_internal.hpp"

namespace flctune::apps::internal {

void StartWithTemplate(const NavigationObjective& objective, const CampaignInputs& in, std::uint64_t validation_seed,
                       Bookkeeping& book) {
  book.template_validation = objective.AggregatedCosts({in.codec.template_genome()}, in.validation, validation_seed)[0];
  book.best_genome = in.codec.template_genome();
  book.best_validation = book.template_validation;
  book.best_generation = -1;
}

nlohmann::json CheckpointHeader(const CampaignConfig& c, const std::string& fingerprint, int generation) {
  nlohmann::json j;
  j["format"] = kCheckpointFormat;
  j["version"] = kCheckpointVersion;
  j["fingerprint"] = fingerprint;
  j["method"] = opt::ToString(c.optimizer.method);
  j["generation"] = generation;
  return j;
}

TuneResult RunPopulation(const CampaignConfig& c, const CampaignInputs& in, const TuneOptions& options,
                         const NavigationObjective& objective, const fs::path& dir, Bookkeeping& book,
                         PopulationRun& run, std::uint64_t session_start_evals,
                         std::chrono::steady_clock::time_point t0, TuneResult result) {
  int session_generations = 0;
  const opt::IslandObserver observer = [&](const opt::GenerationRecord& rec, const opt::MigrationReport* migration) {
    const bool stopping = options.stop && options.stop->load();
    LogRow row = run.Record(rec, migration);
    if (rec.generation % c.validate_every == 0 || rec.generation >= c.optimizer.stopping.max_generations) {
      row.validation = run.ValidateIncumbents(rec.generation);
    }
    book.log.push_back(row);
    if (!run.WriteGenerationCheckpoint()) return opt::Decision::kStop;
    ++session_generations;
    if (options.progress && result.writer) {
      options.progress(MakeProgress(c, rec.generation, row.best, book.best_validation, row.evaluations,
                                    session_start_evals, session_generations, t0));
    }
    return stopping ? opt::Decision::kStop : opt::Decision::kContinue;
  };

  result.finished_before = book.finished;
  if (!book.finished) result.summary = run.Search(observer);
  run.SearchDone();
  if (!book.finished) {
    if (result.summary.termination == opt::Termination::kFailure) {
      throw std::runtime_error("optimizer failed: " + result.summary.message);
    }
    if (result.summary.termination == opt::Termination::kUserStop) {
      result.status = TuneStatus::kInterrupted;
    } else {
      run.ValidateEndCandidates(result.summary);
      // The end refinement's point (or the last incumbent) is a candidate too.
      if (run.started()) {
        const double v = run.ValidateIncumbents(run.generation());
        if (!book.log.empty() && std::isnan(book.log.back().validation)) book.log.back().validation = v;
      }
      run.RecordEnd();
      book.finished = true;
      run.WriteFinishedCheckpoint();
    }
  }
  for (const MigrationRow& m : book.migrations) result.migrations += static_cast<std::uint64_t>(m.accepted);
  result.generations = run.generation();
  result.evaluations = run.Evaluations();
  if (result.status == TuneStatus::kInterrupted || !result.writer) {
    book.Report(result);
    result.stats = objective.stats();
    result.total_s = Since(t0);
    return result;
  }
  WriteOutputs(c, in, objective, dir, options, book, run.TrainingBest(), session_start_evals, run.Parallel(result), t0,
               result);
  return result;
}

}  // namespace flctune::apps::internal
