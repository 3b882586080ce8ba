"""The scheduled OCM pilot flying the nonlinear UH-60A through the baseline SAS: two seed checks.

``acceleration``
    A 0-to-60 kt acceleration along a straight, level track (JSHIP preset scheduled 0-70 kt every
    10 kt, no gusts): the schedule crosses every interpolation point 10-50 kt. Per crossing the
    stick rate and the change of stick rate within 0.1 s of it, against the rest of the run (the
    transient at the switch, seed eq. 3.8), and the tracking errors.
``relaxed_vs_tight``
    Station-keeping at hover in half the seed's Table 5.1 30 deg WOD gust level (unit-variance
    samples at 100 Hz, gust seed 1, 60 s; schedule 0-30 kt), relaxed against tight (seed sec.
    4.3: larger position errors, less control activity): rms position errors, rms stick and rms
    stick in the 1.2-12 rad/s workload band (the seed's 0.2-2 Hz), and their ratios.

Written to ``-o DIR``: ``acceleration.csv`` (time history: airspeed, errors, sticks),
``crossings.csv`` (one row per crossing and stick), ``relaxed_vs_tight.csv`` (one row per preset
and signal) and ``summary.json``. ``--smoke``: a 0-20 kt acceleration over 20 s (schedule 0-30 kt)
and 20 s of station-keeping (schedule 0-10 kt): 7.6 min wall time (80 s of CPU) at load 10.
"""

from __future__ import annotations

import argparse
import shutil
import sys
import tempfile
from pathlib import Path

import numpy as np

DESCRIPTION = "OCM pilot on the nonlinear UH-60A: 0-60 kt acceleration across the schedule, relaxed against tight"

DT = 0.01
ADEQUATE = (6.0, 6.0, 4.0, 10.0)   # ADS-33E-PRF precision hover: x, y [ft], height [ft], heading [deg]
DESIRED = (3.0, 3.0, 2.0, 5.0)
GUSTS = ("u_g", "v_g", "w_g", "p_g", "q_g", "r_g")
STICKS = ("delta_lat", "delta_lon", "delta_col", "delta_ped")
ERRORS = ("x_ft", "y_ft", "z_ft", "heading_deg")
NEAR_S = 0.1                       # half-width of the window around a crossing [s]
WORKLOAD_BAND = (1.2, 12.0)        # rad/s: the seed's 0.2-2 Hz

FULL = {"accel": dict(schedule=tuple(range(0, 71, 10)), final_kt=60.0, start_s=5.0, ramp_s=60.0, duration=90.0),
        "hover": dict(schedule=(0, 10, 20, 30), duration=60.0, gust_scale=0.5)}
SMOKE = {"accel": dict(schedule=(0, 10, 20, 30), final_kt=20.0, start_s=2.0, ramp_s=15.0, duration=20.0),
         "hover": dict(schedule=(0, 10), duration=20.0, gust_scale=0.5)}


def _sas():
    from heliship.design.plants import baseline_sas
    from heliship.simulation import StateSpaceController

    return StateSpaceController(baseline_sas(), limits={k: {"position": (-10, 10)} for k in ("rsas", "psas", "ysas")},
                                name="sas")


def _gusts(duration, scale, seed=1):
    """Table 5.1 30 deg WOD gusts from the seed's unit-variance samples, 60 s in (stationary)."""
    from heliship.airwake.filters import gust_filter_ss, simulate_white_noise
    from heliship.simulation.gusts import GustSeries

    g = simulate_white_noise(gust_filter_ss(30), duration + 61.0, DT, seed=seed, noise="unit_variance")
    n = int(round(duration / DT)) + 2
    return GustSeries(g.t[:n], scale * g.y[6000:6000 + n])


def fly(model, pilot, speed_kt, duration, gust_scale=0.0, **track):
    """Fly ``pilot`` on a straight track from a trim at ``speed_kt``; returns (result, errors, sticks).

    errors: along-track, cross-track, down [ft] and heading [deg] against the reference;
    sticks: the pilot's commands [%] (before the SAS is added)."""
    import heliship
    from heliship.pilot import PilotController, StraightTrack

    tr = heliship.trim(model, speed_kt)
    x0 = dict(zip(model.state_names, tr.x))
    ref = StraightTrack(start=(x0["x"], x0["y"], x0["z"]), heading_deg=float(np.degrees(x0["psi"])),
                        speed_kt=speed_kt, **track)
    gusts = _gusts(duration, gust_scale) if gust_scale else None
    res = heliship.simulate(model, tr, duration, dt_s=DT, controller=[_sas(), PilotController(pilot, ref)],
                            gusts=gusts)
    names = list(model.state_names)
    e = res.x[:, [names.index(k) for k in "xyz"]] - ref.evaluate(res.t)[0]
    hr = ref.evaluate(res.t)[2]
    c, s = np.cos(hr), np.sin(hr)
    err = np.column_stack([c * e[:, 0] + s * e[:, 1], -s * e[:, 0] + c * e[:, 1], e[:, 2],
                           np.degrees(res.x[:, names.index("psi")] - hr)])
    cmd = [res.command_names.index(f"pilot.{k}") for k in STICKS]
    return res, err, res.commands[:, cmd]


def band_rms(x, lo=WORKLOAD_BAND[0], hi=WORKLOAD_BAND[1]):
    """RMS of ``x`` (mean removed) between ``lo`` and ``hi`` rad/s (one-sided FFT sum)."""
    x = np.asarray(x, float) - np.mean(x)
    X = np.fft.rfft(x)
    w = 2 * np.pi * np.fft.rfftfreq(x.size, DT)
    k = (w >= lo) & (w <= hi)
    return float(np.sqrt(2 * np.sum(np.abs(X[k]) ** 2) / x.size ** 2))


def _fractions(err, t, t0):
    k = t >= t0
    return (float(np.all(np.abs(err[k]) <= np.array(ADEQUATE), axis=1).mean()),
            float(np.all(np.abs(err[k]) <= np.array(DESIRED), axis=1).mean()))


def acceleration(model, table, cfg, progress):
    """The acceleration run and its crossing table (see the module docstring)."""
    import pandas as pd

    from heliship.pilot import design_pilot

    progress.phase(f"acceleration: JSHIP pilot at {list(cfg['schedule'])} kt")
    sp = design_pilot(table, "jship", speeds_kt=[float(v) for v in cfg["schedule"]])
    progress.phase(f"acceleration: 0-{cfg['final_kt']:g} kt in {cfg['ramp_s']:g} s, {cfg['duration']:g} s flown")
    res, err, u = fly(model, sp, 0.0, cfg["duration"], final_speed_kt=cfg["final_kt"], start_s=cfg["start_s"],
                      duration_s=cfg["ramp_s"])
    V = np.asarray(res["airspeed_kt"]).ravel()
    t = res.t
    rate = np.abs(np.diff(u, axis=0)) / DT             # stick rate [%/s], sample k -> k+1
    step = np.abs(np.diff(u, 2, axis=0)) / DT          # change of the stick rate per step [%/s]
    points = [float(v) for v in cfg["schedule"] if 0.0 < v < cfg["final_kt"]]
    n_near = int(round(NEAR_S / DT))
    near_any = np.zeros(rate.shape[0], bool)
    rows, idx = [], {}
    for vk in points:
        if not np.any(V >= vk):
            continue
        i = int(np.argmax(V >= vk))
        idx[vk] = i
        near_any[max(i - n_near, 0):i + n_near] = True
    for vk, i in idx.items():
        sl = slice(max(i - n_near, 0), i + n_near)
        for j, nm in enumerate(STICKS):
            rows.append({"speed_kt": vk, "time_s": float(t[i]), "stick": nm,
                         "max_rate_near_pct_s": float(rate[sl, j].max()),
                         "max_rate_step_near_pct_s": float(step[max(i - n_near, 0):i + n_near - 1, j].max()),
                         "max_error_change_near_ft": float(np.abs(np.diff(err[sl, :3], axis=0)).max())})
    far = ~near_any
    far_step = far[1:] & far[:-1]
    crossings = pd.DataFrame(rows)
    for j, nm in enumerate(STICKS):
        k = crossings.stick == nm
        crossings.loc[k, "max_rate_elsewhere_pct_s"] = float(rate[far, j].max())
        crossings.loc[k, "max_rate_step_elsewhere_pct_s"] = float(step[far_step, j].max())
    hist = pd.DataFrame({"t_s": t, "airspeed_kt": V, **{e: err[:, j] for j, e in enumerate(ERRORS)},
                         **{f"pilot_{s}_pct": u[:, j] for j, s in enumerate(STICKS)}})
    adequate, desired = _fractions(err, t, 0.0)
    summary = {
        "schedule_kt": list(cfg["schedule"]), "final_speed_kt": cfg["final_kt"], "ramp_s": cfg["ramp_s"],
        "completed": bool(res.completed), "final_airspeed_kt": float(V[-1]),
        "max_abs_error": dict(zip(ERRORS, np.abs(err).max(0).tolist())),
        "adequate_fraction": adequate, "desired_fraction": desired,
        "crossing_times_s": {f"{k:g}": float(t[i]) for k, i in idx.items()},
        "max_rate_near_crossing_pct_s": dict(zip(STICKS, (rate[near_any].max(0) if near_any.any()
                                                          else np.full(4, np.nan)).tolist())),
        "max_rate_elsewhere_pct_s": dict(zip(STICKS, rate[far].max(0).tolist())),
        "max_rate_step_near_crossing_pct_s": dict(zip(STICKS, (step[near_any[1:]].max(0) if near_any.any()
                                                               else np.full(4, np.nan)).tolist())),
        "max_rate_step_elsewhere_pct_s": dict(zip(STICKS, step[far_step].max(0).tolist())),
    }
    return hist, crossings, summary


def relaxed_vs_tight(model, table, cfg, progress):
    """Station-keeping at hover in gusts, relaxed against tight (see the module docstring)."""
    import pandas as pd

    from heliship.pilot import design_pilot

    out, rows = {}, []
    for preset in ("relaxed", "tight"):
        progress.phase(f"relaxed_vs_tight: {preset} pilot at {list(cfg['schedule'])} kt")
        sp = design_pilot(table, preset, speeds_kt=[float(v) for v in cfg["schedule"]], strict=False)
        progress.phase(f"relaxed_vs_tight: {preset}, hover, {cfg['duration']:g} s at {cfg['gust_scale']:g} x the seed level")
        res, err, u = fly(model, sp, 0.0, cfg["duration"], cfg["gust_scale"])
        k = res.t >= 5.0
        V = np.asarray(res["airspeed_kt"]).ravel()
        o = {"completed": bool(res.completed),
             "rms_error": dict(zip(ERRORS, np.sqrt(np.mean(err[k] ** 2, axis=0)).tolist())),
             "max_abs_error": dict(zip(ERRORS, np.abs(err[k]).max(0).tolist())),
             "rms_stick_pct": dict(zip(STICKS, np.std(u[k], axis=0).tolist())),
             "band_rms_stick_pct": {s: band_rms(u[k, j]) for j, s in enumerate(STICKS)},
             "max_airspeed_kt": float(V.max())}
        o["adequate_fraction"], o["desired_fraction"] = _fractions(err, res.t, 5.0)
        out[preset] = o
        for sig in ERRORS:
            rows.append({"preset": preset, "signal": sig, "rms": o["rms_error"][sig], "max_abs": o["max_abs_error"][sig]})
        for sig in STICKS:
            rows.append({"preset": preset, "signal": sig, "rms": o["rms_stick_pct"][sig],
                         "band_rms": o["band_rms_stick_pct"][sig]})
    r, t = out["relaxed"], out["tight"]
    out["ratios_relaxed_to_tight"] = {
        "rms_error": {s: r["rms_error"][s] / t["rms_error"][s] for s in ERRORS},
        "rms_stick": {s: r["rms_stick_pct"][s] / t["rms_stick_pct"][s] for s in STICKS},
        "band_rms_stick": {s: r["band_rms_stick_pct"][s] / t["band_rms_stick_pct"][s] for s in STICKS}}
    out.update({"schedule_kt": list(cfg["schedule"]), "duration_s": cfg["duration"], "gust_scale": cfg["gust_scale"],
                "errors_after_s": 5.0})
    return pd.DataFrame(rows), out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="heliship design pilot_flights", description=DESCRIPTION)
    ap.add_argument("-o", "--output", default="out/pilot_flights", help="output folder (default out/pilot_flights)")
    ap.add_argument("--smoke", action="store_true", help="short runs on small schedules (0-20 kt in 15 s; 20 s of station-keeping)")
    ap.add_argument("--only", choices=("acceleration", "relaxed_vs_tight"), default=None, help="one of the two runs")
    ap.add_argument("-q", "--quiet", action="store_true", help="no progress lines and no tables")
    args = ap.parse_args(argv)
    from heliship.synthesis import output_folder

    out = output_folder(ap, args.output)
    parent = out.resolve().parent

    import heliship
    from heliship.errors import HelishipError
    from heliship.synthesis import Progress, write_json

    cfg = SMOKE if args.smoke else FULL
    summary = {"smoke": bool(args.smoke), "dt_s": DT, "sas": "baseline (10 % authority)"}
    files = {}
    with Progress("pilot_flights", quiet=args.quiet) as pr:
        try:
            pr.phase("trim and 9-state linear models")
            model = heliship.load_model()
            speeds = sorted({float(v) for c in cfg.values() for v in c["schedule"]})
            sweep = heliship.trim_sweep(model, speeds)
            table = heliship.linear_table(model, reduction="9", gusts=True, sweep=sweep)
            if args.only in (None, "acceleration"):
                hist, cross, s = acceleration(model, table, cfg["accel"], pr)
                files["acceleration.csv"], files["crossings.csv"] = hist, cross
                summary["acceleration"] = s
            if args.only in (None, "relaxed_vs_tight"):
                tab, s = relaxed_vs_tight(model, table, cfg["hover"], pr)
                files["relaxed_vs_tight.csv"] = tab
                summary["relaxed_vs_tight"] = s
        except HelishipError as exc:
            print(f"pilot_flights: {exc}", file=sys.stderr)
            return 1
        summary["elapsed_s"] = pr.elapsed
    tmp = Path(tempfile.mkdtemp(prefix=".pilot_flights.", dir=parent))
    try:
        for name, df in files.items():
            df.to_csv(tmp / name, index=False)
        write_json(tmp / "summary.json", summary)
        out.mkdir(exist_ok=True)
        for f in tmp.iterdir():
            shutil.move(str(f), out / f.name)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    if not args.quiet:
        _report(summary)
    return 0


def _report(s):
    if "acceleration" in s:
        a = s["acceleration"]
        e = a["max_abs_error"]
        print(f"acceleration 0-{a['final_speed_kt']:g} kt: max error x/y/z {e['x_ft']:.2f} / {e['y_ft']:.2f} / "
              f"{e['z_ft']:.2f} ft, heading {e['heading_deg']:.2f} deg; adequate {100 * a['adequate_fraction']:.1f} %, "
              f"desired {100 * a['desired_fraction']:.1f} %")
        print("  crossings [s]:", ", ".join(f"{k} kt {v:.1f}" for k, v in a["crossing_times_s"].items()))
        for key in ("max_rate_near_crossing_pct_s", "max_rate_elsewhere_pct_s", "max_rate_step_near_crossing_pct_s",
                    "max_rate_step_elsewhere_pct_s"):
            print(f"  {key}:", " / ".join(f"{v:.3f}" for v in a[key].values()), "(lat / lon / col / ped)")
    if "relaxed_vs_tight" in s:
        r = s["relaxed_vs_tight"]["ratios_relaxed_to_tight"]
        print("relaxed / tight: rms error", " / ".join(f"{v:.2f}" for v in r["rms_error"].values()),
              "(x / y / z / heading); rms stick", " / ".join(f"{v:.2f}" for v in r["rms_stick"].values()),
              "; workload band", " / ".join(f"{v:.2f}" for v in r["band_rms_stick"].values()), "(lat / lon / col / ped)")


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
