#include "mader_agent/agent_config.hpp"

#include <yaml-cpp/yaml.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <algorithm>
#include <functional>
#include <limits>
#include <type_traits>
#include <stdexcept>

#include "mader/optimizer.hpp"
#include "mader_cli/cli.hpp"
#include "mader_cli/schema.hpp"
#include "mader_sim/clock.hpp"

namespace mader::agent {

PlannerOptions runtimePlannerOptions() {
  PlannerOptions o;
  o.terminal_hold_s = 1.5;
  return o;
}

std::string AgentConfig::validate() const {
  if (id < 0 || id >= kMaxId) return "--id must be in [0, 1000000)";
  if (!has_start || !has_goal) return "--start and --goal are required";
  if (!start.allFinite() || !goal.allFinite()) return "--start and --goal must be finite";
  if (const std::string e = workspace.validate(); !e.empty()) return "--workspace: " + e;
  if (domain > 230) return "--domain must be in [0, 230]";
  if (!(alpha >= 1.0) || !std::isfinite(alpha)) return "alpha must be >= 1";
  if (!(kappa > 0) || !(mu > 0) || !(kappa + mu < 1.0)) return "need kappa, mu > 0, kappa + mu < 1";
  if (!(delta_t_min > 0) || !(delta_t_max >= delta_t_min) || !std::isfinite(delta_t_max))
    return "bad delta_t range";
  if (!(goal_tolerance > 0) || !std::isfinite(goal_tolerance)) return "goal_tolerance must be > 0";
  if (!(state_hz > 0) || state_hz > 1000) return "state rate must be in (0, 1000] Hz";
  if (max_map_boxes == 0) return "max_map_boxes must be > 0";
  if (!(delta_dc >= 0.0) || delta_dc > sim::kMaxFaultDelay) return "--delta-dc-ms must be in [0, 60000]";
  for (const sim::FaultSpec* f : {&fault_in, &fault_obstacles, &fault_out}) {
    const std::string fe = f->validate();
    if (!fe.empty()) return "fault: " + fe;
  }
  if (!(recover_timeout > 0) || recover_timeout > 600) return "--recover-timeout must be in (0, 600]";
  if (!(recover_settle >= 0) || recover_settle > 600) return "recover settle must be in [0, 600] s";
  if (!(republish >= 0) || republish > 60) return "--republish-ms must be in [0, 60000]";
  if (dump_cap < 1 || dump_cap > 1000000) return "--dump-cap must be in [1, 1000000]";
  const std::string e = planner.validate();
  if (!e.empty()) return "planner: " + e;
  if (const std::string ge = guide_options.validate(); !ge.empty()) return ge;
  return sim::SimClock(epoch, rate, clock_offset).validate();
}

namespace {

// The agent's settings: a table of mader_cli/schema.hpp. Every setting is a flag (--key with
// '-' for '_') and a key of the configuration file, read from text by the same strict parsers
// for both (a YAML scalar is its text, a sequence its items joined by commas). Plain members
// are fields of their own; the others are set by a parser of their own (TextSlot).
using A = AgentConfig;
using Setting = cli::schema::Field<A>;
using cli::schema::Form;
using cli::schema::field;
using cli::schema::textField;

using Ref = std::function<double&(A*)>;
Setting number(std::string key, Ref ref, std::string help, double scale = 1.0) {
  return textField<A>(
      std::move(key), std::move(help),
      [ref, scale](const std::string& t, A* a) {
        double x = 0;
        const std::string e = cli::parseNumber(t, &x);
        if (e.empty()) ref(a) = x * scale;
        return e;
      },
      "NUMBER");
}
Setting vec3(std::string key, std::function<Vec3&(A*)> ref, std::string help) {
  return textField<A>(
      std::move(key), std::move(help),
      [ref](const std::string& t, A* a) { return cli::parseVec3(t, &ref(a)); },
      "X,Y,Z");
}
Setting integer(std::string key, std::function<int&(A*)> ref, std::string help) {
  return textField<A>(
      std::move(key), std::move(help),
      [ref](const std::string& t, A* a) { return cli::schema::parseText(t, &ref(a)); }, "INT");
}
Setting unsigned64(std::string key, std::function<uint64_t&(A*)> ref, std::string help) {
  return textField<A>(
      std::move(key), std::move(help),
      [ref](const std::string& t, A* a) {
        std::uint64_t x = 0;
        const std::string e = cli::parseUnsigned(t, std::numeric_limits<uint64_t>::max(), &x);
        if (e.empty()) ref(a) = x;
        return e;
      },
      "INT");
}
Setting fault(std::string key, std::function<sim::FaultSpec&(A*)> ref, std::string help) {
  return textField<A>(std::move(key), std::move(help), [ref](const std::string& t, A* a) {
    return sim::parseFaultSpec(t, &ref(a));
  });
}
Setting boolean(std::string key, std::function<bool&(A*)> ref, std::string help,
                bool when_given = true) {
  return textField<A>(
      std::move(key), std::move(help),
      [ref, when_given](const std::string& t, A* a) -> std::string {
        if (t == "true" || t.empty()) ref(a) = when_given;
        else if (t == "false") ref(a) = !when_given;
        else return "expected true or false, got '" + t + "'";
        return {};
      },
      "", Form::kSwitch);
}
// A text that must not be empty (`what` names it in the error), into a string of the config.
Setting nonEmptyText(std::string key, std::string help, std::string A::*member, std::string what) {
  return textField<A>(std::move(key), std::move(help),
                      [member, what](const std::string& x, A* a) -> std::string {
                        if (x.empty()) return "expected " + what;
                        a->*member = x;
                        return {};
                      });
}

// The process: identity, DDS and the clock.
std::vector<Setting> processSettings() {
  return {
      field("id", &A::id, "", "agent id, in [0, 1000000)"),
      vec3("start", [](A* a) -> Vec3& { a->has_start = true; return a->start; }, "start position x,y,z (m)"),
      vec3("goal", [](A* a) -> Vec3& { a->has_goal = true; return a->goal; }, "goal position x,y,z (m)"),
      field("domain", &A::domain, "", "DDS domain, in [0, 230]"),
      nonEmptyText("security",
                   "DDS Security: folder of the credentials (launcher/mader credentials); the "
                   "agent is identity agent<id>",
                   &A::security_dir, "a folder"),
      field("epoch", &A::epoch, "", "wall time (s since 1970) of simulation time 0; 0 = now"),
      field("rate", &A::rate, "", "simulation seconds per wall second, in (0, 100]"),
      field("clock_offset", &A::clock_offset, "", "offset of this process's clock (s)"),
  };
}

std::vector<Setting> plannerSettings() {
  return {
      integer("num_pol", [](A* a) -> int& { return a->planner.num_pol; }, "intervals of the B-spline"),
      number("radius", [](A* a) -> double& { return a->planner.radius; }, "radius of the planning sphere (m)"),
      vec3("half_extent", [](A* a) -> Vec3& { return a->planner.half_extent; }, "own box half-size x,y,z (m)"),
      vec3("v_max", [](A* a) -> Vec3& { return a->planner.v_max; }, "velocity limit per axis x,y,z (m/s)"),
      vec3("a_max", [](A* a) -> Vec3& { return a->planner.a_max; }, "acceleration limit per axis x,y,z (m/s^2)"),
      textField<A>("workspace", "box to stay in: xmin,ymin,zmin,xmax,ymax,zmax (m; -inf/inf: unbounded)",
                   [](const std::string& x, A* a) { return cli::parseWorkspace(x, &a->workspace); }),
      number("gamma", [](A* a) -> double& { return a->planner.gamma; }, "sampling step of obstacle predictions (s)"),
      number("alloc_factor", [](A* a) -> double& { return a->planner.alloc_factor; },
             "plan duration over the per-axis minimum time"),
      number("omega", [](A* a) -> double& { return a->planner.omega; }, "weight of the final-position term"),
      textField<A>("terminal_hold_s", "the plan's rest point is kept clear of dynamic obstacles this long (s)",
                   [](const std::string& x, A* a) {
                     a->hold_configured = true;
                     return cli::parseNumber(x, &a->planner.terminal_hold_s);
                   }),
      textField<A>("basis", "enclosure basis: minvo, bernstein or bspline",
                   [](const std::string& x, A* a) -> std::string {
                     if (!parseBasis(x, &a->planner.basis)) return "unknown basis '" + x + "'";
                     return {};
                   }),
      textField<A>("optimizer", "optimizer: " + optimizerNames(),
                   [](const std::string& x, A* a) -> std::string {
                     if (!parseOptimizer(x, &a->planner.optimizer.kind)) return "unknown optimizer '" + x + "'";
                     return {};
                   }),
      boolean("no_escape", [](A* a) -> bool& { return a->escape; },
              "never fall back on the escape plan when planning fails or runs late", false),
      boolean("no_guide", [](A* a) -> bool& { return a->guide; },
              "local goals by the straight projection of the goal, not along a path through the static map", false),
      number("guide_resolution", [](A* a) -> double& { return a->guide_options.resolution; },
             "grid spacing of the global guide (m)"),
      number("guide_clearance", [](A* a) -> double& { return a->guide_options.clearance; },
             "clearance of the global guide from static boxes, beyond contact (m)"),
  };
}

// The iteration.
std::vector<Setting> iterationSettings() {
  return {
      field("alpha", &A::alpha, "", "delta t = alpha (t4 - t1) of the last iteration"),
      field("kappa", &A::kappa, "", "search budget, fraction of delta t"),
      field("mu", &A::mu, "", "optimizer budget, fraction of delta t"),
      field("delta_t_min", &A::delta_t_min, "", "shortest delta t (s)"),
      field("delta_t_max", &A::delta_t_max, "", "longest delta t (s)"),
      field("goal_tolerance", &A::goal_tolerance, "", "a plan ending this close to the goal has arrived (m)"),
  };
}

// Deconfliction and faults.
std::vector<Setting> deconflictionSettings() {
  return {
      textField<A>("mode", "deconfliction: mader (check/recheck) or robust",
                   [](const std::string& x, A* a) -> std::string {
                     if (x != "mader" && x != "robust") return "expected mader or robust, got '" + x + "'";
                     a->robust = x == "robust";
                     return {};
                   }),
      number("delta_dc_ms", [](A* a) -> double& { return a->delta_dc; }, "robust mode's delay-check period (ms)", 1e-3),
      boolean("no_ack", [](A* a) -> bool& { return a->acks; },
              "robust mode: the delay check alone, no acknowledged commit", false),
      textField<A>("peers", "the swarm's other agent ids, e.g. 0,1,2",
                   [](const std::string& x, A* a) { return cli::parseIdList(x, &a->peers); }),
      fault("fault", [](A* a) -> sim::FaultSpec& { return a->fault_in; },
            "faults on received agent messages, e.g. delay=100ms,jitter=uniform:20ms,loss=0.1,"
            "dup=0.05,reorder=0.1:30ms"),
      fault("fault_obstacles", [](A* a) -> sim::FaultSpec& { return a->fault_obstacles; },
            "faults on received obstacle predictions"),
      fault("fault_out", [](A* a) -> sim::FaultSpec& { return a->fault_out; },
            "faults on the own messages, before they are written"),
      unsigned64("fault_seed", [](A* a) -> uint64_t& { return a->fault_seed; }, "seed of the fault shims"),
      textField<A>("partition", "IDS@T0-T1: no messages across this group (repeatable)",
                   [](const std::string& x, A* a) {
                     sim::Partition p;
                     const std::string e = sim::parsePartition(x, &p);
                     if (e.empty()) a->partitions.push_back(p);
                     return e;
                   },
                   "TEXT", Form::kRepeated),
      number("republish_ms", [](A* a) -> double& { return a->republish; },
             "period of republishing the own messages (ms; 0 = off)", 1e-3),
      boolean("recover", [](A* a) -> bool& { return a->recover; },
              "restarted: resume from the own last committed trajectory"),
      field("recover_timeout", &A::recover_timeout, "", "s (wall) to wait for it"),
      nonEmptyText("vehicle_file",
                   "the vehicle's memory: the last committed trajectory and seq are kept "
                   "in FILE at every publication, and --recover reads them from it first",
                   &A::vehicle_file, "a file name"),
  };
}

std::vector<Setting> diagnosticsSettings() {
  return {
      nonEmptyText("dump_failures", "write the planning request of iterations that do not commit to DIR (JSON)",
                   &A::dump_failures, "a directory"),
      field("dump_cap", &A::dump_cap, "", "dumps per outcome at most (default 10)"),
      boolean("trace_acks", [](A* a) -> bool& { return a->trace_acks; },
              "robust mode: log each missed acknowledgement deadline, with what is held of "
              "every peer waited for"),
  };
}

const cli::schema::Table<A>& settings() {
  static const cli::schema::Table<A> table = [] {
    cli::schema::Table<A> t;
    for (auto part : {processSettings, plannerSettings, iterationSettings, deconflictionSettings,
                      diagnosticsSettings}) {
      for (Setting& s : part()) t.push_back(std::move(s));
    }
    return t;
  }();
  return table;
}

void applyYaml(const YAML::Node& root, const std::string& name, AgentConfig* a) {
  auto where = [&](const YAML::Node& n) {
    return name + ":" + std::to_string(n.Mark().line + 1) + ": ";
  };
  if (root.IsNull()) return;  // an empty file sets nothing
  if (!root.IsMap()) throw std::runtime_error(where(root) + "expected a mapping of keys to values");
  for (const auto& kv : root) {
    const std::string k = kv.first.as<std::string>();
    const Setting* entry = cli::schema::find(settings(), k);
    if (entry == nullptr) throw std::runtime_error(where(kv.first) + "unknown key '" + k + "'");
    std::vector<std::string> texts;
    std::string e = cli::schema::yamlTexts(kv.second, entry->form, &texts);
    for (size_t i = 0; e.empty() && i < texts.size(); ++i) e = cli::schema::setText(*entry, texts[i], a);
    if (!e.empty()) throw std::runtime_error(where(kv.second) + k + ": " + e);
  }
}

}  // namespace
void parseAgentYaml(const std::string& text, const std::string& name, AgentConfig* a) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(name + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  applyYaml(root, name, a);
}

void loadAgentYaml(const std::string& path, AgentConfig* a) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw std::runtime_error(path + ": cannot be read");
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(path + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  applyYaml(root, path, a);
}

ParseOutcome parseAgentCommandLine(int argc, const char* const* argv, AgentConfig* a) {
  CLI::App app{"mader-agent: one agent of the swarm. Plans with the MADER planner, deconflicts "
               "with check/recheck (or robust mode's delay check and acknowledged commit), "
               "commits by publishing over DDS and flies its committed trajectory. Every "
               "setting is a flag and a key of the --config file (key = flag without the "
               "dashes, '_' for '-'); flags override the file.",
               "mader-agent"};
  app.add_option("--config", a->config_file, "YAML file of settings (keys as the flags)");
  // The texts given on the command line, per setting, applied after the file.
  std::vector<std::vector<std::string>> given;
  cli::schema::addFlags(app, settings(), &given);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    return {ParseOutcome::Kind::kHelp, app.help()};
  } catch (const CLI::ParseError& e) {
    // An unknown flag (often a typo of a required one) is the more useful message; CLI11
    // reports missing required flags first.
    std::string message = e.what();
    const std::vector<std::string> unknown = app.remaining();
    if (!unknown.empty()) {
      message = "unknown argument" + std::string(unknown.size() == 1 ? ":" : "s:");
      for (const std::string& u : unknown) message += " " + u;
    }
    return {ParseOutcome::Kind::kError, message};
  }
  auto fail = [](const std::string& m) { return ParseOutcome{ParseOutcome::Kind::kError, m}; };
  try {
    if (!a->config_file.empty()) loadAgentYaml(a->config_file, a);
  } catch (const std::exception& e) {
    return fail(e.what());
  }
  for (size_t i = 0; i < settings().size(); ++i) {
    const Setting& s = settings()[i];
    for (const std::string& text : given[i]) {
      const std::string e = cli::schema::setText(s, text, a);
      if (!e.empty()) return fail(cli::schema::flagOf(s) + ": " + e);
    }
  }
  if (a->robust && !a->hold_configured) a->planner.terminal_hold_s = kRobustTerminalHold;
  const std::string e = a->validate();
  if (!e.empty()) return fail(e);
  return {};
}

}  // namespace mader::agent
