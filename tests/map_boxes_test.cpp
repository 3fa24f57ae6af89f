// The static map as boxes: merging is exact (the union of the merged boxes is the union of the
// leaves, checked on a fine grid of points), pillars become one box each, and the gaps between
// pillars stay free (read at the finest depth, not at a coarser one that would close them).
#include "mader_agent/map_boxes.hpp"

#include <gtest/gtest.h>

#include <random>

namespace mader::node {
namespace {

bool inAny(const std::vector<Box>& boxes, const Vec3& p) {
  for (const Box& b : boxes)
    if (((p - b.center).cwiseAbs().array() <= b.half_extent.array() + 1e-9).all()) return true;
  return false;
}

// Pillars of 0.4 x 0.4 x 4 m standing on z = 0 at the given (x, y), in a 0.1 m tree.
std::unique_ptr<octomap::OcTree> pillars(const std::vector<std::pair<double, double>>& xy) {
  auto tree = std::make_unique<octomap::OcTree>(0.1);
  for (auto [x, y] : xy)
    for (double a = x - 0.15; a < x + 0.2; a += 0.1)
      for (double b = y - 0.15; b < y + 0.2; b += 0.1)
        for (double z = 0.05; z < 4.0; z += 0.1) tree->updateNode(octomap::point3d(a, b, z), true);
  tree->updateInnerOccupancy();
  tree->prune();
  return tree;
}

TEST(MapBoxes, MergingKeepsTheUnionExactly) {
  std::mt19937_64 rng(5);
  std::uniform_int_distribution<int> cell(0, 5);
  for (int trial = 0; trial < 20; ++trial) {
    // Unit cubes on a 6^3 grid, some of them: merged, the same points are covered.
    std::vector<Box> cubes;
    for (int i = 0; i < 60; ++i) {
      Box b;
      b.center = Vec3(cell(rng) + 0.5, cell(rng) + 0.5, cell(rng) + 0.5);
      b.half_extent = Vec3::Constant(0.5);
      cubes.push_back(b);
    }
    const std::vector<Box> merged = mergeBoxes(cubes);
    EXPECT_LE(merged.size(), cubes.size());
    for (double x = 0.05; x < 6; x += 0.1)
      for (double y = 0.05; y < 6; y += 0.1)
        for (double z = 0.05; z < 6; z += 0.1) {
          const Vec3 p(x, y, z);
          ASSERT_EQ(inAny(merged, p), inAny(cubes, p)) << p.transpose();
        }
  }
}

TEST(MapBoxes, PillarsAreOneBoxEachAndTheirGapsStayFree) {
  // Eight pillars 1 m apart (0.6 m gaps): far more than 64 leaves near the centre.
  std::vector<std::pair<double, double>> xy;
  for (int i = 0; i < 8; ++i) xy.emplace_back(-3.5 + i, 0.0);
  const auto tree = pillars(xy);
  const std::vector<Box> boxes = boxesNear(*tree, Vec3(0, 0, 1), 5.0, 64);
  ASSERT_FALSE(boxes.empty());
  EXPECT_LE(boxes.size(), 8u * 4u);  // one per pillar when aligned; a few when not
  for (auto [x, y] : xy) {
    EXPECT_TRUE(inAny(boxes, Vec3(x, y, 1.0)));
    // The middle of each gap, at any height, is free.
    EXPECT_FALSE(inAny(boxes, Vec3(x + 0.5, y, 1.0)));
    EXPECT_FALSE(inAny(boxes, Vec3(x + 0.5, y, 3.5)));
  }
  // Nothing beyond the pillars' own cells is covered.
  for (const Box& b : boxes) {
    EXPECT_LE(b.half_extent.x(), 0.2 + 1e-9);
    EXPECT_LE(b.half_extent.y(), 0.2 + 1e-9);
  }
}

}  // namespace
}  // namespace mader::node
