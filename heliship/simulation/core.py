"""``heliship.simulate``: nonlinear time simulation of the full model with controllers, gusts and airwake.

How a run goes
--------------
1. Check every argument before computing (names, ranges, the stick inside its stops over the
   whole input, dt below the RK4 stability limit of the model's fastest mode).
2. Build the step (:mod:`heliship.simulation.step`): model, gust filters and controllers in one
   CasADi Function, RK4; with ``compile=True`` (default: the model's ``compile`` option) it is
   generated as C, compiled once and cached on disk (:mod:`heliship.model.compile`), with the
   VM as fallback.
3. Integrate. Without an airwake nothing from Python is needed inside the run, so it goes in
   chunks of ``chunk`` steps through ``Function.mapaccum``; with an airwake every step
   samples the field at the aerodynamic points of the current state (between steps: a compiled
   C kernel where the step is compiled, numpy otherwise) and calls the step once.
4. After every chunk, check the new samples; the first invalid one (NaN, attitude or airspeed
   out of range, stick beyond its stops) stops the run with a
   :class:`~heliship.errors.SimulationError` that carries the result up to there.

Sampling: controls, gusts, noise and airwake are sampled at the start of each step and held
over it; controllers run at the step (see :mod:`heliship.simulation.controller`).

``method="cvodes"`` integrates the same held inputs with CasADi's CVODES (BDF, adaptive, tight
tolerances) between the steps instead of RK4: the reference for accuracy checks.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from ..errors import ConfigurationError, FlightConditionError, SimulationError
from ..model._casadi import ca
from .controller import STICK_INPUTS, Controller, StateSpaceController
from .gusts import GustSeries, StochasticGusts, as_gusts
from .inputs import as_controls
from .result import Simulation
from .signals import KINEMATIC, kinematic_expressions
from .step import build_step
from .wake import as_airwake

__all__ = ["simulate", "Envelope", "METHODS", "rk4_stability_limit"]

METHODS = ("rk4", "cvodes")
DEG = math.pi / 180.0
RK4_STABILITY_RADIUS = 2.785  # |lambda dt| on the negative real axis; 2.83 on the imaginary axis


@dataclass(frozen=True)
class Envelope:
    """The range the run must stay in (outside it a :class:`SimulationError` stops the run).

    Attributes
    ----------
    max_phi_deg, max_theta_deg : float
        Roll and pitch attitude limits [deg] (the Euler angles are singular at 90 deg pitch).
    max_airspeed_kt : float
        The model's data range (trim: 0-200 kt).
    min_height_ft, max_height_ft : float
        Altitude range of the atmosphere model [ft].
    max_rate_dps : float
        Body angular rates [deg/s].
    """

    max_phi_deg: float = 90.0
    max_theta_deg: float = 80.0
    max_airspeed_kt: float = 200.0
    min_height_ft: float = -1000.0
    max_height_ft: float = 20000.0
    max_rate_dps: float = 360.0


def _controllers(controller):
    if controller is None:
        return []
    items = controller if isinstance(controller, (list, tuple)) else [controller]
    out = []
    for k, c in enumerate(items):
        if isinstance(c, Controller) or (hasattr(c, "step_function") and hasattr(c, "commands")):
            out.append(c)
            continue
        import control

        if isinstance(c, control.LTI):
            out.append(StateSpaceController(c, name=f"k{k}" if len(items) > 1 else "controller"))
            continue
        from ..design.architecture import Architecture

        if isinstance(c, Architecture):
            raise ConfigurationError("controller: an Architecture needs its measurements named; use "
                                     "heliship.simulation.from_architecture(arch, params, measurements=[...])")
        raise ConfigurationError(f"controller: a Controller, a control.StateSpace or a list of them; "
                                 f"got {type(c).__name__}")
    return out


def _initial(model, initial, u0):
    from ..trim import TrimResult

    if isinstance(initial, TrimResult):
        if not initial.converged:
            raise ConfigurationError(f"initial: the trim did not converge (residual {initial.residual:.1e})")
        return np.asarray(initial.x, float).copy(), np.asarray(initial.u, float).copy(), np.asarray(initial.wind, float), initial
    if isinstance(initial, tuple) and len(initial) == 2:
        initial, u0 = initial
    x = np.asarray(initial, float).ravel()
    if x.size != model.n_states:
        raise ConfigurationError(f"initial: {x.size} states, the model has {model.n_states} ({model.state_names[:3]} ...)")
    if not np.all(np.isfinite(x)):
        raise ConfigurationError("initial: the state must be finite")
    if u0 is None:
        raise ConfigurationError("initial: a state vector needs the trim controls u0 (4 values [%])")
    u = np.asarray(u0, float).ravel()
    if u.size != 4 or not np.all(np.isfinite(u)):
        raise ConfigurationError("u0: 4 finite stick positions [%]")
    return x, u, np.zeros(3), None


def rk4_stability_limit(model, x, u, wind=None):
    """Largest ``dt`` [s] for which RK4 is stable for every eigenvalue of the model linearised at ``(x, u)``.

    Found by bisection on ``|R(lambda dt)| <= 1`` with ``R(z) = 1 + z + z^2/2 + z^3/6 + z^4/24``
    for every eigenvalue with negative real part (unstable modes diverge anyway). Returns
    ``(dt_max, eigenvalue that sets it)``.
    """
    nd = model.n_dynamic
    x = np.asarray(x, float).ravel()
    args = (np.asarray(u, float), np.zeros(6), np.zeros(model.n_ext), np.zeros(3) if wind is None else np.asarray(wind, float))
    # the same point gives the same limit: kept on the model (a run from a trim repeats it)
    ck = ("rk4_stability_limit", x.tobytes(), args[0].ravel().tobytes(), args[3].ravel().tobytes())
    cache = getattr(model, "_cache", None)
    if cache is not None and ck in cache:
        return cache[ck]
    out = _rk4_stability_limit(model, x, args, nd)
    if cache is not None:
        cache[ck] = out
    return out


def _rk4_stability_limit(model, x, args, nd):
    A = np.zeros((nd, nd))
    for j in range(nd):  # central differences on the VM Function (no compile, no symbolic Jacobian)
        h = 1e-6 * max(1.0, abs(x[j]))
        xp, xm = x.copy(), x.copy()
        xp[j] += h
        xm[j] -= h
        A[:, j] = (np.asarray(model.f_fn(xp, *args)).ravel()[:nd] - np.asarray(model.f_fn(xm, *args)).ravel()[:nd]) / (2 * h)
    lam = np.linalg.eigvals(A)
    lam = lam[lam.real < 0]
    if lam.size == 0:
        return math.inf, None

    def ok(dt):
        z = lam * dt
        R = 1 + z + z ** 2 / 2 + z ** 3 / 6 + z ** 4 / 24
        return bool(np.all(np.abs(R) <= 1 + 1e-12))

    lo, hi = 0.0, 10.0 / np.max(np.abs(lam))
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if ok(mid) else (lo, mid)
    z = lam * hi
    worst = lam[np.argmax(np.abs(1 + z + z ** 2 / 2 + z ** 3 / 6 + z ** 4 / 24))]
    return lo, complex(worst)


def simulate(model, initial, t_final_s, *, dt_s=0.01, controls=None, controller=None, gusts=None, airwake=None,
             wind=None, u0=None, method="rk4", compile=None, chunk=100, envelope=None, spot="spot_8",
             check_stability=True, progress=None, rtol=1e-10, atol=1e-10, name="run", cse=None,
             airwake_lookup="python", compile_options=None) -> Simulation:
    """Simulate the nonlinear model from ``initial`` for ``t_final_s`` seconds.

    Parameters
    ----------
    model : Model
    initial : TrimResult or array_like
        Start: a converged trim (its state, controls and wind), or a state vector (give ``u0``).
    t_final_s : float
        Duration [s] (> 0, at most 3600).
    dt_s : float
        Step [s] (default 0.01 s, GENHEL practice); must be below the RK4 stability limit of the
        model at the start (checked, see :func:`rk4_stability_limit`).
    controls : optional
        Pilot stick increments on the trim [%]: None (hold trim), an input helper
        (:func:`~heliship.simulation.inputs.doublet` ...), their sum, a
        :class:`~heliship.simulation.inputs.TimeHistory`, a DataFrame, or a callable of t.
    controller : Controller, control.StateSpace or list, optional
        Feedback laws in the loop (:mod:`heliship.simulation.controller`).
    gusts : optional
        :class:`~heliship.simulation.gusts.StochasticGusts` (Table 5.1 filters, seeded white
        noise), ``"table51:30"``, or a CG gust time series (:class:`GustSeries`, DataFrame).
    airwake : AirwakeInLoop, AirwakeField or path, optional
        Ship airwake at every aerodynamic point (:mod:`heliship.simulation.wake`).
    wind : array_like, optional
        Steady wind [ft/s, earth axes]; default the trim's wind.
    method : {"rk4", "cvodes"}
        Fixed-step RK4 (default) or the CVODES reference with the same held inputs.
    compile : bool, optional
        Compile the step to C (default ``model.options.compile``).
    chunk : int
        Steps per ``mapaccum`` call (runs without airwake).
    envelope : Envelope, optional
        Limits that stop the run.
    spot : str or None
        Landing spot the ``*_spot`` positions refer to when an airwake is given.
    check_stability : bool
        Refuse a ``dt`` above the RK4 stability limit at the start.
    progress : bool, optional
        Print progress every 10 s of wall time (default: for runs over 10 000 steps).
    rtol, atol : float
        CVODES tolerances (``method="cvodes"``).
    airwake_lookup : {"python", "step"}
        Look the airwake up between steps (default, one step per call; compiled C where the step
        is compiled, see ``compile_options``, else numpy), or inside the
        CasADi step (a linear interpolant on the record, chunked like a run without airwake; the
        same values to rounding, but CasADi copies the record at every look-up, so this pays only
        for small records; not for ``outside="raise"`` or the ``equal_power`` fade).
    cse : bool, optional
        Merge common subexpressions of the step (3 s more to build, 30 % faster to run; default:
        when compiling or for runs over 20 000 steps).
    compile_options : dict, optional
        ``flags`` and ``patch_source`` for :func:`heliship.model.compile.compiled` (default: its
        defaults), ``expanded_core`` (bool) for the model part as one expanded SX graph
        (:func:`heliship.simulation.step.build_step`), ``airwake_sampler`` (``"c"``, default
        where the step is compiled: the airwake look-up between steps as a compiled kernel, or
        ``"numpy"``). ``{"flags": PLAIN_FLAGS, "patch_source": False, "expanded_core": True,
        "airwake_sampler": "numpy"}`` is the earliest, slowest build, with the same results.

    Returns
    -------
    Simulation

    Raises
    ------
    SimulationError
        The run diverged or left the envelope; ``err.result`` holds the partial result.
    ConfigurationError, FlightConditionError
        Bad arguments (named, with the allowed range).
    """
    t_wall = time.perf_counter()
    if method not in METHODS:
        raise ConfigurationError(f"method must be one of {list(METHODS)}, got {method!r}")
    if airwake_lookup not in ("step", "python"):
        raise ConfigurationError(f"airwake_lookup must be 'step' or 'python', got {airwake_lookup!r}")
    for nm, v, lo, hi in (("t_final_s", t_final_s, 0.0, 3600.0), ("dt_s", dt_s, 0.0, 0.1)):
        try:
            f = float(v)
        except (TypeError, ValueError):
            f = math.nan
        if not (math.isfinite(f) and lo < f <= hi):
            raise FlightConditionError(f"{nm} = {v!r} is outside the allowed range ({lo}, {hi}] s")
    dt = float(dt_s)
    if dt > float(t_final_s):
        raise FlightConditionError(f"dt_s = {dt} s must not exceed t_final_s = {t_final_s} s")
    if isinstance(chunk, bool) or not isinstance(chunk, (int, np.integer)) or not 1 <= chunk <= 100000:
        raise ConfigurationError(f"chunk must be an integer in [1, 100000], got {chunk!r}")
    from .step import _options

    copts = _options(compile_options)
    env = envelope or Envelope()
    x0, u_trim, trim_wind, trim_res = _initial(model, initial, u0)
    iphi = model.state_names.index("phi")
    for nm, val, lim in (("phi", x0[iphi], env.max_phi_deg), ("theta", x0[iphi + 1], env.max_theta_deg)):
        if abs(val) > lim * DEG:
            raise FlightConditionError(f"the initial state is outside the envelope: {nm} = {val / DEG:.3f} deg, "
                                       f"allowed |{nm}| <= {lim:g} deg")
    wind_e = trim_wind if wind is None else np.asarray(wind, float).ravel()
    if wind_e.size != 3 or not np.all(np.isfinite(wind_e)):
        raise ConfigurationError("wind: 3 finite numbers (north, east, down) [ft/s]")
    ctrls = _controllers(controller)
    ctl_in = as_controls(controls)
    gst = as_gusts(gusts)
    wake = as_airwake(airwake)
    compile = bool(model.options.compile) if compile is None else bool(compile)
    n = int(math.ceil(float(t_final_s) / dt - 1e-9))
    t = dt * np.arange(n + 1)
    # ---- inputs over the whole run, checked before computing
    ipp = getattr(model.params.controls, "inch_per_pct", (0.1, 0.1, 0.1, 0.0538))
    pilot = u_trim[None, :] + np.asarray(ctl_in.sample(t, ipp), float)
    if not np.all(np.isfinite(pilot)):
        raise ConfigurationError("controls: non-finite stick values")
    for j, ax in enumerate(STICK_INPUTS):
        bad = np.flatnonzero((pilot[:, j] < 0) | (pilot[:, j] > 100))
        if bad.size:
            k = int(bad[0])
            raise ConfigurationError(
                f"controls: {ax} = {pilot[k, j]:.2f} % at t = {t[k]:g} s is beyond the stops [0, 100] % "
                f"(trim {u_trim[j]:.2f} %, input {pilot[k, j] - u_trim[j]:+.2f} %)")
    gust_ext = np.zeros((n + 1, 6))
    noise = np.zeros((n + 1, 0))
    gfilter, xg0 = None, np.zeros(0)
    if isinstance(gst, GustSeries):
        gust_ext = gst.sample(t)
    elif isinstance(gst, StochasticGusts):
        gfilter = gst.filter()
        noise = gst.white_noise(n + 1, dt)
        xg0 = gst.initial_state(dt)
    if check_stability and method == "rk4":
        dt_max, lam = rk4_stability_limit(model, x0, u_trim, wind_e)
        if dt > dt_max:
            raise FlightConditionError(
                f"dt_s = {dt} s is above the RK4 stability limit {dt_max:.4f} s of this model at the start "
                f"(mode {lam.real:.1f}{lam.imag:+.1f}j rad/s); use dt_s < {dt_max:.4f} s")
    pen = None
    spot_ship = None
    ship_motion = None
    if wake is not None:
        pen = wake.penetration(model, wind_e)
        ship_motion = wake.ship_motion
        if spot:
            from ..airwake.ship import load_ship

            spot_ship = load_ship("lha").spot_position(spot, 0.0)
    # ---- operating point for the controllers (every measurable signal at the start): the trim the
    # laws were designed about, so the initial output of the stochastic gust filters and the
    # airwake at the start are left out (the same for every noise seed and record start, so one
    # built step serves them all)
    op = operating_point(model, x0, pilot[0], gust_ext[0], wind_e, ship_motion)
    t_build = time.perf_counter()
    lookup = None
    if pen is not None and airwake_lookup == "step" and method == "rk4" and wake.outside == "flag" \
            and wake.field.fade == "sum_to_one":
        lookup = wake.lookup()
    step = build_step(model, dt=dt, gust_filter=gfilter, controllers=ctrls, ship_motion=ship_motion,
                      airwake=pen is not None, operating_point=op, lookup=lookup,
                      cse=(compile or n > 20000) if cse is None else bool(cse),
                      expanded=dict(copts).get("expanded_core", False))
    lay = step.layout
    build_s = time.perf_counter() - t_build
    # ---- initial carry
    X0 = initial_carry(step, ctrls, op, x0, xg0, pilot[0])
    Pm = np.zeros((lay.n_input, n + 1))
    ps = lay.input_slices()
    Pm[0] = t
    Pm[1] = dt
    Pm[ps["pilot"]] = pilot.T
    Pm[ps["gust"]] = gust_ext.T
    Pm[ps["wind"]] = wind_e[:, None]
    Pm[ps["noise"]] = noise.T
    runner = _Runner(model, step, lay, env, n, t, dt, compile, pen, wake, progress, copts)
    t_run = time.perf_counter()
    if method == "cvodes":
        runner.run_cvodes(X0, Pm, rtol, atol)
    elif lookup is not None:
        runner.run_chunks(X0, Pm, int(chunk), D=lookup.vector(wake.start_s if wake.mode == "time-varying" else 0.0))
    elif pen is not None:
        runner.run_stepwise(X0, Pm)
    else:
        runner.run_chunks(X0, Pm, int(chunk))
    run_s = time.perf_counter() - t_run
    meta = {"dt_s": dt, "method": method, "compiled": bool(compile and runner.compiled), "name": name,
            "build_time_s": build_s, "compile_time_s": runner.compile_s, "run_time_s": run_s,
            "wall_time_s": time.perf_counter() - t_wall,
            "real_time_factor": (runner.k_end * dt) / run_s if run_s > 0 else math.inf,
            "model": repr(model).replace("\n", " "), "wind_ft_s": str(np.round(wind_e, 6).tolist()),
            "controllers": "; ".join(repr(c) for c in ctrls) or "none",
            "gusts": gst.describe() if gst is not None else "none",
            "airwake": wake.describe() if wake is not None else "none",
            "sampling": "controls, gusts, noise and airwake sampled at the step start and held over the step",
            "initial": repr(trim_res).splitlines()[0] if trim_res is not None else "state vector"}
    res = runner.result(pilot, meta, spot_ship, trim_res)
    if runner.failure is not None:
        msg, tk, sig, val = runner.failure
        res.error = msg
        raise SimulationError(msg, time_s=tk, signal=sig, value=val, result=res)
    return res


def operating_point(model, x0, pilot0, gust0, wind_e, ship_motion=None):
    """Every measurable signal at the start state ``x0`` with the sticks ``pilot0`` [%], the CG
    gusts ``gust0`` and the wind ``wind_e`` [ft/s, earth]: the operating point the controllers'
    measurements are taken about (:func:`~heliship.simulation.step.build_step`)."""
    from ..airwake.penetration import ShipMotion

    op = {nm: float(v) for nm, v in zip(model.state_names, x0)}
    g0 = gust0 if np.size(gust0) == 6 else np.zeros(6)
    y0 = model.outputs_fn(x0, pilot0, g0, np.zeros(model.n_ext), wind_e)
    op.update(dict(zip(model.output_names, np.asarray(y0, float).ravel())))
    op.update({nm: float(v) for nm, v in zip(STICK_INPUTS, pilot0)})
    kin_fn = _kinematic_function(model, ship_motion or ShipMotion())
    op.update(dict(zip(KINEMATIC, np.asarray(kin_fn(x0, 0.0), float).ravel())))
    return op


def initial_carry(step, controllers, op, x0, xg0, pilot0):
    """The step's carry at the start: the state, the gust filters' state, each controller's initial
    state, and the held inputs and commands (the controllers' first commands, within their limits)."""
    lay = step.layout
    xc0 = np.concatenate([x for _, x in step.controller_fns]) if controllers else np.zeros(0)
    c0 = []
    for c, (fn, xci) in zip(controllers, step.controller_fns):
        _, uc = fn(xci, np.array([op[m] for m in c.measurements]), 0.0)
        c0.append(np.asarray(uc, float).ravel())
    c0 = np.clip(np.concatenate(c0), lay.lo, lay.hi) if controllers else np.zeros(0)
    u_prev0 = np.array(pilot0, float)
    for k, a in enumerate(lay.axes):
        u_prev0[a] += c0[k]
    return np.concatenate([x0, xg0, xc0, u_prev0, c0])


def _kinematic_function(model, ship_motion):
    xs = ca.SX.sym("x", model.n_states)
    ts = ca.SX.sym("t")
    k = kinematic_expressions(model, xs, ts, ship_motion)
    return ca.Function("kinematic", [xs, ts], [ca.vertcat(*[k[n] for n in KINEMATIC])])


class _Runner:
    """Integration loops and the checks after each chunk."""

    def __init__(self, model, step, lay, env, n, t, dt, compile, pen, wake, progress, compile_options=()):
        self.model, self.step, self.lay, self.env = model, step, lay, env
        self.compile_options = dict(compile_options)
        self.n, self.t, self.dt = n, t, dt
        self.compile = compile
        self.compiled = False
        self.compile_s = 0.0
        self.pen, self.wake = pen, wake
        self.progress = (n > 10000) if progress is None else bool(progress)
        self.X = np.zeros((lay.n_carry, n + 1))
        self.R = np.zeros((len(lay.record_names), n + 1))
        self.outside = np.zeros(n + 1, dtype=np.int32) if pen is not None else None
        self.k_end = 0          # samples 0..k_end are valid
        self.failure = None
        rs = lay.record_slices(model)
        self._rs = rs
        self._last_print = time.perf_counter()
        self._t0 = time.perf_counter()
        no = model.output_names
        self._i_air = rs["outputs"].start + no.index("airspeed_kt")
        self._i_h = rs["kinematic"].start + KINEMATIC.index("height_ft")
        self._i_phi = model.state_names.index("phi")
        self._i_p = model.state_names.index("p")

    def _fn(self, kind, size=None):
        t0 = time.perf_counter()
        if kind == "chunk":
            fn = self.step.chunk(size, compile=self.compile, compile_options=self.compile_options)
        else:
            fn = self.step.single(compile=self.compile, compile_options=self.compile_options)
        self.compile_s += time.perf_counter() - t0
        from .step import is_compiled

        self.compiled = is_compiled(fn)
        return fn

    def _report(self, k):
        if self.progress and time.perf_counter() - self._last_print >= 10.0:
            el = time.perf_counter() - self._t0
            print(f"simulate: t = {self.t[k]:.1f} / {self.t[-1]:.1f} s, {el:.0f} s elapsed", flush=True)
            self._last_print = time.perf_counter()

    def _check(self, k0, k1):
        """Check samples k0..k1 (inclusive); on failure set ``failure`` and ``k_end``; return ok."""
        X = self.X[:, k0:k1 + 1]
        R = self.R[:, k0:k1 + 1]
        nx = self.model.n_states
        x = X[:nx]
        bad_x = ~np.isfinite(X).all(axis=0)
        bad_r = ~np.isfinite(R).all(axis=0)
        phi, theta = x[self._i_phi], x[self._i_phi + 1]
        rates = x[self._i_p:self._i_p + 3]
        air = R[self._i_air]
        h = R[self._i_h]
        u = R[self._rs["u"]]
        e = self.env
        tests = [
            (bad_x | bad_r, None),
            (np.abs(phi) > e.max_phi_deg * DEG, ("phi", phi, DEG, "deg", f"|phi| <= {e.max_phi_deg:g} deg")),
            (np.abs(theta) > e.max_theta_deg * DEG, ("theta", theta, DEG, "deg", f"|theta| <= {e.max_theta_deg:g} deg")),
            (air > e.max_airspeed_kt, ("airspeed_kt", air, 1.0, "kt", f"airspeed <= {e.max_airspeed_kt:g} kt")),
            ((h < e.min_height_ft) | (h > e.max_height_ft),
             ("height_ft", h, 1.0, "ft", f"altitude in [{e.min_height_ft:g}, {e.max_height_ft:g}] ft")),
            (np.any(np.abs(rates) > e.max_rate_dps * DEG, axis=0), ("rates", rates, DEG, "deg/s",
                                                                    f"|p|, |q|, |r| <= {e.max_rate_dps:g} deg/s")),
            (np.any((u < -1e-9) | (u > 100 + 1e-9), axis=0), ("stick", u, 1.0, "%", "stick in its stops [0, 100] %")),
        ]
        first, what = None, None
        for mask, info in tests:
            if mask.any():
                j = int(np.flatnonzero(mask)[0])
                if first is None or j < first:
                    first, what = j, (mask, info)
        if first is None:
            self.k_end = k1
            return True
        k = k0 + first
        mask, info = what
        tk = float(self.t[k])
        if info is None:
            names = list(self.model.state_names) + ["x_g"] * self.lay.n_g + ["x_c"] * self.lay.n_c + \
                [f"u_prev_{s}" for s in STICK_INPUTS] + list(self.lay.commands)
            col = np.concatenate([self.X[:, k], self.R[:, k]])
            allnames = names + list(self.lay.record_names)
            i = int(np.flatnonzero(~np.isfinite(col))[0])
            sig, val, msg_v = allnames[i], float(col[i]), f"{col[i]}"
            msg = f"simulation stopped at t = {tk:g} s: {sig} = {msg_v} (not finite)"
        else:
            sig, arr, scale, unit, rule = info
            if arr.ndim == 2:
                sub = arr[:, first]
                if sig == "rates":
                    i = int(np.argmax(np.abs(sub)))
                    sig = ("p", "q", "r")[i]
                else:
                    i = int(np.argmax(np.maximum(sub - 100, -sub)))
                    sig = STICK_INPUTS[i]
                val = float(sub[i])
            else:
                val = float(arr[first])
            shown = val / scale if scale != 1.0 else val
            msg = (f"simulation stopped at t = {tk:g} s: {sig} = {shown:.4g} {unit} is outside the model's range "
                   f"({rule})")
        self.failure = (msg, tk, sig, val)
        self.k_end = k - 1
        return False

    def run_chunks(self, X0, Pm, m, D=None):
        n = self.n
        m = min(m, n + 1)
        fn = self._fn("chunk", m)
        self.X[:, 0] = X0
        nc, nr, ni = self.lay.n_carry, len(self.lay.record_names), self.lay.n_input
        # zero-copy calls (Function.buffer); column-major matrices as flat arrays
        xbuf = np.array(X0, float)
        pbuf = np.zeros(ni * m)
        xs = np.zeros(nc * m)
        rs = np.zeros(nr * m)
        buf, trigger = fn.buffer()
        buf.set_arg(0, memoryview(xbuf))
        buf.set_arg(1, memoryview(pbuf))
        buf.set_res(0, memoryview(xs))
        buf.set_res(1, memoryview(rs))
        if D is not None:
            dbuf = np.ascontiguousarray(D, float)
            obuf = np.zeros(m)
            buf.set_arg(2, memoryview(dbuf))
            buf.set_res(2, memoryview(obuf))
        k = 0
        while k <= n:
            kk = min(k + m, n + 1)
            cnt = kk - k
            P = Pm[:, k:kk]
            if cnt < m:
                P = np.concatenate([P, np.repeat(P[:, -1:], m - cnt, axis=1)], axis=1)
            pbuf[:] = P.T.ravel()
            trigger()
            Xs = xs.reshape(m, nc).T
            Rs = rs.reshape(m, nr).T
            self.R[:, k:kk] = Rs[:, :cnt]
            if D is not None:
                self.outside[k:kk] = obuf[:cnt].round().astype(np.int32)
            last = min(kk, n)  # the states after the final sample's step are not kept
            self.X[:, k + 1:last + 1] = Xs[:, :last - k]
            if not self._check(k, kk - 1):
                return
            xbuf[:] = Xs[:, cnt - 1]
            k = kk
            self._report(min(k, n))
        self.k_end = n

    def run_stepwise(self, X0, Pm):
        """One step per call: the airwake is looked up at the points of the current state."""
        from .wake import FieldSampler

        n = self.n
        fn = self._fn("single")
        ps = self.lay.input_slices()
        self.X[:, 0] = X0
        # the compiled look-up kernel where the step is compiled (the same values to rounding)
        backend = dict(self.compile_options).get("airwake_sampler", "c") if self.compiled else "numpy"
        sampler = self.wake.sampler("auto" if backend == "c" else "numpy")
        if sampler.field is not self.pen.field:
            sampler = FieldSampler(self.pen.field, backend=sampler.backend)
        motion = self.wake.ship_motion
        T_si = np.asarray(motion.T_si, float)
        v_ship = np.asarray(motion.velocity, float)
        wind = np.asarray(self.pen.wind, float)
        raise_outside = self.wake.outside == "raise"
        pts = np.asarray(self.step.points_ship_fn(X0[:self.model.n_states], self.t[0]), float).reshape(-1, 3)
        # zero-copy calls (Function.buffer): a Python call of a CasADi Function converts every
        # argument and result, which costs more than the compiled step itself
        xbuf = np.array(X0, float)
        pbuf = np.zeros(self.lay.n_input)
        xout = np.zeros(self.lay.n_carry)
        rout = np.zeros(len(self.lay.record_names))
        pout = np.zeros(pts.size)
        buf, trigger = fn.buffer()
        buf.set_arg(0, memoryview(xbuf))
        buf.set_arg(1, memoryview(pbuf))
        buf.set_res(0, memoryview(xout))
        buf.set_res(1, memoryview(rout))
        buf.set_res(2, memoryview(pout))
        sl = ps["ext"]
        rec_t = self.wake.record_time
        tt = self.t
        for k in range(n + 1):
            v_rel, out = sampler(pts, rec_t(tt[k]))
            if raise_outside and out.any():
                j = int(np.flatnonzero(out)[0])
                self.failure = (f"simulation stopped at t = {tt[k]:g} s: {int(out.sum())} aerodynamic point(s) "
                                f"outside the airwake grid, first {self.pen.names[j]} at "
                                f"{np.round(pts[j], 2).tolist()} ft (ship axes)", float(tt[k]), self.pen.names[j],
                                float(np.linalg.norm(pts[j])))
                self.k_end = k - 1
                return
            pbuf[:] = Pm[:, k]
            # earth-axis air velocity minus the model's wind, held over the step
            pbuf[sl] = (v_ship + v_rel @ T_si.T - wind).ravel()
            Pm[sl, k] = pbuf[sl]
            self.outside[k] = int(np.count_nonzero(out))
            trigger()
            pts = pout.reshape(-1, 3)
            self.R[:, k] = rout
            if k < n:
                self.X[:, k + 1] = xout
            finite = np.all(np.isfinite(xout))
            if k % 100 == 99 or k == n or not finite:
                k0 = max(0, k - 99)
                if not self._check(k0, min(k + (0 if finite else 1), n)):
                    return
                self._report(k)
            xbuf[:] = xout
        self.k_end = n

    def run_cvodes(self, X0, Pm, rtol, atol):
        """Between steps: CVODES on the held inputs; consecutive steps with the same held inputs
        and no controller state are integrated in one call with an output grid."""
        if self.pen is not None:
            raise ConfigurationError("method='cvodes' is for accuracy checks without an airwake")
        lay = self.lay
        nz = lay.n_x + lay.n_g
        pre = self.step.pre_fn
        ode = self.step.ode_fn
        z = ca.SX.sym("z", nz)
        h = ca.SX.sym("h", ode.size_in(1)[0])
        dae = {"x": z, "p": h, "ode": ode(z, h)}
        cache = {}

        def integ(m):
            if m not in cache:
                grid = list(self.dt * np.arange(1, m + 1))
                cache[m] = ca.integrator(f"ref_{m}", "cvodes", dae, 0.0, grid,
                                         {"abstol": atol, "reltol": rtol, "max_num_steps": 100000})
            return cache[m]

        n = self.n
        self.X[:, 0] = X0
        X = X0
        k = 0
        no_ctrl = lay.n_c == 0 and lay.n_cmd == 0
        while k <= n:
            held, cnext, Rk = (np.asarray(v).ravel() for v in pre(X, Pm[:, k]))
            m = 1
            if no_ctrl:
                while k + m <= n and k + m < n + 1 and np.array_equal(Pm[1:, k + m], Pm[1:, k]) and m < 2000:
                    m += 1
            steps = min(m, n - k) if k < n else 0
            if steps > 0:
                zs = np.asarray(integ(steps)(x0=X[:nz], p=held)["xf"])
            for j in range(m):
                kj = k + j
                if j == 0:
                    self.R[:, kj] = Rk
                else:
                    Xj = self.X[:, kj]
                    _, _, Rj = pre(Xj, Pm[:, kj])
                    self.R[:, kj] = np.asarray(Rj).ravel()
                if kj < n and steps > 0:
                    self.X[:nz, kj + 1] = zs[:, j]
                    self.X[nz:, kj + 1] = cnext
            if not self._check(k, min(k + m - 1, n)):
                return
            X = self.X[:, min(k + m, n)]
            k += m
            self._report(min(k, n))
        self.k_end = n

    def result(self, pilot, meta, spot_ship, trim_res):
        kk = self.k_end + 1
        lay, rs = self.lay, self._rs
        cs = lay.carry_slices()
        X, R = self.X[:, :kk], self.R[:, :kk]
        return Simulation(
            t=self.t[:kk].copy(), x=X[cs["x"]].T.copy(), pilot=pilot[:kk].copy(), u=R[rs["u"]].T.copy(),
            y=R[rs["outputs"]].T.copy(), kinematic=R[rs["kinematic"]].T.copy(),
            commands_raw=R[rs["cmd_raw"]].T.copy(), commands=R[rs["cmd"]].T.copy(), gust=R[rs["gust"]].T.copy(),
            x_c=X[cs["x_c"]].T.copy(), state_names=tuple(self.model.state_names),
            output_names=tuple(self.model.output_names), command_names=tuple(lay.commands),
            command_axes=tuple(STICK_INPUTS[a] for a in lay.axes),
            airwake_outside=None if self.outside is None else self.outside[:kk].copy(), spot_ship=spot_ship,
            completed=self.failure is None, error=None if self.failure is None else self.failure[0], meta=meta,
            trim=trim_res)
