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


def _chebyshev(n):
    """Chebyshev-Gauss-Lobatto points cos(pi j/n), j = 0..n, and their differentiation matrix."""
    j = np.arange(n + 1)
    x = np.cos(np.pi * j / n)
    c = np.where((j == 0) | (j == n), 2.0, 1.0) * (-1.0) ** j
    d = np.outer(c, 1.0 / c) / (x[:, None] - x[None, :] + np.eye(n + 1))
    return x, d - np.diag(d.sum(axis=1))


def variable_modulus_full(nd, loads, domain, n_x, n_z, profile, amplitude, tol=1e-13,
                          max_iter=2000, pad=2):
    """Surface displacement spectra for G(x) = 1 + a g~(x), all orders in a.

    Fourier (x: n_x points on the periodic domain) x Chebyshev collocation (z: n_z + 1
    Gauss-Lobatto points) of the incompressible equations with the true stresses as unknowns,
    Y = (u^, w^, tau_xz^, tau_zz^) per mode (tau = 2 G eps - p I, tau_xx = tau_zz + 4 G u_x):
        u_z = tau_xz / G - w_x,  w_z = -u_x,  d_z tau_xz = -d_x (tau_zz + 4 G u_x),
        d_z tau_zz = -d_x tau_xz,
    base u = w = 0, top tau_xz - kappa u_xx = T, tau_zz - sigma w_xx = N (rows of the boundary
    nodes replaced).  1/G = 1 - a g~/(1 + a g~) and G u_x = u_x + a g~ u_x: the G = 1 part is
    factorised mode by mode; the rest are products on a ``pad``-times finer x grid (no
    aliasing), and the whole system is solved by GMRES preconditioned with the G = 1 operator.
    Nothing is shared with the production O(a) code (no eigenstress, no Green's function, no z
    quadrature); loads from ``ContactLoads`` only.  Returns (s, u_hat, w_hat, matvecs) at
    s_k = 2 pi k / domain, k = 0..n_x/2 (the last, Nyquist, mode is not solved: zero).
    """
    import scipy.linalg as sla
    from scipy.sparse.linalg import LinearOperator, gmres

    sigma, kappa = nd.sigma, nd.kappa
    nk = n_x // 2 + 1
    s = 2.0 * np.pi / domain * np.arange(nk)
    t_hat, n_hat = loads.transforms(s)
    t_hat[-1] = n_hat[-1] = 0.0
    _, dc = _chebyshev(n_z)
    d1 = 2.0 * dc                                   # d/dz with z = (1 + x)/2: node 0 = top
    m = n_z + 1
    eye, zero = np.eye(m), np.zeros((m, m))
    top, bot = 0, n_z
    lus = []
    for sk in s:
        isk = 1j * sk
        a = np.block([[d1, isk * eye, -eye, zero],
                      [isk * eye, d1, zero, zero],
                      [-4.0 * sk * sk * eye, zero, d1, isk * eye],
                      [zero, zero, isk * eye, d1]]).astype(complex)
        for row, col in ((bot, bot), (m + bot, m + bot)):
            a[row] = 0.0
            a[row, col] = 1.0
        a[2 * m + top] = 0.0
        a[2 * m + top, 2 * m + top], a[2 * m + top, top] = 1.0, kappa * sk * sk
        a[3 * m + top] = 0.0
        a[3 * m + top, 3 * m + top], a[3 * m + top, m + top] = 1.0, sigma * sk * sk
        lus.append(sla.lu_factor(a))
    rhs0 = np.zeros((nk, 4 * m), dtype=complex)
    rhs0[:, 2 * m + top] = t_hat
    rhs0[:, 3 * m + top] = n_hat
    n_f = pad * n_x
    dx_f = domain / n_f
    ag = amplitude * profile(dx_f * (np.arange(n_f) - n_f // 2))
    ag_over = ag / (1.0 + ag)
    ph = (-1.0) ** np.arange(n_f // 2 + 1)

    def to_x(f):
        spec = np.zeros((m, n_f // 2 + 1), dtype=complex)
        spec[:, :nk - 1] = f[:nk - 1].T
        return np.fft.irfft(spec * ph / dx_f, n_f, axis=1)

    def to_s(f):
        return (np.fft.rfft(f, axis=1) * ph * dx_f)[:, :nk].T

    def solve(b):
        return np.array([sla.lu_solve(lu, bk) for lu, bk in zip(lus, b)])

    y0 = solve(rhs0)
    if amplitude == 0.0:
        return s, y0[:, top], y0[:, m + top], 0
    count = [0]

    def matvec(v):
        count[0] += 1
        y = v.reshape(y0.shape)
        rhs = np.zeros_like(y)
        rhs[:, :m] = -to_s(ag_over * to_x(y[:, 2 * m:3 * m]))
        rhs[:, 2 * m:3 * m] = -1j * s[:, None] * to_s(4.0 * ag * to_x(1j * s[:, None] * y[:, :m]))
        rhs[:, bot] = 0.0
        rhs[:, 2 * m + top] = 0.0
        return (y - solve(rhs)).ravel()

    op = LinearOperator((y0.size, y0.size), matvec=matvec, dtype=complex)
    y, info = gmres(op, y0.ravel(), rtol=tol, atol=0.0, restart=200, maxiter=max_iter)
    if info != 0:
        raise RuntimeError(f"GMRES did not converge (info {info})")
    y = y.reshape(y0.shape)
    return s, y[:, top], y[:, m + top], count[0]
