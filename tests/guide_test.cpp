// The global guide: paths through the static map checked by dense sampling against the inflated
// boxes and the workspace, their length against the shortest path through a gap computed in
// closed form, the exit point against dense sampling of the polyline, the tracker's refresh
// rules, and a closed loop of plans that follows the guide out of a trap a straight local goal
// leads into.
#include "mader/guide.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <iostream>
#include <limits>
#include <random>

#include "mader/planner.hpp"

namespace mader {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

Box box(const Vec3& lo, const Vec3& hi) {
  Box b;
  b.center = 0.5 * (lo + hi);
  b.half_extent = 0.5 * (hi - lo);
  return b;
}

bool insideInflated(const Vec3& p, const Box& b, const Vec3& inflate) {
  return ((p - b.center).cwiseAbs().array() <= (b.half_extent + inflate).array()).all();
}

// The first point of the segment a-b (step 1 mm) inside an inflated box, or nothing.
bool segmentHits(const Vec3& a, const Vec3& b, const std::vector<Box>& boxes, const Vec3& inflate) {
  const double len = (b - a).norm();
  const int n = std::max(1, static_cast<int>(std::ceil(len / 1e-3)));
  for (int i = 0; i <= n; ++i) {
    const Vec3 p = a + (b - a) * (static_cast<double>(i) / n);
    for (const Box& bx : boxes)
      if (insideInflated(p, bx, inflate)) return true;
  }
  return false;
}

const Vec3 kHalf = Vec3::Constant(0.15);

Workspace slab(double z0, double z1) {
  Workspace w;
  w.min = Vec3(-kInf, -kInf, z0);
  w.max = Vec3(kInf, kInf, z1);
  return w;
}

TEST(Guide, FreeSpaceIsTheStraightSegment) {
  const GuidePath p = planGuide({}, slab(0, 3), kHalf, Vec3(0, 0, 1), Vec3(7, -3, 1.5));
  ASSERT_EQ(p.status, GuidePath::Status::kFound) << p.message;
  ASSERT_EQ(p.points.size(), 2u);
  EXPECT_NEAR(p.length, (Vec3(7, -3, 1.5) - Vec3(0, 0, 1)).norm(), 1e-9);
}

TEST(Guide, WallWithAGapIsCrossedThroughTheGapOnAShortestPath) {
  // A wall x in [-0.2, 0.2], full height, with a gap y in [2, 3].
  const std::vector<Box> boxes = {box(Vec3(-0.2, -10, 0), Vec3(0.2, 2, 3)),
                                  box(Vec3(-0.2, 3, 0), Vec3(0.2, 10, 3))};
  const Vec3 s(-3, 0, 1.5), g(3, 0, 1.5);
  GuideOptions o;
  o.margin = 4.0;
  const GuidePath p = planGuide(boxes, slab(0, 3), kHalf, s, g, o);
  ASSERT_EQ(p.status, GuidePath::Status::kFound) << p.message;
  const Vec3 inflate = kHalf + Vec3::Constant(o.clearance);
  for (size_t k = 1; k < p.points.size(); ++k)
    EXPECT_FALSE(segmentHits(p.points[k - 1], p.points[k], boxes, inflate)) << "segment " << k;
  // Shortest: to a point of the gap's entry face, across, and on to the goal (z stays 1.5).
  const double e = inflate.x() + 0.2, ylo = 2 + inflate.y(), yhi = 3 - inflate.y();
  double best = kInf;
  for (double y1 = ylo; y1 <= yhi + 1e-12; y1 += 1e-3)
    for (double y2 = ylo; y2 <= yhi + 1e-12; y2 += 1e-2) {
      const Vec3 q1(-e, y1, 1.5), q2(e, y2, 1.5);
      best = std::min(best, (q1 - s).norm() + (q2 - q1).norm() + (g - q2).norm());
    }
  EXPECT_GE(p.length, best - 1e-3);
  EXPECT_LE(p.length, 1.05 * best);
}

TEST(Guide, EnclosedGoalHasNoPathAndBlockedStartIsLeft) {
  // A closed shell around the goal.
  const Vec3 c(4, 0, 1.5);
  std::vector<Box> shell;
  for (int a = 0; a < 3; ++a)
    for (double side : {-1.0, 1.0}) {
      Vec3 lo = c.array() - 1.2, hi = c.array() + 1.2;
      if (side < 0) hi[a] = lo[a] + 0.2; else lo[a] = hi[a] - 0.2;
      shell.push_back(box(lo, hi));
    }
  const GuidePath none = planGuide(shell, Workspace::unbounded(), kHalf, Vec3(0, 0, 1.5), c);
  EXPECT_EQ(none.status, GuidePath::Status::kNoPath);
  EXPECT_TRUE(none.points.empty());

  // A start 5 cm from a pillar (inside its clearance): the path leaves from the start itself.
  const std::vector<Box> pillar = {box(Vec3(0.2, -0.2, 0), Vec3(0.6, 0.2, 3))};
  const GuidePath p = planGuide(pillar, slab(0, 3), kHalf, Vec3(0, 0, 1.5), Vec3(3, 0, 1.5));
  ASSERT_EQ(p.status, GuidePath::Status::kFound) << p.message;
  EXPECT_TRUE(p.start_blocked);
  EXPECT_LT((p.points.front() - Vec3(0, 0, 1.5)).norm(), 1e-12);
  EXPECT_LT((p.points.back() - Vec3(3, 0, 1.5)).norm(), 1e-12);
  for (size_t k = 2; k < p.points.size(); ++k)
    EXPECT_FALSE(segmentHits(p.points[k - 1], p.points[k], pillar, kHalf + Vec3::Constant(0.1)));
}

TEST(Guide, LowCeilingKeepsThePathInsideTheWorkspace) {
  // A wall up to 2.5 m: under a ceiling at 3.2 the shortest way is over it (the centre fits
  // between 2.75 and 2.95 m); under one at 2.6 it must go around the end of the wall.
  const std::vector<Box> wall = {box(Vec3(-0.2, -3, 0), Vec3(0.2, 3, 2.5))};
  const Vec3 s(-3, 0, 1), g(3, 0, 1);
  for (double ceiling : {3.2, 2.6}) {
    const GuidePath p = planGuide(wall, slab(0, ceiling), kHalf, s, g);
    ASSERT_EQ(p.status, GuidePath::Status::kFound) << ceiling;
    const Workspace cw = slab(0, ceiling).shrunk(kHalf);
    for (size_t k = 1; k < p.points.size(); ++k) {
      EXPECT_FALSE(segmentHits(p.points[k - 1], p.points[k], wall, kHalf + Vec3::Constant(0.1)));
      for (double u = 0; u <= 1.0; u += 0.01) {
        const Vec3 x = p.points[k - 1] + u * (p.points[k] - p.points[k - 1]);
        EXPECT_TRUE(cw.containsBox(x, Vec3::Zero())) << ceiling << " " << x.transpose();
      }
    }
    double ymax = 0, zmax = 0;
    for (const Vec3& x : p.points) {
      ymax = std::max(ymax, std::abs(x.y()));
      zmax = std::max(zmax, x.z());
    }
    if (ceiling < 3) EXPECT_GT(ymax, 3.0) << "around the end of the wall";
    else EXPECT_GT(zmax, 2.5) << "over the wall";
  }
}

TEST(Guide, RandomWorldsGiveSegmentsClearOfEveryBox) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-5, 5), w(0.1, 1.0), z(0.0, 3.0);
  int found = 0;
  for (int trial = 0; trial < 40; ++trial) {
    std::vector<Box> boxes;
    for (int i = 0; i < 25; ++i) {
      const Vec3 c(u(rng), u(rng), z(rng));
      const Vec3 h(w(rng), w(rng), w(rng) * 2);
      boxes.push_back(box(c - h, c + h));
    }
    const Vec3 s(-7, u(rng), 1.0), g(7, u(rng), 1.5);
    const GuidePath p = planGuide(boxes, slab(0, 3), kHalf, s, g);
    if (p.status != GuidePath::Status::kFound) continue;
    ++found;
    const Vec3 inflate = kHalf + Vec3::Constant(0.1);
    const size_t first = p.start_blocked ? 2 : 1;
    const size_t last = p.goal_blocked ? p.points.size() - 1 : p.points.size();
    for (size_t k = first; k < last; ++k)
      EXPECT_FALSE(segmentHits(p.points[k - 1], p.points[k], boxes, inflate))
          << "trial " << trial << " segment " << k;
  }
  EXPECT_GE(found, 30);
}

TEST(Guide, ExitMatchesDenseSamplingOfThePolyline) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-4, 4), rr(0.5, 4.0);
  for (int trial = 0; trial < 300; ++trial) {
    std::vector<Vec3> path;
    for (int i = 0; i < 5; ++i) path.push_back(Vec3(2.0 * i + u(rng) * 0.5, u(rng), u(rng) * 0.3));
    const Vec3 d = path[1] + Vec3(u(rng), u(rng), u(rng)) * 0.2;
    const double r = rr(rng);
    const Vec3 e = guideExit(path, d, r);
    // Dense: from the nearest point onwards, the first sample at or beyond r.
    const PathPoint n = nearestOnPath(path, d);
    Vec3 expect = path.back();
    bool done = false;
    if (n.distance >= r) {
      expect = n.point;
      done = true;
    }
    for (size_t k = n.segment; !done && k + 1 < path.size(); ++k) {
      const double u0 = k == n.segment ? n.u : 0.0;
      for (double s = u0; s <= 1.0 + 1e-12; s += 1e-5) {
        const Vec3 x = path[k] + s * (path[k + 1] - path[k]);
        if ((x - d).norm() >= r) {
          expect = x;
          done = true;
          break;
        }
      }
    }
    EXPECT_LT((e - expect).norm(), 2e-3) << "trial " << trial;
    if (done && n.distance < r) {
      EXPECT_NEAR((e - d).norm(), r, 1e-9);
    }
  }
  // The nearest point by brute force.
  const std::vector<Vec3> path = {Vec3(0, 0, 0), Vec3(4, 0, 0), Vec3(4, 4, 0)};
  const PathPoint n = nearestOnPath(path, Vec3(5, 1, 0));
  EXPECT_EQ(n.segment, 1u);
  EXPECT_NEAR(n.u, 0.25, 1e-12);
  EXPECT_NEAR(n.distance, 1.0, 1e-12);
}

// With boxes: the exit is on the path, inside the sphere, seen from d (1 mm sampling of the
// sight line), and the last such point: 2 cm further along the path it is out of the sphere or
// out of sight, or the path has ended.
TEST(Guide, ExitWithBoxesIsTheLastPointInSightAndInTheSphere) {
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(-4, 4), w(0.2, 0.8);
  const Vec3 inflate = kHalf;
  int checked = 0;
  for (int trial = 0; trial < 60; ++trial) {
    std::vector<Box> boxes;
    for (int i = 0; i < 12; ++i) {
      const Vec3 c(u(rng), u(rng), 1.5), h(w(rng), w(rng), 1.5);
      boxes.push_back(box(c - h, c + h));
    }
    const GuidePath gp = planGuide(boxes, slab(0, 3), kHalf, Vec3(-6, u(rng), 1.5), Vec3(6, u(rng), 1.5));
    if (gp.status != GuidePath::Status::kFound || gp.start_blocked || gp.goal_blocked) continue;
    const std::vector<Vec3>& path = gp.points;
    // d: a point of the path a little off it, clear of the boxes.
    const size_t k = std::uniform_int_distribution<size_t>(0, path.size() - 2)(rng);
    Vec3 d = path[k] + 0.3 * (path[k + 1] - path[k]) + Vec3(0, 0, 0.2);
    bool inside = false;
    for (const Box& b : boxes) inside = inside || insideInflated(d, b, inflate);
    if (inside) continue;
    const double r = 3.0;
    const Vec3 e = guideExit(path, d, r, boxes, inflate);
    ++checked;
    EXPECT_LE((e - d).norm(), r + 1e-9);
    EXPECT_FALSE(segmentHits(d, e, boxes, inflate)) << "trial " << trial;
    // e on the path: its nearest point is itself.
    const PathPoint at = nearestOnPath(path, e);
    EXPECT_LT(at.distance, 1e-9);
    const bool at_end = at.segment + 2 == path.size() && at.u > 1.0 - 1e-9;
    if (!at_end) {
      // 2 cm further along the path.
      double left = 0.02;
      size_t seg = at.segment;
      Vec3 x = e;
      while (left > 0 && seg + 1 < path.size()) {
        const double room = (path[seg + 1] - x).norm();
        if (room >= left) {
          x += (path[seg + 1] - x).normalized() * left;
          left = 0;
        } else {
          left -= room;
          x = path[++seg];
        }
      }
      const bool beyond = (x - d).norm() > r || segmentHits(d, x, boxes, inflate);
      EXPECT_TRUE(beyond) << "trial " << trial << ": " << x.transpose() << " is seen and inside";
    }
  }
  EXPECT_GE(checked, 20);
}

TEST(Guide, TrackerPlansAgainOnGoalMapDeviationAndAge) {
  GuideOptions o;
  GuideTracker t(o);
  const Vec3 goal(8, 0, 1);
  EXPECT_TRUE(t.stale(Vec3(0, 0, 1), goal, 1, 0.0));
  t.update(planGuide({}, Workspace::unbounded(), kHalf, Vec3(0, 0, 1), goal), goal, 1, 0.0);
  EXPECT_FALSE(t.stale(Vec3(3, 0.5, 1), goal, 1, 1.0));
  EXPECT_TRUE(t.stale(Vec3(3, 1.5, 1), goal, 1, 1.0));           // off the path
  EXPECT_TRUE(t.stale(Vec3(3, 0, 1), goal, 2, 1.0));             // another map
  EXPECT_TRUE(t.stale(Vec3(3, 0, 1), Vec3(8, 1, 1), 1, 1.0));    // another goal
  EXPECT_TRUE(t.stale(Vec3(3, 0, 1), goal, 1, o.refresh_s));     // old
  // A box between the agent and every point of the path it could join.
  const std::vector<Box> screen = {box(Vec3(-1, 0.3, 0), Vec3(9, 0.5, 2))};
  EXPECT_FALSE(t.stale(Vec3(3, 0.1, 1), goal, 1, 1.0, screen, kHalf));
  EXPECT_TRUE(t.stale(Vec3(3, 0.9, 1), goal, 1, 1.0, screen, kHalf));
  EXPECT_EQ(t.plans(), 1);
  // A failed plan leaves no path to follow, and is retried when it is old.
  std::vector<Box> shell = {box(Vec3(-100, -100, -100), Vec3(100, 100, 100))};  // no free cell
  t.update(planGuide(shell, slab(0, 3), kHalf, Vec3(0, 0, 1), goal), goal, 1, 2.0);
  EXPECT_TRUE(t.path().empty());
  EXPECT_FALSE(t.stale(Vec3(3, 0, 1), goal, 1, 3.0));
  EXPECT_TRUE(t.stale(Vec3(3, 0, 1), goal, 1, 2.0 + o.refresh_s));
}

TEST(Guide, InvalidInputIsRejected) {
  EXPECT_EQ(planGuide({}, Workspace::unbounded(), kHalf, Vec3(kInf, 0, 0), Vec3::Zero()).status,
            GuidePath::Status::kInvalid);
  Box bad;
  bad.half_extent = Vec3(-1, 1, 1);
  EXPECT_EQ(planGuide({bad}, Workspace::unbounded(), kHalf, Vec3::Zero(), Vec3::Ones()).status,
            GuidePath::Status::kInvalid);
  GuideOptions o;
  o.resolution = 0;
  EXPECT_EQ(planGuide({}, Workspace::unbounded(), kHalf, Vec3::Zero(), Vec3::Ones(), o).status,
            GuidePath::Status::kInvalid);
  Planner planner{PlannerOptions{}};
  PlanRequest req;
  req.terminal_goal = Vec3(5, 0, 0);
  req.search_budget_s = req.optimizer_budget_s = 0.1;
  req.guide = {Vec3::Zero(), Vec3(std::nan(""), 0, 0)};
  EXPECT_EQ(planner.plan(req).status, PlanStatus::kInvalidRequest);
}

TEST(Guide, PlannerTakesTheLocalGoalWhereTheGuideLeavesTheSphere) {
  PlannerOptions o;
  o.alloc_factor = 2.0;
  Planner planner(o);
  PlanRequest req;
  req.p = Vec3(0, 0, 1);
  req.terminal_goal = Vec3(0, 10, 1);
  req.search_budget_s = req.optimizer_budget_s = 0.5;
  req.guide = {req.p, Vec3(3, 0, 1), Vec3(3, 10, 1), req.terminal_goal};
  const PlanResult r = planner.plan(req);
  ASSERT_EQ(r.status, PlanStatus::kSuccess) << r.message;
  EXPECT_LT((r.local_goal - guideExit(req.guide, req.p, o.radius)).norm(), 1e-12);
  EXPECT_NEAR(r.local_goal.x(), 3.0, 1e-9);
  EXPECT_NEAR(r.local_goal.y(), std::sqrt(16.0 - 9.0), 1e-9);
  EXPECT_FALSE(r.goal_is_terminal);
}

// A cup open towards the start, right on the straight line to the goal: the straight local goal
// lies in the cup's bottom, and the plans go in and stay. Following the guide they go around.
TEST(Guide, ClosedLoopLeavesTheCupThatTrapsTheStraightLocalGoal) {
  const std::vector<Box> cup = {box(Vec3(0.0, -2.0, 0), Vec3(0.4, 2.0, 3)),     // bottom
                                box(Vec3(-2.5, -2.4, 0), Vec3(0.4, -2.0, 3)),   // arms
                                box(Vec3(-2.5, 2.0, 0), Vec3(0.4, 2.4, 3))};
  const Workspace ws = slab(0, 3);
  const Vec3 start(-1.5, 0, 1.5), goal(5, 0, 1.5);
  PlannerOptions o;
  o.radius = 3.0;
  o.v_max = Vec3::Constant(1.7);
  o.a_max = Vec3::Constant(6.2);
  Planner planner(o);
  auto fly = [&](bool guided, std::vector<Vec3>* flown) {
    PiecewisePolynomial traj;
    Vec3 p = start, v = Vec3::Zero(), a = Vec3::Zero();
    double t = 0.0;
    GuideTracker tracker;
    for (int it = 0; it < 150; ++it) {
      PlanRequest req;
      req.t_in = t;
      req.p = p;
      req.v = v;
      req.a = a;
      req.terminal_goal = goal;
      req.static_boxes = cup;
      req.workspace = ws;
      req.search_budget_s = req.optimizer_budget_s = 0.2;
      if (guided) {
        if (tracker.stale(p, goal, 1, t)) tracker.update(planGuide(cup, ws, o.half_extent, p, goal), goal, 1, t);
        req.guide = tracker.path();
      }
      const PlanResult r = planner.plan(req);
      if (getenv("GUIDE_TEST_TRACE"))
        std::cout << it << " " << p.transpose() << " g " << r.local_goal.transpose() << " "
                  << toString(r.status) << " guide " << req.guide.size() << "\n";
      if (r.status == PlanStatus::kSuccess) traj = r.trajectory;
      if (traj.times.empty()) return false;
      const double t_next = std::min(t + 0.3, traj.endTime());
      for (double s = t; s <= t_next; s += 0.01) flown->push_back(traj.position(s));
      t = t_next;
      p = traj.position(t);
      v = traj.velocity(t);
      a = traj.acceleration(t);
      if ((p - goal).norm() < 0.15 && v.norm() < 1e-3) return true;
    }
    return false;
  };
  std::vector<Vec3> flown;
  ASSERT_TRUE(fly(true, &flown)) << "did not reach the goal; last " << flown.back().transpose();
  for (const Vec3& x : flown) {
    for (const Box& b : cup) EXPECT_FALSE(insideInflated(x, b, o.half_extent)) << x.transpose();
    EXPECT_LE(ws.shrunk(o.half_extent).depthOutside(x, Vec3::Zero()), 1e-6) << x.transpose();
  }
  std::vector<Vec3> straight;
  const bool reached = fly(false, &straight);
  std::cout << "without the guide: " << (reached ? "reached" : "did not reach") << " the goal, "
            << "ending " << (straight.back() - goal).norm() << " m from it\n";
}

}  // namespace
}  // namespace mader
