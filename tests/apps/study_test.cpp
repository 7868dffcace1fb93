// `flctune study` (apps/study.hpp): the loader's refusals, a tiny study end
// to end, its resume after SIGKILL to identical files, and the reuse of
// finished campaigns.
#include "flctune/apps/study.hpp"

#include <gtest/gtest.h>
#include <signal.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "support/cli.hpp"
#include "flctune/base/error.hpp"

namespace flctune::apps {
namespace {

namespace fs = std::filesystem;
using test::Slurp;
using test::Wait;

const std::string kFixtures = FLCTUNE_FIXTURES_DIR "/apps";
const std::string kTinyStudy = kFixtures + "/tiny_study.toml";

fs::path Root() { return test::TempRoot("flctune_study_test"); }

// A study file next to the fixtures (so its relative paths resolve) with
// `text` as its contents.
std::string WriteStudy(const std::string& name, const std::string& text) {
  const std::string path = kFixtures + "/" + name + "_" + std::to_string(::getpid()) + ".toml";
  std::ofstream(path) << text;
  return path;
}

std::string ErrorOf(const std::string& path) {
  try {
    LoadStudy(path);
  } catch (const ParseError& e) {
    fs::remove(path);
    return e.what();
  }
  fs::remove(path);
  return "";
}

const char* kCampaigns = R"(
[[campaign]]
path = "tiny.toml"
)";

TEST(StudyLoader, RefusesAFamilySharingAScenarioWithTraining) {
  // tiny.toml trains on room seed 11 with these options: scenario 0 is shared.
  const std::string path = WriteStudy("overlap", std::string(kCampaigns) + R"(
[[family]]
name = "rooms"
test = ["room:count=3,seed=11,obstacle_count=6,width_m=5,height_m=5,min_start_goal_distance_m=3,timeout_s=15"]
)");
  const std::string e = ErrorOf(path);
  EXPECT_NE(e.find(":5: family 'rooms': scenario 'room:seed=11/0' is also in the campaign 'tiny' training set"),
            std::string::npos)
      << e;
}

TEST(StudyLoader, RefusesAFamilySharingAScenarioWithValidationAtItsLargestSize) {
  // Sized families are checked at max_count: seed 12 is tiny's validation seed.
  const std::string path = WriteStudy("overlap_val", std::string(kCampaigns) + R"(
[[family]]
name = "rooms"
test = ["room:seed=12,obstacle_count=6,width_m=5,height_m=5,min_start_goal_distance_m=3,timeout_s=15"]
pilot = ["room:seed=99,obstacle_count=6,width_m=5,height_m=5,min_start_goal_distance_m=3,timeout_s=15"]
min_count = 1
max_count = 3
)");
  EXPECT_NE(ErrorOf(path).find("validation set"), std::string::npos);
}

TEST(StudyLoader, RefusesAPilotSharingTheTestSet) {
  const std::string path = WriteStudy("pilot_overlap", std::string(kCampaigns) + R"(
[[family]]
name = "rooms"
test = ["room:seed=40,obstacle_count=6,width_m=5,height_m=5,min_start_goal_distance_m=3,timeout_s=15"]
pilot = ["room:seed=40,obstacle_count=6,width_m=5,height_m=5,min_start_goal_distance_m=3,timeout_s=15"]
min_count = 2
max_count = 4
[power]
pilot_count = 10
)");
  EXPECT_NE(ErrorOf(path).find("pilot scenario 'room:seed=40/0' is also in the test set"), std::string::npos);
}

TEST(StudyLoader, ErrorsNameTheLine) {
  EXPECT_NE(ErrorOf(WriteStudy("typo", std::string(kCampaigns) + "[[family]]\nname = \"x\"\ntest = [\"room:count=2,seed=41\"]\ncount = 3\n"))
                .find(":7: unknown key 'family.count'"),
            std::string::npos);
  EXPECT_NE(ErrorOf(WriteStudy("nopilot", std::string(kCampaigns) + "[[family]]\nname = \"x\"\ntest = [\"room:seed=41\"]\n"))
                .find(":4: family.pilot: required"),
            std::string::npos);
  EXPECT_NE(ErrorOf(WriteStudy("nofamily", kCampaigns)).find("at least one [[family]]"), std::string::npos);
  EXPECT_NE(ErrorOf(WriteStudy("badseeds", std::string("seeds = [1, 1]\n") + kCampaigns +
                                               "[[family]]\nname = \"x\"\ntest = [\"room:count=2,seed=41\"]\n"))
                .find(":1: seeds: seed 1 twice"),
            std::string::npos);
  EXPECT_NE(ErrorOf(WriteStudy("badcampaign", "[[campaign]]\npath = \"missing.toml\"\n[[family]]\nname = \"x\"\ntest = [\"room:count=2,seed=41\"]\n"))
                .find(":2: campaign.path: "),
            std::string::npos);
  EXPECT_NE(ErrorOf(WriteStudy("dup", std::string(kCampaigns) + "[[campaign]]\npath = \"tiny.toml\"\n[[family]]\nname = \"x\"\ntest = [\"room:count=2,seed=41\"]\n"))
                .find("\"tiny\" names two controllers"),
            std::string::npos);
}

TEST(StudyLoader, SizedSpecPutsTheCountWhereTheLoaderReadsIt) {
  EXPECT_EQ(SizedSpec("room:seed=5,obstacle_count=3", 40), "room:count=40,seed=5,obstacle_count=3");
  EXPECT_EQ(SizedSpec("map:a/b.yaml,seed=2", 7), "map:a/b.yaml,seed=2,count=7");
}

int RunStudyCli(const fs::path& out, const std::vector<std::string>& extra = {}) {
  std::vector<std::string> argv{"study", kTinyStudy, "--out", out.string(), "--threads", "2", "--progress", "plain"};
  argv.insert(argv.end(), extra.begin(), extra.end());
  return test::RunCli(argv, out.string() + ".log");
}

const fs::path& Reference() {
  static const fs::path d = [] {
    const fs::path p = Root() / "reference";
    EXPECT_EQ(RunStudyCli(p), 0) << Slurp(p.string() + ".log.err");
    return p;
  }();
  return d;
}

// The files of a study that are functions of the study file alone.
std::vector<std::string> StudyFiles() {
  return {"study.md", "study.json", "spread.svg", "success_rooms.svg", "success_fixed.svg",
          "pilot/rooms.json", "families/rooms.json", "families/fixed.json",
          "campaigns/tiny-seed1/best_genome.json", "campaigns/tiny_pipeline-seed2/best_controller.toml"};
}

TEST(Study, TinyStudyWritesTheReport) {
  const fs::path& d = Reference();
  const nlohmann::json j = nlohmann::json::parse(Slurp(d / "study.json"));
  EXPECT_EQ(j["format"], "flctune-study");
  // 2 families x 4 tuned controllers (2 campaigns x 2 seeds) x (template + 1 reference).
  EXPECT_EQ(j["tests"].size(), 16u);
  ASSERT_EQ(j["families"].size(), 2u);
  // tuned x 4, templates x 2 (paper_handmade, tiny_controller), the reference.
  EXPECT_EQ(j["families"][0]["controllers"].size(), 7u);
  // The sized family is within [min_count, max_count]; the fixed one keeps its 4.
  const int rooms = j["families"][0]["episodes"].get<int>();
  EXPECT_GE(rooms, 6);
  EXPECT_LE(rooms, 12);
  EXPECT_EQ(j["families"][1]["episodes"].get<int>(), 4);
  EXPECT_EQ(j["power_plans"][0]["resizable"], true);
  EXPECT_EQ(j["power_plans"][0]["pilot_episodes"].get<int>(), 10);
  // Every p adjusted by Holm is >= its raw p.
  for (const auto& t : j["tests"]) {
    EXPECT_GE(t["mcnemar"]["p_adjusted"].get<double>(), t["mcnemar"]["p_value"].get<double>());
    EXPECT_GE(t["wilcoxon"]["p_adjusted"].get<double>(), t["wilcoxon"]["p_value"].get<double>());
  }
  const std::string md = Slurp(d / "study.md");
  EXPECT_NE(md.find("## Power plan"), std::string::npos);
  EXPECT_NE(md.find("## Spread over seeds"), std::string::npos);
  EXPECT_NE(md.find("| rooms | tiny/s1 | paper_handmade |"), std::string::npos);
  EXPECT_NE(Slurp(d / "spread.svg").find("</svg>"), std::string::npos);
}

TEST(Study, KilledStudyResumesToTheSameFiles) {
  const fs::path d = Root() / "killed";
  const pid_t pid = test::SpawnCli({"study", kTinyStudy, "--out", d.string(), "--threads", "2"}, d.string() + ".log");
  // Kill it once the second campaign has started (the first is finished).
  const fs::path marker = d / "campaigns" / "tiny-seed2" / "checkpoint.json";
  test::WaitForFile(marker, pid);
  ::kill(pid, SIGKILL);
  Wait(pid);
  ASSERT_FALSE(fs::exists(d / "study.md")) << "the study finished before the kill; the test proves less";
  ASSERT_EQ(RunStudyCli(d, {"--resume"}), 0) << Slurp(d.string() + ".log.err");
  for (const std::string& f : StudyFiles()) EXPECT_EQ(Slurp(Reference() / f), Slurp(d / f)) << f;
}

TEST(Study, ResumeReusesFinishedCampaignsAndRefusesAChangedStudy) {
  const fs::path d = Root() / "reuse";
  fs::copy(Reference(), d, fs::copy_options::recursive);
  const std::string log_before = Slurp(d / "campaigns/tiny-seed1/log.csv");  // holds wall-clock times
  fs::remove(d / "study.md");
  fs::remove_all(d / "families");
  ASSERT_EQ(RunStudyCli(d, {"--resume"}), 0) << Slurp(d.string() + ".log.err");
  EXPECT_EQ(Slurp(d / "campaigns/tiny-seed1/log.csv"), log_before) << "a finished campaign was rerun";
  EXPECT_NE(Slurp(d.string() + ".log.err").find("tiny seed 1: finished earlier, reused"), std::string::npos);
  for (const std::string& f : StudyFiles()) EXPECT_EQ(Slurp(Reference() / f), Slurp(d / f)) << f;
  // A fresh start into an existing directory, and a resume of a changed study, are refused.
  EXPECT_EQ(RunStudyCli(d), 1);
  EXPECT_NE(Slurp(d.string() + ".log.err").find("exists; --resume to continue"), std::string::npos);
  const std::string changed = WriteStudy("changed", Slurp(kTinyStudy) + "\n[evaluation]\nseed = 5\n");
  const int code = test::RunCli({"study", changed, "--out", d.string(), "--resume"}, d.string() + ".log2");
  fs::remove(changed);
  EXPECT_EQ(code, 1);
  EXPECT_NE(Slurp(d.string() + ".log2.err").find("changed since this directory was started"), std::string::npos);
}

}  // namespace
}  // namespace flctune::apps
