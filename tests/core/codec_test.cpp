// The genome codec: every genome decodes to a valid controller (ordered
// breakpoints, covered universes, exact symmetry), the template round-trips
// bit-exactly, and specs that do not fit the template are refused by name.
#include "flctune/core/codec.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "flctune/base/random.hpp"
#include "flctune/core/engine.hpp"
#include "flctune/core/fll.hpp"
#include "flctune/core/membership.hpp"

namespace flctune::core {
namespace {

constexpr double kPi = 3.141592653589793;

Term T(const std::string& name, TermKind kind, std::vector<double> p) {
  Term t;
  t.name = name;
  t.kind = kind;
  t.parameters = std::move(p);
  return t;
}

InputVariable Input(const std::string& name, double lo, double hi, std::vector<Term> terms) {
  InputVariable v;
  v.name = name;
  v.minimum = lo;
  v.maximum = hi;
  v.terms = std::move(terms);
  return v;
}

OutputVariable Output(const std::string& name, double lo, double hi, std::vector<Term> terms) {
  OutputVariable v;
  v.name = name;
  v.minimum = lo;
  v.maximum = hi;
  v.defuzzifier.kind = DefuzzifierKind::kWeightedAverage;
  v.terms = std::move(terms);
  return v;
}

std::vector<Term> Sectors() {
  return {T("VeryNear", TermKind::kTrapezoid, {0.0, 0.0, 0.5, 1.0}),
          T("Near", TermKind::kTriangle, {0.5, 1.0, 1.5}),
          T("Far", TermKind::kRamp, {1.0, 1.5})};
}

// A controller shaped like the paper's (configs/controllers/README.md): strong
// partitions of edge ramps and triangles, TSK constants.
Engine Navigation() {
  Engine e;
  e.name = "navigation";
  e.inputs.push_back(Input("goal_distance", 0.0, 5.0,
                           {T("Zero", TermKind::kRamp, {0.5, 0.0}), T("Near", TermKind::kTriangle, {0.0, 0.5, 2.0}),
                            T("Far", TermKind::kRamp, {0.5, 2.0})}));
  e.inputs.push_back(Input("goal_heading", -kPi, kPi,
                           {T("NegRight", TermKind::kRamp, {-kPi / 6, -kPi / 2}),
                            T("NegThirty", TermKind::kTriangle, {-kPi / 2, -kPi / 6, 0.0}),
                            T("Aligned", TermKind::kTriangle, {-kPi / 6, 0.0, kPi / 6}),
                            T("PosThirty", TermKind::kTriangle, {0.0, kPi / 6, kPi / 2}),
                            T("PosRight", TermKind::kRamp, {kPi / 6, kPi / 2})}));
  e.inputs.push_back(Input("sector_left", 0.0, 3.0, Sectors()));
  e.inputs.push_back(Input("sector_center", 0.0, 3.0, Sectors()));
  e.inputs.push_back(Input("sector_right", 0.0, 3.0, Sectors()));
  e.inputs.push_back(Input("obstacle_distance", 0.0, 3.0,
                           {T("Near", TermKind::kRamp, {1.0, 0.4}), T("Far", TermKind::kRamp, {0.4, 1.0})}));
  e.outputs.push_back(Output("tracking_v", 0.0, 0.7,
                             {T("Stop", TermKind::kConstant, {0.0}), T("Slow", TermKind::kConstant, {0.2}),
                              T("Fast", TermKind::kConstant, {0.5})}));
  e.outputs.push_back(Output("tracking_w", -1.5, 1.5,
                             {T("Right", TermKind::kConstant, {-1.0}), T("Straight", TermKind::kConstant, {0.0}),
                              T("Left", TermKind::kConstant, {1.0})}));
  e.outputs.push_back(Output("fusion", 0.0, 1.0,
                             {T("Avoid", TermKind::kConstant, {0.0}), T("Track", TermKind::kConstant, {1.0})}));
  return e;
}

TunableSpec FullSpec() {
  TunableSpec spec = DefaultNavigationSpec();
  ConstantGroup v;
  v.output = "tracking_v";
  spec.constants.push_back(v);
  ConstantGroup f;
  f.output = "fusion";
  f.bounds.kind = Bounds::Kind::kInterval;
  f.bounds.below = 0.0;
  f.bounds.above = 1.0;
  spec.constants.push_back(f);
  return spec;
}

std::vector<double> RandomGenome(int n, std::uint64_t index) {
  Stream s(StreamKey{42, Purpose::kGeneric, index, 0, 0});
  std::vector<double> g(static_cast<std::size_t>(n));
  for (double& x : g) x = s.Uniform();
  return g;
}

const InputVariable& In(const Engine& e, const std::string& name) { return e.inputs[e.FindInput(name)]; }

double MaxMembership(const InputVariable& v, double x) {
  double best = 0.0;
  for (const Term& t : v.terms)
    best = std::max(best, Membership(t.kind, t.parameters.data(), static_cast<int>(t.parameters.size()), t.height, x));
  return best;
}

// Every x of the universe (a dense grid plus both sides of every breakpoint)
// has membership > 0 in some term.
void ExpectCovered(const InputVariable& v) {
  std::vector<double> xs;
  for (int i = 0; i <= 2000; ++i) xs.push_back(v.minimum + (v.maximum - v.minimum) * i / 2000.0);
  for (const Term& t : v.terms)
    for (double p : t.parameters)
      for (double d : {-1e-5, 0.0, 1e-5})
        if (p + d >= v.minimum && p + d <= v.maximum) xs.push_back(p + d);
  for (double x : xs) ASSERT_GT(MaxMembership(v, x), 0.0) << v.name << " uncovered at x = " << x;
}

// The decoded breakpoints keep the template's global order: strictly where
// the template is strict, equal where it shares a breakpoint (kShared).
void ExpectSameOrder(const InputVariable& tmpl, const InputVariable& v, bool shared) {
  std::vector<std::pair<double, double>> pairs;  // (template, decoded)
  for (std::size_t t = 0; t < tmpl.terms.size(); ++t) {
    // Positions only: a Gaussian's sigma or a Bell's width and slope are not breakpoints.
    const TermKind kind = tmpl.terms[t].kind;
    const std::size_t positions = kind == TermKind::kGaussian || kind == TermKind::kBell
                                      ? 1
                                      : tmpl.terms[t].parameters.size();
    for (std::size_t p = 0; p < positions; ++p)
      pairs.emplace_back(tmpl.terms[t].parameters[p], v.terms[t].parameters[p]);
  }
  for (const auto& a : pairs)
    for (const auto& b : pairs) {
      if (a.first < b.first) {
        ASSERT_LT(a.second, b.second) << v.name;
      }
      if (shared && a.first == b.first) {
        ASSERT_EQ(a.second, b.second) << v.name;
      }
    }
}

void ExpectEnginesBitEqual(const Engine& a, const Engine& b) {
  ASSERT_EQ(a.inputs.size(), b.inputs.size());
  for (std::size_t i = 0; i < a.inputs.size(); ++i)
    for (std::size_t t = 0; t < a.inputs[i].terms.size(); ++t)
      EXPECT_EQ(a.inputs[i].terms[t].parameters, b.inputs[i].terms[t].parameters)
          << a.inputs[i].name << "." << a.inputs[i].terms[t].name;
  for (std::size_t i = 0; i < a.outputs.size(); ++i)
    for (std::size_t t = 0; t < a.outputs[i].terms.size(); ++t)
      EXPECT_EQ(a.outputs[i].terms[t].parameters, b.outputs[i].terms[t].parameters)
          << a.outputs[i].name << "." << a.outputs[i].terms[t].name;
}

TEST(Codec, TemplateIsValidAndDefaultSpecHasTheExpectedGenes) {
  const Engine e = Navigation();
  ASSERT_TRUE(e.Validate().empty());
  const Codec codec(e, DefaultNavigationSpec());
  // heading: knots pi/6, pi/2 (0 is the pinned centre, negatives mirrored);
  // distance: 0.5, 2 (0 = minimum, pinned); sectors: 0.5, 1, 1.5 once for all three;
  // obstacle_distance: 0.4, 1.
  EXPECT_EQ(codec.dimension(), 2 + 2 + 3 + 2);
  ASSERT_EQ(codec.names().size(), 9u);
  // Genes of a symmetric group are named by their non-negative half.
  EXPECT_EQ(codec.names()[0], "goal_heading:Aligned.c=PosThirty.b=PosRight.start");
  EXPECT_EQ(codec.names()[1], "goal_heading:PosThirty.c=PosRight.end");
  EXPECT_EQ(codec.names()[4], "sector_left:VeryNear.c=Near.a");
  const auto [lower, upper] = codec.bounds();
  EXPECT_EQ(lower, std::vector<double>(9, 0.0));
  EXPECT_EQ(upper, std::vector<double>(9, 1.0));
  EXPECT_EQ(codec.template_genome(), std::vector<double>(9, 0.5));
}

TEST(Codec, TemplateGenomeDecodesBitExactlyAndEncodesBack) {
  const Engine e = Navigation();
  const Codec codec(e, FullSpec());
  const Engine decoded = codec.Decode(codec.template_genome());
  ExpectEnginesBitEqual(decoded, e);
  EXPECT_EQ(codec.Encode(e), codec.template_genome());
}

TEST(Codec, ThousandsOfRandomGenomesDecodeToValidCoveredOrderedSymmetricEngines) {
  const Engine e = Navigation();
  const Codec codec(e, FullSpec());
  Engine d;
  for (std::uint64_t i = 0; i < 3000; ++i) {
    const std::vector<double> g = RandomGenome(codec.dimension(), i);
    codec.DecodeInto(g.data(), d);
    const std::vector<std::string> problems = d.Validate();
    ASSERT_TRUE(problems.empty()) << "genome " << i << ": " << problems.front();
    for (const char* name : {"goal_distance", "goal_heading", "sector_left", "sector_center", "sector_right",
                             "obstacle_distance"}) {
      ExpectSameOrder(In(e, name), In(d, name), true);
      ExpectCovered(In(d, name));
    }
    // Exact mirror: term i and term 4-i, parameters negated (and reversed for triangles).
    const InputVariable& h = In(d, "goal_heading");
    EXPECT_EQ(h.terms[0].parameters[0], -h.terms[4].parameters[0]);
    EXPECT_EQ(h.terms[0].parameters[1], -h.terms[4].parameters[1]);
    for (int p = 0; p < 3; ++p) {
      EXPECT_EQ(h.terms[1].parameters[p], -h.terms[3].parameters[2 - p]);
      EXPECT_EQ(h.terms[2].parameters[p], -h.terms[2].parameters[2 - p]);
    }
    // One set of genes for the three sectors.
    EXPECT_EQ(In(d, "sector_left").terms[1].parameters, In(d, "sector_right").terms[1].parameters);
    EXPECT_EQ(In(d, "sector_center").terms[2].parameters, In(d, "sector_right").terms[2].parameters);
    // Strong partition stays strong: Zero's foot = Near's peak = Far's foot.
    const InputVariable& dist = In(d, "goal_distance");
    EXPECT_EQ(dist.terms[0].parameters[0], dist.terms[1].parameters[1]);
    EXPECT_EQ(dist.terms[2].parameters[0], dist.terms[1].parameters[1]);
    // Constants stay inside the universe and the interval bounds.
    for (const Term& t : d.outputs[0].terms) {
      EXPECT_GE(t.parameters[0], 0.0);
      EXPECT_LE(t.parameters[0], 0.7);
    }
    for (const Term& t : d.outputs[2].terms) {
      EXPECT_GE(t.parameters[0], 0.0);
      EXPECT_LE(t.parameters[0], 1.0);
    }
    if (HasFatalFailure()) return;
  }
}

TEST(Codec, KnotsStayWithinTheirBounds) {
  const Engine e = Navigation();
  TunableSpec spec;
  BreakpointGroup g;
  g.variables = {"goal_distance"};
  g.bounds.below = 0.02;  // of 5 m: +-0.1 m
  g.bounds.above = 0.04;  // +0.2 m
  spec.breakpoints.push_back(g);
  const Codec codec(e, spec);
  ASSERT_EQ(codec.dimension(), 2);
  for (double g0 : {0.0, 1.0})
    for (double g1 : {0.0, 1.0}) {
      const Engine d = codec.Decode(std::vector<double>{g0, g1});
      const double knee = In(d, "goal_distance").terms[1].parameters[1];
      const double far = In(d, "goal_distance").terms[1].parameters[2];
      EXPECT_NEAR(knee, g0 == 0.0 ? 0.4 : 0.7, 1e-12);
      EXPECT_NEAR(far, g1 == 0.0 ? 1.9 : 2.2, 1e-12);
    }
}

TEST(Codec, EncodeInvertsDecode) {
  const Engine e = Navigation();
  const Codec codec(e, FullSpec());
  for (std::uint64_t i = 0; i < 500; ++i) {
    const std::vector<double> g = RandomGenome(codec.dimension(), 10000 + i);
    const std::vector<double> back = codec.Encode(codec.Decode(g));
    ASSERT_EQ(back.size(), g.size());
    for (std::size_t k = 0; k < g.size(); ++k) ASSERT_NEAR(back[k], g[k], 1e-9) << codec.names()[k];
  }
}

TEST(Codec, EveryGeneMovesItsParametersMonotonically) {
  const Engine e = Navigation();
  const Codec codec(e, FullSpec());
  for (int k = 0; k < codec.dimension(); ++k) {
    std::vector<double> g = codec.template_genome();
    g[k] = 0.2;
    const Engine low = codec.Decode(g);
    g[k] = 0.8;
    const Engine high = codec.Decode(g);
    // Some parameter differs, and none moved the wrong way: raising a knot
    // raises the lower limit of the knots right of it (mirrored knots of the
    // symmetric heading go the other way).
    bool moved = false;
    for (std::size_t v = 0; v < e.inputs.size(); ++v)
      for (std::size_t t = 0; t < e.inputs[v].terms.size(); ++t)
        for (std::size_t p = 0; p < e.inputs[v].terms[t].parameters.size(); ++p) {
          const double a = low.inputs[v].terms[t].parameters[p], b = high.inputs[v].terms[t].parameters[p];
          if (e.inputs[v].name == "goal_heading" && e.inputs[v].terms[t].parameters[p] < 0.0) {
            EXPECT_GE(a, b) << codec.names()[k];
          } else {
            EXPECT_LE(a, b) << codec.names()[k];
          }
          moved = moved || a != b;
        }
    for (std::size_t v = 0; v < e.outputs.size(); ++v)
      for (std::size_t t = 0; t < e.outputs[v].terms.size(); ++t) {
        const double a = low.outputs[v].terms[t].parameters[0], b = high.outputs[v].terms[t].parameters[0];
        EXPECT_LE(a, b);
        moved = moved || a != b;
      }
    EXPECT_TRUE(moved) << codec.names()[k];
  }
}

TEST(Codec, NanGenesTakeTheTemplateValueAndOutOfRangeGenesAreClamped) {
  const Engine e = Navigation();
  const Codec codec(e, FullSpec());
  const int n = codec.dimension();
  ExpectEnginesBitEqual(codec.Decode(std::vector<double>(n, std::nan(""))), e);
  ExpectEnginesBitEqual(codec.Decode(std::vector<double>(n, -7.0)), codec.Decode(std::vector<double>(n, 0.0)));
  ExpectEnginesBitEqual(codec.Decode(std::vector<double>(n, 1e300)), codec.Decode(std::vector<double>(n, 1.0)));
  for (double x : {0.0, 1.0, -HUGE_VAL, HUGE_VAL}) {
    const Engine d = codec.Decode(std::vector<double>(n, x));
    EXPECT_TRUE(d.Validate().empty()) << x;
    for (const char* name : {"goal_distance", "goal_heading", "sector_left", "obstacle_distance"})
      ExpectCovered(In(d, name));
  }
  EXPECT_THROW(codec.Decode(std::vector<double>(n + 1, 0.5)), std::invalid_argument);
}

TEST(Codec, FreePartitionSplitsSharedBreakpointsButKeepsOrderAndCoverage) {
  const Engine e = Navigation();
  TunableSpec spec;
  BreakpointGroup g;
  g.variables = {"goal_distance"};
  g.partition = PartitionMode::kFree;
  spec.breakpoints.push_back(g);
  const Codec codec(e, spec);
  // Interior parameters: Zero.start, Near.b, Far.start (0.5), Near.c, Far.end (2).
  EXPECT_EQ(codec.dimension(), 5);
  ExpectEnginesBitEqual(codec.Decode(codec.template_genome()), e);
  bool split = false;
  for (std::uint64_t i = 0; i < 2000; ++i) {
    const Engine d = codec.Decode(RandomGenome(codec.dimension(), 50000 + i));
    ASSERT_TRUE(d.Validate().empty());
    ExpectSameOrder(In(e, "goal_distance"), In(d, "goal_distance"), false);
    ExpectCovered(In(d, "goal_distance"));
    const auto& t = In(d, "goal_distance").terms;
    split = split || t[0].parameters[0] != t[1].parameters[1];
    // Ties split left foot first: Far starts rising no later than Zero stops.
    EXPECT_LE(t[2].parameters[0], t[0].parameters[0]);
    if (HasFatalFailure()) return;
  }
  EXPECT_TRUE(split);
}

TEST(Codec, SubsetOfTermsLeavesTheOthersUntouchedAndStillOrdered) {
  const Engine e = Navigation();
  TunableSpec spec;
  BreakpointGroup g;
  g.variables = {"obstacle_distance"};
  g.terms = {"Far"};
  g.partition = PartitionMode::kFree;
  spec.breakpoints.push_back(g);
  const Codec codec(e, spec);
  // Near's breakpoints 1.0 and 0.4 are pinned; Far's coincide with them, so kFree gives Far two genes.
  EXPECT_EQ(codec.dimension(), 2);
  for (std::uint64_t i = 0; i < 500; ++i) {
    const Engine d = codec.Decode(RandomGenome(2, 70000 + i));
    EXPECT_EQ(In(d, "obstacle_distance").terms[0].parameters, In(e, "obstacle_distance").terms[0].parameters);
    ExpectSameOrder(In(e, "obstacle_distance"), In(d, "obstacle_distance"), false);
    ExpectCovered(In(d, "obstacle_distance"));
  }
}

TEST(Codec, GaussianAndBellScalesAreGenesAndMirroredTermsShareThem) {
  Engine e;
  e.inputs.push_back(Input("x", -1.0, 1.0,
                           {T("L", TermKind::kGaussian, {-0.5, 0.2}), T("Z", TermKind::kBell, {0.0, 0.3, 2.0}),
                            T("R", TermKind::kGaussian, {0.5, 0.2})}));
  TunableSpec spec;
  BreakpointGroup g;
  g.variables = {"x"};
  g.symmetric = true;
  g.scale_ratio = 2.0;
  spec.breakpoints.push_back(g);
  const Codec codec(e, spec);
  // Knots: 0.5 (0 pinned); scales: R.sigma (shared with L), Z.width.
  ASSERT_EQ(codec.dimension(), 3);
  EXPECT_EQ(codec.names()[1], "x:Z.width");
  EXPECT_EQ(codec.names()[2], "x:R.sigma");
  const Engine low = codec.Decode(std::vector<double>{0.5, 0.0, 0.0});
  const Engine high = codec.Decode(std::vector<double>{0.5, 1.0, 1.0});
  EXPECT_NEAR(low.inputs[0].terms[0].parameters[1], 0.1, 1e-15);
  EXPECT_NEAR(high.inputs[0].terms[2].parameters[1], 0.4, 1e-15);
  EXPECT_NEAR(high.inputs[0].terms[1].parameters[1], 0.6, 1e-15);
  EXPECT_EQ(high.inputs[0].terms[1].parameters[2], 2.0);  // Bell slope is not tuned
  for (std::uint64_t i = 0; i < 200; ++i) {
    const Engine d = codec.Decode(RandomGenome(3, 80000 + i));
    EXPECT_EQ(d.inputs[0].terms[0].parameters[0], -d.inputs[0].terms[2].parameters[0]);
    EXPECT_EQ(d.inputs[0].terms[0].parameters[1], d.inputs[0].terms[2].parameters[1]);
    EXPECT_EQ(d.inputs[0].terms[1].parameters[0], 0.0);
  }
}

TEST(Codec, SymmetricPartitionWithoutACentreKnotKeepsTheGapAcrossTheCentre) {
  Engine e;
  e.inputs.push_back(Input("x", -1.0, 1.0,
                           {T("N", TermKind::kRamp, {0.2, -0.2}), T("P", TermKind::kRamp, {-0.2, 0.2})}));
  TunableSpec spec;
  BreakpointGroup g;
  g.variables = {"x"};
  g.symmetric = true;
  g.bounds.below = g.bounds.above = 0.5;
  spec.breakpoints.push_back(g);
  const Codec codec(e, spec);
  ASSERT_EQ(codec.dimension(), 1);
  const Engine d = codec.Decode(std::vector<double>{0.0});
  const double x = d.inputs[0].terms[1].parameters[1];
  EXPECT_GT(x, 0.0);
  EXPECT_GE(x - d.inputs[0].terms[1].parameters[0], 0.01 * 2.0 * (1 - 1e-12));  // the minimum gap (1% of 2)
  EXPECT_EQ(d.inputs[0].terms[0].parameters[0], x);
  EXPECT_EQ(d.inputs[0].terms[0].parameters[1], -x);
  ExpectCovered(d.inputs[0]);
}

TEST(Codec, EdgeKindsAreSupported) {
  Engine e;
  e.inputs.push_back(Input("x", 0.0, 10.0,
                           {T("Z", TermKind::kZShape, {1.0, 3.0}), T("Pi", TermKind::kPiShape, {1.0, 3.0, 5.0, 7.0}),
                            T("Rect", TermKind::kRectangle, {4.0, 6.0}), T("S", TermKind::kSShape, {5.0, 7.0})}));
  TunableSpec spec;
  BreakpointGroup g;
  g.variables = {"x"};
  spec.breakpoints.push_back(g);
  const Codec codec(e, spec);
  EXPECT_EQ(codec.dimension(), 6);  // 1, 3, 4, 5, 6, 7
  for (std::uint64_t i = 0; i < 1000; ++i) {
    const Engine d = codec.Decode(RandomGenome(6, 90000 + i));
    ASSERT_TRUE(d.Validate().empty());
    ExpectSameOrder(e.inputs[0], d.inputs[0], true);
    ExpectCovered(d.inputs[0]);
  }
}

TEST(Codec, ConstantsMoveWithinTheirBounds) {
  const Engine e = Navigation();
  TunableSpec spec;
  ConstantGroup c;
  c.output = "tracking_w";
  c.terms = {"Left"};
  c.bounds.kind = Bounds::Kind::kDelta;
  c.bounds.below = 0.5;
  c.bounds.above = 1.0;  // 2.0 is beyond the universe: clipped to 1.5
  spec.constants.push_back(c);
  const Codec codec(e, spec);
  ASSERT_EQ(codec.dimension(), 1);
  EXPECT_EQ(codec.names()[0], "tracking_w:Left");
  EXPECT_EQ(codec.Decode(std::vector<double>{0.0}).outputs[1].terms[2].parameters[0], 0.5);
  EXPECT_EQ(codec.Decode(std::vector<double>{1.0}).outputs[1].terms[2].parameters[0], 1.5);
  EXPECT_EQ(codec.Decode(std::vector<double>{0.5}).outputs[1].terms[2].parameters[0], 1.0);
  EXPECT_NEAR(codec.Decode(std::vector<double>{0.75}).outputs[1].terms[2].parameters[0], 1.25, 1e-15);
  EXPECT_EQ(codec.Decode(std::vector<double>{0.0}).outputs[1].terms[0].parameters[0], -1.0);  // untouched
}

TEST(Codec, TemplateOnTheEdgeOfItsRangeHasAnEdgeTemplateGene) {
  const Engine e = Navigation();
  TunableSpec spec;
  ConstantGroup c;
  c.output = "fusion";
  c.terms = {"Track"};  // 1.0 = the maximum of the universe
  spec.constants.push_back(c);
  const Codec codec(e, spec);
  EXPECT_EQ(codec.template_genome(), std::vector<double>{1.0});
  EXPECT_NEAR(codec.Decode(std::vector<double>{0.0}).outputs[2].terms[1].parameters[0], 0.75, 1e-15);
  ExpectEnginesBitEqual(codec.Decode(codec.template_genome()), e);
}

// The realistic template: the hand-made paper controller (configs/controllers).
TEST(Codec, PaperHandmadeControllerWithTheDefaultSpec) {
  const std::string path = std::string(FLCTUNE_SOURCE_DIR) + "/configs/controllers/paper_handmade.fll";
  std::ifstream file(path);
  if (!file) GTEST_SKIP() << "no " << path;
  std::stringstream text;
  text << file.rdbuf();
  const Engine e = ReadFll(text.str(), path);
  ASSERT_TRUE(e.Validate().empty());
  TunableSpec spec = DefaultNavigationSpec();
  for (const char* output : {"tracking_v", "tracking_w", "avoid_v", "avoid_w", "fusion"}) {
    ConstantGroup c;
    c.output = output;
    c.bounds.below = c.bounds.above = 0.1;
    spec.constants.push_back(c);
  }
  const Codec codec(e, spec);
  // heading 2 (0 pinned), distance 5 (0.05 0.3 0.5 1 2), sectors 3 (shared), obstacle 2, constants 4+5+6+7+2.
  EXPECT_EQ(codec.dimension(), 2 + 5 + 3 + 2 + 24);
  EXPECT_EQ(codec.names().size(), static_cast<std::size_t>(codec.dimension()));
  const Engine back = codec.Decode(codec.template_genome());
  ExpectEnginesBitEqual(back, e);
  EXPECT_EQ(WriteFll(back), WriteFll(e));
  EXPECT_EQ(codec.Encode(e), codec.template_genome());
  Engine d;
  for (std::uint64_t i = 0; i < 2000; ++i) {
    const std::vector<double> g = RandomGenome(codec.dimension(), 200000 + i);
    codec.DecodeInto(g.data(), d);
    const std::vector<std::string> problems = d.Validate();
    ASSERT_TRUE(problems.empty()) << "genome " << i << ": " << problems.front();
    for (const InputVariable& v : e.inputs) {
      ExpectSameOrder(v, In(d, v.name), true);
      ExpectCovered(In(d, v.name));
    }
    const InputVariable& h = In(d, "goal_heading");
    for (double x : {0.1, 0.5, 0.9, 1.3, 2.0, 3.0})
      for (int t = 0; t < 5; ++t) {
        const Term& a = h.terms[static_cast<std::size_t>(t)];
        const Term& b = h.terms[static_cast<std::size_t>(4 - t)];
        ASSERT_EQ(Membership(a.kind, a.parameters.data(), static_cast<int>(a.parameters.size()), a.height, x),
                  Membership(b.kind, b.parameters.data(), static_cast<int>(b.parameters.size()), b.height, -x));
      }
    const std::vector<double> again = codec.Encode(d);
    for (std::size_t k = 0; k < g.size(); ++k) ASSERT_NEAR(again[k], g[k], 1e-9) << codec.names()[k];
    if (HasFatalFailure()) return;
  }
}

// Random strong partitions (edge ramps + triangles/trapezoids, or Gaussians),
// random modes and bounds: every decoded genome is valid, ordered and covered.
TEST(Codec, RandomTemplatesAndSpecsAlwaysDecodeToValidPartitions) {
  for (std::uint64_t k = 0; k < 60; ++k) {
    Stream s(StreamKey{7, Purpose::kGeneric, k, 0, 0});
    const int sets = 2 + static_cast<int>(s.UniformInt(5));
    const bool symmetric = s.Uniform() < 0.5;
    const bool gaussian = s.Uniform() < 0.2;
    // Peaks: sorted in [-1, 1]; mirrored when symmetric.
    std::vector<double> peaks;
    for (int i = 0; i < sets; ++i) peaks.push_back(s.Uniform(-1.0, 1.0));
    std::sort(peaks.begin(), peaks.end());
    if (symmetric)
      for (int i = 0; i < sets / 2; ++i) {
        peaks[static_cast<std::size_t>(sets - 1 - i)] = -peaks[static_cast<std::size_t>(i)];
        if (sets % 2 == 1) peaks[static_cast<std::size_t>(sets / 2)] = 0.0;
      }
    std::sort(peaks.begin(), peaks.end());
    if (std::adjacent_find(peaks.begin(), peaks.end()) != peaks.end()) continue;  // a rare duplicate
    std::vector<Term> terms;
    for (int i = 0; i < sets; ++i) {
      const std::size_t u = static_cast<std::size_t>(i);
      const std::string name = "T" + std::to_string(i);
      if (gaussian) {
        terms.push_back(T(name, TermKind::kGaussian, {peaks[u], 0.3}));
      } else if (i == 0) {
        terms.push_back(T(name, TermKind::kRamp, {peaks[1], peaks[0]}));
      } else if (i == sets - 1) {
        terms.push_back(T(name, TermKind::kRamp, {peaks[u - 1], peaks[u]}));
      } else if (!symmetric && s.Uniform() < 0.5) {  // a trapezoid with a plateau of width 0
        terms.push_back(T(name, TermKind::kTrapezoid, {peaks[u - 1], peaks[u], peaks[u], peaks[u + 1]}));
      } else {
        terms.push_back(T(name, TermKind::kTriangle, {peaks[u - 1], peaks[u], peaks[u + 1]}));
      }
    }
    Engine e;
    e.inputs.push_back(Input("x", -1.0, 1.0, terms));
    ASSERT_TRUE(e.Validate().empty());
    TunableSpec spec;
    BreakpointGroup g;
    g.variables = {"x"};
    g.symmetric = symmetric;
    g.partition = s.Uniform() < 0.5 ? PartitionMode::kShared : PartitionMode::kFree;
    g.bounds.below = s.Uniform(0.01, 0.6);
    g.bounds.above = s.Uniform(0.01, 0.6);
    g.min_gap_fraction = s.Uniform(0.001, 0.1);
    spec.breakpoints.push_back(g);
    const Codec codec(e, spec);
    ExpectEnginesBitEqual(codec.Decode(codec.template_genome()), e);
    for (std::uint64_t i = 0; i < 100; ++i) {
      std::vector<double> genome = RandomGenome(codec.dimension(), 300000 + k * 1000 + i);
      if (i < 4)  // the corners too
        for (std::size_t j = 0; j < genome.size(); ++j) genome[j] = ((i >> (j % 2)) & 1) ? 1.0 : 0.0;
      const Engine d = codec.Decode(genome);
      ASSERT_TRUE(d.Validate().empty()) << "template " << k << " genome " << i;
      ExpectSameOrder(e.inputs[0], d.inputs[0], g.partition == PartitionMode::kShared);
      ExpectCovered(d.inputs[0]);
      if (symmetric)
        for (double x : {0.05, 0.3, 0.77})
          for (int t = 0; t < sets; ++t) {
            const Term& a = d.inputs[0].terms[static_cast<std::size_t>(t)];
            const Term& b = d.inputs[0].terms[static_cast<std::size_t>(sets - 1 - t)];
            ASSERT_EQ(Membership(a.kind, a.parameters.data(), static_cast<int>(a.parameters.size()), 1.0, x),
                      Membership(b.kind, b.parameters.data(), static_cast<int>(b.parameters.size()), 1.0, -x))
                << "template " << k;
          }
      if (HasFatalFailure()) return;
    }
  }
}

std::string ErrorOf(const Engine& e, const TunableSpec& spec) {
  try {
    Codec codec(e, spec);
  } catch (const std::invalid_argument& error) {
    return error.what();
  }
  return "";
}

TunableSpec OneGroup(std::vector<std::string> variables, bool symmetric = false) {
  TunableSpec spec;
  BreakpointGroup g;
  g.variables = std::move(variables);
  g.symmetric = symmetric;
  spec.breakpoints.push_back(g);
  return spec;
}

TEST(Codec, SpecsThatDoNotFitTheTemplateAreRefusedByName) {
  Engine e = Navigation();
  EXPECT_NE(ErrorOf(e, OneGroup({"goal_headng"})).find("unknown variable 'goal_headng'"), std::string::npos);
  TunableSpec terms = OneGroup({"goal_distance"});
  terms.breakpoints[0].terms = {"Middle"};
  EXPECT_NE(ErrorOf(e, terms).find("has no term 'Middle'"), std::string::npos);
  // goal_distance is not symmetric around 2.5.
  EXPECT_NE(ErrorOf(e, OneGroup({"goal_distance"}, true)).find("not symmetric"), std::string::npos);
  // Constants are not breakpoints.
  EXPECT_NE(ErrorOf(e, OneGroup({"tracking_v"})).find("'Stop' is a Constant"), std::string::npos);
  // Sectors with different partitions cannot share genes.
  e.inputs[4].terms[1].parameters = {0.5, 1.1, 1.5};
  EXPECT_NE(ErrorOf(e, OneGroup({"sector_left", "sector_right"})).find("'sector_right'"), std::string::npos);
  e = Navigation();
  e.inputs[0].terms[1].kind = TermKind::kCosine;
  e.inputs[0].terms[1].parameters = {0.5, 1.0};
  EXPECT_NE(ErrorOf(e, OneGroup({"goal_distance"})).find("term 'Near' is a Cosine"), std::string::npos);
  e = Navigation();
  TunableSpec constants;
  constants.constants.push_back(ConstantGroup{"goal_distance", {}, {}, true});
  EXPECT_NE(ErrorOf(e, constants).find("unknown output variable 'goal_distance'"), std::string::npos);
  constants.constants[0] = ConstantGroup{"tracking_v", {"Fastest"}, {}, true};
  EXPECT_NE(ErrorOf(e, constants).find("no term 'Fastest'"), std::string::npos);
  constants.constants = {ConstantGroup{"tracking_v", {}, {}, true}, ConstantGroup{"tracking_v", {"Slow"}, {}, true}};
  EXPECT_NE(ErrorOf(e, constants).find("tracking_v.Slow"), std::string::npos);
}

TEST(Codec, InvalidSpecsNameFieldValueAndRule) {
  TunableSpec spec = OneGroup({"goal_distance", "goal_distance"});
  spec.breakpoints[0].min_gap_fraction = 0.0;
  spec.breakpoints[0].scale_ratio = 1.0;
  spec.breakpoints[0].bounds.below = -1.0;
  const std::vector<std::string> problems = spec.Validate();
  auto has = [&](const std::string& text) {
    for (const std::string& p : problems)
      if (p.find(text) != std::string::npos) return true;
    return false;
  };
  EXPECT_TRUE(has("breakpoints[0].min_gap_fraction = 0 (must be in (0, 0.5])"));
  EXPECT_TRUE(has("breakpoints[0].scale_ratio = 1"));
  EXPECT_TRUE(has("breakpoints[0].bounds.below = -1 (must be >= 0)"));
  EXPECT_TRUE(has("'goal_distance' is already tuned"));
  EXPECT_NE(ErrorOf(Navigation(), spec).find("min_gap_fraction"), std::string::npos);
  TunableSpec empty;
  empty.breakpoints.emplace_back();
  EXPECT_FALSE(empty.Validate().empty());
  EXPECT_TRUE(DefaultNavigationSpec().Validate().empty());
}

TEST(Codec, EncodeRefusesAnotherStructure) {
  const Engine e = Navigation();
  const Codec codec(e, DefaultNavigationSpec());
  Engine other = e;
  other.inputs[0].terms.pop_back();
  EXPECT_THROW(codec.Encode(other), std::invalid_argument);
}

TEST(Codec, EnumNamesRoundTrip) {
  for (PartitionMode m : {PartitionMode::kShared, PartitionMode::kFree})
    EXPECT_EQ(PartitionModeFromString(ToString(m)), m);
  for (Bounds::Kind k : {Bounds::Kind::kFractionOfUniverse, Bounds::Kind::kDelta, Bounds::Kind::kInterval})
    EXPECT_EQ(BoundsKindFromString(ToString(k)), k);
  EXPECT_THROW(PartitionModeFromString("strong"), std::invalid_argument);
}

}  // namespace
}  // namespace flctune::core
