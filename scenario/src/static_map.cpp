#include "mader_scenario/static_map.hpp"

#include <algorithm>

namespace mader::scenario {

void insertBox(octomap::OcTree* tree, const Box& b) {
  const double step = tree->getResolution() / 2.0;
  const Vec3 lo = b.center - b.half_extent, hi = b.center + b.half_extent;
  for (double x = lo.x(); x <= hi.x() + 1e-9; x += step)
    for (double y = lo.y(); y <= hi.y() + 1e-9; y += step)
      for (double z = lo.z(); z <= hi.z() + 1e-9; z += step)
        tree->updateNode(octomap::point3d(std::min(x, hi.x()), std::min(y, hi.y()), std::min(z, hi.z())),
                         true, true);
}

std::unique_ptr<octomap::OcTree> buildStaticMap(const Scenario& s, std::string* error) {
  auto tree = std::make_unique<octomap::OcTree>(s.octomap_resolution);
  if (!s.octomap_file.empty() && !tree->readBinary(s.octomap_file)) {
    if (error) *error = "cannot read octomap binary (.bt) file " + s.octomap_file;
    return nullptr;
  }
  for (const ObstacleSpec& o : s.static_obstacles) insertBox(tree.get(), o.model.boxAt(0.0));
  tree->updateInnerOccupancy();
  tree->prune();  // eight equal children become their parent: far fewer leaves to read
  return tree;
}

}  // namespace mader::scenario
