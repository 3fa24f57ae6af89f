// The run log: a written log reads back to the same scenario, flown paths (to the bit), states,
// stats and end record, so the metrics can be recomputed offline; malformed lines are counted
// and skipped with their line number and a reason that names the field; a log without a header,
// of another schema or of a newer version is refused. Every enum has one spelling.
#include "mader_monitor/run_log.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "mader_dds/wire.hpp"
#include "test_util.hpp"

namespace mader::monitor {
namespace {

using test::makeRng;
using test::randomHermite;
using test::testCount;
using test::uniform;

scenario::Scenario sampleScenario() {
  scenario::Scenario s;
  s.name = "swap \xe2\x80\x94 test";
  s.seed = 42;
  s.goal_radius = 0.15;
  s.timeout = 30.0;
  for (int i = 0; i < 3; ++i) {
    scenario::AgentSpec a;
    a.id = 10 + i;
    a.start = Vec3(std::cos(i * 2.1), std::sin(i * 2.1), 1.0) * 4.0;
    a.goal = -a.start;
    a.goal.z() = 1.0 / 3.0;
    a.half_extent = Vec3(0.15, 0.15, 0.1 + i * 0.01);
    a.v_max = Vec3(1.7, 1.7, 1.1);
    a.a_max = Vec3(6.2, 6.2, 9.6);
    s.agents.push_back(a);
  }
  scenario::ObstacleSpec tre;
  tre.id = 0;
  sim::Trefoil tf;
  tf.scale = 0.7;
  tf.slower = -1.3;
  tf.phi = 0.1;
  tf.offset = Vec3(1.0 / 7.0, 2, 1);
  tre.model = sim::Model{tf, Vec3::Constant(0.4)};
  scenario::ObstacleSpec ud;
  ud.id = 1;
  ud.model = sim::Model{sim::UpDown{Vec3(3, 0, 1), 0.5, 4.0, 0.3}, Vec3(0.2, 0.2, 2)};
  scenario::ObstacleSpec pillar;
  pillar.id = 2;
  pillar.model = sim::Model{sim::Static{Vec3(-1, -1, 2)}, Vec3(0.2, 0.2, 2.0)};
  s.dynamic_obstacles = {tre, ud};
  s.static_obstacles = {pillar};
  s.octomap_file = "map.bt";
  s.octomap_resolution = 0.05;
  return s;
}

void expectSameScenario(const scenario::Scenario& a, const scenario::Scenario& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.seed, b.seed);
  EXPECT_EQ(a.goal_radius, b.goal_radius);
  EXPECT_EQ(a.timeout, b.timeout);
  EXPECT_EQ(a.octomap_file, b.octomap_file);
  EXPECT_EQ(a.octomap_resolution, b.octomap_resolution);
  ASSERT_EQ(a.agents.size(), b.agents.size());
  for (size_t i = 0; i < a.agents.size(); ++i) {
    EXPECT_EQ(a.agents[i].id, b.agents[i].id);
    EXPECT_EQ(a.agents[i].start, b.agents[i].start);
    EXPECT_EQ(a.agents[i].goal, b.agents[i].goal);
    EXPECT_EQ(a.agents[i].half_extent, b.agents[i].half_extent);
    EXPECT_EQ(a.agents[i].v_max, b.agents[i].v_max);
    EXPECT_EQ(a.agents[i].a_max, b.agents[i].a_max);
  }
  for (const auto& [x, y] : {std::make_pair(&a.dynamic_obstacles, &b.dynamic_obstacles),
                             std::make_pair(&a.static_obstacles, &b.static_obstacles)}) {
    ASSERT_EQ(x->size(), y->size());
    for (size_t i = 0; i < x->size(); ++i) {
      EXPECT_EQ((*x)[i].id, (*y)[i].id);
      EXPECT_EQ((*x)[i].model.motion.index(), (*y)[i].model.motion.index());
      EXPECT_EQ((*x)[i].model.half_extent, (*y)[i].model.half_extent);
      for (double t = -3.0; t < 3.0; t += 0.37) {
        EXPECT_EQ((*x)[i].model.position(t), (*y)[i].model.position(t));
      }
    }
  }
}

HeaderRecord sampleHeader() {
  HeaderRecord h;
  h.writer = "run_log_test";
  h.rate = 0.5;
  h.timeout = 30.0;
  h.epoch = 1717000000.123456;
  h.domain = 42;
  return h;
}

// A random trajectory with awkward doubles (tiny, huge, negative, many digits).
PiecewisePolynomial awkward(std::mt19937& rng, double t0) {
  PiecewisePolynomial pp = randomHermite(rng, 1 + static_cast<int>(uniform(rng, 0.0, 5.0)), t0);
  for (Mat34& c : pp.coeffs) {
    c(0, 0) *= std::pow(10.0, uniform(rng, -300.0, 300.0)) * 1e-300;  // sometimes subnormal
    c(1, 1) = std::nextafter(c(1, 1), 1e300);
    c(2, 2) = -c(2, 2) / 3.0;
  }
  return pp;
}

StatsRecord sampleStats(int id, double t, const std::string& outcome) {
  StatsRecord st;
  st.id = id;
  st.iteration = 7;
  st.t = t;
  st.search_ms = 1.25;
  st.opt_ms = 61.0 / 7.0;
  st.check_ms = 0.25;
  st.total_ms = 12.0;
  st.cpu_ms = 7.0 / 3.0;
  st.delta_t = 0.125;
  st.outcome = outcome;
  st.rejected = 3;
  st.late = 4;
  st.mode = PlannerMode::kRobust;
  st.fault_handed = 100;
  st.fault_dropped = 5;
  st.fault_delayed = 6;
  st.fault_duplicated = 4000000000u;
  return st;
}

TEST(RunLog, WriteThenReadReproducesEverything) {
  auto rng = makeRng(21);
  const int cases = testCount(5);
  for (int c = 0; c < cases; ++c) {
    const scenario::Scenario s = sampleScenario();
    std::ostringstream os;
    RunLogWriter w(os, sampleHeader());
    w.writeScenario({s, "name: x\n"});
    std::vector<std::vector<CommittedTrajectory>> sent(s.agents.size());
    std::vector<StatsRecord> stats;
    for (int k = 0; k < 30; ++k) {
      const int i = static_cast<int>(uniform(rng, 0.0, 2.999));
      TrajectoryRecord r;
      r.id = s.agents[i].id;
      r.seq = static_cast<std::uint64_t>(k) + (k == 29 ? (1ull << 62) : 0);
      r.stamp = uniform(rng, 0.0, 10.0);  // out of order on purpose
      r.recv = r.stamp + 1e-4;
      r.committed = uniform(rng, 0.0, 1.0) < 0.8;
      r.half_extent = s.agents[i].half_extent;
      r.traj = awkward(rng, r.stamp - uniform(rng, 0.0, 0.3));
      w.writeTrajectory(r);
      if (r.committed) sent[i].push_back({static_cast<std::int64_t>(r.seq), r.stamp, r.traj});
      if (k % 5 == 0) {  // an obstacle prediction: not flown
        TrajectoryRecord o = r;
        o.kind = TrajectoryKind::kDynamicObstacle;
        o.id = 0;
        w.writeTrajectory(o);
      }
      StatsRecord st = sampleStats(r.id, r.stamp, r.committed ? "committed" : "check_failed");
      st.search_ms = uniform(rng, 0.0, 10.0);
      st.opt_ms = k % 3 == 0 ? std::numeric_limits<double>::quiet_NaN() : uniform(rng, 0.0, 50.0);
      st.cpu_ms = k % 4 == 0 ? std::numeric_limits<double>::quiet_NaN() : uniform(rng, 0.0, 12.0);
      st.mode = k % 2 ? PlannerMode::kMader : PlannerMode::kRobust;
      w.writeStats(st);
      stats.push_back(st);
      const AgentStatus status = static_cast<AgentStatus>(k % 4);
      w.writeState({r.id, r.stamp, Vec3(1, 2, 3), Vec3(0.1, 0.2, 0.3), Vec3(0, 0, 9.81),
                    s.agents[i].goal, status});
      w.writeObstacleTruth({0, r.stamp, Vec3(0.5, 0.25, 1.0 / 3.0), Vec3::Constant(0.4)});
    }
    EventRecord e;
    e.t = 3.5;
    e.event = "agent_killed";
    e.fields = {{"id", 11}, {"signal", 9}};
    w.writeEvent(e);
    EndRecord end;
    end.t = 12.0;
    end.reason = EndReason::kAllAtGoal;
    end.agent_trajectories = 30;
    end.obstacle_messages = 6;
    end.unknown_agent_ids = 1;
    end.rejected = {{"non_finite", 2}, {"forged", 3}};
    w.writeEnd(end);
    EXPECT_TRUE(w.good());
    EXPECT_EQ(w.lines(), 2 + 30 + 6 + 30 * 3 + 2);

    RunLog log;
    std::istringstream in(os.str());
    ReadOptions strict;
    strict.strict = true;
    ASSERT_EQ(readRunLog(in, &log, strict), "");
    EXPECT_EQ(log.skipped, 0);
    for (const SkippedLine& sk : log.skipped_lines) ADD_FAILURE() << toString(sk);
    EXPECT_EQ(log.lines, w.lines());
    EXPECT_TRUE(log.unknown_types.empty());
    EXPECT_EQ(log.header.schema, kRunLogSchema);
    EXPECT_EQ(log.header.version, kRunLogVersion);
    EXPECT_EQ(log.header.writer, "run_log_test");
    EXPECT_EQ(log.header.rate, 0.5);
    EXPECT_EQ(log.header.timeout, 30.0);
    EXPECT_EQ(log.header.epoch, 1717000000.123456);
    EXPECT_EQ(log.header.domain, 42u);
    EXPECT_EQ(log.counts["header"], 1);
    ASSERT_TRUE(log.has_scenario);
    expectSameScenario(log.scenario, s);
    EXPECT_EQ(log.scenario_yaml, "name: x\n");
    EXPECT_EQ(log.counts["trajectory"], 36);
    ASSERT_EQ(log.trajectories.size(), 36u);
    EXPECT_EQ(log.trajectories.back().seq, 29u + (1ull << 62));
    ASSERT_EQ(log.states.size(), 30u);
    for (size_t k = 0; k < log.states.size(); ++k) {
      EXPECT_EQ(log.states[k].status, static_cast<AgentStatus>(k % 4));
    }
    EXPECT_EQ(log.states[0].a, Vec3(0, 0, 9.81));
    EXPECT_EQ(log.obstacle_truth.size(), 30u);
    EXPECT_EQ(log.obstacle_truth[0].p, Vec3(0.5, 0.25, 1.0 / 3.0));
    ASSERT_EQ(log.events.size(), 1u);
    EXPECT_EQ(log.events[0].event, "agent_killed");
    EXPECT_EQ(log.events[0].t, 3.5);
    EXPECT_EQ(log.events[0].fields["signal"], 9);
    EXPECT_FALSE(log.events[0].fields.contains("type"));
    ASSERT_TRUE(log.has_end);
    EXPECT_EQ(log.end.t, 12.0);
    EXPECT_EQ(log.end.reason, EndReason::kAllAtGoal);
    EXPECT_EQ(log.end.agent_trajectories, 30u);
    EXPECT_EQ(log.end.obstacle_messages, 6u);
    EXPECT_EQ(log.end.unknown_agent_ids, 1u);
    EXPECT_EQ(log.end.rejected, end.rejected);

    ASSERT_EQ(log.stats.size(), stats.size());
    for (size_t k = 0; k < stats.size(); ++k) {
      const StatsRecord& a = log.stats[k];
      const StatsRecord& b = stats[k];
      EXPECT_EQ(a.id, b.id);
      EXPECT_EQ(a.iteration, b.iteration);
      EXPECT_EQ(a.t, b.t);
      EXPECT_EQ(a.search_ms, b.search_ms);
      EXPECT_EQ(std::isnan(a.opt_ms), std::isnan(b.opt_ms));
      if (!std::isnan(b.opt_ms)) {
        EXPECT_EQ(a.opt_ms, b.opt_ms);
      }
      EXPECT_EQ(a.check_ms, b.check_ms);
      EXPECT_EQ(a.total_ms, b.total_ms);
      EXPECT_EQ(std::isnan(a.cpu_ms), std::isnan(b.cpu_ms));
      if (!std::isnan(b.cpu_ms)) {
        EXPECT_EQ(a.cpu_ms, b.cpu_ms);
      }
      EXPECT_EQ(a.delta_t, b.delta_t);
      EXPECT_EQ(a.outcome, b.outcome);
      EXPECT_EQ(a.rejected, b.rejected);
      EXPECT_EQ(a.late, b.late);
      EXPECT_EQ(a.mode, b.mode);
      EXPECT_EQ(a.fault_handed, b.fault_handed);
      EXPECT_EQ(a.fault_dropped, b.fault_dropped);
      EXPECT_EQ(a.fault_delayed, b.fault_delayed);
      EXPECT_EQ(a.fault_duplicated, b.fault_duplicated);
    }

    ASSERT_EQ(log.agents.size(), s.agents.size());
    for (size_t i = 0; i < s.agents.size(); ++i) {
      FlownPath direct(s.agents[i].start);
      ASSERT_EQ(direct.addAll(sent[i]), 0);
      const FlownPath& read = log.agents[i];
      ASSERT_EQ(read.messages().size(), direct.messages().size());
      for (size_t k = 0; k < direct.messages().size(); ++k) {
        EXPECT_EQ(read.messages()[k].seq, direct.messages()[k].seq);
        EXPECT_EQ(read.messages()[k].traj.times, direct.messages()[k].traj.times);
        for (size_t j = 0; j < direct.messages()[k].traj.coeffs.size(); ++j) {
          // Exactly the same bits (subnormals included).
          EXPECT_EQ(std::memcmp(read.messages()[k].traj.coeffs[j].data(),
                                direct.messages()[k].traj.coeffs[j].data(), sizeof(Mat34)),
                    0);
        }
      }
      double worst = 0.0;
      for (double t = -1.0; t < 12.0; t += 1e-3) {
        worst = std::max(worst, (read.position(t) - direct.position(t)).norm());
        worst = std::max(worst, (read.velocity(t) - direct.velocity(t)).norm());
      }
      EXPECT_LE(worst, 1e-12);
    }
    EXPECT_LE(log.t_min, log.t_max);

    // Metrics recomputed from the log equal those from the original data.
    std::vector<FlownPath> originals;
    std::vector<IterationStats> iterations;
    for (size_t i = 0; i < s.agents.size(); ++i) {
      originals.emplace_back(s.agents[i].start);
      originals.back().addAll(sent[i]);
    }
    for (const StatsRecord& st : stats) iterations.push_back(toIterationStats(st, 0.5));
    MetricsOptions opt;
    opt.step = 5e-3;
    const Report a = computeMetrics(s, originals, 0.0, 12.0, opt, iterations);
    const Report b = computeMetrics(log.scenario, log.agents, 0.0, 12.0, opt, iterationStats(log));
    ASSERT_TRUE(a.ok()) << a.error;
    EXPECT_EQ(toJson(a).dump(), toJson(b).dump());
  }
}

TEST(RunLog, DoublesRoundTripExactly) {
  auto rng = makeRng(22);
  std::vector<double> xs = {0.1,
                            1.0 / 3.0,
                            -0.0,
                            5e-324,
                            std::numeric_limits<double>::min(),
                            std::numeric_limits<double>::max(),
                            std::numeric_limits<double>::lowest(),
                            std::nextafter(1.0, 2.0),
                            123456789012345678.0};
  for (int k = 0; k < 2000; ++k) {
    std::uint64_t bits = (static_cast<std::uint64_t>(rng()) << 32) | rng();
    double x;
    std::memcpy(&x, &bits, sizeof x);
    if (std::isfinite(x)) xs.push_back(x);
  }
  std::ostringstream os;
  RunLogWriter w(os, sampleHeader());
  for (double x : xs) {
    w.writeState(
        {0, x, Vec3(x, -x, x), Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), AgentStatus::kFlying});
  }
  std::istringstream in(os.str());
  RunLog log;
  readRunLog(in, &log);  // no scenario: an error, but the states are read
  ASSERT_EQ(log.states.size(), xs.size());
  for (size_t k = 0; k < xs.size(); ++k) {
    EXPECT_EQ(std::memcmp(&log.states[k].t, &xs[k], sizeof(double)), 0) << xs[k];
    EXPECT_EQ(log.states[k].p.y(), -xs[k]);
  }
}

// cpu_ms came after version 1 began: a stats line without it (an older log) reads as not
// measured, as does null; the iteration's wall budget is delta t over the header's rate.
TEST(RunLog, StatsWithoutCpuTimeStillReadAndTheBudgetFollowsTheRate) {
  std::ostringstream os;
  RunLogWriter w(os, sampleHeader());  // rate 0.5
  w.writeScenario({sampleScenario(), ""});
  std::string text = os.str();
  nlohmann::json now = sampleStats(10, 1.0, "committed");
  nlohmann::json old = now;
  old.erase("cpu_ms");
  nlohmann::json unmeasured = now;
  unmeasured["cpu_ms"] = nullptr;
  text += now.dump() + "\n" + old.dump() + "\n" + unmeasured.dump() + "\n";
  std::istringstream in(text);
  RunLog log;
  ReadOptions strict;
  strict.strict = true;
  ASSERT_EQ(readRunLog(in, &log, strict), "");
  ASSERT_EQ(log.stats.size(), 3u);
  EXPECT_EQ(log.stats[0].cpu_ms, 7.0 / 3.0);
  EXPECT_TRUE(std::isnan(log.stats[1].cpu_ms));
  EXPECT_TRUE(std::isnan(log.stats[2].cpu_ms));
  EXPECT_EQ(log.stats[1].total_ms, 12.0);
  const std::vector<IterationStats> its = iterationStats(log);
  ASSERT_EQ(its.size(), 3u);
  EXPECT_EQ(its[0].cpu_ms, 7.0 / 3.0);
  EXPECT_DOUBLE_EQ(its[0].budget_ms, 1e3 * 0.125 / 0.5);
  EXPECT_TRUE(std::isnan(toIterationStats(log.stats[0], 0.0).budget_ms));
  EXPECT_TRUE(std::isnan(toIterationStats(log.stats[0], std::nan("")).budget_ms));
}

// Line 1 decides whether the log is read at all.
TEST(RunLog, LogsWithoutAHeaderOfThisSchemaAndVersionAreRefused) {
  auto refused = [](const std::string& text) {
    RunLog log;
    std::istringstream in(text);
    const std::string e = readRunLog(in, &log);
    EXPECT_TRUE(log.states.empty());
    EXPECT_TRUE(log.agents.empty());
    EXPECT_EQ(log.lines, 0);
    return e;
  };
  std::ostringstream good_os;
  RunLogWriter w(good_os, sampleHeader());
  w.writeScenario({sampleScenario(), ""});
  const std::string good = good_os.str();
  const std::string rest = good.substr(good.find('\n') + 1);
  nlohmann::json header = nlohmann::json::parse(good.substr(0, good.find('\n')));
  auto with = [&](const char* key, nlohmann::json value) {
    nlohmann::json h = header;
    h[key] = std::move(value);
    return h.dump() + "\n" + rest;
  };
  auto without = [&](const char* key) {
    nlohmann::json h = header;
    h.erase(key);
    return h.dump() + "\n" + rest;
  };

  // What the monitor wrote before the schema had a version: a scenario line first.
  const std::string old =
      "{\"type\":\"scenario\",\"name\":\"circle4\",\"goal_radius\":0.15,\"agents\":[]}\n"
      "{\"type\":\"state\",\"id\":0,\"t\":1,\"p\":[0,0,1],\"v\":[0,0,0],\"status\":1}\n";
  std::string e = refused(old);
  EXPECT_NE(e.find("line 1"), std::string::npos) << e;
  EXPECT_NE(e.find("header"), std::string::npos) << e;
  e = refused(rest);  // the header cut off
  EXPECT_NE(e.find("line 1"), std::string::npos) << e;
  e = refused(with("version", kRunLogVersion + 1));
  EXPECT_NE(e.find("newer"), std::string::npos) << e;
  EXPECT_NE(e.find(std::to_string(kRunLogVersion + 1)), std::string::npos) << e;
  e = refused(with("version", 0));
  EXPECT_NE(e.find("version 0"), std::string::npos) << e;
  e = refused(with("version", "1"));
  EXPECT_NE(e.find("version"), std::string::npos) << e;
  e = refused(without("version"));
  EXPECT_NE(e.find("version: missing"), std::string::npos) << e;
  e = refused(with("schema", "other-log"));
  EXPECT_NE(e.find("other-log"), std::string::npos) << e;
  e = refused(with("rate", -1));
  EXPECT_NE(e.find("rate"), std::string::npos) << e;
  e = refused(with("domain", -1));
  EXPECT_NE(e.find("domain: out of range"), std::string::npos) << e;
  e = refused("");
  EXPECT_NE(e.find("empty"), std::string::npos) << e;
  e = refused("{\"type\":\"header\",\n" + rest);
  EXPECT_NE(e.find("not valid JSON"), std::string::npos) << e;

  RunLog log;
  std::istringstream in(good);
  EXPECT_EQ(readRunLog(in, &log), "");
  EXPECT_EQ(log.lines, 2);
}

TEST(RunLog, MalformedLinesAreSkippedWithTheirLineAndTheField) {
  const scenario::Scenario s = sampleScenario();
  std::ostringstream os;
  RunLogWriter w(os, sampleHeader());
  w.writeScenario({s, ""});  // line 2
  TrajectoryRecord r;
  r.id = 10;
  r.seq = 1;
  r.stamp = 0.5;
  r.traj.times = {0.0, 1.0, 2.0};
  Mat34 c = Mat34::Zero();
  c.col(2) = Vec3(1, 0, 0);
  r.traj.coeffs = {c, c};
  r.traj.coeffs[1].col(3) = Vec3(1, 0, 0);
  w.writeTrajectory(r);  // line 3: good
  const nlohmann::json good = r;
  const nlohmann::json state = StateRecord{};
  const nlohmann::json stats = sampleStats(10, 1.0, "committed");
  const nlohmann::json scen = ScenarioRecord{s, ""};
  const nlohmann::json end = EndRecord{};
  auto J = [](const char* text) { return nlohmann::json::parse(text); };
  auto with = [](nlohmann::json j, const std::string& pointer, nlohmann::json value) {
    j[nlohmann::json::json_pointer(pointer)] = std::move(value);
    return j.dump();
  };
  auto without = [](nlohmann::json j, const char* key) {
    j.erase(key);
    return j.dump();
  };
  // A value that nlohmann would not write (an overflowing number), as text.
  auto withText = [](nlohmann::json j, const std::string& pointer, const std::string& text) {
    j[nlohmann::json::json_pointer(pointer)] = "@@";
    std::string line = j.dump();
    line.replace(line.find("\"@@\""), 4, text);
    return line;
  };
  // Each bad line and a part of the reason it must be given.
  const std::vector<std::pair<std::string, std::string>> bad = {
      {"{\"type\":\"trajectory\",", "not valid JSON"},  // truncated (a killed writer)
      {"not json at all", "not valid JSON"},
      {"[1, 2, 3]", "not a JSON object"},
      {"{\"id\": 3}", "type"},
      {"{\"type\": 3}", "type"},
      {without(good, "times"), "trajectory: times: missing"},
      {without(good, "stamp"), "stamp: missing"},
      {without(good, "seq"), "seq: missing"},
      {with(good, "/stamp", "NaN"), "stamp: expected a number, got string"},
      {with(good, "/stamp", nullptr), "stamp: not a finite number (null: NaN or an infinity"},
      {withText(good, "/recv", "1e999"), "not valid JSON: number overflow parsing '1e999'"},
      {with(good, "/coeffs", J("[[[1,2,3,4],[1,2,3,4]],[[1,2,3,4],[1,2,3,4]]]")),
       "coeffs[0]: expected 3 axes of [a, b, c, d], got an array of 2"},
      {with(good, "/coeffs", J("[[[1,2,3,4],[1,2,3],[1,2,3,4]],[[1,2,3,4],[1,2,3,4],[1,2,3,4]]]")),
       "coeffs[0][1]: expected 4 numbers [a, b, c, d], got an array of 3"},
      {with(good, "/coeffs", J("[[[1,2,3,4],[1,2,3,4],[1,2,3,4]]]")), "1 intervals for 3"},
      {with(good, "/coeffs/1/2/3", "4"), "coeffs[1][2][3]: expected a number"},
      {with(good, "/times", {0.0, 2.0, 1.0}), "increasing"},
      {with(good, "/kind", "ufo"),
       "kind: expected one of \"agent\", \"dynamic_obstacle\", got \"ufo\""},
      {with(good, "/kind", "Agent"), "kind: expected one of"},
      {with(good, "/committed", 1), "committed: expected true or false"},
      {with(good, "/id", 99), "agent 99 is not in the scenario"},
      {with(good, "/seq", 1.5), "seq: expected an integer, got a fraction"},
      {with(good, "/seq", -1), "seq: out of range"},
      {withText(good, "/id", "1e400"), "not valid JSON: number overflow"},
      {with(good, "/half_extent", {1, 2}), "half_extent: expected 3 finite numbers"},
      {with(state, "/p", {1, 2}), "state: p: expected 3 finite numbers"},
      {with(state, "/p", J("[1,2,null]")), "p[2]: not a finite number (null"},
      {with(state, "/status", 1),
       "status: expected one of \"waiting\", \"flying\", \"goal\", \"stopped\", got number"},
      {with(state, "/status", "at_goal"), "got \"at_goal\""},
      {without(state, "goal"), "goal: missing"},
      {with(stats, "/total_ms", "5"), "stats: total_ms: expected a number"},
      {with(stats, "/cpu_ms", "5"), "stats: cpu_ms: expected a number"},
      {without(stats, "outcome"), "outcome: missing"},
      {with(stats, "/outcome", "exploded"), "outcome: expected one of \"committed\""},
      {with(stats, "/mode", "MADER"), "mode: expected one of \"mader\", \"robust\""},
      {with(stats, "/fault_dropped", 5000000000ll), "fault_dropped: out of range"},
      {"{\"type\":\"obstacle_truth\",\"id\":1,\"t\":0,\"p\":[0,0,0]}", "half_extent: missing"},
      {"{\"type\":\"event\",\"t\":1}", "event: missing"},
      {scen.dump(), "a second scenario"},
      {nlohmann::json(sampleHeader()).dump(), "a second header"},
      {with(end, "/reason", "done"), "reason: expected one of \"all_at_goal\""},
      {with(end, "/rejected/forged", -2), "rejected.forged: out of range"},
      {end.dump(), ""},  // good: the end record
      {end.dump(), "a second end record"},
  };
  std::string text = os.str();
  for (const auto& b : bad) text += b.first + "\n";
  text += "\n   \n";  // blank lines are not counted
  // A record type this reader does not know: counted, not an error.
  text += "{\"type\":\"telemetry\",\"x\":1}\n";
  // Unknown fields are ignored.
  text += with(stats, "/future_field", {1, 2}) + "\n";
  // A different trajectory under the seq and stamp of line 3: the flown path rejects it.
  r.traj.coeffs[0](0, 3) = 0.25;
  text += nlohmann::json(r).dump() + "\n";
  const long long first_bad = 4;
  const long long conflict_line = first_bad + static_cast<long long>(bad.size()) + 4;

  RunLog log;
  std::istringstream in(text);
  ASSERT_EQ(readRunLog(in, &log), "");
  EXPECT_EQ(log.lines, 3 + static_cast<long long>(bad.size()) + 3);
  const long long good_lines_in_bad = 1;  // the first end record
  EXPECT_EQ(log.skipped, static_cast<long long>(bad.size()) - good_lines_in_bad + 1);
  ASSERT_EQ(log.skipped_lines.size(), static_cast<size_t>(log.skipped));
  size_t k = 0;
  for (size_t b = 0; b < bad.size(); ++b) {
    if (bad[b].second.empty()) continue;
    ASSERT_LT(k, log.skipped_lines.size());
    const SkippedLine& sk = log.skipped_lines[k++];
    EXPECT_EQ(sk.line, first_bad + static_cast<long long>(b)) << toString(sk);
    EXPECT_NE(sk.reason.find(bad[b].second), std::string::npos)
        << "line " << sk.line << ": wanted \"" << bad[b].second << "\" in \"" << sk.reason << "\"";
    EXPECT_EQ(toString(sk).rfind("line " + std::to_string(sk.line) + ": ", 0), 0u);
  }
  EXPECT_EQ(log.skipped_lines.back().line, conflict_line);
  EXPECT_NE(log.skipped_lines.back().reason.find("trajectory: "), std::string::npos);
  EXPECT_EQ(log.unknown_types["telemetry"], 1);
  EXPECT_EQ(log.counts.count("telemetry"), 0u);
  EXPECT_EQ(log.counts["trajectory"], 1);
  EXPECT_EQ(log.counts["scenario"], 1);
  EXPECT_EQ(log.counts["stats"], 1);
  EXPECT_EQ(log.counts["end"], 1);
  EXPECT_TRUE(log.has_end);
  EXPECT_EQ(log.stats.size(), 1u);
  ASSERT_EQ(log.agents.size(), 3u);
  EXPECT_EQ(log.agents[0].messages().size(), 1u);
  EXPECT_EQ(log.agents[0].position(1.5), Vec3(1.5, 0, 0));
  EXPECT_TRUE(log.agents[1].messages().empty());

  // max_reasons caps the list, not the count.
  ReadOptions few;
  few.max_reasons = 3;
  std::istringstream again(text);
  ASSERT_EQ(readRunLog(again, &log, few), "");
  EXPECT_EQ(log.skipped, static_cast<long long>(bad.size()));
  EXPECT_EQ(log.skipped_lines.size(), 3u);

  // Strict: the first skipped line is the error; the rest is still read.
  ReadOptions strict;
  strict.strict = true;
  std::istringstream once_more(text);
  EXPECT_EQ(readRunLog(once_more, &log, strict).rfind("line 4: not valid JSON: column ", 0), 0u);
  EXPECT_EQ(log.stats.size(), 1u);
}

TEST(RunLog, ScenarioErrorsNameThePath) {
  const nlohmann::json scen = ScenarioRecord{sampleScenario(), ""};
  auto reason = [&](const std::string& pointer, nlohmann::json value) {
    nlohmann::json j = scen;
    j[nlohmann::json::json_pointer(pointer)] = std::move(value);
    try {
      j.get<ScenarioRecord>();
    } catch (const RunLogError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_EQ(reason("/agents/1/start", {1, 2}),
            "agents[1].start: expected 3 finite numbers, got an array of 2");
  EXPECT_EQ(reason("/agents/2/v_max/1", 0), "agents[2].v_max: must be > 0");
  EXPECT_EQ(reason("/agents/1/id", 10), "agents[1].id: duplicate agent id 10");
  EXPECT_EQ(reason("/goal_radius", 0), "goal_radius: must be > 0");
  EXPECT_EQ(reason("/seed", -1), "seed: out of range");
  // The motion type is spelt as in the scenario files: "updown", never "up_down".
  EXPECT_EQ(reason("/dynamic_obstacles/1/type", "up_down"),
            "dynamic_obstacles[1].type: expected one of \"static\", \"trefoil\", \"updown\", got "
            "\"up_down\"");
  EXPECT_NE(reason("/dynamic_obstacles/0/scale", -1).find("dynamic_obstacles[0]: "),
            std::string::npos);
  EXPECT_EQ(reason("/static_obstacles/0/center/2", "x"),
            "static_obstacles[0].center[2]: expected a number, got string");
  EXPECT_EQ(reason("/yaml", 1), "yaml: expected a string, got number");
  EXPECT_EQ(reason("/name", "other"), "accepted");
  // The workspace: null for an unbounded face; a key the log does not know is not read.
  EXPECT_EQ(reason("/workspace/min/1", nullptr), "accepted");
  EXPECT_EQ(reason("/workspace/note", "x"), "accepted");
  EXPECT_EQ(reason("/workspace/min/1", "x"), "workspace.min[1]: expected a number, got string");
  EXPECT_EQ(reason("/workspace/max", {1, 2}),
            "workspace.max: expected 3 numbers or nulls, got an array of 2");
}

// One spelling per enum: the scenario file's, the wire's names, and nothing else.
TEST(RunLog, EnumsHaveOneSpelling) {
  // A scenario file with an up-down obstacle: its record says "updown", and reads back.
  scenario::Scenario s;
  const std::string yaml =
      "name: spelling\n"
      "agents:\n"
      "  - {id: 0, start: [0, 0, 1], goal: [4, 0, 1]}\n"
      "obstacles:\n"
      "  dynamic:\n"
      "    - {id: 0, type: updown, center: [2, 3, 1], amplitude: 0.5, period: 4, phase: 0,"
      " half_extent: [0.2, 0.2, 0.5]}\n"
      "  static:\n"
      "    - {center: [2, -3, 2], half_extent: [0.2, 0.2, 2]}\n";
  ASSERT_EQ(scenario::parseScenario(yaml, &s), "");
  const nlohmann::json j = ScenarioRecord{s, yaml};
  EXPECT_EQ(j["dynamic_obstacles"][0]["type"], "updown");
  EXPECT_EQ(j["static_obstacles"][0]["type"], "static");
  EXPECT_EQ(j["yaml"], yaml);
  const ScenarioRecord back = j.get<ScenarioRecord>();
  expectSameScenario(back.scenario, s);

  // Every outcome the wire can carry is a run-log outcome, and the log knows no others.
  std::vector<std::string> wire;
  for (int o = 0; o < 256; ++o) {
    const std::string name = dds::outcomeName(static_cast<uint8_t>(o));
    if (name != "unknown") wire.push_back(name);
  }
  EXPECT_EQ(wire, outcomeNames());

  const StateRecord st{
      1, 2.0, Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), AgentStatus::kGoal};
  EXPECT_EQ(nlohmann::json(st)["status"], "goal");
  EXPECT_STREQ(toString(AgentStatus::kWaiting), "waiting");
  EXPECT_STREQ(toString(AgentStatus::kStopped), "stopped");
  EXPECT_STREQ(toString(PlannerMode::kRobust), "robust");
  EXPECT_STREQ(toString(EndReason::kTimeout), "timeout");
  EXPECT_STREQ(toString(TrajectoryKind::kDynamicObstacle), "dynamic_obstacle");
  for (const char* name : {"waiting", "flying", "goal", "stopped"}) {
    nlohmann::json k = st;
    k["status"] = name;
    EXPECT_STREQ(toString(k.get<StateRecord>().status), name);
  }
}

TEST(RunLog, CorruptedLogsNeverCrashAndEveryLineIsAccountedFor) {
  auto rng = makeRng(23);
  std::ostringstream os;
  RunLogWriter w(os, sampleHeader());
  const scenario::Scenario s = sampleScenario();
  w.writeScenario({s, "name: x\n"});
  for (int k = 0; k < 20; ++k) {
    TrajectoryRecord r;
    r.id = s.agents[k % 3].id;
    r.seq = k;
    r.stamp = 0.1 * k;
    r.traj = randomHermite(rng, 3, r.stamp);
    w.writeTrajectory(r);
    w.writeStats(sampleStats(r.id, r.stamp, "committed"));
    w.writeState({r.id, r.stamp, Vec3(1, 2, 3), Vec3::Zero(), Vec3::Zero(), Vec3::Zero(),
                  AgentStatus::kFlying});
  }
  w.writeEnd(EndRecord{});
  std::vector<std::string> lines;
  {
    std::istringstream in(os.str());
    for (std::string l; std::getline(in, l);) lines.push_back(l);
  }
  const char junk[] = "{}[]\":,.-+eE0123456789 nulltruefalseNaN";
  const int cases = testCount(200);
  int refused = 0;
  for (int c = 0; c < cases; ++c) {
    std::string text;
    bool header_changed = false;
    for (size_t n = 0; n < lines.size(); ++n) {
      std::string l = lines[n];
      if (uniform(rng, 0.0, 1.0) < 0.3 && !l.empty()) {
        const int edits = 1 + static_cast<int>(uniform(rng, 0.0, 4.0));
        for (int e = 0; e < edits; ++e) {
          const size_t at = static_cast<size_t>(uniform(rng, 0.0, 1.0) * (l.size() - 1));
          const double kind = uniform(rng, 0.0, 1.0);
          if (kind < 0.4) {
            l[at] = junk[static_cast<size_t>(uniform(rng, 0.0, sizeof junk - 1.001))];
          } else if (kind < 0.7) {
            l.erase(at, static_cast<size_t>(uniform(rng, 1.0, 20.0)));
          } else {
            l.resize(at);
          }
          if (l.empty()) l = "x";
        }
        header_changed = header_changed || n == 0;
      }
      text += l + "\n";
    }
    RunLog log;
    std::istringstream in(text);
    const std::string e = readRunLog(in, &log);
    if (e.rfind("line 1:", 0) == 0) {  // the header is broken: nothing is read
      EXPECT_TRUE(header_changed) << e;
      EXPECT_EQ(log.lines, 0);
      ++refused;
      continue;
    }
    long long valid = 0;
    for (const auto& [type, n] : log.counts) valid += n;
    for (const auto& [type, n] : log.unknown_types) valid += n;
    EXPECT_EQ(log.lines, static_cast<long long>(lines.size()));
    EXPECT_EQ(valid + log.skipped, log.lines);
    if (log.has_scenario) {
      for (const FlownPath& p : log.agents) {
        for (double t = -1.0; t < 3.0; t += 0.01) EXPECT_TRUE(p.position(t).allFinite());
      }
    }
  }
  EXPECT_LT(refused, cases);
}

// The kill and restart schedule the monitor writes (lifeEventRecords) reads back as the dead
// windows it had (deadWindowsOf); other events are ignored; a schedule that cannot be, or an id
// that is not an integer, is an error.
TEST(RunLog, TheKillAndRestartScheduleReadsBackAsDeadWindows) {
  auto logWith = [](const std::vector<EventRecord>& events) {
    std::ostringstream os;
    RunLogWriter w(os, sampleHeader());
    w.writeScenario({sampleScenario(), "name: x\n"});
    for (const EventRecord& e : events) w.writeEvent(e);
    RunLog log;
    std::istringstream in(os.str());
    ReadOptions strict;
    strict.strict = true;
    EXPECT_EQ(readRunLog(in, &log, strict), "");
    return log;
  };
  std::vector<EventRecord> events = lifeEventRecords({{3, 4.0}, {5, 1.5}}, {{3, 7.25}});
  ASSERT_EQ(events.size(), 3u);
  EXPECT_EQ(events[0].event, "kill");
  EXPECT_EQ(events[2].event, "restart");
  EventRecord other;
  other.t = 2.0;
  other.event = "agent_killed";  // not the schedule's name: ignored
  other.fields = {{"id", "three"}};
  events.push_back(other);
  std::vector<DeadWindow> w;
  ASSERT_EQ(deadWindowsOf(logWith(events), &w), "");
  ASSERT_EQ(w.size(), 2u);
  EXPECT_EQ(w[0].agent_id, 5);
  EXPECT_EQ(w[0].start, 1.5);
  EXPECT_TRUE(std::isinf(w[0].end));
  EXPECT_EQ(w[1].agent_id, 3);
  EXPECT_EQ(w[1].start, 4.0);
  EXPECT_EQ(w[1].end, 7.25);
  // No schedule: no window.
  std::vector<DeadWindow> none = {{1, 0.0, 1.0}};
  ASSERT_EQ(deadWindowsOf(logWith({}), &none), "");
  EXPECT_TRUE(none.empty());
  // Errors leave *out untouched.
  EventRecord bad;
  bad.t = 2.0;
  bad.event = "kill";
  bad.fields = {{"id", 2.5}};
  EXPECT_NE(deadWindowsOf(logWith({bad}), &w).find("id must be an integer"), std::string::npos);
  EXPECT_NE(deadWindowsOf(logWith(lifeEventRecords({}, {{2, 3.0}})), &w).find("while alive"),
            std::string::npos);
  EXPECT_EQ(w.size(), 2u);
}

TEST(RunLog, WithoutAScenarioTheRestIsStillRead) {
  std::ostringstream os;
  RunLogWriter w(os, sampleHeader());
  w.writeStats(sampleStats(0, 1.0, "deadline"));
  TrajectoryRecord r;
  r.traj.times = {0.0, 1.0};
  r.traj.coeffs = {Mat34::Zero()};
  w.writeTrajectory(r);
  RunLog log;
  std::istringstream in(os.str());
  EXPECT_EQ(readRunLog(in, &log), "the log has no valid scenario line");
  EXPECT_FALSE(log.has_scenario);
  EXPECT_EQ(log.stats.size(), 1u);
  EXPECT_TRUE(log.agents.empty());
  EXPECT_EQ(log.skipped, 1);  // the trajectory has no agent to go to
  const std::string e = readRunLogFile("/nonexistent/run.jsonl", &log);
  EXPECT_NE(e.find("/nonexistent/run.jsonl"), std::string::npos) << e;
}

}  // namespace
}  // namespace mader::monitor
