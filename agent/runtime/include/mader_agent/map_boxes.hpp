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

// Occupied leaves whose boxes meet the cube of half-size `reach` around `center`, as boxes,
// merged where their union is exactly a box (mergeBoxes: a pillar's voxels become one box, and
// no free space is covered); when that is still more than `max_boxes`, the tree is read at
// coarser depths (bigger, still conservative boxes: an inner node is occupied when any child
// is, so they cover free space near obstacles) until they fit.
// Boxes merged pairwise while two are equal on two axes and touch on the third (the union of
// the result is exactly the union of the input).
std::vector<Box> mergeBoxes(std::vector<Box> boxes);

// *levels_up (optional): how many depths above the finest the boxes were read at.
std::vector<Box> boxesNear(const octomap::OcTree& tree, const Vec3& center, double reach,
                           size_t max_boxes, unsigned* levels_up = nullptr);

}  // namespace mader::node
