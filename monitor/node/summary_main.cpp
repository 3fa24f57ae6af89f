// mader-summary: aggregates the report.json of several runs into one line of figures
// (markdown table row, or a header with --header).
//   mader-summary [--label L] [--header] [--faults] DIR...
// --faults: the columns of the fault experiments (travel time, late, dropped and rejected
// messages, largest jump of a flown path) instead of the compute ones.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "mader/statistics.hpp"
#include "mader_cli/cli.hpp"

using nlohmann::json;

namespace {
// Of the finite values; NaN when there is none.
double median(std::vector<double> v) { return mader::quantile(std::move(v), 0.5); }
double mean(const std::vector<double>& v) {
  if (v.empty()) return NAN;
  double s = 0;
  for (double x : v) s += x;
  return s / v.size();
}
double num(const json& j, double fallback = NAN) { return j.is_number() ? j.get<double>() : fallback; }
}  // namespace

int main(int argc, char** argv) {
  std::string label = "runs";
  std::vector<std::string> dirs;
  bool header = false, faults = false, safety = false;
  CLI::App app{
      "Aggregates the report.json of several runs into one markdown table row (or a header\n"
      "with --header).",
      "mader-summary"};
  app.add_option("--label", label, "the row's first cell")
      ->capture_default_str()
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  app.add_flag("--header", header, "print the table's header first");
  app.add_flag("--faults", faults,
               "the fault experiments' columns (travel time, late, dropped and rejected messages, "
               "largest jump) instead of the compute ones");
  app.add_flag("--safety", safety,
               "the safety cells' columns (workspace violations, agents at goal, compute share, "
               "starved runs, escapes) instead of the compute ones");
  app.add_option("dirs", dirs, "run folders, each with a report.json")->type_name("DIR");
  if (const int rc = mader::cli::parse(app, argc, argv); rc >= 0) return rc;
  if (faults && safety) {
    std::fprintf(stderr, "mader-summary: --faults and --safety are exclusive\n");
    return 2;
  }
  if (header && safety) {
    std::printf("| cell | runs | collision-free runs | collision events | workspace violations | "
                "agents at goal | completion s (median) | min safety ratio | CPU share (median) | "
                "over budget + deadline %% | starved runs | escapes/run |\n");
    std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    if (dirs.empty()) return 0;
  } else if (header && faults) {
    std::printf("| cell | runs | collision-free runs | collision-free agents %% | all reached | "
                "mean travel time s | stops/run | late msgs/run | dropped msgs/run | "
                "rejected msgs/run | max jump m | min safety ratio |\n");
    std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    if (dirs.empty()) return 0;
  } else if (header) {
    std::printf("| cell | runs | collision-free runs | all reached | collision-free agents %% | "
                "completion s (mean, median) | total distance m | stops/run | min safety ratio | "
                "compute ms median / p95 | commit rate |\n");
    std::printf("|---|---|---|---|---|---|---|---|---|---|---|\n");
    if (dirs.empty()) return 0;
  }
  int runs = 0, clean = 0, reached = 0, bad = 0;
  std::vector<double> completion, distance, stops, cf_agents, med_ms, p95_ms, commit;
  std::vector<double> travel, late, dropped, rejected;
  std::vector<double> share, late_frac, escapes;
  long events = 0, ws_violations = 0, at_goal = 0, agents = 0, starved = 0;
  double max_jump = 0.0;
  double min_ratio = INFINITY;
  for (const std::string& d : dirs) {
    std::ifstream f(d + "/report.json");
    json r;
    try {
      f >> r;
    } catch (const std::exception&) {
      ++bad;
      continue;
    }
    ++runs;
    const json& sw = r["swarm"];
    const json& sf = r["safety"];
    if (num(sf["collision_events"], 1) == 0) ++clean;
    if (sw.value("all_reached", false)) {
      ++reached;
      completion.push_back(num(sw["completion_time"]));
    }
    distance.push_back(num(sw["total_distance"]));
    stops.push_back(num(sw["total_stops"]));
    cf_agents.push_back(num(sw["collision_free_percent"]));
    min_ratio = std::min(min_ratio, num(sf["min"]["ratio"], INFINITY));
    med_ms.push_back(num(r["compute"]["total_ms"]["median"]));
    p95_ms.push_back(num(r["compute"]["total_ms"]["p95"]));
    commit.push_back(num(r["compute"]["commit_rate"]));
    // Travel time: each agent's arrival, averaged over the agents that arrived.
    std::vector<double> arr;
    for (const json& a : r["agents"]) {
      if (a.value("reached", false)) arr.push_back(num(a["arrival_time"]));
      max_jump = std::max(max_jump, num(a["max_position_jump"], 0.0));
    }
    if (!arr.empty()) travel.push_back(mean(arr));
    events += static_cast<long>(num(sf["collision_events"], 0));
    ws_violations += static_cast<long>(num(r.value("workspace", json::object()).value("violations", json(0)), 0));
    agents += static_cast<long>(r["agents"].size());
    at_goal += static_cast<long>(arr.size());
    if (r.value("starved", false)) ++starved;
    const json sh = r["compute"].value("share", json::object());
    share.push_back(num(sh.value("share_median", json())));
    late_frac.push_back(100.0 * (num(sh.value("over_budget_fraction", json(0)), 0) +
                                 num(sh.value("deadline_fraction", json(0)), 0)));
    escapes.push_back(num(r["compute"]["outcomes"].value("escape_committed", json(0)), 0));
    const json fj = r.value("faults", json::object());
    late.push_back(num(fj.value("late", json(0))));
    dropped.push_back(num(fj.value("dropped", json(0))));
    rejected.push_back(num(r["rejected_samples"], 0.0));
  }
  if (safety) {
    std::printf("| %s | %d%s | %d | %ld | %ld | %ld/%ld | %.2f | %.3f | %.2f | %.1f | %ld | %.1f |\n",
                label.c_str(), runs,
                bad ? (" (+" + std::to_string(bad) + " without report)").c_str() : "", clean, events,
                ws_violations, at_goal, agents, median(completion), min_ratio, median(share),
                median(late_frac), starved, mean(escapes));
    return bad > 0 ? 1 : 0;
  }
  if (faults) {
    std::printf("| %s | %d%s | %d | %.1f | %d | %.2f | %.2f | %.1f | %.1f | %.1f | %.2g | %.3f |\n",
                label.c_str(), runs,
                bad ? (" (+" + std::to_string(bad) + " without report)").c_str() : "", clean,
                mean(cf_agents), reached, mean(travel), mean(stops), mean(late), mean(dropped),
                mean(rejected), max_jump, min_ratio);
    return bad > 0 ? 1 : 0;
  }
  std::printf("| %s | %d%s | %d | %d | %.1f | %.2f, %.2f | %.1f | %.2f | %.3f | %.1f / %.1f | %.3f |\n",
              label.c_str(), runs, bad ? (" (+" + std::to_string(bad) + " without report)").c_str() : "",
              clean, reached, mean(cf_agents), mean(completion), median(completion), mean(distance),
              mean(stops), min_ratio, median(med_ms), median(p95_ms), mean(commit));
  return bad > 0 ? 1 : 0;
}
