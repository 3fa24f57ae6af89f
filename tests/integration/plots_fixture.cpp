// Writes a small synthetic run folder, OUT/run.jsonl (through RunLogWriter): 2 agents crossing
// (they overlap near t = 1.5), a trefoil, a static box, stats records, an end record with the
// window [0, 3] s. The plots test (tests/integration/plots_run.sh) runs mader-plots and
// launcher/mader_launch/draw.py on it and reads its run.mcap back with @mcap/core.
//   plots_fixture OUT
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "mader_monitor/run_log.hpp"
#include "test_util.hpp"
#include "mader_scenario/scenario.hpp"

using namespace mader;
using namespace mader::monitor;

using mader::test::line;

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: plots_fixture OUT\n");
    return 2;
  }
  const std::filesystem::path out = argv[1];
  std::filesystem::create_directories(out);
  scenario::Scenario s;
  s.name = "plots-fixture";
  for (int i = 0; i < 2; ++i) {
    scenario::AgentSpec a;
    a.id = i;
    a.start = Vec3(i == 0 ? -3.0 : 3.0, 0.0, 1.0);
    a.goal = Vec3(i == 0 ? 3.0 : -3.0, 0.0, 1.0);
    a.half_extent = Vec3::Constant(0.2);
    a.v_max = Vec3(2.5, 2.5, 1.0);
    a.a_max = Vec3(5, 5, 5);
    s.agents.push_back(a);
  }
  scenario::ObstacleSpec knot;
  knot.id = 0;
  sim::Trefoil tf;
  tf.offset = Vec3(0, 4, 1);
  knot.model = sim::Model{tf, Vec3::Constant(0.4)};
  s.dynamic_obstacles = {knot};
  scenario::ObstacleSpec box;
  box.id = 1;
  box.model = sim::Model{sim::Static{Vec3(0, -3, 1)}, Vec3(0.3, 0.3, 1.0)};
  s.static_obstacles = {box};

  std::ofstream f(out / "run.jsonl");
  HeaderRecord h;
  h.writer = "plots_fixture";
  h.rate = 1.0;
  h.timeout = 10.0;
  h.epoch = 1.7e9;
  RunLogWriter w(f, h);
  w.writeScenario({s, scenario::toYaml(s)});
  // Each agent flies at 2 m/s toward the other from t = 0 to t = 3 (crossing at t = 1.5).
  for (int i = 0; i < 2; ++i) {
    TrajectoryRecord t;
    t.id = i;
    t.seq = 0;
    t.stamp = 0.0;
    t.recv = 0.0;
    t.half_extent = s.agents[i].half_extent;
    t.traj = line(0.0, 3.0, s.agents[i].start, Vec3(i == 0 ? 2.0 : -2.0, 0.0, 0.0));
    w.writeTrajectory(t);
  }
  for (int k = 0; k < 30; ++k) {
    for (int i = 0; i < 2; ++i) {
      StatsRecord st;
      st.id = i;
      st.iteration = k;
      st.t = 0.1 * k + 0.05 * i;
      st.search_ms = 1.0;
      st.opt_ms = 2.0 + k % 5;
      st.check_ms = 0.5;
      st.total_ms = 4.0 + k % 5 + i;
      st.cpu_ms = st.total_ms;
      st.delta_t = 0.08;
      st.outcome = k % 7 == 3 ? "deadline" : "committed";
      w.writeStats(st);
    }
  }
  EndRecord e;
  e.t_start = 0.0;
  e.t = 3.0;
  e.reason = EndReason::kTimeout;
  e.agent_trajectories = 2;
  w.writeEnd(e);
  f.close();
  if (!f) {
    std::fprintf(stderr, "plots_fixture: cannot write %s\n", (out / "run.jsonl").c_str());
    return 1;
  }
  return 0;
}
