// Clamped uniform cubic B-splines: matrix evaluation against de Boor and an independent
// Cox-de Boor reference, derivatives against finite differences, velocity and acceleration
// control points against the derivative curves, the start and end conditions, and the
// piecewise-polynomial form that goes on the wire.
#include "mader/bspline.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "mader/basis.hpp"
#include "spline_util.hpp"
#include "test_util.hpp"

namespace mader::test {
namespace {

// Scale of the k-th derivative of a spline with control points in [-range, range].
double derivScale(const ClampedBSpline& s, int k) {
  double m = 0.0;
  for (const Vec3& p : s.controlPoints()) m = std::max(m, p.cwiseAbs().maxCoeff());
  return (1.0 + m) * std::pow(6.0 / s.dt(), k);
}

// Dense times over the spline: every interval sampled at offsets that avoid the knots (the
// jerk is discontinuous there), plus the knots themselves when `with_knots`.
std::vector<double> denseTimes(const ClampedBSpline& s, int per_interval, bool with_knots) {
  std::vector<double> ts;
  for (int j = 0; j < s.numIntervals(); ++j) {
    for (int k = 0; k < per_interval; ++k) {
      ts.push_back(s.startTime() + (j + (k + 0.5) / per_interval) * s.dt());
    }
    if (with_knots) ts.push_back(s.startTime() + j * s.dt());
  }
  if (with_knots) ts.push_back(s.endTime());
  return ts;
}

class SplineByNumPol : public ::testing::TestWithParam<int> {};

TEST_P(SplineByNumPol, KnotsFollowTheClampedDefinition) {
  const int num_pol = GetParam();
  auto rng = makeRng(10 + num_pol);
  const RandomSpline r = randomSpline(rng, num_pol);
  ASSERT_TRUE(r.s.isValid());
  EXPECT_EQ(r.s.numIntervals(), num_pol);
  EXPECT_EQ(r.s.numControlPoints(), num_pol + 3);
  const std::vector<double> K = clampedKnots(r.s.startTime(), r.s.dt(), num_pol);
  ASSERT_EQ(static_cast<int>(K.size()), num_pol + 7);
  for (int i = 0; i < num_pol + 7; ++i) EXPECT_NEAR(r.s.knot(i), K[i], 1e-12) << "knot " << i;
  EXPECT_NEAR(r.s.endTime(), r.s.startTime() + num_pol * r.s.dt(), 1e-12);
}

// eval (interval matrices) and evalDeBoor against the reference, derivatives 0..3.
TEST_P(SplineByNumPol, EvalAgreesWithDeBoorAndReference) {
  const int num_pol = GetParam();
  for (const RandomSpline& r : randomSplines(20 + num_pol, num_pol, 5)) {
    for (int deriv = 0; deriv <= 3; ++deriv) {
      const double tol = 1e-11 * derivScale(r.s, deriv);
      for (double t : denseTimes(r.s, 60, deriv < 3)) {
        const Vec3 ref = r.ref.eval(t, deriv);
        EXPECT_LT((r.s.eval(t, deriv) - ref).cwiseAbs().maxCoeff(), tol)
            << "eval num_pol " << num_pol << " deriv " << deriv << " t " << t;
        EXPECT_LT((r.s.evalDeBoor(t, deriv) - ref).cwiseAbs().maxCoeff(), tol)
            << "evalDeBoor num_pol " << num_pol << " deriv " << deriv << " t " << t;
      }
    }
  }
}

// Velocity, acceleration and jerk against central differences of the lower derivative, and
// acceleration against the second difference of position.
TEST_P(SplineByNumPol, DerivativesMatchCentralDifferences) {
  const int num_pol = GetParam();
  for (const RandomSpline& r : randomSplines(30 + num_pol, num_pol, 5)) {
    const double h = 1e-5 * r.s.dt();
    for (double t : denseTimes(r.s, 25, false)) {
      // Stay away from the knots by more than h, so that the differences see one polynomial.
      for (int deriv = 1; deriv <= 3; ++deriv) {
        const Vec3 fd = (r.s.eval(t + h, deriv - 1) - r.s.eval(t - h, deriv - 1)) / (2.0 * h);
        const double tol = 1e-6 * derivScale(r.s, deriv);
        EXPECT_LT((r.s.eval(t, deriv) - fd).cwiseAbs().maxCoeff(), tol)
            << "eval deriv " << deriv << " t " << t;
        const Vec3 fdb =
            (r.s.evalDeBoor(t + h, deriv - 1) - r.s.evalDeBoor(t - h, deriv - 1)) / (2.0 * h);
        EXPECT_LT((r.s.evalDeBoor(t, deriv) - fdb).cwiseAbs().maxCoeff(), tol)
            << "evalDeBoor deriv " << deriv << " t " << t;
      }
      const double h2 = 1e-4 * r.s.dt();
      const Vec3 second =
          (r.s.evalDeBoor(t + h2) - 2.0 * r.s.evalDeBoor(t) + r.s.evalDeBoor(t - h2)) / (h2 * h2);
      EXPECT_LT((r.s.evalDeBoor(t, 2) - second).cwiseAbs().maxCoeff(), 1e-4 * derivScale(r.s, 2));
    }
    // C2 across the interior knots: one-sided limits agree.
    for (int j = 1; j < num_pol; ++j) {
      const double t = r.s.startTime() + j * r.s.dt(), e = 1e-9 * r.s.dt();
      for (int deriv = 0; deriv <= 2; ++deriv) {
        EXPECT_LT((r.s.eval(t - e, deriv) - r.s.eval(t + e, deriv)).cwiseAbs().maxCoeff(),
                  1e-6 * derivScale(r.s, deriv))
            << "knot " << j << " deriv " << deriv;
      }
    }
  }
}

// velocityControlPoints / accelerationControlPoints follow their definitions and are the
// control points of the derivative curves (degree 2 on t_1..t_{n+3}, degree 1 on t_2..t_{n+2}).
TEST_P(SplineByNumPol, DerivativeControlPointsDefineTheDerivativeCurves) {
  const int num_pol = GetParam();
  for (const RandomSpline& r : randomSplines(40 + num_pol, num_pol, 5)) {
    const std::vector<Vec3>& q = r.s.controlPoints();
    const int n = num_pol + 2;
    const std::vector<double> K = clampedKnots(r.s.startTime(), r.s.dt(), num_pol);
    const std::vector<Vec3> v = r.s.velocityControlPoints();
    const std::vector<Vec3> a = r.s.accelerationControlPoints();
    ASSERT_EQ(static_cast<int>(v.size()), n);
    ASSERT_EQ(static_cast<int>(a.size()), n - 1);
    for (int k = 0; k < n; ++k) {
      const Vec3 expect = 3.0 * (q[k + 1] - q[k]) / (K[k + 4] - K[k + 1]);
      EXPECT_LT((v[k] - expect).cwiseAbs().maxCoeff(), 1e-12 * derivScale(r.s, 1)) << k;
    }
    for (int k = 0; k + 1 < n; ++k) {
      const Vec3 expect = 2.0 * (v[k + 1] - v[k]) / (K[k + 4] - K[k + 2]);
      EXPECT_LT((a[k] - expect).cwiseAbs().maxCoeff(), 1e-12 * derivScale(r.s, 2)) << k;
    }
    ReferenceSpline vel;
    vel.degree = 2;
    vel.knots.assign(K.begin() + 1, K.end() - 1);
    vel.ctrl = v;
    ReferenceSpline acc;
    acc.degree = 1;
    acc.knots.assign(K.begin() + 2, K.end() - 2);
    acc.ctrl = a;
    for (double t : denseTimes(r.s, 40, true)) {
      EXPECT_LT((vel.eval(t) - r.ref.eval(t, 1)).cwiseAbs().maxCoeff(), 1e-10 * derivScale(r.s, 1))
          << "velocity curve t " << t;
      EXPECT_LT((acc.eval(t) - r.ref.eval(t, 2)).cwiseAbs().maxCoeff(), 1e-10 * derivScale(r.s, 2))
          << "acceleration curve t " << t;
    }
    // The acceleration is piecewise linear and equals a_k at the knot t_{k+3}; the velocity
    // starts at v_0 and ends at v_{n-1}.
    for (int k = 0; k + 1 < n; ++k) {
      EXPECT_LT((r.s.evalDeBoor(K[k + 3], 2) - a[k]).cwiseAbs().maxCoeff(),
                1e-10 * derivScale(r.s, 2))
          << "a_" << k;
    }
    EXPECT_LT((r.s.evalDeBoor(r.s.startTime(), 1) - v.front()).cwiseAbs().maxCoeff(),
              1e-10 * derivScale(r.s, 1));
    EXPECT_LT((r.s.evalDeBoor(r.s.endTime(), 1) - v.back()).cwiseAbs().maxCoeff(),
              1e-10 * derivScale(r.s, 1));
  }
}

// Position and velocity control points of every interval, in every basis, reproduce the
// curve and its derivative; the velocity of each interval lies in the triangle of its
// MINVO and Bernstein velocity points (including the last interval).
TEST_P(SplineByNumPol, BasisControlPointsReproduceTheIntervals) {
  const int num_pol = GetParam();
  for (const RandomSpline& r : randomSplines(50 + num_pol, num_pol, 3)) {
    for (Basis b : {Basis::kMinvo, Basis::kBernstein, Basis::kBSpline}) {
      const Mat4 A3 = b == Basis::kMinvo ? minvoMatrix3() : bernsteinMatrix3();
      const Mat3 A2 = b == Basis::kMinvo ? minvoMatrix2() : bernsteinMatrix2();
      for (int j = 0; j < num_pol; ++j) {
        const Mat34 P = r.s.positionControlPoints(j, b);
        const Mat33 V = r.s.velocityControlPoints(j, b);
        const Mat4 Ap = b == Basis::kBSpline ? Mat4(clampedPositionMatrix(num_pol, j)) : A3;
        const Mat3 Av = b == Basis::kBSpline ? Mat3(clampedVelocityMatrix(num_pol, j)) : A2;
        Mat4 M;
        M.topRows<3>() = P;
        M.row(3).setOnes();
        Eigen::Matrix<double, 4, 3> Mv;
        Mv.topRows<3>() = V;
        Mv.row(3).setOnes();
        for (int k = 0; k <= 100; ++k) {
          const double u = k / 100.0;
          const double t = r.s.startTime() + (j + u) * r.s.dt();
          const Vec3 p = r.ref.eval(t), vel = r.ref.eval(t, 1);
          EXPECT_LT((P * Ap * Eigen::Vector4d(u * u * u, u * u, u, 1) - p).cwiseAbs().maxCoeff(),
                    1e-10 * derivScale(r.s, 0))
              << toString(b) << " j " << j << " u " << u;
          EXPECT_LT((V * Av * Eigen::Vector3d(u * u, u, 1) - vel).cwiseAbs().maxCoeff(),
                    1e-10 * derivScale(r.s, 1))
              << toString(b) << " velocity j " << j << " u " << u;
          if (b == Basis::kBSpline) continue;
          // Barycentric coordinates of v in the velocity triangle (least squares, exact here).
          Eigen::Vector4d rhs;
          rhs << vel, 1.0;
          const Eigen::Vector3d lambda = Mv.colPivHouseholderQr().solve(rhs);
          EXPECT_LT((Mv * lambda - rhs).norm(), 1e-8 * derivScale(r.s, 1));
          EXPECT_GE(lambda.minCoeff(), -1e-9) << toString(b) << " velocity j " << j << " u " << u;
        }
      }
    }
  }
}

// initialControlPoints: the spline starts with the requested position, velocity and
// acceleration, whatever the remaining control points are.
TEST_P(SplineByNumPol, InitialControlPointsGiveTheStartState) {
  const int num_pol = GetParam();
  if (num_pol < 2) GTEST_SKIP() << "initialControlPoints assumes t_5 - t_2 = 2 dt";
  auto rng = makeRng(60 + num_pol);
  const int count = testCount(10);
  for (int it = 0; it < count; ++it) {
    const double t_in = uniform(rng, -10.0, 10.0), dt = uniform(rng, 0.05, 2.0);
    const Vec3 p = randomVec3(rng, -10.0, 10.0), v = randomVec3(rng, -4.0, 4.0),
               a = randomVec3(rng, -20.0, 20.0);
    std::vector<Vec3> q(num_pol + 3);
    for (Vec3& x : q) x = randomVec3(rng, -10.0, 10.0);
    initialControlPoints(p, v, a, dt, &q[0], &q[1], &q[2]);
    const ClampedBSpline s(t_in, dt, q);
    const ReferenceSpline ref = referenceClamped(t_in, dt, q);
    EXPECT_LT((s.evalDeBoor(t_in, 0) - p).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_LT((s.evalDeBoor(t_in, 1) - v).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_LT((s.evalDeBoor(t_in, 2) - a).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_LT((ref.eval(t_in, 0) - p).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_LT((ref.eval(t_in, 1) - v).cwiseAbs().maxCoeff(), 1e-9 * (1.0 + 1.0 / dt));
    EXPECT_LT((ref.eval(t_in, 2) - a).cwiseAbs().maxCoeff(), 1e-9 * (1.0 + 1.0 / (dt * dt)));
    // One-sided differences from the start.
    const double h = 1e-6 * dt;
    const Vec3 fd = (-3.0 * s.eval(t_in) + 4.0 * s.eval(t_in + h) - s.eval(t_in + 2 * h)) / (2 * h);
    EXPECT_LT((fd - v).cwiseAbs().maxCoeff(), 1e-4 * (1.0 + v.norm() + a.norm() * dt));
  }
}

// q_{n-2} = q_{n-1} = q_n: the plan ends at rest at q_n.
TEST_P(SplineByNumPol, RepeatedLastControlPointsEndAtRest) {
  const int num_pol = GetParam();
  for (const RandomSpline& r : randomSplines(70 + num_pol, num_pol, 10)) {
    std::vector<Vec3> q = r.s.controlPoints();
    const int n = num_pol + 2;
    q[n - 1] = q[n - 2];
    q[n] = q[n - 2];
    const ClampedBSpline s(r.s.startTime(), r.s.dt(), q);
    const double tf = s.endTime();
    EXPECT_LT((s.evalDeBoor(tf, 0) - q[n]).cwiseAbs().maxCoeff(), 1e-9);
    for (int d = 1; d <= 2; ++d) {
      EXPECT_LT(s.evalDeBoor(tf, d).cwiseAbs().maxCoeff(), 1e-9) << "deriv " << d;
      EXPECT_LT(s.eval(tf, d).cwiseAbs().maxCoeff(), 1e-9) << "deriv " << d;
      EXPECT_LT(referenceClamped(s.startTime(), s.dt(), q).eval(tf, d).cwiseAbs().maxCoeff(), 1e-9)
          << "deriv " << d;
    }
    const std::vector<Vec3> v = s.velocityControlPoints();
    EXPECT_EQ(v[n - 1], Vec3::Zero());
    EXPECT_EQ(v[n - 2], Vec3::Zero());
    EXPECT_EQ(s.accelerationControlPoints().back(), Vec3::Zero());
  }
}

// The wire form: one exact cubic per interval over absolute times, equal to the spline in
// every interval (the first two and last two included) and holding after the end.
TEST_P(SplineByNumPol, ToPiecewiseReproducesTheSpline) {
  const int num_pol = GetParam();
  for (const RandomSpline& r : randomSplines(80 + num_pol, num_pol, 5)) {
    const PiecewisePolynomial pp = r.s.toPiecewise();
    ASSERT_EQ(pp.validate(), "");
    ASSERT_EQ(pp.numSegments(), num_pol);
    for (int j = 0; j <= num_pol; ++j) {
      EXPECT_NEAR(pp.times[j], r.s.startTime() + j * r.s.dt(), 1e-12 * (1 + std::abs(pp.times[j])));
    }
    for (int j = 0; j < num_pol; ++j) {
      const double h = pp.times[j + 1] - pp.times[j];
      for (int k = 0; k <= 200; ++k) {
        const double u = k / 200.0, t = pp.times[j] + u * h;
        // The segment's own cubic, evaluated directly from its coefficients.
        EXPECT_LT((cubicAt(pp.coeffs[j], u) - r.s.evalDeBoor(t)).cwiseAbs().maxCoeff(), 1e-9)
            << "num_pol " << num_pol << " segment " << j << " u " << u;
        EXPECT_LT((pp.eval(t) - r.ref.eval(t)).cwiseAbs().maxCoeff(), 1e-9)
            << "num_pol " << num_pol << " segment " << j << " u " << u;
        EXPECT_LT((pp.eval(t, 1) - r.s.evalDeBoor(t, 1)).cwiseAbs().maxCoeff(),
                  1e-9 * derivScale(r.s, 1));
        EXPECT_LT((pp.eval(t, 2) - r.s.evalDeBoor(t, 2)).cwiseAbs().maxCoeff(),
                  1e-9 * derivScale(r.s, 2));
      }
    }
    EXPECT_LT((pp.eval(r.s.endTime() + 5.0) - r.s.evalDeBoor(r.s.endTime())).norm(), 1e-9);
    EXPECT_LT((pp.eval(r.s.startTime() - 5.0) - r.s.evalDeBoor(r.s.startTime())).norm(), 1e-9);
  }
}

INSTANTIATE_TEST_SUITE_P(NumPol, SplineByNumPol, ::testing::Range(1, 9));

TEST(ClampedBSpline, EvaluationHoldsOutsideTheSpan) {
  auto rng = makeRng(90);
  const RandomSpline r = randomSpline(rng, 4);
  for (int d = 0; d <= 2; ++d) {
    EXPECT_EQ(r.s.evalDeBoor(r.s.startTime() - 3.0, d), r.s.evalDeBoor(r.s.startTime(), d));
    EXPECT_EQ(r.s.evalDeBoor(r.s.endTime() + 3.0, d), r.s.evalDeBoor(r.s.endTime(), d));
  }
  EXPECT_LT((r.s.evalDeBoor(r.s.startTime()) - r.s.controlPoints().front()).norm(), 1e-12);
  EXPECT_LT((r.s.evalDeBoor(r.s.endTime()) - r.s.controlPoints().back()).norm(), 1e-12);
}

TEST(ClampedBSpline, IsValidRejectsBadInput) {
  std::vector<Vec3> q(5, Vec3::Zero());
  EXPECT_TRUE(ClampedBSpline(0.0, 0.5, q).isValid());
  EXPECT_FALSE(ClampedBSpline(0.0, 0.0, q).isValid());
  EXPECT_FALSE(ClampedBSpline(0.0, -1.0, q).isValid());
  EXPECT_FALSE(ClampedBSpline(0.0, std::nan(""), q).isValid());
  EXPECT_FALSE(ClampedBSpline(std::nan(""), 0.5, q).isValid());
  EXPECT_FALSE(ClampedBSpline(0.0, 0.5, std::vector<Vec3>(3, Vec3::Zero())).isValid());
  q[2].y() = std::nan("");
  EXPECT_FALSE(ClampedBSpline(0.0, 0.5, q).isValid());
}

}  // namespace
}  // namespace mader::test
