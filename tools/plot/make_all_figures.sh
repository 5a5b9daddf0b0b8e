#!/usr/bin/env bash
# Regenerate every figure committed under docs/img/ (docs/plots.md, "All figures"):
#   rev-fig2-reference.png, rev-fig2-final.png, rev-fig3.png, rev-micro.png
#                                   make-rev-figures (REV Figs. 2 and 3; 400 grains, 3 seeds)
#   fem-softening-curves.png, fem-softening-maps.png
#                                   workflows/fem-softening (Drucker-Prager biaxial study)
#   fem-fig6-strain-map.png         fem-plot-map on the 16x32 softening run at eps11 = 3 %
#   femdem-quick-fig5.png, femdem-quick-fig7.png, femdem-quick-fig6.png, femdem-quick-fig2-band.png
#                                   workflows/paper-biaxial quick case (FEMxDEM Figs. 5, 7, 6
#                                   and the REV of the band's Gauss point as Fig. 2)
#   femdem-quick-newton.png         plot-newton on the quick case's debug log
#   rev-error-vs-time.png           workflows/rev-study (its own figure)
#   study-error-vs-time.png         plot-error-time on the same study's runs.csv
# usage: make_all_figures.sh BUILD_DIR [IMG_DIR]      (IMG_DIR default: docs/img of the tree)
# environment: QUICK=1 uses the small variants (REV figures on 200 grains, one seed, 2 %;
#   rev-study quick) for a check in minutes; the committed figures are the full ones
#   (about 25 minutes on 2 cores). THREADS (default 2) for femdem run.
set -euo pipefail
prog=make-all-figures
# A failed step names itself (its own message, if any, is printed above this line).
trap 'echo "$prog: failed (exit $?): $BASH_COMMAND" >&2' ERR
if [[ $# -lt 1 || $# -gt 2 ]]; then
  echo "usage: $prog BUILD_DIR [IMG_DIR]" >&2
  exit 2
fi
if [[ ! -d $1 || ! -f $1/CMakeCache.txt ]]; then
  echo "$prog: $1: not a build folder (expected a configured and built femdem build folder)" >&2
  exit 1
fi
build=$(cd "$1" && pwd)
bin=$build/bin
# The source tree: this script lives in tools/plot/ (or is the build's copy in bin/: then the
# tree is found from the CMake cache).
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
if [[ -f $here/../../workflows/paper-biaxial/quick.yaml ]]; then
  root=$(cd "$here/../.." && pwd)
else
  root=$(sed -n 's/^femdem_SOURCE_DIR:STATIC=//p' "$build/CMakeCache.txt")
fi
img=${2:-$root/docs/img}
if ! mkdir -p "$img" 2> /dev/null || [[ ! -w $img ]]; then
  echo "$prog: $img: cannot create or write the folder (expected a writable IMG_DIR)" >&2
  exit 1
fi
img=$(cd "$img" && pwd)
python=${PYTHON:-/usr/bin/python3}
threads=${THREADS:-2}
for tool in dem-pack dem-run fem-run femdem dem-draw rev-plot-biaxial make-rev-figures \
            fem-plot-map plot-newton plot-error-time; do
  if [[ ! -x $bin/$tool ]]; then
    echo "$prog: $bin/$tool: missing (configure and build first: cmake --build $build)" >&2
    exit 1
  fi
done
step() { echo "== $*"; }

step "REV figures (Figs. 2, 3)"
if [[ ${QUICK:-0} == 1 ]]; then
  N_GRAINS=200 SEEDS=1 STRAIN=0.02 "$bin/make-rev-figures" "$build" "$img"
else
  "$bin/make-rev-figures" "$build" "$img"
fi

step "FEM softening study and Fig. 6 (deformed mesh, strain invariant at 3 %)"
soft_out=$build/figures/fem-softening
make -C "$root/workflows/fem-softening" figures BUILD="$build" OUT="$soft_out" IMG="$img"
"$bin/fem-plot-map" --results "$soft_out/16x32/results.h5" --eps11 0.03 \
  --out "$img/fem-fig6-strain-map.png" \
  --title 'FEM, Drucker-Prager softening, 16x32 Q8: $\varepsilon_{11}$ = 3 %'

step "FEMxDEM quick case (Figs. 5, 7) and its Newton history"
quick=$root/workflows/paper-biaxial/out-quick
mkdir -p "$quick"
"$bin/femdem" run --scene "$root/workflows/paper-biaxial/quick.yaml" --out "$quick" \
  --threads "$threads" --log-level debug 2> "$quick/femdem.log"
make -C "$root/workflows/paper-biaxial" quick BUILD="$build"
cp "$quick/fig5.png" "$img/femdem-quick-fig5.png"
cp "$quick/fig7.png" "$img/femdem-quick-fig7.png"
cp "$quick/fig6.png" "$img/femdem-quick-fig6.png"
cp "$quick/fig2-in-band.png" "$img/femdem-quick-fig2-band.png"
"$bin/plot-newton" --log "$quick/femdem.log" --history "$quick/history.csv" \
  --tolerance 2e-2 --out "$img/femdem-quick-newton.png" \
  --title "FEMxDEM quick case (2x4 Q8, 80-grain REVs)"

step "REV study: error against run time"
study_out=$build/figures/rev-study
if [[ ${QUICK:-0} == 1 ]]; then
  make -C "$root/workflows/rev-study" quick BUILD="$build" OUT_QUICK="$study_out"
else
  make -C "$root/workflows/rev-study" full BUILD="$build" OUT="$study_out"
fi
cp "$study_out/error_vs_time.png" "$img/rev-error-vs-time.png"
# runs.csv (seed, dt_fraction, inertial, ..., curve_error, wall_s) -> the generic columns
# study,parameter,value,error_metric,error,wall_s, averaged over seeds.
"$python" - "$study_out/runs.csv" "$study_out/error-time.csv" <<'PY'
import csv, sys
from collections import defaultdict
rows = [r for r in csv.DictReader(open(sys.argv[1])) if r["curve_error"] != ""]
f_min = min(float(r["dt_fraction"]) for r in rows)
i_min = min(float(r["inertial"]) for r in rows)
groups = defaultdict(list)
for r in rows:
    f, i = float(r["dt_fraction"]), float(r["inertial"])
    if f == 0.2:
        groups[("REV quasi-statics", "inertial number I", r["inertial"])].append(r)
    if i == i_min:
        groups[("REV time step", "dt fraction", r["dt_fraction"])].append(r)
with open(sys.argv[2], "w", newline="") as out:
    w = csv.writer(out)
    w.writerow(["study", "parameter", "value", "error_metric", "error", "wall_s"])
    for (study, param, value), sel in sorted(groups.items()):
        w.writerow([study, param, value, "relative L2 error of q/sigma2(eps11)",
                    sum(float(r["curve_error"]) for r in sel) / len(sel),
                    sum(float(r["wall_s"]) for r in sel) / len(sel)])
PY
"$bin/plot-error-time" --csv "$study_out/error-time.csv" --out "$img/study-error-vs-time.png" \
  --title "REV biaxial test: error against run time (mean over seeds)"
echo "figures written to $img"
