// The strict JSON reader (mader/strict_json.hpp) that the run log and the planning dumps read
// with: text that is not one JSON value is refused, values of the wrong type, out of range or
// not finite are refused, and every error names the path of what is wrong.
#include <gtest/gtest.h>

#include <cstdint>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "mader/strict_json.hpp"

namespace mader::strict_json {

// A caller's type, read through Reader like the run log's records and the dumps' structs.
struct Pair {
  int a = 0;
  double b = 0.0;
};
template <>
struct Reader<Pair> {
  static void read(const json& v, Pair& out) {
    requireObject(v);
    field(v, "a", out.a);
    field(v, "b", out.b);
    onlyFields(v, {"a", "b"});
  }
};

namespace {

// What reading `text` as a T throws ("" when it reads).
template <class T>
std::string errorOf(const std::string& text) {
  try {
    T out{};
    read(parse(text), out);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

std::string parseError(const std::string& text) {
  try {
    parse(text);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(StrictJsonParse, RefusesWhatIsNotOneJsonValue) {
  EXPECT_EQ(parse(" {\"a\": [1, 2.5, null]}\n"), json({{"a", {1, 2.5, nullptr}}}));
  for (const char* bad : {"{} x", "[1] [2]", "1 2", "{\"a\":1},", "", "{\"a\":", "[1,]",
                          "{'a': 1}", "NaN", "[NaN]", "Infinity", "[-Infinity]", "nan"}) {
    const std::string e = parseError(bad);
    EXPECT_EQ(e.rfind("not valid JSON: ", 0), 0u) << bad << " -> " << e;
  }
}

TEST(StrictJsonParse, RefusesNumbersBeyondADouble) {
  EXPECT_EQ(parseError("[1e999]"), "not valid JSON: number overflow parsing '1e999'");
  EXPECT_EQ(parseError("{\"x\": -1e400}").rfind("not valid JSON: number overflow", 0), 0u);
  // Within range, and the smallest subnormal, are numbers.
  EXPECT_EQ(parse("1.7976931348623157e308").get<double>(), std::numeric_limits<double>::max());
  EXPECT_GT(parse("5e-324").get<double>(), 0.0);
}

TEST(StrictJsonParse, MessagesHaveNoParserTagAndKeepLineNumbersBeyondTheFirst) {
  const std::string one = parseError("{\"a\" 1}");
  EXPECT_EQ(one.find("[json.exception"), std::string::npos) << one;
  EXPECT_EQ(one.rfind("not valid JSON: column ", 0), 0u) << one;
  const std::string two = parseError("{\n\"a\" 1}");
  EXPECT_EQ(two.rfind("not valid JSON: parse error at line 2, column ", 0), 0u) << two;
}

TEST(StrictJsonParse, DuplicateKeysKeepTheLastAndDeepNestingIsNotACrash) {
  // Not refused by either reader: the last value read wins.
  EXPECT_EQ(parse("{\"a\": 1, \"a\": 2}"), json({{"a", 2}}));
  // The parser keeps its own stack: a deep document parses (and is freed) without recursion
  // on the call stack; a caller reads only the depth its types have.
  const int depth = 100000;
  const json deep = parse(std::string(depth, '[') + std::string(depth, ']'));
  EXPECT_TRUE(deep.is_array());
  EXPECT_EQ(errorOf<std::vector<double>>("[[[1]]]"), "[0]: expected a number, got an array of 1");
}

TEST(StrictJsonRead, BooleansStringsAndFiniteNumbers) {
  EXPECT_EQ(errorOf<bool>("true"), "");
  EXPECT_EQ(errorOf<bool>("1"), "expected true or false, got number");
  EXPECT_EQ(errorOf<std::string>("\"x\""), "");
  EXPECT_EQ(errorOf<std::string>("1"), "expected a string, got number");
  EXPECT_EQ(errorOf<double>("-0.5"), "");
  EXPECT_EQ(errorOf<double>("\"1\""), "expected a number, got string");
  EXPECT_EQ(errorOf<double>("null"), "not a finite number (null: NaN or an infinity was written)");
  // A document made in memory can hold what no text can: a non-finite double.
  double x = 0.0;
  try {
    read(json(std::numeric_limits<double>::infinity()), x);
    ADD_FAILURE() << "an infinity was read";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "not a finite number");
  }
}

TEST(StrictJsonRead, IntegersWithinTheirTypesRange) {
  EXPECT_EQ(errorOf<int>("-2147483648"), "");
  EXPECT_EQ(errorOf<int>("2147483648"), "out of range");
  EXPECT_EQ(errorOf<int>("-2147483649"), "out of range");
  EXPECT_EQ(errorOf<std::uint32_t>("4294967295"), "");
  EXPECT_EQ(errorOf<std::uint32_t>("5000000000"), "out of range");
  EXPECT_EQ(errorOf<std::uint32_t>("-1"), "out of range");
  EXPECT_EQ(errorOf<std::uint64_t>("18446744073709551615"), "");
  EXPECT_EQ(errorOf<std::int64_t>("-9223372036854775808"), "");
  EXPECT_EQ(errorOf<std::int64_t>("9223372036854775808"), "out of range");
  EXPECT_EQ(errorOf<int>("1.5"), "expected an integer, got a fraction");
  EXPECT_EQ(errorOf<int>("1.0"), "expected an integer, got a fraction");
  EXPECT_EQ(errorOf<int>("\"1\""), "expected an integer, got string");
  std::uint64_t big = 0;
  read(parse("18446744073709551615"), big);
  EXPECT_EQ(big, std::numeric_limits<std::uint64_t>::max());
  int negative = 0;
  read(parse("-7"), negative);
  EXPECT_EQ(negative, -7);
}

TEST(StrictJsonRead, FixedSizesVectorsAndMapsWithThePathOfTheElement) {
  EXPECT_EQ(errorOf<Vec3>("[1, 2, 3]"), "");
  EXPECT_EQ(errorOf<Vec3>("[1, 2]"), "expected 3 finite numbers, got an array of 2");
  EXPECT_EQ(errorOf<Vec3>("[1, null, 3]"),
            "[1]: not a finite number (null: NaN or an infinity was written)");
  EXPECT_EQ(errorOf<Mat34>("[[1,2,3,4],[1,2,3,4],[1,2,3,4]]"), "");
  EXPECT_EQ(errorOf<Mat34>("[[1,2,3,4],[1,2,3],[1,2,3,4]]"),
            "[1]: expected 4 numbers [a, b, c, d], got an array of 3");
  EXPECT_EQ(errorOf<Mat34>("[[1,2,3,4],[1,2,3,4],[1,2,\"x\",4]]"),
            "[2][2]: expected a number, got string");
  using Ints = int[3];
  EXPECT_EQ(errorOf<Ints>("[1, 2, 3]"), "");
  EXPECT_EQ(errorOf<Ints>("[1, 2]"), "expected 3 integers, got an array of 2");
  EXPECT_EQ(errorOf<Ints>("[1, 2, 3.5]"), "[2]: expected an integer, got a fraction");
  EXPECT_EQ(errorOf<std::vector<Vec3>>("[[0,0,0], [0,0]]"),
            "[1]: expected 3 finite numbers, got an array of 2");
  EXPECT_EQ(errorOf<std::vector<double>>("{}"), "expected an array, got object");
  using Counts = std::map<std::string, std::uint64_t>;
  using VecMap = std::map<std::string, Vec3>;
  EXPECT_EQ(errorOf<Counts>("{\"a\": 1, \"b\": -2}"), "b: out of range");
  EXPECT_EQ(errorOf<Counts>("[]"), "expected an object, got an array of 0");
  EXPECT_EQ(errorOf<VecMap>("{\"p\": [0, 0, \"z\"]}"),
            "p[2]: expected a number, got string");
}

TEST(StrictJsonRead, WorkspaceWithNullFacesAndItsValidation) {
  Workspace w;
  read(parse("{\"min\": [-1, null, 0], \"max\": [1, null, null]}"), w);
  EXPECT_EQ(w.min.x(), -1.0);
  EXPECT_EQ(w.min.y(), -std::numeric_limits<double>::infinity());
  EXPECT_EQ(w.max.z(), std::numeric_limits<double>::infinity());
  EXPECT_EQ(errorOf<Workspace>("{\"min\": [0, 0, 0]}"), "max: missing");
  EXPECT_EQ(errorOf<Workspace>("[]"), "expected an object with min and max, got an array of 0");
  EXPECT_EQ(errorOf<Workspace>("{\"min\": [0, 0], \"max\": [1, 1, 1]}"),
            "min: expected 3 numbers or nulls, got an array of 2");
  EXPECT_EQ(errorOf<Workspace>("{\"min\": [0, 0, 0], \"max\": [1, \"1\", 1]}"),
            "max[1]: expected a number, got string");
  EXPECT_NE(errorOf<Workspace>("{\"min\": [1, 0, 0], \"max\": [0, 1, 1]}"), "");
  // Other keys are the caller's to refuse (onlyFields).
  EXPECT_EQ(errorOf<Workspace>("{\"min\": [0, 0, 0], \"max\": [1, 1, 1], \"note\": 1}"), "");
}

TEST(StrictJsonRead, CallersTypesFieldsAndPaths) {
  using PairLists = std::map<std::string, std::vector<Pair>>;
  EXPECT_EQ(errorOf<Pair>("{\"a\": 1, \"b\": 2}"), "");
  EXPECT_EQ(errorOf<Pair>("{\"a\": 1}"), "b: missing");
  EXPECT_EQ(errorOf<Pair>("{\"a\": 1, \"b\": 2, \"c\": 3}"), "c: unknown field");
  EXPECT_EQ(errorOf<Pair>("{\"a\": 1.5, \"b\": 2}"), "a: expected an integer, got a fraction");
  EXPECT_EQ(errorOf<std::vector<Pair>>("[{\"a\": 1, \"b\": 2}, {\"a\": 1, \"b\": null}]"),
            "[1].b: not a finite number (null: NaN or an infinity was written)");
  EXPECT_EQ(errorOf<PairLists>("{\"k\": [{\"a\": \"1\", \"b\": 0}]}"),
            "k[0].a: expected an integer, got string");
  Error e("x", "bad");
  e.prependIndex(3);
  e.prependKey("list");
  EXPECT_STREQ(e.what(), "list[3].x: bad");
  EXPECT_EQ(e.path(), "list[3].x");
  EXPECT_EQ(e.message(), "bad");
}

TEST(StrictJsonRead, NamesAndPiecewisePolynomials) {
  enum class Color { kRed, kGreen };
  const std::vector<Color> kColors = {Color::kRed, Color::kGreen};
  auto name = [](Color c) { return c == Color::kRed ? "red" : "green"; };
  Color c = Color::kRed;
  readName(json("green"), kColors, name, c);
  EXPECT_EQ(c, Color::kGreen);
  try {
    readName(json("blue"), kColors, name, c);
    ADD_FAILURE() << "blue was read";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "expected one of \"red\", \"green\", got \"blue\"");
  }
  try {
    readName(json(1), kColors, name, c);
    ADD_FAILURE() << "1 was read";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "expected one of \"red\", \"green\", got number");
  }
  PiecewisePolynomial p;
  p.times = {0.0, 1.0, 2.0};
  p.coeffs.assign(1, Mat34::Zero());
  try {
    checkPiecewise(p);
    ADD_FAILURE() << "1 interval for 3 breakpoints was accepted";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "coeffs: 1 intervals for 3 breakpoints");
  }
  p.coeffs.assign(2, Mat34::Zero());
  EXPECT_NO_THROW(checkPiecewise(p));
  p.times = {0.0, 2.0, 1.0};
  EXPECT_THROW(checkPiecewise(p), Error);
}

}  // namespace
}  // namespace mader::strict_json
