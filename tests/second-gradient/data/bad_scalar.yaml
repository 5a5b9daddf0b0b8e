# A 2 x 4 Q8 elastic block in simple compression with the second-gradient element.
mesh:
  rectangle: {width: 1, height: 2, nx: 2, ny: 4, element: Q8}
kinematics: small
materials:
  domain: {law: linear_elastic, young: 100, poisson: 0.3}
regularization: second_gradient
stages:
  - name: compress
    increments: 2
    displacements:
      - {group: bottom, uy: 0}
      - {group: corner, ux: 0}
      - {group: top, uy: -0.01}
    # v21 = du_y/dx held at 0 on the bottom (the bottom cannot rotate in the second-gradient
    # sense); components are 2 i + j of v_ij.
    node_fields:
      - {group: bottom, component: 2, total: 0}
