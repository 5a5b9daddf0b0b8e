#!/bin/sh
# A femdem run killed inside its N-th checkpoint write (FEMDEM_TEST_KILL_IN_CHECKPOINT) and resumed
# from the latest checkpoint, which must be increment N - 1, ends with the history of the
# uninterrupted run in REFERENCE_OUT (all history.csv columns but wall_s, the 10th). Shared by the
# couple tests that check a setting across restarts (reuse.sh, secant_tangent.sh).
# usage: kill_and_resume.sh FEMDEM SCENE REFERENCE_OUT KILLED_OUT N
set -eu
femdem=$1 scene=$2 reference=$3 killed=$4 n=$5
if FEMDEM_TEST_KILL_IN_CHECKPOINT=$n "$femdem" run --scene "$scene" --out "$killed" --quiet > /dev/null 2>&1; then
  echo "FAIL: not killed ($scene)"; exit 1
fi
grep -q "^increment = $((n - 1))\$" "$killed/checkpoints/manifest.txt" ||
  { echo "FAIL: checkpoint $((n - 1)) not the latest ($scene)"; exit 1; }
"$femdem" run --resume "$killed" --quiet > /dev/null 2>&1
cut -d, -f10 --complement "$reference/history.csv" > "$killed.uninterrupted.csv"
cut -d, -f10 --complement "$killed/history.csv" > "$killed.resumed.csv"
cmp -s "$killed.uninterrupted.csv" "$killed.resumed.csv" ||
  { echo "FAIL: the resumed run differs from the uninterrupted one ($scene)"; exit 1; }
