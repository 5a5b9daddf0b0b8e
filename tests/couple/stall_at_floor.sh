#!/bin/sh
# newton.stall_iterations_at_floor (docs/couple.md, "Newton at the noise floor") on the noisy peak
# (8 REVs of 60 grains, a tolerance below their noise): without and with a window of 2 after an
# increment accepted at the floor.
#   1. Both reach the end of the loading; with the shorter window the REVs are evaluated fewer
#      times (timing.csv's evaluations column).
#   2. Up to and including the first increment accepted at the floor the two runs are the same
#      (every history column but wall_s): the window changes only what follows such an increment.
#   3. Killed inside a checkpoint write that follows an increment at the floor and resumed, the
#      run ends with the uninterrupted history; resumed from the same checkpoint without its
#      last_accepted_at_floor attribute (a checkpoint written before the key existed), the next
#      increment waits the full window and the history differs: the attribute carries the window.
# usage: stall_at_floor.sh FEMDEM PYTHON3 NOISY_PEAK_YAML WORKDIR
set -eu
femdem=$1 python=$2 scene=$3 d=$4
rm -rf "$d" && mkdir -p "$d"
cp "$scene" "$d/wait.yaml"
sed 's/stall_accept: 3.0e-2}/stall_accept: 3.0e-2, stall_iterations_at_floor: 2}/' "$scene" > "$d/quick.yaml"
grep -q 'stall_iterations_at_floor: 2' "$d/quick.yaml" || { echo "FAIL: scene not edited"; exit 1; }

# 1.
for v in wait quick; do
  "$femdem" run --scene "$d/$v.yaml" --out "$d/$v" --quiet > /dev/null
  [ "$(tail -1 "$d/$v/history.csv" | cut -d, -f3)" = 0.012 ] || { echo "FAIL: $v did not reach 1.2 %"; exit 1; }
done
evaluations() { awk -F, 'NR > 1 { n += $9 } END { print n }' "$1/timing.csv"; }
wait_n=$(evaluations "$d/wait") quick_n=$(evaluations "$d/quick")
[ "$quick_n" -lt "$wait_n" ] || { echo "FAIL: $quick_n evaluations with the window 2, $wait_n without"; exit 1; }

# 2. The rows up to the first accepted at the floor (column 14), without wall_s (column 10).
first=$(awk -F, 'NR > 1 && $14 == 1 { print NR; exit }' "$d/wait/history.csv")
[ -n "$first" ] || { echo "FAIL: no increment accepted at the floor"; exit 1; }
for v in wait quick; do head -n "$first" "$d/$v/history.csv" | cut -d, -f10 --complement > "$d/$v.head.csv"; done
cmp -s "$d/wait.head.csv" "$d/quick.head.csv" || { echo "FAIL: the runs differ before the first increment at the floor"; exit 1; }

# 3. Killed inside the 6th checkpoint write: the 5th (increment 5, at the floor) is the latest.
cut -d, -f10 --complement "$d/quick/history.csv" > "$d/quick.csv"
if FEMDEM_TEST_KILL_IN_CHECKPOINT=6 "$femdem" run --scene "$d/quick.yaml" --out "$d/killed" --quiet > /dev/null 2>&1; then
  echo "FAIL: not killed"; exit 1
fi
grep -q '^increment = 5$' "$d/killed/checkpoints/manifest.txt" || { echo "FAIL: checkpoint 5 not the latest"; exit 1; }
[ "$(sed -n 7p "$d/quick/history.csv" | cut -d, -f14)" = 1 ] || { echo "FAIL: increment 5 not at the floor"; exit 1; }
cp -r "$d/killed" "$d/old"
"$python" -c "import h5py, sys
with h5py.File(sys.argv[1], 'r+') as f:
    del f.attrs['last_accepted_at_floor']" "$d/old/checkpoints/000005.h5"
for v in killed old; do
  "$femdem" run --resume "$d/$v" --quiet > /dev/null 2>&1
  cut -d, -f10 --complement "$d/$v/history.csv" > "$d/$v.csv"
done
cmp -s "$d/quick.csv" "$d/killed.csv" || { echo "FAIL: resumed run differs from the uninterrupted one"; exit 1; }
if cmp -s "$d/quick.csv" "$d/old.csv"; then
  echo "FAIL: without the attribute the resumed run is the same (the window is not carried)"; exit 1
fi
echo "stall_iterations_at_floor: completed to 1.2 %, $quick_n REV evaluations against $wait_n;" \
  "same until the first increment at the floor; resumed = uninterrupted"
