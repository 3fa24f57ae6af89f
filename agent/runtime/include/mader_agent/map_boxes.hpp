// Occupied space of the static map near the sphere S, as a bounded number of boxes.
#pragma once

#include <octomap/OcTree.h>

#include <memory>
#include <string>
#include <vector>

#include "mader/types.hpp"

namespace mader::node {

// Reads an OctoMap written with OcTree::writeBinary; returns an error message or empty.
std::string readOctree(const std::vector<uint8_t>& bytes, std::unique_ptr<octomap::OcTree>* out);

// Occupied leaves whose boxes meet the cube of half-size `reach` around `center`, as boxes;
// when there are more than `max_boxes`, the tree is read at coarser depths (bigger, still
// conservative boxes: an inner node is occupied when any child is) until they fit.
std::vector<Box> boxesNear(const octomap::OcTree& tree, const Vec3& center, double reach,
                           size_t max_boxes);

}  // namespace mader::node
