#!/bin/sh
# Tangent operator x Newton strategy on a FEMxDEM scene: increments reached, Newton iterations per
# increment, step cuts and run time, for every combination (docs/benchmarks.md).
#   bench/couple/tangent_newton.sh [SCENE] [OUT] [STRAIN]
# SCENE defaults to the quick paper case; STRAIN (optional) shortens the run (final eps11, with
# the increment count scaled to keep the scene's increment size). Needs build/bin/femdem.
set -eu
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
scene=${1:-$root/workflows/paper-biaxial/quick.yaml}
out=${2:-$root/bench/couple/out}
strain=${3:-}
bin=${BIN:-$root/build/bin}
threads=${THREADS:-2}
mkdir -p "$out"
csv="$out/tangent_newton.csv"
echo "tangent,strategy,outcome,eps11_reached,increments,newton_iterations,iterations_per_increment,cuts,wall_s,peak_q_over_s2" > "$csv"
for tangent in elastic condensed perturbation; do
  for strategy in full modified initial; do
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
    if "$bin/femdem" run --scene "$s" --out "$out/$name" --threads "$threads" > "$out/$name.log" 2>&1; then
      outcome=completed
    else
      outcome=failed
    fi
    /usr/bin/python3 - "$out/$name/history.csv" "$tangent" "$strategy" "$outcome" >> "$csv" <<'PY'
import csv, sys
path, tangent, strategy, outcome = sys.argv[1:5]
try:
    rows = list(csv.DictReader(open(path)))
except OSError:
    rows = []
rows = [r for r in rows if int(r["increment"]) > 0]
its = sum(int(r["newton_iterations"]) for r in rows)
cuts = sum(int(r["cuts"]) for r in rows)
eps = float(rows[-1]["eps11"]) if rows else 0.0
wall = float(rows[-1]["wall_s"]) if rows else 0.0
peak = max((float(r["q_over_s2"]) for r in rows), default=0.0)
n = len(rows)
print(f"{tangent},{strategy},{outcome},{eps:.5f},{n},{its},{its / max(n, 1):.2f},{cuts},{wall:.1f},{peak:.4f}")
PY
    tail -1 "$csv"
  done
done
echo "wrote $csv"
