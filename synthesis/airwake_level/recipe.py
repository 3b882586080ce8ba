"""The absolute level of the synthetic airwake, from the seed's hover over spot 8 (a synthesis recipe).

The seed's Table 5.1 filters, to which the synthetic airwake is calibrated, leave their absolute
level open (``models/airwake/README.md``). The seed does show what its CFD airwake does to the
aircraft: the hover over spot 8 at 30 kt with the OCM pilot and the SAS, 40 s of angular rates
and pilot inputs (seed Figs. 5.23-5.24 at 0 deg WOD, 5.26-5.27 at 30 deg; the extents of their
axes are in ``models/airwake/level.toml [reference]``). This recipe flies the same hover in
heliship (station keeping with no lead-in, 40 s hold, jship pilot, baseline SAS, the time-varying
synthetic airwake, five airwake starts) at a trial level, measures the half-range
``(max - min) / 2`` of ``p q r`` and of each pilot stick over the hold, and fits the level
(:func:`heliship.airwake.level.fit_level`) on the signals and WOD of ``level.toml [seed_hover]``.
It then flies the fitted level at both WODs as the check: the other WOD is not used in the fit,
and the fitted WOD shows whether the response scales with the level.

Written to ``-o DIR`` (replaced as a whole once everything is written):

``level.csv``
    One row per flown level, WOD and signal: the heliship half-range (mean, min and max over the
    starts), the seed's half-range and their ratio.
``fit.json``
    The fitted factor (on the unit-PSD sigmas; and as a multiple of the unit-variance level), the
    per-signal factors, the runs that stopped, the wall time.
``level.toml``
    The ``[seed_hover] factor`` line for ``models/airwake/level.toml``.

This file is a study, not part of the library: heliship never imports it.
"""

from __future__ import annotations

import argparse
import math
import sys

DESCRIPTION = "the absolute level of the synthetic airwake, fitted to the seed's hover over spot 8 (Figs. 5.23-5.27)"
STARTS = (0.0, 8.0, 16.0, 24.0, 32.0)
HOVER = {"lead_in_speed": 0.0, "hold_time": 40.0}
SMOKE = {"lead_in_speed": 0.0, "lead_in_time": 0.5, "deceleration_time": 1.0, "stabilise_time": 1.0, "hold_time": 3.0}


def half_ranges(run, t0):
    """Half-range of p, q, r [deg/s] and of each pilot stick [%] of a run from ``t0`` [s] (the hold) on."""
    import numpy as np

    from heliship.airwake.level import SIGNAL_UNITS

    sim = run.simulation
    t = np.asarray(sim.t)
    m = t >= t0 - 1e-9
    out = {}
    for s, unit in SIGNAL_UNITS.items():
        if unit == "deg/s":
            x = np.degrees(np.asarray(sim[s]).ravel()[m])
        else:
            x = np.asarray(sim[f"pilot.{s}"]).ravel()[m]
        out[s] = 0.5 * float(np.ptp(x))
    return out


def fly_level(factor, wod, starts, extra, progress):
    """Half-ranges of every run at ``factor`` (on the unit-PSD sigmas) and WOD; and the stops."""
    from heliship.tasks import FlightSetup, fly, prepare

    params = dict(SMOKE if extra else HOVER)
    setup = FlightSetup(task="station_keeping", wod_deg=wod, airwake="time-varying", airwake_level=float(factor),
                        task_parameters=params, **extra).validate()
    prepared = prepare(setup)
    t0 = sum(ph.duration_s for ph in prepared.trajectory.phases if ph.name != "hold")
    rows, stops = [], []
    for st in starts:
        progress(f"{wod:g} deg WOD, level {factor:.4g}, airwake start {st:g} s")
        r = fly(setup, seed=0, airwake_start_s=st, prepared=prepared)
        if r.diverged:
            stops.append({"wod_deg": wod, "factor": factor, "airwake_start_s": st, "why": r.divergence["message"]})
            continue
        rows.append(half_ranges(r, t0))
    return rows, stops


def summarise(rows, factor, wod, reference, what):
    """``level.csv`` rows of one flown level and WOD."""
    import numpy as np

    from heliship.airwake.level import SIGNAL_UNITS

    out = []
    for s in rows[0]:
        v = np.array([r[s] for r in rows])
        ref = reference.get(s)
        out.append({"flown": what, "factor": factor, "wod_deg": wod, "signal": s,
                    "unit": SIGNAL_UNITS[s], "runs": len(v),
                    "heliship_mean": float(v.mean()), "heliship_min": float(v.min()), "heliship_max": float(v.max()),
                    "seed": math.nan if ref is None else float(ref),
                    "ratio": math.nan if ref is None else float(v.mean() / ref)})
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="heliship design airwake_level", description=DESCRIPTION)
    ap.add_argument("-o", "--output", default="out/airwake_level", help="output folder (default out/airwake_level)")
    ap.add_argument("--trial", type=float, default=0.25,
                    help="trial level as a multiple of the unit-variance level at 0.01 s (default 0.25)")
    ap.add_argument("--no-check", action="store_true", help="do not fly the fitted level")
    ap.add_argument("--smoke", action="store_true", help="one start, 5.5 s hover on the smoke grid, not compiled")
    ap.add_argument("-q", "--quiet", action="store_true", help="no progress lines")
    args = ap.parse_args(argv)
    from heliship.synthesis import output_folder

    out = output_folder(ap, args.output)
    if not (math.isfinite(args.trial) and 0.01 <= args.trial <= 2.0):
        ap.error(f"--trial {args.trial}: must be in [0.01, 2]")

    import pandas as pd

    from heliship.airwake.level import fit_level, level_factor, load_level_data
    from heliship.commands.common import atomic_output_dir
    from heliship.errors import HelishipError
    from heliship.synthesis import Progress, write_json

    data = load_level_data()
    unit_variance = level_factor("unit_variance", 0.01)
    trial = args.trial * unit_variance
    starts = STARTS[:1] if args.smoke else STARTS
    extra = {"airwake_grid": "smoke", "airwake_duration_s": 20.0, "compile": False} if args.smoke else {}
    wods = sorted(data.reference)
    rows, stops = [], []
    with Progress("airwake_level", quiet=args.quiet) as pr:
        try:
            measured = {}
            for wod in wods:
                pr.phase(f"trial level at {wod:g} deg WOD")
                runs, st = fly_level(trial, wod, starts, extra, pr.say)
                stops += st
                if not runs:
                    raise HelishipError(f"every run at the trial level stopped at {wod:g} deg WOD; give a lower --trial")
                trial_rows = summarise(runs, trial, wod, data.reference[wod].half_range, "trial")
                rows += trial_rows
                measured[wod] = {r["signal"]: r["heliship_mean"] for r in trial_rows}
            k, per = fit_level(measured[data.fit_wod_deg], data.reference[data.fit_wod_deg].half_range,
                               data.fit_signals, trial)
            if not args.no_check:
                for wod in wods:
                    pr.phase(f"fitted level at {wod:g} deg WOD")
                    runs, st = fly_level(k, wod, starts, extra, pr.say)
                    stops += st
                    if runs:
                        rows += summarise(runs, k, wod, data.reference[wod].half_range, "fitted")
        except HelishipError as exc:
            print(f"airwake_level: {exc}", file=sys.stderr)
            return 1
        elapsed = pr.elapsed
    table = pd.DataFrame(rows)
    fit = {"smoke": bool(args.smoke), "factor": k, "factor_over_unit_variance": k / unit_variance,
           "trial_factor": trial, "fit_wod_deg": data.fit_wod_deg, "fit_signals": list(data.fit_signals),
           "per_signal_factor": per, "stored_factor": data.seed_hover, "stopped": stops, "elapsed_s": elapsed}
    line = (f'factor = {{ value = {k:.4g}, unit = "1", source = "calibration: ..." }}  '
            f"# {k / unit_variance:.3f} x unit_variance\n")
    with atomic_output_dir(out) as tmp:
        table.to_csv(tmp / "level.csv", index=False)
        write_json(tmp / "fit.json", fit)
        (tmp / "level.toml").write_text("[seed_hover]\n" + line)
    if not args.quiet:
        with pd.option_context("display.width", 160, "display.max_columns", 20):
            print(table.round(3).to_string(index=False))
        print(f"fitted level {k:.4g} x unit PSD = {k / unit_variance:.3f} x unit variance "
              f"(stored: {data.seed_hover:.4g}); {len(stops)} run(s) stopped")
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
