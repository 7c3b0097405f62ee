r"""Plan-once real FFT hiding the backend (pyFFTW, or scipy.fft).

In the spirit of fluidfft / ContactMechanics: the physics code asks for a
transform of a fixed length ``n`` once, keeps the object, and calls
:meth:`RealFFT.forward` / :meth:`RealFFT.inverse` many times. The FFTW plans
(and their aligned work arrays) are built once per (input shape, direction)
and reused.

Discrete convention (identical to ``numpy.fft.rfft`` / ``numpy.fft.irfft``)
---------------------------------------------------------------------------
For a real sequence ``x_j``, ``j = 0..n-1`` (``n`` even)::

    forward:  X_k = sum_{j=0}^{n-1} x_j exp(-2 pi i j k / n),   k = 0..n//2
              (unnormalised; only the non-negative half, n//2 + 1 values)

    inverse:  x_j = (1/n) sum_{k=0}^{n-1} X_k exp(+2 pi i j k / n)
              (normalised by 1/n; the missing half is X_{n-k} = conj(X_k),
              and the imaginary parts of X_0 and X_{n/2} are ignored)

so ``inverse(forward(x)) == x`` to round-off. Batched input of shape
``(..., n)`` is transformed along the last axis.

Relation to the continuous transform
------------------------------------
The continuous transform used by the physics is::

    f^(s) = int_{-inf}^{inf} f(x) exp(-i s x) dx,
    f(x)  = (1/2pi) int f^(s) exp(+i s x) ds.

On a periodic domain of width ``X`` sampled at ``n`` points, ``dx = X/n``,
``x_j = j dx`` (negative x stored in the upper half of the array, i.e. the
``numpy.fft.fftfreq`` ordering, equivalently ``x_j = j dx`` read modulo
``X``), the trapezoidal rule -- spectrally accurate for smooth, decayed or
periodic ``f`` -- gives::

    f^(s_k) ~= dx * X_k,             s_k = 2 pi k / X = k * ds,  ds = 2 pi / X
    f(x_j)  ~= inverse(f^(s_k) / dx)_j

If the grid instead starts at ``x_0`` (``x_j = x_0 + j dx``, e.g. ``x_0 = -X/2``)
multiply by the phase: ``f^(s_k) ~= dx * exp(-i s_k x_0) * X_k``
(for ``x_0 = -X/2`` that is ``(-1)^k``).

Parseval identity used (exact for the DFT, n even)::

    dx * sum_j |x_j|^2 = (dx^2 / X) * ( |X_0|^2 + 2 sum_{k=1}^{n/2-1} |X_k|^2 + |X_{n/2}|^2 )

which is the discrete form of ``int |f|^2 dx = (1/2pi) int |f^|^2 ds``
(note ``dx/n = dx^2/X`` and ``(1/2pi) ds |dx X_k|^2 = (dx^2/X) |X_k|^2``).

Backends
--------
``"pyfftw"`` (default)
    ``pyfftw.FFTW`` objects with ``pyfftw.empty_aligned`` buffers, planner
    flag from ``effort`` (``estimate``/``measure``/``patient``/``exhaustive``
    -> ``FFTW_ESTIMATE``/...), ``threads`` set explicitly (default 1 so that
    sweep workers do not oversubscribe). The caller's arrays are copied into
    the private aligned buffers, so they are never modified (the c2r
    transform is allowed to destroy *its own* buffer). The inverse is scaled
    by ``1/n`` to match numpy. If pyfftw cannot be imported this backend
    falls back to scipy with a single ``warnings.warn`` and the ``backend``
    attribute reports ``"scipy"``.
``"scipy"``
    ``scipy.fft.rfft`` / ``scipy.fft.irfft`` with ``workers=threads``;
    ``effort`` is accepted and recorded but has no effect.

Objects are thread-safe (a lock guards the shared buffers) and picklable:
plans are never pickled, they are dropped by ``__getstate__`` and rebuilt
lazily in the receiving process (joblib/loky workers). Note that with
``effort="measure"`` or higher each new process re-plans (no wisdom is
shared between processes), and that the wisdom of a measured plan is forgotten once the plan is
made, so that an estimate result never depends on what the process measured before it.
"""

from __future__ import annotations

import operator
import threading
import warnings
from typing import Any

import numpy as np
import scipy        # scipy.fft itself only where the scipy backend runs (``_scipy_fft``)

__all__ = ["RealFFT", "real_fft", "backend_info", "clear_cache", "load_library", "BACKENDS",
           "EFFORTS"]

BACKENDS: tuple[str, ...] = ("pyfftw", "scipy")
_FFTW_FLAGS: dict[str, str] = {
    "estimate": "FFTW_ESTIMATE",
    "measure": "FFTW_MEASURE",
    "patient": "FFTW_PATIENT",
    "exhaustive": "FFTW_EXHAUSTIVE",
}
EFFORTS: tuple[str, ...] = tuple(_FFTW_FLAGS)

# --------------------------------------------------------------------------
# pyfftw import (lazy, once per process)
# --------------------------------------------------------------------------
_pyfftw_module: Any = None
_pyfftw_error: BaseException | None = None
_pyfftw_tried = False
_fallback_warned = False
_import_lock = threading.Lock()


def _get_pyfftw():
    """Return the pyfftw module, or None if it cannot be imported."""
    global _pyfftw_module, _pyfftw_error, _pyfftw_tried
    if not _pyfftw_tried:
        with _import_lock:
            if not _pyfftw_tried:
                try:
                    _pyfftw_module = _import_pyfftw_core()
                except Exception as exc:  # ImportError, or a broken shared lib
                    _pyfftw_error = exc
                _pyfftw_tried = True
    return _pyfftw_module


def load_library(backend: str = "pyfftw") -> None:
    """Import the FFT library of ``backend`` now, once per process (a plan's first build
    would): pyFFTW's import is 7-22 ms, a third of a uniform equilibrium's first call.  The
    api calls this before a call's clock starts, as it loads the solver's modules; a failed
    import is recorded, and the fallback warns where a plan is built, as before."""
    if backend == "pyfftw":
        _get_pyfftw()


#: modules pyfftw's package __init__ imports for interfaces softdrop never uses, each guarded
#: there by its own ``except ImportError`` (``_import_pyfftw_core``)
_PYFFTW_SKIPPED = ("dask.array.fft", "scipy.fftpack")


def _import_pyfftw_core():
    """``import pyfftw`` without its optional dask and scipy.fftpack interfaces.

    pyfftw's package __init__ imports ``pyfftw.interfaces``, which imports ``dask.array.fft``
    whenever dask is installed (it is, with distributed) and ``scipy.fftpack`` (which imports
    ``scipy.fft``): modules softdrop never uses, imported in every process that solves
    (measured: dask's 0.61 s of a 1.06 s cold equilibrium; scipy.fftpack's 35 ms of pyfftw's
    48 ms once scipy.special is loaded, against a uniform equilibrium of 0.04-0.06 s).  Marking
    them absent for the duration of the import makes pyfftw skip those interfaces (its own
    ``except ImportError``); nothing else changes, a module that was already imported is left
    alone, and both import normally afterwards (the scipy backend imports ``scipy.fft`` itself).
    """
    import sys

    if "pyfftw" in sys.modules:
        import pyfftw  # noqa: PLC0415

        return pyfftw
    blocked = [name for name in _PYFFTW_SKIPPED if name not in sys.modules]
    for name in blocked:
        sys.modules[name] = None                  # import of it raises ImportError
    try:
        import pyfftw  # noqa: PLC0415
    finally:
        for name in blocked:
            del sys.modules[name]
    return pyfftw


def _resolve_backend(backend: str) -> str:
    """Map the requested backend to the one actually used (with fallback)."""
    global _fallback_warned
    if backend == "pyfftw" and _get_pyfftw() is None:
        if not _fallback_warned:
            _fallback_warned = True
            warnings.warn(
                f"pyfftw could not be imported ({_pyfftw_error!r}); "
                "falling back to the scipy.fft backend",
                RuntimeWarning,
                stacklevel=3,
            )
        return "scipy"
    return backend


def _validate(n: Any, backend: Any, effort: Any, threads: Any) -> tuple[int, str, str, int]:
    if isinstance(n, bool):
        raise ValueError(f"n must be a positive even integer, got {n!r}")
    try:
        n_int = operator.index(n)
    except TypeError:
        raise ValueError(f"n must be a positive even integer, got {n!r}") from None
    if n_int <= 0 or n_int % 2:
        raise ValueError(f"n must be a positive even integer, got {n!r}")
    if not isinstance(backend, str) or backend not in BACKENDS:
        raise ValueError(f"unknown backend {backend!r}; allowed: {', '.join(BACKENDS)}")
    if not isinstance(effort, str) or effort not in _FFTW_FLAGS:
        raise ValueError(f"unknown effort {effort!r}; allowed: {', '.join(EFFORTS)}")
    if isinstance(threads, bool):
        raise ValueError(f"threads must be an integer >= 1, got {threads!r}")
    try:
        t_int = operator.index(threads)
    except TypeError:
        raise ValueError(f"threads must be an integer >= 1, got {threads!r}") from None
    if t_int < 1:
        raise ValueError(f"threads must be an integer >= 1, got {threads!r}")
    return n_int, backend, effort, t_int


_WISDOM_LOCK = threading.Lock()


def _forget_measured_wisdom(pyfftw) -> None:
    """Drop FFTW's process-wide wisdom after a measured ("measure" and up) plan is made.

    FFTW's planner reuses wisdom of an equal *or more rigorous* planner: after a
    ``FFTW_MEASURE`` plan of a size, a later ``FFTW_ESTIMATE`` plan of that size takes the
    measured algorithm, whose round-off differs (measured: up to 2e-13 relative at 2^14).  An
    "estimate" result would then depend on what else the process planned before it (a sweep
    worker and a notebook would differ in the last bits).  The measured plan itself is kept
    (cached per shape); only the wisdom goes, so estimate plans are a function of (shape,
    direction, threads) alone.  (Setting the wisdom aside around every estimate plan instead
    costs 4 ms a plan in ``export_wisdom``.)  Plans made by other code in the same process
    with pyFFTW's own planners are outside this guarantee.
    """
    with _WISDOM_LOCK:
        pyfftw.forget_wisdom()


def _scipy_fft():
    """``scipy.fft``, imported at first use: a sweep's parent process asks this module for
    provenance only (``backend_info``), and the import cost it 0.25 s before its worker
    could start (``sweep.runner``)."""
    import scipy.fft  # noqa: PLC0415

    return scipy.fft


# --------------------------------------------------------------------------
# RealFFT
# --------------------------------------------------------------------------
class RealFFT:
    """Plan-once real FFT of fixed length n (even).

    Parameters
    ----------
    n : int
        Transform length (positive, even).
    backend : {"pyfftw", "scipy"}
        Requested backend. ``"pyfftw"`` falls back to ``"scipy"`` (with a
        warning) if pyfftw is unavailable; the attribute :attr:`backend`
        reports the backend actually used, :attr:`requested_backend` the
        requested one.
    effort : {"estimate", "measure", "patient", "exhaustive"}
        FFTW planner effort (ignored by scipy).
    threads : int
        Threads per transform (pyFFTW ``threads``, scipy ``workers``).

    Attributes
    ----------
    n, backend, requested_backend, effort, threads
    """

    def __init__(self, n: int, *, backend: str = "pyfftw", effort: str = "estimate", threads: int = 1):
        n, backend, effort, threads = _validate(n, backend, effort, threads)
        self.n: int = n
        self.requested_backend: str = backend
        self.effort: str = effort
        self.threads: int = threads
        self.backend: str = _resolve_backend(backend)
        self._init_runtime()

    def _init_runtime(self) -> None:
        # (shape, direction) -> pyfftw.FFTW ; never pickled
        self._plans: dict[tuple[tuple[int, ...], str], Any] = {}
        self._lock = threading.RLock()

    # -- pickling: drop plans and lock, rebuild lazily ---------------------
    def __getstate__(self) -> dict[str, Any]:
        return {
            "n": self.n,
            "backend": self.requested_backend,
            "effort": self.effort,
            "threads": self.threads,
        }

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.n = state["n"]
        self.requested_backend = state["backend"]
        self.effort = state["effort"]
        self.threads = state["threads"]
        # re-resolve: the receiving process may lack pyfftw
        self.backend = _resolve_backend(self.requested_backend)
        self._init_runtime()

    def __repr__(self) -> str:
        return (
            f"RealFFT(n={self.n}, backend={self.backend!r}, effort={self.effort!r}, "
            f"threads={self.threads})"
        )

    @property
    def nk(self) -> int:
        """Number of complex output coefficients, ``n//2 + 1``."""
        return self.n // 2 + 1

    def info(self) -> dict[str, Any]:
        """Provenance dict for this object (see :func:`backend_info`)."""
        return _info(self.backend, self.requested_backend, self.effort, self.threads)

    # -- plans ---------------------------------------------------------------
    def _plan(self, shape: tuple[int, ...], direction: str):
        key = (shape, direction)
        plan = self._plans.get(key)
        if plan is None:
            pyfftw = _get_pyfftw()
            flags: tuple[str, ...] = (_FFTW_FLAGS[self.effort],)
            if direction == "forward":
                a = pyfftw.empty_aligned(shape, dtype="float64")
                b = pyfftw.empty_aligned(shape[:-1] + (self.nk,), dtype="complex128")
                fftw_dir = "FFTW_FORWARD"
            else:
                a = pyfftw.empty_aligned(shape, dtype="complex128")
                b = pyfftw.empty_aligned(shape[:-1] + (self.n,), dtype="float64")
                fftw_dir = "FFTW_BACKWARD"
                # the buffer is private: let c2r destroy it (faster algorithms)
                flags = flags + ("FFTW_DESTROY_INPUT",)
            plan = pyfftw.FFTW(a, b, axes=(-1,), direction=fftw_dir, flags=flags,
                               threads=self.threads)
            if self.effort != "estimate":
                _forget_measured_wisdom(pyfftw)
            self._plans[key] = plan
        return plan

    # -- transforms ----------------------------------------------------------
    def forward(self, x: np.ndarray) -> np.ndarray:
        """Real ``(..., n)`` -> complex ``(..., n//2+1)``; returns a new array.

        Unnormalised, ``X_k = sum_j x_j exp(-2 pi i j k / n)`` (numpy rfft).
        """
        x = np.asarray(x)
        if np.iscomplexobj(x):
            raise TypeError("forward() expects real input; got a complex array")
        if x.ndim == 0 or x.shape[-1] != self.n:
            raise ValueError(f"forward() expects shape (..., {self.n}), got {x.shape}")
        if x.size == 0:
            return np.empty(x.shape[:-1] + (self.nk,), dtype=np.complex128)
        if self.backend == "scipy":
            return _scipy_fft().rfft(x.astype(np.float64, copy=False), axis=-1,
                                     workers=self.threads)
        with self._lock:
            plan = self._plan(x.shape, "forward")
            plan.input_array[...] = x
            plan.execute()
            return plan.output_array.copy()

    def inverse(self, X: np.ndarray) -> np.ndarray:
        """Complex ``(..., n//2+1)`` -> real ``(..., n)``; returns a new array.

        Normalised by ``1/n`` (numpy irfft). The input is never modified.
        """
        X = np.asarray(X)
        if X.ndim == 0 or X.shape[-1] != self.nk:
            raise ValueError(f"inverse() expects shape (..., {self.nk}), got {X.shape}")
        if X.size == 0:
            return np.empty(X.shape[:-1] + (self.n,), dtype=np.float64)
        if self.backend == "scipy":
            return _scipy_fft().irfft(
                X.astype(np.complex128, copy=False), n=self.n, axis=-1, workers=self.threads
            )
        with self._lock:
            plan = self._plan(X.shape, "inverse")
            plan.input_array[...] = X
            plan.execute()
            return np.multiply(plan.output_array, 1.0 / self.n)


# --------------------------------------------------------------------------
# process-wide cache and provenance
# --------------------------------------------------------------------------
_CACHE: dict[tuple[int, str, str, int], RealFFT] = {}
_CACHE_LOCK = threading.Lock()


def real_fft(n: int, *, backend: str = "pyfftw", effort: str = "estimate", threads: int = 1) -> RealFFT:
    """Process-wide cache keyed by (n, backend, effort, threads).

    The batch shape is handled inside the returned object (one plan per
    input shape). Same key -> same object.
    """
    key = _validate(n, backend, effort, threads)
    with _CACHE_LOCK:
        obj = _CACHE.get(key)
        if obj is None:
            obj = RealFFT(key[0], backend=key[1], effort=key[2], threads=key[3])
            _CACHE[key] = obj
        return obj


def clear_cache() -> None:
    """Forget all cached :class:`RealFFT` objects (and their plans)."""
    with _CACHE_LOCK:
        _CACHE.clear()


def _info(backend: str, requested: str, effort: str, threads: int) -> dict[str, Any]:
    pyfftw = _get_pyfftw()
    info: dict[str, Any] = {
        "backend": backend,
        "requested_backend": requested,
        "pyfftw_version": getattr(pyfftw, "__version__", None) if pyfftw is not None else None,
    }
    if pyfftw is not None:
        fv = getattr(pyfftw, "fftw_version", None)
        if fv is not None:
            info["fftw_version"] = str(fv)
    info["scipy_version"] = scipy.__version__
    info["numpy_version"] = np.__version__
    info["effort"] = effort
    info["threads"] = threads
    return info


def backend_info(backend: str = "pyfftw", effort: str = "estimate", threads: int = 1) -> dict[str, Any]:
    """Provenance for output files.

    Returns ``{'backend', 'requested_backend', 'pyfftw_version',
    'fftw_version' (if pyfftw is available), 'scipy_version',
    'numpy_version', 'effort', 'threads'}``; ``backend`` is the backend that
    would actually be used for the given request (after any fallback).
    ``effort`` has no effect when ``backend == 'scipy'``.
    """
    _, backend, effort, threads = _validate(2, backend, effort, threads)
    return _info(_resolve_backend(backend), backend, effort, threads)
