// The control-point step of alt-auglag-mma: an augmented Lagrangian over whitened variables,
// its subproblems solved by NLopt's LD_MMA (docs/planner.md, decision 13).
#pragma once

#include <array>
#include <vector>

#include "optimizer_step.hpp"

namespace mader::internal {

// The step is a convex problem, and it is posed so that MMA, a method of separable (diagonal)
// approximations, sees it well conditioned:
//  - variables z = L^T q per axis, L L^T the objective's Hessian over one axis: the objective
//    is 1/2 |z - z*|^2 + const, z* = z - grad f(z) from any z;
//  - every row divided by the norm of its gradient in z (times 1/sqrt(f_scale)): a signed
//    distance, so the penalty's curvature along a row is rho times the objective's;
//  - every row but the sphere's is affine in z: it is evaluated from its value and gradient at
//    the step's first point, and only the rows in the penalty contribute a gradient; within a
//    subproblem only the rows that can be in the penalty are evaluated (reference());
//  - the sphere's rows are quadratic in z through affine maps of their basis points;
//  - the box z0 +- |z* - z0| contains the answer (the projection of z* onto a convex set that
//    holds z0 is no farther from z0 than z* is), and half its width is MMA's first move limit.
// The outer loop is the PHR method with the Birgin-Martinez rules NLopt's AUGLAG uses
// (mu <- max(0, mu + rho c); rho *= 10 when the infeasibility-complementarity measure did not
// halve), from rho0 = kAlRho0 (relative to the objective's curvature) and the multipliers the
// previous alternation round ended with (0 in the first round, and after a round whose penalty
// grew past kAlWarmRho: such multipliers come from an ill-conditioned step and can be far off);
// it ends when every row is within its tolerance, the measure is too, and the last subproblem
// ended before its evaluation cap; or on two acceptable iterates in a row whose costs agree to
// kAlSteady; or at kAlMaxOuter outer iterations, or max_evaluations in all (auglag.cpp).
// One object serves every round of an optimization; its buffers are sized once.
class AlStep {
 public:
  // w = L^-T and lt = L^T (its inverse), one pair per optimization.
  AlStep(QStep* st, const Eigen::MatrixXd& w, const Eigen::MatrixXd& lt)
      : st_(st), w_(w), lt_(lt), nf_(st->nq / 3) {}

  // lambda: a multiplier per row of constraintsQ (in the rows' own units), the previous
  // step's on entry (zeros for none) and this step's on return.
  int solve(const std::vector<double>& xq, const std::vector<double>& lb,
            const std::vector<double>& ub, const OptimizerOptions& o, int round,
            std::vector<double>* lambda, std::vector<OptimizerTraceLine>* trace);

 private:
  // The set-up of a step, in order: the first point z0 and its box (returns the radius d of
  // the ball that holds the answer), the rows at z0 (returns the worst), their scaling, the
  // sphere's maps, the rows of the penalty (and their multipliers from lambda).
  double startPoint(const std::vector<double>& xq, const std::vector<double>& lb,
                    const std::vector<double>& ub);
  double startRows();
  void scaleRows();
  void sphereMaps();
  void penaltyRows(double d, const OptimizerOptions& o);
  void warmStart(const std::vector<double>& lambda);
  // The outer iterations from z0; returns the last subproblem's NLopt code.
  int outerLoop(const OptimizerOptions& o, int round, std::vector<OptimizerTraceLine>* trace);
  // One subproblem by MMA from z (its answer into z); returns NLopt's code.
  int subproblem(std::vector<double>* z, const OptimizerOptions& o);
  // The multipliers' update at the subproblem's answer z: the measure into *icm, whether every
  // row is within tolerance into *feasible; returns the largest multiplier.
  double updateMultipliers(double* icm, bool* feasible);

  // z -> control points (into full and xq_).
  void toQ(const double* z);
  // A gradient over the control points -> over z.
  void whitenRow(const double* gq, double* gz) const;
  // Orders the affine rows for screening within one subproblem (mu_ and rho_ fixed), from z,
  // where cl_ holds every row: row i can enter the penalty at a point z' only if
  // cl_i + mu_i / rho_ + |J_i| |z' - z| > 0, i.e. only if |z' - z| exceeds its key
  // -(cl_i + mu_i / rho_) / |J_i|. The rows go into buckets by key, bucket b >= 1 holding the
  // keys in [e_b, e_b+1) with e_b = d_ 2^(b - kTop) (the last one the rest), bucket 0 the keys
  // below e_1; in bucket order, the rows that can be in the penalty within a distance delta of
  // z are within the prefix of the buckets whose e_b < delta.
  static constexpr int kBuckets = 24, kTop = 20;
  double edge(int b) const;
  void reference(const double* z);
  // How many of the ordered rows can be in the penalty at z (a prefix of order_).
  int candidates(const double* z) const;
  // The scaled rows at z into cl_ (affine rows from z0, the sphere's exactly; with `gradient`
  // the sphere's gradients into sjz_); toQ(z) done. With `all` every affine row; otherwise only
  // those that can be in the penalty (order_[0, active_)): the others hold with
  // c <= -mu / rho <= 0 and their entries of cl_ are stale. Returns the worst unscaled row
  // (exact when positive, which is all the callers use), and keeps the point when that is
  // within tolerance.
  double rows(const double* z, bool gradient, double cost, bool all = false);
  // The affine rows of rows(): the worst of those evaluated, unscaled; with `all` all of them.
  double affineRows(const double* z, bool all);
  // The sphere's rows of rows() (and their gradients); returns the worst of them and `worst`.
  double sphereRows(const double* z, bool gradient, double worst);
  // The k-th affine row that rows() evaluated.
  int row(int k) const { return ordered_ ? order_[k] : k; }
  // The objective, unscaled: exactly f0 + g0.(z - z0) + |z - z0|^2 / 2 in these coordinates.
  double costAt(const double* z) const;
  bool isSphere(int r) const { return r >= sphere_begin_ && r < sphere_begin_ + sphere_count_; }
  // The subproblem's objective for NLopt (data: the AlStep) and its penalty term.
  static double lagrangian(unsigned un, const double* z, double* grad, void* data);
  double penalty(int n, double* grad) const;

  QStep* st_;
  const Eigen::MatrixXd& w_;   // q_axis = w z_axis, w = L^-T
  const Eigen::MatrixXd& lt_;  // L^T
  int nf_;
  std::vector<double> z0_, c0_, j0_, scale_, xq_, sjz_;
  // The box of the subproblems, and the Jacobian of the rows at z0 over the control points.
  std::vector<double> zlb_, zub_, jq_;
  std::vector<int> qrow_;  // the penalty's rows by their row of constraintsQ
  std::vector<double> z_;  // the outer iterate
  // The sphere's rows: their basis points' affine maps of z, and r^2.
  Eigen::MatrixXd sphere_alpha_;
  std::vector<Vec3> sphere_fixed_;
  double r2_ = 1.0;
  // The rows in the penalty: na_ affine rows (ja_, ca_: gradient and value at z0), then the
  // sphere's; their values cl_, scales scale_l_, multipliers mu_.
  int na_ = 0;
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> ja_;
  Eigen::VectorXd ca_, cl_, scale_l_, mu_;
  // Screening of the affine rows within a subproblem (reference()): their gradients' norms, the
  // point the keys were computed at, the keys, the rows by key and the keys in that order; the
  // rows the last rows() call evaluated (order_[0, active_) when ordered_, else all of them).
  Eigen::VectorXd gn_, dz_, mr_;  // mr_ = mu_ / rho_ of the subproblem
  std::vector<double> zref_;
  std::vector<int> order_, bucket_;
  std::array<int, kBuckets + 1> start_{};  // bucket b is order_[start_[b], start_[b + 1])
  int active_ = 0;
  bool ordered_ = false;
  double d_ = 0.0;  // radius of the ball that holds the answer
  int sphere_begin_ = 0, sphere_count_ = 0;
  double rho_ = 0.0, tol_ = 0.0;
  double f0_ = 0.0;          // the objective at z0, unscaled
  std::vector<double> g0_;   // its gradient in z
};

}  // namespace mader::internal
