// The escape (docs/safety.md): the exact speed bounds against dense sampling, the sampled
// world's check against a fine independent overlap test (it must never call a touching pair
// clear), and escape plans against obstacles, agents, boxes and the floor, checked by dense
// sampling of what they would fly.
#include "mader/escape.hpp"

#include <gtest/gtest.h>

#include <random>

#include "agent_test_util.hpp"
#include "mader/bspline.hpp"

namespace mader::test {
namespace {

PiecewisePolynomial randomPiecewise(std::mt19937_64* rng, double t0, int segments, double scale) {
  std::uniform_real_distribution<double> u(-1.0, 1.0), h(0.2, 1.0);
  PiecewisePolynomial p;
  p.times = {t0};
  for (int i = 0; i < segments; ++i) {
    p.times.push_back(p.times.back() + h(*rng));
    Mat34 c;
    for (int r = 0; r < 3; ++r)
      for (int k = 0; k < 4; ++k) c(r, k) = scale * u(*rng);
    // Continuous, as every trajectory that is flown: each piece starts where the last ended.
    if (!p.coeffs.empty()) c.col(3) = p.coeffs.back().rowwise().sum();
    p.coeffs.push_back(c);
  }
  return p;
}

bool overlap(const Vec3& a, const Vec3& ha, const Vec3& b, const Vec3& hb) {
  return ((a - b).cwiseAbs().array() < (ha + hb).array()).all();
}

// First time in [t0, t1] (step 1e-3) at which the two boxes overlap, or +inf.
double denseFirstOverlap(const PiecewisePolynomial& a, const Vec3& ha, const PiecewisePolynomial& b,
                         const Vec3& hb, double t0, double t1) {
  for (double t = t0; t <= t1; t += 1e-3)
    if (overlap(a.position(t), ha, b.position(t), hb)) return t;
  return std::numeric_limits<double>::infinity();
}

TEST(Escape, AxisBoundsMatchDenseSampling) {
  std::mt19937_64 rng(3);
  for (int trial = 0; trial < 200; ++trial) {
    const PiecewisePolynomial p = randomPiecewise(&rng, 0.0, 3, 2.0);
    const double t0 = 0.3 * p.endTime(), t1 = 0.8 * p.endTime();
    Vec3 v_dense = Vec3::Zero(), a_dense = Vec3::Zero();
    for (double t = t0; t <= t1; t += 1e-4) v_dense = v_dense.cwiseMax(p.velocity(t).cwiseAbs());
    for (double t = p.startTime(); t < p.endTime(); t += 1e-4)
      a_dense = a_dense.cwiseMax(p.acceleration(t).cwiseAbs());
    const Vec3 v = maxAxisSpeed(p, t0, t1), a = maxAxisAcceleration(p);
    for (int k = 0; k < 3; ++k) {
      EXPECT_GE(v[k], v_dense[k] - 1e-9);
      EXPECT_LE(v[k], v_dense[k] + 1e-2 * (1 + v_dense[k]));  // tight, not just an upper bound
      EXPECT_GE(a[k], a_dense[k] - 1e-9);
      EXPECT_LE(a[k], a_dense[k] + 1e-2 * (1 + a_dense[k]));
    }
  }
}

// A random own trajectory (a box of half-extent 0.15) and a random other object, an agent on
// odd trials and a dynamic obstacle on even ones.
struct RandomPair {
  PiecewisePolynomial own;
  Vec3 he = Vec3::Constant(0.15);
  OtherTrajectory other;
};

RandomPair randomPair(std::mt19937_64* rng, int trial) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  RandomPair p;
  p.own = randomPiecewise(rng, 0.0, 3, 1.0);
  p.other.trajectory = randomPiecewise(rng, 0.0, 3, 1.0);
  p.other.half_extent = Vec3::Constant(0.2 + 0.2 * std::abs(u(*rng)));
  p.other.kind = trial % 2 ? TrajectoryKind::kAgent : TrajectoryKind::kDynamicObstacle;
  return p;
}

// The span [0, kPairSpan] (s) over which a pair is checked.
constexpr double kPairSpan = 2.0;

// The first hit `firstHit` reports for the other object of a pair, over [0, kPairSpan], by the
// coarse step 0.05 s (the margins, and the closer look, must cover it).
double sampledFirstHit(const RandomPair& p) {
  const SampledWorld w({p.other}, {}, 0.0, kPairSpan, 0.05);
  const SampledWorld::Hit h = w.firstHit(p.own, p.he, Workspace::unbounded());
  return p.other.kind == TrajectoryKind::kAgent ? h.agent : h.obstacle;
}

// The first time the pair's boxes, the own one grown by `grow`, overlap over [0, kPairSpan]
// (dense sampling).
double denseFirstHit(const RandomPair& p, double grow = 0.0) {
  return denseFirstOverlap(p.own, p.he + Vec3::Constant(grow), p.other.trajectory,
                           p.other.half_extent, 0.0, kPairSpan);
}

TEST(Escape, SampledWorldNeverCallsATouchingPairClear) {
  std::mt19937_64 rng(11);
  int clear = 0, hit = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const RandomPair p = randomPair(&rng, trial);
    const double first = sampledFirstHit(p);
    const double dense = denseFirstHit(p);
    if (dense < std::numeric_limits<double>::infinity()) {
      ++hit;
      // A hit is reported no later than the true first contact (to within one step).
      EXPECT_LE(first, dense + 1e-9) << "trial " << trial;
    } else if (first == std::numeric_limits<double>::infinity()) {
      ++clear;
    }
  }
  // Both kinds of cases occurred, so the test says something.
  EXPECT_GT(clear, 20);
  EXPECT_GT(hit, 20);
}

// The closer look at a flagged sample: two boxes that stay 2 cm apart (by dense sampling) are
// declared clear, although the grid's inflation alone (closing speed times half a 0.05 s step,
// several cm here) would have called many of them touching.
TEST(Escape, SampledWorldCallsAPairThatStaysApartClear) {
  std::mt19937_64 rng(12);
  int near = 0, apart = 0;
  for (int trial = 0; trial < 600; ++trial) {
    const RandomPair p = randomPair(&rng, trial);
    const double kInf = std::numeric_limits<double>::infinity();
    if (denseFirstHit(p, 0.02) < kInf) continue;  // not 2 cm apart throughout
    ++apart;
    // Within the inflation of the grid somewhere: the unrefined test would have flagged it.
    if (denseFirstHit(p, 0.1) < kInf) ++near;
    EXPECT_EQ(sampledFirstHit(p), kInf) << "trial " << trial;
  }
  EXPECT_GT(apart, 50);
  EXPECT_GT(near, 20);
}

TEST(Escape, StaticBoxesAndTheWorkspaceAreChecked) {
  const PiecewisePolynomial down = lineTrajectory(Vec3(0, 0, 1), 0.0, Vec3(0, 0, -1), 2.0);
  Workspace floor;
  floor.min.z() = 0.0;
  Box b;
  b.center = Vec3(0, 0, 0.5);
  b.half_extent = Vec3(0.2, 0.2, 0.05);
  const SampledWorld w({}, {b}, 0.0, 2.0, 0.02);
  const SampledWorld::Hit h = w.firstHit(down, Vec3::Constant(0.1), floor);
  // The box top is at 0.55, the agent's bottom reaches it at z = 0.65: t = 0.35.
  EXPECT_LE(h.box, 0.35 + 1e-9);
  EXPECT_GT(h.box, 0.25);
  // The floor: the bottom at 0 when z = 0.1, t = 0.9.
  EXPECT_LE(h.workspace, 0.9 + 1e-9);
  EXPECT_GT(h.workspace, 0.8);
  EXPECT_EQ(h.agent, std::numeric_limits<double>::infinity());
}

struct Check {
  double first_obstacle_overlap;
  bool within_limits;
  double lowest_bottom;
};

Check fly(const EscapeResult& r, const EscapeOptions& o, const std::vector<OtherTrajectory>& others,
          double t_end) {
  Check c{std::numeric_limits<double>::infinity(), true, 1e9};
  const PiecewisePolynomial& t = r.trajectory;
  for (double s = t.startTime(); s <= t_end; s += 1e-3) {
    const Vec3 p = t.position(s);
    c.lowest_bottom = std::min(c.lowest_bottom, p.z() - o.half_extent.z());
    if ((t.velocity(s).cwiseAbs().array() > o.v_max.array() + 1e-6).any()) c.within_limits = false;
    if (s < t.endTime() &&
        (t.acceleration(s).cwiseAbs().array() > o.a_max.array() + 1e-6).any()) {
      c.within_limits = false;
    }
    for (const OtherTrajectory& ot : others) {
      if (overlap(p, o.half_extent, ot.trajectory.position(s), ot.half_extent)) {
        c.first_obstacle_overlap = std::min(c.first_obstacle_overlap, s);
      }
    }
  }
  return c;
}

// An escape from p at time t_in, preferring goal, above the floor z = 0.
EscapeRequest requestAboveTheFloor(double t_in, const Vec3& p, const Vec3& goal) {
  EscapeRequest r;
  r.t_in = t_in;
  r.p = p;
  r.goal = goal;
  r.workspace.min.z() = 0.0;
  return r;
}

// Another object of `kind`, a cube of half-extent `half`, flying `trajectory`.
OtherTrajectory otherCube(TrajectoryKind kind, double half, const PiecewisePolynomial& trajectory) {
  OtherTrajectory o;
  o.kind = kind;
  o.half_extent = Vec3::Constant(half);
  o.trajectory = trajectory;
  return o;
}

TEST(Escape, GetsOutOfTheWayOfAnObstacleComingThroughTheRestPoint) {
  // The agent moves at 1 m/s along x; an obstacle comes down the same line at 3 m/s and passes
  // through where the agent would stop, 1 s from now.
  EscapeOptions o;
  EscapeRequest r = requestAboveTheFloor(10.0, Vec3(0, 0, 1), Vec3(8, 0, 1));
  r.v = Vec3(1, 0, 0);
  r.others = {otherCube(TrajectoryKind::kDynamicObstacle, 0.3,
                        lineTrajectory(Vec3(3.3, 0, 1), 10.0, Vec3(-14.7, 0, 1), 16.0))};
  const EscapeResult res = planEscape(r, o);
  ASSERT_TRUE(res.found) << res.message;
  EXPECT_NEAR(res.horizon, 16.0, 1e-9);
  EXPECT_NEAR(res.clear_until, res.horizon, 1e-9);
  const Check c = fly(res, o, r.others, 16.0);
  EXPECT_EQ(c.first_obstacle_overlap, std::numeric_limits<double>::infinity());
  EXPECT_TRUE(c.within_limits);
  EXPECT_GE(c.lowest_bottom, 0.0);
  // It starts from the given state.
  EXPECT_LT((res.trajectory.position(10.0) - r.p).norm(), 1e-9);
  EXPECT_LT((res.trajectory.velocity(10.0) - r.v).norm(), 1e-9);
  EXPECT_LT(res.ms, 1e4);
}

TEST(Escape, StaysClearOfAgentsAndBoxesAndPrefersTheGoal) {
  EscapeOptions o;
  EscapeRequest r = requestAboveTheFloor(0.0, Vec3(0, 0, 1), Vec3(0, 5, 1));
  // Another agent parked 0.6 m towards the goal, a pillar to the side.
  const OtherTrajectory agent = otherCube(
      TrajectoryKind::kAgent, 0.15, lineTrajectory(Vec3(0, 0.6, 1), 0.0, Vec3(0, 0.6, 1), 1.0));
  r.others = {agent};
  Box pillar;
  pillar.center = Vec3(0.8, 0, 2);
  pillar.half_extent = Vec3(0.2, 0.2, 2);
  r.static_boxes = {pillar};
  const EscapeResult res = planEscape(r, o);
  ASSERT_TRUE(res.found) << res.message;
  EXPECT_GT(res.agent_rejected + res.box_rejected, 0);
  for (double s = 0.0; s <= res.trajectory.endTime() + 0.5; s += 1e-3) {
    const Vec3 p = res.trajectory.position(s);
    EXPECT_FALSE(overlap(p, o.half_extent, agent.trajectory.position(s), agent.half_extent)) << s;
    EXPECT_FALSE(overlap(p, o.half_extent, pillar.center, pillar.half_extent)) << s;
    EXPECT_GE(p.z() - o.half_extent.z(), -1e-9);
  }
  // Nothing threatens: it ends nearer the goal than it started.
  EXPECT_LT((res.target - r.goal).norm(), (r.p - r.goal).norm());
}

TEST(Escape, AnAgentAtRestRightNextToAPillarCanLeave) {
  // The planner's separation lets an agent stop a hair from a pillar: the half step's margin is
  // taken from the speed around each sample, so the contact at rest is not counted.
  EscapeOptions o;
  EscapeRequest r;
  r.p = Vec3(0, 0, 1);
  r.goal = Vec3(-5, 0, 1);
  Box pillar;
  pillar.half_extent = Vec3(0.2, 0.2, 2);
  pillar.center = Vec3(0.15 + 0.2 + 0.002, 0, 2);  // 2 mm between the boxes
  r.static_boxes = {pillar};
  // An obstacle on its way to the agent.
  const OtherTrajectory ob = otherCube(TrajectoryKind::kDynamicObstacle, 0.3,
                                       lineTrajectory(Vec3(0, 4, 1), 0.0, Vec3(0, -8, 1), 6.0));
  r.others = {ob};
  const EscapeResult res = planEscape(r, o);
  ASSERT_TRUE(res.found) << res.message;
  EXPECT_NEAR(res.clear_until, res.horizon, 1e-9);
  for (double s = 0.0; s <= 6.0; s += 1e-3) {
    const Vec3 p = res.trajectory.position(s);
    EXPECT_FALSE(overlap(p, o.half_extent, pillar.center, pillar.half_extent)) << s;
    EXPECT_FALSE(overlap(p, o.half_extent, ob.trajectory.position(s), ob.half_extent)) << s;
  }
}

TEST(Escape, RejectsBadInput) {
  EscapeOptions o;
  EscapeRequest r;
  r.p = Vec3(std::nan(""), 0, 0);
  EXPECT_FALSE(planEscape(r, o).found);
  EXPECT_NE(planEscape(r, o).message.find("finite"), std::string::npos);
  r.p = Vec3::Zero();
  o.step = 0.0;
  EXPECT_NE(planEscape(r, o).message.find("step"), std::string::npos);
  o = EscapeOptions();
  OtherTrajectory bad;
  bad.trajectory.times = {0.0};
  r.others = {bad};
  EXPECT_NE(planEscape(r, o).message.find("others[0]"), std::string::npos);
}

}  // namespace
}  // namespace mader::test
