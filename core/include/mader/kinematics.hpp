// Time bounds of the double integrator, per axis: the planner's time allocation and the
// monitor's lower bound on an agent's completion time.
#pragma once

namespace mader {

// Per-axis minimum time of a double integrator from (x0, v0) to (xf, 0) with |v| <= v_max,
// |a| <= a_max (bang-coast-bang).
double minimumTime1D(double x0, double v0, double xf, double v_max, double a_max);

}  // namespace mader
