#include "dds_transport.hpp"

namespace mader::agent {

uint8_t toWire(Outcome o) {
  switch (o) {
    case Outcome::kCommitted: return mader_msgs_OUTCOME_COMMITTED;
    case Outcome::kSearchFailed: return mader_msgs_OUTCOME_SEARCH_FAILED;
    case Outcome::kOptimizerInfeasible: return mader_msgs_OUTCOME_OPTIMIZER_INFEASIBLE;
    case Outcome::kDeadline: return mader_msgs_OUTCOME_DEADLINE;
    case Outcome::kCheckFailed: return mader_msgs_OUTCOME_CHECK_FAILED;
    case Outcome::kRecheckFailed: return mader_msgs_OUTCOME_RECHECK_FAILED;
    case Outcome::kOverBudget: return mader_msgs_OUTCOME_OVER_BUDGET;
    case Outcome::kInvalid: return mader_msgs_OUTCOME_INVALID;
    case Outcome::kDelayCheckFailed: return mader_msgs_OUTCOME_DELAY_CHECK_FAILED;
    case Outcome::kAckMissing: return mader_msgs_OUTCOME_ACK_MISSING;
    case Outcome::kEmergencyCommit: return mader_msgs_OUTCOME_EMERGENCY_COMMIT;
    case Outcome::kEscapeCommitted: return mader_msgs_OUTCOME_ESCAPE_COMMITTED;
    case Outcome::kEscapeNone: return mader_msgs_OUTCOME_ESCAPE_NONE;
    case Outcome::kEscapeRejected: return mader_msgs_OUTCOME_ESCAPE_REJECTED;
  }
  return mader_msgs_OUTCOME_INVALID;
}

uint8_t toWire(Status s) {
  switch (s) {
    case Status::kWaiting: return mader_msgs_STATUS_WAITING;
    case Status::kFlying: return mader_msgs_STATUS_FLYING;
    case Status::kGoal: return mader_msgs_STATUS_GOAL;
    case Status::kStopped: return mader_msgs_STATUS_STOPPED;
  }
  return mader_msgs_STATUS_STOPPED;
}

DdsTransport::Qoses::Qoses() {
  dds::setDurableQos(&durable);
  dds::setStateQos(&state);
  dds::setReliableQos(&reliable, 16);
  dds::setReliableQos(&ack, 1);  // keep last per (from, to)
}

DdsTransport::DdsTransport(uint32_t domain, const dds::Security& security)
    : pp_(domain, security),
      q_(),
      traj_w_(pp_, &mader_msgs_Trajectory_desc, dds::kTrajectoryTopic, q_.durable),
      traj_r_(pp_, &mader_msgs_Trajectory_desc, dds::kTrajectoryTopic, q_.durable),
      state_w_(pp_, &mader_msgs_AgentState_desc, dds::kStateTopic, q_.state),
      stats_w_(pp_, &mader_msgs_PlannerStats_desc, dds::kStatsTopic, q_.reliable),
      goal_r_(pp_, &mader_msgs_Goal_desc, dds::kGoalTopic, q_.reliable),
      map_r_(pp_, &mader_msgs_StaticMap_desc, dds::kMapTopic, q_.durable),
      recover_w_(pp_, &mader_msgs_Recover_desc, dds::kRecoverTopic, q_.reliable),
      recover_r_(pp_, &mader_msgs_Recover_desc, dds::kRecoverTopic, q_.reliable),
      reply_w_(pp_, &mader_msgs_Trajectory_desc, dds::kRecoverReplyTopic, q_.reliable),
      reply_r_(pp_, &mader_msgs_Trajectory_desc, dds::kRecoverReplyTopic, q_.reliable),
      ack_w_(pp_, &mader_msgs_Ack_desc, dds::kAckTopic, q_.ack),
      ack_r_(pp_, &mader_msgs_Ack_desc, dds::kAckTopic, q_.ack),
      ws_(pp_) {
  dds_get_instance_handle(traj_w_.get(), &own_writer_);
  for (dds_entity_t r : {traj_r_.get(), goal_r_.get(), map_r_.get(), recover_r_.get(),
                         reply_r_.get(), ack_r_.get()})
    ws_.attachReader(r);
}

void DdsTransport::writeTrajectory(const TrajectorySample& m) {
  std::lock_guard<std::mutex> lock(enc_mu_);
  traj_w_.write(enc_.encode(m));
}

void DdsTransport::writeAck(const AckSample& m) { ack_w_.write(dds::encode(m)); }

void DdsTransport::writeState(const StateSample& m, Status status) {
  StateSample s = m;
  s.status = toWire(status);
  state_w_.write(dds::encode(s));
}

void DdsTransport::writeStats(const IterationStats& s) {
  dds::StatsMsg m;
  static_cast<IterationFigures&>(m) = s;
  m.outcome = toWire(s.outcome);
  m.mode = s.robust ? 1 : 0;
  stats_w_.write(dds::encode(m));
}

void DdsTransport::writeRecoverRequest(int id, uint64_t nonce) {
  mader_msgs_Recover q{};
  q.id = id;
  q.nonce = nonce;
  recover_w_.write(q);
}

void DdsTransport::writeRecoverReply(const TrajectorySample& m) {
  std::lock_guard<std::mutex> lock(enc_mu_);
  reply_w_.write(enc_.encode(m));
}

void DdsTransport::wait(double wall_s) { ws_.wait(wall_s); }

void DdsTransport::takeTrajectories(const OnTrajectory& f) {
  traj_r_.take([&](const mader_msgs_Trajectory& w, const dds_sample_info_t& info) {
    if (!info.valid_data) return;
    Received<TrajectorySample> r;
    r.reject = dds::decode(w, &r.msg);
    r.writer = info.publication_handle;
    if (pp_.secure() && r.reject == Reject::kNone)
      r.reject = dds::checkOrigin(traj_r_.partitionOf(info.publication_handle), r.msg.kind, r.msg.id);
    f(r);
  });
}

void DdsTransport::takeRecoverReplies(const OnTrajectory& f) {
  reply_r_.take([&](const mader_msgs_Trajectory& w, const dds_sample_info_t& info) {
    if (!info.valid_data) return;
    Received<TrajectorySample> r;
    r.reject = dds::decode(w, &r.msg);
    r.writer = info.publication_handle;
    // An answer relays another agent's trajectory: any authenticated agent may give one.
    if (pp_.secure() && r.reject == Reject::kNone &&
        dds::agentOfPartition(reply_r_.partitionOf(info.publication_handle)) < 0)
      r.reject = Reject::kForged;
    f(r);
  });
}

void DdsTransport::takeAcks(const OnAck& f) {
  ack_r_.take([&](const mader_msgs_Ack& w, const dds_sample_info_t& info) {
    if (!info.valid_data) return;
    Received<AckSample> r;
    r.reject = dds::decode(w, &r.msg);
    r.writer = info.publication_handle;
    if (pp_.secure() && r.reject == Reject::kNone) {
      const auto& part = ack_r_.partitionOf(info.publication_handle);
      r.reject = dds::checkOrigin(part, TrajectoryKind::kAgent, r.msg.from);
    }
    f(r);
  });
}

void DdsTransport::takeGoals(const OnGoal& f) {
  goal_r_.take([&](const mader_msgs_Goal& w, const dds_sample_info_t& info) {
    if (!info.valid_data) return;
    Received<GoalSample> r;
    r.reject = dds::decode(w, &r.msg);
    r.writer = info.publication_handle;
    // Secure mode: goals come from the goal tool's identity only.
    if (pp_.secure() && r.reject == Reject::kNone)
      r.reject = dds::checkFrom(goal_r_.partitionOf(info.publication_handle), dds::kGoalIdentity);
    f(r);
  });
}

void DdsTransport::takeRecoverRequests(const std::function<void(int)>& f) {
  recover_r_.take([&](const mader_msgs_Recover& w, const dds_sample_info_t& info) {
    if (!info.valid_data || w.id < 0 || w.id >= kMaxId) return;
    // Secure mode: agent k asks for its own trajectory only.
    if (pp_.secure() && dds::agentOfPartition(recover_r_.partitionOf(info.publication_handle)) != w.id)
      return;
    f(w.id);
  });
}

void DdsTransport::takeMaps(const std::function<void(const std::vector<uint8_t>&)>& f) {
  map_r_.take([&](const mader_msgs_StaticMap& w, const dds_sample_info_t& info) {
    if (!info.valid_data) return;
    // Secure mode: the static map comes from the obstacle process only.
    if (pp_.secure() &&
        dds::checkFrom(map_r_.partitionOf(info.publication_handle), dds::kObstaclesIdentity) !=
            Reject::kNone)
      return;
    f(std::vector<uint8_t>(w.data._buffer, w.data._buffer + w.data._length));
  });
}

}  // namespace mader::agent
