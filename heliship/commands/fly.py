"""``heliship fly``: fly a shipboard task with the OCM pilot, write the runs, a summary and figures."""

from __future__ import annotations

import json
import math
import time
from pathlib import Path

import click

from .common import atomic_output_dir, check_output, fail, run

EXAMPLES = """
\b
Examples:
  heliship fly approach --wod 30 --airwake time-varying -o out/approach_30
  heliship fly departure --wod 0 --airwake steady --runs 2 -o out/departure_0
  heliship fly station_keeping --wod 0 --airwake none --t-final 20 --no-compile -o out/sk
  heliship fly approach --wod 30 --airwake time-varying --airwake-file cfd_lha_30.nc -o out/cfd

\b
Writes DIR/runs.nc (every run: time histories, reference, errors, pilot stick; dims run x t,
seeds and airwake start times as coordinates), DIR/summary.csv and DIR/summary.json (metrics per
run and their mean over the runs that completed) and DIR/figures/*.png. The airwake is the
calibrated synthetic LHA airwake at the default turbulence level (seed_hover: the seed's hover response),
or --airwake-file. Runs start at the airwake record times 0, 8, 16, 24, 32 s (the seed's);
with --airwake none or steady every run is the same, so the default there is one run. A run that diverges is
recorded (time, signal, value) and the command exits 1 after writing everything.
"""


def _stderr(msg):
    click.echo(f"heliship fly: {msg}", err=True)


@click.command(epilog=EXAMPLES)
@click.argument("task")
@click.option("--wod", type=float, default=None, help="Wind over deck [deg]: 0 or 30 (default: the task's own).")
@click.option("--airwake", type=click.Choice(["none", "steady", "time-varying"]), default="none", show_default=True,
              help="Airwake case (seed sec. 4.4).")
@click.option("--pilot", default="jship", show_default=True,
              help="OCM pilot: preset jship, relaxed, normal or tight (designed over the task's airspeeds), "
                   "or a pilot file of 'heliship pilot design' (.nc).")
@click.option("--pilot-vehicle", type=click.Choice(["rigid", "rotor"]), default="rigid", show_default=True,
              help="The aircraft model a preset pilot is designed on: the seed's residualised 9-state rigid body, "
                   "or with the rotor and inflow states.")
@click.option("--sas", default="baseline", show_default=True,
              help="baseline (the seed's SAS as heliship reads it), genhel (GENHEL's SAS), baseline+fps, "
                   "genhel+fps (with the FPS), none, or a SAS TOML file (format of "
                   "models/uh60a/baseline_sas.toml).")
@click.option("--runs", type=int, default=None,
              help="Number of runs (default 5 with the time-varying airwake, else 1: those runs are all the same).")
@click.option("--airwake-file", type=click.Path(dir_okay=False), default=None,
              help="Airwake NetCDF (heliship-airwake/1 format, e.g. CFD) instead of the synthetic one.")
@click.option("--seed", type=int, default=0, show_default=True, help="Seed of the synthetic airwake record.")
@click.option("--airwake-level", default="seed_hover", show_default=True,
              help="Turbulence level of the synthetic airwake: seed_hover (the seed's hover response), "
                   "unit_variance, unit_psd or a factor in [0, 10] on the unit-PSD sigmas.")
@click.option("--t-final", type=float, default=None, help="Duration [s] (default the whole task).")
@click.option("--dt", type=float, default=0.01, show_default=True, help="Simulation step [s].")
@click.option("--wind", type=float, default=30.0, show_default=True, help="Relative wind [kt].")
@click.option("--workers", type=int, default=None, help="Parallel processes (default: cores, at most --runs).")
@click.option("--compile/--no-compile", "compile_", default=True, show_default=True,
              help="Compile the simulation step to C (cached on disk; the first build takes about a minute).")
@click.option("--figures/--no-figures", default=True, show_default=True, help="Write DIR/figures/*.png.")
@click.option("-o", "--output", required=True, help="Output folder (created; replaced atomically if it exists).")
def fly(task, wod, airwake, pilot, pilot_vehicle, sas, runs, airwake_file, seed, airwake_level, t_final, dt, wind,
        workers, compile_, figures, output):
    """Fly TASK (departure, approach, jship_0, jship_30, station_keeping, lateral_traverse, landing)
    with the scheduled OCM pilot through the SAS on the nonlinear UH-60A."""
    from ..errors import ConfigurationError, HelishipError
    from ..tasks.fly import FlightSetup

    out = check_output(output, directory=True)
    if runs is not None and not 1 <= runs <= 100:
        raise click.BadParameter(f"{runs} is outside the allowed range [1, 100]", param_hint="--runs")
    if workers is not None and workers < 1:
        raise click.BadParameter(f"{workers} must be >= 1", param_hint="--workers")
    if seed < 0:
        raise click.BadParameter(f"{seed} must be >= 0", param_hint="--seed")
    n_runs = runs if runs is not None else (5 if airwake == "time-varying" else 1)
    if airwake_file is not None and not Path(airwake_file).is_file():
        raise click.BadParameter(f"file not found: {airwake_file}", param_hint="--airwake-file")
    from ..airwake.level import parse_level

    try:
        level = parse_level(airwake_level, what="airwake_level")
    except ConfigurationError as exc:
        raise click.BadParameter(str(exc), param_hint="--airwake-level") from None
    setup = FlightSetup(task, wod_deg=wod, airwake=airwake, pilot=pilot, pilot_vehicle=pilot_vehicle, sas=sas,
                        wind_kt=wind, airwake_file=airwake_file, airwake_level=level, dt_s=dt, t_final_s=t_final, compile=compile_)
    hints = {"task": "TASK", "wod": "--wod", "airwake_file": "--airwake-file", "airwake": "--airwake",
             "pilot_vehicle": "--pilot-vehicle", "pilot": "--pilot", "sas": "--sas", "dt_s": "--dt", "t_final_s": "--t-final", "wind_kt": "--wind"}
    try:
        setup.validate()
    except (ConfigurationError, HelishipError) as exc:
        msg = str(exc).splitlines()[0]
        hint = next((h for k, h in hints.items() if k in msg), None)
        if hint is None and "unknown task" in msg:
            hint = "TASK"
        raise click.BadParameter(msg, param_hint=hint) from None

    def body():
        from ..tasks.batch import Heartbeat, fly_batch

        t0 = time.perf_counter()
        _stderr(f"{setup!r}, {n_runs} run(s)")
        batch = fly_batch(setup, n_runs, seeds=[seed] * n_runs, n_workers=workers, progress=_stderr)
        with atomic_output_dir(out) as tmp, Heartbeat(_stderr)("writing"):
            batch.to_netcdf(tmp / "runs.nc")
            df = batch.summary(mean=True)
            df.to_csv(tmp / "summary.csv")
            (tmp / "summary.json").write_text(json.dumps(_json_summary(batch, df), indent=2, default=_jsonable) + "\n")
            if figures:
                (tmp / "figures").mkdir()
                names = write_figures(batch, tmp / "figures")
                _stderr(f"figures: {', '.join(names)}")
        _report(batch, df, out, time.perf_counter() - t0)
        if batch.diverged:
            r = batch.runs[batch.diverged[0]]
            fail(f"{len(batch.diverged)} of {len(batch)} runs diverged (written to {out}); first: "
                 f"{r.divergence['message']}")
        return 0

    return run(body)


def _jsonable(v):
    import numpy as np

    if isinstance(v, (np.integer,)):
        return int(v)
    if isinstance(v, (np.floating,)):
        return None if not math.isfinite(float(v)) else float(v)
    if isinstance(v, np.bool_):
        return bool(v)
    return str(v)


def _clean(d):
    out = {}
    for k, v in d.items():
        if isinstance(v, float) and not math.isfinite(v):
            v = None
        out[str(k)] = v
    return out


def _json_summary(batch, df):
    s = batch.setup
    task = s.build_task()
    return {
        "task": task.name, "wod_deg": task.wod_deg, "wind_kt": task.wind_kt, "airwake": s.airwake,
        "airwake_source": str(s.airwake_file) if s.airwake_file else f"synthetic LHA airwake, level {s.airwake_level}",
        "pilot": s.pilot if isinstance(s.pilot, str) else getattr(s.pilot, "preset", "custom"),
        "sas": str(s.sas), "dt_s": s.dt_s, "t_final_s": s.duration_s,
        "seeds": list(batch.seeds), "airwake_starts_s": list(batch.airwake_starts_s),
        "n_workers": batch.n_workers, "wall_time_s": batch.wall_time_s, "prepare_time_s": batch.prepare_time_s,
        "diverged_runs": batch.diverged,
        "runs": [_clean(r.summary()) for r in batch.runs],
        "per_phase_max_error_ft": [{str(k): float(v) for k, v in r.tracking.per_phase["max_error_ft"].items()}
                                   for r in batch.runs],
        "mean": _clean(df.loc["mean"].to_dict()) if "mean" in df.index else None,
        "units": "positions ft, margins and activity % of stick travel, times s; activity: rms in 0.2-2 Hz "
                 "over the segment over the deck; margins: pilot stick (min_margin_total_*: pilot + SAS)",
    }


def write_figures(batch, folder):
    """The task figures of a batch (``heliship.plotting.tasks``) as PNG files; returns their names."""
    import numpy as np

    from ..plotting import tasks as pt
    from ..tasks.metrics import pilot_input_autospectra

    folder = Path(folder)
    s = batch.setup
    task = s.build_task()
    prep_domain = None
    from ..tasks.fly import prepare

    prep = prepare(s)
    prep_domain = prep.domain
    hub = task.trajectory()
    labels = [f"seed {r.seed}, start {r.airwake_start_s:g} s" + (" (diverged)" if r.diverged else "")
              for r in batch.runs]
    names = []

    def save(fig, name):
        fig.savefig(folder / name, dpi=100, format="png")
        names.append(name)

    flown = [{"x_ship": r.position_ship[:, 0], "y_ship": r.position_ship[:, 1], "z_ship": r.position_ship[:, 2]}
             for r in batch.runs]
    save(pt.plot_trajectory([prep.trajectory] + flown, spot=task.spot, domain=prep_domain,
                            labels=["commanded (CG)"] + labels,
                            title=f"{s.label()}: CG relative to the ship"), "trajectory.png")
    deg = 180.0 / math.pi
    series = []
    for r in batch.runs:
        sim = r.simulation
        d = {"t": r.t, "v_north": sim["v_north"], "v_east": sim["v_east"], "v_down": sim["v_down"],
             "phi": sim["phi"] * deg, "theta": sim["theta"] * deg, "psi": np.unwrap(sim["psi"]) * deg}
        d.update({ax: r.pilot_stick[ax] for ax in ("delta_lat", "delta_lon", "delta_col", "delta_ped")})
        series.append(d)
    cross = batch.runs[0].commanded_crossings
    save(pt.plot_time_histories(series, ["v_north", "v_east", "v_down"], labels=labels, crossings=cross, phases=hub,
                                ylabels={"v_north": "V_N [ft/s]", "v_east": "V_E [ft/s]", "v_down": "V_D [ft/s]"},
                                title=f"{s.label()}: velocities (earth axes)"), "velocities.png")
    save(pt.plot_time_histories(series, ["phi", "theta", "psi"], labels=labels, crossings=cross, phases=hub,
                                ylabels={"phi": "phi [deg]", "theta": "theta [deg]", "psi": "psi [deg]"},
                                title=f"{s.label()}: attitudes"), "attitudes.png")
    save(pt.plot_time_histories(series, ["delta_lat", "delta_lon", "delta_col", "delta_ped"], labels=labels,
                                crossings=cross, phases=hub,
                                ylabels={a: f"{a} [%]" for a in ("delta_lat", "delta_lon", "delta_col", "delta_ped")},
                                title=f"{s.label()}: pilot stick"), "pilot_stick.png")
    save(pt.plot_tracking_errors([r.tracking for r in batch.runs], labels, crossings=cross, phases=hub,
                                 title=f"{s.label()}: position error (ship axes)"), "tracking_errors.png")
    import importlib.util

    if importlib.util.find_spec("heliship.plotting.flights") is not None:   # the seed-style figure sets
        from ..plotting import flights

        cases = dict(zip(labels, batch.runs))
        for g in ("velocities", "attitudes", "sticks"):
            save(flights.plot_flight(cases, g, domain=prep_domain, crossings=batch.runs[0].crossings, phases=hub,
                                     title=f"{s.label()}: {g}"), f"seed_{g}.png")
    seg = task.deck_interval()
    done = [r for r in batch.runs if not r.diverged]
    if seg is not None and done:
        seg = (max(seg[0], 0.0), min(seg[1], min(float(r.t[-1]) for r in done)))
        if seg[1] - seg[0] >= 3.0:
            spec = pilot_input_autospectra([r.t for r in done], [r.pilot_stick for r in done], segment=seg)
            save(pt.plot_pilot_input_spectra({f"{s.airwake} airwake ({len(done)} runs)": spec},
                                             title=f"{s.label()}: pilot-input autospectra over the deck "
                                                   f"{seg[0]:.0f}-{seg[1]:.0f} s"), "pilot_input_spectra.png")
    return names


def _report(batch, df, out, wall):
    cols = [c for c in df.columns if c.startswith(("max_error_", "min_margin_delta"))] + ["diverged"]
    import pandas as pd

    with pd.option_context("display.width", 200, "display.max_columns", 30):
        click.echo(df[cols].to_string(float_format=lambda v: f"{v:.2f}"))
    click.echo(f"{batch!r}\nwrote {out} in {wall:.0f} s")
