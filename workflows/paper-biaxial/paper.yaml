# The paper's case (SPEC.md §6): 8 x 16 = 128 Q8 elements, 4 Gauss points each = 512 REVs of 400
# disks, 10 % axial strain in 100 increments. The same REV everywhere; localization is seeded
# deterministically by one weakened element (cell column 0, row 5: element id 41) whose REV has
# the reduced cohesion p* = 0.5, re-equilibrated at sigma2.
geometry: {width: 0.05, height: 0.1, nx: 8, ny: 16}
rev:
  config: {n_grains: 400, seed: 1}
sigma2: 100.0e3          # Pa
loading: {axial_strain: 0.1, increments: 100}
law:
  inertial_number: 1.0e-3
  tangent: condensed     # 4.5x fewer Newton iterations than elastic on this case (docs/couple.md)
  relaxation: {unbalanced_tolerance: 0, kinetic_tolerance: 0, max_steps: 200, per_deform_step: 0.3}
# The cycling policy (docs/couple.md): after the peak a 400-grain REV's relaxation noise can sit
# near the tolerance; an attempt that stops decreasing for 4 iterations at |R|/ref <= 5e-2 is
# accepted at the noise floor (counted in history.csv) instead of cutting the step to nothing.
newton: {strategy: full, residual_tolerance: 2.0e-2, max_iterations: 30, stall_iterations: 4, stall_accept: 5.0e-2}
# Path following (docs/couple.md): the lateral expansion of the specimen controls each increment
# after the first, so the top may move back if the band makes the response snap back.
path_following: {control: lateral, max_growth: 2}
imperfection: {cells: [[0, 5]], p_star: 0.5}
