// The contact law (SPEC.md §3) against what it must do, one pair at a time.
#include <catch2/catch.hpp>
#include <cmath>

#include "contact_law.hpp"
#include "femdem/dem/rev.hpp"
#include "test_helpers.hpp"

using namespace femdem::dem;
using femdem::dem::testing::frictionless;
using femdem::dem::testing::hand_made;

namespace {

// Two equal disks (r = 0.5) approaching head-on along x at relative speed v0, in a big cell.
struct Impact {
  double duration = 0.0, restitution = 0.0, min_normal_force = 0.0;
};

Impact simulate_impact(double damping_ratio, double dt) {
  const double v0 = 0.1;
  RevState s =
      hand_made(20.0, {0.5, 0.5}, {{5.0, 5.0}, {6.001, 5.0}}, dt, frictionless(damping_ratio));
  s.vx = {0.5 * v0, -0.5 * v0};
  Rev rev(s);
  CellControl fixed;  // L = 0
  Impact out;
  bool started = false;
  std::uint64_t touching_steps = 0;
  for (int step = 0; step < 200000; ++step) {
    rev.advance(fixed, 1);
    const bool touching = rev.touching_contacts() > 0;
    if (touching) {
      started = true;
      ++touching_steps;
      // Force on grain 1 (second) along +x: the normal force itself.
      out.min_normal_force = std::min(out.min_normal_force, rev.force_x()[1]);
    } else if (started) {
      break;
    }
  }
  out.duration = static_cast<double>(touching_steps) * dt;
  out.restitution = (rev.state().vx[1] - rev.state().vx[0]) / v0;
  return out;
}

}  // namespace

TEST_CASE("two-disk normal impact matches the spring-dashpot solution", "[contact]") {
  const double kn = 1000.0;
  const double mass = grain_mass(0.5), reduced_mass = 0.5 * mass;
  const double omega0 = std::sqrt(kn / reduced_mass);
  for (double beta : {0.0, 0.3, 0.7}) {
    const double omega_d = omega0 * std::sqrt(1.0 - beta * beta);
    const double dt = 5e-4 / omega0;
    const Impact impact = simulate_impact(beta, dt);
    const double expected_duration = M_PI / omega_d;
    const double expected_restitution = std::exp(-beta * M_PI / std::sqrt(1.0 - beta * beta));
    INFO("beta = " << beta << " duration " << impact.duration << " vs " << expected_duration
                   << ", restitution " << impact.restitution << " vs " << expected_restitution);
    CHECK(impact.duration == Approx(expected_duration).epsilon(2e-3));
    CHECK(impact.restitution == Approx(expected_restitution).epsilon(3e-3));
    // The damping force is not clipped: at separation the spring force is zero and the total
    // normal force is the attraction -c e v0 of the dashpot.
    const double dashpot = 2.0 * beta * std::sqrt(reduced_mass * kn);
    if (beta > 0.0) CHECK(impact.min_normal_force < -0.9 * dashpot * expected_restitution * 0.1);
  }
}

TEST_CASE("tangential force grows with kt and saturates at mu f_el", "[contact]") {
  ContactMaterial m;                                            // kn = kt = 1000, mu = 0.5, f_c = 1
  const double overlap = 2.05e-3, dt = 1e-3, slip_rate = 0.01;  // limit 1.025: not a multiple
  const double limit = m.friction * m.normal_stiffness * overlap;
  const detail::ContactConstants constants(m, dt);
  double ft = 0.0;
  std::uint8_t flags = kTouching;  // cohesionless
  int first_sliding_step = -1;
  for (int step = 0; step < 200; ++step) {
    const detail::ContactStep c =
        detail::contact_step(constants, overlap, 0.0, slip_rate, 0.0, ft, flags);
    const double trial = ft - m.tangential_stiffness * slip_rate * dt;
    if (std::abs(trial) <= limit) {
      CHECK(c.tangential_force == Approx(trial).epsilon(1e-14));
      CHECK_FALSE(c.flags & kSliding);
    } else {
      if (first_sliding_step < 0) first_sliding_step = step;
      CHECK(c.tangential_force == Approx(-limit).epsilon(1e-14));
      CHECK(c.flags & kSliding);
      CHECK(c.friction_loss > 0.0);
    }
    ft = c.tangential_force;
    flags = c.flags;
  }
  // Onset after limit / (kt v dt) steps.
  const int expected =
      static_cast<int>(std::floor(limit / (m.tangential_stiffness * slip_rate * dt)));
  CHECK(first_sliding_step == expected);
  // The Coulomb test uses f_el only: cohesion and damping do not change the limit.
  const detail::ContactStep damped =
      detail::contact_step(constants, overlap, -5.0, slip_rate, 10.0, -limit, kTouching);
  CHECK(damped.tangential_force == Approx(-limit).epsilon(1e-14));
  CHECK(damped.normal_force == Approx(m.normal_stiffness * overlap + 50.0).epsilon(1e-14));
}

TEST_CASE("cement adds a constant attraction and breaks for good on sliding", "[contact]") {
  ContactMaterial m;
  const double overlap = 5e-4, dt = 1e-3;
  const detail::ContactConstants constants(m, dt);
  const detail::ContactStep held =
      detail::contact_step(constants, overlap, 0.0, 0.0, 0.0, 0.0, kTouching | kCemented);
  CHECK(held.flags & kCemented);
  CHECK(held.normal_force == Approx(m.normal_stiffness * overlap - m.cohesion_force));
  CHECK(held.normal_force < 0.0);  // attractive
  // Slide it: the cement is lost in the very step, with no cohesion in the force.
  const detail::ContactStep slid =
      detail::contact_step(constants, overlap, 0.0, 1.0, 0.0, 0.0, kTouching | kCemented);
  CHECK(slid.flags & kSliding);
  CHECK_FALSE(slid.flags & kCemented);
  CHECK(slid.normal_force == Approx(m.normal_stiffness * overlap));
  CHECK(slid.breakage_energy == Approx(-m.cohesion_force * overlap));
  // Irreversible: the next, non-sliding step stays cohesionless.
  const detail::ContactStep after =
      detail::contact_step(constants, overlap, 0.0, 0.0, 0.0, slid.tangential_force, slid.flags);
  CHECK_FALSE(after.flags & kCemented);
  CHECK_FALSE(after.flags & kSliding);
}

namespace {

// Four cemented disks in a ring through the periodic boundary along x: stretching the cell
// loads every bond in tension with the same force, -sigma11 S / (4 |l|).
RevState cemented_chain() {
  const double r = 0.5, kn = 1000.0, cohesion = 1.0;
  const double gap = 1.0 - cohesion / kn;  // centre distance at zero force: kn delta = f_c
  ContactMaterial m;
  m.damping_ratio = 0.7;
  std::vector<Eigen::Vector2d> x;
  for (int k = 0; k < 4; ++k) x.emplace_back(0.5 + k * gap, 5.0);
  RevState s = hand_made(1.0, {r, r, r, r}, x, 2e-3, m);
  s.h << 4.0 * gap, 0.0, 0.0, 10.0;
  s.h_reference = s.h;
  for (int k = 0; k < 4; ++k) s.sx[k] = (0.5 + k * gap) / (4.0 * gap);
  return s;
}

double chain_tension(const Rev& rev) {
  const double length = 1.0 - 1e-3;  // |l| to 1e-6, good enough for a force at the 1e-3 level
  return rev.contact_stress()(0, 0) * rev.cell_area() / (4.0 * length);
}

}  // namespace

TEST_CASE("a cemented chain holds a tensile load up to f_c, breaks beyond, and stays broken",
          "[contact][cement]") {
  Rev rev(cemented_chain());
  // Mark the four touching bonds cemented.
  RevState s = rev.state();
  for (auto& f : s.pair_flags) f = kTouching | kCemented;
  s.cemented_at_reference = s.pair_flags.size();
  REQUIRE(s.pair_flags.size() == 4);
  rev.set_state(s);

  CellControl pull;
  pull.strain_rate = {5e-6, 0.0, 0.0};  // quasi-static: the bond opens over ~1e-3 of strain
  double max_tension = 0.0;
  int steps = 0;
  while (rev.state().broken_by_opening == 0 && steps < 400000) {
    rev.advance(pull, 1);
    ++steps;
    max_tension = std::max(max_tension, chain_tension(rev));
  }
  REQUIRE(rev.state().broken_by_opening >= 1);
  INFO("max tension " << max_tension << " after " << steps << " steps");
  // f_c = p* a sigma2 = 1, up to the dashpot of the ring's small vibrations (~1e-3).
  CHECK(max_tension == Approx(1.0).epsilon(2e-3));
  // Once a bond is gone the ring carries nothing.
  rev.advance(pull, 2000);
  CHECK(std::abs(chain_tension(rev)) < 1e-3);

  // Push back until every pair touches again: new contacts are cohesionless, so pulling again
  // meets no resistance in tension.
  CellControl push;
  push.strain_rate = {-2e-5, 0.0, 0.0};
  for (int k = 0; k < 200000 && rev.touching_contacts() < 4; ++k) rev.advance(push, 1);
  REQUIRE(rev.touching_contacts() == 4);
  std::size_t cemented = 0;
  for (auto f : rev.state().pair_flags) cemented += (f & kCemented) ? 1 : 0;
  CHECK(cemented < 4);
  double max_tension_again = 0.0;
  for (int k = 0; k < 3000; ++k) {
    rev.advance(pull, 1);
    max_tension_again = std::max(max_tension_again, chain_tension(rev));
  }
  CHECK(max_tension_again < 0.05);
}
