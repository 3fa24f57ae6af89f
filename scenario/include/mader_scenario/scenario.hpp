// Scenario files (YAML): everything an experiment needs to be reproduced from its file and
// seed: the agents (start, goal, box, limits), the dynamic obstacles (motion models from
// mader_obstacles) and the static obstacles (pillars, or an OctoMap .bt file), and the run
// parameters. Read once, at the edge, into these structs; one schema (a table of fields with
// key, type, range, default and doc) reads, validates and writes them, and describes the
// format (schemaMarkdown; docs/scenarios.md).
#pragma once

#include <string>
#include <vector>

#include "mader/types.hpp"
#include "mader_sim/models.hpp"

namespace mader::scenario {

struct AgentSpec {
  int id = 0;
  Vec3 start = Vec3::Zero();
  Vec3 goal = Vec3::Zero();
  Vec3 half_extent = Vec3::Constant(0.15);  // m
  Vec3 v_max = Vec3::Constant(1.7);         // m/s per axis
  Vec3 a_max = Vec3::Constant(6.2);         // m/s^2 per axis
};

struct ObstacleSpec {
  int id = 0;              // unique among obstacles (agents have their own id space)
  sim::Model model;  // motion + half-extent (Static for pillars)
};

struct Scenario {
  std::string name;
  unsigned seed = 1;
  double goal_radius = 0.15;  // m: an agent is at its goal within this distance (and at rest)
  double timeout = 60.0;      // s of simulation time before the monitor gives up
  std::vector<AgentSpec> agents;
  std::vector<ObstacleSpec> dynamic_obstacles;
  std::vector<ObstacleSpec> static_obstacles;  // boxes published in the OctoMap
  std::string octomap_file;                    // optional .bt file with more static obstacles
  double octomap_resolution = 0.1;             // m, for the map built from static_obstacles
  // The box every agent stays in (floor, ceiling, walls). Without a `workspace` key:
  // defaultWorkspace(agents). An unbounded face is -inf / inf.
  Workspace workspace = Workspace::unbounded();
};

// Height of the default ceiling above the highest start or goal box (m).
inline constexpr double kDefaultCeilingClearance = 2.0;
// The workspace of a scenario without a `workspace` key: the floor z = 0, a ceiling
// kDefaultCeilingClearance above the highest top of a start or goal box (room to climb over
// an agent or obstacle, not to leave the scene upwards), no walls.
Workspace defaultWorkspace(const std::vector<AgentSpec>& agents);

// Boxes overlap when |delta_k| < h_a,k + h_b,k on all three axes (touching is allowed).
inline bool boxesOverlap(const Vec3& ca, const Vec3& ha, const Vec3& cb, const Vec3& hb) {
  return ((ca - cb).cwiseAbs().array() < (ha + hb).array()).all();
}

// Limits that keep a scenario file from asking for absurd amounts of work.
inline constexpr int kMaxAgents = 1000;
inline constexpr int kMaxObstacles = 10000;  // dynamic + static
inline constexpr int kFirstStaticId = 1000;  // generated static obstacles get ids from here up
inline constexpr double kMinOctomapResolution = 0.01;  // m
inline constexpr double kMaxOctomapResolution = 10.0;  // m

// Formations (docs/scenarios.md). Every agent flies to the antipodal point.
//   circle: n agents on a circle of `radius` at height z, agent k at angle 2 pi k / n, each to
//           the antipode through (0, 0, z);
//   square: the paper's 8 agents at (+-4, {0, +-4}, 1) and (0, +-4, 1) scaled by radius / 4,
//           at height z (n must be 8), each to (-x, -y, z);
//   sphere: n agents on a Fibonacci lattice on the sphere of `radius` centred at
//           (0, 0, z + radius), each to the antipode through the centre.
// Returns an error message (empty on success) naming the YAML field (formation.type,
// formation.agents, formation.radius, formation.z); 1 <= n <= kMaxAgents. On success *out is
// replaced by agents with ids 0..n-1 and the box/limits of `defaults`; on error it is untouched.
std::string makeFormation(const std::string& formation, int n, double radius, double z,
                          const AgentSpec& defaults, std::vector<AgentSpec>* out);

// Random obstacles for a generated scenario, appended to s->dynamic_obstacles and
// s->static_obstacles; deterministic in `seed` (std::mt19937_64 with explicit uniform formulas,
// so the same on every standard library).
//   dynamic: trefoils with 0.8 m boxes (half-extent 0.4), scale in [0.5, 1.2], slower in
//     +-[1.5, 3], phase in [0, 2 pi), centres uniform in the disc of 0.8 radius around the
//     z-axis at heights zm +- 0.5 (zm: mean height of the starts and goals; 1 without agents).
//     The whole orbit keeps 0.3 m (less a sampling tolerance of 0.02 m) between its box and the
//     box of every agent start and goal, for all t.
//   pillars: static boxes of half-extent (0.2, 0.2, 2) centred at z = 2, centres uniform in the
//     same disc, at least 0.6 m (box to box) from every start and goal.
// Obstacle ids are the first unused ones from 0 (dynamic) and from kFirstStaticId (static). A
// candidate that is not clear is redrawn, up to a fixed number of draws; when that runs out,
// fewer obstacles than asked are added (compare the sizes to detect it). Does nothing with
// negative counts or a radius that is not finite and > 0; counts are capped at kMaxObstacles.
void addRandomObstacles(int dynamic, int pillars, double radius, unsigned seed, Scenario* s);

// Random obstacles of one kind with their centres in a box region (obstacles.random_groups[];
// docs/scenarios.md, "Random groups"): the distributions of the MADER paper's worlds.
enum class RandomKind {
  kTrefoil,  // dynamic: Trefoil{scale, slower, phi, centre}, phi uniform in [-2 pi, 2 pi]
  kPillar,   // static: a box that does not move
  kUpDown,   // dynamic: the "wave in z" z = -A sin(t / k + phi) + z0, phi uniform in
             // [-2 pi, 2 pi]: UpDown{centre, A, period 2 pi k, phase phi + pi}
};

struct RandomGroup {
  RandomKind kind = RandomKind::kTrefoil;
  int count = 0;                           // in [0, kMaxObstacles]
  Vec3 region_min = Vec3::Zero();          // m: centres uniform in [min, max] per axis
  Vec3 region_max = Vec3::Zero();          // m: >= min (equal: that coordinate is fixed)
  Vec3 half_extent = Vec3::Constant(0.4);  // m, > 0
  double scale = 1.0;                      // trefoil: s (m), > 0
  double slower = 1.0;                     // trefoil, updown: k (s/rad), > 0
  double amplitude = 1.0;                  // updown: A (m), >= 0
  // m, >= 0: between the obstacle's box, over its whole motion, and every start and goal box.
  double clearance = 0.3;
};

// m: the trefoil orbit check is exact to this (per axis); see addRandomObstacles.
inline constexpr double kOrbitSampleTolerance = 0.02;

// Empty when g can be drawn: count in [0, kMaxObstacles], finite values, half_extent > 0,
// scale > 0, slower > 0, amplitude >= 0, clearance >= 0, region_min <= region_max per axis.
// The message names the key ("region: min [0, 0, 1] must be <= max [1, 1, 0] on every axis").
std::string validateRandomGroup(const RandomGroup& g);

// Appends each group's obstacles to s (trefoils and up-down bars to s->dynamic_obstacles,
// pillars to s->static_obstacles), in the order of the groups; deterministic in `seed` with
// one std::mt19937_64(seed) for all groups and the uniform formulas of addRandomObstacles. Per
// candidate: the centre's x, y and z (one draw each, u in [0, 1): min + (max - min) u), then
// phi (trefoil, updown) as -2 pi + 4 pi u. A candidate whose box comes within `clearance` of a
// start or goal box at any t is redrawn (an up-down box sweeps the box of half-extent
// half_extent + (0, 0, A), checked exactly; a trefoil's orbit is sampled as in
// addRandomObstacles, with the clearance widened by kOrbitSampleTolerance so that the
// clearance holds between the samples too), up to the same bounded number of draws as
// addRandomObstacles; when they run out the group stops short. Ids as addRandomObstacles'.
// Returns the number placed per group (a group that fails validateRandomGroup places none;
// once a group stops short, the later groups place none either).
std::vector<int> addRandomGroups(const std::vector<RandomGroup>& groups, unsigned seed,
                                 Scenario* s);

// Parses YAML text (the format is in docs/scenarios.md), expands the formation and the random
// obstacles, and validates the result (validateScenario). Errors name the field and the line:
// "agents[2].start (line 9): expected a list of exactly 3 numbers, got 2". Unknown and
// duplicate keys are errors. On error *out is unspecified. Never throws.
std::string parseScenario(const std::string& yaml_text, Scenario* out);
// Reads and parses a file. Errors are as parseScenario's, without the path (callers add it). A
// relative `octomap` is resolved against the file's folder (stored as an absolute path) and
// must exist. Without `name` the name is the file's stem.
std::string loadScenario(const std::string& path, Scenario* out);
// Writes a scenario back as YAML (through YAML::Emitter, from the schema) that parseScenario
// reads to the same values (bit for bit): explicit agents and obstacles (no formation, no
// random section), numbers in their shortest exact form.
std::string toYaml(const Scenario& s);
// The schema as markdown tables, one row per key (path, type, range, default, meaning): the
// "Keys" section of docs/scenarios.md is this text (a test keeps them equal;
// `mader-scenario --schema` prints it).
std::string schemaMarkdown();
// Checks a scenario: at least one agent and at most kMaxAgents, at most kMaxObstacles
// obstacles, ids >= 0 and unique (agents among agents, obstacles among all obstacles), finite
// values, positive sizes and limits, obstacle models valid (Model::validate), dynamic obstacles
// moving (trefoil or up-down) and static ones Static, starts not overlapping each other or any
// obstacle at t = 0, goals not overlapping each other or any static obstacle (boxesOverlap),
// every start and goal box inside the workspace (Workspace::containsBox), and every value in
// its schema range (goal_radius > 0, timeout > 0, octomap_resolution in
// [kMinOctomapResolution, kMaxOctomapResolution], ...). The message names what failed, e.g.
// "agents[1] (id 1): start [0.2, 0.1, 1] overlaps the start of agents[0] (id 0) [0, 0, 1]".
std::string validateScenario(const Scenario& s);

}  // namespace mader::scenario
