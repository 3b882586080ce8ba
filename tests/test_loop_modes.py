"""The flown loop linearised at the start (heliship.simulation.loop_modes)."""

import control as ct
import numpy as np
import pytest

import heliship
from heliship.errors import ConfigurationError
from heliship.simulation import StateSpaceController, loop_modes

DT = 0.01


@pytest.fixture(scope="module")
def model():
    return heliship.load_model("uh60a")


@pytest.fixture(scope="module")
def trim30(model):
    return heliship.trim(model, 30.0)


def _rk4(h):
    return 1 + h + h ** 2 / 2 + h ** 3 / 6 + h ** 4 / 24


def _nearest(z, ref):
    return max(float(np.min(np.abs(z - r))) for r in ref)


def test_bare_aircraft_step_is_the_rk4_polynomial_of_the_linearisation(model, trim30):
    # at a trim the Jacobian of one RK4 step is R(A dt) exactly (f(x0) = 0 removes the
    # second-derivative terms); restricted to the model's states (the loop also carries the
    # position, and the altitude changes the density: 9e-6 per ft, which the linearisation at a
    # fixed altitude leaves out) its eigenvalues are R(lambda dt), to 1e-7 in z (1e-5 1/s in s:
    # the conditioning of the slow modes' eigenvalues and the trim residual)
    lm = loop_modes(model, trim30, dt_s=DT)
    lin = heliship.linearize(model, trim30)
    names = list(lin.state_labels)
    idx = [lm.carry_names.index(n) for n in names]
    Jm = lm.jacobian[np.ix_(idx, idx)]
    z = np.linalg.eigvals(Jm)
    lam = np.linalg.eigvals(np.asarray(lin.A))
    assert _nearest(z, _rk4(lam * DT)) < 1e-7
    # and the whole loop: the slow modes move by the altitude coupling, under 2e-3 1/s
    s_rk4 = np.log(_rk4(lam * DT)) / DT
    assert max(float(np.min(np.abs(lm.s - s))) for s in s_rk4) < 2e-3
    # the bare UH-60A at 30 kt is unstable (heliship's linearisation, self-produced value 0.437 1/s)
    assert lm.max_real == pytest.approx(float(lam.real.max()), abs=2e-3)
    assert not lm.stable
    top = lm.unstable().iloc[0]
    assert top.omega_d_rad_s == pytest.approx(0.0, abs=1e-9)
    assert {"u", "theta"} <= {s.split()[0] for s in top.states.split(", ")}


def test_a_state_feedback_loop_matches_the_discrete_closed_loop(model, trim30):
    # a pitch-rate and roll-rate damper closed in the loop against the same law closed by
    # python-control on the ZOH-discretised linearisation: the loop's slow modes (|s| < 10 rad/s)
    # agree to the RK4-versus-exponential difference, O((lambda dt)^5)
    lin = heliship.linearize(model, trim30)
    names = list(lin.state_labels)
    K = ct.ss([], [], [], [[2.0, 0.0], [0.0, 3.0]], inputs=["p", "q"], outputs=["rsas", "psas"])  # %/(rad/s)
    law = StateSpaceController(K, limits={"rsas": {"position": (-10, 10)}, "psas": {"position": (-10, 10)}},
                               name="damper")
    lm = loop_modes(model, trim30, controller=law, dt_s=DT)
    idx = [lm.carry_names.index(n) for n in names]
    Jm = lm.jacobian[np.ix_(idx, idx)]
    A = np.asarray(lin.A)
    B = np.asarray(lin.B)[:, [list(lin.input_labels).index(c) for c in ("delta_lat", "delta_lon")]]
    S = np.zeros((2, len(names)))
    S[0, names.index("p")] = 1.0
    S[1, names.index("q")] = 1.0
    sysd = ct.c2d(ct.ss(A, B, np.eye(len(names)), 0), DT, "zoh")
    Acl = np.asarray(sysd.A) + np.asarray(sysd.B) @ np.asarray(K.D) @ S
    zc = np.linalg.eigvals(Acl)
    zl = np.linalg.eigvals(Jm)
    slow = zc[np.abs(np.log(zc) / DT) < 10.0]
    assert _nearest(zl, slow) < 1e-6
    # the dampers change the loop: its modes are not the bare aircraft's
    bare = np.linalg.eigvals(loop_modes(model, trim30, dt_s=DT).jacobian[np.ix_(idx, idx)])
    assert _nearest(zl, bare[np.abs(np.log(bare) / DT) < 10.0]) > 1e-3


def test_loop_modes_table_and_repr(model, trim30):
    lm = loop_modes(model, trim30, dt_s=DT)
    t = lm.table()
    assert list(t.columns) == ["real_1_s", "omega_n_rad_s", "omega_d_rad_s", "damping", "time_to_double_s", "states"]
    assert (t.omega_d_rad_s >= 0).all()
    assert "LoopModes" in repr(lm) and "unstable" in repr(lm)
    for part in lm.participation:
        assert sum(part.values()) <= 1.0 + 1e-9


def test_loop_modes_refuses_bad_step(model, trim30):
    with pytest.raises(ConfigurationError, match=r"dt_s = 0.5 is outside the allowed range \(0, 0.1\] s"):
        loop_modes(model, trim30, dt_s=0.5)


def test_gust_spectra_of_a_flown_loop_integrate_to_its_variance():
    # the station-keeping loop at 30 kt (baseline SAS, jship pilot) in the Table 5.1 30 deg gusts:
    # stable at the start, and its one-sided PSDs integrate over 0..pi/dt to the variances of the
    # discrete Lyapunov equation with samples of variance pi/dt (heliship's unit-PSD convention)
    import scipy.linalg

    from heliship.tasks import FlightSetup, prepare

    p = prepare(FlightSetup(task="station_keeping", wod_deg=30.0, gusts="table51",
                            task_parameters={"lead_in_speed": 0.0, "hold_time": 40.0}, compile=False))
    lm = p.loop_modes()
    assert lm.stable and lm.noise_jacobian.shape == (len(lm.carry_names), 6)
    S = scipy.linalg.solve_discrete_lyapunov(lm.jacobian, (np.pi / DT) * lm.noise_psd *
                                             lm.noise_jacobian @ lm.noise_jacobian.T)
    w = np.linspace(0.0, np.pi / DT * (1 - 1e-9), 20001)
    for name in ("p", "q", "held.pilot.delta_lon"):
        i = lm.carry_names.index(name)
        assert np.trapezoid(lm.psd(name, w)[name], w) == pytest.approx(S[i, i], rel=1e-6)
    with pytest.raises(ConfigurationError, match="omega must be in"):
        lm.psd("p", [400.0])
    with pytest.raises(ConfigurationError, match="not in the loop's carry"):
        lm.psd("beta", [1.0])
    with pytest.raises(ConfigurationError, match="linearised without gusts"):
        lm.__class__(**{**lm.__dict__, "noise_jacobian": None}).psd("p", [1.0])
