// Cook's membrane (E = 1, nu = 1/3, shear load 1 spread on the right edge) against two independent
// computations on the same meshes with the same element formulation (Q8 and Q4, 2x2 Gauss
// points, plane strain): CalculiX (CPE8R, CPE4; tests/fem/data/cook_calculix.txt, produced by
// bench/calculix/cook_ccx.py), to its 7 printed digits, and a numpy/scipy Q8 and Q4
// (tests/fem/data/cook_q8_reference.txt, tests/fem/cook_q8_reference.py) to round-off. The
// plane-stress version runs through the equivalent plane-strain constants E* = E (1 + 2 nu)/(1 +
// nu)^2, nu* = nu/(1 + nu), against CalculiX's CPS8R (a thin slab).
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <utility>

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

// The tip displacement by (element, n), from a committed reference file.
std::map<std::pair<std::string, int>, double> reference_file(const std::string& name,
                                                             std::size_t rows) {
  const std::string file = std::string(FEMDEM_FEM_TEST_DATA) + "/" + name;
  std::ifstream in(file);
  REQUIRE(in.good());
  std::map<std::pair<std::string, int>, double> out;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream row(line);
    std::string element;
    int n = 0;
    double v = 0.0;
    row >> element >> n >> v;
    REQUIRE(row);
    out[{element, n}] = v;
  }
  REQUIRE(out.size() == rows);
  return out;
}
std::map<std::pair<std::string, int>, double> calculix_reference() {
  return reference_file("cook_calculix.txt", 18);
}
std::map<std::pair<std::string, int>, double> numpy_reference() {
  return reference_file("cook_q8_reference.txt", 12);
}

// CalculiX prints 7 significant digits: its value is known to 5e-7 relative (tip values of 10 to
// 25). The formulations are the same, so the only other difference is the solvers' round-off
// (~1e-12): 1e-6 is twice CalculiX's rounding. (Measured: largest difference 4.2e-7, Q4 2x2.)
constexpr double kSameFormulation = 1e-6;
// The numpy/scipy elements solve the same discrete problem in another code: only the solvers'
// round-off differs (measured: at most 2.8e-12 relative, Q4 2x2; libfem's Newton stops at its
// residual tolerance). 2e-11 is seven times that; a change of 1e-6 in one Gauss weight moves the
// tip by about 2.5e-7 and fails.
constexpr double kRoundOff = 2e-11;

}  // namespace

TEST_CASE("Cook's membrane, plane strain: Q8 and Q4 = CalculiX CPE8R and CPE4 on the same meshes",
          "[fem][cook]") {
  const auto reference = calculix_reference();
  const auto numpy = numpy_reference();
  for (auto [type, element] : {std::pair{ElementType::Q8, std::string("CPE8R")},
                               std::pair{ElementType::Q4, std::string("CPE4")}}) {
    std::cout << "Cook plane strain " << to_string(type) << " vs CalculiX " << element << ":";
    double previous = 0.0;
    for (int n : {2, 4, 8, 16, 32, 64}) {
      const double v = tip_displacement(n, type), ccx = reference.at({element, n});
      const double error = std::abs(v - ccx) / ccx;
      std::cout << "  " << n << "x" << n << ": " << v << " (" << error << ", "
                << std::abs(v - numpy.at({to_string(type), n})) / v << ")";
      INFO(to_string(type) << " " << n << "x" << n << ": " << v << " vs CalculiX " << ccx);
      CHECK(error < kSameFormulation);
      const double independent = numpy.at({to_string(type), n});
      INFO("numpy/scipy " << to_string(type) << ": " << std::setprecision(15) << independent);
      CHECK(std::abs(v - independent) / independent < kRoundOff);
      CHECK(std::abs(independent - ccx) / ccx < kSameFormulation);  // the references agree
      CHECK(v > previous);  // monotone from below (stiff coarse meshes)
      previous = v;
    }
    std::cout << "\n";
  }
}

TEST_CASE(
    "Cook's membrane, plane stress through equivalent plane-strain constants = CalculiX CPS8R",
    "[fem][cook]") {
  const auto reference = calculix_reference();
  for (int n : {8, 32}) {
    const double v = tip_displacement(n, ElementType::Q8, true), ccx = reference.at({"CPS8R", n});
    const double error = std::abs(v - ccx) / ccx;
    std::cout << "Cook plane-stress equivalent (E* = 0.9375, nu* = 0.25) Q8 " << n << "x" << n
              << ": " << std::setprecision(10) << v << " vs CalculiX CPS8R " << ccx << " (" << error
              << ")\n";
    // CPS8R is a 3D slab, plane stress only in the limit of a thin slab: its value moves by
    // 7e-6 between a thickness of 1e-3 and 1e-4. 5e-5 is a few times the measured difference (below
    // 1.8e-5 on both meshes); a wrong plane-stress reduction would be off by percents.
    CHECK(error < 5e-5);
  }
}
