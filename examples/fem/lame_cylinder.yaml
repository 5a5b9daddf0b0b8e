# Plane-strain Lame thick cylinder (a = 1, b = 2, E = 1000, nu = 0.3, p = 1), quarter model.
mesh:
  file: lame_cylinder.geo
kinematics: small
materials:
  domain: {law: linear_elastic, young: 1000, poisson: 0.3}
stages:
  - name: pressurize
    increments: 1
    displacements:
      - {group: x_axis, uy: 0}
      - {group: y_axis, ux: 0}
    pressures:
      - {group: inner, value: 1}
