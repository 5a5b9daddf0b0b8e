#!/usr/bin/python3
"""Follows docs/getting-started.md from a fresh clone, step by step (ctest: getting-started).

  follow_page.py SOURCE_TREE WORK_DIR

Clones SOURCE_TREE (its committed HEAD) into WORK_DIR/femdem, reads the page *of the clone*,
and runs every ```bash block in order in one bash session (set -euo pipefail, from the top of
the clone), except the blocks preceded by a `<!-- not run by the test: ... -->` comment. Then
checks what the page says the steps produce. Prints PASS at the end; any failing command
stops the run with its exit status.
"""
import os
import re
import shutil
import subprocess
import sys
import time


def blocks(page):
    """(skipped, reason, code) for every fenced block, in order."""
    out = []
    lines = open(page).read().splitlines()
    i = 0
    last_text = ""
    while i < len(lines):
        m = re.match(r"^```(\w*)\s*$", lines[i])
        if not m:
            if lines[i].strip():
                last_text = lines[i].strip()
            i += 1
            continue
        lang = m.group(1)
        j = i + 1
        body = []
        while j < len(lines) and not lines[j].startswith("```"):
            body.append(lines[j])
            j += 1
        skip = re.match(r"<!-- not run by the test: (.*) -->", last_text)
        out.append((lang, skip.group(1) if skip else None, "\n".join(body)))
        last_text = ""
        i = j + 1
    return out


def main():
    if len(sys.argv) != 3:
        print(__doc__)
        return 2
    source, work = sys.argv[1], os.path.abspath(sys.argv[2])
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    clone = os.path.join(work, "femdem")
    head = subprocess.run(["git", "-C", source, "rev-parse", "HEAD"], check=True,
                          capture_output=True, text=True).stdout.strip()
    subprocess.run(["git", "clone", "-q", source, clone], check=True)
    subprocess.run(["git", "-C", clone, "checkout", "-q", "--detach", head], check=True)
    print(f"cloned {source} at {head[:12]} into {clone}")
    page = os.path.join(clone, "docs", "getting-started.md")
    script = ["set -euo pipefail"]
    run, skipped = 0, 0
    for lang, reason, code in blocks(page):
        if lang != "bash" and reason is None:
            continue  # cmake snippets, yaml, output samples: not commands
        if reason is not None:
            skipped += 1
            print(f"skipped block ({reason}):\n{code}\n")
            continue
        run += 1
        script.append(f'echo "--- step {run} (at $SECONDS s)"')
        script.append("set -x")
        script.append(code)
        script.append("set +x")
    if run < 8:
        print(f"FAIL: only {run} runnable blocks on the page")
        return 1
    start = time.monotonic()
    p = subprocess.run(["bash", "-c", "\n".join(script)], cwd=clone)
    wall = time.monotonic() - start
    if p.returncode != 0:
        print(f"FAIL: a step of the page exited with {p.returncode} (after {wall:.0f} s)")
        return 1
    # What the page says the steps produce.
    expected = ["try/rev.h5", "try/biaxial.csv", "try/fig3.png", "try/micro.png", "try/fig2.png",
                "try/rev-paraview/rev.xdmf", "try/rev-paraview/rev.h5",
                "try/block/results.xdmf", "try/block-map.png", "try/tiny/history.csv",
                "try/tiny/gauss.csv", "try/prefix/lib/cmake/femdem/femdemConfig.cmake",
                "try/consumer/consumer"]
    missing = [f for f in expected if not os.path.exists(os.path.join(clone, f))]
    if missing:
        print(f"FAIL: the steps did not produce {', '.join(missing)}")
        return 1
    with open(os.path.join(clone, "try/tiny/history.csv")) as f:
        rows = f.read().splitlines()
    if len(rows) != 1 + 5:  # header, increment 0, 4 increments
        print(f"FAIL: try/tiny/history.csv has {len(rows)} lines, expected 6")
        return 1
    print(f"{run} blocks run, {skipped} skipped, {wall:.0f} s")
    print("PASS")
    return 0


if __name__ == "__main__":
    sys.exit(main())
