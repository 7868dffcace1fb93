#include "flctune/sim/svg.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace flctune::sim {
namespace {

struct Frame {
  double min_x, max_y, scale;
  double X(double x) const { return (x - min_x) * scale; }
  double Y(double y) const { return (max_y - y) * scale; }
};

std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", v);
  return buf;
}

std::string FusionColour(double x) {
  if (std::isnan(x)) return "#888888";
  x = std::min(1.0, std::max(0.0, x));
  const int r = static_cast<int>(std::lround(220 * (1.0 - x) + 30 * x));
  const int g = static_cast<int>(std::lround(40 * (1.0 - x) + 90 * x));
  const int b = static_cast<int>(std::lround(40 * (1.0 - x) + 220 * x));
  char buf[8];
  std::snprintf(buf, sizeof buf, "#%02x%02x%02x", r, g, b);
  return buf;
}

void Extend(double x, double y, double* lo_x, double* lo_y, double* hi_x, double* hi_y) {
  *lo_x = std::min(*lo_x, x);
  *lo_y = std::min(*lo_y, y);
  *hi_x = std::max(*hi_x, x);
  *hi_y = std::max(*hi_y, y);
}

// The map's frame and size: the scenario's box, or everything drawn when it
// is unset, with a margin.
struct Canvas {
  Frame frame;
  double w, h;  // the map's size in pixels
};

Canvas FitCanvas(const Scenario& s, const std::vector<TraceRow>& trace, double pixels_per_m) {
  double lo_x = std::numeric_limits<double>::infinity(), lo_y = lo_x, hi_x = -lo_x, hi_y = -lo_x;
  if (s.max_corner.x_m > s.min_corner.x_m && s.max_corner.y_m > s.min_corner.y_m) {
    Extend(s.min_corner.x_m, s.min_corner.y_m, &lo_x, &lo_y, &hi_x, &hi_y);
    Extend(s.max_corner.x_m, s.max_corner.y_m, &lo_x, &lo_y, &hi_x, &hi_y);
  }
  Extend(s.start.x_m, s.start.y_m, &lo_x, &lo_y, &hi_x, &hi_y);
  Extend(s.goal.x_m, s.goal.y_m, &lo_x, &lo_y, &hi_x, &hi_y);
  for (const Obstacle& ob : s.obstacles) {
    if (ob.shape == Obstacle::Shape::kSegment) {
      Extend(ob.a.x_m, ob.a.y_m, &lo_x, &lo_y, &hi_x, &hi_y);
      Extend(ob.b.x_m, ob.b.y_m, &lo_x, &lo_y, &hi_x, &hi_y);
    } else {
      Extend(ob.pose.x_m, ob.pose.y_m, &lo_x, &lo_y, &hi_x, &hi_y);
    }
  }
  for (const TraceRow& r : trace) Extend(r.x_m, r.y_m, &lo_x, &lo_y, &hi_x, &hi_y);
  const double margin = 0.5;
  return {Frame{lo_x - margin, hi_y + margin, pixels_per_m}, (hi_x - lo_x + 2 * margin) * pixels_per_m,
          (hi_y - lo_y + 2 * margin) * pixels_per_m};
}

// The document's head, the title and colour key, and the opening of the
// map's group below them.
void WriteHeader(const std::string& title, const Canvas& canvas, std::ostringstream& out) {
  // The title and the colour key sit in a band above the map, in a font
  // size that fits the map's width (down to 8 px; below that the canvas
  // widens). 0.6 em is an upper estimate of a sans-serif glyph's width.
  const double w = canvas.w, h = canvas.h;
  std::vector<std::string> lines;
  if (!title.empty()) lines = {title, "trajectory: blue = tracking, red = avoidance"};
  std::size_t longest = 0;
  for (const std::string& l : lines) longest = std::max(longest, l.size());
  constexpr double kGlyphEm = 0.6, kPad = 8.0;
  const double font = longest == 0 ? 14.0 : std::clamp((w - 2 * kPad) / (kGlyphEm * static_cast<double>(longest)), 8.0, 14.0);
  const double width = std::max(w, kGlyphEm * font * static_cast<double>(longest) + 2 * kPad);
  const double band = lines.empty() ? 0.0 : static_cast<double>(lines.size()) * (font + 4.0) + 6.0;

  out << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << Num(width) << "\" height=\"" << Num(h + band)
      << "\" viewBox=\"0 0 " << Num(width) << " " << Num(h + band) << "\">\n"
      << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  for (std::size_t i = 0; i < lines.size(); ++i) {
    std::string esc;
    for (char ch : lines[i]) {
      if (ch == '<') esc += "&lt;";
      else if (ch == '>') esc += "&gt;";
      else if (ch == '&') esc += "&amp;";
      else esc += ch;
    }
    out << "<text x=\"" << Num(kPad) << "\" y=\"" << Num(4.0 + (font + 4.0) * static_cast<double>(i) + font)
        << "\" font-family=\"sans-serif\" font-size=\"" << Num(font) << "\">" << esc << "</text>\n";
  }
  out << "<g transform=\"translate(0 " << Num(band) << ")\">\n";
}

void WriteObstacles(const std::vector<Obstacle>& obstacles, const Frame& f, std::ostringstream& out) {
  out << "<g id=\"obstacles\" fill=\"#555555\" stroke=\"#333333\" stroke-width=\"1\">\n";
  for (const Obstacle& ob : obstacles) {
    Vec2 c{ob.pose.x_m, ob.pose.y_m};
    if (ob.moving()) c = ob.waypoints.front();
    switch (ob.shape) {
      case Obstacle::Shape::kCircle:
        out << "<circle cx=\"" << Num(f.X(c.x_m)) << "\" cy=\"" << Num(f.Y(c.y_m)) << "\" r=\""
            << Num(ob.radius_m * f.scale) << "\"" << (ob.moving() ? " fill=\"#c08020\"" : "") << "/>\n";
        break;
      case Obstacle::Shape::kBox: {
        const double cs = std::cos(ob.pose.yaw_rad), sn = std::sin(ob.pose.yaw_rad);
        out << "<polygon points=\"";
        const double sx[4] = {-1, 1, 1, -1}, sy[4] = {-1, -1, 1, 1};
        for (int k = 0; k < 4; ++k) {
          const double lx = sx[k] * ob.half_width_m, ly = sy[k] * ob.half_height_m;
          out << Num(f.X(c.x_m + cs * lx - sn * ly)) << "," << Num(f.Y(c.y_m + sn * lx + cs * ly)) << " ";
        }
        out << "\"" << (ob.moving() ? " fill=\"#c08020\"" : "") << "/>\n";
        break;
      }
      case Obstacle::Shape::kSegment:
        out << "<line x1=\"" << Num(f.X(ob.a.x_m)) << "\" y1=\"" << Num(f.Y(ob.a.y_m)) << "\" x2=\""
            << Num(f.X(ob.b.x_m)) << "\" y2=\"" << Num(f.Y(ob.b.y_m)) << "\" stroke-width=\"3\"/>\n";
        break;
    }
    if (ob.moving()) {
      out << "<polyline fill=\"none\" stroke=\"#c08020\" stroke-dasharray=\"4 3\" points=\"";
      for (const Vec2& p : ob.waypoints) out << Num(f.X(p.x_m)) << "," << Num(f.Y(p.y_m)) << " ";
      if (ob.loop) out << Num(f.X(ob.waypoints.front().x_m)) << "," << Num(f.Y(ob.waypoints.front().y_m));
      out << "\"/>\n";
    }
  }
  out << "</g>\n";
}

// Sensor fans: the three sectors of `fans` rows spread over the trace.
void WriteFans(const std::vector<TraceRow>& trace, const SensorDef& sensor, int fans, const Frame& f,
               std::ostringstream& out) {
  if (trace.empty() || fans <= 0) return;
  out << "<g id=\"fans\" stroke=\"none\">\n";
  const double third = sensor.subsector_span_rad / 3.0;
  for (int k = 0; k < fans; ++k) {
    const std::size_t i = trace.size() * static_cast<std::size_t>(k) / static_cast<std::size_t>(fans);
    const TraceRow& r = trace[i];
    const double ox = r.x_m + sensor.mount_x_m * std::cos(r.yaw_rad), oy = r.y_m + sensor.mount_x_m * std::sin(r.yaw_rad);
    const double reading[3] = {r.sector_right_m, r.sector_center_m, r.sector_left_m};
    for (int sec = 0; sec < 3; ++sec) {
      const bool valid = !std::isnan(reading[sec]);
      const double d = valid ? reading[sec] : sensor.max_range_m;
      const double a0 = r.yaw_rad - 0.5 * sensor.subsector_span_rad + sec * third, a1 = a0 + third;
      out << "<path d=\"M " << Num(f.X(ox)) << " " << Num(f.Y(oy)) << " L " << Num(f.X(ox + d * std::cos(a0))) << " "
          << Num(f.Y(oy + d * std::sin(a0))) << " A " << Num(d * f.scale) << " " << Num(d * f.scale)
          << " 0 0 0 " << Num(f.X(ox + d * std::cos(a1))) << " " << Num(f.Y(oy + d * std::sin(a1)))
          << " Z\" fill=\"" << (valid ? "#2a9d8f" : "#bbbbbb") << "\" fill-opacity=\"" << (valid ? "0.35" : "0.15")
          << "\"/>\n";
    }
  }
  out << "</g>\n";
}

// Pipeline overlays: memory, paths, carrots.
void WritePipelineOverlays(const std::vector<TraceRow>& trace, const SvgOptions& o, const Frame& f,
                           std::ostringstream& out) {
  const auto polyline = [&](const std::vector<Vec2>& pts, const char* id, const char* style) {
    if (pts.size() < 2) return;
    out << "<polyline id=\"" << id << "\" fill=\"none\" " << style << " points=\"";
    for (const Vec2& p : pts) out << Num(f.X(p.x_m)) << "," << Num(f.Y(p.y_m)) << " ";
    out << "\"/>\n";
  };
  polyline(o.first_path, "first_path", "stroke=\"#888888\" stroke-width=\"2\" stroke-dasharray=\"6 4\"");
  polyline(o.path, "path", "stroke=\"#2ca02c\" stroke-width=\"2\"");
  if (!o.memory_points.empty()) {
    out << "<g id=\"memory\" fill=\"#7b2cbf\" stroke=\"none\">\n";
    for (const Vec2& p : o.memory_points) {
      out << "<circle cx=\"" << Num(f.X(p.x_m)) << "\" cy=\"" << Num(f.Y(p.y_m)) << "\" r=\"2\"/>\n";
    }
    out << "</g>\n";
  }
  bool carrot_group = false;
  for (std::size_t i = 0; i < trace.size(); i += 15) {
    if (!std::isfinite(trace[i].carrot_x_m)) continue;
    if (!carrot_group) out << "<g id=\"carrots\" fill=\"#ff7f0e\" stroke=\"none\">\n";
    carrot_group = true;
    out << "<circle cx=\"" << Num(f.X(trace[i].carrot_x_m)) << "\" cy=\"" << Num(f.Y(trace[i].carrot_y_m))
        << "\" r=\"3\"/>\n";
  }
  if (carrot_group) out << "</g>\n";
}

// Trajectory, one segment per control step coloured by fusion, and the
// robot's outline at the end.
void WriteTrajectory(const std::vector<TraceRow>& trace, const RobotDef& robot, const Frame& f,
                     std::ostringstream& out) {
  if (trace.size() < 2) return;
  out << "<g id=\"trajectory\" stroke-width=\"3\" stroke-linecap=\"round\">\n";
  for (std::size_t i = 1; i < trace.size(); ++i) {
    out << "<line x1=\"" << Num(f.X(trace[i - 1].x_m)) << "\" y1=\"" << Num(f.Y(trace[i - 1].y_m)) << "\" x2=\""
        << Num(f.X(trace[i].x_m)) << "\" y2=\"" << Num(f.Y(trace[i].y_m)) << "\" stroke=\""
        << FusionColour(trace[i - 1].fusion) << "\"/>\n";
  }
  const TraceRow& last = trace.back();
  out << "<circle cx=\"" << Num(f.X(last.x_m)) << "\" cy=\"" << Num(f.Y(last.y_m)) << "\" r=\""
      << Num(robot.radius_m * f.scale) << "\" fill=\"none\" stroke=\"black\" stroke-dasharray=\"3 2\"/>\n";
  out << "</g>\n";
}

// Start (robot disc + heading) and goal (tolerance circle).
void WriteStartAndGoal(const Scenario& s, const RobotDef& robot, const Frame& f, std::ostringstream& out) {
  out << "<circle id=\"start\" cx=\"" << Num(f.X(s.start.x_m)) << "\" cy=\"" << Num(f.Y(s.start.y_m)) << "\" r=\""
      << Num(robot.radius_m * f.scale) << "\" fill=\"#2a6fdb\" fill-opacity=\"0.4\" stroke=\"#2a6fdb\"/>\n";
  out << "<line x1=\"" << Num(f.X(s.start.x_m)) << "\" y1=\"" << Num(f.Y(s.start.y_m)) << "\" x2=\""
      << Num(f.X(s.start.x_m + 2 * robot.radius_m * std::cos(s.start.yaw_rad))) << "\" y2=\""
      << Num(f.Y(s.start.y_m + 2 * robot.radius_m * std::sin(s.start.yaw_rad))) << "\" stroke=\"#2a6fdb\" stroke-width=\"2\"/>\n";
  out << "<circle id=\"goal\" cx=\"" << Num(f.X(s.goal.x_m)) << "\" cy=\"" << Num(f.Y(s.goal.y_m)) << "\" r=\""
      << Num(s.goal_tolerance_m * f.scale) << "\" fill=\"#2ca02c\" fill-opacity=\"0.4\" stroke=\"#2ca02c\"/>\n";
}

}  // namespace

std::string RenderSvg(const Scenario& s, const std::vector<TraceRow>& trace, const RobotDef& robot,
                      const SensorDef& sensor, const SvgOptions& o) {
  if (!(o.pixels_per_m > 0.0 && o.pixels_per_m <= 1000.0)) throw std::invalid_argument("SvgOptions::pixels_per_m must be in (0, 1000]");
  if (o.fans < 0 || o.fans > 100) throw std::invalid_argument("SvgOptions::fans must be in [0, 100]");
  const Canvas canvas = FitCanvas(s, trace, o.pixels_per_m);
  const Frame& f = canvas.frame;
  std::ostringstream out;
  WriteHeader(o.title.empty() ? s.name : o.title, canvas, out);
  WriteObstacles(s.obstacles, f, out);
  WriteFans(trace, sensor, o.fans, f, out);
  WritePipelineOverlays(trace, o, f, out);
  WriteTrajectory(trace, robot, f, out);
  WriteStartAndGoal(s, robot, f, out);
  out << "</g>\n";
  out << "</svg>\n";
  return out.str();
}

}  // namespace flctune::sim
