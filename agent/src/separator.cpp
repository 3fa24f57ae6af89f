#include "mader/separator.hpp"

#include <glpk.h>

#include <vector>

#include "mader/max_margin.hpp"

namespace mader {

SeparatorLP::SeparatorLP() : lp_(glp_create_prob()) {
  glp_term_out(GLP_OFF);
  glp_set_obj_dir(lp_, GLP_MIN);
  glp_add_cols(lp_, 4);  // n_x, n_y, n_z, d (free)
  for (int c = 1; c <= 4; ++c) {
    glp_set_col_bnds(lp_, c, GLP_FR, 0.0, 0.0);
    glp_set_obj_coef(lp_, c, 0.0);
  }
}

SeparatorLP::~SeparatorLP() {
  glp_delete_prob(lp_);
  if (mm_ != nullptr) glp_delete_prob(mm_);
}

void SeparatorLP::resizeRows(glp_prob* lp, int* rows, int need) {
  if (need > *rows) {
    glp_add_rows(lp, need - *rows);
  } else if (need < *rows) {
    std::vector<int> del(*rows - need + 1);
    for (int k = 1; k <= *rows - need; ++k) del[k] = need + k;
    glp_del_rows(lp, *rows - need, del.data());
  }
  *rows = need;
}

// These LPs have 4 or 5 columns and take a few dozen iterations; degenerate ones (repeated
// points, as at a plan's rest point) have made GLPK's simplex cycle without end. A run that hits
// the limit counts as "not separable", which is the conservative answer. The limit is on
// iterations, not on time: a wall-time limit made the answer depend on how busy the machine was
// (a separable case was answered "not separable" on a loaded one), and the iteration limit
// already bounds the time.
static void limitSimplex(glp_smcp* parm) { parm->it_lim = 5000; }

bool SeparatorLP::separateMaxMargin(const Points3& C, const Points3& Q, Plane* plane,
                                    double* margin) {
  if (C.cols() == 0 || Q.cols() == 0 || !C.allFinite() || !Q.allFinite()) return false;
  if (mm_ == nullptr) {
    mm_ = glp_create_prob();
    glp_set_obj_dir(mm_, GLP_MAX);
    glp_add_cols(mm_, 5);  // n_x, n_y, n_z in [-1, 1], d free, t free
    for (int c = 1; c <= 3; ++c) glp_set_col_bnds(mm_, c, GLP_DB, -1.0, 1.0);
    glp_set_col_bnds(mm_, 4, GLP_FR, 0.0, 0.0);
    glp_set_col_bnds(mm_, 5, GLP_FR, 0.0, 0.0);
    glp_set_obj_coef(mm_, 5, 1.0);
  }
  const Vec3 centre = Q.rowwise().mean();
  resizeRows(mm_, &mm_rows_, static_cast<int>(C.cols() + Q.cols()));
  int ind[6] = {0, 1, 2, 3, 4, 5};
  double val[6];
  int r = 1;
  auto setRow = [&](const Vec3& p, bool obstacle_side) {
    const Vec3 x = p - centre;
    val[1] = x.x();
    val[2] = x.y();
    val[3] = x.z();
    val[4] = 1.0;
    val[5] = obstacle_side ? -1.0 : 1.0;  // n.c + d - t >= 0 ;  n.q + d + t <= 0
    glp_set_mat_row(mm_, r, 5, ind, val);
    if (obstacle_side) glp_set_row_bnds(mm_, r, GLP_LO, 0.0, 0.0);
    else glp_set_row_bnds(mm_, r, GLP_UP, 0.0, 0.0);
    ++r;
  };
  for (Eigen::Index i = 0; i < C.cols(); ++i) setRow(C.col(i), true);
  for (Eigen::Index i = 0; i < Q.cols(); ++i) setRow(Q.col(i), false);
  glp_std_basis(mm_);
  glp_smcp parm;
  glp_init_smcp(&parm);
  parm.msg_lev = GLP_MSG_OFF;
  parm.meth = GLP_PRIMAL;
  parm.presolve = GLP_OFF;
  limitSimplex(&parm);
  ++num_solves_;
  if (glp_simplex(mm_, &parm) != 0 || glp_get_status(mm_) != GLP_OPT) return false;
  const double t = glp_get_col_prim(mm_, 5);
  if (margin != nullptr) *margin = t;
  if (!(t > 1e-9)) return false;
  if (plane != nullptr) {
    plane->n = Vec3(glp_get_col_prim(mm_, 1), glp_get_col_prim(mm_, 2), glp_get_col_prim(mm_, 3)) / t;
    plane->d = glp_get_col_prim(mm_, 4) / t - plane->n.dot(centre);
  }
  return true;
}

bool SeparatorLP::separate(const Points3& C, const Points3& Q, Plane* plane) {
  if (C.cols() == 0) {  // nothing to separate from: any plane beyond Q works
    if (plane != nullptr && Q.cols() > 0) {
      plane->n = Vec3(1.0, 0.0, 0.0);
      plane->d = -1.0 - Q.row(0).maxCoeff();
    }
    return Q.allFinite();
  }
  if (!C.allFinite() || !Q.allFinite() || Q.cols() == 0) return false;
  // The dedicated solver (max_margin.hpp) first: it answers almost every case in a few
  // microseconds; GLPK only when it gives no answer.
  Plane fast;
  switch (separatingPlane(C, Q, &fast)) {
    case MaxMarginStatus::kSeparated:
      ++num_solves_;
      if (plane != nullptr) *plane = fast;
      return true;
    case MaxMarginStatus::kNotSeparable:
    case MaxMarginStatus::kInvalidInput:
      ++num_solves_;
      return false;
    case MaxMarginStatus::kFailed:
      break;
  }
  return separateGlpk(C, Q, plane);
}

bool SeparatorLP::separateGlpk(const Points3& C, const Points3& Q, Plane* plane) {
  if (C.cols() == 0 || Q.cols() == 0 || !C.allFinite() || !Q.allFinite()) return false;
  // Centre the problem on Q's mean so that d stays small whatever the absolute position.
  const Vec3 centre = Q.rowwise().mean();
  resizeRows(lp_, &rows_, static_cast<int>(C.cols() + Q.cols()));
  int ind[5] = {0, 1, 2, 3, 4};
  double val[5];
  int r = 1;
  auto setRow = [&](const Vec3& p, bool obstacle_side) {
    const Vec3 x = p - centre;
    val[1] = x.x();
    val[2] = x.y();
    val[3] = x.z();
    val[4] = 1.0;
    glp_set_mat_row(lp_, r, 4, ind, val);
    if (obstacle_side) glp_set_row_bnds(lp_, r, GLP_LO, 1.0, 0.0);
    else glp_set_row_bnds(lp_, r, GLP_UP, 0.0, -1.0);
    ++r;
  };
  for (Eigen::Index i = 0; i < C.cols(); ++i) setRow(C.col(i), true);
  for (Eigen::Index i = 0; i < Q.cols(); ++i) setRow(Q.col(i), false);

  glp_std_basis(lp_);
  glp_smcp parm;
  glp_init_smcp(&parm);
  parm.msg_lev = GLP_MSG_OFF;
  parm.meth = GLP_DUAL;
  parm.presolve = GLP_OFF;
  limitSimplex(&parm);
  ++num_solves_;
  const int ret = glp_simplex(lp_, &parm);
  if (ret != 0) return false;
  const int status = glp_get_status(lp_);
  if (status != GLP_OPT && status != GLP_FEAS) return false;
  if (plane != nullptr) {
    plane->n = Vec3(glp_get_col_prim(lp_, 1), glp_get_col_prim(lp_, 2), glp_get_col_prim(lp_, 3));
    plane->d = glp_get_col_prim(lp_, 4) - plane->n.dot(centre);
  }
  return true;
}

}  // namespace mader
