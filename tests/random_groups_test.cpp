// Random groups (obstacles.random_groups, addRandomGroups): the drawn obstacles follow their
// group's distribution (counts per kind, centres in their regions, sizes, motion parameters),
// stay clear of every start and goal over their whole motion, are deterministic in the seed and
// follow the documented formulas; bad groups are errors that name the key and line; and the
// shipped paper worlds (launch-scripts/scenarios/paper_*.yaml) have the paper's counts and
// distributions. Randomized cases take MADER_TEST_SEED and MADER_TEST_COUNT from the
// environment.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "mader_scenario/scenario.hpp"
#include "scenario_util.hpp"
#include "test_util.hpp"

namespace mader::scenario {
namespace {

using sim::Static;
using sim::Trefoil;
using sim::UpDown;
using test::boxesOverlap;
using test::expectAddedIdsSkipTheTakenOnes;
using test::expectError;
using test::kPi;
using test::scenarioFolder;
using test::takeObstacleIds1And1000;
using test::testCount;
using test::testSeed;

bool inRegion(const Vec3& c, const RandomGroup& g) {
  return (c.array() >= g.region_min.array()).all() && (c.array() <= g.region_max.array()).all();
}

// `count` obstacles of `kind` with half-extent `half`, centred in [lo, hi].
RandomGroup group(RandomKind kind, int count, const Vec3& lo, const Vec3& hi, const Vec3& half) {
  RandomGroup g;
  g.kind = kind;
  g.count = count;
  g.region_min = lo;
  g.region_max = hi;
  g.half_extent = half;
  return g;
}
RandomGroup trefoilGroup(int count) {
  RandomGroup g =
      group(RandomKind::kTrefoil, count, Vec3(-6, -6, 1), Vec3(6, 6, 13), Vec3::Constant(0.3));
  g.scale = 1.0;
  g.slower = 1.2;
  return g;
}
RandomGroup pillarGroup(int count) {
  return group(RandomKind::kPillar, count, Vec3(-7, -7, 1), Vec3(7, 7, 13), Vec3(0.2, 0.2, 3.0));
}
RandomGroup barGroup(int count) {
  RandomGroup g =
      group(RandomKind::kUpDown, count, Vec3(-7, -7, 4), Vec3(7, 7, 10), Vec3(0.2, 2.0, 0.2));
  g.amplitude = 2.0;
  g.slower = 1.0;
  return g;
}

// Dense sampling over two periods, independent of the generator's checks: no obstacle box comes
// within `clearance` (less 1e-9) of a start or goal box.
void expectClearOverMotion(const Scenario& s, double clearance) {
  const auto sample = [&](const ObstacleSpec& o, double period) {
    const int n = 20000;
    for (int k = 0; k <= n; ++k) {
      const double t = 2.0 * period * k / n;
      const Vec3 p = o.model.position(t);
      for (const AgentSpec& a : s.agents) {
        const Vec3 h = a.half_extent + Vec3::Constant(clearance - 1e-9);
        ASSERT_FALSE(boxesOverlap(p, o.model.half_extent, a.start, h))
            << "obstacle " << o.id << " at t = " << t << " near the start of agent " << a.id;
        ASSERT_FALSE(boxesOverlap(p, o.model.half_extent, a.goal, h))
            << "obstacle " << o.id << " at t = " << t << " near the goal of agent " << a.id;
      }
    }
  };
  for (const ObstacleSpec& o : s.dynamic_obstacles) {
    if (const auto* tr = std::get_if<Trefoil>(&o.model.motion)) {
      sample(o, 2.0 * kPi * std::abs(tr->slower));
    } else {
      sample(o, std::get<UpDown>(o.model.motion).period);
    }
  }
  for (const ObstacleSpec& o : s.static_obstacles) sample(o, 1.0);
}

// Checks every obstacle of s against the groups that drew it, in order: kind, count, id,
// centre in the region, size and motion parameters.
void expectFollowsGroups(const Scenario& s, const std::vector<RandomGroup>& groups) {
  size_t d = 0, st = 0;
  for (size_t gi = 0; gi < groups.size(); ++gi) {
    const RandomGroup& g = groups[gi];
    SCOPED_TRACE("group " + std::to_string(gi));
    for (int i = 0; i < g.count; ++i) {
      if (g.kind == RandomKind::kPillar) {
        ASSERT_LT(st, s.static_obstacles.size());
        const ObstacleSpec& o = s.static_obstacles[st];
        EXPECT_EQ(o.id, kFirstStaticId + static_cast<int>(st));
        ++st;
        ASSERT_TRUE(std::holds_alternative<Static>(o.model.motion));
        EXPECT_TRUE(inRegion(std::get<Static>(o.model.motion).center, g));
        EXPECT_EQ(o.model.half_extent, g.half_extent);
        continue;
      }
      ASSERT_LT(d, s.dynamic_obstacles.size());
      const ObstacleSpec& o = s.dynamic_obstacles[d];
      EXPECT_EQ(o.id, static_cast<int>(d));
      ++d;
      EXPECT_EQ(o.model.half_extent, g.half_extent);
      if (g.kind == RandomKind::kTrefoil) {
        ASSERT_TRUE(std::holds_alternative<Trefoil>(o.model.motion));
        const auto& tr = std::get<Trefoil>(o.model.motion);
        EXPECT_TRUE(inRegion(tr.offset, g)) << tr.offset.transpose();
        EXPECT_EQ(tr.scale, g.scale);
        EXPECT_EQ(tr.slower, g.slower);
        EXPECT_GE(tr.phi, -2.0 * kPi);
        EXPECT_LE(tr.phi, 2.0 * kPi);
      } else {
        ASSERT_TRUE(std::holds_alternative<UpDown>(o.model.motion));
        const auto& ud = std::get<UpDown>(o.model.motion);
        EXPECT_TRUE(inRegion(ud.center, g)) << ud.center.transpose();
        EXPECT_EQ(ud.amplitude, g.amplitude);
        EXPECT_DOUBLE_EQ(ud.period, 2.0 * kPi * g.slower);
        // phase = phi + pi with phi in [-2 pi, 2 pi].
        EXPECT_GE(ud.phase, -kPi - 1e-12);
        EXPECT_LE(ud.phase, 3.0 * kPi + 1e-12);
      }
    }
  }
  EXPECT_EQ(d, s.dynamic_obstacles.size());
  EXPECT_EQ(st, s.static_obstacles.size());
}

// ------------------------------------------------------------------------------------------
// The generator

TEST(RandomGroups, FollowTheirDistributionsAndStayClear) {
  const int count = testCount(4);
  for (int c = 0; c < count; ++c) {
    const unsigned seed = testSeed() + static_cast<unsigned>(c);
    SCOPED_TRACE("seed " + std::to_string(seed));
    Scenario s;
    // A small circle inside the obstacle volume, so that candidates are redrawn.
    ASSERT_EQ(makeFormation("circle", 6 + c % 3, 5.0 + c % 3, 7.0, AgentSpec{}, &s.agents), "");
    const std::vector<RandomGroup> groups = {trefoilGroup(20), pillarGroup(10), barGroup(10)};
    const std::vector<int> placed = addRandomGroups(groups, seed, &s);
    ASSERT_EQ(placed, (std::vector<int>{20, 10, 10}));
    EXPECT_EQ(s.dynamic_obstacles.size(), 30u);
    EXPECT_EQ(s.static_obstacles.size(), 10u);
    expectFollowsGroups(s, groups);
    EXPECT_EQ(validateScenario(s), "");
    expectClearOverMotion(s, 0.3);
  }
}

TEST(RandomGroups, TheClearanceIsPerGroup) {
  Scenario s;
  ASSERT_EQ(makeFormation("circle", 8, 4.0, 7.0, AgentSpec{}, &s.agents), "");
  std::vector<RandomGroup> groups = {trefoilGroup(10), pillarGroup(10), barGroup(10)};
  for (RandomGroup& g : groups) g.clearance = 1.0;
  ASSERT_EQ(addRandomGroups(groups, 3, &s), (std::vector<int>{10, 10, 10}));
  expectClearOverMotion(s, 1.0);
}

// The reference's "wave in z", z = -A sin(t / k + phi) + z0, is the drawn UpDown.
TEST(RandomGroups, UpDownIsTheWaveInZ) {
  Scenario s;
  RandomGroup g = barGroup(5);
  g.amplitude = 1.5;
  g.slower = 0.7;
  ASSERT_EQ(addRandomGroups({g}, 11, &s), std::vector<int>{5});
  std::mt19937_64 r(11);
  const auto u = [&] { return static_cast<double>(r() >> 11) * 0x1.0p-53; };
  for (const ObstacleSpec& o : s.dynamic_obstacles) {
    Vec3 c;
    for (int k = 0; k < 3; ++k) c[k] = g.region_min[k] + (g.region_max[k] - g.region_min[k]) * u();
    const double phi = -2.0 * kPi + 4.0 * kPi * u();
    for (double t : {0.0, 0.3, 1.7, 12.25, 100.0}) {
      const Vec3 p = o.model.position(t);
      EXPECT_NEAR(p.x(), c.x(), 1e-12);
      EXPECT_NEAR(p.y(), c.y(), 1e-12);
      EXPECT_NEAR(p.z(), -g.amplitude * std::sin(t / g.slower + phi) + c.z(), 1e-9) << t;
    }
  }
}

// The draws follow the documented formulas on std::mt19937_64: per candidate x, y, z of the
// centre, then phi of the moving kinds; one generator for all groups, in order.
TEST(RandomGroups, FollowTheDocumentedFormulas) {
  Scenario s;  // no agents: nothing to keep clear of, every candidate is taken
  const std::vector<RandomGroup> groups = {trefoilGroup(2), pillarGroup(1), barGroup(1)};
  ASSERT_EQ(addRandomGroups(groups, 5, &s), (std::vector<int>{2, 1, 1}));
  std::mt19937_64 r(5);
  const auto u = [&] { return static_cast<double>(r() >> 11) * 0x1.0p-53; };
  const auto centre = [&](const RandomGroup& g) {
    Vec3 c;
    for (int k = 0; k < 3; ++k) c[k] = g.region_min[k] + (g.region_max[k] - g.region_min[k]) * u();
    return c;
  };
  for (int i = 0; i < 2; ++i) {
    const auto& tr = std::get<Trefoil>(s.dynamic_obstacles[static_cast<size_t>(i)].model.motion);
    EXPECT_EQ(tr.offset, centre(groups[0]));
    EXPECT_EQ(tr.phi, -2.0 * kPi + 4.0 * kPi * u());
  }
  EXPECT_EQ(std::get<Static>(s.static_obstacles[0].model.motion).center, centre(groups[1]));
  const auto& ud = std::get<UpDown>(s.dynamic_obstacles[2].model.motion);
  EXPECT_EQ(ud.center, centre(groups[2]));
  EXPECT_EQ(ud.phase, -2.0 * kPi + 4.0 * kPi * u() + kPi);
  EXPECT_EQ(ud.period, 2.0 * kPi * groups[2].slower);
}

TEST(RandomGroups, DeterministicInSeed) {
  Scenario base;
  ASSERT_EQ(makeFormation("circle", 8, 6.0, 7.0, AgentSpec{}, &base.agents), "");
  const std::vector<RandomGroup> groups = {trefoilGroup(15), pillarGroup(8), barGroup(8)};
  Scenario a = base, b = base, c = base;
  addRandomGroups(groups, 42, &a);
  addRandomGroups(groups, 42, &b);
  addRandomGroups(groups, 43, &c);
  EXPECT_EQ(toYaml(a), toYaml(b));
  EXPECT_NE(toYaml(a), toYaml(c));
  ASSERT_EQ(a.dynamic_obstacles.size(), c.dynamic_obstacles.size());
  int differ = 0;
  for (size_t i = 0; i < a.dynamic_obstacles.size(); ++i) {
    differ +=
        a.dynamic_obstacles[i].model.position(0.0) != c.dynamic_obstacles[i].model.position(0.0);
  }
  EXPECT_EQ(differ, static_cast<int>(a.dynamic_obstacles.size()));
}

TEST(RandomGroups, ADegenerateAxisIsFixed) {
  Scenario s;
  RandomGroup g = barGroup(20);
  g.region_min.z() = g.region_max.z() = 2.0;
  ASSERT_EQ(addRandomGroups({g}, 9, &s), std::vector<int>{20});
  for (const ObstacleSpec& o : s.dynamic_obstacles) {
    EXPECT_EQ(std::get<UpDown>(o.model.motion).center.z(), 2.0);
  }
}

TEST(RandomGroups, IdsSkipTakenOnes) {
  Scenario s;
  takeObstacleIds1And1000(&s);
  ASSERT_EQ(addRandomGroups({trefoilGroup(2), pillarGroup(2)}, 1, &s), (std::vector<int>{2, 2}));
  expectAddedIdsSkipTheTakenOnes(s);
}

// An agent in the middle of a region that every candidate covers: the draws run out, the
// group stops short and the later groups place nothing.
TEST(RandomGroups, StopShortWhenNothingIsClear) {
  Scenario s;
  AgentSpec a;
  a.start = Vec3(0, 0, 1);
  a.goal = Vec3(0, 0, 2);
  s.agents = {a};
  RandomGroup wall = pillarGroup(3);
  wall.region_min = Vec3(-0.1, -0.1, 1.0);
  wall.region_max = Vec3(0.1, 0.1, 1.0);
  const std::vector<int> placed = addRandomGroups({trefoilGroup(1), wall, barGroup(1)}, 1, &s);
  ASSERT_EQ(placed, (std::vector<int>{1, 0, 0}));
  EXPECT_EQ(s.dynamic_obstacles.size(), 1u);
  EXPECT_TRUE(s.static_obstacles.empty());
}

TEST(RandomGroups, InvalidGroupsAreNamedAndPlaceNothing) {
  const auto expectInvalid = [](RandomGroup g, const char* needle) {
    const std::string e = validateRandomGroup(g);
    EXPECT_NE(e.find(needle), std::string::npos) << "message: '" << e << "', expected " << needle;
    Scenario s;
    EXPECT_EQ(addRandomGroups({g}, 1, &s), std::vector<int>{0});
    EXPECT_TRUE(s.dynamic_obstacles.empty() && s.static_obstacles.empty());
  };
  EXPECT_EQ(validateRandomGroup(trefoilGroup(3)), "");
  RandomGroup g = trefoilGroup(3);
  g.count = -1;
  expectInvalid(g, "count");
  g = trefoilGroup(kMaxObstacles + 1);
  expectInvalid(g, "count");
  g = trefoilGroup(3);
  g.region_max.y() = -7.0;
  expectInvalid(g, "region: min");
  g = trefoilGroup(3);
  g.region_min.x() = std::nan("");
  expectInvalid(g, "region");
  g = trefoilGroup(3);
  g.half_extent.z() = 0.0;
  expectInvalid(g, "half_extent");
  g = trefoilGroup(3);
  g.scale = 0.0;
  expectInvalid(g, "scale");
  g = trefoilGroup(3);
  g.slower = -1.0;
  expectInvalid(g, "slower");
  g = barGroup(3);
  g.amplitude = -0.5;
  expectInvalid(g, "amplitude");
  g = barGroup(3);
  g.clearance = std::numeric_limits<double>::infinity();
  expectInvalid(g, "clearance");
  g = trefoilGroup(3);
  g.kind = static_cast<RandomKind>(7);
  expectInvalid(g, "kind");
  EXPECT_EQ(addRandomGroups({trefoilGroup(1)}, 1, nullptr), std::vector<int>{0});
}

// ------------------------------------------------------------------------------------------
// The YAML section

const char* kAgents = "formation: {type: circle, agents: 4, radius: 14, z: 7}\n";

TEST(RandomGroupsYaml, ParsedGroupsUseTheSeed) {
  const std::string text = std::string("seed: 7\n") + kAgents +
                           "obstacles:\n"
                           "  random_groups:\n"
                           "    - {kind: trefoil, count: 5, region: {min: [-6, -6, 1], max: [6, 6, "
                           "13]}, half_extent: [0.3, 0.3, 0.3], scale: 1.0, slower: 1.2}\n"
                           "    - {kind: pillar, count: 4, region: {min: [-7, -7, 1], max: [7, 7, "
                           "13]}, half_extent: [0.2, 0.2, 3]}\n"
                           "    - kind: updown\n"
                           "      count: 3\n"
                           "      region: {min: [-7, -7, 4], max: [7, 7, 10]}\n"
                           "      half_extent: [0.2, 2, 0.2]\n"
                           "      amplitude: 2\n"
                           "      slower: 1\n";
  Scenario s;
  ASSERT_EQ(parseScenario(text, &s), "");
  Scenario expected;
  ASSERT_EQ(makeFormation("circle", 4, 14.0, 7.0, AgentSpec{}, &expected.agents), "");
  const std::vector<RandomGroup> groups = {trefoilGroup(5), pillarGroup(4), barGroup(3)};
  ASSERT_EQ(addRandomGroups(groups, 7, &expected), (std::vector<int>{5, 4, 3}));
  expectFollowsGroups(s, groups);
  expected.seed = 7;
  expected.name = s.name;
  expected.workspace = s.workspace;
  EXPECT_EQ(toYaml(s), toYaml(expected));
  // The written scenario (explicit obstacles) reads back to the same.
  Scenario back;
  ASSERT_EQ(parseScenario(toYaml(s), &back), "");
  EXPECT_EQ(toYaml(back), toYaml(s));

  std::string other = text;
  other.replace(other.find("seed: 7"), 7, "seed: 8");
  Scenario t;
  ASSERT_EQ(parseScenario(other, &t), "");
  EXPECT_NE(toYaml(t).substr(toYaml(t).find("obstacles")),
            toYaml(s).substr(toYaml(s).find("obstacles")));
}

TEST(RandomGroupsYaml, DefaultsOfTheOptionalKeys) {
  Scenario s;
  ASSERT_EQ(parseScenario(std::string(kAgents) +
                              "obstacles:\n  random_groups:\n    - {kind: updown, count: 1, "
                              "region: {min: [0, 0, 3], max: [0, 0, 3]}, half_extent: [1, 1, 1]}\n",
                          &s),
            "");
  ASSERT_EQ(s.dynamic_obstacles.size(), 1u);
  const auto& ud = std::get<UpDown>(s.dynamic_obstacles[0].model.motion);
  EXPECT_EQ(ud.center, Vec3(0, 0, 3));
  EXPECT_EQ(ud.amplitude, 1.0);
  EXPECT_EQ(ud.period, 2.0 * kPi);
}

TEST(RandomGroupsYaml, ErrorsNameTheKeyAndLine) {
  const std::string head = std::string(kAgents) + "obstacles:\n  random_groups:\n";
  const std::string region = "region: {min: [-6, -6, 1], max: [6, 6, 13]}";
  // A key of another kind is unknown.
  expectError(head + "    - {kind: pillar, count: 1, " + region +
                  ", half_extent: [0.2, 0.2, 3], scale: 2}\n",
              {"obstacles.random_groups[0].scale", "line 4", "unknown key"});
  expectError(head + "    - {kind: trefoil, count: 1, " + region +
                  ", half_extent: [0.2, 0.2, 3], amplitude: 2}\n",
              {"obstacles.random_groups[0].amplitude", "line 4", "unknown key"});
  expectError(head + "    - {kind: trefoil, count: 1, " + region +
                  ", half_extent: [0.2, 0.2, 3], colour: red}\n",
              {"obstacles.random_groups[0].colour", "unknown key"});
  expectError(head + "    - {kind: box, count: 1, " + region + ", half_extent: [1, 1, 1]}\n",
              {"obstacles.random_groups[0].kind", "line 4", "trefoil, pillar or updown"});
  expectError(head + "    - {count: 1, " + region + ", half_extent: [1, 1, 1]}\n",
              {"obstacles.random_groups[0].kind", "missing"});
  expectError(head + "    - {kind: trefoil, " + region + ", half_extent: [1, 1, 1]}\n",
              {"obstacles.random_groups[0].count", "missing"});
  expectError(head + "    - {kind: trefoil, count: 1, half_extent: [1, 1, 1]}\n",
              {"obstacles.random_groups[0].region", "missing"});
  expectError(head + "    - {kind: trefoil, count: 1, " + region + "}\n",
              {"obstacles.random_groups[0].half_extent", "missing"});
  expectError(head +
                  "    - {kind: trefoil, count: 1, region: {min: [0, 0, 1]}, half_extent: [1, "
                  "1, 1]}\n",
              {"obstacles.random_groups[0].region.max", "missing"});
  expectError(head +
                  "    - {kind: trefoil, count: 1, region: {min: [0, 0, 1], max: [1, 1, 1], "
                  "mid: [0, 0, 0]}, half_extent: [1, 1, 1]}\n",
              {"obstacles.random_groups[0].region.mid", "unknown key"});
  expectError(head +
                  "    - {kind: trefoil, count: 1, half_extent: [1, 1, 1],\n"
                  "       region: {min: [0, 0, 1], max: [1, -1, 2]}}\n",
              {"obstacles.random_groups[0].region", "line 5", "min [0, 0, 1] must be <= max"});
  expectError(head +
                  "    - {kind: trefoil, count: 1, region: {min: [0, 0], max: [1, 1, 1]}, "
                  "half_extent: [1, 1, 1]}\n",
              {"obstacles.random_groups[0].region.min", "exactly 3 numbers"});
  expectError(head + "    - {kind: trefoil, count: -1, " + region + ", half_extent: [1, 1, 1]}\n",
              {"obstacles.random_groups[0].count", "line 4", "in [0, 10000]"});
  expectError(
      head + "    - {kind: trefoil, count: 10001, " + region + ", half_extent: [1, 1, 1]}\n",
      {"obstacles.random_groups[0].count", "in [0, 10000]"});
  expectError(head + "    - {kind: trefoil, count: 2.5, " + region + ", half_extent: [1, 1, 1]}\n",
              {"obstacles.random_groups[0].count", "integer"});
  expectError(head + "    - {kind: trefoil, count: 1, " + region + ", half_extent: [1, 0, 1]}\n",
              {"obstacles.random_groups[0].half_extent", "> 0"});
  expectError(
      head + "    - {kind: trefoil, count: 1, " + region + ", half_extent: [1, 1, 1], slower: 0}\n",
      {"obstacles.random_groups[0].slower", "> 0"});
  expectError(
      head + "    - {kind: trefoil, count: 1, " + region + ", half_extent: [1, 1, 1], scale: -1}\n",
      {"obstacles.random_groups[0].scale", "> 0"});
  expectError(head + "    - {kind: updown, count: 1, " + region +
                  ", half_extent: [1, 1, 1], amplitude: -1}\n",
              {"obstacles.random_groups[0].amplitude", ">= 0"});
  expectError(head + "    - {kind: pillar, count: 1, " + region +
                  ", half_extent: [1, 1, 1], clearance: -0.1}\n",
              {"obstacles.random_groups[0].clearance", ">= 0"});
  expectError(head + "    - {kind: pillar, count: 1, " + region +
                  ", half_extent: [1, 1, 1], clearance: .inf}\n",
              {"obstacles.random_groups[0].clearance", "finite"});
  expectError(std::string(kAgents) + "obstacles:\n  random_groups: {kind: trefoil}\n",
              {"obstacles.random_groups", "line 3", "expected a list"});
  // In all at most 10000 obstacles.
  expectError(head + "    - {kind: pillar, count: 6000, " + region +
                  ", half_extent: [0.1, 0.1, 0.1]}\n" + "    - {kind: pillar, count: 6000, " +
                  region + ", half_extent: [0.1, 0.1, 0.1]}\n",
              {"obstacles.random_groups", "line 3", "10000"});
  // Not with the disc form.
  expectError(
      std::string(kAgents) + "obstacles:\n  random: {dynamic: 1, radius: 3}\n  random_groups: []\n",
      {"obstacles", "at most one of random (line 3) and random_groups (line 4)"});
  // Draws that run out.
  expectError(std::string("formation: {type: circle, agents: 4, radius: 1}\n") +
                  "obstacles:\n  random_groups:\n"
                  "    - {kind: pillar, count: 1, region: {min: [0, 0, 1], max: [0, 0, 1]},\n"
                  "       half_extent: [2, 2, 2]}\n",
              {"obstacles.random_groups[0].count", "line 4", "placed only 0 of 1"});
}

// ------------------------------------------------------------------------------------------
// The paper's worlds

Scenario load(const std::string& name) {
  Scenario s;
  EXPECT_EQ(loadScenario((scenarioFolder() / (name + ".yaml")).string(), &s), "") << name;
  EXPECT_EQ(validateScenario(s), "") << name;
  return s;
}

// The box every position of an obstacle drawn from g can reach, its own box included: the
// region grown by the motion's reach and the half-extent.
Box support(const RandomGroup& g) {
  Vec3 reach = Vec3::Zero();
  if (g.kind == RandomKind::kTrefoil) reach = Vec3(3.0 * g.scale, 3.0 * g.scale, g.scale);
  if (g.kind == RandomKind::kUpDown) reach = Vec3(0.0, 0.0, g.amplitude);
  const Vec3 c = 0.5 * (g.region_min + g.region_max);
  return Box{c, 0.5 * (g.region_max - g.region_min) + reach + g.half_extent};
}

void expectEveryAgentClearOf(const Scenario& s, const std::vector<RandomGroup>& groups) {
  for (const RandomGroup& g : groups) {
    const Box b = support(g);
    for (const AgentSpec& a : s.agents) {
      const Vec3 h = a.half_extent + Vec3::Constant(g.clearance);
      EXPECT_FALSE(boxesOverlap(b.center, b.half_extent, a.start, h)) << a.id;
      EXPECT_FALSE(boxesOverlap(b.center, b.half_extent, a.goal, h)) << a.id;
    }
  }
}

void expectInsideWorkspace(const Scenario& s) {
  for (const AgentSpec& a : s.agents) {
    EXPECT_TRUE(s.workspace.containsBox(a.start, a.half_extent)) << a.id;
    EXPECT_TRUE(s.workspace.containsBox(a.goal, a.half_extent)) << a.id;
  }
}

// The forest generator of the paper at n obstacles: half trefoils, the other half vertical
// poles (the first ceil(n/4) of them, rounded as the generator does) and horizontal bars; the
// volume raised by `lift`.
std::vector<RandomGroup> forest(int n, double lift) {
  const int dynamic = n / 2, rest = n - dynamic;
  int vertical = 0;
  for (int i = 0; i < rest; ++i) vertical += i < 0.5 * rest;
  RandomGroup t = trefoilGroup(dynamic), p = pillarGroup(vertical), b = barGroup(rest - vertical);
  for (RandomGroup* g : {&t, &p, &b}) {
    g->region_min.z() += lift - 7.0;
    g->region_max.z() += lift - 7.0;
  }
  return {t, p, b};
}

TEST(PaperWorlds, Circle) {
  for (int n : {8, 16, 32}) {
    SCOPED_TRACE(n);
    const Scenario s = load("paper_circle" + std::to_string(n));
    ASSERT_EQ(s.agents.size(), static_cast<size_t>(n));
    const std::vector<RandomGroup> groups = forest(50, 7.0);
    EXPECT_EQ(groups[0].count, 25);
    EXPECT_EQ(groups[1].count, 13);
    EXPECT_EQ(groups[2].count, 12);
    expectFollowsGroups(s, groups);
    EXPECT_EQ(s.dynamic_obstacles.size() + s.static_obstacles.size(), 50u);
    for (const AgentSpec& a : s.agents) {
      EXPECT_EQ(a.start.z(), 7.0);  // mid height of the cube z in [1, 13]
      EXPECT_NEAR(a.start.head<2>().norm(), 14.0, 1e-12);
      EXPECT_NEAR((a.start + a.goal - Vec3(0, 0, 14)).norm(), 0.0, 1e-12);
      EXPECT_EQ(a.half_extent, Vec3::Constant(0.15));
      EXPECT_EQ(a.v_max, Vec3::Constant(1.7));
      EXPECT_EQ(a.a_max, Vec3::Constant(6.2));
    }
    expectEveryAgentClearOf(s, groups);
    expectInsideWorkspace(s);
    EXPECT_EQ(s.workspace.min.z(), 0.0);
    EXPECT_EQ(s.timeout, 120.0);
  }
}

TEST(PaperWorlds, Sphere) {
  for (int n : {8, 16, 32}) {
    SCOPED_TRACE(n);
    const Scenario s = load("paper_sphere" + std::to_string(n));
    ASSERT_EQ(s.agents.size(), static_cast<size_t>(n));
    const std::vector<RandomGroup> groups = forest(70, 17.0);
    // The paper's counts: 18 static pillars, 52 dynamic obstacles.
    EXPECT_EQ(groups[1].count, 18);
    EXPECT_EQ(groups[0].count + groups[2].count, 52);
    expectFollowsGroups(s, groups);
    EXPECT_EQ(s.static_obstacles.size(), 18u);
    EXPECT_EQ(s.dynamic_obstacles.size(), 52u);
    const Vec3 centre(0, 0, 17);
    for (const AgentSpec& a : s.agents) {
      EXPECT_NEAR((a.start - centre).norm(), 16.0, 1e-9);
      EXPECT_NEAR((a.start + a.goal - 2.0 * centre).norm(), 0.0, 1e-9);
      EXPECT_GT(a.start.z() - a.half_extent.z(), 0.0);
      EXPECT_GT(a.goal.z() - a.half_extent.z(), 0.0);
    }
    expectEveryAgentClearOf(s, groups);
    expectInsideWorkspace(s);
  }
}

TEST(PaperWorlds, Corridor) {
  for (int n : {50, 100, 150, 200, 250}) {
    SCOPED_TRACE(n);
    const Scenario s = load("paper_corridor" + std::to_string(n));
    ASSERT_EQ(s.agents.size(), 1u);
    const AgentSpec& a = s.agents[0];
    EXPECT_EQ(a.start, Vec3(0, 0, 1.5));
    EXPECT_EQ(a.goal, Vec3(75, 0, 1.5));
    EXPECT_EQ(a.v_max, Vec3::Constant(5.0));
    EXPECT_EQ(a.a_max, Vec3(20, 20, 9.6));
    EXPECT_EQ(s.workspace.min, Vec3(-std::numeric_limits<double>::infinity(), -2, 0));
    EXPECT_EQ(s.workspace.max, Vec3(std::numeric_limits<double>::infinity(), 2, 3));
    expectInsideWorkspace(s);
    // The generator's split: int(0.65 n) trefoils; of the rest, the first 35% vertical.
    const int dynamic = static_cast<int>(0.65 * n), rest = n - dynamic;
    int vertical = 0;
    for (int i = 0; i < rest; ++i) vertical += i < 0.35 * rest;
    RandomGroup t =
        group(RandomKind::kTrefoil, dynamic, Vec3(2, -3, 1), Vec3(75, 3, 2), Vec3::Constant(0.4));
    t.scale = 1.0;
    t.slower = 1.1;
    RandomGroup v =
        group(RandomKind::kUpDown, vertical, Vec3(1, -4, 2), Vec3(76, 4, 2), Vec3(0.2, 0.2, 2.0));
    v.amplitude = 1.0;
    v.slower = 1.0;
    RandomGroup h = v;
    h.count = rest - vertical;
    h.region_min.z() = 0.0;
    h.region_max.z() = 3.0;
    h.half_extent = Vec3(0.2, 4.0, 0.2);
    expectFollowsGroups(s, {t, v, h});
    EXPECT_EQ(s.dynamic_obstacles.size(), static_cast<size_t>(n));
    expectClearOverMotion(s, 0.3);
  }
}

}  // namespace
}  // namespace mader::scenario
