// The one place where wire types (generated from idl/mader_msgs.idl) and core types meet.
// Every received sample is validated here; a bad one is rejected with a reason and counted,
// never used.
#pragma once

#include <array>
#include <cstdint>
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

struct StatsMsg {
  int id = 0;
  uint64_t iteration = 0;
  double t = 0.0;
  double search_ms = 0.0, opt_ms = 0.0, check_ms = 0.0, total_ms = 0.0, delta_t = 0.0;
  uint8_t outcome = 0;
  uint32_t rejected = 0;
};
mader_msgs_PlannerStats encode(const StatsMsg& m);
Reject decode(const mader_msgs_PlannerStats& w, StatsMsg* out);
const char* outcomeName(uint8_t outcome);

}  // namespace mader::dds
