// The own messages on their way out (Outbox): sequence numbers, candidate and committed,
// republishing, the outgoing fault shim, and resuming after a restart.
#include "mader_agent/outbox.hpp"

#include <gtest/gtest.h>

#include "agent_test_util.hpp"

namespace mader::test {
namespace {

TEST(Outbox, NumbersItsMessagesAndACommitReplacesTheCandidate) {
  FakeBus bus;
  FakeTransport* t = bus.join(0);
  const agent::AgentConfig c = agentConfig(0, Vec3(0, 0, 1), Vec3(5, 0, 1), true);
  agent::Outbox out(c, t);
  const PiecewisePolynomial h = holdTrajectory(c.start, 0.0);
  EXPECT_EQ(out.publish(h, true, 0.0, 0.0), 1u);
  EXPECT_EQ(out.publish(h, false, 0.5, 0.5), 2u);
  EXPECT_EQ(out.lastCommittedSeq(), 1u);
  ASSERT_TRUE(out.pendingCandidate().has_value());
  EXPECT_EQ(out.publish(h, true, 0.6, 0.6), 3u);
  EXPECT_FALSE(out.pendingCandidate().has_value());
  EXPECT_EQ(out.lastCommittedSeq(), 3u);
  const auto w = t->writtenTrajectories();
  ASSERT_EQ(w.size(), 3u);
  EXPECT_FALSE(w[1].committed);
  EXPECT_EQ(w[1].half_extent, c.planner.half_extent);
  EXPECT_DOUBLE_EQ(w[2].stamp, 0.6);
}

TEST(Outbox, RepublishesTheSameMessagesEveryPeriod) {
  FakeBus bus;
  FakeTransport* t = bus.join(0);
  const agent::AgentConfig c = agentConfig(0, Vec3(0, 0, 1), Vec3(5, 0, 1), true);
  agent::Outbox out(c, t);
  out.publish(holdTrajectory(c.start, 0.0), true, 0.0, 0.0);
  out.publish(holdTrajectory(c.start, 0.0), false, 0.0, 0.0);
  out.release(0.0);    // starts the period
  out.release(0.05);   // not yet
  EXPECT_EQ(t->writtenTrajectories().size(), 2u);
  EXPECT_NEAR(out.nextRelease(), 0.1, 1e-12);
  out.release(0.1);
  const auto w = t->writtenTrajectories();
  ASSERT_EQ(w.size(), 4u);
  EXPECT_EQ(w[2].seq, 1u);
  EXPECT_EQ(w[3].seq, 2u);
  out.dropCandidate();
  out.release(0.2);
  EXPECT_EQ(t->writtenTrajectories().size(), 5u);  // only the committed one
}

TEST(Outbox, TheOutgoingShimDelaysOrDropsTheOwnMessages) {
  FakeBus bus;
  FakeTransport* t = bus.join(0);
  agent::AgentConfig c = agentConfig(0, Vec3(0, 0, 1), Vec3(5, 0, 1));
  c.republish = 0;
  ASSERT_EQ(sim::parseFaultSpec("delay=200ms", &c.fault_out), "");
  agent::Outbox out(c, t);
  out.publish(holdTrajectory(c.start, 1.0), true, 1.0, 1.0);
  out.release(1.1);
  EXPECT_TRUE(t->writtenTrajectories().empty());
  out.release(1.2);
  EXPECT_EQ(t->writtenTrajectories().size(), 1u);
  ASSERT_EQ(sim::parseFaultSpec("loss=1", &c.fault_out), "");
  agent::Outbox lossy(c, t);
  lossy.publish(holdTrajectory(c.start, 1.0), true, 1.0, 1.0);
  lossy.release(100.0);
  EXPECT_EQ(t->writtenTrajectories().size(), 1u);
  EXPECT_EQ(lossy.shim().counters().dropped, 1u);
}

TEST(Outbox, ResumingGoesOnAfterTheRecoveredSeq) {
  FakeBus bus;
  FakeTransport* t = bus.join(0);
  const agent::AgentConfig c = agentConfig(0, Vec3(0, 0, 1), Vec3(5, 0, 1));
  agent::Outbox out(c, t);
  TrajectorySample last;
  last.id = 0;
  last.seq = 41;
  last.traj = holdTrajectory(c.start, 0.0);
  out.resume(last);
  EXPECT_EQ(out.lastCommittedSeq(), 41u);
  EXPECT_EQ(out.publish(last.traj, true, 1.0, 1.0), 42u);
}

}  // namespace
}  // namespace mader::test
