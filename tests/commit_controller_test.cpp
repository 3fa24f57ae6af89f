// The decisions of one replanning iteration (CommitController), driven with a fake planner, a
// fake clock and the in-memory transport: MADER's check / recheck / commit, the budget, and
// robust mode's candidate, delay check, acknowledged commit and emergency commit.
#include "mader_agent/commit_controller.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <tuple>

#include "agent_test_util.hpp"

namespace mader::test {
namespace {

using agent::CommitController;
using agent::Inbox;
using agent::Outcome;
using agent::Phase;

struct Agent {
  agent::AgentConfig c;
  FakeTransport* t;
  std::unique_ptr<Inbox> in;
};

struct ControllerFixture : ::testing::Test {
  FakeBus bus;
  FakeClock clock{0.0};
  std::atomic<bool> running{true};
  FakePlanner planner;
  Agent a0, a1;  // a0 is driven; a1 is a peer whose receiving side runs while a0 waits

  void SetUp() override {}
  void make(bool robust, const Vec3& goal0 = Vec3(5, 0, 1)) {
    a0.c = agentConfig(0, Vec3(0, 0, 1), goal0, robust);
    a1.c = agentConfig(1, Vec3(0, 5, 1), Vec3(0, -5, 1), robust);
    if (robust) a0.c.peers = {1};
    a0.t = bus.join(0);
    a1.t = bus.join(1);
    a0.in = std::make_unique<Inbox>(a0.c, a0.t, 0.0);
    a1.in = std::make_unique<Inbox>(a1.c, a1.t, 0.0);
    // Both have committed their start holds (as AgentNode does before its first iteration).
    for (Agent* a : {&a0, &a1}) {
      Inbox::Guard g = a->in->lock();
      g.outbox().publish(g.committed(), true, 0.0, 0.0);
    }
    pumpAll(0.0);
    // While a0 sleeps, both receiving sides run.
    clock.on_sleep = [this](double now) { pumpAll(now); };
  }
  void pumpAll(double now) {
    for (int i = 0; i < 2; ++i) {  // twice: an acknowledgement is released on the next pass
      a0.in->pump(now);
      a1.in->pump(now);
    }
  }
  std::unique_ptr<CommitController> controller() {
    return std::make_unique<CommitController>(
        a0.c, a0.in.get(), &clock,
        [this](const PlanRequest& r) {
          last_request = r;
          return planner(r);
        },
        &running);
  }
  // What agent 0 wrote, one per seq (republished copies left out).
  std::vector<TrajectorySample> writtenBy0(bool committed) {
    std::vector<TrajectorySample> out;
    for (const auto& m : a0.t->writtenTrajectories())
      if (m.committed == committed && (out.empty() || m.seq > out.back().seq)) out.push_back(m);
    return out;
  }
  std::vector<TrajectorySample> committedBy0() { return writtenBy0(true); }
  // The first time, on a 1 ms grid over [0, t_end), at which what agent 0 flew (from each
  // commit's stamp on, the trajectory it committed) overlaps `obstacle` (boxes of half-extents
  // 0.15 and 0.3), or +inf.
  double firstOverlap(const PiecewisePolynomial& obstacle, double t_end) {
    const std::vector<TrajectorySample> commits = committedBy0();
    double first = std::numeric_limits<double>::infinity();
    for (double t = 0.0; t < t_end; t += 1e-3) {
      const TrajectorySample* m = &commits.front();
      for (const auto& c : commits)
        if (c.stamp <= t) m = &c;
      const Vec3 p = m->traj.position(t);
      EXPECT_GE(p.z() - 0.15, 0.0 - 1e-9);  // the fixture's workspace is unbounded; z stays sane
      if (((p - obstacle.position(t)).cwiseAbs().array() < 0.45).all()) first = std::min(first, t);
    }
    return first;
  }
  std::vector<TrajectorySample> candidatesBy0() { return writtenBy0(false); }
  // A trajectory of agent 2 (or obstacle 2) that rests where a0's plan goes.
  void deliverBlocker(FakeTransport* to, Inbox* in, bool obstacle = false) {
    auto r = agentMessage(2, 1, true, lineTrajectory(Vec3(0.5, 0, 1), clock.now(), Vec3(0.5, 0, 1.01),
                                                     clock.now() + 5.0),
                          obstacle ? obstacle_writer : agent2_writer);
    if (obstacle) r.msg.kind = TrajectoryKind::kDynamicObstacle;
    to->inject(r);
    in->pump(clock.now());
  }
  uint64_t agent2_writer = bus.foreignWriter(), obstacle_writer = bus.foreignWriter();
  PlanRequest last_request;  // what the controller asked the planner last
};

TEST_F(ControllerFixture, MaderModeCommitsAPlanThatNothingContradicts) {
  make(false);
  auto ctl = controller();
  const agent::Iteration it = ctl->step();
  ASSERT_FALSE(it.idle);
  EXPECT_EQ(it.stats.outcome, Outcome::kCommitted);
  EXPECT_EQ(it.stats.iteration, 1u);
  EXPECT_FALSE(it.stats.robust);
  const auto committed = committedBy0();
  ASSERT_EQ(committed.size(), 2u);  // the start hold, then the plan
  EXPECT_EQ(committed[1].seq, 2u);
  EXPECT_TRUE(candidatesBy0().empty());
  // The committed trajectory is the hold up to t_A (delta t = 0.08 s ahead) and then the plan.
  const PiecewisePolynomial& flown = a0.in->lock().committed();
  EXPECT_TRUE(flown.position(0.05).isApprox(Vec3(0, 0, 1)));
  EXPECT_NEAR(flown.position(1.08).x(), 1.0, 1e-9);
  EXPECT_DOUBLE_EQ(committed[1].stamp, 0.0);
  // Paced: the next iteration not before delta_t_min.
  EXPECT_NEAR(it.next, 0.08, 1e-12);
  // The peer stores it.
  a1.in->pump(clock.now());
  EXPECT_EQ(a1.in->lock().store().find(TrajectoryKind::kAgent, 0, true)->seq, 2u);
}

TEST_F(ControllerFixture, MaderModeAbandonsAPlanThatATrajectoryArrivedDuringPlanningContradicts) {
  make(false);
  planner.before = [&] { deliverBlocker(a0.t, a0.in.get()); };
  auto ctl = controller();
  EXPECT_EQ(ctl->step().stats.outcome, Outcome::kCheckFailed);
  EXPECT_EQ(committedBy0().size(), 1u);
  EXPECT_TRUE(a0.in->lock().committed().position(1.0).isApprox(Vec3(0, 0, 1)));
}

TEST_F(ControllerFixture, MaderModeAbandonsAPlanWhenSomethingArrivesBetweenCheckAndCommit) {
  make(false);
  auto ctl = controller();
  ctl->setHook([&](Phase p) {
    if (p != Phase::kChecked) return;
    // Nowhere near the plan, but new: the recheck cannot tell, so the plan is abandoned.
    a0.t->inject(agentMessage(3, 1, true, lineTrajectory(Vec3(0, 30, 1), 0, Vec3(1, 30, 1), 1),
                              bus.foreignWriter()));
    a0.in->pump(clock.now());
  });
  EXPECT_EQ(ctl->step().stats.outcome, Outcome::kRecheckFailed);
  EXPECT_EQ(committedBy0().size(), 1u);
  // Without the arrival the next iteration commits.
  ctl->setHook(nullptr);
  EXPECT_EQ(ctl->step().stats.outcome, Outcome::kCommitted);
}

TEST_F(ControllerFixture, APlanThatComesBackAfterItsStartPointIsOverBudget) {
  make(false);
  planner.before = [&] { clock.set(clock.now() + 0.1); };  // t_A was 0.08 s ahead
  auto ctl = controller();
  const agent::Iteration it = ctl->step();
  EXPECT_EQ(it.stats.outcome, Outcome::kOverBudget);
  EXPECT_EQ(committedBy0().size(), 1u);
  // delta t follows the iteration's duration: alpha * 0.1 s next time.
  planner.before = nullptr;
  EXPECT_NEAR(ctl->step().stats.delta_t, 0.15, 1e-9);
}

TEST_F(ControllerFixture, CpuTimeIsMeasuredOverTheSameSpanAsTheWallTime) {
  make(false);
  // The planner takes 50 ms of wall time of which it gets 20 ms of CPU; the check adds 3 ms of
  // CPU in 10 ms.
  planner.before = [&] {
    clock.set(clock.now() + 0.05);
    clock.addCpu(0.02);
  };
  auto ctl = controller();
  ctl->setHook([&](Phase p) {
    if (p != Phase::kPlanned) return;
    clock.set(clock.now() + 0.01);
    clock.addCpu(0.003);
  });
  agent::Iteration it = ctl->step();
  EXPECT_EQ(it.stats.outcome, Outcome::kCommitted);
  EXPECT_NEAR(it.stats.total_ms, 60.0, 1e-9);
  EXPECT_NEAR(it.stats.cpu_ms, 23.0, 1e-9);
  // A failed plan: the span ends when the planner returns.
  ctl->setHook(nullptr);
  planner.status = PlanStatus::kSearchFailed;
  it = ctl->step();
  EXPECT_EQ(it.stats.outcome, Outcome::kSearchFailed);
  EXPECT_NEAR(it.stats.total_ms, 50.0, 1e-9);
  EXPECT_NEAR(it.stats.cpu_ms, 20.0, 1e-9);
}

TEST_F(ControllerFixture, PlannerFailuresAreReportedAndNothingIsPublished) {
  make(false);
  auto ctl = controller();
  for (PlanStatus s : {PlanStatus::kSearchFailed, PlanStatus::kOptimizerInfeasible,
                       PlanStatus::kDeadline, PlanStatus::kInvalidRequest}) {
    planner.status = s;
    EXPECT_EQ(ctl->step().stats.outcome, agent::outcomeOf(s));
  }
  EXPECT_EQ(committedBy0().size(), 1u);
}

TEST_F(ControllerFixture, AnAgentWhosePlanEndsOnItsGoalStopsReplanningAndArrives) {
  make(false);
  a0.in->lock().setCommitted(lineTrajectory(Vec3(0, 0, 1), 0.0, a0.c.goal, 2.0));
  auto ctl = controller();
  agent::Iteration it = ctl->step();
  EXPECT_TRUE(it.idle);
  EXPECT_EQ(planner.calls, 0);
  EXPECT_EQ(a0.in->lock().status(), agent::Status::kFlying);
  clock.set(2.0);
  it = ctl->step();
  EXPECT_TRUE(it.idle);
  EXPECT_EQ(a0.in->lock().status(), agent::Status::kGoal);
}

TEST_F(ControllerFixture, RobustModeCommitsOnceThePeerHasAcknowledgedTheCandidate) {
  make(true);
  auto ctl = controller();
  const agent::Iteration it = ctl->step();
  EXPECT_EQ(it.stats.outcome, Outcome::kCommitted);
  EXPECT_TRUE(it.stats.robust);
  const auto cands = candidatesBy0();
  const auto committed = committedBy0();
  ASSERT_EQ(cands.size(), 1u);
  ASSERT_EQ(committed.size(), 2u);
  EXPECT_EQ(cands[0].seq, 2u);
  EXPECT_EQ(committed[1].seq, 3u);
  // Committed no earlier than delta_DC after the candidate went out, and it flies the plan.
  EXPECT_GE(committed[1].stamp, cands[0].stamp + a0.c.delta_dc - 1e-12);
  EXPECT_TRUE(committed[1].traj.position(5.0).isApprox(cands[0].traj.position(5.0)));
  // The peer acknowledged it.
  const auto acks = a1.t->writtenAcks();
  ASSERT_FALSE(acks.empty());
  EXPECT_EQ(acks.back().to, 0);
  EXPECT_EQ(acks.back().seq, 2u);
  ASSERT_EQ(ctl->ackWaits().size(), 1u);
  EXPECT_FALSE(a0.in->lock().outbox().pendingCandidate().has_value());
}

TEST_F(ControllerFixture, RobustModeDoesNotCommitWithoutTheAcknowledgementAndWidensItsHorizon) {
  make(true);
  bus.setFilter([](FakeBus::Topic t, int from, int to) {
    return !(t == FakeBus::Topic::kAck && from == 1 && to == 0);
  });
  auto ctl = controller();
  const double h0 = ctl->horizon();
  EXPECT_EQ(ctl->step().stats.outcome, Outcome::kAckMissing);
  EXPECT_EQ(committedBy0().size(), 1u);
  EXPECT_FALSE(a0.in->lock().outbox().pendingCandidate().has_value());  // not republished
  EXPECT_NEAR(ctl->horizon(), 2 * h0, 1e-12);
  // The acknowledgements get through again: the next candidate is committed.
  bus.setFilter(nullptr);
  clock.set(clock.now() + 0.1);
  EXPECT_EQ(ctl->step().stats.outcome, Outcome::kCommitted);
  EXPECT_EQ(committedBy0().size(), 2u);
}

TEST_F(ControllerFixture, RobustModeCountsNoAcknowledgementThatComesAfterTheDeadline) {
  // The acknowledgements reach agent 0 300 ms late (its incoming shim delays them), past the
  // deadline of the candidate they acknowledge (t_A - 10 ms, about 150 ms after publication).
  sim::FaultSpec late;
  ASSERT_EQ(sim::parseFaultSpec("delay=300ms", &late), "");
  make(true);
  a0.c.fault_in = late;
  a0.in = std::make_unique<Inbox>(a0.c, a0.t, 0.0);
  {
    Inbox::Guard g = a0.in->lock();
    g.outbox().publish(g.committed(), true, 0.0, 0.0);
  }
  for (double t = 0.1; t < 0.95; t += 0.1) {  // agent 1's republished hold gets through the delay
    clock.set(t);
    pumpAll(t);
  }
  ASSERT_NE(a0.in->lock().store().find(TrajectoryKind::kAgent, 1, true), nullptr);
  auto ctl = controller();
  EXPECT_EQ(ctl->step().stats.outcome, Outcome::kAckMissing);
  // The late acknowledgement of that candidate arrives now; it does not count for the next
  // candidate, which again misses its own.
  clock.set(clock.now() + 0.4);
  pumpAll(clock.now());
  EXPECT_EQ(ctl->step().stats.outcome, Outcome::kAckMissing);
  EXPECT_EQ(committedBy0().size(), 1u);
  // Each miss doubles the horizon; once the deadline lies beyond the 300 ms the
  // acknowledgements take, the candidate is committed.
  clock.set(clock.now() + 0.4);
  pumpAll(clock.now());
  EXPECT_NEAR(ctl->horizon(), 4 * a0.c.delta_dc, 1e-12);
  EXPECT_EQ(ctl->step().stats.outcome, Outcome::kCommitted);
}

// Liveness (docs/faults-design.md, "Liveness"): robust mode goes on committing under the faults
// that leave the acknowledgements a way through.

// Runs a0's iterations until `until` (simulation time), each from where the last one left off;
// returns the outcomes.
std::vector<Outcome> runUntil(CommitController& ctl, FakeClock& clock, double until) {
  std::vector<Outcome> out;
  while (clock.now() < until) {
    const agent::Iteration it = ctl.step();
    if (!it.idle) out.push_back(it.stats.outcome);
    if (it.next > clock.now()) clock.sleepFor(it.next - clock.now());
  }
  return out;
}
long countOf(const std::vector<Outcome>& v, Outcome o) { return std::count(v.begin(), v.end(), o); }

TEST_F(ControllerFixture, LostAcknowledgementsAreRepairedByTheCopiesOfTheRepublishedCandidate) {
  make(true);
  // Every other acknowledgement from agent 1 is lost (the first of each candidate among them).
  int acks = 0;
  bus.setFilter([&acks](FakeBus::Topic t, int from, int to) {
    return !(t == FakeBus::Topic::kAck && from == 1 && to == 0 && acks++ % 2 == 0);
  });
  auto ctl = controller();
  const std::vector<Outcome> o = runUntil(*ctl, clock, 3.0);
  EXPECT_GE(acks, 4);
  // Commits go on: at least one in three iterations.
  EXPECT_GE(3 * countOf(o, Outcome::kCommitted), static_cast<long>(o.size())) << o.size();
}

TEST_F(ControllerFixture, APeerAtItsGoalKeepsAcknowledging) {
  make(true);
  a1.in->lock().setStatus(agent::Status::kGoal);
  auto ctl = controller();
  EXPECT_EQ(ctl->step().stats.outcome, Outcome::kCommitted);
  EXPECT_EQ(a1.in->lock().status(), agent::Status::kGoal);
}

TEST_F(ControllerFixture, APeerWhoseProcessIsGoneIsNoLongerWaitedFor) {
  make(true);
  auto ctl = controller();
  EXPECT_EQ(ctl->step().stats.outcome, Outcome::kCommitted);
  // Agent 1's process dies: its writers are no longer matched (its DDS lease expired), and
  // its last trajectory stays a constraint.
  bus.leave(a1.t);
  clock.set(clock.now() + 0.1);
  EXPECT_EQ(ctl->step().stats.outcome, Outcome::kCommitted);
  EXPECT_NE(a0.in->lock().store().find(TrajectoryKind::kAgent, 1, true), nullptr);
}

TEST_F(ControllerFixture, CommitsResumeWhenAPartitionEnds) {
  make(true);
  // Nothing crosses between the two agents during [0, 2) s.
  bus.setFilter([this](FakeBus::Topic, int from, int to) {
    return !(from != to && clock.now() < 2.0);
  });
  auto ctl = controller();
  const std::vector<Outcome> o = runUntil(*ctl, clock, 6.0);
  EXPECT_GT(countOf(o, Outcome::kAckMissing), 0);
  const auto commits = committedBy0();
  ASSERT_GE(commits.size(), 6u);  // the start hold, then commits after the partition
  // Nothing was committed while the partition lasted, and commits resumed promptly after it
  // (the acknowledgements of the pending candidate's next copy, or of the next candidate).
  for (size_t i = 1; i < commits.size(); ++i) EXPECT_GE(commits[i].stamp, 2.0) << i;
  EXPECT_LT(commits[1].stamp, 2.5);
  // The horizon came back down from its partition backoff.
  EXPECT_LT(ctl->horizon(), 0.5);
}

TEST_F(ControllerFixture, DuplicatedAndReorderedAcknowledgementsDoNotStopTheCommits) {
  sim::FaultSpec f;
  ASSERT_EQ(sim::parseFaultSpec("dup=0.5,reorder=0.5:30ms", &f), "");
  make(true);
  a0.c.fault_in = f;
  a0.in = std::make_unique<Inbox>(a0.c, a0.t, 0.0);
  {
    Inbox::Guard g = a0.in->lock();
    g.outbox().publish(g.committed(), true, 0.0, 0.0);
  }
  pumpAll(0.0);
  pumpAll(0.05);
  auto ctl = controller();
  const std::vector<Outcome> o = runUntil(*ctl, clock, 3.0);
  ASSERT_FALSE(o.empty());
  EXPECT_GE(2 * countOf(o, Outcome::kCommitted), static_cast<long>(o.size()));
}

TEST_F(ControllerFixture, RobustModeWithoutAcknowledgementsCommitsAfterTheDelayCheck) {
  make(true);
  a0.c.acks = false;
  bus.setFilter([](FakeBus::Topic t, int, int) { return t != FakeBus::Topic::kAck; });
  auto ctl = controller();
  EXPECT_EQ(ctl->step().stats.outcome, Outcome::kCommitted);
  EXPECT_TRUE(ctl->ackWaits().empty());
}

TEST_F(ControllerFixture, RobustModeAbandonsACandidateThatATrajectoryArrivingInTheDelayCheckContradicts) {
  make(true);
  auto ctl = controller();
  ctl->setHook([&](Phase p) {
    if (p == Phase::kPublished) deliverBlocker(a0.t, a0.in.get());
  });
  const agent::Iteration it = ctl->step();
  EXPECT_EQ(it.stats.outcome, Outcome::kDelayCheckFailed);
  EXPECT_EQ(committedBy0().size(), 1u);
  EXPECT_FALSE(a0.in->lock().outbox().pendingCandidate().has_value());
  EXPECT_GE(it.next, clock.now());
}

TEST_F(ControllerFixture, RobustModeCommitsInAnEmergencyWhenAnObstacleIsAboutToHitTheWaitingAgent) {
  make(true);
  bus.setFilter([](FakeBus::Topic t, int from, int to) {
    return !(t == FakeBus::Topic::kAck && from == 1 && to == 0);
  });
  // A dynamic obstacle that comes through the start point in 0.5 s.
  agent::Received<TrajectorySample> o =
      agentMessage(7, 1, true, lineTrajectory(Vec3(0, 3, 1), 0.0, Vec3(0, -3, 1), 1.0), obstacle_writer, 0.3);
  o.msg.kind = TrajectoryKind::kDynamicObstacle;
  a0.t->inject(o);
  a0.in->pump(0.0);
  // The plan heads away along x (the obstacle crosses behind it). The escape, which would
  // otherwise take this iteration (the obstacle is nearer than a plan), is off.
  planner.speed = 4.0;
  a0.c.escape = false;
  auto ctl = controller();
  const agent::Iteration it = ctl->step();
  EXPECT_EQ(it.stats.outcome, Outcome::kEmergencyCommit);
  EXPECT_EQ(ctl->emergencies(), 1);
  EXPECT_EQ(committedBy0().size(), 2u);
  // Its start point lay only delta_DC beyond the delay check.
  EXPECT_NEAR(committedBy0()[1].traj.endTime(), 0.08 + a0.c.delta_dc + planner.duration, 1e-9);
}

TEST_F(ControllerFixture, WithoutAThreatAMissingAcknowledgementIsNoEmergency) {
  make(true);
  bus.setFilter([](FakeBus::Topic t, int from, int to) {
    return !(t == FakeBus::Topic::kAck && from == 1 && to == 0);
  });
  auto ctl = controller();
  EXPECT_EQ(ctl->step().stats.outcome, Outcome::kAckMissing);
  EXPECT_EQ(ctl->emergencies(), 0);
}

// The wait for acknowledgements can outlast the threat test made before the plan: an obstacle
// whose prediction arrives during the delay check, and comes at the waiting agent, makes the
// commit at the deadline an emergency one.
TEST_F(ControllerFixture, AThreatThatComesUpDuringTheWaitMakesTheCommitAnEmergency) {
  make(true);
  bus.setFilter([](FakeBus::Topic t, int from, int to) {
    return !(t == FakeBus::Topic::kAck && from == 1 && to == 0);
  });
  planner.speed = 4.0;  // away along x; the obstacle crosses the start point at t = 1.5, along y
  auto ctl = controller();
  bool injected = false;
  ctl->setHook([&](Phase p) {
    if (p != Phase::kPublished || injected) return;
    injected = true;
    agent::Received<TrajectorySample> o = agentMessage(
        7, 1, true, lineTrajectory(Vec3(0, 4.5, 1), 0.0, Vec3(0, -4.5, 1), 3.0), obstacle_writer, 0.3);
    o.msg.kind = TrajectoryKind::kDynamicObstacle;
    a0.t->inject(o);
    a0.in->pump(clock.now());
  });
  const agent::Iteration it = ctl->step();
  ASSERT_TRUE(injected);
  EXPECT_EQ(it.stats.outcome, Outcome::kEmergencyCommit);
  EXPECT_EQ(ctl->emergencies(), 1);
  EXPECT_EQ(committedBy0().size(), 2u);
}

// The threat watch: a plan takes 3 s of simulation time (a starved process) and, while it runs,
// an obstacle's prediction arrives that passes through the point where the agent waits. The
// watch, called every 50 ms meanwhile (as the watch thread is), escapes; the plan that comes
// back afterwards starts on a trajectory that is no longer committed, and is dropped. Without
// the watch the agent is hit. What it flew is checked by dense sampling against the obstacle.
struct WatchFixture : ControllerFixture, ::testing::WithParamInterface<bool> {
  struct Result {
    double first_overlap;
    std::vector<agent::IterationStats> watched;
    agent::Iteration first;
    long watch_escapes = 0;  // as the controller counts them
  };
  // The obstacle passes the start point at `at_a`; the plan takes `plan_s`; the start point of
  // the plan lies delta_t_min ahead (when set).
  Result run(bool watch, double at_a = 1.5, double plan_s = 3.0, double delta_t_min = 0.0) {
    make(GetParam());
    if (delta_t_min > 0) a0.c.delta_t_min = a0.c.delta_t_max = delta_t_min;
    obstacle = lineTrajectory(Vec3(0, 3 * at_a, 1), 0.0, Vec3(0, -3 * at_a, 1), 2 * at_a);
    auto ctl = controller();
    Result r;
    bool injected = false;
    planner.before = [&] {
      const double end = clock.now() + plan_s;
      while (clock.now() < end) {
        clock.sleepFor(CommitController::kWatchPeriod);
        if (!injected && clock.now() >= 0.4) {
          injected = true;
          agent::Received<TrajectorySample> o =
              agentMessage(7, 1, true, obstacle, obstacle_writer, 0.3);
          o.msg.kind = TrajectoryKind::kDynamicObstacle;
          a0.t->inject(o);
          a0.in->pump(clock.now());
        }
        if (!watch) continue;
        if (std::optional<agent::IterationStats> e = ctl->watch()) r.watched.push_back(*e);
      }
    };
    r.first = ctl->step();
    r.watch_escapes = ctl->watchEscapes();
    planner.before = nullptr;
    EXPECT_TRUE(injected);
    r.first_overlap = firstOverlap(obstacle, 4.0);
    return r;
  }
  PiecewisePolynomial obstacle;
};

TEST_P(WatchFixture, TheWatchEscapesWhileThePlannerIsLate) {
  const Result r = run(true);
  EXPECT_EQ(r.first_overlap, std::numeric_limits<double>::infinity());
  ASSERT_FALSE(r.watched.empty());
  EXPECT_EQ(r.watched.front().outcome, Outcome::kEscapeCommitted);
  // Before the obstacle came, nothing to do.
  EXPECT_GE(r.watched.front().t, 0.4);
  EXPECT_EQ(r.watch_escapes, static_cast<long>(r.watched.size()));
  // The late plan is not committed over the escape.
  EXPECT_EQ(r.first.stats.outcome, Outcome::kRecheckFailed);
  const std::vector<TrajectorySample> commits = committedBy0();
  EXPECT_LT(commits.back().stamp, 3.0);
}

TEST_P(WatchFixture, WithoutTheWatchTheWaitingAgentIsHit) {
  const Result r = run(false);
  EXPECT_LT(r.first_overlap, 3.0);
  EXPECT_EQ(committedBy0().size(), 1u);
}

// A plan that comes back before its start point, after the watch escaped: it starts on the
// trajectory the escape replaced, and committing it would join it to the escape with a jump.
TEST_P(WatchFixture, APlanThatComesBackAfterTheWatchEscapedIsDropped) {
  // The obstacle passes the start point at t = 1 and is gone from it by t_a = 1.5; the plan,
  // straight on along x from there, is clear of it and back at 0.6 s.
  const Result r = run(true, 1.0, 0.6, 1.5);
  EXPECT_EQ(r.first_overlap, std::numeric_limits<double>::infinity());
  ASSERT_FALSE(r.watched.empty());
  EXPECT_EQ(r.watched.front().outcome, Outcome::kEscapeCommitted);
  EXPECT_EQ(r.first.stats.outcome, Outcome::kRecheckFailed);
  const std::vector<TrajectorySample> commits = committedBy0();
  ASSERT_EQ(commits.size(), 2u);  // the start hold, the escape
  EXPECT_LT(commits.back().stamp, 0.6);
}

INSTANTIATE_TEST_SUITE_P(Modes, WatchFixture, ::testing::Bool());

// With no threat the watch does nothing, whatever the planner does.
TEST_F(ControllerFixture, TheWatchLeavesAPlanAloneWithoutAThreat) {
  make(true);
  auto ctl = controller();
  int tried = 0;
  planner.before = [&] {
    for (int i = 0; i < 40; ++i) {
      clock.sleepFor(CommitController::kWatchPeriod);
      if (ctl->watch()) ++tried;
    }
  };
  EXPECT_EQ(ctl->step().stats.outcome, Outcome::kOverBudget);
  EXPECT_EQ(tried, 0);
  EXPECT_EQ(ctl->escapes(), 0);
}

// The planner fails (or overruns) iteration after iteration while an obstacle's prediction
// passes through the point where the agent rests. What the agent flies, rebuilt from what it
// committed, is checked by dense sampling against the obstacle; without the escape it is hit.
struct Flown {
  double first_overlap = std::numeric_limits<double>::infinity();
  int escapes = 0;
  int iterations = 0;
};

enum class Failure { kSearch, kOverrun };

struct EscapeFixture : ControllerFixture, ::testing::WithParamInterface<std::tuple<bool, Failure>> {
  // at_goal: the agent starts on its goal (idle but for the obstacle).
  Flown run(bool escape, double t_end, bool at_goal = false) {
    const bool robust = std::get<0>(GetParam());
    make(robust, at_goal ? Vec3(0, 0, 1) : Vec3(5, 0, 1));
    a0.c.escape = escape;
    // The obstacle comes along the agent's line at 3 m/s and passes its rest point at t = 1.
    obstacle = lineTrajectory(Vec3(3, 0, 1), 0.0, Vec3(-6, 0, 1), 3.0);
    agent::Received<TrajectorySample> o = agentMessage(7, 1, true, obstacle, obstacle_writer, 0.3);
    o.msg.kind = TrajectoryKind::kDynamicObstacle;
    a0.t->inject(o);
    a0.in->pump(0.0);
    // Each plan takes 0.4 s of simulation time; it fails, or comes back too late to commit.
    if (std::get<1>(GetParam()) == Failure::kSearch) {
      planner.status = PlanStatus::kSearchFailed;
      planner.before = [this] { clock.sleepFor(0.4); };
    } else {
      planner.before = [this] { clock.sleepFor(0.7); };
    }
    auto ctl = controller();
    Flown f;
    while (clock.now() < t_end) {
      const agent::Iteration it = ctl->step();
      ++f.iterations;
      if (it.has_escape && it.escape.outcome == Outcome::kEscapeCommitted) ++f.escapes;
      if (!it.has_escape && it.stats.outcome == Outcome::kEscapeCommitted) ++f.escapes;
      if (it.next > clock.now()) clock.sleepFor(it.next - clock.now());
    }
    f.first_overlap = firstOverlap(obstacle, t_end);
    return f;
  }
  PiecewisePolynomial obstacle;
};

TEST_P(EscapeFixture, NoAgentIsHitWhileItsPlannerFails) {
  const Flown f = run(true, 3.0);
  EXPECT_EQ(f.first_overlap, std::numeric_limits<double>::infinity());
  EXPECT_GE(f.escapes, 1);
}

// An agent at its goal (or whose committed plan ends there) does not stop looking: an obstacle
// coming makes it plan and escape like any other agent.
TEST_P(EscapeFixture, AnAgentAtItsGoalIsNotHitEither) {
  const Flown f = run(true, 3.0, true);
  EXPECT_EQ(f.first_overlap, std::numeric_limits<double>::infinity());
  EXPECT_GE(f.escapes, 1);
  const Flown g = run(false, 3.0, true);
  EXPECT_LT(g.first_overlap, 1.0);
}

TEST_P(EscapeFixture, WithoutTheEscapeTheRestingAgentIsHit) {
  const Flown f = run(false, 3.0);
  EXPECT_LT(f.first_overlap, 1.0);
  EXPECT_EQ(f.escapes, 0);
}

INSTANTIATE_TEST_SUITE_P(Modes, EscapeFixture,
                         ::testing::Combine(::testing::Bool(),
                                            ::testing::Values(Failure::kSearch, Failure::kOverrun)));

// Two commits that raced (each agent missed the other's message in flight): agent 2's committed
// trajectory, published before agent 0's last commit, runs through agent 0's rest point. Agent 0,
// whose planner fails, gets out of the way.
TEST_F(ControllerFixture, TheLaterOfTwoRacingCommitsEscapes) {
  make(false);
  const PiecewisePolynomial other = lineTrajectory(Vec3(0, 3, 1), 0.0, Vec3(0, -3, 1), 3.0);
  a0.t->inject(agentMessage(2, 5, true, other, agent2_writer));
  a0.in->pump(0.0);
  planner.status = PlanStatus::kSearchFailed;
  planner.before = [this] { clock.sleepFor(0.3); };
  auto ctl = controller();
  while (clock.now() < 3.0) {
    const agent::Iteration it = ctl->step();
    if (it.next > clock.now()) clock.sleepFor(it.next - clock.now());
  }
  EXPECT_GE(ctl->escapes(), 1);
  const std::vector<TrajectorySample> commits = committedBy0();
  for (double t = 0.0; t < 3.0; t += 1e-3) {
    const TrajectorySample* m = &commits.front();
    for (const auto& c : commits)
      if (c.stamp <= t) m = &c;
    EXPECT_FALSE(((m->traj.position(t) - other.position(t)).cwiseAbs().array() < 0.3).all()) << t;
  }
}

TEST_F(ControllerFixture, NoEscapeWithoutAThreat) {
  make(false);
  planner.status = PlanStatus::kSearchFailed;
  auto ctl = controller();
  for (int i = 0; i < 5; ++i) {
    const agent::Iteration it = ctl->step();
    EXPECT_FALSE(it.has_escape);
    EXPECT_EQ(it.stats.outcome, Outcome::kSearchFailed);
    clock.sleepFor(0.1);
  }
  EXPECT_EQ(ctl->escapes(), 0);
  EXPECT_EQ(committedBy0().size(), 1u);
}

// The terminal hold: the time the next plan takes to commit at the earliest (two expected
// iterations and δt_min, δt_max the expected one until iterations have been measured), at
// most the configured 1.5 s; exactly the configured value when the configuration sets it.
TEST_F(ControllerFixture, TheTerminalHoldFollowsTheSafeWindowUnlessConfigured) {
  for (bool configured : {false, true}) {
    make(false);
    a0.c.hold_configured = configured;
    a0.c.goal = Vec3(50, 0, 1);
    auto ctl = controller();
    planner.duration = 2.0;
    double first = -1.0;
    for (int k = 0; k < 12; ++k) {
      const agent::Iteration it = ctl->step();
      ASSERT_FALSE(it.idle);
      if (first < 0) first = last_request.terminal_hold_s;
      clock.set(std::max(it.next, clock.now()));
    }
    // The first iteration has no measured ones before it: δt_max is the expected iteration.
    EXPECT_DOUBLE_EQ(first, configured ? 1.5
                                       : std::min(1.5, 2.0 * a0.c.delta_t_max + a0.c.delta_t_min))
        << "configured " << configured;
    if (configured) {
      EXPECT_DOUBLE_EQ(last_request.terminal_hold_s, 1.5);
    } else {
      // Fast iterations: the window is 2 x 0.08 + 0.08 + 0.5 s, the hold that less its margin.
      EXPECT_LT(last_request.terminal_hold_s, 0.5);
      EXPECT_DOUBLE_EQ(last_request.terminal_hold_s, std::min(1.5, ctl->safeWindow() - 0.5));
    }
  }
}

// Robust mode keeps its configured hold (3 s): a threatened rest point there leads to emergency
// commits without acknowledgements.
TEST_F(ControllerFixture, RobustModeKeepsItsTerminalHold) {
  make(true);
  a0.c.goal = Vec3(50, 0, 1);
  auto ctl = controller();
  for (int k = 0; k < 6; ++k) {
    const agent::Iteration it = ctl->step();
    if (it.idle) break;
    EXPECT_DOUBLE_EQ(last_request.terminal_hold_s, agent::kRobustTerminalHold);
    clock.set(std::max(it.next, clock.now()));
  }
  EXPECT_GT(planner.calls, 0);
}

// An obstacle's prediction that arrives while an escape is made, and that the escape does not
// clear either (a box over the whole scene from t = 2 s), does not reject it: it stays
// the better of the two. Without that, an escape in a dense world is rejected by every
// refresh of the predictions.
TEST_F(ControllerFixture, AnEscapeThatStaysBetterIsNotRejectedByAnObstacleRefresh) {
  make(false);
  planner.status = PlanStatus::kSearchFailed;
  planner.before = [this] { clock.sleepFor(0.4); };
  const PiecewisePolynomial incoming = lineTrajectory(Vec3(3, 0, 1), 0.0, Vec3(-6, 0, 1), 3.0);
  agent::Received<TrajectorySample> o = agentMessage(7, 1, true, incoming, obstacle_writer, 0.3);
  o.msg.kind = TrajectoryKind::kDynamicObstacle;
  a0.t->inject(o);
  a0.in->pump(0.0);
  auto ctl = controller();
  bool delivered = false;
  ctl->setHook([&](agent::Phase p) {
    if (p != agent::Phase::kPlanned || delivered) return;  // the escape's candidates are made
    delivered = true;
    // Obstacle 8: a 6 m box from 30 m away, over the whole scene from t = 2 s on.
    PiecewisePolynomial later = lineTrajectory(Vec3(0, 30, 1), 0.0, Vec3(0, 0, 1), 2.0);
    agent::Received<TrajectorySample> b = agentMessage(8, 1, true, later, obstacle_writer, 6.0);
    b.msg.kind = TrajectoryKind::kDynamicObstacle;
    a0.t->inject(b);
    a0.in->pump(clock.now());
  });
  // The first escape is the one the prediction arrives during (the hook fires once its
  // candidates are made): it is committed.
  Outcome first = Outcome::kCommitted;
  bool seen = false;
  while (clock.now() < 1.0 && !seen) {
    const agent::Iteration it = ctl->step();
    for (const auto* s : {&it.stats, it.has_escape ? &it.escape : nullptr}) {
      if (s == nullptr || seen) continue;
      if (s->outcome == Outcome::kEscapeCommitted || s->outcome == Outcome::kEscapeRejected ||
          s->outcome == Outcome::kEscapeNone) {
        first = s->outcome;
        seen = true;
      }
    }
    if (it.next > clock.now()) clock.sleepFor(it.next - clock.now());
  }
  EXPECT_TRUE(delivered);
  ASSERT_TRUE(seen);
  EXPECT_EQ(first, Outcome::kEscapeCommitted);
}

}  // namespace
}  // namespace mader::test
