#pragma once
// Small hand-made REVs for the unit tests.
#include <catch2/catch.hpp>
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

// Every field that carries the future of a state, compared bit for bit.
inline void require_identical(const RevState& a, const RevState& b) {
  REQUIRE(a.radius == b.radius);
  REQUIRE(a.sx == b.sx);
  REQUIRE(a.sy == b.sy);
  REQUIRE(a.vx == b.vx);
  REQUIRE(a.vy == b.vy);
  REQUIRE(a.omega == b.omega);
  REQUIRE(a.h == b.h);
  REQUIRE(a.h_reference == b.h_reference);
  REQUIRE(a.remap == b.remap);
  REQUIRE(a.pair_first == b.pair_first);
  REQUIRE(a.pair_second == b.pair_second);
  REQUIRE(a.tangential_force == b.tangential_force);
  REQUIRE(a.pair_flags == b.pair_flags);
  REQUIRE(a.steps == b.steps);
  REQUIRE(a.broken_by_sliding == b.broken_by_sliding);
  REQUIRE(a.broken_by_opening == b.broken_by_opening);
  REQUIRE(a.energy.work_on_cell == b.energy.work_on_cell);
  REQUIRE(a.energy.friction_dissipated == b.energy.friction_dissipated);
  REQUIRE(a.energy.damping_dissipated == b.energy.damping_dissipated);
  REQUIRE(a.energy.breakage_released == b.energy.breakage_released);
  REQUIRE(a.controller.integral == b.controller.integral);
}

}  // namespace femdem::dem::testing
