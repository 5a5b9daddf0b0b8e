#!/bin/sh
# The line-search floor (newton.line_search_floor) and Anderson acceleration
# (newton.anderson_depth) against the plain line search, in turn, ROUNDS times
# (docs/benchmarks.md, "Newton at the noise floor"):
#   * floor-2x4: bench/couple/floor-2x4.yaml (32 REVs of 400 grains, to 5 %, through the peak
#     into the softening): plain, floor 0.08, floor 0.08 + Anderson depth 4;
#   * paper-1pct: workflows/paper-biaxial/paper.yaml to 1 % in 10 increments (512 REVs, the
#     peak at ≈ 0.9 %): plain, floor 0.08.
# Each variant is the scene with the newton keys replaced (the scene's own line is ignored).
# Writes OUT/floor.csv: the wall seconds, increments, Newton iterations, REV evaluations
# (timing.csv: every iterate and line-search trial) and DEM steps, peak and final q/σ2.
#   [AFTER_PEAK=540] bench/couple/line_search_floor.sh [OUT] [ROUNDS]
# SMALL= and PAPER= replace the two scenes (the CI smoke test runs a tiny scene for both).
set -eu
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
out=${1:-$root/bench/couple/out-floor}
rounds=${2:-1}
bin=${BIN:-$root/build/bin}
rm -rf "$out" && mkdir -p "$out"
csv="$out/floor.csv"
echo "round,scene,variant,wall_s,increments,newton_iterations,evaluations,dem_steps,peak_q_over_s2,final_eps11,final_q_over_s2" > "$csv"
newton="strategy: full, residual_tolerance: 4.0e-2, max_iterations: 30, stall_iterations: 4, stall_accept: 0.12, line_search: true"
variant() {  # round scene-name scene-file variant-name extra-newton-keys [sed for loading]
  round=$1 name=$2 file=$3 label=$4 extra=$5 loading=${6:-}
  dir="$out/$name-$label-$round"
  mkdir -p "$dir"
  sed -e "s/^newton: .*/newton: {$newton$extra}/" ${loading:+-e "$loading"} "$file" > "$dir.yaml"
  sh "$here/timed_run.sh" "$bin" "$dir" "$csv" "$round,$name,$label"
}
small=${SMALL:-$root/bench/couple/floor-2x4.yaml}
paper=${PAPER:-$root/workflows/paper-biaxial/paper.yaml}
to1=s/axial_strain:\ 0.1,\ increments:\ 100/axial_strain:\ 0.01,\ increments:\ 10/
round=1
while [ "$round" -le "$rounds" ]; do
  variant $round floor-2x4 "$small" plain ""
  variant $round floor-2x4 "$small" floor ", line_search_floor: 0.08"
  variant $round floor-2x4 "$small" floor-anderson ", line_search_floor: 0.08, anderson_depth: 4"
  variant $round paper-1pct "$paper" plain "" "$to1"
  variant $round paper-1pct "$paper" floor ", line_search_floor: 0.08" "$to1"
  round=$((round + 1))
done
# After the peak on the paper case (AFTER_PEAK=SECONDS, off by default: ≈ 20 min): the paper
# scene from the start until SIGTERM after BASE_SECONDS (200: ≈ 1.1 %, past the peak at 0.9 %),
# then two copies resumed from that checkpoint for SECONDS each, plain and with the floor.
# Writes OUT/after-peak.csv, one row per increment after the checkpoint.
if [ -n "${AFTER_PEAK:-}" ]; then
  base="$out/after-peak-base"
  timeout -s TERM "${BASE_SECONDS:-200}" "$bin/femdem" run --scene "$paper" --out "$base" \
    --threads 2 --quiet > "$base.log" 2>&1 || true
  sed -e "s/^newton: .*/newton: {$newton, line_search_floor: 0.08}/" "$paper" > "$out/after-peak-floor.yaml"
  sed -e "s/^newton: .*/newton: {$newton}/" "$paper" > "$out/after-peak-plain.yaml"
  for label in plain floor; do
    rm -rf "$out/after-peak-$label" && cp -r "$base" "$out/after-peak-$label"
    timeout -s TERM "$AFTER_PEAK" "$bin/femdem" run --scene "$out/after-peak-$label.yaml" \
      --resume "$out/after-peak-$label" --scene-changed --threads 2 --quiet \
      > "$out/after-peak-$label.log" 2>&1 || true
  done
  /usr/bin/python3 - "$out" <<'PY'
import csv, sys
out = sys.argv[1]
start = len(list(csv.DictReader(open(out + "/after-peak-base/history.csv")))) - 1
with open(out + "/after-peak.csv", "w") as f:
    f.write("variant,increment,eps11,q_over_s2,newton_iterations,accepted_at_floor,increment_s,evaluations,dem_steps\n")
    for label in ("plain", "floor"):
        d = out + "/after-peak-" + label
        h = {r["increment"]: r for r in csv.DictReader(open(d + "/history.csv"))}
        for t in csv.DictReader(open(d + "/timing.csv")):
            if int(t["increment"]) <= start: continue
            r = h[t["increment"]]
            f.write(",".join([label, t["increment"], r["eps11"], r["q_over_s2"], r["newton_iterations"],
                              r["accepted_at_floor"], t["increment_s"], t["evaluations"], t["dem_steps"]]) + "\n")
print("after the peak: from increment %d; wrote %s/after-peak.csv" % (start, out))
PY
fi
echo "wrote $csv"
