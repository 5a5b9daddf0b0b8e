#pragma once
// The paper's contact law for one pair, one time step (internal; inlined into the contact loop
// and called directly by the unit tests, so both exercise the same code).
//
// Forces act on grain 2 (`second`), the opposite on grain 1; n points from 1 to 2, t = e3 x n.
// * elastic normal force f_el = kn delta;
// * cohesion: a constant attraction f_c at a cemented contact, f_n = f_el - f_c + damping;
// * tangential spring, incremental: f_t <- f_t - kt du_t;
// * Coulomb |f_t| <= mu f_el (elastic part only, damping left out); on sliding f_t = +-mu f_el;
// * a cemented contact loses its cement for good when it slides (here) or opens (caller).
#include <cmath>
#include <cstdint>

#include "femdem/dem/rev_state.hpp"

namespace femdem::dem::detail {

struct ContactStep {
  double normal_force;      // f_n, positive repulsive (includes cohesion and damping)
  double tangential_force;  // f_t along t
  std::uint8_t flags;       // kTouching, kCemented (if still intact), kSliding
  double friction_loss;     // energy dissipated by slip in this step
  double breakage_energy;   // jump term of the cohesion potential when the cement breaks
};

// The material constants the law uses, combined once per step rather than once per contact.
struct ContactConstants {
  explicit ContactConstants(const ContactMaterial& m, double dt)
      : normal_stiffness(m.normal_stiffness),
        tangential_stiffness(m.tangential_stiffness),
        tangential_step(m.tangential_stiffness * dt),
        friction_stiffness(m.friction * m.normal_stiffness),
        cohesion_force(m.cohesion_force),
        half_inverse_kt(m.tangential_stiffness > 0.0 ? 0.5 / m.tangential_stiffness : 0.0) {}
  double normal_stiffness, tangential_stiffness, tangential_step, friction_stiffness,
      cohesion_force, half_inverse_kt;
};

// overlap > 0; velocities are those of the contact point of 2 relative to 1.
inline ContactStep contact_step(const ContactConstants& m, double overlap, double normal_velocity,
                                double tangential_velocity, double damping_coefficient,
                                double tangential_before, std::uint8_t flags_before) {
  ContactStep out;
  out.flags = static_cast<std::uint8_t>((flags_before & kCemented) | kTouching);
  out.friction_loss = 0.0;
  out.breakage_energy = 0.0;
  const double elastic = m.normal_stiffness * overlap;
  double ft = tangential_before - m.tangential_step * tangential_velocity;
  const double limit = m.friction_stiffness * overlap;  // mu f_el
  if (std::abs(ft) > limit) {
    const double clipped = std::copysign(limit, ft);
    // Leapfrog pairs the force of step n with the motion around it, so the work of the slip is
    // trapezoidal in f_t: (f_before + f_after) (f_trial - f_after) / (2 kt).
    out.friction_loss = (tangential_before + clipped) * (ft - clipped) * m.half_inverse_kt;
    ft = clipped;
    out.flags |= kSliding;
    if (out.flags & kCemented) {
      out.flags &= static_cast<std::uint8_t>(~kCemented);
      out.breakage_energy = -m.cohesion_force * overlap;  // -f_c delta jumps to zero
    }
  }
  out.tangential_force = ft;
  out.normal_force = elastic - damping_coefficient * normal_velocity -
                     ((out.flags & kCemented) ? m.cohesion_force : 0.0);
  return out;
}

// Viscous normal damping coefficient of a pair: a fraction of critical, 2 beta sqrt(m_eff kn).
inline double damping_coefficient(const ContactMaterial& m, double radius_1, double radius_2) {
  const double mass_1 = grain_mass(radius_1), mass_2 = grain_mass(radius_2);
  return 2.0 * m.damping_ratio *
         std::sqrt(mass_1 * mass_2 / (mass_1 + mass_2) * m.normal_stiffness);
}

// Minimum-image wrap of a reduced-coordinate difference in (-1, 1): branch-free, and identical
// to subtracting nearbyint() (ties at +-0.5 go to zero in both).
inline double minimum_image(double ds) {
  return ds - static_cast<double>(ds > 0.5) + static_cast<double>(ds < -0.5);
}

// Wrap a reduced coordinate that moved by less than one period back into [0, 1).
inline double wrap_unit(double s) {
  s += static_cast<double>(s < 0.0) - static_cast<double>(s >= 1.0);
  return s < 1.0 ? s : 0.0;  // s = -tiny gives exactly 1.0 after the shift
}

}  // namespace femdem::dem::detail
