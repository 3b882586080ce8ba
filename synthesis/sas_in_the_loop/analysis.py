"""What the sas_in_the_loop recipe measures on its runs (no flying here): per-run numbers, composite
autospectra, the dB changes against the baseline and the linear prediction of the rate spectra."""

from __future__ import annotations

import math

import numpy as np

RATES = ("p", "q", "r")
STICKS = ("lat", "lon", "col", "ped")
SAS = ("rsas", "psas", "ysas")
BAND_RAD_S = (1.0, 10.0)            # the seed's workload band for the SAS comparison (sec. 5.3)
PREDICTION_BAND_RAD_S = (0.5, 10.0)
WINDOWS_S = (5.0, 10.0, 20.0)       # composite windows: the 40 s hold holds 3 of the longest with 50 % overlap
SMOKE_WINDOWS_S = (1.0, 2.0)        # the smoke run's 3 s hold (spectra from 2 pi rad/s up)
OMEGA = np.logspace(np.log10(0.3), np.log10(30.0), 120)   # spectra grid [rad/s]


def hold_record(run, t0):
    """The hold of a run from ``t0`` [s]: dict of arrays (rates in rad/s, sticks and SAS in %) and ``t``."""
    sim = run.simulation
    t = np.asarray(sim.t, float)
    m = t >= t0 - 1e-9
    out = {"t": t[m] - (t[m][0] if m.any() else 0.0)}
    for s in RATES:
        out[s] = np.asarray(sim[s], float).ravel()[m]
    for s in STICKS:   # the pilot's stick [%] (its command plus the trim it started from)
        out[s] = np.asarray(run.pilot_stick[f"delta_{s}"], float).ravel()[m]
    names = list(sim.command_names)
    for s in SAS:
        nm = f"sas.{s}"
        out[s] = np.asarray(sim[nm], float).ravel()[m] if nm in names else np.zeros(int(m.sum()))
    return out


def stop_oscillation(sim, last_s=3.0):
    """What grew before a run stopped: the rate of largest RMS over its last ``last_s`` seconds and
    its frequency from the mean-crossings [rad/s] (NaN if it crossed its mean fewer than 4 times)."""
    t = np.asarray(sim.t, float)
    m = t >= t[-1] - last_s
    best, f = "", math.nan
    big = -1.0
    for s in RATES:
        x = np.asarray(sim[s], float).ravel()[m]
        x = x - x.mean()
        if x.std() > big:
            big, best = float(x.std()), s
            zc = t[m][1:][np.diff(np.sign(x)) != 0]
            f = float(np.pi / np.mean(np.diff(zc))) if zc.size >= 4 else math.nan
    return {"stop_rate": best, "stop_oscillation_rad_s": f}


def run_row(run, rec):
    """One row of ``runs.csv``: how the run ended, the SAS saturation (fraction of the flown time at
    the authority limit), and over the hold the SAS command RMS and peak, the pilot's 0.2-2 Hz
    activity, the rate RMS and the hover precision (NaN for a run that stopped before its hold)."""
    from heliship.tasks.metrics import control_activity

    row = {"diverged": bool(run.diverged), "flown_s": float(run.simulation.t[-1]), "wall_time_s": float(run.wall_time_s)}
    if run.diverged:
        d = run.divergence
        row.update(stop_time_s=d["time_s"], stop_signal=d["signal"], stop_message=d["message"])
        row.update(stop_oscillation(run.simulation))
    else:
        row.update(stop_time_s=math.nan, stop_signal="", stop_message="", stop_rate="", stop_oscillation_rad_s=math.nan)
    n = len(rec["t"])
    ok = n > 1 and rec["t"][-1] >= 10.0   # control_activity needs two cycles of its 0.2 Hz band edge
    sim = run.simulation
    names = list(sim.command_names)
    for s in SAS:   # saturation over the whole flown record (a run that stops before the hold has one too)
        k = names.index(f"sas.{s}") if f"sas.{s}" in names else None
        row[f"{s}_saturated_fraction"] = float(np.mean(sim.saturated[:, k])) if k is not None else 0.0
    for s in SAS:
        row[f"{s}_rms_pct"] = float(np.sqrt(np.mean(np.square(rec[s])))) if n else math.nan
        row[f"{s}_max_abs_pct"] = float(np.max(np.abs(rec[s]))) if n else math.nan
    for s in RATES:
        row[f"{s}_rms_deg_s"] = float(np.degrees(np.std(rec[s]))) if n else math.nan
    if ok:
        act = control_activity(rec["t"], {s: rec[s] for s in STICKS})
        for s in STICKS:
            row[f"{s}_activity_pct"] = float(act.rms_bandpass[s])
    else:
        for s in STICKS:
            row[f"{s}_activity_pct"] = math.nan
    hs = getattr(getattr(run, "metrics", None), "hover", None)
    if hs is not None:
        row["hover_verdict"] = hs.verdict
        row["desired_fraction"] = float(min(hs.fraction_desired.values()))
        row["adequate_fraction"] = float(min(hs.fraction_adequate.values()))
        row["max_position_error_ft"] = float(max(hs.max_error[c] for c in ("x", "y", "height")))
    return row


def spectra(records, signal, windows_s=WINDOWS_S):
    """Composite-window autospectrum of ``signal`` over the runs (rates in (deg/s)^2/(rad/s), sticks
    and SAS in %^2/(rad/s)), on :data:`OMEGA`; None when no run has a full hold."""
    from heliship.spectra import autospectrum

    runs = [r for r in records if len(r["t"]) and r["t"][-1] >= windows_s[-1]]
    if not runs:
        return None
    scale = (180.0 / np.pi) if signal in RATES else 1.0
    return autospectrum([r["t"] for r in runs], [scale * r[signal] for r in runs], windows_s=windows_s, omega=OMEGA)


def band_db(spec_law, spec_base, band=BAND_RAD_S):
    """``10 log10`` of the ratio of the two spectra's variances in ``band`` [rad/s] (law against baseline)."""
    if spec_law is None or spec_base is None:
        return math.nan
    a, b = spec_law.variance(band), spec_base.variance(band)
    return float(10 * np.log10(a / b)) if a > 0 and b > 0 else math.nan


def predicted_rate_psd(law, plant, wod, factor, omega=OMEGA):
    """The rate PSD the linear design predicts (DisRnL1's integrand, ``heliship.design.plants.rate_psd``)
    for the SAS ``law`` closed around ``plant`` (no pilot) in the Table 5.1 gusts of ``wod`` at
    ``factor`` on the unit-PSD sigmas; (deg/s)^2/(rad/s) per rate. For an unstable loop (the
    baseline at 30 kt) this is the frequency-response form, as ``sas_30kt`` uses."""
    from heliship.design import plants as U

    T = U.close_sas(plant, law, measured=tuple(law.input_labels))
    psd = U.rate_psd(T, U.gust_block(wod), omega)
    return {s: psd[s] * factor ** 2 * (180.0 / np.pi) ** 2 for s in RATES}


def predicted_loop_psd(loop, factor, omega=OMEGA):
    """The PSDs of the rates [(deg/s)^2/(rad/s)] and the pilot's sticks [%^2/(rad/s)] that the flown
    loop linearised at the start predicts (:meth:`heliship.simulation.LoopModes.psd`: aircraft,
    SAS and pilot, in the Table 5.1 gusts of the level ``loop`` was built at, ``loop_factor``), at
    the level ``factor``; None for a loop that is unstable at the start."""
    lm, loop_factor = loop
    if not lm.stable:
        return None
    names = list(RATES) + [f"held.pilot.delta_{s}" for s in STICKS]
    psd = lm.psd(names, omega)
    g = (float(factor) / float(loop_factor)) ** 2
    out = {s: psd[s] * g * (180.0 / np.pi) ** 2 for s in RATES}
    out.update({s: psd[f"held.pilot.delta_{s}"] * g for s in STICKS})
    return out


def prediction_error(pred, spec, band=PREDICTION_BAND_RAD_S):
    """Mean and largest ``10 log10(measured / predicted)`` over ``band`` [dB] where the spectrum is valid."""
    if spec is None:
        return math.nan, math.nan
    m = spec.valid & (spec.omega >= band[0]) & (spec.omega <= band[1]) & (spec.psd > 0)
    if not m.any():
        return math.nan, math.nan
    d = 10 * np.log10(spec.psd[m] / pred[m])
    return float(d.mean()), float(d[np.argmax(np.abs(d))])


def within_3db_fraction(pred, spec, band=PREDICTION_BAND_RAD_S):
    """The fraction of the valid frequencies in ``band`` where measured and predicted agree within 3 dB."""
    if spec is None:
        return math.nan
    m = spec.valid & (spec.omega >= band[0]) & (spec.omega <= band[1]) & (spec.psd > 0)
    if not m.any():
        return math.nan
    return float(np.mean(np.abs(10 * np.log10(spec.psd[m] / pred[m])) <= 3.0))
