# A run made to diverge (tests/restart): REVs that may relax only 3 steps and one Newton
# iteration per attempt, so the increments are cut down to min_step_fraction and the run stops
# with a diagnosis and a checkpoint of its last converged increment.
geometry: {width: 0.05, height: 0.1, nx: 1, ny: 1}
rev:
  config: {n_grains: 60, seed: 42}
sigma2: 100.0e3
loading: {axial_strain: 0.004, increments: 4}
law:
  inertial_number: 1.0e-2
  tangent: elastic
  relaxation: {unbalanced_tolerance: 0, kinetic_tolerance: 0, max_steps: 3}
newton: {strategy: full, residual_tolerance: 1.0e-6, max_iterations: 1, min_step_fraction: 0.1}
threads: 2
