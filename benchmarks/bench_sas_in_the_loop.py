"""Wall time of the SAS-in-the-loop study (``heliship design sas_in_the_loop``) as a user runs it.

The study runs in a fresh process of the installed command, from a temporary directory, after
the baseline measured in the same run: the ``heliship trim`` of the README (the 15-point sweep,
a fresh process), as in ``bench_recipes.py``. The ratio shows the study as a multiple of a fixed
piece of work, comparable across loads and machines. From the study's ``summary.json`` and
``runs.csv``: the wall time per control law (its pilot designs, builds and runs), the seconds
flown and the wall time spent flying.

    python benchmarks/bench_sas_in_the_loop.py           # the smoke study (baseline and optimised SAS)
    python benchmarks/bench_sas_in_the_loop.py --full    # the full study (long)
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

from bench_recipes import heliship_command, machine_line, run_study, trim_baseline


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--full", action="store_true", help="the full study instead of the smoke one")
    ap.add_argument("--keep", default=None, help="copy the study's output folder here (must not exist)")
    a = ap.parse_args(argv)
    if a.keep and Path(a.keep).exists():
        ap.error(f"--keep {a.keep}: exists")
    exe = heliship_command()
    print(machine_line())
    with tempfile.TemporaryDirectory() as d:
        base = trim_baseline(exe, d, width=44)
        options = [] if a.full else ["--smoke", "--laws", "baseline,optimized"]
        wall, out, summary, rows = run_study(exe, d, "sas_in_the_loop", "full" if a.full else "smoke", options, base)
        flown = sum(float(r["flown_s"]) for r in rows if r["flown_s"])
        flying = sum(float(r["wall_time_s"]) for r in rows if r.get("wall_time_s"))
        print(f"  {len(rows)} runs, {flown:.0f} s flown in {flying:.1f} s of wall time "
              f"({flown / max(flying, 1e-9):.1f} x real time); {summary['stopped']} stopped")
        for law, t in summary["wall_time_s"]["laws"].items():
            print(f"  {law:12s} {t:8.1f} s (pilot designs, step builds, runs)")
        if a.keep:
            import shutil

            shutil.copytree(out, a.keep)
            print(f"  output kept in {a.keep}")
    print(machine_line("end"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
