// compare: paired episodes; identical controllers are indistinguishable;
// the verdict follows the tests' direction and significance.
#include "flctune/apps/compare.hpp"

#include <gtest/gtest.h>

#include "flctune/core/formats.hpp"
#include "flctune/sim/scenario_set.hpp"

using namespace flctune;

namespace {
core::Engine Handmade() {
  return core::ReadRuleSetFile(std::string(FLCTUNE_SOURCE_DIR) + "/configs/controllers/paper_handmade.fll");
}
}  // namespace

TEST(Compare, IdenticalControllersGiveIdenticalRowsAndPOne) {
  const auto scenarios =
      sim::LoadScenarioSet("room:count=4,seed=21,obstacle_count=6,width_m=5,height_m=5,min_start_goal_distance_m=3,timeout_s=15");
  apps::CompareOptions o;
  o.threads = 2;
  o.bootstrap_resamples = 200;
  const apps::Comparison c = apps::Compare({{"a", Handmade()}, {"b", Handmade()}}, scenarios, "set", o);
  ASSERT_EQ(c.rows.size(), 2u);
  ASSERT_EQ(c.tests.size(), 1u);
  const auto& a = c.rows[0];
  const auto& b = c.rows[1];
  EXPECT_EQ(a.episodes, 4u);
  EXPECT_EQ(a.costs, b.costs);  // same episodes, same noise: bit-identical
  EXPECT_EQ(a.success.estimate, b.success.estimate);
  EXPECT_EQ(a.mean_cost, b.mean_cost);
  EXPECT_EQ(a.mean_barn_score, b.mean_barn_score);
  EXPECT_EQ(c.tests[0].cost.p_value, 1.0);
  EXPECT_EQ(c.tests[0].success.p_value, 1.0);
  EXPECT_EQ(c.tests[0].cost.zeros_dropped, 4);
  EXPECT_FALSE(c.tests[0].second_better);
  EXPECT_NE(c.tests[0].verdict.find("no significant difference"), std::string::npos);
  const std::string md = apps::ComparisonMarkdown(c);
  EXPECT_NE(md.find("| a |"), std::string::npos);
  EXPECT_NE(md.find("| b |"), std::string::npos);
  const nlohmann::json j = apps::ComparisonJson(c);
  EXPECT_EQ(j["controllers"].size(), 2u);
  EXPECT_EQ(j["controllers"][0]["episodes_detail"].size(), 4u);
  EXPECT_EQ(j["tests"][0]["wilcoxon"]["p_value"], 1.0);
}

namespace {
apps::ControllerRow Row(const std::string& label, int successes, int n, double cost_success, double cost_failure) {
  apps::ControllerRow r;
  r.label = label;
  for (int i = 0; i < n; ++i) {
    sim::EpisodeResult e;
    e.outcome = i < successes ? sim::Outcome::kSuccess : sim::Outcome::kCollision;
    e.time_s = 10 + i * 0.01;
    r.results.push_back(e);
    r.costs.push_back((i < successes ? cost_success : cost_failure) + i * 1e-3);
  }
  return r;
}
}  // namespace

TEST(Analyse, HigherSuccessAtPBelowAlphaIsBetter) {
  std::vector<sim::Scenario> sc(60);
  apps::CompareOptions o;
  o.bootstrap_resamples = 100;
  const auto c = apps::Analyse({Row("hand", 20, 60, 1.0, 12.0), Row("tuned", 50, 60, 1.0, 12.0)}, sc, "s", o);
  EXPECT_TRUE(c.tests[0].second_better);
  EXPECT_LT(c.tests[0].success.p_value, 0.01);
  EXPECT_EQ(c.tests[0].success.only_second, 30);
  EXPECT_NE(c.tests[0].verdict.find("higher success rate"), std::string::npos);
  const auto worse = apps::Analyse({Row("tuned", 50, 60, 1.0, 12.0), Row("hand", 20, 60, 1.0, 12.0)}, sc, "s", o);
  EXPECT_FALSE(worse.tests[0].second_better);
  EXPECT_NE(worse.tests[0].verdict.find("worse"), std::string::npos);
}

TEST(Analyse, EqualSuccessLowerCostIsBetter) {
  std::vector<sim::Scenario> sc(40);
  apps::CompareOptions o;
  o.bootstrap_resamples = 100;
  const auto c = apps::Analyse({Row("hand", 40, 40, 2.0, 0), Row("tuned", 40, 40, 1.0, 0)}, sc, "s", o);
  EXPECT_EQ(c.tests[0].success.p_value, 1.0);
  EXPECT_LT(c.tests[0].cost.p_value, 0.01);
  EXPECT_GT(c.tests[0].median_cost_difference, 0.0);
  EXPECT_TRUE(c.tests[0].second_better);
  EXPECT_NE(c.tests[0].verdict.find("lower cost"), std::string::npos);
}

TEST(Analyse, SizeMismatchThrows) {
  std::vector<sim::Scenario> sc(3);
  EXPECT_THROW(apps::Analyse({Row("a", 1, 2, 1, 2)}, sc, "s", {}), std::invalid_argument);
}

TEST(Analyse, WarnsWhenTheSetIsTooSmallForTheDifferenceItReports) {
  // 60 episodes, 48 vs 50 successes (2 discordant pairs, d = +3.3 points):
  // McNemar needs (2.576 sqrt(1/30) + 0.842 sqrt(1/30 - 1/900))^2 * 900 = 347.5 -> 348 pairs.
  std::vector<sim::Scenario> sc(60);
  apps::CompareOptions o;
  o.bootstrap_resamples = 100;
  const auto small = apps::Analyse({Row("hand", 48, 60, 1.0, 12.0), Row("tuned", 50, 60, 1.0, 12.0)}, sc, "s", o);
  EXPECT_EQ(small.tests[0].episodes_needed, 348);
  EXPECT_LT(small.tests[0].power_at_observed, 0.2);
  const std::string md = apps::ComparisonMarkdown(small);
  EXPECT_NE(md.find("Warning: tuned vs hand: 60 episodes are too few for the success difference observed (+3.3 points)"),
            std::string::npos)
      << md;
  EXPECT_EQ(apps::ComparisonJson(small)["tests"][0]["episodes_needed"], 348);
  // A difference this set can detect: no warning.
  const auto large = apps::Analyse({Row("hand", 20, 60, 1.0, 12.0), Row("tuned", 50, 60, 1.0, 12.0)}, sc, "s", o);
  EXPECT_LE(large.tests[0].episodes_needed, 60);
  EXPECT_EQ(apps::ComparisonMarkdown(large).find("Warning"), std::string::npos);
}
