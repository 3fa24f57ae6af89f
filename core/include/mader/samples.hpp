// What the processes say to each other, in core types (docs/design.md, "Wire format"): the
// trajectory sample (one type for committed trajectories, candidates and obstacle
// predictions), the agent state, a goal, robust mode's acknowledgement and one iteration's
// figures; the limits a received sample must respect, the reasons one is refused and the
// checks of a receiver (timing, trust on first use of sender ids). The DDS wire types
// (idl/mader_msgs.idl) are converted to and from these in one file, broker-free/src/wire.cpp.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "mader/piecewise.hpp"
#include "mader/types.hpp"

namespace mader {

// Who sends a trajectory: an agent or a dynamic obstacle (separate id spaces). The values are
// the wire's.
enum class TrajectoryKind : uint8_t { kAgent = 0, kDynamicObstacle = 1 };

// Limits on what a received sample may contain.
inline constexpr int kMaxSampleSegments = 2000;
inline constexpr int kMaxId = 1000000;
inline constexpr double kMaxAbsTime = 1e7;  // s
// Sequence numbers above this are refused: no sender gets near it (one message per ms would
// take 290 million years), and one near 2^64 would let the counter of whoever takes it as the
// last one used wrap round to 0.
inline constexpr uint64_t kMaxSeq = uint64_t{1} << 63;
inline constexpr double kMaxAbsCoeff = 1e6;      // m
inline constexpr double kMaxHalfExtent = 100.0;  // m

// One trajectory as a sender publishes it: key (id, kind, committed).
struct TrajectorySample {
  int id = 0;
  TrajectoryKind kind = TrajectoryKind::kAgent;
  bool committed = true;  // false: a candidate (robust mode)
  uint64_t seq = 0;       // per-sender sequence number
  double stamp = 0.0;     // publication time (simulation s)
  Vec3 half_extent = Vec3::Zero();
  PiecewisePolynomial traj;
};

// Agent state.
struct StateSample {
  int id = 0;
  double t = 0.0;
  Vec3 p = Vec3::Zero(), v = Vec3::Zero(), a = Vec3::Zero(), goal = Vec3::Zero();
  uint8_t status = 0;
};

struct GoalSample {
  int id = 0;
  uint64_t seq = 0;
  Vec3 goal = Vec3::Zero();
};

// Robust mode's acknowledgement: agent `from` holds candidate `seq` of agent `to`, and its own
// last committed trajectory is its message `committed_seq` (0: none yet).
struct AckSample {
  int from = 0, to = 0;
  uint64_t seq = 0;
  uint64_t committed_seq = 0;
};

// What one replanning iteration measured: the runtime's statistics (agent::IterationStats) and
// the wire's StatsMsg share these and differ only in how they say the outcome and the mode.
struct IterationFigures {
  int id = 0;
  uint64_t iteration = 0;
  double t = 0.0;
  double search_ms = 0.0, opt_ms = 0.0, check_ms = 0.0, total_ms = 0.0, delta_t = 0.0;
  // CPU time of the planning thread over the same span as total_ms (ms).
  double cpu_ms = 0.0;
  uint32_t rejected = 0;
  uint32_t late = 0, fault_handed = 0, fault_dropped = 0, fault_delayed = 0, fault_duplicated = 0;
};

enum class Reject : int {
  kNone = 0,
  kNonFinite,     // NaN or inf anywhere
  kBadTimes,      // non-increasing breakpoints
  kBadSizes,      // coeffs.size() != 12 * segments, no segment
  kTooLarge,      // more than kMaxSampleSegments, or absurd magnitudes
  kBadKind,
  kBadId,
  kBadHalfExtent,
  kOutOfTime,     // stamp far from the receiver's clock, or a trajectory not starting at its stamp
  kForged,        // an agent id claimed by a second live writer
  kCount
};
const char* toString(Reject r);

// Counts rejected samples by reason.
struct RejectCounters {
  std::array<uint64_t, static_cast<int>(Reject::kCount)> counts{};
  void add(Reject r) { ++counts[static_cast<int>(r)]; }
  uint64_t total() const;
  std::string summary() const;  // "non_finite=2 bad_times=1" (empty when none)
};

// The checks of a trajectory's contents, in this order, on its flat form: `times` (nt
// breakpoints) and `coeffs` (nc values, coeffs[12 i + 4 k + 0..3] = a, b, c, d of piece i on
// axis k): id in [0, kMaxId), finite stamp and half-extents, |stamp| <= kMaxAbsTime and seq <=
// kMaxSeq, half-extents in [0, kMaxHalfExtent], 1 to kMaxSampleSegments segments, exactly 12
// coefficients each, finite, strictly increasing times within kMaxAbsTime, finite coefficients
// within kMaxAbsCoeff. The kind is the caller's to check (its wire value may be anything).
Reject checkTrajectory(int id, uint64_t seq, double stamp, const double half_extent[3],
                       const double* times, uint32_t nt, const double* coeffs, uint32_t nc);
// The flat form of traj.coeffs that checkTrajectory reads (the wire's layout).
std::vector<double> flatCoeffs(const PiecewisePolynomial& traj);
// Sets traj from the flat form (nt breakpoints, 12 (nt - 1) coefficients).
void setFromFlat(const double* times, uint32_t nt, const double* coeffs, PiecewisePolynomial* traj);

// Plausibility in time of a trajectory received at `now` (simulation s): a stamp at most
// kMaxStampLead ahead of the receiver's clock, and, for an agent, a trajectory that starts
// within kMaxStartSkew of its stamp (a sender publishes from its publication time on). There
// is no limit on age: the durable history legitimately holds trajectories published long ago
// (an agent parked at its goal, a crashed one).
inline constexpr double kMaxStampLead = 5.0;  // s
inline constexpr double kMaxStartSkew = 1.0;  // s
Reject checkTiming(const TrajectorySample& m, double now);

// Trust on first use for sender ids: the first writer (DDS publication handle) heard for a
// (kind, id) owns it; a sample under that id from another writer is forged, unless the owner
// is no longer alive (a crashed and restarted agent comes back with a new writer).
class SenderBinding {
 public:
  // `alive(h)`: whether writer h is still matched.
  template <typename Alive>
  bool accept(TrajectoryKind kind, int id, uint64_t writer, Alive&& alive) {
    const uint64_t key = (static_cast<uint64_t>(kind) << 32) | static_cast<uint32_t>(id);
    for (auto& [k, w] : owners_) {
      if (k != key) continue;
      if (w == writer) return true;
      if (alive(w)) {
        ++forged_;
        return false;
      }
      w = writer;  // the owner is gone: the id passes to its successor
      ++rebound_;
      return true;
    }
    owners_.emplace_back(key, writer);
    return true;
  }
  // The writer that owns (kind, id), 0 when none has claimed it.
  uint64_t owner(TrajectoryKind kind, int id) const {
    const uint64_t key = (static_cast<uint64_t>(kind) << 32) | static_cast<uint32_t>(id);
    for (const auto& [k, w] : owners_)
      if (k == key) return w;
    return 0;
  }
  uint64_t forged() const { return forged_; }
  uint64_t rebound() const { return rebound_; }

 private:
  std::vector<std::pair<uint64_t, uint64_t>> owners_;
  uint64_t forged_ = 0, rebound_ = 0;
};

// What a receiver checks of a sample that is new to it (not a copy of what it holds): its
// timing, then that its writer owns its id. kNone when it is admitted.
template <typename Alive>
Reject admit(const TrajectorySample& m, double now, uint64_t writer, SenderBinding* binding,
             Alive&& alive) {
  const Reject r = checkTiming(m, now);
  if (r != Reject::kNone) return r;
  return binding->accept(m.kind, m.id, writer, alive) ? Reject::kNone : Reject::kForged;
}

}  // namespace mader
