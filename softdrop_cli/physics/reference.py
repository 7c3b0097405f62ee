"""Closed-form reference solutions and limits (docs/model.md 10): one truth for the tests,
the docs and the benchmarks.  These are written as literally as possible from their sources,
with plain cosh/sinh (valid for moderate s h), never via the production code paths.
"""

from __future__ import annotations

import math

import numpy as np


def normal_kernel_k2_zero(s, thickness, shear_modulus, surface_tension):
    """w^(s, h) / N^(s) for k^2 = 0 and no tangential load (docs/model.md 4):

        w^ = N^ / (Upsilon s^2 + 2 G |s| (cosh 2sh + 2 s^2 h^2 + 1)/(sinh 2sh - 2sh)).

    Plain hyperbolic functions: use for s h <~ 300 only.
    """
    s = np.abs(np.asarray(s, dtype=float))
    sh = s * thickness
    stiff = 2.0 * shear_modulus * s * (np.cosh(2 * sh) + 2 * sh**2 + 1) / (np.sinh(2 * sh) - 2 * sh)
    return 1.0 / (surface_tension * s**2 + stiff)


def half_space_normal_kernel(s, shear_modulus, surface_tension):
    """w^/N^ of an incompressible half-space with surface tension: 1/(2 G |s| + Upsilon s^2)."""
    s = np.abs(np.asarray(s, dtype=float))
    return 1.0 / (2.0 * shear_modulus * s + surface_tension * s**2)


def layer_compliance_plain(s, thickness, shear_modulus):
    """The tension-free compliance matrix of docs/model.md 4 with plain cosh/sinh (s h <~ 300):

        (u^, w^) = [[S+, 2i s^2 h^2], [-2i s^2 h^2, S-]] (T^, N^) / (2 G s Delta).
    Returns (c_tt, c_tn, c_nt, c_nn).
    """
    s = np.asarray(s, dtype=float)
    sh = s * thickness
    delta = np.cosh(2 * sh) + 2 * sh**2 + 1
    d = 2 * shear_modulus * s * delta
    return ((np.sinh(2 * sh) + 2 * sh) / d, 2j * sh**2 / d, -2j * sh**2 / d,
            (np.sinh(2 * sh) - 2 * sh) / d)


def simple_shear_compliance(thickness, shear_modulus):
    """s -> 0: a uniform tangential traction shears the layer, u^(0) = T^(0) h / G."""
    return thickness / shear_modulus


def symmetric_droplet_90deg(area):
    """theta_l = theta_r = 90 deg: a half disc, R = rho = sqrt(2A/pi), L = pi rho."""
    rho = math.sqrt(2.0 * area / math.pi)
    return {"radius": rho, "half_width": rho, "arc_length": math.pi * rho}


def karpitschka_rotation(line_force, surface_tension, shear_modulus, relaxation_time, speed, exponent):
    """Ridge rotation of a single line force moving slowly over a thick layer (docs/model.md 10.6,
    Karpitschka et al. 2015):

        phi = (gamma sin(theta) / (2 Upsilon)) (n / cos(n pi/2)) (2 G t_v v / Upsilon)^n,

    and the full dissipation per unit length is line_force * v * phi.
    """
    n = exponent
    return (line_force / (2.0 * surface_tension) * n / math.cos(0.5 * math.pi * n)
            * (2.0 * shear_modulus * relaxation_time * speed / surface_tension) ** n)


def half_space_line_force_drag(line_force, sigma, tau, exponent):
    """Exact (any v) full dissipation / v of a line force on an incompressible half-space with
    surface tension (nondimensional): (2 c^2/pi) sin(n pi/2) tau^n ∫_0^inf s^n / |2 g + sigma s|^2 ds,
    g = 1 + (s tau)^n e^{-i n pi/2}."""
    from scipy.integrate import quad

    n = exponent

    def f(t):
        s = math.exp(t)
        g = 1.0 + (s * tau) ** n * complex(math.cos(0.5 * math.pi * n), -math.sin(0.5 * math.pi * n))
        return s**n / abs(2.0 * g + sigma * s) ** 2 * s

    top = 1e14
    val = quad(f, math.log(1e-10), math.log(top), limit=400, epsabs=0, epsrel=1e-11)[0]
    val += top ** (n - 1.0) / ((1.0 - n) * sigma**2)     # beyond: |2g + sigma s| -> sigma s
    return 2.0 * line_force**2 / math.pi * math.sin(0.5 * math.pi * n) * tau**n * val
