// The island run of a campaign (campaign.hpp, "Islands"): one island per
// rank, a collective observer, per-island checkpoints.
#include <algorithm>
#include <cmath>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "campaign_internal.hpp"
#include "flctune/optimizers/checkpoint.hpp"
#include "flctune/optimizers/islands.hpp"

namespace flctune::apps::internal {

namespace {

// Island r's checkpoint of generation g: two slots per island, alternating,
// so the file of the generation checkpoint.json names survives while the
// next generation's is being written.
fs::path IslandFile(const fs::path& dir, int island, int generation) {
  return dir / "islands" / ("island-" + std::to_string(island) + "-" + std::to_string(generation % 2) + ".json");
}

constexpr const char* kIslandsCsvHeader = "generation,island,evaluations,best,mean,std,diversity\n";
std::string IslandsCsvRow(const IslandRow& r) {
  std::ostringstream o;
  o.precision(17);
  o << r.generation << "," << r.island << "," << r.evaluations << "," << r.best << "," << r.mean << "," << r.std << ","
    << r.diversity << "\n";
  return o.str();
}

constexpr const char* kMigrationsCsvHeader = "generation,island,sources,received,accepted,best_received\n";
std::string MigrationsCsvRow(const MigrationRow& r) {
  std::ostringstream o;
  o.precision(17);
  o << r.generation << "," << r.island << ",";
  for (std::size_t k = 0; k < r.sources.size(); ++k) o << (k ? " " : "") << r.sources[k];
  o << "," << r.received << "," << r.accepted << "," << r.best_received << "\n";
  return o.str();
}

TuneResult Run(const CampaignConfig& c, const CampaignInputs& in, const TuneOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  opt::TimedCommunicator comm(*options.comm);
  const int island = comm.rank();
  const int islands = comm.size();
  const std::string fingerprint = WriteResolvedCampaign(c, false);
  const opt::MemeticOptions method = opt::ForIsland(c.optimizer, island);
  const NavigationObjective objective = MakeObjective(c, in);
  opt::Problem problem(objective, "navigation");
  problem.set_threads(c.threads);
  const std::uint64_t validation_seed = NoiseSeed(c.seed, NoisePurpose::kValidation);
  const std::size_t n = in.codec.dimension();

  // Step 0: rank 0 makes (or checks) the run directory; then every rank
  // reads what it resumes from.
  const fs::path dir(options.out_dir);
  nlohmann::json checkpoint;
  RunDirectoryLock lock;  // rank 0's, held until the run returns
  Agreed(comm, true, [&] {
    if (auto e = opt::Validate(c.islands, InitialBatchSize(c))) throw std::runtime_error(c.file + ": islands: " + *e);
    if (island == 0) PrepareRunDirectory(c, options, &checkpoint, lock);
  });
  Bookkeeping book;
  ValidationCache cache;  // this island's
  std::optional<opt::PopulationState> state;
  Agreed(comm, true, [&] {
    if (!options.resume) return;
    const fs::path cp = dir / "checkpoint.json";
    checkpoint = opt::ReadCheckpoint(cp.string());
    if (StringField(checkpoint, "fingerprint") != fingerprint) {
      throw std::runtime_error(cp.string() + ": the campaign differs from the one this run was started with");
    }
    CheckResumable(checkpoint, cp, Parallelism::kIslands, islands, c.file);
    book = ResumeBookkeeping(dir, checkpoint.at("campaign"));  // every rank reads; only rank 0 appends
    const int generation = checkpoint.at("generation").get<int>();
    const fs::path file = IslandFile(dir, island, generation);
    const nlohmann::json j = opt::ReadCheckpoint(file.string());
    if (StringField(j, "format") != kIslandCheckpointFormat || IntegerField(j, "island", -1) != island ||
        IntegerField(j, "generation", -1) != generation || StringField(j, "fingerprint") != fingerprint) {
      throw std::runtime_error(file.string() + ": not island " + std::to_string(island) + "'s checkpoint of generation " +
                               std::to_string(generation) + " of this campaign (the run directory is incomplete)");
    }
    state = opt::PopulationState::FromJson(j.at("optimizer"));
    cache.genome = opt::DecodeDoubles(j.at("last_genome"), "last_genome");
    cache.cost = opt::DecodeDouble(j.at("last_validation").get<std::string>(), "last_validation");
  });
  if (!state) {
    // Island 0 holds the template, as the single-process run does; the
    // other islands start from their own random populations.
    opt::Batch initial;
    if (c.seed_with_template && island == 0) initial.push_back(in.codec.template_genome());
    state = opt::StartState(method, objective.bounds(), initial);
    // Every rank computes the same template cost (cheaper than a broadcast
    // round trip on one machine, and no rank waits).
    book.template_validation = objective.AggregatedCosts({in.codec.template_genome()}, in.validation, validation_seed)[0];
    book.best_genome = in.codec.template_genome();
    book.best_validation = book.template_validation;
  }

  // Every island's incumbent is validated (unless its cache holds it), the
  // work pooled like the training batches: rank r runs the validation
  // scenarios s with s % N == r for every incumbent that needs it, keeping
  // each scenario's noise key, so each cost is the one a single process
  // would compute. Every rank then takes the same best over islands.
  const std::size_t n_validation = in.validation.size();
  const std::size_t slice = (n_validation + static_cast<std::size_t>(islands) - 1) / static_cast<std::size_t>(islands);
  std::vector<sim::Scenario> my_scenarios;
  std::vector<std::uint64_t> my_keys;
  for (std::size_t s = static_cast<std::size_t>(island); s < n_validation; s += static_cast<std::size_t>(islands)) {
    my_scenarios.push_back(in.validation[s]);
    my_keys.push_back(s);
  }
  auto validate_all = [&](int generation) {
    const std::vector<double>& x = state->best_x();
    std::vector<double> request = {x != cache.genome ? 1.0 : 0.0};
    request.insert(request.end(), x.begin(), x.end());
    const std::vector<double> requests = comm.AllGather(request);
    opt::Batch pending;  // incumbents to validate, in island order
    for (int r = 0; r < islands; ++r) {
      const auto row = requests.begin() + static_cast<std::ptrdiff_t>(static_cast<std::size_t>(r) * (n + 1));
      if (row[0] != 0.0) pending.emplace_back(row + 1, row + 1 + static_cast<std::ptrdiff_t>(n));
    }
    if (!pending.empty()) {
      // My costs, padded to `slice` per incumbent so every rank sends the same length.
      const std::vector<double> mine = my_scenarios.empty()
                                           ? std::vector<double>{}
                                           : objective.Costs(pending, my_scenarios, validation_seed, nullptr, my_keys);
      std::vector<double> padded(pending.size() * slice, kNaN);
      for (std::size_t j = 0; j < pending.size(); ++j) {
        std::copy(mine.begin() + static_cast<std::ptrdiff_t>(j * my_scenarios.size()),
                  mine.begin() + static_cast<std::ptrdiff_t>((j + 1) * my_scenarios.size()),
                  padded.begin() + static_cast<std::ptrdiff_t>(j * slice));
      }
      const std::vector<double> all = comm.AllGather(padded);
      // Incumbent j's costs in scenario order, aggregated as AggregatedCosts does.
      std::size_t j = 0;
      for (int r = 0; r <= island; ++r) {
        if (requests[static_cast<std::size_t>(r) * (n + 1)] == 0.0) continue;
        if (r == island) {
          std::vector<double> row(n_validation);
          for (std::size_t s = 0; s < n_validation; ++s) {
            const std::size_t owner = s % static_cast<std::size_t>(islands), k = s / static_cast<std::size_t>(islands);
            row[s] = all[owner * pending.size() * slice + j * slice + k];
          }
          cache.genome = x;
          cache.cost = AggregateCosts(row, c.fitness.aggregate, c.fitness.cvar_alpha);
        }
        ++j;
      }
    }
    std::vector<double> row = {cache.cost, state->best_f()};
    row.insert(row.end(), x.begin(), x.end());
    const std::vector<double> all = comm.AllGather(row);
    double best = std::numeric_limits<double>::infinity();
    for (int r = 0; r < islands; ++r) {
      const auto it = all.begin() + static_cast<std::ptrdiff_t>(static_cast<std::size_t>(r) * (n + 2));
      book.Consider(std::vector<double>(it + 2, it + 2 + static_cast<std::ptrdiff_t>(n)), it[0], it[1], generation);
      best = std::min(best, it[0]);
    }
    return best;
  };
  auto write_checkpoints = [&] {
    nlohmann::json j;
    j["format"] = kIslandCheckpointFormat;
    j["version"] = 1;
    j["fingerprint"] = fingerprint;
    j["island"] = island;
    j["islands"] = islands;
    j["generation"] = state->generation();
    j["optimizer"] = state->ToJson();
    j["last_genome"] = opt::EncodeDoubles(cache.genome);
    j["last_validation"] = opt::EncodeDouble(cache.cost);
    opt::WriteCheckpointAtomic(IslandFile(dir, island, state->generation()).string(), j);
    comm.Barrier();  // every island file of this generation is on disk before checkpoint.json names it
    if (island != 0) return;
    nlohmann::json k;
    k["format"] = kCheckpointFormat;
    k["version"] = kCheckpointVersion;
    k["fingerprint"] = fingerprint;
    k["method"] = opt::ToString(c.optimizer.method);
    k["parallel"] = ParallelJson(Parallelism::kIslands, islands);
    k["generation"] = state->generation();
    WriteLogCsv(dir, book.log);
    WriteCsv(dir, "islands.csv", kIslandsCsvHeader, book.island_log, IslandsCsvRow);
    WriteCsv(dir, "migrations.csv", kMigrationsCsvHeader, book.migrations, MigrationsCsvRow);
    WriteCampaignCheckpoint(dir, std::move(k), book);
  };

  // Evaluations of all islands so far (collective).
  auto total_evaluations = [&] {
    std::uint64_t total = 0;
    for (double e : comm.AllGather({static_cast<double>(state->started() ? state->evaluations() : 0)})) {
      total += static_cast<std::uint64_t>(e);
    }
    return total;
  };
  const std::uint64_t archipelago_start_evals = total_evaluations();  // before this session (for the pace shown)
  int session_generations = 0;
  const opt::IslandObserver observer = [&](const opt::GenerationRecord& rec, const opt::MigrationReport* migration) {
    // Statistics of every island, in island order.
    const std::vector<double> stats = comm.AllGather({rec.best_f, rec.mean_f, rec.std_f, rec.diversity,
                                                      static_cast<double>(rec.evaluations), rec.elapsed_s});
    LogRow row{rec.generation, 0, std::numeric_limits<double>::infinity(), 0.0, 0.0, kNaN, 0.0};
    double second_moment = 0.0;
    for (int r = 0; r < islands; ++r) {
      const double* s = &stats[static_cast<std::size_t>(r) * 6];
      book.island_log.push_back(IslandRow{rec.generation, r, static_cast<std::uint64_t>(s[4]), s[0], s[1], s[2], s[3]});
      row.evaluations += static_cast<std::uint64_t>(s[4]);
      row.best = std::min(row.best, s[0]);
      row.mean += s[1];
      second_moment += s[2] * s[2] + s[1] * s[1];
      row.elapsed_s = std::max(row.elapsed_s, s[5]);
    }
    row.mean /= islands;
    // Pooled over equal-sized islands: E[x^2] - E[x]^2; with one island the
    // island's own std (no rounding on the way).
    row.std = islands == 1 ? stats[2] : std::sqrt(std::max(0.0, second_moment / islands - row.mean * row.mean));
    if (migration) {
      // [received, accepted, best_received, sources padded with -1 to m]
      std::vector<double> mine = {static_cast<double>(migration->received), static_cast<double>(migration->accepted),
                                  migration->best_received};
      for (int k = 0; k < c.islands.migrants; ++k) {
        mine.push_back(k < static_cast<int>(migration->sources.size()) ? migration->sources[static_cast<std::size_t>(k)] : -1);
      }
      const std::vector<double> all = comm.AllGather(mine);
      for (int r = 0; r < islands; ++r) {
        const double* m = &all[static_cast<std::size_t>(r) * mine.size()];
        MigrationRow mr{rec.generation, r, {}, static_cast<int>(m[0]), static_cast<int>(m[1]), m[2]};
        for (int k = 0; k < c.islands.migrants; ++k) {
          if (m[3 + k] >= 0) mr.sources.push_back(static_cast<int>(m[3 + k]));
        }
        book.migrations.push_back(mr);
      }
    }
    if (rec.generation % c.validate_every == 0 || rec.generation >= c.optimizer.stopping.max_generations) {
      row.validation = validate_all(rec.generation);
    }
    book.log.push_back(row);
    write_checkpoints();
    ++session_generations;
    if (options.progress && island == 0) {
      options.progress(MakeProgress(c, rec.generation, row.best, book.best_validation, row.evaluations,
                                    archipelago_start_evals, session_generations, t0));
    }
    const bool stop = options.stop && options.stop->load();
    return stop ? opt::Decision::kStop : opt::Decision::kContinue;
  };

  TuneResult result;
  result.run_dir = dir.string();
  result.writer = island == 0;
  result.islands = islands;
  const auto search_t0 = std::chrono::steady_clock::now();
  double search_s = 0.0;
  if (!book.finished) {
    result.summary = opt::RunIsland(problem, *state, method, c.islands, comm, observer);
    search_s = Since(search_t0);
    if (result.summary.termination == opt::Termination::kFailure) {
      throw std::runtime_error("optimizer failed: " + result.summary.message);
    }
    if (result.summary.termination == opt::Termination::kUserStop) {
      result.status = TuneStatus::kInterrupted;
    } else {
      // Every island's end point (after its end refinement) is a candidate.
      if (state->started()) {
        const double v = validate_all(state->generation());
        if (!book.log.empty() && std::isnan(book.log.back().validation)) book.log.back().validation = v;
      }
      // The archipelago's result, kept for a resume of the finished run.
      const opt::Champion champion = opt::FindChampion(state->started() ? state->best_x() : opt::Genome{},
                                                       state->started() ? state->best_f() : kNaN, comm);
      book.champion_f = champion.f;
      book.champion_island = champion.island;
      // The end refinements included (the log's last row was written before them).
      book.archipelago_evaluations = total_evaluations();
      book.finished = true;
      if (island == 0) {
        nlohmann::json k = opt::ReadCheckpoint((dir / "checkpoint.json").string());
        k["version"] = kCheckpointVersion;
        WriteLogCsv(dir, book.log);
        WriteCampaignCheckpoint(dir, std::move(k), book);
      }
    }
  }
  for (const MigrationRow& m : book.migrations) result.migrations += static_cast<std::uint64_t>(m.accepted);
  result.generations = state->generation();
  result.evaluations = book.finished ? book.archipelago_evaluations : total_evaluations();
  if (result.status == TuneStatus::kInterrupted || island != 0) {
    book.Report(result);
    result.stats = objective.stats();
    result.total_s = Since(t0);
    return result;
  }
  nlohmann::json parallel = ParallelJson(Parallelism::kIslands, islands);
  parallel["topology"] = opt::ToString(c.islands.topology);
  parallel["migration_interval"] = c.islands.migration_interval;
  parallel["migrants"] = c.islands.migrants;
  parallel["migrations"] = book.migrations.size();
  parallel["accepted_migrants"] = result.migrations;
  parallel["champion_island"] = book.champion_island;
  // Time rank 0 spent inside collectives during the search and since (sending,
  // receiving and waiting for the slowest island), and what it sent.
  parallel["search_s"] = search_s;
  parallel["rank0_in_collectives_s"] = comm.seconds();
  parallel["collective_calls"] = comm.calls();
  parallel["doubles_sent"] = comm.doubles_sent();
  WriteOutputs(c, in, objective, dir, options, book, book.champion_f, archipelago_start_evals, parallel, t0, result);
  return result;
}

}  // namespace

TuneResult RunIslands(const CampaignConfig& c, const CampaignInputs& in, const TuneOptions& options) {
  return Run(c, in, options);
}

}  // namespace flctune::apps::internal
