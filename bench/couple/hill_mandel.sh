#!/bin/sh
# Hill-Mandel on the whole FEM x DEM model (docs/couple.md §2b): how the gap between the macro
# work and the REVs' work falls with the REVs' inertial number I and the increment size, on the
# quick paper case (workflows/paper-biaxial/quick.yaml: 2 x 4 Q8, 32 REVs of 80 grains) to 2 %.
#
#   sh bench/couple/hill_mandel.sh [OUT]
#
# VARIANTS (default "1.0e-3:8 5.0e-4:8 2.5e-4:8 1.0e-3:16 2.5e-4:16") lists I:INCREMENTS, the
# nominal increments to 2 %. One run each, 2 threads: OUT/hill_mandel.csv (one
# hill_mandel_summary.py row per run) and each run's history.csv under OUT/. About 4 minutes on
# the 2-vCPU VM. Everything but wall_s is deterministic.
set -eu
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
out=${1:-$root/bench/couple/out-hill-mandel}
bin=${BIN:-$root/build/bin}
variants=${VARIANTS:-1.0e-3:8 5.0e-4:8 2.5e-4:8 1.0e-3:16 2.5e-4:16}
quick=$root/workflows/paper-biaxial/quick.yaml
python=${PYTHON:-python3}
rm -rf "$out" && mkdir -p "$out"
csv="$out/hill_mandel.csv"
"$python" "$here/hill_mandel_summary.py" --header > "$csv"
for variant in $variants; do
  inertial=${variant%%:*} increments=${variant#*:}
  dir="$out/I$inertial-n$increments"
  sed -e "s/^loading:.*/loading: {axial_strain: 0.02, increments: $increments}/" \
    -e "s/^  inertial_number:.*/  inertial_number: $inertial/" "$quick" > "$dir.yaml"
  grep -q "inertial_number: $inertial" "$dir.yaml" || { echo "no inertial_number line in $quick" >&2; exit 1; }
  start=$("$python" -c 'import time; print(time.time())')
  "$bin/femdem" run --scene "$dir.yaml" --out "$dir" --threads 2 > "$dir.log" 2>&1
  "$python" "$here/hill_mandel_summary.py" "$dir/history.csv" "$inertial" "$increments" \
    "$start" >> "$csv"
done
echo "wrote $csv"
