// Polynomials of one variable of low degree and the points where they change sign. The one
// root finder of the project: the monitor's exact per-piece checks (rest, goal, speed extrema,
// bounding boxes of flown cubics) all reduce to sign changes of such polynomials.
#pragma once

#include <array>
#include <vector>

namespace mader {

struct Polynomial {
  static constexpr int kMaxDegree = 6;
  std::array<double, kMaxDegree + 1> c{};  // ascending: c[0] + c[1] x + ... + c[deg] x^deg
  int deg = 0;                             // in [0, kMaxDegree]; c[i] = 0 for i > deg

  // Horner's rule.
  double operator()(double x) const {
    double r = c[deg];
    for (int i = deg - 1; i >= 0; --i) r = r * x + c[i];
    return r;
  }
};

Polynomial derivative(const Polynomial& p);
// The degree of a product must not exceed kMaxDegree (checked by assert).
Polynomial operator*(const Polynomial& a, const Polynomial& b);
Polynomial operator+(const Polynomial& a, const Polynomial& b);

// Appends to *out, increasing, the points of the open interval (lo, hi) where p changes sign
// (lo < hi, both finite). Between consecutive real critical points (the sign changes of p',
// found the same way) p is monotone, so each sign change there is one root, found by bisection
// to the last bit. A root of even multiplicity (p touches 0 without changing sign) is not
// reported; neither is one at lo or hi. Leading zero coefficients are ignored, so a polynomial
// that is identically 0 has none.
void signChanges(const Polynomial& p, double lo, double hi, std::vector<double>* out);

}  // namespace mader
