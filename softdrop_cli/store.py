"""Results in user units, and the HDF5 file of one static scene.

One declarative table, ``RESULT_FIELDS``, says how each SI attribute of a ``StaticState`` is
shown to users: its user key, unit, conversion factor and long name. The CLI's table and JSON
output and the HDF5 writer all read it; ``PROFILE_FIELDS`` does the same for the surface profile.

HDF5 layout written by ``write_scene_file``::

    /                      attrs: config_file, config_text, config_resolved_json, mode, status,
                                  message, n_evaluations, wall_time_s, softdrop_version,
                                  python_version, numpy_version, h5py_version, hdf5_version,
                                  created_utc
    /scene/<user key>      scalar datasets (theta_left_deg, ...), attrs units, long_name,
                           error_estimate (same units; NaN if the solver gave none)
    /profile/x_um, u_um, w_um
                           1D datasets on the uniform reference grid, attrs units, long_name

h5py is imported only when a file is written, so the CLI starts fast.
"""

from __future__ import annotations

import errno
import math
import os
import platform
import tempfile
from dataclasses import dataclass
from datetime import datetime, timezone
from pathlib import Path
from typing import Any, Callable

import numpy as np

import softdrop_cli

__all__ = [
    "ResultField",
    "RESULT_FIELDS",
    "PROFILE_FIELDS",
    "OutputPathError",
    "state_to_user",
    "check_output_path",
    "write_scene_file",
]

RAD_TO_DEG = 180.0 / math.pi
M_TO_UM = 1e6


@dataclass(frozen=True)
class ResultField:
    """How one SI quantity is reported: ``user value = SI value * factor``.

    ``si_attr`` is the attribute of the solver's record (and the key of its
    ``error_estimate``); a derived quantity has ``derive`` instead, a function of the record.
    """

    name: str
    si_attr: str | None
    user_key: str
    unit: str
    factor: float
    long_name: str
    derive: Callable[[Any], float] | None = None


RESULT_FIELDS: tuple[ResultField, ...] = (
    ResultField("theta_left", "theta_left_rad", "theta_left_deg", "deg", RAD_TO_DEG,
                "left contact angle"),
    ResultField("theta_right", "theta_right_rad", "theta_right_deg", "deg", RAD_TO_DEG,
                "right contact angle"),
    ResultField("delta_theta", None, "delta_theta_deg", "deg", RAD_TO_DEG,
                "contact-angle asymmetry theta_right - theta_left",
                derive=lambda s: s.theta_right_rad - s.theta_left_rad),
    ResultField("contact_half_width", "contact_half_width_m", "contact_half_width_um", "um",
                M_TO_UM, "contact-line half-width R"),
    ResultField("pressure", "pressure_Pa", "pressure_Pa", "Pa", 1.0,
                "Laplace pressure Pi"),
    ResultField("energy_elastic", "energy_elastic_J_m", "energy_elastic_J_m", "J/m", 1.0,
                "elastic energy per unit length (default form)"),
    ResultField("energy_elastic_volume", "energy_elastic_volume_J_m", "energy_elastic_volume_J_m",
                "J/m", 1.0, "elastic energy per unit length, volume form"),
    ResultField("energy_solid_surface", "energy_solid_surface_J_m", "energy_solid_surface_J_m",
                "J/m", 1.0, "solid surface energy per unit length"),
    ResultField("energy_liquid", "energy_liquid_J_m", "energy_liquid_J_m", "J/m", 1.0,
                "liquid surface energy per unit length"),
    ResultField("energy_total", "energy_total_J_m", "energy_total_J_m", "J/m", 1.0,
                "total energy per unit length"),
    ResultField("ridge_height_left", "ridge_height_left_m", "ridge_height_left_um", "um",
                M_TO_UM, "wetting-ridge height at the left contact line"),
    ResultField("ridge_height_right", "ridge_height_right_m", "ridge_height_right_um", "um",
                M_TO_UM, "wetting-ridge height at the right contact line"),
)

# (index in surface_profile()'s tuple, dataset name, unit, factor from SI, long name)
PROFILE_FIELDS: tuple[tuple[int, str, str, float, str], ...] = (
    (0, "x_um", "um", M_TO_UM, "reference position along the surface"),
    (1, "u_um", "um", M_TO_UM, "tangential surface displacement u(x, h)"),
    (2, "w_um", "um", M_TO_UM, "normal surface displacement w(x, h)"),
)


class OutputPathError(Exception):
    """The output file cannot be written where asked (bad input: checked before solving)."""


def _finite_or_none(x: Any) -> float | None:
    try:
        x = float(x)
    except (TypeError, ValueError):
        return None
    return x if math.isfinite(x) else None


def _error_of(field: ResultField, state: Any, attr: str = "error_estimate") -> float | None:
    """The solver's absolute error estimate for a field, in SI; None if it gave none
    (``attr`` = "model_error_estimate": the modelling error of a first-order result)."""
    errors = getattr(state, attr, None) or {}
    if field.si_attr is not None:
        return _finite_or_none(errors.get(field.si_attr))
    # delta_theta: the solver's own estimate if given, else the triangle-inequality bound
    own = _finite_or_none(errors.get(f"{field.name}_rad"))
    if own is not None:
        return own
    left, right = (_finite_or_none(errors.get(k)) for k in ("theta_left_rad", "theta_right_rad"))
    return None if left is None or right is None else abs(left) + abs(right)


def state_to_user(state: Any) -> tuple[dict[str, float | None], dict[str, float | None]]:
    """(values, error_estimates) in user units, keyed by ``ResultField.user_key``.

    Non-finite numbers become ``None`` (JSON null) rather than NaN.
    """
    values: dict[str, float | None] = {}
    errors: dict[str, float | None] = {}
    for f in RESULT_FIELDS:
        si = f.derive(state) if f.derive is not None else getattr(state, f.si_attr)
        si = _finite_or_none(si)
        values[f.user_key] = None if si is None else si * f.factor
        err = _error_of(f, state)
        errors[f.user_key] = None if err is None else abs(err) * f.factor
    return values, errors


def model_error_to_user(state: Any) -> dict[str, float | None]:
    """The modelling-error estimate of a result (first order: what the expansion in a
    neglects; 0 for the full model and uniform layers), keyed and scaled as the error
    estimates of ``state_to_user``."""
    out: dict[str, float | None] = {}
    for f in RESULT_FIELDS:
        err = _error_of(f, state, "model_error_estimate")
        out[f.user_key] = None if err is None else abs(err) * f.factor
    return out


def check_output_path(path: str | os.PathLike, force: bool = False,
                      inputs: tuple[str | os.PathLike, ...] = ()) -> Path:
    """Refuse, before any work, an output that cannot or may not be written: a directory, a
    missing or read-only directory, an existing file (without ``force``), one of the
    ``inputs``, or a name whose temporary sibling (``.NAME.XXXXXXXX.tmp``, created and removed
    here) cannot be created."""
    out = Path(path)
    parent = out.parent if str(out.parent) else Path(".")
    name_max = 255
    try:
        if out.is_dir():
            raise OutputPathError(f"{out}: is a directory; give a file name such as "
                                  f"{out}/scene.h5")
        if not parent.is_dir():
            raise OutputPathError(f"{out}: output directory {parent} does not exist")
        if not os.access(parent, os.W_OK | os.X_OK):
            raise OutputPathError(f"{out}: output directory {parent} is not writable")
        for given in inputs:
            same = os.path.abspath(out) == os.path.abspath(given)
            if not same and out.exists() and Path(given).exists():
                same = os.path.samefile(out, given)
            if same:
                raise OutputPathError(f"{out}: is an input file of this command ({given}); give "
                                      "the output another name")
        if out.exists() and not force:
            raise OutputPathError(f"{out}: file exists; use --force to overwrite it")
        try:
            name_max = os.pathconf(parent, "PC_NAME_MAX")
        except (OSError, ValueError):
            name_max = 255
        temp_bytes = len(os.fsencode(out.name)) + 14  # ".NAME." + 8 random + ".tmp"
        if temp_bytes > name_max:
            raise OSError(errno.ENAMETOOLONG, "File name too long")
        fd, tmp = tempfile.mkstemp(prefix=f".{out.name}.", suffix=".tmp", dir=parent)
        os.close(fd)
        os.unlink(tmp)
    except OSError as exc:  # a name too long for the filesystem, ...
        if exc.errno == errno.ENAMETOOLONG:
            raise OutputPathError(
                f"{_short(out)}: file name too long ({len(os.fsencode(out.name))} bytes): the "
                f"temporary name .NAME.XXXXXXXX.tmp written first needs 14 more, the limit in "
                f"{_short(parent)} is {name_max} bytes; give a shorter name") from None
        raise OutputPathError(f"{_short(out)}: cannot write there: {exc.strerror or exc}") from None
    return out


def _short(path: Path) -> str:
    """A path for a message: very long names abbreviated."""
    text = str(path)
    return text if len(text) <= 80 else f"{text[:40]}...{text[-20:]}"


def _versions() -> dict[str, str]:
    import h5py

    return {
        "softdrop_version": softdrop_cli.__version__,
        "python_version": platform.python_version(),
        "numpy_version": np.__version__,
        "h5py_version": h5py.version.version,
        "hdf5_version": h5py.version.hdf5_version,
    }


def write_scene_file(
    path: str | os.PathLike,
    *,
    state: Any,
    scene: Any,
    mode: str,
    wall_time_s: float,
    force: bool = False,
) -> Path:
    """Write one scene's results and surface profile to HDF5, atomically.

    The file is written under a temporary name in the target directory and then moved into
    place, so a reader never sees a half-written file. Without ``force`` an existing file is
    never replaced, even one that appeared while the solver ran.
    """
    import h5py

    from softdrop_cli.results import linear_theory_of_state, with_note
    from softdrop_cli.sweep.store import h5_text

    out = check_output_path(path, force)
    values, errors = state_to_user(state)
    model_errors = model_error_to_user(state)
    lt = linear_theory_of_state(state, scene.substrate.thickness_m)
    x_m, u_m, w_m = (np.asarray(a, dtype=float) for a in state.surface_profile())
    profile = (x_m, u_m, w_m)

    fd, tmp_name = tempfile.mkstemp(prefix=f".{out.name}.", suffix=".tmp", dir=out.parent)
    os.close(fd)
    tmp = Path(tmp_name)
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes 0600; give the file the usual permissions
    try:
        with h5py.File(tmp, "w") as h5:
            attrs = h5.attrs
            attrs["config_file"] = h5_text(scene.source_path)
            attrs["config_text"] = h5_text(scene.source_text)
            attrs["config_resolved_json"] = scene.resolved_json()
            attrs["mode"] = mode
            attrs["status"] = h5_text(state.status)
            attrs["message"] = h5_text(with_note(state.message, lt["note"]))
            attrs["linear_theory"] = lt["linear_theory"] or ""
            attrs["n_evaluations"] = int(state.n_evaluations)
            attrs["wall_time_s"] = float(wall_time_s)
            attrs["gradient_model_used"] = str(getattr(state, "gradient_model_used", "uniform"))
            for key, value in _versions().items():
                attrs[key] = value
            attrs["created_utc"] = datetime.now(timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")

            grp = h5.create_group("scene")
            for f in RESULT_FIELDS:
                v, e = values[f.user_key], errors[f.user_key]
                ds = grp.create_dataset(f.user_key, data=math.nan if v is None else v)
                ds.attrs["units"] = f.unit
                ds.attrs["long_name"] = f.long_name
                ds.attrs["error_estimate"] = math.nan if e is None else e
                m = model_errors[f.user_key]
                ds.attrs["model_error_estimate"] = math.nan if m is None else m
            ratio = lt["linear_theory_ratio"]
            ds = grp.create_dataset("linear_theory_ratio", data=math.nan if ratio is None else ratio)
            ds.attrs["units"] = "1"
            ds.attrs["long_name"] = ("largest ridge height over the layer thickness or the contact "
                                     "half-width, max(H/h, H/R)")
            ds.attrs["linear_theory"] = lt["linear_theory"] or ""
            ds.attrs["error_estimate"] = math.nan

            prof = h5.create_group("profile")
            for index, name, unit, factor, long_name in PROFILE_FIELDS:
                ds = prof.create_dataset(name, data=profile[index] * factor)
                ds.attrs["units"] = unit
                ds.attrs["long_name"] = long_name
        if force:
            os.replace(tmp, out)
        else:
            _move_no_clobber(tmp, out)
    finally:
        if tmp.exists():
            tmp.unlink()
    return out


def _move_no_clobber(tmp: Path, out: Path) -> None:
    """Move ``tmp`` to ``out`` unless ``out`` exists (atomic where hard links work)."""
    try:
        os.link(tmp, out)  # fails if out exists, atomically
    except FileExistsError:
        raise OutputPathError(f"{out}: file exists; use --force to overwrite it") from None
    except OSError:  # filesystem without hard links
        if out.exists():
            raise OutputPathError(f"{out}: file exists; use --force to overwrite it") from None
        os.replace(tmp, out)
        return
    tmp.unlink()
