// The control-point step of the alternating scheme (planes fixed): its callbacks and its SLSQP solve.
#include "optimizer_step.hpp"

#include <algorithm>
#include <nlopt.hpp>

namespace mader::internal {

void QStep::start(const std::vector<double>& x) {
  full = x;
  grad_full.resize(full.size());
  timed_out = false;
  evals = 0;
  best_xq.clear();
  best_f = HUGE_VAL;
}

void QStep::checkDeadline() {
  if (std::chrono::steady_clock::now() > deadline) {
    timed_out = true;
    throw nlopt::forced_stop();
  }
}

void QStep::consider(const double* xq, double worst, double f) {
  if (worst > tol) return;
  if (std::isnan(f)) f = nlp->objective(full.data(), nullptr);
  if (f < best_f) {
    best_f = f;
    best_xq.assign(xq, xq + nq);
  }
}

double qObjective(unsigned n, const double* xq, double* grad, void* data) {
  auto* s = static_cast<QStep*>(data);
  s->checkDeadline();
  if (grad) ++s->evals;
  std::copy(xq, xq + n, s->full.begin());
  const double f = s->nlp->objective(s->full.data(), grad ? s->grad_full.data() : nullptr);
  if (grad) {
    Eigen::Map<Eigen::VectorXd>(grad, n) =
        Eigen::Map<const Eigen::VectorXd>(s->grad_full.data(), n) * s->f_scale;
  }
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

}  // namespace mader::internal
