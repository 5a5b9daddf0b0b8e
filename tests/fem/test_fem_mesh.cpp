// Mesh input: .geo meshed through gmsh, .msh 4.1 files, refusal of inverted elements,
// unsupported element types and missing groups with messages that name them.
#include <catch2/catch.hpp>

#include <filesystem>
#include <set>
#include <fstream>

#include "femdem/fem/mesh.hpp"

using namespace femdem::fem;
using Catch::Matchers::Contains;

namespace {

std::filesystem::path temp(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / "femdem_fem_mesh";
  std::filesystem::create_directories(dir);
  return dir / name;
}

// A one-element .msh 4.1 file with the given element type and node order.
std::filesystem::path write_msh(const std::string& name, int type, const std::string& element_line,
                                int n_nodes = 4) {
  const auto file = temp(name);
  std::ofstream o(file);
  o << "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n"
    << "$PhysicalNames\n1\n2 1 \"domain\"\n$EndPhysicalNames\n"
    << "$Entities\n0 0 1 0\n1 0 0 0 1 1 0 1 1 0\n$EndEntities\n"
    << "$Nodes\n1 " << n_nodes << " 1 " << n_nodes << "\n2 1 0 " << n_nodes << "\n";
  for (int i = 1; i <= n_nodes; ++i) o << i << "\n";
  const double xy[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  for (int i = 0; i < n_nodes; ++i) o << xy[i][0] << " " << xy[i][1] << " 0\n";
  o << "$EndNodes\n$Elements\n1 1 7 7\n2 1 " << type << " 1\n"
    << element_line << "\n$EndElements\n";
  return file;
}

}  // namespace

TEST_CASE("a .geo rectangle meshed by gmsh matches the in-memory one", "[fem][mesh]") {
  for (auto type : {ElementType::Q8, ElementType::Q4, ElementType::T6}) {
    RectangleSpec spec{2.0, 1.0, 4, 3, type, {}};
    const auto geo = temp("rect_" + to_string(type) + ".geo");
    write_rectangle_geo(spec, geo);
    const Mesh from_gmsh = read_mesh(geo);
    const Mesh in_memory = make_rectangle_mesh(spec);
    INFO(to_string(type));
    CHECK(from_gmsh.elements.size() == in_memory.elements.size());
    CHECK(from_gmsh.elements.front().type == type);
    for (const char* g : {"bottom", "top", "left", "right", "corner", "domain"})
      CHECK(from_gmsh.group(g).nodes.size() == in_memory.group(g).nodes.size());
    // Boundary edges are oriented with the domain on their left: bottom normals point down.
    for (const auto& e : from_gmsh.group("bottom").edges) {
      const Vec2 t = from_gmsh.nodes[e.nodes[1]] - from_gmsh.nodes[e.nodes[0]];
      CHECK(-t(0) < 0);  // outward normal (t_y, -t_x) has negative y component
    }
    std::set<std::size_t> ids;
    for (const auto& el : from_gmsh.elements) ids.insert(el.id);
    CHECK(ids.size() == from_gmsh.elements.size());
  }
}

TEST_CASE("a .msh 4.1 file is read; an inverted element is refused with its id", "[fem][mesh]") {
  const Mesh ok = read_mesh(write_msh("good.msh", 3, "7 1 2 3 4"));
  REQUIRE(ok.elements.size() == 1);
  CHECK(ok.elements[0].id == 7);
  CHECK(ok.group("domain").elements.size() == 1);
  const auto bad = write_msh("inverted.msh", 3, "7 1 4 3 2");
  CHECK_THROWS_WITH(read_mesh(bad),
                    Contains("element 7") && Contains("inverted") && Contains("inverted.msh"));
}

TEST_CASE("unsupported element types and missing groups are refused by name", "[fem][mesh]") {
  const auto tri = write_msh("linear_triangle.msh", 2, "7 1 2 3", 3);
  CHECK_THROWS_WITH(read_mesh(tri),
                    Contains("unsupported element type 2") && Contains("linear_triangle.msh"));
  const Mesh ok = read_mesh(write_msh("good2.msh", 3, "7 1 2 3 4"));
  CHECK_THROWS_WITH(ok.group("no_such_group"), Contains("no_such_group") && Contains("good2.msh"));
  // Q9 (complete second order) is refused with a hint.
  const auto geo = temp("q9.geo");
  {
    std::ofstream g(geo);
    g << "Point(1) = {0,0,0};\nPoint(2) = {1,0,0};\nPoint(3) = {1,1,0};\nPoint(4) = {0,1,0};\n"
      << "Line(1) = {1,2};\nLine(2) = {2,3};\nLine(3) = {3,4};\nLine(4) = {4,1};\n"
      << "Curve Loop(1) = {1,2,3,4};\nPlane Surface(1) = {1};\nTransfinite Surface{1};\n"
      << "Recombine Surface{1};\nMesh.ElementOrder = 2;\nMesh.SecondOrderIncomplete = 0;\n"
      << "Physical Surface(\"domain\") = {1};\n";
  }
  CHECK_THROWS_WITH(read_mesh(geo), Contains("unsupported element type 10") && Contains("q9.geo"));
  CHECK_THROWS_WITH(read_mesh(temp("missing.msh")), Contains("no such mesh file"));
}
