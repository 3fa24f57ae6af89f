// Wire round trip and validation of received samples (broker-free/wire.hpp): what is published
// and decoded equals what the sender flies, and malformed samples are rejected and counted.
#include <gtest/gtest.h>

#include <limits>

#include "mader/deconfliction.hpp"
#include "mader/planner.hpp"
#include "mader_dds/wire.hpp"
#include "test_util.hpp"

namespace mader {
namespace {

PiecewisePolynomial flownTrajectory() {
  // A plan, then a second plan starting mid-interval of the first, joined as the agent does.
  Planner planner{PlannerOptions()};
  PlanRequest r;
  r.t_in = 12.0;
  r.p = Vec3(1, 2, 1);
  r.terminal_goal = Vec3(8, 2, 1.5);
  r.search_budget_s = 0.5;
  r.optimizer_budget_s = 0.5;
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
  dds::TrajectoryMsg m;
  m.id = 42;
  m.kind = dds::Kind::kAgent;
  m.committed = true;
  m.seq = 77;
  m.stamp = flown.startTime();
  m.half_extent = Vec3(0.15, 0.2, 0.25);
  m.traj = flown;
  dds::TrajectoryEncoder enc;
  const mader_msgs_Trajectory& w = enc.encode(m);
  dds::TrajectoryMsg back;
  ASSERT_EQ(dds::decode(w, &back), dds::Reject::kNone);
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
  dds::TrajectoryMsg good;
  good.id = 1;
  good.traj = holdTrajectory(Vec3(1, 2, 3), 0.0, 2.0);
  good.half_extent = Vec3::Constant(0.1);
  dds::RejectCounters counters;
  struct Case {
    const char* name;
    std::function<void(mader_msgs_Trajectory*, std::vector<double>*, std::vector<double>*)> edit;
    dds::Reject expect;
  };
  const std::vector<Case> cases = {
      {"nan time", [&](auto*, auto* t, auto*) { (*t)[1] = nan; }, dds::Reject::kNonFinite},
      {"inf coeff", [&](auto*, auto*, auto* c) { (*c)[3] = INFINITY; }, dds::Reject::kNonFinite},
      {"nan stamp", [&](auto* w, auto*, auto*) { w->stamp = nan; }, dds::Reject::kNonFinite},
      {"non-increasing", [&](auto*, auto* t, auto*) { (*t)[1] = (*t)[0]; }, dds::Reject::kBadTimes},
      {"decreasing", [&](auto*, auto* t, auto*) { (*t)[1] = (*t)[0] - 1; }, dds::Reject::kBadTimes},
      {"wrong coeff count", [&](auto*, auto*, auto* c) { c->pop_back(); }, dds::Reject::kBadSizes},
      {"one breakpoint", [&](auto*, auto* t, auto* c) { t->pop_back(); c->clear(); }, dds::Reject::kBadSizes},
      {"bad kind", [&](auto* w, auto*, auto*) { w->kind = 9; }, dds::Reject::kBadKind},
      {"seq near 2^64", [&](auto* w, auto*, auto*) { w->seq = ~uint64_t{0}; }, dds::Reject::kTooLarge},
      {"seq just above 2^63", [&](auto* w, auto*, auto*) { w->seq = dds::kMaxSeq + 1; }, dds::Reject::kTooLarge},
      {"negative id", [&](auto* w, auto*, auto*) { w->id = -3; }, dds::Reject::kBadId},
      {"negative half extent", [&](auto* w, auto*, auto*) { w->half_extent[1] = -0.1; }, dds::Reject::kBadHalfExtent},
      {"huge half extent", [&](auto* w, auto*, auto*) { w->half_extent[1] = 1e9; }, dds::Reject::kBadHalfExtent},
      {"far future", [&](auto*, auto* t, auto*) { (*t)[1] = 1e12; }, dds::Reject::kTooLarge},
      {"absurd coefficient", [&](auto*, auto*, auto* c) { (*c)[0] = 1e30; }, dds::Reject::kTooLarge},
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
    dds::TrajectoryMsg out;
    const dds::Reject r = dds::decode(w, &out);
    EXPECT_EQ(r, k.expect) << k.name << " gave " << dds::toString(r);
    counters.add(r);
  }
  // A huge sequence is refused from its length alone (nothing past the buffer is read).
  {
    dds::TrajectoryEncoder enc;
    mader_msgs_Trajectory w = enc.encode(good);
    w.times._length = 5000000;
    w.coeffs._length = 12u * (5000000 - 1);
    dds::TrajectoryMsg out;
    EXPECT_EQ(dds::decode(w, &out), dds::Reject::kTooLarge);
    counters.add(dds::Reject::kTooLarge);
  }
  EXPECT_EQ(counters.total(), cases.size() + 1);
  EXPECT_NE(counters.summary().find("non_finite=3"), std::string::npos) << counters.summary();
  // The good one passes.
  dds::TrajectoryEncoder enc;
  dds::TrajectoryMsg out;
  EXPECT_EQ(dds::decode(enc.encode(good), &out), dds::Reject::kNone);
}

TEST(Wire, StateAndStatsRejectNonFinite) {
  dds::StateMsg s;
  s.id = 3;
  s.p = Vec3(1, 2, 3);
  mader_msgs_AgentState w = dds::encode(s);
  dds::StateMsg back;
  EXPECT_EQ(dds::decode(w, &back), dds::Reject::kNone);
  EXPECT_EQ(back.p, s.p);
  w.v[2] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(dds::decode(w, &back), dds::Reject::kNonFinite);
  dds::StatsMsg st;
  st.id = 1;
  mader_msgs_PlannerStats ws = dds::encode(st);
  ws.total_ms = INFINITY;
  dds::StatsMsg sb;
  EXPECT_EQ(dds::decode(ws, &sb), dds::Reject::kNonFinite);
}

TEST(Wire, StatsCarryTheCpuTimeOfTheIteration) {
  dds::StatsMsg st;
  st.id = 2;
  st.total_ms = 40.0;
  st.cpu_ms = 12.5;
  mader_msgs_PlannerStats w = dds::encode(st);
  dds::StatsMsg back;
  ASSERT_EQ(dds::decode(w, &back), dds::Reject::kNone);
  EXPECT_EQ(back.cpu_ms, 12.5);
  EXPECT_EQ(back.total_ms, 40.0);
  w.cpu_ms = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(dds::decode(w, &back), dds::Reject::kNonFinite);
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
  ASSERT_EQ(dds::decode(w, &back), dds::Reject::kNone);
  EXPECT_EQ(back.late, 3u);
  EXPECT_EQ(back.fault_dropped, 2u);
  EXPECT_EQ(back.fault_delayed, 8u);
  EXPECT_EQ(back.fault_duplicated, 1u);
  EXPECT_EQ(back.mode, 1);
  EXPECT_STREQ(dds::outcomeName(back.outcome), "delay_check_failed");
  w.outcome = mader_msgs_OUTCOME_ACK_MISSING;
  ASSERT_EQ(dds::decode(w, &back), dds::Reject::kNone);
  EXPECT_STREQ(dds::outcomeName(back.outcome), "ack_missing");
  w.outcome = mader_msgs_OUTCOME_EMERGENCY_COMMIT;
  ASSERT_EQ(dds::decode(w, &back), dds::Reject::kNone);
  EXPECT_STREQ(dds::outcomeName(back.outcome), "emergency_commit");
  w.outcome = mader_msgs_OUTCOME_ESCAPE_REJECTED;
  ASSERT_EQ(dds::decode(w, &back), dds::Reject::kNone);
  EXPECT_STREQ(dds::outcomeName(back.outcome), "escape_rejected");
  w.outcome = mader_msgs_OUTCOME_ESCAPE_REJECTED + 1;
  EXPECT_EQ(dds::decode(w, &back), dds::Reject::kBadKind);
  w.outcome = 0;
  w.mode = 2;
  EXPECT_EQ(dds::decode(w, &back), dds::Reject::kBadKind);
}

TEST(Wire, TimingChecksStampLeadAndStartSkewButNotAge) {
  dds::TrajectoryMsg m;
  m.kind = dds::Kind::kAgent;
  m.traj = holdTrajectory(Vec3(1, 2, 3), 10.0, 2.0);
  m.stamp = 10.0;
  EXPECT_EQ(dds::checkTiming(m, 10.0), dds::Reject::kNone);
  // Published long ago (a parked or crashed agent in the durable history): fine.
  EXPECT_EQ(dds::checkTiming(m, 1e6), dds::Reject::kNone);
  // From the future beyond what clock offsets explain.
  EXPECT_EQ(dds::checkTiming(m, 10.0 - dds::kMaxStampLead - 0.01), dds::Reject::kOutOfTime);
  EXPECT_EQ(dds::checkTiming(m, 10.0 - dds::kMaxStampLead + 0.01), dds::Reject::kNone);
  // An agent's trajectory starts at its stamp.
  m.stamp = 10.0 + dds::kMaxStartSkew + 0.01;
  EXPECT_EQ(dds::checkTiming(m, 12.0), dds::Reject::kOutOfTime);
  // Obstacle predictions may start elsewhere (the horizon is the obstacle process's choice).
  m.kind = dds::Kind::kDynamicObstacle;
  EXPECT_EQ(dds::checkTiming(m, 12.0), dds::Reject::kNone);
  m.stamp = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(dds::checkTiming(m, 12.0), dds::Reject::kOutOfTime);
}

TEST(Wire, SenderBindingRejectsASecondLiveWriterAndPassesTheIdOnWhenTheOwnerDies) {
  dds::SenderBinding b;
  bool owner_alive = true;
  auto alive = [&](uint64_t h) { return h == 100 ? owner_alive : true; };
  EXPECT_TRUE(b.accept(dds::Kind::kAgent, 3, 100, alive));   // first use binds
  EXPECT_TRUE(b.accept(dds::Kind::kAgent, 3, 100, alive));
  EXPECT_FALSE(b.accept(dds::Kind::kAgent, 3, 200, alive));  // forged while the owner lives
  EXPECT_EQ(b.forged(), 1u);
  // Same id, other kind: a separate id space.
  EXPECT_TRUE(b.accept(dds::Kind::kDynamicObstacle, 3, 200, alive));
  owner_alive = false;  // crashed: the restarted agent's new writer takes over
  EXPECT_TRUE(b.accept(dds::Kind::kAgent, 3, 300, alive));
  EXPECT_EQ(b.rebound(), 1u);
  EXPECT_FALSE(b.accept(dds::Kind::kAgent, 3, 100, alive));  // the dead writer again
  EXPECT_FALSE(b.accept(dds::Kind::kAgent, 3, 200, alive));  // 300 is alive now
  EXPECT_EQ(b.owner(dds::Kind::kAgent, 3), 300u);
  EXPECT_EQ(b.owner(dds::Kind::kDynamicObstacle, 3), 200u);
  EXPECT_EQ(b.owner(dds::Kind::kAgent, 4), 0u);
}

TEST(Wire, OriginIsThePartitionNamedAfterTheIdentity) {
  EXPECT_EQ(dds::originPartition(dds::Kind::kAgent, 7), "agent7");
  EXPECT_EQ(dds::originPartition(dds::Kind::kAgent, 0), "agent0");
  EXPECT_EQ(dds::originPartition(dds::Kind::kDynamicObstacle, 7), "obstacles");
  EXPECT_EQ(dds::checkOrigin(std::string("agent7"), dds::Kind::kAgent, 7), dds::Reject::kNone);
  // Another agent's partition, a prefix or extension of the right one, the obstacle process,
  // the default partition, an unknown writer: forged.
  for (const char* p : {"agent70", "agent", "agent07", "Agent7", "hostile", "obstacles", "", "*", "agent*"})
    EXPECT_EQ(dds::checkOrigin(std::string(p), dds::Kind::kAgent, 7), dds::Reject::kForged) << p;
  EXPECT_EQ(dds::checkOrigin(std::nullopt, dds::Kind::kAgent, 7), dds::Reject::kForged);
  EXPECT_EQ(dds::checkOrigin(std::string("obstacles"), dds::Kind::kDynamicObstacle, 3), dds::Reject::kNone);
  EXPECT_EQ(dds::checkOrigin(std::string("agent3"), dds::Kind::kDynamicObstacle, 3), dds::Reject::kForged);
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
  EXPECT_EQ(dds::checkFrom(std::string("goal"), dds::kGoalIdentity), dds::Reject::kNone);
  EXPECT_EQ(dds::checkFrom(std::string("goals"), dds::kGoalIdentity), dds::Reject::kForged);
  EXPECT_EQ(dds::checkFrom(std::nullopt, dds::kGoalIdentity), dds::Reject::kForged);
}

TEST(Wire, AcknowledgementsRoundTripAndBadOnesAreRejected) {
  dds::AckMsg m;
  m.from = 2;
  m.to = 7;
  m.seq = 41;
  m.committed_seq = 39;
  mader_msgs_Ack w = dds::encode(m);
  dds::AckMsg back;
  ASSERT_EQ(dds::decode(w, &back), dds::Reject::kNone);
  EXPECT_EQ(back.from, 2);
  EXPECT_EQ(back.to, 7);
  EXPECT_EQ(back.seq, 41u);
  EXPECT_EQ(back.committed_seq, 39u);
  for (auto bad : {std::array<long long, 3>{-1, 7, 41}, {2, dds::kMaxId, 41}, {7, 7, 41}, {2, 7, 0}}) {
    mader_msgs_Ack b{};
    b.from = static_cast<int32_t>(bad[0]);
    b.to = static_cast<int32_t>(bad[1]);
    b.seq = static_cast<uint64_t>(bad[2]);
    EXPECT_EQ(dds::decode(b, &back), dds::Reject::kBadId) << bad[0] << " " << bad[1] << " " << bad[2];
  }
  // Sequence numbers no sender reaches.
  mader_msgs_Ack big = dds::encode(m);
  big.seq = dds::kMaxSeq + 1;
  EXPECT_EQ(dds::decode(big, &back), dds::Reject::kTooLarge);
  big = dds::encode(m);
  big.committed_seq = ~uint64_t{0};
  EXPECT_EQ(dds::decode(big, &back), dds::Reject::kTooLarge);
  big = dds::encode(m);
  big.seq = dds::kMaxSeq;
  EXPECT_EQ(dds::decode(big, &back), dds::Reject::kNone);
}

}  // namespace
}  // namespace mader
