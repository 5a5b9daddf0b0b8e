// Patch tests: a linear displacement field is reproduced to round-off on distorted meshes.
#include <catch2/catch.hpp>

#include "fem_test_support.hpp"

using namespace femdem::fem;

namespace {

struct PatchCase {
  ElementType type;
  Kinematics kinematics;
};

// Runs the patch test and returns the largest nodal error and stress error.
std::pair<double, double> run_patch(ElementType type, Kinematics kin) {
  Mesh mesh = make_rectangle_mesh({2.0, 1.0, 4, 3, type, {}});
  test::distort(mesh, 0.25, 0.33);
  Mat2 B;
  B << 0.02, -0.01, 0.015, -0.03;
  if (kin == Kinematics::large) B *= 10;  // 20-30 % strains
  const Vec2 c(0.001, -0.002);
  auto exact = [&](const Vec2& X) -> Vec2 { return B * X + c; };
  std::shared_ptr<PointwiseLaw> law;
  if (kin == Kinematics::small)
    law = with_strain_measure(make_linear_elastic({100.0, 0.3}), StrainMeasure::linear);
  else
    law = make_neo_hookean({100.0, 0.3});
  NewtonOptions opt;
  opt.residual_tolerance = 1e-14;
  opt.absolute_tolerance = 1e-13;
  StaticSolver solver(mesh, kin, {{"domain", test::material(law)}}, opt);
  Stage stage;
  stage.increments = kin == Kinematics::large ? 2 : 1;
  test::prescribe_field(mesh, stage, {"bottom", "top", "left", "right"},
                        [&](const Vec2& X, double tau) -> Vec2 { return tau * exact(X); });
  solver.run_stage(stage);
  double err_u = 0;
  for (std::size_t n = 0; n < mesh.nodes.size(); ++n) {
    const Vec2 uh(solver.displacement()(2 * n), solver.displacement()(2 * n + 1));
    err_u = std::max(err_u, (uh - exact(mesh.nodes[n])).norm());
  }
  Mat2 P_ref;
  std::vector<double> state(law->state_size()), out(law->state_size());
  law->initial_state(state);
  law->evaluate(Mat2::Identity() + B, state, P_ref, nullptr, out);
  double err_P = 0;
  for (const auto& P : solver.stresses())
    err_P = std::max(err_P, (P - P_ref).norm() / P_ref.norm());
  return {err_u, err_P};
}

}  // namespace

TEST_CASE("patch test, linear elastic small strain, distorted meshes", "[fem][patch]") {
  for (auto type : {ElementType::Q8, ElementType::Q4, ElementType::T6}) {
    const auto [eu, ep] = run_patch(type, Kinematics::small);
    INFO(to_string(type) << " max nodal error " << eu << ", max relative stress error " << ep);
    CHECK(eu < 1e-13);
    CHECK(ep < 1e-11);
  }
}

TEST_CASE("patch test, neo-Hookean large strain, homogeneous F", "[fem][patch]") {
  for (auto type : {ElementType::Q8, ElementType::Q4, ElementType::T6}) {
    const auto [eu, ep] = run_patch(type, Kinematics::large);
    INFO(to_string(type) << " max nodal error " << eu << ", max relative stress error " << ep);
    CHECK(eu < 1e-12);
    CHECK(ep < 1e-10);
  }
}
