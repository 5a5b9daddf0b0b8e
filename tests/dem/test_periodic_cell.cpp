// The periodic cell: images, conservation laws, lattice reduction under large shear.
#include <catch2/catch.hpp>
#include <cmath>

#include "femdem/dem/load_path.hpp"
#include "femdem/dem/measures.hpp"
#include "femdem/dem/preparation.hpp"
#include "femdem/dem/rev.hpp"
#include "neighbour_list.hpp"
#include "test_helpers.hpp"

using namespace femdem::dem;
using femdem::dem::testing::frictionless;
using femdem::dem::testing::hand_made;

namespace {

RevState small_rev(int n = 100, std::uint64_t seed = 7) {
  RevConfig config;
  config.n_grains = n;
  config.seed = seed;
  return prepare_rev(config);
}

Eigen::Vector2d momentum(const RevState& s) {
  Eigen::Vector2d p = Eigen::Vector2d::Zero();
  for (std::size_t i = 0; i < s.size(); ++i)
    p += grain_mass(s.radius[i]) * Eigen::Vector2d(s.vx[i], s.vy[i]);
  return p;
}

}  // namespace

TEST_CASE("a pair across the periodic boundary feels the same forces as inside", "[periodic]") {
  ContactMaterial m;  // frictional, cohesive, damped
  const double dt = 1e-3;
  // A cemented pair near its zero-force gap (kn delta = f_c), branch along (0.8, 0.6); pair B
  // has the same relative geometry and velocities but straddles the corner of the cell.
  const double gap = 0.9 - 1e-3;
  const Eigen::Vector2d branch(0.8 * gap, 0.6 * gap);
  RevState inside =
      hand_made(10.0, {0.5, 0.4}, {{5.0, 5.0}, Eigen::Vector2d(5.0, 5.0) + branch}, dt, m);
  RevState across =
      hand_made(10.0, {0.5, 0.4}, {{9.7, 9.8}, Eigen::Vector2d(9.7, 9.8) + branch}, dt, m);
  for (RevState* s : {&inside, &across}) {
    s->vx = {1e-4, -2e-4};
    s->vy = {5e-5, 1e-4};
    s->omega = {1e-3, -3e-3};
    s->pair_first = {0};
    s->pair_second = {1};
    s->tangential_force = {0.0};
    s->pair_flags = {kTouching | kCemented};
    s->build_sx = s->sx;
    s->build_sy = s->sy;
    s->build_h = s->h;
  }
  Rev a(inside), b(across);
  CellControl shear;
  shear.strain_rate = {-1e-4, 5e-5, 2e-5};
  for (int step = 0; step < 500; ++step) {
    a.advance(shear, 1);
    b.advance(shear, 1);
    REQUIRE(a.touching_contacts() == 1);
    REQUIRE(b.touching_contacts() == 1);
    // Force scale: the contact force, or the cohesion when the pair is near its zero-force gap
    // (positions are known to ~1e-15 of the cell, forces then to ~kn 1e-14).
    const double scale = std::abs(a.force_x()[0]) + std::abs(a.force_y()[0]) + m.cohesion_force;
    CHECK(std::abs(a.force_x()[0] - b.force_x()[0]) <= 1e-9 * scale);
    CHECK(std::abs(a.force_y()[1] - b.force_y()[1]) <= 1e-9 * scale);
    CHECK(std::abs(a.torque()[1] - b.torque()[1]) <= 1e-9 * scale);
    CHECK((a.contact_stress() - b.contact_stress()).norm() <= 1e-9 * scale / a.cell_area());
  }
  CHECK(a.state().pair_flags[0] == b.state().pair_flags[0]);
  CHECK(a.state().tangential_force[0] == Approx(b.state().tangential_force[0]).margin(1e-12));
}

TEST_CASE("momentum is conserved without damping, energy without damping and friction",
          "[periodic][conservation]") {
  RevState s = small_rev();
  // Stir the packing so that the test is not trivially at rest.
  for (std::size_t i = 0; i < s.size(); ++i) {
    s.vx[i] = 0.02 * std::sin(3.0 * i);
    s.vy[i] = 0.02 * std::cos(5.0 * i);
    s.omega[i] = 0.01 * std::sin(7.0 * i);
  }
  SECTION("momentum, frictional and cohesive contacts") {
    s.material.damping_ratio = 0.0;
    Rev rev(s);
    const Eigen::Vector2d p0 = momentum(rev.state());
    CellControl fixed;
    double impulse = 0.0;
    for (int k = 0; k < 100; ++k) {
      rev.advance(fixed, 50);
      impulse += 50 * rev.state().time_step * rev.force_x().cwiseAbs().sum();
    }
    const Eigen::Vector2d p1 = momentum(rev.state());
    INFO("momentum change " << (p1 - p0).transpose() << " against impulse scale " << impulse);
    CHECK((p1 - p0).norm() <= 1e-12 * impulse);
  }
  SECTION("energy, frictionless and cohesionless, undamped: second-order error, no drift") {
    s.material = frictionless(0.0);
    // The packing's frictional history would be clipped away in the first step: start clean.
    std::fill(s.tangential_force.begin(), s.tangential_force.end(), 0.0);
    auto worst_error = [&](double dt_scale) {
      RevState copy = s;
      copy.time_step *= dt_scale;
      Rev rev(copy);
      const double e0 = rev.kinetic_energy() + rev.potential_energy();
      CellControl fixed;
      double worst = 0.0;
      const int chunk = static_cast<int>(std::lround(50 / dt_scale));
      for (int k = 0; k < 100; ++k) {
        rev.advance(fixed, chunk);
        worst = std::max(worst, std::abs(rev.kinetic_energy() + rev.potential_energy() - e0));
      }
      return worst / e0;
    };
    const double coarse = worst_error(1.0), fine = worst_error(0.5), finest = worst_error(0.25);
    INFO("relative energy error: dt " << coarse << ", dt/2 " << fine << ", dt/4 " << finest);
    // Leapfrog: bounded error of order (omega dt)^2 for smooth forces; contact onsets (a force
    // continuous but with a kink at delta = 0) lower the observed order to between 1 and 2, so
    // two halvings must gain at least a factor 4 overall.
    CHECK(coarse < 1e-3);
    CHECK(coarse / finest > 4.0);
  }
}

TEST_CASE("the energy ledger balances along a biaxial test", "[periodic][energy]") {
  Rev rev(small_rev());
  PathOptions options;
  options.final_strain = 0.03;
  double worst = 0.0;
  run_path(rev, PathKind::kBiaxial, options,
           [&](const Rev& r) { worst = std::max(worst, std::abs(r.energy_balance_error())); });
  const EnergyLedger& e = rev.state().energy;
  INFO("work " << e.work_on_cell << " friction " << e.friction_dissipated << " damping "
               << e.damping_dissipated << " breakage " << e.breakage_released);
  CHECK(e.work_on_cell > 0.0);
  CHECK(e.friction_dissipated > 0.0);
  CHECK(e.breakage_released <= 0.0);
  CHECK(worst < 5e-3);
}

TEST_CASE("lattice reduction changes nothing physical", "[periodic][remap]") {
  Rev rev(small_rev());
  // Shear the cell far beyond the reduced range without letting the grains move, then compare
  // the stress before and after remapping the same configuration.
  RevState s = rev.state();
  Eigen::Matrix2d shear;
  shear << 1.0, 0.0, 0.7, 1.0;
  s.h = shear * s.h;
  s.build_sx.clear();  // force a rebuild in the new cell
  Rev sheared(s);
  RevState remapped = sheared.state();
  REQUIRE(detail::reduce_lattice(remapped));
  remapped.build_sx.clear();
  Rev reduced(remapped);
  CHECK(reduced.touching_contacts() == sheared.touching_contacts());
  CHECK((reduced.contact_stress() - sheared.contact_stress()).norm() <=
        1e-11 * sheared.contact_stress().norm());
  CHECK((deformation_gradient(reduced.state()) - deformation_gradient(sheared.state())).norm() <=
        1e-12);
}

TEST_CASE("simple shear to gamma = 2 across several remaps with continuous stress",
          "[periodic][remap]") {
  Rev rev(small_rev());
  PathOptions options;
  options.rate = 1e-2;  // fast enough for a test; the check is continuity, not quasi-statics
  options.final_strain = 2.0;
  options.output_every = 1e-3;
  std::vector<double> shear_stress;
  std::vector<std::uint64_t> remaps;
  run_path(rev, PathKind::kShear, options, [&](const Rev& r) {
    shear_stress.push_back(r.contact_stress()(1, 0));
    remaps.push_back(r.state().remaps);
  });
  CHECK(rev.state().remaps >= 2);
  CHECK(deformation_gradient(rev.state())(1, 0) == Approx(2.0).epsilon(1e-3));
  // The jump across an output interval containing a remap is no larger than elsewhere.
  std::vector<double> jumps_plain, jumps_remap;
  for (std::size_t k = 1; k < shear_stress.size(); ++k) {
    const double jump = std::abs(shear_stress[k] - shear_stress[k - 1]);
    (remaps[k] != remaps[k - 1] ? jumps_remap : jumps_plain).push_back(jump);
  }
  REQUIRE(!jumps_remap.empty());
  std::sort(jumps_plain.begin(), jumps_plain.end());
  const double p99 = jumps_plain[jumps_plain.size() * 99 / 100];
  for (double jump : jumps_remap) CHECK(jump <= p99);
  for (double tau : shear_stress) REQUIRE(std::isfinite(tau));
}

TEST_CASE("stress is symmetric at equilibrium and the reference state is at sigma2",
          "[periodic][equilibrium]") {
  Rev rev(small_rev(200, 3));
  const RevMeasures m = measure(rev);
  CHECK(std::abs(m.stress(0, 1) - m.stress(1, 0)) <= 1e-3 * m.pressure);
  CHECK((m.stress + Eigen::Matrix2d::Identity()).cwiseAbs().maxCoeff() <= 3e-3);
  CHECK(m.cemented_fraction == 1.0);
  CHECK(m.coordination > 3.0);
  CHECK(m.coordination_without_rattlers >= m.coordination);
  CHECK(m.packing_fraction > 0.8);
  CHECK(m.fabric.trace() == Approx(1.0));
}

TEST_CASE("a cell too small for the minimum image is refused with a clear message",
          "[periodic][refusal]") {
  RevState s = hand_made(2.0, {0.5, 0.5}, {{0.5, 0.5}, {1.5, 1.5}}, 1e-3, ContactMaterial{});
  CHECK_THROWS_WITH(Rev(s), Catch::Contains("REV cell too small"));
}
