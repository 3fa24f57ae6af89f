// Whole agents with their threads live (receiving, state, replanning), on the in-memory bus
// with the real planner and the real simulation clock: three agents swap places through the
// same point, in MADER mode and in robust mode. Checked by dense sampling of what each agent
// committed (perfect tracking: an agent flies its latest committed trajectory). This is also
// the test that runs under ThreadSanitizer (launcher/mader tsan).
#include "mader_agent/agent_node.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <condition_variable>
#include <map>
#include <mutex>
#include <sstream>
#include <thread>

#include "agent_test_util.hpp"
#include "mader_sim/clock.hpp"

namespace mader::test {
namespace {

struct Flown {
  std::vector<TrajectorySample> commits;  // in the order written (stamps increase)
  Vec3 at(double t) const {
    const TrajectorySample* cur = &commits.front();
    for (const auto& m : commits)
      if (m.stamp <= t) cur = &m;
    return cur->traj.position(t);
  }
};

void swapThroughTheMiddle(bool robust) {
  FakeBus bus;
  const int n = 3;
  const double radius = 2.5;
  std::atomic<bool> running{true};
  const double epoch = sim::SimClock::realtimeNow() + 0.5;
  std::vector<agent::AgentConfig> configs;
  for (int i = 0; i < n; ++i) {
    const double a = 2.0 * M_PI * i / n;
    const Vec3 p(radius * std::cos(a), radius * std::sin(a), 1.0);
    agent::AgentConfig c = agentConfig(i, p, Vec3(-p.x(), -p.y(), 1.0), robust);
    c.epoch = epoch;
    for (int j = 0; j < n; ++j)
      if (j != i && robust) c.peers.push_back(j);
    ASSERT_EQ(c.validate(), "");
    configs.push_back(c);
  }
  // Each agent's planner and node are made, run and destroyed in the agent's own thread, as in
  // the process (GLPK's memory belongs to the thread that allocated it).
  std::vector<FakeTransport*> transports;
  for (int i = 0; i < n; ++i) transports.push_back(bus.join(i));
  std::vector<agent::AgentNode*> nodes(n, nullptr);
  std::vector<uint64_t> iterations(n, 0), commits(n, 0);
  std::mutex mu;
  std::condition_variable cv;
  std::vector<std::ostringstream> logs(n);
  std::vector<int> codes(n, -1);
  std::vector<std::thread> threads;
  for (int i = 0; i < n; ++i)
    threads.emplace_back([&, i] {
      agent::SimulationClock own_clock(epoch, 1.0, 0.0);
      Planner planner(configs[i].planner);
      agent::AgentNode node(configs[i], transports[i], &own_clock,
                            [&](const PlanRequest& r) { return planner.plan(r); }, &running);
      {
        std::lock_guard<std::mutex> lock(mu);
        nodes[i] = &node;
      }
      cv.notify_all();
      codes[i] = node.run(logs[i]);
      std::lock_guard<std::mutex> lock(mu);
      iterations[i] = node.iterations();
      commits[i] = node.commits();
      nodes[i] = nullptr;
    });
  {
    std::unique_lock<std::mutex> lock(mu);
    cv.wait(lock, [&] { return std::all_of(nodes.begin(), nodes.end(), [](auto* p) { return p != nullptr; }); });
  }
  // Until every agent is at its goal, or 60 s of simulation time.
  const agent::SimulationClock clock(epoch, 1.0, 0.0);
  auto allAtGoal = [&] {
    std::lock_guard<std::mutex> lock(mu);  // the nodes live until running turns false
    for (agent::AgentNode* node : nodes)
      if (node->inbox().lock().status() != agent::Status::kGoal) return false;
    return true;
  };
  while (clock.now() < 60.0 && !allAtGoal()) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  const bool arrived = allAtGoal();
  running = false;
  for (auto& t : threads) t.join();
  for (int i = 0; i < n; ++i) EXPECT_EQ(codes[i], 0) << logs[i].str();
  EXPECT_TRUE(arrived);

  // What each agent committed, from its own writer, once per seq (republished copies and
  // relays left out).
  std::map<int, Flown> flown;
  for (const auto& m : bus.committedHistory()) {
    auto& c = flown[m.id].commits;
    if (c.empty() || m.seq > c.back().seq) c.push_back(m);
  }
  ASSERT_EQ(flown.size(), static_cast<size_t>(n));
  double t_end = 0.0;
  for (const auto& [id, f] : flown) {
    EXPECT_GE(f.commits.size(), 2u) << "agent " << id << " never committed a plan";
    for (size_t k = 1; k < f.commits.size(); ++k) EXPECT_GT(f.commits[k].seq, f.commits[k - 1].seq);
    t_end = std::max(t_end, f.commits.back().traj.endTime());
    // Ends where it was sent.
    EXPECT_LT((f.at(1e6) - configs[id].goal).norm(), configs[id].goal_tolerance) << "agent " << id;
  }
  // Dense check, 2 ms: no two boxes overlap, and no agent jumps.
  const double h = 2 * configs[0].planner.half_extent.x();
  double closest = 1e9;
  std::map<int, Vec3> prev;
  for (double t = 0.0; t <= t_end; t += 0.002) {
    std::map<int, Vec3> p;
    for (const auto& [id, f] : flown) p[id] = f.at(t);
    for (int i = 0; i < n; ++i)
      for (int j = i + 1; j < n; ++j) {
        const Vec3 d = (p[i] - p[j]).cwiseAbs();
        closest = std::min(closest, d.maxCoeff());
        ASSERT_FALSE(d.x() < h && d.y() < h && d.z() < h)
            << "agents " << i << " and " << j << " overlap at t = " << t;
      }
    for (int i = 0; i < n; ++i) {
      if (prev.count(i) != 0) {
        ASSERT_LT((p[i] - prev[i]).norm(), 0.002 * configs[i].planner.v_max.norm() + 1e-6) << "agent " << i << " jumps at t = " << t;
      }
      prev[i] = p[i];
    }
  }
  EXPECT_GT(closest, h);
  // Statistics went out for every iteration, and the states ended with the stop.
  for (int i = 0; i < n; ++i) {
    const auto stats = transports[i]->writtenStats();
    EXPECT_EQ(stats.size(), iterations[i]);
    EXPECT_GE(commits[i], 1u);
    for (const auto& s : stats) {
      EXPECT_EQ(s.robust, robust);
      // The planning thread's CPU time, over a span that starts and ends a clock read after the
      // wall time's: never more than the wall time plus those reads.
      EXPECT_GE(s.cpu_ms, 0.0);
      EXPECT_LE(s.cpu_ms, 1.02 * s.total_ms + 0.1);  // two clocks: a hair of slack
    }
    const auto states = transports[i]->writtenStates();
    ASSERT_FALSE(states.empty());
    EXPECT_EQ(states.back().second, agent::Status::kStopped);
  }
}

// The CPU clock is the calling thread's: work advances it, and it never runs ahead of the wall
// clock over the same span (one thread uses at most one core), sleeping included.
TEST(SimulationClock, CpuTimeIsTheCallingThreadsAndNeverExceedsTheWallTime) {
  agent::SimulationClock clock(sim::SimClock::realtimeNow(), 1.0, 0.0);
  const double w0 = clock.wallNow(), c0 = clock.cpuNow();
  volatile double x = 0.0;
  for (int i = 0; i < 2000000; ++i) x = x + std::sqrt(static_cast<double>(i));
  const double c1 = clock.cpuNow();
  EXPECT_GT(c1, c0);
  clock.sleepForWall(0.02);
  const double w2 = clock.wallNow(), c2 = clock.cpuNow();
  EXPECT_GE(c2, c1);
  EXPECT_LE(c2 - c0, w2 - w0);
  // Another thread's work is not this thread's CPU time.
  double other = 0.0;
  std::thread t([&] {
    const double s = clock.cpuNow();
    volatile double y = 0.0;
    for (int i = 0; i < 2000000; ++i) y = y + std::sqrt(static_cast<double>(i));
    other = clock.cpuNow() - s;
  });
  const double c3 = clock.cpuNow();
  t.join();
  EXPECT_GT(other, 0.0);
  EXPECT_LE(clock.cpuNow() - c3, other);
}

// The threat watch with its thread live: the agent's one plan takes 3 s (a starved process)
// and, while it runs, a dynamic obstacle's prediction arrives that passes through the point
// where the agent waits. What the agent committed is checked by dense sampling against the
// obstacle's motion; the watch's escape is in the log.
void watchWhileThePlannerHangs(bool robust) {
  FakeBus bus;
  std::atomic<bool> running{true};
  const double epoch = sim::SimClock::realtimeNow() + 0.3;
  agent::AgentConfig c = agentConfig(0, Vec3(0, 0, 1), Vec3(5, 0, 1), robust);
  c.epoch = epoch;
  ASSERT_EQ(c.validate(), "");
  FakeTransport* transport = bus.join(0);
  const uint64_t obstacle_writer = bus.foreignWriter();
  // At the agent's start point at t = 1.5, at 3 m/s along y.
  const PiecewisePolynomial obstacle = lineTrajectory(Vec3(0, 4.5, 1), 0.0, Vec3(0, -4.5, 1), 3.0);
  std::ostringstream log;
  int code = -1;
  std::atomic<int> plans{0};
  std::thread agent_thread([&] {
    agent::SimulationClock clock(epoch, 1.0, 0.0);
    agent::AgentNode node(c, transport, &clock,
                          [&](const PlanRequest&) {
                            if (plans++ == 0) clock.sleepFor(3.0);
                            PlanResult res;
                            res.status = PlanStatus::kSearchFailed;
                            return res;
                          },
                          &running);
    code = node.run(log);
  });
  const agent::SimulationClock clock(epoch, 1.0, 0.0);
  while (clock.now() < 0.4) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  agent::Received<TrajectorySample> o = agentMessage(7, 1, true, obstacle, obstacle_writer, 0.3);
  o.msg.kind = TrajectoryKind::kDynamicObstacle;
  transport->inject(o);
  while (clock.now() < 3.5) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  running = false;
  agent_thread.join();
  EXPECT_EQ(code, 0) << log.str();
  EXPECT_NE(log.str().find("threat watch escapes"), std::string::npos) << log.str();
  EXPECT_GE(plans.load(), 1);
  Flown f;
  for (const auto& m : bus.committedHistory())
    if (m.id == 0 && (f.commits.empty() || m.seq > f.commits.back().seq)) f.commits.push_back(m);
  ASSERT_GE(f.commits.size(), 2u) << "nothing but the start hold was committed";
  for (double t = 0.0; t < 3.5; t += 1e-3) {
    ASSERT_FALSE(((f.at(t) - obstacle.position(t)).cwiseAbs().array() < 0.45).all())
        << "hit at t = " << t << "\n" << log.str();
  }
}

TEST(AgentNode, TheThreatWatchEscapesWhileThePlannerHangsInMaderMode) {
  watchWhileThePlannerHangs(false);
}
TEST(AgentNode, TheThreatWatchEscapesWhileThePlannerHangsInRobustMode) {
  watchWhileThePlannerHangs(true);
}

TEST(AgentNode, ThreeAgentsSwapThroughTheMiddleInMaderMode) { swapThroughTheMiddle(false); }
TEST(AgentNode, ThreeAgentsSwapThroughTheMiddleInRobustMode) { swapThroughTheMiddle(true); }

}  // namespace
}  // namespace mader::test
