#include "mader/statistics.hpp"

#include <algorithm>
#include <cmath>

namespace mader {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Leaves the finite values, sorted.
void finiteSorted(std::vector<double>* v) {
  v->erase(std::remove_if(v->begin(), v->end(), [](double x) { return !std::isfinite(x); }),
           v->end());
  std::sort(v->begin(), v->end());
}

double sortedQuantile(const std::vector<double>& v, double q) {
  if (v.empty() || !(q >= 0.0 && q <= 1.0)) return kNaN;
  const double pos = q * static_cast<double>(v.size() - 1);
  const size_t i = static_cast<size_t>(std::floor(pos));
  if (i + 1 >= v.size()) return v.back();
  const double f = pos - static_cast<double>(i);
  return v[i] + f * (v[i + 1] - v[i]);
}

}  // namespace

double quantile(std::vector<double> values, double q) {
  finiteSorted(&values);
  return sortedQuantile(values, q);
}

Summary summarize(std::vector<double> values) {
  Summary s;
  double sum = 0.0;
  for (double x : values) {
    if (std::isfinite(x)) sum += x;
  }
  finiteSorted(&values);
  s.count = static_cast<int>(values.size());
  if (s.count == 0) return s;
  s.mean = sum / s.count;
  s.median = sortedQuantile(values, 0.5);
  s.p95 = sortedQuantile(values, 0.95);
  s.max = values.back();
  return s;
}

}  // namespace mader
