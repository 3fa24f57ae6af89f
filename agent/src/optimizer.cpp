#include "mader/optimizer.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <nlopt.hpp>

#include "mader/basis.hpp"

namespace mader {

const char* toString(OptimizerKind k) {
  switch (k) {
    case OptimizerKind::kAuglagMma: return "auglag-mma";
    case OptimizerKind::kMma: return "mma";
    case OptimizerKind::kSlsqp: return "slsqp";
  }
  return "unknown";
}

bool parseOptimizer(const std::string& s, OptimizerKind* out) {
  if (s == "auglag-mma") *out = OptimizerKind::kAuglagMma;
  else if (s == "mma") *out = OptimizerKind::kMma;
  else if (s == "slsqp") *out = OptimizerKind::kSlsqp;
  else return false;
  return true;
}

TrajectoryNlp::TrajectoryNlp(const OptimizerProblem& p, const OptimizerOptions& o)
    : p_(p), o_(o), maps_(p.num_pol, p.dt, p.basis) {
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
  std::vector<Vec3> q;
  controlPoints(x, &q);
  if (jac != nullptr) std::memset(jac, 0, sizeof(double) * nc_ * nv_);
  int row = 0;
  auto J = [&](int r, int col) -> double& { return jac[static_cast<size_t>(r) * nv_ + col]; };
  // Position points of every interval (centred).
  std::vector<Mat34> P(p_.num_pol);
  for (int j = 0; j < p_.num_pol; ++j) {
    Mat34 Q;
    for (int m = 0; m < 4; ++m) Q.col(m) = q[j + m];
    P[j] = Q * maps_.pos[j];
  }
  // 1. plane separation
  for (size_t k = 0; k < p_.pairs.size(); ++k) {
    const int j = p_.pairs[k].interval;
    const int pv = 3 * nfree_ + 4 * static_cast<int>(k);
    const Vec3 nn(x[pv], x[pv + 1], x[pv + 2]);
    const double d = x[pv + 3];
    const Points3& H = hulls_[k];
    for (Eigen::Index i = 0; i < H.cols(); ++i, ++row) {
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
        for (int m = 0; m < 4; ++m) {
          const int b = var(j + m);
          if (b < 0) continue;
          for (int a = 0; a < 3; ++a) J(row, 3 * b + a) += nn[a] * maps_.pos[j](m, kk);
        }
      }
    }
  }
  // 2. sphere S: (||p||^2 - r^2) / r^2 <= 0
  const double r2 = p_.radius * p_.radius;
  for (int j = 0; j < p_.num_pol; ++j) {
    for (int kk = 0; kk < 4; ++kk, ++row) {
      const Vec3 v = P[j].col(kk);
      c[row] = (v.squaredNorm() - r2) / r2;
      if (jac) {
        for (int m = 0; m < 4; ++m) {
          const int b = var(j + m);
          if (b < 0) continue;
          for (int a = 0; a < 3; ++a) J(row, 3 * b + a) += 2.0 * v[a] * maps_.pos[j](m, kk) / r2;
        }
      }
    }
  }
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
}

double TrajectoryNlp::maxViolation(const double* x) const {
  std::vector<double> c(nc_);
  constraints(x, c.data(), nullptr);
  double worst = 0.0;
  for (double v : c) worst = std::max(worst, v);
  return worst;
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
};

double objectiveCb(unsigned n, const double* x, double* grad, void* data) {
  auto* cb = static_cast<Callback*>(data);
  if (std::chrono::steady_clock::now() > cb->deadline) {
    cb->timed_out = true;
    throw nlopt::forced_stop();
  }
  ++cb->evals;
  const double f = cb->nlp->objective(x, grad);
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
  if (worst <= cb->tol) {
    const double f = cb->nlp->objective(x, nullptr);
    if (f < cb->best_f) {
      cb->best_f = f;
      cb->best_x.assign(x, x + n);
    }
  }
}

}  // namespace

OptimizerResult optimizeTrajectory(const OptimizerProblem& p, const std::vector<Vec3>& q_init,
                                   const std::vector<Plane>& planes_init,
                                   const OptimizerOptions& o, double budget_s) {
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
  // The initial guess itself counts when it is feasible.
  res.initial_violation = nlp.maxViolation(x.data());
  if (res.initial_violation <= o.feasibility_tol) {
    cb.best_x = x;
    cb.best_f = nlp.objective(x.data(), nullptr);
  }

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
      local.set_maxeval(std::max(10, o.max_evaluations / 10));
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
