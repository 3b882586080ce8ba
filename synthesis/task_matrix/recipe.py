"""Every shipboard task at 0 and 30 deg WOD in each airwake case, flown with the OCM pilot (a synthesis recipe).

For each task of :data:`heliship.tasks.TASKS` that is defined at the WOD (the JSHIP approaches
are defined at their own WOD only) and each airwake case (none, steady, time-varying) it flies
the task with :func:`heliship.tasks.fly_batch`: one run without airwake and in the steady
airwake (those runs have no randomness), one run per airwake start (the seed's 0, 8, 16, 24,
32 s) in the time-varying airwake; the jship pilot through the baseline SAS unless told
otherwise. Written to ``-o DIR`` (replaced as a whole once everything is written):

``runs.csv``
    One row per run: the :meth:`heliship.tasks.TaskBatch.summary` columns (completed or where it
    stopped, largest position error per phase, smallest margins, activity, hover and touchdown
    scores) plus ``task``, ``wod_deg``, ``airwake``.
``phases.csv``
    One row per run and phase: the tracking errors of the phase.
``table.md``
    Per task, WOD and case: runs flown to the end, the largest 3-D position error and the
    smallest pilot-stick margin per axis over the runs.
``summary.json``
    The refused combinations, counts and wall time.

This file is a study, not part of the library: heliship never imports it.
"""

from __future__ import annotations

import argparse
import sys

DESCRIPTION = "every shipboard task at 0 and 30 deg WOD in no, steady and time-varying airwake, with the OCM pilot"
MARGINS = ("min_margin_delta_lat_pct", "min_margin_delta_lon_pct", "min_margin_delta_col_pct", "min_margin_delta_ped_pct")


def table(runs) -> str:
    """The Markdown table of ``table.md`` from the ``runs.csv`` frame."""
    lines = ["| task | WOD [deg] | airwake | runs flown to the end | largest 3-D position error [ft] | "
             "smallest pilot-stick margin lat / lon / col / ped [%] |", "|---|---|---|---|---|---|"]
    for (task, wod, aw), g in runs.groupby(["task", "wod_deg", "airwake"], sort=False):
        stopped = g[g["diverged"].astype(bool)]
        note = "" if stopped.empty else " (" + "; ".join(
            f"start {r.airwake_start_s:g} s: {r.divergence_signal} at its stop at {r.t_end_s:.1f} s"
            for r in stopped.itertuples()) + ")"
        lines.append(f"| {task} | {wod:g} | {aw} | {len(g) - len(stopped)} of {len(g)}{note} | "
                     f"{g['max_position_error_ft'].max():.1f} | " + " / ".join(f"{g[c].min():.1f}" for c in MARGINS) + " |")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="heliship design task_matrix", description=DESCRIPTION)
    ap.add_argument("-o", "--output", default="out/task_matrix", help="output folder (default out/task_matrix)")
    ap.add_argument("--smoke", action="store_true", help="the landing task only, 2 s per run, one airwake start, smoke grid, not compiled")
    ap.add_argument("--tasks", nargs="+", default=None, help="tasks to fly (default all)")
    ap.add_argument("--pilot", default="jship", help="pilot preset (default jship)")
    ap.add_argument("--sas", default="baseline", help="SAS (default baseline)")
    ap.add_argument("--runs", type=int, default=5, help="time-varying runs per case (default 5: starts 0, 8, 16, 24, 32 s)")
    ap.add_argument("-q", "--quiet", action="store_true", help="no progress lines")
    args = ap.parse_args(argv)
    from heliship.synthesis import output_folder

    out = output_folder(ap, args.output)
    if not 1 <= args.runs <= 100:
        ap.error(f"--runs {args.runs}: must be in [1, 100]")

    import pandas as pd

    from heliship.commands.common import atomic_output_dir
    from heliship.errors import ConfigurationError, HelishipError
    from heliship.synthesis import Progress, write_json
    from heliship.tasks import AIRWAKE_CASES, TASKS, FlightSetup, fly_batch

    tasks = ["landing"] if args.smoke and args.tasks is None else (args.tasks or list(TASKS))
    unknown = [t for t in tasks if t not in TASKS]
    if unknown:
        ap.error(f"--tasks: unknown {unknown}; available: {', '.join(TASKS)}")
    extra = {"t_final_s": 2.0, "airwake_grid": "smoke", "airwake_duration_s": 20.0, "compile": False} if args.smoke else {}
    nruns = 1 if args.smoke else args.runs
    frames, phases, refused = [], [], []
    with Progress("task_matrix", quiet=args.quiet) as pr:
        try:
            for task in tasks:
                for wod in (0.0, 30.0):
                    for case in AIRWAKE_CASES:
                        try:
                            setup = FlightSetup(task=task, wod_deg=wod, airwake=case, pilot=args.pilot, sas=args.sas,
                                                **extra).validate()
                        except ConfigurationError as exc:
                            refused.append({"task": task, "wod_deg": wod, "airwake": case, "why": str(exc)})
                            continue
                        pr.phase(f"{task}, {wod:g} deg WOD, {case} airwake")
                        batch = fly_batch(setup, runs=nruns if case == "time-varying" else 1)
                        frames.append(batch.summary().assign(task=task, wod_deg=wod, airwake=case))
                        for r in batch:
                            phases.append(r.metrics.tracking.per_phase.reset_index().assign(
                                task=task, wod_deg=wod, airwake=case, airwake_start_s=r.airwake_start_s))
        except HelishipError as exc:
            print(f"task_matrix: {exc}", file=sys.stderr)
            return 1
        elapsed = pr.elapsed
    runs = pd.concat(frames, ignore_index=True)
    summary = {"smoke": bool(args.smoke), "pilot": args.pilot, "sas": args.sas, "runs": int(len(runs)),
               "stopped": int(runs["diverged"].astype(bool).sum()), "refused": refused, "elapsed_s": elapsed}
    with atomic_output_dir(out) as tmp:
        runs.to_csv(tmp / "runs.csv", index=False)
        pd.concat(phases, ignore_index=True).to_csv(tmp / "phases.csv", index=False)
        (tmp / "table.md").write_text(table(runs))
        write_json(tmp / "summary.json", summary)
    if not args.quiet:
        print(table(runs))
        print(f"{summary['runs']} runs, {summary['stopped']} stopped at a stop; {len(refused)} combinations not defined")
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
