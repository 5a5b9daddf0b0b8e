#pragma once
// Helpers shared by the libfem tests: distorted meshes and prescribed fields.
#include <cmath>
#include <functional>
#include <set>

#include "femdem/fem/laws.hpp"
#include "femdem/fem/mesh.hpp"
#include "femdem/fem/solver.hpp"

namespace femdem::fem::test {

/// Moves interior corner nodes of a rectangle mesh by a deterministic pseudo-random amount
/// (fraction of the cell size) and puts mid-side nodes back at the middle of their edges.
inline void distort(Mesh& mesh, double fraction, double cell) {
  std::set<int> boundary;
  for (const auto& g : mesh.groups)
    if (g.dim < 2) boundary.insert(g.nodes.begin(), g.nodes.end());
  std::set<int> corners;
  for (const auto& el : mesh.elements) {
    const int nc = el.type == ElementType::T6 ? 3 : 4;
    for (int a = 0; a < nc; ++a) corners.insert(el.nodes[a]);
  }
  for (int n : corners) {
    if (boundary.count(n)) continue;
    const double s = std::sin(12.9898 * n + 78.233) * 43758.5453;
    const double r1 = s - std::floor(s);
    const double t = std::sin(39.3468 * n + 11.135) * 24634.6345;
    const double r2 = t - std::floor(t);
    mesh.nodes[n] += fraction * cell * Vec2(2 * r1 - 1, 2 * r2 - 1);
  }
  for (const auto& el : mesh.elements) {
    if (el.type == ElementType::Q4) continue;
    const int nc = el.type == ElementType::T6 ? 3 : 4;
    for (int m = 0; m < nc; ++m) {
      const int a = el.nodes[m], b = el.nodes[(m + 1) % nc];
      mesh.nodes[el.nodes[nc + m]] = 0.5 * (mesh.nodes[a] + mesh.nodes[b]);
    }
  }
  check_elements(mesh);
}

/// Prescribes u(X) (scaled by tau/duration) on every node of the listed groups.
inline void prescribe_field(const Mesh& mesh, Stage& stage, const std::vector<std::string>& groups,
                            const std::function<Vec2(const Vec2&, double)>& field) {
  std::set<int> nodes;
  for (const auto& g : groups)
    for (int n : mesh.group(g).nodes) nodes.insert(n);
  for (int n : nodes) {
    const Vec2 X = mesh.nodes[n];
    for (int c = 0; c < 2; ++c)
      stage.node_displacements.push_back({n, c, [=](double tau) { return field(X, tau)(c); }});
  }
}

inline std::shared_ptr<MaterialModel> material(std::shared_ptr<PointwiseLaw> law) {
  return std::make_shared<PointwiseMaterial>(std::move(law));
}

}  // namespace femdem::fem::test
