// femdem example 4: a two-scale FEMxDEM run with libcouple (libdem + libfem underneath).
//
// One Q8 element (4 Gauss points, each an 80-grain DEM REV) in plane-strain biaxial compression:
// bottom on rollers, top moved down by 0.5 % in 4 increments, a follower pressure sigma2 on the
// sides. The REVs replace the constitutive law (couple::RevMaterial); the rest is libfem.
//   build/bin/ex4_two_scale [threads]
// Checks: the lateral Cauchy stress at every Gauss point balances the side pressure (to the
// Newton tolerance), and the axial stress exceeds it (q > 0) once the sample is compressed,
// more after the first increment than at the start (a cemented REV is stiff before its peak,
// which an 80-grain REV reaches near 1 % strain).
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "femdem/couple/rev_material.hpp"
#include "femdem/dem/preparation.hpp"
#include "femdem/fem/mesh.hpp"
#include "femdem/fem/solver.hpp"

int main(int argc, char** argv) {
  using namespace femdem;
  const double sigma2 = 100e3;  // Pa: the confining pressure, also the REV's stress unit

  // 1. The REV every Gauss point starts from (REV units; sigma2 = 1 in the REV).
  dem::RevConfig config;
  config.n_grains = 80;
  config.seed = 5;
  const dem::RevState rev = dem::prepare_rev(config);

  // 2. The REV law: drive each REV along the trial F at inertial number 1e-3, then a fixed
  //    relaxation (tolerances 0: a response continuous in F, which Newton needs); elastic
  //    contact-network tangent. The frame swap makes REV axis 1 the FEM's vertical y.
  couple::RevLawOptions law;
  law.sigma2 = sigma2;
  law.inertial_number = 1e-3;
  law.unbalanced_tolerance = law.kinetic_tolerance = 0.0;
  law.max_relax_steps = 200;
  law.relax_per_deform_step = 0.3;
  law.tangent = couple::TangentKind::elastic;
  law.threads = argc > 1 ? std::atoi(argv[1]) : 2;
  law.frame << 0.0, 1.0, 1.0, 0.0;
  auto material = std::make_shared<couple::RevMaterial>(std::vector<dem::RevState>{rev}, law);

  // 3. The mesh (one 5 cm x 10 cm Q8) and a large-strain Newton solver with DEM-sized
  //    tolerances (the REV response is noisy below ~1e-3 of the load).
  fem::RectangleSpec spec;
  spec.width = 0.05;
  spec.height = 0.1;
  const fem::Mesh mesh = fem::make_rectangle_mesh(spec);
  fem::NewtonOptions newton;
  newton.residual_tolerance = 2e-2;
  newton.max_iterations = 30;
  newton.line_search = false;
  fem::StaticSolver solver(mesh, fem::Kinematics::large, {{"domain", material}}, newton);

  // 4. The biaxial stage.
  fem::Stage stage;
  stage.increments = 4;
  fem::ImposedDisplacement bottom{"bottom", {}}, corner{"corner", {}}, top{"top", {}};
  bottom.component[1].active = true;
  corner.component[0].active = true;
  top.component[1].active = true;
  top.component[1].total = -0.005 * spec.height;
  stage.displacements = {bottom, corner, top};
  stage.pressures = {{"left", sigma2, sigma2}, {"right", sigma2, sigma2}};

  // 5. Run; after each increment read the Cauchy stress of every REV.
  int failures = 0;
  double first_q = 0.0, last_q = 0.0;
  solver.run_stage(stage, [&](const fem::IncrementReport& r) {
    double mean_axial = 0.0, worst_lateral = 0.0;
    for (std::size_t q = 0; q < material->size(); ++q) {
      const Eigen::Matrix2d& s = material->converged_cauchy(q);  // Pa, tension positive
      mean_axial += -s(1, 1) / material->size();
      worst_lateral = std::max(worst_lateral, std::abs(-s(0, 0) - sigma2) / sigma2);
    }
    const double q_over_s2 = (mean_axial - sigma2) / sigma2;
    // The law's Gauss-point outputs (also in fem-run's results.h5): intact cement bonds.
    std::vector<double> cemented(material->size());
    material->output("cemented_fraction", cemented);
    double mean_cemented = 0.0;
    for (double c : cemented) mean_cemented += c / cemented.size();
    std::printf(
        "increment %d  Newton %2d  eps11 %.4f  q/sigma2 %.4f  lateral error %.2e  "
        "cemented %.3f\n",
        r.increment, r.iterations, -solver.mean_displacement("top").y() / spec.height, q_over_s2,
        worst_lateral, mean_cemented);
    // 6. Physics checks: lateral equilibrium with the follower pressure (Newton tolerance 2 %
    //    of the force scale, plus the REV noise), and an axial stress above the lateral one.
    if (worst_lateral > 0.1) ++failures, std::printf("  FAIL: lateral stress off sigma2\n");
    if (!(q_over_s2 > 0.2)) ++failures, std::printf("  FAIL: q/sigma2 not above 0.2\n");
    if (r.increment == 1) first_q = q_over_s2;
    last_q = q_over_s2;
  });
  if (!(last_q > first_q))
    ++failures, std::printf("FAIL: q/sigma2 fell from %.3f to %.3f\n", first_q, last_q);
  std::printf(failures ? "ex4: %d check(s) FAILED\n" : "ex4: all checks passed\n", failures);
  return failures ? 1 : 0;
}
