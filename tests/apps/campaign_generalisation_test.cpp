// Overfitting made visible: a tiny campaign writes generalisation.csv (one
// row per generation: best, validation, the test cost of that generation's
// incumbent), the convergence plot draws the test line, and every test cost
// equals a direct evaluation of the incumbent on the test set.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "support/cli.hpp"
#include "flctune/apps/campaign.hpp"
#include "flctune/apps/campaign_config.hpp"
#include "flctune/apps/objective.hpp"
#include "flctune/optimizers/checkpoint.hpp"

namespace fs = std::filesystem;
using namespace flctune;

namespace {

const std::string kTiny = std::string(FLCTUNE_FIXTURES_DIR) + "/apps/tiny.toml";

std::vector<std::vector<std::string>> Csv(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::istringstream l(line);
    std::string cell;
    while (std::getline(l, cell, ',')) cells.push_back(cell);
    rows.push_back(cells);
  }
  return rows;
}

TEST(Generalisation, TinyCampaignWritesTheTestCostOfEachGenerationsIncumbent) {
  const fs::path dir = test::TempRoot("flctune_generalisation_test") / "run";
  const int code = test::RunCli({"tune", kTiny, "--out", dir.string(), "--force", "--set", "budget.generations=3",
                                 "--progress=none"},
                                dir.string() + ".log");
  ASSERT_EQ(code, 0) << test::Slurp(dir.string() + ".log.err");

  const auto rows = Csv(test::Slurp(dir / "generalisation.csv"));
  ASSERT_EQ(rows.size(), 5u);  // header + generations 0..3
  EXPECT_EQ(rows[0], (std::vector<std::string>{"generation", "best", "validation", "test_cost"}));
  const auto log = Csv(test::Slurp(dir / "log.csv"));
  ASSERT_EQ(log.size(), rows.size());

  // The incumbents as the run recorded them (a finished run has all its
  // records in history.jsonl, none left in the checkpoint), evaluated directly.
  const nlohmann::json cp = opt::ReadCheckpoint((dir / "checkpoint.json").string());
  EXPECT_TRUE(cp.at("campaign").at("incumbents").empty());
  EXPECT_TRUE(cp.at("campaign").at("log").empty());
  std::vector<std::vector<double>> incumbents;
  std::vector<int> row_incumbent;
  std::istringstream history(test::Slurp(dir / "history.jsonl"));
  for (std::string line; std::getline(history, line);) {
    const nlohmann::json record = nlohmann::json::parse(line);
    if (record.at(0) == "incumbent") incumbents.push_back(opt::DecodeDoubles(record.at(1), "incumbent"));
    if (record.at(0) == "log") row_incumbent.push_back(record.at(8).get<int>());
  }
  ASSERT_EQ(row_incumbent.size(), rows.size() - 1);
  apps::CampaignOverrides overrides;
  overrides.set = {"budget.generations=3"};
  const apps::CampaignConfig config = apps::LoadCampaign(kTiny, overrides);
  const apps::CampaignInputs inputs = apps::PrepareCampaign(config);
  const apps::NavigationObjective objective = apps::MakeObjective(config, inputs);
  const std::vector<double> direct =
      objective.AggregatedCosts(incumbents, inputs.test, apps::NoiseSeed(config.seed, apps::NoisePurpose::kTest));
  for (std::size_t r = 1; r < rows.size(); ++r) {
    ASSERT_EQ(rows[r].size(), 4u) << r;
    EXPECT_EQ(rows[r][0], log[r][0]) << r;  // generation
    EXPECT_EQ(rows[r][1], log[r][2]) << r;  // best
    EXPECT_EQ(rows[r][2], log[r][5]) << r;  // validation
    const double test_cost = std::strtod(rows[r][3].c_str(), nullptr);
    EXPECT_EQ(test_cost, direct[static_cast<std::size_t>(row_incumbent[r - 1])]) << r;
  }
  // The last row's incumbent is the optimizer's final incumbent; the first
  // distinct incumbent is generation 0's.
  EXPECT_EQ(row_incumbent.front(), 0);

  const std::string svg = test::Slurp(dir / "convergence.svg");
  EXPECT_NE(svg.find("test of incumbent (at the end)"), std::string::npos);
  const std::string report = test::Slurp(dir / "report.md");
  EXPECT_NE(report.find("generalisation.csv"), std::string::npos);
}

}  // namespace
