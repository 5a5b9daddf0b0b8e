#pragma once
// Small hand-made REVs for the unit tests.
#include <vector>

#include "femdem/dem/rev_state.hpp"

namespace femdem::dem::testing {

// Disks at given physical positions in a square cell of side `side`, at rest.
inline RevState hand_made(double side, const std::vector<double>& radius,
                          const std::vector<Eigen::Vector2d>& position, double dt,
                          const ContactMaterial& material) {
  RevState s;
  s.h = side * Eigen::Matrix2d::Identity();
  s.h_reference = s.h;
  s.radius = radius;
  for (const Eigen::Vector2d& x : position) {
    Eigen::Vector2d reduced = s.h.inverse() * x;
    reduced = reduced.array() - reduced.array().floor();
    s.sx.push_back(reduced.x());
    s.sy.push_back(reduced.y());
  }
  s.vx.assign(radius.size(), 0.0);
  s.vy.assign(radius.size(), 0.0);
  s.omega.assign(radius.size(), 0.0);
  s.material = material;
  s.time_step = dt;
  return s;
}

inline ContactMaterial frictionless(double damping_ratio) {
  ContactMaterial m;
  m.friction = 0.0;
  m.cohesion_force = 0.0;
  m.damping_ratio = damping_ratio;
  return m;
}

}  // namespace femdem::dem::testing
