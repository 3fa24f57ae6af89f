// The maximum-margin separating plane of SeparatorLP::separateMaxMargin (separator.hpp) by a
// small dedicated solver instead of GLPK:
//   maximize t  subject to  n.c + d >= t (c in C),  n.q + d <= -t (q in Q),  |n_k| <= 1.
// It has 5 variables (n, d, t) and |C| + |Q| + 6 rows. The solver runs the primal simplex
// method on its dual (5 equality rows, one column per primal row, y >= 0), whose 5x5 bases
// are refactorized at every step. Two facts make that cheap:
//   - a feasible starting basis is known in closed form: for any c in C and q in Q,
//     y_c = y_q = 1/2 and y = |c_k - q_k| / 2 on the bound row of axis k with the sign of
//     c_k - q_k (its objective ||c - q||_1 / 2 bounds t from above); the closest pair in the
//     1-norm is taken, so no phase 1 is needed;
//   - the basis of the last solve for the same C (the optimizer's planes, round after round,
//     with only Q moving) can be handed back in and is used when it is still dual feasible.
// Each iteration adds the most violated primal row (the smallest index after a run of
// degenerate steps, Bland's rule, so it cannot cycle). The result is checked against the rows
// before it is returned; when the iteration limit or a singular basis stops it, the status
// says so and the caller solves the LP another way.
#pragma once

#include <array>

#include "mader/types.hpp"

namespace mader {

// The primal rows that define the last optimal vertex: 0 .. |C| - 1 the points of C, then the
// points of Q, then +n_x <= 1, -n_x <= 1, +n_y, -n_y, +n_z, -n_z.
struct MaxMarginBasis {
  std::array<int, 5> rows{};
  bool valid = false;
};

// The smallest margin t (m, with |n_k| <= 1) counted as separated, as in the GLPK version.
constexpr double kMinMargin = 1e-9;

enum class MaxMarginStatus {
  kSeparated,     // t > kMinMargin: the plane is written
  kNotSeparable,  // the optimum is t <= kMinMargin (no plane with a margin worth the name)
  kInvalidInput,  // C or Q empty, or a non-finite coordinate
  kFailed,        // iteration limit or numerical trouble: no answer, solve the LP elsewhere
};

// On kSeparated, `plane` (if not null) gets the maximum-margin plane rescaled to the margin-1
// form of separator.hpp (n.c + d >= 1 on C, n.q + d <= -1 on Q, the gap split evenly) and
// `margin` (if not null) the optimal t; on kNotSeparable `margin` gets t. `basis` (optional)
// is read as a starting point when valid and holds the optimal basis afterwards (invalidated
// on failure).
MaxMarginStatus maxMarginPlane(const Points3& C, const Points3& Q, Plane* plane, double* margin,
                               MaxMarginBasis* basis = nullptr);

// Some separating plane in the same margin-1 form, not necessarily the best: the iteration
// above stops at the first basis whose normal separates C from Q with a half-gap above
// kMinMargin.
// The same statuses; kNotSeparable exactly when maxMarginPlane says so (the iteration then
// runs to the optimum). This answers the feasibility LP of SeparatorLP::separate.
MaxMarginStatus separatingPlane(const Points3& C, const Points3& Q, Plane* plane);

}  // namespace mader
