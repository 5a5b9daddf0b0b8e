// The condensed tangent is the consistent tangent of the quasi-static REV: at an equilibrium
// where no contact changes status it equals central differences of the static answer sigma(F)
// (dem::deform_quasi_statically), which are well defined (the same for probes 100 times apart)
// and objective (a spin W gives W sigma - sigma W); so is the condensed tangent.
#include <catch2/catch.hpp>

#include "femdem/couple/rev_material.hpp"
#include "femdem/dem/preparation.hpp"
#include "femdem/dem/static_equilibrium.hpp"

namespace femdem::couple {
namespace {

Eigen::Matrix4d static_differences(const dem::Rev& rev, double epsilon,
                                   const dem::StaticOptions& options) {
  const Eigen::Matrix2d F = dem::deformation_gradient(rev.state());
  Eigen::Matrix4d differences;
  for (int column = 0; column < 4; ++column) {
    Eigen::Matrix2d G = Eigen::Matrix2d::Zero();
    G(column / 2, column % 2) = epsilon;
    Eigen::Matrix2d sigma[2];
    for (int side = 0; side < 2; ++side) {
      dem::Rev probe = rev;
      const Eigen::Matrix2d increment = (side == 0 ? 1.0 : -1.0) * G;
      dem::deform_quasi_statically(probe, (Eigen::Matrix2d::Identity() + increment) * F, options);
      sigma[side] = probe.contact_stress();
      REQUIRE(probe.state().broken_by_opening == rev.state().broken_by_opening);
      REQUIRE(probe.state().broken_by_sliding == rev.state().broken_by_sliding);
    }
    const Eigen::Matrix2d derivative = (sigma[0] - sigma[1]) / (2.0 * epsilon);
    for (int i = 0; i < 2; ++i)
      for (int j = 0; j < 2; ++j) differences(2 * i + j, column) = derivative(i, j);
  }
  return differences;
}

Eigen::Vector4d flat(const Eigen::Matrix2d& m) {
  return {m(0, 0), m(0, 1), m(1, 0), m(1, 1)};
}

TEST_CASE("the condensed tangent is the derivative of the static answer, and objective",
          "[static]") {
  dem::RevConfig config;
  config.n_grains = 100;
  config.seed = 3;
  dem::Rev rev(dem::prepare_rev(config));
  // No contact may change status under the probes: friction high enough that none slides.
  dem::ContactMaterial material = rev.state().material;
  material.friction = 1e3;
  rev.set_material(material);
  dem::equilibrate(rev);
  dem::StaticOptions options;
  options.unbalanced_tolerance = 1e-12;  // the probes' error well below the difference
  dem::equilibrate(rev, options);
  const Eigen::Matrix4d c = static_differences(rev, 1e-6, options);
  const Eigen::Matrix4d wide = static_differences(rev, 1e-4, options);
  INFO("central differences, 1e-6:\n" << c << "\n1e-4:\n" << wide);
  CHECK((c - wide).norm() < 1e-6 * c.norm());
  const Eigen::Matrix4d condensed = condensed_spatial_tangent(rev);
  INFO("condensed:\n" << condensed);
  CHECK((condensed - c).norm() < 1e-5 * c.norm());  // measured 3e-10
  // Spin W = e1 (x) e2 - e2 (x) e1 against shear D = e1 (x) e2 + e2 (x) e1.
  Eigen::Matrix2d W;
  W << 0.0, 1.0, -1.0, 0.0;
  const Eigen::Matrix2d sigma = rev.contact_stress();
  const Eigen::Vector4d objective = flat(W * sigma - sigma * W);
  for (const Eigen::Matrix4d* tangent : {&c, &condensed}) {
    const Eigen::Vector4d spin_response = tangent->col(1) - tangent->col(2),
                          shear_response = tangent->col(1) + tangent->col(2);
    INFO("spin response " << spin_response.transpose() << ", objective " << objective.transpose()
                          << ", shear response " << shear_response.norm());
    CHECK((spin_response - objective).norm() < 1e-4 * shear_response.norm());
  }
}

}  // namespace
}  // namespace femdem::couple
