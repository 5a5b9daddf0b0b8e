# The cycling policy (docs/couple.md): 8 REVs of 60 grains through their peak at a Newton
# tolerance (1e-2) below the REVs' noise. With stall_iterations: 4 and stall_accept: 3e-2 the run
# completes (attempts wandering at the noise floor are stopped, and accepted when within 3e-2);
# without them (noisy_peak_off.yaml) it stops at eps11 = 0.48 % after cutting the step 27 times.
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
newton: {strategy: full, residual_tolerance: 1.0e-2, max_iterations: 30, stall_iterations: 4, stall_accept: 3.0e-2}
threads: 2
