// Motion models of obstacles: exact position, velocity and acceleration at any time t (s),
// with analytic derivatives and per-axis bounds on speed and acceleration.
#pragma once

#include <string>
#include <variant>

#include "mader/types.hpp"

namespace mader::sim {

// Trefoil knot (docs/scenarios.md): tau = t / slower + phi,
//   x = s (sin tau + 2 sin 2 tau) + x0,
//   y = s (cos tau - 2 cos 2 tau) + y0,
//   z = -s sin 3 tau + z0.
struct Trefoil {
  double scale = 1.0;          // s (m), > 0
  double slower = 1.0;         // time per radian of tau (s / rad), nonzero; < 0 runs backwards
  double phi = 0.0;            // phase (rad)
  Vec3 offset = Vec3::Zero();  // (x0, y0, z0) (m)
};

// Moves along z only (the corridor's columns and bars):
//   p(t) = center + (0, 0, amplitude sin(2 pi t / period + phase)).
struct UpDown {
  Vec3 center = Vec3::Zero();  // (m)
  double amplitude = 1.0;      // A (m), >= 0
  double period = 4.0;         // T (s), > 0
  double phase = 0.0;          // (rad)
};

// A box that does not move.
struct Static {
  Vec3 center = Vec3::Zero();  // (m)
};

using Motion = std::variant<Static, Trefoil, UpDown>;

// An obstacle: an axis-aligned box of fixed half-extents whose centre follows `motion`.
struct Model {
  Motion motion = Static{};
  Vec3 half_extent = Vec3::Constant(0.4);  // (m), > 0 per axis; default: the 0.8 m cube

  Vec3 position(double t) const;
  Vec3 velocity(double t) const;
  Vec3 acceleration(double t) const;
  Vec3 jerk(double t) const;
  Box boxAt(double t) const { return Box{position(t), half_extent}; }

  // Per-axis upper bounds on |velocity_k(t)| and |acceleration_k(t)| over all t. They hold for
  // every t; they are not always attained (the trefoil's y bounds are not).
  Vec3 velocityBound() const;
  Vec3 accelerationBound() const;

  // Empty when every parameter is usable: finite values, half-extents > 0, trefoil scale > 0
  // and slower != 0 (with 1 / slower finite), up-down amplitude >= 0 and period > 0.
  std::string validate() const;

  static Model fromBox(const Box& box);
};

}  // namespace mader::sim
