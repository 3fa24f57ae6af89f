#include "mader_agent/map_boxes.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace mader::node {

std::string readOctree(const std::vector<uint8_t>& bytes, std::unique_ptr<octomap::OcTree>* out) {
  if (bytes.empty()) return "empty map";
  if (bytes.size() > (size_t{256} << 20)) return "map larger than 256 MiB";
  std::istringstream in(std::string(bytes.begin(), bytes.end()));
  auto tree = std::make_unique<octomap::OcTree>(0.1);
  if (!tree->readBinary(in)) return "not an OctoMap binary stream";
  tree->updateInnerOccupancy();  // inner nodes: occupied when any child is
  *out = std::move(tree);
  return {};
}

std::vector<Box> mergeBoxes(std::vector<Box> boxes) {
  // Two boxes merge when they are equal on two axes and touch (or overlap) on the third: their
  // union is then exactly a box. One pass per axis, repeated until nothing merges.
  auto lo = [](const Box& b, int k) { return b.center[k] - b.half_extent[k]; };
  auto hi = [](const Box& b, int k) { return b.center[k] + b.half_extent[k]; };
  constexpr double kEps = 1e-9;
  bool merged = true;
  while (merged && boxes.size() > 1) {
    merged = false;
    for (int axis : {2, 1, 0}) {
      const int a = (axis + 1) % 3, b = (axis + 2) % 3;
      std::sort(boxes.begin(), boxes.end(), [&](const Box& x, const Box& y) {
        for (int k : {a, b}) {
          if (std::abs(lo(x, k) - lo(y, k)) > kEps) return lo(x, k) < lo(y, k);
          if (std::abs(hi(x, k) - hi(y, k)) > kEps) return hi(x, k) < hi(y, k);
        }
        return lo(x, axis) < lo(y, axis);
      });
      std::vector<Box> out;
      out.reserve(boxes.size());
      for (const Box& x : boxes) {
        if (!out.empty()) {
          Box& y = out.back();
          bool same = true;
          for (int k : {a, b})
            same = same && std::abs(lo(x, k) - lo(y, k)) <= kEps && std::abs(hi(x, k) - hi(y, k)) <= kEps;
          if (same && lo(x, axis) <= hi(y, axis) + kEps) {
            const double l = std::min(lo(y, axis), lo(x, axis)), h = std::max(hi(y, axis), hi(x, axis));
            y.center[axis] = 0.5 * (l + h);
            y.half_extent[axis] = 0.5 * (h - l);
            merged = true;
            continue;
          }
        }
        out.push_back(x);
      }
      boxes = std::move(out);
    }
  }
  return boxes;
}

std::vector<Box> boxesNear(const octomap::OcTree& tree, const Vec3& c, double reach,
                           size_t max_boxes, unsigned* levels_up) {
  const unsigned max_depth = tree.getTreeDepth();
  // Leaves read at one depth before their boxes are merged: beyond this, the next coarser
  // depth is tried without merging them.
  const size_t max_leaves = std::max<size_t>(16384, 64 * max_boxes);
  for (unsigned depth = max_depth; depth >= 1; --depth) {
    // Nodes are selected by their key: widen the box by a node size so that a node whose
    // centre lies outside but whose box reaches in is not missed.
    const double node = tree.getResolution() * static_cast<double>(1u << (max_depth - depth));
    const double r = reach + node;
    const octomap::point3d lo(c.x() - r, c.y() - r, c.z() - r);
    const octomap::point3d hi(c.x() + r, c.y() + r, c.z() + r);
    std::vector<Box> out;
    bool too_many = false;
    for (auto it = tree.begin_leafs_bbx(lo, hi, depth), end = tree.end_leafs_bbx(); it != end;
         ++it) {
      if (!tree.isNodeOccupied(*it)) continue;
      Box b;
      b.center = Vec3(it.getX(), it.getY(), it.getZ());
      b.half_extent = Vec3::Constant(it.getSize() / 2.0);
      out.push_back(b);
      if (out.size() > max_leaves) {
        too_many = true;
        break;
      }
    }
    if (too_many) continue;
    // The exact union first (a pillar's voxels become one box); coarser depths, whose boxes
    // cover free space too, only when that is still too many.
    out = mergeBoxes(std::move(out));
    if (out.size() <= max_boxes) {
      if (levels_up) *levels_up = max_depth - depth;
      return out;
    }
  }
  return {};
}

}  // namespace mader::node
