// Piecewise cubic polynomials (the wire form): validation, evaluation and holding outside the
// breakpoints, exact restriction to windows and re-parametrization of cubics, and the
// per-segment helpers (evaluation weights, an axis as a polynomial).
#include "mader/piecewise.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "test_util.hpp"

namespace mader::test {
namespace {

// Direct evaluation with a linear scan over the segments, holding outside [t_0, t_m].
Vec3 directEval(const PiecewisePolynomial& pp, double t, int deriv = 0) {
  const int m = static_cast<int>(pp.coeffs.size());
  if (t < pp.times.front()) return deriv == 0 ? Vec3(pp.coeffs.front().col(3)) : Vec3::Zero();
  if (t > pp.times.back()) return deriv == 0 ? cubicAt(pp.coeffs.back(), 1.0) : Vec3::Zero();
  int i = 0;
  while (i + 1 < m && t >= pp.times[i + 1]) ++i;
  const double h = pp.times[i + 1] - pp.times[i];
  return cubicAt(pp.coeffs[i], (t - pp.times[i]) / h, deriv) / std::pow(h, deriv);
}

PiecewisePolynomial simple() {
  PiecewisePolynomial pp;
  pp.times = {0.0, 1.0, 2.5};
  Mat34 c = Mat34::Zero();
  c.col(2) = Vec3(1, 2, 3);
  pp.coeffs = {c, c};
  pp.coeffs[1].col(3) = Vec3(1, 2, 3);
  return pp;
}

TEST(PiecewiseValidate, AcceptsWellFormed) { EXPECT_EQ(simple().validate(), ""); }

TEST(PiecewiseValidate, RejectsMalformed) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  {
    PiecewisePolynomial pp;
    EXPECT_NE(pp.validate(), "") << "empty";
    pp.times = {0.0};
    EXPECT_NE(pp.validate(), "") << "one time, no segment";
  }
  {
    PiecewisePolynomial pp = simple();
    pp.times.push_back(3.0);
    EXPECT_NE(pp.validate(), "") << "too many times";
    pp.times.resize(2);
    EXPECT_NE(pp.validate(), "") << "too few times";
  }
  {
    PiecewisePolynomial pp = simple();
    pp.times[1] = pp.times[0];
    EXPECT_NE(pp.validate(), "") << "repeated time";
    pp.times[1] = -1.0;
    EXPECT_NE(pp.validate(), "") << "decreasing time";
    pp.times[1] = 2.5;
    EXPECT_NE(pp.validate(), "") << "repeated end time";
  }
  for (double bad : {nan, inf, -inf}) {
    for (int i = 0; i < 3; ++i) {
      PiecewisePolynomial pp = simple();
      pp.times[i] = bad;
      EXPECT_NE(pp.validate(), "") << "time " << i << " = " << bad;
    }
    for (int s = 0; s < 2; ++s) {
      for (int e = 0; e < 12; ++e) {
        PiecewisePolynomial pp = simple();
        pp.coeffs[s](e % 3, e / 3) = bad;
        EXPECT_NE(pp.validate(), "") << "segment " << s << " entry " << e << " = " << bad;
      }
    }
  }
}

TEST(Piecewise, EvalMatchesDirectEvaluationAndFiniteDifferences) {
  auto rng = makeRng(1);
  const int count = testCount(20);
  for (int it = 0; it < count; ++it) {
    const PiecewisePolynomial pp =
        randomHermite(rng, 1 + static_cast<int>(rng() % 6), uniform(rng, -20.0, 20.0));
    ASSERT_EQ(pp.validate(), "");
    for (int k = 0; k <= 500; ++k) {
      const double t = pp.startTime() + (pp.endTime() - pp.startTime()) * k / 500.0;
      for (int d = 0; d <= 3; ++d) {
        const double tol = 1e-10 * std::pow(10.0, d);
        // Jerk jumps at breakpoints; compare only away from them.
        if (d == 3 && std::abs(t - pp.times[pp.segmentAt(t)]) < 1e-9) continue;
        EXPECT_LT((pp.eval(t, d) - directEval(pp, t, d)).cwiseAbs().maxCoeff(), tol)
            << "t " << t << " deriv " << d;
      }
      // Differences within one segment (the acceleration of a C1 spline jumps at breakpoints).
      const double h = 1e-6;
      const int i = pp.segmentAt(t);
      if (t - 2 * h > pp.times[i] && t + 2 * h < pp.times[i + 1]) {
        const Vec3 fd = (pp.position(t + h) - pp.position(t - h)) / (2 * h);
        EXPECT_LT((pp.velocity(t) - fd).cwiseAbs().maxCoeff(), 1e-5);
        const Vec3 fa = (pp.velocity(t + h) - pp.velocity(t - h)) / (2 * h);
        EXPECT_LT((pp.acceleration(t) - fa).cwiseAbs().maxCoeff(), 1e-4);
      }
    }
    // Segment lookup, including at the breakpoints (right-continuous) and outside.
    for (int i = 0; i < pp.numSegments(); ++i) {
      EXPECT_EQ(pp.segmentAt(pp.times[i]), i);
      EXPECT_EQ(pp.segmentAt(0.5 * (pp.times[i] + pp.times[i + 1])), i);
    }
    EXPECT_EQ(pp.segmentAt(pp.endTime()), pp.numSegments() - 1);
    EXPECT_EQ(pp.segmentAt(pp.startTime() - 100.0), 0);
    EXPECT_EQ(pp.segmentAt(pp.endTime() + 100.0), pp.numSegments() - 1);
  }
}

TEST(Piecewise, HoldsOutsideTheBreakpointsWithZeroDerivatives) {
  auto rng = makeRng(2);
  const int count = testCount(20);
  for (int it = 0; it < count; ++it) {
    const PiecewisePolynomial pp = randomHermite(rng, 1 + static_cast<int>(rng() % 5), 3.0);
    const Vec3 p0 = cubicAt(pp.coeffs.front(), 0.0), pm = cubicAt(pp.coeffs.back(), 1.0);
    EXPECT_LT((pp.position(pp.startTime()) - p0).norm(), 1e-12);
    EXPECT_LT((pp.position(pp.endTime()) - pm).norm(), 1e-12);
    for (double dt : {1e-9, 1e-3, 0.7, 1e6}) {
      EXPECT_LT((pp.position(pp.startTime() - dt) - p0).norm(), 1e-12);
      EXPECT_LT((pp.position(pp.endTime() + dt) - pm).norm(), 1e-12);
      for (int d = 1; d <= 3; ++d) {
        EXPECT_EQ(pp.eval(pp.startTime() - dt, d), Vec3::Zero()) << "deriv " << d;
        EXPECT_EQ(pp.eval(pp.endTime() + dt, d), Vec3::Zero()) << "deriv " << d;
      }
    }
  }
}

// restricted(ta, tb) on dense times of [ta, tb]: equal to the original (which holds outside
// its breakpoints), well formed, starting at ta and ending at tb.
void expectRestrictionExact(const PiecewisePolynomial& pp, double ta, double tb) {
  SCOPED_TRACE(::testing::Message() << "window [" << ta << ", " << tb << "] of [" << pp.startTime()
                                    << ", " << pp.endTime() << "]");
  const PiecewisePolynomial r = pp.restricted(ta, tb);
  ASSERT_EQ(r.validate(), "");
  EXPECT_DOUBLE_EQ(r.startTime(), ta);
  EXPECT_DOUBLE_EQ(r.endTime(), tb);
  for (int k = 0; k <= 2000; ++k) {
    const double t = k == 2000 ? tb : ta + (tb - ta) * k / 2000.0;
    ASSERT_LT((r.position(t) - directEval(pp, t)).cwiseAbs().maxCoeff(), 1e-9) << "t " << t;
    // Velocity is discontinuous where a hold meets a moving end; skip those instants.
    if (std::abs(t - pp.startTime()) > 1e-9 && std::abs(t - pp.endTime()) > 1e-9) {
      ASSERT_LT((r.velocity(t) - directEval(pp, t, 1)).cwiseAbs().maxCoeff(), 1e-7) << "t " << t;
    }
  }
  // Every new breakpoint is ta, tb, or an original breakpoint.
  for (double t : r.times) {
    bool known = t == ta || t == tb;
    for (double s : pp.times) known = known || t == s;
    EXPECT_TRUE(known) << "unexpected breakpoint " << t;
  }
}

TEST(PiecewiseRestricted, ReproducesTheOriginalOnRandomWindows) {
  auto rng = makeRng(3);
  const int count = testCount(30);
  for (int it = 0; it < count; ++it) {
    const PiecewisePolynomial pp =
        randomHermite(rng, 1 + static_cast<int>(rng() % 6), uniform(rng, -5.0, 5.0));
    const double t0 = pp.startTime(), tm = pp.endTime(), len = tm - t0;
    const int s = static_cast<int>(rng() % pp.numSegments());
    const double s0 = pp.times[s], s1 = pp.times[s + 1];
    // Inside one segment (cut at both ends).
    const double a = uniform(rng, s0, s1), b = uniform(rng, a, s1);
    if (b > a) expectRestrictionExact(pp, a, b);
    // Across several segments, cut mid-segment.
    const double c = uniform(rng, t0, t0 + 0.5 * len), d = uniform(rng, t0 + 0.5 * len, tm);
    expectRestrictionExact(pp, c, d);
    // Exactly on breakpoints.
    expectRestrictionExact(pp, s0, s1);
    expectRestrictionExact(pp, t0, tm);
    // Partly before the start, partly after the end, both, wholly outside.
    expectRestrictionExact(pp, t0 - uniform(rng, 0.01, 2.0), uniform(rng, t0 + 1e-3, tm));
    expectRestrictionExact(pp, uniform(rng, t0, tm - 1e-3), tm + uniform(rng, 0.01, 2.0));
    expectRestrictionExact(pp, t0 - 1.0, tm + 1.0);
    expectRestrictionExact(pp, t0 - 3.0, t0 - 1.0);
    expectRestrictionExact(pp, t0 - 1.0, t0);
    expectRestrictionExact(pp, tm + 1.0, tm + 3.0);
    expectRestrictionExact(pp, tm, tm + 0.5);
    // Tiny windows.
    const double e = uniform(rng, t0, tm - 1e-6);
    expectRestrictionExact(pp, e, e + 1e-6);
  }
}

TEST(PiecewiseRestricted, HoldSegmentsAreConstant) {
  auto rng = makeRng(4);
  const PiecewisePolynomial pp = randomHermite(rng, 3, 0.0);
  const PiecewisePolynomial before = pp.restricted(-2.0, -1.0);
  ASSERT_EQ(before.numSegments(), 1);
  EXPECT_EQ(before.coeffs[0].leftCols<3>(), Eigen::Matrix3d::Zero());
  EXPECT_LT((before.coeffs[0].col(3) - pp.position(0.0)).norm(), 1e-12);
  const PiecewisePolynomial after = pp.restricted(pp.endTime() + 1.0, pp.endTime() + 4.0);
  ASSERT_EQ(after.numSegments(), 1);
  EXPECT_EQ(after.coeffs[0].leftCols<3>(), Eigen::Matrix3d::Zero());
  EXPECT_LT((after.coeffs[0].col(3) - pp.position(pp.endTime())).norm(), 1e-12);
}

TEST(Piecewise, CubicWeightsAndSegmentAxisMatchDirectEvaluation) {
  auto rng = makeRng(21);
  for (int c = 0; c < testCount(200); ++c) {
    Mat34 C;
    for (int j = 0; j < 4; ++j) C.col(j) = randomVec3(rng, -3.0, 3.0);
    const double u = uniform(rng, -0.5, 1.5), h = uniform(rng, 0.05, 3.0);
    for (int d = 0; d <= 3; ++d) {
      const Vec3 want = cubicAt(C, u, d) / std::pow(h, d);
      EXPECT_LE((C * cubicWeights(u, h, d) - want).norm(), 1e-12 * (1.0 + want.norm())) << d;
    }
    EXPECT_EQ(cubicWeights(u, h, 4), Eigen::Vector4d::Zero());
    for (int k = 0; k < 3; ++k) {
      const Polynomial p = segmentAxis(C, k);
      EXPECT_NEAR(p(u), cubicAt(C, u)(k), 1e-12 * (1.0 + std::abs(p(u))));
      EXPECT_NEAR(derivative(p)(u), cubicAt(C, u, 1)(k), 1e-12 * (1.0 + std::abs(p(u))));
    }
  }
}

TEST(Piecewise, ReparametrizeCubicMatchesDirectEvaluation) {
  auto rng = makeRng(5);
  const int count = testCount(200);
  for (int it = 0; it < count; ++it) {
    const Mat34 C = randomCubic(rng, -10.0, 10.0);
    // Sub-intervals, reversed intervals and intervals beyond [0, 1].
    const double u0 = uniform(rng, -1.0, 2.0), u1 = uniform(rng, -1.0, 2.0);
    const Mat34 R = reparametrizeCubic(C, u0, u1);
    for (int k = 0; k <= 100; ++k) {
      const double s = k / 100.0;
      const double u = u0 + (u1 - u0) * s;
      EXPECT_LT((cubicAt(R, s) - cubicAt(C, u)).cwiseAbs().maxCoeff(), 1e-10)
          << "u0 " << u0 << " u1 " << u1 << " s " << s;
      EXPECT_LT((cubicAt(R, s, 1) - (u1 - u0) * cubicAt(C, u, 1)).cwiseAbs().maxCoeff(), 1e-10);
    }
  }
  const Mat34 C = randomCubic(rng, -10.0, 10.0);
  EXPECT_LT((reparametrizeCubic(C, 0.0, 1.0) - C).cwiseAbs().maxCoeff(), 1e-14);
}

}  // namespace
}  // namespace mader::test
