// femdem example 2: a FEM run with libfem alone.
//
// A plane-strain block (1 x 2, 4 x 8 Q8) of linear elastic material, on rollers at the bottom,
// compressed from the top by 1 % while a pressure p acts on its sides. The solution is
// homogeneous, so the FEM must reproduce it exactly:
//   sigma_xx = -p,  sigma_yy = (E eps_yy + nu (1 + nu) sigma_xx) / (1 - nu^2)   (plane strain)
// Writes OUT/results.h5, OUT/results.xdmf (open it in ParaView) and OUT/history.csv.
//   build/bin/ex2_fem_run [OUT]
#include <cmath>
#include <cstdio>

#include "femdem/fem/laws.hpp"
#include "femdem/fem/mesh.hpp"
#include "femdem/fem/results.hpp"
#include "femdem/fem/solver.hpp"

int main(int argc, char** argv) {
  using namespace femdem::fem;
  const char* out = argc > 1 ? argv[1] : "ex2-out";

  // 1. The mesh: a structured rectangle built in memory (a gmsh .msh or .geo works the same way
  //    through load_mesh, see examples/fem/*.yaml). Groups: domain, bottom, top, left, right,
  //    corner (lower left).
  RectangleSpec spec;
  spec.width = 1.0;
  spec.height = 2.0;
  spec.nx = 4;
  spec.ny = 8;
  spec.type = ElementType::Q8;
  const Mesh mesh = make_rectangle_mesh(spec);

  // 2. The material: isotropic linear elasticity in the geometrically linear strain measure.
  const LinearElasticParameters elastic{1000.0, 0.3};
  auto law = with_strain_measure(make_linear_elastic(elastic), StrainMeasure::linear);
  std::vector<MaterialAssignment> materials{{"domain", std::make_shared<PointwiseMaterial>(law)}};

  // 3. The solver: full Newton (a linear problem converges in one iteration).
  NewtonOptions newton;
  newton.strategy = NewtonStrategy::full;
  StaticSolver solver(mesh, Kinematics::small, materials, newton);

  // 4. The loading stage: bottom on rollers, the lower-left corner held horizontally, the top
  //    moved down by 1 % of the height, pressure p on both sides, in 4 increments.
  const double p = 5.0, eps_yy = -0.01;
  Stage stage;
  stage.increments = 4;
  ImposedDisplacement bottom{"bottom", {}}, corner{"corner", {}}, top{"top", {}};
  bottom.component[1].active = true;
  corner.component[0].active = true;
  top.component[1].active = true;
  top.component[1].total = eps_yy * spec.height;
  stage.displacements = {bottom, corner, top};
  stage.pressures = {{"left", 0.0, p}, {"right", 0.0, p}};

  // 5. Run it, writing the results of every increment (ParaView: results.xdmf).
  ResultsWriter writer(out, solver, {"top"});
  solver.run_stage(stage, [&](const IncrementReport& r) {
    writer.write_increment(solver, r, true);
    std::printf("increment %d  t = %.2f  Newton iterations %d  top reaction %.6g\n", r.increment,
                r.time, r.iterations, solver.reaction("top").y());
  });
  writer.finish();

  // 6. Check against the homogeneous solution: every Gauss point and the top reaction.
  const double nu = elastic.poisson;
  const double sxx = -p, syy = (elastic.young * eps_yy + nu * (1 + nu) * sxx) / (1 - nu * nu);
  double worst = 0.0;
  for (std::size_t q = 0; q < solver.stresses().size(); ++q) {
    const Mat2 s =
        cauchy_stress(solver.deformation_gradients()[q], solver.stresses()[q], Kinematics::small);
    worst = std::max({worst, std::abs(s(0, 0) - sxx), std::abs(s(1, 1) - syy), std::abs(s(0, 1))});
  }
  const double reaction = solver.reaction("top").y(), expected = syy * spec.width;
  std::printf("sigma_yy exact %.6g; largest stress error at a Gauss point %.3g\n", syy, worst);
  std::printf("top reaction %.9g, exact %.9g\n", reaction, expected);
  const bool ok =
      worst < 1e-8 * std::abs(syy) && std::abs(reaction - expected) < 1e-8 * std::abs(expected);
  std::printf(ok ? "ex2: all checks passed (wrote %s)\n" : "ex2: checks FAILED\n", out);
  return ok ? 0 : 1;
}
