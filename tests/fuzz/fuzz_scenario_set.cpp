// libFuzzer harness: the scenario-set TOML reader (sim/src/scenario_set.cpp),
// read as configs/scenarios/fuzz.toml so the seeds' relative paths resolve.
#include "flctune/sim/scenario_set.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace flctune;
  static const std::string kFile = std::string(FLCTUNE_SOURCE_DIR) + "/configs/scenarios/fuzz.toml";
  fuzz::ExpectOnlyParseErrors([&] { sim::ParseScenarioSetToml(fuzz::Text(data, size), kFile); });
  return 0;
}
