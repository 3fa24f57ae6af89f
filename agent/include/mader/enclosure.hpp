// Polyhedral outer representations C_ij of other objects over one interval of the plan
// (docs/design.md#replanning, step 4). Every returned set is the vertex set of a convex hull
// that contains every position the other object's centre can take during [ta, tb],
// inflated by the sum of both half-extents.
#pragma once

#include "mader/piecewise.hpp"
#include "mader/types.hpp"

namespace mader {

// A dynamic obstacle: its predicted trajectory sampled with step gamma over [ta, tb] (ends
// included), each sample inflated by `inflate` (obstacle + own half-extent). The chord
// between consecutive samples can miss the curve by at most max|p''| h^2 / 8 per axis
// (h the step actually used); that bound, computed exactly from the cubic pieces, is added
// to the inflation so the set is a true enclosure, not a sampled approximation.
Points3 sampledEnclosure(const PiecewisePolynomial& traj, const Vec3& inflate, double ta,
                         double tb, double gamma);

// An agent: the MINVO control points of its committed trajectory restricted exactly to
// [ta, tb] (each overlapping piece re-parametrized, hold segments before the first and
// after the last breakpoint), inflated by `inflate`. The MINVO points of a cubic piece
// enclose it, so this is exact with no sampling.
Points3 minvoEnclosure(const PiecewisePolynomial& traj, const Vec3& inflate, double ta, double tb);

// Where an agent rests from t_f on (the end of its plan) must stay clear of the rest of
// another agent's trajectory: minvoEnclosure over [t_f, max(t_f + 1e-3, its end)] (both rest
// once both have ended, so that covers all time). The planner and the deconfliction check use
// this one set.
Points3 restEnclosure(const PiecewisePolynomial& traj, const Vec3& inflate, double tf);

// An axis-aligned box [*lo, *hi] that contains every position of `traj` over [ta, tb] (ta <=
// tb), from the Bernstein points of each overlapping piece (convex hull property), and, in
// *acc (if not null), a per-axis bound on |p''| there. O(pieces in the window), no sampling:
// an object whose box, inflated by what its enclosures add, misses a region has every
// enclosure of that window outside it.
void trajectoryBounds(const PiecewisePolynomial& traj, double ta, double tb, Vec3* lo, Vec3* hi,
                      Vec3* acc);

// A static box inflated by the own half-extent: its 8 corners.
Points3 boxEnclosure(const Box& box, const Vec3& own_half_extent);

}  // namespace mader
