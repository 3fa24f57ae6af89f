// mader-scenario: reads and validates a scenario file and prints what the launcher needs.
//   mader-scenario --check S.yaml     validate; print a one-line summary
//   mader-scenario --agents S.yaml    one line per agent: id start goal half_extent v_max a_max
//                                     (vectors as x,y,z)
#include <cstdio>
#include <iostream>
#include <string>

#include "mader_obstacles/scenario.hpp"

using namespace mader;

namespace {
std::string v3(const Vec3& v) {
  char b[128];
  std::snprintf(b, sizeof b, "%.17g,%.17g,%.17g", v.x(), v.y(), v.z());
  return b;
}
}  // namespace

int main(int argc, char** argv) {
  if (argc != 3 || (std::string(argv[1]) != "--check" && std::string(argv[1]) != "--agents")) {
    std::cerr << "usage: mader-scenario --check|--agents S.yaml\n";
    return 2;
  }
  scenario::Scenario s;
  const std::string e = scenario::loadScenario(argv[2], &s);
  if (!e.empty()) {
    std::cerr << "mader-scenario: " << argv[2] << ": " << e << "\n";
    return 1;
  }
  if (std::string(argv[1]) == "--check") {
    std::cout << s.name << ": " << s.agents.size() << " agents, " << s.dynamic_obstacles.size()
              << " dynamic obstacles, " << s.static_obstacles.size() << " static, timeout "
              << s.timeout << " s\n";
    return 0;
  }
  for (const auto& a : s.agents) {
    std::cout << a.id << " " << v3(a.start) << " " << v3(a.goal) << " " << v3(a.half_extent) << " "
              << v3(a.v_max) << " " << v3(a.a_max) << "\n";
  }
  return 0;
}
