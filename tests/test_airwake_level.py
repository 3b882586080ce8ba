"""The airwake turbulence levels: the seed-hover level as data, the named levels, the fit."""

import math
from pathlib import Path

import pytest

from heliship.airwake.level import LEVELS, SIGNALS, check_level, fit_level, level_factor, load_level_data
from heliship.errors import ConfigurationError, ModelDataError

UNIT_VARIANCE = math.sqrt(0.01 / math.pi)


def test_level_data_reads_the_seed_figures_with_units_and_sources():
    d = load_level_data()
    # seed Fig. 5.26: P axis -6 to 4 deg/s; Fig. 5.27: collective axis -10 to 5 %
    assert d.reference[30.0].half_range["p"] == pytest.approx(5.0, abs=1e-12)
    assert d.reference[30.0].half_range["delta_col"] == pytest.approx(7.5, abs=1e-12)
    # seed Fig. 5.24 gives no collective extent at 0 deg WOD: not in the reference
    assert "delta_col" not in d.reference[0.0].half_range
    assert all(src.startswith("S;") for src in d.reference[30.0].sources.values())
    assert d.fit_wod_deg == 30.0 and set(d.fit_signals) <= set(SIGNALS)
    assert d.source.startswith("calibration:")
    # a level between the literal readings: far below unit PSD, below unit variance
    assert 0.0 < d.seed_hover < UNIT_VARIANCE
    assert "x unit variance" in repr(d)


def test_named_levels_and_bad_levels():
    assert LEVELS[0] == "seed_hover"
    assert level_factor("unit_psd") == 1.0
    assert level_factor("unit_variance", 0.01) == pytest.approx(UNIT_VARIANCE, rel=1e-15)
    assert level_factor("seed_hover") == load_level_data().seed_hover
    assert level_factor(0.5) == 0.5
    for bad in ("loud", -0.1, 11.0, float("nan"), True):
        with pytest.raises(ConfigurationError, match=r"seed_hover.*\[0, 10\]"):
            check_level(bad)


def test_fit_is_the_geometric_mean_of_the_per_signal_factors():
    # made-up half-ranges: p needs 2x the trial level, q 0.5x -> geometric mean 1x
    k, per = fit_level({"p": 2.0, "q": 4.0}, {"p": 4.0, "q": 2.0}, ["p", "q"], 0.1)
    assert per == pytest.approx({"p": 0.2, "q": 0.05}, rel=1e-15)
    assert k == pytest.approx(0.1, rel=1e-15)
    with pytest.raises(ConfigurationError, match="'r' is missing from the measured"):
        fit_level({"p": 1.0}, {"p": 1.0, "r": 1.0}, ["p", "r"], 0.1)
    with pytest.raises(ConfigurationError, match="must be > 0"):
        fit_level({"p": 0.0}, {"p": 1.0}, ["p"], 0.1)


def _copy(tmp_path, old, new):
    src = Path(load_level_data().path).read_text()
    assert old in src
    p = tmp_path / "level.toml"
    p.write_text(src.replace(old, new, 1))
    return p


@pytest.mark.parametrize("old,new,key", [
    ("factor = { value = ", "factor = { value = -", "seed_hover.factor"),
    ('p = { value = 5.0, unit = "deg/s"', 'p = { value = 5.0, unit = "ft"', "reference.wod_30.p"),
    ('fit_signals = ["p",', 'fit_signals = ["pp",', "seed_hover.fit_signals"),
])
def test_loader_names_the_bad_key(tmp_path, old, new, key):
    with pytest.raises(ModelDataError, match=key.replace(".", r"\.")):
        load_level_data(_copy(tmp_path, old, new))


def test_simulations_default_to_the_seed_hover_level():
    import inspect

    from heliship.envelope.flight import PilotedRun
    from heliship.simulation import synthetic_airwake
    from heliship.tasks import FlightSetup

    assert inspect.signature(synthetic_airwake).parameters["level"].default == "seed_hover"
    assert FlightSetup(task="landing").airwake_level == "seed_hover"
    assert PilotedRun.__dataclass_fields__["airwake_level"].default == "seed_hover"


@pytest.mark.slow
@pytest.mark.parametrize("wod,signals,lo,hi", [
    # fitted WOD: the fitted signals straddle the seed's figures (geometric mean 1 by the fit)
    (30.0, ("p", "q", "delta_lat", "delta_lon", "delta_col"), 0.5, 2.5),
    # the check, not used in the fit: every signal the seed's Fig. 5.23-5.24 gives
    (0.0, ("p", "q", "r", "delta_lat", "delta_lon", "delta_ped"), 0.6, 1.5),
])
def test_hover_at_the_seed_hover_level_matches_the_seeds_figures(wod, signals, lo, hi):
    # seed Figs. 5.23-5.27 (models/airwake/level.toml [reference]), heliship's half-ranges averaged
    # over the recipe's five airwake starts; the factors lo-hi are the spread of the fit reported in
    # synthesis/airwake_level/README.md, not a tuning
    from heliship.synthesis.airwake_level.recipe import HOVER, STARTS, half_ranges
    from heliship.tasks import FlightSetup, fly, prepare

    setup = FlightSetup(task="station_keeping", wod_deg=wod, airwake="time-varying", task_parameters=HOVER).validate()
    assert setup.airwake_level == "seed_hover"
    prep = prepare(setup)
    t0 = sum(ph.duration_s for ph in prep.trajectory.phases if ph.name != "hold")
    got = []
    for start in STARTS:
        run = fly(setup, seed=0, airwake_start_s=start, prepared=prep)
        assert not run.diverged
        got.append(half_ranges(run, t0))
    ref = load_level_data().reference[wod].half_range
    ratios = {s: sum(g[s] for g in got) / len(got) / ref[s] for s in signals}
    assert all(lo <= v <= hi for v in ratios.values()), ratios
