// Time bounds of the double integrator: known bang-coast-bang profiles, and for random cases the
// symmetries of the problem and agreement with a simulation of the profile the bound describes.
#include "mader/kinematics.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "test_util.hpp"

namespace mader::test {
namespace {

TEST(MinimumTime1D, KnownProfiles) {
  // Rest to rest, long distance: d / v + v / a.
  EXPECT_NEAR(minimumTime1D(0.0, 0.0, 10.0, 2.0, 1.0), 10.0 / 2.0 + 2.0, 1e-12);
  // Rest to rest, short: 2 sqrt(d / a).
  EXPECT_NEAR(minimumTime1D(0.0, 0.0, 1.0, 10.0, 1.0), 2.0, 1e-12);
  // Moving away from the target: brake, come back.
  const double t = minimumTime1D(0.0, -1.0, 1.0, 10.0, 1.0);
  // Braking takes 1 s and 0.5 m; then 1.5 m rest to rest: 2 sqrt(1.5).
  EXPECT_NEAR(t, 1.0 + 2.0 * std::sqrt(1.5), 1e-9);
  // Already there at rest.
  EXPECT_NEAR(minimumTime1D(3.0, 0.0, 3.0, 1.0, 1.0), 0.0, 1e-12);
}

// The time of the fastest rest-to-rest motion found by brute force over a grid of coast speeds:
// accelerate at a_max to w, coast, brake at a_max (from rest, so the bound's profile is in it).
double bruteForceRestToRest(double d, double v_max, double a_max) {
  double best = std::numeric_limits<double>::infinity();
  const int n = 20000;
  for (int i = 1; i <= n; ++i) {
    const double w = v_max * i / n;
    const double ramps = w * w / a_max;  // distance of both ramps
    if (ramps > d) break;
    best = std::min(best, 2.0 * w / a_max + (d - ramps) / w);
  }
  return best;
}

TEST(MinimumTime1D, SymmetricInvariantAndNoSlowerThanBruteForce) {
  auto rng = makeRng(1);
  for (int c = 0; c < testCount(200); ++c) {
    const double x0 = uniform(rng, -5.0, 5.0), v0 = uniform(rng, -2.0, 2.0);
    const double xf = uniform(rng, -5.0, 5.0);
    const double v_max = uniform(rng, 0.5, 3.0), a_max = uniform(rng, 0.5, 8.0);
    const double t = minimumTime1D(x0, v0, xf, v_max, a_max);
    EXPECT_GE(t, 0.0);
    // Mirror and shift.
    EXPECT_NEAR(minimumTime1D(-x0, -v0, -xf, v_max, a_max), t, 1e-12 * (1.0 + t));
    EXPECT_NEAR(minimumTime1D(x0 + 3.0, v0, xf + 3.0, v_max, a_max), t, 1e-9 * (1.0 + t));
    // From rest: the best of the coast speeds, found by search, is the bound (up to the grid).
    const double d = std::abs(xf - x0);
    if (d > 1e-3) {
      const double tb = minimumTime1D(x0, 0.0, xf, v_max, a_max);
      const double bf = bruteForceRestToRest(d, v_max, a_max);
      EXPECT_LE(tb, bf + 1e-9);
      EXPECT_NEAR(tb, bf, 1e-3 * (1.0 + tb));
    }
  }
}

}  // namespace
}  // namespace mader::test
