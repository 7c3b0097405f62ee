"""Reading result files for ``softdrop figures`` and ``softdrop report`` (HDF5 only, no physics).

Three kinds of file are recognised by their contents, never by their names (the readers live
next to their writers in :mod:`softdrop_cli.io`):

* sweep files (``softdrop sweep``; root attribute ``softdrop_format = "softdrop-sweep/1"``),
* scene files (``softdrop scene --out``; groups ``/scene`` and ``/profile``),
* benchmark files (``python -m softdrop_cli.bench --out``; ``softdrop_format = "softdrop-bench/1"``).

:func:`load` reads them all into plain records (:class:`SweepData`, :class:`SceneData`,
:class:`BenchData`); files it cannot read are listed in ``Inventory.problems`` and skipped.

Which files feed which panel is decided by what a file varies (its axes):

* ``asymmetry`` / ``velocity`` sweeps whose axes are the gradient's amplitude (``amplitude`` or
  ``relative_variation``) and optionally the mean of the graded property: Fig. dalpha (a, b) and
  Fig. velplots;
* ``threshold`` sweeps whose only axis is the mean of the graded property: Fig. dalpha (c, d);
* every other sweep (e.g. an axis over ``surface_stiffness_k2``, or none) is used by the report's
  modelling-choice section only.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Iterable

import numpy as np

from softdrop_cli.io.bench_file import BenchData, is_bench_file, read_bench_file
from softdrop_cli.io.scene_file import SceneData, is_scene_file, read_scene_file
from softdrop_cli.io.sweep_file import SweepData, max_slope_factor, is_sweep_file, read_sweep_file
from softdrop_cli.schema import GRADED_PROPERTIES, THRESHOLD

__all__ = [
    "MEAN_KEY", "PROPERTY_LABEL", "PROPERTY_UNIT", "SweepData", "SceneData", "BenchData",
    "Inventory", "Series", "load", "asymmetry_series", "threshold_series", "velocity_series",
    "max_slope_factor", "NOT_AVAILABLE",
]

NOT_AVAILABLE = "not available"

# the mean of each graded property: the scene key (section substrate), its unit and label,
# from the one table of graded properties
MEAN_KEY = {name: g.mean_key for name, g in GRADED_PROPERTIES.items()}
PROPERTY_UNIT = {name: g.unit for name, g in GRADED_PROPERTIES.items()}
PROPERTY_LABEL = {name: g.label for name, g in GRADED_PROPERTIES.items()}
AMPLITUDE_AXES = ("amplitude", "relative_variation")


@dataclass
class Inventory:
    sweeps: list[SweepData] = field(default_factory=list)
    scenes: list[SceneData] = field(default_factory=list)
    benches: list[BenchData] = field(default_factory=list)
    problems: list[str] = field(default_factory=list)
    #: the functional whose sweeps ``of`` returns (model.energy): the figures and the claims
    #: are drawn and judged per functional, never mixing two
    energy: str = "paper"

    def of(self, kind: str, prop: str | None = None, model: str = "answer",
           energy: str | None = None) -> list[SweepData]:
        """Sweeps of a kind (and graded property) under the functional ``energy`` (default:
        the inventory's, ``self.energy``; "any" for all).  ``model``: "answer" (default) the
        sweeps the figures and claims use, solved with gradient_model auto or full;
        "first_order" the paper's expansion (for the first-order-vs-full table); "any"."""
        energy = self.energy if energy is None else energy

        def keep(s):
            if energy != "any" and s.energy_functional != energy:
                return False
            if model == "any":
                return True
            return (s.gradient_model == "first_order") == (model == "first_order")

        return [s for s in self.sweeps if s.kind == kind and (prop is None or s.prop == prop)
                and keep(s)]

    def for_energy(self, energy: str) -> "Inventory":
        """The same files, with ``of`` (so every series, figure panel and claim) under the
        functional ``energy``."""
        return dataclasses.replace(self, energy=energy)

    def functionals(self) -> list[str]:
        """The functionals of the sweeps, in the order of ``ENERGY_FUNCTIONALS``."""
        from softdrop_cli.physics.params import ENERGY_FUNCTIONALS

        present = {s.energy_functional for s in self.sweeps}
        return [e for e in ENERGY_FUNCTIONALS if e in present]


def load(paths: Iterable[str]) -> Inventory:
    """Read every file; unreadable or unknown files go to ``problems`` (never raises)."""
    import h5py

    inv = Inventory()
    for path in paths:
        path = str(path)
        try:
            with h5py.File(path, "r") as h5:
                if is_sweep_file(h5):
                    inv.sweeps.append(read_sweep_file(path, h5))
                elif is_bench_file(h5):
                    inv.benches.append(read_bench_file(path, h5))
                elif is_scene_file(h5):
                    inv.scenes.append(read_scene_file(path, h5))
                else:
                    inv.problems.append(f"{path}: not a softdrop sweep, scene or bench file; skipped")
        except Exception as exc:  # noqa: BLE001 - a bad file is reported, the rest is used
            inv.problems.append(f"{path}: cannot read ({type(exc).__name__}: {exc}); skipped")
    return inv


# --------------------------------------------------------------------------------------------
# series: one curve per mean of the graded property
# --------------------------------------------------------------------------------------------


@dataclass
class Series:
    """One curve: x, y (and its error) against the mean of the graded property."""

    mean: float
    x: np.ndarray
    y: np.ndarray
    y_err: np.ndarray
    status: np.ndarray
    extra: dict[str, np.ndarray] = field(default_factory=dict)
    sources: list[str] = field(default_factory=list)

    @property
    def ok(self) -> np.ndarray:
        return self.status == "ok"


def _by_mean(files: list[SweepData], x_of, y_name: str, extra: dict | None = None) -> list[Series]:
    """Group the points of ``files`` by the mean of the graded property, merge, sort by x.

    ``extra``: name -> function(file) -> N-D array, carried along point by point.
    """
    extra = extra or {}
    groups: dict[float, dict[str, list]] = {}
    for f in files:
        mean = f.mean().ravel()
        x = x_of(f).ravel()
        y = f.data.get(y_name, np.full(f.shape, np.nan)).ravel()
        e = f.data.get(f"{y_name}_error", np.full(f.shape, np.nan)).ravel()
        st = f.status.ravel()
        ex = {k: np.asarray(fn(f), float).ravel() for k, fn in extra.items()}
        for i in range(mean.size):
            g = groups.setdefault(round(float(mean[i]), 12), {"x": [], "y": [], "e": [], "s": [],
                                                              "src": set(), **{k: [] for k in extra}})
            g["x"].append(x[i]); g["y"].append(y[i]); g["e"].append(e[i]); g["s"].append(st[i])
            g["src"].add(f.path)
            for k in extra:
                g[k].append(ex[k][i])
    out = []
    for mean in sorted(groups):
        g = groups[mean]
        x = np.asarray(g["x"], float)
        keep = _unique_points(x, np.asarray(g["s"], object))
        out.append(Series(mean, x[keep], np.asarray(g["y"], float)[keep],
                          np.asarray(g["e"], float)[keep], np.asarray(g["s"], object)[keep],
                          {k: np.asarray(g[k], float)[keep] for k in extra}, sorted(g["src"])))
    return out


def _unique_points(x: np.ndarray, status: np.ndarray) -> list[int]:
    """Indices sorting x, one per value: the same point in two files (e.g. a zoomed grid, or a
    rerun) is kept once, preferring an ok result, then a non-failure, then file order."""
    rank = np.array([0 if s == "ok" else 2 if s in ("failed", "not_converged", "pending") else 1
                     for s in status])
    order = np.lexsort((np.arange(x.size), rank, x))
    return [int(j) for n, j in enumerate(order) if n == 0 or x[j] != x[order[n - 1]]]


def _field(name: str):
    return lambda f: f.data.get(name, np.full(f.shape, np.nan))


def _curve_file(f: SweepData, prop: str) -> bool:
    """A file of the paper's curves: varies the amplitude (and the mean) only, a >= 0 (signed
    mirror pairs are the functionals comparison's, ``mirror_pairs``)."""
    return (f.varies_only((MEAN_KEY[prop], *AMPLITUDE_AXES))
            and any(a in f.axes for a in AMPLITUDE_AXES)
            and not bool(np.any(f.amplitude() < 0)))


def asymmetry_series(inv: Inventory, prop: str) -> tuple[list[Series], list[SweepData]]:
    """Delta theta (deg) against |a|/mean, per mean (Fig. dalpha a, b)."""
    files = [f for f in inv.of("asymmetry", prop) if _curve_file(f, prop)]
    return _by_mean(files, lambda f: f.relative_variation(), "delta_theta_deg",
                    {"amplitude": lambda f: f.amplitude()}), files


def threshold_series(inv: Inventory, prop: str) -> tuple[Series | None, list[SweepData]]:
    """Threshold max slope against the mean (Fig. dalpha c, d): one series, x = the mean.

    ``extra`` holds relative_variation, amplitude (unit of the property), delta_theta (deg at the
    threshold) and their ``_error``s.
    """
    files = [f for f in inv.of("threshold", prop) if f.axes == [MEAN_KEY[prop]]]
    if not files:
        return None, []
    names = {"y": THRESHOLD.field("threshold_max_slope_per_um").dataset(prop),
             "relative_variation": "threshold_relative_variation",
             "amplitude": THRESHOLD.field("threshold_amplitude").dataset(prop),
             "delta_theta": "delta_theta_at_threshold_deg"}
    cols: dict[str, list] = {"x": [], "status": []}
    for f in files:
        cols["x"].append(f.mean().ravel())
        cols["status"].append(f.status.ravel())
        for key, name in names.items():
            for k, n in ((key, name), (f"{key}_error", f"{name}_error")):
                cols.setdefault(k, []).append(f.data.get(n, np.full(f.shape, np.nan)).ravel())
    x = np.concatenate(cols["x"])
    keep = _unique_points(x, np.concatenate(cols["status"]).astype(object))
    c = {k: np.concatenate(v)[keep] for k, v in cols.items()}
    extra = {k: v.astype(float) for k, v in c.items() if k not in ("x", "y", "y_error", "status")}
    return Series(math.nan, c["x"].astype(float), c["y"].astype(float), c["y_error"].astype(float),
                  c["status"].astype(object), extra, sorted(f.path for f in files)), files


def velocity_series(inv: Inventory, prop: str, dissipation: str) -> tuple[list[Series], list[SweepData]]:
    """Speed (um/s) against the max slope, per mean (Fig. velplots), one dissipation convention."""
    files = [f for f in inv.of("velocity", prop)
             if f.scene.get("motion", {}).get("dissipation", "full") == dissipation
             and _curve_file(f, prop)]
    return _by_mean(files, lambda f: f.max_slope(), "velocity_um_s",
                    {"amplitude": lambda f: np.abs(f.amplitude()),
                     "delta_theta_deg": _field("delta_theta_deg")}), files
