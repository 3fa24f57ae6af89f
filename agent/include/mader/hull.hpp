// Convex hull vertices of 3-D point sets (Qhull, reentrant API).
#pragma once

#include "mader/types.hpp"

namespace mader {

// The vertices of the convex hull of `points` (one point per column). When the set is
// degenerate (fewer than 4 points, or all on a plane or a line) Qhull cannot build a
// 3-D hull; the points themselves are then returned, which is still an exact (if larger)
// description of the same convex set for the separation LP.
Points3 convexHullVertices(const Points3& points);

// Every point of `points` expanded to the 8 corners of a box of half-extents `h`
// (the Minkowski sum's vertex candidates): 8 * points.cols() columns.
Points3 inflateByBox(const Points3& points, const Vec3& h);

}  // namespace mader
