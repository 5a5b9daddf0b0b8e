# Cook's membrane, plane strain, E = 1, nu = 1/3, total shear load 1 on the right edge.
mesh:
  file: cook_membrane.geo
kinematics: small
materials:
  membrane: {law: linear_elastic, young: 1.0, poisson: 0.3333333333333333}
stages:
  - name: load
    increments: 1
    displacements:
      - {group: clamped, ux: 0, uy: 0}
    tractions:
      - {group: loaded, tx: 0, ty: 0.0625}
