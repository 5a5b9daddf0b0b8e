// The quasi-static REV (libdem/src/static_equilibrium.cpp, docs/dem.md "Static equilibrium"):
// every answer is an equilibrium by the time-stepping code's own force evaluation (an
// independent code path: the contact loop), answers are reproducible bit for bit, do not depend
// on the observer's frame, and agree with damped dynamics relaxed to the same equilibrium.
#include <catch2/catch.hpp>
#include <cmath>

#include "femdem/dem/preparation.hpp"
#include "femdem/dem/static_equilibrium.hpp"

namespace femdem::dem {
namespace {

const RevState& prepared_100() {
  static const RevState state = [] {
    RevConfig config;  // the paper's contact parameters
    config.n_grains = 100;
    config.seed = 7;
    return prepare_rev(config);
  }();
  return state;
}

Eigen::Matrix2d biaxial(double axial) {
  Eigen::Matrix2d F;
  F << 1.0 + 0.3 * axial, 0.0, 0.0, 1.0 - axial;
  return F;
}

void require_equilibrium(const Rev& rev, double tolerance) {
  INFO("force ratio " << rev.unbalanced_force_ratio() << ", torque ratio "
                      << rev.unbalanced_torque_ratio());
  REQUIRE(rev.unbalanced_force_ratio() <= tolerance);
  REQUIRE(rev.unbalanced_torque_ratio() <= tolerance);
  for (std::size_t p = 0; p < rev.state().size(); ++p) {
    REQUIRE(rev.state().vx[p] == 0.0);
    REQUIRE(rev.state().omega[p] == 0.0);
  }
}

TEST_CASE("equilibrate brings a prepared REV from 2e-3 to 1e-6 unbalanced force and torque",
          "[static]") {
  Rev rev(prepared_100());
  REQUIRE(rev.unbalanced_force_ratio() > 1e-4);  // the preparation stops at 2e-3
  const Eigen::Matrix2d before = rev.contact_stress();
  const StaticReport report = equilibrate(rev);
  require_equilibrium(rev, 1e-6);
  CHECK(report.crossings == 0);
  // Relaxing the last 2e-3 of imbalance moves the stress by about as much.
  CHECK((rev.contact_stress() - before).norm() < 1e-2 * before.norm());
}

TEST_CASE("a quasi-static biaxial path is in equilibrium after every increment", "[static]") {
  Rev rev(prepared_100());
  equilibrate(rev);
  double previous = rev.contact_stress()(1, 1);
  for (int k = 1; k <= 4; ++k) {
    const StaticReport report = deform_quasi_statically(rev, biaxial(2.5e-3 * k));
    INFO("increment " << k);
    require_equilibrium(rev, 1e-6);
    CHECK(report.force_ratio == rev.unbalanced_force_ratio());
    REQUIRE((deformation_gradient(rev.state()) - biaxial(2.5e-3 * k)).norm() < 1e-14);
    // Axial compression loads the specimen: sigma22 (tension positive) goes down.
    CHECK(rev.contact_stress()(1, 1) < previous);
    previous = rev.contact_stress()(1, 1);
  }
}

TEST_CASE("the same start and the same F give the same equilibrium bit for bit", "[static]") {
  Rev first(prepared_100()), second(prepared_100());
  for (Rev* rev : {&first, &second}) {
    equilibrate(*rev);
    deform_quasi_statically(*rev, biaxial(5e-3));
  }
  REQUIRE(first.state().sx == second.state().sx);
  REQUIRE(first.state().sy == second.state().sy);
  REQUIRE(first.state().tangential_force == second.state().tangential_force);
  REQUIRE(first.state().pair_flags == second.state().pair_flags);
}

TEST_CASE("the quasi-static answer does not depend on the observer's frame", "[static]") {
  // Observer turned by R: the reference cell, F and every answer turn with it (F -> R F R^T,
  // sigma -> R sigma R^T); sub-step sizes use a frame-free norm, so the paths are the same.
  Rev rev(prepared_100());
  equilibrate(rev);
  const double angle = 0.7;
  Eigen::Matrix2d R;
  R << std::cos(angle), -std::sin(angle), std::sin(angle), std::cos(angle);
  Rev turned(rotated(rev.state(), R, RotationReference::kRotate));
  const Eigen::Matrix2d F = biaxial(2.5e-3);
  const StaticReport a = deform_quasi_statically(rev, F);
  const StaticReport b = deform_quasi_statically(turned, R * F * R.transpose());
  const Eigen::Matrix2d expected = R * rev.contact_stress() * R.transpose();
  INFO("substeps " << a.substeps << " / " << b.substeps);
  CHECK((turned.contact_stress() - expected).norm() < 1e-9 * expected.norm());
  CHECK(turned.state().broken_by_sliding == rev.state().broken_by_sliding);
  CHECK(turned.state().broken_by_opening == rev.state().broken_by_opening);
}

TEST_CASE("a small elastic increment matches damped dynamics relaxed to the same equilibrium",
          "[static]") {
  // Friction high enough that nothing slides and a strain too small to open a bond: the answer
  // is the contact network's elastic response, which dynamics reaches too once relaxed.
  Rev base(prepared_100());
  ContactMaterial material = base.state().material;
  material.friction = 1e3;
  base.set_material(material);
  equilibrate(base);
  const Eigen::Matrix2d F = biaxial(1e-5);
  Rev quasi_static = base, dynamic = base;
  deform_quasi_statically(quasi_static, F);
  dynamic.deform_to(F, 2000 * dynamic.state().time_step);
  dynamic.relax(1e-9, 1e-12, 2'000'000);
  const Eigen::Matrix2d change = quasi_static.contact_stress() - base.contact_stress();
  const Eigen::Matrix2d gap = quasi_static.contact_stress() - dynamic.contact_stress();
  INFO("stress change " << change.norm() << ", static - dynamic " << gap.norm());
  CHECK(gap.norm() < 1e-5 * change.norm());  // measured 6e-7: the relaxation's own residual
}

}  // namespace
}  // namespace femdem::dem
