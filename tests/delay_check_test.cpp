// Robust mode's delay check (agent::delayCheck) on a scripted timeline driven by a fake clock.
#include <gtest/gtest.h>

#include <map>
#include <utility>
#include <vector>

#include "deconfliction_fixtures.hpp"
#include "fake_transport.hpp"
#include "mader/commit_ack.hpp"
#include "mader/deconfliction.hpp"
#include "mader_agent/delay_check.hpp"

namespace mader {
namespace {

using test::agentAt;
using test::makePlan;

// Robust mode's delay check on a scripted timeline: the candidate is published at t = 10 with
// delta_DC = 0.1 s; `script` holds (arrival time, trajectory) pairs delivered as the fake clock
// passes them.
struct DelayHarness {
  DelayHarness() {
    clock.on_sleep = [this](double now) {
      ++waits;
      t = now;
      deliver();
    };
  }
  DelayHarness(const DelayHarness&) = delete;
  TrajectoryStore store{0};
  SeparatorLP lp;
  double t = 10.0;
  test::FakeClock clock{10.0};
  std::vector<std::pair<double, StoredTrajectory>> script;
  int waits = 0;
  // Acknowledgements: (arrival time, peer) pairs, recorded in `acks` as the clock passes them.
  std::vector<std::pair<double, int>> ack_script;
  AckTracker acks;
  uint64_t cand_seq = 0;  // 0: no acknowledgements are waited for
  double deadline = 10.1;
  // The committed seq each peer's acknowledgements name (0 by default), and whether an
  // acknowledgement counts only once that committed trajectory is in the store.
  std::map<int, uint64_t> ack_committed;
  bool require_held = true;
  void deliver() {
    for (auto it = script.begin(); it != script.end();) {
      if (it->first <= t) {
        store.insert(it->second);
        it = script.erase(it);
      } else {
        ++it;
      }
    }
    for (auto it = ack_script.begin(); it != ack_script.end();) {
      if (it->first <= t) {
        acks.ack(it->second, cand_seq, ack_committed[it->second]);
        it = ack_script.erase(it);
      } else {
        ++it;
      }
    }
  }
  CommitDecision run(const PiecewisePolynomial& plan, long* c_last) {
    const long c0 = store.arrivals();
    clock.set(t);
    CommitDecision d = agent::delayCheck(
        &clock, c0, plan, Vec3::Constant(0.15), 0.1, &lp, 10.1, deadline,
        [&] {
          const AckTracker::Holds held = [&](int peer, uint64_t cs) {
            const StoredTrajectory* s = store.find(TrajectoryKind::kAgent, peer, true);
            return cs == 0 || (s != nullptr && s->seq >= cs);
          };
          return cand_seq == 0 ||
                 acks.complete(cand_seq, [](int) { return true; }, require_held ? held : nullptr);
        },
        [&] { return store.arrivals(); }, [&](long c) { return store.arrivedSince(c); }, c_last);
    return d;
  }
};

TEST(DelayCheck, ConflictArrivingWithinDeltaDcBlocksTheCommit) {
  const PlanResult plan = makePlan();
  ASSERT_EQ(plan.status, PlanStatus::kSuccess);
  const Vec3 on_path = plan.trajectory.position(0.5 * (plan.trajectory.startTime() + plan.trajectory.endTime()));
  DelayHarness h;
  h.script.push_back({10.05, agentAt(1, on_path, 4.99, 7, false)});  // another's candidate
  long c_last = -1;
  EXPECT_EQ(h.run(plan.trajectory, &c_last), CommitDecision::kDelayCheckFailed);
  EXPECT_LE(h.t, 10.06);  // failed as soon as it arrived, not at the end of the window
}

TEST(DelayCheck, ConflictArrivingAfterDeltaDcDoesNotBlock) {
  const PlanResult plan = makePlan();
  ASSERT_EQ(plan.status, PlanStatus::kSuccess);
  const Vec3 on_path = plan.trajectory.position(0.5 * (plan.trajectory.startTime() + plan.trajectory.endTime()));
  DelayHarness h;
  h.script.push_back({10.15, agentAt(1, on_path, 4.99)});
  h.script.push_back({10.04, agentAt(2, Vec3(0, 6, 1), 5.0)});  // arrives in time, no conflict
  long c_last = -1;
  EXPECT_EQ(h.run(plan.trajectory, &c_last), CommitDecision::kCommit);
  EXPECT_GE(h.t, 10.1);  // the whole window was waited out
  EXPECT_EQ(c_last, h.store.arrivals());
  EXPECT_GT(h.waits, 1);
  // Stored between the last round and the commit: the tail check under the lock catches it.
  h.t = 10.2;
  h.deliver();
  EXPECT_FALSE(delayCheckTail(plan.trajectory, Vec3::Constant(0.15), 0.1, &h.lp,
                              h.store.arrivedSince(c_last)));
}

TEST(DelayCheck, DynamicObstacleConflictAlsoBlocks) {
  const PlanResult plan = makePlan();
  ASSERT_EQ(plan.status, PlanStatus::kSuccess);
  const Vec3 on_path = plan.trajectory.position(plan.trajectory.startTime() + 0.3);
  StoredTrajectory ob = agentAt(4, on_path, 4.0);
  ob.kind = TrajectoryKind::kDynamicObstacle;
  ob.traj = holdTrajectory(on_path, 4.0, 10.0);
  DelayHarness h;
  h.script.push_back({10.09, ob});
  long c_last = -1;
  EXPECT_EQ(h.run(plan.trajectory, &c_last), CommitDecision::kDelayCheckFailed);
}

// The acknowledged commit: peers 1 and 2 are members (they acknowledged an earlier candidate,
// seq 3); the candidate is seq 5.
void waitForPeers12(DelayHarness* h, double deadline) {
  h->acks.ack(1, 3);
  h->acks.ack(2, 3);
  h->cand_seq = 5;
  h->deadline = deadline;
}

TEST(DelayCheck, CommitWaitsForEveryAcknowledgement) {
  const PlanResult plan = makePlan();
  ASSERT_EQ(plan.status, PlanStatus::kSuccess);
  DelayHarness h;
  waitForPeers12(&h, 10.5);
  h.ack_script = {{10.02, 1}, {10.31, 2}};  // the second arrives long after delta_DC
  long c_last = -1;
  EXPECT_EQ(h.run(plan.trajectory, &c_last), CommitDecision::kCommit);
  EXPECT_GE(h.t, 10.31);
  EXPECT_LT(h.t, 10.32);  // committed as soon as the last one was in
}

TEST(DelayCheck, MissingAcknowledgementBlocksTheCommitUntilTheDeadline) {
  const PlanResult plan = makePlan();
  ASSERT_EQ(plan.status, PlanStatus::kSuccess);
  DelayHarness h;
  waitForPeers12(&h, 10.4);
  h.ack_script = {{10.02, 1}};  // peer 2 is cut off
  long c_last = -1;
  EXPECT_EQ(h.run(plan.trajectory, &c_last), CommitDecision::kAckMissing);
  EXPECT_GE(h.t, 10.4);
}

TEST(DelayCheck, ConflictArrivingWhileWaitingForAcknowledgementsBlocks) {
  // Arrivals are checked for the whole wait, not only for delta_DC.
  const PlanResult plan = makePlan();
  ASSERT_EQ(plan.status, PlanStatus::kSuccess);
  const Vec3 on_path = plan.trajectory.position(0.5 * (plan.trajectory.startTime() + plan.trajectory.endTime()));
  DelayHarness h;
  h.acks.ack(1, 3);
  h.cand_seq = 5;
  h.deadline = 10.5;
  h.ack_script = {{10.3, 1}};
  h.script.push_back({10.2, agentAt(1, on_path, 4.99, 7, false)});
  long c_last = -1;
  EXPECT_EQ(h.run(plan.trajectory, &c_last), CommitDecision::kDelayCheckFailed);
  EXPECT_LT(h.t, 10.21);
}

// Peer 1 acknowledges the candidate at once, naming its committed trajectory seq 7, which
// conflicts with the candidate and reaches this agent only after delta_DC (it was committed
// without this agent's acknowledgement, an emergency commit). The acknowledgement counts only
// once seq 7 is held, so the conflict is seen and the candidate abandoned; counting it at once
// would have committed the conflict.
TEST(DelayCheck, AcknowledgementCountsOnlyOnceTheCommitItNamesIsHeld) {
  const PlanResult plan = makePlan();
  ASSERT_EQ(plan.status, PlanStatus::kSuccess);
  const Vec3 on_path = plan.trajectory.position(0.5 * (plan.trajectory.startTime() + plan.trajectory.endTime()));
  for (bool require_held : {true, false}) {
    DelayHarness h;
    h.acks.ack(1, 3);
    h.cand_seq = 5;
    h.deadline = 10.5;
    h.require_held = require_held;
    h.ack_committed[1] = 7;
    h.ack_script = {{10.02, 1}};
    h.script.push_back({10.2, agentAt(1, on_path, 4.99, 7, true)});
    long c_last = -1;
    if (require_held) {
      EXPECT_EQ(h.run(plan.trajectory, &c_last), CommitDecision::kDelayCheckFailed);
      EXPECT_GE(h.t, 10.2);
    } else {
      EXPECT_EQ(h.run(plan.trajectory, &c_last), CommitDecision::kCommit);
      EXPECT_LT(h.t, 10.2);
    }
  }
  // An acknowledgement naming a commit that is already held counts at once.
  DelayHarness h;
  h.acks.ack(1, 3);
  h.cand_seq = 5;
  h.deadline = 10.5;
  h.ack_committed[1] = 7;
  h.store.insert(agentAt(1, Vec3(-20, 0, 1), 4.0, 7, true));
  h.ack_script = {{10.02, 1}};
  long c_last = -1;
  EXPECT_EQ(h.run(plan.trajectory, &c_last), CommitDecision::kCommit);
  EXPECT_LT(h.t, 10.11);
}

}  // namespace
}  // namespace mader
