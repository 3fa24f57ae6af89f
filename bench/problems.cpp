#include "problems.hpp"

#include <cmath>
#include <sstream>

#include "mader_obstacles/fit.hpp"

namespace mader::bench {

const char* toString(Suite s) {
  switch (s) {
    case Suite::kEmpty: return "empty";
    case Suite::kStatic: return "static";
    case Suite::kDynamic: return "dynamic";
    case Suite::kAgents: return "agents";
    case Suite::kMixed: return "mixed";
    case Suite::kCrowd: return "crowd";
  }
  return "unknown";
}

bool parseSuite(const std::string& s, Suite* out) {
  for (Suite x : allSuites()) {
    if (s == toString(x)) {
      *out = x;
      return true;
    }
  }
  return false;
}

const std::vector<Suite>& allSuites() {
  static const std::vector<Suite> v = {Suite::kEmpty, Suite::kStatic, Suite::kDynamic,
                                       Suite::kAgents, Suite::kMixed, Suite::kCrowd};
  return v;
}

namespace {

using Rng = std::mt19937_64;

double uniform(Rng& r, double a, double b) { return std::uniform_real_distribution<double>(a, b)(r); }

Vec3 uniformVec(Rng& r, double a, double b) {
  return Vec3(uniform(r, a, b), uniform(r, a, b), uniform(r, a, b));
}

// Clearance between the own box at p and a box of half-extent h at c (safety-ratio form).
double ratio(const Vec3& p, const Vec3& own, const Vec3& c, const Vec3& h) {
  const Vec3 s = own + h;
  return ((p - c).cwiseAbs().array() / s.array()).maxCoeff();
}

// A committed agent trajectory: a clamped uniform cubic spline from `from` to `to`, rest to
// rest, with `num_pol` intervals over [t0, t0 + duration].
PiecewisePolynomial restToRest(const Vec3& from, const Vec3& to, double t0, double duration,
                               int num_pol) {
  std::vector<Vec3> q;
  const int n = num_pol + 2;
  for (int i = 0; i <= n; ++i) {
    const double s = std::clamp((i - 1.0) / (n - 2.0), 0.0, 1.0);
    q.push_back(from + s * (to - from));
  }
  q[1] = from;
  q[n - 1] = to;
  return ClampedBSpline(t0, duration / num_pol, q).toPiecewise();
}

struct Builder {
  Problem pb;
  Rng rng;
  const PlannerOptions& opt;
  Vec3 start, goal;
  double t_in;

  Builder(unsigned seed, int index, const PlannerOptions& o) : rng(seed * 1000003ull + index), opt(o) {}

  void addTrefoils(int count, double spread) {
    int added = 0;
    for (int attempt = 0; added < count && attempt < 200 * count; ++attempt) {
      sim::Model m;
      sim::Trefoil tr;
      tr.scale = uniform(rng, 0.5, 1.2);
      tr.slower = uniform(rng, 1.0, 2.5) * (uniform(rng, 0, 1) < 0.5 ? -1.0 : 1.0);
      tr.phi = uniform(rng, 0.0, 2.0 * M_PI);
      // Centres spread along the segment start -> local goal so the knots cross the sphere S.
      const Vec3 dir = (goal - start).normalized();
      const double along = uniform(rng, 1.0, opt.radius + 1.0);
      tr.offset = start + along * dir + uniformVec(rng, -spread, spread);
      m.motion = tr;
      m.half_extent = Vec3::Constant(0.4);
      // Keep the start clear for the first second, or no plan can exist.
      bool clear = true;
      for (double t = t_in; t <= t_in + 1.0 && clear; t += 0.01) {
        if (ratio(start, opt.half_extent, m.position(t), m.half_extent) < 1.6) clear = false;
      }
      if (!clear) continue;
      obstacles::FitResult fit = obstacles::fitPrediction(m, t_in - 0.5, 12.0, 120);
      OtherTrajectory ot;
      ot.id = 1000 + added;
      ot.kind = TrajectoryKind::kDynamicObstacle;
      ot.trajectory = fit.trajectory;
      ot.half_extent = fit.inflated_half_extent;
      pb.request.others.push_back(ot);
      verify::MovingBox mb;
      mb.position = [m](double t) { return m.position(t); };
      mb.half_extent = m.half_extent;
      pb.truth.push_back(mb);
      ++added;
    }
  }

  // Pillars: tall thin boxes standing on the ground near the way to the goal.
  void addPillars(int count) {
    int added = 0;
    const Vec3 dir = (goal - start).normalized();
    for (int attempt = 0; added < count && attempt < 200 * count; ++attempt) {
      Box b;
      b.center = start + uniform(rng, 0.5, opt.radius + 1.0) * dir + uniformVec(rng, -2.5, 2.5);
      b.half_extent = Vec3(uniform(rng, 0.15, 0.35), uniform(rng, 0.15, 0.35), 2.5);
      b.center.z() = b.half_extent.z();
      if (addBoxIfClear(b)) ++added;
    }
  }

  // A static box, unless it crowds the start or the goal.
  bool addBoxIfClear(const Box& b) {
    if (ratio(start, opt.half_extent, b.center, b.half_extent) < 1.5) return false;
    if (ratio(goal, opt.half_extent, b.center, b.half_extent) < 1.2) return false;
    pb.request.static_boxes.push_back(b);
    pb.truth.push_back(verify::staticBox(b));
    return true;
  }

  // Other agents' committed plans as agents publish them (clamped cubic splines in their
  // piecewise form, 4-8 intervals, rest to rest): some cross the way ahead of the own agent,
  // some fly between random points around it, some have finished their plan and are at rest.
  // Each keeps the start clear for the first two seconds, so that a plan can exist.
  void addCrowd(int count) {
    const Vec3 dir = (goal - start).normalized();
    const Vec3 side = Vec3(-dir.y(), dir.x(), 0.0).normalized();
    int added = 0;
    for (int attempt = 0; added < count && attempt < 200 * count; ++attempt) {
      const int kind = added % 4;  // 0, 1: crossing; 2: around; 3: at rest
      Vec3 from, to;
      double t0, duration;
      const int num_pol = 4 + static_cast<int>(uniform(rng, 0.0, 5.0));
      if (kind <= 1) {
        const Vec3 mid = start + uniform(rng, 1.0, opt.radius + 1.0) * dir +
                         Vec3(0.0, 0.0, uniform(rng, -0.5, 0.5));
        const double w = uniform(rng, 2.0, 5.0) * (uniform(rng, 0, 1) < 0.5 ? -1.0 : 1.0);
        from = mid - w * side + uniformVec(rng, -0.5, 0.5);
        to = mid + w * side + uniformVec(rng, -0.5, 0.5);
      } else {
        from = start + Vec3(uniform(rng, -7, 7), uniform(rng, -7, 7), uniform(rng, -1, 1));
        to = kind == 2 ? Vec3(from + Vec3(uniform(rng, -5, 5), uniform(rng, -5, 5), uniform(rng, -0.5, 0.5)))
                       : from;
      }
      from.z() = std::max(from.z(), 0.5);
      to.z() = std::max(to.z(), 0.5);
      if (kind == 3) {  // finished: its last plan ended before t_in, it holds its last point
        duration = uniform(rng, 1.0, 3.0);
        t0 = t_in - duration - uniform(rng, 0.1, 2.0);
      } else {
        const double v = uniform(rng, 0.8, 2.0);
        duration = (to - from).norm() / v + 1.0;
        t0 = t_in - uniform(rng, 0.0, 0.6) * duration;
      }
      PiecewisePolynomial traj = restToRest(from, to, t0, duration, num_pol);
      bool clear = true;
      for (double t = t_in; t <= t_in + 2.0 && clear; t += 0.01) {
        if (ratio(start, opt.half_extent, traj.position(t), opt.half_extent) < 1.6) clear = false;
      }
      if (!clear) continue;
      OtherTrajectory ot;
      ot.id = 1 + added;
      ot.kind = TrajectoryKind::kAgent;
      ot.trajectory = traj;
      ot.half_extent = opt.half_extent;
      pb.request.others.push_back(ot);
      pb.truth.push_back(verify::trajectoryBox(traj, opt.half_extent));
      ++added;
    }
  }

  void addStatic(int count) {
    int added = 0;
    for (int attempt = 0; added < count && attempt < 200 * count; ++attempt) {
      Box b;
      const Vec3 dir = (goal - start).normalized();
      b.center = start + uniform(rng, 1.0, opt.radius + 2.0) * dir + uniformVec(rng, -1.5, 1.5);
      b.half_extent = Vec3(uniform(rng, 0.15, 0.5), uniform(rng, 0.15, 0.5), uniform(rng, 0.3, 1.5));
      if (addBoxIfClear(b)) ++added;
    }
  }

  // Other agents on a circle, swapping to the antipodes, the own agent being one of them.
  void addAgents(int count) {
    const double R = opt.radius + uniform(rng, 0.0, 1.0);
    const double theta0 = uniform(rng, 0.0, 2.0 * M_PI);
    const Vec3 centre = start - R * Vec3(std::cos(theta0), std::sin(theta0), 0.0);
    goal = centre - (start - centre);
    int added = 0;
    for (int k = 1; added < count && k <= count + 8; ++k) {
      const double th = theta0 + 2.0 * M_PI * k / (count + 1);
      const Vec3 from = centre + R * Vec3(std::cos(th), std::sin(th), 0.0) +
                        Vec3(0, 0, uniform(rng, -0.3, 0.3));
      const Vec3 to = centre - (from - centre);
      const double v = uniform(rng, 0.8, 1.6);
      const double duration = (to - from).norm() / v + 1.0;
      // Some agents have already been flying for a while.
      const double t0 = t_in - uniform(rng, 0.0, 1.5);
      PiecewisePolynomial traj = restToRest(from, to, t0, duration, 8);
      bool clear = true;
      for (double t = t_in; t <= t_in + 1.0 && clear; t += 0.01) {
        if (ratio(start, opt.half_extent, traj.position(t), opt.half_extent) < 1.6) clear = false;
      }
      if (!clear) continue;
      OtherTrajectory ot;
      ot.id = k;
      ot.kind = TrajectoryKind::kAgent;
      ot.trajectory = traj;
      ot.half_extent = opt.half_extent;
      pb.request.others.push_back(ot);
      pb.truth.push_back(verify::trajectoryBox(traj, opt.half_extent));
      ++added;
    }
  }
};

}  // namespace

Problem makeProblem(Suite suite, unsigned seed, int index, const PlannerOptions& opt) {
  Builder b(seed * 16u + static_cast<unsigned>(suite), index, opt);
  b.t_in = uniform(b.rng, 0.0, 100.0);
  b.start = uniformVec(b.rng, -20.0, 20.0);
  b.start.z() = uniform(b.rng, 1.0, 3.0);
  const double dist = uniform(b.rng, 4.0, 12.0);
  const double az = uniform(b.rng, 0.0, 2.0 * M_PI);
  b.goal = b.start + dist * Vec3(std::cos(az), std::sin(az), uniform(b.rng, -0.1, 0.1));
  PlanRequest& r = b.pb.request;
  r.t_in = b.t_in;
  r.p = b.start;
  // A moderate initial velocity and acceleration, within the limits.
  const double speed = uniform(b.rng, 0.0, 0.5) * opt.v_max.minCoeff();
  r.v = speed * Vec3(std::cos(az + uniform(b.rng, -0.5, 0.5)), std::sin(az + uniform(b.rng, -0.5, 0.5)), 0.0);
  r.a = uniformVec(b.rng, -0.2, 0.2).cwiseProduct(opt.a_max);
  r.search_budget_s = 0.03;
  r.optimizer_budget_s = 0.05;
  // Every problem has a floor at z = 0 (starts are at 1 to 3 m): no walls, no ceiling.
  r.workspace.min.z() = 0.0;
  switch (suite) {
    case Suite::kEmpty: break;
    case Suite::kStatic: b.addStatic(8); break;
    case Suite::kDynamic: b.addTrefoils(10, 1.5); break;
    case Suite::kAgents: b.addAgents(7); break;
    case Suite::kMixed:
      b.addAgents(4);
      b.addStatic(3);
      b.addTrefoils(4, 1.5);
      break;
    case Suite::kCrowd:
      b.addCrowd(16);
      b.addPillars(8);
      b.addTrefoils(12, 2.5);
      break;
  }
  r.terminal_goal = b.goal;
  return b.pb;
}

CheckResult checkPlan(const Problem& pb, const PlanResult& res, const PlannerOptions& opt) {
  CheckResult c;
  const PiecewisePolynomial& tr = res.trajectory;
  if (!tr.validate().empty()) {
    c.why = "invalid trajectory: " + tr.validate();
    return c;
  }
  const double t0 = tr.startTime(), tf = tr.endTime();
  const PlanRequest& r = pb.request;
  if (std::abs(t0 - r.t_in) > 1e-12) {
    c.why = "plan does not start at t_in";
    return c;
  }
  const double e_p = (tr.position(t0) - r.p).norm();
  const double e_v = (tr.velocity(t0) - r.v).norm();
  const double e_a = (tr.acceleration(t0) - r.a).norm();
  if (e_p > 1e-9 || e_v > 1e-9 || e_a > 1e-8) {
    std::ostringstream os;
    os << "start state not matched: " << e_p << " " << e_v << " " << e_a;
    c.why = os.str();
    return c;
  }
  // The velocity and acceleration of the last piece at t_f (one-sided, inside the range).
  const Vec3 v_end = tr.velocity(tf), a_end = tr.acceleration(tf);
  if (v_end.norm() > 1e-9 || a_end.norm() > 1e-8) {
    c.why = "plan does not end at rest";
    return c;
  }
  const verify::LimitReport lim = verify::checkLimits(tr, opt.v_max, opt.a_max, t0, tf);
  if (!lim.error.empty() || !lim.ok) {
    std::ostringstream os;
    os << "limits: " << lim.error << " v ratio " << lim.velocity_ratio << " a ratio "
       << lim.acceleration_ratio;
    c.why = os.str();
    return c;
  }
  const verify::CollisionReport col = verify::checkCollisions(tr, opt.half_extent, pb.truth, t0, tf);
  c.safety_ratio = col.safety_ratio;
  if (!col.error.empty() || col.collision) {
    std::ostringstream os;
    os << "collision: " << col.error << " with " << col.first_collision_index << " at t-t0 "
       << col.first_collision_time - t0 << " ratio " << col.safety_ratio;
    c.why = os.str();
    return c;
  }
  const verify::WorkspaceReport ws = verify::checkWorkspace(
      verify::trajectoryBox(tr, opt.half_extent), r.workspace, t0, tf);
  if (!ws.error.empty() || !ws.inside) {
    std::ostringstream os;
    os << "workspace: " << ws.error << " box passes face " << workspaceFaceName(ws.face) << " by "
       << ws.max_depth << " m at t-t0 " << ws.max_depth_time - t0;
    c.why = os.str();
    return c;
  }
  c.ok = true;
  return c;
}

}  // namespace mader::bench
