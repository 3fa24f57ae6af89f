// mader-plots: the numbers behind the figures of a run or a sweep (docs/plots.md), as JSON for
// launcher/mader_launch/draw.py, which only draws them; and a run's scene as an MCAP file for
// Foxglove.
//   mader-plots OUT [--step S] [--scene-rate HZ] [--no-mcap]
//       OUT/run.jsonl -> OUT/plots/series.json (computeSeries, and the collision events of
//       computeMetrics) and OUT/run.mcap (writeSceneMcap)
//   mader-plots --faults-sweep DIR
//       DIR/delay<D>-<mode>/run*/report.json -> DIR/plots/faults_delay.json
//   mader-plots --corridor-sweep DIR [--step S]
//       DIR/corridor<N>-<basis>/run*/run.jsonl -> DIR/plots/corridor_speed.json
// Exit status: 0 on success, 1 when an input cannot be read or gives nothing, 2 on a bad command
// line.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <string>
#include <vector>

#include "mader_cli/cli.hpp"
#include "mader_monitor/metrics.hpp"
#include "mader_monitor/run_log.hpp"
#include "mader_monitor/scene.hpp"

namespace fs = std::filesystem;
using nlohmann::json;
using namespace mader::monitor;

namespace {

int fail(const std::string& what) {
  std::fprintf(stderr, "mader-plots: %s\n", what.c_str());
  return 1;
}

json num(double x) { return std::isfinite(x) ? json(x) : json(); }

// Writes j to path (creating its folder); empty on success.
std::string writeJson(const fs::path& path, const json& j) {
  std::error_code ec;
  fs::create_directories(path.parent_path(), ec);
  if (ec) return path.parent_path().string() + ": " + ec.message();
  std::ofstream f(path);
  f << j.dump() << "\n";
  f.close();
  if (!f) return path.string() + ": cannot write";
  return {};
}

// The window of a log: its end record's, else [max(0, first time), last time] of what it holds.
bool logWindow(const RunLog& log, double* t0, double* t1) {
  if (log.has_end) {
    *t0 = log.end.t_start;
    *t1 = log.end.t;
    return true;
  }
  if (!std::isfinite(log.t_min) || !std::isfinite(log.t_max)) return false;
  *t0 = std::max(0.0, log.t_min);
  *t1 = log.t_max;
  return *t1 >= *t0;
}

int runPlots(const fs::path& out, double step, double scene_rate, bool mcap) {
  RunLog log;
  ReadOptions ro;
  ro.keep_states = false;
  ro.keep_obstacle_truth = false;
  ro.keep_trajectories = false;
  if (std::string e = readRunLogFile((out / "run.jsonl").string(), &log, ro); !e.empty()) {
    return fail((out / "run.jsonl").string() + ": " + e);
  }
  double t0 = 0, t1 = 0;
  if (!logWindow(log, &t0, &t1)) return fail((out / "run.jsonl").string() + ": no time window");
  const std::vector<IterationStats> its = iterationStats(log);
  SeriesOptions so;
  so.step = step;
  const RunSeries series = computeSeries(log.scenario, log.agents, t0, t1, so, its);
  if (!series.ok()) return fail("series: " + series.error);
  json j = toJson(series);
  // The collision events of the report (computeMetrics with its default grid), for shading.
  MetricsOptions mo;
  if (std::string e = deadWindowsOf(log, &mo.dead); !e.empty()) {
    return fail((out / "run.jsonl").string() + ": the kill and restart events: " + e);
  }
  const Report rep = computeMetrics(log.scenario, log.agents, t0, t1, mo, its);
  if (!rep.ok()) return fail("metrics: " + rep.error);
  json events = json::array();
  for (const CollisionEvent& e : rep.events) {
    events.push_back({{"a", e.a.id},
                      {"b_kind", toString(e.b.kind)},
                      {"b", e.b.id},
                      {"start", num(e.start)},
                      {"end", num(e.end)},
                      {"min_ratio", num(e.min_ratio)},
                      {"dead_agent", e.dead_agent}});
  }
  j["events"] = events;
  j["collision_events"] = rep.collision_events;
  j["run"] = {{"name", log.scenario.name},
              {"rate", log.header.rate},
              {"complete", log.has_end},
              {"reason", log.has_end ? toString(log.end.reason) : "no end record"}};
  j["workspace"] = {{"min",
                     {num(log.scenario.workspace.min.x()), num(log.scenario.workspace.min.y()),
                      num(log.scenario.workspace.min.z())}},
                    {"max",
                     {num(log.scenario.workspace.max.x()), num(log.scenario.workspace.max.y()),
                      num(log.scenario.workspace.max.z())}}};
  if (std::string e = writeJson(out / "plots" / "series.json", j); !e.empty()) return fail(e);
  std::printf("mader-plots: %s/plots/series.json (%zu samples every %.3f s, %d collision events)\n",
              out.string().c_str(), series.t.size(), series.step, rep.collision_events);
  if (!mcap) return 0;
  SceneOptions sc;
  sc.rate_hz = scene_rate;
  const fs::path mcap_path = out / "run.mcap";
  std::ofstream f(mcap_path, std::ios::binary);
  if (!f) return fail(mcap_path.string() + ": cannot write");
  const SceneWriteResult w = writeSceneMcap(log.scenario, log.agents, t0, t1, f, sc);
  if (!w.ok()) {
    f.close();
    fs::remove(mcap_path);
    return fail(mcap_path.string() + ": " + w.error);
  }
  std::printf("mader-plots: %s (%lld /scene messages, t = %.3f..%.3f s)\n",
              mcap_path.string().c_str(), w.scene_messages, w.t0, w.t1);
  return 0;
}

// The run folders of a cell, in run order (run1, run2, ..., run10).
std::vector<fs::path> runDirs(const fs::path& cell) {
  std::vector<std::pair<long, fs::path>> v;
  static const std::regex re("run([0-9]+)");
  for (const auto& d : fs::directory_iterator(cell)) {
    std::smatch m;
    const std::string name = d.path().filename().string();
    if (d.is_directory() && std::regex_match(name, m, re)) v.push_back({std::stol(m[1]), d.path()});
  }
  std::sort(v.begin(), v.end());
  std::vector<fs::path> out;
  for (auto& [k, p] : v) out.push_back(p);
  return out;
}

// Cells of DIR whose names match re, sorted by name.
std::vector<std::pair<fs::path, std::smatch>> cells(const fs::path& dir, const std::regex& re,
                                                    std::vector<std::string>* names) {
  std::vector<std::pair<fs::path, std::smatch>> out;
  for (const auto& d : fs::directory_iterator(dir)) {
    if (!d.is_directory()) continue;
    names->push_back(d.path().filename().string());
  }
  std::sort(names->begin(), names->end());
  for (const std::string& n : *names) {
    std::smatch m;
    if (std::regex_match(n, m, re)) out.push_back({dir / n, m});
  }
  return out;
}

int faultsSweep(const fs::path& dir) {
  if (!fs::is_directory(dir)) return fail(dir.string() + ": not a folder");
  std::vector<std::string> names;
  const auto cs = cells(dir, std::regex("delay([0-9]+)-(mader|robust)"), &names);
  json list = json::array();
  for (const auto& [path, m] : cs) {
    int runs = 0, clean = 0, bad = 0;
    std::vector<double> agents_pct;
    for (const fs::path& r : runDirs(path)) {
      std::ifstream f(r / "report.json");
      json rep;
      try {
        f >> rep;
        if (rep.contains("error")) throw std::runtime_error(rep["error"].dump());
        const json& ev = rep.at("safety").at("collision_events");
        if (!ev.is_number_integer()) throw std::runtime_error("no safety.collision_events");
        ++runs;
        clean += ev.get<long>() == 0 ? 1 : 0;
        const json& pct = rep.at("swarm").at("collision_free_percent");
        if (pct.is_number()) agents_pct.push_back(pct.get<double>());
      } catch (const std::exception& e) {
        std::fprintf(stderr, "mader-plots: %s/report.json: %s (not counted)\n", r.string().c_str(),
                     e.what());
        ++bad;
      }
    }
    if (runs == 0) continue;
    double mean = 0;
    for (double x : agents_pct) mean += x / static_cast<double>(agents_pct.size());
    list.push_back({{"label", path.filename().string()},
                    {"delay_ms", std::stol(m[1])},
                    {"mode", m[2].str()},
                    {"runs", runs},
                    {"runs_without_report", bad},
                    {"collision_free_runs", clean},
                    {"collision_free_percent", 100.0 * clean / runs},
                    {"collision_free_agents_percent", agents_pct.empty() ? json() : json(mean)}});
  }
  if (list.empty()) return fail(dir.string() + ": no delay<D>-<mode> cell with a report");
  std::sort(list.begin(), list.end(), [](const json& a, const json& b) {
    return std::make_pair(a["mode"].get<std::string>(), a["delay_ms"].get<long>()) <
           std::make_pair(b["mode"].get<std::string>(), b["delay_ms"].get<long>());
  });
  const fs::path p = dir / "plots" / "faults_delay.json";
  if (std::string e = writeJson(p, {{"cells", list}}); !e.empty()) return fail(e);
  std::printf("mader-plots: %s (%zu cells)\n", p.string().c_str(), list.size());
  return 0;
}

int corridorSweep(const fs::path& dir, double step) {
  if (!fs::is_directory(dir)) return fail(dir.string() + ": not a folder");
  std::vector<std::string> names;
  const auto cs = cells(dir, std::regex("corridor([0-9]+)-([a-z]+)"), &names);
  json list = json::array();
  for (const auto& [path, m] : cs) {
    json runs = json::array();
    json v_max;
    for (const fs::path& r : runDirs(path)) {
      RunLog log;
      ReadOptions ro;
      ro.keep_states = false;
      ro.keep_obstacle_truth = false;
      ro.keep_trajectories = false;
      double t0 = 0, t1 = 0;
      const std::string e = readRunLogFile((r / "run.jsonl").string(), &log, ro);
      if (!e.empty() || log.agents.empty() || !logWindow(log, &t0, &t1)) {
        std::fprintf(stderr, "mader-plots: %s/run.jsonl: %s (left out)\n", r.string().c_str(),
                     e.empty() ? "no agent or no time window" : e.c_str());
        continue;
      }
      SeriesOptions so;
      so.step = step;
      // The corridor's one agent (the first when there are more).
      const RunSeries s = computeSeries(log.scenario, log.agents, t0, t1, so);
      if (!s.ok()) {
        std::fprintf(stderr, "mader-plots: %s: %s (left out)\n", r.string().c_str(),
                     s.error.c_str());
        continue;
      }
      const AgentSeries& a = s.agents.front();
      json t = json::array(), x = json::array(), vx = json::array();
      for (size_t j = 0; j < s.t.size(); ++j) {
        t.push_back(s.t[j]);
        x.push_back(a.p[j].x());
        vx.push_back(a.v[j].x());
      }
      v_max = {a.v_max.x(), a.v_max.y(), a.v_max.z()};
      runs.push_back(
          {{"run", r.filename().string()}, {"agent", a.id}, {"t", t}, {"x", x}, {"vx", vx}});
    }
    if (runs.empty()) continue;
    list.push_back({{"label", path.filename().string()},
                    {"obstacles", std::stol(m[1])},
                    {"basis", m[2].str()},
                    {"v_max", v_max},
                    {"runs", runs}});
  }
  if (list.empty()) return fail(dir.string() + ": no corridor<N>-<basis> cell with a run log");
  const fs::path p = dir / "plots" / "corridor_speed.json";
  if (std::string e = writeJson(p, {{"cells", list}}); !e.empty()) return fail(e);
  std::printf("mader-plots: %s (%zu cells)\n", p.string().c_str(), list.size());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::string out, faults, corridor;
  double step = 0.02, scene_rate = 20.0;
  bool no_mcap = false;
  CLI::App app{
      "The numbers behind a run's or a sweep's figures, as JSON for launcher/mader_launch/draw.py\n"
      "(docs/plots.md), and a run's scene as OUT/run.mcap (foxglove.SceneUpdate in JSON).",
      "mader-plots"};
  app.add_option("out", out, "a run's folder, with run.jsonl")->type_name("OUT");
  app.add_option("--faults-sweep", faults,
                 "a faults sweep's output folder: collision-free runs against delay per mode")
      ->type_name("DIR");
  app.add_option("--corridor-sweep", corridor,
                 "a paper sweep's output folder: the corridor cells' vx against x and t")
      ->type_name("DIR");
  mader::cli::addNumber(app, "--step", &step, "sampling step of the series (simulation s)");
  mader::cli::addNumber(app, "--scene-rate", &scene_rate, "run.mcap frames per simulation second");
  app.add_flag("--no-mcap", no_mcap, "write no run.mcap");
  if (const int rc = mader::cli::parse(app, argc, argv); rc >= 0) return rc;
  const int modes = !out.empty() + !faults.empty() + !corridor.empty();
  if (modes != 1) {
    std::fprintf(stderr,
                 "mader-plots: give one of OUT, --faults-sweep DIR, --corridor-sweep DIR\n");
    return 2;
  }
  if (!(step > 0.0)) {
    std::fprintf(stderr, "mader-plots: --step must be > 0\n");
    return 2;
  }
  if (!(scene_rate > 0.0)) {
    std::fprintf(stderr, "mader-plots: --scene-rate must be > 0\n");
    return 2;
  }
  try {
    if (!faults.empty()) return faultsSweep(faults);
    if (!corridor.empty()) return corridorSweep(corridor, step);
    return runPlots(out, step, scene_rate, !no_mcap);
  } catch (const std::exception& e) {
    return fail(e.what());
  }
}
