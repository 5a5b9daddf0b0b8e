#!/bin/sh
# Two REV servers of one thread each with the cost-balanced split (this build) against the
# fixed equal split of an earlier build (OLD_BIN: the bin/ of a build of commit 1afb5ed or
# before), with the in-process run on 2 threads as the baseline, in turn, ROUNDS times
# (docs/benchmarks.md, "REV servers: moving points by cost"). Writes OUT/rebalance.csv.
#   OLD_BIN=/path/to/old/bin bench/couple/servers_rebalance.sh [SCENE] [OUT] [ROUNDS]
# An old build:  git worktree add /tmp/old 1afb5ed && cmake -S /tmp/old -B /tmp/old/build \
#   -DCMAKE_BUILD_TYPE=Release && cmake --build /tmp/old/build -j2 --target femdem femdem-rev
set -eu
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
scene=${1:-$root/bench/couple/paper-short.yaml}
out=${2:-$root/bench/couple/out-rebalance}
rounds=${3:-3}
bin=${BIN:-$root/build/bin}
old=${OLD_BIN:?OLD_BIN: the bin/ folder of a build of an earlier commit (see the header)}
rm -rf "$out" && mkdir -p "$out"
csv="$out/rebalance.csv"
echo "round,variant,wall_s,identical,moves" > "$csv"
. "$here/interleaved.sh"
run() {  # round name command...
  timed_run "$@"
  moves=$(sed -n 's/^server 0\/2: .*, \([0-9]*\) moves,.*/\1/p' "$dir.log" | head -1)
  echo "$round,$name,$wall,$same,${moves:-}" | tee -a "$csv"
}
servers() {  # bin: two servers of one thread
  echo "$1/femdem-rev --serve {exchange} --part 0/2 --threads 1 & $1/femdem-rev --serve {exchange} --part 1/2 --threads 1 & wait"
}
round=1
while [ "$round" -le "$rounds" ]; do
  run $round in-process "$bin/femdem" run --scene "$scene" --threads 2
  run $round balanced "$bin/femdem" run --scene "$scene" --threads 1 \
    --exchange "$out/balanced-$round/exchange" --parts 2 --servers "$(servers "$bin")"
  run $round equal "$old/femdem" run --scene "$scene" --threads 1 \
    --exchange "$out/equal-$round/exchange" --parts 2 --servers "$(servers "$old")"
  round=$((round + 1))
done
awk -F, 'NR > 1 { s[$2] += $3 } END { for (v in s) printf "%s: %.2f s in all (%.3f x in-process)\n", v, s[v], s[v] / s["in-process"] }' "$csv" | sort
grep -q ",no," "$csv" && { echo "a variant differs from the in-process numbers"; exit 1; }
echo "every variant gives the in-process numbers exactly; wrote $csv"
