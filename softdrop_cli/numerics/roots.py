"""A bracketed scalar root: Brent's method (inverse quadratic interpolation, secant steps and
bisection), for the solver's few one-dimensional roots.

Written here instead of ``scipy.optimize.brentq`` because importing ``scipy.optimize`` costs
every process 0.14 s on top of the ``scipy.special`` the solver needs anyway (measured on the
2-core machine: 0.135-0.139 s in three fresh interpreters; a uniform equilibrium at tolerance
1e-6 solves in 0.04 s), for one root of a smooth monotone function per search step.  The
algorithm is R. P. Brent, "Algorithms for Minimization without Derivatives" (1973), ch. 4, with
a stopping rule like ``brentq``'s: the bracket around the root shorter than
``xtol + rtol * |x|``.
"""

from __future__ import annotations

import math
from typing import Callable

__all__ = ["bracketed_root"]


def bracketed_root(f: Callable[[float], float], a: float, b: float, *, xtol: float = 2e-12,
                   rtol: float = 8.881784197001252e-16, maxiter: int = 100) -> float:
    """A root of ``f`` in [a, b], where f(a) and f(b) differ in sign (or one is zero).

    Parameters
    ----------
    f : callable
        A continuous function of one float.
    a, b : float
        The bracket's ends (either order).
    xtol, rtol : float
        The root x is returned when the bracket around it is shorter than
        ``xtol + rtol * |x|``.
    maxiter : int
        At most this many evaluations of ``f`` after the two ends.

    Returns
    -------
    float
        The root.

    Raises
    ------
    ValueError
        f(a) and f(b) have the same sign, or an end is not finite.
    RuntimeError
        No convergence within ``maxiter`` evaluations, or f returned NaN.
    """
    if not (math.isfinite(a) and math.isfinite(b)):
        raise ValueError(f"bracket [{a!r}, {b!r}] is not finite")
    fa, fb = float(f(a)), float(f(b))
    if fa == 0.0:
        return float(a)
    if fb == 0.0:
        return float(b)
    if math.isnan(fa) or math.isnan(fb) or (fa > 0.0) == (fb > 0.0):
        raise ValueError(f"f({a!r}) = {fa!r} and f({b!r}) = {fb!r} do not bracket a root")
    # b: the best estimate; a: the previous one; c: the other end of the bracket [b, c]
    c, fc = a, fa
    d = e = b - a
    for _ in range(maxiter):
        if (fb > 0.0) == (fc > 0.0):          # keep the root between b and c
            c, fc = a, fa
            d = e = b - a
        if abs(fc) < abs(fb):                 # b the end with the smaller residual
            a, b, c = b, c, b
            fa, fb, fc = fb, fc, fb
        tol = 0.5 * (xtol + rtol * abs(b))
        half = 0.5 * (c - b)
        if abs(half) <= tol or fb == 0.0:
            return float(b)
        if abs(e) >= tol and abs(fa) > abs(fb):
            # interpolation: secant through a, b, or inverse quadratic through a, b, c
            s = fb / fa
            if a == c:
                p, q = 2.0 * half * s, 1.0 - s
            else:
                q, r = fa / fc, fb / fc
                p = s * (2.0 * half * q * (q - r) - (b - a) * (r - 1.0))
                q = (q - 1.0) * (r - 1.0) * (s - 1.0)
            if p > 0.0:
                q = -q
            else:
                p = -p
            # accept the step if it stays inside the bracket and shrinks faster than bisection
            if 2.0 * p < min(3.0 * half * q - abs(tol * q), abs(e * q)):
                e, d = d, p / q
            else:
                d = e = half
        else:
            d = e = half
        a, fa = b, fb
        b = b + (d if abs(d) > tol else math.copysign(tol, half))
        fb = float(f(b))
        if math.isnan(fb):
            raise RuntimeError(f"f({b!r}) is NaN")
    raise RuntimeError(f"no convergence in {maxiter} evaluations")
