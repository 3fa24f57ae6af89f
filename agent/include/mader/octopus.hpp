// Octopus Search (MADER paper, Alg. 1): an A*-like search over the free control points
// q_3 .. q_{n-2} of a clamped uniform cubic spline that gives the optimizer its initial
// guess (control points and separating planes).
#pragma once

#include <array>
#include <vector>

#include "mader/separator.hpp"
#include "mader/spline_maps.hpp"
#include "mader/types.hpp"

namespace mader {

struct SearchProblem {
  int num_pol = 0;
  double dt = 0.0;
  Vec3 q0, q1, q2;        // fixed by the initial state
  Vec3 goal;              // g, inside the sphere S
  Vec3 center;            // d, the centre of S
  double radius = 0.0;    // r (m)
  Vec3 v_max, a_max;      // per axis
  Basis basis = Basis::kMinvo;
  // hulls[j] lists the obstacle sets C_ij (vertices as columns) of interval j, j < num_pol;
  // hulls[num_pol] (optional) the sets the terminal rest point q_{n-2} must be separated from.
  std::vector<std::vector<const Points3*>> hulls;
  // Optional, same shape as hulls: what each set encloses, for the rejection counts (a set
  // without a kind counts as kUnknown).
  enum class HullKind { kAgent, kDynamicObstacle, kStatic, kUnknown };
  std::vector<std::vector<HullKind>> kinds;
  // The box the basis position points of every interval must stay in, and the box of the
  // rest point q_{n-2} (both shrunk by the agent's half-extent; unbounded by default).
  Workspace workspace = Workspace::unbounded();
  Workspace rest_workspace = Workspace::unbounded();
};

// Why candidates were turned away: one count per rejection, for the first condition that
// failed (docs/planner.md, "Why the search fails in clutter"). Counts add up over searches.
enum class Rejection {
  kSampleSphere,    // condition 4: a sample (grid or goal-directed) outside S
  kNodeSphere,      // condition 4 at expansion: the node itself outside S
  kSphereBasis,     // the interval's basis position points outside S
  kVelocity,        // the interval's basis velocity points beyond v_max
  kAccelEmpty,      // condition 6: no velocity meets v_max and a_max (stopping included)
  kSepAgent,        // condition 1: an interval not separable from another agent's set
  kSepObstacle,     // ... from a dynamic obstacle's set
  kSepStatic,       // ... from a static box
  kSepUnknown,      // ... from a set the problem gave no kind
  kRestAgent,       // conditions 2, 3: the last intervals or the rest point vs an agent
  kRestObstacle,    // ... vs a dynamic obstacle (the rest point: the terminal hold)
  kRestStatic,      // ... vs a static box
  kRestUnknown,     // ... vs a set without a kind
  kVoxel,           // condition 5: the sample's voxel at that level was taken
  kNodeCap,         // a sample dropped at max_nodes
  kLittleProgress,  // a complete path that ended without min_progress
  kTimedOut,        // a search stopped by its time budget
  kExhausted,       // a search that ran out of open nodes
  kWorkspace,       // an interval's basis points or the rest point outside the workspace
  kCount
};
// snake_case names ("sample_sphere", ...), as in dumps and bench tables.
const char* toString(Rejection r);

struct SearchRejections {
  std::array<long, static_cast<size_t>(Rejection::kCount)> n{};
  long& operator[](Rejection r) { return n[static_cast<size_t>(r)]; }
  long operator[](Rejection r) const { return n[static_cast<size_t>(r)]; }
  SearchRejections& operator+=(const SearchRejections& o) {
    for (size_t i = 0; i < n.size(); ++i) n[i] += o.n[i];
    return *this;
  }
  bool operator==(const SearchRejections& o) const { return n == o.n; }
};

struct SearchOptions {
  int samples[3] = {5, 5, 5};   // velocity samples per axis
  double bias = 1.0;            // epsilon in f = g + epsilon h
  double voxel_fraction = 0.5;  // voxel edge (condition 5) as a fraction of the sample spacing
  double goal_tolerance = 0.5;  // m, epsilon'' of line 10
  // Return the first complete path (every check passed up to q_{n-2}) instead of searching
  // on for one within goal_tolerance until the budget runs out: the optimizer pulls q_{n-2}
  // to g anyway, and the budget is better spent there (see docs/planner.md).
  bool stop_at_first_complete = true;
  // ... but only when that path makes progress: it ends at least this fraction of the distance
  // from q_2 to g closer to g. A complete path that barely moves (an agent at rest with another
  // at rest in front of it: staying put costs nothing in g and nothing in h) is kept as the
  // best so far and the search goes on for one that goes around, to the budget.
  double min_progress = 0.25;
  int max_nodes = 200000;       // hard bound on stored nodes
  // Relative tightening of v_max, a_max and r in the search's checks (match the optimizer's
  // limit_margin so that a complete path is feasible for it; the planner sets it so).
  double limit_margin = 1e-4;
};

struct SearchResult {
  bool found_any = false;       // some node beyond q_2 passed every check
  bool reached_goal = false;    // a complete path ended within goal_tolerance
  bool complete = false;        // the returned path reaches level n-2 with every check passed
  bool timed_out = false;
  std::vector<Vec3> q;          // n + 1 control points (padded with the last when incomplete)
  // planes[j][i]: separating plane of interval j from hulls[j][i] (valid where separable);
  // same shape as the problem's hulls.
  std::vector<std::vector<Plane>> planes;
  std::vector<std::vector<bool>> separable;
  double distance_to_goal = 0.0;
  long nodes_expanded = 0;
  long nodes_stored = 0;
  long lp_solves = 0;
  SearchRejections rejections;
};

// Runs the search with a time budget (seconds of steady-clock time).
SearchResult octopusSearch(const SearchProblem& p, const SearchOptions& o, double budget_s,
                           SeparatorLP* lp);

}  // namespace mader
