// Cook's membrane (E = 1, nu = 1/3, shear load 1 spread on the right edge), plane strain, with
// the finest-mesh (Q8 64x64) value as reference. The plane-stress version is also run through
// the equivalent plane-strain constants E* = E (1 + 2 nu)/(1 + nu)^2, nu* = nu/(1 + nu).
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "fem_test_support.hpp"

using namespace femdem::fem;

namespace {

std::filesystem::path cook_geo(int n, bool quadratic) {
  const auto dir = std::filesystem::temp_directory_path() / "femdem_fem_cook";
  std::filesystem::create_directories(dir);
  const auto file = dir / ("cook_" + std::to_string(n) + (quadratic ? "_q8" : "_q4") + ".geo");
  std::ofstream g(file);
  g << "Point(1) = {0, 0, 0};\nPoint(2) = {48, 44, 0};\nPoint(3) = {48, 60, 0};\n"
    << "Point(4) = {0, 44, 0};\nLine(1) = {1, 2};\nLine(2) = {2, 3};\nLine(3) = {3, 4};\n"
    << "Line(4) = {4, 1};\nCurve Loop(1) = {1, 2, 3, 4};\nPlane Surface(1) = {1};\n"
    << "Transfinite Curve{1, 2, 3, 4} = " << n + 1
    << ";\nTransfinite Surface{1};\nRecombine Surface{1};\n";
  if (quadratic) g << "Mesh.ElementOrder = 2;\nMesh.SecondOrderIncomplete = 1;\n";
  g << "Physical Curve(\"clamped\") = {4};\nPhysical Curve(\"loaded\") = {2};\n"
    << "Physical Point(\"tip\") = {3};\nPhysical Surface(\"membrane\") = {1};\n";
  return file;
}

double tip_displacement(int n, ElementType type, bool plane_stress = false) {
  Mesh mesh = read_mesh(cook_geo(n, type == ElementType::Q8));
  const double E = 1, nu = 1.0 / 3;
  const LinearElasticParameters c =
      plane_stress
          ? LinearElasticParameters{E * (1 + 2 * nu) / ((1 + nu) * (1 + nu)), nu / (1 + nu)}
          : LinearElasticParameters{E, nu};
  auto law = with_strain_measure(make_linear_elastic(c), StrainMeasure::linear);
  StaticSolver solver(mesh, Kinematics::small, {{"membrane", test::material(law)}});
  Stage s;
  s.displacements.push_back(
      {"clamped", {ImposedComponent{true, 0, 0}, ImposedComponent{true, 0, 0}}});
  s.tractions.push_back({"loaded", Vec2(0, 1.0 / 16), Vec2(0, 1.0 / 16)});
  solver.run_stage(s);
  CHECK(solver.reaction("clamped")(1) == Approx(-1.0).epsilon(1e-9));
  return solver.mean_displacement("tip")(1);
}

}  // namespace

TEST_CASE("Cook's membrane, plane strain: tip displacement converges", "[fem][cook]") {
  // Reference: Q8 64x64 (the value converges from below; see docs/fem.md).
  const double reference = tip_displacement(64, ElementType::Q8);
  std::cout << "Cook plane strain (E = 1, nu = 1/3) reference Q8 64x64: " << reference << "\n";
  for (auto type : {ElementType::Q8, ElementType::Q4}) {
    std::cout << "Cook " << to_string(type) << ":";
    std::vector<double> v;
    for (int n : {2, 4, 8, 16, 32}) {
      v.push_back(tip_displacement(n, type));
      std::cout << "  " << n << "x" << n << ": " << v.back();
    }
    std::cout << "\n";
    for (std::size_t i = 1; i < v.size(); ++i) {
      CHECK(v[i] > v[i - 1]);  // monotone from below (stiff coarse meshes)
      CHECK(v[i] <= reference * (1 + 1e-6));
    }
    CHECK(std::abs(v.back() - reference) / reference < (type == ElementType::Q8 ? 2e-3 : 2e-2));
  }
}

TEST_CASE("Cook's membrane, plane stress through equivalent plane-strain constants",
          "[fem][cook]") {
  const double v = tip_displacement(32, ElementType::Q8, true);
  std::cout << "Cook plane-stress equivalent (E* = 0.9375, nu* = 0.25) Q8 32x32: " << v << "\n";
  CHECK(v > 20);
}
