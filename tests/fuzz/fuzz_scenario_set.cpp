// libFuzzer harness: the scenario-set TOML reader (sim/src/scenario_set.cpp),
// read as configs/scenarios/fuzz.toml so the seeds' relative paths resolve.
//
// The reader also generates the scenarios, and `count` may legally be up to
// 100000 (each a room with a reachability check: minutes of work, not a
// hang). Inputs with a count above 64 (or in hex, octal, binary or with
// underscores) are skipped, so -timeout=5 reports
// only real hangs.
#include <regex>

#include "flctune/sim/scenario_set.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace flctune;
  static const std::string kFile = std::string(FLCTUNE_SOURCE_DIR) + "/configs/scenarios/fuzz.toml";
  static const std::regex kLargeCount(R"(count\s*=\s*\+?(0[xob]|[0-9_]{3,}|6[5-9]|[7-9][0-9]))");
  const std::string text = fuzz::Text(data, size);
  if (std::regex_search(text, kLargeCount)) return 0;
  fuzz::ExpectOnlyParseErrors([&] { sim::ParseScenarioSetToml(text, kFile); });
  return 0;
}
