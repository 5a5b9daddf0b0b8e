#include "femdem/fem/mesh.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace femdem::fem {

const PhysicalGroup& Mesh::group(const std::string& name) const {
  const int g = group_index(name);
  if (g < 0) {
    std::string known;
    for (const auto& gr : groups) known += (known.empty() ? "" : ", ") + gr.name;
    throw Error(source + ": no physical group named '" + name + "' (groups: " + known + ")");
  }
  return groups[g];
}

int Mesh::group_index(const std::string& name) const {
  for (std::size_t g = 0; g < groups.size(); ++g)
    if (groups[g].name == name) return static_cast<int>(g);
  return -1;
}

int Mesh::element_index(std::size_t id) const {
  for (std::size_t e = 0; e < elements.size(); ++e)
    if (elements[e].id == id) return static_cast<int>(e);
  throw Error(source + ": no element with id " + std::to_string(id));
}

int Mesh::points_of(int element) const {
  return static_cast<int>(quadrature(elements[element].type).size());
}

std::size_t Mesh::point_count() const {
  std::size_t n = 0;
  for (std::size_t e = 0; e < elements.size(); ++e) n += points_of(static_cast<int>(e));
  return n;
}

void check_elements(const Mesh& mesh) {
  Eigen::VectorXd N;
  Eigen::MatrixXd dN;
  for (const auto& el : mesh.elements) {
    const auto& rule = quadrature(el.type);
    for (std::size_t q = 0; q < rule.size(); ++q) {
      shape_functions(el.type, rule[q].xi, N, dN);
      Mat2 J = Mat2::Zero();
      for (std::size_t a = 0; a < el.nodes.size(); ++a) J += mesh.nodes[el.nodes[a]] * dN.row(a);
      const double det = J.determinant();
      if (!std::isfinite(det))
        throw Error(mesh.source + ": element " + std::to_string(el.id) +
                    " has a non-finite Jacobian (node coordinates not finite or too large)");
      if (!(det > 0.0))
        throw Error(mesh.source + ": element " + std::to_string(el.id) +
                    " is inverted or degenerate (detJ = " + std::to_string(det) +
                    " at Gauss point " + std::to_string(q) + ")");
    }
  }
}

}  // namespace femdem::fem
