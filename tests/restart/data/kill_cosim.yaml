# The restart test of the file-based workflow (tests/restart, scenario make): one Q8 element,
# 60-grain REVs, 4 increments to 0.4 % — each REV evaluation is a round of femdem-rev processes
# launched by make, so even this takes tens of seconds.
geometry: {width: 0.05, height: 0.1, nx: 1, ny: 1}
rev:
  config: {n_grains: 60, seed: 42}
sigma2: 100.0e3
loading: {axial_strain: 0.004, increments: 4}
law:
  inertial_number: 1.0e-2
  tangent: elastic
  relaxation: {unbalanced_tolerance: 0, kinetic_tolerance: 0, max_steps: 200}
newton: {strategy: full, residual_tolerance: 2.0e-2, max_iterations: 30}
threads: 2
