"""A real, non-editable installation of the checkout, used from an empty directory.

The checkout is copied, built and installed with pip (``--no-deps --no-build-isolation
--no-index``: nothing is downloaded) into a fresh virtual environment whose dependencies are the
running environment's (a ``.pth`` file lists its site-packages; the new environment's own
site-packages comes first, so ``heliship`` is the fresh copy). From an empty directory,
``heliship design --list`` must list the recipes and ``heliship design NAME --help`` show the
recipe's own options; the slow test also runs ``heliship design hinf_sas --smoke -o out``.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
RECIPES = ("airwake_level", "airwake_spot8", "hinf_sas", "pilot_flights", "sas_30kt", "sas_in_the_loop", "shipboard_ch4", "task_matrix", "validation_ballin",
           "wod_envelope_lha_spot8")


def _run(cmd, cwd, timeout=900):
    proc = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, timeout=timeout,
                          env={k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "HELISHIP_DEBUG")})
    return proc


@pytest.fixture(scope="module")
def venv(tmp_path_factory):
    if not (ROOT / "pyproject.toml").is_file():
        pytest.skip("not a source checkout")
    try:
        import setuptools  # noqa: F401
        import wheel  # noqa: F401
    except ImportError:
        pytest.skip("building without isolation needs setuptools and wheel (the 'test' extra)")
    tmp = tmp_path_factory.mktemp("install")
    src = tmp / "src"
    src.mkdir()
    ignore = shutil.ignore_patterns("__pycache__", "*.egg-info", "*.pyc", "build", "out")
    for name in ("pyproject.toml", "README.md"):
        shutil.copy2(ROOT / name, src / name)
    for name in ("heliship", "models", "synthesis"):
        shutil.copytree(ROOT / name, src / name, ignore=ignore)
    env_dir = tmp / "venv"
    proc = _run([sys.executable, "-m", "venv", "--without-pip", str(env_dir)], tmp)
    assert proc.returncode == 0, proc.stderr
    py = env_dir / ("Scripts/python.exe" if os.name == "nt" else "bin/python")
    site_dir = _run([str(py), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"], tmp).stdout.strip()
    here = [p for p in sys.path if p.endswith(("site-packages", "dist-packages")) and Path(p).is_dir()]
    (Path(site_dir) / "00-dependencies.pth").write_text("\n".join(here) + "\n")
    proc = _run([str(py), "-m", "pip", "install", "--no-deps", "--no-build-isolation", "--no-index",
                 "--ignore-installed", "--quiet", str(src)], tmp)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    bindir = py.parent
    empty = tmp / "empty"
    empty.mkdir()
    where = _run([str(py), "-c", "import heliship, heliship.synthesis as s; print(heliship.__file__); "
                                 "print(s.__file__)"], empty)
    assert where.returncode == 0, where.stderr
    for line in where.stdout.split():
        assert Path(line).resolve().is_relative_to(env_dir.resolve()), line  # the fresh copy, not the checkout
    return bindir, empty


def test_fresh_install_lists_recipes_from_an_empty_directory(venv):
    bindir, empty = venv
    proc = _run([str(bindir / "heliship"), "design", "--list"], empty, timeout=300)
    assert proc.returncode == 0, proc.stderr
    lines = proc.stdout.strip().splitlines()
    assert [ln.split()[0] for ln in lines] == list(RECIPES)
    assert all(len(ln.split(maxsplit=1)) == 2 for ln in lines)  # every recipe has a description
    # the recipe's own options, without "--"
    proc = _run([str(bindir / "heliship"), "design", "hinf_sas", "--help"], empty, timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert "heliship design hinf_sas" in proc.stdout and "--wod" in proc.stdout and "--output" in proc.stdout
    assert list(empty.iterdir()) == []


@pytest.mark.slow
def test_fresh_install_runs_the_hinf_smoke_recipe(venv):
    bindir, empty = venv
    proc = _run([str(bindir / "heliship"), "design", "hinf_sas", "--smoke", "-o", "out"], empty, timeout=1800)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    summary = json.loads((empty / "out" / "summary.json").read_text())
    assert set(summary["designs"]) == {"seed8", "rotor23"}
    assert "[hinf_sas" in proc.stdout  # progress lines
