// LoadStudy: the study file (study.hpp) and its checks.
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "flctune/apps/campaign.hpp"
#include "flctune/apps/controller_file.hpp"
#include "flctune/apps/study.hpp"
#include "flctune/sim/scenario_set.hpp"
#include "study_internal.hpp"
#include "flctune/base/toml_reader.hpp"

namespace flctune::apps {

namespace fs = std::filesystem;
using base::toml_reader::Reader;

std::string SizedSpec(const std::string& spec, int count) {
  const std::size_t colon = spec.find(':');
  if (colon == std::string::npos) return spec;
  std::string rest = spec.substr(colon + 1);
  const std::string head = spec.substr(0, colon + 1);
  // barn:PATH and map:PATH keep their path first: the count goes after it.
  const std::string kind = spec.substr(0, colon);
  if (kind == "map" || kind == "barn" || kind == "sdf") {
    return spec + ",count=" + std::to_string(count);
  }
  return head + "count=" + std::to_string(count) + (rest.empty() ? "" : "," + rest);
}

namespace {

// A shorthand with no count key: the study may size it.
bool IsResizable(const std::string& spec) {
  const std::size_t colon = spec.find(':');
  if (colon == std::string::npos) return false;  // a TOML file
  const std::string kind = spec.substr(0, colon);
  if (kind != "room" && kind != "corridor" && kind != "dynamic" && kind != "map") return false;
  const std::string rest = "," + spec.substr(colon + 1);
  if (rest.find(",count=") != std::string::npos) return false;
  // A map shorthand with a start is one scenario, not a sampler.
  if (kind == "map" && rest.find(",start_x=") != std::string::npos) return false;
  return true;
}

std::string Stem(const std::string& path) { return fs::path(path).stem().string(); }

void ReadFamily(Reader& r, StudyFamily& f) {
  f.line = r.TableLine();
  if (!r.String("name", f.name) || f.name.empty()) r.Fail("name", "required: the family's name (e.g. \"rooms\")");
  for (char ch : f.name) {
    if (!(std::isalnum(static_cast<unsigned char>(ch)) || ch == '_' || ch == '-')) {
      r.Fail("name", "= \"" + f.name + "\"; letters, digits, '_' and '-' only (it names files)");
    }
  }
  if (!r.Strings("test", f.test) || f.test.empty()) {
    r.Fail("test", "required: a list of scenario SETs (e.g. [\"room:seed=9001,obstacle_count=20\"])");
  }
  r.Strings("pilot", f.pilot);
  int resizable = 0;
  for (const std::string& s : f.test) resizable += IsResizable(s);
  if (resizable != 0 && resizable != static_cast<int>(f.test.size())) {
    r.Fail("test", "mixes sets with and without a count: either every entry is a generator shorthand without "
                   "`count` (the study sizes them) or the family is one fixed set");
  }
  f.resizable = resizable > 0;
  if (!f.resizable && f.test.size() != 1) r.Fail("test", "a fixed family (a TOML set or a shorthand with count) is one SET");
  if (f.resizable && f.pilot.empty()) {
    r.Fail("pilot", "required for a family the study sizes: generator shorthands without count, on seeds of their own, "
                    "that measure the discordance of the power plan");
  }
  if (!f.resizable && !f.pilot.empty()) r.Fail("pilot", "only for a family the study sizes (its test set has no count)");
  for (const std::string& s : f.pilot) {
    if (!IsResizable(s)) r.Fail("pilot", "\"" + s + "\" must be a generator shorthand without count");
  }
  r.Int("min_count", f.min_count);
  r.Int("max_count", f.max_count);
  base::toml_reader::Require(r, "min_count", f.min_count >= 1, "must be >= 1", std::to_string(f.min_count));
  base::toml_reader::Require(r, "max_count", f.max_count >= f.min_count && f.max_count <= 100000,
                       "must be in [min_count, 100000]", std::to_string(f.max_count));
}

}  // namespace

StudyConfig LoadStudy(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ParseError(path, 0, "cannot read the study file");
  std::ostringstream text;
  text << in.rdbuf();
  StudyConfig s;
  s.file = path;
  s.text = text.str();
  s.base_dir = fs::absolute(fs::path(path)).parent_path().string();
  toml::table root;
  try {
    root = toml::parse(s.text, path);
  } catch (const toml::parse_error& e) {
    throw ParseError(path, static_cast<int>(e.source().begin.line), std::string(e.description()));
  }
  Reader r(root, "", path);
  s.name = Stem(path);
  r.String("name", s.name);
  r.String("description", s.description);
  if (const toml::node* n = r.Node("seeds")) {
    const toml::array* a = n->as_array();
    if (!a || a->empty()) r.Fail("seeds", "expected a non-empty array of integers >= 0");
    s.seeds.clear();
    std::set<std::uint64_t> seen;
    for (const toml::node& e : *a) {
      auto v = e.value_exact<std::int64_t>();
      if (!v || *v < 0) r.Fail("seeds", "expected a non-empty array of integers >= 0");
      if (!seen.insert(static_cast<std::uint64_t>(*v)).second) r.Fail("seeds", "seed " + std::to_string(*v) + " twice");
      s.seeds.push_back(static_cast<std::uint64_t>(*v));
    }
  }
  r.Int("threads", s.threads);
  base::toml_reader::Require(r, "threads", s.threads >= 0, "must be >= 0", std::to_string(s.threads));

  std::set<std::string> labels;
  auto unique_label = [&](Reader& t, const std::string& label) {
    if (!labels.insert(label).second) t.Fail("label", "\"" + label + "\" names two controllers of the study");
  };
  const toml::array* campaigns = r.TableArray("campaign");
  if (!campaigns || campaigns->empty()) throw ParseError(path, 0, "campaign: at least one [[campaign]] is required");
  for (const toml::node& node : *campaigns) {
    Reader t(*node.as_table(), "campaign", path);
    StudyCampaign c;
    c.line = t.TableLine();
    std::string p;
    if (!t.String("path", p)) t.Fail("path", "required: the campaign TOML, relative to this file");
    c.path = (fs::path(s.base_dir) / p).lexically_normal().string();
    try {
      c.config = LoadCampaign(c.path);
    } catch (const std::exception& e) {
      throw ParseError(path, t.Line("path"), std::string("campaign.path: ") + e.what());
    }
    c.label = c.config.name;
    t.String("label", c.label);
    unique_label(t, c.label);
    t.Finish();
    s.campaigns.push_back(std::move(c));
  }
  if (const toml::array* refs = r.TableArray("reference")) {
    for (const toml::node& node : *refs) {
      Reader t(*node.as_table(), "reference", path);
      StudyReference ref;
      ref.line = t.TableLine();
      std::string p;
      if (!t.String("controller", p)) t.Fail("controller", "required: a controller file, relative to this file");
      ref.path = (fs::path(s.base_dir) / p).lexically_normal().string();
      ref.label = Stem(ref.path);
      t.String("label", ref.label);
      unique_label(t, ref.label);
      try {
        LoadControllerFile(ref.path);
      } catch (const std::exception& e) {
        throw ParseError(path, t.Line("controller"), std::string("reference.controller: ") + e.what());
      }
      t.Finish();
      s.references.push_back(std::move(ref));
    }
  }
  const toml::array* families = r.TableArray("family");
  if (!families || families->empty()) throw ParseError(path, 0, "family: at least one [[family]] is required");
  std::set<std::string> family_names;
  for (const toml::node& node : *families) {
    Reader t(*node.as_table(), "family", path);
    StudyFamily f;
    ReadFamily(t, f);
    if (!family_names.insert(f.name).second) t.Fail("name", "family \"" + f.name + "\" twice");
    t.Finish();
    s.families.push_back(std::move(f));
  }
  if (const toml::table* e = r.Table("evaluation")) {
    Reader t(*e, "evaluation", path);
    t.UInt64("seed", s.evaluation_seed);
    t.Bool("noise", s.noise);
    t.Finish();
  }
  if (const toml::table* p = r.Table("power")) {
    Reader t(*p, "power", path);
    t.Double("difference", s.difference);
    t.Double("power", s.power);
    t.Double("alpha", s.alpha);
    t.Int("pilot_count", s.pilot_count);
    base::toml_reader::Require(t, "difference", s.difference > 0 && s.difference < 1, "must be in (0, 1)", base::toml_reader::Num(s.difference));
    base::toml_reader::Require(t, "power", s.power > 0 && s.power < 1, "must be in (0, 1)", base::toml_reader::Num(s.power));
    base::toml_reader::Require(t, "alpha", s.alpha > 0 && s.alpha < 1, "must be in (0, 1)", base::toml_reader::Num(s.alpha));
    base::toml_reader::Require(t, "pilot_count", s.pilot_count >= 10, "must be >= 10", std::to_string(s.pilot_count));
    t.Finish();
  }
  r.Finish();

  // One robot for the whole study: a controller tuned for another robot
  // would not be compared fairly. (Written through the campaign writer, so
  // every field of the four tables counts.)
  const CampaignConfig& first = s.campaigns.front().config;
  for (const StudyCampaign& c : s.campaigns) {
    CampaignConfig probe = first;
    probe.robot = c.config.robot;
    probe.sensor = c.config.sensor;
    probe.world = c.config.world;
    probe.odometry = c.config.odometry;
    if (WriteResolvedCampaign(probe, false) != WriteResolvedCampaign(first, false)) {
      throw ParseError(path, c.line, "campaign '" + c.label + "': its [robot], [sensor], [world] or [odometry] differ from '" +
                                         s.campaigns.front().label + "'s; a study compares controllers on one robot");
    }
  }
  study_internal::CheckStudyScenarios(s);
  return s;
}

}  // namespace flctune::apps
