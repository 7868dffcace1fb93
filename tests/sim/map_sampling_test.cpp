#include "flctune/sim/map_sampling.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>

#include "flctune/base/error.hpp"
#include "flctune/sim/grid.hpp"
#include "flctune/sim/map_import.hpp"
#include "flctune/sim/scenario_set.hpp"

namespace flctune::sim {
namespace {

namespace fs = std::filesystem;

constexpr double kPi = 3.14159265358979323846;

std::string Shared(const std::string& rel) { return std::string(FLCTUNE_SHARED_DATA_DIR) + "/" + rel; }

// A folder of maps the tests write themselves (PGM P5, 0.05 m per pixel).
class MapDir {
 public:
  MapDir() : dir_(fs::temp_directory_path() / ("flctune_map_sampling_" + std::to_string(::getpid()))) {
    fs::create_directories(dir_);
    // two_rooms: 8 x 5 m, origin (-1, 2). A 2-pixel outer wall; a full wall at
    // x = 4 m closes the right room off; in the left room a wall at x = 2 m
    // from the top down to y = 1.5 m leaves a gap at the bottom, so paths bend.
    Write("two_rooms", 160, 100, [](int col, int row) {
      const int y_px = 99 - row;  // pixels from the bottom
      if (col < 2 || col >= 158 || row < 2 || row >= 98) return true;
      if (col == 80 || col == 81) return true;
      return (col == 40 || col == 41) && y_px >= 30;
    });
    Write("occupied", 40, 40, [](int, int) { return true; });
    // narrow: 1 x 1 m, 0.1 m walls: the centre is 0.4 m from them, below the
    // default 0.178 + 0.3 m.
    Write("narrow", 20, 20, [](int col, int row) { return col < 2 || col >= 18 || row < 2 || row >= 18; });
  }
  ~MapDir() {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  std::string dir() const { return dir_.string(); }
  std::string Yaml(const std::string& name) const { return (dir_ / (name + ".yaml")).string(); }

  // Writes name.pgm + name.yaml and returns the YAML path.
  std::string WriteToml(const std::string& name, const std::string& text) const {
    const std::string path = (dir_ / name).string();
    std::ofstream(path) << text;
    return path;
  }

 private:
  void Write(const std::string& name, int w, int h, const std::function<bool(int, int)>& occupied) const {
    std::ofstream pgm(dir_ / (name + ".pgm"), std::ios::binary);
    pgm << "P5\n" << w << " " << h << "\n255\n";
    for (int row = 0; row < h; ++row) {
      for (int col = 0; col < w; ++col) pgm.put(static_cast<char>(occupied(col, row) ? 0 : 254));
    }
    std::ofstream(dir_ / (name + ".yaml")) << "image: " << name << ".pgm\nresolution: 0.05\norigin: [-1.0, 2.0, 0.0]\n"
                                           << "negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";
  }
  fs::path dir_;
};

const MapDir& Maps() {
  static const MapDir maps;
  return maps;
}

void ExpectSame(const Scenario& a, const Scenario& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.source, b.source);
  EXPECT_EQ(a.start.x_m, b.start.x_m);
  EXPECT_EQ(a.start.y_m, b.start.y_m);
  EXPECT_EQ(a.start.yaw_rad, b.start.yaw_rad);
  EXPECT_EQ(a.goal.x_m, b.goal.x_m);
  EXPECT_EQ(a.goal.y_m, b.goal.y_m);
  EXPECT_EQ(a.shortest_path_m, b.shortest_path_m);
  EXPECT_EQ(a.timeout_s, b.timeout_s);
  EXPECT_EQ(a.goal_tolerance_m, b.goal_tolerance_m);
  EXPECT_EQ(a.obstacles.size(), b.obstacles.size());
}

// what() of the std::runtime_error `f` throws; "" (and a failure) when it does not throw.
template <typename F>
std::string ErrorOf(F&& f) {
  try {
    f();
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected an exception";
  return "";
}

// The flctune::ParseError that loading `set` throws.
ParseError LoadError(const std::string& set, const LoadOptions& lo = {}) {
  try {
    LoadScenarioSet(set, lo);
  } catch (const ParseError& e) {
    return e;
  }
  ADD_FAILURE() << set << ": expected a ParseError";
  return ParseError("", 0, "");
}

bool Has(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

std::vector<Scenario> Sample(const std::string& map, const MapSamplingOptions& o, std::uint64_t first, std::uint64_t count) {
  const std::string yaml = Maps().Yaml(map);
  return SampleMapScenarios(ImportMap(yaml), yaml, o, first, count);
}

TEST(MapSampling, SameSeedSameScenariosOtherSeedDifferent) {
  MapSamplingOptions o;
  o.seed = 7;
  const std::vector<Scenario> a = Sample("two_rooms", o, 0, 8), b = Sample("two_rooms", o, 0, 8);
  ASSERT_EQ(a.size(), 8u);
  for (std::size_t i = 0; i < a.size(); ++i) ExpectSame(a[i], b[i]);
  EXPECT_EQ(a[3].name, "map/two_rooms:seed=7/3");
  o.seed = 8;
  const std::vector<Scenario> c = Sample("two_rooms", o, 0, 8);
  int differ = 0;
  for (std::size_t i = 0; i < a.size(); ++i) differ += a[i].start.x_m != c[i].start.x_m ? 1 : 0;
  EXPECT_EQ(differ, 8);
  EXPECT_EQ(c[0].name, "map/two_rooms:seed=8/0");
}

// Every sample: clear by radius + clearance (obstacles and map edge), reachable,
// path in [min, max], shortest_path_m as ComputeShortestPath gives it, the
// stated timeout and a yaw in [-pi, pi).
void ExpectValid(const std::vector<Scenario>& set, const MapSamplingOptions& o) {
  for (const Scenario& sc : set) {
    SCOPED_TRACE(sc.name);
    const double need = o.grid.robot_radius_m + o.clearance_m;
    for (const Vec2 p : {Vec2{sc.start.x_m, sc.start.y_m}, sc.goal}) {
      EXPECT_GE(StaticClearance(sc.obstacles, p), need);
      EXPECT_GE(std::min(p.x_m - sc.min_corner.x_m, sc.max_corner.x_m - p.x_m), need);
      EXPECT_GE(std::min(p.y_m - sc.min_corner.y_m, sc.max_corner.y_m - p.y_m), need);
    }
    const PathResult path = ScenarioShortestPath(sc, o.grid);
    ASSERT_TRUE(path.found()) << path.message;
    EXPECT_GE(path.length_m, o.min_path_m);
    EXPECT_LE(path.length_m, o.max_path_m);
    Scenario copy = sc;
    ComputeShortestPath(copy, o.grid);
    EXPECT_EQ(copy.shortest_path_m, sc.shortest_path_m);
    EXPECT_EQ(sc.timeout_s, o.timeout_s > 0.0 ? o.timeout_s : std::max(60.0, 4.0 * sc.shortest_path_m / 0.3));
    EXPECT_GE(sc.start.yaw_rad, -kPi);
    EXPECT_LT(sc.start.yaw_rad, kPi);
    EXPECT_EQ(sc.goal_tolerance_m, o.goal_tolerance_m);
  }
}

TEST(MapSampling, EverySampleIsClearReachableAndWithinThePathBounds) {
  MapSamplingOptions o;
  const std::vector<Scenario> defaults = Sample("two_rooms", o, 0, 40);
  ExpectValid(defaults, o);
  // The right room is closed off: some samples start there, and their goals too.
  int right = 0;
  for (const Scenario& sc : defaults) {
    EXPECT_EQ(sc.start.x_m > 3.0, sc.goal.x_m > 3.0) << sc.name;
    right += sc.start.x_m > 3.0 ? 1 : 0;
  }
  EXPECT_GT(right, 0);
  EXPECT_LT(right, 40);

  o.clearance_m = 0.1;
  o.min_path_m = 4.0;
  o.max_path_m = 5.0;
  o.timeout_s = 45.0;
  o.goal_tolerance_m = 0.4;
  o.seed = 3;
  ExpectValid(Sample("two_rooms", o, 0, 20), o);
}

TEST(MapSampling, ScenarioIDoesNotDependOnCountOrFirst) {
  MapSamplingOptions o;
  o.seed = 11;
  const std::vector<Scenario> ten = Sample("two_rooms", o, 0, 10);
  for (std::uint64_t k : {1u, 3u}) {
    const std::vector<Scenario> few = Sample("two_rooms", o, 0, k);
    ASSERT_EQ(few.size(), k);
    for (std::size_t i = 0; i < k; ++i) ExpectSame(few[i], ten[i]);
  }
  const std::vector<Scenario> tail = Sample("two_rooms", o, 6, 4);
  for (std::size_t i = 0; i < 4; ++i) ExpectSame(tail[i], ten[6 + i]);
  // One sampler, any order.
  const std::string yaml = Maps().Yaml("two_rooms");
  const MapSampler sampler(ImportMap(yaml), yaml, o);
  ExpectSame(sampler.Sample(9), ten[9]);
  ExpectSame(sampler.Sample(2), ten[2]);
}

TEST(MapSampling, RefusesAMapWithoutRoomForTheRobot) {
  for (const char* map : {"occupied", "narrow"}) {
    const std::string m = ErrorOf([&] { Sample(map, {}, 0, 1); });
    EXPECT_TRUE(Has(m, "no free space for the robot")) << m;
    EXPECT_TRUE(Has(m, "clearance_m 0.3")) << m;
  }
  // Without the extra clearance the narrow room fits the robot.
  MapSamplingOptions o;
  o.clearance_m = 0.0;
  o.min_path_m = 0.0;
  ExpectValid(Sample("narrow", o, 0, 3), o);
}

TEST(MapSampling, ImpossiblePathBoundsRunOutOfAttempts) {
  MapSamplingOptions o;
  o.min_path_m = 100.0;
  std::string m = ErrorOf([&] { Sample("two_rooms", o, 0, 1); });
  EXPECT_TRUE(Has(m, "map/two_rooms:seed=1/0: no start/goal pair after 100 attempts")) << m;
  EXPECT_TRUE(Has(m, "100 too short")) << m;
  o.min_path_m = 0.0;
  o.max_path_m = 0.2;  // below the goal tolerance: nothing qualifies
  o.max_attempts = 7;
  m = ErrorOf([&] { Sample("two_rooms", o, 0, 1); });
  EXPECT_TRUE(Has(m, "after 7 attempts")) << m;
}

TEST(MapSampling, ValidateNamesTheField) {
  MapSamplingOptions o;
  EXPECT_FALSE(Validate(o).has_value());
  o.clearance_m = -1.0;
  EXPECT_TRUE(Has(Validate(o).value_or(""), "clearance_m = -1"));
  o = {};
  o.min_path_m = 5.0;
  o.max_path_m = 4.0;
  EXPECT_TRUE(Has(Validate(o).value_or(""), "max_path_m = 4"));
  o = {};
  o.max_attempts = 0;
  EXPECT_TRUE(Validate(o).has_value());
  EXPECT_THROW(Sample("two_rooms", o, 0, 1), std::invalid_argument);
}

// --- the set forms (scenario_set.hpp) ---------------------------------------

LoadOptions InMaps() {
  LoadOptions lo;
  lo.base_dir = Maps().dir();
  return lo;
}

TEST(MapSamplingSet, TomlAndShorthandGiveTheSameScenarios) {
  const std::string toml = Maps().WriteToml("sampled.toml",
                                            "[[map]]\n"
                                            "path = \"two_rooms.yaml\"\n"
                                            "count = 6\n"
                                            "seed = 4\n"
                                            "min_path_m = 2.5\n"
                                            "max_path_m = 7.0\n"
                                            "clearance_m = 0.2\n"
                                            "goal_tolerance_m = 0.3\n"
                                            "max_attempts = 200\n"
                                            "unknown_is_occupied = true\n");
  const std::vector<Scenario> from_toml = LoadScenarioSet(toml);
  const std::vector<Scenario> from_spec = LoadScenarioSet(
      "map:two_rooms.yaml,count=6,seed=4,min_path_m=2.5,max_path_m=7,clearance_m=0.2,goal_tolerance_m=0.3,"
      "max_attempts=200,unknown_is_occupied=true",
      InMaps());
  ASSERT_EQ(from_toml.size(), 6u);
  ASSERT_EQ(from_spec.size(), 6u);
  MapSamplingOptions o;
  o.seed = 4;
  o.min_path_m = 2.5;
  o.max_path_m = 7.0;
  o.clearance_m = 0.2;
  o.goal_tolerance_m = 0.3;
  o.max_attempts = 200;
  const std::vector<Scenario> direct = Sample("two_rooms", o, 0, 6);
  for (std::size_t i = 0; i < 6; ++i) {
    ExpectSame(from_toml[i], from_spec[i]);
    ExpectSame(from_toml[i], direct[i]);
  }
  EXPECT_EQ(from_toml[5].name, "map/two_rooms:seed=4/5");
}

TEST(MapSamplingSet, FirstAndCountDefaultsAndNamePrefix) {
  const std::vector<Scenario> all = LoadScenarioSet("map:two_rooms.yaml", InMaps());  // count 10, seed 1
  ASSERT_EQ(all.size(), 10u);
  EXPECT_EQ(all[0].name, "map/two_rooms:seed=1/0");
  const std::vector<Scenario> tail = LoadScenarioSet("map:two_rooms.yaml,seed=1,first=8,count=2", InMaps());
  ASSERT_EQ(tail.size(), 2u);
  ExpectSame(tail[0], all[8]);
  ExpectSame(tail[1], all[9]);
  const std::string toml = Maps().WriteToml("named.toml", "[[map]]\npath = \"two_rooms.yaml\"\ncount = 2\nname = \"office\"\n"
                                                          "timeout_s = 30.0\n");
  const std::vector<Scenario> named = LoadScenarioSet(toml);
  EXPECT_EQ(named[1].name, "office:seed=1/1");
  EXPECT_EQ(named[1].timeout_s, 30.0);
}

TEST(MapSamplingSet, ExplicitStartAndGoalStillGiveOneScenario) {
  const std::vector<Scenario> one =
      LoadScenarioSet("map:two_rooms.yaml,start_x=0,start_y=5,goal_x=2.5,goal_y=5", InMaps());
  ASSERT_EQ(one.size(), 1u);
  EXPECT_EQ(one[0].name, "map/two_rooms");
  EXPECT_GT(one[0].shortest_path_m, 4.0);  // straight: 2.5 m; down and around the wall end at y = 3.5
  const std::string spec = "map:two_rooms.yaml,start_x=0,start_y=5,goal_x=2.5,goal_y=5,count=3";
  const ParseError e = LoadError(spec, InMaps());
  EXPECT_EQ(e.file(), spec);
  EXPECT_TRUE(Has(e.message(), "'count' samples start/goal pairs")) << e.what();
}

TEST(MapSamplingSet, RefusalsAreLocated) {
  const std::string spec = "map:occupied.yaml,count=2,seed=1";
  const ParseError full = LoadError(spec, InMaps());
  EXPECT_EQ(full.file(), spec);
  EXPECT_EQ(std::string(full.what()).rfind(spec + ": ", 0), 0u) << full.what();
  EXPECT_TRUE(Has(full.message(), "no free space for the robot")) << full.what();
  const std::string toml =
      Maps().WriteToml("impossible.toml", "description = \"too long\"\n\n[[map]]\npath = \"two_rooms.yaml\"\ncount = 2\n"
                                          "min_path_m = 100.0\n");
  const ParseError impossible = LoadError(toml);
  EXPECT_EQ(impossible.file(), toml);
  EXPECT_EQ(impossible.line(), 3);
  EXPECT_TRUE(Has(impossible.message(), "no start/goal pair after 100 attempts")) << impossible.what();
  const std::string typo = Maps().WriteToml("typo.toml", "[[map]]\npath = \"two_rooms.yaml\"\ncount = 2\nmin_path = 1.0\n");
  const ParseError misspelt = LoadError(typo);
  EXPECT_EQ(misspelt.line(), 4);
  EXPECT_TRUE(Has(misspelt.message(), "did you mean 'map.min_path_m'?")) << misspelt.what();
  const ParseError zero = LoadError("map:two_rooms.yaml,count=2,timeout_s=0", InMaps());
  EXPECT_TRUE(Has(zero.message(), "timeout_s must be > 0")) << zero.what();
}

TEST(SharedData, PlaygroundAndMazeSample) {
  if (!fs::is_directory(Shared("maps"))) GTEST_SKIP() << "no " << Shared("maps") << "; skipping the shared maps";
  const std::string cfg = std::string(FLCTUNE_SOURCE_DIR) + "/configs/scenarios/maps_sampled.toml";
  const std::vector<Scenario> set = LoadScenarioSet(cfg);
  ASSERT_FALSE(set.empty());
  MapSamplingOptions o;
  for (const Scenario& sc : set) {
    EXPECT_GE(sc.shortest_path_m, o.min_path_m) << sc.name;
    EXPECT_GE(StaticClearance(sc.obstacles, {sc.start.x_m, sc.start.y_m}), o.grid.robot_radius_m + o.clearance_m);
  }
  LoadOptions lo;
  lo.base_dir = Shared("maps");
  const std::vector<Scenario> pg = LoadScenarioSet("map:playground.yaml,count=20,seed=5", lo);
  ASSERT_EQ(pg.size(), 20u);
  ExpectValid(pg, o);
}

}  // namespace
}  // namespace flctune::sim
