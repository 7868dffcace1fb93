// flctune-bench suites: one file per suite, each a function of the command
// line after the suite name. Each prints a human table, or with --json one
// JSON object, and returns the process exit code.
#pragma once

#include <string>
#include <vector>

namespace flctune::bench {

using Args = std::vector<std::string>;

// One declaration per suite, e.g. int RunFuzzy(const Args& args);
int RunFuzzy(const Args& args);
int RunOptimizers(const Args& args);

int RunRollout(const Args& args);
int RunTuning(const Args& args);
int RunMultiobjective(const Args& args);

}  // namespace flctune::bench
