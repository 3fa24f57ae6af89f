// The nonlinear program of the trajectory optimization: objective, constraints and their gradients.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "mader/basis.hpp"
#include "mader/optimizer.hpp"

namespace mader {

namespace {

// The free control points q_3 .. q_{n-2}, one column each, at the head of the variables.
using FreePoints = Eigen::Map<const Eigen::Matrix<double, 3, Eigen::Dynamic>>;

}  // namespace

// The rows being written: values into c, Jacobian entries into jac (row-major, ncols columns);
// in q-only mode the plane columns are past ncols and go to a sink.
struct TrajectoryNlp::Rows {
  double* c;
  double* jac;
  int ncols;
  int row = 0;
  double sink = 0.0;
  double& J(int r, int col) {
    if (col >= ncols) return sink;
    return jac[static_cast<size_t>(r) * ncols + col];
  }
};

TrajectoryNlp::TrajectoryNlp(const OptimizerProblem& p, const OptimizerOptions& o)
    : p_(p), o_(o), maps_(p.num_pol, p.dt, p.basis) {
  if (p.num_pol < 3) throw std::invalid_argument("TrajectoryNlp: num_pol must be >= 3");
  n_ = p.num_pol + 2;
  nfree_ = n_ - 4;  // q_3 .. q_{n-2}
  nv_ = 3 * nfree_ + 4 * static_cast<int>(p.pairs.size());
  for (const SeparationPair& sp : p.pairs) {
    hulls_.push_back(sp.hull->colwise() - p.center);
    nc_ += static_cast<int>(sp.hull->cols()) + 4;
  }
  sep_end_ = nc_;
  nc_ += 4 * p.num_pol;       // sphere
  nc_ += 18 * p.num_pol;      // velocity: 3 points x 3 axes x 2 signs
  nc_ += 6 * (n_ - 2);        // acceleration a_1 .. a_{n-2}
  for (int f = 0; f < 6; ++f) {  // workspace: 4 points per interval, then the rest point
    if (p.workspace.bounded(f)) nc_ += 4 * p.num_pol;
    if (p.rest_workspace.bounded(f)) nc_ += 1;
  }
  for (int j = 0; j < p.num_pol; ++j) {
    jerk_w_.push_back(clampedPositionMatrix(p.num_pol, j).col(0));
  }
  goal_c_ = p.goal - p.center;
  q_.resize(n_ + 1);
  P_.resize(p.num_pol + 1);
  c_.resize(nc_);
}

int TrajectoryNlp::var(int i) const {
  if (i <= 2) return -1;
  return std::min(i, n_ - 2) - 3;
}

void TrajectoryNlp::controlPoints(const double* x) const {
  const FreePoints free(x, 3, nfree_);
  q_[0] = p_.q0 - p_.center;
  q_[1] = p_.q1 - p_.center;
  q_[2] = p_.q2 - p_.center;
  for (int i = 3; i <= n_; ++i) q_[i] = free.col(var(i));
}

void TrajectoryNlp::positionPoints() const {
  for (int j = 0; j <= p_.num_pol; ++j) {  // intervals, then the terminal rest point
    Mat34 Q = Mat34::Zero();
    for (int m = 0; m < 4 && j + m <= n_; ++m) Q.col(m) = q_[j + m];
    P_[j] = Q * maps_.pos[j];
  }
}

std::vector<double> TrajectoryNlp::pack(const std::vector<Vec3>& q,
                                        const std::vector<Plane>& planes) const {
  std::vector<double> x(nv_, 0.0);
  for (int b = 0; b < nfree_; ++b) {
    const Vec3 v = q[3 + b] - p_.center;
    x[3 * b] = v.x();
    x[3 * b + 1] = v.y();
    x[3 * b + 2] = v.z();
  }
  for (size_t k = 0; k < p_.pairs.size(); ++k) {
    double* pl = &x[3 * nfree_ + 4 * k];
    pl[0] = planes[k].n.x();
    pl[1] = planes[k].n.y();
    pl[2] = planes[k].n.z();
    pl[3] = planes[k].d + planes[k].n.dot(p_.center);  // offset in centred coordinates
  }
  return x;
}

void TrajectoryNlp::unpack(const double* x, std::vector<Vec3>* q, std::vector<Plane>* planes) const {
  controlPoints(x);
  *q = q_;
  for (Vec3& v : *q) v += p_.center;
  planes->resize(p_.pairs.size());
  for (size_t k = 0; k < p_.pairs.size(); ++k) {
    const double* pl = &x[3 * nfree_ + 4 * k];
    (*planes)[k].n = Vec3(pl[0], pl[1], pl[2]);
    (*planes)[k].d = pl[3] - (*planes)[k].n.dot(p_.center);
  }
}

double TrajectoryNlp::objective(const double* x, double* grad) const {
  controlPoints(x);
  const std::vector<Vec3>& q = q_;
  if (grad != nullptr) Eigen::Map<Eigen::VectorXd>(grad, nv_).setZero();
  double f = 0.0;
  for (int j = 0; j < p_.num_pol; ++j) {
    Vec3 jt = Vec3::Zero();
    for (int m = 0; m < 4; ++m) jt += jerk_w_[j][m] * q[j + m];
    f += jt.squaredNorm();
    if (grad != nullptr) {
      for (int m = 0; m < 4; ++m) {
        const int b = var(j + m);
        if (b < 0) continue;
        for (int k = 0; k < 3; ++k) grad[3 * b + k] += 2.0 * jt[k] * jerk_w_[j][m];
      }
    }
  }
  const Vec3 e = q[n_ - 2] - goal_c_;
  f += p_.omega * e.squaredNorm();
  if (grad != nullptr) {
    const int b = var(n_ - 2);
    for (int k = 0; k < 3; ++k) grad[3 * b + k] += 2.0 * p_.omega * e[k];
  }
  return f;
}

void TrajectoryNlp::constraints(const double* x, double* c, double* jac) const {
  evalConstraints(x, c, jac, false);
}

void TrajectoryNlp::constraintsQ(const double* x, double* c, double* jac_q) const {
  evalConstraints(x, c, jac_q, true);
}

void TrajectoryNlp::evalConstraints(const double* x, double* c, double* jac, bool q_only) const {
  controlPoints(x);
  positionPoints();
  // In q-only mode the obstacle-side rows are skipped and the Jacobian has only the
  // control-point columns.
  const int ncols = q_only ? 3 * nfree_ : nv_;
  const int nrows = q_only ? numQRows() : nc_;
  if (jac != nullptr) std::memset(jac, 0, sizeof(double) * nrows * ncols);
  Rows r{c, jac, ncols};
  separationRows(x, q_only, &r);
  sphereBlock(P_, c + r.row, jac ? jac + static_cast<size_t>(r.row) * ncols : nullptr, ncols);
  r.row += 4 * p_.num_pol;
  velocityRows(&r);
  accelerationRows(&r);
  workspaceRows(&r);
}

// Plane separation: 1 - n.h - d <= 0 on the hull's vertices (skipped in q-only mode), then
// n.p + d + 1 <= 0 on the interval's basis points.
void TrajectoryNlp::separationRows(const double* x, bool q_only, Rows* rows) const {
  Rows rr = *rows;  // a local cursor: the compiler keeps it in registers
  Rows* r = &rr;
  double* c = r->c;
  const bool jac = r->jac != nullptr;
  int& row = r->row;
  for (size_t k = 0; k < p_.pairs.size(); ++k) {
    const int j = p_.pairs[k].interval;
    const int pv = 3 * nfree_ + 4 * static_cast<int>(k);
    const Vec3 nn(x[pv], x[pv + 1], x[pv + 2]);
    const double d = x[pv + 3];
    const Points3& H = hulls_[k];
    for (Eigen::Index i = 0; !q_only && i < H.cols(); ++i, ++row) {
      c[row] = 1.0 - nn.dot(H.col(i)) - d;
      if (jac) {
        for (int a = 0; a < 3; ++a) r->J(row, pv + a) = -H(a, i);
        r->J(row, pv + 3) = -1.0;
      }
    }
    for (int kk = 0; kk < 4; ++kk, ++row) {
      c[row] = nn.dot(P_[j].col(kk)) + d + 1.0;
      if (jac) {
        for (int a = 0; a < 3; ++a) r->J(row, pv + a) = P_[j](a, kk);
        r->J(row, pv + 3) = 1.0;
        for (int m = 0; m < 4 && j + m <= n_; ++m) {
          const int b = var(j + m);
          if (b < 0) continue;
          for (int a = 0; a < 3; ++a) r->J(row, 3 * b + a) += nn[a] * maps_.pos[j](m, kk);
        }
      }
    }
  }
  rows->row = rr.row;
}

// Velocity: (+-v_a - vmax_a) / vmax_a <= 0 on the basis velocity points.
void TrajectoryNlp::velocityRows(Rows* rows) const {
  Rows rr = *rows;  // a local cursor
  Rows* r = &rr;
  const Vec3 vmax = p_.v_max * (1.0 - o_.limit_margin);
  int& row = r->row;
  for (int j = 0; j < p_.num_pol; ++j) {
    for (int kk = 0; kk < 3; ++kk) {
      Vec3 v = Vec3::Zero();
      for (int m = 0; m < 4; ++m) v += maps_.vel[j](m, kk) * q_[j + m];
      for (int a = 0; a < 3; ++a) {
        for (int s = -1; s <= 1; s += 2, ++row) {
          r->c[row] = (s * v[a] - vmax[a]) / vmax[a];
          if (r->jac == nullptr) continue;
          for (int m = 0; m < 4; ++m) {
            const int b = var(j + m);
            if (b < 0) continue;
            r->J(row, 3 * b + a) += s * maps_.vel[j](m, kk) / vmax[a];
          }
        }
      }
    }
  }
  rows->row = rr.row;
}

// Acceleration on the B-spline points a_1 .. a_{n-2} (a_0 is fixed by the start state).
void TrajectoryNlp::accelerationRows(Rows* rows) const {
  Rows rr = *rows;  // a local cursor
  Rows* r = &rr;
  const Vec3 amax = p_.a_max * (1.0 - o_.limit_margin);
  int& row = r->row;
  for (int k = 1; k <= n_ - 2; ++k) {
    Vec3 acc = Vec3::Zero();
    for (int m = 0; m < 3; ++m) acc += maps_.acc[k][m] * q_[k + m];
    for (int a = 0; a < 3; ++a) {
      for (int s = -1; s <= 1; s += 2, ++row) {
        r->c[row] = (s * acc[a] - amax[a]) / amax[a];
        if (r->jac == nullptr) continue;
        for (int m = 0; m < 3; ++m) {
          const int b = var(k + m);
          if (b < 0) continue;
          r->J(row, 3 * b + a) += s * maps_.acc[k][m] / amax[a];
        }
      }
    }
  }
  rows->row = rr.row;
}

// Workspace, in metres: lo_a - x_a <= 0 and x_a - hi_a <= 0 (centred coordinates) on the basis
// position points of every interval, then on the rest point q_{n-2}.
void TrajectoryNlp::workspaceRows(Rows* rows) const {
  Rows rr = *rows;  // a local cursor
  Rows* r = &rr;
  auto faceRows = [&](const Workspace& w, const Vec3& x_c, int f, auto&& dx) {
    const int a = f / 2;
    const double s = f % 2 == 0 ? -1.0 : 1.0;
    const double bound = (f % 2 == 0 ? w.min[a] : w.max[a]) - p_.center[a];
    r->c[r->row] = s * (x_c[a] - bound);
    if (r->jac) dx(r->row, a, s);
    ++r->row;
  };
  for (int f = 0; f < 6; ++f) {
    if (!p_.workspace.bounded(f)) continue;
    for (int j = 0; j < p_.num_pol; ++j) {
      for (int kk = 0; kk < 4; ++kk) {
        faceRows(p_.workspace, P_[j].col(kk), f, [&](int row, int a, double s) {
          for (int m = 0; m < 4; ++m) {
            const int b = var(j + m);
            if (b >= 0) r->J(row, 3 * b + a) += s * maps_.pos[j](m, kk);
          }
        });
      }
    }
  }
  for (int f = 0; f < 6; ++f) {
    if (!p_.rest_workspace.bounded(f)) continue;
    faceRows(p_.rest_workspace, q_[n_ - 2], f,
             [&](int row, int a, double s) { r->J(row, 3 * var(n_ - 2) + a) += s; });
  }
  rows->row = rr.row;
}

void TrajectoryNlp::sphereBlock(const std::vector<Mat34>& P, double* c, double* jac,
                                int ncols) const {
  const double r2 = p_.radius * p_.radius;
  int row = 0;
  for (int j = 0; j < p_.num_pol; ++j) {
    for (int kk = 0; kk < 4; ++kk, ++row) {
      const Vec3 v = P[j].col(kk);
      c[row] = (v.squaredNorm() - r2) / r2;
      if (jac) {
        for (int m = 0; m < 4; ++m) {
          const int b = var(j + m);
          if (b < 0) continue;
          for (int a = 0; a < 3; ++a)
            jac[static_cast<size_t>(row) * ncols + 3 * b + a] += 2.0 * v[a] * maps_.pos[j](m, kk) / r2;
        }
      }
    }
  }
}

void TrajectoryNlp::sphereVertexMaps(Eigen::MatrixXd* coef, std::vector<Vec3>* fixed) const {
  coef->setZero(4 * p_.num_pol, nfree_);
  fixed->assign(4 * p_.num_pol, Vec3::Zero());
  const Vec3 q_fixed[3] = {p_.q0 - p_.center, p_.q1 - p_.center, p_.q2 - p_.center};
  int row = 0;
  for (int j = 0; j < p_.num_pol; ++j) {
    for (int kk = 0; kk < 4; ++kk, ++row) {  // P[j].col(kk) = sum_m q[j + m] pos[j](m, kk)
      for (int m = 0; m < 4; ++m) {
        const int b = var(j + m);
        const double w = maps_.pos[j](m, kk);
        if (b < 0) {
          (*fixed)[row] += w * q_fixed[j + m];
        } else {
          (*coef)(row, b) += w;
        }
      }
    }
  }
}

double TrajectoryNlp::maxViolation(const double* x) const {
  constraints(x, c_.data(), nullptr);
  double worst = 0.0;
  for (double v : c_) worst = std::max(worst, v);
  return worst;
}

Eigen::MatrixXd TrajectoryNlp::objectiveHessianAxis() const {
  Eigen::MatrixXd h = Eigen::MatrixXd::Zero(nfree_, nfree_);
  for (int j = 0; j < p_.num_pol; ++j) {
    for (int m1 = 0; m1 < 4; ++m1) {
      const int b1 = var(j + m1);
      if (b1 < 0) continue;
      for (int m2 = 0; m2 < 4; ++m2) {
        const int b2 = var(j + m2);
        if (b2 >= 0) h(b1, b2) += 2.0 * jerk_w_[j][m1] * jerk_w_[j][m2];
      }
    }
  }
  h(var(n_ - 2), var(n_ - 2)) += 2.0 * p_.omega;
  return h;
}

void TrajectoryNlp::bounds(const std::vector<double>& x0, std::vector<double>* lb,
                           std::vector<double>* ub) const {
  lb->assign(nv_, 0.0);
  ub->assign(nv_, 0.0);
  const double qb = p_.radius * 1.5 + 1.0;
  for (int i = 0; i < 3 * nfree_; ++i) {
    (*lb)[i] = -qb;
    (*ub)[i] = qb;
  }
  for (int i = 3 * nfree_; i < nv_; ++i) {
    const double b = std::max(1e3, 10.0 * std::abs(x0[i]));
    (*lb)[i] = -b;
    (*ub)[i] = b;
  }
}

}  // namespace mader
