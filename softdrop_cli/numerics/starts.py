"""Initial guesses for the Krylov solves of the full models (``krylov``): families of solves
that differ by a parameter (a load basis's contact half-width R, a grid's resolution, the
droplet's shift X) start from what the earlier ones found (docs/method.md 11).

A *history* is a list of (r, x, ds): the solution x at parameter r on the domain of wavenumber
spacing ds, newest last (``remember``).  Starts are linear combinations of stored solutions, so
they change only the Krylov part of a result, never what it converges to.
"""

from __future__ import annotations

import math

import numpy as np

HISTORY_LENGTH = 3            # solutions kept for the start of the next solve in a family
HISTORY_WINDOW = 0.05         # ... those within this relative distance of its parameter
MAX_WEIGHT = 8.0              # the largest Lagrange weight an extrapolated start may use


def start_from_history(history, r: float, ds: float) -> np.ndarray | None:
    """An initial guess for the solve at parameter ``r`` from earlier solutions of the same
    family, ``history`` = [(r_i, x_i, ds_i), ...] (``remember``): the Lagrange polynomial in r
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


def coarser_family(warm, family: tuple):
    """The key in ``warm`` of the history of the next coarser grid of ``family`` =
    ("history", size, *rest): the largest size below ``family``'s with the same rest (z nodes,
    loads); None if there is none."""
    return max((k for k in warm if isinstance(k, tuple) and len(k) == len(family)
                and k[0] == family[0] and k[2:] == family[2:] and k[1] < family[1]),
               default=None)


def _histories(warm):
    """Every history list (``remember``) held in the nested dict ``warm``."""
    for value in warm.values():
        if isinstance(value, dict):
            yield from _histories(value)
        elif (isinstance(value, list) and value and isinstance(value[0], tuple)
              and len(value[0]) == 3):
            yield value


def snapshot(warm) -> list:
    """The histories of ``warm`` as they are before a solve, for ``reflect_starts``:
    [(history, copy of it), ...]."""
    return [(h, list(h)) for h in _histories(warm)]


def reflect_starts(warm, r: float, before: list) -> None:
    """After a solve at r with another parameter moved by +X (``before``: the ``snapshot``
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


def seed_combination(warm: dict, r: float, coefficients) -> None:
    """For every history of blocks of k solutions in ``warm`` (keys ("history", ..., k), k =
    len(``coefficients``)), store the combination sum_j c_j x_j at r (the Lagrange start of
    its block there) as the history of the one combined system (key (..., 1)): the systems
    are linear in their right-hand sides, so that is the combined load's solution, the start
    of a solve for it (``statics.driving_force``: the load basis's solutions at the state's R
    start the single-load shifted solves)."""
    c = np.asarray(coefficients, dtype=float)
    k = c.size
    for key in list(warm):
        if not (isinstance(key, tuple) and len(key) > 1 and key[0] == "history"
                and key[-1] == k and k > 1):
            continue
        block, ds = _start_at(warm[key], r)
        if block is None or block.shape[0] != k:
            continue
        warm[key[:-1] + (1,)] = [(r, (c @ block)[None, :], ds)]


def seed_combination_per_load(sources, dest: dict, r: float, coefficients) -> None:
    """``seed_combination`` where each load keeps its own warm dict (``sources``[j] that of
    load j, solutions one vector each): every history family the loads share gets, in
    ``dest`` (the combined load's dict), the combination sum_j c_j x_j(r)."""
    c = np.asarray(coefficients, dtype=float)
    if len(sources) != c.size:
        return
    for fam in [k for k in sources[0] if isinstance(k, tuple) and k and k[0] == "history"]:
        parts, ds = [], None
        for src in sources:
            x, ds = _start_at(src.get(fam, []), r)
            if x is None:
                break
            parts.append(x)
        else:
            dest[fam] = [(r, sum(cj * xj for cj, xj in zip(c, parts)), ds)]


def _start_at(history, r: float):
    """(``start_from_history`` at r on the domain of the solution nearest r, that ds), or
    (None, None) for an empty history."""
    if not history:
        return None, None
    ds = min(history, key=lambda e: abs(e[0] - r))[2]
    return start_from_history(history, r, ds), ds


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


__all__ = ["HISTORY_LENGTH", "HISTORY_WINDOW", "MAX_WEIGHT", "carried_modes", "coarser_family",
           "seed_combination", "seed_combination_per_load",
           "domain_ratio", "reflect_starts", "remember", "snapshot", "start_across_grids",
           "start_from_history"]
