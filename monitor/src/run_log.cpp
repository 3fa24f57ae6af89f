#include "mader_monitor/run_log.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <istream>
#include <limits>
#include <ostream>
#include <set>
#include <utility>
#include <variant>

namespace mader::monitor {
namespace {

using json = nlohmann::json;

json num(double x) { return std::isfinite(x) ? json(x) : json(); }

json vec(const Vec3& v) { return json::array({num(v.x()), num(v.y()), num(v.z())}); }

std::string quoted(const char* key) { return std::string("\"") + key + "\""; }

// --- field readers: empty string on success, else why the field is unusable ---------------

std::string getNumber(const json& j, const char* key, double* out, bool required = true,
                      bool allow_null = false) {
  auto it = j.find(key);
  if (it == j.end()) return required ? "missing field " + quoted(key) : std::string();
  if (it->is_null() && allow_null) {
    *out = kNaN;
    return {};
  }
  if (!it->is_number()) return "field " + quoted(key) + " is not a number";
  const double x = it->get<double>();
  if (!std::isfinite(x)) return "field " + quoted(key) + " is not finite";
  *out = x;
  return {};
}

std::string getInt(const json& j, const char* key, int* out) {
  auto it = j.find(key);
  if (it == j.end()) return "missing field " + quoted(key);
  if (!it->is_number_integer()) return "field " + quoted(key) + " is not an integer";
  if (it->is_number_unsigned()) {
    const auto u = it->get<std::uint64_t>();
    if (u > static_cast<std::uint64_t>(std::numeric_limits<int>::max())) {
      return "field " + quoted(key) + " is out of range";
    }
    *out = static_cast<int>(u);
    return {};
  }
  const auto v = it->get<std::int64_t>();
  if (v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max()) {
    return "field " + quoted(key) + " is out of range";
  }
  *out = static_cast<int>(v);
  return {};
}

std::string getInt64(const json& j, const char* key, std::int64_t* out) {
  auto it = j.find(key);
  if (it == j.end()) return "missing field " + quoted(key);
  if (!it->is_number_integer()) return "field " + quoted(key) + " is not an integer";
  if (it->is_number_unsigned() &&
      it->get<std::uint64_t>() >
          static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max())) {
    return "field " + quoted(key) + " is out of range";
  }
  *out = it->get<std::int64_t>();
  return {};
}

std::string getBool(const json& j, const char* key, bool* out) {
  auto it = j.find(key);
  if (it == j.end()) return "missing field " + quoted(key);
  if (!it->is_boolean()) return "field " + quoted(key) + " is not a boolean";
  *out = it->get<bool>();
  return {};
}

std::string getString(const json& j, const char* key, std::string* out, bool required = true) {
  auto it = j.find(key);
  if (it == j.end()) return required ? "missing field " + quoted(key) : std::string();
  if (!it->is_string()) return "field " + quoted(key) + " is not a string";
  *out = it->get<std::string>();
  return {};
}

bool readVec3(const json& a, Vec3* out) {
  if (!a.is_array() || a.size() != 3) return false;
  Vec3 v;
  for (int k = 0; k < 3; ++k) {
    if (!a[k].is_number()) return false;
    v[k] = a[k].get<double>();
  }
  if (!v.allFinite()) return false;
  *out = v;
  return true;
}

std::string getVec3(const json& j, const char* key, Vec3* out, bool required = true) {
  auto it = j.find(key);
  if (it == j.end()) return required ? "missing field " + quoted(key) : std::string();
  if (!readVec3(*it, out)) return "field " + quoted(key) + " is not 3 finite numbers";
  return {};
}

// Runs the readers in order and keeps the first error.
struct Fields {
  std::string error;
  Fields& operator<<(std::string e) {
    if (error.empty()) error = std::move(e);
    return *this;
  }
};

// --- obstacle models ---------------------------------------------------------------------

template <class... Fs>
struct Overloaded : Fs... {
  using Fs::operator()...;
};
template <class... Fs>
Overloaded(Fs...) -> Overloaded<Fs...>;

json modelToJson(const obstacles::Model& m) {
  json j = std::visit(Overloaded{[](const obstacles::Static& s) -> json {
                                   return {{"motion", "static"}, {"center", vec(s.center)}};
                                 },
                                 [](const obstacles::Trefoil& s) -> json {
                                   return {{"motion", "trefoil"},
                                           {"scale", num(s.scale)},
                                           {"slower", num(s.slower)},
                                           {"phi", num(s.phi)},
                                           {"offset", vec(s.offset)}};
                                 },
                                 [](const obstacles::UpDown& s) -> json {
                                   return {{"motion", "up_down"},
                                           {"center", vec(s.center)},
                                           {"amplitude", num(s.amplitude)},
                                           {"period", num(s.period)},
                                           {"phase", num(s.phase)}};
                                 }},
                      m.motion);
  j["half_extent"] = vec(m.half_extent);
  return j;
}

std::string modelFromJson(const json& j, obstacles::Model* out) {
  if (!j.is_object()) return "model is not an object";
  obstacles::Model m;
  std::string motion;
  Fields f;
  f << getString(j, "motion", &motion) << getVec3(j, "half_extent", &m.half_extent);
  if (!f.error.empty()) return f.error;
  if (motion == "static") {
    obstacles::Static s;
    f << getVec3(j, "center", &s.center);
    m.motion = s;
  } else if (motion == "trefoil") {
    obstacles::Trefoil s;
    f << getNumber(j, "scale", &s.scale) << getNumber(j, "slower", &s.slower)
      << getNumber(j, "phi", &s.phi) << getVec3(j, "offset", &s.offset);
    m.motion = s;
  } else if (motion == "up_down") {
    obstacles::UpDown s;
    f << getVec3(j, "center", &s.center) << getNumber(j, "amplitude", &s.amplitude)
      << getNumber(j, "period", &s.period) << getNumber(j, "phase", &s.phase);
    m.motion = s;
  } else {
    return "unknown motion \"" + motion + "\"";
  }
  if (!f.error.empty()) return f.error;
  if (std::string e = m.validate(); !e.empty()) return e;
  *out = m;
  return {};
}

std::string obstaclesFromJson(const json& j, const char* key,
                              std::vector<scenario::ObstacleSpec>* out) {
  out->clear();
  auto it = j.find(key);
  if (it == j.end()) return {};
  if (!it->is_array()) return "field " + quoted(key) + " is not an array";
  std::set<int> ids;
  for (size_t i = 0; i < it->size(); ++i) {
    const json& o = (*it)[i];
    const std::string where = std::string(key) + "[" + std::to_string(i) + "]: ";
    if (!o.is_object()) return where + "not an object";
    scenario::ObstacleSpec s;
    if (std::string e = getInt(o, "id", &s.id); !e.empty()) return where + e;
    auto m = o.find("model");
    if (m == o.end()) return where + "missing field \"model\"";
    if (std::string e = modelFromJson(*m, &s.model); !e.empty()) return where + e;
    out->push_back(s);
  }
  return {};
}

// --- trajectories --------------------------------------------------------------------------

std::string coeffsFromJson(const json& c, size_t segments, std::vector<Mat34>* out) {
  if (!c.is_array()) return "field \"coeffs\" is not an array";
  if (c.size() != segments) {
    return "field \"coeffs\" has " + std::to_string(c.size()) + " intervals for " +
           std::to_string(segments + 1) + " breakpoints";
  }
  out->resize(segments);
  for (size_t i = 0; i < segments; ++i) {
    const std::string bad =
        "coeffs[" + std::to_string(i) + "] is not 3 axes of 4 finite numbers [a, b, c, d]";
    const json& s = c[i];
    if (!s.is_array() || s.size() != 3) return bad;
    for (int k = 0; k < 3; ++k) {
      const json& row = s[k];
      if (!row.is_array() || row.size() != 4) return bad;
      for (int l = 0; l < 4; ++l) {
        if (!row[l].is_number()) return bad;
        const double x = row[l].get<double>();
        if (!std::isfinite(x)) return bad;
        (*out)[i](k, l) = x;
      }
    }
  }
  return {};
}

void updateRange(RunLog* log, double t) {
  if (!std::isfinite(t)) return;
  if (!(log->t_min <= t)) log->t_min = t;
  if (!(log->t_max >= t)) log->t_max = t;
}

}  // namespace

const char* toString(TrajectoryKind k) {
  return k == TrajectoryKind::kAgent ? "agent" : "dynamic_obstacle";
}

// --- to json ---------------------------------------------------------------------------------

json toJson(const scenario::Scenario& s) {
  json agents = json::array();
  for (const scenario::AgentSpec& a : s.agents) {
    agents.push_back({{"id", a.id},
                      {"start", vec(a.start)},
                      {"goal", vec(a.goal)},
                      {"half_extent", vec(a.half_extent)},
                      {"v_max", vec(a.v_max)},
                      {"a_max", vec(a.a_max)}});
  }
  auto obstacles = [](const std::vector<scenario::ObstacleSpec>& list) {
    json out = json::array();
    for (const scenario::ObstacleSpec& o : list) {
      out.push_back({{"id", o.id}, {"model", modelToJson(o.model)}});
    }
    return out;
  };
  return {{"type", "scenario"},
          {"name", s.name},
          {"seed", s.seed},
          {"goal_radius", num(s.goal_radius)},
          {"timeout", num(s.timeout)},
          {"agents", agents},
          {"dynamic_obstacles", obstacles(s.dynamic_obstacles)},
          {"static_obstacles", obstacles(s.static_obstacles)},
          {"octomap_file", s.octomap_file},
          {"octomap_resolution", num(s.octomap_resolution)}};
}

json toJson(const TrajectoryRecord& r) {
  json times = json::array();
  for (double t : r.traj.times) times.push_back(num(t));
  json coeffs = json::array();
  for (const Mat34& c : r.traj.coeffs) {
    json seg = json::array();
    for (int k = 0; k < 3; ++k) {
      seg.push_back(json::array({num(c(k, 0)), num(c(k, 1)), num(c(k, 2)), num(c(k, 3))}));
    }
    coeffs.push_back(std::move(seg));
  }
  return {{"type", "trajectory"},      {"id", r.id},
          {"kind", toString(r.kind)},  {"seq", r.seq},
          {"stamp", num(r.stamp)},     {"recv", num(r.recv)},
          {"committed", r.committed},  {"half_extent", vec(r.half_extent)},
          {"times", std::move(times)}, {"coeffs", std::move(coeffs)}};
}

json toJson(const StateRecord& r) {
  json j = {{"type", "state"}, {"id", r.id}, {"t", num(r.t)}, {"p", vec(r.p)}, {"v", vec(r.v)}};
  if (r.a.allFinite()) j["a"] = vec(r.a);
  if (!r.status.empty()) j["status"] = r.status;
  return j;
}

json toJson(const ObstacleTruthRecord& r) {
  return {{"type", "obstacle_truth"},
          {"id", r.id},
          {"t", num(r.t)},
          {"p", vec(r.p)},
          {"half_extent", vec(r.half_extent)}};
}

json toJson(const IterationStats& r) {
  return {{"type", "stats"},
          {"id", r.agent_id},
          {"t", num(r.t)},
          {"search_ms", num(r.search_ms)},
          {"opt_ms", num(r.opt_ms)},
          {"check_ms", num(r.check_ms)},
          {"total_ms", num(r.total_ms)},
          {"outcome", r.outcome}};
}

json toJson(const EventRecord& r) {
  json j = r.fields.is_object() ? r.fields : json::object();
  j["type"] = "event";
  j["event"] = r.event;
  j["t"] = num(r.t);
  return j;
}

// --- from json -------------------------------------------------------------------------------

std::string fromJson(const json& j, scenario::Scenario* out) {
  if (!j.is_object()) return "not an object";
  scenario::Scenario s;
  Fields f;
  f << getNumber(j, "goal_radius", &s.goal_radius) << getString(j, "name", &s.name, false)
    << getNumber(j, "timeout", &s.timeout, false)
    << getString(j, "octomap_file", &s.octomap_file, false)
    << getNumber(j, "octomap_resolution", &s.octomap_resolution, false);
  if (!f.error.empty()) return f.error;
  if (!(s.goal_radius > 0.0)) return "goal_radius must be > 0";
  if (auto it = j.find("seed"); it != j.end()) {
    if (!it->is_number_integer() || (!it->is_number_unsigned() && it->get<std::int64_t>() < 0) ||
        it->get<std::uint64_t>() > std::numeric_limits<unsigned>::max()) {
      return "field \"seed\" is not an unsigned integer";
    }
    s.seed = static_cast<unsigned>(it->get<std::uint64_t>());
  }
  auto agents = j.find("agents");
  if (agents == j.end()) return "missing field \"agents\"";
  if (!agents->is_array()) return "field \"agents\" is not an array";
  std::set<int> ids;
  for (size_t i = 0; i < agents->size(); ++i) {
    const json& a = (*agents)[i];
    const std::string where = "agents[" + std::to_string(i) + "]: ";
    if (!a.is_object()) return where + "not an object";
    scenario::AgentSpec spec;
    Fields g;
    g << getInt(a, "id", &spec.id) << getVec3(a, "start", &spec.start)
      << getVec3(a, "goal", &spec.goal) << getVec3(a, "half_extent", &spec.half_extent)
      << getVec3(a, "v_max", &spec.v_max) << getVec3(a, "a_max", &spec.a_max);
    if (!g.error.empty()) return where + g.error;
    if ((spec.half_extent.array() < 0.0).any()) return where + "half_extent must be >= 0";
    if (!(spec.v_max.array() > 0.0).all() || !(spec.a_max.array() > 0.0).all()) {
      return where + "v_max and a_max must be > 0";
    }
    if (!ids.insert(spec.id).second) return where + "duplicate agent id " + std::to_string(spec.id);
    s.agents.push_back(spec);
  }
  f << obstaclesFromJson(j, "dynamic_obstacles", &s.dynamic_obstacles)
    << obstaclesFromJson(j, "static_obstacles", &s.static_obstacles);
  if (!f.error.empty()) return f.error;
  *out = std::move(s);
  return {};
}

std::string fromJson(const json& j, TrajectoryRecord* out) {
  if (!j.is_object()) return "not an object";
  TrajectoryRecord r;
  std::string kind;
  Fields f;
  f << getInt(j, "id", &r.id) << getString(j, "kind", &kind) << getInt64(j, "seq", &r.seq)
    << getNumber(j, "stamp", &r.stamp) << getNumber(j, "recv", &r.recv, false, true)
    << getBool(j, "committed", &r.committed);
  if (!f.error.empty()) return f.error;
  if (kind == "agent") {
    r.kind = TrajectoryKind::kAgent;
  } else if (kind == "dynamic_obstacle") {
    r.kind = TrajectoryKind::kDynamicObstacle;
  } else {
    return "unknown kind \"" + kind + "\"";
  }
  r.half_extent = Vec3::Constant(kNaN);
  if (std::string e = getVec3(j, "half_extent", &r.half_extent, false); !e.empty()) return e;
  auto times = j.find("times");
  if (times == j.end()) return "missing field \"times\"";
  if (!times->is_array() || times->size() < 2) return "field \"times\" is not 2 or more numbers";
  for (const json& t : *times) {
    if (!t.is_number()) return "field \"times\" holds something that is not a number";
    r.traj.times.push_back(t.get<double>());
  }
  auto coeffs = j.find("coeffs");
  if (coeffs == j.end()) return "missing field \"coeffs\"";
  if (std::string e = coeffsFromJson(*coeffs, times->size() - 1, &r.traj.coeffs); !e.empty()) {
    return e;
  }
  if (std::string e = r.traj.validate(); !e.empty()) return e;
  *out = std::move(r);
  return {};
}

std::string fromJson(const json& j, StateRecord* out) {
  if (!j.is_object()) return "not an object";
  StateRecord r;
  Fields f;
  f << getInt(j, "id", &r.id) << getNumber(j, "t", &r.t) << getVec3(j, "p", &r.p)
    << getVec3(j, "v", &r.v) << getVec3(j, "a", &r.a, false)
    << getString(j, "status", &r.status, false);
  if (!f.error.empty()) return f.error;
  *out = std::move(r);
  return {};
}

std::string fromJson(const json& j, ObstacleTruthRecord* out) {
  if (!j.is_object()) return "not an object";
  ObstacleTruthRecord r;
  Fields f;
  f << getInt(j, "id", &r.id) << getNumber(j, "t", &r.t) << getVec3(j, "p", &r.p)
    << getVec3(j, "half_extent", &r.half_extent);
  if (!f.error.empty()) return f.error;
  *out = r;
  return {};
}

std::string fromJson(const json& j, IterationStats* out) {
  if (!j.is_object()) return "not an object";
  IterationStats r;
  Fields f;
  f << getInt(j, "id", &r.agent_id) << getString(j, "outcome", &r.outcome)
    << getNumber(j, "t", &r.t, false, true) << getNumber(j, "search_ms", &r.search_ms, false, true)
    << getNumber(j, "opt_ms", &r.opt_ms, false, true)
    << getNumber(j, "check_ms", &r.check_ms, false, true)
    << getNumber(j, "total_ms", &r.total_ms, false, true);
  if (!f.error.empty()) return f.error;
  *out = std::move(r);
  return {};
}

std::string fromJson(const json& j, EventRecord* out) {
  if (!j.is_object()) return "not an object";
  EventRecord r;
  Fields f;
  f << getString(j, "event", &r.event) << getNumber(j, "t", &r.t, false, true);
  if (!f.error.empty()) return f.error;
  r.fields = j;
  r.fields.erase("type");
  r.fields.erase("event");
  r.fields.erase("t");
  *out = std::move(r);
  return {};
}

// --- writer ----------------------------------------------------------------------------------

void RunLogWriter::writeLine(const json& object) {
  out_ << object.dump(-1, ' ', false, json::error_handler_t::replace) << '\n';
  ++lines_;
}

void RunLogWriter::writeScenario(const scenario::Scenario& s) { writeLine(toJson(s)); }
void RunLogWriter::writeTrajectory(const TrajectoryRecord& r) { writeLine(toJson(r)); }
void RunLogWriter::writeState(const StateRecord& r) { writeLine(toJson(r)); }
void RunLogWriter::writeObstacleTruth(const ObstacleTruthRecord& r) { writeLine(toJson(r)); }
void RunLogWriter::writeStats(const IterationStats& r) { writeLine(toJson(r)); }
void RunLogWriter::writeEvent(const EventRecord& r) { writeLine(toJson(r)); }
void RunLogWriter::flush() { out_.flush(); }
bool RunLogWriter::good() const { return out_.good(); }

// --- reader ----------------------------------------------------------------------------------

std::string readRunLog(std::istream& in, RunLog* out, const ReadOptions& options) {
  *out = RunLog{};
  RunLog& log = *out;
  auto skip = [&](long long line, std::string reason) {
    ++log.skipped;
    if (static_cast<long long>(log.skipped_lines.size()) < options.max_reasons) {
      log.skipped_lines.push_back({line, std::move(reason)});
    }
  };
  struct Pending {
    long long line;
    int id;
    CommittedTrajectory msg;
  };
  std::vector<Pending> pending;

  std::string text;
  long long lineno = 0;
  while (std::getline(in, text)) {
    ++lineno;
    if (text.find_first_not_of(" \t\r\n") == std::string::npos) continue;
    ++log.lines;
    try {
      json j;
      try {
        j = json::parse(text);
      } catch (const json::exception& ex) {
        skip(lineno, std::string("not valid JSON: ") + ex.what());
        continue;
      }
      if (!j.is_object()) {
        skip(lineno, "not a JSON object");
        continue;
      }
      std::string type;
      if (std::string e = getString(j, "type", &type); !e.empty()) {
        skip(lineno, e);
        continue;
      }
      std::string e;
      if (type == "scenario") {
        scenario::Scenario s;
        e = fromJson(j, &s);
        if (e.empty() && log.has_scenario) e = "a second scenario line";
        if (e.empty()) {
          log.scenario = std::move(s);
          log.has_scenario = true;
        }
      } else if (type == "trajectory") {
        TrajectoryRecord r;
        e = fromJson(j, &r);
        if (e.empty()) {
          updateRange(&log, r.stamp);
          updateRange(&log, r.recv);
          if (r.kind == TrajectoryKind::kAgent && r.committed) {
            pending.push_back({lineno, r.id, CommittedTrajectory{r.seq, r.stamp, r.traj}});
          }
          if (options.keep_trajectories) log.trajectories.push_back(std::move(r));
        }
      } else if (type == "state") {
        StateRecord r;
        e = fromJson(j, &r);
        if (e.empty()) {
          updateRange(&log, r.t);
          if (options.keep_states) log.states.push_back(std::move(r));
        }
      } else if (type == "obstacle_truth") {
        ObstacleTruthRecord r;
        e = fromJson(j, &r);
        if (e.empty()) {
          updateRange(&log, r.t);
          if (options.keep_obstacle_truth) log.obstacle_truth.push_back(r);
        }
      } else if (type == "stats") {
        IterationStats r;
        e = fromJson(j, &r);
        if (e.empty()) {
          updateRange(&log, r.t);
          log.stats.push_back(std::move(r));
        }
      } else if (type == "event") {
        EventRecord r;
        e = fromJson(j, &r);
        if (e.empty()) {
          updateRange(&log, r.t);
          log.events.push_back(std::move(r));
        }
      } else {
        skip(lineno, "unknown type \"" + type + "\"");
        continue;
      }
      if (!e.empty()) {
        skip(lineno, type + ": " + e);
      } else {
        ++log.counts[type];
      }
    } catch (const std::exception& ex) {
      skip(lineno, std::string("unreadable line: ") + ex.what());
    }
  }
  const bool failed = in.bad();

  if (!log.has_scenario) {
    for (const Pending& p : pending) {
      skip(p.line, "trajectory: no scenario line to place agent " + std::to_string(p.id));
      --log.counts["trajectory"];
    }
  } else {
    std::map<int, int> index;
    for (size_t i = 0; i < log.scenario.agents.size(); ++i) {
      index[log.scenario.agents[i].id] = static_cast<int>(i);
      log.agents.emplace_back(log.scenario.agents[i].start);
    }
    std::vector<std::vector<CommittedTrajectory>> msgs(log.agents.size());
    std::vector<std::vector<long long>> lines(log.agents.size());
    for (Pending& p : pending) {
      auto it = index.find(p.id);
      if (it == index.end()) {
        skip(p.line, "trajectory: agent " + std::to_string(p.id) + " is not in the scenario");
        --log.counts["trajectory"];
        continue;
      }
      msgs[it->second].push_back(std::move(p.msg));
      lines[it->second].push_back(p.line);
    }
    for (size_t i = 0; i < log.agents.size(); ++i) {
      std::vector<std::string> errors;
      log.agents[i].addAll(std::move(msgs[i]), &errors);
      for (size_t k = 0; k < errors.size(); ++k) {
        if (errors[k].empty()) continue;
        skip(lines[i][k], "trajectory: " + errors[k]);
        --log.counts["trajectory"];
      }
    }
  }
  std::stable_sort(log.skipped_lines.begin(), log.skipped_lines.end(),
                   [](const SkippedLine& a, const SkippedLine& b) { return a.line < b.line; });
  if (failed) return "the stream failed while reading line " + std::to_string(lineno + 1);
  if (!log.has_scenario) return "the log has no valid scenario line";
  return {};
}

std::string readRunLogFile(const std::string& path, RunLog* out, const ReadOptions& options) {
  std::ifstream in(path);
  if (!in) {
    *out = RunLog{};
    return "cannot open " + path;
  }
  return readRunLog(in, out, options);
}

}  // namespace mader::monitor
