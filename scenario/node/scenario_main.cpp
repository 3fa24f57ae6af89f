// mader-scenario: reads and validates a scenario file and prints what the launcher needs.
//   mader-scenario --check S.yaml     validate; print a one-line summary
//   mader-scenario --agents S.yaml    one line per agent: id start goal half_extent v_max a_max workspace
//                                     (vectors as x,y,z)
//   mader-scenario --obstacles S.yaml one line per obstacle: dynamic|static id position_at_0 half_extent
//   mader-scenario --schema           the format's keys as a markdown table
// Exit codes: 0 valid, 1 invalid scenario, 2 bad command line.
#include <cstdio>
#include <iostream>
#include <string>

#include "mader_cli/cli.hpp"
#include "mader_scenario/scenario.hpp"

using namespace mader;

namespace {
std::string v3(const Vec3& v) {
  char b[128];
  std::snprintf(b, sizeof b, "%.17g,%.17g,%.17g", v.x(), v.y(), v.z());
  return b;
}
}  // namespace

int main(int argc, char** argv) {
  std::string check, agents, obstacles;
  bool schema = false;
  CLI::App app{"Reads and validates a scenario file (docs/scenarios.md).", "mader-scenario"};
  auto* c = app.add_option("--check", check, "validate S.yaml and print a one-line summary")
                ->type_name("S.yaml");
  auto* a = app.add_option("--agents", agents,
                           "validate S.yaml and print one line per agent: id start goal "
                           "half_extent v_max a_max workspace (vectors as x,y,z; workspace as "
                           "xmin,ymin,zmin,xmax,ymax,zmax)")
                ->type_name("S.yaml");
  auto* o = app.add_option("--obstacles", obstacles,
                           "validate S.yaml and print one line per obstacle: dynamic|static id, its "
                           "position at t = 0 and its half-extent (vectors as x,y,z)")
                ->type_name("S.yaml");
  auto* s = app.add_flag("--schema", schema, "print the format's keys as a markdown table");
  c->excludes(a)->excludes(s)->excludes(o);
  a->excludes(s)->excludes(o);
  o->excludes(s);
  app.require_option(1);
  if (const int rc = cli::parse(app, argc, argv); rc >= 0) return rc;
  if (schema) {
    std::cout << scenario::schemaMarkdown();
    return 0;
  }
  const std::string& path = !check.empty() ? check : !agents.empty() ? agents : obstacles;
  scenario::Scenario sc;
  if (const std::string e = scenario::loadScenario(path, &sc); !e.empty()) {
    std::cerr << "mader-scenario: " << path << ": " << e << "\n";
    return 1;
  }
  if (!check.empty()) {
    std::cout << sc.name << ": " << sc.agents.size() << " agents, " << sc.dynamic_obstacles.size()
              << " dynamic obstacles, " << sc.static_obstacles.size() << " static, timeout "
              << sc.timeout << " s\n";
    return 0;
  }
  if (!obstacles.empty()) {
    for (const auto* list : {&sc.dynamic_obstacles, &sc.static_obstacles}) {
      for (const auto& ob : *list) {
        std::cout << (list == &sc.dynamic_obstacles ? "dynamic " : "static ") << ob.id << " "
                  << v3(ob.model.position(0.0)) << " " << v3(ob.model.half_extent) << "\n";
      }
    }
    return 0;
  }
  for (const auto& ag : sc.agents) {
    std::cout << ag.id << " " << v3(ag.start) << " " << v3(ag.goal) << " " << v3(ag.half_extent)
              << " " << v3(ag.v_max) << " " << v3(ag.a_max) << " "
              << cli::formatWorkspace(sc.workspace) << "\n";
  }
  return 0;
}
