#!/usr/bin/env python3
"""Full-disk and damaged-checkpoint tests of femdem's tools (docs/robustness.md).

Each disk-full case runs one tool whose output cannot be written, and checks that it
  * exits with status 1 (not by a signal: no segfault in HDF5's exit handler, no abort);
  * names the file it could not write and the cause on stderr;
  * leaves the previous files alone (byte-identical) and no temporary file behind;
  * and, for the femdem runs, that a resume once there is room again ends as the uninterrupted run.

The disk is full in one of two ways:
  tmpfs   a small tmpfs mounted over the case's folder (`mount -t tmpfs`, root only), filled
          with a filler file up to a few KiB: the write fails with "No space left on device";
  ulimit  a file size limit (RLIMIT_FSIZE) with SIGXFSZ ignored: writing a file past the limit
          fails with "File too large".
--mode auto (default) uses tmpfs where the mount is allowed, else ulimit. The femdem runs always
use a file size limit: it picks which file fails (a checkpoint, results.h5) whatever the order of
the writes before it, where a full tmpfs fails on whichever write comes first.

The last cases damage the latest checkpoint (truncated): --resume falls back to the previous one,
says so, and ends as the uninterrupted run; with both damaged it fails naming both.

usage: check_faults.py --bin BUILD/bin --data tests/couple/data --work DIR [--mode auto]
Prints one line per case and "PASS" at the end (exit 0), or the failures (exit 1).
"""
import argparse
import hashlib
import os
import re
import resource
import shutil
import signal
import subprocess
import sys
import time

CRASH_MARKERS = ("Segmentation fault", "Aborted", "core dumped", "terminate called",
                 "HDF5-DIAG", "Traceback (most recent call last)")
CAUSE = {"tmpfs": "No space left on device", "ulimit": "File too large"}
REV_CONFIG = "n_grains: 20\nseed: 3\nmu: 0.5\npreparation:\n  max_steps: 400000\n"
FEM_SCENE = """mesh:
  rectangle: {width: 1, height: 1, nx: 2, ny: 2, element: Q4}
kinematics: small
materials:
  domain: {law: linear_elastic, young: 100, poisson: 0.3}
solver: {residual_tolerance: 1.0e-8, max_iterations: 10}
stages:
  - increments: 2
    displacements:
      - {group: bottom, ux: 0, uy: 0}
      - {group: top, uy: -0.01}
"""


class Failure(Exception):
    pass


def digest(path):
    with open(path, "rb") as f:
        return hashlib.sha256(f.read()).hexdigest()


def snapshot(folder, skip=("filler",)):
    """{relative path: sha256} of every file under folder."""
    files = {}
    for root, _, names in os.walk(folder):
        for name in names:
            if name in skip:
                continue
            path = os.path.join(root, name)
            files[os.path.relpath(path, folder)] = digest(path)
    return files


def strays(folder):
    return sorted(os.path.relpath(os.path.join(r, n), folder)
                  for r, _, names in os.walk(folder) for n in names if ".tmp" in n)


def run(command, limit=None, env=None, timeout=120):
    """Runs command; limit: RLIMIT_FSIZE in bytes (SIGXFSZ ignored). Returns (rc, stderr)."""
    def limited():
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))
    full_env = dict(os.environ, **(env or {}))
    r = subprocess.run(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                       preexec_fn=limited if limit is not None else None, env=full_env,
                       timeout=timeout)
    return r.returncode, r.stderr


def check_ok(command, what, **kw):
    rc, err = run(command, **kw)
    if rc != 0:
        raise Failure(f"{what}: exit {rc}: {err.strip()[-500:]}")
    return err


class Disk:
    """A folder whose disk is nearly full (tmpfs) or whose files are size-limited (ulimit)."""

    def __init__(self, mode, folder):
        self.mode, self.folder, self.mounted = mode, folder, False
        os.makedirs(folder, exist_ok=True)
        if mode == "tmpfs":
            subprocess.run(["mount", "-t", "tmpfs", "-o", "size=512k", "tmpfs", folder],
                           check=True, capture_output=True)
            self.mounted = True

    def fill(self, free):
        """tmpfs: leave about `free` bytes free (a filler file takes the rest)."""
        if self.mode != "tmpfs":
            return
        filler = os.path.join(self.folder, "filler")
        if os.path.exists(filler):
            os.remove(filler)
        st = os.statvfs(self.folder)
        with open(filler, "wb") as f:
            f.write(b"\0" * max(0, st.f_bavail * st.f_frsize - free))

    def limit(self, size):
        return size if self.mode == "ulimit" else None

    def close(self):
        if self.mounted:
            subprocess.run(["umount", self.folder], check=False, capture_output=True)


def tmpfs_allowed(work):
    probe = os.path.join(work, "mount-probe")
    os.makedirs(probe, exist_ok=True)
    try:
        r = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=64k", "tmpfs", probe],
                           capture_output=True)
    except OSError:
        return False
    if r.returncode != 0:
        return False
    subprocess.run(["umount", probe], capture_output=True)
    return True


def expect_failure(rc, err, names, cause):
    if rc < 0 or rc >= 128:
        raise Failure(f"ended by signal {-rc if rc < 0 else rc - 128} (exit {rc}): {err[-300:]}")
    if rc != 1:
        raise Failure(f"exit {rc}, expected 1: {err[-300:]}")
    for marker in CRASH_MARKERS:
        if marker in err:
            raise Failure(f"stderr holds '{marker}'")
    for name in names:
        if not re.search(name, err):
            raise Failure(f"stderr does not name '{name}': {err.strip()[-300:]}")
    if cause not in err:
        raise Failure(f"stderr does not give the cause '{cause}': {err.strip()[-300:]}")


def expect_untouched(before, after, keys=None):
    for key in keys if keys is not None else before:
        if key not in after:
            raise Failure(f"{key} is gone")
        if before[key] != after[key]:
            raise Failure(f"{key} changed")


def expect_no_strays(folder, earlier=()):
    """No temporary file under folder but those in `earlier` (left there before the run)."""
    left = [name for name in strays(folder) if name not in earlier]
    if left:
        raise Failure(f"temporary files left: {', '.join(left)}")


def history_without_wall(path):
    """history.csv without its wall_s column (the 10th), as the restart tests compare it."""
    with open(path) as f:
        return [",".join(c for k, c in enumerate(line.rstrip("\n").split(",")) if k != 9)
                for line in f]


# ---------------------------------------------------------------------------------------------
# Cases


def single_output_case(ctx, name, command_of, output, previous, where):
    """A tool writing one file (`output` under the faulty folder) over `previous` (its bytes)."""
    disk = Disk(ctx.mode, os.path.join(ctx.work, where))
    try:
        path = os.path.join(disk.folder, output)
        with open(path, "wb") as f:
            f.write(previous)
        before = snapshot(disk.folder)
        # Less room than the file needs (rev.h5 ~13 KB, run.csv ~26 KB), more than nothing.
        disk.fill(8192)
        rc, err = run(command_of(path), limit=disk.limit(8192))
        expect_failure(rc, err, [re.escape(output)], CAUSE[ctx.mode])
        expect_untouched(before, snapshot(disk.folder))
        expect_no_strays(disk.folder)
        return err.strip().splitlines()[-1]
    finally:
        disk.close()


def case_dem_pack(ctx):
    return single_output_case(
        ctx, "dem-pack", lambda out: [ctx.tool("dem-pack"), "--config", ctx.rev_yaml, "--out", out],
        "rev.h5", ctx.rev_bytes, "dem-pack")


def case_dem_run_out(ctx):
    return single_output_case(
        ctx, "dem-run --out", lambda out: [ctx.tool("dem-run"), "--rev", ctx.rev_h5, "--strain",
                                           "0.0005", "--out", out, "--quiet"],
        "final.h5", ctx.rev_bytes, "dem-run-out")


def case_dem_run_csv(ctx):
    previous = b"eps11,eps22\n0,0\n" * 4
    return single_output_case(
        ctx, "dem-run --csv", lambda out: [ctx.tool("dem-run"), "--rev", ctx.rev_h5, "--strain",
                                           "0.01", "--output-every", "0.0001", "--csv", out,
                                           "--quiet"],
        "run.csv", previous, "dem-run-csv")


def case_fem_run(ctx):
    """fem-run into a new folder on a full disk: exit 1 naming the file, nothing stray."""
    disk = Disk(ctx.mode, os.path.join(ctx.work, "fem-run"))
    try:
        sentinel = os.path.join(disk.folder, "sentinel.txt")
        with open(sentinel, "w") as f:
            f.write("an earlier file of the same disk\n")
        before = snapshot(disk.folder)
        out = os.path.join(disk.folder, "run")
        disk.fill(2048)
        rc, err = run([ctx.tool("fem-run"), "--scene", ctx.fem_yaml, "--out", out, "--quiet"],
                      limit=disk.limit(2048))
        expect_failure(rc, err, [re.escape(out) + r"/\S+"], CAUSE[ctx.mode])
        expect_untouched(before, snapshot(disk.folder))
        expect_no_strays(disk.folder)
        return err.strip().splitlines()[-1]
    finally:
        disk.close()


def killed_run(ctx, scene, folder, kill_at):
    """A femdem run killed inside its kill_at-th checkpoint write (the test hook)."""
    shutil.rmtree(folder, ignore_errors=True)
    rc, err = run([ctx.tool("femdem"), "run", "--scene", scene, "--out", folder, "--quiet"],
                  env={"FEMDEM_TEST_KILL_IN_CHECKPOINT": str(kill_at)})
    if rc != -signal.SIGKILL:
        raise Failure(f"the run to be killed in checkpoint {kill_at} ended with {rc}: {err[-300:]}")


def femdem_full_disk_case(ctx, folder_name, extra, failing, budget_of):
    """Resume a run killed in its 2nd checkpoint under a file size limit that fails `failing`;
    the checkpoint and manifest stay; a resume with room ends as the uninterrupted run."""
    folder = os.path.join(ctx.work, folder_name)
    killed_run(ctx, ctx.tiny, folder, 2)
    before, earlier = snapshot(folder), strays(folder)  # (the kill's half-written checkpoint)
    budget = budget_of(ctx.sizes)
    rc, err = run([ctx.tool("femdem"), "run", "--resume", folder, "--quiet"] + extra,
                  limit=budget)
    expect_failure(rc, err, [re.escape(failing)], CAUSE["ulimit"])
    # (rev.h5 is written again by a resume: the same REV, other HDF5 time stamps.)
    expect_untouched(before, snapshot(folder), ["checkpoints/manifest.txt",
                                                "checkpoints/000001.h5"])
    expect_no_strays(folder, earlier)
    check_ok([ctx.tool("femdem"), "run", "--resume", folder, "--quiet"], "resume with room")
    if history_without_wall(os.path.join(folder, "history.csv")) != ctx.reference_history:
        raise Failure("the resumed run's history.csv differs from the uninterrupted run's")
    return err.strip().splitlines()[-1] + f" (limit {budget} bytes)"


def case_femdem_checkpoint(ctx):
    # Room for every file up to the checkpoint (the REV, the field files), not for it.
    def budget(s):
        others = max(s["rev.h5"], s["fields/results.xdmf"], s["increment"])
        if not others < s["checkpoints/000002.h5"]:
            raise Failure(f"no file size limit fails only the checkpoint: {s}")
        return (others + s["checkpoints/000002.h5"]) // 2
    return femdem_full_disk_case(ctx, "femdem-checkpoint", [], "checkpoints/000002.h5", budget)


def case_femdem_results(ctx):
    # No checkpoint after the resume (--checkpoint-every 0): the end's results.h5 is the largest.
    def budget(s):
        others = max(s["rev.h5"], s["fields/results.xdmf"], s["increment"])
        if not others < s["fields/results.h5"]:
            raise Failure(f"no file size limit fails only results.h5: {s}")
        return (others + s["fields/results.h5"]) // 2
    return femdem_full_disk_case(ctx, "femdem-results", ["--checkpoint-every", "0"],
                                 "fields/results.h5", budget)


def case_truncated_checkpoint(ctx):
    """The latest checkpoint truncated: --resume uses the previous one and says so."""
    folder = os.path.join(ctx.work, "truncated")
    killed_run(ctx, ctx.tiny3, folder, 3)
    latest = os.path.join(folder, "checkpoints", "000002.h5")
    with open(os.path.join(folder, "checkpoints", "manifest.txt")) as f:
        if "latest = 000002.h5" not in f.read():
            raise Failure("the killed run's manifest does not name checkpoint 2")
    with open(latest, "r+b") as f:
        f.truncate(os.path.getsize(latest) // 2)
    err = check_ok([ctx.tool("femdem"), "run", "--resume", folder, "--quiet"], "resume")
    for pattern in (r"000002\.h5", r"unreadable", r"previous checkpoint.*000001\.h5"):
        if not re.search(pattern, err):
            raise Failure(f"stderr does not match '{pattern}': {err.strip()[-400:]}")
    if history_without_wall(os.path.join(folder, "history.csv")) != ctx.reference_history3:
        raise Failure("the resumed run's history.csv differs from the uninterrupted run's")
    expect_no_strays(folder)
    return err.strip().splitlines()[0]


def case_both_checkpoints_damaged(ctx):
    folder = os.path.join(ctx.work, "both-damaged")
    killed_run(ctx, ctx.tiny3, folder, 3)
    for name in ("000001.h5", "000002.h5"):
        path = os.path.join(folder, "checkpoints", name)
        with open(path, "r+b") as f:
            f.truncate(100)
    rc, err = run([ctx.tool("femdem"), "run", "--resume", folder, "--quiet"])
    if rc != 1:
        raise Failure(f"exit {rc}, expected 1: {err[-300:]}")
    for pattern in (r"000002\.h5", r"previous checkpoint is unreadable too.*000001\.h5"):
        if not re.search(pattern, err):
            raise Failure(f"stderr does not match '{pattern}': {err.strip()[-400:]}")
    return err.strip().splitlines()[-1][:160]


CASES = [
    ("disk full: dem-pack --out", case_dem_pack),
    ("disk full: dem-run --out", case_dem_run_out),
    ("disk full: dem-run --csv", case_dem_run_csv),
    ("disk full: fem-run --out", case_fem_run),
    ("disk full: femdem run, in a checkpoint", case_femdem_checkpoint),
    ("disk full: femdem run, in results.h5", case_femdem_results),
    ("latest checkpoint truncated: --resume", case_truncated_checkpoint),
    ("both checkpoints damaged: --resume", case_both_checkpoints_damaged),
]


class Context:
    pass


def prepare(ctx, data):
    """Fixtures: a small REV, a FEM scene, the tiny femdem scenes and their reference runs."""
    fixtures = os.path.join(ctx.work, "fixtures")
    os.makedirs(fixtures, exist_ok=True)
    ctx.rev_yaml = os.path.join(fixtures, "rev.yaml")
    with open(ctx.rev_yaml, "w") as f:
        f.write(REV_CONFIG)
    ctx.rev_h5 = os.path.join(fixtures, "rev.h5")
    check_ok([ctx.tool("dem-pack"), "--config", ctx.rev_yaml, "--out", ctx.rev_h5], "fixture REV")
    with open(ctx.rev_h5, "rb") as f:
        ctx.rev_bytes = f.read()
    ctx.fem_yaml = os.path.join(fixtures, "fem.yaml")
    with open(ctx.fem_yaml, "w") as f:
        f.write(FEM_SCENE)
    ctx.tiny = os.path.join(data, "tiny.yaml")
    with open(ctx.tiny) as f:
        tiny = f.read()
    three = re.sub(r"loading: \{[^}]*\}", "loading: {axial_strain: 0.003, increments: 3}", tiny)
    if three == tiny:
        raise Failure(f"{ctx.tiny}: no 'loading: {{...}}' line to make a 3-increment scene of")
    ctx.tiny3 = os.path.join(fixtures, "tiny3.yaml")
    with open(ctx.tiny3, "w") as f:
        f.write(three)
    reference = os.path.join(fixtures, "reference")
    shutil.rmtree(reference, ignore_errors=True)
    # A run with --checkpoint-every 0 keeps its increment files under fields/increments/ only
    # while it runs: the sizes come from a run killed in its 2nd checkpoint.
    killed = os.path.join(fixtures, "killed")
    killed_run(ctx, ctx.tiny, killed, 2)
    increments = os.path.join(killed, "fields", "increments")
    sizes = {"increment": max(os.path.getsize(os.path.join(increments, n))
                              for n in os.listdir(increments))}
    check_ok([ctx.tool("femdem"), "run", "--scene", ctx.tiny, "--out", reference, "--quiet"],
             "reference run")
    for name in ("rev.h5", "fields/results.xdmf", "fields/results.h5", "checkpoints/000002.h5"):
        sizes[name] = os.path.getsize(os.path.join(reference, name))
    ctx.sizes = sizes
    ctx.reference_history = history_without_wall(os.path.join(reference, "history.csv"))
    reference3 = os.path.join(fixtures, "reference3")
    shutil.rmtree(reference3, ignore_errors=True)
    check_ok([ctx.tool("femdem"), "run", "--scene", ctx.tiny3, "--out", reference3, "--quiet"],
             "reference run (3 increments)")
    ctx.reference_history3 = history_without_wall(os.path.join(reference3, "history.csv"))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bin", required=True, help="folder holding dem-pack, dem-run, fem-run, femdem")
    ap.add_argument("--data", required=True, help="tests/couple/data (tiny.yaml)")
    ap.add_argument("--work", required=True, help="scratch folder (emptied)")
    ap.add_argument("--mode", choices=("auto", "tmpfs", "ulimit"), default="auto")
    ap.add_argument("--only", default="", help="run the cases whose name holds this")
    a = ap.parse_args()
    ctx = Context()
    ctx.work = os.path.abspath(a.work)
    shutil.rmtree(ctx.work, ignore_errors=True)
    os.makedirs(ctx.work)
    ctx.tool = lambda name: os.path.join(a.bin, name)
    ctx.mode = a.mode
    if ctx.mode == "auto":
        ctx.mode = "tmpfs" if tmpfs_allowed(ctx.work) else "ulimit"
    print(f"disk full by: {ctx.mode} ({CAUSE[ctx.mode]})")
    start = time.time()
    try:
        prepare(ctx, os.path.abspath(a.data))
    except Failure as e:
        print(f"FAIL: fixtures: {e}")
        return 1
    print(f"fixtures: {time.time() - start:.1f} s")
    failed = 0
    for name, case in CASES:
        if a.only not in name:
            continue
        t = time.time()
        try:
            detail = case(ctx)
            print(f"ok    {name} ({time.time() - t:.1f} s): {detail}")
        except (Failure, subprocess.TimeoutExpired, OSError) as e:
            failed += 1
            print(f"FAIL  {name} ({time.time() - t:.1f} s): {e}")
    if failed:
        print(f"{failed} case(s) failed")
        return 1
    print(f"PASS ({time.time() - start:.1f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
