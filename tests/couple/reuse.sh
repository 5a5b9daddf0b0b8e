#!/bin/sh
# law.reuse (docs/couple.md, "Reusing a point's evaluation") on the tiny scene (4 REVs of 60
# grains, 2 increments to 0.2 %):
#   1. The error of the final q/sigma2 against the run without reuse falls as the limits do:
#      along:across 0.3:0.1 > 0.2:0.02 > 0.1:0.01, the last below 0.5 %; at 0.2:0.02 points were
#      reused (the log's count) and the DEM steps are fewer than without.
#   2. Killed inside its 2nd checkpoint write and resumed from the 1st, a run with reuse ends
#      with the uninterrupted history (reuse never crosses a converged increment), with one
#      chord and with two.
#   3. Two chords (law.reuse.previous: 1) at along:across 0.2:0.02: the error of q falls below
#      0.5 %, below one chord's at the same limits, with fewer DEM steps than no reuse.
# usage: reuse.sh FEMDEM TINY_YAML WORKDIR
set -eu
femdem=$1 scene=$2 d=$3
rm -rf "$d" && mkdir -p "$d"
final_q() { tail -1 "$1/history.csv" | cut -d, -f4; }
steps() { awk -F, 'NR > 1 { n += $10 } END { print n }' "$1/timing.csv"; }
# 1.
"$femdem" run --scene "$scene" --out "$d/off" --quiet > /dev/null 2>&1
for v in 0.3:0.1 0.2:0.02 0.1:0.01 0.2:0.02:1; do
  name=$(echo "$v" | tr : _)
  along=${v%%:*} rest=${v#*:}
  across=${rest%%:*} previous=
  [ "$rest" = "$across" ] || previous=", previous: ${rest#*:}"
  sed "s/^law:.*/law:\n  reuse: {along: $along, across: $across$previous}/" "$scene" > "$d/$name.yaml"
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
for name in 0.2_0.02 0.2_0.02_1; do
  sh "$(dirname "$0")/kill_and_resume.sh" "$femdem" "$d/$name.yaml" "$d/$name" "$d/killed-$name" 2
done
# 3.
two=$(awk -v off="$(final_q "$d/off")" -v one="$(final_q "$d/0.2_0.02")" -v two="$(final_q "$d/0.2_0.02_1")" \
  'function e(x) { x = (x - off) / off; return x < 0 ? -x : x }
  BEGIN { printf "%.4f %.4f", e(one), e(two); exit !(e(two) < 0.005 && e(two) < e(one)) }') ||
  { echo "FAIL: at 0.2:0.02 the errors of q with one and two chords are $two (two chords: expected < 0.005 and below one chord's)"; exit 1; }
[ "$(steps "$d/0.2_0.02_1")" -lt "$(steps "$d/off")" ] ||
  { echo "FAIL: two chords took $(steps "$d/0.2_0.02_1") DEM steps, no reuse $(steps "$d/off")"; exit 1; }
echo "reuse: errors of q $errors at 0.3:0.1, 0.2:0.02, 0.1:0.01; $reused point evaluations reused," \
  "DEM steps $(steps "$d/0.2_0.02") against $(steps "$d/off"); at 0.2:0.02 one chord / two chords:" \
  "errors $two, DEM steps $(steps "$d/0.2_0.02") / $(steps "$d/0.2_0.02_1"); resumed = uninterrupted"
