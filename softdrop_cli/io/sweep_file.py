"""The HDF5 file of a sweep: the writer, ``softdrop show``'s summary, the figure reader and
:func:`open_sweep` (an ``xarray.Dataset``).

Layout (``N`` = number of axes, the grid's shape ``(n_1, ..., n_N)`` in file order)::

    /                         attrs: softdrop_format = "softdrop-sweep/1", sweep_name, sweep_kind,
                              grid_file, grid_text (raw TOML), grid_hash, config_resolved_json,
                              n_points, n_done, n_failed, status_counts_json, complete (0/1),
                              started_utc, finished_utc, wall_time_s, workers, backend,
                              scheduler, host, fft_backend, fft_effort, fft_threads, versions
                              (softdrop, python, numpy, scipy, h5py, hdf5, pyfftw, fftw, joblib),
                              status_codes_json
    /<kind>/                  one group per sweep kind (e.g. /scene)
        <axis key>            1-D coordinate per axis (user units), a dimension scale;
                              attrs units, long_name, toml_key
        amplitude             (only if the grid gives relative_variation) the gradient
                              amplitude of each point, N-D, attrs units, long_name, input = 1
        <field>               N-D float64 result per column of the kind's schema
                              (``softdrop_cli.schema``); attrs units, long_name
        <field>_error         N-D absolute error estimate (same units); NaN = no estimate
        status                N-D int8: the code table is in the attrs status_codes_json,
                              flag_values and flag_meanings
        message               N-D string: the solver's message or the exception
        wall_time_s           N-D seconds per point (in its worker)

Result values are NaN only where a computed quantity is undefined (a failed point) or, in the
file of an unfinished sweep (``complete = 0``), where ``status == 0`` (pending). The file is
written under a temporary name and renamed into place: a reader never sees a half-written file.

Kinds with a ``linear_theory_ratio`` field also get ``linear_theory``, an N-D string
("valid" | "strained" | "outside", "" where not computed) from the ratio (``softdrop_cli.linear_theory``).

Every string is stored as valid UTF-8 without NUL: a NUL becomes the four characters ``\x00``
and text that is not UTF-8 (e.g. a file name in another encoding) is backslash-escaped, so no
string can make a write fail after the compute.
"""

from __future__ import annotations

import json
import math
import os
import platform
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterable

import numpy as np

from softdrop_cli.io.atomic import atomic_write
from softdrop_cli.io.hdf5 import decode, h5_text, versions
from softdrop_cli.schema import GRADED_PROPERTIES
from softdrop_cli.sweep.kinds import STATUS_CODE, STATUSES, Kind

__all__ = ["SWEEP_FORMAT", "ResultTable", "write_sweep_file", "read_summary", "SweepData",
           "read_sweep_file", "is_sweep_file", "open_sweep"]

SWEEP_FORMAT = "softdrop-sweep/1"


def _status_attrs() -> dict[str, Any]:
    return {
        "status_codes_json": json.dumps({s.name: {"code": s.code, "meaning": s.meaning,
                                                  "failure": s.failure} for s in STATUSES}),
        "flag_values": np.array([s.code for s in STATUSES], dtype=np.int8),
        "flag_meanings": " ".join(s.name for s in STATUSES),
    }


class ResultTable:
    """The finished points of a sweep, column by column (compact: ~30 floats per point).

    ``put(i, record)`` takes a journal record; ``i in table`` says whether point ``i`` is done.
    """

    def __init__(self, kind: Kind, n: int):
        self.kind, self.n = kind, n
        self.values = {f.name: np.full(n, np.nan) for f in kind.fields}
        self.errors = {f.name: np.full(n, np.nan) for f in kind.fields if f.has_error}
        self.status = np.zeros(n, dtype=np.int8)
        self.message = np.full(n, "", dtype=object)
        self.wall_time_s = np.full(n, np.nan)
        self._done = 0

    def put(self, i: int, rec: dict[str, Any]) -> None:
        if self.status[i] == 0:
            self._done += 1
        for f in self.kind.fields:
            self.values[f.name][i] = rec["values"].get(f.name, math.nan)
            if f.has_error:
                self.errors[f.name][i] = rec["error_estimate"].get(f.name, math.nan)
        self.status[i] = STATUS_CODE[rec["status"]]
        self.message[i] = rec["message"]
        self.wall_time_s[i] = rec["wall_time_s"]

    def __contains__(self, i: int) -> bool:
        return bool(self.status[i] != 0)

    def __len__(self) -> int:
        return self._done

    def counts(self) -> dict[str, int]:
        by_code = np.bincount(self.status, minlength=max(s.code for s in STATUSES) + 1)
        return {s.name: int(by_code[s.code]) for s in STATUSES}


def write_sweep_file(path: str | os.PathLike, *, grid: Any, table: ResultTable,
                     meta: dict[str, Any], dry_run: bool = False) -> Path:
    """Write (or atomically replace) the sweep file from the table of finished points.

    ``meta`` holds the run's root attributes (started_utc, finished_utc, workers, backend, ...).
    ``dry_run``: write the whole file under its temporary name, then remove it (the check
    before any work that the real write will succeed).
    """
    import h5py

    out = Path(path)
    kind = table.kind
    shape = grid.shape
    n = grid.size
    values, errors, status, message, wall = (table.values, table.errors, table.status,
                                             table.message, table.wall_time_s)
    counts = table.counts()
    n_failed = sum(counts[s.name] for s in STATUSES if s.failure)

    def write(tmp: Path) -> None:
        with h5py.File(tmp, "w") as h5:
            a = h5.attrs
            a["softdrop_format"] = SWEEP_FORMAT
            a["sweep_name"] = h5_text(grid.name)
            a["sweep_kind"] = kind.name
            a["grid_file"] = h5_text(grid.path)
            a["grid_text"] = h5_text(grid.text)
            a["grid_hash"] = grid.grid_hash
            a["config_resolved_json"] = json.dumps(grid.resolved_config(), indent=2)
            # the functional every point minimised, and whether --energy chose it over the
            # grid file's [model] energy ("" if not)
            a["energy_functional"] = grid.energy_functional
            a["energy_option"] = grid.energy_option
            a["n_points"] = n
            a["n_done"] = len(table)
            a["n_failed"] = n_failed
            a["status_counts_json"] = json.dumps(counts)
            a["complete"] = int(len(table) == n)
            for key, value in meta.items():
                a[key] = "" if value is None else (h5_text(value) if isinstance(value, str)
                                                   else value)
            a["host"] = h5_text(platform.node())
            for key, value in versions().items():
                a[key] = h5_text(value)
            a["status_codes_json"] = _status_attrs()["status_codes_json"]

            grp = h5.create_group(kind.name)
            grp.attrs["description"] = kind.description
            scales = []
            for axis in grid.axes:
                ds = grp.create_dataset(axis.name, data=np.asarray(axis.values))
                ds.attrs["units"] = axis.units
                ds.attrs["long_name"] = axis.long_name
                ds.attrs["toml_key"] = axis.full_key
                ds.make_scale(axis.name)
                scales.append(ds)

            def put(name: str, data: np.ndarray, attrs: dict[str, Any], **kw: Any) -> None:
                ds = grp.create_dataset(name, data=data.reshape(shape), **kw)
                for key, value in attrs.items():
                    ds.attrs[key] = value
                for dim, scale in enumerate(scales):
                    ds.dims[dim].attach_scale(scale)

            for name, (data, units, long_name) in grid.derived_inputs().items():
                put(name, data, {"units": units, "long_name": long_name, "input": 1})
            for f in kind.fields:
                put(f.name, values[f.name], {"units": f.unit, "long_name": f.long_name})
                if f.has_error:
                    put(f"{f.name}_error", errors[f.name],
                        {"units": f.unit, "long_name": f"absolute error estimate of {f.long_name}"})
            put("status", status, {"long_name": "point status (see flag_meanings)",
                                   **_status_attrs()})
            put("message", np.array([h5_text(m) for m in message], dtype=object),
                {"long_name": "solver message or exception"}, dtype=h5py.string_dtype("utf-8"))
            if "linear_theory_ratio" in values:
                from softdrop_cli.linear_theory import linear_theory_verdict

                verdict = np.array([linear_theory_verdict(r) if s else "" for r, s in
                                    zip(values["linear_theory_ratio"], status)], dtype=object)
                put("linear_theory", verdict, {"long_name": "validity of the linear theory "
                                               "(valid, strained, outside; see "
                                               "linear_theory_ratio)"},
                    dtype=h5py.string_dtype("utf-8"))
            put("wall_time_s", wall, {"units": "s", "long_name": "wall time of the point in its worker"})

    return atomic_write(out, write, fsync=True, dry_run=dry_run)


def read_summary(path: str | os.PathLike, max_failures: int = 10) -> dict[str, Any]:
    """What ``softdrop show`` prints: grid, statuses, timing, provenance (JSON-able)."""
    import h5py

    with h5py.File(path, "r") as h5:
        a = h5.attrs
        if a.get("softdrop_format") != SWEEP_FORMAT:
            raise ValueError(f"not a softdrop sweep file (no softdrop_format = {SWEEP_FORMAT!r})")
        skip = {"grid_text", "config_resolved_json", "status_counts_json", "status_codes_json"}
        attrs = {k: (v.item() if isinstance(v, np.generic) else v)
                 for k, v in a.items() if k not in skip}
        grp = h5[str(a["sweep_kind"])]
        config = json.loads(a["config_resolved_json"])
        codes = json.loads(a["status_codes_json"])
        name_of = {v["code"]: k for k, v in codes.items()}
        failure_codes = [v["code"] for v in codes.values() if v["failure"]]

        axes = []
        for ax in config["axes"]:
            v = grp[ax["name"]][()]
            axes.append({"key": ax["key"], "name": ax["name"], "units": ax["units"],
                         "size": int(v.size), "min": v.min().item(), "max": v.max().item()})
        wall = np.asarray(grp["wall_time_s"][()]).reshape(-1)
        done = wall[np.isfinite(wall)]
        timing = {
            "sweep_wall_time_s": float(a.get("wall_time_s", math.nan)),
            "points_timed": int(done.size),
            "point_wall_time_total_s": float(done.sum()),
            "point_wall_time_mean_s": float(done.mean()) if done.size else None,
            "point_wall_time_median_s": float(np.median(done)) if done.size else None,
            "point_wall_time_max_s": float(done.max()) if done.size else None,
        }
        shape = grp["status"].shape
        status = np.asarray(grp["status"][()]).reshape(-1)
        messages = np.asarray(grp["message"].asstr()[()], dtype=object).reshape(-1)
        bad = np.flatnonzero(np.isin(status, failure_codes))
        failures = []
        for flat in bad[:max_failures]:
            mi = np.unravel_index(int(flat), shape) if shape else ()
            failures.append({
                "index": int(flat),
                "point": {ax["name"]: grp[ax["name"]][mi[d]].item()
                          for d, ax in enumerate(config["axes"])},
                "status": name_of[int(status[flat])],
                "message": str(messages[flat]),
            })
        fields = [name for name, obj in grp.items()
                  if isinstance(obj, h5py.Dataset) and name not in {ax["name"] for ax in axes}]
        counts = json.loads(a["status_counts_json"])
    return {
        "file": str(path),
        "attrs": attrs,
        "axes": axes,
        "status_counts": counts,
        "timing": timing,
        "datasets": fields,
        "failures": failures,
        "n_failures": int(bad.size),
    }


# --------------------------------------------------------------------------------------------
# reading for figures and reports
# --------------------------------------------------------------------------------------------


def max_slope_factor(profile: str, length_um: float) -> float:
    """max |g~'| of the gradient profile, per um (2/(pi L) for the paper's arctan)."""
    from softdrop_cli.physics.profiles import max_slope  # a closed form, not a solve

    return float(max_slope(profile, float(length_um)))


def is_sweep_file(h5: Any) -> bool:
    """Whether an open HDF5 file is a sweep file."""
    return decode(h5.attrs.get("softdrop_format", "")) == SWEEP_FORMAT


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
    def energy_functional(self) -> str:
        """model.energy of the sweep, the functional every point minimised ("paper" for files
        written before it existed)."""
        return str(self.scene.get("model", {}).get("energy", "paper"))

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
        return self.grid(GRADED_PROPERTIES[self.prop].mean_key)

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


def read_sweep_file(path: str | os.PathLike, h5: Any = None) -> SweepData:
    """Read a sweep file into a :class:`SweepData` (``h5``: the file already open)."""
    import h5py

    if h5 is None:
        with h5py.File(path, "r") as opened:
            return read_sweep_file(path, opened)
    path = str(path)

    a = h5.attrs
    kind = decode(a["sweep_kind"])
    config = json.loads(decode(a["config_resolved_json"]))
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
        units[name] = decode(obj.attrs.get("units", ""))
    for n in axes:
        units[n] = decode(grp[n].attrs.get("units", ""))
    codes = json.loads(decode(grp["status"].attrs["status_codes_json"]))
    name_of = {v["code"]: k for k, v in codes.items()}
    raw = np.asarray(grp["status"][()])
    status = np.vectorize(lambda c: name_of.get(int(c), "unknown"), otypes=[object])(raw) \
        if raw.size else raw.astype(object)
    message = np.asarray(grp["message"].asstr()[()], dtype=object).reshape(raw.shape)
    return SweepData(path, kind, decode(a.get("sweep_name", Path(path).stem)), config["scene"], axes,
                     [ax["key"] for ax in config["axes"]], coords, data, units,
                     status.reshape(raw.shape), message, bool(int(a.get("complete", 0))),
                     {k: (v.item() if isinstance(v, np.generic) else v) for k, v in a.items()
                      if k not in ("grid_text",)})


def open_sweep(path: str | os.PathLike) -> Any:
    """A sweep file as an ``xarray.Dataset``, loaded into memory (the file is closed again).

    Parameters
    ----------
    path : str or path-like
        A file written by ``softdrop sweep`` (or :func:`softdrop_cli.run_sweep`).

    Returns
    -------
    xarray.Dataset
        The group of the sweep's kind: one dimension and coordinate per axis (user units), a
        variable per result column (attribute ``units``, ``long_name``), its ``<name>_error``,
        ``status`` (int8 codes, ``flag_meanings``), ``message`` and ``wall_time_s``. The file's
        root attributes (``sweep_kind``, ``grid_hash``, ``complete``, versions, ...) are the
        dataset's attributes.

    Raises
    ------
    ValueError
        If the file is not a softdrop sweep file.
    """
    import h5py
    import xarray as xr

    with h5py.File(path, "r") as h5:
        if not is_sweep_file(h5):
            raise ValueError(f"{path}: not a softdrop sweep file (no softdrop_format = "
                             f"{SWEEP_FORMAT!r})")
        kind = decode(h5.attrs["sweep_kind"])
        root = {k: (v.item() if isinstance(v, np.generic) else v) for k, v in h5.attrs.items()}
    with xr.open_dataset(path, group=kind, engine="h5netcdf") as ds:
        loaded = ds.load()
    loaded.attrs = {**root, **loaded.attrs}
    return loaded
