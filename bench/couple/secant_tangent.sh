#!/bin/sh
# The secant tangent (law.secant_tangent, docs/couple.md "The secant tangent"): the paper scene's
# settings with the secant off, on, or on until the peak.
#
#   sh bench/couple/secant_tangent.sh [OUT] [ROUNDS]
#
# 1. For each scene of SCENES (default "2x4-5pct paper-2pct") and each mode of MODES (default
#    "off before_peak on"), ROUNDS interleaved rounds, 2 threads each: OUT/secant.csv (one
#    run_summary.py row per run) and each run's history.csv under OUT/. The scenes are
#    workflows/paper-biaxial/paper.yaml (its law and Newton settings) with
#      2x4-5pct    the 2 x 4 Q8 mesh (32 REVs), the weak element in cell (0, 1), to 5 % in 50
#                  increments: through the peak into the softening in about half a minute;
#      paper-2pct  the paper's own mesh to 2 % in 20 increments: the peak and the start of the
#                  softening, about 4 minutes per run;
#      paper       the whole paper case (about 13 minutes per run with paper.yaml's reuse).
# 2. With FROM=DIR (a run directory with a checkpoint, e.g. of the paper case after its peak):
#    the first two modes of FROM_MODES (default "off on") resumed from it at the same time, one
#    thread each, for FROM_SECONDS (default 600) of wall time, with paper.yaml and only the mode
#    changed: OUT/from.csv, per increment. (Two one-thread runs side by side see the same
#    machine, which two runs one after the other on this VM do not.)
# Evaluations and DEM steps are deterministic; wall times depend on the machine.
set -eu
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
out=${1:-$root/bench/couple/out-secant}
rounds=${2:-1}
bin=${BIN:-$root/build/bin}
scenes=${SCENES:-2x4-5pct paper-2pct}
modes=${MODES:-off before_peak on}
paper=${PAPER:-$root/workflows/paper-biaxial/paper.yaml}
rm -rf "$out" && mkdir -p "$out"
csv="$out/secant.csv"
echo "round,scene,secant_tangent,wall_s,increments,newton_iterations,at_floor,evaluations,dem_steps,peak_q_over_s2,final_eps11,final_q_over_s2" > "$csv"
# paper.yaml as scene $1 with law.secant_tangent $2 (any secant line of paper.yaml replaced).
scene() {
  edit=$(sh "$here/paper_scene_edit.sh" "$1" secant_tangent.sh)
  sed -e '/^  secant_tangent:/d' -e "$edit" -e "s/^law:.*/law:\n  secant_tangent: $2/" "$paper"
}
round=1
while [ "$round" -le "$rounds" ]; do
  for s in $scenes; do
    for mode in $modes; do
      dir="$out/$s-$mode-$round"
      scene "$s" "$mode" > "$dir.yaml"
      sh "$here/timed_run.sh" "$bin" "$dir" "$csv" "$round,$s,$mode" --at-floor
    done
  done
  round=$((round + 1))
done
if [ -n "${FROM:-}" ]; then
  set -- ${FROM_MODES:-off on}
  pair="$1 $2"
  for mode in $pair; do
    rm -rf "$out/from-$mode" && cp -r "$FROM" "$out/from-$mode"
    scene paper "$mode" > "$out/from-$mode.yaml"
    timeout -s TERM "${FROM_SECONDS:-600}" "$bin/femdem" run --scene "$out/from-$mode.yaml" \
      --resume "$out/from-$mode" --scene-changed --threads 1 --quiet \
      > "$out/from-$mode.log" 2>&1 &
  done
  wait
  /usr/bin/python3 "$here/resumed_rows.py" "$out" "$FROM" secant_tangent from- $pair
fi
echo "wrote $csv"
