# The paper case (workflows/paper-biaxial/paper.yaml: 8 x 16 Q8, 512 REVs of 400 grains, the weak
# element) cut to its first two increments (0.2 % axial strain), for the placement benchmark at
# the paper's size: bench/couple/scaling.sh bench/couple/paper-short.yaml OUT 2 (docs/benchmarks.md).
# Only the loading line differs from paper.yaml as it was when measured (tangent: condensed;
# paper.yaml now uses elastic, docs/benchmarks.md).
geometry: {width: 0.05, height: 0.1, nx: 8, ny: 16}
rev:
  config: {n_grains: 400, seed: 1}
sigma2: 100.0e3          # Pa
loading: {axial_strain: 0.002, increments: 2}
law:
  inertial_number: 1.0e-3
  tangent: condensed     # 4.5x fewer Newton iterations than elastic on this case (docs/couple.md)
  # max_steps 400 from increment 121 on, as the diagnosis of the divergence at 1.876 % advised
  # (the band's REVs did not settle within 200); alone it did not get past 1.876 %, the line
  # search below did.
  relaxation: {unbalanced_tolerance: 0, kinetic_tolerance: 0, max_steps: 400, per_deform_step: 0.3}
# Newton: the tolerance must sit above the REVs' relaxation noise in P(F) (docs/couple.md, the
# rule tying the two). Before the peak 2e-2 is above it; after the peak the 400-grain REVs in
# the band leave |R|/ref at 2e-2 .. 4e-2 whatever the step (measured: femdem run with
# log_iterations), so the tolerance is 4e-2, and the cycling policy accepts an attempt that
# stops decreasing for 4 iterations at |R|/ref <= 8e-2 (counted in history.csv) instead of
# cutting the step to nothing. Line search on: at 1.876 % Newton diverged from its first
# correction even at steps of 1e-6 of the nominal one (the band's REVs), and the halved
# correction passes. (The run in out-paper/: increments 1-20 under displacement control with
# 2e-2 / 5e-2, 21-100 with lateral path following, 101-120 with 4e-2 / 8e-2 and line search off
# and max_steps 200, from 121 as here.)
newton: {strategy: full, residual_tolerance: 4.0e-2, max_iterations: 30, stall_iterations: 4, stall_accept: 8.0e-2, line_search: true}
# Path following (docs/couple.md) is off: with the lateral control (increments 21-100 of the
# run in out-paper/) the increments after the peak were small in the top's displacement (the
# specimen widened at an almost fixed top, tau went back 4 times by < 1e-4 relative), 0.016 %
# of axial strain per minute; displacement control with the tolerance above went on from there.
# path_following: {control: lateral, max_growth: 4}
imperfection: {cells: [[0, 5]], p_star: 0.5}
