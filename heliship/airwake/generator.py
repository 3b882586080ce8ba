"""Synthetic LHA airwake generator and kinematic equivalent gusts over a rotor disc.

The seed's PUMA2 CFD airwake (sec. 2.4) is not public, so heliship builds a synthetic one in
the same gridded format (:mod:`heliship.airwake.field`):

mean flow
    The free stream ``-V (cos WOD, sin WOD, 0)`` (ship axes) slowed by (i) a shear layer off
    the upwind deck edge, a speed deficit ``D_s exp(-h / delta(s))`` that thickens with the
    distance ``s`` travelled over the deck, ``delta = delta_0 + k_delta s`` (h = height above
    deck) and recovers past the downwind edge, and (ii) the island wake, a Gaussian deficit
    behind the island centre whose width starts at the island's width projected across the
    wind (so it depends on WOD) and spreads linearly, decaying as the width grows. The mean
    flow keeps the free-stream direction; points inside the ship (under the deck, inside the
    island) are 0.
turbulence
    Isotropic, divergence-free von Karman turbulence (energy spectrum
    ``E(k) ~ (a k)^4 / (1 + (a k)^2)^(17/6)``, ``a = 1.339 L``) synthesised by FFT from white
    noise on a periodic box aligned with the wind, rotated to ship components, scaled per
    component to ``sigma_c`` and reshaped along the wind by a per-component spectral
    correction ``G_c(omega = |k_1| V)`` (tabulated in dB: it stands for the coherent shedding
    of the island and deck edge, the resonances of the seed's Table 5.1 filters, which
    von Karman turbulence lacks). Frozen turbulence (Taylor) is convected at the free-stream
    speed: the value at box coordinate ``xi`` at time t is the pattern at ``xi - V t``. Slow
    evolution: two independent boxes are blended as ``cos(theta) A + sin(theta) B``,
    ``theta = 2 pi t / T_e``, which keeps the variance and decorrelates the convected pattern
    over ``T_e`` (default 60 s). The rms is shaped in space by an envelope
    ``a_free + a_shear S + a_wake W`` (S, W: shear-layer and wake shapes in [0, 1]) normalised
    to 1 at the calibration point (spot 8, 17 ft above deck).
coherent part
    Frozen turbulence ties the gradients over the rotor disc to the velocity it carries: at
    1 rad/s the along-wind gradient of a convected vertical gust is ``omega / V`` times the gust
    itself. The seed's Table 5.1 pitch and roll gusts (``H_q``, ``H_p``) are far below that
    (18-19 dB at 0 deg WOD, 10-11 dB at 30 deg for the frozen field calibrated in u, v, w
    alone): most of the vertical gust over the spot moves the whole disc at once, as the
    coherent shedding of the island and the deck edge does. So a fraction ``f_c(omega)`` of the
    PSD of component c (``c_coherent`` at the correction nodes in the data) is one time series
    applied to every point (times the envelope, not convected); the frozen turbulence keeps
    ``1 - f_c(omega)``. The series has the one-dimensional von Karman spectrum of the box along
    the wind and the same ``sigma_c G_c``, so the calibration of ``sigma_c`` and ``G_c`` works
    on the sum. ``f_w`` is calibrated so that the disc-fitted p and q follow Table 5.1 over
    0.4-10 rad/s; u and v are frozen only (their r is what von Karman turbulence gives).

All parameters are data in ``models/airwake/synthetic.toml`` (with their calibration notes);
the generator is deterministic for a given ``seed``.

:func:`kinematic_equivalent_gusts` turns a field into the six seed gust components at a rotor
disc; :func:`compare_to_filters` compares their PSDs with the Table 5.1 filters.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Mapping

import numpy as np
import scipy.fft

from heliship.airwake.field import AirwakeField, free_stream_velocity
from heliship.airwake.scaling import scaled_case
from heliship.airwake.ship import Ship, load_ship, models_root
from heliship.data.reader import read_toml
from heliship.errors import ConfigurationError, ModelDataError

__all__ = [
    "GridSpec",
    "SyntheticCase",
    "SyntheticModel",
    "MeanFlow",
    "KinematicGusts",
    "FilterComparison",
    "load_synthetic_model",
    "grid_preset",
    "mean_flow",
    "calibration_envelope",
    "generate_airwake",
    "disc_points",
    "kinematic_equivalent_gusts",
    "compare_to_filters",
]

_COMPONENTS = ("u", "v", "w")


# ============================================================================ data
@dataclass(frozen=True)
class GridSpec:
    """A uniform airwake grid in ship axes and its time sampling.

    Attributes
    ----------
    x0, y0, z0 : float
        First grid point [ft, ship axes]. z is down, so ``z0`` is the top of the grid
        (``z0 = deck_z - h_max``).
    spacing : float
        Grid spacing in x, y and z [ft].
    nx, ny, nz : int
        Number of points.
    dt, duration : float
        Time step and record length [s].
    """

    x0: float
    y0: float
    z0: float
    spacing: float
    nx: int
    ny: int
    nz: int
    dt: float
    duration: float

    def coords(self) -> dict[str, np.ndarray]:
        """Coordinates ``x, y, z`` [ft] and ``t`` [s]."""
        h = self.spacing
        nt = int(round(self.duration / self.dt)) + 1
        return {"x": self.x0 + h * np.arange(self.nx), "y": self.y0 + h * np.arange(self.ny),
                "z": self.z0 + h * np.arange(self.nz), "t": self.dt * np.arange(nt)}


@dataclass(frozen=True)
class SyntheticCase:
    """Calibrated turbulence parameters of one WOD case (see ``synthetic.toml``).

    Attributes
    ----------
    wod_deg, length_scale : float
        WOD [deg] and von Karman length scale L [ft].
    sigma : Mapping[str, float]
        rms of each ship component before the spectral correction, at the calibration point [ft/s].
    envelope : Mapping[str, float]
        Weights ``free``, ``shear``, ``wake`` of the rms envelope.
    correction_omega : numpy.ndarray
        Nodes of the spectral correction [rad/s].
    correction_db : Mapping[str, numpy.ndarray]
        Gain of the correction at the nodes, per component [dB of PSD].
    coherent : Mapping[str, numpy.ndarray]
        Per component, at the correction nodes, the fraction ``f_c(omega)`` of the turbulence
        PSD that is spatially coherent (the same at every point, scaled by the envelope, not
        convected); the rest is the frozen convected turbulence. Missing components: 0.
    """

    wod_deg: float
    length_scale: float
    sigma: Mapping[str, float]
    envelope: Mapping[str, float]
    correction_omega: np.ndarray
    correction_db: Mapping[str, np.ndarray]
    coherent: Mapping[str, np.ndarray] = field(default_factory=lambda: MappingProxyType({}))

    def correction_gain(self, component: str, omega) -> np.ndarray:
        """Amplitude gain ``G_c(omega)`` (held constant outside the nodes)."""
        db = np.interp(np.log(np.maximum(np.asarray(omega, float), 1e-12)), np.log(self.correction_omega),
                       self.correction_db[component])
        return 10.0 ** (db / 20.0)

    def coherent_fraction(self, component: str, omega) -> np.ndarray:
        """Coherent fraction ``f_c(omega)`` of the PSD (linear in log omega, held outside the nodes; 0 if none)."""
        omega = np.asarray(omega, float)
        if component not in self.coherent:
            return np.zeros(omega.shape)
        return np.interp(np.log(np.maximum(omega, 1e-12)), np.log(self.correction_omega), self.coherent[component])


@dataclass(frozen=True)
class SyntheticModel:
    """Contents of ``models/airwake/synthetic.toml``.

    Attributes
    ----------
    wind_speed : float
        Default relative wind speed [ft/s].
    spot, hover_height : str, float
        Calibration point: spot name and height above deck [ft].
    mean : Mapping[str, float]
        Mean-flow parameters (``shear_deficit``, ``shear_delta0``, ``shear_growth``,
        ``shear_recovery``, ``wake_deficit``, ``wake_spread``, ``wake_onset``).
    box_spacing_along, box_spacing_cross, box_cross_size, box_vertical_size : float
        Turbulence box resolution and minimum periodic sizes [ft].
    evolution_period : float
        ``T_e`` of the slow evolution [s].
    grids : Mapping[str, Mapping]
        Grid presets (``default``, ``seed``, ``smoke``).
    cases : Mapping[float, SyntheticCase]
        Calibrated cases by WOD [deg].
    path : str
    """

    wind_speed: float
    spot: str
    hover_height: float
    mean: Mapping[str, float]
    box_spacing_along: float
    box_spacing_cross: float
    box_cross_size: float
    box_vertical_size: float
    evolution_period: float
    grids: Mapping[str, Mapping]
    cases: Mapping[float, SyntheticCase]
    path: str = ""

    def case(self, wod_deg: float) -> SyntheticCase:
        """The calibrated case for ``wod_deg`` (must be one of the calibrated angles)."""
        for wod, case in self.cases.items():
            if abs(wod - float(wod_deg)) < 1e-9:
                return case
        raise ConfigurationError(
            f"no calibrated synthetic airwake for WOD {wod_deg} deg; calibrated: {sorted(self.cases)} deg")


def _num(table: Mapping, key: str, unit: str, path: str, *, positive: bool = False, nonneg: bool = False) -> float:
    node = table
    for part in key.split("."):
        if not isinstance(node, Mapping) or part not in node:
            raise ModelDataError("missing key", key=key, path=path)
        node = node[part]
    if not isinstance(node, Mapping) or "value" not in node or "unit" not in node:
        raise ModelDataError("expected a table {value, unit, source}", key=key, path=path)
    if node["unit"] != unit:
        raise ModelDataError(f"unit must be {unit!r}, got {node['unit']!r}", key=f"{key}.unit", path=path)
    v = node["value"]
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise ModelDataError(f"expected a finite number, got {v!r}", key=f"{key}.value", path=path)
    if (positive and v <= 0) or (nonneg and v < 0):
        raise ModelDataError(f"value out of range: {v!r}", key=f"{key}.value", path=path)
    return float(v)


def load_synthetic_model(path: str | Path | None = None) -> SyntheticModel:
    """Load and validate ``models/airwake/synthetic.toml``.

    Parameters
    ----------
    path : str or pathlib.Path, optional
        Alternative file; default the shipped one.

    Returns
    -------
    SyntheticModel

    Raises
    ------
    heliship.errors.ModelDataError
        Missing key, wrong unit or bad value (the message names the key).
    """
    file = Path(path) if path is not None else models_root() / "airwake" / "synthetic.toml"
    d = read_toml(file, missing="synthetic airwake file not found")
    p = str(file)
    mean = {k: _num(d, f"mean_flow.{k}", u, p, nonneg=True) for k, u in (
        ("shear_deficit", "1"), ("shear_delta0", "ft"), ("shear_growth", "1"), ("shear_recovery", "ft"),
        ("wake_deficit", "1"), ("wake_spread", "1"), ("wake_onset", "1"))}
    grids = {}
    for name, g in d.get("grid", {}).items():
        grids[name] = {k: _num(d, f"grid.{name}.{k}", u, p, positive=k in ("spacing", "dt", "duration", "nx", "ny", "nz"),
                               nonneg=False)
                       for k, u in (("spacing", "ft"), ("nx", "1"), ("ny", "1"), ("nz", "1"), ("x_offset", "ft"),
                                    ("y_offset", "ft"), ("dt", "s"), ("duration", "s"))}
    if "default" not in grids:
        raise ModelDataError("missing grid preset", key="grid.default", path=p)
    cases = {}
    for key, c in d.get("cases", {}).items():
        where = f"cases.{key}"
        wod = _num(d, f"{where}.wod", "deg", p)
        omega = np.asarray(c.get("correction", {}).get("omega", []), dtype=float)
        if omega.ndim != 1 or omega.size < 2 or np.any(np.diff(omega) <= 0) or omega[0] <= 0:
            raise ModelDataError("expected increasing positive frequencies [rad/s]", key=f"{where}.correction.omega", path=p)
        corr = {}
        for comp in _COMPONENTS:
            vals = np.asarray(c["correction"].get(f"{comp}_db", []), dtype=float)
            if vals.shape != omega.shape or not np.all(np.isfinite(vals)):
                raise ModelDataError(f"expected {omega.size} finite values [dB]", key=f"{where}.correction.{comp}_db", path=p)
            corr[comp] = vals
        coherent = {}
        for comp in _COMPONENTS:
            if f"{comp}_coherent" in c["correction"]:
                vals = np.asarray(c["correction"][f"{comp}_coherent"], dtype=float)
                if vals.shape != omega.shape or not np.all((vals >= 0.0) & (vals < 1.0)):
                    raise ModelDataError(f"expected {omega.size} fractions in [0, 1)",
                                         key=f"{where}.correction.{comp}_coherent", path=p)
                coherent[comp] = vals
        cases[wod] = SyntheticCase(
            wod_deg=wod,
            length_scale=_num(d, f"{where}.length_scale", "ft", p, positive=True),
            sigma=MappingProxyType({comp: _num(d, f"{where}.sigma_{comp}", "ft/s", p, nonneg=True) for comp in _COMPONENTS}),
            envelope=MappingProxyType({k: _num(d, f"{where}.envelope_{k}", "1", p, nonneg=True)
                                       for k in ("free", "shear", "wake")}),
            correction_omega=omega,
            correction_db=MappingProxyType(corr),
            coherent=MappingProxyType(coherent),
        )
    if not cases:
        raise ModelDataError("at least one calibrated case is required", key="cases", path=p)
    spot = d.get("calibration", {}).get("spot")
    if not isinstance(spot, str):
        raise ModelDataError("expected the spot name", key="calibration.spot", path=p)
    return SyntheticModel(
        wind_speed=_num(d, "calibration.wind_speed", "ft/s", p, positive=True),
        spot=spot,
        hover_height=_num(d, "calibration.hover_height", "ft", p, positive=True),
        mean=MappingProxyType(mean),
        box_spacing_along=_num(d, "turbulence.box_spacing_along", "ft", p, positive=True),
        box_spacing_cross=_num(d, "turbulence.box_spacing_cross", "ft", p, positive=True),
        box_cross_size=_num(d, "turbulence.box_cross_size", "ft", p, positive=True),
        box_vertical_size=_num(d, "turbulence.box_vertical_size", "ft", p, positive=True),
        evolution_period=_num(d, "turbulence.evolution_period", "s", p, positive=True),
        grids=MappingProxyType(grids),
        cases=MappingProxyType(cases),
        path=p,
    )


def grid_preset(name: str = "default", *, ship: Ship | None = None, model: SyntheticModel | None = None,
                duration: float | None = None) -> GridSpec:
    """A grid preset of ``synthetic.toml`` placed around the calibration spot.

    Parameters
    ----------
    name : {"default", "seed", "smoke"}
        ``default``: 41 x 15 x 12 at 10 ft, 40 s at 0.1 s; ``seed``: the seed's 81 x 30 x 23
        at 5 ft, 40 s at 0.1 s; ``smoke``: a small box around the disc for tests.
    ship, model : optional
        Ship and synthetic model (default LHA and the shipped file).
    duration : float, optional
        Override the record length [s].

    Returns
    -------
    GridSpec
        x from ``spot.x + x_offset``, y from ``spot.y + y_offset``, z from the deck up
        (``z0 = deck_z - (nz - 1) spacing``).
    """
    ship = ship or load_ship("lha")
    model = model or load_synthetic_model()
    if name not in model.grids:
        raise ConfigurationError(f"grid preset must be one of {sorted(model.grids)}, got {name!r}")
    g = model.grids[name]
    spot = ship.spot_position(model.spot, above_deck=0.0)
    nz = int(g["nz"])
    return GridSpec(x0=spot[0] + g["x_offset"], y0=spot[1] + g["y_offset"], z0=ship.deck_z - (nz - 1) * g["spacing"],
                    spacing=g["spacing"], nx=int(g["nx"]), ny=int(g["ny"]), nz=nz, dt=g["dt"],
                    duration=g["duration"] if duration is None else float(duration))


# ============================================================================ mean flow
@dataclass(frozen=True)
class MeanFlow:
    """Mean flow and shape functions at a set of points.

    Attributes
    ----------
    velocity : numpy.ndarray
        (n, 3) mean air velocity relative to the ship, ship axes [ft/s].
    shear : numpy.ndarray
        (n,) deck shear-layer shape S in [0, 1].
    wake : numpy.ndarray
        (n,) island-wake shape W in [0, 1].
    solid : numpy.ndarray
        (n,) bool, inside the ship (under the deck or inside the island).
    """

    velocity: np.ndarray
    shear: np.ndarray
    wake: np.ndarray
    solid: np.ndarray


def _wind_axes(wod_deg: float) -> tuple[np.ndarray, np.ndarray]:
    """Horizontal downstream unit vector d and cross-wind n (d, n, z right-handed) in ship axes."""
    a = math.radians(wod_deg)
    d = np.array([-math.cos(a), -math.sin(a)])
    return d, np.array([-d[1], d[0]])


def mean_flow(points, wod_deg: float, wind_speed: float, ship: Ship, params: Mapping[str, float]) -> MeanFlow:
    """Synthetic mean airwake at points (see the module docstring for the model).

    Parameters
    ----------
    points : array_like
        (n, 3) ship axes [ft].
    wod_deg, wind_speed : float
        WOD [deg] and relative wind speed [ft/s].
    ship : Ship
    params : Mapping
        ``SyntheticModel.mean``.

    Returns
    -------
    MeanFlow
    """
    p = np.asarray(points, dtype=float)
    d, n = _wind_axes(wod_deg)
    h = ship.deck_z - p[:, 2]  # height above deck [ft]
    (x0, x1), (y0, y1) = ship.deck_x_range, ship.deck_y_range
    # ray from the point upstream (direction -d) against the deck rectangle (slab method)
    back = -d
    with np.errstate(divide="ignore", invalid="ignore"):
        tx = np.stack([(x0 - p[:, 0]) / back[0], (x1 - p[:, 0]) / back[0]]) if back[0] != 0 else None
        ty = np.stack([(y0 - p[:, 1]) / back[1], (y1 - p[:, 1]) / back[1]]) if back[1] != 0 else None
    lo = np.full(len(p), -np.inf)
    hi = np.full(len(p), np.inf)
    for tt, coord, a, b in ((tx, p[:, 0], x0, x1), (ty, p[:, 1], y0, y1)):
        if tt is None:
            inside = (coord >= a) & (coord <= b)
            lo = np.where(inside, lo, np.inf)
            hi = np.where(inside, hi, -np.inf)
        else:
            lo = np.maximum(lo, tt.min(axis=0))
            hi = np.minimum(hi, tt.max(axis=0))
    crosses = (hi >= np.maximum(lo, 0.0)) & (hi > 0)
    s_travel = np.where(crosses, hi, 0.0)            # distance back to the upwind deck edge
    s_past = np.where(crosses, np.maximum(lo, 0.0), 0.0)  # distance past the downwind edge
    delta = params["shear_delta0"] + params["shear_growth"] * s_travel
    hpos = np.maximum(h, 0.0)
    with np.errstate(over="ignore", invalid="ignore"):
        layer = np.where(crosses, np.exp(-hpos / np.maximum(delta, 1e-6)) * np.exp(-s_past / params["shear_recovery"]), 0.0)
        shear = np.where(crosses & (delta > 0), (hpos / np.maximum(delta, 1e-6)) * np.exp(1.0 - hpos / np.maximum(delta, 1e-6)), 0.0)
    shear *= np.exp(-s_past / params["shear_recovery"])
    # island wake
    isl = ship.island
    r = p[:, :2] - isl.center
    s_w = r @ d
    n_w = r @ n
    b0 = 0.5 * isl.projected_width(wod_deg)
    b = b0 + params["wake_spread"] * np.maximum(s_w, 0.0)
    onset = 0.5 * (1.0 + np.tanh(s_w / max(params["wake_onset"] * b0, 1e-6)))
    vert = np.where(h <= isl.height_above_deck, 1.0, np.exp(-((h - isl.height_above_deck) / (0.3 * isl.height_above_deck)) ** 2))
    wake = onset * np.exp(-0.5 * (n_w / b) ** 2) * vert
    wake_def = params["wake_deficit"] * (b0 / b) * wake
    ratio = (1.0 - params["shear_deficit"] * layer) * (1.0 - wake_def)
    over_deck = (p[:, 0] >= x0) & (p[:, 0] <= x1) & (p[:, 1] >= y0) & (p[:, 1] <= y1)
    in_island = ((p[:, 0] >= isl.x_aft) & (p[:, 0] <= isl.x_forward) & (p[:, 1] >= isl.y_inboard)
                 & (p[:, 1] <= isl.y_outboard) & (h >= 0) & (h <= isl.height_above_deck))
    solid = (over_deck & (h < 0)) | in_island
    vel = ratio[:, None] * free_stream_velocity(wod_deg, wind_speed)[None, :]
    vel[solid] = 0.0
    return MeanFlow(velocity=vel, shear=np.clip(shear, 0, 1), wake=np.clip(wake, 0, 1), solid=solid)


def calibration_envelope(model: SyntheticModel, weights: Mapping[str, float], wod_deg: float, ship: Ship) -> float:
    """The turbulence rms envelope ``a_free + a_shear S + a_wake W`` at the calibration point
    (``model.spot``, ``model.hover_height`` above the deck) for ``wod_deg``, with ``weights``
    ``free``, ``shear``, ``wake``."""
    ref = ship.spot_position(model.spot, above_deck=model.hover_height)
    mf = mean_flow(ref[None, :], wod_deg, model.wind_speed, ship, model.mean)
    return float(weights["free"] + weights["shear"] * mf.shear[0] + weights["wake"] * mf.wake[0])


# ============================================================================ turbulence
def _box_shape(extent: np.ndarray, duration: float, wind_speed: float, length_scale: float,
               model: SyntheticModel) -> tuple[tuple[int, int, int], np.ndarray]:
    """Periodic box (along wind, cross wind, vertical) long enough for the record without repeats."""
    d = np.array([model.box_spacing_along, model.box_spacing_cross, model.box_spacing_cross])
    margin = 4.0 * length_scale
    sizes = (wind_speed * duration + extent[0] + margin,
             max(model.box_cross_size, extent[1] + margin),
             max(model.box_vertical_size, extent[2] + margin))
    shape = tuple(int(scipy.fft.next_fast_len(int(math.ceil(s / h)) + 1, real=True)) for s, h in zip(sizes, d))
    return shape, d


def _turbulence_box(shape, spacing, case: SyntheticCase, wod_deg: float, correction_speed: float,
                    rng: np.random.Generator) -> np.ndarray:
    """One periodic box of von Karman turbulence in ship components, shape (N1, N2, N3, 3), float32.

    Box axes: along the wind (downstream), cross wind, vertical. Each box component has unit
    variance before the per-component scaling ``sigma_c`` and correction ``G_c(|k1| V_c)``,
    ``V_c = correction_speed`` the calibration speed (the correction is a function of the
    wavenumber: constant Strouhal number, :mod:`heliship.airwake.scaling`).
    """
    n1, n2, n3 = shape
    noise = rng.standard_normal((3, n1, n2, n3), dtype=np.float32)
    spec = scipy.fft.rfftn(noise, axes=(1, 2, 3), workers=-1)
    del noise
    k1 = (2 * np.pi * scipy.fft.fftfreq(n1, spacing[0])).astype(np.float32)[:, None, None]
    k2 = (2 * np.pi * scipy.fft.fftfreq(n2, spacing[1])).astype(np.float32)[None, :, None]
    k3 = (2 * np.pi * scipy.fft.rfftfreq(n3, spacing[2])).astype(np.float32)[None, None, :]
    ksq = k1 * k1 + k2 * k2 + k3 * k3
    a = 1.339 * case.length_scale
    with np.errstate(divide="ignore", invalid="ignore"):
        ak2 = (a * a) * ksq
        amp = np.sqrt(ak2 * ak2 / (1.0 + ak2) ** (17.0 / 6.0) / np.where(ksq > 0, ksq, 1.0)).astype(np.float32)
        amp[0, 0, 0] = 0.0
        # divergence-free projection of the white vector: n - k (k.n) / k^2
        kdotn = (k1 * spec[0] + k2 * spec[1] + k3 * spec[2]) / np.where(ksq > 0, ksq, 1.0)
    for i, ki in enumerate((k1, k2, k3)):
        spec[i] -= ki * kdotn
        spec[i] *= amp
    del kdotn
    # unit variance per box component: var_i = (1/N) sum_full amp^2 (1 - k_i^2 / k^2)
    # (rfft half-axis counted twice except its first and Nyquist planes)
    w3 = np.full(k3.shape[-1], 2.0)
    w3[0] = 1.0
    if n3 % 2 == 0:
        w3[-1] = 1.0
    a2w = (amp.astype(np.float64) ** 2) * w3
    s_over_k2 = a2w / np.where(ksq > 0, ksq, 1.0)
    total_sum = a2w.sum()
    along = [np.sum(s_over_k2.sum(axis=(1, 2)) * k1[:, 0, 0] ** 2),
             np.sum(s_over_k2.sum(axis=(0, 2)) * k2[0, :, 0] ** 2),
             np.sum(s_over_k2.sum(axis=(0, 1)) * k3[0, 0, :] ** 2)]
    total = n1 * n2 * n3
    for i in range(3):
        spec[i] *= np.float32(1.0 / math.sqrt((total_sum - along[i]) / total))
    del a2w, s_over_k2, amp
    d, n = _wind_axes(wod_deg)
    out_spec = np.empty_like(spec)
    out_spec[0] = d[0] * spec[0] + n[0] * spec[1]
    out_spec[1] = d[1] * spec[0] + n[1] * spec[1]
    out_spec[2] = spec[2]
    del spec
    omega = np.abs(k1[:, 0, 0]) * correction_speed
    for i, comp in enumerate(_COMPONENTS):
        gain = case.sigma[comp] * case.correction_gain(comp, omega)
        if comp in case.coherent:
            gain = gain * np.sqrt(1.0 - case.coherent_fraction(comp, omega))
        out_spec[i] *= gain.astype(np.float32)[:, None, None]
    box = scipy.fft.irfftn(out_spec, s=shape, axes=(1, 2, 3), workers=-1).astype(np.float32)
    return np.ascontiguousarray(np.moveaxis(box, 0, -1))


def _coherent_line(n1: int, spacing: float, case: SyntheticCase, wod_deg: float, correction_speed: float,
                   rng: np.random.Generator) -> np.ndarray:
    """The coherent part's pattern on a periodic line along the wind, shape (n1, 3), ship components.

    Each wind-axis component is the one-dimensional von Karman spectrum of the box's
    turbulence along the wind (longitudinal ``(1 + (a k)^2)^(-5/6)`` for the along-wind
    component, transverse ``(1 + 8/3 (a k)^2) (1 + (a k)^2)^(-11/6)`` for the cross-wind and
    vertical ones, ``a = 1.339 L``) at unit variance; then rotated to ship components and scaled
    by ``sigma_c G_c(|k| V_c)`` as the box is, and by ``sqrt(f_c)``. Sampled at ``-V t`` it has the
    statistics of the time series the frozen turbulence gives at one point (an independent draw),
    but it is applied to every point at once.
    """
    k = (2 * np.pi * scipy.fft.rfftfreq(n1, spacing))
    ak2 = (1.339 * case.length_scale * k) ** 2
    shapes = (1.0 / (1.0 + ak2) ** (5.0 / 6.0),
              (1.0 + 8.0 / 3.0 * ak2) / (1.0 + ak2) ** (11.0 / 6.0),
              (1.0 + 8.0 / 3.0 * ak2) / (1.0 + ak2) ** (11.0 / 6.0))
    wind = []
    for psd in shapes:
        amp = np.sqrt(psd)
        amp[0] = 0.0
        spec = amp * (rng.standard_normal(k.size) + 1j * rng.standard_normal(k.size))
        line = scipy.fft.irfft(spec, n=n1)
        wind.append(line / np.std(line))
    d, n = _wind_axes(wod_deg)
    ship = [d[0] * wind[0] + n[0] * wind[1], d[1] * wind[0] + n[1] * wind[1], wind[2]]
    omega = np.abs(k) * correction_speed
    out = np.empty((n1, 3))
    for i, comp in enumerate(_COMPONENTS):
        gain = case.sigma[comp] * case.correction_gain(comp, omega) * np.sqrt(case.coherent_fraction(comp, omega))
        out[:, i] = scipy.fft.irfft(scipy.fft.rfft(ship[i]) * gain, n=n1)
    return out


def _sample_line(line: np.ndarray, f1: np.ndarray) -> np.ndarray:
    """Periodic linear interpolation of a (n1, 3) line at fractional indices ``f1`` (m,) -> (m, 3)."""
    n1 = line.shape[0]
    i1 = np.floor(f1).astype(np.int64)
    a = (f1 - i1)[:, None]
    return (1.0 - a) * line[i1 % n1] + a * line[(i1 + 1) % n1]


def _sample_boxes(boxes, f1: np.ndarray, f2: np.ndarray, f3: np.ndarray) -> list:
    """Sample periodic (N1, N2, N3, 3) boxes of one shape at fractional indices, trilinearly.

    ``f1`` (m, n): along the wind, per time and point; ``f2``, ``f3`` (n,): cross wind and
    vertical, per point. Returns, per box, the three components as (m, n) float64 arrays.

    The arithmetic is the straightforward formula's, operation by operation: for each corner
    ``(o1, o2, o3)`` in the order (0, 0, 0), (0, 0, 1), ..., (1, 1, 1) the weight
    ``(w1 w2) w3`` (``w = a`` or ``1 - a`` of the fractional part) times the corner value
    (float32, promoted), summed from zero; so the result is the same to the bit. What depends on
    the point only (the cross-wind and vertical indices and weights) is computed once, not per
    time, and the indices and weights are shared by the boxes; the components are gathered one
    by one from contiguous arrays into preallocated buffers.
    """
    n1, n2, n3 = boxes[0].shape[:3]
    f2 = np.asarray(f2, dtype=np.float64).reshape(-1)
    f3 = np.asarray(f3, dtype=np.float64).reshape(-1)
    f1 = np.broadcast_to(np.asarray(f1, dtype=np.float64), (np.shape(f1)[0], f2.size))
    comps = [[np.ascontiguousarray(b[..., c]).reshape(-1) for c in range(3)] for b in boxes]
    i2 = np.floor(f2).astype(np.int64)
    i3 = np.floor(f3).astype(np.int64)
    a2, a3 = f2 - i2, f3 - i3
    w2 = (1.0 - a2, a2)
    w3 = (1.0 - a3, a3)
    j23 = [[((i2 + o2) % n2) * n3 + (i3 + o3) % n3 for o3 in (0, 1)] for o2 in (0, 1)]
    i1 = np.floor(f1).astype(np.int64)
    a1 = f1 - i1
    r1 = i1 % n1                 # (i1 + 1) % n1 from it without a second division
    r1_next = r1 + 1
    r1_next[r1_next == n1] = 0
    out = [[np.zeros(f1.shape, dtype=np.float64) for _ in range(3)] for _ in boxes]
    idx = np.empty(f1.shape, dtype=np.int64)
    w12 = np.empty(f1.shape, dtype=np.float64)
    w = np.empty(f1.shape, dtype=np.float64)
    term = np.empty(f1.shape, dtype=np.float64)
    val = np.empty(f1.shape, dtype=np.float32)
    for o1 in (0, 1):
        j1 = (r1_next if o1 else r1) * (n2 * n3)
        w1 = a1 if o1 else 1.0 - a1
        for o2 in (0, 1):
            np.multiply(w1, w2[o2], out=w12)
            for o3 in (0, 1):
                np.multiply(w12, w3[o3], out=w)
                np.add(j1, j23[o2][o3], out=idx)
                for comp, acc in zip(comps, out):
                    for c in range(3):
                        np.take(comp[c], idx, out=val)
                        np.multiply(w, val, out=term)
                        acc[c] += term
    return out


# ============================================================================ generator
def generate_airwake(wod_deg: float = 30.0, *, grid: str | GridSpec = "default", seed: int = 0,
                     wind_speed: float | None = None, duration: float | None = None, ship: Ship | None = None,
                     model: SyntheticModel | None = None, evolve: bool = True) -> AirwakeField:
    """Generate a synthetic airwake record in the :mod:`heliship.airwake.field` format.

    Parameters
    ----------
    wod_deg : float
        WOD [deg]. A calibrated case of ``synthetic.toml`` (0 or 30 deg) at the calibration
        speed is generated as calibrated; any other wind is scaled from them
        (:func:`heliship.airwake.scaling.scaled_case`: rms with the wind speed, spectra at
        constant Strouhal number, azimuth through the mean-flow geometry).
    grid : str or GridSpec
        Grid preset name (``"default"``, ``"seed"``, ``"smoke"``) or an explicit grid.
    seed : int
        Seed of the random generator (the result is deterministic for a given seed).
    wind_speed : float, optional
        Relative wind speed [ft/s]; default the calibration speed (30 kt = 50.6343 ft/s). A
        speed within 1e-3 ft/s of it is taken as it (so 30 kt converted exactly, 50.63430 ft/s,
        gives the calibrated field).
    duration : float, optional
        Override the record length of a preset [s].
    ship, model : optional
        Ship and synthetic model (default LHA and the shipped ``synthetic.toml``).
    evolve : bool
        Blend two frozen boxes for slow evolution (default) or use one frozen box.

    Returns
    -------
    AirwakeField
        Air velocity relative to the ship (ship axes, ft/s) with ``wod_deg`` and
        ``wind_speed_ft_s`` attributes; write it with :meth:`AirwakeField.to_netcdf`.
    """
    ship = ship or load_ship("lha")
    model = model or load_synthetic_model()
    V = model.wind_speed if wind_speed is None else float(wind_speed)
    if not V > 0:
        raise ConfigurationError(f"wind_speed must be > 0 ft/s, got {V}")
    if abs(V - model.wind_speed) <= 1e-3:
        V = model.wind_speed
    case = scaled_case(model, wod_deg, V, lambda weights, wod: calibration_envelope(model, weights, wod, ship))
    spec = grid if isinstance(grid, GridSpec) else grid_preset(grid, ship=ship, model=model, duration=duration)
    c = spec.coords()
    X, Y, Z = np.meshgrid(c["x"], c["y"], c["z"], indexing="ij")
    pts = np.column_stack([X.ravel(), Y.ravel(), Z.ravel()])
    mf = mean_flow(pts, wod_deg, V, ship, model.mean)
    ref_point = ship.spot_position(model.spot, above_deck=model.hover_height)
    mref = mean_flow(ref_point[None, :], wod_deg, V, ship, model.mean)
    env_w = case.envelope
    env = env_w["free"] + env_w["shear"] * mf.shear + env_w["wake"] * mf.wake
    env_ref = env_w["free"] + env_w["shear"] * mref.shear[0] + env_w["wake"] * mref.wake[0]
    if not env_ref > 0:
        raise ModelDataError("turbulence envelope is zero at the calibration point", key=f"cases.wod_{wod_deg:g}.envelope_free",
                             path=model.path)
    scale = np.where(mf.solid, 0.0, env / env_ref)
    d, n = _wind_axes(wod_deg)
    rel = pts[:, :2] - ref_point[:2]
    xi, eta, zeta = rel @ d, rel @ n, pts[:, 2] - ref_point[2]
    extent = np.array([np.ptp(xi), np.ptp(eta), np.ptp(zeta)])
    shape, h = _box_shape(extent, c["t"][-1], V, case.length_scale, model)
    rng = np.random.default_rng(seed)
    boxes = [_turbulence_box(shape, h, case, wod_deg, model.wind_speed, rng) for _ in range(2 if evolve else 1)]
    coherent = None
    if any(np.any(np.asarray(case.coherent[comp]) > 0) for comp in case.coherent):
        line = _coherent_line(shape[0], h[0], case, wod_deg, model.wind_speed, rng)
        coherent = _sample_line(line, -V * c["t"] / h[0])      # (nt, 3)
    nt = c["t"].size
    out = np.empty((nt, pts.shape[0], 3), dtype=np.float32)
    f2 = eta / h[1]
    f3 = zeta / h[2]
    chunk = max(1, int(1_000_000 // max(pts.shape[0], 1)))
    for j0 in range(0, nt, chunk):
        t = c["t"][j0:j0 + chunk]
        f1 = (xi[None, :] - V * t[:, None]) / h[0]
        sampled = _sample_boxes(boxes, f1, f2, f3)
        if evolve:
            theta = 2 * np.pi * t / model.evolution_period
            cos, sin = np.cos(theta)[:, None], np.sin(theta)[:, None]
        for k in range(3):   # component by component: the same operations as on (m, n, 3) arrays
            turb = cos * sampled[0][k] + sin * sampled[1][k] if evolve else sampled[0][k]
            if coherent is not None:
                turb = turb + coherent[j0:j0 + chunk, k][:, None]
            out[j0:j0 + chunk, :, k] = mf.velocity[None, :, k] + scale[None, :] * turb
    out = out.reshape(nt, spec.nx, spec.ny, spec.nz, 3)
    source = (f"heliship.airwake.generator (synthetic, not CFD): seed={seed}, L={case.length_scale:g} ft, "
              f"sigma={dict(case.sigma)}, coherent={sorted(case.coherent)}, evolve={evolve}, box={shape} at "
              f"{h.tolist()} ft, model={model.path}")
    return AirwakeField.from_arrays(c["x"], c["y"], c["z"], c["t"], out[..., 0], out[..., 1], out[..., 2],
                                    wod_deg=wod_deg, wind_speed=V, ship="lha", source=source)


# ============================================================================ gusts
@dataclass(frozen=True)
class KinematicGusts:
    """Kinematic equivalent gusts over a rotor disc (seed sec. 5.2 gust vector).

    Attributes
    ----------
    t : numpy.ndarray
        Times [s].
    u, v, w : numpy.ndarray
        Disc-averaged air velocity minus the free stream, ship axes [ft/s].
    p, q, r : numpy.ndarray
        Gust angular rates [rad/s]: the rigid rotation of the air that fits the velocity
        gradients across the disc, ``p = dw/dy``, ``q = -dw/dx``, ``r = (dv/dx - du/dy) / 2``
        (so ``w ~ w0 + p y - q x``; the aircraft's aerodynamic rates are body rates minus
        these). MIL-HDBK-1797 uses ``p = dw/dy``, ``q = +dw/dx``, ``r = -dv/dx``.
    gradient : numpy.ndarray
        (nt, 3, 2): d(u, v, w)/d(x, y) over the disc [1/s].
    center : numpy.ndarray
        Disc centre in ship axes [ft].
    radius : float
        Disc radius [ft].
    n_points : int
        Number of sample points on the disc.
    wod_deg : float
    """

    t: np.ndarray
    u: np.ndarray
    v: np.ndarray
    w: np.ndarray
    p: np.ndarray
    q: np.ndarray
    r: np.ndarray
    gradient: np.ndarray
    center: np.ndarray
    radius: float
    n_points: int
    wod_deg: float

    def __getitem__(self, name: str) -> np.ndarray:
        if name not in ("u", "v", "w", "p", "q", "r"):
            raise KeyError(name)
        return getattr(self, name)


def disc_points(center, radius: float, n_points: int) -> np.ndarray:
    """Equal-area sunflower (Vogel spiral) points on a horizontal disc, ship axes [ft].

    Point k is at radius ``R sqrt((k + 1/2) / n)`` and azimuth ``k`` times the golden angle,
    so every point stands for the same area.
    """
    if n_points < 3:
        raise ConfigurationError(f"n_points must be >= 3, got {n_points}")
    k = np.arange(n_points)
    rr = radius * np.sqrt((k + 0.5) / n_points)
    th = k * np.pi * (3.0 - math.sqrt(5.0))
    c = np.asarray(center, dtype=float)
    return np.column_stack([c[0] + rr * np.cos(th), c[1] + rr * np.sin(th), np.full(n_points, c[2])])


def kinematic_equivalent_gusts(field: AirwakeField, center_ship, t, radius: float = 26.83,
                               n_points: int = 128) -> KinematicGusts:
    """Disc-averaged gust velocities and gradient-based gust rates at a rotor disc.

    Parameters
    ----------
    field : AirwakeField
    center_ship : array_like
        Disc centre (hub) in ship axes [ft], e.g. ``ship.spot_position("spot_8", 17.0)``.
    t : array_like
        Times [s] (past the record the field's cross-faded loop is used).
    radius : float
        Disc radius [ft] (UH-60A: 26.83 ft).
    n_points : int
        Points of the sunflower pattern on the disc.

    Returns
    -------
    KinematicGusts
        u, v, w: least-squares plane fit value at the centre (= the disc average for the
        equal-area points) minus the free stream; p, q, r from the fitted gradients.
    """
    times = np.atleast_1d(np.asarray(t, dtype=float))
    c = np.asarray(center_ship, dtype=float)
    pts = disc_points(c, radius, n_points)
    design = np.column_stack([np.ones(n_points), pts[:, 0] - c[0], pts[:, 1] - c[1]])
    pinv = np.linalg.pinv(design)
    vel = np.stack([field.velocity(pts, tk) for tk in times])       # (nt, n, 3)
    coef = np.einsum("kn,tnc->tck", pinv, vel)                        # (nt, comp, [0, d/dx, d/dy])
    mean = coef[:, :, 0] - field.free_stream[None, :]
    grad = coef[:, :, 1:]
    return KinematicGusts(t=times, u=mean[:, 0], v=mean[:, 1], w=mean[:, 2],
                          p=grad[:, 2, 1], q=-grad[:, 2, 0], r=0.5 * (grad[:, 1, 0] - grad[:, 0, 1]),
                          gradient=grad, center=c, radius=float(radius), n_points=int(n_points),
                          wod_deg=field.wod_deg)


@dataclass(frozen=True)
class FilterComparison:
    """PSDs of kinematic gusts against the Table 5.1 filters.

    Attributes
    ----------
    omega : numpy.ndarray
        Frequencies in the band [rad/s].
    psd, target, error_db : Mapping[str, numpy.ndarray]
        Measured one-sided PSD, filter PSD ``|H(j omega)|^2`` [unit^2/(rad/s)] and
        ``10 log10(psd / target)`` per component.
    max_abs_db, rms_db, mean_db : Mapping[str, float]
        Largest absolute, rms and mean dB error per component over the band.
    band : tuple of float
    wod_deg : float
    """

    omega: np.ndarray
    psd: Mapping[str, np.ndarray]
    target: Mapping[str, np.ndarray]
    error_db: Mapping[str, np.ndarray]
    max_abs_db: Mapping[str, float]
    rms_db: Mapping[str, float]
    mean_db: Mapping[str, float]
    band: tuple
    wod_deg: float


def compare_to_filters(gusts: KinematicGusts, components=("u", "v", "w"), band=(0.4, 10.0), n_omega: int = 30,
                       windows_s=(5.0, 10.0, 20.0, 40.0), wod_deg: float | None = None) -> FilterComparison:
    """Compare the PSDs of kinematic gusts with the seed's Table 5.1 filter PSDs.

    Parameters
    ----------
    gusts : KinematicGusts
        Uniformly sampled gusts; the record must be at least ``max(windows_s)`` long.
    components : sequence of str
        Gust components to compare.
    band : (float, float)
        Frequency band [rad/s] (seed: fits are good over 0.4-10 rad/s).
    n_omega : int
        Log-spaced frequencies in the band.
    windows_s : sequence of float
        Composite-window lengths for :func:`heliship.spectra.autospectrum` (40 s windows
        reach 0.31 rad/s at 2 cycles per window).
    wod_deg : float, optional
        Table 5.1 case; default the field's WOD.

    Returns
    -------
    FilterComparison
    """
    from heliship.airwake.filters import analytic_psd, gust_filters
    from heliship.spectra import autospectrum

    wod = gusts.wod_deg if wod_deg is None else wod_deg
    tfs = gust_filters(wod)
    omega = np.geomspace(band[0], band[1], n_omega)
    psd, target, err = {}, {}, {}
    for comp in components:
        spec = autospectrum(gusts.t, gusts[comp], windows_s=windows_s, omega=omega)
        psd[comp] = spec.psd
        target[comp] = analytic_psd(tfs[comp], omega)
        err[comp] = 10.0 * np.log10(spec.psd / target[comp])
    return FilterComparison(
        omega=omega, psd=MappingProxyType(psd), target=MappingProxyType(target), error_db=MappingProxyType(err),
        max_abs_db=MappingProxyType({k: float(np.nanmax(np.abs(e))) for k, e in err.items()}),
        rms_db=MappingProxyType({k: float(np.sqrt(np.nanmean(e ** 2))) for k, e in err.items()}),
        mean_db=MappingProxyType({k: float(np.nanmean(e)) for k, e in err.items()}),
        band=tuple(band), wod_deg=float(wod))
