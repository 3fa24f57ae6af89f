// Predictions of obstacle motion as exact piecewise cubic polynomials (the wire form), with a
// per-axis bound on the fit error that is folded into the published half-extents.
#pragma once

#include <functional>
#include <string>

#include "mader/piecewise.hpp"
#include "mader/types.hpp"
#include "mader_sim/models.hpp"

namespace mader::obstacles {

inline constexpr int kMaxSegments = 10000;
inline constexpr int kMinSamplesPerSegment = 50;
inline constexpr int kMaxSamplesPerSegment = 100000;
// Allowance (m) for floating-point error in evaluating the model and the polynomial. Both are
// evaluated to within a few ulps of their magnitude; 1e-9 m covers coordinates up to ~1e5 m.
inline constexpr double kEvalSlack = 1e-9;

struct FitResult {
  std::string error;  // empty on success; otherwise the other fields are default
  PiecewisePolynomial trajectory;
  // Largest |model_k(t) - trajectory_k(t)| seen on the samples (m).
  Vec3 sampled_error = Vec3::Zero();
  // Per-axis bound on |model_k(t) - trajectory_k(t)| for every t in [t0, t0 + horizon] (m):
  // the sampled error plus the between-samples term described in fit.cpp.
  Vec3 max_error = Vec3::Zero();
  // half_extent + max_error: a box of these half-extents centred on the prediction contains
  // the true box at every t in [t0, t0 + horizon]. After t0 + horizon the polynomial holds
  // still and says nothing about the obstacle; publishers must refresh before then.
  Vec3 inflated_half_extent = Vec3::Zero();

  bool ok() const { return error.empty(); }
};

// A motion given by exact position and velocity (m, m/s) and a per-axis bound on
// |acceleration_k(t)| (m/s^2) valid over the fitted window.
struct MotionFunctions {
  std::function<Vec3(double)> position;
  std::function<Vec3(double)> velocity;
  Vec3 acceleration_bound = Vec3::Zero();
};

// Cubic Hermite interpolant on an interval of length h > 0, in the wire form: columns a, b, c,
// d of a u^3 + b u^2 + c u + d, u in [0, 1], matching p0, v0 at u = 0 and p1, v1 at u = 1
// (velocities in m/s, i.e. d/dt, not d/du).
Mat34 hermiteCoeffs(const Vec3& p0, const Vec3& v0, const Vec3& p1, const Vec3& v1, double h);

// Fits [t0, t0 + horizon] with `segments` equal segments, each the cubic Hermite interpolant of
// the motion's position and velocity at the segment ends (so the fit is C1), and bounds the
// error from `samples_per_segment` samples per segment (ends included). Returns an error for
// segments outside [1, kMaxSegments], samples outside [kMinSamplesPerSegment,
// kMaxSamplesPerSegment], non-finite t0, horizon <= 0 or non-finite, breakpoints that are not
// strictly increasing in floating point, missing functions, negative or non-finite bounds or
// half-extents, and non-finite motion values.
FitResult fitHermite(const MotionFunctions& motion, const Vec3& half_extent, double t0,
                     double horizon, int segments, int samples_per_segment = kMinSamplesPerSegment);

// fitHermite over a validated model, with the model's own acceleration bound.
FitResult fitPrediction(const sim::Model& m, double t0, double horizon, int segments,
                        int samples_per_segment = kMinSamplesPerSegment);

}  // namespace mader::obstacles
