// The dedicated maximum-margin solver against GLPK (SeparatorLP::separateMaxMargin, the LP it
// replaces), against a duality bracket (t* = min over conv(C - Q) of ||z||_1 / 2, which lies
// between half the 2-norm and half the 1-norm of the Euclidean closest point, found here by
// a brute-force search over the sampled Minkowski difference) and against directions sampled
// densely; warm starts from handed-in bases (good, stale and garbage), degenerate sets and
// bad input; the feasibility variant (separatingPlane) against the maximum-margin verdict.
#include "mader/max_margin.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "mader/separator.hpp"
#include "test_util.hpp"

namespace mader::test {
namespace {

// Half the gap a normal achieves: (min over C of n.c - max over Q of n.q) / 2.
double halfGap(const Vec3& n, const Points3& C, const Points3& Q) {
  double cmin = HUGE_VAL, qmax = -HUGE_VAL;
  for (Eigen::Index i = 0; i < C.cols(); ++i) cmin = std::min(cmin, n.dot(C.col(i)));
  for (Eigen::Index i = 0; i < Q.cols(); ++i) qmax = std::max(qmax, n.dot(Q.col(i)));
  return 0.5 * (cmin - qmax);
}

// The plane is in margin-1 form and tight on both sides: n.c + d >= 1 on C with equality at
// some point, n.q + d <= -1 on Q likewise.
void expectTightMarginOne(const Plane& pl, const Points3& C, const Points3& Q) {
  double lo = HUGE_VAL, hi = -HUGE_VAL;
  for (Eigen::Index i = 0; i < C.cols(); ++i) lo = std::min(lo, pl.n.dot(C.col(i)) + pl.d);
  for (Eigen::Index i = 0; i < Q.cols(); ++i) hi = std::max(hi, pl.n.dot(Q.col(i)) + pl.d);
  const double size = 1.0 + pl.n.norm() * (C.cwiseAbs().maxCoeff() + Q.cwiseAbs().maxCoeff());
  EXPECT_NEAR(lo, 1.0, 1e-9 * size);
  EXPECT_NEAR(hi, -1.0, 1e-9 * size);
}

// The returned plane in margin-1 form, tight on both sides, with its normal (times t) in the
// unit box.
void expectMarginOnePlane(const Plane& pl, double t, const Points3& C, const Points3& Q) {
  ASSERT_TRUE(pl.n.allFinite() && std::isfinite(pl.d));
  expectTightMarginOne(pl, C, Q);
  EXPECT_LE((pl.n * t).cwiseAbs().maxCoeff(), 1.0 + 1e-9);
}

// Sets shaped like the optimizer's: a hull of 4-40 points (an obstacle's or agent's set) and 4
// own points a random distance away, sometimes overlapping.
struct PointSets {
  Points3 C, Q;
};

PointSets randomPair(std::mt19937& rng) {
  const int nc = 1 + static_cast<int>(rng() % 40);
  const Vec3 o = randomVec3(rng, -30.0, 30.0);
  PointSets p;
  p.C = randomPoints(rng, nc, -1.0, 1.0);
  p.C.colwise() += o;
  p.Q = randomPoints(rng, 4, -0.5, 0.5);
  p.Q.colwise() += o + randomVec3(rng, -3.0, 3.0);
  return p;
}

TEST(MaxMarginPlane, AgreesWithGlpk) {
  auto rng = makeRng(21);
  SeparatorLP glpk;
  const int count = testCount(2000);
  int separated = 0, inseparable = 0;
  for (int it = 0; it < count; ++it) {
    auto [C, Q] = randomPair(rng);
    SCOPED_TRACE(::testing::Message() << "case " << it);
    Plane pg, pm;
    double tg = -1.0, tm = -1.0;
    const bool got_glpk = glpk.separateMaxMargin(C, Q, &pg, &tg);
    const MaxMarginStatus st = maxMarginPlane(C, Q, &pm, &tm);
    ASSERT_NE(st, MaxMarginStatus::kFailed);
    ASSERT_NE(st, MaxMarginStatus::kInvalidInput);
    EXPECT_NEAR(tm, tg, 1e-7 * (1.0 + std::abs(tg)));
    // Near t = 0 the two can round to different sides of the 1e-9 threshold.
    if (std::abs(tg) < 1e-7) {
      if (!got_glpk) ++inseparable;
      continue;
    }
    EXPECT_EQ(st == MaxMarginStatus::kSeparated, got_glpk);
    if (st == MaxMarginStatus::kSeparated) {
      ++separated;
      expectMarginOnePlane(pm, tm, C, Q);
    } else {
      EXPECT_LE(tm, 1e-9);
    }
  }
  EXPECT_GT(separated, count / 10);
  EXPECT_GT(inseparable, count / 100);
}

// t* = min over z in conv(C - Q) of ||z||_1 / 2 is at most half the 1-norm of every sampled
// point of conv(C - Q), and no normal in the unit box (sampled on its surface, where the
// maximum of the concave half-gap over the box's directions lies) does better than t*.
TEST(MaxMarginPlane, DualityBracketAndSampledDirections) {
  auto rng = makeRng(22);
  const int count = testCount(300);
  for (int it = 0; it < count; ++it) {
    auto [C, Q] = randomPair(rng);
    Plane pl;
    double t = 0.0;
    if (maxMarginPlane(C, Q, &pl, &t) != MaxMarginStatus::kSeparated) continue;
    SCOPED_TRACE(::testing::Message() << "case " << it);
    // Random convex combinations of C minus random convex combinations of Q, and the vertices.
    double upper = HUGE_VAL;
    for (Eigen::Index i = 0; i < C.cols(); ++i)
      for (Eigen::Index k = 0; k < Q.cols(); ++k)
        upper = std::min(upper, 0.5 * (C.col(i) - Q.col(k)).lpNorm<1>());
    for (int s = 0; s < 2000; ++s) {
      Eigen::VectorXd wc = Eigen::VectorXd::NullaryExpr(C.cols(), [&] { return uniform(rng, 0, 1); });
      Eigen::VectorXd wq = Eigen::VectorXd::NullaryExpr(Q.cols(), [&] { return uniform(rng, 0, 1); });
      wc /= wc.sum();
      wq /= wq.sum();
      upper = std::min(upper, 0.5 * (C * wc - Q * wq).lpNorm<1>());
    }
    EXPECT_LE(t, upper * (1.0 + 1e-9) + 1e-12);
    // The plane's own direction achieves t; sampled directions never beat it.
    EXPECT_NEAR(halfGap(pl.n * t, C, Q), t, 1e-9 * (1.0 + t));
    for (int s = 0; s < 3000; ++s) {
      Vec3 n = randomVec3(rng);
      n /= n.cwiseAbs().maxCoeff();
      EXPECT_LE(halfGap(n, C, Q), t * (1.0 + 1e-9) + 1e-12);
    }
  }
}

TEST(MaxMarginPlane, KnownMargins) {
  Points3 c(3, 1), q(3, 1);
  c.col(0) = Vec3(1, 0, 0);
  q.col(0) = Vec3(-1, 0, 0);
  Plane pl;
  double t = 0.0;
  ASSERT_EQ(maxMarginPlane(c, q, &pl, &t), MaxMarginStatus::kSeparated);
  EXPECT_NEAR(t, 1.0, 1e-12);
  EXPECT_NEAR(pl.n.dot(c.col(0)) + pl.d, 1.0, 1e-12);
  EXPECT_NEAR(pl.n.dot(q.col(0)) + pl.d, -1.0, 1e-12);
  // Along the diagonal the unit box allows n = (1, 1, 1): t = ||(1, 1, 1)||_1 / 2.
  c.col(0) = Vec3(11, 21, 31);
  q.col(0) = Vec3(10, 20, 30);
  ASSERT_EQ(maxMarginPlane(c, q, &pl, &t), MaxMarginStatus::kSeparated);
  EXPECT_NEAR(t, 1.5, 1e-12);
  EXPECT_LT((pl.n - Vec3::Constant(1.0 / 1.5)).norm(), 1e-12);
  // A unit cube against a point 2 beyond its face x = 1: t = 1 (half of the gap of 2).
  Points3 cube(3, 8);
  for (int i = 0; i < 8; ++i) cube.col(i) = Vec3(i & 1, (i >> 1) & 1, (i >> 2) & 1);
  q.col(0) = Vec3(3, 0.5, 0.5);
  ASSERT_EQ(maxMarginPlane(cube, q, &pl, &t), MaxMarginStatus::kSeparated);
  EXPECT_NEAR(t, 1.0, 1e-12);
  expectMarginOnePlane(pl, t, cube, q);
  // A point inside the cube, or on its surface: not separable.
  q.col(0) = Vec3(0.5, 0.5, 0.5);
  EXPECT_EQ(maxMarginPlane(cube, q, &pl, &t), MaxMarginStatus::kNotSeparable);
  EXPECT_LE(t, 1e-9);
  q.col(0) = Vec3(1.0, 0.5, 0.2);
  EXPECT_EQ(maxMarginPlane(cube, q, &pl, &t), MaxMarginStatus::kNotSeparable);
}

// Repeated points (a plan's rest point repeats its control point 4 times), coplanar and
// collinear sets, a single point against many.
TEST(MaxMarginPlane, DegenerateSetsAgreeWithGlpk) {
  auto rng = makeRng(23);
  SeparatorLP glpk;
  const int count = testCount(500);
  for (int it = 0; it < count; ++it) {
    auto [C, Q] = randomPair(rng);
    switch (it % 4) {
      case 0: Q = Points3(Q.col(0).replicate(1, 4)); break;            // one point, four times
      case 1: C.row(2).setConstant(C(2, 0)); break;           // C in a horizontal plane
      case 2: Q.row(1) = Q.row(0); Q.row(2) = Q.row(0); break;  // Q on a diagonal line
      case 3: C = Points3(C.col(0).replicate(1, 1 + it % 7)); break;   // C one repeated point
    }
    SCOPED_TRACE(::testing::Message() << "case " << it);
    double tg = -1.0, tm = -1.0;
    Plane pm;
    const bool got_glpk = glpk.separateMaxMargin(C, Q, nullptr, &tg);
    const MaxMarginStatus st = maxMarginPlane(C, Q, &pm, &tm);
    ASSERT_NE(st, MaxMarginStatus::kFailed);
    EXPECT_NEAR(tm, tg, 1e-7 * (1.0 + std::abs(tg)));
    if (std::abs(tg) < 1e-7) continue;
    EXPECT_EQ(st == MaxMarginStatus::kSeparated, got_glpk);
    if (st == MaxMarginStatus::kSeparated) expectMarginOnePlane(pm, tm, C, Q);
  }
}

// The optimizer's use: one C, Q moving a little round after round, the basis handed back in.
// The warm solves give the cold solves' margins; bases that are stale (from another C), out of
// range, repeated or singular are replaced by the cold start.
TEST(MaxMarginPlane, WarmStartsGiveTheColdAnswer) {
  auto rng = makeRng(24);
  const int count = testCount(200);
  int warm_reused = 0;
  for (int it = 0; it < count; ++it) {
    auto [C, Q] = randomPair(rng);
    MaxMarginBasis basis;
    for (int round = 0; round < 6; ++round) {
      SCOPED_TRACE(::testing::Message() << "case " << it << " round " << round);
      Q.colwise() += randomVec3(rng, -0.2, 0.2);
      const MaxMarginBasis before = basis;
      double tw = -1.0, tc = -1.0;
      Plane pw;
      const MaxMarginStatus sw = maxMarginPlane(C, Q, &pw, &tw, &basis);
      const MaxMarginStatus sc = maxMarginPlane(C, Q, nullptr, &tc);
      ASSERT_NE(sw, MaxMarginStatus::kFailed);
      ASSERT_NE(sc, MaxMarginStatus::kFailed);
      EXPECT_TRUE(basis.valid);
      if (before.valid && before.rows == basis.rows) ++warm_reused;
      EXPECT_NEAR(tw, tc, 1e-9 * (1.0 + std::abs(tc)));
      if (std::abs(tc) > 1e-7) {
        EXPECT_EQ(sw, sc);
      }
      if (sw == MaxMarginStatus::kSeparated) expectMarginOnePlane(pw, tw, C, Q);
    }
  }
  EXPECT_GT(warm_reused, 0);

  auto [C, Q] = randomPair(rng);
  double t_ref = 0.0;
  ASSERT_NE(maxMarginPlane(C, Q, nullptr, &t_ref), MaxMarginStatus::kFailed);
  const int N = static_cast<int>(C.cols() + Q.cols()) + 6;
  const std::vector<std::array<int, 5>> bad = {
      {0, 1, 2, 3, N},       // out of range
      {-1, 0, 1, 2, 3},      // negative
      {0, 0, 1, 2, 3},       // repeated
      {N - 6, N - 5, N - 4, N - 3, N - 2},  // bound rows only: singular (no d, t)
  };
  for (const auto& rows : bad) {
    MaxMarginBasis b;
    b.rows = rows;
    b.valid = true;
    double t = -1.0;
    ASSERT_NE(maxMarginPlane(C, Q, nullptr, &t, &b), MaxMarginStatus::kFailed);
    EXPECT_NEAR(t, t_ref, 1e-9 * (1.0 + std::abs(t_ref)));
    EXPECT_TRUE(b.valid);
  }
}

TEST(MaxMarginPlane, RejectsEmptyAndNonFinite) {
  auto rng = makeRng(25);
  auto [C, Q] = randomPair(rng);
  MaxMarginBasis basis;
  basis.valid = true;
  Plane pl;
  EXPECT_EQ(maxMarginPlane(Points3(3, 0), Q, &pl, nullptr, &basis), MaxMarginStatus::kInvalidInput);
  EXPECT_FALSE(basis.valid);
  EXPECT_EQ(maxMarginPlane(C, Points3(3, 0), &pl, nullptr), MaxMarginStatus::kInvalidInput);
  Points3 Cb = C;
  Cb(0, 0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(maxMarginPlane(Cb, Q, &pl, nullptr), MaxMarginStatus::kInvalidInput);
  Points3 Qb = Q;
  Qb(2, 3) = std::numeric_limits<double>::infinity();
  EXPECT_EQ(maxMarginPlane(C, Qb, &pl, nullptr), MaxMarginStatus::kInvalidInput);
}

// The feasibility answer: the same verdict as the maximum-margin solve, and a valid plane.
TEST(SeparatingPlane, SameVerdictAsTheMaximumMarginAndAValidPlane) {
  auto rng = makeRng(26);
  const int count = testCount(2000);
  int separated = 0;
  for (int it = 0; it < count; ++it) {
    auto [C, Q] = randomPair(rng);
    if (it % 3 == 0) Q = Points3(Q.col(0).replicate(1, 4));
    SCOPED_TRACE(::testing::Message() << "case " << it);
    double t = 0.0;
    const MaxMarginStatus sm = maxMarginPlane(C, Q, nullptr, &t);
    Plane pl;
    const MaxMarginStatus sf = separatingPlane(C, Q, &pl);
    ASSERT_NE(sf, MaxMarginStatus::kFailed);
    if (std::abs(t) > 1e-7) {
      EXPECT_EQ(sf, sm);
    }
    if (sf != MaxMarginStatus::kSeparated) continue;
    ++separated;
    expectTightMarginOne(pl, C, Q);
  }
  EXPECT_GT(separated, count / 2);
  Points3 empty(3, 0), one(3, 1);
  one.col(0) = Vec3(1, 2, 3);
  EXPECT_EQ(separatingPlane(empty, one, nullptr), MaxMarginStatus::kInvalidInput);
  EXPECT_EQ(separatingPlane(one, one, nullptr), MaxMarginStatus::kNotSeparable);
}

}  // namespace
}  // namespace mader::test
