// Time of core::NavigationController::Evaluate (the compiled evaluator) per
// step on the same recorded observations as c_command_bench.c (run.py).
//   cpp_command_bench RULESET FILE REPEATS
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include "flctune/core/formats.hpp"
#include "flctune/core/navigation.hpp"

int main(int argc, char** argv) {
  if (argc != 4) return 2;
  using namespace flctune::core;
  // NavigationOptions{} are the TurtleBot2/Xtion values NAME_command was
  // generated with; run.py checks that both programs give the same checksum.
  const NavigationController nav(ReadRuleSetFile(argv[1]), NavigationOptions{});
  std::ifstream f(argv[2]);
  std::vector<NavigationInputs> rows;
  std::vector<bool> reset;
  std::string word;
  bool pending = true;
  while (f >> word) {
    if (word == "reset") {
      pending = true;
      continue;
    }
    NavigationInputs in;
    in.goal_distance_m = std::strtod(word.c_str(), nullptr);
    f >> word, in.goal_heading_rad = std::strtod(word.c_str(), nullptr);
    f >> word, in.sector_left_m = std::strtod(word.c_str(), nullptr);
    f >> word, in.sector_center_m = std::strtod(word.c_str(), nullptr);
    f >> word, in.sector_right_m = std::strtod(word.c_str(), nullptr);
    f >> word, in.obstacle_distance_m = std::strtod(word.c_str(), nullptr);
    rows.push_back(in);
    reset.push_back(pending);
    pending = false;
  }
  const int repeats = std::atoi(argv[3]);
  NavigationScratch scratch = nav.MakeScratch();
  double times[5], checksum = 0.0;
  for (double& t : times) {
    const auto t0 = std::chrono::steady_clock::now();
    for (int r = 0; r < repeats; ++r) {
      for (std::size_t i = 0; i < rows.size(); ++i) {
        if (reset[i]) scratch.Reset();
        const NavigationOutputs o = nav.Evaluate(rows[i], scratch);
        checksum += o.v_mps + o.w_radps;
      }
    }
    t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / (double(repeats) * rows.size()) * 1e9;
  }
  std::sort(times, times + 5);
  std::printf("%.2f %.17g\n", times[2], checksum);
  return 0;
}
