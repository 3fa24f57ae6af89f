#include "mader_obstacles/verify.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <utility>

namespace mader::verify {
namespace {

// Checks the window and returns the number of sample intervals n: the samples are
// t_begin + (t_end - t_begin) j / n, j = 0..n (a single sample when t_end == t_begin).
std::string window(double t_begin, double t_end, double step, long long* n) {
  if (!std::isfinite(t_begin) || !std::isfinite(t_end)) return "check window is not finite";
  if (t_end < t_begin) return "check window ends before it begins";
  if (!std::isfinite(step) || !(step > 0.0)) return "check step must be > 0";
  const double intervals = std::ceil((t_end - t_begin) / step);
  if (!(intervals < static_cast<double>(kMaxSamples))) {
    std::ostringstream os;
    os << "check needs more than " << kMaxSamples << " samples; use a larger step";
    return os.str();
  }
  *n = static_cast<long long>(intervals);
  return {};
}

// The sampling window and the own box, shared by the checks: empty when usable.
std::string checkOwn(const MovingBox& own, double t_begin, double t_end, double step,
                     long long* n) {
  if (std::string e = window(t_begin, t_end, step, n); !e.empty()) return e;
  if (!own.position) return "own position function is missing";
  const Vec3& h = own.half_extent;
  if (!h.allFinite() || (h.array() < 0.0).any()) return "own half-extent must be finite and >= 0";
  return {};
}


// The window, after the trajectory.
std::string sampling(const PiecewisePolynomial& traj, double t_begin, double t_end, double step,
                     long long* n) {
  if (std::string e = traj.validate(); !e.empty()) return "trajectory: " + e;
  return window(t_begin, t_end, step, n);
}

double sampleTime(double t_begin, double t_end, long long j, long long n) {
  if (j == n) return t_end;
  return t_begin + (t_end - t_begin) * (static_cast<double>(j) / static_cast<double>(n));
}

// Derivative `deriv` of segment i of traj at u in [0, 1] (a one-sided value at a breakpoint).
Vec3 evalSegment(const PiecewisePolynomial& traj, int i, double u, int deriv) {
  return traj.coeffs[i] * cubicWeights(u, traj.times[i + 1] - traj.times[i], deriv);
}

}  // namespace

MovingBox staticBox(const Box& box) {
  const Vec3 c = box.center;
  return MovingBox{[c](double) { return c; }, box.half_extent};
}

MovingBox trajectoryBox(PiecewisePolynomial traj, const Vec3& half_extent) {
  return MovingBox{[traj = std::move(traj)](double t) { return traj.position(t); }, half_extent};
}

CollisionReport checkCollisions(const PiecewisePolynomial& traj, const Vec3& own_half_extent,
                                const std::vector<MovingBox>& others, double t_begin, double t_end,
                                double step) {
  if (std::string e = traj.validate(); !e.empty()) {
    CollisionReport r;
    r.error = "trajectory: " + e;
    return r;
  }
  return checkCollisions(MovingBox{[&traj](double t) { return traj.position(t); }, own_half_extent},
                         others, t_begin, t_end, step);
}

WorkspaceReport checkWorkspace(const MovingBox& own, const Workspace& workspace, double t_begin,
                               double t_end, double step) {
  WorkspaceReport r;
  long long n = 0;
  if (std::string e = checkOwn(own, t_begin, t_end, step, &n); !e.empty()) {
    r.error = e;
    return r;
  }
  const Vec3& h = own.half_extent;
  if (std::string e = workspace.validate(); !e.empty()) {
    r.error = e;
    return r;
  }
  for (long long j = 0; j <= n; ++j) {
    const double t = sampleTime(t_begin, t_end, j, n);
    const Vec3 c = own.position(t);
    if (!c.allFinite()) {
      r.error = "own position is not finite";
      return r;
    }
    ++r.num_samples;
    r.min_z = std::min(r.min_z, c.z());
    bool out = false;
    for (int k = 0; k < 3; ++k) {
      const double below = workspace.min[k] - (c[k] - h[k]);  // -inf when unbounded
      const double above = (c[k] + h[k]) - workspace.max[k];
      out = out || below > 0.0 || above > 0.0;
      if (std::isfinite(workspace.min[k]) && below > r.max_depth) {
        r.max_depth = below;
        r.max_depth_time = t;
        r.face = 2 * k;
      }
      if (std::isfinite(workspace.max[k]) && above > r.max_depth) {
        r.max_depth = above;
        r.max_depth_time = t;
        r.face = 2 * k + 1;
      }
    }
    if (out) ++r.samples_outside;
  }
  r.inside = r.samples_outside == 0;
  return r;
}

CollisionReport checkCollisions(const MovingBox& own, const std::vector<MovingBox>& others,
                                double t_begin, double t_end, double step) {
  CollisionReport r;
  long long n = 0;
  if (std::string e = checkOwn(own, t_begin, t_end, step, &n); !e.empty()) {
    r.error = e;
    return r;
  }
  const Vec3& own_half_extent = own.half_extent;
  std::vector<Vec3> sums(others.size());
  for (size_t b = 0; b < others.size(); ++b) {
    std::ostringstream os;
    os << "box " << b << ": ";
    if (!others[b].position) {
      r.error = os.str() + "position function is missing";
      return r;
    }
    const Vec3& h = others[b].half_extent;
    if (!h.allFinite() || (h.array() < 0.0).any()) {
      r.error = os.str() + "half-extent must be finite and >= 0";
      return r;
    }
    sums[b] = own_half_extent + h;
    if (!(sums[b].array() > 0.0).all()) {
      r.error = os.str() + "sum of half-extents is 0 on some axis";
      return r;
    }
  }

  r.num_samples = n + 1;
  std::vector<int> open_run(others.size(), -1);  // index into r.overlaps of each box's run
  for (long long j = 0; j <= n; ++j) {
    const double t = sampleTime(t_begin, t_end, j, n);
    const Vec3 pa = own.position(t);
    if (!pa.allFinite()) {
      std::ostringstream os;
      os << "own position is not finite at t = " << t;
      r = CollisionReport{};
      r.error = os.str();
      return r;
    }
    for (size_t b = 0; b < others.size(); ++b) {
      const Vec3 pb = others[b].position(t);
      if (!pb.allFinite()) {
        std::ostringstream os;
        os << "box " << b << ": position is not finite at t = " << t;
        r = CollisionReport{};
        r.error = os.str();
        return r;
      }
      const Vec3 d = (pa - pb).cwiseAbs();
      const double ratio = d.cwiseQuotient(sums[b]).maxCoeff();
      if (ratio < r.safety_ratio) {
        r.safety_ratio = ratio;
        r.safety_ratio_time = t;
        r.safety_ratio_index = static_cast<int>(b);
      }
      const bool overlap = (d.array() < sums[b].array()).all();
      if (overlap && !r.collision) {
        r.collision = true;
        r.first_collision_time = t;
        r.first_collision_index = static_cast<int>(b);
      }
      if (!overlap) {
        open_run[b] = -1;
      } else if (open_run[b] >= 0) {
        r.overlaps[open_run[b]].last_time = t;
      } else {
        open_run[b] = static_cast<int>(r.overlaps.size());
        r.overlaps.push_back(OverlapRun{static_cast<int>(b), t, t});
      }
    }
  }
  return r;
}

LimitReport checkLimits(const PiecewisePolynomial& traj, const Vec3& v_max, const Vec3& a_max,
                        double t_begin, double t_end, double step, double tol) {
  LimitReport r;
  long long n = 0;
  if (std::string e = sampling(traj, t_begin, t_end, step, &n); !e.empty()) {
    r.error = e;
    return r;
  }
  if (!v_max.allFinite() || !(v_max.array() > 0.0).all()) {
    r.error = "v_max must be finite and > 0 on every axis";
    return r;
  }
  if (!a_max.allFinite() || !(a_max.array() > 0.0).all()) {
    r.error = "a_max must be finite and > 0 on every axis";
    return r;
  }
  if (!std::isfinite(tol) || tol < 0.0) {
    r.error = "tolerance must be finite and >= 0";
    return r;
  }

  auto record = [&](double t, const Vec3& v, const Vec3& a) {
    const Vec3 av = v.cwiseAbs(), aa = a.cwiseAbs();
    r.max_velocity = r.max_velocity.cwiseMax(av);
    r.max_acceleration = r.max_acceleration.cwiseMax(aa);
    const double rv = av.cwiseQuotient(v_max).maxCoeff();
    const double ra = aa.cwiseQuotient(a_max).maxCoeff();
    if (std::isnan(r.velocity_ratio_time) || rv > r.velocity_ratio) {
      r.velocity_ratio = rv;
      r.velocity_ratio_time = t;
    }
    if (std::isnan(r.acceleration_ratio_time) || ra > r.acceleration_ratio) {
      r.acceleration_ratio = ra;
      r.acceleration_ratio_time = t;
    }
  };
  for (long long j = 0; j <= n; ++j) {
    const double t = sampleTime(t_begin, t_end, j, n);
    record(t, traj.velocity(t), traj.acceleration(t));
  }
  // Breakpoints in the window, from each side that lies inside [t_0, t_m].
  const int m = traj.numSegments();
  for (int i = 0; i <= m; ++i) {
    const double t = traj.times[i];
    if (t < t_begin || t > t_end) continue;
    if (i > 0) record(t, evalSegment(traj, i - 1, 1.0, 1), evalSegment(traj, i - 1, 1.0, 2));
    if (i < m) record(t, evalSegment(traj, i, 0.0, 1), evalSegment(traj, i, 0.0, 2));
  }
  if (!r.max_velocity.allFinite() || !r.max_acceleration.allFinite()) {
    r = LimitReport{};
    r.error = "trajectory derivative is not finite";
    return r;
  }
  r.ok = r.velocity_ratio <= 1.0 + tol && r.acceleration_ratio <= 1.0 + tol;
  return r;
}

}  // namespace mader::verify
