# Deliberately invalid (unknown key 'materail'): fem-run must refuse it with exit status 1.
mesh:
  rectangle: {width: 1, height: 1, nx: 1, ny: 1}
materail:
  domain: {law: neo_hookean, young: 1, poisson: 0.3}
stages:
  - increments: 1
