// Independent safety checks by dense sampling: box overlap against moving boxes, and velocity
// and acceleration limits. Deliberately free of the planner's machinery (no MINVO, no hulls, no
// LPs), so that it can check the planner.
//
// This is the project's reference ("oracle") for the dense collision check: every sample, every
// box, nothing pruned. The benchmark and the tests use it. The monitor's metrics
// (monitor/src/metrics.cpp) are the one other dense checker, kept separate on purpose: they
// check all pairs of a whole run with pruning by bounds, caches and event refinement for speed,
// and their contract, "the same result as checking every sample", is tested against this one
// (monitor_metrics_test). Sharing code with them would make that test compare the pruning with
// itself. Anything else that needs a dense check uses this one; see docs/runtime.md.
#pragma once

#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "mader/piecewise.hpp"
#include "mader/types.hpp"

namespace mader::verify {

inline constexpr double kDefaultStep = 1e-3;         // (s)
inline constexpr long long kMaxSamples = 100000000;  // per check

// An axis-aligned box whose centre follows `position` (m, at time t in s).
struct MovingBox {
  std::function<Vec3(double)> position;
  Vec3 half_extent = Vec3::Zero();
};

// A box that does not move.
MovingBox staticBox(const Box& box);
// A box that follows a trajectory (copied; it holds still outside its time range).
MovingBox trajectoryBox(PiecewisePolynomial traj, const Vec3& half_extent);

// A maximal run of consecutive samples at which the own box overlaps others[index].
struct OverlapRun {
  int index = -1;
  double first_time = std::numeric_limits<double>::quiet_NaN();
  double last_time = std::numeric_limits<double>::quiet_NaN();
};

struct CollisionReport {
  std::string error;  // empty when the inputs were valid; otherwise nothing else is meaningful
  bool collision = false;
  // The first sample time with an overlap and the lowest index among the boxes overlapping
  // then; NaN and -1 without a collision.
  double first_collision_time = std::numeric_limits<double>::quiet_NaN();
  int first_collision_index = -1;
  // min over samples and boxes of max over axes |delta_k| / (h_a,k + h_b,k): >= 1 means no
  // overlap, < 1 means overlap. +inf when there is no other box. Where the minimum occurs:
  double safety_ratio = std::numeric_limits<double>::infinity();
  double safety_ratio_time = std::numeric_limits<double>::quiet_NaN();
  int safety_ratio_index = -1;
  long long num_samples = 0;
  // Every overlap run, ordered by its first sample, then by index.
  std::vector<OverlapRun> overlaps;

  bool ok() const { return error.empty(); }
};

// Samples [t_begin, t_end] uniformly with spacing <= step, both ends included, and tests the
// box of half-extents own_half_extent centred on traj against every box in `others`. Boxes
// overlap when |delta_k| < h_a,k + h_b,k on all three axes. Errors: invalid traj, non-finite
// or reversed window, step <= 0 or more than kMaxSamples samples, non-finite or negative
// half-extents, a pair whose half-extent sum is 0 on some axis, a missing position function,
// and non-finite positions.
CollisionReport checkCollisions(const PiecewisePolynomial& traj, const Vec3& own_half_extent,
                                const std::vector<MovingBox>& others, double t_begin, double t_end,
                                double step = kDefaultStep);
// The same for an own box that follows any motion (for example a path flown by an agent). Errors
// as above, with a missing or non-finite own position in place of an invalid traj.
CollisionReport checkCollisions(const MovingBox& own, const std::vector<MovingBox>& others,
                                double t_begin, double t_end, double step = kDefaultStep);

struct WorkspaceReport {
  std::string error;    // empty when the inputs were valid
  bool inside = false;  // the box is inside the workspace at every sample (boundaries inclusive)
  // The largest distance by which the box passes a bounded face (<= 0 when inside; -inf when no
  // face is bounded), when, and which face (0..5: -x, +x, -y, +y, -z, +z; -1 when none).
  double max_depth = -std::numeric_limits<double>::infinity();
  double max_depth_time = std::numeric_limits<double>::quiet_NaN();
  int face = -1;
  double min_z = std::numeric_limits<double>::infinity();  // lowest centre z sampled
  long long samples_outside = 0;
  long long num_samples = 0;
};

// Samples [t_begin, t_end] as checkCollisions does and tests the box of `own` against each
// bounded face of the workspace, axis by axis. Errors: the window and step as above, a missing
// own position or a non-finite one, non-finite or negative half-extents, an invalid workspace.
WorkspaceReport checkWorkspace(const MovingBox& own, const Workspace& workspace, double t_begin,
                               double t_end, double step = kDefaultStep);

struct LimitReport {
  std::string error;                     // empty when the inputs were valid
  bool ok = false;                       // both ratios <= 1 + tol
  Vec3 max_velocity = Vec3::Zero();      // max |v_k| (m/s)
  Vec3 max_acceleration = Vec3::Zero();  // max |a_k| (m/s^2)
  double velocity_ratio = 0.0;           // max over axes of max_velocity_k / v_max_k
  double acceleration_ratio = 0.0;       // max over axes of max_acceleration_k / a_max_k
  double velocity_ratio_time = std::numeric_limits<double>::quiet_NaN();
  double acceleration_ratio_time = std::numeric_limits<double>::quiet_NaN();
};

// Samples as checkCollisions does, and in addition evaluates the one-sided limits at every
// breakpoint inside the window (so a jump in acceleration at a breakpoint is seen from the
// side where it is larger; acceleration is linear on a segment, so its maximum is then exact).
// Outside [t_0, t_m] the trajectory holds still (zero velocity and acceleration). Errors: as above,
// plus v_max or a_max not finite and > 0 on every axis, tol negative or not finite.
LimitReport checkLimits(const PiecewisePolynomial& traj, const Vec3& v_max, const Vec3& a_max,
                        double t_begin, double t_end, double step = kDefaultStep,
                        double tol = 1e-6);

}  // namespace mader::verify
