// The navigation controller wrapper (see navigation.hpp).
#include "flctune/core/navigation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace flctune::core {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kPi = 3.141592653589793;

std::string Join(const std::vector<std::string>& items) {
  std::string out;
  for (const std::string& s : items) out += (out.empty() ? "" : ", ") + s;
  return out;
}

template <typename Variables>
std::string NamesOf(const Variables& vars) {
  std::vector<std::string> names;
  for (const auto& v : vars) names.push_back(v.name);
  return names.empty() ? "none" : Join(names);
}

double Clamp(double x, double limit) { return std::min(limit, std::max(-limit, x)); }
double ZeroIfNaN(double x) { return std::isnan(x) ? 0.0 : x; }

}  // namespace

const std::vector<std::string>& NavigationSchema::InputNames() {
  static const std::vector<std::string> names = {"goal_distance", "goal_heading",  "sector_left",
                                                 "sector_center", "sector_right", "obstacle_distance"};
  return names;
}

const std::vector<std::string>& NavigationSchema::OutputNames() {
  static const std::vector<std::string> names = {"tracking_v", "tracking_w", "avoid_v", "avoid_w", "fusion"};
  return names;
}

NavigationSchema NavigationSchema::Resolve(const Engine& engine) {
  NavigationSchema s;
  int* inputs[] = {&s.goal_distance, &s.goal_heading, &s.sector_left, &s.sector_center, &s.sector_right,
                   &s.obstacle_distance};
  int* outputs[] = {&s.tracking_v, &s.tracking_w, &s.avoid_v, &s.avoid_w, &s.fusion};
  std::vector<std::string> problems;
  for (std::size_t i = 0; i < InputNames().size(); ++i) {
    *inputs[i] = engine.FindInput(InputNames()[i]);
    if (*inputs[i] < 0) problems.push_back("no input variable '" + InputNames()[i] + "'");
  }
  for (std::size_t i = 0; i < OutputNames().size(); ++i) {
    *outputs[i] = engine.FindOutput(OutputNames()[i]);
    if (*outputs[i] < 0) problems.push_back("no output variable '" + OutputNames()[i] + "'");
  }
  if (!problems.empty()) {
    throw std::invalid_argument("navigation schema: engine '" + engine.name + "' has " + Join(problems) +
                                " (inputs: " + NamesOf(engine.inputs) + "; outputs: " + NamesOf(engine.outputs) + ")");
  }
  return s;
}

std::vector<std::string> NavigationOptions::Validate() const {
  std::vector<std::string> errors;
  auto check = [&errors](bool ok, const char* field, double value, const std::string& rule) {
    if (ok) return;
    std::ostringstream os;
    os << "NavigationOptions::" << field << " = " << value << "; must be " << rule;
    errors.push_back(os.str());
  };
  check(std::isfinite(min_range_m) && min_range_m > 0.0, "min_range_m", min_range_m, "finite and > 0");
  check(std::isfinite(max_range_m) && max_range_m > min_range_m, "max_range_m", max_range_m,
        "finite and > min_range_m");
  check(blind_spot_near_m >= min_range_m && blind_spot_near_m <= max_range_m, "blind_spot_near_m", blind_spot_near_m,
        "in [min_range_m, max_range_m]");
  check(blind_spot_memory_s >= 0.0 && std::isfinite(blind_spot_memory_s), "blind_spot_memory_s", blind_spot_memory_s,
        "finite and >= 0");
  check(std::isfinite(control_period_s) && control_period_s > 0.0, "control_period_s", control_period_s,
        "finite and > 0");
  check(std::isfinite(max_speed_mps) && max_speed_mps > 0.0, "max_speed_mps", max_speed_mps, "finite and > 0");
  check(std::isfinite(max_turn_rate_radps) && max_turn_rate_radps > 0.0, "max_turn_rate_radps", max_turn_rate_radps,
        "finite and > 0");
  return errors;
}

void NavigationScratch::Reset() {
  engine_.Reset();
  for (int k = 0; k < 4; ++k) {
    last_valid_m_[k] = kNaN;
    age_s_[k] = kInf;
    resolved_[k] = kNaN;
  }
}

NavigationController::NavigationController(const Engine& engine, NavigationOptions options)
    : options_(options) {
  const std::vector<std::string> errors = options_.Validate();
  if (!errors.empty()) {
    std::string message = "NavigationController: invalid options: ";
    for (std::size_t i = 0; i < errors.size(); ++i) message += (i ? "; " : "") + errors[i];
    throw std::invalid_argument(message);
  }
  schema_ = NavigationSchema::Resolve(engine);
  compiled_ = Compile(engine);
}

NavigationScratch NavigationController::MakeScratch() const {
  NavigationScratch s;
  s.engine_ = compiled_.MakeScratch();
  // Extra inputs of a richer engine stay NaN.
  s.inputs_.assign(static_cast<std::size_t>(compiled_.input_count()), kNaN);
  s.outputs_.assign(static_cast<std::size_t>(compiled_.output_count()), kNaN);
  s.Reset();
  return s;
}

double NavigationController::ResolveSensor(double reading, int k, NavigationScratch& s) const {
  if (!std::isnan(reading)) {
    s.last_valid_m_[k] = reading;
    s.age_s_[k] = 0.0;
    return reading;
  }
  s.age_s_[k] += options_.control_period_s;
  // Small slack so that "1 s at 30 Hz" includes the 30th step despite rounding.
  const bool recent = s.age_s_[k] <= options_.blind_spot_memory_s + 1e-9;
  const bool was_near = s.last_valid_m_[k] < options_.blind_spot_near_m;  // false for NaN
  return recent && was_near ? options_.min_range_m : options_.max_range_m;
}

NavigationOutputs NavigationController::Evaluate(const NavigationInputs& in, NavigationScratch& s) const {
  // 1. Sensor policy.
  const double left = ResolveSensor(in.sector_left_m, 0, s);
  const double center = ResolveSensor(in.sector_center_m, 1, s);
  const double right = ResolveSensor(in.sector_right_m, 2, s);
  const double own = ResolveSensor(in.obstacle_distance_m, 3, s);
  const double obstacle = options_.obstacle_includes_sectors ? std::min({own, left, center, right}) : own;
  s.resolved_[0] = left;
  s.resolved_[1] = center;
  s.resolved_[2] = right;
  s.resolved_[3] = obstacle;

  // 2. Goal inputs.
  const double distance = std::isfinite(in.goal_distance_m) ? in.goal_distance_m : 0.0;
  double heading = std::isfinite(in.goal_heading_rad) ? in.goal_heading_rad : 0.0;
  if (heading > kPi || heading < -kPi) heading = std::remainder(heading, 2.0 * kPi);

  // 3. The engine.
  double* x = s.inputs_.data();
  x[schema_.goal_distance] = distance;
  x[schema_.goal_heading] = heading;
  x[schema_.sector_left] = left;
  x[schema_.sector_center] = center;
  x[schema_.sector_right] = right;
  x[schema_.obstacle_distance] = obstacle;
  double* y = s.outputs_.data();
  compiled_.Evaluate(x, s.engine_, y);

  // 4. Fusion and limits.
  NavigationOutputs out;
  out.tracking_v = y[schema_.tracking_v];
  out.tracking_w = y[schema_.tracking_w];
  out.avoid_v = y[schema_.avoid_v];
  out.avoid_w = y[schema_.avoid_w];
  const double fusion = y[schema_.fusion];
  out.fusion = std::isnan(fusion) ? 0.0 : std::min(1.0, std::max(0.0, fusion));
  const double v = out.fusion * ZeroIfNaN(out.tracking_v) + (1.0 - out.fusion) * ZeroIfNaN(out.avoid_v);
  const double w = out.fusion * ZeroIfNaN(out.tracking_w) + (1.0 - out.fusion) * ZeroIfNaN(out.avoid_w);
  out.v_mps = Clamp(v, options_.max_speed_mps);
  out.w_radps = Clamp(w, options_.max_turn_rate_radps);
  return out;
}

}  // namespace flctune::core
