#!/usr/bin/env python3
"""Error against run time of the numerical settings (issue 6): runs the sweeps of study_table.py
and writes, in --out,
  error_vs_time.csv  one line per (study, setting, error metric): study, kind, parameter, value,
                     error_metric, error, wall_s, cpu_s, status, message, seeds, peak (mean over
                     seeds: q/sigma2, or the FEM reaction), seed_scatter, reference
  summary.md         one table per study
  pareto.png         log-log error against wall time per run, Pareto front of each study

Errors are relative to the study's reference setting (its finest value):
  peak_q        |peak q/sigma2 - reference| / reference        (REV: of the mean over seeds)
  curve_q_L2    relative L2 distance of the q/sigma2(eps11) curve on the common strain range
  epsv_L2       the same for the volumetric strain curve epsv(eps11)
  reaction_L2   FEMxDEM and FEM: the same for the top reaction force (per unit width) curve
  peak_reaction FEM: relative error of the peak reaction
For REV studies with several seeds the curves are averaged over the seeds first, so the error is
the bias of the seed mean; seed_scatter (std of the peak over seeds / mean) is the sampling noise
it must be compared with. A run that fails is a line with status 'failed', its message and no
error (never hidden).
"""
import argparse
import concurrent.futures as cf
import copy
import csv
import json
import os
import subprocess
import sys
import time

import numpy as np

import study_table

HERE = os.path.dirname(os.path.abspath(__file__))
DT_PREPARATION = 0.2  # the packings are prepared at the default fraction; dt sweeps scale it


def key_of(value):
    return json.dumps(value)


def label_of(value):
    # Nested lists (the weak cells that follow a mesh size) are left out of the label.
    if isinstance(value, list):
        return "/".join(label_of(v) for v in value if not isinstance(v, list))
    return f"{value:g}" if isinstance(value, float) else str(value)


def parameter_label(parameter):
    return "+".join(parameter) if isinstance(parameter, list) else parameter


def set_key(tree, dotted, value):
    parts = dotted.split(".")
    node = tree
    for p in parts[:-1]:
        node = node[int(p)] if isinstance(node, list) else node.setdefault(p, {})
    last = parts[-1]
    if isinstance(node, list):
        node[int(last)] = value
    else:
        node[last] = value


def assign(tree, parameter, value):
    if isinstance(parameter, list):
        for p, v in zip(parameter, value):
            set_key(tree, p, v)
    else:
        set_key(tree, parameter, value)


def last_line(text):
    lines = [l for l in text.strip().splitlines() if l.strip()]
    return lines[-1][:300] if lines else ""


class Finished:
    """A finished child process: exit status, output, and its own wall and CPU time."""
    def __init__(self, returncode, stdout, stderr, wall_s, cpu_s):
        self.returncode, self.stdout, self.stderr = returncode, stdout, stderr
        self.wall_s, self.cpu_s = wall_s, cpu_s


def timed_run(cmd, timeout):
    """Runs cmd; returns a Finished, or None after `timeout` seconds (the child is killed).
    The CPU time (user + system, from wait4) is the child's alone: on a shared machine it is a
    steadier measure of a run's cost than the wall time."""
    import tempfile
    import threading
    with tempfile.TemporaryFile("w+") as out, tempfile.TemporaryFile("w+") as err:
        start = time.perf_counter()
        proc = subprocess.Popen(cmd, stdout=out, stderr=err, text=True)
        timer = threading.Timer(timeout, proc.kill)
        timer.start()
        _, status, usage = os.wait4(proc.pid, 0)
        timer.cancel()
        proc.returncode = os.waitstatus_to_exitcode(status)
        wall = time.perf_counter() - start
        if wall >= timeout:
            return None
        out.seek(0)
        err.seek(0)
        return Finished(proc.returncode, out.read(), err.read(), wall, usage.ru_utime + usage.ru_stime)


def relative_l2(x, y, x_ref, y_ref):
    top = min(x[-1], x_ref[-1])
    if not top > 0:
        return float("nan")
    grid = np.linspace(0.0, top, 400)
    a = np.interp(grid, x, y)
    b = np.interp(grid, x_ref, y_ref)
    return float(np.linalg.norm(a - b) / max(np.linalg.norm(b), 1e-300))


# ---------------------------------------------------------------------------------------------
# REV runs: dem-pack + dem-run biaxial.
REV_RUN_OPTIONS = {"inertial_number", "servo_periods", "strain"}


def rev_setting(study, value):
    setting = dict(n_grains=400, strain=0.06, inertial_number=1e-3, dt_fraction=DT_PREPARATION)
    setting.update(study.get("base", {}))
    setting[study["parameter"]] = value
    return setting


def pack(bin_dir, out, config):
    name = "rev-" + "-".join(f"{k}{v}" for k, v in sorted(config.items()))
    cfg = os.path.join(out, "revs", name + ".yaml")
    h5 = cfg.replace(".yaml", ".h5")
    if os.path.exists(h5):
        return h5
    os.makedirs(os.path.dirname(cfg), exist_ok=True)
    with open(cfg, "w") as f:
        f.write("".join(f"{k}: {v}\n" for k, v in sorted(config.items())))
    subprocess.run([f"{bin_dir}/dem-pack", "--config", cfg, "--out", h5 + ".part"], check=True,
                   stdout=subprocess.DEVNULL)
    os.replace(h5 + ".part", h5)
    return h5


def rev_config(setting, seed):
    config = {k: v for k, v in setting.items() if k not in REV_RUN_OPTIONS and k != "dt_fraction"}
    config["seed"] = seed
    config["dt_fraction"] = DT_PREPARATION
    return config


def run_rev(bin_dir, out, study, value, seed, timeout):
    setting = rev_setting(study, value)
    h5 = pack(bin_dir, out, rev_config(setting, seed))
    csv_path = os.path.join(out, study["study"], f"{label_of(value)}-s{seed}.csv")
    os.makedirs(os.path.dirname(csv_path), exist_ok=True)
    cmd = [f"{bin_dir}/dem-run", "--rev", h5, "--path", "biaxial", "--strain", str(setting["strain"]),
           "--inertial-number", str(setting["inertial_number"]), "--output-every", "0.0005",
           "--time-step-scale", str(setting["dt_fraction"] / DT_PREPARATION), "--csv", csv_path]
    if "servo_periods" in setting:
        cmd += ["--servo-periods", str(setting["servo_periods"])]
    p = timed_run(cmd, timeout)
    if p is None:
        return dict(status="failed", message=f"timed out after {timeout:g} s", wall_s=timeout, cpu_s=timeout)
    wall, cpu = p.wall_s, p.cpu_s
    if p.returncode != 0:
        return dict(status="failed", message=last_line(p.stderr), wall_s=wall, cpu_s=cpu)
    d = np.genfromtxt(csv_path, delimiter=",", names=True)
    return dict(status="completed", message="", wall_s=wall, cpu_s=cpu, eps11=d["eps11"], q=d["q_over_s2"],
                epsv=d["epsv"], peak=float(d["q_over_s2"].max()))


def rev_errors(runs, ref_runs):
    """Errors of the seed-mean response against the reference's seed mean."""
    def mean_curves(rs):
        top = min(r["eps11"][-1] for r in rs)
        grid = np.linspace(0.0, top, 400)
        q = np.mean([np.interp(grid, r["eps11"], r["q"]) for r in rs], axis=0)
        v = np.mean([np.interp(grid, r["eps11"], r["epsv"]) for r in rs], axis=0)
        return grid, q, v
    g, q, v = mean_curves(runs)
    gr, qr, vr = mean_curves(ref_runs)
    peak = np.mean([r["peak"] for r in runs])
    peak_ref = np.mean([r["peak"] for r in ref_runs])
    return {"peak_q": abs(peak - peak_ref) / peak_ref, "curve_q_L2": relative_l2(g, q, gr, qr),
            "epsv_L2": relative_l2(g, v, gr, vr)}


# ---------------------------------------------------------------------------------------------
# FEMxDEM (femdem run) and FEM (fem-run) runs on a scene made from the base scene.
def build_scene(study, value):
    scene = copy.deepcopy(study_table.BASE_FEMDEM if study["kind"] == "femdem" else study_table.BASE_FEM)
    for k, v in study.get("base", {}).items():
        set_key(scene, k, v)
    assign(scene, study["parameter"], value)
    return scene


def run_scene(bin_dir, out, study, value, timeout):
    kind = study["kind"]
    scene = build_scene(study, value)
    folder = os.path.join(out, study["study"], label_of(value).replace("/", "-").replace(" ", ""))
    os.makedirs(folder, exist_ok=True)
    scene_path = os.path.join(folder, "scene.yaml")
    with open(scene_path, "w") as f:
        json.dump(scene, f, indent=1)  # JSON is YAML
    run_dir = os.path.join(folder, "run")
    cmd = ([f"{bin_dir}/femdem", "run", "--scene", scene_path, "--out", run_dir, "--threads", "1",
            "--overwrite"]
           if kind == "femdem" else [f"{bin_dir}/fem-run", "--scene", scene_path, "--out", run_dir,
                                      "--quiet", "--overwrite"])
    p = timed_run(cmd, timeout)
    if p is None:
        return dict(status="failed", message=f"timed out after {timeout:g} s", wall_s=timeout, cpu_s=timeout)
    wall, cpu = p.wall_s, p.cpu_s
    history = os.path.join(run_dir, "history.csv")
    if not os.path.exists(history):
        return dict(status="failed", message=last_line(p.stderr) or f"exit {p.returncode}",
                    wall_s=wall, cpu_s=cpu)
    d = np.genfromtxt(history, delimiter=",", names=True)
    d = np.atleast_1d(d)
    if kind == "femdem":
        target = scene["loading"]["axial_strain"]
        x, reaction, q, epsv = d["eps11"], d["sigma1"], d["q_over_s2"], d["epsv"]
    else:
        compress = d["time"] >= 1.0 - 1e-12  # the confining stage ends at time 1
        width = scene["mesh"]["rectangle"]["width"]
        height = scene["mesh"]["rectangle"]["height"]
        target = 0.01 / height
        x = -d["top_uy"][compress] / height
        x = x - x[0]
        reaction = -d["top_fy"][compress] / width
        q, epsv = None, None
    reached = float(x[-1]) if len(x) else 0.0
    result = dict(wall_s=wall, cpu_s=cpu, x=x, reaction=reaction, q=q, epsv=epsv, reached=reached,
                  peak=float(np.max(q if q is not None else reaction)))
    if p.returncode != 0 or reached < 0.999 * target:
        result.update(status="failed", message=(last_line(p.stderr) or last_line(p.stdout) or
                      f"exit {p.returncode}") + f" (reached eps11 = {reached:.4g} of {target:g})")
    else:
        result.update(status="completed", message="")
    return result


def scene_errors(run, ref):
    e = {"reaction_L2": relative_l2(run["x"], run["reaction"], ref["x"], ref["reaction"])}
    if run["q"] is not None:
        e["peak_q"] = abs(run["peak"] - ref["peak"]) / ref["peak"]
        e["curve_q_L2"] = relative_l2(run["x"], run["q"], ref["x"], ref["q"])
        e["epsv_L2"] = relative_l2(run["x"], run["epsv"], ref["x"], ref["epsv"])
    else:
        e["peak_reaction"] = abs(run["peak"] - ref["peak"]) / ref["peak"]
    return e


# ---------------------------------------------------------------------------------------------
def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bin", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--table", choices=["quick", "full"], default="quick")
    ap.add_argument("--only", nargs="*", help="run only these studies")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--timeout", type=float, default=1800, help="seconds per run before it counts as failed")
    a = ap.parse_args()
    table = study_table.QUICK if a.table == "quick" else study_table.FULL
    if a.only:
        table = [s for s in table if s["study"] in a.only]
    os.makedirs(a.out, exist_ok=True)
    active = [s for s in table if s.get("enabled", True)]

    # Packings first (shared by the REV studies), then every run, all in one pool.
    configs = {}
    for s in active:
        if s["kind"] == "rev":
            for v in s["values"]:
                for seed in s["seeds"]:
                    c = rev_config(rev_setting(s, v), seed)
                    configs[key_of(c)] = c
    with cf.ThreadPoolExecutor(a.jobs) as pool:
        list(pool.map(lambda c: pack(a.bin, a.out, c), configs.values()))

    # Every (study, value, seed); identical runs (the default setting appears in several
    # studies) are run once and shared.
    jobs, unique = [], {}
    for s in active:
        for v in s["values"]:
            for seed in (s["seeds"] if s["kind"] == "rev" else [None]):
                if s["kind"] == "rev":
                    setting = rev_setting(s, v)
                    same = key_of(["rev", rev_config(setting, seed),
                                   {k: setting.get(k) for k in sorted(REV_RUN_OPTIONS | {"dt_fraction"})}])
                else:
                    same = key_of([s["kind"], build_scene(s, v)])
                jobs.append((s, v, seed, same))
                unique.setdefault(same, (s, v, seed))
    # Longest first (femdem), so the pool is not left with one long run at the end.
    order = sorted(unique, key=lambda k: {"femdem": 0, "fem": 1, "rev": 2}[unique[k][0]["kind"]])
    def work(key):
        s, v, seed = unique[key]
        return (run_rev(a.bin, a.out, s, v, seed, a.timeout) if s["kind"] == "rev"
                else run_scene(a.bin, a.out, s, v, a.timeout))
    start = time.perf_counter()
    with cf.ThreadPoolExecutor(a.jobs) as pool:
        done = dict(zip(order, pool.map(work, order)))
    total_wall = time.perf_counter() - start
    results = [done[j[3]] for j in jobs]
    by_setting = {}
    for (s, v, seed, _), r in zip(jobs, results):
        by_setting.setdefault((s["study"], key_of(v)), []).append(r)

    rows = []
    for s in active:
        ref_runs = by_setting[(s["study"], key_of(s["reference"]))]
        ref_ok = all(r["status"] == "completed" for r in ref_runs)
        for v in s["values"]:
            runs = by_setting[(s["study"], key_of(v))]
            failed = [r for r in runs if r["status"] != "completed"]
            base = dict(study=s["study"], kind=s["kind"], parameter=parameter_label(s["parameter"]),
                        value=label_of(v), wall_s=np.mean([r["wall_s"] for r in runs]),
                        cpu_s=np.mean([r["cpu_s"] for r in runs]),
                        seeds=len(runs), reference=label_of(s["reference"]))
            peaks = [r["peak"] for r in runs if r["status"] == "completed"]
            base["peak"] = float(np.mean(peaks)) if peaks else ""
            base["seed_scatter"] = (float(np.std(peaks, ddof=1) / np.mean(peaks))
                                    if s["kind"] == "rev" and len(peaks) > 1 else "")
            if failed:
                rows.append(dict(base, error_metric="", error="", status="failed",
                                 message="; ".join(sorted({r["message"] for r in failed}))))
                continue
            if not ref_ok:
                rows.append(dict(base, error_metric="", error="", status="completed",
                                 message="reference setting failed: no error"))
                continue
            errors = rev_errors(runs, ref_runs) if s["kind"] == "rev" else scene_errors(runs[0], ref_runs[0])
            for metric, e in errors.items():
                rows.append(dict(base, error_metric=metric, error=e, status="completed", message=""))

    fields = ["study", "kind", "parameter", "value", "error_metric", "error", "wall_s", "cpu_s", "status",
              "message", "seeds", "peak", "seed_scatter", "reference"]
    tmp = os.path.join(a.out, "error_vs_time.csv.tmp")
    with open(tmp, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=fields)
        w.writeheader()
        for r in rows:
            w.writerow({k: (f"{r[k]:.6g}" if isinstance(r[k], float) else r[k]) for k in fields})
    os.replace(tmp, os.path.join(a.out, "error_vs_time.csv"))
    write_summary(a, table, rows, total_wall)
    plot(a.out, rows)
    failed = [r for r in rows if r["status"] == "failed"]
    print(f"studies: {len(rows)} rows, {len(failed)} failed settings, {total_wall:.1f} s of runs")
    print(open(os.path.join(a.out, "summary.md")).read())


def write_summary(a, table, rows, total_wall):
    tmp = os.path.join(a.out, "summary.md.tmp")
    with open(tmp, "w") as f:
        f.write(f"# Error against run time ({a.table} table)\n\n")
        cpu = ""
        try:
            cpu = next(l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name"))
        except (OSError, StopIteration):
            pass
        f.write(f"Machine: {os.uname().nodename}, {os.cpu_count()} cores ({cpu}), shared; "
                f"{a.jobs} runs at a time, one thread each; {total_wall:.0f} s of runs in all. "
                "Wall and CPU times are per run (the mean over seeds for the REV studies); a setting "
                "shared by several studies is run once. The plot uses the CPU time: on a shared "
                "machine it is the steadier measure of what a run costs.\n\n")
        for s in table:
            f.write(f"## {s['study']} ({s['kind']}: {parameter_label(s['parameter'])})\n\n")
            if not s.get("enabled", True):
                f.write(f"Not run: {s['reason']}.\n\n")
                continue
            mine = [r for r in rows if r["study"] == s["study"]]
            metrics = sorted({r["error_metric"] for r in mine if r["error_metric"]})
            f.write(f"Reference: {label_of(s['reference'])}"
                    + (f"; {len(s['seeds'])} seeds, errors of the seed mean" if s["kind"] == "rev" else "")
                    + ".\n\n")
            head = ["value", "wall s", "CPU s", "peak"] + metrics + (["seed scatter"] if s["kind"] == "rev" else []) + ["status"]
            f.write("| " + " | ".join(head) + " |\n|" + "---|" * len(head) + "\n")
            for v in s["values"]:
                sel = [r for r in mine if r["value"] == label_of(v)]
                r0 = sel[0]
                cells = [label_of(v), f"{r0['wall_s']:.2f}", f"{r0['cpu_s']:.2f}",
                         f"{r0['peak']:.4g}" if r0["peak"] != "" else ""]
                for m in metrics:
                    e = [r["error"] for r in sel if r["error_metric"] == m]
                    cells.append(f"{e[0]:.4f}" if e else "")
                if s["kind"] == "rev":
                    cells.append(f"{r0['seed_scatter']:.4f}" if r0["seed_scatter"] != "" else "")
                cells.append(r0["status"] + (f": {r0['message']}" if r0["message"] else ""))
                f.write("| " + " | ".join(cells) + " |\n")
            f.write("\n")
    os.replace(tmp, os.path.join(a.out, "summary.md"))


def plot(out, rows):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    panels = [("peak", ["peak_q", "peak_reaction"]), ("curve", ["curve_q_L2", "reaction_L2"])]
    fig, axes = plt.subplots(1, 2, figsize=(12, 5))
    studies = sorted({r["study"] for r in rows})
    colors = {s: plt.cm.tab20(i % 20) for i, s in enumerate(studies)}
    for ax, (name, metrics) in zip(axes, panels):
        for s in studies:
            for m in metrics:
                pts = sorted([(r["cpu_s"], r["error"], r["value"]) for r in rows
                              if r["study"] == s and r["error_metric"] == m and r["error"] != ""
                              and r["error"] > 0], key=lambda p: p[0])
                if not pts:
                    continue
                label = f"{s} ({m})"
                ax.loglog([p[0] for p in pts], [p[1] for p in pts], "o", color=colors[s],
                          alpha=0.5, label=label)
                # Pareto front: no other setting of the study is both faster and more accurate.
                front, best = [], float("inf")
                for p in pts:
                    if p[1] < best:
                        front.append(p)
                        best = p[1]
                ax.loglog([p[0] for p in front], [p[1] for p in front], "-", color=colors[s])
                for p in pts:
                    ax.annotate(p[2], (p[0], p[1]), fontsize=6)
        ax.set_xlabel("CPU time per run (s, one thread)")
        ax.set_ylabel("relative error of the peak" if name == "peak" else "relative L2 error of the curve")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=6)
    fig.suptitle("Error against run time (lines: Pareto front of each study)")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "pareto.png.tmp.png"), dpi=110)
    os.replace(os.path.join(out, "pareto.png.tmp.png"), os.path.join(out, "pareto.png"))


if __name__ == "__main__":
    sys.exit(main())
