#include "mader/spline_maps.hpp"

#include <algorithm>

#include "mader/basis.hpp"

namespace mader {

SplineMaps::SplineMaps(int num_pol_in, double dt_in, Basis basis_in)
    : num_pol(num_pol_in), dt(dt_in), basis(basis_in) {
  const int n = num_pol + 2;  // index of the last control point
  for (int j = 0; j < num_pol; ++j) {
    pos.push_back(positionConversion(basis, num_pol, j));
    // v_{j+m} = c_{j+m} (q_{j+m+1} - q_{j+m}), then the velocity basis conversion.
    const Mat3& wv = velocityConversion(basis, num_pol, j);
    Eigen::Matrix<double, 4, 3> g = Eigen::Matrix<double, 4, 3>::Zero();
    for (int m = 0; m < 3; ++m) {
      const double c = 1.0 / velocityStep(j + m);
      g.row(m + 1) += c * wv.row(m);
      g.row(m) -= c * wv.row(m);
    }
    vel.push_back(g);
  }
  Mat4 terminal = Mat4::Zero();
  terminal.row(0).setOnes();
  pos.push_back(terminal);
  for (int k = 0; k + 1 < n; ++k) {
    const double ck = 1.0 / velocityStep(k), ck1 = 1.0 / velocityStep(k + 1);
    const double e = 1.0 / accelerationStep(k);
    acc.emplace_back(e * ck, -e * (ck + ck1), e * ck1);
  }
}

double SplineMaps::knot(int i) const { return dt * std::clamp(i - 3, 0, num_pol); }

}  // namespace mader
