// Uses the installed library: options with their validation, one plan in free space, the plan
// encoded as a wire trajectory and decoded again, a fault spec read and written back. Exits 0 when all of it works.
#include <cmath>
#include <cstdio>

#include "mader/planner.hpp"
#include "mader/statistics.hpp"
#include "mader_dds/wire.hpp"
#include "mader_sim/fault_shim.hpp"

int main() {
  mader::PlannerOptions opt;
  if (const std::string e = opt.validate(); !e.empty()) {
    std::fprintf(stderr, "default options rejected: %s\n", e.c_str());
    return 1;
  }
  mader::PlannerOptions bad = opt;
  bad.num_pol = 1;
  if (bad.validate().empty()) {
    std::fprintf(stderr, "num_pol 1 accepted\n");
    return 1;
  }

  mader::PlanRequest req;
  req.p = mader::Vec3(0.0, 0.0, 1.0);
  req.terminal_goal = mader::Vec3(2.0, 0.0, 1.0);
  req.search_budget_s = 0.5;
  req.optimizer_budget_s = 0.5;
  mader::Planner planner(opt);
  const mader::PlanResult res = planner.plan(req);
  if (res.status != mader::PlanStatus::kSuccess) {
    std::fprintf(stderr, "plan: %s: %s\n", mader::toString(res.status), res.message.c_str());
    return 1;
  }
  const mader::Vec3 start = res.trajectory.position(res.trajectory.startTime());
  if ((start - req.p).norm() > 1e-9) {
    std::fprintf(stderr, "the plan does not start at p\n");
    return 1;
  }

  mader::TrajectorySample m;
  m.id = 7;
  m.seq = 1;
  m.stamp = 0.0;
  m.half_extent = opt.half_extent;
  m.traj = res.trajectory;
  mader::dds::TrajectoryEncoder encoder;
  const mader_msgs_Trajectory& wire = encoder.encode(m);
  mader::TrajectorySample back;
  if (const mader::Reject r = mader::dds::decode(wire, &back);
      r != mader::Reject::kNone) {
    std::fprintf(stderr, "decode: %s\n", mader::toString(r));
    return 1;
  }
  if (back.id != 7 || back.traj.times != m.traj.times) {
    std::fprintf(stderr, "the trajectory did not come back\n");
    return 1;
  }
  mader::sim::FaultSpec spec;
  if (const std::string e = mader::sim::parseFaultSpec("delay=100ms,loss=0.1", &spec);
      !e.empty() || mader::sim::formatFaultSpec(spec) != "delay=100ms,loss=0.1") {
    std::fprintf(stderr, "fault spec: %s\n", e.c_str());
    return 1;
  }
  const double median = mader::quantile(m.traj.times, 0.5);
  std::printf("planned %d segments over [%.3f, %.3f] s, median breakpoint %.3f s, end %.3f m\n",
              m.traj.numSegments(), m.traj.startTime(), m.traj.endTime(), median,
              res.trajectory.position(res.trajectory.endTime()).x());
  return std::isfinite(median) ? 0 : 1;
}
