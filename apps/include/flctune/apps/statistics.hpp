// Statistics of `flctune compare`: intervals for rates and medians, paired
// tests between two controllers run on the same episodes, effect sizes.
//
// What is used where (issue 5):
//   success / collision / timeout rate  -> WilsonInterval (score interval)
//   median time, median path ratio      -> BootstrapMedianInterval (percentile)
//   cost, paired by episode             -> WilcoxonSignedRank (two-sided)
//   success, paired by episode          -> McNemar (two-sided)
//   how much better                     -> MedianDifference, CliffsDelta
//   several controllers vs the first    -> HolmAdjust (family-wise p-values)
//
// Methods
//   Wilson (1927): with p = k/n and z = Phi^-1(1 - (1 - confidence)/2),
//     centre = (p + z^2/(2n)) / (1 + z^2/n)
//     half   = z / (1 + z^2/n) * sqrt(p (1 - p)/n + z^2/(4 n^2))
//     [centre - half, centre + half], clipped to [0, 1]. Unlike the Wald
//     interval it is never empty or outside [0, 1] at k = 0 or k = n.
//   Bootstrap percentile interval of the median (Efron): B resamples of size
//     n drawn with replacement; resample r uses its own counter-based stream
//     Stream({seed, Purpose::kBootstrap, key, r, 0}) and draws n indices with
//     UniformInt(n); the interval is the (1-c)/2 and (1+c)/2 quantiles
//     (type 7: linear between order statistics) of the B medians. Same seed,
//     key and data => the same interval bit for bit, on any machine.
//   Wilcoxon signed-rank (paired x, y), as R's wilcox.test(x, y, paired =
//     TRUE) with its defaults (exact = NULL, correct = TRUE):
//     d_i = x_i - y_i; zero differences are DROPPED (Wilcoxon's method; n
//     counts the non-zero ones); |d| ranked 1..n with ties given their
//     average rank; W+ = sum of the ranks of positive d, W- = n(n+1)/2 - W+.
//       n < 50 (kWilcoxonExactBelow), no tied |d| and no zero d: EXACT p from
//         the null distribution of W+ (every sign pattern equally likely;
//         counted by dynamic programming), p = min(1, 2 P(W+ <= min(W+, W-))).
//       otherwise (n >= 50, or ties, or zeros): the normal approximation with
//         tie correction and continuity correction, which is what R does for
//         ties and zeros too (an exact null over tied mid-ranks is not R's
//         default): mu = n(n+1)/4,
//         sigma^2 = n(n+1)(2n+1)/24 - sum_ties (t^3 - t)/48,
//         c = 0.5 sign(W+ - mu), z = |W+ - mu - c| / sigma, p = 2 (1 - Phi(z)).
//     tests/apps/r_reference_test.cpp checks p against R within 1e-9.
//   McNemar (paired binary a, b): the discordant counts
//       b10 = #(a true, b false), b01 = #(a false, b true), m = b10 + b01.
//       m < 25 (kMcNemarExactBelow): EXACT binomial test of b10 ~ Bin(m, 1/2),
//         p = min(1, 2 sum_{k <= min(b10, b01)} C(m, k) / 2^m);
//         (R: binom.test(b10, m, 0.5)$p.value);
//       otherwise: chi-square with Edwards' continuity correction,
//         X^2 = max(0, |b10 - b01| - 1)^2 / m, p = P(chi2_1 >= X^2)
//         (R: mcnemar.test, except at b10 = b01, where R's (0 - 1)^2 / m
//         gives p < 1 and this gives p = 1, as binom.test does).
//       m = 0: p = 1 (no evidence either way).
//   Cliff's delta (x vs y, all pairs): P(X > Y) - P(X < Y), in [-1, 1];
//     |delta| < 0.147 negligible, < 0.33 small, < 0.474 medium, else large
//     (Romano et al. 2006).
//
// Conventions: "undefined" results (n = 0) are NaN estimates, never an
// exception; misuse (sizes that differ, NaN data, confidence outside (0, 1))
// throws std::invalid_argument naming the argument and its value.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace flctune::apps {

// A point estimate with a two-sided interval. estimate is NaN when there is
// no data (then lower/upper are the widest possible: [0, 1] for a rate, NaN
// for a median).
struct Interval {
  double estimate = 0.0;
  double lower = 0.0;
  double upper = 0.0;
  double confidence = 0.95;
};

// Phi^-1(p), the standard normal quantile; p in (0, 1) (0 -> -inf, 1 -> +inf,
// otherwise NaN). Acklam's approximation refined by one Halley step (~1e-15).
double NormalQuantile(double p);
// Phi(x), the standard normal CDF.
double NormalCdf(double x);

// Wilson score interval of successes/trials. Throws std::invalid_argument
// when successes < 0, successes > trials or confidence is not in (0, 1).
// trials = 0: estimate NaN, interval [0, 1].
Interval WilsonInterval(long successes, long trials, double confidence = 0.95);

// Median (mean of the two middle values for even n); NaN for an empty sample.
// Throws std::invalid_argument when a value is NaN.
double Median(std::vector<double> values);

// Quantile of type 7 (Hyndman & Fan; R's default, NumPy's "linear") of an
// ASCENDING-sorted sample; q in [0, 1]. NaN for an empty sample.
double SortedQuantile(const std::vector<double>& sorted, double q);

struct BootstrapOptions {
  int resamples = 2000;      // B; in [1, 10^7]; >= 1000 for 95% percentile intervals
  double confidence = 0.95;  // in (0, 1)
  std::uint64_t seed = 1;    // campaign/report seed
  // Which statistic of the report this is (e.g. controller index * 16 +
  // metric), so two intervals of one report never share draws.
  std::uint64_t key = 0;

  // Every problem, each naming field, value and rule; empty = valid.
  std::vector<std::string> Validate() const;
};

// Percentile bootstrap interval of the median; estimate = the sample median.
// Empty sample: all NaN. Throws std::invalid_argument on invalid options or
// NaN in the sample. Cost O(B n); one scratch buffer, no allocation per resample.
Interval BootstrapMedianInterval(const std::vector<double>& sample, const BootstrapOptions& options = {});

// Ranked pairs below which the Wilcoxon test is exact (R's threshold).
inline constexpr int kWilcoxonExactBelow = 50;

struct WilcoxonResult {
  int pairs = 0;            // all pairs given
  int zeros_dropped = 0;    // pairs with x == y (not ranked)
  int n = 0;                // ranked pairs = pairs - zeros_dropped
  double w_plus = 0.0;      // sum of ranks of x > y
  double w_minus = 0.0;     // sum of ranks of x < y
  bool ties = false;        // some |d| share a rank
  bool exact = false;       // p from the exact null distribution (n < 50, no ties, no zeros)
  double z = 0.0;           // normal approximation's z (0 when exact)
  double p_value = 1.0;     // two-sided, in [0, 1]; 1 when n = 0
};

// Wilcoxon signed-rank test of x against y (paired by index). Throws
// std::invalid_argument when the sizes differ or a value is NaN.
// Infinite values are allowed (inf - inf = 0 is treated as a tie at zero).
WilcoxonResult WilcoxonSignedRank(const std::vector<double>& x, const std::vector<double>& y);

// Discordant pairs below which McNemar's test is exact (binomial).
inline constexpr long kMcNemarExactBelow = 25;

struct McNemarResult {
  long both = 0;         // a and b true
  long only_first = 0;   // a true, b false (b10)
  long only_second = 0;  // a false, b true (b01)
  long neither = 0;
  bool exact = false;    // binomial (m < kMcNemarExactBelow) or chi-square
  double statistic = 0.0;  // X^2 with continuity correction (0 when exact)
  double p_value = 1.0;    // two-sided, in [0, 1]
};

// McNemar's test on paired outcomes (e.g. success of controller A and B on
// the same episodes). Throws std::invalid_argument when the sizes differ.
McNemarResult McNemar(const std::vector<bool>& first, const std::vector<bool>& second);
// From the discordant counts alone; throws std::invalid_argument when negative.
McNemarResult McNemarFromCounts(long only_first, long only_second);

// Sample size and power of McNemar's test (Connor 1987, the normal
// approximation without continuity correction), for planning a test set:
//   discordance pd = P(exactly one controller succeeds) = p10 + p01,
//   difference  d  = p10 - p01 (the success-rate difference to detect),
//   n = ceil((z_{1-alpha/2} sqrt(pd) + z_{power} sqrt(pd - d^2))^2 / d^2),
//   power(n) = Phi((|d| sqrt(n) - z_{1-alpha/2} sqrt(pd)) / sqrt(pd - d^2)).
// A discordance below |d| is impossible (|p10 - p01| <= p10 + p01); it is
// raised to |d|, the smallest discordance that difference allows, so a pilot
// that saw almost no disagreement still gives a finite, honest size.
// Throws std::invalid_argument unless d != 0, |d| < 1, pd in [0, 1],
// alpha in (0, 1), power in (0, 1), n >= 1.
long McNemarSampleSize(double discordance, double difference, double alpha, double power);
double McNemarPower(long pairs, double discordance, double difference, double alpha);
// The smallest |d| detectable with `pairs` pairs at that power (bisection on
// McNemarPower, to 1e-6); 1 when even d -> 1 is not enough.
double McNemarDetectableDifference(long pairs, double discordance, double alpha, double power);

// Median of x_i - y_i (paired); NaN when empty. Throws std::invalid_argument
// when the sizes differ or a value is NaN.
double MedianDifference(const std::vector<double>& x, const std::vector<double>& y);

// Cliff's delta of x over y (independent samples, or the two sides of paired
// ones): +1 when every x exceeds every y. NaN when either is empty. Throws
// std::invalid_argument on NaN. O((n + m) log m).
double CliffsDelta(const std::vector<double>& x, const std::vector<double>& y);
// "negligible", "small", "medium", "large" (Romano et al.); "n/a" for NaN.
const char* CliffsDeltaMagnitude(double delta);

// Holm-Bonferroni adjusted p-values (same order as given), for comparing the
// first controller with several others at one family-wise error rate:
// sorted ascending p_(1..m), adjusted_(i) = max_{j <= i} min(1, (m - j + 1) p_(j)).
// Throws std::invalid_argument when a p-value is NaN or outside [0, 1].
std::vector<double> HolmAdjust(const std::vector<double>& p_values);

}  // namespace flctune::apps
