// Cheap sufficient tests for the separating-plane LP (separator.hpp): each one, when it says
// yes, has proved that a plane with n.c + d >= 1 on C and n.v + d <= -1 on V exists, so the
// LP would be feasible and need not be solved. When they say no, nothing is known: solve the
// LP. Octopus Search runs them before every LP.
#pragma once

#include "mader/types.hpp"

namespace mader {

// Per-set figures computed once per search: axis-aligned bounds and the centroid.
struct HullBounds {
  Vec3 min = Vec3::Zero(), max = Vec3::Zero(), centroid = Vec3::Zero();
  bool empty = true;
};
HullBounds hullBounds(const Points3& C);

// Smallest gap (m) between the projections that the axis test accepts: below it the LP
// decides (its plane would have |n| >= 2 / gap).
constexpr double kMinAxisGap = 1e-3;

// True when `plane` (found earlier for the same C, so n.c + d >= 1 holds there) also keeps
// every point of V at n.v + d <= -1.
bool planeKeepsBelow(const Plane& plane, const Mat34& V);

// True when the projections of C and V on some axis are apart by at least kMinAxisGap: the
// coordinate axes (from the bounds) and the direction between the centroids. `b` must be
// hullBounds(C). An empty C is separable from anything finite.
bool axisSeparates(const HullBounds& b, const Points3& C, const Mat34& V);

}  // namespace mader
