"""femdem run's OUT/timing.csv (docs/couple.md, "Timing split"): one row per increment of
history.csv, and the split adds up: rev_s + fem_s + io_s = increment_s, the REV evaluations
take most of a FEM x DEM increment, and with one thread the DEM and tangent thread seconds of
the points fit inside the wall seconds of the REV calls; the evaluations column counts one
evaluation per Newton iterate.

    timing_split.py FEMDEM_BINARY SCENE OUT_DIR
"""
import csv
import pathlib
import subprocess
import sys

femdem, scene_in, out = sys.argv[1], pathlib.Path(sys.argv[2]), pathlib.Path(sys.argv[3])
out.mkdir(parents=True, exist_ok=True)
# The tiny scene with the condensed tangent (so that tangent seconds are measured), one thread.
scene = out / "scene.yaml"
scene.write_text(scene_in.read_text().replace("tangent: elastic", "tangent: condensed")
                 .replace("threads: 2", "threads: 1"))
subprocess.run([femdem, "run", "--scene", str(scene), "--out", str(out / "run"), "--overwrite",
                "--quiet"], check=True)
history = list(csv.DictReader(open(out / "run" / "history.csv")))
timing = list(csv.DictReader(open(out / "run" / "timing.csv")))
failures = []


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        failures.append(what)


check([r["increment"] for r in timing] == [r["increment"] for r in history[1:]],
      "one timing row per increment of history.csv")
for r in timing:
    v = {k: float(x) for k, x in r.items()}
    i = r["increment"]
    check(all(v[k] >= 0 for k in ("increment_s", "rev_s", "dem_thread_s", "tangent_thread_s",
                                  "io_s")), f"increment {i}: times are not negative")
    check(abs(v["rev_s"] + v["fem_s"] + v["io_s"] - v["increment_s"]) < 2e-3,
          f"increment {i}: rev_s + fem_s + io_s = increment_s")
    check(v["rev_s"] > 0.5 * v["increment_s"], f"increment {i}: the REVs take most of it")
    check(v["dem_thread_s"] > 0 and v["tangent_thread_s"] > 0,
          f"increment {i}: DEM and condensed-tangent seconds measured")
    check(v["dem_thread_s"] + v["tangent_thread_s"] <= v["rev_s"] * 1.01 + 1e-3,
          f"increment {i}: one thread: DEM + tangent within the REV calls' wall time")
    check(v["dem_thread_s"] + v["tangent_thread_s"] >= 0.5 * v["rev_s"],
          f"increment {i}: one thread: DEM + tangent are most of the REV calls")
# The counts: with the line search off (the tiny scene's default) an increment without cuts
# evaluates the REVs once per Newton iterate, i.e. iterations + 1 times; a cut adds its attempt's.
for r, h in zip(timing, history[1:]):
    i, evaluations, iterations = r["increment"], int(r["evaluations"]), int(h["newton_iterations"])
    if int(h["cuts"]) == 0:
        check(evaluations == iterations + 1,
              f"increment {i}: {evaluations} evaluations = {iterations} Newton iterations + 1")
    else:
        check(evaluations > iterations + 1, f"increment {i}: the cut attempts' evaluations counted")
    check(int(r["dem_steps"]) >= evaluations, f"increment {i}: DEM steps counted")
wall = [float(r["wall_s"]) for r in timing]
check(all(abs(float(t["wall_s"]) - float(h["wall_s"])) < 0.5 for t, h in zip(timing, history[1:])),
      "the rows' wall clock is history.csv's")
check(abs(sum(float(r["increment_s"]) for r in timing) - (wall[-1] - float(history[0]["wall_s"])))
      < 0.1, "the increments' seconds add up to the run's clock after increment 0")
print("timing split: " + ("all checks passed" if not failures else f"{len(failures)} failed"))
sys.exit(1 if failures else 0)
