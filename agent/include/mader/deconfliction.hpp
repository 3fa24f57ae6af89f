// Asynchronous deconfliction (MADER paper section VI, docs/design.md#deconfliction): the store of
// other senders' trajectories, the check of a new plan against everything committed since the
// snapshot, and the recheck counter. Pure: the process layer adds the mutex and the threads.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <tuple>
#include <vector>

#include "mader/planner.hpp"
#include "mader/samples.hpp"
#include "mader/separator.hpp"

namespace mader {

// A received trajectory sample as the store keeps it.
struct StoredTrajectory : TrajectorySample {
  double recv = 0.0;  // reception time (simulation)
  // What the planner and the threat tests take of it.
  OtherTrajectory other() const { return OtherTrajectory{id, kind, traj, half_extent}; }
  long arrival = 0;    // value of the arrival counter when it was stored
};

class TrajectoryStore {
 public:
  enum class Insert { kStored, kOwn, kStale, kFull };

  explicit TrajectoryStore(int own_id, size_t capacity = 10000)
      : own_id_(own_id), capacity_(capacity) {}

  // Keeps the newest (by seq) trajectory per (kind, id, committed). A committed trajectory
  // also drops the sender's candidates with a lower seq (robust mode: each became committed or
  // was abandoned), and a candidate older than the sender's stored committed trajectory (one
  // that arrives late) is stale. The agent's own messages and stale ones are ignored. A silent
  // sender's trajectory is never dropped: after its end it holds its last point.
  //
  // A sender numbers every message it publishes, one more each time, and commits a candidate
  // as the very next message. So a newer candidate with the next seq says the held one was
  // abandoned, and it replaces it; one with a larger gap may follow the commit of the held one,
  // which this store lacks (its message lost), and the vehicle flies that commit's plan: the held
  // candidate is then kept as well (a constraint like any other) until a commit with a higher
  // seq arrives (docs/faults-design.md, "A commit that did not arrive").
  Insert insert(StoredTrajectory t);

  // Another agent's trajectory as a third agent relays it (to an agent that restarts: nobody
  // republishes for an agent that is down, and its vehicle rests where its last plan ended).
  // Kept beside the sender's own messages, never in their place, so that a relay cannot hide
  // what the sender itself published (a forged relay with a huge seq adds a constraint, and
  // takes none away); the newest relay per (id, committed) is kept until the sender's own
  // commit of that seq or later arrives, and one no newer than what the sender's own messages
  // brought is stale. kOwn for the own id and for anything but an agent's trajectory.
  Insert insertRelayed(StoredTrajectory t);

  // The stored trajectory of (kind, id, committed), or nullptr (for candidates: the newest).
  const StoredTrajectory* find(TrajectoryKind kind, int id, bool committed) const;

  // Incremented on every stored trajectory: the receiving side's "something arrived" flag.
  long arrivals() const { return arrivals_; }
  // The planner's constraints.
  std::vector<OtherTrajectory> snapshot() const;
  // Trajectories stored after the counter had value `count`.
  std::vector<StoredTrajectory> arrivedSince(long count) const;
  // Every stored trajectory of one kind (relayed ones and kept older candidates included).
  std::vector<StoredTrajectory> ofKind(TrajectoryKind kind) const;
  size_t size() const { return items_.size(); }

 private:
  // kind, id, committed, and 0 for the newest of each, or the seq of an older candidate kept
  // until its possible commit is held, or kRelayed for a relayed one (seqs stay below 2^63).
  using Key = std::tuple<int, int, bool, uint64_t>;
  static constexpr uint64_t kRelayed = ~uint64_t{0};
  int own_id_;
  size_t capacity_;
  long arrivals_ = 0;
  std::map<Key, StoredTrajectory> items_;
};

// True when every piece of `plan` is linearly separable (the LP of step 5, MINVO points of
// the piece against the enclosure of `other` over the piece's time span, inflated by both
// half-extents) from the other trajectory.
bool checkSeparated(const PiecewisePolynomial& plan, const Vec3& own_half_extent,
                    const StoredTrajectory& other, double gamma, SeparatorLP* lp);

enum class CommitDecision { kCommit, kCheckFailed, kRecheckFailed, kDelayCheckFailed, kAckMissing };
const char* toString(CommitDecision d);

// The check of a new plan (paper section VI): every trajectory of `newer` (those stored since
// the snapshot the plan was made from) that had arrived by `c_check`, the store's arrival
// counter when the check began, must be separated from the plan; what arrived later is the
// recheck's business. kCommit or kCheckFailed. The agent runs check and recheck
// (agent::checkAndRecheck, agent/runtime).
CommitDecision checkPlan(const PiecewisePolynomial& plan, const Vec3& own_half_extent,
                         double gamma, SeparatorLP* lp, long c_check,
                         const std::vector<StoredTrajectory>& newer);

// The recheck: fails if anything arrived since the check began (the receiving side's flag:
// the arrival counter moved from `c_check` to `c_now`).
inline CommitDecision recheck(long c_check, long c_now) {
  return c_now == c_check ? CommitDecision::kCommit : CommitDecision::kRecheckFailed;
}

// Robust mode's delay check (docs/faults-design.md, after RMADER), with the acknowledged
// commit: the candidate published at t_pub is checked against everything stored from then on
// (delayCheckTail) as it arrives, until t_end = t_pub + delta_DC. The waiting is the runtime's
// (agent::delayCheck, mader_agent/delay_check.hpp); these are its decisions at time t, once
// what arrived so far has passed. The verdict: kCommit when t >= t_end and every
// acknowledgement is in (`all_in`; always true without them), else kAckMissing when t >=
// t_deadline, else none (wait on).
std::optional<CommitDecision> delayCheckVerdict(double t, double t_end, double t_deadline,
                                                bool all_in);
// How long the wait before the next round at time t may be (s): up to the next of t_end and
// t_deadline, at most 5 ms.
double delayCheckPause(double t, double t_end, double t_deadline);

// Whether `traj` (holding its last point after its end) stays clear of every dynamic obstacle
// among `others` over [t0, t1]: checked as checkSeparated does, in windows of at most
// `window_s` (the obstacle's enclosure over a long window would be needlessly large).
// Conservative: a trajectory that is not clear may still not collide, never the reverse.
bool clearOfObstacles(const PiecewisePolynomial& traj, const Vec3& own_half_extent,
                      const std::vector<StoredTrajectory>& others, double t0, double t1,
                      double gamma, SeparatorLP* lp, double window_s = 0.25);

// The last step of the delay check: true when every trajectory in `arrived` is separated from
// the plan.
bool delayCheckTail(const PiecewisePolynomial& plan, const Vec3& own_half_extent, double gamma,
                    SeparatorLP* lp, const std::vector<StoredTrajectory>& arrived);

// The trajectory to commit at time t_pub: `current` restricted exactly to [t_pub, t_A]
// (t_A = plan.startTime()) followed by the plan. When t_pub >= t_A the plan alone is
// returned restricted to [t_pub, end].
PiecewisePolynomial joinAt(const PiecewisePolynomial& current, double t_pub,
                           const PiecewisePolynomial& plan);

// A trajectory that holds p over [t, t + duration].
PiecewisePolynomial holdTrajectory(const Vec3& p, double t, double duration = 1.0);

}  // namespace mader
