"""Response of an incompressible elastic layer with surface tension (docs/model.md 4).

Nondimensional throughout: lengths / h, stresses / G (G the mean shear modulus), so line forces
and surface tensions are in units of G h.  Fourier convention f^(s) = ∫ f(x) e^{-isx} dx, fields
real, so only s >= 0 is used (rfft layout); s is the nondimensional wavenumber s*h.

Layer 0 < z < 1, bonded at z = 0 (u = w = 0), loaded at z = 1 by the tangential traction T and
the normal traction N (force per area, positive N pulls up).  Surface tension acts as the
effective loads T - kappa s^2 u^, N - sigma s^2 w^  with sigma = Upsilon/(G h),
kappa = k^2 sigma  ([stressBCstatic] with Upsilon d_xx w and k^2 Upsilon d_xx u).

Two independent forms are implemented, and the tests hold them against each other:

* ``surface_compliance``: the closed-form surface compliance of docs/model.md 4 (no surface tension),
  (u^, w^) = [[S+, 2i s^2], [-2i s^2, S-]] (T^, N^) / (2 s Delta),
  Delta = cosh 2s + 2 s^2 + 1, S+- = sinh 2s +- 2s, written with e2 = exp(-2s) so that nothing
  overflows for any s (up to 1e6 and beyond), with the s -> 0 limit u^ = T^, w^ = 0 (h/G = 1).
* ``interior_coefficients``: the general solution in the overflow-free basis
  w^ = (A + B zeta) e^{-zeta} + (C + D eta) e^{-eta},   zeta = s(1 - z), eta = s z,
  whose bottom coefficients C, D follow from the bonded base; (A, B) solve a 2x2 system that
  includes surface tension.  It gives the interior strains for the volume energy [Eelastic_FT].
"""

from __future__ import annotations

import math

import numpy as np
from scipy import special


def _s_minus_series(s):
    """2 e^{-2s} (sinh 2s - 2s) = 1 - e^{-4s} - 4s e^{-2s} = sum_j c_j s^j (j >= 3), small s.

    c_j = -(-4)^j/j! - 4(-2)^{j-1}/(j-1)!; 24 terms are exact to round-off for s < 0.25.
    """
    out = np.zeros_like(s)
    for j in range(23, 2, -1):
        c = -((-4.0) ** j) / math.factorial(j) - 4.0 * (-2.0) ** (j - 1) / math.factorial(j - 1)
        out = out * s + c
    return out * s**3


def complex_modulus(s, tau: float, exponent: float):
    """g/G = 1 + (i omega t_v)^n at omega = -s v ([complex_gmod], docs/model.md 9), s >= 0.

    tau = v t_v / h (v > 0, s nondimensional): (-i s tau)^n = (s tau)^n e^{-i n pi/2}; negative s
    is the complex conjugate (real fields).
    """
    s = np.asarray(s, dtype=float)
    return 1.0 + (s * tau) ** exponent * np.exp(-0.5j * np.pi * exponent)


def surface_compliance(s: np.ndarray):
    """Closed-form surface compliance without surface tension, docs/model.md 4.

    Returns ``(c_tt, c_tn, c_nn)`` for s >= 0 with u^ = c_tt T^ + c_tn N^ and
    w^ = -c_tn T^ + c_nn N^ (c_tn is purely imaginary).  Finite for every s >= 0.
    """
    from .loads import memoised

    s = np.asarray(s, dtype=float)
    return memoised("compliance", s, (), lambda: _surface_compliance(s))


def _surface_compliance(s):
    pos = s > 0.0
    sp = np.where(pos, s, 1.0)
    e2 = np.exp(-2.0 * sp)
    den = 1.0 + e2 * e2 + 2.0 * e2 * (1.0 + 2.0 * sp * sp)
    one_minus = -np.expm1(-4.0 * sp)                     # 1 - e2^2 without cancellation
    c_tt = (one_minus + 4.0 * sp * e2) / (2.0 * sp * den)
    c_nn = one_minus - 4.0 * sp * e2
    small = sp < 0.25                                    # the series where that cancels
    c_nn[small] = _s_minus_series(sp[small])
    c_nn = c_nn / (2.0 * sp * den)
    c_tn = 1j * (2.0 * sp * e2 / den)
    c_tt = np.where(pos, c_tt, 1.0)                      # u^(0) = T^(0) h / G
    c_nn = np.where(pos, c_nn, 0.0)
    c_tn = np.where(pos, c_tn, 0.0)
    return c_tt, c_tn, c_nn


class SurfaceResponse:
    """The map (T^, N^) -> (u^, w^) of ``surface_response`` at fixed wavenumbers, tensions and
    modulus, with its four coefficient arrays formed once (for repeated solves)."""

    def __init__(self, s, sigma: float, kappa: float, modulus=1.0):
        def compute():
            c_tt, c_tn, c_nn = (c / modulus for c in surface_compliance(s))
            s2 = np.asarray(s, dtype=float) ** 2
            m11 = 1.0 + c_tt * kappa * s2
            m12 = c_tn * sigma * s2
            m21 = -c_tn * kappa * s2
            m22 = 1.0 + c_nn * sigma * s2
            det = m11 * m22 - m12 * m21
            return ((m22 * c_tt + m12 * c_tn) / det, (m22 * c_tn - m12 * c_nn) / det,
                    -(m11 * c_tn + m21 * c_tt) / det, (m11 * c_nn - m21 * c_tn) / det)
        if isinstance(modulus, (int, float)):
            # the static layer: the same four arrays for every solve on the grid
            from .loads import memoised
            coeffs = memoised("response", s, (float(sigma), float(kappa), float(modulus)),
                              compute)
        else:
            coeffs = compute()
        self.ut, self.un, self.wt, self.wn = coeffs

    def __call__(self, t_hat, n_hat):
        return self.ut * t_hat + self.un * n_hat, self.wt * t_hat + self.wn * n_hat


def surface_response(s, t_hat, n_hat, sigma: float, kappa: float, modulus=1.0):
    """Surface displacements (u^, w^) at z = h under loads (T^, N^) with surface tension.

    Solves (I + C Lambda)(u^, w^) = C (T^, N^), Lambda = diag(kappa s^2, sigma s^2).  The
    compliance scales as 1/G: ``modulus`` is the (complex, per-wavenumber) modulus in units of the
    mean G, e.g. 1 + (i omega t_v)^n at omega = -s v for a travelling load ([uwhat_moving]).
    """
    return SurfaceResponse(s, sigma, kappa, modulus)(t_hat, n_hat)


def interior_coefficients(s, t_hat, n_hat, sigma: float, kappa: float):
    """Coefficients (A, B, C, D) of w^ = (A + B zeta) e^{-zeta} + (C + D eta) e^{-eta}, s > 0.

    Derived from d_z = -s d_zeta = s d_eta:  u^ = i(-W_t' + W_b'),  p^ = 2 s(-B e^{-zeta} + D e^{-eta}),
    tau_xz^ = i s (W_t'' + W_t + W_b'' + W_b),  tau_zz^ = 2 s (W_t - W_b)   (G = 1).
    Bonded base (zeta = s, eta = 0): C = -(A + B s) E, D = -(2A - B + 2Bs) E with E = e^{-s}.
    Top (zeta = 0):  (2 + sigma s) A + (sigma s - 2) P = N^/s,
                     i[(2 + kappa s)(A - B) + (2 - kappa s) Q] = T^/s,
    with P = (C + D s) E = -e2[(1 + 2s) A + 2 s^2 B], Q = (C - D + D s) E
    = -e2[(2s - 1) A + (1 - 2s + 2s^2) B] and e2 = e^{-2s}.
    """
    s = np.asarray(s, dtype=float)
    e1 = np.exp(-s)
    e2 = e1 * e1
    ss, ks = sigma * s, kappa * s
    # N row: a11 A + a12 B = N^/s ; T row: a21 A + a22 B = -i T^/s
    a11 = (2.0 + ss) - (ss - 2.0) * e2 * (1.0 + 2.0 * s)
    a12 = -(ss - 2.0) * e2 * 2.0 * s * s
    a21 = (2.0 + ks) - (2.0 - ks) * e2 * (2.0 * s - 1.0)
    a22 = -(2.0 + ks) - (2.0 - ks) * e2 * (1.0 - 2.0 * s + 2.0 * s * s)
    b1 = n_hat / s
    b2 = -1j * t_hat / s
    det = a11 * a22 - a12 * a21
    a = (b1 * a22 - a12 * b2) / det
    b = (a11 * b2 - a21 * b1) / det
    c = -(a + b * s) * e1
    d = -(2.0 * a - b + 2.0 * b * s) * e1
    return a, b, c, d


def interior_surface_displacement(s, a, b, c, d):
    """(u^, w^) at z = h from the interior coefficients (for cross-checks)."""
    e1 = np.exp(-np.asarray(s, dtype=float))
    w_hat = a + (c + d * s) * e1
    u_hat = 1j * ((a - b) + (d - c - d * s) * e1)
    return u_hat, w_hat


def _exp_moments(big_h):
    """I_m = ∫_0^H zeta^m e^{-2 zeta} d zeta = m! P(m+1, 2H) / 2^{m+1}, m = 0, 1, 2.

    P is the regularised lower incomplete gamma function (scipy.special.gammainc), accurate for
    all H > 0 (no cancellation at small H, no overflow at large H).
    """
    x = 2.0 * np.asarray(big_h, dtype=float)
    return (0.5 * special.gammainc(1.0, x), 0.25 * special.gammainc(2.0, x),
            0.25 * special.gammainc(3.0, x))


def volume_energy_density(s, a, b, c, d):
    """Spectral density of the volume elastic energy, ∫_0^h 2G(|eps_zz^|^2 + |eps_xz^|^2) dz / pi.

    With a(zeta) = (A - B + B zeta) e^{-zeta} and b(eta) = (C - D + D eta) e^{-eta}:
    eps_zz^ = s (a - b), eps_xz^ = i s (a + b), so |eps_zz^|^2 + |eps_xz^|^2 = 2 s^2 (|a|^2 + |b|^2),
    and the z-integral is done in closed form with the moments I_m of ``_exp_moments``.
    E_vol = ∫_0^inf density ds   (G = 1, h = 1).  [Eelastic_FT]
    """
    s = np.asarray(s, dtype=float)
    i0, i1, i2 = _exp_moments(s)

    def j(alpha, beta):
        return (np.abs(alpha) ** 2 * i0 + 2.0 * np.real(alpha * np.conj(beta)) * i1
                + np.abs(beta) ** 2 * i2)

    # 2G * (1/pi) * ∫ 2 s^2 (|a|^2 + |b|^2) dz, dz = d zeta / s
    return (4.0 / np.pi) * s * (j(a - b, b) + j(c - d, d))
