"""Tables, summary and sentences of the chapter 4 study (from the flown runs; see :mod:`.analysis`)."""

from __future__ import annotations

import math

import numpy as np

from heliship.plotting.flights import STICKS

from . import analysis as an

AXIS = {"delta_lat": "lateral", "delta_lon": "longitudinal", "delta_col": "collective", "delta_ped": "pedal"}


def _by(flown, group):
    return {c: runs for c, runs in flown.items() if c.group == group}


def _find(flown, **kw):
    for c, runs in flown.items():
        if all(getattr(c, k) == v for k, v in kw.items()):
            return c, runs
    return None, []


def _ratio(a, b):
    return a / b if (b and np.isfinite(a) and np.isfinite(b) and b > 0) else math.nan


# --------------------------------------------------------------------------- tables
def runs_table(flown):
    import pandas as pd

    rows = []
    for c, runs in flown.items():
        for r in runs:
            row = {"case": c.name, "group": c.group, "task": c.task, "wod_deg": c.wod_deg, "airwake": c.airwake,
                   "pilot": c.pilot, "airwake_start_s": r.airwake_start_s, "seed": r.seed,
                   "completed": not r.diverged, "t_end_s": float(r.simulation.t[-1]),
                   "divergence": "" if not r.diverged else r.divergence.get("message", "").splitlines()[0],
                   "max_position_error_ft": r.tracking.max_position_error,
                   "rms_position_error_ft": an.rms_position_error(r)}
            row.update({f"max_error_{k}_ft": v for k, v in an.phase_errors(r).items()})
            row.update({f"min_margin_{k}": v for k, v in an.min_margins(r).items()})
            act = an.deck_activity(r)
            if act:
                row.update({f"deck_activity_{k}_pct": v for k, v in act.items()})
            row["domain_entries_s"] = " ".join(f"{v:.2f}" for v in r.crossings.entries)
            row["domain_exits_s"] = " ".join(f"{v:.2f}" for v in r.crossings.exits)
            row["wall_time_s"] = r.wall_time_s
            rows.append(row)
    return pd.DataFrame(rows)


def airwake_table(flown):
    """Per task and WOD: how far the steady and time-varying runs are from the no-airwake run."""
    import pandas as pd

    rows = []
    for c, runs in _by(flown, "airwake").items():
        if c.airwake == "none":
            continue
        ref_c, ref = _find(flown, group="airwake", task=c.task, wod_deg=c.wod_deg, airwake="none")
        ref = an.ok_runs(ref)
        for r in an.ok_runs(runs):
            if not ref:
                continue
            task = r.setup.build_task()
            win = an.hover_window(task, _domain(r))
            d = an.case_differences(ref[0], r, window=win)
            rows.append({"task": c.task, "wod_deg": c.wod_deg, "airwake": c.airwake,
                         "airwake_start_s": r.airwake_start_s, **d})
    return pd.DataFrame(rows)


def _domain(run):
    if getattr(run, "domain", None) is not None:
        return run.domain
    from heliship.tasks.fly import prepare

    return prepare(run.setup).domain


def hover_table(flown):
    """Attitude excursions and pilot activity near hover inside the domain, per case (mean over runs)."""
    import pandas as pd

    rows = []
    for c, runs in _by(flown, "airwake").items():
        ok = an.ok_runs(runs)
        if not ok:
            continue
        task = ok[0].setup.build_task()
        win = an.hover_window(task, _domain(ok[0]))
        t_end = min(float(r.simulation.t[-1]) for r in ok)
        if win is not None:
            win = (win[0], min(win[1], t_end))
        row = {"task": c.task, "wod_deg": c.wod_deg, "airwake": c.airwake, "n_runs": len(ok),
               "window_start_s": win[0] if win else math.nan, "window_end_s": win[1] if win else math.nan}
        if an._window_ok(win):
            row.update(an.mean_dicts([an.excursions(r, win) for r in ok]))
        rows.append(row)
    return pd.DataFrame(rows)


def wod_table(flown):
    """0.2-2 Hz pilot activity over the deck at 30 and 0 deg WOD (time-varying airwake, mean over runs)."""
    import pandas as pd

    rows = []
    pairs = [("departure", "airwake", "departure"), ("approach", "airwake", "approach"),
             ("jship", "jship", None)]
    for label, group, task in pairs:
        acts = {}
        for wod in (0.0, 30.0):
            kw = {"group": group, "wod_deg": wod, "airwake": "time-varying"}
            if task:
                kw["task"] = task
            c, runs = _find(flown, **kw)
            a = [x for x in (an.deck_activity(r) for r in an.ok_runs(runs)) if x]
            acts[wod] = an.mean_dicts(a) if a else None
        if acts[0.0] and acts[30.0]:
            for ax in STICKS:
                rows.append({"task": label, "axis": ax, "activity_0deg_pct": acts[0.0][ax],
                             "activity_30deg_pct": acts[30.0][ax],
                             "ratio_30_to_0": _ratio(acts[30.0][ax], acts[0.0][ax])})
    return pd.DataFrame(rows)


def tracking_table(flown, group="tracking"):
    """relaxed / normal / tight: rms position error and 0.2-2 Hz activity over the deck, compared over
    the seconds every preset's record covers (a run stopped at a stop is kept up to there)."""
    import pandas as pd

    from heliship.plotting.flights import flight_signals
    from heliship.tasks.metrics import control_activity

    cases = [(c, runs) for c, runs in _by(flown, group).items() if runs]
    if not cases:
        return pd.DataFrame()
    t_common = min(min(float(r.simulation.t[-1]) for r in runs) for _, runs in cases)
    seg = cases[0][1][0].setup.build_task().deck_interval() or (0.0, t_common)
    seg = (seg[0], min(seg[1], t_common))
    rows = []
    for c, runs in cases:
        row = {"pilot": c.pilot, "n_runs": len(runs), "n_diverged": sum(r.diverged for r in runs),
               "t_end_s": float(np.mean([r.simulation.t[-1] for r in runs])), "t_common_s": t_common,
               "rms_position_error_ft": float(np.mean([an.rms_position_error(r, (0.0, t_common)) for r in runs])),
               "rms_position_error_deck_ft": float(np.mean([an.rms_position_error(r, seg) for r in runs])),
               "max_position_error_ft": float(np.mean([r.tracking.max_position_error for r in runs]))}
        if seg[1] - seg[0] >= an.MIN_WINDOW_S:
            acts = []
            for r in runs:
                sg = flight_signals(r)
                acts.append(control_activity(sg["t"], {a: sg[a] for a in STICKS}, axes=STICKS, window=seg).rms_bandpass)
            row.update({f"activity_{k}_pct": v for k, v in an.mean_dicts(acts).items()})
            row["deck_window_s"] = f"{seg[0]:.1f}-{seg[1]:.1f}"
        rows.append(row)
    return pd.DataFrame(rows).set_index("pilot")


def jship_spectra(flown, smoke):
    """The JSHIP approaches: composite autospectra of the pilot inputs over the deck, averaged over runs."""
    from heliship.plotting.flights import flight_signals
    from heliship.tasks.metrics import pilot_input_autospectra

    out = {}
    for c, runs in _by(flown, "jship").items():
        ok = an.ok_runs(runs)
        if not ok:
            continue
        seg = deck_segment(ok[0], smoke)
        sig = [flight_signals(r) for r in ok]
        out[c.task] = pilot_input_autospectra([s["t"] for s in sig], [{a: s[a] for a in STICKS} for s in sig],
                                              segment=seg)
    return out


def deck_segment(run, smoke):
    """The deck segment of a run's task, cut to the record; the whole record if it never reaches it."""
    task = run.setup.build_task()
    seg = task.deck_interval()
    t1 = float(run.simulation.t[-1])
    if seg is None or seg[0] >= t1 - 3.0:
        return (0.0, t1)
    return (seg[0], min(seg[1], t1))


def tables(flown, smoke):
    import pandas as pd

    spectra = jship_spectra(flown, smoke)
    rows, psd = [], []
    for task, sp in spectra.items():
        split = an.band_split(sp)
        order = sp.dominant_axes()
        for ax, v in split.items():
            rows.append({"task": task, "axis": ax, "rank_0.2_2_hz": order.index(ax) + 1, **v})
        for ax, s in sp.spectra.items():
            for w, p, ok in zip(s.omega, s.psd, s.valid):
                psd.append({"task": task, "axis": ax, "omega_rad_s": w, "f_hz": w / (2 * math.pi),
                            "psd_db": 10 * math.log10(p) if p > 0 else math.nan, "valid": bool(ok)})
    return {"runs": runs_table(flown), "airwake_cases": airwake_table(flown), "hover": hover_table(flown),
            "wod": wod_table(flown), "tracking": tracking_table(flown),
            "tracking_hover": tracking_table(flown, "tracking_hover"),
            "jship_spectra": pd.DataFrame(rows), "spectra_db": pd.DataFrame(psd), "_spectra": spectra}


# --------------------------------------------------------------------------- summary
def _not_flown():
    return an.NOT_FLOWN

def _records(df):
    if df is None or df.empty:
        return []
    return (df.reset_index() if df.index.name is not None or df.index.nlevels > 1 else df).to_dict(orient="records")


def summary(flown, tabs, smoke):
    runs = tabs["runs"]
    out = {"size": "smoke" if smoke else "full",
           "runs": {"total": int(len(runs)), "diverged": int((~runs["completed"]).sum()) if len(runs) else 0,
                    "per_case": {c.name: len(r) for c, r in flown.items()}},
           "airwake_starts_s": sorted({float(s) for c in flown for s in c.starts}),
           "airwake": "heliship synthetic airwake, level " + ", ".join(sorted(
               {str(r.setup.airwake_level) for rs in flown.values() for r in rs})) + " (heliship.airwake.level)",
           "pilot": "OCM presets of models/pilot/presets.toml through the SAS flown",
           "sas": sorted({getattr(c, "sas", "baseline") for c in flown}),
           "completion": _records(runs[["case", "airwake_start_s", "completed", "t_end_s", "divergence",
                                        "max_position_error_ft"]
                                       + [c for c in runs.columns if c.startswith("min_margin_")]]) if len(runs) else [],
           "not_flown": dict(_not_flown()),
           "worst": {}}
    if len(runs):
        mm = [c for c in runs.columns if c.startswith("min_margin_pilot_")]
        mt = [c for c in runs.columns if c.startswith("min_margin_total_")]
        out["worst"] = {"max_position_error_ft": float(runs["max_position_error_ft"].max()),
                        "max_position_error_case": str(runs.loc[runs["max_position_error_ft"].idxmax(), "case"]),
                        "min_margin_pilot_pct": {c[len("min_margin_pilot_"):-4]: float(runs[c].min()) for c in mm},
                        "min_margin_total_pct": {c[len("min_margin_total_"):-4]: float(runs[c].min()) for c in mt}}
    # finding 1: close trajectories
    aw = tabs["airwake_cases"]
    out["trajectories_close"] = _records(aw.groupby(["task", "wod_deg", "airwake"]).max(numeric_only=True)
                                         .drop(columns=["airwake_start_s"], errors="ignore")) if len(aw) else []
    # finding 2: time-varying vs steady near hover
    hv = tabs["hover"]
    f2 = []
    if len(hv):
        for (task, wod), g in hv.groupby(["task", "wod_deg"]):
            g = g.set_index("airwake")
            if not {"steady", "time-varying"} <= set(g.index) or "std_phi_deg" not in g.columns:
                continue
            row = {"task": task, "wod_deg": wod, "window_s": [g.loc["steady", "window_start_s"],
                                                            g.loc["steady", "window_end_s"]]}
            for k in [c for c in g.columns if c.startswith(("std_", "band_", "activity_"))]:
                row[f"{k}_ratio_tv_to_steady"] = _ratio(g.loc["time-varying", k], g.loc["steady", k])
            f2.append(row)
    out["time_varying_vs_steady_near_hover"] = f2
    out["wod_30_vs_0_deck_activity"] = _records(tabs["wod"])
    out["tight_vs_relaxed"] = _tradeoff(tabs["tracking"])
    out["tight_vs_relaxed_hover"] = _tradeoff(tabs["tracking_hover"])
    out["jship_spectra"] = _records(tabs["jship_spectra"])
    out["jship_dominant_axes"] = {t: sp.dominant_axes() for t, sp in tabs["_spectra"].items()}
    return out


def _tradeoff(tk):
    """Ratios of rms position error and 0.2-2 Hz activity between the presets flown."""
    f4 = {}
    if not len(tk):
        return f4
    acts = [c for c in tk.columns if c.startswith("activity_")]
    for lo, hi in (("relaxed", "tight"), ("normal", "tight"), ("relaxed", "normal")):
        if {lo, hi} <= set(tk.index):
            f4[f"rms_error_ratio_{lo}_to_{hi}"] = _ratio(tk.loc[lo, "rms_position_error_ft"],
                                                         tk.loc[hi, "rms_position_error_ft"])
            f4[f"activity_ratio_{hi}_to_{lo}"] = {a[9:-4]: _ratio(tk.loc[hi, a], tk.loc[lo, a]) for a in acts}
    f4["presets"] = list(tk.index)
    f4["compared_over_s"] = [0.0, float(tk["t_common_s"].iloc[0])]
    f4["diverged"] = {p: int(v) for p, v in tk["n_diverged"].items()}
    f4["table"] = _records(tk)
    return f4


# --------------------------------------------------------------------------- sentences
def _f(v, fmt=".2f"):
    return "n/a" if v is None or (isinstance(v, float) and not math.isfinite(v)) else format(v, fmt)


def sentences(s):
    """The measured findings as Markdown (what the README quotes)."""
    L = [f"# shipboard_ch4: measured findings ({s['size']} run)", ""]
    r = s["runs"]
    L.append(f"- {r['total']} runs, {r['diverged']} diverged; airwake starts {s['airwake_starts_s']} s; {s['airwake']}.")
    for name, why in s.get("not_flown", {}).items():
        L.append(f"- Not flown: {name}: {why}")
    w = s.get("worst", {})
    if w:
        L.append(f"- Largest position error of any run: {_f(w['max_position_error_ft'], '.1f')} ft "
                 f"({w['max_position_error_case']}); smallest margin of the pilot's stick to a stop per axis [%]: "
                 + ", ".join(f"{AXIS.get(k, k)} {_f(v, '.1f')}" for k, v in w["min_margin_pilot_pct"].items())
                 + "; of the total stick (pilot + SAS): "
                 + ", ".join(f"{AXIS.get(k, k)} {_f(v, '.1f')}" for k, v in w["min_margin_total_pct"].items()) + ".")
    L += ["", "## Trajectories and velocities between airwake cases", ""]
    for row in s["trajectories_close"]:
        L.append(f"- {row['task']} {row['wod_deg']:g} deg, {row['airwake']} vs none: paths within "
                 f"{_f(row['max_dposition_ft'], '.1f')} ft, NED velocities within {_f(row['max_dvelocity_fps'], '.1f')} ft/s, "
                 f"roll/pitch differ by up to {_f(row['max_dattitude_deg'], '.1f')} deg.")
    L += ["", "## Time-varying vs steady airwake near hover inside the domain (ratio tv / steady)", ""]
    for row in s["time_varying_vs_steady_near_hover"]:
        L.append(f"- {row['task']} {row['wod_deg']:g} deg, {row['window_s'][0]:.1f}-{row['window_s'][1]:.1f} s: "
                 "attitude std phi/theta/psi x" + "/".join(_f(row.get(f"std_{a}_ratio_tv_to_steady"))
                                                            for a in an.ATTITUDES)
                 + ", 0.2-2 Hz pilot activity lat/lon/col/ped x"
                 + "/".join(_f(row.get(f"activity_{a}_pct_ratio_tv_to_steady")) for a in STICKS) + ".")
    L += ["", "## 30 vs 0 deg WOD: 0.2-2 Hz pilot activity over the deck (time-varying airwake)", ""]
    for row in s["wod_30_vs_0_deck_activity"]:
        L.append(f"- {row['task']} {AXIS[row['axis']]}: {_f(row['activity_0deg_pct'], '.3f')} % at 0 deg, "
                 f"{_f(row['activity_30deg_pct'], '.3f')} % at 30 deg: ratio {_f(row['ratio_30_to_0'])}.")
    for key, what in (("tight_vs_relaxed", "approach, 30 deg WOD"), ("tight_vs_relaxed_hover", "station-keeping, 30 deg WOD")):
        t = s.get(key) or {}
        L += ["", f"## Tracking precision ({what}, time-varying airwake; presets flown: {t.get('presets', [])})", ""]
        if t:
            L.append(f"- compared over {t['compared_over_s'][0]:g}-{t['compared_over_s'][1]:.1f} s (the seconds every "
                     f"record covers); runs stopped at a stop: {t['diverged']}.")
        for lo, hi in (("relaxed", "tight"), ("normal", "tight"), ("relaxed", "normal")):
            if f"rms_error_ratio_{lo}_to_{hi}" in t:
                L.append(f"- rms position error {lo} / {hi} = {_f(t[f'rms_error_ratio_{lo}_to_{hi}'])}; 0.2-2 Hz "
                         f"activity {hi} / {lo}: " + ", ".join(f"{AXIS.get(k, k)} {_f(v)}"
                                                             for k, v in t[f"activity_ratio_{hi}_to_{lo}"].items()) + ".")
    L += ["", "## JSHIP approaches: pilot-input autospectra over the deck", ""]
    for task, order in s["jship_dominant_axes"].items():
        rows = [x for x in s["jship_spectra"] if x["task"] == task]
        L.append(f"- {task}: axes by 0.2-2 Hz activity: " + " > ".join(AXIS[a] for a in order) + "; rms 0.2-1.8 Hz [%]: "
                 + ", ".join(f"{AXIS[x['axis']]} {_f(x['rms_0.2_1.8_hz_pct'], '.3f')}" for x in rows)
                 + "; share of the 0.2-2 Hz variance above 1 Hz: "
                 + ", ".join(f"{AXIS[x['axis']]} {_f(x['share_above_1_hz'])}" for x in rows) + ".")
    return "\n".join(L) + "\n"
