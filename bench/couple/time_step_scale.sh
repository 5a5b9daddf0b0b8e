#!/bin/sh
# The REVs' loading time step (law.time_step_scale, docs/couple.md): the same FEM x DEM case with
# the REVs driven and relaxed at scale x the time step of their preparation.
#
#   sh bench/couple/time_step_scale.sh [OUT] [ROUNDS]
#
# 1. bench/couple/floor-2x4.yaml (2 x 4 Q8, 400-grain REVs, to 5 %) with paper.yaml's Newton line,
#    for each scale of SCALES (default "1 1.5 2"), ROUNDS interleaved rounds, 2 threads each:
#    OUT/scale.csv (one run_summary.py row per run) and each run's history.csv under OUT/.
# 2. With FROM=DIR (a run directory with a checkpoint, e.g. of the paper case after its peak):
#    the first two scales of FROM_SCALES (default "1 1.5") resumed from it at the same time, one
#    thread each, for FROM_SECONDS (default 900) of wall time, with FROM_SCENE (default
#    workflows/paper-biaxial/paper.yaml) and only the scale changed: OUT/from.csv, per increment.
#    Two one-thread runs side by side see the same machine, which two runs one after the other
#    on this VM do not.
# NEWTON='newton: {...}' replaces the Newton line of every scene (default: paper.yaml's).
# Evaluations and DEM steps are deterministic; wall times depend on the machine.
set -eu
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
out=${1:-$root/bench/couple/out-time-step}
rounds=${2:-1}
bin=${BIN:-$root/build/bin}
scales=${SCALES:-1 1.5 2}
rm -rf "$out" && mkdir -p "$out"
csv="$out/scale.csv"
echo "round,scene,time_step_scale,wall_s,increments,newton_iterations,at_floor,evaluations,dem_steps,peak_q_over_s2,final_eps11,final_q_over_s2" > "$csv"
paper=$root/workflows/paper-biaxial/paper.yaml
# NEWTON: another Newton line for every run (default: paper.yaml's).
newton=${NEWTON:-$(grep '^newton: ' "$paper")}
small=${SMALL:-$root/bench/couple/floor-2x4.yaml}
# A scene with law.time_step_scale set (the law block of these scenes starts with "law:").
with_scale() {
  sed -e "s/^newton: .*/$newton/" -e "s/^law:.*/law:\n  time_step_scale: $2/" "$1"
}
round=1
while [ "$round" -le "$rounds" ]; do
  for scale in $scales; do
    dir="$out/floor-2x4-dt$scale-$round"
    with_scale "$small" "$scale" > "$dir.yaml"
    sh "$here/timed_run.sh" "$bin" "$dir" "$csv" "$round,$(basename "$small" .yaml),$scale" --at-floor
  done
  round=$((round + 1))
done
if [ -n "${FROM:-}" ]; then
  scene=${FROM_SCENE:-$paper}
  set -- ${FROM_SCALES:-1 1.5}
  pair="$1 $2"
  for scale in $pair; do
    rm -rf "$out/from-dt$scale" && cp -r "$FROM" "$out/from-dt$scale"
    with_scale "$scene" "$scale" > "$out/from-dt$scale.yaml"
    timeout -s TERM "${FROM_SECONDS:-900}" "$bin/femdem" run --scene "$out/from-dt$scale.yaml" \
      --resume "$out/from-dt$scale" --scene-changed --threads 1 --quiet \
      > "$out/from-dt$scale.log" 2>&1 &
  done
  wait
  /usr/bin/python3 "$here/resumed_rows.py" "$out" "$FROM" time_step_scale from-dt $pair
fi
echo "wrote $csv"
