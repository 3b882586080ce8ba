"""The sas_in_the_loop recipe's files: tables, spectra, histories and figures from the flown cases."""

from __future__ import annotations


import numpy as np
import pandas as pd

from .analysis import (BAND_RAD_S, OMEGA, PREDICTION_BAND_RAD_S, RATES, SAS, SMOKE_WINDOWS_S, STICKS, WINDOWS_S,
                       band_db, predicted_loop_psd, prediction_error, spectra, within_3db_fraction)

SIGNALS = RATES + STICKS + SAS
CASE_FIELDS = ("law", "wod_deg", "gusts", "level", "pilot")   # the order of a case key
UNITS = {**{s: "deg/s" for s in RATES}, **{s: "%" for s in STICKS + SAS}}


def _key_label(key):
    law, wod, gusts, level, pil = key
    return f"{law}, {pil} pilot, {wod:g} deg WOD, {gusts}, {level}"


def case_table(rows):
    """``cases.csv``: the runs of each case averaged (numbers), with the count of runs that stopped."""
    df = pd.DataFrame(rows)
    keys = ["law", "pilot", "wod_deg", "gusts", "level"]
    num = [c for c in df.columns if c not in keys and df[c].dtype.kind in "fi" and c not in ("run", "seed")]
    g = df.groupby(keys, sort=False)
    out = g[num].mean(numeric_only=True)
    out["runs"] = g.size()
    out["stopped"] = g["diverged"].sum().astype(int)
    out["first_stop_s"] = g["stop_time_s"].min()
    out["stop_signals"] = g["stop_signal"].agg(lambda s: ", ".join(sorted({v for v in s if v})))
    return out.drop(columns=[c for c in ("diverged", "airwake_start_s", "level_factor") if c in out]).reset_index()


def spectra_of(cases, windows_s):
    """Case key -> signal -> Autospectrum (None where no run flew its whole hold)."""
    return {key: {s: spectra(recs, s, windows_s) for s in SIGNALS} for key, recs in cases.items()}


def db_table(specs):
    """``db_change.csv``: per case and signal, the 1-10 rad/s variance against the baseline's, dB."""
    rows = []
    for key, sp in specs.items():
        law, wod, gusts, level, pil = key
        base = specs.get(("baseline", wod, gusts, level, pil))
        if law == "baseline" or base is None:
            continue
        for s in RATES + STICKS:
            rows.append({"law": law, "pilot": pil, "wod_deg": wod, "gusts": gusts, "level": level, "signal": s,
                         "unit": UNITS[s], "band_rad_s": f"{BAND_RAD_S[0]:g}-{BAND_RAD_S[1]:g}",
                         "change_db": band_db(sp[s], base[s])})
    return pd.DataFrame(rows)


def loop_predictions(loops, levels):
    """(law, WOD, level, pilot) -> the flown loop's predicted PSDs (:func:`.analysis.predicted_loop_psd`),
    for every stable loop and level."""
    out = {}
    for (law, pil, wod), loop in loops.items():
        for lev, factor in levels:
            pred = predicted_loop_psd(loop, factor)
            if pred is not None:
                out[(law, wod, lev, pil)] = pred
    return out


def prediction_table(specs, predictions, pilot_predictions=None):
    """``prediction.csv``: the linear predictions against the Table 5.1 runs per law, pilot, WOD and
    signal. ``model`` ``sas_only``: the linear design's (the SAS closed on the 24-state model, no
    pilot; the rates); ``flown_loop``: the loop flown linearised at the start (aircraft, SAS and
    pilot; the rates and the pilot's sticks). Mean and largest difference (measured over
    predicted, dB) and the fraction of frequencies within 3 dB over 0.5-10 rad/s."""
    rows = []
    band = f"{PREDICTION_BAND_RAD_S[0]:g}-{PREDICTION_BAND_RAD_S[1]:g}"
    for key, sp in specs.items():
        law, wod, gusts, level, pil = key
        if gusts != "table51":
            continue
        cands = []
        if (law, wod, level) in predictions:
            cands.append(("sas_only", predictions[(law, wod, level)], RATES))
        if pilot_predictions and (law, wod, level, pil) in pilot_predictions:
            cands.append(("flown_loop", pilot_predictions[(law, wod, level, pil)], RATES + STICKS))
        for model, pred, signals in cands:
            for s in signals:
                mean_db, worst_db = prediction_error(pred[s], sp[s])
                rows.append({"law": law, "pilot": pil, "wod_deg": wod, "level": level, "model": model, "signal": s,
                             "band_rad_s": band, "mean_db": mean_db, "largest_db": worst_db,
                             "fraction_within_3db": within_3db_fraction(pred[s], sp[s]),
                             "within_3db": bool(np.isfinite(worst_db) and abs(worst_db) <= 3.0)})
    return pd.DataFrame(rows)


def loop_table(loops, runs):
    """``loops.csv``: per law, pilot and WOD the modes of the loop flown (aircraft, SAS, pilot)
    linearised at the start: the largest real part, the count of unstable modes, the most unstable
    one (real part, damped frequency, the states it lives in), against how the uniform-wind runs
    of that loop ended (Table 5.1 gusts at every level: runs and stops)."""
    rows = []
    for (law, pil, wod), (lm, _) in loops.items():
        un = lm.unstable()
        top = un.iloc[0] if len(un) else None
        flown = runs[(runs.law == law) & (runs.pilot == pil) & (runs.wod_deg == wod) & (runs.gusts == "table51")
                     & (runs.run >= 0)]
        rows.append({"law": law, "pilot": pil, "wod_deg": wod, "max_real_1_s": lm.max_real,
                     "unstable_modes": int(len(un)),
                     "top_real_1_s": np.nan if top is None else float(top.real_1_s),
                     "top_omega_d_rad_s": np.nan if top is None else float(top.omega_d_rad_s),
                     "top_time_to_double_s": np.nan if top is None else float(top.time_to_double_s),
                     "top_states": "" if top is None else top.states,
                     "table51_runs": int(len(flown)), "table51_stopped": int(flown.diverged.sum())})
    return pd.DataFrame(rows)


def spectra_dataset(specs, predictions, pilot_predictions=None):
    """``spectra.nc``: every composite autospectrum (NaN where not valid or not flown) and the predictions."""
    import xarray as xr

    keys = list(specs)
    coords = {"case": np.arange(len(keys)), "omega": OMEGA}
    ds = xr.Dataset(coords=coords)
    ds["omega"].attrs.update(units="rad/s", long_name="frequency")
    for i, field in enumerate(CASE_FIELDS):
        ds[field] = ("case", np.array([k[i] for k in keys]))
    ds["wod_deg"].attrs["units"] = "deg"
    for s in SIGNALS:
        arr = np.full((len(keys), OMEGA.size), np.nan)
        for i, k in enumerate(keys):
            a = specs[k][s]
            if a is not None:
                arr[i] = np.where(a.valid, a.psd, np.nan)
        ds[f"psd_{s}"] = (("case", "omega"), arr, {"units": f"({UNITS[s]})^2/(rad/s)",
                                                   "long_name": f"composite autospectrum of {s} (one-sided)"})
    for s in RATES:
        arr = np.full((len(keys), OMEGA.size), np.nan)
        for i, k in enumerate(keys):
            p = predictions.get((k[0], k[1], k[3]))
            if p is not None:
                arr[i] = p[s]
        ds[f"predicted_psd_{s}"] = (("case", "omega"), arr, {
            "units": "(deg/s)^2/(rad/s)", "long_name": f"linear prediction of the {s} PSD (SAS closed, no pilot)"})
    for s in RATES + STICKS:
        arr = np.full((len(keys), OMEGA.size), np.nan)
        for i, k in enumerate(keys):
            p = (pilot_predictions or {}).get((k[0], k[1], k[3], k[4]))
            if p is not None and k[2] == "table51":
                arr[i] = p[s]
        ds[f"flown_loop_psd_{s}"] = (("case", "omega"), arr, {
            "units": f"({UNITS[s]})^2/(rad/s)",
            "long_name": f"{s} PSD of the flown loop (aircraft, SAS, pilot) linearised at the start, Table 5.1 gusts"})
    ds.attrs.update(conventions="one-sided PSD in rad/s: integral over omega = variance", source="heliship")
    return ds


def histories_dataset(cases):
    """``histories.nc``: the hold of every run that flew it (float32; runs padded with NaN)."""
    import xarray as xr

    keys = [k for k, recs in cases.items() if recs]
    if not keys:
        return None
    n_run = max(len(cases[k]) for k in keys)
    n_t = max(len(r["t"]) for k in keys for r in cases[k])
    dt = float(np.diff(cases[keys[0]][0]["t"][:2])[0]) if n_t > 1 else 0.01
    ds = xr.Dataset(coords={"case": np.arange(len(keys)), "run": np.arange(n_run), "t": np.arange(n_t) * dt})
    ds["t"].attrs.update(units="s", long_name="time from the start of the hold")
    for i, field in enumerate(CASE_FIELDS):
        ds[field] = ("case", np.array([k[i] for k in keys]))
    for s in SIGNALS:
        arr = np.full((len(keys), n_run, n_t), np.nan, np.float32)
        for i, k in enumerate(keys):
            for j, r in enumerate(cases[k]):
                v = np.degrees(r[s]) if s in RATES else r[s]
                arr[i, j, :len(v)] = v
        ds[s] = (("case", "run", "t"), arr, {"units": UNITS[s]})
    return ds


def _save(fig, folder, name):
    """Lay out, write ``folder/name`` and close a figure; returns the name."""
    import matplotlib.pyplot as plt

    fig.tight_layout()
    fig.savefig(folder / name, dpi=90)
    plt.close(fig)
    return name


def figures(folder, cases, specs, predictions, laws, pilot_predictions=None):
    """Time histories (one run), spectra and the prediction, per WOD and turbulence, for each pilot."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    folder.mkdir(exist_ok=True)
    written = []
    groups = sorted({(k[1], k[2], k[3], k[4]) for k in cases})
    colors = dict(zip(laws, ("k", "tab:blue", "tab:red", "tab:green", "tab:orange")))
    for wod, gusts, level, pil in groups:
        tag = f"wod{wod:g}_{gusts}_{level}_{pil}"
        fig, axes = plt.subplots(len(SIGNALS), 1, figsize=(9, 16), sharex=True)
        for law in laws:
            recs = cases.get((law, wod, gusts, level, pil)) or []
            if not recs:
                continue
            r = recs[0]
            for ax, s in zip(axes, SIGNALS):
                v = np.degrees(r[s]) if s in RATES else r[s]
                ax.plot(r["t"], v, color=colors[law], lw=0.8, label=law)
        for ax, s in zip(axes, SIGNALS):
            ax.set_ylabel(f"{s} [{UNITS[s]}]", fontsize=8)
            ax.grid(True)
        axes[0].legend(fontsize=7, ncol=4)
        axes[-1].set_xlabel("time in the hold [s]")
        fig.suptitle(f"Station keeping over spot 8, 30 kt, {wod:g} deg WOD, {gusts}, level {level}, {pil} pilot "
                     f"(first run)", fontsize=9)
        written.append(_save(fig, folder, f"histories_{tag}.png"))
        fig, axes = plt.subplots(2, 4, figsize=(15, 6.5), sharex=True)
        for ax, s in zip(axes.ravel(), RATES + STICKS):
            for law in laws:
                a = specs.get((law, wod, gusts, level, pil), {}).get(s)
                if a is None:
                    continue
                ax.semilogx(a.omega[a.valid], 10 * np.log10(a.psd[a.valid]), color=colors[law], lw=1, label=law)
                p = predictions.get((law, wod, level))
                if s in RATES and p is not None and gusts == "table51":
                    ax.semilogx(OMEGA, 10 * np.log10(p[s]), color=colors[law], lw=0.8, ls=":")
                q = (pilot_predictions or {}).get((law, wod, level, pil))
                if q is not None and gusts == "table51":
                    ax.semilogx(OMEGA, 10 * np.log10(q[s]), color=colors[law], lw=0.8, ls="--")
            ax.axvspan(*BAND_RAD_S, color="0.92", zorder=0)
            ax.set_title(f"{s} [{UNITS[s]}]", fontsize=9)
            ax.set_ylabel("PSD [dB re unit^2/(rad/s)]", fontsize=7)
            ax.grid(True, which="both")
        axes.ravel()[-1].axis("off")
        axes[0, 0].legend(fontsize=7)
        for ax in axes[1]:
            ax.set_xlabel("frequency [rad/s]")
        fig.suptitle(f"Composite autospectra, {wod:g} deg WOD, {gusts}, level {level}, {pil} pilot "
                     f"(dotted: linear design, SAS closed, no pilot; dashed: the flown loop linearised, with the pilot; "
                     f"shaded: 1-10 rad/s)", fontsize=9)
        written.append(_save(fig, folder, f"spectra_{tag}.png"))
    return written


def write(folder, cases, rows, laws, levels, predictions, pilot_tables, loops=None, *, smoke=False):
    """Write every file of the recipe into ``folder``; returns the summary dict (without wall times)."""
    runs = pd.DataFrame(rows)
    if pilot_tables:
        cols = ["law", "pilot", "designed_on", "vehicle", "speed_kt", "channel", "target_rad_s", "crossover_rad_s", "phase_margin_deg",
                "gain_margin_db", "bandwidth_rad_s", "met"]
        pd.concat(list(pilot_tables.values()), ignore_index=True)[cols].to_csv(folder / "pilots.csv", index=False,
                                                                             float_format="%.6g")
    runs.to_csv(folder / "runs.csv", index=False, float_format="%.6g")
    lt = loop_table(loops or {}, runs)
    lt.to_csv(folder / "loops.csv", index=False, float_format="%.6g")
    case_table(rows).to_csv(folder / "cases.csv", index=False, float_format="%.6g")
    specs = spectra_of(cases, SMOKE_WINDOWS_S if smoke else WINDOWS_S)
    db = db_table(specs)
    db.to_csv(folder / "db_change.csv", index=False, float_format="%.4g")
    pilot_pred = loop_predictions(loops or {}, levels)
    pred = prediction_table(specs, predictions, pilot_pred)
    pred.to_csv(folder / "prediction.csv", index=False, float_format="%.4g")
    spectra_dataset(specs, predictions, pilot_pred).to_netcdf(folder / "spectra.nc")
    hist = histories_dataset(cases)
    if hist is not None:
        hist.to_netcdf(folder / "histories.nc")
    figs = figures(folder / "figures", cases, specs, predictions, list(laws), pilot_pred)
    stops = runs[runs.diverged]
    return {
        "laws": {k: v[2] for k, v in laws.items()},
        "levels": {name: factor for name, factor in levels},
        "runs": int(len(runs)), "stopped": int(len(stops)),
        "stops": stops[["law", "pilot", "wod_deg", "gusts", "level", "run", "stop_time_s", "stop_signal"]]
        .to_dict("records"),
        "figures": figs,
        "loops": lt.to_dict("records"),
        "prediction_within_3db": ({m: [int(g.within_3db.sum()), int(len(g))] for m, g in pred.groupby("model")}
                                  if len(pred) else {}),
        "note": ("dB changes: 10 log10 of the 1-10 rad/s variance of the composite autospectrum against the "
                 "baseline's for the same pilot preset, WOD, turbulence and level; NaN where a case has no run "
                 "that flew its whole hold"),
    }
