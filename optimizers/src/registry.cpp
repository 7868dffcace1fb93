// The registry of population-based algorithms: the only place that lists
// them. A new algorithm X adds its options to MemeticOptions, its names to
// Method (types.hpp) and one entry here; the memetic driver, the island
// model and the campaign layer need no change.
#include "registry.hpp"

#include <stdexcept>

#include "flctune/base/schema.hpp"

#include "flctune/optimizers/cmaes.hpp"
#include "flctune/optimizers/ga.hpp"
#include "flctune/optimizers/nsga2.hpp"
#include "flctune/optimizers/pso.hpp"

namespace flctune::opt {

namespace internal {

const std::vector<AlgorithmEntry>& Algorithms() {
  static const std::vector<AlgorithmEntry> entries = {
      {"ga", "GaState", GaState::kFormat, [](const MemeticOptions& o) { return Validate(o.ga); },
       [](const MemeticOptions& o, const Bounds& b, const Batch& initial) {
         return PopulationState(GaState::Start(b, o.ga, initial));
       },
       [](const nlohmann::json& j, const std::vector<GenerationRecord>& earlier) {
         return PopulationState(GaState::FromJson(j, earlier));
       },
       [](const MemeticOptions& o, std::size_t) { return o.ga.population_size; },
       [](MemeticOptions& o, const std::function<std::uint64_t(std::uint64_t)>& f) { o.ga.seed = f(o.ga.seed); },
       [](base::toml_reader::Reader& r, MemeticOptions& o) { base::ReadTable(r, GaOptionsSchema(), o.ga); },
       [](std::ostream& out, const MemeticOptions& o) {
         base::WriteTable(out, GaOptionsSchema(), o.ga);
       },
       [](const MemeticOptions& d) { return base::TableReference(GaOptionsSchema(), d.ga); }},
      {"pso", "PsoState", PsoState::kFormat, [](const MemeticOptions& o) { return Validate(o.pso); },
       [](const MemeticOptions& o, const Bounds& b, const Batch& initial) {
         return PopulationState(PsoState::Start(b, o.pso, initial));
       },
       [](const nlohmann::json& j, const std::vector<GenerationRecord>& earlier) {
         return PopulationState(PsoState::FromJson(j, earlier));
       },
       [](const MemeticOptions& o, std::size_t) { return o.pso.swarm_size; },
       [](MemeticOptions& o, const std::function<std::uint64_t(std::uint64_t)>& f) { o.pso.seed = f(o.pso.seed); },
       [](base::toml_reader::Reader& r, MemeticOptions& o) { base::ReadTable(r, PsoOptionsSchema(), o.pso); },
       [](std::ostream& out, const MemeticOptions& o) {
         base::WriteTable(out, PsoOptionsSchema(), o.pso);
       },
       [](const MemeticOptions& d) { return base::TableReference(PsoOptionsSchema(), d.pso); }},
      {"cmaes", "CmaesState", CmaesState::kFormat, [](const MemeticOptions& o) { return Validate(o.cmaes); },
       [](const MemeticOptions& o, const Bounds& b, const Batch& initial) {
         return PopulationState(CmaesState::Start(b, o.cmaes, initial));
       },
       [](const nlohmann::json& j, const std::vector<GenerationRecord>& earlier) {
         return PopulationState(CmaesState::FromJson(j, earlier));
       },
       [](const MemeticOptions& o, std::size_t n) { return CmaesPopulationSize(o.cmaes, n); },
       [](MemeticOptions& o, const std::function<std::uint64_t(std::uint64_t)>& f) { o.cmaes.seed = f(o.cmaes.seed); },
       [](base::toml_reader::Reader& r, MemeticOptions& o) { base::ReadTable(r, CmaesOptionsSchema(), o.cmaes); },
       [](std::ostream& out, const MemeticOptions& o) {
         base::WriteTable(out, CmaesOptionsSchema(), o.cmaes);
       },
       [](const MemeticOptions& d) { return base::TableReference(CmaesOptionsSchema(), d.cmaes); }},
      {"nsga2", "Nsga2State", Nsga2State::kFormat, [](const MemeticOptions& o) { return Validate(o.nsga2); },
       [](const MemeticOptions& o, const Bounds& b, const Batch& initial) {
         return PopulationState(Nsga2State::Start(b, o.nsga2, initial));
       },
       [](const nlohmann::json& j, const std::vector<GenerationRecord>& earlier) {
         return PopulationState(Nsga2State::FromJson(j, earlier));
       },
       [](const MemeticOptions& o, std::size_t) { return o.nsga2.population_size; },
       [](MemeticOptions& o, const std::function<std::uint64_t(std::uint64_t)>& f) { o.nsga2.seed = f(o.nsga2.seed); },
       [](base::toml_reader::Reader& r, MemeticOptions& o) { base::ReadTable(r, Nsga2OptionsSchema(), o.nsga2); },
       [](std::ostream& out, const MemeticOptions& o) {
         // Written only for nsga2 runs: resolved files of older runs keep their bytes.
         if (o.method != Method::kNsga2) return;
         base::WriteTable(out, Nsga2OptionsSchema(), o.nsga2);
       },
       [](const MemeticOptions& d) { return base::TableReference(Nsga2OptionsSchema(), d.nsga2); }},
  };
  return entries;
}

const AlgorithmEntry& EntryFor(Method m) {
  const std::string name = GlobalAlgorithm(m);
  for (const AlgorithmEntry& e : Algorithms()) {
    if (name == e.name) return e;
  }
  throw std::logic_error("optimizers: no registered algorithm '" + name + "'");
}

const AlgorithmEntry* EntryForFormat(const std::string& format) {
  for (const AlgorithmEntry& e : Algorithms()) {
    if (format == e.format) return &e;
  }
  return nullptr;
}

}  // namespace internal

void ReadAlgorithmTables(base::toml_reader::Reader& optimizer, MemeticOptions& options) {
  for (const internal::AlgorithmEntry& e : internal::Algorithms()) e.read_table(optimizer, options);
}

void WriteAlgorithmTables(std::ostream& out, const MemeticOptions& options) {
  for (const internal::AlgorithmEntry& e : internal::Algorithms()) e.write_table(out, options);
}

std::string AlgorithmTablesReference(const MemeticOptions& defaults) {
  std::string out;
  for (const internal::AlgorithmEntry& e : internal::Algorithms()) out += e.reference(defaults);
  return out;
}

void SetSeeds(MemeticOptions& options, std::uint64_t seed) {
  for (const internal::AlgorithmEntry& e : internal::Algorithms()) e.reseed(options, [seed](std::uint64_t) { return seed; });
}

PopulationState PopulationState::FromJson(const nlohmann::json& j, const std::vector<GenerationRecord>& earlier) {
  const std::string format = j.is_object() && j.contains("format") && j.at("format").is_string()
                                 ? j.at("format").get<std::string>()
                                 : std::string();
  const internal::AlgorithmEntry* e = internal::EntryForFormat(format);
  if (!e) {
    std::string known;
    for (const internal::AlgorithmEntry& a : internal::Algorithms()) known += std::string(known.empty() ? "" : ", ") + a.format;
    throw std::invalid_argument("PopulationState: format '" + format + "' is not an optimizer state (" + known + ")");
  }
  return e->from_json(j, earlier);
}

PopulationState StartState(const MemeticOptions& options, const Bounds& bounds, const Batch& initial) {
  return internal::EntryFor(options.method).start(options, bounds, initial);
}

int InitialBatchSize(const MemeticOptions& options, std::size_t dimension) {
  return internal::EntryFor(options.method).initial_batch_size(options, dimension);
}

}  // namespace flctune::opt
