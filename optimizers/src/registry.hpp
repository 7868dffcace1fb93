// Private: the registry of population-based algorithms behind
// PopulationState, StartState and InitialBatchSize (memetic.hpp). One entry
// per global algorithm; adding an algorithm adds its entry in registry.cpp.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <ostream>
#include <string>

#include <nlohmann/json.hpp>

#include "flctune/base/toml_reader.hpp"
#include "flctune/optimizers/memetic.hpp"

namespace flctune::opt::internal {

struct AlgorithmEntry {
  const char* name;        // the global algorithm of a Method: "ga", "pso", ...
  const char* state_name;  // "GaState", for messages
  const char* format;      // its state's JSON "format"
  // Validates the algorithm's own options inside MemeticOptions.
  std::function<std::optional<std::string>(const MemeticOptions&)> validate;
  std::function<PopulationState(const MemeticOptions&, const Bounds&, const Batch&)> start;
  std::function<PopulationState(const nlohmann::json&, const std::vector<GenerationRecord>&)> from_json;
  // Generation 0's batch size on `dimension` genes.
  std::function<int(const MemeticOptions&, std::size_t dimension)> initial_batch_size;
  // Sets the algorithm's seed to f(its current seed) (islands: IslandSeed).
  std::function<void(MemeticOptions&, const std::function<std::uint64_t(std::uint64_t)>&)> reseed;
  // Its campaign table [optimizer.<name>], read (when present) and written
  // through its options' schema.
  std::function<void(base::toml_reader::Reader& optimizer, MemeticOptions&)> read_table;
  std::function<void(std::ostream&, const MemeticOptions&)> write_table;
  // The table's reference docs with the defaults in `defaults`.
  std::function<std::string(const MemeticOptions& defaults)> reference;
};

// The entry of method m's global algorithm. Never null for a valid Method.
const AlgorithmEntry& EntryFor(Method m);
// The entry whose state has this format, or nullptr.
const AlgorithmEntry* EntryForFormat(const std::string& format);
// Every entry, in registration order.
const std::vector<AlgorithmEntry>& Algorithms();

}  // namespace flctune::opt::internal
