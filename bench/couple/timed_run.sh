#!/bin/sh
# One timed `femdem run` of a benchmark (bench/couple/*.sh): runs the scene DIR.yaml into DIR
# on 2 threads (log in DIR.log), then appends the run_summary.py row "HEAD,wall_s,..." to CSV
# and prints it.
#
#   sh bench/couple/timed_run.sh BIN DIR CSV HEAD [--at-floor]
set -eu
bin=$1 dir=$2 csv=$3 head=$4
shift 4
here=$(cd "$(dirname "$0")" && pwd)
start=$(date +%s.%N)
"$bin/femdem" run --scene "$dir.yaml" --out "$dir" --threads 2 --quiet > "$dir.log" 2>&1
end=$(date +%s.%N)
/usr/bin/python3 "$here/run_summary.py" "$dir" \
  "$head,$(awk "BEGIN { printf \"%.2f\", $end - $start }")" "$@" >> "$csv"
tail -1 "$csv"
