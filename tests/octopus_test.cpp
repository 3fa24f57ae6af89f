// The search's rejection counts (SearchResult::rejections) on problems whose reason is known:
// every candidate of the first level rejected for one condition, so the count must equal the
// candidates the search expanded there, and walls of each object kind counted under that kind.
#include <gtest/gtest.h>

#include "mader/octopus.hpp"
#include "mader/planner.hpp"
#include "mader/separator.hpp"
#include "plan_util.hpp"

namespace mader::test {
namespace {

long total(const SearchRejections& r) {
  long n = 0;
  for (long x : r.n) n += x;
  return n;
}

// q0..q2 of a spline at `p` moving with velocity `v` (B-spline velocity points v0 = v1 = v).
SearchProblem movingStart(const Vec3& p, const Vec3& v, double dt) {
  SearchProblem sp;
  sp.num_pol = 4;
  sp.dt = dt;
  const SplineMaps maps(4, dt, Basis::kMinvo);
  sp.q0 = p;
  sp.q1 = p + v * maps.velocityStep(0);
  sp.q2 = sp.q1 + v * maps.velocityStep(1);
  sp.goal = sp.q2 + Vec3(3, 0, 0);
  sp.center = p;
  sp.radius = 4.0;
  sp.v_max = Vec3(3.5, 3.5, 3.5);
  sp.a_max = Vec3(1000, 1000, 1000);
  sp.basis = Basis::kMinvo;
  return sp;
}

TEST(OctopusRejections, StartFasterThanTheLimitIsRejectedForVelocityOnly) {
  // The start moves at 2 m/s, the limit is 0.05 m/s: the first interval's velocity points
  // include the start's, so every node of level 3 fails the velocity check, whatever it is.
  SearchProblem sp = movingStart(Vec3(0, 0, 1), Vec3(2, 0, 0), 0.25);
  sp.v_max = Vec3(0.05, 0.05, 0.05);
  SeparatorLP lp;
  const SearchResult r = octopusSearch(sp, SearchOptions(), 10.0, &lp);
  EXPECT_FALSE(r.found_any);
  EXPECT_GT(r.rejections[Rejection::kVelocity], 0);
  // Every expanded node but the root (q_2) is a level-3 node rejected for velocity.
  EXPECT_EQ(r.rejections[Rejection::kVelocity], r.nodes_expanded - 1);
  EXPECT_EQ(r.rejections[Rejection::kExhausted], 1);
  EXPECT_EQ(r.rejections[Rejection::kTimedOut], 0);
  // What else was counted happened to samples, not to expanded nodes.
  EXPECT_EQ(total(r.rejections), r.rejections[Rejection::kVelocity] + 1 +
                                     r.rejections[Rejection::kVoxel] +
                                     r.rejections[Rejection::kSampleSphere] +
                                     r.rejections[Rejection::kNodeCap]);
}

TEST(OctopusRejections, NoVelocityThatCanStopInTimeCountsAsAccelerationEmpty) {
  // num_pol 3: q_3 is the last free point, so v_3 must be reachable and |a| must allow the
  // stop (v_{n-2} = 0). At 3 m/s with a_max 1 m/s^2 over short intervals, no sample exists.
  SearchProblem sp = movingStart(Vec3(0, 0, 1), Vec3(3, 0, 0), 0.1);
  sp.num_pol = 3;
  sp.a_max = Vec3(1, 1, 1);
  SeparatorLP lp;
  const SearchResult r = octopusSearch(sp, SearchOptions(), 10.0, &lp);
  EXPECT_FALSE(r.found_any);
  EXPECT_EQ(r.nodes_expanded, 1);
  EXPECT_EQ(r.rejections[Rejection::kAccelEmpty], 1);
  EXPECT_EQ(r.rejections[Rejection::kExhausted], 1);
  EXPECT_EQ(total(r.rejections), 2);
}

TEST(OctopusRejections, NodeCapIsCounted) {
  SearchProblem sp = movingStart(Vec3(0, 0, 1), Vec3::Zero(), 0.25);
  SearchOptions o;
  o.max_nodes = 10;
  SeparatorLP lp;
  const SearchResult r = octopusSearch(sp, o, 10.0, &lp);
  EXPECT_LE(r.nodes_stored, 10);
  EXPECT_GT(r.rejections[Rejection::kNodeCap], 0);
}

PlanRequest request() { return restRequest(10.0, Vec3(0, 0, 1), Vec3(8, 0, 1), 10.0); }

// An object at rest as a trajectory of one piece.
OtherTrajectory atRest(const Vec3& c, const Vec3& half, TrajectoryKind kind) {
  OtherTrajectory o;
  o.id = 7;
  o.kind = kind;
  o.half_extent = half;
  o.trajectory.times = {0.0, 100.0};
  Mat34 m = Mat34::Zero();
  m.col(3) = c;
  o.trajectory.coeffs = {m};
  return o;
}

TEST(OctopusRejections, StartInsideABoxRejectsEveryFirstLevelNodeForSeparation) {
  PlannerOptions o;
  o.fallback_radius_factor = 0.0;  // one search, so the counts are its own
  Planner planner(o);
  PlanRequest r = request();
  r.static_boxes.push_back({r.p, Vec3(1, 1, 1)});
  const PlanResult res = planner.plan(r);
  ASSERT_EQ(res.status, PlanStatus::kSearchFailed);
  const SearchRejections& k = res.search.rejections;
  // Each expanded level-3 node failed one check of its first interval.
  EXPECT_EQ(k[Rejection::kSepStatic] + k[Rejection::kVelocity] + k[Rejection::kSphereBasis] +
                k[Rejection::kNodeSphere],
            res.search.nodes_expanded - 1);
  EXPECT_GT(k[Rejection::kSepStatic], 0);
  EXPECT_EQ(k[Rejection::kSepAgent] + k[Rejection::kSepObstacle] + k[Rejection::kSepUnknown], 0);
  EXPECT_EQ(k[Rejection::kExhausted], 1);
}

TEST(OctopusRejections, AWallIsCountedUnderItsKind) {
  // A wall across the way to the goal, 1 m ahead, as a static box, another agent at rest and a
  // dynamic obstacle at rest: separation rejections land in that kind's counters only.
  const Vec3 c(1.2, 0, 1), half(0.1, 2.0, 2.0);
  for (int kind = 0; kind < 3; ++kind) {
    PlannerOptions o;
    o.terminal_hold_s = 1.5;
    o.fallback_radius_factor = 0.0;
    Planner planner(o);
    PlanRequest r = request();
    // The wall blocks the way, so the search runs to its budget; what it counts by then is
    // enough (at least one rejection, under the wall's kind).
    r.search_budget_s = r.optimizer_budget_s = 0.3;
    if (kind == 0) r.static_boxes.push_back({c, half});
    if (kind == 1) r.others.push_back(atRest(c, half, TrajectoryKind::kAgent));
    if (kind == 2) r.others.push_back(atRest(c, half, TrajectoryKind::kDynamicObstacle));
    const PlanResult res = planner.plan(r);
    ASSERT_NE(res.status, PlanStatus::kInvalidRequest) << res.message;
    const SearchRejections& k = res.search.rejections;
    const long sep[3] = {k[Rejection::kSepStatic], k[Rejection::kSepAgent], k[Rejection::kSepObstacle]};
    for (int other = 0; other < 3; ++other) {
      if (other == kind) {
        EXPECT_GT(sep[other], 0) << "kind " << kind;
      } else {
        EXPECT_EQ(sep[other], 0) << "kind " << kind << " counted as " << other;
      }
    }
    EXPECT_EQ(k[Rejection::kSepUnknown] + k[Rejection::kRestUnknown], 0);
    if (kind == 0) {
      EXPECT_EQ(k[Rejection::kRestAgent] + k[Rejection::kRestObstacle], 0);
    }
  }
  // Without the wall nothing is rejected for separation.
  Planner planner{PlannerOptions()};
  const PlanResult free = planner.plan(request());
  ASSERT_EQ(free.status, PlanStatus::kSuccess) << free.message;
  for (Rejection x : {Rejection::kSepStatic, Rejection::kSepAgent, Rejection::kSepObstacle,
                      Rejection::kRestAgent, Rejection::kRestObstacle, Rejection::kRestStatic}) {
    EXPECT_EQ(free.search.rejections[x], 0) << toString(x);
  }
}

TEST(OctopusRejections, HullsWithoutAKindCountAsUnknownAndNamesAreDistinct) {
  SearchProblem sp = movingStart(Vec3(0, 0, 1), Vec3::Zero(), 0.25);
  Points3 C(3, 8);
  for (int i = 0; i < 8; ++i)
    C.col(i) = Vec3(0, 0, 1) + Vec3(i & 1 ? 1 : -1, i & 2 ? 1 : -1, i & 4 ? 1 : -1);
  sp.hulls.assign(sp.num_pol + 1, {});
  sp.hulls[0].push_back(&C);
  SeparatorLP lp;
  const SearchResult r = octopusSearch(sp, SearchOptions(), 10.0, &lp);
  EXPECT_FALSE(r.found_any);
  EXPECT_GT(r.rejections[Rejection::kSepUnknown], 0);
  std::vector<std::string> names;
  for (size_t i = 0; i < static_cast<size_t>(Rejection::kCount); ++i) {
    const std::string n = toString(static_cast<Rejection>(i));
    EXPECT_NE(n, "unknown");
    EXPECT_EQ(std::count(names.begin(), names.end(), n), 0) << n;
    names.push_back(n);
  }
  SearchRejections a, b;
  a[Rejection::kVoxel] = 2;
  b[Rejection::kVoxel] = 3;
  b[Rejection::kTimedOut] = 1;
  a += b;
  EXPECT_EQ(a[Rejection::kVoxel], 5);
  EXPECT_EQ(a[Rejection::kTimedOut], 1);
}

}  // namespace
}  // namespace mader::test
