// The control-point step of alt-auglag-mma: set-up, outer loop, screened rows and the subproblem's Lagrangian.
#include "auglag.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <nlopt.hpp>

namespace mader::internal {

namespace {

constexpr double kAlRho0 = 1e3;
constexpr int kAlMaxOuter = 50;
constexpr double kAlSteady = 1e-3;
constexpr double kAlWarmRho = 1e5;

// a.b over n entries, N of them when N > 0 (the common size, unrolled).
template <int N>
double dot(const double* a, const double* b, int n) {
  double acc = 0.0;
  for (int i = 0; i < (N > 0 ? N : n); ++i) acc += a[i] * b[i];
  return acc;
}

template <int N>
void axpy(double w, const double* x, double* y, int n) {
  for (int i = 0; i < (N > 0 ? N : n); ++i) y[i] += w * x[i];
}

// e with 2^(e - 1) <= x < 2^e, for a positive normal x (frexp's exponent, from the bits).
int exponentOf(double x) {
  uint64_t bits = 0;
  std::memcpy(&bits, &x, sizeof bits);
  return static_cast<int>((bits >> 52) & 0x7ff) - 1022;
}

using Vector = Eigen::Map<Eigen::VectorXd>;
using ConstVector = Eigen::Map<const Eigen::VectorXd>;

}  // namespace

int AlStep::solve(const std::vector<double>& xq, const std::vector<double>& lb,
                  const std::vector<double>& ub, const OptimizerOptions& o, int round,
                  std::vector<double>* lambda, std::vector<OptimizerTraceLine>* trace) {
  const double d = startPoint(xq, lb, ub);
  const double worst0 = startRows();
  if (!(d > 1e-12)) {  // z0 is the unconstrained minimum, hence the answer if it is feasible
    st_->consider(xq.data(), worst0, f0_);
    std::fill(lambda->begin(), lambda->end(), 0.0);
    return 0;
  }
  scaleRows();
  sphereMaps();
  penaltyRows(d, o);
  warmStart(*lambda);
  const int code = outerLoop(o, round, trace);
  std::fill(lambda->begin(), lambda->end(), 0.0);
  if (rho_ > kAlWarmRho) return code;  // an ill-conditioned step: its multipliers are not kept
  for (size_t i = 0; i < qrow_.size(); ++i) (*lambda)[qrow_[i]] = mu_[i] * scale_l_[i];
  return code;
}

double AlStep::startPoint(const std::vector<double>& xq, const std::vector<double>& lb,
                          const std::vector<double>& ub) {
  const int n = st_->nq;
  // First point and its box in z.
  const Eigen::MatrixXd& lt = lt_;
  z0_.assign(n, 0.0);
  zlb_.resize(n);
  zub_.resize(n);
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
      zlb_[3 * b + a] = lo;
      zub_[3 * b + a] = hi;
    }
  // The objective and its gradient at z0, unscaled; the box cut to the ball around z0.
  toQ(z0_.data());
  f0_ = st_->nlp->objective(st_->full.data(), st_->grad_full.data());
  g0_.resize(n);
  whitenRow(st_->grad_full.data(), g0_.data());  // the control points' columns come first
  double d2 = 0.0;
  for (double x : g0_) d2 += x * x;
  const double d = std::sqrt(d2);
  for (int i = 0; i < n; ++i) {
    zlb_[i] = std::max(zlb_[i], z0_[i] - d);
    zub_[i] = std::min(zub_[i], z0_[i] + d);
  }
  return d;
}

double AlStep::startRows() {
  const int n = st_->nq;
  const int m = static_cast<int>(st_->shift.size());
  c0_.resize(m);
  jq_.resize(static_cast<size_t>(m) * n);
  st_->nlp->constraintsQ(st_->full.data(), c0_.data(), jq_.data());
  double worst0 = 0.0;
  for (int r = 0; r < m; ++r) worst0 = std::max(worst0, c0_[r] - st_->shift[r]);
  return worst0;
}

void AlStep::scaleRows() {
  const int n = st_->nq;
  const int m = static_cast<int>(st_->shift.size());
  j0_.resize(static_cast<size_t>(m) * n);
  scale_.assign(m, 1.0);
  for (int r = 0; r < m; ++r) {
    c0_[r] -= st_->shift[r];
    double* jr = &j0_[static_cast<size_t>(r) * n];
    whitenRow(&jq_[static_cast<size_t>(r) * n], jr);
    double n2 = 0.0;
    for (int i = 0; i < n; ++i) n2 += jr[i] * jr[i];
    if (n2 > 1e-24) scale_[r] = std::sqrt(st_->f_scale / n2);
    c0_[r] *= scale_[r];
    for (int i = 0; i < n; ++i) jr[i] *= scale_[r];
  }
}

void AlStep::sphereMaps() {
  sphere_begin_ = st_->nlp->sphereBeginQ();
  sphere_count_ = 4 * (nf_ + 2);  // 4 num_pol (num_pol = free points + 2)
  // The sphere rows' basis points as affine maps of z: v_k = fixed_k + sum_c alpha(k, c) z_c
  // per axis (q_b = sum_c w(b, c) z_c).
  Eigen::MatrixXd coef;
  st_->nlp->sphereVertexMaps(&coef, &sphere_fixed_);
  sphere_alpha_ = coef * w_;
  const double r = st_->nlp->sphereRadius();
  r2_ = r * r;
  sjz_.resize(static_cast<size_t>(sphere_count_) * st_->nq);
}

void AlStep::penaltyRows(double d, const OptimizerOptions& o) {
  const int n = st_->nq;
  const int m = static_cast<int>(st_->shift.size());
  tol_ = o.feasibility_tol * 0.1;
  // Affine rows that cannot reach zero anywhere in the ball |z - z0| <= d, which holds the
  // answer, are left out of the penalty: such a row's largest value over the ball is
  // c0 + |J| d. The sphere's rows are always kept. An iterate counts as a feasible point only
  // inside the ball, where the rows left out hold.
  d_ = d;
  qrow_.clear();
  for (int r = 0; r < m; ++r) {
    if (isSphere(r)) continue;
    const double* jr = &j0_[static_cast<size_t>(r) * n];
    double g2 = 0.0;
    for (int i = 0; i < n; ++i) g2 += jr[i] * jr[i];
    if (c0_[r] + std::sqrt(g2) * d > -tol_ * scale_[r]) qrow_.push_back(r);
  }
  na_ = static_cast<int>(qrow_.size());
  for (int k = 0; k < sphere_count_; ++k) qrow_.push_back(sphere_begin_ + k);
  const int nl = na_ + sphere_count_;
  ja_.resize(na_, n);
  ca_.resize(na_);
  scale_l_.resize(nl);
  for (int i = 0; i < na_; ++i) {
    for (int k = 0; k < n; ++k) ja_(i, k) = j0_[static_cast<size_t>(qrow_[i]) * n + k];
    ca_[i] = c0_[qrow_[i]];
  }
  for (int i = 0; i < nl; ++i) scale_l_[i] = scale_[qrow_[i]];
  cl_.resize(nl);
  gn_.resize(na_);
  for (int i = 0; i < na_; ++i) gn_[i] = ja_.row(i).norm();
}

// Multipliers from the previous step's, the screened-out rows' at 0 (they hold strictly at the
// answer, so theirs is 0).
void AlStep::warmStart(const std::vector<double>& lambda) {
  const int nl = static_cast<int>(qrow_.size());
  mu_ = Eigen::VectorXd::Zero(nl);
  for (int i = 0; i < nl; ++i) mu_[i] = lambda[qrow_[i]] / scale_l_[i];
  rho_ = kAlRho0;
}

int AlStep::outerLoop(const OptimizerOptions& o, int round, std::vector<OptimizerTraceLine>* trace) {
  z_ = z0_;
  cl_.head(na_) = ca_;  // the affine rows at z0
  reference(z_.data());
  double icm_prev = HUGE_VAL;
  double cost_prev = HUGE_VAL, worst_prev = HUGE_VAL;
  int code = 0;
  for (int k = 0; k < kAlMaxOuter && st_->evals < o.max_evaluations; ++k) {
    code = subproblem(&z_, o);
    // Multipliers and penalty, at the subproblem's answer.
    const double cost = costAt(z_.data());
    const double worst = rows(z_.data(), false, cost, true);
    double icm = 0.0;
    bool feasible = true;
    const double mu_max = updateMultipliers(&icm, &feasible);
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
    reference(z_.data());  // the next subproblem starts at z, every row known there
  }
  return code;
}

int AlStep::subproblem(std::vector<double>* z, const OptimizerOptions& o) {
  nlopt::opt local(nlopt::LD_MMA, st_->nq);
  local.set_lower_bounds(zlb_);
  local.set_upper_bounds(zub_);
  local.set_min_objective(&AlStep::lagrangian, this);
  local.set_xtol_rel(o.xtol_rel);
  local.set_ftol_rel(o.ftol_rel);
  local.set_maxeval(std::min(o.local_max_evaluations, o.max_evaluations - st_->evals));
  double value = 0.0;
  try {
    return static_cast<int>(local.optimize(*z, value));
  } catch (const nlopt::roundoff_limited&) {
    return static_cast<int>(nlopt::ROUNDOFF_LIMITED);
  }
}

double AlStep::updateMultipliers(double* icm, bool* feasible) {
  const int nl = na_ + sphere_count_;
  for (int i = 0; i < nl; ++i) {
    *icm = std::max(*icm, std::abs(std::max(cl_[i], -mu_[i] / rho_)) / scale_l_[i]);
    *feasible = *feasible && cl_[i] <= tol_ * scale_l_[i];
    mu_[i] = std::max(0.0, mu_[i] + rho_ * cl_[i]);
  }
  return nl > 0 ? mu_.maxCoeff() : 0.0;
}

// The helpers of an evaluation of the Lagrangian (toQ, edge, candidates, affineRows, sphereRows,
// costAt, penalty) are inline: they run on every evaluation, and out of line their calls cost 2%
// of the step's instructions (callgrind, mixed suite).
inline void AlStep::toQ(const double* z) {
  xq_.assign(st_->nq, 0.0);
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < nf_; ++b) {
      double acc = 0.0;
      for (int c = 0; c < nf_; ++c) acc += w_(b, c) * z[3 * c + a];
      xq_[3 * b + a] = acc;
    }
  std::copy(xq_.begin(), xq_.end(), st_->full.begin());
}

void AlStep::whitenRow(const double* gq, double* gz) const {
  for (int a = 0; a < 3; ++a)
    for (int c = 0; c < nf_; ++c) {
      double acc = 0.0;
      for (int b = 0; b < nf_; ++b) acc += w_(b, c) * gq[3 * b + a];
      gz[3 * c + a] = acc;
    }
}

inline double AlStep::edge(int b) const { return std::ldexp(d_, b - kTop); }

void AlStep::reference(const double* z) {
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
inline int AlStep::candidates(const double* z) const {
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

double AlStep::rows(const double* z, bool gradient, double cost, bool all) {
  const int n = st_->nq;
  toQ(z);
  dz_.resize(n);
  double dz2 = 0.0;
  for (int i = 0; i < n; ++i) {
    dz_[i] = z[i] - z0_[i];
    dz2 += dz_[i] * dz_[i];
  }
  const double worst = sphereRows(z, gradient, affineRows(z, all));
  if (std::sqrt(dz2) <= d_ * (1.0 + 1e-12)) st_->consider(xq_.data(), worst, cost);
  return worst;
}

inline double AlStep::affineRows(const double* z, bool all) {
  const int n = st_->nq;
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
  return worst;
}

inline double AlStep::sphereRows(const double* z, bool gradient, double worst) {
  const int n = st_->nq;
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
  return worst;
}

inline double AlStep::costAt(const double* z) const {
  double f = f0_;
  for (size_t i = 0; i < z0_.size(); ++i) {
    const double d = z[i] - z0_[i];
    f += g0_[i] * d + 0.5 * d * d;
  }
  return f;
}

double AlStep::lagrangian(unsigned un, const double* z, double* grad, void* data) {
  auto* self = static_cast<AlStep*>(data);
  QStep* st = self->st_;
  st->checkDeadline();
  const int n = static_cast<int>(un);
  if (grad) ++st->evals;
  const double f = self->costAt(z);
  if (grad) {
    Vector(grad, n) =
        (ConstVector(self->g0_.data(), n) + ConstVector(z, n) - ConstVector(self->z0_.data(), n)) *
        st->f_scale;
  }
  self->rows(z, grad != nullptr, f);
  double value = f * st->f_scale;
  value += 0.5 * self->rho_ * self->penalty(n, grad);
  return value;
}

// The sum of the squared positive parts of cl + mu / rho over the rows in the penalty: the
// affine rows rows() evaluated (the others are outside it), then the sphere's; with grad, rho
// times each part times its row's gradient added into grad.
inline double AlStep::penalty(int n, double* grad) const {
  const double rho = rho_;
  double pen = 0.0;
  const double* mr = mr_.data();
  for (int k = 0; k < active_; ++k) {
    const int r = row(k);
    const double t = cl_[r] + mr[r];
    if (t <= 0.0) continue;
    pen += t * t;
    if (grad) {
      const double* jr = ja_.data() + static_cast<size_t>(r) * n;
      if (n == 6) {
        axpy<6>(rho * t, jr, grad, n);
      } else {
        axpy<0>(rho * t, jr, grad, n);
      }
    }
  }
  for (int k = 0; k < sphere_count_; ++k) {
    const double t = cl_[na_ + k] + mr[na_ + k];
    if (t <= 0.0) continue;
    pen += t * t;
    if (grad) {
      const double* jr = &sjz_[static_cast<size_t>(k) * n];
      for (int i = 0; i < n; ++i) grad[i] += rho * t * jr[i];
    }
  }
  return pen;
}

}  // namespace mader::internal
