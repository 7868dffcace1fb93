// FLD datasets: header, special values, exact round trip, malformed rows.
#include "flctune/core/fld.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "flctune/base/random.hpp"
#include "flctune/base/error.hpp"

using namespace flctune::core;

TEST(Fld, ReadsHeaderRowsAndSpecialValues) {
  const Dataset d = ReadFld("Ambient Power\n0.000 nan\n\n0.5\t0.75\n1 -inf\n# comment\n2 INF\n", "d.fld");
  ASSERT_EQ(d.names, (std::vector<std::string>{"Ambient", "Power"}));
  ASSERT_EQ(d.rows.size(), 4u);
  EXPECT_TRUE(std::isnan(d.rows[0][1]));
  EXPECT_EQ(d.rows[1][1], 0.75);
  EXPECT_EQ(d.rows[2][1], -std::numeric_limits<double>::infinity());
  EXPECT_EQ(d.rows[3][1], std::numeric_limits<double>::infinity());
  EXPECT_EQ(d.FindColumn("Power"), 1);
  EXPECT_EQ(d.FindColumn("power"), -1);
}

TEST(Fld, HashHeaderAsSomeToolsWriteIt) {
  EXPECT_EQ(ReadFld("# a b\n1 2\n", "h.fld").names, (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(ReadFld("#a b\n1 2\n", "h.fld").names, (std::vector<std::string>{"a", "b"}));
}

TEST(Fld, WriteThenReadIsExact) {
  flctune::Stream s({11, flctune::Purpose::kGeneric, 0, 0, 0});
  Dataset d;
  d.names = {"x", "y", "z"};
  for (int i = 0; i < 100; ++i) d.rows.push_back({s.Normal() * 1e-300, s.Uniform(-1e6, 1e6), s.Uniform()});
  d.rows.push_back({std::nan(""), std::numeric_limits<double>::infinity(), -0.0});
  const Dataset back = ReadFld(WriteFld(d), "back.fld");
  ASSERT_EQ(back.rows.size(), d.rows.size());
  for (std::size_t r = 0; r + 1 < d.rows.size(); ++r) EXPECT_EQ(back.rows[r], d.rows[r]) << r;
  EXPECT_TRUE(std::isnan(back.rows.back()[0]));
  EXPECT_EQ(back.rows.back()[1], d.rows.back()[1]);
  EXPECT_TRUE(std::signbit(back.rows.back()[2]));
  EXPECT_EQ(WriteFld(back), WriteFld(d));
}

TEST(Fld, MalformedInputGivesLocatedErrors) {
  struct Case {
    const char* text;
    int line;
    const char* message;
  };
  const Case cases[] = {
      {"", 0, "empty file"},
      {"a b\n1 2\n3\n", 3, "expected 2 values, found 1"},
      {"a b\n1 2 3\n", 2, "expected 2 values, found 3"},
      {"a b\n1 two\n", 2, "expected a number, found 'two'"},
      {"a b\n1 1e999\n", 2, "expected a number"},
      {"a a\n1 2\n", 1, "duplicate column name 'a'"},
  };
  for (const Case& c : cases) {
    try {
      ReadFld(c.text, "bad.fld");
      ADD_FAILURE() << "no error for: " << c.text;
    } catch (const flctune::ParseError& e) {
      EXPECT_EQ(e.line(), c.line) << c.text;
      EXPECT_NE(std::string(e.what()).find(c.message), std::string::npos) << e.what();
    }
  }
}

TEST(Fld, RandomEditsAreAnErrorOrADataset) {
  const std::string base = "x y z\n0.1 0.2 0.3\n1e-3 -4 nan\ninf 5 6\n";
  flctune::Stream stream({5, flctune::Purpose::kGeneric, 0, 0, 0});
  const char kAlphabet[] = " \n\t#-.0123456789eEnaif\x01\xff";
  int errors = 0;
  for (int i = 0; i < 300; ++i) {
    std::string text = base;
    text[stream.NextU32() % text.size()] = kAlphabet[stream.NextU32() % (sizeof(kAlphabet) - 1)];
    try {
      const Dataset d = ReadFld(text, "mutant.fld");
      for (const auto& row : d.rows) EXPECT_EQ(row.size(), d.names.size());
    } catch (const flctune::ParseError&) {
      ++errors;
    }
  }
  EXPECT_GT(errors, 0);
}
