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

// A plane n.x + d = 0.
struct Plane {
  Vec3 n = Vec3::Zero();
  double d = 0.0;
};

// The box an agent must stay in (floor, ceiling, walls): min <= x <= max on every axis. An
// unbounded face is +-infinity (the default of every axis: unbounded()). In text (YAML, JSON,
// flags) an unbounded face is written as the strings "inf" / "-inf" (JSON: null).
struct Workspace {
  Vec3 min = Vec3::Constant(-std::numeric_limits<double>::infinity());
  Vec3 max = Vec3::Constant(std::numeric_limits<double>::infinity());

  static Workspace unbounded();
  // True when the box [center - half_extent, center + half_extent] lies inside (boundaries
  // inclusive). A non-finite center or a negative half-extent is never inside.
  bool containsBox(const Vec3& center, const Vec3& half_extent) const;
  // The box the centre of an object of this half-extent must stay in (min + h, max - h);
  // unbounded faces stay unbounded.
  Workspace shrunk(const Vec3& half_extent) const;
  // True when min[k] or max[k] (face 0..5: -x, +x, -y, +y, -z, +z) is finite.
  bool bounded(int face) const;
  // How far the box (center, half_extent) reaches beyond the workspace: the largest depth over
  // the faces (<= 0 when inside), and which face that is (-1 when no face is bounded).
  double depthOutside(const Vec3& center, const Vec3& half_extent, int* face = nullptr) const;
  // Empty when valid, else what is wrong: no NaN, min < max on every axis, min is never
  // +infinity and max never -infinity.
  std::string validate() const;
};
// "-x", "+x", "-y", "+y", "-z" (the floor), "+z" (the ceiling).
const char* workspaceFaceName(int face);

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
