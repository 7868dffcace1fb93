// libFuzzer harness: the FLD dataset reader (core/src/fld.cpp), plus
// ReadFld(WriteFld(d)) == d.
#include <cmath>

#include "flctune/core/fld.hpp"
#include "fuzz_support.hpp"

namespace {
bool SameValue(double a, double b) { return (std::isnan(a) && std::isnan(b)) || a == b; }
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace flctune;
  static const fuzz::Unlocated kUnlocated{{"expected a header line"}};
  core::Dataset d;
  bool read = false;
  fuzz::ExpectOnlyParseErrors(
      [&] {
        d = core::ReadFld(fuzz::Text(data, size), "fuzz.fld");
        read = true;
      },
      &kUnlocated);
  if (!read) return 0;
  core::Dataset back;
  try {
    back = core::ReadFld(core::WriteFld(d), "fuzz.fld (written)");
  } catch (const ParseError& e) {
    fuzz::Finding(std::string("written FLD does not read back: ") + e.what());
  }
  if (back.names != d.names || back.rows.size() != d.rows.size()) fuzz::Finding("FLD round trip changed the shape");
  for (std::size_t r = 0; r < d.rows.size(); ++r) {
    for (std::size_t c = 0; c < d.rows[r].size(); ++c) {
      if (!SameValue(back.rows[r][c], d.rows[r][c])) fuzz::Finding("FLD round trip changed a value");
    }
  }
  return 0;
}
