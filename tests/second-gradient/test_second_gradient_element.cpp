// The second-gradient mixed element on small patches: consistency (v = grad u makes the added
// terms vanish), residual/tangent agreement, the zero-energy modes of a patch, and the limit
// D -> 0 (the classical Q8 solution).
#include <catch2/catch.hpp>

#include <Eigen/Eigenvalues>
#include <cmath>

#include "femdem/couple/second_gradient.hpp"
#include "femdem/fem/laws.hpp"
#include "femdem/fem/solver.hpp"

using namespace femdem;
using fem::Mat2;
using fem::Vec2;

namespace {

std::vector<fem::MaterialAssignment> elastic(double E = 1.0, double nu = 0.3) {
  auto law =
      fem::with_strain_measure(fem::make_linear_elastic({E, nu}), fem::StrainMeasure::linear);
  return {{"domain", std::make_shared<fem::PointwiseMaterial>(law)}};
}

// A 3 x 3 Q8 patch of the unit square with the interior corners moved (straight edges:
// every mid-side node back at the middle of its edge), so that no element is a parallelogram.
fem::Mesh distorted_patch() {
  fem::RectangleSpec spec;
  spec.nx = spec.ny = 3;
  auto mesh = fem::make_rectangle_mesh(spec);
  const Vec2 shift[4] = {{0.06, 0.04}, {-0.05, 0.07}, {0.04, -0.06}, {-0.07, -0.03}};
  int k = 0;
  for (auto& X : mesh.nodes) {
    const bool interior = X(0) > 1e-9 && X(0) < 1 - 1e-9 && X(1) > 1e-9 && X(1) < 1 - 1e-9;
    const bool corner_like = std::abs(X(0) * 3 - std::round(X(0) * 3)) < 1e-9 &&
                             std::abs(X(1) * 3 - std::round(X(1) * 3)) < 1e-9;
    if (interior && corner_like) X += shift[k++ % 4];
  }
  for (const auto& el : mesh.elements)
    for (int m = 0; m < 4; ++m)
      mesh.nodes[el.nodes[4 + m]] =
          0.5 * (mesh.nodes[el.nodes[m]] + mesh.nodes[el.nodes[(m + 1) % 4]]);
  fem::check_elements(mesh);
  return mesh;
}

std::vector<int> boundary_nodes(const fem::Mesh& mesh) {
  std::vector<int> b;
  for (const char* g : {"left", "right", "top", "bottom"})
    for (int n : mesh.group(g).nodes) b.push_back(n);
  std::sort(b.begin(), b.end());
  b.erase(std::unique(b.begin(), b.end()), b.end());
  return b;
}

// u = G X + c on the given nodes, as a stage.
fem::Stage linear_field_stage(const fem::Mesh& mesh, const std::vector<int>& nodes, const Mat2& G,
                              const Vec2& c) {
  fem::Stage s;
  s.name = "linear field";
  for (int n : nodes) {
    const Vec2 u = G * mesh.nodes[n] + c;
    for (int i = 0; i < 2; ++i)
      s.node_displacements.push_back({n, i, [v = u(i)](double tau) { return v * tau; }});
  }
  return s;
}

std::shared_ptr<const fem::ElementFormulation> second_gradient(double D) {
  return std::make_shared<couple::SecondGradientFormulation>(couple::SecondGradientParameters{D});
}

}  // namespace

TEST_CASE(
    "second gradient: patch test, a linear u gives v = grad u, lambda = 0 and the classical "
    "reactions",
    "[element]") {
  const auto mesh = distorted_patch();
  Mat2 G;
  G << 1e-3, 4e-4, -2e-4, -6e-4;  // not symmetric: v relaxes the whole gradient
  const Vec2 c(1e-4, -2e-4);
  const auto stage = linear_field_stage(mesh, boundary_nodes(mesh), G, c);
  fem::StaticSolver classical(mesh, fem::Kinematics::small, elastic());
  fem::StaticSolver regularized(mesh, fem::Kinematics::small, elastic(), {}, second_gradient(0.1));
  classical.run_stage(stage);
  regularized.run_stage(stage);
  const auto& x = regularized.solution();
  double u_err = 0, v_err = 0, lambda_max = 0;
  for (std::size_t n = 0; n < mesh.nodes.size(); ++n) {
    const Vec2 exact = G * mesh.nodes[n] + c;
    u_err = std::max(u_err, (Vec2(x(2 * n), x(2 * n + 1)) - exact).norm());
    if (regularized.node_field_dof(int(n), 0) < 0) continue;
    for (int k = 0; k < 4; ++k)
      v_err = std::max(v_err, std::abs(x(regularized.node_field_dof(int(n), k)) - G(k / 2, k % 2)));
  }
  for (std::size_t e = 0; e < mesh.elements.size(); ++e)
    for (int k = 0; k < 4; ++k)
      lambda_max = std::max(lambda_max, std::abs(x(regularized.element_field_dof(int(e), k))));
  CHECK(u_err < 1e-13);
  CHECK(v_err < 1e-12);
  CHECK(lambda_max < 1e-12);  // stresses are of order E |G| = 1e-3
  for (const char* g : {"left", "right", "top", "bottom"})
    CHECK((regularized.reaction(g) - classical.reaction(g)).norm() < 1e-12);
  // Every corner node carries v, no mid-side node does.
  int carriers = 0;
  for (std::size_t n = 0; n < mesh.nodes.size(); ++n)
    carriers += regularized.node_field_dof(int(n), 0) >= 0;
  CHECK(carriers == 16);
  CHECK(x.size() == 2 * long(mesh.nodes.size()) + 4 * 16 + 4 * 9);
}

TEST_CASE(
    "second gradient: residual of a prescribed v = grad u field, and residual = tangent x "
    "state",
    "[element]") {
  const auto mesh = distorted_patch();
  fem::StaticSolver classical(mesh, fem::Kinematics::small, elastic());
  fem::StaticSolver s(mesh, fem::Kinematics::small, elastic(), {}, second_gradient(0.1));
  const int n_u = 2 * int(mesh.nodes.size());
  const int n_extra = int(s.solution().size()) - n_u;
  // A linear displacement with its exact gradient in v and lambda = 0, imposed everywhere by a
  // stage on all nodes; then the added residual must vanish: f_u equals the classical one,
  // f_v and f_lambda are zero.
  Mat2 G;
  G << 2e-3, -1e-3, 5e-4, 1e-3;
  std::vector<int> all(mesh.nodes.size());
  for (std::size_t n = 0; n < all.size(); ++n) all[n] = int(n);
  const auto stage = linear_field_stage(mesh, all, G, Vec2::Zero());
  // The classical solver cannot run with every DOF prescribed: its boundary-driven solution is
  // the same linear field (patch test), to round-off.
  classical.run_stage(linear_field_stage(mesh, boundary_nodes(mesh), G, Vec2::Zero()));
  Eigen::VectorXd extra = Eigen::VectorXd::Zero(n_extra);
  Eigen::VectorXd fc, fs;
  s.run_stage(stage);  // every u prescribed: v and lambda are solved; now overwrite them
  for (std::size_t n = 0; n < mesh.nodes.size(); ++n)
    for (int k = 0; k < 4; ++k)
      if (s.node_field_dof(int(n), k) >= 0)
        extra(s.node_field_dof(int(n), k) - n_u) = G(k / 2, k % 2);
  s.set_field_values(extra);
  classical.internal_force_and_tangent(fc, nullptr);
  s.internal_force_and_tangent(fs, nullptr);
  CHECK((fs.head(n_u) - fc).norm() < 1e-12 * fc.norm());
  CHECK(fs.tail(n_extra).norm() < 1e-15);
  CHECK(fc.norm() > 1e-4);  // the comparison is not between zeros

  // With a linear law the internal force is linear in every unknown: f(x) = K x exactly, for a
  // random x (checks that the residual and the tangent are the same operator).
  Eigen::VectorXd x = Eigen::VectorXd::Random(s.solution().size()) * 1e-3;
  s.set_field_values(x.tail(n_extra));
  fem::Stage put;
  for (int n = 0; n < int(mesh.nodes.size()); ++n)
    for (int i = 0; i < 2; ++i)
      put.node_displacements.push_back(
          {n, i, [v = x(2 * n + i) - s.displacement()(2 * n + i)](double tau) { return v * tau; }});
  s.run_stage(put);  // moves u to x.head(n_u); v and lambda are re-solved, then reset to x
  s.set_field_values(x.tail(n_extra));
  REQUIRE((s.solution() - x).norm() < 1e-12);
  Eigen::MatrixXd K;
  s.internal_force_and_tangent(fs, &K);
  CHECK((fs - K * x).norm() < 1e-12 * fs.norm());
  CHECK((K - K.transpose()).norm() < 1e-12 * K.norm());
}

TEST_CASE("second gradient: the stiffness of a patch has only the three rigid-body zero modes",
          "[element]") {
  const auto mesh = distorted_patch();
  for (double D : {1e-3, 1e-1, 10.0}) {
    fem::StaticSolver s(mesh, fem::Kinematics::small, elastic(), {}, second_gradient(D));
    Eigen::VectorXd f;
    Eigen::MatrixXd K;
    s.internal_force_and_tangent(f, &K);
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(K);
    const auto& ev = eig.eigenvalues();
    const double scale = ev.cwiseAbs().maxCoeff();
    int zero = 0;
    double smallest_nonzero = scale;
    for (int i = 0; i < ev.size(); ++i) {
      if (std::abs(ev(i)) < 1e-10 * scale)
        ++zero;
      else
        smallest_nonzero = std::min(smallest_nonzero, std::abs(ev(i)));
    }
    INFO("D = " << D << ", smallest nonzero |eigenvalue| / largest = " << smallest_nonzero / scale);
    CHECK(zero == 3);
    CHECK(smallest_nonzero > 1e-8 * scale);  // a clear gap, not a tolerance accident
    // The three are the rigid motions: translations (v = 0) and the rotation u = w (-y, x) with
    // v = grad u = [[0, -w], [w, 0]], lambda = 0.
    const int n_u = 2 * int(mesh.nodes.size());
    for (int mode = 0; mode < 3; ++mode) {
      Eigen::VectorXd r = Eigen::VectorXd::Zero(K.rows());
      for (int n = 0; n < int(mesh.nodes.size()); ++n) {
        const Vec2& X = mesh.nodes[n];
        const Vec2 u = mode == 0 ? Vec2(1, 0) : mode == 1 ? Vec2(0, 1) : Vec2(-X(1), X(0));
        r(2 * n) = u(0);
        r(2 * n + 1) = u(1);
        if (mode == 2 && s.node_field_dof(n, 0) >= 0) {
          r(s.node_field_dof(n, 1)) = -1;
          r(s.node_field_dof(n, 2)) = 1;
        }
      }
      CHECK((K * r).norm() < 1e-12 * scale * r.norm());
      (void)n_u;
    }
  }
}

TEST_CASE("second gradient: as D decreases the solution tends to the classical one, linearly in D",
          "[element]") {
  // A non-homogeneous elastic problem: a 4 x 8 block clamped at the bottom, sheared and
  // compressed at the top (strain gradients everywhere near the corners).
  fem::RectangleSpec spec;
  spec.width = 1;
  spec.height = 2;
  spec.nx = 4;
  spec.ny = 8;
  const auto mesh = fem::make_rectangle_mesh(spec);
  fem::Stage st;
  st.name = "shear";
  st.displacements.push_back({"bottom", {fem::ImposedComponent{true, 0, 0}, {true, 0, 0}}});
  st.displacements.push_back({"top", {fem::ImposedComponent{true, 0.01, 0}, {true, -0.005, 0}}});
  fem::StaticSolver classical(mesh, fem::Kinematics::small, elastic());
  classical.run_stage(st);
  const Eigen::VectorXd uc = classical.displacement();
  std::vector<double> error;
  for (double D : {1e-2, 1e-3, 1e-4, 1e-5, 1e-6}) {
    fem::StaticSolver s(mesh, fem::Kinematics::small, elastic(), {}, second_gradient(D));
    s.run_stage(st);
    error.push_back((s.displacement() - uc).norm() / uc.norm());
    INFO("D = " << D << ": relative difference " << error.back());
  }
  for (std::size_t i = 0; i < error.size(); ++i) UNSCOPED_INFO("error[" << i << "] = " << error[i]);
  CHECK(error.front() > 1e-3);  // D = 1e-2 (E L^2 = 1) is a visible regularization
  for (std::size_t i = 1; i < error.size(); ++i) CHECK(error[i] < error[i - 1] / 5);  // ~ D
  CHECK(error.back() < 1e-5);
}

TEST_CASE("second gradient: refuses non-Q8 meshes and a non-positive D; node-field constraints",
          "[element]") {
  fem::RectangleSpec spec;
  spec.type = fem::ElementType::Q4;
  const auto q4 = fem::make_rectangle_mesh(spec);
  CHECK_THROWS_WITH(
      fem::StaticSolver(q4, fem::Kinematics::small, elastic(), {}, second_gradient(1)),
      Catch::Contains("second_gradient needs Q8 elements; element 1 is Q4"));
  CHECK_THROWS_WITH(second_gradient(0.0), Catch::Contains("D must be > 0"));
  CHECK_THROWS_WITH(couple::make_regularization({"gradient", 1.0}),
                    Catch::Contains("unknown regularization 'gradient'"));
  CHECK(couple::make_regularization({"none", 0.0}) == nullptr);

  // A node-field condition holds v on a group: v12 = 0.002 on the left edge of a free block.
  spec.type = fem::ElementType::Q8;
  spec.nx = spec.ny = 2;
  const auto mesh = fem::make_rectangle_mesh(spec);
  fem::StaticSolver s(mesh, fem::Kinematics::small, elastic(), {}, second_gradient(1e-2));
  fem::Stage st;
  st.displacements.push_back({"bottom", {fem::ImposedComponent{true, 0, 0}, {true, 0, 0}}});
  st.node_fields.push_back({"left", 1, 0.002});
  s.run_stage(st);
  for (int n : mesh.group("left").nodes)
    if (s.node_field_dof(n, 1) >= 0) CHECK(s.solution()(s.node_field_dof(n, 1)) == Approx(0.002));
  CHECK(s.displacement().norm() > 0);  // the imposed v bends the block through lambda
  fem::StaticSolver plain(mesh, fem::Kinematics::small, elastic());
  CHECK_THROWS_WITH(plain.run_stage(st), Catch::Contains("no element formulation"));
  st.node_fields[0].component = 4;
  CHECK_THROWS_WITH(s.run_stage(st), Catch::Contains("component 4 out of range"));
}

TEST_CASE("NewtonOptions::on_iteration is called after every Newton iteration", "[element]") {
  fem::RectangleSpec spec;
  spec.nx = 2;
  spec.ny = 2;
  const auto mesh = fem::make_rectangle_mesh(spec);
  fem::NewtonOptions opt;
  std::vector<fem::IterationReport> seen;
  opt.on_iteration = [&](const fem::IterationReport& r) { seen.push_back(r); };
  // Neo-Hookean in large strain: a few iterations per increment.
  auto law = fem::make_neo_hookean({1.0, 0.3});
  fem::StaticSolver s(mesh, fem::Kinematics::large,
                      {{"domain", std::make_shared<fem::PointwiseMaterial>(law)}}, opt,
                      second_gradient(1e-3));
  fem::Stage st;
  st.increments = 3;
  st.displacements.push_back({"bottom", {fem::ImposedComponent{true, 0, 0}, {true, 0, 0}}});
  st.displacements.push_back({"top", {fem::ImposedComponent{}, {true, 0.2, 0}}});
  std::size_t reported = 0;
  s.run_stage(st, [&](const fem::IncrementReport& r) { reported += r.history.size(); });
  CHECK(seen.size() == reported);  // one call per iteration report, the converged check included
  CHECK(seen.size() > 3);
  CHECK(seen.back().residual_norm <= 1e-8 * seen.back().reference_force);
}

TEST_CASE("second gradient, large strain: a superposed rigid rotation rotates the solution",
          "[element]") {
  // Frame indifference of the total Lagrangian form: with x' = R x the fields must become
  // u' = R (X + u) - X, v' = R (I + v) - I (v relaxes F - I), lambda' = R lambda, and every nodal
  // force R f. The double stress D grad_X v rotates with its first index, so the energy
  // D/2 |grad_X v|^2 is unchanged. The boundary is bent (a quadratic field: grad grad u != 0)
  // so that the second-gradient terms work; the interior is free.
  const fem::Mesh mesh = distorted_patch();
  const std::vector<int> boundary = boundary_nodes(mesh);
  auto bent = [](const Vec2& X) {
    return Vec2(0.08 * X(0) * X(1) + 0.05 * X(1) * X(1), -0.06 * X(0) * X(0) + 0.04 * X(0) * X(1));
  };
  const double angle = 0.7;
  Mat2 R;
  R << std::cos(angle), -std::sin(angle), std::sin(angle), std::cos(angle);
  auto solve = [&](bool rotated) {
    fem::NewtonOptions opt;
    opt.residual_tolerance = 1e-13;
    opt.absolute_tolerance = 1e-14;
    auto law = fem::make_neo_hookean({1.0, 0.3});
    auto s = std::make_unique<fem::StaticSolver>(
        mesh, fem::Kinematics::large,
        std::vector<fem::MaterialAssignment>{
            {"domain", std::make_shared<fem::PointwiseMaterial>(law)}},
        opt, second_gradient(0.05));
    fem::Stage st;
    st.name = rotated ? "rotated" : "bent";
    st.increments = 4;
    for (int n : boundary) {
      const Vec2 X = mesh.nodes[n];
      const Vec2 u = rotated ? Vec2(R * (X + bent(X)) - X) : bent(X);
      for (int i = 0; i < 2; ++i)
        st.node_displacements.push_back({n, i, [v = u(i)](double tau) { return v * tau; }});
    }
    s->run_stage(st);
    return s;
  };
  const auto plain = solve(false);
  const auto turned = solve(true);
  Eigen::VectorXd f_plain, f_turned;
  plain->internal_force_and_tangent(f_plain, nullptr);
  turned->internal_force_and_tangent(f_turned, nullptr);
  const Eigen::VectorXd& a = plain->solution();
  const Eigen::VectorXd& b = turned->solution();
  double worst_u = 0, worst_v = 0, worst_lambda = 0, worst_f = 0, largest_f = 0;
  for (std::size_t n = 0; n < mesh.nodes.size(); ++n) {
    const Vec2 X = mesh.nodes[n];
    const Vec2 u(a(2 * n), a(2 * n + 1)), u_turned(b(2 * n), b(2 * n + 1));
    worst_u = std::max(worst_u, (u_turned - (R * (X + u) - X)).norm());
    const Vec2 f(f_plain(2 * n), f_plain(2 * n + 1)), g(f_turned(2 * n), f_turned(2 * n + 1));
    worst_f = std::max(worst_f, (g - R * f).norm());
    largest_f = std::max(largest_f, f.norm());
    if (plain->node_field_dof(int(n), 0) < 0) continue;
    Mat2 v, v_turned;
    for (int c = 0; c < 4; ++c) {
      v(c / 2, c % 2) = a(plain->node_field_dof(int(n), c));
      v_turned(c / 2, c % 2) = b(turned->node_field_dof(int(n), c));
    }
    worst_v = std::max(
        worst_v,
        (v_turned - (R * (Mat2::Identity() + v) - Mat2::Identity())).cwiseAbs().maxCoeff());
  }
  for (std::size_t e = 0; e < mesh.elements.size(); ++e) {
    Mat2 l, l_turned;
    for (int c = 0; c < 4; ++c) {
      l(c / 2, c % 2) = a(plain->element_field_dof(int(e), c));
      l_turned(c / 2, c % 2) = b(turned->element_field_dof(int(e), c));
    }
    worst_lambda = std::max(worst_lambda, (l_turned - R * l).cwiseAbs().maxCoeff());
  }
  INFO("u " << worst_u << ", v " << worst_v << ", lambda " << worst_lambda << ", f " << worst_f
            << " of " << largest_f);
  CHECK(largest_f > 1e-3);  // the bending loads the patch
  // Measured: 4e-16, 2e-15, 3e-15, 2e-15 (Newton to 1e-13).
  CHECK(worst_u < 1e-12);
  CHECK(worst_v < 1e-11);
  CHECK(worst_lambda < 1e-11);
  CHECK(worst_f < 1e-11 * std::max(1.0, largest_f));
}
