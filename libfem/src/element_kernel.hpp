#pragma once
// Per-element geometry precomputed on the reference configuration and the element-level
// internal force and tangent of the total Lagrangian (or geometrically linear) formulation.
#include <vector>

#include "femdem/fem/mesh.hpp"

namespace femdem::fem::detail {

/// Reference gradients of the shape functions and weights at one element's Gauss points.
struct ElementGeometry {
  int n_nodes = 0;
  std::vector<Eigen::MatrixXd> dN_dX;  ///< per point: n x 2
  std::vector<Eigen::VectorXd> N;      ///< per point: n
  std::vector<double> weight;          ///< quadrature weight * detJ
};

ElementGeometry element_geometry(const Mesh& mesh, const Element& el);

/// F = I + sum_a u_a (x) dN_a/dX at point q.
Mat2 deformation_gradient(const ElementGeometry& g, int q, const Eigen::VectorXd& u_element);

/// Adds the contribution of point q: f_ai += P_iJ dN_a/dX_J w and
/// K_(ai)(bk) += dN_a/dX_J A_iJkL dN_b/dX_L w. In small-strain mode P and A are replaced by
/// their symmetric parts in (i, J) so that the stress acts as a Cauchy stress.
void add_point_contribution(const ElementGeometry& g, int q, Kinematics kinematics, const Mat2& P,
                            const Mat4* A, Eigen::VectorXd& f, Eigen::MatrixXd* K);

}  // namespace femdem::fem::detail
