"""The scheduled OCM pilot as a controller of the nonlinear simulation (``heliship.simulate``).

:class:`PilotController` implements the simulation's controller protocol (a discrete system
stepped at the simulation step, one CasADi step ``(x_c, y, t) -> (x_c_next, u_c)``; see
``heliship.simulation.controller``) without depending on the simulation package: it is handed
to ``heliship.simulate(..., controller=[sas, pilot])`` like any controller.

What the pilot perceives (the observations of the design, :mod:`heliship.pilot.plant`):

* position errors to the commanded trajectory in track axes (x along the commanded heading,
  y to the right, z down) from the earth position ``x y z``, their rates from the earth
  velocity ``v_north v_east v_down``, and their integrals (the pilot's own integrator states);
* attitude deviations from the trim attitude at the measured airspeed (``phi theta``), the
  heading error to the commanded heading and its integral, and the Euler angle rates from
  ``p q r``;
* the deadband (seed sec. 3.2.2) acts on the perceived height error (and so on its integral).

Each axis' pilot ``(Ac, Bc, Cc, Dc)`` is discretised at the simulation step at every tabulated
speed (zero-order hold, exact) and the discrete matrices are interpolated linearly in the
measured airspeed inside the step (seed eq. 3.8; the same state basis at every speed). The
stick command is the pilot's output plus, by default, the change of the trim stick from the
initial airspeed to the current one (the pilot knows the trim schedule); the collective passes
through the hysteresis (seed sec. 3.2.1), whose memory is a controller state.
"""

from __future__ import annotations

import math

import numpy as np
import scipy.linalg

from ..errors import ConfigurationError
from ..model._casadi import ca

STICKS = ("delta_lat", "delta_lon", "delta_col", "delta_ped")
MEASUREMENTS = ("x", "y", "z", "v_north", "v_east", "v_down", "phi", "theta", "psi", "p", "q", "r",
                "airspeed_kt")
INTEGRATORS = ("x_int", "y_int", "z_int", "psi_int")


def _tents(grid, s):
    """Linear-interpolation weights (hat functions) of the grid at ``s`` (CasADi, clipped)."""
    g = [float(v) for v in grid]
    s = ca.fmin(ca.fmax(s, g[0]), g[-1])
    w = []
    for k, gk in enumerate(g):
        if len(g) == 1:
            w.append(ca.MX(1.0) if isinstance(s, ca.MX) else 1.0)
            continue
        left = g[k] - g[k - 1] if k > 0 else None
        right = g[k + 1] - g[k] if k < len(g) - 1 else None
        up = (s - g[k - 1]) / left if left else None
        down = (g[k + 1] - s) / right if right else None
        if up is None:
            wk = ca.fmax(0.0, ca.fmin(1.0, down))
        elif down is None:
            wk = ca.fmax(0.0, ca.fmin(1.0, up))
        else:
            wk = ca.fmax(0.0, ca.fmin(up, down))
        w.append(wk)
    return w


def _interp(w, mats):
    out = 0
    for wk, M in zip(w, mats):
        out = out + wk * ca.DM(M)
    return out


def _zoh(A, B, dt):
    n, m = A.shape[0], B.shape[1]
    M = scipy.linalg.expm(np.block([[A, B], [np.zeros((m, n + m))]]) * dt)
    return M[:n, :n], M[:n, n:]


def _db(e, width):
    h = 0.5 * width
    return ca.if_else(e > h, e - h, ca.if_else(e < -h, e + h, 0 * e))


class PilotController:
    """The scheduled OCM pilot tracking a commanded trajectory (simulation controller protocol).

    Parameters
    ----------
    pilot : ScheduledPilot
        Decoupled axes ``lon lat vert`` (or the coupled design).
    reference : object
        Commanded trajectory with ``casadi_function(frame="earth")`` (e.g.
        :class:`~heliship.pilot.reference.StraightTrack`).
    deadband_ft : float
        Width of the deadband on the perceived height error [ft] (0: none). Seed Fig. 3.4 shows
        width 1 (units not given); heliship's default 0.5 ft, below the ADS-33 desired +-2 ft.
    hysteresis_pct : float
        Width of the hysteresis on the collective output [% stick] (0: none); default 0.5 %.
    trim_feedforward : bool
        Add the change of the trim stick with airspeed (default True).
    name : str
    """

    def __init__(self, pilot, reference, *, deadband_ft=0.5, hysteresis_pct=0.5, trim_feedforward=True,
                 name="pilot"):
        for nm, v in (("deadband_ft", deadband_ft), ("hysteresis_pct", hysteresis_pct)):
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0):
                raise ConfigurationError(f"PilotController.{nm} must be a finite number >= 0, got {v!r}")
        if not hasattr(reference, "casadi_function"):
            raise ConfigurationError("PilotController.reference needs a casadi_function(frame='earth') method "
                                     "(e.g. heliship.pilot.StraightTrack)")
        self.pilot = pilot
        self.reference = reference
        self.deadband_ft = float(deadband_ft)
        self.hysteresis_pct = float(hysteresis_pct)
        self.trim_feedforward = bool(trim_feedforward)
        self.name = name
        self.measurements = MEASUREMENTS
        self.commands = STICKS
        self.axes = {c: c for c in STICKS}
        self.limits = {c: _NoLimit() for c in STICKS}
        self._sizes = {ax: s.A.shape[1] for ax, s in pilot.axes.items()}
        obs = set()
        for s in pilot.axes.values():
            obs.update(s.observation_names)
        known = set(INTEGRATORS) | {"x", "y", "z", "x_dot", "y_dot", "z_dot", "phi", "theta", "psi", "phi_dot",
                                    "theta_dot", "psi_dot"}
        bad = obs - known
        if bad:
            raise ConfigurationError(f"PilotController: the pilot perceives {sorted(bad)}, which it cannot measure")
        outs = [i for s in pilot.axes.values() for i in s.input_names]
        if sorted(outs) != sorted(STICKS):
            raise ConfigurationError(f"PilotController: the pilot's axes drive {outs}; all four sticks are needed once")
        self.n_states = len(INTEGRATORS) + 1 + sum(self._sizes.values())
        self.state_names = (list(INTEGRATORS) + ["col_hysteresis"]
                            + [f"{ax}.{n}" for ax, sch in pilot.axes.items() for n in sch.state_names])

    # ------------------------------------------------------------------ protocol
    def initial_state(self, operating_point):
        return np.zeros(self.n_states)

    def step_function(self, dt, operating_point):
        sp = self.pilot
        v0 = float(operating_point.get("airspeed_kt", sp.speeds_kt[0]))
        xc = ca.MX.sym("x_c", self.n_states)
        y = ca.MX.sym("y", len(self.measurements))
        t = ca.MX.sym("t")
        m = dict(zip(self.measurements, ca.vertsplit(y)))
        ref = self.reference.casadi_function("earth")
        pos_r, vel_r, _, psi_r, _ = ref(t)
        c, s = ca.cos(psi_r), ca.sin(psi_r)
        en, ee, ed = m["x"] - pos_r[0], m["y"] - pos_r[1], m["z"] - pos_r[2]
        vn, ve, vd = m["v_north"] - vel_r[0], m["v_east"] - vel_r[1], m["v_down"] - vel_r[2]
        ex, ey = c * en + s * ee, -s * en + c * ee
        vx, vy = c * vn + s * ve, -s * vn + c * ve
        ez = _db(ed, self.deadband_ft) if self.deadband_ft > 0 else ed
        dpsi = ca.atan2(ca.sin(m["psi"] - psi_r), ca.cos(m["psi"] - psi_r))
        w = _tents(sp.speeds_kt, m["airspeed_kt"])
        trim = sp.trim
        phi_t = _interp(w, [np.array([[v]]) for v in trim["phi"].to_numpy()])
        th_t = _interp(w, [np.array([[v]]) for v in trim["theta"].to_numpy()])
        ph, th = m["phi"], m["theta"]
        p, q, r = m["p"], m["q"], m["r"]
        ni = len(INTEGRATORS)
        ints = dict(zip(INTEGRATORS, ca.vertsplit(xc[:ni])))
        hyst = xc[ni]
        obs = {"x_int": ints["x_int"], "y_int": ints["y_int"], "z_int": ints["z_int"], "psi_int": ints["psi_int"],
               "x": ex, "y": ey, "z": ez, "x_dot": vx, "y_dot": vy, "z_dot": vd,
               "phi": ph - phi_t, "theta": th - th_t, "psi": dpsi,
               "phi_dot": p + (q * ca.sin(ph) + r * ca.cos(ph)) * ca.tan(th),
               "theta_dot": q * ca.cos(ph) - r * ca.sin(ph),
               "psi_dot": (q * ca.sin(ph) + r * ca.cos(ph)) / ca.cos(th)}
        nxt, stick = [], {}
        o = ni + 1
        for ax, sch in sp.axes.items():
            n = self._sizes[ax]
            xa = xc[o:o + n]
            ya = ca.vertcat(*[obs[k] for k in sch.observation_names])
            Phi, Gam = zip(*[_zoh(sch.A[k], sch.B[k], dt) for k in range(len(sp.speeds_kt))])
            xn = ca.mtimes(_interp(w, Phi), xa) + ca.mtimes(_interp(w, Gam), ya)
            ua = ca.mtimes(_interp(w, sch.C), xa) + ca.mtimes(_interp(w, sch.D), ya)
            for j, inp in enumerate(sch.input_names):
                stick[inp] = ua[j]
            nxt.append(xn)
            o += n
        if self.trim_feedforward:
            for inp in STICKS:
                col = trim[inp].to_numpy()
                u0 = float(np.interp(v0, sp.speeds_kt, col))
                stick[inp] = stick[inp] + _interp(w, [np.array([[v]]) for v in col]) - u0
        if self.hysteresis_pct > 0:
            h = 0.5 * self.hysteresis_pct
            col = ca.fmin(ca.fmax(hyst, stick["delta_col"] - h), stick["delta_col"] + h)
        else:
            col = stick["delta_col"]
        stick["delta_col"] = col
        ints_next = ca.vertcat(ints["x_int"] + dt * ex, ints["y_int"] + dt * ey, ints["z_int"] + dt * ez,
                               ints["psi_int"] + dt * dpsi)
        x_next = ca.vertcat(ints_next, col, *nxt)
        u = ca.vertcat(*[stick[c_] for c_ in STICKS])
        return ca.Function(f"{self.name}_step", [xc, y, t], [x_next, u], ["x_c", "y", "t"], ["x_c_next", "u_c"])

    def __repr__(self):
        return (f"<PilotController {self.name!r}: OCM preset {self.pilot.preset!r}, axes {tuple(self.pilot.axes)}, "
                f"{self.n_states} states, deadband {self.deadband_ft:g} ft, hysteresis {self.hysteresis_pct:g} %>")


class _NoLimit:
    """No authority or rate limit on a pilot command (the simulation's stops still apply)."""

    position = None
    rate = None
    active = False
