// Plane-strain Lame thick cylinder under internal pressure (quarter model, symmetry BCs),
// against the analytical solution, with convergence rates under refinement for Q8 and Q4.
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "fem_test_support.hpp"
#include "femdem/fem/results.hpp"

using namespace femdem::fem;

namespace {

constexpr double a = 1, b = 2, E = 1000, nu = 0.3, p = 1;

double u_r(double r) {
  return (1 + nu) * a * a * p / (E * (b * b - a * a)) * ((1 - 2 * nu) * r + b * b / r);
}
double hoop(double r) {
  return a * a * p / (b * b - a * a) * (1 + b * b / (r * r));
}

std::filesystem::path quarter_annulus(int n, bool quadratic) {
  const auto dir = std::filesystem::temp_directory_path() / "femdem_fem_lame";
  std::filesystem::create_directories(dir);
  const auto file = dir / ("annulus_" + std::to_string(n) + (quadratic ? "_q8" : "_q4") + ".geo");
  std::ofstream g(file);
  g << "Point(1) = {0, 0, 0};\nPoint(2) = {1, 0, 0};\nPoint(3) = {2, 0, 0};\n"
    << "Point(4) = {0, 2, 0};\nPoint(5) = {0, 1, 0};\n"
    << "Line(1) = {2, 3};\nCircle(2) = {3, 1, 4};\nLine(3) = {4, 5};\nCircle(4) = {5, 1, 2};\n"
    << "Curve Loop(1) = {1, 2, 3, 4};\nPlane Surface(1) = {1};\n"
    << "Transfinite Curve{1, 3} = " << n + 1 << ";\nTransfinite Curve{2, 4} = " << 2 * n + 1
    << ";\nTransfinite Surface{1};\nRecombine Surface{1};\n";
  if (quadratic) g << "Mesh.ElementOrder = 2;\nMesh.SecondOrderIncomplete = 1;\n";
  g << "Physical Curve(\"x_axis\") = {1};\nPhysical Curve(\"outer\") = {2};\n"
    << "Physical Curve(\"y_axis\") = {3};\nPhysical Curve(\"inner\") = {4};\n"
    << "Physical Surface(\"domain\") = {1};\n";
  return file;
}

// Max relative radial-displacement error over nodes, RMS relative hoop-stress error at Gauss
// points.
std::pair<double, double> solve(int n, ElementType type) {
  Mesh mesh = read_mesh(quarter_annulus(n, type == ElementType::Q8));
  REQUIRE(mesh.elements.front().type == type);
  auto law = with_strain_measure(make_linear_elastic({E, nu}), StrainMeasure::linear);
  StaticSolver solver(mesh, Kinematics::small, {{"domain", test::material(law)}});
  Stage s;
  s.displacements.push_back({"x_axis", {ImposedComponent{}, ImposedComponent{true, 0, 0}}});
  s.displacements.push_back({"y_axis", {ImposedComponent{true, 0, 0}, ImposedComponent{}}});
  s.pressures.push_back({"inner", p, p});
  solver.run_stage(s);
  double eu = 0;
  std::vector<char> used(mesh.nodes.size(), 0);
  for (const auto& el : mesh.elements)
    for (int k : el.nodes) used[k] = 1;
  for (std::size_t k = 0; k < mesh.nodes.size(); ++k) {
    if (!used[k]) continue;
    const Vec2 X = mesh.nodes[k];
    const double r = X.norm();
    const Vec2 u(solver.displacement()(2 * k), solver.displacement()(2 * k + 1));
    eu = std::max(eu, std::abs(u.dot(X / r) - u_r(r)) / u_r(a));
  }
  double es = 0;
  const auto& P = solver.stresses();
  for (std::size_t q = 0; q < P.size(); ++q) {
    const Vec2 X = solver.point_position(q);
    const double r = X.norm();
    const Vec2 t(-X(1) / r, X(0) / r);
    const Mat2 sig = cauchy_stress(solver.deformation_gradients()[q], P[q], Kinematics::small);
    const double e = (t.dot(sig * t) - hoop(r)) / hoop(a);
    es += e * e;
  }
  return {eu, std::sqrt(es / P.size())};
}

}  // namespace

TEST_CASE("Lame cylinder: Q8 and Q4 converge to the analytical solution", "[fem][lame]") {
  for (auto type : {ElementType::Q8, ElementType::Q4}) {
    std::vector<std::pair<double, double>> err;
    const std::vector<int> ns = {2, 4, 8, 16};
    for (int n : ns) err.push_back(solve(n, type));
    std::cout << "Lame " << to_string(type) << " (n radial x 2n hoop elements):\n";
    for (std::size_t i = 0; i < ns.size(); ++i) {
      std::cout << "  n = " << ns[i] << "  max |u_r| error / u_r(a) = " << err[i].first
                << "  rms hoop error / hoop(a) = " << err[i].second;
      if (i > 0)
        std::cout << "  rates " << std::log2(err[i - 1].first / err[i].first) << ", "
                  << std::log2(err[i - 1].second / err[i].second);
      std::cout << "\n";
    }
    const double ru = std::log2(err[2].first / err[3].first);
    const double rs = std::log2(err[2].second / err[3].second);
    if (type == ElementType::Q8) {
      CHECK(ru > 2.7);  // O(h^3) displacement
      CHECK(rs > 1.7);  // O(h^2) stress
      CHECK(err.back().first < 1e-4);
    } else {
      CHECK(ru > 1.8);  // O(h^2)
      CHECK(rs > 0.8);  // O(h)
      CHECK(err.back().first < 1e-2);
    }
  }
}
