// Polynomials and their sign changes (the project's one root finder): arithmetic against direct
// evaluation, and signChanges against polynomials built from known roots and against dense
// sampling.
#include "mader/polynomial.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "test_util.hpp"

namespace mader::test {
namespace {

// scale * prod_i (x - roots[i]).
Polynomial fromRoots(const std::vector<double>& roots, double scale) {
  Polynomial p;
  p.c[0] = scale;
  for (double r : roots) {
    Polynomial f;
    f.deg = 1;
    f.c[0] = -r;
    f.c[1] = 1.0;
    p = p * f;
  }
  return p;
}

Polynomial random(std::mt19937& rng, int deg) {
  Polynomial p;
  p.deg = deg;
  for (int i = 0; i <= deg; ++i) p.c[i] = uniform(rng, -2.0, 2.0);
  return p;
}

double direct(const Polynomial& p, double x) {
  double s = 0.0;
  for (int i = 0; i <= p.deg; ++i) s += p.c[i] * std::pow(x, i);
  return s;
}

TEST(Polynomial, ArithmeticMatchesDirectEvaluation) {
  auto rng = makeRng(1);
  for (int c = 0; c < testCount(200); ++c) {
    const Polynomial a = random(rng, static_cast<int>(uniform(rng, 0.0, 3.999)));
    const Polynomial b = random(rng, static_cast<int>(uniform(rng, 0.0, 3.999)));
    const double x = uniform(rng, -3.0, 3.0);
    const double scale = 1.0 + std::abs(direct(a, x)) * (1.0 + std::abs(direct(b, x)));
    EXPECT_NEAR(a(x), direct(a, x), 1e-12 * scale);
    EXPECT_NEAR((a + b)(x), direct(a, x) + direct(b, x), 1e-12 * scale);
    EXPECT_NEAR((a * b)(x), direct(a, x) * direct(b, x), 1e-11 * scale);
    EXPECT_EQ((a * b).deg, a.deg + b.deg);
    // The derivative against a central difference.
    const double h = 1e-5;
    EXPECT_NEAR(derivative(a)(x), (a(x + h) - a(x - h)) / (2.0 * h), 1e-7 * scale);
  }
  Polynomial k;
  k.c[0] = 4.0;
  EXPECT_EQ(derivative(k).deg, 0);
  EXPECT_EQ(derivative(k)(1.5), 0.0);
}

TEST(SignChanges, FindsKnownSimpleRootsInOrder) {
  auto rng = makeRng(2);
  for (int c = 0; c < testCount(300); ++c) {
    const int n = 1 + static_cast<int>(uniform(rng, 0.0, 5.999));  // degree 1..6
    std::vector<double> roots;
    while (static_cast<int>(roots.size()) < n) {
      const double r = uniform(rng, -2.0, 2.0);
      bool apart = true;
      for (double s : roots) apart = apart && std::abs(r - s) > 0.05;
      if (apart) roots.push_back(r);
    }
    std::sort(roots.begin(), roots.end());
    const double scale = (uniform(rng, 0.0, 1.0) < 0.5 ? -1.0 : 1.0) * uniform(rng, 0.1, 10.0);
    const Polynomial p = fromRoots(roots, scale);
    const double lo = uniform(rng, -2.5, 0.0), hi = uniform(rng, 0.0, 2.5);
    std::vector<double> expected;
    for (double r : roots)
      if (r > lo + 1e-9 && r < hi - 1e-9) expected.push_back(r);
    std::vector<double> found = {-100.0};  // appended to, not replaced
    signChanges(p, lo, hi, &found);
    ASSERT_EQ(found.front(), -100.0);
    found.erase(found.begin());
    ASSERT_EQ(found.size(), expected.size()) << "degree " << n;
    for (size_t i = 0; i < found.size(); ++i) {
      EXPECT_NEAR(found[i], expected[i], 1e-9);
      if (i > 0) {
        EXPECT_LT(found[i - 1], found[i]);
      }
    }
  }
}

TEST(SignChanges, AgreesWithDenseSamplingOnRandomPolynomials) {
  auto rng = makeRng(3);
  for (int c = 0; c < testCount(200); ++c) {
    const Polynomial p = random(rng, 1 + static_cast<int>(uniform(rng, 0.0, 5.999)));
    const double lo = -1.5, hi = 1.5;
    std::vector<double> found;
    signChanges(p, lo, hi, &found);
    // Every reported point is a sign change: p has opposite signs just around it.
    for (double r : found) {
      EXPECT_GT(r, lo);
      EXPECT_LT(r, hi);
      const double e = 1e-7;
      EXPECT_LE(p(r - e) * p(r + e), 0.0) << r;
    }
    // Every sign change between samples holds a reported point.
    const int n = 20000;
    double prev = p(lo);
    for (int j = 1; j <= n; ++j) {
      const double a = lo + (hi - lo) * (j - 1) / n, b = lo + (hi - lo) * j / n;
      const double f = p(b);
      if ((prev < 0.0 && f > 0.0) || (prev > 0.0 && f < 0.0)) {
        const bool inside = std::any_of(found.begin(), found.end(),
                                        [&](double r) { return r >= a - 1e-12 && r <= b + 1e-12; });
        EXPECT_TRUE(inside) << "sign change in [" << a << ", " << b << "] not reported";
      }
      prev = f;
    }
  }
}

TEST(SignChanges, EvenRootsZeroAndLinearCases) {
  std::vector<double> out;
  // (x - 0.5)^2 (x + 0.25): the double root does not change sign.
  signChanges(fromRoots({0.5, 0.5, -0.25}, 1.0), -1.0, 1.0, &out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_NEAR(out[0], -0.25, 1e-12);
  out.clear();
  signChanges(Polynomial{}, -1.0, 1.0, &out);  // identically 0
  EXPECT_TRUE(out.empty());
  // Degree 3 declared, but a zero leading coefficient: the linear 2 x - 1.
  Polynomial p;
  p.deg = 3;
  p.c = {-1.0, 2.0, 0.0, 0.0, 0.0, 0.0, 0.0};
  signChanges(p, 0.0, 1.0, &out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0], 0.5);
  out.clear();
  // A root at an end is not inside the open interval.
  signChanges(p, 0.5, 1.0, &out);
  EXPECT_TRUE(out.empty());
}

}  // namespace
}  // namespace mader::test
