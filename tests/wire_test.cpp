// Wire round trip and validation of received samples (broker-free/wire.hpp): what is published
// and decoded equals what the sender flies, and malformed samples are rejected and counted.
#include <gtest/gtest.h>

#include <limits>

#include "mader/deconfliction.hpp"
#include "mader/planner.hpp"
#include "mader_dds/wire.hpp"
#include "plan_util.hpp"
#include "test_util.hpp"

namespace mader {
namespace {

PiecewisePolynomial flownTrajectory() {
  // A plan, then a second plan starting mid-interval of the first, joined as the agent does.
  Planner planner{PlannerOptions()};
  PlanRequest r = test::restRequest(12.0, Vec3(1, 2, 1), Vec3(8, 2, 1.5), 0.5);
  const PlanResult a = planner.plan(r);
  EXPECT_EQ(a.status, PlanStatus::kSuccess);
  const double t_a = a.trajectory.times[2] + 0.41 * (a.trajectory.times[3] - a.trajectory.times[2]);
  r.t_in = t_a;
  r.p = a.trajectory.position(t_a);
  r.v = a.trajectory.velocity(t_a);
  r.a = a.trajectory.acceleration(t_a);
  r.terminal_goal = Vec3(2, 8, 1);
  const PlanResult b = planner.plan(r);
  EXPECT_EQ(b.status, PlanStatus::kSuccess);
  return joinAt(a.trajectory, a.trajectory.times[1] + 0.2, b.trajectory);
}

TEST(Wire, RoundTripEqualsWhatIsFlown) {
  const PiecewisePolynomial flown = flownTrajectory();
  TrajectorySample m;
  m.id = 42;
  m.kind = TrajectoryKind::kAgent;
  m.committed = true;
  m.seq = 77;
  m.stamp = flown.startTime();
  m.half_extent = Vec3(0.15, 0.2, 0.25);
  m.traj = flown;
  dds::TrajectoryEncoder enc;
  const mader_msgs_Trajectory& w = enc.encode(m);
  TrajectorySample back;
  ASSERT_EQ(dds::decode(w, &back), Reject::kNone);
  EXPECT_EQ(back.id, 42);
  EXPECT_EQ(back.seq, 77u);
  EXPECT_TRUE(back.committed);
  EXPECT_EQ(back.half_extent, m.half_extent);
  for (double t = flown.startTime() - 0.5; t <= flown.endTime() + 0.5; t += 1e-3) {
    EXPECT_LT((back.traj.position(t) - flown.position(t)).norm(), 1e-9) << t;
  }
}

TEST(Wire, MalformedSamplesAreRejectedAndCounted) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  TrajectorySample good;
  good.id = 1;
  good.traj = holdTrajectory(Vec3(1, 2, 3), 0.0, 2.0);
  good.half_extent = Vec3::Constant(0.1);
  RejectCounters counters;
  struct Case {
    const char* name;
    std::function<void(mader_msgs_Trajectory*, std::vector<double>*, std::vector<double>*)> edit;
    Reject expect;
  };
  const std::vector<Case> cases = {
      {"nan time", [&](auto*, auto* t, auto*) { (*t)[1] = nan; }, Reject::kNonFinite},
      {"inf coeff", [&](auto*, auto*, auto* c) { (*c)[3] = INFINITY; }, Reject::kNonFinite},
      {"nan stamp", [&](auto* w, auto*, auto*) { w->stamp = nan; }, Reject::kNonFinite},
      {"non-increasing", [&](auto*, auto* t, auto*) { (*t)[1] = (*t)[0]; }, Reject::kBadTimes},
      {"decreasing", [&](auto*, auto* t, auto*) { (*t)[1] = (*t)[0] - 1; }, Reject::kBadTimes},
      {"wrong coeff count", [&](auto*, auto*, auto* c) { c->pop_back(); }, Reject::kBadSizes},
      {"one breakpoint", [&](auto*, auto* t, auto* c) { t->pop_back(); c->clear(); }, Reject::kBadSizes},
      {"bad kind", [&](auto* w, auto*, auto*) { w->kind = 9; }, Reject::kBadKind},
      {"seq near 2^64", [&](auto* w, auto*, auto*) { w->seq = ~uint64_t{0}; }, Reject::kTooLarge},
      {"seq just above 2^63", [&](auto* w, auto*, auto*) { w->seq = kMaxSeq + 1; }, Reject::kTooLarge},
      {"negative id", [&](auto* w, auto*, auto*) { w->id = -3; }, Reject::kBadId},
      {"negative half extent", [&](auto* w, auto*, auto*) { w->half_extent[1] = -0.1; }, Reject::kBadHalfExtent},
      {"huge half extent", [&](auto* w, auto*, auto*) { w->half_extent[1] = 1e9; }, Reject::kBadHalfExtent},
      {"far future", [&](auto*, auto* t, auto*) { (*t)[1] = 1e12; }, Reject::kTooLarge},
      {"absurd coefficient", [&](auto*, auto*, auto* c) { (*c)[0] = 1e30; }, Reject::kTooLarge},
  };
  for (const Case& k : cases) {
    dds::TrajectoryEncoder enc;
    mader_msgs_Trajectory w = enc.encode(good);
    std::vector<double> times(w.times._buffer, w.times._buffer + w.times._length);
    std::vector<double> coeffs(w.coeffs._buffer, w.coeffs._buffer + w.coeffs._length);
    k.edit(&w, &times, &coeffs);
    w.times._buffer = times.data();
    w.times._length = static_cast<uint32_t>(times.size());
    w.coeffs._buffer = coeffs.data();
    w.coeffs._length = static_cast<uint32_t>(coeffs.size());
    TrajectorySample out;
    const Reject r = dds::decode(w, &out);
    EXPECT_EQ(r, k.expect) << k.name << " gave " << toString(r);
    counters.add(r);
  }
  // A huge sequence is refused from its length alone (nothing past the buffer is read).
  {
    dds::TrajectoryEncoder enc;
    mader_msgs_Trajectory w = enc.encode(good);
    w.times._length = 5000000;
    w.coeffs._length = 12u * (5000000 - 1);
    TrajectorySample out;
    EXPECT_EQ(dds::decode(w, &out), Reject::kTooLarge);
    counters.add(Reject::kTooLarge);
  }
  EXPECT_EQ(counters.total(), cases.size() + 1);
  EXPECT_NE(counters.summary().find("non_finite=3"), std::string::npos) << counters.summary();
  // The good one passes.
  dds::TrajectoryEncoder enc;
  TrajectorySample out;
  EXPECT_EQ(dds::decode(enc.encode(good), &out), Reject::kNone);
}

TEST(Wire, StateAndStatsRejectNonFinite) {
  StateSample s;
  s.id = 3;
  s.p = Vec3(1, 2, 3);
  mader_msgs_AgentState w = dds::encode(s);
  StateSample back;
  EXPECT_EQ(dds::decode(w, &back), Reject::kNone);
  EXPECT_EQ(back.p, s.p);
  w.v[2] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(dds::decode(w, &back), Reject::kNonFinite);
  dds::StatsMsg st;
  st.id = 1;
  mader_msgs_PlannerStats ws = dds::encode(st);
  ws.total_ms = INFINITY;
  dds::StatsMsg sb;
  EXPECT_EQ(dds::decode(ws, &sb), Reject::kNonFinite);
}

TEST(Wire, StatsCarryTheCpuTimeOfTheIteration) {
  dds::StatsMsg st;
  st.id = 2;
  st.total_ms = 40.0;
  st.cpu_ms = 12.5;
  mader_msgs_PlannerStats w = dds::encode(st);
  dds::StatsMsg back;
  ASSERT_EQ(dds::decode(w, &back), Reject::kNone);
  EXPECT_EQ(back.cpu_ms, 12.5);
  EXPECT_EQ(back.total_ms, 40.0);
  w.cpu_ms = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(dds::decode(w, &back), Reject::kNonFinite);
}

TEST(Wire, StatsCarryTheFaultCountersAndRejectUnknownOutcomes) {
  dds::StatsMsg st;
  st.id = 4;
  st.outcome = mader_msgs_OUTCOME_DELAY_CHECK_FAILED;
  st.late = 3;
  st.fault_handed = 10;
  st.fault_dropped = 2;
  st.fault_delayed = 8;
  st.fault_duplicated = 1;
  st.mode = 1;
  mader_msgs_PlannerStats w = dds::encode(st);
  dds::StatsMsg back;
  ASSERT_EQ(dds::decode(w, &back), Reject::kNone);
  EXPECT_EQ(back.late, 3u);
  EXPECT_EQ(back.fault_dropped, 2u);
  EXPECT_EQ(back.fault_delayed, 8u);
  EXPECT_EQ(back.fault_duplicated, 1u);
  EXPECT_EQ(back.mode, 1);
  EXPECT_STREQ(dds::outcomeName(back.outcome), "delay_check_failed");
  w.outcome = mader_msgs_OUTCOME_ACK_MISSING;
  ASSERT_EQ(dds::decode(w, &back), Reject::kNone);
  EXPECT_STREQ(dds::outcomeName(back.outcome), "ack_missing");
  w.outcome = mader_msgs_OUTCOME_EMERGENCY_COMMIT;
  ASSERT_EQ(dds::decode(w, &back), Reject::kNone);
  EXPECT_STREQ(dds::outcomeName(back.outcome), "emergency_commit");
  w.outcome = mader_msgs_OUTCOME_ESCAPE_REJECTED;
  ASSERT_EQ(dds::decode(w, &back), Reject::kNone);
  EXPECT_STREQ(dds::outcomeName(back.outcome), "escape_rejected");
  w.outcome = mader_msgs_OUTCOME_ESCAPE_REJECTED + 1;
  EXPECT_EQ(dds::decode(w, &back), Reject::kBadKind);
  w.outcome = 0;
  w.mode = 2;
  EXPECT_EQ(dds::decode(w, &back), Reject::kBadKind);
}

TEST(Wire, TimingChecksStampLeadAndStartSkewButNotAge) {
  TrajectorySample m;
  m.kind = TrajectoryKind::kAgent;
  m.traj = holdTrajectory(Vec3(1, 2, 3), 10.0, 2.0);
  m.stamp = 10.0;
  EXPECT_EQ(checkTiming(m, 10.0), Reject::kNone);
  // Published long ago (a parked or crashed agent in the durable history): fine.
  EXPECT_EQ(checkTiming(m, 1e6), Reject::kNone);
  // From the future beyond what clock offsets explain.
  EXPECT_EQ(checkTiming(m, 10.0 - kMaxStampLead - 0.01), Reject::kOutOfTime);
  EXPECT_EQ(checkTiming(m, 10.0 - kMaxStampLead + 0.01), Reject::kNone);
  // An agent's trajectory starts at its stamp.
  m.stamp = 10.0 + kMaxStartSkew + 0.01;
  EXPECT_EQ(checkTiming(m, 12.0), Reject::kOutOfTime);
  // Obstacle predictions may start elsewhere (the horizon is the obstacle process's choice).
  m.kind = TrajectoryKind::kDynamicObstacle;
  EXPECT_EQ(checkTiming(m, 12.0), Reject::kNone);
  m.stamp = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(checkTiming(m, 12.0), Reject::kOutOfTime);
}

TEST(Wire, SenderBindingRejectsASecondLiveWriterAndPassesTheIdOnWhenTheOwnerDies) {
  SenderBinding b;
  bool owner_alive = true;
  auto alive = [&](uint64_t h) { return h == 100 ? owner_alive : true; };
  EXPECT_TRUE(b.accept(TrajectoryKind::kAgent, 3, 100, alive));   // first use binds
  EXPECT_TRUE(b.accept(TrajectoryKind::kAgent, 3, 100, alive));
  EXPECT_FALSE(b.accept(TrajectoryKind::kAgent, 3, 200, alive));  // forged while the owner lives
  EXPECT_EQ(b.forged(), 1u);
  // Same id, other kind: a separate id space.
  EXPECT_TRUE(b.accept(TrajectoryKind::kDynamicObstacle, 3, 200, alive));
  owner_alive = false;  // crashed: the restarted agent's new writer takes over
  EXPECT_TRUE(b.accept(TrajectoryKind::kAgent, 3, 300, alive));
  EXPECT_EQ(b.rebound(), 1u);
  EXPECT_FALSE(b.accept(TrajectoryKind::kAgent, 3, 100, alive));  // the dead writer again
  EXPECT_FALSE(b.accept(TrajectoryKind::kAgent, 3, 200, alive));  // 300 is alive now
  EXPECT_EQ(b.owner(TrajectoryKind::kAgent, 3), 300u);
  EXPECT_EQ(b.owner(TrajectoryKind::kDynamicObstacle, 3), 200u);
  EXPECT_EQ(b.owner(TrajectoryKind::kAgent, 4), 0u);
}

TEST(Wire, OriginIsThePartitionNamedAfterTheIdentity) {
  EXPECT_EQ(dds::originPartition(TrajectoryKind::kAgent, 7), "agent7");
  EXPECT_EQ(dds::originPartition(TrajectoryKind::kAgent, 0), "agent0");
  EXPECT_EQ(dds::originPartition(TrajectoryKind::kDynamicObstacle, 7), "obstacles");
  EXPECT_EQ(dds::checkOrigin(std::string("agent7"), TrajectoryKind::kAgent, 7), Reject::kNone);
  // Another agent's partition, a prefix or extension of the right one, the obstacle process,
  // the default partition, an unknown writer: forged.
  for (const char* p : {"agent70", "agent", "agent07", "Agent7", "hostile", "obstacles", "", "*", "agent*"})
    EXPECT_EQ(dds::checkOrigin(std::string(p), TrajectoryKind::kAgent, 7), Reject::kForged) << p;
  EXPECT_EQ(dds::checkOrigin(std::nullopt, TrajectoryKind::kAgent, 7), Reject::kForged);
  EXPECT_EQ(dds::checkOrigin(std::string("obstacles"), TrajectoryKind::kDynamicObstacle, 3), Reject::kNone);
  EXPECT_EQ(dds::checkOrigin(std::string("agent3"), TrajectoryKind::kDynamicObstacle, 3), Reject::kForged);
}

TEST(Wire, AgentOfPartitionReadsOnlyTheFormAgentIdentityWrites) {
  EXPECT_EQ(dds::agentIdentity(7), "agent7");
  EXPECT_EQ(dds::agentOfPartition(std::string("agent7")), 7);
  EXPECT_EQ(dds::agentOfPartition(std::string("agent0")), 0);
  EXPECT_EQ(dds::agentOfPartition(std::string("agent999999")), 999999);
  for (const char* p : {"agent", "agent07", "agent-1", "agent1000000", "agent7x", "agent 7", "Agent7",
                        "xagent7", "obstacles", "", "*", "agent*", "agent99999999999999"})
    EXPECT_EQ(dds::agentOfPartition(std::string(p)), -1) << p;
  EXPECT_EQ(dds::agentOfPartition(std::nullopt), -1);
  EXPECT_EQ(dds::checkFrom(std::string("goal"), dds::kGoalIdentity), Reject::kNone);
  EXPECT_EQ(dds::checkFrom(std::string("goals"), dds::kGoalIdentity), Reject::kForged);
  EXPECT_EQ(dds::checkFrom(std::nullopt, dds::kGoalIdentity), Reject::kForged);
}

TEST(Wire, AcknowledgementsRoundTripAndBadOnesAreRejected) {
  AckSample m;
  m.from = 2;
  m.to = 7;
  m.seq = 41;
  m.committed_seq = 39;
  mader_msgs_Ack w = dds::encode(m);
  AckSample back;
  ASSERT_EQ(dds::decode(w, &back), Reject::kNone);
  EXPECT_EQ(back.from, 2);
  EXPECT_EQ(back.to, 7);
  EXPECT_EQ(back.seq, 41u);
  EXPECT_EQ(back.committed_seq, 39u);
  for (auto bad : {std::array<long long, 3>{-1, 7, 41}, {2, kMaxId, 41}, {7, 7, 41}, {2, 7, 0}}) {
    mader_msgs_Ack b{};
    b.from = static_cast<int32_t>(bad[0]);
    b.to = static_cast<int32_t>(bad[1]);
    b.seq = static_cast<uint64_t>(bad[2]);
    EXPECT_EQ(dds::decode(b, &back), Reject::kBadId) << bad[0] << " " << bad[1] << " " << bad[2];
  }
  // Sequence numbers no sender reaches.
  mader_msgs_Ack big = dds::encode(m);
  big.seq = kMaxSeq + 1;
  EXPECT_EQ(dds::decode(big, &back), Reject::kTooLarge);
  big = dds::encode(m);
  big.committed_seq = ~uint64_t{0};
  EXPECT_EQ(dds::decode(big, &back), Reject::kTooLarge);
  big = dds::encode(m);
  big.seq = kMaxSeq;
  EXPECT_EQ(dds::decode(big, &back), Reject::kNone);
}

}  // namespace
}  // namespace mader
