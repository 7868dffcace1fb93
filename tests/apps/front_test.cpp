// Multi-objective campaigns (apps/front.hpp): front.csv round trip and bad
// input, the [fitness] objectives keys, and a tiny NSGA-II campaign (the
// fixture tiny.toml as nsga2): outputs, thread independence, resume.
#include "flctune/apps/front.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "support/cli.hpp"
#include "flctune/apps/campaign_config.hpp"
#include "flctune/apps/controller_file.hpp"
#include "flctune/base/error.hpp"

namespace fs = std::filesystem;
using namespace flctune;

namespace {

const std::string kTiny = std::string(FLCTUNE_FIXTURES_DIR) + "/apps/tiny.toml";

apps::CampaignOverrides FrontOverrides(int threads) {
  apps::CampaignOverrides o;
  o.set = {"optimizer.method=nsga2", "fitness.objectives=[\"failure_rate\", \"mean_time_s\"]",
           "optimizer.nsga2.population_size=4", "budget.generations=3"};
  o.has_threads = true;
  o.threads = threads;
  return o;
}

apps::TuneResult RunFront(const fs::path& dir, int threads, bool resume = false,
                          const std::atomic<bool>* stop = nullptr, std::function<void(const apps::TuneProgress&)> progress = {}) {
  const apps::CampaignConfig config = apps::LoadCampaign(kTiny, FrontOverrides(threads));
  const apps::CampaignInputs inputs = apps::PrepareCampaign(config);
  apps::TuneOptions options;
  options.out_dir = dir.string();
  options.force = !resume;
  options.resume = resume;
  options.stop = stop;
  options.progress = std::move(progress);
  return apps::RunCampaign(config, inputs, options);
}

}  // namespace

TEST(FrontCsv, RoundTripsExactly) {
  apps::FrontTable t;
  t.objective_columns = {"train_failure_rate", "test_mean_time_s"};
  t.gene_names = {"a:b.c", "d"};
  t.rows.push_back({0, "front/0.fll", {0.1, 1.0 / 3.0}, {0.3, -2.5e-17}});
  t.rows.push_back({1, "front/1.fll", {0.0, 12.345678901234567}, {1.0, 0.7}});
  const std::string text = apps::WriteFrontCsv(t);
  EXPECT_EQ(text.substr(0, text.find('\n')), "member,rules,train_failure_rate,test_mean_time_s,g:a:b.c,g:d");
  const apps::FrontTable back = apps::ReadFrontCsv(text, "front.csv");
  EXPECT_EQ(back.objective_columns, t.objective_columns);
  EXPECT_EQ(back.gene_names, t.gene_names);
  ASSERT_EQ(back.rows.size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(back.rows[i].member, t.rows[i].member);
    EXPECT_EQ(back.rows[i].rules, t.rows[i].rules);
    EXPECT_EQ(back.rows[i].objectives, t.rows[i].objectives);  // bit-exact
    EXPECT_EQ(back.rows[i].genes, t.rows[i].genes);
  }
  EXPECT_EQ(apps::WriteFrontCsv(back), text);
}

TEST(FrontCsv, BadInputNamesFileAndLine) {
  auto message = [](const std::string& text) {
    try {
      apps::ReadFrontCsv(text, "f.csv");
    } catch (const ParseError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("").find("f.csv:1"), std::string::npos);
  EXPECT_NE(message("k,rules\n").find("f.csv:1: the header"), std::string::npos);
  EXPECT_NE(message("member,rules,x,g:a\n0,r,1\n").find("f.csv:2: 3 columns"), std::string::npos);
  EXPECT_NE(message("member,rules,x,g:a\n0,r,1,zz\n").find("f.csv:2: g:a: 'zz' is not a number"), std::string::npos);
  EXPECT_NE(message("member,rules,x,g:a\n-1,r,1,2\n").find("f.csv:2: member"), std::string::npos);
  EXPECT_NE(message("member,rules,g:a,x\n").find("after the gene columns"), std::string::npos);
}

TEST(FrontCampaignConfig, ObjectivesAreCheckedAndWrittenBack) {
  const apps::CampaignConfig c = apps::LoadCampaign(kTiny, FrontOverrides(1));
  ASSERT_EQ(c.fitness.objectives.size(), 2u);
  EXPECT_EQ(c.fitness.objectives[1], apps::EpisodeMetric::kMeanTime);
  EXPECT_EQ(c.optimizer.nsga2.objectives, 2);
  EXPECT_EQ(c.optimizer.nsga2.seed, 7u);
  const std::string resolved = apps::WriteResolvedCampaign(c);
  EXPECT_NE(resolved.find("objectives = [\"failure_rate\", \"mean_time_s\"]"), std::string::npos);
  EXPECT_NE(resolved.find("[optimizer.nsga2]\npopulation_size = 4"), std::string::npos);
  EXPECT_EQ(apps::WriteResolvedCampaign(apps::ParseCampaign(resolved, kTiny)), resolved);
  // A scalar campaign's resolved file has no nsga2 keys (fingerprints of older runs unchanged).
  EXPECT_EQ(apps::WriteResolvedCampaign(apps::LoadCampaign(kTiny)).find("nsga2"), std::string::npos);
  auto error = [](std::vector<std::string> set) {
    apps::CampaignOverrides o;
    o.set = std::move(set);
    try {
      apps::LoadCampaign(kTiny, o);
    } catch (const ParseError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(error({"fitness.objectives=[\"failure_rate\"]"}).find("needs optimizer.method = \"nsga2\""),
            std::string::npos);
  EXPECT_NE(error({"optimizer.method=nsga2", "fitness.objectives=[\"speed\"]"}).find("'speed' is not an episode metric"),
            std::string::npos);
  EXPECT_NE(error({"optimizer.method=nsga2", "fitness.objectives=[\"path_ratio\", \"path_ratio\"]"}).find("twice"),
            std::string::npos);
  EXPECT_NE(error({"optimizer.method=nsga2", "optimizer.nsga2.population_size=6"}).find("multiple of 4"),
            std::string::npos);
}

TEST(FrontCampaign, WritesTheFrontAndIsThreadIndependentAndResumable) {
  const fs::path root = test::TempRoot("flctune_front_test");
  const apps::TuneResult one = RunFront(root / "one", 1);
  ASSERT_EQ(one.status, apps::TuneStatus::kFinished);
  EXPECT_EQ(one.evaluations, 16u);  // 4 x (1 + 3 generations)
  const std::string csv = test::Slurp((root / "one" / "front.csv").string());
  const apps::FrontTable front = apps::ReadFrontCsv(csv, "front.csv");
  ASSERT_FALSE(front.rows.empty());
  EXPECT_EQ(front.objective_columns.size(), 6u);  // train, validation, test x 2
  for (const apps::FrontRow& row : front.rows) {
    const fs::path toml = root / "one" / "front" / (std::to_string(row.member) + ".toml");
    const apps::ControllerFile controller = apps::LoadControllerFile(toml.string());
    EXPECT_TRUE(fs::exists(root / "one" / row.rules));
    EXPECT_GE(row.objectives[0], 0.0);
    EXPECT_LE(row.objectives[0], 1.0);
  }
  const nlohmann::json summary = nlohmann::json::parse(test::Slurp((root / "one" / "summary.json").string()));
  EXPECT_EQ(summary.at("front_size").get<std::size_t>(), front.rows.size());
  EXPECT_EQ(summary.at("handmade_test").size(), 2u);
  EXPECT_NE(test::Slurp((root / "one" / "report.md").string()).find("![front](front.svg)"), std::string::npos);
  EXPECT_NE(test::Slurp((root / "one" / "front.svg").string()).find("hand-made"), std::string::npos);

  RunFront(root / "two", 2);
  EXPECT_EQ(test::Slurp((root / "two" / "front.csv").string()), csv);

  // Stopped after generation 1, resumed: the same front, byte for byte.
  std::atomic<bool> stop{false};
  const apps::TuneResult part =
      RunFront(root / "resumed", 1, false, &stop, [&](const apps::TuneProgress& p) { stop = p.generation >= 1; });
  EXPECT_EQ(part.status, apps::TuneStatus::kInterrupted);
  EXPECT_FALSE(fs::exists(root / "resumed" / "front.csv"));
  const apps::TuneResult rest = RunFront(root / "resumed", 1, true);
  EXPECT_EQ(rest.status, apps::TuneStatus::kFinished);
  EXPECT_EQ(test::Slurp((root / "resumed" / "front.csv").string()), csv);
}
