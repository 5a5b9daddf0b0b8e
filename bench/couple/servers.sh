#!/bin/sh
# The cost of the files, measured against the in-process run in the same script: the scene
# in-process on N threads, with one REV server of N threads (femdem run --servers) and with one
# one-shot femdem-rev part of N threads per request (--launch), in turn, ROUNDS times (the VM's
# speed drifts by 10 % within minutes: interleaving puts the drift into every variant alike).
# Writes OUT/servers.csv (one row per run) and prints the median and the best of each and their
# ratios to in-process (docs/benchmarks.md, "REV servers").
#   bench/couple/servers.sh [SCENE] [OUT] [N] [ROUNDS]
set -eu
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
scene=${1:-$root/bench/couple/paper-short.yaml}
out=${2:-$root/bench/couple/out-servers}
n=${3:-$(nproc)}
rounds=${4:-3}
bin=${BIN:-$root/build/bin}
rm -rf "$out" && mkdir -p "$out"
csv="$out/servers.csv"
echo "round,variant,wall_s,identical" > "$csv"
. "$here/interleaved.sh"
run() {  # round name command...
  timed_run "$@"
  echo "$round,$name,$wall,$same" | tee -a "$csv"
}
round=1
while [ "$round" -le "$rounds" ]; do
  run $round in-process "$bin/femdem" run --scene "$scene" --threads "$n"
  run $round servers "$bin/femdem" run --scene "$scene" --threads 1 --exchange "$out/servers-$round/exchange" \
    --parts 1 --servers "$bin/femdem-rev --serve {exchange} --part 0/1 --threads $n"
  run $round one-shot "$bin/femdem" run --scene "$scene" --threads 1 --exchange "$out/one-shot-$round/exchange" \
    --parts 1 --launch "make -s --no-print-directory -f $root/workflows/cosim/parts.mk BIN=$bin REQUEST={request} PARTS=1 REV_THREADS=$n"
  round=$((round + 1))
done
# Median and best per variant, and their ratios to in-process.
awk -F, 'NR > 1 { w[$2] = w[$2] " " $3 }
  function sorted(s, a,   n, i, j, t) { n = split(s, a, " "); for (i = 1; i <= n; i++)
    for (j = i + 1; j <= n; j++) if (a[j] + 0 < a[i] + 0) { t = a[i]; a[i] = a[j]; a[j] = t }
    return n }
  END { for (v in w) { n = sorted(w[v], a); med[v] = (n % 2) ? a[(n + 1) / 2] : (a[n / 2] + a[n / 2 + 1]) / 2
          best[v] = a[1] }
        for (v in w) printf "%s: median %.2f s (%.3f x in-process), best %.2f s (%.3f x)\n", v,
          med[v], med[v] / med["in-process"], best[v], best[v] / best["in-process"] }' "$csv" | sort
grep -q ",no$" "$csv" && { echo "a variant differs from the in-process numbers"; exit 1; }
echo "every variant gives the in-process numbers exactly; wrote $csv"
