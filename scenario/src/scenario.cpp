// Scenario files: the schema (one table of fields per struct: key, type, range, default, doc),
// and reading, validating and writing through it. The format is in docs/scenarios.md, whose
// key table is schemaMarkdown().
#include "mader_scenario/scenario.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <system_error>
#include <type_traits>
#include <utility>
#include <variant>

#include "schema.hpp"

namespace mader::scenario {
namespace {

using namespace schema;
using sim::Model;
using sim::Static;
using sim::Trefoil;
using sim::UpDown;

// ---------------------------------------------------------------------------------------------
// The schema

// Sections that are read into something other than a Scenario.
struct FormationSpec {
  std::string type;
  int agents = 0;
  double radius = 0.0;
  double z = 1.0;
};
struct RandomSpec {
  int dynamic = 0;
  int pillars = 0;
  double radius = 0.0;
};
struct MotionType {
  std::string type;
};
struct GroupKind {
  std::string kind;
};

const Table<Scenario>& topTable() {
  static const Table<Scenario> t = {
      field("name", &Scenario::name, "", "a label for the reports").byDefault("the file's stem"),
      field("seed", &Scenario::seed, "", "drives `obstacles.random` and `obstacles.random_groups`"),
      field("goal_radius", &Scenario::goal_radius, "m",
            "an agent is at its goal within this distance, and at rest")
          .in(Range::positive()),
      field("timeout", &Scenario::timeout, "s", "simulation time before the monitor gives up")
          .in(Range::positive()),
  };
  return t;
}

// The keys of `obstacles` that are not lists or sections.
const Table<Scenario>& mapTable() {
  static const Table<Scenario> t = {
      field("octomap", &Scenario::octomap_file, "",
            "a `.bt` file with more static obstacles, relative to the scenario file's folder "
            "(stored as an absolute path); the file must exist")
          .nonEmpty(),
      field("octomap_resolution", &Scenario::octomap_resolution, "m",
            "voxel size of the map the obstacle process publishes")
          .in(Range::closed(kMinOctomapResolution, kMaxOctomapResolution)),
  };
  return t;
}

const Table<AgentSpec>& limitsTable() {
  static const Table<AgentSpec> t = {
      field("half_extent", &AgentSpec::half_extent, "m", "box half-size per axis")
          .in(Range::positive()),
      field("v_max", &AgentSpec::v_max, "m/s", "speed limit per axis").in(Range::positive()),
      field("a_max", &AgentSpec::a_max, "m/s^2", "acceleration limit per axis")
          .in(Range::positive()),
  };
  return t;
}

const Table<AgentSpec>& agentTable() {
  static const Table<AgentSpec> t = {
      field("id", &AgentSpec::id, "", "unique among the agents")
          .in(Range::atLeast(0))
          .byDefault("its index"),
      field("start", &AgentSpec::start, "m", "where it starts, at rest").required(),
      field("goal", &AgentSpec::goal, "m", "where it must arrive and stop").required(),
  };
  return t;
}

const Table<FormationSpec>& formationTable() {
  static const Table<FormationSpec> t = {
      field("type", &FormationSpec::type, "", "see Formations below")
          .oneOf({"circle", "square", "sphere"})
          .required(),
      field("agents", &FormationSpec::agents, "", "ids 0..n-1; `square` needs 8")
          .in(Range::closed(1, kMaxAgents))
          .required(),
      field("radius", &FormationSpec::radius, "m", "of the circle, square or sphere")
          .in(Range::positive())
          .required(),
      field("z", &FormationSpec::z, "m", "height of the circle and square; the sphere's bottom"),
  };
  return t;
}

const Table<RandomSpec>& randomTable() {
  static const Table<RandomSpec> t = {
      field("dynamic", &RandomSpec::dynamic, "", "random trefoils")
          .in(Range::closed(0, kMaxObstacles)),
      field("pillars", &RandomSpec::pillars, "", "random static pillars")
          .in(Range::closed(0, kMaxObstacles)),
      field("radius", &RandomSpec::radius, "m", "centres in the disc of 0.8 radius")
          .in(Range::positive())
          .required(),
  };
  return t;
}

const Table<GroupKind>& groupKindTable() {
  static const Table<GroupKind> t = {
      field("kind", &GroupKind::kind, "",
            "`trefoil` (dynamic), `pillar` (static) or `updown` (dynamic); see Random groups")
          .oneOf({"trefoil", "pillar", "updown"})
          .required(),
  };
  return t;
}

// Every key of a group but `kind` and `region`; the kind's own keys are listed in
// groupKeys().
const Table<RandomGroup>& groupTable() {
  static const Table<RandomGroup> t = {
      field("count", &RandomGroup::count, "", "obstacles of this group")
          .in(Range::closed(0, kMaxObstacles))
          .required(),
      field("half_extent", &RandomGroup::half_extent, "m", "box half-size per axis")
          .in(Range::positive())
          .required(),
      field("clearance", &RandomGroup::clearance, "m",
            "from every start and goal box, over the whole motion")
          .in(Range::atLeast(0.0)),
      field("scale", &RandomGroup::scale, "m", "trefoil: s").in(Range::positive()),
      field("slower", &RandomGroup::slower, "s/rad",
            "trefoil, updown: k, time per radian (updown: period 2πk)")
          .in(Range::positive()),
      field("amplitude", &RandomGroup::amplitude, "m", "updown: A").in(Range::atLeast(0.0)),
  };
  return t;
}

const Table<RandomGroup>& regionTable() {
  static const Table<RandomGroup> t = {
      field("min", &RandomGroup::region_min, "m", "lowest centre").required(),
      field("max", &RandomGroup::region_max, "m", "highest centre, >= `min` on every axis")
          .required(),
  };
  return t;
}

// The keys a group of this kind may have.
std::vector<std::string> groupKeys(RandomKind kind) {
  std::vector<std::string> keys = {"kind", "region", "count", "half_extent", "clearance"};
  if (kind == RandomKind::kTrefoil) keys.insert(keys.end(), {"scale", "slower"});
  if (kind == RandomKind::kUpDown) keys.insert(keys.end(), {"amplitude", "slower"});
  return keys;
}

const Table<ObstacleSpec>& dynamicIdTable() {
  static const Table<ObstacleSpec> t = {
      field("id", &ObstacleSpec::id, "", "unique among all obstacles")
          .in(Range::atLeast(0))
          .byDefault("its index"),
  };
  return t;
}

const Table<ObstacleSpec>& staticIdTable() {
  static const Table<ObstacleSpec> t = {
      field("id", &ObstacleSpec::id, "", "unique among all obstacles")
          .in(Range::atLeast(0))
          .byDefault("1000 + its index"),
  };
  return t;
}

const Table<MotionType>& motionTypeTable() {
  static const Table<MotionType> t = {
      field("type", &MotionType::type, "", "the motion model")
          .oneOf({"trefoil", "updown"})
          .required(),
  };
  return t;
}

const Table<Trefoil>& trefoilTable() {
  static const Table<Trefoil> t = {
      field("scale", &Trefoil::scale, "m", "s in the formulas below").in(Range::positive()),
      field("slower", &Trefoil::slower, "s/rad", "time per radian of τ; negative runs backwards")
          .in(Range::nonZero()),
      field("phi", &Trefoil::phi, "rad", "phase φ"),
      field("offset", &Trefoil::offset, "m", "centre (x0, y0, z0)").required(),
  };
  return t;
}

const Table<UpDown>& upDownTable() {
  static const Table<UpDown> t = {
      field("center", &UpDown::center, "m", "centre of the motion").required(),
      field("amplitude", &UpDown::amplitude, "m", "A").in(Range::atLeast(0.0)),
      field("period", &UpDown::period, "s", "T").in(Range::positive()),
      field("phase", &UpDown::phase, "rad", "added to 2πt/T"),
  };
  return t;
}

const Table<Static>& staticTable() {
  static const Table<Static> t = {
      field("center", &Static::center, "m", "centre of the box").required(),
  };
  return t;
}

const Table<Model>& boxTable() {
  static const Table<Model> t = {
      field("half_extent", &Model::half_extent, "m", "box half-size per axis")
          .in(Range::positive()),
  };
  return t;
}

const std::vector<std::string> kSections = {"defaults", "formation", "agents", "obstacles",
                                            "workspace"};
const std::vector<std::string> kObstacleSections = {"random", "random_groups", "dynamic",
                                                    "static"};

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

// The schema's checks of one obstacle, then its model's own.
std::string checkObstacle(const ObstacleSpec& ob) {
  if (std::string e = check(boxTable(), ob.model); !e.empty()) return e;
  std::string e = std::visit(
      [](const auto& m) {
        using M = std::decay_t<decltype(m)>;
        if constexpr (std::is_same_v<M, Trefoil>) return check(trefoilTable(), m);
        if constexpr (std::is_same_v<M, UpDown>) return check(upDownTable(), m);
        if constexpr (std::is_same_v<M, Static>) return check(staticTable(), m);
      },
      ob.model.motion);
  return e.empty() ? ob.model.validate() : e;
}

// The labels of a scenario's items in its messages: "agents[2] (id 7, line 12)".
struct Labels {
  const Scenario& s;
  const Origins* o;
  std::string agent(size_t i) const {
    return itemLabel("agents", i, s.agents[i].id, o ? &o->agents : nullptr);
  }
  std::string dynamic(size_t i) const {
    return itemLabel("obstacles.dynamic", i, s.dynamic_obstacles[i].id,
                     o ? &o->dynamic_obstacles : nullptr);
  }
  std::string fixed(size_t i) const {
    return itemLabel("obstacles.static", i, s.static_obstacles[i].id,
                     o ? &o->static_obstacles : nullptr);
  }
};

// The top-level settings and the sizes of the lists.
std::string checkTop(const Scenario& s) {
  if (std::string e = check(topTable(), s); !e.empty()) return e;
  if (std::string e = check(mapTable(), s); !e.empty()) return "obstacles." + e;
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
  return s.workspace.validate();
}

// Each agent's values, its start and goal inside the workspace, and its id unique.
std::string checkAgents(const Scenario& s, const Labels& l) {
  std::map<int, size_t> agent_ids;
  for (size_t i = 0; i < s.agents.size(); ++i) {
    const AgentSpec& a = s.agents[i];
    if (std::string e = check(agentTable(), a); !e.empty()) return l.agent(i) + ": " + e;
    if (std::string e = check(limitsTable(), a); !e.empty()) return l.agent(i) + ": " + e;
    for (const auto& [what, p] : {std::pair<const char*, Vec3>{"start", a.start}, {"goal", a.goal}}) {
      int face = -1;
      const double depth = s.workspace.depthOutside(p, a.half_extent, &face);
      if (depth > 0.0) {
        return l.agent(i) + ": " + what + " " + fmt(p) + " is outside the workspace (its box " +
               "passes the " + workspaceFaceName(face) + " face by " + fmt(depth) + " m; workspace " +
               fmt(s.workspace.min) + " to " + fmt(s.workspace.max) + ")";
      }
    }
    if (auto [it, fresh] = agent_ids.emplace(a.id, i); !fresh) {
      return l.agent(i) + ": duplicate id (also " + l.agent(it->second) + ")";
    }
  }
  return {};
}

// Each obstacle of `list` (the dynamic ones, or the static ones): its values, its id unique
// among all obstacles (*ids: the ids seen so far), and whether it moves.
std::string checkObstacleList(const std::vector<ObstacleSpec>& list, bool dynamic,
                              const std::function<std::string(size_t)>& label,
                              std::map<int, std::string>* ids) {
  const Table<ObstacleSpec>& id_table = dynamic ? dynamicIdTable() : staticIdTable();
  for (size_t i = 0; i < list.size(); ++i) {
    const ObstacleSpec& ob = list[i];
    if (std::string e = check(id_table, ob); !e.empty()) return label(i) + ": " + e;
    if (auto [it, fresh] = ids->emplace(ob.id, label(i)); !fresh) {
      return label(i) + ": duplicate id (also " + it->second + ")";
    }
    const bool is_static = std::holds_alternative<Static>(ob.model.motion);
    if (dynamic && is_static) {
      return label(i) +
             ": a dynamic obstacle must move (trefoil or updown); put fixed boxes "
             "in obstacles.static";
    }
    if (!dynamic && !is_static) return label(i) + ": a static obstacle must not move";
    if (std::string e = checkObstacle(ob); !e.empty()) return label(i) + ": " + e;
  }
  return {};
}

// Agent i's start and goal against the earlier agents' and the obstacles'.
std::string checkOverlaps(const Scenario& s, const Labels& l, size_t i) {
  const AgentSpec& a = s.agents[i];
  for (size_t j = 0; j < i; ++j) {
    const AgentSpec& b = s.agents[j];
    if (boxesOverlap(a.start, a.half_extent, b.start, b.half_extent)) {
      return l.agent(i) + ": start " + fmt(a.start) + " overlaps the start of " + l.agent(j) +
             " " + fmt(b.start);
    }
    if (boxesOverlap(a.goal, a.half_extent, b.goal, b.half_extent)) {
      return l.agent(i) + ": goal " + fmt(a.goal) + " overlaps the goal of " + l.agent(j) + " " +
             fmt(b.goal);
    }
  }
  for (size_t k = 0; k < s.dynamic_obstacles.size(); ++k) {
    const Model& m = s.dynamic_obstacles[k].model;
    if (boxesOverlap(a.start, a.half_extent, m.position(0.0), m.half_extent)) {
      return l.agent(i) + ": start " + fmt(a.start) + " overlaps " + l.dynamic(k) + " at t = 0";
    }
  }
  for (size_t k = 0; k < s.static_obstacles.size(); ++k) {
    const Model& m = s.static_obstacles[k].model;
    if (boxesOverlap(a.start, a.half_extent, m.position(0.0), m.half_extent)) {
      return l.agent(i) + ": start " + fmt(a.start) + " overlaps " + l.fixed(k);
    }
    if (boxesOverlap(a.goal, a.half_extent, m.position(0.0), m.half_extent)) {
      return l.agent(i) + ": goal " + fmt(a.goal) + " overlaps " + l.fixed(k);
    }
  }
  return {};
}

std::string validateImpl(const Scenario& s, const Origins* o) {
  const Labels l{s, o};
  if (std::string e = checkTop(s); !e.empty()) return e;
  if (std::string e = checkAgents(s, l); !e.empty()) return e;
  std::map<int, std::string> obstacle_ids;
  if (std::string e = checkObstacleList(s.dynamic_obstacles, true,
                                        [&](size_t i) { return l.dynamic(i); }, &obstacle_ids);
      !e.empty()) {
    return e;
  }
  if (std::string e = checkObstacleList(s.static_obstacles, false,
                                        [&](size_t i) { return l.fixed(i); }, &obstacle_ids);
      !e.empty()) {
    return e;
  }
  for (size_t i = 0; i < s.agents.size(); ++i) {
    if (std::string e = checkOverlaps(s, l, i); !e.empty()) return e;
  }
  return {};
}

// ---------------------------------------------------------------------------------------------
// Reading. Every reader returns false after recording the first error in Reader::error.

// workspace: {min: [x, y, z], max: [x, y, z]}; a component may be -inf (min) or inf (max),
// also as YAML's -.inf / .inf; a missing min or max keeps *w's.
bool readWorkspace(Reader& r, const Value& v, Workspace* w) {
  Map m;
  if (!m.open(r, v) || !m.allow(r, {"min", "max"})) return false;
  for (const bool is_min : {true, false}) {
    const Value* b = m.get(is_min ? "min" : "max");
    if (b == nullptr) continue;
    const YAML::Node& n = b->node;
    if (!n.IsSequence() || n.size() != 3) {
      return r.fail(b->path, b->line,
                    std::string("expected a list of exactly 3 numbers [x, y, z] (") +
                        (is_min ? "-inf" : "inf") + ": unbounded), got " + describe(n));
    }
    Vec3 x;
    for (int k = 0; k < 3; ++k) {
      const Value e{n[k], lineOf(n[k]) > 0 ? lineOf(n[k]) : b->line,
                    b->path + "[" + std::to_string(k) + "]"};
      const std::string t = n[k].IsScalar() ? n[k].Scalar() : std::string();
      if (is_min && (t == "-inf" || t == "-.inf" || t == "-.Inf" || t == "-.INF")) {
        x[k] = -std::numeric_limits<double>::infinity();
      } else if (!is_min && (t == "inf" || t == ".inf" || t == "+inf" || t == "+.inf" ||
                             t == ".Inf" || t == ".INF")) {
        x[k] = std::numeric_limits<double>::infinity();
      } else if (!readValue(r, e, FieldSpec{}, &x[k])) {
        return false;
      }
    }
    (is_min ? w->min : w->max) = x;
  }
  if (std::string e = w->validate(); !e.empty()) return r.fail(m.name(), m.line(), e);
  return true;
}

bool readAgent(Reader& r, const Value& v, const AgentSpec& defaults, int index, AgentSpec* a) {
  Map m;
  std::vector<std::string> keys = keysOf(agentTable());
  addKeys(limitsTable(), &keys);
  if (!m.open(r, v) || !m.allow(r, keys)) return false;
  *a = defaults;
  a->id = index;
  return read(r, m, agentTable(), a) && read(r, m, limitsTable(), a);
}

bool readDynamic(Reader& r, const Value& v, int index, ObstacleSpec* ob) {
  Map m;
  MotionType type;
  if (!m.open(r, v) || !read(r, m, motionTypeTable(), &type)) return false;
  const bool trefoil = type.type == "trefoil";
  std::vector<std::string> keys = keysOf(dynamicIdTable());
  addKeys(motionTypeTable(), &keys);
  if (trefoil) {
    addKeys(trefoilTable(), &keys);
  } else {
    addKeys(upDownTable(), &keys);
  }
  addKeys(boxTable(), &keys);
  if (!m.allow(r, keys)) return false;
  ob->id = index;
  ob->model = Model{};
  if (trefoil) {
    Trefoil tr;
    if (!read(r, m, trefoilTable(), &tr)) return false;
    ob->model.motion = tr;
  } else {
    UpDown ud;
    if (!read(r, m, upDownTable(), &ud)) return false;
    ob->model.motion = ud;
  }
  return read(r, m, dynamicIdTable(), ob) && read(r, m, boxTable(), &ob->model);
}

bool readStatic(Reader& r, const Value& v, int index, ObstacleSpec* ob) {
  Map m;
  std::vector<std::string> keys = keysOf(staticIdTable());
  addKeys(staticTable(), &keys);
  addKeys(boxTable(), &keys);
  if (!m.open(r, v) || !m.allow(r, keys)) return false;
  ob->id = kFirstStaticId + index;
  ob->model = Model{};
  Static st;
  if (!read(r, m, staticIdTable(), ob) || !read(r, m, staticTable(), &st) ||
      !read(r, m, boxTable(), &ob->model)) {
    return false;
  }
  ob->model.motion = st;
  return true;
}

// A list of items, each read by read_item(value, index, &item), with its line in *origins.
template <class T, class ReadItem>
bool readList(Reader& r, const Value& v, size_t max_size, const char* what, ReadItem read_item,
              std::vector<T>* out, std::vector<std::string>* origins) {
  if (!openList(r, v, max_size, what)) return false;
  out->resize(v.node.size());
  for (size_t i = 0; i < out->size(); ++i) {
    const Value e = element(v, i);
    if (!read_item(e, static_cast<int>(i), &(*out)[i])) return false;
    origins->push_back(e.line > 0 ? "line " + std::to_string(e.line) : std::string());
  }
  return true;
}

std::string describeLine(const char* what, int line) {
  return line > 0 ? std::string("from ") + what + " at line " + std::to_string(line)
                  : std::string("from ") + what;
}

// A relative path resolved against base_dir, made absolute; it must be a file.
bool resolveOctomap(Reader& r, const Value& v, const std::filesystem::path& base_dir,
                    std::string* file) {
  std::filesystem::path p(*file);
  if (p.is_relative()) p = base_dir / p;
  std::error_code ec;
  const std::filesystem::path abs = std::filesystem::absolute(p, ec);
  if (!ec) p = abs.lexically_normal();
  if (!std::filesystem::is_regular_file(p, ec)) {
    return r.fail(v.path, v.line, "file not found: '" + p.string() + "'");
  }
  *file = p.string();
  return true;
}

// The random section: obstacles added to s with its seed.
bool readRandom(Reader& r, const Value& v, Scenario* s, Origins* origins) {
  Map m;
  RandomSpec spec;
  if (!m.open(r, v) || !m.allow(r, keysOf(randomTable())) || !read(r, m, randomTable(), &spec)) {
    return false;
  }
  const size_t total = s->dynamic_obstacles.size() + s->static_obstacles.size() +
                       static_cast<size_t>(spec.dynamic) + static_cast<size_t>(spec.pillars);
  if (total > static_cast<size_t>(kMaxObstacles)) {
    return r.fail(v.path, v.line,
                  "at most " + std::to_string(kMaxObstacles) + " obstacles in all (got " +
                      std::to_string(total) + ")");
  }
  const size_t nd = s->dynamic_obstacles.size(), ns = s->static_obstacles.size();
  addRandomObstacles(spec.dynamic, spec.pillars, spec.radius, s->seed, s);
  const size_t added_d = s->dynamic_obstacles.size() - nd;
  const size_t added_s = s->static_obstacles.size() - ns;
  if (added_d < static_cast<size_t>(spec.dynamic) || added_s < static_cast<size_t>(spec.pillars)) {
    const bool d = added_d < static_cast<size_t>(spec.dynamic);
    return r.fail(m.child(d ? "dynamic" : "pillars"), v.line,
                  "placed only " + std::to_string(d ? added_d : added_s) + " of " +
                      std::to_string(d ? spec.dynamic : spec.pillars) +
                      (d ? " dynamic obstacles" : " pillars") +
                      " clear of every start and goal; lower the count or change radius or seed");
  }
  origins->dynamic_obstacles.resize(s->dynamic_obstacles.size(),
                                    describeLine("obstacles.random", v.line));
  origins->static_obstacles.resize(s->static_obstacles.size(),
                                   describeLine("obstacles.random", v.line));
  return true;
}

bool readGroup(Reader& r, const Value& v, RandomGroup* g) {
  Map m;
  GroupKind kind;
  if (!m.open(r, v) || !read(r, m, groupKindTable(), &kind)) return false;
  *g = RandomGroup{};
  g->kind = kind.kind == "pillar"   ? RandomKind::kPillar
            : kind.kind == "updown" ? RandomKind::kUpDown
                                    : RandomKind::kTrefoil;
  if (!m.allow(r, groupKeys(g->kind)) || !read(r, m, groupTable(), g)) return false;
  const Value* region = m.get("region");
  if (region == nullptr) return r.fail(m.child("region"), m.line(), "missing (required)");
  Map rm;
  if (!rm.open(r, *region) || !rm.allow(r, keysOf(regionTable())) ||
      !read(r, rm, regionTable(), g)) {
    return false;
  }
  if (std::string e = validateRandomGroup(*g); !e.empty()) {
    const std::string region_prefix = "region: ";
    if (e.rfind(region_prefix, 0) == 0) {
      return r.fail(m.child("region"), region->line, e.substr(region_prefix.size()));
    }
    return r.fail(m.name(), m.line(), e);
  }
  return true;
}

// The random groups: obstacles added to s with its seed.
bool readGroups(Reader& r, const Value& v, Scenario* s, Origins* origins) {
  std::vector<RandomGroup> groups;
  std::vector<std::string> lines;
  if (!readList(
          r, v, kMaxObstacles, "groups",
          [&](const Value& e, int, RandomGroup* g) { return readGroup(r, e, g); }, &groups,
          &lines)) {
    return false;
  }
  size_t total = s->dynamic_obstacles.size() + s->static_obstacles.size();
  for (const RandomGroup& g : groups) total += static_cast<size_t>(g.count);
  if (total > static_cast<size_t>(kMaxObstacles)) {
    return r.fail(v.path, v.line,
                  "at most " + std::to_string(kMaxObstacles) + " obstacles in all (got " +
                      std::to_string(total) + ")");
  }
  const std::vector<int> placed = addRandomGroups(groups, s->seed, s);
  for (size_t i = 0; i < groups.size(); ++i) {
    if (placed[i] < groups[i].count) {
      const Value e = element(v, i);
      return r.fail(e.path + ".count", e.line,
                    "placed only " + std::to_string(placed[i]) + " of " +
                        std::to_string(groups[i].count) +
                        " obstacles clear of every start and goal; lower the count or the "
                        "clearance, or move the region or the agents");
    }
  }
  origins->dynamic_obstacles.resize(s->dynamic_obstacles.size(),
                                    describeLine("obstacles.random_groups", v.line));
  origins->static_obstacles.resize(s->static_obstacles.size(),
                                   describeLine("obstacles.random_groups", v.line));
  return true;
}

bool readObstacles(Reader& r, const Value& v, const std::filesystem::path* base_dir, Scenario* s,
                   Origins* origins) {
  Map m;
  std::vector<std::string> keys = kObstacleSections;
  addKeys(mapTable(), &keys);
  if (!m.open(r, v) || !m.allow(r, keys)) return false;
  if (const Value* d = m.get("dynamic");
      d != nullptr &&
      !readList(
          r, *d, kMaxObstacles, "obstacles",
          [&](const Value& e, int i, ObstacleSpec* o) { return readDynamic(r, e, i, o); },
          &s->dynamic_obstacles, &origins->dynamic_obstacles)) {
    return false;
  }
  if (const Value* st = m.get("static");
      st != nullptr &&
      !readList(
          r, *st, kMaxObstacles, "obstacles",
          [&](const Value& e, int i, ObstacleSpec* o) { return readStatic(r, e, i, o); },
          &s->static_obstacles, &origins->static_obstacles)) {
    return false;
  }
  if (!read(r, m, mapTable(), s)) return false;
  if (const Value* map = m.get("octomap"); map != nullptr && base_dir != nullptr &&
                                           !resolveOctomap(r, *map, *base_dir, &s->octomap_file)) {
    return false;
  }
  const Value* random = m.get("random");
  const Value* groups = m.get("random_groups");
  if (random != nullptr && groups != nullptr) {
    return r.fail(m.name(), m.line(),
                  "give at most one of random (line " + std::to_string(random->line) +
                      ") and random_groups (line " + std::to_string(groups->line) + ")");
  }
  if (groups != nullptr) return readGroups(r, *groups, s, origins);
  return random == nullptr || readRandom(r, *random, s, origins);
}

// The text as YAML into *root; the error ("YAML syntax error at line 3, column 5: ...") or "".
std::string loadYaml(const std::string& text, YAML::Node* root) {
  try {
    *root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    return "YAML syntax error" +
           (e.mark.line >= 0 ? " at line " + std::to_string(e.mark.line + 1) + ", column " +
                                   std::to_string(e.mark.column + 1)
                             : std::string()) +
           ": " + e.msg;
  }
  if (!root->IsDefined() || root->IsNull()) return "scenario is empty (expected a map of settings)";
  return {};
}

// The agents: a formation or an explicit list (exactly one of them), with `defaults`.
std::string readAgents(Reader& r, const Map& top, Scenario* s, Origins* origins) {
  AgentSpec defaults;
  if (const Value* v = top.get("defaults")) {
    Map m;
    if (!m.open(r, *v) || !m.allow(r, keysOf(limitsTable())) ||
        !read(r, m, limitsTable(), &defaults)) {
      return r.error;
    }
  }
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
    FormationSpec f;
    if (!m.open(r, *formation) || !m.allow(r, keysOf(formationTable())) ||
        !read(r, m, formationTable(), &f)) {
      return r.error;
    }
    if (std::string e = makeFormation(f.type, f.agents, f.radius, f.z, defaults, &s->agents);
        !e.empty()) {
      return e + at(formation->line);
    }
    origins->agents.assign(s->agents.size(), describeLine("formation", formation->line));
  } else if (!readList(
                 r, *agents, kMaxAgents, "agents",
                 [&](const Value& e, int i, AgentSpec* a) {
                   return readAgent(r, e, defaults, i, a);
                 },
                 &s->agents, &origins->agents)) {
    return r.error;
  }
  return {};
}

// base_dir: the scenario file's folder (null for text), for `octomap`; *has_name: whether the
// text sets `name`.
std::string parseImpl(const std::string& text, const std::filesystem::path* base_dir, Scenario* out,
                      bool* has_name) {
  YAML::Node root;
  if (std::string e = loadYaml(text, &root); !e.empty()) return e;

  Reader r;
  Scenario s;
  Origins origins;
  Map top;
  std::vector<std::string> keys = keysOf(topTable());
  keys.insert(keys.end(), kSections.begin(), kSections.end());
  if (!top.open(r, Value{root, lineOf(root), ""}) || !top.allow(r, keys) ||
      !read(r, top, topTable(), &s)) {
    return r.error;
  }
  *has_name = top.get("name") != nullptr;

  if (std::string e = readAgents(r, top, &s, &origins); !e.empty()) return e;

  if (const Value* obs = top.get("obstacles");
      obs != nullptr && !readObstacles(r, *obs, base_dir, &s, &origins)) {
    return r.error;
  }

  s.workspace = defaultWorkspace(s.agents);
  if (const Value* ws = top.get("workspace"); ws != nullptr && !readWorkspace(r, *ws, &s.workspace)) {
    return r.error;
  }

  if (std::string e = validateImpl(s, &origins); !e.empty()) return e;
  *out = std::move(s);
  return {};
}

// ---------------------------------------------------------------------------------------------
// Writing

void writeObstacle(YAML::Emitter& out, const ObstacleSpec& o, bool dynamic) {
  out << YAML::Flow << YAML::BeginMap;
  write(out, dynamic ? dynamicIdTable() : staticIdTable(), o);
  std::visit(
      [&](const auto& m) {
        using M = std::decay_t<decltype(m)>;
        if constexpr (std::is_same_v<M, Trefoil>) {
          write(out, motionTypeTable(), MotionType{"trefoil"});
          write(out, trefoilTable(), m);
        } else if constexpr (std::is_same_v<M, UpDown>) {
          write(out, motionTypeTable(), MotionType{"updown"});
          write(out, upDownTable(), m);
        } else {
          // Not valid in obstacles.dynamic: written so that reading it back says so.
          if (dynamic) write(out, motionTypeTable(), MotionType{"static"});
          write(out, staticTable(), m);
        }
      },
      o.model.motion);
  write(out, boxTable(), o.model);
  out << YAML::EndMap;
}

void writeList(YAML::Emitter& out, const char* key, const std::vector<ObstacleSpec>& list,
               bool dynamic) {
  out << YAML::Key << key << YAML::Value;
  if (list.empty()) out << YAML::Flow;
  out << YAML::BeginSeq;
  for (const ObstacleSpec& o : list) writeObstacle(out, o, dynamic);
  out << YAML::EndSeq;
}

}  // namespace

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
  YAML::Emitter out;
  out << YAML::BeginMap;
  write(out, topTable(), s);
  out << YAML::Key << "agents" << YAML::Value;
  if (s.agents.empty()) out << YAML::Flow;
  out << YAML::BeginSeq;
  for (const AgentSpec& a : s.agents) {
    out << YAML::Flow << YAML::BeginMap;
    write(out, agentTable(), a);
    write(out, limitsTable(), a);
    out << YAML::EndMap;
  }
  out << YAML::EndSeq;
  out << YAML::Key << "obstacles" << YAML::Value << YAML::BeginMap;
  writeList(out, "dynamic", s.dynamic_obstacles, true);
  writeList(out, "static", s.static_obstacles, false);
  write(out, mapTable(), s);
  out << YAML::EndMap;
  out << YAML::Key << "workspace" << YAML::Value << YAML::BeginMap;
  for (const bool is_min : {true, false}) {
    const Vec3& b = is_min ? s.workspace.min : s.workspace.max;
    out << YAML::Key << (is_min ? "min" : "max") << YAML::Value << YAML::Flow << YAML::BeginSeq;
    for (int k = 0; k < 3; ++k) {
      if (std::isinf(b[k])) out << (b[k] < 0 ? "-inf" : "inf");
      else writeValue(out, FieldSpec{}, b[k]);
    }
    out << YAML::EndSeq;
  }
  out << YAML::EndMap << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

std::string validateScenario(const Scenario& s) { return validateImpl(s, nullptr); }

Workspace defaultWorkspace(const std::vector<AgentSpec>& agents) {
  Workspace w;
  w.min.z() = 0.0;
  double top = 0.0;
  for (const AgentSpec& a : agents) {
    top = std::max({top, a.start.z() + a.half_extent.z(), a.goal.z() + a.half_extent.z()});
  }
  if (std::isfinite(top)) w.max.z() = top + kDefaultCeilingClearance;
  return w;
}

std::string schemaMarkdown() {
  std::string md =
      "| key | type | range | default | meaning |\n"
      "|---|---|---|---|---|\n";
  const auto section = [&](const char* key, const char* type, const char* range, const char* def,
                           const char* doc) {
    md += std::string("| `") + key + "` | " + type + " | " + range + " | " + def + " | " + doc +
          " |\n";
  };
  describe(topTable(), "", &md);
  section("defaults", "map", "", "", "applied to every agent unless the agent overrides");
  describe(limitsTable(), "defaults.", &md);
  section("formation", "map", "", "",
          "generated agents; give exactly one of `formation` and `agents`");
  describe(formationTable(), "formation.", &md);
  const std::string agents = "1 to " + std::to_string(kMaxAgents);
  section("agents", "list of maps", agents.c_str(), "", "explicit agents");
  describe(agentTable(), "agents[].", &md);
  describe(limitsTable(), "agents[].", &md, "from `defaults`");
  section("obstacles", "map", "", "none", "");
  const std::string obstacles = "at most " + std::to_string(kMaxObstacles) + " in all";
  section("obstacles.random", "map", "", "none",
          "random obstacles in a disc around the z-axis, generated with `seed`");
  describe(randomTable(), "obstacles.random.", &md);
  section("obstacles.random_groups", "list of maps", obstacles.c_str(), "none",
          "random obstacles by kind and region, generated with `seed`; not with `random`");
  describe(groupKindTable(), "obstacles.random_groups[].", &md);
  section("obstacles.random_groups[].region", "map", "", "required", "where the centres are drawn");
  describe(regionTable(), "obstacles.random_groups[].region.", &md);
  describe(groupTable(), "obstacles.random_groups[].", &md);
  section("obstacles.dynamic", "list of maps", obstacles.c_str(), "none", "moving obstacles");
  describe(dynamicIdTable(), "obstacles.dynamic[].", &md);
  describe(motionTypeTable(), "obstacles.dynamic[].", &md);
  describe(trefoilTable(), "obstacles.dynamic[].", &md, "", "trefoil: ");
  describe(upDownTable(), "obstacles.dynamic[].", &md, "", "updown: ");
  describe(boxTable(), "obstacles.dynamic[].", &md);
  section("obstacles.static", "list of maps", obstacles.c_str(), "none", "boxes in the static map");
  describe(staticIdTable(), "obstacles.static[].", &md);
  describe(staticTable(), "obstacles.static[].", &md);
  describe(boxTable(), "obstacles.static[].", &md);
  describe(mapTable(), "obstacles.", &md);
  section("workspace", "map", "", "floor z = 0, ceiling 2 m above the highest start or goal box, no walls",
          "the box every agent stays in; every start and goal box must lie inside");
  section("workspace.min", "[x, y, z]", "numbers, or `-inf`: unbounded", "`[-inf, -inf, 0]`",
          "m: walls at -x, -y and the floor");
  section("workspace.max", "[x, y, z]", "numbers, or `inf`: unbounded, > `min`",
          "`[inf, inf, ceiling]`", "m: walls at +x, +y and the ceiling");
  return md;
}

}  // namespace mader::scenario
