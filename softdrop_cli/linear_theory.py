"""Validity of the linear (small-deformation) theory, judged from the results of one state.

:func:`linear_theory` gives the verdict "valid" | "strained" | "outside" and the ratio
max(H/h, H/R) that the records (:mod:`softdrop_cli.records`), the scene file and the sweep
kinds report; :func:`with_note` adds its sentence to a solver message.
"""

from __future__ import annotations

import math
from typing import Any

__all__ = ["LINEAR_THEORY_STRAINED", "LINEAR_THEORY_OUTSIDE", "LINEAR_THEORY_VALUES",
           "linear_theory_verdict", "linear_theory", "linear_theory_of_state", "with_note"]

# --------------------------------------------------------------------------------------------
# Validity of the linear (small-deformation) theory, from the results the solver returns
# --------------------------------------------------------------------------------------------

# The model is linear elasticity with the surface loads applied at the undeformed surface: its
# neglected terms are of the relative size of the deformation gradients. The measure is the
# largest wetting-ridge height H over the two lengths the deformation must stay small against,
# ratio = max(H / h, H / R) (h the layer thickness, R the contact half-width); the neglected
# terms are then of relative size ~ratio: "valid" up to LINEAR_THEORY_STRAINED (~10 %),
# "strained" up to LINEAR_THEORY_OUTSIDE (~30 %), "outside" beyond. (The maximum surface slope
# of the profile is not used: next to a contact line it is set by gamma sin(theta) / Upsilon and
# grows like log(dx) under the xi log xi term, so it depends on the grid, not on the scene.)
LINEAR_THEORY_STRAINED = 0.1
LINEAR_THEORY_OUTSIDE = 0.3
LINEAR_THEORY_VALUES = ("valid", "strained", "outside")


def linear_theory_verdict(ratio: float | None) -> str:
    """"valid" | "strained" | "outside" for a ratio; "" if there is none (NaN, None)."""
    if ratio is None or not math.isfinite(ratio):
        return ""
    if ratio <= LINEAR_THEORY_STRAINED:
        return "valid"
    return "strained" if ratio <= LINEAR_THEORY_OUTSIDE else "outside"


def linear_theory(ridge_heights_m, half_width_m: float, thickness_m: float) -> dict[str, Any]:
    """The validity record of one equilibrium: ``linear_theory`` (verdict, None if undefined),
    ``linear_theory_ratio`` (max(H/h, H/R)) and ``note`` (a sentence for the message, "" when
    valid)."""
    try:
        heights = [abs(float(x)) for x in ridge_heights_m]
        h, r = float(thickness_m), float(half_width_m)
    except (TypeError, ValueError):
        return {"linear_theory": None, "linear_theory_ratio": None, "note": ""}
    if not (heights and all(map(math.isfinite, heights + [h, r])) and h > 0 and r > 0):
        return {"linear_theory": None, "linear_theory_ratio": None, "note": ""}
    height = max(heights)
    by_h, by_r = height / h, height / r
    ratio = max(by_h, by_r)
    verdict = linear_theory_verdict(ratio)
    note = ""
    if verdict != "valid":
        length, value = (("layer thickness h", h) if by_h >= by_r
                         else ("contact half-width R", r))
        note = (f"linear theory {verdict}: ridge height {height * 1e6:.3g} um = {ratio:.2g} x "
                f"the {length} ({value * 1e6:.3g} um; valid up to {LINEAR_THEORY_STRAINED:g}, "
                f"outside above {LINEAR_THEORY_OUTSIDE:g})")
    return {"linear_theory": verdict, "linear_theory_ratio": ratio, "note": note}


def linear_theory_of_state(state: Any, thickness_m: float) -> dict[str, Any]:
    """:func:`linear_theory` of a StaticState-like record (missing fields: undefined)."""
    return linear_theory((getattr(state, "ridge_height_left_m", math.nan),
                          getattr(state, "ridge_height_right_m", math.nan)),
                         getattr(state, "contact_half_width_m", math.nan), thickness_m)


def with_note(message: str, note: str) -> str:
    """The solver's message with one more sentence."""
    if not note:
        return str(message)
    return f"{message}; {note}" if message else note
