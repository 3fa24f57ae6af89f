// Order statistics of samples (timings, figures of runs): the one quantile definition of the
// project, used by the monitor's report, the benchmark and the agent's log (the launcher's results
// tables, launcher/mader_launch/results.py, compute it the same way in Python).
#pragma once

#include <limits>
#include <vector>

namespace mader {

// The quantile q in [0, 1] of the finite values: with the n finite values sorted,
// x_(0) <= ... <= x_(n-1), it interpolates linearly between the closest ranks at the position
// q (n - 1) (Hyndman and Fan's definition 7, the default of R and NumPy): q = 0 is the
// minimum, q = 1 the maximum, q = 0.5 the median (the mean of the two middle values when n is
// even). Non-finite values (NaN, +-inf) are left out. NaN when no finite value is left or q is
// outside [0, 1] (or NaN).
double quantile(std::vector<double> values, double q);

// count, mean, median (q 0.5), p95 (q 0.95) and max of the finite values, by the definition
// above; count 0 and NaN elsewhere when there is none.
struct Summary {
  int count = 0;
  double mean = std::numeric_limits<double>::quiet_NaN();
  double median = std::numeric_limits<double>::quiet_NaN();
  double p95 = std::numeric_limits<double>::quiet_NaN();
  double max = std::numeric_limits<double>::quiet_NaN();
};
Summary summarize(std::vector<double> values);

}  // namespace mader
