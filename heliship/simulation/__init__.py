"""Nonlinear time-domain simulation of the helicopter model with controllers, gusts and airwake.

::

    import heliship
    from heliship.simulation import doublet
    model = heliship.load_model(compile=True)
    hover = heliship.trim(model, 0.0)
    sim = heliship.simulate(model, hover, 10.0, controls=doublet("lon", 1.0, start_s=1.0, duration_s=2.0))
    sim["q"], sim.to_xarray(), sim.plot()

Modules: :mod:`.core` (``simulate``), :mod:`.modes` (the loop's modes at the start), :mod:`.step` (the CasADi step), :mod:`.controller` (the
controller protocol), :mod:`.inputs` (stick inputs), :mod:`.gusts`, :mod:`.wake` (airwake in
the loop), :mod:`.result`, :mod:`.plots`, :mod:`.batch`, :mod:`.afcs` (the baseline SAS and FPS).
"""

from .controller import (SAS_AXES, STICK_INPUTS, CommandLimit, Controller, FunctionController,
                         StateSpaceController, backlash, check_controller, deadband, from_architecture)
from .core import Envelope, rk4_stability_limit, simulate
from .modes import LoopModes, loop_modes
from .gusts import GustSeries, StochasticGusts
from .inputs import TimeHistory, chirp, doublet, multistep_3211, parse_input, step
from .result import Simulation, doubling_time
from .wake import AirwakeInLoop, FieldSampler, ship_hover, synthetic_airwake
from .batch import Batch, simulate_batch
from .afcs import AFCS_NAMES, afcs, baseline_afcs, parse_afcs
from .plots import plot_signals, plot_time_histories

__all__ = ["simulate", "loop_modes", "LoopModes", "Simulation", "Envelope", "rk4_stability_limit", "doubling_time",
           "CommandLimit", "Controller", "FunctionController", "StateSpaceController", "from_architecture",
           "SAS_AXES", "STICK_INPUTS", "deadband", "backlash", "check_controller",
           "step", "doublet", "multistep_3211", "chirp", "parse_input", "TimeHistory",
           "StochasticGusts", "GustSeries", "AirwakeInLoop", "FieldSampler", "ship_hover", "synthetic_airwake",
           "simulate_batch", "Batch", "plot_time_histories", "plot_signals", "baseline_afcs",
           "afcs", "parse_afcs", "AFCS_NAMES"]
