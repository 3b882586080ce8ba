"""Flying a shipboard task: the OCM pilot through the SAS on the nonlinear model, in the airwake.

Spec separate from solver:

* :class:`FlightSetup` says what is flown: the task, the WOD, the airwake case (``"none"``,
  ``"steady"``, ``"time-varying"``), the pilot preset, the SAS, the step. :meth:`FlightSetup.validate`
  checks every field (and an airwake file's attributes) without computing anything.
* :func:`prepare` builds the expensive, reusable parts once: the start trim at the task's
  initial condition, the linear models and the scheduled pilot over the airspeeds the task
  needs, the SAS, the airwake field. They are cached in the process (a designed pilot also on
  disk, ``$HELISHIP_CACHE/pilots``, named by a hash of everything it depends on;
  ``HELISHIP_PILOT_CACHE=0`` turns that off); a
  :class:`PreparedFlight` pickles without the model and the field, which are rebuilt where
  it is unpickled (the field deterministically from its seed or its file).
* :func:`fly` flies one run, a pure function of ``(setup, seed, airwake_start_s)``: the
  simulation, the reference, the tracking errors per phase, the workload metrics
  (:func:`heliship.tasks.run_metrics`), the entries into and exits from the airwake domain, and,
  for a run that diverged, where and why (a diverged run is returned flagged, not raised).

``seed`` selects the realisation of the synthetic airwake (ignored for an airwake file and for
``airwake="none"``); ``airwake_start_s`` is the record time at the start of the run (the seed
averages runs starting at 0, 8, 16, 24 and 32 s, sec. 4.4.1). Batches: :mod:`heliship.tasks.batch`.

The airwake turbulence level is ``FlightSetup.airwake_level``, by default ``"seed_hover"``
(:mod:`heliship.airwake.level`: the level at which heliship's hover over spot 8 shows the seed's
angular rates and pilot inputs; ``models/airwake/README.md`` explains why the seed leaves the
level open). The start trim is in the free-stream wind; the pilot is the one of
:func:`heliship.pilot.design_pilot` (decoupled axes, the preset's crossovers) on the SAS flown.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from heliship.errors import ConfigurationError, HelishipError, SimulationError
from heliship.tasks.library import Task
from heliship.tasks.metrics import STICK_AXES
from heliship.tasks.trajectory import Domain, DomainCrossing
from heliship.tasks.setup import _KT, _TASKS, AIRWAKE_CASES, FlightSetup, _check_number, check_airwake_file

__all__ = ["AIRWAKE_CASES", "FlightSetup", "PreparedFlight", "TaskRun", "prepare", "fly", "clear_cache"]


# ---------------------------------------------------------------------- prepare
_MODELS = {}
_TABLES = {}
_PILOTS = {}
_PREPARED = {}
_FIELDS = {}


def clear_cache():
    """Forget every prepared flight, pilot, linear table, field and model of this process."""
    for c in (_MODELS, _TABLES, _PILOTS, _PREPARED, _FIELDS, _TASKS):
        c.clear()


def _model():
    if "uh60a" not in _MODELS:
        import heliship

        _MODELS["uh60a"] = heliship.load_model("uh60a")
    return _MODELS["uh60a"]


def _sas_key(sas):
    if isinstance(sas, (str, Path)):
        return str(sas)
    return ("object", id(sas))


def _sas_statespace(sas):
    """The stabilisation as a StateSpace for the pilot design plant (None: no SAS)."""
    from heliship.tasks.afcs import design_law

    if isinstance(sas, str) and sas == "baseline":
        return "baseline"   # the pilot records it by name
    return design_law(sas)


def _pilot(setup, task, progress):
    """The scheduled pilot (designed, read or given), checked against the task's airspeeds."""
    from heliship.pilot import CrossoverError, design_pilot, read_pilot

    p = setup.pilot
    if isinstance(p, str) and not p.endswith(".nc"):
        speeds = setup.design_speeds(task)
        vehicle = setup.pilot_vehicle
        key = (p, tuple(speeds), _sas_key(setup.sas), vehicle)
        if key not in _PILOTS:
            reduction = "9" if vehicle == "rigid" else "full"
            tkey = (tuple(speeds), reduction)
            model = _model()
            if tkey not in _TABLES:
                import heliship

                if progress:
                    progress(f"trimming and linearising at {speeds[0]:g}-{speeds[-1]:g} kt ...")
                sweep = heliship.trim_sweep(model, speeds)
                _TABLES[tkey] = heliship.linear_table(model, reduction=reduction, gusts=True, sweep=sweep)
            sas = _sas_statespace(setup.sas)
            cached = _pilot_cache_file(p, speeds, _TABLES[tkey], sas, vehicle)
            sp = _read_cached_pilot(cached)
            if sp is None:
                if progress:
                    progress(f"designing the {p} pilot ({vehicle} vehicle) at {', '.join(f'{v:g}' for v in speeds)} kt ...")
                try:
                    sp = design_pilot(_TABLES[tkey], p, speeds_kt=speeds, sas=sas, vehicle=vehicle)
                except CrossoverError as exc:
                    raise ConfigurationError(f"pilot preset {p!r} cannot be designed for task {task.name!r} "
                                             f"(speeds {speeds[0]:g}-{speeds[-1]:g} kt): {exc}") from None
                sp = replace(sp, designs=None)
                _write_cached_pilot(cached, sp)
            elif progress:
                progress(f"the {p} pilot at {speeds[0]:g}-{speeds[-1]:g} kt from the cache {cached}")
            _PILOTS[key] = sp
        return _PILOTS[key]
    if isinstance(p, (str, Path)):
        sp = read_pilot(p)
    else:
        sp = p
    task.check_speeds(sp.speeds_kt, what=f"pilot {getattr(sp, 'preset', '')!r} schedule")
    return sp


def _pilot_cache_file(preset, speeds, table, sas, vehicle="rigid"):
    """Where a designed pilot is kept on disk (``$HELISHIP_CACHE/pilots``), or None when
    ``HELISHIP_PILOT_CACHE=0``. The name hashes everything the design depends on: the preset's
    targets, the OCM parameters, the speeds, every linear model of the table, the SAS and the
    source of :mod:`heliship.pilot` and the vehicle model, so a changed model or design code never finds an old pilot."""
    import hashlib
    import os

    if os.environ.get("HELISHIP_PILOT_CACHE", "1") == "0":
        return None
    import heliship.pilot
    from heliship.model.compile import cache_dir
    from heliship.pilot import load_parameters, load_preset

    h = hashlib.sha256(repr((preset, tuple(speeds), sorted(load_preset(preset).items()),
                             repr(load_parameters()), str(vehicle))).encode())
    for sys in table.systems:
        for M in (sys.A, sys.B, sys.C, sys.D):
            h.update(np.ascontiguousarray(M, float).tobytes())
        h.update(repr((tuple(sys.state_labels), tuple(sys.input_labels), tuple(sys.output_labels))).encode())
    if isinstance(sas, str) and sas == "baseline":
        from heliship.design.plants import baseline_sas

        sas = baseline_sas()
    if hasattr(sas, "A"):   # the law itself: a changed SAS data file never finds an old pilot
        for M in (sas.A, sas.B, sas.C, sas.D):
            h.update(np.ascontiguousarray(M, float).tobytes())
        h.update(repr((tuple(sas.input_labels), tuple(sas.output_labels))).encode())
    else:
        h.update(repr(sas).encode())
    for f in sorted(Path(heliship.pilot.__file__).parent.glob("*.py")):
        h.update(f.read_bytes())
    return Path(cache_dir()) / "pilots" / f"{preset}_{h.hexdigest()[:24]}.pkl"


def _read_cached_pilot(path):
    import pickle

    if path is None or not path.is_file():
        return None
    try:
        with open(path, "rb") as fh:
            return pickle.load(fh)
    except (OSError, pickle.UnpicklingError, EOFError, AttributeError, ImportError):
        return None


def _write_cached_pilot(path, sp):
    import os
    import pickle
    import tempfile

    if path is None:
        return
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=str(path.parent), suffix=".part")
        with os.fdopen(fd, "wb") as fh:
            pickle.dump(sp, fh)
        os.replace(tmp, path)
    except OSError:   # a read-only cache only costs the design next time
        pass


def _start_state(model, task):
    """Trim at the task's initial condition in the free-stream wind, placed with the hub on the start."""
    import heliship
    from heliship.airwake.penetration import position_over

    hub = task.trajectory()
    ref_e = hub.evaluate(0.0, "earth")
    ref_s = hub.evaluate(0.0, "ship")
    w = np.asarray(task.wind_earth, float)
    v0 = ref_e.velocity[0]
    va = v0 - w
    speed_kt = float(np.hypot(va[0], va[1])) / _KT
    psi = float(ref_e.heading[0])
    chi_a = math.atan2(va[1], va[0])
    beta = math.degrees(math.atan2(math.sin(chi_a - psi), math.cos(chi_a - psi)))
    alt = float(-ref_e.position[0, 2])
    tr = None
    for _ in range(12):
        tr = heliship.trim(model, speed_kt=speed_kt, climb_fpm=-60.0 * float(v0[2]), lateral="sideslip",
                           lateral_value_deg=float(np.clip(beta, -60.0, 60.0)), altitude_ft=alt,
                           wind_kt=tuple(w / _KT), heading_deg=math.degrees(psi), initial=tr)
        dchi = math.atan2(math.sin(chi_a - tr.chi_rad), math.cos(chi_a - tr.chi_rad))
        if abs(dchi) < 1e-10:
            break
        beta += math.degrees(dchi)
    x = position_over(model, tr.x, ref_s.position[0], hub.ship_motion, 0.0, reference="hub")
    return tr, x


@dataclass(repr=False)
class PreparedFlight:
    """The reusable parts of a set-up (see :func:`prepare`).

    Attributes
    ----------
    setup : FlightSetup
    task : Task
    trajectory : Trajectory
        The commanded path of the CG (what the pilot tracks).
    x0, u0 : numpy.ndarray
        Start state and trim stick [%]; ``wind_earth`` the steady wind [ft/s].
    trim_residual : float
        Of the start trim.
    pilot : ScheduledPilot
    domain : Domain
        The airwake domain (the synthetic grid's or the file's box), also for ``airwake="none"``.
    commanded_crossings : DomainCrossing
        When the commanded hub path enters and leaves it.
    timings : dict
        Wall time of each part [s].
    """

    setup: FlightSetup
    task: Task
    trajectory: object
    x0: np.ndarray
    u0: np.ndarray
    wind_earth: np.ndarray
    trim_residual: float
    pilot: object
    domain: Domain
    commanded_crossings: DomainCrossing
    timings: dict = field(default_factory=dict)
    _fields: dict = field(default_factory=dict)

    def __getstate__(self):
        st = dict(self.__dict__)
        st["_fields"] = {}
        return st

    @property
    def model(self):
        return _model()

    def controllers(self, *, pilot_nonlinearities=True):
        """[SAS, pilot] simulation controllers (built anew: cheap, and the step is cached by content);
        ``pilot_nonlinearities=False``: the pilot without its height deadband and collective hysteresis."""
        from heliship.pilot import PilotController
        from heliship.tasks.afcs import task_controllers

        on = bool(pilot_nonlinearities)
        pil = PilotController(self.pilot, self.trajectory, deadband_ft=float(self.setup.deadband_ft) if on else 0.0,
                              hysteresis_pct=float(self.setup.hysteresis_pct) if on else 0.0)
        return task_controllers(self.setup.sas, self.pilot, self.trajectory) + [pil]

    def loop_modes(self, *, pilot_nonlinearities=False):
        """The modes of the loop flown (aircraft, stabilisation and pilot) linearised at the start, in
        the steady wind (:func:`heliship.simulation.loop_modes`), with the set-up's Table 5.1 CG gusts
        if it has them (then :meth:`~heliship.simulation.LoopModes.psd` predicts their spectra). By
        default the pilot's deadband and hysteresis are left out: at their centre they would open
        the height loop in the linearisation."""
        from heliship.simulation import loop_modes

        return loop_modes(self.model, (self.x0, self.u0), controller=self.controllers(
            pilot_nonlinearities=pilot_nonlinearities), dt_s=float(self.setup.dt_s), wind=self.wind_earth,
            gusts=self.gusts(0))

    def field(self, seed: int = 0):
        """The airwake field (synthetic of realisation ``seed``, or the file); None for ``airwake="none"``."""
        s = self.setup
        if s.airwake == "none":
            return None
        key = ("file", str(s.airwake_file)) if s.airwake_file is not None else \
            ("synthetic", self.task.wod_deg, self.task.wind_kt, str(s.airwake_level), s.airwake_grid, float(s.dt_s),
             s.airwake_duration_s, int(seed))
        if key not in self._fields:
            if key not in _FIELDS:
                if s.airwake_file is not None:
                    from heliship.airwake.field import AirwakeField

                    f = AirwakeField.from_netcdf(s.airwake_file)
                    self.task.check_airwake(f)
                else:
                    from heliship.simulation import synthetic_airwake

                    f = synthetic_airwake(self.task.wod_deg, level=s.airwake_level, dt_s=float(s.dt_s),
                                          grid=s.airwake_grid, seed=int(seed), wind_speed=self.task.wind_kt * _KT,
                                          duration=None if s.airwake_duration_s is None else float(s.airwake_duration_s))
                _FIELDS.clear()   # one field at a time in the process cache (records are large)
                _FIELDS[key] = f
            self._fields.clear()
            self._fields[key] = _FIELDS[key]
        return self._fields[key]

    def airwake(self, seed: int = 0, start_s: float = 0.0):
        """The :class:`~heliship.simulation.AirwakeInLoop` of a run (None for ``airwake="none"``)."""
        f = self.field(seed)
        if f is None:
            return None
        from heliship.simulation import AirwakeInLoop

        return AirwakeInLoop(f, mode=self.setup.airwake, start_s=float(start_s), ship_motion=self.trajectory.ship_motion)

    def gusts(self, seed: int = 0):
        """The Table 5.1 CG gusts of a run (:class:`~heliship.simulation.StochasticGusts`, white noise
        of ``seed``, at the set-up's level), or None without ``gusts="table51"``."""
        s = self.setup
        if s.gusts is None:
            return None
        from heliship.airwake.level import level_factor
        from heliship.simulation import StochasticGusts

        return StochasticGusts(self.task.wod_deg, seed=int(seed), noise="unit_psd",
                               scale=level_factor(s.airwake_level, float(s.dt_s), what="airwake_level"))

    def __repr__(self):
        t = ", ".join(f"{k} {v:.1f} s" for k, v in self.timings.items())
        return (f"<PreparedFlight {self.setup.label()}: pilot at {self.pilot.speeds_kt.min():g}-"
                f"{self.pilot.speeds_kt.max():g} kt, start trim residual {self.trim_residual:.1e}; {t}>")


def prepare(setup: FlightSetup, *, progress=None) -> PreparedFlight:
    """Validate ``setup`` and build its reusable parts (cached in the process by :meth:`FlightSetup.key`).

    Raises
    ------
    ConfigurationError
        Any field of :meth:`FlightSetup.validate`; a pilot preset that cannot be designed at the
        speeds the task needs (the :class:`~heliship.pilot.CrossoverError` message); a pilot
        file whose speeds do not cover the task.
    """
    if not isinstance(setup, FlightSetup):
        raise ConfigurationError(f"prepare needs a FlightSetup, got {type(setup).__name__}")
    setup.validate()
    key = setup.key()
    if key in _PREPARED:
        hit = _PREPARED[key]
        return hit if hit.setup == setup else replace(hit, setup=setup, _fields={})
    task = setup.build_task()
    timings = {}
    t0 = time.perf_counter()
    model = _model()
    timings["model_s"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    sp = _pilot(setup, task, progress)
    timings["pilot_s"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    tr, x0 = _start_state(model, task)
    timings["trim_s"] = time.perf_counter() - t0
    if setup.airwake_file is not None:
        dom = check_airwake_file(setup.airwake_file, task)
    else:
        from heliship.airwake.generator import grid_preset

        dom = Domain.from_field(grid_preset(setup.airwake_grid))
    hub = task.trajectory()
    out = PreparedFlight(setup=setup, task=task, trajectory=task.trajectory(point="cg"), x0=np.asarray(x0, float),
                         u0=np.asarray(tr.u, float), wind_earth=np.asarray(task.wind_earth, float),
                         trim_residual=float(tr.residual), pilot=sp, domain=dom,
                         commanded_crossings=hub.domain_crossings(dom), timings=timings)
    _PREPARED[key] = out
    return out


# ---------------------------------------------------------------------- one run
@dataclass(repr=False)
class TaskRun:
    """One flown run of a task (see :func:`fly`).

    Attributes
    ----------
    setup : FlightSetup
    seed : int
    airwake_start_s : float
    simulation : Simulation
        The time histories (partial when the run diverged).
    reference : Reference
        The commanded CG path at the simulation's times, ship frame.
    position_ship : numpy.ndarray
        (n, 3) flown CG in ship axes [ft]; ``heading_ship`` (n,) [rad].
    pilot_stick : dict
        Axis -> the pilot's stick [%] (trim plus the pilot's commands, before the SAS).
    tracking : TrackingErrors
        Flown minus commanded per sample and per phase (ship frame).
    metrics : RunMetrics or None
        Workload and performance (None when the record is too short to evaluate).
    crossings : DomainCrossing
        Entries into and exits from the airwake domain of the flown CG.
    commanded_crossings : DomainCrossing
        The same for the commanded hub path.
    diverged : bool
    divergence : dict or None
        ``time_s``, ``signal``, ``value``, ``message`` of the :class:`~heliship.errors.SimulationError`.
    wall_time_s : float
    """

    setup: FlightSetup
    seed: int
    airwake_start_s: float
    simulation: object
    reference: object
    position_ship: np.ndarray
    heading_ship: np.ndarray
    pilot_stick: dict
    tracking: object
    metrics: object
    crossings: DomainCrossing
    commanded_crossings: DomainCrossing
    diverged: bool = False
    divergence: dict | None = None
    wall_time_s: float = math.nan

    @property
    def t(self):
        return self.simulation.t

    @property
    def completed(self) -> bool:
        """The run reached the requested end."""
        return not self.diverged

    def summary(self) -> dict:
        """Flat dict of the headline numbers (one row of :meth:`TaskBatch.summary`)."""
        out = {"seed": self.seed, "airwake_start_s": self.airwake_start_s, "diverged": self.diverged,
               "t_end_s": float(self.t[-1]),
               "divergence_time_s": self.divergence["time_s"] if self.divergence else math.nan,
               "divergence_signal": self.divergence["signal"] if self.divergence else ""}
        if self.metrics is not None:
            out.update({k: v for k, v in self.metrics.summary().items() if k != "task"})
        else:
            out["max_position_error_ft"] = self.tracking.max_position_error if self.tracking is not None else math.nan
        if self.tracking is not None:
            for ph, row in self.tracking.per_phase.iterrows():
                out[f"max_error_{ph}_ft"] = float(row["max_error_ft"])
        for ax in STICK_AXES:
            u = self.simulation[ax]
            out[f"min_margin_total_{ax}_pct"] = float(np.min(np.minimum(u, 100.0 - u)))
        out["domain_entry_s"] = self.crossings.entries[0] if self.crossings.entries else math.nan
        out["domain_exit_s"] = self.crossings.exits[-1] if self.crossings.exits else math.nan
        out["time_in_domain_s"] = self.crossings.time_inside
        out["wall_time_s"] = self.wall_time_s
        return out

    def to_xarray(self):
        """The simulation's variables plus the reference, the errors and the pilot's stick over ``t``;
        attributes record the set-up, seed, airwake start, divergence and domain crossings."""
        ds = self.simulation.to_xarray()
        ref = self.reference
        for k, c in enumerate("xyz"):
            ds[f"ref_{c}_ship"] = ("t", ref.position[:, k], {"units": "ft", "long_name": f"commanded CG position, ship {c}"})
            ds[f"flown_{c}_ship"] = ("t", self.position_ship[:, k],
                                     {"units": "ft", "long_name": f"flown CG position, ship {c} (task placement)"})
            ds[f"error_{c}_ship"] = ("t", self.tracking.position_error[:, k],
                                     {"units": "ft", "long_name": f"position error flown - commanded, ship {c}"})
        ds["ref_heading_ship"] = ("t", np.degrees(ref.heading), {"units": "deg", "long_name": "commanded heading relative to the ship"})
        if self.tracking.heading_error_deg is not None:
            ds["error_heading"] = ("t", self.tracking.heading_error_deg, {"units": "deg", "long_name": "heading error"})
        ds["phase"] = ("t", ref.phase.astype(np.int32), {"units": "1", "long_name": "phase index of the task"})
        for ax in STICK_AXES:
            ds[f"pilot_stick_{ax}"] = ("t", self.pilot_stick[ax], {"units": "%", "long_name": f"pilot's {ax} (trim + pilot, before the SAS)"})
        inside = np.zeros(self.t.size, np.int8)
        for a, b in self.crossings.intervals:
            inside[(self.t >= a) & (self.t <= b)] = 1
        ds["in_airwake_domain"] = ("t", inside, {"units": "1", "long_name": "1 while the CG is inside the airwake domain"})
        s = self.setup
        task = s.build_task()
        ds.attrs.update({
            "task": task.name, "wod_deg": task.wod_deg, "wind_kt": task.wind_kt, "airwake_case": s.airwake,
            "airwake_source": str(s.airwake_file) if s.airwake_file is not None else f"synthetic, level {s.airwake_level}",
            "pilot_preset": s.pilot if isinstance(s.pilot, str) else getattr(s.pilot, "preset", "custom"),
            "sas": s.sas if isinstance(s.sas, str) else type(s.sas).__name__,
            "seed": int(self.seed), "airwake_start_s": float(self.airwake_start_s), "diverged": int(self.diverged),
            "divergence": "" if not self.divergence else self.divergence["message"],
            "domain_entries_s": ", ".join(f"{v:.3f}" for v in self.crossings.entries),
            "domain_exits_s": ", ".join(f"{v:.3f}" for v in self.crossings.exits),
            "commanded_domain_entries_s": ", ".join(f"{v:.3f}" for v in self.commanded_crossings.entries),
            "commanded_domain_exits_s": ", ".join(f"{v:.3f}" for v in self.commanded_crossings.exits),
            "phases": ", ".join(p.name for p in task.trajectory().phases),
            "phase_boundaries_s": ", ".join(f"{b:g}" for b in task.trajectory().boundaries)})
        return ds

    def __repr__(self):
        st = (f"DIVERGED at t = {self.divergence['time_s']:.2f} s ({self.divergence['signal']})" if self.diverged
              else "completed")
        err = f"max error {self.tracking.max_position_error:.1f} ft" if self.tracking is not None else ""
        m = ""
        if self.metrics is not None:
            mm = self.metrics.margins
            m = f", min margin {min(mm.minimum.values()):.1f} % ({mm.limiting_axis})"
        return (f"<TaskRun {self.setup.label()}, seed {self.seed}, airwake start {self.airwake_start_s:g} s: {st}, "
                f"{err}{m}, {self.wall_time_s:.1f} s wall>")


def _crossings_of(t, inside, tol):
    k = np.flatnonzero(inside[1:] != inside[:-1])
    tc = 0.5 * (t[k] + t[k + 1])
    into = np.asarray(inside[k + 1], dtype=bool)
    return DomainCrossing.from_transitions(tc[into], tc[~into], inside_at_start=bool(inside[0]), t_start=float(t[0]),
                                           t_end=float(t[-1]), tolerance_s=tol)


def fly(setup: FlightSetup, *, seed: int = 0, airwake_start_s: float = 0.0, prepared: PreparedFlight | None = None,
        progress=None) -> TaskRun:
    """Fly one run of ``setup`` (a pure function of ``setup``, ``seed`` and ``airwake_start_s``).

    Parameters
    ----------
    setup : FlightSetup
    seed : int
        Realisation of the synthetic airwake, or of the white noise of ``gusts="table51"`` (>= 0).
    airwake_start_s : float
        Record time at t = 0 [s] (>= 0).
    prepared : PreparedFlight, optional
        From :func:`prepare` (default: prepared now, or taken from the process cache).
    progress : bool, optional
        Let the simulator print its progress every 10 s of wall time.

    Returns
    -------
    TaskRun
        Also when the run diverged (``diverged`` True, the partial record and the reason).
    """
    from heliship.simulation import simulate
    from heliship.tasks.performance import run_metrics, tracking_errors

    t_wall = time.perf_counter()
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ConfigurationError(f"seed must be an integer >= 0, got {seed!r}")
    _check_number("airwake_start_s", airwake_start_s, 0.0, 1.0e5)
    p = prepared if prepared is not None else prepare(setup)
    if prepared is not None and prepared.setup.key() != setup.key():
        raise ConfigurationError("prepared: it was prepared for another set-up")
    task = p.task
    wake = p.airwake(int(seed), float(airwake_start_s))
    duration = setup.duration_s
    try:
        sim = simulate(p.model, (p.x0, p.u0), duration, dt_s=float(setup.dt_s), controller=p.controllers(),
                       airwake=wake, gusts=p.gusts(int(seed)), wind=p.wind_earth, compile=bool(setup.compile),
                       spot=task.spot,
                       progress=progress, name=f"{setup.label()}, seed {seed}, start {airwake_start_s:g} s")
        divergence = None
    except SimulationError as exc:
        sim = exc.result
        divergence = {"time_s": float(exc.time_s), "signal": str(exc.signal), "value": float(exc.value),
                      "message": str(exc)}
        if sim is None or len(sim) < 1:   # stopped before the first sample: nothing to record
            raise
    t = sim.t
    motion = p.trajectory.ship_motion
    pe = np.column_stack([sim["x"], sim["y"], sim["z"]])
    origin = np.asarray(motion.position)[None, :] + np.asarray(motion.velocity)[None, :] * (t[:, None] - motion.t0)
    pos_ship = (pe - origin) @ np.asarray(motion.T_si, float)
    psi_ship = np.asarray(sim["psi"], float) - float(motion.heading)
    names = list(sim.command_names)
    stick = {}
    for j, ax in enumerate(STICK_AXES):
        v = np.asarray(sim.pilot[:, j], float).copy()
        if f"pilot.{ax}" in names:
            v = v + sim.commands[:, names.index(f"pilot.{ax}")]
        stick[ax] = v
    ref = p.trajectory.evaluate(t, "ship")
    metrics = None
    try:
        metrics = run_metrics(task, t, stick, pos_ship, psi_ship, point="cg")
        track = metrics.tracking
    except HelishipError:
        track = tracking_errors(p.trajectory, t, pos_ship, psi_ship, frame="ship")
    # the hub's path against the domain (the commanded crossings are the hub's)
    hub_offset = p.trajectory.offset_body
    hub_pos = pos_ship - (p.trajectory.evaluate(t, "ship").position - task.trajectory().evaluate(t, "ship").position) \
        if hub_offset is not None else pos_ship
    crossings = _crossings_of(t, p.domain.contains(hub_pos), float(setup.dt_s))
    return TaskRun(setup=setup, seed=int(seed), airwake_start_s=float(airwake_start_s), simulation=sim, reference=ref,
                   position_ship=pos_ship, heading_ship=psi_ship, pilot_stick=stick, tracking=track, metrics=metrics,
                   crossings=crossings, commanded_crossings=p.commanded_crossings, diverged=divergence is not None,
                   divergence=divergence, wall_time_s=time.perf_counter() - t_wall)
