"""The OCM pilot designed on the vehicle model with rotor and inflow states (``vehicle="rotor"``)."""

import numpy as np
import pytest

import heliship
from heliship.errors import ConfigurationError
from heliship.pilot import design_pilot, load_preset, pilot_plant, read_pilot, tune
from heliship.pilot.plant import RIGID


@pytest.fixture(scope="module")
def tables(model):
    sweep = heliship.trim_sweep(model, [20.0, 30.0])
    return (heliship.linear_table(model, reduction="full", gusts=True, sweep=sweep),
            heliship.linear_table(model, reduction="9", gusts=True, sweep=sweep))


def test_rotor_vehicle_is_the_full_model(tables):
    full, _ = tables
    sys = full.at(30.0)
    p = pilot_plant(full, "coupled", speed_kt=30.0, sas=None, vehicle="rotor")
    names = list(sys.state_labels)
    nx = len(names)
    # the coupled axis keeps every state of the full model, rigid body first, unchanged
    assert list(p.state_names[:nx]) == list(RIGID) + [n for n in names if n not in RIGID]
    lam = np.sort_complex(np.linalg.eigvals(np.asarray(sys.A)))
    lam_p = np.sort_complex(np.linalg.eigvals(p.Av[:nx, :nx]))
    # the vehicle block is a permutation of the full A (similar matrices: the same eigenvalues);
    # 1e-9 is the eigensolver's rounding on this 25-state matrix (|lambda| up to 50 rad/s); a
    # residualised or SAS-closed block would move the rotor and rigid-body modes by 1e-2 or more
    np.testing.assert_allclose(lam_p, lam, rtol=1e-9, atol=1e-9)
    # a decoupled axis: its rigid-body states and all the rotor and inflow states
    lat = pilot_plant(full, "lat", speed_kt=30.0, vehicle="rotor")
    assert "beta_1s" in lat.state_names and "lambda_0" in lat.state_names and "u" not in lat.state_names


def test_rotor_vehicle_pilot_meets_the_jship_crossovers_with_the_baseline_sas(tables):
    full, t9 = tables
    tg = load_preset("jship")
    for ax in ("lon", "lat", "vert"):
        td = tune(pilot_plant(full, ax, speed_kt=30.0, vehicle="rotor"), tg)
        for ch in td.plant.channels:
            assert td.crossovers[ch].omega_c == pytest.approx(tg[ch], abs=1e-6)
    # the rotor's lag costs the longitudinal loop phase at the crossover (heliship's own values,
    # 30 kt: 15.3 deg with the rotor against 16.6 deg on the residualised model)
    pm = {v: tune(pilot_plant(tab, "lon", speed_kt=30.0, vehicle=v), tg).crossovers["lon"].phase_margin_deg
          for v, tab in (("rotor", full), ("rigid", t9))}
    assert pm["rotor"] < pm["rigid"]


def test_rotor_pilot_schedule_round_trip(tables, tmp_path):
    full, _ = tables
    sp = design_pilot(full, "jship", speeds_kt=[30.0], vehicle="rotor")
    assert sp.vehicle == "rotor" and "rotor vehicle" in repr(sp)
    back = read_pilot(sp.write(tmp_path / "p.nc"))
    assert back.vehicle == "rotor"
    np.testing.assert_array_equal(back.axes["lat"].A, sp.axes["lat"].A)


def test_rotor_vehicle_bad_requests(tables):
    full, t9 = tables
    with pytest.raises(ConfigurationError, match=r"vehicle must be one of \('rigid', 'rotor'\), got 'blade'"):
        pilot_plant(full, "lon", speed_kt=30.0, vehicle="blade")
    with pytest.raises(ConfigurationError, match="vehicle='rotor' needs the full linear model"):
        pilot_plant(t9, "lon", speed_kt=30.0, vehicle="rotor")
