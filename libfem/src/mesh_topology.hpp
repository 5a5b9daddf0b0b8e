#pragma once
// Internal helpers that finish a mesh after it has been read or built.
#include "femdem/fem/mesh.hpp"

namespace femdem::fem::detail {

/// Orders every boundary edge so that the domain lies on its left, using the centroid of an
/// element that holds both of its end nodes. Throws if an edge touches no element.
void orient_boundary_edges(Mesh& mesh);

/// Sorts and deduplicates the node lists of every group and fills them from edges/elements.
void collect_group_nodes(Mesh& mesh);

}  // namespace femdem::fem::detail
