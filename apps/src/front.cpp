// The multi-objective campaign (front.hpp): NSGA-II on episode metrics, the
// front's controllers, front.csv, front.svg, report.md and summary.json.
#include "flctune/apps/front.hpp"

#include <cmath>
#include <sstream>

#include <nlohmann/json.hpp>

#include "campaign_internal.hpp"
#include "flctune/apps/controller_file.hpp"
#include "flctune/apps/report.hpp"
#include "flctune/apps/run_directory.hpp"
#include "flctune/base/error.hpp"
#include "flctune/core/formats.hpp"
#include "flctune/core/numbers.hpp"
#include "flctune/optimizers/checkpoint.hpp"
#include "flctune/optimizers/nsga2.hpp"

namespace flctune::apps {

namespace {

using namespace internal;


// Shortest exact text of v (reads back bit for bit).
std::string Exact(double v) { return core::FormatNumber(v); }

std::vector<std::string> SplitCsv(const std::string& line) {
  std::vector<std::string> out(1);
  for (char ch : line) {
    if (ch == ',') {
      out.emplace_back();
    } else if (ch != '\r') {
      out.back() += ch;
    }
  }
  return out;
}

// The metrics of genomes on a scenario set (natural values, metric order).
std::vector<std::vector<double>> Metrics(const NavigationObjective& objective, const opt::Batch& genomes,
                                         const std::vector<sim::Scenario>& scenarios, std::uint64_t noise_seed,
                                         const std::vector<EpisodeMetric>& metrics) {
  std::vector<sim::EpisodeResult> episodes;
  objective.Costs(genomes, scenarios, noise_seed, &episodes);
  const std::size_t s = scenarios.size();
  std::vector<std::vector<double>> out(genomes.size());
  for (std::size_t i = 0; i < genomes.size(); ++i) {
    const std::vector<sim::EpisodeResult> mine(episodes.begin() + static_cast<std::ptrdiff_t>(i * s),
                                               episodes.begin() + static_cast<std::ptrdiff_t>((i + 1) * s));
    for (EpisodeMetric m : metrics) out[i].push_back(MetricValue(m, mine, scenarios));
  }
  return out;
}

// True when `a` is at least as good as `b` on every metric.
bool AtLeastAsGood(const std::vector<double>& a, const std::vector<double>& b, const std::vector<EpisodeMetric>& metrics) {
  for (std::size_t j = 0; j < metrics.size(); ++j) {
    if (MinimisedValue(metrics[j], a[j]) > MinimisedValue(metrics[j], b[j])) return false;
  }
  return true;
}

struct FrontOutputs {
  FrontTable table;
  std::vector<std::vector<double>> test;  // per member
  std::vector<double> handmade_validation, handmade_test;
  std::vector<int> as_good_on_test;       // members at least as good as hand-made on every metric (test)
};

FrontOutputs EvaluateFront(const CampaignConfig& c, const CampaignInputs& in, const NavigationObjective& objective,
                           const std::vector<std::pair<opt::Genome, opt::ObjectiveVector>>& front,
                           const TuneOptions& options) {
  const std::vector<EpisodeMetric>& metrics = c.fitness.objectives;
  opt::Batch genomes;
  for (const auto& member : front) genomes.push_back(member.first);
  genomes.push_back(in.codec.template_genome());
  if (options.status) options.status("validating the front");
  const auto validation = Metrics(objective, genomes, in.validation, NoiseSeed(c.seed, NoisePurpose::kValidation), metrics);
  if (options.status) options.status("measuring the front and the hand-made controller on the test set");
  const auto test = Metrics(objective, genomes, in.test, NoiseSeed(c.seed, NoisePurpose::kTest), metrics);
  FrontOutputs out;
  for (const char* split : {"train_", "validation_", "test_"}) {
    for (EpisodeMetric m : metrics) out.table.objective_columns.push_back(split + std::string(ToString(m)));
  }
  out.table.gene_names = in.codec.names();
  for (std::size_t k = 0; k < front.size(); ++k) {
    FrontRow row;
    row.member = static_cast<int>(k);
    row.rules = "front/" + std::to_string(k) + ".fll";
    for (std::size_t j = 0; j < metrics.size(); ++j) row.objectives.push_back(MinimisedValue(metrics[j], front[k].second[j]));
    row.objectives.insert(row.objectives.end(), validation[k].begin(), validation[k].end());
    row.objectives.insert(row.objectives.end(), test[k].begin(), test[k].end());
    row.genes = front[k].first;
    out.table.rows.push_back(std::move(row));
    out.test.push_back(test[k]);
    if (AtLeastAsGood(test[k], test.back(), metrics)) out.as_good_on_test.push_back(static_cast<int>(k));
  }
  out.handmade_validation = validation.back();
  out.handmade_test = test.back();
  return out;
}

std::string ReportMarkdown(const CampaignConfig& c, const FrontOutputs& f, const TuneResult& r) {
  const std::vector<EpisodeMetric>& metrics = c.fitness.objectives;
  std::ostringstream o;
  o << "# Campaign '" << c.name << "': front of " << f.table.rows.size() << " controllers\n\n"
    << "NSGA-II on the training set (" << r.generations << " generations, " << r.evaluations
    << " training evaluations); the values below are measured once, at the end, on the validation and test sets.\n\n"
    << "![front](front.svg)\n\n| member |";
  for (EpisodeMetric m : metrics) o << " validation " << ToString(m) << " |";
  for (EpisodeMetric m : metrics) o << " test " << ToString(m) << " |";
  o << "\n|---|";
  for (std::size_t j = 0; j < 2 * metrics.size(); ++j) o << "---|";
  o << "\n";
  const std::size_t m = metrics.size();
  for (const FrontRow& row : f.table.rows) {
    o << "| " << row.member << " (" << row.rules << ") |";
    for (std::size_t j = m; j < 3 * m; ++j) o << " " << Exact(row.objectives[j]) << " |";
    o << "\n";
  }
  o << "| hand-made |";
  for (double v : f.handmade_validation) o << " " << Exact(v) << " |";
  for (double v : f.handmade_test) o << " " << Exact(v) << " |";
  o << "\n\nMembers at least as good as the hand-made controller on every objective on the test set: ";
  if (f.as_good_on_test.empty()) o << "none";
  for (std::size_t i = 0; i < f.as_good_on_test.size(); ++i) o << (i ? ", " : "") << f.as_good_on_test[i];
  o << ".\nEach member's controller is front/<k>.toml (`flctune compare` takes it like any controller).\n";
  return o.str();
}

void WriteFrontOutputs(const CampaignConfig& c, const CampaignInputs& in, const fs::path& dir, const FrontOutputs& f,
                       const TuneResult& r) {
  std::error_code ec;
  fs::create_directories(dir / "front", ec);
  for (const FrontRow& row : f.table.rows) {
    const std::string k = std::to_string(row.member);
    core::Engine engine = in.codec.Decode(row.genes);
    Write(dir / "front", k + ".fll", core::WriteRuleSet(engine, core::RuleSetFormat::kFll));
    Write(dir / "front", k + ".toml",
          WriteControllerToml("front member " + k + " of flctune campaign '" + c.name + "'", k + ".fll",
                              in.codec.DecodePipeline(row.genes)));
  }
  Write(dir, "front.csv", WriteFrontCsv(f.table));
  const std::vector<EpisodeMetric>& metrics = c.fitness.objectives;
  std::vector<std::vector<double>> points = f.test;
  std::vector<double> handmade = f.handmade_test;
  std::string x_label = std::string("test ") + ToString(metrics[0]), y_label = "member";
  if (metrics.size() == 1) {  // one objective: plot it against the member number
    for (std::size_t k = 0; k < points.size(); ++k) points[k].push_back(static_cast<double>(k));
    handmade.push_back(-1.0);
  } else {
    y_label = std::string("test ") + ToString(metrics[1]);
  }
  Write(dir, "front.svg", FrontSvg(points, handmade, x_label, y_label));
  Write(dir, "report.md", ReportMarkdown(c, f, r));
  nlohmann::json s;
  s["format"] = "flctune-front-summary";
  s["version"] = 1;
  s["campaign"] = c.name;
  s["method"] = "nsga2";
  s["termination"] = opt::ToString(r.summary.termination);
  s["generations"] = r.generations;
  s["training_evaluations"] = r.evaluations;
  s["total_s"] = r.total_s;
  nlohmann::json names = nlohmann::json::array();
  for (EpisodeMetric m : metrics) names.push_back(ToString(m));
  s["objectives"] = names;
  s["front_size"] = f.table.rows.size();
  s["handmade_validation"] = f.handmade_validation;
  s["handmade_test"] = f.handmade_test;
  s["members_as_good_as_handmade_on_test"] = f.as_good_on_test;
  Write(dir, "summary.json", s.dump(2) + "\n");
}

}  // namespace

std::string WriteFrontCsv(const FrontTable& t) {
  std::ostringstream o;
  o << "member,rules";
  for (const std::string& c : t.objective_columns) o << "," << c;
  for (const std::string& g : t.gene_names) o << ",g:" << g;
  o << "\n";
  for (const FrontRow& r : t.rows) {
    o << r.member << "," << r.rules;
    for (double v : r.objectives) o << "," << Exact(v);
    for (double v : r.genes) o << "," << Exact(v);
    o << "\n";
  }
  return o.str();
}

FrontTable ReadFrontCsv(const std::string& text, const std::string& file) {
  std::istringstream in(text);
  std::string line;
  int line_no = 0;
  FrontTable t;
  if (!std::getline(in, line)) throw ParseError(file, 1, "empty front file (expected a header 'member,rules,...')");
  ++line_no;
  const std::vector<std::string> header = SplitCsv(line);
  if (header.size() < 2 || header[0] != "member" || header[1] != "rules") {
    throw ParseError(file, 1, "the header must start with 'member,rules'");
  }
  for (std::size_t i = 2; i < header.size(); ++i) {
    if (header[i].rfind("g:", 0) == 0) {
      t.gene_names.push_back(header[i].substr(2));
    } else if (!t.gene_names.empty()) {
      throw ParseError(file, 1, "objective column '" + header[i] + "' after the gene columns");
    } else {
      t.objective_columns.push_back(header[i]);
    }
  }
  auto number = [&](const std::string& s, const std::string& column) {
    std::size_t used = 0;
    double v = 0.0;
    try {
      v = std::stod(s, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (s.empty() || used != s.size()) throw ParseError(file, line_no, column + ": '" + s + "' is not a number");
    return v;
  };
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty() || line == "\r") continue;
    const std::vector<std::string> cells = SplitCsv(line);
    if (cells.size() != header.size()) {
      throw ParseError(file, line_no, std::to_string(cells.size()) + " columns; the header has " +
                                          std::to_string(header.size()));
    }
    FrontRow row;
    const double member = number(cells[0], "member");
    if (member < 0 || member != std::floor(member)) throw ParseError(file, line_no, "member must be an integer >= 0");
    row.member = static_cast<int>(member);
    row.rules = cells[1];
    for (std::size_t i = 2; i < cells.size(); ++i) {
      const double v = number(cells[i], header[i]);
      (i < 2 + t.objective_columns.size() ? row.objectives : row.genes).push_back(v);
    }
    t.rows.push_back(std::move(row));
  }
  return t;
}

TuneResult RunFrontCampaign(const CampaignConfig& c, const CampaignInputs& in, const TuneOptions& options) {
  if (options.parallelism != Parallelism::kSingle) {
    throw std::runtime_error(c.file + ": method nsga2 with [fitness] objectives runs in one process "
                                      "(no --islands or --master-worker)");
  }
  const auto t0 = std::chrono::steady_clock::now();
  nlohmann::json checkpoint;
  RunDirectoryLock lock;  // held until the run returns
  const fs::path dir = PrepareRunDirectory(c, options, &checkpoint, lock);
  if (!checkpoint.is_null() && StringField(checkpoint, "kind") != "front") {
    throw std::runtime_error((dir / "checkpoint.json").string() + ": not a multi-objective run's checkpoint");
  }
  const NavigationObjective objective = MakeObjective(c, in);
  const std::vector<EpisodeMetric>& metrics = c.fitness.objectives;
  const std::string fingerprint = WriteResolvedCampaign(c, false);
  Bookkeeping book;
  opt::Nsga2State state = [&] {
    if (!checkpoint.is_null()) {
      book = ResumeBookkeeping(dir, checkpoint.at("campaign"));
      opt::Nsga2State resumed = opt::Nsga2State::FromJson(checkpoint.at("optimizer"), book.earlier_generations);
      book.earlier_generations = {};
      return resumed;
    }
    opt::Batch initial;
    if (c.seed_with_template) initial.push_back(in.codec.template_genome());
    return opt::Nsga2State::Start(objective.bounds(), c.optimizer.nsga2, initial);
  }();
  auto write_checkpoint = [&] {
    nlohmann::json j;
    j["format"] = kCheckpointFormat;
    j["version"] = kCheckpointVersion;
    j["kind"] = "front";
    j["fingerprint"] = fingerprint;
    j["method"] = "nsga2";
    j["generation"] = state.generation();
    j["evaluations"] = state.evaluations();
    WriteCampaignCheckpoint(dir, std::move(j), book, state.history(),
                            [&](std::size_t from) { return state.ToJson(from); });
  };
  // One training noise for every generation: NSGA-II keeps parents with the
  // values they were measured with, so all values must share one noise
  // realisation to be comparable (the scalar methods draw new noise per
  // generation and re-measure; validation and test use their own noise).
  const opt::MultiObjectiveFunction training = [&](const opt::Batch& batch, const opt::BatchContext&) {
    opt::MultiObjectiveResult r;
    const auto values =
        Metrics(objective, batch, in.train, NoiseSeed(c.seed, NoisePurpose::kTraining, 0), metrics);
    for (const auto& v : values) {
      for (std::size_t j = 0; j < metrics.size(); ++j) r.objectives.push_back(MinimisedValue(metrics[j], v[j]));
    }
    return r;
  };
  const std::uint64_t session_start_evals = state.started() ? state.evaluations() : 0;
  int session_generations = 0;
  const opt::Observer observer = [&](const opt::GenerationRecord& rec) {
    book.log.push_back(LogRow{rec.generation, rec.evaluations, rec.best_f, rec.mean_f, rec.std_f, kNaN, rec.elapsed_s});
    WriteLogCsv(dir, book.log);
    write_checkpoint();
    ++session_generations;
    if (options.progress) {
      options.progress(MakeProgress(c, rec.generation, rec.best_f, kNaN, rec.evaluations, session_start_evals,
                                    session_generations, t0));
    }
    return options.stop && options.stop->load() ? opt::Decision::kStop : opt::Decision::kContinue;
  };
  TuneResult result;
  result.run_dir = dir.string();
  if (!book.finished) {
    result.summary = opt::RunNsga2(training, state, c.optimizer.stopping, observer);
    result.generations = state.generation();
    result.evaluations = state.evaluations();
    if (result.summary.termination == opt::Termination::kUserStop) {
      result.status = TuneStatus::kInterrupted;
      result.total_s = Since(t0);
      return result;
    }
    if (result.summary.termination == opt::Termination::kFailure) {
      throw std::runtime_error("optimizer failed: " + result.summary.message);
    }
    book.finished = true;
    write_checkpoint();
  }
  result.generations = state.generation();
  result.evaluations = state.evaluations();
  const FrontOutputs f = EvaluateFront(c, in, objective, state.Front(), options);
  result.total_s = Since(t0);
  if (!f.table.rows.empty()) result.best_genome = f.table.rows.front().genes;
  WriteFrontOutputs(c, in, dir, f, result);
  std::ostringstream text;
  text << "front: " << f.table.rows.size() << " members (front.csv, front/<k>.toml); test set, hand-made:";
  for (std::size_t j = 0; j < metrics.size(); ++j) text << " " << ToString(metrics[j]) << " " << Exact(f.handmade_test[j]);
  text << "\nmembers at least as good as hand-made on every objective on the test set:";
  if (f.as_good_on_test.empty()) text << " none";
  for (int k : f.as_good_on_test) {
    text << "\n  " << k << ":";
    for (std::size_t j = 0; j < metrics.size(); ++j) {
      text << " " << ToString(metrics[j]) << " " << Exact(f.test[static_cast<std::size_t>(k)][j]);
    }
  }
  result.front_summary = text.str() + "\n";
  result.stats = objective.stats();
  return result;
}

}  // namespace flctune::apps
