#include "mader/bspline.hpp"

#include <algorithm>
#include <cmath>

#include "mader/basis.hpp"

namespace mader {

ClampedBSpline::ClampedBSpline(double t_in, double dt, std::vector<Vec3> q)
    : t_in_(t_in), dt_(dt), q_(std::move(q)) {}

bool ClampedBSpline::isValid() const {
  if (q_.size() < 4 || !(dt_ > 0.0) || !std::isfinite(dt_) || !std::isfinite(t_in_)) return false;
  for (const Vec3& p : q_)
    if (!p.allFinite()) return false;
  return true;
}

double ClampedBSpline::knot(int i) const {
  const int m = numIntervals();
  const int k = std::clamp(i - 3, 0, m);
  return k == m ? endTime() : t_in_ + dt_ * k;
}

int ClampedBSpline::intervalAt(double t) const {
  const int m = numIntervals();
  const int j = static_cast<int>(std::floor((t - t_in_) / dt_));
  return std::clamp(j, 0, m - 1);
}

namespace {

// De Boor's algorithm for a spline of degree p with knots K and control points P; span s
// with K[s] <= t < K[s+1].
Vec3 deBoor(int p, const std::vector<double>& K, const std::vector<Vec3>& P, double t) {
  const int ncp = static_cast<int>(P.size());
  int s = p;
  while (s < ncp - 1 && !(t < K[s + 1])) ++s;
  std::vector<Vec3> d(p + 1);
  for (int j = 0; j <= p; ++j) d[j] = P[j + s - p];
  for (int r = 1; r <= p; ++r) {
    for (int j = p; j >= r; --j) {
      const int i = j + s - p;
      const double den = K[i + p - r + 1] - K[i];
      const double alpha = den > 0.0 ? (t - K[i]) / den : 0.0;
      d[j] = (1.0 - alpha) * d[j - 1] + alpha * d[j];
    }
  }
  return d[p];
}

}  // namespace

Vec3 ClampedBSpline::evalDeBoor(double t, int deriv) const {
  t = std::clamp(t, startTime(), endTime());
  const int n = numControlPoints() - 1;
  std::vector<double> K(n + 5);
  for (int i = 0; i <= n + 4; ++i) K[i] = knot(i);
  std::vector<Vec3> P = q_;
  int p = 3;
  for (int d = 0; d < deriv; ++d) {
    if (p == 0) return Vec3::Zero();
    std::vector<Vec3> D(P.size() - 1);
    for (size_t i = 0; i + 1 < P.size(); ++i) {
      D[i] = p * (P[i + 1] - P[i]) / (K[i + p + 1] - K[i + 1]);
    }
    P = std::move(D);
    K = std::vector<double>(K.begin() + 1, K.end() - 1);
    --p;
  }
  return deBoor(p, K, P, t);
}

Mat34 ClampedBSpline::intervalControlPoints(int j) const {
  Mat34 Q;
  for (int k = 0; k < 4; ++k) Q.col(k) = q_[j + k];
  return Q;
}

Mat34 ClampedBSpline::intervalCoefficients(int j) const {
  return intervalControlPoints(j) * clampedPositionMatrix(numIntervals(), j);
}

Vec3 ClampedBSpline::eval(double t, int deriv) const {
  t = std::clamp(t, startTime(), endTime());
  const int j = intervalAt(t);
  const double u = (t - (t_in_ + j * dt_)) / dt_;
  return intervalCoefficients(j) * cubicWeights(u, dt_, deriv);
}

std::vector<Vec3> ClampedBSpline::velocityControlPoints() const {
  const int n = numControlPoints() - 1;
  std::vector<Vec3> v(n);
  for (int k = 0; k < n; ++k) v[k] = 3.0 * (q_[k + 1] - q_[k]) / (knot(k + 4) - knot(k + 1));
  return v;
}

std::vector<Vec3> ClampedBSpline::accelerationControlPoints() const {
  const std::vector<Vec3> v = velocityControlPoints();
  const int n = numControlPoints() - 1;
  std::vector<Vec3> a(n - 1);
  for (int k = 0; k + 1 < n; ++k) a[k] = 2.0 * (v[k + 1] - v[k]) / (knot(k + 4) - knot(k + 2));
  return a;
}

Mat34 ClampedBSpline::positionControlPoints(int j, Basis b) const {
  return intervalControlPoints(j) * positionConversion(b, numIntervals(), j);
}

Mat33 ClampedBSpline::velocityControlPoints(int j, Basis b) const {
  const std::vector<Vec3> v = velocityControlPoints();
  Mat33 V;
  for (int k = 0; k < 3; ++k) V.col(k) = v[j + k];
  return V * velocityConversion(b, numIntervals(), j);
}

PiecewisePolynomial ClampedBSpline::toPiecewise() const {
  PiecewisePolynomial pp;
  const int m = numIntervals();
  pp.times.resize(m + 1);
  pp.coeffs.resize(m);
  for (int j = 0; j <= m; ++j) pp.times[j] = j == m ? endTime() : t_in_ + j * dt_;
  for (int j = 0; j < m; ++j) pp.coeffs[j] = intervalCoefficients(j);
  return pp;
}

void initialControlPoints(const Vec3& p, const Vec3& v, const Vec3& a, double dt, Vec3* q0,
                          Vec3* q1, Vec3* q2) {
  // v0 = 3 (q1 - q0) / dt;  a0 = 2 (v1 - v0) / dt;  v1 = 3 (q2 - q1) / (2 dt).
  *q0 = p;
  *q1 = p + v * dt / 3.0;
  const Vec3 v1 = v + a * dt / 2.0;
  *q2 = *q1 + v1 * (2.0 * dt / 3.0);
}

}  // namespace mader
