"""Synthetic LHA airwake at spot 8 against the seed's Table 5.1 gust filters (a synthesis recipe).

Run it with the installed command (from any directory)::

    heliship design airwake_spot8              # default grid, 300 s records
    heliship design airwake_spot8 --smoke      # smoke grid
    heliship design airwake_spot8 --calibrate  # also re-derive the calibration

For 0 and 30 deg WOD it generates the synthetic airwake (:func:`heliship.airwake.generator.generate_airwake`),
computes the kinematic equivalent gusts over the rotor disc at spot 8, 17 ft above the deck,
their composite autospectra, and compares them with the Table 5.1 filter PSDs over
0.4-10 rad/s. It writes (into ``-o DIR``, default ``out/airwake_spot8``):

``errors_db.csv``
    max |dB|, rms dB and mean dB error per WOD and component (u v w calibrated in spectrum; p q
    through the coherent fraction of w; r not).
``psd.csv``
    Per frequency: measured PSD, Table 5.1 PSD and dB error, per WOD and component.
``spectra.png``
    Seed-style figure: PSD [dB] over log frequency, one panel per component, both WODs.
``airwake_wod0.nc``, ``airwake_wod30.nc``
    The generated fields (``heliship-airwake/1`` NetCDF, see :mod:`heliship.airwake.field`).
``calibration.csv`` (``--calibrate``)
    The calibration of ``models/airwake/synthetic.toml`` re-derived from its seeds, next to
    the stored values (see :func:`derive_calibration`).

This file is a study, not part of the library: heliship never imports it.
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
import sys
import time
from pathlib import Path
from types import MappingProxyType

import numpy as np

from heliship.airwake.filters import analytic_psd, gust_filters
from heliship.airwake.generator import (compare_to_filters, generate_airwake, kinematic_equivalent_gusts,
                                        load_synthetic_model)
from heliship.airwake.ship import load_ship
from heliship.spectra import autospectrum
from heliship.synthesis import write_json

DESCRIPTION = "Synthetic LHA airwake at spot 8 against the seed's Table 5.1 gust-filter PSDs (0 and 30 deg WOD)"

WODS = (0.0, 30.0)
COMPONENTS = ("u", "v", "w", "p", "q", "r")
CALIBRATED = ("u", "v", "w")
COHERENT_CALIBRATED = ("p", "q")       # through the coherent fraction of w (step 4 of the method)
BAND = (0.4, 10.0)                 # seed sec. 5.2: the fits are judged over 0.4-10 rad/s
N_OMEGA = 30                       # frequencies of the check in synthetic.toml [calibration].method
CHECK_SEED = 7                     # synthetic.toml: "Check with seed 7 (not used in the fit)"
FULL_DURATION = 300.0              # s; the default preset's 40 s is too short for 0.4 rad/s
UNITS = {"u": "ft/s", "v": "ft/s", "w": "ft/s", "p": "rad/s", "q": "rad/s", "r": "rad/s"}


# ============================================================================ the comparison
def spot8_center(ship=None, model=None) -> np.ndarray:
    """Rotor-disc centre at the calibration point (spot 8, 17 ft above deck), ship axes [ft]."""
    ship = ship or load_ship("lha")
    model = model or load_synthetic_model()
    return ship.spot_position(model.spot, above_deck=model.hover_height)


def generate(wod_deg: float, *, smoke: bool, seed: int = CHECK_SEED, duration: float | None = None, model=None):
    """The synthetic airwake: the smoke preset (9 x 9 x 4, 300 s) or the default grid (41 x 15 x 12)."""
    if smoke:
        return generate_airwake(wod_deg, grid="smoke", seed=seed, duration=duration, model=model)
    return generate_airwake(wod_deg, grid="default", seed=seed, duration=duration or FULL_DURATION, model=model)


def compare(field, center, omega=None):
    """Kinematic gusts at ``center``, their comparison with Table 5.1 and plotting spectra.

    Returns
    -------
    (KinematicGusts, FilterComparison, dict)
        The gusts, the comparison of all six components over :data:`BAND` (30 log-spaced
        frequencies, 5/10/20/40 s windows) and ``{component: Autospectrum}`` over ``omega``
        (default 0.2-12 rad/s) for the figure.
    """
    gusts = kinematic_equivalent_gusts(field, center, field.grid["t"])
    cmp = compare_to_filters(gusts, components=COMPONENTS, band=BAND, n_omega=N_OMEGA)
    om = np.geomspace(0.2, 12.0, 80) if omega is None else omega
    spectra = {c: autospectrum(gusts.t, gusts[c], windows_s=(5.0, 10.0, 20.0, 40.0), omega=om) for c in COMPONENTS}
    return gusts, cmp, spectra


def write_errors(path: Path, comparisons: dict) -> Path:
    """Summary CSV: one row per WOD and component."""
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["wod_deg", "component", "unit", "calibrated", "calibration", "max_abs_db", "rms_db", "mean_db",
                    "band_lo_rad_s", "band_hi_rad_s", "n_omega"])
        for wod, cmp in comparisons.items():
            for c in COMPONENTS:
                how = "spectrum" if c in CALIBRATED else "coherent fraction" if c in COHERENT_CALIBRATED else "none"
                w.writerow([f"{wod:g}", c, UNITS[c], c in CALIBRATED, how, f"{cmp.max_abs_db[c]:.4f}",
                            f"{cmp.rms_db[c]:.4f}", f"{cmp.mean_db[c]:.4f}", cmp.band[0], cmp.band[1], cmp.omega.size])
    return path


def write_psd(path: Path, comparisons: dict) -> Path:
    """Long CSV: measured and Table 5.1 PSD and the dB error at every comparison frequency."""
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["wod_deg", "component", "omega_rad_s", "psd_measured", "psd_table51", "error_db"])
        for wod, cmp in comparisons.items():
            for c in COMPONENTS:
                for om, p, t, e in zip(cmp.omega, cmp.psd[c], cmp.target[c], cmp.error_db[c]):
                    w.writerow([f"{wod:g}", c, f"{om:.5g}", f"{p:.6e}", f"{t:.6e}", f"{e:.4f}"])
    return path


def plot_spectra(path: Path, spectra: dict, title: str = "") -> Path:
    """Seed-style figure: PSD [dB] over log frequency, one panel per component, both WODs.

    Parameters
    ----------
    path : pathlib.Path
        PNG file.
    spectra : dict
        ``{wod_deg: {component: Autospectrum}}``.
    title : str
        Figure title.
    """
    from matplotlib.figure import Figure

    fig = Figure(figsize=(13.0, 7.5))
    axes = fig.subplots(2, 3)
    colors = {0.0: "tab:blue", 30.0: "tab:red"}
    for ax, c in zip(axes.flat, COMPONENTS):
        for wod, specs in spectra.items():
            s = specs[c]
            tf = gust_filters(wod)[c]
            col = colors.get(wod)
            ax.semilogx(s.omega, s.psd_db, color=col, label=f"synthetic, {wod:g} deg WOD")
            ax.semilogx(s.omega, 10 * np.log10(analytic_psd(tf, s.omega)), "--", color=col,
                        label=f"Table 5.1, {wod:g} deg WOD")
        ax.axvspan(*BAND, color="0.9", zorder=0)
        unit = UNITS[c]
        ax.set_title(f"{c}_g" + ("" if c in CALIBRATED else " (via the coherent fraction)" if c in COHERENT_CALIBRATED
                                 else " (not calibrated)"))
        ax.set_xlabel("Frequency [rad/s]")
        ax.set_ylabel(f"PSD [dB of ({unit})^2/(rad/s)]")
        ax.grid(True, which="both", alpha=0.3)
    axes.flat[0].legend(fontsize=7)
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    return path


# ============================================================================ the calibration
# synthetic.toml [calibration].method, step by step:
#  (1) L = 40, 80, 120, 240 ft with sigma = 1 and no correction: disc-averaged gust PSDs B(omega)
#      from 3 seeds (101-103) x 300 s on the smoke grid (autospectrum, 10/20/40/100 s windows),
#      smoothed over 5 log-spaced points; L = 40 ft needed the smallest correction.
#  (2) sigma_c = mean over 0.4-10 rad/s of 10 log10(Phi_Table5.1 / B), as an amplitude;
#      correction = the remaining dB shape at the nodes.
#  (3) one refinement pass: mean dB error of 4 new seeds (201-204) x 300 s, 3-point smoothed,
#      subtracted.
#  Check with seed 7 (not used in the fit): max |error| over 30 frequencies in 0.4-10 rad/s.
BASE_SEEDS = (101, 102, 103)
REFINE_SEEDS = (201, 202, 203, 204)
CAL_WINDOWS = (10.0, 20.0, 40.0, 100.0)
CAL_LENGTHS = (40.0, 80.0, 120.0, 240.0)


def _smooth(values: np.ndarray, n: int) -> np.ndarray:
    """Centred moving average over ``n`` neighbouring (log-spaced) nodes, shrinking at the ends."""
    h = n // 2
    return np.array([np.mean(values[max(0, i - h):i + h + 1]) for i in range(values.size)])


def _with_case(model, wod_deg: float, **changes):
    """A copy of the synthetic model whose ``wod_deg`` case has ``changes`` (dataclasses.replace)."""
    case = dataclasses.replace(model.case(wod_deg), **changes)
    cases = dict(model.cases)
    cases[case.wod_deg] = case
    return dataclasses.replace(model, cases=MappingProxyType(cases))


def _gust_runs(model, wod_deg: float, seeds, duration: float):
    """Kinematic u, v, w at spot 8 from one smoke-grid record per seed."""
    center = spot8_center(model=model)
    runs = []
    for s in seeds:
        f = generate_airwake(wod_deg, grid="smoke", seed=int(s), duration=duration, model=model)
        runs.append(kinematic_equivalent_gusts(f, center, f.grid["t"]))
    return runs


def base_spectra(wod_deg: float, length_scale: float, seeds=BASE_SEEDS, duration: float = 300.0, model=None):
    """Step (1): disc-averaged gust PSDs ``B(omega)`` [dB] at the correction nodes, sigma = 1, no correction.

    Returns
    -------
    dict
        ``{component: B_dB}`` at ``model.case(wod_deg).correction_omega``, averaged over the
        seeds' segments and smoothed over 5 nodes.
    """
    model = model or load_synthetic_model()
    case = model.case(wod_deg)
    nodes = case.correction_omega
    flat = _with_case(model, wod_deg, length_scale=float(length_scale),
                      sigma=MappingProxyType({c: 1.0 for c in CALIBRATED}),
                      correction_db=MappingProxyType({c: np.zeros(nodes.size) for c in CALIBRATED}))
    runs = _gust_runs(flat, wod_deg, seeds, duration)
    out = {}
    for c in CALIBRATED:
        spec = autospectrum([g.t for g in runs], [g[c] for g in runs], windows_s=CAL_WINDOWS, omega=nodes)
        out[c] = _smooth(10 * np.log10(spec.psd), 5)
    return out


def derive_calibration(wod_deg: float, *, lengths=(40.0,), base_seeds=BASE_SEEDS, refine_seeds=REFINE_SEEDS,
                       duration: float = 300.0, refine: bool = True, model=None) -> dict:
    """Re-derive ``sigma_c`` and the correction of ``synthetic.toml`` from the given seeds.

    Parameters
    ----------
    wod_deg : float
        0 or 30.
    lengths : sequence of float
        Length scales to try [ft] (the file's method tried 40, 80, 120, 240 and kept the one with
        the smallest rms correction over the band; the default re-runs only 40 ft).
    base_seeds, refine_seeds : sequence of int
        Seeds of steps (1) and (3).
    duration : float
        Record length of each seed [s].
    refine : bool
        Do step (3).
    model : SyntheticModel, optional
        Supplies everything else (mean flow, envelope, grid); default the shipped file.

    Returns
    -------
    dict
        ``length_scale``, ``rms_before_db`` {L: {c: rms}}, ``sigma`` {c: ft/s},
        ``correction_db`` {c: array at the nodes}, ``omega`` (nodes) and the stored values
        (``stored_sigma``, ``stored_correction_db``) for comparison.
    """
    model = model or load_synthetic_model()
    case = model.case(wod_deg)
    nodes = case.correction_omega
    band = (nodes >= BAND[0]) & (nodes <= BAND[1])
    tfs = gust_filters(wod_deg)
    target = {c: 10 * np.log10(analytic_psd(tfs[c], nodes)) for c in CALIBRATED}
    trials = {}
    for L in lengths:
        B = base_spectra(wod_deg, L, base_seeds, duration, model)
        D = {c: target[c] - B[c] for c in CALIBRATED}
        mean = {c: float(np.mean(D[c][band])) for c in CALIBRATED}
        rms = {c: float(np.sqrt(np.mean((D[c][band] - mean[c]) ** 2))) for c in CALIBRATED}
        trials[float(L)] = (D, mean, rms)
    L_best = min(trials, key=lambda L: max(trials[L][2].values()))
    D, mean, _ = trials[L_best]
    sigma = {c: float(10 ** (mean[c] / 20)) for c in CALIBRATED}
    corr = {c: D[c] - mean[c] for c in CALIBRATED}
    if refine:
        trial = _with_case(model, wod_deg, length_scale=L_best, sigma=MappingProxyType(sigma),
                           correction_db=MappingProxyType(corr))
        runs = _gust_runs(trial, wod_deg, refine_seeds, duration)
        for c in CALIBRATED:
            errs = [10 * np.log10(autospectrum(g.t, g[c], windows_s=CAL_WINDOWS, omega=nodes).psd) - target[c]
                    for g in runs]
            corr[c] = corr[c] - _smooth(np.mean(errs, axis=0), 3)
    return {"wod_deg": float(wod_deg), "length_scale": L_best, "omega": nodes,
            "rms_before_db": {L: v[2] for L, v in trials.items()}, "sigma": sigma, "correction_db": corr,
            "stored_length_scale": case.length_scale, "stored_sigma": dict(case.sigma),
            "stored_correction_db": {c: np.asarray(case.correction_db[c]) for c in CALIBRATED}}


def coherent_errors(wod_deg: float, model, seeds=REFINE_SEEDS, duration: float = 300.0) -> np.ndarray:
    """Mean of the p and q dB errors against Table 5.1 at the correction nodes (mean over the
    seeds' records, 3-node smoothed): what step (4) drives to zero."""
    nodes = model.case(wod_deg).correction_omega
    tfs = gust_filters(wod_deg)
    runs = _gust_runs(model, wod_deg, seeds, duration)
    err = [np.mean([10 * np.log10(autospectrum(g.t, g[c], windows_s=CAL_WINDOWS, omega=nodes).psd)
                    - 10 * np.log10(analytic_psd(tfs[c], nodes)) for g in runs], axis=0) for c in ("p", "q")]
    return _smooth(0.5 * (err[0] + err[1]), 3)


def derive_coherent(wod_deg: float, start: float, steps=(1.0,), model=None, duration: float = 300.0) -> dict:
    """Step (4): the coherent fraction of w at the correction nodes, and w recalibrated with it.

    From a constant fraction ``start``, each step recalibrates w (steps 1-3 at the current
    fraction), measures the p and q error ``e(omega)`` (:func:`coherent_errors`) and updates
    ``1 - f <- (1 - f) 10^(-a e / 10)`` with the step's factor ``a`` (1: the full correction, as
    if the frozen part alone made the gradients), ``f`` kept in [0, 0.995]. Then w is
    recalibrated at the final fraction.

    Returns
    -------
    dict
        ``coherent`` (fractions at the nodes), ``sigma_w``, ``correction_db_w``, ``errors_db``
        (the last measured e per step).
    """
    model = model or load_synthetic_model()
    case = model.case(wod_deg)
    f = np.full(case.correction_omega.size, float(start))
    history = []

    def calibrated(frac):
        trial = _with_case(model, wod_deg, coherent=MappingProxyType({"w": frac}))
        d = derive_calibration(wod_deg, model=trial, duration=duration)
        sigma = dict(case.sigma)
        sigma["w"] = d["sigma"]["w"]
        corr = dict(case.correction_db)
        corr["w"] = d["correction_db"]["w"]
        return _with_case(trial, wod_deg, sigma=MappingProxyType(sigma), correction_db=MappingProxyType(corr)), d

    for a in steps:
        trial, _ = calibrated(f)
        e = coherent_errors(wod_deg, trial, duration=duration)
        history.append(e)
        f = 1.0 - np.clip((1.0 - f) * 10 ** (-float(a) * e / 10), 0.005, 1.0)
    _, d = calibrated(f)
    return {"wod_deg": float(wod_deg), "coherent": f, "sigma_w": d["sigma"]["w"],
            "correction_db_w": d["correction_db"]["w"], "errors_db": history}


def check_calibration(wod_deg: float, seed: int = CHECK_SEED, model=None):
    """The file's check: seed ``seed`` on the smoke grid, max |dB error| of u v w over 30 frequencies.

    Returns
    -------
    FilterComparison
    """
    model = model or load_synthetic_model()
    f = generate_airwake(wod_deg, grid="smoke", seed=seed, model=model)
    g = kinematic_equivalent_gusts(f, spot8_center(model=model), f.grid["t"])
    return compare_to_filters(g, components=CALIBRATED, band=BAND, n_omega=N_OMEGA)


def write_calibration(path: Path, derived: dict) -> Path:
    """CSV of the re-derived calibration against the stored one, per WOD, component and node."""
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["wod_deg", "component", "quantity", "omega_rad_s", "derived", "stored", "difference"])
        for wod, d in derived.items():
            w.writerow([f"{wod:g}", "", "length_scale_ft", "", d["length_scale"], d["stored_length_scale"],
                        d["length_scale"] - d["stored_length_scale"]])
            for c in CALIBRATED:
                s_new, s_old = d["sigma"][c], d["stored_sigma"][c]
                w.writerow([f"{wod:g}", c, "sigma_ft_s", "", f"{s_new:.3f}", f"{s_old:.3f}", f"{s_new - s_old:.3f}"])
                for om, a, b in zip(d["omega"], d["correction_db"][c], d["stored_correction_db"][c]):
                    w.writerow([f"{wod:g}", c, "correction_db", f"{om:.4g}", f"{a:.2f}", f"{b:.2f}", f"{a - b:.2f}"])
    return path


# ============================================================================ driver
def run(out_dir, *, smoke: bool = False, seed: int = CHECK_SEED, duration: float | None = None,
        netcdf: bool = True, calibrate: bool = False, lengths=(40.0,), progress=None) -> dict:
    """Run the study and write its outputs into ``out_dir``.

    Parameters
    ----------
    out_dir : str or pathlib.Path
        Output folder (created).
    smoke : bool
        Smoke grid (9 x 9 x 4 at 10 ft, 300 s) instead of the default grid (41 x 15 x 12 at 10 ft).
    seed : int
        Generator seed (7: the file's check seed, not used in the calibration).
    duration : float, optional
        Record length [s] (default 300 s in both modes).
    netcdf : bool
        Write the fields as NetCDF.
    calibrate : bool
        Also re-derive the calibration (:func:`derive_calibration`, about 40 s per WOD and
        length scale) and write ``calibration.csv``.
    lengths : sequence of float
        Length scales for the re-derivation [ft].
    progress : heliship.synthesis.Progress, optional
        Where to report the phases.

    Returns
    -------
    dict
        Paths written, the dB errors ``{wod: {component: max_abs_db}}`` and timings [s].
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    t_start = time.perf_counter()
    say = progress.phase if progress is not None else (lambda msg: None)
    model = load_synthetic_model()
    center = spot8_center(model=model)
    comparisons, spectra, files, timing = {}, {}, {}, {}
    for wod in WODS:
        t0 = time.perf_counter()
        say(f"WOD {wod:g} deg: generating the airwake")
        field = generate(wod, smoke=smoke, seed=seed, duration=duration, model=model)
        timing[f"generate_wod{wod:g}_s"] = time.perf_counter() - t0
        t0 = time.perf_counter()
        say(f"WOD {wod:g} deg: equivalent gusts and spectra")
        _, comparisons[wod], spectra[wod] = compare(field, center)
        timing[f"gusts_spectra_wod{wod:g}_s"] = time.perf_counter() - t0
        if netcdf:
            files[f"airwake_wod{wod:g}"] = str(field.to_netcdf(out / f"airwake_wod{wod:g}.nc"))
        del field
    files["errors_db"] = str(write_errors(out / "errors_db.csv", comparisons))
    files["psd"] = str(write_psd(out / "psd.csv", comparisons))
    size = "smoke grid 9x9x4" if smoke else "default grid 41x15x12"
    files["spectra"] = str(plot_spectra(out / "spectra.png", spectra,
                                        title=f"Kinematic equivalent gusts at spot 8, 17 ft above deck, 30 kt "
                                              f"({size}, seed {seed}) vs Table 5.1"))
    errors = {wod: {c: cmp.max_abs_db[c] for c in COMPONENTS} for wod, cmp in comparisons.items()}
    if calibrate:
        t0 = time.perf_counter()
        say("re-deriving the calibration")
        derived = {wod: derive_calibration(wod, lengths=lengths, model=model) for wod in WODS}
        files["calibration"] = str(write_calibration(out / "calibration.csv", derived))
        timing["calibration_s"] = time.perf_counter() - t0
    timing["total_s"] = time.perf_counter() - t_start
    summary = {"smoke": smoke, "seed": seed, "max_abs_db": {f"{k:g}": v for k, v in errors.items()},
               "timing_s": timing, "files": files}
    write_json(out / "summary.json", summary)
    files["summary"] = str(out / "summary.json")
    return summary


def main(argv: list[str] | None = None) -> int:
    """``heliship design airwake_spot8 [--smoke] [-o DIR] ...``: 0 on success, 1 on failure."""
    from heliship.errors import HelishipError
    from heliship.synthesis import Progress

    ap = argparse.ArgumentParser(prog="heliship design airwake_spot8", description=DESCRIPTION)
    ap.add_argument("--smoke", action="store_true", help="smoke grid (9x9x4)")
    ap.add_argument("-o", "--output", default="out/airwake_spot8", help="output folder (default out/airwake_spot8)")
    ap.add_argument("--seed", type=int, default=CHECK_SEED, help="generator seed (default 7, the check seed)")
    ap.add_argument("--duration", type=float, default=None, help="record length [s] (default 300)")
    ap.add_argument("--no-netcdf", action="store_true", help="do not write the fields (default grid: 266 MB each)")
    ap.add_argument("--calibrate", action="store_true", help="re-derive the synthetic.toml calibration (slow)")
    ap.add_argument("--lengths", type=float, nargs="+", default=[40.0],
                    help="length scales [ft] tried by --calibrate (the file's method: 40 80 120 240)")
    ap.add_argument("-q", "--quiet", action="store_true", help="no progress lines")
    a = ap.parse_args(argv)
    try:
        with Progress("airwake_spot8", quiet=a.quiet) as pr:
            s = run(a.output, smoke=a.smoke, seed=a.seed, duration=a.duration, netcdf=not a.no_netcdf,
                    calibrate=a.calibrate, lengths=tuple(a.lengths), progress=pr)
    except HelishipError as exc:
        print(f"airwake_spot8: error: {str(exc).splitlines()[0]}", file=sys.stderr)
        return 1
    for wod, errs in s["max_abs_db"].items():
        print(f"WOD {wod:>2} deg  max |dB error| 0.4-10 rad/s: "
              + ", ".join(f"{c} {e:.2f}" for c, e in errs.items()))
    print(f"written to {a.output} in {s['timing_s']['total_s']:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
