#include "mader/piecewise.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace mader {

std::string PiecewisePolynomial::validate() const {
  if (coeffs.empty()) return "trajectory has no segment";
  if (times.size() != coeffs.size() + 1) {
    std::ostringstream os;
    os << "trajectory has " << times.size() << " breakpoints for " << coeffs.size()
       << " segments (expected segments + 1)";
    return os.str();
  }
  for (size_t i = 0; i < times.size(); ++i) {
    if (!std::isfinite(times[i])) return "trajectory breakpoint is not finite";
    if (i > 0 && !(times[i] > times[i - 1])) return "trajectory breakpoints are not increasing";
  }
  for (const Mat34& c : coeffs) {
    if (!c.allFinite()) return "trajectory coefficient is not finite";
  }
  return {};
}

int PiecewisePolynomial::segmentAt(double t) const {
  // upper_bound over the interior breakpoints
  auto it = std::upper_bound(times.begin() + 1, times.end() - 1, t);
  return static_cast<int>(it - (times.begin() + 1));
}

Vec3 PiecewisePolynomial::eval(double t, int deriv) const {
  if (t < times.front() || t > times.back()) {
    if (deriv > 0) return Vec3::Zero();
    return t < times.front() ? Vec3(coeffs.front().col(3)) : Vec3(coeffs.back().rowwise().sum());
  }
  const int i = segmentAt(t);
  const double h = times[i + 1] - times[i];
  const double u = (t - times[i]) / h;
  return coeffs[i] * cubicWeights(u, h, deriv);
}

Mat34 reparametrizeCubic(const Mat34& C, double u0, double u1) {
  const double w = u1 - u0;
  const Vec3 a = C.col(0), b = C.col(1), c = C.col(2), d = C.col(3);
  Mat34 r;
  r.col(0) = a * w * w * w;
  r.col(1) = (3.0 * a * u0 + b) * w * w;
  r.col(2) = (3.0 * a * u0 * u0 + 2.0 * b * u0 + c) * w;
  r.col(3) = ((a * u0 + b) * u0 + c) * u0 + d;
  return r;
}

namespace {
Mat34 holdCoeffs(const Vec3& p) {
  Mat34 c = Mat34::Zero();
  c.col(3) = p;
  return c;
}
}  // namespace

PiecewisePolynomial PiecewisePolynomial::restricted(double ta, double tb) const {
  PiecewisePolynomial out;
  const double t0 = times.front(), tm = times.back();
  if (tb <= t0 || ta >= tm) {
    out.times = {ta, tb};
    out.coeffs = {holdCoeffs(position(ta <= t0 ? t0 : tm))};
    return out;
  }
  out.times.push_back(ta);
  if (ta < t0) {
    out.coeffs.push_back(holdCoeffs(position(t0)));
    out.times.push_back(t0);
  }
  const double a = std::max(ta, t0), b = std::min(tb, tm);
  const int ia = segmentAt(a);
  const int ib = segmentAt(b);
  for (int i = ia; i <= ib; ++i) {
    const double s0 = std::max(a, times[i]);
    const double s1 = std::min(b, times[i + 1]);
    if (!(s1 > s0)) continue;
    const double h = times[i + 1] - times[i];
    out.coeffs.push_back(reparametrizeCubic(coeffs[i], (s0 - times[i]) / h, (s1 - times[i]) / h));
    out.times.push_back(s1);
  }
  if (tb > tm) {
    out.coeffs.push_back(holdCoeffs(position(tm)));
    out.times.push_back(tb);
  }
  // Guard the first time against the push order above (it is ta by construction).
  if (out.coeffs.empty()) {
    out.times = {ta, tb};
    out.coeffs = {holdCoeffs(position(a))};
  }
  return out;
}

}  // namespace mader
