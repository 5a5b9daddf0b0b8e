#!/usr/bin/env python3
"""A femdem run survives being killed (issue 7, docs/restart.md).

The scene tests/restart/data/kill.yaml runs once uninterrupted (the reference), then again in
each of these ways, and every one must end with exactly the reference's numbers (history.csv but
its wall_s column, gauss.csv, fields/history.csv and every dataset of fields/results.h5 and of the
final REV files):
  kill      SIGKILL at 4 random moments (seeded fractions of the time the reference took for the
            increments still to run), `femdem run --resume` after each, alternating 1 and 2
            threads;
  data      killed halfway through writing its 5th checkpoint (test hook): resumes from the 4th;
  manifest  killed after the 5th checkpoint file is in place, before the manifest names it;
  sigterm   SIGTERM once a seeded number of increments is written: exit status 143, a message
            naming --resume, then resumed;
  make      the file-based co-simulation workflow (workflows/cosim, femdem-rev parts run by make)
            on the smaller scene kill_cosim.yaml next to SCENE, killed with its whole process
            group once its checkpoint reaches a seeded increment in the first half of the run,
            then `make` again; compared with that scene's in-process run;
  servers   the same with REV servers (SERVERS=1: femdem-rev --serve keeps the states), whose
            processes outlive the kill and must end when the re-run takes over the folder.
After every kill the outputs must be readable: complete CSV rows, an XDMF file whose every
reference opens, a manifest naming a checkpoint that opens.

usage: kill_resume.py BIN_DIR SCENE WORK_DIR [--only NAME ...]
"""
import os
import random
import shutil
import signal
import subprocess
import sys
import time
import xml.etree.ElementTree as ET

import h5py
import numpy as np

BIN, SCENE, WORK = (os.path.abspath(a) for a in sys.argv[1:4])
ONLY = sys.argv[sys.argv.index("--only") + 1:] if "--only" in sys.argv else None
FEMDEM = os.path.join(BIN, "femdem")
ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
failures = []
made_references = []


def check(condition, message):
    if not condition:
        failures.append(message)
        print("FAIL:", message)


def run_to_end(args, env=None):
    result = subprocess.run([FEMDEM, "run", "--quiet"] + args, capture_output=True, text=True,
                            env=env, timeout=600)
    return result


def start(args, env=None, group=False):
    return subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                            env=env, start_new_session=group)


def csv_rows(path, drop_wall=False):
    """Complete rows; with drop_wall the wall_s column goes (it differs between any two runs)."""
    with open(path) as f:
        text = f.read()
    lines = text.split("\n")[:-1]  # after the last newline: nothing, or half a row
    if drop_wall:
        column = lines[0].split(",").index("wall_s")
        lines = [",".join(c for i, c in enumerate(l.split(",")) if i != column) for l in lines]
    return lines


def datasets(path):
    out = {}

    def visit(name, obj):
        if isinstance(obj, h5py.Dataset):
            out[name] = obj[()]
        for key, value in obj.attrs.items():
            out[name + "@" + key] = value

    with h5py.File(path, "r") as f:
        f.visititems(visit)
    return out


def same_h5(a, b):
    da, db = datasets(a), datasets(b)
    if da.keys() != db.keys():
        return False
    return all(np.array_equal(np.asarray(da[k]), np.asarray(db[k])) for k in da)


def readable(run):
    """What a user finds after a kill must open: CSV rows, the XDMF's references, the manifest."""
    for name in ("history.csv", "gauss.csv"):
        path = os.path.join(run, name)
        if os.path.exists(path):
            rows = csv_rows(path)
            width = len(rows[0].split(",")) if rows else 0
            check(all(len(r.split(",")) == width for r in rows), f"{path}: a row of wrong width")
    xdmf = os.path.join(run, "fields", "results.xdmf")
    if os.path.exists(xdmf):
        root = ET.parse(xdmf).getroot()
        for item in root.iter("DataItem"):
            file, _, dataset = item.text.strip().partition(":")
            with h5py.File(os.path.join(run, "fields", file), "r") as f:
                check(dataset in f, f"{xdmf}: {item.text.strip()} does not resolve")
    manifest = os.path.join(run, "checkpoints", "manifest.txt")
    if os.path.exists(manifest):
        keys = dict(l.split(" = ", 1) for l in open(manifest).read().splitlines()
                    if " = " in l)
        with h5py.File(os.path.join(run, "checkpoints", keys["latest"]), "r") as f:
            check(f.attrs["format"] == b"femdem-checkpoint" or f.attrs["format"] ==
                  "femdem-checkpoint", f"{manifest}: latest checkpoint of another format")
        return int(keys["increment"])
    return None


def checkpointed_increment(run):
    """The increment the manifest names, or None (none yet, or caught while being replaced)."""
    try:
        with open(os.path.join(run, "checkpoints", "manifest.txt")) as f:
            keys = dict(l.split(" = ", 1) for l in f.read().splitlines() if " = " in l)
        return int(keys["increment"])
    except (OSError, KeyError, ValueError):
        return None


def compare(run, reference, label, cosim=False):
    check(csv_rows(os.path.join(run, "history.csv"), True) ==
          csv_rows(os.path.join(reference, "history.csv"), True),
          f"{label}: history.csv differs from the uninterrupted run")
    check(csv_rows(os.path.join(run, "gauss.csv")) == csv_rows(os.path.join(reference,
                                                                            "gauss.csv")),
          f"{label}: gauss.csv differs")
    if cosim:
        return  # the workflow's run: the two CSV files are its comparison
    check(csv_rows(os.path.join(run, "fields", "history.csv")) ==
          csv_rows(os.path.join(reference, "fields", "history.csv")),
          f"{label}: fields/history.csv differs")
    for name in ("fields/results.h5", "rev-in-band.h5", "rev-outside.h5"):
        check(same_h5(os.path.join(run, name), os.path.join(reference, name)),
              f"{label}: {name} differs")
    check(not os.path.exists(os.path.join(run, "fields", "increments")),
          f"{label}: fields/increments left after the end")


def resume_args(run, threads):
    return ["--resume", run, "--scene", SCENE, "--threads", str(threads)]


# The kill moments are fractions of the uninterrupted run's wall time T, measured first: the test
# means the same on a fast idle machine and a slow loaded one.
T = 1.0


def scenario_kill(reference, rng):
    run = os.path.join(WORK, "kill")
    shutil.rmtree(run, ignore_errors=True)
    kills = 0
    threads = 2
    final = int(csv_rows(os.path.join(reference, "history.csv"))[-1].split(",")[0])
    for attempt in range(16):
        manifest = os.path.join(run, "checkpoints", "manifest.txt")
        args = (resume_args(run, threads) if os.path.exists(manifest)
                else ["--scene", SCENE, "--out", run, "--threads", str(threads), "--overwrite"])
        # A fraction of the time the increments still to run took in the reference: the resumed
        # run needs at least that (plus its start-up), so it is killed before it ends however
        # fast the machine is (a fixed fraction of T let a run resumed late finish first).
        done = readable(run) or 0
        process = start([FEMDEM, "run", "--quiet"] + args)
        delay = rng.uniform(0.2, 0.6) * T * max(final - done, 1) / final
        try:
            process.wait(timeout=delay)
        except subprocess.TimeoutExpired:
            process.send_signal(signal.SIGKILL)
            process.wait()
            kills += 1
            increment = readable(run)
            print(f"  kill {kills}: after {delay:.2f} s, latest checkpoint: increment {increment}")
            threads = 3 - threads
            if kills < 4:
                continue
        if process.returncode == 0:
            break
        if kills >= 4:  # enough kills: run to the end
            result = run_to_end(resume_args(run, threads))
            check(result.returncode == 0, f"kill: final resume failed: {result.stderr}")
            break
    check(kills >= 4, f"kill: only {kills} kills (the run was too quick)")
    compare(run, reference, "kill")


def scenario_hook(reference, moment):
    run = os.path.join(WORK, moment)
    shutil.rmtree(run, ignore_errors=True)
    env = dict(os.environ, FEMDEM_TEST_KILL_IN_CHECKPOINT="5" + ("" if moment == "data"
                                                                   else ":manifest"))
    result = run_to_end(["--scene", SCENE, "--out", run], env=env)
    check(result.returncode == -signal.SIGKILL, f"{moment}: not killed by the hook")
    increment = readable(run)
    check(increment == 4, f"{moment}: the manifest names increment {increment}, expected 4")
    left = sorted(os.listdir(os.path.join(run, "checkpoints")))
    print(f"  {moment}: killed in the 5th checkpoint; checkpoints/ holds {left}")
    check(any(n.startswith("000005.h5") for n in left),
          f"{moment}: the interrupted checkpoint's file is missing, the hook did not fire there")
    result = run_to_end(resume_args(run, 2))
    check(result.returncode == 0, f"{moment}: resume failed: {result.stderr}")
    compare(run, reference, moment)


def scenario_sigterm(reference, rng):
    run = os.path.join(WORK, "sigterm")
    shutil.rmtree(run, ignore_errors=True)
    # The signal goes once history.csv holds a seeded number of rows (well before the last) and
    # a seeded part of an increment later: increments remain, so the run must stop, whatever
    # the machine's speed (a fixed fraction of the reference's time let a run finish first).
    final = len(csv_rows(os.path.join(reference, "history.csv"))) - 1
    rows_before = rng.randint(3, final // 2)
    history = os.path.join(run, "history.csv")
    process = start([FEMDEM, "run", "--quiet", "--scene", SCENE, "--out", run])
    while process.poll() is None and (
            not os.path.exists(history) or len(csv_rows(history)) - 1 < rows_before):
        time.sleep(0.005)
    time.sleep(rng.uniform(0.0, 0.5) * T / final)
    process.send_signal(signal.SIGTERM)
    _, stderr = process.communicate(timeout=120)
    print(f"  sigterm: exit {process.returncode}: {stderr.strip()}")
    check(process.returncode == 143, f"sigterm: exit status {process.returncode}, expected 143")
    check("--resume" in stderr, "sigterm: the message does not say how to continue")
    readable(run)
    result = run_to_end(resume_args(run, 1))
    check(result.returncode == 0, f"sigterm: resume failed: {result.stderr}")
    compare(run, reference, "sigterm")


def scenario_make(rng, servers=False):
    label = "servers" if servers else "make"
    scene = os.path.join(os.path.dirname(SCENE), "kill_cosim.yaml")
    reference = os.path.join(WORK, "make-reference")
    if not made_references:  # once per invocation: one left by an earlier build may differ
        made_references.append(reference)
        shutil.rmtree(reference, ignore_errors=True)
        result = run_to_end(["--scene", scene, "--out", reference])
        check(result.returncode == 0, f"{label}: the in-process run failed: {result.stderr}")
    out = os.path.join(WORK, label + "-run")
    make = ["make", "-s", "-C", os.path.join(ROOT, "workflows", "cosim"), "quick",
            f"BUILD={os.path.dirname(BIN)}", f"SCENE={scene}", f"OUT={out}", "PARTS=2", "JOBS=2"]
    if servers:
        make.append("SERVERS=1")
    subprocess.run(make[:4] + ["clean"] + make[5:], check=True)
    process = start(make, group=True)
    # Killed once its checkpoint reaches a seeded increment in the first half of the run, so
    # that increments remain however fast the machine (a fixed delay after the first checkpoint
    # let a run with REV servers finish first on CI).
    final = len(csv_rows(os.path.join(reference, "history.csv"))) - 1
    target = rng.randint(1, max(1, final // 2))
    t0 = time.time()
    while process.poll() is None and (checkpointed_increment(out) or 0) < target:
        time.sleep(0.005)
    if process.poll() is not None:
        check(False, f"{label}: the workflow finished before it could be killed")
    else:
        # (The REV servers run in their own process group: they survive this, as they would a
        # killed batch job on other machines, and must end when the re-run takes the folder.)
        os.killpg(process.pid, signal.SIGKILL)
        process.wait()
    increment = readable(out)
    print(f"  {label}: killed after {time.time() - t0:.2f} s, "
          f"latest checkpoint: increment {increment}")
    result = subprocess.run(make, capture_output=True, text=True, timeout=600)
    check(result.returncode == 0, f"{label}: the re-run failed: {result.stderr}")
    compare(out, reference, label, cosim=True)
    if servers:
        time.sleep(1.0)  # the killed run's servers look at the session every 0.5 s when idle
        left = []
        for pid in filter(str.isdigit, os.listdir("/proc")):
            try:
                with open(f"/proc/{pid}/cmdline", "rb") as f:
                    words = f.read().split(b"\0")
            except OSError:
                continue
            if b"--serve" in words and any(w.startswith(out.encode()) for w in words):
                left.append(pid)
        check(not left, f"servers: REV servers of the killed run still running: {left}")


def main():
    os.makedirs(WORK, exist_ok=True)
    reference = os.path.join(WORK, "reference")
    shutil.rmtree(reference, ignore_errors=True)
    global T
    t0 = time.time()
    result = run_to_end(["--scene", SCENE, "--out", reference])
    if result.returncode != 0:
        sys.exit("the uninterrupted run failed: " + result.stderr)
    T = time.time() - t0
    print(f"reference run: {T:.1f} s,",
          len(csv_rows(os.path.join(reference, "history.csv"))) - 1, "rows")
    rng = random.Random(7)
    scenarios = {
        "kill": lambda: scenario_kill(reference, rng),
        "data": lambda: scenario_hook(reference, "data"),
        "manifest": lambda: scenario_hook(reference, "manifest"),
        "sigterm": lambda: scenario_sigterm(reference, rng),
        "make": lambda: scenario_make(rng),
        "servers": lambda: scenario_make(rng, servers=True),
    }
    for name, scenario in scenarios.items():
        if ONLY and name not in ONLY:
            continue
        print(name + ":")
        scenario()
    if failures:
        sys.exit(f"{len(failures)} failure(s)")
    print("every interrupted run resumed to the uninterrupted run's numbers exactly")


if __name__ == "__main__":
    main()
