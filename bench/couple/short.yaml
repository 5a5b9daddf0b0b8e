# A short FEMxDEM scene for the placement benchmark (bench/couple/scaling.sh): the quick paper
# case's mesh and REVs (2 x 4 Q8, 32 REVs of 80 grains), 0.3 % axial strain in 4 increments,
# before the peak (few step cuts, so the timing measures the Gauss-point work).
geometry: {width: 0.05, height: 0.1, nx: 2, ny: 4}
rev:
  config: {n_grains: 80, seed: 5}
sigma2: 100.0e3
loading: {axial_strain: 0.003, increments: 4}
law:
  inertial_number: 1.0e-3
  tangent: elastic
  relaxation: {unbalanced_tolerance: 0, kinetic_tolerance: 0, max_steps: 200, per_deform_step: 0.3}
newton: {strategy: full, residual_tolerance: 2.0e-2, max_iterations: 30}
imperfection: {cells: [[0, 1]], p_star: 0.5}
