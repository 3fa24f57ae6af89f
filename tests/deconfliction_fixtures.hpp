// Fixtures of the deconfliction tests (deconfliction_test, delay_check_test): another agent's
// trajectory that holds a point, and a plan made from an empty snapshot.
#pragma once

#include "mader/deconfliction.hpp"
#include "mader/planner.hpp"
#include "plan_util.hpp"

namespace mader::test {

inline StoredTrajectory agentAt(int id, const Vec3& p, double t0, uint64_t seq = 1, bool committed = true) {
  StoredTrajectory s;
  s.id = id;
  s.kind = TrajectoryKind::kAgent;
  s.committed = committed;
  s.seq = seq;
  s.stamp = t0;
  s.half_extent = Vec3::Constant(0.15);
  s.traj = holdTrajectory(p, t0, 1.0);
  return s;
}

// A plan from (0, 0, 1) towards (6, 0, 1) made from an empty snapshot.
inline PlanResult makePlan() {
  PlannerOptions o;
  Planner planner(o);
  return planner.plan(restRequest(5.0, Vec3(0, 0, 1), Vec3(6, 0, 1), 0.5));
}

}  // namespace mader::test
