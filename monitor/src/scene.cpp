#include "mader_monitor/scene.hpp"

#include <cmath>
#include <ostream>
#include <sstream>

#include "mader_monitor/mcap.hpp"

namespace mader::monitor {
namespace {

using nlohmann::json;

// Frames within this of t1 still count as <= t1 (rounding of t0 + k / rate).
constexpr double kFrameTol = 1e-9;

json vec3(const Vec3& v) { return {{"x", v.x()}, {"y", v.y()}, {"z", v.z()}}; }
json color(double r, double g, double b, double a) {
  return {{"r", r}, {"g", g}, {"b", b}, {"a", a}};
}
json stamp(double t) {
  const std::uint64_t ns = simTimeNs(t);
  return {{"sec", ns / 1000000000ULL}, {"nsec", ns % 1000000000ULL}};
}
json pose(const Vec3& p) {
  return {{"position", vec3(p)}, {"orientation", {{"x", 0.0}, {"y", 0.0}, {"z", 0.0}, {"w", 1.0}}}};
}
json cube(const Vec3& center, const Vec3& half, const json& c) {
  return {{"pose", pose(center)}, {"size", vec3(2.0 * half)}, {"color", c}};
}
// An entity with every list of SceneEntity present (empty unless filled in).
json entity(const std::string& id, double t) {
  json e = {{"timestamp", stamp(t)},
            {"frame_id", "world"},
            {"id", id},
            {"lifetime", {{"sec", 0}, {"nsec", 0}}},
            {"frame_locked", false}};
  for (const char* k : {"metadata", "arrows", "cubes", "spheres", "cylinders", "lines", "triangles",
                        "texts", "models"}) {
    e[k] = json::array();
  }
  return e;
}
// A colour per agent: the ten of matplotlib's "tab10" in turn (launcher/mader_launch/draw.py's
// colours up to 10 agents).
json agentColor(int i, double a) {
  static const double kPalette[10][3] = {{0.12, 0.47, 0.71}, {1.00, 0.50, 0.05}, {0.17, 0.63, 0.17},
                                         {0.84, 0.15, 0.16}, {0.58, 0.40, 0.74}, {0.55, 0.34, 0.29},
                                         {0.89, 0.47, 0.76}, {0.50, 0.50, 0.50}, {0.74, 0.74, 0.13},
                                         {0.09, 0.75, 0.81}};
  const double* c = kPalette[i % 10];
  return color(c[0], c[1], c[2], a);
}

// An obstacle at t: one cube, its id after `prefix`, its kind in the metadata.
json obstacleEntity(const scenario::ObstacleSpec& o, double t, const char* prefix, const json& c,
                    const char* kind) {
  json e = entity(prefix + std::to_string(o.id), t);
  e["cubes"].push_back(cube(o.model.position(t), o.model.half_extent, c));
  e["metadata"].push_back({{"key", "kind"}, {"value", kind}});
  return e;
}

std::string windowError(double t0, double t1) {
  if (!std::isfinite(t0) || !std::isfinite(t1)) return "time window is not finite";
  if (t1 < t0) return "time window ends before it begins";
  if (t1 < 0.0) return "time window ends before simulation time 0";
  return {};
}

}  // namespace

std::string SceneOptions::validate() const {
  if (!std::isfinite(rate_hz) || !(rate_hz > 0.0)) return "rate_hz must be finite and > 0";
  if (plan_points < 2) return "plan_points must be >= 2";
  if (!std::isfinite(static_period) || !(static_period > 0.0)) {
    return "static_period must be finite and > 0";
  }
  if (max_frames <= 0) return "max_frames must be > 0";
  if (!std::isfinite(plan_thickness) || !(plan_thickness > 0.0)) {
    return "plan_thickness must be finite and > 0";
  }
  return {};
}

std::vector<double> frameTimes(double t0, double t1, double rate_hz) {
  std::vector<double> ts;
  if (!std::isfinite(t0) || !std::isfinite(t1) || !(rate_hz > 0.0) || t1 < t0) return ts;
  const double n = std::floor((t1 - t0) * rate_hz + kFrameTol * rate_hz);
  for (long long k = 0; k <= static_cast<long long>(n); ++k) {
    ts.push_back(t0 + static_cast<double>(k) / rate_hz);
  }
  return ts;
}

std::uint64_t simTimeNs(double t) {
  if (!(t >= 0.0) || !std::isfinite(t)) return 0;
  return static_cast<std::uint64_t>(std::llround(t * 1e9));
}

namespace {

// JSON Schema of the pieces of foxglove.SceneUpdate these messages carry.
struct SchemaParts {
  json num = {{"type", "number"}};
  json xyz = {{"type", "object"},
              {"properties", {{"x", num}, {"y", num}, {"z", num}}},
              {"required", {"x", "y", "z"}}};
  json quat = {{"type", "object"},
               {"properties", {{"x", num}, {"y", num}, {"z", num}, {"w", num}}},
               {"required", {"x", "y", "z", "w"}}};
  json time = {{"type", "object"},
               {"properties",
                {{"sec", {{"type", "integer"}, {"minimum", 0}}},
                 {"nsec", {{"type", "integer"}, {"minimum", 0}, {"maximum", 999999999}}}}},
               {"required", {"sec", "nsec"}}};
  json rgba = {{"type", "object"},
               {"properties", {{"r", num}, {"g", num}, {"b", num}, {"a", num}}},
               {"required", {"r", "g", "b", "a"}}};
  json pose = {{"type", "object"},
               {"properties", {{"position", xyz}, {"orientation", quat}}},
               {"required", {"position", "orientation"}}};
};

json cubeSchema(const SchemaParts& p) {
  return {{"title", "foxglove.CubePrimitive"},
          {"type", "object"},
          {"properties", {{"pose", p.pose}, {"size", p.xyz}, {"color", p.rgba}}},
          {"required", {"pose", "size", "color"}}};
}

json lineSchema(const SchemaParts& p) {
  return {
      {"title", "foxglove.LinePrimitive"},
      {"type", "object"},
      {"properties",
       {{"type", {{"type", "integer"}, {"enum", {0, 1, 2}}}},  // LINE_STRIP, LINE_LOOP, LINE_LIST
        {"pose", p.pose},
        {"thickness", p.num},
        {"scale_invariant", {{"type", "boolean"}}},
        {"points", {{"type", "array"}, {"items", p.xyz}}},
        {"color", p.rgba},
        {"colors", {{"type", "array"}, {"items", p.rgba}}},
        {"indices", {{"type", "array"}, {"items", {{"type", "integer"}, {"minimum", 0}}}}}}},
      {"required", {"type", "pose", "thickness", "scale_invariant", "points", "color"}}};
}

json entitySchema(const SchemaParts& p) {
  const json any_list = {{"type", "array"}};
  const json kv = {
      {"type", "object"},
      {"properties", {{"key", {{"type", "string"}}}, {"value", {{"type", "string"}}}}},
      {"required", {"key", "value"}}};
  return {{"title", "foxglove.SceneEntity"},
          {"type", "object"},
          {"properties",
           {{"timestamp", p.time},
            {"frame_id", {{"type", "string"}}},
            {"id", {{"type", "string"}}},
            {"lifetime", p.time},
            {"frame_locked", {{"type", "boolean"}}},
            {"metadata", {{"type", "array"}, {"items", kv}}},
            {"arrows", any_list},
            {"cubes", {{"type", "array"}, {"items", cubeSchema(p)}}},
            {"spheres", any_list},
            {"cylinders", any_list},
            {"lines", {{"type", "array"}, {"items", lineSchema(p)}}},
            {"triangles", any_list},
            {"texts", any_list},
            {"models", any_list}}},
          {"required", {"timestamp", "frame_id", "id", "lifetime", "frame_locked"}}};
}

json deletionSchema(const SchemaParts& p) {
  return {{"title", "foxglove.SceneEntityDeletion"},
          {"type", "object"},
          {"properties",
           {{"timestamp", p.time},
            {"type", {{"type", "integer"}, {"enum", {0, 1}}}},  // MATCHING_ID, ALL
            {"id", {{"type", "string"}}}}},
          {"required", {"timestamp", "type", "id"}}};
}

}  // namespace

const std::string& sceneUpdateJsonSchema() {
  // Written for the fields these messages carry; names and types as in Foxglove's
  // foxglove.SceneUpdate (time as {sec, nsec}, enums as integers).
  static const std::string schema = [] {
    const SchemaParts p;
    const json s = {{"$schema", "https://json-schema.org/draft/2020-12/schema"},
                    {"title", "foxglove.SceneUpdate"},
                    {"description", "An update to the entities displayed in a 3D scene"},
                    {"type", "object"},
                    {"properties",
                     {{"deletions", {{"type", "array"}, {"items", deletionSchema(p)}}},
                      {"entities", {{"type", "array"}, {"items", entitySchema(p)}}}}},
                    {"required", {"deletions", "entities"}}};
    return s.dump();
  }();
  return schema;
}

json sceneAt(const scenario::Scenario& scenario, const std::vector<FlownPath>& agents, double t,
             const SceneOptions& options) {
  json entities = json::array();
  for (size_t i = 0; i < scenario.agents.size() && i < agents.size(); ++i) {
    const scenario::AgentSpec& a = scenario.agents[i];
    const FlownPath& path = agents[i];
    json e = entity("agent/" + std::to_string(a.id), t);
    e["cubes"].push_back(
        cube(path.position(t), a.half_extent, agentColor(static_cast<int>(i), 0.8)));
    e["metadata"].push_back({{"key", "kind"}, {"value", "agent"}});
    // The committed trajectory ahead: from t to the end of the one being flown.
    if (const CommittedTrajectory* m = path.activeAt(t); m != nullptr && m->traj.endTime() > t) {
      const double ta = std::max(t, m->traj.startTime()), tb = m->traj.endTime();
      json points = json::array();
      for (int k = 0; k < options.plan_points; ++k) {
        const double tk = ta + (tb - ta) * k / (options.plan_points - 1);
        points.push_back(vec3(m->traj.position(tk)));
      }
      e["lines"].push_back({{"type", 0},
                            {"pose", pose(Vec3::Zero())},
                            {"thickness", options.plan_thickness},
                            {"scale_invariant", false},
                            {"points", points},
                            {"color", agentColor(static_cast<int>(i), 1.0)},
                            {"colors", json::array()},
                            {"indices", json::array()}});
    }
    entities.push_back(std::move(e));
  }
  for (const scenario::ObstacleSpec& o : scenario.dynamic_obstacles) {
    entities.push_back(obstacleEntity(o, t, "obstacle/", color(0.9, 0.2, 0.15, 0.7),
                                      "dynamic_obstacle"));
  }
  return {{"deletions", json::array()}, {"entities", entities}};
}

json staticSceneAt(const scenario::Scenario& scenario, double t) {
  json entities = json::array();
  for (const scenario::ObstacleSpec& o : scenario.static_obstacles) {
    entities.push_back(obstacleEntity(o, t, "static/", color(0.5, 0.5, 0.55, 0.6),
                                      "static_obstacle"));
  }
  return {{"deletions", json::array()}, {"entities", entities}};
}

SceneWriteResult writeSceneMcap(const scenario::Scenario& scenario,
                                const std::vector<FlownPath>& agents, double t_start, double t_end,
                                std::ostream& out, const SceneOptions& options) {
  SceneWriteResult r;
  if (std::string e = options.validate(); !e.empty()) {
    r.error = "options: " + e;
    return r;
  }
  if (std::string e = windowError(t_start, t_end); !e.empty()) {
    r.error = e;
    return r;
  }
  if (agents.size() != scenario.agents.size()) {
    std::ostringstream os;
    os << agents.size() << " flown paths for " << scenario.agents.size()
       << " agents in the scenario";
    r.error = os.str();
    return r;
  }
  const double t0 = std::max(0.0, t_start);
  if ((t_end - t0) * options.rate_hz + 1.0 > static_cast<double>(options.max_frames)) {
    r.error = "more than " + std::to_string(options.max_frames) + " frames; use a lower rate";
    return r;
  }
  const std::vector<double> frames = frameTimes(t0, t_end, options.rate_hz);
  r.t0 = frames.front();
  r.t1 = frames.back();

  McapWriter w(out, "", "mader-dds mader-plots");
  const std::uint16_t schema =
      w.addSchema("foxglove.SceneUpdate", "jsonschema", sceneUpdateJsonSchema());
  const std::uint16_t scene = w.addChannel(schema, "/scene", "json");
  const std::uint16_t statics = w.addChannel(schema, "/static_obstacles", "json");
  std::uint32_t seq_scene = 0, seq_static = 0;
  double next_static = t0;
  for (double t : frames) {
    const std::uint64_t ns = simTimeNs(t);
    // The static boxes first at their times (every static_period from t0), when there are any.
    if (!scenario.static_obstacles.empty() && t + kFrameTol >= next_static) {
      if (std::string e =
              w.writeMessage(statics, ++seq_static, ns, ns, staticSceneAt(scenario, t).dump());
          !e.empty()) {
        r.error = e;
        return r;
      }
      ++r.static_messages;
      next_static = t0 + options.static_period * static_cast<double>(r.static_messages);
    }
    if (std::string e = w.writeMessage(scene, ++seq_scene, ns, ns,
                                       sceneAt(scenario, agents, t, options).dump());
        !e.empty()) {
      r.error = e;
      return r;
    }
    ++r.scene_messages;
  }
  if (std::string e = w.finish(); !e.empty()) r.error = e;
  return r;
}

}  // namespace mader::monitor
