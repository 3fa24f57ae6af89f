// The strict number grammar (mader/parse.hpp) against hand-computed cases.
#include "mader/parse.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

namespace mader {
namespace {

TEST(ParseNumber, ReadsWholeDecimalNumbers) {
  const std::pair<const char*, double> cases[] = {
      {"0", 0.0},      {"1", 1.0},         {"-2.5", -2.5}, {"1e3", 1000.0}, {"1.", 1.0},
      {".5", 0.5},     {"2.5e-3", 0.0025}, {"-0", -0.0},   {"1E2", 100.0},  {"007", 7.0},
      {"1e308", 1e308}};
  for (const auto& [text, want] : cases) {
    double x = -99.0;
    EXPECT_EQ(parseNumber(text, &x), NumberStatus::kOk) << text;
    EXPECT_EQ(x, want) << text;
  }
  double z = 1.0;
  ASSERT_EQ(parseNumber("-0", &z), NumberStatus::kOk);
  EXPECT_TRUE(std::signbit(z));
}

TEST(ParseNumber, RefusesWhatIsNotTheWholeNumber) {
  for (const char* text : {"", " 1", "1 ", "+1", "0x10", "3abc", "1e", "e3", "1,5", ".", "-",
                           "1..2", "--1", "\t2"}) {
    double x = 42.0;
    EXPECT_EQ(parseNumber(text, &x), NumberStatus::kNotANumber) << "'" << text << "'";
    EXPECT_EQ(x, 42.0) << "'" << text << "': *out must be untouched";
  }
}

TEST(ParseNumber, RefusesNonFiniteAndOverflowingNumbers) {
  for (const char* text : {"nan", "NaN", "-nan", "inf", "-inf", "infinity", "1e999", "-1e400"}) {
    double x = 42.0;
    EXPECT_EQ(parseNumber(text, &x), NumberStatus::kNotFinite) << text;
    EXPECT_EQ(x, 42.0) << text;
  }
}

TEST(Trimmed, DropsSpacesTabsAndLineEndsAroundTheText) {
  EXPECT_EQ(trimmed("  a b \t\r\n"), "a b");
  EXPECT_EQ(trimmed("x"), "x");
  EXPECT_EQ(trimmed(" \t "), "");
  EXPECT_EQ(trimmed(""), "");
}

}  // namespace
}  // namespace mader
