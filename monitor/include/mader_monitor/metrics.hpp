// Safety and performance metrics of a run, computed from what was flown (docs/design.md#monitor),
// not from what the agents say about themselves. Pure: no DDS, no clock, no threads.
//
// Every agent's box is also checked against the scenario's workspace on the same grid.
// Collisions are checked between every pair of agents and between every agent and every
// obstacle (dynamic ones on their true motion from the scenario models, static ones too), on a
// uniform grid of step <= MetricsOptions::step over [t_start, t_end] with both ends included:
// boxes overlap when |delta_k| < h_a,k + h_b,k on all three axes. Pairs are pruned per coarse
// window with a lower bound on their safety ratio (exact bounding boxes of the agents' cubics,
// speed bounds of the obstacle models), and only where the bound shows that the window can hold
// neither an overlap nor the minimum of the ratio; the result equals checking every sample of
// every pair. Arrival, rest and the speed and acceleration maxima are exact per piece of the
// flown path (real roots of the piece's polynomials), and flight distance is the arc length by
// adaptive Gauss-Legendre quadrature per piece.
#pragma once

#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "mader/statistics.hpp"
#include "mader/types.hpp"
#include "mader_monitor/flown.hpp"
#include "mader_scenario/scenario.hpp"

namespace mader::monitor {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The span during which an agent's process was dead: from its kill to its restart, [start,
// end) in simulation seconds; end = +inf when it was never restarted. The vehicle of a dead
// agent flies its last committed trajectory (docs/faults-design.md, "Crashes and restarts").
struct DeadWindow {
  int agent_id = 0;
  double start = kNaN;
  double end = std::numeric_limits<double>::infinity();
};

// A kill or a restart of one agent at simulation time t (s): swap.sh's --kill and --restart.
struct LifeEvent {
  int agent_id = 0;
  double t = kNaN;
};
// "ID@T" (ID a non-negative integer, T a finite number >= 0), swap.sh's spelling. Empty when
// it parsed, else what is wrong; *out is untouched then.
std::string parseLifeEvent(const std::string& text, LifeEvent* out);

// The dead windows of a schedule of kills and restarts: per agent, in time order, a kill opens
// a window and the next restart closes it; a kill never followed by a restart leaves it open to
// +inf. Errors (empty when valid): a time that is not finite or < 0, a restart of an agent that
// is not dead then (never killed, or already restarted), a kill of an agent already dead, a
// kill and a restart of one agent at the same time.
std::string deadWindows(const std::vector<LifeEvent>& kills, const std::vector<LifeEvent>& restarts,
                        std::vector<DeadWindow>* out);

struct MetricsOptions {
  // Sampling step of the collision check (s), > 0. The grid uses the largest spacing <= step
  // that divides [t_start, t_end] evenly.
  double step = 1e-3;
  // Length of the coarse windows over which pairs far apart are skipped (s), > 0.
  double window = 0.1;
  // An agent is at rest when ||v|| < rest_speed (m/s), > 0.
  double rest_speed = 1e-3;
  // Absolute tolerance of the arc length of one piece (m), > 0.
  double distance_tol = 1e-10;
  // At most this many collision events are listed in the report (all are counted), >= 0.
  int max_events = 10000;
  // At most this many grid samples (collision check), > 0.
  long long max_samples = 100000000;
  // When agents were dead (deadWindows): a collision event that involves an agent while it is
  // dead is flagged (CollisionEvent::dead_agent) and counted apart (Report::dead_agent_events).
  // Each window must have a finite start and end >= start.
  std::vector<DeadWindow> dead;

  // Empty when valid, else what is wrong.
  std::string validate() const;
};

// One replanning iteration as reported by an agent.
struct IterationStats {
  int agent_id = 0;
  double t = kNaN;          // simulation time of the iteration (s), NaN when unknown
  double search_ms = kNaN;  // NaN when the stage did not run
  double opt_ms = kNaN;
  double check_ms = kNaN;
  double total_ms = kNaN;
  double cpu_ms = kNaN;     // CPU time of the planning thread over total_ms's span; NaN: unknown
  double budget_ms = kNaN;  // the iteration's wall budget, 1e3 delta_t / rate; NaN: unknown
  // "committed", "search_failed", "optimizer_infeasible", "deadline", "check_failed",
  // "recheck_failed", "over_budget", or anything else (counted under its own name).
  std::string outcome;
};

enum class ObjectKind { kAgent, kDynamicObstacle, kStaticObstacle };
const char* toString(ObjectKind k);

struct ObjectRef {
  ObjectKind kind = ObjectKind::kAgent;
  int id = -1;  // agent id or obstacle id (from the scenario)
};

// A maximal interval of overlap of one pair: the overlapping grid samples are consecutive, and
// start/end are refined by bisection between the grid samples to 1e-9 s (start = t_start or
// end = t_end when the overlap reaches a window end).
struct CollisionEvent {
  ObjectRef a;  // always an agent
  ObjectRef b;
  double start = kNaN;
  double end = kNaN;
  double min_ratio = kNaN;  // deepest point on the grid: min of max_k |delta_k| / sum_k
  double min_ratio_time = kNaN;
  // An agent of the pair was dead (MetricsOptions::dead) at some time of [start, end].
  bool dead_agent = false;
};

// Whether the event involves an agent while it is dead: [e.start, e.end] meets the window
// [w.start, w.end) of a window of e.a, or of e.b when e.b is an agent.
bool involvesDeadAgent(const CollisionEvent& e, const std::vector<DeadWindow>& dead);

// A maximal run of consecutive grid samples at which an agent's box is not inside the
// scenario's workspace (Workspace::containsBox fails).
struct WorkspaceViolation {
  int agent_id = 0;
  double start = kNaN;  // first and last grid sample of the run (s)
  double end = kNaN;
  double depth = kNaN;       // deepest: how far the box passed a face (m), > 0
  double depth_time = kNaN;  // when
  int face = -1;             // which face then (workspaceFaceName: -x, +x, -y, +y, -z, +z)
};

// Where a minimum of the safety ratio occurs. ratio is +inf when there was no pair.
struct SafetyMin {
  double ratio = std::numeric_limits<double>::infinity();
  double time = kNaN;
  ObjectRef a;
  ObjectRef b;
};

struct AgentMetrics {
  int id = 0;
  int messages = 0;  // committed trajectories received (held by its FlownPath)
  // Arrival: the first time after which the agent stays within goal_radius of its goal and at
  // rest (||v|| < rest_speed) until t_end.
  bool reached = false;
  double arrival_time = kNaN;     // absolute (s)
  double completion_time = kNaN;  // arrival_time - t_start (s)
  double distance = 0.0;          // arc length over [t_start, t_end] (m)
  // Entries into rest before the arrival, not counting the rest at the start (a rest that
  // lasts until the arrival is the arrival itself; without an arrival every rest counts).
  int stops = 0;
  std::vector<double> stop_times;        // the start of each stop (s)
  // Departure: the end of the rest at the start (absolute, s); t_start when the agent was not at
  // rest there, NaN when it never left that rest.
  double departure_time = kNaN;
  // Mean velocity of the flight, (p(arrival) - p(departure)) / (arrival - departure) (m/s);
  // NaN unless the agent left its start and reached its goal.
  Vec3 mean_velocity = Vec3::Constant(kNaN);
  Vec3 max_velocity = Vec3::Zero();      // max |v_k| over the window (m/s)
  Vec3 max_acceleration = Vec3::Zero();  // max |a_k| (m/s^2), both sides of every breakpoint
  double velocity_ratio = 0.0;           // max_k max_velocity_k / v_max_k
  double acceleration_ratio = 0.0;       // max_k max_acceleration_k / a_max_k
  // Largest jumps of position and velocity at a piece boundary inside (t_start, t_end]
  // (trajectory switches included): what was published is not continuous with what was flown.
  double max_position_jump = 0.0;  // m
  double max_velocity_jump = 0.0;  // m/s
  // Free-space lower bound: max over axes of minimumTime1D(start_k, 0, goal_k, v_max_k, a_max_k).
  double lower_bound_time = 0.0;
  double time_efficiency = kNaN;  // completion_time / lower_bound_time (NaN if either is 0/NaN)
  int collision_events = 0;       // events involving this agent
  SafetyMin safety;               // the agent's own minimum over its pairs
  // The workspace check on the collision grid: violations (runs) of this agent, and the lowest
  // and highest centre z flown.
  int workspace_violations = 0;
  double min_z = kNaN, max_z = kNaN;
};

struct SwarmMetrics {
  bool all_reached = false;
  double completion_time = kNaN;  // max over agents, from t_start; NaN if one did not arrive
  double total_distance = 0.0;
  int total_stops = 0;
  double lower_bound_time = 0.0;          // max over agents
  double time_efficiency = kNaN;          // completion_time / lower_bound_time
  double collision_free_percent = 100.0;  // % of agents without a collision event
  // From t_start (s): the first and the last departure over the agents that departed (NaN if
  // none did), and the first arrival over the agents that arrived (NaN if none did). The last
  // arrival is completion_time.
  double first_departure = kNaN;
  double last_departure = kNaN;
  double first_arrival = kNaN;
};

// count, mean, median, p95 and max of the finite values (mader/statistics.hpp: median and p95
// interpolate linearly between the closest ranks, quantile q at index q (n - 1)).
using TimeSummary = Summary;

// How much of a core the iterations got while they computed (docs/runtime.md, "Compute share"),
// over one agent's iterations or all of them. Wall and CPU times are over the same span of each
// iteration; the share of an iteration is cpu_ms / total_ms, over the iterations where both are
// finite and total_ms > 0 (1: a core to itself; 0.25: a quarter of one).
struct ComputeShare {
  int iterations = 0;
  TimeSummary wall_ms;          // total_ms
  TimeSummary cpu_ms;           // cpu_ms
  int share_count = 0;          // iterations with a share
  double share_median = kNaN;   // median share
  double share_p5 = kNaN;       // 5% of the iterations got less than this
  double share_total = kNaN;    // sum of cpu_ms / sum of total_ms over those iterations
  TimeSummary budget_ms;        // the wall budget delta_t / rate (ms)
  int over_budget = 0;          // outcome "over_budget"
  int deadline = 0;             // outcome "deadline"
  double over_budget_fraction = kNaN;  // over_budget / iterations
  double deadline_fraction = kNaN;     // deadline / iterations
};
ComputeShare computeShare(const std::vector<IterationStats>& iterations);

// Whether the agents were starved of CPU: the median share below kStarvedShare, or more than
// kStarvedLateFraction of the iterations ended over_budget or at the deadline. reason says which
// figures decided, with their values, also when not starved.
inline constexpr double kStarvedShare = 0.5;
inline constexpr double kStarvedLateFraction = 0.1;
struct Starvation {
  bool starved = false;
  std::string reason;
};
Starvation judgeStarvation(const ComputeShare& share);

struct AgentCompute {
  int iterations = 0;
  int committed = 0;
  ComputeShare share;
};

struct ComputeStats {
  int iterations = 0;
  int committed = 0;
  double commit_rate = kNaN;  // committed / iterations
  TimeSummary search_ms, opt_ms, check_ms, total_ms;
  std::map<std::string, int> outcomes;
  std::map<int, AgentCompute> per_agent;
  ComputeShare share;  // over all agents' iterations
  Starvation starvation;
};

ComputeStats computeStats(const std::vector<IterationStats>& iterations);

struct Report {
  std::string error;  // empty when the inputs were valid; otherwise nothing else is meaningful
  double t_start = kNaN;
  double t_end = kNaN;
  double step = kNaN;                  // grid spacing used (s)
  long long num_samples = 0;           // grid samples
  long long pairs = 0;                 // pairs checked for collisions
  long long pair_samples_checked = 0;  // pair-samples evaluated after pruning

  int collision_events = 0;  // all events
  int agent_agent_events = 0;
  int agent_obstacle_events = 0;
  // Of all events, those that involve an agent while it is dead (involvesDeadAgent); the
  // others, collision_events - dead_agent_events, are the live ones.
  int dead_agent_events = 0;
  std::vector<DeadWindow> dead;        // MetricsOptions::dead, as given
  std::vector<CollisionEvent> events;  // sorted by start, at most max_events
  // Every agent's box against the workspace on the same grid; a run fails on a violation as
  // on a collision.
  int workspace_violations = 0;                         // all runs
  std::vector<WorkspaceViolation> workspace_events;     // by start, at most max_events
  SafetyMin safety;                    // over all pairs
  SafetyMin safety_agent_agent;
  SafetyMin safety_agent_obstacle;
  // The agent-agent minimum with the Euclidean distance of the centres over the sum of the
  // agents' sizes, the size of an agent being its largest half-extent (a sphere's radius for the
  // other planners' spherical agents): min ||p_a - p_b|| / (size_a + size_b), on the same grid.
  // For cubes it is >= the box ratio above and at most sqrt(3) times it.
  SafetyMin safety_agent_agent_euclidean;

  std::vector<AgentMetrics> agents;  // scenario order
  SwarmMetrics swarm;
  ComputeStats compute;

  bool ok() const { return error.empty(); }
};

// agents[i] is what scenario.agents[i] flew. Errors: options invalid, agents.size() differing
// from the scenario's, a window that is not finite or reversed, too many samples, non-finite
// or negative half-extents (or a pair with a zero sum on some axis), invalid obstacle models,
// non-finite goal radius, starts, goals or limits.
Report computeMetrics(const scenario::Scenario& scenario, const std::vector<FlownPath>& agents,
                      double t_start, double t_end, const MetricsOptions& options = {},
                      const std::vector<IterationStats>& iterations = {});

// ---------------------------------------------------------------- series over time

// The run over time on a uniform grid, for plots (docs/plots.md): the separations, every
// agent's position and velocity, every dynamic obstacle's position, and the compute of every
// iteration. The grid is built as computeMetrics builds its own (the largest spacing <= step
// that divides [t_start, t_end] evenly, both ends included), so with the same step the series
// is sampled at exactly the collision check's times.
struct SeriesOptions {
  double step = 0.02;  // grid spacing (s), > 0
  // At most this many grid samples, > 0.
  long long max_samples = 1000000;

  // Empty when valid, else what is wrong.
  std::string validate() const;
};

struct AgentSeries {
  int id = 0;
  Vec3 half_extent = Vec3::Zero();
  Vec3 v_max = Vec3::Zero();  // per axis (m/s)
  Vec3 start = Vec3::Zero();
  Vec3 goal = Vec3::Zero();
  std::vector<Vec3> p;  // flown position at each grid time (m)
  std::vector<Vec3> v;  // flown velocity (m/s)
};

struct ObstacleSeries {
  int id = 0;
  Vec3 half_extent = Vec3::Zero();
  std::vector<Vec3> p;  // true centre at each grid time (m); static obstacles: one entry
};

struct RunSeries {
  std::string error;  // empty when the inputs were valid; otherwise nothing else is meaningful
  double t_start = kNaN;
  double t_end = kNaN;
  double step = kNaN;     // grid spacing used (s)
  std::vector<double> t;  // grid times (s)
  // Per grid time, the smallest box ratio max_k |delta_k| / (h_a,k + h_b,k) over the pairs of
  // each kind (the collision check's measure: < 1 exactly when two boxes overlap, 1 at
  // contact); +inf when there is no pair of that kind.
  std::vector<double> agent_agent;
  std::vector<double> agent_dynamic;  // agent against dynamic obstacle
  std::vector<double> agent_static;   // agent against static obstacle
  std::vector<AgentSeries> agents;    // scenario order
  std::vector<ObstacleSeries> dynamic_obstacles;
  std::vector<ObstacleSeries> static_obstacles;
  // Every iteration with a finite time, per agent id, by time (ties in input order).
  std::map<int, std::vector<IterationStats>> iterations;
  int iterations_without_time = 0;  // left out: t not finite

  bool ok() const { return error.empty(); }
};

// agents[i] is what scenario.agents[i] flew. Errors as computeMetrics's (window, sizes,
// obstacle models, starts, goals, limits), and options invalid or too many samples.
RunSeries computeSeries(const scenario::Scenario& scenario, const std::vector<FlownPath>& agents,
                        double t_start, double t_end, const SeriesOptions& options = {},
                        const std::vector<IterationStats>& iterations = {});

// Non-finite numbers become null.
nlohmann::json toJson(const RunSeries& s);

// Non-finite numbers become null.
nlohmann::json toJson(const Report& r);
nlohmann::json toJson(const ComputeStats& c);
// A summary for the terminal: swarm line, safety, one row per agent, computation.
std::string toTable(const Report& r);

}  // namespace mader::monitor
