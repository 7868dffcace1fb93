// libFuzzer harness: the SDF world reader (sim/src/sdf_import.cpp, sim/src/xml.cpp),
// with and without <state> poses.
#include "flctune/sim/sdf_import.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace flctune;
  const std::string text = fuzz::Text(data, size);
  sim::SdfImportOptions options;
  fuzz::ExpectOnlyParseErrors([&] { sim::ParseSdfWorld(text, "fuzz.sdf", options); });
  options.use_state_poses = true;
  fuzz::ExpectOnlyParseErrors([&] { sim::ParseSdfWorld(text, "fuzz.sdf", options); });
  return 0;
}
