// Linear maps from the B-spline control points of a clamped uniform cubic spline to the
// points the constraints act on. Every such point is a combination of four consecutive
// control points with the same scalar weights on every axis.
#pragma once

#include <vector>

#include "mader/types.hpp"

namespace mader {

struct SplineMaps {
  int num_pol = 0;
  double dt = 0.0;
  Basis basis = Basis::kMinvo;
  // Position points of interval j in `basis`: column k = sum_m pos[j](m, k) q_{j+m}.
  // pos[num_pol] is the terminal "interval": the final rest point q_{n-2} (all four columns
  // equal q_{num_pol}), used to keep the point where the plan ends clear for a while after it.
  std::vector<Mat4> pos;
  // Velocity points of interval j in `basis`: column k = sum_m vel[j](m, k) q_{j+m}.
  std::vector<Eigen::Matrix<double, 4, 3>> vel;
  // B-spline acceleration point a_k = sum_m acc[k](m) q_{k+m}, k = 0..n-2.
  std::vector<Eigen::Vector3d> acc;

  SplineMaps(int num_pol, double dt, Basis basis);

  // The knot t_i of a spline starting at t = 0.
  double knot(int i) const;
  // (t_{k+4} - t_{k+1}) / 3: q_{k+1} = q_k + velocityStep(k) v_k.
  double velocityStep(int k) const { return (knot(k + 4) - knot(k + 1)) / 3.0; }
  // (t_{k+4} - t_{k+2}) / 2: a_k = (v_{k+1} - v_k) / accelerationStep(k).
  double accelerationStep(int k) const { return (knot(k + 4) - knot(k + 2)) / 2.0; }
};

}  // namespace mader
