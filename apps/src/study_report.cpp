// The study's statistics and its report: study.md, study.json, SVG plots.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <numeric>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "flctune/apps/report.hpp"
#include "flctune/apps/statistics.hpp"
#include "flctune/sim/episode.hpp"
#include "study_internal.hpp"
#include "number_text.hpp"

namespace flctune::apps::study_internal {

namespace {

using number_text::Fmt;
std::string Pct(double v) { return Fmt("%.1f", 100.0 * v); }
std::string PctInterval(const Interval& i) { return Pct(i.estimate) + " [" + Pct(i.lower) + ", " + Pct(i.upper) + "]"; }
std::string P(double p) { return p < 1e-4 ? Fmt("%.1e", p) : Fmt("%.4f", p); }
nlohmann::json J(double v) {
  if (!std::isfinite(v)) return nullptr;
  return v;
}
nlohmann::json J(const Interval& i) { return {{"estimate", J(i.estimate)}, {"lower", J(i.lower)}, {"upper", J(i.upper)}}; }

bool Success(int outcome) { return outcome == static_cast<int>(sim::Outcome::kSuccess); }

struct RowStats {
  Interval success, collision, timeout;
  double median_time_s = 0.0;  // successful episodes
};

RowStats Stats(const EpisodeRow& r) {
  long s = 0, c = 0, t = 0;
  std::vector<double> times;
  for (std::size_t i = 0; i < r.outcome.size(); ++i) {
    const int o = r.outcome[i];
    s += Success(o);
    c += o == static_cast<int>(sim::Outcome::kCollision);
    t += o == static_cast<int>(sim::Outcome::kTimeout);
    if (Success(o)) times.push_back(r.time_s[i]);
  }
  const long n = static_cast<long>(r.outcome.size());
  RowStats st;
  st.success = WilsonInterval(s, n);
  st.collision = WilsonInterval(c, n);
  st.timeout = WilsonInterval(t, n);
  st.median_time_s = Median(times);
  return st;
}

struct StudyTest {
  std::string family, tuned, comparator, campaign;
  std::uint64_t seed = 0;
  bool comparator_is_template = false;
  McNemarResult success;     // comparator (first) vs tuned (second)
  WilcoxonResult cost;       // comparator costs - tuned costs
  double success_difference = 0.0;  // tuned - comparator
  double success_p_adjusted = 1.0, cost_p_adjusted = 1.0;
  double discordance = 0.0;
  double power = 0.0;  // to detect the study's difference at the planning alpha, at this discordance
  std::string verdict;  // "better", "worse", "no significant difference"
};

int CampaignIndex(const StudyConfig& s, const std::string& label) {
  for (std::size_t k = 0; k < s.campaigns.size(); ++k) {
    if (s.campaigns[k].label == label) return static_cast<int>(k);
  }
  return 0;
}

std::vector<StudyTest> Tests(const StudyConfig& s, const std::vector<PowerPlan>& plans,
                             const std::vector<FamilyData>& families) {
  std::vector<StudyTest> tests;
  for (std::size_t fi = 0; fi < families.size(); ++fi) {
    const FamilyData& f = families[fi];
    std::map<std::string, const EpisodeRow*> by_label;
    for (const EpisodeRow& r : f.rows) by_label[r.label] = &r;
    for (const EpisodeRow& t : f.rows) {
      if (t.kind != "tuned") continue;
      std::vector<const EpisodeRow*> comparators{by_label.at(t.template_label)};
      for (const EpisodeRow& r : f.rows) {
        if (r.kind == "reference") comparators.push_back(&r);
      }
      const std::size_t w = static_cast<std::size_t>(CampaignIndex(s, t.campaign));
      for (const EpisodeRow* c : comparators) {
        StudyTest x;
        x.family = f.name;
        x.tuned = t.label;
        x.comparator = c->label;
        x.campaign = t.campaign;
        x.seed = t.seed;
        x.comparator_is_template = c->kind == "template";
        std::vector<bool> a, b;
        for (int o : c->outcome) a.push_back(Success(o));
        for (int o : t.outcome) b.push_back(Success(o));
        x.success = McNemar(a, b);
        x.cost = WilcoxonSignedRank(c->costs[w], t.costs[w]);
        const double n = static_cast<double>(t.outcome.size());
        x.success_difference = n > 0 ? static_cast<double>(x.success.only_second - x.success.only_first) / n : 0.0;
        x.discordance = n > 0 ? static_cast<double>(x.success.only_first + x.success.only_second) / n : 0.0;
        x.power = McNemarPower(static_cast<long>(t.outcome.size()), x.discordance, s.difference, plans[fi].planning_alpha);
        tests.push_back(x);
      }
    }
  }
  std::vector<double> raw;
  for (const StudyTest& t : tests) {
    raw.push_back(t.success.p_value);
    raw.push_back(t.cost.p_value);
  }
  const std::vector<double> adjusted = HolmAdjust(raw);
  for (std::size_t k = 0; k < tests.size(); ++k) {
    StudyTest& t = tests[k];
    t.success_p_adjusted = adjusted[2 * k];
    t.cost_p_adjusted = adjusted[2 * k + 1];
    const bool success_sig = t.success_p_adjusted < s.alpha;
    const bool cost_sig = t.cost_p_adjusted < s.alpha;
    const bool tuned_cheaper = t.cost.w_plus > t.cost.w_minus;  // comparator - tuned > 0 mostly
    if (success_sig) {
      t.verdict = t.success_difference > 0 ? "better" : "worse";
    } else if (cost_sig) {
      t.verdict = tuned_cheaper ? "better (cost)" : "worse (cost)";
    } else {
      t.verdict = "no significant difference";
    }
  }
  return tests;
}

// --- SVG -------------------------------------------------------------------

const char* KindColor(const std::string& kind) {
  if (kind == "tuned") return "#1f77b4";
  if (kind == "template") return "#ff7f0e";
  return "#2ca02c";
}

std::string SvgHeader(int w, int h) {
  return "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"" + std::to_string(w) + "\" height=\"" +
         std::to_string(h) + "\" viewBox=\"0 0 " + std::to_string(w) + " " + std::to_string(h) +
         "\" font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
}

std::string Escape(const std::string& text) {
  std::string out;
  for (char ch : text) {
    if (ch == '<') out += "&lt;";
    else if (ch == '>') out += "&gt;";
    else if (ch == '&') out += "&amp;";
    else out += ch;
  }
  return out;
}

// Success rates of one family, one row per controller: dot and Wilson interval.
std::string FamilySvg(const FamilyData& f) {
  const int left = 200, right = 30, top = 40, row_h = 22, bottom = 45;
  const int w = 760;
  const int h = top + bottom + row_h * static_cast<int>(f.rows.size());
  auto x_of = [&](double v) { return left + v * (w - left - right); };
  std::string s = SvgHeader(w, h);
  s += "<text x=\"" + std::to_string(w / 2) + "\" y=\"20\" text-anchor=\"middle\" font-size=\"14\">" + Escape(f.name) +
       ": success rate, 95% Wilson interval (" + std::to_string(f.episodes) + " episodes each)</text>\n";
  const int axis_y = h - bottom + 5;
  for (double t : NiceTicks(0.0, 1.0, 6)) {
    const double x = x_of(t);
    s += "<line x1=\"" + Fmt("%.1f", x) + "\" y1=\"" + std::to_string(top - 5) + "\" x2=\"" + Fmt("%.1f", x) + "\" y2=\"" +
         std::to_string(axis_y) + "\" stroke=\"#ddd\"/>\n";
    s += "<text x=\"" + Fmt("%.1f", x) + "\" y=\"" + std::to_string(axis_y + 15) + "\" text-anchor=\"middle\">" +
         Pct(t) + "</text>\n";
  }
  s += "<text x=\"" + Fmt("%.1f", x_of(0.5)) + "\" y=\"" + std::to_string(h - 8) + "\" text-anchor=\"middle\">success (%)</text>\n";
  for (std::size_t k = 0; k < f.rows.size(); ++k) {
    const EpisodeRow& r = f.rows[k];
    const RowStats st = Stats(r);
    const int y = top + row_h * static_cast<int>(k) + row_h / 2;
    const std::string color = KindColor(r.kind);
    s += "<text x=\"" + std::to_string(left - 8) + "\" y=\"" + std::to_string(y + 4) + "\" text-anchor=\"end\">" +
         Escape(r.label) + "</text>\n";
    if (!std::isfinite(st.success.estimate)) continue;
    s += "<line x1=\"" + Fmt("%.1f", x_of(st.success.lower)) + "\" y1=\"" + std::to_string(y) + "\" x2=\"" +
         Fmt("%.1f", x_of(st.success.upper)) + "\" y2=\"" + std::to_string(y) + "\" stroke=\"" + color +
         "\" stroke-width=\"2\"/>\n";
    s += "<circle cx=\"" + Fmt("%.1f", x_of(st.success.estimate)) + "\" cy=\"" + std::to_string(y) + "\" r=\"4\" fill=\"" +
         color + "\"/>\n";
  }
  return s + "</svg>\n";
}

// The spread over seeds: per family, each campaign's seeds as dots, its
// template as a ring and every reference as a cross.
std::string SpreadSvg(const StudyConfig& study, const std::vector<FamilyData>& families) {
  const int left = 60, right = 240, top = 40, bottom = 50, h = 380;
  const int group_w = 60 * static_cast<int>(study.campaigns.size()) + 40;
  const int w = left + right + group_w * static_cast<int>(families.size());
  auto y_of = [&](double v) { return top + (1.0 - v) * (h - top - bottom); };
  std::string s = SvgHeader(w, h);
  s += "<text x=\"" + std::to_string(w / 2) +
       "\" y=\"20\" text-anchor=\"middle\" font-size=\"14\">success per family: tuned seeds (dots), hand-made (ring), "
       "references (cross)</text>\n";
  for (double t : NiceTicks(0.0, 1.0, 6)) {
    const double y = y_of(t);
    s += "<line x1=\"" + std::to_string(left) + "\" y1=\"" + Fmt("%.1f", y) + "\" x2=\"" + std::to_string(w - right) +
         "\" y2=\"" + Fmt("%.1f", y) + "\" stroke=\"#ddd\"/>\n";
    s += "<text x=\"" + std::to_string(left - 6) + "\" y=\"" + Fmt("%.1f", y + 4) + "\" text-anchor=\"end\">" + Pct(t) +
         "</text>\n";
  }
  const char* palette[] = {"#1f77b4", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#17becf"};
  for (std::size_t fi = 0; fi < families.size(); ++fi) {
    const FamilyData& f = families[fi];
    const int gx = left + group_w * static_cast<int>(fi);
    s += "<text x=\"" + std::to_string(gx + group_w / 2) + "\" y=\"" + std::to_string(h - bottom + 20) +
         "\" text-anchor=\"middle\">" + Escape(f.name) + "</text>\n";
    for (std::size_t c = 0; c < study.campaigns.size(); ++c) {
      const double cx = gx + 30 + 60.0 * static_cast<double>(c);
      const std::string color = palette[c % 6];
      for (const EpisodeRow& r : f.rows) {
        if (r.kind == "tuned" && r.campaign == study.campaigns[c].label) {
          s += "<circle cx=\"" + Fmt("%.1f", cx) + "\" cy=\"" + Fmt("%.1f", y_of(Stats(r).success.estimate)) +
               "\" r=\"4\" fill=\"" + color + "\" fill-opacity=\"0.8\"/>\n";
        }
      }
      for (const EpisodeRow& r : f.rows) {
        if (r.kind == "template" && r.campaign == study.campaigns[c].label) {
          s += "<circle cx=\"" + Fmt("%.1f", cx + 12) + "\" cy=\"" + Fmt("%.1f", y_of(Stats(r).success.estimate)) +
               "\" r=\"5\" fill=\"none\" stroke=\"" + color + "\" stroke-width=\"2\"/>\n";
        }
      }
    }
    for (const EpisodeRow& r : f.rows) {
      if (r.kind != "reference") continue;
      const double cx = gx + group_w - 20, cy = y_of(Stats(r).success.estimate);
      s += "<path d=\"M" + Fmt("%.1f", cx - 5) + " " + Fmt("%.1f", cy - 5) + " L" + Fmt("%.1f", cx + 5) + " " +
           Fmt("%.1f", cy + 5) + " M" + Fmt("%.1f", cx - 5) + " " + Fmt("%.1f", cy + 5) + " L" + Fmt("%.1f", cx + 5) +
           " " + Fmt("%.1f", cy - 5) + "\" stroke=\"#2ca02c\" stroke-width=\"2\"/>\n";
    }
  }
  int ly = top + 10;
  for (std::size_t c = 0; c < study.campaigns.size(); ++c) {
    s += "<circle cx=\"" + std::to_string(w - right + 20) + "\" cy=\"" + std::to_string(ly) + "\" r=\"4\" fill=\"" +
         palette[c % 6] + "\"/><text x=\"" + std::to_string(w - right + 32) + "\" y=\"" + std::to_string(ly + 4) + "\">" +
         Escape(study.campaigns[c].label) + " (ring: its template)</text>\n";
    ly += 20;
  }
  s += "<text x=\"" + std::to_string(w - right + 32) + "\" y=\"" + std::to_string(ly + 4) + "\">cross: references</text>\n";
  return s + "</svg>\n";
}

// "## Power plan": each family's plan and the difference its test set can
// detect; returns the plans as JSON.
nlohmann::json PowerPlanSection(const StudyConfig& study, const std::vector<PowerPlan>& plans,
                                const std::vector<FamilyData>& families, const std::vector<StudyTest>& tests,
                                int tests_planned, std::ostringstream& md) {
  md << "## Power plan\n\n";
  md << "Each resizable family's test set is sized to detect a " << Pct(study.difference)
     << "-point difference in success at " << Pct(study.power) << "% power with McNemar's test at alpha = "
     << Fmt("%g", study.alpha) << " / " << tests_planned << " tests = " << Fmt("%.3g", study.alpha / tests_planned)
     << " (Bonferroni, the worst case of Holm), from the largest discordance of a tuned controller and its template "
        "in a pilot on seeds of its own (n = (z_{1-a/2} sqrt(pd) + z_power sqrt(pd - d^2))^2 / d^2).\n\n";
  md << "| family | pilot episodes | pilot discordance (pair) | n required | test episodes | detectable difference at "
     << Pct(study.power) << "% power (largest discordance of the test set) |\n|---|---|---|---|---|---|\n";
  nlohmann::json jplans = nlohmann::json::array();
  for (std::size_t fi = 0; fi < families.size(); ++fi) {
    const PowerPlan& p = plans[fi];
    double worst = 0.0;
    for (const StudyTest& t : tests) {
      if (t.family == families[fi].name) worst = std::max(worst, t.discordance);
    }
    const long n = static_cast<long>(families[fi].episodes);
    const double detectable = n > 0 ? McNemarDetectableDifference(n, worst, p.planning_alpha, study.power) : 1.0;
    md << "| " << families[fi].name << " | "
       << (p.resizable ? std::to_string(p.pilot_episodes) : std::string("fixed set")) << " | "
       << (p.resizable ? Fmt("%.3f", p.discordance) + " (" + p.discordance_pair + ")" : std::string("-")) << " | "
       << (p.resizable ? std::to_string(p.required) : std::string("-")) << " | " << n << " | " << Pct(detectable)
       << " points |\n";
    nlohmann::json jp = PlanToJson(p);
    jp["family"] = families[fi].name;
    jp["discordance"] = p.discordance;
    jp["planning_alpha"] = p.planning_alpha;
    jp["test_episodes"] = n;
    jp["detectable_difference"] = detectable;
    jplans.push_back(jp);
  }
  md << "\n";

  return jplans;
}

// "## <family>": each family's success table and plot (added to `svgs`);
// returns the families as JSON.
nlohmann::json FamilySections(const std::vector<FamilyData>& families,
                              std::vector<std::pair<std::string, std::string>>& svgs, std::ostringstream& md) {
  nlohmann::json jfamilies = nlohmann::json::array();
  for (const FamilyData& f : families) {
    md << "## " << f.name << "\n\n" << f.episodes << " episodes:";
    for (const std::string& spec : f.specs) md << " `" << spec << "`";
    md << "\n\n![](success_" << f.name << ".svg)\n\n";
    md << "| controller | kind | success | collision | timeout | median time s |\n|---|---|---|---|---|---|\n";
    nlohmann::json jrows = nlohmann::json::array();
    for (const EpisodeRow& r : f.rows) {
      const RowStats st = Stats(r);
      md << "| " << r.label << " | " << r.kind << " | " << PctInterval(st.success) << " | " << PctInterval(st.collision)
         << " | " << PctInterval(st.timeout) << " | " << Fmt("%.2f", st.median_time_s) << " |\n";
      jrows.push_back({{"label", r.label}, {"kind", r.kind}, {"campaign", r.campaign}, {"seed", r.seed},
                       {"success", J(st.success)}, {"collision", J(st.collision)}, {"timeout", J(st.timeout)},
                       {"median_time_s", J(st.median_time_s)}});
    }
    md << "\n";
    jfamilies.push_back({{"name", f.name}, {"episodes", f.episodes}, {"specs", f.specs}, {"controllers", jrows}});
    svgs.emplace_back("success_" + f.name + ".svg", FamilySvg(f));
  }

  return jfamilies;
}

// "## Spread over seeds": the tuned success per campaign and family over
// the seeds; returns it as JSON.
nlohmann::json SpreadSection(const StudyConfig& study, const std::vector<FamilyData>& families,
                             std::vector<std::pair<std::string, std::string>>& svgs, std::ostringstream& md) {
  md << "## Spread over seeds\n\n![](spread.svg)\n\nTuned success per family: mean over seeds, [min, max], and the "
        "template's.\n\n| campaign | family | mean | min | max | template |\n|---|---|---|---|---|---|\n";
  nlohmann::json jspread = nlohmann::json::array();
  for (const StudyCampaign& c : study.campaigns) {
    for (const FamilyData& f : families) {
      std::vector<double> v;
      double tmpl = std::nan("");
      for (const EpisodeRow& r : f.rows) {
        if (r.kind == "tuned" && r.campaign == c.label) v.push_back(Stats(r).success.estimate);
        if (r.kind == "template" && r.campaign == c.label) tmpl = Stats(r).success.estimate;
      }
      if (v.empty()) continue;
      const double mean = std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
      const auto [mn, mx] = std::minmax_element(v.begin(), v.end());
      // The template row belongs to the first campaign that named it.
      if (std::isnan(tmpl)) {
        for (const EpisodeRow& r : f.rows) {
          if (r.kind == "tuned" && r.campaign == c.label) {
            for (const EpisodeRow& q : f.rows) {
              if (q.label == r.template_label) tmpl = Stats(q).success.estimate;
            }
            break;
          }
        }
      }
      md << "| " << c.label << " | " << f.name << " | " << Pct(mean) << " | " << Pct(*mn) << " | " << Pct(*mx) << " | "
         << Pct(tmpl) << " |\n";
      jspread.push_back({{"campaign", c.label}, {"family", f.name}, {"success", v}, {"mean", mean},
                         {"min", *mn}, {"max", *mx}, {"template", J(tmpl)}});
    }
  }
  svgs.emplace_back("spread.svg", SpreadSvg(study, families));

  return jspread;
}

// "## Paired tests": one row per test; returns them as JSON.
nlohmann::json TestsSection(const StudyConfig& study, const std::vector<StudyTest>& tests, std::ostringstream& md) {
  md << "\n## Paired tests\n\nTuned controller vs its template (hand-made, same pipeline) and every reference, on "
        "the same episodes: McNemar on success, Wilcoxon signed-rank on episode cost (the tuned controller's campaign "
        "weights); Holm over all "
     << 2 * tests.size() << " p-values of the study; verdict at alpha = " << Fmt("%g", study.alpha)
     << " on the adjusted p. Power: of McNemar to detect " << Pct(study.difference)
     << " points at this test's discordance and the planning alpha.\n\n";
  md << "| family | tuned | vs | success diff (points) | only vs / only tuned | McNemar p | Holm p | Wilcoxon p | Holm p | "
        "power | verdict |\n|---|---|---|---|---|---|---|---|---|---|---|\n";
  nlohmann::json jtests = nlohmann::json::array();
  for (const StudyTest& t : tests) {
    md << "| " << t.family << " | " << t.tuned << " | " << t.comparator << " | " << Fmt("%+.1f", 100.0 * t.success_difference)
       << " | " << t.success.only_first << " / " << t.success.only_second << " | " << P(t.success.p_value) << " | "
       << P(t.success_p_adjusted) << " | " << P(t.cost.p_value) << " | " << P(t.cost_p_adjusted) << " | "
       << Fmt("%.2f", t.power) << " | " << t.verdict << " |\n";
    jtests.push_back({{"family", t.family}, {"tuned", t.tuned}, {"comparator", t.comparator}, {"campaign", t.campaign},
                      {"seed", t.seed}, {"comparator_is_template", t.comparator_is_template},
                      {"success_difference", t.success_difference}, {"discordance", t.discordance},
                      {"mcnemar", {{"p_value", t.success.p_value}, {"p_adjusted", t.success_p_adjusted},
                                   {"only_comparator", t.success.only_first}, {"only_tuned", t.success.only_second},
                                   {"exact", t.success.exact}}},
                      {"wilcoxon", {{"p_value", t.cost.p_value}, {"p_adjusted", t.cost_p_adjusted},
                                    {"w_plus", t.cost.w_plus}, {"w_minus", t.cost.w_minus}, {"n", t.cost.n}}},
                      {"power", t.power}, {"verdict", t.verdict}});
  }

  return jtests;
}

// "## Verdicts": per campaign and family, how many seeds beat each
// comparator; returns the counts as JSON.
nlohmann::json VerdictsSection(const StudyConfig& study, const std::vector<FamilyData>& families,
                               const std::vector<StudyTest>& tests, std::ostringstream& md) {
  // The claims: per campaign and family, how many seeds beat each comparator.
  md << "\n## Verdicts\n\nSeeds (of " << study.seeds.size()
     << ") whose tuned controller is better / not significantly different / worse, per comparator:\n\n";
  md << "| campaign | family | vs template | ";
  for (const StudyReference& r : study.references) md << "vs " << r.label << " | ";
  md << "\n|---|---|---|";
  for (std::size_t k = 0; k < study.references.size(); ++k) md << "---|";
  md << "\n";
  nlohmann::json jverdicts = nlohmann::json::array();
  for (const StudyCampaign& c : study.campaigns) {
    for (const FamilyData& f : families) {
      md << "| " << c.label << " | " << f.name << " | ";
      std::vector<std::string> comparators{"(template)"};
      for (const StudyReference& r : study.references) comparators.push_back(r.label);
      for (const std::string& comp : comparators) {
        int better = 0, same = 0, worse = 0;
        for (const StudyTest& t : tests) {
          if (t.campaign != c.label || t.family != f.name) continue;
          if (comp == "(template)" ? !t.comparator_is_template : t.comparator != comp) continue;
          if (t.verdict.rfind("better", 0) == 0) ++better;
          else if (t.verdict.rfind("worse", 0) == 0) ++worse;
          else ++same;
        }
        md << better << " / " << same << " / " << worse << " | ";
        jverdicts.push_back({{"campaign", c.label}, {"family", f.name}, {"comparator", comp}, {"better", better},
                             {"no_difference", same}, {"worse", worse}});
      }
      md << "\n";
    }
  }
  return jverdicts;
}

}  // namespace

StudyOutputs MakeStudyOutputs(const StudyConfig& study, const std::vector<PowerPlan>& plans,
                              const std::vector<FamilyData>& families, int tests_planned) {
  const std::vector<StudyTest> tests = Tests(study, plans, families);
  StudyOutputs out;
  std::ostringstream md;
  md << "# Study `" << study.name << "`\n\n";
  if (!study.description.empty()) md << study.description << "\n\n";
  md << "Campaigns:";
  for (const StudyCampaign& c : study.campaigns) md << " `" << c.label << "`";
  md << ", seeds";
  for (std::uint64_t s : study.seeds) md << " " << s;
  md << ". Every controller runs the same episodes of each family (sensor-noise seed " << study.evaluation_seed
     << (study.noise ? "" : ", noise off") << "). Success rates in %, 95% Wilson intervals.\n\n";

  const nlohmann::json jplans = PowerPlanSection(study, plans, families, tests, tests_planned, md);
  const nlohmann::json jfamilies = FamilySections(families, out.svgs, md);
  const nlohmann::json jspread = SpreadSection(study, families, out.svgs, md);
  const nlohmann::json jtests = TestsSection(study, tests, md);
  const nlohmann::json jverdicts = VerdictsSection(study, families, tests, md);
  out.markdown = md.str();
  out.json = {{"format", "flctune-study"},
              {"version", 1},
              {"name", study.name},
              {"seeds", study.seeds},
              {"evaluation_seed", study.evaluation_seed},
              {"noise", study.noise},
              {"alpha", study.alpha},
              {"difference", study.difference},
              {"power", study.power},
              {"power_plans", jplans},
              {"families", jfamilies},
              {"spread", jspread},
              {"tests", jtests},
              {"verdicts", jverdicts}};
  return out;
}

}  // namespace flctune::apps::study_internal
