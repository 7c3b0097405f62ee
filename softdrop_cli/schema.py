"""The one schema of softdrop's results: every output field described once.

Two kinds of table live here, and every output reads them:

* :data:`GRADED_PROPERTIES` -- the substrate properties a gradient can grade: the scene key of
  the mean, the user unit and its SI factor, the labels of figures and reports. The validator
  (:mod:`softdrop_cli.config`), the sweep grids, the records, the figures and the report read it.
* one :class:`Schema` per record kind (:data:`STATE`, :data:`ASYMMETRY_POINT`,
  :data:`THRESHOLD`, :data:`VELOCITY`, :data:`PROFILE`) -- a tuple of :class:`Field`: name
  (= JSON key = HDF5 dataset = sweep dataset), unit, long name, where the SI value and its error
  estimate come from, and which outputs carry it. The records' ``to_dict()`` (the CLI's JSON),
  the scene file's ``/scene`` datasets, the sweep kinds' datasets (and their ``_error``
  companions), ``softdrop show`` and the report's column names all derive from these tables.

Adding an output field is one :class:`Field` appended to its table (given the physics record
carries the value): it then appears in the JSON, the scene HDF5 file and the sweep file, e.g.::

    Field("contact_width_um", "um", "contact-line width 2R", si=lambda r: 2 * r.raw.contact_half_width_m,
          factor=1e6)

An option that changes the model (``[model] energy``) is a key of ``config.PARAMETERS``; the
results it produces are rows here (``energy_functional``, ``work_of_loads_J_m``,
``free_energy_J_m``, ``energy_liquid_deformed_J_m``).

Nothing here imports numpy or the solver; the module is read by the CLI at start-up.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Any, Callable, Mapping

__all__ = [
    "GradedProperty", "GRADED_PROPERTIES", "graded", "Field", "Schema",
    "STATE", "ASYMMETRY_POINT", "THRESHOLD", "VELOCITY", "PROFILE", "SCHEMAS",
    "GRADIENT_MODEL_CODES", "ENERGY_FUNCTIONAL_CODES", "DEG", "finite_or_none",
]

DEG = 180.0 / math.pi          # rad -> deg
UM = 1e6                       # m -> um


# --------------------------------------------------------------------------------------------
# the graded properties
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class GradedProperty:
    """A substrate property that ``[gradient] property`` can grade.

    Attributes
    ----------
    name : str
        The value of ``gradient.property`` ("surface_energy", "shear_modulus").
    mean_key : str
        The ``[substrate]`` key holding its mean, in user units (``surface_energy_mN_m``).
    si_attr : str
        The attribute of the SI scene records holding the mean (``surface_energy_N_m``).
    unit : str
        The user unit of the mean, of the amplitude and of slopes per um ("mN/m", "kPa").
    factor : float
        SI -> user unit (N/m -> mN/m: 1e3; Pa -> kPa: 1e-3).
    tag : str
        The unit in dataset names (``threshold_amplitude_mN_m``).
    label : str
        Long label in figures and reports ("surface energy").
    short : str
        Adjective ("surface-energy gradient").
    symbol : str
        The mean's symbol (LaTeX, for figure labels).
    """

    name: str
    mean_key: str
    si_attr: str
    unit: str
    factor: float
    tag: str
    label: str
    short: str
    symbol: str


GRADED_PROPERTIES: Mapping[str, GradedProperty] = {
    "surface_energy": GradedProperty("surface_energy", "surface_energy_mN_m", "surface_energy_N_m",
                                     "mN/m", 1e3, "mN_m", "surface energy", "surface-energy",
                                     r"\bar\gamma_s"),
    "shear_modulus": GradedProperty("shear_modulus", "shear_modulus_kPa", "shear_modulus_Pa",
                                    "kPa", 1e-3, "kPa", "stiffness (shear modulus)", "stiffness",
                                    r"\bar G"),
}


def graded(prop: str) -> GradedProperty | None:
    """The :class:`GradedProperty` named ``prop``; None for "none" or an unknown name."""
    return GRADED_PROPERTIES.get(prop)


# numerics.gradient_model as used, stored in sweep files as a code (float datasets)
GRADIENT_MODEL_CODES = {"uniform": 0.0, "first_order": 1.0, "full": 2.0}
# model.energy, the functional minimised, likewise (the JSON and the HDF5 attributes say it in words)
ENERGY_FUNCTIONAL_CODES = {"paper": 0.0, "free_energy": 1.0, "deformed_arc": 2.0}


def finite_or_none(x: Any) -> float | None:
    """``float(x)`` if finite, else None (JSON null)."""
    try:
        x = float(x)
    except (TypeError, ValueError):
        return None
    return x if math.isfinite(x) else None


# --------------------------------------------------------------------------------------------
# fields
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Field:
    """One output quantity of a record.

    Parameters
    ----------
    name : str
        JSON key, scene-file dataset and sweep dataset name (user units in the name,
        ``theta_left_deg``). A field graded in the property's unit may name its sweep datasets
        with ``{tag}`` (see ``sweep_name``).
    unit : str
        User unit ("deg", "um", "1" for dimensionless); ``{unit}`` stands for the graded
        property's unit.
    long_name : str
        Description (HDF5 ``long_name``); ``{short}`` stands for the graded property's adjective.
    si : str or callable
        The SI value: an attribute of the physics record (``record.raw``), or a function of the
        :mod:`softdrop_cli.records` record.
    factor : float
        SI -> user unit (times the graded property's factor when ``graded``).
    error_key : str, callable or None
        The key of the solver's ``error_estimate`` (and ``model_error_estimate``) dict with the
        field's absolute SI error, or a function (record, dict) -> SI error; None: no estimate.
    model_error : str or None
        Sweep dataset of the first-order modelling error of this field (e.g.
        ``delta_theta_model_error_deg``); None: not stored on its own.
    integer : bool
        An integer in JSON (counts, the direction); float datasets in files.
    graded : bool
        In the graded property's unit: ``factor`` is multiplied by its SI -> user factor; in a
        sweep file one dataset per graded property (``sweep_name`` with ``{tag}``), NaN in the
        others.
    json, hdf5, sweep : bool
        Which outputs carry it: the record's ``to_dict()`` (the CLI's JSON), the scene file's
        ``/scene`` group, the sweep file.
    sweep_name : str or None
        The sweep dataset name if not ``name`` (a template with ``{tag}`` for graded fields).
    label : str or None
        Short row label in the CLI's text table (default: ``name``).
    finite_when_ok : bool
        A sweep point with status ok always has it finite (else it is not taken as ok).
    json_error_key, json_model_error_key : str or None
        Only for schemas with flat JSON errors (the asymmetry rows): the JSON keys of its error
        and modelling error.
    """

    name: str
    unit: str
    long_name: str
    si: str | Callable[[Any], Any] | None = None
    factor: float = 1.0
    error_key: str | Callable[[Any, Mapping[str, float]], Any] | None = None
    model_error: str | None = None
    integer: bool = False
    graded: bool = False
    json: bool = True
    hdf5: bool = True
    sweep: bool = True
    sweep_name: str | None = None
    label: str | None = None
    finite_when_ok: bool = False
    json_error_key: str | None = None
    json_model_error_key: str | None = None

    # ---- values

    @property
    def has_error(self) -> bool:
        """Whether the field has an error estimate (an ``_error`` dataset in sweep files)."""
        return self.error_key is not None

    def _scale(self, value: float, prop: str | None) -> float:
        """SI -> user units (graded: times the property's factor first, then ``factor``)."""
        if not self.graded:
            return value * self.factor
        g = graded(prop or "none")
        return value * (g.factor if g is not None else 1.0) * self.factor

    def si_value(self, record: Any) -> Any:
        """The SI value of this field in ``record`` (a :mod:`softdrop_cli.records` record)."""
        if callable(self.si):
            return self.si(record)
        return getattr(record.raw, self.si or self.name)

    def user_value(self, record: Any) -> float | int | None:
        """The value in user units; None where it is not finite."""
        v = finite_or_none(self.si_value(record))
        if v is None:
            return None
        if self.integer:
            return int(v)
        return self._scale(v, record.graded_property)

    def user_error(self, record: Any, which: str = "error_estimate") -> float | None:
        """The absolute error estimate in user units (``which`` = "model_error_estimate": the
        first-order modelling error); None where the solver gave none."""
        if self.error_key is None:
            return None
        errors = getattr(record.raw, which, None) or {}
        if callable(self.error_key):
            e = finite_or_none(self.error_key(record, errors))
        else:
            e = finite_or_none(errors.get(self.error_key))
        return None if e is None else self._scale(abs(e), record.graded_property)

    # ---- units and names for one graded property

    def resolved(self, prop: str | None) -> "Field":
        """This field with ``{unit}``, ``{tag}`` and ``{short}`` filled in for ``prop``."""
        if not self.graded:
            return self
        g = graded(prop or "none")
        unit, tag, short = (g.unit, g.tag, g.short) if g is not None else ("", "", "")
        fmt = {"unit": unit, "tag": tag, "short": short}
        return replace(self, unit=self.unit.format(**fmt), long_name=self.long_name.format(**fmt),
                       sweep_name=(self.sweep_name or self.name).format(**fmt))

    def dataset(self, prop: str | None = None) -> str:
        """The sweep dataset name (for ``prop`` where graded)."""
        return self.resolved(prop).sweep_name or self.name


@dataclass(frozen=True)
class Column:
    """One float dataset of a sweep file, expanded from a :class:`Field` (one per graded
    property for graded fields). ``source`` is the field, ``prop`` the property it holds
    (None: every point)."""

    name: str
    unit: str
    long_name: str
    has_error: bool
    source: Field | None = None
    prop: str | None = None
    model_error_of: Field | None = None     # this column is the modelling error of that field


@dataclass(eq=False)
class Schema:
    """The fields of one record kind, and how its JSON shows their errors.

    ``json_errors``: "nested" -- ``error_estimate`` and ``model_error_estimate`` dicts keyed by
    field name (state, threshold, velocity); "flat" -- per-field keys ``json_error_key`` and
    ``json_model_error_key`` (the asymmetry rows).

    The tables are the module's objects, read at every use by the records, the writers and the
    sweep kinds, so a field appended to ``fields`` (``STATE.fields += (Field(...),)``) appears
    in every output at once.
    """

    kind: str
    fields: tuple[Field, ...]
    json_errors: str = "nested"
    model_errors_in_json: bool = True

    def __iter__(self):
        return iter(self.fields)

    def field(self, name: str) -> Field:
        for f in self.fields:
            if f.name == name:
                return f
        raise KeyError(name)

    def with_field(self, new: Field) -> "Schema":
        """This schema with one more field (tests, extensions)."""
        return replace(self, fields=self.fields + (new,))

    # ---- JSON

    def values(self, record: Any) -> dict[str, Any]:
        """Field name -> user value (None where undefined) for the JSON fields."""
        return {f.name: f.user_value(record) for f in self.fields if f.json}

    def errors(self, record: Any, which: str = "error_estimate") -> dict[str, float | None]:
        """Field name -> user error, for the JSON fields that have an estimate."""
        return {f.name: f.user_error(record, which) for f in self.fields
                if f.json and f.has_error}

    def empty(self) -> dict[str, Any]:
        """The JSON value block with every value None (an error exit's placeholder)."""
        out: dict[str, Any] = {f.name: None for f in self.fields if f.json}
        if self.json_errors == "nested":
            out["error_estimate"] = {f.name: None for f in self.fields if f.json and f.has_error}
        return out

    # ---- sweep files

    def columns(self) -> tuple[Column, ...]:
        """The float datasets of a sweep of this kind (graded fields once per property), the
        modelling-error datasets last."""
        cols: list[Column] = []
        for f in self.fields:
            if not f.sweep:
                continue
            props = list(GRADED_PROPERTIES) if f.graded else [None]
            for prop in props:
                r = f.resolved(prop)
                cols.append(Column(r.sweep_name or r.name, r.unit, r.long_name, f.has_error, f,
                                   prop))
        for f in self.fields:
            if f.sweep and f.model_error:
                cols.append(Column(f.model_error, f.unit, f"modelling error of {f.long_name} "
                                   "(first order: what the expansion neglects; included in "
                                   f"{f.name}_error)", False, None, None, f))
        return tuple(cols)

    def finite_when_ok(self) -> tuple[str, ...]:
        return tuple(f.name for f in self.fields if f.sweep and f.finite_when_ok and not f.graded)

    def sweep_values(self, record: Any) -> dict[str, Any]:
        """One sweep point's result dict: a float per column (NaN where undefined) and the
        ``error_estimate`` dict of the columns with an estimate (user units)."""
        prop = record.graded_property
        values: dict[str, float] = {}
        errors: dict[str, float] = {}
        nan = math.nan
        for col in self.columns():
            if col.model_error_of is not None:
                e = col.model_error_of.user_error(record, "model_error_estimate")
                values[col.name] = nan if e is None else e
                continue
            f = col.source
            mine = col.prop is None or col.prop == prop
            v = f.user_value(record) if mine else None
            values[col.name] = nan if v is None else float(v)
            if col.has_error:
                e = f.user_error(record) if mine else None
                errors[col.name] = nan if e is None else e
        values["error_estimate"] = errors
        return values


# --------------------------------------------------------------------------------------------
# helpers for the tables
# --------------------------------------------------------------------------------------------


def _delta_theta(record: Any) -> float:
    return record.raw.theta_right_rad - record.raw.theta_left_rad


def _delta_theta_error(record: Any, errors: Mapping[str, float]) -> float | None:
    """The solver's own estimate of Delta theta if given, else |e_l| + |e_r|."""
    own = finite_or_none(errors.get("delta_theta_rad"))
    if own is not None:
        return own
    left, right = (finite_or_none(errors.get(k)) for k in ("theta_left_rad", "theta_right_rad"))
    return None if left is None or right is None else abs(left) + abs(right)


def _model_code(record: Any) -> float:
    return GRADIENT_MODEL_CODES.get(record.gradient_model_used, math.nan)


def _linear_theory_ratio(record: Any) -> float | None:
    return record.linear_theory["linear_theory_ratio"]


_GRADIENT_MODEL = Field(
    "gradient_model_used", "1", "gradient model used: 0 uniform (no gradient work), 1 first order "
    "(the paper's expansion), 2 full (all orders)", si=_model_code, json=False, hdf5=False)
def _raw(name: str) -> Callable[[Any], float]:
    """The physics record's ``name``, NaN where a record (an older or a stand-in one) lacks it."""
    return lambda record: getattr(record.raw, name, math.nan)


def _free_energy(record: Any) -> float:
    return (getattr(record.raw, "energy_total_J_m", math.nan)
            - getattr(record.raw, "work_of_loads_J_m", math.nan))


def _free_energy_model_error(record: Any) -> float:
    """F - (E_el + E_solid + gamma L_def) = gamma L_drop - W - gamma L_def [J/m]: what the free
    energy's linearised liquid term (-W) misses of the exact deformed arc (docs/model.md 7.1)."""
    raw = record.raw
    return (getattr(raw, "energy_liquid_J_m", math.nan) - getattr(raw, "work_of_loads_J_m", math.nan)
            - getattr(raw, "energy_liquid_deformed_J_m", math.nan))


_FE_PARTS = ("energy_liquid_J_m", "work_of_loads_J_m", "energy_liquid_deformed_J_m")


def _free_energy_model_error_error(record: Any, errors: Mapping[str, float]) -> float | None:
    parts = [finite_or_none(errors.get(k)) for k in _FE_PARTS]
    return None if None in parts else sum(abs(p) for p in parts)


def _free_energy_model_error_relative(record: Any) -> float:
    w = getattr(record.raw, "work_of_loads_J_m", math.nan)
    return _free_energy_model_error(record) / w if w else math.nan


def _free_energy_model_error_relative_error(record: Any, errors: Mapping[str, float]) -> float | None:
    abs_err = _free_energy_model_error_error(record, errors)
    w = finite_or_none(getattr(record.raw, "work_of_loads_J_m", math.nan))
    rel = finite_or_none(_free_energy_model_error_relative(record))
    if abs_err is None or not w or rel is None:
        return None
    return abs_err / abs(w) + abs(rel) * abs(finite_or_none(errors.get("work_of_loads_J_m")) or 0.0) / abs(w)


def _functional_code(record: Any) -> float:
    return ENERGY_FUNCTIONAL_CODES.get(record.energy_functional, math.nan)


def _free_energy_error(record: Any, errors: Mapping[str, float]) -> float | None:
    parts = [finite_or_none(errors.get(k)) for k in ("energy_total_J_m", "work_of_loads_J_m")]
    return None if None in parts else sum(abs(p) for p in parts)


_ENERGY_FUNCTIONAL = Field(
    "energy_functional", "1", "energy functional minimised (model.energy): 0 paper (E_total "
    "[Edef]), 1 free_energy (F = E_total - W), 2 deformed_arc (E_el + E_solid + gamma L_def)",
    si=_functional_code, json=False, hdf5=False)
_LINEAR_THEORY = Field(
    "linear_theory_ratio", "1", "largest ridge height over the layer thickness or the contact "
    "half-width, max(H/h, H/R) (see linear_theory)", si=_linear_theory_ratio)

_DT_MODEL = "delta_theta_model_error_deg"


# --------------------------------------------------------------------------------------------
# the tables
# --------------------------------------------------------------------------------------------

#: One static state (``softdrop scene``, the sweep kind "scene"); record: ``StateRecord``.
STATE = Schema("scene", (
    Field("theta_left_deg", "deg", "left contact angle", "theta_left_rad", DEG, "theta_left_rad",
          label="theta_left", finite_when_ok=True),
    Field("theta_right_deg", "deg", "right contact angle", "theta_right_rad", DEG,
          "theta_right_rad", label="theta_right", finite_when_ok=True),
    Field("delta_theta_deg", "deg", "contact-angle asymmetry theta_right - theta_left",
          _delta_theta, DEG, _delta_theta_error, model_error=_DT_MODEL, label="delta_theta",
          finite_when_ok=True),
    Field("contact_half_width_um", "um", "contact-line half-width R", "contact_half_width_m", UM,
          "contact_half_width_m", label="contact_half_width", finite_when_ok=True),
    Field("pressure_Pa", "Pa", "Laplace pressure Pi", "pressure_Pa", 1.0, "pressure_Pa",
          label="pressure", finite_when_ok=True),
    Field("energy_elastic_J_m", "J/m", "elastic energy per unit length (default form)",
          "energy_elastic_J_m", 1.0, "energy_elastic_J_m", label="energy_elastic"),
    Field("energy_elastic_volume_J_m", "J/m", "elastic energy per unit length, volume form",
          "energy_elastic_volume_J_m", 1.0, "energy_elastic_volume_J_m",
          label="energy_elastic_volume"),
    Field("energy_solid_surface_J_m", "J/m", "solid surface energy per unit length",
          "energy_solid_surface_J_m", 1.0, "energy_solid_surface_J_m",
          label="energy_solid_surface"),
    Field("energy_liquid_J_m", "J/m", "liquid surface energy per unit length",
          "energy_liquid_J_m", 1.0, "energy_liquid_J_m", label="energy_liquid"),
    Field("energy_total_J_m", "J/m", "total energy per unit length", "energy_total_J_m", 1.0,
          "energy_total_J_m", label="energy_total", finite_when_ok=True),
    Field("work_of_loads_J_m", "J/m", "work W of the droplet's loads on the surface "
          "displacement per unit length", _raw("work_of_loads_J_m"), 1.0, "work_of_loads_J_m",
          label="work_of_loads"),
    Field("free_energy_J_m", "J/m", "free energy F = E_total - W per unit length",
          _free_energy, 1.0, _free_energy_error, label="free_energy"),
    Field("energy_liquid_deformed_J_m", "J/m", "liquid surface energy gamma L_def of the arc on "
          "the deformed surface per unit length", _raw("energy_liquid_deformed_J_m"), 1.0,
          "energy_liquid_deformed_J_m", label="energy_liquid_deformed"),
    Field("free_energy_model_error_J_m", "J/m", "the free energy's modelling error at this "
          "state, F - (E_el + E_solid + gamma L_def) = gamma (L_drop - L_def) - W per unit "
          "length: what its linearised liquid term -W misses of the exact deformed arc",
          _free_energy_model_error, 1.0, _free_energy_model_error_error,
          label="free_energy_model_error"),
    Field("free_energy_model_error_relative", "1", "the free energy's modelling error over "
          "the work of the loads, (F - deformed-arc energy) / W",
          _free_energy_model_error_relative, 1.0, _free_energy_model_error_relative_error,
          label="free_energy_model_error_rel"),
    Field("ridge_height_left_um", "um", "wetting-ridge height at the left contact line",
          "ridge_height_left_m", UM, "ridge_height_left_m", label="ridge_height_left",
          finite_when_ok=True),
    Field("ridge_height_right_um", "um", "wetting-ridge height at the right contact line",
          "ridge_height_right_m", UM, "ridge_height_right_m", label="ridge_height_right",
          finite_when_ok=True),
    Field("n_evaluations", "1", "energy evaluations by the static solver", "n_evaluations",
          integer=True, hdf5=False, finite_when_ok=True),
    _GRADIENT_MODEL,
    _ENERGY_FUNCTIONAL,
    _LINEAR_THEORY,
))

#: One point of an asymmetry curve (``softdrop asymmetry`` rows, the sweep kind "asymmetry");
#: record: ``AsymmetryPoint``. Its amplitude is the sweep's axis, so JSON only.
ASYMMETRY_POINT = Schema("asymmetry", (
    Field("relative_variation", "1", "gradient amplitude over the mean of the graded property",
          lambda r: r.relative_variation, sweep=False),
    Field("amplitude", "{unit}", "gradient amplitude a", lambda r: r.amplitude_SI, graded=True,
          sweep=False),
    Field("delta_theta_deg", "deg", "contact-angle asymmetry theta_r - theta_l", _delta_theta,
          DEG, "delta_theta_rad", model_error=_DT_MODEL, finite_when_ok=True,
          json_error_key="delta_theta_error_deg",
          json_model_error_key="model_error_delta_theta_deg"),
    Field("theta_left_deg", "deg", "left equilibrium contact angle", "theta_left_rad", DEG,
          "theta_left_rad", finite_when_ok=True),
    Field("theta_right_deg", "deg", "right equilibrium contact angle", "theta_right_rad", DEG,
          "theta_right_rad", finite_when_ok=True),
    _GRADIENT_MODEL,
    _ENERGY_FUNCTIONAL,
    _LINEAR_THEORY,
), json_errors="flat")

#: The threshold gradient (``softdrop threshold``, the sweep kind "threshold"); record:
#: ``ThresholdRecord``.
THRESHOLD = Schema("threshold", (
    Field("threshold_amplitude", "{unit}", "threshold amplitude of a {short} gradient",
          "threshold_amplitude", 1.0, "threshold_amplitude", graded=True,
          sweep_name="threshold_amplitude_{tag}"),
    Field("threshold_relative_variation", "1", "threshold amplitude over the mean",
          "threshold_relative_variation", 1.0, "threshold_relative_variation",
          model_error="threshold_relative_variation_model_error", finite_when_ok=True),
    Field("threshold_max_slope_per_um", "{unit}/um",
          "threshold maximum slope of a {short} gradient (2a/(pi L) for arctan)",
          "threshold_max_slope", 1e-6, "threshold_max_slope", graded=True,
          sweep_name="threshold_max_slope_{tag}_per_um"),
    Field("delta_theta_at_threshold_deg", "deg", "asymmetry at the threshold",
          "delta_theta_at_threshold_rad", DEG, "delta_theta_at_threshold_rad",
          finite_when_ok=True),
    Field("n_solves", "1", "equilibria solved by the threshold search", "n_solves",
          integer=True),
    _GRADIENT_MODEL,
    _ENERGY_FUNCTIONAL,
))

#: The steady speed (``softdrop velocity``, the sweep kind "velocity"); record:
#: ``VelocityRecord``.
VELOCITY = Schema("velocity", (
    Field("velocity_um_s", "um/s", "steady droplet speed", "velocity_m_s", UM, "velocity_m_s",
          model_error="velocity_model_error_um_s", finite_when_ok=True),
    Field("energy_release_rate_W_m", "W/m",
          "rate of total-energy release per unit contact-line length", "energy_release_rate_W_m",
          1.0, "energy_release_rate_W_m", finite_when_ok=True),
    Field("dissipation_W_m", "W/m", "power dissipated in the substrate per unit contact-line "
          "length", "dissipation_W_m", 1.0, "dissipation_W_m", finite_when_ok=True),
    Field("delta_theta_deg", "deg", "static contact-angle asymmetry", "delta_theta_rad", DEG,
          "delta_theta_rad", finite_when_ok=True),
    Field("driving_force_N_m", "N/m",
          "force along +x on the resting droplet, -dE/dX of the functional minimised "
          "(pinned droplets too)", "driving_force_N_m", 1.0, "driving_force_N_m"),
    Field("direction", "1", "direction of motion along x (+1 / -1, 0 if pinned)", "direction",
          integer=True),
    Field("dissipation_work_rate_W_m", "W/m", "rate of work of the applied loads per unit "
          "contact-line length (a check: equals the full dissipation)",
          "dissipation_work_rate_W_m", sweep=False),
    _GRADIENT_MODEL,
    _ENERGY_FUNCTIONAL,
    _LINEAR_THEORY,
))

#: The surface profile of a state (``scene --out``: ``/profile``); record: ``StateRecord``.
PROFILE = Schema("profile", (
    Field("x_um", "um", "reference position along the surface", lambda r: r.profile_si[0], UM),
    Field("u_um", "um", "tangential surface displacement u(x, h)", lambda r: r.profile_si[1], UM),
    Field("w_um", "um", "normal surface displacement w(x, h)", lambda r: r.profile_si[2], UM),
))

SCHEMAS: Mapping[str, Schema] = {s.kind: s for s in (STATE, ASYMMETRY_POINT, THRESHOLD, VELOCITY)}
