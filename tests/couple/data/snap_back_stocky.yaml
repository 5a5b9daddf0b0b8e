# A FEM x DEM snap-back of a stocky column (docs/couple.md, "Path following"): 20 mm x 100 mm,
# two Q8 wide and 16 high (cells of 10 mm x 6.25 mm, 128 REVs of 80 grains), strongly cemented
# REVs (p* = 4) with the middle row weak (p* = 1). It does not buckle: at the weak row's brittle
# peak the elastic energy of the 15 other rows exceeds what the weak row's softening can take,
# and the top goes back while q falls (a snap-back), followed by the weak_zone control (the
# weak row's shortening). One Q8 across the same width is not enough: there the weak element's
# mid-side nodes part (a mode of the element its shortening does not control) and Newton
# diverges at the peak at any control increment (measured, docs/couple.md). Test:
# couple.snap_back_stocky (tests/couple/snap_back.py --nx 2).
geometry: {width: 0.02, height: 0.1, nx: 2, ny: 16}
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
imperfection: {cells: [[0, 8], [1, 8]], p_star: 1.0}
