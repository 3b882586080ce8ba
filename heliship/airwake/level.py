"""The absolute turbulence level of the synthetic airwake: named levels and the seed-hover calibration.

The synthetic airwake (:mod:`heliship.airwake.generator`) is calibrated to the shapes of the
seed's Table 5.1 PSDs read as ``|H|^2``; the seed does not give their absolute level. A level
is a factor on every turbulence sigma of that calibration (the mean flow is kept):

``"seed_hover"`` (the default of the simulations)
    The level at which heliship, hovering over spot 8 at 30 kt with the OCM pilot and the
    baseline SAS, shows the angular rates and pilot inputs of the seed's hover in its CFD
    airwake (seed Figs. 5.26-5.27, 30 deg WOD; Figs. 5.23-5.24 at 0 deg WOD are the check).
    Its factor is data (``models/airwake/level.toml``), fitted by ``heliship design
    airwake_level`` with :func:`fit_level`.
``"unit_variance"``
    The seed's "variance one" samples read at the simulation step: ``sqrt(dt / pi)``.
``"unit_psd"``
    As calibrated: 1.
a number
    That factor.

Responses scale with the level (the fit checks it by flying the fitted level again), so a
factor follows from a flight at any trial level: per signal ``k_i = k_trial * ref_i / meas_i``,
and the level is their geometric mean over the fitted signals.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from types import MappingProxyType
from typing import Mapping

import numpy as np

from heliship.data.paths import models_root
from heliship.data.reader import DataFile
from heliship.errors import ConfigurationError

__all__ = ["LEVELS", "SIGNALS", "HoverReference", "LevelData", "load_level_data", "level_factor", "check_level", "parse_level",
           "fit_level", "SIGNAL_UNITS"]

LEVELS = ("seed_hover", "unit_variance", "unit_psd")
"""Named turbulence levels of the synthetic airwake (see the module docstring)."""

SIGNALS = ("p", "q", "r", "delta_lat", "delta_lon", "delta_col", "delta_ped")
"""The hover signals compared with the seed: body rates [deg/s] and pilot sticks about their mean [%]."""

SIGNAL_UNITS = {"p": "deg/s", "q": "deg/s", "r": "deg/s", "delta_lat": "%", "delta_lon": "%", "delta_col": "%",
                "delta_ped": "%"}
"""The unit of each hover signal (in ``level.toml`` and in the recipe's table)."""
_DIMENSION = {"deg/s": "angular_rate", "%": "dimensionless"}
MAX_FACTOR = 10.0


@dataclass(frozen=True)
class HoverReference:
    """What the seed's hover figures show at one WOD: half-range of each signal.

    Attributes
    ----------
    wod_deg : float
    half_range : Mapping[str, float]
        Signal -> half-range, rates in deg/s and sticks in % (the signals the figures give).
    sources : Mapping[str, str]
    """

    wod_deg: float
    half_range: Mapping[str, float]
    sources: Mapping[str, str]


@dataclass(frozen=True)
class LevelData:
    """``models/airwake/level.toml``.

    Attributes
    ----------
    seed_hover : float
        Factor on the unit-PSD sigmas of the ``"seed_hover"`` level.
    source : str
    fit_wod_deg : float
        WOD of the fitted hover (the other reference is the check).
    fit_signals : tuple of str
    reference : Mapping[float, HoverReference]
        WOD [deg] -> the seed's hover.
    path : Path
    """

    seed_hover: float
    source: str
    fit_wod_deg: float
    fit_signals: tuple
    reference: Mapping[float, HoverReference]
    path: Path

    def __repr__(self):
        return (f"<LevelData seed_hover = {self.seed_hover:.4g} x unit PSD ({self.seed_hover / math.sqrt(0.01 / math.pi):.3f} "
                f"x unit variance at 0.01 s), fitted at {self.fit_wod_deg:g} deg WOD on {', '.join(self.fit_signals)}; "
                f"references at {sorted(self.reference)} deg WOD>")


def _source(df: DataFile, node: dict, key: str) -> str:
    src = node.get("source")
    if isinstance(src, str) and src.startswith("calibration:"):
        if not src[len("calibration:"):].strip():
            raise df.err(key, "source 'calibration:' needs a description of the calibration")
        return src
    return df.source(node, key)


@lru_cache(maxsize=4)
def _load(path: str) -> LevelData:
    df = DataFile(Path(path))
    refs = df.get("references", dict, "a table of reference keys")
    df.refs = refs
    node = df.get("seed_hover.factor", dict, '{ value = <number>, unit = "1", source = ... }')
    src = _source(df, node, "seed_hover.factor")
    v = node.get("value")
    if not (isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) and 0 < v <= MAX_FACTOR):
        raise df.err("seed_hover.factor", f"value must be a number in (0, {MAX_FACTOR:g}], got {v!r}")
    if node.get("unit") != "1":
        raise df.err("seed_hover.factor", f"unit must be \"1\" (a factor on the unit-PSD sigmas), got {node.get('unit')!r}")
    fit_wod = df.scalar("seed_hover.fit_wod", "angle", target="deg")
    sig = df.get("seed_hover.fit_signals", list, f"a list of signals among {list(SIGNALS)}")
    bad = [s for s in sig if s not in SIGNALS]
    if bad or not sig:
        raise df.err("seed_hover.fit_signals", f"unknown or no signals {bad}; allowed {list(SIGNALS)}")
    table = df.get("reference", dict, "tables reference.wod_<deg>")
    reference = {}
    for name in table:
        key = f"reference.{name}"
        wod = df.scalar(f"{key}.wod", "angle", target="deg")
        hr, srcs = {}, {}
        for s in SIGNALS:
            if s not in table[name]:
                continue
            unit = SIGNAL_UNITS[s]
            dim = _DIMENSION[unit]
            e = df.get(f"{key}.{s}", dict)
            if e.get("unit") != unit:
                raise df.err(f"{key}.{s}", f"unit must be {unit!r}, got {e.get('unit')!r}")
            x = df.scalar(f"{key}.{s}", dim, target=unit, positive=True)
            hr[s], srcs[s] = float(x), e["source"]
        extra = set(table[name]) - set(SIGNALS) - {"wod"}
        if extra:
            raise df.err(key, f"unknown signal(s) {sorted(extra)}; allowed {list(SIGNALS)}")
        reference[float(wod)] = HoverReference(float(wod), MappingProxyType(hr), MappingProxyType(srcs))
    if float(fit_wod) not in reference:
        raise df.err("seed_hover.fit_wod", f"{fit_wod:g} deg has no [reference] table (have {sorted(reference)})")
    missing = [s for s in sig if s not in reference[float(fit_wod)].half_range]
    if missing:
        raise df.err("seed_hover.fit_signals", f"{missing} not in the reference at {fit_wod:g} deg")
    return LevelData(seed_hover=float(v), source=src, fit_wod_deg=float(fit_wod), fit_signals=tuple(sig),
                     reference=MappingProxyType(reference), path=Path(path))


def load_level_data(path: str | Path | None = None) -> LevelData:
    """Read and check ``models/airwake/level.toml`` (or ``path``); :class:`ModelDataError` names the key."""
    file = Path(path) if path is not None else models_root() / "airwake" / "level.toml"
    return _load(str(file.resolve()))


def level_factor(level, dt_s: float = 0.01, *, what: str = "airwake level") -> float:
    """The factor on the unit-PSD turbulence sigmas of ``level`` (a name of :data:`LEVELS` or a number).

    :class:`ConfigurationError` names ``what`` and the allowed levels for anything else.
    """
    if level == "seed_hover":
        return load_level_data().seed_hover
    if level == "unit_variance":
        if not (isinstance(dt_s, (int, float)) and 0 < dt_s <= 1):
            raise ConfigurationError(f"dt_s = {dt_s!r}: must be in (0, 1] s for the unit_variance level")
        return math.sqrt(float(dt_s) / math.pi)
    if level == "unit_psd":
        return 1.0
    if isinstance(level, str) or isinstance(level, bool) or not isinstance(level, (int, float, np.floating)) or not (
            math.isfinite(level) and 0.0 <= level <= MAX_FACTOR):
        raise ConfigurationError(f"{what} must be one of {list(LEVELS)} or a factor in [0, {MAX_FACTOR:g}], "
                                 f"got {level!r}")
    return float(level)


def check_level(level, *, what: str = "airwake level"):
    """Raise :class:`ConfigurationError` (naming ``what``) unless ``level`` is a named level or a factor in range."""
    level_factor(level, what=what)
    return level


def parse_level(text: str, *, what: str = "airwake level"):
    """A level written on a command line: a name of :data:`LEVELS` or a number, checked."""
    try:
        level = float(text)
    except ValueError:
        level = text
    return check_level(level, what=what)


def fit_level(measured: Mapping[str, float], reference: Mapping[str, float], signals, trial_factor: float):
    """The factor that brings ``measured`` half-ranges (flown at ``trial_factor``) to ``reference``.

    Returns ``(factor, per_signal)``: the geometric mean over ``signals`` of
    ``trial_factor * reference[s] / measured[s]``, and those per-signal factors.
    """
    if not (isinstance(trial_factor, (int, float)) and math.isfinite(trial_factor) and trial_factor > 0):
        raise ConfigurationError(f"trial_factor must be a number > 0, got {trial_factor!r}")
    signals = list(signals)
    if not signals:
        raise ConfigurationError("fit_level: no signals to fit")
    per = {}
    for s in signals:
        if s not in measured or s not in reference:
            raise ConfigurationError(f"fit_level: signal {s!r} is missing from the "
                                     f"{'measured' if s not in measured else 'reference'} half-ranges")
        m, r = float(measured[s]), float(reference[s])
        if not (math.isfinite(m) and m > 0 and math.isfinite(r) and r > 0):
            raise ConfigurationError(f"fit_level: half-ranges of {s!r} must be > 0 (measured {m!r}, reference {r!r})")
        per[s] = trial_factor * r / m
    k = float(np.exp(np.mean(np.log(list(per.values())))))
    return k, per

