#pragma once
// A seam for element formulations with extra unknowns: fields carried by (some of) the nodes
// and fields carried by each element, e.g. a relaxed gradient on the corner nodes and a
// Lagrange multiplier per element. libfem knows nothing of what the fields mean: it numbers
// them after the displacement DOFs, gathers their values element by element, assembles what
// the formulation returns, solves and applies the constraints a stage puts on them.
#include <span>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "femdem/fem/mesh.hpp"
#include "femdem/fem/types.hpp"

namespace femdem::fem {

/// What a formulation sees of one element at one Newton iterate.
struct FormulationElement {
  int index = 0;  ///< index into Mesh::elements
  const Element* element = nullptr;
  const std::vector<Vec2>* reference_nodes = nullptr;  ///< X of the element's nodes, local order
  /// Element DOF vector, in this order: the 2 n displacement DOFs (node-major, x then y),
  /// then node_field_size() values for each local node listed by field_nodes(), then
  /// element_field_size() values.
  const Eigen::VectorXd* dofs = nullptr;
  /// Trial P and A (A only when a tangent is assembled) of the element's Gauss points, for
  /// formulations that need the first-gradient response.
  std::span<const Mat2> P;
  std::span<const Mat4> A;
  Kinematics kinematics = Kinematics::large;
};

/// An element formulation that adds to the classical one (sum over Gauss points of
/// P : grad(du*)). It owns its extra fields; the solver owns their numbering and constraints.
class ElementFormulation {
 public:
  virtual ~ElementFormulation() = default;
  virtual std::string name() const = 0;
  /// Checks the mesh (element types etc.); throws Error naming the element otherwise.
  virtual void check(const Mesh& mesh) const {}
  /// Number of extra values per node that carries the node field (0: no node field).
  virtual int node_field_size() const = 0;
  /// Names of the node-field components (size node_field_size()), for constraints and output.
  virtual std::vector<std::string> node_field_names() const { return {}; }
  /// Local node indices of `element` that carry the node field, in the order of the DOF vector.
  virtual std::vector<int> field_nodes(const Element& element) const = 0;
  /// Number of extra values per element (0: none).
  virtual int element_field_size() const = 0;
  virtual std::vector<std::string> element_field_names() const { return {}; }
  /// Initial value of the extra fields (default zero): node field of mesh node `node`,
  /// element field of element `element`.
  virtual void initial_node_field(const Mesh& mesh, int node, std::span<double> values) const {}
  virtual void initial_element_field(const Mesh& mesh, int element,
                                     std::span<double> values) const {}
  /// Adds the formulation's part of the element residual f (size of *e.dofs) and, when K is
  /// not null, of its derivative with respect to the element DOFs.
  virtual void add_element(const FormulationElement& e, Eigen::VectorXd& f,
                           Eigen::MatrixXd* K) const = 0;
};

}  // namespace femdem::fem
