#include "flctune/apps/report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "flctune/core/membership.hpp"

namespace flctune::apps {

namespace {

std::string N(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", v);
  return buf;
}
std::string G(double v) {
  if (std::isnan(v)) return "nan";
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}
std::string Escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '<') out += "&lt;";
    else if (c == '>') out += "&gt;";
    else if (c == '&') out += "&amp;";
    else if (c == '"') out += "&quot;";
    else out += c;
  }
  return out;
}

const char* kPalette[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#17becf"};

// A plot frame: data box [x0, x1] x [y0, y1] mapped into a W x H canvas with margins.
struct Frame {
  double w = 640, h = 360, left = 60, right = 20, top = 30, bottom = 45;
  double x0 = 0, x1 = 1, y0 = 0, y1 = 1;
  double X(double x) const { return left + (x - x0) / (x1 - x0) * (w - left - right); }
  double Y(double y) const { return h - bottom - (y - y0) / (y1 - y0) * (h - top - bottom); }
};

std::string Header(double w, double h) {
  return "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + N(w) + "\" height=\"" + N(h) + "\" viewBox=\"0 0 " + N(w) +
         " " + N(h) + "\" font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
}

}  // namespace

std::vector<double> NiceTicks(double lo, double hi, int target) {
  std::vector<double> ticks;
  if (!(hi > lo) || !std::isfinite(lo) || !std::isfinite(hi) || target < 1) return ticks;
  const double raw = (hi - lo) / target;
  int e = static_cast<int>(std::floor(std::log10(raw)));
  double m = 10.0;
  for (double c : {1.0, 2.0, 5.0}) {
    if (c * std::pow(10.0, e) >= raw) {
      m = c;
      break;
    }
  }
  if (m == 10.0) m = 1.0, ++e;
  // A tick is (k m) x 10^e, divided rather than multiplied for e < 0 so that
  // 3 x 0.1 prints as 0.3, not 0.30000000000000004.
  const double scale = std::pow(10.0, std::abs(e));
  auto value = [&](double k) { return e < 0 ? k * m / scale : k * m * scale; };
  const double step = value(1.0);
  for (double k = std::ceil(lo / step - 1e-9); value(k) <= hi + 1e-9 * step; k += 1.0) ticks.push_back(value(k) + 0.0);
  return ticks;
}

std::string TickLabel(double v, double step) {
  const int decimals = step >= 1.0 ? 0 : static_cast<int>(std::ceil(-std::log10(step) - 1e-9));
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

namespace {

std::string Axes(const Frame& f, const std::string& title, const std::string& xlabel, const std::string& ylabel) {
  std::ostringstream o;
  o << "<text x=\"" << N(f.w / 2) << "\" y=\"18\" text-anchor=\"middle\" font-size=\"14\">" << Escape(title) << "</text>\n";
  o << "<rect x=\"" << N(f.left) << "\" y=\"" << N(f.top) << "\" width=\"" << N(f.w - f.left - f.right) << "\" height=\""
    << N(f.h - f.top - f.bottom) << "\" fill=\"none\" stroke=\"#444\"/>\n";
  const std::vector<double> xt = NiceTicks(f.x0, f.x1, 6), yt = NiceTicks(f.y0, f.y1, 6);
  for (double xv : xt) {
    const double step = xt.size() > 1 ? xt[1] - xt[0] : 1.0;
    o << "<text x=\"" << N(f.X(xv)) << "\" y=\"" << N(f.h - f.bottom + 15) << "\" text-anchor=\"middle\">"
      << TickLabel(xv, step) << "</text>\n";
  }
  for (double yv : yt) {
    const double step = yt.size() > 1 ? yt[1] - yt[0] : 1.0;
    o << "<text x=\"" << N(f.left - 5) << "\" y=\"" << N(f.Y(yv) + 4) << "\" text-anchor=\"end\">" << TickLabel(yv, step)
      << "</text>\n";
    o << "<line x1=\"" << N(f.left) << "\" y1=\"" << N(f.Y(yv)) << "\" x2=\"" << N(f.w - f.right) << "\" y2=\"" << N(f.Y(yv))
      << "\" stroke=\"#ddd\"/>\n";
  }
  o << "<text x=\"" << N(f.w / 2) << "\" y=\"" << N(f.h - 8) << "\" text-anchor=\"middle\">" << Escape(xlabel) << "</text>\n";
  o << "<text x=\"14\" y=\"" << N(f.h / 2) << "\" text-anchor=\"middle\" transform=\"rotate(-90 14 " << N(f.h / 2) << ")\">"
    << Escape(ylabel) << "</text>\n";
  return o.str();
}

std::string Polyline(const Frame& f, const std::vector<std::pair<double, double>>& pts, const std::string& color,
                     const std::string& extra = "") {
  std::ostringstream o;
  o << "<polyline fill=\"none\" stroke=\"" << color << "\" stroke-width=\"1.8\" " << extra << " points=\"";
  for (const auto& [x, y] : pts) o << N(f.X(x)) << "," << N(f.Y(y)) << " ";
  o << "\"/>\n";
  return o.str();
}

// The legend sits right of the plot box (in the frame's right margin), so it
// never covers the data.
std::string Legend(const Frame& f, const std::vector<std::pair<std::string, std::string>>& items) {
  std::ostringstream o;
  double y = f.top + 14;
  const double lx = f.w - f.right + 10;
  for (const auto& [label, style] : items) {
    o << "<line x1=\"" << N(lx) << "\" y1=\"" << N(y - 4) << "\" x2=\"" << N(lx + 20) << "\" y2=\"" << N(y - 4) << "\" "
      << style << " stroke-width=\"2\"/>\n";
    o << "<text x=\"" << N(lx + 25) << "\" y=\"" << N(y) << "\">" << Escape(label) << "</text>\n";
    y += 16;
  }
  return o.str();
}

}  // namespace

std::string LogCsvRow(const LogRow& r) {
  std::ostringstream o;
  o << r.generation << "," << r.evaluations << "," << G(r.best) << "," << G(r.mean) << "," << G(r.std) << ","
    << G(r.validation) << "," << G(r.elapsed_s) << "\n";
  return o.str();
}

std::string LogCsv(const std::vector<LogRow>& rows) {
  std::string text = kLogCsvHeader;
  for (const LogRow& r : rows) text += LogCsvRow(r);
  return text;
}

std::string GeneralisationCsv(const std::vector<LogRow>& rows, const std::vector<double>& test_cost) {
  if (test_cost.size() != rows.size()) throw std::invalid_argument("GeneralisationCsv: one test cost per row");
  std::ostringstream o;
  o << "generation,best,validation,test_cost\n";
  for (std::size_t k = 0; k < rows.size(); ++k) {
    o << rows[k].generation << "," << G(rows[k].best) << "," << G(rows[k].validation) << "," << G(test_cost[k]) << "\n";
  }
  return o.str();
}

std::string ConvergenceSvg(const std::vector<LogRow>& rows, const std::vector<double>& test_cost) {
  if (!test_cost.empty() && test_cost.size() != rows.size()) {
    throw std::invalid_argument("ConvergenceSvg: one test cost per row");
  }
  Frame f;
  f.w = 820;
  f.right = 200;  // the legend
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const LogRow& r = rows[k];
    const double t = test_cost.empty() ? std::numeric_limits<double>::quiet_NaN() : test_cost[k];
    for (double v : {r.best, r.mean, r.validation, t}) {
      if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
    }
  }
  if (!std::isfinite(lo)) lo = 0, hi = 1;
  if (hi <= lo) hi = lo + 1;
  f.x0 = 0;
  f.x1 = rows.empty() ? 1 : std::max(1, rows.back().generation);
  f.y0 = lo - 0.05 * (hi - lo);
  f.y1 = hi + 0.05 * (hi - lo);
  std::vector<std::pair<double, double>> best, mean, val, test;
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const LogRow& r = rows[k];
    if (std::isfinite(r.best)) best.emplace_back(r.generation, r.best);
    if (std::isfinite(r.mean)) mean.emplace_back(r.generation, r.mean);
    if (std::isfinite(r.validation)) val.emplace_back(r.generation, r.validation);
    if (!test_cost.empty() && std::isfinite(test_cost[k])) test.emplace_back(r.generation, test_cost[k]);
  }
  std::string s = Header(f.w, f.h) + Axes(f, "Convergence", "generation", "cost");
  s += Polyline(f, mean, "#999", "stroke-dasharray=\"4 3\"");
  s += Polyline(f, best, kPalette[0]);
  s += Polyline(f, val, kPalette[1]);
  std::vector<std::pair<std::string, std::string>> legend = {
      {"training best so far", "stroke=\"#1f77b4\""},
      {"population mean", "stroke=\"#999\" stroke-dasharray=\"4 3\""},
      {"validation of incumbent", "stroke=\"#d62728\""}};
  if (!test.empty()) {
    s += Polyline(f, test, kPalette[2]);
    legend.emplace_back("test of incumbent (at the end)", std::string("stroke=\"") + kPalette[2] + "\"");
  }
  s += Legend(f, legend);
  return s + "</svg>\n";
}

std::string MembershipSvg(const core::Engine& before, const core::Engine& after, const std::string& variable) {
  const int ib = before.FindInput(variable), ia = after.FindInput(variable);
  if (ib < 0 || ia < 0) throw std::invalid_argument("MembershipSvg: no input variable '" + variable + "'");
  const core::InputVariable& vb = before.inputs[static_cast<std::size_t>(ib)];
  const core::InputVariable& va = after.inputs[static_cast<std::size_t>(ia)];
  Frame f;
  f.h = 260;
  f.w = 760;
  f.right = 140;  // the legend
  f.x0 = vb.minimum;
  f.x1 = vb.maximum > vb.minimum ? vb.maximum : vb.minimum + 1;
  f.y0 = 0;
  f.y1 = 1.05;
  std::string s = Header(f.w, f.h) + Axes(f, variable + ": before (dashed) and after (solid) tuning", variable, "membership");
  std::vector<std::pair<std::string, std::string>> legend;
  auto draw = [&](const core::InputVariable& v, bool dashed) {
    for (std::size_t t = 0; t < v.terms.size(); ++t) {
      const core::Term& term = v.terms[t];
      std::vector<std::pair<double, double>> pts;
      const int n = 400;
      for (int i = 0; i <= n; ++i) {
        const double x = f.x0 + (f.x1 - f.x0) * i / n;
        double m = core::Membership(term.kind, term.parameters.data(), static_cast<int>(term.parameters.size()),
                                    term.height, x);
        if (!std::isfinite(m)) m = 0;
        pts.emplace_back(x, m);
      }
      const std::string color = kPalette[t % 8];
      s += Polyline(f, pts, color, dashed ? "stroke-dasharray=\"5 4\" stroke-opacity=\"0.7\"" : "");
      if (!dashed) legend.emplace_back(term.name, "stroke=\"" + color + "\"");
    }
  };
  draw(vb, true);
  draw(va, false);
  s += Legend(f, legend);
  return s + "</svg>\n";
}

std::string ConstantsSvg(const core::Engine& before, const core::Engine& after, const std::vector<std::string>& outputs) {
  struct Bar {
    std::string label;
    double b, a;
  };
  std::vector<Bar> bars;
  double lo = 0, hi = 0;
  for (const std::string& name : outputs) {
    const int ob = before.FindOutput(name), oa = after.FindOutput(name);
    if (ob < 0 || oa < 0) continue;
    const auto& tb = before.outputs[static_cast<std::size_t>(ob)].terms;
    const auto& ta = after.outputs[static_cast<std::size_t>(oa)].terms;
    for (std::size_t t = 0; t < tb.size() && t < ta.size(); ++t) {
      if (tb[t].kind != core::TermKind::kConstant || tb[t].parameters.empty() || ta[t].parameters.empty()) continue;
      bars.push_back({name + ":" + tb[t].name, tb[t].parameters[0], ta[t].parameters[0]});
      lo = std::min({lo, tb[t].parameters[0], ta[t].parameters[0]});
      hi = std::max({hi, tb[t].parameters[0], ta[t].parameters[0]});
    }
  }
  Frame f;
  f.h = 60 + 18.0 * static_cast<double>(bars.size());
  f.left = 180;
  f.x0 = lo - 0.05 * (hi - lo + 1e-9);
  f.x1 = hi + 0.05 * (hi - lo + 1e-9);
  if (f.x1 <= f.x0) f.x1 = f.x0 + 1;
  std::ostringstream o;
  o << Header(f.w, f.h) << "<text x=\"" << N(f.w / 2) << "\" y=\"18\" text-anchor=\"middle\" font-size=\"14\">"
    << "Consequent constants: before (grey) and after (blue)</text>\n";
  double y = 35;
  for (const Bar& b : bars) {
    o << "<text x=\"" << N(f.left - 5) << "\" y=\"" << N(y + 11) << "\" text-anchor=\"end\">" << Escape(b.label) << "</text>\n";
    auto rect = [&](double v, double dy, const char* color) {
      const double x0 = f.X(std::min(0.0, v)), x1 = f.X(std::max(0.0, v));
      o << "<rect x=\"" << N(x0) << "\" y=\"" << N(y + dy) << "\" width=\"" << N(std::max(1.0, x1 - x0))
        << "\" height=\"7\" fill=\"" << color << "\"/>\n";
    };
    rect(b.b, 1, "#bbb");
    rect(b.a, 8, "#1f77b4");
    y += 18;
  }
  o << "<line x1=\"" << N(f.X(0)) << "\" y1=\"30\" x2=\"" << N(f.X(0)) << "\" y2=\"" << N(y) << "\" stroke=\"#444\"/>\n";
  return o.str() + "</svg>\n";
}

std::string TrajectorySvg(const sim::Scenario& sc, const std::vector<TrajectoryTrace>& traces) {
  const double wx = std::max(1e-3, sc.max_corner.x_m - sc.min_corner.x_m);
  const double wy = std::max(1e-3, sc.max_corner.y_m - sc.min_corner.y_m);
  const double scale = 480.0 / std::max(wx, wy);
  const double W = wx * scale + 20, H = wy * scale + 60;
  auto X = [&](double x) { return 10 + (x - sc.min_corner.x_m) * scale; };
  auto Y = [&](double y) { return 40 + (sc.max_corner.y_m - y) * scale; };
  std::ostringstream o;
  o << Header(W, H);
  o << "<text x=\"" << N(W / 2) << "\" y=\"16\" text-anchor=\"middle\" font-size=\"13\">" << Escape(sc.name) << "</text>\n";
  for (const sim::Obstacle& ob : sc.obstacles) {
    const char* fill = ob.moving() ? "#f4a582" : "#888";
    if (ob.shape == sim::Obstacle::Shape::kCircle) {
      o << "<circle cx=\"" << N(X(ob.pose.x_m)) << "\" cy=\"" << N(Y(ob.pose.y_m)) << "\" r=\"" << N(ob.radius_m * scale)
        << "\" fill=\"" << fill << "\"/>\n";
    } else if (ob.shape == sim::Obstacle::Shape::kBox) {
      const double c = std::cos(ob.pose.yaw_rad), s = std::sin(ob.pose.yaw_rad);
      o << "<polygon fill=\"" << fill << "\" points=\"";
      for (const auto& [u, v] : {std::pair<double, double>{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}) {
        const double lx = u * ob.half_width_m, ly = v * ob.half_height_m;
        o << N(X(ob.pose.x_m + c * lx - s * ly)) << "," << N(Y(ob.pose.y_m + s * lx + c * ly)) << " ";
      }
      o << "\"/>\n";
    } else {
      o << "<line x1=\"" << N(X(ob.a.x_m)) << "\" y1=\"" << N(Y(ob.a.y_m)) << "\" x2=\"" << N(X(ob.b.x_m)) << "\" y2=\""
        << N(Y(ob.b.y_m)) << "\" stroke=\"#555\" stroke-width=\"2\"/>\n";
    }
    if (ob.moving()) {
      o << "<polyline fill=\"none\" stroke=\"#f4a582\" stroke-dasharray=\"3 3\" points=\"";
      for (const sim::Vec2& p : ob.waypoints) o << N(X(p.x_m)) << "," << N(Y(p.y_m)) << " ";
      o << "\"/>\n";
    }
  }
  o << "<circle cx=\"" << N(X(sc.start.x_m)) << "\" cy=\"" << N(Y(sc.start.y_m)) << "\" r=\"5\" fill=\"#2ca02c\"/>\n";
  o << "<circle cx=\"" << N(X(sc.goal.x_m)) << "\" cy=\"" << N(Y(sc.goal.y_m)) << "\" r=\""
    << N(std::max(3.0, sc.goal_tolerance_m * scale)) << "\" fill=\"none\" stroke=\"#2ca02c\" stroke-width=\"2\"/>\n";
  double lx = 10;
  for (const TrajectoryTrace& t : traces) {
    o << "<polyline fill=\"none\" stroke=\"" << t.color << "\" stroke-width=\"2\" points=\"";
    for (const sim::TraceRow& r : t.rows) o << N(X(r.x_m)) << "," << N(Y(r.y_m)) << " ";
    o << "\"/>\n";
    if (!t.rows.empty() && t.result.outcome == sim::Outcome::kCollision) {
      o << "<text x=\"" << N(X(t.result.final_pose.x_m)) << "\" y=\"" << N(Y(t.result.final_pose.y_m) + 4)
        << "\" text-anchor=\"middle\" fill=\"" << t.color << "\" font-size=\"14\">x</text>\n";
    }
    char buf[128];
    std::snprintf(buf, sizeof buf, "%s: %s, %.1f s", t.label.c_str(), sim::ToString(t.result.outcome), t.result.time_s);
    o << "<text x=\"" << N(lx) << "\" y=\"32\" fill=\"" << t.color << "\">" << Escape(buf) << "</text>\n";
    lx += (W - 20) / static_cast<double>(traces.size());
  }
  return o.str() + "</svg>\n";
}

std::string FrontSvg(const std::vector<std::vector<double>>& members, const std::vector<double>& handmade,
                     const std::string& x_label, const std::string& y_label) {
  Frame f;
  f.w = 700;
  f.right = 160;  // the legend
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  auto extend = [&](const std::vector<double>& p) {
    if (p.size() < 2 || !std::isfinite(p[0]) || !std::isfinite(p[1])) return;
    x0 = std::min(x0, p[0]), x1 = std::max(x1, p[0]), y0 = std::min(y0, p[1]), y1 = std::max(y1, p[1]);
  };
  for (const auto& m : members) extend(m);
  extend(handmade);
  if (!std::isfinite(x0)) x0 = 0, x1 = 1, y0 = 0, y1 = 1;
  const double dx = x1 > x0 ? x1 - x0 : 1.0, dy = y1 > y0 ? y1 - y0 : 1.0;
  f.x0 = x0 - 0.08 * dx, f.x1 = x1 + 0.08 * dx, f.y0 = y0 - 0.08 * dy, f.y1 = y1 + 0.08 * dy;
  std::ostringstream o;
  o << Header(f.w, f.h) << Axes(f, "Front on the test set (hand-made marked)", x_label, y_label);
  for (std::size_t k = 0; k < members.size(); ++k) {
    const auto& m = members[k];
    if (m.size() < 2 || !std::isfinite(m[0]) || !std::isfinite(m[1])) continue;
    o << "<circle cx=\"" << N(f.X(m[0])) << "\" cy=\"" << N(f.Y(m[1])) << "\" r=\"4\" fill=\"" << kPalette[0]
      << "\"/>\n<text x=\"" << N(f.X(m[0]) + 6) << "\" y=\"" << N(f.Y(m[1]) - 4) << "\" font-size=\"10\">" << k
      << "</text>\n";
  }
  if (handmade.size() >= 2 && std::isfinite(handmade[0]) && std::isfinite(handmade[1])) {
    const double hx = f.X(handmade[0]), hy = f.Y(handmade[1]);
    o << "<path d=\"M" << N(hx - 6) << " " << N(hy - 6) << " L" << N(hx + 6) << " " << N(hy + 6) << " M" << N(hx - 6)
      << " " << N(hy + 6) << " L" << N(hx + 6) << " " << N(hy - 6) << "\" stroke=\"" << kPalette[1]
      << "\" stroke-width=\"2.5\"/>\n";
  }
  o << Legend(f, {{"front member k", "stroke=\"#1f77b4\""}, {"hand-made", "stroke=\"#d62728\""}});
  return o.str() + "</svg>\n";
}

}  // namespace flctune::apps
