"""First-order (O(a)) corrections for a graded substrate (docs/model.md 6).

Surface-energy gradient [BVP1_Y], [MNY]: with Upsilon(x) = sigma + a g~(x) the O(a) problem is
the uniform layer (tension sigma) under the extra surface loads

    T_1 = k^2 g~(x) d_xx u_0,     N_1 = g~(x) d_xx w_0        (at z = h),

built in physical space and transformed with the FFT backend (no principal-value convolution
with F[g~']/s).  d_xx w_0 is singular at the contact lines, so the product is split before it is
sampled (``surface``: K'' = -A delta + regular part with a K_0 log singularity; the Laplace
pressure step gives a jump in curvature):

* delta parts:   g~(x0) (-A) delta(x - x0)  ->  line-force increments -g~(x0) c / sigma, exact;
* steps and log parts near the lines: with the line l(x) through (-R, g~(-R)), (R, g~(R)),
  g~ f = l f + (g~ - l) f.  l f has closed-form transforms (F[x f] = i f^'), and the linear part on
  |x| < R becomes a linear box load; (g~ - l) f vanishes at both lines and is sampled;
* the smooth rest (spectral remainder, the box kink's smooth curvature) times g~ is sampled.

The log-singular load l(x0) b K_0 changes the xi log xi coefficient of the slope by
-g~(x0) b / sigma at first order; it is passed to the kink subtraction so that the corrected
fields keep third-order convergence.  All loads are returned per unit amplitude a.  The
profile's own slope jumps (the linear ramp) are corrected in the sampled products
(``profile_kinks``, docs/method.md 9).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .loads import ContactLoads
from .surface import SingularParts, box_kink_fields


@dataclass(frozen=True)
class FirstOrderLoads:
    """O(a) loads per unit a: line/box increments, sampled + analytic extra spectra, and the
    increments of the xi log xi coefficients at (-R, +R) for u and w."""

    loads: ContactLoads
    t_extra: np.ndarray
    n_extra: np.ndarray
    log_u: tuple
    log_w: tuple


def graded_tension_loads(x, dx, s, loads0: ContactLoads, parts0: SingularParts, curv_u0_rem,
                         curv_w0_rem, g, g_left, g_right, sigma, k2, forward,
                         cache: dict | None = None, kinks=None) -> FirstOrderLoads:
    """[BVP1_Y] loads for Upsilon = sigma + a g~(x), per unit a.

    ``curv_*0_rem`` are d_xx of the spectral remainders of u_0, w_0 on the grid x; ``g`` is g~ on
    the grid, ``g_left``, ``g_right`` its values at -R, +R; ``forward`` the real FFT;
    ``kinks`` the profile's slope jumps on the grid (``profile_kinks.ProfileKinks``) or None.
    """
    r = loads0.half_width
    alpha, beta = 0.5 * (g_right + g_left), (g_right - g_left) / (2.0 * r)
    ell = alpha + beta * x
    # delta parts -> line forces; the pressure step (Pi/sigma) H times l -> linear box load
    pressure_step = loads0.pressure / sigma
    loads1 = ContactLoads(f_left=-g_left * loads0.f_left / sigma, f_right=-g_right * loads0.f_right / sigma,
                          n_left=-g_left * loads0.n_left / sigma, n_right=-g_right * loads0.n_right / sigma,
                          pressure=-pressure_step * alpha, half_width=r,
                          box_slope=pressure_step * beta)
    # analytic: l times the regular line-kink curvatures
    (fu, xfu), (fw, xfw) = parts0.regular_curvature_spectra(s)
    t_analytic = k2 * (alpha * fu + beta * xfu)
    n_analytic = alpha * fw + beta * xfw
    # sampled: (g - l) (regular kink curvatures + steps) + g (smooth curvatures)
    reg_u, reg_w = parts0.regular_curvatures(x, cache)
    box_kink_value = box_kink_fields(x, parts0.box0, parts0.box1, r, parts0.p_normal)[0]
    inside = (np.abs(x) < r).astype(float)
    sampled_w = (g - ell) * (reg_w + pressure_step * inside) + g * (
        parts0.p_normal**2 * box_kink_value + curv_w0_rem)
    sampled_u = k2 * ((g - ell) * reg_u + g * curv_u0_rem)
    phase = (-1.0) ** np.arange(s.size) * dx        # f^(s_k) = dx e^{-i s_k x_0} X_k, x_0 = -X/2
    spec = forward(np.stack([sampled_u, sampled_w])) * phase
    if kinks is not None:                # the multipliers of g~ are smooth at its slope jumps
        mult = np.stack([reg_u + curv_u0_rem, reg_w + pressure_step * inside
                         + parts0.p_normal**2 * box_kink_value + curv_w0_rem])
        spec = spec + kinks.product_correction(mult, s, forward) * np.array([[k2], [1.0]])
    b_u = tuple(-gv * k.log / sigma for gv, k in zip((g_left, g_right), parts0.u_lines))
    b_w = tuple(-gv * k.log / sigma for gv, k in zip((g_left, g_right), parts0.w_lines))
    return FirstOrderLoads(loads1, t_analytic + spec[0], n_analytic + spec[1], b_u, b_w)


__all__ = ["FirstOrderLoads", "graded_tension_loads"]
