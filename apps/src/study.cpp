// RunStudy (study.hpp): campaigns, pilot, evaluation, each step resumable.
#include "flctune/apps/study.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <stdexcept>

#include "flctune/apps/campaign.hpp"
#include "flctune/apps/controller_file.hpp"
#include "flctune/apps/objective.hpp"
#include "flctune/apps/statistics.hpp"
#include "flctune/base/atomic_file.hpp"
#include "flctune/optimizers/checkpoint.hpp"
#include "flctune/sim/episode.hpp"
#include "flctune/sim/robot_config.hpp"
#include "flctune/sim/scenario_set.hpp"
#include "study_internal.hpp"

namespace flctune::apps {

namespace fs = std::filesystem;
using namespace study_internal;

namespace study_internal {

std::vector<std::string> SizedSpecs(const std::vector<std::string>& specs, int count) {
  std::vector<std::string> out;
  const int n = static_cast<int>(specs.size());
  for (int k = 0; k < n; ++k) {
    const int share = count / n + (k < count % n ? 1 : 0);
    if (share > 0) out.push_back(SizedSpec(specs[k], share));
  }
  return out;
}

std::vector<sim::Scenario> LoadFamilySet(const StudyConfig& study, const StudyFamily& family,
                                         const std::vector<std::string>& specs, int count) {
  sim::LoadOptions lo;
  const CampaignConfig& first = study.campaigns.front().config;
  lo.robot_radius_m = first.robot_radius_m;
  lo.resolution_m = first.grid_resolution_m;
  lo.base_dir = study.base_dir;
  std::vector<sim::Scenario> out;
  if (!family.resizable) {
    std::string spec = specs.front();
    // A TOML set resolves against the study's folder like a shorthand's paths.
    if (spec.find(':') == std::string::npos && fs::path(spec).is_relative()) {
      spec = (fs::path(study.base_dir) / spec).lexically_normal().string();
    }
    return sim::LoadScenarioSet(spec, lo);
  }
  for (const std::string& spec : SizedSpecs(specs, count)) {
    std::vector<sim::Scenario> part = sim::LoadScenarioSet(spec, lo);
    out.insert(out.end(), std::make_move_iterator(part.begin()), std::make_move_iterator(part.end()));
  }
  return out;
}

void CheckStudyScenarios(const StudyConfig& study) {
  // Every scenario any campaign trains or validates on, by name, and where.
  std::map<std::string, std::string> seen;
  for (const StudyCampaign& c : study.campaigns) {
    std::unique_ptr<CampaignInputs> inputs;
    try {
      inputs = std::make_unique<CampaignInputs>(PrepareCampaign(c.config));
    } catch (const std::exception& e) {
      throw ParseError(study.file, c.line, std::string("campaign '") + c.label + "': " + e.what());
    }
    const CampaignInputs& in = *inputs;
    for (const sim::Scenario& s : in.train) seen.emplace(s.name, "campaign '" + c.label + "' training set");
    for (const sim::Scenario& s : in.validation) seen.emplace(s.name, "campaign '" + c.label + "' validation set");
  }
  std::vector<ControllerFile> fixed_controllers;  // templates and references: checked on every family
  for (const StudyCampaign& c : study.campaigns) fixed_controllers.push_back(LoadControllerFile(c.config.template_path));
  for (const StudyReference& r : study.references) fixed_controllers.push_back(LoadControllerFile(r.path));
  const sim::RobotDef& robot = study.campaigns.front().config.robot;
  for (const StudyFamily& f : study.families) {
    std::vector<sim::Scenario> test, pilot;
    try {
      test = LoadFamilySet(study, f, f.test, f.max_count);
      if (f.resizable) pilot = LoadFamilySet(study, f, f.pilot, study.pilot_count);
    } catch (const std::exception& e) {
      throw ParseError(study.file, f.line, "family '" + f.name + "': " + e.what());
    }
    if (test.empty()) throw ParseError(study.file, f.line, "family '" + f.name + "': empty test set");
    std::set<std::string> test_names;
    for (const sim::Scenario& s : test) {
      test_names.insert(s.name);
      const auto it = seen.find(s.name);
      if (it != seen.end()) {
        throw ParseError(study.file, f.line,
                         "family '" + f.name + "': scenario '" + s.name + "' is also in the " + it->second +
                             "; a held-out family must share no scenario with any training or validation set "
                             "(pick generator seeds of its own)");
      }
    }
    for (const sim::Scenario& s : pilot) {
      if (test_names.count(s.name) || seen.count(s.name)) {
        throw ParseError(study.file, f.line,
                         "family '" + f.name + "': pilot scenario '" + s.name +
                             "' is also in the test set or a campaign's sets; the pilot needs seeds of its own");
      }
    }
    for (const ControllerFile& c : fixed_controllers) {
      try {
        CheckControllerOnScenarios(c, test, robot);
      } catch (const std::exception& e) {
        throw ParseError(study.file, f.line, "family '" + f.name + "': " + e.what());
      }
    }
  }
}

nlohmann::json FamilyToJson(const FamilyData& f) {
  nlohmann::json rows = nlohmann::json::array();
  for (const EpisodeRow& r : f.rows) {
    nlohmann::json costs = nlohmann::json::array();
    for (const auto& c : r.costs) costs.push_back(opt::EncodeDoubles(c));
    rows.push_back({{"label", r.label},
                    {"kind", r.kind},
                    {"campaign", r.campaign},
                    {"seed", r.seed},
                    {"template", r.template_label},
                    {"outcome", r.outcome},
                    {"time_s", opt::EncodeDoubles(r.time_s)},
                    {"costs", costs}});
  }
  return {{"format", "flctune-study-family"}, {"version", 1}, {"name", f.name},
          {"specs", f.specs},                 {"episodes", f.episodes}, {"rows", rows}};
}

FamilyData FamilyFromJson(const nlohmann::json& j, const std::string& file) {
  try {
    if (j.at("format").get<std::string>() != "flctune-study-family") throw std::runtime_error("not a study family file");
    FamilyData f;
    f.name = j.at("name").get<std::string>();
    f.specs = j.at("specs").get<std::vector<std::string>>();
    f.episodes = j.at("episodes").get<std::size_t>();
    for (const auto& r : j.at("rows")) {
      EpisodeRow row;
      row.label = r.at("label").get<std::string>();
      row.kind = r.at("kind").get<std::string>();
      row.campaign = r.at("campaign").get<std::string>();
      row.seed = r.at("seed").get<std::uint64_t>();
      row.template_label = r.at("template").get<std::string>();
      row.outcome = r.at("outcome").get<std::vector<int>>();
      row.time_s = opt::DecodeDoubles(r.at("time_s"), "time_s");
      for (const auto& c : r.at("costs")) row.costs.push_back(opt::DecodeDoubles(c, "costs"));
      if (row.outcome.size() != f.episodes || row.time_s.size() != f.episodes) throw std::runtime_error("row sizes differ");
      f.rows.push_back(std::move(row));
    }
    return f;
  } catch (const std::exception& e) {
    throw std::runtime_error(file + ": " + e.what() + " (delete the file to recompute it)");
  }
}

nlohmann::json PlanToJson(const PowerPlan& p) {
  return {{"resizable", p.resizable},
          {"pilot_episodes", p.pilot_episodes},
          {"discordance", opt::EncodeDouble(p.discordance)},
          {"discordance_pair", p.discordance_pair},
          {"planning_alpha", opt::EncodeDouble(p.planning_alpha)},
          {"required", p.required},
          {"count", p.count}};
}

PowerPlan PlanFromJson(const nlohmann::json& j) {
  PowerPlan p;
  p.resizable = j.at("resizable").get<bool>();
  p.pilot_episodes = j.at("pilot_episodes").get<std::size_t>();
  p.discordance = opt::DecodeDouble(j.at("discordance").get<std::string>(), "discordance");
  p.discordance_pair = j.at("discordance_pair").get<std::string>();
  p.planning_alpha = opt::DecodeDouble(j.at("planning_alpha").get<std::string>(), "planning_alpha");
  p.required = j.at("required").get<long>();
  p.count = j.at("count").get<int>();
  return p;
}

}  // namespace study_internal

namespace {

// One controller of the study, ready to run.
struct StudyController {
  EpisodeRow row;  // label, kind, campaign, seed (results empty)
  ControllerFile file;
  int template_index = -1;  // tuned: index of its template controller
};

std::string RunDirName(const std::string& label, std::uint64_t seed) {
  return label + "-seed" + std::to_string(seed);
}

nlohmann::json ReadJson(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw std::runtime_error(p.string() + ": cannot read");
  try {
    return nlohmann::json::parse(in);
  } catch (const std::exception& e) {
    throw std::runtime_error(p.string() + ": " + e.what() + " (delete the file to recompute it)");
  }
}

std::string Fingerprint(const StudyConfig& s) {
  std::string f = s.text + "\n--- seeds";
  for (std::uint64_t seed : s.seeds) f += " " + std::to_string(seed);  // --seeds may override the file's
  for (const StudyCampaign& c : s.campaigns) f += "\n--- " + c.label + "\n" + WriteResolvedCampaign(c.config, false);
  return f;
}

void PrepareStudyDirectory(const StudyConfig& s, const StudyOptions& o) {
  const fs::path dir(o.out_dir);
  const fs::path state = dir / "study_state.json";
  if (o.resume) {
    if (!fs::exists(state)) {
      throw std::runtime_error(o.out_dir + ": no study to resume (study_state.json missing); run without --resume");
    }
    const nlohmann::json j = ReadJson(state);
    const bool same = j.is_object() && j.contains("fingerprint") && j.at("fingerprint").is_string() &&
                      j.at("fingerprint").get<std::string>() == Fingerprint(s);  // value() throws on a wrong type
    if (!same) {
      throw std::runtime_error(o.out_dir + ": the study or one of its campaigns changed since this directory was "
                               "started; resume with the same files, or start afresh with --force");
    }
    return;
  }
  if (fs::exists(dir)) {
    if (!o.force) throw std::runtime_error(o.out_dir + ": exists; --resume to continue the study, --force to replace it");
    fs::remove_all(dir);
  }
  const fs::path parent = fs::absolute(dir).parent_path();
  if (!fs::is_directory(parent)) throw std::runtime_error(o.out_dir + ": parent directory does not exist");
  // Created under a temporary name, so a directory named DIR always holds
  // its state file.
  const fs::path tmp = parent / (dir.filename().string() + ".tmp-study");
  fs::remove_all(tmp);
  fs::create_directories(tmp);
  WriteFileAtomic((tmp / "study.toml").string(), s.text);
  WriteFileAtomic((tmp / "study_state.json").string(),
                  nlohmann::json{{"format", "flctune-study-state"}, {"version", 1}, {"fingerprint", Fingerprint(s)}}.dump(1) + "\n");
  fs::rename(tmp, dir);
}

bool Stopped(const StudyOptions& o) { return o.stop && o.stop->load(); }

void Say(const StudyOptions& o, const std::string& line) {
  if (o.status) o.status(line);
}

// Step 1: every campaign x seed; returns false when interrupted.
bool RunCampaigns(const StudyConfig& s, const StudyOptions& o, std::vector<StudyController>& tuned) {
  const fs::path root = fs::path(o.out_dir) / "campaigns";
  fs::create_directories(root);
  for (const StudyCampaign& c : s.campaigns) {
    for (std::uint64_t seed : s.seeds) {
      const fs::path run = root / RunDirName(c.label, seed);
      const std::string name = c.label + " seed " + std::to_string(seed);
      if (!fs::exists(run / "summary.json")) {
        CampaignOverrides ov;
        ov.has_seed = true;
        ov.seed = seed;
        ov.has_threads = true;
        ov.threads = s.threads;
        const CampaignConfig config = LoadCampaign(c.path, ov);
        const CampaignInputs inputs = PrepareCampaign(config);
        TuneOptions to;
        to.out_dir = run.string();
        to.resume = fs::exists(run / "checkpoint.json");
        to.force = !to.resume;  // a directory without a checkpoint holds no work yet
        to.stop = o.stop;
        to.status = [&](const std::string& line) { Say(o, name + ": " + line); };
        int last_reported = -1;
        to.progress = [&](const TuneProgress& p) {
          if (p.generation / 10 != last_reported / 10 || p.generation == p.max_generations) {
            last_reported = p.generation;
            char buf[160];
            std::snprintf(buf, sizeof buf, "%s: generation %d/%d, best %.4f, validation best %.4f", name.c_str(),
                          p.generation, p.max_generations, p.best, p.validation_best);
            Say(o, buf);
          }
        };
        Say(o, name + (to.resume ? ": resuming" : ": tuning"));
        const TuneResult r = RunCampaign(config, inputs, to);
        if (r.status == TuneStatus::kInterrupted) return false;
      } else {
        Say(o, name + ": finished earlier, reused");
      }
      StudyController t;
      t.row.label = c.label + "/s" + std::to_string(seed);
      t.row.kind = "tuned";
      t.row.campaign = c.label;
      t.row.seed = seed;
      t.file = LoadControllerFile((run / "best_controller.toml").string());
      tuned.push_back(std::move(t));
      if (Stopped(o)) return false;
    }
  }
  return true;
}

// Runs every controller on `scenarios`: one row each (costs under every
// campaign's weights).
std::vector<EpisodeRow> Evaluate(const StudyConfig& s, const std::vector<StudyController>& controllers,
                                 const std::vector<sim::Scenario>& scenarios, const StudyOptions& o,
                                 const std::string& what) {
  const CampaignConfig& first = s.campaigns.front().config;
  sim::RobotConfig rc;
  rc.robot = first.robot;
  rc.sensor = first.sensor;
  rc.world = first.world;
  rc.odometry = first.odometry;
  std::vector<sim::ControllerFactory> factories;
  for (const StudyController& c : controllers) factories.push_back(MakeControllerFactory(c.file, rc));
  sim::BatchOptions bo;
  bo.threads = s.threads;
  bo.noise_seed = s.evaluation_seed;
  bo.sensor_noise = s.noise;
  bo.world = first.world;
  bo.odometry = first.odometry;
  bo.progress = [&](std::size_t done, std::size_t total) {
    const std::size_t step = std::max<std::size_t>(1, total / 10);
    if (done % step == 0 || done == total) {
      Say(o, what + ": episodes " + std::to_string(done) + " / " + std::to_string(total));
    }
  };
  const std::vector<sim::EpisodeResult> results = sim::RunBatch(factories, scenarios, rc.robot, rc.sensor, bo);
  std::vector<EpisodeRow> rows;
  const std::size_t ns = scenarios.size();
  for (std::size_t k = 0; k < controllers.size(); ++k) {
    EpisodeRow row = controllers[k].row;
    row.costs.assign(s.campaigns.size(), {});
    for (std::size_t i = 0; i < ns; ++i) {
      const sim::EpisodeResult& e = results[k * ns + i];
      row.outcome.push_back(static_cast<int>(e.outcome));
      row.time_s.push_back(e.time_s);
      for (std::size_t w = 0; w < s.campaigns.size(); ++w) {
        row.costs[w].push_back(EpisodeCost(e, scenarios[i], rc.robot, s.campaigns[w].config.fitness.weights).total);
      }
    }
    rows.push_back(std::move(row));
  }
  return rows;
}

bool Succeeded(int outcome) { return outcome == static_cast<int>(sim::Outcome::kSuccess); }

double Discordance(const EpisodeRow& a, const EpisodeRow& b) {
  std::size_t d = 0;
  for (std::size_t i = 0; i < a.outcome.size(); ++i) d += Succeeded(a.outcome[i]) != Succeeded(b.outcome[i]);
  return a.outcome.empty() ? 0.0 : static_cast<double>(d) / static_cast<double>(a.outcome.size());
}

}  // namespace

StudyResult RunStudy(const StudyConfig& s, const StudyOptions& o) {
  PrepareStudyDirectory(s, o);
  const fs::path dir(o.out_dir);
  StudyResult result;

  std::vector<StudyController> controllers;
  if (!RunCampaigns(s, o, controllers)) {
    result.status = StudyStatus::kInterrupted;
    return result;
  }
  const std::size_t tuned_count = controllers.size();
  // Templates (one per distinct file), then references.
  std::map<std::string, int> template_of_path;
  std::vector<int> template_of_campaign;
  for (const StudyCampaign& c : s.campaigns) {
    const std::string path = fs::absolute(c.config.template_path).lexically_normal().string();
    auto it = template_of_path.find(path);
    if (it == template_of_path.end()) {
      StudyController t;
      t.row.kind = "template";
      t.row.campaign = c.label;
      t.file = LoadControllerFile(path);
      t.row.label = fs::path(path).stem().string();
      for (const StudyController& other : controllers) {
        if (other.row.label == t.row.label) t.row.label += "(" + c.label + ")";
      }
      it = template_of_path.emplace(path, static_cast<int>(controllers.size())).first;
      controllers.push_back(std::move(t));
    }
    template_of_campaign.push_back(it->second);
  }
  for (std::size_t k = 0; k < tuned_count; ++k) {
    for (std::size_t c = 0; c < s.campaigns.size(); ++c) {
      if (s.campaigns[c].label == controllers[k].row.campaign) {
        controllers[k].template_index = template_of_campaign[c];
        controllers[k].row.template_label = controllers[static_cast<std::size_t>(template_of_campaign[c])].row.label;
      }
    }
  }
  for (const StudyReference& r : s.references) {
    StudyController t;
    t.row.label = r.label;
    t.row.kind = "reference";
    t.file = LoadControllerFile(r.path);
    controllers.push_back(std::move(t));
  }
  // Tests: every family x tuned x (its template + every reference) x 2.
  const int tests_planned =
      static_cast<int>(s.families.size() * tuned_count * (1 + s.references.size()) * 2);

  fs::create_directories(dir / "pilot");
  fs::create_directories(dir / "families");
  std::vector<PowerPlan> plans;
  std::vector<FamilyData> families;
  for (const StudyFamily& f : s.families) {
    // Step 2: the pilot and the size of the test set.
    const fs::path plan_file = dir / "pilot" / (f.name + ".json");
    PowerPlan plan;
    if (fs::exists(plan_file)) {
      plan = PlanFromJson(ReadJson(plan_file));
    } else if (f.resizable) {
      // Tuned controllers and their templates (the pairs the plan is for).
      const std::vector<StudyController> pilot_controllers(controllers.begin(),
                                                           controllers.end() - static_cast<long>(s.references.size()));
      const std::vector<sim::Scenario> pilot = LoadFamilySet(s, f, f.pilot, s.pilot_count);
      Say(o, "family " + f.name + ": pilot of " + std::to_string(pilot.size()) + " episodes");
      const std::vector<EpisodeRow> rows = Evaluate(s, pilot_controllers, pilot, o, "pilot " + f.name);
      plan.resizable = true;
      plan.pilot_episodes = pilot.size();
      for (std::size_t k = 0; k < tuned_count; ++k) {
        const EpisodeRow& t = rows[k];
        const EpisodeRow& h = rows[static_cast<std::size_t>(controllers[k].template_index)];
        const double d = Discordance(t, h);
        if (d > plan.discordance || plan.discordance_pair.empty()) {
          plan.discordance = d;
          plan.discordance_pair = t.label + " vs " + h.label;
        }
      }
      plan.planning_alpha = s.alpha / std::max(1, tests_planned);
      plan.required = McNemarSampleSize(plan.discordance, s.difference, plan.planning_alpha, s.power);
      plan.count = static_cast<int>(std::clamp<long>(plan.required, f.min_count, f.max_count));
      WriteFileAtomic(plan_file.string(), PlanToJson(plan).dump(1) + "\n");
      if (Stopped(o)) {
        result.status = StudyStatus::kInterrupted;
        return result;
      }
    } else {
      plan.resizable = false;
      plan.planning_alpha = s.alpha / std::max(1, tests_planned);
      plan.count = 0;  // set from the fixed set below
    }
    // Step 3: the test set.
    const fs::path family_file = dir / "families" / (f.name + ".json");
    FamilyData data;
    if (fs::exists(family_file)) {
      data = FamilyFromJson(ReadJson(family_file), family_file.string());
    } else {
      const std::vector<sim::Scenario> test = LoadFamilySet(s, f, f.test, plan.count);
      Say(o, "family " + f.name + ": " + std::to_string(test.size()) + " episodes x " +
                 std::to_string(controllers.size()) + " controllers");
      data.name = f.name;
      data.specs = f.test;
      if (f.resizable) data.specs = SizedSpecs(f.test, plan.count);
      data.episodes = test.size();
      data.rows = Evaluate(s, controllers, test, o, "family " + f.name);
      WriteFileAtomic(family_file.string(), FamilyToJson(data).dump() + "\n");
    }
    if (!plan.resizable) plan.count = static_cast<int>(data.episodes);
    plans.push_back(plan);
    families.push_back(std::move(data));
    if (Stopped(o)) {
      result.status = StudyStatus::kInterrupted;
      return result;
    }
  }
  // Step 4: the report.
  const StudyOutputs out = MakeStudyOutputs(s, plans, families, tests_planned);
  for (const auto& [name, svg] : out.svgs) WriteFileAtomic((dir / name).string(), svg);
  WriteFileAtomic((dir / "study.json").string(), out.json.dump(1) + "\n");
  WriteFileAtomic((dir / "study.md").string(), out.markdown);
  result.markdown = out.markdown;
  result.json = out.json;
  return result;
}

}  // namespace flctune::apps
