# A FEM x DEM snap-back (docs/couple.md, "Path following"): a slender column (aspect 32, one Q8
# wide, 16 high, 64 REVs of 80 grains) of strongly cemented REVs (p* = 4) with one weak element
# (p* = 1) at mid-height. At the weak element's brittle peak the elastic energy of the 15 others
# exceeds what its softening can take: the weak element shortens while the others unload and the
# top goes back (a snap-back), then the column sways (the softened element lowers its bending
# stiffness) and the load falls to a tenth of the peak. Displacement control stops at the peak
# (no convergence, the step cut to nothing); lateral and arc-length control fail too (measured,
# docs/couple.md). The weak_zone control, the weak element's shortening, grows monotonically
# through all of it. Test: couple.snap_back (tests/couple/snap_back.py).
geometry: {width: 0.003125, height: 0.1, nx: 1, ny: 16}
rev:
  config: {n_grains: 80, seed: 5, p_star: 4}
sigma2: 100.0e3
loading: {axial_strain: 0.01, increments: 20}
law:
  inertial_number: 1.0e-3
  tangent: condensed
  relaxation: {unbalanced_tolerance: 0, kinetic_tolerance: 0, max_steps: 200, per_deform_step: 0.3}
newton: {strategy: full, residual_tolerance: 2.0e-2, max_iterations: 30}
path_following: {control: weak_zone}
imperfection: {cells: [[0, 8]], p_star: 1.0}
