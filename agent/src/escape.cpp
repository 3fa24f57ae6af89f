#include "mader/escape.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "mader/bspline.hpp"

namespace mader {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// max |f| over u in [ua, ub] of the quadratic f(u) = A u^2 + B u + C.
double maxAbsQuadratic(double A, double B, double C, double ua, double ub) {
  auto f = [&](double u) { return std::abs((A * u + B) * u + C); };
  double m = std::max(f(ua), f(ub));
  if (A != 0.0) {
    const double u = -B / (2.0 * A);
    if (u > ua && u < ub) m = std::max(m, f(u));
  }
  return m;
}

}  // namespace

Vec3 maxAxisSpeed(const PiecewisePolynomial& traj, double t0, double t1) {
  Vec3 m = Vec3::Zero();
  if (!(t0 <= traj.endTime()) || !(t1 >= traj.startTime())) return m;
  const int first = traj.segmentAt(t0), last = traj.segmentAt(t1);
  for (int i = first; i <= last; ++i) {
    const double a = traj.times[i], b = traj.times[i + 1];
    const double lo = std::max(a, t0), hi = std::min(b, t1);
    if (!(lo <= hi)) continue;
    const double h = b - a;
    const double ua = (lo - a) / h, ub = (hi - a) / h;
    const Mat34& c = traj.coeffs[i];
    for (int k = 0; k < 3; ++k) {
      // d/dt (a u^3 + b u^2 + c u + d) = (3 a u^2 + 2 b u + c) / h
      m[k] = std::max(m[k], maxAbsQuadratic(3.0 * c(k, 0), 2.0 * c(k, 1), c(k, 2), ua, ub) / h);
    }
  }
  return m;
}

Vec3 maxAxisAcceleration(const PiecewisePolynomial& traj) {
  Vec3 m = Vec3::Zero();
  for (int i = 0; i < traj.numSegments(); ++i) {
    const double h = traj.times[i + 1] - traj.times[i];
    const Mat34& c = traj.coeffs[i];
    for (int k = 0; k < 3; ++k) {
      // (6 a u + 2 b) / h^2, linear in u: the extremes are at the ends.
      const double a0 = std::abs(2.0 * c(k, 1)), a1 = std::abs(6.0 * c(k, 0) + 2.0 * c(k, 1));
      m[k] = std::max(m[k], std::max(a0, a1) / (h * h));
    }
  }
  return m;
}

SampledWorld::SampledWorld(const std::vector<OtherTrajectory>& others,
                           const std::vector<Box>& boxes, double t0, double t1, double step)
    : t0_(t0), t1_(std::max(t0, t1)), step_(step) {
  samples_ = static_cast<int>(std::ceil((t1_ - t0_) / step_ - 1e-9)) + 1;
  objects_.reserve(others.size() + boxes.size());
  for (const OtherTrajectory& o : others) {
    Object ob;
    ob.kind = o.kind;
    ob.half_extent = o.half_extent;
    const double t_last = t0_ + (samples_ - 1) * step_;
    if (maxAxisSpeed(o.trajectory, t0_ - step_, t_last + step_).isZero()) {
      ob.at = o.trajectory.position(t0_);
      ob.speed = Points3::Zero(3, 1);
    } else {
      ob.at.resize(3, samples_);
      ob.speed.resize(3, samples_);
      ob.trajectory = o.trajectory;
      for (int s = 0; s < samples_; ++s) {
        const double t = t0_ + s * step_;
        ob.at.col(s) = o.trajectory.position(t);
        ob.speed.col(s) = maxAxisSpeed(o.trajectory, t - 0.5 * step_, t + 0.5 * step_);
      }
    }
    if (o.kind == TrajectoryKind::kDynamicObstacle) {
      prediction_end_ = std::min(prediction_end_, o.trajectory.endTime());
    }
    objects_.push_back(std::move(ob));
  }
  for (const Box& b : boxes) {
    Object ob;
    ob.kind = TrajectoryKind::kDynamicObstacle;  // unused for boxes
    ob.is_box = true;
    ob.half_extent = b.half_extent;
    ob.speed = Points3::Zero(3, 1);
    ob.at = b.center;
    objects_.push_back(std::move(ob));
  }
}

double SampledWorld::refine(const PiecewisePolynomial& traj, const Vec3& he, const Object& ob,
                            double a, double b, int depth) {
  const double m = 0.5 * (a + b), w = 0.5 * (b - a);
  const bool moves = ob.trajectory.numSegments() > 0;
  const Vec3 growth = (maxAxisSpeed(traj, a, b) +
                       (moves ? maxAxisSpeed(ob.trajectory, a, b) : Vec3(Vec3::Zero()))) * w;
  const Vec3 size = he + ob.half_extent;
  const Vec3 d = (traj.position(m) - (moves ? ob.trajectory.position(m) : Vec3(ob.at.col(0))))
                     .cwiseAbs();
  if ((d.array() >= (size + growth).array()).any()) return kInf;  // clear over [a, b]
  // Overlapping at m, or as close as the tolerance: a possible contact from a on.
  if ((d.array() < size.array()).all() || growth.maxCoeff() <= kRefineTolerance || depth >= 16) {
    return a;
  }
  const double left = refine(traj, he, ob, a, m, depth + 1);
  return left < kInf ? left : refine(traj, he, ob, m, b, depth + 1);
}

SampledWorld::Hit SampledWorld::firstHit(const PiecewisePolynomial& traj, const Vec3& he,
                                         const Workspace& ws) const {
  Hit hit;
  // Positions at the samples, and speed bounds over the half step either side of each.
  Points3 own(3, samples_), own_speed(3, samples_);
  for (int s = 0; s < samples_; ++s) {
    const double t = t0_ + s * step_;
    own.col(s) = traj.position(t);
    own_speed.col(s) = maxAxisSpeed(traj, t - 0.5 * step_, t + 0.5 * step_);
  }
  // Workspace: the box must stay inside it shrunk by how far it can move in half a step.
  for (int s = 0; s < samples_; ++s) {
    if (!ws.containsBox(own.col(s), he + own_speed.col(s) * (0.5 * step_))) {
      hit.workspace = std::max(t0_, t0_ + (s - 0.5) * step_);
      break;
    }
  }
  for (const Object& ob : objects_) {
    double* first = ob.is_box ? &hit.box
                    : ob.kind == TrajectoryKind::kAgent ? &hit.agent
                                                               : &hit.obstacle;
    const Vec3 size = he + ob.half_extent;
    const bool fixed = ob.at.cols() == 1;
    for (int s = 0; s < samples_; ++s) {
      const Vec3 reach =
          size + (own_speed.col(s) + ob.speed.col(fixed ? 0 : s)) * (0.5 * step_);
      // Sample s vouches for [t_s - step / 2, t_s + step / 2]: a contact there is reported
      // at the start of that span.
      const double t = std::max(t0_, t0_ + (s - 0.5) * step_);
      if (t >= *first) break;  // an earlier hit of this kind is already known
      const Vec3 d = own.col(s) - ob.at.col(fixed ? 0 : s);
      if ((d.cwiseAbs().array() < reach.array()).all()) {
        const double t_end = std::min(t1_, t0_ + (s + 0.5) * step_);
        const double at = t_end > t ? refine(traj, he, ob, t, t_end, 0) : t;
        if (at < kInf) {
          *first = at;
          break;
        }
      }
    }
  }
  return hit;
}

std::string EscapeOptions::validate() const {
  if (num_pol < 3 || num_pol > 20) return "escape num_pol must be in [3, 20]";
  if (!v_max.allFinite() || (v_max.array() <= 0).any()) return "escape v_max must be positive";
  if (!a_max.allFinite() || (a_max.array() <= 0).any()) return "escape a_max must be positive";
  if (!half_extent.allFinite() || (half_extent.array() < 0).any()) {
    return "escape half_extent must be finite and non-negative";
  }
  for (double d : distances)
    if (!std::isfinite(d) || d <= 0.0 || d > 100.0) return "escape distances must be in (0, 100] m";
  if (!std::isfinite(step) || step < 1e-3 || step > 0.5) return "escape step must be in [1e-3, 0.5] s";
  if (!std::isfinite(lookahead) || lookahead <= 0.0 || lookahead > 60.0) {
    return "escape lookahead must be in (0, 60] s";
  }
  return {};
}

namespace {

using Candidates = std::vector<std::pair<Vec3, PiecewisePolynomial>>;  // (target, trajectory)

// The first problem of the request and options, or "".
std::string invalidRequest(const EscapeRequest& r, const EscapeOptions& o) {
  std::string err = o.validate();
  if (err.empty() && (!std::isfinite(r.t_in) || !r.p.allFinite() || !r.v.allFinite() ||
                      !r.a.allFinite() || !r.goal.allFinite())) {
    err = "escape: start state, time and goal must be finite";
  }
  if (err.empty()) err = r.workspace.validate();
  if (err.empty() && (r.others.size() > 10000 || r.static_boxes.size() > 100000)) {
    err = "escape: too many objects";
  }
  for (size_t i = 0; err.empty() && i < r.others.size(); ++i) {
    err = r.others[i].trajectory.validate();
    if (err.empty() && (!r.others[i].half_extent.allFinite() ||
                        (r.others[i].half_extent.array() < 0).any())) {
      err = "bad half-extent";
    }
    if (!err.empty()) err = "escape: others[" + std::to_string(i) + "]: " + err;
  }
  return err;
}

// Candidates: a clamped spline whose first three control points give the start state and
// whose others all sit on the target (so it ends at rest there), for the smallest knot
// spacing on a ladder that meets the limits. Targets: where it stops soonest, and points at
// the given distances from there in 26 directions and towards the goal.
class CandidateMaker {
 public:
  CandidateMaker(const EscapeRequest& r, const EscapeOptions& o) : r_(r), o_(o) {
    const double dt_max = o.lookahead / o.num_pol;
    for (double dt = 0.05; dt <= dt_max + 1e-9; dt *= 1.2) ladder_.push_back(dt);
    if (ladder_.empty()) ladder_.push_back(dt_max);
  }
  // The stop (its target is q2 of the spacing used: the spline then brakes over its first
  // intervals and rests) into *cands when some spacing meets the limits; returns its target
  // (the start when none does).
  Vec3 addStop(Candidates* cands) const {
    for (double dt : ladder_) {
      Vec3 q0, q1, q2;
      initialControlPoints(r_.p, r_.v, r_.a, dt, &q0, &q1, &q2);
      PiecewisePolynomial t = make(q2, dt);
      if (feasible(t)) {
        cands->emplace_back(q2, std::move(t));
        return q2;
      }
    }
    return r_.p;
  }
  // The candidate to target into *cands; false when no spacing meets the limits.
  bool add(const Vec3& target, Candidates* cands) const {
    for (double dt : ladder_) {
      PiecewisePolynomial t = make(target, dt);
      if (feasible(t)) {
        cands->emplace_back(target, std::move(t));
        return true;
      }
    }
    return false;
  }

 private:
  PiecewisePolynomial make(const Vec3& target, double dt) const {
    const int M = o_.num_pol;
    std::vector<Vec3> q(M + 3);
    initialControlPoints(r_.p, r_.v, r_.a, dt, &q[0], &q[1], &q[2]);
    for (int i = 3; i < M + 3; ++i) q[i] = target;
    return ClampedBSpline(r_.t_in, dt, std::move(q)).toPiecewise();
  }
  bool feasible(const PiecewisePolynomial& t) const {
    const Vec3 v = maxAxisSpeed(t, t.startTime(), t.endTime());
    const Vec3 a = maxAxisAcceleration(t);
    return (v.array() <= o_.v_max.array() * (1 + 1e-9)).all() &&
           (a.array() <= o_.a_max.array() * (1 + 1e-9)).all();
  }

  const EscapeRequest& r_;
  const EscapeOptions& o_;
  std::vector<double> ladder_;
};

Candidates makeCandidates(const EscapeRequest& r, const EscapeOptions& o, EscapeResult* res) {
  const CandidateMaker maker(r, o);
  Candidates cands;
  const Vec3 stop = maker.addStop(&cands);
  std::vector<Vec3> dirs;
  for (int x = -1; x <= 1; ++x)
    for (int y = -1; y <= 1; ++y)
      for (int z = -1; z <= 1; ++z)
        if (x || y || z) dirs.push_back(Vec3(x, y, z).normalized());
  if ((r.goal - stop).norm() > 1e-6) dirs.push_back((r.goal - stop).normalized());
  for (const Vec3& u : dirs) {
    for (double dist : o.distances) {
      Vec3 target = stop + dist * u;
      if (!r.workspace.containsBox(target, o.half_extent)) continue;
      ++res->candidates;
      if (!maker.add(target, &cands)) ++res->infeasible;
    }
  }
  res->candidates += 1;  // the stop
  return cands;
}

// The best candidate (-1: none) against one sampled world for all of them, long enough that
// every agent and every candidate has come to rest by its end (both hold still from there
// on): clear of agents, boxes and the workspace bounds, then clear of the dynamic obstacles
// the longest (to a bucket), then nearest the goal. Its clear time into *best_clear.
int chooseCandidate(const EscapeRequest& r, const EscapeOptions& o, const Candidates& cands,
                    EscapeResult* res, double* best_clear) {
  double t_end = r.t_in + o.lookahead;
  for (const auto& c : cands) t_end = std::max(t_end, c.second.endTime());
  for (const OtherTrajectory& ot : r.others) {
    if (ot.kind == TrajectoryKind::kAgent) {
      t_end = std::max(t_end, std::min(ot.trajectory.endTime(), r.t_in + 60.0));
    }
  }
  const SampledWorld world(r.others, r.static_boxes, r.t_in, t_end + o.step, o.step);
  res->horizon = std::min(r.t_in + o.lookahead, world.predictionEnd());
  const double bucket = 0.25;  // clear times this close are equally good
  double best_dist = kInf;
  *best_clear = -kInf;
  int best = -1;
  for (size_t i = 0; i < cands.size(); ++i) {
    const SampledWorld::Hit h = world.firstHit(cands[i].second, o.half_extent, r.workspace);
    if (h.agent < kInf) {
      ++res->agent_rejected;
      continue;
    }
    if (h.box < kInf) {
      ++res->box_rejected;
      continue;
    }
    if (h.workspace < kInf) {
      ++res->workspace_rejected;
      continue;
    }
    const double clear = std::min(h.obstacle, res->horizon);
    const double dist = (cands[i].first - r.goal).norm();
    const double cb = std::floor((clear - r.t_in) / bucket);
    const double bb = std::floor((*best_clear - r.t_in) / bucket);
    if (best < 0 || cb > bb || (cb == bb && dist < best_dist)) {
      best = static_cast<int>(i);
      *best_clear = clear;
      best_dist = dist;
    }
  }
  return best;
}

}  // namespace

EscapeResult planEscape(const EscapeRequest& r, const EscapeOptions& o) {
  using Clock = std::chrono::steady_clock;
  const auto w0 = Clock::now();
  EscapeResult res;
  res.message = invalidRequest(r, o);
  if (!res.message.empty()) return res;
  Candidates cands = makeCandidates(r, o, &res);
  if (cands.empty()) {
    res.message = "escape: no candidate meets the limits";
    res.ms = std::chrono::duration<double, std::milli>(Clock::now() - w0).count();
    return res;
  }
  double best_clear = 0.0;
  const int best = chooseCandidate(r, o, cands, &res, &best_clear);
  res.ms = std::chrono::duration<double, std::milli>(Clock::now() - w0).count();
  if (best < 0) {
    res.message = "escape: every candidate meets an agent, a static box or the workspace bounds";
    return res;
  }
  res.found = true;
  res.target = cands[best].first;
  res.trajectory = std::move(cands[best].second);
  res.clear_until = best_clear;
  return res;
}

}  // namespace mader
