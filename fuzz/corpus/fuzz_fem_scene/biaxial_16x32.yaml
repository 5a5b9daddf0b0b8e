# Plane-strain biaxial test with the Drucker-Prager softening law, dimensionless (sigma2 = 1).
# Geometrically linear (kinematics: small): the lateral pressure acts on the reference sides.
# Imperfection: cells (0..1, 14..15) (the same 1/8 x 1/16 patch of the left edge as cell (0, 7) of the 8x16 mesh: the imperfection is mesh independent in size) has a 10 % lower cohesion.
mesh:
  rectangle: {width: 0.05, height: 0.1, nx: 16, ny: 32, element: Q8, weak_cells: [[0, 14], [1, 14], [0, 15], [1, 15]]}
kinematics: small
materials:
  domain: {law: drucker_prager, young: 500, poisson: 0.3, cohesion: 0.5, friction: 30,
           dilatancy: 5, softening_modulus: -1, residual_cohesion: 0.2}
  weak:   {law: drucker_prager, young: 500, poisson: 0.3, cohesion: 0.45, friction: 30,
           dilatancy: 5, softening_modulus: -1, residual_cohesion: 0.2}
solver: {strategy: full, residual_tolerance: 1.0e-8, max_iterations: 20}
stages:
  - name: confine
    increments: 2
    displacements:
      - {group: bottom, uy: 0}
      - {group: corner, ux: 0}
    pressures:
      - {group: left, value: 1, start: 0}
      - {group: right, value: 1, start: 0}
      - {group: top, value: 1, start: 0}
  - name: compress
    duration: 1
    increments: 100
    displacements:
      - {group: bottom, uy: 0}
      - {group: corner, ux: 0}
      - {group: top, uy: -0.01}
    pressures:
      - {group: left, value: 1}
      - {group: right, value: 1}
output: {every: 1}
