#!/usr/bin/env bash
# Side-by-side cost of a DEM step: femdem (dem-bench) and LAMMPS (gran/hooke/history) on the
# same 400 grains, one core each, one after the other, best of REPEATS. docs/benchmarks.md.
#
#   bash bench/lammps/compare.sh
#
# Environment (all optional): BUILD_DIR (default build-bench), LMP (default lmp), STEPS (20000),
# WARMUP (2000), REPEATS (3), RATE (1e-3), SEED (1), N_GRAINS (400), SKIN (the REV's, 0.2),
# PIN_CPU (a CPU number: run both codes under taskset -c PIN_CPU), OUT_DIR (bench/lammps/out),
# SKIP_BUILD (non-empty: use the binaries already in BUILD_DIR/bin), LEDGER (off/on, default
# off: the per-contact energy ledger of dem-bench; off is like for like with LAMMPS, which keeps
# no per-contact energy account, and it is the Gauss-point configuration of the coupling),
# KERNELS (dem-bench's contact loops to time, default "automatic scalar": the default one and
# the scalar baseline, each repeat, the same results either way).
# Writes OUT_DIR/compare.csv (code,us_per_step,steps,contacts,pairs,list_builds,ratio_to_lammps,
# cpu_us_per_step,cpu_ratio_to_lammps; best wall time of the repeats, and best CPU time, which
# other tenants of a shared machine disturb less) and OUT_DIR/compare_runs.csv (every repeat).
# Exit 0 on success, 1 on a failure.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
build="${BUILD_DIR:-$root/build-bench}"
lmp="${LMP:-lmp}"
steps="${STEPS:-20000}"
warmup="${WARMUP:-2000}"
repeats="${REPEATS:-3}"
rate="${RATE:-1e-3}"
seed="${SEED:-1}"
n_grains="${N_GRAINS:-400}"
out="${OUT_DIR:-$here/out}"
py=/usr/bin/python3

die() { echo "compare.sh: $*" >&2; exit 1; }
command -v "$lmp" > /dev/null || die "LAMMPS executable '$lmp' not found (apt-get install -y lammps, or set LMP)"
pin=()
if [[ -n "${PIN_CPU:-}" ]]; then
  command -v taskset > /dev/null || die "PIN_CPU given but taskset is missing"
  pin=(taskset -c "$PIN_CPU")
fi
# One core, one thread each.
export OMP_NUM_THREADS=1 OMPI_MCA_hwloc_base_binding_policy=none

mkdir -p "$out"
if [[ ! -f "$build/CMakeCache.txt" ]]; then
  cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release > "$out/cmake.log" || die "cmake failed ($out/cmake.log)"
fi
if [[ -z "${SKIP_BUILD:-}" ]]; then
  cmake --build "$build" -j2 --target dem-pack dem-export dem-bench > "$out/build.log" 2>&1 \
    || die "build failed ($out/build.log)"
fi
for tool in dem-pack dem-export dem-bench; do
  [[ -x "$build/bin/$tool" ]] || die "$build/bin/$tool missing (build it, or unset SKIP_BUILD)"
done
bin="$build/bin"

# (a) the REV (paper configuration) and (b) its LAMMPS data file.
rev="$out/rev$n_grains.h5"
data="$out/rev$n_grains.data"
"$bin/dem-pack" --out "$rev" --seed "$seed" --n-grains "$n_grains" > "$out/dem-pack.txt" \
  || die "dem-pack failed"
"$bin/dem-export" --rev "$rev" --lammps "$data" > "$out/dem-export.txt" || die "dem-export failed"
value() { sed -n "s/^$1=//p" "$2" | tail -1; }
dt="$(value time_step "$out/dem-export.txt")"
kn="$(value kn "$out/dem-export.txt")"
kt="$(value kt "$out/dem-export.txt")"
mu="$(value mu "$out/dem-export.txt")"
beta="$(value damping_ratio "$out/dem-export.txt")"
skin="${SKIN:-$(value skin "$out/dem-export.txt")}"
# LAMMPS's normal damping is meff gamman vn; femdem's is 2 beta sqrt(meff kn) vn per pair.
# Matched for the mean pair (r = 0.5, m = pi/4, meff = pi/8): gamman = 2 beta sqrt(kn / meff).
gamman="$($py -c "import math; print(2*$beta*math.sqrt($kn/(math.pi/8)))")"
echo "REV: $n_grains grains, seed $seed, dt=$dt, kn=$kn, kt=$kt, mu=$mu, beta=$beta -> gamman=$gamman, skin=$skin"
echo "steps=$steps warmup=$warmup repeats=$repeats rate=$rate ${pin[*]:+(pinned: ${pin[*]})}"

runs="$out/compare_runs.csv"
echo "code,repeat,us_per_step,cpu_us_per_step,steps,contacts,pairs,list_builds" > "$runs"
for ((r = 1; r <= repeats; r++)); do
  # (c) LAMMPS: the timed run is the second 'Loop time' of the log.
  log="$out/lammps_$r.log"
  "${pin[@]}" "$lmp" -in "$here/rev_biaxial.in" -log "$log" -screen none \
    -var data "$data" -var dt "$dt" -var warmup "$warmup" -var steps "$steps" \
    -var kn "$kn" -var kt "$kt" -var gamman "$gamman" -var xmu "$mu" -var skin "$skin" \
    -var rate "$rate" || die "LAMMPS failed (see $log)"
  $py - "$log" "$r" "$steps" >> "$runs" <<'PY' || die "cannot parse $log"
import re, sys
text = open(sys.argv[1]).read()
timed = text.split("FEMDEM_TIMED_RUN_BEGINS", 1)[1].split("FEMDEM_TIMED_RUN_ENDS", 1)[0]
loop = re.search(r"Loop time of ([0-9.eE+-]+) on 1 procs for (\d+) steps", timed)
assert loop and int(loop.group(2)) == int(sys.argv[3]), "no timed loop of the right length"
pairs = re.search(r"Total # of neighbors = (\d+)", timed).group(1)
builds = re.search(r"Neighbor list builds = (\d+)", timed).group(1)
cpu = re.search(r"([0-9.]+)% CPU use with 1 MPI tasks x 1 OpenMP threads", timed).group(1)
contacts = re.search(r"^CONTACTS ([0-9.eE+-]+)", text, re.M).group(1)
wall_us = 1e6 * float(loop.group(1)) / int(loop.group(2))
print(f"lammps,{sys.argv[2]},{wall_us:.4f},{wall_us * float(cpu) / 100:.4f},{loop.group(2)},"
      f"{float(contacts):.1f},{pairs},{builds}")
PY
  # (d) femdem on the same REV, same dt, same number of steps, with each contact loop.
  for kernel in ${KERNELS:-automatic scalar}; do
    bench_out="$out/dem-bench_${kernel}_$r.txt"
    "${pin[@]}" "$bin/dem-bench" --rev "$rev" --steps "$steps" --warmup "$warmup" --repeats 1 \
      --rate "$rate" --energy-ledger "${LEDGER:-off}" --kernel "$kernel" > "$bench_out" \
      || die "dem-bench --kernel $kernel failed"
    code="femdem"
    [[ "$kernel" == automatic ]] || code="femdem-$kernel"
    echo "$code,$r,$(value us_per_step "$bench_out"),$(value cpu_us_per_step "$bench_out"),$steps,$(value contacts "$bench_out"),$(value pairs "$bench_out"),$(value list_builds "$bench_out")" >> "$runs"
    echo "  $code ($(value kernel "$bench_out")): $(tail -1 "$runs")"
  done
  echo "  $(grep '^lammps,' "$runs" | tail -1)"
done

first_bench="$(ls "$out"/dem-bench_*_1.txt | head -1)"
$py - "$runs" "$out/compare.csv" "$(value state_bytes "$first_bench")" <<'PY'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
best, best_cpu = {}, {}
for row in rows:
    c = row["code"]
    if c not in best or float(row["us_per_step"]) < float(best[c]["us_per_step"]):
        best[c] = row
    best_cpu[c] = min(best_cpu.get(c, float("inf")), float(row["cpu_us_per_step"]))
lammps = float(best["lammps"]["us_per_step"])
with open(sys.argv[2], "w") as f:
    f.write("code,us_per_step,steps,contacts,pairs,list_builds,ratio_to_lammps,cpu_us_per_step,"
            "cpu_ratio_to_lammps\n")
    codes = [c for c in best if c != "lammps"] + ["lammps"]
    for code in codes:
        b = best[code]
        f.write(f"{code},{b['us_per_step']},{b['steps']},{b['contacts']},{b['pairs']},"
                f"{b['list_builds']},{float(b['us_per_step']) / lammps:.4f},"
                f"{best_cpu[code]:.4f},{best_cpu[code] / best_cpu['lammps']:.4f}\n")
repeats = len(rows) // len(best)
for code in [c for c in best if c != "lammps"]:
    wall = float(best[code]["us_per_step"])
    print(f"best of {repeats} (wall): {code} {wall:.2f} us/step, LAMMPS {lammps:.2f} us/step, "
          f"ratio {code}/LAMMPS = {wall / lammps:.3f} (target <= 0.333)")
    print(f"best of {repeats} (CPU time, robust to other tenants): {code} "
          f"{best_cpu[code]:.2f} us/step, LAMMPS {best_cpu['lammps']:.2f} us/step, ratio "
          f"{best_cpu[code] / best_cpu['lammps']:.3f}")
print(f"femdem state_bytes = {sys.argv[3]} (target < 65536)")
print(f"wrote {sys.argv[2]}")
PY
