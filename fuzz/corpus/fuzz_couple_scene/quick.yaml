# Quick FEMxDEM biaxial test: 2 x 4 Q8 (32 REVs of 80 grains), 5 % axial strain in 20 increments.
# One weakened element (reduced cohesion p*) seeds the localization deterministically.
geometry: {width: 0.05, height: 0.1, nx: 2, ny: 4}
rev:
  config: {n_grains: 80, seed: 5}
sigma2: 100.0e3          # Pa: lateral follower pressure and the REV's stress unit
loading: {axial_strain: 0.05, increments: 20}
law:
  inertial_number: 1.0e-3
  tangent: elastic
  # A fixed relaxation length (tolerances 0): the REV response is then a continuous function of
  # F, which Newton needs; a tolerance-based stop makes it jump by 50-step chunks.
  relaxation: {unbalanced_tolerance: 0, kinetic_tolerance: 0, max_steps: 200, per_deform_step: 0.3}
newton: {strategy: full, residual_tolerance: 2.0e-2, max_iterations: 30}
imperfection: {cells: [[0, 1]], p_star: 0.5}
