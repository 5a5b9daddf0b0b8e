n_grains: 50
seed: 7
