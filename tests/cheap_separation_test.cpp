// The cheap separation tests against a brute-force oracle: two finite sets are strictly
// separable iff the origin lies outside the convex hull of their Minkowski difference. Every
// "yes" of a cheap test must be a separable pair (the LP is skipped on it), and on pairs that
// are far apart the axis test must say yes (else it saves nothing).
#include "mader/cheap_separation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "mader/separator.hpp"
#include "test_util.hpp"

namespace mader::test {
namespace {

double minkowskiExcess(const Points3& C, const Mat34& V) {
  Points3 M(3, C.cols() * 4);
  for (Eigen::Index i = 0; i < C.cols(); ++i)
    for (int k = 0; k < 4; ++k) M.col(i * 4 + k) = C.col(i) - V.col(k);
  return HullOracle(M).excess(Vec3::Zero());
}

Mat34 randomQuad(std::mt19937& rng, const Vec3& at, double size) {
  Mat34 V;
  for (int k = 0; k < 4; ++k) V.col(k) = at + randomVec3(rng, -size, size);
  return V;
}

TEST(HullBounds, MatchTheBruteForceExtremes) {
  auto rng = makeRng(1);
  const Points3 C = randomPoints(rng, 17, -3.0, 5.0);
  const HullBounds b = hullBounds(C);
  ASSERT_FALSE(b.empty);
  for (int a = 0; a < 3; ++a) {
    double lo = HUGE_VAL, hi = -HUGE_VAL, sum = 0.0;
    for (Eigen::Index i = 0; i < C.cols(); ++i) {
      lo = std::min(lo, C(a, i));
      hi = std::max(hi, C(a, i));
      sum += C(a, i);
    }
    EXPECT_EQ(b.min[a], lo);
    EXPECT_EQ(b.max[a], hi);
    EXPECT_NEAR(b.centroid[a], sum / C.cols(), 1e-12);
  }
  EXPECT_TRUE(hullBounds(Points3(3, 0)).empty);
}

TEST(AxisSeparates, EveryYesIsSeparableAndFarPairsSayYes) {
  auto rng = makeRng(2);
  const int count = testCount(800);
  int yes = 0, far = 0, far_yes = 0;
  for (int t = 0; t < count; ++t) {
    const Points3 C = randomPoints(rng, 4 + t % 9, -1.0, 1.0);
    // From overlapping to well apart.
    const Vec3 at = randomVec3(rng, -3.0, 3.0);
    const Mat34 V = randomQuad(rng, at, uniform(rng, 0.05, 0.8));
    const bool s = axisSeparates(hullBounds(C), C, V);
    const double excess = minkowskiExcess(C, V);
    if (s) {
      ++yes;
      EXPECT_GT(excess, 0.0) << "trial " << t << ": a yes on a pair that is not separable";
    }
    // Apart by more than the gap along a coordinate axis: the test must see it.
    const Vec3 vmin = V.rowwise().minCoeff(), vmax = V.rowwise().maxCoeff();
    const Vec3 cmin = C.rowwise().minCoeff(), cmax = C.rowwise().maxCoeff();
    bool apart = false;
    for (int a = 0; a < 3; ++a)
      apart = apart || cmin[a] - vmax[a] > 2 * kMinAxisGap || vmin[a] - cmax[a] > 2 * kMinAxisGap;
    if (apart) {
      ++far;
      if (s) ++far_yes;
    }
  }
  EXPECT_EQ(far_yes, far);
  EXPECT_GT(yes, count / 10);
  EXPECT_LT(yes, count);  // overlapping pairs occur too
}

TEST(AxisSeparates, CentroidDirectionCatchesDiagonalGaps) {
  // V on x + y + z >= 1, C = -V on x + y + z <= -1: their bounds touch on every axis (no gap
  // there), but the direction between the centroids separates them.
  Mat34 V;
  V.col(0) = Vec3(1, 0, 0);
  V.col(1) = Vec3(0, 1, 0);
  V.col(2) = Vec3(0, 0, 1);
  V.col(3) = Vec3(0.5, 0.5, 0.5);
  const Points3 C = -V;
  const HullBounds b = hullBounds(C);
  for (int a = 0; a < 3; ++a) {
    EXPECT_LT(V.row(a).minCoeff() - b.max[a], kMinAxisGap);
    EXPECT_LT(b.min[a] - V.row(a).maxCoeff(), kMinAxisGap);
  }
  ASSERT_GT(minkowskiExcess(C, V), 0.0);
  EXPECT_TRUE(axisSeparates(b, C, V));
  // The same set on both sides is not separable, and the test must not claim it.
  const Mat34 W = C;
  EXPECT_FALSE(axisSeparates(b, C, W));
}

TEST(AxisSeparates, NoYesBelowTheGapAndBadInput) {
  Points3 C(3, 1);
  C.col(0) = Vec3(0, 0, 0);
  Mat34 V = Mat34::Zero();
  V.colwise() += Vec3(0.5 * kMinAxisGap, 0, 0);
  EXPECT_FALSE(axisSeparates(hullBounds(C), C, V));
  V.colwise() += Vec3(kMinAxisGap, 0, 0);
  EXPECT_TRUE(axisSeparates(hullBounds(C), C, V));
  Mat34 bad = V;
  bad(1, 2) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(axisSeparates(hullBounds(C), C, bad));
  Points3 badC = C;
  badC(0, 0) = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(axisSeparates(hullBounds(badC), badC, V));
  // Nothing to separate from.
  EXPECT_TRUE(axisSeparates(hullBounds(Points3(3, 0)), Points3(3, 0), V));
}

TEST(PlaneKeepsBelow, ALpPlaneProvesSeparationOfTheQuadsItKeepsBelow) {
  auto rng = makeRng(3);
  SeparatorLP lp;
  const int count = testCount(400);
  int reused = 0;
  for (int t = 0; t < count; ++t) {
    const Points3 C = randomPoints(rng, 8, -1.0, 1.0);
    const Mat34 V0 = randomQuad(rng, randomVec3(rng, -3.0, 3.0), 0.3);
    Plane pl;
    if (!lp.separate(C, Points3(V0), &pl)) continue;
    // The LP meets its rows to its tolerance (1e-7), so the test may miss its own quad by
    // a hair, which only costs an LP; it must never pass a quad the plane does not keep below.
    for (int k = 0; k < 4; ++k) EXPECT_LE(pl.n.dot(V0.col(k)) + pl.d, -1.0 + 1e-6);
    // A nearby quad (as the next node of a search): whenever the old plane keeps it below,
    // the pair is separable.
    const Mat34 V1 = V0 + randomQuad(rng, Vec3::Zero(), 0.3);
    if (planeKeepsBelow(pl, V1)) {
      ++reused;
      EXPECT_GT(minkowskiExcess(C, V1), 0.0) << "trial " << t;
    }
  }
  EXPECT_GT(reused, 0);
  Plane nan_plane;
  nan_plane.n = Vec3(std::numeric_limits<double>::quiet_NaN(), 0, 0);
  EXPECT_FALSE(planeKeepsBelow(nan_plane, Mat34::Zero()));
}

}  // namespace
}  // namespace mader::test
