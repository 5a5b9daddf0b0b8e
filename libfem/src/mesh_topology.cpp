#include "mesh_topology.hpp"

#include <algorithm>

namespace femdem::fem::detail {

void orient_boundary_edges(Mesh& mesh) {
  std::vector<std::vector<int>> elements_of_node(mesh.nodes.size());
  for (std::size_t e = 0; e < mesh.elements.size(); ++e)
    for (int n : mesh.elements[e].nodes) elements_of_node[n].push_back(static_cast<int>(e));
  for (auto& group : mesh.groups) {
    for (auto& edge : group.edges) {
      const int a = edge.nodes[0], b = edge.nodes[1];
      int owner = -1;
      for (int e : elements_of_node[a]) {
        const auto& en = mesh.elements[e].nodes;
        if (std::find(en.begin(), en.end(), b) != en.end()) {
          owner = e;
          break;
        }
      }
      if (owner < 0)
        throw Error(mesh.source + ": boundary group '" + group.name +
                    "' has an edge that belongs to no 2D element");
      Vec2 centroid = Vec2::Zero();
      for (int n : mesh.elements[owner].nodes) centroid += mesh.nodes[n];
      centroid /= static_cast<double>(mesh.elements[owner].nodes.size());
      const Vec2 t = mesh.nodes[b] - mesh.nodes[a];
      const Vec2 outward(t(1), -t(0));
      if (outward.dot(centroid - 0.5 * (mesh.nodes[a] + mesh.nodes[b])) > 0)
        std::swap(edge.nodes[0], edge.nodes[1]);
    }
  }
}

void collect_group_nodes(Mesh& mesh) {
  for (auto& group : mesh.groups) {
    for (const auto& edge : group.edges)
      group.nodes.insert(group.nodes.end(), edge.nodes.begin(), edge.nodes.end());
    for (int e : group.elements)
      group.nodes.insert(group.nodes.end(), mesh.elements[e].nodes.begin(),
                         mesh.elements[e].nodes.end());
    std::sort(group.nodes.begin(), group.nodes.end());
    group.nodes.erase(std::unique(group.nodes.begin(), group.nodes.end()), group.nodes.end());
  }
}

}  // namespace femdem::fem::detail
