// libFuzzer harness: the PNG reader (sim/src/map_import.cpp, libpng). ReadPng
// takes a path, so each input is written to one temporary file per process.
#include <unistd.h>

#include <cstdio>
#include <filesystem>

#include "flctune/sim/map_import.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace flctune;
  static const std::string kPath =
      (std::filesystem::temp_directory_path() / ("flctune-fuzz-" + std::to_string(::getpid()) + ".png")).string();
  std::FILE* f = std::fopen(kPath.c_str(), "wb");
  if (f == nullptr) fuzz::Finding("cannot write " + kPath);
  if (size > 0 && std::fwrite(data, 1, size, f) != size) fuzz::Finding("cannot write " + kPath);
  std::fclose(f);
  fuzz::ExpectOnlyParseErrors([&] {
    const sim::GrayImage image = sim::ReadPng(kPath, 1 << 20);
    sim::MapMetadata meta;
    meta.resolution_m = 0.05;
    sim::MergeCells(sim::ClassifyCells(image, meta, sim::MapImportOptions{}));
  });
  std::remove(kPath.c_str());
  return 0;
}
