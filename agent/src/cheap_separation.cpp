#include "mader/cheap_separation.hpp"

#include <algorithm>
#include <cmath>

namespace mader {

HullBounds hullBounds(const Points3& C) {
  HullBounds b;
  if (C.cols() == 0) return b;
  b.min = C.rowwise().minCoeff();
  b.max = C.rowwise().maxCoeff();
  b.centroid = C.rowwise().mean();
  b.empty = false;
  return b;
}

bool planeKeepsBelow(const Plane& plane, const Mat34& V) {
  if (!plane.n.allFinite() || !std::isfinite(plane.d)) return false;
  for (int k = 0; k < 4; ++k) {
    if (!(plane.n.dot(V.col(k)) + plane.d <= -1.0)) return false;
  }
  return true;
}

bool axisSeparates(const HullBounds& b, const Points3& C, const Mat34& V) {
  if (!V.allFinite()) return false;
  if (b.empty) return true;
  if (!b.min.allFinite() || !b.max.allFinite()) return false;
  const Vec3 vmin = V.rowwise().minCoeff(), vmax = V.rowwise().maxCoeff();
  for (int k = 0; k < 3; ++k) {
    if (b.min[k] - vmax[k] >= kMinAxisGap || vmin[k] - b.max[k] >= kMinAxisGap) return true;
  }
  // The direction from V's centroid to C's: min over C of u.c against max over V of u.v.
  Vec3 u = b.centroid - V.rowwise().mean();
  const double len = u.norm();
  if (!(len > 0.0)) return false;
  u /= len;
  double vtop = -HUGE_VAL;
  for (int k = 0; k < 4; ++k) vtop = std::max(vtop, u.dot(V.col(k)));
  const double need = vtop + kMinAxisGap;
  for (Eigen::Index i = 0; i < C.cols(); ++i) {
    if (!(u.dot(C.col(i)) >= need)) return false;
  }
  return true;
}

}  // namespace mader
