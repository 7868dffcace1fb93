// libFuzzer harness: the campaign checkpoint reader (apps/src/run_directory.cpp:
// JSON, checksum, format, the campaign bookkeeping and the optimizer state of
// every method). Each input is read twice: as written (the checksum refuses
// nearly every mutation) and with the checksum check off, so the fuzzer
// reaches the decoders behind it.
#include "flctune/apps/run_directory.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace flctune;
  const std::string text = fuzz::Text(data, size);
  static const fuzz::Unlocated kUnlocated{{"not a ", "no checksum", "checksum mismatch", "cannot open"}};
  for (const bool verify : {true, false}) {
    fuzz::ExpectOnlyParseErrors([&] { apps::ParseCampaignCheckpoint(text, "checkpoint.json", verify); }, &kUnlocated);
  }
  return 0;
}
