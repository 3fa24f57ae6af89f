#include "mader/basis.hpp"

#include <cmath>
#include <map>
#include <stdexcept>
#include <utility>

namespace mader {

const Mat4& minvoMatrix3() {
  static const Mat4 m = [] {
    Mat4 a;
    a << -3.4416308968564118, 6.9895481477801393, -4.4622887507045297, 0.9143714997808023,
        6.6792587327074839, -11.8459899015567469, 5.2523596690684613, 0.0,
        -6.6792587327074839, 8.1917862965657040, -1.5981560640774179, 0.0856285002191977,
        3.4416308968564118, -3.3353445427890960, 0.8080851457134866, 0.0;
    return a;
  }();
  return m;
}

const Mat3& minvoMatrix2() {
  static const Mat3 m = [] {
    const double s3 = std::sqrt(3.0);
    Mat3 a;
    a << 1.5, -(3.0 + s3) / 2.0, (2.0 + s3) / 4.0,  //
        -3.0, 3.0, 0.0,                              //
        1.5, -(3.0 - s3) / 2.0, (2.0 - s3) / 4.0;
    return a;
  }();
  return m;
}

const Mat4& bernsteinMatrix3() {
  static const Mat4 m = [] {
    Mat4 a;
    a << -1, 3, -3, 1,  //
        3, -6, 3, 0,    //
        -3, 3, 0, 0,    //
        1, 0, 0, 0;
    return a;
  }();
  return m;
}

const Mat3& bernsteinMatrix2() {
  static const Mat3 m = [] {
    Mat3 a;
    a << 1, -2, 1,  //
        -2, 2, 0,   //
        1, 0, 0;
    return a;
  }();
  return m;
}

namespace {

// Polynomial in u, coefficients from the constant term up.
using Poly = std::vector<double>;

Poly polyMulLinear(const Poly& p, double c0, double c1) {  // p * (c0 + c1 u)
  Poly r(p.size() + 1, 0.0);
  for (size_t i = 0; i < p.size(); ++i) {
    r[i] += c0 * p[i];
    r[i + 1] += c1 * p[i];
  }
  return r;
}

void polyAddInto(Poly* acc, const Poly& p) {
  if (acc->size() < p.size()) acc->resize(p.size(), 0.0);
  for (size_t i = 0; i < p.size(); ++i) (*acc)[i] += p[i];
}

}  // namespace

Eigen::MatrixXd bsplineIntervalMatrix(int degree, const std::vector<double>& k, int span) {
  if (degree < 0 || span < degree || span + degree + 1 >= static_cast<int>(k.size()) + 0 ||
      !(k[span + 1] > k[span])) {
    throw std::invalid_argument("bsplineIntervalMatrix: bad degree/span/knots");
  }
  const double h = k[span + 1] - k[span];
  // N[i] holds N_{i, r}(u) for i in [span - r, span], indexed by i - (span - degree).
  std::vector<Poly> N(degree + 2, Poly{0.0});
  N[degree] = Poly{1.0};  // N_{span,0} = 1 on this interval
  for (int r = 1; r <= degree; ++r) {
    std::vector<Poly> next(degree + 2, Poly{0.0});
    for (int i = span - r; i <= span; ++i) {
      const int idx = i - (span - degree);
      Poly acc{0.0};
      // (t - k_i) / (k_{i+r} - k_i) * N_{i, r-1}; t = k_span + h u
      const double den1 = k[i + r] - k[i];
      if (den1 > 0.0) {
        polyAddInto(&acc, polyMulLinear(N[idx], (k[span] - k[i]) / den1, h / den1));
      }
      // (k_{i+r+1} - t) / (k_{i+r+1} - k_{i+1}) * N_{i+1, r-1}
      const double den2 = k[i + r + 1] - k[i + 1];
      if (den2 > 0.0 && idx + 1 <= degree) {
        polyAddInto(&acc, polyMulLinear(N[idx + 1], (k[i + r + 1] - k[span]) / den2, -h / den2));
      }
      next[idx] = acc;
    }
    N = std::move(next);
  }
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(degree + 1, degree + 1);
  for (int row = 0; row <= degree; ++row) {
    const Poly& p = N[row];
    for (size_t pw = 0; pw < p.size() && static_cast<int>(pw) <= degree; ++pw) {
      A(row, degree - static_cast<int>(pw)) = p[pw];  // highest power first
    }
  }
  return A;
}

namespace {

struct ClampedCache {
  std::vector<Mat4> pos;
  std::vector<Mat3> vel;
  std::vector<Mat4> pos_conv[3];
  std::vector<Mat3> vel_conv[3];
};

// One cache per thread (the planning thread and the threat watch each fill their own), so
// that the planner needs no lock; node-based: references stay valid.
const ClampedCache& clampedCache(int num_pol) {
  thread_local std::map<int, ClampedCache> cache;
  auto it = cache.find(num_pol);
  if (it != cache.end()) return it->second;
  if (num_pol < 1 || num_pol > 10000) {
    throw std::invalid_argument("clamped spline matrices: num_pol out of range");
  }
  ClampedCache c;
  // Cubic knots in units of dt: 0,0,0,0,1,...,num_pol,num_pol,num_pol,num_pol.
  std::vector<double> kp;
  for (int i = 0; i < 4; ++i) kp.push_back(0.0);
  for (int i = 1; i < num_pol; ++i) kp.push_back(i);
  for (int i = 0; i < 4; ++i) kp.push_back(num_pol);
  // Derivative spline: drop the first and last knot.
  std::vector<double> kv(kp.begin() + 1, kp.end() - 1);
  const Mat4 inv_mv3 = minvoMatrix3().inverse();
  const Mat4 inv_be3 = bernsteinMatrix3().inverse();
  const Mat3 inv_mv2 = minvoMatrix2().inverse();
  const Mat3 inv_be2 = bernsteinMatrix2().inverse();
  for (int j = 0; j < num_pol; ++j) {
    Mat4 ap = bsplineIntervalMatrix(3, kp, 3 + j);
    Mat3 av = bsplineIntervalMatrix(2, kv, 2 + j);
    c.pos.push_back(ap);
    c.vel.push_back(av);
    c.pos_conv[static_cast<int>(Basis::kMinvo)].push_back(ap * inv_mv3);
    c.pos_conv[static_cast<int>(Basis::kBernstein)].push_back(ap * inv_be3);
    c.pos_conv[static_cast<int>(Basis::kBSpline)].push_back(Mat4::Identity());
    c.vel_conv[static_cast<int>(Basis::kMinvo)].push_back(av * inv_mv2);
    c.vel_conv[static_cast<int>(Basis::kBernstein)].push_back(av * inv_be2);
    c.vel_conv[static_cast<int>(Basis::kBSpline)].push_back(Mat3::Identity());
  }
  return cache.emplace(num_pol, std::move(c)).first->second;
}

}  // namespace

const Mat4& clampedPositionMatrix(int num_pol, int j) { return clampedCache(num_pol).pos.at(j); }
const Mat3& clampedVelocityMatrix(int num_pol, int j) { return clampedCache(num_pol).vel.at(j); }
const Mat4& positionConversion(Basis b, int num_pol, int j) {
  return clampedCache(num_pol).pos_conv[static_cast<int>(b)].at(j);
}
const Mat3& velocityConversion(Basis b, int num_pol, int j) {
  return clampedCache(num_pol).vel_conv[static_cast<int>(b)].at(j);
}

Mat34 cubicControlPoints(const Mat34& coeffs, Basis b) {
  static const Mat4 inv_mv = minvoMatrix3().inverse();
  static const Mat4 inv_be = bernsteinMatrix3().inverse();
  static const Mat4 inv_bs = [] {
    Mat4 a;
    a << -1, 3, -3, 1,  //
        3, -6, 0, 4,    //
        -3, 3, 3, 1,    //
        1, 0, 0, 0;
    return Mat4((a / 6.0).inverse());
  }();
  switch (b) {
    case Basis::kMinvo: return coeffs * inv_mv;
    case Basis::kBernstein: return coeffs * inv_be;
    case Basis::kBSpline: return coeffs * inv_bs;
  }
  return coeffs * inv_mv;
}

}  // namespace mader
