// libFuzzer harness: the FCL reader (core/src/fcl.cpp), which reads both
// dialects, plus the write/read fixed point of each writer dialect
// (fuzzylite's and IEC 61131-7's).
#include "flctune/core/fcl.hpp"
#include "rule_set_harness.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace flctune;
  core::Engine engine;
  bool read = false;
  fuzz::ExpectOnlyParseErrors(
      [&] {
        engine = core::ReadFcl(fuzz::Text(data, size), "fuzz.fcl");
        read = true;
      },
      &fuzz::kRuleSetUnlocated);
  if (!read) return 0;
  const auto read_back = [](const std::string& t) { return core::ReadFcl(t, "fuzz.fcl (written)"); };
  for (const core::FclDialect d : {core::FclDialect::kFuzzylite, core::FclDialect::kIec}) {
    fuzz::CheckFixedPoint(
        engine, [d](const core::Engine& e) { return core::WriteFcl(e, d); }, read_back,
        d == core::FclDialect::kIec ? "fuzz.fcl (IEC)" : "fuzz.fcl (fuzzylite)");
  }
  return 0;
}
