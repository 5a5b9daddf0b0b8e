#!/bin/sh
# Time per increment against the number of Gauss points, and the parallel efficiency of threads
# and MPI ranks at each size: the short FEMxDEM scene (bench/couple/short.yaml: 80-grain REVs,
# 0.3 % in 4 increments) on meshes of 1x2 .. 8x16 Q8 (8 .. 512 Gauss points), each with 1 and
# N threads and N MPI ranks. Checks that the variants of a mesh give the same numbers and writes
# OUT/points.csv (docs/benchmarks.md):
#   mesh, gauss_points, variant, workers, increments, newton_iterations, wall_s (the whole
#   process: start, REV preparation, MPI start-up), solve_s (the increments: sum of
#   timing.csv's increment_s), ms_per_point_iteration (solve_s / Newton iterations / Gauss
#   points), rev_s, fem_s, io_s (sums of timing.csv), speedup (solve_s of 1 thread on the same
#   mesh / solve_s), efficiency (speedup / workers), identical.
#   bench/couple/points.sh [OUT] [N] [MESHES]
set -eu
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
out=${1:-$root/bench/couple/out-points}
n=${2:-$(nproc)}
meshes=${3:-1x2 2x4 4x8 8x16}
bin=${BIN:-$root/build/bin}
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
rm -rf "$out" && mkdir -p "$out"
csv="$out/points.csv"
echo "mesh,gauss_points,variant,workers,increments,newton_iterations,wall_s,solve_s,ms_per_point_iteration,rev_s,fem_s,io_s,speedup,efficiency,identical" > "$csv"
numbers() { cut -d, -f10 --complement "$1/history.csv"; }
for mesh in $meshes; do
  nx=${mesh%x*} ny=${mesh#*x}
  scene="$out/$mesh.yaml"
  sed -e "s/nx: 2, ny: 4/nx: $nx, ny: $ny/" "$here/short.yaml" > "$scene"
  base=""
  run() {  # variant workers command...
    variant=$1 workers=$2; shift 2
    dir="$out/$mesh-$variant"
    start=$(date +%s.%N)
    "$@" --scene "$scene" --out "$dir" > "$dir.log" 2>&1
    end=$(date +%s.%N)
    same=yes
    if [ -n "$base" ]; then
      numbers "$base" > "$out/a.csv"; numbers "$dir" > "$out/b.csv"
      cmp -s "$out/a.csv" "$out/b.csv" && cmp -s "$base/gauss.csv" "$dir/gauss.csv" || same=no
    fi
    /usr/bin/python3 - "$dir" "$mesh" "$variant" "$workers" "$start" "$end" "$same" "${base:-}" >> "$csv" <<'PY'
import csv, sys
d, mesh, variant, workers, start, end, same, base = sys.argv[1:9]
nx, ny = map(int, mesh.split("x"))
points = 4 * nx * ny
rows = [r for r in csv.DictReader(open(d + "/history.csv")) if int(r["increment"]) > 0]
timing = list(csv.DictReader(open(d + "/timing.csv")))
its = sum(int(r["newton_iterations"]) for r in rows)
wall = float(end) - float(start)
split = [sum(float(r[k]) for r in timing) for k in ("rev_s", "fem_s", "io_s")]
solve = sum(float(r["increment_s"]) for r in timing)
base_solve = sum(float(r["increment_s"]) for r in csv.DictReader(open(base + "/timing.csv"))) \
    if base else solve
speedup = base_solve / solve
print(f"{mesh},{points},{variant},{workers},{len(rows)},{its},{wall:.2f},{solve:.2f},"
      f"{1e3 * solve / max(its, 1) / points:.3f}," + ",".join(f"{x:.2f}" for x in split) +
      f",{speedup:.2f},{speedup / int(workers):.2f},{same}")
PY
    tail -1 "$csv"
    if [ -z "$base" ]; then base=$dir; fi
  }
  run threads-1 1 "$bin/femdem" run --threads 1
  run threads-$n "$n" "$bin/femdem" run --threads "$n"
  if command -v mpirun > /dev/null; then
    run ranks-$n "$n" mpirun -np "$n" "$bin/femdem" run --threads 1
  fi
done
echo "wrote $csv"
if grep -q ',no$' "$csv"; then echo "points: some variants differ from 1 thread"; exit 1; fi
echo "points: every variant gives the 1-thread numbers"
