#pragma once
// The macro-scale mesh: nodes, 2D elements with their gmsh ids, named physical groups.
#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "femdem/fem/element.hpp"
#include "femdem/fem/types.hpp"

namespace femdem::fem {

/// A 2D continuum element. `id` is the gmsh element tag, so that Gauss-point data is
/// addressable as (element id, point index) across files and tools.
struct Element {
  std::size_t id = 0;
  ElementType type = ElementType::Q8;
  std::vector<int> nodes;   ///< indices into Mesh::nodes, gmsh local order
  int material_group = -1;  ///< index into Mesh::groups of its 2D group
};

/// A boundary line element; its nodes are ordered so that the domain lies on the left
/// (outward normal = tangent turned clockwise), which the follower pressure relies on.
struct BoundaryEdge {
  LineType type = LineType::L2;
  std::vector<int> nodes;
};

/// A named physical group. Dimension 0 and 1 groups carry boundary conditions, dimension 2
/// groups carry materials.
struct PhysicalGroup {
  std::string name;
  int dim = 0;
  std::vector<int> nodes;           ///< sorted unique node indices
  std::vector<BoundaryEdge> edges;  ///< dim 1 only
  std::vector<int> elements;        ///< dim 2 only: indices into Mesh::elements
};

struct Mesh {
  std::string source;                 ///< file name (or a description) for error messages
  std::vector<Vec2> nodes;            ///< reference coordinates
  std::vector<std::size_t> node_ids;  ///< gmsh node tags
  std::vector<Element> elements;
  std::vector<PhysicalGroup> groups;

  /// The group of that name; throws Error naming the mesh source and the group.
  const PhysicalGroup& group(const std::string& name) const;
  int group_index(const std::string& name) const;  ///< -1 if absent
  /// Index of the element with gmsh id `id`; throws if absent.
  int element_index(std::size_t id) const;
  /// Number of quadrature points of the element and the offset of its first one.
  int points_of(int element) const;
  /// Total number of Gauss points.
  std::size_t point_count() const;
};

/// Reads a gmsh .msh (4.1) file, or meshes a .geo file on the fly (its own Mesh.ElementOrder,
/// Mesh.SecondOrderIncomplete and Recombine settings apply), through the gmsh C++ API.
/// Refuses unsupported element types, elements outside any 2D group (when groups exist)
/// and elements with detJ <= 0 at a Gauss point (naming the element id).
Mesh read_mesh(const std::filesystem::path& file);

/// A structured width x height rectangle with nx x ny elements, lower-left corner at origin.
struct RectangleSpec {
  double width = 1.0, height = 1.0;
  int nx = 1, ny = 1;
  ElementType type = ElementType::Q8;
  /// Cells (i, j) (column i from the left, row j from the bottom, from 0) that form the 2D
  /// group "weak" instead of "domain": a documented imperfection to seed localization.
  std::vector<std::array<int, 2>> weak_cells;
};

/// Builds the rectangle in memory. Groups: 2D "domain" (and "weak" if any), 1D "bottom",
/// "top", "left", "right", points "corner" (lower left), "corner_br", "corner_tl", "corner_tr".
/// T6 splits each cell into two triangles. Element ids count from 1 row by row.
Mesh make_rectangle_mesh(const RectangleSpec& spec);

/// Writes the same rectangle as a gmsh .geo file (transfinite, recombined for quads).
void write_rectangle_geo(const RectangleSpec& spec, const std::filesystem::path& file);

/// Checks every element: detJ > 0 at every Gauss point (throws Error naming the element id).
void check_elements(const Mesh& mesh);

}  // namespace femdem::fem
