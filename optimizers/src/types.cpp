#include "flctune/optimizers/types.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "flctune/base/schema.hpp"
#include "common.hpp"

namespace flctune::opt {

const base::Schema<StoppingOptions>& StoppingOptionsSchema() {
  using S = StoppingOptions;
  using namespace base;
  static const Schema<S> s{
      "budget",
      "StoppingOptions",
      {Integer<S>("generations", &S::max_generations, AtLeast(0), "generations at most").Member("max_generations"),
       Count<S>("evaluations", &S::max_evaluations, "objective evaluations at most; 0 = unlimited")
           .Member("max_evaluations"),
       Number<S>("wall_time_s", &S::max_wall_time_s, "s", AtLeast(0).Finite().Note("0 = off"), "wall time at most")
           .Member("max_wall_time_s"),
       Integer<S>("stagnation_generations", &S::stagnation_generations, AtLeast(0).Note("0 = off"),
                  "stop when the best improved by <= stagnation_tolerance over this many generations"),
       Number<S>("stagnation_tolerance", &S::stagnation_tolerance, "", AtLeast(0).Finite(), "see stagnation_generations"),
       Number<S>("target_cost", &S::target_f, "", Any().OrInfinite().Note("-inf = off"), "stop when the best cost is <= this")
           .Member("target_f")},
      {}};
  return s;
}

std::optional<std::string> Validate(const StoppingOptions& s) { return StoppingOptionsSchema().Validate(s); }

namespace {
constexpr const char* kTerminationNames[] = {"converged",  "max_generations", "max_evaluations", "max_wall_time",
                                             "stagnation", "user_stop",       "local_converged", "failure"};
constexpr const char* kMethodNames[] = {"ga", "pso", "ga+nlopt", "pso+nlopt", "cmaes", "cmaes+nlopt", "nsga2"};
constexpr int kMethods = static_cast<int>(sizeof kMethodNames / sizeof kMethodNames[0]);
}  // namespace

std::string ToString(Termination t) { return kTerminationNames[static_cast<int>(t)]; }
std::optional<Termination> TerminationFromString(const std::string& s) {
  for (int i = 0; i < 8; ++i) {
    if (s == kTerminationNames[i]) return static_cast<Termination>(i);
  }
  return std::nullopt;
}
std::string ToString(Method m) { return kMethodNames[static_cast<int>(m)]; }
std::optional<Method> MethodFromString(const std::string& s) {
  for (int i = 0; i < kMethods; ++i) {
    if (s == kMethodNames[i]) return static_cast<Method>(i);
  }
  return std::nullopt;
}

std::string GlobalAlgorithm(Method m) {
  const std::string name = ToString(m);
  return name.substr(0, name.find('+'));
}
bool UsesNlopt(Method m) { return ToString(m).find("+nlopt") != std::string::npos; }

bool Summary::IsSolutionUsable() const {
  return !best_x.empty() && std::isfinite(best_f);
}

std::string Summary::Brief() const {
  char line[512];
  std::snprintf(line, sizeof line, "%s: %s, best_f %.9g (initial %.9g), %llu evaluations (%llu non-finite), %d generations, %.3f s",
                method.empty() ? "optimizer" : method.c_str(), ToString(termination).c_str(), best_f, initial_f,
                static_cast<unsigned long long>(evaluations), static_cast<unsigned long long>(nonfinite_evaluations),
                generations, total_time_s);
  return line;
}

std::string Summary::Full() const {
  std::ostringstream os;
  os << Brief() << "\n" << "termination: " << ToString(termination) << ": " << message << "\n"
     << "seed: " << seed << "\n";
  os << "gen        best_f          mean_f           std_f   diversity   evaluations  elapsed_s\n";
  char line[256];
  for (const auto& r : history) {
    std::snprintf(line, sizeof line, "%4d %14.7g %15.7g %15.7g %11.4g %13llu %10.3f\n", r.generation, r.best_f,
                  r.mean_f, r.std_f, r.diversity, static_cast<unsigned long long>(r.evaluations), r.elapsed_s);
    os << line;
  }
  return os.str();
}

namespace internal {
nlohmann::json RecordsToJson(const std::vector<GenerationRecord>& records) {
  // Columns, not objects: a long run has thousands of records.
  nlohmann::json j;
  std::vector<int> gen;
  std::vector<double> best, mean, sd, div, elapsed;
  std::vector<std::uint64_t> evals, nonfinite;
  for (const auto& r : records) {
    gen.push_back(r.generation);
    best.push_back(r.best_f);
    mean.push_back(r.mean_f);
    sd.push_back(r.std_f);
    div.push_back(r.diversity);
    evals.push_back(r.evaluations);
    nonfinite.push_back(r.nonfinite_evaluations);
    elapsed.push_back(r.elapsed_s);
  }
  j["generation"] = gen;
  j["best_f"] = EncodeDoubles(best);
  j["mean_f"] = EncodeDoubles(mean);
  j["std_f"] = EncodeDoubles(sd);
  j["diversity"] = EncodeDoubles(div);
  j["evaluations"] = evals;
  j["nonfinite_evaluations"] = nonfinite;
  j["elapsed_s"] = EncodeDoubles(elapsed);
  return j;
}

std::vector<GenerationRecord> RecordsFromJson(const nlohmann::json& j) {
  const std::string owner = "history";
  const auto gen = Get<std::vector<int>>(j, "generation", owner);
  const auto best = DecodeDoubles(Field(j, "best_f", owner), "history.best_f");
  const auto mean = DecodeDoubles(Field(j, "mean_f", owner), "history.mean_f");
  const auto sd = DecodeDoubles(Field(j, "std_f", owner), "history.std_f");
  const auto div = DecodeDoubles(Field(j, "diversity", owner), "history.diversity");
  const auto evals = Get<std::vector<std::uint64_t>>(j, "evaluations", owner);
  const auto nonfinite = Get<std::vector<std::uint64_t>>(j, "nonfinite_evaluations", owner);
  const auto elapsed = DecodeDoubles(Field(j, "elapsed_s", owner), "history.elapsed_s");
  const std::size_t n = gen.size();
  if (best.size() != n || mean.size() != n || sd.size() != n || div.size() != n || evals.size() != n ||
      nonfinite.size() != n || elapsed.size() != n) {
    throw std::invalid_argument("history: columns have different lengths");
  }
  std::vector<GenerationRecord> records(n);
  for (std::size_t i = 0; i < n; ++i) {
    records[i] = GenerationRecord{gen[i], best[i], mean[i], sd[i], div[i], evals[i], nonfinite[i], elapsed[i]};
  }
  return records;
}

bool SameRecords(const std::vector<GenerationRecord>& a, const std::vector<GenerationRecord>& b) {
  if (a.size() != b.size()) return false;
  auto same = [](double x, double y) { return x == y || (std::isnan(x) && std::isnan(y)); };
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i].generation != b[i].generation || !same(a[i].best_f, b[i].best_f) || !same(a[i].mean_f, b[i].mean_f) ||
        !same(a[i].std_f, b[i].std_f) || !same(a[i].diversity, b[i].diversity) ||
        a[i].evaluations != b[i].evaluations || a[i].nonfinite_evaluations != b[i].nonfinite_evaluations) {
      return false;
    }
  }
  return true;
}

bool SameBits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](double p, double q) {
           return p == q || (std::isnan(p) && std::isnan(q));
         });
}

void StateHeaderToJson(nlohmann::json& j, const char* format, const Bounds& bounds) {
  j["format"] = format;
  j["version"] = 1;
  j["bounds"] = {{"lower", EncodeDoubles(bounds.lower)}, {"upper", EncodeDoubles(bounds.upper)}};
}

Bounds StateHeaderFromJson(const nlohmann::json& j, const char* format, const std::string& owner) {
  const std::string found = Get<std::string>(j, "format", owner);
  if (found != format) {
    throw std::invalid_argument(owner + ": format is '" + found + "'; expected '" + format + "'");
  }
  if (Get<int>(j, "version", owner) != 1) throw std::invalid_argument(owner + ": unsupported version");
  const nlohmann::json& b = Field(j, "bounds", owner);
  return Bounds{DecodeDoubles(Field(b, "lower", owner + ".bounds"), owner + ".bounds.lower"),
                DecodeDoubles(Field(b, "upper", owner + ".bounds"), owner + ".bounds.upper")};
}

void ProgressToJson(nlohmann::json& j, const RunProgress& p, std::size_t history_from) {
  j["generation"] = p.generation;
  j["best_x"] = EncodeDoubles(p.best_x);
  j["best_f"] = EncodeDouble(p.best_f);
  j["evaluations"] = p.evaluations;
  j["nonfinite_evaluations"] = p.nonfinite;
  if (history_from == 0) {
    j["history"] = RecordsToJson(p.history);
  } else {
    const std::size_t from = std::min(history_from, p.history.size());
    j["history_from"] = from;
    j["history"] = RecordsToJson(std::vector<GenerationRecord>(p.history.begin() + static_cast<std::ptrdiff_t>(from),
                                                               p.history.end()));
  }
}

RunProgress ProgressFromJson(const nlohmann::json& j, const std::string& owner,
                             const std::vector<GenerationRecord>& earlier) {
  RunProgress p;
  p.generation = Get<int>(j, "generation", owner);
  p.best_x = DecodeDoubles(Field(j, "best_x", owner), owner + ".best_x");
  p.best_f = GetDouble(j, "best_f", owner);
  p.evaluations = Get<std::uint64_t>(j, "evaluations", owner);
  p.nonfinite = Get<std::uint64_t>(j, "nonfinite_evaluations", owner);
  const std::size_t from = j.contains("history_from") ? Get<std::size_t>(j, "history_from", owner) : 0;
  if (earlier.size() != from) {
    throw std::invalid_argument(owner + ": the history starts at record " + std::to_string(from) + ", and " +
                                std::to_string(earlier.size()) + " earlier records were given");
  }
  p.history = earlier;
  for (const GenerationRecord& r : RecordsFromJson(Field(j, "history", owner))) p.history.push_back(r);
  if (p.generation >= 0 && p.history.size() != static_cast<std::size_t>(p.generation + 1)) {
    throw std::invalid_argument(owner + ": history has " + std::to_string(p.history.size()) + " records for generation " +
                                std::to_string(p.generation));
  }
  return p;
}

bool SameProgress(const RunProgress& a, const RunProgress& b) {
  return a.generation == b.generation && a.evaluations == b.evaluations && a.nonfinite == b.nonfinite &&
         SameBits(a.best_x, b.best_x) && a.best_f == b.best_f && SameRecords(a.history, b.history);
}
}  // namespace internal

}  // namespace flctune::opt
