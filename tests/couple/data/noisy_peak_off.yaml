# noisy_peak.yaml without the cycling policy: stops with a divergence (tests/couple).
geometry: {width: 0.05, height: 0.1, nx: 1, ny: 2}
rev:
  config: {n_grains: 60, seed: 42}
sigma2: 100.0e3
loading: {axial_strain: 0.012, increments: 12}
imperfection: {cells: [[0, 0]], p_star: 0.5}
law:
  inertial_number: 1.0e-2
  tangent: elastic
  relaxation: {unbalanced_tolerance: 0, kinetic_tolerance: 0, max_steps: 300}
newton: {strategy: full, residual_tolerance: 1.0e-2, max_iterations: 30}
threads: 2
