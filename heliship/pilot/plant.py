"""The plant the OCM pilot is designed on (seed sec. 3.1, Fig. 3.2).

At one airspeed, :func:`pilot_plant` assembles, for one pilot axis:

1. the residualised 9-state rigid-body model (quasi-static rotor and inflow) of the linear
   model at that speed, decoupled as the seed does into the longitudinal (``u q theta``,
   longitudinal cyclic), lateral-directional (``v p r phi psi``, lateral cyclic and pedals) and
   vertical (``w``, collective) models -- or, with ``axis="coupled"``, the whole 9-state model
   with all four controls (the cross-coupling derivatives are kept and the four crossovers
   are tuned together);
2. the SAS of the aircraft being flown (any linear controller from the rigid-body states to
   SAS commands; default the baseline SAS), closed around the airframe: its command adds to
   the pilot's stick;
3. gust shaping filters driving the gust inputs, so the gusts are coloured noise the pilot's
   estimator knows. By default first-order filters ``K/(s + omega)``, the form of seed
   Fig. 3.2, with the zero-frequency gain and the variance of the seed's Table 5.1 filters
   (:func:`first_order_gusts`); the full third-order Table 5.1 filters are an option
   (``gust_model="table51"``). Why first order: the 30 deg WOD filters have lightly damped
   poles near 2.7 rad/s (``H_w``), and an estimator that models them puts a notch into the
   pilot's loop right at the crossovers of the presets, so that the crossover jumps across
   it as the weight changes and some targets have no solution;
4. integrators for the earth position (heading-aligned axes ``x`` along the trim heading,
   ``y`` to the right, ``z`` down, linearised kinematics at the trim attitude) and for the
   integrated position, so both enter the cost (seed Fig. 3.2);
5. per pilot output the pilot's own dynamics: the commanded control ``u_c`` (the integral of
   the control rate ``mu``: control-rate weighting by augmentation), the neuromotor lag
   ``1/(tau_n s + 1)`` (seed Fig. 3.1) on which the motor noise acts, and the Pade
   approximation of the time delay, whose output is the stick.

Why the delay is a Pade block on the pilot's output and not KBL's predictor: the exact KBL
delay (a Kalman filter on delayed observations plus a least-mean-square predictor) is not a
finite-dimensional LTI system, so it cannot be tabulated as (Ac, Bc, Cc, Dc), interpolated
in airspeed (seed eq. 3.8) or stepped in the nonlinear simulation; a Pade block can (Davidson
and Schmidt). The delay is the same scalar ``exp(-s tau) I`` on every channel, so it commutes
through the MIMO loop: any loop broken at a pilot output sees the same delay whether it is
put on the observations (as drawn in seed Fig. 3.1) or on the outputs, and on the outputs it
costs ``order`` states per control instead of per observation.

The free parameter of the crossover tuning is the control-rate weight (seed sec. 3.1: "the
weighting parameters in R"); ``tau_n`` stays at its value as an explicit block. (With
control-rate weighting alone the neuromotor lag is ``inv(L_u)`` of the LQR gain, so pinning
it would fix q/r and leave nothing to tune.)

The perceived variables of each axis are the position error, its integral and the attitude
(heading for the directional axis); each is perceived with its rate. Every observation gets a
white observation noise (set by the noise fixed point of :mod:`heliship.pilot.ocm`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import ConfigurationError
from .parameters import CHANNEL_INPUT, OCMParameters, load_parameters

RIGID = ("u", "v", "w", "p", "q", "r", "phi", "theta", "psi")
GUSTS = ("u_g", "v_g", "w_g", "p_g", "q_g", "r_g")
POSITION = ("x", "y", "z")

AXES = {
    "lon": {"states": ("u", "q", "theta"), "channels": ("lon",), "positions": ("x",),
            "attitudes": ("theta",), "gusts": ("u_g", "w_g", "q_g")},
    "lat": {"states": ("v", "p", "r", "phi", "psi"), "channels": ("lat", "ped"), "positions": ("y",),
            "attitudes": ("phi", "psi"), "gusts": ("v_g", "p_g", "r_g"), "weighted": ("v",),
            "integrated": ("psi",)},
    "vert": {"states": ("w",), "channels": ("col",), "positions": ("z",), "attitudes": (),
             "gusts": ("w_g",)},
    "coupled": {"states": RIGID, "channels": ("lat", "lon", "col", "ped"), "positions": POSITION,
                "attitudes": ("phi", "theta", "psi"), "gusts": GUSTS, "weighted": ("v",),
                "integrated": ("psi",)},
}
"""The pilot axes: vehicle states, pilot channels, positions, perceived attitudes, gusts.

The gust components of a decoupled axis are those acting mainly on its states (the vertical
gust also changes the longitudinal derivatives' angle of attack, so it drives the longitudinal
axis too)."""

PRIMARY = {"lon": "theta", "lat": "phi", "ped": "psi", "col": "z"}
"""Primary perceived variable of each channel: the controlled element of the crossover model."""

SAS_AXES = {"rsas": "delta_lat", "psas": "delta_lon", "csas": "delta_col", "ysas": "delta_ped"}


@dataclass(repr=False)
class PilotPlant:
    """The augmented design plant of one pilot axis at one airspeed.

    The state is ``chi = [vehicle | positions | integrated positions | SAS | gust filters |
    per channel: u_c, neuromotor lag, Pade states]``; the input is the control rate ``mu``
    (one per channel). ``chi_dot = A chi + B mu + Gamma w`` with ``w`` the gust noises (unit
    one-sided PSD, intensity pi) followed by the motor noises; observations
    ``y = C chi (+ observation noise)``; weighted variables ``z = Cz chi`` with largest
    deviations ``z_max``.

    The vehicle part (``n_vehicle`` states, input the stick) and the pilot's chain
    (``mu -> stick``) are also kept separately for breaking loops at the stick:
    ``Av, Bv, Cv`` and ``Ah, Bh, Ch, Dh``.
    """

    axis: str
    speed_kt: float
    channels: tuple
    A: np.ndarray
    B: np.ndarray
    Gamma: np.ndarray
    W: np.ndarray
    C: np.ndarray
    Cz: np.ndarray
    z_max: np.ndarray
    state_names: tuple
    observation_names: tuple
    z_names: tuple
    n_vehicle: int
    n_gust_noise: int
    command_index: tuple
    Av: np.ndarray
    Bv: np.ndarray
    Cv: np.ndarray
    Ah: np.ndarray
    Bh: np.ndarray
    Ch: np.ndarray
    Dh: np.ndarray
    parameters: OCMParameters
    operating_point: dict = field(default_factory=dict)
    notes: tuple = ()

    @property
    def inputs(self):
        """Model inputs driven by the pilot's channels."""
        return tuple(CHANNEL_INPUT[c] for c in self.channels)

    @property
    def n_states(self):
        return self.A.shape[0]

    def observation(self, name):
        """Index of a perceived variable (or rate) in ``C``."""
        try:
            return self.observation_names.index(name)
        except ValueError:
            raise ConfigurationError(f"{name!r} is not perceived on the {self.axis} axis; "
                                     f"perceived: {self.observation_names}") from None

    def primary(self, channel):
        """Observation index of the channel's primary variable (theta, phi, psi or z)."""
        return self.observation(PRIMARY[channel])

    def __repr__(self):
        return (f"<PilotPlant {self.axis} axis at {self.speed_kt:g} kt: {self.n_states} states "
                f"({self.n_vehicle} vehicle+SAS+gust, {self.n_states - self.n_vehicle} pilot chain), "
                f"channels {self.channels}, {len(self.observation_names)} observations "
                f"{self.observation_names}>")


# --------------------------------------------------------------------------- pieces
def _realise(num, den):
    """Controllable canonical (A, B, C, D) of a proper SISO num/den (descending powers)."""
    num = np.atleast_1d(np.asarray(num, float))
    den = np.trim_zeros(np.atleast_1d(np.asarray(den, float)), "f")
    n = den.size - 1
    num = np.concatenate([np.zeros(max(den.size - num.size, 0)), num])[-den.size:] / den[0]
    den = den / den[0]
    d = num[0]
    if n == 0:
        return np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), np.array([[d]])
    a = np.zeros((n, n))
    a[0, :] = -den[1:]
    a[1:, :-1] = np.eye(n - 1)
    b = np.zeros((n, 1))
    b[0, 0] = 1.0
    return a, b, (num[1:] - d * den[1:]).reshape(1, n), np.array([[d]])


def pade_block(delay, order):
    """(A, B, C, D) of the Pade approximation of ``exp(-delay s)`` (empty for no delay)."""
    import control as ct

    if delay == 0 or order == 0:
        return np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), np.ones((1, 1))
    num, den = ct.pade(delay, order)
    return _realise(num, den)


def kinematics(operating_point, state_names=None):
    """Linearised earth-velocity map (3 x 6) at the trim attitude.

    Rows ``x_dot y_dot z_dot`` in heading-aligned earth axes (x along the trim heading, z down),
    columns ``u v w phi theta psi`` (perturbations; internal units).
    """
    op = operating_point or {}
    names = list(state_names or op.get("state_names", ()))
    x = np.asarray(op.get("x", ()), float)
    try:
        u0, v0, w0, phi0, th0 = (x[names.index(k)] for k in ("u", "v", "w", "phi", "theta"))
    except (ValueError, IndexError):
        raise ConfigurationError("the linear model carries no trim point with u v w phi theta "
                                 "(operating_point): the position kinematics need it") from None

    def vel(s):
        u, v, w, ph, th, ps = s
        cph, sph, cth, sth, cps, sps = np.cos(ph), np.sin(ph), np.cos(th), np.sin(th), np.cos(ps), np.sin(ps)
        R = np.array([[cth * cps, sph * sth * cps - cph * sps, cph * sth * cps + sph * sps],
                      [cth * sps, sph * sth * sps + cph * cps, cph * sth * sps - sph * cps],
                      [-sth, sph * cth, cph * cth]])
        return R @ np.array([u, v, w])

    s0 = np.array([u0, v0, w0, phi0, th0, 0.0])
    J = np.zeros((3, 6))
    for j in range(6):
        h = 1e-6 * max(1.0, abs(s0[j]))
        e = np.zeros(6)
        e[j] = h
        J[:, j] = (vel(s0 + e) - vel(s0 - e)) / (2 * h)
    return J


VEHICLES = ("rigid", "rotor")


def _vehicle(sys, axis, vehicle="rigid"):
    """A, B (axis controls), G (axis gusts) of the decoupled vehicle model and its state names.

    ``vehicle="rigid"``: the 9-state rigid-body model (a full model is residualised), the axis's
    states selected. ``"rotor"``: the full model's axis states followed by all its rotor and
    inflow states, selected without residualisation (the cross-axis rigid-body couplings are
    dropped as for the rigid model; the rotor keeps its couplings with the axis's states)."""
    from ..linear import residualize

    names = list(sys.state_labels)
    need = list(AXES[axis]["states"])
    missing = [s for s in need if s not in names]
    if missing:
        raise ConfigurationError(f"the linear model lacks the state(s) {missing} needed by the {axis} "
                                 f"pilot axis (it has {names}); use the 9-state rigid-body model "
                                 f"(linear_table(..., reduction='9')) or the full model")
    if not set(RIGID) <= set(names):
        raise ConfigurationError(f"the linear model lacks rigid-body state(s) "
                                 f"{sorted(set(RIGID) - set(names))}: the pilot plant needs the 9-state model")
    if vehicle == "rotor":
        extra = [s for s in names if s not in RIGID]
        if not extra:
            raise ConfigurationError("vehicle='rotor' needs the full linear model with its rotor and inflow states "
                                     "(linear_table(..., reduction='full')); this one has only the rigid-body states")
        need = need + extra
    elif set(names) != set(RIGID):
        sys = residualize(sys, list(RIGID))
        names = list(sys.state_labels)
    idx = [names.index(s) for s in need]
    inputs = list(sys.input_labels)
    chans = AXES[axis]["channels"]
    try:
        ib = [inputs.index(CHANNEL_INPUT[c]) for c in chans]
    except ValueError:
        raise ConfigurationError(f"the linear model has inputs {inputs}; the pilot needs "
                                 f"{[CHANNEL_INPUT[c] for c in chans]}") from None
    G = getattr(sys, "G", None)
    if G is None:
        gcols = [i for i, n in enumerate(inputs) if n in GUSTS]
        if len(gcols) != 6:
            raise ConfigurationError("the linear model has no gust inputs u_g ... r_g (linearise with gusts=True)")
        G = np.asarray(sys.B)[:, gcols]
    A = np.asarray(sys.A)[np.ix_(idx, idx)]
    B = np.asarray(sys.B)[np.ix_(idx, ib)]
    gi = [GUSTS.index(g) for g in AXES[axis]["gusts"]]
    Gv = np.asarray(G)[np.ix_(idx, gi)]
    return A, B, Gv, need


def _sas_block(sas, axis):
    """The part of the SAS acting on the axis: (A, B, C, D, input state names, output channels)."""
    import control as ct

    if sas is None:
        return None
    outs = list(sas.output_labels)
    stick = []
    for o in outs:
        inp = SAS_AXES.get(o, o)
        if inp not in CHANNEL_INPUT.values():
            raise ConfigurationError(f"SAS output {o!r} is not a SAS command {tuple(SAS_AXES)} or a stick input")
        stick.append(inp)
    ins = list(sas.input_labels)
    bad = [i for i in ins if i not in RIGID]
    if bad:
        raise ConfigurationError(f"the SAS measures {bad}, which the 9-state plant does not have "
                                 f"(states {RIGID})")
    chans = [CHANNEL_INPUT[c] for c in AXES[axis]["channels"]]
    io = [k for k, s in enumerate(stick) if s in chans]
    if not io:
        return None
    ii = [k for k, i in enumerate(ins) if i in AXES[axis]["states"]]
    D = np.asarray(sas.D)
    dropped = [ins[k] for k in range(len(ins)) if k not in ii
               and (np.any(D[np.ix_(io, [k])]) or _channel_gain(sas, io, k))]
    if not ii:
        return None
    sub = ct.ss(sas.A, np.asarray(sas.B)[:, ii], np.asarray(sas.C)[io], D[np.ix_(io, ii)])
    if sub.nstates:
        sub = ct.minreal(sub, tol=1e-9, verbose=False)
    return (np.asarray(sub.A), np.asarray(sub.B), np.asarray(sub.C), np.asarray(sub.D),
            [ins[k] for k in ii], [stick[k] for k in io], dropped)


def _channel_gain(sas, io, k):
    """Whether SAS input k reaches outputs io (for the note on decoupling)."""
    A, B, C = (np.asarray(m) for m in (sas.A, sas.B, sas.C))
    if A.size == 0:
        return False
    M = B[:, [k]]
    for _ in range(A.shape[0]):
        if np.any(np.abs(C[io] @ M) > 1e-12):
            return True
        M = A @ M
    return False


def first_order_gusts(wod_deg=30, *, path=None):
    """First-order gust shaping filters ``K / (s + omega)`` (the form of seed Fig. 3.2).

    Per component, ``K`` and ``omega`` give the Table 5.1 filter's zero-frequency gain and its
    variance (heliship's unit one-sided white noise): ``omega = 2 sigma^2 / (pi H(0)^2)``,
    ``K = H(0) omega``. Same inputs ``n_u ... n_r`` and outputs ``u_g ... r_g`` as
    :func:`heliship.airwake.filters.gust_filter_ss`.
    """
    import control as ct

    from ..airwake.filters import gust_filters, psd_variance

    H = gust_filters(wod_deg, path=path)
    comps = ("u", "v", "w", "p", "q", "r")
    a, b, c = np.zeros((6, 6)), np.eye(6), np.zeros((6, 6))
    for k, comp in enumerate(comps):
        h = H[comp]
        num, den = np.ravel(h.num[0][0]), np.ravel(h.den[0][0])
        h0 = num[-1] / den[-1]
        var = psd_variance(h)
        om = 2.0 * var / (np.pi * h0 ** 2)
        a[k, k] = -om
        c[k, k] = h0 * om
    return ct.ss(a, b, c, np.zeros((6, 6)), inputs=[f"n_{x}" for x in comps],
                 outputs=[f"{x}_g" for x in comps], states=[f"{x}_g_x1" for x in comps],
                 name=f"W_g1_wod{int(round(float(wod_deg)))}")


def _gust_block(params, components, gust_filters=None):
    from ..airwake.filters import gust_filter_ss

    if gust_filters is not None:
        W = gust_filters
    elif params.gust_model == "first-order":
        W = first_order_gusts(params.wod_deg)
    else:
        W = gust_filter_ss(params.wod_deg)
    outs = list(W.output_labels)
    missing = [g for g in components if g not in outs]
    if missing:
        raise ConfigurationError(f"the gust filter block has no output(s) {missing}")
    io = [outs.index(g) for g in components]
    A, B, C, D = (np.asarray(m) for m in (W.A, W.B, W.C, W.D))
    # keep the states and noises reaching the chosen outputs (the filter blocks are diagonal)
    reach = np.zeros(A.shape[0], bool)
    M = C[io].T.copy()
    for _ in range(max(A.shape[0], 1)):
        reach |= np.any(np.abs(M) > 0, axis=1)
        M = A.T @ M
    si = np.flatnonzero(reach)
    ni = [j for j in range(B.shape[1]) if np.any(B[si, j]) or np.any(D[io, j])]
    names = [list(W.state_labels)[k] for k in si]
    return A[np.ix_(si, si)], B[np.ix_(si, ni)], C[np.ix_(io, si)], D[np.ix_(io, ni)], names, \
        [list(W.input_labels)[j] for j in ni]


# --------------------------------------------------------------------------- assembly
def pilot_plant(linear, axis, *, speed_kt=None, parameters=None, sas="baseline", gust_filters=None,
                vehicle="rigid"):
    """The augmented design plant of one pilot axis.

    Parameters
    ----------
    linear : control.StateSpace or LinearTable
        A heliship linear model (9-state rigid body or full, with gust inputs and its trim
        point), or a table of them (then ``speed_kt`` selects or interpolates one).
    axis : {"lon", "lat", "vert", "coupled"}
    speed_kt : float, optional
        Airspeed [kt] (needed with a table; must lie inside it).
    parameters : OCMParameters, optional
        Default :func:`~heliship.pilot.parameters.load_parameters`.
    sas : "baseline", None or control.StateSpace
        The aircraft's SAS: inputs rigid-body states (``p q r phi ...``), outputs SAS commands
        (``rsas psas ysas csas``) or stick inputs, in percent. ``None``: bare airframe.
    gust_filters : control.StateSpace, optional
        Gust block (noises -> ``u_g ... r_g``); default by ``parameters.gust_model``:
        :func:`first_order_gusts` (seed Fig. 3.2) or the full Table 5.1 filters, at
        ``parameters.wod_deg``.
    vehicle : {"rigid", "rotor"}
        The pilot's internal model of the aircraft: the seed's residualised 9-state rigid body
        (default), or the axis's rigid-body states with the full model's rotor and inflow
        states (needs the full linear model). The rotor model is for a SAS whose gains reach
        the rotor modes: the residualised model misses their lag near the pilot's crossovers.
    """
    if axis not in AXES:
        raise ConfigurationError(f"axis must be one of {tuple(AXES)}, got {axis!r}")
    if vehicle not in VEHICLES:
        raise ConfigurationError(f"vehicle must be one of {VEHICLES}, got {vehicle!r}")
    params = parameters if parameters is not None else load_parameters()
    if hasattr(linear, "systems") and hasattr(linear, "at"):
        if speed_kt is None:
            raise ConfigurationError("pilot_plant: give speed_kt with a linear-model table")
        sys = linear.at(speed_kt)
    else:
        sys = linear
    op = getattr(sys, "operating_point", {}) or {}
    speed = float(op.get("speed_kt", speed_kt if speed_kt is not None else np.nan))
    if isinstance(sas, str):
        if sas != "baseline":
            raise ConfigurationError(f"sas must be 'baseline', None or a StateSpace, got {sas!r}")
        from ..design.plants import baseline_sas

        sas = baseline_sas()
    spec = AXES[axis]
    notes = []
    Ax, Bx, Gx, vstates = _vehicle(sys, axis, vehicle)
    nx, m = len(vstates), len(spec["channels"])
    J = kinematics(op, op.get("state_names"))
    kin_cols = ("u", "v", "w", "phi", "theta", "psi")
    pos = list(spec["positions"])
    npos = len(pos)
    # position rates from the axis states only (the decoupling drops the other terms)
    Kp = np.zeros((npos, nx))
    for i, p in enumerate(pos):
        for j, s in enumerate(vstates):
            if s in kin_cols:
                Kp[i, j] = J[POSITION.index(p), kin_cols.index(s)]
    if axis != "coupled":
        dropped = [(p, c) for p in pos for c in kin_cols if c not in vstates
                   and abs(J[POSITION.index(p), kin_cols.index(c)]) > 1e-6]
        if dropped:
            notes.append("decoupled kinematics drop " + ", ".join(f"d{p}/d{c}" for p, c in dropped))
    sb = _sas_block(sas, axis)
    if sb is not None:
        Ak, Bk, Ck, Dk, kin, kout, kdrop = sb
        if kdrop:
            notes.append(f"decoupled SAS drops its cross-axis input(s) {kdrop}")
        S = np.zeros((len(kin), nx))
        for i, s in enumerate(kin):
            S[i, vstates.index(s)] = 1.0
        M = np.zeros((m, len(kout)))
        for j, s in enumerate(kout):
            M[[CHANNEL_INPUT[c] for c in spec["channels"]].index(s), j] = 1.0
    else:
        Ak, Bk, Ck, Dk = np.zeros((0, 0)), np.zeros((0, 0)), np.zeros((m, 0)), np.zeros((m, 0))
        S, M = np.zeros((0, nx)), np.zeros((m, 0))
    nk = Ak.shape[0]
    Ag, Bg, Cg, Dg, gnames, nnames = _gust_block(params, spec["gusts"], gust_filters)
    ng, nn = Ag.shape[0], Bg.shape[1]

    # ---- vehicle part: [x_v, pos, int, sas, gust]; input stick (m); noise n (nn)
    iatt = list(spec.get("integrated", ()))
    nint = npos + len(iatt)
    nv = nx + npos + nint + nk + ng
    iv, ip, ii, ik, ig = 0, nx, nx + npos, nx + npos + nint, nx + npos + nint + nk
    Av = np.zeros((nv, nv))
    Bv = np.zeros((nv, m))
    Gn = np.zeros((nv, nn))
    Av[iv:ip, iv:ip] = Ax + (Bx @ M @ Dk @ S if Dk.size else 0.0)
    if nk:
        Av[iv:ip, ik:ig] = Bx @ M @ Ck
        Av[ik:ig, ik:ig] = Ak
        Av[ik:ig, iv:ip] = Bk @ S
    Av[iv:ip, ig:] = Gx @ Cg
    Gn[iv:ip] = Gx @ Dg
    Av[ig:, ig:] = Ag
    Gn[ig:] = Bg
    Av[ip:ii, iv:ip] = Kp
    Av[ii:ii + npos, ip:ii] = np.eye(npos)
    for k, a in enumerate(iatt):
        Av[ii + npos + k, vstates.index(a)] = 1.0
    Bv[iv:ip] = Bx
    vnames = (vstates + pos + [f"{p}_int" for p in pos] + [f"{a}_int" for a in iatt]
              + [f"sas_{k + 1}" for k in range(nk)]
              + [f"gust_{s}" for s in gnames])

    # ---- pilot chain per channel: u_c (integral of mu), neuromotor lag, Pade -> stick
    Ap, Bp, Cp, Dp = pade_block(params.delay, params.pade_order)
    npd = Ap.shape[0]
    nc = 2 + npd
    nh = m * nc
    Ah = np.zeros((nh, nh))
    Bh = np.zeros((nh, m))
    Ch = np.zeros((m, nh))
    Dh = np.zeros((m, m))
    Gm = np.zeros((nh, m))
    hnames = []
    cmd = []
    tau = params.tau_n
    for j, ch in enumerate(spec["channels"]):
        o = j * nc
        cmd.append(nv + o)
        Bh[o, j] = 1.0                      # u_c_dot = mu
        Ah[o + 1, o] = 1.0 / tau            # lag_dot = (u_c + v_m - lag) / tau_n
        Ah[o + 1, o + 1] = -1.0 / tau
        Gm[o + 1, j] = 1.0 / tau
        if npd:
            Ah[o + 2:o + nc, o + 2:o + nc] = Ap
            Ah[o + 2:o + nc, o + 1] = Bp[:, 0]
            Ch[j, o + 2:o + nc] = Cp[0]
        Ch[j, o + 1] = Dp[0, 0]
        hnames += [f"{ch}_command", f"{ch}_lag"] + [f"{ch}_pade_{k + 1}" for k in range(npd)]

    n = nv + nh
    A = np.zeros((n, n))
    A[:nv, :nv] = Av
    A[:nv, nv:] = Bv @ Ch
    A[nv:, nv:] = Ah
    B = np.zeros((n, m))
    B[nv:] = Bh
    Gamma = np.zeros((n, nn + m))
    Gamma[:nv, :nn] = Gn
    Gamma[nv:, nn:] = Gm
    W = np.zeros(nn + m)
    W[:nn] = np.pi  # heliship's unit white noise: one-sided PSD 1 per rad/s = intensity pi
    names = vnames + hnames

    # ---- perceived variables and their rates
    Cpos = np.zeros((0, n))
    obs_rows, obs_names = [], []

    def sel(name):
        r = np.zeros(n)
        r[names.index(name)] = 1.0
        return r

    for p in pos:
        obs_rows += [sel(f"{p}_int"), sel(p), sel(p) @ A]
        obs_names += [f"{p}_int", p, f"{p}_dot"]
    for a in spec["attitudes"]:
        if a in iatt:
            obs_rows.append(sel(f"{a}_int"))
            obs_names.append(f"{a}_int")
        obs_rows += [sel(a), sel(a) @ A]
        obs_names += [a, f"{a}_dot"]
    C = np.array(obs_rows) if obs_rows else Cpos
    if np.any(C[:, nv:]):
        raise ConfigurationError("a perceived variable depends on the pilot's own chain states")
    for k, nm in enumerate(obs_names):
        if np.any(np.abs(C[k] @ B) > 0) or np.any(np.abs(C[k] @ Gamma) > 0):
            raise ConfigurationError(f"perceived variable {nm!r} has a direct white-noise or control-rate feed-through")
    # ---- weighted variables (seed sec. 3.1: each scaled by its largest expected deviation)
    dev = params.max_deviation or load_parameters().max_deviation
    z_rows, z_names, z_max = [], [], []
    for p in pos:
        z_rows += [sel(p), sel(f"{p}_int"), sel(p) @ A]
        z_names += [p, f"{p}_int", f"{p}_dot"]
        z_max += [dev[p], dev[p] * params.integral_time, dev[f"{p}_dot"]]
    for a in spec["attitudes"] + spec.get("weighted", ()):
        z_rows.append(sel(a))
        z_names.append(a)
        z_max.append(dev[a])
    for a in iatt:
        z_rows.append(sel(f"{a}_int"))
        z_names.append(f"{a}_int")
        z_max.append(dev[a] * params.integral_time)
    if axis != "coupled":
        notes.append(f"decoupled {axis} axis: states {tuple(vstates)}, gusts {spec['gusts']}")
    return PilotPlant(axis=axis, speed_kt=speed, channels=tuple(spec["channels"]), A=A, B=B, Gamma=Gamma,
                      W=W, C=C, Cz=np.array(z_rows), z_max=np.array(z_max), state_names=tuple(names),
                      observation_names=tuple(obs_names), z_names=tuple(z_names), n_vehicle=nv,
                      n_gust_noise=nn, command_index=tuple(cmd), Av=Av, Bv=Bv, Cv=C[:, :nv].copy(),
                      Ah=Ah, Bh=Bh, Ch=Ch, Dh=Dh, parameters=params, operating_point=dict(op),
                      notes=tuple(notes))

