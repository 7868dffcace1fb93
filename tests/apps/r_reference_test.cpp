// The p-values of statistics.cpp against R itself (r-base-core, installed by
// scripts/install-deps): wilcox.test(x, y, paired = TRUE), binom.test /
// mcnemar.test and p.adjust(method = "holm") on 200 random paired samples,
// all computed in ONE Rscript run. Skipped with a message when Rscript is
// absent.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "flctune/apps/statistics.hpp"
#include "flctune/base/random.hpp"
#include "support/cli.hpp"

namespace flctune::apps {
namespace {

namespace fs = std::filesystem;

struct Sample {
  std::vector<double> x, y;
};

// n in [5, 60]; values on a coarse grid for half of them (ties and zeros),
// continuous for the others.
std::vector<Sample> MakeSamples() {
  Stream s(StreamKey{2026, Purpose::kGeneric, 15, 0, 0});
  std::vector<Sample> out;
  for (int k = 0; k < 200; ++k) {
    Sample smp;
    const int n = 5 + static_cast<int>(s.UniformInt(56));
    const bool coarse = k % 2 == 1;
    const double shift = (s.Uniform() - 0.3) * 0.8;
    for (int i = 0; i < n; ++i) {
      double a = s.Uniform() * 4.0, b = s.Uniform() * 4.0 - shift;
      if (coarse) a = std::round(a), b = std::round(b);
      smp.x.push_back(a);
      smp.y.push_back(b);
    }
    out.push_back(smp);
  }
  return out;
}

// Discordant counts of McNemar: both branches (m < 25 and above) and b10 = b01.
std::vector<std::pair<long, long>> MakeCounts() {
  Stream s(StreamKey{2026, Purpose::kGeneric, 15, 1, 0});
  std::vector<std::pair<long, long>> out = {{0, 0}, {0, 1}, {5, 5}, {12, 12}, {0, 24}, {10, 30}, {20, 21}, {40, 13}};
  for (int k = 0; k < 200; ++k) {
    const long m = 1 + static_cast<long>(s.UniformInt(60));
    const long b = static_cast<long>(s.UniformInt(static_cast<std::uint32_t>(m + 1)));
    out.push_back({b, m - b});
  }
  return out;
}

std::string Exact(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

TEST(RReference, WilcoxonMcNemarAndHolmMatchR) {
  if (std::system("command -v Rscript > /dev/null 2>&1") != 0) {
    GTEST_SKIP() << "Rscript not found (Debian r-base-core; scripts/install-deps installs it): R references not checked";
  }
  const fs::path dir = test::TempRoot("flctune_r_reference");
  const std::vector<Sample> samples = MakeSamples();
  const std::vector<std::pair<long, long>> counts = MakeCounts();
  std::vector<double> holm_input;
  for (const Sample& smp : samples) holm_input.push_back(WilcoxonSignedRank(smp.x, smp.y).p_value);
  holm_input.resize(30);
  holm_input.push_back(holm_input[3]);  // a tie among the raw p-values
  holm_input.push_back(1.0);

  {
    std::ofstream in(dir / "samples.txt");
    for (const Sample& smp : samples) {
      for (std::size_t i = 0; i < smp.x.size(); ++i) in << (i ? " " : "") << Exact(smp.x[i]);
      in << "\n";
      for (std::size_t i = 0; i < smp.y.size(); ++i) in << (i ? " " : "") << Exact(smp.y[i]);
      in << "\n";
    }
    std::ofstream c(dir / "counts.txt");
    for (const auto& [b, d] : counts) c << b << " " << d << "\n";
    std::ofstream h(dir / "holm.txt");
    for (double p : holm_input) h << Exact(p) << "\n";
  }
  const std::string script = R"R(
options(digits = 17, warn = -1)
args <- commandArgs(trailingOnly = TRUE)
lines <- readLines(file.path(args[1], "samples.txt"))
out <- file(file.path(args[1], "r_out.txt"), "w")
for (k in seq(1, length(lines), by = 2)) {
  x <- as.numeric(strsplit(lines[k], " ")[[1]]); y <- as.numeric(strsplit(lines[k + 1], " ")[[1]])
  p <- if (all(x == y)) 1 else wilcox.test(x, y, paired = TRUE)$p.value
  writeLines(sprintf("%.17g", p), out)
}
counts <- read.table(file.path(args[1], "counts.txt"))
for (k in seq_len(nrow(counts))) {
  b <- counts[k, 1]; c <- counts[k, 2]; m <- b + c
  p <- if (m == 0) 1 else if (m < 25 || b == c) binom.test(b, m, 0.5)$p.value else
       mcnemar.test(matrix(c(1, c, b, 1), 2))$p.value
  writeLines(sprintf("%.17g", p), out)
}
h <- scan(file.path(args[1], "holm.txt"), quiet = TRUE)
writeLines(sprintf("%.17g", p.adjust(h, method = "holm")), out)
close(out)
)R";
  { std::ofstream(dir / "reference.R") << script; }
  const std::string command = "Rscript --vanilla " + (dir / "reference.R").string() + " " + dir.string() + " 2>&1";
  ASSERT_EQ(std::system(command.c_str()), 0) << command;
  std::ifstream r(dir / "r_out.txt");
  std::vector<double> ref;
  for (std::string line; std::getline(r, line);) ref.push_back(std::stod(line));
  ASSERT_EQ(ref.size(), samples.size() + counts.size() + holm_input.size());

  std::size_t at = 0, exact = 0, with_ties_or_zeros = 0;
  double worst = 0.0;
  for (const Sample& smp : samples) {
    const WilcoxonResult w = WilcoxonSignedRank(smp.x, smp.y);
    exact += w.exact;
    with_ties_or_zeros += w.ties || w.zeros_dropped > 0;
    worst = std::max(worst, std::fabs(w.p_value - ref[at]));
    EXPECT_NEAR(w.p_value, ref[at], 1e-9) << "sample " << at << ": n = " << w.n << ", W+ = " << w.w_plus
                                          << ", exact " << w.exact;
    ++at;
  }
  // Both branches were exercised, with and without ties.
  EXPECT_GT(exact, 40u);
  EXPECT_GT(with_ties_or_zeros, 80u);
  std::printf("  Wilcoxon: %zu samples, %zu exact, %zu with ties or zeros; max |ours - R| = %.3g\n", samples.size(),
              exact, with_ties_or_zeros, worst);
  worst = 0.0;
  for (const auto& [b, c] : counts) {
    worst = std::max(worst, std::fabs(McNemarFromCounts(b, c).p_value - ref[at]));
    EXPECT_NEAR(McNemarFromCounts(b, c).p_value, ref[at], 1e-9) << "McNemar " << b << " / " << c;
    ++at;
  }
  std::printf("  McNemar: %zu count pairs; max |ours - R| = %.3g\n", counts.size(), worst);
  const std::vector<double> holm = HolmAdjust(holm_input);
  for (std::size_t i = 0; i < holm.size(); ++i, ++at) EXPECT_NEAR(holm[i], ref[at], 1e-12) << "Holm " << i;
}

}  // namespace
}  // namespace flctune::apps
