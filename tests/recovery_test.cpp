// Recovery after a restart: the own last committed trajectory, relayed by the others, becomes
// the committed trajectory again, and what the agent sends next is newer than it.
#include "mader_agent/recovery.hpp"

#include <optional>

#include "mader_agent/commit_controller.hpp"
#include "mader_agent/vehicle_memory.hpp"

#include <gtest/gtest.h>

#include "agent_test_util.hpp"

namespace mader::test {
namespace {

using agent::Inbox;

TEST(Recovery, KeepsTheNewestCommittedTrajectoryOffered) {
  agent::Recovery r(true);
  TrajectorySample m;
  m.committed = true;
  m.seq = 5;
  EXPECT_TRUE(r.offer(m));
  m.seq = 3;
  EXPECT_FALSE(r.offer(m));  // older
  m.seq = 9;
  m.committed = false;
  EXPECT_FALSE(r.offer(m));  // a candidate is not where the vehicle is
  m.committed = true;
  EXPECT_TRUE(r.offer(m));
  const auto got = r.finish();
  ASSERT_TRUE(got.has_value());
  EXPECT_EQ(got->seq, 9u);
  EXPECT_FALSE(r.active());
  EXPECT_FALSE(r.offer(m));
}

TEST(Recovery, ARestartedAgentResumesFromWhatItsPeersHold) {
  FakeBus bus;
  FakeClock clock(3.0);
  std::atomic<bool> running{true};
  const agent::AgentConfig c0 = agentConfig(0, Vec3(0, 0, 1), Vec3(5, 0, 1));
  const agent::AgentConfig c1 = agentConfig(1, Vec3(0, 5, 1), Vec3(0, -5, 1));
  FakeTransport* t0 = bus.join(0);
  FakeTransport* t1 = bus.join(1);
  auto in0 = std::make_unique<Inbox>(c0, t0, 0.0);
  Inbox in1(c1, t1, 0.0);
  // Agent 0 commits twice; agent 1 stores the latest.
  const PiecewisePolynomial flown = lineTrajectory(Vec3(0, 0, 1), 1.0, Vec3(3, 0, 1), 4.0);
  in0->lock().outbox().publish(holdTrajectory(c0.start, 0.0), true, 0.0, 0.0);
  in0->lock().outbox().publish(flown, true, 1.0, 1.0);
  in1.pump(1.0);
  ASSERT_EQ(in1.lock().store().find(TrajectoryKind::kAgent, 0, true)->seq, 2u);
  // Agent 0's process dies; a new one starts with --recover.
  bus.leave(t0);
  in0.reset();
  agent::AgentConfig c0r = c0;
  c0r.recover = true;
  FakeTransport* t0r = bus.join(0);
  Inbox in0r(c0r, t0r, 3.0);
  clock.on_sleep = [&](double now) {  // the receiving threads of both
    in1.pump(now);
    in0r.pump(now);
  };
  agent::RecoveryTiming timing;
  timing.settle = 0.5;
  const auto got = agent::recover(0, timing, &in0r, t0r, &clock, running);
  ASSERT_TRUE(got.has_value());
  EXPECT_EQ(got->seq, 2u);
  // The vehicle is where the flown trajectory says, not at the configured start.
  EXPECT_TRUE(in0r.lock().committed().position(3.0).isApprox(Vec3(2, 0, 1)));
  EXPECT_EQ(in0r.lock().outbox().lastCommittedSeq(), 2u);
  // What comes next is newer than what the others hold, and they take it (the crashed
  // writer is gone, so the new one owns the id).
  {
    Inbox::Guard g = in0r.lock();
    const double t = clock.now();
    g.outbox().publish(holdTrajectory(g.committed().position(t), t), true, t, t);
  }
  in1.pump(clock.now());
  EXPECT_EQ(in1.lock().store().find(TrajectoryKind::kAgent, 0, true)->seq, 3u);
  // It waited for the settle time after recovering.
  EXPECT_GE(clock.now(), 3.0 + timing.period + timing.linger + timing.settle - 1e-9);
}

// Three agents: 0 and 1 stay up; 2 crashes after a commit that reached agent 1 but not agent 0,
// with a candidate out after it, and restarts.
struct RestartFixture : ::testing::Test {
  FakeBus bus;
  FakeClock clock{3.0};
  std::atomic<bool> running{true};
  std::vector<agent::AgentConfig> c;
  std::vector<FakeTransport*> t;
  std::vector<std::unique_ptr<Inbox>> in;
  const PiecewisePolynomial old_plan = lineTrajectory(Vec3(0, 0, 1), 1.0, Vec3(3, 0, 1), 4.0);
  const PiecewisePolynomial last_plan = lineTrajectory(Vec3(1, 0, 1), 2.0, Vec3(1, 3, 1), 5.0);
  const PiecewisePolynomial cand_plan = lineTrajectory(Vec3(1, 1, 1), 2.5, Vec3(-2, 1, 1), 5.5);
  bool lose_2_to_0 = false;

  void SetUp() override {
    for (int i = 0; i < 3; ++i) {
      c.push_back(agentConfig(i, Vec3(3.0 * i, 5, 1), Vec3(3.0 * i, -5, 1), /*robust=*/true));
      c.back().peers = {0, 1, 2};
    }
    for (int i = 0; i < 3; ++i) t.push_back(bus.join(i));
    for (int i = 0; i < 3; ++i) in.push_back(std::make_unique<Inbox>(c[i], t[i], 0.0));
    bus.setFilter([this](FakeBus::Topic topic, int from, int to) {
      return !(lose_2_to_0 && topic == FakeBus::Topic::kTrajectory && from == 2 && to == 0);
    });
    for (int i = 0; i < 3; ++i) {
      Inbox::Guard g = in[i]->lock();
      g.outbox().publish(g.committed(), true, 0.0, 0.0);  // seq 1: the start hold
    }
    in[2]->lock().outbox().publish(old_plan, true, 1.0, 1.0);   // seq 2: everyone has it
    pumpAll(1.0);
    lose_2_to_0 = true;
    in[2]->lock().outbox().publish(last_plan, true, 2.0, 2.0);  // seq 3: agent 0 misses it
    in[2]->lock().outbox().publish(cand_plan, false, 2.5, 2.5); // seq 4: a candidate
    // Agent 0 gets the candidate only; agent 2 dies before a republished copy of seq 3 gets
    // through to it.
    t[0]->inject(agentMessage(2, 4, false, cand_plan, t[2]->trajectoryWriter()));
    pumpAll(2.5);
    lose_2_to_0 = false;
  }
  void pumpAll(double now) {
    for (int k = 0; k < 2; ++k)
      for (auto& i : in)
        if (i) i->pump(now);
  }
  const StoredTrajectory* held(int at, int of, bool committed) {
    return in[at]->lock().store().find(TrajectoryKind::kAgent, of, committed);
  }
  // Agent 2's process dies; a new one starts with --recover and recovers.
  std::optional<TrajectorySample> restart2(const agent::VehicleMemory* memory = nullptr) {
    bus.leave(t[2]);
    in[2].reset();
    c[2].recover = true;
    t[2] = bus.join(2);
    in[2] = std::make_unique<Inbox>(c[2], t[2], clock.now());
    clock.on_sleep = [this](double now) { pumpAll(now); };
    agent::RecoveryTiming timing;
    timing.settle = 0.5;
    return agent::recover(2, timing, in[2].get(), t[2], &clock, running, memory);
  }
};

TEST_F(RestartFixture, RelaysDoNotClaimTheIdAndTheRestartedAgentIsAcknowledgedByEveryone) {
  ASSERT_EQ(held(0, 2, true)->seq, 2u);
  ASSERT_EQ(held(1, 2, true)->seq, 3u);
  const auto got = restart2();
  ASSERT_TRUE(got.has_value());
  EXPECT_EQ(got->seq, 3u);  // agent 1's answer: the newest commit anyone holds
  // Agent 1's relay of seq 3 came on the reply topic, so agent 0 did not take it for agent 2
  // speaking (it would have bound the id to agent 1's writer, and refused the restarted agent
  // as a forger); agent 0 got seq 3 from the restarted agent itself, which republishes what it
  // recovered, and rejected nothing.
  EXPECT_EQ(held(0, 2, true)->seq, 3u);
  EXPECT_EQ(in[0]->lock().counters().rejected, 0u);
  for (int i : {0, 1})
    for (const TrajectorySample& m : t[i]->writtenTrajectories()) EXPECT_EQ(m.id, i);  // no relay
  // The restarted agent's next candidate and commit are stored and acknowledged by both.
  uint64_t cand = 0;
  {
    Inbox::Guard g = in[2]->lock();
    const double now = clock.now();
    cand = g.outbox().publish(holdTrajectory(g.committed().position(now), now), false, now, now);
  }
  pumpAll(clock.now());
  pumpAll(clock.now());
  for (int peer : {0, 1}) {
    const StoredTrajectory* k = held(peer, 2, false);
    ASSERT_NE(k, nullptr) << "peer " << peer;
    EXPECT_EQ(k->seq, cand);
    bool acked = false;
    for (const AckSample& a : t[peer]->writtenAcks()) acked |= a.to == 2 && a.seq == cand;
    EXPECT_TRUE(acked) << "peer " << peer;
  }
  EXPECT_TRUE(in[2]->lock().acknowledged(cand));
}

TEST_F(RestartFixture, TheRestartedAgentCommitsItsNextPlan) {
  ASSERT_TRUE(restart2().has_value());
  FakePlanner planner;
  agent::CommitController ctl(c[2], in[2].get(), &clock, planner, &running);
  const agent::Iteration it = ctl.step();
  EXPECT_EQ(it.stats.outcome, agent::Outcome::kCommitted);
  pumpAll(clock.now());
  // Both peers hold the new commit, from the restarted agent's writer.
  for (int peer : {0, 1}) {
    EXPECT_EQ(held(peer, 2, true)->seq, in[2]->lock().outbox().lastCommittedSeq()) << peer;
    EXPECT_EQ(in[peer]->lock().counters().rejected, 0u) << peer;
  }
}

TEST_F(RestartFixture, TheRestartedAgentsSeqsGoAboveTheCandidateItsPeersHold) {
  ASSERT_EQ(held(0, 2, false)->seq, 4u);
  ASSERT_TRUE(restart2().has_value());
  // Seq 4 is taken by the candidate published before the crash: a new message with seq 4
  // would be taken for a copy of it, and acknowledged as if it were held.
  EXPECT_EQ(in[2]->lock().outbox().seq(), 4u);
  uint64_t cand = 0;
  {
    Inbox::Guard g = in[2]->lock();
    const double now = clock.now();
    cand = g.outbox().publish(holdTrajectory(g.committed().position(now), now), false, now, now);
  }
  EXPECT_EQ(cand, 5u);
  pumpAll(clock.now());
  // Agent 0 holds the new candidate, not the old one.
  const StoredTrajectory* k = held(0, 2, false);
  ASSERT_NE(k, nullptr);
  EXPECT_EQ(k->seq, 5u);
  EXPECT_TRUE(k->traj.position(clock.now()).isApprox(in[2]->lock().committed().position(clock.now())));
}

TEST_F(RestartFixture, TheVehicleMemoryIsWhereTheVehicleIsWhateverThePeersHold) {
  // Agent 1 holds commit 3 (last_plan) and candidate 4. The memory says the vehicle flies seq 2
  // (old_plan), as it does if commit 3 was never handed to it: the memory decides, whatever
  // the answers (asked for the others' trajectories while settling) say.
  agent::VehicleMemory m;
  m.committed = agentMessage(2, 2, true, old_plan, 0).msg;
  m.last_seq = 4;
  const auto got = restart2(&m);
  ASSERT_TRUE(got.has_value());
  EXPECT_EQ(got->seq, 2u);
  EXPECT_TRUE(in[2]->lock().committed().position(3.5).isApprox(old_plan.position(3.5)));
  EXPECT_FALSE(in[2]->lock().committed().position(3.5).isApprox(last_plan.position(3.5)));
  EXPECT_EQ(in[2]->lock().outbox().seq(), 4u);
  EXPECT_FALSE(t[1]->writtenRecoverReplies().empty());
}

// Agent 0 goes down, and agent 2 restarts while it is down: nobody republishes for agent 0,
// whose vehicle rests where its last plan ended, and the restarted agent hears of it only from
// agent 1's answers. With the vehicle's memory (nobody asked for the own trajectory) as well.
struct DownFixture : RestartFixture {
  // Agent 0 commits a plan that agent 1 holds, and its process dies; then agent 2 restarts.
  // Returns what the restarted agent holds of agent 0 (relayed, beside its own messages).
  std::vector<StoredTrajectory> run(const agent::VehicleMemory* memory) {
    in[0]->lock().outbox().publish(plan0, true, 2.6, 2.6);
    pumpAll(2.6);
    EXPECT_EQ(held(1, 0, true)->seq, 2u);
    bus.leave(t[0]);
    in[0].reset();
    EXPECT_TRUE(restart2(memory).has_value());
    std::vector<StoredTrajectory> of0;
    for (const StoredTrajectory& s : in[2]->lock().store().arrivedSince(0))
      if (s.kind == TrajectoryKind::kAgent && s.id == 0) of0.push_back(s);
    return of0;
  }
  const PiecewisePolynomial plan0 = lineTrajectory(Vec3(0, 5, 1), 2.6, Vec3(2, 3, 1), 4.0);
};

TEST_F(DownFixture, AnAgentRestartedWhileAnotherIsDownHearsOfThatOnesVehicle) {
  const std::vector<StoredTrajectory> of0 = run(nullptr);
  ASSERT_EQ(of0.size(), 1u);
  EXPECT_TRUE(of0[0].committed);
  EXPECT_EQ(of0[0].seq, 2u);
  EXPECT_TRUE(of0[0].traj.position(9.0).isApprox(Vec3(2, 3, 1)));  // where the vehicle rests
  EXPECT_GE(in[2]->lock().counters().relays_stored, 1u);
  // The planner's snapshot has it.
  bool planned_around = false;
  for (const OtherTrajectory& o : in[2]->lock().store().snapshot()) planned_around |= o.id == 0;
  EXPECT_TRUE(planned_around);
}

TEST_F(DownFixture, WithTheVehicleMemoryToo) {
  agent::VehicleMemory m;
  m.committed = agentMessage(2, 3, true, last_plan, 0).msg;
  m.last_seq = 4;
  const std::vector<StoredTrajectory> of0 = run(&m);
  ASSERT_EQ(of0.size(), 1u);
  EXPECT_EQ(of0[0].seq, 2u);
}


TEST_F(RestartFixture, AnAnswerDoesNotOverrideTheVehicleMemory) {
  // An answer claims a newer commit and a huge seq (a forger on the reply topic): the memory,
  // written before every message, says where the vehicle is and which seqs were used.
  agent::VehicleMemory m;
  m.committed = agentMessage(2, 3, true, last_plan, 0).msg;
  m.last_seq = 4;
  agent::Received<TrajectorySample> forged =
      agentMessage(2, 90, true, lineTrajectory(Vec3(9, 9, 1), 0.0, Vec3(9, 9, 1), 9.0), bus.foreignWriter());
  bus.leave(t[2]);
  in[2].reset();
  c[2].recover = true;
  t[2] = bus.join(2);
  in[2] = std::make_unique<Inbox>(c[2], t[2], clock.now());
  in[2]->lock().recovery().offerMemory(m);
  in[2]->onRecoverReply(forged, clock.now());
  EXPECT_EQ(in[2]->lock().recovery().maxSeq(), 4u);
  const auto got = in[2]->lock().recovery().finish();
  ASSERT_TRUE(got.has_value());
  EXPECT_EQ(got->seq, 3u);
  EXPECT_TRUE(got->traj.position(4.0).isApprox(last_plan.position(4.0)));
}

TEST(Recovery, MalformedRelaysAreRejectedAndCounted) {
  FakeBus bus;
  agent::AgentConfig c = agentConfig(0, Vec3(0, 0, 1), Vec3(5, 0, 1));
  c.recover = true;
  FakeTransport* t = bus.join(0);
  Inbox in(c, t, 0.0);
  agent::Received<TrajectorySample> r =
      agentMessage(0, 7, true, lineTrajectory(Vec3(0, 0, 1), 0.0, Vec3(1, 0, 1), 1.0), 5);
  r.reject = Reject::kNonFinite;
  in.onRecoverReply(r, 0.0);
  EXPECT_EQ(in.lock().counters().rejected, 1u);
  EXPECT_FALSE(in.lock().recovery().found());
  // Another agent's trajectory on the reply topic is not where this one's vehicle is; it is
  // kept as a constraint (a relay), and a malformed one is rejected like any other.
  r.msg.id = 4;
  in.onRecoverReply(r, 0.0);
  EXPECT_EQ(in.lock().counters().rejected, 2u);
  r.reject = Reject::kNone;
  in.onRecoverReply(r, 0.0);
  EXPECT_FALSE(in.lock().recovery().found());
  EXPECT_EQ(in.lock().counters().relays_stored, 1u);
  EXPECT_EQ(in.lock().store().size(), 1u);
  // One from far in the future is refused by the timing check.
  r.msg.seq = 8;
  r.msg.stamp = 1e3;
  in.onRecoverReply(r, 0.0);
  EXPECT_EQ(in.lock().counters().rejected, 3u);
  // Once the agent has settled, relays are not taken any more.
  in.lock().recovery().finish();
  in.lock().recovery().closeRelays();
  r.msg.stamp = 0.0;
  r.msg.seq = 9;
  in.onRecoverReply(r, 0.0);
  EXPECT_EQ(in.lock().counters().relays_stored, 1u);
}

TEST(Recovery, NothingToRecoverFromEndsAfterTheTimeout) {
  FakeBus bus;
  FakeClock clock(0.0);
  std::atomic<bool> running{true};
  agent::AgentConfig c = agentConfig(0, Vec3(0, 0, 1), Vec3(5, 0, 1));
  c.recover = true;
  FakeTransport* t = bus.join(0);
  Inbox in(c, t, 0.0);
  clock.on_sleep = [&](double now) { in.pump(now); };
  agent::RecoveryTiming timing;
  timing.timeout = 1.0;
  EXPECT_FALSE(agent::recover(0, timing, &in, t, &clock, running).has_value());
  EXPECT_GE(clock.wallNow(), 1.0);
  EXPECT_LT(clock.wallNow(), 1.0 + 2 * timing.period);
  // The configured start hold is still what it would fly.
  EXPECT_TRUE(in.lock().committed().position(0.5).isApprox(c.start));
}

}  // namespace
}  // namespace mader::test
