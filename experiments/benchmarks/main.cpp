// flctune-bench [SUITE] [--json] ...
//   (no suite)  fuzzy: the paper's TSK engines and a Mamdani engine vs fuzzylite
//   optimizers  GA/PSO/CMA-ES vs pagmo2 at equal budgets, optimizer overhead
//   tuning      every method on the quick campaign's objective vs pagmo2 (validation-best, test success)
//   multiobjective  NSGA-II vs pagmo2 nsga2 by hypervolume on ZDT1-3, DTLZ2
//   rollout     simulator real-time factor and thread scaling
#include <iostream>
#include <map>
#include <string>

#include "bench.hpp"

int main(int argc, char** argv) {
  using flctune::bench::Args;
  Args args(argv + 1, argv + argc);
  std::string suite = "fuzzy";
  if (!args.empty() && args.front().rfind("-", 0) != 0) {
    suite = args.front();
    args.erase(args.begin());
  }
  const std::map<std::string, int (*)(const Args&)> suites = {
      // One entry per suite: {"fuzzy", &flctune::bench::RunFuzzy},
      {"fuzzy", &flctune::bench::RunFuzzy},
      {"rollout", &flctune::bench::RunRollout},
      {"optimizers", &flctune::bench::RunOptimizers},
      {"tuning", &flctune::bench::RunTuning},
      {"multiobjective", &flctune::bench::RunMultiobjective},
  };
  const auto it = suites.find(suite);
  if (it == suites.end()) {
    std::cerr << "flctune-bench: unknown suite '" << suite << "'; suites:";
    for (const auto& [name, run] : suites) std::cerr << " " << name;
    std::cerr << "\n";
    return 2;
  }
  return it->second(args);
}
