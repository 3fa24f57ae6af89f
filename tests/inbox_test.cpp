// The receiving side of an agent (Inbox): admission, writer binding, dedupe, acknowledgements,
// partitions, the incoming fault shim, relays for restarted agents, goals and maps, driven
// through the in-memory transport.
#include "mader_agent/inbox.hpp"

#include <gtest/gtest.h>

#include "agent_test_util.hpp"

namespace mader::test {
namespace {

using agent::Inbox;

struct InboxFixture : ::testing::Test {
  FakeBus bus;
  FakeTransport* t0 = bus.join(0);
  FakeTransport* t1 = bus.join(1);  // agent 1's endpoint: its writers are real, live ones
  agent::AgentConfig c = agentConfig(0, Vec3(0, 0, 1), Vec3(5, 0, 1));
  PiecewisePolynomial far = lineTrajectory(Vec3(0, 10, 1), 0.0, Vec3(1, 10, 1), 1.0);

  std::unique_ptr<Inbox> make() { return std::make_unique<Inbox>(c, t0, 0.0); }
  long arrivals(Inbox& in) { return in.lock().store().arrivals(); }
  const StoredTrajectory* held(Inbox& in, int id, bool committed) {
    return in.lock().store().find(TrajectoryKind::kAgent, id, committed);
  }
};

TEST_F(InboxFixture, StoresAnAdmittedTrajectoryAndCountsTheArrival) {
  auto in = make();
  t0->inject(agentMessage(1, 1, true, far, t1->trajectoryWriter()));
  in->pump(0.5);
  ASSERT_NE(held(*in, 1, true), nullptr);
  EXPECT_EQ(held(*in, 1, true)->seq, 1u);
  EXPECT_EQ(arrivals(*in), 1);
  EXPECT_DOUBLE_EQ(held(*in, 1, true)->recv, 0.5);
}

TEST_F(InboxFixture, MalformedSamplesAreCountedAndNotStored) {
  auto in = make();
  auto r = agentMessage(1, 1, true, far, t1->trajectoryWriter());
  r.reject = Reject::kNonFinite;
  t0->inject(r);
  in->pump(0.5);
  EXPECT_EQ(held(*in, 1, true), nullptr);
  EXPECT_EQ(in->lock().counters().rejected, 1u);
  EXPECT_NE(in->lock().rejectSummary().find("non_finite=1"), std::string::npos);
}

TEST_F(InboxFixture, ASecondLiveWriterForAnIdIsForgedUntilTheOwnerIsGone) {
  auto in = make();
  t0->inject(agentMessage(1, 1, true, far, t1->trajectoryWriter()));
  in->pump(0.1);
  const uint64_t forger = bus.foreignWriter();
  t0->inject(agentMessage(1, 2, true, far, forger));
  in->pump(0.2);
  EXPECT_EQ(held(*in, 1, true)->seq, 1u);
  EXPECT_EQ(in->lock().counters().rejected, 1u);
  EXPECT_NE(in->lock().rejectSummary().find("forged=1"), std::string::npos);
  // Agent 1's process is gone (crash): its successor's writer takes the id over.
  bus.leave(t1);
  t0->inject(agentMessage(1, 3, true, far, forger));
  in->pump(0.3);
  EXPECT_EQ(held(*in, 1, true)->seq, 3u);
}

TEST_F(InboxFixture, CopiesAndOlderMessagesAreNotNewArrivals) {
  auto in = make();
  t0->inject(agentMessage(1, 2, true, far, t1->trajectoryWriter()));
  in->pump(0.1);
  t0->inject(agentMessage(1, 2, true, far, t1->trajectoryWriter()));  // republished copy
  t0->inject(agentMessage(1, 1, true, far, t1->trajectoryWriter()));  // overtaken
  in->pump(0.2);
  EXPECT_EQ(arrivals(*in), 1);
  EXPECT_EQ(held(*in, 1, true)->seq, 2u);
}

TEST_F(InboxFixture, ACandidateIsAcknowledgedWhenStoredAndAgainForEachCopy) {
  auto in = make();
  t0->inject(agentMessage(1, 1, true, far, t1->trajectoryWriter()));
  t0->inject(agentMessage(1, 2, false, far, t1->trajectoryWriter()));
  in->pump(0.1);
  std::vector<AckSample> acks = t0->writtenAcks();
  ASSERT_EQ(acks.size(), 1u);
  EXPECT_EQ(acks[0].from, 0);
  EXPECT_EQ(acks[0].to, 1);
  EXPECT_EQ(acks[0].seq, 2u);
  EXPECT_EQ(acks[0].committed_seq, 0u);  // agent 0 has not committed anything yet
  // The first acknowledgement may have been lost: a republished copy is acknowledged again,
  // now naming agent 0's committed trajectory.
  in->lock().outbox().publish(holdTrajectory(c.start, 0.0), true, 0.0, 0.1);
  t0->inject(agentMessage(1, 2, false, far, t1->trajectoryWriter()));
  in->pump(0.2);
  acks = t0->writtenAcks();
  ASSERT_EQ(acks.size(), 2u);
  EXPECT_EQ(acks[1].seq, 2u);
  EXPECT_EQ(acks[1].committed_seq, 1u);
  EXPECT_EQ(in->lock().counters().acks_sent, 2u);
}

TEST_F(InboxFixture, TheOwnIdFromAnotherWriterWithANewerSeqIsForged) {
  auto in = make();
  in->lock().outbox().publish(holdTrajectory(c.start, 0.0), true, 0.0, 0.0);  // own seq 1
  in->pump(0.1);  // the own message echoed back: not a rejection
  EXPECT_EQ(in->lock().counters().rejected, 0u);
  t0->inject(agentMessage(0, 7, true, far, bus.foreignWriter()));
  in->pump(0.2);
  EXPECT_EQ(in->lock().counters().rejected, 1u);
  EXPECT_EQ(arrivals(*in), 0);
}

TEST_F(InboxFixture, APartitionCutsMessagesWhileItLasts) {
  sim::Partition p;
  ASSERT_EQ(sim::parsePartition("1@1-2", &p), "");
  c.partitions = {p};
  auto in = make();
  t0->inject(agentMessage(1, 1, true, far, t1->trajectoryWriter()));
  in->pump(1.5);
  EXPECT_EQ(held(*in, 1, true), nullptr);
  EXPECT_EQ(in->lock().counters().cut, 1u);
  t0->inject(agentMessage(1, 2, true, far, t1->trajectoryWriter()));
  in->pump(2.0);
  ASSERT_NE(held(*in, 1, true), nullptr);
  EXPECT_EQ(held(*in, 1, true)->seq, 2u);
}

TEST_F(InboxFixture, DelayedDeliveriesAreReleasedOnTimeAndCountedLate) {
  ASSERT_EQ(sim::parseFaultSpec("delay=100ms", &c.fault_in), "");
  auto in = make();
  PiecewisePolynomial t = lineTrajectory(Vec3(0, 10, 1), 1.0, Vec3(1, 10, 1), 2.0);
  t0->inject(agentMessage(1, 1, true, t, t1->trajectoryWriter()));
  in->pump(1.0);
  EXPECT_EQ(held(*in, 1, true), nullptr);
  EXPECT_NEAR(in->nextRelease(), 1.1, 1e-9);
  in->release(1.05);
  EXPECT_EQ(held(*in, 1, true), nullptr);
  in->release(1.1);
  ASSERT_NE(held(*in, 1, true), nullptr);
  // Stored 100 ms after its stamp, more than delta_DC (75 ms): late.
  EXPECT_EQ(in->lock().counters().late, 1u);
  EXPECT_EQ(in->lock().counters().fault_delayed, 1u);
}

TEST_F(InboxFixture, ARecoverRequestIsAnsweredWithWhatIsHeldOnTheReplyTopic) {
  auto in = make();
  t0->inject(agentMessage(1, 5, true, far, t1->trajectoryWriter()));
  in->pump(0.1);
  in->onRecoverRequest(1);
  std::vector<TrajectorySample> out = t0->writtenRecoverReplies();
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].id, 1);
  EXPECT_EQ(out[0].seq, 5u);
  EXPECT_TRUE(out[0].committed);
  // Agent 2 is answered with the others' trajectories held (agent 1's: an agent that is down
  // is heard of only so), though nothing is held of agent 2 itself.
  in->onRecoverRequest(2);
  out = t0->writtenRecoverReplies();
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[1].id, 1);
  EXPECT_EQ(out[1].seq, 5u);
  in->onRecoverRequest(0);  // the own id: no answer
  EXPECT_EQ(t0->writtenRecoverReplies().size(), 2u);
  EXPECT_TRUE(t0->writtenTrajectories().empty());  // nothing relayed on the trajectory topic
  // With a candidate held too, both are answered (the restarted agent resumes above it).
  t0->inject(agentMessage(1, 6, false, far, t1->trajectoryWriter()));
  in->pump(0.2);
  in->onRecoverRequest(1);
  out = t0->writtenRecoverReplies();
  ASSERT_EQ(out.size(), 4u);
  EXPECT_TRUE(out[2].committed);
  EXPECT_FALSE(out[3].committed);
  EXPECT_EQ(out[3].seq, 6u);
}

TEST_F(InboxFixture, ThePlanOfACommitThatDidNotArriveStaysAConstraint) {
  // Agent 1 publishes candidate 2 (plan P), commits it as 3, whose message is lost here, then
  // publishes candidate 4 (plan Q) and dies. Its vehicle flies P; Q only shares P's beginning.
  c.robust = true;
  auto in = make();
  const PiecewisePolynomial p = lineTrajectory(Vec3(0, 10, 1), 0.0, Vec3(4, 10, 1), 4.0);
  const PiecewisePolynomial q = lineTrajectory(Vec3(0, 10, 1), 0.0, Vec3(0, 14, 1), 4.0);
  t0->inject(agentMessage(1, 1, true, far, t1->trajectoryWriter()));
  t0->inject(agentMessage(1, 2, false, p, t1->trajectoryWriter()));
  in->pump(0.1);
  t0->inject(agentMessage(1, 4, false, q, t1->trajectoryWriter()));
  in->pump(0.2);
  bus.leave(t1);
  in->pump(0.3);
  // Both plans are constraints of the planner, until a commit of agent 1 newer than 2 arrives.
  bool has_p = false, has_q = false;
  for (const OtherTrajectory& o : in->lock().store().snapshot()) {
    if (o.id != 1) continue;
    has_p |= o.trajectory.position(3.0).isApprox(p.position(3.0));
    has_q |= o.trajectory.position(3.0).isApprox(q.position(3.0));
  }
  EXPECT_TRUE(has_p);
  EXPECT_TRUE(has_q);
  EXPECT_EQ(held(*in, 1, false)->seq, 4u);
}

TEST_F(InboxFixture, AnAcknowledgementCountsOnceTheAcknowledgersCommittedTrajectoryIsHeld) {
  auto in = make();
  t0->inject(agentMessage(1, 2, true, far, t1->trajectoryWriter()));
  in->pump(0.1);
  const uint64_t cand =
      in->lock().outbox().publish(holdTrajectory(c.start, 0.0), false, 0.1, 0.1);
  // Agent 1 is not a member yet (it has acknowledged nothing to anyone): nobody to wait for.
  EXPECT_TRUE(in->lock().acknowledged(cand));
  agent::Received<AckSample> a;
  a.msg = AckSample{1, 0, cand, 4};  // agent 1 holds it; its own last committed is seq 4
  a.writer = t1->ackWriter();
  t0->inject(a);
  in->pump(0.2);
  in->release(0.2);  // acknowledgements taken in one pass are released in the next
  // Seq 4 of agent 1 is not held yet: whatever it committed before knowing of the candidate
  // has not been checked against it.
  EXPECT_FALSE(in->lock().acknowledged(cand));
  EXPECT_EQ(in->lock().missingAcknowledgements(cand), std::vector<int>{1});
  t0->inject(agentMessage(1, 4, true, far, t1->trajectoryWriter()));
  in->pump(0.3);
  EXPECT_TRUE(in->lock().acknowledged(cand));
  // A dead peer is not waited for.
  const uint64_t next = in->lock().outbox().publish(holdTrajectory(c.start, 0.0), false, 0.3, 0.3);
  EXPECT_FALSE(in->lock().acknowledged(next));
  bus.leave(t1);
  EXPECT_TRUE(in->lock().acknowledged(next));
}

TEST_F(InboxFixture, AcknowledgementsOfUnpublishedSeqsOrFromForgersAreRejected) {
  auto in = make();
  agent::Received<AckSample> a;
  a.msg = AckSample{1, 0, 3, 0};  // agent 0 has published nothing
  a.writer = t1->ackWriter();
  t0->inject(a);
  in->pump(0.1);
  EXPECT_EQ(in->lock().counters().acks_rejected, 1u);
  in->lock().outbox().publish(holdTrajectory(c.start, 0.0), false, 0.1, 0.1);
  a.msg.seq = 1;
  t0->inject(a);  // binds agent 1's acknowledgement writer
  a.writer = bus.foreignWriter();
  t0->inject(a);  // a second live writer for agent 1
  in->pump(0.2);
  EXPECT_EQ(in->lock().counters().acks_rejected, 2u);
  agent::Received<AckSample> bad;
  bad.reject = Reject::kBadId;
  t0->inject(bad);
  in->pump(0.3);
  EXPECT_EQ(in->lock().counters().acks_rejected, 3u);
}

TEST_F(InboxFixture, AGoalForThisAgentReplacesTheGoalAndResumesFlying) {
  auto in = make();
  in->setStatus(agent::Status::kGoal);
  agent::Received<GoalSample> g;
  g.msg.id = 3;  // someone else's
  g.msg.goal = Vec3(9, 9, 1);
  t0->inject(g);
  in->pump(0.1);
  EXPECT_EQ(in->lock().goal(), c.goal);
  EXPECT_EQ(in->lock().status(), agent::Status::kGoal);
  g.msg.id = 0;
  t0->inject(g);
  in->pump(0.2);
  EXPECT_EQ(in->lock().goal(), Vec3(9, 9, 1));
  EXPECT_EQ(in->lock().status(), agent::Status::kFlying);
}

TEST_F(InboxFixture, AnUnreadableMapIsRejectedAndCounted) {
  auto in = make();
  in->onMap(std::vector<uint8_t>{1, 2, 3, 4});
  EXPECT_EQ(in->lock().counters().rejected, 1u);
  EXPECT_TRUE(in->lock().boxesNear(Vec3::Zero(), 5.0, 64).empty());
}

TEST_F(InboxFixture, TheStateFollowsTheCommittedTrajectory) {
  auto in = make();
  in->lock().setCommitted(lineTrajectory(Vec3(0, 0, 1), 0.0, Vec3(2, 0, 1), 2.0));
  agent::Status st;
  const StateSample s = in->stateAt(1.0, &st);
  EXPECT_TRUE(s.p.isApprox(Vec3(1, 0, 1)));
  EXPECT_TRUE(s.v.isApprox(Vec3(1, 0, 0)));
  EXPECT_EQ(s.goal, c.goal);
  EXPECT_EQ(st, agent::Status::kFlying);
}

}  // namespace
}  // namespace mader::test
