// The softening law localizes: a small biaxial test (4 x 8 Q8, one weak element) forms a band
// where the plastic strain concentrates, and the load-displacement curve softens.
#include <catch2/catch.hpp>

#include <algorithm>
#include <iostream>

#include "fem_test_support.hpp"

using namespace femdem::fem;

TEST_CASE("biaxial test with the softening law forms a shear band", "[fem][softening]") {
  Mesh mesh = make_rectangle_mesh({0.05, 0.1, 4, 8, ElementType::Q8, {{0, 3}}});
  DruckerPragerParameters p;
  p.young = 500;
  p.poisson = 0.3;
  p.cohesion = 0.5;
  p.friction_deg = 30;
  p.dilatancy_deg = 5;
  p.softening_modulus = -1;
  p.residual_cohesion = 0.2;
  auto soil = with_strain_measure(make_drucker_prager(p), StrainMeasure::linear);
  p.cohesion = 0.45;
  auto weak = with_strain_measure(make_drucker_prager(p), StrainMeasure::linear);
  StaticSolver solver(mesh, Kinematics::small,
                      {{"domain", test::material(soil)}, {"weak", test::material(weak)}});
  ImposedComponent hold{true, 0, 0}, none{};
  Stage confine;
  confine.increments = 2;
  confine.displacements = {{"bottom", {none, hold}}, {"corner", {hold, none}}};
  confine.pressures = {{"left", 0, 1}, {"right", 0, 1}, {"top", 0, 1}};
  solver.run_stage(confine);
  Stage compress;
  compress.increments = 40;
  compress.displacements = {{"bottom", {none, hold}},
                            {"corner", {hold, none}},
                            {"top", {none, ImposedComponent{true, -0.004, 0}}}};
  compress.pressures = {{"left", 1, 1}, {"right", 1, 1}};
  std::vector<double> force;
  solver.run_stage(compress,
                   [&](const IncrementReport&) { force.push_back(-solver.reaction("top")(1)); });
  const double peak = *std::max_element(force.begin(), force.end());
  std::cout << "softening test: peak top force " << peak << ", final " << force.back() << "\n";
  CHECK(force.back() < 0.9 * peak);
  auto k = solver.output("equivalent_plastic_strain");
  const double k_max = *std::max_element(k.begin(), k.end());
  const auto in_band = std::count_if(k.begin(), k.end(), [&](double v) { return v > 0.5 * k_max; });
  const double fraction = double(in_band) / double(k.size());
  std::cout << "softening test: max plastic strain " << k_max << ", fraction of Gauss points above "
            << "half of it " << fraction << "\n";
  CHECK(k_max > 0.01);
  CHECK(fraction < 0.3);
}
