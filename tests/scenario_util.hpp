// Shared by the scenario tests: pi, the boxes' overlap test, the folder of the shipped
// scenario files and the check of a parse error's message.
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

}  // namespace mader::test
