#!/bin/sh
# newton.stall_iterations_at_floor (docs/benchmarks.md, "Newton at the noise floor"): the cycling
# window of an increment that follows one accepted at the noise floor, 2 against the scene's 4.
#   * floor-2x4: bench/couple/floor-2x4.yaml (32 REVs of 400 grains, to 5 %, through the peak
#     into the softening), the newton keys of paper.yaml, ROUNDS times in turn: "floor" (window
#     4 throughout) and "floor-quick" (window 2 after an increment at the floor).
#   * FROM=DIR (off by default): a run directory of the paper scene with a checkpoint after the
#     peak (e.g. `make -C workflows/paper-biaxial paper` stopped by Ctrl-C or SIGTERM); two copies
#     resumed at once with one thread each (the same machine conditions for both), FROM_SECONDS
#     (900) each, the two variants. Writes OUT/from.csv, one row per increment after the
#     checkpoint. FROM_SCENE= names the run's scene (default paper.yaml); its newton line is
#     replaced as above.
# Writes OUT/stall.csv: the wall seconds, increments, Newton iterations, increments accepted at
# the floor, REV evaluations and DEM steps (timing.csv), peak and final q/σ2.
#   [FROM=DIR [FROM_SECONDS=900]] bench/couple/stall_at_floor.sh [OUT] [ROUNDS]
# SMALL= replaces the 2 x 4 scene.
set -eu
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
out=${1:-$root/bench/couple/out-stall}
rounds=${2:-1}
bin=${BIN:-$root/build/bin}
rm -rf "$out" && mkdir -p "$out"
csv="$out/stall.csv"
echo "round,scene,variant,wall_s,increments,newton_iterations,at_floor,evaluations,dem_steps,peak_q_over_s2,final_eps11,final_q_over_s2" > "$csv"
# paper.yaml's keys (repeated so that the comparison stays the same when paper.yaml changes).
newton="strategy: full, residual_tolerance: 4.0e-2, max_iterations: 30, stall_iterations: 4, stall_accept: 0.12, line_search: true, line_search_floor: 0.08"
quick=", stall_iterations_at_floor: 2"
small=${SMALL:-$root/bench/couple/floor-2x4.yaml}
round=1
while [ "$round" -le "$rounds" ]; do
  for label in floor floor-quick; do
    extra=""
    [ "$label" = floor-quick ] && extra=$quick
    dir="$out/floor-2x4-$label-$round"
    sed -e "s/^newton: .*/newton: {$newton$extra}/" "$small" > "$dir.yaml"
    sh "$here/timed_run.sh" "$bin" "$dir" "$csv" "$round,floor-2x4,$label" --at-floor
  done
  round=$((round + 1))
done
if [ -n "${FROM:-}" ]; then
  scene=${FROM_SCENE:-$root/workflows/paper-biaxial/paper.yaml}
  for label in floor floor-quick; do
    extra=""
    [ "$label" = floor-quick ] && extra=$quick
    rm -rf "$out/from-$label" && cp -r "$FROM" "$out/from-$label"
    sed -e "s/^newton: .*/newton: {$newton$extra}/" "$scene" > "$out/from-$label.yaml"
    timeout -s TERM "${FROM_SECONDS:-900}" "$bin/femdem" run --scene "$out/from-$label.yaml" \
      --resume "$out/from-$label" --scene-changed --threads 1 --quiet \
      > "$out/from-$label.log" 2>&1 &
  done
  wait
  /usr/bin/python3 "$here/resumed_rows.py" "$out" "$FROM" variant from- floor floor-quick
fi
echo "wrote $csv"
