// Statistics of `flctune compare` against values that can be checked by hand,
// by brute-force enumeration, or from textbook/R references.
#include "flctune/apps/statistics.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "flctune/base/random.hpp"

namespace flctune::apps {
namespace {

TEST(NormalQuantile, MatchesTablesAndInvertsTheCdf) {
  EXPECT_NEAR(NormalQuantile(0.975), 1.959963984540054, 1e-14);
  EXPECT_NEAR(NormalQuantile(0.995), 2.5758293035489004, 1e-13);
  EXPECT_EQ(NormalQuantile(0.5), 0.0);
  EXPECT_NEAR(NormalQuantile(0.025), -1.959963984540054, 1e-14);
  for (double p : {1e-10, 0.001, 0.02, 0.3, 0.7, 0.98, 0.999999})
    EXPECT_NEAR(NormalCdf(NormalQuantile(p)), p, 1e-14 + 1e-12 * p);
  EXPECT_TRUE(std::isinf(NormalQuantile(0.0)) && NormalQuantile(0.0) < 0);
  EXPECT_TRUE(std::isinf(NormalQuantile(1.0)) && NormalQuantile(1.0) > 0);
  EXPECT_TRUE(std::isnan(NormalQuantile(1.5)));
}

TEST(Wilson, EightOfTenMatchesTheTextbookInterval) {
  // R: prop.test(8, 10, correct = FALSE)$conf.int = 0.4901625 0.9433178.
  const Interval i = WilsonInterval(8, 10);
  EXPECT_DOUBLE_EQ(i.estimate, 0.8);
  EXPECT_NEAR(i.lower, 0.4901624715366418, 1e-12);
  EXPECT_NEAR(i.upper, 0.9433178485456248, 1e-12);
  EXPECT_EQ(i.confidence, 0.95);
}

TEST(Wilson, EdgesAndOtherConfidences) {
  const Interval none = WilsonInterval(0, 10);
  EXPECT_EQ(none.lower, 0.0);
  EXPECT_NEAR(none.upper, 0.2775327998628892, 1e-12);
  const Interval all = WilsonInterval(10, 10);
  EXPECT_EQ(all.upper, 1.0);
  EXPECT_NEAR(all.lower, 1.0 - 0.2775327998628892, 1e-12);
  const Interval i99 = WilsonInterval(3, 7, 0.99);
  EXPECT_NEAR(i99.lower, 0.11637368051613817, 1e-12);
  EXPECT_NEAR(i99.upper, 0.8102850959116124, 1e-12);
  const Interval empty = WilsonInterval(0, 0);
  EXPECT_TRUE(std::isnan(empty.estimate));
  EXPECT_EQ(empty.lower, 0.0);
  EXPECT_EQ(empty.upper, 1.0);
  // Invariants over many (k, n): inside [0, 1], contains k/n, mirrors, narrows with confidence.
  for (long n = 1; n <= 60; ++n)
    for (long k = 0; k <= n; ++k) {
      const Interval a = WilsonInterval(k, n), b = WilsonInterval(n - k, n), c = WilsonInterval(k, n, 0.8);
      ASSERT_GE(a.lower, 0.0);
      ASSERT_LE(a.upper, 1.0);
      ASSERT_LE(a.lower, a.estimate);
      ASSERT_GE(a.upper, a.estimate);
      ASSERT_NEAR(a.lower, 1.0 - b.upper, 1e-12);
      ASSERT_LE(a.lower, c.lower + 1e-15);
      ASSERT_GE(a.upper, c.upper - 1e-15);
    }
  EXPECT_THROW(WilsonInterval(11, 10), std::invalid_argument);
  EXPECT_THROW(WilsonInterval(-1, 10), std::invalid_argument);
  EXPECT_THROW(WilsonInterval(1, 10, 1.0), std::invalid_argument);
  EXPECT_THROW(WilsonInterval(1, 10, std::nan("")), std::invalid_argument);
}

TEST(Median, OddEvenEmptyAndQuantiles) {
  EXPECT_EQ(Median({3.0, 1.0, 2.0}), 2.0);
  EXPECT_EQ(Median({4.0, 1.0, 3.0, 2.0}), 2.5);
  EXPECT_TRUE(std::isnan(Median({})));
  EXPECT_THROW(Median({1.0, std::nan("")}), std::invalid_argument);
  // Type 7: h = (n - 1) q.
  const std::vector<double> s = {1.0, 2.0, 4.0, 8.0};
  EXPECT_EQ(SortedQuantile(s, 0.0), 1.0);
  EXPECT_EQ(SortedQuantile(s, 1.0), 8.0);
  EXPECT_DOUBLE_EQ(SortedQuantile(s, 0.5), 3.0);
  EXPECT_DOUBLE_EQ(SortedQuantile(s, 0.25), 1.75);
}

TEST(Bootstrap, FollowsTheDocumentedStreamProtocol) {
  const std::vector<double> sample = {3.1, 0.5, 2.2, 9.0, 4.4, 1.7, 6.3};
  BootstrapOptions o;
  o.resamples = 999;
  o.seed = 77;
  o.key = 5;
  const Interval i = BootstrapMedianInterval(sample, o);
  // Re-derive the interval from the protocol stated in the header.
  std::vector<double> medians;
  for (int r = 0; r < o.resamples; ++r) {
    Stream s(StreamKey{77, Purpose::kBootstrap, 5, static_cast<std::uint64_t>(r), 0});
    std::vector<double> x;
    for (std::size_t k = 0; k < sample.size(); ++k) x.push_back(sample[s.UniformInt(7)]);
    std::sort(x.begin(), x.end());
    medians.push_back(x[3]);
  }
  std::sort(medians.begin(), medians.end());
  EXPECT_EQ(i.estimate, 3.1);
  EXPECT_EQ(i.lower, SortedQuantile(medians, 0.025));
  EXPECT_EQ(i.upper, SortedQuantile(medians, 0.975));
  EXPECT_LE(i.lower, i.estimate);
  EXPECT_GE(i.upper, i.estimate);
  // Same inputs -> same bits; another key -> other draws.
  const Interval again = BootstrapMedianInterval(sample, o);
  EXPECT_EQ(again.lower, i.lower);
  EXPECT_EQ(again.upper, i.upper);
}

TEST(Bootstrap, WidthMatchesTheAsymptoticStandardErrorOfTheMedian) {
  // Median of N(0, 1) samples of n = 400: se = sqrt(pi / 2) / sqrt(n) = 0.0627;
  // a 95% interval is about 2 * 1.96 * se = 0.246 wide.
  Stream s(StreamKey{3, Purpose::kGeneric, 0, 0, 0});
  std::vector<double> sample(400);
  for (double& x : sample) x = s.Normal();
  BootstrapOptions o;
  o.seed = 9;
  const Interval i = BootstrapMedianInterval(sample, o);
  EXPECT_GT(i.upper - i.lower, 0.246 * 0.7);
  EXPECT_LT(i.upper - i.lower, 0.246 * 1.3);
  EXPECT_LT(i.lower, 0.0 + 0.2);
  EXPECT_GT(i.upper, 0.0 - 0.2);
}

TEST(Bootstrap, DegenerateSamplesAndBadOptions) {
  const Interval constant = BootstrapMedianInterval({2.0, 2.0, 2.0, 2.0});
  EXPECT_EQ(constant.estimate, 2.0);
  EXPECT_EQ(constant.lower, 2.0);
  EXPECT_EQ(constant.upper, 2.0);
  const Interval one = BootstrapMedianInterval({-4.0});
  EXPECT_EQ(one.lower, -4.0);
  EXPECT_EQ(one.upper, -4.0);
  const Interval empty = BootstrapMedianInterval({});
  EXPECT_TRUE(std::isnan(empty.estimate) && std::isnan(empty.lower) && std::isnan(empty.upper));
  BootstrapOptions bad;
  bad.resamples = 0;
  bad.confidence = 1.2;
  ASSERT_EQ(bad.Validate().size(), 2u);
  EXPECT_EQ(bad.Validate()[0], "BootstrapOptions::resamples = 0 (must be in [1, 10^7])");
  EXPECT_EQ(bad.Validate()[1], "BootstrapOptions::confidence = 1.2 (must be in (0, 1))");
  EXPECT_THROW(BootstrapMedianInterval({1.0}, bad), std::invalid_argument);
  EXPECT_THROW(BootstrapMedianInterval({1.0, std::nan("")}), std::invalid_argument);
}

// Two-sided exact p of W+ = w by enumerating all 2^n sign patterns of ranks 1..n.
double BruteForceExactP(int n, double w_plus) {
  const double w_minus = n * (n + 1) / 2.0 - w_plus;
  const double w = std::min(w_plus, w_minus);
  long at_most = 0;
  for (long mask = 0; mask < (1L << n); ++mask) {
    int sum = 0;
    for (int r = 1; r <= n; ++r)
      if (mask & (1L << (r - 1))) sum += r;
    if (sum <= w) ++at_most;
  }
  return std::min(1.0, 2.0 * static_cast<double>(at_most) / static_cast<double>(1L << n));
}

TEST(Wilcoxon, ExactPMatchesEnumerationOfSignPatterns) {
  Stream s(StreamKey{11, Purpose::kGeneric, 0, 0, 0});
  for (int trial = 0; trial < 40; ++trial) {
    const int n = 1 + static_cast<int>(s.UniformInt(14));
    std::vector<double> x, y;
    for (int i = 0; i < n; ++i) {
      // Distinct magnitudes (no ties), random signs, shifted to favour x a bit.
      const double magnitude = (i + 1) * 0.37 + 0.001 * i * i;
      const double sign = s.Uniform() < 0.65 ? 1.0 : -1.0;
      y.push_back(10.0 + s.Uniform());
      x.push_back(y.back() + sign * magnitude);
    }
    const WilcoxonResult r = WilcoxonSignedRank(x, y);
    ASSERT_TRUE(r.exact);
    ASSERT_FALSE(r.ties);
    ASSERT_EQ(r.n, n);
    ASSERT_DOUBLE_EQ(r.w_plus + r.w_minus, n * (n + 1) / 2.0);
    ASSERT_NEAR(r.p_value, BruteForceExactP(n, r.w_plus), 1e-15) << "n = " << n << ", W+ = " << r.w_plus;
  }
}

TEST(Wilcoxon, HandCheckedExactValues) {
  // All 10 differences positive: only the all-plus pattern is as extreme, p = 2 / 2^10.
  std::vector<double> x = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10}, y(10, 0.0);
  WilcoxonResult r = WilcoxonSignedRank(x, y);
  EXPECT_TRUE(r.exact);
  EXPECT_EQ(r.w_plus, 55.0);
  EXPECT_EQ(r.p_value, 2.0 / 1024.0);
  // Swapping the samples swaps W+ and W- and keeps p.
  const WilcoxonResult swapped = WilcoxonSignedRank(y, x);
  EXPECT_EQ(swapped.w_minus, 55.0);
  EXPECT_EQ(swapped.p_value, r.p_value);
  // n = 5, all positive: p = 2/32 (never below 0.0625, the classic n = 5 limit).
  r = WilcoxonSignedRank({1, 2, 3, 4, 5}, {0, 0, 0, 0, 0});
  EXPECT_EQ(r.p_value, 0.0625);
  // One pair: p = 1.
  EXPECT_EQ(WilcoxonSignedRank({2.0}, {1.0}).p_value, 1.0);
}

TEST(Wilcoxon, TextbookExampleWithZeroAndTiesUsesTheCorrectedNormalApproximation) {
  // Wikipedia's example: differences 15, -7, 5, 20, 0, -9, 17, -12, 5, -10.
  const std::vector<double> x = {125, 115, 130, 140, 140, 115, 140, 125, 140, 135};
  const std::vector<double> y = {110, 122, 125, 120, 140, 124, 123, 137, 135, 145};
  const WilcoxonResult r = WilcoxonSignedRank(x, y);
  EXPECT_EQ(r.pairs, 10);
  EXPECT_EQ(r.zeros_dropped, 1);
  EXPECT_EQ(r.n, 9);
  EXPECT_TRUE(r.ties);  // the two 5s share rank 1.5
  EXPECT_FALSE(r.exact);
  EXPECT_EQ(r.w_plus, 27.0);
  EXPECT_EQ(r.w_minus, 18.0);
  // mu = 22.5, sigma^2 = 71.25 - (2^3 - 2)/48 = 71.125, z = (4.5 - 0.5)/sigma.
  EXPECT_NEAR(r.z, 4.0 / std::sqrt(71.125), 1e-14);
  EXPECT_NEAR(r.p_value, 0.6352893188352069, 1e-12);  // erfc(z / sqrt 2), Python math.erfc
}

TEST(Wilcoxon, ExactBelowFiftyPairsAsR) {
  // n = 30 without ties: exact, as R's wilcox.test (the normal approximation
  // gave 0.0114 for W+ = 109 and flipped the verdict at alpha = 0.01).
  std::vector<double> x, y;
  for (int i = 1; i <= 30; ++i) {
    x.push_back(i % 4 != 3 ? i : -i);
    y.push_back(0.0);
  }
  const WilcoxonResult r = WilcoxonSignedRank(x, y);
  EXPECT_TRUE(r.exact);
  EXPECT_EQ(r.w_plus, 360.0);
  EXPECT_NEAR(r.p_value, 0.0076121371239423769, 1e-15);  // R: wilcox.test(x)$p.value
  // The case, n = 30, W+ = 109: R's 2 * psignrank(109, 30).
  std::vector<double> u, v(30, 0.0);
  int left = 109;
  for (int rank = 30; rank >= 1; --rank) {
    const bool plus = rank <= left;
    if (plus) left -= rank;
    u.push_back(plus ? rank : -rank);
  }
  ASSERT_EQ(left, 0);
  const WilcoxonResult q = WilcoxonSignedRank(u, v);
  EXPECT_EQ(q.w_plus, 109.0);
  EXPECT_NEAR(q.p_value, 0.0099315103143453615, 1e-15);
}

TEST(Wilcoxon, FiftyPairsAndMoreUseTheNormalApproximation) {
  std::vector<double> x, y;
  for (int i = 1; i <= 60; ++i) {
    x.push_back(i % 4 != 3 ? i : -i);
    y.push_back(0.0);
  }
  const WilcoxonResult r = WilcoxonSignedRank(x, y);
  EXPECT_FALSE(r.exact);
  EXPECT_EQ(r.w_plus, 1365.0);
  EXPECT_NEAR(r.p_value, 0.00093616277608173895, 1e-12);  // R: wilcox.test(x)$p.value
}

TEST(Wilcoxon, ZerosAllTiesAndBadInput) {
  // Zero differences are dropped from the ranks, and (as in R) make the
  // test use the normal approximation: R gives 0.625 and 0.58388242077036523.
  const WilcoxonResult a = WilcoxonSignedRank({1, 2, -3, 4}, {0, 0, 0, 0});
  const WilcoxonResult b = WilcoxonSignedRank({1, 2, -3, 4, 7, 7}, {0, 0, 0, 0, 7, 7});
  EXPECT_EQ(b.zeros_dropped, 2);
  EXPECT_TRUE(a.exact);
  EXPECT_FALSE(b.exact);
  EXPECT_EQ(a.p_value, 0.625);
  EXPECT_NEAR(b.p_value, 0.58388242077036523, 1e-15);
  EXPECT_EQ(a.w_plus, b.w_plus);
  // Every pair equal: no evidence.
  const WilcoxonResult same = WilcoxonSignedRank({1, 2, 3}, {1, 2, 3});
  EXPECT_EQ(same.n, 0);
  EXPECT_EQ(same.p_value, 1.0);
  const WilcoxonResult none = WilcoxonSignedRank({}, {});
  EXPECT_EQ(none.p_value, 1.0);
  // All |d| tied, signs balanced: W+ = mu, z = 0, p = 1.
  const WilcoxonResult tied = WilcoxonSignedRank({1, -1, 1, -1}, {0, 0, 0, 0});
  EXPECT_TRUE(tied.ties);
  EXPECT_EQ(tied.z, 0.0);
  EXPECT_EQ(tied.p_value, 1.0);
  // Infinite costs (e.g. a failed episode) compare without NaN.
  const WilcoxonResult inf = WilcoxonSignedRank({HUGE_VAL, 1.0, 2.0}, {HUGE_VAL, 0.0, 0.0});
  EXPECT_EQ(inf.zeros_dropped, 1);
  EXPECT_THROW(WilcoxonSignedRank({1.0}, {1.0, 2.0}), std::invalid_argument);
  EXPECT_THROW(WilcoxonSignedRank({std::nan("")}, {1.0}), std::invalid_argument);
  // p is a probability for random data.
  Stream s(StreamKey{5, Purpose::kGeneric, 0, 0, 0});
  for (int t = 0; t < 100; ++t) {
    std::vector<double> u, v;
    const int n = static_cast<int>(s.UniformInt(60));
    for (int i = 0; i < n; ++i) {
      u.push_back(std::round(s.Uniform() * 5));
      v.push_back(std::round(s.Uniform() * 5));
    }
    const double p = WilcoxonSignedRank(u, v).p_value;
    ASSERT_GE(p, 0.0);
    ASSERT_LE(p, 1.0);
  }
}

TEST(McNemar, ExactIsTheTwoSidedBinomialTest) {
  // b10 = 1, b01 = 9: 2 (C(10,0) + C(10,1)) / 2^10.
  McNemarResult r = McNemarFromCounts(1, 9);
  EXPECT_TRUE(r.exact);
  EXPECT_EQ(r.p_value, 22.0 / 1024.0);
  EXPECT_EQ(McNemarFromCounts(9, 1).p_value, r.p_value);
  // Balanced: p = 1 (capped).
  EXPECT_EQ(McNemarFromCounts(5, 5).p_value, 1.0);
  // 0 vs 24 (the largest exact case): 2 / 2^24.
  EXPECT_EQ(McNemarFromCounts(0, 24).p_value, std::ldexp(2.0, -24));
  // No discordant pair: no evidence.
  EXPECT_EQ(McNemarFromCounts(0, 0).p_value, 1.0);
  EXPECT_THROW(McNemarFromCounts(-1, 3), std::invalid_argument);
}

TEST(McNemar, ChiSquareWithContinuityCorrectionFrom25DiscordantPairs) {
  const McNemarResult r = McNemarFromCounts(10, 30);
  EXPECT_FALSE(r.exact);
  EXPECT_DOUBLE_EQ(r.statistic, 19.0 * 19.0 / 40.0);
  EXPECT_NEAR(r.p_value, 0.002663119259138554, 1e-13);  // erfc(sqrt(9.025 / 2))
  const McNemarResult even = McNemarFromCounts(20, 20);
  EXPECT_EQ(even.statistic, 0.0);
  EXPECT_EQ(even.p_value, 1.0);
  EXPECT_FALSE(McNemarFromCounts(12, 13).exact);
  EXPECT_TRUE(McNemarFromCounts(12, 12).exact);
}

TEST(McNemar, CountsPairedOutcomes) {
  const std::vector<bool> a = {true, true, false, false, true, false, true};
  const std::vector<bool> b = {true, false, true, false, false, false, true};
  const McNemarResult r = McNemar(a, b);
  EXPECT_EQ(r.both, 2);
  EXPECT_EQ(r.only_first, 2);
  EXPECT_EQ(r.only_second, 1);
  EXPECT_EQ(r.neither, 2);
  EXPECT_EQ(r.p_value, 1.0);  // 2 * (1 + 3) / 8 capped
  EXPECT_THROW(McNemar(a, {true}), std::invalid_argument);
}

TEST(EffectSize, CliffsDeltaAndMedianDifferenceByHand) {
  EXPECT_EQ(CliffsDelta({5, 6, 7}, {1, 2}), 1.0);
  EXPECT_EQ(CliffsDelta({1, 2}, {5, 6, 7}), -1.0);
  EXPECT_EQ(CliffsDelta({1, 2, 3}, {2, 2, 2}), 0.0);
  // 3 > {1, 2}, < 4: +1; 4 > {1, 2}, = 4: +2; 5: +3 => 6 / 9.
  EXPECT_DOUBLE_EQ(CliffsDelta({3, 4, 5}, {1, 2, 4}), 6.0 / 9.0);
  EXPECT_TRUE(std::isnan(CliffsDelta({}, {1.0})));
  EXPECT_THROW(CliffsDelta({std::nan("")}, {1.0}), std::invalid_argument);
  EXPECT_STREQ(CliffsDeltaMagnitude(0.1), "negligible");
  EXPECT_STREQ(CliffsDeltaMagnitude(-0.2), "small");
  EXPECT_STREQ(CliffsDeltaMagnitude(0.4), "medium");
  EXPECT_STREQ(CliffsDeltaMagnitude(-0.9), "large");
  EXPECT_STREQ(CliffsDeltaMagnitude(std::nan("")), "n/a");
  EXPECT_EQ(MedianDifference({10, 20, 30}, {1, 2, 3}), 18.0);
  EXPECT_EQ(MedianDifference({1, 2, 3, 4}, {0, 0, 0, 0}), 2.5);
  EXPECT_TRUE(std::isnan(MedianDifference({}, {})));
  EXPECT_THROW(MedianDifference({1.0}, {}), std::invalid_argument);
}

TEST(Holm, AdjustsByRankAndStaysMonotone) {
  // Sorted 0.01, 0.02, 0.04 -> 3 * 0.01, 2 * 0.02, max(0.04, 0.04) (returned in input order).
  const std::vector<double> adjusted = HolmAdjust({0.04, 0.01, 0.02});
  ASSERT_EQ(adjusted.size(), 3u);
  EXPECT_DOUBLE_EQ(adjusted[0], 0.04);
  EXPECT_DOUBLE_EQ(adjusted[1], 0.03);
  EXPECT_DOUBLE_EQ(adjusted[2], 0.04);
  // Monotone step: 0.001 * 3 = 0.003, 0.5 * 2 = 1 (capped), 0.6 -> max(1, 0.6) = 1.
  EXPECT_EQ(HolmAdjust({0.6, 0.001, 0.5}), (std::vector<double>{1.0, 0.003, 1.0}));
  EXPECT_EQ(HolmAdjust({0.2}), std::vector<double>{0.2});
  EXPECT_TRUE(HolmAdjust({}).empty());
  EXPECT_THROW(HolmAdjust({0.1, 1.5}), std::invalid_argument);
  EXPECT_THROW(HolmAdjust({std::nan("")}), std::invalid_argument);
}

}  // namespace
}  // namespace flctune::apps

namespace flctune::apps {
namespace {

TEST(McNemarPlan, SampleSizeMatchesConnorsFormulaByHand) {
  // (1.959964 sqrt(0.1) + 0.841621 sqrt(0.0975))^2 / 0.0025 = 311.587 -> 312.
  EXPECT_EQ(McNemarSampleSize(0.1, 0.05, 0.05, 0.8), 312);
  // alpha 0.01, pd 0.08, d 0.03: 1035.25 -> 1036.
  EXPECT_EQ(McNemarSampleSize(0.08, -0.03, 0.01, 0.8), 1036);
  // The power at that size reaches the target, one pair less does not.
  EXPECT_GE(McNemarPower(312, 0.1, 0.05, 0.05), 0.8);
  EXPECT_LT(McNemarPower(311, 0.1, 0.05, 0.05), 0.8);
  EXPECT_NEAR(McNemarPower(1000, 0.08, 0.03, 0.01), 0.78309, 1e-4);
  // A discordance below |d| is impossible: raised to |d|.
  EXPECT_EQ(McNemarSampleSize(0.0, 0.03, 0.05, 0.8), McNemarSampleSize(0.03, 0.03, 0.05, 0.8));
  // The detectable difference inverts the power.
  const double d = McNemarDetectableDifference(312, 0.1, 0.05, 0.8);
  EXPECT_NEAR(McNemarPower(312, 0.1, d, 0.05), 0.8, 1e-4);
  EXPECT_NEAR(d, 0.05, 2e-4);
  EXPECT_THROW(McNemarSampleSize(0.1, 0.0, 0.05, 0.8), std::invalid_argument);
  EXPECT_THROW(McNemarSampleSize(0.1, 0.05, 0.0, 0.8), std::invalid_argument);
  EXPECT_THROW(McNemarPower(0, 0.1, 0.05, 0.05), std::invalid_argument);
}

TEST(McNemarPlan, PlannedSizeGivesThePlannedPowerInSimulation) {
  // Pairs with P(only B) = 0.075, P(only A) = 0.025 (pd = 0.1, d = 0.05):
  // at the planned n = 312 our McNemar test at alpha 0.05 rejects in about
  // 80% of 2000 simulated test sets (the normal approximation is close, not
  // exact: within 0.04).
  const long n = McNemarSampleSize(0.1, 0.05, 0.05, 0.8);
  int rejected = 0;
  const int trials = 2000;
  for (int t = 0; t < trials; ++t) {
    Stream s(StreamKey{99, Purpose::kBootstrap, static_cast<std::uint64_t>(t), 0, 0});
    long only_a = 0, only_b = 0;
    for (long i = 0; i < n; ++i) {
      const double u = s.Uniform();
      only_b += u < 0.075;
      only_a += u >= 0.075 && u < 0.1;
    }
    rejected += McNemarFromCounts(only_a, only_b).p_value < 0.05;
  }
  EXPECT_NEAR(static_cast<double>(rejected) / trials, 0.8, 0.04);
}

}  // namespace
}  // namespace flctune::apps
