// SVG rendering: every obstacle, start, goal, one trajectory segment per step.
#include "flctune/sim/svg.hpp"

#include <gtest/gtest.h>

#include <regex>

#include <cmath>

namespace flctune::sim {
namespace {

std::size_t Count(const std::string& s, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++n;
  return n;
}

TEST(Svg, DrawsScenarioAndTrajectory) {
  Scenario s;
  s.name = "a<b";
  s.start = {0.0, 0.0, 0.0};
  s.goal = {3.0, 0.0};
  Obstacle c;
  c.shape = Obstacle::Shape::kCircle;
  c.pose = {1.5, 1.0, 0.0};
  Obstacle b;
  b.shape = Obstacle::Shape::kBox;
  b.pose = {1.5, -1.0, 0.3};
  Obstacle w;
  w.shape = Obstacle::Shape::kSegment;
  w.a = {-1, 2};
  w.b = {4, 2};
  s.obstacles = {c, b, w};
  std::vector<TraceRow> trace(5);
  for (int i = 0; i < 5; ++i) {
    trace[static_cast<std::size_t>(i)].x_m = 0.5 * i;
    trace[static_cast<std::size_t>(i)].fusion = i < 2 ? 1.0 : 0.0;
    trace[static_cast<std::size_t>(i)].sector_center_m = i == 0 ? std::nan("") : 1.0;
  }
  SvgOptions o;
  o.fans = 2;
  const std::string svg = RenderSvg(s, trace, RobotDef{}, SensorDef{}, o);
  EXPECT_EQ(svg.rfind("<?xml", 0), 0u);
  EXPECT_NE(svg.find("</svg>"), std::string::npos);
  EXPECT_EQ(Count(svg, "<polygon"), 1u);               // the box
  EXPECT_EQ(Count(svg, "stroke=\"#1e5adc\""), 2u);     // 2 tracking segments (x = 1)
  EXPECT_EQ(Count(svg, "stroke=\"#dc2828\""), 2u);     // 2 avoidance segments (x = 0)
  EXPECT_EQ(Count(svg, "<path"), 6u);                  // 2 fans x 3 sectors
  EXPECT_NE(svg.find("id=\"start\""), std::string::npos);
  EXPECT_NE(svg.find("id=\"goal\""), std::string::npos);
  EXPECT_NE(svg.find("a&lt;b"), std::string::npos);     // title escaped
  o.fans = -1;
  EXPECT_THROW(RenderSvg(s, trace, RobotDef{}, SensorDef{}, o), std::invalid_argument);
}

TEST(Svg, TitleFitsTheImage) {
  // A 2 m wide scene at 60 px/m (120 px + margins) with a long title: the
  // title's font shrinks, or the canvas widens, so the text never passes the edge.
  Scenario s;
  s.name = "a-rather-long-scenario-name-that-used-to-be-clipped: collision after 12.3 s";
  s.min_corner = {0, 0};
  s.max_corner = {2, 2};
  s.goal = {1.5, 1.5};
  const std::string svg = RenderSvg(s, {}, RobotDef{}, SensorDef{}, SvgOptions{});
  std::smatch w, text;
  ASSERT_TRUE(std::regex_search(svg, w, std::regex("<svg [^>]*width=\"([0-9.]+)\"")));
  const double width = std::stod(w[1]);
  int lines = 0;
  const std::regex re("<text x=\"([0-9.]+)\" y=\"[0-9.]+\" font-family=\"sans-serif\" font-size=\"([0-9.]+)\">([^<]*)</text>");
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), re); it != std::sregex_iterator(); ++it) {
    const double x = std::stod((*it)[1]), font = std::stod((*it)[2]);
    const double estimate = 0.6 * font * static_cast<double>((*it)[3].length());  // 0.6 em: wide sans-serif glyphs
    EXPECT_LE(x + estimate, width) << (*it)[3];
    EXPECT_GE(font, 8.0);
    ++lines;
  }
  EXPECT_EQ(lines, 2);  // the title and the colour key
}

}  // namespace
}  // namespace flctune::sim
