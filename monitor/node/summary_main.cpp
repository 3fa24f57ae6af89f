// mader-summary: aggregates the report.json of several runs into one line of figures
// (markdown table row, or a header with --header).
//   mader-summary [--label L] [--header] [--faults | --safety | --paper KIND] [--extra CELLS] DIR...
// --faults: the columns of the fault experiments (travel time, late, dropped and rejected
// messages, largest jump of a flown path) instead of the compute ones.
// --paper corridor|swarm|square|seeds: the columns of the MADER paper's figures (docs/paper.md):
// Table III's stops, time to goal and mean vx; Fig. 14/15's stops per agent, collisions, agents
// at goal and completion; Table IV's computation, execution and total times, distance and
// safety ratio; the demo's seeds. --extra appends cells (separated by |) to the row, for
// example the paper's figures beside ours.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <set>
#include <stdexcept>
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

// The sample standard deviation (n - 1) of the finite values; NaN for fewer than two.
double stddev(const std::vector<double>& v) {
  std::vector<double> f;
  for (double x : v)
    if (std::isfinite(x)) f.push_back(x);
  if (f.size() < 2) return NAN;
  const double m = mean(f);
  double s = 0;
  for (double x : f) s += (x - m) * (x - m);
  return std::sqrt(s / (f.size() - 1));
}
double finiteMean(const std::vector<double>& v) {
  std::vector<double> f;
  for (double x : v)
    if (std::isfinite(x)) f.push_back(x);
  return mean(f);
}
// printf of one number; "-" when it is not finite.
std::string fmt(const char* f, double x) {
  if (!std::isfinite(x)) return "-";
  char b[64];
  std::snprintf(b, sizeof b, f, x);
  return b;
}
// "mean ± sd" of the finite values (the sd "-" with fewer than two).
std::string meanSd(const std::vector<double>& v, const char* f = "%.2f") {
  return fmt(f, finiteMean(v)) + " ± " + fmt(f, stddev(v));
}

// The figures of the paper's tables and plots, from the runs' report.json (docs/paper.md).
struct PaperRuns {
  int runs = 0, bad = 0, clean = 0, reached = 0;
  long events = 0, agents = 0, at_goal = 0, starved = 0;
  double min_ratio = INFINITY, min_euclid = INFINITY;
  std::vector<double> stops, stops_per_agent, completion, mean_vx, distance;
  std::vector<double> first_departure, last_departure, first_arrival, execution;
  std::set<double> rates;  // report.json "rate" (simulation seconds per wall second)
};

void addRun(const json& r, PaperRuns* p) {
  if (r.value("end_reason", "") == "interrupted") throw std::runtime_error("the run was interrupted");
  ++p->runs;
  const double rate = num(r.value("rate", json()));
  if (!(rate > 0)) throw std::runtime_error("no rate");
  p->rates.insert(rate);
  const json& sw = r.at("swarm");
  const json& sf = r.at("safety");
  const json& agents = r.at("agents");
  if (!agents.is_array() || agents.empty()) throw std::runtime_error("no agents");
  const double events = num(sf.at("collision_events"));
  if (!std::isfinite(events)) throw std::runtime_error("no collision_events");
  p->events += static_cast<long>(events);
  if (events == 0) ++p->clean;
  const bool all = sw.value("all_reached", false);
  p->reached += all ? 1 : 0;
  const double stops = num(sw.at("total_stops"));
  p->stops.push_back(stops);
  p->stops_per_agent.push_back(stops / agents.size());
  p->distance.push_back(num(sw.at("total_distance")));
  p->min_ratio = std::min(p->min_ratio, num(sf.at("min").at("ratio"), INFINITY));
  p->min_euclid = std::min(
      p->min_euclid,
      num(sf.value("agent_agent_euclidean", json::object()).value("ratio", json()), INFINITY));
  p->agents += static_cast<long>(agents.size());
  std::vector<double> vx;
  for (const json& a : agents) {
    if (a.value("reached", false)) ++p->at_goal;
    const json v = a.value("mean_velocity", json::array());
    if (v.is_array() && !v.empty()) vx.push_back(num(v[0]));
  }
  if (r.value("starved", false)) ++p->starved;
  if (!all) return;  // the times to the goal are of the runs that completed
  const double total = num(sw.at("completion_time"));
  const double first = num(sw.value("first_departure", json()));
  p->completion.push_back(total);
  p->mean_vx.push_back(finiteMean(vx));
  p->first_departure.push_back(first);
  p->last_departure.push_back(num(sw.value("last_departure", json())));
  p->first_arrival.push_back(num(sw.value("first_arrival", json())));
  p->execution.push_back(total - first);
}

// The columns of each kind, after "cell", "runs" and "rate" (the runs' rates).
std::vector<std::string> paperColumns(const std::string& kind) {
  if (kind == "corridor") {
    return {"stops", "time to goal s", "mean vx m/s", "collision-free runs", "collision events",
            "runs at goal", "starved runs"};
  }
  if (kind == "swarm") {
    return {"stops per agent", "collision-free runs", "collision events", "agents at goal %",
            "completion s", "min safety ratio (box)", "starved runs"};
  }
  if (kind == "square") {
    return {"computation s (t1st start)", "t_last start s", "t_1st end s",
            "execution s (t_last end - t_1st start)", "total s (t_last end)", "total distance m",
            "safety ratio, Euclidean", "safety ratio, box", "collision-free runs", "runs at goal",
            "starved runs"};
  }
  return {"collision-free runs", "runs with all agents at goal", "collision events",
          "agents at goal", "completion s (median)", "min safety ratio (box)", "starved runs"};
}

// The header; extra: more column names, separated by |.
void paperHeader(const std::string& kind, const std::string& extra) {
  std::vector<std::string> cols = {"cell", "runs", "rate"};
  for (const std::string& c : paperColumns(kind)) cols.push_back(c);
  std::string h = "|", sep = "|";
  for (const std::string& c : cols) {
    h += " " + c + " |";
    sep += "---|";
  }
  if (!extra.empty()) {
    h += " " + extra + " |";
    sep += "---|";
    for (char c : extra) sep += c == '|' ? "---|" : "";
  }
  std::printf("%s\n%s\n", h.c_str(), sep.c_str());
}

std::string paperRow(const std::string& kind, const std::string& label, const PaperRuns& p) {
  const std::string runs =
      std::to_string(p.runs) + (p.bad ? " (+" + std::to_string(p.bad) + " without report)" : "");
  std::string rates;
  for (double r : p.rates) rates += (rates.empty() ? "" : ", ") + fmt("%g", r);
  const std::string head = "| " + label + " | " + runs + " | " + (rates.empty() ? "-" : rates) + " | ";
  const std::string of = "/" + std::to_string(p.runs);
  if (kind == "corridor") {
    return head + meanSd(p.stops) + " | " + meanSd(p.completion) + " | " + meanSd(p.mean_vx) +
           " | " + std::to_string(p.clean) + of + " | " + std::to_string(p.events) + " | " +
           std::to_string(p.reached) + of + " | " + std::to_string(p.starved) + " |";
  }
  const double at_goal = p.agents > 0 ? 100.0 * p.at_goal / p.agents : NAN;
  if (kind == "swarm") {
    return head + meanSd(p.stops_per_agent, "%.3f") + " | " + std::to_string(p.clean) + of +
           " | " + std::to_string(p.events) + " | " + fmt("%.1f", at_goal) + " | " +
           meanSd(p.completion) + " | " + fmt("%.3f", p.min_ratio) + " | " +
           std::to_string(p.starved) + " |";
  }
  if (kind == "square") {
    return head + fmt("%.3f", finiteMean(p.first_departure)) + " | " +
           fmt("%.3f", finiteMean(p.last_departure)) + " | " +
           fmt("%.3f", finiteMean(p.first_arrival)) + " | " + fmt("%.3f", finiteMean(p.execution)) +
           " | " + fmt("%.3f", finiteMean(p.completion)) + " | " +
           fmt("%.3f", finiteMean(p.distance)) + " | " + fmt("%.3f", p.min_euclid) + " | " +
           fmt("%.3f", p.min_ratio) + " | " + std::to_string(p.clean) + of + " | " +
           std::to_string(p.reached) + of + " | " + std::to_string(p.starved) + " |";
  }
  return head + std::to_string(p.clean) + of + " | " + std::to_string(p.reached) + of + " | " +
         std::to_string(p.events) + " | " + std::to_string(p.at_goal) + "/" +
         std::to_string(p.agents) + " | " + fmt("%.2f", median(p.completion)) + " | " +
         fmt("%.3f", p.min_ratio) + " | " + std::to_string(p.starved) + " |";
}
}  // namespace

int main(int argc, char** argv) {
  std::string label = "runs";
  std::vector<std::string> dirs;
  bool header = false, faults = false, safety = false;
  std::string paper, extra;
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
  app.add_option("--paper", paper,
                 "the columns of the MADER paper's figures (docs/paper.md): corridor (Table III), "
                 "swarm (Fig. 14/15), square (Table IV) or seeds (the demo's seeds)")
      ->check(CLI::IsMember({"corridor", "swarm", "square", "seeds"}));
  app.add_option("--extra", extra,
                 "cells appended to the row (and, with --header, column names appended to the "
                 "header), separated by |");
  app.add_option("dirs", dirs, "run folders, each with a report.json")->type_name("DIR");
  if (const int rc = mader::cli::parse(app, argc, argv); rc >= 0) return rc;
  if (static_cast<int>(faults) + static_cast<int>(safety) + static_cast<int>(!paper.empty()) > 1) {
    std::fprintf(stderr, "mader-summary: --faults, --safety and --paper are exclusive\n");
    return 2;
  }
  if (!paper.empty()) {
    if (header) paperHeader(paper, extra);
    if (dirs.empty()) {
      if (header) return 0;
      std::fprintf(stderr, "mader-summary: no run folder\n");
      return 2;
    }
    PaperRuns p;
    for (const std::string& d : dirs) {
      std::ifstream f(d + "/report.json");
      try {
        if (!f) throw std::runtime_error("cannot open");
        json r;
        f >> r;
        if (r.contains("error")) throw std::runtime_error(r["error"].dump());
        addRun(r, &p);
      } catch (const std::exception& e) {
        std::fprintf(stderr, "mader-summary: %s/report.json: %s\n", d.c_str(), e.what());
        p.runs -= p.runs > 0 && static_cast<int>(p.stops.size()) < p.runs ? 1 : 0;
        ++p.bad;
      }
    }
    std::string row = paperRow(paper, label, p);
    if (!extra.empty()) row += " " + extra + " |";
    std::printf("%s\n", row.c_str());
    return p.bad > 0 ? 1 : 0;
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
