"""``heliship design``: the recipe list, the recipe's own options, argument checks before any work."""

from __future__ import annotations

import time

import pytest

from heliship import synthesis
from heliship.cli import main


def run(capsys, *args):
    try:
        main(list(args))
        code = 0
    except SystemExit as exc:
        code = exc.code
    out = capsys.readouterr()
    return code, out.out, out.err


def test_list_names_every_recipe_with_its_description(capsys):
    code, out, _ = run(capsys, "design", "--list")
    assert code == 0
    rows = [ln.split(maxsplit=1) for ln in out.strip().splitlines()]
    assert [r[0] for r in rows] == synthesis.recipes() == ["airwake_level", "airwake_spot8", "hinf_sas", "pilot_flights", "sas_30kt", "sas_in_the_loop", "shipboard_ch4",
                                                                 "task_matrix", "validation_ballin", "wod_envelope_lha_spot8"]
    for name, desc in rows:
        assert desc == synthesis.describe(name) and len(desc) > 20


@pytest.mark.parametrize("name", ["airwake_level", "airwake_spot8", "hinf_sas", "pilot_flights", "sas_30kt", "sas_in_the_loop", "shipboard_ch4",
                                  "task_matrix", "validation_ballin", "wod_envelope_lha_spot8"])
def test_recipe_protocol(name, capsys):
    mod = synthesis.load(name)
    assert isinstance(mod.DESCRIPTION, str) and mod.DESCRIPTION == synthesis.describe(name)
    # --help is the recipe's own (argparse, exit 0), with the options every recipe has
    code, out, _ = run(capsys, "design", name, "--help")
    assert code == 0
    assert f"usage: heliship design {name}" in out and "-o OUTPUT, --output OUTPUT" in out and "--smoke" in out
    # usage errors exit 2 (argparse) before any computation
    code, _, err = run(capsys, "design", name, "--no-such-option")
    assert code == 2 and "unrecognized arguments" in err


def test_bad_output_folder_and_unknown_recipe_fail_fast(capsys, tmp_path):
    t0 = time.perf_counter()
    code, _, err = run(capsys, "design", "hinf_sas", "--smoke", "-o", str(tmp_path / "missing" / "out"))
    assert code == 2 and "missing" in err and "does not exist" in err
    afile = tmp_path / "a_file"
    afile.write_text("x")
    code, _, err = run(capsys, "design", "sas_30kt", "--smoke", "-o", str(afile))
    assert code == 2 and "is a file" in err
    code, _, err = run(capsys, "design", "nope")
    assert code == 2 and "no recipe 'nope'" in err and "hinf_sas" in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a_file"]  # nothing written
    # the checks import no recipe and compute nothing (not a timing assertion: a record of it)
    print(f"argument checks took {time.perf_counter() - t0:.2f} s")


def test_progress_heartbeat(capsys):
    # a recipe prints its phase again after `interval` seconds without other output
    with synthesis.Progress("demo", interval=0.2) as pr:
        pr.phase("long step")
        time.sleep(0.7)
    out = capsys.readouterr().out
    assert out.count("... long step") >= 2 and out.startswith("[demo")
    with synthesis.Progress("demo", quiet=True) as pr:
        pr.phase("silent")
    assert capsys.readouterr().out == ""


def test_write_json_is_strict(tmp_path):
    import json
    import math

    import numpy as np

    synthesis.write_json(tmp_path / "s.json", {"a": math.inf, "b": [np.float64(1.5), np.nan], "c": np.int64(3)})
    text = (tmp_path / "s.json").read_text()
    assert json.loads(text) == {"a": None, "b": [1.5, None], "c": 3} and "Infinity" not in text and "NaN" not in text
