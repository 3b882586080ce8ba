"""The airwake and the gusts in the simulation loop (heliship.simulation.wake, .gusts).

The synthetic airwake is generated on its small ``smoke`` grid (80 x 80 x 30 ft around spot 8)
for 10 s of record; the runs are a few seconds, in the CasADi VM.
"""

import math

import numpy as np
import pytest

import heliship
from heliship.airwake.field import AirwakeField
from heliship.airwake.filters import simulate_white_noise
from heliship.airwake.penetration import AirwakePenetration
from heliship.design.plants import baseline_sas
from heliship.errors import ConfigurationError
from heliship.model.compile import compiler
from heliship.simulation import (AirwakeInLoop, StateSpaceController, StochasticGusts, ship_hover)
from heliship.simulation.batch import simulate_batch
from heliship.simulation.wake import FieldSampler, synthetic_airwake


@pytest.fixture(scope="module")
def wake0():
    return synthetic_airwake(0.0, level="unit_variance", grid="smoke", duration=10.0, seed=1)


@pytest.fixture(scope="module")
def wake30():
    return synthetic_airwake(30.0, level="unit_variance", grid="smoke", duration=10.0, seed=1)


def _uniform_like(field, velocity):
    g = field.grid
    shape = (g["t"].size, g["x"].size, g["y"].size, g["z"].size)
    u, v, w = (np.full(shape, c) for c in velocity)
    return AirwakeField.from_arrays(g["x"], g["y"], g["z"], g["t"], u, v, w, wod_deg=field.wod_deg,
                                    wind_speed=field.wind_speed)


def test_field_sampler_is_the_fields_own_lookup(wake0):
    # the simulator's per-step look-up against AirwakeField.sample (reference implementation),
    # inside the record, in the cross-fade of the loop (8.x s with the 5 s fade of a 10 s record)
    # and past it, with some points outside the grid: equal to rounding (1e-12 ft/s)
    g = wake0.grid
    rng = np.random.default_rng(3)
    lo = np.array([g["x"][0], g["y"][0], g["z"][0]]) - 5.0
    hi = np.array([g["x"][-1], g["y"][-1], g["z"][-1]]) + 5.0
    pts = rng.uniform(lo, hi, (64, 3))
    sampler = FieldSampler(wake0)
    for t in (0.0, 2.37, 6.0, 7.5, 9.99, 13.3, 31.7):
        v, out = sampler(pts, t)
        ref = wake0.sample(pts, t)
        np.testing.assert_allclose(v, ref.velocity, rtol=0, atol=1e-12)
        np.testing.assert_array_equal(out, ref.outside)


@pytest.mark.skipif(compiler() is None, reason="no C compiler on this machine")
def test_compiled_field_sampler_equals_the_numpy_one(wake0):
    # heliship.simulation.wake_kernel: the same interpolation in C, inside and outside the grid,
    # on its faces, at a NaN point, in and past the cross-fade; to rounding (1e-13 ft/s)
    g = wake0.grid
    lo = np.array([g[k][0] for k in "xyz"])
    hi = np.array([g[k][-1] for k in "xyz"])
    rng = np.random.default_rng(4)
    pts = rng.uniform(lo - 0.1 * (hi - lo), hi + 0.1 * (hi - lo), (200, 3))
    pts[:3], pts[3:6], pts[6] = lo, hi, np.nan
    ref, fast = FieldSampler(wake0), FieldSampler(wake0, backend="c")
    assert fast.backend == "c"
    for t in (0.0, 2.37, 6.0, 7.5, 9.99, 13.3, 31.7):
        with np.errstate(invalid="ignore"):  # numpy's cast of the NaN point
            v0, o0 = ref(pts, t)
        v1, o1 = fast(pts, t)
        np.testing.assert_array_equal(o0, o1)
        assert np.isnan(v1[6]).all() and not o1[6]
        np.testing.assert_allclose(v1, v0, rtol=0, atol=1e-13)
    with pytest.raises(ConfigurationError, match="backend"):
        FieldSampler(wake0, backend="fortran")


def test_uniform_airwake_is_the_equivalent_steady_wind(model, wake0):
    # a uniform field equal to the trim's wind, looked up at all 64 aerodynamic points, turned
    # to earth and back to body axes at every RK stage, against the same wind given to the model
    # as a steady wind: the same run to 1e-9 (states, internal units)
    tr = ship_hover(model, field=wake0)
    uni = _uniform_like(wake0, tr.wind)  # ship axes = earth axes: stationary ship heading north
    a = heliship.simulate(model, tr, 1.0, airwake=AirwakeInLoop(uni))
    b = heliship.simulate(model, tr, 1.0)
    assert a.airwake_outside.max() == 0
    np.testing.assert_allclose(a.x, b.x, rtol=0, atol=1e-9)
    # ... and the first step's airwake input is the penetration model's ext (body axes)
    pen = AirwakePenetration(model, uni, wind=tr.wind)
    assert np.max(np.abs(pen.ext(tr.x, 0.0))) < 1e-12


def test_in_step_airwake_lookup_equals_the_numpy_lookup(model, wake30):
    # the CasADi interpolant inside the step against the numpy look-up between steps (steady and
    # frozen records; the same interpolation): the same run to 1e-12
    tr = ship_hover(model, field=wake30, wind="local")
    for mode in ("steady", "frozen"):
        w = AirwakeInLoop(wake30, mode=mode, start_s=6.5)
        a = heliship.simulate(model, tr, 0.5, airwake=w, airwake_lookup="step")
        b = heliship.simulate(model, tr, 0.5, airwake=w, airwake_lookup="python")
        np.testing.assert_allclose(a.x, b.x, rtol=0, atol=1e-12)
        np.testing.assert_array_equal(a.airwake_outside, b.airwake_outside)


def test_ship_hover_has_zero_ground_speed_over_spot_8(model, wake30):
    for wind in ("free_stream", "local"):
        tr = ship_hover(model, field=wake30, wind=wind)
        i = model.state_names.index("phi")
        from heliship.airwake.frames import inertial_to_body

        v_ground = inertial_to_body(*tr.x[i:i + 3]).T @ tr.x[:3]
        assert np.linalg.norm(v_ground) < 1e-6
        # the hub is 17 ft above the deck of spot 8 (seed Table 4.1; models/ships/lha/ship.toml)
        sim = heliship.simulate(model, tr, 0.02, airwake=AirwakeInLoop(wake30))
        hub_over = sim["height_above_deck_ft"][0]
        assert 5.0 < hub_over < 17.0  # the CG is below the hub
    assert tr.outputs["airspeed_kt"] < 25.0  # the local mean behind the island is slower than 30 kt


def test_airwake_at_spot_8_excites_the_rates_with_the_baseline_sas(model, wake0, wake30):
    # hovering over spot 8 with the baseline SAS (10 % authority), trimmed in the local mean
    # wind: without airwake the rates stay at the rounding level; in the time-varying synthetic
    # airwake (turbulence at the seed's unit-variance reading, dt 0.01 s) they are excited.
    # RMS over the first 2 s, while every point is inside the smoke grid (regression values of heliship,
    # reported in the README: order 1 deg/s at 0 deg WOD).
    sas = StateSpaceController(baseline_sas(), limits={c: {"position": (-10.0, 10.0)} for c in ("rsas", "psas", "ysas")},
                               name="sas")
    rms = {}
    for wod, wake in ((0, wake0), (30, wake30)):
        tr = ship_hover(model, field=wake, wind="local")
        quiet = heliship.simulate(model, tr, 3.0, controller=sas)
        sim = heliship.simulate(model, tr, 3.0, controller=sas, airwake=AirwakeInLoop(wake))
        assert sim.airwake_outside[sim.t <= 2.0].max() == 0
        inside = sim.t <= 2.0
        r = [math.degrees(np.std(sim[n][inside])) for n in ("p", "q", "r")]
        q = [math.degrees(quiet.rms(n)) for n in ("p", "q", "r")]
        assert min(r) > 0.05 and max(q) < 1e-6, (wod, r, q)
        assert np.max(np.abs(sim.commands)) <= 10.0 + 1e-12
        rms[wod] = r
    assert max(rms[30]) > max(rms[0])  # seed sec. 4.3: 30 deg WOD disturbs the aircraft more over spot 8


def test_gust_filters_in_the_step_follow_the_white_noise_convention(model, hover):
    # the Table 5.1 filters integrated inside the step (RK4, noise held) against the filter's own
    # exact zero-order-hold response (heliship.airwake.filters.simulate_white_noise) to the same
    # noise from the same seed, started from rest: equal within RK4's error (1e-6 of the rms)
    g = StochasticGusts(0.0, seed=4, noise="unit_variance", stationary=False)
    sim = heliship.simulate(model, hover, 3.0, gusts=g)
    ref = simulate_white_noise(g.filter(), 3.0, 0.01, seed=4, noise="unit_variance")
    for j, name in enumerate(("u_g", "v_g", "w_g", "p_g", "q_g", "r_g")):
        err = np.max(np.abs(sim[name] - ref.y[:, j]))
        assert err < 1e-6 * np.std(ref.y[:, j]) + 1e-12, name
    assert sim.meta["gusts"].endswith("noise unit_variance")


def test_stationary_gust_start_has_the_filters_variance(model):
    # the default start draws the filter states from their stationary covariance, so already the
    # initial gusts have the PSD's variance: check over 400 seeds (sampling error 7 %)
    g = [StochasticGusts(30.0, seed=s, noise="unit_variance") for s in range(400)]
    from heliship.airwake.filters import psd_variance

    sys = g[0].filter()
    C = np.asarray(sys.C)
    x0 = np.array([gi.initial_state(0.01) for gi in g])
    var = np.var(x0 @ C.T, axis=0)
    expected = psd_variance(sys) * 0.01 / math.pi  # unit-variance samples: PSD scaled by dt/pi
    np.testing.assert_allclose(var, expected, rtol=0.25)


def test_batch_runs_in_parallel_and_equals_the_serial_runs(model, hover):
    g = StochasticGusts(0.0, seed=0, noise="unit_variance", scale=0.1)
    batch = simulate_batch(model, hover, 0.5, seeds=[1, 2], gusts=g, n_workers=2)
    assert len(batch) == 2 and not batch.errors
    for seed, run in zip((1, 2), batch.runs):
        one = heliship.simulate(model, hover, 0.5, gusts=StochasticGusts(0.0, seed=seed, noise="unit_variance", scale=0.1))
        np.testing.assert_array_equal(run.x, one.x)
    assert not np.allclose(batch.runs[0]["u_g"], batch.runs[1]["u_g"])
    ds = batch.to_xarray()
    assert ds.sizes["run"] == 2 and ds["q"].attrs["units"] == "rad/s"
