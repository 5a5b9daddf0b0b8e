// Objectivity: the same REV rotated by an arbitrary angle gives the rotated stress.
#include <catch2/catch.hpp>
#include <cmath>

#include "femdem/dem/preparation.hpp"
#include "femdem/dem/rev.hpp"

using namespace femdem::dem;

namespace {

Eigen::Matrix2d rotation(double angle) {
  Eigen::Matrix2d r;
  r << std::cos(angle), -std::sin(angle), std::sin(angle), std::cos(angle);
  return r;
}

}  // namespace

TEST_CASE("rotating the REV rotates its stress", "[objectivity]") {
  RevConfig config;
  config.n_grains = 120;
  config.seed = 11;
  const RevState reference = prepare_rev(config);
  Eigen::Matrix2d target;  // a biaxial-like deformation with some shear
  target << 0.99, 0.004, -0.002, 1.006;
  Rev original(reference);
  original.deform_to(target, 2.0);  // loaded state, far from isotropic

  for (double angle : {0.3, 1.234, 2.9}) {
    const Eigen::Matrix2d r = rotation(angle);
    Rev turned(rotated(original.state(), r, RotationReference::kRotate));
    const Eigen::Matrix2d expected = r * original.contact_stress() * r.transpose();
    INFO("angle " << angle);
    // Single evaluation: round-off only.
    CHECK((turned.contact_stress() - expected).norm() <= 1e-12 * expected.norm());

    // A short run with the rotated deformation R F R^T: the trajectories stay together up to
    // the growth of round-off.
    Rev a = original, b = turned;
    Eigen::Matrix2d further;
    further << 0.985, 0.006, -0.003, 1.008;
    a.deform_to(further, 1.0);
    b.deform_to(r * further * r.transpose(), 1.0);
    const Eigen::Matrix2d expected_after = r * a.contact_stress() * r.transpose();
    CHECK((b.contact_stress() - expected_after).norm() <= 1e-8 * expected_after.norm());
  }
}
