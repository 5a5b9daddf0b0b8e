#include "element_kernel.hpp"

namespace femdem::fem::detail {

ElementGeometry element_geometry(const Mesh& mesh, const Element& el) {
  ElementGeometry g;
  g.n_nodes = static_cast<int>(el.nodes.size());
  Eigen::VectorXd N;
  Eigen::MatrixXd dN;
  for (const auto& qp : quadrature(el.type)) {
    shape_functions(el.type, qp.xi, N, dN);
    Mat2 J = Mat2::Zero();  // J_iA = dX_i / dxi_A
    for (int a = 0; a < g.n_nodes; ++a) J += mesh.nodes[el.nodes[a]] * dN.row(a);
    const double det = J.determinant();
    if (!(det > 0))
      throw Error(mesh.source + ": element " + std::to_string(el.id) +
                  " has detJ = " + std::to_string(det) + " <= 0");
    g.dN_dX.push_back(dN * J.inverse());
    g.N.push_back(N);
    g.weight.push_back(qp.weight * det);
  }
  return g;
}

Mat2 deformation_gradient(const ElementGeometry& g, int q, const Eigen::VectorXd& ue) {
  Mat2 F = Mat2::Identity();
  const auto& d = g.dN_dX[q];
  for (int a = 0; a < g.n_nodes; ++a) {
    F(0, 0) += ue(2 * a) * d(a, 0);
    F(0, 1) += ue(2 * a) * d(a, 1);
    F(1, 0) += ue(2 * a + 1) * d(a, 0);
    F(1, 1) += ue(2 * a + 1) * d(a, 1);
  }
  return F;
}

void add_point_contribution(const ElementGeometry& g, int q, Kinematics kinematics,
                            const Mat2& P_in, const Mat4* A_in, Eigen::VectorXd& f,
                            Eigen::MatrixXd* K) {
  Mat2 P = P_in;
  Mat4 A;
  if (A_in) A = *A_in;
  if (kinematics == Kinematics::small) {
    P = 0.5 * (P_in + P_in.transpose());
    if (A_in)
      for (int i = 0; i < 2; ++i)
        for (int j = 0; j < 2; ++j)
          A.row(2 * i + j) = 0.5 * (A_in->row(2 * i + j) + A_in->row(2 * j + i));
  }
  const auto& d = g.dN_dX[q];
  const double w = g.weight[q];
  const int n = g.n_nodes;
  for (int a = 0; a < n; ++a)
    for (int i = 0; i < 2; ++i) f(2 * a + i) += w * (P(i, 0) * d(a, 0) + P(i, 1) * d(a, 1));
  if (!K || !A_in) return;
  // B_(iJ),(ai) = delta dN_a/dX_J: K = B^T A B w, written out to avoid the sparse B.
  Eigen::MatrixXd B = Eigen::MatrixXd::Zero(4, 2 * n);
  for (int a = 0; a < n; ++a)
    for (int i = 0; i < 2; ++i)
      for (int J = 0; J < 2; ++J) B(2 * i + J, 2 * a + i) = d(a, J);
  K->noalias() += w * B.transpose() * A * B;
}

}  // namespace femdem::fem::detail
