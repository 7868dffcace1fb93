// The campaign TOML: bad input names the key and its line; defaults; the
// resolved campaign reads back to itself; overrides; the shipped campaigns load.
#include "flctune/apps/campaign_config.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "flctune/base/schema.hpp"
#include "flctune/base/error.hpp"

namespace fs = std::filesystem;
using flctune::ParseError;
using flctune::apps::CampaignConfig;
using flctune::apps::CampaignOverrides;
using flctune::apps::LoadCampaign;
using flctune::apps::ParseCampaign;

namespace {

// A campaign text around `extra`, with the template given absolutely (the
// test's TOML lives in a temp folder).
std::string Campaign(const std::string& extra, const std::string& scenarios = "") {
  const std::string tmpl = std::string(FLCTUNE_SOURCE_DIR) + "/configs/controllers/paper_handmade.fll";
  std::string s = "name = \"t\"\ntemplate = \"" + tmpl + "\"\n" + extra + "\n";
  s += scenarios.empty() ? "[scenarios]\ntrain = \"room:count=2,seed=1\"\nvalidation = \"room:count=2,seed=2\"\n"
                           "test = \"room:count=2,seed=3\"\n"
                         : scenarios;
  return s;
}

// Expects ParseError at `line` whose message contains every fragment.
void ExpectError(const std::string& text, int line, std::initializer_list<const char*> fragments,
                 const CampaignOverrides& ov = {}) {
  try {
    ParseCampaign(text, "campaign.toml", ov);
    FAIL() << "no error for:\n" << text;
  } catch (const ParseError& e) {
    EXPECT_EQ(e.line(), line) << e.what();
    EXPECT_EQ(e.file(), "campaign.toml");
    for (const char* f : fragments) EXPECT_NE(std::string(e.what()).find(f), std::string::npos) << e.what();
  }
}

}  // namespace

TEST(CampaignConfig, DefaultsAreFilledIn) {
  const CampaignConfig c = ParseCampaign(Campaign(""), "campaign.toml");
  EXPECT_EQ(c.name, "t");
  EXPECT_EQ(c.seed, 1u);
  EXPECT_EQ(c.optimizer.method, flctune::opt::Method::kGa);
  EXPECT_EQ(c.optimizer.stopping.max_generations, 30);
  EXPECT_TRUE(c.optimizer.ga.reevaluate_elites);  // noisy fitness with CRN per generation
  EXPECT_TRUE(c.use_default_spec);
  EXPECT_EQ(c.spec.breakpoints.size(), flctune::core::DefaultNavigationSpec().breakpoints.size());
  EXPECT_DOUBLE_EQ(c.fitness.weights.failure, 10.0);
  EXPECT_EQ(c.fitness.aggregate, flctune::apps::CostAggregate::kMean);
  EXPECT_EQ(c.optimizer.ga.seed, c.seed);
}

TEST(CampaignConfig, TypoInTopLevelKeyNamesKeyLineAndSuggestion) {
  ExpectError(Campaign("sed = 3"), 3, {"unknown key 'sed'", "did you mean 'seed'"});
}

TEST(CampaignConfig, TypoInNestedTableNamesFullPath) {
  ExpectError(Campaign("[optimizer.ga]\npopulaton_size = 10\n"), 4,
              {"optimizer.ga.populaton_size", "did you mean 'optimizer.ga.population_size'"});
}

TEST(CampaignConfig, UnknownTableIsAnError) {
  ExpectError(Campaign("[optimiser]\nmethod = \"ga\"\n"), 3, {"unknown key 'optimiser'", "did you mean 'optimizer'"});
}

TEST(CampaignConfig, WrongTypeNamesKeyAndTypes) {
  ExpectError(Campaign("seed = \"one\""), 3, {"seed", "expected an integer, found a string"});
  ExpectError(Campaign("[budget]\ngenerations = 2.5\n"), 4, {"budget.generations", "expected an integer, found a float"});
  ExpectError(Campaign("[fitness]\naggregate = 3\n"), 4, {"fitness.aggregate", "expected a string"});
}

TEST(CampaignConfig, BadValuesNameTheRule) {
  ExpectError(Campaign("[optimizer]\nmethod = \"gaa\"\n"), 4, {"optimizer.method", "'gaa'", "ga+nlopt"});
  ExpectError(Campaign("[fitness.weights]\ntime = -1\n"), 4, {"fitness.weights.time", "must be finite and >= 0"});
  ExpectError(Campaign("[fitness]\ncvar_alpha = 1.5\n"), 4, {"fitness.cvar_alpha", "(0, 1]"});
  ExpectError(Campaign("threads = -2"), 3, {"threads", ">= 0"});
}

TEST(CampaignConfig, MissingTemplateFileNamesPathAndLine) {
  ExpectError("template = \"nowhere/missing.fll\"\n[scenarios]\ntrain = \"room:count=1\"\nvalidation = \"room:count=1\"\ntest = \"room:count=1\"\n",
              1, {"template", "missing.fll", "does not exist"});
}

TEST(CampaignConfig, MissingScenarioSetFileAndKey) {
  ExpectError(Campaign("", "[scenarios]\ntrain = \"sets/nope.toml\"\nvalidation = \"room:count=2\"\ntest = \"room:count=2,seed=5\"\n"), 5,
              {"scenarios.train", "nope.toml", "does not exist"});
  ExpectError(Campaign("", "[scenarios]\ntrain = \"room:count=2\"\ntest = \"room:count=2,seed=5\"\n"), 4,
              {"scenarios.validation", "missing"});
}

TEST(CampaignConfig, ImpossibleBudgetNamesEvaluationsLine) {
  // 16 individuals cannot fit in 10 evaluations.
  ExpectError(Campaign("[optimizer.ga]\npopulation_size = 16\nelites = 2\n[budget]\nevaluations = 10\n"), 7,
              {"budget.evaluations = 10", "impossible", "16"});
  // GA+NLopt reserves the end refinement's share.
  ExpectError(Campaign("[optimizer]\nmethod = \"ga+nlopt\"\n[optimizer.ga]\npopulation_size = 8\nelites = 2\n"
                       "[optimizer.nlopt]\nmax_evaluations = 50\n[budget]\nevaluations = 40\n"),
              11, {"budget.evaluations = 40", "end refinement"});
}

TEST(CampaignConfig, EmptyScenarioSetIsRejectedByPrepareWithItsLine) {
  const CampaignConfig c = ParseCampaign(
      Campaign("", "[scenarios]\ntrain = \"room:count=2,seed=1,obstacle_count=2\"\nvalidation = \"room:count=0\"\n"
                   "test = \"room:count=2,seed=3\"\n"),
      "campaign.toml");
  try {
    flctune::apps::PrepareCampaign(c);
    FAIL() << "empty validation set accepted";
  } catch (const ParseError& e) {
    EXPECT_EQ(e.line(), 6) << e.what();
    EXPECT_NE(std::string(e.what()).find("scenarios.validation"), std::string::npos) << e.what();
  }
}

TEST(CampaignConfig, TestSetSharingScenariosWithTrainingIsRejected) {
  const CampaignConfig c = ParseCampaign(
      Campaign("", "[scenarios]\ntrain = \"room:count=2,seed=1,obstacle_count=2\"\nvalidation = \"room:count=1,seed=2,obstacle_count=2\"\n"
                   "test = \"room:count=2,seed=1,obstacle_count=2\"\n"),
      "campaign.toml");
  try {
    flctune::apps::PrepareCampaign(c);
    FAIL() << "overlapping test set accepted";
  } catch (const ParseError& e) {
    EXPECT_EQ(e.line(), 7) << e.what();
    EXPECT_NE(std::string(e.what()).find("never saw"), std::string::npos) << e.what();
  }
}

TEST(CampaignConfig, ResolvedCampaignReadsBackToItself) {
  CampaignOverrides ov;
  ov.set = {"optimizer.method=pso+nlopt", "budget.generations=7", "fitness.weights.time=0.125"};
  const CampaignConfig c = ParseCampaign(
      Campaign("seed = 42\n[[tunable.constants]]\noutput = \"fusion\"\nbounds = { kind = \"delta\", below = 0.1, above = 0.2 }\n"),
      "campaign.toml", ov);
  EXPECT_EQ(c.optimizer.method, flctune::opt::Method::kPsoNlopt);
  EXPECT_EQ(c.optimizer.stopping.max_generations, 7);
  EXPECT_EQ(c.fitness.weights.time, 0.125);
  ASSERT_EQ(c.spec.constants.size(), 1u);
  EXPECT_EQ(c.spec.constants[0].bounds.kind, flctune::core::Bounds::Kind::kDelta);
  const std::string text = flctune::apps::WriteResolvedCampaign(c);
  const CampaignConfig back = ParseCampaign(text, "campaign.toml");
  EXPECT_EQ(flctune::apps::WriteResolvedCampaign(back), text);
  EXPECT_EQ(back.seed, 42u);
  EXPECT_FALSE(back.use_default_spec);
  EXPECT_EQ(back.spec.breakpoints.size(), c.spec.breakpoints.size());
  // The fingerprint leaves the thread count out.
  CampaignConfig other = c;
  other.threads = 7;
  EXPECT_EQ(flctune::apps::WriteResolvedCampaign(other, false), flctune::apps::WriteResolvedCampaign(c, false));
}

TEST(CampaignConfig, OverrideOfUnknownKeyIsATypoError) {
  CampaignOverrides ov;
  ov.set = {"optimizer.methd=pso"};
  try {
    ParseCampaign(Campaign(""), "campaign.toml", ov);
    FAIL();
  } catch (const ParseError& e) {
    EXPECT_NE(std::string(e.what()).find("did you mean 'optimizer.method'"), std::string::npos) << e.what();
  }
}

TEST(CampaignConfig, ShippedCampaignsLoad) {
  for (const char* name : {"quick.toml", "quick_pso.toml", "paper_ga.toml", "paper_pso.toml"}) {
    const std::string path = std::string(FLCTUNE_SOURCE_DIR) + "/configs/campaigns/" + name;
    SCOPED_TRACE(path);
    const CampaignConfig c = LoadCampaign(path);
    EXPECT_FALSE(c.train.spec.empty());
    EXPECT_GT(c.optimizer.stopping.max_generations, 0);
  }
}

TEST(CampaignConfig, CliRejectsBadCampaignBeforeWritingAnything) {
  const fs::path dir = fs::temp_directory_path() / ("flctune_badcampaign_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  {
    std::ofstream(dir / "bad.toml") << Campaign("[budget]\ngenerationz = 3\n");
  }
  const fs::path out = dir / "run";
  const std::string cmd = std::string(FLCTUNE_CLI) + " tune " + (dir / "bad.toml").string() + " --out " + out.string() +
                          " > " + (dir / "stdout").string() + " 2> " + (dir / "stderr").string();
  const int status = std::system(cmd.c_str());
  EXPECT_NE(status, 0);
  std::ifstream err(dir / "stderr");
  const std::string message((std::istreambuf_iterator<char>(err)), std::istreambuf_iterator<char>());
  EXPECT_NE(message.find("bad.toml:4: unknown key 'budget.generationz'"), std::string::npos) << message;
  EXPECT_FALSE(fs::exists(out));
  for (const auto& e : fs::directory_iterator(dir)) {
    EXPECT_EQ(e.path().filename().string().find("run.tmp"), std::string::npos) << "left " << e.path();
  }
  fs::remove_all(dir);
}

namespace {

// Every key of `schema` was set away from the campaign's default by the test
// (so it was read), and the resolved file kept it (so it was written).
template <class S>
void ExpectEveryFieldSetAndKept(const flctune::base::Schema<S>& schema, const S& defaults, const S& parsed,
                                const S& back) {
  for (const auto& f : schema.fields) {
    EXPECT_NE(f.write(parsed), f.write(defaults)) << schema.table << "." << f.key << " kept its default";
    EXPECT_EQ(f.write(back), f.write(parsed)) << schema.table << "." << f.key << " changed by write -> parse";
  }
}

}  // namespace

// parse -> write -> parse with every optimizer, budget and islands key set to
// a legal non-default value: each table is one field list (issue 16), so a
// key the reader knows but the writer forgets fails here.
TEST(CampaignConfig, EveryOptimizerFieldNonDefaultRoundTrips) {
  const std::string tables =
      "[optimizer]\nmethod = \"nsga2\"\n"
      "[optimizer.ga]\npopulation_size = 12\ntournament_size = 2\ncrossover_rate = 0.8\nsbx_eta = 12.5\n"
      "sbx_variable_rate = 0.75\nmutation_rate = 0.1\nmutation_eta = 25\nelites = 3\ncull_fraction = 0.1\n"
      "reevaluate_elites = false\n"
      "[optimizer.pso]\nswarm_size = 10\nvariant = \"inertia\"\nchi = 0.7\nc1 = 1.5\nc2 = 1.6\ninertia_start = 0.8\n"
      "inertia_end = 0.3\ninertia_generations = 50\ntopology = \"gbest\"\nring_radius = 3\nmax_velocity_fraction = 0.2\n"
      "[optimizer.cmaes]\npopulation_size = 8\nsigma0 = 0.2\nmax_restarts = 3\npopulation_growth = 1.5\ntol_fun = 1e-9\n"
      "tol_x = 1e-10\nmax_condition = 1e12\n"
      "[optimizer.nsga2]\npopulation_size = 16\ncrossover_rate = 0.9\nsbx_eta = 12\nsbx_variable_rate = 0.6\n"
      "mutation_rate = 0.02\nmutation_eta = 40\n"
      "[optimizer.nlopt]\nalgorithm = \"sbplx\"\nmax_evaluations = 30\nftol_rel = 1e-8\nxtol_rel = 1e-6\n"
      "initial_step_fraction = 0.1\nmax_wall_time_s = 5\nreevaluate_start = true\n"
      "[budget]\ngenerations = 5\nevaluations = 5000\nwall_time_s = 100\nstagnation_generations = 4\n"
      "stagnation_tolerance = 0.001\ntarget_cost = 0.5\n"
      "[islands]\nmigration_interval = 3\nmigrants = 1\ntopology = \"fully_connected\"\n";
  const CampaignConfig defaults = ParseCampaign(Campaign(""), "campaign.toml");
  const CampaignConfig c = ParseCampaign(Campaign(tables), "campaign.toml");
  const std::string text = flctune::apps::WriteResolvedCampaign(c);
  const CampaignConfig back = ParseCampaign(text, "campaign.toml");
  EXPECT_EQ(flctune::apps::WriteResolvedCampaign(back), text);
  namespace opt = flctune::opt;
  ExpectEveryFieldSetAndKept(opt::GaOptionsSchema(), defaults.optimizer.ga, c.optimizer.ga, back.optimizer.ga);
  ExpectEveryFieldSetAndKept(opt::PsoOptionsSchema(), defaults.optimizer.pso, c.optimizer.pso, back.optimizer.pso);
  ExpectEveryFieldSetAndKept(opt::CmaesOptionsSchema(), defaults.optimizer.cmaes, c.optimizer.cmaes, back.optimizer.cmaes);
  ExpectEveryFieldSetAndKept(opt::Nsga2OptionsSchema(), defaults.optimizer.nsga2, c.optimizer.nsga2, back.optimizer.nsga2);
  ExpectEveryFieldSetAndKept(opt::NloptOptionsSchema(), defaults.optimizer.nlopt, c.optimizer.nlopt, back.optimizer.nlopt);
  ExpectEveryFieldSetAndKept(opt::StoppingOptionsSchema(), defaults.optimizer.stopping, c.optimizer.stopping,
                             back.optimizer.stopping);
  ExpectEveryFieldSetAndKept(opt::IslandOptionsSchema(), defaults.islands, c.islands, back.islands);
  EXPECT_EQ(back.optimizer.method, opt::Method::kNsga2);
}

// A broken rule of an optimizer table is reported at its key's line, in the
// words of the options' Validate().
TEST(CampaignConfig, OptimizerRuleAtItsKeyLine) {
  ExpectError(Campaign("[optimizer.ga]\npopulation_size = 40\ntournament_size = 41\n"), 5,
              {"GaOptions::tournament_size = 41; must be in [1, population_size = 40]"});
  ExpectError(Campaign("[optimizer.pso]\nvariant = \"inertia\"\nchi = 1.5\n"), 5, {"PsoOptions::chi = 1.5; must be in (0, 1]"});
  ExpectError(Campaign("[budget]\ngenerations = 3\nwall_time_s = -1\n"), 5,
              {"StoppingOptions::max_wall_time_s = -1; must be finite and >= 0 (0 = off)"});
  ExpectError(Campaign("[optimizer.nlopt]\nalgorithm = \"newton\"\n"), 4, {"optimizer.nlopt.algorithm", "'newton'", "\"bobyqa\""});
}

// configs/campaigns/README.md holds the reference the field tables generate.
TEST(CampaignConfig, ReferenceDocsAreTheTables) {
  std::ifstream in(std::string(FLCTUNE_SOURCE_DIR) + "/configs/campaigns/README.md");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string doc = ss.str();
  const std::string begin =
      "<!-- schema: generated from the field tables (CampaignTablesReference, apps/src/campaign_config.cpp) -->\n";
  const std::string end = "<!-- /schema -->";
  const std::size_t a = doc.find(begin), b = doc.find(end);
  ASSERT_NE(a, std::string::npos);
  ASSERT_NE(b, std::string::npos);
  EXPECT_EQ(doc.substr(a + begin.size(), b - a - begin.size()), flctune::apps::CampaignTablesReference())
      << "configs/campaigns/README.md is stale; between the markers it should read:\n"
      << flctune::apps::CampaignTablesReference();
}
