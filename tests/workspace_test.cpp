// The workspace box: containment with inclusive boundaries, shrinking, depth outside, validation.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "mader/types.hpp"
#include "test_util.hpp"

namespace mader {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

Workspace room() {
  Workspace w;
  w.min = Vec3(-5, -2, 0);
  w.max = Vec3(5, 2, 3);
  return w;
}

TEST(Workspace, UnboundedContainsEveryFiniteBox) {
  const Workspace w = Workspace::unbounded();
  EXPECT_TRUE(w.validate().empty());
  for (int f = 0; f < 6; ++f) EXPECT_FALSE(w.bounded(f));
  EXPECT_TRUE(w.containsBox(Vec3(1e9, -1e9, -1e12), Vec3(1, 1, 1)));
  int face = 7;
  EXPECT_EQ(w.depthOutside(Vec3::Zero(), Vec3::Zero(), &face), -kInf);
  EXPECT_EQ(face, -1);
}

TEST(Workspace, BoundariesAreInclusive) {
  const Workspace w = room();
  const Vec3 h(0.25, 0.25, 0.25);
  EXPECT_TRUE(w.containsBox(Vec3(0, 0, 0.25), h));   // on the floor
  EXPECT_TRUE(w.containsBox(Vec3(4.75, 1.75, 2.75), h));  // in the upper corner
  EXPECT_FALSE(w.containsBox(Vec3(0, 0, 0.2499), h));
  EXPECT_FALSE(w.containsBox(Vec3(4.7501, 0, 1), h));
  EXPECT_FALSE(w.containsBox(Vec3(0, -1.7501, 1), h));
  EXPECT_FALSE(w.containsBox(Vec3(0, 0, 2.7501), h));
}

TEST(Workspace, BadBoxesAreNeverInside) {
  const Workspace w = Workspace::unbounded();
  EXPECT_FALSE(w.containsBox(Vec3(NAN, 0, 0), Vec3::Zero()));
  EXPECT_FALSE(w.containsBox(Vec3(kInf, 0, 0), Vec3::Zero()));
  EXPECT_FALSE(w.containsBox(Vec3::Zero(), Vec3(-0.1, 0, 0)));
  EXPECT_FALSE(w.containsBox(Vec3::Zero(), Vec3(NAN, 0, 0)));
}

// containsBox agrees with a brute-force test of the box's 8 corners, and depthOutside is the
// largest distance by which a corner passes a bounded face.
TEST(Workspace, AgreesWithTheCornersOfTheBox) {
  auto rng = test::makeRng(11);
  Workspace w = room();
  w.max.x() = kInf;  // an open end
  for (int t = 0; t < 2000; ++t) {
    const Vec3 c(test::uniform(rng, -7, 7), test::uniform(rng, -3, 3), test::uniform(rng, -1, 4));
    const Vec3 h(test::uniform(rng, 0, 1), test::uniform(rng, 0, 1), test::uniform(rng, 0, 1));
    bool inside = true;
    double depth = -kInf;
    for (int m = 0; m < 8; ++m) {
      Vec3 p;
      for (int k = 0; k < 3; ++k) p[k] = c[k] + ((m >> k) & 1 ? h[k] : -h[k]);
      for (int k = 0; k < 3; ++k) {
        inside = inside && p[k] >= w.min[k] && p[k] <= w.max[k];
        depth = std::max(depth, w.min[k] - p[k]);
        if (std::isfinite(w.max[k])) depth = std::max(depth, p[k] - w.max[k]);
      }
    }
    EXPECT_EQ(w.containsBox(c, h), inside);
    int face = -1;
    EXPECT_NEAR(w.depthOutside(c, h, &face), depth, 1e-12);
    EXPECT_GE(face, 0);
    EXPECT_NE(face, 1);  // +x is unbounded
    EXPECT_EQ(w.depthOutside(c, h) <= 0.0, inside);
  }
}

TEST(Workspace, ShrunkKeepsUnboundedFaces) {
  Workspace w = room();
  w.max.z() = kInf;
  const Workspace s = w.shrunk(Vec3(0.5, 0.5, 0.5));
  EXPECT_EQ(s.min, Vec3(-4.5, -1.5, 0.5));
  EXPECT_EQ(s.max.x(), 4.5);
  EXPECT_EQ(s.max.z(), kInf);
  EXPECT_TRUE(s.validate().empty());
  // Shrunk past its size it is no longer valid.
  EXPECT_NE(w.shrunk(Vec3(0, 2.5, 0)).validate().find("min < max"), std::string::npos);
}

TEST(Workspace, ValidateNamesWhatIsWrong) {
  EXPECT_TRUE(room().validate().empty());
  Workspace w = room();
  w.min.y() = NAN;
  EXPECT_NE(w.validate().find("y bounds must not be NaN"), std::string::npos);
  w = room();
  w.min.z() = 3;
  EXPECT_NE(w.validate().find("z bounds must satisfy min < max"), std::string::npos);
  w = room();
  w.min.x() = kInf;
  w.max.x() = kInf;
  EXPECT_NE(w.validate().find("x bounds"), std::string::npos);
  w = room();
  w.max.z() = -kInf;
  EXPECT_FALSE(w.validate().empty());
  EXPECT_STREQ(workspaceFaceName(4), "-z");
  EXPECT_STREQ(workspaceFaceName(5), "+z");
  EXPECT_STREQ(workspaceFaceName(-1), "none");
}

}  // namespace
}  // namespace mader
