// The receiving side of an agent and the state its threads share, under one lock: decoding
// results, admission (timing, writer binding), dedupe, partitions and the incoming fault
// shims, the trajectory store, acknowledgements (sent and received), relays for restarted
// agents, goals, the static map, and the flight (committed trajectory, goal, status). The
// Outbox lives under the same lock, so that a commit and what arrives are ordered.
//
// Every public method takes the lock; Guard holds it for a sequence of steps that must see
// one state (the commit under the recheck). No thread, no clock of its own: times are passed
// in, the transport is injected.
#pragma once

#include <memory>
#include <mutex>
#include <optional>
#include <vector>

#include "mader/commit_ack.hpp"
#include "mader/deconfliction.hpp"
#include "mader_agent/agent_config.hpp"
#include "mader_agent/outbox.hpp"
#include "mader_agent/recovery.hpp"
#include "mader_agent/transport.hpp"

namespace octomap {
class OcTree;
}

namespace mader::agent {

// Counters for the iteration statistics.
struct InboxCounters {
  uint64_t rejected = 0;   // samples rejected (malformed, forged, out of time), by any reason
  uint64_t late = 0;       // agent messages stored more than delta_DC after their stamp
  uint64_t cut = 0;        // messages dropped by a partition
  uint64_t acks_sent = 0, acks_rejected = 0;
  size_t ack_members = 0;  // peers known to run the acknowledged commit
  uint64_t relays_stored = 0;  // other agents' trajectories stored from relays (recovery)
  uint64_t fault_handed = 0, fault_dropped = 0, fault_delayed = 0, fault_duplicated = 0;
};

class Inbox {
 public:
  // The agent starts holding `start` from time t0 on.
  Inbox(const AgentConfig& config, Transport* transport, double t0);
  ~Inbox();
  Inbox(const Inbox&) = delete;
  Inbox& operator=(const Inbox&) = delete;

  // --- the receiving thread --------------------------------------------------------------
  // One pass: takes everything the transport has, at simulation time `now`, and releases what
  // is due (delayed deliveries, acknowledgements, the own outgoing messages, republishing).
  void pump(double now);
  // The next time something held is due (+infinity when nothing is).
  double nextRelease() const;
  void onTrajectory(const Received<TrajectorySample>& r, double now);
  void onAck(const Received<AckSample>& r, double now);
  void onRecoverRequest(int id);
  void onRecoverReply(const Received<TrajectorySample>& r, double now);
  void onGoal(const Received<GoalSample>& r);
  void onMap(const std::vector<uint8_t>& bytes);
  void release(double now);

  // --- the state publisher ------------------------------------------------------------------
  // The state at simulation time t, from the committed trajectory (perfect tracking).
  StateSample stateAt(double t, Status* status) const;
  void setStatus(Status s);

  // --- the replanning thread ----------------------------------------------------------------
  class Guard {
   public:
    const TrajectoryStore& store() const { return in_->store_; }
    Outbox& outbox() { return in_->outbox_; }
    const PiecewisePolynomial& committed() const { return in_->committed_; }
    void setCommitted(PiecewisePolynomial t) { in_->committed_ = std::move(t); }
    const Vec3& goal() const { return in_->goal_; }
    Status status() const { return in_->status_; }
    void setStatus(Status s) { in_->status_ = s; }
    // The static map's occupied boxes near p (empty without a map).
    std::vector<Box> boxesNear(const Vec3& p, double reach, size_t max_boxes) const;
    bool hasMap() const { return in_->map_ != nullptr; }
    // Counts the maps received with a content different from the one before (0: none yet).
    uint64_t mapVersion() const { return in_->map_version_; }
    // Whether every live peer has acknowledged the own message `seq` (robust mode), counting
    // an acknowledgement only once the acknowledger's committed trajectory it names is held.
    bool acknowledged(uint64_t seq) const;
    std::vector<int> missingAcknowledgements(uint64_t seq) const;
    // One line per live peer whose acknowledgement of `seq` is missing (or does not count
    // yet), with what is held of it: its acknowledgement, the committed seq that names, the
    // committed seq of it in the store, and which of its writers is alive (--trace-acks).
    std::string ackWaitReport(uint64_t seq) const;
    InboxCounters counters() const;
    std::string rejectSummary() const { return in_->rejects_.summary(); }
    std::string faultInSummary() const { return in_->shim_in_.summary(); }
    // Recovery: the procedure in recovery.hpp drives these.
    Recovery& recovery() { return in_->recovery_; }
    // Installs the recovered trajectory: committed, and the outbox goes on after its seq and
    // after `seen_seq`.
    void resume(const TrajectorySample& own_last, uint64_t seen_seq = 0);

   private:
    friend class Inbox;
    explicit Guard(Inbox* in) : in_(in), lock_(in->mu_) {}
    Inbox* in_;
    std::unique_lock<std::mutex> lock_;
  };
  Guard lock() { return Guard(this); }

 private:
  bool partitioned(int from, double now) const;
  void sendAck(int to, uint64_t seq);
  bool ackAlive(int peer) const;
  bool holdsCommitted(int peer, uint64_t committed_seq) const;

  const AgentConfig& c_;
  Transport* transport_;
  mutable std::mutex mu_;
  TrajectoryStore store_;
  RejectCounters rejects_;
  SenderBinding binding_;      // which writer owns which id (trajectories)
  SenderBinding ack_binding_;  // ... on the acknowledgement topic
  sim::FaultShim shim_in_, shim_obst_, shim_ack_;
  sim::DelayQueue<StoredTrajectory> in_queue_;
  sim::DelayQueue<AckSample> ack_queue_;
  AckTracker acks_;
  uint64_t late_ = 0, cut_ = 0, acks_sent_ = 0, acks_rejected_ = 0;
  uint64_t relays_stored_ = 0;  // other agents' trajectories relayed while recovering
  Outbox outbox_;
  Recovery recovery_;
  PiecewisePolynomial committed_;
  Vec3 goal_;
  Status status_ = Status::kFlying;
  std::unique_ptr<octomap::OcTree> map_;
  uint64_t map_version_ = 0;
  size_t map_hash_ = 0;
};

}  // namespace mader::agent
