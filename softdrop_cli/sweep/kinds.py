"""Sweep kinds: what one grid point computes, and which schema describes its result.

A *kind* is registered once, here, with :func:`register_kind`; everything else (validation, the
runner, the journal, the HDF5 layout, ``softdrop show``) reads the registry and the kind's
schema (:mod:`softdrop_cli.schema`), so a new kind needs no change anywhere else::

    register_kind(Kind(
        name="threshold",
        description="threshold gradient amplitude at which the droplet starts to move",
        run=_run_threshold,                       # point dict -> result dict (see below)
        schema=schema.THRESHOLD,                  # the fields: names, units, long names, errors
        check=None,                               # optional: scene -> None, raise ConfigError
    ))

``run(point)`` takes the point dict built by :mod:`softdrop_cli.sweep.grid` (``point["scene"]``
holds the resolved scene in user units; :func:`point_scene` turns it into a validated
:class:`~softdrop_cli.config.Scene`) and returns a flat dict: one float per column of the
schema (``Kind.fields``; NaN where the quantity is undefined), ``"error_estimate"`` (dict,
column name -> absolute error in its unit, NaN if none), ``"status"`` (a name in
:data:`STATUSES`) and ``"message"`` -- what the API record's ``sweep_values()`` gives. It may
raise: the runner records the point as ``failed`` with the exception's message.
``Kind.finite_when_ok`` names the fields a point with status ``ok`` always has finite (the
schema's ``finite_when_ok``): a result (or a journal record) with status ok and NaN there is not
taken as ok. A kind with a ``linear_theory_ratio`` field (:mod:`softdrop_cli.linear_theory`)
also gets the ``linear_theory`` verdict in the sweep file.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable

from softdrop_cli import schema
from softdrop_cli.config import PARAMETERS, ConfigError, Scene, scene_from_data
from softdrop_cli.schema import Column, Schema

__all__ = [
    "Status",
    "STATUSES",
    "STATUS_CODE",
    "Kind",
    "KINDS",
    "register_kind",
    "get_kind",
    "kind_problem",
    "status_code",
    "point_scene",
]


# --------------------------------------------------------------------------------------------
# Per-point status codes (stored as int8 in the HDF5 file; the table goes in its attributes)
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Status:
    code: int
    name: str
    meaning: str
    failure: bool  # counts as a failed point: the sweep exits 1


STATUSES: tuple[Status, ...] = (
    Status(0, "pending", "not computed (only in a file of an unfinished sweep)", False),
    Status(1, "ok", "computed", False),
    Status(2, "failed", "the point raised, its worker died twice, or the solver failed", True),
    Status(3, "not_converged", "the solver did not converge (values of its last iterate, none "
           "where a Krylov solve stalled)", True),
    Status(4, "pinned", "the droplet stays pinned (asymmetry below the motion threshold)", False),
    Status(5, "no_threshold_in_range", "no threshold gradient in the searched range", False),
    Status(6, "no_root", "release and dissipation do not balance in the speed range", False),
    Status(7, "unstable", "the energy functional has no stable minimum: the symmetric state is "
           "a saddle (E_total curves down along the asymmetry)", False),
)
STATUS_CODE: dict[str, int] = {s.name: s.code for s in STATUSES}


def status_code(name: str) -> int:
    """Code of a status name; ``KeyError`` for a name that is not in the table."""
    return STATUS_CODE[name]



# --------------------------------------------------------------------------------------------
# Kinds
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Kind:
    """A sweep kind: its name, what one point computes, the schema of its result."""

    name: str
    description: str
    run: Callable[[dict[str, Any]], dict[str, Any]]
    schema: Schema
    check: Callable[[Scene], None] | None = None  # refuse scenes the kind cannot take

    @property
    def fields(self) -> tuple[Column, ...]:
        """The float datasets of its sweep files (``name``, ``unit``, ``long_name``,
        ``has_error``), from the schema."""
        return self.schema.columns()

    @property
    def finite_when_ok(self) -> tuple[str, ...]:
        """Fields never NaN under status ok."""
        return self.schema.finite_when_ok()


KINDS: dict[str, Kind] = {}


def register_kind(kind: Kind) -> Kind:
    if kind.name in KINDS:
        raise ValueError(f"sweep kind {kind.name!r} is already registered")
    # names the sweep file already uses: per-point datasets, and the axes' coordinates (any
    # scene key, relative_variation) and the derived amplitude, which share the kind's group
    reserved = {"status", "message", "wall_time_s", "error_estimate", "relative_variation",
                "amplitude", "linear_theory"} | {p.key for p in PARAMETERS}
    names = [f.name for f in kind.fields]
    names += [f"{f.name}_error" for f in kind.fields if f.has_error]
    clash = reserved.intersection(names) | {n for n in names if names.count(n) > 1}
    if clash:
        raise ValueError(f"sweep kind {kind.name!r}: bad or repeated field names {sorted(clash)}")
    KINDS[kind.name] = kind
    return kind


def kind_problem(name: Any) -> str | None:
    """Why ``name`` cannot be run, or None if it can."""
    if name in KINDS:
        return None
    allowed = ", ".join(f'"{k}"' for k in KINDS)
    return f"sweep.kind = {name!r} is not allowed: must be one of {allowed}"


def get_kind(name: str) -> Kind:
    problem = kind_problem(name)
    if problem is not None:
        raise ConfigError(problem)
    return KINDS[name]


def point_scene(point: dict[str, Any]) -> Scene:
    """The validated scene of a point (user-unit dict -> SI records, exactly as the grid did)."""
    return scene_from_data(point["scene"], point.get("grid_file", "<grid>"), "")


# --------------------------------------------------------------------------------------------
# the four kinds: one call into the API each; the record gives the point's result
# --------------------------------------------------------------------------------------------


def _run_scene(point: dict[str, Any]) -> dict[str, Any]:
    from softdrop_cli import api

    return api.equilibrium(point_scene(point)).sweep_values()


def _check_scene(scene: Scene) -> None:
    scene.static_scene()  # raises ConfigError for what the static solver cannot take


register_kind(Kind(
    name="scene",
    description="static equilibrium of each scene (as softdrop scene)",
    run=_run_scene,
    schema=schema.STATE,
    check=_check_scene,
))


def _check_graded(scene: Scene) -> None:
    from softdrop_cli import api

    api.require_gradient(scene, "this sweep kind (sweep.kind)")


def _run_asymmetry(point: dict[str, Any]) -> dict[str, Any]:
    """One equilibrium of the grid point's scene (the amplitude is the grid's axis)."""
    from softdrop_cli import api

    return api.asymmetry_point(point_scene(point)).sweep_values()


register_kind(Kind(
    name="asymmetry",
    description="contact-angle asymmetry Delta theta = theta_r - theta_l at equilibrium",
    run=_run_asymmetry,
    schema=schema.ASYMMETRY_POINT,
    check=_check_graded,
))


def _run_threshold(point: dict[str, Any]) -> dict[str, Any]:
    from softdrop_cli import api

    return api.threshold(point_scene(point)).sweep_values()


register_kind(Kind(
    name="threshold",
    description="smallest gradient amplitude whose asymmetry reaches motion.threshold_deg",
    run=_run_threshold,
    schema=schema.THRESHOLD,
    check=_check_graded,
))


def _run_velocity(point: dict[str, Any]) -> dict[str, Any]:
    from softdrop_cli import api

    return api.velocity(point_scene(point),
                        static_cache=point.get("static_cache")).sweep_values()


register_kind(Kind(
    name="velocity",
    description="steady droplet speed on the viscoelastic layer (pinned below threshold)",
    run=_run_velocity,
    schema=schema.VELOCITY,
    check=_check_graded,
))
