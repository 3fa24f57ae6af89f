// The nonconvex trajectory optimization of MADER (paper section V-D): minimize
//   sum_j ||jerk term_j||^2 + omega ||q_{n-2} - g||^2
// over the free control points q_3..q_{n-2} (q_{n-1} = q_n = q_{n-2}) and one plane per
// (obstacle, interval) pair, subject to plane separation of the interval's basis points
// from C_ij, the sphere S, per-axis velocity limits on the basis velocity points and per-axis
// acceleration limits on the B-spline acceleration points, and the workspace box on the
// interval's basis position points and on the rest point. Solved with NLopt.
#pragma once

#include <string>
#include <vector>

#include "mader/spline_maps.hpp"
#include "mader/types.hpp"

namespace mader {

enum class OptimizerKind {
  kAuglagMma,  // NLopt AUGLAG with LD_MMA as the local solver (the paper's choice)
  kMma,        // NLopt LD_MMA on the inequality constraints directly
  kSlsqp,      // NLopt LD_SLSQP on the inequality constraints directly
  // Alternating: planes from the maximum-margin LP (GLPK) with the control points fixed,
  // then the control points by NLopt LD_SLSQP with the planes fixed (a small smooth problem:
  // 3 (n - 4) variables), repeated. Every accepted iterate is feasible and lowers the cost.
  kAlternating,
  // The same alternation, the control points solved by NLopt AUGLAG with LD_MMA as its local
  // solver, in whitened coordinates (the objective's Hessian is the identity in them; see
  // docs/planner.md, decision 13).
  kAlternatingAuglagMma,
};
const char* toString(OptimizerKind k);
bool parseOptimizer(const std::string& s, OptimizerKind* out);
const std::vector<OptimizerKind>& allOptimizers();
// "alt-slsqp, alt-auglag-mma, auglag-mma, mma, slsqp": for help texts and error messages.
std::string optimizerNames();

struct SeparationPair {
  // 0 .. num_pol - 1: an interval of the plan; num_pol: the terminal rest point q_{n-2}
  // against where the object will be during a hold window after the plan ends.
  int interval = 0;
  const Points3* hull = nullptr;  // C_ij, vertices as columns
};

struct OptimizerProblem {
  int num_pol = 0;
  double dt = 0.0;
  Vec3 q0, q1, q2;
  Vec3 goal;            // g
  Vec3 center;          // d
  double radius = 0.0;  // r
  Vec3 v_max, a_max;
  Basis basis = Basis::kMinvo;
  double omega = 1000.0;
  std::vector<SeparationPair> pairs;
  // The box the basis position points of every interval must stay in, and the box of the rest
  // point q_{n-2} (both already shrunk by the agent's half-extent; the planner relaxes the
  // first to contain the start, see docs/planner.md). One row per point per bounded face.
  Workspace workspace = Workspace::unbounded();
  Workspace rest_workspace = Workspace::unbounded();
};

struct OptimizerOptions {
  OptimizerKind kind = OptimizerKind::kAlternatingAuglagMma;  // docs/planner.md, decisions 4 and 13
  // Largest constraint violation accepted as feasible, on the normalized constraints
  // (separation rows have margin 1; limits are divided by the limit; sphere by r^2).
  // 1e-3 keeps every accepted iterate strictly separated (margin >= 0.999 of the nominal 1).
  double feasibility_tol = 1e-3;
  // The velocity and acceleration limits are tightened by this relative margin inside the
  // optimizer, so that a result within feasibility_tol still meets the nominal limits.
  double limit_margin = 2e-3;
  // Bounds the dual subproblem of MMA (NLopt's default, 1e-14 and 100000 evaluations, makes a
  // single MMA step take tens of ms with hundreds of constraints).
  double dual_ftol_rel = 1e-8;
  int dual_max_evaluations = 500;
  double xtol_rel = 1e-7;
  double ftol_rel = 1e-9;
  int max_evaluations = 2000;
  // Evaluations per AUGLAG subproblem (MMA on the augmented Lagrangian).
  int local_max_evaluations = 50;
  // Alternating scheme: rounds, SLSQP evaluations per round, and the fraction of the
  // (normalized) half-gap the control points may use up with the planes fixed.
  int alternating_rounds = 6;
  int alternating_evaluations = 60;
  double alternating_keep = 0.05;
  // Fill OptimizerResult::trace (a diagnostic: not part of a plan dump).
  bool trace = false;
};

// One line of the optimizer's trace. AUGLAG's outer iterations are seen as the evaluations it
// makes without a gradient after each subproblem (and once before the first); the other
// solvers give one line per round (alternating) or one in all (joint).
struct OptimizerTraceLine {
  int round = 0;        // alternating round (0 for the joint solvers)
  int outer = 0;        // AUGLAG outer iteration within the round (0: its initial point)
  int evaluations = 0;  // objective evaluations with a gradient so far in this round
  double cost = 0.0;    // objective, unscaled
  double max_violation = 0.0;  // worst row of the problem being solved (the round's rows)
  double rho = 0.0;            // the penalty of the subproblem that ended here (when known)
  double max_multiplier = 0.0; // the largest multiplier after it (when known)
  int inner_code = 0;          // NLopt's code for that subproblem (when known)
};

struct OptimizerResult {
  bool feasible = false;   // a feasible iterate was found (the best one is returned)
  bool timed_out = false;  // stopped by the time budget
  std::vector<Vec3> q;     // n + 1 control points
  std::vector<Plane> planes;
  double cost = 0.0;
  double max_violation = 0.0;      // of the returned iterate
  double initial_violation = 0.0;  // of the initial guess
  int evaluations = 0;
  int nlopt_code = 0;
  std::string message;
  std::vector<OptimizerTraceLine> trace;  // when OptimizerOptions::trace
};

// The nonlinear program, exposed so its gradients can be tested. Internally positions are
// relative to the sphere centre d, which keeps plane offsets and variables well scaled. The
// evaluations use scratch of the object's own: call one object from one thread at a time.
class TrajectoryNlp {
 public:
  // Throws std::invalid_argument when p.num_pol < 3 (no free control point); the planner
  // validates its options first.
  TrajectoryNlp(const OptimizerProblem& p, const OptimizerOptions& o);

  int numVariables() const { return nv_; }
  int numConstraints() const { return nc_; }
  int numFreePoints() const { return nfree_; }

  std::vector<double> pack(const std::vector<Vec3>& q, const std::vector<Plane>& planes) const;
  void unpack(const double* x, std::vector<Vec3>* q, std::vector<Plane>* planes) const;

  // Objective value; gradient (size numVariables()) if grad != nullptr.
  double objective(const double* x, double* grad) const;
  // Constraint values c (size numConstraints(), feasible when <= 0); Jacobian row-major
  // (numConstraints() x numVariables()) if jac != nullptr.
  void constraints(const double* x, double* c, double* jac) const;
  double maxViolation(const double* x) const;
  // The rows that depend on the control points (own-side separation rows, 4 per pair, then
  // sphere, velocity, acceleration and workspace rows, as in constraints()), with the Jacobian over the
  // control-point variables only (numQRows() x 3 numFreePoints(), row-major) if jac_q != nullptr.
  int numQRows() const { return 4 * static_cast<int>(p_.pairs.size()) + nc_ - sep_end_; }
  void constraintsQ(const double* x, double* c, double* jac_q) const;

  // The sphere rows of constraintsQ, rows [sphereBeginQ(), sphereBeginQ() + 4 num_pol) of it
  // (the only ones not linear in the control points): row k is (|v_k|^2 - r^2) / r^2 with
  // r = sphereRadius() and v_k, a basis point of an interval in coordinates centred on the
  // sphere, affine in the free control points: v_k = fixed[k] + sum_b coef(k, b) q_b.
  int sphereBeginQ() const { return 4 * static_cast<int>(p_.pairs.size()); }
  double sphereRadius() const { return p_.radius; }
  void sphereVertexMaps(Eigen::MatrixXd* coef, std::vector<Vec3>* fixed) const;

  // Constraint rows come in families, in this order: [0, sepEnd) plane separation,
  // [sepEnd, sphereEnd) sphere, [sphereEnd, velocityEnd) velocity, [velocityEnd,
  // accelerationEnd) acceleration, [accelerationEnd, numConstraints()) workspace: per
  // interval, per basis point, per bounded face of p.workspace ((lo - x) or (x - hi), in
  // metres), then the rest point per bounded face of p.rest_workspace.
  int sepEnd() const { return sep_end_; }
  int sphereEnd() const { return sep_end_ + 4 * p_.num_pol; }
  int velocityEnd() const { return sphereEnd() + 18 * p_.num_pol; }
  int accelerationEnd() const { return velocityEnd() + 6 * (n_ - 2); }

  // The objective is quadratic in the free control points and the same on every axis: its
  // Hessian over one axis (numFreePoints() x numFreePoints(), free points in order).
  Eigen::MatrixXd objectiveHessianAxis() const;

  // Bounds on the variables for the solver.
  void bounds(const std::vector<double>& x0, std::vector<double>* lb, std::vector<double>* ub) const;

 private:
  struct Rows;  // a cursor over the constraint rows and the Jacobian (optimizer_problem.cpp)
  int var(int i) const;  // variable block of control point i, -1 when fixed
  void evalConstraints(const double* x, double* c, double* jac, bool q_only) const;
  // The control points (centred) into q_, the position points of every interval into P_.
  void controlPoints(const double* x) const;
  void positionPoints() const;
  // One family of rows each, from q_ and P_, at the cursor (which they advance).
  void separationRows(const double* x, bool q_only, Rows* r) const;
  void velocityRows(Rows* r) const;
  void accelerationRows(Rows* r) const;
  void workspaceRows(Rows* r) const;
  // The sphere rows from the position points P (intervals first), into c and, when jac is not
  // null, added into jac (row-major, ncols columns, the control points' columns first).
  void sphereBlock(const std::vector<Mat34>& P, double* c, double* jac, int ncols) const;

  OptimizerProblem p_;
  OptimizerOptions o_;
  SplineMaps maps_;
  std::vector<Points3> hulls_;  // centred copies
  std::vector<Eigen::Vector4d> jerk_w_;  // u^3 column of A_bs(j)
  Vec3 goal_c_;
  int n_ = 0, nfree_ = 0, nv_ = 0, nc_ = 0, sep_end_ = 0;
  // Scratch of the evaluations, sized by the constructor: one TrajectoryNlp serves one thread.
  mutable std::vector<Vec3> q_;    // control points, centred (n + 1)
  mutable std::vector<Mat34> P_;   // position points per interval, then the rest point
  mutable std::vector<double> c_;  // constraint values (maxViolation)
};

// Runs the chosen NLopt configuration from the initial guess, with a time budget, and
// returns the best feasible iterate seen (or the last one when none was feasible).
OptimizerResult optimizeTrajectory(const OptimizerProblem& p, const std::vector<Vec3>& q_init,
                                   const std::vector<Plane>& planes_init,
                                   const OptimizerOptions& o, double budget_s);

}  // namespace mader
