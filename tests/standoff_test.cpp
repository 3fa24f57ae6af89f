// Standoffs: the stall detector and the right-hand detour, then two agents face to face that
// plan in turn (each against the other's last plan): with the detour both reach their goals,
// and dense sampling finds no overlap of their boxes at any time.
#include <gtest/gtest.h>

#include "mader/planner.hpp"
#include "mader/standoff.hpp"
#include "mader_obstacles/verify.hpp"

namespace mader {
namespace {

TEST(Standoff, RightOfIsPerpendicularOnTheRightAtTheGivenDistance) {
  const Vec3 p(1, 2, 3);
  for (const Vec3& goal : {Vec3(5, 2, 3), Vec3(-3, 7, 0), Vec3(1, -4, 9)}) {
    const Vec3 r = rightOf(p, goal, 0.7);
    const Vec3 side = r - p;
    Vec3 h = goal - p;
    h.z() = 0;
    EXPECT_NEAR(side.norm(), 0.7, 1e-12);
    EXPECT_NEAR(side.dot(h), 0.0, 1e-12);
    EXPECT_NEAR(side.z(), 0.0, 1e-12);
    EXPECT_LT(h.cross(side).z(), 0.0);  // clockwise from the heading, seen from above
  }
  // Straight above: the x axis is the heading.
  EXPECT_LT((rightOf(p, Vec3(1, 2, 8), 1.0) - Vec3(1, 1, 3)).norm(), 1e-12);
}

TEST(Standoff, StalledPlansStartADetourThatEnds) {
  StandoffOptions o;
  o.stalled_plans = 3;
  o.stalled_s = 1.0;
  o.detour_plans = 2;
  StandoffMonitor m(o);
  const Vec3 goal(-10, 0, 1), p(0, 0, 1);
  EXPECT_EQ(m.planningGoal(goal), goal);
  // Progress resets the count.
  m.committed(0.0, p, p, goal);
  m.committed(0.5, p, p, goal);
  m.committed(0.6, p, p + Vec3(-0.5, 0, 0), goal);
  m.committed(0.7, p, p, goal);
  m.committed(1.2, p, p, goal);
  EXPECT_FALSE(m.detouring());
  // Three stalled plans, but within less than a second.
  m.committed(1.6, p, p, goal);
  EXPECT_FALSE(m.detouring());
  m.committed(1.8, p, p + Vec3(-0.01, 0, 0), goal);
  ASSERT_TRUE(m.detouring());
  EXPECT_EQ(m.detours(), 1);
  const Vec3 d = m.planningGoal(goal);
  EXPECT_LT((d - Vec3(-0.01, 1.0, 1.0)).norm(), 1e-12);  // heading -x: the right is +y
  // Two plans towards it, whatever they achieve, then the goal again.
  m.committed(2.0, p, d, goal);
  EXPECT_TRUE(m.detouring());
  m.committed(2.2, d, d, goal);
  EXPECT_FALSE(m.detouring());
  EXPECT_EQ(m.planningGoal(goal), goal);
  // A new goal ends a detour at once.
  for (double t = 3.0; t < 5.0; t += 0.5) m.committed(t, p, p, goal);
  ASSERT_TRUE(m.detouring());
  const Vec3 other_goal(0, 10, 1);
  EXPECT_EQ(m.planningGoal(other_goal), other_goal);
  m.committed(5.5, p, p, other_goal);
  EXPECT_FALSE(m.detouring());
  // An agent at its goal is not stalled.
  StandoffMonitor at_goal(o);
  for (double t = 0.0; t < 3.0; t += 0.5) at_goal.committed(t, goal, goal, goal);
  EXPECT_FALSE(at_goal.detouring());
}

PiecewisePolynomial holdAt(const Vec3& p, double t0) {
  PiecewisePolynomial pp;
  pp.times = {t0, t0 + 1.0};
  Mat34 c = Mat34::Zero();
  c.col(3) = p;
  pp.coeffs = {c};
  return pp;
}

// Agent i flies plan k from its start time on; before it, the plan it replaced.
struct Flown {
  std::vector<PiecewisePolynomial> plans;
  Vec3 position(double t) const {
    for (size_t k = plans.size(); k-- > 0;)
      if (t >= plans[k].startTime() || k == 0) return plans[k].position(t);
    return plans.front().position(t);
  }
};

// Two agents at rest with their boxes 2 mm apart (as seen in a swap at 300 ms delay), each with its goal behind the other; they plan
// in turn every 0.3 s against the other's last plan. Returns how many reached their goals.
int faceToFace(bool detour, double* min_ratio) {
  PlannerOptions o;
  o.v_max = Vec3(1.7, 1.7, 1.7);
  o.a_max = Vec3(6.2, 6.2, 6.2);
  o.terminal_hold_s = 1.5;
  Planner planner(o);
  const Vec3 goal[2] = {Vec3(-10, 0, 1), Vec3(10, 0, 1)};
  Flown flown[2];
  flown[0].plans = {holdAt(Vec3(-0.9729, 0, 1), 0.0)};
  flown[1].plans = {holdAt(Vec3(-1.2748, 0.007, 1), 0.0)};
  StandoffMonitor monitor[2];
  double t = 1.0;
  for (int it = 0; it < 80; ++it) {
    const int i = it % 2, k = 1 - i;
    t += 0.3;
    const PiecewisePolynomial& mine = flown[i].plans.back();
    PlanRequest r;
    r.t_in = t;
    r.p = mine.position(t);
    r.v = mine.velocity(t);
    r.a = mine.acceleration(t);
    r.terminal_goal = detour ? monitor[i].planningGoal(goal[i]) : goal[i];
    OtherTrajectory other;
    other.id = k;
    other.trajectory = flown[k].plans.back();
    other.half_extent = o.half_extent;
    r.others = {other};
    r.search_budget_s = 0.5;
    r.optimizer_budget_s = 0.5;
    const PlanResult res = planner.plan(r);
    if (res.status != PlanStatus::kSuccess) continue;  // keeps flying its last plan
    flown[i].plans.push_back(res.trajectory);
    monitor[i].committed(t, r.p, res.trajectory.position(res.trajectory.endTime()), goal[i]);
  }
  // Dense check of what was flown: boxes never overlap.
  *min_ratio = 1e9;
  for (double s = 0.0; s <= t + 5.0; s += 1e-3) {
    const Vec3 d = (flown[0].position(s) - flown[1].position(s)).cwiseAbs();
    *min_ratio = std::min(*min_ratio, (d.array() / (2.0 * o.half_extent.array())).maxCoeff());
  }
  int reached = 0;
  for (int i = 0; i < 2; ++i) reached += (flown[i].position(t + 5.0) - goal[i]).norm() < 0.05;
  return reached;
}

TEST(Standoff, FaceToFaceAgentsPassEachOtherWithTheDetour) {
  double ratio = 0.0;
  // Without the detour at least one of the two stays stuck (both did while GLPK solved the
  // optimizer's plane LPs: its failures on some of them ended the optimizer's rounds early).
  EXPECT_LT(faceToFace(false, &ratio), 2) << "the case no longer shows the standoff";
  EXPECT_GE(ratio, 1.0);
  EXPECT_EQ(faceToFace(true, &ratio), 2);
  EXPECT_GE(ratio, 1.0);
}

}  // namespace
}  // namespace mader
