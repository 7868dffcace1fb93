// libFuzzer harness: the FIS rule-set reader (core/src/fis_read.cpp), plus the write/read fixed point.
#include "rule_set_harness.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  flctune::fuzz::FuzzRuleSet(data, size, flctune::core::RuleSetFormat::kFis);
  return 0;
}
