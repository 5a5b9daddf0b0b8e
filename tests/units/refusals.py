#!/usr/bin/env python3
"""Inputs that every YAML reader and the scene checks must refuse before writing anything.

  refusals.py BIN_DIR SOURCE_DIR WORK CASE

CASE is one of the keys of CASES. The case's files are written under WORK/CASE, the tool is run
with a fresh output path there, and the test passes when the tool exits 1, its stderr matches the
case's message (the file, the line where one applies, and the key) and the output path does not
exist afterwards.
"""
import pathlib
import re
import shutil
import subprocess
import sys

REV_CONFIG = "n_grains: 60\nseed: 42\nmu: 0.5\n"
F_PATH = "F:\n  - [0.999, 0, 0, 1.001]\n"
FEM_SCENE = """mesh:
  rectangle: {width: 1.0, height: 2.0, nx: 1, ny: 1, element: Q8}
materials:
  domain: {law: linear_elastic, young: 100, poisson: 0.3}
solver:
  residual_tolerance: 1.0e-10
stages:
  - {name: s, displacements: [{group: bottom, uy: 0}, {group: corner, ux: 0}, {group: top, uy: -0.01}]}
"""


def femdem_scene(source):
    return (source / "tests/couple/data/tiny.yaml").read_text()


def replace(text, pattern, new):
    out, n = re.subn(pattern, new, text, count=1, flags=re.M)
    assert n == 1, pattern
    return out


# case: (tool, files {name: text or function of the source dir}, message regex)
# The tool's command gets the case's folder; "out" is the path that must not appear.
CASES = {
    "rev_config_duplicate": (
        "dem-pack", {"rev.yaml": REV_CONFIG + "mu: 0.3\n"},
        r"rev\.yaml:4: key 'mu' given twice \(first at line 3\)"),
    "rev_config_duplicate_nested": (
        "dem-pack", {"rev.yaml": REV_CONFIG + "preparation:\n  max_steps: 10\n  max_steps: 20\n"},
        r"rev\.yaml:6: key 'preparation\.max_steps' given twice \(first at line 5\)"),
    "rev_config_two_documents": (
        "dem-pack", {"rev.yaml": REV_CONFIG + "---\nmu: 0.3\n"},
        r"rev\.yaml: 2 YAML documents, expected one"),
    "rev_config_p_star": (
        "dem-pack", {"rev.yaml": REV_CONFIG + "p_star: 1e308\n"},
        r"rev\.yaml: key 'p_star': expected p_star in \[0, 1e6\]"),
    "f_path_duplicate": (
        "dem-run", {"F.yaml": F_PATH + "F:\n  - [0.998, 0, 0, 1.002]\n"},
        r"F\.yaml:3: key 'F' given twice \(first at line 1\)"),
    "f_path_two_documents": (
        "dem-run", {"F.yaml": F_PATH + "---\n" + F_PATH},
        r"F\.yaml: 2 YAML documents, expected one"),
    "fem_scene_duplicate": (
        "fem-run", {"scene.yaml": FEM_SCENE.replace(
            "solver:\n", "solver:\n  residual_tolerance: 1.0e-6\n")},
        r"scene\.yaml:7: key 'solver\.residual_tolerance' given twice \(first at line 6\)"),
    "fem_scene_duplicate_in_list": (
        "fem-run", {"scene.yaml": FEM_SCENE.replace("{name: s,", "{name: s, name: t,")},
        r"scene\.yaml:8: key 'stages\[0\]\.name' given twice \(first at line 8\)"),
    "fem_scene_two_documents": (
        "fem-run", {"scene.yaml": FEM_SCENE + "---\n" + FEM_SCENE},
        r"scene\.yaml: 2 YAML documents, expected one"),
    # yaml-cpp reads no document from this text (found by fuzzing: YAML::LoadAll looped on it
    # forever, and YAML::Load took it for an empty file, i.e. the default REV).
    "rev_config_no_document": (
        "dem-pack", {"rev.yaml": ",\x01"},
        r"rev\.yaml: not valid YAML \(yaml-cpp reads no document from it\)"),
    "fem_scene_no_document": (
        "fem-run", {"scene.yaml": ",\x01"},
        r"scene\.yaml: not valid YAML \(yaml-cpp reads no document from it\)"),
    "fem_scene_young": (
        "fem-run", {"scene.yaml": FEM_SCENE.replace("young: 100", "young: 1e308")},
        r"scene\.yaml: key 'materials\.domain\.young': expected a number > 0, within \[1e-100, 1e100\]"),
    "femdem_duplicate": (
        "femdem", {"scene.yaml": lambda s: replace(
            femdem_scene(s), r"^  tangent: elastic$", "  tangent: elastic\n  tangent: condensed")},
        r"scene\.yaml:\d+: key 'law\.tangent' given twice \(first at line \d+\)"),
    "femdem_duplicate_rev_config": (
        "femdem", {"scene.yaml": lambda s: replace(
            femdem_scene(s), r"seed: 42\}", "seed: 42, seed: 7}")},
        r"scene\.yaml:\d+: key 'rev\.config\.seed' given twice \(first at line \d+\)"),
    "femdem_two_documents": (
        "femdem", {"scene.yaml": lambda s: femdem_scene(s) + "---\nsigma2: 1\n"},
        r"scene\.yaml: 2 YAML documents, expected one"),
    "femdem_sigma2_large": (
        "femdem", {"scene.yaml": lambda s: replace(femdem_scene(s), r"^sigma2:.*$", "sigma2: 1e308")},
        r"scene\.yaml: key 'sigma2': expected a confining stress in \[1e-100, 1e100\]"),
    "femdem_sigma2_small": (
        "femdem", {"scene.yaml": lambda s: replace(femdem_scene(s), r"^sigma2:.*$", "sigma2: 1e-300")},
        r"scene\.yaml: key 'sigma2': expected a confining stress in \[1e-100, 1e100\]"),
    "femdem_p_star": (
        "femdem", {"scene.yaml": lambda s: femdem_scene(s) +
                   "imperfection: {cells: [[0, 0]], p_star: 1e308}\n"},
        r"scene\.yaml: key 'imperfection\.p_star': expected a number in \[0, 1e6\]"),
    "femdem_rev_config_p_star": (
        "femdem", {"scene.yaml": lambda s: replace(
            femdem_scene(s), r"seed: 42\}", "seed: 42, p_star: 1e308}")},
        r"scene\.yaml \(rev\.config\): key 'p_star': expected p_star in \[0, 1e6\]"),
}


def command(tool, bin_dir, folder):
    out = folder / "out"
    if tool == "dem-pack":
        return [bin_dir / "dem-pack", "--config", folder / "rev.yaml", "--out", out], out
    if tool == "dem-run":
        # The REV the path would load: a 60-grain one, prepared here (a fraction of a second).
        rev = folder / "rev.h5"
        (folder / "small.yaml").write_text(REV_CONFIG)
        run([bin_dir / "dem-pack", "--config", folder / "small.yaml", "--out", rev], expect=0)
        out = folder / "run.csv"
        return [bin_dir / "dem-run", "--rev", rev, "--path", folder / "F.yaml", "--csv", out,
                "--out", folder / "run.h5"], out
    if tool == "fem-run":
        return [bin_dir / "fem-run", "--scene", folder / "scene.yaml", "--out", out, "--quiet"], out
    return [bin_dir / "femdem", "run", "--scene", folder / "scene.yaml", "--out", out], out


def run(cmd, expect):
    done = subprocess.run([str(c) for c in cmd], capture_output=True, text=True)
    if done.returncode != expect:
        sys.exit(f"FAIL: {' '.join(map(str, cmd))}: exit {done.returncode}, expected {expect}\n"
                 f"{done.stdout}{done.stderr}")
    return done


def main():
    if len(sys.argv) != 5 or sys.argv[4] not in CASES:
        sys.exit(__doc__ + "cases: " + ", ".join(CASES))
    bin_dir, source, work, case = (pathlib.Path(sys.argv[1]), pathlib.Path(sys.argv[2]),
                                   pathlib.Path(sys.argv[3]), sys.argv[4])
    tool, files, message = CASES[case]
    folder = work / case
    shutil.rmtree(folder, ignore_errors=True)
    folder.mkdir(parents=True)
    for name, text in files.items():
        (folder / name).write_text(text(source) if callable(text) else text)
    cmd, out = command(tool, bin_dir, folder)
    done = run(cmd, expect=1)
    if not re.search(message, done.stderr):
        sys.exit(f"FAIL: stderr does not match /{message}/:\n{done.stderr}")
    if "Traceback" in done.stderr or len(done.stderr.strip().splitlines()) > 3:
        sys.exit(f"FAIL: expected a short message:\n{done.stderr}")
    if out.exists() or (folder / "run.h5").exists():
        sys.exit(f"FAIL: {out} was written")
    print(f"PASS {case}: {done.stderr.strip()}")


if __name__ == "__main__":
    main()
