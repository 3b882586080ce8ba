"""The scheduled OCM pilot flying the nonlinear UH-60A through the baseline SAS (heliship.simulate).

Gusts: the seed's Table 5.1 30 deg WOD filters driven by the seed's literal "variance one"
samples at dt = 0.01 s (``noise="unit_variance"``; heliship's unit-PSD convention is 18 times
stronger in rms and no pilot survives it), scaled where a test says so. Tolerances: ADS-33E-PRF
precision hover, adequate +-6 ft position, +-4 ft height, +-10 deg heading; desired +-3 ft,
+-2 ft, +-5 deg.
"""

import numpy as np
import pytest

import heliship
from heliship.airwake.filters import gust_filter_ss, simulate_white_noise
from heliship.design.plants import baseline_sas
from heliship.pilot import PilotController, StraightTrack, design_pilot
from heliship.simulation import StateSpaceController
from heliship.simulation.controller import check_controller
from heliship.simulation.gusts import GustSeries
from heliship.simulation.signals import measurable_signals

DT = 0.01
ADEQUATE = (6.0, 6.0, 4.0, 10.0)   # x, y [ft], z [ft], heading [deg]
DESIRED = (3.0, 3.0, 2.0, 5.0)


@pytest.fixture(scope="module")
def table9(model, sweep):
    return heliship.linear_table(model, reduction="9", gusts=True, sweep=sweep)


@pytest.fixture(scope="module")
def jship_low(table9):
    """The JSHIP pilot scheduled at 0 and 10 kt."""
    return design_pilot(table9, "jship", speeds_kt=[0.0, 10.0])


def _sas():
    return StateSpaceController(baseline_sas(), limits={k: {"position": (-10, 10)} for k in ("rsas", "psas", "ysas")},
                                name="sas")


GUSTS = ("u_g", "v_g", "w_g", "p_g", "q_g", "r_g")


def _gusts(duration, scale, seed=1, components=GUSTS):
    g = simulate_white_noise(gust_filter_ss(30), duration + 61.0, DT, seed=seed, noise="unit_variance")
    n = int(round(duration / DT)) + 2
    y = scale * g.y[6000:6000 + n]                          # 60 s in: the filters are stationary
    y[:, [j for j, c in enumerate(GUSTS) if c not in components]] = 0.0
    return GustSeries(g.t[:n], y)


def _fly(model, pilot, speed_kt, duration, gust_scale, components=GUSTS, **track):
    tr = heliship.trim(model, speed_kt)
    x0 = dict(zip(model.state_names, tr.x))
    ref = StraightTrack(start=(x0["x"], x0["y"], x0["z"]), heading_deg=float(np.degrees(x0["psi"])),
                        speed_kt=speed_kt, **track)
    pil = PilotController(pilot, ref)
    gusts = _gusts(duration, gust_scale, components=components) if gust_scale else None
    res = heliship.simulate(model, tr, duration, dt_s=DT, controller=[_sas(), pil], gusts=gusts)
    names = list(model.state_names)
    pos = res.x[:, [names.index(k) for k in "xyz"]]
    pr, _, hr = ref.evaluate(res.t)
    e = pos - pr
    c, s = np.cos(hr), np.sin(hr)
    err = np.column_stack([c * e[:, 0] + s * e[:, 1], -s * e[:, 0] + c * e[:, 1], e[:, 2],
                           np.degrees(res.x[:, names.index("psi")] - hr)])
    cmd = [i for i, nm in enumerate(res.command_names) if nm.startswith("pilot.")]
    return res, err, res.commands[:, cmd]


def _fractions(err, t, t0=5.0):
    k = t >= t0
    a = np.all(np.abs(err[k]) <= np.array(ADEQUATE), axis=1).mean()
    d = np.all(np.abs(err[k]) <= np.array(DESIRED), axis=1).mean()
    return a, d


def test_pilot_controller_follows_the_protocol(model, jship_low, hover):
    sp = jship_low
    x0 = dict(zip(model.state_names, hover.x))
    pil = PilotController(sp, StraightTrack(start=(x0["x"], x0["y"], x0["z"])))
    op = {k: float(v) for k, v in x0.items()}
    op.update({"v_north": 0.0, "v_east": 0.0, "v_down": 0.0, "airspeed_kt": 0.0})
    fn, xc0 = check_controller(pil, measurable_signals(model), DT, op)
    assert xc0.shape == (pil.n_states,) and pil.commands == ("delta_lat", "delta_lon", "delta_col", "delta_ped")
    # at the trim point on the reference the pilot commands nothing
    y = np.array([op[m] for m in pil.measurements])
    xn, u = fn(xc0, y, 0.0)
    assert np.max(np.abs(np.asarray(u))) < 1e-9 and np.max(np.abs(np.asarray(xn))) < 1e-9
    assert "PilotController" in repr(pil)


def test_station_keeping_hover_smoke(model, jship_low):
    """Hover, 20 s in half the seed's 30 deg WOD gust level: within the ADS-33 adequate band."""
    sp = jship_low
    res, err, _ = _fly(model, sp, 0.0, 20.0, 0.5)
    assert res.completed
    adequate, desired = _fractions(err, res.t)
    assert adequate == 1.0, np.abs(err[res.t >= 5]).max(0)
    assert desired > 0.5


def _seed_hover_scale():
    from heliship.airwake.level import level_factor

    return level_factor("seed_hover") / level_factor("unit_variance", DT)


@pytest.mark.slow
@pytest.mark.parametrize("speed_kt", [0.0, 30.0])
@pytest.mark.parametrize("level", ["half", "seed_hover"])
def test_station_keeping(model, table9, speed_kt, level):
    """60 s station-keeping at hover and 30 kt in half the unit-variance gust level and at the
    seed_hover level (heliship.airwake.level, 0.20 of it): adequate throughout (README: the
    measured desired-band fractions, and the full unit-variance level)."""
    sp = design_pilot(table9, "jship", speeds_kt=[0.0, 10.0, 20.0, 30.0, 40.0])
    res, err, _ = _fly(model, sp, speed_kt, 60.0, 0.5 if level == "half" else _seed_hover_scale())
    adequate, desired = _fractions(err, res.t)
    assert adequate == 1.0, np.abs(err[res.t >= 5]).max(0)
    assert desired > (0.5 if level == "half" else 0.99)


@pytest.fixture(scope="module")
def jship_30kt(table9):
    """The JSHIP pilot scheduled at 20, 30 and 40 kt."""
    return design_pilot(table9, "jship", speeds_kt=[20.0, 30.0, 40.0])


def test_station_keeping_30kt_seed_level_smoke(model, jship_30kt):
    """30 kt, 20 s in the seed's full gust level: the pedal stays off its stops (it stays inside
    16-85 % over the 60 s of the slow run below; trim 46 %)."""
    res, err, _ = _fly(model, jship_30kt, 30.0, 20.0, 1.0)
    assert res.completed
    ped = np.asarray(res["delta_ped"]).ravel()
    assert 5.0 < ped.min() and ped.max() < 95.0
    assert np.all(np.abs(err[res.t >= 5]).max(0)[:2] <= ADEQUATE[:2])


@pytest.mark.slow
@pytest.mark.parametrize("component", GUSTS)
def test_station_keeping_30kt_one_gust_component(model, jship_30kt, component):
    """30 kt, 60 s, one Table 5.1 component at the seed's level. Regression values heliship
    produced (README): u, v, p, q alone stay adequate throughout (largest: q, heading 4.2 deg);
    the vertical gust alone takes the height to 4.76 ft and the yaw gust alone the heading to
    12.6 deg, the two that break the adequate band with all six (height 5.7 ft, heading 14.3
    deg)."""
    res, err, _ = _fly(model, jship_30kt, 30.0, 60.0, 1.0, components=(component,))
    assert res.completed
    worst = np.abs(err[res.t >= 5]).max(0)
    if component == "w_g":
        assert worst[2] > ADEQUATE[2] and np.all(worst[[0, 1, 3]] <= np.array(ADEQUATE)[[0, 1, 3]])
    elif component == "r_g":
        assert worst[3] > ADEQUATE[3] and np.all(worst[:3] <= np.array(ADEQUATE)[:3])
    else:
        assert np.all(worst <= np.array(ADEQUATE)), worst


def test_station_keeping_over_spot_8_in_the_steady_airwake_smoke(model, jship_30kt):
    """Over spot 8 in the mean flow of the synthetic 30 deg WOD airwake (smoke grid), trimmed in the
    local mean wind (about 18 kt with the wind 30 deg off the nose; the 20-40 kt schedule, held at
    its 20 kt end): the pilot holds the spot within the desired band (README, default grid over
    30 s with the 0-40 kt schedule: 1.0 / 0.8 / 0.3 ft, 0.6 deg)."""
    from heliship.simulation import AirwakeInLoop, ship_hover, synthetic_airwake

    field = synthetic_airwake(30.0, grid="smoke", duration=10.0, seed=1)
    tr = ship_hover(model, field=field, wind="local")
    sp = jship_30kt
    x0 = dict(zip(model.state_names, tr.x))
    ref = StraightTrack(start=(x0["x"], x0["y"], x0["z"]), heading_deg=float(np.degrees(x0["psi"])))
    res = heliship.simulate(model, tr, 10.0, dt_s=DT, controller=[_sas(), PilotController(sp, ref)],
                            airwake=AirwakeInLoop(field, mode="steady"))
    assert res.completed
    V = np.asarray(res["airspeed_kt"]).ravel()
    assert 10.0 < V.min() and V.max() < 30.0
    names = list(model.state_names)
    pr, _, hr = ref.evaluate(res.t)
    e = res.x[:, [names.index(k) for k in "xyz"]] - pr
    heading = np.degrees(res.x[:, names.index("psi")] - hr)
    assert np.max(np.abs(e[:, :2])) <= DESIRED[0] and np.max(np.abs(e[:, 2])) <= DESIRED[2]
    assert np.max(np.abs(heading)) <= DESIRED[3]


@pytest.mark.slow
def test_acceleration_0_to_60kt_across_the_schedule(model, table9):
    """A 0-to-60 kt acceleration over 60 s on a straight track, no gusts: tracked within the
    adequate band, with the schedule crossing 10, 20, ..., 50 kt. Linear interpolation (seed
    eq. 3.8) keeps the stick continuous; its kinks step the stick rate at each crossing."""
    sp = design_pilot(table9, "jship", speeds_kt=[0.0, 10.0, 20.0, 30.0, 40.0, 50.0, 60.0, 70.0])
    res, err, u = _fly(model, sp, 0.0, 90.0, 0.0, final_speed_kt=60.0, start_s=5.0, duration_s=60.0)
    assert res.completed
    assert np.all(np.abs(err).max(0) <= np.array(ADEQUATE))
    V = np.asarray(res["airspeed_kt"]).ravel()
    assert V[-1] == pytest.approx(60.0, abs=1.5)
    rate = np.abs(np.diff(u, axis=0)) / DT                 # stick rate [%/s]
    step = np.abs(np.diff(u, 2, axis=0)) / DT              # change of stick rate per step [%/s]
    near = np.zeros(rate.shape[0], bool)
    for vk in (10.0, 20.0, 30.0, 40.0, 50.0):
        i = int(np.argmax(V >= vk))
        near[max(i - 10, 0):i + 10] = True
    # no jump of the stick: within 0.1 s of a crossing the stick rates are no larger than
    # elsewhere in the run, to 5 % (regression values produced by heliship, current model: the
    # pedal's 1.463 %/s next to the 20 kt crossing, where the transition moves it most, against
    # 1.412 %/s elsewhere; longitudinal 2.987 against 2.940 %/s)
    assert np.all(rate[near].max(0) <= 1.05 * rate[~near].max(0))
    near = near[1:]
    # regression value (heliship measured 0.71 %/s, longitudinal, at the 20 kt crossing, current
    # model; synthesis/pilot_flights): the stick-rate step at a crossing stays below 1 %/s on
    # every axis
    assert np.all(step[near][:, [0, 1, 3]].max(0) < 1.0)


def _band_rms(x, lo=1.2, hi=12.0):
    """RMS of ``x`` between ``lo`` and ``hi`` rad/s (the 0.2-2 Hz workload band the seed cites)."""
    x = x - x.mean()
    X = np.fft.rfft(x)
    w = 2 * np.pi * np.fft.rfftfreq(x.size, DT)
    k = (w >= lo) & (w <= hi)
    return np.sqrt(2 * np.sum(np.abs(X[k]) ** 2) / x.size ** 2)


@pytest.mark.slow
def test_relaxed_against_tight(model, table9):
    """Seed sec. 4.3: the relaxed pilot has larger position errors and less control activity in the
    workload band (1.2-12 rad/s, the seed's 0.2-2 Hz)."""
    out = {}
    for preset in ("relaxed", "tight"):
        sp = design_pilot(table9, preset, speeds_kt=[0.0, 10.0, 20.0, 30.0])
        res, err, u = _fly(model, sp, 0.0, 60.0, 0.5)
        k = res.t >= 5.0
        out[preset] = (np.sqrt(np.mean(err[k, :3] ** 2, axis=0)), np.array([_band_rms(u[k, j]) for j in range(4)]))
    pos_ratio = out["relaxed"][0] / out["tight"][0]
    band_ratio = out["relaxed"][1] / out["tight"][1]
    assert np.all(pos_ratio > 1.0) and np.all(band_ratio < 1.0), (pos_ratio, band_ratio)
