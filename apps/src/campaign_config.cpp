#include "flctune/apps/campaign_config.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>

#include <toml++/toml.h>

#include "flctune/core/formats.hpp"
#include "flctune/base/error.hpp"
#include "flctune/core/navigation.hpp"
#include "flctune/core/numbers.hpp"
#include "flctune/sim/robot_config.hpp"
#include "flctune/sim/scenario_set.hpp"
#include "flctune/apps/controller_file.hpp"
#include "flctune/base/schema.hpp"
#include "flctune/base/toml_reader.hpp"

namespace flctune::apps {

namespace fs = std::filesystem;
using namespace base::toml_reader;

int InitialBatchSize(const CampaignConfig& c) {
  // The genome's length is not known before the template is loaded: an
  // algorithm whose population grows with it reports its smallest size here.
  return opt::InitialBatchSize(c.optimizer, 0);
}

namespace {

core::Bounds ReadBounds(Reader& parent, const std::string& key, const core::Bounds& defaults, const std::string& file) {
  const toml::table* t = parent.Table(key);
  core::Bounds b = defaults;
  if (!t) return b;
  Reader r(*t, parent.Path(key), file);
  std::string kind;
  if (r.String("kind", kind)) {
    try {
      b.kind = core::BoundsKindFromString(kind);
    } catch (const std::exception& e) {
      r.Fail("kind", e.what());
    }
  }
  r.Double("below", b.below);
  r.Double("above", b.above);
  r.Finish();
  return b;
}

void ReadTunable(Reader& root, CampaignConfig& c, const std::string& file) {
  const toml::table* t = root.Table("tunable");
  c.spec = core::TunableSpec{};
  if (!t) {
    c.use_default_spec = true;
    c.spec = core::DefaultNavigationSpec();
    return;
  }
  Reader r(*t, "tunable", file);
  r.Bool("use_default_spec", c.use_default_spec);
  if (c.use_default_spec) c.spec = core::DefaultNavigationSpec();
  if (const toml::array* groups = r.TableArray("breakpoints")) {
    int index = 0;
    for (const toml::node& n : *groups) {
      Reader g(*n.as_table(), "tunable.breakpoints[" + std::to_string(index++) + "]", file);
      core::BreakpointGroup bg;
      if (!g.Strings("variables", bg.variables)) g.Fail("variables", "missing (the variables whose terms move)");
      g.Strings("terms", bg.terms);
      std::string partition;
      if (g.String("partition", partition)) {
        try {
          bg.partition = core::PartitionModeFromString(partition);
        } catch (const std::exception& e) {
          g.Fail("partition", e.what());
        }
      }
      g.Bool("symmetric", bg.symmetric);
      bg.bounds = ReadBounds(g, "bounds", bg.bounds, file);
      g.Double("min_gap_fraction", bg.min_gap_fraction);
      g.Bool("tune_scale", bg.tune_scale);
      g.Double("scale_ratio", bg.scale_ratio);
      g.Finish();
      c.spec.breakpoints.push_back(bg);
    }
  }
  if (const toml::array* groups = r.TableArray("constants")) {
    int index = 0;
    for (const toml::node& n : *groups) {
      Reader g(*n.as_table(), "tunable.constants[" + std::to_string(index++) + "]", file);
      core::ConstantGroup cg;
      if (!g.String("output", cg.output)) g.Fail("output", "missing (the output whose Constant terms move)");
      g.Strings("terms", cg.terms);
      cg.bounds = ReadBounds(g, "bounds", cg.bounds, file);
      g.Bool("clip_to_universe", cg.clip_to_universe);
      g.Finish();
      c.spec.constants.push_back(cg);
    }
  }
  if (const toml::array* genes = r.TableArray("pipeline")) {
    int index = 0;
    for (const toml::node& n : *genes) {
      Reader g(*n.as_table(), "tunable.pipeline[" + std::to_string(index++) + "]", file);
      PipelineGene gene;
      if (!g.String("name", gene.name)) g.Fail("name", "missing (one of memory_s, lookahead_m, center_deg, ...)");
      if (!g.Double("lower", gene.lower)) g.Fail("lower", "missing");
      if (!g.Double("upper", gene.upper)) g.Fail("upper", "missing");
      g.Finish();
      c.pipeline_genes.push_back(gene);
      c.pipeline_gene_lines.push_back(g.TableLine());
    }
  }
  r.Finish();
  const std::vector<std::string> problems = c.spec.Validate();
  if (!problems.empty()) throw ParseError(file, r.TableLine(), "tunable: " + problems.front());
  if (c.spec.breakpoints.empty() && c.spec.constants.empty()) {
    throw ParseError(file, r.TableLine(), "tunable: nothing to tune (use_default_spec = false and no groups)");
  }
}

// The campaign's robot, sensor, world and odometry as one robot file's worth.
sim::RobotConfig RobotOf(const CampaignConfig& c) {
  sim::RobotConfig rc;
  rc.robot = c.robot;
  rc.sensor = c.sensor;
  rc.world = c.world;
  rc.odometry = c.odometry;
  rc.sensor_preset = c.sensor_preset;
  return rc;
}
void SetRobot(CampaignConfig& c, const sim::RobotConfig& rc) {
  c.robot = rc.robot;
  c.sensor = rc.sensor;
  c.world = rc.world;
  c.odometry = rc.odometry;
  c.sensor_preset = rc.sensor_preset;
}

// [robot], [sensor], [world], [odometry]: the robot file's tables and keys
// (sim/robot_config.hpp), over the robot file when robot_config names one.
void ReadRobotTables(Reader& root, CampaignConfig& c, const std::string& file) {
  sim::RobotConfig rc = RobotOf(c);
  sim::ReadRobotTables(root, rc, file);
  SetRobot(c, rc);
  c.robot_radius_m = c.robot.radius_m;
}

void ReadFitness(Reader& root, CampaignConfig& c, const std::string& file) {
  const toml::table* t = root.Table("fitness");
  if (!t) return;
  Reader r(*t, "fitness", file);
  std::string aggregate;
  if (r.String("aggregate", aggregate)) {
    if (aggregate == "mean") {
      c.fitness.aggregate = CostAggregate::kMean;
    } else if (aggregate == "cvar") {
      c.fitness.aggregate = CostAggregate::kCvar;
    } else {
      r.Fail("aggregate", "'" + aggregate + "' is not an aggregate (mean, cvar)");
    }
  }
  if (r.Double("cvar_alpha", c.fitness.cvar_alpha)) {
    Require(r, "cvar_alpha", c.fitness.cvar_alpha > 0 && c.fitness.cvar_alpha <= 1, "must be in (0, 1]",
            Num(c.fitness.cvar_alpha));
  }
  r.Bool("sensor_noise", c.fitness.sensor_noise);
  std::vector<std::string> objectives;
  if (r.Strings("objectives", objectives)) {
    if (objectives.empty()) r.Fail("objectives", "must name at least one metric (" + EpisodeMetricNames() + ")");
    for (const std::string& name : objectives) {
      const auto metric = EpisodeMetricFromString(name);
      if (!metric) r.Fail("objectives", "'" + name + "' is not an episode metric (" + EpisodeMetricNames() + ")");
      for (EpisodeMetric m : c.fitness.objectives) {
        if (m == *metric) r.Fail("objectives", "'" + name + "' is listed twice");
      }
      c.fitness.objectives.push_back(*metric);
    }
  }
  base::ReadTable(r, CostWeightsSchema(), c.fitness.weights);
  r.Finish();
}

// Campaign defaults that differ from the optimizers' own: a noisy fitness
// with common random numbers per generation wants elites re-evaluated;
// NSGA-II's population fits budgets of about a thousand rollouts; 30
// generations.
opt::MemeticOptions CampaignOptimizerDefaults() {
  opt::MemeticOptions m;
  m.ga.reevaluate_elites = true;
  m.nsga2.population_size = 24;
  m.stopping.max_generations = 30;
  return m;
}

void ReadOptimizer(Reader& root, CampaignConfig& c, const std::string& file) {
  opt::MemeticOptions& m = c.optimizer;
  m = CampaignOptimizerDefaults();
  const toml::table* t = root.Table("optimizer");
  if (!t) return;
  Reader r(*t, "optimizer", file);
  std::string method;
  if (r.String("method", method)) {
    auto parsed = opt::MethodFromString(method);
    if (!parsed) r.Fail("method", "'" + method + "' is not a method (ga, pso, cmaes, ga+nlopt, pso+nlopt, cmaes+nlopt, nsga2)");
    m.method = *parsed;
  }
  if (r.Int("refine_every", m.refine_every)) {
    Require(r, "refine_every", m.refine_every >= 0, "must be >= 0", std::to_string(m.refine_every));
  }
  r.Bool("refine_at_end", m.refine_at_end);
  r.Bool("seed_with_template", c.seed_with_template);
  opt::ReadAlgorithmTables(r, m);
  base::ReadTable(r, opt::NloptOptionsSchema(), m.nlopt);
  r.Finish();
}

void ReadBudget(Reader& root, CampaignConfig& c, const std::string& file) {
  opt::StoppingOptions& s = c.optimizer.stopping;
  const toml::table* t = root.Table("budget");
  base::ReadTable(root, opt::StoppingOptionsSchema(), s);
  const int evaluations_line = t ? Reader(*t, "budget", file).Line("evaluations") : 0;
  // An impossible budget: the initial population alone (plus the end
  // refinement's reserved share) does not fit.
  if (s.max_evaluations > 0) {
    const bool nlopt = opt::UsesNlopt(c.optimizer.method);
    const std::uint64_t reserve =
        nlopt && c.optimizer.refine_at_end ? static_cast<std::uint64_t>(c.optimizer.nlopt.max_evaluations) : 0;
    const std::uint64_t need = static_cast<std::uint64_t>(InitialBatchSize(c)) + reserve;
    if (s.max_evaluations < need) {
      throw ParseError(file, evaluations_line,
                       "budget.evaluations = " + std::to_string(s.max_evaluations) +
                           " is impossible: the initial population of " + std::to_string(InitialBatchSize(c)) +
                           (reserve ? " plus the end refinement's " + std::to_string(reserve) + " evaluations" : "") +
                           " needs at least " + std::to_string(need) + " (0 = unlimited)");
    }
  }
  if (auto e = opt::Validate(c.optimizer)) throw ParseError(file, t ? LineOf(*t) : 0, "optimizer/budget: " + *e);
}

// A scenario set: a shorthand (kept as given; relative paths inside are
// resolved by sim against the campaign's folder) or a TOML path (made absolute).
ScenarioSetRef ReadSet(Reader& r, const std::string& key, const fs::path& base) {
  ScenarioSetRef ref;
  if (!r.String(key, ref.spec)) r.Fail(key, "missing (a SET such as \"room:count=20,seed=1\" or a scenario TOML path)");
  ref.line = r.Line(key);
  if (ref.spec.empty()) r.Fail(key, "empty scenario set");
  const bool shorthand = ref.spec.find(':') != std::string::npos &&
                         !(ref.spec.size() > 5 && ref.spec.substr(ref.spec.size() - 5) == ".toml");
  if (shorthand) {
    ref.resolved = ref.spec;
  } else {
    fs::path p(ref.spec);
    if (p.is_relative()) p = base / p;
    p = p.lexically_normal();
    std::error_code ec;
    if (!fs::exists(p, ec)) r.Fail(key, "scenario set file '" + p.string() + "' does not exist");
    ref.resolved = p.string();
  }
  return ref;
}

toml::table ParseToml(const std::string& text, const std::string& file) {
  try {
    return toml::parse(std::string_view(text), std::string_view(file));
  } catch (const toml::parse_error& e) {
    throw ParseError(file, static_cast<int>(e.source().begin.line), std::string(e.description()));
  }
}

// --set key.path=value: a TOML value inserted at the dotted path.
void ApplyOverride(toml::table& root, const std::string& assignment, const std::string& file) {
  const std::size_t eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw ParseError("--set " + assignment, 0, "expected key.path=value");
  }
  const std::string path = assignment.substr(0, eq);
  const std::string value = assignment.substr(eq + 1);
  toml::table parsed;
  try {
    parsed = toml::parse(std::string_view("v = " + value), std::string_view("--set"));
  } catch (const toml::parse_error&) {
    parsed = toml::table{};
    parsed.insert("v", value);  // not TOML: a bare string
  }
  toml::table* t = &root;
  std::size_t start = 0;
  for (;;) {
    const std::size_t dot = path.find('.', start);
    const std::string part = path.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (part.empty()) throw ParseError("--set " + assignment, 0, "empty key in '" + path + "'");
    if (dot == std::string::npos) {
      t->insert_or_assign(part, *parsed.get("v"));
      return;
    }
    toml::node* next = t->get(part);
    if (!next) {
      t->insert(part, toml::table{});
      next = t->get(part);
    }
    if (!next->is_table()) throw ParseError(file, 0, "--set " + assignment + ": '" + part + "' is not a table");
    t = next->as_table();
    start = dot + 1;
  }
}

}  // namespace

CampaignConfig ParseCampaign(const std::string& text, const std::string& file, const CampaignOverrides& overrides) {
  toml::table root = ParseToml(text, file);
  for (const std::string& s : overrides.set) ApplyOverride(root, s, file);
  CampaignConfig c;
  c.file = file;
  const fs::path base = fs::absolute(fs::path(file)).parent_path();
  Reader r(root, "", file);
  c.name = fs::path(file).stem().string();
  r.String("name", c.name);
  r.String("description", c.description);
  std::string tmpl;
  if (!r.String("template", tmpl)) {
    throw ParseError(file, 1,
                     "template: missing (the hand-made controller to tune: a rule set such as "
                     "\"../controllers/paper_handmade.fll\" or a controller file such as \"../controllers/handmade_map.toml\")");
  }
  {
    fs::path p(tmpl);
    if (p.is_relative()) p = base / p;
    p = p.lexically_normal();
    std::error_code ec;
    if (!fs::is_regular_file(p, ec)) r.Fail("template", "controller file '" + p.string() + "' does not exist");
    if (!IsControllerToml(p.string())) {
      try {
        core::FormatFromPath(p.string());
      } catch (const std::exception& e) {
        r.Fail("template", e.what());
      }
    }
    c.template_path = p.string();
    c.template_line = r.Line("template");
  }
  r.UInt64("seed", c.seed);
  if (r.Int("threads", c.threads)) Require(r, "threads", c.threads >= 0, "must be >= 0 (0 = OpenMP default)", std::to_string(c.threads));
  if (r.Int("validate_every", c.validate_every)) {
    Require(r, "validate_every", c.validate_every >= 1, "must be >= 1", std::to_string(c.validate_every));
  }
  if (overrides.has_seed) c.seed = overrides.seed;
  if (overrides.has_threads) c.threads = overrides.threads;

  c.sensor = sim::DepthCameraNearMode();
  if (r.String("robot_config", c.robot_config_path)) {
    fs::path p(c.robot_config_path);
    if (p.is_relative()) p = base / p;
    p = p.lexically_normal();
    c.robot_config_path = p.string();
    try {
      SetRobot(c, sim::LoadRobotConfig(c.robot_config_path));
    } catch (const std::exception& e) {
      r.Fail("robot_config", e.what());
    }
  }
  ReadRobotTables(r, c, file);
  {
    const toml::table* st = r.Table("scenarios");
    if (!st) throw ParseError(file, 1, "scenarios: missing table [scenarios] with train, validation and test sets");
    Reader s(*st, "scenarios", file);
    c.train = ReadSet(s, "train", base);
    c.validation = ReadSet(s, "validation", base);
    c.test = ReadSet(s, "test", base);
    if (s.Double("robot_radius_m", c.robot_radius_m)) {
      Require(s, "robot_radius_m", c.robot_radius_m >= 0 && c.robot_radius_m <= 5, "must be in [0, 5]", Num(c.robot_radius_m));
    }
    if (s.Double("resolution_m", c.grid_resolution_m)) {
      Require(s, "resolution_m", c.grid_resolution_m > 0 && c.grid_resolution_m <= 1, "must be in (0, 1]",
              Num(c.grid_resolution_m));
    }
    s.Finish();
  }
  ReadTunable(r, c, file);
  ReadFitness(r, c, file);
  ReadOptimizer(r, c, file);
  c.optimizer.nsga2.objectives = std::max<int>(1, static_cast<int>(c.fitness.objectives.size()));
  if (!c.fitness.objectives.empty() && c.optimizer.method != opt::Method::kNsga2) {
    const toml::table* ft = r.Table("fitness");
    throw ParseError(file, ft ? LineOf(*ft) : 0,
                     "fitness.objectives: a multi-objective campaign needs optimizer.method = \"nsga2\" (it is \"" +
                         opt::ToString(c.optimizer.method) + "\")");
  }
  ReadBudget(r, c, file);
  opt::SetSeeds(c.optimizer, c.seed);
  if (const toml::table* rt = r.Table("report")) {
    Reader rep(*rt, "report", file);
    if (rep.Int("trajectories", c.report_trajectories)) {
      Require(rep, "trajectories", c.report_trajectories >= 0 && c.report_trajectories <= 20, "must be in [0, 20]",
              std::to_string(c.report_trajectories));
    }
    rep.Finish();
  }
  if (base::ReadTable(r, opt::IslandOptionsSchema(), c.islands)) {
    Reader isl(*r.Table("islands"), "islands", file);
    if (auto e = opt::Validate(c.islands, InitialBatchSize(c))) throw ParseError(file, isl.Line("migrants"), "islands: " + *e);
  }
  r.Allow({"tunable", "fitness", "optimizer", "budget", "report", "scenarios",
           "islands"});
  r.Finish();
  return c;
}

CampaignConfig LoadCampaign(const std::string& path, const CampaignOverrides& overrides) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ParseError(path, 0, "cannot open campaign file");
  std::ostringstream text;
  text << in.rdbuf();
  return ParseCampaign(text.str(), path, overrides);
}

CampaignInputs PrepareCampaign(const CampaignConfig& c) {
  const int template_line = c.template_line;
  ControllerFile controller;
  try {
    controller = LoadControllerFile(c.template_path);
    if (controller.is_dwa()) throw std::invalid_argument("a DWA controller ([dwa]) has no rule set to tune");
    core::NavigationSchema::Resolve(controller.rules);
  } catch (const ParseError& e) {
    throw ParseError(c.file, template_line, "template: " + std::string(e.what()));
  } catch (const std::exception& e) {
    throw ParseError(c.file, template_line, "template: " + c.template_path + ": " + e.what());
  }
  const core::Engine& engine = controller.rules;
  auto codec = [&]() {
    core::Codec rules = [&] {
      try {
        return core::Codec(engine, c.spec);
      } catch (const std::exception& e) {
        throw ParseError(c.file, template_line, std::string("tunable: ") + e.what());
      }
    }();
    // Gene by gene, so that an error carries the line of the gene that broke a rule.
    for (std::size_t k = 0; k < c.pipeline_genes.size(); ++k) {
      try {
        ControllerCodec(rules, controller.pipeline, {c.pipeline_genes.begin(), c.pipeline_genes.begin() + k + 1});
      } catch (const std::exception& e) {
        throw ParseError(c.file, c.pipeline_gene_lines[k], "tunable.pipeline[" + std::to_string(k) + "]: " + e.what());
      }
    }
    return ControllerCodec(std::move(rules), controller.pipeline, c.pipeline_genes);
  }();
  sim::LoadOptions lo;
  lo.robot_radius_m = c.robot_radius_m;
  lo.resolution_m = c.grid_resolution_m;
  lo.base_dir = fs::absolute(fs::path(c.file)).parent_path().string();
  auto load = [&](const ScenarioSetRef& ref, const char* key) {
    std::vector<sim::Scenario> set;
    try {
      set = sim::LoadScenarioSet(ref.resolved, lo);
    } catch (const std::exception& e) {
      throw ParseError(c.file, ref.line, std::string("scenarios.") + key + ": " + e.what());
    }
    if (set.empty()) throw ParseError(c.file, ref.line, std::string("scenarios.") + key + ": empty scenario set '" + ref.spec + "'");
    return set;
  };
  CampaignInputs in{engine, controller.pipeline, codec, load(c.train, "train"), load(c.validation, "validation"),
                    load(c.test, "test")};
  for (const std::vector<sim::Scenario>* set : {&in.train, &in.validation, &in.test}) {
    try {
      CheckControllerOnScenarios(controller, *set, c.robot);
    } catch (const ParseError& e) {
      throw ParseError(c.file, template_line, "template: " + std::string(e.what()));
    }
  }
  std::set<std::string> seen;
  for (const auto& s : in.train) seen.insert(s.name);
  for (const auto& s : in.validation) seen.insert(s.name);
  for (const auto& s : in.test) {
    if (seen.count(s.name)) {
      throw ParseError(c.file, c.test.line,
                       "scenarios.test: scenario '" + s.name +
                           "' is also in the training or validation set (the test set must use scenarios the tuning never saw)");
    }
  }
  return in;
}

namespace {


std::string List(const std::vector<std::string>& v) {
  std::string out = "[";
  for (std::size_t i = 0; i < v.size(); ++i) out += (i ? ", " : "") + Quote(v[i]);
  return out + "]";
}
std::string BoundsText(const core::Bounds& b) {
  return std::string("{ kind = ") + Quote(core::ToString(b.kind)) + ", below = " + F(b.below) + ", above = " + F(b.above) + " }";
}

}  // namespace

std::string CampaignTablesReference() {
  const opt::MemeticOptions d = CampaignOptimizerDefaults();
  return opt::AlgorithmTablesReference(d) + base::TableReference(opt::NloptOptionsSchema(), d.nlopt) +
         base::TableReference(opt::StoppingOptionsSchema(), d.stopping) +
         base::TableReference(opt::IslandOptionsSchema(), opt::IslandOptions{}) +
         base::TableReference(CostWeightsSchema(), CostWeights{});
}

std::string WriteResolvedCampaign(const CampaignConfig& c, bool include_threads) {
  std::ostringstream o;
  o << "# Campaign as resolved by flctune (every default filled in). `flctune tune` reads it back.\n";
  o << "name = " << Quote(c.name) << "\n";
  o << "description = " << Quote(c.description) << "\n";
  o << "template = " << Quote(c.template_path) << "\n";
  o << "seed = " << c.seed << "\n";
  if (include_threads) o << "threads = " << c.threads << "\n";
  o << "validate_every = " << c.validate_every << "\n";
  o << "\n[scenarios]\n";
  o << "train = " << Quote(c.train.resolved) << "\n";
  o << "validation = " << Quote(c.validation.resolved) << "\n";
  o << "test = " << Quote(c.test.resolved) << "\n";
  o << "robot_radius_m = " << F(c.robot_radius_m) << "\n";
  o << "resolution_m = " << F(c.grid_resolution_m) << "\n";
  o << "\n[tunable]\nuse_default_spec = false\n";
  for (const core::BreakpointGroup& g : c.spec.breakpoints) {
    o << "\n[[tunable.breakpoints]]\n";
    o << "variables = " << List(g.variables) << "\n";
    o << "terms = " << List(g.terms) << "\n";
    o << "partition = " << Quote(core::ToString(g.partition)) << "\n";
    o << "symmetric = " << B(g.symmetric) << "\n";
    o << "bounds = " << BoundsText(g.bounds) << "\n";
    o << "min_gap_fraction = " << F(g.min_gap_fraction) << "\n";
    o << "tune_scale = " << B(g.tune_scale) << "\n";
    o << "scale_ratio = " << F(g.scale_ratio) << "\n";
  }
  for (const core::ConstantGroup& g : c.spec.constants) {
    o << "\n[[tunable.constants]]\n";
    o << "output = " << Quote(g.output) << "\n";
    o << "terms = " << List(g.terms) << "\n";
    o << "bounds = " << BoundsText(g.bounds) << "\n";
    o << "clip_to_universe = " << B(g.clip_to_universe) << "\n";
  }
  for (const PipelineGene& g : c.pipeline_genes) {
    o << "\n[[tunable.pipeline]]\nname = " << Quote(g.name) << "\nlower = " << F(g.lower) << "\nupper = " << F(g.upper)
      << "\n";
  }
  sim::WriteRobotTables(o, RobotOf(c));
  o << "\n[fitness]\naggregate = " << Quote(ToString(c.fitness.aggregate)) << "\ncvar_alpha = " << F(c.fitness.cvar_alpha)
    << "\nsensor_noise = " << B(c.fitness.sensor_noise) << "\n";
  if (!c.fitness.objectives.empty()) {  // written only when set: resolved files of older runs stay the same
    o << "objectives = [";
    for (std::size_t i = 0; i < c.fitness.objectives.size(); ++i) o << (i ? ", " : "") << Quote(ToString(c.fitness.objectives[i]));
    o << "]\n";
  }
  base::WriteTable(o, CostWeightsSchema(), c.fitness.weights);
  const opt::MemeticOptions& m = c.optimizer;
  o << "\n[optimizer]\nmethod = " << Quote(opt::ToString(m.method)) << "\nrefine_every = " << m.refine_every
    << "\nrefine_at_end = " << B(m.refine_at_end) << "\nseed_with_template = " << B(c.seed_with_template) << "\n";
  opt::WriteAlgorithmTables(o, m);
  base::WriteTable(o, opt::NloptOptionsSchema(), m.nlopt);
  base::WriteTable(o, opt::StoppingOptionsSchema(), m.stopping);
  o << "\n[report]\ntrajectories = " << c.report_trajectories << "\n";
  base::WriteTable(o, opt::IslandOptionsSchema(), c.islands);
  return o.str();
}

}  // namespace flctune::apps
