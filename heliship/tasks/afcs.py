"""The aircraft's stabilisation on a flown task: the SAS, optionally with the FPS.

``FlightSetup.sas`` names it: ``"baseline"`` (the seed's SAS as heliship reads seed Fig. 3.2,
``models/uh60a/baseline_sas.toml``), ``"genhel"`` (GENHEL's SAS, ``models/uh60a/genhel_sas.toml``),
either with ``"+fps"`` (the Flight Path Stabilization, ``models/uh60a/fps.toml``), ``"none"``, a SAS
TOML file, or a simulation controller. The same law is in the loop and in the pilot's design
plant (:func:`design_law`), so the pilot is designed on the aircraft it flies.

The FPS on a task. In GENHEL the FPS's references synchronise whenever the pilot moves the
controls (trim release), so it holds what the pilot trimmed to rather than the start. A flown
task changes speed and heading throughout; holding the start attitudes and heading would fight
the pilot (a 45 deg turn is 99 % of pedal at 2.2 %/deg). Here the FPS holds the trim attitudes
of the pilot's schedule at the measured airspeed (the attitudes the pilot model perceives as
zero) and the commanded heading of the task: what a pilot who keeps the aircraft trimmed would
leave the FPS to hold. This is heliship's reading of the synchronisation, not GENHEL's logic.
"""

from __future__ import annotations

from pathlib import Path

import casadi as ca
import numpy as np

from heliship.errors import ConfigurationError
from heliship.simulation import AFCS_NAMES, Controller, StateSpaceController, parse_afcs

__all__ = ["AFCS_NAMES", "TaskFPS", "design_law", "sas_parts", "task_controllers"]


def sas_parts(sas):
    """``(sas_file or None, fps)`` of a named choice or a SAS TOML path; ``(None, False)`` for
    ``"none"``; raises :class:`ConfigurationError` for anything else (a controller object is
    not a name: see :func:`task_controllers`)."""
    if isinstance(sas, str) and sas in AFCS_NAMES:
        return parse_afcs(sas)
    if isinstance(sas, (str, Path)) and Path(sas).suffix.lower() == ".toml":
        if not Path(sas).is_file():
            raise ConfigurationError(f"sas: SAS file not found: {sas} (or give one of {', '.join(AFCS_NAMES)})")
        return Path(sas), False
    raise ConfigurationError(f"sas must be one of {', '.join(AFCS_NAMES)}, a SAS TOML file (format of "
                             f"models/uh60a/baseline_sas.toml) or a controller; got {sas!r}")


def design_law(sas):
    """The linear law of the SAS flown, for the pilot's design plant: a StateSpace from rigid-body
    states to ``rsas psas ysas`` (None without a SAS); with the FPS, the FPS without its
    roll-attitude integral (see the comment). For a controller object its ``pilot_design_law``
    if it has one (a StateSpace on the 9 rigid-body states, for a law that also measures what
    the pilot's 9-state design plant does not have, such as ``a_x``), else its ``sys`` (a
    :class:`~heliship.simulation.StateSpaceController`), else the baseline SAS."""
    from heliship.design.plants import baseline_sas, sas_with_fps

    if hasattr(sas, "step_function"):
        K = getattr(sas, "pilot_design_law", None)
        if K is None:
            K = getattr(sas, "sys", None)
        return K if K is not None else baseline_sas()
    path, fps = sas_parts(sas)
    if path is None:
        return None
    # the FPS's roll-attitude integral (corner 0.12 rad/s, a decade below the pilot's
    # crossovers) is left out of the design plant: with a pure integrator in the plant the OCM
    # pilot's estimator has no stabilising solution on the lateral axis. It is flown.
    return sas_with_fps(path, roll_integral=False) if fps else baseline_sas(path)


def task_controllers(sas, pilot, trajectory):
    """The stabilisation controllers in the loop of a task: ``[SAS]``, ``[SAS, FPS]``, ``[]`` or
    ``[controller]``. The SAS within its data file's authority; the FPS a :class:`TaskFPS`."""
    from heliship.design.plants import baseline_sas
    from heliship.simulation.afcs import sas_authority_pct

    if hasattr(sas, "step_function"):
        return [sas]
    path, fps = sas_parts(sas)
    if path is None:
        return []
    a = sas_authority_pct(path)
    out = [StateSpaceController(baseline_sas(path), name="sas",
                                limits={c: {"position": (-a, a)} for c in ("rsas", "psas", "ysas")})]
    if fps:
        out.append(TaskFPS(pilot, trajectory))
    return out


class TaskFPS(Controller):
    """The FPS (``models/uh60a/fps.toml``) holding the pilot schedule's trim attitudes at the
    measured airspeed and the task's commanded heading (see the module docstring), through the
    trim actuators' travel and rate (:func:`heliship.design.plants.fps_limits`).

    Parameters
    ----------
    pilot : ScheduledPilot
        Its ``speeds_kt`` and ``trim`` (``phi``, ``theta`` [rad]) give the attitude references.
    trajectory
        The task's commanded path (``casadi_function("earth")``, heading its fourth output).
    fps_path : path, optional
        An FPS data file (default ``models/uh60a/fps.toml``).
    """

    def __init__(self, pilot, trajectory, fps_path=None, name="fps"):
        from heliship.design.plants import FPS_NAMES, baseline_fps, fps_limits

        if not hasattr(trajectory, "casadi_function"):
            raise ConfigurationError("TaskFPS.trajectory needs a casadi_function(frame='earth') method")
        sp = np.asarray(pilot.speeds_kt, float)
        self._speeds = sp
        self._phi = np.asarray(pilot.trim["phi"].to_numpy(), float)
        self._theta = np.asarray(pilot.trim["theta"].to_numpy(), float)
        self.trajectory = trajectory
        axes = dict(zip(FPS_NAMES, ("delta_lat", "delta_lon", "delta_ped")))
        self.law = StateSpaceController(baseline_fps(fps_path), name="fps_law", axes=axes)
        super().__init__(("p", "q", "phi", "theta", "psi", "airspeed_kt"), FPS_NAMES, self.law.n_states,
                         limits=fps_limits(fps_path), axes=axes, name=name)

    def initial_state(self, operating_point):
        return np.zeros(self.n_states)

    def _schedule(self, values, v):
        if len(self._speeds) == 1:
            return ca.DM(float(values[0]))
        f = ca.interpolant(f"{self.name}_trim", "linear", [self._speeds.tolist()], values.tolist())
        return f(ca.fmin(ca.fmax(v, float(self._speeds[0])), float(self._speeds[-1])))

    def step_function(self, dt, operating_point):
        Ad, Bd, Cd, Dd = (ca.DM(M) for M in self.law.discrete(dt))
        xc = ca.MX.sym("x_c", self.n_states)
        y = ca.MX.sym("y", len(self.measurements))
        t = ca.MX.sym("t")
        m = dict(zip(self.measurements, ca.vertsplit(y)))
        psi_r = self.trajectory.casadi_function("earth")(t)[3]
        v = m["airspeed_kt"]
        dpsi = ca.atan2(ca.sin(m["psi"] - psi_r), ca.cos(m["psi"] - psi_r))
        e = ca.vertcat(m["p"] - float(operating_point.get("p", 0.0)), m["q"] - float(operating_point.get("q", 0.0)),
                       m["phi"] - self._schedule(self._phi, v), m["theta"] - self._schedule(self._theta, v), dpsi)
        xn = ca.mtimes(Ad, xc) + ca.mtimes(Bd, e)
        uc = ca.mtimes(Cd, xc) + ca.mtimes(Dd, e)
        return ca.Function(f"{self.name}_step", [xc, y, t], [xn, uc], ["x_c", "y", "t"], ["x_c_next", "u_c"])
