"""The ``softdrop`` command line: a thin layer over the Python API (:mod:`softdrop_cli.api`).

Each command parses its options, calls one API function and prints the record it returns
(``--json``: ``record.to_dict()``) or writes it. No physics here.

Exit codes: 0 success, 1 numerical failure (solver status not "ok", or the solver raised),
2 bad input (scene file, option values, output path). No traceback reaches the user. With
``--json`` every exit prints one JSON object on stdout (an error as ``status`` "bad_input" or
"failed" with its ``message``); the solver's numerical warnings are collected into the result,
never printed raw.
"""

from __future__ import annotations

import json
import math
import time
import warnings
from contextlib import contextmanager
from pathlib import Path
from typing import Any, Iterator, NoReturn, Optional

import typer

import softdrop_cli
from softdrop_cli import api
from softdrop_cli.config import ConfigError, Scene, validate_angle_deg
from softdrop_cli.io.paths import OutputPathError, check_output_path
from softdrop_cli.schema import STATE

EXIT_OK = 0
EXIT_FAILURE = 1
EXIT_BAD_INPUT = 2
VALIDATION_NOTE_POINTS = 20_000  # grids this big say "validating" before they are validated

app = typer.Typer(
    name="softdrop",
    help="A 2D droplet on a soft elastic layer graded in surface energy or stiffness: equilibrium angles, contact-angle asymmetry, threshold gradient, steady speed, parameter sweeps to HDF5 (docs/model.md).",
    pretty_exceptions_enable=False,
    add_completion=False,
    no_args_is_help=True,
)


# a --json command's JSON object for its error exits, until it has printed its result
_json_pending: dict[str, Any] | None = None


def _json_begin(as_json: bool, **base: Any) -> None:
    global _json_pending
    _json_pending = dict(base, softdrop_version=softdrop_cli.__version__) if as_json else None


def _json_printed() -> None:
    global _json_pending
    _json_pending = None


def _fail(message: str, code: int) -> NoReturn:
    global _json_pending
    lines = str(message).splitlines() or [""]
    if _json_pending is not None:  # --json: the error as the one JSON object on stdout
        record = dict(_json_pending, status="bad_input" if code == EXIT_BAD_INPUT else "failed",
                      message=lines[0], problems=lines, exit_code=code)
        _json_pending = None
        typer.echo(json.dumps(record, indent=2, allow_nan=False, default=str))
    for i, line in enumerate(lines):
        typer.echo(("softdrop: error: " if i == 0 else "  ") + line, err=True)
    raise typer.Exit(code)


def _exception_text(exc: BaseException) -> str:
    """``Type: message`` on one line; where it was raised when the exception has no message."""
    text = (str(exc).strip().splitlines() or [""])[0].strip()
    if text:
        return f"{type(exc).__name__}: {text}"
    import traceback

    frames = traceback.extract_tb(exc.__traceback__)
    where = (f"; raised at {Path(frames[-1].filename).name}:{frames[-1].lineno} in "
             f"{frames[-1].name}" if frames else "")
    return f"{type(exc).__name__} (no message{where})"


@contextmanager
def _collect_warnings() -> Iterator[list[str]]:
    """The solver's warnings (numpy overflow, ...) as distinct one-line texts, not on stderr."""
    seen: list[str] = []
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        yield seen
    for w in caught:
        text = f"{w.category.__name__}: {' '.join(str(w.message).split())}"
        if text not in seen:
            seen.append(text)


def _warn_lines(found: list[str]) -> None:
    if found:
        shown = "; ".join(found[:3]) + (f"; ... ({len(found)} kinds)" if len(found) > 3 else "")
        typer.echo(f"softdrop: warning: the solver raised numerical warnings: {shown}", err=True)


def _load(file: str) -> Scene:
    try:
        return api.load_scene(file)
    except ConfigError as exc:
        _fail(str(exc), EXIT_BAD_INPUT)


def _call_solver(fn, *args, **kwargs):
    """One call into the API; any exception is a numerical failure: one line, exit 1 (with
    --json the warnings it raised go into the error record). The record carries the warnings
    of a call that returns."""
    with _collect_warnings() as found:
        try:
            result = fn(*args, **kwargs)
        except Exception as exc:  # noqa: BLE001 - any solver crash is a numerical failure
            error = exc
        else:
            error = None
    if error is not None:
        if found and _json_pending is not None:
            _json_pending["warnings"] = list(found)
        _fail(f"solver failed: {_exception_text(error)}", EXIT_FAILURE)
    return result


def _version_callback(value: bool) -> None:
    if value:
        typer.echo(f"softdrop {softdrop_cli.__version__}")
        raise typer.Exit(EXIT_OK)


@app.callback()
def main(
    version: bool = typer.Option(False, "--version", callback=_version_callback, is_eager=True,
                                 help="Print the version and exit."),
) -> None:
    """A 2D droplet on a soft elastic layer graded in surface energy or stiffness: equilibrium angles, contact-angle asymmetry, threshold gradient, steady speed, parameter sweeps to HDF5 (docs/model.md)."""
    _json_printed()  # no JSON context left over from an earlier command (in-process callers)


@app.command()
def validate(file: str = typer.Argument(..., metavar="FILE", help="Scene file (TOML).")) -> None:
    """Check a scene file and print the resolved parameters (user units)."""
    scene = _load(file)
    typer.echo(f"{file}: ok")
    for line in scene.summary_lines():
        typer.echo("  " + line)


_ENERGY_HELP = ("The functional minimised, overriding the scene's \\[model] energy: paper "
                "(E_total [Edef]), free_energy (E_total - W, the work of the droplet's loads "
                "counted) or deformed_arc (the liquid arc on the deformed surface); "
                "docs/model.md 7.1.")


def _with_energy(sc: Scene, energy: Optional[str]) -> Scene:
    """The scene with ``--energy`` applied (checked like the file's ``model.energy``)."""
    if energy is None:
        return sc
    try:
        return sc.replace(energy=energy)
    except ConfigError as exc:
        _fail(f"--energy: {exc}", EXIT_BAD_INPUT)


def _report_table(record: Any) -> str:
    """The human-readable table of one state (the fields with an error estimate)."""
    from softdrop_cli.linear_theory import LINEAR_THEORY_OUTSIDE, LINEAR_THEORY_STRAINED

    file = record.scene.source_path
    values, errors = record.values(), record.errors()
    functional = {"free_energy": "the free energy E_total - W",
                  "deformed_arc": "E_el + E_solid + gamma L_def"}.get(record.energy_functional,
                                                                       "E_total")
    what = (f"equilibrium (minimum of {functional})" if record.mode == "equilibrium"
            else "state at the given contact angles")
    lines = [f"{file}: {what}"]
    rows = [f for f in STATE if f.json and f.has_error]
    width = max(len(f.label or f.name) for f in rows)
    unit_width = max(len(f.unit) for f in rows)
    for f in rows:
        v, e = values[f.name], errors[f.name]
        shown = "n/a" if v is None else f"{v:.10g}"
        err = "" if e is None else f"  +- {e:.1e}"
        lines.append(f"  {f.label or f.name:<{width}}  {shown:>17} {f.unit:<{unit_width}}{err}".rstrip())
    state = record.raw
    lines.append(f"  {'status':<{width}}  {state.status}"
                 + (f": {state.message}" if state.message else ""))
    lt = record.linear_theory
    if lt["linear_theory"] is not None:
        lines.append(f"  {'linear theory':<{width}}  {lt['linear_theory']}: max(H/h, H/R) = "
                     f"{lt['linear_theory_ratio']:.3g} (valid up to "
                     f"{LINEAR_THEORY_STRAINED:g}, outside above {LINEAR_THEORY_OUTSIDE:g})")
    lines.append(f"  {'evaluations':<{width}}  {state.n_evaluations} in {record.wall_time_s:.3g} s")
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
    energy: Optional[str] = typer.Option(None, "--energy", metavar="paper|free_energy|deformed_arc",
                                         help=_ENERGY_HELP),
) -> None:
    """Static droplet: equilibrium contact angles, or energies at given angles."""
    mode = "equilibrium" if theta_left is None and theta_right is None else "evaluate"
    _json_begin(as_json, config_file=file, mode=mode, **STATE.empty(), linear_theory=None)
    # --- parse and check everything before any work
    if (theta_left is None) != (theta_right is None):
        _fail("--theta-left and --theta-right must be given together", EXIT_BAD_INPUT)
    sc = _with_energy(_load(file), energy)
    try:
        if theta_left is not None and theta_right is not None:
            validate_angle_deg(theta_left, "--theta-left")
            validate_angle_deg(theta_right, "--theta-right")
        sc.static_scene()  # raises ConfigError for what the kernel cannot take
        if out is not None:
            check_output_path(out, force, inputs=(file,))
    except (ConfigError, OutputPathError) as exc:
        _fail(str(exc), EXIT_BAD_INPUT)

    # --- one call into the API
    if mode == "equilibrium":
        record = _call_solver(api.equilibrium, sc)
    else:
        record = _call_solver(api.evaluate, sc, theta_left, theta_right)

    # --- print, then write
    try:
        text = (json.dumps(record.to_dict(), indent=2, allow_nan=False) if as_json
                else _report_table(record))
    except Exception as exc:  # noqa: BLE001 - a malformed result record
        _fail(f"cannot report the solver's result: {_exception_text(exc)}", EXIT_FAILURE)
    typer.echo(text)
    _json_printed()
    if not as_json:
        _warn_lines(record.warnings)
    if record.status != "ok":
        note = f"; {out} not written" if out is not None else ""
        _fail(f"solver status {record.status!r}: {record.raw.message}{note}", EXIT_FAILURE)
    if out is not None:
        try:
            record.save(out, force=force)
        except OutputPathError as exc:
            _fail(str(exc), EXIT_BAD_INPUT)
        except Exception as exc:  # noqa: BLE001 - disk full, bad profile arrays, ...
            _fail(f"cannot write {out}: {_exception_text(exc)}", EXIT_FAILURE)
        if not as_json:
            typer.echo(f"wrote {out}")


# --------------------------------------------------------------------------------------------
# gradients and motion
# --------------------------------------------------------------------------------------------


def _graded(file: str, energy: Optional[str] = None) -> Scene:
    sc = _with_energy(_load(file), energy)
    try:
        api.require_gradient(sc)
    except ConfigError as exc:
        _fail(str(exc), EXIT_BAD_INPUT)
    return sc


def _emit(record: Any, as_json: bool, lines: list[str]) -> None:
    payload = record.to_dict()
    typer.echo(json.dumps(payload, indent=2, allow_nan=False) if as_json else "\n".join(lines))
    _json_printed()
    if not as_json:
        _warn_lines(record.warnings)


def _parse_range(text: str) -> list[float]:
    try:
        start, stop, num = text.split(":")
        start_f, stop_f, n = float(start), float(stop), int(num)
    except ValueError:
        _fail(f"--relative-variation {text!r}: expected START:STOP:NUM, e.g. 0:0.6:13", EXIT_BAD_INPUT)
    if n < 1 or not (math.isfinite(start_f) and math.isfinite(stop_f)):
        _fail(f"--relative-variation {text!r}: NUM must be >= 1 and START, STOP finite", EXIT_BAD_INPUT)
    if max(abs(start_f), abs(stop_f)) >= 1.0:
        _fail(f"--relative-variation {text!r}: |a|/mean must be < 1 (the property stays positive)",
              EXIT_BAD_INPUT)
    return [start_f + (stop_f - start_f) * i / max(n - 1, 1) for i in range(n)]


@app.command()
def threshold(
    file: str = typer.Argument(..., metavar="FILE", help="Scene file with a [gradient] section."),
    as_json: bool = typer.Option(False, "--json", help="Print one JSON object."),
    energy: Optional[str] = typer.Option(None, "--energy", metavar="paper|free_energy|deformed_arc",
                                         help=_ENERGY_HELP),
) -> None:
    """Threshold gradient: the smallest amplitude whose asymmetry reaches motion.threshold_deg."""
    _json_begin(as_json, config_file=file)
    sc = _graded(file, energy)
    rec = _call_solver(api.threshold, sc)
    out = rec.to_dict()
    lines = [f"{file}: threshold gradient ({out['property']}, |Delta theta| = {out['threshold_deg']} deg)",
             f"  status                    {rec.status}: {rec.message}"]
    if rec.status == "ok":
        e = out["error_estimate"]
        lines += [f"  amplitude                 {out['threshold_amplitude']:.7g} {out['threshold_amplitude_unit']}"
                  f"  +- {e['threshold_amplitude']:.1e}",
                  f"  relative variation        {out['threshold_relative_variation']:.7g}",
                  f"  max slope                 {out['threshold_max_slope_per_um']:.7g} {out['threshold_slope_unit']}",
                  f"  Delta theta there         {out['delta_theta_at_threshold_deg']:+.7g} deg "
                  "(theta_r - theta_l; its sign is not the force's: see softdrop velocity)",
                  f"  equilibria                {rec.raw.n_solves} in {rec.wall_time_s:.3g} s"]
    _emit(rec, as_json, lines)
    if rec.status in ("failed", "unstable"):      # no threshold: as scene, a status not ok
        raise typer.Exit(EXIT_FAILURE)


@app.command()
def asymmetry(
    file: str = typer.Argument(..., metavar="FILE", help="Scene file with a [gradient] section."),
    relative_variation: str = typer.Option(..., "--relative-variation", metavar="START:STOP:NUM",
                                           help="|a|/mean values (signed), e.g. 0:0.6:13."),
    as_json: bool = typer.Option(False, "--json", help="Print one JSON object."),
    energy: Optional[str] = typer.Option(None, "--energy", metavar="paper|free_energy|deformed_arc",
                                         help=_ENERGY_HELP),
) -> None:
    """Contact-angle asymmetry Delta theta against the relative variation |a|/mean."""
    _json_begin(as_json, config_file=file)
    sc = _graded(file, energy)
    rels = _parse_range(relative_variation)
    rec = _call_solver(api.asymmetry, sc, rels)
    rows = [p.to_dict() for p in rec.points]
    nan = float("nan")
    lines = [f"{file}: Delta theta against |a|/mean ({rec.graded_property})",
             "  |a|/mean   Delta theta [deg]      +-   status"]
    lines += [f"  {r['relative_variation']:8.4f}   {r['delta_theta_deg'] if r['delta_theta_deg'] is not None else nan:16.8f}"
              f"   {r['delta_theta_error_deg'] if r['delta_theta_error_deg'] is not None else nan:.1e}   {r['status']}" for r in rows]
    _emit(rec, as_json, lines)
    if any(r["status"] != "ok" for r in rows):
        raise typer.Exit(EXIT_FAILURE)


_STATIC_CACHE_HELP = ("Directory of resting states (static equilibrium + driving force, which "
                      "do not depend on t_v, n, the dissipation or the threshold): read when it "
                      "holds the scene's, written when not; keyed by the scene, tolerance, model "
                      "and the solver's source.")


def _check_static_cache_option(directory: str) -> None:
    from softdrop_cli.sweep.runner import SweepInputError, check_static_cache

    try:
        check_static_cache(directory)
    except SweepInputError as exc:
        _fail(str(exc), EXIT_BAD_INPUT)


@app.command()
def velocity(
    file: str = typer.Argument(..., metavar="FILE", help="Scene file with a [gradient] section."),
    as_json: bool = typer.Option(False, "--json", help="Print one JSON object."),
    energy: Optional[str] = typer.Option(None, "--energy", metavar="paper|free_energy|deformed_arc",
                                         help=_ENERGY_HELP),
    static_cache: Optional[str] = typer.Option(None, "--static-cache", metavar="DIR",
                                               help=_STATIC_CACHE_HELP),
) -> None:
    """Steady droplet speed on the viscoelastic layer, or its pinned / no_root status."""
    _json_begin(as_json, config_file=file)
    sc = _graded(file, energy)
    if static_cache is not None:
        _check_static_cache_option(static_cache)
    rec = _call_solver(api.velocity, sc, static_cache=static_cache)
    out = rec.to_dict()
    res = rec.raw
    lines = [f"{file}: droplet velocity ({res.dissipation_convention} dissipation)",
             f"  status                    {res.status}: {out['message']}"]
    if res.status == "moving":
        e = out["error_estimate"]
        lines += [f"  velocity                  {out['velocity_um_s']:.7g} um/s  +- {e['velocity_um_s']:.1e}"
                  f"  (direction {res.direction:+d} along x)",
                  f"  energy release rate       {out['energy_release_rate_W_m']:.7g} W/m",
                  f"  dissipation               {out['dissipation_W_m']:.7g} W/m"]
    if out["delta_theta_deg"] is not None:
        lines.append(f"  delta theta               {out['delta_theta_deg']:.7g} deg")
    model_line = f"  gradient model            {out['gradient_model_used']}"
    model_v = (out.get("model_error_estimate") or {}).get("velocity_um_s")
    if out["gradient_model_used"] == "first_order" and model_v is not None:
        model_line += f" (modelling error of the speed {model_v:.1e} um/s, included above)"
    lines.append(model_line)
    _emit(rec, as_json, lines)
    if res.status in ("failed", "unstable"):      # no speed: as scene, a status that is not ok
        raise typer.Exit(EXIT_FAILURE)


# --------------------------------------------------------------------------------------------
# sweeps
# --------------------------------------------------------------------------------------------


@app.command()
def sweep(
    grid_file: str = typer.Argument(..., metavar="GRID.toml", help="Grid file (TOML)."),
    out: str = typer.Option(..., "--out", metavar="RESULTS.h5", help="HDF5 output file."),
    workers: int = typer.Option(2, "--workers", metavar="N", help="Worker processes (loky) or "
                                "LocalCluster workers (dask)."),
    backend: str = typer.Option("loky", "--backend", metavar="loky|dask",
                                help="Execution backend."),
    scheduler: Optional[str] = typer.Option(
        None, "--scheduler", metavar="ADDRESS",
        help="dask scheduler address (with --backend dask); without it a LocalCluster on "
             "127.0.0.1 is started."),
    scheduler_timeout: float = typer.Option(
        10.0, "--scheduler-timeout", metavar="S",
        help="Seconds to connect to the --scheduler, get its answer and find a worker."),
    resume: bool = typer.Option(False, "--resume", help="Continue the sweep recorded in the "
                                "journal next to --out; nothing finished is computed again."),
    force: bool = typer.Option(False, "--force", help="Discard an existing output and journal."),
    retry_failed: bool = typer.Option(
        False, "--retry-failed", help="With --resume: compute the points recorded as failed or "
        "not_converged again (e.g. after a solver fix); the newest record counts."),
    journal: Optional[str] = typer.Option(
        None, "--journal", metavar="FILE",
        help="With --resume: the journal to continue from (default: RESULTS.h5.journal); with "
             "another --out its records are copied to the new output's journal."),
    fail_fast: bool = typer.Option(False, "--fail-fast", help="Stop at the first failed point."),
    max_points: Optional[int] = typer.Option(
        None, "--max-points", metavar="N",
        help="Refuse grids with more points (default: sweep.max_points of the grid file, else 100000)."),
    checkpoint_every: float = typer.Option(
        60.0, "--checkpoint-every", metavar="S",
        help="Also write the HDF5 file every S seconds while running (0: after every point)."),
    progress_every: float = typer.Option(10.0, "--progress-every", metavar="S", hidden=True,
                                         help="Seconds between plain progress lines."),
    energy: Optional[str] = typer.Option(
        None, "--energy", metavar="paper|free_energy|deformed_arc",
        help=_ENERGY_HELP.replace("the scene's", "the grid's") + " Recorded in the output "
             "(attribute energy_functional); a journal of another functional does not resume."),
    static_cache: Optional[str] = typer.Option(
        None, "--static-cache", metavar="DIR",
        help=_STATIC_CACHE_HELP + " Velocity grids only; shared by workers and sweeps."),
) -> None:
    """Run a parameter grid (all points validated first) and write the results to HDF5."""
    import signal

    from softdrop_cli.sweep.grid import check_energy_option, load_grid
    from softdrop_cli.sweep.progress import format_duration, make_progress
    from softdrop_cli.sweep.runner import (
        BACKENDS,
        SweepError,
        SweepInputError,
        SweepWriteError,
        check_scheduler_address,
        check_sweep_output,
        run_sweep,
    )

    # --- options, grid and output path: everything checked before any work
    problems = []
    if workers < 1:
        problems.append(f"--workers {workers}: must be >= 1")
    if backend not in BACKENDS:
        problems.append(f"--backend {backend}: must be one of {', '.join(BACKENDS)}")
    if scheduler is not None and backend != "dask":
        problems.append("--scheduler needs --backend dask")
    elif scheduler is not None:
        try:
            check_scheduler_address(scheduler)
        except SweepInputError as exc:
            problems.append(str(exc))
    if not (scheduler_timeout > 0 and math.isfinite(scheduler_timeout)):
        problems.append(f"--scheduler-timeout {scheduler_timeout:g}: must be > 0 (seconds)")
    if journal is not None and not resume:
        problems.append("--journal needs --resume (it names the journal to continue from)")
    if max_points is not None and max_points < 1:
        problems.append(f"--max-points {max_points}: must be >= 1")
    if not checkpoint_every >= 0:
        problems.append(f"--checkpoint-every {checkpoint_every}: must be >= 0")
    if retry_failed and not resume:
        problems.append("--retry-failed needs --resume (it re-runs failed points of the journal)")
    if energy is not None:
        try:
            check_energy_option(energy)
        except ConfigError as exc:
            problems.append(str(exc))
    if problems:
        _fail("\n".join(problems), EXIT_BAD_INPUT)
    validating = {"last": time.perf_counter(), "shown": False}

    def validation_progress(done: int, total: int) -> None:
        """Big grids take a while to validate point by point: say so at once, then every
        --progress-every seconds."""
        now = time.perf_counter()
        if done == 0 and total >= VALIDATION_NOTE_POINTS:
            typer.echo(f"{grid_file}: {total} points; validating every point before any work",
                       err=True)
            validating.update(last=now, shown=True)
        elif validating["shown"] and now - validating["last"] >= progress_every:
            typer.echo(f"{grid_file}: validated {done}/{total} points", err=True)
            validating["last"] = now

    try:
        check_sweep_output(out, resume=resume, force=force, inputs=[grid_file],
                           journal_from=journal)
        grid = load_grid(grid_file, max_points=max_points, progress=validation_progress,
                         energy=energy)
    except (ConfigError, SweepInputError) as exc:
        _fail(str(exc), EXIT_BAD_INPUT)
    typer.echo(f'{grid_file}: sweep "{grid.name}" (kind {grid.kind}): {grid.describe()}'
               + (f"; energy functional {grid.energy_functional}"
                  + (" (--energy)" if grid.energy_option else "")
                  if grid.energy_functional != "paper" or grid.energy_option else ""))

    def _terminate(signum: int, frame: Any) -> None:
        raise KeyboardInterrupt

    previous = signal.signal(signal.SIGTERM, _terminate)
    try:
        report = run_sweep(grid, out, workers=workers, backend=backend, scheduler=scheduler,
                           resume=resume, force=force, fail_fast=fail_fast,
                           checkpoint_s=checkpoint_every, retry_failed=retry_failed,
                           progress=make_progress(interval_s=progress_every),
                           scheduler_timeout=scheduler_timeout, journal_from=journal,
                           static_cache=static_cache)
    except SweepInputError as exc:
        _fail(str(exc), EXIT_BAD_INPUT)
    except KeyboardInterrupt:
        _fail(f"interrupted; the finished points are in {out}.journal and {out} (partial); "
              "continue with --resume", 130)
    except SweepWriteError as exc:
        _fail(str(exc), EXIT_FAILURE)
    except SweepError as exc:
        _fail(f"{exc}; the finished points are in {out}.journal, continue with --resume",
              EXIT_FAILURE)
    except Exception as exc:  # noqa: BLE001 - HDF5 errors, ...
        _fail(f"sweep failed: {_exception_text(exc)}; the finished points are in "
              f"{out}.journal, continue with --resume", EXIT_FAILURE)
    finally:
        signal.signal(signal.SIGTERM, previous)

    counts = ", ".join(f"{n} {name}" for name, n in report.counts.items() if n)
    done = report.n_points - report.counts.get("pending", 0)
    typer.echo(f"{done}/{report.n_points} points: {counts}; computed {report.n_computed} in "
               f"{format_duration(report.wall_time_s)}"
               + (f" ({report.n_resumed} from the journal)" if report.n_resumed else ""))
    typer.echo(f"wrote {report.out} (journal {report.journal.name})")
    if report.stopped_early:
        _fail("stopped at the first failed point (--fail-fast); fix it, then continue with "
              "--resume or start over with --force", EXIT_FAILURE)
    if report.n_failed:
        _fail(f"{report.n_failed} point(s) failed; see softdrop show {report.out}", EXIT_FAILURE)


@app.command()
def show(
    file: str = typer.Argument(..., metavar="RESULTS.h5", help="Sweep file."),
    as_json: bool = typer.Option(False, "--json", help="Print one JSON object."),
) -> None:
    """Summary of a sweep file: grid, statuses, timing, provenance."""
    from pathlib import Path

    from softdrop_cli.sweep.progress import format_duration
    from softdrop_cli.io.sweep_file import read_summary

    if not Path(file).is_file():
        _fail(f"{file}: no such file", EXIT_BAD_INPUT)
    try:
        summary = read_summary(file)
    except (OSError, ValueError, KeyError) as exc:
        _fail(f"{file}: cannot read as a softdrop sweep file: {exc}", EXIT_BAD_INPUT)
    if as_json:
        typer.echo(json.dumps(_nan_to_none(summary), indent=2, default=str, allow_nan=False))
        return
    a, t = summary["attrs"], summary["timing"]
    pending = summary["status_counts"].get("pending", 0)
    state = "complete" if not pending else f"INCOMPLETE ({pending} of {a['n_points']} pending)"
    lines = [f'{file}: sweep "{a["sweep_name"]}" (kind {a["sweep_kind"]}), {state}']
    shape = " x ".join(str(ax["size"]) for ax in summary["axes"]) or "no axes"
    lines.append(f"  grid      {a['grid_file']}: {shape} = {a['n_points']} points, "
                 f"hash {str(a['grid_hash'])[:12]}")
    if a.get("energy_functional"):           # files written before it existed: the paper's
        lines.append(f"  energy    {a['energy_functional']}"
                     + (" (softdrop sweep --energy)" if a.get("energy_option") else
                        " ([model] energy of the grid)"))
    for ax in summary["axes"]:
        unit = "" if ax["units"] == "1" else f" {ax['units']}"
        lines.append(f"  axis      {ax['name']:<22} {ax['size']:>4} values in "
                     f"[{ax['min']:g}, {ax['max']:g}]{unit}  ({ax['key']})")
    counts = ", ".join(f"{n} {name}" for name, n in summary["status_counts"].items() if n)
    lines.append(f"  status    {counts}")
    per = (f"per point mean {format_duration(t['point_wall_time_mean_s'])}, median "
           f"{format_duration(t['point_wall_time_median_s'])}, max "
           f"{format_duration(t['point_wall_time_max_s'])}" if t["points_timed"] else "no points timed")
    lines.append(f"  timing    {format_duration(t['sweep_wall_time_s'])} wall, {a['workers']} "
                 f"{a['backend']} workers; {per}; "
                 f"{format_duration(t['point_wall_time_total_s'])} in all points")
    lines.append(f"  run       started {a['started_utc']}, finished {a['finished_utc'] or '-'}, "
                 f"host {a['host']}")
    lines.append(f"  software  softdrop {a['softdrop_version']}, numpy {a['numpy_version']}, "
                 f"scipy {a['scipy_version']}, h5py {a['h5py_version']} (HDF5 "
                 f"{a['hdf5_version']}), pyfftw {a['pyfftw_version']} (FFTW {a['fftw_version']})")
    lines.append(f"  fft       {a['fft_backend']}, effort {a['fft_effort']}, "
                 f"threads {a['fft_threads']}")
    names = summary["datasets"]
    results = [n for n in names if n not in ("status", "message", "wall_time_s")
               and not n.endswith("_error")]
    with_error = sum(1 for n in names if n.endswith("_error"))
    lines.append(f"  results   {', '.join(results)}"
                 + (f" ({with_error} with <name>_error)" if with_error else ""))
    if summary["failures"]:
        lines.append(f"  failed points ({summary['n_failures']}"
                     + (f", first {len(summary['failures'])}" if summary["n_failures"] >
                        len(summary["failures"]) else "") + "):")
        for f in summary["failures"]:
            where = ", ".join(f"{k} = {v:g}" for k, v in f["point"].items())
            lines.append(f"    #{f['index']} ({where}): {f['status']}: {f['message']}")
    typer.echo("\n".join(lines))


# --------------------------------------------------------------------------------------------
# figures and the reproduction report (read HDF5 only)
# --------------------------------------------------------------------------------------------


def _inventory(files: list[str]) -> Any:
    from pathlib import Path

    from softdrop_cli.figdata import load

    missing = [f for f in files if not Path(f).is_file()]
    if missing:
        _fail("\n".join(f"{f}: no such file" for f in missing), EXIT_BAD_INPUT)
    inv = load(files)
    for problem in inv.problems:
        typer.echo(f"softdrop: warning: {problem}", err=True)
    if not (inv.sweeps or inv.scenes or inv.benches):
        _fail("none of the files is a softdrop sweep, scene or bench file", EXIT_BAD_INPUT)
    return inv


@app.command()
def figures(
    files: list[str] = typer.Argument(..., metavar="RESULTS.h5 ...",
                                      help="Sweep, scene (--out) and bench (--out) HDF5 files."),
    out: str = typer.Option("figures", "--out", metavar="DIR", help="Output directory."),
    only: Optional[list[str]] = typer.Option(None, "--only", metavar="NAME",
                                             help="Only this figure (repeatable): dalpha, "
                                                  "velplots, ridge, work_precision."),
    formats: str = typer.Option("png,pdf", "--formats", metavar="EXT,...",
                                help="File formats (matplotlib), comma-separated."),
    energy: str = typer.Option("paper", "--energy", metavar="paper|free_energy|deformed_arc",
                               help="Draw the sweeps of this functional (\\[model] energy; "
                                    "default the paper's); another functional's figures are "
                                    "written as NAME_<functional>.png."),
) -> None:
    """The paper's figures (PNG and PDF) from result files; no recomputation."""
    from pathlib import Path

    from softdrop_cli.figures import FIGURES, render_all

    bad = [n for n in (only or []) if n not in FIGURES]
    exts = tuple(e.strip().lower() for e in formats.split(",") if e.strip())
    if bad:
        _fail(f"--only {', '.join(bad)}: must be one of {', '.join(FIGURES)}", EXIT_BAD_INPUT)
    if not exts or any(e not in ("png", "pdf", "svg") for e in exts):
        _fail(f"--formats {formats}: allowed png, pdf, svg", EXIT_BAD_INPUT)
    from softdrop_cli.sweep.grid import check_energy_option

    try:
        check_energy_option(energy)
    except ConfigError as exc:
        _fail(str(exc), EXIT_BAD_INPUT)
    inv = _inventory(files)
    try:
        Path(out).mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        _fail(f"--out {out}: cannot create the directory ({exc})", EXIT_BAD_INPUT)
    try:
        results = render_all(inv, Path(out), list(only) if only else None, exts, energy)
    except Exception as exc:  # noqa: BLE001 - a plotting bug must not print a traceback
        _fail(f"figures failed: {type(exc).__name__}: {exc}".splitlines()[0], EXIT_FAILURE)
    for r in results:
        typer.echo(f"wrote {', '.join(str(p) for p in r.paths)}")
        for note in r.notes:
            typer.echo(f"  note: {note}")


@app.command()
def report(
    files: list[str] = typer.Argument(..., metavar="RESULTS.h5 ...",
                                      help="The result files of make figures."),
    out: str = typer.Option("figures/REPORT.md", "--out", metavar="FILE.md",
                            help="Markdown report (figures are linked relative to it)."),
) -> None:
    """Reproduction report: the paper's claims with our numbers, error estimates and verdicts."""
    from pathlib import Path

    from softdrop_cli.figures import FIGURES
    from softdrop_cli.report import claims, write_report

    target = Path(out)
    if target.is_dir():
        _fail(f"--out {out}: is a directory; give a file name such as {target / 'REPORT.md'}",
              EXIT_BAD_INPUT)
    try:
        check_output_path(target, force=True, inputs=tuple(files))
    except OutputPathError as exc:
        _fail(f"--out {exc}", EXIT_BAD_INPUT)
    inv = _inventory(files)
    shown = [n for n in FIGURES if (target.parent / f"{n}.png").is_file()]
    try:
        write_report(inv, target, shown)
        rows = claims(inv)
    except Exception as exc:  # noqa: BLE001
        _fail(f"report failed: {type(exc).__name__}: {exc}".splitlines()[0], EXIT_FAILURE)
    width = max(len(r.key) for r in rows)
    for r in rows:
        typer.echo(f"  {r.key:<{width}}  {r.verdict:<13}  {r.ours}")
    typer.echo(f"wrote {target}")


def _nan_to_none(obj: Any) -> Any:
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    if isinstance(obj, dict):
        return {k: _nan_to_none(v) for k, v in obj.items()}
    if isinstance(obj, list):
        return [_nan_to_none(v) for v in obj]
    return obj


if __name__ == "__main__":  # pragma: no cover
    app()
