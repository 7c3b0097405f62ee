"""Test-only reference solvers of the FULL variable-coefficient problems (all orders in a).

They share with the production code only the uniform-layer kernel (itself held against closed
forms in test_layer.py) and nothing of the O(a) formulas, the kink subtraction or the grid logic.
"""

from __future__ import annotations

import numpy as np

from softdrop_cli.physics import layer
from softdrop_cli.physics.geometry import droplet_arc
from softdrop_cli.physics.loads import ContactLoads


def graded_tension_full(nd, theta_left, theta_right, domain, n, profile, amplitude,
                        tol=1e-14, max_iter=500):
    """Surface displacement spectra for Upsilon(x) = sigma + a g~(x), all orders in a.

    Plain Fourier-Galerkin on a periodic domain of width ``domain`` with n points (no singularity
    treatment): the tension term is split as sigma s^2 (implicit, per mode) plus the variable
    part a g~ d_xx (explicit, a product in x), and the fixed point
        v = (I + C Lambda_sigma)^-1 C [L0 + a F(g~ (k^2 u_xx, w_xx))]
    is iterated to ``tol``; it converges geometrically for |a| max|g~| < sigma.
    Returns (s, u_hat, w_hat) at s_k = 2 pi k / domain, k = 0..n/2.
    """
    arc = droplet_arc(theta_left, theta_right, nd.area, nd.gamma)
    loads = ContactLoads.from_angles(theta_left, theta_right, nd.gamma, arc.pressure, arc.half_width)
    dx = domain / n
    x = dx * (np.arange(n) - n // 2)
    s = 2 * np.pi / domain * np.arange(n // 2 + 1)
    t0, n0 = loads.transforms(s)
    g = profile(x)
    phase = (-1.0) ** np.arange(s.size)

    def to_x(f_hat):
        return np.fft.irfft(f_hat * phase / dx, n)

    def to_s(f):
        return np.fft.rfft(f) * phase * dx

    u_hat, w_hat = layer.surface_response(s, t0, n0, nd.sigma, nd.kappa)
    for _ in range(max_iter):
        tx = to_s(g * to_x(-(s * s) * u_hat)) * nd.k2 * amplitude
        nx = to_s(g * to_x(-(s * s) * w_hat)) * amplitude
        u_new, w_new = layer.surface_response(s, t0 + tx, n0 + nx, nd.sigma, nd.kappa)
        change = np.max(np.abs(u_new - u_hat)) + np.max(np.abs(w_new - w_hat))
        u_hat, w_hat = u_new, w_new
        if change < tol * (np.max(np.abs(w_hat)) + np.max(np.abs(u_hat))):
            return s, u_hat, w_hat
    raise RuntimeError("fixed point did not converge")
