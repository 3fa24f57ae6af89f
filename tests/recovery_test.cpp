// Recovery after a restart: the own last committed trajectory, relayed by the others, becomes
// the committed trajectory again, and what the agent sends next is newer than it.
#include "mader_agent/recovery.hpp"

#include <gtest/gtest.h>

#include "agent_test_util.hpp"

namespace mader::test {
namespace {

using agent::Inbox;

TEST(Recovery, KeepsTheNewestCommittedTrajectoryOffered) {
  agent::Recovery r(true);
  dds::TrajectoryMsg m;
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
  ASSERT_EQ(in1.lock().store().find(OtherTrajectory::Kind::kAgent, 0, true)->seq, 2u);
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
  EXPECT_EQ(in1.lock().store().find(OtherTrajectory::Kind::kAgent, 0, true)->seq, 3u);
  // It waited for the settle time after recovering.
  EXPECT_GE(clock.now(), 3.0 + timing.period + timing.linger + timing.settle - 1e-9);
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
