"""Physical-space surface fields with the contact-line singularities treated analytically.

With surface tension a normal line force c at x0 makes the surface slope jump by -c/sigma
(docs/model.md 4, 6): at large s the half-space response is w^ = c e^{-isx0}/(2|s| + sigma s^2)
= (c/sigma) e^{-isx0} (1/s^2 - q/|s|^3 + O(s^-4)),  q = 2/sigma  (nondimensional, G = h = 1).
A plain truncated Fourier sum of such a slope rings (Gibbs) and converges like 1/N.  We subtract
*kink functions* with exactly these two leading terms and closed forms in x,

    K^(s) = e^{-isx0} [ A/(s^2 + p^2) - pi b/(s^2 + p^2)^{3/2} ]
    K(x)  = A e^{-p|xi|}/(2p) - (b/p) |xi| K_1(p|xi|),                         xi = x - x0
    K'(x) = -A sign(xi) e^{-p|xi|}/2 + b xi K_0(p|xi|),
    K''(x) = -A delta(xi) + A (p/2) e^{-p|xi|} + b (K_0(p|xi|) - p|xi| K_1(p|xi|)),

(K_0, K_1 modified Bessel functions; F[xi K_0(p|xi|)] = -i pi s/(s^2+p^2)^{3/2}): the slope jumps
by -A and carries -b xi log|xi|.  For a line force c on a uniform surface A = c/sigma,
b = A q/pi; a graded surface tension changes both at first order (``perturbation``).  The
remainder w^ - K^ = O(s^-4) has a continuous slope and is summed spectrally.  Normal loads that
are linear on the wetted region, (P0 + P1 x) H(R - |x|) (the Laplace pressure, and its first-order
correction), make a jump in curvature, treated the same way with the load convolved with
e^{-p|x|}/(2p) in closed form.  Tangential line forces on u: sigma -> kappa = k^2 sigma.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import special

from .loads import ContactLoads, box_moment_transforms, line_phases, memoised

_WINDOW = 46.0   # e^{-46} ~ 1e-20: kink functions are evaluated only where p|xi| < _WINDOW


def _kink_denominators(s, p):
    """(1/(s^2+p^2), 1/(s^2+p^2)^{3/2}, 1/(s^2+p^2)^2), remembered per grid and p."""
    def compute():
        r2 = np.asarray(s) ** 2 + p * p
        inv1 = 1.0 / r2
        return inv1, inv1 / np.sqrt(r2), inv1 * inv1
    return memoised("kink", s, (float(p),), compute)


@dataclass(frozen=True)
class LineKink:
    """One contact-line kink: slope jump -jump, slope ~ -log xi log|xi| next to x0, and the
    s^-4 term ``c4`` of the response's expansion (value c4 (1 + p|xi|) e^{-p|xi|}/(4 p^3), a
    |xi|^3 singularity), so that the remainder is O(s^-5)."""

    x0: float
    jump: float
    log: float
    c4: float = 0.0

    @property
    def vanishes(self) -> bool:
        """All three coefficients zero: the kink adds nothing (a unit load's other lines;
        skipped, which leaves every sum bit-identical)."""
        return self.jump == 0.0 and self.log == 0.0 and self.c4 == 0.0


@dataclass(frozen=True)
class SingularParts:
    """Analytic singular parts of (u, w): two line kinks each, and the linear box load of w."""

    p_normal: float
    p_tangential: float
    w_lines: tuple
    u_lines: tuple
    half_width: float
    box0: float = 0.0     # P0 / sigma
    box1: float = 0.0     # P1 / sigma

    @classmethod
    def from_loads(cls, loads: ContactLoads, sigma: float, kappa: float, p_normal: float,
                   p_tangential: float, extra_log_w=(0.0, 0.0), extra_log_u=(0.0, 0.0),
                   fourth: bool = True):
        """Kinks of the response to ``loads`` on a surface of tensions sigma, kappa.

        ``extra_log_*`` add to the xi log xi coefficients b at (-R, +R) (first-order graded
        tension, where the load itself is log-singular at the contact lines).  ``fourth``: also
        the s^-4 term c4 (off for a graded surface energy, docs/method.md 2).
        """
        r = loads.half_width
        qn, qt = 2.0 / sigma, 2.0 / kappa
        w_lines, u_lines = [], []
        for i, (x0, c_n, c_t) in enumerate(((-r, loads.n_left, loads.f_left),
                                            (r, loads.n_right, -loads.f_right))):
            a_n, a_t = c_n / sigma, c_t / kappa
            w_lines.append(LineKink(x0, a_n, a_n * qn / np.pi + extra_log_w[i],
                                    a_n * (qn * qn + p_normal**2) if fourth else 0.0))
            u_lines.append(LineKink(x0, a_t, a_t * qt / np.pi + extra_log_u[i],
                                    a_t * (qt * qt + p_tangential**2) if fourth else 0.0))
        return cls(p_normal, p_tangential, tuple(w_lines), tuple(u_lines), r,
                   -loads.pressure / sigma, loads.box_slope / sigma)

    @classmethod
    def from_local_tensions(cls, loads: ContactLoads, tensions, k2: float, p_normal: float,
                            p_tangential: float, moduli=(1.0, 1.0), fourth: bool = True):
        """Kinks of the response to ``loads`` when each contact line sees its own surface
        tension (the full model of a graded surface energy or modulus).

        ``tensions`` = (sigma(-R), sigma(+R)), ``moduli`` = (G(-R), G(+R)) / G (nondimensional).
        Force balance at a line fixes the slope jump by the local tension alone, A = c/sigma_l
        (k^2 sigma_l for u); the xi log xi coefficient is that of the half-space with the local
        modulus and tension, b = A q_l/pi, q_l = 2 G_l/sigma_l.  The pressure box makes a jump
        in curvature -Pi/sigma_l at each corner: the linear box (box0 + box1 x) through the two
        corner values carries exactly these jumps.  With equal tensions and unit moduli this is
        ``from_loads``.  ``fourth``: also the s^-4 term c4 = A (q_l^2 + p^2) of the local
        half-space (off for the full graded surface energy, docs/method.md 2).
        """
        r = loads.half_width
        w_lines, u_lines = [], []
        for x0, c_n, c_t, sig, mod in ((-r, loads.n_left, loads.f_left, tensions[0], moduli[0]),
                                       (r, loads.n_right, -loads.f_right, tensions[1], moduli[1])):
            kap = k2 * sig
            a_n, a_t = c_n / sig, c_t / kap
            qn, qt = 2.0 * mod / sig, 2.0 * mod / kap
            c4n = a_n * (qn * qn + p_normal**2) if fourth else 0.0
            c4t = a_t * (qt * qt + p_tangential**2) if fourth else 0.0
            w_lines.append(LineKink(x0, a_n, a_n * qn / np.pi, c4n))
            u_lines.append(LineKink(x0, a_t, a_t * qt / np.pi, c4t))
        corner = [(-loads.pressure + loads.box_slope * x0) / sig
                  for x0, sig in ((-r, tensions[0]), (r, tensions[1]))]
        box0, box1 = 0.5 * (corner[0] + corner[1]), (corner[1] - corner[0]) / (2.0 * r)
        return cls(p_normal, p_tangential, tuple(w_lines), tuple(u_lines), r, box0, box1)

    # --- spectra -----------------------------------------------------------------------
    @staticmethod
    def _line_hat(s, k: LineKink, p):
        inv1, inv3, inv4 = _kink_denominators(s, p)
        return line_phases(s, k.x0)[0] * (k.jump * inv1 - (np.pi * k.log) * inv3 + k.c4 * inv4)

    def spectra(self, s):
        """(K_u^, K_w^) at wavenumbers s >= 0."""
        k_w = sum(self._line_hat(s, k, self.p_normal) for k in self.w_lines if not k.vanishes)
        if self.box0 != 0.0 or self.box1 != 0.0:
            box, xbox = box_moment_transforms(s, self.half_width)
            k_w = k_w + (self.box0 * box + self.box1 * xbox) / (s * s + self.p_normal**2)
        k_u = sum(self._line_hat(s, k, self.p_tangential) for k in self.u_lines
                  if not k.vanishes)
        zero = np.zeros(np.shape(s), dtype=complex)
        return (k_u if np.ndim(k_u) else zero), (k_w if np.ndim(k_w) else zero)

    # --- physical space ----------------------------------------------------------------
    def fields(self, x, cache: dict | None = None):
        """(u_K, w_K, u_K', w_K') on the uniform increasing grid x; at x0 the slope is the mean
        of its one-sided limits (sign(0) = 0), so x0 must be exactly a grid value.  ``cache``
        (a dict) shares the Bessel-function shapes between calls on the same grid."""
        w, w_x = box_kink_fields(x, self.box0, self.box1, self.half_width, self.p_normal)
        u, u_x = np.zeros_like(x), np.zeros_like(x)
        for lines, p, val, slope in ((self.w_lines, self.p_normal, w, w_x),
                                     (self.u_lines, self.p_tangential, u, u_x)):
            for k in lines:
                if k.vanishes:
                    continue
                sh = _shapes(x, k.x0, p, cache)
                sl, e2p, ak1, s1, xk0 = sh[:5]
                val[sl] += k.jump * e2p - k.log / p * ak1 + k.c4 * sh[6]
                slope[sl] += k.jump * s1 + k.log * xk0 + k.c4 * sh[7]
        return u, w, u_x, w_x

    def regular_curvatures(self, x, cache: dict | None = None):
        """Line-kink curvatures without their delta parts, (u_K''_reg, w_K''_reg); 0 at the
        nodes x0 themselves, where the K_0 term is log-singular (callers multiply by a factor
        that vanishes there)."""
        out = []
        for lines, p in ((self.u_lines, self.p_tangential), (self.w_lines, self.p_normal)):
            c = np.zeros_like(x)
            for k in lines:
                if k.vanishes:
                    continue
                sh = _shapes(x, k.x0, p, cache)
                sl, e2p, k0_reg = sh[0], sh[1], sh[5]
                c[sl] += k.jump * p * p * e2p + k.log * k0_reg + k.c4 * sh[8]
            out.append(c)
        return tuple(out)

    def regular_curvature_spectra(self, s):
        """Continuous transforms of the regular line-kink curvatures and of x times them:
        F[K''_reg] = -s^2 K^ + A e^{-isx0};  F[x f] = i d/ds F[f].  Returns
        ((u, x u), (w, x w)) spectra."""
        out = []
        for lines, p in ((self.u_lines, self.p_tangential), (self.w_lines, self.p_normal)):
            f = xf = np.zeros(np.shape(s), dtype=complex)
            for k in lines:
                if k.vanishes:
                    continue
                # the shapes depend on (s, p, x0) only, the coefficients on the load: the
                # shapes are computed once per grid and line (``memoised``), not per load
                e, g_j, g_l, g_4, d_j, d_l, d_4 = _curvature_shapes(s, p, k.x0)
                g = k.jump * g_j + k.log * g_l + k.c4 * g_4
                dg = k.jump * d_j + k.log * d_l + k.c4 * d_4
                f = f + e * g
                xf = xf + 1j * e * (-1j * k.x0 * g + dg)
            out.append((f, xf))
        return tuple(out)

    def half_jumps(self):
        """Per node (-R, +R): half the slope jumps (du, dw); left limit = mean + jump."""
        return [(ku.jump / 2.0, kw.jump / 2.0) for ku, kw in zip(self.u_lines, self.w_lines)]

    def log_coefficients(self):
        """Per node: ((au_left, aw_left), (au_right, aw_right)), the xi log xi coefficients of
        the slopes with xi >= 0 the distance from the node (b on the left, -b on the right)."""
        return [((ku.log, kw.log), (-ku.log, -kw.log)) for ku, kw in zip(self.u_lines, self.w_lines)]


def _curvature_shapes(s, p, x0):
    """Per unit coefficient (jump, log, c4) of a line kink at x0 with width 1/p: the spectra g
    of its regular curvature (without e^{-isx0}) and their s-derivatives dg, and the phase
    e^{-isx0} (``LineKink.regular_curvature_spectra``)."""
    def compute():
        r2 = s * s + p * p
        g_j = p * p / r2
        g_l = np.pi * s * s / (r2 * np.sqrt(r2))
        g_4 = -s * s / (r2 * r2)
        d_j = -2.0 * p * p * s / r2**2
        d_l = np.pi * (2.0 * s / r2**1.5 - 3.0 * s**3 / r2**2.5)
        d_4 = -(2.0 * s / r2**2 - 4.0 * s**3 / r2**3)
        return (line_phases(s, x0)[0], g_j, g_l, g_4, d_j, d_l, d_4)
    return memoised("curvature", s, (float(p), float(x0)), compute)


def _shapes(x, x0, p, cache):
    if cache is None:
        return kink_shapes(x, x0, p)
    key = (x0, p, x.size, x[1] - x[0])
    if key not in cache:
        cache[key] = kink_shapes(x, x0, p)
    return cache[key]


def kink_shapes(x, x0, p):
    """Unit kink shapes at x0 on the window p|xi| < _WINDOW (outside all are < 1e-20).

    Returns (slice, e/(2p), |xi| K_1(p|xi|), -sign(xi) e/2, xi K_0(p|xi|),
    K_0(p|xi|) - p|xi| K_1(p|xi|) [0 at xi = 0], (1 + p|xi|) e/(4p^3), -xi e/(4p),
    -(1 - p|xi|) e/(4p)) with e = e^{-p|xi|}: the last three are the s^-4 kink
    F^-1[1/(s^2 + p^2)^2] and its first two derivatives.
    """
    lo = max(0, int(np.searchsorted(x, x0 - _WINDOW / p)) - 1)
    hi = min(x.size, int(np.searchsorted(x, x0 + _WINDOW / p)) + 1)
    sl = slice(lo, hi)
    xi = x[sl] - x0
    a = np.abs(xi)
    pa = p * a
    e = np.exp(-pa)
    pos = pa > 0
    safe = np.where(pos, pa, 1.0)
    k0 = special.k0e(safe) * e
    k1 = special.k1e(safe) * e
    ak1 = np.where(pos, a * k1, 1.0 / p)          # |xi| K1(p|xi|) -> 1/p
    xk0 = np.where(pos, xi * k0, 0.0)
    k0_reg = np.where(pos, k0 - pa * k1, 0.0)
    return (sl, e / (2.0 * p), ak1, -np.sign(xi) * e / 2.0, xk0, k0_reg,
            (1.0 + pa) * e / (4.0 * p**3), -xi * e / (4.0 * p), -(1.0 - pa) * e / (4.0 * p))


def box_kink_fields(x, box0, box1, r, p):
    """(box0 + box1 x) H(R - |x|) convolved with e^{-p|x|}/(2p), and its slope.

    Evaluated on the window |x| < R + _WINDOW/p of the uniform increasing grid x (zero outside,
    where it is below 1e-20 of its size)."""
    value, slope = np.zeros_like(x), np.zeros_like(x)
    if box0 == 0.0 and box1 == 0.0:
        return value, slope
    lo = max(0, int(np.searchsorted(x, -r - _WINDOW / p)) - 1)
    hi = min(x.size, int(np.searchsorted(x, r + _WINDOW / p)) + 1)
    value[lo:hi], slope[lo:hi] = _box_kink_window(x[lo:hi], box0, box1, r, p)
    return value, slope


def _box_kink_window(x, box0, box1, r, p):
    a = np.abs(x)
    inside = a <= r
    xc = np.clip(x, -r, r)           # both branches of np.where are evaluated: keep them finite
    em_in = np.exp(-p * (r - xc))
    ep_in = np.exp(-p * (r + xc))
    em_out = np.exp(-p * np.maximum(a - r, 0.0))
    ep_out = np.exp(-p * (r + a))
    # B = H * e/(2p): even;  C = (x H) * e/(2p): odd
    b_in = (2.0 - ep_in - em_in) / (2.0 * p * p)
    b_out = (em_out - ep_out) / (2.0 * p * p)
    db_in = (ep_in - em_in) / (2.0 * p)
    db_out = np.sign(x) * (ep_out - em_out) / (2.0 * p)
    k = r / p + 1.0 / p**2
    c_in = xc / p**2 + k * (ep_in - em_in) / (2.0 * p)
    dc_in = 1.0 / p**2 - k * (ep_in + em_in) / 2.0
    c_out = np.sign(x) * (em_out * (r / p - 1.0 / p**2) + ep_out * k) / (2.0 * p)
    dc_out = -(em_out * (r / p - 1.0 / p**2) + ep_out * k) / 2.0
    value = box0 * np.where(inside, b_in, b_out) + box1 * np.where(inside, c_in, c_out)
    slope = box0 * np.where(inside, db_in, db_out) + box1 * np.where(inside, dc_in, dc_out)
    return value, slope
