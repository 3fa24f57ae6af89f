// The control-point step of the alternating scheme (planes fixed) and its SLSQP solve.
#pragma once

#include <chrono>
#include <cmath>
#include <limits>
#include <vector>

#include "mader/optimizer.hpp"

namespace mader::internal {

// The control-point step of the alternating scheme: planes fixed, obstacle-side rows dropped
// (they do not depend on q), own-side rows relaxed to n.v + d <= -keep. One per optimization,
// started again each round (start()).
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
  std::vector<double> grad_full;  // scratch: the objective's gradient over every variable

  // A new round from the variables x (control points and the round's planes).
  void start(const std::vector<double>& x);
  void checkDeadline();
  // Keeps xq (control points, already in `full`) when its worst row is within tol; `f` is its
  // objective when known (NaN: computed here).
  void consider(const double* xq, double worst, double f = std::numeric_limits<double>::quiet_NaN());
};

// The NLopt objective and constraints of the step over the control points xq (data: a QStep).
double qObjective(unsigned n, const double* xq, double* grad, void* data);
void qConstraints(unsigned m, double* result, unsigned n, const double* xq, double* grad,
                  void* data);

// The step by NLopt SLSQP from xq (within [lb, ub]); returns NLopt's code.
int slsqpStep(QStep* st, std::vector<double> xq, const std::vector<double>& lb,
              const std::vector<double>& ub, const OptimizerOptions& o);

}  // namespace mader::internal
