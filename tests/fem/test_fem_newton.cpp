// Newton-Raphson converges quadratically on a large-strain neo-Hookean problem; the modified
// and initial strategies converge too (linearly), to the same solution.
#include <catch2/catch.hpp>

#include <cmath>
#include <iostream>

#include "anderson_accelerator.hpp"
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

TEST_CASE("Anderson acceleration of a linear fixed-point iteration is GMRES: exact in n + 1 steps",
          "[fem][newton][anderson]") {
  // x <- x + M^-1 (b - A x) with a poor preconditioner M (the diagonal of A, a non-symmetric
  // 1D-Laplacian-like A: Jacobi contracts the error by only ~0.9 per step); with the full
  // history (depth >= n) Anderson type II reaches the solution in at most n + 1 corrections
  // (Walker & Ni 2011), to round-off.
  const int n = 6;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < n; ++i) {
    A(i, i) = 2.0 + 0.05 * i;
    if (i > 0) A(i, i - 1) = -1.0;
    if (i + 1 < n) A(i, i + 1) = -1.0;
    if (i + 2 < n) A(i, i + 2) = 0.05;
  }
  Eigen::VectorXd b(n);
  for (int i = 0; i < n; ++i) b(i) = 1.0 - 0.3 * i;
  const Eigen::VectorXd exact = A.partialPivLu().solve(b);
  const Eigen::VectorXd diagonal = A.diagonal();
  auto plain_correction = [&](const Eigen::VectorXd& x) -> Eigen::VectorXd {
    return (b - A * x).cwiseQuotient(diagonal);
  };
  auto iterate = [&](int depth, int steps) {
    AndersonAccelerator accelerator(depth);
    Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
    for (int k = 0; k < steps; ++k) x += accelerator.correct(x, plain_correction(x));
    return (x - exact).norm() / exact.norm();
  };
  const double plain = iterate(0, n + 1), accelerated = iterate(n, n + 1),
               shallow = iterate(2, n + 1);
  std::cout << "relative error after " << n + 1 << " corrections: plain " << plain
            << ", Anderson depth 2 " << shallow << ", depth " << n << " " << accelerated << "\n";
  CHECK(plain > 1e-3);
  CHECK(accelerated < 1e-10);
  CHECK(shallow < plain);
  // After a reset the next correction is the plain one.
  AndersonAccelerator accelerator(3);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
  x += accelerator.correct(x, plain_correction(x));
  x += accelerator.correct(x, plain_correction(x));
  accelerator.reset();
  CHECK((accelerator.correct(x, plain_correction(x)) - plain_correction(x)).norm() == 0.0);
}

TEST_CASE(
    "Anderson acceleration: modified and initial Newton reach the same solution in fewer "
    "iterations",
    "[fem][newton][anderson]") {
  Mesh mesh = make_rectangle_mesh({1.0, 1.0, 4, 4, ElementType::Q8, {}});
  Stage s = compression_with_shear();
  s.displacements[1].component[0].total = 0.05;
  s.displacements[1].component[1].total = -0.1;
  s.increments = 4;
  auto solve = [&](NewtonStrategy strategy, int depth, int& iterations) {
    NewtonOptions opt;
    opt.strategy = strategy;
    opt.residual_tolerance = 1e-11;
    opt.max_iterations = 200;
    opt.anderson_depth = depth;
    StaticSolver solver(mesh, Kinematics::large,
                        {{"domain", test::material(make_neo_hookean({100.0, 0.3}))}}, opt);
    iterations = 0;
    int accelerated = 0;
    solver.run_stage(s, [&](const IncrementReport& rep) {
      iterations += rep.iterations;
      for (const auto& it : rep.history) accelerated += it.accelerated ? 1 : 0;
    });
    CHECK(solver.increments() == 4);
    CHECK((depth > 0) == (accelerated > 0));
    return Eigen::VectorXd(solver.displacement());
  };
  int full_iterations = 0;
  const Eigen::VectorXd reference = solve(NewtonStrategy::full, 0, full_iterations);
  for (auto strategy : {NewtonStrategy::modified, NewtonStrategy::initial}) {
    int plain = 0, accelerated = 0;
    const Eigen::VectorXd u_plain = solve(strategy, 0, plain);
    const Eigen::VectorXd u_accelerated = solve(strategy, 4, accelerated);
    std::cout << "strategy " << to_string(strategy) << ": " << plain << " iterations plain, "
              << accelerated << " with Anderson depth 4 (full Newton: " << full_iterations << ")\n";
    CHECK((u_plain - reference).norm() < 1e-8 * reference.norm());
    CHECK((u_accelerated - reference).norm() < 1e-8 * reference.norm());
    CHECK(accelerated < plain);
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
