// The independent safety checker: a known minimum safety ratio, known first-overlap times and
// overlap runs, window ends included, any motion as the own box, limits on polynomials with
// known maxima, and input validation.
#include "mader_obstacles/verify.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <tuple>
#include <vector>

#include "test_util.hpp"

namespace mader::verify {
namespace {

using test::line;

TEST(CheckCollisions, PassingBoxesHaveTheKnownSafetyRatio) {
  // Own box: centre (t - 5, 0, 0), half-extents 0.2. Other: centre (0, t - 7, 0), half-extents
  // (0.3, 0.6, 0.3). Delta = (t - 5, 7 - t, 0), sums (0.5, 0.8, 0.5), so the ratio is
  // max(|t - 5| / 0.5, |7 - t| / 0.8): smallest where both are equal, 0.8 (t - 5) = 0.5 (7 - t),
  // t* = 75 / 13, ratio 20 / 13 > 1.
  const PiecewisePolynomial own = line(0.0, 10.0, Vec3(-5, 0, 0), Vec3(1, 0, 0));
  const MovingBox other{[](double t) { return Vec3(0.0, t - 7.0, 0.0); }, Vec3(0.3, 0.6, 0.3)};
  const CollisionReport r = checkCollisions(own, Vec3::Constant(0.2), {other}, 0.0, 10.0);
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_FALSE(r.collision);
  EXPECT_TRUE(std::isnan(r.first_collision_time));
  EXPECT_EQ(r.first_collision_index, -1);
  // Sampled every 1 ms; the ratio changes by at most 2 per second near t*.
  EXPECT_GE(r.safety_ratio, 20.0 / 13.0 - 1e-12);
  EXPECT_LE(r.safety_ratio, 20.0 / 13.0 + 2e-3);
  EXPECT_NEAR(r.safety_ratio_time, 75.0 / 13.0, 1e-3);
  EXPECT_EQ(r.safety_ratio_index, 0);
  EXPECT_EQ(r.num_samples, 10001);
}

TEST(CheckCollisions, StaticOverlapAtTheKnownTime) {
  // Own centre x = t - 5 (half 0.2); box 1 at (1.0003, 0.1, -0.1) (half 0.3): |dx| < 0.5 for
  // t in (5.5003, 6.5003), |dy| = |dz| = 0.1 < 0.5. Box 0 is far away.
  const PiecewisePolynomial own = line(0.0, 10.0, Vec3(-5, 0, 0), Vec3(1, 0, 0));
  const std::vector<MovingBox> others = {
      staticBox(Box{Vec3(0.0, 5.0, 0.0), Vec3::Constant(0.3)}),
      staticBox(Box{Vec3(1.0003, 0.1, -0.1), Vec3::Constant(0.3)}),
  };
  const double step = 1e-3;
  const CollisionReport r = checkCollisions(own, Vec3::Constant(0.2), others, 0.0, 10.0, step);
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_TRUE(r.collision);
  EXPECT_EQ(r.first_collision_index, 1);
  EXPECT_GT(r.first_collision_time, 5.5003);
  EXPECT_LE(r.first_collision_time, 5.5003 + step);
  // Deepest: |dx| <= 0.1, then the ratio is max(|dx|, 0.1, 0.1) / 0.5 = 0.2.
  EXPECT_NEAR(r.safety_ratio, 0.2, 1e-12);
  EXPECT_EQ(r.safety_ratio_index, 1);
}

TEST(CheckCollisions, HeadOnTrajectoriesOverlapAtTheKnownTime) {
  // a: x = t - 5, b: x = 5.0013 - t, both half 0.25: |dx| = |2 t - 10.0013| < 0.5 from
  // t = 4.75065 to 5.25065.
  const PiecewisePolynomial a = line(0.0, 10.0, Vec3(-5, 0, 1), Vec3(1, 0, 0));
  const PiecewisePolynomial b = line(0.0, 10.0, Vec3(5.0013, 0, 1), Vec3(-1, 0, 0));
  const CollisionReport r =
      checkCollisions(a, Vec3::Constant(0.25), {trajectoryBox(b, Vec3::Constant(0.25))}, 0.0, 10.0);
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_TRUE(r.collision);
  EXPECT_EQ(r.first_collision_index, 0);
  EXPECT_GT(r.first_collision_time, 4.75065);
  EXPECT_LE(r.first_collision_time, 4.75065 + 1e-3);
  EXPECT_LT(r.safety_ratio, 2e-3 / 0.5);  // |dx| gets within one 2 ms sample of zero
}

TEST(CheckCollisions, WindowEndIsSampled) {
  // The overlap exists only for t > 1.0004 and the window ends at 1.0005, between two
  // multiples of the step.
  const PiecewisePolynomial own = line(0.0, 2.0, Vec3(0, 0, 0), Vec3(1, 0, 0));
  const MovingBox box = staticBox(Box{Vec3(1.5004, 0.0, 0.0), Vec3::Constant(0.3)});
  const CollisionReport hit = checkCollisions(own, Vec3::Constant(0.2), {box}, 0.0, 1.0005);
  ASSERT_TRUE(hit.ok()) << hit.error;
  EXPECT_TRUE(hit.collision);
  EXPECT_EQ(hit.first_collision_time, 1.0005);
  const CollisionReport miss = checkCollisions(own, Vec3::Constant(0.2), {box}, 0.0, 1.0003);
  ASSERT_TRUE(miss.ok()) << miss.error;
  EXPECT_FALSE(miss.collision);
  EXPECT_GT(miss.safety_ratio, 1.0);
  // A zero-length window is one sample.
  const CollisionReport one = checkCollisions(own, Vec3::Constant(0.2), {box}, 1.2, 1.2);
  ASSERT_TRUE(one.ok()) << one.error;
  EXPECT_EQ(one.num_samples, 1);
  EXPECT_TRUE(one.collision);
  EXPECT_EQ(one.first_collision_time, 1.2);
}

TEST(CheckCollisions, TouchingIsNotOverlapAndHoldAfterTheEnd) {
  // The trajectory ends at x = 1 and holds; the box edge is exactly at 1 + 0.5 from it.
  const PiecewisePolynomial own = line(0.0, 1.0, Vec3(0, 0, 0), Vec3(1, 0, 0));
  const MovingBox box = staticBox(Box{Vec3(1.5, 0.0, 0.0), Vec3(0.25, 0.25, 0.25)});
  const CollisionReport r = checkCollisions(own, Vec3::Constant(0.25), {box}, 0.0, 5.0);
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_FALSE(r.collision);
  EXPECT_DOUBLE_EQ(r.safety_ratio, 1.0);
  EXPECT_GE(r.safety_ratio_time, 1.0 - 1e-12);
}

TEST(CheckCollisions, NoOthersIsSafe) {
  const PiecewisePolynomial own = line(0.0, 1.0, Vec3::Zero(), Vec3(1, 0, 0));
  const CollisionReport r = checkCollisions(own, Vec3::Constant(0.2), {}, 0.0, 1.0);
  ASSERT_TRUE(r.ok());
  EXPECT_FALSE(r.collision);
  EXPECT_TRUE(std::isinf(r.safety_ratio));
}

TEST(CheckCollisions, RejectsBadInputs) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const PiecewisePolynomial own = line(0.0, 1.0, Vec3::Zero(), Vec3(1, 0, 0));
  const Vec3 h = Vec3::Constant(0.2);
  const MovingBox box = staticBox(Box{Vec3(5, 0, 0), h});
  EXPECT_FALSE(checkCollisions(PiecewisePolynomial{}, h, {box}, 0.0, 1.0).ok());
  PiecewisePolynomial reversed = own;
  reversed.times = {1.0, 0.0};
  EXPECT_FALSE(checkCollisions(reversed, h, {box}, 0.0, 1.0).ok());
  EXPECT_FALSE(checkCollisions(own, h, {box}, 1.0, 0.0).ok());
  EXPECT_FALSE(checkCollisions(own, h, {box}, nan, 1.0).ok());
  EXPECT_FALSE(checkCollisions(own, h, {box}, 0.0, 1.0, 0.0).ok());
  EXPECT_FALSE(checkCollisions(own, h, {box}, 0.0, 1.0, -1e-3).ok());
  EXPECT_FALSE(checkCollisions(own, h, {box}, 0.0, 1.0, nan).ok());
  EXPECT_FALSE(checkCollisions(own, h, {box}, 0.0, 1e6, 1e-9).ok());  // too many samples
  EXPECT_FALSE(checkCollisions(own, Vec3(0.2, -0.1, 0.2), {box}, 0.0, 1.0).ok());
  EXPECT_FALSE(checkCollisions(own, Vec3(0.2, nan, 0.2), {box}, 0.0, 1.0).ok());
  EXPECT_FALSE(checkCollisions(own, h, {MovingBox{}}, 0.0, 1.0).ok());
  EXPECT_FALSE(checkCollisions(own, Vec3(0.2, 0.0, 0.2),
                               {staticBox(Box{Vec3(5, 0, 0), Vec3(0.2, 0, 0.2)})}, 0.0, 1.0)
                   .ok());  // half-extent sum 0 on y
  const MovingBox nan_box{[nan](double t) { return t > 0.5 ? Vec3(nan, 0, 0) : Vec3(5, 0, 0); }, h};
  const CollisionReport r = checkCollisions(own, h, {box, nan_box}, 0.0, 1.0);
  EXPECT_FALSE(r.ok());
  EXPECT_FALSE(r.collision);
}

TEST(CheckCollisions, OverlapRunsHaveTheKnownSamples) {
  // Own centre x = t - 5 (half 0.2) passes box 0 at x = 1.0003 (half 0.3) while
  // |t - 6.0003| < 0.5: samples 5.501 .. 6.500. Box 1 is at x = 3.0003 until t = 8.5 and at
  // x = -1 from then on: the own box overlaps it on samples 7.501 .. 8.499 only.
  const PiecewisePolynomial own = line(0.0, 10.0, Vec3(-5, 0, 0), Vec3(1, 0, 0));
  const std::vector<MovingBox> others = {
      staticBox(Box{Vec3(1.0003, 0.0, 0.0), Vec3::Constant(0.3)}),
      MovingBox{[](double t) { return Vec3(t < 8.5 ? 3.0003 : -1.0, 0.0, 0.0); },
                Vec3::Constant(0.3)},
  };
  const CollisionReport r = checkCollisions(own, Vec3::Constant(0.2), others, 0.0, 10.0);
  ASSERT_TRUE(r.ok()) << r.error;
  ASSERT_EQ(r.overlaps.size(), 2u);
  EXPECT_EQ(r.overlaps[0].index, 0);
  EXPECT_NEAR(r.overlaps[0].first_time, 5.501, 1e-9);
  EXPECT_NEAR(r.overlaps[0].last_time, 6.500, 1e-9);
  EXPECT_EQ(r.overlaps[1].index, 1);
  EXPECT_NEAR(r.overlaps[1].first_time, 7.501, 1e-9);
  EXPECT_NEAR(r.overlaps[1].last_time, 8.499, 1e-9);
  EXPECT_EQ(r.first_collision_time, r.overlaps[0].first_time);
  // Two runs of the same box, and runs that reach the window's ends.
  const MovingBox twice = staticBox(Box{Vec3(0.0, 0.0, 0.0), Vec3::Constant(0.3)});
  const PiecewisePolynomial back = line(0.0, 2.0, Vec3(0, 0, 0), Vec3(1, 0, 0));  // holds at 1
  PiecewisePolynomial there_and_back = back;
  Mat34 c = Mat34::Zero();
  c.col(2) = Vec3(-2, 0, 0);
  c.col(3) = Vec3(2, 0, 0);
  there_and_back.times = {0.0, 2.0, 4.0};
  there_and_back.coeffs = {back.coeffs[0], c};  // x = t, then x = 4 - t
  const CollisionReport w =
      checkCollisions(there_and_back, Vec3::Constant(0.2), {twice}, 0.0, 4.0, 1e-3);
  ASSERT_TRUE(w.ok()) << w.error;
  ASSERT_EQ(w.overlaps.size(), 2u);  // |x| < 0.5: t < 0.5 and t > 3.5
  EXPECT_EQ(w.overlaps[0].first_time, 0.0);
  EXPECT_NEAR(w.overlaps[0].last_time, 0.499, 1e-9);
  EXPECT_NEAR(w.overlaps[1].first_time, 3.501, 1e-9);
  EXPECT_EQ(w.overlaps[1].last_time, 4.0);
}

TEST(CheckCollisions, AnyMotionGivesTheSameReportAsItsTrajectory) {
  auto rng = test::makeRng(4);
  for (int c = 0; c < test::testCount(20); ++c) {
    const PiecewisePolynomial own = test::randomHermite(rng, 4, 0.0);
    const Vec3 h = Vec3::Constant(test::uniform(rng, 0.2, 0.8));
    std::vector<MovingBox> others;
    for (int k = 0; k < 3; ++k) {
      others.push_back(trajectoryBox(test::randomHermite(rng, 3, 0.5), Vec3::Constant(0.3)));
    }
    const CollisionReport a = checkCollisions(own, h, others, -0.5, 4.0, 2e-3);
    const CollisionReport b = checkCollisions(trajectoryBox(own, h), others, -0.5, 4.0, 2e-3);
    ASSERT_TRUE(a.ok() && b.ok()) << a.error << b.error;
    // Everything the report says, to the bit.
    auto all = [](const CollisionReport& r) {
      std::vector<std::tuple<int, double, double>> runs;
      for (const OverlapRun& o : r.overlaps) runs.emplace_back(o.index, o.first_time, o.last_time);
      return std::make_tuple(r.collision, r.first_collision_index, r.safety_ratio,
                             r.safety_ratio_index, r.num_samples, runs);
    };
    EXPECT_EQ(all(a), all(b));
    EXPECT_EQ(a.safety_ratio_time, b.safety_ratio_time);
  }
  EXPECT_FALSE(checkCollisions(MovingBox{}, {}, 0.0, 1.0).ok());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(checkCollisions(MovingBox{[nan](double) { return Vec3(nan, 0, 0); }, Vec3::Ones()},
                               {}, 0.0, 1.0)
                   .ok());
}

// x(t) = L (3 s^2 - 2 s^3), s = t / T: v = 6 L / T s (1 - s), largest 1.5 L / T at s = 1/2;
// a = L / T^2 (6 - 12 s), largest 6 L / T^2 at both ends. With L = 4 and T = 2: 3 m/s, 6 m/s^2.
// y holds 1, z moves at a constant 0.5 m/s.
PiecewisePolynomial smoothstep() {
  PiecewisePolynomial pp;
  pp.times = {0.0, 2.0};
  Mat34 c = Mat34::Zero();
  c.row(0) << -8.0, 12.0, 0.0, 0.0;
  c.row(1) << 0.0, 0.0, 0.0, 1.0;
  c.row(2) << 0.0, 0.0, 1.0, 0.0;
  pp.coeffs = {c};
  return pp;
}

TEST(CheckLimits, KnownMaximaOfASmoothstep) {
  const PiecewisePolynomial pp = smoothstep();
  const LimitReport r = checkLimits(pp, Vec3(3.0, 1.0, 1.0), Vec3(6.0, 1.0, 1.0), 0.0, 2.0);
  ASSERT_TRUE(r.error.empty()) << r.error;
  EXPECT_TRUE(r.ok);
  EXPECT_NEAR(r.max_velocity.x(), 3.0, 1e-12);
  EXPECT_EQ(r.max_velocity.y(), 0.0);
  EXPECT_NEAR(r.max_velocity.z(), 0.5, 1e-12);
  EXPECT_NEAR(r.velocity_ratio, 1.0, 1e-12);
  EXPECT_NEAR(r.velocity_ratio_time, 1.0, 1e-12);
  EXPECT_NEAR(r.max_acceleration.x(), 6.0, 1e-12);
  EXPECT_NEAR(r.acceleration_ratio, 1.0, 1e-12);

  const LimitReport slow = checkLimits(pp, Vec3(2.9, 1.0, 1.0), Vec3(6.0, 1.0, 1.0), 0.0, 2.0);
  ASSERT_TRUE(slow.error.empty());
  EXPECT_FALSE(slow.ok);
  EXPECT_NEAR(slow.velocity_ratio, 3.0 / 2.9, 1e-12);
  const LimitReport z = checkLimits(pp, Vec3(5.0, 1.0, 0.4), Vec3(6.0, 1.0, 1.0), 0.0, 2.0);
  EXPECT_FALSE(z.ok);
  EXPECT_NEAR(z.velocity_ratio, 0.5 / 0.4, 1e-12);
  const LimitReport acc = checkLimits(pp, Vec3(3.0, 1.0, 1.0), Vec3(5.0, 1.0, 1.0), 0.0, 2.0);
  EXPECT_FALSE(acc.ok);
  EXPECT_NEAR(acc.acceleration_ratio, 6.0 / 5.0, 1e-12);
  // Within tolerance.
  const LimitReport tol =
      checkLimits(pp, Vec3(3.0 - 1e-9, 1.0, 1.0), Vec3(6.0, 1.0, 1.0), 0.0, 2.0, 1e-3, 1e-6);
  EXPECT_TRUE(tol.ok);
  // A window that misses the peak sees less.
  const LimitReport part = checkLimits(pp, Vec3(3.0, 1.0, 1.0), Vec3(6.0, 1.0, 1.0), 0.0, 0.5);
  EXPECT_NEAR(part.max_velocity.x(), 6.0 * 4.0 / 2.0 * 0.25 * 0.75, 1e-12);
  // Holding after the end: zero velocity and acceleration.
  const LimitReport after = checkLimits(pp, Vec3::Ones(), Vec3::Ones(), 2.5, 4.0);
  EXPECT_TRUE(after.ok);
  EXPECT_EQ(after.max_velocity, Vec3::Zero());
  EXPECT_EQ(after.max_acceleration, Vec3::Zero());
}

TEST(CheckLimits, AccelerationJumpAtABreakpointIsSeenFromTheLeft) {
  // [0, 1]: x = t^3 (a = 6 t, 6 at the left of t = 1); [1, 2]: x = 1 + 3 (t - 1) (a = 0).
  PiecewisePolynomial pp;
  pp.times = {0.0, 1.0, 2.0};
  Mat34 c0 = Mat34::Zero(), c1 = Mat34::Zero();
  c0(0, 0) = 1.0;
  c1(0, 2) = 3.0;
  c1(0, 3) = 1.0;
  pp.coeffs = {c0, c1};
  const LimitReport r = checkLimits(pp, Vec3::Constant(3.0), Vec3::Constant(6.0), 0.0, 2.0);
  ASSERT_TRUE(r.error.empty()) << r.error;
  EXPECT_EQ(pp.acceleration(1.0).x(), 0.0);  // eval takes the right-hand segment
  EXPECT_NEAR(r.max_acceleration.x(), 6.0, 1e-12);
  EXPECT_NEAR(r.acceleration_ratio_time, 1.0, 1e-12);
  EXPECT_NEAR(r.max_velocity.x(), 3.0, 1e-12);
  EXPECT_TRUE(r.ok);
  const LimitReport tight = checkLimits(pp, Vec3::Constant(3.0), Vec3::Constant(5.99), 0.0, 2.0);
  EXPECT_FALSE(tight.ok);
}

TEST(CheckLimits, RejectsBadInputs) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const PiecewisePolynomial pp = smoothstep();
  const Vec3 ok = Vec3::Ones();
  EXPECT_FALSE(checkLimits(PiecewisePolynomial{}, ok, ok, 0.0, 1.0).error.empty());
  EXPECT_FALSE(checkLimits(pp, Vec3(1, 0, 1), ok, 0.0, 1.0).error.empty());
  EXPECT_FALSE(checkLimits(pp, Vec3(1, -1, 1), ok, 0.0, 1.0).error.empty());
  EXPECT_FALSE(checkLimits(pp, ok, Vec3(1, 1, nan), 0.0, 1.0).error.empty());
  EXPECT_FALSE(checkLimits(pp, ok, ok, 1.0, 0.0).error.empty());
  EXPECT_FALSE(checkLimits(pp, ok, ok, 0.0, 1.0, 0.0).error.empty());
  EXPECT_FALSE(checkLimits(pp, ok, ok, 0.0, 1.0, 1e-3, -1.0).error.empty());
  EXPECT_FALSE(checkLimits(pp, ok, ok, 0.0, 1.0, 1e-3, nan).error.empty());
  EXPECT_FALSE(checkLimits(pp, ok, ok, 0.0, 1.0).ok);  // valid inputs, but over the limits
}

}  // namespace
}  // namespace mader::verify
