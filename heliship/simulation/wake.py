"""The ship airwake in the simulation loop (seed sec. 2.4), and the ship-hover starting point.

:class:`AirwakeInLoop` places an :class:`~heliship.airwake.field.AirwakeField` on the ship
(:class:`~heliship.airwake.penetration.ShipMotion`, default the seed's stationary LHA) and
gives the simulator, at the start of every step, the air velocity at every aerodynamic point of
the model through :class:`~heliship.airwake.penetration.AirwakePenetration` (every blade
element at its azimuth station and radius, fuselage, stabilator, fin, tail rotor). Three
cases, as in the seed:

``"time-varying"``
    the record played from ``start_s`` (record time at simulation time 0; the seed averages
    runs starting at 0, 8, 16, 24, 32 s), looped past its end with the field's 5 s
    sinusoidal cross-fade (seed Fig. 2.6);
``"steady"``
    the time average of the record at every grid point;
``"frozen"``
    the record's snapshot at ``start_s``, held.

The velocities are sampled at the points' positions at the start of each step and held over
the step in earth axes (the simulator turns them into body axes at every RK stage).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from ..errors import ConfigurationError
from ..model._casadi import ca

__all__ = ["AirwakeInLoop", "MODES", "ship_hover", "as_airwake", "FieldSampler", "synthetic_airwake"]

MODES = ("time-varying", "steady", "frozen")


@dataclass
class AirwakeInLoop:
    """An airwake field on a ship, as the simulator samples it.

    Parameters
    ----------
    field : AirwakeField or str or Path
        The field, or a NetCDF file in the :mod:`heliship.airwake.field` format.
    mode : {"time-varying", "steady", "frozen"}
    start_s : float
        Record time at simulation time 0 (time-varying), or the snapshot time (frozen) [s].
    ship_motion : ShipMotion, optional
        Default: stationary ship at the earth origin heading north (seed sec. 4.1).
    outside : {"flag", "raise"}
        Points outside the grid get the free stream and are counted in the result
        (``airwake_outside``), or stop the run.
    """

    field: object
    mode: str = "time-varying"
    start_s: float = 0.0
    ship_motion: object = None
    outside: str = "flag"
    _derived: dict = field(default_factory=dict, repr=False)

    def __post_init__(self):
        from ..airwake.field import AirwakeField
        from ..airwake.penetration import ShipMotion

        if isinstance(self.field, (str, Path)):
            self.field = AirwakeField.from_netcdf(self.field)
        if not isinstance(self.field, AirwakeField):
            raise ConfigurationError(f"airwake field must be an AirwakeField or a NetCDF path, got {type(self.field).__name__}")
        if self.mode not in MODES:
            raise ConfigurationError(f"airwake mode must be one of {list(MODES)}, got {self.mode!r}")
        try:
            s = float(self.start_s)
        except (TypeError, ValueError):
            s = float("nan")
        if not (np.isfinite(s) and s >= self.field.grid["t"][0]):
            raise ConfigurationError(f"airwake start_s must be a finite time >= the record start "
                                     f"({self.field.grid['t'][0]:g} s), got {self.start_s!r}")
        self.start_s = s
        if self.ship_motion is None:
            self.ship_motion = ShipMotion()
        if not isinstance(self.ship_motion, ShipMotion):
            raise ConfigurationError(f"ship_motion must be a ShipMotion, got {type(self.ship_motion).__name__}")
        if self.outside not in ("flag", "raise"):
            raise ConfigurationError(f"airwake outside must be 'flag' or 'raise', got {self.outside!r}")

    def with_start(self, start_s):
        """The same airwake started at another record time (for batches)."""
        keep = {k: v for k, v in self._derived.items() if k[0] == "sampler" and self.mode == "time-varying"}
        return replace(self, start_s=start_s, _derived=keep)  # the record's sampler is shared

    def sampler(self, backend="numpy"):
        """The :class:`FieldSampler` of the effective field (built once: it copies the record)."""
        key = ("sampler", backend, self.mode, self.start_s if self.mode == "frozen" else None)
        if key not in self._derived:
            self._derived[key] = FieldSampler(self.effective_field(), backend=backend)
        return self._derived[key]

    def effective_field(self):
        """The field the simulator samples (the record, its time mean, or a snapshot)."""
        if self.mode == "time-varying":
            return self.field
        key = (self.mode, self.start_s if self.mode == "frozen" else None)
        if key not in self._derived:
            from ..airwake.field import AirwakeField

            g = self.field.grid
            if self.mode == "steady":
                data = self.field.time_mean()
            else:
                X, Y, Z = np.meshgrid(g["x"], g["y"], g["z"], indexing="ij")
                pts = np.column_stack([X.ravel(), Y.ravel(), Z.ravel()])
                data = self.field.velocity(pts, self.start_s).reshape(X.shape + (3,))
            cf = self.field.crossfade
            t = np.array([0.0, 2.0 * cf])
            u, v, w = (np.broadcast_to(data[..., k], (2,) + data.shape[:3]) for k in range(3))
            self._derived[key] = AirwakeField.from_arrays(
                g["x"], g["y"], g["z"], t, u, v, w, wod_deg=self.field.wod_deg, wind_speed=self.field.wind_speed,
                source=f"{self.mode} of {self.field.dataset.attrs.get('source', '')}", crossfade=cf,
                fade=self.field.fade, outside=self.field.outside)
        return self._derived[key]

    def lookup(self):
        """The in-step look-up (:class:`heliship.simulation.step.AirwakeLookup`) of the effective field."""
        from .step import AirwakeLookup

        key = ("lookup", self.mode, self.start_s if self.mode == "frozen" else None)
        if key not in self._derived:
            self._derived[key] = AirwakeLookup(self.effective_field(), time_varying=self.mode == "time-varying")
        return self._derived[key]

    def penetration(self, model, wind):
        """The :class:`AirwakePenetration` for ``model`` with the model's steady ``wind`` [ft/s, earth]."""
        from ..airwake.penetration import AirwakePenetration

        return AirwakePenetration(model, self.effective_field(), self.ship_motion, wind, outside=self.outside)

    def record_time(self, t):
        """Field time at simulation time ``t``."""
        return self.start_s + t if self.mode == "time-varying" else 0.0

    def steady_wind(self):
        """The far-field wind of the field on this ship [ft/s, earth axes]."""
        return self.ship_motion.steady_wind(self.field)

    def describe(self):
        return (f"{self.mode} airwake, WOD {self.field.wod_deg:g} deg, {self.field.wind_speed:g} ft/s, "
                f"start {self.start_s:g} s")


def as_airwake(airwake):
    """Normalise the ``airwake`` argument (None, AirwakeInLoop, AirwakeField or a NetCDF path)."""
    if airwake is None or isinstance(airwake, AirwakeInLoop):
        return airwake
    return AirwakeInLoop(airwake)


def ship_hover(model, wod_deg=0.0, wind_kt=30.0, *, spot="spot_8", above_deck=None, ship=None,
               ship_motion=None, field=None, wind="free_stream", **trim_kwargs):
    """Trim hovering over a landing spot of a stationary ship, placed with its rotor hub over the spot.

    The aircraft holds the ship's heading with zero velocity over the ground, at the altitude of
    the rotor hub (deck height plus the spot's hover height, seed Table 4.1: 80 ft = 17 ft above
    the deck of spot 8). The air it trims in:

    * ``wind="free_stream"`` (default): the relative wind from ``wod_deg`` (positive from
      starboard) at ``wind_kt``; with ``field`` (AirwakeField or AirwakeInLoop) the WOD and speed
      of the airwake record, so the trim's wind is exactly its far-field wind;
    * ``wind="local"`` (needs ``field``): the record's time-mean air velocity averaged over the
      rotor disc at the spot (the kinematic gust of
      :meth:`~heliship.airwake.penetration.AirwakePenetration.equivalent_cg_gust` of the steady
      field), vertical component included: the trim a pilot settles into over the spot.

    The sideslip and climb of the trim are iterated until the ground velocity is zero
    (< 1e-7 ft/s). Returns the :class:`TrimResult` with the earth position ``x y z`` replaced.
    """
    from ..airwake.field import free_stream_velocity
    from ..airwake.penetration import ShipMotion, position_over
    from ..airwake.ship import load_ship
    from ..model.assembly import KT
    from ..model.rigid_body import rotation_earth_from_body
    from ..trim import trim

    if wind not in ("free_stream", "local"):
        raise ConfigurationError(f"wind must be 'free_stream' or 'local', got {wind!r}")
    ship = ship or load_ship("lha")
    loop = field if isinstance(field, AirwakeInLoop) else (AirwakeInLoop(field) if field is not None else None)
    if loop is not None:
        ship_motion = ship_motion or loop.ship_motion
        wod_deg, wind_kt = loop.field.wod_deg, loop.field.wind_speed / KT
    elif wind == "local":
        raise ConfigurationError("ship_hover: wind='local' needs the airwake field")
    motion = ship_motion or ShipMotion()
    if np.linalg.norm(motion.velocity) > 0:
        raise ConfigurationError("ship_hover: the ship must be stationary (the seed's case)")
    pt = ship.spot_position(spot, above_deck)
    wind_e = motion.air_velocity_earth(free_stream_velocity(wod_deg, wind_kt * KT))
    heading = motion.heading
    alt = -motion.to_earth(pt[None, :], 0.0)[0][2]
    steady = AirwakeInLoop(loop.field, mode="steady", ship_motion=motion) if wind == "local" else None
    tr, x, beta = None, None, None
    for it in range(12):
        vh = math.hypot(wind_e[0], wind_e[1])
        chi_w = math.atan2(-wind_e[1], -wind_e[0])  # direction of the air-relative velocity
        if beta is None:
            beta = math.degrees(math.atan2(math.sin(chi_w - heading), math.cos(chi_w - heading)))
        tr = trim(model, speed_kt=vh / KT, climb_fpm=60.0 * float(wind_e[2]), lateral="sideslip",
                  lateral_value_deg=beta, altitude_ft=float(alt), wind_kt=tuple(wind_e / KT),
                  heading_deg=math.degrees(heading), initial=tr, **trim_kwargs)
        x = position_over(model, tr.x, pt, motion, 0.0, reference="hub")
        alt = -x[-1]
        i = model.state_names.index("phi")
        T_eb = np.asarray(ca.DM(rotation_earth_from_body(*x[i:i + 3])))
        v_ground = T_eb @ x[:3]
        dchi = math.atan2(math.sin(chi_w - tr.chi_rad), math.cos(chi_w - tr.chi_rad))
        new_wind = wind_e
        if steady is not None:
            pen = steady.penetration(model, np.zeros(3))
            new_wind = T_eb @ pen.equivalent_cg_gust(x, 0.0).gust[:3]
        if np.linalg.norm(v_ground) < 1e-7 and abs(dchi) < 1e-10 and np.linalg.norm(new_wind - wind_e) < 1e-7:
            break
        beta += math.degrees(dchi)
        wind_e = new_wind
    return replace(tr, x=x)


class FieldSampler:
    """Fast look-up of an :class:`~heliship.airwake.field.AirwakeField` at a few dozen points per step.

    The same interpolation as :meth:`AirwakeField.sample` (trilinear in space, linear in record
    time, the record looped past its end with the field's cross-fade, seed Fig. 2.6; points
    outside the grid get the free stream and are flagged), written for the simulation loop:
    one gather of the 8 corners of every point in at most four time slabs, no per-call
    validation. Tests check it against :meth:`AirwakeField.sample` to rounding.

    ``backend``: ``"numpy"``, ``"c"`` (the same look-up compiled,
    :mod:`heliship.simulation.wake_kernel`; equal to the numpy path to rounding, about 50 times
    faster) or ``"auto"`` (C where a compiler is found, else numpy).
    """

    def __init__(self, field, backend="numpy"):
        if backend not in ("numpy", "c", "auto"):
            raise ConfigurationError(f"FieldSampler backend must be 'numpy', 'c' or 'auto', got {backend!r}")
        g = field.grid
        self.field = field
        ds = field.dataset
        self._data = np.ascontiguousarray(np.stack([np.asarray(ds[c].transpose("t", "x", "y", "z").values, float)
                                                    for c in ("u", "v", "w")], axis=-1))   # (nt, nx, ny, nz, 3)
        self._flat = self._data.reshape(-1, 3)
        self._origin = np.array([g["x"][0], g["y"][0], g["z"][0]])
        self._step = np.array([g["x"][1] - g["x"][0], g["y"][1] - g["y"][0], g["z"][1] - g["z"][0]])
        self._shape = np.array([g["x"].size, g["y"].size, g["z"].size])
        self._t0, self._dt, self._nt = g["t"][0], g["t"][1] - g["t"][0], g["t"].size
        nx, ny, nz = (int(v) for v in self._shape)
        self._slab = nx * ny * nz
        self._corners = np.array([i * ny * nz + j * nz + k for i in (0, 1) for j in (0, 1) for k in (0, 1)])
        self._bx, self._by, self._bz = (np.array([(c >> s_) & 1 for c in range(8)]) for s_ in (2, 1, 0))
        self._strides = np.array([ny * nz, nz, 1], dtype=np.int64)
        self._inv_step = 1.0 / self._step
        self._hi_f = (self._shape - 1) + 1e-9
        self._hi_i = self._shape - 2
        self._mean = None
        self.free_stream = np.asarray(field.free_stream, float)
        self.crossfade, self.duration, self.fade = field.crossfade, field.duration, field.fade
        self._kernel = None
        if backend != "numpy":
            from .wake_kernel import Kernel, load

            fn = load()
            if fn is None and backend == "c":
                raise ConfigurationError("FieldSampler backend 'c': the look-up kernel could not be compiled "
                                         "(no C compiler, or the build failed)")
            self._kernel = None if fn is None else Kernel(fn, self)
        self.backend = "numpy" if self._kernel is None else "c"

    def _time_weights(self, t):
        """[(first flat row of a time slab, weight)] and the weight of the time mean (equal-power fade)."""
        tau = float(t) - self._t0
        f, d = self.crossfade, self.duration
        if tau <= d - f:
            terms = [(max(tau, 0.0), 1.0)]
        else:
            m = math.fmod(tau - (d - f), d - f)
            if m >= f:
                terms = [(m, 1.0)]
            else:
                s = 0.5 * math.pi * m / f
                if self.fade == "sum_to_one":
                    terms = [(d - f + m, math.cos(s) ** 2), (m, math.sin(s) ** 2)]
                else:
                    terms = [(d - f + m, math.cos(s)), (m, math.sin(s)),
                             (None, math.cos(s) ** 2 + math.sin(s) ** 2 - math.cos(s) - math.sin(s))]
        rows, mean_w = [], 0.0
        for tt, w in terms:
            if tt is None:
                mean_w = w
                continue
            fi = tt / self._dt
            i = min(max(int(math.floor(fi)), 0), self._nt - 2)
            a = min(max(fi - i, 0.0), 1.0)
            rows.append((i * self._slab, w * (1.0 - a)))
            if a > 0.0:
                rows.append(((i + 1) * self._slab, w * a))
        return rows, mean_w

    def __call__(self, points, t):
        """``(velocity (n, 3) [ft/s, ship axes, relative to the ship], outside (n,) bool)``."""
        if self._kernel is not None:
            rows, mean_w = self._time_weights(t)
            return self._kernel(points, rows, mean_w)
        p = np.asarray(points, float)
        fr = (p - self._origin) * self._inv_step
        outside = np.any((fr < -1e-9) | (fr > self._hi_f), axis=1)
        i = np.minimum(np.maximum(fr.astype(np.int64), 0), self._hi_i)  # floor for the points inside
        a = fr - i
        A = np.stack([1.0 - a, a])                                        # (2, n, 3)
        w = A[self._bx, :, 0] * A[self._by, :, 1] * A[self._bz, :, 2]     # (8, n) trilinear weights
        cells = (i @ self._strides)[None, :] + self._corners[:, None]     # (8, n)
        rows, mean_w = self._time_weights(t)
        starts = np.array([r for r, _ in rows], dtype=np.int64)
        wts = np.array([wt for _, wt in rows])
        vals = self._flat[starts[:, None, None] + cells[None]]            # (m, 8, n, 3)
        vel = np.einsum("m,kn,mknc->nc", wts, w, vals)
        if mean_w:
            if self._mean is None:
                self._mean = self._data.mean(axis=0).reshape(-1, 3)
            vel += mean_w * np.einsum("kn,knc->nc", w, self._mean[cells])
        if outside.any():
            vel[outside] = self.free_stream if self.field.outside == "free_stream" else np.nan
        return vel, outside


def synthetic_airwake(wod_deg=30.0, *, level="seed_hover", dt_s=0.01, grid="default", seed=0, duration=None,
                      **kwargs):
    """The calibrated synthetic LHA airwake (:func:`heliship.airwake.generator.generate_airwake`) at a chosen level.

    The generator is calibrated to the shapes of the Table 5.1 PSDs read as ``|H|^2`` (heliship's
    unit-PSD convention), which gives 17-26 ft/s rms at 0 deg and 110-230 ft/s at 30 deg WOD in a
    50.6 ft/s wind; the seed does not give their absolute level (``models/airwake/README.md``).
    ``level`` picks the turbulence level (:mod:`heliship.airwake.level`); the mean flow is kept:

    * ``"seed_hover"`` (default): the level at which heliship's hover over spot 8 shows the angular
      rates and pilot inputs of the seed's hover in its CFD airwake (seed Figs. 5.23-5.27;
      ``models/airwake/level.toml``, fitted by ``heliship design airwake_level``);
    * ``"unit_variance"``: the seed's "variance one" reading of its filters at the step
      ``dt_s``: every turbulence sigma times ``sqrt(dt_s / pi)`` (0.056 at 0.01 s), 5.0 times
      ``"seed_hover"``;
    * ``"unit_psd"``: as calibrated;
    * a number: that factor on every sigma.

    Other arguments go to ``generate_airwake``.
    """
    from types import MappingProxyType

    from ..airwake.generator import generate_airwake, load_synthetic_model
    from ..airwake.level import level_factor

    k = level_factor(level, dt_s)
    model = load_synthetic_model()
    cases = {w: replace(c, sigma=MappingProxyType({n: k * v for n, v in c.sigma.items()})) for w, c in model.cases.items()}
    scaled = replace(model, cases=MappingProxyType(cases))
    f = generate_airwake(wod_deg, grid=grid, seed=seed, duration=duration, model=scaled, **kwargs)
    f.dataset.attrs["source"] = f"{f.dataset.attrs.get('source', '')}; turbulence level {level!r} (sigma x {k:.4g})"
    return f
