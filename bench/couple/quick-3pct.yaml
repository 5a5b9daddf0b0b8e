# The quick paper case (workflows/paper-biaxial/quick.yaml) cut to 3 % axial strain in 12 nominal
# increments, through its peak and the band's formation: for bench/couple/servers_rebalance.sh
# (docs/benchmarks.md, "REV servers: moving points by cost"). Only the loading line differs.
geometry: {width: 0.05, height: 0.1, nx: 2, ny: 4}
rev:
  config: {n_grains: 80, seed: 5}
sigma2: 100.0e3          # Pa: lateral follower pressure and the REV's stress unit
loading: {axial_strain: 0.03, increments: 12}
law:
  inertial_number: 1.0e-3
  tangent: condensed     # 4.5x fewer Newton iterations than elastic on this case (docs/couple.md)
  relaxation: {unbalanced_tolerance: 0, kinetic_tolerance: 0, max_steps: 200, per_deform_step: 0.3}
newton: {strategy: full, residual_tolerance: 2.0e-2, max_iterations: 30}
imperfection: {cells: [[0, 1]], p_star: 0.5}
