// Statistics of `flctune compare` (see statistics.hpp for the methods).
#include "flctune/apps/statistics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "flctune/base/random.hpp"

namespace flctune::apps {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kSqrt2 = 1.4142135623730951;

std::string Num(double v) {
  std::ostringstream out;
  out.precision(17);
  out << v;
  return out.str();
}

void RequireNoNaN(const std::vector<double>& values, const char* name) {
  for (std::size_t i = 0; i < values.size(); ++i)
    if (std::isnan(values[i]))
      throw std::invalid_argument(std::string(name) + "[" + std::to_string(i) + "] is NaN");
}

void RequireSameSize(std::size_t a, std::size_t b, const char* what) {
  if (a != b)
    throw std::invalid_argument(std::string(what) + ": paired samples of different sizes (" + std::to_string(a) +
                                " and " + std::to_string(b) + ")");
}

// Median of values[0..n) in place (reorders them).
double MedianInPlace(double* values, std::size_t n) {
  if (n == 0) return kNaN;
  double* mid = values + n / 2;
  std::nth_element(values, mid, values + n);
  const double upper = *mid;
  if (n % 2 == 1) return upper;
  const double lower = *std::max_element(values, mid);
  return lower + 0.5 * (upper - lower);  // no overflow for large magnitudes
}

}  // namespace

double NormalCdf(double x) { return 0.5 * std::erfc(-x / kSqrt2); }

double NormalQuantile(double p) {
  if (std::isnan(p) || p < 0.0 || p > 1.0) return kNaN;
  if (p == 0.0) return -std::numeric_limits<double>::infinity();
  if (p == 1.0) return std::numeric_limits<double>::infinity();
  // Acklam's rational approximation (relative error < 1.15e-9) ...
  static const double a[] = {-3.969683028665376e+01, 2.209460984245205e+02, -2.759285104469687e+02,
                             1.383577518672690e+02,  -3.066479806614716e+01, 2.506628277459239e+00};
  static const double b[] = {-5.447609879822406e+01, 1.615858368580409e+02, -1.556989798598866e+02,
                             6.680131188771972e+01, -1.328068155288572e+01};
  static const double c[] = {-7.784894002430293e-03, -3.223964580411365e-01, -2.400758277161838e+00,
                             -2.549732539343734e+00, 4.374664141464968e+00,  2.938163982698783e+00};
  static const double d[] = {7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00,
                             3.754408661907416e+00};
  constexpr double kLow = 0.02425;
  double x;
  if (p < kLow) {
    const double q = std::sqrt(-2.0 * std::log(p));
    x = (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
        ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1.0);
  } else if (p <= 1.0 - kLow) {
    const double q = p - 0.5, r = q * q;
    x = (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
        (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1.0);
  } else {
    const double q = std::sqrt(-2.0 * std::log1p(-p));
    x = -(((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
        ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1.0);
  }
  // ... refined by one Halley step on Phi(x) - p, to full double precision.
  const double e = NormalCdf(x) - p;
  const double u = e * std::sqrt(2.0 * 3.141592653589793) * std::exp(0.5 * x * x);
  return x - u / (1.0 + 0.5 * x * u);
}

Interval WilsonInterval(long successes, long trials, double confidence) {
  if (!(confidence > 0.0 && confidence < 1.0))
    throw std::invalid_argument("WilsonInterval: confidence = " + Num(confidence) + " (must be in (0, 1))");
  if (successes < 0 || trials < 0 || successes > trials)
    throw std::invalid_argument("WilsonInterval: successes = " + std::to_string(successes) +
                                ", trials = " + std::to_string(trials) + " (need 0 <= successes <= trials)");
  Interval out;
  out.confidence = confidence;
  if (trials == 0) {
    out.estimate = kNaN;
    out.lower = 0.0;
    out.upper = 1.0;
    return out;
  }
  const double n = static_cast<double>(trials);
  const double p = static_cast<double>(successes) / n;
  const double z = NormalQuantile(0.5 + 0.5 * confidence);
  const double z2 = z * z;
  const double denominator = 1.0 + z2 / n;
  const double centre = (p + z2 / (2.0 * n)) / denominator;
  const double half = z / denominator * std::sqrt(p * (1.0 - p) / n + z2 / (4.0 * n * n));
  out.estimate = p;
  // At k = 0 (k = n) the bound is exactly 0 (1); the clip removes rounding.
  out.lower = successes == 0 ? 0.0 : std::clamp(centre - half, 0.0, 1.0);
  out.upper = successes == trials ? 1.0 : std::clamp(centre + half, 0.0, 1.0);
  return out;
}

double Median(std::vector<double> values) {
  RequireNoNaN(values, "Median: values");
  return MedianInPlace(values.data(), values.size());
}

double SortedQuantile(const std::vector<double>& sorted, double q) {
  if (sorted.empty()) return kNaN;
  const double h = (static_cast<double>(sorted.size()) - 1.0) * std::clamp(q, 0.0, 1.0);
  const std::size_t i = static_cast<std::size_t>(std::floor(h));
  if (i + 1 >= sorted.size()) return sorted.back();
  const double f = h - static_cast<double>(i);
  return f == 0.0 ? sorted[i] : sorted[i] + f * (sorted[i + 1] - sorted[i]);
}

std::vector<std::string> BootstrapOptions::Validate() const {
  std::vector<std::string> problems;
  if (resamples < 1 || resamples > 10000000)
    problems.push_back("BootstrapOptions::resamples = " + std::to_string(resamples) + " (must be in [1, 10^7])");
  if (!(confidence > 0.0 && confidence < 1.0))
    problems.push_back("BootstrapOptions::confidence = " + Num(confidence) + " (must be in (0, 1))");
  return problems;
}

Interval BootstrapMedianInterval(const std::vector<double>& sample, const BootstrapOptions& options) {
  const std::vector<std::string> problems = options.Validate();
  if (!problems.empty()) throw std::invalid_argument(problems.front());
  RequireNoNaN(sample, "BootstrapMedianInterval: sample");
  Interval out;
  out.confidence = options.confidence;
  if (sample.empty()) {
    out.estimate = out.lower = out.upper = kNaN;
    return out;
  }
  out.estimate = Median(sample);
  const std::size_t n = sample.size();
  const auto n32 = static_cast<std::uint32_t>(std::min<std::size_t>(n, 0xFFFFFFFFu));
  std::vector<double> resample(n);
  std::vector<double> medians(static_cast<std::size_t>(options.resamples));
  for (int r = 0; r < options.resamples; ++r) {
    // One stream per resample: a resample is a function of (seed, key, r) only.
    Stream stream(StreamKey{options.seed, Purpose::kBootstrap, options.key, static_cast<std::uint64_t>(r), 0});
    for (std::size_t i = 0; i < n; ++i) resample[i] = sample[stream.UniformInt(n32)];
    medians[static_cast<std::size_t>(r)] = MedianInPlace(resample.data(), n);
  }
  std::sort(medians.begin(), medians.end());
  const double alpha = 1.0 - options.confidence;
  out.lower = SortedQuantile(medians, 0.5 * alpha);
  out.upper = SortedQuantile(medians, 1.0 - 0.5 * alpha);
  return out;
}

WilcoxonResult WilcoxonSignedRank(const std::vector<double>& x, const std::vector<double>& y) {
  RequireSameSize(x.size(), y.size(), "WilcoxonSignedRank");
  RequireNoNaN(x, "WilcoxonSignedRank: x");
  RequireNoNaN(y, "WilcoxonSignedRank: y");
  WilcoxonResult out;
  out.pairs = static_cast<int>(x.size());
  std::vector<double> d;
  d.reserve(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double diff = x[i] == y[i] ? 0.0 : x[i] - y[i];  // inf == inf: a tie, not NaN
    if (diff == 0.0) {
      ++out.zeros_dropped;
    } else {
      d.push_back(diff);
    }
  }
  const int n = static_cast<int>(d.size());
  out.n = n;
  if (n == 0) return out;  // no evidence: p = 1

  std::sort(d.begin(), d.end(), [](double a, double b) { return std::fabs(a) < std::fabs(b); });
  double tie_term = 0.0;  // sum of t^3 - t over groups of tied |d|
  for (int i = 0; i < n;) {
    int j = i;
    while (j + 1 < n && std::fabs(d[static_cast<std::size_t>(j + 1)]) == std::fabs(d[static_cast<std::size_t>(i)])) ++j;
    const double rank = 0.5 * (i + 1 + j + 1);  // average of ranks i+1 .. j+1
    const double t = j - i + 1;
    if (t > 1) {
      out.ties = true;
      tie_term += t * t * t - t;
    }
    for (int k = i; k <= j; ++k) (d[static_cast<std::size_t>(k)] > 0 ? out.w_plus : out.w_minus) += rank;
    i = j + 1;
  }

  const double nn = n;
  if (n < kWilcoxonExactBelow && !out.ties && out.zeros_dropped == 0) {
    // Null distribution of W+: each rank 1..n enters with probability 1/2.
    // The counts are integers below 2^49, exact in doubles.
    out.exact = true;
    const int max_w = n * (n + 1) / 2;
    std::vector<double> count(static_cast<std::size_t>(max_w) + 1, 0.0);
    count[0] = 1.0;
    for (int rank = 1; rank <= n; ++rank)
      for (int w = rank * (rank + 1) / 2; w >= rank; --w)
        count[static_cast<std::size_t>(w)] += count[static_cast<std::size_t>(w - rank)];
    const int w = static_cast<int>(std::min(out.w_plus, out.w_minus));
    double tail = 0.0;
    for (int k = 0; k <= w; ++k) tail += count[static_cast<std::size_t>(k)];
    out.p_value = std::min(1.0, 2.0 * std::ldexp(tail, -n));
    return out;
  }
  const double mu = nn * (nn + 1.0) / 4.0;
  const double variance = nn * (nn + 1.0) * (2.0 * nn + 1.0) / 24.0 - tie_term / 48.0;
  if (!(variance > 0.0)) return out;  // cannot happen for n >= 1, kept as a guard
  // R's continuity correction: 0.5 towards the mean, by the sign of W+ - mu
  // (none at W+ = mu), so |W+ - mu| = 0.25 gives |z| = 0.25 / sigma.
  const double deviation = out.w_plus - mu;
  const double correction = deviation > 0.0 ? 0.5 : deviation < 0.0 ? -0.5 : 0.0;
  out.z = std::fabs(deviation - correction) / std::sqrt(variance);
  out.p_value = std::min(1.0, std::erfc(out.z / kSqrt2));
  return out;
}

McNemarResult McNemarFromCounts(long only_first, long only_second) {
  if (only_first < 0 || only_second < 0)
    throw std::invalid_argument("McNemarFromCounts: discordant counts " + std::to_string(only_first) + ", " +
                                std::to_string(only_second) + " (must be >= 0)");
  McNemarResult out;
  out.only_first = only_first;
  out.only_second = only_second;
  const long m = only_first + only_second;
  if (m == 0) {
    out.exact = true;
    return out;
  }
  if (m < kMcNemarExactBelow) {
    out.exact = true;
    // 2 P(Bin(m, 1/2) <= min): terms C(m, k) / 2^m are exact in doubles for m < 25.
    const long k_max = std::min(only_first, only_second);
    double term = std::ldexp(1.0, -static_cast<int>(m));  // C(m, 0) / 2^m
    double tail = 0.0;
    for (long k = 0; k <= k_max; ++k) {
      tail += term;
      term = term * static_cast<double>(m - k) / static_cast<double>(k + 1);
    }
    out.p_value = std::min(1.0, 2.0 * tail);
    return out;
  }
  const double excess = std::max(0.0, std::fabs(static_cast<double>(only_first - only_second)) - 1.0);
  out.statistic = excess * excess / static_cast<double>(m);
  out.p_value = std::erfc(std::sqrt(0.5 * out.statistic));  // P(chi2_1 >= X^2)
  return out;
}

McNemarResult McNemar(const std::vector<bool>& first, const std::vector<bool>& second) {
  RequireSameSize(first.size(), second.size(), "McNemar");
  long both = 0, only_first = 0, only_second = 0, neither = 0;
  for (std::size_t i = 0; i < first.size(); ++i) {
    if (first[i] && second[i]) ++both;
    else if (first[i]) ++only_first;
    else if (second[i]) ++only_second;
    else ++neither;
  }
  McNemarResult out = McNemarFromCounts(only_first, only_second);
  out.both = both;
  out.neither = neither;
  return out;
}

double MedianDifference(const std::vector<double>& x, const std::vector<double>& y) {
  RequireSameSize(x.size(), y.size(), "MedianDifference");
  RequireNoNaN(x, "MedianDifference: x");
  RequireNoNaN(y, "MedianDifference: y");
  std::vector<double> d(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) d[i] = x[i] == y[i] ? 0.0 : x[i] - y[i];
  return MedianInPlace(d.data(), d.size());
}

double CliffsDelta(const std::vector<double>& x, const std::vector<double>& y) {
  RequireNoNaN(x, "CliffsDelta: x");
  RequireNoNaN(y, "CliffsDelta: y");
  if (x.empty() || y.empty()) return kNaN;
  std::vector<double> sorted = y;
  std::sort(sorted.begin(), sorted.end());
  double balance = 0.0;  // #(x > y) - #(x < y)
  for (double v : x) {
    const auto below = std::lower_bound(sorted.begin(), sorted.end(), v) - sorted.begin();
    const auto above = sorted.end() - std::upper_bound(sorted.begin(), sorted.end(), v);
    balance += static_cast<double>(below - above);
  }
  return balance / (static_cast<double>(x.size()) * static_cast<double>(y.size()));
}

const char* CliffsDeltaMagnitude(double delta) {
  if (std::isnan(delta)) return "n/a";
  const double a = std::fabs(delta);
  if (a < 0.147) return "negligible";
  if (a < 0.33) return "small";
  if (a < 0.474) return "medium";
  return "large";
}

std::vector<double> HolmAdjust(const std::vector<double>& p_values) {
  for (std::size_t i = 0; i < p_values.size(); ++i)
    if (!(p_values[i] >= 0.0 && p_values[i] <= 1.0))
      throw std::invalid_argument("HolmAdjust: p_values[" + std::to_string(i) + "] = " + Num(p_values[i]) +
                                  " (must be in [0, 1])");
  const std::size_t m = p_values.size();
  std::vector<std::size_t> order(m);
  for (std::size_t i = 0; i < m; ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return p_values[a] < p_values[b]; });
  std::vector<double> adjusted(m);
  double running = 0.0;  // the max keeps adjusted p monotone in the raw order
  for (std::size_t j = 0; j < m; ++j) {
    running = std::max(running, std::min(1.0, static_cast<double>(m - j) * p_values[order[j]]));
    adjusted[order[j]] = running;
  }
  return adjusted;
}

namespace {
void CheckMcNemarPlan(double pd, double d, double alpha) {
  if (!(d != 0.0 && std::fabs(d) < 1.0)) throw std::invalid_argument("McNemar plan: difference must be in (-1, 1) and not 0");
  if (!(pd >= 0.0 && pd <= 1.0)) throw std::invalid_argument("McNemar plan: discordance must be in [0, 1]");
  if (!(alpha > 0.0 && alpha < 1.0)) throw std::invalid_argument("McNemar plan: alpha must be in (0, 1)");
}
}  // namespace

long McNemarSampleSize(double discordance, double difference, double alpha, double power) {
  CheckMcNemarPlan(discordance, difference, alpha);
  if (!(power > 0.0 && power < 1.0)) throw std::invalid_argument("McNemar plan: power must be in (0, 1)");
  const double d = std::fabs(difference);
  const double pd = std::max(discordance, d);
  const double za = NormalQuantile(1.0 - alpha / 2.0), zb = NormalQuantile(power);
  const double root = za * std::sqrt(pd) + zb * std::sqrt(std::max(0.0, pd - d * d));
  return static_cast<long>(std::ceil(root * root / (d * d) - 1e-9));
}

double McNemarPower(long pairs, double discordance, double difference, double alpha) {
  CheckMcNemarPlan(discordance, difference, alpha);
  if (pairs < 1) throw std::invalid_argument("McNemar plan: pairs must be >= 1");
  const double d = std::fabs(difference);
  const double pd = std::max(discordance, d);
  const double za = NormalQuantile(1.0 - alpha / 2.0);
  const double spread = std::sqrt(std::max(pd - d * d, 1e-300));
  return NormalCdf((d * std::sqrt(static_cast<double>(pairs)) - za * std::sqrt(pd)) / spread);
}

double McNemarDetectableDifference(long pairs, double discordance, double alpha, double power) {
  if (!(power > 0.0 && power < 1.0)) throw std::invalid_argument("McNemar plan: power must be in (0, 1)");
  double lo = 1e-9, hi = 1.0 - 1e-9;
  if (McNemarPower(pairs, discordance, hi, alpha) < power) return 1.0;
  while (hi - lo > 1e-6) {
    const double mid = 0.5 * (lo + hi);
    (McNemarPower(pairs, discordance, mid, alpha) >= power ? hi : lo) = mid;
  }
  return hi;
}

}  // namespace flctune::apps
