// The run as a Foxglove scene: frame times, the ns mapping of simulation time, the SceneUpdate
// JSON of a known run (field names, cube sizes and positions, the committed trajectory ahead,
// obstacles, static boxes), its JSON Schema, and the MCAP file's message counts and errors.
#include "mader_monitor/scene.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "test_util.hpp"

namespace mader::monitor {
namespace {

using nlohmann::json;

// Agent 0 flies x = -2 + t on [0, 4] from (-2, 0, 1) (half 0.25, 0.25, 0.1); agent 1 rests at
// (0, 3, 1). A trefoil, and a static box at (1, -1, 0.5).
struct World {
  scenario::Scenario s;
  std::vector<FlownPath> flown;
};
World world() {
  World w;
  scenario::AgentSpec a;
  a.id = 0;
  a.start = Vec3(-2, 0, 1);
  a.half_extent = Vec3(0.25, 0.25, 0.1);
  scenario::AgentSpec b;
  b.id = 1;
  b.start = Vec3(0, 3, 1);
  b.half_extent = Vec3::Constant(0.2);
  w.s.agents = {a, b};
  scenario::ObstacleSpec knot;
  knot.id = 4;
  sim::Trefoil tf;
  tf.offset = Vec3(0, -5, 1);
  knot.model = sim::Model{tf, Vec3::Constant(0.4)};
  w.s.dynamic_obstacles = {knot};
  scenario::ObstacleSpec box;
  box.id = 9;
  box.model = sim::Model{sim::Static{Vec3(1, -1, 0.5)}, Vec3(0.3, 0.2, 0.5)};
  w.s.static_obstacles = {box};
  FlownPath p0(a.start);
  EXPECT_EQ(p0.add({0, 0.0, test::line(0.0, 4.0, a.start, Vec3(1, 0, 0))}), "");
  w.flown = {p0, FlownPath(b.start)};
  return w;
}

const json* entityById(const json& update, const std::string& id) {
  for (const json& e : update.at("entities"))
    if (e.at("id") == id) return &e;
  return nullptr;
}

TEST(Scene, FrameTimesAndNanoseconds) {
  const std::vector<double> f = frameTimes(0.0, 1.0, 20.0);
  ASSERT_EQ(f.size(), 21u);
  EXPECT_EQ(f.front(), 0.0);
  EXPECT_DOUBLE_EQ(f.back(), 1.0);
  EXPECT_EQ(frameTimes(0.5, 0.5, 20.0), std::vector<double>{0.5});
  EXPECT_EQ(frameTimes(0.0, 0.049, 20.0).size(), 1u);
  EXPECT_TRUE(frameTimes(1.0, 0.0, 20.0).empty());
  EXPECT_TRUE(frameTimes(0.0, 1.0, 0.0).empty());
  EXPECT_EQ(simTimeNs(1.5), 1500000000u);
  EXPECT_EQ(simTimeNs(0.1), 100000000u);
  EXPECT_EQ(simTimeNs(12.000000001), 12000000001u);
  EXPECT_EQ(simTimeNs(0.0), 0u);
}

TEST(Scene, UpdateOfAKnownRun) {
  const World w = world();
  SceneOptions o;
  o.plan_points = 5;
  const json u = sceneAt(w.s, w.flown, 1.0, o);
  ASSERT_TRUE(u.at("deletions").is_array());
  ASSERT_EQ(u.at("entities").size(), 3u);  // 2 agents, 1 dynamic obstacle
  const json* a0 = entityById(u, "agent/0");
  ASSERT_NE(a0, nullptr);
  EXPECT_EQ(a0->at("frame_id"), "world");
  EXPECT_EQ(a0->at("timestamp"), json({{"sec", 1}, {"nsec", 0}}));
  EXPECT_EQ(a0->at("lifetime"), json({{"sec", 0}, {"nsec", 0}}));
  EXPECT_EQ(a0->at("frame_locked"), false);
  for (const char* k : {"metadata", "arrows", "cubes", "spheres", "cylinders", "lines", "triangles",
                        "texts", "models"}) {
    EXPECT_TRUE(a0->at(k).is_array()) << k;
  }
  const json& cube = a0->at("cubes").at(0);
  EXPECT_DOUBLE_EQ(cube["pose"]["position"]["x"].get<double>(), -1.0);
  EXPECT_DOUBLE_EQ(cube["pose"]["position"]["z"].get<double>(), 1.0);
  EXPECT_EQ(cube["pose"]["orientation"], json({{"x", 0.0}, {"y", 0.0}, {"z", 0.0}, {"w", 1.0}}));
  EXPECT_EQ(cube["size"], json({{"x", 0.5}, {"y", 0.5}, {"z", 0.2}}));
  for (const char* c : {"r", "g", "b", "a"}) {
    const double v = cube["color"][c].get<double>();
    EXPECT_TRUE(v >= 0.0 && v <= 1.0) << c;
  }
  // The trajectory ahead: from x = -1 at t = 1 to x = 2 at t = 4, 5 points.
  ASSERT_EQ(a0->at("lines").size(), 1u);
  const json& line = a0->at("lines").at(0);
  EXPECT_EQ(line["type"], 0);  // LINE_STRIP
  EXPECT_EQ(line["scale_invariant"], false);
  ASSERT_EQ(line["points"].size(), 5u);
  EXPECT_DOUBLE_EQ(line["points"][0]["x"].get<double>(), -1.0);
  EXPECT_DOUBLE_EQ(line["points"][2]["x"].get<double>(), 0.5);
  EXPECT_DOUBLE_EQ(line["points"][4]["x"].get<double>(), 2.0);
  // Agent 1 has no trajectory: a cube, no line.
  const json* a1 = entityById(u, "agent/1");
  ASSERT_NE(a1, nullptr);
  EXPECT_TRUE(a1->at("lines").empty());
  EXPECT_EQ(a1->at("cubes").at(0)["size"], json({{"x", 0.4}, {"y", 0.4}, {"z", 0.4}}));
  // After the end of agent 0's trajectory: no line ahead.
  EXPECT_TRUE(entityById(sceneAt(w.s, w.flown, 4.5, o), "agent/0")->at("lines").empty());
  // The obstacle at its model's position.
  const json* ob = entityById(u, "obstacle/4");
  ASSERT_NE(ob, nullptr);
  const Vec3 p = w.s.dynamic_obstacles[0].model.position(1.0);
  EXPECT_DOUBLE_EQ(ob->at("cubes")[0]["pose"]["position"]["y"].get<double>(), p.y());
  EXPECT_EQ(ob->at("cubes")[0]["size"], json({{"x", 0.8}, {"y", 0.8}, {"z", 0.8}}));
  // The static box.
  const json st = staticSceneAt(w.s, 2.25);
  ASSERT_EQ(st.at("entities").size(), 1u);
  const json& sb = st["entities"][0];
  EXPECT_EQ(sb["id"], "static/9");
  EXPECT_EQ(sb["timestamp"], json({{"sec", 2}, {"nsec", 250000000}}));
  EXPECT_EQ(sb["cubes"][0]["size"], json({{"x", 0.6}, {"y", 0.4}, {"z", 1.0}}));
  EXPECT_DOUBLE_EQ(sb["cubes"][0]["pose"]["position"]["x"].get<double>(), 1.0);
}

TEST(Scene, JsonSchemaNamesTheFields) {
  const json s = json::parse(sceneUpdateJsonSchema());
  EXPECT_EQ(s["title"], "foxglove.SceneUpdate");
  const json& e = s["properties"]["entities"]["items"];
  EXPECT_EQ(e["title"], "foxglove.SceneEntity");
  EXPECT_EQ(e["properties"]["cubes"]["items"]["title"], "foxglove.CubePrimitive");
  EXPECT_EQ(e["properties"]["lines"]["items"]["title"], "foxglove.LinePrimitive");
  EXPECT_TRUE(e["properties"]["cubes"]["items"]["properties"].contains("size"));
  EXPECT_TRUE(e["properties"]["lines"]["items"]["properties"].contains("thickness"));
}

TEST(Scene, McapCountsAndErrors) {
  const World w = world();
  std::ostringstream os;
  SceneOptions o;
  o.rate_hz = 10.0;
  o.static_period = 0.5;
  const SceneWriteResult r = writeSceneMcap(w.s, w.flown, 0.0, 2.0, os, o);
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_EQ(r.scene_messages, 21);
  EXPECT_EQ(r.static_messages, 5);  // t = 0, 0.5, 1, 1.5, 2
  EXPECT_EQ(r.t0, 0.0);
  EXPECT_DOUBLE_EQ(r.t1, 2.0);
  EXPECT_EQ(os.str().substr(0, 8), std::string("\x89MCAP0\r\n", 8));
  // Frames before time 0 are left out.
  std::ostringstream os2;
  const SceneWriteResult r2 = writeSceneMcap(w.s, w.flown, -1.0, 1.0, os2, o);
  ASSERT_TRUE(r2.ok()) << r2.error;
  EXPECT_EQ(r2.t0, 0.0);
  EXPECT_EQ(r2.scene_messages, 11);

  std::ostringstream bad;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(writeSceneMcap(w.s, w.flown, 0.0, nan, bad).error, "time window is not finite");
  EXPECT_EQ(writeSceneMcap(w.s, w.flown, 2.0, 1.0, bad).error, "time window ends before it begins");
  EXPECT_EQ(writeSceneMcap(w.s, w.flown, -2.0, -1.0, bad).error,
            "time window ends before simulation time 0");
  EXPECT_EQ(writeSceneMcap(w.s, {}, 0.0, 1.0, bad).error,
            "0 flown paths for 2 agents in the scenario");
  SceneOptions slow;
  slow.rate_hz = 0.0;
  EXPECT_EQ(writeSceneMcap(w.s, w.flown, 0.0, 1.0, bad, slow).error,
            "options: rate_hz must be finite and > 0");
  SceneOptions few;
  few.max_frames = 5;
  EXPECT_NE(writeSceneMcap(w.s, w.flown, 0.0, 1.0, bad, few).error.find("more than 5 frames"),
            std::string::npos);
  SceneOptions pts;
  pts.plan_points = 1;
  EXPECT_EQ(pts.validate(), "plan_points must be >= 2");
  EXPECT_TRUE(bad.str().empty());  // nothing written on an error
}

}  // namespace
}  // namespace mader::monitor
