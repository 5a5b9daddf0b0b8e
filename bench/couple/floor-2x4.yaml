# The line-search floor benchmark's small scene (bench/couple/line_search_floor.sh): the paper
# scene's REV (400 grains), law and Newton settings on the quick case's 2 x 4 Q8 mesh (32 REVs),
# to 5 % in 50 increments: through the peak (≈ 0.9 %) into the softening, where the band's REVs
# set the residual's noise floor, in about a minute per run on this machine.
geometry: {width: 0.05, height: 0.1, nx: 2, ny: 4}
rev:
  config: {n_grains: 400, seed: 1}
sigma2: 100.0e3          # Pa
loading: {axial_strain: 0.05, increments: 50}
law:
  inertial_number: 1.0e-3
  tangent: elastic
  relaxation: {unbalanced_tolerance: 0, kinetic_tolerance: 0, max_steps: 400, per_deform_step: 0.3}
newton: {strategy: full, residual_tolerance: 4.0e-2, max_iterations: 30, stall_iterations: 4, stall_accept: 0.12, line_search: true}
imperfection: {cells: [[0, 1]], p_star: 0.5}
