#!/bin/sh
# The quick paper scene with REVs in static equilibrium (docs/couple.md §1, "REVs in static
# equilibrium"): workflows/paper-biaxial/quick.yaml with law.rev_solver: static (the dynamic
# drive's keys removed), Newton tolerance 1e-4, to a nominal 1.25 % in 5 increments; then each
# accepted increment's residual_ratio and Newton iterations plotted
# (docs/img/femdem-quick-static-residuals.png). The run stops where P(F) jumps (no step cut
# removes the residual there): its exit status is not the benchmark's.
#   sh bench/couple/static_rev_residuals.sh BUILD OUT [THREADS]
set -eu
build=$1 out=$2 threads=${3:-2}
root=$(dirname "$0")/../..
mkdir -p "$out"
sed -e 's/loading: {axial_strain: 0.05, increments: 20}/loading: {axial_strain: 0.0125, increments: 5}/' \
    -e 's/  inertial_number: 1.0e-3/  rev_solver: static/' -e '/relaxation:/d' \
    -e 's/residual_tolerance: 2.0e-2/residual_tolerance: 1.0e-4/' \
    "$root/workflows/paper-biaxial/quick.yaml" > "$out/quick_static.yaml"
grep -q "rev_solver: static" "$out/quick_static.yaml" || { echo "FAIL: scene not edited"; exit 1; }
"$build/bin/femdem" run --scene "$out/quick_static.yaml" --out "$out/run" --threads "$threads" \
  --overwrite > "$out/run.log" 2>&1 || tail -3 "$out/run.log"
python3 - "$out/run/history.csv" "$out/residuals.png" <<'PY'
import csv, sys
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
rows = list(csv.DictReader(open(sys.argv[1])))[1:]
eps = [100 * float(r["eps11"]) for r in rows]
fig, (a, b) = plt.subplots(2, 1, figsize=(6, 5), sharex=True)
a.semilogy(eps, [float(r["residual_ratio"]) for r in rows], "o-", label="accepted |R| / ref")
a.axhline(1e-4, color="k", ls="--", lw=0.8, label="tolerance 1e-4")
a.set_ylabel("|R| / ref")
a.legend()
b.plot(eps, [int(r["newton_iterations"]) for r in rows], "s-", label="Newton iterations")
b.plot(eps, [int(r["cuts"]) for r in rows], "^-", label="step cuts")
b.set_xlabel("axial strain eps11 (%)")
b.legend()
fig.suptitle("quick paper scene, static REVs: every accepted increment")
fig.tight_layout()
fig.savefig(sys.argv[2], dpi=110)
for r in rows:
    print(r["increment"], r["eps11"], r["q_over_s2"], r["newton_iterations"], r["cuts"],
          r["residual_ratio"], r["max_residual"])
PY
