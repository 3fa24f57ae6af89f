#include "mader/deconfliction.hpp"

#include <algorithm>
#include <limits>

#include "mader/basis.hpp"
#include "mader/enclosure.hpp"

namespace mader {

TrajectoryStore::Insert TrajectoryStore::insert(StoredTrajectory t) {
  if (t.kind == TrajectoryKind::kAgent && t.id == own_id_) return Insert::kOwn;
  const int kind = static_cast<int>(t.kind);
  const Key key{kind, t.id, t.committed, 0};
  auto it = items_.find(key);
  if (it != items_.end() && t.seq <= it->second.seq) return Insert::kStale;
  if (!t.committed) {
    auto com = items_.find(Key{kind, t.id, true, 0});
    if (com != items_.end() && com->second.seq >= t.seq) return Insert::kStale;
  }
  // A held candidate that a gap in the seqs may have seen committed is kept (see the header).
  const bool keep_older = !t.committed && it != items_.end() &&
                          t.kind == TrajectoryKind::kAgent && t.seq > it->second.seq + 1;
  if ((it == items_.end() || keep_older) && items_.size() >= capacity_) return Insert::kFull;
  if (t.committed) {
    // Every candidate of the sender up to this seq (relayed ones included): committed (this or
    // an earlier commit) or abandoned.
    for (auto c = items_.lower_bound(Key{kind, t.id, false, 0});
         c != items_.end() && std::get<0>(c->first) == kind && std::get<1>(c->first) == t.id &&
         !std::get<2>(c->first);) {
      c = c->second.seq <= t.seq ? items_.erase(c) : std::next(c);
    }
    // A relayed commit that this one supersedes.
    auto relayed = items_.find(Key{kind, t.id, true, kRelayed});
    if (relayed != items_.end() && relayed->second.seq <= t.seq) items_.erase(relayed);
  } else if (keep_older) {
    const uint64_t s = it->second.seq;
    items_.emplace(Key{kind, t.id, false, s}, std::move(it->second));
  }
  t.arrival = ++arrivals_;
  items_[key] = std::move(t);
  return Insert::kStored;
}

TrajectoryStore::Insert TrajectoryStore::insertRelayed(StoredTrajectory t) {
  if (t.kind != TrajectoryKind::kAgent || t.id == own_id_) return Insert::kOwn;
  const int kind = static_cast<int>(t.kind);
  const auto direct = [&](bool committed) { return find(t.kind, t.id, committed); };
  const StoredTrajectory* own_commit = direct(true);
  if (own_commit != nullptr && own_commit->seq >= t.seq) return Insert::kStale;
  if (!t.committed) {
    const StoredTrajectory* own_candidate = direct(false);
    if (own_candidate != nullptr && own_candidate->seq >= t.seq) return Insert::kStale;
  }
  const Key key{kind, t.id, t.committed, kRelayed};
  auto it = items_.find(key);
  if (it != items_.end() && t.seq <= it->second.seq) return Insert::kStale;
  if (it == items_.end() && items_.size() >= capacity_) return Insert::kFull;
  t.arrival = ++arrivals_;
  items_[key] = std::move(t);
  return Insert::kStored;
}

const StoredTrajectory* TrajectoryStore::find(TrajectoryKind kind, int id,
                                              bool committed) const {
  auto it = items_.find(Key{static_cast<int>(kind), id, committed, 0});
  return it == items_.end() ? nullptr : &it->second;
}

std::vector<OtherTrajectory> TrajectoryStore::snapshot() const {
  std::vector<OtherTrajectory> out;
  out.reserve(items_.size());
  for (const auto& [key, s] : items_) out.push_back(s.other());
  return out;
}

std::vector<StoredTrajectory> TrajectoryStore::arrivedSince(long count) const {
  std::vector<StoredTrajectory> out;
  for (const auto& [key, s] : items_)
    if (s.arrival > count) out.push_back(s);
  return out;
}

std::vector<StoredTrajectory> TrajectoryStore::ofKind(TrajectoryKind kind) const {
  // Keys sort by kind first.
  const int k = static_cast<int>(kind);
  std::vector<StoredTrajectory> out;
  for (auto it = items_.lower_bound(Key{k, std::numeric_limits<int>::min(), false, 0});
       it != items_.end() && std::get<0>(it->first) == k; ++it)
    out.push_back(it->second);
  return out;
}

bool checkSeparated(const PiecewisePolynomial& plan, const Vec3& own_half_extent,
                    const StoredTrajectory& other, double gamma, SeparatorLP* lp) {
  const Vec3 inflate = own_half_extent + other.half_extent;
  for (int i = 0; i < plan.numSegments(); ++i) {
    const double ta = plan.times[i], tb = plan.times[i + 1];
    const Points3 C = other.kind == TrajectoryKind::kAgent
                          ? minvoEnclosure(other.traj, inflate, ta, tb)
                          : sampledEnclosure(other.traj, inflate, ta, tb, gamma);
    const Points3 V = cubicControlPoints(plan.coeffs[i], Basis::kMinvo);
    if (!lp->separate(C, V, nullptr)) return false;
  }
  // After its plan the agent rests at the end point until a later plan is committed: for
  // another agent, that rest must be clear of the rest of the other's trajectory too (both
  // are at rest once both have ended, so that is all time).
  if (other.kind == TrajectoryKind::kAgent) {
    const double tf = plan.endTime();
    const Points3 C = restEnclosure(other.traj, inflate, tf);
    Points3 V(3, 1);
    V.col(0) = plan.position(tf);
    if (!lp->separate(C, V, nullptr)) return false;
  }
  return true;
}

const char* toString(CommitDecision d) {
  switch (d) {
    case CommitDecision::kCommit: return "commit";
    case CommitDecision::kCheckFailed: return "check_failed";
    case CommitDecision::kRecheckFailed: return "recheck_failed";
    case CommitDecision::kDelayCheckFailed: return "delay_check_failed";
    case CommitDecision::kAckMissing: return "ack_missing";
  }
  return "unknown";
}

CommitDecision checkPlan(const PiecewisePolynomial& plan, const Vec3& own_half_extent,
                         double gamma, SeparatorLP* lp, long c_check,
                         const std::vector<StoredTrajectory>& newer) {
  for (const StoredTrajectory& s : newer) {
    if (s.arrival > c_check) continue;  // arrived during the check: the recheck's business
    if (!checkSeparated(plan, own_half_extent, s, gamma, lp)) return CommitDecision::kCheckFailed;
  }
  return CommitDecision::kCommit;
}

bool clearOfObstacles(const PiecewisePolynomial& traj, const Vec3& own_half_extent,
                      const std::vector<StoredTrajectory>& others, double t0, double t1,
                      double gamma, SeparatorLP* lp, double window_s) {
  window_s = std::max(window_s, 1e-3);
  for (double ta = t0; ta < t1 - 1e-9; ta += window_s) {
    const double tb = std::min(t1, ta + window_s);
    const PiecewisePolynomial w = traj.restricted(ta, tb);
    for (const StoredTrajectory& o : others) {
      if (o.kind != TrajectoryKind::kDynamicObstacle) continue;
      if (!checkSeparated(w, own_half_extent, o, gamma, lp)) return false;
    }
  }
  return true;
}

bool delayCheckTail(const PiecewisePolynomial& plan, const Vec3& own_half_extent, double gamma,
                    SeparatorLP* lp, const std::vector<StoredTrajectory>& arrived) {
  for (const StoredTrajectory& s : arrived)
    if (!checkSeparated(plan, own_half_extent, s, gamma, lp)) return false;
  return true;
}

std::optional<CommitDecision> delayCheckVerdict(double t, double t_end, double t_deadline,
                                                bool all_in) {
  if (t >= t_end && all_in) return CommitDecision::kCommit;
  if (t >= t_deadline) return CommitDecision::kAckMissing;
  return std::nullopt;
}

double delayCheckPause(double t, double t_end, double t_deadline) {
  const double next = t < t_end ? t_end : t_deadline;
  return std::max(0.0, std::min(next - t, 0.005));
}

PiecewisePolynomial joinAt(const PiecewisePolynomial& current, double t_pub,
                           const PiecewisePolynomial& plan) {
  const double t_a = plan.startTime();
  if (!(t_pub < t_a)) return plan.restricted(t_pub, plan.endTime());
  PiecewisePolynomial out = current.restricted(t_pub, t_a);
  out.times.pop_back();  // t_A is the plan's first breakpoint
  out.times.insert(out.times.end(), plan.times.begin(), plan.times.end());
  out.coeffs.insert(out.coeffs.end(), plan.coeffs.begin(), plan.coeffs.end());
  return out;
}

PiecewisePolynomial holdTrajectory(const Vec3& p, double t, double duration) {
  PiecewisePolynomial h;
  h.times = {t, t + duration};
  Mat34 c = Mat34::Zero();
  c.col(3) = p;
  h.coeffs = {c};
  return h;
}

}  // namespace mader
