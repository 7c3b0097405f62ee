"""Result records: what :mod:`softdrop_cli.api` returns, in user units, driven by the schema.

Every record wraps the physics kernel's SI record (``raw``) and the validated scene it was
computed for, and reads its fields from one :class:`~softdrop_cli.schema.Schema`:

* ``record.to_dict()`` is exactly the JSON object the CLI prints (``softdrop ... --json``);
* ``record.<field name>`` is one value in user units (``eq.theta_left_deg``), None where
  undefined; ``record.errors()`` their absolute error estimates;
* ``record.sweep_values()`` is the result of one sweep point (floats, NaN where undefined).

=====================  ==================================  =======================================
record                 returned by                         schema
=====================  ==================================  =======================================
:class:`StateRecord`   ``equilibrium``, ``evaluate``       :data:`~softdrop_cli.schema.STATE`
:class:`AsymmetryPoint` one point of ``asymmetry``         :data:`~softdrop_cli.schema.ASYMMETRY_POINT`
:class:`AsymmetryRecord` ``asymmetry``                     (its points)
:class:`ThresholdRecord` ``threshold``                     :data:`~softdrop_cli.schema.THRESHOLD`
:class:`VelocityRecord`  ``velocity``                      :data:`~softdrop_cli.schema.VELOCITY`
=====================  ==================================  =======================================
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from typing import Any

from softdrop_cli import schema as S
from softdrop_cli.linear_theory import linear_theory_of_state, with_note

__all__ = ["StateRecord", "AsymmetryPoint", "AsymmetryRecord", "ThresholdRecord",
           "VelocityRecord"]


def _version() -> str:
    import softdrop_cli

    return softdrop_cli.__version__


class _Fields:
    """Field access by name (user units) for records with a ``schema``."""

    schema: S.Schema
    raw: Any

    def __getattr__(self, name: str) -> Any:
        # only called for names that are not attributes: the schema's fields
        if name.startswith("_") or name in ("schema", "raw", "scene"):
            raise AttributeError(name)
        try:
            f = self.schema.field(name)
        except KeyError:
            raise AttributeError(f"{type(self).__name__} has no field {name!r}") from None
        return f.user_value(self)

    @property
    def graded_property(self) -> str:
        """The graded property ("surface_energy", "shear_modulus" or "none")."""
        return self.scene.gradient.property

    @property
    def energy_functional(self) -> str:
        """The functional minimised ("paper" or "free_energy", ``[model] energy``)."""
        return str(getattr(self.raw, "energy_functional", None) or self.scene.model.energy)

    def values(self) -> dict[str, Any]:
        """Field name -> value in user units (None where undefined)."""
        return self.schema.values(self)

    def errors(self) -> dict[str, float | None]:
        """Field name -> absolute error estimate in user units (fields that have one)."""
        return self.schema.errors(self)

    def model_errors(self) -> dict[str, float | None]:
        """Field name -> first-order modelling error in user units (0 for the full model and
        uniform layers; None where not estimated)."""
        return self.schema.errors(self, "model_error_estimate")


# --------------------------------------------------------------------------------------------
# one static state
# --------------------------------------------------------------------------------------------


@dataclass(eq=False)
class StateRecord(_Fields):
    """One static state: the equilibrium (``mode`` "equilibrium") or prescribed angles
    ("evaluate").

    Attributes
    ----------
    raw : physics.statics.StaticState
        The kernel's SI record (angles in rad, lengths in m, energies in J/m).
    scene : softdrop_cli.config.Scene
        The scene it was computed for.
    mode : str
        "equilibrium" or "evaluate".
    wall_time_s : float
        Wall time of the solve [s].
    warnings : list of str
        The solver's numerical warnings (numpy overflow, ...), collected, not printed.

    Fields (user units, :data:`softdrop_cli.schema.STATE`): ``theta_left_deg``,
    ``theta_right_deg``, ``delta_theta_deg`` [deg], ``contact_half_width_um`` [um],
    ``pressure_Pa`` [Pa], ``energy_*_J_m`` [J/m], ``ridge_height_left_um``,
    ``ridge_height_right_um`` [um], ``n_evaluations``, ``linear_theory_ratio`` [1].
    """

    raw: Any
    scene: Any
    mode: str = "equilibrium"
    wall_time_s: float = 0.0
    warnings: list[str] = field(default_factory=list)
    schema = S.STATE

    @property
    def status(self) -> str:
        """"ok", "failed", "not_converged" or "unstable" (the functional has no stable
        minimum: the symmetric state is a saddle)."""
        return str(self.raw.status)

    @cached_property
    def linear_theory(self) -> dict[str, Any]:
        """``linear_theory`` ("valid" | "strained" | "outside"), ``linear_theory_ratio`` and the
        ``note`` sentence (see :mod:`softdrop_cli.linear_theory`)."""
        return linear_theory_of_state(self.raw, self.scene.substrate.thickness_m)

    @property
    def message(self) -> str:
        """The solver's message, with the linear-theory sentence when not valid."""
        return with_note(self.raw.message, self.linear_theory["note"])

    @property
    def gradient_model_used(self) -> str:
        """"uniform", "first_order" or "full"."""
        return str(getattr(self.raw, "gradient_model_used", "uniform"))

    @cached_property
    def profile_si(self) -> tuple[Any, Any, Any]:
        """(x, u, w) [m]: reference positions and surface displacements on the uniform grid."""
        import numpy as np

        return tuple(np.asarray(a, dtype=float) for a in self.raw.surface_profile())

    def profile(self) -> dict[str, Any]:
        """The surface profile in user units: ``x_um``, ``u_um``, ``w_um`` (arrays, um)."""
        return {f.name: self.profile_si[i] * f.factor for i, f in enumerate(S.PROFILE)}

    def to_dict(self) -> dict[str, Any]:
        """The JSON object of ``softdrop scene --json`` (user units; None for undefined)."""
        record: dict[str, Any] = {"config_file": self.scene.source_path, "mode": self.mode}
        record.update(self.values())
        record["error_estimate"] = self.errors()
        record["gradient_model_used"] = self.gradient_model_used
        record["energy_functional"] = self.energy_functional
        record["model_error_estimate"] = self.model_errors()
        record["linear_theory"] = self.linear_theory["linear_theory"]
        record.update(status=self.status, message=self.message, wall_time_s=self.wall_time_s,
                      softdrop_version=_version())
        if self.warnings:
            record["warnings"] = list(self.warnings)
        return record

    def sweep_values(self) -> dict[str, Any]:
        """The result of one point of a "scene" sweep."""
        out = self.schema.sweep_values(self)
        out.update(status=self.status, message=self.message, warnings=list(self.warnings))
        return out

    def save(self, path: Any, *, force: bool = False) -> Any:
        """Write the state and its surface profile to HDF5 (the ``scene --out`` file).

        Parameters
        ----------
        path : str or path-like
            The ``.h5`` file; refused if it exists unless ``force``.
        force : bool
            Replace an existing file.

        Returns
        -------
        pathlib.Path
        """
        from softdrop_cli.io.scene_file import write_scene_file

        return write_scene_file(path, self, force=force)


# --------------------------------------------------------------------------------------------
# the asymmetry curve
# --------------------------------------------------------------------------------------------


@dataclass(eq=False)
class AsymmetryPoint(_Fields):
    """One equilibrium of an asymmetry curve.

    Attributes
    ----------
    raw : physics.statics.StaticState
        The equilibrium (SI).
    scene : softdrop_cli.config.Scene
        The scene of the curve (its gradient amplitude is the curve's, not this point's).
    relative_variation : float
        a / mean of the graded property (signed).
    amplitude_SI : float
        The amplitude a [N/m or Pa].

    Fields (:data:`softdrop_cli.schema.ASYMMETRY_POINT`): ``relative_variation`` [1],
    ``amplitude`` [mN/m or kPa], ``delta_theta_deg``, ``theta_left_deg``, ``theta_right_deg``
    [deg], ``linear_theory_ratio`` [1].
    """

    raw: Any
    scene: Any
    relative_variation: float
    amplitude_SI: float
    warnings: list[str] = field(default_factory=list)
    schema = S.ASYMMETRY_POINT

    status = StateRecord.status
    message = StateRecord.message
    gradient_model_used = StateRecord.gradient_model_used
    linear_theory = cached_property(StateRecord.linear_theory.func)

    def to_dict(self) -> dict[str, Any]:
        """One row of ``softdrop asymmetry --json``'s ``points``."""
        row: dict[str, Any] = {}
        for f in self.schema:
            if not f.json:
                continue
            row[f.name] = f.user_value(self)
            if f.name == "amplitude":
                g = S.graded(self.graded_property)
                row["amplitude_unit"] = g.unit if g is not None else ""
            if f.json_error_key:
                row[f.json_error_key] = f.user_error(self)
            if f.json_model_error_key:
                row[f.json_model_error_key] = f.user_error(self, "model_error_estimate")
        row.update(gradient_model_used=self.gradient_model_used,
                   energy_functional=self.energy_functional, status=self.status,
                   message=self.message, linear_theory=self.linear_theory["linear_theory"])
        return row

    def sweep_values(self) -> dict[str, Any]:
        """The result of one point of an "asymmetry" sweep."""
        out = self.schema.sweep_values(self)
        out.update(status=self.status, message=self.message, warnings=list(self.warnings))
        return out


@dataclass(eq=False)
class AsymmetryRecord:
    """Delta theta against the relative variation a / mean (``softdrop asymmetry``).

    Attributes
    ----------
    points : list of AsymmetryPoint
        One equilibrium per relative variation, in the order asked.
    scene : softdrop_cli.config.Scene
    wall_time_s : float
        [s]
    warnings : list of str
    """

    points: list[AsymmetryPoint]
    scene: Any
    wall_time_s: float = 0.0
    warnings: list[str] = field(default_factory=list)

    @property
    def graded_property(self) -> str:
        return self.scene.gradient.property

    @property
    def relative_variation(self) -> list[float]:
        """a / mean of each point [1]."""
        return [p.relative_variation for p in self.points]

    @property
    def delta_theta_deg(self) -> list[float | None]:
        """Delta theta = theta_r - theta_l of each point [deg]."""
        return [p.delta_theta_deg for p in self.points]

    def to_dict(self) -> dict[str, Any]:
        """The JSON object of ``softdrop asymmetry --json``."""
        out = {"config_file": self.scene.source_path, "property": self.graded_property,
               "points": [p.to_dict() for p in self.points], "wall_time_s": self.wall_time_s}
        if self.warnings:
            out["warnings"] = list(self.warnings)
        return out


# --------------------------------------------------------------------------------------------
# the threshold gradient
# --------------------------------------------------------------------------------------------

GRADIENT_DEFINITION = "maximum slope a max|g~'| of the profile (2a/(pi L) for arctan)"


@dataclass(eq=False)
class ThresholdRecord(_Fields):
    """The smallest gradient amplitude whose asymmetry reaches the motion threshold.

    Attributes
    ----------
    raw : physics.asymmetry.ThresholdResult
        SI record.
    scene : softdrop_cli.config.Scene
    warnings : list of str

    Fields (:data:`softdrop_cli.schema.THRESHOLD`): ``threshold_amplitude`` [mN/m or kPa],
    ``threshold_relative_variation`` [1], ``threshold_max_slope_per_um`` [mN/m or kPa per um;
    2a/(pi L) for arctan], ``delta_theta_at_threshold_deg`` [deg], ``n_solves``.
    """

    raw: Any
    scene: Any
    warnings: list[str] = field(default_factory=list)
    schema = S.THRESHOLD

    @property
    def graded_property(self) -> str:
        return str(self.raw.property)

    @property
    def status(self) -> str:
        """"ok", "no_threshold_in_range", "unstable" (the functional has no equilibrium on
        the gradient, e.g. the free energy) or "failed"."""
        return str(self.raw.status)

    @property
    def message(self) -> str:
        return str(self.raw.message)

    @property
    def gradient_model_used(self) -> str:
        return str(self.raw.gradient_model_used)

    @property
    def wall_time_s(self) -> float:
        return self.raw.wall_time_s

    @property
    def unit(self) -> str:
        """The unit of the amplitude ("mN/m", "kPa")."""
        g = S.graded(self.graded_property)
        return g.unit if g is not None else ""

    def samples(self) -> list[dict[str, float]]:
        """The equilibria of the search: ``amplitude`` (user unit), ``delta_theta_deg``."""
        g = S.graded(self.graded_property)
        f = g.factor if g is not None else 1.0
        return [{"amplitude": a * f, "delta_theta_deg": d * S.DEG} for a, d in self.raw.samples]

    def to_dict(self) -> dict[str, Any]:
        """The JSON object of ``softdrop threshold --json``."""
        values = self.values()
        out: dict[str, Any] = {"status": self.status, "message": self.message,
                               "property": self.graded_property, "threshold_deg": self.raw.threshold_deg}
        out.update(values)
        out["threshold_amplitude_unit"] = self.unit
        out["threshold_slope_unit"] = f"{self.unit} per um"
        out["gradient_definition"] = GRADIENT_DEFINITION
        out["error_estimate"] = self.errors()
        out["gradient_model_used"] = self.gradient_model_used
        out["energy_functional"] = self.energy_functional
        out["model_error_estimate"] = self.model_errors()
        out["samples"] = self.samples()
        out["wall_time_s"] = self.wall_time_s
        out["config_file"] = self.scene.source_path
        if self.warnings:
            out["warnings"] = list(self.warnings)
        return out

    def sweep_values(self) -> dict[str, Any]:
        """The result of one point of a "threshold" sweep."""
        out = self.schema.sweep_values(self)
        out.update(status=self.status, message=self.message, warnings=list(self.warnings))
        return out


# --------------------------------------------------------------------------------------------
# the steady speed
# --------------------------------------------------------------------------------------------


@dataclass(eq=False)
class VelocityRecord(_Fields):
    """The steady droplet speed on the viscoelastic layer, or its pinned / no_root status.

    Attributes
    ----------
    raw : physics.dynamics.VelocityResult
        SI record (``raw.static`` is the static equilibrium, same model as the motion).
    scene : softdrop_cli.config.Scene
    warnings : list of str

    Fields (:data:`softdrop_cli.schema.VELOCITY`): ``velocity_um_s`` [um/s],
    ``energy_release_rate_W_m``, ``dissipation_W_m``, ``dissipation_work_rate_W_m`` [W/m],
    ``delta_theta_deg`` [deg], ``driving_force_N_m`` [N/m], ``direction`` (+1 / -1 along x,
    0 if pinned), ``linear_theory_ratio`` [1].
    """

    raw: Any
    scene: Any
    warnings: list[str] = field(default_factory=list)
    schema = S.VELOCITY

    @property
    def status(self) -> str:
        """"moving", "pinned", "no_root", "unstable" (no stable resting state) or "failed"."""
        return str(self.raw.status)

    @cached_property
    def linear_theory(self) -> dict[str, Any]:
        static = getattr(self.raw, "static", None)
        if static is None:
            return {"linear_theory": None, "linear_theory_ratio": None, "note": ""}
        return linear_theory_of_state(static, self.scene.substrate.thickness_m)

    @property
    def message(self) -> str:
        return with_note(self.raw.message, self.linear_theory["note"])

    @property
    def gradient_model_used(self) -> str:
        """"uniform", "first_order" or "full": the model of the moving droplet and of its
        static state (the same one)."""
        return str(getattr(self.raw, "gradient_model_used", "uniform"))

    @property
    def wall_time_s(self) -> float:
        return self.raw.wall_time_s

    def to_dict(self) -> dict[str, Any]:
        """The JSON object of ``softdrop velocity --json``."""
        out: dict[str, Any] = {"status": self.status, "message": self.message}
        out.update(self.values())
        out["dissipation_convention"] = self.raw.dissipation_convention
        out["gradient_model_used"] = self.gradient_model_used
        out["energy_functional"] = self.energy_functional
        out["error_estimate"] = self.errors()
        out["model_error_estimate"] = self.model_errors()
        out["wall_time_s"] = self.wall_time_s
        out["config_file"] = self.scene.source_path
        out["linear_theory"] = self.linear_theory["linear_theory"]
        if self.warnings:
            out["warnings"] = list(self.warnings)
        return out

    def sweep_values(self) -> dict[str, Any]:
        """The result of one point of a "velocity" sweep (status "moving" is stored as ok)."""
        out = self.schema.sweep_values(self)
        out.update(status="ok" if self.status == "moving" else self.status, message=self.message,
                   warnings=list(self.warnings))
        return out

