"""The piloted run of an envelope point, and its scalar metrics.

:class:`PilotedRun` flies the task of an :class:`EnvelopeGrid` at one relative wind with
:func:`heliship.tasks.fly` (the scheduled OCM pilot through the SAS on the nonlinear UH-60A, in
the synthetic airwake scaled to that wind, :mod:`heliship.airwake.scaling`; at a calm wind, below
0.5 kt, in still air without airwake). :meth:`PilotedRun.prepare` designs the pilot once, at
every 10 kt from hover to above the fastest wind of the grid, so every point flies the same
pilot and no worker redesigns it.

Metrics of a run (:func:`run_metrics_of`), all scalars:

* ``min_margin_<axis>_pct``: smallest distance of the pilot's stick to a stop over the run;
  ``min_margin_pct`` the smallest of the four and ``margin_limiting_axis`` its axis;
  ``min_margin_total_<axis>_pct`` the same for the control after the SAS;
* ``max_power_hp`` and ``power_margin_pct``: main- plus tail-rotor shaft power against the
  transmission limit of ``models/uh60a/drive_limits.toml`` (2828 shp);
* ``activity_<axis>_pct``: 0.2-2 Hz rms of the stick over the time over the deck;
  ``reversals_<axis>_per_min``;
* ``max_phi_excursion_deg``, ``max_theta_excursion_deg`` (from the start trim),
  ``max_heading_error_deg``, ``max_position_error_ft``, ``max_horizontal_error_ft``,
  ``max_height_error_ft`` (flown minus commanded);
* ``ads33_desired_fraction``, ``ads33_adequate_fraction``: ADS-33E-PRF precision-hover bands
  over the task's hover segment (the smallest over x, y, height, heading), ``hover_verdict``;
* ``effort_band``, ``effort_level`` (0 low .. 3 excessive, 4 diverged) and ``effort_limiting``:
  the transparent rule of ``models/tasks/effort_rule.toml`` (activity, reversals, margins, hover)
  plus the power margin graded by ``drive_limits.toml``; the worst criterion names the band. It
  is **not** a DIPES rating (a test pilot's judgement at sea); it ranks simulated conditions;
* ``diverged`` (1/0), ``diverged_time_s``, ``diverged_signal``, ``t_end_s``; a diverged run keeps
  the metrics of its partial record.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from heliship.data.paths import models_root
from heliship.data.reader import read_toml
from heliship.envelope.result import EFFORT_LEVELS
from heliship.errors import ConfigurationError, ModelDataError

__all__ = ["PilotedRun", "run_metrics_of", "load_drive_limits"]

_AXES = ("delta_lat", "delta_lon", "delta_col", "delta_ped")


def load_drive_limits(path=None) -> dict:
    """``{"power_limit_hp": float, "power_margin_pct": [3 thresholds]}`` from ``drive_limits.toml``."""
    file = path or models_root() / "uh60a" / "drive_limits.toml"
    d = read_toml(file, missing="drive limits file not found")
    p = str(file)
    try:
        node = d["transmission"]["power_limit"]
    except KeyError:
        raise ModelDataError("missing key", key="transmission.power_limit", path=p) from None
    if node.get("unit") != "hp" or not isinstance(node.get("value"), (int, float)) or not node["value"] > 0:
        raise ModelDataError("expected {value > 0, unit = 'hp'}", key="transmission.power_limit", path=p)
    th = d.get("effort", {}).get("power_margin", {})
    vals = th.get("values")
    if th.get("unit") != "%" or not isinstance(vals, list) or len(vals) != 3 or not vals[0] > vals[1] > vals[2]:
        raise ModelDataError("expected 3 decreasing thresholds [%]", key="effort.power_margin", path=p)
    return {"power_limit_hp": float(node["value"]), "power_margin_pct": [float(v) for v in vals]}


def _grade_decreasing(value, thresholds):
    for i, th in enumerate(thresholds):
        if value > th:
            return EFFORT_LEVELS[i]
    return EFFORT_LEVELS[3]


def run_metrics_of(run, task, limits: dict | None = None) -> dict:
    """Scalar metrics of a :class:`heliship.tasks.TaskRun` (module docstring)."""
    from heliship.tasks.metrics import control_activity, control_margins, control_reversals, effort_band, hover_score

    limits = limits or load_drive_limits()
    sim = run.simulation
    t = np.asarray(sim.t, float)
    out = {"diverged": bool(run.diverged), "t_end_s": float(t[-1]),
           "diverged_time_s": float(run.divergence["time_s"]) if run.diverged else math.nan,
           "diverged_signal": str(run.divergence["signal"]) if run.diverged else ""}
    if run.diverged:
        out["message"] = str(run.divergence.get("message", ""))[:300]
    stick = {ax: np.asarray(run.pilot_stick[ax], float) for ax in _AXES}
    margins = control_margins(t, stick)
    for ax in _AXES:
        out[f"min_margin_{ax}_pct"] = float(margins.minimum[ax])
        u = np.asarray(sim[ax], float)
        out[f"min_margin_total_{ax}_pct"] = float(np.min(np.minimum(u, 100.0 - u)))
    out["min_margin_pct"] = float(min(margins.minimum.values()))
    out["margin_limiting_axis"] = margins.limiting_axis
    power = np.asarray(sim["power_hp"], float)
    out["max_power_hp"] = float(np.max(power))
    out["power_margin_pct"] = float(100.0 * (1.0 - out["max_power_hp"] / limits["power_limit_hp"]))
    # activity and reversals over the time over the deck (the task's), when long enough
    seg = task.deck_interval()
    if seg is not None:
        seg = (max(seg[0], float(t[0])), min(seg[1], float(t[-1])))
    activity = reversals = None
    if seg is not None and seg[1] - seg[0] >= 10.0:
        activity = control_activity(t, stick, window=seg)
        reversals = control_reversals(t, stick, window=seg)
    for ax in _AXES:
        out[f"activity_{ax}_pct"] = float(activity.rms_bandpass[ax]) if activity is not None else math.nan
        out[f"reversals_{ax}_per_min"] = float(reversals.per_minute[ax]) if reversals is not None else math.nan
    for ang in ("phi", "theta"):
        a = np.degrees(np.asarray(sim[ang], float))
        out[f"max_{ang}_excursion_deg"] = float(np.max(np.abs(a - a[0])))
    tr = run.tracking
    e = np.asarray(tr.position_error, float)
    out["max_position_error_ft"] = float(np.max(np.linalg.norm(e, axis=1)))
    out["max_horizontal_error_ft"] = float(np.max(np.hypot(e[:, 0], e[:, 1])))
    out["max_height_error_ft"] = float(np.max(np.abs(e[:, 2])))
    he = tr.heading_error_deg
    out["max_heading_error_deg"] = float(np.max(np.abs(he))) if he is not None else math.nan
    # ADS-33 precision hover over the task's hover segment (the part flown)
    hover = None
    w0, w1 = task.scoring_window
    if t[-1] >= w0 + 5.0:
        hover = hover_score(t, e, he, window=(w0, min(w1, float(t[-1]))))
        out["ads33_desired_fraction"] = float(min(hover.fraction_desired.values()))
        out["ads33_adequate_fraction"] = float(min(hover.fraction_adequate.values()))
        out["hover_verdict"] = hover.verdict
    else:
        out["ads33_desired_fraction"] = out["ads33_adequate_fraction"] = math.nan
        out["hover_verdict"] = ""
    eff = effort_band(activity, reversals, margins, hover)
    band, limiting = eff.band, eff.limiting
    pband = _grade_decreasing(out["power_margin_pct"], limits["power_margin_pct"])
    if EFFORT_LEVELS.index(pband) > EFFORT_LEVELS.index(band):
        band, limiting = pband, "power margin"
    if run.diverged:
        band, limiting = "diverged", f"diverged ({out['diverged_signal']})"
    out["effort_band"] = band
    out["effort_level"] = float(EFFORT_LEVELS.index(band))
    out["effort_limiting"] = limiting
    return out


@dataclass(frozen=True)
class PilotedRun:
    """The run function of an envelope: ``PilotedRun(...)(point, seed) -> dict`` (module docstring).

    Parameters
    ----------
    task, ship, spot, pilot, sas, airwake, t_final_s
        As :class:`~heliship.envelope.EnvelopeGrid`.
    max_speed_kt : float
        Fastest wind of the grid: the pilot is designed at every 10 kt from 0 to at least 10 kt
        above it (the task's airspeeds: the wind, plus the lead-in of station keeping).
    dt_s : float
        Simulation step [s].
    compile : bool
        Compile the simulation step to C (:class:`heliship.tasks.FlightSetup`). Default False:
        the compiled step's cache key holds the start trim and the airwake's free stream, which
        change from one wind to the next, so every point would pay a C compile (minutes) to save
        about half of a simulation that takes seconds.
    airwake_grid : str
        Synthetic airwake grid preset (``default``: 41 x 15 x 12 at 10 ft, 40 s).
    airwake_level : "seed_hover", "unit_variance", "unit_psd" or float
        Turbulence level (:func:`heliship.simulation.synthetic_airwake`; default the simulator's).
    airwake_duration_s : float, optional
        Record length of the synthetic airwake [s]; default the run's duration plus 5 s, at least
        20 s (the record is not looped within a run; generating it is about half of a run's cost).
    scheduled : ScheduledPilot, optional
        The designed pilot (set by :meth:`prepare`; None: designed in each process on first use).
    """

    task: str = "landing"
    ship: str = "lha"
    spot: object = "spot_8"
    pilot: str = "jship"
    sas: str = "baseline"
    airwake: str = "time-varying"
    t_final_s: float | None = None
    max_speed_kt: float = 45.0
    dt_s: float = 0.01
    compile: bool = False
    airwake_grid: str = "default"
    airwake_level: object = "seed_hover"
    airwake_duration_s: float | None = None
    scheduled: object = None

    def record_length_s(self, task) -> float:
        """Length of the synthetic airwake record for ``task`` [s] (see ``airwake_duration_s``)."""
        if self.airwake_duration_s is not None:
            return float(self.airwake_duration_s)
        run_s = float(self.t_final_s) if self.t_final_s is not None else float(task.trajectory().duration)
        return max(20.0, math.ceil(run_s + 5.0))

    def describe(self) -> str:
        """Everything that changes the results (recorded in the dataset; a resume must match)."""
        speeds = np.ravel(self.scheduled.speeds_kt) if self.scheduled is not None else self.pilot_speeds()
        pil = "designed at " + ",".join(f"{v:g}" for v in speeds) + " kt"
        return (f"PilotedRun(task={self.task}, pilot={self.pilot} ({pil}), sas={self.sas}, airwake={self.airwake}, "
                f"airwake_grid={self.airwake_grid}, airwake_level={self.airwake_level}, "
                f"airwake_duration_s={self.airwake_duration_s}, dt_s={self.dt_s:g}, "
                f"t_final_s={self.t_final_s})")

    @classmethod
    def from_grid(cls, grid, **kwargs) -> "PilotedRun":
        """The run function of an :class:`EnvelopeGrid` (weight and CG other than the data's are
        not supported by the flight set-up yet: a clear error)."""
        if grid.weight_lb is not None or grid.cg_in:
            raise ConfigurationError("weight_lb / cg_in: the piloted run flies the aircraft data's loading only "
                                     "(heliship.tasks.FlightSetup has no loading yet); leave them unset")
        return cls(task=grid.task, ship=str(grid.ship), spot=grid.spot_name, pilot=grid.pilot, sas=str(grid.sas),
                   airwake=grid.airwake, t_final_s=grid.t_final_s, max_speed_kt=max(grid.speeds_kt), **kwargs)

    def pilot_speeds(self) -> list:
        """Design speeds of the pilot [kt]."""
        top = 10.0 * math.ceil((self.max_speed_kt + 10.0) / 10.0 - 1e-9)
        return [float(v) for v in np.arange(0.0, top + 1e-9, 10.0)]

    def flight_task(self, point):
        """The :class:`heliship.tasks.Task` flown at a point (any azimuth, the point's wind)."""
        from heliship.tasks import Task

        return Task(self.task, wod_deg=float(point.azimuth_deg), wind_kt=float(point.speed_kt), spot=self.spot,
                    ship=self.ship, allowed_wod_deg=(float(point.azimuth_deg),))

    def setup(self, point):
        """The :class:`heliship.tasks.FlightSetup` of a point."""
        from heliship.airwake.scaling import KT, is_calm
        from heliship.tasks import FlightSetup

        airwake = "none" if (self.airwake == "none" or is_calm(point.speed_kt * KT)) else self.airwake
        pilot = self.scheduled if self.scheduled is not None else self.pilot
        speeds = None if self.scheduled is not None else self.pilot_speeds()
        task = self.flight_task(point)
        return FlightSetup(task=task, airwake=airwake, pilot=pilot, sas=self.sas,
                           ship=self.ship, spot=self.spot, dt_s=self.dt_s, t_final_s=self.t_final_s,
                           pilot_speeds_kt=speeds, compile=self.compile, airwake_grid=self.airwake_grid,
                           airwake_level=self.airwake_level, airwake_duration_s=self.record_length_s(task))

    def prepare(self) -> "PilotedRun":
        """Design the pilot once (here), returning the run function that carries it."""
        if self.scheduled is not None:
            return self
        from heliship.envelope.grid import GridPoint
        from heliship.tasks import prepare

        probe = GridPoint(float(self.max_speed_kt), 0.0, 0, (0, 0, 0))
        s = replace(self.setup(probe), airwake="none")
        return replace(self, scheduled=prepare(s).pilot)

    def warm_up(self) -> None:
        """Build in this process what every run needs: the imports, the symbolic model, its trim
        functions and simulation step (a 0.1 s flight of the fastest wind in still air). The
        engine calls it once per process before the runs (:func:`heliship.envelope.run`), so a
        worker's first run costs what the others do. Results do not change: the runs are pure
        functions of their point and seed."""
        from heliship.envelope.grid import GridPoint
        from heliship.simulation import synthetic_airwake  # noqa: F401  (imported for the runs)
        from heliship.tasks import fly
        from heliship.tasks.metrics import control_margins  # noqa: F401

        if self.scheduled is None:
            raise ConfigurationError("warm_up: prepare() the run function first (the pilot design)")
        probe = GridPoint(float(self.max_speed_kt), 0.0, 0, (0, 0, 0))
        fly(replace(self.setup(probe), airwake="none", t_final_s=0.1))

    def __call__(self, point, seed: int) -> dict:
        from heliship.tasks import fly

        setup = self.setup(point)
        run = fly(setup, seed=int(seed), airwake_start_s=0.0)
        return run_metrics_of(run, setup.build_task())
