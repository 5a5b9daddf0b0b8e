#!/usr/bin/env bash
# Regenerate the REV figures of the docs (docs/plots.md):
#   rev-fig2-reference.png  REV (default config: 400 grains, seed 1) and its contact forces
#   rev-fig2-final.png      the same REV after a biaxial test to eps11 = 10 %
#   rev-fig3.png            q/sigma2 and eps_v versus eps11, seeds 1 2 3 overlaid
#   rev-micro.png           intact cement, coordination, sliding versus eps11
# usage: make_rev_figures.sh BUILD_DIR OUT_DIR
# environment: SEEDS (default "1 2 3"; the first one is drawn), STRAIN (0.1),
#   N_GRAINS (empty: the default config's), WORK_DIR (keeps the .h5/.csv files; default a
#   temporary folder removed at the end).
set -euo pipefail
prog=make-rev-figures
# A failed step names itself (its own message, if any, is printed above this line).
trap 'echo "$prog: failed (exit $?): $BASH_COMMAND" >&2' ERR
if [[ $# -ne 2 ]]; then
  echo "usage: $prog BUILD_DIR OUT_DIR" >&2
  exit 2
fi
if [[ ! -d $1 || ! -f $1/CMakeCache.txt ]]; then
  echo "$prog: $1: not a build folder (expected a configured and built femdem build folder)" >&2
  exit 1
fi
build=$(cd "$1" && pwd)
if ! mkdir -p "$2" 2> /dev/null || [[ ! -w $2 ]]; then
  echo "$prog: $2: cannot create or write the folder (expected a writable OUT_DIR)" >&2
  exit 1
fi
out=$(cd "$2" && pwd)
bin=$build/bin
for tool in dem-pack dem-run dem-draw rev-plot-biaxial; do
  if [[ ! -x $bin/$tool ]]; then
    echo "$prog: $bin/$tool: missing (configure and build first: cmake --build $build)" >&2
    exit 1
  fi
done
seeds=${SEEDS:-1 2 3}
strain=${STRAIN:-0.1}
if [[ -n ${WORK_DIR:-} ]]; then
  work=$WORK_DIR
  mkdir -p "$work"
else
  work=$(mktemp -d)
  trap 'rm -rf "$work"' EXIT
fi
grains=()
[[ -n ${N_GRAINS:-} ]] && grains=(--n-grains "$N_GRAINS")

csv_args=()
first=""
for seed in $seeds; do
  "$bin/dem-pack" --out "$work/rev-seed$seed.h5" --seed "$seed" "${grains[@]}" \
    > "$work/pack-seed$seed.log"
  "$bin/dem-run" --rev "$work/rev-seed$seed.h5" --path biaxial --strain "$strain" \
    --output-every 0.001 --csv "$work/biaxial-seed$seed.csv" --out "$work/final-seed$seed.h5" \
    > "$work/run-seed$seed.log"
  label="seed $seed"
  if [[ -z $first ]]; then
    first=$seed
    label="seed $seed (drawn REV)"
  fi
  csv_args+=(--csv "$work/biaxial-seed$seed.csv" --label "$label")
  echo "seed $seed: $(grep -E '^(N|packing_fraction|bonds_at_reference)=' "$work/pack-seed$seed.log" | tr '\n' ' ')"
done

n=$(grep -E '^N=' "$work/pack-seed$first.log" | cut -d= -f2)
pct=$(awk -v s="$strain" 'BEGIN { printf "%g", 100 * s }')
"$bin/dem-draw" --rev "$work/rev-seed$first.h5" --out "$out/rev-fig2-reference.png" --dpi 130 \
  --title "REV of $n grains (seed $first), reference state"
"$bin/dem-draw" --rev "$work/final-seed$first.h5" --out "$out/rev-fig2-final.png" --dpi 130 \
  --title "REV of $n grains (seed $first) after a biaxial test to "'$\varepsilon_{11}$'" = $pct %"
"$bin/rev-plot-biaxial" "${csv_args[@]}" --out "$out/rev-fig3.png" \
  --micro-out "$out/rev-micro.png" --dpi 130 \
  --title "REV biaxial tests, $n grains ("'$\sigma_{22} = \sigma_2$'", compression positive)"
echo "figures in $out: rev-fig2-reference.png rev-fig2-final.png rev-fig3.png rev-micro.png"
