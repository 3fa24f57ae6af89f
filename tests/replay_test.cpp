// The replay data (monitor/src/replay.cpp) from a synthetic run log (tests/replay_fixture.hpp):
// sampled positions agree with flown paths rebuilt here from the same messages and with the
// fixture's closed form, obstacles with the trefoil formula, collision markers with the report
// of computeMetrics; the trajectory ahead and robust mode's candidate are the right ones; long
// runs stay within max_points; bad input is an error that says what is wrong.
#include "mader_monitor/replay.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <sstream>
#include <string>

#include "replay_fixture.hpp"

namespace mader::monitor {
namespace {

using test::replayFixtureCurve;
using test::replayFixturePosition;

RunLog fixtureLog(bool robust, bool with_end = true) {
  std::stringstream ss;
  test::writeReplayFixture(ss, robust, with_end);
  RunLog log;
  ReadOptions opt;
  opt.strict = true;
  const std::string e = readRunLog(ss, &log, opt);
  EXPECT_EQ(e, "");
  return log;
}

// The trefoil of docs/scenarios.md, written out here.
Vec3 trefoil(double t) {
  const double s = 0.3, tau = t / 2.0 + 0.5;
  return Vec3(s * (std::sin(tau) + 2 * std::sin(2 * tau)) - 3,
              s * (std::cos(tau) - 2 * std::cos(2 * tau)) - 3, -s * std::sin(3 * tau) + 4);
}

TEST(Replay, SamplesEveryStepOverTheWindowWithItsEnd) {
  const RunLog log = fixtureLog(false);
  const ReplayData d = buildReplay(log);
  ASSERT_TRUE(d.ok()) << d.error;
  EXPECT_EQ(d.t_start, 0.0);
  EXPECT_EQ(d.t_end, 10.0);
  EXPECT_EQ(d.step, 0.05);
  ASSERT_EQ(d.times.size(), 201u);
  for (size_t k = 0; k < d.times.size(); ++k) EXPECT_NEAR(d.times[k], 0.05 * k, 1e-12);
  EXPECT_EQ(d.times.back(), 10.0);
  EXPECT_FALSE(d.robust);
  EXPECT_TRUE(d.candidate_ahead.empty());
}

TEST(Replay, AgentPositionsAreTheFlownPathsAndTheClosedForm) {
  const RunLog log = fixtureLog(false);
  // The flown paths again, from the log's committed trajectory lines.
  std::vector<FlownPath> paths;
  for (const auto& a : log.scenario.agents) paths.emplace_back(a.start);
  for (const TrajectoryRecord& r : log.trajectories) {
    if (!r.committed) continue;
    CommittedTrajectory m;
    m.seq = static_cast<std::int64_t>(r.seq);
    m.stamp = r.stamp;
    m.traj = r.traj;
    ASSERT_EQ(paths[static_cast<size_t>(r.id)].add(m), "");
  }
  ReplayOptions opt;
  opt.step = 0.03;
  const ReplayData d = buildReplay(log, opt);
  ASSERT_TRUE(d.ok()) << d.error;
  ASSERT_EQ(d.agent_positions.size(), 3u);
  for (size_t i = 0; i < 3; ++i) {
    ASSERT_EQ(d.agent_positions[i].size(), d.times.size());
    for (size_t k = 0; k < d.times.size(); ++k) {
      const double t = d.times[k];
      EXPECT_EQ(d.agent_positions[i][k], paths[i].position(t)) << "agent " << i << " t " << t;
      EXPECT_LT((d.agent_positions[i][k] - replayFixturePosition(static_cast<int>(i), t)).norm(),
                1e-12)
          << "agent " << i << " t " << t;
    }
  }
}

TEST(Replay, ObstaclePositionsAreTheirModel) {
  const ReplayData d = buildReplay(fixtureLog(false));
  ASSERT_TRUE(d.ok()) << d.error;
  ASSERT_EQ(d.obstacle_positions.size(), 1u);
  ASSERT_EQ(d.obstacle_positions[0].size(), d.times.size());
  for (size_t k = 0; k < d.times.size(); ++k) {
    EXPECT_LT((d.obstacle_positions[0][k] - trefoil(d.times[k])).norm(), 1e-12) << d.times[k];
  }
}

TEST(Replay, CollisionMarkersAreTheReportsEvents) {
  const RunLog log = fixtureLog(false);
  const ReplayData d = buildReplay(log);
  ASSERT_TRUE(d.ok()) << d.error;
  const Report r =
      computeMetrics(log.scenario, log.agents, 0.0, 10.0, MetricsOptions(), iterationStats(log));
  ASSERT_TRUE(r.ok()) << r.error;
  ASSERT_GE(r.events.size(), 1u);  // agents 0 and 1 meet at the origin at t = 4
  EXPECT_EQ(d.report.collision_events, r.collision_events);
  ASSERT_EQ(d.collisions.size(), r.events.size());
  for (size_t n = 0; n < r.events.size(); ++n) {
    const CollisionEvent& e = r.events[n];
    const ReplayMark& m = d.collisions[n];
    EXPECT_EQ(m.a.kind, e.a.kind);
    EXPECT_EQ(m.a.id, e.a.id);
    EXPECT_EQ(m.b.kind, e.b.kind);
    EXPECT_EQ(m.b.id, e.b.id);
    EXPECT_EQ(m.start, e.start);
    EXPECT_EQ(m.end, e.end);
    EXPECT_EQ(m.ratio, e.min_ratio);
    EXPECT_EQ(m.time, e.min_ratio_time);
  }
  const ReplayMark& m = d.collisions[0];
  EXPECT_EQ(m.a.id, 0);
  EXPECT_EQ(m.b.kind, ObjectKind::kAgent);
  EXPECT_EQ(m.b.id, 1);
  EXPECT_NEAR(m.time, 4.0, 1e-3);
  EXPECT_LT(m.start, 4.0);
  EXPECT_GT(m.end, 4.0);
  EXPECT_LT((m.pa - replayFixturePosition(0, m.time)).norm(), 1e-12);
  EXPECT_LT((m.pb - replayFixturePosition(1, m.time)).norm(), 1e-12);
  EXPECT_LT((m.pa - Vec3(0, 0, 1)).norm(), 0.01);  // where the paths cross
  // The closest pairs are the report's minima, with where both were then.
  ASSERT_TRUE(d.has_closest);
  EXPECT_EQ(d.closest.ratio, r.safety.ratio);
  EXPECT_EQ(d.closest.time, r.safety.time);
  ASSERT_TRUE(d.has_closest_agent_obstacle);
  EXPECT_EQ(d.closest_agent_obstacle.time, r.safety_agent_obstacle.time);
  EXPECT_EQ(d.closest_agent_obstacle.b.kind, r.safety_agent_obstacle.b.kind);
  EXPECT_EQ(d.closest_agent_obstacle.b.id, r.safety_agent_obstacle.b.id);
  const int ai = d.closest_agent_obstacle.a.id;
  EXPECT_LT((d.closest_agent_obstacle.pa - replayFixturePosition(ai, r.safety_agent_obstacle.time))
                .norm(),
            1e-12);
  // Arrival per agent: the report's (all three reach their goals and rest there).
  ASSERT_EQ(d.report.agents.size(), 3u);
  for (const AgentMetrics& a : d.report.agents) EXPECT_TRUE(a.reached) << a.id;
  EXPECT_NEAR(d.report.agents[2].arrival_time, 8.0, 1e-2);
}

TEST(Replay, TheTrajectoryAheadIsTheOneFlownThenOverItsRemainingHorizon) {
  const ReplayData d = buildReplay(fixtureLog(false));
  ASSERT_TRUE(d.ok()) << d.error;
  const int n = d.ahead_points;
  ASSERT_EQ(n, 24);
  for (size_t k = 0; k < d.times.size(); ++k) {
    const double t = d.times[k];
    // Agent 1 commits first at 0.5: nothing ahead before.
    EXPECT_EQ(d.committed_ahead[1][k].empty(), t < 0.5) << t;
    for (size_t i = 0; i < 3; ++i) {
      const auto& pts = d.committed_ahead[i][k];
      if (pts.empty()) continue;
      const PiecewisePolynomial& pp = (i == 0 && t >= 3.0)
                                          ? replayFixtureCurve(0).restricted(3.0, 7.0)
                                          : replayFixtureCurve(static_cast<int>(i));
      const double tm = pp.endTime();
      if (t >= tm) {  // ended: where it holds
        ASSERT_EQ(pts.size(), 1u) << i << " " << t;
        EXPECT_EQ(pts[0], pp.position(t));
        EXPECT_LT((pts[0] - pp.position(tm)).norm(), 1e-12);
        continue;
      }
      ASSERT_EQ(pts.size(), static_cast<size_t>(n));
      for (int j = 0; j < n; ++j) {
        const double s = t + (tm - t) * j / (n - 1);
        EXPECT_LT((pts[static_cast<size_t>(j)] - pp.position(s)).norm(), 1e-9) << i << " " << t;
      }
      EXPECT_LT((pts.back() - replayFixturePosition(static_cast<int>(i), 100.0)).norm(), 1e-9);
    }
  }
  for (size_t i = 0; i < 3; ++i) EXPECT_EQ(d.committed_ahead[i].back().size(), 1u);  // t = 10
}

TEST(Replay, RobustModeShowsTheCandidateWhileItIsPending) {
  const ReplayData d = buildReplay(fixtureLog(true));
  ASSERT_TRUE(d.ok()) << d.error;
  EXPECT_TRUE(d.robust);
  ASSERT_EQ(d.candidate_ahead.size(), 3u);
  int pending = 0;
  for (size_t k = 0; k < d.times.size(); ++k) {
    const double t = d.times[k];
    EXPECT_TRUE(d.candidate_ahead[0][k].empty());
    EXPECT_TRUE(d.candidate_ahead[1][k].empty());
    const bool expect = t >= 2.0 && t < 2.1 - 1e-9;
    EXPECT_EQ(!d.candidate_ahead[2][k].empty(), expect) << t;
    if (expect) {
      ++pending;
      EXPECT_LT((d.candidate_ahead[2][k].front() - replayFixturePosition(2, t)).norm(), 1e-9);
    }
  }
  EXPECT_EQ(pending, 2);  // t = 2.00 and 2.05
  // In the JSON, only in robust mode.
  EXPECT_TRUE(toJson(d)["agents"][0].contains("candidate"));
  EXPECT_FALSE(toJson(buildReplay(fixtureLog(false)))["agents"][0].contains("candidate"));
}

TEST(Replay, LongRunsAreSampledAtAMultipleOfTheStepWithinTheBound) {
  const RunLog log = fixtureLog(true);
  ReplayOptions opt;
  opt.step = 0.01;
  opt.max_points = 20000;
  const ReplayData d = buildReplay(log, opt);
  ASSERT_TRUE(d.ok()) << d.error;
  EXPECT_LE(d.points(), opt.max_points);
  EXPECT_GT(d.step, opt.step);
  const double m = d.step / opt.step;
  EXPECT_NEAR(m, std::round(m), 1e-9);
  EXPECT_EQ(d.step_asked, 0.01);
  EXPECT_EQ(d.times.back(), 10.0);
  for (size_t k = 0; k + 2 < d.times.size(); ++k) {
    EXPECT_NEAR(d.times[k + 1] - d.times[k], d.step, 1e-9);
  }
  // With the default bound the same run is sampled as asked.
  opt.max_points = ReplayOptions().max_points;
  EXPECT_EQ(buildReplay(log, opt).step, 0.01);
}

TEST(Replay, ALogWithoutAnEndIsShownUpToItsLastTime) {
  const RunLog log = fixtureLog(false, false);
  ASSERT_FALSE(log.has_end);
  const ReplayData d = buildReplay(log);
  ASSERT_TRUE(d.ok()) << d.error;
  EXPECT_EQ(d.t_start, 0.0);
  EXPECT_EQ(d.t_end, log.t_max);
  EXPECT_EQ(d.times.back(), log.t_max);
  EXPECT_FALSE(toJson(d)["window"]["has_end"].get<bool>());
}

TEST(Replay, BadInputIsAClearError) {
  const RunLog good = fixtureLog(false);
  auto errorWith = [&](const ReplayOptions& o) { return buildReplay(good, o).error; };
  ReplayOptions o;
  o.step = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(errorWith(o).find("step"), std::string::npos) << errorWith(o);
  for (double bad : {0.0, -0.05, 1e-6, 11.0, 1e300, std::numeric_limits<double>::infinity()}) {
    o.step = bad;
    EXPECT_NE(errorWith(o).find("options: step"), std::string::npos) << bad << ": " << errorWith(o);
  }
  o = ReplayOptions();
  o.ahead_points = 1;
  EXPECT_NE(errorWith(o).find("ahead_points"), std::string::npos);
  o = ReplayOptions();
  o.max_points = 10;
  EXPECT_NE(errorWith(o).find("max_points"), std::string::npos);
  o.max_points = 1000;  // valid, but 3 agents x 49 points + 1 obstacle per sample: ok
  EXPECT_EQ(errorWith(o), "");

  RunLog none;  // no scenario line
  EXPECT_EQ(buildReplay(none).error, "the log has no scenario record");
  RunLog empty = good;  // a scenario without agents
  empty.scenario.agents.clear();
  empty.agents.clear();
  EXPECT_EQ(buildReplay(empty).error, "the log's scenario has no agents");
  RunLog mismatch = good;
  mismatch.agents.pop_back();
  EXPECT_NE(buildReplay(mismatch).error.find("flown paths"), std::string::npos);
  RunLog reversed = good;
  reversed.end.t = -1.0;
  EXPECT_NE(buildReplay(reversed).error.find("window"), std::string::npos);
  reversed.end.t = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(buildReplay(reversed).error.find("not finite"), std::string::npos);
  RunLog bad_metrics = good;
  bad_metrics.scenario.agents[0].half_extent.x() = -1.0;
  EXPECT_EQ(buildReplay(bad_metrics).error.rfind("metrics: ", 0), 0u)
      << buildReplay(bad_metrics).error;
}

TEST(Replay, TheJsonRoundsPositionsAndThePageEmbedsItSafely) {
  RunLog log = fixtureLog(false);
  log.scenario.name = "a </script><b> name";
  const ReplayData d = buildReplay(log);
  ASSERT_TRUE(d.ok()) << d.error;
  const nlohmann::json j = toJson(d);
  EXPECT_EQ(j["format"], "mader-replay");
  ASSERT_EQ(j["times"].size(), d.times.size());
  ASSERT_EQ(j["agents"].size(), 3u);
  for (size_t i = 0; i < 3; ++i) {
    const auto& p = j["agents"][i]["p"];
    ASSERT_EQ(p.size(), 3 * d.times.size());
    for (size_t k = 0; k < d.times.size(); ++k) {
      for (int c = 0; c < 3; ++c) {
        EXPECT_NEAR(p[3 * k + static_cast<size_t>(c)].get<double>(), d.agent_positions[i][k][c],
                    0.5e-4 + 1e-12);
      }
    }
    ASSERT_EQ(j["agents"][i]["ahead"].size(), d.times.size());
  }
  EXPECT_EQ(j["marks"]["collisions"].size(), d.collisions.size());
  EXPECT_EQ(j["report"]["safety"]["collision_events"], d.report.collision_events);
  // Unbounded faces are null; this workspace is bounded.
  EXPECT_EQ(j["scenario"]["workspace"]["max"][2], 5.0);

  const std::string& tpl = replayTemplate();
  ASSERT_NE(tpl.find("__MADER_REPLAY_DATA__"), std::string::npos);
  std::string err = "x";
  const std::string html = renderReplayHtml(j, &err);
  EXPECT_EQ(err, "");
  ASSERT_FALSE(html.empty());
  EXPECT_EQ(html.find("__MADER_REPLAY_DATA__"), std::string::npos);
  EXPECT_NE(html.find("a <\\/script><b> name"), std::string::npos);
  auto count = [](const std::string& s, const std::string& w) {
    size_t n = 0;
    for (size_t at = s.find(w); at != std::string::npos; at = s.find(w, at + 1)) ++n;
    return n;
  };
  EXPECT_EQ(count(html, "</script>"), count(tpl, "</script>"));
  // Self-contained: nothing is fetched.
  for (const char* net : {"http://", "https://", "<link", "src="}) {
    EXPECT_EQ(html.find(net), std::string::npos) << net;
  }
  // The embedded text is the JSON again.
  const std::string open = "type=\"application/json\">";
  const size_t a = html.find(open) + open.size();
  const size_t b = html.find("</script>", a);
  EXPECT_EQ(nlohmann::json::parse(html.substr(a, b - a)), j);
}

}  // namespace
}  // namespace mader::monitor
