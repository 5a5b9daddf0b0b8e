// The local second-gradient mixed element (Chambon, Caillerie & Matsushima 2001).
#include "femdem/couple/second_gradient.hpp"

#include <array>

#include "femdem/fem/element.hpp"

namespace femdem::couple {

namespace {

// Element DOF layout (fem::FormulationElement): 16 displacements (8 nodes x (x, y)), then
// 4 components of v on each of the 4 corners, then the 4 components of lambda.
constexpr int kU = 0, kV = 16, kL = 32, kDofs = 36;

// Bilinear corner functions (the Q4 of the corners, gmsh order) at xi.
void corner_functions(const fem::Vec2& xi, std::array<double, 4>& M, std::array<fem::Vec2, 4>& dM) {
  static constexpr double sx[4] = {-1, 1, 1, -1}, sy[4] = {-1, -1, 1, 1};
  for (int a = 0; a < 4; ++a) {
    M[a] = 0.25 * (1 + sx[a] * xi(0)) * (1 + sy[a] * xi(1));
    dM[a] = fem::Vec2(0.25 * sx[a] * (1 + sy[a] * xi(1)), 0.25 * sy[a] * (1 + sx[a] * xi(0)));
  }
}

}  // namespace

SecondGradientFormulation::SecondGradientFormulation(const SecondGradientParameters& p) : p_(p) {
  if (!(p_.D > 0)) throw fem::Error("second_gradient: D must be > 0");
}

void SecondGradientFormulation::check(const fem::Mesh& mesh) const {
  for (const auto& el : mesh.elements)
    if (el.type != fem::ElementType::Q8)
      throw fem::Error(mesh.source + ": second_gradient needs Q8 elements; element " +
                       std::to_string(el.id) + " is " + fem::to_string(el.type));
}

std::vector<std::string> SecondGradientFormulation::node_field_names() const {
  return {"v11", "v12", "v21", "v22"};
}

std::vector<std::string> SecondGradientFormulation::element_field_names() const {
  return {"lambda11", "lambda12", "lambda21", "lambda22"};
}

std::vector<int> SecondGradientFormulation::field_nodes(const fem::Element&) const {
  return {0, 1, 2, 3};
}

void SecondGradientFormulation::add_element(const fem::FormulationElement& e, Eigen::VectorXd& f,
                                            Eigen::MatrixXd* K) const {
  const auto& X = *e.reference_nodes;
  const Eigen::VectorXd& x = *e.dofs;
  if (x.size() != kDofs || f.size() != kDofs)
    throw fem::Error("second_gradient: element DOF vector of size " + std::to_string(x.size()) +
                     " (expected 36)");
  Eigen::VectorXd N;
  Eigen::MatrixXd dN;
  std::array<double, 4> M;
  std::array<fem::Vec2, 4> dMxi;
  for (const auto& qp : fem::quadrature(fem::ElementType::Q8)) {
    // The geometry is that of the Q8 (isoparametric in u); v uses the corner functions
    // through the same Jacobian.
    fem::shape_functions(fem::ElementType::Q8, qp.xi, N, dN);
    fem::Mat2 J = fem::Mat2::Zero();  // dX_i / dxi_A
    for (int a = 0; a < 8; ++a) J += X[a] * dN.row(a);
    const double w = qp.weight * J.determinant();
    const fem::Mat2 Jinv = J.inverse();
    const Eigen::MatrixXd dNdX = dN * Jinv;  // 8 x 2
    corner_functions(qp.xi, M, dMxi);
    std::array<fem::Vec2, 4> dMdX;
    for (int a = 0; a < 4; ++a) dMdX[a] = Jinv.transpose() * dMxi[a];

    // Fields at the point: grad u (c = 2 i + j), v_c, dv_c/dX_k, lambda_c.
    std::array<double, 4> grad_u{}, v{}, lambda{};
    std::array<fem::Vec2, 4> grad_v;
    for (int c = 0; c < 4; ++c) {
      const int i = c / 2, j = c % 2;
      for (int a = 0; a < 8; ++a) grad_u[c] += x(kU + 2 * a + i) * dNdX(a, j);
      grad_v[c] = fem::Vec2::Zero();
      for (int a = 0; a < 4; ++a) {
        v[c] += M[a] * x(kV + 4 * a + c);
        grad_v[c] += dMdX[a] * x(kV + 4 * a + c);
      }
      lambda[c] = x(kL + c);
    }
    for (int c = 0; c < 4; ++c) {
      const int i = c / 2, j = c % 2;
      // - lambda_ij du*_i/dX_j
      for (int a = 0; a < 8; ++a) f(kU + 2 * a + i) -= w * lambda[c] * dNdX(a, j);
      // Sigma_ijk dv*_ij/dX_k + lambda_ij v*_ij, Sigma = D grad v
      for (int a = 0; a < 4; ++a)
        f(kV + 4 * a + c) += w * (p_.D * grad_v[c].dot(dMdX[a]) + lambda[c] * M[a]);
      // - lambda*_ij (du_i/dX_j - v_ij)
      f(kL + c) -= w * (grad_u[c] - v[c]);
    }
    if (!K) continue;
    // The added terms are linear in (u, v, lambda): a constant, symmetric saddle-point block.
    for (int c = 0; c < 4; ++c) {
      const int i = c / 2, j = c % 2;
      for (int a = 0; a < 8; ++a) {
        (*K)(kU + 2 * a + i, kL + c) -= w * dNdX(a, j);
        (*K)(kL + c, kU + 2 * a + i) -= w * dNdX(a, j);
      }
      for (int a = 0; a < 4; ++a) {
        for (int b = 0; b < 4; ++b)
          (*K)(kV + 4 * a + c, kV + 4 * b + c) += w * p_.D * dMdX[a].dot(dMdX[b]);
        (*K)(kV + 4 * a + c, kL + c) += w * M[a];
        (*K)(kL + c, kV + 4 * a + c) += w * M[a];
      }
    }
  }
}

std::shared_ptr<const fem::ElementFormulation> make_regularization(const fem::Regularization& r) {
  if (r.type == "none") return nullptr;
  if (r.type == "second_gradient")
    return std::make_shared<SecondGradientFormulation>(SecondGradientParameters{r.D});
  throw fem::Error("unknown regularization '" + r.type + "' (expected none or second_gradient)");
}

}  // namespace femdem::couple
