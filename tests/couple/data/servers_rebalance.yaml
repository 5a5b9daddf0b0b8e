# The quick paper case (workflows/paper-biaxial/quick.yaml) to 1 % in 4 nominal increments,
# through its peak: the band's points cost more DEM steps than the others, so two REV servers
# move points between them at some commits (FileExchange::rebalance_servers, docs/cosim.md "REV
# servers"). Test couple.cosim_servers_rebalance: the same numbers as in-process, and moves seen.
geometry: {width: 0.05, height: 0.1, nx: 2, ny: 4}
rev:
  config: {n_grains: 80, seed: 5}
sigma2: 100.0e3
loading: {axial_strain: 0.01, increments: 4}
law:
  inertial_number: 1.0e-3
  tangent: condensed
  relaxation: {unbalanced_tolerance: 0, kinetic_tolerance: 0, max_steps: 200, per_deform_step: 0.3}
newton: {strategy: full, residual_tolerance: 2.0e-2, max_iterations: 30}
imperfection: {cells: [[0, 1]], p_star: 0.5}
