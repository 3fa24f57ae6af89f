#include "mader/kinematics.hpp"

#include <algorithm>
#include <cmath>

namespace mader {

double minimumTime1D(double x0, double v0, double xf, double v_max, double a_max) {
  const double dx = xf - x0;
  const double stop = v0 * std::abs(v0) / (2.0 * a_max);  // displacement when braking now
  const double rest = dx - stop;
  if (std::abs(rest) < 1e-12) return std::abs(v0) / a_max;
  const double s = rest > 0.0 ? 1.0 : -1.0;
  const double w = std::min(s * v0, v_max);  // speed along the direction of travel
  const double D = s * dx;
  const double vp = std::sqrt(std::max(0.0, (2.0 * a_max * D + w * w) / 2.0));
  if (vp <= v_max) return (vp - w) / a_max + vp / a_max;
  const double coast = D - (v_max * v_max - w * w) / (2.0 * a_max) - v_max * v_max / (2.0 * a_max);
  return (v_max - w) / a_max + std::max(0.0, coast) / v_max + v_max / a_max;
}

}  // namespace mader
