// Convex hull vertices (Qhull) against a brute-force supporting-plane oracle, degenerate
// inputs, box inflation and the hull-free candidates of an inflated set.
#include "mader/hull.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include "test_util.hpp"

namespace mader::test {
namespace {

// Every output column is one of the input columns (bit for bit).
void expectSubset(const Points3& out, const Points3& in) {
  for (Eigen::Index i = 0; i < out.cols(); ++i) {
    bool found = false;
    for (Eigen::Index k = 0; k < in.cols() && !found; ++k) found = out.col(i) == in.col(k);
    EXPECT_TRUE(found) << "output point " << out.col(i).transpose() << " is not an input point";
  }
}

void expectContainsAll(const Points3& hull, const Points3& in) {
  const HullOracle oracle(hull);
  for (Eigen::Index k = 0; k < in.cols(); ++k) {
    EXPECT_TRUE(oracle.contains(in.col(k)))
        << "input point " << in.col(k).transpose() << " is outside by " << oracle.excess(in.col(k));
  }
}

std::set<std::tuple<double, double, double>> asSet(const Points3& P) {
  std::set<std::tuple<double, double, double>> s;
  for (Eigen::Index i = 0; i < P.cols(); ++i) s.emplace(P(0, i), P(1, i), P(2, i));
  return s;
}

TEST(ConvexHull, RandomCloudsAreContainedAndOutputIsExtreme) {
  auto rng = makeRng(1);
  const int count = testCount(40);
  for (int it = 0; it < count; ++it) {
    const int n = 5 + static_cast<int>(rng() % 40);
    Points3 P(3, n);
    const Vec3 centre = randomVec3(rng, -50.0, 50.0);
    const Vec3 size = randomVec3(rng, 0.01, 5.0);
    for (int i = 0; i < n; ++i) {
      // Uniform in a box, on a sphere, or a duplicate of an earlier point.
      const double kind = uniform(rng, 0.0, 1.0);
      if (i > 0 && kind < 0.1) {
        P.col(i) = P.col(static_cast<int>(rng() % i));
      } else if (kind < 0.4) {
        P.col(i) = centre + randomUnitVec3(rng).cwiseProduct(size);
      } else {
        P.col(i) = centre + randomVec3(rng).cwiseProduct(size);
      }
    }
    const Points3 H = convexHullVertices(P);
    SCOPED_TRACE(::testing::Message()
                 << "case " << it << ", " << n << " points, " << H.cols() << " vertices");
    ASSERT_GE(H.cols(), 4);
    ASSERT_LE(H.cols(), n);
    expectSubset(H, P);
    expectContainsAll(H, P);
    // A flat set (duplicates can leave too few distinct points) is returned as given.
    if (affineDimension(P) < 3) {
      EXPECT_EQ(H, P);
      continue;
    }
    // No duplicates, and each output point is a vertex: outside the hull of all other
    // (distinct) input points.
    EXPECT_EQ(asSet(H).size(), static_cast<size_t>(H.cols()));
    for (Eigen::Index i = 0; i < H.cols(); ++i) {
      std::vector<int> keep;
      for (int k = 0; k < n; ++k) {
        if (P.col(k) != H.col(i)) keep.push_back(k);
      }
      Points3 others(3, static_cast<Eigen::Index>(keep.size()));
      for (size_t k = 0; k < keep.size(); ++k) others.col(k) = P.col(keep[k]);
      EXPECT_GT(HullOracle(others).excess(H.col(i)), 1e-12 * (1.0 + centre.norm()))
          << "output point " << i << " is not extreme";
    }
  }
}

TEST(ConvexHull, CubeCornersWithInteriorPointsGiveTheCorners) {
  auto rng = makeRng(2);
  const int count = testCount(20);
  for (int it = 0; it < count; ++it) {
    const Vec3 c = randomVec3(rng, -10.0, 10.0), h = randomVec3(rng, 0.05, 3.0);
    const int interior = static_cast<int>(rng() % 60);
    Points3 P(3, 8 + interior);
    for (int k = 0; k < 8; ++k) {
      P.col(k) = c + Vec3((k & 1) ? 1 : -1, (k & 2) ? 1 : -1, (k & 4) ? 1 : -1).cwiseProduct(h);
    }
    for (int k = 0; k < interior; ++k) P.col(8 + k) = c + (0.99 * randomVec3(rng)).cwiseProduct(h);
    // Shuffle the columns so the corners are not first.
    std::vector<int> perm(P.cols());
    for (int k = 0; k < P.cols(); ++k) perm[k] = k;
    std::shuffle(perm.begin(), perm.end(), rng);
    Points3 S(3, P.cols());
    for (int k = 0; k < P.cols(); ++k) S.col(k) = P.col(perm[k]);
    const Points3 H = convexHullVertices(S);
    EXPECT_EQ(H.cols(), 8);
    EXPECT_EQ(asSet(H), asSet(P.leftCols(8)));
  }
}

TEST(ConvexHull, SmallSetsAreReturnedAsGiven) {
  auto rng = makeRng(3);
  for (int n = 0; n <= 4; ++n) {
    const Points3 P = randomPoints(rng, n);
    const Points3 H = convexHullVertices(P);
    ASSERT_EQ(H.cols(), n);
    EXPECT_EQ(H, P);
  }
}

// Coplanar, collinear, coincident and nearly flat inputs: the output may be a superset of the
// vertices but still lies in the input and contains every input point.
TEST(ConvexHull, DegenerateInputsStillContainEverything) {
  auto rng = makeRng(4);
  const int count = testCount(20);
  for (int it = 0; it < count; ++it) {
    const Vec3 o = randomVec3(rng, -10.0, 10.0);
    const Vec3 e1 = randomUnitVec3(rng);
    const Vec3 e2 = e1.cross(randomUnitVec3(rng)).normalized();
    const Vec3 e3 = e1.cross(e2);
    const int n = 5 + static_cast<int>(rng() % 30);
    for (int kind = 0; kind < 5; ++kind) {
      Points3 P(3, n);
      for (int i = 0; i < n; ++i) {
        const double a = uniform(rng, -2.0, 2.0), b = uniform(rng, -2.0, 2.0);
        switch (kind) {
          case 0:
            P.col(i) = o + a * e1 + b * e2;
            break;  // a plane
          case 1:
            P.col(i) = o + a * e1;
            break;  // a line
          case 2:
            P.col(i) = o;
            break;  // one point
          case 3:
            P.col(i) = o + a * e1 + b * e2 + 1e-11 * e3 * uniform(rng, -1, 1);
            break;
          default:
            P.col(i) = o + a * e1 + b * e2 + 1e-4 * e3 * uniform(rng, -1, 1);
            break;
        }
      }
      SCOPED_TRACE(::testing::Message() << "case " << it << " kind " << kind);
      const Points3 H = convexHullVertices(P);
      ASSERT_GE(H.cols(), 1);
      expectSubset(H, P);
      expectContainsAll(H, P);
      if (kind == 2) {
        const HullOracle oracle(H);
        EXPECT_EQ(oracle.dimension(), 0);
      }
    }
  }
}

TEST(ConvexHull, OracleRejectsOutsidePoints) {
  // The test oracle itself: a unit cube, and a square in a plane.
  Points3 cube(3, 8);
  for (int k = 0; k < 8; ++k) cube.col(k) = Vec3(k & 1, (k >> 1) & 1, (k >> 2) & 1);
  const HullOracle oc(cube);
  EXPECT_EQ(oc.dimension(), 3);
  EXPECT_EQ(oc.numFacets(), 6);
  EXPECT_TRUE(oc.contains(Vec3(0.5, 0.5, 0.5)));
  EXPECT_TRUE(oc.contains(Vec3(1.0, 1.0, 1.0)));
  EXPECT_FALSE(oc.contains(Vec3(1.0 + 1e-6, 0.5, 0.5)));
  EXPECT_NEAR(oc.excess(Vec3(0.5, -0.25, 0.5)), 0.25, 1e-12);
  const HullOracle os(cube.leftCols(4));
  EXPECT_EQ(os.dimension(), 2);
  EXPECT_TRUE(os.contains(Vec3(0.3, 0.7, 0.0)));
  EXPECT_FALSE(os.contains(Vec3(0.3, 0.7, 1e-6)));
  EXPECT_FALSE(os.contains(Vec3(1.1, 0.7, 0.0)));
}

TEST(InflateByBox, CountAndExtents) {
  auto rng = makeRng(5);
  const int count = testCount(20);
  for (int it = 0; it < count; ++it) {
    const int n = static_cast<int>(rng() % 10);
    const Points3 P = randomPoints(rng, n, -5.0, 5.0);
    const Vec3 h = randomVec3(rng, 0.0, 2.0);
    const Points3 B = inflateByBox(P, h);
    ASSERT_EQ(B.cols(), 8 * n);
    // Point i gives exactly its 8 corners, in the block 8i .. 8i+7.
    for (int i = 0; i < n; ++i) {
      std::set<std::tuple<int, int, int>> signs;
      for (int c = 0; c < 8; ++c) {
        const Vec3 d = B.col(8 * i + c) - P.col(i);
        EXPECT_LT((d.cwiseAbs() - h).cwiseAbs().maxCoeff(), 1e-12);
        signs.emplace(d.x() > 0, d.y() > 0, d.z() > 0);
      }
      EXPECT_EQ(signs.size(), 8u);
    }
    if (n > 0) {
      EXPECT_LT((B.rowwise().minCoeff() - (P.rowwise().minCoeff() - h)).norm(), 1e-12);
      EXPECT_LT((B.rowwise().maxCoeff() - (P.rowwise().maxCoeff() + h)).norm(), 1e-12);
    }
  }
  // Zero half-extents: eight copies of each point.
  Points3 one(3, 1);
  one.col(0) = Vec3(1, 2, 3);
  const Points3 B = inflateByBox(one, Vec3::Zero());
  ASSERT_EQ(B.cols(), 8);
  for (int c = 0; c < 8; ++c) EXPECT_EQ(B.col(c), one.col(0));
}

// inflatedCandidates(P, h): a subset of the 8 n corners whose hull is the whole Minkowski sum
// conv(P) + box(h), and which keeps every vertex of that sum.
void expectCandidatesDescribeTheSum(const Points3& P, const Vec3& h, const std::string& what) {
  SCOPED_TRACE(what);
  const Points3 all = inflateByBox(P, h);
  const Points3 cand = inflatedCandidates(P, h);
  ASSERT_GE(cand.cols(), P.cols() > 0 ? 1 : 0);
  ASSERT_LE(cand.cols(), all.cols());
  expectSubset(cand, all);
  if (P.cols() == 0) return;
  const double scale = 1.0 + all.cwiseAbs().maxCoeff();
  // Same convex set: every corner is in the hull of the candidates...
  const HullOracle oracle(cand);
  double worst = -1e300;
  for (Eigen::Index k = 0; k < all.cols(); ++k) worst = std::max(worst, oracle.excess(all.col(k)));
  EXPECT_LE(worst, 1e-9 * scale);
  // ... and every vertex of the sum (from Qhull, when the sum is full-dimensional) is kept.
  const Points3 V = convexHullVertices(all);
  if (affineDimension(all) == 3 && V.cols() < all.cols()) {
    for (Eigen::Index i = 0; i < V.cols(); ++i) {
      double best = 1e300;
      for (Eigen::Index k = 0; k < cand.cols(); ++k) {
        best = std::min(best, (cand.col(k) - V.col(i)).cwiseAbs().maxCoeff());
      }
      EXPECT_LE(best, 1e-11 * scale) << "vertex " << V.col(i).transpose() << " dropped";
    }
  }
}

TEST(InflatedCandidates, DescribeTheSameSetAsAllCorners) {
  auto rng = makeRng(6);
  const int count = testCount(30);
  for (int it = 0; it < count; ++it) {
    const int n = static_cast<int>(rng() % 13);
    const Vec3 h = rng() % 5 == 0 ? Vec3(0.0, uniform(rng, 0, 1), 0.0) : randomVec3(rng, 0.0, 1.0);
    // A random cloud, with exact and rounding-level duplicates.
    Points3 P = randomPoints(rng, n, -3.0, 3.0);
    for (int i = 1; i < n; ++i) {
      const double r = uniform(rng, 0.0, 1.0);
      if (r < 0.1)
        P.col(i) = P.col(static_cast<int>(rng() % i));
      else if (r < 0.2)
        P.col(i) = P.col(i - 1) * (1.0 + 1e-15);
    }
    expectCandidatesDescribeTheSum(P, h, "cloud " + std::to_string(it));
    // Samples along a curve (what the enclosures pass in).
    Points3 S(3, n);
    const Vec3 a = randomVec3(rng, -2, 2), b = randomVec3(rng, -2, 2), c = randomVec3(rng, -2, 2);
    for (int i = 0; i < n; ++i) {
      const double t = n > 1 ? static_cast<double>(i) / (n - 1) : 0.0;
      S.col(i) = a * t * t * t + b * t * t + c * t;
    }
    expectCandidatesDescribeTheSum(S, h, "curve " + std::to_string(it));
  }
}

TEST(InflatedCandidates, FewPointsAlongAxisMotion) {
  // Motion along one axis: in every octant one end dominates all other samples. (Along a
  // generic straight line only the two octants aligned with the motion filter anything.)
  Points3 P(3, 50);
  for (int i = 0; i < 50; ++i) P.col(i) = Vec3(1.0 + 0.1 * i, 2.0, -3.0);
  const Vec3 h(0.2, 0.3, 0.4);
  const Points3 cand = inflatedCandidates(P, h);
  EXPECT_EQ(cand.cols(), 8);
  expectCandidatesDescribeTheSum(P, h, "axis line");
  // One point, zero half-extents: one candidate.
  Points3 one(3, 1);
  one.col(0) = Vec3(1, 2, 3);
  EXPECT_EQ(inflatedCandidates(one, Vec3::Zero()).cols(), 1);
  EXPECT_EQ(inflatedCandidates(Points3(3, 0), h).cols(), 0);
}

}  // namespace
}  // namespace mader::test
