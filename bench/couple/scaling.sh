#!/bin/sh
# Where the Gauss points run, and what it costs: the same short FEMxDEM scene in-process with 1
# and N threads, over 1 and N MPI ranks, and file-based with 1, N and 2N femdem-rev parts
# (launched by make -jN), with one part of N threads, and with REV servers (one of N threads, N
# of one thread). Checks that every variant gives the
# in-process numbers exactly and writes OUT/scaling.csv (docs/benchmarks.md).
#   bench/couple/scaling.sh [SCENE] [OUT] [N]
set -eu
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
scene=${1:-$root/bench/couple/short.yaml}
out=${2:-$root/bench/couple/out-scaling}
n=${3:-$(nproc)}
bin=${BIN:-$root/build/bin}
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
rm -rf "$out" && mkdir -p "$out"
csv="$out/scaling.csv"
echo "variant,workers,wall_s,speedup,identical" > "$csv"
numbers() { cut -d, -f10 --complement "$1/history.csv"; }
run() {  # name workers command...
  name=$1 workers=$2; shift 2
  start=$(date +%s.%N)
  "$@" > "$out/$name.log" 2>&1
  end=$(date +%s.%N)
  wall=$(awk "BEGIN { printf \"%.2f\", $end - $start }")
  [ -z "${base_wall:-}" ] && base_wall=$wall
  same=yes
  if [ -d "$out/threads-1" ] && [ "$name" != threads-1 ]; then
    numbers "$out/threads-1" > "$out/a.csv"; numbers "$out/$name" > "$out/b.csv"
    cmp -s "$out/a.csv" "$out/b.csv" && cmp -s "$out/threads-1/gauss.csv" "$out/$name/gauss.csv" || same=no
  fi
  speedup=$(awk "BEGIN { printf \"%.2f\", $base_wall / $wall }")
  echo "$name,$workers,$wall,$speedup,$same" | tee -a "$csv"
}
run threads-1 1 "$bin/femdem" run --scene "$scene" --out "$out/threads-1" --threads 1
run threads-$n $n "$bin/femdem" run --scene "$scene" --out "$out/threads-$n" --threads "$n"
if command -v mpirun > /dev/null; then
  run ranks-$n $n mpirun -np "$n" "$bin/femdem" run --scene "$scene" --out "$out/ranks-$n" --threads 1
fi
for parts in 1 $n $((2 * n)); do
  run parts-$parts $n "$bin/femdem" run --scene "$scene" --out "$out/parts-$parts" --threads 1 \
    --exchange "$out/parts-$parts/exchange" --parts "$parts" \
    --launch "make -s --no-print-directory -f $root/workflows/cosim/parts.mk BIN=$bin REQUEST={request} PARTS={parts} -j$n"
done
# One femdem-rev process per request using the N cores: its thread pool balances the points as
# the in-process run does, so what remains is the cost of the files and of the process.
run parts-1-threads-$n $n "$bin/femdem" run --scene "$scene" --out "$out/parts-1-threads-$n" --threads 1 \
  --exchange "$out/parts-1-threads-$n/exchange" --parts 1 \
  --launch "make -s --no-print-directory -f $root/workflows/cosim/parts.mk BIN=$bin REQUEST={request} PARTS=1 REV_THREADS=$n"
# REV servers (femdem run --servers, docs/cosim.md): started once, they keep the REV states in
# memory between requests; one server of N threads, and N servers of one thread.
serve="$bin/femdem-rev --serve {exchange} --part"
run servers-1-threads-$n $n "$bin/femdem" run --scene "$scene" --out "$out/servers-1-threads-$n" --threads 1 \
  --exchange "$out/servers-1-threads-$n/exchange" --parts 1 --servers "$serve 0/1 --threads $n"
run servers-$n $n "$bin/femdem" run --scene "$scene" --out "$out/servers-$n" --threads 1 \
  --exchange "$out/servers-$n/exchange" --parts "$n" \
  --servers "i=0; while [ \$i -lt {parts} ]; do $serve \$i/{parts} & i=\$((i + 1)); done; wait"
echo "wrote $csv"
