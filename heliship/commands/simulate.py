"""``heliship simulate``: fly the nonlinear model from a trim and write the time histories (NetCDF + PNG)."""

from __future__ import annotations

import math
import sys
from pathlib import Path

import click

try:  # the shared command helpers (check_output, atomic_output, run, model options)
    from .common import atomic_output, check_output, model_option, model_source, run
except ImportError:  # pragma: no cover - minimal local versions until heliship.commands.common exists
    import contextlib
    import os

    from ..errors import HelishipError

    def check_output(path, suffixes=(), *, directory=False, param_hint="-o/--output"):
        p = Path(path).expanduser()
        if p.is_dir():
            raise click.BadParameter(f"{path}: is a directory, not a file", param_hint=param_hint)
        if suffixes and p.suffix.lower() not in suffixes:
            raise click.BadParameter(f"{path}: suffix {p.suffix!r} is not one this command writes "
                                     f"(allowed: {', '.join(suffixes)})", param_hint=param_hint)
        parent = p.parent if str(p.parent) else Path(".")
        if not parent.is_dir():
            raise click.BadParameter(f"{path}: directory {str(parent)!r} does not exist", param_hint=param_hint)
        if not os.access(parent, os.W_OK | os.X_OK):
            raise click.BadParameter(f"{path}: directory {str(parent)!r} is not writable", param_hint=param_hint)
        return p

    @contextlib.contextmanager
    def atomic_output(path):
        p = Path(path)
        tmp = p.with_name(f".{p.stem}.{os.getpid()}.part{p.suffix}")
        try:
            yield tmp
            os.replace(tmp, p)
        except BaseException:
            with contextlib.suppress(OSError):
                tmp.unlink()
            raise

    def run(fn):
        try:
            return fn()
        except click.exceptions.UsageError:
            raise
        except (HelishipError, OSError) as exc:
            if os.environ.get("HELISHIP_DEBUG"):
                raise
            click.echo(f"heliship: error: {str(exc).strip().splitlines()[0]}", err=True)
            sys.exit(1)

    def model_option(f):
        f = click.option("--inflow", type=click.Choice(["pitt-peters", "peters-he"]), default="pitt-peters",
                         show_default=True, help="Inflow model.")(f)
        return click.option("--model", "model", default=None,
                            help="Aircraft name in models/ or a path to an aircraft folder [uh60a].")(f)

    def model_source(model):
        return "uh60a" if model is None else model


EXAMPLES = """
\b
Examples:
  heliship simulate --speed 0 --input doublet:lon:1:1 -o hover_doublet.nc
  heliship simulate --speed 80 --input 3211:lat:1:1:3.5 --t-final 15 -o lat3211.nc
  heliship simulate --speed 0 --input chirp:lon:1:2:30 --t-final 35 --sas baseline -o sweep.nc
  heliship simulate --gusts table51:30 --gust-noise unit_variance --sas baseline --t-final 30 -o gusts.nc
  heliship simulate --airwake synthetic:30 --sas baseline --t-final 20 -o spot8.nc
  heliship simulate --speed 0 --input doublet:lat:1:1 --sas baseline+fps --t-final 30 -o held.nc

\b
--input KIND:AXIS:AMPLITUDE[:START[:DURATION]] (repeatable; the inputs add up):
  KIND step, doublet, 3211 or chirp (0.3-12 rad/s); AXIS lat, lon, col or ped;
  AMPLITUDE in % of stick (append 'in' for inches); START [s] (default 1); DURATION [s]
  (doublet 2, 3211 3.5, chirp 60; a step without one is held).
--gusts table51:WOD[:SEED[:SCALE]]: the seed's Table 5.1 filters (WOD 0 or 30 deg).
--airwake synthetic:WOD[:LEVEL] or FILE.nc: hover over spot 8 of the LHA (stationary ship,
  30 kt wind) in the synthetic airwake (WOD 0 or 30; LEVEL seed_hover (default), unit_variance,
  unit_psd or a factor on the turbulence) or in an airwake file; the start is the trim in the local
  mean wind over the spot.
"""


def _check_range(name, value, lo, hi):
    if value is None:
        return
    if not (math.isfinite(value) and lo <= value <= hi):
        raise click.BadParameter(f"{value:g} is outside the allowed range [{lo:g}, {hi:g}]", param_hint=name)


def _parse_airwake(text):
    """``synthetic:WOD[:LEVEL]`` -> ("synthetic", wod, level) or a path -> ("file", path, None)."""
    if text.startswith("synthetic:"):
        parts = text.split(":")
        if not 2 <= len(parts) <= 3:
            raise click.BadParameter(f"{text!r} is not synthetic:WOD[:LEVEL]", param_hint="--airwake")
        try:
            wod = float(parts[1])
        except ValueError:
            raise click.BadParameter(f"{text!r}: WOD must be a number (0 or 30)", param_hint="--airwake") from None
        if wod not in (0.0, 30.0):
            raise click.BadParameter(f"{text!r}: the synthetic airwake is calibrated at WOD 0 and 30 deg",
                                     param_hint="--airwake")
        from ..airwake.level import parse_level
        from ..errors import ConfigurationError

        try:
            level = parse_level(parts[2], what="LEVEL") if len(parts) > 2 else "seed_hover"
        except ConfigurationError as exc:
            raise click.BadParameter(f"{text!r}: {exc}", param_hint="--airwake") from None
        return ("synthetic", wod, level)
    p = Path(text)
    if not p.is_file():
        raise click.BadParameter(f"airwake file not found: {text} (or give synthetic:WOD)", param_hint="--airwake")
    return ("file", p, None)


@click.command(epilog=EXAMPLES)
@click.option("--speed", type=float, default=None, help="Trim airspeed [kt] (0-200; default 0). Not with --airwake.")
@click.option("--altitude", type=float, default=0.0, show_default=True, help="Trim altitude [ft].")
@click.option("--input", "inputs", multiple=True, help="Pilot input KIND:AXIS:AMPLITUDE[:START[:DURATION]].")
@click.option("--t-final", type=float, default=10.0, show_default=True, help="Duration [s] (at most 3600).")
@click.option("--dt", type=float, default=0.01, show_default=True, help="RK4 step [s].")
@click.option("--gusts", default=None, help="Stochastic CG gusts table51:WOD[:SEED[:SCALE]].")
@click.option("--gust-noise", type=click.Choice(["unit_psd", "unit_variance"]), default="unit_psd", show_default=True,
              help="White-noise level of the gust filters: heliship's unit one-sided PSD or the seed's "
                   "variance-one samples (see models/airwake/README.md on the level).")
@click.option("--airwake", default=None, help="synthetic:WOD[:LEVEL] or an airwake NetCDF file (hover over spot 8).")
@click.option("--airwake-mode", type=click.Choice(["time-varying", "steady", "frozen"]), default="time-varying",
              show_default=True)
@click.option("--airwake-start", type=float, default=0.0, show_default=True, help="Airwake record time at t = 0 [s].")
@click.option("--seed", type=int, default=0, show_default=True, help="Seed of the synthetic airwake.")
@click.option("--sas", type=click.Choice(["none", "baseline", "baseline+fps", "genhel", "genhel+fps"]), default="none",
              show_default=True,
              help="SAS in the loop: the baseline limited-authority SAS (the seed's, 10 %), GENHEL's SAS "
                   "(models/uh60a/genhel_sas.toml, 10.5 %), either with the FPS "
                   "(attitude retention and heading hold through the trim actuators).")
@click.option("--compile/--no-compile", "compile_", default=False, show_default=True,
              help="Compile the step to C (cached on disk; the first build takes about a minute).")
@click.option("--plot/--no-plot", default=True, show_default=True, help="Also write a PNG beside the NetCDF file.")
@model_option
@click.option("-o", "--output", required=True, help="NetCDF file to write (.nc).")
def simulate(speed, altitude, inputs, t_final, dt, gusts, gust_noise, airwake, airwake_mode, airwake_start, seed,
             sas, compile_, plot, model, inflow, output):
    """Fly the nonlinear model from a trim with stick inputs, gusts, airwake and SAS in the loop."""
    from ..errors import HelishipError
    from ..simulation.gusts import parse_gusts
    from ..simulation.inputs import InputSum, parse_input

    src = model_source(model)
    out = check_output(output, (".nc",))
    png = out.with_suffix(".png") if plot else None
    if png is not None:
        check_output(png, (".png",))
    _check_range("--t-final", t_final, 1e-9, 3600.0)
    _check_range("--dt", dt, 1e-5, 0.1)
    _check_range("--altitude", altitude, -1000.0, 20000.0)
    _check_range("--airwake-start", airwake_start, 0.0, 1e5)
    if dt > t_final:
        raise click.BadParameter(f"{dt:g} s must not exceed --t-final ({t_final:g} s)", param_hint="--dt")
    if airwake is not None and speed not in (None, 0.0):
        raise click.BadParameter("with --airwake the aircraft hovers over spot 8; leave --speed out",
                                 param_hint="--speed")
    speed = 0.0 if speed is None else speed
    _check_range("--speed", speed, 0.0, 200.0)
    try:
        parsed = [parse_input(s) for s in inputs]
    except HelishipError as exc:
        raise click.BadParameter(str(exc), param_hint="--input") from None
    controls = InputSum(tuple(parsed)) if parsed else None
    try:
        gust_model = parse_gusts(gusts, noise=gust_noise) if gusts else None
    except HelishipError as exc:
        raise click.BadParameter(str(exc), param_hint="--gusts") from None
    wake_spec = _parse_airwake(airwake) if airwake else None

    def body():
        import heliship
        from ..simulation import AirwakeInLoop, ship_hover
        from ..simulation.wake import synthetic_airwake

        tell = (lambda msg: click.echo(msg, err=True))
        m = heliship.load_model(src, inflow=inflow)
        wake = None
        if wake_spec is not None:
            kind, a, level = wake_spec
            if kind == "synthetic":
                tell(f"generating the synthetic airwake (WOD {a:g} deg, level {level}) ...")
                field = synthetic_airwake(a, level=level, dt_s=dt, seed=seed,
                                          duration=max(40.0, min(t_final + airwake_start + 10.0, 300.0)))
            else:
                from ..airwake.field import AirwakeField

                field = AirwakeField.from_netcdf(a)
            wake = AirwakeInLoop(field, mode=airwake_mode, start_s=airwake_start)
            start = ship_hover(m, field=wake, wind="local")
        else:
            start = heliship.trim(m, speed, altitude_ft=altitude)
        from ..simulation import afcs

        ctl = afcs(sas)
        tell(f"simulating {t_final:g} s at dt {dt:g} s ...")
        error = None
        try:
            res = heliship.simulate(m, start, t_final, dt_s=dt, controls=controls, controller=ctl, gusts=gust_model,
                                    airwake=wake, compile=compile_, progress=t_final / dt > 5000)
        except heliship.SimulationError as exc:
            if exc.result is None or len(exc.result) < 2:
                raise
            res, error = exc.result, exc
        except heliship.ConfigurationError as exc:
            if str(exc).startswith("controls:"):  # an input beyond the stops of this trim: a usage error
                raise click.BadParameter(str(exc), param_hint="--input") from None
            raise
        with atomic_output(out) as tmp:
            res.to_netcdf(tmp)
        if png is not None:
            fig = res.plot(title=f"heliship simulate: {Path(out).name}", pilot=True)
            with atomic_output(png) as tmp:
                fig.savefig(tmp, dpi=110, format="png")
        rt = res.meta.get("real_time_factor", float("nan"))
        click.echo(f"{res!r}\nwrote {out}" + (f" and {png}" if png is not None else "") +
                   f" ({len(res)} samples, {rt:.1f}x real time)")
        if error is not None:
            raise error  # the partial run is written; the command still fails (exit 1)
        return 0

    return run(body)
