// libFuzzer harness: the map_server YAML reader (sim/src/map_import.cpp).
#include "flctune/sim/map_import.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace flctune;
  fuzz::ExpectOnlyParseErrors([&] { sim::ParseMapYaml(fuzz::Text(data, size), "fuzz.yaml"); });
  return 0;
}
