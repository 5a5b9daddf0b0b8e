# Path following (docs/couple.md): 8 REVs of 60 grains through their peak by arc length
# (path_following.control: arc_length). The first increment runs at the nominal step and sets the
# control increment; from the second on, tau (the top's displacement) is an unknown of every
# increment. (The lateral control zigzags on REVs this small: their lateral expansion is not
# monotonic in the top's displacement; it works on the quick paper case.)
geometry: {width: 0.05, height: 0.1, nx: 1, ny: 2}
rev:
  config: {n_grains: 60, seed: 42}
sigma2: 100.0e3
loading: {axial_strain: 0.012, increments: 12}
imperfection: {cells: [[0, 0]], p_star: 0.5}
law:
  inertial_number: 1.0e-2
  tangent: condensed
  relaxation: {unbalanced_tolerance: 0, kinetic_tolerance: 0, max_steps: 300}
newton: {strategy: full, residual_tolerance: 2.0e-2, max_iterations: 30, stall_iterations: 4, stall_accept: 4.0e-2}
path_following: {control: arc_length, max_growth: 2}
threads: 2
