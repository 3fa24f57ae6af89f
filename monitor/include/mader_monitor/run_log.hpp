// The run log: JSON lines, one object per line, each with a "type":
//   scenario        first line: goal_radius, agents (id, start, goal, half_extent, v_max, a_max),
//                   dynamic_obstacles and static_obstacles (id and model), name, seed, timeout,
//                   octomap_file, octomap_resolution: the log is self-contained;
//   trajectory      id, kind ("agent" | "dynamic_obstacle"), seq, stamp (publication time),
//                   recv (reception time), committed, half_extent, times [t0..tm] and coeffs
//                   (one [[a,b,c,d] x 3 axes] per interval, p(t) = a u^3 + b u^2 + c u + d,
//                   u = (t - ti) / (ti+1 - ti));
//   state           id, t, p, v (optionally a, status);
//   obstacle_truth  id, t, p, half_extent;
//   stats           id, t, search_ms, opt_ms, check_ms, total_ms (null when not measured),
//                   outcome;
//   event           event (a name), t, and any other fields.
// Other fields may be added to any line; readers ignore what they do not know. Doubles are
// written in the shortest form that reads back to the same value, so trajectories round-trip
// exactly; non-finite numbers are written as null.
#pragma once

#include <cstdint>
#include <iosfwd>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "mader/piecewise.hpp"
#include "mader/types.hpp"
#include "mader_monitor/flown.hpp"
#include "mader_monitor/metrics.hpp"
#include "mader_scenario/scenario.hpp"

namespace mader::monitor {

enum class TrajectoryKind { kAgent, kDynamicObstacle };
const char* toString(TrajectoryKind k);  // "agent", "dynamic_obstacle"

struct TrajectoryRecord {
  int id = 0;
  TrajectoryKind kind = TrajectoryKind::kAgent;
  std::int64_t seq = 0;
  double stamp = 0.0;  // publication time (s)
  double recv = kNaN;  // reception time at the monitor (s), NaN when unknown
  bool committed = true;
  Vec3 half_extent = Vec3::Zero();  // NaN when the line has none
  PiecewisePolynomial traj;
};

struct StateRecord {
  int id = 0;
  double t = 0.0;
  Vec3 p = Vec3::Zero();
  Vec3 v = Vec3::Zero();
  Vec3 a = Vec3::Constant(kNaN);  // NaN when not given
  std::string status;             // empty when not given
};

struct ObstacleTruthRecord {
  int id = 0;
  double t = 0.0;
  Vec3 p = Vec3::Zero();
  Vec3 half_extent = Vec3::Zero();
};

struct EventRecord {
  double t = kNaN;
  std::string event;                                 // what happened
  nlohmann::json fields = nlohmann::json::object();  // anything else (an object)
};

// Line objects (with their "type") and their parsers. A parser returns an empty string on
// success, else the reason the object is unusable (missing or mistyped field, non-finite
// number, wrong coefficient shape, invalid trajectory, ...).
nlohmann::json toJson(const scenario::Scenario& s);
nlohmann::json toJson(const TrajectoryRecord& r);
nlohmann::json toJson(const StateRecord& r);
nlohmann::json toJson(const ObstacleTruthRecord& r);
nlohmann::json toJson(const IterationStats& r);
nlohmann::json toJson(const EventRecord& r);
std::string fromJson(const nlohmann::json& j, scenario::Scenario* out);
std::string fromJson(const nlohmann::json& j, TrajectoryRecord* out);
std::string fromJson(const nlohmann::json& j, StateRecord* out);
std::string fromJson(const nlohmann::json& j, ObstacleTruthRecord* out);
std::string fromJson(const nlohmann::json& j, IterationStats* out);
std::string fromJson(const nlohmann::json& j, EventRecord* out);

// Writes one line per call to a stream it does not own. Not thread-safe; does not flush.
class RunLogWriter {
 public:
  explicit RunLogWriter(std::ostream& out) : out_(out) {}

  void writeScenario(const scenario::Scenario& s);
  void writeTrajectory(const TrajectoryRecord& r);
  void writeState(const StateRecord& r);
  void writeObstacleTruth(const ObstacleTruthRecord& r);
  void writeStats(const IterationStats& r);
  void writeEvent(const EventRecord& r);
  // Any object as one line (it should carry a "type").
  void writeLine(const nlohmann::json& object);
  void flush();

  long long lines() const { return lines_; }
  bool good() const;

 private:
  std::ostream& out_;
  long long lines_ = 0;
};

struct ReadOptions {
  bool keep_trajectories = true;  // every valid trajectory line, committed or not
  bool keep_states = true;
  bool keep_obstacle_truth = true;
  int max_reasons = 1000;  // skipped lines listed with their reason (all are counted)
};

struct SkippedLine {
  long long line = 0;  // 1-based line number
  std::string reason;
};

struct RunLog {
  bool has_scenario = false;
  scenario::Scenario scenario;  // from the scenario line
  // One per scenario agent, in scenario order, from the committed agent trajectory lines.
  std::vector<FlownPath> agents;
  std::vector<TrajectoryRecord> trajectories;
  std::vector<StateRecord> states;
  std::vector<ObstacleTruthRecord> obstacle_truth;
  std::vector<IterationStats> stats;
  std::vector<EventRecord> events;

  long long lines = 0;    // non-blank lines
  long long skipped = 0;  // malformed or unusable lines (bad JSON, unknown type, bad fields,
                          // a second scenario, a trajectory of an agent not in the scenario,
                          // a trajectory the flown path rejects)
  std::vector<SkippedLine> skipped_lines;   // up to max_reasons of them, by line number
  std::map<std::string, long long> counts;  // valid lines per type
  // Range of the finite times of the valid lines (stamps, recv, t); NaN when there is none.
  double t_min = kNaN;
  double t_max = kNaN;
};

// Reads a whole log. Never throws on bad input: malformed lines are counted and skipped.
// Returns an error when the log has no valid scenario line (then agents is empty, and
// everything else that could be read is filled in) or the stream fails before its end.
std::string readRunLog(std::istream& in, RunLog* out, const ReadOptions& options = {});
std::string readRunLogFile(const std::string& path, RunLog* out, const ReadOptions& options = {});

}  // namespace mader::monitor
