// Deconfliction without DDS: a deterministic harness around the store, the check and the
// recheck (MADER paper section VI), and the joining of the committed and the new trajectory.
#include <gtest/gtest.h>

#include <algorithm>

#include <map>

#include "mader/commit_ack.hpp"
#include "mader/deconfliction.hpp"
#include "mader/planner.hpp"
#include "mader_agent/delay_check.hpp"
#include "deconfliction_fixtures.hpp"
#include "test_util.hpp"

namespace mader {
namespace {

using test::agentAt;
using test::makePlan;

struct Harness {
  TrajectoryStore store{0};
  SeparatorLP lp;
  std::function<void()> during_check = [] {};
  CommitDecision run(long c0, const PiecewisePolynomial& plan) {
    return agent::checkAndRecheck(
        c0, plan, Vec3::Constant(0.15), 0.1, &lp, [&] { return store.arrivals(); },
        [&](long c) {
          auto v = store.arrivedSince(c);
          during_check();  // trajectories that arrive while the check runs
          return v;
        });
  }
};

TEST(Deconfliction, ConflictArrivingDuringOptimizationFailsTheCheck) {
  const PlanResult plan = makePlan();
  ASSERT_EQ(plan.status, PlanStatus::kSuccess) << plan.message;
  Harness h;
  const long c0 = h.store.arrivals();
  // Committed by another agent while we optimized: it sits on our path.
  const Vec3 on_path = plan.trajectory.position(0.5 * (plan.trajectory.startTime() + plan.trajectory.endTime()));
  ASSERT_EQ(h.store.insert(agentAt(1, on_path, 5.0)), TrajectoryStore::Insert::kStored);
  EXPECT_EQ(h.run(c0, plan.trajectory), CommitDecision::kCheckFailed);
}

TEST(Deconfliction, ArrivalDuringTheCheckFailsTheRecheck) {
  const PlanResult plan = makePlan();
  ASSERT_EQ(plan.status, PlanStatus::kSuccess);
  Harness h;
  const long c0 = h.store.arrivals();
  // Far away, so the check itself would pass; but it arrives while the check runs.
  h.during_check = [&] { h.store.insert(agentAt(2, Vec3(50, 50, 1), 5.0)); };
  EXPECT_EQ(h.run(c0, plan.trajectory), CommitDecision::kRecheckFailed);
}

TEST(Deconfliction, NonConflictingArrivalCommits) {
  const PlanResult plan = makePlan();
  ASSERT_EQ(plan.status, PlanStatus::kSuccess);
  Harness h;
  const long c0 = h.store.arrivals();
  h.store.insert(agentAt(3, Vec3(0, 5, 1), 5.0));  // beside the path, 5 m away
  EXPECT_EQ(h.run(c0, plan.trajectory), CommitDecision::kCommit);
  // Something already in the snapshot is not re-checked (the planner had it as a constraint).
  const long c1 = h.store.arrivals();
  EXPECT_EQ(h.run(c1, plan.trajectory), CommitDecision::kCommit);
}

TEST(Deconfliction, CheckAgreesWithDenseSampling) {
  // The check may be conservative, but whenever it passes there is no overlap.
  auto rng = test::makeRng(9);
  const PlanResult plan = makePlan();
  ASSERT_EQ(plan.status, PlanStatus::kSuccess);
  SeparatorLP lp;
  int passed = 0, failed = 0;
  for (int i = 0; i < test::testCount(60); ++i) {
    const Vec3 p = Vec3(test::uniform(rng, -1, 5), test::uniform(rng, -1.5, 1.5), 1.0);
    const StoredTrajectory s = agentAt(7, p, 5.0);
    const bool ok = checkSeparated(plan.trajectory, Vec3::Constant(0.15), s, 0.1, &lp);
    double min_ratio = 1e300;
    for (double t = plan.trajectory.startTime(); t <= plan.trajectory.endTime(); t += 1e-3) {
      const Vec3 d = (plan.trajectory.position(t) - p).cwiseAbs() / 0.3;
      min_ratio = std::min(min_ratio, d.maxCoeff());
    }
    if (ok) {
      EXPECT_GE(min_ratio, 1.0) << "check passed but boxes overlap, p = " << p.transpose();
      ++passed;
    } else {
      ++failed;
    }
    if (min_ratio < 0.99) {
      EXPECT_FALSE(ok);
    }
  }
  EXPECT_GT(passed, 0);
  EXPECT_GT(failed, 0);
}

TEST(TrajectoryStore, KeepsNewestPerKeyAndNeverDropsSilentSenders) {
  TrajectoryStore store(0, 3);
  EXPECT_EQ(store.insert(agentAt(0, Vec3::Zero(), 0.0)), TrajectoryStore::Insert::kOwn);
  EXPECT_EQ(store.insert(agentAt(1, Vec3(1, 0, 0), 0.0, 5)), TrajectoryStore::Insert::kStored);
  EXPECT_EQ(store.insert(agentAt(1, Vec3(2, 0, 0), 0.0, 4)), TrajectoryStore::Insert::kStale);
  EXPECT_EQ(store.insert(agentAt(1, Vec3(2, 0, 0), 0.0, 5)), TrajectoryStore::Insert::kStale);
  // A candidate beside the committed one (robust mode), then a committed that supersedes it.
  EXPECT_EQ(store.insert(agentAt(1, Vec3(3, 0, 0), 0.0, 6, false)), TrajectoryStore::Insert::kStored);
  EXPECT_EQ(store.size(), 2u);
  EXPECT_EQ(store.insert(agentAt(1, Vec3(3, 0, 0), 0.0, 7, true)), TrajectoryStore::Insert::kStored);
  EXPECT_EQ(store.size(), 1u);
  // The candidate delayed in transit and arriving after its committed successor is stale.
  EXPECT_EQ(store.insert(agentAt(1, Vec3(3, 0, 0), 0.0, 6, false)), TrajectoryStore::Insert::kStale);
  EXPECT_EQ(store.size(), 1u);
  ASSERT_NE(store.find(TrajectoryKind::kAgent, 1, true), nullptr);
  EXPECT_EQ(store.find(TrajectoryKind::kAgent, 1, true)->seq, 7u);
  EXPECT_EQ(store.find(TrajectoryKind::kAgent, 1, false), nullptr);
  // A sender that went silent long ago stays: its trajectory holds its last point.
  const std::vector<OtherTrajectory> snap = store.snapshot();
  ASSERT_EQ(snap.size(), 1u);
  EXPECT_LT((snap[0].trajectory.position(1e6) - Vec3(3, 0, 0)).norm(), 1e-12);
  // Capacity: new senders beyond it are refused, not stored over others.
  store.insert(agentAt(2, Vec3::Zero(), 0.0));
  store.insert(agentAt(3, Vec3::Zero(), 0.0));
  EXPECT_EQ(store.insert(agentAt(4, Vec3::Zero(), 0.0)), TrajectoryStore::Insert::kFull);
  EXPECT_EQ(store.size(), 3u);
  // Obstacles and agents have separate id spaces.
  TrajectoryStore s2(5);
  StoredTrajectory ob = agentAt(5, Vec3::Zero(), 0.0);
  ob.kind = TrajectoryKind::kDynamicObstacle;
  EXPECT_EQ(s2.insert(ob), TrajectoryStore::Insert::kStored);
}

TEST(TrajectoryStore, KeepsACandidateWhoseCommitMayHaveBeenLost) {
  TrajectoryStore store(0);
  const auto K = TrajectoryKind::kAgent;
  auto positions = [&] {
    std::vector<double> xs;
    for (const OtherTrajectory& o : store.snapshot()) xs.push_back(o.trajectory.position(0.0).x());
    std::sort(xs.begin(), xs.end());
    return xs;
  };
  ASSERT_EQ(store.insert(agentAt(1, Vec3(1, 0, 0), 0.0, 3, true)), TrajectoryStore::Insert::kStored);
  ASSERT_EQ(store.insert(agentAt(1, Vec3(4, 0, 0), 0.0, 4, false)), TrajectoryStore::Insert::kStored);
  // The next seq: nothing was published in between, so candidate 4 was abandoned.
  ASSERT_EQ(store.insert(agentAt(1, Vec3(5, 0, 0), 0.0, 5, false)), TrajectoryStore::Insert::kStored);
  EXPECT_EQ(positions(), (std::vector<double>{1, 5}));
  // A gap: seq 6 went out between 5 and 7, and it may be the commit of 5 (its message lost
  // here). The vehicle may fly candidate 5's plan: it stays, beside the newest candidate.
  ASSERT_EQ(store.insert(agentAt(1, Vec3(7, 0, 0), 0.0, 7, false)), TrajectoryStore::Insert::kStored);
  EXPECT_EQ(positions(), (std::vector<double>{1, 5, 7}));
  EXPECT_EQ(store.find(K, 1, false)->seq, 7u);  // the newest, which is what is acknowledged
  // Copies of either are not new arrivals.
  const long a = store.arrivals();
  EXPECT_EQ(store.insert(agentAt(1, Vec3(5, 0, 0), 0.0, 5, false)), TrajectoryStore::Insert::kStale);
  EXPECT_EQ(store.insert(agentAt(1, Vec3(7, 0, 0), 0.0, 7, false)), TrajectoryStore::Insert::kStale);
  EXPECT_EQ(store.arrivals(), a);
  // Another gap keeps 7 as well.
  ASSERT_EQ(store.insert(agentAt(1, Vec3(9, 0, 0), 0.0, 9, false)), TrajectoryStore::Insert::kStored);
  EXPECT_EQ(positions(), (std::vector<double>{1, 5, 7, 9}));
  // The lost commit 6 arrives late (a republished copy): 5 was committed, and is dropped as a
  // candidate; 7 and 9 may still be, and stay.
  ASSERT_EQ(store.insert(agentAt(1, Vec3(6, 0, 0), 0.0, 6, true)), TrajectoryStore::Insert::kStored);
  EXPECT_EQ(positions(), (std::vector<double>{6, 7, 9}));
  // A commit beyond them all drops every candidate up to it.
  ASSERT_EQ(store.insert(agentAt(1, Vec3(10, 0, 0), 0.0, 10, true)), TrajectoryStore::Insert::kStored);
  EXPECT_EQ(positions(), (std::vector<double>{10}));
  EXPECT_EQ(store.find(K, 1, false), nullptr);
  // Other senders are untouched by all of it.
  TrajectoryStore two(0);
  two.insert(agentAt(1, Vec3(1, 0, 0), 0.0, 4, false));
  two.insert(agentAt(2, Vec3(2, 0, 0), 0.0, 4, false));
  two.insert(agentAt(1, Vec3(3, 0, 0), 0.0, 9, false));
  two.insert(agentAt(1, Vec3(4, 0, 0), 0.0, 10, true));
  EXPECT_EQ(two.size(), 2u);
  EXPECT_NE(two.find(K, 2, false), nullptr);
}

// ofKind gives exactly the stored trajectories of that kind: relays and kept older candidates
// among the agents', none of the obstacles'.
TEST(TrajectoryStore, OfKindGivesEveryStoredTrajectoryOfThatKind) {
  TrajectoryStore store(0);
  auto obstacle = [](int id, double x) {
    StoredTrajectory s = agentAt(id, Vec3(x, 0, 0), 0.0);
    s.kind = TrajectoryKind::kDynamicObstacle;
    return s;
  };
  ASSERT_EQ(store.insert(obstacle(1, 10)), TrajectoryStore::Insert::kStored);
  ASSERT_EQ(store.insert(agentAt(3, Vec3(1, 0, 0), 0.0, 2, true)), TrajectoryStore::Insert::kStored);
  ASSERT_EQ(store.insert(agentAt(3, Vec3(2, 0, 0), 0.0, 3, false)), TrajectoryStore::Insert::kStored);
  // A candidate after a seq gap: the older one is kept beside it.
  ASSERT_EQ(store.insert(agentAt(3, Vec3(3, 0, 0), 0.0, 7, false)), TrajectoryStore::Insert::kStored);
  ASSERT_EQ(store.insertRelayed(agentAt(5, Vec3(4, 0, 0), 0.0, 4)), TrajectoryStore::Insert::kStored);
  ASSERT_EQ(store.insert(obstacle(2, 20)), TrajectoryStore::Insert::kStored);
  ASSERT_EQ(store.insert(agentAt(1, Vec3(5, 0, 0), 0.0, 1, true)), TrajectoryStore::Insert::kStored);
  auto xs = [](const std::vector<StoredTrajectory>& v) {
    std::vector<double> out;
    for (const StoredTrajectory& s : v) out.push_back(s.traj.position(0.0).x());
    std::sort(out.begin(), out.end());
    return out;
  };
  for (auto kind : {TrajectoryKind::kAgent, TrajectoryKind::kDynamicObstacle}) {
    std::vector<StoredTrajectory> expected;
    for (StoredTrajectory& s : store.arrivedSince(0))
      if (s.kind == kind) expected.push_back(std::move(s));
    EXPECT_EQ(xs(store.ofKind(kind)), xs(expected));
  }
  EXPECT_EQ(xs(store.ofKind(TrajectoryKind::kAgent)), (std::vector<double>{1, 2, 3, 4, 5}));
  EXPECT_EQ(xs(store.ofKind(TrajectoryKind::kDynamicObstacle)), (std::vector<double>{10, 20}));
}

// Relays (another agent's trajectory as a third one holds it, for an agent that restarts):
// kept beside the sender's own messages, never hiding them, and dropped by the sender's own
// commit of that seq or a later one.
TEST(TrajectoryStore, RelaysAddConstraintsAndNeverHideTheSendersOwn) {
  const auto K = TrajectoryKind::kAgent;
  auto positions = [](const TrajectoryStore& st) {
    std::vector<double> xs;
    for (const OtherTrajectory& o : st.snapshot()) xs.push_back(o.trajectory.position(0.0).x());
    std::sort(xs.begin(), xs.end());
    return xs;
  };
  TrajectoryStore store(0);
  EXPECT_EQ(store.insertRelayed(agentAt(0, Vec3(9, 0, 0), 0.0, 3)), TrajectoryStore::Insert::kOwn);
  ASSERT_EQ(store.insertRelayed(agentAt(1, Vec3(1, 0, 0), 0.0, 3)), TrajectoryStore::Insert::kStored);
  EXPECT_EQ(positions(store), (std::vector<double>{1}));
  EXPECT_EQ(store.find(K, 1, true), nullptr);  // not the sender's own: no peer to wait for
  // An older or equal relay is stale; a newer one replaces it.
  EXPECT_EQ(store.insertRelayed(agentAt(1, Vec3(2, 0, 0), 0.0, 3)), TrajectoryStore::Insert::kStale);
  ASSERT_EQ(store.insertRelayed(agentAt(1, Vec3(2, 0, 0), 0.0, 4)), TrajectoryStore::Insert::kStored);
  EXPECT_EQ(positions(store), (std::vector<double>{2}));
  // The sender's own candidate stands beside the relayed commit (the vehicle flies the commit
  // until the candidate is committed); its own commit of a later seq drops the relay.
  ASSERT_EQ(store.insert(agentAt(1, Vec3(5, 0, 0), 0.0, 5, false)), TrajectoryStore::Insert::kStored);
  EXPECT_EQ(positions(store), (std::vector<double>{2, 5}));
  ASSERT_EQ(store.insert(agentAt(1, Vec3(6, 0, 0), 0.0, 6, true)), TrajectoryStore::Insert::kStored);
  EXPECT_EQ(positions(store), (std::vector<double>{6}));
  // A relay no newer than what the sender itself sent adds nothing.
  EXPECT_EQ(store.insertRelayed(agentAt(1, Vec3(2, 0, 0), 0.0, 6)), TrajectoryStore::Insert::kStale);
  EXPECT_EQ(store.insertRelayed(agentAt(1, Vec3(2, 0, 0), 0.0, 5, false)), TrajectoryStore::Insert::kStale);
  // A forged relay with a huge seq: a constraint more, and the sender's own next commits are
  // still stored and planned around.
  ASSERT_EQ(store.insertRelayed(agentAt(1, Vec3(8, 0, 0), 0.0, uint64_t{1} << 62)),
            TrajectoryStore::Insert::kStored);
  ASSERT_EQ(store.insert(agentAt(1, Vec3(7, 0, 0), 0.0, 7, true)), TrajectoryStore::Insert::kStored);
  EXPECT_EQ(positions(store), (std::vector<double>{7, 8}));
  EXPECT_EQ(store.find(K, 1, true)->seq, 7u);
  // A relayed candidate goes with the sender's next commit, as the sender's own candidates do.
  TrajectoryStore two(0);
  ASSERT_EQ(two.insertRelayed(agentAt(2, Vec3(3, 0, 0), 0.0, 4, false)), TrajectoryStore::Insert::kStored);
  ASSERT_EQ(two.insert(agentAt(2, Vec3(4, 0, 0), 0.0, 5, true)), TrajectoryStore::Insert::kStored);
  EXPECT_EQ(positions(two), (std::vector<double>{4}));
  // Obstacles are not relayed.
  StoredTrajectory ob = agentAt(3, Vec3::Zero(), 0.0);
  ob.kind = TrajectoryKind::kDynamicObstacle;
  EXPECT_EQ(two.insertRelayed(ob), TrajectoryStore::Insert::kOwn);
}

TEST(JoinAt, ReproducesTheOldTrajectoryThenThePlanExactly) {
  const PlanResult first = makePlan();
  ASSERT_EQ(first.status, PlanStatus::kSuccess);
  const PiecewisePolynomial& current = first.trajectory;
  // A new plan starting mid-interval of the current one, from its exact state there.
  const double t_a = current.times[1] + 0.37 * (current.times[2] - current.times[1]);
  PlannerOptions o;
  Planner planner(o);
  PlanRequest r;
  r.t_in = t_a;
  r.p = current.position(t_a);
  r.v = current.velocity(t_a);
  r.a = current.acceleration(t_a);
  r.terminal_goal = Vec3(6, 2, 1);
  r.search_budget_s = 0.5;
  r.optimizer_budget_s = 0.5;
  const PlanResult next = planner.plan(r);
  ASSERT_EQ(next.status, PlanStatus::kSuccess) << next.message;
  const double t_pub = current.times[0] + 0.61 * (current.times[1] - current.times[0]);
  const PiecewisePolynomial joined = joinAt(current, t_pub, next.trajectory);
  ASSERT_EQ(joined.validate(), "");
  EXPECT_DOUBLE_EQ(joined.startTime(), t_pub);
  EXPECT_DOUBLE_EQ(joined.endTime(), next.trajectory.endTime());
  for (double t = t_pub; t <= joined.endTime(); t += 1e-3) {
    const PiecewisePolynomial& ref = t < t_a ? current : next.trajectory;
    EXPECT_LT((joined.position(t) - ref.position(t)).norm(), 1e-9) << t;
    EXPECT_LT((joined.velocity(t) - ref.velocity(t)).norm(), 1e-8) << t;
  }
  // Continuous at the junction.
  EXPECT_LT((current.position(t_a) - next.trajectory.position(t_a)).norm(), 1e-12);
}

TEST(AckTracker, KeepsTheLowestCommittedSeqOfACandidatesAcknowledgements) {
  AckTracker a;
  const auto all = [](int) { return true; };
  uint64_t held = 6;  // the store holds peer 4's commit seq 6
  const AckTracker::Holds holds = [&](int, uint64_t cs) { return cs <= held; };
  a.ack(4, 5, 6);
  a.ack(4, 5, 9);  // a copy acknowledged again after peer 4 committed seq 9
  EXPECT_TRUE(a.complete(5, all, holds));
  a.ack(4, 8, 9);  // a newer candidate: its own evidence
  EXPECT_FALSE(a.complete(8, all, holds));
  EXPECT_EQ(a.missing(8, all, holds), std::vector<int>{4});
  EXPECT_TRUE(a.complete(8, all));  // without the requirement
  held = 9;
  EXPECT_TRUE(a.complete(8, all, holds));
}

// clearOfObstacles may be conservative, but whenever it says clear, dense sampling finds no
// overlap; and a sampled overlap is never called clear. Obstacles fly straight lines past a
// plan and the rest at its end.
TEST(ClearOfObstacles, AgreesWithDenseSampling) {
  auto rng = test::makeRng(31);
  const PlanResult plan = makePlan();
  ASSERT_EQ(plan.status, PlanStatus::kSuccess);
  const PiecewisePolynomial& traj = plan.trajectory;
  const double t0 = traj.startTime(), t1 = traj.endTime() + 1.5;
  SeparatorLP lp;
  int clear = 0, not_clear = 0;
  for (int i = 0; i < test::testCount(60); ++i) {
    StoredTrajectory ob;
    ob.id = 3;
    ob.kind = TrajectoryKind::kDynamicObstacle;
    ob.half_extent = Vec3::Constant(0.4);
    const Vec3 p0(test::uniform(rng, -2, 8), test::uniform(rng, -4, 4), 1.0);
    const Vec3 v(test::uniform(rng, -2, 2), test::uniform(rng, -2, 2), 0.0);
    ob.traj.times = {t0 - 1.0, t1 + 1.0};
    Mat34 c = Mat34::Zero();
    c.col(2) = v * (t1 - t0 + 2.0);  // linear in u over the span
    c.col(3) = p0 - v;                // at t0 - 1
    ob.traj.coeffs = {c};
    std::vector<StoredTrajectory> others = {agentAt(8, Vec3(50, 50, 1), 0.0), ob};
    const bool ok = clearOfObstacles(traj, Vec3::Constant(0.15), others, t0, t1, 0.1, &lp);
    double min_ratio = 1e300;
    for (double t = t0; t <= t1; t += 1e-3) {
      const Vec3 d = (traj.position(t) - ob.traj.position(t)).cwiseAbs().array() / 0.55;
      min_ratio = std::min(min_ratio, d.maxCoeff());
    }
    if (ok) {
      EXPECT_GE(min_ratio, 1.0) << "clear, but the boxes overlap; obstacle from " << p0.transpose();
      ++clear;
    } else {
      ++not_clear;
    }
    if (min_ratio < 0.99) {
      EXPECT_FALSE(ok);
    }
  }
  EXPECT_GT(clear, 0);
  EXPECT_GT(not_clear, 0);
  // Agents are not obstacles: an agent sitting on the plan leaves it clear of obstacles.
  EXPECT_TRUE(clearOfObstacles(traj, Vec3::Constant(0.15), {agentAt(8, traj.position(t0 + 0.2), 0.0)},
                               t0, t1, 0.1, &lp));
}

TEST(AckTracker, MembersAreThePeersThatAcknowledgedAndOnlyLiveOnesAreWaitedFor) {
  AckTracker a;
  const auto all = [](int) { return true; };
  EXPECT_TRUE(a.complete(1, all));  // no members: nothing to wait for
  a.ack(4, 2);
  a.ack(7, 3);
  a.ack(7, 1);  // an older acknowledgement does not undo a newer one
  EXPECT_EQ(a.members(), 2u);
  EXPECT_TRUE(a.complete(2, all));
  EXPECT_FALSE(a.complete(3, all));
  EXPECT_EQ(a.missing(3, all), std::vector<int>{4});
  EXPECT_TRUE(a.complete(3, [](int p) { return p != 4; }));  // 4's lease has expired
  EXPECT_EQ(a.missing(4, all), (std::vector<int>{4, 7}));
  a.ack(9, 0);  // known to run the protocol (it acknowledged to someone else), nothing to us
  EXPECT_EQ(a.members(), 3u);
  EXPECT_FALSE(a.complete(1, [](int p) { return p == 9; }));
}

TEST(CommitHorizon, FollowsTheLongestRecentWaitAndBacksOffOnMisses) {
  CommitHorizon h(0.1, 3, 1.25, 2.0);
  EXPECT_DOUBLE_EQ(h.value(), 0.1);
  h.committed(0.02);
  EXPECT_DOUBLE_EQ(h.value(), 0.1);  // never below delta_DC
  h.committed(0.4);
  EXPECT_DOUBLE_EQ(h.value(), 0.5);
  h.missed();
  EXPECT_DOUBLE_EQ(h.value(), 1.0);
  h.missed();
  h.missed();
  EXPECT_DOUBLE_EQ(h.value(), 2.0);  // capped
  h.committed(0.01);                 // the backoff ends with a commit
  EXPECT_DOUBLE_EQ(h.value(), 0.5);
  h.committed(0.01);
  h.committed(0.01);  // 0.4 has left the window of 3
  EXPECT_DOUBLE_EQ(h.value(), 0.1);
}

// After its plan ends the agent rests at the end point: another agent that passes there later
// conflicts with it, one that passed there before does not. Judged against dense sampling of
// the two boxes.
TEST(Deconfliction, RestAtTheEndOfThePlanIsCheckedAgainstTheRestOfAnotherAgent) {
  const PlanResult plan = makePlan();
  ASSERT_EQ(plan.status, PlanStatus::kSuccess) << plan.message;
  const PiecewisePolynomial& tr = plan.trajectory;
  const double tf = tr.endTime();
  const Vec3 end = tr.position(tf);
  SeparatorLP lp;
  // Crosses the end point from the side at t_cross, at 1 m/s.
  auto crossing = [&](double t_cross) {
    StoredTrajectory s = agentAt(1, end, 0.0);
    PiecewisePolynomial line;
    line.times = {t_cross - 3.0, t_cross + 3.0};
    Mat34 c = Mat34::Zero();
    c.col(2) = Vec3(0, 6.0, 0);                // 1 m/s along y (u = (t - t0) / 6)
    c.col(3) = end - Vec3(0, 3.0, 0);          // at the end point at t_cross
    line.coeffs = {c};
    s.traj = line;
    s.stamp = line.times[0];
    return s;
  };
  auto overlapsEver = [&](const StoredTrajectory& o) {  // dense sampling, the rest included
    const double t1 = std::max(tf, o.traj.endTime()) + 1.0;
    for (double t = tr.startTime(); t <= t1; t += 1e-3) {
      const Vec3 p = t <= tf ? tr.position(t) : end;
      const Vec3 q = o.traj.position(std::clamp(t, o.traj.startTime(), o.traj.endTime()));
      if (((p - q).cwiseAbs().array() < 0.3).all()) return true;
    }
    return false;
  };
  const StoredTrajectory later = crossing(tf + 1.0);
  ASSERT_TRUE(overlapsEver(later));
  EXPECT_FALSE(checkSeparated(tr, Vec3::Constant(0.15), later, 0.1, &lp));
  // Passing there well before the plan gets near (it is at the start then) and gone after.
  const StoredTrajectory earlier = crossing(tr.startTime() - 4.0);
  ASSERT_FALSE(overlapsEver(earlier));
  EXPECT_TRUE(checkSeparated(tr, Vec3::Constant(0.15), earlier, 0.1, &lp));
}

TEST(ConflictBackoff, GrowsWithConsecutiveConflictsUpToEightHorizons) {
  EXPECT_EQ(conflictBackoff(0, 0.5, 0.7), 0.0);  // no conflict: no wait
  EXPECT_DOUBLE_EQ(conflictBackoff(1, 0.5, 0.5), 0.25);
  EXPECT_DOUBLE_EQ(conflictBackoff(2, 0.5, 0.5), 0.5);
  EXPECT_DOUBLE_EQ(conflictBackoff(3, 0.5, 0.5), 1.0);
  EXPECT_DOUBLE_EQ(conflictBackoff(4, 0.5, 0.5), 2.0);
  EXPECT_DOUBLE_EQ(conflictBackoff(40, 0.5, 0.5), 2.0);  // capped at 8 horizons
  EXPECT_DOUBLE_EQ(conflictBackoff(40, 0.5, 0.999), 0.5 * 8 * 0.999);
  EXPECT_EQ(conflictBackoff(2, std::nan(""), 0.5), 0.0);
  EXPECT_EQ(conflictBackoff(2, 0.5, -1.0), 0.0);
}

}  // namespace
}  // namespace mader
