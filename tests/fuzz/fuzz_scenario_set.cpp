// libFuzzer harness: the scenario-set TOML reader (sim/src/scenario_set.cpp),
// read as configs/scenarios/fuzz.toml so the seeds' relative paths resolve.
//
// The reader also generates the scenarios, and `count` may legally be up to
// 100000 (each a room with a reachability check: minutes of work, not a
// hang). Inputs with a count above 64 (or in hex, octal, binary or with
// underscores) are skipped, and so are inputs whose tables add up to more
// than 12 scenarios (a table without `count` makes 10): under ASan a
// corridor takes about 0.15 s to generate, and the shipped sets of 15 to
// 120 scenarios ran past -timeout=5 on a loaded machine. So the timeout
// reports only real hangs.
#include <cstdlib>
#include <regex>
#include <sstream>

#include "flctune/sim/scenario_set.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace flctune;
  static const std::string kFile = std::string(FLCTUNE_SOURCE_DIR) + "/configs/scenarios/fuzz.toml";
  static const std::regex kLargeCount(R"(count\s*=\s*\+?(0[xob]|[0-9_]{3,}|6[5-9]|[7-9][0-9]))");
  const std::string text = fuzz::Text(data, size);
  if (std::regex_search(text, kLargeCount)) return 0;
  // Scenarios the set would generate, roughly: per [[table]] its count, or 10.
  static const std::regex kCountLine(R"(^\s*count\s*=\s*\+?([0-9]+))");
  std::istringstream lines(text);
  std::string line;
  long total = 0, current = -1;  // -1: no table open
  std::smatch m;
  while (std::getline(lines, line)) {
    if (line.find("[[") != std::string::npos) {
      total += current < 0 ? 0 : current;
      current = 10;
    } else if (current >= 0 && std::regex_search(line, m, kCountLine)) {
      current = std::strtol(m[1].str().c_str(), nullptr, 10);
    }
  }
  total += current < 0 ? 0 : current;
  if (total > 12) return 0;
  fuzz::ExpectOnlyParseErrors([&] { sim::ParseScenarioSetToml(text, kFile); });
  return 0;
}
