// Basis matrices: partition of unity and non-negativity of MINVO and Bernstein bases, exact
// clamped B-spline interval matrices against an independent Cox-de Boor evaluation, curve
// enclosure by the per-interval MINVO and Bernstein control points, enclosed volumes, and
// the conversion of power coefficients to control points.
#include "mader/basis.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "mader/bspline.hpp"
#include "spline_util.hpp"
#include "test_util.hpp"

namespace mader::test {
namespace {

constexpr int kDenseSamples = 2001;

Eigen::Vector4d powers3(double u) { return Eigen::Vector4d(u * u * u, u * u, u, 1.0); }
Eigen::Vector3d powers2(double u) { return Eigen::Vector3d(u * u, u, 1.0); }

// Every column sums to 0 except the constant one (the last), which sums to 1.
template <typename M>
void expectPartitionOfUnity(const M& A, double tol, const char* what) {
  const Eigen::RowVectorXd s = A.colwise().sum();
  for (int c = 0; c + 1 < s.size(); ++c) EXPECT_NEAR(s(c), 0.0, tol) << what << " column " << c;
  EXPECT_NEAR(s(s.size() - 1), 1.0, tol) << what << " constant column";
}

// The basis polynomials (rows) evaluated densely on [0, 1]: all >= -tol. Returns the
// smallest value of each row.
template <typename M, typename Pw>
Eigen::VectorXd expectNonNegative(const M& A, const Pw& powers, double tol, const char* what) {
  Eigen::VectorXd mins = Eigen::VectorXd::Constant(A.rows(), 1e300);
  for (int i = 0; i < kDenseSamples; ++i) {
    const double u = static_cast<double>(i) / (kDenseSamples - 1);
    const Eigen::VectorXd b = A * powers(u);
    mins = mins.cwiseMin(b);
    EXPECT_NEAR(b.sum(), 1.0, 1e-12) << what << " u=" << u;
  }
  for (int r = 0; r < A.rows(); ++r) EXPECT_GE(mins(r), -tol) << what << " row " << r;
  return mins;
}

TEST(Basis, MinvoAndBernsteinArePartitionsOfUnity) {
  expectPartitionOfUnity(minvoMatrix3(), 1e-14, "minvo3");
  expectPartitionOfUnity(minvoMatrix2(), 1e-14, "minvo2");
  expectPartitionOfUnity(bernsteinMatrix3(), 0.0, "bernstein3");
  expectPartitionOfUnity(bernsteinMatrix2(), 0.0, "bernstein2");
}

TEST(Basis, MinvoAndBernsteinAreNonNegativeOnTheUnitInterval) {
  const Eigen::VectorXd m3 = expectNonNegative(minvoMatrix3(), powers3, 1e-12, "minvo3");
  const Eigen::VectorXd m2 = expectNonNegative(minvoMatrix2(), powers2, 1e-12, "minvo2");
  expectNonNegative(bernsteinMatrix3(), powers3, 0.0, "bernstein3");
  expectNonNegative(bernsteinMatrix2(), powers2, 0.0, "bernstein2");
  // A MINVO basis is tight: every basis polynomial touches zero somewhere on [0, 1].
  for (int r = 0; r < 4; ++r) EXPECT_LT(m3(r), 1e-6) << "minvo3 row " << r;
  for (int r = 0; r < 3; ++r) EXPECT_LT(m2(r), 1e-6) << "minvo2 row " << r;
}

TEST(Basis, BernsteinMatchesBinomialForm) {
  for (int i = 0; i <= 100; ++i) {
    const double u = i / 100.0, w = 1.0 - u;
    const Eigen::Vector4d b3(w * w * w, 3 * u * w * w, 3 * u * u * w, u * u * u);
    const Eigen::Vector3d b2(w * w, 2 * u * w, u * u);
    EXPECT_LT((bernsteinMatrix3() * powers3(u) - b3).cwiseAbs().maxCoeff(), 1e-14);
    EXPECT_LT((bernsteinMatrix2() * powers2(u) - b2).cwiseAbs().maxCoeff(), 1e-14);
  }
}

// bsplineIntervalMatrix for random knot vectors (with repeated knots) and several degrees:
// rows agree with the Cox-de Boor basis functions evaluated directly.
TEST(Basis, IntervalMatrixMatchesCoxDeBoorOnRandomKnots) {
  auto rng = makeRng(11);
  const int count = testCount(40);
  for (int it = 0; it < count; ++it) {
    const int degree = 1 + it % 4;
    const int num_knots = 2 * degree + 2 + static_cast<int>(rng() % 6);
    std::vector<double> k(num_knots);
    double t = uniform(rng, -2.0, 2.0);
    for (int i = 0; i < num_knots; ++i) {
      k[i] = t;
      if (uniform(rng, 0.0, 1.0) < 0.7) t += uniform(rng, 0.2, 2.0);  // else a repeated knot
    }
    ReferenceSpline ref;
    ref.degree = degree;
    ref.knots = k;
    for (int span = degree; span + degree + 1 < num_knots; ++span) {
      if (!(k[span + 1] > k[span])) continue;
      const Eigen::MatrixXd A = bsplineIntervalMatrix(degree, k, span);
      ASSERT_EQ(A.rows(), degree + 1);
      ASSERT_EQ(A.cols(), degree + 1);
      expectPartitionOfUnity(A, 1e-12, "random knots");
      for (int s = 0; s <= 50; ++s) {
        const double u = s / 50.0;
        const double tt = k[span] + u * (k[span + 1] - k[span]);
        Eigen::VectorXd pw(degree + 1);
        for (int e = 0; e <= degree; ++e) pw(e) = std::pow(u, degree - e);
        const Eigen::VectorXd b = A * pw;
        for (int r = 0; r <= degree; ++r) {
          // Use the span's own polynomial at its closed right end.
          EXPECT_NEAR(b(r), ref.basis(span - degree + r, degree, 0, tt, span), 1e-11)
              << "degree " << degree << " span " << span << " row " << r << " u " << u;
        }
      }
    }
  }
}

class ClampedMatrices : public ::testing::TestWithParam<int> {};

// The interval-matrix tests' splines: t_in in [-5, 5], dt in [0.1, 2], q in [-q_range, q_range].
SplineRanges intervalRanges(double q_range) { return {5.0, 0.1, 2.0, q_range}; }

TEST_P(ClampedMatrices, PositionMatricesArePartitionsOfUnity) {
  const int num_pol = GetParam();
  for (int j = 0; j < num_pol; ++j) {
    expectPartitionOfUnity(clampedPositionMatrix(num_pol, j), 1e-12, "A_bs(j)");
    expectNonNegative(clampedPositionMatrix(num_pol, j), powers3, 1e-12, "A_bs(j)");
    expectPartitionOfUnity(clampedVelocityMatrix(num_pol, j), 1e-12, "A_vel(j)");
    expectNonNegative(clampedVelocityMatrix(num_pol, j), powers2, 1e-12, "A_vel(j)");
  }
}

// Q_j A_bs(j) [u^3 u^2 u 1] against the Cox-de Boor reference and against evalDeBoor, in
// every interval (the first two and the last two differ from the uniform matrix).
TEST_P(ClampedMatrices, PositionMatrixAgreesWithDirectEvaluation) {
  const int num_pol = GetParam();
  for (const RandomSpline& r : randomSplines(100 + num_pol, num_pol, 5, intervalRanges(10.0))) {
    for (int j = 0; j < num_pol; ++j) {
      Mat34 Q;
      for (int m = 0; m < 4; ++m) Q.col(m) = r.q[j + m];
      const Mat4& A = clampedPositionMatrix(num_pol, j);
      for (int k = 0; k <= 200; ++k) {
        const double u = k / 200.0;
        const double t = r.t_in + (j + u) * r.dt;
        const Vec3 p = Q * A * powers3(u);
        EXPECT_LT((p - r.ref.eval(t)).cwiseAbs().maxCoeff(), 1e-10)
            << "num_pol " << num_pol << " j " << j << " u " << u;
        EXPECT_LT((p - r.s.evalDeBoor(t)).cwiseAbs().maxCoeff(), 1e-10)
            << "num_pol " << num_pol << " j " << j << " u " << u;
      }
    }
  }
}

// [v_j v_{j+1} v_{j+2}] A_vel(j) [u^2 u 1] / against the derivative of the reference and
// evalDeBoor(t, 1), with v_k = 3 (q_{k+1} - q_k) / (t_{k+4} - t_{k+1}) from the definition.
TEST_P(ClampedMatrices, VelocityMatrixAgreesWithDerivative) {
  const int num_pol = GetParam();
  for (const RandomSpline& r : randomSplines(200 + num_pol, num_pol, 5, intervalRanges(10.0))) {
    const std::vector<double> K = clampedKnots(r.t_in, r.dt, num_pol);
    std::vector<Vec3> v(r.q.size() - 1);
    for (size_t k = 0; k + 1 < r.q.size(); ++k)
      v[k] = 3.0 * (r.q[k + 1] - r.q[k]) / (K[k + 4] - K[k + 1]);
    for (int j = 0; j < num_pol; ++j) {
      Mat33 V;
      for (int m = 0; m < 3; ++m) V.col(m) = v[j + m];
      const Mat3& A = clampedVelocityMatrix(num_pol, j);
      for (int k = 0; k <= 200; ++k) {
        const double u = k / 200.0;
        const double t = r.t_in + (j + u) * r.dt;
        const Vec3 vel = V * A * powers2(u);
        const double tol = 1e-10 * (1.0 + 1.0 / r.dt);
        EXPECT_LT((vel - r.ref.eval(t, 1)).cwiseAbs().maxCoeff(), tol)
            << "num_pol " << num_pol << " j " << j << " u " << u;
        EXPECT_LT((vel - r.s.evalDeBoor(t, 1)).cwiseAbs().maxCoeff(), tol)
            << "num_pol " << num_pol << " j " << j << " u " << u;
      }
    }
  }
}

TEST_P(ClampedMatrices, InteriorMatricesAreTheUniformOnes) {
  const int num_pol = GetParam();
  Mat4 uniform3;
  uniform3 << -1, 3, -3, 1,  //
      3, -6, 0, 4,           //
      -3, 3, 3, 1,           //
      1, 0, 0, 0;
  uniform3 /= 6.0;
  Mat3 uniform2;
  uniform2 << 1, -2, 1,  //
      -2, 2, 1,          //
      1, 0, 0;
  uniform2 /= 2.0;
  int checked = 0;
  for (int j = 2; j <= num_pol - 3; ++j, ++checked) {
    EXPECT_LT((clampedPositionMatrix(num_pol, j) - uniform3).cwiseAbs().maxCoeff(), 1e-14)
        << "num_pol " << num_pol << " j " << j;
  }
  // The degree-2 derivative spline is uniform on intervals 1 .. num_pol - 2.
  for (int j = 1; j <= num_pol - 2; ++j) {
    EXPECT_LT((clampedVelocityMatrix(num_pol, j) - uniform2).cwiseAbs().maxCoeff(), 1e-14)
        << "num_pol " << num_pol << " j " << j;
  }
  // The end intervals are not the uniform matrix (that was the reference implementation's bug).
  EXPECT_GT((clampedPositionMatrix(num_pol, 0) - uniform3).cwiseAbs().maxCoeff(), 1e-3);
  EXPECT_GT((clampedPositionMatrix(num_pol, num_pol - 1) - uniform3).cwiseAbs().maxCoeff(), 1e-3);
  EXPECT_EQ(checked, std::max(0, num_pol - 4));
}

// The curve of every interval lies in the tetrahedron of its MINVO points and of its
// Bernstein points: barycentric coordinates (4x4 solve) of densely sampled points >= 0.
TEST_P(ClampedMatrices, IntervalCurveIsInsideMinvoAndBernsteinTetrahedra) {
  const int num_pol = GetParam();
  for (const RandomSpline& r : randomSplines(300 + num_pol, num_pol, 5, intervalRanges(3.0))) {
    for (Basis b : {Basis::kMinvo, Basis::kBernstein, Basis::kBSpline}) {
      for (int j = 0; j < num_pol; ++j) {
        const Mat34 P = r.s.positionControlPoints(j, b);
        Mat4 M;
        M.topRows<3>() = P;
        M.row(3).setOnes();
        const Eigen::FullPivLU<Mat4> lu(M);
        ASSERT_TRUE(lu.isInvertible()) << toString(b) << " j " << j;
        double worst = 1.0;
        for (int k = 0; k <= 400; ++k) {
          const double u = k / 400.0;
          Eigen::Vector4d rhs;
          rhs << r.ref.eval(r.t_in + (j + u) * r.dt), 1.0;
          const Eigen::Vector4d lambda = lu.solve(rhs);
          EXPECT_LT((M * lambda - rhs).norm(), 1e-9);
          worst = std::min(worst, lambda.minCoeff());
        }
        EXPECT_GE(worst, -1e-9) << toString(b) << " num_pol " << num_pol << " j " << j;
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(NumPol, ClampedMatrices, ::testing::Range(1, 9));

double tetraVolume(const Mat34& P) {
  Mat3 E;
  for (int k = 0; k < 3; ++k) E.col(k) = P.col(k + 1) - P.col(0);
  return std::abs(E.determinant()) / 6.0;
}

// Power coefficients of random cubics -> control points in the three bases: the MINVO
// tetrahedron is the smallest (published: 2.36x smaller than Bernstein, 254.9x than B-spline).
TEST(Basis, MinvoTetrahedronIsSmallerThanBernsteinAndBSpline) {
  auto rng = makeRng(400);
  const int count = testCount(200);
  int smaller_be = 0, smaller_bs = 0, used = 0;
  double sum_be = 0.0, sum_bs = 0.0;
  for (int it = 0; it < count; ++it) {
    const Mat34 C = randomCubic(rng, -5.0, 5.0);
    const double vm = tetraVolume(cubicControlPoints(C, Basis::kMinvo));
    const double vb = tetraVolume(cubicControlPoints(C, Basis::kBernstein));
    const double vs = tetraVolume(cubicControlPoints(C, Basis::kBSpline));
    if (vm < 1e-9) continue;
    ++used;
    smaller_be += vm < vb;
    smaller_bs += vm < vs;
    sum_be += vb / vm;
    sum_bs += vs / vm;
  }
  ASSERT_GT(used, count / 2);
  const double mean_be = sum_be / used, mean_bs = sum_bs / used;
  EXPECT_GE(smaller_be, 0.99 * used);
  EXPECT_EQ(smaller_bs, used);
  EXPECT_GT(mean_be, 1.5);
  EXPECT_NEAR(mean_be, 2.36, 0.01);
  EXPECT_NEAR(mean_bs, 254.9, 0.5);
  RecordProperty("mean_bernstein_over_minvo", std::to_string(mean_be));
  RecordProperty("mean_bspline_over_minvo", std::to_string(mean_bs));
}

// cubicControlPoints: the curve the returned points define in each basis (evaluated with an
// independent formula per basis) is the cubic given by the power coefficients.
TEST(Basis, CubicControlPointsRoundTrip) {
  auto rng = makeRng(500);
  const int count = testCount(50);
  for (int it = 0; it < count; ++it) {
    const Mat34 C = randomCubic(rng, -5.0, 5.0);
    const Mat34 Pm = cubicControlPoints(C, Basis::kMinvo);
    const Mat34 Pb = cubicControlPoints(C, Basis::kBernstein);
    const Mat34 Ps = cubicControlPoints(C, Basis::kBSpline);
    for (int k = 0; k <= 100; ++k) {
      const double u = k / 100.0, w = 1.0 - u;
      const Vec3 p = cubicAt(C, u);
      // MINVO: the documented matrix (its invariants are tested above).
      EXPECT_LT((Pm * minvoMatrix3() * powers3(u) - p).cwiseAbs().maxCoeff(), 1e-10);
      // Bernstein: de Casteljau.
      Vec3 b[4] = {Pb.col(0), Pb.col(1), Pb.col(2), Pb.col(3)};
      for (int r = 1; r < 4; ++r) {
        for (int i = 0; i < 4 - r; ++i) b[i] = w * b[i] + u * b[i + 1];
      }
      EXPECT_LT((b[0] - p).cwiseAbs().maxCoeff(), 1e-10);
      // Uniform cubic B-spline segment.
      const Vec3 s =
          (w * w * w * Ps.col(0) + (3 * u * u * u - 6 * u * u + 4) * Ps.col(1) +
           (-3 * u * u * u + 3 * u * u + 3 * u + 1) * Ps.col(2) + u * u * u * Ps.col(3)) /
          6.0;
      EXPECT_LT((s - p).cwiseAbs().maxCoeff(), 1e-10);
    }
  }
}

// positionConversion / velocityConversion: identity for the B-spline basis, and the same
// points as converting the interval's power coefficients.
TEST(Basis, ConversionsAgreeWithPowerCoefficients) {
  auto rng = makeRng(600);
  for (int num_pol = 1; num_pol <= 8; ++num_pol) {
    std::vector<Vec3> q(num_pol + 3);
    for (Vec3& p : q) p = randomVec3(rng, -3.0, 3.0);
    for (int j = 0; j < num_pol; ++j) {
      EXPECT_EQ(positionConversion(Basis::kBSpline, num_pol, j), Mat4::Identity());
      EXPECT_EQ(velocityConversion(Basis::kBSpline, num_pol, j), Mat3::Identity());
      Mat34 Q;
      for (int m = 0; m < 4; ++m) Q.col(m) = q[j + m];
      const Mat34 coeffs = Q * clampedPositionMatrix(num_pol, j);
      for (Basis b : {Basis::kMinvo, Basis::kBernstein}) {
        EXPECT_LT((Q * positionConversion(b, num_pol, j) - cubicControlPoints(coeffs, b))
                      .cwiseAbs()
                      .maxCoeff(),
                  1e-10)
            << toString(b) << " num_pol " << num_pol << " j " << j;
      }
    }
  }
}

}  // namespace
}  // namespace mader::test
