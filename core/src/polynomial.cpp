#include "mader/polynomial.hpp"

#include <algorithm>
#include <cassert>

namespace mader {
namespace {

// A root of the monotone p on [a, b] with p(a), p(b) of opposite signs, by bisection to the
// last bit.
double bisectRoot(const Polynomial& p, double a, double b) {
  const bool neg_a = p(a) < 0.0;
  for (int it = 0; it < 200; ++it) {
    const double m = 0.5 * (a + b);
    if (!(m > a && m < b)) break;
    if ((p(m) < 0.0) == neg_a) {
      a = m;
    } else {
      b = m;
    }
  }
  return 0.5 * (a + b);
}

}  // namespace

Polynomial derivative(const Polynomial& p) {
  Polynomial d;
  d.deg = std::max(0, p.deg - 1);
  for (int i = 1; i <= p.deg; ++i) d.c[i - 1] = i * p.c[i];
  return d;
}

Polynomial operator*(const Polynomial& a, const Polynomial& b) {
  assert(a.deg + b.deg <= Polynomial::kMaxDegree);
  Polynomial r;
  r.deg = a.deg + b.deg;
  for (int i = 0; i <= a.deg; ++i)
    for (int j = 0; j <= b.deg; ++j) r.c[i + j] += a.c[i] * b.c[j];
  return r;
}

Polynomial operator+(const Polynomial& a, const Polynomial& b) {
  Polynomial r;
  r.deg = std::max(a.deg, b.deg);
  for (int i = 0; i <= r.deg; ++i) r.c[i] = a.c[i] + b.c[i];
  return r;
}

void signChanges(const Polynomial& p, double lo, double hi, std::vector<double>* out) {
  int deg = p.deg;
  while (deg > 0 && p.c[deg] == 0.0) --deg;
  if (deg <= 0) return;
  Polynomial q = p;
  q.deg = deg;
  if (deg == 1) {
    const double r = -q.c[0] / q.c[1];
    if (r > lo && r < hi) out->push_back(r);
    return;
  }
  std::vector<double> pts = {lo};
  signChanges(derivative(q), lo, hi, &pts);
  pts.push_back(hi);
  for (size_t i = 0; i + 1 < pts.size(); ++i) {
    const double f0 = q(pts[i]), f1 = q(pts[i + 1]);
    if ((f0 < 0.0 && f1 > 0.0) || (f0 > 0.0 && f1 < 0.0)) {
      out->push_back(bisectRoot(q, pts[i], pts[i + 1]));
    }
  }
}

}  // namespace mader
