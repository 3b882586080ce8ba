"""The three control laws of the study as controllers for :func:`heliship.simulate`.

``baseline``
    The limited-authority SAS of ``models/uh60a/baseline_sas.toml`` (the task set-up's
    ``sas="baseline"``).
``optimized``
    The modified SAS of the ``sas_30kt`` recipe (seed Figs. 5.18-5.19) with the parameters of one
    of its runs: its controller blocks (A/D filters, washouts, lag and lead/lag compensators,
    attitude and ``a_x`` feedback) from ``p q r phi theta a_x`` to ``rsas psas ysas``.
``hinf``
    The ``hinf_sas`` recipe's H-infinity controller (seed sec. 5.4.2), ``u = K y`` with ``y`` the
    rates in deg/s and ``u`` subtracted at the stick, as a law from ``p q r`` [rad/s] to
    ``rsas psas ysas`` [%]; Tustin-discretised at the simulation step (the discretisation the
    recipe checks in frequency response).

All three write the same SAS actuators, limited to the baseline's authority (10 %, seed sec.
5.3), and take their measurements from the nonlinear model's outputs as deviations from the
initial condition (the trim).
"""

from __future__ import annotations

import json
import tomllib
from pathlib import Path

import control as ct
import numpy as np

from heliship.errors import ConfigurationError, ModelDataError

HERE = Path(__file__).resolve().parent
OPTIMIZED_FILE = HERE / "optimized_sas.toml"
LAWS = ("baseline", "optimized", "hinf")
SAS_NAMES = ("rsas", "psas", "ysas")
OPT_MEASUREMENTS = ("p", "q", "r", "phi", "theta", "a_x")
RIGID = ("u", "v", "w", "p", "q", "r", "phi", "theta", "psi")


def _limits():
    """The SAS actuators' authority (the baseline data file's; seed sec. 5.3: 10 %) on every command."""
    from heliship.simulation.afcs import sas_authority_pct

    a = sas_authority_pct()
    return {c: {"position": (-a, a)} for c in SAS_NAMES}


def _design_file(path, in_folder, what, hint):
    """``path``, or ``path / in_folder`` for a recipe's output folder; the error names ``what``."""
    p = Path(path)
    if p.is_dir():
        p = p / in_folder
    if not p.is_file():
        raise ConfigurationError(f"{what}: no file {p} ({hint})")
    return p


# ---------------------------------------------------------------------- design files
def read_optimized(path=None) -> dict:
    """The ``dpp_*`` parameters of an optimised design: this recipe's TOML (``[parameters]``, each
    ``{value, source}``), or a ``sas_30kt`` output folder or its ``parameters.json``."""
    from heliship.synthesis.sas_30kt import recipe as sas

    p = _design_file(OPTIMIZED_FILE if path is None else path, "parameters.json", "optimised SAS",
                     f"a sas_30kt output folder, its parameters.json or a TOML like {OPTIMIZED_FILE.name}")
    if p.suffix == ".json":
        params = {k: float(v) for k, v in json.loads(p.read_text()).items()}
    else:
        d = tomllib.loads(p.read_text()).get("parameters", {})
        try:
            params = {k: float(v["value"]) for k, v in d.items()}
        except (KeyError, TypeError, ValueError):
            raise ModelDataError(f"{p}: every [parameters] entry needs a numeric value", path=str(p)) from None
    known = {q.name: q for q in sas.parameters(sas.load_config())}
    bad = sorted(set(params) - set(known))
    missing = sorted(set(known) - set(params))
    if bad or missing:
        raise ModelDataError(f"{p}: parameters {bad} are not the sas_30kt parameters; missing {missing}", path=str(p))
    for k, v in params.items():
        q = known[k]
        if not (q.lower - 1e-9 <= v <= q.upper + 1e-9):
            raise ModelDataError(f"{p}: {k} = {v:g} is outside its bounds [{q.lower:g}, {q.upper:g}]", key=k,
                                 path=str(p))
    return params


def read_hinf(path, design="seed8") -> ct.StateSpace:
    """The H-infinity controller ``K`` (inputs ``p q r`` [deg/s], outputs ``rsas psas ysas`` [%],
    ``u = K y`` subtracted at the stick) from a ``hinf_sas`` output folder (its
    ``controller_{design}.npz``, ``design`` ``"seed8"`` or ``"rotor23"``) or an ``.npz`` file."""
    p = _design_file(path, f"controller_{design}.npz", "H-infinity SAS",
                     f"a hinf_sas output folder or its controller_{design}.npz")
    z = np.load(p)
    mats = {k: np.atleast_2d(np.asarray(z[k], float)) for k in "ABCD"}
    n = mats["A"].shape[0]
    if mats["A"].shape != (n, n) or mats["B"].shape != (n, 3) or mats["C"].shape != (3, n) or \
            mats["D"].shape != (3, 3):
        raise ModelDataError(f"{p}: K must have 3 inputs (p q r) and 3 outputs; got A {mats['A'].shape}, "
                             f"B {mats['B'].shape}, C {mats['C'].shape}, D {mats['D'].shape}", path=str(p))
    return ct.ss(mats["A"], mats["B"], mats["C"], mats["D"], inputs=["p", "q", "r"], outputs=list(SAS_NAMES),
                 name="hinf_K")


# ---------------------------------------------------------------------- controllers
def optimized_controller(params, *, wod=30.0):
    """The optimised SAS as a :class:`~heliship.simulation.StateSpaceController` (ZOH at the step).

    It carries ``pilot_design_law``: the same law without its ``a_x`` input, for the pilot's
    9-state design plant, which has no accelerations. The ``a_x`` gain of the shipped design is
    -0.043 %/(ft/s^2), so the pilot's internal model misses at most a few hundredths of a percent
    of stick; the law flown keeps it.
    """
    from heliship.design import plants as U
    from heliship.simulation import StateSpaceController, from_architecture
    from heliship.synthesis.sas_30kt import recipe as sas

    P = _placeholder_plant()
    arch = sas.modified_architecture(P, sas.load_config(), wod)
    excl = ("plant", "gust_filters") + tuple(f"in_{s}" for s in U.SAS_NAMES)
    c = from_architecture(arch, params, measurements=list(OPT_MEASUREMENTS), commands=list(sas.SAS_CMD),
                          exclude=excl, name="sas", axes=dict(zip(sas.SAS_CMD, ("delta_lat", "delta_lon", "delta_ped"))))
    K = ct.ss(c.sys.A, c.sys.B, c.sys.C, c.sys.D, inputs=list(OPT_MEASUREMENTS), outputs=list(SAS_NAMES),
              name="optimized_sas")
    ctrl = StateSpaceController(K, limits=_limits(), name="sas")
    keep = [i for i, m in enumerate(OPT_MEASUREMENTS) if m in RIGID]
    ctrl.pilot_design_law = ct.ss(K.A, np.asarray(K.B)[:, keep], K.C, np.asarray(K.D)[:, keep],
                                  inputs=[OPT_MEASUREMENTS[i] for i in keep], outputs=list(SAS_NAMES),
                                  name="optimized_sas_without_a_x")
    return ctrl


def stable_part(K):
    """``(K_s, n_unstable)``: the additive decomposition ``K = K_s + K_u`` (ordered real Schur form and
    a Sylvester equation), ``K_s`` keeping the stable poles and the feedthrough."""
    import scipy.linalg as sl

    A, B, C, D = (np.asarray(m, float) for m in (K.A, K.B, K.C, K.D))
    T, Z, n1 = sl.schur(A, output="real", sort="rhp")
    if n1 == 0:
        return K, 0
    n = A.shape[0]
    X = sl.solve_sylvester(T[:n1, :n1], -T[n1:, n1:], -T[:n1, n1:])
    M = Z @ np.block([[np.eye(n1), X], [np.zeros((n - n1, n1)), np.eye(n - n1)]])
    Bm, Cm = np.linalg.solve(M, B), C @ M
    return ct.ss(T[n1:, n1:], Bm[n1:], Cm[:, n1:], D, inputs=list(K.input_labels), outputs=list(K.output_labels),
                 name=f"{K.name}_stable"), n1


PILOT_LAW_ORDER = 16   # order of the pilot's internal model of an H-infinity SAS (see hinf_controller)
PILOT_LAW_CHECK_RAD_S = (0.5, 1.0, 2.0, 5.0, 10.0)


def hinf_controller(K):
    """The H-infinity SAS (``K`` of :func:`read_hinf`) as a controller: rad/s in, % added at the
    SAS actuators (the recipe's ``as_sas``), Tustin at the step.

    Its ``pilot_design_law`` is the pilot's internal model of it: the stable part of the law
    (the H-infinity controllers have one slow unstable pole, 0.002-0.04 rad/s, which the
    decoupled pilot axes cannot stabilise: the closed loop does, through the other axes),
    balanced-truncated to :data:`PILOT_LAW_ORDER` states (the rotor23 design's law has 48). Its
    relative error against the law flown, per frequency of :data:`PILOT_LAW_CHECK_RAD_S`, is
    ``pilot_law_error``. The law flown is the whole controller.
    """
    from heliship.simulation import StateSpaceController

    deg = 180.0 / np.pi
    law = ct.ss(K.A, np.asarray(K.B) * deg, -np.asarray(K.C), -np.asarray(K.D) * deg, inputs=["p", "q", "r"],
                outputs=list(SAS_NAMES), name="hinf_sas")
    ctrl = StateSpaceController(law, limits=_limits(), name="sas", method="tustin")
    Ks, n_unstable = stable_part(law)
    if Ks.nstates > PILOT_LAW_ORDER:
        Ks = ct.balred(Ks, PILOT_LAW_ORDER)
    Ks = ct.ss(Ks.A, Ks.B, Ks.C, Ks.D, inputs=["p", "q", "r"], outputs=list(SAS_NAMES), name="hinf_pilot_model")
    ctrl.pilot_design_law = Ks
    ctrl.pilot_law_error = {float(w): float(np.linalg.norm(law(1j * w) - Ks(1j * w), 2) /
                                            np.linalg.norm(law(1j * w), 2)) for w in PILOT_LAW_CHECK_RAD_S}
    ctrl.unstable_poles = int(n_unstable)
    return ctrl


def controller(name, *, optimized=None, hinf=None, wod=30.0):
    """The ``FlightSetup.sas`` of a law of :data:`LAWS`: ``"baseline"`` or a controller (``hinf``: a
    ``hinf_sas`` output folder or ``.npz`` file, the ``seed8`` design in a folder)."""
    if name == "baseline":
        return "baseline"
    if name == "optimized":
        return optimized_controller(read_optimized(optimized), wod=wod)
    if name == "hinf":
        return hinf_controller(read_hinf(hinf))
    raise ConfigurationError(f"unknown law {name!r}; allowed: {', '.join(LAWS)}")


def _placeholder_plant():
    """A plant with the modified architecture's signal names; its blocks are excluded from the
    controller, so its dynamics do not enter (a one-state system keeps the diagram well formed)."""
    from heliship.design import plants as U
    from heliship.synthesis.sas_30kt import recipe as sas

    ins = list(U.SAS_NAMES) + ["u_g", "v_g", "w_g", "p_g", "q_g", "r_g"]
    outs = list(sas.OUTPUTS)
    return ct.ss(-np.eye(1), np.zeros((1, len(ins))), np.zeros((len(outs), 1)), np.zeros((len(outs), len(ins))),
                 inputs=ins, outputs=outs, name="placeholder")
