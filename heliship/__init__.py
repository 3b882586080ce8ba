"""heliship: flight dynamics and flight-control design of a helicopter operating from a ship.

The public API in brief::

    import heliship
    model = heliship.load_model("uh60a", inflow="pitt-peters")    # symbolic CasADi model
    hover = heliship.trim(model, speed_kt=0)                       # exact trim (AD Newton)
    sweep = heliship.trim_sweep(model)                             # 0..140 kt in 10-kt steps
    sweep.table                                                    # pandas, units in column names
    lin = heliship.linearize(model, hover, gusts=True)             # control.StateSpace, named
    heliship.modes(heliship.rigid_body(lin))                       # eigenvalues with mode names
    sim = heliship.simulate(model, hover, 10.0)                    # nonlinear time simulation
    heliship.loop_modes(model, hover, controller=...)             # the loop flown, linearised at the start
"""

import importlib.util as _importlib_util
import sys as _sys
from pathlib import Path as _Path


def _checkout_packages():
    """Installed, the top-level folders models/ and synthesis/ are the packages heliship.models
    and heliship.synthesis (pyproject package-dir). Imported from a source checkout (the tests run
    from the repository root), the same folders are registered under those names here, so that
    both layouts import alike."""
    root = _Path(__file__).resolve().parent.parent
    if not (root / "pyproject.toml").is_file():
        return
    for name in ("models", "synthesis"):
        init = root / name / "__init__.py"
        full = f"{__name__}.{name}"
        if full in _sys.modules or not init.is_file():
            continue
        spec = _importlib_util.spec_from_file_location(full, init, submodule_search_locations=[str(init.parent)])
        module = _importlib_util.module_from_spec(spec)
        _sys.modules[full] = module
        spec.loader.exec_module(module)
        globals()[name] = module


_checkout_packages()

from .data import load_aircraft  # noqa: E402
from .errors import (ConfigurationError, FlightConditionError, HelishipError, ModelDataError,
                     SimulationError, SynthesisError, TrimError)
from .linear import (decoupled, linear_table, linearize, modes, read_table, rigid_body,
                     stability_derivatives)
from .model import Model, load_model
from .trim import TrimResult, TrimSpec, TrimSweep, trim, trim_sweep
from .simulation import LoopModes, Simulation, loop_modes, simulate  # noqa: E402  (after trim: the simulation layer uses it)

__version__ = "0.1.0"

__all__ = [
    "load_aircraft", "load_model", "Model", "trim", "trim_sweep", "TrimSpec", "TrimResult", "TrimSweep",
    "HelishipError", "ModelDataError", "ConfigurationError", "FlightConditionError", "TrimError",
    "SynthesisError", "SimulationError", "simulate", "Simulation", "linearize", "rigid_body", "decoupled", "modes", "stability_derivatives",
    "linear_table", "read_table", "loop_modes", "LoopModes",
]
