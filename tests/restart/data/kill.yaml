# The restart tests' scene (tests/restart): 1 x 2 Q8 = 8 REVs of 60 grains, the lower element
# weakened, 12 increments to 0.6 % axial strain — long enough (a few seconds) to be killed at
# many moments, short enough to be run uninterrupted and then killed several times.
geometry: {width: 0.05, height: 0.1, nx: 1, ny: 2}
rev:
  config: {n_grains: 60, seed: 42}
sigma2: 100.0e3
loading: {axial_strain: 0.006, increments: 12}
imperfection: {cells: [[0, 0]], p_star: 0.5}
law:
  inertial_number: 1.0e-2
  tangent: elastic
  relaxation: {unbalanced_tolerance: 0, kinetic_tolerance: 0, max_steps: 300}
newton: {strategy: full, residual_tolerance: 2.0e-2, max_iterations: 30}
threads: 2
