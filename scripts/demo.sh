#!/usr/bin/env bash
# `make demo`: the main job on the embedded default scene, results and plots in RESULTS_DIR.
#   1. the paper's REV (400 grains, kappa 1000, p* 1, mu 0.5): prepared, biaxial to 10 %,
#      Fig. 2 (contact forces) and Fig. 3 (q/sigma2, eps_v) for seeds 1-3;
#   2. the quick FEM x DEM biaxial case of workflows/paper-biaxial, when that workflow exists.
# usage: scripts/demo.sh BUILD_DIR RESULTS_DIR
set -euo pipefail
build=${1:-build}
results=${2:-results}
mkdir -p "$results/rev"
echo "== REV biaxial study (paper parameters, seeds 1 2 3) -> $results/rev"
WORK_DIR="$results/rev" bash tools/plot/make_rev_figures.sh "$build" "$results/rev"
if [[ -f workflows/paper-biaxial/Makefile ]]; then
  echo "== FEM x DEM biaxial, quick variant -> $results/paper-biaxial-quick"
  make -C workflows/paper-biaxial quick BUILD="$(cd "$build" && pwd)"
  rm -rf "$results/paper-biaxial-quick"
  cp -r workflows/paper-biaxial/out-quick "$results/paper-biaxial-quick"
fi
echo "== done: results in $results/"
ls -R "$results" | head -40
