"""A lean restarted GMRES for the full-model solves (real vectors, callable operator).

scipy.sparse.linalg.gmres spends most of its time in its own bookkeeping for the short solves
here (ten-odd iterations on vectors of 10^4-10^5 entries, hundreds of solves per equilibrium);
this one does classical Gram-Schmidt with one reorthogonalisation (CGS2, as matrix-vector
products on the stored basis) and Givens rotations, nothing else.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class KrylovResult:
    """Solution ``x``, matrix-vector products ``iterations``, relative residual ``residual``
    (the true one, recomputed at the end), ``converged``."""

    x: np.ndarray
    iterations: int
    residual: float
    converged: bool


def gmres(apply, b: np.ndarray, x0: np.ndarray | None = None, *, rtol: float = 1e-12,
          max_iter: int = 300, restart: int = 60) -> KrylovResult:
    """Solve A x = b for a real linear operator ``apply(v) -> A v`` to ||b - A x|| <= rtol ||b||.

    ``x0`` is the initial guess (a warm start); ``max_iter`` bounds the products with A.
    """
    b = np.asarray(b, dtype=float)
    bnorm = float(np.linalg.norm(b))
    x = np.zeros_like(b) if x0 is None else np.array(x0, dtype=float)
    if bnorm == 0.0:
        return KrylovResult(np.zeros_like(b), 0, 0.0, True)
    target = rtol * bnorm
    count = 0
    r = b - apply(x) if x0 is not None else b.copy()
    count += x0 is not None
    while True:
        beta = float(np.linalg.norm(r))
        if beta <= target or count >= max_iter or not np.isfinite(beta):
            break
        m = min(restart, max_iter - count)
        basis = np.empty((m + 1, b.size))
        basis[0] = r / beta
        hess = np.zeros((m + 1, m))
        cs, sn = np.zeros(m), np.zeros(m)
        g = np.zeros(m + 1)
        g[0] = beta
        k = 0
        for j in range(m):
            w = apply(basis[j])
            count += 1
            v = basis[: j + 1]
            h = v @ w
            w -= h @ v
            h2 = v @ w
            w -= h2 @ v
            h += h2
            hn = float(np.linalg.norm(w))
            col = np.concatenate([h, [hn]])
            for i in range(j):                       # previous rotations
                t = cs[i] * col[i] + sn[i] * col[i + 1]
                col[i + 1] = -sn[i] * col[i] + cs[i] * col[i + 1]
                col[i] = t
            rho = np.hypot(col[j], col[j + 1])
            cs[j], sn[j] = (1.0, 0.0) if rho == 0.0 else (col[j] / rho, col[j + 1] / rho)
            col[j], col[j + 1] = rho, 0.0
            hess[: j + 2, j] = col
            g[j + 1] = -sn[j] * g[j]
            g[j] = cs[j] * g[j]
            k = j + 1
            if abs(g[j + 1]) <= target or hn == 0.0:
                break
            basis[j + 1] = w / hn
        y = np.linalg.solve(np.triu(hess[:k, :k]), g[:k]) if k else np.zeros(0)
        x = x + y @ basis[:k]
        r = b - apply(x)
        count += 1
        if abs(g[k]) <= target:
            break
    res = float(np.linalg.norm(r)) / bnorm
    return KrylovResult(x, count, res, bool(res <= 10.0 * rtol))


__all__ = ["KrylovResult", "gmres"]


def single_blas_thread(func):
    """Run ``func`` with one BLAS thread: the products here are small (vectors of 10^4-10^5,
    bases of tens of them), where threaded BLAS only adds synchronisation, and on a shared
    machine its spinning threads cost 3-10x (measured: a full-model equilibrium 13 s with the
    default two OpenBLAS threads on a busy 2-core machine, 4.9 s with one)."""
    import functools

    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        from threadpoolctl import threadpool_limits

        with threadpool_limits(limits=1, user_api="blas"):
            return func(*args, **kwargs)

    return wrapper
