"""The synthetic airwake at any relative wind speed and azimuth (for wind-over-deck envelopes).

The synthetic LHA airwake (:mod:`heliship.airwake.generator`) is calibrated at 30 kt for 0 and
30 deg WOD only. :func:`scaled_case` gives the turbulence parameters for any wind, by the rules
of ``models/airwake/wod_scaling.toml``:

speed
    Sharp-edged bluff-body airwakes do not depend on the Reynolds number, so the mean flow (the
    generator's mean flow is already a fraction of the free stream) and the turbulence rms scale
    with the wind speed, ``sigma ~ (V / V_cal) ** sigma_exponent`` (exponent 1: constant
    turbulence intensity), and frequencies with ``V``: the spectral correction ``G_c`` is read at
    ``|k1| V_cal`` (the generator's ``correction_speed``), so at the calibration speed nothing
    changes and elsewhere the shedding peaks move with the Strouhal number held.
azimuth
    A calibrated case's turbulence is divided by its rms envelope at the calibration point
    (``a_free + a_shear S + a_wake W`` with the shapes of that WOD), giving a per-unit level;
    ``log sigma``, the correction in dB, ``L``, the coherent fractions and the envelope weights are
    interpolated linearly in ``|WOD|`` between calibrated angles and held beyond the last one; the envelope of the new
    WOD at the calibration point multiplies the level back. So how the rms at the spot changes
    with azimuth comes from the mean-flow geometry (the island wake reaches spot 8 with the wind
    from starboard, not from port), and the calibrated cases are reproduced exactly.
calm
    Below ``calm_below`` (0.5 kt) there is no airwake: :func:`is_calm` tells callers to fly
    without one (at 0 kt the ship's own wake is not modelled).

Beyond 30 deg the per-unit level is an extrapolation (held), not a calibration.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from pathlib import Path
from types import MappingProxyType

import numpy as np

from heliship.airwake.ship import models_root
from heliship.data.reader import read_toml
from heliship.errors import ConfigurationError, ModelDataError

__all__ = ["WodScaling", "load_wod_scaling", "scaled_case", "is_calm"]

KT = 1852.0 / 0.3048 / 3600.0  # ft/s per knot (international knot)


@dataclass(frozen=True)
class WodScaling:
    """Contents of ``models/airwake/wod_scaling.toml``.

    Attributes
    ----------
    sigma_exponent : float
        Turbulence rms ``~ (V / V_cal) ** sigma_exponent``.
    calm_below_kt, max_speed_kt : float
        No airwake below ``calm_below_kt``; winds above ``max_speed_kt`` are refused [kt].
    max_abs_wod_deg : float
        Largest accepted |WOD| [deg].
    path : str
    """

    sigma_exponent: float
    calm_below_kt: float
    max_speed_kt: float
    max_abs_wod_deg: float
    path: str = ""


def _value(d: dict, key: str, unit: str, path: str) -> float:
    sect, name = key.split(".")
    node = d.get(sect, {}).get(name)
    if not isinstance(node, dict) or "value" not in node:
        raise ModelDataError("expected a table {value, unit, source}", key=key, path=path)
    if node.get("unit") != unit:
        raise ModelDataError(f"unit must be {unit!r}, got {node.get('unit')!r}", key=f"{key}.unit", path=path)
    v = node["value"]
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or v < 0:
        raise ModelDataError(f"expected a finite number >= 0, got {v!r}", key=f"{key}.value", path=path)
    return float(v)


def load_wod_scaling(path: str | Path | None = None) -> WodScaling:
    """Load ``models/airwake/wod_scaling.toml`` (ModelDataError naming the key if bad)."""
    file = Path(path) if path is not None else models_root() / "airwake" / "wod_scaling.toml"
    d = read_toml(file, missing="airwake WOD scaling file not found")
    p = str(file)
    return WodScaling(sigma_exponent=_value(d, "speed.sigma_exponent", "1", p),
                      calm_below_kt=_value(d, "speed.calm_below", "kt", p),
                      max_speed_kt=_value(d, "speed.max_speed", "kt", p),
                      max_abs_wod_deg=_value(d, "azimuth.max_abs_wod", "deg", p), path=p)


def is_calm(wind_speed: float, scaling: WodScaling | None = None) -> bool:
    """True if a relative wind of ``wind_speed`` [ft/s] has no airwake (below ``calm_below``)."""
    scaling = scaling or load_wod_scaling()
    return float(wind_speed) < scaling.calm_below_kt * KT


def scaled_case(model, wod_deg: float, wind_speed: float, reference_envelope, scaling: WodScaling | None = None):
    """The turbulence parameters (a :class:`~heliship.airwake.generator.SyntheticCase`) for any wind.

    Parameters
    ----------
    model : SyntheticModel
    wod_deg : float
        Relative wind azimuth, positive from starboard [deg].
    wind_speed : float
        Relative wind speed [ft/s], above the calm threshold.
    reference_envelope : callable
        ``reference_envelope(weights, wod_deg) -> float``: the rms envelope
        ``a_free + a_shear S + a_wake W`` at the calibration point for a WOD
        (:func:`heliship.airwake.generator.calibration_envelope` on the ship).
    scaling : WodScaling, optional

    Returns
    -------
    SyntheticCase
        At a calibrated WOD and the calibration speed, the calibrated case itself.

    Raises
    ------
    heliship.errors.ConfigurationError
        Wind speed calm or above ``max_speed``, |WOD| above ``max_abs_wod``.
    """
    scaling = scaling or load_wod_scaling()
    wod = float(wod_deg)
    V = float(wind_speed)
    if not (math.isfinite(wod) and abs(wod) <= scaling.max_abs_wod_deg):
        raise ConfigurationError(f"wod_deg must be within +-{scaling.max_abs_wod_deg:g} deg, got {wod_deg!r}")
    if not (math.isfinite(V) and scaling.calm_below_kt * KT <= V <= scaling.max_speed_kt * KT):
        raise ConfigurationError(f"wind speed must be in [{scaling.calm_below_kt:g}, {scaling.max_speed_kt:g}] kt for a "
                                 f"scaled airwake, got {V / KT:.4g} kt (below {scaling.calm_below_kt:g} kt: no airwake)")
    factor = (V / model.wind_speed) ** scaling.sigma_exponent
    for w, case in model.cases.items():
        if abs(w - wod) < 1e-9:
            if factor == 1.0:
                return case
            return replace(case, sigma=MappingProxyType({c: factor * s for c, s in case.sigma.items()}))
    angles = sorted(model.cases)
    if any(a < 0 for a in angles):
        raise ModelDataError("scaling by |WOD| needs calibrated angles >= 0", key="cases", path=model.path)
    cases = [model.cases[a] for a in angles]
    a = abs(wod)
    omega = cases[0].correction_omega
    comps = tuple(cases[0].sigma)

    def interp(values):
        return float(np.interp(a, angles, values))

    env_w = {k: interp([c.envelope[k] for c in cases]) for k in cases[0].envelope}
    per_unit = {c: interp([math.log(cs.sigma[c] / reference_envelope(cs.envelope, w))
                           for w, cs in zip(angles, cases)]) for c in comps}
    env_new = reference_envelope(env_w, wod)
    logw = np.log(omega)
    corr = {}
    for c in comps:
        rows = np.array([np.interp(logw, np.log(cs.correction_omega), cs.correction_db[c]) for cs in cases])
        corr[c] = np.array([np.interp(a, angles, rows[:, j]) for j in range(omega.size)])
    coherent = {}
    for c in comps:
        if any(c in cs.coherent for cs in cases):
            rows = np.array([cs.coherent_fraction(c, omega) for cs in cases])
            coherent[c] = np.array([np.interp(a, angles, rows[:, j]) for j in range(omega.size)])
    return replace(cases[0], wod_deg=wod, length_scale=interp([c.length_scale for c in cases]),
                   sigma=MappingProxyType({c: factor * math.exp(per_unit[c]) * env_new for c in comps}),
                   envelope=MappingProxyType(env_w), correction_omega=omega.copy(),
                   correction_db=MappingProxyType(corr), coherent=MappingProxyType(coherent))
