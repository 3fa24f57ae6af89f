// The agent's own trajectory messages on their way out: sequence numbers, the outgoing fault
// shim, and republishing (the last committed trajectory and the pending candidate are sent
// again, unchanged, every `republish` seconds for receivers that lost them). Not locked by
// itself: the Inbox owns it and every call comes under the Inbox's lock.
#pragma once

#include <optional>

#include "mader_agent/agent_config.hpp"
#include "mader_agent/transport.hpp"
#include "mader_agent/vehicle_memory.hpp"
#include "mader_sim/fault_shim.hpp"

namespace mader::agent {

class Outbox {
 public:
  Outbox(const AgentConfig& config, Transport* transport);

  // Publishes `traj` as the own committed trajectory or as the candidate (robust mode),
  // stamped `stamp`, at simulation time `now`; returns its seq. A committed trajectory
  // replaces the pending candidate.
  uint64_t publish(const PiecewisePolynomial& traj, bool committed, double stamp, double now);
  // The pending candidate was abandoned: it is no longer republished (the others that have it
  // keep it as a constraint until the next commit, which is only conservative).
  void dropCandidate() { pending_candidate_.reset(); }
  // Writes what the outgoing shim held until `now`, and republishes when that is due.
  void release(double now);
  double nextRelease() const;

  uint64_t seq() const { return seq_; }
  // The seq of the last committed trajectory (0 before the first).
  uint64_t lastCommittedSeq() const { return last_committed_ ? last_committed_->seq : 0; }
  const std::optional<TrajectorySample>& lastCommitted() const { return last_committed_; }
  const std::optional<TrajectorySample>& pendingCandidate() const { return pending_candidate_; }
  // After a restart: go on from the own last committed trajectory; what comes next is newer
  // than it and than `seen_seq`, the highest seq of the own messages seen anywhere.
  void resume(const TrajectorySample& own_last, uint64_t seen_seq = 0);
  const sim::FaultShim& shim() const { return shim_; }
  // The first failure to write the vehicle's memory (empty: none), and how many there were.
  const std::string& memoryError() const { return memory_error_; }
  long memoryErrors() const { return memory_errors_; }

 private:
  void send(const TrajectorySample& m, double now);

  int id_;
  std::optional<VehicleMemoryWriter> memory_;
  std::string memory_error_;
  long memory_errors_ = 0;
  Vec3 half_extent_;
  double republish_;
  Transport* transport_;
  sim::FaultShim shim_;
  sim::DelayQueue<TrajectorySample> queue_;
  uint64_t seq_ = 0;
  std::optional<TrajectorySample> last_committed_, pending_candidate_;
  double next_republish_ = -1.0;  // set on the first release()
};

}  // namespace mader::agent
