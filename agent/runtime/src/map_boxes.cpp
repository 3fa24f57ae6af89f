#include "mader_agent/map_boxes.hpp"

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

std::vector<Box> boxesNear(const octomap::OcTree& tree, const Vec3& c, double reach,
                           size_t max_boxes) {
  const unsigned max_depth = tree.getTreeDepth();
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
      if (out.size() > max_boxes) {
        too_many = true;
        break;
      }
    }
    if (!too_many) return out;
  }
  return {};
}

}  // namespace mader::node
