n_grains: 400
seed: 1
kappa: 1000
p_star: 1
mu: 0.5
kt_over_kn: 1
d_min_over_d_max: 0.5
