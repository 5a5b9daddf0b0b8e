# A refused scene: a dynamic-drive key with law.rev_solver: static (test couple.femdem_static_unused_key).
geometry: {width: 0.05, height: 0.1, nx: 1, ny: 1}
rev:
  config: {n_grains: 60, seed: 42}
sigma2: 100.0e3
law: {rev_solver: static, inertial_number: 1.0e-3}
