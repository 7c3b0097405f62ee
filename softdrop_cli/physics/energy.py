"""Energies of a droplet state per unit length of contact line ([Eelastic_FT], [Edef], [Esurf]).

Nondimensional: energies per length in units of G h^2 (multiply by G h^2 for J/m).

* Elastic, boundary (Clapeyron) form: E_el = 1/2 ∫ (tau_xz u + tau_zz w)|_{z=h} dx, where the
  traction on the body includes the surface-tension terms, tau_xz = T - kappa s^2 u^ and
  tau_zz = N - sigma s^2 w^ in Fourier space.  By Parseval
      E_el = (1/2pi) ∫_0^inf Re[(T^ - kappa s^2 u^) conj(u^) + (N^ - sigma s^2 w^) conj(w^)] ds.
* Elastic, volume form (the paper's): E_el = 2∬ G (eps_zz^2 + eps_xz^2) dx dz, see
  ``layer.volume_energy_density``.
* Both s-integrals are trapezoid sums on the periodic grid's wavenumbers s_k = k ds (exact up to
  periodic images for these analytic integrands) up to the last kept mode, plus the analytic
  large-s tail of the remaining modes (with its Euler-Maclaurin end term, ``discrete_tail``): beyond s ~ 20 the layer is a half-space to e^{-40}, where
      density = (1/pi) [ |T^|^2/(s (2 + kappa s)^2) + |N^|^2/(s (2 + sigma s)^2) ]
  and |T^|^2, |N^|^2 are trigonometric polynomials in s R (``loads``); the non-oscillating parts
  are integrated in closed form, the oscillating ones by their two-term asymptotic expansion.
* Solid surface: E_s = ∫ sigma [ sqrt((1 + u_x)^2 + w_x^2) - 1 ] dx with the exact square root,
  trapezoid rule on the grid; the contact lines sit on grid nodes and the integrand there is the
  mean of its two one-sided limits (the slope jumps there), so the rule stays second order.
"""

from __future__ import annotations

import functools

import math

import numpy as np

from .loads import ContactLoads


def _tail_rational(tension: float, s0: float):
    """(∫_{s0}^inf ds/(s(2+t s)^2), ∫_{s0}^inf ds/(s^3 (2+t s)^2)) in closed form / series."""
    y = tension * s0
    i1 = 0.25 * np.log1p(2.0 / y) - 0.5 / (2.0 + y)
    # ∫ s^-3 (2 + t s)^-2 ds = t^-2 ∑ (-1)^n (n+1) (2/t)^n s0^-(n+4) / (n+4), for y > 2
    if y > 4.0:
        n = np.arange(40)
        terms = (-1.0) ** n * (n + 1) * (2.0 / y) ** n / (n + 4)
        i3 = terms.sum() / (tension**2 * s0**4)
    else:
        from scipy.integrate import quad

        i3 = quad(lambda s: 1.0 / (s**3 * (2.0 + tension * s) ** 2), s0, np.inf, epsabs=0, epsrel=1e-13)[0]
    return i1, i3


def _osc_tail(g, dg, s0: float, omega: float, kind: str):
    """Two-term asymptotics of ∫_{s0}^inf {cos, sin}(omega s) g(s) ds for smooth decaying g."""
    c, s_ = np.cos(omega * s0), np.sin(omega * s0)
    if kind == "cos":
        return -s_ * g / omega - c * dg / omega**2
    return c * g / omega - s_ * dg / omega**2


def elastic_tail_matrix(half_width: float, s0: float, sigma: float, kappa: float) -> np.ndarray:
    """M with ``elastic_tail`` = c^T M c for the loads c = (f_l, f_r, n_l, n_r, Pi) at
    +-``half_width``: |T^|^2 = fl^2 + fr^2 - 2 fl fr cos(2 s R) on the tangential block,
    |N^|^2 = nl^2 + nr^2 + 2 Pi^2/s^2 + 2 nl nr cos - (2 Pi/s)(nl + nr) sin - (2 Pi^2/s^2) cos
    on the normal one; no cross terms between them."""
    om = 2.0 * half_width
    m = np.zeros((5, 5))
    i1, _ = _tail_rational(kappa, s0)
    g = 1.0 / (s0 * (2.0 + kappa * s0) ** 2)
    dg = -g * (1.0 / s0 + 2.0 * kappa / (2.0 + kappa * s0))
    m[0, 0] = m[1, 1] = i1
    m[0, 1] = m[1, 0] = -_osc_tail(g, dg, s0, om, "cos")
    i1, i3 = _tail_rational(sigma, s0)
    g = 1.0 / (s0 * (2.0 + sigma * s0) ** 2)
    dg = -g * (1.0 / s0 + 2.0 * sigma / (2.0 + sigma * s0))
    g1, dg1 = g / s0, dg / s0 - g / s0**2
    g2, dg2 = g / s0**2, dg / s0**2 - 2.0 * g / s0**3
    m[2, 2] = m[3, 3] = i1
    m[2, 3] = m[3, 2] = _osc_tail(g, dg, s0, om, "cos")
    m[2, 4] = m[4, 2] = m[3, 4] = m[4, 3] = -_osc_tail(g1, dg1, s0, om, "sin")
    m[4, 4] = 2.0 * i3 - 2.0 * _osc_tail(g2, dg2, s0, om, "cos")
    return m / np.pi


def _load_vector(loads: ContactLoads) -> np.ndarray:
    return np.array([loads.f_left, loads.f_right, loads.n_left, loads.n_right, loads.pressure])


def elastic_tail(loads: ContactLoads, s0: float, sigma: float, kappa: float) -> float:
    """∫_{s0}^inf of the half-space elastic-energy density (valid for s0 >~ 20, s0 sigma > 4)."""
    c = _load_vector(loads)
    return float(c @ elastic_tail_matrix(loads.half_width, s0, sigma, kappa) @ c)


def half_space_density(s, loads: ContactLoads, sigma: float, kappa: float):
    """Elastic-energy density of the half-space with surface tension (exact in s, for s >~ 20)."""
    s = np.asarray(s, dtype=float)
    t_hat, n_hat = loads.transforms(s)
    return (np.abs(t_hat) ** 2 / (s * (2.0 + kappa * s) ** 2)
            + np.abs(n_hat) ** 2 / (s * (2.0 + sigma * s) ** 2)) / np.pi


def discrete_tail(loads: ContactLoads, s_last: float, ds: float, sigma: float, kappa: float) -> float:
    """sum_{k > K} density(s_k) ds for the modes beyond the last kept one, s_K = ``s_last``.

    The sum of a trapezoid rule is the integral to exponential accuracy only as a whole; cut at
    s_K it needs the midpoint-rule end term: sum = ∫_{s_K + ds/2}^inf f + (ds^2/24) f'(s_K + ds/2)
    (Euler-Maclaurin), else the truncation leaves an O(ds^2) dependence on the domain width.
    """
    s0 = s_last + 0.5 * ds
    eps = 1e-3 * s0
    f = half_space_density(np.array([s0 - eps, s0 + eps]), loads, sigma, kappa)
    return elastic_tail(loads, s0, sigma, kappa) + ds * ds / 24.0 * (f[1] - f[0]) / (2.0 * eps)


def discrete_tail_matrix(half_width: float, s_last: float, ds: float, sigma: float,
                         kappa: float) -> np.ndarray:
    """The 5 x 5 matrix T of ``discrete_tail`` in the loads c = (f_l, f_r, n_l, n_r, Pi) at
    +-``half_width`` (no box slope): discrete_tail = c^T T c in one pass (a load basis needed
    nine evaluations of ``discrete_tail`` for it)."""
    r = half_width
    s0 = s_last + 0.5 * ds
    t = elastic_tail_matrix(r, s0, sigma, kappa)
    # the Euler-Maclaurin end term: (ds^2/24) d/ds of the density, a quadratic form too
    eps = 1e-3 * s0
    sv = np.array([s0 - eps, s0 + eps])
    zero = dict(f_left=0.0, f_right=0.0, n_left=0.0, n_right=0.0, pressure=0.0)
    units = [ContactLoads(**{**zero, k: 1.0}, half_width=r) for k in zero]
    spectra = [u.transforms(sv) for u in units]
    tt = np.array([sp[0] for sp in spectra])            # (5, 2)
    nn = np.array([sp[1] for sp in spectra])
    dens = []
    for j in range(2):
        wt = 1.0 / (sv[j] * (2.0 + kappa * sv[j]) ** 2)
        wn = 1.0 / (sv[j] * (2.0 + sigma * sv[j]) ** 2)
        dens.append((np.real(np.outer(np.conj(tt[:, j]), tt[:, j])) * wt
                     + np.real(np.outer(np.conj(nn[:, j]), nn[:, j])) * wn) / np.pi)
    return t + ds * ds / 24.0 * (dens[1] - dens[0]) / (2.0 * eps)


def trapezoid_weights(nk: int) -> np.ndarray:
    """Weights of ∫_0^{s_K + ds/2} f ds ~ ds (f_0/2 + f_1 + ... + f_K) (times ds)."""
    w = np.ones(nk)
    w[0] = 0.5
    return w


def elastic_energy_boundary(ds, s, t_hat, n_hat, u_hat, w_hat, sigma, kappa, loads, n_modes):
    """Boundary-form elastic energy from the first ``n_modes`` wavenumbers plus analytic tail."""
    s, t_hat, n_hat, u_hat, w_hat = (a[:n_modes] for a in (s, t_hat, n_hat, u_hat, w_hat))
    s2 = s * s
    dens = np.real((t_hat - kappa * s2 * u_hat) * np.conj(u_hat)
                   + (n_hat - sigma * s2 * w_hat) * np.conj(w_hat)) / (2.0 * np.pi)
    body = ds * np.dot(trapezoid_weights(n_modes), dens)
    return body + discrete_tail(loads, s[-1], ds, sigma, kappa)


def elastic_energy_volume(ds, s, density, t_hat0, loads, sigma, kappa, n_modes):
    """Volume-form elastic energy: trapezoid over s of the closed-form z-integral, plus tail.

    ``density`` holds ``layer.volume_energy_density`` at s_1.. (s_0 = 0 is the simple-shear
    limit h |T^(0)|^2 / (2 pi G)).  The tail beyond the last mode is the same half-space tail as
    for the boundary form (the two forms coincide pointwise in s).
    """
    d0 = abs(t_hat0) ** 2 / (2.0 * np.pi)
    body = ds * (0.5 * d0 + np.sum(density[: n_modes - 1]))
    return body + discrete_tail(loads, s[n_modes - 1], ds, sigma, kappa)


def arc_length_excess(u_x, w_x):
    """sqrt((1 + u_x)^2 + w_x^2) - 1, written to avoid cancellation for small slopes."""
    a = 2.0 * u_x + u_x * u_x + w_x * w_x
    return a / (np.sqrt(1.0 + a) + 1.0)


# Navot's end-point terms (the trapezoid rule on [0, inf) for f = xi^k log^j xi): zeta(-1) = -1/12,
# zeta'(-1) = 1/12 - ln(Glaisher's A); zeta(-2) = 0, zeta'(-2) = -zeta(3)/(4 pi^2),
# zeta''(-2) = -(zeta(3)/(2 pi^2)) (ln 2 pi - psi(3) - zeta'(3)/zeta(3)) (functional equation)
_ZETA_M1 = -1.0 / 12.0
_DZETA_M1 = -0.16542114370045092
_DZETA_M2 = -0.03044845705839327
_DDZETA_M2 = -0.06576351618742518
_FIT_POINTS = 4


@functools.lru_cache(maxsize=64)
def _fit_matrix(h: float) -> np.ndarray:
    """Inverse of the fit g(jh) = f1 xi + c_L xi^2 log xi + f2 xi^2 + f3 xi^3, j = 1..4 (one
    per grid spacing: a load basis evaluates its solid energy dozens of times; read-only)."""
    xi = h * np.arange(1, _FIT_POINTS + 1)
    basis = np.stack([xi, xi * xi * np.log(xi), xi * xi, xi**3], axis=1)
    out = np.linalg.inv(basis)
    out.setflags(write=False)
    return out


def _endpoint_correction(f_side, f0, a, h, c_ll=0.0):
    """(trapezoid - integral) on [x0, inf) for f = f0 + f1 xi + a xi log xi + c_L xi^2 log xi
    + c_LL xi^2 log^2 xi + f2 xi^2 + O(xi^3 log^2 xi).

    Euler-Maclaurin with Navot's generalisation (docs/method.md 3):
    -(h^2/12) f1 + a h^2 (zeta(-1) log h - zeta'(-1)) - c_L h^3 zeta'(-2)
    + c_LL h^3 (zeta''(-2) - 2 zeta'(-2) log h); the xi^2 term adds nothing at O(h^3).  a and
    c_LL are known analytically; f1 and c_L are fitted from the four grid values next to the
    node after removing them (with only three values given, the older third-order rule: f1
    alone, c_L = c_LL = 0).
    """
    f_side = np.asarray(f_side, dtype=float)
    if f_side.size < _FIT_POINTS:
        xi = h * np.arange(1, 4)
        g = f_side[:3] - f0 - a * xi * np.log(xi)
        f1 = (18.0 * g[0] - 9.0 * g[1] + 2.0 * g[2]) / (6.0 * h)
        return -(h * h / 12.0) * f1 + a * h * h * (_ZETA_M1 * np.log(h) - _DZETA_M1)
    xi = h * np.arange(1, _FIT_POINTS + 1)
    lx = np.log(xi)
    g = f_side[:_FIT_POINTS] - f0 - a * xi * lx - c_ll * (xi * lx) ** 2
    f1, c_l = (_fit_matrix(h) @ g)[:2]
    lh = np.log(h)
    return (-(h * h / 12.0) * f1 + a * h * h * (_ZETA_M1 * lh - _DZETA_M1)
            - c_l * h**3 * _DZETA_M2 + c_ll * h**3 * (_DDZETA_M2 - 2.0 * _DZETA_M2 * lh))


def split_trapezoid(dx, f, line_nodes, one_sided, log_coeffs, log2_coeffs=None):
    """int f dx on the periodic grid for f smooth except at the nodes ``line_nodes``.

    At each node j, f has the one-sided limits ``one_sided[i]`` = (f(x_j-), f(x_j+)) and, on
    either side, a xi log xi term with coefficients ``log_coeffs[i]`` = (a_left, a_right), xi >= 0
    the distance from the node, and (``log2_coeffs[i]``, optional) a xi^2 log^2 xi term.  The
    integral is split at each node into one-sided pieces; each gets the Euler-Maclaurin/Navot
    end-point correction (``_endpoint_correction``): with ``log2_coeffs`` the rule is fourth
    order in dx up to logarithms, without it third order, instead of O(dx^2 log dx).  (The
    value f[j] itself is not used.)
    """
    total = np.sum(f)
    if log2_coeffs is None:
        log2_coeffs = [None] * len(line_nodes)
    for j, limits, coeffs, c2 in zip(line_nodes, one_sided, log_coeffs, log2_coeffs):
        total -= f[j]
        k = _FIT_POINTS if c2 is not None else 3
        c2 = (0.0, 0.0) if c2 is None else c2
        for f0, a, cll, side in ((limits[0], coeffs[0], c2[0], f[j - 1:j - 1 - k:-1]),
                                 (limits[1], coeffs[1], c2[1], f[j + 1:j + 1 + k])):
            total += 0.5 * f0 - _endpoint_correction(side, f0, a, dx, cll) / dx
    return dx * total


def _one_sided_slopes(u_x, w_x, line_nodes, half_jumps):
    """Per node ((u_x-, w_x-), (u_x+, w_x+)): left limit = value + jump, right = value - jump."""
    return [((u_x[j] + du, w_x[j] + dw), (u_x[j] - du, w_x[j] - dw))
            for j, (du, dw) in zip(line_nodes, half_jumps)]


def solid_surface_energy(dx, u_x, w_x, tension, line_nodes, half_jumps, log_coeffs,
                         fourth_order: bool = True, tension_kinks=None):
    """[Esurf] solid part, ∫ Upsilon(x) (dl - dx), trapezoid with singular end-point corrections.

    ``tension`` is Upsilon (a number, or an array on the grid for a graded surface energy).
    The contact lines sit on the grid nodes ``line_nodes``; there the slopes jump by twice
    ``half_jumps`` (du, dw) (left limit = value + jump, right = value - jump) and, on either side,
    carry a xi log xi term of coefficients ``log_coeffs`` = ((au_left, aw_left), (au_right,
    aw_right)) per node, xi the distance from the node (``split_trapezoid``).
    ``tension_kinks`` = (``profile_kinks.ProfileKinks``, a): Upsilon's slope jumps between the
    nodes, whose Euler-Maclaurin terms are added (docs/method.md 9).
    """
    ups = np.broadcast_to(np.asarray(tension, dtype=float), u_x.shape)
    excess = arc_length_excess(u_x, w_x)
    f = ups * excess
    limits, coeffs, coeffs2 = [], [], []
    for j, sides, logs in zip(line_nodes, _one_sided_slopes(u_x, w_x, line_nodes, half_jumps),
                              log_coeffs):
        lim, co, co2 = [], [], []
        for (ux0, wx0), (au, aw) in zip(sides, logs):
            lim.append(ups[j] * arc_length_excess(ux0, wx0))
            dl = np.sqrt((1.0 + ux0) ** 2 + wx0**2)
            co.append(ups[j] * ((1.0 + ux0) * au + wx0 * aw) / dl)
            # (1/2) Hessian of the arc length on the xi log xi parts of the slopes
            co2.append(ups[j] * (wx0 * au - (1.0 + ux0) * aw) ** 2 / (2.0 * dl**3))
        limits.append(lim)
        coeffs.append(co)
        coeffs2.append(co2)
    total = split_trapezoid(dx, f, line_nodes, limits, coeffs, coeffs2 if fourth_order else None)
    if tension_kinks is not None:
        kinks, amplitude = tension_kinks
        total += kinks.trapezoid_correction(excess, amplitude)
    return total


# --- travelling droplet on a viscoelastic layer (docs/model.md 9) ------------------------------

def _dynamic_half_space(s, loads: ContactLoads, sigma, kappa, tau, exponent):
    """Half-space |eps|^2 density with the complex modulus, split into (non-oscillating part,
    full density), and the complex modulus g(s)/G."""
    from .layer import complex_modulus

    s = np.asarray(s, dtype=float)
    g = complex_modulus(s, tau, exponent)
    zt = np.abs(2.0 * g + kappa * s) ** 2
    zn = np.abs(2.0 * g + sigma * s) ** 2
    fl, fr, nl, nr = loads.f_left, loads.f_right, loads.n_left, loads.n_right
    pi_ = loads.pressure
    smooth = ((fl * fl + fr * fr) / zt + (nl * nl + nr * nr + 2.0 * pi_**2 / s**2) / zn) / (np.pi * s)
    t_hat, n_hat = loads.transforms(s)
    full = (np.abs(t_hat) ** 2 / zt + np.abs(n_hat) ** 2 / zn) / (np.pi * s)
    return smooth, full, g


def dynamic_tails(loads: ContactLoads, s_last: float, ds: float, sigma, kappa, tau, exponent):
    """Tails beyond the last mode of the storage energy ∫ Re(g/G) D ds and of the paper's drag
    ∫ s (s tau)^n sin(n pi/2) D ds (D the |eps|^2 density, half-space form for s >~ 20).

    The non-oscillating parts are integrated by adaptive quadrature in log s up to 1e8 times the
    start and in closed form beyond (the drag's integrand decays only like s^{n-2}: its tail is
    ~ S^{n-1}, it must not be dropped); the oscillating parts by their leading asymptotics; plus
    the trapezoid end term (ds^2/24) f'.
    """
    s0 = s_last + 0.5 * ds
    # far field, s >= 1e8 s0: |2g + tension s| -> tension s, D -> (sum c^2 / tension^2) / (pi s^3)
    amp = ((loads.f_left**2 + loads.f_right**2) / kappa**2
           + (loads.n_left**2 + loads.n_right**2) / sigma**2) / np.pi * tau**exponent

    def dens(s):
        return _dynamic_half_space(s, loads, sigma, kappa, tau, exponent)

    return _integrated_tails(dens, amp, s0, ds, exponent, loads.half_width)


def log_gauss_integral(fun, a: float, b: float, *, rtol: float = 1e-12, panels: int = 8,
                       max_panels: int = 4096):
    """∫_a^b fun(s) ds (0 < a < b) for integrands smooth in t = log s, several at once:
    ``fun(s) -> array (m, len(s))`` of m integrands.  Composite Gauss-Legendre (20 nodes a
    panel, equal panels in log s), the panels doubled until two levels agree to ``rtol`` of
    each integrand's L1 norm (no stall on an integral that cancels); every level is one vectorised evaluation of ``fun`` (the
    adaptive scalar quadrature it replaces spent ~60 us a call in Python).  Returns the m
    integrals of the finer level."""
    nodes, weights = np.polynomial.legendre.leggauss(20)
    ta, tb = math.log(a), math.log(b)

    def level(m):
        edges = np.linspace(ta, tb, m + 1)
        half = 0.5 * (edges[1] - edges[0])
        t = (0.5 * (edges[:-1] + edges[1:])[:, None] + half * nodes[None, :]).ravel()
        s = np.exp(t)
        vals = (np.atleast_2d(fun(s)) * s).reshape(-1, m, nodes.size)
        return half * (vals @ weights).sum(axis=1), half * (np.abs(vals) @ weights).sum(axis=1)

    prev, _ = level(panels)
    while True:
        panels *= 2
        cur, norm = level(panels)
        if np.all(np.abs(cur - prev) <= rtol * norm):
            return cur
        if panels >= max_panels:
            raise RuntimeError(f"log_gauss_integral: no agreement to {rtol:g} with "
                               f"{panels} panels (differences {np.abs(cur - prev)})")
        prev = cur


def _integrated_tails(dens, amp, s0: float, ds: float, exponent: float, half_width: float):
    """(storage, drag) tails from ``s0`` of a half-space density ``dens(s) -> (non-oscillating
    part, full density, g/G)``: storage weight Re(g/G), drag weight -s Im(g/G).  The
    non-oscillating parts by composite Gauss-Legendre in log s to 1e8 s0 (``log_gauss_integral``,
    to 1e-12 relative) and in closed form beyond (``amp``: the far-field D s^3 tau^n; the
    storage integrand -> amp cos(n pi/2) s^(n-3), the drag's -> amp sin(n pi/2) s^(n-2)), the
    oscillating parts (frequency 2R) by their leading asymptotics, plus the trapezoid end
    term (ds^2/24) f'."""
    s_far = 1e8 * s0
    far = np.array([
        amp * np.cos(0.5 * np.pi * exponent) * s_far ** (exponent - 2.0) / (2.0 - exponent),
        amp * np.sin(0.5 * np.pi * exponent) * s_far ** (exponent - 1.0) / (1.0 - exponent)])

    def weighted(s):                  # (storage, drag) weights on (smooth, full - smooth)
        sm, full, g = dens(np.atleast_1d(s))
        w = np.stack([np.real(g), -s * np.imag(g)])
        return w * sm, w * (full - sm)

    smooth_part = log_gauss_integral(lambda s: weighted(s)[0], s0, s_far) + far
    # ∫ A cos(om s + phi) ~ -A sin(om s0 + phi)/om = (value a quarter period later)/om
    om = 2.0 * half_width
    osc_part = weighted(np.array([s0 + 0.5 * np.pi / om]))[1][:, 0] / om
    eps = 1e-3 * s0
    sm, osc = weighted(np.array([s0 - eps, s0 + eps]))
    f = sm + osc
    end = ds * ds / 24.0 * (f[:, 1] - f[:, 0]) / (2.0 * eps)
    return tuple(float(x) for x in smooth_part + osc_part + end)


def travelling_energy_and_drag(s, t_hat, n_hat, u_hat, w_hat, modulus, loads: ContactLoads,
                               sigma, kappa, tau, exponent):
    """The travelling load on the uniform viscoelastic layer (docs/model.md 9), nondimensional.

    ``s`` the grid's n/2 + 1 wavenumbers, ``modulus`` g(s)/G there (``layer.complex_modulus``),
    (``u_hat``, ``w_hat``) the surface response to (``t_hat``, ``n_hat``).  Returns
    (energy, drag_paper, drag_work): [Eel_moving] = ∫ Re(g/G) D ds, [Psolid2]/(v G h) =
    ∫ -s Im(g/G) D ds (D the |eps|^2 density of the volume form; the full dissipation is twice
    it), and the rate of work of the applied loads per unit v,
    -(1/pi) ∫ s Im(T^ conj u^ + N^ conj w^) ds, which equals the full dissipation; each with its
    analytic tail beyond the last mode (``dynamic_tails``).
    """
    from . import layer

    ds = s[1]
    gm = modulus[1:]
    coeffs = layer.interior_coefficients(s[1:], t_hat[1:] / gm, n_hat[1:] / gm, sigma / gm, kappa / gm)
    dens = layer.volume_energy_density(s[1:], *coeffs)
    storage_tail, drag_tail = dynamic_tails(loads, s[-1], ds, sigma, kappa, tau, exponent)
    d0 = abs(t_hat[0]) ** 2 / (2.0 * np.pi)                   # s = 0: static simple shear
    e_el = ds * (0.5 * d0 + np.sum(np.real(gm) * dens)) + storage_tail
    drag_paper = ds * np.sum(-s[1:] * np.imag(gm) * dens) + drag_tail
    work = -np.imag(t_hat * np.conj(u_hat) + n_hat * np.conj(w_hat)) * s / np.pi
    drag_work = ds * np.sum(work[1:]) + 2.0 * drag_tail
    return float(e_el), float(drag_paper), float(drag_work)


# --- travelling droplet, full (all-orders) fields ------------------------------------------------

def _dynamic_half_space_lines(s, loads: ContactLoads, tensions, k2, tau, exponent):
    """``_dynamic_half_space`` when each contact line sees its own surface tension (the full
    model of a graded surface energy): near line l the field is that of the half-space with
    the tensions tensions[l] (normal) and k2 tensions[l] (tangential) under the line's loads
    (line forces, and the pressure step at that corner).  Returns (non-oscillating part, full
    density, g(s)/G)."""
    from .layer import complex_modulus

    s = np.asarray(s, dtype=float)
    g = complex_modulus(s, tau, exponent)
    r = loads.half_width
    # the pressure box split into its corners: F[P H] ~ (P(-R) e^{isR} - P(+R) e^{-isR})/(is)
    corner = (-loads.pressure - loads.box_slope * r, -loads.pressure + loads.box_slope * r)
    smooth = 0.0
    t_sum, n_sum = 0.0, 0.0
    for sgn, f, nrm, p_c, sig in ((-1.0, loads.f_left, loads.n_left, corner[0], tensions[0]),
                                  (1.0, -loads.f_right, loads.n_right, -corner[1], tensions[1])):
        zt = 2.0 * g + k2 * sig * s
        zn = 2.0 * g + sig * s
        smooth = smooth + (f * f / np.abs(zt) ** 2
                           + (nrm * nrm + p_c * p_c / (s * s)) / np.abs(zn) ** 2) / (np.pi * s)
        ph = np.exp(-1j * s * sgn * r)
        t_sum = t_sum + ph * f / zt
        n_sum = n_sum + ph * (nrm + p_c / (1j * s)) / zn
    full = (np.abs(t_sum) ** 2 + np.abs(n_sum) ** 2) / (np.pi * s)
    return smooth, full, g


def dynamic_tails_local(loads: ContactLoads, s_last: float, ds: float, tensions, k2, tau,
                        exponent):
    """``dynamic_tails`` with the local tension at each contact line (full model of a graded
    surface energy): tails beyond the last mode of the storage energy ∫ Re(g/G) D ds and of the
    paper's drag ∫ s (s tau)^n sin(n pi/2) D ds, D the |eps|^2 density of the local
    half-spaces (``_dynamic_half_space_lines``).  Non-oscillating parts by adaptive quadrature
    in log s to 1e8 times the start and in closed form beyond, the oscillating parts by their
    leading asymptotics, plus the trapezoid end term (ds^2/24) f'."""
    s0 = s_last + 0.5 * ds
    kap = [k2 * t for t in tensions]
    amp = ((loads.f_left**2 / kap[0]**2 + loads.f_right**2 / kap[1]**2)
           + (loads.n_left**2 / tensions[0]**2 + loads.n_right**2 / tensions[1]**2)) / np.pi * tau**exponent

    def dens(s):
        return _dynamic_half_space_lines(np.atleast_1d(s), loads, tensions, k2, tau, exponent)

    return _integrated_tails(dens, amp, s0, ds, exponent, loads.half_width)


def travelling_energy_local(s, u_hat, w_hat, modulus, t_hat, n_hat, traction_u, traction_w,
                            loads: ContactLoads, tensions, k2, tau, exponent, n_modes: int):
    """The travelling droplet on the uniform viscoelastic layer from its whole surface field
    (the full model of a graded surface energy), nondimensional.

    The layer's modulus is uniform, so its interior field is that of the bare layer with the
    surface displacement v^ = (u^, w^), and per wavenumber the |eps|^2 density of the volume
    form is the Clapeyron one, D(s) = Re[conj(v^) K(s) v^] / (2 pi), K = C^-1 the bare layer's
    surface stiffness at unit modulus (s = 0: simple shear, |u^(0)|^2/(2 pi)).  Returns
    (energy, drag_paper, drag_work):

    * [Eel_moving] ∫ Re(g/G) D ds (the storage energy);
    * [Psolid2] / (v G h) = ∫ -s Im(g/G) D ds (the full dissipation ∬ tau:eps_dot is twice it);
    * the rate of work per unit v of all the tractions on the layer that are not a uniform
      surface tension: the applied loads (``t_hat``, ``n_hat``) and ``traction_u``,
      ``traction_w`` (the graded part a P[v] of the tension terms, which does work on a frozen
      gradient: (v/2) ∫ Upsilon' (k^2 u_x^2 + w_x^2) dx), -(1/pi) ∫ s Im(T^ conj u^ + ...) ds.
      It equals the full dissipation per wavenumber, to the solver's residual.

    The first ``n_modes`` modes are summed by the trapezoid rule; beyond them the field is the
    local half-spaces of ``dynamic_tails_local`` (the work's tail is twice the drag's: a uniform
    tension does no net work).
    """
    from .layer import surface_compliance

    sk = s[:n_modes]
    ds = s[1]
    u, w = u_hat[:n_modes], w_hat[:n_modes]
    c_tt, c_tn, c_nn = surface_compliance(sk[1:])
    det = c_tt * c_nn + c_tn * c_tn
    tu = (c_nn * u[1:] - c_tn * w[1:]) / det
    tw = (c_tn * u[1:] + c_tt * w[1:]) / det
    dens = np.real(np.conj(u[1:]) * tu + np.conj(w[1:]) * tw) / (2.0 * np.pi)
    gm = modulus[1:n_modes]
    d0 = abs(u[0]) ** 2 / (2.0 * np.pi)
    storage_tail, drag_tail = dynamic_tails_local(loads, sk[-1], ds, tensions, k2, tau, exponent)
    e_el = ds * (0.5 * d0 + np.sum(np.real(gm) * dens)) + storage_tail
    drag_paper = ds * np.sum(-sk[1:] * np.imag(gm) * dens) + drag_tail
    tt = t_hat[:n_modes] + traction_u[:n_modes]
    tn = n_hat[:n_modes] + traction_w[:n_modes]
    work = -np.imag(tt * np.conj(u) + tn * np.conj(w)) * sk / np.pi
    drag_work = ds * np.sum(work[1:]) + 2.0 * drag_tail
    return float(e_el), float(drag_paper), float(drag_work)
