#include "mader_sim/models.hpp"

#include <cmath>

namespace mader::sim {
namespace {

constexpr double kPi = 3.141592653589793238462643383280;
constexpr double kTwoPi = 2.0 * kPi;

template <class... Fs>
struct Overloaded : Fs... {
  using Fs::operator()...;
};
template <class... Fs>
Overloaded(Fs...) -> Overloaded<Fs...>;

// d^k/dt^k of the trefoil, k = 0..3. With w = 1 / slower and the chain rule:
//   x^(k) = s w^k (sin^(k)(tau) + 2^(k+1) sin^(k)(2 tau)),
//   y^(k) = s w^k (cos^(k)(tau) - 2^(k+1) cos^(k)(2 tau)),
//   z^(k) = -s (3 w)^k sin^(k)(3 tau).
// sin^(k)(a) = sin(a + k pi / 2) and cos^(k)(a) = cos(a + k pi / 2).
Vec3 trefoilDerivative(const Trefoil& m, double t, int k) {
  const double w = 1.0 / m.slower;
  const double tau = t * w + m.phi;
  const double s = m.scale * std::pow(w, k);
  const double shift = 0.5 * kPi * k;
  const double two_k1 = std::ldexp(1.0, k + 1);
  const double three_k = std::pow(3.0, k);
  Vec3 r(s * (std::sin(tau + shift) + two_k1 * std::sin(2.0 * tau + shift)),
         s * (std::cos(tau + shift) - two_k1 * std::cos(2.0 * tau + shift)),
         -s * three_k * std::sin(3.0 * tau + shift));
  if (k == 0) r += m.offset;
  return r;
}

Vec3 upDownDerivative(const UpDown& m, double t, int k) {
  const double omega = kTwoPi / m.period;
  const double arg = omega * t + m.phase + 0.5 * kPi * k;
  Vec3 r = k == 0 ? m.center : Vec3::Zero();
  r.z() += m.amplitude * std::pow(omega, k) * std::sin(arg);
  return r;
}

Vec3 derivative(const Motion& motion, double t, int k) {
  return std::visit(
      Overloaded{[&](const Static& m) -> Vec3 { return k == 0 ? m.center : Vec3::Zero(); },
                 [&](const Trefoil& m) { return trefoilDerivative(m, t, k); },
                 [&](const UpDown& m) { return upDownDerivative(m, t, k); }},
      motion);
}

// Bounds on |d^k p_j / dt^k| from the triangle inequality on the formulas above.
Vec3 derivativeBound(const Motion& motion, int k) {
  return std::visit(Overloaded{[&](const Static&) -> Vec3 { return Vec3::Zero(); },
                               [&](const Trefoil& m) -> Vec3 {
                                 const double s = m.scale * std::pow(std::abs(1.0 / m.slower), k);
                                 const double xy = 1.0 + std::ldexp(1.0, k + 1);
                                 return Vec3(s * xy, s * xy, s * std::pow(3.0, k));
                               },
                               [&](const UpDown& m) -> Vec3 {
                                 const double omega = kTwoPi / m.period;
                                 return Vec3(0.0, 0.0, m.amplitude * std::pow(omega, k));
                               }},
                    motion);
}

bool finite(double x) { return std::isfinite(x); }

}  // namespace

Vec3 Model::position(double t) const { return derivative(motion, t, 0); }
Vec3 Model::velocity(double t) const { return derivative(motion, t, 1); }
Vec3 Model::acceleration(double t) const { return derivative(motion, t, 2); }
Vec3 Model::jerk(double t) const { return derivative(motion, t, 3); }

Vec3 Model::velocityBound() const { return derivativeBound(motion, 1); }
Vec3 Model::accelerationBound() const { return derivativeBound(motion, 2); }

std::string Model::validate() const {
  if (!half_extent.allFinite()) return "obstacle half-extent is not finite";
  if (!(half_extent.array() > 0.0).all()) return "obstacle half-extent must be > 0 on every axis";
  return std::visit(
      Overloaded{[](const Static& m) -> std::string {
                   if (!m.center.allFinite()) return "static obstacle centre is not finite";
                   return {};
                 },
                 [](const Trefoil& m) -> std::string {
                   if (!finite(m.scale) || !(m.scale > 0.0)) return "trefoil scale must be > 0";
                   if (!finite(m.slower) || m.slower == 0.0 || !finite(1.0 / m.slower)) {
                     return "trefoil slower must be finite and nonzero";
                   }
                   if (!finite(m.phi)) return "trefoil phase is not finite";
                   if (!m.offset.allFinite()) return "trefoil offset is not finite";
                   return {};
                 },
                 [](const UpDown& m) -> std::string {
                   if (!m.center.allFinite()) return "up-down obstacle centre is not finite";
                   if (!finite(m.amplitude) || m.amplitude < 0.0) {
                     return "up-down amplitude must be >= 0";
                   }
                   if (!finite(m.period) || !(m.period > 0.0)) {
                     return "up-down period must be > 0";
                   }
                   if (!finite(m.phase)) return "up-down phase is not finite";
                   return {};
                 }},
      motion);
}

Model Model::fromBox(const Box& box) { return Model{Static{box.center}, box.half_extent}; }

}  // namespace mader::sim
