// libFuzzer harness: the PGM reader (sim/src/map_import.cpp), then what the
// map import does with the image (classify the cells, merge them into boxes).
// max_pixels is 2^20 so no input asks for more than a few MiB.
#include "flctune/sim/map_import.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace flctune;
  fuzz::ExpectOnlyParseErrors([&] {
    const sim::GrayImage image = sim::ParsePgm(fuzz::Text(data, size), "fuzz.pgm", 1 << 20);
    sim::MapMetadata meta;
    meta.resolution_m = 0.05;
    sim::MergeCells(sim::ClassifyCells(image, meta, sim::MapImportOptions{}));
  });
  return 0;
}
