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

// One island of the archipelago, this rank's (PopulationRun): every
// generation step is collective over the islands.
class Island final : public PopulationRun {
 public:
  Island(const CampaignConfig& c, const CampaignInputs& in, const fs::path& dir, opt::TimedCommunicator& comm,
         opt::Problem& problem, const NavigationObjective& objective, Bookkeeping& book)
      : c_(c), in_(in), dir_(dir), comm_(comm), problem_(problem), objective_(objective), book_(book),
        island_(comm.rank()), islands_(comm.size()), fingerprint_(WriteResolvedCampaign(c, false)),
        method_(opt::ForIsland(c.optimizer, island_)), validation_seed_(NoiseSeed(c.seed, NoisePurpose::kValidation)),
        n_(in.codec.dimension()) {
    // This rank's share of the validation scenarios (ValidateIncumbents).
    for (std::size_t s = static_cast<std::size_t>(island_); s < in.validation.size();
         s += static_cast<std::size_t>(islands_)) {
      my_scenarios_.push_back(in.validation[s]);
      my_keys_.push_back(s);
    }
  }

  // Reads this island's checkpoint of the generation `checkpoint` names.
  void Resume(const nlohmann::json& checkpoint) {
    const int generation = checkpoint.at("generation").get<int>();
    const fs::path file = IslandFile(dir_, island_, generation);
    const nlohmann::json j = opt::ReadCheckpoint(file.string());
    if (StringField(j, "format") != kIslandCheckpointFormat || IntegerField(j, "island", -1) != island_ ||
        IntegerField(j, "generation", -1) != generation || StringField(j, "fingerprint") != fingerprint_) {
      throw std::runtime_error(file.string() + ": not island " + std::to_string(island_) + "'s checkpoint of generation " +
                               std::to_string(generation) + " of this campaign (the run directory is incomplete)");
    }
    state_ = opt::PopulationState::FromJson(j.at("optimizer"));
    cache_.genome = opt::DecodeDoubles(j.at("last_genome"), "last_genome");
    cache_.cost = opt::DecodeDouble(j.at("last_validation").get<std::string>(), "last_validation");
  }
  // A fresh island, unless Resume read one.
  void StartUnlessResumed() {
    if (state_) return;
    // Island 0 holds the template, as the single-process run does; the
    // other islands start from their own random populations.
    opt::Batch initial;
    if (c_.seed_with_template && island_ == 0) initial.push_back(in_.codec.template_genome());
    state_ = opt::StartState(method_, objective_.bounds(), initial);
    // Every rank computes the same template cost (cheaper than a broadcast
    // round trip on one machine, and no rank waits).
    StartWithTemplate(objective_, in_, validation_seed_, book_);
  }

  opt::Summary Search(const opt::IslandObserver& generation) override {
    const auto t = std::chrono::steady_clock::now();
    opt::Summary summary = opt::RunIsland(problem_, *state_, method_, c_.islands, comm_, generation);
    search_s_ = Since(t);
    return summary;
  }

  LogRow Record(const opt::GenerationRecord& rec, const opt::MigrationReport* migration) override {
    // Statistics of every island, in island order.
    const std::vector<double> stats = comm_.AllGather({rec.best_f, rec.mean_f, rec.std_f, rec.diversity,
                                                       static_cast<double>(rec.evaluations), rec.elapsed_s});
    LogRow row{rec.generation, 0, std::numeric_limits<double>::infinity(), 0.0, 0.0, kNaN, 0.0};
    double second_moment = 0.0;
    for (int r = 0; r < islands_; ++r) {
      const double* s = &stats[static_cast<std::size_t>(r) * 6];
      book_.island_log.push_back(IslandRow{rec.generation, r, static_cast<std::uint64_t>(s[4]), s[0], s[1], s[2], s[3]});
      row.evaluations += static_cast<std::uint64_t>(s[4]);
      row.best = std::min(row.best, s[0]);
      row.mean += s[1];
      second_moment += s[2] * s[2] + s[1] * s[1];
      row.elapsed_s = std::max(row.elapsed_s, s[5]);
    }
    row.mean /= islands_;
    // Pooled over equal-sized islands: E[x^2] - E[x]^2; with one island the
    // island's own std (no rounding on the way).
    row.std = islands_ == 1 ? stats[2] : std::sqrt(std::max(0.0, second_moment / islands_ - row.mean * row.mean));
    if (migration) RecordMigrations(rec.generation, *migration);
    return row;
  }

  // Every island's incumbent is validated (unless its cache holds it), the
  // work pooled like the training batches: rank r runs the validation
  // scenarios s with s % N == r for every incumbent that needs it, keeping
  // each scenario's noise key, so each cost is the one a single process
  // would compute. Every rank then takes the same best over islands.
  double ValidateIncumbents(int generation) override {
    const std::vector<double>& x = state_->best_x();
    std::vector<double> request = {x != cache_.genome ? 1.0 : 0.0};
    request.insert(request.end(), x.begin(), x.end());
    const std::vector<double> requests = comm_.AllGather(request);
    opt::Batch pending;  // incumbents to validate, in island order
    for (int r = 0; r < islands_; ++r) {
      const auto row = requests.begin() + static_cast<std::ptrdiff_t>(static_cast<std::size_t>(r) * (n_ + 1));
      if (row[0] != 0.0) pending.emplace_back(row + 1, row + 1 + static_cast<std::ptrdiff_t>(n_));
    }
    if (!pending.empty()) ValidatePending(pending, requests, x);
    std::vector<double> row = {cache_.cost, state_->best_f()};
    row.insert(row.end(), x.begin(), x.end());
    const std::vector<double> all = comm_.AllGather(row);
    double best = std::numeric_limits<double>::infinity();
    for (int r = 0; r < islands_; ++r) {
      const auto it = all.begin() + static_cast<std::ptrdiff_t>(static_cast<std::size_t>(r) * (n_ + 2));
      book_.Consider(std::vector<double>(it + 2, it + 2 + static_cast<std::ptrdiff_t>(n_)), it[0], it[1], generation);
      best = std::min(best, it[0]);
    }
    return best;
  }

  bool WriteGenerationCheckpoint() override {
    nlohmann::json j;
    j["format"] = kIslandCheckpointFormat;
    j["version"] = 1;
    j["fingerprint"] = fingerprint_;
    j["island"] = island_;
    j["islands"] = islands_;
    j["generation"] = state_->generation();
    j["optimizer"] = state_->ToJson();
    j["last_genome"] = opt::EncodeDoubles(cache_.genome);
    j["last_validation"] = opt::EncodeDouble(cache_.cost);
    opt::WriteCheckpointAtomic(IslandFile(dir_, island_, state_->generation()).string(), j);
    comm_.Barrier();  // every island file of this generation is on disk before checkpoint.json names it
    if (island_ != 0) return true;
    nlohmann::json k = CheckpointHeader(c_, fingerprint_, state_->generation());
    k["parallel"] = ParallelJson(Parallelism::kIslands, islands_);
    WriteLogCsv(dir_, book_.log);
    WriteCsv(dir_, "islands.csv", kIslandsCsvHeader, book_.island_log, IslandsCsvRow);
    WriteCsv(dir_, "migrations.csv", kMigrationsCsvHeader, book_.migrations, MigrationsCsvRow);
    WriteCampaignCheckpoint(dir_, std::move(k), book_);
    return true;
  }

  void RecordEnd() override {
    // The archipelago's result, kept for a resume of the finished run.
    const opt::Champion champion = opt::FindChampion(state_->started() ? state_->best_x() : opt::Genome{},
                                                     state_->started() ? state_->best_f() : kNaN, comm_);
    book_.champion_f = champion.f;
    book_.champion_island = champion.island;
    // The end refinements included (the log's last row was written before them).
    book_.archipelago_evaluations = TotalEvaluations();
  }
  void WriteFinishedCheckpoint() override {
    if (island_ != 0) return;
    nlohmann::json k = opt::ReadCheckpoint((dir_ / "checkpoint.json").string());
    k["version"] = kCheckpointVersion;
    WriteLogCsv(dir_, book_.log);
    WriteCampaignCheckpoint(dir_, std::move(k), book_);
  }
  bool started() const override { return state_->started(); }
  int generation() const override { return state_->generation(); }
  std::uint64_t Evaluations() override { return book_.finished ? book_.archipelago_evaluations : TotalEvaluations(); }
  double TrainingBest() const override { return book_.champion_f; }
  nlohmann::json Parallel(const TuneResult& result) override {
    nlohmann::json parallel = ParallelJson(Parallelism::kIslands, islands_);
    parallel["topology"] = opt::ToString(c_.islands.topology);
    parallel["migration_interval"] = c_.islands.migration_interval;
    parallel["migrants"] = c_.islands.migrants;
    parallel["migrations"] = book_.migrations.size();
    parallel["accepted_migrants"] = result.migrations;
    parallel["champion_island"] = book_.champion_island;
    // Time rank 0 spent inside collectives during the search and since (sending,
    // receiving and waiting for the slowest island), and what it sent.
    parallel["search_s"] = search_s_;
    parallel["rank0_in_collectives_s"] = comm_.seconds();
    parallel["collective_calls"] = comm_.calls();
    parallel["doubles_sent"] = comm_.doubles_sent();
    return parallel;
  }

  // Evaluations of all islands so far (collective).
  std::uint64_t TotalEvaluations() {
    std::uint64_t total = 0;
    for (double e : comm_.AllGather({static_cast<double>(state_->started() ? state_->evaluations() : 0)})) {
      total += static_cast<std::uint64_t>(e);
    }
    return total;
  }

 private:
  // Every island's side of a migration, in island order (collective).
  void RecordMigrations(int generation, const opt::MigrationReport& migration) {
    // [received, accepted, best_received, sources padded with -1 to m]
    std::vector<double> mine = {static_cast<double>(migration.received), static_cast<double>(migration.accepted),
                                migration.best_received};
    for (int k = 0; k < c_.islands.migrants; ++k) {
      mine.push_back(k < static_cast<int>(migration.sources.size()) ? migration.sources[static_cast<std::size_t>(k)] : -1);
    }
    const std::vector<double> all = comm_.AllGather(mine);
    for (int r = 0; r < islands_; ++r) {
      const double* m = &all[static_cast<std::size_t>(r) * mine.size()];
      MigrationRow mr{generation, r, {}, static_cast<int>(m[0]), static_cast<int>(m[1]), m[2]};
      for (int k = 0; k < c_.islands.migrants; ++k) {
        if (m[3 + k] >= 0) mr.sources.push_back(static_cast<int>(m[3 + k]));
      }
      book_.migrations.push_back(mr);
    }
  }

  // The validation of the incumbents `pending` (requests: every island's
  // [needs validation, genome]); this island's cache gets its own cost.
  void ValidatePending(const opt::Batch& pending, const std::vector<double>& requests, const std::vector<double>& x) {
    const std::size_t n_validation = in_.validation.size();
    const std::size_t slice = (n_validation + static_cast<std::size_t>(islands_) - 1) / static_cast<std::size_t>(islands_);
    // My costs, padded to `slice` per incumbent so every rank sends the same length.
    const std::vector<double> mine = my_scenarios_.empty()
                                         ? std::vector<double>{}
                                         : objective_.Costs(pending, my_scenarios_, validation_seed_, nullptr, my_keys_);
    std::vector<double> padded(pending.size() * slice, kNaN);
    for (std::size_t j = 0; j < pending.size(); ++j) {
      std::copy(mine.begin() + static_cast<std::ptrdiff_t>(j * my_scenarios_.size()),
                mine.begin() + static_cast<std::ptrdiff_t>((j + 1) * my_scenarios_.size()),
                padded.begin() + static_cast<std::ptrdiff_t>(j * slice));
    }
    const std::vector<double> all = comm_.AllGather(padded);
    // Incumbent j's costs in scenario order, aggregated as AggregatedCosts does.
    std::size_t j = 0;
    for (int r = 0; r <= island_; ++r) {
      if (requests[static_cast<std::size_t>(r) * (n_ + 1)] == 0.0) continue;
      if (r == island_) {
        std::vector<double> row(n_validation);
        for (std::size_t s = 0; s < n_validation; ++s) {
          const std::size_t owner = s % static_cast<std::size_t>(islands_), k = s / static_cast<std::size_t>(islands_);
          row[s] = all[owner * pending.size() * slice + j * slice + k];
        }
        cache_.genome = x;
        cache_.cost = AggregateCosts(row, c_.fitness.aggregate, c_.fitness.cvar_alpha);
      }
      ++j;
    }
  }

  const CampaignConfig& c_;
  const CampaignInputs& in_;
  const fs::path& dir_;
  opt::TimedCommunicator& comm_;
  opt::Problem& problem_;
  const NavigationObjective& objective_;
  Bookkeeping& book_;
  const int island_, islands_;
  const std::string fingerprint_;
  const opt::MemeticOptions method_;
  const std::uint64_t validation_seed_;
  const std::size_t n_;  // genes
  std::vector<sim::Scenario> my_scenarios_;
  std::vector<std::uint64_t> my_keys_;
  std::optional<opt::PopulationState> state_;
  ValidationCache cache_;  // this island's
  double search_s_ = 0.0;
};

TuneResult Run(const CampaignConfig& c, const CampaignInputs& in, const TuneOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  opt::TimedCommunicator comm(*options.comm);
  const NavigationObjective objective = MakeObjective(c, in);
  opt::Problem problem(objective, "navigation");
  problem.set_threads(c.threads);

  // Step 0: rank 0 makes (or checks) the run directory; then every rank
  // reads what it resumes from.
  const fs::path dir(options.out_dir);
  nlohmann::json checkpoint;
  RunDirectoryLock lock;  // rank 0's, held until the run returns
  Agreed(comm, true, [&] {
    if (auto e = opt::Validate(c.islands, InitialBatchSize(c))) throw std::runtime_error(c.file + ": islands: " + *e);
    if (comm.rank() == 0) PrepareRunDirectory(c, options, &checkpoint, lock);
  });
  Bookkeeping book;
  Island island(c, in, dir, comm, problem, objective, book);
  Agreed(comm, true, [&] {
    if (!options.resume) return;
    const fs::path cp = dir / "checkpoint.json";
    checkpoint = opt::ReadCheckpoint(cp.string());
    if (StringField(checkpoint, "fingerprint") != WriteResolvedCampaign(c, false)) {
      throw std::runtime_error(cp.string() + ": the campaign differs from the one this run was started with");
    }
    CheckResumable(checkpoint, cp, Parallelism::kIslands, comm.size(), c.file);
    book = ResumeBookkeeping(dir, checkpoint.at("campaign"));  // every rank reads; only rank 0 appends
    island.Resume(checkpoint);
  });
  island.StartUnlessResumed();

  TuneResult result;
  result.run_dir = dir.string();
  result.writer = comm.rank() == 0;
  result.islands = comm.size();
  // Before this session (for the pace shown).
  const std::uint64_t archipelago_start_evals = island.TotalEvaluations();
  return RunPopulation(c, in, options, objective, dir, book, island, archipelago_start_evals, t0, std::move(result));
}

}  // namespace

TuneResult RunIslands(const CampaignConfig& c, const CampaignInputs& in, const TuneOptions& options) {
  return Run(c, in, options);
}

}  // namespace flctune::apps::internal
