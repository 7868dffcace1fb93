// C99 code from the compiled evaluator's arrays (export_c.hpp).
#include "flctune/core/export_c.hpp"

#include <cmath>
#include <cstdio>
#include <set>
#include <sstream>
#include <stdexcept>

#include "compiled_layout.hpp"
#include "export_c_runtime.hpp"
#include "flctune/core/compiled.hpp"
#include "flctune/core/membership.hpp"

namespace flctune::core {

namespace {

std::string Literal(double v) { return CLiteral(v); }

// For comments: a short decimal.
std::string Short(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

// A C comment cannot hold "*/".
std::string CommentSafe(std::string s) {
  for (std::size_t p = s.find("*/"); p != std::string::npos; p = s.find("*/")) s.replace(p, 2, "* /");
  return s;
}

std::string Upper(const std::string& s) {
  std::string out = s;
  for (char& c : out) c = static_cast<char>(c >= 'a' && c <= 'z' ? c - 'a' + 'A' : c);
  return out;
}

// A variable name as part of a C identifier (non-identifier characters -> _).
std::string Ident(const std::string& s) {
  std::string out;
  for (const char c : s) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
    out += ok ? c : '_';
  }
  return out;
}

std::string Unsupported(const std::string& what) {
  return "C export: " + what +
         " is not supported (supported: General activation, and-chains with conjunction Minimum or "
         "AlgebraicProduct, unhedged input propositions, Constant output terms with WeightedAverage or "
         "WeightedSum; input terms of every kind but Discrete and Linear)";
}

const char* const kUnits[] = {"m", "rad, + = goal to the left", "m", "m", "m", "m"};
const char* const kOutputUnits[] = {"m/s", "rad/s", "m/s", "rad/s", "1 = tracking only, 0 = avoidance only"};

}  // namespace

// Friend of CompiledEngine: reads its arrays, writes the C.
struct CSourceWriter {
  const Engine& engine;
  const CompiledEngine& ce;
  const NavigationController* nav;  // null: the engine alone
  std::string name;
  std::string origin;
  CStageCode stages;                // with nav only

  std::vector<std::string> enabled_block_names() const {
    std::vector<std::string> names;
    for (const RuleBlock& b : engine.rule_blocks) {
      if (b.enabled) names.push_back(b.name);
    }
    return names;
  }

  // Throws when the compiled engine uses anything the C path lacks.
  void CheckSupported() const {
    const std::vector<std::string> blocks = enabled_block_names();
    const std::size_t terms = ce.term_kind_.size();
    for (std::size_t b = 0; b < ce.blocks_.size(); ++b) {
      const CompiledEngine::Block& block = ce.blocks_[b];
      const std::string where = "block '" + blocks.at(b) + "'";
      if (block.activation.kind != ActivationKind::kGeneral) throw std::invalid_argument(Unsupported(where + ": an activation other than General"));
      for (int r = block.rule_begin; r < block.rule_end; ++r) {
        const CompiledEngine::CompiledRule& rule = ce.rules_[static_cast<std::size_t>(r)];
        const std::string at = where + ", rule " + std::to_string(r - block.rule_begin + 1);
        if (!rule.enabled) continue;
        if (!rule.chain) throw std::invalid_argument(Unsupported(at + ": an antecedent that is not one and-chain"));
        if (rule.chain_count > 1 && rule.chain_is_or) throw std::invalid_argument(Unsupported(at + ": 'or'"));
        if (rule.chain_count > 1 && block.conjunction != TNorm::kMinimum && block.conjunction != TNorm::kAlgebraicProduct) {
          throw std::invalid_argument(Unsupported(at + ": a conjunction other than Minimum or AlgebraicProduct"));
        }
        for (int k = 0; k < rule.chain_count; ++k) {
          const int v = ce.chain_slots_[static_cast<std::size_t>(rule.chain_begin + k)];
          if (v < static_cast<int>(terms)) continue;
          const CompiledEngine::Slot& slot = ce.slots_[static_cast<std::size_t>(v) - terms];
          if (slot.kind == CompiledEngine::Slot::Kind::kTerm) throw std::invalid_argument(Unsupported(at + ": a hedge"));
        }
        for (int c = rule.conclusion_begin; c < rule.conclusion_begin + rule.conclusion_count; ++c) {
          const CompiledEngine::Conclusion& cc = ce.conclusions_[static_cast<std::size_t>(c)];
          const CompiledEngine::Output& out = ce.outputs_[static_cast<std::size_t>(cc.output)];
          if (!out.enabled) continue;
          if (cc.hedge_count != 0) throw std::invalid_argument(Unsupported(at + ": a hedge in the consequent"));
          if (!out.fast_tsk) {
            throw std::invalid_argument(Unsupported(at + ": output '" + ce.output_names_[static_cast<std::size_t>(cc.output)] +
                                                    "' (not Constant terms with a weighted defuzzifier, or read by an antecedent)"));
          }
        }
      }
    }
    for (std::size_t i = 0; i < ce.inputs_.size(); ++i) {
      const CompiledEngine::Input& in = ce.inputs_[i];
      for (int t = in.term_begin; t < in.term_end; ++t) {
        const TermKind kind = ce.term_kind_[static_cast<std::size_t>(t)];
        if (c_runtime::MembershipFunction(kind) == nullptr) {
          throw std::invalid_argument(Unsupported("input '" + ce.input_names_[i] + "': the term kind " + c_runtime::KindName(kind)));
        }
      }
    }
  }

  // The input terms some enabled rule reads (global term indices).
  std::set<int> UsedTerms() const {
    std::set<int> used;
    for (const CompiledEngine::CompiledRule& rule : ce.rules_) {
      if (!rule.enabled) continue;
      for (int k = 0; k < rule.chain_count; ++k) {
        const int v = ce.chain_slots_[static_cast<std::size_t>(rule.chain_begin + k)];
        if (v < static_cast<int>(ce.term_kind_.size())) used.insert(v);
      }
    }
    return used;
  }

  // The C expression of a chain value index.
  std::string SlotValue(int v) const {
    if (v < static_cast<int>(ce.term_kind_.size())) return "mu" + std::to_string(v);
    return Literal(ce.slots_[static_cast<std::size_t>(v) - ce.term_kind_.size()].constant);
  }

  int InputOfTerm(int t) const {
    for (std::size_t i = 0; i < ce.inputs_.size(); ++i) {
      if (t >= ce.inputs_[i].term_begin && t < ce.inputs_[i].term_end) return static_cast<int>(i);
    }
    return -1;
  }

  std::string Header() const {
    std::ostringstream h;
    const std::string guard = Upper(name) + "_H";
    const std::string up = Upper(name);
    h << "/* " << name << ".h: the fuzzy controller '" << CommentSafe(engine.name) << "' as plain C99.\n"
      << " * Generated by `flctune export --format c` from " << CommentSafe(origin) << "; do not edit.\n"
      << " * No allocation, no global state, no dependency beyond <math.h> (link with -lm).\n"
      << " * Build as ISO C (e.g. cc -std=c99 -O2; no -ffast-math): the results are then the\n"
      << " * doubles flctune computes, bit for bit.\n */\n"
      << "#ifndef " << guard << "\n#define " << guard << "\n\n";
    h << "#define " << up << "_INPUT_COUNT " << ce.inputs_.size() << "\n";
    h << "#define " << up << "_OUTPUT_COUNT " << ce.outputs_.size() << "\n\n";
    h << "/* Inputs, in the engine's order (in[] of " << name << "_infer): index, name, range.\n"
      << " * NaN is allowed (fuzzylite's semantics: NaN memberships).";
    h << " */\n";
    for (std::size_t i = 0; i < ce.inputs_.size(); ++i) {
      const CompiledEngine::Input& in = ce.inputs_[i];
      std::string unit;
      const std::vector<std::string>& schema = NavigationSchema::InputNames();
      for (std::size_t k = 0; k < schema.size(); ++k) {
        if (schema[k] == ce.input_names_[i]) unit = std::string(", ") + kUnits[k];
      }
      h << "#define " << up << "_IN_" << Upper(Ident(ce.input_names_[i])) << " " << i << "  /* " << ce.input_names_[i] << " ["
        << Short(in.minimum) << ", " << Short(in.maximum) << "]" << unit << (in.lock_range ? "; clamped to the range" : "")
        << " */\n";
    }
    h << "\n/* Outputs (out[]): index, name, range. No rule fired: the default value (NaN = none), or\n"
      << " * with lock-previous the last finite value (" << name << "_infer_r only). */\n";
    for (std::size_t o = 0; o < ce.outputs_.size(); ++o) {
      const CompiledEngine::Output& out = ce.outputs_[o];
      std::string unit;
      const std::vector<std::string>& schema = NavigationSchema::OutputNames();
      for (std::size_t k = 0; k < schema.size(); ++k) {
        if (schema[k] == ce.output_names_[o]) unit = std::string(", ") + kOutputUnits[k];
      }
      h << "#define " << up << "_OUT_" << Upper(Ident(ce.output_names_[o])) << " " << o << "  /* " << ce.output_names_[o] << " ["
        << Short(out.minimum) << ", " << Short(out.maximum) << "]" << unit << "; default " << Short(out.default_value)
        << (out.lock_range ? "; clamped" : "") << (out.lock_previous ? "; lock-previous" : "")
        << (out.enabled ? "" : "; disabled: always NaN") << " */\n";
    }
    h << "\n/* The engine's memory between evaluations: each output's last finite value. */\n"
      << "typedef struct {\n  double previous[" << std::max<std::size_t>(1, ce.outputs_.size()) << "];\n} " << name
      << "_engine_state;\n\n"
      << "/* Forget the previous values (fuzzylite's Engine::restart). */\n"
      << "void " << name << "_engine_reset(" << name << "_engine_state* state);\n\n"
      << "/* Evaluates the engine: in[" << up << "_INPUT_COUNT] -> out[" << up << "_OUTPUT_COUNT], updating the\n"
      << " * lock-previous memory in *state (as `flctune infer` does from row to row). */\n"
      << "void " << name << "_infer_r(" << name << "_engine_state* state, const double in[], double out[]);\n\n"
      << "/* The same without memory: every call is a first evaluation. */\n"
      << "void " << name << "_infer(const double in[], double out[]);\n";
    if (nav != nullptr) h << NavigationHeader();
    h << "\n#endif /* " << guard << " */\n";
    return h.str();
  }

  std::string NavigationHeader() const {
    const NavigationOptions& o = nav->options();
    std::ostringstream h;
    h << "\n/* The navigation step of flctune's NavigationController (core/navigation.hpp):\n"
      << " *   1. NaN policy per sector and for obstacle_distance: a valid reading r is used and\n"
      << " *      remembered; NaN means " << Short(o.min_range_m) << " m (min range) when the last valid reading was\n"
      << " *      below " << Short(o.blind_spot_near_m) << " m at most " << Short(o.blind_spot_memory_s) << " s ago (entered the blind spot), else "
      << Short(o.max_range_m) << " m (max range);\n"
      << " *      " << (o.obstacle_includes_sectors ? "obstacle_distance := min(its own value, the three sectors)"
                                                       : "obstacle_distance keeps its own value")
      << ". Each call advances the memory's clock\n"
      << " *      by " << Short(o.control_period_s) << " s (the control period).\n"
      << " *   2. A non-finite goal_distance or goal_heading counts as 0; the heading is wrapped to [-pi, pi].\n"
      << " *   3. The engine (extra inputs NaN).\n"
      << " *   4. x = clamp(fusion, 0, 1) (NaN: 0); v = x tracking_v + (1 - x) avoid_v, likewise w (a NaN\n"
      << " *      output counts as 0); |v| <= " << Short(o.max_speed_mps) << " m/s, |w| <= " << Short(o.max_turn_rate_radps) << " rad/s.\n"
      << (stages.doc.empty() ? " * Perception (obstacle memory) and guidance stages are not part of this code. */\n"
                             : " * In front of it, in this order:\n" + stages.doc + " */\n")
      << stages.declarations
      << "typedef struct {\n"
      << "  double goal_distance_m;     /* >= 0; non-finite: 0 (stop) */\n"
      << "  double goal_heading_rad;    /* + = goal to the left; non-finite: 0 */\n"
      << "  double sector_left_m;       /* min depth of the left sector; NaN = invalid reading */\n"
      << "  double sector_center_m;\n"
      << "  double sector_right_m;\n"
      << "  double obstacle_distance_m; /* min depth over the field of view; NaN = invalid */\n"
      << stages.observation_fields
      << "} " << name << "_observation;\n\n"
      << "/* Per-episode state: the sensor memory and the engine's memory" << (stages.state_fields.empty() ? "" : ", and the stages'")
      << ". */\n"
      << "typedef struct {\n"
      << "  double last_valid_m[4];  /* left, center, right, obstacle_distance; NaN: none yet */\n"
      << "  double age_s[4];         /* since the last valid reading */\n"
      << "  double resolved_m[4];    /* the sensor inputs after the NaN policy at the last step */\n"
      << "  " << name << "_engine_state engine;\n"
      << stages.state_fields
      << "} " << name << "_state;\n\n"
      << "/* A new episode. Call before the first " << name << "_command. */\n"
      << "void " << name << "_reset(" << name << "_state* state);\n\n"
      << "/* One control step: *v [m/s] and *w [rad/s, + = counter-clockwise]. */\n"
      << "void " << name << "_command(" << name << "_state* state, const " << name << "_observation* observation, double* v,\n"
      << "    double* w);\n";
    return h.str();
  }

  void WriteRules(std::ostringstream& c) const {
    const std::vector<std::string> blocks = enabled_block_names();
    for (std::size_t b = 0; b < ce.blocks_.size(); ++b) {
      const CompiledEngine::Block& block = ce.blocks_[b];
      c << "  /* block '" << CommentSafe(blocks[b]) << "' */\n";
      const bool product = block.conjunction == TNorm::kAlgebraicProduct;
      for (int r = block.rule_begin; r < block.rule_end; ++r) {
        const CompiledEngine::CompiledRule& rule = ce.rules_[static_cast<std::size_t>(r)];
        if (!rule.enabled) continue;
        const int* idx = ce.chain_slots_.data() + rule.chain_begin;
        c << "  d = " << SlotValue(idx[0]) << ";";
        for (int k = 1; k < rule.chain_count; ++k) {
          c << (product ? " d = d * " + SlotValue(idx[k]) + ";" : " d = fl_min(d, " + SlotValue(idx[k]) + ");");
        }
        if (rule.weight != 1.0) c << " d = " << Literal(rule.weight) << " * d;";
        c << "\n  if (d >= 1e-6) {";  // fuzzylite's IsGt(d, 0): d > 0 beyond the 1e-6 tolerance
        for (int k = rule.conclusion_begin; k < rule.conclusion_begin + rule.conclusion_count; ++k) {
          const CompiledEngine::Conclusion& cc = ce.conclusions_[static_cast<std::size_t>(k)];
          if (!ce.outputs_[static_cast<std::size_t>(cc.output)].enabled) continue;
          c << " sum[" << cc.output << "] += d * " << Literal(cc.constant) << "; weights[" << cc.output << "] += d; ++fired["
            << cc.output << "];";
        }
        c << " }\n";
      }
    }
  }

  void WriteMemberships(std::ostringstream& c) const {
    for (const int t : UsedTerms()) {
      const std::size_t g = static_cast<std::size_t>(t);
      const int input = InputOfTerm(t);
      c << "  mu" << t << " = " << c_runtime::MembershipName(ce.term_kind_[g]) << "(x[" << input << "]";
      for (int p = 0; p < ce.term_param_count_[g]; ++p) c << ", " << Literal(ce.params_[static_cast<std::size_t>(ce.term_param_begin_[g] + p)]);
      c << ", " << Literal(ce.term_height_[g]) << ");\n";
    }
  }

  void WriteOutputs(std::ostringstream& c) const {
    for (std::size_t o = 0; o < ce.outputs_.size(); ++o) {
      const CompiledEngine::Output& out = ce.outputs_[o];
      if (!out.enabled) {
        c << "  out[" << o << "] = NAN;\n";
        continue;
      }
      const bool average = out.defuzzifier.kind == DefuzzifierKind::kWeightedAverage;
      c << "  if (fired[" << o << "] > 0) r = " << (average ? "sum[" + std::to_string(o) + "] / weights[" + std::to_string(o) + "]" : "sum[" + std::to_string(o) + "]")
        << ";\n  else r = ";
      if (out.lock_previous) {
        c << "!isnan(state->previous[" << o << "]) ? state->previous[" << o << "] : " << Literal(out.default_value) << ";\n";
      } else {
        c << Literal(out.default_value) << ";\n";
      }
      if (out.lock_range) c << "  r = fl_bound(r, " << Literal(out.minimum) << ", " << Literal(out.maximum) << ");\n";
      c << "  if (isfinite(r)) state->previous[" << o << "] = r;\n  out[" << o << "] = r;\n";
    }
  }

  std::string Source() const {
    std::ostringstream c;  // everything after the helpers, which are chosen by what it calls
    const std::size_t n_out = std::max<std::size_t>(1, ce.outputs_.size());
    const std::size_t n_in = std::max<std::size_t>(1, ce.inputs_.size());
    std::set<TermKind> kinds;
    for (const int t : UsedTerms()) kinds.insert(ce.term_kind_[static_cast<std::size_t>(t)]);
    for (const TermKind k : kinds) c << c_runtime::MembershipFunction(k) << "\n";
    c << "void " << name << "_engine_reset(" << name << "_engine_state* state) {\n  int o;\n  for (o = 0; o < " << n_out
      << "; ++o) state->previous[o] = NAN;\n}\n\n";
    c << "void " << name << "_infer_r(" << name << "_engine_state* state, const double in[], double out[]) {\n";
    c << "  double x[" << n_in << "];\n  double sum[" << n_out << "] = {0}, weights[" << n_out << "] = {0};\n  int fired[" << n_out
      << "] = {0};\n  double d, r;\n";
    for (const int t : UsedTerms()) c << "  double mu" << t << ";\n";
    c << "  (void)d;\n  (void)r;\n  (void)sum;\n  (void)weights;\n  (void)fired;\n  (void)state;\n";
    if (ce.inputs_.empty()) c << "  (void)in;\n  (void)x;\n";
    for (std::size_t i = 0; i < ce.inputs_.size(); ++i) {
      const CompiledEngine::Input& in = ce.inputs_[i];
      if (in.lock_range) {
        c << "  x[" << i << "] = fl_bound(in[" << i << "], " << Literal(in.minimum) << ", " << Literal(in.maximum) << ");\n";
      } else {
        c << "  x[" << i << "] = in[" << i << "];\n";
      }
    }
    WriteMemberships(c);
    WriteRules(c);
    WriteOutputs(c);
    if (ce.outputs_.empty()) c << "  (void)out;\n";
    c << "}\n\n";
    c << "void " << name << "_infer(const double in[], double out[]) {\n  " << name << "_engine_state state;\n  " << name
      << "_engine_reset(&state);\n  " << name << "_infer_r(&state, in, out);\n}\n";
    if (nav != nullptr) c << NavigationSource();
    const std::string body = c.str();
    const std::string helpers = c_runtime::HelpersFor(body);
    return "/* " + name + ".c: generated by `flctune export --format c` from " + CommentSafe(origin) +
           "; do not edit. */\n#include \"" + name + ".h\"\n\n#include <math.h>\n\n" +
           (helpers.empty() ? std::string() : helpers + "\n") + body;
  }

  std::string NavigationSource() const {
    const NavigationOptions& o = nav->options();
    const NavigationSchema& s = nav->schema();
    std::ostringstream c;
    c << "\nvoid " << name << "_reset(" << name << "_state* state) {\n  int k;\n  for (k = 0; k < 4; ++k) {\n"
      << "    state->last_valid_m[k] = NAN;\n    state->age_s[k] = HUGE_VAL;\n    state->resolved_m[k] = NAN;\n  }\n  "
      << name << "_engine_reset(&state->engine);\n" << stages.reset << "}\n\n";
    c << "static double resolve_sensor(" << name << "_state* state, double reading, int k) {\n"
      << "  int recent, was_near;\n"
      << "  if (!isnan(reading)) {\n    state->last_valid_m[k] = reading;\n    state->age_s[k] = 0.0;\n    return reading;\n  }\n"
      << "  state->age_s[k] += " << Literal(o.control_period_s) << ";\n"
      << "  recent = state->age_s[k] <= " << Literal(o.blind_spot_memory_s) << " + 1e-9;\n"
      << "  was_near = state->last_valid_m[k] < " << Literal(o.blind_spot_near_m) << ";\n"
      << "  return recent && was_near ? " << Literal(o.min_range_m) << " : " << Literal(o.max_range_m) << ";\n}\n\n";
    // std::min / std::max of the C++ (their exact operand order matters for -0 and ties).
    c << "static double std_min(double a, double b) { return b < a ? b : a; }\n"
      << "static double std_max(double a, double b) { return a < b ? b : a; }\n"
      << "static double zero_if_nan(double x) { return isnan(x) ? 0.0 : x; }\n\n";
    const bool staged = !stages.step.empty();
    if (staged) c << stages.functions;
    c << (staged ? "static void navigate(" : "void " + name + "_command(") << name << "_state* state, const " << name
      << "_observation* observation, double* v,\n"
      << "    double* w) {\n"
      << "  double x[" << std::max(1, ce.input_count()) << "], y[" << std::max(1, ce.output_count()) << "];\n"
      << "  double left, center, right, own, obstacle, distance, heading, fusion, vv, ww;\n  int i;\n"
      << "  left = resolve_sensor(state, observation->sector_left_m, 0);\n"
      << "  center = resolve_sensor(state, observation->sector_center_m, 1);\n"
      << "  right = resolve_sensor(state, observation->sector_right_m, 2);\n"
      << "  own = resolve_sensor(state, observation->obstacle_distance_m, 3);\n";
    if (o.obstacle_includes_sectors) {
      c << "  obstacle = own;\n  if (left < obstacle) obstacle = left;\n  if (center < obstacle) obstacle = center;\n"
        << "  if (right < obstacle) obstacle = right;\n";
    } else {
      c << "  obstacle = own;\n";
    }
    c << "  state->resolved_m[0] = left;\n  state->resolved_m[1] = center;\n  state->resolved_m[2] = right;\n"
      << "  state->resolved_m[3] = obstacle;\n"
      << "  distance = isfinite(observation->goal_distance_m) ? observation->goal_distance_m : 0.0;\n"
      << "  heading = isfinite(observation->goal_heading_rad) ? observation->goal_heading_rad : 0.0;\n"
      << "  if (heading > 3.141592653589793 || heading < -3.141592653589793) heading = remainder(heading, 2.0 * 3.141592653589793);\n"
      << "  for (i = 0; i < " << ce.input_count() << "; ++i) x[i] = NAN;\n"
      << "  x[" << s.goal_distance << "] = distance;\n  x[" << s.goal_heading << "] = heading;\n  x[" << s.sector_left
      << "] = left;\n  x[" << s.sector_center << "] = center;\n  x[" << s.sector_right << "] = right;\n  x["
      << s.obstacle_distance << "] = obstacle;\n"
      << "  " << name << "_infer_r(&state->engine, x, y);\n"
      << "  fusion = y[" << s.fusion << "];\n"
      << "  fusion = isnan(fusion) ? 0.0 : std_min(1.0, std_max(0.0, fusion));\n"
      << "  vv = fusion * zero_if_nan(y[" << s.tracking_v << "]) + (1.0 - fusion) * zero_if_nan(y[" << s.avoid_v << "]);\n"
      << "  ww = fusion * zero_if_nan(y[" << s.tracking_w << "]) + (1.0 - fusion) * zero_if_nan(y[" << s.avoid_w << "]);\n"
      << "  *v = std_min(" << Literal(o.max_speed_mps) << ", std_max(-" << Literal(o.max_speed_mps) << ", vv));\n"
      << "  *w = std_min(" << Literal(o.max_turn_rate_radps) << ", std_max(-" << Literal(o.max_turn_rate_radps) << ", ww));\n}\n";
    if (staged) {
      c << "\nvoid " << name << "_command(" << name << "_state* state, const " << name << "_observation* observation, double* v,\n"
        << "    double* w) {\n  " << name << "_observation in = *observation;\n" << stages.step
        << "  navigate(state, &in, v, w);\n}\n";
    }
    return c.str();
  }
};

std::string CLiteral(double v) {
  if (std::isnan(v)) return "NAN";
  if (std::isinf(v)) return v > 0 ? "HUGE_VAL" : "(-HUGE_VAL)";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%a", v);
  return v < 0 || std::signbit(v) ? std::string("(") + buf + ")" : std::string(buf);
}

bool IsCIdentifier(const std::string& name) {
  if (name.empty() || name.size() > 64 || (name[0] >= '0' && name[0] <= '9')) return false;
  return Ident(name) == name;
}

namespace {

CSource Write(const Engine& engine, const CompiledEngine& ce, const NavigationController* nav, const std::string& name,
              const std::string& origin, const CStageCode& stages = {}) {
  if (!IsCIdentifier(name)) {
    throw std::invalid_argument("C export: the name '" + name +
                                "' is not a C identifier (letters, digits and _, not starting with a digit, at most 64)");
  }
  CSourceWriter w{engine, ce, nav, name, origin, stages};
  w.CheckSupported();
  return CSource{w.Header(), w.Source()};
}

}  // namespace

CSource ExportC(const Engine& engine, const std::string& name, const std::string& origin) {
  const CompiledEngine ce = Compile(engine);
  return Write(engine, ce, nullptr, name, origin);
}

CSource ExportC(const Engine& engine, const NavigationOptions& options, const std::string& name,
                const std::string& origin, const CStageCode& stages) {
  const NavigationController nav(engine, options);
  return Write(engine, nav.engine(), &nav, name, origin, stages);
}

}  // namespace flctune::core
