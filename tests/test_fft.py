"""Tests for softdrop_cli.numerics.fft (plan-once real FFT)."""

from __future__ import annotations

import pickle
import warnings

import numpy as np
import pytest

from softdrop_cli.numerics import fft as sfft
from softdrop_cli.numerics.fft import RealFFT, backend_info, real_fft

BACKENDS = ["pyfftw", "scipy"]
SIZES = [2, 8, 1000, 2**10, 3 * 2**10, 2**16]
RTOL = 1e-13


def relerr(a: np.ndarray, b: np.ndarray) -> float:
    """Norm-wise relative error ||a - b|| / ||b||."""
    return float(np.linalg.norm(a - b) / np.linalg.norm(b))


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(12345)


# --------------------------------------------------------------------------
# agreement with numpy.fft
# --------------------------------------------------------------------------
@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("n", SIZES)
def test_forward_matches_numpy(backend, n, rng):
    f = RealFFT(n, backend=backend)
    x = rng.standard_normal(n)
    X = f.forward(x)
    assert X.shape == (n // 2 + 1,)
    assert X.dtype == np.complex128
    assert relerr(X, np.fft.rfft(x)) < RTOL


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("n", SIZES)
def test_inverse_matches_numpy(backend, n, rng):
    f = RealFFT(n, backend=backend)
    # arbitrary complex input, including non-zero imaginary parts at k=0 and
    # k=n/2 (which numpy's irfft ignores): must match numpy exactly
    X = rng.standard_normal(n // 2 + 1) + 1j * rng.standard_normal(n // 2 + 1)
    x = f.inverse(X)
    assert x.shape == (n,)
    assert x.dtype == np.float64
    assert relerr(x, np.fft.irfft(X, n=n)) < RTOL


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("n", [2**10, 3 * 2**10, 2**16])
@pytest.mark.parametrize("m", [1, 3, 7])
def test_batched_matches_numpy(backend, n, m, rng):
    f = RealFFT(n, backend=backend)
    x = rng.standard_normal((m, n))
    X = f.forward(x)
    assert X.shape == (m, n // 2 + 1)
    assert relerr(X, np.fft.rfft(x, axis=-1)) < RTOL
    Y = rng.standard_normal((m, n // 2 + 1)) + 1j * rng.standard_normal((m, n // 2 + 1))
    y = f.inverse(Y)
    assert y.shape == (m, n)
    assert relerr(y, np.fft.irfft(Y, n=n, axis=-1)) < RTOL
    # each row equals the unbatched transform of that row
    for i in range(m):
        assert relerr(X[i], f.forward(x[i])) < RTOL


@pytest.mark.parametrize("backend", BACKENDS)
def test_mixed_shapes_reuse_one_object(backend, rng):
    """Alternating 1-D and batched calls on the same object stay correct."""
    n = 3 * 2**10
    f = RealFFT(n, backend=backend)
    for shape in [(n,), (4, n), (n,), (2, 3, n), (4, n)]:
        x = rng.standard_normal(shape)
        assert relerr(f.forward(x), np.fft.rfft(x)) < RTOL
        assert relerr(f.inverse(f.forward(x)), x) < RTOL


@pytest.mark.parametrize("backend", BACKENDS)
def test_non_contiguous_and_other_dtypes(backend, rng):
    n = 2**10
    f = RealFFT(n, backend=backend)
    big = rng.standard_normal((2 * n, 3))
    x = big[::2, 1]  # strided view
    assert not x.flags.c_contiguous
    assert relerr(f.forward(x), np.fft.rfft(x)) < RTOL
    xi = rng.integers(-5, 5, n)
    assert relerr(f.forward(xi), np.fft.rfft(xi)) < RTOL
    x32 = x.astype(np.float32)
    assert f.forward(x32).dtype == np.complex128
    with pytest.raises(TypeError):
        f.forward(x + 0j)
    with pytest.raises(ValueError):
        f.forward(np.zeros(n + 2))
    with pytest.raises(ValueError):
        f.inverse(np.zeros(n, dtype=complex))


# --------------------------------------------------------------------------
# round trip, immutability of inputs, new output arrays
# --------------------------------------------------------------------------
@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("n", [2**12, 3 * 2**10])
def test_round_trip(backend, n, rng):
    f = RealFFT(n, backend=backend)
    x = rng.standard_normal((3, n))
    assert relerr(f.inverse(f.forward(x)), x) < RTOL
    assert relerr(f.inverse(f.forward(x[0])), x[0]) < RTOL


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("shape", [(2**12,), (3, 2**12)])
def test_inputs_not_modified_and_outputs_are_new(backend, shape, rng):
    n = shape[-1]
    f = RealFFT(n, backend=backend, effort="estimate")
    x = rng.standard_normal(shape)
    x0 = x.copy()
    X = f.forward(x)
    np.testing.assert_array_equal(x, x0)
    X0 = X.copy()
    y = f.inverse(X)
    np.testing.assert_array_equal(X, X0)  # c2r must not destroy caller's array
    # outputs are fresh arrays, not views of internal buffers
    X2 = f.forward(2.0 * x)
    np.testing.assert_array_equal(X, X0)
    y2 = f.inverse(2.0 * X)
    assert relerr(y, x) < RTOL
    assert relerr(y2, 2.0 * x) < RTOL
    assert not np.shares_memory(X, X2)
    assert not np.shares_memory(y, y2)


def test_inverse_does_not_modify_input_measure(rng):
    """Same with FFTW_MEASURE (planning overwrites buffers; c2r destroys)."""
    n = 2**12
    f = RealFFT(n, backend="pyfftw", effort="measure")
    X = np.fft.rfft(rng.standard_normal((2, n)))
    X0 = X.copy()
    y = f.inverse(X)
    np.testing.assert_array_equal(X, X0)
    assert relerr(y, np.fft.irfft(X0, n=n)) < RTOL


# --------------------------------------------------------------------------
# pickling (joblib ships objects to worker processes)
# --------------------------------------------------------------------------
@pytest.mark.parametrize("backend", BACKENDS)
def test_pickle_round_trip(backend, rng):
    n = 3 * 2**10
    f = RealFFT(n, backend=backend, effort="estimate", threads=1)
    x = rng.standard_normal((2, n))
    X = f.forward(x)  # build plans before pickling
    y = f.inverse(X)
    f.forward(x[0])
    g = pickle.loads(pickle.dumps(f))
    assert g is not f
    assert (g.n, g.backend, g.effort, g.threads) == (f.n, f.backend, f.effort, f.threads)
    assert g._plans == {}  # plans not transferred, rebuilt lazily
    np.testing.assert_array_equal(g.forward(x), X)
    np.testing.assert_array_equal(g.inverse(X), y)
    # the original is unaffected
    np.testing.assert_array_equal(f.forward(x), X)


def test_pickled_state_contains_no_plans():
    f = RealFFT(256, backend="pyfftw")
    f.forward(np.ones(256))
    state = f.__getstate__()
    assert set(state) == {"n", "backend", "effort", "threads"}


@pytest.mark.slow
def test_joblib_workers(rng):
    joblib = pytest.importorskip("joblib")
    n = 2**12
    f = real_fft(n)
    xs = [rng.standard_normal(n) for _ in range(4)]
    out = joblib.Parallel(n_jobs=2, backend="loky")(joblib.delayed(f.forward)(x) for x in xs)
    for x, X in zip(xs, out):
        np.testing.assert_array_equal(X, f.forward(x))


# --------------------------------------------------------------------------
# cache, validation, provenance, fallback
# --------------------------------------------------------------------------
def test_cache_same_object():
    a = real_fft(2**12)
    b = real_fft(2**12, backend="pyfftw", effort="estimate", threads=1)
    assert a is b
    assert real_fft(2**12, backend="scipy") is not a
    assert real_fft(2**12, effort="measure") is not a
    assert real_fft(2**12, threads=2) is not a
    assert real_fft(2**14) is not a
    assert real_fft(np.int64(2**12)) is a


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(n=0), "positive even"),
        (dict(n=-4), "positive even"),
        (dict(n=7), "positive even"),
        (dict(n=8.0), "positive even"),
        (dict(n="8"), "positive even"),
        (dict(n=True), "positive even"),
        (dict(n=8, backend="numpy"), "pyfftw, scipy"),
        (dict(n=8, effort="fast"), "estimate, measure, patient, exhaustive"),
        (dict(n=8, threads=0), "threads"),
        (dict(n=8, threads=1.5), "threads"),
    ],
)
def test_bad_arguments(kwargs, match):
    n = kwargs.pop("n")
    with pytest.raises(ValueError, match=match):
        RealFFT(n, **kwargs)
    with pytest.raises(ValueError, match=match):
        real_fft(n, **kwargs)


def test_backend_info():
    info = backend_info()
    assert info["backend"] == "pyfftw"
    assert info["pyfftw_version"]
    assert info["fftw_version"]
    assert info["effort"] == "estimate" and info["threads"] == 1
    info = backend_info("scipy", effort="measure", threads=2)
    assert info["backend"] == "scipy" and info["threads"] == 2
    assert RealFFT(8).info() == backend_info()
    with pytest.raises(ValueError):
        backend_info("cupy")


def test_fallback_to_scipy_when_pyfftw_missing(monkeypatch, rng):
    monkeypatch.setattr(sfft, "_pyfftw_tried", True)
    monkeypatch.setattr(sfft, "_pyfftw_module", None)
    monkeypatch.setattr(sfft, "_pyfftw_error", ImportError("no pyfftw"))
    monkeypatch.setattr(sfft, "_fallback_warned", False)
    with pytest.warns(RuntimeWarning, match="falling back"):
        f = RealFFT(64)
    assert f.backend == "scipy" and f.requested_backend == "pyfftw"
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # warned once only
        g = RealFFT(128)
    assert g.backend == "scipy"
    x = rng.standard_normal(64)
    assert relerr(f.forward(x), np.fft.rfft(x)) < RTOL
    assert backend_info()["backend"] == "scipy"
    assert backend_info()["pyfftw_version"] is None


_SKIP_CHECK = """
import sys, numpy as np
{before}
from softdrop_cli.numerics.fft import RealFFT, _get_pyfftw
assert _get_pyfftw() is not None
print(sorted(m for m in ("dask.array.fft", "scipy.fftpack") if m in sys.modules))
x = np.random.default_rng(1).standard_normal(96)
assert np.allclose(RealFFT(96).forward(x), np.fft.rfft(x), rtol=0, atol=1e-12)
import scipy.fftpack, dask.array.fft                 # both still import normally after it
assert np.allclose(scipy.fftpack.fft(x), np.fft.fft(x), rtol=0, atol=1e-12)
print("ok")
"""


@pytest.mark.parametrize("before, loaded", [("", "[]"),
                                            ("import scipy.fftpack", "['scipy.fftpack']")])
def test_pyfftw_import_skips_unused_interfaces(before, loaded):
    """pyFFTW is imported without the dask and scipy.fftpack interfaces it would load (0.6 s
    and 35 ms of a process; ``fft._import_pyfftw_core``), in a new interpreter; a module the
    process had imported already stays, and both import normally afterwards."""
    import subprocess
    import sys

    out = subprocess.run([sys.executable, "-c", _SKIP_CHECK.format(before=before)],
                         capture_output=True, text=True, check=True).stdout.split("\n")
    assert out[0] == loaded and out[1] == "ok"


# --------------------------------------------------------------------------
# continuous-transform convention and Parseval
# --------------------------------------------------------------------------
@pytest.mark.parametrize("backend", BACKENDS)
def test_gaussian_continuous_transform(backend):
    """dx * X_k ~= f^(s_k) = sqrt(2 pi) exp(-s_k^2/2), s_k = 2 pi k / X."""
    n, X = 2**12, 80.0
    dx = X / n
    j = np.arange(n)
    x = np.where(j < n // 2, j, j - n) * dx  # periodic grid, fftfreq ordering
    f = RealFFT(n, backend=backend)
    fhat = dx * f.forward(np.exp(-(x**2) / 2))
    s = 2 * np.pi * np.arange(n // 2 + 1) / X
    exact = np.sqrt(2 * np.pi) * np.exp(-(s**2) / 2)
    assert np.max(np.abs(fhat - exact)) < 1e-12
    # grid starting at x0 = -X/2: phase exp(-i s_k x0) = (-1)^k
    xc = -X / 2 + j * dx
    fhat_c = dx * np.exp(-1j * s * (-X / 2)) * f.forward(np.exp(-(xc**2) / 2))
    assert np.max(np.abs(fhat_c - exact)) < 1e-12
    # and back: inverse(f^ / dx) recovers the samples
    back = f.inverse(exact / dx)
    assert np.max(np.abs(back - np.exp(-(x**2) / 2))) < 1e-12


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("n", [2**10, 3 * 2**10, 2**16])
def test_parseval(backend, n, rng):
    X_width = 37.0
    dx = X_width / n
    x = rng.standard_normal(n)
    Xk = RealFFT(n, backend=backend).forward(x)
    a2 = np.abs(Xk) ** 2
    lhs = np.sum(x**2) * dx
    rhs = (dx**2 / X_width) * (a2[0] + 2 * np.sum(a2[1:-1]) + a2[-1])
    assert abs(lhs - rhs) <= 1e-13 * lhs


def test_estimate_results_do_not_depend_on_earlier_measured_plans(rng):
    """FFTW reuses wisdom of a more rigorous planner; an "estimate" transform made after a
    "measure" plan of the same size must still give the bits it gives in a fresh process
    (a sweep worker and the caller must agree bit for bit)."""
    n = 3 * 2**11                         # a size no other test plans
    x = rng.standard_normal((2, n))
    X = np.fft.rfft(x)
    first_f = RealFFT(n, backend="pyfftw", effort="estimate").forward(x)
    first_i = RealFFT(n, backend="pyfftw", effort="estimate").inverse(X)
    RealFFT(n, backend="pyfftw", effort="measure").forward(x)
    RealFFT(n, backend="pyfftw", effort="measure").inverse(X)
    np.testing.assert_array_equal(RealFFT(n, backend="pyfftw", effort="estimate").forward(x), first_f)
    np.testing.assert_array_equal(RealFFT(n, backend="pyfftw", effort="estimate").inverse(X), first_i)
