// Malformed rule sets: each file of tests/fixtures/core/bad/ gives a located
// ParseError with the expected line and message; generated damage
// (truncation at every line, random byte edits, deep nesting, huge inputs)
// gives a ParseError or a valid engine, never a crash, a hang or another
// exception type.
#include <gtest/gtest.h>

#include <functional>

#include "core/format_testing.hpp"
#include "flctune/base/random.hpp"
#include "flctune/base/error.hpp"
#include "flctune/core/fcl.hpp"
#include "flctune/core/fis.hpp"
#include "flctune/core/json_format.hpp"

namespace flctune::core {
namespace {

using Reader = std::function<Engine(const std::string&, const std::string&)>;

Reader ReaderFor(const std::string& ext) {
  if (ext == "fis") return ReadFis;
  if (ext == "fcl") return ReadFcl;
  return ReadJson;
}

struct BadCase {
  const char* file;     // under bad/
  int line;             // expected ParseError::line()
  const char* message;  // expected substring of what()
};

// One file per defect per format.
const BadCase kCorpus[] = {
    {"fis/truncated_terms.fis", 23, "NumMFs=2 but the section has 1 MF lines"},
    {"fis/truncated_rules.fis", 6, "NumRules=2 but the file has 1 rule rows"},
    {"fis/unknown_term.fis", 17, "unknown term type 'trianglemf'"},
    {"fis/wrong_arity.fis", 17, "Triangle takes 3 parameters"},
    {"fis/nan_parameter.fis", 17, "Triangle parameter 2 is nan"},
    {"fis/undefined_term.fis", 28, "term code 3 refers to term 3 of 'service', which has 2 terms"},
    {"fis/undefined_variable.fis", 28, "expected 1 input codes, found 2"},
    {"fis/huge_number.fis", 15, "number '1e400' does not fit a double"},
    {"fis/long_number.fis", 17, "does not fit a double"},
    {"fis/empty.fis", 0, "expected [System], found no section"},
    {"fis/binary_garbage.fis", 1, "expected a section header such as [System], found '\\x7fELF"},
    {"fis/bad_connector.fis", 28, "expected connector 1 (and) or 2 (or), found '3'"},
    {"fis/unknown_method.fis", 7, "unknown AndMethod 'minimum_please'"},
    {"fis/bad_weight.fis", 29, "expected a rule weight in [0, 1], found '2'"},
    {"fis/section_order.fis", 13, "expected [Input1]"},
    {"fis/no_section.fis", 1, "expected a section header"},

    {"fcl/truncated.fcl", 20, "expected END_DEFUZZIFY for the block opened on line 17, found end of file"},
    {"fcl/unknown_term.fcl", 13, "unknown term type 'trapezium'"},
    {"fcl/wrong_arity.fcl", 19, "Triangle takes 3 parameters"},
    {"fcl/nan_parameter.fcl", 19, "Triangle parameter 2 is nan"},
    {"fcl/undefined_variable.fcl", 29, "unknown variable 'speed'"},
    {"fcl/undefined_term.fcl", 30, "unknown term 'great' of variable 'service'"},
    {"fcl/undeclared_fuzzify.fcl", 11, "undeclared input variable 'speed'"},
    {"fcl/huge_number.fcl", 12, "number '1e400' does not fit a double"},
    {"fcl/long_number.fcl", 13, "does not fit a double"},
    {"fcl/empty.fcl", 0, "expected FUNCTION_BLOCK, found an empty file"},
    {"fcl/binary_garbage.fcl", 1, "found '\\x7fELF"},
    {"fcl/unknown_method.fcl", 21, "unknown METHOD 'XYZ'"},
    {"fcl/unterminated_comment.fcl", 2, "expected the end of this comment"},
    {"fcl/missing_then.fcl", 29, "expected 'then', found 'tip'"},
    {"fcl/unknown_keyword.fcl", 22, "found 'ACCUMULATE'"},

    {"json/truncated.json", 13, "malformed JSON: syntax error while parsing array - unexpected end of input"},
    {"json/unknown_term.json", 5, "unknown term type 'Triangel'"},
    {"json/wrong_arity.json", 5, "Triangle takes 3 parameters"},
    {"json/nan_parameter.json", 5, "Triangle parameter 2 is nan"},
    {"json/undefined_variable.json", 16, "unknown variable 'speed'"},
    {"json/undefined_term.json", 17, "unknown term 'great' of variable 'service'"},
    {"json/huge_number.json", 4, "number '1e400' does not fit a double"},
    {"json/long_number.json", 9, "does not fit a double"},
    {"json/empty.json", 0, "expected a JSON object, found an empty file"},
    {"json/binary_garbage.json", 1, "malformed JSON"},
    {"json/unknown_key.json", 4, "unknown key 'rnage'"},
    {"json/duplicate_key.json", 9, "duplicate key 'name'"},
    {"json/wrong_type.json", 4, "expected 'range': [minimum, maximum]"},
    {"json/unknown_norm.json", 15, "unknown T-norm 'Minimal'"},
    {"json/not_an_object.json", 1, "expected an object, found an array"},
};

TEST(BadInput, ValidBaseFilesParse) {
  for (const char* name : {"valid.fis", "valid.fcl", "valid.json"}) {
    const std::string ext = std::string(name).substr(6);
    const auto path = testing::FixturesDir() / name;
    ASSERT_TRUE(std::filesystem::exists(path)) << path;
    Engine e;
    ASSERT_NO_THROW(e = ReaderFor(ext)(testing::ReadText(path), name)) << name;
    EXPECT_EQ(e.inputs.size(), 1u);
    EXPECT_EQ(e.outputs.size(), 1u);
    ASSERT_EQ(e.rule_blocks.size(), 1u);
    EXPECT_EQ(e.rule_blocks[0].rules.size(), 2u);
  }
}

TEST(BadInput, EveryCorpusFileGivesItsLocatedError) {
  int checked = 0;
  for (const BadCase& c : kCorpus) {
    SCOPED_TRACE(c.file);
    const auto path = testing::FixturesDir() / "bad" / c.file;
    ASSERT_TRUE(std::filesystem::exists(path)) << path;
    const std::string ext = path.extension().string().substr(1);
    const std::string source = std::string("bad/") + c.file;
    try {
      ReaderFor(ext)(testing::ReadText(path), source);
      ADD_FAILURE() << "no error";
    } catch (const ParseError& e) {
      EXPECT_EQ(e.line(), c.line) << e.what();
      EXPECT_NE(std::string(e.what()).find(c.message), std::string::npos) << e.what();
      EXPECT_EQ(e.file(), source);
      const std::string prefix = c.line > 0 ? source + ":" + std::to_string(c.line) + ": " : source + ": ";
      EXPECT_EQ(std::string(e.what()).rfind(prefix, 0), 0u) << e.what();
    }
    ++checked;
  }
  // Every file in the corpus folder is in the table.
  int files = 0;
  for (const auto& dir : std::filesystem::directory_iterator(testing::FixturesDir() / "bad")) {
    for (const auto& f : std::filesystem::directory_iterator(dir.path())) files += f.is_regular_file() ? 1 : 0;
  }
  EXPECT_EQ(files, checked);
}

// Reading must end in a ParseError or an engine: anything else (another
// exception type, a crash under the sanitizers, a hang) fails.
void ExpectParseErrorOrEngine(const Reader& read, const std::string& text, const std::string& label) {
  try {
    read(text, label);
  } catch (const ParseError&) {
  } catch (const std::exception& e) {
    ADD_FAILURE() << label << ": " << typeid(e).name() << ": " << e.what();
  }
}

std::vector<std::pair<std::string, std::string>> Samples() {
  std::vector<std::pair<std::string, std::string>> out;  // (ext, text)
  for (const char* ext : {"fis", "fcl", "json"}) {
    out.emplace_back(ext, testing::ReadText(testing::FixturesDir() / (std::string("valid.") + ext)));
  }
  for (const std::string& base : testing::ExampleBases(".fis")) {
    out.emplace_back("fis", testing::ReadText(testing::ExamplesDir() / (base + ".fis")));
  }
  for (const std::string& base : testing::ExampleBases(".fcl")) {
    out.emplace_back("fcl", testing::ReadText(testing::ExamplesDir() / (base + ".fcl")));
  }
  return out;
}

TEST(BadInput, TruncationAtEveryLineIsAnErrorOrAnEngine) {
  int truncations = 0, errors = 0;
  for (const auto& [ext, text] : Samples()) {
    const Reader read = ReaderFor(ext);
    for (std::size_t at = text.find('\n'); at != std::string::npos; at = text.find('\n', at + 1)) {
      const std::string prefix = text.substr(0, at + 1);
      ++truncations;
      try {
        read(prefix, "truncated." + ext);
      } catch (const ParseError&) {
        ++errors;
      } catch (const std::exception& e) {
        ADD_FAILURE() << ext << " truncated at byte " << at << ": " << e.what();
      }
    }
    // Cut inside a line, too.
    ExpectParseErrorOrEngine(read, text.substr(0, text.size() / 2), "half." + ext);
  }
  EXPECT_GT(truncations, 500);
  EXPECT_GT(errors, truncations / 2);  // most prefixes are incomplete engines
}

TEST(BadInput, RandomByteEditsAreAnErrorOrAnEngine) {
  const auto samples = Samples();
  for (std::size_t s = 0; s < samples.size(); ++s) {
    const auto& [ext, text] = samples[s];
    const Reader read = ReaderFor(ext);
    Stream stream(StreamKey{7, Purpose::kGeneric, s, 0, 0});
    for (int trial = 0; trial < 40; ++trial) {
      std::string damaged = text;
      const int edits = 1 + static_cast<int>(stream.UniformInt(4));
      for (int k = 0; k < edits && !damaged.empty(); ++k) {
        const std::size_t at = stream.UniformInt(static_cast<std::uint32_t>(damaged.size()));
        static const char interesting[] = "()[]{},:;=.'\"#/*-0123456789e\n\t\xff";
        const char c = interesting[stream.UniformInt(sizeof(interesting) - 1)];
        switch (stream.UniformInt(3)) {
          case 0: damaged[at] = c; break;
          case 1: damaged.insert(damaged.begin() + static_cast<std::ptrdiff_t>(at), c); break;
          default: damaged.erase(at, 1 + stream.UniformInt(8)); break;
        }
      }
      ExpectParseErrorOrEngine(read, damaged, "edited." + ext);
    }
  }
}

TEST(BadInput, DeepNestingIsRefusedNotRecursedInto) {
  const std::string deep_json = std::string(100000, '[') + std::string(100000, ']');
  try {
    ReadJson(deep_json, "deep.json");
    ADD_FAILURE() << "accepted";
  } catch (const ParseError& e) {
    EXPECT_NE(std::string(e.what()).find("nested deeper than 64"), std::string::npos) << e.what();
    EXPECT_EQ(e.line(), 1);
  }
  // A rule with 10^5 opening parentheses.
  std::string fcl = testing::ReadText(testing::FixturesDir() / "valid.fcl");
  const std::string rule = "IF service IS poor THEN";
  fcl.replace(fcl.find(rule), rule.size(), "IF " + std::string(100000, '(') + "service IS poor THEN");
  try {
    ReadFcl(fcl, "deep.fcl");
    ADD_FAILURE() << "accepted";
  } catch (const ParseError& e) {
    EXPECT_EQ(e.line(), 29);
    EXPECT_NE(std::string(e.what()).find("nested deeper than 100"), std::string::npos) << e.what();
  }
}

TEST(BadInput, HugeNumbersAreErrorsNotInfinitiesTinyOnesZero) {
  std::string fis = testing::ReadText(testing::FixturesDir() / "valid.fis");
  const std::string mf = "MF1='poor':'trimf',[0 0 5]";
  // (A decimal without exponent below the smallest denormal is still refused:
  // base::ParseNumber decides under- from overflow by the exponent's sign.)
  for (const std::string& number : {std::string("-1e309"), std::string(310, '9'), "0." + std::string(400, '0') + "1"}) {
    std::string text = fis;
    text.replace(text.find(mf), mf.size(), "MF1='poor':'trimf',[0 0 " + number + "]");
    try {
      ReadFis(text, "n.fis");
      ADD_FAILURE() << number << " accepted";
    } catch (const ParseError& e) {
      EXPECT_EQ(e.line(), 17);
      EXPECT_NE(std::string(e.what()).find("does not fit a double"), std::string::npos) << e.what();
    }
  }
  // Tiny numbers underflow to 0, as in every format (base/numbers.hpp; issue 16).
  for (const std::string& number : {std::string("1e-400"), std::string("-1e-400")}) {
    std::string tiny = fis;
    tiny.replace(tiny.find(mf), mf.size(), "MF1='poor':'trimf',[" + number + " 0 5]");
    EXPECT_EQ(ReadFis(tiny, "n.fis").inputs[0].terms[0].parameters[0], 0.0) << number;  // -0 == 0
  }
  // Large but representable numbers are fine and exact.
  std::string text = fis;
  text.replace(text.find(mf), mf.size(), "MF1='poor':'trimf',[-1.7976931348623157e308 0 5]");
  EXPECT_EQ(ReadFis(text, "n.fis").inputs[0].terms[0].parameters[0], -1.7976931348623157e308);
}

TEST(BadInput, SemanticErrorsSurfaceFromValidate) {
  // Syntactically fine, semantically wrong: range reversed, term out of order.
  std::string json = testing::ReadText(testing::FixturesDir() / "valid.json");
  const std::string range = "\"range\": [0, 10]";
  json.replace(json.find(range), range.size(), "\"range\": [10, 0]");
  try {
    ReadJson(json, "r.json");
    ADD_FAILURE() << "accepted";
  } catch (const ParseError& e) {
    EXPECT_NE(std::string(e.what()).find("invalid engine"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("service"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace flctune::core
