#include "mader_agent/outbox.hpp"

#include <algorithm>
#include <limits>

namespace mader::agent {

Outbox::Outbox(const AgentConfig& c, Transport* transport)
    : id_(c.id),
      half_extent_(c.planner.half_extent),
      republish_(c.republish),
      transport_(transport),
      shim_(c.fault_out, sim::deriveSeed(c.fault_seed, c.id, 2)) {
  if (!c.vehicle_file.empty()) memory_.emplace(c.vehicle_file, /*fresh=*/!c.recover);
}

void Outbox::send(const TrajectorySample& m, double now) {
  if (shim_.spec().none()) {
    transport_->writeTrajectory(m);
    return;
  }
  for (double t : shim_.schedule(now)) queue_.push(t, m);
}

uint64_t Outbox::publish(const PiecewisePolynomial& traj, bool committed, double stamp,
                         double now) {
  TrajectorySample m;
  m.id = id_;
  m.kind = TrajectoryKind::kAgent;
  m.committed = committed;
  m.seq = ++seq_;
  m.stamp = stamp;
  m.half_extent = half_extent_;
  m.traj = traj;
  // The vehicle's memory first, then the message: a process killed in between leaves a memory
  // that is ahead of what was sent (the restarted agent republishes it), never behind, so its
  // last seq covers every seq that went out.
  const std::optional<TrajectorySample>& flies = committed ? std::optional<TrajectorySample>(m)
                                                             : last_committed_;
  if (memory_ && flies) {
    const std::string e = memory_->write(VehicleMemory{*flies, seq_});
    if (!e.empty() && memory_errors_++ == 0) memory_error_ = e;
  }
  send(m, now);
  if (committed) {
    last_committed_ = std::move(m);
    pending_candidate_.reset();
  } else {
    pending_candidate_ = std::move(m);
  }
  return seq_;
}

void Outbox::release(double now) {
  queue_.popReady(now, [&](TrajectorySample m) { transport_->writeTrajectory(m); });
  if (republish_ <= 0) return;
  if (next_republish_ < 0) next_republish_ = now + republish_;
  if (now < next_republish_) return;
  next_republish_ = now + republish_;
  if (last_committed_) send(*last_committed_, now);
  if (pending_candidate_) send(*pending_candidate_, now);
}

double Outbox::nextRelease() const {
  double t = queue_.nextRelease();
  if (republish_ > 0 && next_republish_ >= 0) t = std::min(t, next_republish_);
  return t;
}

void Outbox::resume(const TrajectorySample& own_last, uint64_t seen_seq) {
  seq_ = std::max({seq_, own_last.seq, seen_seq});
  last_committed_ = own_last;
  pending_candidate_.reset();
}

}  // namespace mader::agent
