"""heliship's design and study recipes, installed as the package ``heliship.synthesis``.

Each recipe is a sub-package ``heliship.synthesis.NAME`` (the folder ``synthesis/NAME/`` of the
source tree) whose module ``recipe`` follows one protocol:

* ``DESCRIPTION``: a one-line description (``heliship design --list`` shows it);
* ``main(argv: list[str] | None = None) -> int``: parses its own options (argparse,
  ``prog="heliship design NAME"``; every recipe takes ``-o/--output DIR`` and ``--smoke``), writes
  only inside the output folder, returns 0 on success and 1 on failure (a usage error exits 2);
* progress: the phase, iteration where there is one, and the elapsed time, at least every 10 s
  (:class:`Progress`), unless ``-q/--quiet``.

Run one with ``heliship design NAME [OPTIONS]`` (``heliship design NAME --help`` lists its options)
or from Python: ``from heliship.synthesis.hinf_sas import recipe; recipe.main(["--smoke"])``.
Data files a recipe needs (its TOML) ship beside it as package data.
"""

from __future__ import annotations

import ast
import importlib
import importlib.resources
import json
import math
import sys
import threading
import time

__all__ = ["recipes", "describe", "load", "Progress", "write_json", "output_folder"]


def recipes() -> list[str]:
    """Names of the installed recipes (sub-packages with a ``recipe`` module), sorted."""
    root = importlib.resources.files(__name__)
    return sorted(p.name for p in root.iterdir()
                  if p.is_dir() and not p.name.startswith(("_", ".")) and (p / "recipe.py").is_file())


def describe(name: str) -> str:
    """A recipe's ``DESCRIPTION``, read from its source without importing it (fast ``--list``)."""
    src = (importlib.resources.files(__name__) / name / "recipe.py").read_text()
    for node in ast.parse(src).body:
        if isinstance(node, ast.Assign) and any(getattr(t, "id", None) == "DESCRIPTION" for t in node.targets):
            return str(ast.literal_eval(node.value))
    return ""


def load(name: str):
    """Import and return the ``recipe`` module of recipe ``name`` (KeyError naming the choices)."""
    if name not in recipes():
        raise KeyError(f"no recipe {name!r}; available: {', '.join(recipes())}")
    return importlib.import_module(f"{__name__}.{name}.recipe")


class Progress:
    """Progress lines of a recipe: ``[name  12.3 s] message``; a heartbeat at least every ``interval`` s.

    Use as a context manager; :meth:`phase` names what runs now (the heartbeat repeats it with
    the elapsed time while a long computation gives no other sign), :meth:`say` prints a line.
    ``quiet=True`` prints nothing.
    """

    def __init__(self, name: str, *, interval: float = 10.0, quiet: bool = False, stream=None):
        self.name, self.interval, self.quiet = name, float(interval), bool(quiet)
        self.stream = stream if stream is not None else sys.stdout
        self.t0 = time.perf_counter()
        self._phase, self._last = "start", self.t0
        self._stop = threading.Event()
        self._lock = threading.Lock()
        self._thread = None

    @property
    def elapsed(self) -> float:
        return time.perf_counter() - self.t0

    def say(self, message: str) -> None:
        if self.quiet:
            return
        with self._lock:
            print(f"[{self.name} {self.elapsed:7.1f} s] {message}", file=self.stream, flush=True)
            self._last = time.perf_counter()

    def phase(self, label: str) -> None:
        self._phase = label
        self.say(label)

    def _beat(self):
        while not self._stop.wait(min(1.0, self.interval / 4)):
            if time.perf_counter() - self._last >= self.interval:
                self.say(f"... {self._phase}")

    def __enter__(self):
        if not self.quiet:
            self._thread = threading.Thread(target=self._beat, name=f"{self.name}-progress", daemon=True)
            self._thread.start()
        return self

    def __exit__(self, *exc):
        self._stop.set()
        if self._thread is not None:
            self._thread.join()
        return False


def _strict(obj):
    """``obj`` with numpy scalars and arrays as Python values and non-finite floats as None."""
    if isinstance(obj, dict):
        return {str(k): _strict(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_strict(v) for v in obj]
    if hasattr(obj, "tolist") and not isinstance(obj, (str, bytes)):  # numpy scalar or array
        return _strict(obj.tolist())
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if obj is None or isinstance(obj, (str, bool, int)):
        return obj
    return str(obj)


def write_json(path, obj) -> None:
    """Write ``obj`` as strictly valid JSON (RFC 8259): infinite or undefined values become ``null``."""
    from pathlib import Path

    Path(path).write_text(json.dumps(_strict(obj), indent=2, allow_nan=False) + "\n")


def output_folder(parser, value):
    """The recipe's ``-o`` folder as a Path, checked before anything is computed.

    ``parser.error`` (exit 2, argparse) if it exists and is not a folder, or if its parent folder
    does not exist; the folder itself is written later, as a whole.
    """
    from pathlib import Path

    out = Path(value)
    if out.exists() and not out.is_dir():
        parser.error(f"--output {out}: exists and is not a folder")
    parent = out.resolve().parent
    if not parent.is_dir():
        parser.error(f"--output {out}: parent folder {parent} does not exist")
    return out
