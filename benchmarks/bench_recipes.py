"""Run times of the design recipes as a user runs them: ``heliship design NAME [--smoke] -o DIR``.

Each recipe runs in a fresh process of the installed command (model build, trims, everything),
from a temporary directory. The baseline, measured in the same run and reported as the ratio,
is the ``heliship trim`` of the README (the 15-point sweep, also a fresh process): it shows how
loaded the machine was, so the recipe times can be compared across machines as a multiple of it.

    python benchmarks/bench_recipes.py                       # every recipe, smoke size
    python benchmarks/bench_recipes.py --full                # also the full-size runs (long)
    python benchmarks/bench_recipes.py --only hinf_sas sas_30kt
"""

from __future__ import annotations

import argparse
import os
import platform
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

FULL = {"airwake_spot8": ["--no-netcdf"], "hinf_sas": [], "sas_30kt": []}


def heliship_command():
    exe = shutil.which("heliship", path=str(Path(sys.executable).parent)) or shutil.which("heliship")
    if exe is None:
        raise SystemExit("the heliship command is not installed in this environment")
    return exe


def timed(cmd, cwd):
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, cwd=cwd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    dt = time.perf_counter() - t0
    if proc.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} failed ({proc.returncode}): {proc.stderr[-2000:]}")
    return dt


def machine_line(when="start") -> str:
    """The machine and its load average, printed at the start (and end) of every benchmark."""
    load = os.getloadavg() if hasattr(os, "getloadavg") else (float("nan"),) * 3
    return (f"machine: {platform.machine()}, {os.cpu_count()} cores, {platform.python_implementation()} "
            f"{platform.python_version()}; load average at {when} {load[0]:.1f} / {load[1]:.1f} / {load[2]:.1f}")


def trim_baseline(exe, folder, width=42) -> float:
    """The benchmarks' baseline: the README's ``heliship trim`` (15 speeds) in a fresh process; prints it."""
    base = timed([exe, "trim", "-o", str(Path(folder) / "trim.csv"), "--quiet"], folder)
    print(f"{'baseline: heliship trim (15 speeds)':{width}s} {base:8.1f} s   ratio 1.0")
    return base


def run_study(exe, folder, name, size, options, base, width=44):
    """Run ``heliship design NAME -q -o out OPTIONS`` in ``folder``, print its wall time and its
    ratio to the baseline ``base`` [s]; returns ``(wall, out folder, summary.json, runs.csv rows)``."""
    import csv
    import json

    wall = timed([exe, "design", name, "-q", "-o", "out", *options], folder)
    print(f"{f'{name} ({size})':{width}s} {wall:8.1f} s   ratio {wall / base:.1f}")
    out = Path(folder) / "out"
    with open(out / "runs.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    return wall, out, json.loads((out / "summary.json").read_text()), rows


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--full", action="store_true", help="also the full-size runs")
    ap.add_argument("--only", nargs="+", default=None, help="recipe names")
    a = ap.parse_args(argv)
    exe = heliship_command()
    names = a.only or list(FULL)
    print(machine_line())
    with tempfile.TemporaryDirectory() as d:
        base = trim_baseline(exe, d)
        for name in names:
            for size, extra in (("smoke", ["--smoke"]), ("full", FULL[name])):
                if size == "full" and not a.full:
                    continue
                out = Path(d) / f"{name}_{size}"
                t = timed([exe, "design", name, "-o", str(out), "-q", *extra], d)
                print(f"{'heliship design ' + name + (' --smoke' if size == 'smoke' else ''):42s} {t:8.1f} s   "
                      f"ratio {t / base:.1f}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
