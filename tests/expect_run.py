#!/usr/bin/env python3
"""Runs a test's command and checks both its exit status and its output.

CTest's PASS_REGULAR_EXPRESSION ignores the exit status (a run that prints the line and then
fails passes); this wrapper checks both: the status must be the expected one (default 0), the
combined stdout + stderr must match every --expect pattern and none of the --reject ones.

  expect_run.py [--exit N] [--expect REGEX]... [--reject REGEX]... -- command [args...]

Patterns are Python regular expressions searched with re.MULTILINE (^ and $ match at line
ends). The command's output is echoed so that ctest --output-on-failure shows it.
"""
import argparse
import re
import subprocess
import sys


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--exit", type=int, default=0, help="expected exit status [0]")
    ap.add_argument("--expect", action="append", default=[], help="pattern the output must match")
    ap.add_argument("--reject", action="append", default=[], help="pattern it must not match")
    ap.add_argument("command", nargs=argparse.REMAINDER)
    args = ap.parse_args()
    command = args.command[1:] if args.command[:1] == ["--"] else args.command
    if not command:
        ap.error("no command given (after --)")
    try:
        run = subprocess.run(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    except OSError as e:
        print(f"expect_run: cannot run {command[0]}: {e.strerror}", file=sys.stderr)
        return 1
    output = run.stdout.decode("utf-8", errors="replace")
    sys.stdout.write(output)
    failures = []
    if run.returncode != args.exit:
        failures.append(f"exit status {run.returncode}, expected {args.exit}")
    failures += [f"no match for '{p}'" for p in args.expect if not re.search(p, output, re.M)]
    failures += [f"unexpected match for '{p}'" for p in args.reject if re.search(p, output, re.M)]
    for f in failures:
        print(f"expect_run: FAIL: {f}", file=sys.stderr)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
