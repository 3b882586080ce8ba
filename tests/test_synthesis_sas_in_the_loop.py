"""The sas_in_the_loop recipe: its control laws as controllers, the smoke run end to end, its
arguments checked before it flies, and (slow) the linear rate prediction against a nonlinear run."""

import json
import math
import tomllib

import control as ct
import numpy as np
import pandas as pd
import pytest

from heliship import synthesis
from heliship.errors import ConfigurationError, ModelDataError


@pytest.fixture(scope="module")
def recipe():
    return synthesis.load("sas_in_the_loop")


@pytest.fixture(scope="module")
def laws():
    import importlib

    return importlib.import_module("heliship.synthesis.sas_in_the_loop.laws")


def _shipped(laws):
    d = tomllib.loads(laws.OPTIMIZED_FILE.read_text())
    return {k: v["value"] for k, v in d["parameters"].items()}


def test_optimized_law_has_the_architecture_gains_and_the_sas_authority(laws):
    p = _shipped(laws)
    c = laws.controller("optimized")
    K = c.sys
    assert list(K.input_labels) == ["p", "q", "r", "phi", "theta", "a_x"]
    assert list(K.output_labels) == ["rsas", "psas", "ysas"]
    # 6 A/D filters, 2 washouts, 3 phase-lag compensators, 1 roll lead/lag (sas_30kt architecture)
    assert K.nstates == 12
    dc = np.asarray(K.dcgain())
    # zero frequency: attitude and a_x feedback through unit-gain A/D filters, the yaw rate washed out
    # (gains from the shipped sas_30kt run, optimized_sas.toml; the minus is the baseline's sign)
    assert dc[0, 3] == pytest.approx(-p["dpp_kphi"], rel=1e-9)
    assert dc[1, 4] == pytest.approx(-p["dpp_ktheta"], rel=1e-9)
    assert dc[1, 5] == pytest.approx(p["dpp_kax"], rel=1e-9)
    assert dc[2, 2] == pytest.approx(0.0, abs=1e-9)
    # the roll rate path at zero frequency: -K z / p of the lag times the lead/lag's unit DC gain
    assert dc[0, 0] == pytest.approx(-p["dpp_kp"] * p["dpp_zp"] / p["dpp_pp"], rel=1e-9)
    assert {k: v.position for k, v in c.limits.items()} == {s: (-10.0, 10.0) for s in ("rsas", "psas", "ysas")}
    # the pilot's design law: the same without a_x
    L = c.pilot_design_law
    assert list(L.input_labels) == ["p", "q", "r", "phi", "theta"]
    assert np.allclose(np.asarray(L.dcgain()), dc[:, :5])


def test_optimized_design_files_are_checked(laws, tmp_path):
    p = _shipped(laws)
    f = tmp_path / "parameters.json"
    f.write_text(json.dumps({**p, "dpp_kq": 500.0}))
    with pytest.raises(ModelDataError, match=r"dpp_kq = 500 is outside its bounds \[1, 150\]"):
        laws.read_optimized(f)
    f.write_text(json.dumps({**p, "dpp_extra": 1.0}))
    with pytest.raises(ModelDataError, match=r"\['dpp_extra'\] are not the sas_30kt parameters"):
        laws.read_optimized(f)
    with pytest.raises(ConfigurationError, match="optimised SAS: no file"):
        laws.read_optimized(tmp_path / "nowhere")
    # a sas_30kt output folder is read through its parameters.json
    f.write_text(json.dumps(p))
    assert laws.read_optimized(tmp_path) == p


def test_hinf_law_units_signs_and_the_pilots_stable_model(laws, tmp_path):
    rng = np.random.default_rng(3)
    n = 6
    A = np.diag([0.05, -0.5, -1.0, -3.0, -10.0, -30.0]) + 0.1 * np.triu(rng.normal(size=(n, n)), 1)
    B, C, D = rng.normal(size=(n, 3)), rng.normal(size=(3, n)), 0.1 * rng.normal(size=(3, 3))
    np.savez(tmp_path / "controller_rotor23.npz", A=A, B=B, C=C, D=D)
    K = laws.read_hinf(tmp_path / "controller_rotor23.npz")
    c = laws.hinf_controller(K)
    deg = 180.0 / np.pi
    w = 1.7j
    # u = K y with y in deg/s, subtracted at the stick -> rad/s in, % added
    assert np.allclose(c.sys(w), -np.asarray(K(w)) * deg)
    assert c.method == "tustin" and c.unstable_poles == 1
    # the pilot's model is the stable part: the law minus it is the one unstable mode alone
    Ks = c.pilot_design_law
    assert np.linalg.eigvals(Ks.A).real.max() < 0 and Ks.nstates == n - 1
    Ku = ct.minreal(ct.ss(c.sys.A, c.sys.B, c.sys.C, c.sys.D) - Ks, tol=1e-8, verbose=False)
    assert Ku.nstates == 1 and float(np.real(np.linalg.eigvals(Ku.A)[0])) == pytest.approx(0.05, rel=1e-6)
    assert set(c.pilot_law_error) == set(laws.PILOT_LAW_CHECK_RAD_S)
    with pytest.raises(ModelDataError, match="K must have 3 inputs"):
        np.savez(tmp_path / "bad.npz", A=A, B=B[:, :2], C=C, D=D[:, :2])
        laws.read_hinf(tmp_path / "bad.npz")


def test_certificate_level_is_the_unit_variance_level_over_the_boundary_factor(recipe):
    from heliship.airwake.level import level_factor

    cert, factor = recipe.certificate_level()
    assert factor == pytest.approx(1.4373759974489824)   # the shipped sas_30kt run's limits.csv
    assert cert == pytest.approx(math.sqrt(0.01 / math.pi) / factor, rel=1e-12)
    assert cert / level_factor("seed_hover") == pytest.approx(3.46, abs=0.01)


@pytest.mark.slow
def test_a_pilot_designed_with_the_rotor_stabilises_the_optimised_sas_loop(laws):
    # the flown loop (24-state UH-60A, the optimised SAS, the jship pilot) linearised at the start of
    # the 30 kt hover: with the pilot designed on the residualised rigid body it has an unstable mode
    # at 6.7 rad/s living in the roll and pitch rates and the flapping (the runs grow at 5.5-6.8
    # rad/s); the same pilot preset designed on the model with the rotor states is stable
    # (heliship's own results)
    from dataclasses import replace

    from heliship.tasks import FlightSetup, prepare

    recipe = __import__("heliship.synthesis.sas_in_the_loop.recipe", fromlist=["x"])
    c = laws.controller("optimized")
    setup = FlightSetup(task="station_keeping", wod_deg=30.0, gusts="table51", sas=c, pilot="jship",
                        task_parameters=recipe.HOVER, compile=False)
    modes = {}
    for label in ("jship", "jship@rotor"):
        sp, why = recipe.design_pilot_on(c, label, setup)
        assert why is None, why
        modes[label] = prepare(replace(setup, pilot=sp)).loop_modes()
    # the rotor-model pilot's roll crossover is the nearest to 2.75 rad/s there is: within 5 %
    t = sp.table.set_index("channel")
    assert t.loc["lat", "crossover_rad_s"] == pytest.approx(2.75, rel=0.05)
    modes["rigid"], modes["rotor"] = modes["jship"], modes["jship@rotor"]
    top = modes["rigid"].unstable().iloc[0]
    assert 6.0 < top.omega_d_rad_s < 7.5 and top.real_1_s > 0.05
    assert {"p", "q"} & {s.split()[0] for s in top.states.split(", ")}
    assert modes["rotor"].max_real < 0


@pytest.mark.parametrize("args, hint", [
    (["--laws", "pid"], "--laws 'pid': allowed baseline, optimized, hinf, hinf_seed8"),
    (["--runs", "9"], "--runs 9: must be 1-5"),
    (["--pilots", "lazy"], "--pilots"),
    (["--pilots", "jship@blade"], "optionally with @rotor or @baseline"),
    (["--optimized", "no/such/folder"], "--optimized no/such/folder: no such file or folder"),
])
def test_bad_arguments_stop_before_flying(recipe, tmp_path, capsys, args, hint):
    out = tmp_path / "o"
    with pytest.raises(SystemExit) as exc:
        recipe.main(args + ["-q", "-o", str(out)])
    assert exc.value.code == 2
    assert hint in capsys.readouterr().err
    assert not out.exists()


def test_smoke_run_writes_every_file(recipe, tmp_path):
    out = tmp_path / "sl"
    assert recipe.main(["--smoke", "-q", "--laws", "baseline,optimized", "--no-certificate", "-o", str(out)]) == 0
    for f in ("runs.csv", "cases.csv", "db_change.csv", "prediction.csv", "pilots.csv", "loops.csv", "spectra.nc",
              "summary.json"):
        assert (out / f).is_file(), f
    loops = pd.read_csv(out / "loops.csv").set_index("law")
    # the loop of each law with its jship pilot, linearised at the start: the pilot stabilises the
    # baseline SAS (whose own loop at 30 kt is unstable); the optimised SAS with the pilot designed
    # on the rigid body has the unstable roll-pitch mode near 6.7 rad/s (heliship's own values)
    assert loops.loc["baseline", "max_real_1_s"] < 0 and loops.loc["baseline", "unstable_modes"] == 0
    assert loops.loc["optimized", "unstable_modes"] >= 1
    assert 6.0 < loops.loc["optimized", "top_omega_d_rad_s"] < 7.5
    runs = pd.read_csv(out / "runs.csv")
    # two laws x two kinds of turbulence at 30 deg WOD, one run each
    assert len(runs) == 4 and set(runs.law) == {"baseline", "optimized"} and set(runs.wod_deg) == {30.0}
    assert set(runs.gusts) == {"table51", "airwake"} and set(runs.level) == {"seed_hover"}
    assert runs.rsas_saturated_fraction.between(0, 1).all()
    pil = pd.read_csv(out / "pilots.csv")
    # each law has its own jship pilot, at the same crossovers
    assert set(pil.law) == {"baseline", "optimized"} and set(pil.pilot) == {"jship"}
    assert np.allclose(pil[pil.met].crossover_rad_s, pil[pil.met].target_rad_s, atol=1e-3)
    db = pd.read_csv(out / "db_change.csv")
    assert set(db.law) == {"optimized"} and len(db) == 2 * 7
    s = json.loads((out / "summary.json").read_text())
    assert s["runs"] == 4 and s["laws"]["optimized"]["states"] == 12
    assert s["levels"] == {"seed_hover": pytest.approx(0.01135)}
    import xarray as xr

    with xr.open_dataset(out / "spectra.nc") as ds:
        assert ds["psd_p"].attrs["units"] == "(deg/s)^2/(rad/s)" and ds["omega"].attrs["units"] == "rad/s"
        assert set(ds["pilot"].values) == {"jship"} and set(ds["wod_deg"].values) == {30.0}
        assert set(ds["gusts"].values) == {"table51", "airwake"} and set(ds["level"].values) == {"seed_hover"}
        assert ds["flown_loop_psd_lon"].attrs["units"] == "(%)^2/(rad/s)"
    pred = pd.read_csv(out / "prediction.csv")
    # the flown-loop prediction exists only for the stable loop (the baseline's)
    assert set(pred[pred.model == "flown_loop"].law) == {"baseline"}
    assert set(pred[pred.model == "sas_only"].law) == {"baseline", "optimized"}
    assert set(pred[pred.model == "flown_loop"].signal) == {"p", "q", "r", "lat", "lon", "col", "ped"}


@pytest.mark.slow
def test_linear_rate_prediction_matches_a_nonlinear_run_without_the_pilot(laws):
    # The rate PSD of the linear design (DisRnL1's integrand) against the nonlinear UH-60A flown
    # with the optimised SAS alone (stable at 30 kt) in the Table 5.1 30 deg WOD gusts at the
    # seed_hover level, 110 s of record: the same noise convention and level on both sides.
    # Regression measured here: mean 0.6 / -0.6 / -0.7 dB over 0.5-10 rad/s; the single-record
    # random error of the spectrum allows 4.5-5.6 dB at single frequencies.
    import heliship
    from heliship.airwake.level import level_factor
    from heliship.design import plants as U
    from heliship.simulation import StochasticGusts
    from heliship.spectra import autospectrum

    an = __import__("heliship.synthesis.sas_in_the_loop.analysis", fromlist=["x"])
    model = U.default_model()
    c = laws.controller("optimized")
    f = level_factor("seed_hover")
    sim = heliship.simulate(model, heliship.trim(model, 30.0), 120.0, controller=[c],
                            gusts=StochasticGusts(30.0, seed=1, noise="unit_psd", scale=f))
    P, _ = U.plant(30.0, "24", outputs=laws.OPT_MEASUREMENTS)
    pred = an.predicted_rate_psd(c.sys, P, 30.0, f)
    t = sim.t
    m = t >= 10.0
    for s in "pqr":
        a = autospectrum(t[m] - t[m][0], np.degrees(sim[s][m]), windows_s=(5.0, 10.0, 20.0, 40.0), omega=an.OMEGA)
        mean_db, worst_db = an.prediction_error(pred[s], a)
        assert abs(mean_db) < 1.5, (s, mean_db)
        assert abs(worst_db) < 8.0, (s, worst_db)
