"""The UH-60A model against the flight test and GENHEL trims of NASA TM-88360, App. B (B1-B4).

Trims heliship at the report's condition (16,000 lb, CG FS 351.0 / WL 231.5 in, density altitude
5,250 ft, zero sideslip): level flight 0-150 kt and climbs and descents of -3000 to +3000 ft/min
at 60, 100 and 137.5 kt; compares every curve of Figs. B1-B4 (Sikorsky GENHEL, Ames GENHEL,
USAAEFA flight test; ``models/validation/ballin_tm88360``) and writes into ``-o DIR``:

``differences.csv``
    One row per figure, quantity, reference series and point: ``airspeed_kt``,
    ``climb_rate_fpm``, reference and heliship values and their difference (unit in ``unit``),
    for power also ``difference_pct`` (percent of the reference).
``difference_table_b1.csv``
    Fig. B1 as a table: one row per speed, heliship minus Sikorsky GENHEL per quantity (units in
    the column names), with the flight-test differences where there is a test point nearby.
``difference_table_climbs.csv``
    Figs. B2-B4 likewise, one row per speed and rate of climb.
``summary.csv``
    Per figure, quantity and series: min, max, mean and max |difference| (B1 over 20-140 kt;
    power in percent of the reference).
``trims_level.csv``, ``trims_climbs.csv``
    The heliship trims (controls in %, attitudes in deg, power in hp, trim residual).
``pitching_moment_budget.csv``
    Pitching moment of each component (main rotor, fuselage, stabilator, fin, tail rotor) about
    the CG at -1000 / 0 / +1000 ft/min at 60, 100 and 137.5 kt and its change per 1000 ft/min
    (``heliship.validation.pitching_moment_budget``).
``summary_genhel_lateral.csv``, ``differences_genhel_lateral.csv``
    The same comparison with the GENHEL curves' lateral trim (zero sideslip to 45 kt, then the
    roll attitude held at -0.38 deg with the sideslip free) instead of zero sideslip.
``fig_b1_level.png``, ``fig_b2_b4_climbs.png``
    The report's figure style: flight-test points, GENHEL curves, heliship curve (in the climbs
    also the heliship curve with GENHEL's lateral trim, dashed).
``terms_level.csv``, ``terms_climbs.csv``
    What each physical term does (``heliship.validation.term_sensitivity``): the model rebuilt
    with one term switched off or replaced (inflow model, blade drag increment, dynamic twist,
    twist station, compressibility, airfoil-table interpolation, airframe drag, fuselage lift
    and pitching moment, rotor wake on fuselage and stabilator; GENHEL's lateral trim and the
    stabilator schedule's collective input) and its trim change against the default model:
    level flight at 100, 120 and 140 kt (where the collective leaves the GENHEL band), and
    -1000 / 0 / +1000 ft/min at 60, 100 and 137.5 kt (the climb-rate sensitivity of Figs.
    B2-B4). ``terms_climb_slopes.csv``: the change of each control and of the pitch attitude per
    1000 ft/min, default model, each term, both GENHELs and the flight test.

``--smoke`` trims fewer points (every 20 kt, climbs every 1500 ft/min) and one term at one
speed, about 30 s.
"""

from __future__ import annotations

import argparse
import shutil
import sys
import tempfile
import time
from pathlib import Path

DESCRIPTION = "UH-60A trim against flight test and GENHEL (NASA TM-88360 App. B, Figs. B1-B4)"

QUANTITY_COLUMNS = {
    "longitudinal_cyclic": "delta_lon_pct", "lateral_cyclic": "delta_lat_pct", "collective": "delta_col_pct",
    "pedal": "delta_ped_pct", "pitch_attitude": "theta_deg", "roll_angle": "phi_deg", "sideslip": "sideslip_deg",
    "stabilator_incidence": "stab_incidence_deg", "main_rotor_power": "power_mr_hp",
}


def _table(differences, index):
    """Wide table: heliship minus Sikorsky GENHEL (and minus flight test) per quantity."""
    import pandas as pd

    out = []
    for series, tag in (("sikorsky_genhel", "genhel"), ("aefa_test", "test")):
        d = differences[differences["series"] == series]
        if d.empty:
            continue
        w = d.pivot_table(index=index, columns="quantity", values="difference", aggfunc="first")
        w.columns = [f"{QUANTITY_COLUMNS[q]}_minus_{tag}" for q in w.columns]
        p = d[d["unit"] == "hp"].pivot_table(index=index, values="difference_pct", aggfunc="first")
        if not p.empty:
            p.columns = [f"power_mr_pct_minus_{tag}"]
            w = w.join(p, how="outer")
        out.append(w)
    return pd.concat(out, axis=1).sort_index().reset_index()


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="heliship design validation_ballin", description=DESCRIPTION)
    ap.add_argument("-o", "--output", default="out/validation_ballin", help="output folder (created)")
    ap.add_argument("--smoke", action="store_true", help="fewer trim points (about 10 s)")
    ap.add_argument("--inflow", default="pitt-peters", choices=["pitt-peters", "peters-he"])
    args = ap.parse_args(argv)
    from heliship.synthesis import output_folder

    out = output_folder(ap, args.output)
    parent = out.resolve().parent

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import pandas as pd

    from heliship.errors import HelishipError
    from heliship.plotting.validation import plot_climbs, plot_level_flight
    from heliship.validation import (CLIMB_RATES_FPM, LEVEL_SPEEDS_KT, TERM_NAMES, climb_slopes,
                                     pitching_moment_budget, term_sensitivity, validate, validation_model)

    t0 = time.perf_counter()
    last = [t0]

    def progress(msg):
        now = time.perf_counter()
        if now - last[0] >= 2.0:
            print(f"[validation_ballin {now - t0:6.1f} s] {msg}", flush=True)
            last[0] = now

    speeds = tuple(float(v) for v in range(0, 151, 20)) if args.smoke else LEVEL_SPEEDS_KT
    rates = tuple(float(v) for v in range(-3000, 3001, 1500)) if args.smoke else CLIMB_RATES_FPM
    print(f"[validation_ballin {0.0:6.1f} s] building the model ({args.inflow} inflow)", flush=True)
    try:
        model = validation_model(inflow=args.inflow)
        res = validate(model, level_speeds_kt=speeds, climb_rates_fpm=rates, progress=progress)
        res_g = validate(model, level_speeds_kt=speeds, climb_rates_fpm=rates, progress=progress, lateral="genhel")
        kw = {"inflow": args.inflow}
        rates_t = (-1000.0, 0.0, 1000.0)
        if args.smoke:  # one term at 137.5 kt: level flight is the 0 ft/min row of the climb table
            t_climb = term_sensitivity(TERM_NAMES[1:2], (137.5,), climb_rates_fpm=rates_t, progress=progress,
                                       model_kwargs=kw)
            t_level = t_climb[t_climb["climb_rate_fpm"] == 0.0].reset_index(drop=True)
        else:
            # the schedule held at the level-flight collective is the default model in level flight
            level_terms = tuple(t for t in TERM_NAMES if t != "stabilator_collective_held")
            t_level = term_sensitivity(level_terms, (100.0, 120.0, 140.0), progress=progress, model_kwargs=kw)
            t_climb = term_sensitivity(TERM_NAMES, (60.0, 100.0, 137.5), climb_rates_fpm=rates_t, progress=progress,
                                       model_kwargs=kw)
        slopes = climb_slopes(t_climb)
        budget = pitching_moment_budget(model)
    except HelishipError as exc:
        print(f"validation_ballin: {exc}", file=sys.stderr)
        return 1
    print(f"[validation_ballin {time.perf_counter() - t0:6.1f} s] writing results", flush=True)
    tmp = Path(tempfile.mkdtemp(prefix=".validation_ballin.", dir=parent))
    try:
        d = res.differences
        d.to_csv(tmp / "differences.csv", index=False)
        _table(d[d["figure"] == "b1"], "airspeed_kt").to_csv(tmp / "difference_table_b1.csv", index=False)
        climbs = d[d["figure"] != "b1"]
        if not climbs.empty:
            _table(climbs, ["figure", "airspeed_kt", "climb_rate_fpm"]).to_csv(
                tmp / "difference_table_climbs.csv", index=False)
        res.summary.to_csv(tmp / "summary.csv", index=False)
        res_g.summary.to_csv(tmp / "summary_genhel_lateral.csv", index=False)
        res_g.differences.to_csv(tmp / "differences_genhel_lateral.csv", index=False)
        t_level.to_csv(tmp / "terms_level.csv", index=False)
        t_climb.to_csv(tmp / "terms_climbs.csv", index=False)
        slopes.to_csv(tmp / "terms_climb_slopes.csv", index=False)
        budget.to_csv(tmp / "pitching_moment_budget.csv", index=False)
        res.level.to_csv(tmp / "trims_level.csv", index=False)
        pd.concat(res.climbs.values(), ignore_index=True).to_csv(tmp / "trims_climbs.csv", index=False)
        fig = plot_level_flight(res)
        fig.savefig(tmp / "fig_b1_level.png", dpi=110)
        plt.close(fig)
        fig = plot_climbs(res, also=res_g)
        fig.savefig(tmp / "fig_b2_b4_climbs.png", dpi=110)
        plt.close(fig)
        if out.exists():
            for f in tmp.iterdir():
                f.replace(out / f.name)
            tmp.rmdir()
        else:
            tmp.rename(out)
    except Exception:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    print(repr(res))
    print(f"[validation_ballin {time.perf_counter() - t0:6.1f} s] wrote {out}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
