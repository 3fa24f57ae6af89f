// mader-agent --dump-failures: what is written (the request, options, outcome and figures of an
// iteration that did not commit), the cap per outcome, file names that sort, a clear error for
// a directory that cannot be made, and the wiring in AgentNode (the first plan of each failed
// iteration, at most the cap, nothing for committed ones).
#include "mader_agent/failure_dumps.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "agent_test_util.hpp"
#include "mader_agent/agent_node.hpp"
#include "mader_sim/clock.hpp"
#include "mader_io/plan_json.hpp"

namespace mader::test {
namespace {

namespace fs = std::filesystem;

fs::path scratch(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("failure_dumps_test_" + name);
  fs::remove_all(d);
  return d;
}

std::vector<std::string> files(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) out.push_back(e.path().filename().string());
  std::sort(out.begin(), out.end());
  return out;
}

PlanRequest someRequest() {
  PlanRequest r;
  r.t_in = 3.0;
  r.p = Vec3(1, 2, 3);
  r.terminal_goal = Vec3(4, 5, 6);
  r.static_boxes.push_back({Vec3(2, 2, 2), Vec3(0.5, 0.5, 1)});
  r.search_budget_s = 0.04;
  r.optimizer_budget_s = 0.05;
  return r;
}

agent::IterationStats stats(uint64_t iteration, agent::Outcome o) {
  agent::IterationStats s;
  s.id = 5;
  s.iteration = iteration;
  s.t = 0.5 * iteration;
  s.total_ms = 7.5;
  s.outcome = o;
  return s;
}

TEST(FailureDumps, WritesWhatPlanNeedsCappedPerOutcome) {
  const fs::path dir = scratch("cap") / "nested";
  agent::FailureDumps dumps(dir.string(), 2, 5);
  ASSERT_TRUE(fs::is_directory(dir));
  PlanResult res;
  res.status = PlanStatus::kSearchFailed;
  res.message = "search: no control point passes the checks";
  res.search_ms = 1.25;
  res.search.rejections[Rejection::kSepStatic] = 9;
  PlannerOptions o;
  o.terminal_hold_s = 1.5;
  EXPECT_FALSE(dumps.wants(agent::Outcome::kCommitted));
  EXPECT_FALSE(dumps.wants(agent::Outcome::kEmergencyCommit));
  // Iterations 9, 10, 11 of search_failed (only two written), one over_budget.
  for (uint64_t it : {9, 10, 11}) {
    if (dumps.wants(agent::Outcome::kSearchFailed))
      dumps.write(stats(it, agent::Outcome::kSearchFailed), o, someRequest(), res);
  }
  ASSERT_TRUE(dumps.wants(agent::Outcome::kOverBudget));
  res.status = PlanStatus::kSuccess;
  dumps.write(stats(12, agent::Outcome::kOverBudget), o, someRequest(), res);
  EXPECT_EQ(dumps.written(agent::Outcome::kSearchFailed), 2);
  EXPECT_FALSE(dumps.wants(agent::Outcome::kSearchFailed));
  EXPECT_EQ(dumps.writtenTotal(), 3);
  EXPECT_EQ(dumps.summary(), "search_failed 2, over_budget 1");
  const std::vector<std::string> names = files(dir);
  ASSERT_EQ(names, (std::vector<std::string>{"agent-0005-iter-00000009-search_failed.json",
                                             "agent-0005-iter-00000010-search_failed.json",
                                             "agent-0005-iter-00000012-over_budget.json"}));
  const io::PlanDump d = io::loadPlanDump((dir / names[1]).string());
  EXPECT_EQ(d.agent, 5);
  EXPECT_EQ(d.iteration, 10u);
  EXPECT_EQ(d.t, 5.0);
  EXPECT_EQ(d.outcome, "search_failed");
  EXPECT_EQ(d.status, "search_failed");
  EXPECT_EQ(d.message, res.message);
  EXPECT_EQ(d.search_ms, 1.25);
  EXPECT_EQ(d.iteration_ms, 7.5);
  EXPECT_EQ(d.rejections[Rejection::kSepStatic], 9);
  EXPECT_EQ(d.options.terminal_hold_s, 1.5);
  EXPECT_EQ(d.request.p, Vec3(1, 2, 3));
  EXPECT_EQ(d.request.search_budget_s, 0.04);
  ASSERT_EQ(d.request.static_boxes.size(), 1u);
  EXPECT_EQ(d.request.static_boxes[0].half_extent, Vec3(0.5, 0.5, 1));
  EXPECT_EQ(io::loadPlanDump((dir / names[2]).string()).outcome, "over_budget");
  fs::remove_all(dir.parent_path());
}

TEST(FailureDumps, ADirectoryThatCannotBeMadeIsAClearError) {
  const fs::path base = scratch("file");
  fs::create_directories(base);
  const fs::path file = base / "plain";
  std::ofstream(file) << "x";
  try {
    agent::FailureDumps dumps((file / "sub").string(), 10, 0);
    ADD_FAILURE() << "accepted a directory under a file";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find((file / "sub").string()), std::string::npos) << e.what();
  }
  EXPECT_THROW(agent::FailureDumps((base / "ok").string(), 0, 0), std::runtime_error);
  fs::remove_all(base);
}

TEST(FailureDumps, SettingIsAFlagAndAKey) {
  agent::AgentConfig c;
  parseAgentYaml("dump_failures: /tmp/somewhere\ndump_cap: 7\n", "test.yaml", &c);
  EXPECT_EQ(c.dump_failures, "/tmp/somewhere");
  EXPECT_EQ(c.dump_cap, 7);
  agent::AgentConfig d;
  const char* argv[] = {"mader-agent", "--id", "1", "--start", "0,0,1", "--goal", "1,0,1",
                        "--dump-failures", "/tmp/x", "--dump-cap", "3"};
  ASSERT_EQ(agent::parseAgentCommandLine(11, argv, &d).kind, agent::ParseOutcome::Kind::kRun);
  EXPECT_EQ(d.dump_failures, "/tmp/x");
  EXPECT_EQ(d.dump_cap, 3);
  agent::AgentConfig e;
  const char* bad[] = {"mader-agent", "--id", "1", "--start", "0,0,1", "--goal", "1,0,1",
                       "--dump-cap", "0"};
  const agent::ParseOutcome p = agent::parseAgentCommandLine(9, bad, &e);
  EXPECT_EQ(p.kind, agent::ParseOutcome::Kind::kError);
  EXPECT_NE(p.text.find("--dump-cap"), std::string::npos) << p.text;
}

TEST(FailureDumps, AgentNodeDumpsTheFirstPlanOfFailedIterationsUpToTheCap) {
  const fs::path dir = scratch("node");
  FakeBus bus;
  std::atomic<bool> running{true};
  agent::AgentConfig c = agentConfig(2, Vec3(0, 0, 1), Vec3(5, 0, 1));
  c.epoch = sim::SimClock::realtimeNow() + 0.2;
  c.dump_failures = dir.string();
  c.dump_cap = 3;
  ASSERT_EQ(c.validate(), "");
  std::atomic<int> calls{0};
  std::atomic<uint64_t> iterations{0};
  std::ostringstream log;
  int code = -1;
  std::thread agent_thread([&] {
    agent::SimulationClock clock(c.epoch, 1.0, 0.0);
    // A planner that always fails the search; the requests differ by their budgets' call count.
    agent::AgentNode node(c, bus.join(2), &clock,
                          [&](const PlanRequest& r) {
                            PlanResult res;
                            res.status = PlanStatus::kSearchFailed;
                            res.message = "call " + std::to_string(++calls);
                            (void)r;
                            return res;
                          },
                          &running);
    std::thread stopper([&] {
      while (node.iterations() < 5) std::this_thread::sleep_for(std::chrono::milliseconds(10));
      running = false;
    });
    code = node.run(log);
    stopper.join();
    iterations = node.iterations();
  });
  agent_thread.join();
  EXPECT_EQ(code, 0);
  ASSERT_GE(iterations.load(), 5u);
  const std::vector<std::string> names = files(dir);
  ASSERT_EQ(names.size(), 3u);
  for (size_t k = 0; k < names.size(); ++k) {
    const io::PlanDump d = io::loadPlanDump((dir / names[k]).string());
    EXPECT_EQ(d.agent, 2);
    EXPECT_EQ(d.iteration, k + 1);
    EXPECT_EQ(d.outcome, "search_failed");
    EXPECT_EQ(d.message, "call " + std::to_string(k + 1));
    EXPECT_EQ(d.request.terminal_goal, Vec3(5, 0, 1));
    EXPECT_GT(d.request.search_budget_s, 0.0);
  }
  EXPECT_NE(log.str().find("dumped 3 iterations"), std::string::npos) << log.str();
  fs::remove_all(dir);
}

}  // namespace
}  // namespace mader::test
