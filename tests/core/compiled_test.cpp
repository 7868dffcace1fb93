// The compiled evaluator must give bit-identical outputs to the reference
// evaluator (evaluate.hpp): on every fuzzylite example and on generated
// engines covering every term kind, norm, hedge, activation and
// defuzzifier, on random inputs with NaN and out-of-range values.
#include "flctune/core/compiled.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "flctune/base/random.hpp"
#include "flctune/base/error.hpp"
#include "flctune/core/evaluate.hpp"
#include "flctune/core/fll.hpp"
#include "flctune/core/norms.hpp"

namespace flctune::core {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

bool SameBits(double a, double b) {
  if (std::isnan(a) && std::isnan(b)) return true;
  return std::memcmp(&a, &b, sizeof(double)) == 0;
}

std::string ReadText(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// One input row: mostly inside the range, some outside it, some NaN, some
// exactly on a term parameter (where fuzzylite's 1e-6 tolerance matters).
std::vector<double> RandomRow(const Engine& engine, Stream& rng) {
  std::vector<double> row;
  for (const InputVariable& v : engine.inputs) {
    const double lo = v.minimum, hi = v.maximum, width = hi - lo;
    const double u = rng.Uniform();
    double x;
    if (u < 0.05) {
      x = kNaN;
    } else if (u < 0.15) {
      x = rng.Uniform(lo - 0.5 * width, hi + 0.5 * width);  // out of range, often
    } else if (u < 0.25 && !v.terms.empty()) {
      const Term& t = v.terms[rng.UniformInt(static_cast<std::uint32_t>(v.terms.size()))];
      x = t.parameters.empty() ? lo : t.parameters[rng.UniformInt(static_cast<std::uint32_t>(t.parameters.size()))];
      if (!std::isfinite(x)) x = lo;
      if (rng.Uniform() < 0.5) x += rng.Uniform(-2e-6, 2e-6);
    } else {
      x = rng.Uniform(lo, hi);
    }
    row.push_back(x);
  }
  return row;
}

// One input row on the edges of the piecewise terms: each input is, with
// probability 0.6, a parameter of one of its terms plus one of the offsets
// around fuzzylite's 1e-6 tolerance (or the next double either side),
// else uniform over 1.2 times its range; now and then NaN or infinite.
std::vector<double> EdgeRow(const Engine& engine, Stream& rng) {
  static const double kOffsets[] = {0.0, 4e-7, -4e-7, 9.999999e-7, -9.999999e-7, 1e-6, -1e-6, 1.0000001e-6,
                                    -1.0000001e-6, 2e-6, -2e-6, 1e-5, -1e-5, 1e-3, -1e-3};
  std::vector<double> row;
  for (const InputVariable& v : engine.inputs) {
    const double u = rng.Uniform();
    const double width = v.maximum - v.minimum;
    double x = rng.Uniform(v.minimum - 0.1 * width, v.maximum + 0.1 * width);
    if (u < 0.02) {
      x = kNaN;
    } else if (u < 0.03) {
      x = rng.Uniform() < 0.5 ? std::numeric_limits<double>::infinity() : -std::numeric_limits<double>::infinity();
    } else if (u < 0.63 && !v.terms.empty()) {
      const Term& t = v.terms[rng.UniformInt(static_cast<std::uint32_t>(v.terms.size()))];
      const double p = t.parameters[rng.UniformInt(static_cast<std::uint32_t>(t.parameters.size()))];
      if (std::isfinite(p)) {
        x = p + kOffsets[rng.UniformInt(sizeof kOffsets / sizeof kOffsets[0])];
        const std::uint32_t ulps = rng.UniformInt(3);  // 0, 1 or 2 doubles further up or down
        for (std::uint32_t k = 0; k < ulps; ++k) x = std::nextafter(x, rng.Uniform() < 0.5 ? -INFINITY : INFINITY);
      }
    }
    row.push_back(x);
  }
  return row;
}

// One compiled engine evaluated from two threads at once (each with its own
// Scratch) gives the bits of the same rows evaluated one after the other.
void ExpectShareableBetweenThreads(const Engine& engine, const CompiledEngine& compiled,
                                   std::vector<double> (*row)(const Engine&, Stream&), std::uint64_t seed_a,
                                   std::uint64_t seed_b) {
  auto run = [&](std::uint64_t seed, std::vector<double>* result) {
    Scratch s = compiled.MakeScratch();
    Stream rng(StreamKey{seed, Purpose::kGeneric, 0, 0, 0});
    std::vector<double> out(static_cast<std::size_t>(compiled.output_count()));
    for (int i = 0; i < 5000; ++i) {
      const std::vector<double> in = row(engine, rng);
      compiled.Evaluate(in.data(), s, out.data());
      result->insert(result->end(), out.begin(), out.end());
    }
  };
  std::vector<double> serial_a, serial_b, threaded_a, threaded_b;
  run(seed_a, &serial_a);
  run(seed_b, &serial_b);
  std::thread ta(run, seed_a, &threaded_a), tb(run, seed_b, &threaded_b);
  ta.join();
  tb.join();
  ASSERT_EQ(serial_a.size(), threaded_a.size());
  for (std::size_t i = 0; i < serial_a.size(); ++i) {
    ASSERT_TRUE(SameBits(serial_a[i], threaded_a[i])) << i;
    ASSERT_TRUE(SameBits(serial_b[i], threaded_b[i])) << i;
  }
}

// Runs `rows` rows (from `make_row`, RandomRow by default) through both
// evaluators, as one sequence (so lock-previous state carries over);
// returns the number of finite outputs seen (so a test can check it
// compared real numbers, not only NaN).
int ExpectSameOutputs(const Engine& engine, const std::string& label, std::uint64_t seed, int rows,
                      std::vector<double> (*make_row)(const Engine&, Stream&) = RandomRow) {
  const CompiledEngine compiled = Compile(engine);
  Scratch scratch = compiled.MakeScratch();
  EvaluationState state;
  Stream rng(StreamKey{seed, Purpose::kGeneric, 0, 0, 0});
  std::vector<double> out(engine.outputs.size());
  int mismatches = 0;
  int finite = 0;
  for (int r = 0; r < rows; ++r) {
    const std::vector<double> in = make_row(engine, rng);
    const std::vector<double> expected = Evaluate(engine, in, &state);
    compiled.Evaluate(in.data(), scratch, out.data());
    for (std::size_t o = 0; o < out.size(); ++o) {
      if (std::isfinite(out[o])) ++finite;
      if (!SameBits(expected[o], out[o]) && ++mismatches <= 5) {
        std::ostringstream row;
        row.precision(17);
        for (double x : in) row << x << " ";
        ADD_FAILURE() << label << ": row " << r << " output '" << engine.outputs[o].name << "': reference "
                      << expected[o] << ", compiled " << out[o] << " (inputs " << row.str() << ")";
      }
    }
  }
  return finite;
}

// Most outputs of a generated engine must be numbers.
void ExpectMostlyFinite(const Engine& engine, const std::string& label, std::uint64_t seed, int rows) {
  const int finite = ExpectSameOutputs(engine, label, seed, rows);
  EXPECT_GT(finite, rows * static_cast<int>(engine.outputs.size()) / 2) << label;
}

// ---------------------------------------------------------------------------
// fuzzylite's examples

TEST(CompiledEngine, MatchesReferenceBitForBitOnEveryFuzzyliteExample) {
  const std::filesystem::path root = FLCTUNE_FUZZYLITE_EXAMPLES;
  if (!std::filesystem::exists(root)) GTEST_SKIP() << "fuzzylite examples not installed at " << root;
  int engines = 0, skipped = 0;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(root)) {
    if (entry.path().extension() != ".fll") continue;
    Engine engine;
    try {
      engine = ReadFll(ReadText(entry.path()), entry.path().string());
    } catch (const ParseError& e) {
      // Our one documented gap: fuzzylite's Function term (formula strings).
      ASSERT_NE(std::string(e.what()).find("Function"), std::string::npos) << e.what();
      ++skipped;
      continue;
    }
    const std::vector<std::string> errors = engine.Validate();
    ASSERT_TRUE(errors.empty()) << entry.path() << ": " << errors.front();
    ExpectSameOutputs(engine, entry.path().string(), 1000 + engines, 300);
    ++engines;
  }
  EXPECT_GE(engines, 28);
  EXPECT_LE(skipped, 3);
}

// ---------------------------------------------------------------------------
// Generated engines: every term kind, norm, hedge, activation, defuzzifier.

// Input terms of every kind (universe [0, 1]), with heights and both
// directions of the monotonic ones.
const char* kAllInputTerms = R"(
  term: tri Triangle 0.100 0.400 0.700
  term: trap Trapezoid 0.000 0.200 0.500 0.800 0.900
  term: rect Rectangle 0.300 0.600
  term: up Ramp 0.200 0.900
  term: down Ramp 0.900 0.200
  term: gauss Gaussian 0.500 0.200
  term: gprod GaussianProduct 0.300 0.100 0.600 0.150
  term: bell Bell 0.500 0.200 2.000 0.800
  term: sig Sigmoid 0.500 10.000
  term: sdiff SigmoidDifference 0.250 20.000 20.000 0.750
  term: sprod SigmoidProduct 0.250 20.000 -20.000 0.750
  term: s SShape 0.100 0.800
  term: z ZShape 0.200 0.900
  term: pi PiShape 0.100 0.300 0.600 0.900
  term: cos Cosine 0.500 0.600
  term: spike Spike 0.500 0.400
  term: cc Concave 0.400 0.600
  term: cd Concave 0.600 0.400
  term: bin Binary 0.500 inf
  term: binl Binary 0.500 -inf
  term: disc Discrete 0.000 0.000 0.300 1.000 0.600 0.400 1.000 0.000
)";

const char* kTermNames[] = {"tri", "trap", "rect", "up", "down", "gauss", "gprod", "bell", "sig", "sdiff", "sprod",
                            "s", "z", "pi", "cos", "spike", "cc", "cd", "bin", "binl", "disc"};

struct Config {
  std::string conjunction = "Minimum", disjunction = "Maximum", implication = "Minimum", aggregation = "Maximum";
  std::string defuzzifier = "Centroid 100";
  std::string activation = "General";
};

// A Mamdani engine: x1 (every kind), x2 (three triangles), y (every kind).
// Rules combine and/or/parentheses and every hedge in antecedents and
// consequents; one rule is disabled and one has a weight.
std::string MamdaniFll(const Config& c) {
  std::ostringstream f;
  f << "Engine: generated\n"
    << "InputVariable: x1\n  enabled: true\n  range: 0.000 1.000\n  lock-range: false\n" << kAllInputTerms
    << "InputVariable: x2\n  enabled: true\n  range: 0.000 1.000\n  lock-range: true\n"
    << "  term: lo Triangle -0.500 0.000 0.500\n  term: mid Triangle 0.000 0.500 1.000\n"
    << "  term: hi Triangle 0.500 1.000 1.500\n"
    << "OutputVariable: y\n  enabled: true\n  range: 0.000 1.000\n  lock-range: false\n"
    << "  aggregation: " << c.aggregation << "\n  defuzzifier: " << c.defuzzifier << "\n"
    << "  default: nan\n  lock-previous: true\n" << kAllInputTerms
    << "RuleBlock: rules\n  enabled: true\n  conjunction: " << c.conjunction << "\n  disjunction: " << c.disjunction
    << "\n  implication: " << c.implication << "\n  activation: " << c.activation << "\n";
  const char* hedges[] = {"", "not ", "very ", "somewhat ", "extremely ", "seldom ", "not very ", "very somewhat "};
  const char* x2[] = {"lo", "mid", "hi"};
  int i = 0;
  for (const char* term : kTermNames) {
    const char* h = hedges[i % 8];
    const char* op = i % 3 == 2 ? "or" : "and";
    f << "  rule: if x1 is " << h << term << " " << op << " x2 is " << x2[i % 3] << " then y is "
      << hedges[(i + 3) % 8] << kTermNames[(i * 7 + 3) % 21] << "\n";
    ++i;
  }
  f << "  rule: if (x1 is tri or x1 is very gauss) and (x2 is not mid or x1 is any) then y is cos with 0.500\n";
  f << "  rule: if x1 is up and x2 is hi and x1 is somewhat sig then y is disc\n";
  f << "  rule: if x1 is any then y is spike with 0.200\n";
  return f.str();
}

Engine MustRead(const std::string& text) {
  Engine e = ReadFll(text, "generated.fll");
  const std::vector<std::string> errors = e.Validate();
  EXPECT_TRUE(errors.empty()) << errors.front() << "\n" << text;
  return e;
}

TEST(CompiledEngine, MatchesReferenceForEveryIntegralDefuzzifierAndTermKind) {
  for (const char* d : {"Centroid 100", "Bisector 100", "MeanOfMaximum 100", "SmallestOfMaximum 100",
                        "LargestOfMaximum 100", "Centroid 37", "Bisector 1"}) {
    Config c;
    c.defuzzifier = d;
    ExpectMostlyFinite(MustRead(MamdaniFll(c)), d, 7, 200);
  }
}

TEST(CompiledEngine, MatchesReferenceForEveryTNormAsConjunctionAndImplication) {
  for (const char* t : {"Minimum", "AlgebraicProduct", "BoundedDifference", "DrasticProduct", "EinsteinProduct",
                        "HamacherProduct", "NilpotentMinimum"}) {
    Config c;
    c.conjunction = t;
    ExpectMostlyFinite(MustRead(MamdaniFll(c)), std::string("conjunction ") + t, 11, 150);
    c = Config();
    c.implication = t;
    ExpectMostlyFinite(MustRead(MamdaniFll(c)), std::string("implication ") + t, 13, 150);
  }
}

TEST(CompiledEngine, MatchesReferenceForEverySNormAsDisjunctionAndAggregation) {
  for (const char* s : {"Maximum", "AlgebraicSum", "BoundedSum", "DrasticSum", "EinsteinSum", "HamacherSum",
                        "NilpotentMaximum", "NormalizedSum", "UnboundedSum"}) {
    Config c;
    c.disjunction = s;
    ExpectMostlyFinite(MustRead(MamdaniFll(c)), std::string("disjunction ") + s, 17, 150);
    c = Config();
    c.aggregation = s;
    ExpectMostlyFinite(MustRead(MamdaniFll(c)), std::string("aggregation ") + s, 19, 150);
  }
}

TEST(CompiledEngine, MatchesReferenceForEveryActivationMethod) {
  for (const char* a : {"General", "First", "First 3 0.200", "Last", "Last 2 0.100", "Highest", "Highest 3",
                        "Lowest", "Lowest 4", "Threshold > 0.300", "Threshold <= 0.500", "Threshold == 1.000",
                        "Threshold != 0.000", "Threshold < 0.100", "Threshold >= 0.400", "Proportional"}) {
    Config c;
    c.activation = a;
    ExpectSameOutputs(MustRead(MamdaniFll(c)), std::string("activation ") + a, 23, 150);
  }
}

// Takagi-Sugeno (zero and first order), Tsukamoto and "inverse Tsukamoto"
// outputs side by side, with both weighted defuzzifiers, lock-range,
// lock-previous, a default value, and a chained output read by a later block.
std::string WeightedFll(const std::string& defuzzifier, const std::string& conjunction) {
  std::ostringstream f;
  f << "Engine: weighted\n"
    << "InputVariable: a\n  range: -1.000 1.000\n  lock-range: true\n"
    << "  term: neg Ramp 0.000 -1.000\n  term: zero Triangle -0.500 0.000 0.500\n  term: pos Ramp 0.000 1.000\n"
    << "InputVariable: b\n  range: 0.000 10.000\n"
    << "  term: low ZShape 2.000 6.000\n  term: high SShape 4.000 8.000\n"
    << "InputVariable: off\n  enabled: false\n  range: 0.000 1.000\n  term: t Triangle 0.000 0.500 1.000\n"
    << "OutputVariable: tsk\n  range: -5.000 5.000\n  lock-range: true\n  aggregation: none\n"
    << "  defuzzifier: " << defuzzifier << "\n  default: 0.250\n"
    << "  term: c1 Constant -2.000\n  term: c2 Constant 3.500\n  term: lin Linear 0.500 -0.250 2.000 1.000\n"
    << "OutputVariable: zero_order\n  range: -1.000 1.000\n  aggregation: none\n"
    << "  defuzzifier: " << defuzzifier << "\n  default: nan\n  lock-previous: true\n"
    << "  term: l Constant -0.750\n  term: m Constant 0.000\n  term: r Constant 0.750\n"
    << "OutputVariable: tsukamoto\n  range: 0.000 1.000\n  aggregation: none\n"
    << "  defuzzifier: " << defuzzifier << "\n  default: nan\n"
    << "  term: ramp Ramp 0.000 1.000\n  term: sig Sigmoid 0.500 -20.000\n  term: s SShape 0.100 0.900\n"
    << "  term: z ZShape 0.100 0.900\n  term: conc Concave 0.300 0.800\n"
    << "OutputVariable: inverse\n  range: 0.000 1.000\n  aggregation: Maximum\n"
    << "  defuzzifier: " << defuzzifier << "\n  default: nan\n"
    << "  term: tri Triangle 0.000 0.300 0.600\n  term: gauss Gaussian 0.700 0.100\n"
    << "OutputVariable: chained\n  range: 0.000 1.000\n  aggregation: AlgebraicSum\n"
    << "  defuzzifier: Centroid 50\n  default: nan\n"
    << "  term: small Triangle 0.000 0.250 0.500\n  term: big Triangle 0.500 0.750 1.000\n"
    << "OutputVariable: disabled\n  enabled: false\n  range: 0.000 1.000\n  aggregation: none\n"
    << "  defuzzifier: WeightedAverage\n  term: k Constant 1.000\n"
    << "RuleBlock: first\n  conjunction: " << conjunction << "\n  disjunction: Maximum\n  implication: none\n"
    << "  activation: General\n"
    << "  rule: if a is neg and b is low then tsk is somewhat c1 and zero_order is very l and tsukamoto is ramp and inverse is tri\n"
    << "  rule: if a is zero then tsk is lin and zero_order is m and tsukamoto is sig and inverse is gauss\n"
    << "  rule: if a is pos or b is high then tsk is c2 and zero_order is r and tsukamoto is s\n"
    << "  rule: if a is very pos and b is somewhat high then tsukamoto is z and disabled is k with 0.700\n"
    << "  rule: if a is not zero and off is t then tsukamoto is conc and zero_order is very l\n"
    << "RuleBlock: disabled_block\n  enabled: false\n  conjunction: Minimum\n  implication: none\n"
    << "  rule: if a is neg then tsk is c2\n"
    << "RuleBlock: chain\n  conjunction: Minimum\n  disjunction: Maximum\n  implication: AlgebraicProduct\n"
    << "  activation: General\n"
    << "  rule: if inverse is tri then chained is small\n"
    << "  rule: if inverse is not gauss or tsukamoto is any then chained is big with 0.600\n";
  return f.str();
}

TEST(CompiledEngine, MatchesReferenceForTakagiSugenoTsukamotoAndChainedOutputs) {
  for (const char* d : {"WeightedAverage Automatic", "WeightedSum Automatic", "WeightedAverage TakagiSugeno",
                        "WeightedAverage Tsukamoto", "WeightedSum TakagiSugeno"}) {
    for (const char* t : {"Minimum", "AlgebraicProduct", "EinsteinProduct"}) {
      ExpectSameOutputs(MustRead(WeightedFll(d, t)), std::string(d) + " / " + t, 29, 300);
    }
  }
}

TEST(CompiledEngine, MatchesReferenceOnThePaperController) {
  const std::string path = std::string(FLCTUNE_SOURCE_DIR) + "/configs/controllers/paper_handmade.fll";
  const Engine engine = MustRead(ReadText(path));
  ExpectMostlyFinite(engine, path, 31, 2000);
}

// The compiled evaluator has branch-free versions of Triangle, Trapezoid
// and Ramp; each term's degree is read back exactly (WeightedSum of the
// constant 1), at every breakpoint, around the 1e-6 tolerance, at
// infinities and NaN, for shoulders, degenerate and falling shapes.
TEST(CompiledEngine, BranchFreeMembershipsEqualMembershipAtEveryEdge) {
  const std::vector<std::string> terms = {
      "Triangle 0.2 0.5 0.8", "Triangle 0.2 0.2 0.8", "Triangle 0.2 0.8 0.8", "Triangle -inf 0.3 0.6",
      "Triangle 0.3 0.6 inf", "Triangle 0.5 0.5 0.5", "Triangle 0.1 0.4 0.9 0.7", "Trapezoid 0.1 0.3 0.6 0.9",
      "Trapezoid 0.1 0.1 0.6 0.9", "Trapezoid 0.1 0.3 0.3 0.9", "Trapezoid -inf 0.2 0.4 0.8",
      "Trapezoid 0.2 0.4 0.8 inf", "Trapezoid 0.3 0.3 0.3 0.3", "Trapezoid 0.0 0.2 0.7 0.9 0.4",
      "Ramp 0.2 0.8", "Ramp 0.8 0.2", "Ramp 0.5 0.5", "Ramp 0.5 0.5000005", "Ramp 0.1 0.9 0.6"};
  std::ostringstream f;
  f << "Engine: edges\nInputVariable: x\n  range: 0 1\n";
  for (std::size_t i = 0; i < terms.size(); ++i) f << "  term: t" << i << " " << terms[i] << "\n";
  for (std::size_t i = 0; i < terms.size(); ++i) {
    f << "OutputVariable: y" << i << "\n  range: 0 1\n  aggregation: none\n  defuzzifier: WeightedSum TakagiSugeno\n"
      << "  default: nan\n  term: one Constant 1\n";
  }
  f << "RuleBlock: r\n  activation: General\n";
  for (std::size_t i = 0; i < terms.size(); ++i) f << "  rule: if x is t" << i << " then y" << i << " is one\n";
  const Engine engine = MustRead(f.str());
  const CompiledEngine compiled = Compile(engine);
  Scratch scratch = compiled.MakeScratch();
  std::vector<double> xs = {kNaN, std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
                            -1.0, 2.0};
  for (double p : {0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.5000005, 0.6, 0.7, 0.8, 0.9, 1.0}) {
    for (double dx : {0.0, 4e-7, -4e-7, 1e-6, -1e-6, 1.0000001e-6, -1.0000001e-6, 2e-6, -2e-6, 1e-3, -1e-3}) {
      xs.push_back(p + dx);
    }
  }
  Stream rng(StreamKey{99, Purpose::kGeneric, 0, 0, 0});
  for (int i = 0; i < 2000; ++i) xs.push_back(rng.Uniform(-0.1, 1.1));
  std::vector<double> out;
  int finite = 0;
  for (double x : xs) {
    const std::vector<double> expected = Evaluate(engine, {x});
    compiled.Evaluate({x}, scratch, out);
    for (std::size_t o = 0; o < out.size(); ++o) {
      finite += std::isfinite(out[o]);
      EXPECT_TRUE(SameBits(expected[o], out[o]))
          << terms[o] << " at x = " << x << ": reference " << expected[o] << ", compiled " << out[o];
    }
  }
  EXPECT_GT(finite, 5000);
}

// ---------------------------------------------------------------------------
// The interval grid engine (one TSK rule block, a complete grid over
// Triangle/Trapezoid/Ramp partitions): chosen by Compile, bit-identical.

// A grid engine: `inputs` inputs on [0, 10] with `terms` terms each (a
// partition: falling shoulder, peaks, rising shoulder), every tuple of one
// term per input as a rule, `outputs` zero-order TSK outputs.
struct GridConfig {
  int inputs = 2, terms = 3, outputs = 2;
  std::string conjunction = "AlgebraicProduct";
  std::string defuzzifier = "WeightedAverage TakagiSugeno";
  bool shuffle = false;          // rules in a random order (not the tuple order)
  bool weights = false;          // `with w`, w in [0, 1]
  bool heights = false;          // term heights != 1
  bool trapezoids = false;       // Trapezoid peaks and shoulders (the clipped rising edge)
  bool overlap = false;          // peaks twice as wide: three terms overlap
  bool close = false;            // two breakpoints 5e-7 apart (within the tolerance)
  bool reversed = false;         // rules name the inputs last first
  bool lock = false;             // lock-range on inputs and outputs, lock-previous, default nan
  bool gaps = false;             // narrow terms: some inputs fire no rule (default or previous value)
  std::uint64_t seed = 1;
};

std::string GridFll(const GridConfig& c) {
  Stream rng(StreamKey{c.seed, Purpose::kGeneric, 0, 0, 0});
  std::ostringstream f;
  f.precision(17);
  f << "Engine: grid\n";
  for (int i = 0; i < c.inputs; ++i) {
    f << "InputVariable: x" << i << "\n  enabled: true\n  range: 0 10\n  lock-range: " << (c.lock ? "true" : "false")
      << "\n";
    std::vector<double> b;  // breakpoints, increasing
    for (int j = 0; j < c.terms; ++j) b.push_back(10.0 * (j + rng.Uniform(0.2, 0.8)) / c.terms);
    if (c.close && c.terms >= 3) b[2] = b[1] + 5e-7;
    auto height = [&]() { return c.heights ? " " + std::to_string(0.25 + 0.75 * rng.Uniform()) : std::string(); };
    for (int j = 0; j < c.terms; ++j) {
      const int span = c.overlap ? 2 : 1;
      double lo = j - span >= 0 ? b[j - span] : b[0] - 1.0, hi = j + span < c.terms ? b[j + span] : b[j] + 1.0;
      if (c.gaps) {
        lo = b[j] - 0.25 * (10.0 / c.terms);
        hi = b[j] + 0.25 * (10.0 / c.terms);
      }
      f << "  term: t" << j << " ";
      if (j == 0) {
        if (c.trapezoids) f << "Trapezoid -1 -0.5 " << b[0] << " " << hi;
        else f << "Ramp " << hi << " " << b[0];
      } else if (j == c.terms - 1) {
        if (c.trapezoids) f << "Trapezoid " << lo << " " << b[j] << " 10.5 11";
        else f << "Ramp " << lo << " " << b[j];
      } else if (c.trapezoids) {
        f << "Trapezoid " << lo << " " << b[j] << " " << b[j] + 0.05 << " " << hi;
      } else {
        f << "Triangle " << lo << " " << b[j] << " " << hi;
      }
      f << height() << "\n";
    }
  }
  for (int o = 0; o < c.outputs; ++o) {
    f << "OutputVariable: y" << o << "\n  enabled: true\n  range: -1 1\n  lock-range: " << (c.lock ? "true" : "false")
      << "\n  aggregation: none\n  defuzzifier: " << c.defuzzifier << "\n  default: " << (c.lock ? "nan" : "0.125")
      << "\n  lock-previous: " << (c.lock ? "true" : "false") << "\n";
    // c0 is a zero (-0 for odd seeds: its products are -0, as the reference's).
    const double zero = c.seed % 2 == 1 ? -0.0 : 0.0;
    for (int k = 0; k < 5; ++k) f << "  term: c" << k << " Constant " << (k == 0 ? zero : rng.Uniform(-1.5, 1.5)) << "\n";
  }
  f << "RuleBlock: rules\n  enabled: true\n  conjunction: " << c.conjunction
    << "\n  disjunction: Maximum\n  implication: none\n  activation: General\n";
  std::vector<std::string> rules;
  int count = 1;
  for (int i = 0; i < c.inputs; ++i) count *= c.terms;
  for (int r = 0; r < count; ++r) {
    std::ostringstream rule;
    rule << "  rule: if ";
    for (int k = 0; k < c.inputs; ++k) {
      const int i = c.reversed ? c.inputs - 1 - k : k;
      int j = r;
      for (int q = c.inputs - 1; q > i; --q) j /= c.terms;
      rule << (k > 0 ? " and " : "") << "x" << i << " is t" << j % c.terms;
    }
    rule << " then ";
    for (int o = 0; o < c.outputs; ++o) rule << (o > 0 ? " and " : "") << "y" << o << " is c" << rng.UniformInt(5);
    if (c.weights) rule << " with " << (r % 7 == 0 ? 1.0 : r % 7 == 1 ? 0.0 : rng.Uniform());
    rules.push_back(rule.str());
  }
  if (c.shuffle) {
    for (std::size_t i = rules.size(); i > 1; --i) std::swap(rules[i - 1], rules[rng.UniformInt(static_cast<std::uint32_t>(i))]);
  }
  for (const std::string& r : rules) f << r << "\n";
  return f.str();
}

void ExpectIntervalGridMatches(const GridConfig& c, const std::string& label) {
  const Engine engine = MustRead(GridFll(c));
  EXPECT_TRUE(Compile(engine).uses_interval_grid()) << label << "\n" << GridFll(c);
  ExpectMostlyFinite(engine, label + " (random rows)", c.seed + 100, 1500);
  ExpectSameOutputs(engine, label + " (edge rows)", c.seed + 200, 3000, EdgeRow);
}

TEST(CompiledEngine, IntervalGridMatchesReferenceOnGridEngines) {
  for (const char* conjunction : {"AlgebraicProduct", "Minimum"}) {
    for (int inputs = 1; inputs <= 4; ++inputs) {
      GridConfig c;
      c.conjunction = conjunction;
      c.inputs = inputs;
      c.terms = inputs == 4 ? 3 : 4;
      c.outputs = 1 + inputs % 4;
      c.seed = static_cast<std::uint64_t>(10 * inputs);
      const std::string label = std::string(conjunction) + " L=" + std::to_string(inputs);
      ExpectIntervalGridMatches(c, label);
      c.shuffle = true;
      c.terms = inputs == 4 ? 2 : 3;  // < 64 rules: out of order, the fired rules are one 64-bit set
      ExpectIntervalGridMatches(c, label + " shuffled");
    }
    GridConfig c;
    c.conjunction = conjunction;
    c.inputs = 3;
    c.weights = c.heights = c.shuffle = true;
    c.seed = 50;
    ExpectIntervalGridMatches(c, std::string(conjunction) + " weights, heights");
    c = GridConfig();
    c.conjunction = conjunction;
    c.trapezoids = c.reversed = true;
    c.seed = 60;
    ExpectIntervalGridMatches(c, std::string(conjunction) + " trapezoids, reversed positions");
    c = GridConfig();
    c.conjunction = conjunction;
    c.terms = 5;
    c.overlap = c.close = true;
    c.seed = 70;
    ExpectIntervalGridMatches(c, std::string(conjunction) + " overlapping, close breakpoints");
    c = GridConfig();
    c.conjunction = conjunction;
    c.lock = true;
    c.defuzzifier = "WeightedSum TakagiSugeno";
    c.seed = 80;
    ExpectIntervalGridMatches(c, std::string(conjunction) + " lock-range, lock-previous, WeightedSum");
    c.defuzzifier = "WeightedAverage Automatic";
    c.shuffle = true;
    c.seed = 90;
    ExpectIntervalGridMatches(c, std::string(conjunction) + " lock-range, lock-previous, Automatic");
    c.gaps = true;
    c.seed = 91;
    ExpectIntervalGridMatches(c, std::string(conjunction) + " gaps, lock-previous");
    c = GridConfig();
    c.conjunction = conjunction;
    c.gaps = true;
    c.seed = 93;
    ExpectIntervalGridMatches(c, std::string(conjunction) + " gaps, default value");
  }
}

// The engine of one rule block of `full` and only the variables it uses
// (as the benchmark cuts the paper's controller).
Engine ExtractBlock(const Engine& full, const std::string& name) {
  Engine e;
  e.name = name;
  std::vector<int> input_map(full.inputs.size(), -1), output_map(full.outputs.size(), -1);
  for (const RuleBlock& block : full.rule_blocks) {
    if (block.name != name) continue;
    RuleBlock b = block;
    for (Rule& r : b.rules) {
      for (ExpressionNode& n : r.antecedent.nodes) {
        if (n.kind != ExpressionNode::Kind::kProposition) continue;
        VariableRef& v = n.proposition.variable;
        std::vector<int>& map = v.role == VariableRef::Role::kInput ? input_map : output_map;
        if (map[static_cast<std::size_t>(v.index)] < 0) {
          if (v.role == VariableRef::Role::kInput) {
            map[static_cast<std::size_t>(v.index)] = static_cast<int>(e.inputs.size());
            e.inputs.push_back(full.inputs[static_cast<std::size_t>(v.index)]);
          } else {
            map[static_cast<std::size_t>(v.index)] = static_cast<int>(e.outputs.size());
            e.outputs.push_back(full.outputs[static_cast<std::size_t>(v.index)]);
          }
        }
        v.index = map[static_cast<std::size_t>(v.index)];
      }
      for (Conclusion& c : r.consequent) {
        if (output_map[static_cast<std::size_t>(c.output)] < 0) {
          output_map[static_cast<std::size_t>(c.output)] = static_cast<int>(e.outputs.size());
          e.outputs.push_back(full.outputs[static_cast<std::size_t>(c.output)]);
        }
        c.output = output_map[static_cast<std::size_t>(c.output)];
      }
    }
    e.rule_blocks.push_back(b);
  }
  return e;
}

TEST(CompiledEngine, IntervalGridRunsThePaperBlocksBitForBit) {
  const std::string path = std::string(FLCTUNE_SOURCE_DIR) + "/configs/controllers/paper_handmade.fll";
  const Engine full = MustRead(ReadText(path));
  for (const char* name : {"tracking", "avoidance", "fusion"}) {
    const Engine e = ExtractBlock(full, name);
    ASSERT_TRUE(e.Validate().empty()) << name;
    EXPECT_TRUE(Compile(e).uses_interval_grid()) << name;
    ExpectMostlyFinite(e, name, 41, 3000);
    ExpectSameOutputs(e, std::string(name) + " (edge rows)", 43, 5000, EdgeRow);
  }
  EXPECT_FALSE(Compile(full).uses_interval_grid());  // three blocks: the general path
}

// The interval grid engine keeps the contract: const, shared between
// threads, every thread with its own Scratch, the same bits as serially.
TEST(CompiledEngine, IntervalGridIsShareableBetweenThreads) {
  GridConfig c;
  c.inputs = 3;
  c.lock = true;  // lock-previous: state in the Scratch
  c.shuffle = true;
  const Engine engine = MustRead(GridFll(c));
  const CompiledEngine compiled = Compile(engine);
  ASSERT_TRUE(compiled.uses_interval_grid());
  ExpectShareableBetweenThreads(engine, compiled, EdgeRow, 3, 4);
}

// What the interval grid does not cover stays on the general path (and
// still agrees with the reference).
TEST(CompiledEngine, IntervalGridLeavesOtherEnginesToTheGeneralPath) {
  const std::string base = GridFll(GridConfig());
  ASSERT_TRUE(Compile(MustRead(base)).uses_interval_grid());
  auto replaced = [&](const std::string& from, const std::string& to) {
    std::string text = base;
    const std::size_t at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) text.replace(at, from.size(), to);
    return text;
  };
  const std::size_t first_rule = base.find("  rule: ");
  const std::size_t second_rule = base.find("  rule: ", first_rule + 1);
  const std::string without_first_rule = base.substr(0, first_rule) + base.substr(second_rule);
  const std::string first = base.substr(first_rule, second_rule - first_rule);
  std::vector<std::pair<std::string, std::string>> cases = {
      {"a Gaussian term", replaced("term: t1 Triangle", "term: t1 Gaussian 5 1 #")},
      {"an incomplete grid", without_first_rule},
      {"a duplicated rule", base + first},
      {"a hedge", replaced("if x0 is t0", "if x0 is very t0")},
      {"an or", replaced("x0 is t0 and", "x0 is t0 or")},
      {"a Linear output term", replaced("term: c1 Constant", "term: c1 Linear 0.5 0.25 #")},
      {"a Tsukamoto output", replaced("defuzzifier: WeightedAverage TakagiSugeno", "defuzzifier: WeightedAverage Tsukamoto")},
      {"Highest activation", replaced("activation: General", "activation: Highest 2")},
      {"EinsteinProduct", replaced("conjunction: AlgebraicProduct", "conjunction: EinsteinProduct")},
      {"a second block", base + "RuleBlock: more\n  activation: General\n  rule: if x0 is t1 then y0 is c2\n"},
      {"a disabled input", replaced("InputVariable: x1\n  enabled: true", "InputVariable: x1\n  enabled: false")},
  };
  GridConfig big;  // 64 rules out of tuple order: more than one 64-bit set
  big.inputs = 3;
  big.terms = 4;
  big.shuffle = true;
  cases.emplace_back("64 shuffled rules", GridFll(big));
  for (const auto& [label, text] : cases) {
    std::string fll = text;
    // "#" ends a replaced term's parameters: drop the rest of that line.
    for (std::size_t at = fll.find('#'); at != std::string::npos; at = fll.find('#')) fll.erase(at, fll.find('\n', at) - at);
    const Engine e = MustRead(fll);
    EXPECT_FALSE(Compile(e).uses_interval_grid()) << label;
    ExpectSameOutputs(e, label, 47, 800);
    ExpectSameOutputs(e, label + " (edge rows)", 53, 800, EdgeRow);
  }
}

// ---------------------------------------------------------------------------
// Analytical cases and behaviour.

TEST(CompiledEngine, ZeroOrderTskWeightedAverageIsTheWeightedMeanOfConstants) {
  const Engine e = MustRead(
      "Engine: e\nInputVariable: x\n  range: 0 1\n  term: a Ramp 1 0\n  term: b Ramp 0 1\n"
      "OutputVariable: y\n  range: 0 10\n  aggregation: none\n  defuzzifier: WeightedAverage\n"
      "  term: lo Constant 2\n  term: hi Constant 8\n"
      "RuleBlock: r\n  activation: General\n  rule: if x is a then y is lo\n  rule: if x is b then y is hi\n");
  const CompiledEngine c = Compile(e);
  Scratch s = c.MakeScratch();
  std::vector<double> out;
  c.Evaluate({0.25}, s, out);
  EXPECT_DOUBLE_EQ(out[0], (0.75 * 2 + 0.25 * 8) / 1.0);
  c.Evaluate({1.0}, s, out);
  EXPECT_DOUBLE_EQ(out[0], 8.0);
  c.Evaluate({kNaN}, s, out);  // no rule fires: default nan
  EXPECT_TRUE(std::isnan(out[0]));
}

TEST(CompiledEngine, CentroidOfASymmetricTriangleIsItsPeak) {
  const Engine e = MustRead(
      "Engine: e\nInputVariable: x\n  range: 0 1\n  term: a Triangle 0 0.5 1\n"
      "OutputVariable: y\n  range: 0 1\n  aggregation: Maximum\n  defuzzifier: Centroid 200\n"
      "  term: t Triangle 0.2 0.4 0.6\n"
      "RuleBlock: r\n  implication: Minimum\n  rule: if x is a then y is t\n");
  const CompiledEngine c = Compile(e);
  Scratch s = c.MakeScratch();
  std::vector<double> out;
  for (double x : {0.1, 0.5, 0.8}) {
    c.Evaluate({x}, s, out);
    EXPECT_NEAR(out[0], 0.4, 1e-12) << "x = " << x;  // clipped symmetric triangle: centroid at its axis
  }
}

TEST(CompiledEngine, LockPreviousValueLivesInTheScratchAndResetForgetsIt) {
  const Engine e = MustRead(
      "Engine: e\nInputVariable: x\n  range: 0 1\n  term: a Ramp 0 1\n"
      "OutputVariable: y\n  range: 0 10\n  aggregation: none\n  defuzzifier: WeightedAverage\n"
      "  default: -1\n  lock-previous: true\n  term: k Linear 4 1\n"
      "RuleBlock: r\n  rule: if x is a then y is k\n");
  const CompiledEngine c = Compile(e);
  Scratch s1 = c.MakeScratch(), s2 = c.MakeScratch();
  std::vector<double> out;
  c.Evaluate({0.5}, s1, out);
  EXPECT_DOUBLE_EQ(out[0], 3.0);  // 4 * 0.5 + 1
  c.Evaluate({0.0}, s1, out);     // Ramp(0) = 0: no rule fires -> previous value
  EXPECT_DOUBLE_EQ(out[0], 3.0);
  c.Evaluate({0.0}, s2, out);     // another scratch has no history -> default
  EXPECT_DOUBLE_EQ(out[0], -1.0);
  s1.Reset();
  c.Evaluate({0.0}, s1, out);
  EXPECT_DOUBLE_EQ(out[0], -1.0);
}

TEST(CompiledEngine, IsConstAndShareableBetweenThreads) {
  const std::string path = std::string(FLCTUNE_SOURCE_DIR) + "/configs/controllers/paper_handmade.fll";
  const Engine engine = MustRead(ReadText(path));
  ExpectShareableBetweenThreads(engine, Compile(engine), RandomRow, 1, 2);
}

TEST(CompiledEngine, FindsVariablesByName) {
  const std::string path = std::string(FLCTUNE_SOURCE_DIR) + "/configs/controllers/paper_handmade.fll";
  const CompiledEngine c = Compile(MustRead(ReadText(path)));
  EXPECT_EQ(c.input_count(), 6);
  EXPECT_EQ(c.output_count(), 5);
  EXPECT_EQ(c.FindInput("sector_center"), 3);
  EXPECT_EQ(c.input_name(3), "sector_center");
  EXPECT_EQ(c.FindOutput("fusion"), 4);
  EXPECT_EQ(c.FindInput("nope"), -1);
  EXPECT_EQ(c.FindOutput("goal_distance"), -1);
}

TEST(CompiledEngine, CompileRejectsAnInvalidEngine) {
  Engine e;
  e.name = "broken";
  InputVariable v;
  v.name = "x";
  v.minimum = 1.0;
  v.maximum = 0.0;  // empty range
  e.inputs.push_back(v);
  ASSERT_FALSE(e.Validate().empty());
  try {
    Compile(e);
    FAIL() << "Compile accepted an invalid engine";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("broken"), std::string::npos) << error.what();
  }
}

TEST(CompiledEngine, VectorOverloadChecksSizes) {
  const Engine e = MustRead(
      "Engine: e\nInputVariable: x\n  range: 0 1\n  term: a Ramp 0 1\n"
      "OutputVariable: y\n  range: 0 1\n  aggregation: none\n  defuzzifier: WeightedAverage\n"
      "  term: k Constant 1\nRuleBlock: r\n  rule: if x is a then y is k\n");
  const CompiledEngine c = Compile(e);
  Scratch s = c.MakeScratch();
  std::vector<double> out;
  EXPECT_THROW(c.Evaluate({0.1, 0.2}, s, out), std::invalid_argument);
  Scratch foreign = CompiledEngine().MakeScratch();
  EXPECT_THROW(c.Evaluate({0.1}, foreign, out), std::invalid_argument);
  c.Evaluate({0.7}, s, out);
  EXPECT_EQ(out.size(), 1u);
  EXPECT_DOUBLE_EQ(out[0], 1.0);
}

}  // namespace
}  // namespace flctune::core
