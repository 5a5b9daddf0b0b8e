# Neo-Hookean 1 x 2 block compressed by 10 % between smooth platens under a lateral follower
# pressure (the homogeneous case of tests/fem/test_fem_block.cpp).
mesh:
  rectangle: {width: 1.0, height: 2.0, nx: 3, ny: 6, element: Q8}
kinematics: large
materials:
  domain: {law: neo_hookean, young: 100, poisson: 0.3}
solver: {strategy: full, residual_tolerance: 1.0e-10}
stages:
  - name: compress
    duration: 1
    increments: 5
    displacements:
      - {group: bottom, uy: 0}
      - {group: corner, ux: 0}
      - {group: top, uy: -0.2}
    pressures:
      - {group: left, value: 5, start: 0}
      - {group: right, value: 5, start: 0}
output: {every: 1, log_iterations: true}
