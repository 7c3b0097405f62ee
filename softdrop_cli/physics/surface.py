"""Physical-space surface fields with the contact-line singularities treated analytically.

With surface tension a normal line force c at x0 makes the surface slope jump by -c/sigma
(MODEL.md 4, 6): at large s the half-space response is w^ = c e^{-isx0}/(2|s| + sigma s^2)
= (c/sigma) e^{-isx0} (1/s^2 - q/|s|^3 + O(s^-4)),  q = 2/sigma  (nondimensional, G = h = 1).
A plain truncated Fourier sum of such a slope rings (Gibbs) and converges like 1/N.  We subtract
a *kink function* with exactly these two leading terms and a closed form in x,

    K^(s) = (c/sigma) e^{-isx0} [ 1/(s^2 + p^2) - q/(s^2 + p^2)^{3/2} ]
    K(x)  = (c/sigma) [ e^{-p|xi|}/(2p) - (q/(pi p)) |xi| K_1(p|xi|) ],          xi = x - x0
    K'(x) = (c/sigma) [ -sign(xi) e^{-p|xi|}/2 + (q/pi) xi K_0(p|xi|) ],

(K_0, K_1 modified Bessel functions; F[xi K_0(p|xi|)] = -i pi s/(s^2+p^2)^{3/2}), so that the
remainder w^ - K^ = O(s^-4) has a continuous slope and is summed spectrally.  The pressure step
(a jump in curvature) is treated the same way with the box convolved with e^{-p|x|}/(2p).
Tangential line forces on u are handled identically with sigma -> kappa = k^2 sigma.
p >= q is chosen so that the kink functions decay well inside the periodic domain.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import special

from .loads import ContactLoads


@dataclass(frozen=True)
class KinkModel:
    """Parameters of the analytic singular part for one displacement component."""

    tension: float   # sigma (normal) or kappa (tangential), nondimensional
    p: float         # regularisation wavenumber of the kink functions

    @property
    def q(self) -> float:
        return 2.0 / self.tension


def _line_kink_hat(s, c, x0, km: KinkModel):
    r2 = s * s + km.p * km.p
    return (c / km.tension) * np.exp(-1j * s * x0) * (1.0 / r2 - km.q / (r2 * np.sqrt(r2)))


_WINDOW = 46.0   # e^{-46} ~ 1e-20: kink functions are evaluated only where p|xi| < _WINDOW


def _kink_shapes(x, x0, p):
    """Unit kink shapes at x0 with regularisation p on the window p|xi| < _WINDOW.

    Returns (sl, e/(2p), |xi| K_1(p|xi|), -sign(xi) e/2, xi K_0(p|xi|)) where sl is the slice of x
    they cover, e = e^{-p|xi|}; outside the window all are below 1e-20.
    """
    lo = max(0, int(np.searchsorted(x, x0 - _WINDOW / p)) - 1)
    hi = min(x.size, int(np.searchsorted(x, x0 + _WINDOW / p)) + 1)
    sl = slice(lo, hi)
    xi = x[sl] - x0
    a = np.abs(xi)
    pa = p * a
    e = np.exp(-pa)
    safe = np.where(pa > 0, pa, 1.0)
    # |xi| K1(p|xi|) -> 1/p as xi -> 0 ;  xi K0(p|xi|) -> 0
    ak1 = np.where(pa > 0, a * special.k1e(safe) * e, 1.0 / p)
    xk0 = np.where(pa > 0, xi * special.k0e(safe) * e, 0.0)
    return sl, e / (2.0 * p), ak1, -np.sign(xi) * e / 2.0, xk0


def _add_line_kink(value, slope, shapes, c, km: KinkModel):
    """Add (c/tau)[e/(2p) - q/(pi p)|xi|K1] to value and its slope to slope, in place."""
    sl, v1, ak1, s1, xk0 = shapes
    amp = c / km.tension
    value[sl] += amp * (v1 - km.q / (np.pi * km.p) * ak1)
    slope[sl] += amp * (s1 + km.q / np.pi * xk0)


def _box_kink_hat(s, pressure, r, km: KinkModel):
    sp = np.where(s > 0, s, 1.0)
    box = np.where(s > 0, 2.0 * np.sin(s * r) / sp, 2.0 * r)
    return -(pressure / km.tension) * box / (s * s + km.p * km.p)


def _box_kink_x(x, pressure, r, km: KinkModel):
    """-(Pi/sigma) (H(R-|x|) * e^{-p|x|}/(2p)) and its slope."""
    p = km.p
    a = np.abs(x)
    inside = a <= r
    em = np.exp(-p * np.abs(r - a))   # e^{-p|R - |x||}
    ep = np.exp(-p * (r + a))
    val_in = (2.0 - ep - em) / (2.0 * p * p)
    val_out = (em - ep) / (2.0 * p * p)
    xc = np.clip(x, -r, r)           # both branches of np.where are evaluated: keep them finite
    slope_in = (np.exp(-p * (r + xc)) - np.exp(-p * (r - xc))) / (2.0 * p)
    slope_out = np.sign(x) * (ep - em) / (2.0 * p)
    value = np.where(inside, val_in, val_out)
    slope = np.where(inside, slope_in, slope_out)
    f = -pressure / km.tension
    return f * value, f * slope


def kink_spectra(s, loads: ContactLoads, normal: KinkModel, tangential: KinkModel):
    """Spectra (K_u^, K_w^) of the analytic singular parts at wavenumbers s >= 0."""
    r = loads.half_width
    k_w = (_line_kink_hat(s, loads.n_left, -r, normal) + _line_kink_hat(s, loads.n_right, r, normal)
           + _box_kink_hat(s, loads.pressure, r, normal))
    k_u = (_line_kink_hat(s, loads.f_left, -r, tangential)
           + _line_kink_hat(s, -loads.f_right, r, tangential))
    return k_u, k_w


def kink_fields(x, loads: ContactLoads, normal: KinkModel, tangential: KinkModel):
    """(u_K, w_K, u_K', w_K') in physical space on the uniform grid x (increasing).

    At x = x0 the slope is the mean of its one-sided limits (sign(0) = 0): x0 must then be
    exactly a grid value.
    """
    r = loads.half_width
    w, w_x = _box_kink_x(x, loads.pressure, r, normal)
    u, u_x = np.zeros_like(x), np.zeros_like(x)
    for x0, c_n, c_t in ((-r, loads.n_left, loads.f_left), (r, loads.n_right, -loads.f_right)):
        shapes = _kink_shapes(x, x0, normal.p)
        _add_line_kink(w, w_x, shapes, c_n, normal)
        if tangential.p != normal.p:
            shapes = _kink_shapes(x, x0, tangential.p)
        _add_line_kink(u, u_x, shapes, c_t, tangential)
    return u, w, u_x, w_x


def slope_half_jumps(loads: ContactLoads, normal: KinkModel, tangential: KinkModel):
    """Half the slope jumps at x = -R and x = +R: [(du_l, dw_l), (du_r, dw_r)].

    The one-sided slopes at a contact line are mean + jump (left side) and mean - jump (right).
    """
    return [(loads.f_left / (2.0 * tangential.tension), loads.n_left / (2.0 * normal.tension)),
            (-loads.f_right / (2.0 * tangential.tension), loads.n_right / (2.0 * normal.tension))]


def slope_log_coefficients(loads: ContactLoads, normal: KinkModel, tangential: KinkModel):
    """Coefficients of xi log xi in the slopes on each side of each contact line.

    Near x0 the kink slope (c/tau)(q/pi) xi K_0(p|xi|) ~ -(c q/(tau pi)) xi log|xi|: with the
    distance xi >= 0 from the line this is +c q/(tau pi) xi log xi on the left side and
    -c q/(tau pi) xi log xi on the right.  Returns, per line (-R, +R),
    ((au_left, aw_left), (au_right, aw_right)).
    """
    out = []
    for c_t, c_n in ((loads.f_left, loads.n_left), (-loads.f_right, loads.n_right)):
        au = c_t * tangential.q / (tangential.tension * np.pi)
        aw = c_n * normal.q / (normal.tension * np.pi)
        out.append(((au, aw), (-au, -aw)))
    return out
