// Plot helpers of report.cpp: ticks at round 1-2-5 values, legends outside
// the data box.
#include "flctune/apps/report.hpp"

#include <gtest/gtest.h>

#include <regex>
#include <string>
#include <vector>

namespace flctune::apps {
namespace {

TEST(NiceTicks, RoundOneTwoFiveSteps) {
  // The axis: 0.263, 0.525 ... became 0.3, 0.4, 0.5.
  EXPECT_EQ(NiceTicks(0.25, 0.55, 5), (std::vector<double>{0.3, 0.4, 0.5}));
  EXPECT_EQ(NiceTicks(0, 1.05, 5), (std::vector<double>{0, 0.5, 1}));
  EXPECT_EQ(NiceTicks(0, 1.05, 6), (std::vector<double>{0, 0.2, 0.4, 0.6, 0.8, 1}));  // the membership plots
  EXPECT_EQ(NiceTicks(0, 40, 5), (std::vector<double>{0, 10, 20, 30, 40}));
  EXPECT_EQ(NiceTicks(-3.2, 3.2, 5), (std::vector<double>{-2, 0, 2}));
  EXPECT_EQ(NiceTicks(2.1, 2.9, 5), (std::vector<double>{2.2, 2.4, 2.6, 2.8}));
  EXPECT_EQ(NiceTicks(1.2e-3, 9e-3, 4), (std::vector<double>{2e-3, 4e-3, 6e-3, 8e-3}));
  EXPECT_TRUE(NiceTicks(1, 1, 5).empty());
  EXPECT_EQ(TickLabel(0.6, 0.2), "0.6");
  EXPECT_EQ(TickLabel(30, 10), "30");
  EXPECT_EQ(TickLabel(0.05, 0.05), "0.05");
}

TEST(ReportPlots, LegendSitsRightOfTheDataBox) {
  std::vector<LogRow> rows;
  for (int g = 1; g <= 10; ++g) {
    LogRow r;
    r.generation = g;
    r.best = 1.0 / g;
    r.mean = 2.0 / g;
    r.validation = 1.5 / g;
    rows.push_back(r);
  }
  const std::string svg = ConvergenceSvg(rows);
  // The data box is the first <rect> after the background; every legend
  // line starts right of its right edge.
  const std::smatch box = [&] {
    std::smatch m;
    std::regex_search(svg, m, std::regex("<rect x=\"([0-9.]+)\" y=\"[0-9.]+\" width=\"([0-9.]+)\""));
    return m;
  }();
  ASSERT_EQ(box.size(), 3u);
  const double right = std::stod(box[1]) + std::stod(box[2]);
  int legend_lines = 0;
  const std::regex line("<line x1=\"([0-9.]+)\" y1=\"[0-9.]+\" x2=\"[0-9.]+\" y2=\"[0-9.]+\" stroke=\"#[0-9a-f]+\"( stroke-dasharray=\"4 3\")? stroke-width=\"2\"");
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), line); it != std::sregex_iterator(); ++it) {
    EXPECT_GT(std::stod((*it)[1]), right);
    ++legend_lines;
  }
  EXPECT_EQ(legend_lines, 3);
  // Tick labels are round: no "0.263"-like three-digit labels.
  EXPECT_EQ(svg.find(">0.263<"), std::string::npos);
}

}  // namespace
}  // namespace flctune::apps
