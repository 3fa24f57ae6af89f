// The planner end to end, on seeded random problems from the benchmark's generator (static
// boxes, dynamic trefoil obstacles, other agents): whenever it reports success, an
// independent dense check (1 ms sampling of the true motion, box overlap, no MINVO machinery)
// finds no overlap, the limits hold on dense samples, the start state is matched exactly and
// the plan ends at rest. Budgets are generous so the outcome does not depend on machine load.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "mader/planner.hpp"
#include "plan_util.hpp"
#include "problems.hpp"
#include "test_util.hpp"

namespace mader::test {
namespace {

PlanRequest simpleRequest() { return restRequest(10.0, Vec3(0, 0, 1), Vec3(6, 1, 1), 0.5); }

class PlannerSuites : public ::testing::TestWithParam<std::tuple<bench::Suite, Basis>> {};

TEST_P(PlannerSuites, SuccessfulPlansPassTheIndependentCheck) {
  const auto [suite, basis] = GetParam();
  PlannerOptions o;
  o.basis = basis;
  Planner planner(o);
  const int count = testCount(12);
  int successes = 0;
  for (int i = 0; i < count; ++i) {
    bench::Problem pb = bench::makeProblem(suite, testSeed(), i, o);
    pb.request.search_budget_s = 1.0;
    pb.request.optimizer_budget_s = 1.0;
    const PlanResult r = planner.plan(pb.request);
    ASSERT_NE(r.status, PlanStatus::kInvalidRequest) << r.message;
    if (r.status != PlanStatus::kSuccess) continue;
    ++successes;
    const bench::CheckResult c = bench::checkPlan(pb, r, o);
    EXPECT_TRUE(c.ok) << bench::toString(suite) << " problem " << i << ": " << c.why;
    EXPECT_GE(c.safety_ratio, 1.0);
    // The plan stays inside the sphere S (with the accepted 1% slack on r^2).
    for (double t = r.trajectory.startTime(); t <= r.trajectory.endTime(); t += 1e-3) {
      EXPECT_LE((r.trajectory.position(t) - pb.request.p).norm(), o.radius * 1.006);
    }
  }
  // With budgets of a second, the generator's problems are all solvable in practice.
  EXPECT_GE(successes, count * 8 / 10) << bench::toString(suite) << " " << toString(basis);
}

INSTANTIATE_TEST_SUITE_P(
    AllSuites, PlannerSuites,
    ::testing::Combine(::testing::Values(bench::Suite::kEmpty, bench::Suite::kStatic,
                                         bench::Suite::kDynamic, bench::Suite::kAgents,
                                         bench::Suite::kMixed),
                       ::testing::Values(Basis::kMinvo, Basis::kBernstein)));

TEST(Planner, EveryOptimizerGivesCheckedPlans) {
  for (OptimizerKind k : allOptimizers()) {
    PlannerOptions o;
    o.optimizer.kind = k;
    Planner planner(o);
    for (int i = 0; i < 4; ++i) {
      bench::Problem pb = bench::makeProblem(bench::Suite::kMixed, testSeed(), i, o);
      pb.request.search_budget_s = 1.0;
      pb.request.optimizer_budget_s = 1.0;
      const PlanResult r = planner.plan(pb.request);
      if (r.status != PlanStatus::kSuccess) continue;
      const bench::CheckResult c = bench::checkPlan(pb, r, o);
      EXPECT_TRUE(c.ok) << toString(k) << " " << i << ": " << c.why;
    }
  }
}

// With the default (time-optimal) allocation a 4-interval cubic cannot reach g in time; with
// twice that time it can, and then the final point must land on g.
PlannerOptions roomyOptions() {
  PlannerOptions o;
  o.alloc_factor = 2.0;
  return o;
}

TEST(Planner, OpenSpacePlanHeadsToTheGoalAndWireFormMatches) {
  Planner planner{roomyOptions()};
  const PlanRequest req = simpleRequest();
  const PlanResult r = planner.plan(req);
  ASSERT_EQ(r.status, PlanStatus::kSuccess) << r.message;
  // The local goal is the terminal goal projected onto S (radius 4).
  EXPECT_NEAR((r.local_goal - req.p).norm(), 4.0, 1e-9);
  EXPECT_FALSE(r.goal_is_terminal);
  // The final point is close to g (omega = 1000) and the plan ends at rest.
  EXPECT_LT((r.trajectory.position(r.trajectory.endTime()) - r.local_goal).norm(), 0.2);
  // What goes on the wire reproduces the spline in every interval (first two included).
  for (double t = r.spline.startTime(); t <= r.spline.endTime(); t += 1e-3) {
    EXPECT_LT((r.trajectory.position(t) - r.spline.evalDeBoor(t, 0)).norm(), 1e-9);
    EXPECT_LT((r.trajectory.velocity(t) - r.spline.evalDeBoor(t, 1)).norm(), 1e-8);
  }
}

TEST(Planner, GoalInsideTheSphereIsUsedAsIs) {
  Planner planner{roomyOptions()};
  PlanRequest req = simpleRequest();
  req.terminal_goal = req.p + Vec3(1.5, -1.0, 0.2);
  const PlanResult r = planner.plan(req);
  ASSERT_EQ(r.status, PlanStatus::kSuccess) << r.message;
  EXPECT_TRUE(r.goal_is_terminal);
  EXPECT_LT((r.trajectory.position(r.trajectory.endTime()) - req.terminal_goal).norm(), 0.05);
}

TEST(Planner, BadRequestsReturnAnErrorWithAMessage) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  struct Case {
    const char* name;
    std::function<void(PlannerOptions*, PlanRequest*)> edit;
  };
  const std::vector<Case> cases = {
      {"nan start", [&](PlannerOptions*, PlanRequest* r) { r->p.x() = nan; }},
      {"inf goal", [&](PlannerOptions*, PlanRequest* r) { r->terminal_goal.y() = inf; }},
      {"nan velocity", [&](PlannerOptions*, PlanRequest* r) { r->v.z() = nan; }},
      {"nan time", [&](PlannerOptions*, PlanRequest* r) { r->t_in = nan; }},
      {"zero budget", [&](PlannerOptions*, PlanRequest* r) { r->search_budget_s = 0.0; }},
      {"negative budget", [&](PlannerOptions*, PlanRequest* r) { r->optimizer_budget_s = -1; }},
      {"nan budget", [&](PlannerOptions*, PlanRequest* r) { r->optimizer_budget_s = nan; }},
      {"zero intervals", [&](PlannerOptions* o, PlanRequest*) { o->num_pol = 0; }},
      {"two intervals", [&](PlannerOptions* o, PlanRequest*) { o->num_pol = 2; }},
      {"absurd intervals", [&](PlannerOptions* o, PlanRequest*) { o->num_pol = 1000000; }},
      {"inverted v limit", [&](PlannerOptions* o, PlanRequest*) { o->v_max.x() = -1.0; }},
      {"zero a limit", [&](PlannerOptions* o, PlanRequest*) { o->a_max.z() = 0.0; }},
      {"nan radius", [&](PlannerOptions* o, PlanRequest*) { o->radius = nan; }},
      {"negative half extent", [&](PlannerOptions* o, PlanRequest*) { o->half_extent.y() = -0.1; }},
      {"zero gamma", [&](PlannerOptions* o, PlanRequest*) { o->gamma = 0.0; }},
      {"start above v_max", [&](PlannerOptions*, PlanRequest* r) { r->v.x() = 100.0; }},
      {"other with nan coeff",
       [&](PlannerOptions*, PlanRequest* r) {
         OtherTrajectory ot;
         ot.trajectory.times = {0.0, 1.0};
         ot.trajectory.coeffs = {Mat34::Zero()};
         ot.trajectory.coeffs[0](1, 2) = nan;
         r->others.push_back(ot);
       }},
      {"other with non-increasing times",
       [&](PlannerOptions*, PlanRequest* r) {
         OtherTrajectory ot;
         ot.trajectory.times = {0.0, 1.0, 1.0};
         ot.trajectory.coeffs = {Mat34::Zero(), Mat34::Zero()};
         r->others.push_back(ot);
       }},
      {"other with size mismatch",
       [&](PlannerOptions*, PlanRequest* r) {
         OtherTrajectory ot;
         ot.trajectory.times = {0.0, 1.0, 2.0};
         ot.trajectory.coeffs = {Mat34::Zero()};
         r->others.push_back(ot);
       }},
      {"other with nan half extent",
       [&](PlannerOptions*, PlanRequest* r) {
         OtherTrajectory ot;
         ot.trajectory.times = {0.0, 1.0};
         ot.trajectory.coeffs = {Mat34::Zero()};
         ot.half_extent.x() = nan;
         r->others.push_back(ot);
       }},
      {"nan workspace", [&](PlannerOptions*, PlanRequest* r) { r->workspace.min.z() = nan; }},
      {"inverted workspace",
       [&](PlannerOptions*, PlanRequest* r) {
         r->workspace.min.z() = 2.0;
         r->workspace.max.z() = 1.0;
       }},
      {"workspace narrower than the box",
       [&](PlannerOptions*, PlanRequest* r) {
         r->workspace.min.z() = 0.9;
         r->workspace.max.z() = 1.1;  // the box is 0.3 m high
       }},
      {"start far below the floor", [&](PlannerOptions*, PlanRequest* r) { r->workspace.min.z() = 1.5; }},
      {"bad workspace margin", [&](PlannerOptions* o, PlanRequest*) { o->workspace_margin = -1; }},
      {"static box with nan",
       [&](PlannerOptions*, PlanRequest* r) {
         Box b;
         b.center.x() = nan;
         r->static_boxes.push_back(b);
       }},
  };
  for (const Case& c : cases) {
    PlannerOptions o;
    PlanRequest r = simpleRequest();
    c.edit(&o, &r);
    Planner planner(o);
    const PlanResult res = planner.plan(r);
    EXPECT_EQ(res.status, PlanStatus::kInvalidRequest) << c.name;
    EXPECT_FALSE(res.message.empty()) << c.name;
  }
}

// The box of half-extent h around every densely sampled point of the plan lies inside the
// workspace (verify::checkWorkspace, no MINVO machinery), and the rest of the independent check
// (start state, limits, rest) passes.
void expectInside(const PlanRequest& r, const PlanResult& res, const PlannerOptions& o,
                  const std::string& what) {
  bench::Problem pb;
  pb.request = r;
  const bench::CheckResult c = bench::checkPlan(pb, res, o);
  EXPECT_TRUE(c.ok) << what << ": " << c.why;
  const verify::WorkspaceReport ws =
      verify::checkWorkspace(verify::trajectoryBox(res.trajectory, o.half_extent), r.workspace,
                             res.trajectory.startTime(), res.trajectory.endTime());
  ASSERT_TRUE(ws.error.empty()) << ws.error;
  EXPECT_TRUE(ws.inside) << what << ": " << ws.max_depth << " m past face " << ws.face;
}

// A goal below the floor: the plan goes down to the floor and no further, for every basis;
// the rest point is on the floor (within the margin).
TEST(Planner, GoalBelowTheFloorStopsAtTheFloor) {
  for (Basis basis : {Basis::kMinvo, Basis::kBernstein, Basis::kBSpline}) {
    PlannerOptions o = roomyOptions();
    o.basis = basis;
    Planner planner(o);
    PlanRequest r = simpleRequest();
    r.workspace.min.z() = 0.0;
    r.terminal_goal = Vec3(1.0, 0.5, -2.0);
    const PlanResult res = planner.plan(r);
    ASSERT_EQ(res.status, PlanStatus::kSuccess) << toString(basis) << ": " << res.message;
    expectInside(r, res, o, toString(basis));
    const double z_end = res.trajectory.position(res.trajectory.endTime()).z();
    EXPECT_GE(z_end, o.half_extent.z() + o.workspace_margin - 1e-9);
    EXPECT_LT(z_end, o.half_extent.z() + 0.1) << "the plan should go down to the floor";
    // Without the workspace the same plan goes below the floor: the case tests something.
    PlanRequest free = r;
    free.workspace = Workspace::unbounded();
    const PlanResult res_free = planner.plan(free);
    ASSERT_EQ(res_free.status, PlanStatus::kSuccess) << res_free.message;
    EXPECT_LT(res_free.trajectory.position(res_free.trajectory.endTime()).z(), 0.0);
  }
}

// The straight line from start to goal passes through the floor (both ends above it, a pit of
// ceiling in the way): with a ceiling, walls and the floor, every plan along the way stays in.
TEST(Planner, LineThroughTheFloorIsPlannedAround) {
  PlannerOptions o;
  Planner planner(o);
  PlanRequest r = simpleRequest();
  r.p = Vec3(0, 0, 0.4);
  r.v = Vec3(1.0, 0.0, -0.5);  // heading for the floor
  r.terminal_goal = Vec3(3, 0, 0.3);
  r.workspace.min = Vec3(-10, -1, 0);
  r.workspace.max = Vec3(10, 1, 1.5);
  const PlanResult res = planner.plan(r);
  ASSERT_EQ(res.status, PlanStatus::kSuccess) << res.message;
  expectInside(r, res, o, "heading for the floor");
}

// A start slightly outside (within workspace_start_tolerance) is planned from, and the plan
// ends back inside; the last control points, the rest point, are inside the box.
TEST(Planner, StartSlightlyOutsidePlansBackIn) {
  PlannerOptions o = roomyOptions();
  Planner planner(o);
  PlanRequest r = simpleRequest();
  r.p = Vec3(0, 0, 0.1);  // the box reaches 5 cm below the floor
  r.workspace.min.z() = 0.0;
  r.terminal_goal = Vec3(2, 0, 0.1);
  const PlanResult res = planner.plan(r);
  ASSERT_EQ(res.status, PlanStatus::kSuccess)
      << res.message << " search complete " << res.search.complete << " found " << res.search.found_any
      << " rejected " << res.search.rejections[Rejection::kWorkspace] << " nodes " << res.search.nodes_expanded;
  const std::vector<Vec3>& q = res.spline.controlPoints();
  const Workspace inner = r.workspace.shrunk(o.half_extent);
  for (size_t i = q.size() - 3; i < q.size(); ++i) {
    EXPECT_TRUE(inner.containsBox(q[i], Vec3::Zero())) << "control point " << i << " " << q[i].z();
  }
  // Never much deeper than where it started (the MINVO points of the start state reach a
  // little beyond it).
  for (double t = res.trajectory.startTime(); t <= res.trajectory.endTime(); t += 1e-3) {
    EXPECT_GE(res.trajectory.position(t).z(), r.p.z() - 0.02);
  }
  // Beyond the tolerance the request is invalid, with a message that says so.
  r.p.z() = -0.1;
  const PlanResult bad = planner.plan(r);
  EXPECT_EQ(bad.status, PlanStatus::kInvalidRequest);
  EXPECT_NE(bad.message.find("outside the workspace"), std::string::npos) << bad.message;
}

TEST(Planner, BlockedStartReportsAFailureNotACrash) {
  // The own box starts inside a static box: nothing is separable from the start.
  PlanRequest r = simpleRequest();
  Box b;
  b.center = r.p;
  b.half_extent = Vec3(1, 1, 1);
  r.static_boxes.push_back(b);
  Planner planner{PlannerOptions()};
  const PlanResult res = planner.plan(r);
  EXPECT_NE(res.status, PlanStatus::kSuccess);
  EXPECT_NE(res.status, PlanStatus::kInvalidRequest);
  EXPECT_FALSE(res.message.empty());
}

// An agent at rest 5 cm in front of another one at rest, whose goal lies behind it: staying
// put is the first complete path of the search (it costs nothing and ends as close to g as any
// path that has barely started to go around). The search goes on for one that makes progress,
// and the plan goes past the other agent (checked by dense sampling against its box).
TEST(Planner, SearchGoesOnPastAPathThatStaysPut) {
  for (double min_progress : {0.0, 0.25}) {
    PlannerOptions o;
    o.v_max = Vec3(1.7, 1.7, 1.7);
    o.a_max = Vec3(6.2, 6.2, 6.2);
    o.terminal_hold_s = 1.5;
    o.search.min_progress = min_progress;
    Planner planner(o);
    bench::Problem pb;
    PlanRequest& r = pb.request;
    r.t_in = 10.0;
    r.p = Vec3(0, 0, 1);
    r.terminal_goal = Vec3(-10, 0, 1);
    r.search_budget_s = 0.5;
    r.optimizer_budget_s = 0.5;
    OtherTrajectory other;
    other.id = 1;
    other.half_extent = o.half_extent;
    other.trajectory.times = {5.0, 9.0};
    Mat34 c = Mat34::Zero();
    c.col(3) = Vec3(-0.35, 0.01, 1.0);  // boxes 5 cm apart along x
    other.trajectory.coeffs = {c};
    r.others = {other};
    pb.truth = {verify::trajectoryBox(other.trajectory, other.half_extent)};
    const PlanResult res = planner.plan(r);
    ASSERT_EQ(res.status, PlanStatus::kSuccess) << res.message;
    const bench::CheckResult check = bench::checkPlan(pb, res, o);
    EXPECT_TRUE(check.ok) << check.why;
    const double progress = (r.p - r.terminal_goal).norm() -
                            (res.trajectory.position(res.trajectory.endTime()) - r.terminal_goal).norm();
    if (min_progress == 0.0) {
      EXPECT_LT(progress, 0.3) << "the case no longer shows the stay-put path";
    } else {
      EXPECT_GT(progress, 1.0);
    }
  }
}

}  // namespace
}  // namespace mader::test
