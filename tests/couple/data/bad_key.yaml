geometry: {width: 0.05, height: 0.1, nx: 1, ny: 1, depth: 3}
rev:
  config: {n_grains: 60, seed: 42}
