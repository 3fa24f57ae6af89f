#include "mader_agent/agent_config.hpp"

#include <yaml-cpp/yaml.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <functional>
#include <stdexcept>

#include "mader/optimizer.hpp"
#include "mader_cli/cli.hpp"
#include "mader_dds/clock.hpp"
#include "mader_dds/wire.hpp"

namespace mader::agent {

PlannerOptions runtimePlannerOptions() {
  PlannerOptions o;
  o.terminal_hold_s = 1.5;
  return o;
}

std::string AgentConfig::validate() const {
  if (id < 0 || id >= dds::kMaxId) return "--id must be in [0, 1000000)";
  if (!has_start || !has_goal) return "--start and --goal are required";
  if (!start.allFinite() || !goal.allFinite()) return "--start and --goal must be finite";
  if (domain > 230) return "--domain must be in [0, 230]";
  if (!(alpha >= 1.0) || !std::isfinite(alpha)) return "alpha must be >= 1";
  if (!(kappa > 0) || !(mu > 0) || !(kappa + mu < 1.0)) return "need kappa, mu > 0, kappa + mu < 1";
  if (!(delta_t_min > 0) || !(delta_t_max >= delta_t_min) || !std::isfinite(delta_t_max))
    return "bad delta_t range";
  if (!(goal_tolerance > 0) || !std::isfinite(goal_tolerance)) return "goal_tolerance must be > 0";
  if (!(state_hz > 0) || state_hz > 1000) return "state rate must be in (0, 1000] Hz";
  if (max_map_boxes == 0) return "max_map_boxes must be > 0";
  if (!(delta_dc >= 0.0) || delta_dc > dds::kMaxFaultDelay) return "--delta-dc-ms must be in [0, 60000]";
  for (const dds::FaultSpec* f : {&fault_in, &fault_obstacles, &fault_out}) {
    const std::string fe = f->validate();
    if (!fe.empty()) return "fault: " + fe;
  }
  if (!(recover_timeout > 0) || recover_timeout > 600) return "--recover-timeout must be in (0, 600]";
  if (!(recover_settle >= 0) || recover_settle > 600) return "recover settle must be in [0, 600] s";
  if (!(republish >= 0) || republish > 60) return "--republish-ms must be in [0, 60000]";
  const std::string e = planner.validate();
  if (!e.empty()) return "planner: " + e;
  return dds::SimClock(epoch, rate, clock_offset).validate();
}

namespace {

Vec3 yamlVec(const YAML::Node& n) {
  if (!n.IsSequence() || n.size() != 3) throw std::runtime_error("expected [x, y, z]");
  const Vec3 v(n[0].as<double>(), n[1].as<double>(), n[2].as<double>());
  if (!v.allFinite()) throw std::runtime_error("expected finite numbers");
  return v;
}

// One entry per key of the configuration file: what it sets.
using Setter = std::function<void(const YAML::Node&, AgentConfig*)>;
struct YamlKey {
  const char* key;
  Setter set;
};

double finite(const YAML::Node& v) {
  const double d = v.as<double>();
  if (!std::isfinite(d)) throw std::runtime_error("expected a finite number");
  return d;
}

const std::vector<YamlKey>& yamlKeys() {
  static const std::vector<YamlKey> keys = {
      {"num_pol", [](const YAML::Node& v, AgentConfig* a) { a->planner.num_pol = v.as<int>(); }},
      {"radius", [](const YAML::Node& v, AgentConfig* a) { a->planner.radius = finite(v); }},
      {"v_max", [](const YAML::Node& v, AgentConfig* a) { a->planner.v_max = yamlVec(v); }},
      {"a_max", [](const YAML::Node& v, AgentConfig* a) { a->planner.a_max = yamlVec(v); }},
      {"half_extent", [](const YAML::Node& v, AgentConfig* a) { a->planner.half_extent = yamlVec(v); }},
      {"gamma", [](const YAML::Node& v, AgentConfig* a) { a->planner.gamma = finite(v); }},
      {"alloc_factor", [](const YAML::Node& v, AgentConfig* a) { a->planner.alloc_factor = finite(v); }},
      {"omega", [](const YAML::Node& v, AgentConfig* a) { a->planner.omega = finite(v); }},
      {"terminal_hold_s",
       [](const YAML::Node& v, AgentConfig* a) {
         a->planner.terminal_hold_s = finite(v);
         a->hold_configured = true;
       }},
      {"basis",
       [](const YAML::Node& v, AgentConfig* a) {
         if (!parseBasis(v.as<std::string>(), &a->planner.basis))
           throw std::runtime_error("unknown basis '" + v.as<std::string>() + "'");
       }},
      {"optimizer",
       [](const YAML::Node& v, AgentConfig* a) {
         if (!parseOptimizer(v.as<std::string>(), &a->planner.optimizer.kind))
           throw std::runtime_error("unknown optimizer '" + v.as<std::string>() + "'");
       }},
      {"alpha", [](const YAML::Node& v, AgentConfig* a) { a->alpha = finite(v); }},
      {"kappa", [](const YAML::Node& v, AgentConfig* a) { a->kappa = finite(v); }},
      {"mu", [](const YAML::Node& v, AgentConfig* a) { a->mu = finite(v); }},
      {"delta_t_min", [](const YAML::Node& v, AgentConfig* a) { a->delta_t_min = finite(v); }},
      {"delta_t_max", [](const YAML::Node& v, AgentConfig* a) { a->delta_t_max = finite(v); }},
      {"goal_tolerance", [](const YAML::Node& v, AgentConfig* a) { a->goal_tolerance = finite(v); }},
  };
  return keys;
}

void applyYaml(const YAML::Node& root, const std::string& name, AgentConfig* a) {
  auto where = [&](const YAML::Node& n) {
    return name + ":" + std::to_string(n.Mark().line + 1) + ": ";
  };
  if (root.IsNull()) return;  // an empty file sets nothing
  if (!root.IsMap()) throw std::runtime_error(where(root) + "expected a mapping of keys to values");
  for (const auto& kv : root) {
    const std::string k = kv.first.as<std::string>();
    const YamlKey* entry = nullptr;
    for (const YamlKey& y : yamlKeys())
      if (k == y.key) entry = &y;
    if (entry == nullptr) throw std::runtime_error(where(kv.first) + "unknown key '" + k + "'");
    try {
      entry->set(kv.second, a);
    } catch (const YAML::Exception& e) {
      throw std::runtime_error(where(kv.second) + k + ": " + e.msg);
    } catch (const std::runtime_error& e) {
      throw std::runtime_error(where(kv.second) + k + ": " + e.what());
    }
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
               "commits by publishing over DDS and flies its committed trajectory.",
               "mader-agent"};
  double delta_dc_ms = a->delta_dc * 1000.0, republish_ms = a->republish * 1000.0;
  std::string mode = a->robust ? "robust" : "mader", fault_in, fault_out, fault_obst;
  std::vector<std::string> partitions;
  cli::addInteger(app, "--id", &a->id, "agent id, in [0, 1000000)")->required();
  cli::addVec3(app, "--start", &a->start, "start position x,y,z (m)")->required();
  cli::addVec3(app, "--goal", &a->goal, "goal position x,y,z (m)")->required();
  app.add_option("--config", a->config_file, "YAML file of planner and iteration settings");
  cli::addInteger(app, "--domain", &a->domain, "DDS domain, in [0, 230]");
  cli::addNumber(app, "--epoch", &a->epoch, "wall time (s since 1970) of simulation time 0; 0 = now");
  cli::addNumber(app, "--rate", &a->rate, "simulation seconds per wall second, in (0, 100]");
  cli::addNumber(app, "--clock-offset", &a->clock_offset, "offset of this process's clock (s)");
  cli::addVec3(app, "--half-extent", &a->planner.half_extent, "own box half-size x,y,z (m)");
  cli::addVec3(app, "--v-max", &a->planner.v_max, "velocity limit per axis x,y,z (m/s)");
  cli::addVec3(app, "--a-max", &a->planner.a_max, "acceleration limit per axis x,y,z (m/s^2)");
  app.add_option("--mode", mode, "deconfliction: mader (check/recheck) or robust")
      ->check(CLI::IsMember({"mader", "robust"}));
  cli::addNumber(app, "--delta-dc-ms", &delta_dc_ms, "robust mode's delay-check period (ms)");
  app.add_flag("--no-ack", "robust mode: the delay check alone, no acknowledged commit");
  cli::addIdList(app, "--peers", &a->peers, "the swarm's other agent ids, e.g. 0,1,2");
  app.add_option("--fault", fault_in,
                 "faults on received agent messages, e.g. delay=100ms,jitter=uniform:20ms,"
                 "loss=0.1,dup=0.05,reorder=0.1:30ms");
  app.add_option("--fault-obstacles", fault_obst, "faults on received obstacle predictions");
  app.add_option("--fault-out", fault_out, "faults on the own messages, before they are written");
  cli::addInteger(app, "--fault-seed", &a->fault_seed, "seed of the fault shims");
  app.add_option("--partition", partitions, "IDS@T0-T1: no messages across this group (repeatable)")
      ->take_all();
  app.add_flag("--recover", a->recover, "restarted: resume from the own last committed trajectory");
  cli::addNumber(app, "--recover-timeout", &a->recover_timeout, "s (wall) to wait for it");
  cli::addNumber(app, "--republish-ms", &republish_ms, "period of republishing the own messages (ms; 0 = off)");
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
  a->has_start = app.count("--start") > 0;
  a->has_goal = app.count("--goal") > 0;
  a->robust = mode == "robust";
  a->acks = app.count("--no-ack") == 0;
  a->delta_dc = delta_dc_ms / 1000.0;
  a->republish = republish_ms / 1000.0;
  auto fail = [](const std::string& m) { return ParseOutcome{ParseOutcome::Kind::kError, m}; };
  const std::pair<const std::string*, dds::FaultSpec*> faults[] = {
      {&fault_in, &a->fault_in}, {&fault_obst, &a->fault_obstacles}, {&fault_out, &a->fault_out}};
  const char* names[] = {"--fault", "--fault-obstacles", "--fault-out"};
  for (int i = 0; i < 3; ++i) {
    const std::string fe = dds::parseFaultSpec(*faults[i].first, faults[i].second);
    if (!fe.empty()) return fail(std::string(names[i]) + ": " + fe);
  }
  for (const std::string& p : partitions) {
    dds::Partition part;
    const std::string pe = dds::parsePartition(p, &part);
    if (!pe.empty()) return fail("--partition: " + pe);
    a->partitions.push_back(part);
  }
  try {
    if (!a->config_file.empty()) loadAgentYaml(a->config_file, a);
  } catch (const std::exception& e) {
    return fail(e.what());
  }
  if (a->robust && !a->hold_configured) a->planner.terminal_hold_s = kRobustTerminalHold;
  const std::string e = a->validate();
  if (!e.empty()) return fail(e);
  return {};
}

}  // namespace mader::agent
