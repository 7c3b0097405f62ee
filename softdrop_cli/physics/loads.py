"""Contact-line loads and their Fourier transforms ([flr], [stressBCstatic], MODEL.md section 3).

Nondimensional: line forces in units of G h, pressure in units of G, lengths in units of h.
With f^(s) = ∫ f e^{-isx} dx:

    T(x) = f_l delta(x + R) - f_r delta(x - R)
        -> T^(s) = f_l e^{isR} - f_r e^{-isR}
    N(x) = n_l delta(x + R) + n_r delta(x - R) - Pi H(R - |x|)
        -> N^(s) = n_l e^{isR} + n_r e^{-isR} - 2 Pi sin(sR)/s      (-2 Pi R at s = 0)

where f_{l,r} = gamma (cos theta_{l,r} - cos theta_Y) with theta_Y = 90 deg, n_{l,r} = gamma sin theta_{l,r}.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class ContactLoads:
    """Loads of one droplet state (nondimensional)."""

    f_left: float      # tangential line force at x = -R, positive along +x
    f_right: float     # tangential line force at x = +R, positive along -x
    n_left: float      # normal line force at x = -R, positive upward
    n_right: float     # normal line force at x = +R
    pressure: float    # Laplace pressure under |x| < R, pushing down
    half_width: float  # R

    @classmethod
    def from_angles(cls, theta_left: float, theta_right: float, surface_tension: float,
                    pressure: float, half_width: float) -> "ContactLoads":
        """[flr] with theta_Y = 90 deg, so cos theta_Y = 0."""
        return cls(
            f_left=surface_tension * np.cos(theta_left),
            f_right=surface_tension * np.cos(theta_right),
            n_left=surface_tension * np.sin(theta_left),
            n_right=surface_tension * np.sin(theta_right),
            pressure=pressure,
            half_width=half_width,
        )

    def transforms(self, s: np.ndarray):
        """(T^(s), N^(s)) for s >= 0."""
        s = np.asarray(s, dtype=float)
        r = self.half_width
        e_plus = np.exp(1j * s * r)
        e_minus = np.conj(e_plus)
        with np.errstate(invalid="ignore", divide="ignore"):
            box = np.where(s > 0.0, 2.0 * np.sin(s * r) / np.where(s > 0, s, 1.0), 2.0 * r)
        t_hat = self.f_left * e_plus - self.f_right * e_minus
        n_hat = self.n_left * e_plus + self.n_right * e_minus - self.pressure * box
        return t_hat, n_hat
