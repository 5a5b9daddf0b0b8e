#!/usr/bin/env python3
"""REV study driver: runs dem-pack / dem-run over seeds, p*, inertial numbers and time-step
fractions, then reports peak q/sigma2 statistics and error against run time.

Error definition: for each seed, the reference is the finest setting (smallest inertial number
with the smallest time-step fraction); the error of a run is
  * peak:  |peak q - peak q_ref| / peak q_ref
  * curve: relative L2 distance of q/sigma2(eps11) to the reference curve over the common range
averaged over the seeds. The seed-to-seed scatter (sample standard deviation of the peak at the
reference setting) is reported next to it: an error below the scatter is sampling noise.
"""
import argparse
import concurrent.futures as cf
import csv
import itertools
import os
import subprocess
import time

import numpy as np


def run(cmd):
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)


def pack(bin_dir, out, grains, seed, p_star, dt_fraction):
    cfg = os.path.join(out, f"rev-n{grains}-s{seed}-p{p_star}-dt{dt_fraction}.yaml")
    with open(cfg, "w") as f:
        f.write(f"n_grains: {grains}\nseed: {seed}\np_star: {p_star}\ndt_fraction: {dt_fraction}\n")
    h5 = cfg.replace(".yaml", ".h5")
    run([f"{bin_dir}/dem-pack", "--config", cfg, "--out", h5])
    return h5


def biaxial(bin_dir, rev, inertial, strain, tag, dt_scale=1.0):
    out_csv = rev.replace(".h5", f"-I{inertial}-dt{dt_scale:g}.csv")
    start = time.perf_counter()
    run([f"{bin_dir}/dem-run", "--rev", rev, "--path", "biaxial", "--strain", str(strain),
         "--inertial-number", str(inertial), "--output-every", "0.0005", "--csv", out_csv,
         "--time-step-scale", str(dt_scale)])
    wall = time.perf_counter() - start
    d = np.genfromtxt(out_csv, delimiter=",", names=True)
    return dict(tag, csv=out_csv, wall_s=wall, peak=float(d["q_over_s2"].max()),
                eps11=d["eps11"], q=d["q_over_s2"], epsv_end=float(d["epsv"][-1]))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bin", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--grains", type=int, default=400)
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3])
    ap.add_argument("--inertial", type=float, nargs="+", default=[4e-3, 2e-3, 1e-3, 5e-4, 2.5e-4])
    ap.add_argument("--dt-fractions", type=float, nargs="+", default=[0.1, 0.2, 0.3])
    ap.add_argument("--strain", type=float, default=0.06)
    ap.add_argument("--jobs", type=int, default=2)
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    dt_default = 0.2
    i_default = 1e-3

    # Preparations at the default time step, cohesive and cohesionless (the same packings). The
    # time-step sweep loads the same packings with a scaled time step (dem-run
    # --time-step-scale): it measures the numerics of the loading, not a change of sample.
    preps = [(s, 1.0, dt_default) for s in a.seeds] + [(s, 0.0, dt_default) for s in a.seeds]
    with cf.ThreadPoolExecutor(a.jobs) as pool:
        revs = dict(zip(preps, pool.map(lambda p: pack(a.bin, a.out, a.grains, *p), preps)))

    jobs = []
    for s in a.seeds:
        for inertial in a.inertial:  # inertial-number sweep at the default dt fraction
            jobs.append((revs[(s, 1.0, dt_default)], inertial, dict(seed=s, p_star=1.0, dt_fraction=dt_default, inertial=inertial, study="inertial_number")))
        for f in a.dt_fractions:  # dt sweep at the smallest inertial number and at the default
            for inertial in sorted({min(a.inertial), i_default}):
                jobs.append((revs[(s, 1.0, dt_default)], inertial, dict(seed=s, p_star=1.0, dt_fraction=f, inertial=inertial, study="dt_fraction")))
        jobs.append((revs[(s, 0.0, dt_default)], i_default, dict(seed=s, p_star=0.0, dt_fraction=dt_default, inertial=i_default, study="cohesion")))
    with cf.ThreadPoolExecutor(a.jobs) as pool:
        results = list(pool.map(lambda j: biaxial(a.bin, j[0], j[1], a.strain, j[2], j[2]["dt_fraction"] / dt_default), jobs))

    # De-duplicate identical settings (the default appears in two sweeps).
    unique = {}
    for r in results:
        unique[(r["seed"], r["p_star"], r["dt_fraction"], r["inertial"])] = r
    runs = list(unique.values())
    f_ref, i_ref = min(a.dt_fractions), min(a.inertial)

    def curve_error(r, ref):
        grid = np.linspace(0.0, min(r["eps11"][-1], ref["eps11"][-1]), 400)
        qa = np.interp(grid, r["eps11"], r["q"])
        qb = np.interp(grid, ref["eps11"], ref["q"])
        return float(np.linalg.norm(qa - qb) / np.linalg.norm(qb))

    rows = []
    for r in runs:
        if r["p_star"] != 1.0:
            continue
        ref = unique[(r["seed"], 1.0, f_ref, i_ref)]
        rows.append(dict(seed=r["seed"], dt_fraction=r["dt_fraction"], inertial=r["inertial"],
                         peak=r["peak"], peak_error=abs(r["peak"] - ref["peak"]) / ref["peak"],
                         curve_error=curve_error(r, ref), wall_s=r["wall_s"], epsv_end=r["epsv_end"]))
    with open(os.path.join(a.out, "runs.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()) + ["p_star"])
        w.writeheader()
        for row in rows:
            w.writerow(dict(row, p_star=1.0))
        for r in runs:
            if r["p_star"] == 0.0:
                w.writerow(dict(seed=r["seed"], dt_fraction=r["dt_fraction"], inertial=r["inertial"], peak=r["peak"],
                                peak_error="", curve_error="", wall_s=r["wall_s"], epsv_end=r["epsv_end"], p_star=0.0))

    # Summary: mean over seeds per setting.
    settings = sorted({(row["dt_fraction"], row["inertial"]) for row in rows})
    table = []
    for f, i in settings:
        sel = [row for row in rows if row["dt_fraction"] == f and row["inertial"] == i]
        table.append(dict(dt_fraction=f, inertial=i, peak=np.mean([s["peak"] for s in sel]),
                          peak_error=np.mean([s["peak_error"] for s in sel]),
                          curve_error=np.mean([s["curve_error"] for s in sel]),
                          wall_s=np.mean([s["wall_s"] for s in sel])))
    ref_peaks = [unique[(s, 1.0, f_ref, i_ref)]["peak"] for s in a.seeds]
    def_peaks = [unique[(s, 1.0, dt_default, i_default)]["peak"] for s in a.seeds]
    coh_peaks = [unique[(s, 0.0, dt_default, i_default)]["peak"] for s in a.seeds]
    scatter = float(np.std(def_peaks, ddof=1)) if len(a.seeds) > 1 else float("nan")
    with open(os.path.join(a.out, "summary.md"), "w") as f:
        f.write(f"# REV study: {a.grains} grains, seeds {a.seeds}, biaxial to eps11 = {a.strain}\n\n")
        f.write(f"Machine: {os.uname().nodename}, {os.cpu_count()} cores; one dem-run per core.\n\n")
        f.write("## Cohesion\n\n| | mean peak q/sigma2 | std over seeds |\n|---|---|---|\n")
        f.write(f"| p* = 1 | {np.mean(def_peaks):.3f} | {np.std(def_peaks, ddof=1):.3f} |\n")
        f.write(f"| p* = 0 | {np.mean(coh_peaks):.3f} | {np.std(coh_peaks, ddof=1):.3f} |\n\n")
        f.write(f"Margin of the cemented peak: {np.mean(def_peaks) - np.mean(coh_peaks):.3f} "
                f"(per seed: {', '.join(f'{x - y:.3f}' for x, y in zip(def_peaks, coh_peaks))}).\n\n")
        f.write(f"## Error against run time (reference: dt_fraction {f_ref}, I = {i_ref}; mean over seeds)\n\n")
        f.write(f"Seed-to-seed scatter of the peak at the default setting: {scatter:.3f} "
                f"(relative {scatter / np.mean(def_peaks):.3f}).\n\n")
        ref_mean = np.mean(ref_peaks)
        f.write(f"Standard error of a {len(a.seeds)}-seed mean peak: {scatter / np.sqrt(len(a.seeds)):.3f}: "
                "a bias of the mean peak below it is not resolved by this study.\n\n")
        f.write("| dt_fraction | inertial number | mean peak q/sigma2 | bias of the mean peak | per-seed peak error | per-seed curve error (rel. L2) | wall s per run |\n|---|---|---|---|---|---|---|\n")
        for t in table:
            f.write(f"| {t['dt_fraction']} | {t['inertial']:g} | {t['peak']:.3f} | {abs(t['peak'] - ref_mean) / ref_mean:.4f} | {t['peak_error']:.4f} | {t['curve_error']:.4f} | {t['wall_s']:.2f} |\n")
        f.write("\nPer-seed errors compare trajectories of the same packing: past the peak a granular REV is chaotic, so they "
                "measure sensitivity as much as accuracy; the bias of the mean is the accuracy.\n")
    print(open(os.path.join(a.out, "summary.md")).read())

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    for k, metric in enumerate(["peak_error", "curve_error"]):
        for f in a.dt_fractions:
            pts = sorted([t for t in table if t["dt_fraction"] == f and not (f == f_ref and t["inertial"] == i_ref)], key=lambda t: t["wall_s"])
            if pts:
                ax[k].loglog([t["wall_s"] for t in pts], [max(t[metric], 1e-5) for t in pts], "o-", label=f"dt fraction {f}")
                for t in pts:
                    ax[k].annotate(f"I={t['inertial']:g}", (t["wall_s"], max(t[metric], 1e-5)), fontsize=7)
        if metric == "peak_error":
            ax[k].axhline(scatter / np.mean(def_peaks), color="gray", ls="--", label="seed scatter")
        ax[k].set_xlabel("wall time per run (s)")
        ax[k].set_ylabel("relative error of the peak q/σ2" if k == 0 else "relative L2 error of q/σ2(ε11)")
        ax[k].legend(fontsize=8)
        ax[k].grid(True, which="both", alpha=0.3)
    fig.suptitle(f"REV of {a.grains} grains: error against run time (mean over {len(a.seeds)} seeds)")
    fig.tight_layout()
    fig.savefig(os.path.join(a.out, "error_vs_time.png"), dpi=120)


if __name__ == "__main__":
    main()
