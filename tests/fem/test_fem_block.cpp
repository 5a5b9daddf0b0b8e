// Large-strain block tests: follower-pressure load stiffness, homogeneous compression under
// lateral follower pressure, barrelling with bonded ends, objectivity under a rotation.
#include <catch2/catch.hpp>

#include <cmath>
#include <iostream>
#include <numbers>

#include "fem_test_support.hpp"

using namespace femdem::fem;

TEST_CASE("follower pressure: load stiffness equals finite differences of the load",
          "[fem][loads]") {
  for (auto type : {LineType::L2, LineType::L3}) {
    std::vector<Vec2> x = {Vec2(0.1, 0.2), Vec2(1.1, 0.5)};
    if (type == LineType::L3) x.push_back(Vec2(0.7, 0.5));  // curved
    const double p = 2.5;
    Eigen::VectorXd f, fp, fm;
    Eigen::MatrixXd K;
    follower_pressure_force(type, x, p, f, &K);
    Eigen::MatrixXd Kfd(K.rows(), K.cols());
    const double h = 1e-6;
    for (std::size_t b = 0; b < x.size(); ++b)
      for (int k = 0; k < 2; ++k) {
        auto xp = x, xm = x;
        xp[b](k) += h;
        xm[b](k) -= h;
        follower_pressure_force(type, xp, p, fp, nullptr);
        follower_pressure_force(type, xm, p, fm, nullptr);
        Kfd.col(2 * b + k) = (fp - fm) / (2 * h);
      }
    const double err = (K - Kfd).norm() / K.norm();
    INFO("line with " << x.size() << " nodes: relative error " << err);
    CHECK(err < 1e-8);
    // Total force on a straight segment: -p * length * outward normal.
    if (type == LineType::L2) {
      const Vec2 t = x[1] - x[0];
      CHECK(f(0) + f(2) == Approx(-p * t(1)));
      CHECK(f(1) + f(3) == Approx(p * t(0)));
    }
  }
}

namespace {

constexpr double kE = 100, kNu = 0.3;
const double kMu = kE / (2 * (1 + kNu)), kLambda = kE * kNu / ((1 + kNu) * (1 - 2 * kNu));

Stage block_compression(bool bonded, double pressure) {
  Stage s;
  s.increments = 5;
  ImposedComponent hold{true, 0, 0}, none{};
  s.displacements.push_back({"bottom", {bonded ? hold : none, hold}});
  s.displacements.push_back({"corner", {hold, none}});
  s.displacements.push_back({"top", {bonded ? hold : none, ImposedComponent{true, -0.2, 0}}});
  s.pressures.push_back({"left", 0.0, pressure});
  s.pressures.push_back({"right", 0.0, pressure});
  return s;
}

}  // namespace

TEST_CASE(
    "neo-Hookean 1 x 2 block, 10 % compression, lateral follower pressure, sliding ends: "
    "homogeneous exact solution",
    "[fem][block]") {
  const double p = 5, l2 = 0.9;
  // Exact: F = diag(l1, l2) with sigma11 = (mu (l1^2 - 1) + lambda ln J) / J = -p.
  auto s11 = [&](double l1) {
    const double J = l1 * l2;
    return (kMu * (l1 * l1 - 1) + kLambda * std::log(J)) / J + p;
  };
  double lo = 0.5, hi = 2.0;
  for (int i = 0; i < 200; ++i) (s11(0.5 * (lo + hi)) > 0 ? hi : lo) = 0.5 * (lo + hi);
  const double l1 = 0.5 * (lo + hi);
  Mesh mesh = make_rectangle_mesh({1.0, 2.0, 3, 6, ElementType::Q8, {}});
  NewtonOptions opt;
  opt.residual_tolerance = 1e-12;
  StaticSolver solver(mesh, Kinematics::large,
                      {{"domain", test::material(make_neo_hookean({kE, kNu}))}}, opt);
  solver.run_stage(block_compression(false, p));
  double err = 0;
  for (const auto& F : solver.deformation_gradients())
    err = std::max(err, (F - Eigen::Vector2d(l1, l2).asDiagonal().toDenseMatrix()).norm());
  const double P22 = kMu * (l2 - 1 / l2) + kLambda * std::log(l1 * l2) / l2;
  std::cout << "homogeneous block: lambda1 = " << l1 << ", max |F - F_exact| = " << err
            << ", top reaction " << solver.reaction("top")(1) << " (exact " << P22 << ")\n";
  CHECK(err < 1e-9);
  CHECK(solver.reaction("top")(1) == Approx(P22).epsilon(1e-9));
  CHECK(solver.mean_displacement("right")(0) == Approx(l1 - 1).epsilon(1e-9));
}

TEST_CASE("neo-Hookean block with bonded ends barrels", "[fem][block]") {
  Mesh mesh = make_rectangle_mesh({1.0, 2.0, 4, 8, ElementType::Q8, {}});
  StaticSolver solver(mesh, Kinematics::large,
                      {{"domain", test::material(make_neo_hookean({kE, kNu}))}});
  solver.run_stage(block_compression(true, 1.0));
  // Mid-height node of the right side against the (bonded) top-right corner.
  int mid = -1;
  for (int n : mesh.group("right").nodes)
    if (std::abs(mesh.nodes[n](1) - 1.0) < 1e-12) mid = n;
  REQUIRE(mid >= 0);
  const double bulge = solver.displacement()(2 * mid);
  std::cout << "barrelling: mid-height lateral displacement " << bulge << "\n";
  CHECK(bulge > 0.01);
  const int tr = mesh.group("corner_tr").nodes[0];
  CHECK(solver.displacement()(2 * tr) == Approx(0.0).margin(1e-14));
  double spread = 0;
  for (const auto& F : solver.deformation_gradients()) spread = std::max(spread, std::abs(F(0, 1)));
  CHECK(spread > 1e-2);  // not homogeneous
}

TEST_CASE(
    "objectivity: homogeneous stretch with a superposed 30 degree rotation rotates the stress",
    "[fem][block]") {
  Mat2 U;
  U << 1.1, 0.05, 0.05, 0.92;
  const double theta = 30.0 * std::numbers::pi / 180;
  auto rotation = [](double a) {
    Mat2 R;
    R << std::cos(a), -std::sin(a), std::sin(a), std::cos(a);
    return R;
  };
  std::vector<std::pair<std::string, std::shared_ptr<PointwiseLaw>>> laws = {
      {"neo_hookean", make_neo_hookean({kE, kNu})},
      {"st_venant (linear elastic, Green-Lagrange)",
       with_strain_measure(make_linear_elastic({kE, kNu}), StrainMeasure::green_lagrange)}};
  for (const auto& [name, law] : laws) {
    Mesh mesh = make_rectangle_mesh({1.0, 1.0, 3, 3, ElementType::Q8, {}});
    NewtonOptions opt;
    opt.residual_tolerance = 1e-13;
    StaticSolver solver(mesh, Kinematics::large, {{"domain", test::material(law)}}, opt);
    Stage s;
    s.increments = 6;
    test::prescribe_field(
        mesh, s, {"bottom", "top", "left", "right"}, [&](const Vec2& X, double tau) -> Vec2 {
          const Mat2 F = rotation(theta * tau) * (Mat2::Identity() + tau * (U - Mat2::Identity()));
          return (F - Mat2::Identity()) * X;
        });
    solver.run_stage(s);
    std::vector<double> st(law->state_size()), out(law->state_size());
    law->initial_state(st);
    Mat2 P_U;
    law->evaluate(U, st, P_U, nullptr, out);
    const Mat2 R = rotation(theta);
    const Mat2 sigma_U = P_U * U.transpose() / U.determinant();
    double err = 0;
    for (std::size_t q = 0; q < solver.stresses().size(); ++q) {
      const Mat2& F = solver.deformation_gradients()[q];
      const Mat2& P = solver.stresses()[q];
      err = std::max(err, (P - R * P_U).norm() / P_U.norm());
      const Mat2 sigma = P * F.transpose() / F.determinant();
      err = std::max(err, (sigma - R * sigma_U * R.transpose()).norm() / sigma_U.norm());
    }
    std::cout << "objectivity " << name << ": max relative error " << err << "\n";
    CHECK(err < 1e-9);
  }
}
