# tiny.yaml with the condensed tangent (the default of the paper scenes): the file-based run must agree
# with the in-process one here too (femdem-rev once read this tangent as perturbation).
geometry: {width: 0.05, height: 0.1, nx: 1, ny: 1}
rev:
  config: {n_grains: 60, seed: 42}
sigma2: 100.0e3
loading: {axial_strain: 0.002, increments: 2}
law:
  inertial_number: 1.0e-2
  tangent: condensed
  relaxation: {unbalanced_tolerance: 0, kinetic_tolerance: 0, max_steps: 200}
newton: {strategy: full, residual_tolerance: 2.0e-2, max_iterations: 30}
threads: 2
