"""Scene files: TOML -> validated, frozen dataclasses, with user units converted to SI once.

Everything the validator knows about a key lives in one declarative table, ``PARAMETERS``
(type, user unit, SI conversion, allowed range or choices, default, meaning, source). The
validator, ``Scene.resolved_dict()``, the ``validate`` summary and the README's reference table
(``reference_table_markdown()``) all read that table; no key has hand-written checking code.
The only rules that are not per-key are the two gradient rules in ``_check_gradient``.

Errors are raised as ``ConfigError`` whose text names the file, the line, the key as
``section.key``, the bad value and what is allowed, e.g.::

    scene.toml:4: substrate.shear_modulus_kPa = -1.0 is out of range: must be > 0

A :class:`Scene` built in Python (``Scene(thickness_um=50, ...)``, :class:`Gradient`,
:class:`Numerics`) goes through the same validation and gives the same messages.
"""

from __future__ import annotations

import difflib
import json
import math
import re
import tomllib
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path
from typing import Any, Mapping

from softdrop_cli.physics.params import Gradient as PhysicsGradient
from softdrop_cli.physics.params import ENERGY_FUNCTIONALS, StaticScene
from softdrop_cli.schema import GRADED_PROPERTIES

__all__ = [
    "ConfigError",
    "Unit",
    "Range",
    "Choice",
    "Param",
    "Section",
    "PARAMETERS",
    "SECTIONS",
    "MEAN_KEY",
    "Substrate",
    "Droplet",
    "Gradient",
    "GradientRecord",
    "Viscoelastic",
    "Motion",
    "Numerics",
    "Scene",
    "load_scene",
    "parse_scene",
    "scene_from_data",
    "validate_angle_deg",
    "reference_table_markdown",
]


class ConfigError(Exception):
    """Bad user input. ``str()`` is a human message (one line per problem); ``problems`` lists them."""

    def __init__(self, problems: str | list[str]):
        self.problems = [problems] if isinstance(problems, str) else list(problems)
        super().__init__("\n".join(self.problems))


# --------------------------------------------------------------------------------------------
# Declarative vocabulary: units, ranges, choices
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Unit:
    """A user unit and its exact ratio to SI: ``SI = user * ratio``.

    The ratio is kept as a fraction so that ``50 um`` becomes exactly the double nearest to
    ``5e-5 m`` (one correctly rounded multiply or divide), not ``50 * 1e-6``.
    """

    symbol: str
    ratio: Fraction = Fraction(1)
    si_symbol: str = ""

    @property
    def factor(self) -> float:
        return float(self.ratio)

    def to_si(self, value: float) -> float:
        value = float(value)
        num, den = self.ratio.numerator, self.ratio.denominator
        return value * num / den if num != 1 else value / den

    def from_si(self, value: float) -> float:
        """Back to user units: the shortest decimal that converts to the same SI value,
        so ``from_si(to_si(x)) == x`` for anything a user types."""
        value = float(value)
        if self.ratio == 1 or not math.isfinite(value):
            return value
        num, den = self.ratio.numerator, self.ratio.denominator
        back = value * den / num if den != 1 else value / num
        for digits in (15, 16, 17):
            candidate = float(f"{back:.{digits}g}")
            if self.to_si(candidate) == value:
                return candidate
        return back


UM = Unit("um", Fraction(1, 10**6), "m")
UM2 = Unit("um^2", Fraction(1, 10**12), "m^2")
KPA = Unit("kPa", Fraction(1000), "Pa")
MN_M = Unit("mN/m", Fraction(1, 1000), "N/m")
SECOND = Unit("s", Fraction(1), "s")
DEGREE = Unit("deg", Fraction(1), "deg")  # angles stay in degrees in the config records
NONE = Unit("", Fraction(1), "")


def _num(x: float) -> str:
    """Compact number for messages and docs: 1e-13, 0.01, 50, 1.8."""
    if isinstance(x, bool):
        return str(x).lower()
    if isinstance(x, int):
        return str(x)
    if math.isfinite(x) and x == int(x) and abs(x) < 1e15:
        return str(int(x))
    return re.sub(r"e([+-])0*(\d)", lambda m: "e" + m.group(1).replace("+", "") + m.group(2), repr(x))


@dataclass(frozen=True)
class Range:
    """Numeric interval; ``None`` means unbounded on that side."""

    lo: float | None = None
    hi: float | None = None
    lo_open: bool = True
    hi_open: bool = True

    def contains(self, v: float) -> bool:
        if not math.isfinite(v):
            return False
        if self.lo is not None and (v <= self.lo if self.lo_open else v < self.lo):
            return False
        if self.hi is not None and (v >= self.hi if self.hi_open else v > self.hi):
            return False
        return True

    def describe(self) -> str:
        if self.lo is not None and self.hi is not None:
            return (f"{'(' if self.lo_open else '['}{_num(self.lo)}, "
                    f"{_num(self.hi)}{')' if self.hi_open else ']'}")
        if self.lo is not None:
            return f"{'>' if self.lo_open else '>='} {_num(self.lo)}"
        if self.hi is not None:
            return f"{'<' if self.hi_open else '<='} {_num(self.hi)}"
        return "any finite number"

    def requirement(self) -> str:
        if self.lo is not None and self.hi is not None:
            return f"must be in {self.describe()}"
        if self.lo is None and self.hi is None:
            return "must be a finite number"
        return f"must be {self.describe()}"


@dataclass(frozen=True)
class Choice:
    options: tuple[str, ...]

    def contains(self, v: str) -> bool:
        return v in self.options

    def describe(self) -> str:
        return " \\| ".join(f'"{o}"' for o in self.options)

    def requirement(self) -> str:
        return "must be one of " + ", ".join(f'"{o}"' for o in self.options)


class _Required:
    def __repr__(self) -> str:
        return "REQUIRED"


REQUIRED: Any = _Required()

_KIND_NAMES = {float: "a number", int: "an integer", str: "a string"}


@dataclass(frozen=True)
class Param:
    """One key of a scene file.

    ``unit`` is the user unit; ``None`` means the unit is that of the graded property
    (``gradient.amplitude``). ``field`` is the attribute of the section's dataclass that receives
    the SI value. ``source`` says where the default comes from (paper, docs/model.md, our choice).
    """

    section: str
    key: str
    kind: type
    unit: Unit | None
    check: Range | Choice
    default: Any
    field: str
    description: str
    source: str = ""

    @property
    def name(self) -> str:
        return f"{self.section}.{self.key}"


@dataclass(frozen=True)
class Section:
    name: str
    required: bool
    description: str


SECTIONS: tuple[Section, ...] = (
    Section("substrate", True, "the elastic layer (mean properties)"),
    Section("droplet", True, "the 2D droplet"),
    Section("gradient", False, "graded substrate property; absent = uniform substrate"),
    Section("viscoelastic", False, "power-law rheology for the dynamics"),
    Section("motion", False, "motion threshold and dissipation convention"),
    Section("numerics", False, "accuracy target and FFT backend"),
    Section("model", False, "the energy functional the contact angles minimise"),
)

_POS = Range(lo=0.0)

PARAMETERS: tuple[Param, ...] = (
    # [substrate]
    Param("substrate", "thickness_um", float, UM, _POS, REQUIRED, "thickness_m",
          "layer thickness h", "paper: 50 um"),
    Param("substrate", "shear_modulus_kPa", float, KPA, _POS, REQUIRED, "shear_modulus_Pa",
          "mean shear modulus G", "paper: 1 kPa (surface-energy case)"),
    Param("substrate", "surface_energy_mN_m", float, MN_M, _POS, REQUIRED, "surface_energy_N_m",
          "mean solid surface energy = surface stress gamma_s", "paper: 40 mN/m (stiffness case)"),
    Param("substrate", "surface_stiffness_k2", float, NONE, _POS, 1.0, "surface_stiffness_k2",
          "tangential surface stiffness k^2 (dimensionless)", "our choice (docs/model.md 3; not in paper)"),
    # [droplet]
    Param("droplet", "area_um2", float, UM2, _POS, REQUIRED, "area_m2",
          "droplet cross-sectional area A", "paper: 600*pi um^2"),
    Param("droplet", "surface_tension_mN_m", float, MN_M, _POS, REQUIRED, "surface_tension_N_m",
          "liquid surface tension gamma", "paper: 64 mN/m"),
    # [gradient]
    Param("gradient", "property", str, NONE, Choice((*GRADED_PROPERTIES, "none")),
          "none", "property", "which substrate property is graded", "paper: one of the two"),
    Param("gradient", "amplitude", float, None, Range(), 0.0, "amplitude_SI",
          "gradient amplitude a, in the graded property's unit (mN/m or kPa); "
          "required unless property is \"none\"; |a| < mean of that property",
          "paper: swept, 0 to 60 % of the mean"),
    Param("gradient", "length_um", float, UM, _POS, 50.0, "length_m",
          "gradient length scale L", "paper: 50 um"),
    Param("gradient", "profile", str, NONE, Choice(("arctan", "tanh", "linear")), "arctan",
          "profile", "profile shape of the graded part (linear: its slope jumps at +-L are "
          "corrected in the full models and the surface energy's expansion; the modulus' "
          "expansion, its moving model and the coarsest grids of loose tolerances sample "
          "them, dx^2 and erratic, said in the message; docs/method.md 9, 17)",
          "paper: arctan"),
    # [viscoelastic]
    Param("viscoelastic", "relaxation_time_s", float, SECOND, _POS, 0.03, "relaxation_time_s",
          "viscous time scale t_v", "paper: 0.03 s"),
    Param("viscoelastic", "exponent", float, NONE, Range(0.0, 1.0), 2.0 / 3.0, "exponent",
          "rheology exponent n", "paper: n = 2/3"),
    # [motion]
    Param("motion", "threshold_deg", float, DEGREE, Range(0.0, 90.0), 1.8, "threshold_deg",
          "contact-angle difference that starts motion", "paper: 1.8 deg"),
    Param("motion", "dissipation", str, NONE, Choice(("full", "paper")), "full", "dissipation",
          "dissipated power: full = integral of tau:eps_dot, paper = [Psolid2] (half of it)",
          "our choice (docs/model.md 9)"),
    # [numerics]
    Param("numerics", "tolerance", float, NONE, Range(1e-13, 1e-2, False, False), 1e-8,
          "tolerance", "accuracy target passed to the solver (tolerance=)", "our choice"),
    Param("numerics", "fft_backend", str, NONE, Choice(("pyfftw", "scipy")), "pyfftw",
          "fft_backend", "FFT library", "our choice"),
    Param("numerics", "fft_effort", str, NONE,
          Choice(("estimate", "measure", "patient", "exhaustive")), "estimate", "fft_effort",
          "FFTW planning effort", "our choice"),
    Param("numerics", "fft_threads", int, NONE, Range(1, None, False), 1, "fft_threads",
          "FFT threads", "our choice"),
    Param("numerics", "gradient_model", str, NONE, Choice(("auto", "first_order", "full")),
          "auto", "gradient_model",
          "graded substrate: auto (the cheapest adequate model: the full one), first_order "
          "(the paper's expansion in a), full (all orders in a)",
          "our choice"),
    # [model]
    Param("model", "energy", str, NONE, Choice(ENERGY_FUNCTIONALS), "paper", "energy",
          "functional minimised: paper = E_total [Edef] (liquid arc on a flat base), "
          "free_energy = E_total - W (W the work of the droplet's loads on the layer), "
          "deformed_arc = E_el + E_solid + gamma L_def (the arc on the deformed surface); "
          "docs/model.md 7.1", "paper: [Edef]; the other two our additions"),
)

# graded property -> the [substrate] key holding its mean (and therefore the amplitude's unit),
# from the one table of graded properties (softdrop_cli.schema.GRADED_PROPERTIES)
MEAN_KEY: Mapping[str, str | None] = {**{name: g.mean_key for name, g in GRADED_PROPERTIES.items()},
                                      "none": None}

_BY_SECTION: dict[str, dict[str, Param]] = {s.name: {} for s in SECTIONS}
for _p in PARAMETERS:
    _BY_SECTION[_p.section][_p.key] = _p
_ALL_KEYS = [p.name for p in PARAMETERS]


def _param(name: str) -> Param:
    section, key = name.split(".")
    return _BY_SECTION[section][key]


def _amplitude_unit(prop: str) -> Unit:
    mean_key = MEAN_KEY.get(prop)
    return NONE if mean_key is None else _BY_SECTION["substrate"][mean_key].unit


# --------------------------------------------------------------------------------------------
# Records (SI)
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Substrate:
    """The layer (SI): thickness h [m], mean shear modulus G [Pa], mean solid surface energy
    gamma_s [N/m], tangential surface stiffness k^2 [1]."""

    thickness_m: float
    shear_modulus_Pa: float
    surface_energy_N_m: float
    surface_stiffness_k2: float


@dataclass(frozen=True)
class Droplet:
    """The droplet (SI): cross-sectional area A [m^2], liquid surface tension gamma [N/m]."""

    area_m2: float
    surface_tension_N_m: float


@dataclass(frozen=True)
class GradientRecord:
    """The validated ``[gradient]`` section (SI): ``property``, ``amplitude_SI`` [Pa for
    shear_modulus, N/m for surface_energy; 0 for "none"], ``length_m`` [m], ``profile``."""

    property: str
    amplitude_SI: float
    length_m: float
    profile: str


@dataclass(frozen=True)
class Viscoelastic:
    """Power-law rheology: relaxation time t_v [s], exponent n [1]."""

    relaxation_time_s: float
    exponent: float


@dataclass(frozen=True)
class Model:
    """The ``[model]`` section: ``energy``, the functional minimised ("paper": E_total [Edef];
    "free_energy": F = E_total - W; "deformed_arc": E_el + E_solid + gamma L_def with the
    liquid arc on the deformed surface; docs/model.md 7.1)."""

    energy: str = "paper"


@dataclass(frozen=True)
class Motion:
    """Motion threshold |Delta theta| [deg] and the dissipation convention ("full", "paper")."""

    threshold_deg: float
    dissipation: str


def _default(section: str, key: str) -> Any:
    return _BY_SECTION[section][key].default


@dataclass(frozen=True)
class Numerics:
    """Solver settings: the ``[numerics]`` section, checked as in a scene file.

    Parameters
    ----------
    tolerance : float
        Accuracy target of the solver, in [1e-13, 1e-2] (default 1e-8): the error estimates of
        angles and energies are of this relative size.
    fft_backend : {"pyfftw", "scipy"}
        FFT library (pyFFTW falls back to scipy.fft where it is missing).
    fft_effort : {"estimate", "measure", "patient", "exhaustive"}
        FFTW planning effort.
    fft_threads : int
        FFT threads (>= 1).
    gradient_model : {"auto", "first_order", "full"}
        Graded substrates: "full" (all orders in the amplitude), "first_order" (the paper's
        expansion, with its modelling error), "auto" (the cheapest model whose error meets the
        tolerance: the full model for every graded scene, docs/model.md 6.4).

    Raises
    ------
    ConfigError
        For a value out of range, naming the key and what is allowed, e.g.
        ``numerics.tolerance = 1.0 is out of range: must be in [1e-13, 0.01]``.
    """

    tolerance: float = 1e-8
    fft_backend: str = "pyfftw"
    fft_effort: str = "estimate"
    fft_threads: int = 1
    gradient_model: str = "auto"

    def __post_init__(self) -> None:
        problems = _Problems("Numerics", "")
        for p in _BY_SECTION["numerics"].values():
            _check_value(p, getattr(self, p.field), NONE, problems)
        problems.raise_if_any()
        object.__setattr__(self, "tolerance", float(self.tolerance))

    def fft_options(self) -> dict[str, Any]:
        """The ``fft_options`` mapping the physics functions take."""
        return {"backend": self.fft_backend, "effort": self.fft_effort, "threads": self.fft_threads}

    def solver_options(self) -> dict[str, Any]:
        """``tolerance``, ``fft_options`` and ``gradient_model``: the keywords of the static
        solvers (``physics.statics``, ``physics.asymmetry``)."""
        return {"tolerance": self.tolerance, "fft_options": self.fft_options(),
                "gradient_model": self.gradient_model}


@dataclass(frozen=True)
class Gradient:
    """A graded substrate property, in user units, for :class:`Scene` built in Python.

    Parameters
    ----------
    property : {"surface_energy", "shear_modulus"}
        The graded property.
    amplitude : float, optional
        The amplitude a in the property's unit (mN/m or kPa); |a| < the mean.
    relative_variation : float, optional
        a / mean instead of ``amplitude`` (exactly one of the two), |a|/mean < 1.
    length_um : float
        The profile's length scale L [um] (default 50, the paper's).
    profile : {"arctan", "tanh", "linear"}
        The profile shape (default "arctan", the paper's).

    Examples
    --------
    >>> Gradient("surface_energy", relative_variation=0.1)      # 10 % of the mean gamma_s
    >>> Gradient("shear_modulus", amplitude=0.3, length_um=25)  # 0.3 kPa
    """

    property: str
    amplitude: float | None = None
    relative_variation: float | None = None
    length_um: float = 50.0
    profile: str = "arctan"

    def section(self, substrate: Mapping[str, Any]) -> dict[str, Any]:
        """The ``[gradient]`` section (user units) for the ``[substrate]`` values given."""
        if (self.amplitude is None) == (self.relative_variation is None):
            raise ConfigError(f"Gradient({self.property!r}): give exactly one of amplitude or "
                              "relative_variation")
        out: dict[str, Any] = {"property": self.property, "length_um": self.length_um,
                               "profile": self.profile}
        if self.amplitude is not None:
            out["amplitude"] = self.amplitude
        else:
            out["relative_variation"] = self.relative_variation
        return _resolve_relative_variation(out, substrate)


def _resolve_relative_variation(gradient: dict[str, Any],
                                substrate: Mapping[str, Any]) -> dict[str, Any]:
    """``relative_variation`` -> ``amplitude`` = rv x the mean (user units), as the grids do."""
    if "relative_variation" not in gradient:
        return gradient
    gradient = dict(gradient)
    rv = gradient.pop("relative_variation")
    if not isinstance(rv, (int, float)) or isinstance(rv, bool) or not -1.0 < rv < 1.0:
        raise ConfigError(f"gradient.relative_variation = {_fmt(rv)} is out of range: must be "
                          "in (-1, 1)")
    mean_key = MEAN_KEY.get(gradient.get("property", "none"))
    if mean_key is None:
        raise ConfigError("gradient.relative_variation is not allowed with gradient.property = "
                          f"{_fmt(gradient.get('property', 'none'))}")
    mean = substrate.get(mean_key)
    if isinstance(mean, (int, float)) and not isinstance(mean, bool):
        gradient["amplitude"] = float(rv) * float(mean)
    return gradient


_RECORDS = {
    "substrate": Substrate,
    "droplet": Droplet,
    "gradient": GradientRecord,
    "viscoelastic": Viscoelastic,
    "motion": Motion,
    "numerics": Numerics,
    "model": Model,
}


_KEY_SECTION = {p.key: p.section for p in PARAMETERS}


@dataclass(frozen=True, init=False)
class Scene:
    """A validated scene: the droplet, the layer, its gradient, rheology, motion and numerics.

    Built from a file (:func:`load_scene`), from TOML text (:func:`parse_scene`), from a dict
    (:func:`scene_from_data`) or in Python with keywords in user units; all four go through the
    same validation (``ConfigError`` naming the key and what is allowed). The records hold SI
    values (``scene.substrate.thickness_m``); :meth:`to_dict` gives the user units back.

    Parameters
    ----------
    substrate, droplet, viscoelastic, motion : dict, optional
        A section as in a scene file (user units), e.g. ``substrate={"thickness_um": 50, ...}``.
    gradient : Gradient or dict, optional
        The graded property (:class:`Gradient`, or a ``[gradient]`` dict); none: uniform layer.
    numerics : Numerics or dict, optional
        Solver settings.
    model : Model or dict, optional
        The ``[model]`` section: ``energy`` = "paper" (default), "free_energy" or
        "deformed_arc" (also the bare keyword ``energy="free_energy"``).
    source_path : str
        The name messages and results give the scene (``config_file`` in JSON); default
        "<Scene>".
    **keys
        Any key of a scene file by its bare name (``thickness_um=50``,
        ``surface_tension_mN_m=64``, ``tolerance=1e-4``; the names are unique across sections),
        and ``relative_variation`` (with ``property``) for the amplitude as a fraction of the mean.

    Examples
    --------
    >>> scene = Scene(thickness_um=50, shear_modulus_kPa=1, surface_energy_mN_m=40,
    ...               area_um2=600 * math.pi, surface_tension_mN_m=64,
    ...               gradient=Gradient("surface_energy", relative_variation=0.1))
    >>> scene.substrate.thickness_m
    5e-05
    """

    substrate: Substrate
    droplet: Droplet
    gradient: GradientRecord
    viscoelastic: Viscoelastic
    motion: Motion
    numerics: Numerics
    model: Model
    source_path: str
    source_text: str

    def __init__(self, substrate: Any = None, droplet: Any = None, gradient: Any = None,
                 viscoelastic: Any = None, motion: Any = None, numerics: Any = None,
                 model: Any = None, source_path: str = "<Scene>",
                 source_text: str | None = None, **keys: Any) -> None:
        given = {"substrate": substrate, "droplet": droplet, "gradient": gradient,
                 "viscoelastic": viscoelastic, "motion": motion, "numerics": numerics,
                 "model": model}
        if isinstance(substrate, Substrate):  # the validated records (scene_from_data, replace)
            wrong = [n for n, v in given.items() if not isinstance(v, _RECORDS[n])]
            if wrong or keys:
                raise TypeError("Scene(): give either the validated records or user-unit "
                                f"sections and keys (not both; {', '.join(wrong or keys)})")
            for name, value in given.items():
                object.__setattr__(self, name, value)
            object.__setattr__(self, "source_path", str(source_path))
            object.__setattr__(self, "source_text", source_text or "")
            return
        data = _keyword_data(given, keys)
        built = scene_from_data(data, source_path, "")
        for name in _RECORDS:
            object.__setattr__(self, name, getattr(built, name))
        object.__setattr__(self, "source_path", str(source_path))
        object.__setattr__(self, "source_text",
                           built.to_toml() if source_text is None else source_text)

    def replace(self, **changes: Any) -> "Scene":
        """A new scene with some values changed, in user units (same keywords as the
        constructor), validated again; e.g. ``scene.replace(tolerance=1e-4)``,
        ``scene.replace(gradient=Gradient("surface_energy", relative_variation=0.2))``."""
        data: dict[str, Any] = self.resolved_dict()
        if self.gradient.property == "none" and "gradient" not in changes and not (
                {"property", "amplitude", "relative_variation"} & set(changes)):
            data.pop("gradient")
        for name in list(_RECORDS):
            if name in changes:
                value = changes.pop(name)
                if isinstance(value, Mapping) and name != "gradient":
                    data[name] = {**data.get(name, {}), **value}
                else:
                    data[name] = value
        if "amplitude" in changes or "relative_variation" in changes:
            data["gradient"] = {k: v for k, v in dict(data.get("gradient", {})).items()
                                if k not in ("amplitude", "relative_variation")} \
                if isinstance(data.get("gradient"), Mapping) else data.get("gradient")
        return Scene(source_path=changes.pop("source_path", self.source_path), **data, **changes)

    def to_dict(self) -> dict[str, dict[str, Any]]:
        """All values in user units, sectioned as in a scene file (= :meth:`resolved_dict`)."""
        return self.resolved_dict()

    def to_toml(self) -> str:
        """The scene as scene-file text (user units, every value): ``parse_scene`` of it gives
        this scene back."""
        lines: list[str] = []
        for section, values in self.resolved_dict().items():
            if section == "gradient" and values.get("property") == "none":
                continue
            lines.append(f"[{section}]")
            for key, value in values.items():
                lines.append(f"{key} = {_fmt(value)}")
            lines.append("")
        return "\n".join(lines)

    def static_scene(self) -> StaticScene:
        """The physics kernel's static parameters (SI), including the graded property."""
        s, d, g = self.substrate, self.droplet, self.gradient
        gradient = None
        if g.property != "none":
            gradient = PhysicsGradient(property=g.property, amplitude=g.amplitude_SI,
                                       length_m=g.length_m, profile=g.profile)
        return StaticScene(
            thickness_m=s.thickness_m,
            shear_modulus_Pa=s.shear_modulus_Pa,
            surface_energy_N_m=s.surface_energy_N_m,
            surface_stiffness_k2=s.surface_stiffness_k2,
            area_m2=d.area_m2,
            surface_tension_N_m=d.surface_tension_N_m,
            gradient=gradient,
            energy_functional=self.model.energy,
        )

    def resolved_dict(self) -> dict[str, dict[str, Any]]:
        """All values after defaults, in USER units, keyed as in the file (JSON-able)."""
        out: dict[str, dict[str, Any]] = {}
        for p in PARAMETERS:
            value = getattr(getattr(self, p.section), p.field)
            unit = _amplitude_unit(self.gradient.property) if p.unit is None else p.unit
            if p.kind is float:
                value = unit.from_si(value)
            out.setdefault(p.section, {})[p.key] = value
        return out

    def resolved_json(self) -> str:
        return json.dumps(self.resolved_dict(), indent=2, sort_keys=False)

    def summary_lines(self) -> list[str]:
        """Short human summary, one line per section, in user units."""
        resolved = self.resolved_dict()
        lines = []
        for sec in SECTIONS:
            vals = resolved[sec.name]
            if sec.name == "gradient" and vals["property"] == "none":
                lines.append(f"{sec.name:<13} none (uniform substrate)")
                continue
            parts = []
            for key, v in vals.items():
                p = _BY_SECTION[sec.name][key]
                unit = _amplitude_unit(vals.get("property", "none")) if p.unit is None else p.unit
                shown = f'"{v}"' if isinstance(v, str) else _num(v)
                parts.append(f"{key} = {shown}" + (f" {unit.symbol}" if unit.symbol else ""))
            lines.append(f"{sec.name:<13} " + ", ".join(parts))
        return lines


# --------------------------------------------------------------------------------------------
# Locating keys in the raw text (for line numbers)
# --------------------------------------------------------------------------------------------

_HEADER = re.compile(r"^\s*\[\[?\s*([^\]]+?)\s*\]\]?\s*(#.*)?$")


def _norm_key(k: str) -> str:
    return ".".join(part.strip().strip('"').strip("'") for part in k.split("."))


def _locate(text: str, section: str | None, key: str | None = None) -> int | None:
    """1-based line of ``key`` within ``[section]``, else of the section itself, else None.

    A plain scan, good for the files people write: ``[section]`` headers, ``key = value`` lines,
    dotted ``section.key = value`` and inline tables ``section = {...}`` at top level.
    """
    target = ".".join(part for part in (section, key) if part)
    section_line = None
    current = ""
    for lineno, line in enumerate(text.splitlines(), start=1):
        header = _HEADER.match(line)
        if header:
            current = _norm_key(header.group(1))
            if current == section and section_line is None:
                section_line = lineno
            continue
        if "=" not in line:
            continue
        lhs = _norm_key(line.split("=", 1)[0].strip())
        full = f"{current}.{lhs}" if current else lhs
        if full == target:
            return lineno
        if section and section_line is None and (full == section or full.startswith(section + ".")):
            section_line = lineno  # dotted keys or an inline table
    return section_line


def _where(path: str, line: int | None) -> str:
    return f"{path}:{line}: " if line else f"{path}: "


def _fmt(value: Any) -> str:
    """A value as the user would have written it in TOML."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, (int, float)):
        return repr(value)
    if isinstance(value, dict):
        return "{...}"
    if isinstance(value, list):
        return "[...]"
    return str(value)


def _type_name(value: Any) -> str:
    if isinstance(value, bool):
        return "a boolean"
    if isinstance(value, int):
        return "an integer"
    if isinstance(value, float):
        return "a number"
    if isinstance(value, str):
        return "a string"
    if isinstance(value, dict):
        return "a table"
    if isinstance(value, list):
        return "an array"
    return f"a {type(value).__name__}"


def _closest(word: str, candidates: list[str]) -> str | None:
    close = difflib.get_close_matches(word, candidates, n=1, cutoff=0.6)
    return close[0] if close else None


def _key_suggestion(section: str | None, key: str) -> str | None:
    """Closest known ``section.key`` for a misspelt key: same section first, then any."""
    if section is not None:
        same = _closest(key, list(_BY_SECTION[section]))
        if same:
            return f"{section}.{same}"
    any_key = _closest(key, [q.key for q in PARAMETERS])
    return next((p.name for p in PARAMETERS if p.key == any_key), None)


# --------------------------------------------------------------------------------------------
# Validation
# --------------------------------------------------------------------------------------------


class _Problems:
    """Collects every problem of a file (so one run shows them all), each with its line."""

    def __init__(self, path: str, text: str):
        self.path, self.text = path, text
        self.items: list[tuple[int, str]] = []
        self.suggested: set[str] = set()  # names offered as "did you mean"; not also "missing"

    def add(self, section: str | None, key: str | None, message: str) -> None:
        line = _locate(self.text, section, key)
        self.items.append((line or 10**9, _where(self.path, line) + message))

    def raise_if_any(self) -> None:
        if self.items:
            raise ConfigError([msg for _, msg in sorted(self.items, key=lambda t: t[0])])


def _check_value(p: Param, raw: Any, unit: Unit, problems: _Problems) -> Any:
    """Type- and range-check one raw TOML value; return the SI value or None if bad."""
    where = (p.section, p.key)
    shown = f"{p.name} = {_fmt(raw)}"
    unit_txt = f" ({unit.symbol})" if unit.symbol else ""
    ok_type = (
        isinstance(raw, str) if p.kind is str
        else isinstance(raw, int) and not isinstance(raw, bool) if p.kind is int
        else isinstance(raw, (int, float)) and not isinstance(raw, bool)
    )
    if not ok_type:
        problems.add(*where, f"{shown} has the wrong type: expected {_KIND_NAMES[p.kind]}"
                             f"{unit_txt}, got {_type_name(raw)}")
        return None
    if not p.check.contains(raw):
        extra = ""
        if isinstance(p.check, Choice):
            close = _closest(raw, list(p.check.options))
            extra = f'; did you mean "{close}"?' if close else ""
        what = "is not allowed" if isinstance(p.check, Choice) else "is out of range"
        problems.add(*where, f"{shown} {what}: {p.check.requirement()}{extra}")
        return None
    if p.kind is float:
        return unit.to_si(raw)
    return raw


def _check_gradient(values: dict[str, dict[str, Any]], raw_gradient: dict[str, Any] | None,
                    problems: _Problems) -> None:
    """The two rules that involve more than one key."""
    g = values["gradient"]
    prop, amp = g.get("property"), g.get("amplitude_SI")
    if prop is None or amp is None:
        return
    raw_gradient = raw_gradient or {}
    mean_key = MEAN_KEY[prop]
    if mean_key is None:
        if amp != 0.0:
            problems.add("gradient", "amplitude",
                         f"gradient.amplitude = {_fmt(raw_gradient['amplitude'])} is not allowed "
                         'with gradient.property = "none": must be 0 (or set gradient.property)')
        return
    if "amplitude" not in raw_gradient:
        problems.add("gradient", None,
                     f'gradient.amplitude is missing: required when gradient.property = "{prop}" '
                     f"({_amplitude_unit(prop).symbol}, |amplitude| < "
                     f"substrate.{mean_key})")
        return
    mean_param = _BY_SECTION["substrate"][mean_key]
    mean_si = values["substrate"].get(mean_param.field)
    if mean_si is None:
        return
    if not abs(amp) < mean_si:
        unit = mean_param.unit
        problems.add("gradient", "amplitude",
                     f"gradient.amplitude = {_fmt(raw_gradient['amplitude'])} is out of range: "
                     f"|amplitude| must be < substrate.{mean_key} = {unit.from_si(mean_si):g} "
                     f"{unit.symbol} (the graded property must stay positive)")


def load_toml_text(text: str, path: str) -> dict[str, Any]:
    """tomllib.loads with a syntax error turned into ``ConfigError`` naming file, line, column
    and quoting the line (scene and grid files alike)."""
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        msg = str(exc)
        m = re.search(r"line (\d+)", msg)
        line = int(m.group(1)) if m else None
        lines = text.splitlines()
        quoted = ""
        if line and 1 <= line <= len(lines):
            quoted = f"\n    {line} | {lines[line - 1]}"
        raise ConfigError(f"{_where(path, line)}TOML syntax error: {msg}{quoted}") from None


def parse_scene(text: str, path: str = "<string>") -> Scene:
    """Parse and validate scene-file text. Raises ``ConfigError``."""
    path = str(path)
    return scene_from_data(load_toml_text(text, path), path, text)


def _keyword_data(sections: Mapping[str, Any], keys: Mapping[str, Any]) -> dict[str, Any]:
    """Scene data (as ``tomllib`` gives it) from the keyword form of :class:`Scene`."""
    data: dict[str, Any] = {}
    for name, value in sections.items():
        if value is None:
            continue
        if isinstance(value, (Numerics, Model)):
            value = {p.key: getattr(value, p.field) for p in _BY_SECTION[name].values()}
        elif isinstance(value, Gradient):
            value = value
        elif isinstance(value, Mapping):
            value = dict(value)
        else:
            raise TypeError(f"Scene(): {name} must be a dict"
                            + (", Gradient" if name == "gradient" else "")
                            + (", Numerics" if name == "numerics" else "")
                            + f", not {type(value).__name__}")
        data[name] = value
    rv = keys.pop("relative_variation", None) if "relative_variation" in keys else None
    for key, value in keys.items():
        section = _KEY_SECTION.get(key)
        if section is None:
            close = _closest(key, list(_KEY_SECTION) + ["relative_variation"])
            raise TypeError(f"Scene(): unknown keyword {key!r}"
                            + (f"; did you mean {close!r}?" if close else ""))
        if isinstance(data.get(section), Gradient):
            raise TypeError(f"Scene(): {key}= and gradient=Gradient(...) together")
        data.setdefault(section, {})[key] = value
    if rv is not None:
        if isinstance(data.get("gradient"), Gradient):
            raise TypeError("Scene(): relative_variation= and gradient=Gradient(...) together")
        data.setdefault("gradient", {})["relative_variation"] = rv
    substrate = data.get("substrate", {})
    if isinstance(data.get("gradient"), Gradient):
        data["gradient"] = data["gradient"].section(substrate)
    elif isinstance(data.get("gradient"), dict):
        data["gradient"] = _resolve_relative_variation(data["gradient"], substrate)
    return data


def scene_from_data(data: Mapping[str, Any], path: str = "<string>", text: str = "") -> Scene:
    """Validate already-parsed scene data (the dict ``tomllib`` gives). Raises ``ConfigError``.

    ``text`` is the file the data came from and is used only to find line numbers for
    messages (a sweep grid passes its own text, so errors point at the grid file's lines).
    """
    path = str(path)
    problems = _Problems(path, text)
    section_names = [s.name for s in SECTIONS]

    # unknown sections / top-level keys
    for name, content in data.items():
        if name in _BY_SECTION:
            if not isinstance(content, dict):
                problems.add(None, name, f"{name} = {_fmt(content)} has the wrong type: "
                                         f"expected a table [{name}], got {_type_name(content)}")
            continue
        if isinstance(content, dict):
            close = _closest(name, section_names)
            if close:
                problems.suggested.add(close)
            problems.add(name, None, f"unknown section [{name}]"
                         + (f"; did you mean [{close}]?" if close else ""))
        else:
            close = _key_suggestion(None, name)
            if close:
                problems.suggested.add(close)
            problems.add(None, name, f"unknown top-level key {name} (keys belong in sections)"
                         + (f"; did you mean {close}?" if close else ""))

    # per-key checks, driven by PARAMETERS
    values: dict[str, dict[str, Any]] = {s.name: {} for s in SECTIONS}
    for sec in SECTIONS:
        raw = data.get(sec.name)
        if raw is None:
            if sec.required and sec.name not in problems.suggested:
                needed = ", ".join(p.key for p in _BY_SECTION[sec.name].values()
                                   if p.default is REQUIRED)
                problems.items.append((10**9, f"{path}: section [{sec.name}] is missing "
                                              f"(required; it needs {needed})"))
            raw = {}
        if not isinstance(raw, dict):
            continue
        for key, value in raw.items():
            if key not in _BY_SECTION[sec.name]:
                close = _key_suggestion(sec.name, key)
                if close:
                    problems.suggested.add(close)
                problems.add(sec.name, key, f"unknown key {sec.name}.{key}"
                             + (f"; did you mean {close}?" if close else ""))
        for key, p in _BY_SECTION[sec.name].items():
            if key in raw:
                # gradient.amplitude takes the unit of the graded property (checked just before)
                unit = (p.unit if p.unit is not None
                        else _amplitude_unit(values["gradient"].get("property", "none")))
                si = _check_value(p, raw[key], unit, problems)
                if si is not None:
                    values[sec.name][p.field] = si
            elif p.default is REQUIRED:
                if sec.name in data and p.name not in problems.suggested:
                    unit = f" ({p.unit.symbol})" if p.unit and p.unit.symbol else ""
                    problems.add(sec.name, None,
                                 f"{p.name} is missing: required, {p.description}{unit}, "
                                 f"{p.check.requirement()}")
            else:
                unit = p.unit if p.unit is not None else NONE
                values[sec.name][p.field] = (unit.to_si(p.default) if p.kind is float
                                             else p.default)

    _check_gradient(values, data.get("gradient") if isinstance(data.get("gradient"), dict)
                    else None, problems)
    problems.raise_if_any()

    records = {name: cls(**values[name]) for name, cls in _RECORDS.items()}
    return Scene(**records, source_path=path, source_text=text)


def read_text_file(path: str | Path, what: str = "scene file") -> str:
    """The UTF-8 text of a TOML file; ``ConfigError`` naming the file for anything unreadable."""
    shown = str(path)
    try:
        raw = Path(path).read_bytes()
    except FileNotFoundError:
        raise ConfigError(f"{shown}: no such file") from None
    except IsADirectoryError:
        raise ConfigError(f"{shown}: is a directory, not a {what}") from None
    except OSError as exc:
        raise ConfigError(f"{shown}: cannot read: {exc.strerror or exc}") from None
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = raw[: exc.start].count(b"\n") + 1
        raise ConfigError(f"{shown}:{line}: not valid UTF-8 text (TOML files must be UTF-8)") from None


def load_scene(path: str | Path) -> Scene:
    """Read and validate a scene file. Raises ``ConfigError`` (also for unreadable files)."""
    return parse_scene(read_text_file(path, "scene file"), str(path))


def validate_angle_deg(value: float, name: str) -> float:
    """Check a contact angle given in degrees on the command line: open interval (0, 180)."""
    rng = Range(0.0, 180.0)
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ConfigError(f"{name} = {_fmt(value)} has the wrong type: expected a number (deg)")
    if not rng.contains(value):
        raise ConfigError(f"{name} = {_fmt(value)} is out of range: {rng.requirement()} deg")
    return float(value)


def reference_table_markdown() -> str:
    """The README's configuration reference, rendered from ``PARAMETERS``."""
    rows = ["| key | unit | default | allowed | meaning |", "|---|---|---|---|---|"]
    for p in PARAMETERS:
        unit = "mN/m or kPa" if p.unit is None else (p.unit.symbol or "-")
        if p.default is REQUIRED:
            default = "required"
        elif isinstance(p.default, str):
            default = f'"{p.default}"'
        elif p.kind is float and p.default == 2.0 / 3.0:
            default = "2/3"
        else:
            default = _num(p.default)
        if p.unit is None:
            default = 'required unless property = "none" (then 0)'
            allowed = "\\|a\\| < mean of the graded property"
            meaning = "gradient amplitude a (unit of the graded property)"
        else:
            allowed = p.check.describe()
            meaning = p.description
        rows.append(f"| `{p.name}` | {unit} | {default} | {allowed} | {meaning} |")
    return "\n".join(rows)
