// The monitor's flown paths and metrics: switching semantics of committed trajectories (stamp
// order, ties, out-of-order arrival, duplicates, invalid messages), and metrics with known
// answers (safety ratio of crossing paths, overlap intervals, stops, arc length, arrival,
// time efficiency), pruning against the independent dense checker, and computation statistics.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "mader/kinematics.hpp"
#include "mader/statistics.hpp"
#include "mader_monitor/flown.hpp"
#include "mader_monitor/metrics.hpp"
#include "mader_obstacles/verify.hpp"
#include "test_util.hpp"

namespace mader::monitor {
namespace {

using test::line;
using test::makeRng;
using test::randomHermite;
using test::testCount;
using test::uniform;

constexpr double kNaNd = std::numeric_limits<double>::quiet_NaN();

// Rest to rest along a straight line: p = p0 + (p1 - p0)(3 u^2 - 2 u^3) on [ta, tb].
PiecewisePolynomial restToRest(double ta, double tb, const Vec3& p0, const Vec3& p1) {
  PiecewisePolynomial pp;
  pp.times = {ta, tb};
  Mat34 c = Mat34::Zero();
  c.col(0) = -2.0 * (p1 - p0);
  c.col(1) = 3.0 * (p1 - p0);
  c.col(3) = p0;
  pp.coeffs = {c};
  return pp;
}

// A constant-acceleration segment on [ta, tb] from (p, v) with acceleration a (a cubic with
// zero leading coefficient).
Mat34 parabola(double h, const Vec3& p, const Vec3& v, const Vec3& a) {
  Mat34 c = Mat34::Zero();
  c.col(1) = 0.5 * a * h * h;
  c.col(2) = v * h;
  c.col(3) = p;
  return c;
}

CommittedTrajectory msg(std::int64_t seq, double stamp, PiecewisePolynomial traj) {
  return CommittedTrajectory{seq, stamp, std::move(traj)};
}

FlownPath pathOf(const Vec3& start, std::vector<CommittedTrajectory> ms) {
  FlownPath p(start);
  std::vector<std::string> errors;
  EXPECT_EQ(p.addAll(std::move(ms), &errors), 0);
  for (const std::string& e : errors) EXPECT_EQ(e, "");
  return p;
}

scenario::AgentSpec spec(int id, const Vec3& start, const Vec3& goal,
                         const Vec3& half = Vec3::Constant(0.25)) {
  scenario::AgentSpec a;
  a.id = id;
  a.start = start;
  a.goal = goal;
  a.half_extent = half;
  return a;
}

void expectVecEq(const Vec3& a, const Vec3& b) {
  EXPECT_EQ(a.x(), b.x());
  EXPECT_EQ(a.y(), b.y());
  EXPECT_EQ(a.z(), b.z());
}

// ------------------------------------------------------------------ FlownPath semantics

// A trefoil obstacle of half-extent 0.4 m with random scale, speed, phase and offset (2 m).
scenario::ObstacleSpec randomTrefoil(std::mt19937& rng, int id) {
  scenario::ObstacleSpec o;
  o.id = id;
  sim::Trefoil tf;
  tf.scale = uniform(rng, 0.5, 1.5);
  tf.slower = uniform(rng, 0.5, 2.0);
  tf.phi = uniform(rng, 0.0, 6.0);
  tf.offset = test::randomVec3(rng, -2.0, 2.0);
  o.model = sim::Model{tf, Vec3::Constant(0.4)};
  return o;
}

TEST(FlownPath, SitsAtItsStartBeforeTheFirstMessage) {
  const Vec3 start(1, 2, 3);
  FlownPath empty(start);
  expectVecEq(empty.position(-1e9), start);
  expectVecEq(empty.position(1e9), start);
  EXPECT_EQ(empty.velocity(5.0), Vec3::Zero());
  EXPECT_EQ(empty.activeAt(0.0), nullptr);

  const PiecewisePolynomial tr = line(1.0, 3.0, Vec3(5, 5, 5), Vec3(1, 0, 0));
  const FlownPath p = pathOf(start, {msg(0, 2.0, tr)});
  expectVecEq(p.position(1.999), start);  // published at 2.0: nothing flown before
  EXPECT_EQ(p.velocity(1.999), Vec3::Zero());
  expectVecEq(p.position(2.0), tr.position(2.0));
  expectVecEq(p.velocity(2.5), tr.velocity(2.5));
  expectVecEq(p.position(7.0), tr.position(3.0));  // holds its last point
  EXPECT_EQ(p.velocity(7.0), Vec3::Zero());
  ASSERT_NE(p.activeAt(2.0), nullptr);
  EXPECT_EQ(p.activeAt(2.0)->seq, 0);
}

TEST(FlownPath, HoldsTheFirstPointWhenPublishedBeforeItsFirstBreakpoint) {
  const PiecewisePolynomial tr = line(4.0, 5.0, Vec3(1, 0, 0), Vec3(1, 0, 0));
  const FlownPath p = pathOf(Vec3::Zero(), {msg(0, 3.0, tr)});
  expectVecEq(p.position(2.9), Vec3::Zero());
  expectVecEq(p.position(3.5), Vec3(1, 0, 0));
  EXPECT_EQ(p.velocity(3.5), Vec3::Zero());
  expectVecEq(p.position(4.5), tr.position(4.5));
}

TEST(FlownPath, LatestStampWinsEvenWhenItsSequenceNumberIsLower) {
  // seq 2 was published at 1.0 and seq 1 at 2.0 (a sender whose clock or order is odd): by
  // stamp, seq 2 is flown on [1, 2) and seq 1 from 2 on.
  const PiecewisePolynomial a = line(0.0, 10.0, Vec3(0, 0, 0), Vec3(1, 0, 0));
  const PiecewisePolynomial b = line(0.0, 10.0, Vec3(0, 5, 0), Vec3(0, 1, 0));
  const FlownPath p = pathOf(Vec3(9, 9, 9), {msg(1, 2.0, a), msg(2, 1.0, b)});
  expectVecEq(p.position(0.5), Vec3(9, 9, 9));
  expectVecEq(p.position(1.5), b.position(1.5));
  expectVecEq(p.position(2.0), a.position(2.0));
  expectVecEq(p.position(8.0), a.position(8.0));
  EXPECT_EQ(p.activeAt(1.5)->seq, 2);
  EXPECT_EQ(p.activeAt(2.5)->seq, 1);
}

TEST(FlownPath, OrderOfArrivalDoesNotMatter) {
  auto rng = makeRng(11);
  const int cases = testCount(20);
  for (int c = 0; c < cases; ++c) {
    std::vector<CommittedTrajectory> ms;
    for (int k = 0; k < 8; ++k) {
      const double stamp = std::floor(uniform(rng, 0.0, 6.0) * 4.0) / 4.0;  // ties happen
      ms.push_back(msg(k, stamp, randomHermite(rng, 3, stamp - uniform(rng, 0.0, 0.5))));
    }
    const FlownPath ordered = pathOf(Vec3(1, 1, 1), ms);
    std::vector<CommittedTrajectory> shuffled = ms;
    std::shuffle(shuffled.begin(), shuffled.end(), rng);
    FlownPath incremental(Vec3(1, 1, 1));
    for (const CommittedTrajectory& m : shuffled) ASSERT_EQ(incremental.add(m), "");
    ASSERT_EQ(ordered.pieces().size(), incremental.pieces().size());
    for (double t = -1.0; t < 10.0; t += 1e-3) {
      expectVecEq(ordered.position(t), incremental.position(t));
      expectVecEq(ordered.velocity(t), incremental.velocity(t));
      // The definition: the latest stamp <= t, ties to the higher seq.
      const CommittedTrajectory* best = nullptr;
      for (const CommittedTrajectory& m : ms) {
        if (m.stamp <= t && (best == nullptr || m.stamp > best->stamp ||
                             (m.stamp == best->stamp && m.seq > best->seq))) {
          best = &m;
        }
      }
      const Vec3 expected = best == nullptr ? Vec3(1, 1, 1) : best->traj.position(t);
      ASSERT_NEAR((ordered.position(t) - expected).norm(), 0.0, 1e-12) << "t = " << t;
    }
  }
}

TEST(FlownPath, TiesGoToTheHigherSequenceNumber) {
  const PiecewisePolynomial a = line(0.0, 10.0, Vec3(0, 0, 0), Vec3(1, 0, 0));
  const PiecewisePolynomial b = line(0.0, 10.0, Vec3(0, 5, 0), Vec3(0, 1, 0));
  for (bool b_first : {false, true}) {
    FlownPath p(Vec3::Zero());
    if (b_first) {
      ASSERT_EQ(p.add(msg(4, 1.0, b)), "");
      ASSERT_EQ(p.add(msg(3, 1.0, a)), "");
    } else {
      ASSERT_EQ(p.add(msg(3, 1.0, a)), "");
      ASSERT_EQ(p.add(msg(4, 1.0, b)), "");
    }
    expectVecEq(p.position(1.0), b.position(1.0));
    expectVecEq(p.position(5.0), b.position(5.0));
    EXPECT_EQ(p.activeAt(5.0)->seq, 4);
  }
}

TEST(FlownPath, DuplicatesAreIgnoredAndConflictsRejected) {
  const PiecewisePolynomial a = line(0.0, 10.0, Vec3(0, 0, 0), Vec3(1, 0, 0));
  PiecewisePolynomial b = a;
  b.coeffs[0](1, 3) = 0.5;
  FlownPath p(Vec3::Zero());
  ASSERT_EQ(p.add(msg(1, 1.0, a)), "");
  EXPECT_EQ(p.add(msg(1, 1.0, a)), "");
  EXPECT_EQ(p.duplicates(), 1);
  EXPECT_NE(p.add(msg(1, 1.0, b)), "");
  EXPECT_EQ(p.messages().size(), 1u);
  expectVecEq(p.position(3.0), a.position(3.0));
}

TEST(FlownPath, InvalidMessagesAreRejected) {
  FlownPath p(Vec3::Zero());
  PiecewisePolynomial bad_times = line(0.0, 1.0, Vec3::Zero(), Vec3::Ones());
  bad_times.times = {1.0, 1.0};
  PiecewisePolynomial nan_coeff = line(0.0, 1.0, Vec3::Zero(), Vec3::Ones());
  nan_coeff.coeffs[0](2, 1) = kNaNd;
  PiecewisePolynomial wrong_count = line(0.0, 1.0, Vec3::Zero(), Vec3::Ones());
  wrong_count.times.push_back(2.0);
  EXPECT_NE(p.add(msg(0, 0.0, bad_times)), "");
  EXPECT_NE(p.add(msg(1, 0.0, nan_coeff)), "");
  EXPECT_NE(p.add(msg(2, 0.0, wrong_count)), "");
  EXPECT_NE(p.add(msg(3, kNaNd, line(0.0, 1.0, Vec3::Zero(), Vec3::Ones()))), "");
  EXPECT_NE(p.add(msg(4, 0.0, PiecewisePolynomial{})), "");
  EXPECT_TRUE(p.messages().empty());
  std::vector<std::string> errors;
  EXPECT_EQ(
      p.addAll({msg(5, 0.0, line(0.0, 1.0, Vec3::Zero(), Vec3::Ones())), msg(6, 0.5, nan_coeff)},
               &errors),
      1);
  ASSERT_EQ(errors.size(), 2u);
  EXPECT_EQ(errors[0], "");
  EXPECT_NE(errors[1], "");
  EXPECT_EQ(p.messages().size(), 1u);
}

TEST(FlownPath, BreakpointsHoldEverySwitchAndPolynomialBreakpoint) {
  PiecewisePolynomial a;
  a.times = {0.0, 1.0, 2.0, 3.0};
  a.coeffs.assign(3, Mat34::Zero());
  const PiecewisePolynomial b = line(1.5, 2.2, Vec3::Zero(), Vec3::Ones());
  const FlownPath p = pathOf(Vec3::Zero(), {msg(0, 0.5, a), msg(1, 1.7, b)});
  // 0.5 switch to a, 1.0 breakpoint of a, 1.7 switch to b, 2.2 end of b (hold).
  const std::vector<double> bp = p.breakpoints(0.0, 4.0);
  EXPECT_EQ(bp, (std::vector<double>{0.0, 0.5, 1.0, 1.7, 2.2, 4.0}));
  EXPECT_EQ(p.breakpoints(0.7, 1.9), (std::vector<double>{0.7, 1.0, 1.7, 1.9}));
  EXPECT_EQ(p.breakpoints(1.0, 1.0), (std::vector<double>{1.0}));
  EXPECT_TRUE(p.breakpoints(2.0, 1.0).empty());
}

TEST(FlownPath, BoundingBoxContainsDenseSamplesAndIsTight) {
  auto rng = makeRng(12);
  const int cases = testCount(20);
  for (int c = 0; c < cases; ++c) {
    const FlownPath p = pathOf(Vec3::Zero(), {msg(0, 0.0, randomHermite(rng, 4, 0.0)),
                                              msg(1, 1.3, randomHermite(rng, 4, 1.0))});
    const double t0 = uniform(rng, -0.5, 2.0), t1 = t0 + uniform(rng, 0.0, 3.0);
    Vec3 lo, hi;
    p.boundingBox(t0, t1, &lo, &hi);
    Vec3 slo = Vec3::Constant(1e300), shi = Vec3::Constant(-1e300);
    const int n = 200000;
    for (int j = 0; j <= n; ++j) {
      const Vec3 x = p.position(t0 + (t1 - t0) * j / n);
      slo = slo.cwiseMin(x);
      shi = shi.cwiseMax(x);
    }
    EXPECT_LE((lo - slo).maxCoeff(), 1e-12);
    EXPECT_GE((hi - shi).minCoeff(), -1e-12);
    // Tight up to the sampling (the left limit at a switch is in the box; it is approached).
    EXPECT_LE((slo - lo).maxCoeff(), 1e-3);
    EXPECT_LE((hi - shi).maxCoeff(), 1e-3);
  }
}

// ------------------------------------------------------------------ safety

TEST(Metrics, CrossingPathsHaveTheExactSafetyRatio) {
  // A: (t - 5, 0, 0), B: (0, t - 7, 0.1), both half 0.25 (sums 0.5): the ratio is
  // max(|t - 5|, |t - 7|, 0.1) / 0.5, smallest at t = 6: 2, with no overlap.
  scenario::Scenario s;
  s.agents = {spec(0, Vec3(-5, 0, 0), Vec3(5, 0, 0)), spec(1, Vec3(0, -7, 0.1), Vec3(0, 3, 0.1))};
  const std::vector<FlownPath> flown = {
      pathOf(Vec3(-5, 0, 0), {msg(0, 0.0, line(0.0, 10.0, Vec3(-5, 0, 0), Vec3(1, 0, 0)))}),
      pathOf(Vec3(0, -7, 0.1), {msg(0, 0.0, line(0.0, 10.0, Vec3(0, -7, 0.1), Vec3(0, 1, 0)))})};
  const Report r = computeMetrics(s, flown, 0.0, 10.0);
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_EQ(r.num_samples, 10001);
  EXPECT_EQ(r.collision_events, 0);
  EXPECT_NEAR(r.safety.ratio, 2.0, 1e-12);
  EXPECT_NEAR(r.safety.time, 6.0, 1e-12);
  EXPECT_EQ(r.safety.a.id, 0);
  EXPECT_EQ(r.safety.b.id, 1);
  EXPECT_EQ(r.safety.b.kind, ObjectKind::kAgent);
  EXPECT_NEAR(r.safety_agent_agent.ratio, 2.0, 1e-12);
  EXPECT_TRUE(std::isinf(r.safety_agent_obstacle.ratio));
  EXPECT_NEAR(r.agents[0].safety.ratio, 2.0, 1e-12);
  EXPECT_NEAR(r.agents[1].safety.ratio, 2.0, 1e-12);
  EXPECT_EQ(r.swarm.collision_free_percent, 100.0);
  // Far-apart pairs are not sampled everywhere.
  EXPECT_LT(r.pair_samples_checked, r.num_samples);
}

TEST(Metrics, OverlapWithAStaticBoxIsOneEventWithItsInterval) {
  // Agent 0 at x = t - 5 (half 0.2) passes a static box at (1.0003, 0.1, -0.1) (half 0.3):
  // |dx| < 0.5 for t in (5.5003, 6.5003); deepest ratio max(0, 0.1, 0.1) / 0.5 = 0.2.
  // Agent 1 stays far away; a trefoil obstacle circles far away too.
  scenario::Scenario s;
  s.agents = {spec(0, Vec3(-5, 0, 0), Vec3(5, 0, 0), Vec3::Constant(0.2)),
              spec(1, Vec3(0, 20, 0), Vec3(0, 20, 0), Vec3::Constant(0.2))};
  scenario::ObstacleSpec box;
  box.id = 7;
  box.model = sim::Model{sim::Static{Vec3(1.0003, 0.1, -0.1)}, Vec3::Constant(0.3)};
  s.static_obstacles = {box};
  scenario::ObstacleSpec knot;
  knot.id = 3;
  sim::Trefoil tf;
  tf.offset = Vec3(0, -30, 0);
  knot.model = sim::Model{tf, Vec3::Constant(0.4)};
  s.dynamic_obstacles = {knot};
  const std::vector<FlownPath> flown = {
      pathOf(Vec3(-5, 0, 0), {msg(0, 0.0, line(0.0, 10.0, Vec3(-5, 0, 0), Vec3(1, 0, 0)))}),
      FlownPath(Vec3(0, 20, 0))};
  const Report r = computeMetrics(s, flown, 0.0, 10.0);
  ASSERT_TRUE(r.ok()) << r.error;
  ASSERT_EQ(r.collision_events, 1);
  EXPECT_EQ(r.agent_obstacle_events, 1);
  EXPECT_EQ(r.agent_agent_events, 0);
  const CollisionEvent& e = r.events.at(0);
  EXPECT_EQ(e.a.id, 0);
  EXPECT_EQ(e.b.kind, ObjectKind::kStaticObstacle);
  EXPECT_EQ(e.b.id, 7);
  EXPECT_NEAR(e.start, 5.5003, 1e-6);
  EXPECT_NEAR(e.end, 6.5003, 1e-6);
  EXPECT_NEAR(e.min_ratio, 0.2, 1e-12);
  EXPECT_NEAR(r.safety.ratio, 0.2, 1e-12);
  EXPECT_EQ(r.safety.b.kind, ObjectKind::kStaticObstacle);
  EXPECT_EQ(r.agents[0].collision_events, 1);
  EXPECT_EQ(r.agents[1].collision_events, 0);
  EXPECT_EQ(r.swarm.collision_free_percent, 50.0);
}

// A path that dips below the floor: agent 0 (half 0.25) goes from z = 1 down to z = 0 and back
// up, rest to rest, so its box is below z = 0 while z < 0.25. One violation, of the floor, with
// the depth of the lowest point; agent 1 stays inside. The reference checker
// (verify::checkWorkspace) sees the same samples outside and the same depth.
TEST(Metrics, APathBelowTheFloorIsAWorkspaceViolation) {
  scenario::Scenario s;
  s.agents = {spec(0, Vec3(0, 0, 1), Vec3(0, 0, 1)), spec(1, Vec3(5, 0, 1), Vec3(5, 0, 1))};
  s.workspace.min.z() = 0.0;
  s.workspace.max.z() = 4.0;
  PiecewisePolynomial down = restToRest(1.0, 3.0, Vec3(0, 0, 1), Vec3(0, 0, 0));
  PiecewisePolynomial up = restToRest(3.0, 5.0, Vec3(0, 0, 0), Vec3(0, 0, 1));
  PiecewisePolynomial both;
  both.times = {1.0, 3.0, 5.0};
  both.coeffs = {down.coeffs[0], up.coeffs[0]};
  const std::vector<FlownPath> flown = {pathOf(Vec3(0, 0, 1), {msg(0, 0.0, both)}),
                                        FlownPath(Vec3(5, 0, 1))};
  const Report r = computeMetrics(s, flown, 0.0, 8.0);
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_EQ(r.collision_events, 0);
  ASSERT_EQ(r.workspace_violations, 1);
  ASSERT_EQ(r.workspace_events.size(), 1u);
  const WorkspaceViolation& e = r.workspace_events[0];
  EXPECT_EQ(e.agent_id, 0);
  EXPECT_STREQ(workspaceFaceName(e.face), "-z");
  EXPECT_NEAR(e.depth, 0.25, 1e-9);
  EXPECT_NEAR(e.depth_time, 3.0, 1e-9);
  // z(t) = 0.25 going down and coming up: 1 - (3u^2 - 2u^3) = 0.25 at u = 0.6736 (and its mirror).
  EXPECT_GT(e.start, 1.0 + 2.0 * 0.67);
  EXPECT_LT(e.start, 1.0 + 2.0 * 0.68);
  EXPECT_NEAR(e.end - 3.0, 3.0 - e.start, 2e-3);
  EXPECT_EQ(r.agents[0].workspace_violations, 1);
  EXPECT_EQ(r.agents[1].workspace_violations, 0);
  EXPECT_NEAR(r.agents[0].min_z, 0.0, 1e-9);
  EXPECT_NEAR(r.agents[1].min_z, 1.0, 1e-12);
  const verify::WorkspaceReport ref = verify::checkWorkspace(
      verify::MovingBox{[&](double t) { return flown[0].position(t); }, s.agents[0].half_extent},
      s.workspace, 0.0, 8.0, r.step);
  ASSERT_TRUE(ref.error.empty()) << ref.error;
  EXPECT_FALSE(ref.inside);
  EXPECT_EQ(ref.face, 4);
  EXPECT_NEAR(ref.max_depth, e.depth, 1e-12);
  EXPECT_NEAR(static_cast<double>(ref.samples_outside), (e.end - e.start) / r.step + 1.0, 1.0);
  // In the JSON report and the table.
  const nlohmann::json j = toJson(r);
  EXPECT_EQ(j["workspace"]["violations"], 1);
  EXPECT_EQ(j["workspace"]["events"][0]["face"], "-z");
  EXPECT_EQ(j["agents"][0]["workspace_violations"], 1);
  EXPECT_NE(toTable(r).find("workspace violations 1"), std::string::npos);
  // An unbounded workspace has no violations.
  s.workspace = Workspace::unbounded();
  EXPECT_EQ(computeMetrics(s, flown, 0.0, 8.0).workspace_violations, 0);
}

TEST(Metrics, HeadOnAgentsAndEventsAtTheWindowEnds) {
  // A: x = t - 5, B: x = 5 - t (both half 0.2): overlap while |2t - 10| < 0.4, t in (4.8, 5.2).
  scenario::Scenario s;
  s.agents = {spec(0, Vec3(-5, 0, 0), Vec3(5, 0, 0), Vec3::Constant(0.2)),
              spec(1, Vec3(5, 0, 0), Vec3(-5, 0, 0), Vec3::Constant(0.2))};
  const std::vector<FlownPath> flown = {
      pathOf(s.agents[0].start, {msg(0, 0.0, line(0.0, 10.0, Vec3(-5, 0, 0), Vec3(1, 0, 0)))}),
      pathOf(s.agents[1].start, {msg(0, 0.0, line(0.0, 10.0, Vec3(5, 0, 0), Vec3(-1, 0, 0)))})};
  Report r = computeMetrics(s, flown, 0.0, 10.0);
  ASSERT_TRUE(r.ok()) << r.error;
  ASSERT_EQ(r.collision_events, 1);
  EXPECT_EQ(r.agent_agent_events, 1);
  EXPECT_NEAR(r.events[0].start, 4.8, 1e-6);
  EXPECT_NEAR(r.events[0].end, 5.2, 1e-6);
  EXPECT_NEAR(r.safety.ratio, 0.0, 1e-12);
  EXPECT_EQ(r.swarm.collision_free_percent, 0.0);
  // A window that starts and ends inside the overlap: the event is clipped to it.
  r = computeMetrics(s, flown, 4.9, 5.1);
  ASSERT_TRUE(r.ok()) << r.error;
  ASSERT_EQ(r.collision_events, 1);
  EXPECT_EQ(r.events[0].start, 4.9);
  EXPECT_EQ(r.events[0].end, 5.1);
}

// The oracle (mader_obstacles/verify.hpp: every sample, nothing pruned) on every pair, one pair
// at a time: the monitor's pruned check must give the same minima (overall, per kind of pair
// and per agent), and one event per overlap run of the oracle, with its start between the run's
// first sample and the one before it and its end between the run's last sample and the one
// after it.
TEST(Metrics, PruningGivesTheSameResultAsTheOracle) {
  auto rng = makeRng(13);
  const int cases = testCount(6);
  const double kInfd = std::numeric_limits<double>::infinity();
  size_t total_runs = 0;
  for (int c = 0; c < cases; ++c) {
    scenario::Scenario s;
    std::vector<FlownPath> flown;
    for (int i = 0; i < 5; ++i) {
      const Vec3 start = test::randomVec3(rng, -3.0, 3.0);
      s.agents.push_back(spec(i, start, start, Vec3::Constant(uniform(rng, 0.2, 0.6))));
      flown.push_back(pathOf(start, {msg(0, uniform(rng, 0.0, 1.0), randomHermite(rng, 4, 0.0)),
                                     msg(1, uniform(rng, 1.5, 3.0), randomHermite(rng, 3, 1.5))}));
    }
    for (int k = 0; k < 4; ++k) s.dynamic_obstacles.push_back(randomTrefoil(rng, k));
    MetricsOptions opt;
    opt.step = 2e-3;
    opt.window = 0.05;
    const double t0 = 0.0, t1 = 5.0;
    const Report r = computeMetrics(s, flown, t0, t1, opt);
    ASSERT_TRUE(r.ok()) << r.error;
    EXPECT_EQ(r.pairs, 5 * 4 / 2 + 5 * 4);

    // The objects in the report's order: agents, then the obstacles.
    const int N = static_cast<int>(s.agents.size());
    std::vector<verify::MovingBox> objects;
    std::vector<ObjectRef> refs;
    for (int i = 0; i < N; ++i) {
      const FlownPath* p = &flown[i];
      objects.push_back({[p](double t) { return p->position(t); }, s.agents[i].half_extent});
      refs.push_back({ObjectKind::kAgent, s.agents[i].id});
    }
    for (const scenario::ObstacleSpec& o : s.dynamic_obstacles) {
      const sim::Model* m = &o.model;
      objects.push_back({[m](double t) { return m->position(t); }, m->half_extent});
      refs.push_back({ObjectKind::kDynamicObstacle, o.id});
    }
    double all = kInfd, aa = kInfd, ao = kInfd;
    std::vector<double> per_agent(N, kInfd);
    struct Run {
      ObjectRef a, b;
      double first, last;
    };
    std::vector<Run> runs;
    for (int a = 0; a < N; ++a) {
      for (size_t b = a + 1; b < objects.size(); ++b) {
        const verify::CollisionReport o =
            verify::checkCollisions(objects[a], {objects[b]}, t0, t1, opt.step);
        ASSERT_TRUE(o.ok()) << o.error;
        ASSERT_EQ(o.num_samples, r.num_samples);
        const bool agent_agent = static_cast<int>(b) < N;
        double& kind_min = agent_agent ? aa : ao;
        all = std::min(all, o.safety_ratio);
        kind_min = std::min(kind_min, o.safety_ratio);
        per_agent[a] = std::min(per_agent[a], o.safety_ratio);
        if (agent_agent) per_agent[b] = std::min(per_agent[b], o.safety_ratio);
        for (const verify::OverlapRun& run : o.overlaps) {
          runs.push_back({refs[a], refs[b], run.first_time, run.last_time});
        }
      }
    }
    // The Euclidean agent-agent ratio, at every grid sample of every pair (no pruning).
    double euclid = kInfd;
    for (long long j = 0; j + 1 < r.num_samples; ++j) {
      const double t = t0 + (t1 - t0) * (static_cast<double>(j) / (r.num_samples - 1));
      for (int a = 0; a < N; ++a) {
        for (int b = a + 1; b < N; ++b) {
          euclid = std::min(euclid, (flown[a].position(t) - flown[b].position(t)).norm() /
                                        (s.agents[a].half_extent.maxCoeff() +
                                         s.agents[b].half_extent.maxCoeff()));
        }
      }
    }
    for (int a = 0; a < N; ++a) {
      for (int b = a + 1; b < N; ++b) {
        euclid = std::min(euclid, (flown[a].position(t1) - flown[b].position(t1)).norm() /
                                      (s.agents[a].half_extent.maxCoeff() +
                                       s.agents[b].half_extent.maxCoeff()));
      }
    }
    EXPECT_NEAR(r.safety_agent_agent_euclidean.ratio, euclid, 1e-12);
    // Cubes: the box ratio <= the Euclidean one <= sqrt(3) times the box ratio.
    EXPECT_LE(r.safety_agent_agent.ratio, r.safety_agent_agent_euclidean.ratio + 1e-12);
    EXPECT_EQ(r.safety.ratio, all);
    EXPECT_EQ(r.safety_agent_agent.ratio, aa);
    EXPECT_EQ(r.safety_agent_obstacle.ratio, ao);
    for (int i = 0; i < N; ++i) EXPECT_EQ(r.agents[i].safety.ratio, per_agent[i]) << "agent " << i;
    ASSERT_EQ(r.collision_events, static_cast<int>(runs.size()));
    total_runs += runs.size();
    for (const Run& run : runs) {
      auto same = [&](const CollisionEvent& e) {
        return e.a.kind == run.a.kind && e.a.id == run.a.id && e.b.kind == run.b.kind &&
               e.b.id == run.b.id && e.start <= run.first && e.start > run.first - 1.001 * r.step &&
               e.end >= run.last && e.end < run.last + 1.001 * r.step;
      };
      EXPECT_EQ(std::count_if(r.events.begin(), r.events.end(), same), 1)
          << toString(run.a.kind) << " " << run.a.id << " x " << toString(run.b.kind) << " "
          << run.b.id << " [" << run.first << ", " << run.last << "]";
    }
  }
  EXPECT_GT(total_runs, 0u) << "the cases no longer hold an overlap";
}

// ------------------------------------------------------------------ per agent

TEST(Metrics, StraightRestToRestDistanceIsItsLength) {
  scenario::Scenario s;
  const Vec3 a(0, 0, 1), b(3, 4, 1);
  s.agents = {spec(0, a, b)};
  // The same curve in two messages, the second one re-expressed over three segments.
  const PiecewisePolynomial whole = restToRest(0.0, 2.0, a, b);
  const PiecewisePolynomial tail = whole.restricted(0.7, 2.0);
  PiecewisePolynomial split;
  split.times = {0.7, 1.1, 1.6, 2.0};
  for (int i = 0; i < 3; ++i) {
    const double u0 = (split.times[i] - 0.7) / 1.3, u1 = (split.times[i + 1] - 0.7) / 1.3;
    split.coeffs.push_back(reparametrizeCubic(tail.coeffs[0], u0, u1));
  }
  for (const std::vector<FlownPath>& flown :
       {std::vector<FlownPath>{pathOf(a, {msg(0, 0.0, whole)})},
        std::vector<FlownPath>{pathOf(a, {msg(0, 0.0, whole), msg(1, 0.9, split)})}}) {
    const Report r = computeMetrics(s, flown, 0.0, 3.0);
    ASSERT_TRUE(r.ok()) << r.error;
    EXPECT_NEAR(r.agents[0].distance, 5.0, 1e-6);
    EXPECT_NEAR(r.swarm.total_distance, 5.0, 1e-6);
    EXPECT_EQ(r.agents[0].stops, 0);
    EXPECT_TRUE(r.agents[0].reached);
    EXPECT_LT(r.agents[0].max_position_jump, 1e-12);
    // Max speed of p0 + D (3u^2 - 2u^3) over h = 2: 1.5 |D_k| / 2 at u = 1/2.
    EXPECT_NEAR(r.agents[0].max_velocity.x(), 0.75 * 3.0, 1e-12);
    EXPECT_NEAR(r.agents[0].max_velocity.y(), 0.75 * 4.0, 1e-12);
    EXPECT_NEAR(r.agents[0].max_acceleration.y(), 6.0 * 4.0 / 4.0, 1e-12);
  }
}

TEST(Metrics, CurvedDistanceMatchesDenseQuadrature) {
  auto rng = makeRng(14);
  const PiecewisePolynomial tr = randomHermite(rng, 5, 0.0);
  scenario::Scenario s;
  s.agents = {spec(0, tr.position(0.0), tr.position(0.0))};
  const std::vector<FlownPath> flown = {pathOf(tr.position(0.0), {msg(0, 0.0, tr)})};
  const Report r = computeMetrics(s, flown, 0.0, tr.endTime());
  ASSERT_TRUE(r.ok()) << r.error;
  // Midpoint rule on the speed, 10^6 steps.
  const int n = 1000000;
  const double h = tr.endTime() / n;
  double d = 0.0;
  for (int j = 0; j < n; ++j) d += tr.velocity((j + 0.5) * h).norm() * h;
  EXPECT_NEAR(r.agents[0].distance, d, 1e-6 * (1.0 + d));
}

TEST(Metrics, ArrivalIsWhenItStaysAtTheGoalAndAtRest) {
  // Rest to rest over [1, 4] along L = 5: speed 6 L u (1 - u) / h drops below 1e-3 for good at
  // u = (1 + sqrt(1 - 4 k)) / 2, k = 1e-3 h / (6 L); it is within the goal radius before that.
  const Vec3 a(0, 0, 1), b(3, 4, 1);
  scenario::Scenario s;
  s.agents = {spec(0, a, b), spec(1, a + Vec3(0, 0, 5), b + Vec3(0, 0, 5))};
  const std::vector<FlownPath> flown = {
      pathOf(a, {msg(0, 0.5, restToRest(1.0, 4.0, a, b))}),
      pathOf(s.agents[1].start,
             {msg(0, 0.5, restToRest(1.0, 4.0, s.agents[1].start, Vec3(1, 1, 6)))})};
  const Report r = computeMetrics(s, flown, 0.0, 10.0);
  ASSERT_TRUE(r.ok()) << r.error;
  const double k = 1e-3 * 3.0 / (6.0 * 5.0);
  const double expected = 1.0 + 3.0 * 0.5 * (1.0 + std::sqrt(1.0 - 4.0 * k));
  EXPECT_TRUE(r.agents[0].reached);
  EXPECT_NEAR(r.agents[0].arrival_time, expected, 1e-9);
  EXPECT_NEAR(r.agents[0].completion_time, expected, 1e-9);
  EXPECT_EQ(r.agents[0].stops, 0);  // the initial rest and the arrival are not stops
  // Agent 1 ended somewhere else: not reached, and so the swarm did not complete.
  EXPECT_FALSE(r.agents[1].reached);
  EXPECT_TRUE(std::isnan(r.agents[1].completion_time));
  EXPECT_EQ(r.agents[1].stops, 1);  // it came to rest away from its goal
  EXPECT_FALSE(r.swarm.all_reached);
  EXPECT_TRUE(std::isnan(r.swarm.completion_time));

  // From a later t_start the completion time counts from there.
  const Report late = computeMetrics(s, {flown[0], flown[0]}, 0.25, 10.0);
  ASSERT_TRUE(late.ok()) << late.error;
  // Agent 1 now flies agent 0's path but its goal is elsewhere.
  EXPECT_NEAR(late.agents[0].completion_time, expected - 0.25, 1e-9);
}

TEST(Metrics, DepartureIsTheEndOfTheRestAtTheStart) {
  // Rest to rest over [1, 4] along L = 5 (as above): the speed exceeds 1e-3 from
  // u = (1 - sqrt(1 - 4 k)) / 2, and drops below it for good at u = (1 + sqrt(1 - 4 k)) / 2.
  const Vec3 a(0, 0, 1), b(3, 4, 1);
  const Vec3 a2 = a + Vec3(0, 0, 5), b2 = b + Vec3(0, 0, 5);
  scenario::Scenario s;
  s.agents = {spec(0, a, b), spec(1, a2, b2), spec(2, Vec3(9, 9, 9), Vec3(9, 9, 9))};
  const std::vector<FlownPath> flown = {pathOf(a, {msg(0, 0.5, restToRest(1.0, 4.0, a, b))}),
                                        pathOf(a2, {msg(0, 0.5, restToRest(2.0, 4.0, a2, b2))}),
                                        FlownPath(Vec3(9, 9, 9))};
  const Report r = computeMetrics(s, flown, 0.5, 10.0);
  ASSERT_TRUE(r.ok()) << r.error;
  const double k = 1e-3 * 3.0 / (6.0 * 5.0);
  const double u0 = 0.5 * (1.0 - std::sqrt(1.0 - 4.0 * k)), u1 = 1.0 - u0;
  EXPECT_NEAR(r.agents[0].departure_time, 1.0 + 3.0 * u0, 1e-9);
  EXPECT_NEAR(r.agents[0].arrival_time, 1.0 + 3.0 * u1, 1e-9);
  // (p(arrival) - p(departure)) / (arrival - departure), with p = a + (b - a)(3 u^2 - 2 u^3).
  auto sigma = [](double u) { return 3.0 * u * u - 2.0 * u * u * u; };
  const Vec3 mean_v = (b - a) * (sigma(u1) - sigma(u0)) / (3.0 * (u1 - u0));
  EXPECT_NEAR((r.agents[0].mean_velocity - mean_v).norm(), 0.0, 1e-9);
  EXPECT_GT(r.agents[0].mean_velocity.x(), 3.0 / 3.0);  // faster than (b - a) / 3 s: rests cut
  // Agent 2 never leaves its start (at its goal): no departure, no mean velocity.
  EXPECT_TRUE(r.agents[2].reached);
  EXPECT_TRUE(std::isnan(r.agents[2].departure_time));
  EXPECT_TRUE(std::isnan(r.agents[2].mean_velocity.x()));
  // The swarm's times count from t_start = 0.5; agent 1 leaves last (its flight is [2, 4]).
  const double k1 = 1e-3 * 2.0 / (6.0 * 5.0);
  const double v0 = 0.5 * (1.0 - std::sqrt(1.0 - 4.0 * k1));
  EXPECT_NEAR(r.swarm.first_departure, 1.0 + 3.0 * u0 - 0.5, 1e-9);
  EXPECT_NEAR(r.swarm.last_departure, 2.0 + 2.0 * v0 - 0.5, 1e-9);
  // Agent 2 arrived at t_start (it was there all along); the first arrival is 0.
  EXPECT_EQ(r.swarm.first_arrival, 0.0);
  // The last arrival is agent 1's (its rest threshold is crossed closer to the end).
  EXPECT_NEAR(r.swarm.completion_time, 2.0 + 2.0 * (1.0 - v0) - 0.5, 1e-9);

  // Moving at t_start: the departure is t_start.
  const Report mid = computeMetrics(s, flown, 2.5, 10.0);
  ASSERT_TRUE(mid.ok()) << mid.error;
  EXPECT_EQ(mid.agents[0].departure_time, 2.5);
  EXPECT_EQ(mid.swarm.first_departure, 0.0);
  const nlohmann::json j = toJson(mid);
  EXPECT_EQ(j["agents"][0]["departure_time"].get<double>(), 2.5);
  EXPECT_TRUE(j["agents"][2]["departure_time"].is_null());
  EXPECT_EQ(j["swarm"]["first_departure"].get<double>(), 0.0);
  EXPECT_TRUE(j["agents"][0]["mean_velocity"][0].is_number());
}

TEST(Metrics, EuclideanRatioOfCrossingCubes) {
  // A: (t - 5, 0, 0), B: (0, t - 5, 0.3), half 0.25 and 0.5 (sizes 0.25 + 0.5): the distance is
  // sqrt(2 (t - 5)^2 + 0.09), smallest at t = 5: 0.3 / 0.75 = 0.4.
  scenario::Scenario s;
  s.agents = {spec(0, Vec3(-5, 0, 0), Vec3(5, 0, 0)),
              spec(1, Vec3(0, -5, 0.3), Vec3(0, 5, 0.3), Vec3::Constant(0.5))};
  const std::vector<FlownPath> flown = {
      pathOf(Vec3(-5, 0, 0), {msg(0, 0.0, line(0.0, 10.0, Vec3(-5, 0, 0), Vec3(1, 0, 0)))}),
      pathOf(Vec3(0, -5, 0.3), {msg(0, 0.0, line(0.0, 10.0, Vec3(0, -5, 0.3), Vec3(0, 1, 0)))})};
  const Report r = computeMetrics(s, flown, 0.0, 10.0);
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_NEAR(r.safety_agent_agent_euclidean.ratio, 0.4, 1e-9);
  EXPECT_NEAR(r.safety_agent_agent_euclidean.time, 5.0, 1e-9);
  EXPECT_EQ(r.collision_events, 1);  // the boxes overlap around t = 5
  const nlohmann::json j = toJson(r);
  EXPECT_NEAR(j["safety"]["agent_agent_euclidean"]["ratio"].get<double>(), 0.4, 1e-9);
}

TEST(Metrics, AnAgentThatStopsMidwayHasOneStop) {
  const Vec3 a(0, 0, 1), m(2, 0, 1), b(4, 0, 1);
  scenario::Scenario s;
  s.agents = {spec(0, a, b)};
  const std::vector<FlownPath> flown = {pathOf(
      a, {msg(0, 0.0, restToRest(0.0, 2.0, a, m)), msg(1, 3.0, restToRest(3.0, 5.0, m, b))})};
  const Report r = computeMetrics(s, flown, 0.0, 8.0);
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_EQ(r.agents[0].stops, 1);
  ASSERT_EQ(r.agents[0].stop_times.size(), 1u);
  EXPECT_NEAR(r.agents[0].stop_times[0], 2.0, 1e-3);
  EXPECT_TRUE(r.agents[0].reached);
  EXPECT_NEAR(r.agents[0].arrival_time, 5.0, 1e-3);
  EXPECT_NEAR(r.agents[0].distance, 4.0, 1e-6);
  EXPECT_EQ(r.swarm.total_stops, 1);
}

TEST(Metrics, ABriefReversalIsAStopEvenBetweenSamples) {
  // x = u - 50 u^2 on [0, 1]: v = 1 - 100 t is below 1e-3 only for 2e-5 s around t = 0.01,
  // between two 1 ms samples. Then it holds at x = -49 (a rest away from the goal: a stop).
  PiecewisePolynomial tr;
  tr.times = {0.0, 1.0};
  Mat34 c = Mat34::Zero();
  c(0, 1) = -50.0;
  c(0, 2) = 1.0;
  tr.coeffs = {c};
  scenario::Scenario s;
  s.agents = {spec(0, Vec3::Zero(), Vec3(-49, 0, 0))};
  const std::vector<FlownPath> flown = {pathOf(Vec3::Zero(), {msg(0, 0.0, tr)})};
  const Report r = computeMetrics(s, flown, 0.0, 2.0);
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_TRUE(r.agents[0].reached);
  EXPECT_EQ(r.agents[0].stops, 1);
  ASSERT_EQ(r.agents[0].stop_times.size(), 1u);
  EXPECT_NEAR(r.agents[0].stop_times[0], 0.01 - 1e-5, 1e-9);
  EXPECT_NEAR(r.agents[0].distance, 0.01 * 0.5 + 49.005, 1e-9);  // 0.005 out, 49.005 back
}

TEST(Metrics, NeverMovingAtTheGoalHasCompletedAtTheStart) {
  scenario::Scenario s;
  s.agents = {spec(0, Vec3(1, 1, 1), Vec3(1, 1, 1))};
  const Report r = computeMetrics(s, {FlownPath(Vec3(1, 1, 1))}, 2.0, 5.0);
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_TRUE(r.agents[0].reached);
  EXPECT_EQ(r.agents[0].completion_time, 0.0);
  EXPECT_EQ(r.agents[0].stops, 0);
  EXPECT_EQ(r.agents[0].distance, 0.0);
  EXPECT_EQ(r.agents[0].lower_bound_time, 0.0);
  EXPECT_TRUE(std::isnan(r.swarm.time_efficiency));
}

// Bang-coast-bang along x from rest to rest: +a for v/a, coast, -a for v/a.
PiecewisePolynomial bangCoastBang(double t0, double x0, double dist, double v, double a) {
  const double ta = v / a, da = 0.5 * v * ta, tc = (dist - 2.0 * da) / v;
  PiecewisePolynomial pp;
  pp.times = {t0, t0 + ta, t0 + ta + tc, t0 + 2.0 * ta + tc};
  pp.coeffs = {parabola(ta, Vec3(x0, 0, 1), Vec3::Zero(), Vec3(a, 0, 0)),
               parabola(tc, Vec3(x0 + da, 0, 1), Vec3(v, 0, 0), Vec3::Zero()),
               parabola(ta, Vec3(x0 + da + v * tc, 0, 1), Vec3(v, 0, 0), Vec3(-a, 0, 0))};
  return pp;
}

TEST(Metrics, TimeEfficiencyOfABangCoastBangPath) {
  // At the limits, the flight takes exactly the free-space lower bound; the arrival is when the
  // speed drops below rest_speed, rest_speed / a before the end. A second agent with the same
  // limits flies the same distance with half the speed and half the acceleration.
  const double v = 1.7, a = 6.2, dist = 8.0;
  scenario::Scenario s;
  s.agents = {spec(0, Vec3(0, 0, 1), Vec3(dist, 0, 1)), spec(1, Vec3(0, 5, 1), Vec3(dist, 5, 1))};
  PiecewisePolynomial slow = bangCoastBang(0.0, 0.0, dist, 0.5 * v, 0.5 * a);
  for (Mat34& c : slow.coeffs) c.col(3).y() = 5.0;
  const std::vector<FlownPath> flown = {
      pathOf(s.agents[0].start, {msg(0, 0.0, bangCoastBang(0.0, 0.0, dist, v, a))}),
      pathOf(s.agents[1].start, {msg(0, 0.0, slow)})};
  const Report r = computeMetrics(s, flown, 0.0, 12.0);
  ASSERT_TRUE(r.ok()) << r.error;
  const double T = minimumTime1D(0.0, 0.0, dist, v, a);
  EXPECT_NEAR(T, 2.0 * v / a + (dist - v * v / a) / v, 1e-12);
  EXPECT_NEAR(r.agents[0].lower_bound_time, T, 1e-12);
  const double arrival = T - 1e-3 / a;
  EXPECT_NEAR(r.agents[0].completion_time, arrival, 1e-9);
  EXPECT_NEAR(r.agents[0].time_efficiency, arrival / T, 1e-9);
  EXPECT_NEAR(r.agents[0].max_velocity.x(), v, 1e-12);
  EXPECT_NEAR(r.agents[0].max_acceleration.x(), a, 1e-12);
  EXPECT_NEAR(r.agents[0].velocity_ratio, 1.0, 1e-12);
  EXPECT_NEAR(r.agents[0].acceleration_ratio, 1.0, 1e-12);
  EXPECT_NEAR(r.agents[0].distance, dist, 1e-9);
  // The slow one: T_slow = 2 (v/2)/(a/2) + (dist - (v/2)^2/(a/2)) / (v/2).
  const double T_slow = minimumTime1D(0.0, 0.0, dist, 0.5 * v, 0.5 * a);
  const double arrival_slow = T_slow - 1e-3 / (0.5 * a);
  EXPECT_NEAR(r.agents[1].completion_time, arrival_slow, 1e-9);
  EXPECT_NEAR(r.agents[1].time_efficiency, arrival_slow / T, 1e-9);
  EXPECT_NEAR(r.swarm.completion_time, arrival_slow, 1e-9);
  EXPECT_NEAR(r.swarm.lower_bound_time, T, 1e-12);
  EXPECT_NEAR(r.swarm.time_efficiency, arrival_slow / T, 1e-9);
  EXPECT_TRUE(r.swarm.all_reached);
}

TEST(Metrics, PositionJumpsAtSwitchesAreReported) {
  // The second message does not start where the first one is at its stamp: a 0.4 m jump.
  scenario::Scenario s;
  s.agents = {spec(0, Vec3::Zero(), Vec3(10, 0, 0))};
  const std::vector<FlownPath> flown = {
      pathOf(Vec3::Zero(), {msg(0, 0.0, line(0.0, 10.0, Vec3::Zero(), Vec3(1, 0, 0))),
                            msg(1, 2.0, line(2.0, 10.0, Vec3(2, 0.4, 0), Vec3(1, 0, 0)))})};
  const Report r = computeMetrics(s, flown, 0.0, 5.0);
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_NEAR(r.agents[0].max_position_jump, 0.4, 1e-12);
  // At t = 0 the agent jumps from rest to 1 m/s: a velocity jump at the boundary inside
  // (t_start, t_end] only, so the one at t = 0 is not counted.
  EXPECT_NEAR(r.agents[0].max_velocity_jump, 0.0, 1e-12);
}

// Collisions involving a dead agent are counted apart. Agent 0 flies along x at 1 m/s through
// agent 1, resting at x = 0 (overlap t in [4.5, 5.5]), then through agent 2, resting at x = 4
// (t in [8.5, 9.5]). Agent 1 is dead from 3 to 7 (killed, restarted), agent 2 from 9.6 on
// (never restarted): the first event happens while agent 1 is dead, the second before agent 2
// died. Both are counted as collisions; only the first as a dead-agent one.
TEST(Metrics, CollisionsWithADeadAgentAreCountedApart) {
  scenario::Scenario s;
  s.agents = {spec(0, Vec3(-5, 0, 0), Vec3(7, 0, 0)), spec(1, Vec3(0, 0, 0), Vec3(0, 0, 0)),
              spec(2, Vec3(4, 0, 0), Vec3(4, 0, 0))};
  const std::vector<FlownPath> flown = {
      pathOf(Vec3(-5, 0, 0), {msg(0, 0.0, line(0.0, 12.0, Vec3(-5, 0, 0), Vec3(1, 0, 0)))}),
      FlownPath(Vec3(0, 0, 0)), FlownPath(Vec3(4, 0, 0))};
  MetricsOptions o;
  ASSERT_EQ(deadWindows({{1, 3.0}, {2, 9.6}}, {{1, 7.0}}, &o.dead), "");
  ASSERT_EQ(o.dead.size(), 2u);
  const Report r = computeMetrics(s, flown, 0.0, 12.0, o);
  ASSERT_TRUE(r.ok()) << r.error;
  ASSERT_EQ(r.collision_events, 2);
  EXPECT_EQ(r.dead_agent_events, 1);
  ASSERT_EQ(r.events.size(), 2u);
  EXPECT_EQ(r.events[0].b.id, 1);
  EXPECT_NEAR(r.events[0].start, 4.5, 1e-6);
  EXPECT_TRUE(r.events[0].dead_agent);
  EXPECT_EQ(r.events[1].b.id, 2);
  EXPECT_NEAR(r.events[1].end, 9.5, 1e-6);
  EXPECT_FALSE(r.events[1].dead_agent);
  const nlohmann::json j = toJson(r);
  EXPECT_EQ(j["safety"]["dead_agent_events"], 1);
  EXPECT_EQ(j["safety"]["live_events"], 1);
  EXPECT_EQ(j["safety"]["events"][0]["dead_agent"], true);
  EXPECT_EQ(j["safety"]["events"][1]["dead_agent"], false);
  EXPECT_TRUE(j["safety"]["dead_windows"][1]["end"].is_null());  // never restarted

  // Without the schedule, the same events and no dead-agent one.
  const Report plain = computeMetrics(s, flown, 0.0, 12.0);
  EXPECT_EQ(plain.collision_events, 2);
  EXPECT_EQ(plain.dead_agent_events, 0);
  // Agent 1 restarted at 4.4, before the overlap began: the event is a live one. Restarted at
  // 4.6, during it: the agent was dead at the event's start, so it is a dead-agent one.
  ASSERT_EQ(deadWindows({{1, 3.0}}, {{1, 4.4}}, &o.dead), "");
  EXPECT_EQ(computeMetrics(s, flown, 0.0, 12.0, o).dead_agent_events, 0);
  ASSERT_EQ(deadWindows({{1, 3.0}}, {{1, 4.6}}, &o.dead), "");
  EXPECT_EQ(computeMetrics(s, flown, 0.0, 12.0, o).dead_agent_events, 1);
  // Killed during the overlap (at 5.0): dead for part of it.
  ASSERT_EQ(deadWindows({{1, 5.0}}, {}, &o.dead), "");
  EXPECT_EQ(computeMetrics(s, flown, 0.0, 12.0, o).dead_agent_events, 1);
}

TEST(Metrics, DeadWindowsFromKillsAndRestarts) {
  std::vector<DeadWindow> w;
  ASSERT_EQ(deadWindows({{3, 4.0}, {5, 1.0}, {3, 9.0}}, {{3, 7.0}}, &w), "");
  ASSERT_EQ(w.size(), 3u);  // by start
  EXPECT_EQ(w[0].agent_id, 5);
  EXPECT_EQ(w[0].start, 1.0);
  EXPECT_TRUE(std::isinf(w[0].end));
  EXPECT_EQ(w[1].agent_id, 3);
  EXPECT_EQ(w[1].start, 4.0);
  EXPECT_EQ(w[1].end, 7.0);
  EXPECT_EQ(w[2].start, 9.0);
  EXPECT_TRUE(std::isinf(w[2].end));
  // Errors, and *out untouched.
  EXPECT_NE(deadWindows({}, {{3, 2.0}}, &w).find("restarted at 2 while alive"), std::string::npos);
  EXPECT_NE(deadWindows({{3, 5.0}}, {{3, 2.0}}, &w).find("while alive"), std::string::npos);
  EXPECT_NE(deadWindows({{3, 1.0}, {3, 2.0}}, {}, &w).find("killed at 2 while dead"),
            std::string::npos);
  EXPECT_NE(deadWindows({{3, 2.0}}, {{3, 2.0}}, &w).find("same time"), std::string::npos);
  EXPECT_NE(deadWindows({{3, -1.0}}, {}, &w).find(">= 0"), std::string::npos);
  EXPECT_NE(deadWindows({{3, kNaNd}}, {}, &w).find("finite"), std::string::npos);
  EXPECT_EQ(w.size(), 3u);
  // A window that ends before it starts is refused by the options' validation.
  MetricsOptions o;
  o.dead = {{0, 5.0, 4.0}};
  EXPECT_NE(o.validate().find("dead window of agent 0"), std::string::npos);
  o.dead = {{0, kNaNd, 4.0}};
  EXPECT_NE(o.validate(), "");
}

TEST(Metrics, LifeEventsParseAsSwapShWritesThem) {
  LifeEvent e;
  ASSERT_EQ(parseLifeEvent("3@4.25", &e), "");
  EXPECT_EQ(e.agent_id, 3);
  EXPECT_EQ(e.t, 4.25);
  ASSERT_EQ(parseLifeEvent("12@7", &e), "");
  EXPECT_EQ(e.agent_id, 12);
  EXPECT_EQ(e.t, 7.0);
  for (const char* bad : {"", "3", "@4", "3@", "-1@4", "3@-4", "3@4x", "3@1e3", "a@4", "3@4.",
                          "3@.5", "3@@4", "3@nan"}) {
    EXPECT_NE(parseLifeEvent(bad, &e), "") << bad;
  }
  EXPECT_EQ(e.agent_id, 12);  // untouched by the errors
}

TEST(Metrics, BadInputsAreErrors) {
  scenario::Scenario s;
  s.agents = {spec(0, Vec3::Zero(), Vec3::Ones())};
  const std::vector<FlownPath> one = {FlownPath(Vec3::Zero())};
  EXPECT_FALSE(computeMetrics(s, {}, 0.0, 1.0).ok());
  EXPECT_FALSE(computeMetrics(s, one, 1.0, 0.0).ok());
  EXPECT_FALSE(computeMetrics(s, one, 0.0, kNaNd).ok());
  MetricsOptions o;
  o.step = 0.0;
  EXPECT_FALSE(computeMetrics(s, one, 0.0, 1.0, o).ok());
  o = MetricsOptions{};
  o.max_samples = 10;
  EXPECT_FALSE(computeMetrics(s, one, 0.0, 1.0, o).ok());
  scenario::Scenario bad = s;
  bad.agents[0].v_max.x() = 0.0;
  EXPECT_FALSE(computeMetrics(bad, one, 0.0, 1.0).ok());
  bad = s;
  scenario::ObstacleSpec ob;
  ob.model.half_extent = Vec3(0.1, -1.0, 0.1);
  bad.static_obstacles = {ob};
  EXPECT_FALSE(computeMetrics(bad, one, 0.0, 1.0).ok());
  bad = s;
  bad.agents.clear();
  EXPECT_FALSE(computeMetrics(bad, {}, 0.0, 1.0).ok());
  // A zero-length window is fine: one sample.
  const Report r = computeMetrics(s, one, 1.0, 1.0);
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_EQ(r.num_samples, 1);
}

// ------------------------------------------------------------------ computation statistics

// The quantile itself is tested in statistics_test.
TEST(ComputeStats, CountsAndQuantilesOfRandomIterations) {
  auto rng = makeRng(15);
  const char* outcomes[] = {"committed",    "search_failed",  "optimizer_infeasible", "deadline",
                            "check_failed", "recheck_failed", "over_budget"};
  const int cases = testCount(20);
  for (int c = 0; c < cases; ++c) {
    const int n = 1 + static_cast<int>(uniform(rng, 0.0, 300.0));
    std::vector<IterationStats> its;
    std::vector<double> search, total;
    std::map<std::string, int> counts;
    int committed = 0;
    for (int i = 0; i < n; ++i) {
      IterationStats s;
      s.agent_id = i % 3;
      s.outcome = outcomes[static_cast<int>(uniform(rng, 0.0, 6.999))];
      s.search_ms = uniform(rng, 0.0, 1.0) < 0.1 ? kNaNd : std::exp(uniform(rng, -3.0, 3.0));
      s.total_ms = uniform(rng, 1.0, 400.0);
      s.opt_ms = s.total_ms * 0.5;
      s.check_ms = 0.1;
      its.push_back(s);
      search.push_back(s.search_ms);
      total.push_back(s.total_ms);
      ++counts[s.outcome];
      committed += s.outcome == std::string("committed") ? 1 : 0;
    }
    const ComputeStats st = computeStats(its);
    EXPECT_EQ(st.iterations, n);
    EXPECT_EQ(st.committed, committed);
    EXPECT_DOUBLE_EQ(st.commit_rate, static_cast<double>(committed) / n);
    EXPECT_EQ(st.outcomes, counts);
    EXPECT_DOUBLE_EQ(st.total_ms.median, quantile(total, 0.5));
    EXPECT_DOUBLE_EQ(st.total_ms.p95, quantile(total, 0.95));
    EXPECT_EQ(st.total_ms.max, *std::max_element(total.begin(), total.end()));
    int finite = 0;
    for (double x : search) finite += std::isfinite(x) ? 1 : 0;
    EXPECT_EQ(st.search_ms.count, finite);
    if (finite > 0) {
      EXPECT_DOUBLE_EQ(st.search_ms.median, quantile(search, 0.5));
      EXPECT_DOUBLE_EQ(st.search_ms.p95, quantile(search, 0.95));
    }
    int per_agent = 0;
    for (const auto& [id, a] : st.per_agent) per_agent += a.iterations;
    EXPECT_EQ(per_agent, n);
  }
}

// The compute share of a few iterations, worked out by hand.
TEST(ComputeShare, ByHand) {
  auto it = [](int id, double wall, double cpu, double budget, const char* outcome) {
    IterationStats s;
    s.agent_id = id;
    s.total_ms = wall;
    s.cpu_ms = cpu;
    s.budget_ms = budget;
    s.outcome = outcome;
    return s;
  };
  const std::vector<IterationStats> its = {
      it(0, 10.0, 5.0, 80.0, "committed"),   // share 0.5
      it(0, 20.0, 20.0, 80.0, "committed"),  // share 1
      it(1, 40.0, 10.0, 160.0, "over_budget"),  // share 0.25
      it(1, 100.0, kNaNd, 240.0, "deadline")};  // no CPU figure: no share
  const ComputeStats c = computeStats(its);
  const ComputeShare& a = c.share;
  EXPECT_EQ(a.iterations, 4);
  EXPECT_EQ(a.share_count, 3);
  EXPECT_DOUBLE_EQ(a.share_median, 0.5);
  EXPECT_DOUBLE_EQ(a.share_p5, 0.25 + 0.1 * (0.5 - 0.25));  // rank 0.05 * 2 = 0.1
  EXPECT_DOUBLE_EQ(a.share_total, 35.0 / 70.0);
  EXPECT_DOUBLE_EQ(a.wall_ms.median, 30.0);
  EXPECT_DOUBLE_EQ(a.cpu_ms.median, 10.0);
  EXPECT_EQ(a.cpu_ms.count, 3);
  EXPECT_DOUBLE_EQ(a.budget_ms.median, 120.0);
  EXPECT_EQ(a.over_budget, 1);
  EXPECT_EQ(a.deadline, 1);
  EXPECT_DOUBLE_EQ(a.over_budget_fraction, 0.25);
  EXPECT_DOUBLE_EQ(a.deadline_fraction, 0.25);
  ASSERT_EQ(c.per_agent.size(), 2u);
  const ComputeShare& a0 = c.per_agent.at(0).share;
  EXPECT_DOUBLE_EQ(a0.share_median, 0.75);
  EXPECT_DOUBLE_EQ(a0.share_total, 25.0 / 30.0);
  EXPECT_EQ(a0.over_budget_fraction, 0.0);
  const ComputeShare& a1 = c.per_agent.at(1).share;
  EXPECT_EQ(a1.share_count, 1);
  EXPECT_DOUBLE_EQ(a1.share_median, 0.25);
  EXPECT_DOUBLE_EQ(a1.deadline_fraction, 0.5);
  // 50% of the iterations over budget or at the deadline: starved, whatever the share.
  EXPECT_TRUE(c.starvation.starved);
  EXPECT_NE(c.starvation.reason.find("50.0% of iterations"), std::string::npos) << c.starvation.reason;
  // Nothing at all.
  const ComputeShare none = computeShare({});
  EXPECT_EQ(none.iterations, 0);
  EXPECT_TRUE(std::isnan(none.share_median));
  EXPECT_TRUE(std::isnan(none.over_budget_fraction));
  EXPECT_FALSE(judgeStarvation(none).starved);
  EXPECT_EQ(judgeStarvation(none).reason, "no iterations");
}

// Random iterations against a direct evaluation in the test: shares, fractions, per agent.
TEST(ComputeShare, RandomIterationsAgainstADirectEvaluation) {
  auto rng = makeRng(16);
  // Order statistics written out here (sorted, rank q (n - 1), linear between ranks).
  auto rankQuantile = [](std::vector<double> v, double q) {
    std::sort(v.begin(), v.end());
    const double pos = q * (v.size() - 1);
    const size_t lo = static_cast<size_t>(std::floor(pos));
    const size_t hi = std::min(lo + 1, v.size() - 1);
    return v[lo] + (pos - lo) * (v[hi] - v[lo]);
  };
  const char* outcomes[] = {"committed", "deadline", "over_budget", "check_failed"};
  for (int c = 0; c < testCount(20); ++c) {
    const int n = 1 + static_cast<int>(uniform(rng, 0.0, 200.0));
    std::vector<IterationStats> its;
    for (int i = 0; i < n; ++i) {
      IterationStats s;
      s.agent_id = static_cast<int>(uniform(rng, 0.0, 3.999));
      s.outcome = outcomes[static_cast<int>(uniform(rng, 0.0, 3.999))];
      s.total_ms = uniform(rng, 0.0, 1.0) < 0.05 ? 0.0 : uniform(rng, 0.5, 300.0);
      s.cpu_ms = uniform(rng, 0.0, 1.0) < 0.1 ? kNaNd : s.total_ms * uniform(rng, 0.05, 1.0);
      s.budget_ms = uniform(rng, 80.0, 600.0);
      its.push_back(s);
    }
    const ComputeStats st = computeStats(its);
    for (int id = -1; id < 4; ++id) {  // -1: all agents
      std::vector<double> shares;
      double cpu = 0.0, wall = 0.0;
      int count = 0, over = 0, dead = 0;
      for (const IterationStats& s : its) {
        if (id >= 0 && s.agent_id != id) continue;
        ++count;
        over += s.outcome == std::string("over_budget");
        dead += s.outcome == std::string("deadline");
        if (std::isfinite(s.cpu_ms) && s.total_ms > 0.0) {
          shares.push_back(s.cpu_ms / s.total_ms);
          cpu += s.cpu_ms;
          wall += s.total_ms;
        }
      }
      if (count == 0) {
        EXPECT_EQ(st.per_agent.count(id), 0u);
        continue;
      }
      const ComputeShare& a = id < 0 ? st.share : st.per_agent.at(id).share;
      EXPECT_EQ(a.iterations, count);
      EXPECT_EQ(a.share_count, static_cast<int>(shares.size()));
      EXPECT_DOUBLE_EQ(a.over_budget_fraction, static_cast<double>(over) / count);
      EXPECT_DOUBLE_EQ(a.deadline_fraction, static_cast<double>(dead) / count);
      if (!shares.empty()) {
        EXPECT_NEAR(a.share_median, rankQuantile(shares, 0.5), 1e-12);
        EXPECT_NEAR(a.share_p5, rankQuantile(shares, 0.05), 1e-12);
        EXPECT_NEAR(a.share_total, cpu / wall, 1e-12);
      }
    }
    // The rule, on the swarm's figures.
    std::vector<double> shares;
    for (const IterationStats& s : its)
      if (std::isfinite(s.cpu_ms) && s.total_ms > 0.0) shares.push_back(s.cpu_ms / s.total_ms);
    const bool starved = (!shares.empty() && rankQuantile(shares, 0.5) < kStarvedShare) ||
                         st.share.over_budget_fraction + st.share.deadline_fraction >
                             kStarvedLateFraction;
    EXPECT_EQ(st.starvation.starved, starved);
  }
}

// The rule at its thresholds: median share below 0.5, or more than 10% over budget or at the
// deadline.
TEST(Starvation, TheRuleAtItsThresholds) {
  ComputeShare c;
  c.iterations = 100;
  c.share_count = 100;
  c.over_budget_fraction = 0.05;
  c.deadline_fraction = 0.05;
  c.share_median = 0.5;
  Starvation s = judgeStarvation(c);
  EXPECT_FALSE(s.starved) << s.reason;
  EXPECT_EQ(s.reason,
            "median CPU share 0.50 >= 0.50; 10.0% of iterations over budget or at the deadline "
            "<= 10%");
  c.share_median = 0.49;
  s = judgeStarvation(c);
  EXPECT_TRUE(s.starved);
  EXPECT_NE(s.reason.find("median CPU share 0.49 < 0.50"), std::string::npos) << s.reason;
  c.share_median = 0.9;
  c.deadline_fraction = 0.06;
  s = judgeStarvation(c);
  EXPECT_TRUE(s.starved);
  EXPECT_NE(s.reason.find("11.0% of iterations over budget or at the deadline > 10%"),
            std::string::npos)
      << s.reason;
  // Without CPU figures (an older log) only the fractions decide.
  c.share_count = 0;
  c.share_median = kNaNd;
  c.deadline_fraction = 0.0;
  s = judgeStarvation(c);
  EXPECT_FALSE(s.starved);
  EXPECT_EQ(s.reason.rfind("no CPU figures; ", 0), 0u) << s.reason;
}

TEST(Report, JsonAndTableCarryTheResults) {
  scenario::Scenario s;
  s.agents = {spec(0, Vec3(-5, 0, 0), Vec3(5, 0, 0), Vec3::Constant(0.2)),
              spec(1, Vec3(5, 0, 0), Vec3(-5, 0, 0), Vec3::Constant(0.2))};
  const std::vector<FlownPath> flown = {
      pathOf(s.agents[0].start, {msg(0, 0.0, line(0.0, 10.0, Vec3(-5, 0, 0), Vec3(1, 0, 0)))}),
      pathOf(s.agents[1].start, {msg(0, 0.0, line(0.0, 10.0, Vec3(5, 0, 0), Vec3(-1, 0, 0)))})};
  IterationStats it;
  it.outcome = "committed";
  it.total_ms = 12.0;
  const Report r = computeMetrics(s, flown, 0.0, 12.0, MetricsOptions{}, {it});
  ASSERT_TRUE(r.ok()) << r.error;
  const nlohmann::json j = toJson(r);
  EXPECT_EQ(j["safety"]["collision_events"], 1);
  EXPECT_EQ(j["agents"].size(), 2u);
  EXPECT_TRUE(j["swarm"]["completion_time"].is_number());
  EXPECT_TRUE(j["compute"]["search_ms"]["median"].is_null());
  EXPECT_EQ(j["compute"]["outcomes"]["committed"], 1);
  // No CPU figure, nothing late: not starved, and the report says why.
  EXPECT_EQ(j["starved"], false);
  EXPECT_EQ(j["starved_reason"], r.compute.starvation.reason);
  EXPECT_EQ(j["compute"]["share"]["iterations"], 1);
  EXPECT_TRUE(j["compute"]["share"]["share_median"].is_null());
  EXPECT_EQ(j["compute"]["per_agent"][0]["share"]["wall_ms"]["median"], 12.0);
  const std::string table = toTable(r);
  EXPECT_NE(table.find("not starved: no CPU figures"), std::string::npos) << table;
  {
    IterationStats late = it;
    late.cpu_ms = 3.0;
    late.outcome = "deadline";
    const Report rs = computeMetrics(s, flown, 0.0, 12.0, MetricsOptions{}, {late});
    ASSERT_TRUE(rs.ok()) << rs.error;
    EXPECT_EQ(toJson(rs)["starved"], true);
    EXPECT_DOUBLE_EQ(toJson(rs)["compute"]["share"]["share_median"].get<double>(), 0.25);
    EXPECT_NE(toTable(rs).find("STARVED: "), std::string::npos) << toTable(rs);
  }
  EXPECT_NE(table.find("collisions 1"), std::string::npos) << table;
  EXPECT_NE(table.find("agent 0 x agent 1"), std::string::npos) << table;
  Report bad;
  bad.error = "broken";
  EXPECT_EQ(toJson(bad)["error"], "broken");
}

// ---------------------------------------------------------------- series

// A world with every kind of pair: 4 agents on random paths (some of them overlap), 3 trefoils
// and 2 static boxes near them.
struct SeriesWorld {
  scenario::Scenario s;
  std::vector<FlownPath> flown;
};
SeriesWorld randomSeriesWorld(std::mt19937& rng) {
  SeriesWorld w;
  for (int i = 0; i < 4; ++i) {
    const Vec3 start = test::randomVec3(rng, -2.0, 2.0);
    w.s.agents.push_back(spec(i, start, start, Vec3::Constant(uniform(rng, 0.3, 0.6))));
    w.s.agents.back().v_max = Vec3::Constant(3.0);
    w.flown.push_back(pathOf(start, {msg(0, uniform(rng, 0.0, 1.0), randomHermite(rng, 4, 0.0)),
                                     msg(1, uniform(rng, 1.5, 3.0), randomHermite(rng, 3, 1.5))}));
  }
  for (int k = 0; k < 3; ++k) w.s.dynamic_obstacles.push_back(randomTrefoil(rng, k));
  for (int k = 0; k < 2; ++k) {
    scenario::ObstacleSpec o;
    o.id = 10 + k;
    o.model = sim::Model{sim::Static{test::randomVec3(rng, -2.0, 2.0)},
                               Vec3(0.2, 0.2, 2.0)};
    w.s.static_obstacles.push_back(o);
  }
  return w;
}

// The separation series against brute force: at each sample time (computed here as
// t0 + (t1 - t0) j / n), every pair's box ratio from the paths and models, the minimum per kind.
TEST(Series, SeparationIsTheMinimumOverPairsAtEachSample) {
  auto rng = makeRng(21);
  const double kInfd = std::numeric_limits<double>::infinity();
  for (int c = 0; c < testCount(5); ++c) {
    const SeriesWorld w = randomSeriesWorld(rng);
    SeriesOptions opt;
    opt.step = 0.013;
    const double t0 = 0.25, t1 = 5.0;
    const RunSeries r = computeSeries(w.s, w.flown, t0, t1, opt);
    ASSERT_TRUE(r.ok()) << r.error;
    const long long n = static_cast<long long>(std::ceil((t1 - t0) / opt.step));
    ASSERT_EQ(r.t.size(), static_cast<size_t>(n + 1));
    EXPECT_DOUBLE_EQ(r.step, (t1 - t0) / n);
    EXPECT_LE(r.step, opt.step);
    ASSERT_EQ(r.agents.size(), 4u);
    ASSERT_EQ(r.dynamic_obstacles.size(), 3u);
    ASSERT_EQ(r.static_obstacles.size(), 2u);
    for (long long j = 0; j <= n; ++j) {
      const double t = j == n ? t1 : t0 + (t1 - t0) * (static_cast<double>(j) / n);
      ASSERT_EQ(r.t[j], t);
      double aa = kInfd, ad = kInfd, as = kInfd;
      for (size_t a = 0; a < w.s.agents.size(); ++a) {
        const Vec3 pa = w.flown[a].position(t);
        EXPECT_EQ(r.agents[a].p[j], pa);
        EXPECT_EQ(r.agents[a].v[j], w.flown[a].velocity(t));
        auto ratio = [&](const Vec3& pb, const Vec3& hb) {
          double m = 0.0;
          for (int k = 0; k < 3; ++k) {
            m = std::max(m, std::abs(pa[k] - pb[k]) / (w.s.agents[a].half_extent[k] + hb[k]));
          }
          return m;
        };
        for (size_t b = a + 1; b < w.s.agents.size(); ++b) {
          aa = std::min(aa, ratio(w.flown[b].position(t), w.s.agents[b].half_extent));
        }
        for (const scenario::ObstacleSpec& o : w.s.dynamic_obstacles) {
          ad = std::min(ad, ratio(o.model.position(t), o.model.half_extent));
        }
        for (const scenario::ObstacleSpec& o : w.s.static_obstacles) {
          as = std::min(as, ratio(o.model.position(t), o.model.half_extent));
        }
      }
      EXPECT_DOUBLE_EQ(r.agent_agent[j], aa) << "t = " << t;
      EXPECT_DOUBLE_EQ(r.agent_dynamic[j], ad) << "t = " << t;
      EXPECT_DOUBLE_EQ(r.agent_static[j], as) << "t = " << t;
      for (size_t d = 0; d < w.s.dynamic_obstacles.size(); ++d) {
        EXPECT_EQ(r.dynamic_obstacles[d].p[j], w.s.dynamic_obstacles[d].model.position(t));
      }
    }
  }
}

// With the same step, the series is below 1 at exactly the samples that lie in a collision
// event of computeMetrics of the same kind of pair (the events start after the sample before
// their first overlapping one and end before the sample after their last one).
TEST(Series, CrossesTheCollisionLineExactlyAtTheEvents) {
  auto rng = makeRng(5);
  int events[3] = {0, 0, 0};
  for (int c = 0; c < testCount(8); ++c) {
    const SeriesWorld w = randomSeriesWorld(rng);
    MetricsOptions mo;
    mo.step = 0.01;
    mo.window = 0.07;
    SeriesOptions so;
    so.step = mo.step;
    const double t0 = 0.0, t1 = 5.0;
    const Report rep = computeMetrics(w.s, w.flown, t0, t1, mo);
    const RunSeries ser = computeSeries(w.s, w.flown, t0, t1, so);
    ASSERT_TRUE(rep.ok()) << rep.error;
    ASSERT_TRUE(ser.ok()) << ser.error;
    ASSERT_EQ(static_cast<long long>(ser.t.size()), rep.num_samples);
    ASSERT_EQ(ser.step, rep.step);
    ASSERT_EQ(rep.collision_events, static_cast<int>(rep.events.size()));
    const std::vector<double>* by_kind[3] = {&ser.agent_agent, &ser.agent_dynamic,
                                             &ser.agent_static};
    for (const CollisionEvent& e : rep.events) ++events[static_cast<int>(e.b.kind)];
    for (size_t j = 0; j < ser.t.size(); ++j) {
      for (int k = 0; k < 3; ++k) {
        bool in_event = false;
        for (const CollisionEvent& e : rep.events) {
          in_event = in_event || (static_cast<int>(e.b.kind) == k && e.start <= ser.t[j] &&
                                  ser.t[j] <= e.end);
        }
        EXPECT_EQ((*by_kind[k])[j] < 1.0, in_event) << "kind " << k << ", t = " << ser.t[j];
      }
    }
  }
  // The worlds do collide, with every kind of object.
  EXPECT_GT(events[0], 0);
  EXPECT_GT(events[1], 0);
  EXPECT_GT(events[2], 0);
}

// The velocity series of a known path: rest to rest along x, p = 4 (3 u^2 - 2 u^3) on [1, 3],
// v = 4 (6 u - 6 u^2) / 2; zero before and after. Positions likewise.
TEST(Series, VelocityOfAKnownPath) {
  scenario::Scenario s;
  s.agents = {spec(0, Vec3::Zero(), Vec3(4, 0, 0))};
  s.agents[0].v_max = Vec3(3.5, 1, 1);
  const std::vector<FlownPath> flown = {
      pathOf(Vec3::Zero(), {msg(0, 1.0, restToRest(1.0, 3.0, Vec3::Zero(), Vec3(4, 0, 0)))})};
  SeriesOptions opt;
  opt.step = 0.1;
  const RunSeries r = computeSeries(s, flown, 0.0, 4.0, opt);
  ASSERT_TRUE(r.ok()) << r.error;
  ASSERT_EQ(r.t.size(), 41u);
  EXPECT_EQ(r.agents[0].v_max, Vec3(3.5, 1, 1));
  for (size_t j = 0; j < r.t.size(); ++j) {
    const double t = r.t[j];
    const double u = std::clamp((t - 1.0) / 2.0, 0.0, 1.0);
    const double vx = (t > 1.0 && t < 3.0) ? 4.0 * (6.0 * u - 6.0 * u * u) / 2.0 : 0.0;
    EXPECT_NEAR(r.agents[0].v[j].x(), vx, 1e-12) << t;
    EXPECT_NEAR(r.agents[0].v[j].y(), 0.0, 1e-12);
    EXPECT_NEAR(r.agents[0].p[j].x(), 4.0 * (3 * u * u - 2 * u * u * u), 1e-12) << t;
  }
  EXPECT_NEAR(r.agents[0].v[20].x(), 3.0, 1e-12);  // the top speed, at t = 2
  // One agent, no obstacle: no pair of any kind.
  for (size_t j = 0; j < r.t.size(); ++j) {
    EXPECT_TRUE(std::isinf(r.agent_agent[j]));
    EXPECT_TRUE(std::isinf(r.agent_dynamic[j]));
    EXPECT_TRUE(std::isinf(r.agent_static[j]));
  }
  const nlohmann::json j = toJson(r);
  EXPECT_TRUE(j["separation"]["agent_agent"][0].is_null());
  ASSERT_EQ(j["agents"][0]["v"].size(), 3u);
  ASSERT_EQ(j["agents"][0]["v"][0].size(), 41u);
  EXPECT_NEAR(j["agents"][0]["v"][0][20].get<double>(), 3.0, 1e-12);
  EXPECT_EQ(j["t"].size(), 41u);
}

// The compute series: iterations grouped per agent, in time order, those without a time left
// out and counted.
TEST(Series, ComputePerIterationByAgentInTimeOrder) {
  scenario::Scenario s;
  s.agents = {spec(0, Vec3::Zero(), Vec3::Zero()), spec(1, Vec3(5, 0, 0), Vec3(5, 0, 0))};
  const std::vector<FlownPath> flown = {FlownPath(Vec3::Zero()), FlownPath(Vec3(5, 0, 0))};
  auto it = [](int id, double t, double ms, const char* outcome) {
    IterationStats x;
    x.agent_id = id;
    x.t = t;
    x.total_ms = ms;
    x.budget_ms = 80.0;
    x.outcome = outcome;
    return x;
  };
  const std::vector<IterationStats> its = {it(1, 0.5, 10, "committed"), it(0, 0.3, 20, "deadline"),
                                           it(0, 0.1, 30, "committed"), it(0, kNaNd, 40, "invalid"),
                                           it(1, 0.2, 50, "over_budget")};
  const RunSeries r = computeSeries(s, flown, 0.0, 1.0, {}, its);
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_EQ(r.iterations_without_time, 1);
  ASSERT_EQ(r.iterations.size(), 2u);
  const auto& a0 = r.iterations.at(0);
  const auto& a1 = r.iterations.at(1);
  ASSERT_EQ(a0.size(), 2u);
  ASSERT_EQ(a1.size(), 2u);
  EXPECT_EQ(a0[0].total_ms, 30);
  EXPECT_EQ(a0[1].total_ms, 20);
  EXPECT_EQ(a1[0].outcome, "over_budget");
  EXPECT_EQ(a1[1].t, 0.5);
  const nlohmann::json j = toJson(r);
  ASSERT_EQ(j["compute"].size(), 2u);
  EXPECT_EQ(j["compute"][0]["id"], 0);
  EXPECT_EQ(j["compute"][0]["total_ms"][0], 30.0);
  EXPECT_EQ(j["compute"][1]["outcome"][0], "over_budget");
  EXPECT_EQ(j["compute"][1]["budget_ms"][1], 80.0);
}

TEST(Series, BadInputIsAnError) {
  scenario::Scenario s;
  s.agents = {spec(0, Vec3::Zero(), Vec3::Zero())};
  const std::vector<FlownPath> flown = {FlownPath(Vec3::Zero())};
  SeriesOptions opt;
  opt.step = 0.0;
  EXPECT_EQ(computeSeries(s, flown, 0.0, 1.0, opt).error, "options: step must be finite and > 0");
  opt.step = kNaNd;
  EXPECT_FALSE(computeSeries(s, flown, 0.0, 1.0, opt).ok());
  opt.step = 0.01;
  EXPECT_EQ(computeSeries(s, flown, 1.0, 0.0, opt).error, "time window ends before it begins");
  EXPECT_EQ(computeSeries(s, flown, 0.0, kNaNd, opt).error, "time window is not finite");
  EXPECT_EQ(computeSeries(s, {}, 0.0, 1.0, opt).error,
            "0 flown paths for 1 agents in the scenario");
  opt.max_samples = 50;
  const RunSeries big = computeSeries(s, flown, 0.0, 1.0, opt);
  EXPECT_NE(big.error.find("more than 50 samples"), std::string::npos) << big.error;
  EXPECT_EQ(toJson(big)["error"], big.error);
  // A single instant is one sample.
  opt.max_samples = 10;
  const RunSeries one = computeSeries(s, flown, 2.0, 2.0, opt);
  ASSERT_TRUE(one.ok()) << one.error;
  EXPECT_EQ(one.t, std::vector<double>{2.0});
}

}  // namespace
}  // namespace mader::monitor
