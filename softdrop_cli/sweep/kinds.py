"""Sweep kinds: what one grid point computes, and the declarative tables that describe it.

A *kind* is registered once, here, with :func:`register_kind`; everything else (validation, the
runner, the journal, the HDF5 layout, ``softdrop show``) reads the registry and the tables, so a
new kind needs no change anywhere else::

    register_kind(Kind(
        name="threshold",
        description="threshold gradient amplitude at which the droplet starts to move",
        run=_run_threshold,                       # point dict -> result dict (see below)
        fields=(ResultVar("threshold_amplitude", "mN/m", "threshold gradient amplitude"), ...),
        check=None,                               # optional: scene -> None, raise ConfigError
    ))

``run(point)`` takes the point dict built by :mod:`softdrop_cli.sweep.grid` (``point["scene"]``
holds the resolved scene in user units; :func:`point_scene` turns it into a validated
:class:`~softdrop_cli.config.Scene`) and returns a flat dict: one float per field of ``fields``
(NaN where the quantity is undefined), ``"error_estimate"`` (dict, field name -> absolute error
in the field's unit, NaN if none), ``"status"`` (a name in :data:`STATUSES`) and ``"message"``.
It may raise: the runner records the point as ``failed`` with the exception's message.
``finite_when_ok`` names the fields a point with status ``ok`` always has finite: a result (or
a journal record) with status ok and NaN there is not taken as ok. A kind with a
``linear_theory_ratio`` field (``results.linear_theory``) also gets the ``linear_theory``
verdict in the sweep file.

Kinds named in :data:`PLANNED_KINDS` but not registered are refused at validation with
"sweep kind 'threshold' is not available yet".
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable

from softdrop_cli.config import PARAMETERS, ConfigError, Scene, scene_from_data
from softdrop_cli.store import RESULT_FIELDS, model_error_to_user, state_to_user

__all__ = [
    "Status",
    "STATUSES",
    "STATUS_CODE",
    "ResultVar",
    "Kind",
    "KINDS",
    "PLANNED_KINDS",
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
    Status(3, "not_converged", "the solver did not converge (values of its last iterate)", True),
    Status(4, "pinned", "the droplet stays pinned (asymmetry below the motion threshold)", False),
    Status(5, "no_threshold_in_range", "no threshold gradient in the searched range", False),
    Status(6, "no_root", "release and dissipation do not balance in the speed range", False),
)
STATUS_CODE: dict[str, int] = {s.name: s.code for s in STATUSES}


def status_code(name: str) -> int:
    """Code of a status name; ``KeyError`` for a name that is not in the table."""
    return STATUS_CODE[name]



# --------------------------------------------------------------------------------------------
# Kinds
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class ResultVar:
    """One result quantity of a kind: dataset name (= key in the result dict), units, long name.

    ``error``: the kind reports an absolute error estimate for it (dataset ``<name>_error``).
    """

    name: str
    units: str
    long_name: str
    error: bool = True


@dataclass(frozen=True)
class Kind:
    name: str
    description: str
    run: Callable[[dict[str, Any]], dict[str, Any]]
    fields: tuple[ResultVar, ...]
    check: Callable[[Scene], None] | None = None  # refuse scenes the kind cannot take
    finite_when_ok: tuple[str, ...] = ()          # fields never NaN under status ok


# Names the [sweep] kind key accepts; the ones not in KINDS are "not available yet".
PLANNED_KINDS: tuple[str, ...] = ("scene", "asymmetry", "threshold", "velocity")
KINDS: dict[str, Kind] = {}


def register_kind(kind: Kind) -> Kind:
    if kind.name in KINDS:
        raise ValueError(f"sweep kind {kind.name!r} is already registered")
    # names the sweep file already uses: per-point datasets, and the axes' coordinates (any
    # scene key, relative_variation) and the derived amplitude, which share the kind's group
    reserved = {"status", "message", "wall_time_s", "error_estimate", "relative_variation",
                "amplitude", "linear_theory"} | {p.key for p in PARAMETERS}
    names = [f.name for f in kind.fields]
    names += [f"{f.name}_error" for f in kind.fields if f.error]
    clash = reserved.intersection(names) | {n for n in names if names.count(n) > 1}
    if clash:
        raise ValueError(f"sweep kind {kind.name!r}: bad or repeated field names {sorted(clash)}")
    KINDS[kind.name] = kind
    return kind


def kind_problem(name: Any) -> str | None:
    """Why ``name`` cannot be run, or None if it can."""
    if name in KINDS:
        return None
    if name in PLANNED_KINDS:
        return f"sweep kind '{name}' is not available yet"
    allowed = ", ".join(f'"{k}"' for k in PLANNED_KINDS)
    return f"sweep.kind = {name!r} is not allowed: must be one of {allowed}"


def get_kind(name: str) -> Kind:
    problem = kind_problem(name)
    if problem is not None:
        raise ConfigError(problem)
    return KINDS[name]


def point_scene(point: dict[str, Any]) -> Scene:
    """The validated scene of a point (user-unit dict -> SI records, exactly as the grid did)."""
    return scene_from_data(point["scene"], point.get("grid_file", "<grid>"), "")


def _nan_if_none(x: float | None) -> float:
    return math.nan if x is None else float(x)


# numerics.gradient_model as used per point, stored as a code (one float dataset per field)
GRADIENT_MODEL_CODES = {"uniform": 0.0, "first_order": 1.0, "full": 2.0}
_MODEL_FIELD = ResultVar("gradient_model_used", "1",
                         "gradient model used: 0 uniform (no gradient work), 1 first order "
                         "(the paper's expansion), 2 full (all orders)", error=False)


def _model_code(used: str) -> float:
    return GRADIENT_MODEL_CODES.get(used, math.nan)
LINEAR_THEORY_FIELD = ResultVar("linear_theory_ratio", "1", "largest ridge height over the layer "
                                "thickness or the contact half-width, max(H/h, H/R) (see "
                                "linear_theory)", error=False)


def _linear_theory(out: dict[str, Any], state: Any, scene: Scene) -> None:
    """Add the linear-theory ratio and, when not valid, its sentence to the message."""
    from softdrop_cli.results import linear_theory_of_state, with_note

    lt = linear_theory_of_state(state, scene.substrate.thickness_m)
    out["linear_theory_ratio"] = _nan_if_none(lt["linear_theory_ratio"])
    out["message"] = with_note(out.get("message", ""), lt["note"])


# --------------------------------------------------------------------------------------------
# kind "scene": the static equilibrium of each point (as `softdrop scene`)
# --------------------------------------------------------------------------------------------


def _run_scene(point: dict[str, Any]) -> dict[str, Any]:
    from softdrop_cli.physics.statics import solve_equilibrium

    scene = point_scene(point)
    state = solve_equilibrium(scene.static_scene(), tolerance=scene.numerics.tolerance,
                              fft_options=scene.numerics.fft_options(),
                              gradient_model=scene.numerics.gradient_model)
    values, errors = state_to_user(state)
    out: dict[str, Any] = {key: _nan_if_none(v) for key, v in values.items()}
    out["n_evaluations"] = float(state.n_evaluations)
    out["gradient_model_used"] = _model_code(state.gradient_model_used)
    out["delta_theta_model_error_deg"] = _nan_if_none(
        model_error_to_user(state).get("delta_theta_deg"))
    out["error_estimate"] = {key: _nan_if_none(e) for key, e in errors.items()}
    out["status"] = str(state.status)
    out["message"] = str(state.message)
    _linear_theory(out, state, scene)
    return out


def _check_scene(scene: Scene) -> None:
    scene.static_scene()  # raises ConfigError for what the static solver cannot take


register_kind(Kind(
    name="scene",
    description="static equilibrium of each scene (as softdrop scene)",
    run=_run_scene,
    # units and long names come from the colleague's table used by `softdrop scene`
    fields=tuple(ResultVar(f.user_key, f.unit, f.long_name) for f in RESULT_FIELDS) + (
        ResultVar("n_evaluations", "1", "energy evaluations by the static solver", error=False),
        _MODEL_FIELD,
        ResultVar("delta_theta_model_error_deg", "deg",
                  "modelling error of the asymmetry (first order: what the expansion neglects; "
                  "included in delta_theta_deg_error)", error=False),
        LINEAR_THEORY_FIELD,
    ),
    check=_check_scene,
    finite_when_ok=("theta_left_deg", "theta_right_deg", "delta_theta_deg",
                    "contact_half_width_um", "pressure_Pa", "energy_total_J_m",
                    "ridge_height_left_um", "ridge_height_right_um", "n_evaluations"),
))


# --------------------------------------------------------------------------------------------
# kinds "asymmetry", "threshold", "velocity" (Fig. "dalpha" and "velplots" of the paper)
# --------------------------------------------------------------------------------------------


def _check_graded(scene: Scene) -> None:
    static = scene.static_scene()
    if static.gradient is None:
        raise ConfigError(f"{scene.source_path}: this sweep kind (sweep.kind) needs a [gradient] "
                          'section with property = "surface_energy" or "shear_modulus"')


def _run_asymmetry(point: dict[str, Any]) -> dict[str, Any]:
    from softdrop_cli.physics.statics import solve_equilibrium

    scene = point_scene(point)
    static = scene.static_scene()
    state = solve_equilibrium(static, tolerance=scene.numerics.tolerance,
                              fft_options=scene.numerics.fft_options(),
                              gradient_model=scene.numerics.gradient_model)
    deg = 180.0 / math.pi
    err = state.error_estimate
    out = {
        "delta_theta_deg": state.delta_theta_rad * deg,
        "theta_left_deg": state.theta_left_rad * deg,
        "theta_right_deg": state.theta_right_rad * deg,
        "gradient_model_used": _model_code(state.gradient_model_used),
        "delta_theta_model_error_deg": state.model_error_estimate.get("delta_theta_rad", math.nan) * deg,
        "error_estimate": {"delta_theta_deg": err.get("delta_theta_rad", math.nan) * deg,
                           "theta_left_deg": err.get("theta_left_rad", math.nan) * deg,
                           "theta_right_deg": err.get("theta_right_rad", math.nan) * deg},
        "status": state.status, "message": state.message,
    }
    _linear_theory(out, state, scene)
    return out


register_kind(Kind(
    name="asymmetry",
    description="contact-angle asymmetry Delta theta = theta_r - theta_l at equilibrium",
    run=_run_asymmetry,
    # the amplitude / relative variation is the grid's own axis (and the stored amplitude)
    fields=(ResultVar("delta_theta_deg", "deg", "contact-angle asymmetry theta_r - theta_l"),
            ResultVar("theta_left_deg", "deg", "left equilibrium contact angle"),
            ResultVar("theta_right_deg", "deg", "right equilibrium contact angle"),
            _MODEL_FIELD,
            ResultVar("delta_theta_model_error_deg", "deg",
                      "modelling error of the asymmetry (first order: what the expansion "
                      "neglects; included in delta_theta_deg_error)", error=False),
            LINEAR_THEORY_FIELD),
    check=_check_graded,
    finite_when_ok=("delta_theta_deg", "theta_left_deg", "theta_right_deg"),
))


def _run_threshold(point: dict[str, Any]) -> dict[str, Any]:
    from softdrop_cli.physics.asymmetry import threshold_gradient
    from softdrop_cli.results import threshold_to_user

    scene = point_scene(point)
    res = threshold_gradient(scene.static_scene(), scene.motion.threshold_deg,
                             tolerance=scene.numerics.tolerance,
                             fft_options=scene.numerics.fft_options(),
                             gradient_model=scene.numerics.gradient_model)
    d = threshold_to_user(res)
    unit = "mN_m" if res.property == "surface_energy" else "kPa"

    def split(values: dict[str, Any]) -> dict[str, float]:
        """The per-unit datasets: the graded property's unit gets the value, the other NaN."""
        out = {"threshold_relative_variation": _nan_if_none(values["threshold_relative_variation"]),
               "delta_theta_at_threshold_deg": _nan_if_none(values["delta_theta_at_threshold_deg"])}
        for u in ("mN_m", "kPa"):
            mine = u == unit
            out[f"threshold_amplitude_{u}"] = _nan_if_none(values["threshold_amplitude"]) if mine else math.nan
            out[f"threshold_max_slope_{u}_per_um"] = (_nan_if_none(values["threshold_max_slope_per_um"])
                                                      if mine else math.nan)
        return out

    out = split(d)
    out["n_solves"] = float(res.n_solves)
    out["error_estimate"] = split(d["error_estimate"])
    out["gradient_model_used"] = _model_code(res.gradient_model_used)
    out["threshold_relative_variation_model_error"] = _nan_if_none(
        d["model_error_estimate"]["threshold_relative_variation"])
    out["status"], out["message"] = res.status, res.message
    return out


register_kind(Kind(
    name="threshold",
    description="smallest gradient amplitude whose asymmetry reaches motion.threshold_deg",
    run=_run_threshold,
    fields=(ResultVar("threshold_amplitude_mN_m", "mN/m", "threshold amplitude of a surface-energy gradient"),
            ResultVar("threshold_amplitude_kPa", "kPa", "threshold amplitude of a stiffness gradient"),
            ResultVar("threshold_relative_variation", "1", "threshold amplitude over the mean"),
            ResultVar("threshold_max_slope_mN_m_per_um", "mN/m/um",
                      "threshold maximum slope of a surface-energy gradient (2a/(pi L) for arctan)"),
            ResultVar("threshold_max_slope_kPa_per_um", "kPa/um",
                      "threshold maximum slope of a stiffness gradient (2a/(pi L) for arctan)"),
            ResultVar("delta_theta_at_threshold_deg", "deg", "asymmetry at the threshold"),
            ResultVar("n_solves", "1", "equilibria solved by the threshold search", error=False),
            _MODEL_FIELD,
            ResultVar("threshold_relative_variation_model_error", "1",
                      "modelling error of the threshold (first order: what the expansion "
                      "neglects; included in the _error datasets)", error=False)),
    check=_check_graded,
    finite_when_ok=("threshold_relative_variation", "delta_theta_at_threshold_deg"),
))


def _run_velocity(point: dict[str, Any]) -> dict[str, Any]:
    from softdrop_cli.physics.dynamics import droplet_velocity
    from softdrop_cli.results import VELOCITY_FIELDS, velocity_to_user

    scene = point_scene(point)
    res = droplet_velocity(scene.static_scene(), relaxation_time_s=scene.viscoelastic.relaxation_time_s,
                           exponent=scene.viscoelastic.exponent, threshold_deg=scene.motion.threshold_deg,
                           dissipation=scene.motion.dissipation, tolerance=scene.numerics.tolerance,
                           fft_options=scene.numerics.fft_options())
    d = velocity_to_user(res)
    out: dict[str, Any] = {f.key: _nan_if_none(d[f.key]) for f in VELOCITY_FIELDS}
    out["direction"] = float(res.direction)
    out["error_estimate"] = {f.key: _nan_if_none(d["error_estimate"][f.key]) for f in VELOCITY_FIELDS}
    out["status"] = "ok" if res.status == "moving" else res.status
    out["message"] = res.message
    if getattr(res, "static", None) is not None:
        _linear_theory(out, res.static, scene)
    else:
        out["linear_theory_ratio"] = math.nan
    return out


def _velocity_fields():
    from softdrop_cli.results import VELOCITY_FIELDS

    return tuple(ResultVar(f.key, f.unit, f.long_name) for f in VELOCITY_FIELDS) + (
        ResultVar("direction", "1", "direction of motion along x (+1 / -1, 0 if pinned)", error=False),
        LINEAR_THEORY_FIELD)


register_kind(Kind(
    name="velocity",
    description="steady droplet speed on the viscoelastic layer (pinned below threshold)",
    run=_run_velocity,
    fields=_velocity_fields(),
    check=_check_graded,
    finite_when_ok=("velocity_um_s", "energy_release_rate_W_m", "dissipation_W_m",
                    "delta_theta_deg"),
))
