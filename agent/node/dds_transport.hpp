// The agent's transport over Cyclone DDS: the topics of docs/runtime.md with their QoS, decoding
// and validation of every sample at the edge (broker-free/src/wire.cpp), and the mapping of the
// runtime's enums to the wire constants.
#pragma once

#include <mutex>

#include "mader_agent/transport.hpp"
#include "mader_dds/dds.hpp"
#include "mader_dds/wire.hpp"

namespace mader::agent {

uint8_t toWire(Outcome o);
uint8_t toWire(Status s);

class DdsTransport : public Transport {
 public:
  // With security enabled (docs/security.md), every trajectory and acknowledgement is taken
  // only from the writer in the partition of the id it claims (otherwise it is passed on as
  // forged); answers to a recover request are taken from any agent's partition.
  explicit DdsTransport(uint32_t domain, const dds::Security& security = {});

  void writeTrajectory(const TrajectorySample& m) override;
  void writeAck(const AckSample& m) override;
  void writeState(const StateSample& m, Status status) override;
  void writeStats(const IterationStats& s) override;
  void writeRecoverRequest(int id, uint64_t nonce) override;
  void writeRecoverReply(const TrajectorySample& m) override;
  void wait(double wall_s) override;
  void takeTrajectories(const OnTrajectory& f) override;
  void takeAcks(const OnAck& f) override;
  void takeGoals(const OnGoal& f) override;
  void takeRecoverRequests(const std::function<void(int)>& f) override;
  void takeRecoverReplies(const OnTrajectory& f) override;
  void takeMaps(const std::function<void(const std::vector<uint8_t>&)>& f) override;
  bool trajectoryWriterAlive(uint64_t writer) override { return traj_r_.writerAlive(writer); }
  bool ackWriterAlive(uint64_t writer) override { return ack_r_.writerAlive(writer); }
  uint64_t ownTrajectoryWriter() override { return own_writer_; }

 private:
  struct Qoses {
    Qoses();
    dds::Qos durable, state, reliable, ack;
  };
  dds::Participant pp_;
  Qoses q_;
  dds::Writer<mader_msgs_Trajectory> traj_w_;
  dds::Reader<mader_msgs_Trajectory> traj_r_;
  dds::Writer<mader_msgs_AgentState> state_w_;
  dds::Writer<mader_msgs_PlannerStats> stats_w_;
  dds::Reader<mader_msgs_Goal> goal_r_;
  dds::Reader<mader_msgs_StaticMap> map_r_;
  dds::Writer<mader_msgs_Recover> recover_w_;
  dds::Reader<mader_msgs_Recover> recover_r_;
  dds::Writer<mader_msgs_Trajectory> reply_w_;
  dds::Reader<mader_msgs_Trajectory> reply_r_;
  dds::Writer<mader_msgs_Ack> ack_w_;
  dds::Reader<mader_msgs_Ack> ack_r_;
  dds::WaitSet ws_;
  std::mutex enc_mu_;  // the encoder's buffers (trajectories are written from two threads)
  dds::TrajectoryEncoder enc_;
  dds_instance_handle_t own_writer_ = 0;
};

}  // namespace mader::agent
