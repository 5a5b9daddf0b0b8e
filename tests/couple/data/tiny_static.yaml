# The tiny scene with REVs in static equilibrium (law.rev_solver: static, docs/couple.md §1):
# one Q8, 60-grain REVs, 0.2 % axial strain in 4 increments, the consistent condensed tangent,
# full Newton to 1e-6 of the force scale (test couple.static_rev, tests/couple/static_rev.py).
geometry: {width: 0.05, height: 0.1, nx: 1, ny: 1}
rev:
  config: {n_grains: 60, seed: 42}
sigma2: 100.0e3
loading: {axial_strain: 0.002, increments: 4}
law:
  rev_solver: static
  tangent: condensed
newton: {strategy: full, residual_tolerance: 1.0e-6, max_iterations: 8}
threads: 2
