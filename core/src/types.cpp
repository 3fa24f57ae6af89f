#include "mader/types.hpp"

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

}  // namespace mader
