# A refused scene: law.rev_solver is neither dynamic nor static (test couple.femdem_bad_rev_solver).
geometry: {width: 0.05, height: 0.1, nx: 1, ny: 1}
rev:
  config: {n_grains: 60, seed: 42}
sigma2: 100.0e3
loading: {axial_strain: 0.002, increments: 4}
law:
  rev_solver: quasistatic
  tangent: condensed
newton: {strategy: full, residual_tolerance: 1.0e-6, max_iterations: 8}
threads: 2
