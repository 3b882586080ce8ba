"""What a shipboard flight asks for: :class:`FlightSetup` and the checks made before anything runs.

:class:`FlightSetup` names the task, the WOD, the airwake case, the pilot preset, the SAS and the
step; :meth:`FlightSetup.validate` checks every field, and :func:`check_airwake_file` an airwake
file's attributes and grid against the task's ship, spot and wind, without computing anything.
How it is flown: :mod:`heliship.tasks.fly`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from heliship.errors import ConfigurationError
from heliship.tasks.library import TASKS, Task
from heliship.tasks.trajectory import Domain

__all__ = ["AIRWAKE_CASES", "GUST_CASES", "FlightSetup", "check_airwake_file"]

AIRWAKE_CASES = ("none", "steady", "time-varying")
"""The seed's three airwake cases (sec. 4.4): uniform wind, the time mean of the record, the record."""
GUST_CASES = (None, "table51")
"""Gusts at the CG besides the airwake: none, or the seed's Table 5.1 shaping filters (sec. 5.3)."""

_KT = 1.6878098571  # ft/s per knot
_PRESETS = ("jship", "relaxed", "normal", "tight")


def _pilot_presets():
    from heliship.pilot import preset_names

    return tuple(preset_names())


@dataclass(frozen=True)
class FlightSetup:
    """What is flown (see the module docstring).

    Parameters
    ----------
    task : str or Task
        A task of :data:`heliship.tasks.TASKS`, or a :class:`~heliship.tasks.Task` (then
        ``wod_deg``, ``wind_kt``, ``ship``, ``spot`` and ``task_parameters`` are taken from it).
    wod_deg : float, optional
        Wind over deck [deg] (default: the task's own, 0 deg for all but ``jship_30``); with an
        airwake one of the calibrated synthetic airwakes (0, 30) or, with ``airwake_file``, the
        file's; without (a uniform wind) any angle in [-180, 180].
    airwake : {"none", "steady", "time-varying"}
    gusts : None or "table51"
        ``"table51"``: the seed's Table 5.1 gust shaping filters of the WOD (0 or 30 deg) at the
        centre of gravity, driven by white noise of the run's seed
        (:class:`~heliship.simulation.StochasticGusts`), at ``airwake_level``; the seed's
        "stochastic gust" case (sec. 5.3), flown in the uniform wind (needs ``airwake="none"``).
    pilot : str, ScheduledPilot or path
        A crossover preset (``jship``, ``relaxed``, ``normal``, ``tight``: designed in
        :func:`prepare` at every 10 kt over the airspeeds the task needs), a designed
        :class:`~heliship.pilot.ScheduledPilot`, or a pilot file of ``heliship pilot design``.
    sas : str, path or controller
        ``"baseline"`` (the seed's SAS as heliship reads it, 10 % authority), ``"genhel"``
        (GENHEL's SAS, ``models/uh60a/genhel_sas.toml``, 10.5 %), either with ``"+fps"`` (the
        FPS, :mod:`heliship.tasks.afcs`), ``"none"``, a SAS TOML in the format of
        ``models/uh60a/baseline_sas.toml`` (its own authority), or a simulation controller. A
        preset pilot is designed on the stabilisation flown (SAS and FPS); for a controller on
        its ``sys`` (a :class:`~heliship.simulation.StateSpaceController`), else on the baseline SAS.
    wind_kt : float
        Relative wind [kt] (default the seed's 30 kt).
    ship : str
        Ship data name (``"lha"``) or a ``ship.toml`` path.
    spot : int or str
        Landing spot (``8`` or ``"spot_8"``).
    airwake_file : str or Path, optional
        An airwake NetCDF (:mod:`heliship.airwake.field` format, e.g. a CFD solution) in place of
        the synthetic one; its ``wod_deg``, ``wind_speed_ft_s`` and ``ship`` (and ``spot`` if
        present) attributes must match the set-up and its grid must hold the hover point.
    airwake_level : "seed_hover", "unit_variance", "unit_psd" or float
        Turbulence level of the synthetic airwake (:func:`heliship.simulation.synthetic_airwake`,
        :mod:`heliship.airwake.level`); default ``"seed_hover"``, the level at which the hover
        over spot 8 shows the seed's angular rates and pilot inputs (seed Figs. 5.23-5.27).
    airwake_grid : str
        Grid preset of the synthetic airwake (``"default"``, ``"seed"``, ``"smoke"``).
    airwake_duration_s : float, optional
        Record length of the synthetic airwake [s] (default the grid preset's: 40 s for
        ``default`` and ``seed``, as the seed's CFD record); the record is looped past its end.
    dt_s : float
        Simulation step [s] (0 < dt <= 0.05).
    t_final_s : float, optional
        Duration [s] (default: the task's duration); shorter flies a truncated task.
    task_parameters : dict, optional
        Phase-parameter overrides (:class:`~heliship.tasks.Task` ``parameters``).
    pilot_speeds_kt : sequence of float, optional
        Design speeds of a preset pilot (default every 10 kt covering the task's airspeeds).
    pilot_vehicle : {"rigid", "rotor"}
        The internal model of the aircraft a preset pilot is designed on
        (:func:`~heliship.pilot.plant.pilot_plant`): the seed's residualised 9-state rigid body
        (default) or with the rotor and inflow states, for a stabilisation whose gains reach the
        rotor modes (check with :meth:`PreparedFlight.loop_modes`).
    compile : bool
        Compile the simulation step to C (cached on disk; the first build of a configuration
        takes about a minute, then runs are about twice as fast).
    deadband_ft, hysteresis_pct : float
        The pilot's height deadband and collective hysteresis (:class:`~heliship.pilot.PilotController`).
    """

    task: object
    wod_deg: float | None = None
    airwake: str = "none"
    gusts: object = None
    pilot: object = "jship"
    sas: object = "baseline"
    wind_kt: float = 30.0
    ship: str = "lha"
    spot: object = 8
    airwake_file: object = None
    airwake_level: object = "seed_hover"
    airwake_grid: str = "default"
    airwake_duration_s: float | None = None
    dt_s: float = 0.01
    t_final_s: float | None = None
    task_parameters: object = None
    pilot_speeds_kt: object = None
    pilot_vehicle: str = "rigid"
    compile: bool = True
    deadband_ft: float = 0.5
    hysteresis_pct: float = 0.5

    # ------------------------------------------------------------------ validation
    def validate(self) -> "FlightSetup":
        """Check every field without computing anything expensive; returns ``self``.

        Raises
        ------
        heliship.errors.ConfigurationError
            Naming the field and the allowed values: unknown task, WOD not available, unknown
            airwake case, airwake file missing or of another ship / spot / WOD / wind or whose
            grid misses the spot, unknown pilot preset or a pilot whose schedule does not cover
            the airspeeds the task needs, unknown SAS, a step or duration out of range.
        """
        if self.airwake not in AIRWAKE_CASES:
            raise ConfigurationError(f"airwake must be one of {', '.join(AIRWAKE_CASES)}, got {self.airwake!r}")
        if self.airwake_file is not None and self.airwake == "none":
            raise ConfigurationError("airwake_file needs airwake='steady' or 'time-varying' (airwake='none' "
                                     "flies in the uniform wind)")
        if self.gusts not in GUST_CASES:
            raise ConfigurationError(f"gusts must be one of {list(GUST_CASES)}, got {self.gusts!r}")
        if self.gusts is not None and self.airwake != "none":
            raise ConfigurationError(f"gusts={self.gusts!r} flies the Table 5.1 gusts at the CG in the uniform wind: "
                                     f"it needs airwake='none', got airwake={self.airwake!r}")
        _check_number("dt_s", self.dt_s, 0.0, 0.05, low_open=True)
        task = self.build_task()
        if self.gusts is not None:
            from heliship.airwake.filters import load_airwake_table

            wods = sorted(float(w) for w in load_airwake_table()["filters"])
            if not any(abs(task.wod_deg - w) < 1e-9 for w in wods):
                raise ConfigurationError(f"gusts={self.gusts!r}: Table 5.1 has filters for WOD "
                                         f"{', '.join(f'{w:g}' for w in wods)} deg, the task flies at "
                                         f"{task.wod_deg:g} deg")
        if self.t_final_s is not None:
            _check_number("t_final_s", self.t_final_s, 0.0, 3600.0, low_open=True)
            if float(self.t_final_s) < 2 * float(self.dt_s):
                raise ConfigurationError(f"t_final_s = {self.t_final_s:g} s must be at least two steps "
                                         f"(dt_s = {self.dt_s:g} s)")
        if self.airwake_file is None:
            from heliship.airwake.level import check_level

            check_level(self.airwake_level, what="airwake_level")
            if self.airwake_grid not in ("default", "seed", "smoke"):
                raise ConfigurationError(f"airwake_grid must be 'default', 'seed' or 'smoke', got {self.airwake_grid!r}")
            if self.airwake_duration_s is not None:
                _check_number("airwake_duration_s", self.airwake_duration_s, 10.0, 3600.0)
        else:
            check_airwake_file(self.airwake_file, task)
        for nm in ("deadband_ft", "hysteresis_pct"):
            _check_number(nm, getattr(self, nm), 0.0, 10.0)
        if not isinstance(self.compile, (bool, np.bool_)):
            raise ConfigurationError(f"compile must be True or False, got {self.compile!r}")
        self._check_pilot(task)
        self._check_sas()
        return self

    def build_task(self) -> Task:
        """The :class:`~heliship.tasks.Task` of this set-up (validated)."""
        if isinstance(self.task, Task):
            if self.wod_deg is not None and abs(float(self.wod_deg) - self.task.wod_deg) > 1e-9:
                raise ConfigurationError(f"wod_deg = {self.wod_deg:g} deg contradicts the task's "
                                         f"{self.task.wod_deg:g} deg; give one of them")
            return self.task
        if not isinstance(self.task, str) or self.task not in TASKS:
            raise ConfigurationError(f"unknown task {self.task!r}; available tasks: {', '.join(TASKS)}")
        allowed = None
        if self.airwake_file is not None:   # the file's WOD (a mismatch is named by check_airwake_file)
            allowed = (_file_attrs(self.airwake_file)[0],) + (() if self.wod_deg is None else (float(self.wod_deg),))
        elif self.airwake == "none" and self.wod_deg is not None:   # a uniform wind: any WOD
            allowed = (float(self.wod_deg),)
            _check_number("wod_deg", self.wod_deg, -180.0, 180.0)
        spot = str(self.spot)
        return _task(self.task, None if self.wod_deg is None else float(self.wod_deg), float(self.wind_kt), spot,
                     str(self.ship), _freeze(self.task_parameters), allowed)

    def _check_pilot(self, task):
        p = self.pilot
        if isinstance(p, str) and not p.endswith(".nc"):
            presets = _pilot_presets()
            if p not in presets:
                raise ConfigurationError(f"unknown pilot preset {p!r}; presets: {', '.join(presets)} "
                                         f"(or a ScheduledPilot or a pilot file .nc)")
            from heliship.pilot.plant import VEHICLES

            if self.pilot_vehicle not in VEHICLES:
                raise ConfigurationError(f"pilot_vehicle must be one of {', '.join(VEHICLES)}, got {self.pilot_vehicle!r}")
            speeds = self.design_speeds(task)
            if speeds[-1] > 140.0 + 1e-9:
                raise ConfigurationError(f"task {task.name!r} needs {task.airspeed_range_kt()[1]:.1f} kt; the pilot "
                                         f"is designed from hover to 140 kt")
            return
        if isinstance(p, (str, Path)):
            if not Path(p).is_file():
                raise ConfigurationError(f"pilot file not found: {p}")
            return  # its speeds are checked when it is read (prepare)
        if self.pilot_vehicle != "rigid":
            raise ConfigurationError("pilot_vehicle is for a pilot preset designed here; a designed pilot keeps "
                                     "the vehicle it was designed on")
        if hasattr(p, "speeds_kt") and hasattr(p, "axes"):
            task.check_speeds(p.speeds_kt, what=f"pilot {getattr(p, 'preset', '')!r} schedule")
            return
        raise ConfigurationError(f"pilot must be a preset name, a ScheduledPilot or a pilot file, got {type(p).__name__}")

    def _check_sas(self):
        from heliship.tasks.afcs import AFCS_NAMES, sas_parts

        s = self.sas
        if isinstance(s, (str, Path)):
            sas_parts(s)   # a name of AFCS_NAMES or an existing .toml, else the error naming them
            return
        if hasattr(s, "step_function") and hasattr(s, "commands"):
            return
        raise ConfigurationError(f"sas must be one of {', '.join(AFCS_NAMES)}, a SAS TOML file or a controller, "
                                 f"got {type(s).__name__}")

    def design_speeds(self, task=None) -> list:
        """The design speeds of a preset pilot [kt]: ``pilot_speeds_kt`` or every 10 kt covering
        the task's airspeed range."""
        task = task or self.build_task()
        if self.pilot_speeds_kt is not None:
            sp = [float(v) for v in np.ravel(self.pilot_speeds_kt)]
            if not sp or any(not math.isfinite(v) or v < 0 or v > 140 for v in sp) or np.any(np.diff(sp) <= 0):
                raise ConfigurationError(f"pilot_speeds_kt must be increasing airspeeds in [0, 140] kt, "
                                         f"got {self.pilot_speeds_kt!r}")
            task.check_speeds(sp, what="pilot_speeds_kt")
            return sp
        lo, hi = task.airspeed_range_kt()
        # every 10 kt, the ends within the 0.5 kt slack of Task.check_speeds
        a = 10.0 * math.floor((lo + 0.5) / 10.0)
        b = max(10.0 * math.ceil((hi - 0.5) / 10.0), a)
        return [float(v) for v in np.arange(a, b + 1e-9, 10.0)]

    @property
    def duration_s(self) -> float:
        """Flown duration [s]."""
        if self.t_final_s is not None:
            return float(self.t_final_s)
        return float(self.build_task().trajectory().duration)

    def key(self) -> tuple:
        """A hashable description (the cache key of :func:`prepare`)."""
        def k(v):
            if isinstance(v, (str, int, float, bool, type(None))):
                return v
            if isinstance(v, Path):
                return str(v)
            if isinstance(v, Task):
                return ("task", v.__reduce__()[1][:4], tuple(sorted((a, (p.display, p.unit))
                                                                    for a, p in v.parameters.items())))
            if isinstance(v, dict):
                return tuple(sorted((a, k(b)) for a, b in v.items()))
            if isinstance(v, (list, tuple, np.ndarray)):
                return tuple(k(b) for b in np.ravel(np.asarray(v, dtype=object)))
            return ("object", id(v))
        return tuple((f, k(getattr(self, f))) for f in self.__dataclass_fields__ if f != "t_final_s")

    def label(self) -> str:
        name = self.task.name if isinstance(self.task, Task) else self.task
        pil = self.pilot if isinstance(self.pilot, str) else getattr(self.pilot, "preset", "pilot")
        wod = self.build_task().wod_deg
        wake = "Table 5.1 CG gusts" if self.gusts == "table51" else f"{self.airwake} airwake"
        return f"{name}, WOD {wod:g} deg, {wake}, {pil} pilot"

    def __repr__(self) -> str:
        return (f"FlightSetup({self.label()}, SAS {self.sas if isinstance(self.sas, str) else type(self.sas).__name__}, "
                f"dt {self.dt_s:g} s, {self.duration_s:g} s)")


def _check_number(name, value, lo, hi, low_open=False):
    try:
        f = float(value)
    except (TypeError, ValueError):
        f = math.nan
    ok = math.isfinite(f) and (lo < f if low_open else lo <= f) and f <= hi
    if isinstance(value, bool) or not ok:
        left = "(" if low_open else "["
        raise ConfigurationError(f"{name} = {value!r} is outside the allowed range {left}{lo:g}, {hi:g}]")


def _freeze(params):
    if params is None:
        return ()
    if not isinstance(params, dict):
        raise ConfigurationError(f"task_parameters must be a dict, got {type(params).__name__}")
    return tuple(sorted((k, tuple(v) if isinstance(v, list) else v) for k, v in params.items()))


_TASKS = {}


def _task(name, wod, wind, spot, ship, params, allowed):
    key = (name, wod, wind, spot, ship, params, allowed)
    if key not in _TASKS:
        _TASKS[key] = Task(name, wod_deg=wod, wind_kt=wind, spot=spot, ship=ship, parameters=dict(params),
                           allowed_wod_deg=allowed)
    return _TASKS[key]


# ---------------------------------------------------------------------- airwake files
def _file_attrs(path):
    """(wod_deg, wind_speed_ft_s, ship, spot, grid dict) of an airwake NetCDF, read lazily."""
    import xarray as xr

    p = Path(path)
    if not p.is_file():
        raise ConfigurationError(f"airwake_file not found: {path}")
    try:
        with xr.open_dataset(p) as ds:
            attrs = dict(ds.attrs)
            grid = {n: np.asarray(ds[n].values, float) for n in ("x", "y", "z", "t") if n in ds.coords}
    except (OSError, ValueError) as exc:
        raise ConfigurationError(f"airwake_file {path}: not a readable NetCDF airwake ({exc})") from None
    conv = str(attrs.get("conventions", ""))
    if not conv.startswith("heliship-airwake/"):
        raise ConfigurationError(f"airwake_file {path}: attribute conventions is {conv!r}, not heliship-airwake/1 "
                                 f"(the format of heliship.airwake.field)")
    try:
        wod, wind = float(attrs["wod_deg"]), float(attrs["wind_speed_ft_s"])
    except (KeyError, TypeError, ValueError):
        raise ConfigurationError(f"airwake_file {path}: needs numeric attributes wod_deg and wind_speed_ft_s") from None
    if set(grid) != {"x", "y", "z", "t"}:
        raise ConfigurationError(f"airwake_file {path}: needs coordinates x, y, z, t")
    return wod, wind, str(attrs.get("ship", "")).strip(), str(attrs.get("spot", "")).strip(), grid


def check_airwake_file(path, task: Task) -> Domain:
    """Check an airwake file against a task from its attributes and coordinates (nothing else is read).

    Returns the airwake domain; raises :class:`~heliship.errors.ConfigurationError` for another
    WOD, wind (0.5 kt), ship or spot, or a grid that does not hold the hover point.
    """
    wod, wind, ship, spot, grid = _file_attrs(path)
    if abs(wod - task.wod_deg) > 1e-6:
        raise ConfigurationError(f"airwake_file {path} is for WOD {wod:g} deg, the task flies at {task.wod_deg:g} deg")
    if abs(wind / _KT - task.wind_kt) > 0.5:
        raise ConfigurationError(f"airwake_file {path} is for a {wind / _KT:.1f} kt wind, the task's wind_kt is "
                                 f"{task.wind_kt:g} kt (within 0.5 kt)")
    ship_path = str(getattr(task.ship, "path", "")).lower()
    if ship and ship.lower() not in ship_path and ship.lower() != task.ship.name.lower():
        raise ConfigurationError(f"airwake_file {path} is for ship {ship!r}; the task flies to {task.ship.name}")
    if spot:
        key = spot if spot.startswith("spot_") else f"spot_{spot}"
        if key != task.spot:
            raise ConfigurationError(f"airwake_file {path} is for {key}; the task flies to {task.spot}")
    dom = Domain(*((float(grid[n][0]), float(grid[n][-1])) for n in ("x", "y", "z")))
    if not bool(dom.contains(task.hover_point[None, :])[0]):
        raise ConfigurationError(f"airwake_file {path}: the hover point over {task.spot} "
                                 f"{np.round(task.hover_point, 1).tolist()} ft (ship axes) is outside its grid "
                                 f"x {dom.x}, y {dom.y}, z {dom.z} ft (a field of another spot?)")
    return dom
