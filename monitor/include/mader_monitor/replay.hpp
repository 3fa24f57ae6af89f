// The replay of a run (docs/replay.md): from a run log, everything the replay page draws, on a
// fixed grid of sample times: the scenario (agents with their true boxes, static boxes, the
// workspace), every agent's flown position (FlownPath), every dynamic obstacle's true position
// (its scenario model), the committed trajectory ahead of each agent at each sample (and in
// robust mode its pending candidate), and the monitor's metrics (computeMetrics) with the
// places of the collisions and of the closest pairs. Pure: no files, no clock, no printing.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "mader/types.hpp"
#include "mader_monitor/metrics.hpp"
#include "mader_monitor/run_log.hpp"
#include "mader_scenario/scenario.hpp"

namespace mader::monitor {

inline constexpr double kMinReplayStep = 1e-3;  // s
inline constexpr double kMaxReplayStep = 10.0;  // s

struct ReplayOptions {
  // Spacing of the sample times (simulation s), in [kMinReplayStep, kMaxReplayStep]. A run too
  // long for max_points is sampled at a multiple of it (ReplayData::step).
  double step = 0.05;
  // Points per trajectory ahead of an agent (its remaining horizon, evenly in time), in [2, 200].
  int ahead_points = 24;
  // At most this many points (x, y, z) in the data, in [1000, 100000000]: agents' positions,
  // obstacles' positions and trajectories ahead, over all samples. The default keeps the page
  // near 10 MB (about 21 bytes a point).
  long long max_points = 500000;

  // Empty when valid, else what is wrong (names the option).
  std::string validate() const;
};

// A place in the run the page marks: a collision event or a closest pair, with where both
// objects were at `time`.
struct ReplayMark {
  ObjectRef a;
  ObjectRef b;
  double time = kNaN;   // when to show it (s): the deepest point of an event, the pair's minimum
  double start = kNaN;  // an event's interval (s); NaN for a closest pair
  double end = kNaN;
  double ratio = kNaN;             // the safety ratio at `time` (event: its deepest ratio)
  Vec3 pa = Vec3::Constant(kNaN);  // centre of a at `time` (m)
  Vec3 pb = Vec3::Constant(kNaN);  // centre of b at `time` (m)
};

struct ReplayData {
  std::string error;  // empty when built; otherwise nothing else is meaningful

  scenario::Scenario scenario;  // the run's, as logged
  double t_start = kNaN;        // the window shown: the metrics window of the end record, or
  double t_end = kNaN;          // [0, last time in the log] for a log without one (s)
  bool has_end = false;
  double step_asked = kNaN;  // ReplayOptions::step (s)
  double step = kNaN;        // spacing used: step_asked times the smallest integer that fits
  int ahead_points = 0;
  bool robust = false;  // the log has candidates or robust-mode stats
  // t_start + k step for every k with t_start + k step < t_end, then t_end.
  std::vector<double> times;
  // [agent (scenario order)][sample]: FlownPath::position.
  std::vector<std::vector<Vec3>> agent_positions;
  // [dynamic obstacle (scenario order)][sample]: Model::position.
  std::vector<std::vector<Vec3>> obstacle_positions;
  // [agent][sample]: the committed trajectory flown at that time (FlownPath::activeAt), at
  // ahead_points times evenly over [t, its last breakpoint], or one point (where it holds) when
  // it has ended by t; empty before the agent's first commit.
  std::vector<std::vector<std::vector<Vec3>>> committed_ahead;
  // [agent][sample], robust mode only (else empty): the agent's latest candidate with stamp <=
  // t, while it is newer (stamp, then seq) than the committed trajectory flown at t, sampled as
  // committed_ahead; else empty.
  std::vector<std::vector<std::vector<Vec3>>> candidate_ahead;

  Report report;  // computeMetrics over [t_start, t_end] with the default options
  std::vector<ReplayMark> collisions;  // one per report.events, same order
  // report.safety, report.safety_agent_agent, report.safety_agent_obstacle; has_* false when
  // the minimum has no pair (ratio +inf).
  bool has_closest = false, has_closest_agent_agent = false, has_closest_agent_obstacle = false;
  ReplayMark closest, closest_agent_agent, closest_agent_obstacle;

  long long points() const;  // points held (what max_points bounds)
  bool ok() const { return error.empty(); }
};

// Builds the replay of a log read by readRunLog. Errors (ReplayData::error): invalid options,
// a log without a scenario or without agents, a window that is not finite or reversed, and
// the metrics' own errors ("metrics: ...").
ReplayData buildReplay(const RunLog& log, const ReplayOptions& options = {});

// The data the page reads (docs/replay.md): positions rounded to 0.1 mm, times to 1 us;
// non-finite numbers are null.
nlohmann::json toJson(const ReplayData& d);

// The page template (monitor/replay/replay.html.in, embedded at build time).
const std::string& replayTemplate();
// The page: the template with its data placeholder replaced by the JSON ("</" written "<\/" so
// that no text in the data closes its script element). Empty when the template has no
// placeholder (error then says so).
std::string renderReplayHtml(const nlohmann::json& data, std::string* error = nullptr);

}  // namespace mader::monitor
