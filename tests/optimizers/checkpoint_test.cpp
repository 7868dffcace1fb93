// Exact double encoding and atomic checkpoint files.
#include "flctune/optimizers/checkpoint.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>

namespace flctune::opt {
namespace {

namespace fs = std::filesystem;

fs::path TempDir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("flctune_opt_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

TEST(EncodeDouble, RoundTripsBitExactly) {
  const double values[] = {0.1,
                           -0.0,
                           0.0,
                           1.0 / 3.0,
                           6.02214076e23,
                           std::numeric_limits<double>::max(),
                           std::numeric_limits<double>::min(),
                           std::numeric_limits<double>::denorm_min(),
                           std::nextafter(1.0, 2.0),
                           -std::numeric_limits<double>::infinity(),
                           std::numeric_limits<double>::infinity()};
  for (double v : values) {
    const std::string text = EncodeDouble(v);
    EXPECT_TRUE(SameBits(DecodeDouble(text), v)) << text;
  }
  EXPECT_EQ(EncodeDouble(0.5), "0x1p-1");
  EXPECT_EQ(EncodeDouble(std::numeric_limits<double>::infinity()), "inf");
  EXPECT_TRUE(std::isnan(DecodeDouble(EncodeDouble(std::nan("")))));
}

TEST(EncodeDouble, RoundTripsThroughJsonText) {
  const std::vector<std::vector<double>> m = {{0.1, 0.2, 0.30000000000000004}, {1e-310, -7.5}};
  const nlohmann::json j = nlohmann::json::parse(nlohmann::json{{"m", EncodeMatrix(m)}}.dump());
  EXPECT_EQ(DecodeMatrix(j.at("m")), m);
}

TEST(DecodeDouble, RejectsJunkNamingTheField) {
  try {
    DecodeDouble("0x1p-1garbage", "population[3][1]");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("population[3][1]"), std::string::npos);
  }
  EXPECT_THROW(DecodeDouble(""), std::invalid_argument);
  EXPECT_THROW(DecodeDoubles(nlohmann::json::object()), std::invalid_argument);
  EXPECT_THROW(DecodeDoubles(nlohmann::json::array({true})), std::invalid_argument);
  EXPECT_EQ(DecodeDoubles(nlohmann::json::array({0.25, "0x1p-1"})), (std::vector<double>{0.25, 0.5}));
}

TEST(WriteCheckpointAtomic, WritesReplacesAndLeavesNoTemporary) {
  const fs::path dir = TempDir("ckpt");
  const std::string path = (dir / "state.json").string();
  WriteCheckpointAtomic(path, {{"generation", 1}});
  WriteCheckpointAtomic(path, {{"generation", 2}, {"x", EncodeDoubles({0.1})}});
  const nlohmann::json j = ReadCheckpoint(path);
  EXPECT_EQ(j.at("generation"), 2);
  EXPECT_EQ(DecodeDoubles(j.at("x")), std::vector<double>{0.1});
  int files = 0;
  for (const auto& entry : fs::directory_iterator(dir)) {
    ++files;
    EXPECT_EQ(entry.path().filename(), "state.json");
  }
  EXPECT_EQ(files, 1);
  fs::remove_all(dir);
}

TEST(WriteCheckpointAtomic, MissingDirectoryThrowsWithPath) {
  const std::string path = (TempDir("nodir") / "missing" / "state.json").string();
  try {
    WriteCheckpointAtomic(path, {{"a", 1}});
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("missing/state.json.tmp"), std::string::npos) << e.what();
  }
}

TEST(ReadCheckpoint, ReportsFileAndLineOfBadJson) {
  const fs::path dir = TempDir("bad");
  const std::string path = (dir / "bad.json").string();
  std::ofstream(path) << "{\n \"a\": 1,\n \"b\": [1, 2\n}\n";
  try {
    ReadCheckpoint(path);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()).rfind(path + ":4: invalid JSON", 0), 0u) << e.what();
  }
  // A number too large for a double is refused at its own line, not at the
  // file's last (nlohmann's out_of_range carries no byte offset).
  std::ofstream(path) << "{\n \"a\": 1,\n \"b\": 1e400,\n \"c\": 2\n}\n";
  try {
    ReadCheckpoint(path);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()).rfind(path + ":3: invalid JSON", 0), 0u) << e.what();
    EXPECT_NE(std::string(e.what()).find("number overflow"), std::string::npos) << e.what();
  }
  EXPECT_THROW(ReadCheckpoint((dir / "absent.json").string()), std::runtime_error);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace flctune::opt
