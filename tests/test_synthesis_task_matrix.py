"""The task_matrix recipe: its table from a made-up run list, and the smoke run end to end."""

import json

import pandas as pd
import pytest

from heliship import synthesis


@pytest.fixture(scope="module")
def recipe():
    return synthesis.load("task_matrix")


def test_table_counts_the_runs_and_names_the_stops(recipe):
    runs = pd.DataFrame({
        "task": ["landing"] * 3, "wod_deg": [30.0] * 3, "airwake": ["time-varying"] * 3,
        "airwake_start_s": [0.0, 8.0, 16.0], "diverged": [False, True, False], "t_end_s": [30.0, 6.2, 30.0],
        "divergence_signal": ["", "delta_lon", ""], "max_position_error_ft": [3.0, 8.0, 4.0],
        "min_margin_delta_lat_pct": [30.0, 20.0, 25.0], "min_margin_delta_lon_pct": [10.0, 0.5, 12.0],
        "min_margin_delta_col_pct": [20.0, 18.0, 19.0], "min_margin_delta_ped_pct": [30.0, 31.0, 29.0]})
    row = recipe.table(runs).splitlines()[2]
    assert row.startswith("| landing | 30 | time-varying | 2 of 3 (start 8 s: delta_lon at its stop at 6.2 s) | 8.0 |")
    assert row.endswith("| 20.0 / 0.5 / 18.0 / 29.0 |")


def test_smoke_run_writes_every_file(recipe, tmp_path, capsys):
    out = tmp_path / "tm"
    assert recipe.main(["--smoke", "-q", "-o", str(out)]) == 0
    runs = pd.read_csv(out / "runs.csv")
    # the landing task at 0 and 30 deg WOD, in no, steady and time-varying airwake: 6 runs of 2 s
    assert len(runs) == 6 and set(runs["airwake"]) == {"none", "steady", "time-varying"}
    assert not runs["diverged"].any() and (runs["t_end_s"] == 2.0).all()
    summary = json.loads((out / "summary.json").read_text())
    assert summary["runs"] == 6 and summary["stopped"] == 0 and summary["smoke"]
    assert (out / "table.md").read_text().count("| landing |") == 6
    assert len(pd.read_csv(out / "phases.csv")) >= 6


def test_bad_arguments_fail_before_flying(recipe, tmp_path):
    with pytest.raises(SystemExit) as exc:
        recipe.main(["--tasks", "hover_taxi", "-o", str(tmp_path / "x")])
    assert exc.value.code == 2
    with pytest.raises(SystemExit):
        recipe.main(["--runs", "0", "-o", str(tmp_path / "x")])
    assert not (tmp_path / "x").exists()
