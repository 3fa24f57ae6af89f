// The static map of a scenario as the obstacle process publishes it: the scenario's .bt file
// (if any) with every static box voxelized into it at octomap_resolution.
#pragma once

#include <octomap/OcTree.h>

#include <memory>
#include <string>

#include "mader_scenario/scenario.hpp"

namespace mader::scenario {

// Marks every voxel that meets the box as occupied (points every half voxel, edges included).
void insertBox(octomap::OcTree* tree, const Box& box);

// The map (inner occupancy updated, pruned); null with *error set when the .bt file cannot be read.
std::unique_ptr<octomap::OcTree> buildStaticMap(const Scenario& s, std::string* error);

}  // namespace mader::scenario
