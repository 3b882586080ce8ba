"""The chapter 4 study recipe (synthesis/shipboard_ch4): its plan, its findings and outputs on runs of
known content, and (slow) the real smoke study through the command."""

import json
import math
from types import SimpleNamespace

import numpy as np
import pytest
import xarray as xr

from heliship.synthesis.shipboard_ch4 import analysis as an
from heliship.synthesis.shipboard_ch4 import findings as fnd
from heliship.synthesis.shipboard_ch4 import recipe
from heliship.tasks import Domain, Task, run_metrics
from heliship.tasks.trajectory import DomainCrossing

DT = 0.1
DOM = Domain(x=(-400.0, 100.0), y=(-150.0, 150.0), z=(-200.0, 0.0))


class _Sim(dict):
    @property
    def t(self):
        return self["t"]


def _fake_run(task_name, wod, *, amp=1.0, err=1.0, start=0.0, t_end=None, diverged=False):
    """A made-up flown run of the commanded path: position error ``err`` ft (slow sines), pilot
    stick 50 % plus sines of amplitude ``amp`` % at 0.5 Hz (and 1.5 Hz at amp/2 on the pedal),
    attitudes with 0.5 Hz sines of ``amp`` deg."""
    task = Task(task_name, wod_deg=wod)
    tr = task.trajectory(point="cg")
    t = np.arange(0.0, (t_end or tr.duration) + 1e-9, DT)
    ref = tr.evaluate(t, "ship")
    e = err * np.column_stack([np.sin(0.2 * t), np.cos(0.25 * t), 0.3 * np.sin(0.3 * t)])
    pos = ref.position + e
    w = 2 * math.pi * 0.5
    sticks = {"delta_lat": 50 + amp * np.sin(w * t), "delta_lon": 50 + amp * np.sin(w * t + 1),
              "delta_col": 50 + 0.5 * amp * np.sin(w * t + 2),
              "delta_ped": 50 + 0.5 * amp * np.sin(3 * w * t)}
    sim = _Sim(t=t, v_north=ref.velocity[:, 0], v_east=ref.velocity[:, 1], v_down=ref.velocity[:, 2],
               phi=np.radians(amp * np.sin(w * t)), theta=np.radians(-3 + amp * np.sin(w * t)), psi=ref.heading,
               p=np.zeros_like(t), q=np.zeros_like(t), r=np.zeros_like(t), airspeed_kt=np.full(t.size, 30.0),
               height_ft=-ref.position[:, 2], **sticks)
    metrics = run_metrics(task, t, sticks, pos, ref.heading, point="cg")
    inside = DOM.contains(task.trajectory().evaluate(t, "ship").position)
    k = np.flatnonzero(inside)
    cross = DomainCrossing(intervals=[(float(t[k[0]]), float(t[k[-1]]))] if k.size else [],
                           entries=[float(t[k[0]])] if k.size and k[0] > 0 else [], exits=[], tolerance_s=DT)
    setup = SimpleNamespace(build_task=lambda: task, airwake_grid="default", airwake_file=None, airwake_level="seed_hover")
    return SimpleNamespace(setup=setup, seed=0, airwake_start_s=start, simulation=sim, position_ship=pos,
                           heading_ship=ref.heading, pilot_stick=sticks, tracking=metrics.tracking, metrics=metrics,
                           crossings=cross, diverged=diverged,
                           divergence={"message": "stick at its stop", "time_s": float(t[-1])} if diverged else None,
                           wall_time_s=1.0, domain=DOM)


def test_plan_matches_the_seed_chapter():
    cases = recipe.plan()
    groups = [c.group for c in cases]
    assert groups.count("airwake") == 12 and groups.count("tracking") == 3 and groups.count("jship") == 2
    assert groups.count("tracking_hover") == 3
    tv = [c for c in cases if c.group == "airwake" and c.airwake == "time-varying"]
    assert all(c.starts == (0.0, 8.0, 16.0, 24.0, 32.0) for c in tv)       # seed sec. 4.4.1
    assert all(c.starts == (0.0,) for c in cases if c.airwake in ("none", "steady"))
    assert {c.pilot for c in cases if c.group == "tracking"} == {"relaxed", "normal", "tight"}
    assert sum(len(c.starts) for c in cases) == 4 * 7 + 3 + 3 + 10
    assert sum(len(c.starts) for c in recipe.plan(starts=[0, 16])) == 4 * 4 + 3 + 3 + 2 * 2
    assert all(len(c.starts) == 1 for c in recipe.plan(smoke=True))
    assert {c.group for c in recipe.plan(only=["jship"])} == {"jship"}
    assert len({c.name for c in cases}) == len(cases)


def test_hover_window_is_the_station_keeping_over_the_spot():
    task = Task("approach", wod_deg=30)
    w = an.hover_window(task, DOM)
    # the commanded speed relative to the ship falls below 10 kt at the end of phase II (9.7 kt at
    # 60 s); the window runs to the end of the station-keeping (78-98 s)
    assert w is not None and 56.0 < w[0] < 60.0 and w[1] == pytest.approx(98.0, abs=0.1)
    w = an.hover_window(Task("departure"), DOM)
    # the departure: the hold and the 60 ft translation to port until the climb has passed 10 kt
    assert w[0] == 0.0 and 22.0 < w[1] < 28.0


def test_findings_on_runs_of_known_content(tmp_path):
    """Ratios of made-up runs come out as built: activity x3 from 0 to 30 deg WOD, tight pilot with
    1/2 the error and 4 times the activity of the relaxed one."""
    C = recipe.Case
    flown = {}
    for task in ("departure", "approach"):
        for wod, amp in ((0.0, 1.0), (30.0, 3.0)):
            flown[C("airwake", task, wod, "none", "jship", (0.0,))] = [_fake_run(task, wod, amp=0.0 + 1e-3)]
            flown[C("airwake", task, wod, "steady", "jship", (0.0,))] = [_fake_run(task, wod, amp=0.5 * amp)]
            flown[C("airwake", task, wod, "time-varying", "jship", (0.0, 8.0))] = [
                _fake_run(task, wod, amp=amp, start=s) for s in (0.0, 8.0)]
    for p, amp, err in (("relaxed", 1.0, 2.0), ("normal", 2.0, 1.2), ("tight", 4.0, 1.0)):
        flown[C("tracking", "approach", 30.0, "time-varying", p, (0.0,))] = [_fake_run("approach", 30, amp=amp, err=err)]
    for task, wod, amp in (("jship_0", 0.0, 1.0), ("jship_30", 30.0, 2.0)):
        flown[C("jship", task, wod, "time-varying", "jship", (0.0, 8.0))] = [
            _fake_run(task, wod, amp=amp), _fake_run(task, wod, amp=amp, diverged=True, t_end=50.0)]
    pr = SimpleNamespace(phase=lambda m: None, say=lambda m: None)
    s = recipe.write_results(flown, tmp_path, smoke=False, progress=pr)
    # 30 vs 0 deg WOD over the deck: the stick sines are 3 times larger
    for row in s["wod_30_vs_0_deck_activity"]:
        # (JSHIP: the two approaches' deck segments differ in length, so the band-pass edges
        # weigh differently: 2 %)
        want, tol = (3.0, 1e-6) if row["task"] != "jship" else (2.0, 0.02)
        assert row["ratio_30_to_0"] == pytest.approx(want, rel=tol), row
    # time-varying vs steady near hover: twice the sines in attitude and stick
    for row in s["time_varying_vs_steady_near_hover"]:
        assert row["band_phi_deg_ratio_tv_to_steady"] == pytest.approx(2.0, rel=1e-6)
        assert row["activity_delta_lat_pct_ratio_tv_to_steady"] == pytest.approx(2.0, rel=1e-6)
    t = s["tight_vs_relaxed"]
    assert t["activity_ratio_tight_to_relaxed"]["delta_lat"] == pytest.approx(4.0, rel=1e-6)
    assert t["rms_error_ratio_relaxed_to_tight"] == pytest.approx(2.0, rel=1e-6)
    assert t["rms_error_ratio_normal_to_tight"] == pytest.approx(1.2, rel=1e-6)
    # identical paths between airwake cases (the made-up runs all fly the command + the same error)
    assert all(row["max_dposition_ft"] < 1e-9 for row in s["trajectories_close"])
    # JSHIP spectra: lateral and longitudinal carry the most (amplitude 1 against 0.5); the pedal's
    # line is at 1.5 Hz: its 0.2-2 Hz variance is above 1 Hz
    order = s["jship_dominant_axes"]["jship_0"]
    assert set(order[:2]) == {"delta_lat", "delta_lon"}
    ped = [r for r in s["jship_spectra"] if r["task"] == "jship_0" and r["axis"] == "delta_ped"][0]
    assert ped["share_above_1_hz"] > 0.9
    assert s["runs"]["total"] == 4 * 4 + 3 + 4 and s["runs"]["diverged"] == 2
    # outputs: tables, NetCDF with units and the airwake starts, figures
    for name in ("runs", "airwake_cases", "hover", "wod", "tracking", "jship_spectra", "spectra_db"):
        assert (tmp_path / f"{name}.csv").stat().st_size > 100
    ds = xr.open_dataset(tmp_path / "netcdf" / "approach_wod30_time_varying_jship.nc")
    assert ds["airwake_start_s"].values.tolist() == [0.0, 8.0]
    assert ds["pilot_delta_lat"].attrs["units"] == "%" and ds["phi_deg"].attrs["units"] == "deg"
    ds.close()
    ds = xr.open_dataset(tmp_path / "netcdf" / "jship_30_wod30_time_varying_jship.nc")
    assert ds["diverged"].values.tolist() == [0, 1] and np.isnan(ds["pilot_delta_lat"].values[1, -1])
    ds.close()
    figs = set(s["figures"])
    assert {"approach_wod30_attitudes.png", "departure_trajectory.png", "tracking_position_error.png",
            "tracking_tradeoff.png", "jship_spectra.png"} <= figs
    text = fnd.sentences(s)
    assert "ratio 3.00" in text and "relaxed / tight = 2.00" in text


def test_bad_output_fails_before_flying(tmp_path, capsys):
    f = tmp_path / "file"
    f.write_text("x")
    with pytest.raises(SystemExit) as exc:
        recipe.main(["--smoke", "-o", str(f)])
    assert exc.value.code == 2 and "not a directory" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exc:
        recipe.main(["--only", "everything"])
    assert exc.value.code == 2


@pytest.mark.slow
def test_smoke_study_through_the_command(tmp_path):
    """The real smoke study: every kind of run for a few seconds, all outputs written."""
    out = tmp_path / "ch4"
    assert recipe.main(["--smoke", "-q", "-o", str(out)]) == 0
    s = json.loads((out / "summary.json").read_text())
    n = len(recipe.plan(smoke=True)) - len(s["not_flown"])
    assert s["size"] == "smoke" and s["runs"]["total"] == n
    assert len(list((out / "netcdf").glob("*.nc"))) == n
    assert (out / "findings.md").read_text().startswith("# shipboard_ch4")
