// Helpers for the tests of the agent's parts: configurations, straight-line plans, a fake
// planner, peers that hold still, and messages as another agent would send them.
#pragma once

#include <cmath>

#include "fake_transport.hpp"
#include "mader/deconfliction.hpp"
#include "mader/planner.hpp"
#include "mader_agent/agent_config.hpp"
#include "mader_agent/inbox.hpp"

namespace mader::test {

inline agent::AgentConfig agentConfig(int id, const Vec3& start, const Vec3& goal, bool robust = false) {
  agent::AgentConfig c;
  c.id = id;
  c.start = start;
  c.goal = goal;
  c.has_start = c.has_goal = true;
  c.robust = robust;
  if (robust) c.planner.terminal_hold_s = agent::kRobustTerminalHold;
  return c;
}

// p0 at t0 to p1 at t1, at constant velocity.
inline PiecewisePolynomial lineTrajectory(const Vec3& p0, double t0, const Vec3& p1, double t1) {
  PiecewisePolynomial p;
  p.times = {t0, t1};
  Mat34 c = Mat34::Zero();
  c.col(2) = p1 - p0;
  c.col(3) = p0;
  p.coeffs = {c};
  return p;
}

// A planner that flies from the request's start point towards its goal at `speed` for
// `duration` s (or to the goal if nearer). `before` runs inside plan() (a test's way to make
// time pass or messages arrive while the planner works).
struct FakePlanner {
  double speed = 1.0, duration = 1.0;
  PlanStatus status = PlanStatus::kSuccess;
  std::function<void()> before;
  int calls = 0;
  PlanResult operator()(const PlanRequest& r) {
    ++calls;
    if (before) before();
    PlanResult res;
    res.status = status;
    if (status != PlanStatus::kSuccess) return res;
    const Vec3 d = r.terminal_goal - r.p;
    const double reach = std::min(d.norm(), speed * duration);
    const Vec3 end = d.norm() > 1e-9 ? Vec3(r.p + d.normalized() * reach) : r.p;
    res.trajectory = lineTrajectory(r.p, r.t_in, end, r.t_in + duration);
    return res;
  }
};

// A message of agent `id` as it would be received.
inline agent::Received<TrajectorySample> agentMessage(int id, uint64_t seq, bool committed,
                                                        const PiecewisePolynomial& traj,
                                                        uint64_t writer, double half = 0.15) {
  agent::Received<TrajectorySample> r;
  r.msg.id = id;
  r.msg.kind = TrajectoryKind::kAgent;
  r.msg.committed = committed;
  r.msg.seq = seq;
  r.msg.stamp = traj.startTime();
  r.msg.half_extent = Vec3::Constant(half);
  r.msg.traj = traj;
  r.writer = writer;
  return r;
}

}  // namespace mader::test
