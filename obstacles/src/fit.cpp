#include "mader_obstacles/fit.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace mader::obstacles {
namespace {

// Same arithmetic as PiecewisePolynomial::eval for position: receivers evaluate this.
Vec3 evalSegment(const Mat34& c, double ta, double h, double t) {
  const double u = (t - ta) / h;
  return c * Eigen::Vector4d(u * u * u, u * u, u, 1.0);
}

FitResult failure(std::string message) {
  FitResult r;
  r.error = std::move(message);
  return r;
}

}  // namespace

Mat34 hermiteCoeffs(const Vec3& p0, const Vec3& v0, const Vec3& p1, const Vec3& v1, double h) {
  const Vec3 m0 = h * v0, m1 = h * v1;  // d/du = h d/dt
  Mat34 c;
  c.col(0) = 2.0 * p0 + m0 - 2.0 * p1 + m1;
  c.col(1) = -3.0 * p0 - 2.0 * m0 + 3.0 * p1 - m1;
  c.col(2) = m0;
  c.col(3) = p0;
  return c;
}

// Error bound. On one segment [ta, tb] let e(t) = f(t) - H(t) per axis, f the motion and H its
// Hermite cubic, and let the samples be spaced delta = h / (N - 1) with both ends included.
// Between two adjacent samples s, s + delta, e differs from the straight line through
// e(s), e(s + delta) by at most delta^2 / 8 * sup |e''| (the linear-interpolation remainder
// e''(xi) / 2 (t - s)(t - s - delta)), and that line is bounded by the larger sampled |e|. So
//   |e(t)| <= max_samples |e| + delta^2 / 8 * (sup |f''| + sup |H''|),
// where sup |f''| is the motion's acceleration bound and H'' is linear in t, so its largest
// magnitude on the segment is at one of the ends. This is a proof, not a heuristic, given a
// valid acceleration bound. It was chosen over the first-order form delta / 2 * sup |f' - H'|
// because it is second order in delta. For a trefoil with s = 1 m and slower = 1.1 s fitted
// with h = 0.1 s and 50 samples per segment, the sampled error is 1.4e-5 m and the bound
// 2.2e-5 m (z axis); the first-order form, with sup |f' - H'| <= sup |f'| + sup |H'|, would add
// about 9e-3 m, hundreds of times the fit error, to every published obstacle. kEvalSlack is
// added for rounding.
FitResult fitHermite(const MotionFunctions& motion, const Vec3& half_extent, double t0,
                     double horizon, int segments, int samples_per_segment) {
  if (!motion.position || !motion.velocity) return failure("motion function is missing");
  if (!motion.acceleration_bound.allFinite() || (motion.acceleration_bound.array() < 0.0).any()) {
    return failure("acceleration bound must be finite and >= 0");
  }
  if (!half_extent.allFinite() || (half_extent.array() < 0.0).any()) {
    return failure("half-extent must be finite and >= 0");
  }
  if (!std::isfinite(t0)) return failure("fit start time is not finite");
  if (!std::isfinite(horizon) || !(horizon > 0.0)) return failure("fit horizon must be > 0");
  if (!std::isfinite(t0 + horizon)) return failure("fit end time is not finite");
  if (segments < 1 || segments > kMaxSegments) {
    std::ostringstream os;
    os << "fit segments must be in [1, " << kMaxSegments << "], got " << segments;
    return failure(os.str());
  }
  if (samples_per_segment < kMinSamplesPerSegment || samples_per_segment > kMaxSamplesPerSegment) {
    std::ostringstream os;
    os << "samples per segment must be in [" << kMinSamplesPerSegment << ", "
       << kMaxSamplesPerSegment << "], got " << samples_per_segment;
    return failure(os.str());
  }

  FitResult r;
  PiecewisePolynomial& traj = r.trajectory;
  traj.times.resize(segments + 1);
  for (int i = 0; i < segments; ++i) traj.times[i] = t0 + horizon * i / segments;
  traj.times[segments] = t0 + horizon;
  for (int i = 0; i < segments; ++i) {
    if (!(traj.times[i + 1] > traj.times[i])) {
      return failure("fit breakpoints are not strictly increasing (horizon too short for t0)");
    }
  }

  std::vector<Vec3> p(segments + 1), v(segments + 1);
  for (int i = 0; i <= segments; ++i) {
    p[i] = motion.position(traj.times[i]);
    v[i] = motion.velocity(traj.times[i]);
    if (!p[i].allFinite() || !v[i].allFinite()) return failure("motion value is not finite");
  }
  traj.coeffs.resize(segments);
  for (int i = 0; i < segments; ++i) {
    traj.coeffs[i] =
        hermiteCoeffs(p[i], v[i], p[i + 1], v[i + 1], traj.times[i + 1] - traj.times[i]);
  }
  if (std::string e = traj.validate(); !e.empty()) return failure("fit trajectory: " + e);

  const int n = samples_per_segment;
  for (int i = 0; i < segments; ++i) {
    const double ta = traj.times[i], tb = traj.times[i + 1], h = tb - ta;
    const Mat34& c = traj.coeffs[i];
    Vec3 sampled = Vec3::Zero();
    for (int j = 0; j < n; ++j) {
      const double t = j == n - 1 ? tb : ta + h * j / (n - 1);
      const Vec3 f = j == 0 ? p[i] : j == n - 1 ? p[i + 1] : motion.position(t);
      if (!f.allFinite()) return failure("motion value is not finite");
      sampled = sampled.cwiseMax((f - evalSegment(c, ta, h, t)).cwiseAbs());
    }
    // H''(t) = (6 a u + 2 b) / h^2 at u = 0 and u = 1.
    const Vec3 hpp0 = (2.0 * c.col(1) / (h * h)).cwiseAbs();
    const Vec3 hpp1 = ((6.0 * c.col(0) + 2.0 * c.col(1)) / (h * h)).cwiseAbs();
    const double delta = h / (n - 1);
    const Vec3 between = (delta * delta / 8.0) * (motion.acceleration_bound + hpp0.cwiseMax(hpp1));
    r.sampled_error = r.sampled_error.cwiseMax(sampled);
    r.max_error = r.max_error.cwiseMax(sampled + between + Vec3::Constant(kEvalSlack));
  }
  if (!r.max_error.allFinite()) return failure("fit error bound is not finite");
  r.inflated_half_extent = half_extent + r.max_error;
  return r;
}

FitResult fitPrediction(const sim::Model& m, double t0, double horizon, int segments,
                        int samples_per_segment) {
  if (std::string e = m.validate(); !e.empty()) return failure(e);
  MotionFunctions f;
  f.position = [&m](double t) { return m.position(t); };
  f.velocity = [&m](double t) { return m.velocity(t); };
  f.acceleration_bound = m.accelerationBound();
  return fitHermite(f, m.half_extent, t0, horizon, segments, samples_per_segment);
}

}  // namespace mader::obstacles
