#!/bin/sh
# law.secant_tangent (docs/couple.md, "The secant tangent") on the noisy peak (8 REVs of 60
# grains through their peak and into the softening):
#   1. off, on and before_peak all reach the end of the loading; before_peak says in its log at
#      which increment it switched the secant off, and that is past the peak: q/sigma2 there is
#      at least kSecantPeakDrop (10 %) below the running maximum.
#   2. Until that switch before_peak is the same run as on (every history column but wall_s),
#      and its REV evaluations up to there are fewer than off's up to the same increment.
#   3. Killed inside the checkpoint write that follows the switch and resumed, the run ends with
#      the uninterrupted history; resumed from the same checkpoint without its secant_off
#      attribute (a checkpoint written before the key existed), the secant is on again for an
#      increment and the history differs: the attribute carries the switch.
#   4. With the secant on, killed and resumed before the switch: the same as uninterrupted.
# usage: secant_tangent.sh FEMDEM PYTHON3 NOISY_PEAK_YAML WORKDIR
set -eu
femdem=$1 python=$2 scene=$3 d=$4
rm -rf "$d" && mkdir -p "$d"
cp "$scene" "$d/off.yaml"
for v in on before_peak; do
  sed "s/  tangent: elastic/  tangent: elastic\n  secant_tangent: $v/" "$scene" > "$d/$v.yaml"
  grep -q "secant_tangent: $v" "$d/$v.yaml" || { echo "FAIL: scene not edited"; exit 1; }
done

# 1.
for v in off on before_peak; do
  "$femdem" run --scene "$d/$v.yaml" --out "$d/$v" > "$d/$v.log" 2>&1 || { cat "$d/$v.log"; exit 1; }
  [ "$(tail -1 "$d/$v/history.csv" | cut -d, -f3)" = 0.012 ] || { echo "FAIL: $v did not reach 1.2 %"; exit 1; }
done
switch=$(sed -n 's/.*secant tangent off from increment \([0-9]*\) on.*/\1/p' "$d/before_peak.log")
[ -n "$switch" ] || { echo "FAIL: before_peak never switched the secant off"; exit 1; }
last=$((switch - 1))  # the increment whose q triggered the switch
awk -F, -v last="$last" 'NR > 1 { if ($4 > peak) peak = $4 }
  NR > 1 && $1 == last { found = 1; if (!($4 <= 0.9 * peak)) { print "FAIL: q " $4 " at the switch, peak " peak; exit 1 } }
  END { if (!found) { print "FAIL: no row for increment " last; exit 1 } }' "$d/before_peak/history.csv"

# 2. The history rows of increments 0 .. last, without wall_s (column 10).
for v in on before_peak; do
  head -n "$switch" "$d/$v/history.csv" | cut -d, -f10 --complement > "$d/$v.head.csv"
done
cmp -s "$d/on.head.csv" "$d/before_peak.head.csv" || { echo "FAIL: before_peak differs from on before the switch"; exit 1; }
evaluations() { awk -F, -v last="$last" 'NR > 1 && $1 <= last { n += $9 } END { print n }' "$1/timing.csv"; }
secant_n=$(evaluations "$d/before_peak") off_n=$(evaluations "$d/off")
[ "$secant_n" -lt "$off_n" ] || { echo "FAIL: $secant_n evaluations to increment $last with the secant, $off_n without"; exit 1; }

# 3. Killed inside the checkpoint write of increment `switch` (the first increment without the
# secant): the latest checkpoint is that of increment `last`, written after the switch.
cut -d, -f10 --complement "$d/before_peak/history.csv" > "$d/before_peak.csv"
if FEMDEM_TEST_KILL_IN_CHECKPOINT=$switch "$femdem" run --scene "$d/before_peak.yaml" --out "$d/killed" --quiet > /dev/null 2>&1; then
  echo "FAIL: not killed"; exit 1
fi
grep -q "^increment = $last\$" "$d/killed/checkpoints/manifest.txt" || { echo "FAIL: checkpoint $last not the latest"; exit 1; }
cp -r "$d/killed" "$d/old"
"$python" -c "import h5py, sys
with h5py.File(sys.argv[1], 'r+') as f:
    assert f.attrs['secant_off'] == 1, 'the checkpoint after the switch must say secant_off = 1'
    del f.attrs['secant_off']" "$d/old/checkpoints/$(printf '%06d' "$last").h5"
for v in killed old; do
  "$femdem" run --resume "$d/$v" --quiet > /dev/null 2>&1
  cut -d, -f10 --complement "$d/$v/history.csv" > "$d/$v.csv"
done
cmp -s "$d/before_peak.csv" "$d/killed.csv" || { echo "FAIL: resumed run differs from the uninterrupted one"; exit 1; }
if cmp -s "$d/before_peak.csv" "$d/old.csv"; then
  echo "FAIL: without the attribute the resumed run is the same (the switch is not carried)"; exit 1
fi
# 4. With the secant on, killed inside the 3rd checkpoint write and resumed from the 2nd: the
# converged F and P saved with the REV states continue the secant bit for bit.
sh "$(dirname "$0")/kill_and_resume.sh" "$femdem" "$d/on.yaml" "$d/on" "$d/killed-on" 3
echo "secant tangent: off, on, before_peak completed to 1.2 %; switched off at increment $switch;" \
  "$secant_n REV evaluations to there against $off_n; resumed = uninterrupted"
