// The converged reference of mader-bench (bench/reference.hpp): a file that reads back what was
// written (NaN as null), merges per problem keeping the lower cost, refuses malformed files with
// a message that says what is wrong, and ratios that count a failure as the worst.
#include "reference.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

#include "mader_io/plan_json.hpp"

namespace mader::bench {
namespace {

namespace fs = std::filesystem;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

std::string scratch(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / "bench_reference_test";
  fs::create_directories(d);
  return (d / name).string();
}

void write(const std::string& path, const std::string& text) {
  std::ofstream f(path);
  f << text;
}

TEST(BenchReference, RoundTripsExactly) {
  Reference r;
  r.settings["suites"] = "backends alt-slsqp";
  r.entries[suiteKey("dynamic", "minvo", 1.5, 1)] = {{2899.0574537316106, kNaN, 0.1 + 0.2}, {"alt-slsqp", "", "alt-auglag-mma"}, {}};
  r.entries[dumpsKey("failure-dumps")] = {{1.0, 2.0}, {"a", "b"}, {"x.json", "y.json"}};
  const std::string path = scratch("roundtrip.json");
  ASSERT_EQ(saveReference(path, r), "");
  Reference back;
  ASSERT_EQ(loadReference(path, &back), "");
  EXPECT_EQ(back.settings, r.settings);
  ASSERT_EQ(back.entries.size(), 2u);
  const ReferenceEntry& e = back.entries.at("dynamic/minvo/hold=1.5/seed=1");
  ASSERT_EQ(e.cost.size(), 3u);
  EXPECT_EQ(e.cost[0], 2899.0574537316106);
  EXPECT_TRUE(std::isnan(e.cost[1]));
  EXPECT_EQ(e.cost[2], 0.1 + 0.2);
  EXPECT_EQ(e.by, (std::vector<std::string>{"alt-slsqp", "", "alt-auglag-mma"}));
  EXPECT_EQ(back.entries.at("dumps:failure-dumps/hold=dumped").files,
            (std::vector<std::string>{"x.json", "y.json"}));
}

TEST(BenchReference, KeysNameSuiteBasisHoldAndSeed) {
  EXPECT_EQ(suiteKey("crowd", "bernstein", 0.0, 7), "crowd/bernstein/hold=0/seed=7");
  EXPECT_EQ(suiteKey("mixed", "minvo", 1.5, 1), "mixed/minvo/hold=1.5/seed=1");
  EXPECT_EQ(dumpsKey("d"), "dumps:d/hold=dumped");
}

TEST(BenchReference, MergeKeepsTheLowerCostPerProblem) {
  Reference r;
  mergeReference("k", {{3.0, kNaN, 5.0}, {"a", "", "a"}, {}}, &r);
  mergeReference("k", {{4.0, 2.0, 1.0, 9.0}, {"b", "b", "b", "b"}, {}}, &r);
  const ReferenceEntry& e = r.entries.at("k");
  ASSERT_EQ(e.cost.size(), 4u);
  EXPECT_EQ(e.cost[0], 3.0);
  EXPECT_EQ(e.by[0], "a");
  EXPECT_EQ(e.cost[1], 2.0);  // NaN (none) replaced
  EXPECT_EQ(e.by[1], "b");
  EXPECT_EQ(e.cost[2], 1.0);
  EXPECT_EQ(e.cost[3], 9.0);  // appended
  mergeReference("k", {{kNaN}, {""}, {}}, &r);  // a NaN never replaces a cost
  EXPECT_EQ(r.entries.at("k").cost[0], 3.0);
  // Dumps by file name, whatever the order.
  mergeReference("d", {{5.0, 6.0}, {"a", "a"}, {"x", "y"}}, &r);
  mergeReference("d", {{1.0, 7.0, 8.0}, {"b", "b", "b"}, {"y", "x", "z"}}, &r);
  const ReferenceEntry& d = r.entries.at("d");
  EXPECT_EQ(d.files, (std::vector<std::string>{"x", "y", "z"}));
  EXPECT_EQ(d.cost, (std::vector<double>{5.0, 1.0, 8.0}));
}

TEST(BenchReference, MalformedFilesAreRefusedWithTheReason) {
  Reference r;
  EXPECT_NE(loadReference(scratch("missing.json"), &r).find("cannot read"), std::string::npos);
  struct Case {
    const char* text;
    const char* expect;
  };
  const Case cases[] = {
      {"not json", "not JSON"},
      {R"({"schema": "other", "version": 1, "entries": {}})", "schema"},
      {R"({"schema": "mader-bench-reference", "version": 2, "entries": {}})", "version"},
      {R"({"schema": "mader-bench-reference", "version": 1})", "entries"},
      {R"({"schema": "mader-bench-reference", "version": 1, "entries": {"k": {"cost": [1], "by": []}}})", "equal length"},
      {R"({"schema": "mader-bench-reference", "version": 1, "entries": {"k": {"cost": [-1], "by": ["a"]}}})", "number >= 0"},
      {R"({"schema": "mader-bench-reference", "version": 1, "entries": {"k": {"cost": ["x"], "by": ["a"]}}})", "number >= 0"},
      {R"({"schema": "mader-bench-reference", "version": 1, "entries": {"k": {"cost": [1], "by": [2]}}})", "non-string"},
      {R"({"schema": "mader-bench-reference", "version": 1, "entries": {"k": {"cost": [1], "by": ["a"], "files": []}}})", "one name per cost"},
  };
  for (const Case& c : cases) {
    const std::string path = scratch("bad.json");
    write(path, c.text);
    r.entries.clear();
    const std::string e = loadReference(path, &r);
    EXPECT_NE(e.find(c.expect), std::string::npos) << c.text << " -> " << e;
    EXPECT_TRUE(r.entries.empty());
  }
}

TEST(BenchReference, RatiosCountAFailureAsTheWorst) {
  EXPECT_DOUBLE_EQ(costRatio(true, 3.0, 2.0), 1.5);
  EXPECT_TRUE(std::isinf(costRatio(false, 3.0, 2.0)));
  EXPECT_TRUE(std::isnan(costRatio(true, 3.0, kNaN)));  // no reference: not counted
  EXPECT_TRUE(std::isnan(costRatio(false, 3.0, 0.0)));
  // 20 problems: 18 at ratio 1, one at 2, one failure, one unreferenced.
  std::vector<double> v(18, 1.0);
  v.push_back(2.0);
  v.push_back(kInf);
  v.push_back(kNaN);
  const RatioSummary s = summarizeRatios(v);
  EXPECT_EQ(s.referenced, 20);
  EXPECT_EQ(s.failures, 1);
  EXPECT_DOUBLE_EQ(s.median, 1.0);
  // p95 of 20 sorted values: between the 19th (2) and the 20th (inf), at 0.05 of the way: inf.
  EXPECT_TRUE(std::isinf(s.p95));
  EXPECT_DOUBLE_EQ(s.below, 1.0);
  const RatioSummary none = summarizeRatios({kNaN});
  EXPECT_EQ(none.referenced, 0);
  EXPECT_TRUE(std::isnan(none.median));
  // Without failures the p95 interpolates.
  std::vector<double> w;
  for (int i = 0; i < 21; ++i) w.push_back(1.0 + 0.01 * i);
  EXPECT_NEAR(summarizeRatios(w).p95, 1.19, 1e-12);
}

// The committed reference (bench/reference.json) covers every suite at seed 1, MINVO, hold 0 and
// 1.5, 1000 problems each, and the committed failure dumps by file name; every cost is a
// number or null, and every committed dump reads.
TEST(BenchReference, TheCommittedReferenceCoversTheSuitesAndTheDumps) {
  Reference r;
  ASSERT_EQ(loadReference(MADER_SOURCE_DIR "/bench/reference.json", &r), "");
  for (const char* suite : {"empty", "static", "dynamic", "agents", "mixed", "crowd"}) {
    for (double hold : {0.0, 1.5}) {
      const auto it = r.entries.find(suiteKey(suite, "minvo", hold, 1));
      ASSERT_NE(it, r.entries.end()) << suite << " hold " << hold;
      EXPECT_EQ(it->second.cost.size(), 1000u) << suite;
      int referenced = 0;
      for (double c : it->second.cost) referenced += std::isfinite(c) ? 1 : 0;
      EXPECT_GE(referenced, 990) << suite << " hold " << hold;
    }
  }
  const auto d = r.entries.find(dumpsKey("failure-dumps"));
  ASSERT_NE(d, r.entries.end());
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(MADER_SOURCE_DIR "/bench/failure-dumps")) {
    if (e.path().extension() != ".json") continue;
    files.push_back(e.path().filename().string());
    EXPECT_NO_THROW(io::loadPlanDump(e.path().string())) << files.back();
  }
  std::sort(files.begin(), files.end());
  EXPECT_EQ(d->second.files, files);
}

}  // namespace
}  // namespace mader::bench
