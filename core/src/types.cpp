#include "mader/types.hpp"

#include <cmath>
#include <sstream>

namespace mader {

const char* toString(Basis b) {
  switch (b) {
    case Basis::kMinvo: return "minvo";
    case Basis::kBernstein: return "bernstein";
    case Basis::kBSpline: return "bspline";
  }
  return "unknown";
}

bool parseBasis(const std::string& s, Basis* out) {
  if (s == "minvo") *out = Basis::kMinvo;
  else if (s == "bernstein") *out = Basis::kBernstein;
  else if (s == "bspline") *out = Basis::kBSpline;
  else return false;
  return true;
}

Workspace Workspace::unbounded() { return Workspace{}; }

bool Workspace::containsBox(const Vec3& center, const Vec3& half_extent) const {
  if (!center.allFinite() || half_extent.hasNaN() || (half_extent.array() < 0.0).any()) {
    return false;
  }
  for (int k = 0; k < 3; ++k) {
    if (center[k] - half_extent[k] < min[k] || center[k] + half_extent[k] > max[k]) return false;
  }
  return true;
}

Workspace Workspace::shrunk(const Vec3& half_extent) const {
  Workspace w = *this;
  w.min += half_extent;  // +-infinity stays itself
  w.max -= half_extent;
  return w;
}

bool Workspace::bounded(int face) const {
  const int k = face / 2;
  return std::isfinite(face % 2 == 0 ? min[k] : max[k]);
}

double Workspace::depthOutside(const Vec3& center, const Vec3& half_extent, int* face) const {
  double worst = -std::numeric_limits<double>::infinity();
  int which = -1;
  for (int f = 0; f < 6; ++f) {
    if (!bounded(f)) continue;
    const int k = f / 2;
    const double depth = f % 2 == 0 ? min[k] - (center[k] - half_extent[k])
                                    : (center[k] + half_extent[k]) - max[k];
    if (depth > worst) {
      worst = depth;
      which = f;
    }
  }
  if (face != nullptr) *face = which;
  return worst;
}

std::string Workspace::validate() const {
  static const char* kAxis = "xyz";
  for (int k = 0; k < 3; ++k) {
    std::ostringstream os;
    if (std::isnan(min[k]) || std::isnan(max[k])) {
      os << "workspace " << kAxis[k] << " bounds must not be NaN";
    } else if (min[k] == std::numeric_limits<double>::infinity() ||
               max[k] == -std::numeric_limits<double>::infinity()) {
      os << "workspace " << kAxis[k] << " bounds: min must not be +inf nor max -inf";
    } else if (!(min[k] < max[k])) {
      os << "workspace " << kAxis[k] << " bounds must satisfy min < max (min " << min[k]
         << ", max " << max[k] << ")";
    }
    if (!os.str().empty()) return os.str();
  }
  return {};
}

const char* workspaceFaceName(int face) {
  static const char* kNames[] = {"-x", "+x", "-y", "+y", "-z", "+z"};
  return face >= 0 && face < 6 ? kNames[face] : "none";
}

}  // namespace mader
