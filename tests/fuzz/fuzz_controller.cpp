// libFuzzer harness: the controller TOML reader (apps/src/controller_file.cpp),
// read as configs/controllers/fuzz.toml so `rules = "paper_handmade.fll"` resolves;
// what it accepts must write back (WriteControllerToml) and read again.
#include "flctune/apps/controller_file.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace flctune;
  static const std::string kFile = std::string(FLCTUNE_SOURCE_DIR) + "/configs/controllers/fuzz.toml";
  fuzz::ExpectOnlyParseErrors([&] {
    const apps::ControllerFile c = apps::ParseControllerToml(fuzz::Text(data, size), kFile);
    const std::string written = apps::WriteControllerToml(c.description, c.rules_path, c.pipeline, c.dwa);
    try {
      apps::ParseControllerToml(written, kFile);
    } catch (const ParseError& e) {
      fuzz::Finding(std::string("the written controller does not read back: ") + e.what() + "\n" + written);
    }
  });
  return 0;
}
