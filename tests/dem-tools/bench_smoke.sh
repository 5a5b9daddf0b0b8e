#!/usr/bin/env bash
# usage: bench_smoke.sh DEM_PACK DEM_BENCH WORK_DIR
set -euo pipefail
pack="$1" bench="$2" work="$3"
mkdir -p "$work"
rev="$work/bench_smoke.h5"
"$pack" --out "$rev" --n-grains 200 > /dev/null
out="$("$bench" --rev "$rev" --steps 60 --warmup 20 --repeats 3 --chunks 3)"
for key in us_per_step us_per_step_median cpu_us_per_step ns_per_contact_step contacts pairs \
           list_builds state_bytes time_step grains; do
  line="$(grep -E "^$key=" <<< "$out")" || { echo "missing key $key in:"; echo "$out"; exit 1; }
  value="${line#*=}"
  [[ "$value" =~ ^[0-9.eE+-]+$ ]] || { echo "bad value for $key: '$value'"; exit 1; }
done
[[ "$(grep -c '^repeat=' <<< "$out")" == 3 ]] || { echo "expected 3 repeat lines"; exit 1; }
grep -q '^grains=200$' <<< "$out" || { echo "wrong grain count"; exit 1; }
grep -qE '^kernel=(scalar|avx512)$' <<< "$out" || { echo "missing kernel= line"; exit 1; }
# Both contact loops give the same trajectory: the same contact and pair counts.
scalar="$("$bench" --rev "$rev" --steps 60 --warmup 20 --repeats 1 --chunks 3 --kernel scalar)"
grep -q '^kernel=scalar$' <<< "$scalar" || { echo "--kernel scalar not taken"; exit 1; }
if grep -q '^kernel=avx512$' <<< "$out"; then
  vector="$("$bench" --rev "$rev" --steps 60 --warmup 20 --repeats 1 --chunks 3 --kernel avx512)"
  for key in contacts pairs list_builds; do
    [[ "$(grep "^$key=" <<< "$scalar")" == "$(grep "^$key=" <<< "$vector")" ]] \
      || { echo "$key differs between the kernels"; exit 1; }
  done
fi
set +e
"$bench" --steps 10 > /dev/null 2>&1; [[ $? == 2 ]] || { echo "missing --rev must exit 2"; exit 1; }
"$bench" --rev "$rev" --steps 0 > /dev/null 2>&1; [[ $? == 2 ]] || { echo "--steps 0 must exit 2"; exit 1; }
"$bench" --rev "$work/none.h5" --steps 10 > /dev/null 2>&1; [[ $? == 1 ]] || { echo "missing file must exit 1"; exit 1; }
msg="$("$bench" --rev "$rev" --steps 10 --kernel sse 2>&1 > /dev/null)"; [[ $? == 2 ]] || { echo "--kernel sse must exit 2"; exit 1; }
grep -q "automatic, scalar or avx512" <<< "$msg" || { echo "--kernel sse: message '$msg' does not list the kernels"; exit 1; }
echo "dem-bench smoke test passed"
