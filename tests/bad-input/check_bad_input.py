#!/usr/bin/env python3
"""Table-driven malformed-input test of femdem's tools (docs/bad-input.md).

Every row feeds one malformed input file to one tool and checks that the tool
  * exits with 1 (runtime error) or 2 (usage error), never by a signal, an abort or a sanitizer
    report, and within the time limit;
  * names the file on stderr (its path or base name) and, for rows about one key or item, that
    key or item too;
  * reports no NaN / infinity as a result (stdout holds no number at all on failure);
  * leaves the outputs alone: a file with known bytes at the tool's output path is byte-identical
    afterwards, the output folder holds the same files (no stray temporary file), and the input
    file itself is unchanged.

usage: check_bad_input.py --bin BUILD/bin --work DIR [--timeout 30] [--only SUBSTRING]
       [--markdown FILE] (the table of cases and outcomes, for docs/bad-input.md)

Prints one line per case and "PASS" at the end when every case passed (exit 0), exit 1 otherwise.
"""
import argparse
import hashlib
import os
import re
import shutil
import subprocess
import sys
import time

import h5py
import numpy as np

# Signs of a crash rather than an error message (the sanitizer build fails on these too).
CRASH_MARKERS = ("AddressSanitizer", "LeakSanitizer", "UndefinedBehaviorSanitizer",
                 "runtime error:", "terminate called", "Segmentation fault", "Aborted",
                 "core dumped", "Traceback (most recent call last)", "HDF5-DIAG")
# A NaN or infinity printed as a number (an input echoed back as '.nan' in quotes is fine).
NAN_RESULT = re.compile(r"(?<![.'\w])[-+]?(nan|inf)(?![\w'])", re.IGNORECASE)
SENTINEL = b"femdem bad-input sentinel: this file must not be touched\n"


# ---------------------------------------------------------------------------------------------
# Valid inputs (each malformed case is one of these with one thing wrong)

REV_CONFIG = "n_grains: 20\nseed: 3\nmu: 0.5\npreparation:\n  max_steps: 400000\n"

# A 2 x 1 Q4 mesh (MSH 2.2, ASCII): groups bottom, top (lines) and domain (surface).
MSH_NODES = [(1, "0 0 0"), (2, "1 0 0"), (3, "2 0 0"), (4, "0 1 0"), (5, "1 1 0"), (6, "2 1 0")]
MSH_ELEMENTS = [  # id, gmsh type, physical tag, nodes
    (1, 1, 1, "1 2"), (2, 1, 1, "2 3"), (3, 1, 2, "6 5"), (4, 1, 2, "5 4"),
    (5, 3, 3, "1 2 5 4"), (6, 3, 3, "2 3 6 5")]
MSH_NAMES = [(1, 1, "bottom"), (1, 2, "top"), (2, 3, "domain")]


def msh_text(nodes=None, elements=None, names=None):
    nodes = MSH_NODES if nodes is None else nodes
    elements = MSH_ELEMENTS if elements is None else elements
    names = MSH_NAMES if names is None else names
    lines = ["$MeshFormat", "2.2 0 8", "$EndMeshFormat", "$PhysicalNames", str(len(names))]
    lines += [f'{dim} {tag} "{name}"' for dim, tag, name in names]
    lines += ["$EndPhysicalNames", "$Nodes", str(len(nodes))]
    lines += [f"{tag} {xyz}" for tag, xyz in nodes]
    lines += ["$EndNodes", "$Elements", str(len(elements))]
    lines += [f"{tag} {typ} 2 {phys} {phys} {conn}" for tag, typ, phys, conn in elements]
    lines += ["$EndElements", ""]
    return "\n".join(lines)


def mesh_scene(mesh_name, materials="domain", lid="top"):
    return (f"mesh: {{file: {mesh_name}}}\nkinematics: small\n"
            f"materials:\n  {materials}: {{law: linear_elastic, young: 100, poisson: 0.3}}\n"
            "stages:\n  - increments: 1\n    displacements:\n"
            f"      - {{group: bottom, ux: 0, uy: 0}}\n      - {{group: {lid}, uy: -0.01}}\n")


F_PATH = "F: [[0.9995, 0, 0, 1.0005]]\n"

FEM_SCENE = """mesh:
  rectangle: {width: 1, height: 1, nx: 2, ny: 2, element: Q4}
kinematics: small
materials:
  domain: {law: linear_elastic, young: 100, poisson: 0.3}
solver: {residual_tolerance: 1.0e-8, max_iterations: 10}
stages:
  - increments: 1
    displacements:
      - {group: bottom, ux: 0, uy: 0}
      - {group: top, uy: -0.01}
    pressures:
      - {group: right, value: 1.0}
"""


def couple_scene(rev_file):
    return f"""geometry: {{width: 0.05, height: 0.1, nx: 1, ny: 1}}
rev:
  file: {rev_file}
sigma2: 100.0e3
loading: {{axial_strain: 0.001, increments: 1}}
law:
  inertial_number: 1.0e-2
  tangent: elastic
  relaxation: {{unbalanced_tolerance: 0, kinetic_tolerance: 0, max_steps: 100}}
newton: {{strategy: full, residual_tolerance: 2.0e-2, max_iterations: 10}}
threads: 1
"""


def sub(text, old, new):
    """`text` with `old` replaced by `new` (which must occur: a typo here is a test bug)."""
    if old not in text:
        raise AssertionError(f"fixture text lacks {old!r}")
    return text.replace(old, new, 1)


# ---------------------------------------------------------------------------------------------
# File-level malformations, the same for every format


def write_bytes(path, data):
    with open(path, "wb") as f:
        f.write(data)


def make_empty(path, valid):
    write_bytes(path, b"")


def make_half(path, valid):
    write_bytes(path, valid[: len(valid) // 2])


def make_few_bytes(path, valid):
    write_bytes(path, valid[:5])


def make_garbage(path, valid):
    # Deterministic bytes, NUL and high bytes included.
    write_bytes(path, bytes((i * 197 + 13) % 256 for i in range(4096)))


def make_directory(path, valid):
    os.makedirs(path)


def make_nothing(path, valid):
    pass


FILE_LEVEL = [
    ("empty file", make_empty),
    ("truncated to half", make_half),
    ("truncated to 5 bytes", make_few_bytes),
    ("binary garbage", make_garbage),
    ("a directory", make_directory),
    ("nonexistent", make_nothing),
]


# ---------------------------------------------------------------------------------------------
# HDF5 mutations (h5py on a copy of a valid file)


def h5_edit(edit):
    def make(path, valid_path):
        shutil.copyfile(valid_path, path)
        with h5py.File(path, "r+") as f:
            edit(f)
    return make


def replace_dataset(name, value_of):
    """Replaces dataset `name` by value_of(old value)."""
    def edit(f):
        old = f[name][()]
        del f[name]
        f.create_dataset(name, data=value_of(old))
    return edit


def set_entry(name, index, value):
    def value_of(old):
        new = np.array(old, dtype=np.float64)
        new.flat[index] = value
        return new
    return replace_dataset(name, value_of)


def delete(name):
    def edit(f):
        del f[name]
    return edit


def set_attribute(group, name, value):
    def edit(f):
        f[group].attrs[name] = value
    return edit


def string_attribute(group, name, text):
    def edit(f):
        f[group].attrs.create(name, np.bytes_(text))
    return edit


# ---------------------------------------------------------------------------------------------
# The runner


class Case:
    """One row: `make(path)` writes the input; `expect` are substrings stderr must hold. A valid
    row (the fixture itself) must succeed: it shows that each malformed row differs from an
    input the tool accepts by the one malformation."""

    def __init__(self, fmt, name, make, expect, valid=False):
        self.fmt, self.name, self.make, self.expect, self.valid = fmt, name, make, expect, valid
        self.codes = (0,) if valid else (1, 2)


def digest(path):
    with open(path, "rb") as f:
        return hashlib.sha256(f.read()).hexdigest()


def snapshot(folder):
    """name -> sha256 of every file under `folder` (a directory maps to 'dir')."""
    out = {}
    for root, dirs, files in os.walk(folder):
        for d in dirs:
            out[os.path.relpath(os.path.join(root, d), folder)] = "dir"
        for name in files:
            p = os.path.join(root, name)
            out[os.path.relpath(p, folder)] = digest(p)
    return out


# In a sanitizer build: leaks inside gmsh on its error paths are gmsh's (lsan.supp).
CHILD_ENV = dict(os.environ)
CHILD_ENV["LSAN_OPTIONS"] = ":".join(
    filter(None, [os.environ.get("LSAN_OPTIONS", ""),
                  "suppressions=" + os.path.join(os.path.dirname(os.path.abspath(__file__)),
                                                 "lsan.supp")]))


def run_tool(argv, timeout):
    start = time.monotonic()
    try:
        p = subprocess.run(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                           stdin=subprocess.DEVNULL, timeout=timeout, env=CHILD_ENV)
        return p.returncode, p.stdout.decode(errors="replace"), p.stderr.decode(errors="replace"), \
            time.monotonic() - start
    except subprocess.TimeoutExpired as e:
        return None, (e.stdout or b"").decode(errors="replace"), \
            (e.stderr or b"").decode(errors="replace"), time.monotonic() - start


def check(case, code, out, err, elapsed, before, after, inputs_before, inputs_after, timeout):
    """The list of what went wrong (empty: the case passed)."""
    problems = []
    if code is None:
        problems.append(f"no exit within {timeout:g} s (hang?)")
    elif code < 0:
        problems.append(f"killed by signal {-code}")
    elif code not in case.codes:
        problems.append(f"exit {code}, expected {'/'.join(map(str, case.codes))}")
    for marker in CRASH_MARKERS:
        if marker in err or marker in out:
            problems.append(f"crash marker '{marker}'")
    for text in case.expect:
        if text not in err:
            problems.append(f"stderr lacks '{text}'")
    if NAN_RESULT.search(out) or NAN_RESULT.search(err):
        problems.append("NaN or inf reported")
    stray = [k for k in after if ".tmp" in k]
    if stray:
        problems.append("temporary files left: " + ", ".join(sorted(stray)))
    if case.valid:  # a successful run replaces the outputs: nothing more to compare
        return problems
    if out.strip():
        problems.append("stdout not empty: " + out.strip().splitlines()[0][:60])
    if before != after:
        changed = sorted(k for k in set(before) | set(after) if before.get(k) != after.get(k))
        problems.append("outputs changed: " + ", ".join(changed))
    if inputs_before != inputs_after:
        problems.append("input file modified")
    return problems


def first_line(err):
    for line in err.splitlines():
        if line.strip():
            return line.strip()
    return ""


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--bin", required=True, help="folder holding dem-pack, fem-run, femdem, ...")
    ap.add_argument("--work", required=True, help="scratch folder (emptied first)")
    ap.add_argument("--timeout", type=float, default=30.0, help="seconds per case")
    ap.add_argument("--only", default="", help="run the cases whose format or name has this")
    ap.add_argument("--with-plot", action="store_true",
                    help="also the FEM results rows (fem-plot-map, which needs matplotlib)")
    ap.add_argument("--markdown", help="write the table of cases and outcomes here (Markdown)")
    args = ap.parse_args()
    tool = {name: os.path.join(os.path.abspath(args.bin), name)
            for name in ("dem-pack", "dem-run", "dem-export", "fem-run", "femdem", "femdem-rev",
                         "rev-paraview", "fem-plot-map")}
    work = os.path.abspath(args.work)
    shutil.rmtree(work, ignore_errors=True)
    fixtures = os.path.join(work, "fixtures")
    os.makedirs(fixtures)

    def fixture(argv, what):
        code, out, err, _ = run_tool(argv, 300)
        if code != 0:
            sys.exit(f"FAIL: cannot build the fixture {what}: exit {code}\n{err}")

    # Valid fixtures, made by the tools themselves.
    rev_yaml = os.path.join(fixtures, "rev.yaml")
    with open(rev_yaml, "w") as f:
        f.write(REV_CONFIG)
    rev_h5 = os.path.join(fixtures, "rev.h5")
    fixture([tool["dem-pack"], "--config", rev_yaml, "--out", rev_h5], "REV (dem-pack)")
    # A co-simulation request: femdem run --exchange writes request-0.h5 and initial-0.h5, then
    # gives up at once waiting for the response (--wait-s 0): exit 1 is expected there.
    scene_x = os.path.join(fixtures, "exchange-scene.yaml")
    with open(scene_x, "w") as f:
        f.write(couple_scene(rev_h5))
    exchange = os.path.join(fixtures, "exchange")
    run_tool([tool["femdem"], "run", "--scene", scene_x, "--out", os.path.join(fixtures, "x-run"),
              "--exchange", exchange, "--wait-s", "0", "--quiet"], 300)
    request_h5 = os.path.join(exchange, "domain", "request-0.h5")
    initial_h5 = os.path.join(exchange, "domain", "initial-0.h5")
    if not (os.path.isfile(request_h5) and os.path.isfile(initial_h5)):
        sys.exit("FAIL: femdem run --exchange left no request-0.h5 / initial-0.h5")

    cases = []

    # --- REV configuration (dem-pack --config) ----------------------------------------------
    def rev_config_case(name, text, expect):
        cases.append(Case("REV config (dem-pack)", name,
                          lambda p, t=text: write_bytes(p, t.encode()), expect))

    cases.append(Case("REV config (dem-pack)", "valid (the fixture)",
                      lambda p: write_bytes(p, REV_CONFIG.encode()), [], valid=True))
    for name, make in FILE_LEVEL:
        expect = ["rev.yaml"]
        if name == "truncated to half":  # a cut in the middle of the key 'preparation'
            expect.append("unknown key")
        cases.append(Case("REV config (dem-pack)", name, lambda p, m=make: m(p, REV_CONFIG.encode()),
                          expect))
    base = REV_CONFIG
    for key, old, bad, label in [
            ("n_grains", "n_grains: 20", "n_grains: many", "string where number"),
            ("n_grains", "n_grains: 20", "n_grains: [20]", "list where number"),
            ("preparation", "preparation:\n  max_steps: 400000", "preparation: [1, 2]",
             "list where map"),
            ("mu", "mu: 0.5", "mu: .nan", "NaN"),
            ("mu", "mu: 0.5", "mu: .inf", "inf"),
            ("mu", "mu: 0.5", "mu: 1e400", "1e400"),
            ("mu", "mu: 0.5", "mu: -0.5", "negative"),
            ("kappa", "mu: 0.5", "kappa: 0", "zero"),
            ("kappa", "mu: 0.5", "kappa: 1e308", "huge (1e308)"),
            ("skin", "mu: 0.5", "skin: 1e308", "huge (1e308)"),
            ("n_grains", "n_grains: 20", "n_grains: 0", "zero"),
            ("seed", "seed: 3", "seed: -3", "negative"),
            ("preparation.max_steps", "max_steps: 400000", "max_steps: 0", "zero"),
            ("d_min_over_d_max", "mu: 0.5", "d_min_over_d_max: 1.5", "inconsistent (> 1)"),
            ("colour", "mu: 0.5", "colour: blue", "unknown key"),
            ("preparation.speed", "max_steps: 400000", "speed: 2", "unknown nested key")]:
        rev_config_case(f"{key}: {label}", sub(base, old, bad), ["rev.yaml", key])

    rev_config_case("non-scalar key", REV_CONFIG + "? [a, b]\n: 1\n", ["rev.yaml"])

    # --- dem-run F path (YAML) ------------------------------------------------------------------
    def f_path_case(name, make, expect):
        cases.append(Case("F path YAML (dem-run)", name, make, expect))

    cases.append(Case("F path YAML (dem-run)", "valid (the fixture)",
                      lambda p: write_bytes(p, F_PATH.encode()), [], valid=True))
    for name, make in FILE_LEVEL:
        f_path_case(name, lambda p, m=make: m(p, F_PATH.encode()), ["F.yaml"])
    for name, text, expect in [
            ("NaN entry", "F: [[.nan, 0, 0, 1]]\n", ["F[0]"]),
            ("det F < 0", "F: [[-1, 0, 0, 1]]\n", ["F[0]"]),
            ("string where number", "F: [[a, 0, 0, 1]]\n", ["F[0]"]),
            ("three entries", "F: [[1, 0, 0]]\n", ["F[0]"]),
            ("map where list", "F: {F11: 1}\n", ["'F'"]),
            ("unknown key", F_PATH + "G: 1\n", ["'G'"]),
            ("empty list", "F: []\n", ["'F'"])]:
        f_path_case(name, lambda p, t=text: write_bytes(p, t.encode()), ["F.yaml"] + expect)

    # --- femdem run scene ---------------------------------------------------------------------
    couple_valid = couple_scene(rev_h5)

    def couple_case(name, text, expect):
        cases.append(Case("femdem run scene", name,
                          lambda p, t=text: write_bytes(p, t.encode()), expect))

    cases.append(Case("femdem run scene", "valid (the fixture)",
                      lambda p: write_bytes(p, couple_valid.encode()), [], valid=True))
    for name, make in FILE_LEVEL:
        if name == "truncated to half":
            # Cut in the middle of the key 'tangent', near the half: the exact half moves with
            # the length of the REV file's path (the work folder), and in a short one it fell
            # after a complete line, leaving a valid scene that runs.
            cut = couple_valid.index("tangent:") + 4
            make = lambda p, v, c=cut: write_bytes(p, v[:c])
        cases.append(Case("femdem run scene", name,
                          lambda p, m=make: m(p, couple_valid.encode()), ["scene.yaml"]))
    for key, old, bad, label in [
            ("sigma2", "sigma2: 100.0e3", "sigma2: abc", "string where number"),
            ("sigma2", "sigma2: 100.0e3", "sigma2: .nan", "NaN"),
            ("sigma2", "sigma2: 100.0e3", "sigma2: .inf", "inf"),
            ("sigma2", "sigma2: 100.0e3", "sigma2: 1e400", "1e400"),
            ("sigma2", "sigma2: 100.0e3", "sigma2: -1", "negative"),
            ("sigma2", "sigma2: 100.0e3", "sigma2: 0", "zero"),
            ("geometry", "geometry: {width: 0.05, height: 0.1, nx: 1, ny: 1}",
             "geometry: [0.05, 0.1]", "list where map"),
            ("geometry.nx", "nx: 1,", "nx: two,", "string where integer"),
            ("geometry.width", "width: 0.05", "width: 1e308", "huge (1e308)"),
            ("geometry.nx", "nx: 1, ny: 1", "nx: 100000, ny: 100000", "huge element count"),
            ("loading.increments", "increments: 1", "increments: 0", "zero"),
            ("loading.axial_strain", "axial_strain: 0.001", "axial_strain: 0.7",
             "out of range"),
            ("law.relaxation.unbalanced_tolerance", "unbalanced_tolerance: 0",
             "unbalanced_tolerance: .nan", "NaN"),
            ("law.tangent", "tangent: elastic", "tangent: magic", "unknown name"),
            ("law.time_step_scale", "tangent: elastic",
             "tangent: elastic\n  time_step_scale: 0", "zero"),
            ("law.time_step_scale", "tangent: elastic",
             "tangent: elastic\n  time_step_scale: 3", "above 2"),
            ("law.secant_tangent", "tangent: elastic",
             "tangent: elastic\n  secant_tangent: sometimes", "not a mode"),
            ("law.reuse", "tangent: elastic", "tangent: elastic\n  reuse: 0.2", "not a map"),
            ("law.reuse.across", "tangent: elastic",
             "tangent: elastic\n  reuse: {along: 0.2, across: 1.5}", "out of range"),
            ("law.reuse.previous", "tangent: elastic",
             "tangent: elastic\n  reuse: {along: 0.2, across: 0.05, previous: -1}", "negative"),
            ("threads", "threads: 1", "threads: 1000000000", "huge"),
            ("imperfection.cells", "threads: 1", "threads: 1\nimperfection: {cells: [[a, b]]}",
             "string where integer"),
            ("imperfection.cells", "threads: 1", "threads: 1\nimperfection: {cells: [[3, 0]]}",
             "weak cell outside the mesh"),
            ("depth", "threads: 1", "threads: 1\ndepth: 2", "unknown key"),
            ("rev", f"rev:\n  file: {rev_h5}\n", "", "missing required key"),
            ("loading.increments", "increments: 1", "increments: [1]", "list where number"),
            ("newton.max_iterations", "max_iterations: 10", "max_iterations: 1e400",
             "1e400 where integer"),
            ("newton.anderson_depth", "max_iterations: 10", "max_iterations: 10, anderson_depth: -1",
             "negative"),
            ("newton.line_search_floor", "max_iterations: 10",
             "max_iterations: 10, line_search_floor: -0.1", "negative"),
            ("newton.stall_iterations_at_floor", "max_iterations: 10",
             "max_iterations: 10, stall_iterations_at_floor: -2", "negative"),
            ("newton.easy_iterations", "max_iterations: 10",
             "max_iterations: 10, easy_iterations: -1", "negative"),
            ("newton.grow_factor", "max_iterations: 10", "max_iterations: 10, grow_factor: 0.5",
             "below 1"),
            ("newton.stall_iterations_at_floor", "max_iterations: 10",
             "max_iterations: 10, stall_iterations: 0, stall_iterations_at_floor: 2",
             "without the cycling policy"),
            ("path_following.control", "threads: 1", "threads: 1\npath_following: {control: riks}",
             "unknown name"),
            ("path_following.max_growth", "threads: 1",
             "threads: 1\npath_following: {control: lateral, max_growth: 0.5}", "below 1"),
            ("path_following.increment", "threads: 1",
             "threads: 1\npath_following: {control: arc_length, increment: -1}", "negative"),
            ("path_following.stride", "threads: 1",
             "threads: 1\npath_following: {control: arc_length, stride: 2}", "unknown key"),
            ("path_following.control", "threads: 1",
             "threads: 1\npath_following: {control: weak_zone}", "weak_zone without imperfection")]:
        couple_case(f"{key}: {label}", sub(couple_valid, old, bad), ["scene.yaml", key])
    couple_case("rev.config.d_min_over_d_max: inconsistent (> 1)",
                sub(couple_valid, f"file: {rev_h5}", "config: {n_grains: 20, d_min_over_d_max: 1.5}"),
                ["scene.yaml (rev.config)", "d_min_over_d_max"])
    couple_case("non-scalar key", couple_valid + "? [a, b]\n: 1\n", ["scene.yaml"])
    couple_case("rev.file: nonexistent", sub(couple_valid, rev_h5, "no-such-rev.h5"),
                ["no-such-rev.h5"])

    # --- fem-run scene ------------------------------------------------------------------------
    def fem_case(name, text, expect):
        cases.append(Case("fem-run scene", name, lambda p, t=text: write_bytes(p, t.encode()),
                          expect))

    cases.append(Case("fem-run scene", "valid (the fixture)",
                      lambda p: write_bytes(p, FEM_SCENE.encode()), [], valid=True))
    for name, make in FILE_LEVEL:
        cases.append(Case("fem-run scene", name, lambda p, m=make: m(p, FEM_SCENE.encode()),
                          ["scene.yaml"]))
    for key, old, bad, label in [
            ("materials.domain.young", "young: 100", "young: abc", "string where number"),
            ("materials.domain.young", "young: 100", "young: .nan", "NaN"),
            ("materials.domain.young", "young: 100", "young: .inf", "inf"),
            ("materials.domain.young", "young: 100", "young: 1e400", "1e400"),
            ("materials.domain.young", "young: 100", "young: -100", "negative"),
            ("materials.domain.young", "young: 100", "young: 0", "zero"),
            ("materials.domain.poisson", "poisson: 0.3", "poisson: 0.5", "out of range"),
            ("mesh.rectangle.width", "width: 1", "width: 1e308", "huge (1e308)"),
            ("stages[0].pressures[0].value", "value: 1.0", "value: .nan", "NaN"),
            ("stages[0].displacements[1].uy", "uy: -0.01", "uy: .inf", "inf"),
            ("solver.residual_tolerance", "residual_tolerance: 1.0e-8",
             "residual_tolerance: .inf", "inf"),
            ("solver.anderson_depth", "max_iterations: 10", "max_iterations: 10, anderson_depth: 50",
             "above 20"),
            ("stages[0].increments", "increments: 1", "increments: 0", "zero"),
            ("materail", "kinematics: small\n",
             "kinematics: small\nmaterail: {domain: {law: neo_hookean}}\n", "unknown key"),
            ("materials", "materials:\n  domain: {law: linear_elastic, young: 100, poisson: 0.3}\n",
             "", "missing required key"),
            ("mesh.rectangle.weak_cells[0]", "element: Q4}", "element: Q4, weak_cells: [[2, 0]]}",
             "weak cell outside the mesh"),
            ("lid", "group: top,", "group: lid,", "group not in the mesh"),
            ("stages[0].path_following.control", "  - increments: 1\n",
             "  - increments: 1\n    path_following: {control: riks}\n", "unknown name"),
            ("stages[0].path_following.terms", "  - increments: 1\n",
             "  - increments: 1\n    path_following: {control: displacement}\n",
             "displacement control without terms"),
            ("stages[0].path_following.terms[0].component", "  - increments: 1\n",
             "  - increments: 1\n    path_following: {control: displacement, terms: "
             "[{group: top, component: z}]}\n", "component not x or y")]:
        fem_case(f"{key}: {label}", sub(FEM_SCENE, old, bad), ["scene.yaml", key])
    fem_case("stages: map where list", FEM_SCENE.split("stages:")[0] + "stages: {increments: 1}\n",
             ["scene.yaml", "stages"])
    fem_case("non-scalar key", FEM_SCENE + "? [a, b]\n: 1\n", ["scene.yaml"])

    # --- gmsh mesh (through a fem-run scene) --------------------------------------------------
    def mesh_case(name, make, expect, scene_text=None):
        cases.append(Case("gmsh mesh (fem-run)", name, make, expect))
        cases[-1].scene_text = scene_text

    valid_msh = msh_text().encode()
    cases.append(Case("gmsh mesh (fem-run)", "valid (the fixture)",
                      lambda p: write_bytes(p, valid_msh), [], valid=True))
    for name, make in FILE_LEVEL:
        mesh_case(name, lambda p, m=make: m(p, valid_msh), ["mesh.msh"])

    def with_node(tag, xyz):
        return [(t, xyz if t == tag else c) for t, c in MSH_NODES]

    def with_element(tag, typ=None, phys=None, conn=None):
        out = []
        for t, ty, ph, cn in MSH_ELEMENTS:
            if t == tag:
                ty, ph, cn = typ or ty, ph if phys is None else phys, conn or cn
            out.append((t, ty, ph, cn))
        return out

    for name, text, expect in [
            ("missing physical group 'top'",
             msh_text(names=[n for n in MSH_NAMES if n[2] != "top"],
                      elements=[e for e in MSH_ELEMENTS if e[2] != 2]), ["mesh.msh", "top"]),
            ("material group missing (surface named 'block')",
             msh_text(names=[(2, 3, "block") if n[2] == "domain" else n for n in MSH_NAMES]),
             ["mesh.msh", "domain"]),
            ("unsupported element type (3-node triangle)",
             msh_text(elements=with_element(6, typ=2, conn="2 3 6")), ["mesh.msh", "element type"]),
            ("inverted element", msh_text(elements=with_element(5, conn="1 4 5 2")),
             ["mesh.msh", "element 5"]),
            ("node reference out of range", msh_text(elements=with_element(5, conn="1 2 99 4")),
             ["mesh.msh"]),
            ("NaN coordinate", msh_text(nodes=with_node(5, "nan 1 0")), ["mesh.msh", "node 5"]),
            ("huge coordinate (1e308)", msh_text(nodes=with_node(5, "1e308 1 0")),
             ["mesh.msh"]),
            ("z != 0", msh_text(nodes=with_node(5, "1 1 0.5")), ["mesh.msh", "node 5"]),
            ("duplicate physical name",
             msh_text(names=[(1, 2, "bottom") if n[2] == "top" else n for n in MSH_NAMES]),
             ["mesh.msh", "top"]),
            ("element in no 2D group", msh_text(elements=with_element(6, phys=0)),
             ["mesh.msh", "element 6"])]:
        mesh_case(name, lambda p, t=text: write_bytes(p, t.encode()), expect)
    mesh_case("wrong extension (.txt)", lambda p: write_bytes(p, valid_msh), ["mesh.txt"])
    cases[-1].mesh_name = "mesh.txt"

    # --- REV state HDF5 (dem-run --rev; a few through dem-export and rev-paraview) ------------
    def rev_case(name, make, expect, reader="dem-run"):
        cases.append(Case(f"REV state HDF5 ({reader})", name, make, expect))
        cases[-1].reader = reader

    valid_rev = open(rev_h5, "rb").read()
    for reader in ("dem-run", "dem-export", "rev-paraview"):
        cases.append(Case(f"REV state HDF5 ({reader})", "valid (the fixture)",
                          lambda p: write_bytes(p, valid_rev), [], valid=True))
        cases[-1].reader = reader
    for name, make in FILE_LEVEL:
        rev_case(name, lambda p, m=make: m(p, valid_rev), ["in.h5"])
    n = len(h5py.File(rev_h5, "r")["rev/radius"])
    for name, edit, expect in [
            ("dataset 'sx' deleted", delete("rev/sx"), ["sx"]),
            ("group '/rev' deleted", delete("rev"), ["rev"]),
            ("'radius' of string type", replace_dataset(
                "rev/radius", lambda v: np.array([b"r"] * len(v))), ["radius"]),
            ("'h' of wrong length (3)", replace_dataset("rev/h", lambda v: v[:3]), ["'h'"]),
            ("'sx' two-dimensional", replace_dataset("rev/sx", lambda v: v.reshape(-1, 1)),
             ["sx"]),
            ("'pair_second' out of range", set_entry("rev/pair_second", 0, 10 * n), ["pairs"]),
            ("format attribute of another name", string_attribute("rev", "format",
                                                                  "femdem-exchange-request"),
             ["format"]),
            ("newer format_version (2)", set_attribute("rev", "format_version", np.int32(2)),
             ["version 2"]),
            ("format_version of array shape", set_attribute("rev", "format_version",
                                                            np.array([1, 1], dtype=np.int32)),
             ["format_version"]),
            ("NaN in positions (sx)", set_entry("rev/sx", 0, np.nan), ["sx"]),
            ("position outside the cell (sx = 1e300)", set_entry("rev/sx", 0, 1e300), ["sx"]),
            ("inf radius", set_entry("rev/radius", 0, np.inf), ["radius"]),
            ("negative radius", set_entry("rev/radius", 0, -0.5), ["radius"]),
            ("NaN in cell matrix h", set_entry("rev/h", 0, np.nan), ["'h'"]),
            ("NaN in h_reference", set_entry("rev/h_reference", 0, np.nan), ["h_reference"]),
            ("NaN in velocity_gradient", set_entry("rev/velocity_gradient", 1, np.nan),
             ["velocity_gradient"]),
            ("NaN in tangential_force", set_entry("rev/tangential_force", 0, np.nan),
             ["tangential_force"]),
            ("NaN normal stiffness (scalars[0])", set_entry("rev/scalars", 0, np.nan),
             ["scalars"]),
            ("negative normal stiffness (scalars[0])", set_entry("rev/scalars", 0, -1.0),
             ["scalars"]),
            ("zero time step (scalars[5])", set_entry("rev/scalars", 5, 0.0), ["time step"])]:
        rev_case(name, lambda p, e=edit: h5_edit(e)(p, rev_h5), expect)
    for reader in ("dem-export", "rev-paraview"):
        for name, edit, expect in [
                ("NaN in positions (sx)", set_entry("rev/sx", 0, np.nan), ["sx"]),
                ("dataset 'radius' deleted", delete("rev/radius"), ["radius"])]:
            rev_case(name, lambda p, e=edit: h5_edit(e)(p, rev_h5), expect, reader)
        rev_case("truncated to half", lambda p: make_half(p, valid_rev), [], reader)

    # --- co-simulation request (femdem-rev --request) ------------------------------------------
    def request_case(name, make, expect):
        cases.append(Case("exchange request HDF5 (femdem-rev)", name, make, expect))

    valid_request = open(request_h5, "rb").read()
    cases.append(Case("exchange request HDF5 (femdem-rev)", "valid (the fixture)",
                      lambda p: write_bytes(p, valid_request), [], valid=True))
    for name, make in FILE_LEVEL:
        request_case(name, lambda p, m=make: m(p, valid_request), ["request-0.h5"])
    for name, edit, expect in [
            ("dataset 'F' deleted", delete("F"), ["'F'"]),
            ("'F' of wrong shape (n x 3)", replace_dataset("F", lambda v: v[:, :3]), ["'F'"]),
            ("'F' of string type", replace_dataset(
                "F", lambda v: np.array([[b"x"] * 4] * len(v))), ["'F'"]),
            ("NaN in F", set_entry("F", 0, np.nan), ["'F'"]),
            ("format attribute of another name",
             string_attribute("/", "format", "femdem-exchange-response"), ["format"]),
            ("newer version (2)", set_attribute("/", "version", 2.0), ["version"]),
            ("'part_offsets' inconsistent with n_points", set_attribute("/", "n_points", 9.0),
             ["part_offsets"]),
            ("parts = 0", set_attribute("/", "parts", 0.0), ["parts"]),
            ("negative sigma2", set_attribute("/", "sigma2", -1.0), ["sigma2"]),
            ("inf inertial_number", set_attribute("/", "inertial_number", np.inf),
             ["inertial_number"]),
            ("unknown tangent_kind (7)", set_attribute("/", "tangent_kind", 7.0),
             ["tangent_kind"]),
            ("NaN perturbation", set_attribute("/", "perturbation", np.nan), ["perturbation"]),
            ("NaN max_increment", set_attribute("/", "max_increment", np.nan),
             ["max_increment"]),
            ("NaN in frame", set_entry("frame", 0, np.nan), ["frame"]),
            ("frame not orthogonal", set_entry("frame", 0, 2.0), ["frame"]),
            ("base not an earlier request", set_attribute("/", "base", 3.0), ["base"]),
            ("'request' of array shape", set_attribute("/", "request", np.array([0.0, 0.0])),
             ["request"])]:
        request_case(name, lambda p, e=edit: h5_edit(e)(p, request_h5), ["request-0.h5"] + expect)

    def initial_edit(make_initial):
        def make(p):
            write_bytes(p, valid_request)
            make_initial(os.path.join(os.path.dirname(p), "initial-0.h5"))
        return make

    request_case("initial-0.h5 missing", initial_edit(os.remove), ["initial-0.h5"])
    request_case("initial-0.h5 truncated",
                 initial_edit(lambda q: make_half(q, open(initial_h5, "rb").read())),
                 ["initial-0.h5"])
    request_case("initial-0.h5 with NaN positions",
                 initial_edit(lambda q: h5_edit(set_entry("rev/sx", 0, np.nan))(q, initial_h5)),
                 ["initial-0.h5", "sx"])

    # --- FEM results HDF5 (fem-plot-map --results; only with matplotlib) -----------------------
    if args.with_plot:
        fem_out = os.path.join(fixtures, "fem-out")
        scene_fem = os.path.join(fixtures, "fem-scene.yaml")
        write_bytes(scene_fem, FEM_SCENE.encode())
        fixture([tool["fem-run"], "--scene", scene_fem, "--out", fem_out, "--quiet"],
                "FEM results (fem-run)")
        results_h5 = os.path.join(fem_out, "results.h5")
        valid_results = open(results_h5, "rb").read()
        last = "increments/" + sorted(h5py.File(results_h5, "r")["increments"].keys())[-1]

        def results_case(name, make, expect, valid=False):
            cases.append(Case("FEM results HDF5 (fem-plot-map)", name, make, expect, valid))

        results_case("valid (the fixture)", lambda p: write_bytes(p, valid_results), [], True)
        for name, make in FILE_LEVEL:
            results_case(name, lambda p, m=make: m(p, valid_results), ["results.h5"])
        for name, edit, expect in [
                ("dataset '/mesh/nodes' deleted", delete("mesh/nodes"), ["/mesh/nodes"]),
                ("group '/increments' deleted", delete("increments"), ["/increments"]),
                ("cell field deleted", delete(last + "/cell/strain_deviator_J2"),
                 ["strain_deviator_J2"]),
                ("'/mesh/nodes' of string type", replace_dataset(
                    "mesh/nodes", lambda v: np.array([[b"x", b"y"]] * len(v))), ["/mesh/nodes"]),
                ("'/mesh/nodes' of wrong shape (n x 3)", replace_dataset(
                    "mesh/nodes", lambda v: np.hstack([v, v[:, :1]])), ["/mesh/nodes"]),
                ("displacement of wrong shape", replace_dataset(
                    last + "/displacement", lambda v: v[:-1]), ["displacement"]),
                ("NaN in node coordinates", set_entry("mesh/nodes", 0, np.nan), ["/mesh/nodes"]),
                ("NaN in displacement", set_entry(last + "/displacement", 1, np.nan),
                 ["displacement"]),
                ("NaN in the cell field", set_entry(last + "/cell/strain_deviator_J2", 0, np.nan),
                 ["strain_deviator_J2"]),
                ("connectivity out of range", replace_dataset(
                    "mesh/connectivity", lambda v: v + 1000), ["/mesh/connectivity"])]:
            results_case(name, lambda p, e=edit: h5_edit(e)(p, results_h5), ["results.h5"] + expect)

    # --- run every case -----------------------------------------------------------------------
    rows, failures = [], 0
    for index, case in enumerate(cases):
        if args.only and args.only not in case.fmt and args.only not in case.name:
            continue
        folder = os.path.join(work, f"case-{index:03d}")
        out = os.path.join(folder, "out")
        os.makedirs(out)
        guarded = []  # files with known bytes at the tool's output paths
        if case.fmt.startswith("REV config"):
            bad = os.path.join(folder, "rev.yaml")
            case.make(bad)
            argv = [tool["dem-pack"], "--config", bad, "--out", os.path.join(out, "rev.h5")]
            guarded = ["rev.h5"]
        elif case.fmt.startswith("FEM results"):
            bad = os.path.join(folder, "results.h5")
            case.make(bad)
            argv = [tool["fem-plot-map"], "--results", bad, "--out", os.path.join(out, "map.png")]
            guarded = ["map.png"]
        elif case.fmt.startswith("F path"):
            bad = os.path.join(folder, "F.yaml")
            case.make(bad)
            argv = [tool["dem-run"], "--rev", rev_h5, "--path", bad, "--output-every", "0.001",
                    "--out", os.path.join(out, "run.h5"), "--csv", os.path.join(out, "run.csv"),
                    "--quiet"]
            guarded = ["run.h5", "run.csv"]
        elif case.fmt == "femdem run scene":
            bad = os.path.join(folder, "scene.yaml")
            case.make(bad)
            # (--overwrite: the sentinels stand for earlier results, which a bad scene must spare)
            argv = [tool["femdem"], "run", "--scene", bad, "--out", out, "--quiet", "--overwrite"]
            guarded = ["history.csv", "gauss.csv", "rev.h5"]
        elif case.fmt == "fem-run scene":
            bad = os.path.join(folder, "scene.yaml")
            case.make(bad)
            argv = [tool["fem-run"], "--scene", bad, "--out", out, "--quiet", "--overwrite"]
            guarded = ["results.h5", "results.xdmf", "history.csv"]
        elif case.fmt.startswith("gmsh mesh"):
            bad = os.path.join(folder, getattr(case, "mesh_name", "mesh.msh"))
            case.make(bad)
            scene = os.path.join(folder, "scene.yaml")
            write_bytes(scene, mesh_scene(os.path.basename(bad)).encode())
            argv = [tool["fem-run"], "--scene", scene, "--out", out, "--quiet", "--overwrite"]
            guarded = ["results.h5", "results.xdmf", "history.csv"]
        elif case.fmt.startswith("REV state"):
            bad = os.path.join(folder, "in.h5")
            case.make(bad)
            if case.reader == "dem-run":
                argv = [tool["dem-run"], "--rev", bad, "--strain", "0.001", "--output-every",
                        "0.001", "--out", os.path.join(out, "run.h5"), "--csv",
                        os.path.join(out, "run.csv"), "--quiet"]
                guarded = ["run.h5", "run.csv"]
            elif case.reader == "dem-export":
                argv = [tool["dem-export"], "--rev", bad, "--lammps", os.path.join(out, "rev.data")]
                guarded = ["rev.data"]
            else:
                argv = [tool["rev-paraview"], "--rev", bad, "--out", out, "--quiet", "--overwrite"]
                guarded = ["rev.h5", "rev.xdmf"]
        else:  # exchange request: the folder holds the request and the initial REV state
            domain = os.path.join(folder, "domain")
            os.makedirs(domain)
            shutil.copyfile(initial_h5, os.path.join(domain, "initial-0.h5"))
            bad = os.path.join(domain, "request-0.h5")
            case.make(bad)
            out = domain  # the response is written next to the request
            argv = [tool["femdem-rev"], "--request", bad, "--part", "0/1"]
            guarded = ["response-0-part-0-of-1.h5"]
        for name in guarded:
            write_bytes(os.path.join(out, name), SENTINEL)
        before = snapshot(out)
        inputs_before = digest(bad) if os.path.isfile(bad) else None
        code, stdout, stderr, elapsed = run_tool(argv, args.timeout)
        after = snapshot(out)
        inputs_after = digest(bad) if os.path.isfile(bad) else None
        problems = check(case, code, stdout, stderr, elapsed, before, after, inputs_before,
                         inputs_after, args.timeout)
        failures += bool(problems)
        message = first_line(stderr)
        # Paths of this run's scratch folder say nothing to a reader of the table.
        message = message.replace(folder + "/", "").replace(fixtures + "/", "")
        rows.append((case.fmt, case.name, code, elapsed, message, problems))
        status = "ok  " if not problems else "FAIL"
        print(f"{status} {case.fmt:38s} {case.name:52s} exit {code}  {elapsed:5.2f}s  {message[:110]}")
        for p in problems:
            print(f"       -> {p}")
        sys.stdout.flush()

    if args.markdown:
        with open(args.markdown, "w") as f:
            f.write("| format (tool) | case | exit | message (first line of stderr) |\n")
            f.write("|---|---|---|---|\n")
            for fmt, name, code, _, message, problems in rows:
                cell = f"`{message.replace('|', '/')}`" if message else "(runs)"
                if problems:
                    cell += " **FAIL: " + "; ".join(problems).replace("|", "/") + "**"
                f.write(f"| {fmt} | {name} | {code} | {cell} |\n")
    print(f"{len(rows)} cases, {failures} failed")
    print("PASS" if failures == 0 and rows else "FAIL")
    return 0 if failures == 0 and rows else 1


if __name__ == "__main__":
    sys.exit(main())
