// The separating-plane LPs (the dedicated solver first, and GLPK alone) against cases whose
// answer is known by construction and against a brute-force oracle (two finite sets are
// strictly separable iff the origin is outside the convex hull of their Minkowski
// difference); the maximum-margin plane against duality bounds; reuse of one object,
// degenerate and bad input.
#include "mader/separator.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <tuple>
#include <vector>

#include "test_util.hpp"

namespace mader::test {
namespace {

// Feasibility tolerance on the margin-1 inequalities (GLPK's primal bound tolerance).
constexpr double kMarginTol = 1e-7;

// Worst violation of n.c + d >= 1 (c in C) and n.q + d <= -1 (q in Q).
double planeViolation(const Plane& pl, const Points3& C, const Points3& Q) {
  double worst = -std::numeric_limits<double>::infinity();
  for (Eigen::Index i = 0; i < C.cols(); ++i)
    worst = std::max(worst, 1.0 - pl.n.dot(C.col(i)) - pl.d);
  for (Eigen::Index i = 0; i < Q.cols(); ++i)
    worst = std::max(worst, pl.n.dot(Q.col(i)) + pl.d + 1.0);
  return worst;
}

// The plane satisfies both margin inequalities, up to the LP tolerance and the rounding of
// n.x + d for points far from the origin.
void expectSeparates(const Plane& pl, const Points3& C, const Points3& Q) {
  ASSERT_TRUE(pl.n.allFinite() && std::isfinite(pl.d));
  double size = std::abs(pl.d);
  for (Eigen::Index i = 0; i < C.cols(); ++i) size = std::max(size, pl.n.norm() * C.col(i).norm());
  for (Eigen::Index i = 0; i < Q.cols(); ++i) size = std::max(size, pl.n.norm() * Q.col(i).norm());
  EXPECT_LE(planeViolation(pl, C, Q), kMarginTol + 1e-12 * size)
      << "n " << pl.n.transpose() << " d " << pl.d;
}

// The point of conv(M) closest to the origin, by brute force over every simplex of at most 3
// points of M (the closest point of a polytope not containing the origin lies on such a
// face): the projection of the origin onto the simplex's affine hull, kept when its
// barycentric coordinates are non-negative. Assumes the origin is outside conv(M).
Vec3 closestToOrigin(const Points3& M) {
  const int m = static_cast<int>(M.cols());
  Vec3 best = M.col(0);
  auto consider = [&](const std::vector<int>& idx) {
    const Vec3 m0 = M.col(idx[0]);
    const int k = static_cast<int>(idx.size()) - 1;
    Vec3 z = m0;
    if (k > 0) {
      Eigen::MatrixXd D(3, k);
      for (int i = 0; i < k; ++i) D.col(i) = M.col(idx[i + 1]) - m0;
      const Eigen::MatrixXd G = D.transpose() * D;
      Eigen::FullPivLU<Eigen::MatrixXd> lu(G);
      if (lu.rank() < k) return;
      const Eigen::VectorXd mu = lu.solve(-D.transpose() * m0);
      if (mu.minCoeff() < -1e-12 || mu.sum() > 1.0 + 1e-12) return;
      z = m0 + D * mu;
    }
    if (z.norm() < best.norm()) best = z;
  };
  for (int a = 0; a < m; ++a) {
    consider({a});
    for (int b = a + 1; b < m; ++b) {
      consider({a, b});
      for (int c = b + 1; c < m; ++c) consider({a, b, c});
    }
  }
  return best;
}

Points3 minkowskiDifference(const Points3& C, const Points3& Q) {
  Points3 M(3, C.cols() * Q.cols());
  for (Eigen::Index i = 0; i < C.cols(); ++i) {
    for (Eigen::Index k = 0; k < Q.cols(); ++k) M.col(i * Q.cols() + k) = C.col(i) - Q.col(k);
  }
  return M;
}

// Signed depth of the origin in conv({c - q}): > 0 outside (separable), < 0 strictly inside.
double minkowskiExcess(const Points3& C, const Points3& Q) {
  return HullOracle(minkowskiDifference(C, Q)).excess(Vec3::Zero());
}

// Two clusters C (nc points) and Q (nq points) on either side of a random plane with normal
// n, with a gap: (C, Q, n).
std::tuple<Points3, Points3, Vec3> separableByConstruction(std::mt19937& rng, int nc, int nq) {
  const Vec3 n = randomUnitVec3(rng);
  const Vec3 o = randomVec3(rng, -20.0, 20.0);
  const double gap = uniform(rng, 0.01, 1.0);
  Points3 C(3, nc), Q(3, nq);
  for (int i = 0; i < nc; ++i) {
    Vec3 p = o + randomVec3(rng, -3.0, 3.0);
    p += (gap - n.dot(p - o) + std::abs(n.dot(p - o))) * n;  // n.(p - o) >= gap
    C.col(i) = p;
  }
  for (int i = 0; i < nq; ++i) {
    Vec3 p = o + randomVec3(rng, -3.0, 3.0);
    p -= (gap + n.dot(p - o) + std::abs(n.dot(p - o))) * n;  // n.(p - o) <= -gap
    Q.col(i) = p;
  }
  return {C, Q, n};
}

TEST(SeparatorLP, SeparableByConstructionReturnsAValidPlane) {
  auto rng = makeRng(1);
  SeparatorLP lp;
  const int count = testCount(300);
  for (int it = 0; it < count; ++it) {
    const int nc = 1 + static_cast<int>(rng() % 16), nq = 1 + static_cast<int>(rng() % 8);
    auto [C, Q, n] = separableByConstruction(rng, nc, nq);
    Plane pl;
    ASSERT_TRUE(lp.separate(C, Q, &pl)) << "case " << it;
    expectSeparates(pl, C, Q);
  }
}

TEST(SeparatorLP, PointOfQInsideHullOfCIsInseparable) {
  auto rng = makeRng(2);
  SeparatorLP lp;
  const int count = testCount(300);
  for (int it = 0; it < count; ++it) {
    const int nc = 1 + static_cast<int>(rng() % 12), nq = 1 + static_cast<int>(rng() % 6);
    const Points3 C = randomPoints(rng, nc, -5.0, 5.0);
    Points3 Q = randomPoints(rng, nq, -5.0, 5.0);
    // One point of Q is a convex combination of points of C (possibly a vertex of C).
    Eigen::VectorXd w(nc);
    for (int i = 0; i < nc; ++i) w(i) = uniform(rng, 0.0, 1.0) * (rng() % 3 != 0);
    if (w.sum() == 0.0) w(0) = 1.0;
    w /= w.sum();
    Q.col(static_cast<int>(rng() % nq)) = C * w;
    Plane pl;
    EXPECT_FALSE(lp.separate(C, Q, &pl)) << "case " << it;
    // And the other way round.
    EXPECT_FALSE(lp.separate(Q, C, &pl)) << "case " << it;
  }
}

TEST(SeparatorLP, InterleavedClustersAreInseparable) {
  auto rng = makeRng(3);
  SeparatorLP lp;
  const int count = testCount(100);
  for (int it = 0; it < count; ++it) {
    // Q's segment pierces C's triangle.
    const Vec3 a = randomVec3(rng, -5, 5), b = randomVec3(rng, -5, 5), c = randomVec3(rng, -5, 5);
    const Vec3 nrm = (b - a).cross(c - a);
    if (nrm.norm() < 1e-2) continue;
    const Vec3 inside = (a + b + c) / 3.0 + 0.3 * (a - (a + b + c) / 3.0);
    const Vec3 dir = nrm.normalized() + 0.5 * randomVec3(rng);
    Points3 C(3, 3), Q(3, 2);
    C << a, b, c;
    Q.col(0) = inside + uniform(rng, 0.1, 3.0) * dir;
    Q.col(1) = inside - uniform(rng, 0.1, 3.0) * dir;
    EXPECT_FALSE(lp.separate(C, Q, nullptr)) << "case " << it;
  }
}

// Small random sets (2..4 points each), decided by the Minkowski-difference oracle.
TEST(SeparatorLP, AgreesWithBruteForceOracleOnSmallSets) {
  auto rng = makeRng(4);
  SeparatorLP lp;
  const int count = testCount(1000);
  int separable = 0, inseparable = 0;
  for (int it = 0; it < count; ++it) {
    const int nc = 2 + static_cast<int>(rng() % 3), nq = 2 + static_cast<int>(rng() % 3);
    const Vec3 shift = randomVec3(rng, -0.2, 0.2);
    Points3 C = randomPoints(rng, nc, -1.0, 1.0);
    const Points3 Q = randomPoints(rng, nq, -1.0, 1.0);
    C.colwise() += shift;
    const double e = minkowskiExcess(C, Q);
    if (std::abs(e) < 1e-3) continue;  // touching within noise: no clear answer
    Plane pl, pg;
    const bool got = lp.separate(C, Q, &pl);
    const bool got_glpk = lp.separateGlpk(C, Q, &pg);
    EXPECT_EQ(got_glpk, e > 0.0) << "case " << it << " excess " << e;
    if (got_glpk) expectSeparates(pg, C, Q);
    if (e > 0.0) {
      ++separable;
      EXPECT_TRUE(got) << "case " << it << " excess " << e;
      if (got) expectSeparates(pl, C, Q);
    } else {
      ++inseparable;
      EXPECT_FALSE(got) << "case " << it << " excess " << e;
    }
  }
  // Both outcomes must be exercised.
  EXPECT_GT(separable, count / 5);
  EXPECT_GT(inseparable, count / 5);
  RecordProperty("separable", separable);
  RecordProperty("inseparable", inseparable);
}

// Coplanar sets (a degenerate Minkowski difference) and coincident points.
TEST(SeparatorLP, DegenerateConfigurations) {
  SeparatorLP lp;
  Points3 C(3, 3), Q(3, 3);
  C << 0, 0, 1,  //
      0, 1, 0,   //
      0, 0, 0;
  Q = C;
  Q.row(0).array() += 2.0;  // same plane z = 0, shifted along x
  Plane pl;
  ASSERT_TRUE(lp.separate(C, Q, &pl));
  expectSeparates(pl, C, Q);
  // Touching at one point: not strictly separable.
  Q = C;
  Q.row(0).array() += 1.0;
  EXPECT_FALSE(lp.separate(C, Q, &pl));
  // Identical single points.
  Points3 p(3, 1);
  p.col(0) = Vec3(1, 2, 3);
  EXPECT_FALSE(lp.separate(p, p, &pl));
  // Two distinct single points, very close.
  Points3 r = p;
  r(2, 0) += 1e-4;
  ASSERT_TRUE(lp.separate(p, r, &pl));
  expectSeparates(pl, p, r);
  // Far from the origin.
  auto rng = makeRng(5);
  auto [Cf, Qf, n] = separableByConstruction(rng, 8, 4);
  Cf.colwise() += Vec3(1e3, -2e3, 5e2);
  Qf.colwise() += Vec3(1e3, -2e3, 5e2);
  ASSERT_TRUE(lp.separate(Cf, Qf, &pl));
  expectSeparates(pl, Cf, Qf);
}

// A plan's rest point enters the LPs as one point repeated four times (the octopus search) or
// once (the check), against the MINVO points of another agent's path, themselves often
// repeated (holds). Degenerate LPs like these once made GLPK's simplex cycle; both solvers
// must still answer, and as the oracle does.
TEST(SeparatorLP, RepeatedPointsAgreeWithTheOracle) {
  auto rng = makeRng(9);
  SeparatorLP lp;
  const int count = testCount(1000);
  int separable = 0, inseparable = 0;
  for (int it = 0; it < count; ++it) {
    const Vec3 q = randomVec3(rng, -1.0, 1.0);
    Points3 Q(3, 4);
    for (int k = 0; k < 4; ++k) Q.col(k) = q;
    const int nc = 1 + static_cast<int>(rng() % 4);
    Points3 C(3, 4 * nc);
    for (int k = 0; k < nc; ++k) {
      const Vec3 c = randomVec3(rng, -1.0, 1.0);
      for (int m = 0; m < 4; ++m) C.col(4 * k + m) = (rng() % 2) ? c : Vec3(randomVec3(rng, -1.0, 1.0));
    }
    const double e = minkowskiExcess(C, Q);
    if (std::abs(e) < 1e-3) continue;
    Plane pl;
    double margin = 0.0;
    const bool got = lp.separate(C, Q, &pl);
    const bool got_mm = lp.separateMaxMargin(C, Q, nullptr, &margin);
    EXPECT_EQ(got, e > 0.0) << "case " << it << " excess " << e;
    EXPECT_EQ(lp.separateGlpk(C, Q, nullptr), e > 0.0) << "case " << it << " excess " << e;
    EXPECT_EQ(got_mm, e > 0.0) << "case " << it << " excess " << e << " margin " << margin;
    if (got) expectSeparates(pl, C, Q);
    (e > 0.0 ? separable : inseparable)++;
  }
  // Both outcomes must be exercised.
  EXPECT_GT(separable, count / 20);
  EXPECT_GT(inseparable, count / 20);
}

TEST(SeparatorLP, NonFiniteInputIsRejected) {
  auto rng = makeRng(6);
  SeparatorLP lp;
  auto [C, Q, n] = separableByConstruction(rng, 6, 4);
  ASSERT_TRUE(lp.separate(C, Q, nullptr));
  for (double bad :
       {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
        -std::numeric_limits<double>::infinity()}) {
    Points3 Cb = C, Qb = Q;
    Cb(1, 2) = bad;
    Qb(2, 3) = bad;
    EXPECT_FALSE(lp.separate(Cb, Q, nullptr)) << bad;
    EXPECT_FALSE(lp.separate(C, Qb, nullptr)) << bad;
    EXPECT_FALSE(lp.separate(Points3(3, 0), Qb, nullptr)) << bad;
  }
  // The object still works afterwards.
  Plane pl;
  ASSERT_TRUE(lp.separate(C, Q, &pl));
  expectSeparates(pl, C, Q);
}

TEST(SeparatorLP, EmptyObstacleSetIsTriviallySeparable) {
  auto rng = makeRng(7);
  SeparatorLP lp;
  for (int it = 0; it < 10; ++it) {
    const Points3 Q = randomPoints(rng, 1 + it, -10.0, 10.0);
    Plane pl;
    ASSERT_TRUE(lp.separate(Points3(3, 0), Q, &pl));
    expectSeparates(pl, Points3(3, 0), Q);
  }
}

// One object over many calls with growing and shrinking sizes gives the same answers as a
// fresh object per call, and as the construction.
TEST(SeparatorLP, ReuseAcrossSizes) {
  auto rng = makeRng(8);
  SeparatorLP reused;
  const int count = testCount(200);
  long solves_before = reused.numSolves();
  for (int it = 0; it < count; ++it) {
    const int nc = 1 + static_cast<int>(rng() % 40), nq = 1 + static_cast<int>(rng() % 10);
    auto [C, Q, n] = separableByConstruction(rng, nc, nq);
    const bool make_inseparable = rng() % 2 == 0;
    if (make_inseparable) Q.col(0) = C.rowwise().mean();
    Plane pl;
    const bool got = reused.separate(C, Q, &pl);
    SeparatorLP fresh;
    const bool ref = fresh.separate(C, Q, nullptr);
    EXPECT_EQ(got, !make_inseparable) << "case " << it;
    EXPECT_EQ(got, ref) << "case " << it;
    if (got) expectSeparates(pl, C, Q);
  }
  EXPECT_GE(reused.numSolves() - solves_before, count);
  // The Mat34 overload.
  auto [C, Q, n] = separableByConstruction(rng, 5, 4);
  const Mat34 Q4 = Q;
  Plane pl;
  ASSERT_TRUE(reused.separate(C, Q4, &pl));
  expectSeparates(pl, C, Q);
}

// The maximum-margin plane: maximize t with n.c + d >= t, n.q + d <= -t, |n_k| <= 1. By
// duality t* = min over z in conv(C - Q) of ||z||_1 / 2, bracketed here by the Euclidean
// closest point z2: ||z2||_2 / 2 <= t* <= ||z2||_1 / 2; and no direction found by random
// search beats the returned margin.
void expectMaxMargin(SeparatorLP& lp, const Points3& C, const Points3& Q, std::mt19937& rng) {
  Plane pl;
  double t = 0.0;
  ASSERT_TRUE(lp.separateMaxMargin(C, Q, &pl, &t));
  ASSERT_GT(t, 0.0);
  expectSeparates(pl, C, Q);
  // Rescaled back, the normal lies in the unit box and both sides are tight (gap split evenly).
  EXPECT_LE((pl.n * t).cwiseAbs().maxCoeff(), 1.0 + 1e-9);
  double lo = 1e300, hi = -1e300;
  for (Eigen::Index i = 0; i < C.cols(); ++i) lo = std::min(lo, pl.n.dot(C.col(i)) + pl.d);
  for (Eigen::Index i = 0; i < Q.cols(); ++i) hi = std::max(hi, pl.n.dot(Q.col(i)) + pl.d);
  EXPECT_NEAR(lo, 1.0, 1e-6);
  EXPECT_NEAR(hi, -1.0, 1e-6);
  const Vec3 z = closestToOrigin(minkowskiDifference(C, Q));
  EXPECT_GE(t, 0.5 * z.norm() * (1.0 - 1e-7) - 1e-9);
  EXPECT_LE(t, 0.5 * z.lpNorm<1>() * (1.0 + 1e-7) + 1e-9);
  for (int k = 0; k < 200; ++k) {
    Vec3 n = randomVec3(rng);
    n /= n.cwiseAbs().maxCoeff();
    double cmin = 1e300, qmax = -1e300;
    for (Eigen::Index i = 0; i < C.cols(); ++i) cmin = std::min(cmin, n.dot(C.col(i)));
    for (Eigen::Index i = 0; i < Q.cols(); ++i) qmax = std::max(qmax, n.dot(Q.col(i)));
    EXPECT_LE(0.5 * (cmin - qmax), t * (1.0 + 1e-7) + 1e-9);
  }
}

TEST(SeparatorMaxMargin, KnownMargins) {
  SeparatorLP lp;
  Points3 c(3, 1), q(3, 1);
  c.col(0) = Vec3(1, 0, 0);
  q.col(0) = Vec3(-1, 0, 0);
  Plane pl;
  double t = 0.0;
  ASSERT_TRUE(lp.separateMaxMargin(c, q, &pl, &t));
  EXPECT_NEAR(t, 1.0, 1e-9);  // |n|_inf <= 1: n = (1, *, *) with the rest not helping
  EXPECT_NEAR(pl.n.dot(c.col(0)) + pl.d, 1.0, 1e-9);
  EXPECT_NEAR(pl.n.dot(q.col(0)) + pl.d, -1.0, 1e-9);
  // Along the diagonal the unit box allows n = (1, 1, 1): t = ||(1,1,1)||_1 / 2.
  c.col(0) = Vec3(11, 21, 31);
  q.col(0) = Vec3(10, 20, 30);
  ASSERT_TRUE(lp.separateMaxMargin(c, q, &pl, &t));
  EXPECT_NEAR(t, 1.5, 1e-9);
  EXPECT_LT((pl.n - Vec3::Constant(1.0 / 1.5)).norm(), 1e-9);
}

TEST(SeparatorMaxMargin, OptimalOnSeparableSets) {
  auto rng = makeRng(9);
  SeparatorLP lp;
  const int count = testCount(200);
  for (int it = 0; it < count; ++it) {
    const int nc = 1 + static_cast<int>(rng() % 5), nq = 1 + static_cast<int>(rng() % 4);
    auto [C, Q, n] = separableByConstruction(rng, nc, nq);
    SCOPED_TRACE(::testing::Message() << "case " << it);
    expectMaxMargin(lp, C, Q, rng);
  }
}

TEST(SeparatorMaxMargin, AgreesWithTheFeasibilityLp) {
  auto rng = makeRng(10);
  SeparatorLP lp, mm;
  const int count = testCount(500);
  int both = 0;
  for (int it = 0; it < count; ++it) {
    const int nc = 2 + static_cast<int>(rng() % 3), nq = 2 + static_cast<int>(rng() % 3);
    Points3 C = randomPoints(rng, nc, -1.0, 1.0);
    const Points3 Q = randomPoints(rng, nq, -1.0, 1.0);
    C.colwise() += randomVec3(rng, -0.2, 0.2);
    const double e = minkowskiExcess(C, Q);
    if (std::abs(e) < 1e-3) continue;
    Plane pl;
    double t = -1.0;
    const bool got = mm.separateMaxMargin(C, Q, &pl, &t);
    EXPECT_EQ(got, e > 0.0) << "case " << it << " excess " << e;
    EXPECT_EQ(got, lp.separate(C, Q, nullptr)) << "case " << it;
    if (got) {
      ++both;
      expectSeparates(pl, C, Q);
    } else {
      EXPECT_LE(t, 1e-9) << "case " << it;
    }
  }
  EXPECT_GT(both, 0);
}

TEST(SeparatorMaxMargin, RejectsEmptyAndNonFinite) {
  auto rng = makeRng(11);
  SeparatorLP lp;
  auto [C, Q, n] = separableByConstruction(rng, 5, 3);
  Plane pl;
  EXPECT_FALSE(lp.separateMaxMargin(Points3(3, 0), Q, &pl, nullptr));
  EXPECT_FALSE(lp.separateMaxMargin(C, Points3(3, 0), &pl, nullptr));
  Points3 Cb = C;
  Cb(0, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(lp.separateMaxMargin(Cb, Q, &pl, nullptr));
  Points3 Qb = Q;
  Qb(2, 0) = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(lp.separateMaxMargin(C, Qb, &pl, nullptr));
  // Interleaved with the feasibility LP on the same object, with varying sizes.
  for (int it = 0; it < 50; ++it) {
    std::tie(C, Q, n) = separableByConstruction(rng, 1 + it % 13, 1 + it % 5);
    ASSERT_TRUE(lp.separate(C, Q, &pl));
    expectSeparates(pl, C, Q);
    double t = 0.0;
    ASSERT_TRUE(lp.separateMaxMargin(C, Q, &pl, &t));
    expectSeparates(pl, C, Q);
  }
}

}  // namespace
}  // namespace mader::test
