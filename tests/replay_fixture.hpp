// A small synthetic run log for the replay tests (tests/replay_test.cpp and the browser test's
// tests/integration/replay_fixture_main.cpp): written with RunLogWriter, no DDS.
//
// Window [0, 10] s. Three agents with 0.15 m boxes at z = 1, each flying one smoothstep cubic
// p(t) = start + (goal - start)(3u^2 - 2u^3), u = (t - ta) / (tb - ta), between holds:
//   agent 0: (-4, 0, 1) -> (4, 0, 1) on [1, 7], committed at stamp 0 (seq 0) and again, the same
//            curve restricted to [3, 7], at stamp 3 (seq 1);
//   agent 1: (0, -4, 1) -> (0, 4, 1) on [1, 7], committed at stamp 0.5: it meets agent 0 at the
//            origin at t = 4 (a collision);
//   agent 2: (-4, 3, 1) -> (4, 3, 1) on [0.5, 8], committed at stamp 0; in robust mode a
//            candidate (the curve restricted to [2, 8]) at stamp 2 (seq 1), committed at stamp
//            2.1 (seq 2).
// Every commit is logged twice (the republished copy). A trefoil (id 0) high above them, a
// pillar (id 1000) at (3, -3, 2), and a workspace [-6, 6] x [-6, 6] x [0, 5].
#pragma once

#include <algorithm>
#include <ostream>

#include "mader_monitor/run_log.hpp"

namespace mader::test {

struct ReplayFixtureAgent {
  Vec3 start, goal;
  double ta, tb;
};

inline ReplayFixtureAgent replayFixtureAgent(int i) {
  switch (i) {
    case 0:
      return {Vec3(-4, 0, 1), Vec3(4, 0, 1), 1.0, 7.0};
    case 1:
      return {Vec3(0, -4, 1), Vec3(0, 4, 1), 1.0, 7.0};
    default:
      return {Vec3(-4, 3, 1), Vec3(4, 3, 1), 0.5, 8.0};
  }
}

// The closed form of agent i's flight at t.
inline Vec3 replayFixturePosition(int i, double t) {
  const ReplayFixtureAgent a = replayFixtureAgent(i);
  const double u = std::min(1.0, std::max(0.0, (t - a.ta) / (a.tb - a.ta)));
  return a.start + (a.goal - a.start) * (3 * u * u - 2 * u * u * u);
}

inline PiecewisePolynomial replayFixtureCurve(int i) {
  const ReplayFixtureAgent a = replayFixtureAgent(i);
  const Vec3 d = a.goal - a.start;
  PiecewisePolynomial pp;
  pp.times = {a.ta, a.tb};
  Mat34 c;
  c.col(0) = -2.0 * d;
  c.col(1) = 3.0 * d;
  c.col(2) = Vec3::Zero();
  c.col(3) = a.start;
  pp.coeffs = {c};
  return pp;
}

inline sim::Model replayFixtureTrefoil() {
  sim::Trefoil tf;
  tf.scale = 0.3;
  tf.slower = 2.0;
  tf.phi = 0.5;
  tf.offset = Vec3(-3, -3, 4);
  return sim::Model{tf, Vec3::Constant(0.4)};
}

inline scenario::Scenario replayFixtureScenario() {
  scenario::Scenario s;
  s.name = "replay fixture";
  s.seed = 7;
  s.timeout = 20.0;
  for (int i = 0; i < 3; ++i) {
    scenario::AgentSpec a;
    a.id = i;
    a.start = replayFixtureAgent(i).start;
    a.goal = replayFixtureAgent(i).goal;
    s.agents.push_back(a);
  }
  scenario::ObstacleSpec tre;
  tre.id = 0;
  tre.model = replayFixtureTrefoil();
  scenario::ObstacleSpec pillar;
  pillar.id = 1000;
  pillar.model = sim::Model{sim::Static{Vec3(3, -3, 2)}, Vec3(0.2, 0.2, 2.0)};
  s.dynamic_obstacles = {tre};
  s.static_obstacles = {pillar};
  s.workspace.min = Vec3(-6, -6, 0);
  s.workspace.max = Vec3(6, 6, 5);
  return s;
}

// Writes the log; robust adds agent 2's candidate and robust-mode stats.
inline void writeReplayFixture(std::ostream& out, bool robust, bool with_end = true) {
  using namespace monitor;
  HeaderRecord h;
  h.writer = "replay_fixture";
  h.timeout = 20.0;
  h.epoch = 1700000000.0;
  RunLogWriter w(out, h);
  const scenario::Scenario sc = replayFixtureScenario();
  w.writeScenario(ScenarioRecord{sc, scenario::toYaml(sc)});
  auto traj = [&](int id, std::uint64_t seq, double stamp, bool committed,
                  const PiecewisePolynomial& pp) {
    TrajectoryRecord r;
    r.id = id;
    r.seq = seq;
    r.stamp = stamp;
    r.committed = committed;
    r.half_extent = sc.agents[static_cast<size_t>(id)].half_extent;
    r.traj = pp;
    for (double recv : {stamp + 0.01, stamp + 0.1}) {  // the republished copy
      r.recv = recv;
      w.writeTrajectory(r);
    }
  };
  traj(0, 0, 0.0, true, replayFixtureCurve(0));
  traj(2, 0, 0.0, true, replayFixtureCurve(2));
  traj(1, 0, 0.5, true, replayFixtureCurve(1));
  if (robust) traj(2, 1, 2.0, false, replayFixtureCurve(2).restricted(2.0, 8.0));
  if (robust) traj(2, 2, 2.1, true, replayFixtureCurve(2).restricted(2.0, 8.0));
  traj(0, 1, 3.0, true, replayFixtureCurve(0).restricted(3.0, 7.0));
  for (int i = 0; i < 3; ++i) {
    StatsRecord st;
    st.id = i;
    st.t = 0.1 * i;
    st.search_ms = 1.0;
    st.opt_ms = 2.0;
    st.check_ms = 0.5;
    st.total_ms = 4.0;
    st.cpu_ms = 3.5;
    st.delta_t = 0.1;
    st.outcome = "committed";
    st.mode = robust ? PlannerMode::kRobust : PlannerMode::kMader;
    w.writeStats(st);
  }
  for (int k = 0; k <= 1000; k += 50) {
    ObstacleTruthRecord o;
    o.id = 0;
    o.t = k * 0.01;
    o.p = sc.dynamic_obstacles[0].model.position(o.t);
    o.half_extent = sc.dynamic_obstacles[0].model.half_extent;
    w.writeObstacleTruth(o);
  }
  if (with_end) {
    EndRecord e;
    e.t_start = 0.0;
    e.t = 10.0;
    e.reason = EndReason::kAllAtGoal;
    e.agent_trajectories = robust ? 12 : 8;
    w.writeEnd(e);
  }
  w.flush();
}

}  // namespace mader::test
