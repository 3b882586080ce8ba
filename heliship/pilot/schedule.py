"""The scheduled OCM pilot: designs every 10 kt, linear interpolation in airspeed, NetCDF files.

:func:`design_pilot` tunes the pilot of each axis at each tabulated airspeed to the crossovers
of a preset; :class:`ScheduledPilot` holds the pilot matrices ``(Ac, Bc, Cc, Dc)`` per axis and
speed and interpolates them linearly in airspeed (seed eqs. 3.7-3.8).

The interpolation is meaningful because every tabulated pilot is realised in the same state
basis: the pilot's state is the estimate of the named design-plant states (vehicle states,
positions and their integrals, the SAS states of one fixed realisation of the speed-independent
SAS, the gust-filter states) followed by its own chain (commanded control, neuromotor lag,
Pade states), so state ``k`` means the same physical quantity at 30 and at 40 kt. A minimal or
balanced realisation would not: its basis changes from speed to speed, and interpolating its
matrices gives a system unrelated to either neighbour.
"""

from __future__ import annotations

import json
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from ..errors import ConfigurationError, ModelDataError
from .parameters import CHANNEL_INPUT, OCMParameters, load_parameters, load_preset
from .plant import AXES, pilot_plant
from .tuning import CrossoverError, tune

FORMAT_VERSION = "heliship-pilot/1"
STRUCTURES = {"decoupled": ("lon", "lat", "vert"), "coupled": ("coupled",)}
DEFAULT_SPEEDS = tuple(float(v) for v in range(0, 141, 10))


@dataclass(repr=False)
class AxisSchedule:
    """Pilot matrices of one axis at every tabulated speed (arrays with a leading speed axis)."""

    axis: str
    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    state_names: tuple
    observation_names: tuple
    input_names: tuple

    def __repr__(self):
        return (f"<AxisSchedule {self.axis}: {self.A.shape[0]} speeds, {self.A.shape[1]} states, "
                f"{len(self.observation_names)} observations -> {self.input_names}>")


@dataclass(repr=False)
class ScheduledPilot:
    """OCM pilots tabulated in airspeed.

    Attributes
    ----------
    speeds_kt : numpy.ndarray
    axes : dict
        Axis name -> :class:`AxisSchedule`.
    table : pandas.DataFrame
        One row per speed and channel: ``speed_kt channel target_rad_s crossover_rad_s
        phase_margin_deg gain_margin_db bandwidth_rad_s slope_db_per_decade weight
        tuning_iterations fixed_point_iterations cost``.
    trim : pandas.DataFrame
        Trim stick [%] and attitudes [rad] per speed (``delta_lat ... delta_ped phi theta``).
    preset : str
    parameters : OCMParameters
    structure : {"decoupled", "coupled"}
    vehicle : {"rigid", "rotor"}
        The internal model of the aircraft the pilot was designed on.
    designs : list of dict or None
        Per speed, axis -> :class:`~heliship.pilot.tuning.TunedDesign` (not kept in files).
    """

    speeds_kt: np.ndarray
    axes: dict
    table: pd.DataFrame
    trim: pd.DataFrame
    preset: str
    parameters: OCMParameters
    structure: str = "decoupled"
    sas: str = "baseline"
    vehicle: str = "rigid"
    designs: list | None = None
    elapsed_s: float = float("nan")
    unmet: list = field(default_factory=list)
    attrs: dict = field(default_factory=dict)

    def __repr__(self):
        t = self.table
        met = t[t.met] if "met" in t else t
        err = float(np.max(np.abs(met.crossover_rad_s - met.target_rad_s))) if len(met) else float("nan")
        n_unmet = int((~t.met).sum()) if "met" in t else 0
        return (f"<ScheduledPilot preset {self.preset!r} ({self.structure}, {self.vehicle} vehicle), {len(self.speeds_kt)} speeds "
                f"{self.speeds_kt.min():g}-{self.speeds_kt.max():g} kt, axes {tuple(self.axes)}; largest "
                f"crossover error {err:.1e} rad/s where met, {n_unmet} channel-speeds not met; phase margins {t.phase_margin_deg.min():.1f}-"
                f"{t.phase_margin_deg.max():.1f} deg>")

    def crossover_table(self):
        """The crossover table (alias of :attr:`table`)."""
        return self.table

    def at(self, speed_kt, axis):
        """The pilot of ``axis`` at ``speed_kt`` (interpolated, seed eq. 3.8) as a StateSpace."""
        import control as ct

        from ..linear.schedule import interpolation_weights

        sch = self._axis(axis)
        i, j, w = interpolation_weights(self.speeds_kt, speed_kt)
        mats = [(1 - w) * getattr(sch, k)[i] + w * getattr(sch, k)[j] for k in "ABCD"]
        return ct.ss(*mats, states=list(sch.state_names), inputs=list(sch.observation_names),
                     outputs=list(sch.input_names), name=f"ocm_{axis}_{float(speed_kt):g}kt".replace(".", "p"))

    def trim_at(self, speed_kt):
        """Trim stick [%] and attitudes [rad] interpolated at ``speed_kt``."""
        from ..linear.schedule import interpolation_weights

        i, j, w = interpolation_weights(self.speeds_kt, speed_kt)
        return ((1 - w) * self.trim.iloc[i] + w * self.trim.iloc[j]).to_dict()

    def _axis(self, axis):
        if axis not in self.axes:
            raise ConfigurationError(f"axis {axis!r} is not in this pilot; axes {tuple(self.axes)}")
        return self.axes[axis]

    def write(self, path):
        """Write to NetCDF (``.nc``); returns the path."""
        return write_pilot(self, path)


def _targets(preset, targets):
    if targets is not None:
        bad = [c for c in targets if c not in CHANNEL_INPUT]
        if bad:
            raise ConfigurationError(f"unknown channel(s) {bad} in targets; channels {tuple(CHANNEL_INPUT)}")
        return dict(targets)
    return load_preset(preset)


def _tune_warm_then_cold(plant, targets, tol, r0):
    """Tune from the previous speed's weights; if that fails, once more from the eq. 3.5-3.6
    guess (near a resonance the two starts can end on different sides of it)."""
    try:
        return tune(plant, targets, tol=tol, r0=r0)
    except CrossoverError as warm:
        if r0 is None:
            raise
        try:
            return tune(plant, targets, tol=tol)
        except CrossoverError as cold:
            def miss(e):
                # fewest channels off target first, then the smallest error
                b = e.best
                if b is None:
                    return (len(plant.channels) + 1, float("inf"))
                off = sum(not abs(b.crossovers[c].omega_c - b.targets[c]) < 1e-3 for c in b.crossovers)
                return (off, b.error())

            raise (cold if miss(cold) <= miss(warm) else warm) from None


def design_pilot(linear, preset="jship", *, speeds_kt=None, structure="decoupled", parameters=None,
                 sas="baseline", targets=None, tol=1e-6, strict=True, progress=None, vehicle="rigid"):
    """Tune the OCM pilot at each airspeed to a preset's crossovers.

    Parameters
    ----------
    linear : LinearTable
        Linear models across airspeed (``heliship.linear_table(model, reduction="9")``; a full
        table works too, it is residualised). Speeds outside it are refused.
    preset : {"jship", "relaxed", "normal", "tight"}
        Crossover targets (``models/pilot/presets.toml``); or give ``targets``.
    speeds_kt : sequence, optional
        Design speeds [kt] (default every 10 kt from 0 to 140).
    structure : {"decoupled", "coupled"}
        Three decoupled axes (seed) or one coupled 9-state design with all four controls.
    parameters : OCMParameters, optional
    sas : "baseline", None or StateSpace
        The SAS flown (see :func:`~heliship.pilot.plant.pilot_plant`).
    targets : dict, optional
        Channel -> crossover [rad/s] (overrides ``preset``).
    tol : float
        Crossover tolerance [rad/s].
    strict : bool
        Raise :class:`~heliship.pilot.tuning.CrossoverError` when a target cannot be met
        (default). With ``False`` the nearest design found is kept and flagged in the table
        (``met`` False) and in :attr:`ScheduledPilot.unmet`.
    progress : callable, optional
        Called with a one-line message after each speed.
    vehicle : {"rigid", "rotor"}
        The pilot's internal model of the aircraft (:func:`~heliship.pilot.plant.pilot_plant`):
        the 9-state rigid body (default) or with the rotor and inflow states (a full table).
    """
    if structure not in STRUCTURES:
        raise ConfigurationError(f"structure must be one of {tuple(STRUCTURES)}, got {structure!r}")
    tg = _targets(preset, targets)
    params = parameters if parameters is not None else load_parameters()
    speeds = np.asarray(DEFAULT_SPEEDS if speeds_kt is None else speeds_kt, float)
    if speeds.ndim != 1 or speeds.size == 0 or np.any(np.diff(speeds) <= 0):
        raise ConfigurationError("speeds_kt must be a strictly increasing list of airspeeds [kt]")
    if not hasattr(linear, "speeds_kt") or not hasattr(linear, "at"):
        raise ConfigurationError("design_pilot needs a LinearTable (heliship.linear_table(model, reduction='9')); "
                                 "for one linear model use pilot_plant and tune")
    tab = np.asarray(linear.speeds_kt, float)
    out = speeds[(speeds < tab.min() - 1e-9) | (speeds > tab.max() + 1e-9)]
    if out.size:
        from ..errors import FlightConditionError

        raise FlightConditionError(f"speeds_kt {out.tolist()} outside the linear-model table "
                                   f"[{tab.min():g}, {tab.max():g}] kt")
    axes = STRUCTURES[structure]
    for ax in axes:
        missing = [c for c in AXES[ax]["channels"] if c not in tg]
        if missing:
            raise ConfigurationError(f"no target crossover for channel(s) {missing}")
    t0 = time.perf_counter()
    designs, rows, trim_rows, unmet = [], [], [], []
    prev = {}
    for v in speeds:
        point = {}
        for ax in axes:
            p = pilot_plant(linear, ax, speed_kt=float(v), parameters=params, sas=sas, vehicle=vehicle)
            try:
                td = _tune_warm_then_cold(p, tg, tol, prev.get(ax))
            except CrossoverError as exc:
                if strict or exc.best is None:   # no design at all to keep
                    raise
                td = exc.best
                td.met = False
                unmet.append(str(exc))
            if td.met:
                prev[ax] = td.design.r
            point[ax] = td
            for j, ch in enumerate(p.channels):
                cx = td.crossovers[ch]
                rows.append({"speed_kt": float(v), "channel": ch, "axis": ax, "target_rad_s": tg[ch],
                             "crossover_rad_s": cx.omega_c, "phase_margin_deg": cx.phase_margin_deg,
                             "gain_margin_db": cx.gain_margin_db, "bandwidth_rad_s": cx.bandwidth,
                             "slope_db_per_decade": cx.slope_db_per_decade, "weight": float(td.design.r[j]),
                             "tuning_iterations": td.iterations,
                             "fixed_point_iterations": td.design.iterations, "cost": td.design.cost,
                             "met": bool(abs(cx.omega_c - tg[ch]) < max(tol, 1e-3))})
        op = p.operating_point
        names = list(op.get("state_names", ()))
        x = np.asarray(op.get("x", ()), float)
        u = np.asarray(op.get("u", np.full(4, np.nan)), float)
        inames = list(op.get("input_names", CHANNEL_INPUT.values()))
        trim_rows.append({**{k: float(u[inames.index(k)]) for k in CHANNEL_INPUT.values()},
                          "phi": x[names.index("phi")] if "phi" in names else 0.0,
                          "theta": x[names.index("theta")] if "theta" in names else 0.0})
        designs.append(point)
        if progress:
            worst = max(td_.error() for td_ in point.values())
            progress(f"{v:5.0f} kt: {sum(td_.iterations for td_ in point.values())} tuning iterations, "
                     f"largest crossover error {worst:.1e} rad/s, {time.perf_counter() - t0:.1f} s")
    sched = {}
    for ax in axes:
        pil = [d[ax].design for d in designs]
        mats = [x.pilot_matrices() for x in pil]
        shapes = {tuple(m[0].shape) for m in mats}
        if len(shapes) != 1:
            raise ConfigurationError(f"the {ax} pilots differ in size across speeds {shapes}: cannot schedule")
        sched[ax] = AxisSchedule(axis=ax, A=np.stack([m[0] for m in mats]), B=np.stack([m[1] for m in mats]),
                                 C=np.stack([m[2] for m in mats]), D=np.stack([m[3] for m in mats]),
                                 state_names=tuple(pil[0].pilot_state_names()),
                                 observation_names=tuple(pil[0].plant.observation_names),
                                 input_names=tuple(pil[0].plant.inputs))
    return ScheduledPilot(speeds_kt=speeds, axes=sched, table=pd.DataFrame(rows),
                          trim=pd.DataFrame(trim_rows, index=pd.Index(speeds, name="speed_kt")),
                          preset=preset if targets is None else "custom", parameters=params,
                          structure=structure, sas="baseline" if isinstance(sas, str) else ("none" if sas is None else "custom"),
                          designs=designs, elapsed_s=time.perf_counter() - t0, unmet=unmet, vehicle=vehicle)


# --------------------------------------------------------------------------- files
def write_pilot(pilot, path):
    """Write a :class:`ScheduledPilot` to NetCDF: matrices per axis, crossover table, trim."""
    import xarray as xr

    path = Path(path)
    if path.suffix != ".nc":
        raise ConfigurationError(f"pilot files are NetCDF (.nc), got {path.suffix!r}")
    data, coords = {}, {"speed_kt": pilot.speeds_kt}
    for ax, s in pilot.axes.items():
        st, ob, inp = f"{ax}_state", f"{ax}_observation", f"{ax}_input"
        coords.update({st: list(s.state_names), f"{ax}_state_to": list(s.state_names), ob: list(s.observation_names),
                       inp: list(s.input_names)})
        data[f"{ax}_A"] = (("speed_kt", st, f"{ax}_state_to"), s.A)
        data[f"{ax}_B"] = (("speed_kt", st, ob), s.B)
        data[f"{ax}_C"] = (("speed_kt", inp, f"{ax}_state_to"), s.C)
        data[f"{ax}_D"] = (("speed_kt", inp, ob), s.D)
    t = pilot.table
    chans = list(dict.fromkeys(t.channel))
    coords["channel"] = chans
    units = {"target_rad_s": "rad/s", "crossover_rad_s": "rad/s", "phase_margin_deg": "deg",
             "gain_margin_db": "dB", "bandwidth_rad_s": "rad/s", "slope_db_per_decade": "dB/decade",
             "weight": "1/(%/s)^2", "tuning_iterations": "1", "fixed_point_iterations": "1", "cost": "1",
             "met": "1 if the crossover is within 1e-3 rad/s of the target"}
    for col, unit in units.items():
        arr = t.pivot(index="speed_kt", columns="channel", values=col).reindex(index=pilot.speeds_kt, columns=chans)
        data[col] = (("speed_kt", "channel"), arr.to_numpy(float), {"units": unit})
    coords["trim_signal"] = list(pilot.trim.columns)
    data["trim"] = (("speed_kt", "trim_signal"), pilot.trim.to_numpy(float),
                    {"units": "% for delta_*, rad for phi and theta"})
    ds = xr.Dataset(data, coords=coords, attrs={
        "format": FORMAT_VERSION, "preset": pilot.preset, "structure": pilot.structure, "sas": pilot.sas,
        "vehicle": pilot.vehicle,
        "parameters": json.dumps(asdict(pilot.parameters)), "axes": ",".join(pilot.axes),
        "description": ("OCM pilot per airspeed: x_dot = A x + B y, stick = C x + D y; y the perceived "
                        "variables (ft, ft/s, rad, rad/s), stick increments in %; interpolate linearly in speed")})
    ds["speed_kt"].attrs["units"] = "kt"
    ds.to_netcdf(path)
    return path


def read_pilot(path):
    """Read a pilot file written by :func:`write_pilot` (without the design objects)."""
    import xarray as xr

    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"no such pilot file: {path}")
    with xr.open_dataset(path) as ds:
        if ds.attrs.get("format") != FORMAT_VERSION:
            raise ModelDataError(f"format {ds.attrs.get('format')!r} is not {FORMAT_VERSION!r}", path=str(path))
        axes = {}
        for ax in ds.attrs["axes"].split(","):
            axes[ax] = AxisSchedule(axis=ax, A=ds[f"{ax}_A"].values, B=ds[f"{ax}_B"].values, C=ds[f"{ax}_C"].values,
                                    D=ds[f"{ax}_D"].values, state_names=tuple(str(x) for x in ds[f"{ax}_state"].values),
                                    observation_names=tuple(str(x) for x in ds[f"{ax}_observation"].values),
                                    input_names=tuple(str(x) for x in ds[f"{ax}_input"].values))
        speeds = ds["speed_kt"].values.astype(float)
        rows = []
        cols = ["target_rad_s", "crossover_rad_s", "phase_margin_deg", "gain_margin_db", "bandwidth_rad_s",
                "slope_db_per_decade", "weight", "tuning_iterations", "fixed_point_iterations", "cost", "met"]
        for i, v in enumerate(speeds):
            for j, ch in enumerate(ds["channel"].values):
                val = {c: float(ds[c].values[i, j]) for c in cols}
                if np.isfinite(val["target_rad_s"]):
                    val["met"] = bool(val["met"] > 0.5)
                    rows.append({"speed_kt": float(v), "channel": str(ch), **val})
        trim = pd.DataFrame(ds["trim"].values, columns=[str(x) for x in ds["trim_signal"].values],
                            index=pd.Index(speeds, name="speed_kt"))
        params = OCMParameters(**json.loads(ds.attrs["parameters"]))
        return ScheduledPilot(speeds_kt=speeds, axes=axes, table=pd.DataFrame(rows), trim=trim,
                              preset=ds.attrs["preset"], parameters=params, structure=ds.attrs["structure"],
                              sas=ds.attrs.get("sas", "baseline"), vehicle=ds.attrs.get("vehicle", "rigid"))
