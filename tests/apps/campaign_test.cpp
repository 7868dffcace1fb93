// `flctune tune` end to end on a tiny campaign (tests/fixtures/apps/tiny.toml:
// 4 genomes x 2 short scenarios x a few generations), run as a child
// process: thread-count independence, SIGKILL + --resume and SIGINT/SIGTERM +
// --resume give the bytes of an uninterrupted run (exit codes 130/143), plain
// progress prints one line per generation, usage errors exit 2, every output
// exists and parses, the reported best is the validation-best.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "support/cli.hpp"
#include "flctune/apps/campaign_config.hpp"
#include "flctune/apps/controller_file.hpp"
#include "flctune/core/formats.hpp"
#include "flctune/core/fll.hpp"
#include "flctune/optimizers/checkpoint.hpp"

namespace fs = std::filesystem;
using namespace flctune;

namespace {

const std::string kTiny = std::string(FLCTUNE_FIXTURES_DIR) + "/apps/tiny.toml";

using test::ExpectSameOutputs;
using test::Slurp;
using test::SpawnCli;
using test::Wait;
using test::WaitForFile;

fs::path TempRoot() { return test::TempRoot("flctune_campaign_test"); }

int Tune(const fs::path& out, const std::vector<std::string>& extra) {
  std::vector<std::string> args = {"tune", kTiny, "--out", out.string()};
  args.insert(args.end(), extra.begin(), extra.end());
  return test::RunCli(args, out.string() + ".log");
}

// The uninterrupted reference run, shared by the tests (6 generations).
const fs::path& Reference() {
  static const fs::path dir = [] {
    const fs::path d = TempRoot() / "reference";
    EXPECT_EQ(Tune(d, {"--threads", "1", "--set", "budget.generations=6"}), 0) << Slurp(d.string() + ".log.err");
    return d;
  }();
  return dir;
}

}  // namespace

TEST(Tune, ThreadCountDoesNotChangeTheResult) {
  const fs::path two = TempRoot() / "threads2";
  ASSERT_EQ(Tune(two, {"--threads", "2", "--set", "budget.generations=6"}), 0) << Slurp(two.string() + ".log.err");
  ExpectSameOutputs(Reference(), two);
}

TEST(Tune, EveryOutputExistsAndParses) {
  const fs::path& d = Reference();
  for (const char* f : {"campaign.toml", "log.csv", "checkpoint.json", "best.fll", "best.fis", "best.fcl", "best.json",
                        "best_genome.json", "summary.json", "report.md", "comparison.md", "comparison.json",
                        "convergence.svg", "mf_goal_heading.svg", "trajectory_0.svg"}) {
    EXPECT_TRUE(fs::exists(d / f)) << f;
  }
  const core::Engine fll = core::ReadRuleSetFile((d / "best.fll").string());
  for (const char* f : {"best.fis", "best.fcl", "best.json"}) {
    const core::Engine e = core::ReadRuleSetFile((d / f).string());
    ASSERT_EQ(e.inputs.size(), fll.inputs.size()) << f;
    for (std::size_t v = 0; v < e.inputs.size(); ++v) {
      ASSERT_EQ(e.inputs[v].terms.size(), fll.inputs[v].terms.size()) << f;
      for (std::size_t t = 0; t < e.inputs[v].terms.size(); ++t) {
        EXPECT_EQ(e.inputs[v].terms[t].parameters, fll.inputs[v].terms[t].parameters) << f << " " << e.inputs[v].name;
      }
    }
  }
  for (const char* f : {"best_genome.json", "summary.json", "comparison.json", "checkpoint.json"}) {
    EXPECT_NO_THROW({
      const nlohmann::json j = nlohmann::json::parse(Slurp(d / f));
      EXPECT_TRUE(j.is_object()) << f;
    }) << f;
  }
  // The resolved campaign is a campaign: it loads with every default filled in.
  EXPECT_NO_THROW(apps::LoadCampaign((d / "campaign.toml").string()));
  // log.csv: a header and one row per generation 0..6.
  std::istringstream log(Slurp(d / "log.csv"));
  std::string line;
  std::getline(log, line);
  EXPECT_EQ(line, "generation,evaluations,best,mean,std,validation,elapsed_s");
  int rows = 0;
  while (std::getline(log, line)) ++rows;
  EXPECT_EQ(rows, 7);
  const std::string report = Slurp(d / "report.md");
  EXPECT_NE(report.find("![convergence](convergence.svg)"), std::string::npos);
  EXPECT_NE(Slurp(d / "convergence.svg").find("<svg"), std::string::npos);
}

TEST(Tune, ReportedBestIsTheValidationBestAndDecodesToBestFll) {
  const fs::path& d = Reference();
  const nlohmann::json genome = nlohmann::json::parse(Slurp(d / "best_genome.json"));
  const nlohmann::json summary = nlohmann::json::parse(Slurp(d / "summary.json"));
  const double best = opt::DecodeDouble(genome["validation_cost"].get<std::string>());
  // Every validation cost ever logged, and the template's, is >= the reported one.
  double lowest = summary["template_validation_cost"].get<double>();
  std::istringstream log(Slurp(d / "log.csv"));
  std::string line;
  std::getline(log, line);
  while (std::getline(log, line)) {
    const std::string v = line.substr(0, line.rfind(',')).substr(line.substr(0, line.rfind(',')).rfind(',') + 1);
    if (v != "nan") lowest = std::min(lowest, std::stod(v));
  }
  EXPECT_LE(best, lowest + 1e-12);
  EXPECT_EQ(summary["best_validation_cost"].get<double>(), best);
  // best.fll is exactly the decoded validation-best genome.
  const apps::CampaignConfig config = apps::LoadCampaign(kTiny);
  const apps::CampaignInputs inputs = apps::PrepareCampaign(config);
  std::vector<double> genes;
  for (const auto& g : genome["genes"]) genes.push_back(opt::DecodeDouble(g["hex"].get<std::string>()));
  ASSERT_EQ(static_cast<int>(genes.size()), inputs.codec.dimension());
  for (std::size_t i = 0; i < genes.size(); ++i) EXPECT_EQ(genome["genes"][i]["name"], inputs.codec.names()[i]);
  EXPECT_EQ(core::WriteFll(inputs.codec.Decode(genes)), Slurp(d / "best.fll"));
}

TEST(Tune, KilledRunResumesToTheSameBytes) {
  const fs::path d = TempRoot() / "killed";
  const pid_t pid = SpawnCli({"tune", kTiny, "--out", d.string(), "--threads", "2", "--set", "budget.generations=6"},
                          d.string() + ".log");
  ASSERT_TRUE(WaitForFile(d / "checkpoint.json", pid));
  ::kill(pid, SIGKILL);
  Wait(pid);
  const nlohmann::json cp = opt::ReadCheckpoint((d / "checkpoint.json").string());
  EXPECT_LT(cp["generation"].get<int>(), 6) << "the run finished before the kill; the test proves less";
  ASSERT_EQ(Tune(d, {"--resume", "--threads", "1", "--set", "budget.generations=6"}), 0) << Slurp(d.string() + ".log.err");
  ExpectSameOutputs(Reference(), d);
}

// SIGINT and SIGTERM (Slurm's preemption) both finish the generation, write
// the checkpoint and exit 128 + signal; --resume gives the uninterrupted bytes.
void InterruptAndResume(int signal, const std::string& name) {
  const fs::path d = TempRoot() / name;
  const pid_t pid = SpawnCli({"tune", kTiny, "--out", d.string(), "--threads", "2", "--set", "budget.generations=6"},
                          d.string() + ".log");
  ASSERT_TRUE(WaitForFile(d / "checkpoint.json", pid));
  ::kill(pid, signal);
  const int code = Wait(pid);
  if (code != 0) {
    EXPECT_EQ(code, 128 + signal) << Slurp(d.string() + ".log.err");
    EXPECT_NE(Slurp(d.string() + ".log.err").find("--resume"), std::string::npos);
    EXPECT_NE(Slurp(d.string() + ".log.err").find(signal == SIGTERM ? "SIGTERM" : "SIGINT"), std::string::npos);
    const nlohmann::json cp = opt::ReadCheckpoint((d / "checkpoint.json").string());
    EXPECT_FALSE(cp["campaign"]["finished"].get<bool>());
  } else {
    std::printf("  note: the run finished before %s arrived; only the resume was checked\n", name.c_str());
  }
  ASSERT_EQ(Tune(d, {"--resume", "--set", "budget.generations=6"}), 0) << Slurp(d.string() + ".log.err");
  ExpectSameOutputs(Reference(), d);
}

TEST(Tune, SigintExits130WithCheckpointAndResumes) { InterruptAndResume(SIGINT, "sigint"); }

TEST(Tune, SigtermExits143WithCheckpointAndResumes) { InterruptAndResume(SIGTERM, "sigterm"); }

TEST(Tune, PlainProgressUnderAPipePrintsOneLinePerGeneration) {
  // stderr is a file here, not a terminal: auto means plain, no escape codes.
  for (const char* mode : {"auto", "plain"}) {
    const fs::path d = TempRoot() / (std::string("progress_") + mode);
    ASSERT_EQ(Tune(d, {"--set", "budget.generations=3", "--progress", mode}), 0) << Slurp(d.string() + ".log.err");
    const std::string err = Slurp(d.string() + ".log.err");
    EXPECT_EQ(err.find('\033'), std::string::npos) << err;
    EXPECT_EQ(err.find('\r'), std::string::npos) << err;
    std::istringstream lines(err);
    std::vector<std::string> generations;
    for (std::string line; std::getline(lines, line);) {
      if (line.rfind("generation ", 0) == 0) generations.push_back(line);
    }
    // Generation 0 (the initial population) and 1..3.
    ASSERT_EQ(generations.size(), 4u) << err;
    for (int g = 0; g <= 3; ++g) {
      EXPECT_EQ(generations[static_cast<std::size_t>(g)].rfind("generation " + std::to_string(g) + "/3 ", 0), 0u)
          << generations[static_cast<std::size_t>(g)];
    }
  }
  const fs::path quiet = TempRoot() / "progress_quiet";
  ASSERT_EQ(Tune(quiet, {"--set", "budget.generations=2", "--quiet"}), 0);
  EXPECT_EQ(Slurp(quiet.string() + ".log.err").find("generation"), std::string::npos);
}

TEST(Tune, UsageErrorsExit2) {
  const fs::path d = TempRoot() / "usage";
  EXPECT_EQ(Tune(d, {"--no-such-option"}), 2);
  EXPECT_EQ(Tune(d, {"--progress", "fancy"}), 2);
  EXPECT_EQ(Tune(d, {"--islands", "--master-worker"}), 2);
  EXPECT_FALSE(fs::exists(d));
}

TEST(Tune, CmaesCampaignKilledOnTwoThreadsResumesToTheBytesOfOneThread) {
  // method = "cmaes+nlopt" goes through the same campaign loop as the GA:
  // a SIGKILL on 2 threads, a resume on 1, the bytes of an uninterrupted run on 1.
  const std::vector<std::string> set = {"--set", "optimizer.method=\"cmaes+nlopt\"", "--set", "budget.generations=5",
                                        "--set", "optimizer.nlopt.max_evaluations=6"};
  const fs::path ref = TempRoot() / "cmaes-reference";
  std::vector<std::string> args = {"--threads", "1"};
  args.insert(args.end(), set.begin(), set.end());
  ASSERT_EQ(Tune(ref, args), 0) << Slurp(ref.string() + ".log.err");
  const nlohmann::json done = opt::ReadCheckpoint((ref / "checkpoint.json").string());
  EXPECT_EQ(done["optimizer"]["format"], "flctune.opt.cmaes_state");
  EXPECT_EQ(done["method"], "cmaes+nlopt");

  const fs::path d = TempRoot() / "cmaes-killed";
  std::vector<std::string> run = {"tune", kTiny, "--out", d.string(), "--threads", "2"};
  run.insert(run.end(), set.begin(), set.end());
  const pid_t pid = SpawnCli(run, d.string() + ".log");
  ASSERT_TRUE(WaitForFile(d / "checkpoint.json", pid));
  ::kill(pid, SIGKILL);
  Wait(pid);
  args = {"--resume", "--threads", "1"};
  args.insert(args.end(), set.begin(), set.end());
  ASSERT_EQ(Tune(d, args), 0) << Slurp(d.string() + ".log.err");
  ExpectSameOutputs(ref, d);
}

TEST(Tune, RunDirectoryRules) {
  const fs::path& d = Reference();
  // An existing run directory is never overwritten without --force.
  EXPECT_EQ(Tune(d, {"--set", "budget.generations=6"}), 1);
  EXPECT_NE(Slurp(d.string() + ".log.err").find("--force"), std::string::npos);
  // Nothing to resume.
  const fs::path none = TempRoot() / "none";
  EXPECT_EQ(Tune(none, {"--resume"}), 1);
  EXPECT_FALSE(fs::exists(none));
  // Resuming with another campaign is refused.
  const fs::path other = TempRoot() / "other";
  ASSERT_EQ(Tune(other, {"--set", "budget.generations=1"}), 0);
  EXPECT_EQ(Tune(other, {"--resume", "--set", "budget.generations=2"}), 1);
  EXPECT_NE(Slurp(other.string() + ".log.err").find("differs"), std::string::npos);
  // Resuming a finished run only rewrites the outputs, to the same bytes.
  const std::string before = Slurp(other / "best_genome.json");
  ASSERT_EQ(Tune(other, {"--resume", "--set", "budget.generations=1"}), 0);
  EXPECT_EQ(Slurp(other / "best_genome.json"), before);
}

// A campaign whose template is a controller TOML and whose genome holds
// pipeline genes after the rule set's: the run writes best_controller.toml
// with the decoded pipeline, and the template genome is the template.
TEST(Tune, PipelineGenesAreTunedAndWrittenToBestController) {
  const std::string file = std::string(FLCTUNE_FIXTURES_DIR) + "/apps/tiny_pipeline.toml";
  const apps::CampaignConfig config = apps::LoadCampaign(file);
  const apps::CampaignInputs inputs = apps::PrepareCampaign(config);
  const int rule_genes = inputs.codec.rules().dimension();
  ASSERT_EQ(inputs.codec.dimension(), rule_genes + 3);
  EXPECT_EQ(inputs.codec.names()[static_cast<std::size_t>(rule_genes)], "pipeline.memory_s");
  EXPECT_EQ(inputs.codec.names().back(), "pipeline.outer_deg");
  // The template genome decodes to the template's pipeline, bit for bit.
  const sim::PipelineOptions t = inputs.codec.DecodePipeline(inputs.codec.template_genome());
  EXPECT_EQ(t.perception.memory_s, 3.0);
  EXPECT_EQ(t.guidance.lookahead_m, 0.8);
  EXPECT_EQ(t.perception.side_outer_rad, inputs.template_pipeline.perception.side_outer_rad);
  EXPECT_EQ(t.guidance.mode, sim::GuidanceMode::kOnline);
  // The ends of the genes are the ends of the ranges.
  std::vector<double> g = inputs.codec.template_genome();
  for (int k = 0; k < 3; ++k) g[static_cast<std::size_t>(rule_genes + k)] = 1.0;
  const sim::PipelineOptions hi = inputs.codec.DecodePipeline(g);
  EXPECT_EQ(hi.perception.memory_s, 5.0);
  EXPECT_EQ(hi.guidance.lookahead_m, 1.5);
  EXPECT_NEAR(hi.perception.side_outer_rad, 90.0 * 3.141592653589793 / 180.0, 1e-15);

  const fs::path d = TempRoot() / "pipeline";
  ASSERT_EQ(test::RunCli({"tune", file, "--out", d.string(), "--threads", "2"}, d.string() + ".log"), 0)
      << Slurp(d.string() + ".log.err");
  const nlohmann::json genome = nlohmann::json::parse(Slurp(d / "best_genome.json"));
  std::vector<double> best;
  for (const auto& gene : genome["genes"]) best.push_back(opt::DecodeDouble(gene["hex"].get<std::string>()));
  ASSERT_EQ(static_cast<int>(best.size()), inputs.codec.dimension());
  const apps::ControllerFile tuned = apps::LoadControllerFile((d / "best_controller.toml").string());
  EXPECT_EQ(tuned.rules_path, (d / "best.fll").lexically_normal().string());
  const sim::PipelineOptions want = inputs.codec.DecodePipeline(best);
  EXPECT_EQ(tuned.pipeline.perception.memory_s, want.perception.memory_s);
  EXPECT_EQ(tuned.pipeline.guidance.lookahead_m, want.guidance.lookahead_m);
  EXPECT_EQ(tuned.pipeline.perception.side_outer_rad, want.perception.side_outer_rad);
  EXPECT_EQ(tuned.pipeline.guidance.mode, sim::GuidanceMode::kOnline);
  // The resolved campaign holds the pipeline genes and reads back to itself.
  const std::string resolved = Slurp(d / "campaign.toml");
  EXPECT_NE(resolved.find("[[tunable.pipeline]]"), std::string::npos);
  EXPECT_EQ(apps::WriteResolvedCampaign(apps::ParseCampaign(resolved, (d / "campaign.toml").string())), resolved);
}

TEST(Tune, PipelineGeneOutsideItsRangeIsRefusedWithItsLine) {
  const std::string dir = std::string(FLCTUNE_FIXTURES_DIR) + "/apps/";
  std::string text = Slurp(dir + "tiny_pipeline.toml");
  const std::string from = "lower = 0.4\nupper = 1.5";
  text.replace(text.find(from), from.size(), "lower = 1.0\nupper = 1.5");  // the template's 0.8 lies outside
  const apps::CampaignConfig config = apps::ParseCampaign(text, dir + "bad_pipeline.toml");
  try {
    apps::PrepareCampaign(config);
    FAIL() << "expected a ParseError";
  } catch (const ParseError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("bad_pipeline.toml:"), std::string::npos) << m;
    EXPECT_NE(m.find("lookahead_m"), std::string::npos) << m;
    EXPECT_NE(m.find("outside [1, 1.5]"), std::string::npos) << m;
  }
}

// A campaign whose robot comes from a robot file: the run's resolved
// campaign.toml holds every value of the robot file (issue 16: before the one
// schema it dropped contact_gate_m, so a rerun silently used 0.1), and
// rerunning the resolved file gives the same bytes.
TEST(Tune, ResolvedCampaignWithRobotFileRerunsToTheSameBytes) {
  const fs::path root = TempRoot() / "robot_file";
  fs::create_directories(root);
  {
    std::ofstream robot(root / "robot.toml");
    robot << "name = \"gated\"\n[robot]\nmax_v_mps = 0.5\n[sensor]\npreset = \"far\"\n[world]\ncontact_gate_m = 0.0\n";
  }
  std::string text = Slurp(kTiny);
  text.replace(text.find("../../../configs"), std::string("../../../configs").size(),
               std::string(FLCTUNE_SOURCE_DIR) + "/configs");
  text.replace(text.find("seed = 7\n"), 9, "seed = 7\nrobot_config = \"robot.toml\"\n");
  {
    std::ofstream campaign(root / "campaign.toml");
    campaign << text;
  }
  const fs::path first = root / "first", second = root / "second";
  ASSERT_EQ(test::RunCli({"tune", (root / "campaign.toml").string(), "--out", first.string(), "--threads", "1"},
                       first.string() + ".log"),
            0)
      << Slurp(first.string() + ".log.err");
  const apps::CampaignConfig resolved =
      apps::ParseCampaign(Slurp(first / "campaign.toml"), (first / "campaign.toml").string());
  EXPECT_EQ(resolved.world.contact_gate_m, 0.0);
  EXPECT_EQ(resolved.robot.max_v_mps, 0.5);
  EXPECT_EQ(resolved.sensor.min_range_m, 0.8);  // the far preset
  ASSERT_EQ(test::RunCli({"tune", (first / "campaign.toml").string(), "--out", second.string(), "--threads", "1"},
                       second.string() + ".log"),
            0)
      << Slurp(second.string() + ".log.err");
  ExpectSameOutputs(first, second, {"campaign.toml"});
}
