"""The modes of the flown loop: the simulation step linearised at the start (exact, by CasADi).

A controller designed on a linear model can still destabilise the nonlinear aircraft: the model
it was designed on may lack dynamics (a pilot designed on the residualised 9-state body does not
see the rotor's lag), or the laws in the loop may interact. :func:`loop_modes` answers before
flying: it differentiates one step of exactly what :func:`~heliship.simulation.simulate` runs
(the RK4 step of the model, the controllers discretised at the step, their limits, the held
inputs) with respect to the whole carry (aircraft, gust filters, controller states, held
controls) at the start, and returns the eigenvalues of that Jacobian as continuous-time
equivalents ``s = ln(z) / dt``, each with the states it lives in (participation factors).

At a trim (``f(x0) = 0``) the RK4 step's Jacobian is the RK4 polynomial of the linear model,
``R(A dt)`` with ``R(h) = 1 + h + h^2/2 + h^3/6 + h^4/24``, so without controllers the modes
are those of the linearisation to ``O((lambda dt)^5)``. Nonlinear elements are linearised where
they are at the start: a limit that is not reached passes the command, a deadband or hysteresis
at its centre blocks it (its loop is open in the result: build the controllers without them to
see the loop through them).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import ConfigurationError
from ..model._casadi import ca

__all__ = ["LoopModes", "loop_modes"]


@dataclass(repr=False)
class LoopModes:
    """Eigenvalues of the flown loop linearised at the start.

    Attributes
    ----------
    s : numpy.ndarray
        Continuous-time equivalents ``ln(z) / dt`` [1/s], one per discrete eigenvalue of modulus
        above ``1e-9`` (the held inputs' zero eigenvalues are left out), sorted by real part,
        largest first.
    z : numpy.ndarray
        The discrete eigenvalues of the step's Jacobian, in the order of ``s``.
    participation : list of dict
        Per mode the carry states with the largest participation factors (name -> share, the
        shares of a mode sum to 1 over all states).
    carry_names : tuple
    dt_s : float
    jacobian : numpy.ndarray
        ``d X_next / d X`` at the start.
    """

    s: np.ndarray
    z: np.ndarray
    participation: list
    carry_names: tuple
    dt_s: float
    jacobian: np.ndarray = field(repr=False)
    noise_jacobian: np.ndarray | None = field(default=None, repr=False)
    noise_psd: float = 1.0

    def psd(self, names, omega):
        """One-sided PSD [unit^2/(rad/s)] of carry states ``names`` (e.g. ``"p"`` or
        ``"held.pilot.delta_lat"``, a controller's command) driven by the gusts' white noise,
        at ``omega`` [rad/s, below the Nyquist frequency ``pi / dt``]: ``psd_w sum_j |H_kj|^2``
        with ``H(z) = (z I - J)^-1 B_w`` at ``z = exp(j omega dt)`` (the sampled loop: what the
        autospectrum of a run's record estimates). Needs ``loop_modes(..., gusts=...)`` and a
        stable loop. Returns a dict name -> array."""
        if self.noise_jacobian is None:
            raise ConfigurationError("psd: the loop was linearised without gusts (loop_modes(..., gusts=...))")
        if not self.stable:
            raise ConfigurationError(f"psd: the loop is unstable at the start (largest real part "
                                     f"{self.max_real:+.4f} 1/s): it has no stationary spectrum")
        names = [names] if isinstance(names, str) else list(names)
        bad = [n for n in names if n not in self.carry_names]
        if bad:
            raise ConfigurationError(f"psd: {bad} are not in the loop's carry (e.g. {self.carry_names[:9]})")
        w = np.atleast_1d(np.asarray(omega, float))
        if np.any(~np.isfinite(w)) or np.any(w < 0) or np.any(w >= math.pi / self.dt_s):
            raise ConfigurationError(f"psd: omega must be in [0, {math.pi / self.dt_s:.4g}) rad/s (the Nyquist "
                                     f"frequency of the {self.dt_s:g} s step)")
        idx = [self.carry_names.index(n) for n in names]
        J, Bw = self.jacobian, self.noise_jacobian
        eye = np.eye(J.shape[0])
        out = np.empty((len(idx), w.size))
        for k, wk in enumerate(w):
            H = np.linalg.solve(np.exp(1j * wk * self.dt_s) * eye - J, Bw)[idx]
            out[:, k] = self.noise_psd * np.sum(np.abs(H) ** 2, axis=1)
        return {n: out[i].reshape(np.shape(omega)) for i, n in enumerate(names)}

    @property
    def max_real(self) -> float:
        """Largest real part [1/s] (positive: the loop is unstable at the start)."""
        return float(self.s.real.max()) if self.s.size else -math.inf

    @property
    def stable(self) -> bool:
        return bool(np.all(np.abs(self.z) < 1.0))

    def unstable(self, margin=0.0):
        """The modes with real part above ``margin`` [1/s], as :meth:`table` rows."""
        t = self.table()
        return t[t.real_1_s > margin].reset_index(drop=True)

    def table(self, top=3):
        """One row per mode (complex pairs once, positive imaginary part): real part [1/s],
        frequency and damped frequency [rad/s], damping ratio, time to double or halve [s], and
        the ``top`` states it lives in."""
        import pandas as pd

        rows = []
        for k, s in enumerate(self.s):
            if s.imag < -1e-9:
                continue
            wn = abs(s)
            part = sorted(self.participation[k].items(), key=lambda kv: -kv[1])[:top]
            rows.append({"real_1_s": s.real, "omega_n_rad_s": wn, "omega_d_rad_s": abs(s.imag),
                         "damping": -s.real / wn if wn > 0 else 1.0,
                         "time_to_double_s": math.log(2.0) / s.real if s.real > 0 else math.inf,
                         "states": ", ".join(f"{n} {v:.2f}" for n, v in part)})
        return pd.DataFrame(rows)

    def __repr__(self):
        n_un = int(np.sum(self.s.real > 0))
        top = self.table().head(3)
        lines = [f"<LoopModes: {len(self.s)} modes at dt {self.dt_s:g} s, largest real part {self.max_real:+.4f} 1/s, "
                 f"{n_un} unstable>"]
        for _, r in top.iterrows():
            lines.append(f"  {r.real_1_s:+.4f} 1/s at {r.omega_d_rad_s:.3f} rad/s (zeta {r.damping:+.3f}): {r.states}")
        return "\n".join(lines)


def _carry_names(model, step, controllers):
    lay = step.layout
    names = list(model.state_names) + [f"gust_filter[{k}]" for k in range(lay.n_g)]
    for c in controllers:
        sn = getattr(c, "state_names", None)
        if sn is None and hasattr(c, "sys"):
            sn = list(getattr(c.sys, "state_labels", []))
        sn = list(sn) if sn is not None and len(sn) == c.n_states else [f"[{k}]" for k in range(c.n_states)]
        names += [f"{c.name}.{n}" for n in sn]
    from .controller import STICK_INPUTS

    names += [f"held.{s}" for s in STICK_INPUTS] + [f"held.{c}" for c in lay.commands]
    return tuple(names)


def loop_modes(model, initial, *, controller=None, dt_s=0.01, wind=None, u0=None, t_s=0.0,
               ship_motion=None, gusts=None) -> LoopModes:
    """The modes of the loop :func:`~heliship.simulation.simulate` would fly from ``initial``.

    Parameters
    ----------
    model : Model
    initial : TrimResult or (state, sticks)
        The start, as for :func:`~heliship.simulation.simulate` (a state vector needs ``u0``).
    controller : Controller, control.StateSpace or list, optional
        The feedback laws in the loop (the same objects as for ``simulate``).
    dt_s : float
        The step [s] (the controllers are discretised at it).
    wind : array_like, optional
        Steady wind [ft/s, earth]; default the trim's.
    t_s : float
        The time at which the step is linearised (for controllers whose references move).
    ship_motion : ShipMotion, optional
        For the ship-axes signals (default the stationary ship).
    gusts : StochasticGusts, optional
        The Table 5.1 shaping filters in the loop (their states join the carry and their poles
        the modes), with the Jacobian from their white noise for :meth:`LoopModes.psd`.

    Returns
    -------
    LoopModes

    Notes
    -----
    No gusts and no airwake: the loop about the start in the steady wind, the operating point
    about which the controllers are built (as :func:`~heliship.simulation.simulate` builds them).
    """
    from .core import _controllers, _initial, initial_carry, operating_point
    from .step import build_step

    try:
        dt = float(dt_s)
    except (TypeError, ValueError):
        dt = math.nan
    if not (math.isfinite(dt) and 0.0 < dt <= 0.1):
        raise ConfigurationError(f"dt_s = {dt_s!r} is outside the allowed range (0, 0.1] s")
    x0, u_trim, trim_wind, _ = _initial(model, initial, u0)
    wind_e = trim_wind if wind is None else np.asarray(wind, float).ravel()
    if wind_e.size != 3 or not np.all(np.isfinite(wind_e)):
        raise ConfigurationError("wind: 3 finite numbers (north, east, down) [ft/s]")
    ctrls = _controllers(controller)
    gfilter, noise_psd = None, 1.0
    if gusts is not None:
        from .gusts import StochasticGusts

        if not isinstance(gusts, StochasticGusts):
            raise ConfigurationError(f"gusts: a StochasticGusts (the Table 5.1 filters), got {type(gusts).__name__}")
        gfilter = gusts.filter()
        noise_psd = 1.0 if gusts.noise == "unit_psd" else dt / math.pi   # one-sided PSD of the held samples
    pilot0 = np.asarray(u_trim, float)
    op = operating_point(model, x0, pilot0, np.zeros(6), wind_e, ship_motion)
    step = build_step(model, dt=dt, gust_filter=gfilter, controllers=ctrls, ship_motion=ship_motion,
                      operating_point=op, cse=False)
    lay = step.layout
    X0 = initial_carry(step, ctrls, op, x0, np.zeros(lay.n_g), pilot0)
    P0 = np.zeros(lay.n_input)
    ps = lay.input_slices()
    P0[0], P0[1] = float(t_s), dt
    P0[ps["pilot"]] = pilot0
    P0[ps["wind"]] = wind_e
    X = ca.MX.sym("X", lay.n_carry)
    N = ca.MX.sym("N", lay.n_noise)
    P = ca.vertcat(ca.DM(P0[:ps["noise"].start]), N, ca.DM(P0[ps["noise"].stop:]))
    Xn = step.fn(X, P)[0]
    jac = ca.Function("loop_jacobian", [X, N], [ca.jacobian(Xn, X), ca.jacobian(Xn, N)])
    Jd, Bd = jac(X0, np.zeros(lay.n_noise))
    J = np.asarray(Jd, float)
    Bw = np.asarray(Bd, float) if lay.n_noise else None
    z, V = np.linalg.eig(J)
    keep = np.abs(z) > 1e-9
    W = np.linalg.inv(V)
    P = np.abs(V * W.T)          # participation factors |v_ik w_ki|
    z, P = z[keep], P[:, keep]
    s = np.log(z.astype(complex)) / dt
    order = np.argsort(-s.real, kind="stable")
    names = _carry_names(model, step, ctrls)
    part = []
    for k in order:
        col = P[:, k] / max(P[:, k].sum(), 1e-300)
        idx = np.argsort(-col)[:8]
        part.append({names[i]: float(col[i]) for i in idx if col[i] > 1e-3})
    return LoopModes(s=s[order], z=z[order], participation=part, carry_names=names, dt_s=dt, jacobian=J,
                     noise_jacobian=Bw, noise_psd=noise_psd)
