// Shared by the scenario tests: pi, the boxes' overlap test, the folder of the shipped
// scenario files, the check of a parse error's message and of the ids of added obstacles.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <initializer_list>
#include <string>

#include "mader/types.hpp"
#include "mader_scenario/scenario.hpp"

namespace mader::test {

inline constexpr double kPi = 3.141592653589793238462643383280;

// Axis-aligned boxes (centre, half-extent) overlap: strictly closer than the sum of the
// half-extents on every axis.
inline bool boxesOverlap(const Vec3& ca, const Vec3& ha, const Vec3& cb, const Vec3& hb) {
  return ((ca - cb).cwiseAbs().array() < (ha + hb).array()).all();
}

// launch-scripts/scenarios of this source tree.
inline std::filesystem::path scenarioFolder() {
  return std::filesystem::path(std::string(__FILE__)).parent_path().parent_path() /
         "launch-scripts" / "scenarios";
}

// Parses `text` and expects an error that contains every one of `needles`.
inline void expectError(const std::string& text, std::initializer_list<const char*> needles) {
  scenario::Scenario s;
  std::string e;
  EXPECT_NO_THROW(e = scenario::parseScenario(text, &s));
  ASSERT_FALSE(e.empty()) << "accepted:\n" << text;
  for (const char* n : needles) {
    EXPECT_NE(e.find(n), std::string::npos) << "message: " << e << "\nexpected to contain: " << n;
  }
}

// Takes the obstacle ids 1 (an up-down bar) and 1000 (a pillar) in s, both out of the way at
// x = 20.
inline void takeObstacleIds1And1000(scenario::Scenario* s) {
  s->dynamic_obstacles.push_back(scenario::ObstacleSpec{
      1, sim::Model{sim::UpDown{Vec3(20, 0, 1), 1, 4, 0}, Vec3::Constant(0.2)}});
  s->static_obstacles.push_back(scenario::ObstacleSpec{
      1000, sim::Model{sim::Static{Vec3(20, 5, 2)}, Vec3::Constant(0.2)}});
}

// After two dynamic and two static obstacles were added to the scenario of
// takeObstacleIds1And1000: the new ones skipped the taken ids (0, 2 and 1001, 1002).
inline void expectAddedIdsSkipTheTakenOnes(const scenario::Scenario& s) {
  ASSERT_EQ(s.dynamic_obstacles.size(), 3u);
  EXPECT_EQ(s.dynamic_obstacles[1].id, 0);
  EXPECT_EQ(s.dynamic_obstacles[2].id, 2);
  ASSERT_EQ(s.static_obstacles.size(), 3u);
  EXPECT_EQ(s.static_obstacles[1].id, 1001);
  EXPECT_EQ(s.static_obstacles[2].id, 1002);
}

}  // namespace mader::test
