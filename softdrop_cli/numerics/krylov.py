"""A lean restarted GMRES for the full-model solves (real vectors, callable operator).

scipy.sparse.linalg.gmres spends most of its time in its own bookkeeping for the short solves
here (ten-odd iterations on vectors of 10^4-10^5 entries, hundreds of solves per equilibrium);
this one does classical Gram-Schmidt of K v = v - A v (the operators are I - K) with a second
pass where the first cancelled most of it (as matrix-vector products on the stored basis) and
Givens rotations, nothing else.

The residual at the end of a cycle is the Arnoldi one, r = V_{s+1} (beta e_1 - H y), not
b - A x recomputed: one product with A fewer per cycle (a load basis' solve takes 4-6
products after its warm start's residual, so that one was 15 % of them).  With the basis
orthogonal to round-off the two
agree to round-off: ``tests/test_krylov.py`` asserts 1e-13 on I - K systems with restarts
and a system that converges first, and the modulus and surface-energy equilibria did not
move by more than 1e-9 deg.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


class KrylovNotConverged(RuntimeError):
    """A Krylov solve of a full model that stopped at ``max_iter`` products above its residual
    target: the solvers report it as a status ("not_converged" for an equilibrium, "failed"
    for a speed), not as an exception out of the API (``statics.solve_equilibrium``)."""


@dataclass
class KrylovResult:
    """Solution ``x``, matrix-vector products ``iterations``, relative residual ``residual``
    (the Arnoldi residual of the last cycle, equal to ||b - A x|| / ||b|| to round-off),
    ``converged``."""

    x: np.ndarray
    iterations: int
    residual: float
    converged: bool


def gmres(apply, b: np.ndarray, x0: np.ndarray | None = None, *, rtol: float = 1e-12,
          max_iter: int = 300, restart: int = 60) -> KrylovResult:
    """Solve A x = b for a real linear operator ``apply(v) -> A v`` to ||b - A x|| <= rtol ||b||.

    ``x0`` is the initial guess (a warm start); ``max_iter`` bounds the products with A.  One
    system of ``gmres_batch``.
    """
    b = np.asarray(b, dtype=float)
    return gmres_batch(lambda block: apply(block[0])[None], b[None],
                       None if x0 is None else np.asarray(x0, dtype=float)[None], rtol=rtol,
                       max_iter=max_iter, restart=restart)[0]


def single_blas_thread(func):
    """Run ``func`` with one BLAS thread: the products here are small (vectors of 10^4-10^5,
    bases of tens of them), where threaded BLAS only adds synchronisation, and on a shared
    machine its spinning threads cost 3-10x (measured: a full-model equilibrium 13 s with the
    default two OpenBLAS threads on a busy 2-core machine, 4.9 s with one)."""
    import functools

    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        with blas_controller().limit(limits=1, user_api="blas"):
            return func(*args, **kwargs)

    return wrapper


_CONTROLLER = None


def blas_controller():
    """One ``threadpoolctl.ThreadpoolController`` per process, made at the first call:
    ``threadpool_limits`` builds a new one at every call, scanning the loaded libraries
    (0.9 ms a call, 1.5 % of a uniform equilibrium; the controller's ``limit`` 0.02 ms).  It
    knows only the libraries loaded when it is made, so scipy's own OpenBLAS (which
    ``scipy.special`` loads; the solvers import it) is loaded first."""
    global _CONTROLLER
    if _CONTROLLER is None:
        import scipy.special  # noqa: F401, PLC0415 - loads scipy's BLAS before the scan
        from threadpoolctl import ThreadpoolController

        _CONTROLLER = ThreadpoolController()
    return _CONTROLLER


#: the second Gram-Schmidt pass runs where the first left less than this fraction of K v's
#: norm (Daniel, Gragg, Kaufman, Stewart 1976: 1/sqrt 2)
REORTHOGONALISE_BELOW = 2.0 ** -0.5


def gmres_batch(apply, b: np.ndarray, x0: np.ndarray | None = None, *, rtol: float = 1e-12,
                max_iter: int = 300, restart: int = 60) -> list[KrylovResult]:
    """k independent systems A x_i = b_i (rows of ``b``, shape (k, N)) with one operator,
    solved in lockstep: ``apply`` maps a (k, N) block to A applied row by row, so the k
    products share one call (batched transforms).  Each system has its own Krylov basis and
    stopping test; a converged system stops being updated.  Returns one ``KrylovResult`` each.

    Arnoldi orthogonalises K v = v - A v, not A v: the full models' operators are I - K
    with ||K|| < 1, and A v's component along v (already in the basis) made the first
    Gram-Schmidt pass cancel 75-97 % of its norm at every step, so the second pass always
    ran; K v keeps 37-49 % at worst (measured: 60 % surface energy and 50 % stiffness), and
    the second pass runs only below ``REORTHOGONALISE_BELOW`` (19 % and 42 % of the steps).
    The Krylov space and the Hessenberg matrix of A (e_j - the coefficients of K v) are the
    same.
    """
    b = np.asarray(b, dtype=float)
    k, size = b.shape
    bnorm = np.linalg.norm(b, axis=1)
    x = np.zeros_like(b) if x0 is None else np.array(x0, dtype=float)
    x[bnorm == 0.0] = 0.0                   # b = 0: x = 0, whatever the warm start
    target = rtol * bnorm
    count = 0
    r = b - apply(x) if x0 is not None else b.copy()
    count += x0 is not None
    active = bnorm > 0.0
    while True:
        beta = np.linalg.norm(r, axis=1)
        active &= (beta > target) & np.isfinite(beta)
        if not active.any() or count >= max_iter:
            break
        m = min(restart, max_iter - count)
        # system-major: basis[i] is system i's Krylov basis, so the Gram-Schmidt products are
        # one stacked matrix product per step (batched BLAS), not an einsum
        # rows are written before they are read (row j + 1 at step j, for every system): empty,
        # not zeros, which memset the whole restart depth (2.0 ms for 5 x 61 rows of 12286,
        # against 0.07 ms; the fine grid of 60 % surface energy at 1e-6 solves in ~3 ms)
        basis = np.empty((k, m + 1, size))
        safe = np.where(beta > 0, beta, 1.0)
        basis[:, 0] = r / safe[:, None]
        hess = np.zeros((k, m + 1, m))
        hbar = np.zeros((k, m + 1, m))                           # before rotation
        # the rotations and the rotated right-hand side as Python floats: the rotation loop
        # of every system and step is scalar work, which numpy scalars made 3x slower
        cs = [[] for _ in range(k)]
        sn = [[] for _ in range(k)]
        g = [[float(bi)] for bi in beta]
        steps = np.zeros(k, dtype=int)
        running = active.copy()
        for j in range(m):
            kv = basis[:, j] - apply(basis[:, j])                # K v = v - A v
            count += 1
            v = basis[:, : j + 1]                                # (k, j+1, N)
            knorm = np.linalg.norm(kv, axis=1)
            h = np.matmul(v, kv[:, :, None])[:, :, 0]            # (k, j+1)
            kv -= np.matmul(h[:, None, :], v)[:, 0]
            hn = np.linalg.norm(kv, axis=1)
            for i in np.flatnonzero(running & (hn < REORTHOGONALISE_BELOW * knorm)):
                vi = basis[i, : j + 1]
                h2 = vi @ kv[i]
                kv[i] -= h2 @ vi
                h[i] += h2
                hn[i] = np.linalg.norm(kv[i])
            basis[:, j + 1] = kv / np.where(hn > 0, -hn, 1.0)[:, None]   # A v = v - V h + hn (-q)
            h = -h
            h[:, j] += 1.0
            for i in np.flatnonzero(running):
                col = h[i].tolist()
                col.append(float(hn[i]))
                hbar[i, : j + 2, j] = col
                ci, si = cs[i], sn[i]
                for p in range(j):
                    a0, a1 = col[p], col[p + 1]
                    col[p] = ci[p] * a0 + si[p] * a1
                    col[p + 1] = ci[p] * a1 - si[p] * a0
                rho = math.hypot(col[j], col[j + 1])
                c_j, s_j = (1.0, 0.0) if rho == 0.0 else (col[j] / rho, col[j + 1] / rho)
                ci.append(c_j)
                si.append(s_j)
                col[j], col[j + 1] = rho, 0.0
                hess[i, : j + 2, j] = col
                gi = g[i]
                gi.append(-s_j * gi[j])
                gi[j] = c_j * gi[j]
                steps[i] = j + 1
                if abs(gi[j + 1]) <= target[i] or hn[i] == 0.0:
                    running[i] = False
            if not running.any():
                break
        for i in np.flatnonzero(active):
            s_i = steps[i]
            if s_i:
                y = np.linalg.solve(np.triu(hess[i, :s_i, :s_i]), g[i][:s_i])
                x[i] = x[i] + y @ basis[i, :s_i]
                z = -(hbar[i, : s_i + 1, :s_i] @ y)     # the Arnoldi residual (module docstring)
                z[0] += beta[i]
                r[i] = z @ basis[i, : s_i + 1]
    res = np.linalg.norm(r, axis=1) / np.where(bnorm > 0, bnorm, 1.0)
    return [KrylovResult(x[i], count, float(res[i]), bool(res[i] <= 10.0 * rtol)) for i in range(k)]


__all__ = ["KrylovNotConverged", "KrylovResult", "blas_controller", "gmres", "gmres_batch",
           "single_blas_thread"]
