"""Droplet geometry: a circular liquid arc of given area and contact angles (docs/model.md 2).

Given the contact angles theta_l, theta_r and the cross-sectional area A, with Theta = theta_l +
theta_r the arc subtends the angle Theta and

    rho    = sqrt(2 A / (Theta - sin Theta))      arc radius                 [m]
    L_drop = rho * Theta                          liquid-gas arc length      [m]
    Pi     = gamma / rho                          Laplace pressure           [Pa]
    R      = (rho / 2) (sin theta_l + sin theta_r) contact-line half-width   [m]

R is the horizontal half-projection of the chord, so 2 R Pi = gamma (sin theta_l + sin theta_r):
the vertical line forces and the pressure balance exactly.  Any consistent unit system works
(the kernel uses lengths / h).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class DropletArc:
    """Circular-arc droplet; lengths in the caller's unit, pressure in surface tension / length."""

    radius: float
    arc_length: float
    pressure: float
    half_width: float


def _theta_minus_sin(theta: float) -> float:
    """Theta - sin(Theta) without cancellation for small Theta."""
    if theta < 1e-2:
        t2 = theta * theta
        return theta * t2 / 6.0 * (1.0 - t2 / 20.0 * (1.0 - t2 / 42.0))
    return theta - np.sin(theta)


def droplet_arc(theta_left: float, theta_right: float, area: float, surface_tension: float) -> DropletArc:
    """Arc radius, arc length, Laplace pressure and contact half-width (docs/model.md 2).

    Angles in rad, each in (0, pi); ``area`` in length^2; ``surface_tension`` in force/length.
    """
    if not (0.0 < theta_left < np.pi and 0.0 < theta_right < np.pi):
        raise ValueError("contact angles must lie in (0, pi)")
    if not area > 0.0:
        raise ValueError("droplet area must be > 0")
    big_theta = theta_left + theta_right
    rho = np.sqrt(2.0 * area / _theta_minus_sin(big_theta))
    return DropletArc(
        radius=float(rho),
        arc_length=float(rho * big_theta),
        pressure=float(surface_tension / rho),
        half_width=float(0.5 * rho * (np.sin(theta_left) + np.sin(theta_right))),
    )
