# A tiny softening biaxial test (Drucker-Prager, one weak cell, few Newton iterations allowed so
# that the step is cut and grown again): fem-run's kill-and-resume test, a second each.
mesh:
  rectangle: {width: 0.05, height: 0.1, nx: 2, ny: 4, element: Q8, weak_cells: [[0, 1]]}
kinematics: small
materials:
  domain: {law: drucker_prager, young: 500, poisson: 0.3, cohesion: 0.5, friction: 30,
           dilatancy: 5, softening_modulus: -2, residual_cohesion: 0.2}
  weak:   {law: drucker_prager, young: 500, poisson: 0.3, cohesion: 0.4, friction: 30,
           dilatancy: 5, softening_modulus: -2, residual_cohesion: 0.2}
solver: {strategy: full, residual_tolerance: 1.0e-8, max_iterations: 5, easy_iterations: 2}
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
    increments: 12
    displacements:
      - {group: bottom, uy: 0}
      - {group: corner, ux: 0}
      - {group: top, uy: -0.006}
    pressures:
      - {group: left, value: 1}
      - {group: right, value: 1}
output: {every: 1}
