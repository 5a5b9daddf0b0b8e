# Sourced by the interleaved benchmarks (servers.sh, servers_rebalance.sh): the variants of a
# round run one after the other, and each is compared with that round's in-process run.
# `timed_run ROUND NAME COMMAND...` runs COMMAND --out $out/NAME-ROUND (log NAME-ROUND.log) and
# sets $dir, $wall (seconds) and $same (yes when history.csv but its wall_s column, and
# gauss.csv, equal those of $out/in-process-ROUND).
numbers() { cut -d, -f10 --complement "$1/history.csv"; }
timed_run() {
  round=$1 name=$2
  shift 2
  dir="$out/$name-$round"
  start=$(date +%s.%N)
  "$@" --out "$dir" > "$dir.log" 2>&1
  end=$(date +%s.%N)
  wall=$(awk "BEGIN { printf \"%.2f\", $end - $start }")
  same=yes
  if [ "$name" != in-process ]; then
    numbers "$out/in-process-$round" > "$out/a.csv"; numbers "$dir" > "$out/b.csv"
    cmp -s "$out/a.csv" "$out/b.csv" && cmp -s "$out/in-process-$round/gauss.csv" "$dir/gauss.csv" || same=no
  fi
}
