// Command lines (mader_cli): the strict parsers, and options on a CLI::App as the programs use
// them: values, defaults, the last of repeated flags, and errors that name the flag with exit
// code 2 (0 after --help).
#include "mader_cli/cli.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <initializer_list>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

namespace mader::cli {
namespace {

TEST(CliParse, NumbersAreDecimalAndWhole) {
  double x = 7.0;
  EXPECT_EQ(parseNumber("3", &x), "");
  EXPECT_EQ(x, 3.0);
  EXPECT_EQ(parseNumber("-0.25", &x), "");
  EXPECT_EQ(x, -0.25);
  EXPECT_EQ(parseNumber("1e-3", &x), "");
  EXPECT_EQ(x, 1e-3);
  EXPECT_EQ(parseNumber("1718000000.123456", &x), "");
  EXPECT_EQ(x, 1718000000.123456);  // correctly rounded, as std::stod was
  for (const char* bad : {"3abc", "", " 3", "3 ", "abc", "1,5", "0x10", "nan", "inf", "-inf",
                          "1e999", "--3", "3.4.5"}) {
    SCOPED_TRACE(bad);
    x = 7.0;
    const std::string e = parseNumber(bad, &x);
    EXPECT_NE(e, "");
    EXPECT_NE(e.find(std::string("'") + bad + "'"), std::string::npos) << e;
    EXPECT_EQ(x, 7.0);  // untouched
  }
}

TEST(CliParse, IntegersAreDecimalWholeAndInRange) {
  long long x = 5;
  EXPECT_EQ(parseInteger("010", 0, 100, &x), "");
  EXPECT_EQ(x, 10);  // decimal, not octal
  EXPECT_EQ(parseInteger("-4", -10, 10, &x), "");
  EXPECT_EQ(x, -4);
  for (const char* bad :
       {"3abc", "", "1.5", "1e3", "0x10", "+-1", "11", "-11", "99999999999999999999999"}) {
    SCOPED_TRACE(bad);
    x = 5;
    EXPECT_NE(parseInteger(bad, -10, 10, &x), "");
    EXPECT_EQ(x, 5);
  }
  EXPECT_NE(parseInteger("11", -10, 10, &x).find("[-10, 10]"), std::string::npos);
  std::uint64_t u = 9;
  EXPECT_EQ(parseUnsigned("18446744073709551615", UINT64_MAX, &u), "");
  EXPECT_EQ(u, UINT64_MAX);
  for (const char* bad : {"-1", "18446744073709551616", "4294967296x"}) {
    SCOPED_TRACE(bad);
    u = 9;
    EXPECT_NE(parseUnsigned(bad, UINT64_MAX, &u), "");
    EXPECT_EQ(u, 9u);
  }
  EXPECT_NE(parseUnsigned("4294967296", 4294967295u, &u), "");
}

TEST(CliParse, Vec3IsThreeFiniteNumbers) {
  Vec3 v(9, 9, 9);
  EXPECT_EQ(parseVec3("1,-2.5,3e2", &v), "");
  EXPECT_EQ(v, Vec3(1, -2.5, 300));
  for (const char* bad : {"1,2", "1,2,3,4", "1,2,3abc", "1, 2, 3", "1,,3", "", "1;2;3", "1,nan,3",
                          "1,2,inf", "x,y,z"}) {
    SCOPED_TRACE(bad);
    v = Vec3(9, 9, 9);
    const std::string e = parseVec3(bad, &v);
    EXPECT_NE(e.find("x,y,z"), std::string::npos) << e;
    EXPECT_EQ(v, Vec3(9, 9, 9));
  }
}

TEST(CliParse, ListsOfIdsAndNames) {
  std::vector<int> ids = {7};
  EXPECT_EQ(parseIdList("0,1,15", &ids), "");
  EXPECT_EQ(ids, (std::vector<int>{0, 1, 15}));
  EXPECT_EQ(parseIdList("", &ids), "");
  EXPECT_TRUE(ids.empty());
  ids = {7};
  for (const char* bad : {"0,x", "0,,1", "-1", "1.5", "0,1,"}) {
    SCOPED_TRACE(bad);
    EXPECT_NE(parseIdList(bad, &ids), "");
    EXPECT_EQ(ids, std::vector<int>{7});
  }
  EXPECT_EQ(splitList("a,b,c"), (std::vector<std::string>{"a", "b", "c"}));
  EXPECT_EQ(splitList("a,,b"), (std::vector<std::string>{"a", "", "b"}));
  EXPECT_TRUE(splitList("").empty());
}

// Runs cli::parse over args (the program name first), capturing stdout and stderr.
struct Outcome {
  int rc = -1;
  std::string out, err;
};
Outcome run(CLI::App& app, std::vector<std::string> args) {
  args.insert(args.begin(), app.get_name());
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  std::ostringstream out, err;
  std::streambuf* old_out = std::cout.rdbuf(out.rdbuf());
  std::streambuf* old_err = std::cerr.rdbuf(err.rdbuf());
  Outcome r;
  r.rc = parse(app, static_cast<int>(argv.size()), argv.data());
  std::cout.rdbuf(old_out);
  std::cerr.rdbuf(old_err);
  r.out = out.str();
  r.err = err.str();
  return r;
}

struct Flags {
  double rate = 1.0;
  int id = -1;
  unsigned seed = 1;
  Vec3 goal = Vec3::Zero();
  std::vector<int> peers = {0};
  std::vector<std::string> kinds;
  CLI::App app{"test program", "mader-test"};
  Flags() {
    addNumber(app, "--rate", &rate, "rate");
    addInteger(app, "--id", &id, "id");
    addInteger(app, "--seed", &seed, "seed");
    addVec3(app, "--goal", &goal, "goal");
    addIdList(app, "--peers", &peers, "peers");
    addNameList(
        app, "--kinds",
        [this](const std::vector<std::string>& items) -> std::string {
          for (const std::string& k : items) {
            if (k != "a" && k != "b") return "unknown kind '" + k + "'";
          }
          kinds = items;
          return {};
        },
        "a", "kinds");
  }
};

TEST(CliOptions, ValuesAreParsed) {
  Flags f;
  const Outcome r = run(f.app, {"--rate", "2.5", "--id", "-3", "--seed", "4000000000", "--goal",
                                "1,-2,3", "--peers", "4,5", "--kinds", "b,a"});
  EXPECT_EQ(r.rc, -1) << r.err;
  EXPECT_EQ(f.rate, 2.5);
  EXPECT_EQ(f.id, -3);  // a negative number is a value, not a flag
  EXPECT_EQ(f.seed, 4000000000u);
  EXPECT_EQ(f.goal, Vec3(1, -2, 3));
  EXPECT_EQ(f.peers, (std::vector<int>{4, 5}));
  EXPECT_EQ(f.kinds, (std::vector<std::string>{"b", "a"}));
}

TEST(CliOptions, DefaultsStayAndTheLastRepeatWins) {
  Flags f;
  EXPECT_EQ(run(f.app, {}).rc, -1);
  EXPECT_EQ(f.rate, 1.0);
  EXPECT_EQ(f.id, -1);
  Flags g;
  EXPECT_EQ(run(g.app, {"--rate", "2", "--rate", "3", "--rate=4"}).rc, -1);
  EXPECT_EQ(g.rate, 4.0);
}

TEST(CliOptions, BadValuesFailWithCode2AndNameTheFlag) {
  const std::vector<std::pair<std::vector<std::string>, std::vector<std::string>>> cases = {
      {{"--rate", "3abc"}, {"--rate", "3abc", "number"}},
      {{"--rate", "nan"}, {"--rate", "finite"}},
      {{"--rate"}, {"--rate"}},
      {{"--id", "1.5"}, {"--id", "integer"}},
      {{"--id", "3000000000"}, {"--id", "2147483647"}},
      {{"--seed", "-1"}, {"--seed"}},
      {{"--seed", "4294967296"}, {"--seed", "4294967295"}},
      {{"--goal", "1,2"}, {"--goal", "x,y,z"}},
      {{"--goal", "1,2,3abc"}, {"--goal", "3abc"}},
      {{"--peers", "0,x"}, {"--peers", "0,x"}},
      {{"--kinds", "a,c"}, {"--kinds", "unknown kind 'c'"}},
      {{"--no-such-flag"}, {"--no-such-flag"}},
      {{"stray"}, {"stray"}},
  };
  for (const auto& [args, needles] : cases) {
    SCOPED_TRACE(args.front() + (args.size() > 1 ? " " + args[1] : ""));
    Flags f;
    const Outcome r = run(f.app, args);
    EXPECT_EQ(r.rc, 2);
    EXPECT_EQ(r.err.rfind("mader-test: ", 0), 0u) << r.err;
    EXPECT_NE(r.err.find("--help"), std::string::npos) << r.err;
    for (const std::string& n : needles) EXPECT_NE(r.err.find(n), std::string::npos) << r.err;
  }
}

TEST(CliOptions, HelpExitsZeroAndListsFlagsWithDefaults) {
  Flags f;
  const Outcome r = run(f.app, {"--help"});
  EXPECT_EQ(r.rc, 0);
  EXPECT_EQ(r.err, "");
  for (const char* n :
       {"--rate", "--id", "--seed", "--goal", "--peers", "--kinds", "test program"}) {
    EXPECT_NE(r.out.find(n), std::string::npos) << n << "\n" << r.out;
  }
  EXPECT_NE(r.out.find("=0"), std::string::npos) << r.out;  // --peers' default
  Flags g;
  EXPECT_EQ(run(g.app, {"-h"}).rc, 0);
}

TEST(CliOptions, UsageErrorSaysWhoAndExits2) {
  Flags f;
  std::ostringstream err;
  std::streambuf* old = std::cerr.rdbuf(err.rdbuf());
  const int rc = usageError(f.app, "--rate must be > 0");
  std::cerr.rdbuf(old);
  EXPECT_EQ(rc, 2);
  EXPECT_EQ(err.str().rfind("mader-test: --rate must be > 0\n", 0), 0u) << err.str();
}

}  // namespace
}  // namespace mader::cli
