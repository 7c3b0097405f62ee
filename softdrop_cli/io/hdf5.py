"""What every softdrop HDF5 writer shares (h5py is imported on use)."""

from __future__ import annotations

import math
import platform
from typing import Any

import numpy as np

__all__ = ["h5_text", "versions", "SCENE_VERSION_KEYS", "decode"]

# the versions a scene file records (a sweep file records all of ``versions()``)
SCENE_VERSION_KEYS = ("softdrop_version", "python_version", "numpy_version", "h5py_version",
                      "hdf5_version")


def h5_text(value: Any) -> str:
    """``str(value)`` as HDF5 can store it: valid UTF-8, no NUL (a NUL becomes ``\\x00``,
    text that is not UTF-8 is backslash-escaped)."""
    text = str(value)
    if "\x00" in text:
        text = text.replace("\x00", "\\x00")
    try:
        text.encode("utf-8")
    except UnicodeEncodeError:
        text = text.encode("utf-8", "backslashreplace").decode("utf-8")
    return text


def decode(x: Any) -> str:
    """An HDF5 string attribute as ``str``."""
    return x.decode() if isinstance(x, bytes) else str(x)


def versions() -> dict[str, str]:
    """The software versions written into result files."""
    import h5py
    import joblib
    import scipy

    import softdrop_cli
    from softdrop_cli.numerics.fft import backend_info

    info = backend_info()
    return {
        "softdrop_version": softdrop_cli.__version__,
        "python_version": platform.python_version(),
        "numpy_version": np.__version__,
        "scipy_version": scipy.__version__,
        "h5py_version": h5py.version.version,
        "hdf5_version": h5py.version.hdf5_version,
        "pyfftw_version": str(info.get("pyfftw_version") or "unavailable"),
        "fftw_version": str(info.get("fftw_version") or "unavailable"),
        "joblib_version": joblib.__version__,
    }


def nan_if_none(x: float | None) -> float:
    return math.nan if x is None else x
