// Scenario files: YAML round trip, formation geometry, every class of error (each message names
// the offending field), random obstacles (deterministic, clear of every start and goal for all
// t), and the scenario files shipped in launch-scripts/scenarios. Randomized cases take
// MADER_TEST_SEED and MADER_TEST_COUNT from the environment.
#include "mader_scenario/scenario.hpp"
#include "scenario_util.hpp"
#include "test_util.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace mader::scenario {
namespace {

namespace fs = std::filesystem;
using sim::Model;
using sim::Static;
using sim::Trefoil;
using sim::UpDown;

constexpr double kGeomTol = 1e-12;

// kPi, boxesOverlap, expectError, scenarioFolder and the taken ids (scenario_util.hpp);
// testCount and testSeed (test_util.hpp).
using namespace test;

// Bit-for-bit comparison of the motion models.
void expectSameModel(const Model& a, const Model& b, const std::string& what) {
  SCOPED_TRACE(what);
  EXPECT_EQ(a.half_extent, b.half_extent);
  ASSERT_EQ(a.motion.index(), b.motion.index());
  if (const auto* ta = std::get_if<Trefoil>(&a.motion)) {
    const auto& tb = std::get<Trefoil>(b.motion);
    EXPECT_EQ(ta->scale, tb.scale);
    EXPECT_EQ(ta->slower, tb.slower);
    EXPECT_EQ(ta->phi, tb.phi);
    EXPECT_EQ(ta->offset, tb.offset);
  } else if (const auto* ua = std::get_if<UpDown>(&a.motion)) {
    const auto& ub = std::get<UpDown>(b.motion);
    EXPECT_EQ(ua->center, ub.center);
    EXPECT_EQ(ua->amplitude, ub.amplitude);
    EXPECT_EQ(ua->period, ub.period);
    EXPECT_EQ(ua->phase, ub.phase);
  } else {
    EXPECT_EQ(std::get<Static>(a.motion).center, std::get<Static>(b.motion).center);
  }
}

void expectSameScenario(const Scenario& a, const Scenario& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.seed, b.seed);
  EXPECT_EQ(a.goal_radius, b.goal_radius);
  EXPECT_EQ(a.timeout, b.timeout);
  EXPECT_EQ(a.octomap_file, b.octomap_file);
  EXPECT_EQ(a.octomap_resolution, b.octomap_resolution);
  ASSERT_EQ(a.agents.size(), b.agents.size());
  for (size_t i = 0; i < a.agents.size(); ++i) {
    SCOPED_TRACE("agent " + std::to_string(i));
    EXPECT_EQ(a.agents[i].id, b.agents[i].id);
    EXPECT_EQ(a.agents[i].start, b.agents[i].start);
    EXPECT_EQ(a.agents[i].goal, b.agents[i].goal);
    EXPECT_EQ(a.agents[i].half_extent, b.agents[i].half_extent);
    EXPECT_EQ(a.agents[i].v_max, b.agents[i].v_max);
    EXPECT_EQ(a.agents[i].a_max, b.agents[i].a_max);
  }
  ASSERT_EQ(a.dynamic_obstacles.size(), b.dynamic_obstacles.size());
  for (size_t i = 0; i < a.dynamic_obstacles.size(); ++i) {
    EXPECT_EQ(a.dynamic_obstacles[i].id, b.dynamic_obstacles[i].id);
    expectSameModel(a.dynamic_obstacles[i].model, b.dynamic_obstacles[i].model,
                    "dynamic " + std::to_string(i));
  }
  ASSERT_EQ(a.static_obstacles.size(), b.static_obstacles.size());
  for (size_t i = 0; i < a.static_obstacles.size(); ++i) {
    EXPECT_EQ(a.static_obstacles[i].id, b.static_obstacles[i].id);
    expectSameModel(a.static_obstacles[i].model, b.static_obstacles[i].model,
                    "static " + std::to_string(i));
  }
}

// A scenario with every kind of item.
Scenario richScenario() {
  Scenario s;
  s.name = "rich: \"quoted\" \\ name\twith tab";
  s.seed = 4000000000u;
  s.goal_radius = 0.1 + 1e-17;
  s.timeout = 1.0 / 3.0;
  s.octomap_file = "maps/forest #1.bt";
  s.octomap_resolution = 0.05;
  AgentSpec d;
  d.half_extent = Vec3(0.15, 0.2, 0.25);
  d.v_max = Vec3(1.7, 2.0, 0.3);
  d.a_max = Vec3(6.2, 6.2, 1e-3);
  EXPECT_EQ(makeFormation("circle", 7, 4.0, 1.0, d, &s.agents), "");
  s.agents[3].half_extent = Vec3(0.3, 0.1, 0.1);
  s.agents[5].id = 42;
  s.dynamic_obstacles.push_back(
      ObstacleSpec{0, Model{Trefoil{0.5, -2.25, 0.1, Vec3(0.1, -0.2, 1.0)}, Vec3::Constant(0.4)}});
  s.dynamic_obstacles.push_back(
      ObstacleSpec{7, Model{UpDown{Vec3(0.5, 2.0, 1.0), 1.5, 3.0, kPi / 7}, Vec3(0.2, 0.2, 2.0)}});
  s.static_obstacles.push_back(
      ObstacleSpec{1000, Model{Static{Vec3(-1.0, 1.0, 2.0)}, Vec3(0.2, 0.2, 2.0)}});
  addRandomObstacles(3, 2, 4.0, 9, &s);
  return s;
}

// ------------------------------------------------------------------------------------------
// Round trip

TEST(ScenarioYaml, RoundTripIsExact) {
  const Scenario s = richScenario();
  ASSERT_EQ(validateScenario(s), "");
  const std::string text = toYaml(s);
  Scenario back;
  ASSERT_EQ(parseScenario(text, &back), "") << text;
  expectSameScenario(s, back);
  EXPECT_EQ(toYaml(back), text);
}

TEST(ScenarioYaml, RoundTripOfRandomValuesIsBitExact) {
  std::mt19937 rng(testSeed());
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const int count = testCount(50);
  for (int c = 0; c < count; ++c) {
    Scenario s;
    s.seed = static_cast<unsigned>(rng());
    s.goal_radius = 1e-3 + u(rng);
    s.timeout = 1e-6 + 1e6 * u(rng);
    const int n = 1 + static_cast<int>(rng() % 5);
    for (int i = 0; i < n; ++i) {
      AgentSpec a;
      a.id = i;
      // Far apart on x, so that no two starts or goals overlap.
      a.start = Vec3(10.0 * i + u(rng), -1e5 * u(rng), 1e-300 * u(rng));
      a.goal = Vec3(10.0 * i - u(rng), 1e5 * u(rng), -u(rng));
      a.half_extent = Vec3(0.01 + u(rng), 0.01 + u(rng), 0.01 + u(rng));
      a.v_max = Vec3(1e-9 + u(rng), 1.0 + u(rng), 1e9 * (1.0 + u(rng)));
      a.a_max = Vec3(1.0 + u(rng), 1.0 + u(rng), 1.0 + u(rng));
      s.agents.push_back(a);
    }
    s.dynamic_obstacles.push_back(ObstacleSpec{
        0, Model{Trefoil{0.1 + u(rng), -(0.5 + u(rng)), -kPi * u(rng), Vec3(-50.0, u(rng), u(rng))},
                 Vec3::Constant(0.1 + u(rng))}});
    SCOPED_TRACE(toYaml(s));
    ASSERT_EQ(validateScenario(s), "");
    Scenario back;
    ASSERT_EQ(parseScenario(toYaml(s), &back), "");
    expectSameScenario(s, back);
  }
}

TEST(ScenarioYaml, DefaultsAndOverrides) {
  Scenario s;
  ASSERT_EQ(parseScenario(R"(
defaults: {half_extent: [0.2, 0.2, 0.3], v_max: [2, 2, 1], a_max: [5, 5, 4]}
agents:
  - {start: [0, 0, 1], goal: [5, 0, 1]}
  - {id: 7, start: [0, 2, 1], goal: [5, 2, 1], v_max: [3, 3, 3]}
obstacles:
  dynamic:
    - {type: updown, center: [2, -3, 1]}
  static:
    - {center: [2, 5, 2]}
)",
                          &s),
            "");
  ASSERT_EQ(s.agents.size(), 2u);
  EXPECT_EQ(s.agents[0].id, 0);
  EXPECT_EQ(s.agents[0].half_extent, Vec3(0.2, 0.2, 0.3));
  EXPECT_EQ(s.agents[0].v_max, Vec3(2, 2, 1));
  EXPECT_EQ(s.agents[1].id, 7);
  EXPECT_EQ(s.agents[1].v_max, Vec3(3, 3, 3));
  EXPECT_EQ(s.agents[1].a_max, Vec3(5, 5, 4));
  EXPECT_EQ(s.seed, 1u);
  EXPECT_EQ(s.goal_radius, 0.15);
  EXPECT_EQ(s.timeout, 60.0);
  EXPECT_EQ(s.octomap_resolution, 0.1);
  ASSERT_EQ(s.dynamic_obstacles.size(), 1u);
  EXPECT_EQ(s.dynamic_obstacles[0].id, 0);
  const auto& ud = std::get<UpDown>(s.dynamic_obstacles[0].model.motion);
  EXPECT_EQ(ud.amplitude, 1.0);
  EXPECT_EQ(ud.period, 4.0);
  ASSERT_EQ(s.static_obstacles.size(), 1u);
  EXPECT_EQ(s.static_obstacles[0].id, kFirstStaticId);
  EXPECT_EQ(s.static_obstacles[0].model.half_extent, Vec3::Constant(0.4));
}

// ------------------------------------------------------------------------------------------
// Formations

TEST(ScenarioFormation, CircleIsAntipodalAndEvenlySpaced) {
  for (int n : {1, 2, 3, 8, 10, 33}) {
    SCOPED_TRACE(n);
    AgentSpec d;
    d.v_max = Vec3(1, 2, 3);
    std::vector<AgentSpec> agents;
    ASSERT_EQ(makeFormation("circle", n, 10.0, 1.5, d, &agents), "");
    ASSERT_EQ(agents.size(), static_cast<size_t>(n));
    const Vec3 c(0, 0, 1.5);
    for (int k = 0; k < n; ++k) {
      const AgentSpec& a = agents[static_cast<size_t>(k)];
      EXPECT_EQ(a.id, k);
      EXPECT_EQ(a.v_max, d.v_max);
      EXPECT_NEAR((a.start - c).norm(), 10.0, kGeomTol);
      EXPECT_NEAR(a.start.z(), 1.5, kGeomTol);
      EXPECT_NEAR((a.start + a.goal - 2.0 * c).norm(), 0.0, kGeomTol);  // antipode
      EXPECT_NEAR(std::atan2(a.start.y(), a.start.x()),
                  std::remainder(2.0 * kPi * k / n, 2.0 * kPi), 1e-9);
      if (n > 1) {
        const AgentSpec& b = agents[static_cast<size_t>((k + 1) % n)];
        EXPECT_NEAR((a.start - b.start).norm(), 2.0 * 10.0 * std::sin(kPi / n), 1e-9);
      }
    }
  }
}

TEST(ScenarioFormation, SquareIsThePapersEightPoints) {
  std::vector<AgentSpec> agents;
  ASSERT_EQ(makeFormation("square", 8, 4.0, 1.0, AgentSpec{}, &agents), "");
  ASSERT_EQ(agents.size(), 8u);
  std::set<std::pair<int, int>> expected;
  for (int x : {-4, 4}) {
    for (int y : {-4, 0, 4}) expected.insert({x, y});
  }
  expected.insert({0, 4});
  expected.insert({0, -4});
  std::set<std::pair<int, int>> got;
  for (const AgentSpec& a : agents) {
    EXPECT_EQ(a.start.z(), 1.0);
    EXPECT_EQ(a.goal, Vec3(-a.start.x(), -a.start.y(), 1.0));
    got.insert(
        {static_cast<int>(std::lround(a.start.x())), static_cast<int>(std::lround(a.start.y()))});
    EXPECT_EQ(a.start.x(), std::round(a.start.x()));
    EXPECT_EQ(a.start.y(), std::round(a.start.y()));
  }
  EXPECT_EQ(got, expected);

  // Scaled by radius / 4, at height z.
  std::vector<AgentSpec> scaled;
  ASSERT_EQ(makeFormation("square", 8, 2.0, 3.0, AgentSpec{}, &scaled), "");
  for (size_t i = 0; i < 8; ++i) {
    EXPECT_EQ(scaled[i].start, Vec3(agents[i].start.x() / 2, agents[i].start.y() / 2, 3.0));
  }
  std::vector<AgentSpec> bad;
  const std::string e = makeFormation("square", 6, 4.0, 1.0, AgentSpec{}, &bad);
  EXPECT_NE(e.find("formation.agents"), std::string::npos) << e;
  EXPECT_TRUE(bad.empty());
}

TEST(ScenarioFormation, SphereIsAntipodalAndSpread) {
  for (int n : {1, 2, 8, 50}) {
    SCOPED_TRACE(n);
    std::vector<AgentSpec> agents;
    ASSERT_EQ(makeFormation("sphere", n, 4.0, 1.0, AgentSpec{}, &agents), "");
    ASSERT_EQ(agents.size(), static_cast<size_t>(n));
    const Vec3 c(0, 0, 5.0);
    double min_dist = 1e9;
    for (int k = 0; k < n; ++k) {
      const AgentSpec& a = agents[static_cast<size_t>(k)];
      EXPECT_EQ(a.id, k);
      EXPECT_NEAR((a.start - c).norm(), 4.0, kGeomTol);
      EXPECT_NEAR((a.start + a.goal - 2.0 * c).norm(), 0.0, kGeomTol);
      EXPECT_GT(a.start.z(), 1.0);  // above the formation's floor z
      EXPECT_GT(a.goal.z(), 1.0);
      for (int j = 0; j < k; ++j) {
        min_dist = std::min(min_dist, (a.start - agents[static_cast<size_t>(j)].start).norm());
      }
    }
    // A Fibonacci lattice is nearly uniform: the closest pair is a fair fraction of the mean
    // spacing sqrt(4 pi R^2 / n).
    if (n > 1) {
      EXPECT_GT(min_dist, 0.5 * std::sqrt(4.0 * kPi * 16.0 / n));
    }
  }
  std::vector<AgentSpec> agents;
  ASSERT_EQ(makeFormation("sphere", 8, 4.0, 1.0, AgentSpec{}, &agents), "");
  Scenario s;
  s.agents = agents;
  EXPECT_EQ(validateScenario(s), "");
}

TEST(ScenarioFormation, ErrorsNameTheField) {
  std::vector<AgentSpec> agents;
  const auto err = [&](const std::string& type, int n, double r, double z) {
    return makeFormation(type, n, r, z, AgentSpec{}, &agents);
  };
  EXPECT_NE(err("hexagon", 8, 4, 1).find("formation.type"), std::string::npos);
  EXPECT_NE(err("circle", 0, 4, 1).find("formation.agents"), std::string::npos);
  EXPECT_NE(err("circle", 100000, 4, 1).find("formation.agents"), std::string::npos);
  EXPECT_NE(err("circle", 8, 0, 1).find("formation.radius"), std::string::npos);
  EXPECT_NE(err("circle", 8, std::nan(""), 1).find("formation.radius"), std::string::npos);
  EXPECT_NE(err("sphere", 8, 4, INFINITY).find("formation.z"), std::string::npos);
  EXPECT_TRUE(agents.empty());
}

// ------------------------------------------------------------------------------------------
// Errors

const char* kFormation = "formation: {type: circle, agents: 4, radius: 3}\n";

TEST(ScenarioErrors, UnknownKeysWithLine) {
  expectError(std::string("name: x\n") + kFormation + "gaol_radius: 0.2\n",
              {"gaol_radius", "line 3", "unknown key"});
  expectError(R"(agents:
  - {id: 0, start: [0, 0, 1], goal: [1, 0, 1]}
  - {id: 1, start: [0, 2, 1],
     gaol: [1, 2, 1]}
)",
              {"agents[1].gaol", "line 4"});
  expectError(std::string(kFormation) + "defaults: {v_maxx: [1, 1, 1]}\n",
              {"defaults.v_maxx", "line 2"});
  expectError("formation: {type: circle, agents: 4, radius: 3, height: 1}\n",
              {"formation.height", "line 1"});
  expectError(
      std::string(kFormation) +
          "obstacles:\n  dynamic:\n    - {type: trefoil, offset: [0, 0, 1], center: [0, 0, 1]}\n",
      {"obstacles.dynamic[0].center", "line 4"});
  expectError(
      std::string(kFormation) + "obstacles:\n  random: {dynamic: 1, radius: 2, pilars: 3}\n",
      {"obstacles.random.pilars", "line 3"});
  expectError(std::string(kFormation) + "obstacles:\n  statics: []\n",
              {"obstacles.statics", "line 3"});
}

TEST(ScenarioWorkspace, DefaultIsTheFloorAndACeilingAboveTheHighestBox) {
  Scenario s;
  ASSERT_EQ(parseScenario("formation: {type: circle, agents: 4, radius: 3, z: 1.5}\n", &s), "");
  EXPECT_EQ(s.workspace.min.z(), 0.0);
  EXPECT_EQ(s.workspace.max.z(), 1.5 + 0.15 + kDefaultCeilingClearance);
  for (int k = 0; k < 2; ++k) {
    EXPECT_EQ(s.workspace.min[k], -HUGE_VAL);
    EXPECT_EQ(s.workspace.max[k], HUGE_VAL);
  }
  // The sphere formation's z is its bottom: on the floor it still validates.
  ASSERT_EQ(parseScenario("formation: {type: sphere, agents: 8, radius: 4, z: 0.15}\n", &s), "");
  EXPECT_LE(s.workspace.max.z(), 8.15 + 0.15 + kDefaultCeilingClearance + 1e-9);
  for (const AgentSpec& a : s.agents) EXPECT_GE(a.start.z(), 0.15 - 1e-9);
}

TEST(ScenarioWorkspace, ExplicitBoxWithUnboundedFacesRoundTrips) {
  Scenario s;
  const std::string text = std::string(kFormation) +
                           "workspace: {min: [-5, -.inf, 0], max: [5, inf, 3.5]}\n";
  ASSERT_EQ(parseScenario(text, &s), "");
  EXPECT_EQ(s.workspace.min, Vec3(-5, -HUGE_VAL, 0));
  EXPECT_EQ(s.workspace.max, Vec3(5, HUGE_VAL, 3.5));
  Scenario back;
  ASSERT_EQ(parseScenario(toYaml(s), &back), "") << toYaml(s);
  EXPECT_EQ(back.workspace.min, s.workspace.min);
  EXPECT_EQ(back.workspace.max, s.workspace.max);
  // Only max given: min keeps the default floor.
  ASSERT_EQ(parseScenario(std::string(kFormation) + "workspace: {max: [inf, inf, 2]}\n", &s), "");
  EXPECT_EQ(s.workspace.min.z(), 0.0);
  EXPECT_EQ(s.workspace.max.z(), 2.0);
}

TEST(ScenarioWorkspace, StartsAndGoalsOutsideAreErrors) {
  // The circle at z = 1 with the floor at 0.9: the boxes (half 0.15) reach below it.
  expectError("formation: {type: circle, agents: 4, radius: 3, z: 1}\n"
              "workspace: {min: [-inf, -inf, 0.9]}\n",
              {"agents[0]", "start", "outside the workspace", "-z", "0.05"});
  // A wall through the circle: agent 0 starts at x = 3.
  expectError(std::string(kFormation) + "workspace: {max: [2, inf, 10]}\n",
              {"agents[0]", "start", "+x"});
  // A goal below the floor.
  expectError("agents:\n  - {id: 0, start: [0, 0, 1], goal: [0, 0, 0.1]}\n",
              {"agents[0]", "goal", "-z"});
  expectError(std::string(kFormation) + "workspace: {min: [0, 0, 5], max: [1, 1, 4]}\n",
              {"workspace", "min < max"});
  expectError(std::string(kFormation) + "workspace: {min: [0, 0, inf]}\n", {"workspace.min[2]"});
  expectError(std::string(kFormation) + "workspace: {min: [0, 0]}\n", {"workspace.min", "3 numbers"});
  expectError(std::string(kFormation) + "workspace: {floor: 0}\n", {"floor"});
}

// Every shipped scenario still validates with its default workspace (starts on the floor or
// above it, below the ceiling).
TEST(ScenarioWorkspace, ShippedScenariosValidate) {
  const std::filesystem::path dir = scenarioFolder();
  int count = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().extension() != ".yaml") continue;
    Scenario s;
    EXPECT_EQ(loadScenario(entry.path().string(), &s), "") << entry.path();
    EXPECT_EQ(s.workspace.min.z(), 0.0) << entry.path();
    ++count;
  }
  EXPECT_GE(count, 7);
}

TEST(ScenarioErrors, DuplicateKeys) {
  expectError(std::string(kFormation) + "timeout: 5\ntimeout: 6\n",
              {"timeout", "duplicate", "line 3"});
}

TEST(ScenarioErrors, Vectors) {
  const std::string head = "agents:\n  - {id: 0, start: ";
  const std::string tail = ", goal: [1, 0, 1]}\n";
  expectError(head + "[0, 0]" + tail, {"agents[0].start", "3 numbers", "line 2"});
  expectError(head + "[0, 0, 1, 2]" + tail, {"agents[0].start", "3 numbers"});
  expectError(head + "0" + tail, {"agents[0].start", "3 numbers"});
  expectError(head + "{x: 0}" + tail, {"agents[0].start", "3 numbers"});
  expectError(head + "[0, .nan, 1]" + tail, {"agents[0].start[1]", "finite"});
  expectError(head + "[0, .inf, 1]" + tail, {"agents[0].start[1]", "finite"});
  expectError(head + "[-.Inf, 0, 1]" + tail, {"agents[0].start[0]", "finite"});
  expectError(head + "[0, 0, nan]" + tail, {"agents[0].start[2]", "finite"});
  expectError(head + "[0, 0, 1e999]" + tail, {"agents[0].start[2]", "finite"});
  expectError(head + "[0, abc, 1]" + tail, {"agents[0].start[1]", "number", "abc"});
  expectError(head + "[0, \"1\", 1]" + tail, {"agents[0].start[1]", "number", "string"});
  expectError(head + "[0, [1], 1]" + tail, {"agents[0].start[1]", "number"});
  expectError(head + "[0, , 1]" + tail, {"line 2"});
  expectError(std::string(kFormation) + "defaults:\n  half_extent: [0.1, 0.1]\n",
              {"defaults.half_extent", "line 3"});
}

TEST(ScenarioErrors, Scalars) {
  expectError(std::string(kFormation) + "timeout: soon\n", {"timeout", "number", "line 2"});
  expectError(std::string(kFormation) + "timeout: .inf\n", {"timeout", "finite"});
  expectError(std::string(kFormation) + "goal_radius: .NaN\n", {"goal_radius", "finite"});
  expectError(std::string(kFormation) + "goal_radius:\n", {"goal_radius", "nothing"});
  expectError(std::string(kFormation) + "seed: 1.5\n", {"seed", "integer"});
  expectError(std::string(kFormation) + "seed: -1\n", {"seed"});
  expectError(std::string(kFormation) + "seed: 99999999999999999999999\n", {"seed"});
  expectError(std::string(kFormation) + "name: [a, b]\n", {"name", "string"});
  expectError("formation: {type: circle, agents: four, radius: 3}\n",
              {"formation.agents", "integer"});
  expectError("formation: {type: circle, agents: 4.5, radius: 3}\n",
              {"formation.agents", "integer"});
  expectError("formation: {type: circle, agents: 4, radius: \"3\"}\n",
              {"formation.radius", "string"});
  expectError("formation: [circle, 4]\n", {"formation", "map"});
  expectError("agents: {id: 0}\n", {"agents", "list"});
  expectError("just a string\n", {"scenario", "map"});
  expectError("", {"empty"});
  expectError("agents: [\n", {"syntax", "line"});
}

TEST(ScenarioErrors, MissingAndConflicting) {
  expectError("name: x\ntimeout: 3\n", {"formation", "agents", "neither"});
  expectError(std::string(kFormation) + "agents:\n  - {start: [5, 0, 1], goal: [6, 0, 1]}\n",
              {"formation", "agents", "not both"});
  expectError("agents:\n  - {start: [0, 0, 1]}\n", {"agents[0].goal", "missing"});
  expectError("formation: {type: circle, agents: 4}\n", {"formation.radius", "missing"});
  expectError("formation: {agents: 4, radius: 2}\n", {"formation.type", "missing"});
  expectError("formation: {type: ring, agents: 4, radius: 2}\n", {"formation.type", "ring"});
  expectError("formation: {type: square, agents: 6, radius: 2}\n", {"formation.agents", "8"});
  expectError(
      std::string(kFormation) + "obstacles:\n  dynamic:\n    - {type: spiral, offset: [0, 0, 1]}\n",
      {"obstacles.dynamic[0].type", "spiral"});
  expectError(std::string(kFormation) + "obstacles:\n  dynamic:\n    - {scale: 1}\n",
              {"obstacles.dynamic[0].type", "missing"});
  expectError(std::string(kFormation) + "obstacles:\n  dynamic:\n    - {type: trefoil}\n",
              {"obstacles.dynamic[0].offset", "missing"});
  expectError(std::string(kFormation) + "obstacles:\n  static:\n    - {half_extent: [1, 1, 1]}\n",
              {"obstacles.static[0].center", "missing"});
  expectError(std::string(kFormation) + "obstacles:\n  random: {dynamic: 3}\n",
              {"obstacles.random.radius", "missing"});
  expectError("agents: []\n", {"agents", "at least one"});
}

TEST(ScenarioErrors, DuplicateIds) {
  expectError(R"(agents:
  - {id: 3, start: [0, 0, 1], goal: [1, 0, 1]}
  - {id: 3, start: [0, 2, 1], goal: [1, 2, 1]}
)",
              {"agents[1]", "id 3", "duplicate", "line 3", "agents[0]"});
  expectError(std::string(kFormation) + R"(obstacles:
  dynamic:
    - {id: 5, type: updown, center: [0, 0, 1]}
  static:
    - {id: 5, center: [9, 9, 2]}
)",
              {"obstacles.static[0]", "duplicate", "obstacles.dynamic[0]"});
  expectError("agents:\n  - {id: -1, start: [0, 0, 1], goal: [1, 0, 1]}\n", {"agents[0].id"});
}

TEST(ScenarioErrors, Overlaps) {
  expectError(R"(agents:
  - {id: 0, start: [0, 0, 1], goal: [5, 0, 1]}
  - {id: 1, start: [0.2, 0.1, 1], goal: [5, 3, 1]}
)",
              {"agents[1]", "start", "overlaps", "agents[0]", "line 3"});
  // Touching boxes (|delta| == sum of half-extents) do not overlap.
  Scenario ok;
  EXPECT_EQ(parseScenario(R"(defaults: {half_extent: [0.25, 0.25, 0.25]}
agents:
  - {id: 0, start: [0, 0, 1], goal: [5, 0, 1]}
  - {id: 1, start: [0.5, 0, 1], goal: [5, 3, 1]}
)",
                          &ok),
            "");
  expectError(R"(agents:
  - {id: 0, start: [0, 0, 1], goal: [5, 0, 1]}
  - {id: 1, start: [0, 3, 1], goal: [5.1, 0.1, 1]}
)",
              {"agents[1]", "goal", "overlaps", "agents[0]"});
  expectError(R"(agents:
  - {id: 0, start: [0, 0, 1], goal: [5, 0, 1]}
obstacles:
  static:
    - {id: 1000, center: [0.3, 0, 2], half_extent: [0.2, 0.2, 2]}
)",
              {"agents[0]", "start", "obstacles.static[0]", "id 1000"});
  expectError(R"(agents:
  - {id: 0, start: [0, 0, 1], goal: [5, 0, 1]}
obstacles:
  static:
    - {id: 1000, center: [5, 0, 2], half_extent: [0.2, 0.2, 2]}
)",
              {"agents[0]", "goal", "obstacles.static[0]"});
  // The trefoil with phi = 0 is at offset + s (0, -1, 0) at t = 0.
  expectError(R"(agents:
  - {id: 0, start: [0, 0, 1], goal: [5, 0, 1]}
obstacles:
  dynamic:
    - {id: 4, type: trefoil, scale: 1, slower: 2, offset: [0, 1.2, 1]}
)",
              {"agents[0]", "start", "obstacles.dynamic[0]", "id 4", "t = 0"});
  // Generated agents: the message says where they come from.
  expectError("formation: {type: circle, agents: 40, radius: 1}\n",
              {"agents[1]", "start", "agents[0]", "formation"});
}

TEST(ScenarioErrors, InvalidModelsAndLimits) {
  expectError(std::string(kFormation) +
                  "obstacles:\n  dynamic:\n    - {type: trefoil, slower: 0, offset: [0, 0, 1]}\n",
              {"obstacles.dynamic[0]", "slower", "line 4"});
  expectError(std::string(kFormation) +
                  "obstacles:\n  dynamic:\n    - {type: updown, center: [0, 0, 1], period: -1}\n",
              {"obstacles.dynamic[0]", "period"});
  expectError(std::string(kFormation) +
                  "obstacles:\n  static:\n    - {center: [0, 0, 1], half_extent: [0, 1, 1]}\n",
              {"obstacles.static[0].half_extent", "line 4", "> 0", "[0, 1, 1]"});
  // Ranges are checked as the file is read, so the message has the line.
  expectError(std::string(kFormation) + "defaults: {v_max: [1, -1, 1]}\n",
              {"defaults.v_max", "line 2", "> 0", "[1, -1, 1]"});
  expectError(std::string(kFormation) + "defaults: {a_max: [1, 1, 0]}\n", {"a_max"});
  expectError(std::string(kFormation) + "defaults: {half_extent: [1, 1, 0]}\n", {"half_extent"});
  expectError(std::string(kFormation) + "goal_radius: 0\n", {"goal_radius", "line 2", "> 0"});
  expectError(std::string(kFormation) + "timeout: -3\n", {"timeout", "line 2", "> 0", "-3"});
  expectError(
      std::string(kFormation) +
          "obstacles:\n  dynamic:\n    - {type: updown, center: [0, 0, 1], amplitude: -1}\n",
      {"obstacles.dynamic[0].amplitude", "line 4", ">= 0"});
  expectError(std::string(kFormation) + "obstacles:\n  random: {radius: 0}\n",
              {"obstacles.random.radius", "line 3", "> 0"});
  expectError("formation: {type: circle, agents: 4, radius: -2}\n",
              {"formation.radius", "line 1", "> 0"});
  expectError(std::string(kFormation) + "obstacles: {octomap_resolution: 0.0001}\n",
              {"octomap_resolution"});
  expectError(std::string(kFormation) + "obstacles: {octomap: \"\"}\n", {"obstacles.octomap"});
}

TEST(ScenarioErrors, AbsurdSizes) {
  expectError("formation: {type: circle, agents: 100000, radius: 3}\n",
              {"formation.agents", "1000"});
  expectError("formation: {type: circle, agents: 99999999999999999999, radius: 3}\n",
              {"formation.agents"});
  expectError(std::string(kFormation) + "obstacles:\n  random: {dynamic: 100000, radius: 3}\n",
              {"obstacles.random.dynamic", "line 3"});
  expectError(
      std::string(kFormation) + "obstacles:\n  random: {dynamic: 6000, pillars: 6000, radius: 3}\n",
      {"obstacles.random", "10000"});
  std::string many = "agents:\n";
  for (int i = 0; i <= kMaxAgents; ++i) {
    many +=
        "  - {start: [" + std::to_string(i) + ", 0, 1], goal: [" + std::to_string(i) + ", 5, 1]}\n";
  }
  expectError(many, {"agents", "1000"});
  // A disc too small for trefoil orbits to stay clear of the agents.
  expectError(
      "formation: {type: circle, agents: 8, radius: 1.5}\nobstacles:\n  random: {dynamic: 1, "
      "radius: 1.5}\n",
      {"obstacles.random.dynamic", "placed only"});
}

// Every prefix of a valid file parses or fails with a message; nothing throws.
TEST(ScenarioErrors, TruncatedFilesNeverThrow) {
  const std::string text = toYaml(richScenario()) + "# end\n";
  for (size_t n = 0; n <= text.size(); n += 3) {
    Scenario s;
    std::string e;
    EXPECT_NO_THROW(e = parseScenario(text.substr(0, n), &s)) << n;
  }
}

TEST(ScenarioValidate, StructChecks) {
  Scenario s;
  EXPECT_NE(validateScenario(s).find("agents"), std::string::npos);
  ASSERT_EQ(makeFormation("circle", 4, 3.0, 1.0, AgentSpec{}, &s.agents), "");
  EXPECT_EQ(validateScenario(s), "");
  Scenario t = s;
  t.dynamic_obstacles.push_back(ObstacleSpec{0, Model{Static{Vec3(0, 0, 1)}, Vec3::Constant(0.2)}});
  EXPECT_NE(validateScenario(t).find("obstacles.dynamic[0]"), std::string::npos);
  t = s;
  t.static_obstacles.push_back(
      ObstacleSpec{1000, Model{UpDown{Vec3(0, 0, 1), 1, 2, 0}, Vec3::Constant(0.2)}});
  EXPECT_NE(validateScenario(t).find("obstacles.static[0]"), std::string::npos);
  t = s;
  t.agents[2].start.y() = std::nan("");
  EXPECT_NE(validateScenario(t).find("agents[2]"), std::string::npos);
  t = s;
  t.agents[1].id = 0;
  EXPECT_NE(validateScenario(t).find("agents[1] (id 0): duplicate id"), std::string::npos);
  t = s;
  t.agents[3].start = t.agents[0].start + Vec3(0.1, 0, 0);
  EXPECT_NE(validateScenario(t).find("agents[3] (id 3): start"), std::string::npos);
}

// The schema's ranges hold for structs too (no lines there: the message names the item).
TEST(ScenarioValidate, SchemaRangesOfStructs) {
  Scenario s;
  ASSERT_EQ(makeFormation("circle", 4, 3.0, 1.0, AgentSpec{}, &s.agents), "");
  const auto expectMessage = [](const Scenario& t, const std::string& needle) {
    const std::string e = validateScenario(t);
    EXPECT_NE(e.find(needle), std::string::npos) << e << "\nexpected: " << needle;
  };
  Scenario t = s;
  t.goal_radius = 0.0;
  expectMessage(t, "goal_radius must be finite and > 0 (got 0)");
  t = s;
  t.timeout = std::nan("");
  expectMessage(t, "timeout must be finite and > 0 (got nan)");
  t = s;
  t.octomap_resolution = 100.0;
  expectMessage(t, "obstacles.octomap_resolution must be finite and in [0.01, 10] (got 100)");
  t = s;
  t.agents[1].v_max = Vec3(1, -1, 1);
  expectMessage(t, "agents[1] (id 1): v_max must be finite and > 0 on every axis (got [1, -1, 1])");
  t = s;
  t.agents[2].id = -4;
  expectMessage(t, "agents[2] (id -4): id must be >= 0 (got -4)");
  t = s;
  t.dynamic_obstacles.push_back(
      ObstacleSpec{0, Model{Trefoil{0.0, 2.0, 0.0, Vec3(0, 0, 9)}, Vec3::Constant(0.4)}});
  expectMessage(t, "obstacles.dynamic[0] (id 0): scale must be finite and > 0 (got 0)");
  t = s;
  t.dynamic_obstacles.push_back(
      ObstacleSpec{0, Model{Trefoil{1.0, 0.0, 0.0, Vec3(0, 0, 9)}, Vec3::Constant(0.4)}});
  expectMessage(t, "obstacles.dynamic[0] (id 0): slower must be finite and != 0 (got 0)");
  t = s;
  t.static_obstacles.push_back(
      ObstacleSpec{1000, Model{Static{Vec3(9, 9, 2)}, Vec3(0.2, 0.0, 1.0)}});
  expectMessage(t, "obstacles.static[0] (id 1000): half_extent must be finite and > 0");
}

// The writer's layout (YAML::Emitter through the schema): block maps, one flow map per item,
// numbers in their shortest exact form, strings double-quoted.
TEST(ScenarioYaml, WrittenLayout) {
  Scenario s;
  s.name = "two";
  s.timeout = 12.5;
  AgentSpec a;
  a.start = Vec3(0, 0, 1);
  a.goal = Vec3(5, 0.1, 1);
  s.agents = {a};
  a.id = 3;
  a.start = Vec3(0, 2, 1);
  a.goal = Vec3(-5, 2, 1e-3);
  s.agents.push_back(a);
  s.static_obstacles.push_back(ObstacleSpec{1000, Model{Static{Vec3(2, 5, 2)}, Vec3(0.2, 0.2, 2)}});
  ASSERT_EQ(validateScenario(s), "");
  EXPECT_EQ(toYaml(s),
            "name: \"two\"\n"
            "seed: 1\n"
            "goal_radius: 0.15\n"
            "timeout: 12.5\n"
            "agents:\n"
            "  - {id: 0, start: [0, 0, 1], goal: [5, 0.1, 1], half_extent: [0.15, 0.15, 0.15], "
            "v_max: [1.7, 1.7, 1.7], a_max: [6.2, 6.2, 6.2]}\n"
            "  - {id: 3, start: [0, 2, 1], goal: [-5, 2, 0.001], half_extent: [0.15, 0.15, 0.15], "
            "v_max: [1.7, 1.7, 1.7], a_max: [6.2, 6.2, 6.2]}\n"
            "obstacles:\n"
            "  dynamic: []\n"
            "  static:\n"
            "    - {id: 1000, center: [2, 5, 2], half_extent: [0.2, 0.2, 2]}\n"
            "  octomap_resolution: 0.1\n"
            "workspace:\n"
            "  min: [-inf, -inf, -inf]\n"
            "  max: [inf, inf, inf]\n");
}

// Names and paths that YAML would otherwise read as something else come back as the same text.
TEST(ScenarioYaml, StringsRoundTrip) {
  for (const char* name : {"", "null", "~", "true", "123", "- a", "a: b", "#x", "[1, 2]", "'q'",
                           "line\nbreak", "tab\there", "quote \" and \\", "\x01ctl", "é ü 日本"}) {
    SCOPED_TRACE(name);
    Scenario s;
    s.name = name;
    ASSERT_EQ(makeFormation("circle", 2, 3.0, 1.0, AgentSpec{}, &s.agents), "");
    Scenario back;
    ASSERT_EQ(parseScenario(toYaml(s), &back), "") << toYaml(s);
    EXPECT_EQ(back.name, s.name) << toYaml(s);
  }
}

fs::path repoRoot() { return fs::path(std::string(__FILE__)).parent_path().parent_path(); }

// docs/scenarios.md carries the generated key table, so the documentation cannot drift from
// the reader.
TEST(ScenarioSchema, DocsCarryTheGeneratedTable) {
  std::ifstream in(repoRoot() / "docs" / "scenarios.md");
  ASSERT_TRUE(in.good());
  std::stringstream doc;
  doc << in.rdbuf();
  const std::string md = schemaMarkdown();
  EXPECT_NE(doc.str().find(md), std::string::npos)
      << "docs/scenarios.md does not contain the schema table; regenerate it with\n"
         "  build/scenario/mader-scenario --schema\nwhich prints:\n"
      << md;
}

TEST(ScenarioSchema, RowsComeFromTheTables) {
  const std::string md = schemaMarkdown();
  for (const char* row : {"| `goal_radius` | number, m | > 0 | 0.15 |",
                          "| `seed` | integer | in [0, 4294967295] | 1 |",
                          "| `formation.type` | name | `circle`, `square`, `sphere` | required |",
                          "| `formation.agents` | integer | in [1, 1000] | required |",
                          "| `agents[].id` | integer | >= 0 | its index |",
                          "| `agents[].v_max` | [x, y, z], m/s | > 0 | from `defaults` |",
                          "| `defaults.v_max` | [x, y, z], m/s | > 0 | 1.7 each |",
                          "| `obstacles.dynamic[].slower` | number, s/rad | != 0 | 1 | trefoil: ",
                          "| `obstacles.dynamic[].half_extent` | [x, y, z], m | > 0 | 0.4 each |",
                          "| `obstacles.static[].id` | integer | >= 0 | 1000 + its index |",
                          "| `obstacles.octomap` | string | not empty | none |",
                          "| `obstacles.octomap_resolution` | number, m | in [0.01, 10] | 0.1 |"}) {
    EXPECT_NE(md.find(row), std::string::npos) << row << "\n" << md;
  }
}

// ------------------------------------------------------------------------------------------
// Random obstacles

TEST(ScenarioRandom, DeterministicInSeed) {
  Scenario base;
  ASSERT_EQ(makeFormation("circle", 8, 4.0, 1.0, AgentSpec{}, &base.agents), "");
  Scenario a = base, b = base, c = base;
  addRandomObstacles(6, 5, 4.0, 123, &a);
  addRandomObstacles(6, 5, 4.0, 123, &b);
  addRandomObstacles(6, 5, 4.0, 124, &c);
  EXPECT_EQ(toYaml(a), toYaml(b));
  EXPECT_NE(toYaml(a), toYaml(c));
  expectSameScenario(a, b);
}

// The generator follows the documented formulas on std::mt19937_64, whose sequence the standard
// fixes (its 10000th value from the default seed), so scenarios are the same everywhere.
TEST(ScenarioRandom, FollowsTheDocumentedFormulas) {
  std::mt19937_64 g;
  g.discard(9999);
  EXPECT_EQ(g(), 9981545732273789042ull);
  Scenario s;
  addRandomObstacles(1, 1, 4.0, 1, &s);  // no agents: nothing to keep clear of
  ASSERT_EQ(s.dynamic_obstacles.size(), 1u);
  ASSERT_EQ(s.static_obstacles.size(), 1u);
  std::mt19937_64 r(1);
  const auto u = [&] { return static_cast<double>(r() >> 11) * 0x1.0p-53; };
  const double scale = 0.5 + 0.7 * u();
  const double slower = 1.5 + 1.5 * u();
  const double sign = u() < 0.5 ? -1.0 : 1.0;
  const double phi = 2.0 * kPi * u();
  const auto& tr = std::get<Trefoil>(s.dynamic_obstacles[0].model.motion);
  EXPECT_EQ(tr.scale, scale);
  EXPECT_EQ(tr.slower, sign * slower);
  EXPECT_EQ(tr.phi, phi);
  const double rho = 3.2 * std::sqrt(u());
  const double theta = 2.0 * kPi * u();
  EXPECT_NEAR(tr.offset.x(), rho * std::cos(theta), 1e-15);
  EXPECT_NEAR(tr.offset.y(), rho * std::sin(theta), 1e-15);
  EXPECT_EQ(tr.offset.z(), 0.5 + u());
}

// Dense sampling, independent of the generator's own check: every trefoil and up-down obstacle
// over two of its periods, every pillar, against every start and goal box. Pillars keep
// static_clearance (0.6 m from obstacles.random; 0.3 m, the default, from random groups).
void expectClear(const Scenario& s, double static_clearance = 0.6) {
  for (const ObstacleSpec& o : s.dynamic_obstacles) {
    const auto* tr = std::get_if<Trefoil>(&o.model.motion);
    const double period = tr != nullptr ? 2.0 * kPi * std::abs(tr->slower)
                                        : std::get<UpDown>(o.model.motion).period;
    const int n = 20000;
    for (int k = 0; k <= n; ++k) {
      const double t = 2.0 * period * k / n;
      const Vec3 p = o.model.position(t);
      for (const AgentSpec& a : s.agents) {
        // The promised clearance is 0.3 m less the sampling tolerance of 0.02 m.
        const Vec3 h = a.half_extent + Vec3::Constant(0.28 - 1e-9);
        ASSERT_FALSE(boxesOverlap(p, o.model.half_extent, a.start, h))
            << "obstacle " << o.id << " at t = " << t << " near the start of agent " << a.id;
        ASSERT_FALSE(boxesOverlap(p, o.model.half_extent, a.goal, h))
            << "obstacle " << o.id << " at t = " << t << " near the goal of agent " << a.id;
      }
    }
  }
  for (const ObstacleSpec& o : s.static_obstacles) {
    const Vec3 c = o.model.position(0.0);
    for (const AgentSpec& a : s.agents) {
      const Vec3 h = a.half_extent + Vec3::Constant(static_clearance - 1e-9);
      EXPECT_FALSE(boxesOverlap(c, o.model.half_extent, a.start, h)) << o.id << " " << a.id;
      EXPECT_FALSE(boxesOverlap(c, o.model.half_extent, a.goal, h)) << o.id << " " << a.id;
    }
  }
}

TEST(ScenarioRandom, ClearOfStartsAndGoalsForAllTime) {
  const int count = testCount(6);
  const char* kinds[] = {"circle", "square", "sphere"};
  for (int c = 0; c < count; ++c) {
    const unsigned seed = testSeed() + static_cast<unsigned>(c);
    Scenario s;
    const std::string kind = kinds[c % 3];
    const int n = kind == "square" ? 8 : 6 + c % 5;
    const double radius = 4.0 + (c % 4);
    ASSERT_EQ(makeFormation(kind, n, radius, 1.0, AgentSpec{}, &s.agents), "");
    addRandomObstacles(8, 8, radius, seed, &s);
    SCOPED_TRACE(kind + " seed " + std::to_string(seed));
    EXPECT_EQ(s.dynamic_obstacles.size(), 8u);
    EXPECT_EQ(s.static_obstacles.size(), 8u);
    EXPECT_EQ(validateScenario(s), "");
    for (size_t i = 0; i < s.dynamic_obstacles.size(); ++i) {
      const ObstacleSpec& o = s.dynamic_obstacles[i];
      EXPECT_EQ(o.id, static_cast<int>(i));
      const auto& tr = std::get<Trefoil>(o.model.motion);
      EXPECT_EQ(o.model.half_extent, Vec3::Constant(0.4));
      EXPECT_GE(tr.scale, 0.5);
      EXPECT_LE(tr.scale, 1.2);
      EXPECT_GE(std::abs(tr.slower), 1.5);
      EXPECT_LE(std::abs(tr.slower), 3.0);
      EXPECT_LE(tr.offset.head<2>().norm(), 0.8 * radius);
    }
    for (size_t i = 0; i < s.static_obstacles.size(); ++i) {
      const ObstacleSpec& o = s.static_obstacles[i];
      EXPECT_EQ(o.id, kFirstStaticId + static_cast<int>(i));
      EXPECT_EQ(o.model.half_extent, Vec3(0.2, 0.2, 2.0));
      EXPECT_EQ(o.model.position(0.0).z(), 2.0);
      EXPECT_LE(o.model.position(0.0).head<2>().norm(), 0.8 * radius);
    }
    expectClear(s);
  }
}

TEST(ScenarioRandom, IdsSkipTakenOnesAndBadArgumentsAddNothing) {
  Scenario s;
  ASSERT_EQ(makeFormation("circle", 4, 6.0, 1.0, AgentSpec{}, &s.agents), "");
  takeObstacleIds1And1000(&s);
  addRandomObstacles(2, 2, 6.0, 5, &s);
  ASSERT_NO_FATAL_FAILURE(expectAddedIdsSkipTheTakenOnes(s));
  EXPECT_EQ(validateScenario(s), "");

  const std::string before = toYaml(s);
  addRandomObstacles(-1, 2, 6.0, 5, &s);
  addRandomObstacles(2, -1, 6.0, 5, &s);
  addRandomObstacles(2, 2, 0.0, 5, &s);
  addRandomObstacles(2, 2, std::nan(""), 5, &s);
  addRandomObstacles(2, 2, 6.0, 5, nullptr);
  EXPECT_EQ(toYaml(s), before);
}

TEST(ScenarioRandom, ParsedRandomSectionUsesTheSeed) {
  const std::string a =
      "seed: 7\nformation: {type: circle, agents: 8, radius: 4}\n"
      "obstacles:\n  random: {dynamic: 4, pillars: 4, radius: 4}\n";
  Scenario s1, s2;
  ASSERT_EQ(parseScenario(a, &s1), "");
  Scenario expected;
  ASSERT_EQ(makeFormation("circle", 8, 4.0, 1.0, AgentSpec{}, &expected.agents), "");
  addRandomObstacles(4, 4, 4.0, 7, &expected);
  expected.seed = 7;
  expectSameScenario(s1, expected);
  std::string b = a;
  b.replace(b.find("seed: 7"), 7, "seed: 8");
  ASSERT_EQ(parseScenario(b, &s2), "");
  EXPECT_NE(toYaml(s1).substr(toYaml(s1).find("obstacles")),
            toYaml(s2).substr(toYaml(s2).find("obstacles")));
}

// ------------------------------------------------------------------------------------------
// Files

TEST(ScenarioFiles, ShippedScenariosLoadAndValidate) {
  const fs::path dir = scenarioFolder();
  ASSERT_TRUE(fs::is_directory(dir)) << dir;
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() == ".yaml") files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  EXPECT_GE(files.size(), 18u);
  std::set<std::string> names;
  for (const fs::path& f : files) {
    SCOPED_TRACE(f.string());
    Scenario s;
    ASSERT_EQ(loadScenario(f.string(), &s), "");
    EXPECT_EQ(validateScenario(s), "");
    EXPECT_EQ(s.name, f.stem().string());
    names.insert(s.name);
    // The explicit trefoils of circle4 are clear too; the paper worlds' groups keep 0.3 m.
    expectClear(s, f.stem().string().rfind("paper_", 0) == 0 ? 0.3 : 0.6);
    Scenario back;
    ASSERT_EQ(parseScenario(toYaml(s), &back), "");
    expectSameScenario(s, back);
  }
  for (const char* n :
       {"circle4", "circle10", "circle10_obstacles", "square8", "sphere8", "demo", "forest",
        "paper_circle8", "paper_circle16", "paper_circle32", "paper_sphere8", "paper_sphere16",
        "paper_sphere32", "paper_corridor50", "paper_corridor100", "paper_corridor150",
        "paper_corridor200", "paper_corridor250"}) {
    EXPECT_EQ(names.count(n), 1u) << n;
  }
}

TEST(ScenarioFiles, ShippedScenarioContents) {
  const auto load = [](const char* name) {
    Scenario s;
    EXPECT_EQ(loadScenario((scenarioFolder() / (std::string(name) + ".yaml")).string(), &s), "");
    return s;
  };
  const Scenario square = load("square8");
  ASSERT_EQ(square.agents.size(), 8u);
  for (const AgentSpec& a : square.agents) {
    EXPECT_EQ(a.half_extent, Vec3::Constant(0.15));
    EXPECT_EQ(a.v_max, Vec3::Constant(1.7));
    EXPECT_EQ(a.a_max, Vec3::Constant(6.2));
  }
  const Scenario c4 = load("circle4");
  EXPECT_EQ(c4.agents.size(), 4u);
  EXPECT_EQ(c4.dynamic_obstacles.size(), 2u);
  const Scenario c10 = load("circle10");
  EXPECT_EQ(c10.agents.size(), 10u);
  EXPECT_NEAR(c10.agents[0].start.norm(), std::hypot(10.0, 1.0), 1e-12);
  EXPECT_EQ(load("circle10_obstacles").dynamic_obstacles.size(), 10u);
  EXPECT_EQ(load("sphere8").agents.size(), 8u);
  const Scenario demo = load("demo");
  EXPECT_EQ(demo.agents.size(), 8u);
  EXPECT_EQ(demo.dynamic_obstacles.size(), 4u);
  EXPECT_EQ(demo.static_obstacles.size(), 4u);
  const Scenario forest = load("forest");
  EXPECT_EQ(forest.agents.size(), 6u);
  EXPECT_EQ(forest.dynamic_obstacles.size(), 3u);
  EXPECT_EQ(forest.static_obstacles.size(), 12u);
}

class ScenarioTempDir : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("mader_scenario_test_" +
            std::to_string(::testing::UnitTest::GetInstance()->random_seed()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "maps");
  }
  void TearDown() override { fs::remove_all(dir_); }
  void write(const fs::path& p, const std::string& text) {
    std::ofstream out(p, std::ios::binary);
    out << text;
  }
  fs::path dir_;
};

TEST_F(ScenarioTempDir, OctomapIsResolvedAgainstTheFilesFolder) {
  write(dir_ / "maps" / "forest.bt", "not really an octomap");
  write(dir_ / "s.yaml", std::string(kFormation) + "obstacles: {octomap: maps/forest.bt}\n");
  Scenario s;
  ASSERT_EQ(loadScenario((dir_ / "s.yaml").string(), &s), "");
  EXPECT_EQ(s.name, "s");  // no `name`: the file's stem
  EXPECT_TRUE(fs::path(s.octomap_file).is_absolute());
  EXPECT_TRUE(fs::equivalent(s.octomap_file, dir_ / "maps" / "forest.bt"));
  // Written back and loaded from elsewhere, the absolute path still points at the map.
  fs::create_directories(dir_ / "other");
  write(dir_ / "other" / "t.yaml", toYaml(s));
  Scenario t;
  ASSERT_EQ(loadScenario((dir_ / "other" / "t.yaml").string(), &t), "");
  EXPECT_EQ(t.octomap_file, s.octomap_file);
  EXPECT_EQ(t.name, "s");

  write(dir_ / "missing.yaml", std::string(kFormation) + "obstacles: {octomap: nowhere.bt}\n");
  const std::string e = loadScenario((dir_ / "missing.yaml").string(), &s);
  EXPECT_NE(e.find("obstacles.octomap"), std::string::npos) << e;
  EXPECT_NE(e.find("line 2"), std::string::npos) << e;
}

// Errors do not repeat the path (callers prefix it); they name the field and the line.
TEST_F(ScenarioTempDir, FileErrorsNameFieldAndLine) {
  write(dir_ / "typo.yaml", std::string(kFormation) + "\n\ntimeoutt: 3\n");
  Scenario s;
  const std::string e = loadScenario((dir_ / "typo.yaml").string(), &s);
  EXPECT_NE(e.find("timeoutt (line 4)"), std::string::npos) << e;
  const std::string m = loadScenario((dir_ / "absent.yaml").string(), &s);
  EXPECT_NE(m.find("cannot open"), std::string::npos) << m;
}

}  // namespace
}  // namespace mader::scenario
