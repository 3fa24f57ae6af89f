// The agent's configuration: one schema for the command line and the YAML configuration file,
// validated before anything starts. Pure (no DDS, no clock).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "mader/planner.hpp"
#include "mader_sim/fault_shim.hpp"

namespace mader::agent {

// The planner as the runtime uses it: the paper's problem plus a terminal hold of 1.5 s (an
// agent that sits at the end of its plan is not run into by a dynamic obstacle before it
// replans; docs/runtime.md).
PlannerOptions runtimePlannerOptions();

// Robust mode holds commits back while acknowledgements are missing (a partition), for up to
// the commit horizon's cap (2 s) and then some: the rest at the end of a plan is kept clear of
// dynamic obstacles for 3 s there (docs/faults-design.md, "Emergency commits").
inline constexpr double kRobustTerminalHold = 3.0;

struct AgentConfig {
  int id = -1;
  Vec3 start = Vec3::Zero(), goal = Vec3::Zero();
  bool has_start = false, has_goal = false;
  uint32_t domain = 0;
  // DDS Security (docs/security.md): the folder of the credentials of launcher/mader credentials;
  // the agent then runs as identity "agent<id>". Empty: plain DDS.
  std::string security_dir;
  double epoch = 0.0, rate = 1.0, clock_offset = 0.0;  // the simulation clock (docs/runtime.md)
  double alpha = 1.5;            // delta t = alpha (t4 - t1) of the last iteration
  double kappa = 0.4;            // search budget fraction of delta t
  double mu = 0.4;               // optimizer budget fraction of delta t
  double delta_t_min = 0.08;     // s (simulation)
  double delta_t_max = 0.6;      // s
  double goal_tolerance = 0.05;  // m: the plan has arrived when it ends this close to the goal
  double state_hz = 100.0;       // state messages per second of wall time
  size_t max_map_boxes = 64;     // static boxes per plan, read from the map at coarser depths
  PlannerOptions planner = runtimePlannerOptions();
  // The escape (docs/safety.md): a cheap plan clear of the obstacles' predictions, committed when
  // the planner has not delivered one and the committed trajectory would be hit before the next
  // plan can be expected.
  bool escape = true;
  // The global guide (docs/planner.md, "The global guide"): each plan's local goal is where a
  // path through the static map leaves the sphere S.
  bool guide = true;
  GuideOptions guide_options;
  // The box the agent stays in (floor, ceiling, walls), copied into every PlanRequest;
  // unbounded unless given (mader-scenario --agents passes the scenario's).
  Workspace workspace = Workspace::unbounded();
  bool hold_configured = false;  // terminal_hold_s came from the configuration file
  // Deconfliction: MADER's check/recheck, or robust mode (candidate, delay check, commit).
  bool robust = false;
  double delta_dc = 0.075;  // s: robust mode's delay-check period; also the "late" threshold
  bool acks = true;         // robust mode: commit only once every live peer acknowledged
  std::vector<int> peers;   // the swarm's other agents, waited for from the first commit on
  // Fault injection on this agent's trajectory traffic (docs/faults-design.md).
  sim::FaultSpec fault_in;         // received agent trajectories (and acknowledgements)
  sim::FaultSpec fault_obstacles;  // received obstacle predictions
  sim::FaultSpec fault_out;        // own trajectories, before they are written
  uint64_t fault_seed = 1;
  std::vector<sim::Partition> partitions;
  double republish = 0.1;         // s (simulation): period of republishing the own messages; 0 = off
  bool recover = false;           // restarted: resume from the own last committed trajectory
  std::string vehicle_file;       // the vehicle's memory (vehicle_memory.hpp); empty: none
  double recover_timeout = 5.0;   // s (wall) to wait for it
  double recover_settle = 2.2;    // s (wall): > the DDS lease duration (2 s, broker-free/config)
  std::string config_file;        // the YAML file the planner settings came from, if any
  std::string dump_failures;      // directory for the requests of failed iterations; "" = off
  int dump_cap = 10;              // dumps per outcome (and agent) at most
  bool trace_acks = false;        // log every missed acknowledgement deadline, peer by peer

  // Empty when usable; otherwise what is wrong, naming the flag or key.
  std::string validate() const;
};

// Every setting is both a flag and a key of the configuration file (the key is the flag without
// its dashes, '_' for '-': --v-max and v_max); one table in agent_config.cpp says how each is
// read, with the same strict parsers either way.
//
// Reads the keys of an agent configuration file into *a.
// Throws std::runtime_error naming the file, line and key of the first error (unknown key,
// value of the wrong type or shape).
void loadAgentYaml(const std::string& path, AgentConfig* a);
// The same from YAML text (`name` stands for the file in messages).
void parseAgentYaml(const std::string& text, const std::string& name, AgentConfig* a);

struct ParseOutcome {
  enum class Kind { kRun, kHelp, kError } kind = Kind::kRun;
  std::string text;  // the help text, or the error message
};

// The command line of mader-agent (CLI11; numbers parsed strictly): the configuration file it
// names is read first, the flags override it, then the mode's defaults and validation. On kRun, *a is ready to use; the
// epoch is left 0 when not given (the caller sets it to now).
ParseOutcome parseAgentCommandLine(int argc, const char* const* argv, AgentConfig* a);

}  // namespace mader::agent
