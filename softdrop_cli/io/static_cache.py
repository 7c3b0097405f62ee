"""``--static-cache DIR``: resting states (static equilibrium + driving force) kept between runs.

A velocity first solves the droplet at rest -- its static equilibrium and the driving force
-dE/dX there (``physics.dynamics.resting_state``) -- and only then moves it.  That part does not
depend on the rheology (t_v, n), on the dissipation convention or on the motion threshold, so
sweeps over those, or the same grid with the paper's and the full dissipation, solve the same
resting states again.  This store keeps them: one pickle file a state, named by the SHA-256 of
everything the state depends on (the static scene, the tolerance, the FFT options, the model)
and of the solver's own source (``softdrop_cli/physics``, ``softdrop_cli/numerics``), so a
changed solver never reads an old state.

The directory is bounded (``max_bytes``, oldest files removed first); a file that cannot be
read is ignored (and recomputed); files are written atomically (``io.atomic``), so workers of
one or several sweeps can share a directory.  Only point it at a directory softdrop wrote:
the files are pickles.
"""

from __future__ import annotations

import dataclasses
import functools
import hashlib
import json
import os
import pickle
from pathlib import Path
from typing import Any

from softdrop_cli.io.atomic import atomic_write

__all__ = ["StaticCache", "solver_fingerprint"]

SUFFIX = ".resting.pkl"
DEFAULT_MAX_BYTES = 2 * 1024**3     # 2 GiB; a state is ~0.15-1.5 MB (its surface profile)


@functools.lru_cache(maxsize=1)
def solver_fingerprint() -> str:
    """SHA-256 of the solver's sources (every ``.py`` of ``physics`` and ``numerics``)."""
    root = Path(__file__).resolve().parent.parent
    digest = hashlib.sha256()
    for sub in ("physics", "numerics"):
        for path in sorted((root / sub).glob("*.py")):
            digest.update(f"{sub}/{path.name}\0".encode())
            digest.update(path.read_bytes())
    return digest.hexdigest()


class StaticCache:
    """A directory of resting states (``physics.dynamics.RestingState``).

    Parameters
    ----------
    directory : str or path-like
        Created when missing.
    max_bytes : int
        The directory's size bound; after a write beyond it the oldest states are removed.
    """

    def __init__(self, directory: str | os.PathLike, *, max_bytes: int = DEFAULT_MAX_BYTES):
        self.directory = Path(directory)
        self.max_bytes = int(max_bytes)
        self.directory.mkdir(parents=True, exist_ok=True)
        self.hits = 0
        self.misses = 0

    @staticmethod
    def key(scene: Any, *, model: str, tolerance: float, fft_options: dict | None) -> str:
        """The state's name: SHA-256 of the static scene (every field, floats exact), the
        model, the tolerance, the FFT options and the solver's fingerprint."""
        payload = json.dumps({"scene": dataclasses.asdict(scene), "model": model,
                              "tolerance": float(tolerance),
                              "fft_options": dict(sorted((fft_options or {}).items())),
                              "solver": solver_fingerprint()},
                             sort_keys=True, default=repr)
        return hashlib.sha256(payload.encode()).hexdigest()

    def _path(self, key: str) -> Path:
        return self.directory / f"{key}{SUFFIX}"

    def load(self, key: str) -> Any | None:
        """The stored state of ``key``, or None (missing or unreadable)."""
        try:
            with open(self._path(key), "rb") as fh:
                value = pickle.load(fh)
        except (OSError, pickle.UnpicklingError, EOFError, AttributeError, ImportError,
                TypeError, ValueError):
            self.misses += 1
            return None
        self.hits += 1
        return value

    def save(self, key: str, value: Any) -> None:
        """Store ``value`` under ``key`` (atomically), then keep the directory under its bound.
        A write that fails (disk full, read-only, a value that does not pickle) is not an
        error: the state is only lost, the computed result stands."""
        try:
            data = pickle.dumps(value, protocol=pickle.HIGHEST_PROTOCOL)
            atomic_write(self._path(key), lambda tmp: tmp.write_bytes(data))
        except (OSError, pickle.PicklingError, TypeError, AttributeError):
            return
        self._trim()

    def _trim(self) -> None:
        files = []
        for entry in os.scandir(self.directory):
            if entry.name.endswith(SUFFIX):
                try:
                    st = entry.stat()
                except OSError:
                    continue
                files.append((st.st_mtime, st.st_size, entry.path))
        total = sum(size for _, size, _ in files)
        for _, size, path in sorted(files):
            if total <= self.max_bytes:
                break
            try:
                os.remove(path)
            except OSError:
                continue
            total -= size
