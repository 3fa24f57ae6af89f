// The alternating solvers: planes by the max-margin LP, then the control points with the planes fixed, repeated.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <nlopt.hpp>
#include <optional>

#include "auglag.hpp"
#include "mader/max_margin.hpp"
#include "mader/separator.hpp"
#include "optimizer_solvers.hpp"
#include "optimizer_step.hpp"

namespace mader::internal {

namespace {

using Clock = std::chrono::steady_clock;

// One run of the alternation, from the initial guess to the result.
class Alternation {
 public:
  Alternation(const OptimizerProblem& p, const OptimizerOptions& o, double budget_s)
      : p_(p), o_(o), nlp_(p, o), maps_(p.num_pol, p.dt, p.basis), bases_(p.pairs.size()) {
    deadline_ = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                   std::chrono::duration<double>(std::max(0.0, budget_s)));
  }

  OptimizerResult run(const std::vector<Vec3>& q_init, const std::vector<Plane>& planes_init);

 private:
  // Max-margin planes for q; false if some pair is not strictly separable (plane kept), or,
  // with `timed`, when the deadline passed before every pair was done. Each pair keeps the
  // basis of its last solve to start the next one from (only q moves between rounds); GLPK
  // solves the LP when the dedicated solver gives no answer.
  bool refresh(const std::vector<Vec3>& q, std::vector<Plane>* planes, bool timed);
  // The first point, the rows the steps solve and their scale; the whitening for AUGLAG + MMA
  // (false when the objective's Hessian is not positive definite).
  void start(const std::vector<Vec3>& q_init, const std::vector<Plane>& planes_init);
  bool whiten();
  // One round: planes for q (after the first), the step, and its answer taken when it
  // improves; false when the alternation ends.
  bool round(int round);
  // The step of a round from the control points xq within [lb, ub], by the configured solver.
  void step(int round, const std::vector<double>& xq, const std::vector<double>& lb,
            const std::vector<double>& ub);
  // The returned iterate: the best feasible one (else the last), with its max-margin planes.
  void finish();
  void timedOut() {
    res_.timed_out = true;
    res_.message = "time budget reached";
  }

  const OptimizerProblem& p_;
  const OptimizerOptions& o_;
  const TrajectoryNlp nlp_;
  const SplineMaps maps_;
  Clock::time_point deadline_;
  SeparatorLP lp_;
  std::vector<MaxMarginBasis> bases_;
  OptimizerResult res_;
  std::vector<Vec3> q_;
  std::vector<Plane> planes_;
  double best_f_ = HUGE_VAL;
  std::vector<Vec3> best_q_;
  int nq_ = 0;
  int evals_ = 0;
  std::vector<double> lambda_;  // AUGLAG + MMA: multipliers, round to round
  Eigen::MatrixXd w_, lt_;      // AUGLAG + MMA: w = L^-T, lt = L^T
  QStep st_;
  std::optional<AlStep> al_;
  // A round's first point and bounds (control points; all variables), its best iterate.
  std::vector<double> xq_, lb_, ub_, full_lb_, full_ub_, full_;
  std::vector<Plane> unused_planes_;
};

bool Alternation::refresh(const std::vector<Vec3>& qq, std::vector<Plane>* pl, bool timed) {
  bool all = true;
  for (size_t k = 0; k < p_.pairs.size(); ++k) {
    if (timed && Clock::now() > deadline_) {
      timedOut();
      return false;
    }
    const int j = p_.pairs[k].interval;
    Mat34 Q = Mat34::Zero();
    for (int m = 0; m < 4 && j + m < static_cast<int>(qq.size()); ++m) Q.col(m) = qq[j + m];
    const Points3 own(Q * maps_.pos[j]);
    Plane plane;
    const MaxMarginStatus st = maxMarginPlane(*p_.pairs[k].hull, own, &plane, nullptr, &bases_[k]);
    if (st == MaxMarginStatus::kSeparated ||
        (st == MaxMarginStatus::kFailed &&
         lp_.separateMaxMargin(*p_.pairs[k].hull, own, &plane, nullptr))) {
      (*pl)[k] = plane;
    } else {
      all = false;
    }
  }
  return all;
}

void Alternation::start(const std::vector<Vec3>& q_init, const std::vector<Plane>& planes_init) {
  q_ = q_init;
  planes_ = planes_init;
  refresh(q_, &planes_, false);
  const std::vector<double> x = nlp_.pack(q_, planes_);
  res_.initial_violation = nlp_.maxViolation(x.data());
  if (res_.initial_violation <= o_.feasibility_tol) {
    best_f_ = nlp_.objective(x.data(), nullptr);
    best_q_ = q_;
  }
  // Rows that depend on q (constraintsQ): own-side separation rows, relaxed to
  // n.v + d <= -keep, then sphere, velocity and acceleration rows as they are.
  st_.shift.assign(nlp_.numQRows(), 0.0);
  std::fill(st_.shift.begin(), st_.shift.begin() + 4 * p_.pairs.size(), 1.0 - o_.alternating_keep);
  nq_ = 3 * nlp_.numFreePoints();
  st_.nlp = &nlp_;
  st_.nq = nq_;
  st_.f_scale = 1.0 / std::max(1e-9, nlp_.objective(x.data(), nullptr));
  st_.deadline = deadline_;
  st_.tol = o_.feasibility_tol;
  lambda_.assign(st_.shift.size(), 0.0);
}

bool Alternation::whiten() {
  // L L^T = the objective's Hessian over one axis, w = L^-T.
  const Eigen::LLT<Eigen::MatrixXd> llt(nlp_.objectiveHessianAxis());
  if (llt.info() != Eigen::Success) return false;
  lt_ = llt.matrixU();
  w_ = llt.matrixU().solve(Eigen::MatrixXd::Identity(nq_ / 3, nq_ / 3));  // U = L^T, w = U^-1
  al_.emplace(&st_, w_, lt_);
  return true;
}

OptimizerResult Alternation::run(const std::vector<Vec3>& q_init,
                                 const std::vector<Plane>& planes_init) {
  start(q_init, planes_init);
  if (o_.kind == OptimizerKind::kAlternatingAuglagMma && !whiten()) {
    res_.message = "objective Hessian not positive definite";
    res_.feasible = false;
    res_.q = q_init;
    res_.planes = planes_init;
    return res_;
  }
  res_.message = "converged";
  for (int r = 0; r < o_.alternating_rounds; ++r) {
    if (!round(r)) break;
  }
  finish();
  return res_;
}

bool Alternation::round(int round) {
  if (Clock::now() > deadline_) {
    timedOut();
    return false;
  }
  const bool all_planes = round == 0 ? true : refresh(q_, &planes_, true);
  if (res_.timed_out) return false;
  st_.start(nlp_.pack(q_, planes_));
  xq_.assign(st_.full.begin(), st_.full.begin() + nq_);
  lb_.resize(nq_);
  ub_.resize(nq_);
  nlp_.bounds(st_.full, &full_lb_, &full_ub_);
  for (int i = 0; i < nq_; ++i) {
    lb_[i] = full_lb_[i];
    ub_[i] = full_ub_[i];
    xq_[i] = std::clamp(xq_[i], lb_[i], ub_[i]);
  }
  step(round, xq_, lb_, ub_);
  evals_ += st_.evals;
  if (st_.best_xq.empty() || !all_planes) return false;
  // Accept the best feasible iterate of the round if its planes still separate it.
  full_ = st_.full;
  std::copy(st_.best_xq.begin(), st_.best_xq.end(), full_.begin());
  std::vector<Vec3> q_new;
  nlp_.unpack(full_.data(), &q_new, &unused_planes_);
  const double f_new = st_.best_f;
  const bool improved = f_new < best_f_ * (1.0 - 1e-4) || best_q_.empty();
  if (f_new < best_f_) {
    best_f_ = f_new;
    best_q_ = q_new;
  }
  q_ = q_new;
  return improved && !res_.timed_out;
}

void Alternation::step(int round, const std::vector<double>& xq, const std::vector<double>& lb,
                       const std::vector<double>& ub) {
  try {
    if (al_) {
      res_.nlopt_code = al_->solve(xq, lb, ub, o_, round, &lambda_, o_.trace ? &res_.trace : nullptr);
    } else {
      res_.nlopt_code = slsqpStep(&st_, xq, lb, ub, o_);
      if (o_.trace) {
        OptimizerTraceLine line;
        line.round = round;
        line.evaluations = st_.evals;
        line.cost = st_.best_xq.empty() ? HUGE_VAL : st_.best_f;
        res_.trace.push_back(line);
      }
    }
  } catch (const nlopt::forced_stop&) {
    timedOut();
  } catch (const std::exception& e) {
    res_.message = std::string("nlopt: ") + e.what();
  }
}

void Alternation::finish() {
  res_.evaluations = evals_;
  res_.feasible = !best_q_.empty();
  res_.q = res_.feasible ? best_q_ : q_;
  res_.planes = planes_;
  // The planes of the returned control points: maximum margin, in the margin-1 form.
  if (!refresh(res_.q, &res_.planes, false)) res_.feasible = false;
  const std::vector<double> xr = nlp_.pack(res_.q, res_.planes);
  res_.cost = nlp_.objective(xr.data(), nullptr);
  res_.max_violation = nlp_.maxViolation(xr.data());
  if (res_.max_violation > o_.feasibility_tol) res_.feasible = false;
}

}  // namespace

OptimizerResult optimizeAlternating(const OptimizerProblem& p, const std::vector<Vec3>& q_init,
                                    const std::vector<Plane>& planes_init,
                                    const OptimizerOptions& o, double budget_s) {
  return Alternation(p, o, budget_s).run(q_init, planes_init);
}

}  // namespace mader::internal
