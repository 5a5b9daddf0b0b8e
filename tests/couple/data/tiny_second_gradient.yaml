# The tiny scene with the second-gradient regularization: one Q8 under homogeneous strain, so
# the relaxed gradient equals the displacement gradient and the extra terms vanish (patch test).
geometry: {width: 0.05, height: 0.1, nx: 1, ny: 1}
rev:
  config: {n_grains: 60, seed: 42}
sigma2: 100.0e3
loading: {axial_strain: 0.002, increments: 2}
law:
  inertial_number: 1.0e-2
  tangent: elastic
  relaxation: {unbalanced_tolerance: 0, kinetic_tolerance: 0, max_steps: 200}
newton: {strategy: full, residual_tolerance: 2.0e-2, max_iterations: 30}
threads: 2
regularization: {type: second_gradient, D: 1.0e-2}
