// Newton-Raphson converges quadratically on a large-strain neo-Hookean problem; the modified
// and initial strategies converge too (linearly), to the same solution.
#include <catch2/catch.hpp>

#include <cmath>
#include <iostream>

#include "fem_test_support.hpp"

using namespace femdem::fem;

namespace {

Stage compression_with_shear() {
  Stage s;
  s.increments = 1;
  s.displacements.push_back(
      {"bottom", {ImposedComponent{true, 0, 0}, ImposedComponent{true, 0, 0}}});
  s.displacements.push_back(
      {"top", {ImposedComponent{true, 0.15, 0}, ImposedComponent{true, -0.25, 0}}});
  return s;
}

}  // namespace

TEST_CASE("full Newton converges quadratically (neo-Hookean, 25 % compression + shear)",
          "[fem][newton]") {
  Mesh mesh = make_rectangle_mesh({1.0, 1.0, 6, 6, ElementType::Q8, {}});
  NewtonOptions opt;
  opt.residual_tolerance = 1e-13;
  opt.line_search = false;
  StaticSolver solver(mesh, Kinematics::large,
                      {{"domain", test::material(make_neo_hookean({100.0, 0.3}))}}, opt);
  std::vector<double> r;  // relative residuals of the last increment
  Stage stage = compression_with_shear();
  stage.increments = 4;
  solver.run_stage(stage, [&](const IncrementReport& rep) {
    r.clear();
    for (const auto& it : rep.history) r.push_back(it.residual_norm / it.reference_force);
  });
  std::cout << "Newton (full) relative residuals:";
  for (double x : r) std::cout << " " << x;
  std::cout << "\n";
  REQUIRE(r.size() >= 4);
  // Quadratic: r_{k+1} <= C r_k^2 with C of order one, and the rate
  // q = log(r_{k+1}/r_k) / log(r_k/r_{k-1}) approaches 2.
  double best_rate = 0;
  for (std::size_t k = 1; k + 1 < r.size(); ++k) {
    const double q = std::log(r[k + 1] / r[k]) / std::log(r[k] / r[k - 1]);
    const double C = r[k + 1] / (r[k] * r[k]);
    std::cout << "  iteration " << k + 1 << ": rate " << q << ", r_{k+1}/r_k^2 = " << C << "\n";
    CHECK(q > 1.5);
    CHECK(C < 10);
    best_rate = std::max(best_rate, q);
  }
  CHECK(best_rate > 1.9);
  CHECK(r.back() < 1e-13);
}

TEST_CASE("modified and initial Newton reach the full-Newton solution", "[fem][newton]") {
  Mesh mesh = make_rectangle_mesh({1.0, 1.0, 4, 4, ElementType::Q8, {}});
  Eigen::VectorXd reference;
  for (auto strategy : {NewtonStrategy::full, NewtonStrategy::modified, NewtonStrategy::initial}) {
    NewtonOptions opt;
    opt.strategy = strategy;
    opt.residual_tolerance = 1e-11;
    opt.max_iterations = 200;
    StaticSolver solver(mesh, Kinematics::large,
                        {{"domain", test::material(make_neo_hookean({100.0, 0.3}))}}, opt);
    Stage s = compression_with_shear();  // milder: the initial tangent must still converge
    s.displacements[1].component[0].total = 0.05;
    s.displacements[1].component[1].total = -0.1;
    s.increments = 4;
    int iterations = 0;
    solver.run_stage(s, [&](const IncrementReport& rep) { iterations += rep.iterations; });
    std::cout << "strategy " << to_string(strategy) << ": " << iterations << " iterations in "
              << solver.increments() << " increments\n";
    if (strategy == NewtonStrategy::full) {
      reference = solver.displacement();
    } else {
      CHECK((solver.displacement() - reference).norm() < 1e-8 * reference.norm());
    }
  }
}

TEST_CASE("step cutting: an increment too large for Newton is cut and the stage completes",
          "[fem][newton]") {
  Mesh mesh = make_rectangle_mesh({1.0, 1.0, 3, 3, ElementType::Q8, {}});
  NewtonOptions opt;
  opt.max_iterations = 4;  // strict, so the single 60 % increment must be cut
  opt.line_search = false;
  StaticSolver solver(mesh, Kinematics::large,
                      {{"domain", test::material(make_neo_hookean({100.0, 0.3}))}}, opt);
  Stage s;
  s.displacements.push_back(
      {"bottom", {ImposedComponent{true, 0, 0}, ImposedComponent{true, 0, 0}}});
  s.displacements.push_back(
      {"top", {ImposedComponent{true, 0, 0}, ImposedComponent{true, -0.6, 0}}});
  int cuts = 0;
  solver.run_stage(s, [&](const IncrementReport& rep) { cuts += rep.cuts; });
  std::cout << "step cutting: " << solver.increments() << " increments, " << cuts << " cuts\n";
  CHECK(cuts > 0);
  CHECK(solver.time() == Approx(1.0));
  CHECK(solver.mean_displacement("top")(1) == Approx(-0.6));
}
