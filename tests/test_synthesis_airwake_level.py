"""The airwake_level recipe: the smoke run end to end, and its arguments checked before it flies."""

import json
import math

import numpy as np
import pandas as pd
import pytest

from heliship import synthesis


@pytest.fixture(scope="module")
def recipe():
    return synthesis.load("airwake_level")


def test_smoke_run_writes_every_file_and_fits_from_the_trial(recipe, tmp_path):
    out = tmp_path / "al"
    assert recipe.main(["--smoke", "-q", "-o", str(out)]) == 0
    table = pd.read_csv(out / "level.csv")
    fit = json.loads((out / "fit.json").read_text())
    assert fit["smoke"] and fit["stopped"] == []
    # trial and fitted levels at both reference WODs, the seven hover signals each
    assert len(table) == 2 * 2 * 7 and set(table["flown"]) == {"trial", "fitted"}
    trial = table[(table["flown"] == "trial") & (table["wod_deg"] == fit["fit_wod_deg"])].set_index("signal")
    assert fit["trial_factor"] == pytest.approx(0.25 * math.sqrt(0.01 / math.pi), rel=1e-12)
    # the fitted factor is the geometric mean of trial * seed / heliship over the fitted signals
    per = [fit["trial_factor"] / trial.loc[s, "ratio"] for s in fit["fit_signals"]]
    assert fit["factor"] == pytest.approx(float(np.exp(np.mean(np.log(per)))), rel=1e-9)
    assert fit["factor_over_unit_variance"] == pytest.approx(fit["factor"] / math.sqrt(0.01 / math.pi), rel=1e-12)
    assert (out / "level.toml").read_text().startswith("[seed_hover]\nfactor = { value = ")


def test_bad_arguments_fail_before_flying(recipe, tmp_path):
    with pytest.raises(SystemExit) as exc:
        recipe.main(["--trial", "5", "-o", str(tmp_path / "x")])
    assert exc.value.code == 2
    with pytest.raises(SystemExit):
        recipe.main(["-o", str(tmp_path / "no" / "x")])
    assert not (tmp_path / "x").exists()
