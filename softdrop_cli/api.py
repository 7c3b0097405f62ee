"""The Python API: load or build a scene, solve it, read sweeps. ``import softdrop_cli as sd``.

Every function takes a validated :class:`~softdrop_cli.config.Scene` (SI records inside, user
units at the door) and returns a record of :mod:`softdrop_cli.records` whose ``to_dict()`` is
the JSON the command line prints: the ``softdrop`` commands are a thin layer over these
functions.

=====================================  ======================================================
``sd.load_scene(path)``                a scene file -> :class:`Scene`
``sd.Scene(thickness_um=50, ...)``     a scene built in Python (user units, same validation)
``sd.paper_scene(**changes)``          the paper's default scene (configs/default.toml)
``sd.equilibrium(scene)``              the equilibrium contact angles and energies
``sd.evaluate(scene, tl, tr)``         the state at prescribed contact angles
``sd.asymmetry(scene, rvs)``           Delta theta against a / mean
``sd.threshold(scene)``                the threshold gradient
``sd.velocity(scene)``                 the steady speed on the viscoelastic layer
``sd.run_sweep(grid, out)``            a parameter grid to HDF5 (``softdrop sweep``)
``sd.open_sweep(path)``                a sweep file as an ``xarray.Dataset``
=====================================  ======================================================

The solver's numerical warnings (numpy overflow, ...) are collected into ``record.warnings``,
not printed; exceptions of the solver propagate (the CLI reports them as exit 1).
"""

from __future__ import annotations

import dataclasses
import math
import os
import time
import warnings as _warnings
from contextlib import contextmanager
from typing import Any, Iterable, Iterator

from softdrop_cli import config
from softdrop_cli.config import ConfigError, Gradient, Numerics, Scene
from softdrop_cli.schema import GRADED_PROPERTIES
from softdrop_cli.records import (AsymmetryPoint, AsymmetryRecord, StateRecord, ThresholdRecord,
                                  VelocityRecord)

__all__ = ["load_scene", "paper_scene", "equilibrium", "evaluate", "asymmetry",
           "asymmetry_point", "threshold", "velocity", "run_sweep", "load_grid", "open_sweep",
           "require_gradient"]


def _statics() -> Any:
    """The static solver module (imported on use: ``validate`` does not need it; tests may
    stand it in)."""
    from softdrop_cli.physics import statics

    return statics


def _load_libraries(scene: Scene) -> None:
    """Load what a solve loads once per process, before a call's clock starts (as the
    solver's modules): the FFT library (pyFFTW's import, 7-22 ms) and the BLAS thread
    controller (its scan of the loaded libraries, 5-17 ms).  Together a fifth to a third of
    a uniform equilibrium's first call in a new process (0.064 s -> 0.050 s at tolerance
    1e-6); ``wall_time_s`` then times the solve, as for every later call of the process."""
    from softdrop_cli.numerics import fft, krylov

    fft.load_library(scene.numerics.fft_backend)
    krylov.blas_controller()


@contextmanager
def _collecting() -> Iterator[list[str]]:
    """The solver's warnings as distinct one-line texts ``Category: message``. If the block
    raises, they are issued again, so the caller still sees them."""
    seen: list[str] = []
    error: BaseException | None = None
    with _warnings.catch_warnings(record=True) as caught:
        _warnings.simplefilter("always")
        try:
            yield seen
        except BaseException as exc:  # noqa: BLE001 - re-raised below, after the warnings
            error = exc
        for w in caught:
            text = f"{w.category.__name__}: {' '.join(str(w.message).split())}"
            if text not in seen:
                seen.append(text)
    if error is not None:
        for w in caught:
            _warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
        raise error


def _with_numerics(scene: Scene, numerics: Numerics | None, energy: str | None = None) -> Scene:
    if not isinstance(scene, Scene):
        raise TypeError(f"expected a softdrop_cli.Scene, got {type(scene).__name__} (build one "
                        "with sd.Scene(...) or sd.load_scene(path))")
    if energy is not None and energy != scene.model.energy:
        scene = scene.replace(energy=energy)          # validated: ConfigError naming model.energy
    if numerics is None:
        return scene
    if not isinstance(numerics, Numerics):
        raise TypeError(f"numerics must be a softdrop_cli.Numerics, not {type(numerics).__name__}")
    return dataclasses.replace(scene, numerics=numerics)


def require_gradient(scene: Scene, what: str = "this command") -> None:
    """Raise ``ConfigError`` unless the scene has a graded property (``what`` names the caller
    in the message)."""
    scene.static_scene()
    if scene.gradient.property == "none":
        raise ConfigError(f"{scene.source_path}: {what} needs a [gradient] section with property "
                          '= "surface_energy" or "shear_modulus"')


# --------------------------------------------------------------------------------------------
# scenes
# --------------------------------------------------------------------------------------------


def load_scene(path: str | os.PathLike) -> Scene:
    """Read and validate a scene file.

    Parameters
    ----------
    path : str or path-like
        A TOML scene file (keys in user units: um, kPa, mN/m, s, deg).

    Returns
    -------
    Scene
        The validated scene; its records hold SI values.

    Raises
    ------
    ConfigError
        Naming the file, the line, the key and what is allowed.
    """
    return config.load_scene(path)


#: The paper's scene (configs/default.toml): h = 50 um, G = 1 kPa, gamma_s = 40 mN/m,
#: A = 600 pi um^2, gamma = 64 mN/m, t_v = 0.03 s, n = 2/3, threshold 1.8 deg.
PAPER_VALUES: dict[str, Any] = {
    "thickness_um": 50.0, "shear_modulus_kPa": 1.0, "surface_energy_mN_m": 40.0,
    "surface_stiffness_k2": 1.0, "area_um2": 600 * math.pi, "surface_tension_mN_m": 64.0,
    "relaxation_time_s": 0.03, "exponent": 2.0 / 3.0, "threshold_deg": 1.8,
}


def paper_scene(**changes: Any) -> Scene:
    """The paper's default scene, uniform unless a gradient is given.

    Parameters
    ----------
    **changes
        Keywords of :class:`Scene` (user units), e.g. ``tolerance=1e-4``,
        ``gradient=sd.Gradient("surface_energy", relative_variation=0.1)``.

    Returns
    -------
    Scene
        h = 50 um, G = 1 kPa, gamma_s = 40 mN/m, k^2 = 1, A = 600 pi um^2, gamma = 64 mN/m,
        t_v = 0.03 s, n = 2/3, threshold 1.8 deg, tolerance 1e-8 (configs/default.toml), with
        ``changes`` applied; named "<paper_scene>".
    """
    changes.setdefault("source_path", "<paper_scene>")
    return Scene(**{**PAPER_VALUES, **changes})


# --------------------------------------------------------------------------------------------
# statics
# --------------------------------------------------------------------------------------------


def equilibrium(scene: Scene, *, numerics: Numerics | None = None,
                start: StateRecord | None = None, energy: str | None = None) -> StateRecord:
    """The contact angles that minimise the total energy, and the state there.

    Parameters
    ----------
    scene : Scene
        The scene; uniform or graded (``numerics.gradient_model`` chooses the model).
    numerics : Numerics, optional
        Solver settings instead of ``scene.numerics``.
    start : StateRecord, optional
        A nearby state to start from (warm start: its angles and, for the first-order model,
        its Hessian), e.g. the previous point of a scan.
    energy : {"paper", "free_energy", "deformed_arc"}, optional
        The functional minimised instead of ``scene.model.energy``: the paper's E_total [Edef],
        the free energy F = E_total - W or E_el + E_solid + gamma L_def with the liquid arc on
        the deformed surface (docs/model.md 7.1).

    Returns
    -------
    StateRecord
        Angles [deg], contact half-width [um], pressure [Pa], energies [J/m], ridge heights
        [um], each with an absolute error estimate; ``status`` "ok", "failed" or
        "not_converged".
    """
    scene = _with_numerics(scene, numerics, energy)
    static = scene.static_scene()
    kwargs = scene.numerics.solver_options()
    if start is not None:
        kwargs.update(initial=(start.raw.theta_left_rad, start.raw.theta_right_rad),
                      hessian=getattr(start.raw, "_hessian", None))
    statics = _statics()          # loaded before the clock starts, as in the other calls
    _load_libraries(scene)
    t0 = time.perf_counter()
    with _collecting() as found:
        state = statics.solve_equilibrium(static, **kwargs)
    return StateRecord(state, scene, "equilibrium", time.perf_counter() - t0, found)


def evaluate(scene: Scene, theta_left_deg: float, theta_right_deg: float, *,
             numerics: Numerics | None = None, energy: str | None = None) -> StateRecord:
    """The energies and surface profile of a prescribed state, no minimising.

    Parameters
    ----------
    scene : Scene
    theta_left_deg, theta_right_deg : float
        Contact angles [deg], in (0, 180).
    numerics : Numerics, optional
    energy : {"paper", "free_energy", "deformed_arc"}, optional
        As :func:`equilibrium` (the record reports both E_total and W whichever is chosen).

    Returns
    -------
    StateRecord
        ``mode`` "evaluate".
    """
    scene = _with_numerics(scene, numerics, energy)
    angles = (math.radians(config.validate_angle_deg(theta_left_deg, "theta_left_deg")),
              math.radians(config.validate_angle_deg(theta_right_deg, "theta_right_deg")))
    static = scene.static_scene()
    statics = _statics()
    _load_libraries(scene)
    t0 = time.perf_counter()
    with _collecting() as found:
        state = statics.evaluate_state(static, *angles, **scene.numerics.solver_options())
    return StateRecord(state, scene, "evaluate", time.perf_counter() - t0, found)


def asymmetry_point(scene: Scene, *, numerics: Numerics | None = None) -> AsymmetryPoint:
    """Delta theta of the scene's own gradient amplitude (one point of a curve).

    Returns
    -------
    AsymmetryPoint
    """
    scene = _with_numerics(scene, numerics)
    require_gradient(scene, "an asymmetry")
    eq = equilibrium(scene)
    prop = scene.gradient.property
    mean = getattr(scene.substrate, GRADED_PROPERTIES[prop].si_attr)
    return AsymmetryPoint(eq.raw, scene, scene.gradient.amplitude_SI / mean,
                          scene.gradient.amplitude_SI, eq.warnings)


def asymmetry(scene: Scene, relative_variations: Iterable[float], *,
              numerics: Numerics | None = None, energy: str | None = None) -> AsymmetryRecord:
    """The contact-angle asymmetry Delta theta = theta_r - theta_l against a / mean.

    Parameters
    ----------
    scene : Scene
        A scene with a ``[gradient]``; its own amplitude is replaced by each value.
    relative_variations : iterable of float
        a / mean of the graded property (signed, |a|/mean < 1); solved in order, each
        warm-started from the previous.
    numerics : Numerics, optional

    Returns
    -------
    AsymmetryRecord
        ``points`` (one :class:`AsymmetryPoint` each: ``delta_theta_deg`` and its error,
        ``theta_left_deg``, ``theta_right_deg``), the curve's wall time.
    """
    from softdrop_cli.physics.asymmetry import asymmetry_curve

    scene = _with_numerics(scene, numerics, energy)
    require_gradient(scene, "an asymmetry curve")
    rels = [float(r) for r in relative_variations]
    bad = [r for r in rels if not (math.isfinite(r) and abs(r) < 1.0)]
    if bad:
        raise ConfigError(f"relative variation {bad[0]!r}: |a|/mean must be < 1 (the property "
                          "stays positive)")
    _load_libraries(scene)
    t0 = time.perf_counter()
    with _collecting() as found:
        pts = asymmetry_curve(scene.static_scene(), rels, **scene.numerics.solver_options())
    points = [AsymmetryPoint(p.state, scene, p.relative_variation, p.amplitude) for p in pts]
    return AsymmetryRecord(points, scene, time.perf_counter() - t0, found)


def threshold(scene: Scene, *, threshold_deg: float | None = None,
              numerics: Numerics | None = None, energy: str | None = None) -> ThresholdRecord:
    """The smallest gradient amplitude whose |Delta theta| reaches the motion threshold.

    Parameters
    ----------
    scene : Scene
        A scene with a ``[gradient]`` (its amplitude is ignored; the property is searched).
    threshold_deg : float, optional
        The threshold [deg] instead of ``scene.motion.threshold_deg``.
    numerics : Numerics, optional

    Returns
    -------
    ThresholdRecord
        ``threshold_amplitude`` [mN/m or kPa], ``threshold_relative_variation`` [1],
        ``threshold_max_slope_per_um`` [unit per um; 2a/(pi L) for arctan],
        ``delta_theta_at_threshold_deg``; ``status`` "ok", "no_threshold_in_range" or
        "failed".
    """
    from softdrop_cli.physics.asymmetry import threshold_gradient

    scene = _with_numerics(scene, numerics, energy)
    if threshold_deg is not None:
        scene = scene.replace(threshold_deg=threshold_deg)
    require_gradient(scene)
    _load_libraries(scene)
    with _collecting() as found:
        res = threshold_gradient(scene.static_scene(), scene.motion.threshold_deg,
                                 **scene.numerics.solver_options())
    return ThresholdRecord(res, scene, found)


def velocity(scene: Scene, *, numerics: Numerics | None = None,
             energy: str | None = None,
             static_cache: "str | os.PathLike | Any | None" = None) -> VelocityRecord:
    """The steady droplet speed on the power-law viscoelastic layer.

    Parameters
    ----------
    scene : Scene
        A scene with a ``[gradient]``; ``[viscoelastic]`` (t_v [s], n) and ``[motion]``
        (threshold [deg], dissipation convention) are used.
    numerics : Numerics, optional
        ``gradient_model`` chooses the model of the moving droplet and its static state
        ("auto" by default); a first-order result carries its ``model_error_estimate``.
    static_cache : str, path-like or softdrop_cli.io.static_cache.StaticCache, optional
        A directory of resting states (the static equilibrium and its driving force, which do
        not depend on t_v, n, the dissipation or the threshold): read when it holds this
        scene's, written when not (``softdrop velocity/sweep --static-cache``).

    Returns
    -------
    VelocityRecord
        ``velocity_um_s`` [um/s], ``energy_release_rate_W_m`` and ``dissipation_W_m`` [W/m],
        ``delta_theta_deg`` [deg], ``driving_force_N_m`` [N/m], ``direction``; ``status``
        "moving", "pinned", "no_root", "unstable" (no stable resting state) or "failed".
    """
    from softdrop_cli.physics.dynamics import droplet_velocity

    scene = _with_numerics(scene, numerics, energy)
    require_gradient(scene)
    n = scene.numerics
    _load_libraries(scene)
    with _collecting() as found:
        static = scene.static_scene()
        rest, cached = (_cached_resting_state(static_cache, static, n)
                        if static_cache is not None else (None, False))
        res = droplet_velocity(static,
                               relaxation_time_s=scene.viscoelastic.relaxation_time_s,
                               exponent=scene.viscoelastic.exponent,
                               threshold_deg=scene.motion.threshold_deg,
                               dissipation=scene.motion.dissipation, tolerance=n.tolerance,
                               fft_options=n.fft_options(), gradient_model=n.gradient_model,
                               rest=rest)
    if cached:
        res.message += "; static equilibrium and driving force read from the static cache"
    return VelocityRecord(res, scene, found)


def _cached_resting_state(cache: Any, static: Any, n: Numerics) -> Any:
    """(resting state, read from the cache?): the scene's resting state from ``cache`` (a
    directory or a StaticCache), computed and stored when missing; (None, False) when the
    model cannot be resolved (the velocity then reports why)."""
    from softdrop_cli.io.static_cache import StaticCache
    from softdrop_cli.physics.dynamics import resting_state
    from softdrop_cli.physics.statics import resolve_gradient_model

    store = cache if isinstance(cache, StaticCache) else StaticCache(cache)
    try:
        model = resolve_gradient_model(static, n.gradient_model, n.tolerance)
    except ValueError:
        return None, False
    key = store.key(static, model=model, tolerance=n.tolerance, fft_options=n.fft_options())
    rest = store.load(key)
    if rest is not None and getattr(rest, "model", None) == model:
        return rest, True
    rest = resting_state(static, model=model, tolerance=n.tolerance, fft_options=n.fft_options())
    if rest.state.status in ("ok", "unstable"):   # a failure is retried, never stored
        store.save(key, rest)
    return rest, False


# --------------------------------------------------------------------------------------------
# sweeps
# --------------------------------------------------------------------------------------------


def load_grid(path: str | os.PathLike, *, max_points: int | None = None,
              energy: str | None = None) -> Any:
    """Read and validate a sweep grid file (every point, before any work).

    ``energy``: the functional every point minimises, overriding the grid's ``[model]
    energy`` ("paper", "free_energy" or "deformed_arc"; as ``softdrop sweep --energy``).

    Returns
    -------
    softdrop_cli.sweep.grid.SweepGrid
    """
    from softdrop_cli.sweep.grid import load_grid as _load

    return _load(path, max_points=max_points, energy=energy)


def run_sweep(grid: Any, out: str | os.PathLike, *, workers: int = 2, resume: bool = False,
              force: bool = False, progress: bool = False, **options: Any) -> Any:
    """Run a parameter grid on worker processes into an HDF5 file (``softdrop sweep``).

    Parameters
    ----------
    grid : str, path-like or SweepGrid
        A grid file, or a grid from :func:`load_grid`.
    out : str or path-like
        The HDF5 file (its journal ``OUT.journal`` and lock are written next to it).
    workers : int
        Worker processes (loky).
    resume, force : bool
        Continue from the journal / start over (as the CLI's options).
    progress : bool
        Print progress lines on stderr.
    **options
        Further keywords of :func:`softdrop_cli.sweep.runner.run_sweep` (``backend``,
        ``retry_failed``, ``fail_fast``, ``checkpoint_s``, ...).

    Returns
    -------
    softdrop_cli.sweep.runner.SweepReport
        Counts, wall time, the output and journal paths; read the results with
        :func:`open_sweep`.
    """
    from softdrop_cli.sweep import runner

    if not hasattr(grid, "kind"):
        grid = load_grid(grid)
    runner.check_sweep_output(out, resume=resume, force=force, inputs=[grid.path])
    if progress:
        from softdrop_cli.sweep.progress import make_progress

        options.setdefault("progress", make_progress(interval_s=10.0))
    return runner.run_sweep(grid, out, workers=workers, resume=resume, force=force, **options)


def open_sweep(path: str | os.PathLike) -> Any:
    """A sweep file as an ``xarray.Dataset`` (see :func:`softdrop_cli.io.sweep_file.open_sweep`).

    Parameters
    ----------
    path : str or path-like

    Returns
    -------
    xarray.Dataset
        One dimension per grid axis (user units), one variable per result (``units``,
        ``long_name`` attributes) and its ``<name>_error``, ``status``, ``message``; the file's
        provenance in ``attrs``.
    """
    from softdrop_cli.io.sweep_file import open_sweep as _open

    return _open(path)
