// Scenario files (see docs/scenarios.md for the full description):
//
//   name: circle8
//   seed: 1
//   goal_radius: 0.15        # m
//   timeout: 60              # s (simulation time)
//   defaults:                # applied to every agent unless the agent overrides
//     half_extent: [0.15, 0.15, 0.15]
//     v_max: [1.7, 1.7, 1.7]
//     a_max: [6.2, 6.2, 6.2]
//   formation: {type: circle, agents: 8, radius: 4, z: 1}   # circle | square | sphere; OR:
//   agents:
//     - {id: 0, start: [x, y, z], goal: [x, y, z]}   # optional half_extent, v_max, a_max
//   obstacles:
//     random: {dynamic: 10, pillars: 5, radius: 4}   # optional, generated with `seed`
//     dynamic:
//       - {id: 0, type: trefoil, scale: 1.0, slower: 2.0, phi: 0.0, offset: [0, 0, 1],
//          half_extent: [0.4, 0.4, 0.4]}
//       - {id: 1, type: updown, center: [0, 2, 1], amplitude: 1.0, period: 4.0, phase: 0.0,
//          half_extent: [0.2, 0.2, 2.0]}
//     static:
//       - {id: 100, center: [1, 1, 2], half_extent: [0.2, 0.2, 2.0]}
//     octomap: forest.bt       # optional, relative to the scenario file's folder
//     octomap_resolution: 0.1  # m
//
// Rules: exactly one of `formation` / `agents`; unknown and duplicate keys are errors; vectors
// are lists of exactly 3 finite numbers; numbers are plain (unquoted) YAML scalars; counts and
// ids are integers. Optional keys and their defaults: name (""; the file's stem for files),
// seed 1, goal_radius 0.15, timeout 60, defaults (the AgentSpec defaults), formation.z 1,
// agents[].id (its index), agents[].half_extent / v_max / a_max (from `defaults`),
// obstacles.dynamic[].id (its index), .half_extent (0.4 each), trefoil scale 1, slower 1, phi 0,
// up-down amplitude 1, period 4, phase 0, obstacles.static[].id (kFirstStaticId + its index),
// .half_extent (0.4 each), random.dynamic 0, random.pillars 0, octomap_resolution 0.1.
// Required: formation.type, .agents, .radius; agents[].start, .goal; dynamic[].type;
// trefoil offset; up-down center; static center; random.radius.
#include "mader_obstacles/scenario.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <map>
#include <random>
#include <set>
#include <sstream>
#include <system_error>
#include <utility>
#include <variant>

namespace mader::scenario {
namespace {

constexpr double kPi = 3.141592653589793238462643383280;

// Random obstacles (addRandomObstacles).
constexpr double kTrefoilHalfExtent = 0.4;  // m: the 0.8 m boxes
constexpr double kTrefoilClearance = 0.3;   // m between the boxes, over the whole orbit
// m: the orbit is sampled so that every point of it is this close (per axis) to a sample.
constexpr double kOrbitSampleTolerance = 0.02;
constexpr double kPillarClearance = 0.6;   // m between a pillar and a start or goal box
constexpr double kPillarHalfXY = 0.2;      // m
constexpr double kPillarHalfZ = 2.0;       // m (centred at z = kPillarHalfZ: from the floor)
constexpr double kRandomDiscFactor = 0.8;  // centres in the disc of 0.8 radius
constexpr int kMaxDraws = 1000;            // per obstacle before giving up

// ---------------------------------------------------------------------------------------------
// Small helpers

std::string fmt(double x) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof(buf), x);
  return std::string(buf, r.ptr);
}

std::string fmt(const Vec3& v) {
  return "[" + fmt(v.x()) + ", " + fmt(v.y()) + ", " + fmt(v.z()) + "]";
}

bool overlaps(const Vec3& ca, const Vec3& ha, const Vec3& cb, const Vec3& hb) {
  return ((ca - cb).cwiseAbs().array() < (ha + hb).array()).all();
}

bool finitePositive(const Vec3& v) { return v.allFinite() && (v.array() > 0.0).all(); }

// Uniform in [0, 1) from the top 53 bits: the same on every standard library.
double uniform01(std::mt19937_64& g) { return static_cast<double>(g() >> 11) * 0x1.0p-53; }
double uniform(std::mt19937_64& g, double lo, double hi) { return lo + (hi - lo) * uniform01(g); }

// A point uniform in the disc of radius r around the z-axis.
void uniformDisc(std::mt19937_64& g, double r, double* x, double* y) {
  const double rho = r * std::sqrt(uniform01(g));
  const double theta = 2.0 * kPi * uniform01(g);
  *x = rho * std::cos(theta);
  *y = rho * std::sin(theta);
}

int firstUnusedId(const std::set<int>& used, int from) {
  int id = from;
  while (used.count(id) != 0) ++id;
  return id;
}

// Boxes that every random obstacle keeps clear of: each agent's start and goal.
std::vector<Box> startAndGoalBoxes(const Scenario& s) {
  std::vector<Box> boxes;
  boxes.reserve(2 * s.agents.size());
  for (const AgentSpec& a : s.agents) {
    boxes.push_back(Box{a.start, a.half_extent});
    boxes.push_back(Box{a.goal, a.half_extent});
  }
  return boxes;
}

// True when the box of obstacle m (a trefoil) stays clear of every box in `boxes` by
// `clearance` (less kOrbitSampleTolerance) for all t. The orbit is 2 pi |slower|-periodic; it is
// sampled so finely that every point of it lies within kOrbitSampleTolerance per axis of a
// sample (|dx/dtau|, |dy/dtau| <= 5 s and |dz/dtau| <= 3 s).
bool trefoilClear(const obstacles::Model& m, const std::vector<Box>& boxes, double clearance) {
  const auto& tr = std::get<obstacles::Trefoil>(m.motion);
  const Vec3 reach(3.0 * tr.scale, 3.0 * tr.scale, tr.scale);  // |p - offset| per axis
  const Vec3 margin = Vec3::Constant(clearance);
  std::vector<const Box*> near;
  for (const Box& b : boxes) {
    if (overlaps(tr.offset, reach + m.half_extent, b.center, b.half_extent + margin)) {
      near.push_back(&b);
    }
  }
  if (near.empty()) return true;
  const double dtau_max = 2.0 * kOrbitSampleTolerance / (5.0 * tr.scale);
  const int n = std::max(64, static_cast<int>(std::ceil(2.0 * kPi / dtau_max)));
  const double period = 2.0 * kPi * std::abs(tr.slower);
  for (int k = 0; k < n; ++k) {
    const Vec3 p = m.position(period * static_cast<double>(k) / static_cast<double>(n));
    for (const Box* b : near) {
      if (overlaps(p, m.half_extent, b->center, b->half_extent + margin)) return false;
    }
  }
  return true;
}

// ---------------------------------------------------------------------------------------------
// Validation, with optional provenance ("line 12", "from formation at line 5") per item.

struct Origins {
  std::vector<std::string> agents, dynamic_obstacles, static_obstacles;
};

std::string itemLabel(const char* list, size_t i, int id, const std::vector<std::string>* origins) {
  std::string s = std::string(list) + "[" + std::to_string(i) + "] (id " + std::to_string(id);
  if (origins != nullptr && i < origins->size() && !(*origins)[i].empty()) {
    s += ", " + (*origins)[i];
  }
  return s + ")";
}

std::string validateImpl(const Scenario& s, const Origins* o) {
  const auto agentLabel = [&](size_t i) {
    return itemLabel("agents", i, s.agents[i].id, o ? &o->agents : nullptr);
  };
  const auto dynLabel = [&](size_t i) {
    return itemLabel("obstacles.dynamic", i, s.dynamic_obstacles[i].id,
                     o ? &o->dynamic_obstacles : nullptr);
  };
  const auto statLabel = [&](size_t i) {
    return itemLabel("obstacles.static", i, s.static_obstacles[i].id,
                     o ? &o->static_obstacles : nullptr);
  };

  if (!std::isfinite(s.goal_radius) || !(s.goal_radius > 0.0)) {
    return "goal_radius must be finite and > 0 (got " + fmt(s.goal_radius) + ")";
  }
  if (!std::isfinite(s.timeout) || !(s.timeout > 0.0)) {
    return "timeout must be finite and > 0 (got " + fmt(s.timeout) + ")";
  }
  if (!(s.octomap_resolution >= kMinOctomapResolution &&
        s.octomap_resolution <= kMaxOctomapResolution)) {
    return "obstacles.octomap_resolution must be in [" + fmt(kMinOctomapResolution) + ", " +
           fmt(kMaxOctomapResolution) + "] m (got " + fmt(s.octomap_resolution) + ")";
  }
  if (s.agents.empty()) return "agents: at least one agent is required";
  if (s.agents.size() > static_cast<size_t>(kMaxAgents)) {
    return "agents: at most " + std::to_string(kMaxAgents) + " agents (got " +
           std::to_string(s.agents.size()) + ")";
  }
  const size_t num_obstacles = s.dynamic_obstacles.size() + s.static_obstacles.size();
  if (num_obstacles > static_cast<size_t>(kMaxObstacles)) {
    return "obstacles: at most " + std::to_string(kMaxObstacles) +
           " obstacles, dynamic and static together (got " + std::to_string(num_obstacles) + ")";
  }

  std::map<int, size_t> agent_ids;
  for (size_t i = 0; i < s.agents.size(); ++i) {
    const AgentSpec& a = s.agents[i];
    if (a.id < 0) return agentLabel(i) + ": id must be >= 0";
    if (auto [it, fresh] = agent_ids.emplace(a.id, i); !fresh) {
      return agentLabel(i) + ": duplicate id (also " + agentLabel(it->second) + ")";
    }
    if (!a.start.allFinite()) return agentLabel(i) + ": start is not finite";
    if (!a.goal.allFinite()) return agentLabel(i) + ": goal is not finite";
    if (!finitePositive(a.half_extent)) {
      return agentLabel(i) + ": half_extent must be finite and > 0 on every axis (got " +
             fmt(a.half_extent) + ")";
    }
    if (!finitePositive(a.v_max)) {
      return agentLabel(i) + ": v_max must be finite and > 0 on every axis (got " + fmt(a.v_max) +
             ")";
    }
    if (!finitePositive(a.a_max)) {
      return agentLabel(i) + ": a_max must be finite and > 0 on every axis (got " + fmt(a.a_max) +
             ")";
    }
  }

  std::map<int, std::string> obstacle_ids;
  const auto checkObstacles = [&](const std::vector<ObstacleSpec>& list, bool dynamic,
                                  const auto& label) -> std::string {
    for (size_t i = 0; i < list.size(); ++i) {
      const ObstacleSpec& ob = list[i];
      if (ob.id < 0) return label(i) + ": id must be >= 0";
      if (auto [it, fresh] = obstacle_ids.emplace(ob.id, label(i)); !fresh) {
        return label(i) + ": duplicate id (also " + it->second + ")";
      }
      if (std::string e = ob.model.validate(); !e.empty()) return label(i) + ": " + e;
      const bool is_static = std::holds_alternative<obstacles::Static>(ob.model.motion);
      if (dynamic && is_static) {
        return label(i) +
               ": a dynamic obstacle must move (trefoil or updown); put fixed boxes "
               "in obstacles.static";
      }
      if (!dynamic && !is_static) return label(i) + ": a static obstacle must not move";
    }
    return {};
  };
  if (std::string e = checkObstacles(s.dynamic_obstacles, true, dynLabel); !e.empty()) return e;
  if (std::string e = checkObstacles(s.static_obstacles, false, statLabel); !e.empty()) return e;

  for (size_t i = 0; i < s.agents.size(); ++i) {
    const AgentSpec& a = s.agents[i];
    for (size_t j = 0; j < i; ++j) {
      const AgentSpec& b = s.agents[j];
      if (overlaps(a.start, a.half_extent, b.start, b.half_extent)) {
        return agentLabel(i) + ": start " + fmt(a.start) + " overlaps the start of " +
               agentLabel(j) + " " + fmt(b.start);
      }
      if (overlaps(a.goal, a.half_extent, b.goal, b.half_extent)) {
        return agentLabel(i) + ": goal " + fmt(a.goal) + " overlaps the goal of " + agentLabel(j) +
               " " + fmt(b.goal);
      }
    }
    for (size_t k = 0; k < s.dynamic_obstacles.size(); ++k) {
      const obstacles::Model& m = s.dynamic_obstacles[k].model;
      if (overlaps(a.start, a.half_extent, m.position(0.0), m.half_extent)) {
        return agentLabel(i) + ": start " + fmt(a.start) + " overlaps " + dynLabel(k) + " at t = 0";
      }
    }
    for (size_t k = 0; k < s.static_obstacles.size(); ++k) {
      const obstacles::Model& m = s.static_obstacles[k].model;
      if (overlaps(a.start, a.half_extent, m.position(0.0), m.half_extent)) {
        return agentLabel(i) + ": start " + fmt(a.start) + " overlaps " + statLabel(k);
      }
      if (overlaps(a.goal, a.half_extent, m.position(0.0), m.half_extent)) {
        return agentLabel(i) + ": goal " + fmt(a.goal) + " overlaps " + statLabel(k);
      }
    }
  }
  return {};
}

// ---------------------------------------------------------------------------------------------
// Reading YAML. Every reader returns false after recording the first error in Reader::error.

int lineOf(const YAML::Node& n) {
  if (!n.IsDefined()) return 0;
  const YAML::Mark m = n.Mark();
  return m.line >= 0 ? m.line + 1 : 0;
}

std::string at(int line) { return line > 0 ? " (line " + std::to_string(line) + ")" : ""; }

std::string describe(const YAML::Node& n) {
  if (!n.IsDefined() || n.IsNull()) return "nothing";
  if (n.IsSequence()) return "a list";
  if (n.IsMap()) return "a map";
  if (n.Tag() == "!") return "the string \"" + n.Scalar() + "\"";
  return "'" + n.Scalar() + "'";
}

struct Reader {
  std::string error;
  bool fail(const std::string& field, int line, const std::string& what) {
    if (error.empty()) error = field + at(line) + ": " + what;
    return false;
  }
};

// A value with the line of its key (a null value's own mark points past it).
struct Value {
  YAML::Node node;
  int line = 0;
  std::string path;
};

// A YAML map whose keys have been checked: scalars, unique and (after allow()) known.
class Map {
 public:
  bool open(Reader& r, const Value& v) {
    path_ = v.path;
    line_ = v.line;
    if (!v.node.IsMap()) return r.fail(name(), v.line, "expected a map, got " + describe(v.node));
    for (auto it = v.node.begin(); it != v.node.end(); ++it) {
      const YAML::Node& key = it->first;
      if (!key.IsScalar()) return r.fail(name(), lineOf(key), "keys must be plain names");
      const std::string k = key.Scalar();
      for (const auto& f : fields_) {
        if (f.first == k) {
          return r.fail(child(k), lineOf(key),
                        "duplicate key (first at line " + std::to_string(f.second.line) + ")");
        }
      }
      fields_.emplace_back(k, Value{it->second, lineOf(key), child(k)});
    }
    return true;
  }

  bool allow(Reader& r, std::initializer_list<const char*> keys) const {
    for (const auto& f : fields_) {
      if (std::find_if(keys.begin(), keys.end(), [&](const char* k) { return f.first == k; }) ==
          keys.end()) {
        std::string list;
        for (const char* k : keys) list += std::string(list.empty() ? "" : ", ") + k;
        return r.fail(f.second.path, f.second.line, "unknown key; expected one of: " + list);
      }
    }
    return true;
  }

  const Value* get(const char* key) const {
    for (const auto& f : fields_) {
      if (f.first == key) return &f.second;
    }
    return nullptr;
  }

  bool require(Reader& r, const char* key, const Value** out) const {
    *out = get(key);
    if (*out == nullptr) return r.fail(child(key), line_, "missing (required)");
    return true;
  }

  std::string name() const { return path_.empty() ? "scenario" : path_; }
  std::string child(const std::string& key) const {
    return path_.empty() ? key : path_ + "." + key;
  }
  int line() const { return line_; }

 private:
  std::string path_;
  int line_ = 0;
  std::vector<std::pair<std::string, Value>> fields_;
};

// A plain scalar (not quoted, not tagged as a string), trimmed of a leading '+'.
bool plainScalar(Reader& r, const Value& v, const char* expected, std::string* out) {
  const YAML::Node& n = v.node;
  const std::string& tag = n.IsDefined() ? n.Tag() : std::string();
  const bool numeric_tag =
      tag == "?" || tag == "tag:yaml.org,2002:float" || tag == "tag:yaml.org,2002:int";
  if (!n.IsScalar() || !numeric_tag) {
    return r.fail(v.path, v.line, std::string("expected ") + expected + ", got " + describe(n));
  }
  *out = n.Scalar();
  if (!out->empty() && out->front() == '+') out->erase(0, 1);
  return true;
}

bool readNumber(Reader& r, const Value& v, double* out) {
  std::string s;
  if (!plainScalar(r, v, "a number", &s)) return false;
  std::string lower = s;
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (lower == ".inf" || lower == "-.inf" || lower == ".nan") {
    return r.fail(v.path, v.line, "must be a finite number, got '" + v.node.Scalar() + "'");
  }
  double x = 0.0;
  const auto res = std::from_chars(s.data(), s.data() + s.size(), x);
  if (s.empty() || res.ptr != s.data() + s.size() ||
      (res.ec != std::errc() && res.ec != std::errc::result_out_of_range)) {
    return r.fail(v.path, v.line, "expected a number, got " + describe(v.node));
  }
  if (res.ec == std::errc::result_out_of_range || !std::isfinite(x)) {
    return r.fail(v.path, v.line, "must be a finite number, got '" + v.node.Scalar() + "'");
  }
  *out = x;
  return true;
}

bool readInteger(Reader& r, const Value& v, long long lo, long long hi, long long* out) {
  std::string s;
  if (!plainScalar(r, v, "an integer", &s)) return false;
  long long x = 0;
  const auto res = std::from_chars(s.data(), s.data() + s.size(), x);
  if (s.empty() || res.ptr != s.data() + s.size() ||
      (res.ec != std::errc() && res.ec != std::errc::result_out_of_range)) {
    return r.fail(v.path, v.line, "expected an integer, got " + describe(v.node));
  }
  if (res.ec == std::errc::result_out_of_range || x < lo || x > hi) {
    return r.fail(v.path, v.line,
                  "must be between " + std::to_string(lo) + " and " + std::to_string(hi) +
                      ", got " + v.node.Scalar());
  }
  *out = x;
  return true;
}

bool readInt(Reader& r, const Value& v, long long lo, long long hi, int* out) {
  long long x = 0;
  if (!readInteger(r, v, lo, hi, &x)) return false;
  *out = static_cast<int>(x);
  return true;
}

bool readVec3(Reader& r, const Value& v, Vec3* out) {
  const YAML::Node& n = v.node;
  if (!n.IsSequence() || n.size() != 3) {
    const std::string got = n.IsSequence() ? std::to_string(n.size()) + " elements" : describe(n);
    return r.fail(v.path, v.line, "expected a list of exactly 3 numbers [x, y, z], got " + got);
  }
  Vec3 x;
  for (int k = 0; k < 3; ++k) {
    const Value e{n[k], lineOf(n[k]) > 0 ? lineOf(n[k]) : v.line,
                  v.path + "[" + std::to_string(k) + "]"};
    if (!readNumber(r, e, &x[k])) return false;
  }
  *out = x;
  return true;
}

bool readString(Reader& r, const Value& v, std::string* out) {
  if (!v.node.IsScalar())
    return r.fail(v.path, v.line, "expected a string, got " + describe(v.node));
  *out = v.node.Scalar();
  return true;
}

// Optional fields: untouched when absent.
bool optNumber(Reader& r, const Map& m, const char* key, double* out) {
  const Value* v = m.get(key);
  return v == nullptr || readNumber(r, *v, out);
}
bool optVec3(Reader& r, const Map& m, const char* key, Vec3* out) {
  const Value* v = m.get(key);
  return v == nullptr || readVec3(r, *v, out);
}
bool optInt(Reader& r, const Map& m, const char* key, long long lo, long long hi, int* out) {
  const Value* v = m.get(key);
  return v == nullptr || readInt(r, *v, lo, hi, out);
}
bool reqVec3(Reader& r, const Map& m, const char* key, Vec3* out) {
  const Value* v = nullptr;
  return m.require(r, key, &v) && readVec3(r, *v, out);
}
bool reqNumber(Reader& r, const Map& m, const char* key, double* out) {
  const Value* v = nullptr;
  return m.require(r, key, &v) && readNumber(r, *v, out);
}

constexpr long long kMaxId = std::numeric_limits<int>::max();

// A list; an explicit `[]` is an empty list.
bool openList(Reader& r, const Value& v, size_t max_size, const char* what) {
  if (!v.node.IsSequence())
    return r.fail(v.path, v.line, "expected a list, got " + describe(v.node));
  if (v.node.size() > max_size) {
    return r.fail(v.path, v.line,
                  "at most " + std::to_string(max_size) + " " + what + " (got " +
                      std::to_string(v.node.size()) + ")");
  }
  return true;
}

Value element(const Value& list, size_t i) {
  const YAML::Node n = list.node[i];
  return Value{n, lineOf(n) > 0 ? lineOf(n) : list.line, list.path + "[" + std::to_string(i) + "]"};
}

bool readAgentLimits(Reader& r, const Map& m, AgentSpec* a) {
  return optVec3(r, m, "half_extent", &a->half_extent) && optVec3(r, m, "v_max", &a->v_max) &&
         optVec3(r, m, "a_max", &a->a_max);
}

bool readAgent(Reader& r, const Value& v, const AgentSpec& defaults, int index, AgentSpec* a) {
  Map m;
  if (!m.open(r, v) || !m.allow(r, {"id", "start", "goal", "half_extent", "v_max", "a_max"})) {
    return false;
  }
  *a = defaults;
  a->id = index;
  return optInt(r, m, "id", 0, kMaxId, &a->id) && reqVec3(r, m, "start", &a->start) &&
         reqVec3(r, m, "goal", &a->goal) && readAgentLimits(r, m, a);
}

bool readDynamic(Reader& r, const Value& v, int index, ObstacleSpec* ob) {
  Map m;
  if (!m.open(r, v)) return false;
  const Value* type = nullptr;
  std::string t;
  if (!m.require(r, "type", &type) || !readString(r, *type, &t)) return false;
  ob->id = index;
  ob->model = obstacles::Model{};
  if (t == "trefoil") {
    if (!m.allow(r, {"id", "type", "scale", "slower", "phi", "offset", "half_extent"}))
      return false;
    obstacles::Trefoil tr;
    if (!optNumber(r, m, "scale", &tr.scale) || !optNumber(r, m, "slower", &tr.slower) ||
        !optNumber(r, m, "phi", &tr.phi) || !reqVec3(r, m, "offset", &tr.offset)) {
      return false;
    }
    ob->model.motion = tr;
  } else if (t == "updown") {
    if (!m.allow(r, {"id", "type", "center", "amplitude", "period", "phase", "half_extent"})) {
      return false;
    }
    obstacles::UpDown ud;
    if (!reqVec3(r, m, "center", &ud.center) || !optNumber(r, m, "amplitude", &ud.amplitude) ||
        !optNumber(r, m, "period", &ud.period) || !optNumber(r, m, "phase", &ud.phase)) {
      return false;
    }
    ob->model.motion = ud;
  } else {
    return r.fail(type->path, type->line, "must be trefoil or updown, got '" + t + "'");
  }
  return optInt(r, m, "id", 0, kMaxId, &ob->id) &&
         optVec3(r, m, "half_extent", &ob->model.half_extent);
}

bool readStatic(Reader& r, const Value& v, int index, ObstacleSpec* ob) {
  Map m;
  if (!m.open(r, v) || !m.allow(r, {"id", "center", "half_extent"})) return false;
  ob->id = kFirstStaticId + index;
  ob->model = obstacles::Model{};
  obstacles::Static st;
  if (!optInt(r, m, "id", 0, kMaxId, &ob->id) || !reqVec3(r, m, "center", &st.center) ||
      !optVec3(r, m, "half_extent", &ob->model.half_extent)) {
    return false;
  }
  ob->model.motion = st;
  return true;
}

std::string describeLine(const char* what, int line) {
  return line > 0 ? std::string("from ") + what + " at line " + std::to_string(line)
                  : std::string("from ") + what;
}

std::string lineText(int line) { return line > 0 ? "line " + std::to_string(line) : std::string(); }

// base_dir: the scenario file's folder (null for text), for `octomap`; *has_name: whether the
// text sets `name`.
std::string parseImpl(const std::string& text, const std::filesystem::path* base_dir, Scenario* out,
                      bool* has_name) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    return "YAML syntax error" +
           (e.mark.line >= 0 ? " at line " + std::to_string(e.mark.line + 1) + ", column " +
                                   std::to_string(e.mark.column + 1)
                             : std::string()) +
           ": " + e.msg;
  }
  if (!root.IsDefined() || root.IsNull()) return "scenario is empty (expected a map of settings)";

  Reader r;
  Scenario s;
  Origins origins;
  Map top;
  if (!top.open(r, Value{root, lineOf(root), ""}) ||
      !top.allow(r, {"name", "seed", "goal_radius", "timeout", "defaults", "formation", "agents",
                     "obstacles"})) {
    return r.error;
  }
  if (const Value* v = top.get("name"); v != nullptr && !readString(r, *v, &s.name)) return r.error;
  *has_name = top.get("name") != nullptr;
  if (const Value* v = top.get("seed")) {
    long long seed = 0;
    if (!readInteger(r, *v, 0, std::numeric_limits<unsigned>::max(), &seed)) return r.error;
    s.seed = static_cast<unsigned>(seed);
  }
  if (!optNumber(r, top, "goal_radius", &s.goal_radius) ||
      !optNumber(r, top, "timeout", &s.timeout)) {
    return r.error;
  }

  AgentSpec defaults;
  if (const Value* v = top.get("defaults")) {
    Map m;
    if (!m.open(r, *v) || !m.allow(r, {"half_extent", "v_max", "a_max"}) ||
        !readAgentLimits(r, m, &defaults)) {
      return r.error;
    }
  }

  // Agents: a formation or an explicit list.
  const Value* formation = top.get("formation");
  const Value* agents = top.get("agents");
  if (formation != nullptr && agents != nullptr) {
    return "formation (line " + std::to_string(formation->line) + ") and agents (line " +
           std::to_string(agents->line) +
           "): give exactly one of them (a generated formation or an explicit list), not both";
  }
  if (formation == nullptr && agents == nullptr) {
    return "formation / agents: give exactly one of them (a generated formation, or an explicit "
           "list of agents); neither is present";
  }
  if (formation != nullptr) {
    Map m;
    if (!m.open(r, *formation) || !m.allow(r, {"type", "agents", "radius", "z"})) return r.error;
    const Value* type = nullptr;
    const Value* count = nullptr;
    std::string t;
    int n = 0;
    double radius = 0.0, z = 1.0;
    if (!m.require(r, "type", &type) || !readString(r, *type, &t) ||
        !m.require(r, "agents", &count) || !readInt(r, *count, 1, kMaxAgents, &n) ||
        !reqNumber(r, m, "radius", &radius) || !optNumber(r, m, "z", &z)) {
      return r.error;
    }
    if (std::string e = makeFormation(t, n, radius, z, defaults, &s.agents); !e.empty()) {
      return e + at(formation->line);
    }
    origins.agents.assign(s.agents.size(), describeLine("formation", formation->line));
  } else {
    if (!openList(r, *agents, kMaxAgents, "agents")) return r.error;
    s.agents.resize(agents->node.size());
    for (size_t i = 0; i < s.agents.size(); ++i) {
      const Value e = element(*agents, i);
      if (!readAgent(r, e, defaults, static_cast<int>(i), &s.agents[i])) return r.error;
      origins.agents.push_back(lineText(e.line));
    }
  }

  // Obstacles.
  if (const Value* obs = top.get("obstacles")) {
    Map m;
    if (!m.open(r, *obs) ||
        !m.allow(r, {"random", "dynamic", "static", "octomap", "octomap_resolution"})) {
      return r.error;
    }
    if (const Value* v = m.get("dynamic")) {
      if (!openList(r, *v, kMaxObstacles, "obstacles")) return r.error;
      s.dynamic_obstacles.resize(v->node.size());
      for (size_t i = 0; i < s.dynamic_obstacles.size(); ++i) {
        const Value e = element(*v, i);
        if (!readDynamic(r, e, static_cast<int>(i), &s.dynamic_obstacles[i])) return r.error;
        origins.dynamic_obstacles.push_back(lineText(e.line));
      }
    }
    if (const Value* v = m.get("static")) {
      if (!openList(r, *v, kMaxObstacles, "obstacles")) return r.error;
      s.static_obstacles.resize(v->node.size());
      for (size_t i = 0; i < s.static_obstacles.size(); ++i) {
        const Value e = element(*v, i);
        if (!readStatic(r, e, static_cast<int>(i), &s.static_obstacles[i])) return r.error;
        origins.static_obstacles.push_back(lineText(e.line));
      }
    }
    if (const Value* v = m.get("octomap")) {
      if (!readString(r, *v, &s.octomap_file)) return r.error;
      if (s.octomap_file.empty()) {
        r.fail(v->path, v->line, "must not be empty");
        return r.error;
      }
      if (base_dir != nullptr) {
        std::filesystem::path p(s.octomap_file);
        if (p.is_relative()) p = *base_dir / p;
        std::error_code ec;
        const std::filesystem::path abs = std::filesystem::absolute(p, ec);
        if (!ec) p = abs.lexically_normal();
        if (!std::filesystem::is_regular_file(p, ec)) {
          return v->path + at(v->line) + ": file not found: '" + p.string() + "'";
        }
        s.octomap_file = p.string();
      }
    }
    if (!optNumber(r, m, "octomap_resolution", &s.octomap_resolution)) return r.error;
    if (const Value* v = m.get("random")) {
      Map rm;
      int dyn = 0, pillars = 0;
      double radius = 0.0;
      if (!rm.open(r, *v) || !rm.allow(r, {"dynamic", "pillars", "radius"}) ||
          !optInt(r, rm, "dynamic", 0, kMaxObstacles, &dyn) ||
          !optInt(r, rm, "pillars", 0, kMaxObstacles, &pillars) ||
          !reqNumber(r, rm, "radius", &radius)) {
        return r.error;
      }
      if (!(radius > 0.0)) {
        r.fail(rm.child("radius"), rm.get("radius")->line, "must be > 0");
        return r.error;
      }
      const size_t total = s.dynamic_obstacles.size() + s.static_obstacles.size() +
                           static_cast<size_t>(dyn) + static_cast<size_t>(pillars);
      if (total > static_cast<size_t>(kMaxObstacles)) {
        return v->path + at(v->line) + ": at most " + std::to_string(kMaxObstacles) +
               " obstacles in all (got " + std::to_string(total) + ")";
      }
      const size_t nd = s.dynamic_obstacles.size(), ns = s.static_obstacles.size();
      addRandomObstacles(dyn, pillars, radius, s.seed, &s);
      const size_t added_d = s.dynamic_obstacles.size() - nd;
      const size_t added_s = s.static_obstacles.size() - ns;
      if (added_d < static_cast<size_t>(dyn) || added_s < static_cast<size_t>(pillars)) {
        const bool d = added_d < static_cast<size_t>(dyn);
        return rm.child(d ? "dynamic" : "pillars") + at(v->line) + ": placed only " +
               std::to_string(d ? added_d : added_s) + " of " + std::to_string(d ? dyn : pillars) +
               (d ? " dynamic obstacles" : " pillars") +
               " clear of every start and goal; lower the count or change radius or seed";
      }
      origins.dynamic_obstacles.resize(s.dynamic_obstacles.size(),
                                       describeLine("obstacles.random", v->line));
      origins.static_obstacles.resize(s.static_obstacles.size(),
                                      describeLine("obstacles.random", v->line));
    }
  }

  if (std::string e = validateImpl(s, &origins); !e.empty()) return e;
  *out = std::move(s);
  return {};
}

// A double-quoted YAML string.
std::string quoted(const std::string& s) {
  std::string q = "\"";
  for (const char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    if (c == '"' || c == '\\') {
      q += '\\';
      q += ch;
    } else if (c < 0x20 || c == 0x7f) {
      static const char* kHex = "0123456789abcdef";
      q += "\\x";
      q += kHex[c >> 4];
      q += kHex[c & 15];
    } else {
      q += ch;
    }
  }
  return q + "\"";
}

}  // namespace

std::string makeFormation(const std::string& formation, int n, double radius, double z,
                          const AgentSpec& defaults, std::vector<AgentSpec>* out) {
  if (formation != "circle" && formation != "square" && formation != "sphere") {
    return "formation.type must be circle, square or sphere (got '" + formation + "')";
  }
  if (n < 1 || n > kMaxAgents) {
    return "formation.agents must be between 1 and " + std::to_string(kMaxAgents) + " (got " +
           std::to_string(n) + ")";
  }
  if (!std::isfinite(radius) || !(radius > 0.0)) {
    return "formation.radius must be finite and > 0 (got " + fmt(radius) + ")";
  }
  if (!std::isfinite(z)) return "formation.z must be finite";
  if (formation == "square" && n != 8) {
    return "formation.agents must be 8 for a square formation (got " + std::to_string(n) + ")";
  }
  std::vector<AgentSpec> agents(static_cast<size_t>(n), defaults);
  for (int k = 0; k < n; ++k) {
    AgentSpec& a = agents[static_cast<size_t>(k)];
    a.id = k;
    if (formation == "circle") {
      const double theta = 2.0 * kPi * k / n;
      const Vec3 d(radius * std::cos(theta), radius * std::sin(theta), 0.0);
      a.start = Vec3(0.0, 0.0, z) + d;
      a.goal = Vec3(0.0, 0.0, z) - d;
    } else if (formation == "square") {
      // Counter-clockwise from +x: (4, 0), (4, 4), (0, 4), (-4, 4), (-4, 0), (-4, -4), (0, -4), (4,
      // -4).
      static const double kSquare[8][2] = {{4, 0},  {4, 4},   {0, 4},  {-4, 4},
                                           {-4, 0}, {-4, -4}, {0, -4}, {4, -4}};
      const double f = radius / 4.0;
      a.start = Vec3(f * kSquare[k][0], f * kSquare[k][1], z);
      a.goal = Vec3(-a.start.x(), -a.start.y(), z);
    } else {
      const double golden_angle = kPi * (3.0 - std::sqrt(5.0));
      const double h = 1.0 - (2.0 * k + 1.0) / n;
      const double rho = std::sqrt(std::max(0.0, 1.0 - h * h));
      const double phi = golden_angle * k;
      const Vec3 d = radius * Vec3(rho * std::cos(phi), rho * std::sin(phi), h);
      const Vec3 c(0.0, 0.0, z + radius);
      a.start = c + d;
      a.goal = c - d;
    }
  }
  *out = std::move(agents);
  return {};
}

void addRandomObstacles(int dynamic, int pillars, double radius, unsigned seed, Scenario* s) {
  if (s == nullptr || dynamic < 0 || pillars < 0 || !std::isfinite(radius) || !(radius > 0.0)) {
    return;
  }
  dynamic = std::min(dynamic, kMaxObstacles);
  pillars = std::min(pillars, kMaxObstacles);
  std::mt19937_64 rng(seed);
  const double disc = kRandomDiscFactor * radius;
  const std::vector<Box> keep_clear = startAndGoalBoxes(*s);
  double zm = 1.0;
  if (!keep_clear.empty()) {
    zm = 0.0;
    for (const Box& b : keep_clear) zm += b.center.z();
    zm /= static_cast<double>(keep_clear.size());
  }
  std::set<int> used;
  for (const auto& o : s->dynamic_obstacles) used.insert(o.id);
  for (const auto& o : s->static_obstacles) used.insert(o.id);

  for (int i = 0; i < dynamic; ++i) {
    bool placed = false;
    for (int draw = 0; draw < kMaxDraws && !placed; ++draw) {
      obstacles::Trefoil tr;
      tr.scale = uniform(rng, 0.5, 1.2);
      const double slower = uniform(rng, 1.5, 3.0);
      tr.slower = uniform01(rng) < 0.5 ? -slower : slower;
      tr.phi = uniform(rng, 0.0, 2.0 * kPi);
      uniformDisc(rng, disc, &tr.offset.x(), &tr.offset.y());
      tr.offset.z() = uniform(rng, zm - 0.5, zm + 0.5);
      const obstacles::Model m{tr, Vec3::Constant(kTrefoilHalfExtent)};
      if (trefoilClear(m, keep_clear, kTrefoilClearance)) {
        const int id = firstUnusedId(used, 0);
        used.insert(id);
        s->dynamic_obstacles.push_back(ObstacleSpec{id, m});
        placed = true;
      }
    }
    if (!placed) break;
  }

  const Vec3 pillar_half(kPillarHalfXY, kPillarHalfXY, kPillarHalfZ);
  const Vec3 margin = Vec3::Constant(kPillarClearance);
  for (int i = 0; i < pillars; ++i) {
    bool placed = false;
    for (int draw = 0; draw < kMaxDraws && !placed; ++draw) {
      Vec3 c(0.0, 0.0, kPillarHalfZ);
      uniformDisc(rng, disc, &c.x(), &c.y());
      const bool clear = std::none_of(keep_clear.begin(), keep_clear.end(), [&](const Box& b) {
        return overlaps(c, pillar_half, b.center, b.half_extent + margin);
      });
      if (clear) {
        const int id = firstUnusedId(used, kFirstStaticId);
        used.insert(id);
        s->static_obstacles.push_back(
            ObstacleSpec{id, obstacles::Model{obstacles::Static{c}, pillar_half}});
        placed = true;
      }
    }
    if (!placed) break;
  }
}

std::string parseScenario(const std::string& yaml_text, Scenario* out) {
  if (out == nullptr) return "parseScenario: no output";
  try {
    bool has_name = false;
    return parseImpl(yaml_text, nullptr, out, &has_name);
  } catch (const std::exception& e) {
    return std::string("scenario: ") + e.what();
  } catch (...) {
    return "scenario: unexpected error";
  }
}

std::string loadScenario(const std::string& path, Scenario* out) {
  if (out == nullptr) return "loadScenario: no output";
  try {
    std::ifstream in(path, std::ios::binary);
    if (!in) return "cannot open the scenario file";
    std::ostringstream text;
    text << in.rdbuf();
    if (in.bad()) return "cannot read the scenario file";
    const std::filesystem::path file(path);
    const std::filesystem::path dir = file.parent_path().empty() ? "." : file.parent_path();
    Scenario s;
    bool has_name = false;
    if (std::string e = parseImpl(text.str(), &dir, &s, &has_name); !e.empty()) return e;
    if (!has_name) s.name = file.stem().string();
    *out = std::move(s);
    return {};
  } catch (const std::exception& e) {
    return std::string("scenario file: ") + e.what();
  } catch (...) {
    return "scenario file: unexpected error";
  }
}

std::string toYaml(const Scenario& s) {
  std::ostringstream os;
  os << "name: " << quoted(s.name) << "\n";
  os << "seed: " << s.seed << "\n";
  os << "goal_radius: " << fmt(s.goal_radius) << "\n";
  os << "timeout: " << fmt(s.timeout) << "\n";
  os << "agents:\n";
  for (const AgentSpec& a : s.agents) {
    os << "  - {id: " << a.id << ", start: " << fmt(a.start) << ", goal: " << fmt(a.goal)
       << ", half_extent: " << fmt(a.half_extent) << ", v_max: " << fmt(a.v_max)
       << ", a_max: " << fmt(a.a_max) << "}\n";
  }
  os << "obstacles:\n";
  os << "  dynamic:" << (s.dynamic_obstacles.empty() ? " []" : "") << "\n";
  for (const ObstacleSpec& o : s.dynamic_obstacles) {
    os << "    - {id: " << o.id << ", ";
    if (const auto* tr = std::get_if<obstacles::Trefoil>(&o.model.motion)) {
      os << "type: trefoil, scale: " << fmt(tr->scale) << ", slower: " << fmt(tr->slower)
         << ", phi: " << fmt(tr->phi) << ", offset: " << fmt(tr->offset);
    } else if (const auto* ud = std::get_if<obstacles::UpDown>(&o.model.motion)) {
      os << "type: updown, center: " << fmt(ud->center) << ", amplitude: " << fmt(ud->amplitude)
         << ", period: " << fmt(ud->period) << ", phase: " << fmt(ud->phase);
    } else {
      os << "type: static, center: " << fmt(o.model.position(0.0));  // not valid here
    }
    os << ", half_extent: " << fmt(o.model.half_extent) << "}\n";
  }
  os << "  static:" << (s.static_obstacles.empty() ? " []" : "") << "\n";
  for (const ObstacleSpec& o : s.static_obstacles) {
    os << "    - {id: " << o.id << ", center: " << fmt(o.model.position(0.0))
       << ", half_extent: " << fmt(o.model.half_extent) << "}\n";
  }
  if (!s.octomap_file.empty()) os << "  octomap: " << quoted(s.octomap_file) << "\n";
  os << "  octomap_resolution: " << fmt(s.octomap_resolution) << "\n";
  return os.str();
}

std::string validateScenario(const Scenario& s) { return validateImpl(s, nullptr); }

}  // namespace mader::scenario
