#pragma once
// Chambon's local second-gradient model as a mixed element (docs/second-gradient.md):
// Q8 displacement u, Q4 relaxed displacement gradient v_ij on the corner nodes, a Lagrange
// multiplier lambda_ij constant per element enforcing v = grad u weakly, 2x2 Gauss points,
// second-gradient law Sigma_ijk = D dv_ij/dX_k. The first-gradient stress comes from whatever
// fem::MaterialModel the solver holds (the softening law, the DEM REV); this formulation
// adds the terms of the internal virtual work that involve v and lambda:
//   int [ Sigma_ijk dv*_ij/dX_k - lambda_ij (du*_i/dX_j - v*_ij)
//         - lambda*_ij (du_i/dX_j - v_ij) ] dV
// It is written in the reference configuration (total Lagrangian, v relaxes F - I); in
// small-strain mode this is exactly the formulation of Chambon et al. (2001).
#include <memory>

#include "femdem/fem/formulation.hpp"
#include "femdem/fem/scene.hpp"

namespace femdem::couple {

struct SecondGradientParameters {
  double D = 0.0;  ///< > 0, force units (stress x length^2 in plane strain)
};

class SecondGradientFormulation final : public fem::ElementFormulation {
 public:
  explicit SecondGradientFormulation(const SecondGradientParameters& p);
  std::string name() const override { return "second_gradient"; }
  /// Refuses every element but Q8 (naming it).
  void check(const fem::Mesh& mesh) const override;
  /// v11, v12, v21, v22 (index 2 i + j) on the 4 corner nodes.
  int node_field_size() const override { return 4; }
  std::vector<std::string> node_field_names() const override;
  std::vector<int> field_nodes(const fem::Element& element) const override;
  /// lambda11, lambda12, lambda21, lambda22.
  int element_field_size() const override { return 4; }
  std::vector<std::string> element_field_names() const override;
  void add_element(const fem::FormulationElement& e, Eigen::VectorXd& f,
                   Eigen::MatrixXd* K) const override;
  double D() const { return p_.D; }

 private:
  SecondGradientParameters p_;
};

/// The formulation a scene's `regularization` key asks for (null for none).
std::shared_ptr<const fem::ElementFormulation> make_regularization(
    const fem::Regularization& regularization);

}  // namespace femdem::couple
