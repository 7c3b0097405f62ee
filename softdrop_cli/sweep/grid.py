"""Grid files: a scene file whose numeric values may be lists or ranges, plus a [sweep] section.

::

    [sweep]
    kind = "scene"                # "scene" | "asymmetry" | "threshold" | "velocity"
    name = "modulus-area"         # default: the file name without .toml
    max_points = 100000           # refuse larger grids (--max-points overrides)

    [substrate]
    shear_modulus_kPa = [0.5, 1, 2]                                    # a list ...
    surface_energy_mN_m = { start = 20, stop = 60, num = 5 }           # ... or a range table
    thickness_um = { start = 10, stop = 100, num = 4, spacing = "log" }

    [gradient]
    property = "surface_energy"
    relative_variation = [0.1, 0.2]   # instead of amplitude: amplitude = rv * mean (exactly one)

The grid is the full factorial product of the axes, in file order (C order: the last axis
varies fastest). Every point is validated by the scene validator of :mod:`softdrop_cli.config`
(messages point at the grid file's lines) before any work starts.

Hashes: a point's hash is the SHA-256 of the canonical JSON (sorted keys, shortest round-trip
floats) of its kind and its validated scene (SI records, defaults filled in); the grid hash
covers the kind, the axes and all point hashes. They are stable across runs, processes and
machines, and change when any resolved input (a default included) changes.
"""

from __future__ import annotations

import difflib
import hashlib
import itertools
import json
import math
import re
import unicodedata
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Iterator

import numpy as np

from softdrop_cli import config
from softdrop_cli.config import (
    MEAN_KEY,
    read_text_file,
    PARAMETERS,
    SECTIONS,
    ConfigError,
    Scene,
    scene_from_data,
)
from softdrop_cli.numerics.memory import human_bytes, memory_available_bytes
from softdrop_cli.sweep.kinds import KINDS, kind_problem

__all__ = ["Axis", "SweepGrid", "load_grid", "parse_grid", "check_energy_option", "canonical_json", "DEFAULT_MAX_POINTS",
           "MEMORY_PER_POINT_BYTES", "memory_available_bytes"]

DEFAULT_MAX_POINTS = 100_000
MAX_PROBLEMS = 20  # distinct per-point problems shown before validation stops
# Peak memory of the writer process per grid point (measured with tracemalloc on a 20 000-point
# scene grid: point hash 120 B, result table 220 B, an HDF5 write 1.6 KB transient, a resume's
# parsed journal records 5.5 KB), rounded up; plus a fixed base for the interpreter and its
# libraries. A grid whose estimate exceeds the memory available is refused before any array
# of it exists.
MEMORY_PER_POINT_BYTES = 8192
MEMORY_BASE_BYTES = 300 * 2**20
PROGRESS_EVERY_POINTS = 2000  # validation calls its progress callback this often
RANGE_KEYS = ("start", "stop", "num", "spacing")
SPACINGS = ("linear", "log")

_PARAM = {(p.section, p.key): p for p in PARAMETERS}
_SECTION_NAMES = [s.name for s in SECTIONS]
# grid-only key: gradient amplitude as a fraction of the mean of the graded property
RELATIVE_VARIATION = ("gradient", "relative_variation")
_RV_RANGE = config.Range(-1.0, 1.0)
_SWEEP_KEYS = ("kind", "name", "max_points")


def canonical_json(obj: Any) -> str:
    """Sorted keys, no whitespace, shortest round-trip floats; NaN refused."""
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), allow_nan=False)


def _sha256(text: str) -> str:
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


@dataclass(frozen=True)
class Axis:
    """One swept key: its values (user units) in file order."""

    section: str
    key: str
    values: tuple[Any, ...]
    units: str
    long_name: str

    @property
    def name(self) -> str:
        """Dataset / dimension name in the HDF5 file: the bare key (unique across sections)."""
        return self.key

    @property
    def full_key(self) -> str:
        return f"{self.section}.{self.key}"

    def __len__(self) -> int:
        return len(self.values)


@dataclass
class SweepGrid:
    """A validated grid. Points are built on demand (:meth:`point`); hashes are kept."""

    path: str
    text: str
    kind: str
    name: str
    max_points: int
    axes: tuple[Axis, ...]
    base: dict[str, dict[str, Any]]      # scalar raw values (user units) of the non-axis keys
    hashes: list[str] = field(default_factory=list)
    grid_hash: str = ""
    energy_option: str = ""              # --energy, overriding [model] energy ("" if not given)

    @property
    def energy_functional(self) -> str:
        """The functional every point minimises: ``--energy`` if given, else the grid's
        ``[model] energy`` (default "paper"); ``model.energy`` cannot be swept."""
        if self.energy_option:
            return self.energy_option
        model = self.base.get("model")
        value = model.get("energy", "paper") if isinstance(model, dict) else "paper"
        return value if isinstance(value, str) else "paper"

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(len(a) for a in self.axes)

    @property
    def size(self) -> int:
        return math.prod(self.shape)

    def index_of(self) -> dict[str, int]:
        return {h: i for i, h in enumerate(self.hashes)}

    def multi_index(self, i: int) -> tuple[int, ...]:
        return tuple(int(k) for k in np.unravel_index(i, self.shape)) if self.axes else ()

    def point_data(self, i: int) -> dict[str, dict[str, Any]]:
        """The raw scene data of point ``i`` (as if read from a scene file)."""
        return _point_data(self.base, self.axes, [a.values[k] for a, k in
                                                  zip(self.axes, self.multi_index(i))])

    def point(self, i: int) -> dict[str, Any]:
        """The picklable, JSON-able point dict handed to ``run_point``."""
        scene = scene_from_data(self.point_data(i), self.path, self.text)
        return {
            "kind": self.kind,
            "index": i,
            "hash": self.hashes[i] if self.hashes else _point_hash(self.kind, scene),
            "grid_file": self.path,
            "scene": scene.resolved_dict(),
        }

    def derived_inputs(self) -> dict[str, tuple[np.ndarray, str, str]]:
        """Inputs computed per point rather than given: name -> (flat values, units, long name).

        Today the gradient amplitude when the grid gives ``relative_variation``.
        """
        grad = self.base.get("gradient")
        uses_rv = (isinstance(grad, dict) and "relative_variation" in grad) or any(
            (a.section, a.key) == RELATIVE_VARIATION for a in self.axes)
        if not uses_rv:
            return {}
        prop = grad.get("property", "none") if isinstance(grad, dict) else "none"
        units = config._amplitude_unit(prop).symbol or "1"
        amp = np.array([self.point_data(i)["gradient"]["amplitude"] for i in range(self.size)],
                       dtype=float)
        return {"amplitude": (amp, units, "gradient amplitude a = relative_variation x mean of "
                                          f"substrate.{MEAN_KEY[prop]}")}

    def describe(self) -> str:
        """``3 x 4 = 12 points over shear_modulus_kPa (3), area_um2 (4)``."""
        if not self.axes:
            return "1 point (no axes)"
        dims = " x ".join(str(len(a)) for a in self.axes)
        over = ", ".join(f"{a.full_key} ({len(a)})" for a in self.axes)
        total = f"{self.size} point" + ("s" if self.size != 1 else "")
        return (f"{dims} = {total} over {over}" if len(self.axes) > 1 else f"{total} over {over}")

    def resolved_config(self) -> dict[str, Any]:
        """The resolved grid (user units, defaults filled in), axes as lists; JSON-able."""
        scene = scene_from_data(self.point_data(0), self.path, self.text).resolved_dict()
        for a in self.axes:
            if (a.section, a.key) != RELATIVE_VARIATION:
                scene[a.section][a.key] = list(a.values)
        rv = self.base.get("gradient", {}).get("relative_variation")
        if rv is not None or any((a.section, a.key) == RELATIVE_VARIATION for a in self.axes):
            axis = next((a for a in self.axes if (a.section, a.key) == RELATIVE_VARIATION), None)
            mean_key = MEAN_KEY[scene["gradient"]["property"]]
            scene["gradient"]["relative_variation"] = list(axis.values) if axis else rv
            scene["gradient"]["amplitude"] = f"relative_variation * substrate.{mean_key}"
        return {
            "sweep": {"kind": self.kind, "name": self.name, "max_points": self.max_points},
            "axes": [{"key": a.full_key, "name": a.name, "units": a.units, "size": len(a)}
                     for a in self.axes],
            "scene": scene,
            "n_points": self.size,
            "grid_hash": self.grid_hash,
        }


def _point_hash(kind: str, scene: Scene) -> str:
    """Hash of the kind and the validated scene's SI records (every value, defaults included)."""
    records = {s.name: vars(getattr(scene, s.name)) for s in SECTIONS}
    return _sha256(canonical_json({"kind": kind, "scene_si": records}))


def _point_data(base: dict[str, dict[str, Any]], axes: tuple[Axis, ...],
                values: list[Any]) -> dict[str, dict[str, Any]]:
    data = {sec: (dict(content) if isinstance(content, dict) else content)
            for sec, content in base.items()}
    for axis, v in zip(axes, values):
        data.setdefault(axis.section, {})[axis.key] = v
    grad = data.get("gradient")
    if isinstance(grad, dict) and "relative_variation" in grad:
        rv = grad.pop("relative_variation")
        mean_key = MEAN_KEY.get(grad.get("property", "none"))
        mean = data.get("substrate", {}).get(mean_key) if mean_key else None
        if isinstance(mean, (int, float)) and not isinstance(mean, bool):
            grad["amplitude"] = float(rv) * float(mean)
    return data


# --------------------------------------------------------------------------------------------
# Parsing and validation
# --------------------------------------------------------------------------------------------


class _Problems:
    def __init__(self, path: str, text: str):
        self.path, self.text = path, text
        self.items: list[tuple[int, str]] = []
        self.bad_keys: set[str] = set()  # keys whose own problem is reported (filter echoes)

    def add(self, section: str | None, key: str | None, message: str) -> None:
        line = config._locate(self.text, section, key)
        self.items.append((line or 10**9, config._where(self.path, line) + message))
        if section and key:
            self.bad_keys.add(f"{section}.{key}")

    def extend_from(self, exc: ConfigError) -> None:
        for msg in exc.problems:
            if any(re.search(rf"\b{re.escape(k)}\b", msg) for k in self.bad_keys):
                continue  # e.g. "x is missing" for an axis already reported as bad
            m = re.match(rf"{re.escape(self.path)}:(\d+):", msg)
            self.items.append((int(m.group(1)) if m else 10**9, msg))

    def raise_if_any(self) -> None:
        if self.items:
            seen: dict[str, None] = {}
            for _, msg in sorted(self.items, key=lambda t: t[0]):
                seen.setdefault(msg)
            raise ConfigError(list(seen))


def _unit_symbol(p: config.Param, prop: str) -> str:
    unit = config._amplitude_unit(prop) if p.unit is None else p.unit
    return unit.symbol or "1"


def _is_number(v: Any, kind: type) -> bool:
    if isinstance(v, bool):
        return False
    if kind is int:
        return isinstance(v, int)
    return isinstance(v, (int, float))


def _expand_range(name: str, table: dict[str, Any], kind: type, section: str, key: str,
                  problems: _Problems) -> list[Any] | None:
    shown = f"{name} = {{...}}"
    bad = False
    for k in table:
        if k not in RANGE_KEYS:
            close = difflib.get_close_matches(k, RANGE_KEYS, n=1)
            problems.add(section, key, f"{shown}: unknown key '{k}' in a range table"
                         + (f"; did you mean '{close[0]}'?" if close else "")
                         + " (a range table has start, stop, num and optionally spacing)")
            bad = True
    if kind is not float:
        problems.add(section, key, f"{shown}: a range table needs a number-valued key; "
                                   f"{name} takes {config._KIND_NAMES[kind]}, give a list")
        return None
    for k in ("start", "stop", "num"):
        if k not in table:
            problems.add(section, key, f"{shown}: range key '{k}' is missing "
                                       "(a range table has start, stop, num and optionally spacing)")
            bad = True
    if bad:
        return None
    start, stop, num = table["start"], table["stop"], table["num"]
    spacing = table.get("spacing", "linear")
    for k, v in (("start", start), ("stop", stop)):
        if not _is_number(v, float) or not math.isfinite(v):
            problems.add(section, key, f"{name}.{k} = {config._fmt(v)} has the wrong type: "
                                       f"expected a finite number, got {config._type_name(v)}")
            bad = True
    if not (isinstance(num, int) and not isinstance(num, bool)):
        problems.add(section, key, f"{name}.num = {config._fmt(num)} has the wrong type: "
                                   f"expected an integer >= 1, got {config._type_name(num)}")
        bad = True
    elif num < 1:
        problems.add(section, key, f"{name}.num = {num} is out of range: must be an integer >= 1 "
                                   "(an axis needs at least one value)")
        bad = True
    if spacing not in SPACINGS:
        problems.add(section, key, f"{name}.spacing = {config._fmt(spacing)} is not allowed: "
                                   'must be one of "linear", "log"')
        bad = True
    if bad:
        return None
    if num > 1 and start == stop:
        problems.add(section, key, f"{name}: start = stop = {config._fmt(start)} with num = {num} "
                                   "repeats one value; use num = 1 or a list")
        return None
    if spacing == "log":
        if not (start > 0 and stop > 0):
            problems.add(section, key, f'{name}: spacing = "log" needs start > 0 and stop > 0 '
                                       f"(got start = {config._fmt(start)}, "
                                       f"stop = {config._fmt(stop)})")
            return None
        values = np.geomspace(float(start), float(stop), num)
    else:
        values = np.linspace(float(start), float(stop), num)
    return [float(v) for v in values]  # numpy puts both ends exactly


def _axis_values(section: str, key: str, raw: Any, kind: type, problems: _Problems
                 ) -> list[Any] | None:
    name = f"{section}.{key}"
    if isinstance(raw, dict):
        return _expand_range(name, raw, kind, section, key, problems)
    if not raw:
        problems.add(section, key, f"{name} = [] is an empty axis: give at least one value")
        return None
    bad = [i for i, v in enumerate(raw, start=1) if not _is_number(v, kind)]
    if bad:
        v = raw[bad[0] - 1]
        problems.add(section, key, f"{name} = [...]: value {bad[0]} ({config._fmt(v)}) has the "
                                   f"wrong type: expected {config._KIND_NAMES[kind]}, "
                                   f"got {config._type_name(v)}")
        return None
    values = [float(v) if kind is float else int(v) for v in raw]
    repeated = sorted({v for v in values if values.count(v) > 1})
    if repeated:
        problems.add(section, key, f"{name} = [...]: values repeat ({', '.join(map(config._num, repeated))}); "
                                   "each value of an axis must appear once")
        return None
    return values


def _parse_sweep_section(raw: Any, path: str, problems: _Problems) -> tuple[Any, Any, Any]:
    stem = Path(path).stem if path not in ("", "<string>") else "sweep"
    if raw is None:
        problems.items.append((0, f"{path}: section [sweep] is missing (required; it needs kind = "
                                  + " | ".join(f'"{k}"' for k in KINDS) + ")"))
        return None, stem, DEFAULT_MAX_POINTS
    if not isinstance(raw, dict):
        problems.add(None, "sweep", f"sweep = {config._fmt(raw)} has the wrong type: expected a "
                                    f"table [sweep], got {config._type_name(raw)}")
        return None, stem, DEFAULT_MAX_POINTS
    for k in raw:
        if k not in _SWEEP_KEYS:
            close = difflib.get_close_matches(k, _SWEEP_KEYS, n=1)
            problems.add("sweep", k, f"unknown key sweep.{k}"
                         + (f"; did you mean sweep.{close[0]}?" if close else "")
                         + " ([sweep] takes kind, name, max_points)")
    kind = raw.get("kind")
    if kind is None:
        problems.add("sweep", None, "sweep.kind is missing: required, one of "
                     + ", ".join(f'"{k}"' for k in KINDS))
    elif not isinstance(kind, str):
        problems.add("sweep", "kind", f"sweep.kind = {config._fmt(kind)} has the wrong type: "
                                      f"expected a string, got {config._type_name(kind)}")
        kind = None
    else:
        why = kind_problem(kind)
        if why is not None:
            problems.add("sweep", "kind", why)
            kind = None
    name = raw.get("name", stem)
    if not isinstance(name, str) or not name.strip():
        problems.add("sweep", "name", f"sweep.name = {config._fmt(name)} is not allowed: "
                                      "must be a non-empty string")
    elif any(unicodedata.category(c) == "Cc" for c in name):
        problems.add("sweep", "name", f"sweep.name = {config._fmt(name)} is not allowed: "
                                      "must not contain control characters such as NUL (the "
                                      "name is stored in the HDF5 file)")
        name = ""
    max_points = raw.get("max_points", DEFAULT_MAX_POINTS)
    if not (isinstance(max_points, int) and not isinstance(max_points, bool)) or max_points < 1:
        problems.add("sweep", "max_points", f"sweep.max_points = {config._fmt(max_points)} is not "
                                            "allowed: must be an integer >= 1")
        max_points = DEFAULT_MAX_POINTS
    return kind, name, max_points


def _planned_lengths(data: dict[str, Any]) -> list[int]:
    """The length of every axis, read from the lists' lengths and the ranges' ``num`` (no
    expansion); axes whose length cannot be read (a bad ``num``) are left out, their own
    problem is reported later."""
    lengths = []
    for section, content in data.items():
        if section not in _SECTION_NAMES or not isinstance(content, dict):
            continue
        for key, raw in content.items():
            p = _PARAM.get((section, key))
            numeric = (section, key) == RELATIVE_VARIATION or (p is not None and p.kind is not str)
            if not numeric:
                continue
            if isinstance(raw, list) and raw:
                lengths.append(len(raw))
            elif isinstance(raw, dict):
                num = raw.get("num")
                if isinstance(num, int) and not isinstance(num, bool) and num >= 1:
                    lengths.append(num)
    return lengths


def _memory_problem(size: int, lengths: list[int]) -> str | None:
    """Why a grid of ``size`` points cannot be held by the writer process, or None."""
    available = memory_available_bytes()
    need = MEMORY_BASE_BYTES + size * MEMORY_PER_POINT_BYTES
    if available is None or need <= available:
        return None
    dims = " x ".join(map(str, lengths)) or "1"
    return (f"the grid has {size} points ({dims}): holding its results needs about "
            f"{human_bytes(need)} in the writer process (~{MEMORY_PER_POINT_BYTES // 1024} KB "
            f"per point), more than the {human_bytes(available)} of memory available; split the "
            "grid into smaller sweeps")


def check_energy_option(energy: Any, option: str = "--energy") -> str:
    """``energy`` if it is one of the functionals, else ConfigError naming ``option`` and the
    allowed values."""
    from softdrop_cli.physics.params import ENERGY_FUNCTIONALS

    if not (isinstance(energy, str) and energy in ENERGY_FUNCTIONALS):
        raise ConfigError([f"{option} {energy}: unknown energy functional; allowed "
                           f"{', '.join(ENERGY_FUNCTIONALS)}"])
    return energy


def parse_grid(text: str, path: str = "<string>", *, max_points: int | None = None,
               progress: Callable[[int, int], None] | None = None,
               energy: str | None = None) -> SweepGrid:
    """Parse and fully validate a grid file's text (every point). Raises ``ConfigError``.

    ``max_points`` (from ``--max-points``) overrides ``[sweep] max_points``; ``energy`` (from
    ``--energy``) overrides ``[model] energy`` at every point (so it enters the point hashes
    and the grid hash: a journal of another functional does not resume). The grid's size
    is computed from the axis lengths before any axis is expanded, and refused if it exceeds the
    limit or the memory available. ``progress(done, total)`` is called before the per-point
    validation starts and then every ``PROGRESS_EVERY_POINTS`` points.
    """
    path = str(path)
    if energy is not None:
        check_energy_option(energy)
    data = config.load_toml_text(text, path)
    if energy is not None:
        model = data.get("model")
        if isinstance(model, dict):
            model["energy"] = energy
        elif model is None:
            data["model"] = {"energy": energy}
        # a malformed [model] section is left for the scene validator to report

    problems = _Problems(path, text)
    kind, name, file_max = _parse_sweep_section(data.pop("sweep", None), path, problems)
    limit = max_points if max_points is not None else file_max

    # --- the grid's size from the axis lengths alone (no axis is expanded before it is known)
    planned = _planned_lengths(data)
    planned_size = math.prod(planned)
    if planned_size > limit:
        dims = " x ".join(map(str, planned))
        problems.add("sweep", None, f"the grid has {planned_size} points ({dims}), more than the "
                                    f"limit of {limit} (set [sweep] max_points or --max-points "
                                    "to allow it)")
        problems.raise_if_any()
    memory_problem = _memory_problem(planned_size, planned)
    if memory_problem:
        problems.add("sweep", None, memory_problem)
        problems.raise_if_any()

    # --- split axes from scalars
    prop = data.get("gradient", {}).get("property", "none") if isinstance(
        data.get("gradient"), dict) else "none"
    prop = prop if isinstance(prop, str) and prop in MEAN_KEY else "none"
    axes: list[Axis] = []
    base: dict[str, Any] = {}
    for section, content in data.items():
        if section not in _SECTION_NAMES or not isinstance(content, dict):
            base[section] = content  # the scene validator reports it
            continue
        base[section] = {}
        for key, raw in content.items():
            p = _PARAM.get((section, key))
            if (section, key) == RELATIVE_VARIATION:
                kind_, unit, long_name = float, "1", "gradient amplitude / mean of the graded property"
            elif p is not None:
                kind_, unit, long_name = p.kind, _unit_symbol(p, prop), p.description
            else:
                base[section][key] = raw  # unknown key: the scene validator reports it
                continue
            if not isinstance(raw, (list, dict)):
                base[section][key] = raw
                continue
            if kind_ is str:
                problems.add(section, key, f"{section}.{key} = {config._fmt(raw)} cannot be swept: "
                                           "only numeric keys take a list or a range table "
                                           f"({section}.{key} is a string)")
                continue
            values = _axis_values(section, key, raw, kind_, problems)
            if values is not None:
                axes.append(Axis(section, key, tuple(values), unit, long_name))

    # --- gradient: exactly one of amplitude and relative_variation
    grad = data.get("gradient") if isinstance(data.get("gradient"), dict) else {}
    has_amp, has_rv = "amplitude" in grad, "relative_variation" in grad
    if has_rv:
        if MEAN_KEY.get(prop) is None:
            problems.add("gradient", "relative_variation",
                         "gradient.relative_variation is not allowed with gradient.property = "
                         '"none" (set gradient.property to "surface_energy" or "shear_modulus")')
        elif has_amp:
            problems.add("gradient", "relative_variation",
                         "gradient.amplitude and gradient.relative_variation are both given: "
                         "give exactly one of them")
        rv_axis = next((a for a in axes if (a.section, a.key) == RELATIVE_VARIATION), None)
        rv_values = rv_axis.values if rv_axis else (
            [grad["relative_variation"]] if not isinstance(grad["relative_variation"], (list, dict))
            else [])
        for v in rv_values:
            shown = f"gradient.relative_variation = {config._fmt(v)}"
            if not _is_number(v, float):
                problems.add("gradient", "relative_variation",
                             f"{shown} has the wrong type: expected a number, "
                             f"got {config._type_name(v)}")
                break
            if not _RV_RANGE.contains(v):
                problems.add("gradient", "relative_variation",
                             f"{shown} is out of range: must be in (-1, 1) "
                             "(the graded property must stay positive)")
                break
    elif MEAN_KEY.get(prop) is not None and not has_amp:
        problems.add("gradient", None,
                     f'gradient.amplitude is missing: with gradient.property = "{prop}" give '
                     "exactly one of gradient.amplitude or gradient.relative_variation")
        problems.bad_keys.add("gradient.amplitude")

    axes_t = tuple(axes)
    size = math.prod(len(a) for a in axes_t)
    if size > limit:
        dims = " x ".join(str(len(a)) for a in axes_t)
        problems.add("sweep", None, f"the grid has {size} points ({dims}), more than the limit of "
                                    f"{limit} (set [sweep] max_points or --max-points to allow it)")
        problems.raise_if_any()

    grid = SweepGrid(path=path, text=text, kind=kind or "", name=name if isinstance(name, str) else "",
                max_points=limit, axes=axes_t, base=base, energy_option=energy or "")

    # --- every point through the scene validator (and the kind's own check)
    structural = bool(problems.items)
    check = KINDS[kind].check if kind in KINDS else None
    n_points = 1 if structural else size
    hashes: list[str] = []
    distinct: set[str] = set()
    iterator: Iterator[tuple[Any, ...]] = (
        iter([tuple(a.values[0] for a in axes_t)]) if structural
        else itertools.product(*(a.values for a in axes_t)))
    if progress is not None:
        progress(0, n_points)
    for count, values in enumerate(itertools.islice(iterator, n_points)):
        if progress is not None and count and count % PROGRESS_EVERY_POINTS == 0:
            progress(count, n_points)
        try:
            scene = scene_from_data(_point_data(base, axes_t, list(values)), path, text)
            if check is not None:
                check(scene)
        except ConfigError as exc:
            new = [m for m in exc.problems if m not in distinct]
            distinct.update(new)
            if new:
                problems.extend_from(ConfigError(new))
            if len(distinct) >= MAX_PROBLEMS:
                problems.items.append((10**9, f"{path}: (more problems may follow; "
                                              f"stopped after {MAX_PROBLEMS})"))
                break
            continue
        if not structural:
            hashes.append(_point_hash(kind or "", scene))
    problems.raise_if_any()

    grid.hashes = hashes
    grid.grid_hash = _sha256(canonical_json({
        "format": 1,
        "kind": grid.kind,
        "axes": [[a.full_key, list(a.values)] for a in axes_t],
        "points": _sha256("".join(hashes)),
    }))
    return grid


def load_grid(path: str | Path, *, max_points: int | None = None,
              progress: Callable[[int, int], None] | None = None,
              energy: str | None = None) -> SweepGrid:
    """Read and validate a grid file (``energy``: as ``parse_grid``). Raises ``ConfigError``
    (also for unreadable files)."""
    if energy is not None:
        check_energy_option(energy)      # before the file is even read
    return parse_grid(read_text_file(path, "grid file"), str(path), max_points=max_points,
                      progress=progress, energy=energy)
