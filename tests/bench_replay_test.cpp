// mader-bench --problems-from DIR: a folder of dumps is replayed with the figures and the
// rejection table; one bad file stops it before anything runs, with an error naming the file.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <sys/wait.h>

#include "mader_io/plan_json.hpp"
#include "problems.hpp"

namespace mader {
namespace {

namespace fs = std::filesystem;

struct BenchRun {
  int code = -1;
  std::string out, err;
};

std::string slurp(const fs::path& p) {
  std::ifstream f(p);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

BenchRun bench(const std::string& args, const fs::path& dir) {
  const fs::path out = dir.parent_path() / "bench.out", err = dir.parent_path() / "bench.err";
  const std::string cmd = std::string(MADER_BENCH) + " " + args + " >" + out.string() + " 2>" + err.string();
  const int status = std::system(cmd.c_str());
  BenchRun r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(out);
  r.err = slurp(err);
  return r;
}

void writeDump(const fs::path& path, int index, const std::string& outcome) {
  io::PlanDump d;
  d.agent = 1;
  d.iteration = static_cast<std::uint64_t>(index + 1);
  d.outcome = outcome;
  d.status = "search_failed";
  d.options.terminal_hold_s = 1.5;
  d.request = bench::makeProblem(bench::Suite::kMixed, 1, index, d.options).request;
  std::ofstream(path) << io::writePlanDump(d);
}

TEST(BenchReplay, AFolderIsReplayedAndABadFileIsNamed) {
  const fs::path base = fs::temp_directory_path() / "bench_replay_test";
  fs::remove_all(base);
  const fs::path dir = base / "dumps";
  fs::create_directories(dir);
  writeDump(dir / "a-1.json", 0, "search_failed");
  writeDump(dir / "a-2.json", 1, "search_failed");
  writeDump(dir / "a-3.json", 2, "deadline");
  {
    const BenchRun r = bench("--problems-from " + dir.string() + " --search-budget-ms 500 --opt-budget-ms 500", dir);
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.out.find("3 problems from"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("search_failed            2"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("deadline                 1"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("all                      3"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("search rejections"), std::string::npos) << r.out;
  }
  {
    const BenchRun r = bench("--problems-from " + dir.string() + " --dumped-budgets --budget-scale 2", dir);
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.out.find("budgets: as dumped x 2"), std::string::npos) << r.out;
  }
  // A truncated file among good ones: exit 2, the file named, nothing replayed.
  const std::string text = slurp(dir / "a-2.json");
  std::ofstream(dir / "a-2b.json") << text.substr(0, text.size() / 2);
  {
    const BenchRun r = bench("--problems-from " + dir.string(), dir);
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.err.find((dir / "a-2b.json").string() + ": not valid JSON"), std::string::npos) << r.err;
    EXPECT_EQ(r.out.find("problems from"), std::string::npos) << r.out;
  }
  // An unknown field is named with its path.
  fs::remove(dir / "a-2b.json");
  std::string extra = text;
  extra.insert(1, "\"surprise\":1,");
  std::ofstream(dir / "a-2c.json") << extra;
  {
    const BenchRun r = bench("--problems-from " + dir.string(), dir);
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.err.find("a-2c.json: surprise: unknown field"), std::string::npos) << r.err;
  }
  // An empty folder, a missing one, and the replay flags without --problems-from.
  const fs::path empty = base / "empty";
  fs::create_directories(empty);
  EXPECT_EQ(bench("--problems-from " + empty.string(), dir).code, 2);
  EXPECT_EQ(bench("--problems-from " + (base / "absent").string(), dir).code, 2);
  EXPECT_EQ(bench("--dumped-budgets", dir).code, 2);
  EXPECT_EQ(bench("--problems-from " + dir.string() + " --budget-scale 0", dir).code, 2);
  fs::remove_all(base);
}

}  // namespace
}  // namespace mader
