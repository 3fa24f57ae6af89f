// Clamped uniform cubic B-splines.
//
// n + 1 = num_pol + 3 control points q_0..q_n; knots t_0 = t_1 = t_2 = t_3 = t_in,
// t_{3+j} = t_in + j dt, t_{num_pol+3} = ... = t_{num_pol+6} = t_f. Interval j (0-based,
// 0 <= j < num_pol) spans [t_{3+j}, t_{4+j}].
#pragma once

#include <vector>

#include "mader/piecewise.hpp"
#include "mader/types.hpp"

namespace mader {

class ClampedBSpline {
 public:
  ClampedBSpline() = default;
  // Requires q.size() >= 4 and dt > 0 (checked by the caller; see isValid()).
  ClampedBSpline(double t_in, double dt, std::vector<Vec3> q);

  bool isValid() const;
  int numIntervals() const { return static_cast<int>(q_.size()) - 3; }
  int numControlPoints() const { return static_cast<int>(q_.size()); }
  double startTime() const { return t_in_; }
  double endTime() const { return t_in_ + dt_ * numIntervals(); }
  double dt() const { return dt_; }
  // Knot t_i, 0 <= i <= n + 4.
  double knot(int i) const;
  const std::vector<Vec3>& controlPoints() const { return q_; }

  // Direct de Boor evaluation (independent of the interval matrices). deriv 0..3.
  // Outside [t_in, t_f] the value at the nearest end is returned (derivatives too).
  Vec3 evalDeBoor(double t, int deriv = 0) const;
  // Evaluation through the interval matrices A_bs(j).
  Vec3 eval(double t, int deriv = 0) const;
  int intervalAt(double t) const;

  // Q_j = [q_j .. q_{j+3}].
  Mat34 intervalControlPoints(int j) const;
  // B-spline velocity control points v_k = 3 (q_{k+1} - q_k) / (t_{k+4} - t_{k+1}), k = 0..n-1.
  std::vector<Vec3> velocityControlPoints() const;
  // Acceleration control points a_k = 2 (v_{k+1} - v_k) / (t_{k+4} - t_{k+2}), k = 0..n-2.
  std::vector<Vec3> accelerationControlPoints() const;
  // Control points of interval j in basis b (position: 3x4, velocity: 3x3).
  Mat34 positionControlPoints(int j, Basis b) const;
  Mat33 velocityControlPoints(int j, Basis b) const;
  // Power coefficients of interval j: columns a, b, c, d with u = (t - t_{3+j}) / dt.
  Mat34 intervalCoefficients(int j) const;

  // The exact piecewise-polynomial form (one segment per interval).
  PiecewisePolynomial toPiecewise() const;

 private:
  double t_in_ = 0.0;
  double dt_ = 0.0;
  std::vector<Vec3> q_;
};

// q_0, q_1, q_2 of a clamped uniform cubic spline with knot spacing dt that starts with
// position p, velocity v and acceleration a. Valid for num_pol >= 2 (with one interval
// t_5 = t_f and the acceleration relation differs).
void initialControlPoints(const Vec3& p, const Vec3& v, const Vec3& a, double dt, Vec3* q0,
                          Vec3* q1, Vec3* q2);

}  // namespace mader
