"""The seed's chapter 4 set: shipboard departure and approach with the OCM pilot in the airwake (a study recipe).

Run it with the installed command (from any directory)::

    heliship design shipboard_ch4                  # the full study (44 runs of 46-98 s)
    heliship design shipboard_ch4 --smoke          # a few seconds of every kind of run
    heliship design shipboard_ch4 --only jship     # one group: airwake, tracking or jship

What it flies (seed ch. 4, heliship's synthetic airwake in place of the seed's CFD):

1. departure and approach at 0 and 30 deg WOD in a 30 kt wind, each with no airwake, the
   steady airwake and the time-varying airwake, the ``jship`` pilot through the baseline SAS;
   the time-varying case five times with the airwake record started at 0, 8, 16, 24, 32 s
   (seed sec. 4.4.1), the others once (they have no turbulence);
2. the approach at 30 deg WOD in the time-varying airwake with the ``relaxed``, ``normal`` and
   ``tight`` pilots (seed Table 4.3, sec. 4.3), one run each (airwake start 0 s);
3. the same three pilots station-keeping over spot 8 (ADS-33E style task, 30 deg WOD,
   time-varying airwake): the relaxed preset cannot be designed over the approach's speeds;
4. the two JSHIP approaches (Table 4.4) in the time-varying airwake, five starts each, and
   their pilot-input autospectra over the deck (windows 3, 5, 10, 15 s, sec. 4.4.1).

It writes (into ``-o DIR``, default ``out/shipboard_ch4``):

``netcdf/CASE.nc``
    every run of a case: dims ``(run, t)``, velocities, attitudes, rates, pilot stick, ship-axes
    CG, position errors, inside-the-domain flag; ``airwake_start_s``, ``seed`` and
    ``diverged`` per run; ``units`` on every variable.
``runs.csv``
    one row per run: completion, largest position error (per phase too), minimum control
    margin per axis (pilot stick and total), 0.2-2 Hz activity over the deck, crossings.
``airwake_cases.csv``, ``hover.csv``, ``wod.csv``, ``tracking.csv``, ``jship_spectra.csv``, ``spectra_db.csv``
    the measured findings (README of the recipe); ``summary.json`` all of them with the run
    sizes and the wall time; ``findings.md`` the same as sentences.
``figures/*.png``
    seed-style figures: trajectories (Figs. 4.3, 4.10), velocities / attitudes / pilot inputs
    with the three airwake cases overlaid (Figs. 4.4-4.16), tracking errors and controls of
    relaxed / normal / tight (Figs. 4.17-4.20) and their trade-off, JSHIP airspeed / altitude /
    rates / sticks (Figs. 4.21-4.28), pilot-input autospectra (Figs. 4.29-4.30).

This file is a study, not part of the library: heliship never imports it.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .analysis import NOT_FLOWN   # case name -> why it could not be flown (filled by fly_case)

DESCRIPTION = ("The seed's chapter 4: departure and approach at 0/30 deg WOD in no / steady / time-varying airwake "
               "with the OCM pilot, relaxed/normal/tight tracking, JSHIP approaches and their pilot-input spectra")

WODS = (0.0, 30.0)
AIRWAKES = ("none", "steady", "time-varying")
STARTS_S = (0.0, 8.0, 16.0, 24.0, 32.0)          # seed sec. 4.4.1
PRESETS = ("relaxed", "normal", "tight")          # seed Table 4.3
TRACKING_CASE = ("approach", 30.0)                # the one case flown with the three presets
# The relaxed preset's lateral crossover (1 rad/s) cannot be met at 50 kt (CrossoverError: the loop has
# no crossover at the target for any weight); the three presets share a schedule without 50 kt
# (linear interpolation between 40 and 60 kt), so they are compared on the same grid.
TRACKING_SPEEDS_KT = (30.0, 40.0, 60.0, 70.0, 80.0, 90.0)
JSHIP = ("jship_0", "jship_30")                   # seed Table 4.4
SMOKE_PILOT_SPEEDS_KT = (20.0, 60.0, 100.0)
SMOKE_T_FINAL_S = 4.0
SMOKE_AIRWAKE_S = 12.0     # record of the smoke airwake [s] (the shortest the fly API takes is 10 s)
LABELS = {"none": "no airwake", "steady": "steady airwake", "time-varying": "time-varying airwake"}




@dataclass(frozen=True)
class Case:
    """One configuration of the study, flown at ``starts`` airwake start times."""

    group: str           # "airwake", "tracking", "jship"
    task: str
    wod_deg: float
    airwake: str
    pilot: str
    starts: tuple
    pilot_speeds_kt: tuple | None = None   # None: every 10 kt over the task's airspeeds
    sas: str = "baseline"                  # the stabilisation flown (heliship.simulation.AFCS_NAMES)

    @property
    def name(self) -> str:
        tail = "" if self.sas == "baseline" else "_" + self.sas.replace("+", "_")
        return f"{self.task}_wod{self.wod_deg:g}_{self.airwake}_{self.pilot}{tail}".replace("-", "_")


GROUPS = ("airwake", "tracking", "tracking_hover", "jship")


def plan(smoke: bool = False, only=None, starts=None, tasks=("departure", "approach"), sas="baseline") -> list:
    """The cases of the study (smoke: one start per case); ``only``: a subset of :data:`GROUPS`;
    ``starts``: airwake start times of the time-varying cases [s] (default :data:`STARTS_S`);
    ``tasks``: the ch. 4 tasks of the airwake group; ``sas``: the stabilisation of every case."""
    starts = STARTS_S[:1] if smoke else tuple(float(s) for s in (starts or STARTS_S))
    cases = []
    for task in tasks:
        for wod in WODS:
            for aw in AIRWAKES:
                cases.append(Case("airwake", task, wod, aw, "jship", starts if aw == "time-varying" else (0.0,)))
    for p in PRESETS:   # one run each, as the seed's Figs. 4.17-4.20
        cases.append(Case("tracking", TRACKING_CASE[0], TRACKING_CASE[1], "time-varying", p, STARTS_S[:1],
                          None if smoke else TRACKING_SPEEDS_KT))
    for p in PRESETS:   # the same presets station-keeping over the spot (one design speed band, 30-40 kt)
        cases.append(Case("tracking_hover", "station_keeping", TRACKING_CASE[1], "time-varying", p, STARTS_S[:1]))
    for task in JSHIP:
        cases.append(Case("jship", task, 30.0 if task.endswith("30") else 0.0, "time-varying", "jship", starts))
    from dataclasses import replace

    return [replace(c, sas=sas) for c in cases if only is None or c.group in only]


def setup_of(case: Case, smoke: bool):
    from heliship.tasks.fly import FlightSetup

    kw = dict(task=case.task, wod_deg=case.wod_deg, airwake=case.airwake, pilot=case.pilot,
              pilot_speeds_kt=case.pilot_speeds_kt, sas=case.sas)
    if smoke:   # a coarse pilot schedule covering every task, a few seconds, the VM (no C compile)
        kw.update(pilot_speeds_kt=SMOKE_PILOT_SPEEDS_KT, t_final_s=SMOKE_T_FINAL_S, airwake_grid="smoke",
                  airwake_duration_s=SMOKE_AIRWAKE_S, compile=False)
    return FlightSetup(**kw)


def fly_case(case: Case, smoke: bool, progress) -> list:
    """Every run of ``case`` (list of TaskRun; diverged runs flagged, not raised)."""
    from heliship.tasks.fly import fly, prepare

    from heliship.errors import ConfigurationError

    setup = setup_of(case, smoke)
    try:
        prepared = prepare(setup, progress=progress.say)
    except ConfigurationError as exc:   # e.g. a preset that cannot be designed at a speed the task needs
        progress.say(f"  {case.name} not flown: {str(exc).splitlines()[0]}")
        NOT_FLOWN[case.name] = str(exc).splitlines()[0]
        return []
    runs = []
    for k, s in enumerate(case.starts):
        progress.phase(f"{case.name}: run {k + 1}/{len(case.starts)} (airwake start {s:g} s)")
        r = fly(setup, seed=0, airwake_start_s=float(s), prepared=prepared)
        r.domain = prepared.domain          # the airwake domain of the set-up, for the analysis
        progress.say(f"  {r!r}")
        runs.append(r)
    return runs


# --------------------------------------------------------------------------- outputs
def _dataset(case: Case, runs):
    """All runs of a case as one Dataset over (run, t), NaN past a diverged run's end."""
    import xarray as xr

    from heliship.plotting.flights import flight_signals

    units = {"v_north": "ft/s", "v_east": "ft/s", "v_down": "ft/s", "airspeed_kt": "kt", "height_ft": "ft",
             "x_ship": "ft", "y_ship": "ft", "z_ship": "ft", "phi_deg": "deg", "theta_deg": "deg", "psi_deg": "deg",
             "p_dps": "deg/s", "q_dps": "deg/s", "r_dps": "deg/s", "delta_lat": "%", "delta_lon": "%",
             "delta_col": "%", "delta_ped": "%"}
    sig = [flight_signals(r) for r in runs]
    n = max(s["t"].size for s in sig)
    longest = max(sig, key=lambda s: s["t"].size)["t"]
    data = {}
    for k, u in units.items():
        a = np.full((len(runs), n), np.nan)
        for i, s in enumerate(sig):
            a[i, :s["t"].size] = s[k]
        name = k if not k.startswith("delta") else f"pilot_{k}"
        data[name] = (("run", "t"), a, {"units": u, "long_name": f"{k} (pilot stick)" if k.startswith("delta") else k})
    for j, c in enumerate("xyz"):
        a = np.full((len(runs), n), np.nan)
        for i, r in enumerate(runs):
            e = r.tracking.position_error[:, j]
            a[i, :e.size] = e
        data[f"error_{c}_ship"] = (("run", "t"), a, {"units": "ft", "long_name": f"position error, ship {c}"})
    a = np.zeros((len(runs), n), np.int8)
    for i, r in enumerate(runs):
        t = r.simulation.t
        for lo, hi in r.crossings.intervals:
            a[i, :t.size][(t >= lo) & (t <= hi)] = 1
    data["in_airwake_domain"] = (("run", "t"), a, {"units": "1", "long_name": "1 while inside the airwake domain"})
    ds = xr.Dataset(data, coords={
        "t": ("t", longest, {"units": "s", "long_name": "time"}),
        "run": ("run", np.arange(len(runs)), {"units": "1"}),
        "airwake_start_s": ("run", np.array([r.airwake_start_s for r in runs]), {"units": "s"}),
        "seed": ("run", np.array([r.seed for r in runs]), {"units": "1"}),
        "diverged": ("run", np.array([int(r.diverged) for r in runs], np.int8), {"units": "1"})},
        attrs={"task": case.task, "wod_deg": case.wod_deg, "airwake_case": case.airwake, "pilot_preset": case.pilot,
               "wind_kt": 30.0, "ship": "lha", "spot": "spot_8", "conventions": "heliship-shipboard-ch4/1",
               "airwake_source": f"heliship synthetic airwake (level {runs[0].setup.airwake_level})"})
    return ds


def _write_netcdf(ds, path):
    enc = {v: {"zlib": True, "complevel": 4} for v in ds.data_vars}
    ds.to_netcdf(path, format="NETCDF4", encoding=enc)


def fly_all(cases, smoke, progress) -> dict:
    """Case -> its runs."""
    flown = {}
    for i, c in enumerate(cases):
        progress.phase(f"case {i + 1}/{len(cases)}: {c.name}")
        runs = fly_case(c, smoke, progress)
        if runs:
            flown[c] = runs
    return flown


def write_results(flown, output, *, smoke, progress, figures=True) -> dict:
    """NetCDF, tables, summary, findings and figures of the flown cases into ``output``."""
    from . import findings as fnd

    out = Path(output)
    t0 = time.perf_counter()
    progress.phase("analysing and writing")
    (out / "netcdf").mkdir(parents=True, exist_ok=True)
    for c, runs in flown.items():
        _write_netcdf(_dataset(c, runs), out / "netcdf" / f"{c.name}.nc")
    tables = fnd.tables(flown, smoke)
    for name, df in tables.items():
        if not name.startswith("_"):
            df.to_csv(out / f"{name}.csv", index=df.index.name is not None)
    summary = fnd.summary(flown, tables, smoke)
    if figures:
        progress.phase("figures")
        from . import figures as figs

        (out / "figures").mkdir(exist_ok=True)
        summary["figures"] = figs.write_all(flown, out / "figures", smoke=smoke)
    summary["wall_time_s"] = {"writing": time.perf_counter() - t0}
    return summary


def run(output, *, smoke=False, only=None, starts=None, progress=None, figures=True, sas="baseline"):
    """Fly the study into ``output``; returns the summary dict."""
    from heliship.synthesis import Progress, write_json

    from . import findings as fnd

    progress = progress or Progress("shipboard_ch4", quiet=True)
    t0 = time.perf_counter()
    flown = fly_all(plan(smoke, only, starts, sas=sas), smoke, progress)
    fly_wall = time.perf_counter() - t0
    summary = write_results(flown, output, smoke=smoke, progress=progress, figures=figures)
    summary["wall_time_s"].update(flying=fly_wall, total=time.perf_counter() - t0)
    write_json(Path(output) / "summary.json", summary)
    (Path(output) / "findings.md").write_text(fnd.sentences(summary))
    return summary


def main(argv: list[str] | None = None) -> int:
    """``heliship design shipboard_ch4 [--smoke] [-o DIR] [-q]``: 0 on success, 1 on failure."""
    from heliship.errors import HelishipError
    from heliship.synthesis import Progress

    ap = argparse.ArgumentParser(prog="heliship design shipboard_ch4", description=DESCRIPTION)
    ap.add_argument("--smoke", action="store_true",
                    help=f"every kind of run for {SMOKE_T_FINAL_S:g} s on the smoke airwake grid, one airwake start")
    ap.add_argument("-o", "--output", default="out/shipboard_ch4", help="output folder (default out/shipboard_ch4)")
    ap.add_argument("--only", choices=GROUPS, action="append",
                    help="fly only this group of runs (repeatable): airwake cases, tracking presets, JSHIP approaches")
    ap.add_argument("--starts", type=float, nargs="+", default=None, metavar="S",
                    help="airwake start times of the time-varying runs [s] (default 0 8 16 24 32, seed sec. 4.4.1)")
    ap.add_argument("--no-figures", action="store_true", help="tables, NetCDF and summary only")
    ap.add_argument("--sas", default="baseline", choices=("baseline", "baseline+fps", "genhel", "genhel+fps", "none"),
                    help="stabilisation flown (default baseline: the seed's SAS as heliship reads it; genhel: GENHEL's)")
    ap.add_argument("-q", "--quiet", action="store_true", help="no progress lines")
    a = ap.parse_args(argv)
    if a.starts is not None and (not a.starts or any(not (math.isfinite(v) and 0.0 <= v <= 1.0e4) for v in a.starts)):
        ap.error(f"--starts: start times must be in [0, 10000] s, got {a.starts}")
    out = Path(a.output)
    if out.exists() and not out.is_dir():
        ap.error(f"--output {out}: exists and is not a directory")
    if not out.parent.exists():
        ap.error(f"--output {out}: the parent directory {out.parent} does not exist")
    from heliship.commands.common import atomic_output_dir

    try:
        with Progress("shipboard_ch4", quiet=a.quiet) as pr:
            with atomic_output_dir(out) as tmp:
                s = run(tmp, smoke=a.smoke, only=a.only, starts=a.starts, progress=pr, figures=not a.no_figures,
                        sas=a.sas)
    except HelishipError as exc:
        print(f"shipboard_ch4: error: {str(exc).splitlines()[0]}", file=sys.stderr)
        return 1
    print(f"shipboard_ch4: {s['runs']['total']} runs ({s['runs']['diverged']} diverged) in "
          f"{s['wall_time_s']['total']:.0f} s; results in {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
