// The one place where wire types (generated from idl/mader_msgs.idl) and core types meet.
// Every received sample is validated here; a bad one is rejected with a reason and counted,
// never used.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "mader/piecewise.hpp"
#include "mader/types.hpp"
#include "mader_msgs.h"

namespace mader::dds {

enum class Kind : uint8_t { kAgent = 0, kDynamicObstacle = 1 };

// Limits on what a received trajectory may contain.
inline constexpr int kMaxSegments = 2000;
inline constexpr int kMaxId = 1000000;
inline constexpr double kMaxAbsTime = 1e7;       // s
// Sequence numbers above this are refused: no sender gets near it (one message per ms would
// take 290 million years), and one near 2^64 would let the counter of whoever takes it as the
// last one used wrap round to 0.
inline constexpr uint64_t kMaxSeq = uint64_t{1} << 63;
inline constexpr double kMaxAbsCoeff = 1e6;      // m
inline constexpr double kMaxHalfExtent = 100.0;  // m

struct TrajectoryMsg {
  int id = 0;
  Kind kind = Kind::kAgent;
  bool committed = true;
  uint64_t seq = 0;
  double stamp = 0.0;
  Vec3 half_extent = Vec3::Zero();
  PiecewisePolynomial traj;
};

enum class Reject : int {
  kNone = 0,
  kNonFinite,     // NaN or inf anywhere
  kBadTimes,      // non-increasing breakpoints
  kBadSizes,      // coeffs.size() != 12 * segments, no segment
  kTooLarge,      // more than kMaxSegments, or absurd magnitudes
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

// Encoding keeps its own buffers: the returned wire struct points into them and stays valid
// until the next call.
class TrajectoryEncoder {
 public:
  const mader_msgs_Trajectory& encode(const TrajectoryMsg& m);

 private:
  mader_msgs_Trajectory wire_{};
  std::vector<double> times_, coeffs_;
};

Reject decode(const mader_msgs_Trajectory& w, TrajectoryMsg* out);

// Plausibility in time of a decoded trajectory received at `now` (simulation s): a stamp at
// most kMaxStampLead ahead of the receiver's clock, and, for an agent, a trajectory that
// starts within kMaxStartSkew of its stamp (a sender publishes from its publication time on).
// There is no limit on age: the durable history legitimately holds trajectories published
// long ago (an agent parked at its goal, a crashed one).
inline constexpr double kMaxStampLead = 5.0;   // s
inline constexpr double kMaxStartSkew = 1.0;   // s
Reject checkTiming(const TrajectoryMsg& m, double now);

// Trust on first use for sender ids: the first writer (DDS publication handle) heard for a
// (kind, id) owns it; a sample under that id from another writer is forged, unless the owner
// is no longer alive (a crashed and restarted agent comes back with a new writer).
class SenderBinding {
 public:
  // `alive(h)`: whether writer h is still matched.
  template <typename Alive>
  bool accept(Kind kind, int id, uint64_t writer, Alive&& alive) {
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
  uint64_t owner(Kind kind, int id) const {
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
Reject admit(const TrajectoryMsg& m, double now, uint64_t writer, SenderBinding* binding,
             Alive&& alive) {
  const Reject r = checkTiming(m, now);
  if (r != Reject::kNone) return r;
  return binding->accept(m.kind, m.id, writer, alive) ? Reject::kNone : Reject::kForged;
}

// Secure mode (docs/security.md): a writer's DDS partition names the identity that holds it, and
// the permissions (signed by the project CA) let an identity publish in its own partition only.
// So the sample of agent 7 is the one whose writer publishes in "agent7", a dynamic obstacle's
// one whose writer publishes in "obstacles".
inline constexpr const char* kObstaclesIdentity = "obstacles";  // mader-obstacles
inline constexpr const char* kGoalIdentity = "goal";            // mader-goal
inline constexpr const char* kMonitorIdentity = "monitor";      // mader-monitor
inline constexpr const char* kHostileIdentity = "hostile";      // mader-hostile's own
std::string agentIdentity(int id);  // "agent7"
std::string originPartition(Kind kind, int id);
// The agent whose partition this is ("agent7": 7), -1 for any other (std::nullopt included).
int agentOfPartition(const std::optional<std::string>& partition);
// kNone when the partition is exactly `identity`'s, kForged otherwise.
Reject checkFrom(const std::optional<std::string>& partition, const char* identity);
// kNone when a sample claiming (kind, id) may come from a writer in `partition` (std::nullopt:
// a writer no longer known, or in several partitions), kForged otherwise.
Reject checkOrigin(const std::optional<std::string>& partition, Kind kind, int id);

// Agent state.
struct StateMsg {
  int id = 0;
  double t = 0.0;
  Vec3 p = Vec3::Zero(), v = Vec3::Zero(), a = Vec3::Zero(), goal = Vec3::Zero();
  uint8_t status = 0;
};
mader_msgs_AgentState encode(const StateMsg& m);
Reject decode(const mader_msgs_AgentState& w, StateMsg* out);

struct GoalMsg {
  int id = 0;
  uint64_t seq = 0;
  Vec3 goal = Vec3::Zero();
};
mader_msgs_Goal encode(const GoalMsg& m);
Reject decode(const mader_msgs_Goal& w, GoalMsg* out);

// Robust mode's acknowledgement: agent `from` holds candidate `seq` of agent `to`, and its own
// last committed trajectory is its message `committed_seq` (0: none yet).
struct AckMsg {
  int from = 0, to = 0;
  uint64_t seq = 0;
  uint64_t committed_seq = 0;
};
mader_msgs_Ack encode(const AckMsg& m);
// Ids out of range, an acknowledgement of oneself and seq 0 (never published) are kBadId.
Reject decode(const mader_msgs_Ack& w, AckMsg* out);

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

struct StatsMsg : IterationFigures {
  uint8_t outcome = 0;
  uint8_t mode = 0;  // 0 mader, 1 robust
};
mader_msgs_PlannerStats encode(const StatsMsg& m);
Reject decode(const mader_msgs_PlannerStats& w, StatsMsg* out);
const char* outcomeName(uint8_t outcome);

}  // namespace mader::dds
