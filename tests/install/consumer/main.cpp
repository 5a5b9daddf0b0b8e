// A program outside femdem linked against the installed package: one call into each library,
// each checked against a closed-form value, so that a wrong link (or a wrong header) fails.
#include <cmath>
#include <cstdio>

#include "femdem/couple/rev_material.hpp"
#include "femdem/dem/preparation.hpp"
#include "femdem/dem/rev_config.hpp"
#include "femdem/fem/laws.hpp"
#include "femdem/fem/mesh.hpp"
#include "femdem/fem/solver.hpp"

namespace {
int failures = 0;
void expect_close(const char* what, double value, double expected, double tolerance) {
  const bool ok = std::abs(value - expected) <= tolerance * std::abs(expected);
  std::printf("%s %s = %.10g (expected %.10g)\n", ok ? "ok  " : "FAIL", what, value, expected);
  if (!ok) ++failures;
}
}  // namespace

int main() {
  using namespace femdem;
  // libdem (and yaml-cpp inside it): a REV configuration parsed from text; the stable time step
  // of the contact law is positive and finite.
  const dem::RevConfig config = dem::parse_rev_config("n_grains: 50\nseed: 3\n", "consumer");
  const double dt = dem::stable_time_step(config);
  std::printf("%s dem: stable time step %.4g\n", dt > 0 && std::isfinite(dt) ? "ok  " : "FAIL", dt);
  if (!(dt > 0 && std::isfinite(dt))) ++failures;

  // libfem (and METIS, through the sparse solver): a 2 x 2 Q4 linear elastic block under 1 %
  // uniaxial compression in plane strain, sides free. Exact: sigma_yy = E / (1 - nu^2) eps_yy,
  // so the top reaction is E / (1 - nu^2) * 0.01 * width.
  fem::RectangleSpec spec;
  spec.nx = spec.ny = 2;
  spec.type = fem::ElementType::Q4;
  const fem::Mesh mesh = fem::make_rectangle_mesh(spec);
  const fem::LinearElasticParameters elastic{100.0, 0.25};
  auto law =
      fem::with_strain_measure(fem::make_linear_elastic(elastic), fem::StrainMeasure::linear);
  fem::StaticSolver solver(mesh, fem::Kinematics::small,
                           {{"domain", std::make_shared<fem::PointwiseMaterial>(law)}});
  fem::Stage stage;
  fem::ImposedDisplacement bottom{"bottom", {}}, corner{"corner", {}}, top{"top", {}};
  bottom.component[1].active = true;
  corner.component[0].active = true;
  top.component[1].active = true;
  top.component[1].total = -0.01 * spec.height;
  stage.displacements = {bottom, corner, top};
  solver.run_stage(stage);
  expect_close("fem: top reaction", solver.reaction("top").y(),
               -elastic.young / (1 - elastic.poisson * elastic.poisson) * 0.01 * spec.width, 1e-9);

  // libcouple: P = J sigma F^-T; for a pure stretch F = diag(a, b), P11 = b sigma11.
  Eigen::Matrix2d sigma, F;
  sigma << -2.0, 0.0, 0.0, -1.0;
  F << 0.9, 0.0, 0.0, 1.05;
  expect_close("couple: P11", couple::first_piola(sigma, F)(0, 0), 1.05 * -2.0, 1e-14);

  std::printf(failures ? "consumer: FAILED\n" : "consumer: PASS\n");
  return failures ? 1 : 0;
}
