// One replanning iteration of one agent (docs/design.md#replanning, steps 2-6): the single entry
// point of the planner library. Pure: no DDS, no simulation clock, no threads, no printing.
// The only clock it reads is the steady clock, to honour the time budgets it is given.
#pragma once

#include <string>
#include <vector>

#include "mader/bspline.hpp"
#include "mader/guide.hpp"
#include "mader/kinematics.hpp"  // minimumTime1D, the time allocation
#include "mader/octopus.hpp"
#include "mader/optimizer.hpp"
#include "mader/piecewise.hpp"
#include "mader/samples.hpp"  // TrajectoryKind
#include "mader/types.hpp"

namespace mader {

struct PlannerOptions {
  int num_pol = 4;                          // intervals of each plan (>= 3)
  double radius = 4.0;                      // r: radius of the sphere S around d (m)
  Vec3 v_max = Vec3(3.5, 3.5, 3.5);         // per-axis velocity limit (m/s)
  Vec3 a_max = Vec3(20.0, 20.0, 9.6);       // per-axis acceleration limit (m/s^2)
  Vec3 half_extent = Vec3(0.15, 0.15, 0.15);  // own box half-size (m)
  Basis basis = Basis::kMinvo;              // basis of the collision and limit constraints
  double gamma = 0.1;                       // sampling step of obstacle predictions (s)
  double alloc_factor = 1.0;                // (t_f - t_in) = factor * per-axis minimum time
  double min_duration = 0.3;                // lower bound on t_f - t_in (s)
  double omega = 1000.0;                    // weight of the final-position term
  // The rest point where a plan ends is kept clear of every dynamic obstacle's predicted motion
  // over [t_f, t_f + terminal_hold_s] (s; 0 disables): the agent holds there until its next
  // plan commits, and an obstacle must not run into it meanwhile. Off by default (the paper's
  // problem); mader-agent turns it on (1.5 s), at a cost measured in docs/bench.md.
  double terminal_hold_s = 0.0;
  SearchOptions search;                     // Octopus Search
  OptimizerOptions optimizer;               // NLopt configuration
  // Largest violation of a separation row accepted on the result (the nominal margin is 1,
  // so anything below 1 keeps the sets strictly apart).
  double verify_tol = 1e-2;
  // Radius factor of the one retry after a failed plan (0: no retry); see Planner::plan.
  double fallback_radius_factor = 0.5;
  // The workspace (PlanRequest::workspace) is enforced on a box this much (m) inside the
  // nominal one (the workspace shrunk by half_extent), so the optimizer's feasibility tolerance
  // cannot take the agent's box out of the workspace.
  double workspace_margin = 0.01;
  // A start whose box lies outside the workspace by at most this much (m) is accepted and
  // the plan brings it back in (see docs/planner.md); further out the request is invalid.
  double workspace_start_tolerance = 0.1;

  // Empty when valid, else what is wrong.
  std::string validate() const;
};

// Another object whose trajectory the plan must avoid.
struct OtherTrajectory {
  int id = 0;
  TrajectoryKind kind = TrajectoryKind::kAgent;
  PiecewisePolynomial trajectory;  // holds its last point after the last breakpoint
  Vec3 half_extent = Vec3::Zero();
};

struct PlanRequest {
  double t_in = 0.0;          // start time of the plan (simulation time, s)
  Vec3 p = Vec3::Zero();      // initial state at t_in
  Vec3 v = Vec3::Zero();
  Vec3 a = Vec3::Zero();
  Vec3 terminal_goal = Vec3::Zero();
  std::vector<OtherTrajectory> others;
  std::vector<Box> static_boxes;
  double search_budget_s = 0.0;     // kappa * delta t
  double optimizer_budget_s = 0.0;  // mu * delta t
  // The box the agent's box must stay in (floor, ceiling, walls); unbounded by default.
  Workspace workspace = Workspace::unbounded();
  // A path through the static map to terminal_goal (planGuide, mader/guide.hpp), or empty: the
  // local goal g is where it leaves S (guideExit) instead of the straight projection.
  std::vector<Vec3> guide;
  // s: the terminal hold of this plan (PlannerOptions::terminal_hold_s); negative: the options'.
  double terminal_hold_s = -1.0;
};

enum class PlanStatus {
  kSuccess,
  kInvalidRequest,       // bad options or request; see message
  kSearchFailed,         // the search found no node that passes its checks
  kOptimizerInfeasible,  // no feasible trajectory was found (search guess included)
  kDeadline,             // the optimizer ran out of time before any feasible iterate
};
const char* toString(PlanStatus s);

struct PlanResult {
  PlanStatus status = PlanStatus::kInvalidRequest;
  std::string message;
  ClampedBSpline spline;             // the plan (valid on success)
  PiecewisePolynomial trajectory;    // its exact piecewise-polynomial form
  Vec3 local_goal = Vec3::Zero();    // g: the terminal goal projected onto S, or the guide's exit
  bool goal_is_terminal = false;     // g is the terminal goal itself
  // planes[k] separates interval pairs[k].first from other object pairs[k].second
  // (index into others, then static boxes after them).
  std::vector<std::pair<int, int>> pairs;
  std::vector<Plane> planes;
  int dropped_pairs = 0;             // (object, interval) pairs that cannot reach S
  double setup_ms = 0.0, search_ms = 0.0, opt_ms = 0.0, total_ms = 0.0;
  SearchResult search;               // statistics of the search (q, planes, counts; the
                                     // rejection counts add up over the retry)
  long search_nodes = 0;
  int opt_evaluations = 0;
  OptimizerResult optimizer;         // the optimizer's own result (diagnostics)
  double cost = 0.0;
  bool used_search_guess = false;    // the optimizer failed and the search path was used
  bool fallback_used = false;        // the result comes from the retry with a smaller sphere
};

class Planner {
 public:
  explicit Planner(PlannerOptions options) : options_(std::move(options)) {}
  const PlannerOptions& options() const { return options_; }
  // One replanning iteration. When it fails (search, optimizer or deadline) and at least 10%
  // of the budgets is left, it is retried once with the sphere radius scaled by
  // options.fallback_radius_factor (0 disables the retry).
  PlanResult plan(const PlanRequest& request);

 private:
  PlanResult planAt(const PlanRequest& request, double radius);
  PlannerOptions options_;
  SeparatorLP lp_;
};

// Checks a candidate (control points and planes) against every constraint of the problem
// with nominal limits (velocity and acceleration exactly, separation to sep_tol of its margin
// of 1, the sphere to 1e-2, the workspace to 2 mm of p.workspace and p.rest_workspace, which
// the planner puts workspace_margin inside the nominal box); returns an empty string when it holds, else the first violation.
std::string verifyCandidate(const OptimizerProblem& p, const std::vector<Vec3>& q,
                            const std::vector<Plane>& planes, double sep_tol);

}  // namespace mader
