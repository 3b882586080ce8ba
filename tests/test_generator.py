"""Tests of heliship.airwake.generator: synthetic airwake, kinematic gusts, calibration."""

import dataclasses

import numpy as np
import pytest

from heliship.airwake.field import AirwakeField
from heliship.airwake.generator import (GridSpec, compare_to_filters, disc_points, generate_airwake, grid_preset,
                                        kinematic_equivalent_gusts, load_synthetic_model, mean_flow)
from heliship.airwake.ship import load_ship
from heliship.errors import ConfigurationError, ModelDataError

SHIP = load_ship("lha")
MODEL = load_synthetic_model()
HUB = SHIP.spot_position("spot_8", 17.0)
# The seed's fits are judged over 0.4-10 rad/s (sec. 5.2); accepted within 3 dB (that
# includes the ~1 dB random error of one 300 s record at 0.4 rad/s with 40 s windows).
TOL_DB = 3.0


def test_ship_file():
    assert SHIP.deck_height == 63.0            # seed Table 4.1: 80 ft = 17 ft above deck
    assert SHIP.deck_beam == pytest.approx(118.1)  # reference file: 820 x 118.1 ft deck
    np.testing.assert_allclose(HUB, [-150.0, -25.0, -80.0])


def test_ship_validation_names_the_key(tmp_path):
    from heliship.airwake.ship import load_ship as load

    text = (SHIP.path and open(SHIP.path).read()).replace('deck_height = { value = 63.0, unit = "ft"',
                                                          'deck_height = { value = 63.0, unit = "m"')
    bad = tmp_path / "ship.toml"
    bad.write_text(text)
    with pytest.raises(ModelDataError, match="hull.deck_height.unit"):
        load(path=bad)


def test_synthetic_model_validation_names_the_key(tmp_path):
    text = open(MODEL.path).read().replace('evolution_period = { value = 60.0', 'evolution_period = { value = -1.0')
    bad = tmp_path / "synthetic.toml"
    bad.write_text(text)
    with pytest.raises(ModelDataError, match="turbulence.evolution_period"):
        load_synthetic_model(bad)
    with pytest.raises(ConfigurationError):
        MODEL.case(15.0)


def test_mean_flow_wake_depends_on_wod():
    pts = np.array([HUB, [300.0, -25.0, -80.0], [50.0, 40.0, -100.0]])
    f0 = mean_flow(pts, 0.0, 50.6343, SHIP, MODEL.mean)
    f30 = mean_flow(pts, 30.0, 50.6343, SHIP, MODEL.mean)
    # the island wake reaches spot 8 at 30 deg WOD, hardly at 0 deg (seed sec. 4.4)
    assert f30.wake[0] > 0.5 and f30.wake[0] > 2.5 * f0.wake[0]
    assert np.linalg.norm(f30.velocity[0]) < np.linalg.norm(f0.velocity[0]) < 50.6343
    assert f0.solid[2] and np.all(f0.velocity[2] == 0.0)  # inside the island
    # mean flow keeps the free-stream direction: from the bow, to port and aft at 30 deg
    assert f30.velocity[0, 0] < 0 and f30.velocity[0, 1] < 0


def _small_grid(duration=12.0):
    return GridSpec(x0=-190.0, y0=-65.0, z0=SHIP.deck_z - 40.0, spacing=10.0, nx=9, ny=9, nz=5, dt=0.1, duration=duration)


def test_deterministic_and_netcdf(tmp_path):
    a = generate_airwake(30.0, grid=_small_grid(), seed=3)
    b = generate_airwake(30.0, grid=_small_grid(), seed=3)
    c = generate_airwake(30.0, grid=_small_grid(), seed=4)
    np.testing.assert_array_equal(a.dataset["w"].values, b.dataset["w"].values)
    assert not np.allclose(a.dataset["w"].values, c.dataset["w"].values)
    g = AirwakeField.from_netcdf(a.to_netcdf(tmp_path / "syn.nc"))
    assert g.wod_deg == 30.0 and "synthetic" in g.dataset.attrs["source"]
    np.testing.assert_array_equal(g.velocity([HUB], 3.3), a.velocity([HUB], 3.3))


def test_gusts_of_a_rigidly_rotating_air_mass():
    # air rotating rigidly with (p, q, r) about the hub plus a uniform gust: the fit is exact
    p, q, r = 0.02, -0.03, 0.05
    g = _small_grid(10.0).coords()
    X, Y, Z = np.meshgrid(g["x"], g["y"], g["z"], indexing="ij")
    dx, dy, dz = X - HUB[0], Y - HUB[1], Z - HUB[2]
    fs = np.array([-50.6343, 0.0, 0.0])
    u = fs[0] + 1.0 + (q * dz - r * dy)
    v = 2.0 + (r * dx - p * dz)
    w = 3.0 + (p * dy - q * dx)
    rep = lambda a: np.broadcast_to(a, (g["t"].size,) + a.shape)  # noqa: E731
    f = AirwakeField.from_arrays(g["x"], g["y"], g["z"], g["t"], rep(u), rep(v), rep(w), wod_deg=0.0, wind_speed=50.6343)
    k = kinematic_equivalent_gusts(f, HUB, [0.0, 1.0], radius=26.83, n_points=64)
    # linear fields are interpolated exactly and fitted exactly: rounding only
    np.testing.assert_allclose([k.u[0], k.v[0], k.w[0]], [1.0, 2.0, 3.0], atol=1e-9)
    np.testing.assert_allclose([k.p[1], k.q[1], k.r[1]], [p, q, r], atol=1e-12)


def test_disc_points_cover_the_disc_evenly():
    pts = disc_points(HUB, 26.83, 128)
    rr = np.hypot(pts[:, 0] - HUB[0], pts[:, 1] - HUB[1])
    assert rr.max() < 26.83 and np.all(pts[:, 2] == HUB[2])
    # equal-area points: mean r^2 = R^2 / 2 to O(1/n)
    assert np.mean(rr ** 2) == pytest.approx(26.83 ** 2 / 2, rel=1e-2)
    np.testing.assert_allclose(pts[:, :2].mean(axis=0), HUB[:2], atol=0.5)


def test_default_grid_is_the_seed_mesh_when_asked():
    s = grid_preset("seed")
    assert (s.nx, s.ny, s.nz, s.spacing, s.dt, s.duration) == (81, 30, 23, 5.0, 0.1, 40.0)  # seed sec. 2.4


@pytest.fixture(scope="module")
def smoke_gusts():
    out = {}
    for wod in (0.0, 30.0):
        f = generate_airwake(wod, grid="smoke", seed=7)  # 9 x 9 x 4 at 10 ft, 300 s
        out[wod] = kinematic_equivalent_gusts(f, HUB, f.grid["t"])
    return out


@pytest.mark.parametrize("wod", [0.0, 30.0])
def test_calibration_smoke(smoke_gusts, wod):
    cmp = compare_to_filters(smoke_gusts[wod], components=("u", "v", "w"), band=(0.4, 10.0))
    for comp in "uvw":
        assert cmp.max_abs_db[comp] <= TOL_DB, (comp, cmp.error_db[comp])


@pytest.mark.parametrize("wod", [0.0, 30.0])
def test_pitch_and_roll_gusts_follow_table51(smoke_gusts, wod):
    """The coherent fraction of w (synthetic.toml [calibration].method step 4) brings the
    disc-fitted p and q gusts to the seed's Table 5.1 H_p and H_q over 0.4-10 rad/s: the mean of
    their mean dB errors within 3 dB and each rms error within 7.5 dB (regression values of
    heliship's check seed 7: mean p / q +4.7 / -4.1 dB at 0 deg, -1.4 / -3.5 dB at 30 deg; rms
    7.0 / 5.3 and 4.0 / 5.6 dB). The frozen field calibrated in u, v, w alone gave mean errors of
    +19.4 / +17.7 and +10.9 / +9.8 dB."""
    cmp = compare_to_filters(smoke_gusts[wod], components=("p", "q"), band=(0.4, 10.0))
    assert abs(0.5 * (cmp.mean_db["p"] + cmp.mean_db["q"])) <= 3.0
    assert cmp.rms_db["p"] <= 7.5 and cmp.rms_db["q"] <= 7.5


def test_coherent_part_is_uniform_and_optional():
    """The coherent part moves every point alike: with a flat envelope and all of w coherent the
    vertical gust has no gradient over the disc (p = q = 0) while u, v are untouched; with no
    coherent fraction the record is the frozen turbulence's, bit for bit, whatever the
    coherent series would have drawn."""
    case = dataclasses.replace(MODEL.case(30.0), envelope={"free": 1.0, "shear": 0.0, "wake": 0.0})

    def model(coherent):
        c = dataclasses.replace(case, coherent=coherent)
        return dataclasses.replace(MODEL, cases={**MODEL.cases, 30.0: c})

    kw = dict(grid="smoke", seed=4, duration=10.0)
    nodes = case.correction_omega
    uniform = generate_airwake(30.0, model=model({"w": np.full(nodes.size, 0.999999)}), **kw)
    k = kinematic_equivalent_gusts(uniform, HUB, uniform.grid["t"])
    frozen = kinematic_equivalent_gusts(generate_airwake(30.0, model=model({}), **kw), HUB, uniform.grid["t"])
    assert np.std(k.p) < 1e-3 * np.std(frozen.p) + 1e-3 * np.std(k.w) / 26.83
    assert np.std(k.q) < 1e-3 * np.std(frozen.q) + 1e-3 * np.std(k.w) / 26.83
    np.testing.assert_allclose(k.u, frozen.u, rtol=0, atol=1e-9)
    zero = generate_airwake(30.0, model=model({"w": np.zeros(nodes.size)}), **kw)
    none = generate_airwake(30.0, model=model({}), **kw)
    assert zero.dataset["w"].values.tobytes() == none.dataset["w"].values.tobytes()


def test_coherent_fraction_is_validated(tmp_path):
    import re

    text = open(MODEL.path).read()
    k = text.index("[cases.wod_30.correction]")
    bad_text = text[:k] + re.sub(r"w_coherent = \[[0-9.]+", "w_coherent = [1.2", text[k:], count=1)
    assert bad_text != text
    bad = tmp_path / "synthetic.toml"
    bad.write_text(bad_text)
    with pytest.raises(ModelDataError, match=r"cases\.wod_30\.correction\.w_coherent.*fractions in \[0, 1\)"):
        load_synthetic_model(bad)


def test_thirty_degrees_is_stronger_in_v_and_w(smoke_gusts):
    # seed sec. 4.4 / Table 5.1: the 30 deg WOD airwake is much more turbulent at spot 8
    for comp in "vw":
        assert np.std(smoke_gusts[30.0][comp]) > 3.0 * np.std(smoke_gusts[0.0][comp])


@pytest.mark.slow
@pytest.mark.parametrize("wod", [0.0, 30.0])
def test_calibration_default_grid(wod):
    f = generate_airwake(wod, grid="default", duration=300.0, seed=11)
    k = kinematic_equivalent_gusts(f, HUB, f.grid["t"])
    cmp = compare_to_filters(k, components=("u", "v", "w"))
    for comp in "uvw":
        assert cmp.max_abs_db[comp] <= TOL_DB, (comp, cmp.error_db[comp])


def _trilinear_formula(box, f1, f2, f3):
    """The straightforward periodic trilinear formula (every index and weight on the full arrays)."""
    n1, n2, n3 = box.shape[:3]
    flat = box.reshape(-1, 3)
    f1, f2, f3 = np.broadcast_arrays(f1, f2, f3)
    i1, i2, i3 = (np.floor(f).astype(np.int64) for f in (f1, f2, f3))
    a1, a2, a3 = f1 - i1, f2 - i2, f3 - i3
    out = np.zeros(f1.shape + (3,))
    for o1 in (0, 1):
        for o2 in (0, 1):
            for o3 in (0, 1):
                w = ((a1 if o1 else 1.0 - a1) * (a2 if o2 else 1.0 - a2)) * (a3 if o3 else 1.0 - a3)
                j = ((i1 + o1) % n1) * (n2 * n3) + ((i2 + o2) % n2) * n3 + (i3 + o3) % n3
                out += w[..., None] * flat[j]
    return out


def test_box_sampler_is_the_trilinear_formula_to_the_bit(monkeypatch):
    """The generator's sampler (indices and weights per point, shared by the boxes) gives the
    straightforward formula's numbers byte for byte, also for negative and integral indices and
    wrapping; so does a whole generated record with the formula in its place."""
    from heliship.airwake import generator as gen

    rng = np.random.default_rng(5)
    boxes = [rng.standard_normal((12, 8, 6, 3)).astype(np.float32) for _ in range(2)]
    f1 = rng.uniform(-30.0, 30.0, (7, 40))
    f2, f3 = rng.uniform(-9.0, 17.0, 40), rng.uniform(-7.0, 13.0, 40)
    f1[0, :6], f2[:4], f3[4:8] = np.round(f1[0, :6]), np.round(f2[:4]), 5.0
    got = gen._sample_boxes(boxes, f1, f2, f3)
    for b, g in zip(boxes, got):
        ref = _trilinear_formula(b, f1, f2[None, :], f3[None, :])
        assert all(np.ascontiguousarray(ref[..., k]).tobytes() == g[k].tobytes() for k in range(3))
    new = generate_airwake(30.0, grid="smoke", seed=4, wind_speed=40.0, duration=10.0)
    monkeypatch.setattr(gen, "_sample_boxes", lambda bs, f1, f2, f3: [
        [r[..., k] for k in range(3)] for r in (_trilinear_formula(b, f1, f2[None, :], f3[None, :]) for b in bs)])
    old = generate_airwake(30.0, grid="smoke", seed=4, wind_speed=40.0, duration=10.0)
    for c in ("u", "v", "w"):
        assert old.dataset[c].values.tobytes() == new.dataset[c].values.tobytes(), c
