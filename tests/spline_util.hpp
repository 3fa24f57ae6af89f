// Random clamped uniform cubic B-splines for the spline and basis tests: the library's spline
// together with the independent Cox-de Boor reference (test_util.hpp) over the same knots and
// control points.
#pragma once

#include <random>
#include <vector>

#include "mader/bspline.hpp"
#include "test_util.hpp"

namespace mader::test {

// Where a random spline is drawn from: start time in [-t_range, t_range], interval length in
// [dt_min, dt_max] (s), control points in [-q_range, q_range]^3.
struct SplineRanges {
  double t_range = 10.0;
  double dt_min = 0.1, dt_max = 1.5;
  double q_range = 5.0;
};

struct RandomSpline {
  double t_in = 0.0;
  double dt = 0.0;
  std::vector<Vec3> q;
  ClampedBSpline s;
  ReferenceSpline ref;
};

// Draws t_in, then dt, then the num_pol + 3 control points in order.
inline RandomSpline randomSpline(std::mt19937& rng, int num_pol, const SplineRanges& ranges = {}) {
  RandomSpline r;
  r.t_in = uniform(rng, -ranges.t_range, ranges.t_range);
  r.dt = uniform(rng, ranges.dt_min, ranges.dt_max);
  r.q.resize(num_pol + 3);
  for (Vec3& p : r.q) p = randomVec3(rng, -ranges.q_range, ranges.q_range);
  r.s = ClampedBSpline(r.t_in, r.dt, r.q);
  r.ref = referenceClamped(r.t_in, r.dt, r.q);
  return r;
}

// The cases of a randomized spline test: testCount(fallback_count) splines with num_pol
// intervals, drawn one after the other from makeRng(salt).
inline std::vector<RandomSpline> randomSplines(unsigned salt, int num_pol, int fallback_count,
                                               const SplineRanges& ranges = {}) {
  auto rng = makeRng(salt);
  const int count = testCount(fallback_count);
  std::vector<RandomSpline> cases;
  for (int it = 0; it < count; ++it) cases.push_back(randomSpline(rng, num_pol, ranges));
  return cases;
}

}  // namespace mader::test
