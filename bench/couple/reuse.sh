#!/bin/sh
# Reusing a point's evaluation (law.reuse, docs/couple.md "Reusing a point's evaluation"): the
# paper scene's settings with reuse off or at given along / across (/ previous) limits.
#
#   sh bench/couple/reuse.sh [OUT] [ROUNDS]
#
# For each scene of SCENES (default "paper-2pct") and each variant of VARIANTS (default
# "off 0.2:0.02 0.1:0.1"; ALONG:ACROSS, ALONG:ACROSS:PREVIOUS for two chords, or off), ROUNDS
# interleaved rounds, 2 threads each:
# OUT/reuse.csv (one run_summary.py row per run) and each run's history.csv and timing.csv under
# OUT/. The scenes are workflows/paper-biaxial/paper.yaml (its law and Newton settings) with
#   2x4-5pct    the 2 x 4 Q8 mesh (32 REVs), the weak element in cell (0, 1), to 5 % in 50
#               increments (about half a minute per run; its peak moves by ±3 % with any change
#               of the Newton iterates, too much to judge a change of the response by);
#   paper-2pct  the paper's own mesh to 2 % in 20 increments: the peak and the start of the
#               softening, 2-4 minutes per run;
#   paper       the whole paper case.
# Evaluations and DEM steps are deterministic; wall times depend on the machine.
set -eu
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
out=${1:-$root/bench/couple/out-reuse}
rounds=${2:-1}
bin=${BIN:-$root/build/bin}
scenes=${SCENES:-paper-2pct}
variants=${VARIANTS:-off 0.2:0.02 0.1:0.1}
paper=${PAPER:-$root/workflows/paper-biaxial/paper.yaml}
rm -rf "$out" && mkdir -p "$out"
csv="$out/reuse.csv"
echo "round,scene,reuse,wall_s,increments,newton_iterations,at_floor,evaluations,dem_steps,peak_q_over_s2,final_eps11,final_q_over_s2" > "$csv"
# paper.yaml as scene $1 with the reuse variant $2 (any reuse line of paper.yaml replaced).
scene() {
  edit=$(sh "$here/paper_scene_edit.sh" "$1" reuse.sh)
  if [ "$2" = off ]; then
    sed -e '/^  reuse:/d' -e "$edit" "$paper"
  else
    along=${2%%:*} rest=${2#*:}
    across=${rest%%:*} previous=
    [ "$rest" = "$across" ] || previous=", previous: ${rest#*:}"
    sed -e '/^  reuse:/d' -e "$edit" \
      -e "s/^law:.*/law:\n  reuse: {along: $along, across: $across$previous}/" "$paper"
  fi
}
round=1
while [ "$round" -le "$rounds" ]; do
  for s in $scenes; do
    for variant in $variants; do
      dir="$out/$s-$(echo "$variant" | tr : _)-$round"
      scene "$s" "$variant" > "$dir.yaml"
      sh "$here/timed_run.sh" "$bin" "$dir" "$csv" "$round,$s,$variant" --at-floor
    done
  done
  round=$((round + 1))
done
echo "wrote $csv"
