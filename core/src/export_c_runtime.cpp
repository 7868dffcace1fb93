#include "export_c_runtime.hpp"

#include <string>
#include <vector>

namespace flctune::core::c_runtime {

namespace {

// One helper of the prelude: its name, the helpers its code calls, its code.
struct Helper {
  const char* name;
  std::vector<const char*> calls;
  const char* code;
};

const Helper kHelpers[] = {
    {"fl_eq", {}, "static inline int fl_eq(double a, double b) { return a == b || fabs(a - b) < 1e-6 || (a != a && b != b); }\n"},
    {"fl_lt", {"fl_eq"}, "static inline int fl_lt(double a, double b) { return !fl_eq(a, b) && a < b; }\n"},
    {"fl_gt", {"fl_eq"}, "static inline int fl_gt(double a, double b) { return !fl_eq(a, b) && a > b; }\n"},
    {"fl_le", {"fl_eq"}, "static inline int fl_le(double a, double b) { return fl_eq(a, b) || a < b; }\n"},
    {"fl_ge", {"fl_eq"}, "static inline int fl_ge(double a, double b) { return fl_eq(a, b) || a > b; }\n"},
    {"fl_min", {}, R"C(/* fl::Op::min: a NaN operand yields the other one. */
static inline double fl_min(double a, double b) {
  if (a != a) return b;
  if (b != b) return a;
  return a < b ? a : b;
}
)C"},
    {"fl_square", {}, "static inline double fl_square(double v) { return v * v; }\n"},
    {"fl_bound", {}, R"C(static inline double fl_bound(double x, double minimum, double maximum) {
  if (x > maximum) return maximum;
  if (x < minimum) return minimum;
  return x;
}
)C"},
};

bool Calls(const std::string& code, const char* name) { return code.find(std::string(name) + "(") != std::string::npos; }

}  // namespace

std::string HelpersFor(const std::string& code) {
  // A helper is kept when the code or a kept helper calls it (the callers
  // come after their callees in kHelpers, so one pass from the end finds all).
  const std::size_t n = sizeof kHelpers / sizeof kHelpers[0];
  std::vector<bool> keep(n, false);
  for (std::size_t k = n; k-- > 0;) {
    keep[k] = keep[k] || Calls(code, kHelpers[k].name);
    if (!keep[k]) continue;
    for (const char* callee : kHelpers[k].calls) {
      for (std::size_t j = 0; j < k; ++j) keep[j] = keep[j] || std::string(kHelpers[j].name) == callee;
    }
  }
  std::string text;
  for (std::size_t k = 0; k < n; ++k) {
    if (keep[k]) text += kHelpers[k].code;
  }
  if (text.empty()) return text;
  return "/* fuzzylite's comparisons (fl::Op): absolute tolerance 1e-6; NaN == NaN. */\n" + text;
}

namespace {

struct KindText {
  TermKind kind;
  const char* kind_name;
  const char* name;
  const char* code;
};

const KindText kKinds[] = {
    {TermKind::kTriangle, "Triangle", "fl_triangle", R"C(static double fl_triangle(double x, double a, double b, double c, double h) {
  if (x != x) return NAN;
  if (fl_lt(x, a) || fl_gt(x, c)) return h * 0.0;
  if (fl_eq(x, b)) return h * 1.0;
  if (fl_lt(x, b)) {
    if (a == -HUGE_VAL) return h * 1.0;
    return h * (x - a) / (b - a);
  }
  if (c == HUGE_VAL) return h * 1.0;
  return h * (c - x) / (c - b);
}
)C"},
    {TermKind::kTrapezoid, "Trapezoid", "fl_trapezoid", R"C(static double fl_trapezoid(double x, double a, double b, double c, double d, double h) {
  if (x != x) return NAN;
  if (fl_lt(x, a) || fl_gt(x, d)) return h * 0.0;
  if (fl_lt(x, b)) {
    if (a == -HUGE_VAL) return h * 1.0;
    return h * fl_min(1.0, (x - a) / (b - a));
  }
  if (fl_le(x, c)) return h * 1.0;
  if (fl_lt(x, d)) {
    if (d == HUGE_VAL) return h * 1.0;
    return h * (d - x) / (d - c);
  }
  if (d == HUGE_VAL) return h * 1.0;
  return h * 0.0;
}
)C"},
    {TermKind::kRectangle, "Rectangle", "fl_rectangle", R"C(static double fl_rectangle(double x, double s, double e, double h) {
  if (x != x) return NAN;
  if (fl_lt(x, s) || fl_gt(x, e)) return h * 0.0;
  return h * 1.0;
}
)C"},
    {TermKind::kRamp, "Ramp", "fl_ramp", R"C(static double fl_ramp(double x, double start, double end, double h) {
  if (x != x) return NAN;
  if (fl_eq(start, end)) return h * 0.0;
  if (fl_lt(start, end)) {
    if (fl_le(x, start)) return h * 0.0;
    if (fl_ge(x, end)) return h * 1.0;
    return h * (x - start) / (end - start);
  }
  if (fl_ge(x, start)) return h * 0.0;
  if (fl_le(x, end)) return h * 1.0;
  return h * (start - x) / (start - end);
}
)C"},
    {TermKind::kGaussian, "Gaussian", "fl_gaussian", R"C(static double fl_gaussian(double x, double m, double s, double h) {
  if (x != x) return NAN;
  return h * exp((-(x - m) * (x - m)) / (2.0 * s * s));
}
)C"},
    {TermKind::kGaussianProduct, "GaussianProduct", "fl_gaussian_product", R"C(static double fl_gaussian_product(double x, double ma, double sa, double mb, double sb, double h) {
  double a = 1.0, b = 1.0;
  if (x != x) return NAN;
  if (fl_lt(x, ma)) a = exp((-(x - ma) * (x - ma)) / (2.0 * sa * sa));
  if (fl_gt(x, mb)) b = exp((-(x - mb) * (x - mb)) / (2.0 * sb * sb));
  return h * a * b;
}
)C"},
    {TermKind::kBell, "Bell", "fl_bell", R"C(static double fl_bell(double x, double c, double w, double s, double h) {
  if (x != x) return NAN;
  return h * (1.0 / (1.0 + pow(fabs((x - c) / w), 2.0 * s)));
}
)C"},
    {TermKind::kSigmoid, "Sigmoid", "fl_sigmoid", R"C(static double fl_sigmoid(double x, double i, double s, double h) {
  if (x != x) return NAN;
  return h * 1.0 / (1.0 + exp(-s * (x - i)));
}
)C"},
    {TermKind::kSigmoidDifference, "SigmoidDifference", "fl_sigmoid_difference", R"C(static double fl_sigmoid_difference(double x, double l, double r, double f, double rt, double h) {
  if (x != x) return NAN;
  return h * fabs(1.0 / (1.0 + exp(-r * (x - l))) - 1.0 / (1.0 + exp(-f * (x - rt))));
}
)C"},
    {TermKind::kSigmoidProduct, "SigmoidProduct", "fl_sigmoid_product", R"C(static double fl_sigmoid_product(double x, double l, double r, double f, double rt, double h) {
  double a, b;
  if (x != x) return NAN;
  a = 1.0 + exp(-r * (x - l));
  b = 1.0 + exp(-f * (x - rt));
  return h * 1.0 / (a * b);
}
)C"},
    {TermKind::kSShape, "SShape", "fl_s_shape", R"C(static double fl_s_shape(double x, double s, double e, double h) {
  if (x != x) return NAN;
  if (fl_le(x, s)) return h * 0.0;
  if (fl_le(x, 0.5 * (s + e))) return h * (2.0 * fl_square((x - s) / (e - s)));
  if (fl_lt(x, e)) return h * (1.0 - 2.0 * fl_square((x - e) / (e - s)));
  return h * 1.0;
}
)C"},
    {TermKind::kZShape, "ZShape", "fl_z_shape", R"C(static double fl_z_shape(double x, double s, double e, double h) {
  if (x != x) return NAN;
  if (fl_le(x, s)) return h * 1.0;
  if (fl_le(x, 0.5 * (s + e))) return h * (1.0 - 2.0 * fl_square((x - s) / (e - s)));
  if (fl_lt(x, e)) return h * (2.0 * fl_square((x - e) / (e - s)));
  return h * 0.0;
}
)C"},
    {TermKind::kPiShape, "PiShape", "fl_pi_shape", R"C(static double fl_pi_shape(double x, double bl, double tl, double tr, double br, double h) {
  double s_shape, z_shape;
  if (x != x) return NAN;
  if (fl_le(x, bl)) s_shape = 0.0;
  else if (fl_le(x, 0.5 * (bl + tl))) s_shape = 2.0 * fl_square((x - bl) / (tl - bl));
  else if (fl_lt(x, tl)) s_shape = 1.0 - 2.0 * fl_square((x - tl) / (tl - bl));
  else s_shape = 1.0;
  if (fl_le(x, tr)) z_shape = 1.0;
  else if (fl_le(x, 0.5 * (tr + br))) z_shape = 1.0 - 2.0 * fl_square((x - tr) / (br - tr));
  else if (fl_lt(x, br)) z_shape = 2.0 * fl_square((x - br) / (br - tr));
  else z_shape = 0.0;
  return h * s_shape * z_shape;
}
)C"},
    {TermKind::kCosine, "Cosine", "fl_cosine", R"C(static double fl_cosine(double x, double c, double w, double h) {
  double pi;
  if (x != x) return NAN;
  if (fl_lt(x, c - 0.5 * w) || fl_gt(x, c + 0.5 * w)) return h * 0.0;
  pi = 4.0 * atan(1.0);
  return h * (0.5 * (1.0 + cos(2.0 / w * pi * (x - c))));
}
)C"},
    {TermKind::kSpike, "Spike", "fl_spike", R"C(static double fl_spike(double x, double c, double w, double h) {
  if (x != x) return NAN;
  return h * exp(-fabs(10.0 / w * (x - c)));
}
)C"},
    {TermKind::kConcave, "Concave", "fl_concave", R"C(static double fl_concave(double x, double i, double e, double h) {
  if (x != x) return NAN;
  if (fl_le(i, e)) {
    if (fl_lt(x, e)) return h * (e - i) / (2.0 * e - i - x);
  } else {
    if (fl_gt(x, e)) return h * (i - e) / (i - 2.0 * e + x);
  }
  return h * 1.0;
}
)C"},
    {TermKind::kBinary, "Binary", "fl_binary", R"C(static double fl_binary(double x, double s, double d, double h) {
  if (x != x) return NAN;
  if (d > s && fl_ge(x, s)) return h * 1.0;
  if (d < s && fl_le(x, s)) return h * 1.0;
  return h * 0.0;
}
)C"},
    {TermKind::kConstant, "Constant", "fl_constant", R"C(static double fl_constant(double x, double v, double h) {
  (void)h;
  if (x != x) return NAN;
  return v;
}
)C"},
    {TermKind::kDiscrete, "Discrete", nullptr, nullptr},
    {TermKind::kLinear, "Linear", nullptr, nullptr},
};

const KindText* Find(TermKind kind) {
  for (const KindText& k : kKinds) {
    if (k.kind == kind) return &k;
  }
  return nullptr;
}

}  // namespace

const char* MembershipFunction(TermKind kind) { return Find(kind) ? Find(kind)->code : nullptr; }
const char* MembershipName(TermKind kind) { return Find(kind) ? Find(kind)->name : nullptr; }
const char* KindName(TermKind kind) { return Find(kind) ? Find(kind)->kind_name : "?"; }

}  // namespace flctune::core::c_runtime
