#!/usr/bin/env bash
# Prepare the small REV of the plotting tests: dem-pack with the first grain count that works.
# usage: pack_small_rev.sh DEM_PACK OUT.h5 N [FALLBACK_N ...]
# The plotting tests test the drawing, not the packing: if dem-pack cannot prepare N grains
# (a libdem issue, reported on stderr and caught by libdem's own tests), use the next count.
set -uo pipefail
pack=$1
out=$2
shift 2
for n in "$@"; do
  rm -f "$out"
  if "$pack" --out "$out" --n-grains "$n" --seed 1; then
    echo "plot test REV: $n grains in $out"
    exit 0
  fi
  echo "WARNING: dem-pack --n-grains $n failed; trying the next grain count" >&2
done
echo "dem-pack failed for every grain count: $*" >&2
exit 1
