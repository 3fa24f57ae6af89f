// The joint solvers: NLopt (AUGLAG + MMA, MMA, SLSQP) over control points and planes at once.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <nlopt.hpp>

#include "optimizer_solvers.hpp"

namespace mader::internal {

namespace {

// What the callbacks share: the problem, the deadline, the best feasible iterate and the last one.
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
  if (grad != nullptr) Eigen::Map<Eigen::VectorXd>(grad, n) *= cb->f_scale;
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

nlopt::algorithm jointAlgorithm(OptimizerKind kind) {
  if (kind == OptimizerKind::kAuglagMma) return nlopt::AUGLAG;
  if (kind == OptimizerKind::kSlsqp) return nlopt::LD_SLSQP;
  return nlopt::LD_MMA;
}

// Sets up opt (of jointAlgorithm(o.kind) over nv variables) for o, its callbacks on cb. (The
// callbacks' data points at opt: it is configured in place, never copied.)
void configureJoint(const OptimizerOptions& o, unsigned nv, unsigned nc,
                    const std::vector<double>& lb, const std::vector<double>& ub, double budget_s,
                    Callback* cb, nlopt::opt* out) {
  nlopt::opt& opt = *out;
  opt.set_lower_bounds(lb);
  opt.set_upper_bounds(ub);
  opt.set_min_objective(objectiveCb, cb);
  opt.add_inequality_mconstraint(constraintCb, cb,
                                 std::vector<double>(nc, o.feasibility_tol * 0.1));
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
}

}  // namespace

OptimizerResult optimizeJoint(const OptimizerProblem& p, const std::vector<Vec3>& q_init,
                              const std::vector<Plane>& planes_init, const OptimizerOptions& o,
                              double budget_s) {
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
  try {
    nlopt::opt opt(jointAlgorithm(o.kind), nv);
    configureJoint(o, nv, nc, lb, ub, budget_s, &cb, &opt);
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

}  // namespace mader::internal
