#include "mader_dds/wire.hpp"

#include <cmath>

namespace mader::dds {

const mader_msgs_Trajectory& TrajectoryEncoder::encode(const TrajectorySample& m) {
  times_ = m.traj.times;
  coeffs_ = flatCoeffs(m.traj);
  wire_.id = m.id;
  wire_.kind = static_cast<uint8_t>(m.kind);
  wire_.committed = m.committed;
  wire_.seq = m.seq;
  wire_.stamp = m.stamp;
  for (int k = 0; k < 3; ++k) wire_.half_extent[k] = m.half_extent[k];
  wire_.times._buffer = times_.data();
  wire_.times._length = wire_.times._maximum = static_cast<uint32_t>(times_.size());
  wire_.times._release = false;
  wire_.coeffs._buffer = coeffs_.data();
  wire_.coeffs._length = wire_.coeffs._maximum = static_cast<uint32_t>(coeffs_.size());
  wire_.coeffs._release = false;
  return wire_;
}

namespace {
bool finite3(const double* v) { return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]); }
}  // namespace

Reject decode(const mader_msgs_Trajectory& w, TrajectorySample* out) {
  if (w.kind != static_cast<uint8_t>(TrajectoryKind::kAgent) &&
      w.kind != static_cast<uint8_t>(TrajectoryKind::kDynamicObstacle)) {
    return Reject::kBadKind;
  }
  const Reject r = checkTrajectory(w.id, w.seq, w.stamp, w.half_extent, w.times._buffer,
                                   w.times._length, w.coeffs._buffer, w.coeffs._length);
  if (r != Reject::kNone) return r;
  out->id = w.id;
  out->kind = static_cast<TrajectoryKind>(w.kind);
  out->committed = w.committed;
  out->seq = w.seq;
  out->stamp = w.stamp;
  out->half_extent = Vec3(w.half_extent[0], w.half_extent[1], w.half_extent[2]);
  setFromFlat(w.times._buffer, w.times._length, w.coeffs._buffer, &out->traj);
  return Reject::kNone;
}

mader_msgs_AgentState encode(const StateSample& m) {
  mader_msgs_AgentState w{};
  w.id = m.id;
  w.t = m.t;
  for (int k = 0; k < 3; ++k) {
    w.p[k] = m.p[k];
    w.v[k] = m.v[k];
    w.a[k] = m.a[k];
    w.target[k] = m.goal[k];
  }
  w.status = m.status;
  return w;
}

Reject decode(const mader_msgs_AgentState& w, StateSample* out) {
  if (w.id < 0 || w.id >= kMaxId) return Reject::kBadId;
  if (!std::isfinite(w.t) || !finite3(w.p) || !finite3(w.v) || !finite3(w.a) || !finite3(w.target)) {
    return Reject::kNonFinite;
  }
  out->id = w.id;
  out->t = w.t;
  out->p = Vec3(w.p[0], w.p[1], w.p[2]);
  out->v = Vec3(w.v[0], w.v[1], w.v[2]);
  out->a = Vec3(w.a[0], w.a[1], w.a[2]);
  out->goal = Vec3(w.target[0], w.target[1], w.target[2]);
  out->status = w.status;
  return Reject::kNone;
}

mader_msgs_Goal encode(const GoalSample& m) {
  mader_msgs_Goal w{};
  w.id = m.id;
  w.seq = m.seq;
  for (int k = 0; k < 3; ++k) w.target[k] = m.goal[k];
  return w;
}

Reject decode(const mader_msgs_Goal& w, GoalSample* out) {
  if (w.id < 0 || w.id >= kMaxId) return Reject::kBadId;
  if (!finite3(w.target)) return Reject::kNonFinite;
  out->id = w.id;
  out->seq = w.seq;
  out->goal = Vec3(w.target[0], w.target[1], w.target[2]);
  return Reject::kNone;
}

mader_msgs_Ack encode(const AckSample& m) {
  mader_msgs_Ack w{};
  w.from = m.from;
  w.to = m.to;
  w.seq = m.seq;
  w.committed_seq = m.committed_seq;
  return w;
}

Reject decode(const mader_msgs_Ack& w, AckSample* out) {
  if (w.from < 0 || w.from >= kMaxId || w.to < 0 || w.to >= kMaxId || w.from == w.to || w.seq == 0)
    return Reject::kBadId;
  if (w.seq > kMaxSeq || w.committed_seq > kMaxSeq) return Reject::kTooLarge;
  out->from = w.from;
  out->to = w.to;
  out->seq = w.seq;
  out->committed_seq = w.committed_seq;
  return Reject::kNone;
}

std::string agentIdentity(int id) { return "agent" + std::to_string(id); }

std::string originPartition(TrajectoryKind kind, int id) {
  return kind == TrajectoryKind::kAgent ? agentIdentity(id) : std::string(kObstaclesIdentity);
}

int agentOfPartition(const std::optional<std::string>& partition) {
  if (!partition || partition->size() < 6 || partition->size() > 11 ||
      partition->compare(0, 5, "agent") != 0)
    return -1;
  int id = 0;
  for (size_t i = 5; i < partition->size(); ++i) {
    const char c = (*partition)[i];
    if (c < '0' || c > '9') return -1;
    id = 10 * id + (c - '0');
  }
  // The form agentIdentity writes: no leading zero, below kMaxId.
  if (id >= kMaxId || *partition != agentIdentity(id)) return -1;
  return id;
}

Reject checkFrom(const std::optional<std::string>& partition, const char* identity) {
  return partition && *partition == identity ? Reject::kNone : Reject::kForged;
}

Reject checkOrigin(const std::optional<std::string>& partition, TrajectoryKind kind, int id) {
  return partition && *partition == originPartition(kind, id) ? Reject::kNone : Reject::kForged;
}

mader_msgs_PlannerStats encode(const StatsMsg& m) {
  mader_msgs_PlannerStats w{};
  w.id = m.id;
  w.iteration = m.iteration;
  w.t = m.t;
  w.search_ms = m.search_ms;
  w.opt_ms = m.opt_ms;
  w.check_ms = m.check_ms;
  w.total_ms = m.total_ms;
  w.cpu_ms = m.cpu_ms;
  w.delta_t = m.delta_t;
  w.outcome = m.outcome;
  w.rejected = m.rejected;
  w.late = m.late;
  w.fault_handed = m.fault_handed;
  w.fault_dropped = m.fault_dropped;
  w.fault_delayed = m.fault_delayed;
  w.fault_duplicated = m.fault_duplicated;
  w.mode = m.mode;
  return w;
}

Reject decode(const mader_msgs_PlannerStats& w, StatsMsg* out) {
  if (w.id < 0 || w.id >= kMaxId) return Reject::kBadId;
  for (double v : {w.t, w.search_ms, w.opt_ms, w.check_ms, w.total_ms, w.cpu_ms, w.delta_t})
    if (!std::isfinite(v)) return Reject::kNonFinite;
  if (w.outcome > mader_msgs_OUTCOME_ESCAPE_REJECTED || w.mode > 1) return Reject::kBadKind;
  out->id = w.id;
  out->iteration = w.iteration;
  out->t = w.t;
  out->search_ms = w.search_ms;
  out->opt_ms = w.opt_ms;
  out->check_ms = w.check_ms;
  out->total_ms = w.total_ms;
  out->cpu_ms = w.cpu_ms;
  out->delta_t = w.delta_t;
  out->outcome = w.outcome;
  out->rejected = w.rejected;
  out->late = w.late;
  out->fault_handed = w.fault_handed;
  out->fault_dropped = w.fault_dropped;
  out->fault_delayed = w.fault_delayed;
  out->fault_duplicated = w.fault_duplicated;
  out->mode = w.mode;
  return Reject::kNone;
}

const char* outcomeName(uint8_t o) {
  switch (o) {
    case mader_msgs_OUTCOME_COMMITTED: return "committed";
    case mader_msgs_OUTCOME_SEARCH_FAILED: return "search_failed";
    case mader_msgs_OUTCOME_OPTIMIZER_INFEASIBLE: return "optimizer_infeasible";
    case mader_msgs_OUTCOME_DEADLINE: return "deadline";
    case mader_msgs_OUTCOME_CHECK_FAILED: return "check_failed";
    case mader_msgs_OUTCOME_RECHECK_FAILED: return "recheck_failed";
    case mader_msgs_OUTCOME_OVER_BUDGET: return "over_budget";
    case mader_msgs_OUTCOME_INVALID: return "invalid";
    case mader_msgs_OUTCOME_DELAY_CHECK_FAILED: return "delay_check_failed";
    case mader_msgs_OUTCOME_ACK_MISSING: return "ack_missing";
    case mader_msgs_OUTCOME_EMERGENCY_COMMIT: return "emergency_commit";
    case mader_msgs_OUTCOME_ESCAPE_COMMITTED: return "escape_committed";
    case mader_msgs_OUTCOME_ESCAPE_NONE: return "escape_none";
    case mader_msgs_OUTCOME_ESCAPE_REJECTED: return "escape_rejected";
  }
  return "unknown";
}

}  // namespace mader::dds
