#include "mader/optimizer.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <nlopt.hpp>
#include <stdexcept>

#include "mader/basis.hpp"
#include "mader/max_margin.hpp"
#include "mader/separator.hpp"

namespace mader {

const char* toString(OptimizerKind k) {
  switch (k) {
    case OptimizerKind::kAuglagMma: return "auglag-mma";
    case OptimizerKind::kMma: return "mma";
    case OptimizerKind::kSlsqp: return "slsqp";
    case OptimizerKind::kAlternating: return "alt-slsqp";
    case OptimizerKind::kAlternatingAuglagMma: return "alt-auglag-mma";
  }
  return "unknown";
}

const std::vector<OptimizerKind>& allOptimizers() {
  static const std::vector<OptimizerKind> all = {
      OptimizerKind::kAlternating, OptimizerKind::kAlternatingAuglagMma, OptimizerKind::kAuglagMma,
      OptimizerKind::kMma, OptimizerKind::kSlsqp};
  return all;
}

std::string optimizerNames() {
  std::string out;
  for (OptimizerKind k : allOptimizers()) out += (out.empty() ? "" : ", ") + std::string(toString(k));
  return out;
}

bool parseOptimizer(const std::string& s, OptimizerKind* out) {
  for (OptimizerKind k : allOptimizers()) {
    if (s == toString(k)) {
      *out = k;
      return true;
    }
  }
  return false;
}

TrajectoryNlp::TrajectoryNlp(const OptimizerProblem& p, const OptimizerOptions& o)
    : p_(p), o_(o), maps_(p.num_pol, p.dt, p.basis) {
  if (p.num_pol < 3) throw std::invalid_argument("TrajectoryNlp: num_pol must be >= 3");
  n_ = p.num_pol + 2;
  nfree_ = n_ - 4;  // q_3 .. q_{n-2}
  nv_ = 3 * nfree_ + 4 * static_cast<int>(p.pairs.size());
  for (const SeparationPair& sp : p.pairs) {
    hulls_.push_back(sp.hull->colwise() - p.center);
    nc_ += static_cast<int>(sp.hull->cols()) + 4;
  }
  sep_end_ = nc_;
  nc_ += 4 * p.num_pol;       // sphere
  nc_ += 18 * p.num_pol;      // velocity: 3 points x 3 axes x 2 signs
  nc_ += 6 * (n_ - 2);        // acceleration a_1 .. a_{n-2}
  for (int f = 0; f < 6; ++f) {  // workspace: 4 points per interval, then the rest point
    if (p.workspace.bounded(f)) nc_ += 4 * p.num_pol;
    if (p.rest_workspace.bounded(f)) nc_ += 1;
  }
  for (int j = 0; j < p.num_pol; ++j) {
    jerk_w_.push_back(clampedPositionMatrix(p.num_pol, j).col(0));
  }
  goal_c_ = p.goal - p.center;
}

int TrajectoryNlp::var(int i) const {
  if (i <= 2) return -1;
  return std::min(i, n_ - 2) - 3;
}

void TrajectoryNlp::controlPoints(const double* x, std::vector<Vec3>* q) const {
  q->resize(n_ + 1);
  (*q)[0] = p_.q0 - p_.center;
  (*q)[1] = p_.q1 - p_.center;
  (*q)[2] = p_.q2 - p_.center;
  for (int i = 3; i <= n_; ++i) {
    const int b = var(i);
    (*q)[i] = Vec3(x[3 * b], x[3 * b + 1], x[3 * b + 2]);
  }
}

std::vector<double> TrajectoryNlp::pack(const std::vector<Vec3>& q,
                                        const std::vector<Plane>& planes) const {
  std::vector<double> x(nv_, 0.0);
  for (int b = 0; b < nfree_; ++b) {
    const Vec3 v = q[3 + b] - p_.center;
    x[3 * b] = v.x();
    x[3 * b + 1] = v.y();
    x[3 * b + 2] = v.z();
  }
  for (size_t k = 0; k < p_.pairs.size(); ++k) {
    double* pl = &x[3 * nfree_ + 4 * k];
    pl[0] = planes[k].n.x();
    pl[1] = planes[k].n.y();
    pl[2] = planes[k].n.z();
    pl[3] = planes[k].d + planes[k].n.dot(p_.center);  // offset in centred coordinates
  }
  return x;
}

void TrajectoryNlp::unpack(const double* x, std::vector<Vec3>* q, std::vector<Plane>* planes) const {
  controlPoints(x, q);
  for (Vec3& v : *q) v += p_.center;
  planes->resize(p_.pairs.size());
  for (size_t k = 0; k < p_.pairs.size(); ++k) {
    const double* pl = &x[3 * nfree_ + 4 * k];
    (*planes)[k].n = Vec3(pl[0], pl[1], pl[2]);
    (*planes)[k].d = pl[3] - (*planes)[k].n.dot(p_.center);
  }
}

double TrajectoryNlp::objective(const double* x, double* grad) const {
  std::vector<Vec3> q;
  controlPoints(x, &q);
  if (grad != nullptr) std::fill(grad, grad + nv_, 0.0);
  double f = 0.0;
  for (int j = 0; j < p_.num_pol; ++j) {
    Vec3 jt = Vec3::Zero();
    for (int m = 0; m < 4; ++m) jt += jerk_w_[j][m] * q[j + m];
    f += jt.squaredNorm();
    if (grad != nullptr) {
      for (int m = 0; m < 4; ++m) {
        const int b = var(j + m);
        if (b < 0) continue;
        for (int k = 0; k < 3; ++k) grad[3 * b + k] += 2.0 * jt[k] * jerk_w_[j][m];
      }
    }
  }
  const Vec3 e = q[n_ - 2] - goal_c_;
  f += p_.omega * e.squaredNorm();
  if (grad != nullptr) {
    const int b = var(n_ - 2);
    for (int k = 0; k < 3; ++k) grad[3 * b + k] += 2.0 * p_.omega * e[k];
  }
  return f;
}

void TrajectoryNlp::constraints(const double* x, double* c, double* jac) const {
  evalConstraints(x, c, jac, false);
}

void TrajectoryNlp::constraintsQ(const double* x, double* c, double* jac_q) const {
  evalConstraints(x, c, jac_q, true);
}

void TrajectoryNlp::evalConstraints(const double* x, double* c, double* jac, bool q_only) const {
  std::vector<Vec3> q;
  controlPoints(x, &q);
  // In q-only mode the obstacle-side rows are skipped and the Jacobian has only the
  // control-point columns; plane columns are then written to a scratch sink.
  const int ncols = q_only ? 3 * nfree_ : nv_;
  const int nrows = q_only ? numQRows() : nc_;
  if (jac != nullptr) std::memset(jac, 0, sizeof(double) * nrows * ncols);
  int row = 0;
  double sink = 0.0;
  auto J = [&](int r, int col) -> double& {
    if (col >= ncols) return sink;
    return jac[static_cast<size_t>(r) * ncols + col];
  };
  // Position points of every interval (centred).
  std::vector<Mat34> P(p_.num_pol + 1);  // intervals, then the terminal rest point
  for (int j = 0; j <= p_.num_pol; ++j) {
    Mat34 Q = Mat34::Zero();
    for (int m = 0; m < 4 && j + m <= n_; ++m) Q.col(m) = q[j + m];
    P[j] = Q * maps_.pos[j];
  }
  // 1. plane separation
  for (size_t k = 0; k < p_.pairs.size(); ++k) {
    const int j = p_.pairs[k].interval;
    const int pv = 3 * nfree_ + 4 * static_cast<int>(k);
    const Vec3 nn(x[pv], x[pv + 1], x[pv + 2]);
    const double d = x[pv + 3];
    const Points3& H = hulls_[k];
    for (Eigen::Index i = 0; !q_only && i < H.cols(); ++i, ++row) {
      c[row] = 1.0 - nn.dot(H.col(i)) - d;
      if (jac) {
        for (int a = 0; a < 3; ++a) J(row, pv + a) = -H(a, i);
        J(row, pv + 3) = -1.0;
      }
    }
    for (int kk = 0; kk < 4; ++kk, ++row) {
      c[row] = nn.dot(P[j].col(kk)) + d + 1.0;
      if (jac) {
        for (int a = 0; a < 3; ++a) J(row, pv + a) = P[j](a, kk);
        J(row, pv + 3) = 1.0;
        for (int m = 0; m < 4 && j + m <= n_; ++m) {
          const int b = var(j + m);
          if (b < 0) continue;
          for (int a = 0; a < 3; ++a) J(row, 3 * b + a) += nn[a] * maps_.pos[j](m, kk);
        }
      }
    }
  }
  // 2. sphere S: (||p||^2 - r^2) / r^2 <= 0
  sphereBlock(P, c + row, jac ? jac + static_cast<size_t>(row) * ncols : nullptr, ncols);
  row += 4 * p_.num_pol;
  // 3. velocity: (+-v_a - vmax_a) / vmax_a <= 0 on the basis velocity points
  const Vec3 vmax = p_.v_max * (1.0 - o_.limit_margin);
  for (int j = 0; j < p_.num_pol; ++j) {
    for (int kk = 0; kk < 3; ++kk) {
      Vec3 v = Vec3::Zero();
      for (int m = 0; m < 4; ++m) v += maps_.vel[j](m, kk) * q[j + m];
      for (int a = 0; a < 3; ++a) {
        for (int s = -1; s <= 1; s += 2, ++row) {
          c[row] = (s * v[a] - vmax[a]) / vmax[a];
          if (jac) {
            for (int m = 0; m < 4; ++m) {
              const int b = var(j + m);
              if (b < 0) continue;
              J(row, 3 * b + a) += s * maps_.vel[j](m, kk) / vmax[a];
            }
          }
        }
      }
    }
  }
  // 4. acceleration on the B-spline points a_1 .. a_{n-2} (a_0 is fixed by the start state)
  const Vec3 amax = p_.a_max * (1.0 - o_.limit_margin);
  for (int k = 1; k <= n_ - 2; ++k) {
    Vec3 acc = Vec3::Zero();
    for (int m = 0; m < 3; ++m) acc += maps_.acc[k][m] * q[k + m];
    for (int a = 0; a < 3; ++a) {
      for (int s = -1; s <= 1; s += 2, ++row) {
        c[row] = (s * acc[a] - amax[a]) / amax[a];
        if (jac) {
          for (int m = 0; m < 3; ++m) {
            const int b = var(k + m);
            if (b < 0) continue;
            J(row, 3 * b + a) += s * maps_.acc[k][m] / amax[a];
          }
        }
      }
    }
  }
  // 5. workspace, in metres: lo_a - x_a <= 0 and x_a - hi_a <= 0 (centred coordinates) on the
  // basis position points of every interval, then on the rest point q_{n-2}.
  auto faceRows = [&](const Workspace& w, const Vec3& x_c, int f, auto&& dx) {
    const int a = f / 2;
    const double s = f % 2 == 0 ? -1.0 : 1.0;
    const double bound = (f % 2 == 0 ? w.min[a] : w.max[a]) - p_.center[a];
    c[row] = s * (x_c[a] - bound);
    if (jac) dx(row, a, s);
    ++row;
  };
  for (int f = 0; f < 6; ++f) {
    if (!p_.workspace.bounded(f)) continue;
    for (int j = 0; j < p_.num_pol; ++j) {
      for (int kk = 0; kk < 4; ++kk) {
        faceRows(p_.workspace, P[j].col(kk), f, [&](int r, int a, double s) {
          for (int m = 0; m < 4; ++m) {
            const int b = var(j + m);
            if (b >= 0) J(r, 3 * b + a) += s * maps_.pos[j](m, kk);
          }
        });
      }
    }
  }
  for (int f = 0; f < 6; ++f) {
    if (!p_.rest_workspace.bounded(f)) continue;
    faceRows(p_.rest_workspace, q[n_ - 2], f,
             [&](int r, int a, double s) { J(r, 3 * var(n_ - 2) + a) += s; });
  }
}

void TrajectoryNlp::sphereBlock(const std::vector<Mat34>& P, double* c, double* jac,
                                int ncols) const {
  const double r2 = p_.radius * p_.radius;
  int row = 0;
  for (int j = 0; j < p_.num_pol; ++j) {
    for (int kk = 0; kk < 4; ++kk, ++row) {
      const Vec3 v = P[j].col(kk);
      c[row] = (v.squaredNorm() - r2) / r2;
      if (jac) {
        for (int m = 0; m < 4; ++m) {
          const int b = var(j + m);
          if (b < 0) continue;
          for (int a = 0; a < 3; ++a)
            jac[static_cast<size_t>(row) * ncols + 3 * b + a] += 2.0 * v[a] * maps_.pos[j](m, kk) / r2;
        }
      }
    }
  }
}

void TrajectoryNlp::sphereVertexMaps(Eigen::MatrixXd* coef, std::vector<Vec3>* fixed) const {
  coef->setZero(4 * p_.num_pol, nfree_);
  fixed->assign(4 * p_.num_pol, Vec3::Zero());
  const Vec3 q_fixed[3] = {p_.q0 - p_.center, p_.q1 - p_.center, p_.q2 - p_.center};
  int row = 0;
  for (int j = 0; j < p_.num_pol; ++j) {
    for (int kk = 0; kk < 4; ++kk, ++row) {  // P[j].col(kk) = sum_m q[j + m] pos[j](m, kk)
      for (int m = 0; m < 4; ++m) {
        const int b = var(j + m);
        const double w = maps_.pos[j](m, kk);
        if (b < 0) {
          (*fixed)[row] += w * q_fixed[j + m];
        } else {
          (*coef)(row, b) += w;
        }
      }
    }
  }
}

double TrajectoryNlp::maxViolation(const double* x) const {
  std::vector<double> c(nc_);
  constraints(x, c.data(), nullptr);
  double worst = 0.0;
  for (double v : c) worst = std::max(worst, v);
  return worst;
}

Eigen::MatrixXd TrajectoryNlp::objectiveHessianAxis() const {
  Eigen::MatrixXd h = Eigen::MatrixXd::Zero(nfree_, nfree_);
  for (int j = 0; j < p_.num_pol; ++j) {
    for (int m1 = 0; m1 < 4; ++m1) {
      const int b1 = var(j + m1);
      if (b1 < 0) continue;
      for (int m2 = 0; m2 < 4; ++m2) {
        const int b2 = var(j + m2);
        if (b2 >= 0) h(b1, b2) += 2.0 * jerk_w_[j][m1] * jerk_w_[j][m2];
      }
    }
  }
  h(var(n_ - 2), var(n_ - 2)) += 2.0 * p_.omega;
  return h;
}

void TrajectoryNlp::bounds(const std::vector<double>& x0, std::vector<double>* lb,
                           std::vector<double>* ub) const {
  lb->assign(nv_, 0.0);
  ub->assign(nv_, 0.0);
  const double qb = p_.radius * 1.5 + 1.0;
  for (int i = 0; i < 3 * nfree_; ++i) {
    (*lb)[i] = -qb;
    (*ub)[i] = qb;
  }
  for (int i = 3 * nfree_; i < nv_; ++i) {
    const double b = std::max(1e3, 10.0 * std::abs(x0[i]));
    (*lb)[i] = -b;
    (*ub)[i] = b;
  }
}

namespace {

struct Callback {
  const TrajectoryNlp* nlp;
  std::chrono::steady_clock::time_point deadline;
  double tol;
  int evals = 0;
  bool timed_out = false;
  std::vector<double> best_x;
  double best_f = HUGE_VAL;
  double last_f = HUGE_VAL;
  std::vector<double> last_x;
  double f_scale = 1.0;  // the objective is divided by its value at the initial guess
  std::vector<OptimizerTraceLine>* trace = nullptr;  // AUGLAG's outer iterations, when traced
  bool pending_violation = false;
};

double objectiveCb(unsigned n, const double* x, double* grad, void* data) {
  auto* cb = static_cast<Callback*>(data);
  if (std::chrono::steady_clock::now() > cb->deadline) {
    cb->timed_out = true;
    throw nlopt::forced_stop();
  }
  if (grad != nullptr) ++cb->evals;
  const double f = cb->nlp->objective(x, grad) * cb->f_scale;
  if (grad != nullptr)
    for (unsigned i = 0; i < n; ++i) grad[i] *= cb->f_scale;
  if (grad == nullptr && cb->trace != nullptr) {
    OptimizerTraceLine line;
    line.outer = static_cast<int>(cb->trace->size());
    line.evaluations = cb->evals;
    line.cost = f / cb->f_scale;
    cb->trace->push_back(line);
    cb->pending_violation = true;
  }
  cb->last_f = f;
  cb->last_x.assign(x, x + n);
  return f;
}

void constraintCb(unsigned m, double* result, unsigned n, const double* x, double* grad,
                  void* data) {
  auto* cb = static_cast<Callback*>(data);
  cb->nlp->constraints(x, result, grad);
  double worst = 0.0;
  for (unsigned i = 0; i < m; ++i) worst = std::max(worst, result[i]);
  if (grad == nullptr && cb->pending_violation && !cb->trace->empty()) {
    cb->trace->back().max_violation = worst;
    cb->pending_violation = false;
  }
  if (worst <= cb->tol) {
    const double f = cb->nlp->objective(x, nullptr);
    if (f < cb->best_f) {
      cb->best_f = f;
      cb->best_x.assign(x, x + n);
    }
  }
}

}  // namespace

namespace {

// The control-point step of the alternating scheme: planes fixed, obstacle-side rows dropped
// (they do not depend on q), own-side rows relaxed to n.v + d <= -keep.
struct QStep {
  const TrajectoryNlp* nlp;
  std::vector<double> full;  // full variable vector (planes fixed)
  std::vector<double> shift; // subtracted from those rows
  int nq = 0;
  double f_scale = 1.0;
  std::chrono::steady_clock::time_point deadline;
  bool timed_out = false;
  int evals = 0;  // evaluations with a gradient
  double tol = 0.0;
  std::vector<double> best_xq;
  double best_f = HUGE_VAL;

  void checkDeadline() {
    if (std::chrono::steady_clock::now() > deadline) {
      timed_out = true;
      throw nlopt::forced_stop();
    }
  }
  // Keeps xq (control points, already in `full`) when its worst row is within tol; `f` is its
  // objective when known (NaN: computed here).
  void consider(const double* xq, double worst, double f = std::numeric_limits<double>::quiet_NaN()) {
    if (worst > tol) return;
    if (std::isnan(f)) f = nlp->objective(full.data(), nullptr);
    if (f < best_f) {
      best_f = f;
      best_xq.assign(xq, xq + nq);
    }
  }
};

double qObjective(unsigned n, const double* xq, double* grad, void* data) {
  auto* s = static_cast<QStep*>(data);
  s->checkDeadline();
  if (grad) ++s->evals;
  std::copy(xq, xq + n, s->full.begin());
  std::vector<double> g(grad ? s->full.size() : 0);
  const double f = s->nlp->objective(s->full.data(), grad ? g.data() : nullptr);
  if (grad)
    for (unsigned i = 0; i < n; ++i) grad[i] = g[i] * s->f_scale;
  return f * s->f_scale;
}

void qConstraints(unsigned m, double* result, unsigned n, const double* xq, double* grad,
                  void* data) {
  auto* s = static_cast<QStep*>(data);
  std::copy(xq, xq + n, s->full.begin());
  s->nlp->constraintsQ(s->full.data(), result, grad);
  double worst = 0.0;
  for (unsigned r = 0; r < m; ++r) {
    result[r] -= s->shift[r];
    worst = std::max(worst, result[r]);
  }
  s->consider(xq, worst);
}

// The step by NLopt SLSQP from xq (within [lb, ub]); returns NLopt's code.
int slsqpStep(QStep* st, std::vector<double> xq, const std::vector<double>& lb,
              const std::vector<double>& ub, const OptimizerOptions& o) {
  nlopt::opt opt(nlopt::LD_SLSQP, st->nq);
  opt.set_lower_bounds(lb);
  opt.set_upper_bounds(ub);
  opt.set_min_objective(qObjective, st);
  opt.add_inequality_mconstraint(qConstraints, st,
                                 std::vector<double>(st->shift.size(), o.feasibility_tol * 0.1));
  opt.set_xtol_rel(o.xtol_rel);
  opt.set_ftol_rel(o.ftol_rel);
  opt.set_maxeval(o.alternating_evaluations);
  double f = 0.0;
  return static_cast<int>(opt.optimize(xq, f));
}

// The same step by an augmented Lagrangian whose subproblems NLopt's LD_MMA solves
// (docs/planner.md, decision 13). The step is a convex problem, and it is posed so that MMA, a
// method of separable (diagonal) approximations, sees it well conditioned:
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
// kAlSteady; or at kAlMaxOuter outer iterations, or max_evaluations in all.
constexpr double kAlRho0 = 1e3;
constexpr int kAlMaxOuter = 50;
constexpr double kAlSteady = 1e-3;
constexpr double kAlWarmRho = 1e5;

class AlStep {
 public:
  // w = L^-T and lt = L^T (its inverse), one pair per optimization.
  AlStep(QStep* st, const Eigen::MatrixXd& w, const Eigen::MatrixXd& lt)
      : st_(st), w_(w), lt_(lt), nf_(st->nq / 3) {}

  // lambda: a multiplier per row of constraintsQ (in the rows' own units), the previous
  // step's on entry (zeros for none) and this step's on return.
  int solve(const std::vector<double>& xq, const std::vector<double>& lb,
            const std::vector<double>& ub, const OptimizerOptions& o, int round,
            std::vector<double>* lambda, std::vector<OptimizerTraceLine>* trace) {
    const int n = st_->nq;
    const int m = static_cast<int>(st_->shift.size());
    // First point and its box in z.
    const Eigen::MatrixXd& lt = lt_;
    z0_.assign(n, 0.0);
    std::vector<double> zlb(n), zub(n);
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < nf_; ++b) {
        double lo = 0.0, hi = 0.0, z = 0.0;
        for (int c = 0; c < nf_; ++c) {
          const double e1 = lt(b, c) * lb[3 * c + a], e2 = lt(b, c) * ub[3 * c + a];
          lo += std::min(e1, e2);
          hi += std::max(e1, e2);
          z += lt(b, c) * xq[3 * c + a];
        }
        z0_[3 * b + a] = z;
        zlb[3 * b + a] = lo;
        zub[3 * b + a] = hi;
      }
    // Rows and gradients at z0, unscaled.
    toQ(z0_.data());
    {
      std::vector<double> g(st_->full.size());
      f0_ = st_->nlp->objective(st_->full.data(), g.data());
      g0_.resize(n);
      whitenRow(g.data(), g0_.data());  // the control points' columns come first
    }
    double d2 = 0.0;
    for (double x : g0_) d2 += x * x;
    const double d = std::sqrt(d2);
    for (int i = 0; i < n; ++i) {
      zlb[i] = std::max(zlb[i], z0_[i] - d);
      zub[i] = std::min(zub[i], z0_[i] + d);
    }
    c0_.resize(m);
    std::vector<double> jq(static_cast<size_t>(m) * n);
    st_->nlp->constraintsQ(st_->full.data(), c0_.data(), jq.data());
    double worst0 = 0.0;
    for (int r = 0; r < m; ++r) worst0 = std::max(worst0, c0_[r] - st_->shift[r]);
    if (!(d > 1e-12)) {  // z0 is the unconstrained minimum, hence the answer if it is feasible
      st_->consider(xq.data(), worst0, f0_);
      std::fill(lambda->begin(), lambda->end(), 0.0);
      return 0;
    }
    j0_.resize(static_cast<size_t>(m) * n);
    scale_.assign(m, 1.0);
    for (int r = 0; r < m; ++r) {
      c0_[r] -= st_->shift[r];
      whitenRow(&jq[static_cast<size_t>(r) * n], &j0_[static_cast<size_t>(r) * n]);
      double n2 = 0.0;
      for (int i = 0; i < n; ++i) n2 += j0_[static_cast<size_t>(r) * n + i] * j0_[static_cast<size_t>(r) * n + i];
      if (n2 > 1e-24) scale_[r] = std::sqrt(st_->f_scale / n2);
      c0_[r] *= scale_[r];
      for (int i = 0; i < n; ++i) j0_[static_cast<size_t>(r) * n + i] *= scale_[r];
    }
    sphere_begin_ = st_->nlp->sphereBeginQ();
    sphere_count_ = 4 * (nf_ + 2);  // 4 num_pol (num_pol = free points + 2)
    {
      // The sphere rows' basis points as affine maps of z: v_k = fixed_k + sum_c alpha(k, c) z_c
      // per axis (q_b = sum_c w(b, c) z_c).
      Eigen::MatrixXd coef;
      st_->nlp->sphereVertexMaps(&coef, &sphere_fixed_);
      sphere_alpha_ = coef * w_;
      const double r = st_->nlp->sphereRadius();
      r2_ = r * r;
    }
    sjz_.resize(static_cast<size_t>(sphere_count_) * n);
    tol_ = o.feasibility_tol * 0.1;
    // Affine rows that cannot reach zero anywhere in the ball |z - z0| <= d, which holds the
    // answer, are left out of the penalty: such a row's largest value over the ball is
    // c0 + |J| d. The sphere's rows are always kept. An iterate counts as a feasible point only
    // inside the ball, where the rows left out hold.
    d_ = d;
    // The penalty's rows (the affine ones kept, then the sphere's) by their row of constraintsQ.
    std::vector<int> qrow;
    for (int r = 0; r < m; ++r) {
      if (isSphere(r)) continue;
      double g2 = 0.0;
      for (int i = 0; i < n; ++i) g2 += j0_[static_cast<size_t>(r) * n + i] * j0_[static_cast<size_t>(r) * n + i];
      if (c0_[r] + std::sqrt(g2) * d > -tol_ * scale_[r]) qrow.push_back(r);
    }
    na_ = static_cast<int>(qrow.size());
    for (int k = 0; k < sphere_count_; ++k) qrow.push_back(sphere_begin_ + k);
    const int nl = na_ + sphere_count_;
    ja_.resize(na_, n);
    ca_.resize(na_);
    scale_l_.resize(nl);
    for (int i = 0; i < na_; ++i) {
      for (int k = 0; k < n; ++k) ja_(i, k) = j0_[static_cast<size_t>(qrow[i]) * n + k];
      ca_[i] = c0_[qrow[i]];
    }
    for (int i = 0; i < nl; ++i) scale_l_[i] = scale_[qrow[i]];
    cl_.resize(nl);
    gn_.resize(na_);
    for (int i = 0; i < na_; ++i) gn_[i] = ja_.row(i).norm();

    // Multipliers from the previous step's, the screened-out rows' at 0 (they hold strictly
    // at the answer, so theirs is 0).
    mu_ = Eigen::VectorXd::Zero(nl);
    for (int i = 0; i < nl; ++i) mu_[i] = (*lambda)[qrow[i]] / scale_l_[i];
    rho_ = kAlRho0;
    std::vector<double> z = z0_;
    cl_.head(na_) = ca_;  // the affine rows at z0
    reference(z.data());
    double icm_prev = HUGE_VAL;
    double cost_prev = HUGE_VAL, worst_prev = HUGE_VAL;
    int code = 0;
    for (int k = 0; k < kAlMaxOuter && st_->evals < o.max_evaluations; ++k) {
      nlopt::opt local(nlopt::LD_MMA, n);
      local.set_lower_bounds(zlb);
      local.set_upper_bounds(zub);
      local.set_min_objective(&AlStep::lagrangian, this);
      local.set_xtol_rel(o.xtol_rel);
      local.set_ftol_rel(o.ftol_rel);
      local.set_maxeval(std::min(o.local_max_evaluations, o.max_evaluations - st_->evals));
      double value = 0.0;
      try {
        code = static_cast<int>(local.optimize(z, value));
      } catch (const nlopt::roundoff_limited&) {
        code = static_cast<int>(nlopt::ROUNDOFF_LIMITED);
      }
      // Multipliers and penalty, at the subproblem's answer.
      const double cost = costAt(z.data());
      const double worst = rows(z.data(), false, cost, true);
      double icm = 0.0;
      bool feasible = true;
      for (int i = 0; i < nl; ++i) {
        icm = std::max(icm, std::abs(std::max(cl_[i], -mu_[i] / rho_)) / scale_l_[i]);
        feasible = feasible && cl_[i] <= tol_ * scale_l_[i];
        mu_[i] = std::max(0.0, mu_[i] + rho_ * cl_[i]);
      }
      const double mu_max = nl > 0 ? mu_.maxCoeff() : 0.0;
      if (trace != nullptr) {
        OptimizerTraceLine line;
        line.round = round;
        line.outer = k + 1;
        line.evaluations = st_->evals;
        line.cost = cost;
        line.max_violation = worst;
        line.rho = rho_;
        line.max_multiplier = mu_max;
        line.inner_code = code;
        trace->push_back(line);
      }
      // Converged: feasible, complementary, and the subproblem solved (not cut at its cap).
      if (feasible && icm <= tol_ && code != static_cast<int>(nlopt::MAXEVAL_REACHED)) break;
      // Steady: two outer iterates in a row acceptable (kept as feasible points) whose costs
      // differ by less than kAlSteady; the later outer iterations only tighten the rows.
      if (worst <= st_->tol && worst_prev <= st_->tol &&
          std::abs(cost - cost_prev) <= kAlSteady * std::abs(cost_prev))
        break;
      cost_prev = cost;
      worst_prev = worst;
      if (icm > 0.5 * icm_prev) rho_ *= 10.0;
      icm_prev = icm;
      reference(z.data());  // the next subproblem starts at z, every row known there
    }
    std::fill(lambda->begin(), lambda->end(), 0.0);
    if (rho_ > kAlWarmRho) return code;  // an ill-conditioned step: its multipliers are not kept
    for (int i = 0; i < nl; ++i) (*lambda)[qrow[i]] = mu_[i] * scale_l_[i];
    return code;
  }

 private:
  // z -> control points (into full and xq_).
  void toQ(const double* z) {
    xq_.assign(st_->nq, 0.0);
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < nf_; ++b) {
        double acc = 0.0;
        for (int c = 0; c < nf_; ++c) acc += w_(b, c) * z[3 * c + a];
        xq_[3 * b + a] = acc;
      }
    std::copy(xq_.begin(), xq_.end(), st_->full.begin());
  }
  // A gradient over the control points -> over z.
  void whitenRow(const double* gq, double* gz) const {
    for (int a = 0; a < 3; ++a)
      for (int c = 0; c < nf_; ++c) {
        double acc = 0.0;
        for (int b = 0; b < nf_; ++b) acc += w_(b, c) * gq[3 * b + a];
        gz[3 * c + a] = acc;
      }
  }
  // Orders the affine rows for screening within one subproblem (mu_ and rho_ fixed), from z,
  // where cl_ holds every row: row i can enter the penalty at a point z' only if
  // cl_i + mu_i / rho_ + |J_i| |z' - z| > 0, i.e. only if |z' - z| exceeds its key
  // -(cl_i + mu_i / rho_) / |J_i|. The rows go into buckets by key, bucket b >= 1 holding the
  // keys in [e_b, e_b+1) with e_b = d_ 2^(b - kTop) (the last one the rest), bucket 0 the keys
  // below e_1; in bucket order, the rows that can be in the penalty within a distance delta of
  // z are within the prefix of the buckets whose e_b < delta.
  static constexpr int kBuckets = 24, kTop = 20;
  double edge(int b) const { return std::ldexp(d_, b - kTop); }
  // e with 2^(e - 1) <= x < 2^e, for a positive normal x (frexp's exponent, from the bits).
  static int exponentOf(double x) {
    uint64_t bits = 0;
    std::memcpy(&bits, &x, sizeof bits);
    return static_cast<int>((bits >> 52) & 0x7ff) - 1022;
  }
  void reference(const double* z) {
    zref_.assign(z, z + st_->nq);
    mr_ = mu_ / rho_;
    bucket_.resize(na_);
    std::fill(start_.begin(), start_.end(), 0);
    const double lo = edge(1), hi = edge(kBuckets - 1);
    for (int i = 0; i < na_; ++i) {
      const double s = cl_[i] + mr_[i];
      const double key = gn_[i] > 0.0 ? -s / gn_[i] : (s > 0.0 ? -HUGE_VAL : HUGE_VAL);
      int b = 0;  // also a NaN key: always evaluated
      if (key >= hi) {
        b = kBuckets - 1;
      } else if (key >= lo) {
        b = std::clamp(exponentOf(key / d_) - 1 + kTop, 1, kBuckets - 2);
      }
      bucket_[i] = b;
      ++start_[b + 1];
    }
    for (int b = 0; b < kBuckets; ++b) start_[b + 1] += start_[b];
    std::array<int, kBuckets + 1> next = start_;
    order_.resize(na_);
    for (int i = 0; i < na_; ++i) order_[next[bucket_[i]]++] = i;
  }
  // How many of the ordered rows can be in the penalty at z (a prefix of order_).
  int candidates(const double* z) const {
    double d2 = 0.0;
    for (size_t i = 0; i < zref_.size(); ++i) d2 += (z[i] - zref_[i]) * (z[i] - zref_[i]);
    const double reach = std::sqrt(d2) * (1.0 + 1e-9) + 1e-12;  // rounding of the bound
    // The first bucket whose lower edge is >= reach, and every bucket from it on, is out.
    int first = 1;
    if (reach >= edge(kBuckets - 1)) {
      first = kBuckets;
    } else if (reach > edge(1)) {
      // reach / d_ < 2^e = e_(e + kTop) / d_
      first = std::clamp(exponentOf(reach / d_) + kTop, 1, kBuckets - 1);
    }
    return start_[first];
  }
  // The scaled rows at z into cl_ (affine rows from z0, the sphere's exactly; with `gradient`
  // the sphere's gradients into sjz_); toQ(z) done. With `all` every affine row; otherwise only
  // those that can be in the penalty (order_[0, active_)): the others hold with
  // c <= -mu / rho <= 0 and their entries of cl_ are stale. Returns the worst unscaled row
  // (exact when positive, which is all the callers use), and keeps the point when that is
  // within tolerance.
  double rows(const double* z, bool gradient, double cost, bool all = false) {
    const int n = st_->nq;
    toQ(z);
    dz_.resize(n);
    double dz2 = 0.0;
    for (int i = 0; i < n; ++i) {
      dz_[i] = z[i] - z0_[i];
      dz2 += dz_[i] * dz_[i];
    }
    ordered_ = false;
    bool moved = false;
    double worst = 0.0;
    if (!all) {
      active_ = candidates(z);
      if (2 * active_ > na_ && na_ > 16) {  // too far from the reference: move it here
        all = moved = true;
      } else {
        ordered_ = true;
        for (int k = 0; k < active_; ++k) {
          const int r = order_[k];
          const double* jr = ja_.data() + static_cast<size_t>(r) * n;
          const double c = ca_[r] + (n == 6 ? dot<6>(jr, dz_.data(), n) : dot<0>(jr, dz_.data(), n));
          cl_[r] = c;
          if (c > 0.0) worst = std::max(worst, c / scale_l_[r]);
        }
      }
    }
    if (all) {
      cl_.head(na_).noalias() = ca_ + ja_ * dz_;
      active_ = na_;
      for (int r = 0; r < na_; ++r)
        if (cl_[r] > 0.0) worst = std::max(worst, cl_[r] / scale_l_[r]);
      if (moved) reference(z);
    }
    for (int k = 0; k < sphere_count_; ++k) {
      const int r = sphere_begin_ + k;
      Vec3 v = sphere_fixed_[k];
      for (int c = 0; c < nf_; ++c) v += sphere_alpha_(k, c) * Vec3(z[3 * c], z[3 * c + 1], z[3 * c + 2]);
      cl_[na_ + k] = ((v.squaredNorm() - r2_) / r2_ - st_->shift[r]) * scale_[r];
      if (gradient) {
        double* g = &sjz_[static_cast<size_t>(k) * n];
        const Vec3 dv = (2.0 * scale_[r] / r2_) * v;
        for (int c = 0; c < nf_; ++c)
          for (int a = 0; a < 3; ++a) g[3 * c + a] = dv[a] * sphere_alpha_(k, c);
      }
    }
    for (int k = na_; k < na_ + sphere_count_; ++k) worst = std::max(worst, cl_[k] / scale_l_[k]);
    if (std::sqrt(dz2) <= d_ * (1.0 + 1e-12)) st_->consider(xq_.data(), worst, cost);
    return worst;
  }
  // The k-th affine row that rows() evaluated.
  int row(int k) const { return ordered_ ? order_[k] : k; }
  // a.b over n entries, N of them when N > 0 (the common size, unrolled).
  template <int N>
  static double dot(const double* a, const double* b, int n) {
    double acc = 0.0;
    for (int i = 0; i < (N > 0 ? N : n); ++i) acc += a[i] * b[i];
    return acc;
  }
  template <int N>
  static void axpy(double w, const double* x, double* y, int n) {
    for (int i = 0; i < (N > 0 ? N : n); ++i) y[i] += w * x[i];
  }
  // The objective, unscaled: exactly f0 + g0.(z - z0) + |z - z0|^2 / 2 in these coordinates.
  double costAt(const double* z) const {
    double f = f0_;
    for (size_t i = 0; i < z0_.size(); ++i) {
      const double d = z[i] - z0_[i];
      f += g0_[i] * d + 0.5 * d * d;
    }
    return f;
  }
  bool isSphere(int r) const { return r >= sphere_begin_ && r < sphere_begin_ + sphere_count_; }
  static double lagrangian(unsigned un, const double* z, double* grad, void* data) {
    auto* self = static_cast<AlStep*>(data);
    QStep* st = self->st_;
    st->checkDeadline();
    const int n = static_cast<int>(un);
    if (grad) ++st->evals;
    const double f = self->costAt(z);
    if (grad)
      for (int i = 0; i < n; ++i) grad[i] = (self->g0_[i] + z[i] - self->z0_[i]) * st->f_scale;
    self->rows(z, grad != nullptr, f);
    double value = f * st->f_scale;
    const double rho = self->rho_;
    const int na = self->na_;
    // The affine rows rows() evaluated (the others are outside the penalty), then the sphere's.
    double pen = 0.0;
    const double* mr = self->mr_.data();
    for (int k = 0; k < self->active_; ++k) {
      const int r = self->row(k);
      const double t = self->cl_[r] + mr[r];
      if (t <= 0.0) continue;
      pen += t * t;
      if (grad) {
        const double* jr = self->ja_.data() + static_cast<size_t>(r) * n;
        if (n == 6) {
          axpy<6>(rho * t, jr, grad, n);
        } else {
          axpy<0>(rho * t, jr, grad, n);
        }
      }
    }
    for (int k = 0; k < self->sphere_count_; ++k) {
      const double t = self->cl_[na + k] + mr[na + k];
      if (t <= 0.0) continue;
      pen += t * t;
      if (grad) {
        const double* jr = &self->sjz_[static_cast<size_t>(k) * n];
        for (int i = 0; i < n; ++i) grad[i] += rho * t * jr[i];
      }
    }
    value += 0.5 * rho * pen;
    return value;
  }

  QStep* st_;
  const Eigen::MatrixXd& w_;   // q_axis = w z_axis, w = L^-T
  const Eigen::MatrixXd& lt_;  // L^T
  int nf_;
  std::vector<double> z0_, c0_, j0_, scale_, xq_, sjz_;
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

OptimizerResult optimizeAlternating(const OptimizerProblem& p, const std::vector<Vec3>& q_init,
                                    const std::vector<Plane>& planes_init,
                                    const OptimizerOptions& o, double budget_s) {
  using Clock = std::chrono::steady_clock;
  OptimizerResult res;
  const TrajectoryNlp nlp(p, o);
  const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                           std::chrono::duration<double>(std::max(0.0, budget_s)));
  SeparatorLP lp;
  const SplineMaps maps(p.num_pol, p.dt, p.basis);
  std::vector<Vec3> q = q_init;
  std::vector<Plane> planes = planes_init;
  // Max-margin planes for q; false if some pair is not strictly separable (plane kept), or,
  // with `timed`, when the deadline passed before every pair was done. Each pair keeps the
  // basis of its last solve to start the next one from (only q moves between rounds); GLPK
  // solves the LP when the dedicated solver gives no answer.
  std::vector<MaxMarginBasis> bases(p.pairs.size());
  auto refresh = [&](const std::vector<Vec3>& qq, std::vector<Plane>* pl, bool timed) {
    bool all = true;
    for (size_t k = 0; k < p.pairs.size(); ++k) {
      if (timed && Clock::now() > deadline) {
        res.timed_out = true;
        res.message = "time budget reached";
        return false;
      }
      const int j = p.pairs[k].interval;
      Mat34 Q = Mat34::Zero();
      for (int m = 0; m < 4 && j + m < static_cast<int>(qq.size()); ++m) Q.col(m) = qq[j + m];
      const Points3 own(Q * maps.pos[j]);
      Plane plane;
      const MaxMarginStatus st = maxMarginPlane(*p.pairs[k].hull, own, &plane, nullptr, &bases[k]);
      if (st == MaxMarginStatus::kSeparated ||
          (st == MaxMarginStatus::kFailed &&
           lp.separateMaxMargin(*p.pairs[k].hull, own, &plane, nullptr))) {
        (*pl)[k] = plane;
      } else {
        all = false;
      }
    }
    return all;
  };
  refresh(q, &planes, false);
  std::vector<double> x = nlp.pack(q, planes);
  res.initial_violation = nlp.maxViolation(x.data());
  double best_f = HUGE_VAL;
  std::vector<Vec3> best_q;
  if (res.initial_violation <= o.feasibility_tol) {
    best_f = nlp.objective(x.data(), nullptr);
    best_q = q;
  }
  // Rows that depend on q (constraintsQ): own-side separation rows, relaxed to
  // n.v + d <= -keep, then sphere, velocity and acceleration rows as they are.
  std::vector<double> shift(nlp.numQRows(), 0.0);
  std::fill(shift.begin(), shift.begin() + 4 * p.pairs.size(), 1.0 - o.alternating_keep);
  const int nq = 3 * nlp.numFreePoints();
  const double f_scale = 1.0 / std::max(1e-9, nlp.objective(x.data(), nullptr));
  // Whitening (AUGLAG + MMA): L L^T = the objective's Hessian over one axis, w = L^-T.
  const bool whiten = o.kind == OptimizerKind::kAlternatingAuglagMma;
  Eigen::MatrixXd w, lt;
  if (whiten) {
    const Eigen::LLT<Eigen::MatrixXd> llt(nlp.objectiveHessianAxis());
    if (llt.info() != Eigen::Success) {
      res.message = "objective Hessian not positive definite";
      res.feasible = false;
      res.q = q_init;
      res.planes = planes_init;
      return res;
    }
    lt = llt.matrixU();
    w = llt.matrixU().solve(Eigen::MatrixXd::Identity(nq / 3, nq / 3));  // U = L^T, w = U^-1
  }
  int evals = 0;
  std::vector<double> lambda(shift.size(), 0.0);  // AUGLAG + MMA: multipliers, round to round
  res.message = "converged";
  for (int round = 0; round < o.alternating_rounds; ++round) {
    if (Clock::now() > deadline) {
      res.timed_out = true;
      res.message = "time budget reached";
      break;
    }
    const bool all_planes = round == 0 ? true : refresh(q, &planes, true);
    if (res.timed_out) break;
    QStep st;
    st.nlp = &nlp;
    st.full = nlp.pack(q, planes);
    st.shift = shift;
    st.nq = nq;
    st.f_scale = f_scale;
    st.deadline = deadline;
    st.tol = o.feasibility_tol;
    std::vector<double> xq(st.full.begin(), st.full.begin() + nq);
    std::vector<double> lb(nq), ub(nq);
    {
      std::vector<double> flb, fub;
      nlp.bounds(st.full, &flb, &fub);
      for (int i = 0; i < nq; ++i) {
        lb[i] = flb[i];
        ub[i] = fub[i];
        xq[i] = std::clamp(xq[i], lb[i], ub[i]);
      }
    }
    try {
      if (whiten) {
        AlStep step(&st, w, lt);
        res.nlopt_code = step.solve(xq, lb, ub, o, round, &lambda, o.trace ? &res.trace : nullptr);
      } else {
        res.nlopt_code = slsqpStep(&st, xq, lb, ub, o);
        if (o.trace) {
          OptimizerTraceLine line;
          line.round = round;
          line.evaluations = st.evals;
          line.cost = st.best_xq.empty() ? HUGE_VAL : st.best_f;
          res.trace.push_back(line);
        }
      }
    } catch (const nlopt::forced_stop&) {
      res.timed_out = true;
      res.message = "time budget reached";
    } catch (const std::exception& e) {
      res.message = std::string("nlopt: ") + e.what();
    }
    evals += st.evals;
    if (st.best_xq.empty() || !all_planes) break;
    // Accept the best feasible iterate of the round if its planes still separate it.
    std::vector<double> full = st.full;
    std::copy(st.best_xq.begin(), st.best_xq.end(), full.begin());
    std::vector<Vec3> q_new;
    std::vector<Plane> unused;
    nlp.unpack(full.data(), &q_new, &unused);
    const double f_new = st.best_f;
    const bool improved = f_new < best_f * (1.0 - 1e-4) || best_q.empty();
    if (f_new < best_f) {
      best_f = f_new;
      best_q = q_new;
    }
    q = q_new;
    if (!improved || res.timed_out) break;
  }
  res.evaluations = evals;
  res.feasible = !best_q.empty();
  res.q = res.feasible ? best_q : q;
  res.planes = planes;
  // The planes of the returned control points: maximum margin, in the margin-1 form.
  if (!refresh(res.q, &res.planes, false)) res.feasible = false;
  const std::vector<double> xr = nlp.pack(res.q, res.planes);
  res.cost = nlp.objective(xr.data(), nullptr);
  res.max_violation = nlp.maxViolation(xr.data());
  if (res.max_violation > o.feasibility_tol) res.feasible = false;
  return res;
}

}  // namespace

OptimizerResult optimizeTrajectory(const OptimizerProblem& p, const std::vector<Vec3>& q_init,
                                   const std::vector<Plane>& planes_init,
                                   const OptimizerOptions& o, double budget_s) {
  if (o.kind == OptimizerKind::kAlternating || o.kind == OptimizerKind::kAlternatingAuglagMma) {
    return optimizeAlternating(p, q_init, planes_init, o, budget_s);
  }
  OptimizerResult res;
  const TrajectoryNlp nlp(p, o);
  std::vector<double> x = nlp.pack(q_init, planes_init);
  const unsigned nv = static_cast<unsigned>(nlp.numVariables());
  const unsigned nc = static_cast<unsigned>(nlp.numConstraints());

  Callback cb;
  cb.nlp = &nlp;
  cb.deadline = std::chrono::steady_clock::now() +
                std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                    std::chrono::duration<double>(std::max(0.0, budget_s)));
  cb.tol = o.feasibility_tol;
  cb.trace = o.trace && o.kind == OptimizerKind::kAuglagMma ? &res.trace : nullptr;
  // The initial guess itself counts when it is feasible.
  res.initial_violation = nlp.maxViolation(x.data());
  if (res.initial_violation <= o.feasibility_tol) {
    cb.best_x = x;
    cb.best_f = nlp.objective(x.data(), nullptr);
  }

  cb.f_scale = 1.0 / std::max(1e-9, nlp.objective(x.data(), nullptr));
  std::vector<double> lb, ub;
  nlp.bounds(x, &lb, &ub);
  for (unsigned i = 0; i < nv; ++i) x[i] = std::clamp(x[i], lb[i], ub[i]);
  const std::vector<double> ctol(nc, o.feasibility_tol * 0.1);

  nlopt::algorithm alg = nlopt::LD_MMA;
  if (o.kind == OptimizerKind::kAuglagMma) alg = nlopt::AUGLAG;
  if (o.kind == OptimizerKind::kSlsqp) alg = nlopt::LD_SLSQP;
  try {
    nlopt::opt opt(alg, nv);
    opt.set_lower_bounds(lb);
    opt.set_upper_bounds(ub);
    opt.set_min_objective(objectiveCb, &cb);
    opt.add_inequality_mconstraint(constraintCb, &cb, ctol);
    opt.set_xtol_rel(o.xtol_rel);
    opt.set_ftol_rel(o.ftol_rel);
    opt.set_maxeval(o.max_evaluations);
    opt.set_maxtime(std::max(1e-3, budget_s));
    if (o.kind == OptimizerKind::kMma) {
      // MMA takes its dual solver's settings from the local optimizer.
      nlopt::opt dual(nlopt::LD_MMA, nv);
      dual.set_ftol_rel(o.dual_ftol_rel);
      dual.set_maxeval(o.dual_max_evaluations);
      opt.set_local_optimizer(dual);
    }
    if (o.kind == OptimizerKind::kAuglagMma) {
      nlopt::opt local(nlopt::LD_MMA, nv);
      local.set_xtol_rel(o.xtol_rel);
      local.set_ftol_rel(o.ftol_rel);
      local.set_maxeval(o.local_max_evaluations);
      opt.set_local_optimizer(local);
    }
    double f = 0.0;
    res.nlopt_code = static_cast<int>(opt.optimize(x, f));
    res.message = "nlopt finished";
  } catch (const nlopt::forced_stop&) {
    res.message = "time budget reached";
  } catch (const nlopt::roundoff_limited&) {
    res.message = "nlopt: roundoff limited";
  } catch (const std::exception& e) {
    res.message = std::string("nlopt: ") + e.what();
  }
  res.timed_out = cb.timed_out;
  res.evaluations = cb.evals;
  const std::vector<double>& xr = cb.best_x.empty() ? (cb.last_x.empty() ? x : cb.last_x) : cb.best_x;
  res.feasible = !cb.best_x.empty();
  nlp.unpack(xr.data(), &res.q, &res.planes);
  res.cost = nlp.objective(xr.data(), nullptr);
  res.max_violation = nlp.maxViolation(xr.data());
  return res;
}

}  // namespace mader
