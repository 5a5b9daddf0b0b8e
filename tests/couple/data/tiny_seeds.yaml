# The tiny scene with three distinct REVs (rev.seeds): point q gets seed 42 + q % 3; the REVs
# loaded at another time step than their preparation's (law.time_step_scale); the secant
# tangent (law.secant_tangent), applied where the responses are gathered, whatever the transport;
# and the reuse of evaluations with two chords (law.reuse, previous): a reused point is sent to
# the evaluators at the F of its last evaluation, and the chords are built from numbers every
# process holds, so every transport gives the same numbers.
geometry: {width: 0.05, height: 0.1, nx: 1, ny: 1}
rev:
  config: {n_grains: 60}
  seeds: [42, 43, 44]
sigma2: 100.0e3
loading: {axial_strain: 0.002, increments: 2}
law:
  inertial_number: 1.0e-2
  # Loaded at 1.5 x the preparation's time step: the request carries it (loading_time_step) to
  # femdem-rev and the REV servers, which must drive with it as the in-process run does.
  time_step_scale: 1.5
  tangent: elastic
  secant_tangent: on
  reuse: {along: 0.3, across: 0.1, previous: 1}
  relaxation: {unbalanced_tolerance: 0, kinetic_tolerance: 0, max_steps: 200}
newton: {strategy: full, residual_tolerance: 2.0e-2, max_iterations: 30}
threads: 2
