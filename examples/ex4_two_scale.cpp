// femdem example 4: a two-scale FEMxDEM run with libcouple (libdem + libfem underneath).
//
// One Q8 element (4 Gauss points, each an 80-grain DEM REV) in plane-strain biaxial compression:
// bottom on rollers, top moved down by 0.5 % in 4 increments, a follower pressure sigma2 on the
// sides. The REVs replace the constitutive law (couple::RevMaterial); the rest is libfem.
//   build/bin/ex4_two_scale [threads]
// Checks, after every increment: (1) each Gauss point's stress is that of a stand-alone REV
// driven by libdem alone (dem::Rev::deform_to, relax) through the same F history with the
// law's drive (duration |dF| / I, relaxation cap 0.3 x the drive's steps): the coupling adds
// nothing to the REV's response; (2) the lateral stress, averaged over the element, balances
// the side pressure to the Newton tolerance; (3) q rises from the first increment to the last
// (a cemented REV is stiff before its peak, which an 80-grain REV reaches near 1 % strain).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>

#include <algorithm>
#include <vector>

#include "femdem/couple/rev_material.hpp"
#include "femdem/dem/preparation.hpp"
#include "femdem/fem/mesh.hpp"
#include "femdem/fem/solver.hpp"

namespace {

int run(int argc, char** argv) {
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
  //    tolerances (the REV response is noisy below ~1e-3 of the load; 2e-3 is reached with
  //    the objective tangents in 9-22 iterations).
  fem::RectangleSpec spec;
  spec.width = 0.05;
  spec.height = 0.1;
  const fem::Mesh mesh = fem::make_rectangle_mesh(spec);
  fem::NewtonOptions newton;
  newton.residual_tolerance = 2e-3;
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

  // The reference: one stand-alone REV per Gauss point, driven by libdem alone to the F the
  // point converged to (REV frame), with the law's drive and relaxation.
  std::vector<dem::Rev> replay;
  auto replay_stress = [&](std::size_t q) -> Eigen::Matrix2d {
    if (replay.size() <= q) replay.emplace_back(rev);
    dem::Rev& standalone = replay[q];
    const Eigen::Matrix2d F_target = dem::deformation_gradient(material->converged_state(q));
    const Eigen::Matrix2d change = F_target - dem::deformation_gradient(standalone.state());
    const double duration =
        Eigen::JacobiSVD<Eigen::Matrix2d>(change).singularValues()(0) / law.inertial_number;
    const double drive_steps =
        std::max(1.0, std::ceil(duration / standalone.state().time_step - 1e-9));
    const auto cap = std::min<std::uint64_t>(
        law.max_relax_steps, static_cast<std::uint64_t>(law.relax_per_deform_step * drive_steps));
    standalone.deform_to(F_target, duration);
    standalone.relax(law.unbalanced_tolerance, law.kinetic_tolerance, cap);
    // REV frame -> FEM frame (the axis swap), REV units -> Pa.
    return sigma2 * law.frame.transpose() * standalone.contact_stress() * law.frame;
  };

  // 5. Run; after each increment read the Cauchy stress of every REV.
  int failures = 0;
  double first_q = 0.0, last_q = 0.0;
  solver.run_stage(stage, [&](const fem::IncrementReport& r) {
    double mean_axial = 0.0, mean_lateral = 0.0, worst_replay = 0.0;
    for (std::size_t q = 0; q < material->size(); ++q) {
      const Eigen::Matrix2d& s = material->converged_cauchy(q);  // Pa, tension positive
      mean_axial += -s(1, 1) / material->size();
      mean_lateral += -s(0, 0) / material->size();
      worst_replay = std::max(worst_replay, (s - replay_stress(q)).cwiseAbs().maxCoeff() / sigma2);
    }
    const double lateral_error = std::abs(mean_lateral - sigma2) / sigma2;
    const double q_over_s2 = (mean_axial - sigma2) / sigma2;
    // The law's Gauss-point outputs (also in fem-run's results.h5): intact cement bonds.
    std::vector<double> cemented(material->size());
    material->output("cemented_fraction", cemented);
    double mean_cemented = 0.0;
    for (double c : cemented) mean_cemented += c / cemented.size();
    std::printf(
        "increment %d  Newton %2d  eps11 %.4f  q/sigma2 %.4f  lateral error %.2e  "
        "cemented %.3f  vs stand-alone REV %.1e\n",
        r.increment, r.iterations, -solver.mean_displacement("top").y() / spec.height, q_over_s2,
        lateral_error, mean_cemented, worst_replay);
    // 6. Checks. The stand-alone REVs run the same libdem steps to the same F, read back
    //    from the state (rounded at 1e-16): measured differences 2e-13 growing to 3e-10 of
    //    sigma2 over the 4 increments (the REV amplifies the rounding); 1e-8 is 30 times that
    //    and far below any change of the law's drive, frame or units (1e-3 and more). The mean
    //    lateral stress balances the pressure to the order of Newton's tolerance (2e-3 of the
    //    force scale): measured up to 6.5e-4, checked at 5e-3 (a wrong pressure, frame or
    //    unit is off by 0.1 and more).
    if (!(worst_replay < 1e-8))
      ++failures, std::printf("  FAIL: Gauss-point stress differs from the stand-alone REV\n");
    if (!(lateral_error < 5e-3)) ++failures, std::printf("  FAIL: lateral stress off sigma2\n");
    if (r.increment == 1) first_q = q_over_s2;
    last_q = q_over_s2;
  });
  if (!(last_q > first_q))
    ++failures, std::printf("FAIL: q/sigma2 fell from %.3f to %.3f\n", first_q, last_q);
  std::printf(failures ? "ex4: %d check(s) FAILED\n" : "ex4: all checks passed\n", failures);
  return failures ? 1 : 0;
}

}  // namespace

int main(int argc, char** argv) {
  // A failure of the REV preparation or of the solver is a message and exit status 1.
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ex4: %s\n", e.what());
    return 1;
  }
}
