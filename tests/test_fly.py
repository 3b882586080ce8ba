"""Flying a task (heliship.tasks.fly, heliship.tasks.batch, ``heliship fly``).

Kept small for CI: the landing task (a hover over spot 8 at 30 kt of airspeed, so the pilot is
designed at one speed, 30 kt) flown for 1-3 s, uncompiled, in the synthetic airwake on its
``smoke`` grid (a 20 s record).
"""

import json
import types

import numpy as np
import pytest
import xarray as xr

from heliship.errors import ConfigurationError
from heliship.tasks import FlightSetup, fly, fly_batch, prepare


def _setup(**kw):
    base = dict(task="landing", wod_deg=30.0, airwake="time-varying", airwake_grid="smoke", airwake_duration_s=20.0,
                compile=False, t_final_s=1.0)
    base.update(kw)
    return FlightSetup(**base)


@pytest.mark.parametrize("kw, match", [
    (dict(task="hover_taxi"), "unknown task 'hover_taxi'; available tasks: departure"),
    (dict(wod_deg=15.0), r"wod_deg = 15 is not available; allowed: 0, 30 deg"),
    (dict(airwake="cfd"), "airwake must be one of none, steady, time-varying"),
    (dict(pilot="lazy"), "unknown pilot preset 'lazy'; presets: jship, relaxed, normal, tight"),
    (dict(sas="missing_sas.toml"), "sas: SAS file not found: missing_sas.toml"),
    (dict(sas="genhel+sas"), "sas must be one of none, baseline, baseline\\+fps, genhel, genhel\\+fps"),
    (dict(dt_s=0.2), r"dt_s = 0.2 is outside the allowed range \(0, 0.05\]"),
    (dict(t_final_s=-1.0), "t_final_s = -1.0 is outside the allowed range"),
    (dict(airwake="none", airwake_file="field.nc"), "airwake_file needs airwake='steady' or 'time-varying'"),
    (dict(airwake_level="loud"), "airwake_level must be"),
    (dict(wind_kt=120.0), r"wind_kt must be in \[0, 80\] kt"),
    (dict(gusts="dryden"), r"gusts must be one of \[None, 'table51'\], got 'dryden'"),
    (dict(gusts="table51"), "gusts='table51' flies the Table 5.1 gusts at the CG in the uniform wind: it needs "
                            "airwake='none', got airwake='time-varying'"),
    (dict(gusts="table51", airwake="none", wod_deg=45.0), "Table 5.1 has filters for WOD 0, 30 deg, the task "
                                                          "flies at 45 deg"),
    (dict(pilot_vehicle="blade"), "pilot_vehicle must be one of rigid, rotor, got 'blade'"),
])
def test_validation_errors(kw, match):
    with pytest.raises(ConfigurationError, match=match):
        _setup(**kw).validate()


def _field_file(path, *, wod=30.0, ship="lha", spot=None, x0=-250.0):
    """A uniform field in the airwake file format: the free stream of ``wod`` in a 30 kt wind."""
    from heliship.airwake.field import AirwakeField, free_stream_velocity

    x, y, z = np.arange(x0, x0 + 200.0, 50.0), np.arange(-100.0, 101.0, 50.0), np.arange(-150.0, -59.0, 30.0)
    t = np.array([0.0, 10.0])
    shape = (t.size, x.size, y.size, z.size)
    V = 30.0 * 1.6878098571
    vel = free_stream_velocity(wod, V)
    f = AirwakeField.from_arrays(x, y, z, t, *(np.full(shape, vel[k]) for k in range(3)),
                                 wod_deg=wod, wind_speed=V, ship=ship, source="test")
    if spot is not None:
        f.dataset.attrs["spot"] = spot
    f.to_netcdf(path)
    return str(path)


@pytest.mark.parametrize("kw, match", [
    (dict(ship="ddg"), "is for ship 'ddg'; the task flies to"),
    (dict(spot="spot_5"), "is for spot_5; the task flies to spot_8"),
    (dict(wod=0.0), "is for WOD 0 deg, the task flies at 30 deg"),
    (dict(x0=100.0), "is outside its grid"),
])
def test_airwake_file_of_another_ship_spot_or_wod(tmp_path, kw, match):
    path = _field_file(tmp_path / "field.nc", **kw)
    with pytest.raises(ConfigurationError, match=match):
        _setup(airwake_file=path).validate()


def test_any_wod_without_airwake():
    assert _setup(airwake="none", wod_deg=45.0).validate().build_task().wod_deg == 45.0
    with pytest.raises(ConfigurationError, match="wod_deg = 200.0 is outside the allowed range"):
        _setup(airwake="none", wod_deg=200.0).validate()


def test_airwake_file_that_fits_is_accepted(tmp_path):
    path = _field_file(tmp_path / "field.nc", spot="8")
    assert _setup(airwake_file=path).validate().build_task().wod_deg == 30.0


def test_an_airwake_file_flies_in_place_of_the_synthetic_one(tmp_path):
    """A field in the documented NetCDF format (as a CFD solution would be) is flown unchanged; a
    uniform field equal to the free stream gives the run without airwake: the same air at every
    aerodynamic point, so only rounding may differ (README, time simulation: 5e-15 for the
    uniform-airwake check of the simulator)."""
    path = _field_file(tmp_path / "uniform.nc", wod=0.0)
    a = fly(_setup(wod_deg=0.0, airwake="time-varying", airwake_file=path, t_final_s=0.5))
    b = fly(_setup(wod_deg=0.0, airwake="none", t_final_s=0.5))
    assert a.completed and b.completed and a.simulation.airwake_outside is not None
    assert np.max(np.abs(a.simulation.x - b.simulation.x)) < 1e-8


def test_pilot_schedule_must_cover_the_task():
    low = types.SimpleNamespace(speeds_kt=np.array([0.0, 10.0]), axes={}, preset="jship")
    with pytest.raises(ConfigurationError, match=r"covers 0-10 kt; task 'landing' at 30 kt wind needs 30.0-30.0 kt"):
        _setup(pilot=low).validate()
    # the approach needs 30-90 kt of airspeed in the 30 kt wind: a preset is designed every 10 kt over it
    assert FlightSetup("approach", wod_deg=30.0).design_speeds() == [30.0, 40.0, 50.0, 60.0, 70.0, 80.0, 90.0]
    assert _setup().design_speeds() == [30.0]


def test_a_preset_that_cannot_be_designed_is_refused_before_flying(monkeypatch):
    import heliship.pilot
    from heliship.pilot import CrossoverError

    def refuse(*a, **k):
        raise CrossoverError("lat: crossover 9.0 rad/s not reached (largest 4.1 rad/s)")

    monkeypatch.setattr(heliship.pilot, "design_pilot", refuse)
    monkeypatch.setenv("HELISHIP_PILOT_CACHE", "0")   # design, do not read a pilot kept on disk
    with pytest.raises(ConfigurationError, match="pilot preset 'tight' cannot be designed for task 'landing'"):
        prepare(_setup(pilot="tight"))


def test_the_designed_pilot_is_kept_on_disk():
    import pickle

    from heliship.model.compile import cache_dir

    p = prepare(_setup())
    ax = next(iter(p.pilot.axes))
    kept = []
    for f in (cache_dir() / "pilots").glob("jship_*.pkl"):
        with open(f, "rb") as fh:
            sp = pickle.load(fh)
        kept.append(np.array_equal(sp.speeds_kt, p.pilot.speeds_kt) and np.array_equal(sp.axes[ax].A, p.pilot.axes[ax].A))
    assert any(kept)


def test_fly_is_deterministic_and_the_airwake_start_matters():
    s = _setup()
    a = fly(s, seed=0, airwake_start_s=8.0)
    b = fly(s, seed=0, airwake_start_s=8.0)
    c = fly(s, seed=0, airwake_start_s=0.0)
    assert a.completed and not a.diverged and a.t[-1] == pytest.approx(1.0)
    for name in ("x", "u", "commands"):
        assert np.array_equal(getattr(a.simulation, name), getattr(b.simulation, name)), name
    assert np.array_equal(a.pilot_stick["delta_col"], b.pilot_stick["delta_col"])
    assert not np.array_equal(a.simulation.x, c.simulation.x)
    # the run starts over the spot, inside the airwake domain
    assert a.crossings.intervals and a.crossings.intervals[0][0] == 0.0
    assert set(a.tracking.per_phase.index) == {"hold"}
    ds = a.to_xarray()
    assert ds.attrs["seed"] == 0 and ds.attrs["airwake_start_s"] == 8.0
    assert all("units" in ds[v].attrs for v in ds.data_vars)


def test_table51_gusts_at_the_cg_are_the_stochastic_gusts_at_the_setup_level():
    from heliship.airwake.level import level_factor
    from heliship.simulation import StochasticGusts

    s = _setup(airwake="none", gusts="table51", airwake_level="seed_hover")
    p = prepare(s)
    g = p.gusts(3)
    assert isinstance(g, StochasticGusts) and g.seed == 3 and g.wod_deg == 30.0 and g.noise == "unit_psd"
    assert g.scale == level_factor("seed_hover")
    assert p.airwake(3) is None and prepare(_setup()).gusts(3) is None
    a, b = fly(s, seed=3), fly(s, seed=4)
    assert a.completed and b.completed
    # the gusts enter the run: another noise seed flies another record, the gust record is the filter's
    assert not np.array_equal(a.simulation.x, b.simulation.x)
    assert np.abs(a.simulation["w_g"]).max() > 0
    assert "Table 5.1 CG gusts" in s.label()


def _ax_law():
    """A law measuring a_x, an output the turbulence at t = 0 changes (a small pitch gain)."""
    import control as ct

    from heliship.design.plants import baseline_sas
    from heliship.simulation import StateSpaceController

    c = StateSpaceController(ct.ss([], [], [], [[-0.05]], inputs=["a_x"], outputs=["psas"]), name="sas")
    c.pilot_design_law = baseline_sas()
    return c


@pytest.mark.parametrize("kw, runs", [
    (dict(airwake="none", gusts="table51"), [dict(seed=0), dict(seed=5)]),
    (dict(), [dict(airwake_start_s=0.0), dict(airwake_start_s=8.0)]),
])
def test_one_step_serves_every_noise_seed_and_airwake_start(kw, runs):
    # the controllers' operating point is the trim, not the turbulence at t = 0 (heliship.simulate)
    s = _setup(t_final_s=0.05, sas=_ax_law(), **kw)
    p = prepare(s)

    def steps():
        return {k for k in p.model._cache if isinstance(k, tuple) and k[0] == "simulation_step"}

    fly(s, prepared=p, **runs[0])
    before = steps()
    r = fly(s, prepared=p, **runs[1])
    assert r.completed and steps() == before


def test_batch_in_parallel_equals_serial():
    s = _setup()
    par = fly_batch(s, 2, airwake_starts_s=[0.0, 8.0], n_workers=2)
    ser = fly_batch(s, 2, airwake_starts_s=[0.0, 8.0], n_workers=1)
    assert par.n_workers == 2 and len(par) == 2
    for rp, rs in zip(par, ser):
        assert np.array_equal(rp.simulation.x, rs.simulation.x)
        assert np.array_equal(rp.simulation.commands, rs.simulation.commands)
    ds = par.to_xarray()
    assert ds.sizes["run"] == 2
    assert ds["airwake_start_s"].values.tolist() == [0.0, 8.0] and ds["seed"].values.tolist() == [0, 0]
    assert ds["airwake_start_s"].attrs["units"] == "s"
    df = par.summary(mean=True)
    assert list(df.index) == [0, 1, "mean"]


def test_diverged_run_is_recorded_not_raised():
    # the synthetic airwake at its calibrated unit-PSD level (110-230 ft/s rms at 30 deg WOD,
    # models/airwake/README.md): the aircraft leaves the model's range within a second or two
    s = _setup(airwake_level="unit_psd", t_final_s=3.0)
    r = fly(s, seed=0, airwake_start_s=0.0)
    assert r.diverged and not r.completed
    assert 0.0 < r.divergence["time_s"] < 3.0 and r.divergence["signal"]
    assert r.t[-1] < r.divergence["time_s"] + 1e-9
    assert r.summary()["diverged"] is True
    batch = fly_batch(s, 1, n_workers=1)
    ds = batch.to_xarray()
    assert ds.sizes["t"] == 301 and ds["diverged"].values.tolist() == [1]
    assert np.isnan(ds["theta"].values[0, -1])


def test_cli_short_flight(tmp_path):
    from heliship.cli import main

    out = tmp_path / "landing"
    with pytest.raises(SystemExit) as exc:
        main(["fly", "landing", "--wod", "0", "--t-final", "2", "--no-compile", "-o", str(out)])
    assert exc.value.code == 0
    ds = xr.open_dataset(out / "runs.nc")
    assert ds.sizes["run"] == 1 and ds.sizes["t"] == 201
    assert all("units" in ds[v].attrs for v in ds.data_vars)
    assert ds.attrs["task"] == "landing" and ds["airwake_start_s"].values.tolist() == [0.0]
    ds.close()
    summ = json.loads((out / "summary.json").read_text())
    assert summ["task"] == "landing" and summ["seeds"] == [0] and summ["diverged_runs"] == []
    assert summ["runs"][0]["max_position_error_ft"] < 6.0   # ADS-33E-PRF precision hover, adequate +-6 ft
    csv = (out / "summary.csv").read_text().splitlines()
    assert csv[0].startswith("run,") and csv[-1].startswith("mean,")
    assert {"trajectory.png", "velocities.png", "attitudes.png", "pilot_stick.png",
            "tracking_errors.png"} <= {p.name for p in (out / "figures").iterdir()}


@pytest.mark.parametrize("args, hint", [
    (["fly", "hover_taxi"], "unknown task"),
    (["fly", "landing", "--wod", "15", "--airwake", "steady"], "wod_deg = 15 is not available"),
    (["fly", "landing", "--airwake", "steady", "--airwake-file", "missing.nc"], "file not found"),
    (["fly", "landing", "--pilot", "lazy"], "unknown pilot preset"),
    (["fly", "landing", "--pilot-vehicle", "blade"], "'blade' is not one of 'rigid', 'rotor'"),
    (["fly", "landing", "--runs", "0"], "outside the allowed range"),
    (["fly", "landing", "--airwake", "steady", "--airwake-level", "loud"], "airwake_level must be one of"),
    (["fly", "landing", "--airwake", "steady", "--airwake-level", "12"], "factor in [0, 10]"),
])
def test_cli_bad_arguments(tmp_path, capsys, args, hint):
    from heliship.cli import main

    out = tmp_path / "out"
    with pytest.raises(SystemExit) as exc:
        main(args + ["-o", str(out)])
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and hint in err[0]
    assert not out.exists() and list(tmp_path.iterdir()) == []
