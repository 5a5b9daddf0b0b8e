#!/usr/bin/env python3
"""Stability suite (issue 6): runs the extreme cases of stability_cases.py and writes, in --out,
  outcomes.csv  case, outcome, message, wall_s, expected, energy_balance_error,
                stress_control_error, max_kinetic_ratio, detail
  outcomes.md   the same as a Markdown table
Outcome is 'completed' (ran to its end, every output finite, energy balance and stress control
within the limits below) or 'refused' (stopped with exit status 1 or 2 and a message on stderr).
Anything else (a crash, a NaN or an infinite value in an output, a run that 'completes' with a
broken energy balance: a silent blow-up) is a defect: the script lists it and exits 1, and so
does a case whose outcome differs from the one it expects.

Errors reported for a completed DEM case:
  energy_balance_error  |work on the cell - (kinetic + potential change + dissipations)| /
                        the largest term, at the end of the run (dem-run's ledger)
  stress_control_error  mean |sigma_c - target| / sigma2 over the run for the stress-controlled
                        component (biaxial: sigma22, shear: sigma11)
For FEM cases: the last Newton residual is the solver's business; the check is finiteness.
"""
import argparse
import concurrent.futures as cf
import csv
import json
import math
import os
import subprocess
import sys
import time

import numpy as np

import stability_cases

# Beyond this a "completed" DEM run is a silent blow-up. The ledger's own discretization error is
# first order in dt with damping (2.8e-2 for frictionless flow at dt fraction 0.2; docs/stability.md).
ENERGY_LIMIT = 5e-2
STRESS_LIMIT = 5e-2  # dem-run warns beyond this (femdem::dem::kStressControlWarning)


def last_line(text):
    lines = [l.strip() for l in text.strip().splitlines()
             if l.strip() and "--help' for usage" not in l and "warning:" not in l]
    return lines[-1][:400] if lines else ""


def finite_csv(path):
    d = np.genfromtxt(path, delimiter=",", names=True)
    d = np.atleast_1d(d)
    for name in d.dtype.names:
        if not np.all(np.isfinite(d[name])):
            return d, name
    return d, None


def run_rev(bin_dir, out, case):
    folder = os.path.join(out, case["case"])
    os.makedirs(folder, exist_ok=True)
    config = {"n_grains": 100, "seed": 1}
    config.update(case["config"])
    cfg = os.path.join(folder, "rev.yaml")
    with open(cfg, "w") as f:
        json.dump(config, f)
    h5 = os.path.join(folder, "rev.h5")
    run = case["run"]
    start = time.perf_counter()
    p = subprocess.run([f"{bin_dir}/dem-pack", "--config", cfg, "--out", h5], capture_output=True, text=True)
    if p.returncode != 0:
        return dict(returncode=p.returncode, stderr=p.stderr, wall_s=time.perf_counter() - start,
                    stage="dem-pack")
    csv_path = os.path.join(folder, "run.csv")
    cmd = [f"{bin_dir}/dem-run", "--rev", h5, "--path", run["path"], "--strain", str(run["strain"]),
           "--inertial-number", str(run["inertial_number"]), "--csv", csv_path,
           "--output-every", str(run["strain"] / 100)]
    if "servo_periods" in run:
        cmd += ["--servo-periods", str(run["servo_periods"])]
    p = subprocess.run(cmd, capture_output=True, text=True)
    result = dict(returncode=p.returncode, stderr=p.stderr, wall_s=time.perf_counter() - start,
                  stage="dem-run")
    if p.returncode != 0:
        return result
    d, bad = finite_csv(csv_path)
    if bad:
        return dict(result, defect=f"non-finite values in column {bad} of {csv_path}")
    energy = float(abs(d["energy_balance_error"][-1]))
    keys = dict(l.split("=", 1) for l in p.stdout.splitlines() if "=" in l)
    # dem-run's own measure (every 50 steps); the isotropic path has no stress-controlled part.
    stress = float(keys["stress_control_error"]) if run["path"] != "isotropic" else float("nan")
    warning = next((l.strip() for l in p.stderr.splitlines() if "warning:" in l), "")
    reached = float(d["eps12"][-1] * -2 if run["path"] == "shear" else d["eps11"][-1])
    result.update(energy_balance_error=energy, stress_control_error=stress,
                  max_kinetic_ratio=float(np.max(d["kinetic_ratio"])),
                  detail=f"peak q/s2 {np.max(d['q_over_s2']):.3f}, final p/s2 {d['p_over_s2'][-1]:.3f}, "
                         f"strain {reached:.3f}, {int(d['dem_steps'][-1])} steps")
    if energy > ENERGY_LIMIT:
        result["defect"] = f"energy balance error {energy:.3g} > {ENERGY_LIMIT}"
    elif not math.isnan(stress) and stress > STRESS_LIMIT:
        if warning:  # reported to the user: a completed run with a diagnosis, not a silent one
            result["detail"] = warning + "; " + result["detail"]
        else:
            result["defect"] = f"stress-control error {stress:.3g} > {STRESS_LIMIT} without a warning"
    return result


def run_scene(bin_dir, out, case):
    folder = os.path.join(out, case["case"])
    os.makedirs(folder, exist_ok=True)
    scene = json.loads(json.dumps(case["scene"]))
    if "geo" in case:
        with open(os.path.join(folder, "mesh.geo"), "w") as f:
            f.write(case["geo"])
        scene["mesh"] = {"file": "mesh.geo"}
    path = os.path.join(folder, "scene.yaml")
    with open(path, "w") as f:
        json.dump(scene, f, indent=1)
    run_dir = os.path.join(folder, "run")
    cmd = ([f"{bin_dir}/fem-run", "--scene", path, "--out", run_dir, "--quiet", "--overwrite"]
           if case["kind"] == "fem"
           else [f"{bin_dir}/femdem", "run", "--scene", path, "--out", run_dir, "--threads", "1",
                 "--overwrite"])
    start = time.perf_counter()
    p = subprocess.run(cmd, capture_output=True, text=True)
    result = dict(returncode=p.returncode, stderr=p.stderr,
                  wall_s=time.perf_counter() - start, stage=os.path.basename(cmd[0]))
    history = os.path.join(run_dir, "history.csv")
    if os.path.exists(history):
        d, bad = finite_csv(history)
        if bad:
            result["defect"] = f"non-finite values in column {bad} of {history}"
        elif case["kind"] == "fem" and "top_fy" in d.dtype.names:
            result["detail"] = (f"{len(d)} increments, final top reaction {d['top_fy'][-1]:.4g}, "
                                f"Newton iterations {int(np.sum(d['newton_iterations']))}")
    if p.returncode == 0 and case["kind"] == "fem" and "detail" not in result:
        result["defect"] = "completed without a history"
    return result


def classify(case, r):
    if r.get("defect"):
        return "defect", r["defect"]
    if r["returncode"] == 0:
        return "completed", ""
    message = last_line(r["stderr"])
    if r["returncode"] in (1, 2) and message:
        return "refused", message if message.startswith(r["stage"]) else f"{r['stage']}: {message}"
    return "defect", f"{r['stage']} exited with {r['returncode']} ({message or 'no message'})"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bin", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--quick", action="store_true", help="leave out the cases marked quick: False")
    ap.add_argument("--only", nargs="*")
    ap.add_argument("--jobs", type=int, default=2)
    a = ap.parse_args()
    cases = [c for c in stability_cases.CASES if not a.quick or c.get("quick", True)]
    if a.only:
        cases = [c for c in cases if c["case"] in a.only]
    os.makedirs(a.out, exist_ok=True)

    def work(case):
        return run_rev(a.bin, a.out, case) if case["kind"] == "rev" else run_scene(a.bin, a.out, case)
    with cf.ThreadPoolExecutor(a.jobs) as pool:
        results = list(pool.map(work, cases))

    rows, problems = [], []
    for case, r in zip(cases, results):
        outcome, message = classify(case, r)
        rows.append(dict(case=case["case"], outcome=outcome, message=message, wall_s=f"{r['wall_s']:.2f}",
                         expected=case["expect"],
                         energy_balance_error=f"{r['energy_balance_error']:.3g}" if "energy_balance_error" in r else "",
                         stress_control_error=f"{r['stress_control_error']:.3g}" if "stress_control_error" in r else "",
                         max_kinetic_ratio=f"{r['max_kinetic_ratio']:.3g}" if "max_kinetic_ratio" in r else "",
                         detail=r.get("detail", "")))
        if outcome not in ("completed", "refused"):
            problems.append(f"{case['case']}: DEFECT: {message}")
        elif outcome != case["expect"]:
            problems.append(f"{case['case']}: {outcome}, expected {case['expect']} ({message})")
        elif case.get("expect_message") and case["expect_message"] not in message:
            # A refusal must keep saying what to change, not only what happened.
            problems.append(f"{case['case']}: message lacks '{case['expect_message']}' ({message})")

    fields = list(rows[0].keys())
    tmp = os.path.join(a.out, "outcomes.csv.tmp")
    with open(tmp, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=fields)
        w.writeheader()
        w.writerows(rows)
    os.replace(tmp, os.path.join(a.out, "outcomes.csv"))
    tmp = os.path.join(a.out, "outcomes.md.tmp")
    with open(tmp, "w") as f:
        f.write("| case | outcome | energy balance error | stress-control error | wall s | message / detail |\n"
                "|---|---|---|---|---|---|\n")
        for r in rows:
            text = (r["message"] or r["detail"]).replace("|", "\\|")
            f.write(f"| {r['case']} | {r['outcome']} | {r['energy_balance_error']} | "
                    f"{r['stress_control_error']} | {r['wall_s']} | {text} |\n")
    os.replace(tmp, os.path.join(a.out, "outcomes.md"))
    print(open(os.path.join(a.out, "outcomes.md")).read())
    if problems:
        print("stability: PROBLEMS\n  " + "\n  ".join(problems))
        return 1
    print(f"stability: all {len(rows)} cases completed or refused as expected")
    return 0


if __name__ == "__main__":
    sys.exit(main())
