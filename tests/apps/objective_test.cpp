// The objective: exact cost terms, mean/CVaR, common random numbers, and
// results independent of the thread count.
#include "flctune/apps/objective.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "flctune/core/formats.hpp"
#include "flctune/sim/scenario_set.hpp"

using namespace flctune;
using apps::CostWeights;
using apps::EpisodeCost;

namespace {

sim::Scenario Straight(double length_m) {
  sim::Scenario s;
  s.start = {0, 0, 0};
  s.goal = {length_m, 0};
  s.shortest_path_m = length_m;
  return s;
}

apps::ObjectiveSetup TinySetup(int threads) {
  const core::Engine e = core::ReadRuleSetFile(std::string(FLCTUNE_SOURCE_DIR) + "/configs/controllers/paper_handmade.fll");
  apps::ObjectiveSetup s;
  s.codec = std::make_shared<const apps::ControllerCodec>(core::Codec(e, core::DefaultNavigationSpec()), sim::PipelineOptions{},
                                                   std::vector<apps::PipelineGene>{});
  s.train = sim::LoadScenarioSet("room:count=2,seed=11,obstacle_count=6,width_m=5,height_m=5,min_start_goal_distance_m=3,timeout_s=15");
  s.seed = 5;
  s.threads = threads;
  return s;
}

}  // namespace

TEST(EpisodeCost, PerfectSuccessCostsOnlySmoothnessAndClearance) {
  sim::RobotDef robot;  // max_v 0.7
  sim::EpisodeResult r;
  r.outcome = sim::Outcome::kSuccess;
  r.time_s = 7.0 / 0.7;  // optimal time for 7 m
  r.path_length_m = 7.0;
  r.path_ratio = 1.0;
  r.min_clearance_m = 0.5;  // above the target: no clearance cost
  r.mean_abs_dw_dt_radps2 = 2.0;
  CostWeights w;
  const auto c = EpisodeCost(r, Straight(7.0), robot, w);
  EXPECT_NEAR(c.time, 0.0, 1e-12);
  EXPECT_EQ(c.path, 0.0);
  EXPECT_EQ(c.failure, 0.0);
  EXPECT_EQ(c.clearance, 0.0);
  EXPECT_DOUBLE_EQ(c.smoothness, 0.02);
  EXPECT_NEAR(c.total, 0.02, 1e-12);
}

TEST(EpisodeCost, SlowerAndLongerSuccessIsLinearInTheExcessUpToTheCaps) {
  sim::RobotDef robot;
  sim::EpisodeResult r;
  r.outcome = sim::Outcome::kSuccess;
  r.time_s = 2.0 * 7.0 / 0.7;  // twice the optimal time -> 1
  r.path_length_m = 7.0 * 1.5;
  r.path_ratio = 1.5;           // -> 0.5
  r.min_clearance_m = 0.05;    // half the 0.1 m target -> 0.5
  CostWeights w;
  auto c = EpisodeCost(r, Straight(7.0), robot, w);
  EXPECT_NEAR(c.time, 1.0, 1e-12);
  EXPECT_NEAR(c.path, 0.5, 1e-12);
  EXPECT_NEAR(c.clearance, 0.5, 1e-12);
  r.time_s = 100 * 7.0 / 0.7;
  c = EpisodeCost(r, Straight(7.0), robot, w);
  EXPECT_DOUBLE_EQ(c.time, w.time_cap);
}

TEST(EpisodeCost, FailuresAreGradedByProgressAndCollisionCostsMore) {
  sim::RobotDef robot;
  CostWeights w;
  sim::EpisodeResult timeout;
  timeout.outcome = sim::Outcome::kTimeout;
  timeout.final_goal_distance_m = 3.5;  // half way
  timeout.min_clearance_m = 1.0;
  const auto ct = EpisodeCost(timeout, Straight(7.0), robot, w);
  EXPECT_DOUBLE_EQ(ct.failure, 10.0);
  EXPECT_DOUBLE_EQ(ct.progress, 2.5);
  EXPECT_DOUBLE_EQ(ct.collision, 0.0);
  EXPECT_DOUBLE_EQ(ct.time, w.time_cap);
  EXPECT_DOUBLE_EQ(ct.path, w.path_cap);
  sim::EpisodeResult crash = timeout;
  crash.outcome = sim::Outcome::kCollision;
  crash.min_clearance_m = 0.0;
  const auto cc = EpisodeCost(crash, Straight(7.0), robot, w);
  EXPECT_DOUBLE_EQ(cc.collision, 2.0);
  EXPECT_DOUBLE_EQ(cc.clearance, 1.0);
  EXPECT_GT(cc.total, ct.total);
  // Any failure costs more than the worst success.
  sim::EpisodeResult worst_success;
  worst_success.outcome = sim::Outcome::kSuccess;
  worst_success.time_s = 1e9;
  worst_success.path_length_m = 1e9;
  worst_success.path_ratio = 1e9;
  worst_success.min_clearance_m = 0.0;
  sim::EpisodeResult near_failure = timeout;
  near_failure.final_goal_distance_m = 0.0;
  near_failure.min_clearance_m = 1.0;
  EXPECT_GT(EpisodeCost(near_failure, Straight(7.0), robot, w).total,
            EpisodeCost(worst_success, Straight(7.0), robot, w).total);
}

TEST(AggregateCosts, MeanAndCvar) {
  std::vector<double> c = {1, 2, 3, 4, 10};
  EXPECT_DOUBLE_EQ(apps::AggregateCosts(c, apps::CostAggregate::kMean, 0.25), 4.0);
  c = {1, 2, 3, 4, 10};
  EXPECT_DOUBLE_EQ(apps::AggregateCosts(c, apps::CostAggregate::kCvar, 0.4), 7.0);  // worst 2
  c = {1, 2, 3, 4, 10};
  EXPECT_DOUBLE_EQ(apps::AggregateCosts(c, apps::CostAggregate::kCvar, 0.01), 10.0);  // at least one
  c = {1, 2, 3, 4, 10};
  EXPECT_DOUBLE_EQ(apps::AggregateCosts(c, apps::CostAggregate::kCvar, 1.0), 4.0);  // alpha 1 = mean
  std::vector<double> empty;
  EXPECT_TRUE(std::isnan(apps::AggregateCosts(empty, apps::CostAggregate::kMean, 0.5)));
}

TEST(NoiseSeed, DependsOnPurposeAndGenerationOnly) {
  using apps::NoisePurpose;
  EXPECT_EQ(apps::NoiseSeed(1, NoisePurpose::kTraining, 3), apps::NoiseSeed(1, NoisePurpose::kTraining, 3));
  EXPECT_NE(apps::NoiseSeed(1, NoisePurpose::kTraining, 3), apps::NoiseSeed(1, NoisePurpose::kTraining, 4));
  EXPECT_NE(apps::NoiseSeed(1, NoisePurpose::kTraining, 0), apps::NoiseSeed(1, NoisePurpose::kValidation, 0));
  EXPECT_NE(apps::NoiseSeed(1, NoisePurpose::kTest, 0), apps::NoiseSeed(2, NoisePurpose::kTest, 0));
}

TEST(NavigationObjective, CommonRandomNumbersAndThreadIndependence) {
  const apps::NavigationObjective one(TinySetup(1));
  const apps::NavigationObjective two(TinySetup(2));
  const opt::Genome t = one.setup().codec->template_genome();
  opt::Genome other = t;
  for (double& g : other) g = 0.3;
  const opt::Batch batch = {t, other, t, other};
  opt::BatchContext ctx;
  ctx.generation = 3;
  const std::vector<double> f1 = one.fitness(batch, ctx);
  const std::vector<double> f2 = two.fitness(batch, ctx);
  ASSERT_EQ(f1.size(), 4u);
  // Same genome in the same generation: same scenarios, same noise, same value,
  // wherever it sits in the batch.
  EXPECT_EQ(f1[0], f1[2]);
  EXPECT_EQ(f1[1], f1[3]);
  // Bit-identical for any thread count.
  for (std::size_t i = 0; i < f1.size(); ++i) EXPECT_EQ(f1[i], f2[i]) << i;
  // Reproducible, and its position in the batch does not matter.
  EXPECT_EQ(one.fitness({other}, ctx)[0], f1[1]);
  EXPECT_GE(one.stats().episodes, 10u);
  EXPECT_GT(one.stats().rollout_s, 0.0);
}

TEST(NavigationObjective, ASharedOutSubsetWithItsNoiseKeysCostsWhatTheWholeSetCosts) {
  // The island run splits the validation set over ranks (scenario s on rank
  // s % N) and passes each scenario's place in the whole set as its noise
  // key: every cost must equal its entry in the costs of the whole set.
  const apps::NavigationObjective obj(TinySetup(1));
  const std::vector<sim::Scenario> all =
      sim::LoadScenarioSet("room:count=5,seed=21,obstacle_count=6,width_m=5,height_m=5,min_start_goal_distance_m=3,timeout_s=15");
  const opt::Genome t = obj.setup().codec->template_genome();
  opt::Genome other = t;
  for (double& g : other) g = 0.4;
  const opt::Batch genomes = {t, other};
  const std::uint64_t seed = 77;
  const std::vector<double> whole = obj.Costs(genomes, all, seed);
  for (std::size_t rank = 0; rank < 2; ++rank) {
    std::vector<sim::Scenario> share;
    std::vector<std::uint64_t> keys;
    for (std::size_t s = rank; s < all.size(); s += 2) share.push_back(all[s]), keys.push_back(s);
    const std::vector<double> part = obj.Costs(genomes, share, seed, nullptr, keys);
    ASSERT_EQ(part.size(), genomes.size() * share.size());
    for (std::size_t g = 0; g < genomes.size(); ++g) {
      for (std::size_t k = 0; k < share.size(); ++k) {
        EXPECT_EQ(part[g * share.size() + k], whole[g * all.size() + keys[k]]) << "genome " << g << ", scenario " << keys[k];
      }
    }
  }
  // Without the keys the noise differs (the test would prove little if it did not).
  std::vector<sim::Scenario> odd = {all[1], all[3]};
  const std::vector<double> unkeyed = obj.Costs({t}, odd, seed);
  const std::vector<double> keyed = obj.Costs({t}, odd, seed, nullptr, {1, 3});
  EXPECT_TRUE(unkeyed != keyed);
  // One key per scenario.
  EXPECT_THROW(obj.Costs({t}, odd, seed, nullptr, {1}), std::invalid_argument);
}

TEST(NavigationObjective, BoundsAreTheUnitBoxOfTheCodec) {
  const apps::NavigationObjective obj(TinySetup(1));
  const opt::Bounds b = obj.bounds();
  ASSERT_EQ(b.dimension(), static_cast<std::size_t>(obj.setup().codec->dimension()));
  for (std::size_t i = 0; i < b.dimension(); ++i) {
    EXPECT_EQ(b.lower[i], 0.0);
    EXPECT_EQ(b.upper[i], 1.0);
  }
}
