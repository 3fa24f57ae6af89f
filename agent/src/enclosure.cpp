#include "mader/enclosure.hpp"

#include <algorithm>
#include <cmath>

#include "mader/basis.hpp"
#include "mader/hull.hpp"

namespace mader {

namespace {
// The candidates are exact but may include a few non-vertices; Qhull removes them when the
// set is large enough for the saved LP rows to pay for the hull.
Points3 reduce(Points3 candidates) {
  constexpr Eigen::Index kHullAbove = 64;
  return candidates.cols() > kHullAbove ? convexHullVertices(candidates) : candidates;
}
}  // namespace

Points3 sampledEnclosure(const PiecewisePolynomial& traj, const Vec3& inflate, double ta,
                         double tb, double gamma) {
  // At most kMaxSteps samples: beyond that the step grows (the chord bound stays exact).
  constexpr double kMaxSteps = 1000.0;
  const int steps = static_cast<int>(std::clamp(std::ceil((tb - ta) / gamma - 1e-9), 1.0, kMaxSteps));
  const double h = (tb - ta) / steps;
  Points3 samples(3, steps + 1);
  for (int k = 0; k <= steps; ++k) samples.col(k) = traj.position(k == steps ? tb : ta + k * h);
  // p'' is linear on every piece, so its per-axis maximum magnitude over [ta, tb] is attained
  // at ta, tb or a breakpoint in between.
  Vec3 acc_max = traj.acceleration(ta).cwiseAbs().cwiseMax(traj.acceleration(tb).cwiseAbs());
  const int i0 = traj.segmentAt(ta), i1 = traj.segmentAt(tb);
  for (int i = i0; i <= i1; ++i) {
    const double t0 = traj.times[i], t1 = traj.times[i + 1];
    const double h_i = t1 - t0;
    const Mat34& c = traj.coeffs[i];
    // One-sided accelerations at both ends of the piece, clipped to the window.
    const double s0 = std::max(ta, t0), s1 = std::min(tb, t1);
    if (s0 > s1) continue;  // the window lies in a hold segment beyond this piece
    for (double t : {s0, s1}) {
      const double u = (t - t0) / h_i;
      const Vec3 a = (6.0 * u * c.col(0) + 2.0 * c.col(1)) / (h_i * h_i);
      acc_max = acc_max.cwiseMax(a.cwiseAbs());
    }
  }
  const Vec3 chord = acc_max * (h * h / 8.0);
  return reduce(inflatedCandidates(samples, inflate + chord));
}

Points3 minvoEnclosure(const PiecewisePolynomial& traj, const Vec3& inflate, double ta, double tb) {
  const PiecewisePolynomial part = traj.restricted(ta, tb);
  Points3 pts(3, 4 * part.numSegments());
  for (int i = 0; i < part.numSegments(); ++i) {
    pts.middleCols<4>(4 * i) = cubicControlPoints(part.coeffs[i], Basis::kMinvo);
  }
  return reduce(inflatedCandidates(pts, inflate));
}

void trajectoryBounds(const PiecewisePolynomial& traj, double ta, double tb, Vec3* lo, Vec3* hi,
                      Vec3* acc) {
  // The positions held before the first and after the last breakpoint are pieces' ends.
  Vec3 a = traj.position(ta), b = a;
  Vec3 am = Vec3::Zero();
  const Vec3 pb = traj.position(tb);
  a = a.cwiseMin(pb);
  b = b.cwiseMax(pb);
  const int i0 = traj.segmentAt(ta), i1 = traj.segmentAt(tb);
  for (int i = i0; i <= i1; ++i) {
    if (traj.times[i + 1] < ta || traj.times[i] > tb) continue;  // holds, seen above
    const Mat34& c = traj.coeffs[i];  // a u^3 + b u^2 + c u + d
    const Vec3 b0 = c.col(3), b1 = b0 + c.col(2) / 3.0,
               b2 = b0 + 2.0 * c.col(2) / 3.0 + c.col(1) / 3.0,
               b3 = c.col(0) + c.col(1) + c.col(2) + c.col(3);
    for (const Vec3& q : {b0, b1, b2, b3}) {
      a = a.cwiseMin(q);
      b = b.cwiseMax(q);
    }
    const double h = traj.times[i + 1] - traj.times[i];
    const Vec3 a0 = (2.0 * c.col(1)).cwiseAbs(), a1 = (6.0 * c.col(0) + 2.0 * c.col(1)).cwiseAbs();
    am = am.cwiseMax(a0.cwiseMax(a1) / (h * h));
  }
  *lo = a;
  *hi = b;
  if (acc != nullptr) *acc = am;
}

Points3 boxEnclosure(const Box& box, const Vec3& own_half_extent) {
  Points3 c(3, 1);
  c.col(0) = box.center;
  return inflateByBox(c, box.half_extent + own_half_extent);
}

Points3 restEnclosure(const PiecewisePolynomial& traj, const Vec3& inflate, double tf) {
  return minvoEnclosure(traj, inflate, tf, std::max(tf + 1e-3, traj.endTime()));
}

}  // namespace mader
