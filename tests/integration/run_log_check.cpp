// run_log_check: reads the run.jsonl of a real run with readRunLog and checks it against the
// run's report.json (tests/integration/run_log_run.sh runs it after a swap):
//   run_log_check DIR --agents N
// Every line is valid (strict read); header, scenario and end record are there; every agent has
// committed trajectories, states and stats; the obstacles' true motion is the scenario's models
// at 100 Hz; every flown path rebuilds from the log and ends at its goal; and the metrics
// recomputed from the log alone equal those in report.json. Exits 0 when all hold, else 1 with
// one line per failed check.
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "mader_monitor/flown.hpp"
#include "mader_monitor/metrics.hpp"
#include "mader_monitor/run_log.hpp"
#include "mader_scenario/scenario.hpp"

using namespace mader;
using namespace mader::monitor;

namespace {

int failures = 0;

void check(bool ok, const std::string& what) {
  if (!ok) {
    std::cerr << "run_log_check: FAILED: " << what << "\n";
    ++failures;
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 4 || std::string(argv[2]) != "--agents") {
    std::cerr << "usage: run_log_check DIR --agents N\n";
    return 2;
  }
  const std::string dir = argv[1];
  const int agents = std::atoi(argv[3]);

  RunLog log;
  ReadOptions strict;
  strict.strict = true;
  const std::string error = readRunLogFile(dir + "/run.jsonl", &log, strict);
  if (!error.empty()) {
    std::cerr << "run_log_check: FAILED: " << error << "\n";
    for (const SkippedLine& s : log.skipped_lines) std::cerr << "  " << toString(s) << "\n";
    return 1;
  }
  nlohmann::json report;
  {
    std::ifstream in(dir + "/report.json");
    report = nlohmann::json::parse(in, nullptr, false);
    if (report.is_discarded()) {
      std::cerr << "run_log_check: FAILED: " << dir << "/report.json is not JSON\n";
      return 1;
    }
  }

  // Header, scenario, end.
  check(log.header.writer == "mader-monitor", "header writer \"" + log.header.writer + "\"");
  check(log.header.version == kRunLogVersion, "header version");
  check(log.header.rate == report.value("rate", -1.0), "header rate differs from the report's");
  check(log.unknown_types.empty(), "record types unknown to the reader");
  check(log.has_scenario, "no scenario record");
  check(static_cast<int>(log.scenario.agents.size()) == agents,
        "scenario has " + std::to_string(log.scenario.agents.size()) + " agents, expected " +
            std::to_string(agents));
  check(log.has_end, "no end record");
  check(log.end.reason == EndReason::kAllAtGoal,
        std::string("end reason ") + toString(log.end.reason));
  check(report.value("end_reason", "") == toString(log.end.reason),
        "end reason differs from the report's");
  check(log.end.agent_trajectories == log.trajectories.size(),
        "end record counts " + std::to_string(log.end.agent_trajectories) +
            " agent trajectories, the log has " + std::to_string(log.trajectories.size()));
  {
    // The YAML copy of the scenario reads back to the same agents.
    scenario::Scenario from_yaml;
    const std::string e = scenario::parseScenario(log.scenario_yaml, &from_yaml);
    check(e.empty(), "scenario yaml: " + e);
    check(from_yaml.agents.size() == log.scenario.agents.size(), "scenario yaml: agents");
    for (size_t i = 0;
         e.empty() && i < std::min(from_yaml.agents.size(), log.scenario.agents.size()); ++i) {
      check(from_yaml.agents[i].start == log.scenario.agents[i].start &&
                from_yaml.agents[i].goal == log.scenario.agents[i].goal,
            "scenario yaml: agent " + std::to_string(i) + " differs");
    }
    check(from_yaml.dynamic_obstacles.size() == log.scenario.dynamic_obstacles.size(),
          "scenario yaml: dynamic obstacles");
  }

  // Per agent: committed trajectories, states, stats; the flown path.
  const double t0 = log.end.t_start, t1 = log.end.t;
  std::map<int, size_t> index;
  for (size_t i = 0; i < log.scenario.agents.size(); ++i) index[log.scenario.agents[i].id] = i;
  const size_t n = log.scenario.agents.size();
  std::vector<long> committed(n, 0), states(n, 0), stats(n, 0), commits(n, 0);
  std::vector<const StateRecord*> last_state(n, nullptr);
  for (const TrajectoryRecord& r : log.trajectories) {
    check(r.kind == TrajectoryKind::kAgent && index.count(r.id), "trajectory of an unknown agent");
    if (index.count(r.id) && r.committed) ++committed[index[r.id]];
  }
  for (const StateRecord& s : log.states) {
    if (!index.count(s.id)) continue;
    ++states[index[s.id]];
    const StateRecord*& last = last_state[index[s.id]];
    if (last == nullptr || s.t >= last->t) last = &s;
  }
  for (const StatsRecord& s : log.stats) {
    if (!index.count(s.id)) continue;
    ++stats[index[s.id]];
    if (s.outcome == "committed") ++commits[index[s.id]];
    // The planning thread's CPU time over the span of total_ms: measured, and at most the wall
    // time (two clocks of their own granularity: 2% and 0.1 ms of slack).
    check(std::isfinite(s.cpu_ms) && s.cpu_ms >= 0.0 && s.cpu_ms <= 1.02 * s.total_ms + 0.1,
          "agent " + std::to_string(s.id) + ": iteration " + std::to_string(s.iteration) +
              ": cpu_ms " + std::to_string(s.cpu_ms) + " for total_ms " +
              std::to_string(s.total_ms));
  }
  for (size_t i = 0; i < n; ++i) {
    const scenario::AgentSpec& a = log.scenario.agents[i];
    const std::string who = "agent " + std::to_string(a.id) + ": ";
    check(committed[i] > 0, who + "no committed trajectory");
    check(states[i] > 0, who + "no state");
    check(stats[i] > 0 && commits[i] > 0, who + "no stats with a commit");
    check(last_state[i] != nullptr && last_state[i]->status == AgentStatus::kGoal,
          who + "last state is not \"goal\"");
    const FlownPath& path = log.agents[i];
    check(!path.messages().empty(), who + "the flown path has no message");
    check(static_cast<long>(path.messages().size()) + path.duplicates() == committed[i],
          who + "the flown path holds " + std::to_string(path.messages().size()) + " + " +
              std::to_string(path.duplicates()) + " duplicates of " + std::to_string(committed[i]) +
              " committed trajectories");
    check(path.position(t0 - 1.0) == a.start, who + "the flown path does not begin at its start");
    const double miss = (path.position(t1) - a.goal).norm();
    check(miss <= log.scenario.goal_radius,
          who + "the flown path ends " + std::to_string(miss) + " m from its goal");
    for (double t = t0; t <= t1; t += 0.01) {
      if (!path.position(t).allFinite()) {
        check(false, who + "the flown path is not finite at t = " + std::to_string(t));
        break;
      }
    }
  }

  // The obstacles' true motion: the scenario's models, every 10 ms.
  std::map<int, const scenario::ObstacleSpec*> obstacle;
  for (const auto& o : log.scenario.dynamic_obstacles) obstacle[o.id] = &o;
  std::map<int, std::vector<double>> truth_times;
  for (const ObstacleTruthRecord& r : log.obstacle_truth) {
    auto it = obstacle.find(r.id);
    if (it == obstacle.end()) {
      check(false, "obstacle_truth of an unknown obstacle " + std::to_string(r.id));
      continue;
    }
    truth_times[r.id].push_back(r.t);
    if (r.p != it->second->model.position(r.t) || r.half_extent != it->second->model.half_extent) {
      check(false, "obstacle " + std::to_string(r.id) + " at t = " + std::to_string(r.t) +
                       " is not where its model puts it");
    }
  }
  check(truth_times.size() == log.scenario.dynamic_obstacles.size(),
        "an obstacle has no obstacle_truth");
  for (const auto& [id, ts] : truth_times) {
    const double expected = std::floor(t1 / 0.01) + 1.0;
    check(std::fabs(static_cast<double>(ts.size()) - expected) <= 2.0,
          "obstacle " + std::to_string(id) + ": " + std::to_string(ts.size()) +
              " obstacle_truth records, expected about " + std::to_string(expected));
    for (size_t k = 1; k < ts.size(); ++k) {
      if (std::fabs(ts[k] - ts[k - 1] - 0.01) > 1e-9) {
        check(false, "obstacle " + std::to_string(id) + ": obstacle_truth not every 10 ms");
        break;
      }
    }
  }

  // The log alone reproduces the report's metrics.
  const Report rep =
      computeMetrics(log.scenario, log.agents, t0, t1, MetricsOptions(), iterationStats(log));
  check(rep.ok(), "metrics from the log: " + rep.error);
  if (rep.ok()) {
    const nlohmann::json mine = toJson(rep);
    for (auto it = mine.begin(); it != mine.end(); ++it) {
      check(report.contains(it.key()) && report[it.key()] == it.value(),
            "report.json's \"" + it.key() + "\" differs from the metrics recomputed from the log");
    }
    check(rep.collision_events == 0, "collisions in the log");
  }

  std::cout << "run_log_check: " << log.lines << " lines: " << log.trajectories.size()
            << " trajectories, " << log.states.size() << " states, " << log.stats.size()
            << " stats, " << log.obstacle_truth.size() << " obstacle_truth; " << n
            << " flown paths rebuilt; " << (failures ? "FAILED" : "ok") << "\n";
  return failures ? 1 : 0;
}
