// Basic fixed-size types shared by every library of the project (the core).
#pragma once

#include <Eigen/Dense>
#include <limits>
#include <string>
#include <vector>

namespace mader {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Mat4 = Eigen::Matrix4d;
using Mat34 = Eigen::Matrix<double, 3, 4>;  // 4 points (columns) in R^3
using Mat33 = Eigen::Matrix<double, 3, 3>;  // 3 points (columns) in R^3
using Points3 = Eigen::Matrix<double, 3, Eigen::Dynamic>;  // points as columns

// An axis-aligned box: centre and half-extents (m).
struct Box {
  Vec3 center = Vec3::Zero();
  Vec3 half_extent = Vec3::Zero();
};

// The box every agent must stay in (a floor, a ceiling, walls); infinite bounds where the world
// has none.
struct Workspace {
  Vec3 min = Vec3::Constant(-std::numeric_limits<double>::infinity());
  Vec3 max = Vec3::Constant(std::numeric_limits<double>::infinity());
  static Workspace unbounded() { return Workspace{}; }
  // The box (center, half_extent) lies inside, boundaries included.
  bool containsBox(const Vec3& center, const Vec3& half_extent) const {
    return ((center - half_extent).array() >= min.array()).all() &&
           ((center + half_extent).array() <= max.array()).all();
  }
  // Empty when valid: no NaN, min < max on every axis.
  std::string validate() const {
    if (min.hasNaN() || max.hasNaN()) return "workspace bounds must not be NaN";
    if (!(min.array() < max.array()).all()) return "workspace min must be below max on every axis";
    return {};
  }
};

// A plane n.x + d = 0.
struct Plane {
  Vec3 n = Vec3::Zero();
  double d = 0.0;
};

// Polynomial bases in which the control points of one interval can be expressed.
enum class Basis { kMinvo, kBernstein, kBSpline };

const char* toString(Basis b);
// Parses "minvo", "bernstein", "bspline"; returns false on anything else.
bool parseBasis(const std::string& s, Basis* out);

// True when every component is finite.
template <typename Derived>
bool allFinite(const Eigen::MatrixBase<Derived>& m) {
  return m.allFinite();
}

}  // namespace mader
