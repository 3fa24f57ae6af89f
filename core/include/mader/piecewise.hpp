// Exact piecewise cubic polynomials over absolute times: the form that goes on the wire.
//
// Breakpoints t_0 < ... < t_m; on [t_i, t_{i+1}] and per axis
// p(t) = a u^3 + b u^2 + c u + d, u = (t - t_i) / (t_{i+1} - t_i). coeffs[i] holds the
// columns a, b, c, d (3x4). Before t_0 the trajectory holds p(t_0) and after t_m it holds
// p(t_m), with zero velocity and acceleration (a finished trajectory holds still forever).
#pragma once

#include <string>
#include <vector>

#include "mader/polynomial.hpp"
#include "mader/types.hpp"

namespace mader {

struct PiecewisePolynomial {
  std::vector<double> times;
  std::vector<Mat34> coeffs;

  int numSegments() const { return static_cast<int>(coeffs.size()); }
  double startTime() const { return times.front(); }
  double endTime() const { return times.back(); }

  // Empty string when well formed: at least one segment, times.size() == coeffs.size() + 1,
  // strictly increasing finite times, finite coefficients.
  std::string validate() const;

  // Segment index containing t (clamped to [0, numSegments() - 1]).
  int segmentAt(double t) const;

  // deriv 0..3: position, velocity, acceleration, jerk. Holds outside [t_0, t_m].
  Vec3 eval(double t, int deriv = 0) const;
  Vec3 position(double t) const { return eval(t, 0); }
  Vec3 velocity(double t) const { return eval(t, 1); }
  Vec3 acceleration(double t) const { return eval(t, 2); }

  // The same curve restricted to [ta, tb] (clamped into [t_0, t_m]), re-expressed exactly:
  // segments cut at ta and tb are re-parametrized. Requires ta < tb after clamping;
  // returns a single hold segment of length (tb - ta) when the window lies wholly
  // outside [t_0, t_m].
  PiecewisePolynomial restricted(double ta, double tb) const;
};

// The row w with coeffs * w = d^deriv/dt^deriv of coeffs [u^3 u^2 u 1]^T at u, for a segment of
// duration h (u = (t - t_i) / h); deriv 0..3, zero for any other. Every evaluator of the wire
// form (PiecewisePolynomial::eval, the B-spline, the monitor's flown path) uses it, so they
// agree to the bit.
inline Eigen::Vector4d cubicWeights(double u, double h, int deriv) {
  Eigen::Vector4d w;
  switch (deriv) {
    case 0: w << u * u * u, u * u, u, 1.0; break;
    case 1: w << 3.0 * u * u / h, 2.0 * u / h, 1.0 / h, 0.0; break;
    case 2: w << 6.0 * u / (h * h), 2.0 / (h * h), 0.0, 0.0; break;
    case 3: w << 6.0 / (h * h * h), 0.0, 0.0, 0.0; break;
    default: w.setZero();
  }
  return w;
}

// Axis k (0..2) of a segment's cubic, coeffs [u^3 u^2 u 1]^T, as a polynomial in u.
inline Polynomial segmentAxis(const Mat34& coeffs, int k) {
  Polynomial p;
  p.deg = 3;
  p.c = {coeffs(k, 3), coeffs(k, 2), coeffs(k, 1), coeffs(k, 0), 0.0, 0.0, 0.0};
  return p;
}

// Coefficients of the cubic p restricted to u in [u0, u1] and re-parametrized on [0, 1]:
// returns C' with C' [s^3 s^2 s 1]^T = C [u^3 u^2 u 1]^T, u = u0 + (u1 - u0) s.
Mat34 reparametrizeCubic(const Mat34& coeffs, double u0, double u1);

}  // namespace mader
