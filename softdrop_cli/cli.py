"""The ``softdrop`` command line: parse, call one function, print or write. No physics here.

Exit codes: 0 success, 1 numerical failure (solver status not "ok", or the solver raised),
2 bad input (scene file, option values, output path). No traceback reaches the user.
"""

from __future__ import annotations

import json
import math
import time
from typing import Any, NoReturn, Optional

import typer

import softdrop_cli
from softdrop_cli.config import ConfigError, Scene, load_scene, validate_angle_deg
from softdrop_cli.store import (
    RESULT_FIELDS,
    OutputPathError,
    check_output_path,
    state_to_user,
    write_scene_file,
)

EXIT_OK = 0
EXIT_FAILURE = 1
EXIT_BAD_INPUT = 2

app = typer.Typer(
    name="softdrop",
    help="Droplets on soft elastic layers: statics of a 2D droplet (MODEL.md).",
    pretty_exceptions_enable=False,
    add_completion=False,
    no_args_is_help=True,
)


def _fail(message: str, code: int) -> NoReturn:
    for i, line in enumerate(str(message).splitlines() or [""]):
        typer.echo(("softdrop: error: " if i == 0 else "  ") + line, err=True)
    raise typer.Exit(code)


def _load(file: str) -> Scene:
    try:
        return load_scene(file)
    except ConfigError as exc:
        _fail(str(exc), EXIT_BAD_INPUT)


def _version_callback(value: bool) -> None:
    if value:
        typer.echo(f"softdrop {softdrop_cli.__version__}")
        raise typer.Exit(EXIT_OK)


@app.callback()
def main(
    version: bool = typer.Option(False, "--version", callback=_version_callback, is_eager=True,
                                 help="Print the version and exit."),
) -> None:
    """Droplets on soft elastic layers: statics of a 2D droplet (MODEL.md)."""


@app.command()
def validate(file: str = typer.Argument(..., metavar="FILE", help="Scene file (TOML).")) -> None:
    """Check a scene file and print the resolved parameters (user units)."""
    scene = _load(file)
    typer.echo(f"{file}: ok")
    for line in scene.summary_lines():
        typer.echo("  " + line)


def _statics() -> Any:
    """The static solver (imported on use: ``validate`` does not need it)."""
    from softdrop_cli.physics import statics

    return statics


def _solve(scene: Scene, angles_rad: tuple[float, float] | None) -> Any:
    """One call into the physics kernel: equilibrium, or the state at given angles."""
    statics = _statics()
    kwargs = dict(tolerance=scene.numerics.tolerance, fft_options=scene.numerics.fft_options())
    if angles_rad is None:
        return statics.solve_equilibrium(scene.static_scene(), **kwargs)
    return statics.evaluate_state(scene.static_scene(), *angles_rad, **kwargs)


def _report_json(file: str, mode: str, state: Any, wall_time_s: float) -> str:
    values, errors = state_to_user(state)
    record: dict[str, Any] = {"config_file": file, "mode": mode}
    record.update(values)
    record["error_estimate"] = errors
    record.update(
        status=str(state.status),
        message=str(state.message),
        n_evaluations=int(state.n_evaluations),
        wall_time_s=wall_time_s,
        softdrop_version=softdrop_cli.__version__,
    )
    return json.dumps(record, indent=2, allow_nan=False)


def _report_table(file: str, mode: str, state: Any, wall_time_s: float) -> str:
    values, errors = state_to_user(state)
    what = ("equilibrium (minimum of E_total)" if mode == "equilibrium"
            else "state at the given contact angles")
    lines = [f"{file}: {what}"]
    width = max(len(f.name) for f in RESULT_FIELDS)
    unit_width = max(len(f.unit) for f in RESULT_FIELDS)
    for f in RESULT_FIELDS:
        v, e = values[f.user_key], errors[f.user_key]
        shown = "n/a" if v is None else f"{v:.10g}"
        err = "" if e is None else f"  +- {e:.1e}"
        lines.append(f"  {f.name:<{width}}  {shown:>17} {f.unit:<{unit_width}}{err}".rstrip())
    lines.append(f"  {'status':<{width}}  {state.status}"
                 + (f": {state.message}" if state.message else ""))
    lines.append(f"  {'evaluations':<{width}}  {state.n_evaluations} in {wall_time_s:.3g} s")
    return "\n".join(lines)


@app.command()
def scene(
    file: str = typer.Argument(..., metavar="FILE", help="Scene file (TOML)."),
    theta_left: Optional[float] = typer.Option(
        None, "--theta-left", metavar="DEG",
        help="Left contact angle in degrees, (0, 180); with --theta-right, evaluate this state "
             "instead of solving for the equilibrium."),
    theta_right: Optional[float] = typer.Option(
        None, "--theta-right", metavar="DEG", help="Right contact angle in degrees, (0, 180)."),
    as_json: bool = typer.Option(False, "--json", help="Print one JSON object."),
    out: Optional[str] = typer.Option(None, "--out", metavar="FILE.h5",
                                      help="Also write results and surface profile to HDF5."),
    force: bool = typer.Option(False, "--force", help="Overwrite the --out file if it exists."),
) -> None:
    """Static droplet: equilibrium contact angles, or energies at given angles."""
    # --- parse and check everything before any work
    if (theta_left is None) != (theta_right is None):
        _fail("--theta-left and --theta-right must be given together", EXIT_BAD_INPUT)
    sc = _load(file)
    angles_rad = None
    try:
        if theta_left is not None and theta_right is not None:
            angles_rad = (math.radians(validate_angle_deg(theta_left, "--theta-left")),
                          math.radians(validate_angle_deg(theta_right, "--theta-right")))
        sc.static_scene()  # raises ConfigError for what the kernel cannot take
        if out is not None:
            check_output_path(out, force)
    except (ConfigError, OutputPathError) as exc:
        _fail(str(exc), EXIT_BAD_INPUT)
    mode = "equilibrium" if angles_rad is None else "evaluate"

    # --- one call into the physics
    start = time.perf_counter()
    try:
        state = _solve(sc, angles_rad)
    except ImportError as exc:
        _fail(f"the static solver is not available ({exc})", EXIT_FAILURE)
    except Exception as exc:  # noqa: BLE001 - any solver crash is a numerical failure
        _fail(f"solver failed: {type(exc).__name__}: {exc}".splitlines()[0], EXIT_FAILURE)
    wall_time_s = time.perf_counter() - start

    # --- print, then write
    try:
        typer.echo(_report_json(file, mode, state, wall_time_s) if as_json
                   else _report_table(file, mode, state, wall_time_s))
    except Exception as exc:  # noqa: BLE001 - a malformed result record
        _fail(f"cannot report the solver's result: {type(exc).__name__}: {exc}", EXIT_FAILURE)
    if state.status != "ok":
        note = f"; {out} not written" if out is not None else ""
        _fail(f"solver status {state.status!r}: {state.message}{note}", EXIT_FAILURE)
    if out is not None:
        try:
            write_scene_file(out, state=state, scene=sc, mode=mode, wall_time_s=wall_time_s,
                             force=force)
        except OutputPathError as exc:
            _fail(str(exc), EXIT_BAD_INPUT)
        except Exception as exc:  # noqa: BLE001 - disk full, bad profile arrays, ...
            _fail(f"cannot write {out}: {type(exc).__name__}: {exc}", EXIT_FAILURE)
        if not as_json:
            typer.echo(f"wrote {out}")


if __name__ == "__main__":  # pragma: no cover
    app()
