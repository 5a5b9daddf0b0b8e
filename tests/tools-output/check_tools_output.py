#!/usr/bin/env python3
"""The command-line tools never destroy earlier results, refuse bad command lines and resume
sensibly (docs/tools.md, "Outputs"; docs/restart.md).

usage: check_tools_output.py BIN_DIR WORK_DIR CASE
Each CASE prints 'PASS: CASE' and exits 0, or prints what failed and exits 1:
  refuse        a folder holding earlier results is refused without --overwrite (fem-run,
                femdem run with sigma2: 1e308, rev-paraview): exit 1, every file byte-identical
  lock          a folder (OUT/.lock) or file (FILE.lock) locked by another process, and two
                fem-run at once (the first paused by a test hook): exit 1, 'in use by another
                run (pid N)', nothing written, the first run's results undisturbed
  bad_out       fem-run --out /proc/x and --out an existing file; dem-run --out /proc/x.h5
                --csv run.csv: exit 1, a message, the existing files unchanged
  integers      --seed -1, 2^64, 1e23, 0x10, --n-grains 1e9, --threads 1e3 ...: exit 2
  resume_msgs   --resume without a checkpoint (femdem run, fem-run) says how to start afresh;
                a truncated fem-run checkpoint is refused naming the file and the entry
  fem_resume    fem-run stopped by SIGTERM and killed by SIGKILL (test hook), resumed: the same
                history.csv, results.xdmf and results.h5 datasets as an uninterrupted run
"""
import fcntl
import hashlib
import os
import shutil
import signal
import subprocess
import sys
import time

BIN, WORK = (os.path.abspath(a) for a in sys.argv[1:3])
CASE = sys.argv[3]
HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, "..", ".."))
SOFTENING = os.path.join(HERE, "data", "softening.yaml")
BLOCK = os.path.join(ROOT, "examples", "fem", "block_compression.yaml")
failures = []


def check(condition, message):
    if not condition:
        failures.append(message)
        print("FAIL:", message)


def tool(name):
    return os.path.join(BIN, name)


def run(args, env=None):
    full = dict(os.environ)
    full.update(env or {})
    return subprocess.run(args, capture_output=True, text=True, env=full, timeout=120)


def fresh(name):
    path = os.path.join(WORK, CASE, name)
    shutil.rmtree(path, ignore_errors=True)
    os.makedirs(os.path.dirname(path), exist_ok=True)
    return path


def digest(folder):
    """Every file under folder (relative name -> sha256): 'nothing touched' compares these."""
    out = {}
    for base, _, files in os.walk(folder):
        for f in files:
            p = os.path.join(base, f)
            with open(p, "rb") as h:
                out[os.path.relpath(p, folder)] = hashlib.sha256(h.read()).hexdigest()
    return out


def expect(result, status, text, what):
    check(result.returncode == status,
          f"{what}: exit {result.returncode}, expected {status}; stderr: {result.stderr.strip()}")
    check(text in result.stderr, f"{what}: stderr lacks '{text}': {result.stderr.strip()}")
    check("Traceback" not in result.stderr and "terminate called" not in result.stderr,
          f"{what}: a crash: {result.stderr.strip()}")


def case_refuse():
    out = fresh("fem")
    r = run([tool("fem-run"), "--scene", BLOCK, "--out", out, "--quiet"])
    check(r.returncode == 0, f"fem-run: first run failed: {r.stderr}")
    before = digest(out)
    r = run([tool("fem-run"), "--scene", BLOCK, "--out", out, "--quiet"])
    expect(r, 1, "holds the results of an earlier run", "fem-run into a folder with results")
    check("--overwrite" in r.stderr, "fem-run: the refusal does not name --overwrite")
    check(digest(out) == before, "fem-run: the earlier results changed")
    r = run([tool("fem-run"), "--scene", BLOCK, "--out", out, "--quiet", "--overwrite"])
    check(r.returncode == 0, f"fem-run --overwrite failed: {r.stderr}")
    check(os.path.exists(os.path.join(out, "results.h5")), "fem-run --overwrite: no results.h5")

    # femdem run with a scene that fails (sigma2 1e308) onto earlier results: refused before it
    # starts, the earlier history, gauss and rev.h5 byte-identical.
    out = fresh("femdem")
    os.makedirs(out)
    for name in ("history.csv", "gauss.csv", "rev.h5"):
        with open(os.path.join(out, name), "w") as f:
            f.write(f"earlier {name}\n")
    scene = os.path.join(WORK, CASE, "huge.yaml")
    with open(os.path.join(ROOT, "tests", "couple", "data", "tiny.yaml")) as f:
        text = f.read()
    with open(scene, "w") as f:
        f.write(text.replace("sigma2: 100.0e3", "sigma2: 1e308"))
    before = digest(out)
    r = run([tool("femdem"), "run", "--scene", scene, "--out", out, "--quiet"])
    expect(r, 1, "holds the results of an earlier run", "femdem run into a folder with results")
    check(digest(out) == before, "femdem run: the earlier results changed")

    out = fresh("paraview")
    os.makedirs(out)
    for name in ("rev.xdmf", "rev.h5"):
        with open(os.path.join(out, name), "w") as f:
            f.write("earlier\n")
    before = digest(out)
    r = run([tool("rev-paraview"), "--rev", os.path.join(out, "none.h5"), "--out", out])
    expect(r, 1, "holds the results of an earlier run", "rev-paraview into a folder with results")
    check(digest(out) == before, "rev-paraview: the earlier results changed")


def hold_lock(path):
    handle = open(path, "a+")
    fcntl.flock(handle, fcntl.LOCK_EX)
    handle.seek(0)
    handle.truncate()
    handle.write(f"{os.getpid()}\n")
    handle.flush()
    return handle


def case_lock():
    out = fresh("fem")
    os.makedirs(out)
    held = hold_lock(os.path.join(out, ".lock"))
    r = run([tool("fem-run"), "--scene", BLOCK, "--out", out, "--quiet"])
    expect(r, 1, f"{out}: in use by another run (pid {os.getpid()})", "fem-run on a locked folder")
    check(sorted(os.listdir(out)) == [".lock"], f"fem-run wrote into a locked folder: "
          f"{os.listdir(out)}")
    r = run([tool("femdem"), "run", "--resume", out, "--quiet"])
    expect(r, 1, "in use by another run", "femdem run --resume on a locked folder")
    held.close()
    # Released: the run goes ahead, and leaves no lock file behind.
    r = run([tool("fem-run"), "--scene", BLOCK, "--out", out, "--quiet"])
    check(r.returncode == 0, f"fem-run after the lock was released: {r.stderr}")
    check(not os.path.exists(os.path.join(out, ".lock")), "fem-run left its .lock behind")

    # Two real runs: the first paused (SIGSTOP, test hook) after increment 3 holds the lock; the
    # second is refused, naming it; the first then ends with the results of an undisturbed run.
    reference = fresh("undisturbed")
    r = run([tool("fem-run"), "--scene", SOFTENING, "--out", reference, "--quiet"])
    check(r.returncode == 0, f"the undisturbed run: {r.stderr}")
    out = fresh("two-runs")
    env = dict(os.environ, FEMDEM_TEST_SIGNAL_AFTER="3:STOP")
    first = subprocess.Popen([tool("fem-run"), "--scene", SOFTENING, "--out", out, "--quiet"],
                             stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, env=env)
    try:
        paused = False
        for _ in range(600):  # the first run stops itself once increment 3 is written
            with open(f"/proc/{first.pid}/stat") as f:
                if f.read().rsplit(")", 1)[1].split()[0] == "T":
                    paused = True
                    break
            time.sleep(0.01)
        check(paused, "the first run did not pause after increment 3")
        before = digest(out)
        for second in ([tool("fem-run"), "--scene", SOFTENING, "--out", out, "--quiet", "--overwrite"],
                       [tool("fem-run"), "--resume", out]):
            r = run(second)
            expect(r, 1, f"{out}: in use by another run (pid {first.pid})", " ".join(second[1:3]))
        check(digest(out) == before, "the refused second run changed the first one's folder")
    finally:
        first.send_signal(signal.SIGCONT)
        _, err = first.communicate(timeout=60)
    check(first.returncode == 0, f"the first run, continued: exit {first.returncode}: {err}")
    for name in ("history.csv", "results.xdmf"):
        with open(os.path.join(out, name), "rb") as a, open(os.path.join(reference, name), "rb") as b:
            check(a.read() == b.read(), f"two runs: the first run's {name} differs")

    folder = fresh("pack")
    os.makedirs(folder)
    target = os.path.join(folder, "rev.h5")
    with open(target, "w") as f:
        f.write("earlier\n")
    held = hold_lock(target + ".lock")
    before = digest(folder)
    r = run([tool("dem-pack"), "--n-grains", "40", "--out", target])
    expect(r, 1, f"{target}: in use by another run (pid {os.getpid()})", "dem-pack on a locked file")
    check(digest(folder) == before, "dem-pack touched a locked output")
    held.close()


def case_bad_out():
    folder = fresh("files")
    os.makedirs(folder)
    plain = os.path.join(folder, "plain")
    with open(plain, "w") as f:
        f.write("a file\n")
    r = run([tool("fem-run"), "--scene", BLOCK, "--out", "/proc/femdem-x", "--quiet"])
    expect(r, 1, "/proc/femdem-x", "fem-run --out /proc/x")
    r = run([tool("fem-run"), "--scene", BLOCK, "--out", plain, "--quiet"])
    expect(r, 1, "exists and is not a folder", "fem-run --out FILE")
    with open(plain) as f:
        check(f.read() == "a file\n", "fem-run --out FILE changed the file")
    # dem-run: every output checked before the run; run.csv stays as it was.
    rev = os.path.join(folder, "rev.h5")
    r = run([tool("dem-pack"), "--n-grains", "40", "--out", rev])
    check(r.returncode == 0, f"dem-pack: {r.stderr}")
    csv = os.path.join(folder, "run.csv")
    with open(csv, "w") as f:
        f.write("earlier\n")
    before = digest(folder)
    r = run([tool("dem-run"), "--rev", rev, "--strain", "0.001", "--out", "/proc/x.h5",
             "--csv", csv, "--quiet"])
    expect(r, 1, "/proc/x.h5: cannot write in /proc", "dem-run --out /proc/x.h5 --csv run.csv")
    check(digest(folder) == before, "dem-run --out /proc/x.h5 changed run.csv")


def case_integers():
    folder = fresh("ints")
    os.makedirs(folder)
    out = os.path.join(folder, "rev.h5")
    for value in ["-1", "18446744073709551616", "1e23", "0x10", "5.0", " 5", ""]:
        r = run([tool("dem-pack"), "--seed", value, "--n-grains", "40", "--out", out])
        expect(r, 2, "'--seed' expects an integer in 0..18446744073709551615",
               f"dem-pack --seed '{value}'")
    for value in ["1", "1e3", "99999999999", "-5"]:
        r = run([tool("dem-pack"), "--n-grains", value, "--out", out])
        expect(r, 2, "'--n-grains' expects an integer in 2..1000000", f"dem-pack --n-grains {value}")
    check(not os.listdir(folder), f"a refused command line wrote {os.listdir(folder)}")
    # The largest seed is a seed (the YAML reader takes it too).
    r = run([tool("dem-pack"), "--seed", "18446744073709551615", "--n-grains", "40", "--out", out])
    check(r.returncode == 0, f"dem-pack --seed 2^64-1: {r.stderr}")
    for args, name in [(["--threads", "1e3"], "--threads"), (["--threads", "-1"], "--threads"),
                       (["--checkpoint-every", "9223372036854775808"], "--checkpoint-every")]:
        r = run([tool("femdem"), "run", "--out", os.path.join(folder, "run")] + args)
        expect(r, 2, f"'{name}' expects an integer in", f"femdem run {' '.join(args)}")
    r = run([tool("fem-run"), "--scene", BLOCK, "--out", os.path.join(folder, "f"),
             "--checkpoint-every", "-1"])
    expect(r, 2, "'--checkpoint-every' expects an integer in 0..1000000", "fem-run --checkpoint-every -1")
    r = run([tool("femdem-rev"), "--request", "x.h5", "--threads", "4294967297"])
    expect(r, 2, "'--threads' expects an integer in 0..1024", "femdem-rev --threads 2^32+1")
    for value in ["4294967297/4294967298", "-1/2", "0/1e3"]:
        r = run([tool("femdem-rev"), "--request", "x.h5", "--part", value])
        expect(r, 2, "--part expects I/K with 0 <= I < K <= 100000", f"femdem-rev --part {value}")


def case_resume_msgs():
    out = fresh("empty")
    os.makedirs(out)
    r = run([tool("femdem"), "run", "--resume", out])
    expect(r, 1, f"start afresh with: femdem run --scene S --out {out} --overwrite",
           "femdem run --resume without a checkpoint")
    r = run([tool("fem-run"), "--resume", out])
    expect(r, 1, f"start afresh with: fem-run --scene S --out {out} --overwrite",
           "fem-run --resume without a checkpoint")
    # Killed before its first checkpoint: the same, with the scene named.
    out = fresh("early")
    r = run([tool("fem-run"), "--scene", SOFTENING, "--out", out, "--quiet"],
            env={"FEMDEM_TEST_SIGNAL_AFTER": "3:KILL"})
    check(r.returncode == -9, f"the kill hook: exit {r.returncode}")
    r = run([tool("fem-run"), "--resume", out, "--scene", SOFTENING])
    expect(r, 1, f"start afresh with: fem-run --scene {SOFTENING} --out {out} --overwrite",
           "fem-run --resume after a kill before the first checkpoint")
    # A truncated checkpoint: refused, naming the file and the entry.
    cut = fresh("truncated")
    r = run([tool("fem-run"), "--scene", SOFTENING, "--out", cut, "--quiet"],
            env={"FEMDEM_TEST_SIGNAL_AFTER": "9:TERM"})
    check(r.returncode == 143, f"SIGTERM hook: exit {r.returncode}")
    checkpoint = os.path.join(cut, "checkpoint.txt")
    with open(checkpoint, "rb") as f:
        data = f.read()
    with open(checkpoint, "wb") as f:
        f.write(data[:len(data) // 2])
    r = run([tool("fem-run"), "--resume", cut])
    expect(r, 1, f"{checkpoint}: entry ", "fem-run --resume of a truncated checkpoint")
    check("truncated or foreign checkpoint" in r.stderr, "truncated checkpoint: no cause given")
    r = run([tool("fem-run"), "--resume", out, "--overwrite"])
    expect(r, 2, "use one", "fem-run --resume with --overwrite")
    r = run([tool("fem-run"), "--scene", SOFTENING, "--out", out, "--quiet", "--overwrite"])
    check(r.returncode == 0, f"fem-run --overwrite after the kill: {r.stderr}")
    r = run([tool("fem-run"), "--resume", out])
    expect(r, 0, "the run is complete, nothing to resume", "fem-run --resume of a complete run")


def h5_content(path):
    import h5py
    import numpy as np
    items = {}
    with h5py.File(path, "r") as f:
        def visit(name, obj):
            for key, value in obj.attrs.items():
                items[f"{name}@{key}"] = np.asarray(value).tobytes()
            if isinstance(obj, h5py.Dataset):
                items[name] = obj[()].tobytes() if obj.shape != () else np.asarray(obj[()]).tobytes()
        for key, value in f.attrs.items():
            items[f"/@{key}"] = np.asarray(value).tobytes()
        f.visititems(visit)
    return items


def same_results(out, reference, what):
    for name in ("history.csv", "results.xdmf"):
        with open(os.path.join(out, name), "rb") as a, open(os.path.join(reference, name), "rb") as b:
            check(a.read() == b.read(), f"{what}: {name} differs from the uninterrupted run's")
    a, b = h5_content(os.path.join(out, "results.h5")), h5_content(os.path.join(reference, "results.h5"))
    check(sorted(a) == sorted(b), f"{what}: results.h5 holds other objects")
    differing = [k for k in a if k in b and a[k] != b[k]]
    check(not differing, f"{what}: results.h5 differs in {differing[:5]}")
    left = [n for n in ("checkpoint.txt", "increments", ".lock") if os.path.exists(os.path.join(out, n))]
    check(not left, f"{what}: left behind {left}")


def case_fem_resume():
    reference = fresh("reference")
    r = run([tool("fem-run"), "--scene", SOFTENING, "--out", reference, "--quiet"])
    check(r.returncode == 0, f"the uninterrupted run: {r.stderr}")
    with open(os.path.join(reference, "history.csv")) as f:
        rows = len(f.readlines()) - 1
    check(rows >= 20, f"the scene has {rows} increments: too few to stop in the middle")

    # SIGTERM after increment 9: a checkpoint there, exit 143, then resumed.
    for stop, every in [(9, "0"), (2, "0")]:  # (2: the end of the first stage)
        out = fresh(f"term{stop}")
        r = run([tool("fem-run"), "--scene", SOFTENING, "--out", out, "--quiet",
                 "--checkpoint-every", every], env={"FEMDEM_TEST_SIGNAL_AFTER": f"{stop}:TERM"})
        expect(r, 143, f"continue with: fem-run --resume {out}", f"SIGTERM after {stop}")
        check(os.path.exists(os.path.join(out, "checkpoint.txt")), "SIGTERM: no checkpoint.txt")
        check(not os.path.exists(os.path.join(out, "results.h5")), "SIGTERM: a results.h5 already")
        r = run([tool("fem-run"), "--resume", out, "--quiet"])
        check(r.returncode == 0, f"resume after SIGTERM at {stop}: {r.stderr}")
        same_results(out, reference, f"SIGTERM after {stop}, resumed")

    # SIGKILL after increments 10 and then 19 with a checkpoint every 4: resumed from 8, then 16
    # (the increments written after the checkpoint are done again).
    out = fresh("kill")
    r = run([tool("fem-run"), "--scene", SOFTENING, "--out", out, "--quiet",
             "--checkpoint-every", "4"], env={"FEMDEM_TEST_SIGNAL_AFTER": "10:KILL"})
    check(r.returncode == -9, f"kill after 10: exit {r.returncode}")
    r = run([tool("fem-run"), "--resume", out, "--quiet"], env={"FEMDEM_TEST_SIGNAL_AFTER": "19:KILL"})
    check(r.returncode == -9, f"kill after 19: exit {r.returncode}")
    r = run([tool("fem-run"), "--resume", out, "--quiet"])
    check(r.returncode == 0, f"resume after the kills: {r.stderr}")
    same_results(out, reference, "killed twice, resumed")

    # A changed scene is refused, and the checkpoint kept.
    out = fresh("changed")
    run([tool("fem-run"), "--scene", SOFTENING, "--out", out, "--quiet"],
        env={"FEMDEM_TEST_SIGNAL_AFTER": "5:TERM"})
    changed = os.path.join(WORK, CASE, "changed.yaml")
    with open(SOFTENING) as f, open(changed, "w") as g:
        g.write(f.read().replace("increments: 12", "increments: 13"))
    before = digest(out)
    r = run([tool("fem-run"), "--resume", out, "--scene", changed])
    expect(r, 1, "differs from the scene the checkpoint", "resume with a changed scene")
    check(digest(out) == before, "a refused resume changed the folder")


CASES = {"refuse": case_refuse, "lock": case_lock, "bad_out": case_bad_out,
         "integers": case_integers, "resume_msgs": case_resume_msgs, "fem_resume": case_fem_resume}
if CASE not in CASES:
    sys.exit(f"check_tools_output.py: unknown case '{CASE}' (known: {', '.join(CASES)})")
CASES[CASE]()
if failures:
    print(f"{len(failures)} failure(s) in {CASE}")
    sys.exit(1)
print(f"PASS: {CASE}")
