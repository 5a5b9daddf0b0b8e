#pragma once
// Half neighbour list of a periodic REV (internal). Bins in reduced coordinates, so the search
// stays correct and O(N) however the cell is distorted: a bin is at least one cutoff wide
// measured perpendicular to its faces, hence the 3x3 stencil finds every pair. Tiny cells (fewer
// than three bins across) fall back to all pairs. The contact history is carried across rebuilds
// by merging the old and new sorted pair lists.
#include "femdem/dem/rev_state.hpp"

namespace femdem::dem::detail {

// Perpendicular widths of the cell: the distances between its opposite faces.
Eigen::Vector2d perpendicular_widths(const Eigen::Matrix2d& h);

// Throws DemError when the cell is too small for the minimum-image convention.
void check_cell_size(const Eigen::Matrix2d& h, double max_radius, double skin);

void build_neighbour_list(RevState& state, double max_radius);

// True when some pair not in the list could have come into contact since the build.
bool neighbour_list_stale(const RevState& state, double max_radius);
// Largest displacement of a grain since the build, measured in the current cell.
double max_displacement_since_build(const RevState& state);

// Gauss-Lagrange reduction of the cell vectors. Returns true (and updates h, remap, s) if the
// cell was remapped to an equivalent less skewed one.
bool reduce_lattice(RevState& state);

}  // namespace femdem::dem::detail
