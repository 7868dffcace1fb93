// The `info`, `infer` and `export` commands, run as a user would (the
// flctune binary through the shell), and the CLI conventions every command
// shares (apps/cli/output.hpp): exit codes 0/1/2, `-` for stdout.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "flctune/core/fld.hpp"
#include "flctune/core/formats.hpp"

namespace fs = std::filesystem;
using namespace flctune::core;

namespace {

struct Result {
  int exit_code = -1;
  std::string out;
  std::string err;
};

fs::path TempDir() {
  const fs::path dir = fs::temp_directory_path() / ("flctune_cli_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir;
}

// Runs `flctune <args>` with stdout and stderr captured to files.
Result RunCli(const std::string& args) {
  const fs::path dir = TempDir();
  const fs::path out = dir / "stdout", err = dir / "stderr";
  const std::string command =
      std::string("'") + FLCTUNE_CLI + "' " + args + " >'" + out.string() + "' 2>'" + err.string() + "'";
  const int status = std::system(command.c_str());
  Result r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = ReadTextFile(out);
  r.err = ReadTextFile(err);
  return r;
}

std::string Quote(const fs::path& p) { return "'" + p.string() + "'"; }

// Largest difference between the output columns of `got` and `expected`.
double MaxError(const Dataset& got, const Dataset& expected) {
  double worst = 0.0;
  if (got.rows.size() != expected.rows.size()) return INFINITY;
  for (std::size_t c = 0; c < expected.names.size(); ++c) {
    const int g = got.FindColumn(expected.names[c]);
    if (g < 0) return INFINITY;
    for (std::size_t r = 0; r < expected.rows.size(); ++r) {
      const double a = got.rows[r][g], b = expected.rows[r][c];
      if (std::isnan(a) || std::isnan(b)) {
        if (std::isnan(a) != std::isnan(b)) return INFINITY;
        continue;
      }
      worst = std::max(worst, std::fabs(a - b));
    }
  }
  return worst;
}

}  // namespace

TEST(Cli, InferReproducesTheFuzzyliteExamples) {
  const fs::path root = FLCTUNE_FUZZYLITE_EXAMPLES;
  if (!fs::is_directory(root)) GTEST_SKIP() << "fuzzylite examples not found at " << root;
  int reproduced = 0;
  for (const char* name : {"mamdani/SimpleDimmer", "mamdani/SimpleDimmerChained", "hybrid/tipper",
                           "takagi-sugeno/octave/sugeno_tip_calculator", "tsukamoto/tsukamoto", "mamdani/Laundry"}) {
    const fs::path fll = root / (std::string(name) + ".fll"), fld = root / (std::string(name) + ".fld");
    const Result r = RunCli("infer " + Quote(fll) + " --data " + Quote(fld));
    ASSERT_EQ(r.exit_code, 0) << name << ": " << r.err;
    const double error = MaxError(ReadFld(r.out, "stdout"), ReadFld(ReadTextFile(fld), fld.string()));
    EXPECT_LE(error, 1e-6) << name;
    reproduced += error <= 1e-6;
  }
  EXPECT_EQ(reproduced, 6);
}

TEST(Cli, InferWritesTheOutputFileAtomically) {
  const fs::path root = FLCTUNE_FUZZYLITE_EXAMPLES;
  if (!fs::is_directory(root)) GTEST_SKIP() << "fuzzylite examples not found";
  const fs::path dir = TempDir();
  const fs::path out = dir / "out.fld";
  const Result r = RunCli("infer " + Quote(root / "hybrid/tipper.fll") + " --data " + Quote(root / "hybrid/tipper.fld") +
                       " -o " + Quote(out));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(r.out.empty());
  const Dataset d = ReadFld(ReadTextFile(out), out.string());
  EXPECT_EQ(d.names, (std::vector<std::string>{"service", "food", "mTip", "tsTip"}));
  EXPECT_EQ(d.rows.size(), 1024u);
  for (const auto& entry : fs::directory_iterator(dir)) {
    EXPECT_EQ(entry.path().string().find(".tmp."), std::string::npos) << "leftover " << entry.path();
  }
}

TEST(Cli, BadRuleSetGivesFileLineAndExitOne) {
  const fs::path bad = fs::path(FLCTUNE_FIXTURES_DIR) / "core" / "bad_unknown_term.fll";
  for (const std::string command : {"info ", "export --format fis ", "infer --data /dev/null "}) {
    const Result r = RunCli(command + Quote(bad));
    EXPECT_EQ(r.exit_code, 1) << command;
    EXPECT_NE(r.err.find(bad.string() + ":6: "), std::string::npos) << command << ": " << r.err;
    EXPECT_NE(r.err.find("expected a term kind"), std::string::npos) << r.err;
  }
  const Result missing = RunCli("info /nonexistent/rules.fll");
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.err.find("/nonexistent/rules.fll: cannot open"), std::string::npos) << missing.err;
}

TEST(Cli, BadDatasetGivesFileLine) {
  const fs::path dir = TempDir();
  const fs::path fll = dir / "ok.fll", fld = dir / "bad.fld";
  std::ofstream(fll) << "Engine: ok\nInputVariable: a\n  term: t Ramp 0 1\nOutputVariable: y\n"
                        "  defuzzifier: WeightedAverage\n  term: c Constant 1\nRuleBlock: b\n"
                        "  rule: if a is t then y is c\n";
  std::ofstream(fld) << "a\n0.5\nzero\n";
  const Result r = RunCli("infer " + Quote(fll) + " --data " + Quote(fld));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find(fld.string() + ":3: expected a number, found 'zero'"), std::string::npos) << r.err;
  std::ofstream(fld, std::ios::trunc) << "b\n0.5\n";
  const Result missing = RunCli("infer " + Quote(fll) + " --data " + Quote(fld));
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.err.find("missing: a"), std::string::npos) << missing.err;
}

TEST(Cli, InvalidEngineListsEveryProblem) {
  const fs::path dir = TempDir();
  const fs::path fll = dir / "invalid.fll";
  std::ofstream(fll) << "Engine: invalid\nInputVariable: a\n  range: 1 0\n  term: t Triangle 2 1 0\n"
                        "OutputVariable: y\n  term: c Constant 1\nRuleBlock: b\n  rule: if a is t then y is c\n";
  const Result info = RunCli("info " + Quote(fll));
  EXPECT_EQ(info.exit_code, 1);
  EXPECT_NE(info.out.find("Validation: 3 problems"), std::string::npos) << info.out;
  const Result exported = RunCli("export --format fll " + Quote(fll));
  EXPECT_EQ(exported.exit_code, 1);
  EXPECT_NE(exported.err.find("3 problems"), std::string::npos) << exported.err;
  EXPECT_NE(exported.err.find("needs a defuzzifier"), std::string::npos) << exported.err;
}

TEST(Cli, ExportThenInferGivesTheSameOutputs) {
  const fs::path root = FLCTUNE_FUZZYLITE_EXAMPLES;
  if (!fs::is_directory(root)) GTEST_SKIP() << "fuzzylite examples not found";
  const fs::path dir = TempDir();
  const fs::path fll = root / "mamdani/ObstacleAvoidance.fll", fld = root / "mamdani/ObstacleAvoidance.fld";
  const Dataset expected = ReadFld(ReadTextFile(fld), fld.string());
  for (const char* format : {"fll", "json", "fis", "fcl"}) {
    const fs::path exported = dir / (std::string("exported.") + format);
    const Result e = RunCli(std::string("export ") + Quote(fll) + " --format " + format + " -o " + Quote(exported));
    ASSERT_EQ(e.exit_code, 0) << format << ": " << e.err;
    const Result r = RunCli("infer " + Quote(exported) + " --data " + Quote(fld));
    ASSERT_EQ(r.exit_code, 0) << format << ": " << r.err;
    EXPECT_LE(MaxError(ReadFld(r.out, "stdout"), expected), 1e-6) << format;
  }
  const Result bad_format = RunCli("export " + Quote(fll) + " --format yaml");
  EXPECT_EQ(bad_format.exit_code, 2);  // a usage error
  EXPECT_NE(bad_format.err.find("expected fll, fis, fcl, json or c"), std::string::npos);
}

TEST(Cli, InfoDescribesTheEngine) {
  const fs::path root = FLCTUNE_FUZZYLITE_EXAMPLES;
  if (!fs::is_directory(root)) GTEST_SKIP() << "fuzzylite examples not found";
  const Result r = RunCli("info " + Quote(root / "hybrid/tipper.fll"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("Type: Hybrid"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("Inputs (2):"), std::string::npos);
  EXPECT_NE(r.out.find("if service is excellent or food is delicious then mTip is generous with 0.5"),
            std::string::npos);
  EXPECT_NE(r.out.find("Validation: ok"), std::string::npos);
}

TEST(Cli, HelpForEveryCommand) {
  for (const char* command : {"info", "infer", "export"}) {
    const Result r = RunCli(std::string(command) + " --help");
    EXPECT_EQ(r.exit_code, 0) << command;
    EXPECT_NE(r.out.find("ruleset"), std::string::npos) << r.out;
  }
}

TEST(Cli, ExitCodes) {
  const fs::path paper = fs::path(FLCTUNE_SOURCE_DIR) / "configs/controllers/paper_handmade.fll";
  // 0: success and --help / --version.
  EXPECT_EQ(RunCli("info " + Quote(paper)).exit_code, 0);
  EXPECT_EQ(RunCli("--version").exit_code, 0);
  EXPECT_EQ(RunCli("export --help").exit_code, 0);
  // 2: usage errors (CLI11's own codes were 105..109).
  for (const std::string& args : std::vector<std::string>{"", "no-such-command", "info", "info " + Quote(paper) + " extra",
                                 "info " + Quote(paper) + " --no-such-option", "export " + Quote(paper),
                                 "export " + Quote(paper) + " --format yaml", "eval " + Quote(paper),
                                 "compare " + Quote(paper) + " --scenarios room:count=1 --progress fancy",
                                 "eval " + Quote(paper) + " --scenarios room:count=1 --threads -3"}) {
    const Result r = RunCli(args);
    EXPECT_EQ(r.exit_code, 2) << "flctune " << args << "\n" << r.err;
    EXPECT_FALSE(r.err.empty()) << args;
  }
  // 1: runtime errors (a file that does not exist or does not parse).
  EXPECT_EQ(RunCli("info /nonexistent.fll").exit_code, 1);
  EXPECT_EQ(RunCli("export /nonexistent.fll --format fis").exit_code, 1);
}

TEST(Cli, DashIsStdoutAndJsonParses) {
  const fs::path dir = TempDir() / "dash";
  fs::create_directories(dir);
  const fs::path paper = fs::path(FLCTUNE_SOURCE_DIR) / "configs/controllers/paper_handmade.fll";
  // Run from `dir`, so a file named '-' would show there.
  const std::string here = fs::current_path().string();
  fs::current_path(dir);
  const Result json = RunCli("export " + Quote(paper) + " --format json -o -");
  const Result info = RunCli("info " + Quote(paper) + " --json -");
  const Result info_file = RunCli("info " + Quote(paper) + " --json info.json");
  const bool dash_file = fs::exists(dir / "-");
  fs::current_path(here);
  ASSERT_EQ(json.exit_code, 0) << json.err;
  EXPECT_FALSE(dash_file) << "a file named '-' was created";
  EXPECT_NO_THROW(ReadRuleSet(json.out, RuleSetFormat::kJson, "stdout"));
  ASSERT_EQ(info.exit_code, 0) << info.err;
  nlohmann::json j;
  ASSERT_NO_THROW(j = nlohmann::json::parse(info.out)) << info.out;
  EXPECT_EQ(j["name"], "paper_handmade");
  EXPECT_EQ(j["inputs"].size(), 6u);
  EXPECT_EQ(j["outputs"].size(), 5u);
  EXPECT_TRUE(j["validation"]["ok"].get<bool>());
  EXPECT_EQ(j["type"], "TakagiSugeno");
  // --json FILE: the text on stdout as before, the same JSON in the file.
  ASSERT_EQ(info_file.exit_code, 0) << info_file.err;
  EXPECT_NE(info_file.out.find("Validation: ok"), std::string::npos);
  EXPECT_EQ(nlohmann::json::parse(ReadTextFile((dir / "info.json").string())), j);
}

TEST(Cli, EmptyAndOutputlessRuleSetsAreRejected) {
  const fs::path dir = TempDir();
  const fs::path empty = dir / "empty.fll", no_rules = dir / "no_rules.fll", no_outputs = dir / "no_outputs.fll";
  std::ofstream(empty) << "Engine: empty\n";
  std::ofstream(no_rules) << "Engine: no_rules\nInputVariable: a\n  term: t Ramp 0 1\nOutputVariable: y\n"
                             "  defuzzifier: WeightedAverage\n  term: c Constant 1\n";
  std::ofstream(no_outputs) << "Engine: no_outputs\nInputVariable: a\n  term: t Ramp 0 1\n";
  for (const fs::path& f : {empty, no_rules, no_outputs}) {
    const Result info = RunCli("info " + Quote(f));
    EXPECT_EQ(info.exit_code, 1) << f;
    EXPECT_NE(info.out.find("the engine has no rules"), std::string::npos) << info.out;
    const Result exported = RunCli("export --format fis " + Quote(f));
    EXPECT_EQ(exported.exit_code, 1) << f;
    EXPECT_NE(exported.err.find(f.string() + ":"), std::string::npos) << exported.err;
    EXPECT_NE(exported.err.find("no rules"), std::string::npos) << exported.err;
  }
  EXPECT_NE(RunCli("info " + Quote(empty)).out.find("no output variables"), std::string::npos);
  EXPECT_NE(RunCli("info " + Quote(no_outputs)).out.find("no output variables"), std::string::npos);
}
