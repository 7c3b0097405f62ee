"""Gradient profiles g~(x) of a graded substrate property ([Gvar], [Yvar], docs/model.md 1).

A graded property is  P(x) = P_mean + a g~(x)  with g~ odd, g~(+-inf) = +-1 (so the property
varies by 2a in total) and maximum slope g~'(0) / L.  The paper's profile is (2/pi) arctan(x/L);
tanh(x/L) and the linear ramp clip(x/L, -1, 1) are offered as alternatives.  Every profile
returns (g~(x), g~'(x)) for arrays x in the same length unit as L; ``max_slope`` is
max |g~'| (per unit length) so that the largest property gradient is a * max_slope.
"""

from __future__ import annotations

import numpy as np

PROFILES = ("arctan", "tanh", "linear")


def profile_values(name: str, x, length: float):
    """(g~(x), g~'(x)) of the named profile with length scale ``length``."""
    x = np.asarray(x, dtype=float)
    t = x / length
    if name == "arctan":
        return (2.0 / np.pi) * np.arctan(t), (2.0 / np.pi) / (length * (1.0 + t * t))
    if name == "tanh":
        th = np.tanh(t)
        return th, (1.0 - th * th) / length
    if name == "linear":
        inside = np.abs(t) < 1.0
        return np.clip(t, -1.0, 1.0), np.where(inside, 1.0 / length, 0.0)
    raise ValueError(f"unknown gradient profile {name!r}; allowed: {', '.join(PROFILES)}")


def slope_jumps(name: str, length: float) -> tuple:
    """The points where g~' jumps, ((x_j, g~'(x_j+) - g~'(x_j-)), ...): the linear ramp's
    corners (-L, +1/L) and (L, -1/L); none for the smooth profiles."""
    if name == "linear":
        return ((-length, 1.0 / length), (length, -1.0 / length))
    if name in PROFILES:
        return ()
    raise ValueError(f"unknown gradient profile {name!r}; allowed: {', '.join(PROFILES)}")


def max_slope(name: str, length: float) -> float:
    """max |g~'(x)|: 2/(pi L) (arctan), 1/L (tanh), 1/L (linear)."""
    return {"arctan": 2.0 / (np.pi * length), "tanh": 1.0 / length, "linear": 1.0 / length}[name]
