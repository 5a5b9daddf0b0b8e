// Structured rectangle meshes, built in memory or written as a .geo file.
#include <sstream>
#include <map>

#include "femdem/fem/atomic_file.hpp"
#include "femdem/fem/mesh.hpp"
#include "mesh_topology.hpp"

namespace femdem::fem {

namespace {

void check_spec(const RectangleSpec& s) {
  if (!(s.width > 0) || !(s.height > 0) || s.nx < 1 || s.ny < 1)
    throw Error("rectangle mesh: width, height > 0 and nx, ny >= 1 required");
  for (const auto& c : s.weak_cells)
    if (c[0] < 0 || c[0] >= s.nx || c[1] < 0 || c[1] >= s.ny)
      throw Error("rectangle mesh: weak cell (" + std::to_string(c[0]) + ", " +
                  std::to_string(c[1]) + ") outside the " + std::to_string(s.nx) + " x " +
                  std::to_string(s.ny) + " grid");
}

}  // namespace

Mesh make_rectangle_mesh(const RectangleSpec& s) {
  check_spec(s);
  Mesh mesh;
  mesh.source =
      "rectangle " + std::to_string(s.nx) + "x" + std::to_string(s.ny) + " " + to_string(s.type);
  const bool quadratic = s.type != ElementType::Q4;
  const int sub = quadratic ? 2 : 1;  // grid points per cell side
  const int gx = sub * s.nx + 1, gy = sub * s.ny + 1;
  // Grid point (i, j) -> node index; Q8 has no cell-centre nodes.
  std::map<std::pair<int, int>, int> node_at;
  auto node = [&](int i, int j) {
    auto [it, inserted] = node_at.try_emplace({i, j}, static_cast<int>(mesh.nodes.size()));
    if (inserted) {
      mesh.nodes.emplace_back(s.width * i / (gx - 1), s.height * j / (gy - 1));
      mesh.node_ids.push_back(mesh.nodes.size());
    }
    return it->second;
  };
  // Create nodes row by row so that numbering is deterministic and banded.
  for (int j = 0; j < gy; ++j)
    for (int i = 0; i < gx; ++i) {
      const bool centre = s.type == ElementType::Q8 && i % 2 == 1 && j % 2 == 1;
      if (!centre) node(i, j);
    }

  mesh.groups.push_back({"domain", 2, {}, {}, {}});
  int weak_group = -1;
  if (!s.weak_cells.empty()) {
    mesh.groups.push_back({"weak", 2, {}, {}, {}});
    weak_group = 1;
  }
  auto is_weak = [&](int ci, int cj) {
    for (const auto& c : s.weak_cells)
      if (c[0] == ci && c[1] == cj) return true;
    return false;
  };
  for (int cj = 0; cj < s.ny; ++cj)
    for (int ci = 0; ci < s.nx; ++ci) {
      const int i0 = sub * ci, j0 = sub * cj, i1 = i0 + sub, j1 = j0 + sub;
      const int group = is_weak(ci, cj) ? weak_group : 0;
      auto add = [&](ElementType t, std::vector<int> nodes) {
        mesh.elements.push_back({mesh.elements.size() + 1, t, std::move(nodes), group});
        mesh.groups[group].elements.push_back(static_cast<int>(mesh.elements.size() - 1));
      };
      if (s.type == ElementType::Q4) {
        add(s.type, {node(i0, j0), node(i1, j0), node(i1, j1), node(i0, j1)});
      } else if (s.type == ElementType::Q8) {
        add(s.type, {node(i0, j0), node(i1, j0), node(i1, j1), node(i0, j1), node(i0 + 1, j0),
                     node(i1, j0 + 1), node(i0 + 1, j1), node(i0, j0 + 1)});
      } else {
        const int ic = i0 + 1, jc = j0 + 1;
        add(s.type,
            {node(i0, j0), node(i1, j0), node(i1, j1), node(ic, j0), node(i1, jc), node(ic, jc)});
        add(s.type,
            {node(i0, j0), node(i1, j1), node(i0, j1), node(ic, jc), node(ic, j1), node(i0, jc)});
      }
    }

  const LineType lt = quadratic ? LineType::L3 : LineType::L2;
  auto edge = [&](int ia, int ja, int ib, int jb) {
    BoundaryEdge e{lt, {node(ia, ja), node(ib, jb)}};
    if (quadratic) e.nodes.push_back(node((ia + ib) / 2, (ja + jb) / 2));
    return e;
  };
  PhysicalGroup bottom{"bottom", 1, {}, {}, {}}, top{"top", 1, {}, {}, {}};
  PhysicalGroup left{"left", 1, {}, {}, {}}, right{"right", 1, {}, {}, {}};
  for (int c = 0; c < s.nx; ++c) {
    bottom.edges.push_back(edge(sub * c, 0, sub * (c + 1), 0));
    top.edges.push_back(edge(sub * (c + 1), gy - 1, sub * c, gy - 1));
  }
  for (int c = 0; c < s.ny; ++c) {
    right.edges.push_back(edge(gx - 1, sub * c, gx - 1, sub * (c + 1)));
    left.edges.push_back(edge(0, sub * (c + 1), 0, sub * c));
  }
  for (auto* g : {&bottom, &top, &left, &right}) mesh.groups.push_back(std::move(*g));
  mesh.groups.push_back({"corner", 0, {node(0, 0)}, {}, {}});
  mesh.groups.push_back({"corner_br", 0, {node(gx - 1, 0)}, {}, {}});
  mesh.groups.push_back({"corner_tl", 0, {node(0, gy - 1)}, {}, {}});
  mesh.groups.push_back({"corner_tr", 0, {node(gx - 1, gy - 1)}, {}, {}});
  detail::orient_boundary_edges(mesh);
  detail::collect_group_nodes(mesh);
  check_elements(mesh);
  return mesh;
}

void write_rectangle_geo(const RectangleSpec& s, const std::filesystem::path& file) {
  check_spec(s);
  if (!s.weak_cells.empty())
    throw Error("write_rectangle_geo: weak cells are only supported by make_rectangle_mesh");
  std::ostringstream out;  // written whole and checked at the end (write_text_atomically)
  out.precision(17);
  out << "// Structured rectangle written by femdem::fem::write_rectangle_geo\n"
      << "Point(1) = {0, 0, 0};\nPoint(2) = {" << s.width << ", 0, 0};\n"
      << "Point(3) = {" << s.width << ", " << s.height << ", 0};\nPoint(4) = {0, " << s.height
      << ", 0};\n"
      << "Line(1) = {1, 2};\nLine(2) = {2, 3};\nLine(3) = {3, 4};\nLine(4) = {4, 1};\n"
      << "Curve Loop(1) = {1, 2, 3, 4};\nPlane Surface(1) = {1};\n"
      << "Transfinite Curve{1, 3} = " << s.nx + 1 << ";\n"
      << "Transfinite Curve{2, 4} = " << s.ny + 1 << ";\n"
      << "Transfinite Surface{1};\n";
  if (s.type != ElementType::T6) out << "Recombine Surface{1};\n";
  if (s.type != ElementType::Q4) out << "Mesh.ElementOrder = 2;\nMesh.SecondOrderIncomplete = 1;\n";
  out << "Physical Curve(\"bottom\") = {1};\nPhysical Curve(\"right\") = {2};\n"
      << "Physical Curve(\"top\") = {3};\nPhysical Curve(\"left\") = {4};\n"
      << "Physical Point(\"corner\") = {1};\nPhysical Surface(\"domain\") = {1};\n";
  write_text_atomically(file, out.str());
}

}  // namespace femdem::fem
