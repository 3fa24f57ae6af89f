// The run log: a written log reads back to the same scenario, flown paths (to the bit), stats
// and events, so the metrics can be recomputed offline; malformed lines are counted and
// skipped with their line number and a reason.
#include "mader_monitor/run_log.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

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
  obstacles::Trefoil tf;
  tf.scale = 0.7;
  tf.slower = -1.3;
  tf.phi = 0.1;
  tf.offset = Vec3(1.0 / 7.0, 2, 1);
  tre.model = obstacles::Model{tf, Vec3::Constant(0.4)};
  scenario::ObstacleSpec ud;
  ud.id = 1;
  ud.model = obstacles::Model{obstacles::UpDown{Vec3(3, 0, 1), 0.5, 4.0, 0.3}, Vec3(0.2, 0.2, 2)};
  scenario::ObstacleSpec pillar;
  pillar.id = 2;
  pillar.model = obstacles::Model{obstacles::Static{Vec3(-1, -1, 2)}, Vec3(0.2, 0.2, 2.0)};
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

TEST(RunLog, WriteThenReadReproducesEverything) {
  auto rng = makeRng(21);
  const int cases = testCount(5);
  for (int c = 0; c < cases; ++c) {
    const scenario::Scenario s = sampleScenario();
    std::ostringstream os;
    RunLogWriter w(os);
    w.writeScenario(s);
    std::vector<std::vector<CommittedTrajectory>> sent(s.agents.size());
    std::vector<IterationStats> stats;
    for (int k = 0; k < 30; ++k) {
      const int i = static_cast<int>(uniform(rng, 0.0, 2.999));
      TrajectoryRecord r;
      r.id = s.agents[i].id;
      r.seq = k;
      r.stamp = uniform(rng, 0.0, 10.0);  // out of order on purpose
      r.recv = r.stamp + 1e-4;
      r.committed = uniform(rng, 0.0, 1.0) < 0.8;
      r.half_extent = s.agents[i].half_extent;
      r.traj = awkward(rng, r.stamp - uniform(rng, 0.0, 0.3));
      w.writeTrajectory(r);
      if (r.committed) sent[i].push_back({r.seq, r.stamp, r.traj});
      if (k % 5 == 0) {  // an obstacle prediction: not flown
        TrajectoryRecord o = r;
        o.kind = TrajectoryKind::kDynamicObstacle;
        o.id = 0;
        w.writeTrajectory(o);
      }
      IterationStats st;
      st.agent_id = r.id;
      st.t = r.stamp;
      st.search_ms = uniform(rng, 0.0, 10.0);
      st.opt_ms = k % 3 == 0 ? std::numeric_limits<double>::quiet_NaN() : uniform(rng, 0.0, 50.0);
      st.check_ms = 0.25;
      st.total_ms = 61.0 / 7.0;
      st.outcome = r.committed ? "committed" : "check_failed";
      w.writeStats(st);
      stats.push_back(st);
      w.writeState({r.id, r.stamp, Vec3(1, 2, 3), Vec3(0.1, 0.2, 0.3), Vec3(0, 0, 9.81), "flying"});
      w.writeObstacleTruth({0, r.stamp, Vec3(0.5, 0.25, 1.0 / 3.0), Vec3::Constant(0.4)});
    }
    EventRecord e;
    e.t = 3.5;
    e.event = "agent_killed";
    e.fields = {{"id", 11}, {"signal", 9}};
    w.writeEvent(e);
    EXPECT_TRUE(w.good());
    EXPECT_EQ(w.lines(), 1 + 30 + 6 + 30 * 3 + 1);

    RunLog log;
    std::istringstream in(os.str());
    ASSERT_EQ(readRunLog(in, &log), "");
    EXPECT_EQ(log.skipped, 0);
    for (const SkippedLine& sk : log.skipped_lines) ADD_FAILURE() << sk.line << ": " << sk.reason;
    EXPECT_EQ(log.lines, w.lines());
    ASSERT_TRUE(log.has_scenario);
    expectSameScenario(log.scenario, s);
    EXPECT_EQ(log.counts["trajectory"], 36);
    EXPECT_EQ(log.trajectories.size(), 36u);
    EXPECT_EQ(log.states.size(), 30u);
    EXPECT_EQ(log.states[0].status, "flying");
    EXPECT_EQ(log.states[0].a, Vec3(0, 0, 9.81));
    EXPECT_EQ(log.obstacle_truth.size(), 30u);
    EXPECT_EQ(log.obstacle_truth[0].p, Vec3(0.5, 0.25, 1.0 / 3.0));
    ASSERT_EQ(log.events.size(), 1u);
    EXPECT_EQ(log.events[0].event, "agent_killed");
    EXPECT_EQ(log.events[0].t, 3.5);
    EXPECT_EQ(log.events[0].fields["signal"], 9);

    ASSERT_EQ(log.stats.size(), stats.size());
    for (size_t k = 0; k < stats.size(); ++k) {
      EXPECT_EQ(log.stats[k].agent_id, stats[k].agent_id);
      EXPECT_EQ(log.stats[k].t, stats[k].t);
      EXPECT_EQ(log.stats[k].search_ms, stats[k].search_ms);
      EXPECT_EQ(std::isnan(log.stats[k].opt_ms), std::isnan(stats[k].opt_ms));
      if (!std::isnan(stats[k].opt_ms)) {
        EXPECT_EQ(log.stats[k].opt_ms, stats[k].opt_ms);
      }
      EXPECT_EQ(log.stats[k].total_ms, stats[k].total_ms);
      EXPECT_EQ(log.stats[k].outcome, stats[k].outcome);
    }

    ASSERT_EQ(log.agents.size(), s.agents.size());
    for (size_t i = 0; i < s.agents.size(); ++i) {
      FlownPath direct(s.agents[i].start);
      ASSERT_EQ(direct.addAll(sent[i]), 0);
      const FlownPath& read = log.agents[i];
      ASSERT_EQ(read.messages().size(), direct.messages().size());
      for (size_t k = 0; k < direct.messages().size(); ++k) {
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
    for (size_t i = 0; i < s.agents.size(); ++i) {
      originals.emplace_back(s.agents[i].start);
      originals.back().addAll(sent[i]);
    }
    MetricsOptions opt;
    opt.step = 5e-3;
    const Report a = computeMetrics(s, originals, 0.0, 12.0, opt, stats);
    const Report b = computeMetrics(log.scenario, log.agents, 0.0, 12.0, opt, log.stats);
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
  RunLogWriter w(os);
  for (double x : xs) w.writeState({0, x, Vec3(x, -x, x), Vec3::Zero(), Vec3::Constant(NAN), ""});
  std::istringstream in(os.str());
  RunLog log;
  readRunLog(in, &log);  // no scenario: an error, but the states are read
  ASSERT_EQ(log.states.size(), xs.size());
  for (size_t k = 0; k < xs.size(); ++k) {
    EXPECT_EQ(std::memcmp(&log.states[k].t, &xs[k], sizeof(double)), 0) << xs[k];
    EXPECT_EQ(log.states[k].p.y(), -xs[k]);
  }
}

TEST(RunLog, MalformedLinesAreCountedAndSkipped) {
  const scenario::Scenario s = sampleScenario();
  std::ostringstream os;
  RunLogWriter w(os);
  w.writeScenario(s);
  TrajectoryRecord r;
  r.id = 10;
  r.seq = 1;
  r.stamp = 0.5;
  r.traj.times = {0.0, 1.0, 2.0};
  Mat34 c = Mat34::Zero();
  c.col(2) = Vec3(1, 0, 0);
  r.traj.coeffs = {c, c};
  r.traj.coeffs[1].col(3) = Vec3(1, 0, 0);
  w.writeTrajectory(r);  // line 2: good
  const nlohmann::json good = toJson(r);
  auto with = [&](const char* key, nlohmann::json value) {
    nlohmann::json j = good;
    j[key] = std::move(value);
    return j.dump();
  };
  auto J = [](const char* text) { return nlohmann::json::parse(text); };
  auto without = [&](const char* key) {
    nlohmann::json j = good;
    j.erase(key);
    return j.dump();
  };
  std::vector<std::string> bad = {
      "{\"type\":\"trajectory\",",  // 3: truncated (a killed writer)
      "not json at all",            // 4
      "[1, 2, 3]",                  // 5: not an object
      "{\"id\": 3}",                // 6: no type
      "{\"type\": \"telemetry\"}",  // 7: unknown type
      without("times"),             // 8
      without("stamp"),             // 9
      without("seq"),               // 10
      with("stamp", "NaN"),         // 11: NaN as a string
      with("stamp", nullptr),       // 12
      with("coeffs", J("[[[1,2,3,4],[1,2,3,4]],[[1,2,3,4],[1,2,3,4]]]")),          // 13: two axes
      with("coeffs", J("[[[1,2,3],[1,2,3],[1,2,3]],[[1,2,3],[1,2,3],[1,2,3]]]")),  // 14: 3 each
      with("coeffs", J("[[[1,2,3,4],[1,2,3,4],[1,2,3,4]]]")),  // 15: 1 interval for 3 times
      with("coeffs", J("[[[1,2,3,4],[1,2,3,4],[1,2,3,\"4\"]],"
                       "[[1,2,3,4],[1,2,3,4],[1,2,3,4]]]")),  // 16: a string inside
      with("times", {0.0, 2.0, 1.0}),                         // 17: not increasing
      with("kind", "ufo"),                                    // 18
      with("committed", 1),                                   // 19: not a boolean
      with("id", 99),                                         // 20: not in the scenario
      with("seq", 1.5),                                       // 21: not an integer
      "{\"type\":\"state\",\"id\":10,\"t\":1,\"p\":[1,2],\"v\":[0,0,0]}",             // 22
      "{\"type\":\"state\",\"id\":10,\"t\":1,\"p\":[1,2,\"NaN\"],\"v\":[0,0,0]}",     // 23
      "{\"type\":\"state\",\"id\":10,\"t\":1,\"p\":[1,2,null],\"v\":[0,0,0]}",        // 24
      "{\"type\":\"stats\",\"id\":10,\"total_ms\":\"5\",\"outcome\":\"committed\"}",  // 25
      "{\"type\":\"stats\",\"id\":10,\"total_ms\":5}",                                // 26: outcome
      "{\"type\":\"obstacle_truth\",\"id\":1,\"t\":0,\"p\":[0,0,0]}",                 // 27
      "{\"type\":\"event\",\"t\":1}",                                                 // 28: no name
      "{\"type\":\"scenario\",\"goal_radius\":0.2,\"agents\":[]}",                    // 29: second
      "{\"type\":\"trajectory\",\"stamp\":1e999}",            // 30: overflow
      "{\"type\":\"stats\",\"id\":1e400,\"outcome\":\"x\"}",  // 31
  };
  std::string text = os.str();
  for (const std::string& b : bad) text += b + "\n";
  text += "\n   \n";  // blank lines are not counted
  text += "{\"type\":\"stats\",\"id\":10,\"total_ms\":5,\"outcome\":\"committed\",\"x\":[1]}\n";
  // A different trajectory under the seq and stamp of line 2: the flown path rejects it.
  r.traj.coeffs[0](0, 3) = 0.25;
  text += toJson(r).dump() + "\n";
  const long long conflict_line = 2 + static_cast<long long>(bad.size()) + 3 + 1;

  RunLog log;
  std::istringstream in(text);
  ASSERT_EQ(readRunLog(in, &log), "");
  EXPECT_EQ(log.lines, 2 + static_cast<long long>(bad.size()) + 2);
  EXPECT_EQ(log.skipped, static_cast<long long>(bad.size()) + 1);
  ASSERT_EQ(log.skipped_lines.size(), bad.size() + 1);
  for (size_t k = 0; k < bad.size(); ++k) {
    EXPECT_EQ(log.skipped_lines[k].line, static_cast<long long>(k) + 3);
    EXPECT_FALSE(log.skipped_lines[k].reason.empty());
  }
  EXPECT_EQ(log.skipped_lines.back().line, conflict_line);
  EXPECT_NE(log.skipped_lines[5].reason.find("times"), std::string::npos)
      << log.skipped_lines[5].reason;
  EXPECT_NE(log.skipped_lines[8].reason.find("stamp"), std::string::npos)
      << log.skipped_lines[8].reason;
  EXPECT_EQ(log.counts["trajectory"], 1);
  EXPECT_EQ(log.counts["scenario"], 1);
  EXPECT_EQ(log.counts["stats"], 1);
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
  EXPECT_EQ(log.skipped, static_cast<long long>(bad.size()) + 1);
  EXPECT_EQ(log.skipped_lines.size(), 3u);
}

TEST(RunLog, CorruptedLogsNeverCrashAndEveryLineIsAccountedFor) {
  auto rng = makeRng(23);
  std::ostringstream os;
  RunLogWriter w(os);
  const scenario::Scenario s = sampleScenario();
  w.writeScenario(s);
  for (int k = 0; k < 20; ++k) {
    TrajectoryRecord r;
    r.id = s.agents[k % 3].id;
    r.seq = k;
    r.stamp = 0.1 * k;
    r.traj = randomHermite(rng, 3, r.stamp);
    w.writeTrajectory(r);
    IterationStats st;
    st.agent_id = r.id;
    st.outcome = "committed";
    st.total_ms = k;
    w.writeStats(st);
  }
  std::vector<std::string> lines;
  {
    std::istringstream in(os.str());
    for (std::string l; std::getline(in, l);) lines.push_back(l);
  }
  const char junk[] = "{}[]\":,.-+eE0123456789 nulltruefalseNaN";
  const int cases = testCount(200);
  for (int c = 0; c < cases; ++c) {
    std::string text;
    for (std::string l : lines) {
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
      }
      text += l + "\n";
    }
    RunLog log;
    std::istringstream in(text);
    readRunLog(in, &log);
    long long valid = 0;
    for (const auto& [type, n] : log.counts) valid += n;
    EXPECT_EQ(log.lines, static_cast<long long>(lines.size()));
    EXPECT_EQ(valid + log.skipped, log.lines);
    if (log.has_scenario) {
      for (const FlownPath& p : log.agents) {
        for (double t = -1.0; t < 3.0; t += 0.01) EXPECT_TRUE(p.position(t).allFinite());
      }
    }
  }
}

TEST(RunLog, WithoutAScenarioTheRestIsStillRead) {
  std::ostringstream os;
  RunLogWriter w(os);
  IterationStats st;
  st.outcome = "deadline";
  w.writeStats(st);
  TrajectoryRecord r;
  r.traj.times = {0.0, 1.0};
  r.traj.coeffs = {Mat34::Zero()};
  w.writeTrajectory(r);
  RunLog log;
  std::istringstream in(os.str());
  EXPECT_NE(readRunLog(in, &log), "");
  EXPECT_FALSE(log.has_scenario);
  EXPECT_EQ(log.stats.size(), 1u);
  EXPECT_TRUE(log.agents.empty());
  EXPECT_EQ(log.skipped, 1);  // the trajectory has no agent to go to
  EXPECT_NE(readRunLogFile("/nonexistent/run.jsonl", &log), "");
}

}  // namespace
}  // namespace mader::monitor
