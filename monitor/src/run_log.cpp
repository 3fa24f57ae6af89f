#include "mader_monitor/run_log.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <istream>
#include <limits>
#include <ostream>
#include <set>
#include <type_traits>
#include <utility>
#include <variant>

#include "mader/strict_json.hpp"

namespace mader::monitor {
namespace {

using json = nlohmann::json;

using strict_json::Error;
using strict_json::fail;
using strict_json::field;
using strict_json::got;
using strict_json::requireObject;

// --- enums -------------------------------------------------------------------------------------

template <class E>
struct Names;
template <>
struct Names<TrajectoryKind> {
  static constexpr std::pair<TrajectoryKind, const char*> list[] = {
      {TrajectoryKind::kAgent, "agent"}, {TrajectoryKind::kDynamicObstacle, "dynamic_obstacle"}};
};
template <>
struct Names<AgentStatus> {
  static constexpr std::pair<AgentStatus, const char*> list[] = {
      {AgentStatus::kWaiting, "waiting"},
      {AgentStatus::kFlying, "flying"},
      {AgentStatus::kGoal, "goal"},
      {AgentStatus::kStopped, "stopped"}};
};
template <>
struct Names<PlannerMode> {
  static constexpr std::pair<PlannerMode, const char*> list[] = {{PlannerMode::kMader, "mader"},
                                                                 {PlannerMode::kRobust, "robust"}};
};
template <>
struct Names<EndReason> {
  static constexpr std::pair<EndReason, const char*> list[] = {
      {EndReason::kAllAtGoal, "all_at_goal"},
      {EndReason::kTimeout, "timeout"},
      {EndReason::kInterrupted, "interrupted"}};
};

template <class E>
const char* enumName(E e) {
  for (const auto& [value, name] : Names<E>::list) {
    if (value == e) return name;
  }
  return "?";
}

template <class E>
std::vector<E> enumValues() {
  std::vector<E> out;
  for (const auto& entry : Names<E>::list) out.push_back(entry.first);
  return out;
}

template <class E>
struct EnumReader {
  static void read(const json& v, E& out) { strict_json::readName(v, enumValues<E>(), enumName<E>, out); }
};

using strict_json::expectedOneOf;

// A number, or null for "not measured" (NaN). The field itself is required.
void numberOrNull(const json& j, const char* key, double& out) {
  auto it = j.find(key);
  if (it != j.end() && it->is_null()) {
    out = kNaN;
    return;
  }
  field(j, key, out);
}

json vec(const Vec3& v) { return json::array({v.x(), v.y(), v.z()}); }

json mat(const Mat34& c) {
  json axes = json::array();
  for (int k = 0; k < 3; ++k) axes.push_back(json::array({c(k, 0), c(k, 1), c(k, 2), c(k, 3)}));
  return axes;
}

// --- scenario --------------------------------------------------------------------------------

// Obstacle motions, spelt as in the scenario files (docs/scenarios.md).
constexpr const char* kStatic = "static";
constexpr const char* kTrefoil = "trefoil";
constexpr const char* kUpDown = "updown";

template <class... Fs>
struct Overloaded : Fs... {
  using Fs::operator()...;
};
template <class... Fs>
Overloaded(Fs...) -> Overloaded<Fs...>;

json obstacleJson(const scenario::ObstacleSpec& o) {
  json j = std::visit(Overloaded{[](const sim::Static& s) -> json {
                                   return {{"type", kStatic}, {"center", vec(s.center)}};
                                 },
                                 [](const sim::Trefoil& s) -> json {
                                   return {{"type", kTrefoil},
                                           {"scale", s.scale},
                                           {"slower", s.slower},
                                           {"phi", s.phi},
                                           {"offset", vec(s.offset)}};
                                 },
                                 [](const sim::UpDown& s) -> json {
                                   return {{"type", kUpDown},
                                           {"center", vec(s.center)},
                                           {"amplitude", s.amplitude},
                                           {"period", s.period},
                                           {"phase", s.phase}};
                                 }},
                      o.model.motion);
  j["id"] = o.id;
  j["half_extent"] = vec(o.model.half_extent);
  return j;
}

void readObstacle(const json& v, scenario::ObstacleSpec& out) {
  requireObject(v);
  scenario::ObstacleSpec o;
  field(v, "id", o.id);
  std::string type;
  field(v, "type", type);
  if (type == kStatic) {
    sim::Static s;
    field(v, "center", s.center);
    o.model.motion = s;
  } else if (type == kTrefoil) {
    sim::Trefoil s;
    field(v, "scale", s.scale);
    field(v, "slower", s.slower);
    field(v, "phi", s.phi);
    field(v, "offset", s.offset);
    o.model.motion = s;
  } else if (type == kUpDown) {
    sim::UpDown s;
    field(v, "center", s.center);
    field(v, "amplitude", s.amplitude);
    field(v, "period", s.period);
    field(v, "phase", s.phase);
    o.model.motion = s;
  } else {
    throw Error("type", expectedOneOf({kStatic, kTrefoil, kUpDown}, v["type"]));
  }
  field(v, "half_extent", o.model.half_extent);
  if (std::string e = o.model.validate(); !e.empty()) fail(e);
  out = std::move(o);
}

json agentJson(const scenario::AgentSpec& a) {
  return {{"id", a.id},
          {"start", vec(a.start)},
          {"goal", vec(a.goal)},
          {"half_extent", vec(a.half_extent)},
          {"v_max", vec(a.v_max)},
          {"a_max", vec(a.a_max)}};
}

void readAgent(const json& v, scenario::AgentSpec& out) {
  requireObject(v);
  scenario::AgentSpec a;
  field(v, "id", a.id);
  field(v, "start", a.start);
  field(v, "goal", a.goal);
  field(v, "half_extent", a.half_extent);
  field(v, "v_max", a.v_max);
  field(v, "a_max", a.a_max);
  if ((a.half_extent.array() < 0.0).any()) throw Error("half_extent", "must be >= 0");
  if (!(a.v_max.array() > 0.0).all()) throw Error("v_max", "must be > 0");
  if (!(a.a_max.array() > 0.0).all()) throw Error("a_max", "must be > 0");
  out = a;
}

}  // namespace
}  // namespace mader::monitor

// How the strict reader reads the log's enums and the scenario's agents and obstacles.
namespace mader::strict_json {
template <>
struct Reader<monitor::TrajectoryKind> : monitor::EnumReader<monitor::TrajectoryKind> {};
template <>
struct Reader<monitor::AgentStatus> : monitor::EnumReader<monitor::AgentStatus> {};
template <>
struct Reader<monitor::PlannerMode> : monitor::EnumReader<monitor::PlannerMode> {};
template <>
struct Reader<monitor::EndReason> : monitor::EnumReader<monitor::EndReason> {};
template <>
struct Reader<scenario::AgentSpec> {
  static void read(const json& v, scenario::AgentSpec& out) { monitor::readAgent(v, out); }
};
template <>
struct Reader<scenario::ObstacleSpec> {
  static void read(const json& v, scenario::ObstacleSpec& out) { monitor::readObstacle(v, out); }
};
}  // namespace mader::strict_json

namespace mader::monitor {
namespace {

void updateRange(RunLog* log, double t) {
  if (!std::isfinite(t)) return;
  if (!(log->t_min <= t)) log->t_min = t;
  if (!(log->t_max >= t)) log->t_max = t;
}

}  // namespace

const char* toString(TrajectoryKind k) { return enumName(k); }
const char* toString(AgentStatus s) { return enumName(s); }
const char* toString(PlannerMode m) { return enumName(m); }
const char* toString(EndReason r) { return enumName(r); }

const std::vector<std::string>& outcomeNames() {
  static const std::vector<std::string> names = {
      "committed",          "search_failed",  "optimizer_infeasible", "deadline",
      "check_failed",       "recheck_failed", "over_budget",          "invalid",
      "delay_check_failed", "ack_missing",    "emergency_commit",     "escape_committed",
      "escape_none",        "escape_rejected"};
  return names;
}

IterationStats toIterationStats(const StatsRecord& r, double rate) {
  IterationStats s;
  s.agent_id = r.id;
  s.t = r.t;
  s.search_ms = r.search_ms;
  s.opt_ms = r.opt_ms;
  s.check_ms = r.check_ms;
  s.total_ms = r.total_ms;
  s.cpu_ms = r.cpu_ms;
  s.budget_ms = std::isfinite(rate) && rate > 0.0 ? 1e3 * r.delta_t / rate : kNaN;
  s.outcome = r.outcome;
  return s;
}

std::vector<IterationStats> iterationStats(const RunLog& log) {
  std::vector<IterationStats> out;
  out.reserve(log.stats.size());
  for (const StatsRecord& r : log.stats) out.push_back(toIterationStats(r, log.header.rate));
  return out;
}

std::string deadWindowsOf(const RunLog& log, std::vector<DeadWindow>* out) {
  std::vector<LifeEvent> kills, restarts;
  for (const EventRecord& e : log.events) {
    if (e.event != "kill" && e.event != "restart") continue;
    const auto id = e.fields.find("id");
    if (id == e.fields.end() || !id->is_number_integer()) {
      return e.event + " event at t = " + std::to_string(e.t) + ": id must be an integer";
    }
    (e.event == "kill" ? kills : restarts).push_back({id->get<int>(), e.t});
  }
  return deadWindows(kills, restarts, out);
}

std::vector<EventRecord> lifeEventRecords(const std::vector<LifeEvent>& kills,
                                          const std::vector<LifeEvent>& restarts) {
  std::vector<EventRecord> out;
  for (int pass = 0; pass < 2; ++pass) {
    for (const LifeEvent& e : pass == 0 ? kills : restarts) {
      EventRecord r;
      r.t = e.t;
      r.event = pass == 0 ? "kill" : "restart";
      r.fields["id"] = e.agent_id;
      out.push_back(std::move(r));
    }
  }
  return out;
}

std::string toString(const SkippedLine& s) {
  return "line " + std::to_string(s.line) + ": " + s.reason;
}

// The workspace: {min, max}, each [x, y, z] with null for an unbounded face.
json workspaceJson(const Workspace& w) {
  auto side = [](const Vec3& v) {
    json a = json::array();
    for (int k = 0; k < 3; ++k) a.push_back(std::isfinite(v[k]) ? json(v[k]) : json(nullptr));
    return a;
  };
  return {{"min", side(w.min)}, {"max", side(w.max)}};
}

// --- the fields of each record, once for both directions -------------------------------------

namespace {

// A number that may be null: NaN, "not measured" (written as null, as every non-finite one).
template <class D>
struct OrNull {
  D& x;
};
template <class D>
OrNull<D> orNull(D& x) {
  return {x};
}
// A field that logs written before it existed lack: it keeps its default then.
template <class W>
struct Optional {
  W w;
};
template <class W>
Optional<W> optional(W&& w) {
  return {std::forward<W>(w)};
}
// One of outcomeNames().
template <class S>
struct Outcome {
  S& x;
};
template <class S>
Outcome<S> outcome(S& x) {
  return {x};
}

// Each record's "type" and fields, in the order they are read (the first wrong one is the one
// reported). Every record but the event's, whose fields are free-form.
template <class R>
struct Fields;

template <>
struct Fields<HeaderRecord> {
  static constexpr const char* kType = "header";
  template <class V, class R>
  static void of(V& v, R& r) {
    v("schema", r.schema);
    v("version", r.version);
    v("writer", r.writer);
    v("rate", r.rate);
    v("timeout", r.timeout);
    v("epoch", r.epoch);
    v("domain", r.domain);
  }
};

template <>
struct Fields<ScenarioRecord> {
  static constexpr const char* kType = "scenario";
  template <class V, class R>
  static void of(V& v, R& r) {
    auto& s = r.scenario;
    v("name", s.name);
    v("seed", s.seed);
    v("goal_radius", s.goal_radius);
    v("timeout", s.timeout);
    v("agents", s.agents);
    v("dynamic_obstacles", s.dynamic_obstacles);
    v("static_obstacles", s.static_obstacles);
    v("octomap_file", s.octomap_file);
    v("octomap_resolution", s.octomap_resolution);
    v("yaml", r.yaml);
    // Logs written before the workspace existed have none: unbounded.
    v("workspace", optional(s.workspace));
  }
};

template <>
struct Fields<TrajectoryRecord> {
  static constexpr const char* kType = "trajectory";
  template <class V, class R>
  static void of(V& v, R& r) {
    v("id", r.id);
    v("kind", r.kind);
    v("seq", r.seq);
    v("stamp", r.stamp);
    v("recv", r.recv);
    v("committed", r.committed);
    v("half_extent", r.half_extent);
    v("times", r.traj.times);
    v("coeffs", r.traj.coeffs);
  }
};

template <>
struct Fields<StateRecord> {
  static constexpr const char* kType = "state";
  template <class V, class R>
  static void of(V& v, R& r) {
    v("id", r.id);
    v("t", r.t);
    v("p", r.p);
    v("v", r.v);
    v("a", r.a);
    v("goal", r.goal);
    v("status", r.status);
  }
};

template <>
struct Fields<ObstacleTruthRecord> {
  static constexpr const char* kType = "obstacle_truth";
  template <class V, class R>
  static void of(V& v, R& r) {
    v("id", r.id);
    v("t", r.t);
    v("p", r.p);
    v("half_extent", r.half_extent);
  }
};

template <>
struct Fields<StatsRecord> {
  static constexpr const char* kType = "stats";
  template <class V, class R>
  static void of(V& v, R& r) {
    v("id", r.id);
    v("iteration", r.iteration);
    v("t", r.t);
    v("search_ms", orNull(r.search_ms));
    v("opt_ms", orNull(r.opt_ms));
    v("check_ms", orNull(r.check_ms));
    v("total_ms", orNull(r.total_ms));
    // Added after version 1 began: logs without it read as not measured.
    v("cpu_ms", optional(orNull(r.cpu_ms)));
    v("delta_t", r.delta_t);
    v("outcome", outcome(r.outcome));
    v("rejected", r.rejected);
    v("late", r.late);
    v("mode", r.mode);
    v("fault_handed", r.fault_handed);
    v("fault_dropped", r.fault_dropped);
    v("fault_delayed", r.fault_delayed);
    v("fault_duplicated", r.fault_duplicated);
  }
};

template <>
struct Fields<EndRecord> {
  static constexpr const char* kType = "end";
  template <class V, class R>
  static void of(V& v, R& r) {
    v("t_start", r.t_start);
    v("t", r.t);
    v("reason", r.reason);
    v("agent_trajectories", r.agent_trajectories);
    v("obstacle_messages", r.obstacle_messages);
    v("unknown_agent_ids", r.unknown_agent_ids);
    v("rejected", r.rejected);
  }
};

// --- writing: each field as the log spells it -------------------------------------------------

template <class T>
json value(const T& x);
json value(const Vec3& v) { return vec(v); }
json value(const Mat34& c) { return mat(c); }
json value(const Workspace& w) { return workspaceJson(w); }
json value(const scenario::AgentSpec& a) { return agentJson(a); }
json value(const scenario::ObstacleSpec& o) { return obstacleJson(o); }
template <class D>
json value(const OrNull<D>& n) {
  return n.x;  // null when not finite
}
template <class W>
json value(const Optional<W>& o) {
  return value(o.w);
}
template <class S>
json value(const Outcome<S>& o) {
  return o.x;
}
template <class T>
json value(const std::vector<T>& xs) {
  json a = json::array();
  for (const T& x : xs) a.push_back(value(x));
  return a;
}
template <class T>
json value(const T& x) {
  if constexpr (std::is_enum_v<T>) {
    return toString(x);
  } else {
    return x;
  }
}

template <class R>
void writeRecord(json& j, const R& r) {
  j = json::object();
  j["type"] = Fields<R>::kType;
  auto put = [&j](const char* key, const auto& x) { j[key] = value(x); };
  Fields<R>::of(put, r);
}

// --- reading: each field strictly (strict_json), then what the record must satisfy ----------

struct FieldReader {
  const json& j;
  template <class T>
  void operator()(const char* key, T& x) const {
    field(j, key, x);
  }
  void operator()(const char* key, OrNull<double> n) const { numberOrNull(j, key, n.x); }
  template <class W>
  void operator()(const char* key, Optional<W> o) const {
    if (j.contains(key)) (*this)(key, o.w);
  }
  void operator()(const char* key, Outcome<std::string> o) const {
    field(j, key, o.x);
    const auto& names = outcomeNames();
    if (std::find(names.begin(), names.end(), o.x) == names.end()) {
      throw Error(key, expectedOneOf(names, j[key]));
    }
  }
};

void check(const HeaderRecord& h) {
  if (!(h.rate > 0.0)) throw Error("rate", "must be > 0");
}
void check(const ScenarioRecord& r) {
  const scenario::Scenario& s = r.scenario;
  if (!(s.goal_radius > 0.0)) throw Error("goal_radius", "must be > 0");
  std::set<int> ids;
  for (size_t i = 0; i < s.agents.size(); ++i) {
    if (!ids.insert(s.agents[i].id).second) {
      throw Error("agents[" + std::to_string(i) + "].id",
                  "duplicate agent id " + std::to_string(s.agents[i].id));
    }
  }
}
void check(const TrajectoryRecord& t) { strict_json::checkPiecewise(t.traj); }
template <class R>
void check(const R&) {}

template <class R>
void readRecord(const json& j, R& r) {
  requireObject(j);
  R out;
  FieldReader read{j};
  Fields<R>::of(read, out);
  check(out);
  r = std::move(out);
}

void readRecord(const json& j, EventRecord& r) {
  requireObject(j);
  EventRecord e;
  field(j, "event", e.event);
  field(j, "t", e.t);
  e.fields = j;
  for (const char* key : {"type", "event", "t"}) e.fields.erase(key);
  r = std::move(e);
}

// What the strict reader throws is a RunLogError for the callers of from_json.
template <class R>
void readOrThrow(const json& j, R& r) {
  try {
    readRecord(j, r);
  } catch (const Error& e) {
    throw RunLogError(e.what());
  }
}

}  // namespace

void to_json(json& j, const HeaderRecord& r) { writeRecord(j, r); }
void to_json(json& j, const ScenarioRecord& r) { writeRecord(j, r); }
void to_json(json& j, const TrajectoryRecord& r) { writeRecord(j, r); }
void to_json(json& j, const StateRecord& r) { writeRecord(j, r); }
void to_json(json& j, const ObstacleTruthRecord& r) { writeRecord(j, r); }
void to_json(json& j, const StatsRecord& r) { writeRecord(j, r); }
void to_json(json& j, const EndRecord& r) { writeRecord(j, r); }
void to_json(json& j, const EventRecord& r) {
  j = r.fields.is_object() ? r.fields : json::object();
  j["type"] = "event";
  j["event"] = r.event;
  j["t"] = r.t;
}

void from_json(const json& j, HeaderRecord& r) { readOrThrow(j, r); }
void from_json(const json& j, ScenarioRecord& r) { readOrThrow(j, r); }
void from_json(const json& j, TrajectoryRecord& r) { readOrThrow(j, r); }
void from_json(const json& j, StateRecord& r) { readOrThrow(j, r); }
void from_json(const json& j, ObstacleTruthRecord& r) { readOrThrow(j, r); }
void from_json(const json& j, StatsRecord& r) { readOrThrow(j, r); }
void from_json(const json& j, EventRecord& r) { readOrThrow(j, r); }
void from_json(const json& j, EndRecord& r) { readOrThrow(j, r); }

// --- writer ----------------------------------------------------------------------------------

RunLogWriter::RunLogWriter(std::ostream& out, const HeaderRecord& header) : out_(out) {
  writeLine(header);
}

void RunLogWriter::writeLine(const json& object) {
  // NaN and infinities are written as null; invalid UTF-8 in strings is replaced.
  out_ << object.dump(-1, ' ', false, json::error_handler_t::replace) << '\n';
  ++lines_;
}

void RunLogWriter::writeScenario(const ScenarioRecord& r) { writeLine(r); }
void RunLogWriter::writeTrajectory(const TrajectoryRecord& r) { writeLine(r); }
void RunLogWriter::writeState(const StateRecord& r) { writeLine(r); }
void RunLogWriter::writeObstacleTruth(const ObstacleTruthRecord& r) { writeLine(r); }
void RunLogWriter::writeStats(const StatsRecord& r) { writeLine(r); }
void RunLogWriter::writeEvent(const EventRecord& r) { writeLine(r); }
void RunLogWriter::writeEnd(const EndRecord& r) { writeLine(r); }
void RunLogWriter::flush() { out_.flush(); }
bool RunLogWriter::good() const { return out_.good(); }

// --- reader ----------------------------------------------------------------------------------

namespace {

// One line as JSON; empty on success, else "not valid JSON: column 23: syntax error ...".
std::string parseLine(const std::string& text, json* out) {
  try {
    *out = strict_json::parse(text);
  } catch (const Error& e) {
    return e.what();
  }
  return {};
}

// Line 1: a header of this schema and of a version this reader knows. Empty when it is.
std::string readHeader(const std::string& text, HeaderRecord* out) {
  const std::string refuse = "line 1: not a run log header: ";
  json j;
  if (std::string e = parseLine(text, &j); !e.empty()) return refuse + e;
  if (!j.is_object()) return refuse + "not a JSON object";
  auto type = j.find("type");
  if (type == j.end() || !type->is_string() || *type != "header") {
    return refuse + "the first record is not of type \"header\" (logs written before schema " +
           "version 1 have none and are not read)";
  }
  try {
    std::string schema;
    field(j, "schema", schema);
    if (schema != kRunLogSchema) {
      return refuse + "schema \"" + schema + "\", expected \"" + kRunLogSchema + "\"";
    }
    int version = 0;
    field(j, "version", version);
    if (version > kRunLogVersion) {
      return "line 1: run log version " + std::to_string(version) +
             " is newer than this reader (version " + std::to_string(kRunLogVersion) + ")";
    }
    if (version < 1) return refuse + "version " + std::to_string(version) + " (must be >= 1)";
    from_json(j, *out);
  } catch (const std::exception& ex) {
    return refuse + ex.what();
  }
  return {};
}

}  // namespace

namespace {

// The lines after the header, into a log: each record kept or skipped with its reason, then
// the committed agent trajectories placed on the scenario's agents' flown paths.
class LogReader {
 public:
  LogReader(RunLog* log, const ReadOptions& options) : log_(*log), options_(options) {}

  void readLine(long long lineno, const std::string& text) {
    try {
      json j;
      if (std::string e = parseLine(text, &j); !e.empty()) {
        skip(lineno, std::move(e));
        return;
      }
      if (!j.is_object()) {
        skip(lineno, "not a JSON object");
        return;
      }
      auto type_it = j.find("type");
      if (type_it == j.end() || !type_it->is_string()) {
        skip(lineno, "no \"type\" string");
        return;
      }
      readRecord(j, type_it->get<std::string>(), lineno);
    } catch (const std::exception& ex) {
      skip(lineno, std::string("unreadable line: ") + ex.what());
    }
  }

  // Without a scenario, every committed agent trajectory is skipped; with one, those of
  // agents it does not have and those the flown paths refuse.
  void placeTrajectories() {
    if (!log_.has_scenario) {
      for (const Pending& p : pending_) {
        skip(p.line, "trajectory: no scenario line to place agent " + std::to_string(p.id));
        --log_.counts["trajectory"];
      }
      return;
    }
    std::map<int, int> index;
    for (size_t i = 0; i < log_.scenario.agents.size(); ++i) {
      index[log_.scenario.agents[i].id] = static_cast<int>(i);
      log_.agents.emplace_back(log_.scenario.agents[i].start);
    }
    std::vector<std::vector<CommittedTrajectory>> msgs(log_.agents.size());
    std::vector<std::vector<long long>> lines(log_.agents.size());
    for (Pending& p : pending_) {
      auto it = index.find(p.id);
      if (it == index.end()) {
        skip(p.line, "trajectory: agent " + std::to_string(p.id) + " is not in the scenario");
        --log_.counts["trajectory"];
        continue;
      }
      msgs[it->second].push_back(std::move(p.msg));
      lines[it->second].push_back(p.line);
    }
    for (size_t i = 0; i < log_.agents.size(); ++i) {
      std::vector<std::string> errors;
      log_.agents[i].addAll(std::move(msgs[i]), &errors);
      for (size_t k = 0; k < errors.size(); ++k) {
        if (errors[k].empty()) continue;
        skip(lines[i][k], "trajectory: " + errors[k]);
        --log_.counts["trajectory"];
      }
    }
  }

 private:
  struct Pending {
    long long line;
    int id;
    CommittedTrajectory msg;
  };

  void skip(long long line, std::string reason) {
    ++log_.skipped;
    if (static_cast<long long>(log_.skipped_lines.size()) < options_.max_reasons) {
      log_.skipped_lines.push_back({line, std::move(reason)});
    }
  }

  // Reads the record; false (and the line skipped) when it is not usable.
  template <class Record>
  bool parse(const json& j, const std::string& type, long long lineno, Record& record) {
    try {
      from_json(j, record);
      ++log_.counts[type];
      return true;
    } catch (const std::exception& ex) {
      skip(lineno, type + ": " + ex.what());
      return false;
    }
  }

  // Keeps a usable record of one of the scenario's single ones, or skips a second one.
  template <class Record>
  bool parseOnce(const json& j, const std::string& type, long long lineno, bool* has,
                 const char* second, Record& record) {
    if (*has) {
      skip(lineno, second);
      return false;
    }
    return parse(j, type, lineno, record);
  }

  // A record of one of the times the log's range covers: kept in *list when `keep`.
  template <class Record>
  void parseTimed(const json& j, const std::string& type, long long lineno, bool keep,
                  std::vector<Record>* list) {
    Record r;
    if (!parse(j, type, lineno, r)) return;
    updateRange(&log_, r.t);
    if (keep) list->push_back(std::move(r));
  }

  void readRecord(const json& j, const std::string& type, long long lineno) {
    if (type == "header") {
      skip(lineno, "a second header");
    } else if (type == "scenario") {
      ScenarioRecord r;
      if (parseOnce(j, type, lineno, &log_.has_scenario, "a second scenario", r)) {
        log_.scenario = std::move(r.scenario);
        log_.scenario_yaml = std::move(r.yaml);
        log_.has_scenario = true;
      }
    } else if (type == "trajectory") {
      readTrajectory(j, type, lineno);
    } else if (type == "state") {
      parseTimed(j, type, lineno, options_.keep_states, &log_.states);
    } else if (type == "obstacle_truth") {
      parseTimed(j, type, lineno, options_.keep_obstacle_truth, &log_.obstacle_truth);
    } else if (type == "stats") {
      parseTimed(j, type, lineno, true, &log_.stats);
    } else if (type == "event") {
      parseTimed(j, type, lineno, true, &log_.events);
    } else if (type == "end") {
      EndRecord r;
      if (parseOnce(j, type, lineno, &log_.has_end, "a second end record", r)) {
        updateRange(&log_, r.t);
        log_.end = std::move(r);
        log_.has_end = true;
      }
    } else {
      ++log_.unknown_types[type];  // a record type added after this reader: not an error
    }
  }

  void readTrajectory(const json& j, const std::string& type, long long lineno) {
    TrajectoryRecord r;
    if (!parse(j, type, lineno, r)) return;
    updateRange(&log_, r.stamp);
    updateRange(&log_, r.recv);
    if (r.kind == TrajectoryKind::kAgent && r.committed) {
      // As the monitor does with the wire's unsigned sequence numbers.
      pending_.push_back(
          {lineno, r.id, CommittedTrajectory{static_cast<std::int64_t>(r.seq), r.stamp, r.traj}});
    }
    if (options_.keep_trajectories) log_.trajectories.push_back(std::move(r));
  }

  RunLog& log_;
  const ReadOptions& options_;
  std::vector<Pending> pending_;
};

}  // namespace

std::string readRunLog(std::istream& in, RunLog* out, const ReadOptions& options) {
  *out = RunLog{};
  RunLog& log = *out;
  std::string text;
  if (!std::getline(in, text)) {
    return in.bad() ? "the stream failed while reading line 1" : "line 1: the log is empty";
  }
  if (std::string e = readHeader(text, &log.header); !e.empty()) return e;
  log.lines = 1;
  log.counts["header"] = 1;
  LogReader reader(&log, options);
  long long lineno = 1;
  while (std::getline(in, text)) {
    ++lineno;
    if (text.find_first_not_of(" \t\r\n") == std::string::npos) continue;
    ++log.lines;
    reader.readLine(lineno, text);
  }
  const bool failed = in.bad();
  reader.placeTrajectories();
  std::stable_sort(log.skipped_lines.begin(), log.skipped_lines.end(),
                   [](const SkippedLine& a, const SkippedLine& b) { return a.line < b.line; });
  if (failed) return "the stream failed while reading line " + std::to_string(lineno + 1);
  if (options.strict && log.skipped > 0) {
    return log.skipped_lines.empty() ? std::to_string(log.skipped) + " lines skipped"
                                     : toString(log.skipped_lines.front());
  }
  if (!log.has_scenario) return "the log has no valid scenario line";
  return {};
}

std::string readRunLogFile(const std::string& path, RunLog* out, const ReadOptions& options) {
  std::ifstream in(path);
  if (!in) {
    *out = RunLog{};
    return "cannot open " + path;
  }
  std::string e = readRunLog(in, out, options);
  return e.empty() ? e : path + ": " + e;
}

}  // namespace mader::monitor
