// Shared helpers for the planner tests: seed and count of randomized cases (from the
// environment), random vectors, a brute-force inside-convex-hull oracle, a reference
// Cox-de Boor B-spline evaluator and random piecewise cubics. Everything here is
// written from the definitions, independently of the library's implementation. A test file
// that uses these helpers can put its tests in namespace mader::test to name them unqualified.
#pragma once

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <random>
#include <vector>

#include "mader/piecewise.hpp"
#include "mader/types.hpp"

namespace mader::test {

// Seed of the randomized cases: MADER_TEST_SEED, or a fixed default.
inline unsigned testSeed() {
  const char* s = std::getenv("MADER_TEST_SEED");
  return s != nullptr ? static_cast<unsigned>(std::strtoul(s, nullptr, 10)) : 20240611u;
}

// Number of randomized cases: MADER_TEST_COUNT, or `fallback` (kept small so that CI is fast).
inline int testCount(int fallback) {
  const char* s = std::getenv("MADER_TEST_COUNT");
  const int n = s != nullptr ? std::atoi(s) : 0;
  return n > 0 ? n : fallback;
}

// A generator per test, so that tests stay reproducible when run alone.
inline std::mt19937 makeRng(unsigned salt) { return std::mt19937(testSeed() * 2654435761u + salt); }

inline double uniform(std::mt19937& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}

inline Vec3 randomVec3(std::mt19937& rng, double lo = -1.0, double hi = 1.0) {
  return Vec3(uniform(rng, lo, hi), uniform(rng, lo, hi), uniform(rng, lo, hi));
}

inline Vec3 randomUnitVec3(std::mt19937& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  Vec3 v;
  do {
    v = Vec3(g(rng), g(rng), g(rng));
  } while (v.norm() < 1e-6);
  return v.normalized();
}

inline Points3 randomPoints(std::mt19937& rng, int count, double lo = -1.0, double hi = 1.0) {
  Points3 p(3, count);
  for (int i = 0; i < count; ++i) p.col(i) = randomVec3(rng, lo, hi);
  return p;
}

// A cubic in power form (columns a, b, c, d) with every coefficient in [lo, hi], drawn column
// by column.
inline Mat34 randomCubic(std::mt19937& rng, double lo, double hi) {
  Mat34 C;
  for (int k = 0; k < 4; ++k) C.col(k) = randomVec3(rng, lo, hi);
  return C;
}

// Affine dimension (0..3) of a point set: the principal directions along which the points
// spread by more than 1e-9 of their size.
inline int affineDimension(const Points3& V) {
  if (V.cols() == 0) return -1;
  const Points3 X = V.colwise() - V.rowwise().mean();
  const double scale = std::max(1e-300, X.cwiseAbs().maxCoeff());
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(X, Eigen::ComputeFullU);
  int k = 0;
  for (int i = 0; i < 3; ++i) {
    const Eigen::RowVectorXd proj = svd.matrixU().col(i).transpose() * X;
    if (proj.maxCoeff() - proj.minCoeff() > 1e-9 * scale) ++k;
  }
  return k;
}

// Brute-force description of conv(V) by its supporting hyperplanes, within the affine hull
// of V: every triple (pair, in a plane; the extremes, on a line) of points whose hyperplane
// has all points on one side is kept. excess(p) is how far p is outside conv(V): the largest
// violation of a supporting hyperplane, or the distance from p to the affine hull of V.
// Points of conv(V) have excess <= ~1e-10 * scale; for a full-dimensional conv(V) it is
// negative in the interior (minus the depth below the nearest facet plane).
class HullOracle {
 public:
  explicit HullOracle(const Points3& V) {
    m_ = static_cast<int>(V.cols());
    if (m_ == 0) return;
    c_ = V.rowwise().mean();
    const Points3 X = V.colwise() - c_;
    scale_ = std::max(1e-300, X.cwiseAbs().maxCoeff());
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(X, Eigen::ComputeFullU);
    const Mat3 U = svd.matrixU();
    // Affine dimension: the principal directions along which the points actually spread.
    int k = 0;
    for (int i = 0; i < 3; ++i) {
      const Eigen::RowVectorXd proj = U.col(i).transpose() * X;
      if (proj.maxCoeff() - proj.minCoeff() > 1e-9 * scale_) ++k;
    }
    dim_ = k;
    U_ = U.leftCols(k);
    const Eigen::MatrixXd Y = U_.transpose() * X;
    const double eps = 1e-10 * scale_;
    auto addIfSupporting = [&](Eigen::VectorXd nrm, double off) {
      double lo = std::numeric_limits<double>::infinity(), hi = -lo;
      for (int i = 0; i < m_; ++i) {
        const double s = nrm.dot(Y.col(i)) - off;
        lo = std::min(lo, s);
        hi = std::max(hi, s);
        if (lo < -eps && hi > eps) return;
      }
      if (hi <= eps) push(nrm, off, eps);
      if (lo >= -eps) push(-nrm, -off, eps);
    };
    if (k == 1) {
      Eigen::VectorXd e(1);
      e(0) = 1.0;
      addIfSupporting(e, Y.row(0).maxCoeff());
      addIfSupporting(e, Y.row(0).minCoeff());
    } else if (k == 2) {
      for (int a = 0; a < m_; ++a) {
        for (int b = a + 1; b < m_; ++b) {
          const Eigen::Vector2d d = Y.col(b) - Y.col(a);
          if (d.norm() < 1e-9 * scale_) continue;
          Eigen::VectorXd nrm = Eigen::Vector2d(-d.y(), d.x()).normalized();
          addIfSupporting(nrm, nrm.dot(Y.col(a)));
        }
      }
    } else if (k == 3) {
      for (int a = 0; a < m_; ++a) {
        for (int b = a + 1; b < m_; ++b) {
          for (int c = b + 1; c < m_; ++c) {
            const Vec3 ya = Y.col(a), yb = Y.col(b), yc = Y.col(c);
            const Vec3 cr = (yb - ya).cross(yc - ya);
            if (cr.norm() < 1e-12 * scale_ * scale_) continue;
            Eigen::VectorXd nrm = cr.normalized();
            addIfSupporting(nrm, nrm.dot(ya));
          }
        }
      }
    }
  }

  int dimension() const { return dim_; }
  int numFacets() const { return static_cast<int>(normals_.size()); }
  double scale() const { return scale_; }

  double excess(const Vec3& p) const {
    if (m_ == 0) return std::numeric_limits<double>::infinity();
    const Vec3 x = p - c_;
    const Eigen::VectorXd y = U_.transpose() * x;
    // Full-dimensional sets give a signed value (negative strictly inside); flat ones add the
    // distance to their affine hull.
    double worst = dim_ == 3 ? -std::numeric_limits<double>::infinity() : (x - U_ * y).norm();
    for (size_t f = 0; f < normals_.size(); ++f) {
      worst = std::max(worst, normals_[f].dot(y) - offsets_[f]);
    }
    return worst;
  }

  // Inside with a tolerance relative to the size of the set and of p.
  bool contains(const Vec3& p, double rel_tol = 1e-9) const {
    return excess(p) <= rel_tol * (1.0 + scale_ + (p - c_).cwiseAbs().maxCoeff());
  }

 private:
  void push(const Eigen::VectorXd& nrm, double off, double eps) {
    for (size_t f = 0; f < normals_.size(); ++f) {
      if (normals_[f].dot(nrm) > 1.0 - 1e-13 && std::abs(offsets_[f] - off) < eps) return;
    }
    normals_.push_back(nrm);
    offsets_.push_back(off);
  }

  int m_ = 0;
  int dim_ = 0;
  Vec3 c_ = Vec3::Zero();
  double scale_ = 1.0;
  Eigen::MatrixXd U_;
  std::vector<Eigen::VectorXd> normals_;
  std::vector<double> offsets_;
};

// Knots of a clamped uniform cubic spline with num_pol intervals, from the definition:
// t_0 = .. = t_3 = t_in, t_{3+j} = t_in + j dt, t_{num_pol+3} = .. = t_{num_pol+6} = t_f.
inline std::vector<double> clampedKnots(double t_in, double dt, int num_pol) {
  std::vector<double> k;
  for (int i = 0; i < 4; ++i) k.push_back(t_in);
  for (int j = 1; j < num_pol; ++j) k.push_back(t_in + j * dt);
  for (int i = 0; i < 4; ++i) k.push_back(t_in + num_pol * dt);
  return k;
}

// Reference B-spline of any degree: basis functions and their derivatives straight from the
// Cox-de Boor recursion (0/0 = 0), right-continuous, with the last non-empty span closed.
struct ReferenceSpline {
  int degree = 3;
  std::vector<double> knots;
  std::vector<Vec3> ctrl;

  int span(double t) const {
    const int last = static_cast<int>(knots.size()) - degree - 2;  // last usable span
    int s = -1;
    for (int i = degree; i <= last; ++i) {
      if (knots[i] < knots[i + 1] && knots[i] <= t) s = i;
    }
    if (s < 0) {  // before the first span
      for (int i = degree; i <= last; ++i) {
        if (knots[i] < knots[i + 1]) return i;
      }
    }
    return s;
  }

  double basis(int i, int p, int deriv, double t, int s) const {
    if (deriv == 0) {
      if (p == 0) return i == s ? 1.0 : 0.0;
      double r = 0.0;
      const double d1 = knots[i + p] - knots[i];
      const double d2 = knots[i + p + 1] - knots[i + 1];
      if (d1 > 0.0) r += (t - knots[i]) / d1 * basis(i, p - 1, 0, t, s);
      if (d2 > 0.0) r += (knots[i + p + 1] - t) / d2 * basis(i + 1, p - 1, 0, t, s);
      return r;
    }
    if (p == 0) return 0.0;
    double r = 0.0;
    const double d1 = knots[i + p] - knots[i];
    const double d2 = knots[i + p + 1] - knots[i + 1];
    if (d1 > 0.0) r += p / d1 * basis(i, p - 1, deriv - 1, t, s);
    if (d2 > 0.0) r -= p / d2 * basis(i + 1, p - 1, deriv - 1, t, s);
    return r;
  }

  Vec3 eval(double t, int deriv = 0) const {
    const int s = span(t);
    Vec3 r = Vec3::Zero();
    for (int i = 0; i < static_cast<int>(ctrl.size()); ++i) {
      r += basis(i, degree, deriv, t, s) * ctrl[i];
    }
    return r;
  }
};

inline ReferenceSpline referenceClamped(double t_in, double dt, const std::vector<Vec3>& q) {
  ReferenceSpline r;
  r.degree = 3;
  r.knots = clampedKnots(t_in, dt, static_cast<int>(q.size()) - 3);
  r.ctrl = q;
  return r;
}

// Power coefficients (columns a, b, c, d) of the cubic Hermite segment with end values p0, p1
// and end derivatives v0, v1 (in units per second) over a segment of length h.
inline Mat34 hermiteCoeffs(const Vec3& p0, const Vec3& v0, const Vec3& p1, const Vec3& v1,
                           double h) {
  Mat34 c;
  c.col(0) = 2.0 * p0 + h * v0 - 2.0 * p1 + h * v1;
  c.col(1) = -3.0 * p0 - 2.0 * h * v0 + 3.0 * p1 - h * v1;
  c.col(2) = h * v0;
  c.col(3) = p0;
  return c;
}

// One segment on [ta, tb] moving at constant velocity v from p.
inline PiecewisePolynomial line(double ta, double tb, const Vec3& p, const Vec3& v) {
  PiecewisePolynomial pp;
  pp.times = {ta, tb};
  Mat34 c = Mat34::Zero();
  c.col(2) = v * (tb - ta);
  c.col(3) = p;
  pp.coeffs = {c};
  return pp;
}

// A random C1 piecewise cubic with non-uniform breakpoints starting at t0.
inline PiecewisePolynomial randomHermite(std::mt19937& rng, int segments, double t0,
                                         double min_len = 0.1, double max_len = 1.0,
                                         double pos_range = 5.0, double vel_range = 3.0) {
  PiecewisePolynomial pp;
  pp.times.push_back(t0);
  Vec3 p = randomVec3(rng, -pos_range, pos_range);
  Vec3 v = randomVec3(rng, -vel_range, vel_range);
  for (int i = 0; i < segments; ++i) {
    const double h = uniform(rng, min_len, max_len);
    const Vec3 p1 = p + randomVec3(rng, -pos_range, pos_range) * 0.3;
    const Vec3 v1 = randomVec3(rng, -vel_range, vel_range);
    pp.coeffs.push_back(hermiteCoeffs(p, v, p1, v1, h));
    pp.times.push_back(pp.times.back() + h);
    p = p1;
    v = v1;
  }
  return pp;
}

// Direct evaluation of a cubic in power form at u, derivative `deriv` with respect to u.
inline Vec3 cubicAt(const Mat34& c, double u, int deriv = 0) {
  switch (deriv) {
    case 0:
      return ((c.col(0) * u + c.col(1)) * u + c.col(2)) * u + c.col(3);
    case 1:
      return (3.0 * c.col(0) * u + 2.0 * c.col(1)) * u + c.col(2);
    case 2:
      return 6.0 * c.col(0) * u + 2.0 * c.col(1);
    case 3:
      return 6.0 * c.col(0);
    default:
      return Vec3::Zero();
  }
}

}  // namespace mader::test
