"""Grid choice from a scene's own length scales and the tolerance (docs/model.md 4, 6).

Nondimensional (lengths / h).  Length scales of a uniform scene:

* h = 1, the layer thickness, and R, the contact half-width;
* the elastocapillary lengths of the surface, sigma/2 = Upsilon/(2 G h) (normal) and
  kappa/2 = k^2 Upsilon/(2 G h) (tangential): the wetting ridge's inner scale;
* the decay length of the fields beyond the droplet, 1/lambda, lambda the imaginary part of the
  response's nearest complex pole (``decay_rate_estimate``).

The grid spacing follows the observed fourth-order convergence of the energies (kinks to
O(s^-4) and the Navot end-point terms to xi^2 log^2 xi; tests assert the order): relative error
~ C (dx / l)^4 with l the smallest scale, C = 0.085 calibrated on the paper's scene so that the
equilibrium angle's error is ~7 tolerance degrees; the full graded models keep the third-order
rule ``THIRD_ORDER`` (``Substrate.convergence``);
the domain half-width is R + ln(1/tol)/lambda with a safety factor.  ``statics`` checks both
a posteriori (a second, coarser grid for the discretisation error; the field amplitude at the
domain edge for the periodic images) and refines when the check fails.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

# powers of two times 1 or 3: fast sizes for FFTW and scipy alike
_FAST = sorted({(2**a) * b for a in range(4, 25) for b in (1, 3)})


def fast_size(n: int) -> int:
    """Smallest fast even FFT size >= n."""
    for k in _FAST:
        if k >= n:
            return k
    raise ValueError(f"a grid of {n} points is beyond the largest supported size 3*2^24")


def decay_rate_estimate(sigma: float, kappa: float) -> float:
    """Lower estimate of the spatial decay rate of the surface fields (units 1/h).

    Long-wave poles of the response: normal, 1 + sigma s^4/3 = 0 (bending-like), decay
    sin(pi/4)(3/sigma)^{1/4}; tangential, 1/c_tt + kappa s^2 = 1 + (kappa + 5/3) s^2 = 0
    (simple shear against the surface stiffness; 1/c_tt = 1 + 5 s^2/3 + ... is the bare
    layer's long-wave shear compliance), decay 1/sqrt(kappa + 5/3); capped at the free-layer
    value ~1, times a 0.7 margin.  The domain-width test asserts the observed decay of the
    energy error against this.
    """
    normal = math.sin(math.pi / 4.0) * (3.0 / sigma) ** 0.25
    tangential = 1.0 / math.sqrt(kappa + 5.0 / 3.0)
    return 0.7 * min(normal, tangential, 1.0)


@dataclass(frozen=True)
class Resolution:
    """Grid of a uniform scene: n points, m steps per half-width R."""

    n: int
    m: int
    smallest_scale: float
    domain_half_width: float

    def coarsened(self) -> "Resolution":
        return Resolution(self.n // 2, self.m // 2, self.smallest_scale, self.domain_half_width)


SAFETY = 1.25        # Roache's factor for a three-grid estimate (``richardson_error``)


#: the largest order the estimate credits to the last step: the order seen between the coarser
#: grids can be above it (30 % of 40 mN/m on 300 Pa, tolerance 1e-6: 3.98 from the grids, 3.5 on
#: the last step, and the estimate at order 3.98 fell 14 % short of the true error)
ORDER_CAP = 3.5
#: a coarser pair converging faster than this ratio (beyond every order of the numerics) means
#: the coarsest grid is not yet asymptotic, and its difference says nothing of the last step:
#: that is then credited with ``PRE_ASYMPTOTIC_ORDER`` only
PRE_ASYMPTOTIC_RATIO = 2.0**5
#: ... the first-order bound SAFETY |d1|, which holds for last steps down to order
#: log2(1.8) = 0.85.  Measured last-step orders where the pair's ratio was beyond 32: 2.5-2.6 at
#: 55 and 1700 (50 % of 5 kPa at tolerance 2e-4, k^2 = 10 at 50 % of 40 mN/m at 1e-6), 3.0
#: at 32.9 (the uniform paper scene's solid energy at 1e-8), 0.66 at 61 (20 % of 40 mN/m with
#: L = 1 um, tolerance 1e-3: the fine grid 1.7 |d1| off, where order 2, the value of before,
#: gave 0.42 |d1| and the whole Delta theta estimate fell 1.5x short; with order 1 it is 1.15x
#: the error).  A sign change keeps |d1| + |d2|/8 however far off the coarsest grid is: at
#: ratios of -95 to -492 that was 33x, 21x and 10x the true error on three scenes, but the
#: first-order bound fell 1.8x short on the third (-10.6 % of 51 mN/m, tanh, on 1.8 kPa,
#: h = 134 um, tolerance 1e-4: grids 9.6e-3, 1.5e-4 and 1.3e-4 deg off, erratic there)
PRE_ASYMPTOTIC_ORDER = 1.0
#: the largest order credited to a graded full model's last step (``statics._Problem.
#: order_bounds``): the observed orders of Delta theta on 13 audited graded scenes were
#: 2.3-3.7, and at k^2 = 10, 50 % of 40 mN/m (tolerance 1e-4) the grids showed 3.6 where the
#: last step had 2.9: the cap 3.5 fell 1.14x short (docs/method.md 6)
GRADED_ORDER_CAP = 3.0
#: differences that grow as the grid refines (0 < d2/d1 < 1: the grids are before their
#: asymptotic range) are bounded by this many |d1|: the next difference as large as the last,
#: then first order.  Measured on a velocity audit's resting state (-84 % linear ramp of the
#: modulus on 1.5 kPa, L = 26 um, h = 26 um, tolerance 1e-3: the driving force on 4, 8, 16
#: nodes per R with differences 4.7e-4 and 1.12e-3 G h): the fine grid 1.38 |d1| off, where
#: |d1| + |d2|/8 said 1.05 |d1|; the next differences were 1.11e-3 and 4.6e-4
GROWING_DIFFERENCE_FACTOR = 2.0


def richardson_error(fine, coarse, coarser, order_bounds=(1.0, ORDER_CAP),
                     coarsest_sampled: bool = False, pre_asymptotic_factor: float = SAFETY):
    """Error estimate of ``fine`` from three grids with spacing ratio 2 (elementwise).

    With d1 = fine - coarse and d2 = coarse - coarser, the observed order is p = log2(d2/d1); in
    the asymptotic regime (same sign, |d2| > 2 |d1|) the error of ``fine`` is
    ``SAFETY`` |d1|/(2^p - 1), with p clipped to ``order_bounds`` (the factor 1.25 of Roache's
    grid convergence index for three grids: the order seen between the coarser grids can be
    above the one of the last step; measured on the paper's uniform scene at tolerance 1e-3,
    p = 3.82 from the grids against 3.67 on the last step, and |d1|/(2^p - 1) fell 11 % short
    of the true error of theta; ``ORDER_CAP``).  A ratio d2/d1 above ``PRE_ASYMPTOTIC_RATIO``
    (a coarsest grid not yet asymptotic) gives p = ``PRE_ASYMPTOTIC_ORDER`` = 1.  Outside the
    asymptotic regime (round-off level, or a sign change) the estimate is |d1| + |d2|/8: the
    first-order bound (p = 1) plus what a third-order tail of the coarser difference may still
    hold (with a sign change |d1| alone fell short: 4e-8 against a true 6.8e-8 rad on a graded
    surface energy, and 1.27e-4 against 2.15e-5 deg at a ratio of -492, above); differences
    that grow as the grid refines (0 < d2/d1 < 1) give ``GROWING_DIFFERENCE_FACTOR`` |d1|.
    ``pre_asymptotic_factor``: a pre-asymptotic ratio's estimate, that many |d1| (SAFETY: the
    first-order bound; the graded full models pass GROWING_DIFFERENCE_FACTOR, the next
    difference as large as the last, then first order: on a random audit's scene, 85 % of
    51 mN/m on 555 Pa, k^2 = 0.39, tolerance 1e-3, the fine grid was 1.37 |d1| off at a ratio
    of 43, and SAFETY |d1| fell 8 % short; on the uniform layer, whose orders hold, 2 |d1|
    would be 14x the error of the solid energy at 1e-8).
    ``coarsest_sampled``: the coarsest grid is known not to be consistent with the other two
    (a linear ramp's corners sampled there, next to a contact line, docs/method.md 6).  A
    pre-asymptotic ratio is then no sign that the finer pair converges monotonically (near
    the corners it need not), so there the estimate is at least |d1| + |d2|/8: on 5 % of
    5 kPa, L = 25 um, tolerance 1e-3, the Delta theta sequence 0.9585238, 0.9536707,
    0.9536680 deg (ratio 1787) gave 1.25 |d1| = 3.4e-6 deg for a true error of 6.1e-5.  Below
    that ratio the rule is unchanged (30 % of 40 mN/m, L = 20 um: ratio 30.5, the standard
    5.1e-5 deg is already 14x the true error, |d1| + |d2|/8 would be 370x).
    Returns (error, observed_order or nan).
    """
    fine, coarse, coarser = (np.asarray(a, dtype=float) for a in (fine, coarse, coarser))
    d1, d2 = fine - coarse, coarse - coarser
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = d2 / d1
        asymptotic = (ratio > 2.0**order_bounds[0]) & np.isfinite(ratio)
        p = np.clip(np.log2(np.where(asymptotic, ratio, 2.0)), *order_bounds)
        p = np.where(asymptotic & (ratio > PRE_ASYMPTOTIC_RATIO), PRE_ASYMPTOTIC_ORDER, p)
        growing = (ratio > 0.0) & (ratio < 1.0)
    pre = asymptotic & (ratio > PRE_ASYMPTOTIC_RATIO)
    err = np.where(asymptotic, SAFETY * np.abs(d1) / (2.0**p - 1.0),
                   np.where(growing, GROWING_DIFFERENCE_FACTOR * np.abs(d1),
                            np.abs(d1) + np.abs(d2) / 8.0))
    err = np.where(pre, np.maximum(err, pre_asymptotic_factor * np.abs(d1)), err)
    if coarsest_sampled:
        err = np.where(pre, np.maximum(err, np.abs(d1) + np.abs(d2) / 8.0), err)
    return err, np.where(asymptotic, p, np.nan)


ERROR_CONSTANT = 0.085
CONVERGENCE_ORDER = 4.0
#: the third-order rule (two-term kinks): kept for the full graded models, whose angles are
#: limited by more than the kinks (measured at 60 % surface energy: Delta theta errors 5.5e-5,
#: 1.9e-5, 5.6e-6 deg on 8192, 24576, 49152 points under the fourth-order rule)
THIRD_ORDER = (3.0, 0.5)
MIN_STEPS = 16        # grid steps per R on the finest grid (4 on the coarsest of three)
MAX_POINTS = 2**22


def choose_resolution(sigma: float, kappa: float, half_width: float, tolerance: float,
                      domain_factor: float = 1.0, refine: int = 1,
                      max_points: int = MAX_POINTS, profile_length: float = math.inf,
                      decay_sigma: float | None = None,
                      decay_kappa: float | None = None,
                      far_field_power: float = 1.0,
                      convergence: tuple = (CONVERGENCE_ORDER, ERROR_CONSTANT)) -> Resolution:
    """Grid with relative energy error ~ tolerance for contact half-width ``half_width``.

    ``domain_factor`` and ``refine`` (powers of two) enlarge the domain or refine the spacing when
    an a-posteriori check asks for it; ``profile_length`` is the length scale L of a graded
    property (the O(a) loads vary on it), infinite for a uniform scene.  ``decay_sigma``,
    ``decay_kappa``: the tensions that set the decay of the fields beyond the droplet (default
    sigma, kappa; a graded surface energy decays most slowly where the tension is largest).
    ``far_field_power``: 2 where an energy depends linearly on the far field (the first-order
    surface energy's solid energy holds int Upsilon' u dx across its seam jump), so the fields
    must decay to tolerance^2 (the full model corrects that term: 1).
    ``convergence`` = (order, constant) of the model's error in dx (``Substrate.convergence``).
    """
    if not (0.0 < tolerance < 1.0):
        raise ValueError("tolerance must lie in (0, 1)")
    scale = min(sigma / 2.0, kappa / 2.0, half_width, 1.0, profile_length)
    order, constant = convergence
    dx_target = scale * (tolerance / constant) ** (1.0 / order) / refine
    decay = decay_rate_estimate(sigma if decay_sigma is None else decay_sigma,
                                kappa if decay_kappa is None else decay_kappa)
    half_x = domain_factor * (half_width + far_field_power * math.log(1.0 / tolerance) / decay + 2.0)
    m = max(MIN_STEPS, 4 * math.ceil(half_width / dx_target / 4.0))   # /4: two coarsenings exact
    dx = half_width / m
    n_needed = max(2 * math.ceil(half_x / dx), 4 * m)
    if n_needed > max_points:
        raise ValueError(
            f"the scene needs {n_needed} grid points (limit {max_points}) for tolerance "
            f"{tolerance:g}: its smallest length scale is "
            f"{smallest_scale_name(sigma, kappa, half_width, profile_length)} (elastocapillary "
            f"length Upsilon/2G = {sigma / 2:.3g} h, contact half-width {half_width:.3g} h) on "
            f"a domain of {2 * half_x:.3g} h; loosen numerics.tolerance")
    n = fast_size(n_needed)
    return Resolution(n, m, scale, n * dx / 2.0)


def smallest_scale_name(sigma: float, kappa: float, half_width: float,
                        profile_length: float = math.inf) -> str:
    """Which of ``choose_resolution``'s length scales sets the grid spacing, in words with
    its value (in h): the elastocapillary lengths, the contact half-width, the layer or the
    gradient's length L."""
    scales = [(sigma / 2.0, "the elastocapillary length Upsilon/2G"),
              (kappa / 2.0, "the tangential elastocapillary length k^2 Upsilon/2G"),
              (half_width, "the contact half-width R"),
              (1.0, "the layer thickness h"),
              (profile_length, "the gradient's length L")]
    value, name = min(scales, key=lambda c: c[0])
    return f"{name} = {value:.3g} h"
