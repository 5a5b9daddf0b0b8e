#!/bin/sh
# law.reuse (docs/couple.md, "Reusing a point's evaluation") on the tiny scene (4 REVs of 60
# grains, 2 increments to 0.2 %):
#   1. The error of the final q/sigma2 against the run without reuse falls as the limits do:
#      along:across 0.3:0.1 > 0.2:0.02 > 0.1:0.01, the last below 0.5 %; at 0.2:0.02 points were
#      reused (the log's count) and the DEM steps are fewer than without.
#   2. Killed inside its 2nd checkpoint write and resumed from the 1st, a run with reuse ends
#      with the uninterrupted history (reuse never crosses a converged increment).
# usage: reuse.sh FEMDEM TINY_YAML WORKDIR
set -eu
femdem=$1 scene=$2 d=$3
rm -rf "$d" && mkdir -p "$d"
final_q() { tail -1 "$1/history.csv" | cut -d, -f4; }
steps() { awk -F, 'NR > 1 { n += $10 } END { print n }' "$1/timing.csv"; }
# 1.
"$femdem" run --scene "$scene" --out "$d/off" --quiet > /dev/null 2>&1
for v in 0.3:0.1 0.2:0.02 0.1:0.01; do
  name=$(echo "$v" | tr : _)
  sed "s/^law:.*/law:\n  reuse: {along: ${v%%:*}, across: ${v#*:}}/" "$scene" > "$d/$name.yaml"
  grep -q "reuse: {along" "$d/$name.yaml" || { echo "FAIL: scene not edited"; exit 1; }
  "$femdem" run --scene "$d/$name.yaml" --out "$d/$name" > "$d/$name.log" 2>&1 || { cat "$d/$name.log"; exit 1; }
done
errors=$(awk -v off="$(final_q "$d/off")" -v a="$(final_q "$d/0.3_0.1")" -v b="$(final_q "$d/0.2_0.02")" \
  -v c="$(final_q "$d/0.1_0.01")" 'function e(x) { x = (x - off) / off; return x < 0 ? -x : x }
  BEGIN { printf "%.4f %.4f %.4f", e(a), e(b), e(c); exit !(e(a) > e(b) && e(b) > e(c) && e(c) < 0.005) }') ||
  { echo "FAIL: relative errors of q at the end $errors (0.3:0.1, 0.2:0.02, 0.1:0.01) do not fall to < 0.005"; exit 1; }
reused=$(sed -n 's/.*reuse: \([0-9]*\) of \([0-9]*\) point evaluations reused.*/\1/p' "$d/0.2_0.02.log")
[ -n "$reused" ] && [ "$reused" -gt 0 ] || { echo "FAIL: no point reused at 0.2:0.02"; exit 1; }
[ "$(steps "$d/0.2_0.02")" -lt "$(steps "$d/off")" ] || { echo "FAIL: no DEM steps saved"; exit 1; }
# 2.
cut -d, -f10 --complement "$d/0.2_0.02/history.csv" > "$d/uninterrupted.csv"
if FEMDEM_TEST_KILL_IN_CHECKPOINT=2 "$femdem" run --scene "$d/0.2_0.02.yaml" --out "$d/killed" --quiet > /dev/null 2>&1; then
  echo "FAIL: not killed"; exit 1
fi
grep -q '^increment = 1$' "$d/killed/checkpoints/manifest.txt" || { echo "FAIL: checkpoint 1 not the latest"; exit 1; }
"$femdem" run --resume "$d/killed" --quiet > /dev/null 2>&1
cut -d, -f10 --complement "$d/killed/history.csv" > "$d/killed.csv"
cmp -s "$d/uninterrupted.csv" "$d/killed.csv" || { echo "FAIL: the resumed run differs from the uninterrupted one"; exit 1; }
echo "reuse: errors of q $errors at 0.3:0.1, 0.2:0.02, 0.1:0.01; $reused point evaluations reused," \
  "DEM steps $(steps "$d/0.2_0.02") against $(steps "$d/off"); resumed = uninterrupted"
