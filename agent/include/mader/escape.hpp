// The escape: a cheap plan for when the planner cannot deliver one in time (docs/safety.md).
// It needs no search and no optimizer: a few hundred short clamped B-splines from the start
// state to points around it (and to the point where the agent would stop), each timed by the
// smallest knot spacing that meets the limits, checked by conservative sampling against
// everything known, and the one that stays clear of the dynamic obstacles' predictions the
// longest (then the one that ends nearest the goal) is returned. Pure, like the planner.
#pragma once

#include <limits>
#include <vector>

#include "mader/piecewise.hpp"
#include "mader/planner.hpp"
#include "mader/types.hpp"

namespace mader {

// Maximum |velocity| per axis of `traj` over [t0, t1] (exact: per cubic piece the velocity is
// a quadratic, whose extremes are at the ends or at its vertex). Zero outside the breakpoints.
Vec3 maxAxisSpeed(const PiecewisePolynomial& traj, double t0, double t1);
// Maximum |acceleration| per axis over the whole trajectory (exact: linear per piece).
Vec3 maxAxisAcceleration(const PiecewisePolynomial& traj);

// The other objects sampled once on a time grid t0 + k step (k = 0..K, the last sample at or
// past t1), so that many candidate trajectories can be tested cheaply. A test is conservative:
// at each sample the two boxes are compared inflated by how far they can close in half a step
// either side of it (per axis, from exact speed bounds of both over that span, so an agent at
// rest next to a pillar is not taken to touch it), so that a trajectory declared clear over the
// grid does not overlap the object at any time in [t0, t1]; one that is not clear may still
// have been. A sample whose inflated boxes meet is looked at closer before it counts: its span
// is halved, each half tested the same way with its own (smaller) inflation, until a half is
// clear, the boxes overlap at a half's midpoint, or the inflation is below `kRefineTolerance`
// on every axis; so two boxes that stay that far apart are declared clear, while the inflation
// of the grid (at 5 m/s against 4.5 m/s and a 0.02 s step, 9.5 cm) would have declared them
// touching. Trajectories are taken to be continuous (every flown or predicted one is): the
// speed bounds say nothing of a jump between pieces.
class SampledWorld {
 public:
  SampledWorld(const std::vector<OtherTrajectory>& others, const std::vector<Box>& boxes,
               double t0, double t1, double step);

  struct Hit {
    double agent = std::numeric_limits<double>::infinity();     // first time it may touch an agent
    double obstacle = std::numeric_limits<double>::infinity();  // ... a dynamic obstacle's prediction
    double box = std::numeric_limits<double>::infinity();       // ... a static box
    double workspace = std::numeric_limits<double>::infinity(); // ... leave the workspace
  };
  // For each kind of object, a time before which `traj` (a box of half-extent `he`) does not
  // meet any of them (the start of the first sample's span where it may), over [t0, t1];
  // +inf when clear throughout. `workspace`: the box the agent's box must stay in.
  Hit firstHit(const PiecewisePolynomial& traj, const Vec3& he, const Workspace& workspace) const;

  // m: how far apart two boxes may be and still be declared possibly touching (the inflation
  // at which a sample's span is no longer halved).
  static constexpr double kRefineTolerance = 1e-3;

  double t0() const { return t0_; }
  double t1() const { return t1_; }
  double step() const { return step_; }
  // Where the dynamic obstacles' predictions end (the earliest end; +inf without obstacles):
  // beyond it a prediction holds its last point, which says nothing of the obstacle.
  double predictionEnd() const { return prediction_end_; }

 private:
  struct Object {
    TrajectoryKind kind;
    bool is_box = false;
    Vec3 half_extent;
    Points3 speed;  // per-axis speed bounds over each sample's span (one column when still)
    Points3 at;     // positions at the samples (one column when it does not move)
    PiecewisePolynomial trajectory;  // for a closer look (empty when it does not move)
  };
  // The first time in [a, b] at which the box `he` on `traj` may touch `ob` (the start of the
  // first part of the span not shown clear), +inf when the whole span is shown clear.
  static double refine(const PiecewisePolynomial& traj, const Vec3& he, const Object& ob,
                       double a, double b, int depth);
  double t0_, t1_, step_;
  int samples_;
  double prediction_end_ = std::numeric_limits<double>::infinity();
  std::vector<Object> objects_;
};

struct EscapeOptions {
  int num_pol = 4;                      // intervals of each candidate spline (>= 3)
  Vec3 v_max = Vec3::Constant(1.7);
  Vec3 a_max = Vec3::Constant(6.2);
  Vec3 half_extent = Vec3::Constant(0.15);
  std::vector<double> distances = {0.5, 1.0, 2.0, 3.0};  // m from the stop point
  double step = 0.02;                   // s: sampling step of the check
  double lookahead = 6.0;               // s: how far ahead clearance is sought (capped by the predictions)
  std::string validate() const;
};

struct EscapeRequest {
  double t_in = 0.0;  // start time; p, v, a the state there
  Vec3 p = Vec3::Zero(), v = Vec3::Zero(), a = Vec3::Zero();
  Vec3 goal = Vec3::Zero();  // preferred among equally clear candidates: the nearest end
  std::vector<OtherTrajectory> others;
  std::vector<Box> static_boxes;
  Workspace workspace = Workspace::unbounded();
};

struct EscapeResult {
  bool found = false;              // a candidate clear of every agent, box and the workspace
  std::string message;             // why not, when not found (or the request was invalid)
  PiecewisePolynomial trajectory;  // from t_in; holds its last point after its end
  Vec3 target = Vec3::Zero();      // where it ends
  // Clear of every dynamic obstacle's prediction over [t_in, clear_until] (clear_until is the
  // horizon, t_in + lookahead or the predictions' end, when nothing is in the way).
  double clear_until = 0.0;
  double horizon = 0.0;
  int candidates = 0, infeasible = 0, agent_rejected = 0, box_rejected = 0, workspace_rejected = 0;
  double ms = 0.0;
};

EscapeResult planEscape(const EscapeRequest& request, const EscapeOptions& options);

}  // namespace mader
