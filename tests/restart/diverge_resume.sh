#!/bin/sh
# A forced Newton divergence (issue 7): tests/restart/data/diverge.yaml stops after cutting its
# first increment four times (dt 0.25 -> 0.03125, min_step_fraction 0.1) with exit status 1,
# OUT/diagnosis.txt naming the four Gauss points and why (the REV relaxation cap), and a
# checkpoint of the last converged increment; the same scene with workable settings resumes it
# only with --scene-changed, and then runs to the end.
# usage: diverge_resume.sh FEMDEM DATA_DIR WORK_DIR
set -u
femdem=$1 data=$2 work=$3
rm -rf "$work" && mkdir -p "$work"
fail() { echo "FAIL: $*"; exit 1; }

"$femdem" run --scene "$data/diverge.yaml" --out "$work/run" --quiet > /dev/null 2> "$work/err.txt"
status=$?
cat "$work/err.txt"
[ $status -eq 1 ] || fail "exit status $status, expected 1"
grep -q "diagnosis in $work/run/diagnosis.txt" "$work/err.txt" || fail "stderr does not name the diagnosis"
d="$work/run/diagnosis.txt"
for dt in 0.25 0.125 0.0625 0.03125; do
  grep -q "dt = $dt: max_iterations reached" "$d" || fail "no attempt with dt = $dt in the diagnosis"
done
grep -q "below the minimum 0.025" "$d" || fail "the diagnosis does not give the minimum step"
[ "$(grep -c "('dem_rev'): relaxation not settled: 3 steps, the cap max_relax_steps = 3" "$d")" -eq 4 ] ||
  fail "the diagnosis does not flag the 4 Gauss points' REVs"
grep -q "law.relaxation.max_steps" "$d" || fail "the diagnosis does not say what to change"
last=$(tail -1 "$work/run/history.csv" | cut -d, -f1)
grep -q "^increment = $last\$" "$work/run/checkpoints/manifest.txt" ||
  fail "the checkpoint is not the last converged increment ($last)"

# The settings fixed: relaxation and Newton as in tests/couple/data/tiny.yaml.
sed -e 's/max_steps: 3}/max_steps: 200}/' \
    -e 's/residual_tolerance: 1.0e-6, max_iterations: 1/residual_tolerance: 2.0e-2, max_iterations: 30/' \
    "$data/diverge.yaml" > "$work/fixed.yaml"
"$femdem" run --resume "$work/run" --scene "$work/fixed.yaml" --quiet > /dev/null 2> "$work/err2.txt"
[ $? -eq 1 ] && grep -q "differs from the scene the checkpoint" "$work/err2.txt" ||
  fail "a changed scene was accepted without --scene-changed"
"$femdem" run --resume "$work/run" --scene "$work/fixed.yaml" --scene-changed --quiet > "$work/out.txt" ||
  fail "the resumed run with fixed settings failed"
cat "$work/out.txt"
tail -1 "$work/run/history.csv" | cut -d, -f3 | grep -q "^0.004$" || fail "the resumed run did not reach eps11 = 0.004"
echo "divergence: step cut to the minimum, diagnosed, checkpointed, resumed with fixed settings"
