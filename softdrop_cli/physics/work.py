"""The work of the droplet's loads on the surface displacement, and the free energy.

Nondimensional, as ``state`` (lengths / h, stresses / G, energies / (G h^2)).

The paper's functional [Edef] is E_total = E_el + E_solid + gamma L_drop with L_drop the arc on a
flat base.  The free energy of the droplet-layer system counts the liquid arc on the *deformed*
surface; to the order of the linear theory it is (docs/model.md 7.1)

    F = E_total - W,
    W = ∫ (T u + N w)|_{z=h} dx
      = f_l u(-R) - f_r u(+R) + n_l w(-R) + n_r w(+R) - Pi ∫_{-R}^{R} w dx,

the work of the applied loads of ``loads.ContactLoads`` ([flr], [stressBCstatic]) at their own
sign conventions: f_l along +x at -R, f_r along -x at +R, the normal line forces up, the
pressure down.

The displacement is continuous at the contact lines (only its slope jumps), so u(+-R), w(+-R)
are the grid values at the contact-line nodes.  The box integral is split like the fields: the
analytic kink functions of ``surface`` are integrated in closed form, the spectral remainder
exactly as the trigonometric polynomial the grid holds (``box_integral``).

Clapeyron (the check of all this): for the linear boundary-value problem the applied loads do
twice the stored quadratic energy, W = 2 (E_el + S_q) with S_q = 1/2 ∫ Upsilon (k^2 u_x^2 + w_x^2)
the quadratic surface energy whose variation is the surface-tension terms of [stressBCstatic]
(``quadratic_surface_energy``); F with S_q in place of E_solid is the total potential energy,
stationary at the solution.
"""

from __future__ import annotations

import math

import numpy as np
from scipy import special

from ..numerics.roots import bracketed_root

from .energy import split_trapezoid
from .loads import ContactLoads
from .functionals import energy_functional
from .params import ENERGY_FUNCTIONALS
from .surface import SingularParts


def check_functional(name: str) -> str:
    """``name`` if it is one of ENERGY_FUNCTIONALS, else ValueError naming the allowed ones."""
    return energy_functional(name).name


def _kink_integral(jump: float, log: float, p: float, length: float, c4: float = 0.0) -> float:
    """∫_0^L of the line kink A e^{-p xi}/(2p) - (b/p) xi K_1(p xi) + c4 (1 + p xi) e^{-p xi}/(4p^3)
    (``surface``), L = length.

    ∫_0^z t K_1(t) dt = ∫_0^z K_0 - z K_0(z)  (since (t K_0)' = K_0 - t K_1);
    ∫_0^z (1 + t) e^{-t} dt = 2 - (2 + z) e^{-z}.
    """
    z = p * length
    exp_part = jump * (-np.expm1(-z)) / (2.0 * p * p)
    k1_part = (special.iti0k0(z)[1] - z * special.k0(z)) / (p * p) if z < 700.0 else 0.5 * np.pi / p**2
    c4_part = c4 * (2.0 - (2.0 + z) * np.exp(-z)) / (4.0 * p**4)
    return float(exp_part - log / p * k1_part + c4_part)


def _box_kink_integral(box0: float, r: float, p: float) -> float:
    """∫_{-R}^{R} of the box kink (box0 + box1 x) H * e^{-p|x|}/(2p); the box1 part is odd."""
    return float(box0 * (4.0 * r + 2.0 * np.expm1(-2.0 * p * r) / p) / (2.0 * p * p))


def box_integral(parts: SingularParts, rem_w_hat, s, period: float) -> float:
    """∫_{-R}^{R} w dx for w = kink functions (``parts``) + spectral remainder.

    ``rem_w_hat``: the remainder's transform at s_k = k 2pi/period, k = 0..n/2 (continuous
    normalisation, as ``state``); the Nyquist mode is dropped, as the fields drop it, so this
    is the integral of exactly the field on the grid.
    """
    r = parts.half_width
    total = 0.0
    for k in parts.w_lines:
        if k.vanishes:
            continue
        total += _kink_integral(k.jump, k.log, parts.p_normal, 2.0 * r, k.c4)
    total += _box_kink_integral(parts.box0, r, parts.p_normal)
    s = np.asarray(s, dtype=float)[1:-1]
    re = np.real(np.asarray(rem_w_hat))
    rem = re[0] * 2.0 * r + 2.0 * np.dot(re[1:-1], 2.0 * np.sin(s * r) / s)
    return float(total + rem / period)


def work_of_loads(loads: ContactLoads, u_lines, w_lines, box: float) -> float:
    """W = f_l u(-R) - f_r u(+R) + n_l w(-R) + n_r w(+R) - Pi ∫_{-R}^{R} w (+ P1 ∫ x w, which
    a droplet's loads do not have).

    ``u_lines``, ``w_lines``: (value at -R, value at +R); ``box``: ∫_{-R}^{R} w dx.
    """
    if loads.box_slope:
        raise ValueError("work_of_loads: a droplet's loads have no box slope")
    return float(loads.f_left * u_lines[0] - loads.f_right * u_lines[1]
                 + loads.n_left * w_lines[0] + loads.n_right * w_lines[1]
                 - loads.pressure * box)


def load_functionals(u, w, line_nodes, box: float) -> np.ndarray:
    """l(v) such that W = c . l(v) for load coefficients c = (f_l, f_r, n_l, n_r, Pi)
    (``basis.load_coefficients``): (u(-R), -u(+R), w(-R), w(+R), -∫ w)."""
    jl, jr = line_nodes
    return np.array([u[jl], -u[jr], w[jl], w[jr], -box])


def quadratic_surface_energy(dx: float, u_x, w_x, tension, k2: float, line_nodes, parts) -> float:
    """S_q = 1/2 ∫ Upsilon (k^2 u_x^2 + w_x^2) dx, the quadratic surface energy of
    [stressBCstatic] (its first variation is -k^2 Upsilon u_xx, -Upsilon w_xx).

    Trapezoid split at the contact lines (``energy.split_trapezoid``): the slopes jump there
    (``parts.half_jumps``) and carry xi log xi terms (``parts.log_coefficients``), so the
    integrand's one-sided limits, its xi log xi coefficients 2 S_q'(v0) a and its
    xi^2 log^2 xi coefficients S_q(a) are passed on (fourth order in dx up to logarithms).
    """
    ups = np.broadcast_to(np.asarray(tension, dtype=float), np.shape(u_x))
    f = 0.5 * ups * (k2 * u_x * u_x + w_x * w_x)
    limits, coeffs, coeffs2 = [], [], []
    for j, (du, dw), logs in zip(line_nodes, parts.half_jumps(), parts.log_coefficients()):
        sides = ((u_x[j] + du, w_x[j] + dw), (u_x[j] - du, w_x[j] - dw))
        limits.append([0.5 * ups[j] * (k2 * a * a + b * b) for a, b in sides])
        coeffs.append([ups[j] * (k2 * a * au + b * aw) for (a, b), (au, aw) in zip(sides, logs)])
        coeffs2.append([0.5 * ups[j] * (k2 * au * au + aw * aw) for au, aw in logs])
    return float(split_trapezoid(dx, f, line_nodes, limits, coeffs, coeffs2))


def _area_under(x, u, w, u_x, line_nodes, parts) -> float:
    """∫ Z dX = ∫_{-R}^{R} w (1 + u_x) dx over the wetted surface, trapezoid with the
    Euler-Maclaurin/Navot end-point corrections of ``energy.split_trapezoid`` (fourth order in
    dx up to logarithms): at the contact lines u_x takes its one-sided limit inside the drop (the slope jumps,
    ``parts.half_jumps``) and carries a xi log xi term (``parts.log_coefficients``), w is
    continuous."""
    from .energy import _endpoint_correction

    jl, jr = line_nodes
    dx = x[1] - x[0]
    f = w * (1.0 + u_x)
    (du_l, _), (du_r, _) = parts.half_jumps()
    (_, (au_l, _)), ((au_r, _), _) = parts.log_coefficients()
    f0_l = w[jl] * (1.0 + u_x[jl] - du_l)          # right-hand limit at -R
    f0_r = w[jr] * (1.0 + u_x[jr] + du_r)          # left-hand limit at +R
    total = dx * (np.sum(f[jl + 1:jr]) + 0.5 * (f0_l + f0_r))
    # four values a side: f1 and the xi^2 log xi term fitted (w u_x has no xi^2 log^2 xi term)
    total -= _endpoint_correction(f[jl + 1:jl + 5], f0_l, w[jl] * au_l, dx)
    total -= _endpoint_correction(f[jr - 1:jr - 5:-1], f0_r, w[jr] * au_r, dx)
    return float(total)


def deformed_liquid_arc(x, u, w, line_nodes, area: float, u_x=None,
                        parts: SingularParts | None = None) -> tuple[float, float]:
    """The liquid arc on the deformed surface: (arc length, area between chord and surface).

    The circular arc through the displaced contact points P = (x + u, w) at x = -R, +R that
    encloses the droplet area A together with the deformed wetted surface
    (X, Z) = (x + u(x), w(x)), |x| < R.  The area between the chord P_l P_r and that surface
    (positive where the surface lies below the chord) is the chord's trapezoid less
    ∫ Z dX: with the slope ``u_x`` and the kink functions ``parts`` of the field, a
    corrected trapezoid (third order in dx, ``_area_under``); without them the polygon
    (shoelace) area, second order.  The circular segment over the chord then has the area
    A - that, which fixes its angle Theta' by (Theta' - sin Theta') / (8 sin^2(Theta'/2)) =
    A_seg / c^2 (c the chord) and its length c Theta' / (2 sin(Theta'/2)).  This is the
    liquid energy the free energy's -W stands for to first order in the displacement
    (docs/model.md 7.1).  Raises ValueError when no such arc exists.
    """
    jl, jr = line_nodes
    xl, xr = x[jl] + u[jl], x[jr] + u[jr]
    zl, zr = float(w[jl]), float(w[jr])
    if u_x is not None and parts is not None:
        below = 0.5 * (zl + zr) * (xr - xl) - _area_under(x, u, w, u_x, line_nodes, parts)
    else:
        big_x = np.asarray(x[jl:jr + 1]) + np.asarray(u[jl:jr + 1])
        z = np.asarray(w[jl:jr + 1])
        xc, zc = np.append(big_x, big_x[0]), np.append(z, z[0])
        below = 0.5 * float(np.sum(xc[:-1] * zc[1:] - xc[1:] * zc[:-1]))
    chord = math.hypot(xr - xl, zr - zl)
    a_seg = area - below
    if not (a_seg > 0.0 and chord > 0.0):
        raise ValueError("no liquid arc: the deformed wetted surface holds the droplet's area")
    target = a_seg / chord**2

    def f(th):
        return (th - math.sin(th)) / (8.0 * math.sin(0.5 * th) ** 2) - target

    th = bracketed_root(f, 1e-8, 2.0 * math.pi - 1e-8, xtol=1e-15, rtol=1e-15, maxiter=200)
    return chord * th / (2.0 * math.sin(0.5 * th)), float(below)


__all__ = ["ENERGY_FUNCTIONALS", "check_functional", "box_integral", "work_of_loads",
           "load_functionals", "quadratic_surface_energy", "deformed_liquid_arc"]
