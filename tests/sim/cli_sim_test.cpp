// The simulator commands end to end: eval / trace / render, and bad input.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

namespace {

struct CliRun {
  int status;
  std::string out;
};

// stdout and stderr merged, or stdout alone (for outputs that must parse).
CliRun Cli(const std::string& args, bool with_stderr = true) {
  const std::string cmd = std::string(FLCTUNE_CLI) + " " + args + (with_stderr ? " 2>&1" : " 2>/dev/null");
  CliRun r{-1, ""};
  FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) return r;
  char buf[4096];
  while (fgets(buf, sizeof buf, p) != nullptr) r.out += buf;
  r.status = pclose(p);
  return r;
}

CliRun CliStdout(const std::string& args) { return Cli(args, false); }

std::string Controller() { return std::string(FLCTUNE_SOURCE_DIR) + "/configs/controllers/paper_handmade.fll"; }
std::string Tmp(const std::string& name) { return ::testing::TempDir() + "flctune_sim_" + name; }

TEST(CliSim, EvalWritesJsonAndTraceCsv) {
  const std::string json = Tmp("eval.json");
  const CliRun r = Cli("eval " + Controller() + " --scenarios room:count=2,seed=4 --threads 2 --json " + json);
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("success_rate"), std::string::npos);
  std::ifstream in(json);
  std::stringstream ss;
  ss << in.rdbuf();
  for (const char* key : {"\"episodes\"", "\"success_rate\"", "\"collision_rate\"", "\"timeout_rate\"", "\"mean_time\"",
                          "\"mean_path_ratio\"", "\"mean_barn_score\"", "\"outcome\""}) {
    EXPECT_NE(ss.str().find(key), std::string::npos) << key;
  }
  const std::string csv = Tmp("trace.csv");
  const CliRun t = Cli("trace " + Controller() + " --scenarios room:count=2,seed=4 --index 1 -o " + csv);
  ASSERT_EQ(t.status, 0) << t.out;
  std::ifstream tin(csv);
  std::string header;
  std::getline(tin, header);
  EXPECT_EQ(header.rfind("time_s,x_m,y_m,yaw_rad", 0), 0u);
  const std::string svg = Tmp("ep.svg");
  const CliRun s = Cli("render " + Controller() + " --scenarios room:count=2,seed=4 --index 0 -o " + svg);
  ASSERT_EQ(s.status, 0) << s.out;
}

TEST(CliSim, JsonDashIsStdoutAndParses) {
  const std::string set = " --scenarios room:count=2,seed=4 ";
  const CliRun eval = CliStdout("eval " + Controller() + set + "--json - --progress plain");
  ASSERT_EQ(eval.status, 0) << eval.out;
  nlohmann::json j;
  ASSERT_NO_THROW(j = nlohmann::json::parse(eval.out)) << eval.out;
  EXPECT_EQ(j["aggregates"]["episodes"], 2);
  const CliRun compare = CliStdout("compare " + Controller() + " " + Controller() + set + "--json - --quiet");
  ASSERT_EQ(compare.status, 0) << compare.out;
  ASSERT_NO_THROW(j = nlohmann::json::parse(compare.out)) << compare.out;
  ASSERT_EQ(j["tests"].size(), 1u);
  EXPECT_EQ(j["tests"][0]["wilcoxon"]["p_adjusted"], 1.0);
  EXPECT_EQ(j["tests"][0]["mcnemar"]["p_adjusted"], 1.0);
  const CliRun scenarios = CliStdout("scenarios room:count=2,seed=4 --json -");
  ASSERT_EQ(scenarios.status, 0) << scenarios.out;
  ASSERT_NO_THROW(j = nlohmann::json::parse(scenarios.out)) << scenarios.out;
  EXPECT_EQ(j["count"], 2);
  // -o - for render and trace: the file on stdout, the summary on stderr.
  const CliRun svg = CliStdout("render " + Controller() + set + "--index 0 -o -");
  ASSERT_EQ(svg.status, 0);
  EXPECT_EQ(svg.out.rfind("<?xml", 0), 0u) << svg.out.substr(0, 200);
  const CliRun csv = CliStdout("trace " + Controller() + set + "--index 0 -o -");
  ASSERT_EQ(csv.status, 0);
  EXPECT_EQ(csv.out.rfind("time_s,x_m,y_m,yaw_rad", 0), 0u) << csv.out.substr(0, 200);
  // Plain progress: lines, no escape codes (stderr merged here).
  const CliRun plain = Cli("eval " + Controller() + " --scenarios room:count=20,seed=4 --progress plain");
  ASSERT_EQ(plain.status, 0) << plain.out;
  EXPECT_NE(plain.out.find("eval: episodes 20 / 20\n"), std::string::npos) << plain.out;
  EXPECT_EQ(plain.out.find('\033'), std::string::npos);
}

TEST(CliSim, BadInputFailsWithAMessage) {
  CliRun r = Cli("eval /nonexistent.fll --scenarios room:count=1");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.out.find("/nonexistent.fll"), std::string::npos) << r.out;
  r = Cli("trace " + Controller() + " --scenarios room:count=2 --index 5 -o " + Tmp("x.csv"));
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.out.find("out of range"), std::string::npos) << r.out;
  const std::string bad = Tmp("bad_robot.toml");
  std::ofstream(bad) << "[robot]\nradius_m = -1\n";
  r = Cli("eval " + Controller() + " --scenarios room:count=1 --robot " + bad);
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.out.find("bad_robot.toml:2: robot.radius_m: RobotDef::radius_m"), std::string::npos) << r.out;
}

std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Memory off is today's controller: a controller TOML that names only the
// rule set gives byte for byte the JSON of the bare rule set (but for the
// "controller" field, which names the file given).
TEST(CliSim, ControllerTomlWithOnlyTheRulesEvaluatesLikeTheRuleSet) {
  const std::string toml = Tmp("only_rules.toml");
  std::ofstream(toml) << "description = \"the bare rules\"\nrules = \"" << Controller() << "\"\n";
  int n = 0;
  for (const char* set : {"room:count=3,seed=8", "corridor:count=2,seed=8", "dynamic:count=2,seed=8"}) {
    const std::string a = Tmp("bare_" + std::to_string(n) + ".json"), b = Tmp("toml_" + std::to_string(n) + ".json");
    ++n;
    const CliRun ra = Cli("eval " + Controller() + " --scenarios " + set + " --threads 2 --quiet --json " + a);
    const CliRun rb = Cli("eval " + toml + " --scenarios " + set + " --threads 2 --quiet --json " + b);
    ASSERT_EQ(ra.status, 0) << ra.out;
    ASSERT_EQ(rb.status, 0) << rb.out;
    std::string ja = ReadAll(a), jb = ReadAll(b);
    const std::string ca = "\"controller\": \"" + Controller() + "\"", cb = "\"controller\": \"" + toml + "\"";
    ASSERT_NE(ja.find(ca), std::string::npos) << ja.substr(0, 200);
    ASSERT_NE(jb.find(cb), std::string::npos) << jb.substr(0, 200);
    jb.replace(jb.find(cb), cb.size(), ca);
    EXPECT_EQ(ja, jb) << set;
    EXPECT_NE(ja.find("\"outcome\""), std::string::npos);
  }
}

// The shipped pipeline controllers run through the CLI (map mode on
// generated worlds, which come with a map).
TEST(CliSim, ShippedPipelineControllersEvaluate) {
  for (const char* name : {"handmade_memory.toml", "handmade_map.toml", "handmade_online.toml"}) {
    const std::string file = std::string(FLCTUNE_SOURCE_DIR) + "/configs/controllers/" + name;
    const CliRun r = Cli("eval " + file + " --scenarios room:count=2,seed=8 --quiet");
    EXPECT_EQ(r.status, 0) << name << ": " << r.out;
    EXPECT_NE(r.out.find("success_rate"), std::string::npos) << name;
  }
}

}  // namespace
