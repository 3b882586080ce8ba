"""The airwake spot-8 synthesis recipe in smoke mode: outputs exist and u v w match Table 5.1.

The recipe runs as a script in a subprocess (it is a study, not importable library code); the
smoke mode (9 x 9 x 4 grid at 10 ft, 300 s, both WODs) takes about 12 s.
"""

import csv
import json
import subprocess
import sys
from pathlib import Path

import pytest

from heliship.airwake.field import AirwakeField

RECIPE = Path(__file__).resolve().parents[1] / "synthesis" / "airwake_spot8" / "recipe.py"
# The smoke grid is the calibration grid of synthetic.toml, so the accepted 3 dB holds
# there (seed 7, max |error| over 30 frequencies in 0.4-10 rad/s: 2.45/2.60/1.95 dB at 0 deg,
# 1.67/1.85/2.15 dB at 30 deg; this includes the ~1 dB random error of one 300 s record).
TOL_DB = 3.0


@pytest.fixture(scope="module")
def smoke_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("airwake_spot8")
    proc = subprocess.run([sys.executable, str(RECIPE), "--smoke", "-o", str(out)], capture_output=True, text=True,
                          timeout=120)
    assert proc.returncode == 0, proc.stderr
    return out, proc


def test_outputs_exist(smoke_run):
    out, proc = smoke_run
    for name in ("errors_db.csv", "psd.csv", "spectra.png", "airwake_wod0.nc", "airwake_wod30.nc", "summary.json"):
        assert (out / name).is_file() and (out / name).stat().st_size > 0, name
    assert (out / "spectra.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    summary = json.loads((out / "summary.json").read_text())
    # run times belong to benchmarks (shared machines); the timing the file reports adds up
    timing = summary["timing_s"]
    parts = [v for k, v in timing.items() if k != "total_s"]
    assert summary["smoke"] and all(v > 0 for v in parts) and sum(parts) <= timing["total_s"]
    f = AirwakeField.from_netcdf(out / "airwake_wod30.nc")
    assert f.wod_deg == 30.0 and "synthetic" in f.dataset.attrs["source"]
    assert "WOD 30 deg" in proc.stdout


def test_uvw_errors_below_tolerance(smoke_run):
    out, _ = smoke_run
    with open(out / "errors_db.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert {(r["wod_deg"], r["component"]) for r in rows} == {(w, c) for w in ("0", "30") for c in "uvwpqr"}
    for r in rows:
        if r["component"] in "uvw":
            assert r["calibrated"] == "True"
            assert float(r["max_abs_db"]) < TOL_DB, r
            assert float(r["band_lo_rad_s"]) == 0.4 and float(r["band_hi_rad_s"]) == 10.0
        elif r["component"] in "pq":
            assert r["calibration"] == "coherent fraction"
        else:
            assert r["calibration"] == "none"
    # p and q are calibrated through the coherent fraction of w (synthetic.toml
    # [calibration].method step 4): the mean of their mean errors within 3 dB at both WODs
    # (regression values of heliship, seed 7: +0.3 dB at 0 deg, -2.4 dB at 30 deg)
    for wod in ("0", "30"):
        pq = [float(r["mean_db"]) for r in rows if r["wod_deg"] == wod and r["component"] in "pq"]
        assert abs(sum(pq) / 2) < 3.0, (wod, pq)
    with open(out / "psd.csv", newline="") as fh:
        psd = list(csv.DictReader(fh))
    assert len(psd) == 2 * 6 * 30
