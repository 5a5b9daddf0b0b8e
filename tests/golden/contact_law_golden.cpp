// Golden table of the contact law: one pair driven step by step through the law itself
// (detail::contact_step, the code the contact loop inlines), and two-grain REVs driven by the
// whole library (neighbour list, periodic images, Love-Weber stress, energy ledger, opening).
#include <Eigen/Dense>
#include <cmath>
#include <string>
#include <vector>

#include "contact_law.hpp"
#include "femdem/dem/rev.hpp"
#include "golden_tables.hpp"

namespace femdem::golden {
namespace {

using dem::ContactMaterial;

// kt differs from kn and the radii differ, so that a swapped stiffness or radius shows.
ContactMaterial law_material() {
  ContactMaterial m;
  m.normal_stiffness = 1000.0;
  m.tangential_stiffness = 600.0;
  m.friction = 0.5;
  m.cohesion_force = 1.0;
  m.damping_ratio = 0.7;
  return m;
}

// One pair: a piece of constant relative velocity (normal, tangential) for `steps` steps.
struct Segment {
  double normal_velocity, tangential_velocity;
  int steps;
};
struct PairCase {
  std::string name;
  double overlap;           // at the first step
  double tangential_force;  // history carried in, in units of the Coulomb limit mu kn overlap
  bool cemented;
  bool damped;
  std::vector<Segment> segments;
};

std::vector<PairCase> pair_cases() {
  return {
      // Tangential loading to the Coulomb limit (1.0) at constant overlap, then reversal.
      {"slide-and-reverse", 2e-3, 0.0, false, false, {{0.0, 0.2, 6}, {0.0, -0.2, 6}}},
      // A cemented contact: the attraction f_c until it slides, then cohesionless for good.
      {"cemented-breaks-by-sliding", 1.5e-3, 0.0, true, false, {{0.0, -0.15, 5}, {0.0, 0.05, 3}}},
      // A cemented contact opening with damping: attraction, then the shrinking Coulomb limit
      // catches the tangential force carried in.
      {"cemented-opening-damped", 1e-3, 0.6, true, true, {{0.1, 0.01, 4}}},
      // Approaching with damping, tangential history of the opposite sign unloaded and reloaded.
      {"approach-history-reversed", 1e-3, -0.9, false, true, {{-0.05, 0.3, 8}}},
      // The Coulomb test's edge: a trial force at the limit exactly (sticks: |f_t| > limit
      // slides) and 5e-7 below it, then pushed over it by a tiny slip.
      {"at-the-limit", 2e-3, 1.0, false, false, {{0.0, 0.0, 2}}},
      {"just-below-the-limit", 2e-3, 1.0 - 5e-7, false, false, {{0.0, 0.0, 1}, {0.0, -1e-6, 2}}},
  };
}

void add_pair_rows(Table& t) {
  const ContactMaterial m = law_material();
  const double dt = 2e-3, r1 = 0.5, r2 = 0.4;
  const dem::detail::ContactConstants constants(m, dt);
  const double damping = dem::detail::damping_coefficient(m, r1, r2);
  for (const PairCase& c : pair_cases()) {
    double overlap = c.overlap, ft = c.tangential_force * constants.friction_stiffness * overlap;
    std::uint8_t flags = dem::kTouching | (c.cemented ? dem::kCemented : 0);
    int step = 0;
    for (const Segment& s : c.segments)
      for (int k = 0; k < s.steps; ++k, ++step) {
        const auto out =
            dem::detail::contact_step(constants, overlap, s.normal_velocity, s.tangential_velocity,
                                      c.damped ? damping : 0.0, ft, flags);
        const bool cemented = out.flags & dem::kCemented;
        t.add("law " + c.name + " " + std::to_string(step),
              {number(overlap), number(s.normal_velocity), number(s.tangential_velocity),
               number(out.normal_force), number(out.tangential_force),
               integer((out.flags & dem::kTouching) ? 1 : 0), integer(cemented ? 1 : 0),
               integer((out.flags & dem::kSliding) ? 1 : 0), number(out.friction_loss),
               number(out.breakage_energy), number(0.5 * m.normal_stiffness * overlap * overlap),
               number(out.tangential_force * out.tangential_force / (2.0 * m.tangential_stiffness)),
               number(cemented ? -m.cohesion_force * overlap : 0.0)});
        ft = out.tangential_force;
        flags = out.flags;
        overlap -= s.normal_velocity * dt;  // v_n > 0 separates
      }
  }
}

// Two disks in a periodic square cell, at rest but for the given velocities.
struct TwoGrainCase {
  std::string name;
  Eigen::Vector2d first, second;  // physical positions (wrapped into the cell)
  Eigen::Vector2d v_first, v_second;
  double omega_first, omega_second;
  bool cemented;
  int steps, every;
};

std::vector<TwoGrainCase> two_grain_cases() {
  const double side = 6.0, c30 = std::cos(M_PI / 6), s30 = std::sin(M_PI / 6);
  const double apart = 0.9 + 5e-4;   // r1 + r2 + a gap: they touch after a few steps
  const double bonded = 0.9 - 1e-3;  // overlap f_c / kn: a cemented pair at zero force
  return {
      // Oblique impact through the periodic boundary along x (the minimum image): touching,
      // sliding, apart again.
      {"oblique-through-boundary",
       {0.2, 3.0},
       {0.2 - apart * c30 + side, 3.0 - apart * s30},
       {-0.03, 0.04},
       {0.03, -0.04},
       0.0,
       0.5,
       false,
       60,
       3},
      // A cemented pair pulled apart along y: attraction, then the bond breaks by opening.
      {"cemented-pulled-apart",
       {3.0, 3.0},
       {3.0, 3.0 + bonded},
       {0.0, -0.1},
       {0.0, 0.1},
       0.0,
       0.0,
       true,
       12,
       1},
      // A cemented pair twisted by a spin: the bond breaks by sliding.
      {"cemented-twisted",
       {2.0, 2.5},
       {2.0 + bonded * c30, 2.5 + bonded * s30},
       {0.0, 0.0},
       {0.0, 0.0},
       0.0,
       0.3,
       true,
       60,
       3},
  };
}

dem::RevState two_grain_state(const TwoGrainCase& c) {
  dem::RevState s;
  const double side = 6.0;
  s.h = side * Eigen::Matrix2d::Identity();
  s.h_reference = s.h;
  s.radius = {0.5, 0.4};
  for (const Eigen::Vector2d& x : {c.first, c.second}) {
    Eigen::Vector2d reduced = x / side;
    reduced = reduced.array() - reduced.array().floor();
    s.sx.push_back(reduced.x());
    s.sy.push_back(reduced.y());
  }
  s.vx = {c.v_first.x(), c.v_second.x()};
  s.vy = {c.v_first.y(), c.v_second.y()};
  s.omega = {c.omega_first, c.omega_second};
  s.material = law_material();
  s.time_step = 2e-3;
  return s;
}

void add_two_grain_rows(Table& t) {
  for (const TwoGrainCase& c : two_grain_cases()) {
    dem::Rev rev(two_grain_state(c));
    if (c.cemented) {
      dem::RevState s = rev.state();
      for (auto& f : s.pair_flags) f = dem::kTouching | dem::kCemented;
      s.cemented_at_reference = 1;
      rev.set_state(s);
    }
    rev.reset_energy_ledger();
    const dem::CellControl fixed;  // L = 0
    for (int step = 0; step <= c.steps; step += c.every) {
      if (step > 0) rev.advance(fixed, c.every);
      const dem::RevState& s = rev.state();
      int flags = 0;
      double ft = 0.0;
      for (std::size_t k = 0; k < s.pair_flags.size(); ++k)
        flags |= s.pair_flags[k], ft += s.tangential_force[k];
      const Eigen::Matrix2d& sigma = rev.contact_stress();
      t.add("pair " + c.name + " " + std::to_string(step),
            {number(rev.force_x()[1]), number(rev.force_y()[1]), number(rev.torque()[0]),
             number(rev.torque()[1]), number(ft), integer((flags & dem::kTouching) ? 1 : 0),
             integer((flags & dem::kCemented) ? 1 : 0), integer((flags & dem::kSliding) ? 1 : 0),
             integer(static_cast<long long>(s.broken_by_sliding)),
             integer(static_cast<long long>(s.broken_by_opening)), number(sigma(0, 0)),
             number(sigma(1, 1)), number(sigma(0, 1)), number(sigma(1, 0)),
             number(rev.kinetic_energy()), number(rev.potential_energy()),
             number(s.energy.friction_dissipated), number(s.energy.damping_dissipated),
             number(s.energy.breakage_released)});
    }
  }
}

}  // namespace

Table contact_law_table() {
  Table t;
  t.name = "contact_law";
  t.description =
      "The contact law of libdem, REV units (kn = 1000, kt = 600, mu = 0.5, f_c = 1, damping\n"
      "ratio 0.7, radii 0.5 and 0.4, dt = 2e-3). Rows 'law': one pair through\n"
      "detail::contact_step (libdem/src/contact_law.hpp) step by step; the overlap moves by\n"
      "-v_n dt after each step (v_n > 0 separates). Rows 'pair': two disks in a periodic cell of\n"
      "side 6 driven by dem::Rev (the contact loop, periodic images, Love-Weber stress, the\n"
      "energy ledger, the opening of a bond), every few steps; forces on grain 1.\n"
      "Flags: touching cemented sliding (0/1); energies: friction loss and breakage energy of the\n"
      "step, normal and tangential spring energy, cohesion potential -f_c delta.";
  t.columns =
      "law CASE STEP : overlap v_n v_t f_n f_t touching cemented sliding friction_loss "
      "breakage_energy E_normal E_tangential E_cohesion | pair CASE STEP : fx fy torque_0 "
      "torque_1 f_t touching cemented sliding broken_by_sliding broken_by_opening sigma11 "
      "sigma22 sigma12 sigma21 kinetic potential friction_dissipated damping_dissipated "
      "breakage_released";
  // A handful of operations per value: the same code gives the same bits; 1e-12 leaves room
  // for another compiler's contraction into FMA (a few ulps, amplified by at most 60
  // steps of a stable two-grain motion) and fails on any change of a constant at 1e-9 or more.
  t.tolerance = {1e-12, 1e-15, false,
                 "a few ulps of contraction or reassociation (another compiler, FMA), "
                 "amplified over at most 60 stable steps; a 1e-9 change of any constant fails"};
  add_pair_rows(t);
  add_two_grain_rows(t);
  return t;
}

}  // namespace femdem::golden
