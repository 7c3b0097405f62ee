"""A lean restarted GMRES for the full-model solves (real vectors, callable operator).

scipy.sparse.linalg.gmres spends most of its time in its own bookkeeping for the short solves
here (ten-odd iterations on vectors of 10^4-10^5 entries, hundreds of solves per equilibrium);
this one does classical Gram-Schmidt with one reorthogonalisation (CGS2, as matrix-vector
products on the stored basis) and Givens rotations, nothing else.
"""

from __future__ import annotations

import math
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




HISTORY_LENGTH = 3            # solutions kept for the start of the next solve in a family
HISTORY_WINDOW = 0.05         # ... those within this relative distance of its parameter
MAX_WEIGHT = 8.0              # the largest Lagrange weight an extrapolated start may use


def start_from_history(history, r: float, ds: float) -> np.ndarray | None:
    """An initial guess for the solve at parameter ``r`` from earlier solutions of the same
    family, ``history`` = [(r_i, x_i), ...] (``remember``): the Lagrange polynomial in r
    through up to three of them within ``HISTORY_WINDOW`` r, evaluated at r.  The solutions
    of a load basis depend smoothly on the contact half-width R, so the last basis of a
    three-point stencil in R starts with a residual O(dR^2) and the stencil's minimum one
    O(dR^3), instead of O(dR) from the nearest solution alone (docs/method.md 11).  Points
    whose extrapolation would need a weight above ``MAX_WEIGHT`` are dropped, farthest
    first.  Only solutions on the same domain family (``domain_ratio`` 1: a domain twice as
    wide has the same number of modes) take part.  None when the history has
    no solution near r."""
    pts = _near(history, r, ds)
    while pts:
        weights = _lagrange([p[0] for p in pts], r)
        if max(abs(w) for w in weights) <= MAX_WEIGHT:
            return sum(w * p[1] for w, p in zip(weights, pts))
        pts = pts[:-1]
    return None


def start_across_grids(history, coarse, r: float, ds: float, carry) -> np.ndarray | None:
    """``start_from_history`` when this grid holds a single solution (r1, x1) near r: then
    x1 + (r - r1) carry(S), S the secant slope dx/dR through the two most distant solutions
    of a coarser grid of the same domain near r (``coarse``, its history) and ``carry`` the
    linear map of its vectors onto this grid's (modes zero-padded).  The coarser grid's change
    with R stands for this grid's (they differ by its discretisation error), so the second
    basis of a grid's stencil starts O(dR x that error) off instead of O(dR)
    (docs/method.md 11)."""
    own = _near(history, r, ds)
    if len(own) == 1 and own[0][0] != r and coarse:
        r1, x1 = own[0]
        pts = sorted(_near(coarse, r, ds))
        if len(pts) >= 2 and pts[-1][0] - pts[0][0] >= abs(r - r1) / MAX_WEIGHT:
            (ra, xa), (rb, xb) = pts[0], pts[-1]
            return x1 + carry((xb - xa) * ((r - r1) / (rb - ra)))
    return start_from_history(history, r, ds)


def _histories(warm):
    """Every history list (``remember``) held in the nested dict ``warm``."""
    for value in warm.values():
        if isinstance(value, dict):
            yield from _histories(value)
        elif (isinstance(value, list) and value and isinstance(value[0], tuple)
              and len(value[0]) == 3):
            yield value


def solutions_at(warm, r: float) -> list:
    """The histories of ``warm`` as they are before a solve at parameter r, for
    ``reflect_starts``: [(history, copy of it), ...]."""
    return [(h, list(h)) for h in _histories(warm)]


def reflect_starts(warm, r: float, before: list) -> None:
    """After a solve at r with another parameter moved by +X (``before``: ``solutions_at``
    taken before it), store 2 x(0) - x(+X) as the solution at r, x(0) the unmoved solution
    at r (or, where there was none, the start the solve at +X took from its neighbours): the
    start of the solve at -X is then O(X^2) off instead of O(X) (the central differences of
    ``statics.driving_force``)."""
    for h, old in before:
        for i, (ri, xi, dsi) in enumerate(h):
            if abs(ri - r) > 1e-12 * abs(r) or any(e[1] is xi for e in old):
                continue                          # not the new solution at r
            x0 = start_from_history(old, ri, dsi)
            if x0 is not None and x0.shape == xi.shape:
                h[i] = (ri, 2.0 * x0 - xi, dsi)


def _near(history, r, ds):
    """The (r_i, x_i) of ``history`` nearest to r (at most ``HISTORY_LENGTH``, within the
    window, on the same domain family), nearest first."""
    near = sorted(((abs(ri - r), ri, xi) for ri, xi, dsi in history
                   if abs(ri - r) <= HISTORY_WINDOW * abs(r) and domain_ratio(dsi, ds) == 1),
                  key=lambda e: e[:2])
    return [(ri, xi) for _, ri, xi in near[:HISTORY_LENGTH]]


def _lagrange(rs, r):
    """The Lagrange weights of the nodes ``rs`` (distinct) at r."""
    return [math.prod((r - rj) / (ri - rj) for rj in rs if rj != ri) for ri in rs]


def remember(history: list, r: float, x: np.ndarray, ds: float) -> None:
    """Add the solution ``x`` at parameter ``r`` on the domain of wavenumber spacing ``ds`` to
    ``history``, keeping the newest ``HISTORY_LENGTH`` with distinct (r, domain)."""
    history[:] = [e for e in history if not (e[0] == r and domain_ratio(e[2], ds) == 1)
                  ][-(HISTORY_LENGTH - 1):]
    history.append((r, x, ds))


def domain_ratio(ds_old: float | None, ds: float) -> int | None:
    """How a stored solution's wavenumber spacing ``ds_old`` maps onto this grid's ``ds``:
    1 (about the same domain: mode by mode; the domain scales with R, and the load bases of a
    search lie within a few tens of per cent, the grids of one equilibrium on the same one),
    2 (this domain is twice as wide: the periodic-image check), else None (no warm start
    from it)."""
    if ds_old is None:
        return 1
    ratio = ds_old / ds
    if abs(ratio - 1.0) < 0.3:
        return 1
    if abs(ratio - 2.0) < 0.02:
        return 2
    return None


def carried_modes(f: np.ndarray, kk: int, widen: int = 1) -> np.ndarray:
    """Transforms ``f`` (modes along axis 0) carried to ``kk`` modes as a warm start:
    truncated or zero-padded (same domain), with ``widen`` = 2 first spread onto a domain twice
    as wide (its even modes are the old ones, the odd ones halfway between)."""
    if widen == 2:
        fine = np.zeros((2 * f.shape[0] - 1,) + f.shape[1:], dtype=f.dtype)
        fine[::2] = f
        fine[1::2] = 0.5 * (f[:-1] + f[1:])
        f = fine
    out = np.zeros((kk,) + f.shape[1:], dtype=f.dtype)
    m = min(kk, f.shape[0])
    out[:m] = f[:m]
    return out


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


def gmres_batch(apply, b: np.ndarray, x0: np.ndarray | None = None, *, rtol: float = 1e-12,
                max_iter: int = 300, restart: int = 60) -> list[KrylovResult]:
    """k independent systems A x_i = b_i (rows of ``b``, shape (k, N)) with one operator,
    solved in lockstep: ``apply`` maps a (k, N) block to A applied row by row, so the k
    products share one call (batched transforms).  Each system has its own Krylov basis and
    stopping test; a converged system stops being updated.  Returns one ``KrylovResult`` each.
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
        basis = np.zeros((k, m + 1, size))
        safe = np.where(beta > 0, beta, 1.0)
        basis[:, 0] = r / safe[:, None]
        hess = np.zeros((k, m + 1, m))
        cs, sn = np.zeros((k, m)), np.zeros((k, m))
        g = np.zeros((k, m + 1))
        g[:, 0] = beta
        steps = np.zeros(k, dtype=int)
        running = active.copy()
        for j in range(m):
            w = apply(basis[:, j])
            count += 1
            v = basis[:, : j + 1]                                # (k, j+1, N)
            h = np.matmul(v, w[:, :, None])[:, :, 0]             # (k, j+1)
            w = w - np.matmul(h[:, None, :], v)[:, 0]
            h2 = np.matmul(v, w[:, :, None])[:, :, 0]
            w = w - np.matmul(h2[:, None, :], v)[:, 0]
            h += h2
            hn = np.linalg.norm(w, axis=1)
            for i in np.flatnonzero(running):
                col = np.concatenate([h[i], [hn[i]]])
                for p in range(j):
                    t = cs[i, p] * col[p] + sn[i, p] * col[p + 1]
                    col[p + 1] = -sn[i, p] * col[p] + cs[i, p] * col[p + 1]
                    col[p] = t
                rho = np.hypot(col[j], col[j + 1])
                cs[i, j], sn[i, j] = (1.0, 0.0) if rho == 0.0 else (col[j] / rho, col[j + 1] / rho)
                col[j], col[j + 1] = rho, 0.0
                hess[i, : j + 2, j] = col
                g[i, j + 1] = -sn[i, j] * g[i, j]
                g[i, j] = cs[i, j] * g[i, j]
                steps[i] = j + 1
                if abs(g[i, j + 1]) <= target[i] or hn[i] == 0.0:
                    running[i] = False
            if not running.any():
                break
            basis[:, j + 1] = w / np.where(hn > 0, hn, 1.0)[:, None]
        for i in np.flatnonzero(active):
            s_i = steps[i]
            if s_i:
                y = np.linalg.solve(np.triu(hess[i, :s_i, :s_i]), g[i, :s_i])
                x[i] = x[i] + y @ basis[i, :s_i]
        r = b - apply(x)
        count += 1
    res = np.linalg.norm(r, axis=1) / np.where(bnorm > 0, bnorm, 1.0)
    return [KrylovResult(x[i], count, float(res[i]), bool(res[i] <= 10.0 * rtol)) for i in range(k)]


__all__ = ["KrylovResult", "carried_modes", "domain_ratio", "gmres", "gmres_batch", "remember",
           "reflect_starts", "single_blas_thread", "solutions_at", "start_across_grids",
           "start_from_history"]
