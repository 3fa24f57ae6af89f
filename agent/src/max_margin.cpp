#include "mader/max_margin.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <vector>

namespace mader {
namespace {

using Vec5 = Eigen::Matrix<double, 5, 1>;
using Mat5 = Eigen::Matrix<double, 5, 5>;
using Rows5 = Eigen::Matrix<double, 5, Eigen::Dynamic>;

// Inverse of the basis matrix (the primal rows of `beta` as columns); false when singular.
bool invertBasis(const Rows5& A, const std::array<int, 5>& beta, Mat5* inv) {
  Mat5 B;
  for (int r = 0; r < 5; ++r) B.col(r) = A.col(beta[r]);
  Eigen::FullPivLU<Mat5> lu(B);
  lu.setThreshold(1e-10);
  if (!lu.isInvertible()) return false;
  *inv = lu.inverse();
  return inv->allFinite();
}

// The LP of one call: primal row i is A.col(i) . (n, d, t) <= b_i (C's points, Q's points, then
// the box |n_k| <= 1), centred on Q's mean (as the GLPK version), so that d stays small
// wherever the points are; and the simplex's basis.
struct Lp {
  int nc = 0, nq = 0, N = 0;
  Vec3 centre;
  Rows5 A;
  std::vector<double> b;
  double scale = 1.0;
  std::array<int, 5> beta{};
  Mat5 inv;
  std::vector<char> in_basis;

  Lp(const Points3& C, const Points3& Q);
  // Starting basis: the one handed in if it is still dual feasible, else the closest pair;
  // false when it cannot be inverted (cannot happen: the matrix is regular).
  bool start(const Points3& C, const Points3& Q, const MaxMarginBasis* basis);
  // Lowest of C's points and highest of Q's points along n (centred coordinates).
  void gapOf(const Vec3& n, double* lo, double* hi) const {
    *lo = HUGE_VAL;
    *hi = -HUGE_VAL;
    for (int i = 0; i < nc; ++i) *lo = std::min(*lo, -A.col(i).head<3>().dot(n));
    for (int i = 0; i < nq; ++i) *hi = std::max(*hi, A.col(nc + i).head<3>().dot(n));
  }
  // The primal row to enter at x (most violated, scaled; the first with `bland`), -1 if none.
  int entering(const Vec5& x, double tol, bool bland) const;
  // The basis row to leave for `enter` (ratio test) into *leave, its ratio returned.
  double leaving(int enter, bool bland, int* leave) const;
};

Lp::Lp(const Points3& C, const Points3& Q)
    : nc(static_cast<int>(C.cols())), nq(static_cast<int>(Q.cols())), N(nc + nq + 6) {
  centre = Q.rowwise().mean();
  A.resize(5, N);
  b.assign(N, 0.0);
  for (int i = 0; i < nc; ++i) {
    const Vec3 x = C.col(i) - centre;
    A.col(i) << -x, -1.0, 1.0;
    scale = std::max(scale, x.cwiseAbs().maxCoeff());
  }
  for (int i = 0; i < nq; ++i) {
    const Vec3 x = Q.col(i) - centre;
    A.col(nc + i) << x, 1.0, 1.0;
    scale = std::max(scale, x.cwiseAbs().maxCoeff());
  }
  for (int k = 0; k < 3; ++k) {
    A.col(nc + nq + 2 * k).setZero();
    A.col(nc + nq + 2 * k)[k] = 1.0;
    A.col(nc + nq + 2 * k + 1).setZero();
    A.col(nc + nq + 2 * k + 1)[k] = -1.0;
    b[nc + nq + 2 * k] = b[nc + nq + 2 * k + 1] = 1.0;
  }
}

bool Lp::start(const Points3& C, const Points3& Q, const MaxMarginBasis* basis) {
  bool have = false;
  if (basis != nullptr && basis->valid) {
    beta = basis->rows;
    bool ok = true;
    for (int r = 0; r < 5 && ok; ++r) {
      ok = beta[r] >= 0 && beta[r] < N;
      for (int s = 0; s < r && ok; ++s) ok = beta[s] != beta[r];
    }
    have = ok && invertBasis(A, beta, &inv) && inv.col(4).minCoeff() >= -1e-12;
  }
  if (!have) {
    int bi = 0, bj = 0;
    double best = HUGE_VAL;
    for (int i = 0; i < nc; ++i) {
      for (int j = 0; j < nq; ++j) {
        const double l1 = (C.col(i) - Q.col(j)).lpNorm<1>();
        if (l1 < best) {
          best = l1;
          bi = i;
          bj = j;
        }
      }
    }
    beta[0] = bi;
    beta[1] = nc + bj;
    for (int k = 0; k < 3; ++k) {
      beta[2 + k] = nc + nq + 2 * k + (C(k, bi) - Q(k, bj) >= 0.0 ? 0 : 1);
    }
    if (!invertBasis(A, beta, &inv)) return false;
  }
  in_basis.assign(N, 0);
  for (int r = 0; r < 5; ++r) in_basis[beta[r]] = 1;
  return true;
}

int Lp::entering(const Vec5& x, double tol, bool bland) const {
  int enter = -1;
  double most = 0.0;
  for (int i = 0; i < N; ++i) {
    if (in_basis[i]) continue;
    const double slack = b[i] - A.col(i).dot(x);
    if (slack >= -tol) continue;
    if (bland) return i;
    const double v = slack / A.col(i).norm();
    if (v < most) {
      most = v;
      enter = i;
    }
  }
  return enter;
}

double Lp::leaving(int enter, bool bland, int* leave_out) const {
  const Vec5 y = inv.col(4);
  const Vec5 w = inv * A.col(enter);
  const double piv_tol = 1e-9 * std::max(1.0, w.cwiseAbs().maxCoeff());
  int leave = -1;
  double ratio = HUGE_VAL;
  for (int r = 0; r < 5; ++r) {
    if (w[r] <= piv_tol) continue;
    const double q = std::max(0.0, y[r]) / w[r];
    const bool better = q < ratio - 1e-15 ||
                        (q <= ratio + 1e-15 && leave >= 0 &&
                         (bland ? beta[r] < beta[leave] : w[r] > w[leave]));
    if (leave < 0 || better) {
      ratio = q;
      leave = r;
    }
  }
  *leave_out = leave;
  return ratio;
}

MaxMarginStatus failed(MaxMarginBasis* basis) {
  if (basis != nullptr) basis->valid = false;
  return MaxMarginStatus::kFailed;
}

// With the normal of x separating the sets by a half-gap above kMinMargin: that plane into
// *plane (and the half-gap into *margin); false otherwise.
bool anyPlane(const Lp& lp, const Vec5& x, Plane* plane, double* margin) {
  double lo = 0.0, hi = 0.0;
  const Vec3 n = x.head<3>();
  lp.gapOf(n, &lo, &hi);
  const double half = 0.5 * (lo - hi);
  if (!(n.allFinite() && half > kMinMargin)) return false;
  if (margin != nullptr) *margin = half;
  if (plane != nullptr) {
    plane->n = n / half;
    plane->d = (-0.5 * (lo + hi) - n.dot(lp.centre)) / half;
  }
  return true;
}

// The optimal vertex x, checked against every row before it is trusted, as a status, plane
// and margin.
MaxMarginStatus optimum(const Lp& lp, const Vec5& x, Plane* plane, double* margin,
                        MaxMarginBasis* basis) {
  const Vec3 n = x.head<3>();
  const double d = x[3], t = x[4];
  if (!x.allFinite() || n.cwiseAbs().maxCoeff() > 1.0 + 1e-9) return failed(basis);
  double lo = 0.0, hi = 0.0;
  lp.gapOf(n, &lo, &hi);
  lo += d;
  hi += d;
  const double half = 0.5 * (lo - hi);
  if (!(half >= t - 1e-7 * lp.scale)) return failed(basis);
  if (basis != nullptr) {
    basis->rows = lp.beta;
    basis->valid = true;
  }
  if (!(t > kMinMargin) || !(half > kMinMargin)) {
    // Optimal with t ~ 0: the dual point (y >= 0, A y = e_t, b.y = t) certifies t* <= t.
    if (margin != nullptr) *margin = t;
    return MaxMarginStatus::kNotSeparable;
  }
  if (margin != nullptr) *margin = half;
  if (plane != nullptr) {
    const double mid = 0.5 * (lo + hi);
    plane->n = n / half;
    plane->d = (d - mid - n.dot(lp.centre)) / half;
  }
  return MaxMarginStatus::kSeparated;
}

// Both entry points: with `any_plane` the iteration stops at the first basis whose normal
// separates the sets with a half-gap above kMinMargin (and returns that plane, not the optimum).
MaxMarginStatus solve(const Points3& C, const Points3& Q, Plane* plane, double* margin,
                      MaxMarginBasis* basis, bool any_plane) {
  if (C.cols() == 0 || Q.cols() == 0 || !C.allFinite() || !Q.allFinite()) {
    if (basis != nullptr) basis->valid = false;
    return MaxMarginStatus::kInvalidInput;
  }
  Lp lp(C, Q);
  if (!lp.start(C, Q, basis)) return failed(basis);
  // Primal simplex on the dual: min b.y, A y = e_t, y >= 0. The multipliers of a basis are the
  // primal point x = (n, d, t); a negative reduced cost is a violated primal row.
  const double tol = 1e-10 * lp.scale;
  const int max_iterations = 100 + 4 * lp.N;
  bool bland = false;
  int degenerate = 0;
  Vec5 x = Vec5::Zero();
  for (int it = 0; it < max_iterations; ++it) {
    Vec5 bB;
    for (int r = 0; r < 5; ++r) bB[r] = lp.b[lp.beta[r]];
    x = lp.inv.transpose() * bB;
    if (any_plane && anyPlane(lp, x, plane, margin)) {
      if (basis != nullptr) basis->valid = false;  // not an optimal basis
      return MaxMarginStatus::kSeparated;
    }
    const int enter = lp.entering(x, tol, bland);
    if (enter < 0) return optimum(lp, x, plane, margin, basis);
    int leave = -1;
    const double ratio = lp.leaving(enter, bland, &leave);
    if (leave < 0) return failed(basis);  // the dual unbounded: impossible, x = 0 is primal feasible
    if (ratio <= 1e-14) {
      if (++degenerate >= 10) bland = true;
    } else {
      degenerate = 0;
    }
    lp.in_basis[lp.beta[leave]] = 0;
    lp.beta[leave] = enter;
    lp.in_basis[enter] = 1;
    if (!invertBasis(lp.A, lp.beta, &lp.inv) || lp.inv.col(4).minCoeff() < -1e-7) return failed(basis);
  }
  return failed(basis);
}

}  // namespace

MaxMarginStatus maxMarginPlane(const Points3& C, const Points3& Q, Plane* plane, double* margin,
                               MaxMarginBasis* basis) {
  return solve(C, Q, plane, margin, basis, false);
}

MaxMarginStatus separatingPlane(const Points3& C, const Points3& Q, Plane* plane) {
  return solve(C, Q, plane, nullptr, nullptr, true);
}

}  // namespace mader
