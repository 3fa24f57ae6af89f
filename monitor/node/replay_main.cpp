// mader-replay OUT/: reads OUT/run.jsonl (docs/run-log.md) and writes OUT/replay.html, one
// self-contained page (data embedded, no network) that replays the run in a top view and a 3-D
// view with the monitor's metrics (docs/replay.md). Exit 0 on success, 1 when the log cannot be
// read or replayed, or the page cannot be written, 2 on a bad command line.
#include <cstdio>
#include <fstream>
#include <string>

#include "mader_cli/cli.hpp"
#include "mader_monitor/replay.hpp"
#include "mader_monitor/run_log.hpp"

int main(int argc, char** argv) {
  using namespace mader;
  CLI::App app{"Writes OUT/replay.html, a page that replays the run logged in OUT/run.jsonl.",
               "mader-replay"};
  std::string dir, log_path, out_path;
  monitor::ReplayOptions opt;
  app.add_option("dir", dir, "run folder with run.jsonl (the page is written there)")
      ->type_name("OUT")
      ->required();
  app.add_option("--log", log_path, "the run log to read (default OUT/run.jsonl)")
      ->type_name("FILE");
  app.add_option("--html", out_path, "the page to write (default OUT/replay.html)")
      ->type_name("FILE");
  cli::addNumber(app, "--step", &opt.step,
                 "spacing of the sample times (simulation s), in [0.001, 10]; a long run is "
                 "sampled at a multiple of it");
  cli::addInteger(app, "--ahead-points", &opt.ahead_points,
                  "points per trajectory ahead of an agent, in [2, 200]");
  cli::addInteger(app, "--max-points", &opt.max_points,
                  "at most this many points (x, y, z) in the page's data, in [1000, 100000000]");
  if (const int rc = cli::parse(app, argc, argv); rc >= 0) return rc;
  if (const std::string e = opt.validate(); !e.empty()) {
    std::fprintf(stderr, "mader-replay: --%s\n", e.c_str());
    return 2;
  }
  if (log_path.empty()) log_path = dir + "/run.jsonl";
  if (out_path.empty()) out_path = dir + "/replay.html";

  monitor::RunLog log;
  if (const std::string e = monitor::readRunLogFile(log_path, &log); !e.empty()) {
    std::fprintf(stderr, "mader-replay: %s\n", e.c_str());  // e names the file
    return 1;
  }
  if (log.skipped > 0) {
    std::fprintf(stderr, "mader-replay: %s: %lld malformed lines skipped (first: %s)\n",
                 log_path.c_str(), log.skipped,
                 log.skipped_lines.empty() ? "?" : toString(log.skipped_lines.front()).c_str());
  }
  const monitor::ReplayData data = monitor::buildReplay(log, opt);
  if (!data.ok()) {
    std::fprintf(stderr, "mader-replay: %s: %s\n", log_path.c_str(), data.error.c_str());
    return 1;
  }
  std::string err;
  const std::string html = monitor::renderReplayHtml(monitor::toJson(data), &err);
  if (html.empty()) {
    std::fprintf(stderr, "mader-replay: %s\n", err.c_str());
    return 1;
  }
  std::ofstream f(out_path, std::ios::binary);
  f << html;
  f.close();
  if (!f) {
    std::fprintf(stderr, "mader-replay: cannot write %s\n", out_path.c_str());
    return 1;
  }
  std::printf(
      "mader-replay: %s: %zu samples every %g s over [%g, %g] s, %lld points, %zu "
      "collision events%s\n",
      out_path.c_str(), data.times.size(), data.step, data.t_start, data.t_end, data.points(),
      data.collisions.size(),
      data.step != data.step_asked ? " (step widened to fit --max-points)" : "");
  return 0;
}
