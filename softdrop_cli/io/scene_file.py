"""The HDF5 file of one static state (``softdrop scene --out``, ``StateRecord.save``).

Layout (the datasets of ``/scene`` are the fields of :data:`softdrop_cli.schema.STATE` with
``hdf5 = True``, the profile those of :data:`softdrop_cli.schema.PROFILE`)::

    /                      attrs: config_file, config_text, config_resolved_json, mode, status,
                                  message, linear_theory, n_evaluations, wall_time_s,
                                  gradient_model_used, softdrop_version, python_version,
                                  numpy_version, h5py_version, hdf5_version, created_utc
    /scene/<field>         scalar datasets (theta_left_deg, ..., linear_theory_ratio), attrs
                           units, long_name, error_estimate (same units; NaN if the solver gave
                           none), model_error_estimate (fields with an estimate)
    /profile/x_um, u_um, w_um
                           1D datasets on the uniform reference grid, attrs units, long_name

The file has no format attribute: it is recognised by its two groups ``/scene`` and
``/profile``.
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass
from datetime import datetime, timezone
from pathlib import Path
from typing import Any

import numpy as np

from softdrop_cli import schema as S
from softdrop_cli.io.atomic import atomic_write
from softdrop_cli.io.hdf5 import SCENE_VERSION_KEYS, decode, h5_text, versions
from softdrop_cli.io.paths import check_output_path

__all__ = ["write_scene_file", "read_scene_file", "SceneData", "is_scene_file"]


def _nan(x: float | None) -> float:
    return math.nan if x is None else x


def write_scene_file(path: str | os.PathLike, record: Any, *, force: bool = False) -> Path:
    """Write one state (a :class:`~softdrop_cli.records.StateRecord`) and its surface profile.

    Parameters
    ----------
    path : str or path-like
        The ``.h5`` file.
    record : StateRecord
        The state, its scene, mode and wall time.
    force : bool
        Replace an existing file; without it an existing file is never replaced, even one that
        appeared while the solver ran (:class:`~softdrop_cli.io.paths.OutputPathError`).

    Returns
    -------
    pathlib.Path
    """
    import h5py

    out = check_output_path(path, force)
    scene, state = record.scene, record.raw
    profile = record.profile()
    lt = record.linear_theory
    stamp = {k: v for k, v in versions().items() if k in SCENE_VERSION_KEYS}

    def write(tmp: Path) -> None:
        with h5py.File(tmp, "w") as h5:
            attrs = h5.attrs
            attrs["config_file"] = h5_text(scene.source_path)
            attrs["config_text"] = h5_text(scene.source_text)
            attrs["config_resolved_json"] = scene.resolved_json()
            attrs["mode"] = record.mode
            attrs["status"] = h5_text(record.status)
            attrs["message"] = h5_text(record.message)
            attrs["linear_theory"] = lt["linear_theory"] or ""
            attrs["n_evaluations"] = int(state.n_evaluations)
            attrs["wall_time_s"] = float(record.wall_time_s)
            attrs["gradient_model_used"] = record.gradient_model_used
            attrs["energy_functional"] = record.energy_functional
            for key in SCENE_VERSION_KEYS:
                attrs[key] = stamp[key]
            attrs["created_utc"] = datetime.now(timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")

            grp = h5.create_group("scene")
            for f in S.STATE:
                if not f.hdf5:
                    continue
                ds = grp.create_dataset(f.name, data=_nan(f.user_value(record)))
                ds.attrs["units"] = f.unit
                ds.attrs["long_name"] = f.long_name
                if f.name == "linear_theory_ratio":
                    ds.attrs["linear_theory"] = lt["linear_theory"] or ""
                ds.attrs["error_estimate"] = _nan(f.user_error(record))
                if f.has_error:
                    ds.attrs["model_error_estimate"] = _nan(
                        f.user_error(record, "model_error_estimate"))

            prof = h5.create_group("profile")
            for f in S.PROFILE:
                ds = prof.create_dataset(f.name, data=profile[f.name])
                ds.attrs["units"] = f.unit
                ds.attrs["long_name"] = f.long_name

    return atomic_write(out, write, overwrite=force)


# --------------------------------------------------------------------------------------------
# reading
# --------------------------------------------------------------------------------------------


@dataclass
class SceneData:
    """One scene file, read back: the resolved scene (user units), the ``/scene`` values and
    their error estimates, the status and the surface profile (um)."""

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


def is_scene_file(h5: Any) -> bool:
    """Whether an open HDF5 file is a scene file."""
    return "profile" in h5 and "scene" in h5


def read_scene_file(path: str | os.PathLike, h5: Any = None) -> SceneData:
    """Read a scene file (``h5``: the file already open)."""
    if h5 is None:
        import h5py

        with h5py.File(path, "r") as opened:
            return read_scene_file(path, opened)
    config = json.loads(decode(h5.attrs["config_resolved_json"]))
    scene = config.get("scene", config)
    values, errors = {}, {}
    for key, ds in h5["scene"].items():
        values[key] = float(ds[()])
        errors[key] = float(ds.attrs.get("error_estimate", math.nan))
    prof = h5["profile"]
    return SceneData(str(path), scene, values, errors, decode(h5.attrs.get("status", "ok")),
                     *(np.asarray(prof[f.name][()], float) for f in S.PROFILE))
