"""The SAS designs flown by the OCM pilot in the airwake: the seed's sec. 5.3-5.4 closed in the
nonlinear loop (a synthesis recipe).

The seed designs a SAS by optimisation and one by H-infinity on linear models, then flies them:
the pilot station-keeping over LHA spot 8 at 30 kt in the 0 and 30 deg WOD airwake, the rates,
stick inputs and SAS outputs against the baseline's, and the pilot-input autospectra (Figs.
5.23-5.30). This recipe flies the same hover (``station_keeping`` with no lead-in and a 40 s
hold, as ``airwake_level``) through each law of :mod:`.laws`:

``baseline``   the UH-60A SAS of ``models/uh60a/baseline_sas.toml``;
``optimized``  the ``sas_30kt`` design (parameters in ``optimized_sas.toml`` or ``--optimized DIR``);
``hinf``       the ``hinf_sas`` ``rotor23`` design (rotor modes kept), synthesised at the
               start of the run (the recipe's Riccati route) or read from ``--hinf DIR``;
``hinf_seed8`` the same problem on the seed's 8-state design model.

Each law flies with the pilots of ``--pilots`` (default ``jship,normal,jship@rotor,jship@baseline``):

``jship``, ``normal``  the preset designed on the law (same crossovers: pilot tracking held fixed),
                       on the seed's residualised rigid-body model;
``jship@rotor``        the preset designed on the law on the model with the rotor and inflow
                       states (for laws whose gains reach the rotor modes);
``jship@baseline``     the preset designed on the baseline SAS, flown unchanged with every law
                       (the pilot's gains held fixed instead of its crossovers).

A pilot is flown when every crossover is within 5 % of its target. The laws' commands are
limited to the 10 % SAS authority, their measurements taken from the nonlinear model's outputs,
and discretised at the 0.01 s step. Before flying, the loop of each law and pilot is linearised
at the start (:meth:`PreparedFlight.loop_modes`): an unstable mode there names the frequency and
the states of a divergence before it is flown. Two kinds of turbulence: the
Table 5.1 gust filters at the CG driven by seeded white noise (``table51``, seeds 0-4) and the
time-varying synthetic airwake field with gust penetration (``airwake``, record starts 0, 8, 16,
24, 32 s). Both at the documented default level (``seed_hover``) and, at 30 deg WOD, at the
level where the ``sas_30kt`` limits certificate says every DisRnL1 and RmsAcG1 can be Level 1
(``certificate``: the unit-variance level divided by the certificate's boundary factor).

Written to ``-o DIR`` (replaced as a whole once everything is written):

``pilots.csv``     the pilot flown with each law (the law or the baseline it was designed on, its
                   vehicle model): crossovers, margins, bandwidth per channel of its design.
``loops.csv``      per law, pilot and WOD: the loop's modes at the start (largest real part, the
                   most unstable mode's frequency and states) against how its runs ended.
``runs.csv``       one row per run: how it ended (stop time, signal), SAS saturation fraction,
                   command RMS and peak, the pilot's 0.2-2 Hz activity, rate RMS, hover score.
``cases.csv``      the runs of a case averaged (law, WOD, gusts, level).
``db_change.csv``  per case and signal: the 1-10 rad/s variance of the composite autospectrum
                   against the baseline's, in dB (negative: the law lowers it).
``prediction.csv`` two linear predictions against the Table 5.1 runs' spectra over 0.5-10 rad/s
                   (mean and largest difference, dB; fraction of frequencies within 3 dB):
                   ``sas_only``, the linear design's rate PSD (SAS closed, no pilot), and
                   ``flown_loop``, the loop flown (aircraft, SAS, pilot) linearised at the start
                   (:meth:`~heliship.simulation.LoopModes.psd`), rates and sticks.
``spectra.nc``     every composite autospectrum and both predictions (NetCDF, units attributes).
``histories.nc``   the hold of every run: rates, sticks, SAS outputs.
``figures/``       time histories (seed Figs. 5.23-5.28), spectra (Figs. 5.29-5.30), prediction.
``summary.json``   laws (order, source), levels, counts, wall times.

This file is a study, not part of the library: heliship never imports it.
"""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np

DESCRIPTION = ("the baseline, optimised and H-infinity SAS flown by the OCM pilot over LHA spot 8 at 30 kt "
               "in the Table 5.1 gusts and the airwake (seed secs. 5.3-5.4, Figs. 5.23-5.30)")
HOVER = {"lead_in_speed": 0.0, "hold_time": 40.0}
SMOKE = {"lead_in_speed": 0.0, "lead_in_time": 0.5, "deceleration_time": 1.0, "stabilise_time": 1.0, "hold_time": 3.0}
STARTS = (0.0, 8.0, 16.0, 24.0, 32.0)     # airwake record starts [s] (the seed's five runs)
SEEDS = (0, 1, 2, 3, 4)                   # white-noise seeds of the Table 5.1 runs
GUSTS = ("table51", "airwake")
WODS = (0.0, 30.0)
LAWS = ("baseline", "optimized", "hinf", "hinf_seed8")
DEFAULT_PILOTS = ("jship", "normal", "jship@rotor", "jship@baseline")


def certificate_level(optimized=None):
    """``(factor, boundary_factor)``: the factor on the unit-PSD sigmas at which the ``sas_30kt``
    limits certificate makes every DisRnL1 and RmsAcG1 reachable in Level 1. The recipe's RmsAcG1
    assumes the unit-variance level at 0.01 s and the RMS scales with the gust amplitude, so it is
    that level divided by the certificate's boundary factor: from ``optimized_sas.toml``, or from
    the ``limits.csv`` of a ``sas_30kt`` output folder given as ``optimized``."""
    import csv
    import tomllib
    from pathlib import Path

    from heliship.airwake.level import level_factor
    from heliship.errors import ModelDataError

    from . import laws

    limits = Path(optimized) / "limits.csv" if optimized is not None and Path(optimized).is_dir() else None
    if limits is not None and limits.is_file():
        with open(limits, newline="") as fh:
            rows = [r for r in csv.DictReader(fh) if r.get("question", "").startswith("least common RmsAcG1")]
        if not rows:
            raise ModelDataError("no 'least common RmsAcG1 ...' row", path=str(limits))
        factor = float(rows[0]["value"])
    else:
        factor = float(tomllib.loads(laws.OPTIMIZED_FILE.read_text())["source"]["rmsacg1_boundary_factor"]["value"])
    return level_factor("unit_variance", 0.01) / factor, factor


def _laws(args, pr):
    """name -> (FlightSetup.sas, continuous law, info)."""
    import numpy as np

    from heliship.design import plants as U
    from heliship.synthesis.hinf_sas import recipe as hinf
    from heliship.synthesis.sas_30kt import recipe as sas30

    from . import laws

    out = {}
    for name in args.laws:
        if name == "baseline":
            K = U.baseline_sas()
            out[name] = ("baseline", K, {"states": K.nstates, "source": "models/uh60a/baseline_sas.toml"})
        elif name == "optimized":
            c = laws.controller("optimized", optimized=args.optimized)
            out[name] = (c, c.sys, {"states": c.sys.nstates,
                                    "source": str(args.optimized or laws.OPTIMIZED_FILE.name)})
        else:
            which = "rotor23" if name == "hinf" else "seed8"
            if args.hinf:
                K = laws.read_hinf(args.hinf, which)
                src = f"{args.hinf} ({which})"
            else:
                pr.phase(f"{name}: H-infinity synthesis ({which} design model, Riccati)")
                P, _ = U.plant(30.0, "24" if which == "rotor23" else "8", outputs=("p", "q", "r"))
                if which == "rotor23":   # the heading removed, as hinf_sas does (exact: it feeds nothing back)
                    P, _ = sas30.drop_heading(P)
                _, gopt, res = hinf.design(P, "riccati", wod=30)
                K = res.K
                src = f"hinf_sas design() on the {P.nstates}-state model, gamma {res.gamma_achieved:.4g} (optimal {gopt:.4g})"
            c = laws.hinf_controller(K)
            out[name] = (c, c.sys, {"states": c.sys.nstates, "source": src,
                                    "max_real_pole": float(np.linalg.eigvals(c.sys.A).real.max()),
                                    "unstable_poles": c.unstable_poles,
                                    "pilot_model_states": c.pilot_design_law.nstates,
                                    "pilot_model_relative_error": c.pilot_law_error})
    return out


def _predictions(laws, levels):
    """(law, WOD, level) -> predicted rate PSDs (:func:`.analysis.predicted_rate_psd`)."""
    from heliship.design import plants as U

    from .analysis import predicted_rate_psd
    from .laws import OPT_MEASUREMENTS

    P, _ = U.plant(30.0, "24", outputs=OPT_MEASUREMENTS)
    out = {}
    for name, (_, law, _) in laws.items():
        for lev, factor in levels:
            for wod in WODS:
                out[(name, wod, lev)] = predicted_rate_psd(law, P, wod, factor)
    return out


PILOT_VARIANTS = ("rigid", "rotor", "baseline")


def pilot_spec(label):
    """``(preset, variant)`` of a ``--pilots`` entry. ``jship``: designed on each law on the seed's
    residualised rigid body (variant ``rigid``); ``jship@rotor``: designed on each law on the model
    with the rotor and inflow states; ``jship@baseline``: designed once on the baseline SAS and
    flown unchanged with every law (its gains held fixed instead of its crossovers: a pilot who
    does not adapt to the new SAS)."""
    preset, _, variant = label.partition("@")
    return preset, variant or "rigid"


PILOT_TOLERANCE = 0.05
"""A pilot is flown when every crossover is within 5 % of its target (the study's choice: a near miss
is flown and flagged, ``met`` False in ``pilots.csv``, rather than dropped)."""


_TABLES = {}


def design_pilot_on(sas, label, setup):
    """The pilot ``label`` (a preset, optionally ``@rotor`` or ``@baseline``) designed on ``sas`` at
    the set-up's design speeds: ``(ScheduledPilot, None)``, or ``(None, reason)`` when no design has
    every crossover within :data:`PILOT_TOLERANCE` of its target. Where the exact target is out of
    reach the nearest design is kept (``met`` False in its table): with the optimised SAS the roll
    loop of the rotor-model pilot stays within 0.3 dB of 0 dB from 2.7 to 23 rad/s, so no weight
    puts the crossover exactly at 2.75 rad/s."""
    import heliship
    from heliship.design.plants import default_model
    from heliship.errors import HelishipError
    from heliship.pilot import design_pilot
    from heliship.tasks.afcs import design_law

    preset, variant = pilot_spec(label)
    vehicle = "rotor" if variant == "rotor" else "rigid"
    if variant == "baseline":
        sas = "baseline"
    speeds = setup.design_speeds()
    red = "9" if vehicle == "rigid" else "full"
    key = (tuple(speeds), red)
    if key not in _TABLES:
        model = default_model()
        _TABLES[key] = heliship.linear_table(model, reduction=red, gusts=True, sweep=heliship.trim_sweep(model, speeds))
    law = "baseline" if isinstance(sas, str) and sas == "baseline" else design_law(sas)
    try:
        sp = design_pilot(_TABLES[key], preset, speeds_kt=speeds, sas=law, vehicle=vehicle, strict=False)
    except HelishipError as exc:   # a failed design is a finding of the study, kept with its reason
        return None, f"{type(exc).__name__}: {exc}"
    t = sp.table
    rel = (t.crossover_rad_s - t.target_rad_s).abs() / t.target_rad_s
    if not np.all(np.isfinite(rel)) or float(rel.max()) > PILOT_TOLERANCE:
        worst = t.loc[rel.idxmax()] if np.any(np.isfinite(rel)) else t.iloc[0]
        return None, (f"no {label} pilot within {PILOT_TOLERANCE:.0%} of its crossovers: {worst.channel} "
                      f"{worst.crossover_rad_s:.3g} rad/s against {worst.target_rad_s:g} ({'; '.join(sp.unmet)})")
    return sp, None


def fly_case(law_name, sas, wod, gusts, level, pilot, args, pr, failed, loops=None, designed=None):
    """Every run of one case: ``(records, rows, pilot table)``; ``([], [row], None)`` when the pilot
    cannot be designed (the reason kept in ``failed[(law, pilot)]``, so the design is tried once per
    law and pilot: the task, its speeds and so the pilot are the same in every case). ``loops``:
    a dict that gets the modes of the loop flown (:meth:`PreparedFlight.loop_modes`) per law,
    pilot and WOD, once; ``designed``: a dict of the pilots designed (:func:`design_pilot_on`) per
    law and pilot."""
    from dataclasses import replace

    from heliship.errors import ConfigurationError
    from heliship.tasks import FlightSetup, fly, prepare

    from .analysis import hold_record, run_row

    designed = {} if designed is None else designed
    params = dict(SMOKE if args.smoke else HOVER)
    extra = {"airwake_grid": "smoke", "airwake_duration_s": 20.0, "compile": False} if args.smoke else {}
    setup = FlightSetup(task="station_keeping", wod_deg=wod, airwake="time-varying" if gusts == "airwake" else "none",
                        gusts="table51" if gusts == "table51" else None, airwake_level=level[1], sas=sas,
                        pilot=pilot_spec(pilot)[0], task_parameters=params, **extra).validate()
    base = {"law": law_name, "pilot": pilot, "wod_deg": wod, "gusts": gusts, "level": level[0], "level_factor": level[1]}
    why = failed.get((law_name, pilot))
    if why is None:
        preset, variant = pilot_spec(pilot)
        dkey = ("baseline", preset) if variant == "baseline" else (law_name, pilot)   # one design for every law
        if dkey not in designed:
            pr.say(f"{law_name}: designing the {pilot} pilot")
            designed[dkey] = design_pilot_on(sas, pilot, setup)
        sp, why = designed[dkey]
        if why is None:
            try:
                setup = replace(setup, pilot=sp)
                prepared = prepare(setup)
            except ConfigurationError as exc:
                why = str(exc)
        if why is not None:
            failed[(law_name, pilot)] = why
    if why is not None:
        pr.say(f"{law_name}, {pilot} pilot: not flown ({why})")
        return [], [{**base, "run": -1, "diverged": True, "stop_time_s": 0.0, "stop_signal": "pilot design",
                     "stop_message": why}], None
    if loops is not None and (law_name, pilot, wod) not in loops:
        pr.say(f"{law_name}, {pilot} pilot, {wod:g} deg WOD: the loop's modes at the start")
        loops[(law_name, pilot, wod)] = (prepared.loop_modes(), level[1])
    t0 = sum(ph.duration_s for ph in prepared.trajectory.phases if ph.name != "hold")
    n = args.runs
    records, rows = [], []
    for k in range(n):
        seed, start = (SEEDS[k], 0.0) if gusts == "table51" else (0, STARTS[k])
        pr.say(f"{law_name}, {pilot} pilot, {wod:g} deg WOD, {gusts}, level {level[0]}: run {k + 1} of {n}")
        r = fly(setup, seed=seed, airwake_start_s=start, prepared=prepared)
        rec = hold_record(r, t0)
        row = {**base, "run": k, "seed": seed, "airwake_start_s": start}
        row.update(run_row(r, rec))
        rows.append(row)
        if not r.diverged:
            records.append(rec)
    table = prepared.pilot.table.assign(law=law_name, pilot=pilot, designed_on=dkey[0], vehicle=prepared.pilot.vehicle) \
        if hasattr(prepared.pilot, "table") else None
    return records, rows, table


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="heliship design sas_in_the_loop", description=DESCRIPTION)
    ap.add_argument("-o", "--output", default="out/sas_in_the_loop", help="output folder (default out/sas_in_the_loop)")
    ap.add_argument("--laws", default=",".join(LAWS), help=f"comma list of {', '.join(LAWS)} (default all)")
    ap.add_argument("--optimized", default=None,
                    help="a sas_30kt output folder (or its parameters.json) to fly instead of optimized_sas.toml")
    ap.add_argument("--hinf", default=None,
                    help="a hinf_sas output folder (controller_rotor23.npz, controller_seed8.npz) instead of "
                         "synthesising at the start")
    ap.add_argument("--pilots", default=None,
                    help="comma list of pilot presets, each designed on every law; preset@rotor designed on the "
                         "model with the rotor states, preset@baseline the baseline's pilot flown unchanged "
                         f"(default {','.join(DEFAULT_PILOTS)}; --smoke jship)")
    ap.add_argument("--runs", type=int, default=None, help="runs per case, 1-5 (default 5; --smoke 1)")
    ap.add_argument("--no-certificate", action="store_true", help="do not fly the certificate level")
    ap.add_argument("--smoke", action="store_true",
                    help="30 deg WOD only, one run per case, 5.5 s hover, smoke airwake grid, not compiled")
    ap.add_argument("-q", "--quiet", action="store_true", help="no progress lines")
    args = ap.parse_args(argv)
    from heliship.synthesis import output_folder

    out = output_folder(ap, args.output)
    names = [s.strip() for s in args.laws.split(",") if s.strip()]
    bad = [s for s in names if s not in LAWS]
    if bad or not names:
        ap.error(f"--laws {args.laws!r}: allowed {', '.join(LAWS)}")
    if "baseline" not in names:
        names = ["baseline"] + names   # every comparison is against the baseline
    args.laws = names
    from heliship.pilot import preset_names

    pil = (args.pilots or ("jship" if args.smoke else ",".join(DEFAULT_PILOTS))).split(",")
    args.pilots = [p.strip() for p in pil if p.strip()]
    if not args.pilots or any(pilot_spec(p)[0] not in preset_names() or pilot_spec(p)[1] not in PILOT_VARIANTS
                              for p in args.pilots):
        ap.error(f"--pilots {args.pilots}: each a preset of {', '.join(preset_names())}, optionally with "
                 f"@rotor or @baseline (the pilot's variant)")
    if args.runs is None:
        args.runs = 1 if args.smoke else 5
    if not 1 <= args.runs <= 5:
        ap.error(f"--runs {args.runs}: must be 1-5")
    from pathlib import Path

    for opt, what in ((args.optimized, "--optimized"), (args.hinf, "--hinf")):
        if opt is not None and not Path(opt).exists():
            ap.error(f"{what} {opt}: no such file or folder")

    from heliship.commands.common import atomic_output_dir
    from heliship.errors import HelishipError
    from heliship.synthesis import Progress, write_json

    from . import report

    t_start = time.perf_counter()
    with Progress("sas_in_the_loop", quiet=args.quiet) as pr:
        try:
            cert, cert_factor = certificate_level(args.optimized)
            from heliship.airwake.level import level_factor

            levels = [("seed_hover", level_factor("seed_hover"))]
            if not args.no_certificate:
                levels.append(("certificate", cert))
            pr.phase("control laws")
            laws = _laws(args, pr)
            cases, rows, pilot_tables, failed, loops, designed = {}, [], {}, {}, {}, {}
            timings = {}
            for name, (sas, _, _) in laws.items():
                t_law = time.perf_counter()
                for pil in args.pilots:
                    for lev in levels:
                        for wod in (WODS[-1:] if args.smoke else WODS):
                            if lev[0] == "certificate" and wod != 30.0:
                                continue   # the certificate is of the 30 deg WOD design
                            for gusts in GUSTS:
                                preset, variant = pilot_spec(pil)
                                same = (name, wod, gusts, lev[0], preset)
                                if name == "baseline" and variant == "baseline" and same in cases:
                                    # the baseline's own pilot: the runs of the plain preset, not flown twice
                                    cases[(name, wod, gusts, lev[0], pil)] = cases[same]
                                    rows += [{**r, "pilot": pil} for r in rows if (r["law"], r["wod_deg"], r["gusts"],
                                             r["level"], r["pilot"]) == same]
                                    if (name, preset, wod) in loops:
                                        loops[(name, pil, wod)] = loops[(name, preset, wod)]
                                    if (name, preset) in pilot_tables:
                                        pilot_tables[(name, pil)] = pilot_tables[(name, preset)].assign(pilot=pil)
                                    continue
                                pr.phase(f"{name}, {pil} pilot: {wod:g} deg WOD, {gusts}, level {lev[0]}")
                                rec, rw, ptab = fly_case(name, sas, wod, gusts, lev, pil, args, pr, failed, loops,
                                                         designed)
                                cases[(name, wod, gusts, lev[0], pil)] = rec
                                rows += rw
                                if ptab is not None:
                                    pilot_tables[(name, pil)] = ptab
                timings[name] = time.perf_counter() - t_law
            pr.phase("linear predictions (24-state model at 30 kt, SAS closed, no pilot)")
            predictions = _predictions(laws, levels)
            pr.phase("spectra, dB changes, linear prediction, figures")
            with atomic_output_dir(out) as tmp:
                summary = report.write(tmp, cases, rows, laws, levels, predictions, pilot_tables, loops,
                                       smoke=bool(args.smoke))
                summary.update({"certificate_boundary_factor": cert_factor, "runs_per_case": args.runs,
                                "pilots": list(args.pilots),
                                "smoke": bool(args.smoke), "task_parameters": SMOKE if args.smoke else HOVER,
                                "wall_time_s": {"laws": timings, "total": time.perf_counter() - t_start}})
                write_json(tmp / "summary.json", summary)
        except HelishipError as exc:
            print(f"sas_in_the_loop: {exc}", file=sys.stderr)
            return 1
    if not args.quiet:
        import pandas as pd

        with pd.option_context("display.width", 200, "display.max_columns", 30):
            print(pd.read_csv(out / "cases.csv").round(3).to_string(index=False))
            print(pd.read_csv(out / "db_change.csv").round(2).to_string(index=False))
        print(f"results in {out} ({time.perf_counter() - t_start:.0f} s)")
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
