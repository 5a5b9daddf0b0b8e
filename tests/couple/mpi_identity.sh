#!/bin/sh
# usage: mpi_identity.sh MPIRUN FEMDEM SCENE OUT — runs SCENE in-process and on 2 MPI ranks and
# compares the outputs byte for byte (all history.csv columns but wall_s, the 10th; timing.csv's
# counts).
set -eu
mpirun=$1 femdem=$2 scene=$3 out=$4
rm -rf "$out" && mkdir -p "$out"
# CI runs as root; OpenMPI refuses that unless told. Oversubscribe: CI has 2 cores.
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
"$femdem" run --scene "$scene" --out "$out/one" --threads 1 > "$out/one.log" 2>&1
"$mpirun" -np 2 "$femdem" run --scene "$scene" --out "$out/two" --threads 1 > "$out/two.log" 2>&1
grep -q "MPI: 2 ranks" "$out/two.log"
for run in one two; do cut -d, -f10 --complement "$out/$run/history.csv" > "$out/$run.csv"; done
cmp "$out/one.csv" "$out/two.csv"
cmp "$out/one/gauss.csv" "$out/two/gauss.csv"
# timing.csv's counts (evaluations, dem_steps: columns 9-10) are those of every point, wherever
# it was evaluated: the same on 1 and 2 ranks.
for run in one two; do cut -d, -f1,9,10 "$out/$run/timing.csv" > "$out/$run-counts.csv"; done
cmp "$out/one-counts.csv" "$out/two-counts.csv"
# The final REV of the band's Gauss point, gathered from its rank: the same content.
for run in one two; do h5dump "$out/$run/rev-in-band.h5" | tail -n +2 > "$out/$run-rev.txt"; done
cmp "$out/one-rev.txt" "$out/two-rev.txt"
echo "1 and 2 ranks agree exactly"
