# The paper's case (docs/couple.md): 8 x 16 = 128 Q8 elements, 4 Gauss points each = 512 REVs of 400
# disks, 10 % axial strain in 100 increments. The same REV everywhere; localization is seeded
# deterministically by one weakened element (cell column 0, row 5: element id 41) whose REV has
# the reduced cohesion p* = 0.5, re-equilibrated at sigma2.
geometry: {width: 0.05, height: 0.1, nx: 8, ny: 16}
rev:
  config: {n_grains: 400, seed: 1}
sigma2: 100.0e3          # Pa
loading: {axial_strain: 0.1, increments: 100}
law:
  inertial_number: 1.0e-3
  # elastic / full Newton: the fastest tangent x strategy on this case (docs/benchmarks.md,
  # bench/couple/tangent_newton.sh): to 1 % 147 s against 193 s for condensed / full (whose
  # sparse LU per point and iteration costs more than the iterations it saves), and after the
  # peak, from the checkpoint of increment 209 (2.81 %), +0.45 % of axial strain in 300 s
  # against +0.03 % (the condensed tangent's steps stay at 5e-5 of strain). Increments 1-209 of
  # out-paper/ ran with condensed.
  tangent: elastic
  # max_steps 400 from increment 121 on, as the diagnosis of the divergence at 1.876 % advised
  # (the band's REVs did not settle within 200); alone it did not get past 1.876 %, the line
  # search below did.
  relaxation: {unbalanced_tolerance: 0, kinetic_tolerance: 0, max_steps: 400, per_deform_step: 0.3}
  # The REVs are loaded at 1.5 x the time step of their preparation (14 Dec 2026; docs/couple.md
  # "The loading time step", docs/benchmarks.md "The REVs' loading time step"): 0.58 of the DEM
  # steps on 2 x 4 Q8 / 400-grain REVs to 5 % with the peak 0.9 % lower (seed scatter 2.7 %);
  # 2 lost the gain in Newton iterations and raised the peak 3.4 %.
  time_step_scale: 1.5
  # secant_tangent is off (14 Dec 2026, docs/benchmarks.md "The secant tangent"): before_peak
  # took 0.82 of the DEM steps to 1 % but 1.05 times them over the whole case (4.03e8), the
  # softening branch after it costing more; on after the peak costs 1.22 times per 0.1 %.
  # Reuse of a point's evaluation within an increment (15 Dec 2026, docs/couple.md "Reusing a
  # point's evaluation", docs/benchmarks.md): the whole case in 1040 s against 1890 s (2.11e8
  # DEM steps against 3.83e8), peak 1.895 against 1.904, the curve on the other's. 0.3 / 0.03
  # took 1015 s but moved the peak to 1.861; 0.1 across raised it 5.6 %.
  # Two chords (15 Dec 2026, docs/couple.md "Two chords", docs/benchmarks.md "Two chords"): a
  # point's change since its evaluation before the last follows that chord, so only the rest is
  # held to `across`, which can then be 0.05. previous 0.5 (extrapolating the last change by up
  # to half of it): the whole case in 749 s (1.52e8 DEM steps against one chord's 2.11e8), peak
  # 1.932, the curve before the peak within 0.04 of the run without reuse from 0.2 %. previous 1
  # took 586 s (1.08e8) but ran 0.1 above that curve at 0.4-0.6 % (in two runs): extrapolating by
  # a whole chord overshoots a response that bends over.
  reuse: {along: 0.2, across: 0.05, previous: 0.5}
# Newton: the tolerance must sit above the REVs' relaxation noise in P(F) (docs/couple.md, the
# rule tying the two). Before the peak 2e-2 is above it; after the peak the 400-grain REVs in
# the band leave |R|/ref at 2e-2 .. 4e-2 whatever the step (measured: femdem run with
# log_iterations), so the tolerance is 4e-2, and the cycling policy accepts an attempt that
# stops decreasing for 4 iterations at |R|/ref <= 8e-2 (history.csv: accepted_at_floor) instead of
# cutting the step to nothing. Line search on: at 1.876 % Newton diverged from its first
# correction even at steps of 1e-6 of the nominal one (the band's REVs), and the halved
# correction passes. (The run in out-paper/: increments 1-20 under displacement control with
# 2e-2 / 5e-2, 21-100 with lateral path following, 101-120 with 4e-2 / 8e-2 and line search off
# and max_steps 200, from 121 as here.)
# stall_accept 0.12 from increment 417 (eps11 = 6.83 %) on: there five band REVs had lost their
# contact network (coordination 0.2 .. 2, diagnosis.txt) and |R|/ref stayed at 0.082 .. 0.084
# at every step down to 1.5e-6 of the nominal one; increments 357-416 ran with 8e-2.
# line_search_floor 0.08 (14 Dec 2026, after the recorded run): a line-search trial at |R|/ref
# <= 0.08 is taken without halving; from the checkpoint at 1.1 % to 2.0 % 335 s against 513 s,
# 99 REV evaluations against 150, q/sigma2 at 2.0 % 1.5803 against 1.5813; from 2.4 % to 2.8 %
# the same time per increment; before the peak no trial is halved and nothing changes
# (docs/benchmarks.md, "Newton at the noise floor").
# stall_iterations_at_floor 2 (14 Dec 2026): after an increment accepted at the floor the next
# one is accepted there after 2 iterations without decrease instead of 4; from the checkpoint at
# 2.4 % 1.9 times the pace in strain (12 increments to 3.35 % against 5 to 2.9 % in 900 s), half
# the DEM steps per 0.1 %, q/sigma2 within the other settings' spread; no increment is at the
# floor before 1.7 %, so nothing changes before (stall_iterations 2 throughout would lower the
# peak by 1.4 %).
# stall_iterations_at_floor 1 (14 Dec 2026, with the loading time step above): the whole case in
# 1890 s against 2408 s with 2 (0.78; 3.83e8 against 4.84e8 DEM steps), the peak identical, the
# softening branch within the spread of the other settings; more cuts (48 against 3: an attempt
# whose first non-decreasing iterate is above stall_accept is cut at once). On 2 x 4 Q8 to 5 %
# 0.76 of the DEM steps (docs/benchmarks.md, "The REVs' loading time step").
newton: {strategy: full, residual_tolerance: 4.0e-2, max_iterations: 30, stall_iterations: 4, stall_accept: 0.12, line_search: true, line_search_floor: 0.08, stall_iterations_at_floor: 1}
# Path following (docs/couple.md) is off: with the lateral control (increments 21-100 of the
# run in out-paper/) the increments after the peak were small in the top's displacement (the
# specimen widened at an almost fixed top, tau went back 4 times by < 1e-4 relative), 0.016 %
# of axial strain per minute; displacement control with the tolerance above went on from there.
# path_following: {control: lateral, max_growth: 4}
imperfection: {cells: [[0, 5]], p_star: 0.5}
