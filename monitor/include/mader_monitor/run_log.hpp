// The run log (run.jsonl): JSON lines, one record per line, each with a "type". The schema,
// with every field and its unit, is in docs/run-log.md; this header is its C++ side. Line 1 is
// always the header (schema name and version); the monitor writes the scenario on line 2.
//
// Every record type has nlohmann to_json / from_json functions (found by ADL). from_json throws
// RunLogError with a message that names the field ("agents[2].start: expected 3 finite
// numbers"); readRunLog never throws on bad input. Doubles are written in the shortest form
// that reads back to the same value, so trajectories and flown paths round-trip exactly.
#pragma once

#include <cstdint>
#include <iosfwd>
#include <map>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "mader/piecewise.hpp"
#include "mader/samples.hpp"
#include "mader/types.hpp"
#include "mader_monitor/flown.hpp"
#include "mader_monitor/metrics.hpp"
#include "mader_scenario/scenario.hpp"

namespace mader::monitor {

inline constexpr const char* kRunLogSchema = "mader-run-log";
// Bumped when a field changes meaning or type, or is removed. Adding a record type or a field
// is compatible and keeps the version (readers ignore fields they do not know and count record
// types they do not know).
inline constexpr int kRunLogVersion = 1;

// What from_json throws for a record that is not usable.
class RunLogError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// --- enums: one spelling each, in the log and in the scenario files ----------------------------

using mader::TrajectoryKind;  // the core enum (mader/samples.hpp): "agent", "dynamic_obstacle"
enum class AgentStatus {
  kWaiting,
  kFlying,
  kGoal,
  kStopped
};                                           // "waiting", "flying", "goal", "stopped"
enum class PlannerMode { kMader, kRobust };  // "mader", "robust"
enum class EndReason {
  kAllAtGoal,
  kTimeout,
  kInterrupted
};  // "all_at_goal", "timeout", "interrupted"
const char* toString(TrajectoryKind k);
const char* toString(AgentStatus s);
const char* toString(PlannerMode m);
const char* toString(EndReason r);
// The outcomes a stats record may carry (mader_dds::outcomeName of every wire outcome).
const std::vector<std::string>& outcomeNames();

// --- records -----------------------------------------------------------------------------------

// Line 1. schema and version are checked by readRunLog before anything else is read.
struct HeaderRecord {
  std::string schema = kRunLogSchema;
  int version = kRunLogVersion;
  std::string writer;        // the program that wrote the log ("mader-monitor")
  double rate = 1.0;         // simulation seconds per wall-clock second
  double timeout = 0.0;      // the writer's timeout (simulation s), after command-line overrides
  double epoch = 0.0;        // CLOCK_REALTIME (Unix s) of simulation time 0
  std::uint32_t domain = 0;  // DDS domain of the run
};

// The scenario that was run, self-contained (explicit agents and obstacles), and the same as
// YAML (scenario::toYaml), which mader-scenario and the launch scripts read back.
struct ScenarioRecord {
  scenario::Scenario scenario;
  std::string yaml;
};

// A trajectory sample (mader/samples.hpp: id, kind, committed, seq, stamp, half_extent, traj)
// as the monitor received it.
struct TrajectoryRecord : TrajectorySample {
  double recv = 0.0;  // reception time at the writer (simulation s)
};

struct StateRecord {
  int id = 0;
  double t = 0.0;  // simulation s (the sender's clock)
  Vec3 p = Vec3::Zero();
  Vec3 v = Vec3::Zero();
  Vec3 a = Vec3::Zero();
  Vec3 goal = Vec3::Zero();  // the agent's current terminal goal
  AgentStatus status = AgentStatus::kWaiting;
};

struct ObstacleTruthRecord {
  int id = 0;
  double t = 0.0;
  Vec3 p = Vec3::Zero();
  Vec3 half_extent = Vec3::Zero();
};

// One replanning iteration of one agent (the PlannerStats message).
struct StatsRecord {
  int id = 0;
  std::uint64_t iteration = 0;
  double t = 0.0;  // simulation time at the end of the iteration (s)
  // Wall-clock compute of the stages and of the iteration (ms); NaN (null) when not measured.
  double search_ms = kNaN;
  double opt_ms = kNaN;
  double check_ms = kNaN;
  double total_ms = kNaN;
  // CPU time of the agent's planning thread over the span of total_ms (ms); NaN (null, or
  // absent in logs written before it was recorded) when not measured.
  double cpu_ms = kNaN;
  double delta_t = 0.0;        // the iteration's budget (simulation s)
  std::string outcome;         // one of outcomeNames()
  std::uint32_t rejected = 0;  // cumulative counters of the agent
  std::uint32_t late = 0;
  PlannerMode mode = PlannerMode::kMader;
  std::uint32_t fault_handed = 0;
  std::uint32_t fault_dropped = 0;
  std::uint32_t fault_delayed = 0;
  std::uint32_t fault_duplicated = 0;
};
// rate: the run's simulation seconds per wall second (the header's), which turns the
// iteration's delta t into its wall budget.
IterationStats toIterationStats(const StatsRecord& r, double rate);

// Anything that happened, by name, with free-form fields (an object).
struct EventRecord {
  double t = 0.0;
  std::string event;
  nlohmann::json fields = nlohmann::json::object();
};

// The last line of a run that ended normally: why, when, and the writer's counters of what it
// received.
struct EndRecord {
  double t_start = 0.0;  // the metrics window is [t_start, t] (simulation s)
  double t = 0.0;
  EndReason reason = EndReason::kInterrupted;
  std::uint64_t agent_trajectories = 0;  // agent trajectory samples admitted (and logged)
  std::uint64_t obstacle_messages = 0;   // obstacle predictions received (not logged)
  std::uint64_t unknown_agent_ids = 0;   // agent trajectories with an id not in the scenario
  std::map<std::string, std::uint64_t> rejected;  // rejected samples by reason (wire.hpp names)
};

// Whole line objects, "type" included.
void to_json(nlohmann::json& j, const HeaderRecord& r);
void to_json(nlohmann::json& j, const ScenarioRecord& r);
void to_json(nlohmann::json& j, const TrajectoryRecord& r);
void to_json(nlohmann::json& j, const StateRecord& r);
void to_json(nlohmann::json& j, const ObstacleTruthRecord& r);
void to_json(nlohmann::json& j, const StatsRecord& r);
void to_json(nlohmann::json& j, const EventRecord& r);
void to_json(nlohmann::json& j, const EndRecord& r);
// The "type" field is not checked here (readRunLog dispatches on it). Throw RunLogError.
void from_json(const nlohmann::json& j, HeaderRecord& r);
void from_json(const nlohmann::json& j, ScenarioRecord& r);
void from_json(const nlohmann::json& j, TrajectoryRecord& r);
void from_json(const nlohmann::json& j, StateRecord& r);
void from_json(const nlohmann::json& j, ObstacleTruthRecord& r);
void from_json(const nlohmann::json& j, StatsRecord& r);
void from_json(const nlohmann::json& j, EventRecord& r);
void from_json(const nlohmann::json& j, EndRecord& r);

// Writes the header at construction, then one line per call, to a stream it does not own. Not
// thread-safe; does not flush.
class RunLogWriter {
 public:
  RunLogWriter(std::ostream& out, const HeaderRecord& header);

  void writeScenario(const ScenarioRecord& r);
  void writeTrajectory(const TrajectoryRecord& r);
  void writeState(const StateRecord& r);
  void writeObstacleTruth(const ObstacleTruthRecord& r);
  void writeStats(const StatsRecord& r);
  void writeEvent(const EventRecord& r);
  void writeEnd(const EndRecord& r);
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
  // When set, readRunLog returns the first skipped line ("line N: reason") as its error; the
  // log is still read to its end.
  bool strict = false;
};

struct SkippedLine {
  long long line = 0;  // 1-based line number
  std::string reason;
};
std::string toString(const SkippedLine& s);  // "line 12: trajectory: stamp: expected a number"

struct RunLog {
  HeaderRecord header;
  bool has_scenario = false;
  scenario::Scenario scenario;  // from the scenario line
  std::string scenario_yaml;
  // One per scenario agent, in scenario order, from the committed agent trajectory lines.
  std::vector<FlownPath> agents;
  std::vector<TrajectoryRecord> trajectories;
  std::vector<StateRecord> states;
  std::vector<ObstacleTruthRecord> obstacle_truth;
  std::vector<StatsRecord> stats;
  std::vector<EventRecord> events;
  bool has_end = false;
  EndRecord end;

  long long lines = 0;    // non-blank lines, the header included
  long long skipped = 0;  // malformed or unusable lines (bad JSON, no type, bad fields, a
                          // second header or scenario, a trajectory of an agent not in the
                          // scenario, a trajectory the flown path rejects)
  std::vector<SkippedLine> skipped_lines;          // up to max_reasons of them, by line number
  std::map<std::string, long long> counts;         // valid lines per type, the header included
  std::map<std::string, long long> unknown_types;  // well-formed lines of a type not known here
  // Range of the finite times of the valid lines (stamps, recv, t); NaN when there is none.
  double t_min = kNaN;
  double t_max = kNaN;
};

// The stats records as the metrics take them.
std::vector<IterationStats> iterationStats(const RunLog& log);

// The run's kill and restart schedule, from its `event` records named "kill" and "restart"
// (field "id", the agent; t, the time), which the monitor writes from its --kill and --restart,
// as dead windows (deadWindows, metrics.hpp): computeMetrics with MetricsOptions::dead set to
// them counts the collisions involving a dead agent apart, as report.json does. Other events
// are ignored. Empty when valid, else what is wrong (an id that is not an integer, or what
// deadWindows refuses); *out is untouched then.
std::string deadWindowsOf(const RunLog& log, std::vector<DeadWindow>* out);
// The event records of a schedule, in that form, kills then restarts.
std::vector<EventRecord> lifeEventRecords(const std::vector<LifeEvent>& kills,
                                          const std::vector<LifeEvent>& restarts);

// Reads a whole log. Never throws on bad input. Refuses (returns an error, reads nothing else)
// a log whose line 1 is not a header of this schema, or whose version is newer than
// kRunLogVersion. Otherwise malformed lines are counted and skipped with their line number and
// reason, and the error is empty unless the log has no valid scenario line (then agents is
// empty and everything else that could be read is filled in), the stream fails before its end,
// or options.strict is set and a line was skipped.
std::string readRunLog(std::istream& in, RunLog* out, const ReadOptions& options = {});
std::string readRunLogFile(const std::string& path, RunLog* out, const ReadOptions& options = {});

}  // namespace mader::monitor
