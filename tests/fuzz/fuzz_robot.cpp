// libFuzzer harness: the robot TOML reader (sim/src/robot_config.cpp).
#include "flctune/sim/robot_config.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace flctune;
  fuzz::ExpectOnlyParseErrors([&] { sim::ParseRobotConfigToml(fuzz::Text(data, size), "fuzz.toml"); });
  return 0;
}
