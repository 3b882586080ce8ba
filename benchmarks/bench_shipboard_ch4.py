"""Wall time of the chapter 4 study (``heliship design shipboard_ch4``) as a user runs it.

The study runs in a fresh process of the installed command, from a temporary directory. Two
figures are printed:

* the study's wall time, with the baseline measured in the same run: the ``heliship trim`` of
  the README (the 15-point sweep, a fresh process), as in ``bench_recipes.py``; the ratio shows
  the study as a multiple of a fixed piece of work, comparable across loads and machines;
* from the study's own ``summary.json`` and ``runs.csv``: the seconds flown, the wall time
  spent flying (the sum of the runs' wall times) and its real-time factor, and the share of
  the study that is preparation (trims, linear models, pilot designs), analysis and figures.

    python benchmarks/bench_shipboard_ch4.py                  # the smoke study
    python benchmarks/bench_shipboard_ch4.py --full           # the full study (long)
    python benchmarks/bench_shipboard_ch4.py --only jship     # one group of runs
    python benchmarks/bench_shipboard_ch4.py --full --only jship --starts 0   # full-length JSHIP runs, one start
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile

# the installed command and the timed subprocess, shared with the recipe benchmark (same folder)
from bench_recipes import heliship_command, machine_line, run_study, trim_baseline


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--full", action="store_true", help="the full study instead of the smoke one")
    ap.add_argument("--only", action="append", choices=("airwake", "tracking", "tracking_hover", "jship"),
                    help="one group of runs (repeatable)")
    ap.add_argument("--starts", type=float, nargs="+", default=None, help="airwake start times [s] of the study")
    a = ap.parse_args(argv)
    exe = heliship_command()
    print(machine_line())
    with tempfile.TemporaryDirectory() as d:
        base = trim_baseline(exe, d, width=44)
        options = [] if a.full else ["--smoke"]
        for g in a.only or []:
            options += ["--only", g]
        if a.starts:
            options += ["--starts"] + [f"{v:g}" for v in a.starts]
        wall, out, summary, rows = run_study(exe, d, "shipboard_ch4", "full" if a.full else "smoke", options, base)
        flown = sum(float(r["t_end_s"]) for r in rows)
        fly_wall = sum(float(r["wall_time_s"]) for r in rows)
        flying = float(summary["wall_time_s"]["flying"])
        print(f"  {len(rows)} runs, {flown:.0f} s flown in {fly_wall:.1f} s of run wall time "
              f"(real-time factor {flown / fly_wall:.2f}); flying phase incl. preparation {flying:.1f} s, "
              f"preparation {flying - fly_wall:.1f} s, analysis + figures {wall - flying:.1f} s (incl. start-up)")
    load = os.getloadavg() if hasattr(os, "getloadavg") else (float("nan"),) * 3
    print(f"load average at end {load[0]:.1f} / {load[1]:.1f} / {load[2]:.1f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
