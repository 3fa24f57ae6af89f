// A run as a 3D scene over time, for Foxglove: foxglove.SceneUpdate messages in JSON, written to
// an MCAP file (docs/plots.md, "run.mcap"). Topic /scene, at SceneOptions::rate_hz frames per
// simulation second: one entity per agent (a cube of its true size at its flown position, and a
// line along its committed trajectory from now to that trajectory's end) and one per dynamic
// obstacle (a cube at its true position). Topic /static_obstacles, every static_period: one
// entity per static box. Message log and publish times are the frame's simulation time in ns
// (simulation time 0 is 0 ns); entity timestamps are the same time. Pure: no clock, no threads.
#pragma once

#include <cstdint>
#include <iosfwd>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "mader_monitor/flown.hpp"
#include "mader_scenario/scenario.hpp"

namespace mader::monitor {

struct SceneOptions {
  double rate_hz = 20.0;           // /scene frames per simulation second, > 0
  int plan_points = 20;            // points on each committed trajectory ahead, >= 2
  double static_period = 1.0;      // simulation s between /static_obstacles messages, > 0
  long long max_frames = 1000000;  // at most this many /scene frames, > 0
  double plan_thickness = 0.05;    // m

  // Empty when valid, else what is wrong.
  std::string validate() const;
};

// The frame times: t0 + k / rate_hz for k = 0, 1, ... while <= t1 (within 1e-9 s), t0 first.
std::vector<double> frameTimes(double t0, double t1, double rate_hz);

// Simulation time t (s, finite, >= 0) in ns, rounded to the nearest.
std::uint64_t simTimeNs(double t);

// The JSON Schema (draft 2020-12) of foxglove.SceneUpdate as these messages use it.
const std::string& sceneUpdateJsonSchema();

// The moving part of the scene at t: agents (flown path, committed trajectory ahead) and dynamic
// obstacles (their models). agents[i] is what scenario.agents[i] flew.
nlohmann::json sceneAt(const scenario::Scenario& scenario, const std::vector<FlownPath>& agents,
                       double t, const SceneOptions& options = {});
// The static boxes, stamped t.
nlohmann::json staticSceneAt(const scenario::Scenario& scenario, double t);

struct SceneWriteResult {
  std::string error;  // empty on success
  long long scene_messages = 0;
  long long static_messages = 0;
  double t0 = 0.0, t1 = 0.0;  // the frames' span (s)

  bool ok() const { return error.empty(); }
};

// Writes the whole scene over [t_start, t_end] (finite, t_start <= t_end, t_end >= 0; frames
// before time 0 are left out) as an MCAP file to out. Errors: options invalid, a bad window,
// agents.size() differing from the scenario's, too many frames, a failing stream.
SceneWriteResult writeSceneMcap(const scenario::Scenario& scenario,
                                const std::vector<FlownPath>& agents, double t_start, double t_end,
                                std::ostream& out, const SceneOptions& options = {});

}  // namespace mader::monitor
