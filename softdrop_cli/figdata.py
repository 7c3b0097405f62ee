"""Reading result files for ``softdrop figures`` and ``softdrop report`` (HDF5 only, no physics).

Three kinds of file are recognised by their contents, never by their names:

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

import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterable

import numpy as np

__all__ = [
    "MEAN_KEY", "PROPERTY_LABEL", "PROPERTY_UNIT", "SweepData", "SceneData", "BenchData",
    "Inventory", "Series", "load", "asymmetry_series", "threshold_series", "velocity_series",
    "max_slope_factor", "NOT_AVAILABLE",
]

SWEEP_FORMAT = "softdrop-sweep/1"
BENCH_FORMAT = "softdrop-bench/1"
NOT_AVAILABLE = "not available"

# the mean of each graded property: the scene key (section substrate) and its unit
MEAN_KEY = {"surface_energy": "surface_energy_mN_m", "shear_modulus": "shear_modulus_kPa"}
PROPERTY_UNIT = {"surface_energy": "mN/m", "shear_modulus": "kPa"}
PROPERTY_LABEL = {"surface_energy": "surface energy", "shear_modulus": "stiffness (shear modulus)"}
AMPLITUDE_AXES = ("amplitude", "relative_variation")


def max_slope_factor(profile: str, length_um: float) -> float:
    """max |g~'| of the gradient profile, per um (2/(pi L) for the paper's arctan)."""
    from softdrop_cli.physics.profiles import max_slope  # a closed form, not a solve

    return float(max_slope(profile, float(length_um)))


def _s(x: Any) -> str:
    return x.decode() if isinstance(x, bytes) else str(x)


@dataclass
class SweepData:
    """One sweep file: its kind, resolved scene (user units), axes and result arrays."""

    path: str
    kind: str
    name: str
    scene: dict[str, Any]                       # resolved scene; axis values as lists
    axes: list[str]                             # axis dataset names, in file order
    axis_keys: list[str]                        # their TOML keys (substrate.shear_modulus_kPa)
    coords: dict[str, np.ndarray]
    data: dict[str, np.ndarray]                 # every N-D float dataset of the kind's group
    units: dict[str, str]
    status: np.ndarray                          # N-D status names (str)
    message: np.ndarray                         # N-D messages (str)
    complete: bool
    attrs: dict[str, Any] = field(default_factory=dict)

    @property
    def prop(self) -> str:
        return str(self.scene.get("gradient", {}).get("property", "none"))

    @property
    def gradient_model(self) -> str:
        """numerics.gradient_model of the sweep ("auto" for files written before it existed)."""
        return str(self.scene.get("numerics", {}).get("gradient_model", "auto"))

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(self.status.shape)

    def fixed(self, section: str, key: str) -> Any:
        """A scene value that is not an axis (None if it is one or absent)."""
        v = self.scene.get(section, {}).get(key)
        return None if isinstance(v, list) else v

    def grid(self, name: str) -> np.ndarray:
        """An axis or a fixed scene value broadcast over the grid (float N-D)."""
        if name in self.coords:
            dim = self.axes.index(name)
            shape = [1] * len(self.axes)
            shape[dim] = -1
            return np.broadcast_to(self.coords[name].reshape(shape), self.shape).astype(float)
        for section in self.scene.values():
            if isinstance(section, dict) and name in section and not isinstance(section[name], list):
                return np.full(self.shape, float(section[name]))
        raise KeyError(name)

    def mean(self) -> np.ndarray:
        """The mean of the graded property at every point (its unit)."""
        return self.grid(MEAN_KEY[self.prop])

    def amplitude(self) -> np.ndarray:
        """The gradient amplitude at every point (unit of the graded property)."""
        if "amplitude" in self.data:
            return np.asarray(self.data["amplitude"], float)
        if "amplitude" in self.coords:
            return self.grid("amplitude")
        rv = self.scene.get("gradient", {}).get("relative_variation")
        if rv is not None and not isinstance(rv, list):
            return float(rv) * self.mean()
        return self.grid("amplitude")

    def relative_variation(self) -> np.ndarray:
        return np.abs(self.amplitude()) / self.mean()

    def max_slope(self) -> np.ndarray:
        """Maximum slope a max|g~'| of the gradient (property unit per um)."""
        g = self.scene["gradient"]
        return np.abs(self.amplitude()) * max_slope_factor(g.get("profile", "arctan"),
                                                           g.get("length_um", 50.0))

    def varies_only(self, allowed: Iterable[str]) -> bool:
        return set(self.axes) <= set(allowed)

    def failures(self) -> list[str]:
        """Distinct messages of failed / not converged points."""
        bad = np.isin(self.status, ["failed", "not_converged", "pending"])
        return sorted({str(m) if str(m) else str(s) for m, s in zip(self.message[bad], self.status[bad])})


@dataclass
class SceneData:
    """One ``softdrop scene --out`` file."""

    path: str
    scene: dict[str, Any]
    values: dict[str, float]
    errors: dict[str, float]
    status: str
    x_um: np.ndarray
    u_um: np.ndarray
    w_um: np.ndarray

    @property
    def prop(self) -> str:
        g = self.scene.get("gradient", {})
        return str(g.get("property", "none")) if float(g.get("amplitude", 0) or 0) != 0 else "none"


@dataclass
class BenchData:
    path: str
    tables: dict[str, dict[str, np.ndarray]]    # benchmark -> column -> values
    titles: dict[str, str]
    header: str


@dataclass
class Inventory:
    sweeps: list[SweepData] = field(default_factory=list)
    scenes: list[SceneData] = field(default_factory=list)
    benches: list[BenchData] = field(default_factory=list)
    problems: list[str] = field(default_factory=list)

    def of(self, kind: str, prop: str | None = None, model: str = "answer") -> list[SweepData]:
        """Sweeps of a kind (and graded property).  ``model``: "answer" (default) the sweeps
        the figures and claims use, solved with gradient_model auto or full; "first_order"
        the paper's expansion (for the first-order-vs-full table); "any"."""
        def keep(s):
            if model == "any":
                return True
            return (s.gradient_model == "first_order") == (model == "first_order")

        return [s for s in self.sweeps if s.kind == kind and (prop is None or s.prop == prop)
                and keep(s)]


def _read_sweep(path: str, h5: Any) -> SweepData:
    import h5py

    a = h5.attrs
    kind = _s(a["sweep_kind"])
    config = json.loads(_s(a["config_resolved_json"]))
    grp = h5[kind]
    axes = [ax["name"] for ax in config["axes"]]
    coords = {n: np.asarray(grp[n][()], float) for n in axes}
    data, units = {}, {}
    for name, obj in grp.items():
        if not isinstance(obj, h5py.Dataset) or name in axes or name in ("status", "message"):
            continue
        if obj.dtype.kind not in "biuf":  # string datasets (linear_theory): not a number
            continue
        data[name] = np.asarray(obj[()], float)
        units[name] = _s(obj.attrs.get("units", ""))
    for n in axes:
        units[n] = _s(grp[n].attrs.get("units", ""))
    codes = json.loads(_s(grp["status"].attrs["status_codes_json"]))
    name_of = {v["code"]: k for k, v in codes.items()}
    raw = np.asarray(grp["status"][()])
    status = np.vectorize(lambda c: name_of.get(int(c), "unknown"), otypes=[object])(raw) \
        if raw.size else raw.astype(object)
    message = np.asarray(grp["message"].asstr()[()], dtype=object).reshape(raw.shape)
    return SweepData(path, kind, _s(a.get("sweep_name", Path(path).stem)), config["scene"], axes,
                     [ax["key"] for ax in config["axes"]], coords, data, units,
                     status.reshape(raw.shape), message, bool(int(a.get("complete", 0))),
                     {k: (v.item() if isinstance(v, np.generic) else v) for k, v in a.items()
                      if k not in ("grid_text",)})


def _read_scene(path: str, h5: Any) -> SceneData:
    config = json.loads(_s(h5.attrs["config_resolved_json"]))
    scene = config.get("scene", config)
    values, errors = {}, {}
    for key, ds in h5["scene"].items():
        values[key] = float(ds[()])
        errors[key] = float(ds.attrs.get("error_estimate", math.nan))
    prof = h5["profile"]
    return SceneData(path, scene, values, errors, _s(h5.attrs.get("status", "ok")),
                     np.asarray(prof["x_um"][()], float), np.asarray(prof["u_um"][()], float),
                     np.asarray(prof["w_um"][()], float))


def _read_bench(path: str, h5: Any) -> BenchData:
    tables, titles = {}, {}
    for name, grp in h5.items():
        cols = json.loads(_s(grp.attrs.get("columns_json", "[]"))) or list(grp)
        table = {}
        for c in cols:
            ds = grp[c]
            table[c] = (np.asarray(ds.asstr()[()], dtype=object) if ds.dtype.kind in "OSU"
                        else np.asarray(ds[()], float))
        tables[name] = table
        titles[name] = _s(grp.attrs.get("title", name))
    return BenchData(path, tables, titles, _s(h5.attrs.get("header", "")))


def load(paths: Iterable[str]) -> Inventory:
    """Read every file; unreadable or unknown files go to ``problems`` (never raises)."""
    import h5py

    inv = Inventory()
    for path in paths:
        path = str(path)
        try:
            with h5py.File(path, "r") as h5:
                fmt = _s(h5.attrs.get("softdrop_format", ""))
                if fmt == SWEEP_FORMAT:
                    inv.sweeps.append(_read_sweep(path, h5))
                elif fmt == BENCH_FORMAT:
                    inv.benches.append(_read_bench(path, h5))
                elif "profile" in h5 and "scene" in h5:
                    inv.scenes.append(_read_scene(path, h5))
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


def asymmetry_series(inv: Inventory, prop: str) -> tuple[list[Series], list[SweepData]]:
    """Delta theta (deg) against |a|/mean, per mean (Fig. dalpha a, b)."""
    files = [f for f in inv.of("asymmetry", prop)
             if f.varies_only((MEAN_KEY[prop], *AMPLITUDE_AXES))
             and any(a in f.axes for a in AMPLITUDE_AXES)]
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
    unit = "mN_m" if prop == "surface_energy" else "kPa"
    names = {"y": f"threshold_max_slope_{unit}_per_um",
             "relative_variation": "threshold_relative_variation",
             "amplitude": f"threshold_amplitude_{unit}",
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
             and f.varies_only((MEAN_KEY[prop], *AMPLITUDE_AXES))
             and any(a in f.axes for a in AMPLITUDE_AXES)]
    return _by_mean(files, lambda f: f.max_slope(), "velocity_um_s",
                    {"amplitude": lambda f: np.abs(f.amplitude()),
                     "delta_theta_deg": _field("delta_theta_deg")}), files
