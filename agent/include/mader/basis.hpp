// Basis matrices of polynomials on u in [0, 1].
//
// Convention: a polynomial curve of degree k with control points P (3 x (k+1), one
// point per column) in basis b is p(u) = P * A_b * [u^k ... u 1]^T. Row i of A_b holds
// the coefficients of the basis polynomial of control point i, highest power first.
#pragma once

#include <vector>

#include "mader/types.hpp"

namespace mader {

// MINVO basis (degree 3 and 2), from the MINVO paper; see docs/planner.md.
const Mat4& minvoMatrix3();
const Mat3& minvoMatrix2();
// Bernstein basis (degree 3 and 2).
const Mat4& bernsteinMatrix3();
const Mat3& bernsteinMatrix2();

// The per-interval matrix of a B-spline of any degree, derived exactly by running the
// Cox-de Boor recursion on polynomials. `knots` is the full knot vector in units of the
// knot spacing (any real values, non-decreasing); `span` is the knot index i with
// knots[i] < knots[i+1] that defines the interval; the curve there is
// p(u) = [P_{span-degree} ... P_span] * A * [u^degree ... 1]^T with
// u = (t - knots[span]) / (knots[span+1] - knots[span]).
Eigen::MatrixXd bsplineIntervalMatrix(int degree, const std::vector<double>& knots, int span);

// Position matrix A_bs(j) (4x4) of interval j of a clamped uniform cubic B-spline with
// num_pol intervals: p(u) = [q_j q_{j+1} q_{j+2} q_{j+3}] * A_bs(j) * [u^3 u^2 u 1]^T.
// Cached; valid for num_pol >= 1 and 0 <= j < num_pol.
const Mat4& clampedPositionMatrix(int num_pol, int j);
// Velocity matrix (3x3) of interval j: the derivative spline (degree 2, knots t_1..t_{m-1})
// gives v(u) = [v_j v_{j+1} v_{j+2}] * A_vel(j) * [u^2 u 1]^T, with v_k the B-spline
// velocity control points (in m/s).
const Mat3& clampedVelocityMatrix(int num_pol, int j);

// Conversion from the B-spline control points of an interval to those of basis b:
// Q_b = Q_bs * positionConversion(b, num_pol, j) (4x4), and for velocity
// V_b = V_bs * velocityConversion(b, num_pol, j) (3x3). For b = kBSpline it is the identity.
const Mat4& positionConversion(Basis b, int num_pol, int j);
const Mat3& velocityConversion(Basis b, int num_pol, int j);

// Control points in basis b of a cubic given by its power coefficients C (columns a,b,c,d
// of a u^3 + b u^2 + c u + d): P = C * A_b^{-1}. For kBSpline the uniform (interior)
// B-spline matrix is used.
Mat34 cubicControlPoints(const Mat34& coeffs, Basis b);

}  // namespace mader
