#!/bin/sh
# Tangent operator x Newton strategy on a FEMxDEM scene: increments reached, Newton iterations per
# increment, step cuts and run time, for every combination (docs/benchmarks.md).
#   bench/couple/tangent_newton.sh [SCENE] [OUT] [STRAIN]
# SCENE defaults to the quick paper case; STRAIN (optional) shortens the run (final eps11, with
# the increment count scaled to keep the scene's increment size). Needs build/bin/femdem.
# TIMEOUT (seconds, optional) stops a run that takes longer (SIGTERM: femdem checkpoints and
# exits; outcome "timed out", the columns are those of the increments it finished). The split
# columns are the sums over the increments of OUT/<tangent>-<strategy>/timing.csv: REV calls
# (rev_s; of it the thread seconds in the DEM and in the tangent), FEM and I/O; process_s is the
# whole femdem process (REV preparation, the unfinished increment of a timed-out run).
# RESUME=<run folder> compares the combinations from the latest checkpoint of that run instead
# of from the start (e.g. after the peak): each combination continues a copy of the folder
# (femdem run --resume --scene-changed, the scene's tangent and strategy replaced), and the
# columns count only the increments after the checkpoint (wall_s: their seconds).
set -eu
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
scene=${1:-$root/workflows/paper-biaxial/quick.yaml}
out=${2:-$root/bench/couple/out}
strain=${3:-}
bin=${BIN:-$root/build/bin}
threads=${THREADS:-2}
timeout=${TIMEOUT:-}
resume=${RESUME:-}
mkdir -p "$out"
csv="$out/tangent_newton.csv"
echo "tangent,strategy,outcome,eps11_reached,increments,newton_iterations,iterations_per_increment,cuts,wall_s,peak_q_over_s2,rev_s,dem_thread_s,tangent_thread_s,fem_s,io_s,eps11_start,process_s" > "$csv"
for tangent in ${TANGENTS:-elastic condensed perturbation}; do
  for strategy in ${STRATEGIES:-full modified initial}; do
    name="$tangent-$strategy"
    s="$out/$name.yaml"
    sed -e "s/tangent: [a-z]*/tangent: $tangent/" -e "s/strategy: [a-z]*/strategy: $strategy/" "$scene" > "$s"
    if [ -n "$strain" ]; then
      python3 - "$s" "$strain" <<'PY'
import re, sys
path, strain = sys.argv[1], float(sys.argv[2])
text = open(path).read()
m = re.search(r"axial_strain: *([0-9.eE+-]+), *increments: *([0-9]+)", text)
eps, n = float(m.group(1)), int(m.group(2))
n_new = max(1, round(n * strain / eps))
text = text[:m.start()] + f"axial_strain: {strain}, increments: {n_new}" + text[m.end():]
open(path, "w").write(text)
PY
    fi
    # Scenes are relative to their folder: copy beside the original when it names files.
    status=0
    start_increment=0
    if [ -n "$resume" ]; then
      rm -rf "$out/$name" && cp -r "$resume" "$out/$name"
      start_increment=$(sed -n 's/^increment = //p' "$out/$name/checkpoints/manifest.txt")
      where="--resume $out/$name --scene-changed"
    else
      where="--out $out/$name"
    fi
    started=$(date +%s.%N)
    # shellcheck disable=SC2086  # $where is two or three words on purpose
    if [ -n "$timeout" ]; then
      timeout -s TERM "$timeout" "$bin/femdem" run --scene "$s" $where \
        --threads "$threads" > "$out/$name.log" 2>&1 || status=$?
    else
      "$bin/femdem" run --scene "$s" $where --threads "$threads" \
        > "$out/$name.log" 2>&1 || status=$?
    fi
    process_s=$(awk "BEGIN { printf \"%.1f\", $(date +%s.%N) - $started }")
    case $status in
      0) outcome=completed ;;
      124|143) outcome="timed out" ;;
      *) outcome=failed ;;
    esac
    /usr/bin/python3 - "$out/$name/history.csv" "$tangent" "$strategy" "$outcome" \
      "$start_increment" "$process_s" >> "$csv" <<'PY'
import csv, sys
path, tangent, strategy, outcome, start, process_s = sys.argv[1:7]
try:
    rows = list(csv.DictReader(open(path)))
except OSError:
    rows = []
start = int(start)
before = [r for r in rows if int(r["increment"]) == start]
clock0 = float(before[0]["wall_s"]) if before and start > 0 else 0.0
eps0 = float(before[0]["eps11"]) if before else 0.0
rows = [r for r in rows if int(r["increment"]) > start]
its = sum(int(r["newton_iterations"]) for r in rows)
cuts = sum(int(r["cuts"]) for r in rows)
eps = float(rows[-1]["eps11"]) if rows else 0.0
wall = float(rows[-1]["wall_s"]) - clock0 if rows else 0.0
peak = max((float(r["q_over_s2"]) for r in rows), default=0.0)
n = len(rows)
try:
    timing = [r for r in csv.DictReader(open(path.replace("history.csv", "timing.csv")))
              if int(r["increment"]) > start]
except OSError:
    timing = []
split = [sum(float(r[k]) for r in timing)
         for k in ("rev_s", "dem_thread_s", "tangent_thread_s", "fem_s", "io_s")]
print(f"{tangent},{strategy},{outcome},{eps:.5f},{n},{its},{its / max(n, 1):.2f},{cuts},{wall:.1f},"
      f"{peak:.4f}," + ",".join(f"{x:.2f}" for x in split) + f",{eps0:.5f},{process_s}")
PY
    tail -1 "$csv"
  done
done
echo "wrote $csv"
