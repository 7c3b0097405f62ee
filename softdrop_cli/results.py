"""SI result records of the physics kernel -> user-unit dicts (JSON, tables, sweep files).

One declarative table per result kind: (user key, record attribute, unit, SI -> user factor,
long name).  The CLI and the sweep kinds both read these tables, so a quantity has one name and
one unit everywhere.  Gradient amplitudes and slopes are in the graded property's unit: mN/m and
mN/m per um for a surface-energy gradient, kPa and kPa per um for a stiffness gradient.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

DEG = 180.0 / math.pi


@dataclass(frozen=True)
class Field:
    key: str
    attr: str
    unit: str
    factor: float
    long_name: str


AMPLITUDE_UNIT = {"surface_energy": ("mN/m", 1e3), "shear_modulus": ("kPa", 1e-3), "none": ("", 1.0)}


def _num(x) -> float | None:
    x = float(x)
    return x if math.isfinite(x) else None


def threshold_to_user(res) -> dict[str, Any]:
    """ThresholdResult -> dict in user units (angles deg, amplitude and slope in the graded
    property's unit, slope per um)."""
    unit, f = AMPLITUDE_UNIT.get(res.property, ("", 1.0))
    err = res.error_estimate
    return {
        "status": res.status, "message": res.message, "property": res.property,
        "threshold_deg": res.threshold_deg,
        "threshold_amplitude": _num(res.threshold_amplitude * f),
        "threshold_amplitude_unit": unit,
        "threshold_relative_variation": _num(res.threshold_relative_variation),
        "threshold_max_slope_per_um": _num(res.threshold_max_slope * f * 1e-6),
        "threshold_slope_unit": f"{unit} per um",
        "gradient_definition": "maximum slope a max|g~'| of the profile (2a/(pi L) for arctan)",
        "delta_theta_at_threshold_deg": _num(res.delta_theta_at_threshold_rad * DEG),
        "error_estimate": {
            "threshold_amplitude": _num(err.get("threshold_amplitude", math.nan) * f),
            "threshold_relative_variation": _num(err.get("threshold_relative_variation", math.nan)),
            "threshold_max_slope_per_um": _num(err.get("threshold_max_slope", math.nan) * f * 1e-6),
            "delta_theta_at_threshold_deg": _num(err.get("delta_theta_at_threshold_rad", math.nan) * DEG),
        },
        "gradient_model_used": res.gradient_model_used,
        "model_error_estimate": {
            "threshold_amplitude": _num(res.model_error_estimate.get("threshold_amplitude", math.nan) * f),
            "threshold_relative_variation": _num(res.model_error_estimate.get("threshold_relative_variation", math.nan)),
            "threshold_max_slope_per_um": _num(res.model_error_estimate.get("threshold_max_slope", math.nan) * f * 1e-6),
            "delta_theta_at_threshold_deg": _num(res.model_error_estimate.get("delta_theta_at_threshold_rad", math.nan) * DEG),
        },
        "samples": [{"amplitude": a * f, "delta_theta_deg": d * DEG} for a, d in res.samples],
        "n_solves": res.n_solves,
        "wall_time_s": res.wall_time_s,
    }


def asymmetry_to_user(points, prop: str) -> list[dict[str, Any]]:
    unit, f = AMPLITUDE_UNIT.get(prop, ("", 1.0))
    return [{
        "relative_variation": p.relative_variation, "amplitude": p.amplitude * f,
        "amplitude_unit": unit,
        "delta_theta_deg": _num(p.delta_theta_rad * DEG),
        "delta_theta_error_deg": _num(p.delta_theta_error_rad * DEG),
        "theta_left_deg": _num(p.state.theta_left_rad * DEG),
        "theta_right_deg": _num(p.state.theta_right_rad * DEG),
        "gradient_model_used": p.state.gradient_model_used,
        "model_error_delta_theta_deg": _num(p.state.model_error_estimate.get("delta_theta_rad", math.nan) * DEG),
        "status": p.state.status, "message": p.state.message,
    } for p in points]


VELOCITY_FIELDS = (
    Field("velocity_um_s", "velocity_m_s", "um/s", 1e6, "steady droplet speed"),
    Field("energy_release_rate_W_m", "energy_release_rate_W_m", "W/m", 1.0,
          "rate of total-energy release per unit contact-line length"),
    Field("dissipation_W_m", "dissipation_W_m", "W/m", 1.0,
          "power dissipated in the substrate per unit contact-line length"),
    Field("delta_theta_deg", "delta_theta_rad", "deg", DEG, "static contact-angle asymmetry"),
    Field("driving_force_N_m", "driving_force_N_m", "N/m", 1.0,
          "force along +x on the resting droplet, -dE_total/dX (pinned droplets too)"),
)


def velocity_to_user(res) -> dict[str, Any]:
    out: dict[str, Any] = {"status": res.status, "message": res.message}
    for f in VELOCITY_FIELDS:
        out[f.key] = _num(getattr(res, f.attr) * f.factor)
    out["direction"] = res.direction
    out["dissipation_convention"] = res.dissipation_convention
    # the moving droplet is the paper's first-order model (its static state too); uniform: none
    out["gradient_model_used"] = (res.static.gradient_model_used if res.static is not None
                                  else "first_order")

    out["dissipation_work_rate_W_m"] = _num(res.dissipation_work_rate_W_m)
    out["error_estimate"] = {f.key: _num(res.error_estimate.get(f.attr, math.nan) * f.factor)
                             for f in VELOCITY_FIELDS}

    out["wall_time_s"] = res.wall_time_s
    return out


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
