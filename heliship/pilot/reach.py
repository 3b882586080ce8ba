"""Which crossovers a channel can reach: the loop broken at it, swept over its control-rate weight.

:func:`tune` looks for the one weight that puts a channel on its target. When it fails, the
question is whether the target lies outside what the channel can reach with this plant, cost
and pilot structure, or the iteration just missed it. :func:`crossover_reach` answers it by
brute force: it steps the channel's control-rate weight over a range around the tuned (or
nearest) design, re-tunes every other channel of the axis to its target at each weight (the
loop is broken with the others closed, as in :mod:`heliship.pilot.tuning`), and records the
crossover, the phase margin and the loop gain ``|L(j omega)|`` of each design.

As the weight grows the pilot's gain falls and the crossover moves down. Where the loop
follows the crossover model (``|L|`` falling about 20 dB per decade through the target) the
crossover moves continuously through the target. Where ``|L|`` is flat below a resonance, the
crossover jumps instead: from just above the resonance to the low-frequency rise of the loop,
once the peak drops below 0 dB. No weight puts the crossover inside that jump, the
:attr:`CrossoverReach.gap`. :attr:`CrossoverReach.table` gives the level and the slope of
``|L|`` below the target and the peak, weight by weight; :meth:`CrossoverReach.plot` draws the
loop gains and the crossover against the weight.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from ..errors import SynthesisError
from .ocm import design
from .tuning import CrossoverError, broken_loop, crossover, tune

__all__ = ["CrossoverReach", "crossover_reach"]


@dataclass(repr=False)
class CrossoverReach:
    """Crossovers of one channel over a sweep of its control-rate weight.

    Attributes
    ----------
    channel : str
    target : float
        Target crossover [rad/s].
    speed_kt : float
    table : pandas.DataFrame
        One row per weight (increasing): ``weight crossover_rad_s phase_margin_deg
        others_met gain_at_target_db slope_below_target_db_per_decade peak_db peak_rad_s``.
        ``gain_at_target_db`` is ``|L|`` at the target; ``slope_below_target_db_per_decade`` the
        change of ``|L|`` from ``target / 10`` to the target (the crossover model: -20);
        ``peak_db``/``peak_rad_s`` the largest ``|L|`` between ``target / 10`` and ``10 target``.
    omega : numpy.ndarray
        Frequencies [rad/s] of :attr:`loops`.
    loops : numpy.ndarray
        ``L(j omega)`` per weight, shape ``(n_weights, n_omega)``.
    """

    channel: str
    target: float
    speed_kt: float
    axis: str
    table: pd.DataFrame
    omega: np.ndarray
    loops: np.ndarray

    @property
    def gap(self):
        """``(below, above)``: the largest crossover found below the target and the smallest found
        above it [rad/s] when no design lies within 1e-3 rad/s of the target, else ``None``."""
        wc = self.table.crossover_rad_s.to_numpy()
        wc = wc[np.isfinite(wc)]
        if wc.size and np.min(np.abs(wc - self.target)) < 1e-3:
            return None
        lo, hi = wc[wc < self.target], wc[wc > self.target]
        return (float(lo.max()) if lo.size else float("nan"), float(hi.min()) if hi.size else float("nan"))

    @property
    def reachable(self):
        """Whether the crossovers found bracket the target without a jump over it: some weight
        gives a crossover within 1e-3 rad/s of it, or crossovers on both sides of it less than a
        factor 1.5 apart (the crossover moves continuously there)."""
        g = self.gap
        if g is None:
            return True
        lo, hi = g
        return bool(np.isfinite(lo) and np.isfinite(hi) and hi / lo < 1.5)

    def plot(self, ax=None):
        """``|L|`` of every weight against frequency, and the crossover against the weight; returns the figure."""
        import matplotlib.pyplot as plt

        if ax is None:
            fig, (a1, a2) = plt.subplots(2, 1, figsize=(7, 7))
        else:
            a1, a2 = ax
            fig = a1.figure
        cmap = plt.get_cmap("viridis")
        n = len(self.table)
        for k, (L, r) in enumerate(zip(self.loops, self.table.weight)):
            a1.semilogx(self.omega, 20 * np.log10(np.abs(L)), color=cmap(k / max(n - 1, 1)), lw=1,
                        label=f"r = {r:.3g}" if k in (0, n - 1) else None)
        a1.axhline(0.0, color="k", lw=0.6)
        a1.axvline(self.target, color="r", ls="--", lw=0.8, label=f"target {self.target:g} rad/s")
        a1.set_xlabel("frequency [rad/s]")
        a1.set_ylabel(f"|L| broken at {self.channel} [dB]")
        a1.set_title(f"{self.axis} axis, {self.speed_kt:g} kt: loop gain over the {self.channel} weight")
        a1.legend(fontsize=8)
        a1.grid(True, which="both", alpha=0.3)
        a2.loglog(self.table.weight, self.table.crossover_rad_s, "o-", ms=3)
        a2.axhline(self.target, color="r", ls="--", lw=0.8)
        g = self.gap
        if g is not None and np.all(np.isfinite(g)):
            a2.axhspan(g[0], g[1], color="r", alpha=0.1, label=f"no crossover {g[0]:.3g}-{g[1]:.3g} rad/s")
            a2.legend(fontsize=8)
        a2.set_xlabel(f"control-rate weight r_{self.channel}")
        a2.set_ylabel("crossover [rad/s]")
        a2.grid(True, which="both", alpha=0.3)
        fig.tight_layout()
        return fig

    def __repr__(self):
        t = self.table
        g = self.gap
        verdict = ("reachable" if self.reachable else
                   f"not reachable: no crossover between {g[0]:.4g} and {g[1]:.4g} rad/s")
        return (f"<CrossoverReach {self.channel} on the {self.axis} axis at {self.speed_kt:g} kt, target "
                f"{self.target:g} rad/s: {len(t)} weights {t.weight.min():.3g}-{t.weight.max():.3g}, crossovers "
                f"{t.crossover_rad_s.min():.4g}-{t.crossover_rad_s.max():.4g} rad/s; {verdict}>")


def crossover_reach(plant, targets, channel, *, factors=None, weights=None, omega=None, tol=1e-6):
    """Sweep the control-rate weight of ``channel`` and record the crossover of each design.

    Parameters
    ----------
    plant : PilotPlant
    targets : dict
        Channel -> target crossover [rad/s] (every channel of the plant; the others are re-tuned
        to theirs at each weight).
    channel : str
        The channel whose weight is swept.
    factors : sequence, optional
        Weights relative to the tuned (or, if the target is not met, the nearest) design's
        weight (default 17 factors from 1e-2 to 1e2).
    weights : sequence, optional
        Absolute weights of ``channel`` instead (no initial tuning of the channel itself).
    omega : sequence, optional
        Frequencies of the recorded loop gains (default 0.01-30 rad/s, 200 points).
    tol : float
        Crossover tolerance of the other channels [rad/s].
    """
    if channel not in plant.channels:
        raise SynthesisError(f"channel {channel!r} is not flown by the {plant.axis} axis (channels {plant.channels})")
    if weights is not None and factors is not None:
        raise SynthesisError("give factors or weights, not both")
    given = weights if weights is not None else (np.logspace(-2, 2, 17) if factors is None else factors)
    given = np.sort(np.asarray(given, float).ravel())
    if given.size < 2 or np.any(given <= 0) or not np.all(np.isfinite(given)):
        raise SynthesisError(f"{'weights' if weights is not None else 'factors'} must be at least two finite numbers > 0")
    omega = np.logspace(-2, np.log10(30.0), 200) if omega is None else np.asarray(omega, float)
    j = plant.channels.index(channel)
    if weights is not None:
        sweep, prev = given, None
    else:
        try:
            base = tune(plant, targets, tol=tol)
        except CrossoverError as exc:
            if exc.best is None:
                raise
            base = exc.best
        sweep, prev = float(base.design.r[j]) * given, base.design.r
    others = [c for c in plant.channels if c != channel]
    tgt = float(targets[channel])
    rows, loops = [], []
    for r in sweep:
        if others:
            try:
                td = tune(plant, targets, tol=tol, r0=prev, fixed={channel: r})
                ok = True
            except CrossoverError as exc:
                td, ok = exc.best, False
            if td is None:   # no design of the other channels at this weight: a row of NaN
                rows.append({"weight": r, "crossover_rad_s": np.nan, "phase_margin_deg": np.nan, "others_met": False,
                             "gain_at_target_db": np.nan, "slope_below_target_db_per_decade": np.nan,
                             "peak_db": np.nan, "peak_rad_s": np.nan})
                loops.append(np.full(omega.size, np.nan, complex))
                continue
            des = td.design
        else:
            des, ok = design(plant, [r]), True
        prev = des.r
        cx = crossover(des, channel)
        L = broken_loop(des, channel, omega).L
        at = broken_loop(des, channel, [tgt / 10.0, tgt]).L
        band = (omega >= tgt / 10.0) & (omega <= 10.0 * tgt)
        db = 20 * np.log10(np.abs(L))
        k = np.flatnonzero(band)[np.argmax(db[band])] if band.any() else int(np.argmax(db))
        rows.append({"weight": r, "crossover_rad_s": cx.omega_c, "phase_margin_deg": cx.phase_margin_deg,
                     "others_met": ok, "gain_at_target_db": float(20 * np.log10(np.abs(at[1]))),
                     "slope_below_target_db_per_decade": float(20 * np.log10(np.abs(at[1]) / np.abs(at[0]))),
                     "peak_db": float(db[k]), "peak_rad_s": float(omega[k])})
        loops.append(L)
    return CrossoverReach(channel=channel, target=tgt, speed_kt=plant.speed_kt, axis=plant.axis,
                          table=pd.DataFrame(rows), omega=omega, loops=np.array(loops))
