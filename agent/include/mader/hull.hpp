// Convex hull vertices of 3-D point sets (Qhull, reentrant API).
#pragma once

#include "mader/types.hpp"

namespace mader {

// The vertices of the convex hull of `points` (one point per column). When the set is
// degenerate (fewer than 4 points, or all on a plane or a line) Qhull cannot build a
// 3-D hull; the points themselves are then returned, which is still an exact (if larger)
// description of the same convex set for the separation LP.
Points3 convexHullVertices(const Points3& points);

// The vertex candidates of (conv(points) + box of half-extents h), found without a hull: the
// point p_i + s.h (s a sign vector) can be a vertex of the Minkowski sum only if no other
// point p_j dominates p_i in the octant s (s.(p_j - p_i) >= 0 on every axis). The result is a
// superset of the sum's vertices and a subset of the 8 n corner points, so it describes the
// same convex set. Motion along an axis leaves a few points per octant; oblique motion can
// leave most of them, so callers hull the candidates when there are many.
Points3 inflatedCandidates(const Points3& points, const Vec3& h);

// Every point of `points` expanded to the 8 corners of a box of half-extents `h`
// (the Minkowski sum's vertex candidates): 8 * points.cols() columns.
Points3 inflateByBox(const Points3& points, const Vec3& h);

}  // namespace mader
