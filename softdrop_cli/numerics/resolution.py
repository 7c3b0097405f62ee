"""Grid choice from a scene's own length scales and the tolerance (MODEL.md 4, 6).

Nondimensional (lengths / h).  Length scales of a uniform scene:

* h = 1, the layer thickness, and R, the contact half-width;
* the elastocapillary lengths of the surface, sigma/2 = Upsilon/(2 G h) (normal) and
  kappa/2 = k^2 Upsilon/(2 G h) (tangential): the wetting ridge's inner scale;
* the decay length of the fields beyond the droplet, 1/lambda, lambda the imaginary part of the
  response's nearest complex pole; for a soft layer with strong surface tension the long-wave
  estimate lambda ~ sin(pi/4) (3/sigma)^{1/4}, capped at the free-layer value ~1.

The grid spacing follows the observed third-order convergence of the energies (tests assert it):
relative error ~ C (dx / l)^3 with l the smallest scale, C ~ 0.5 calibrated on the paper's scene;
the domain half-width is R + ln(1/tol)/lambda with a safety factor.  ``statics`` checks both
a posteriori (a second, coarser grid for the discretisation error; the field amplitude at the
domain edge for the periodic images) and refines when the check fails.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

# powers of two times 1 or 3: fast sizes for FFTW and scipy alike
_FAST = sorted({(2**a) * b for a in range(4, 25) for b in (1, 3)})


def fast_size(n: int) -> int:
    """Smallest fast even FFT size >= n."""
    for k in _FAST:
        if k >= n:
            return k
    raise ValueError(f"grid of {n} points is beyond the supported 3*2^24")


def decay_rate_estimate(sigma: float) -> float:
    """Lower estimate of the spatial decay rate of the surface fields (units 1/h)."""
    long_wave = math.sin(math.pi / 4.0) * (3.0 / sigma) ** 0.25
    return 0.7 * min(long_wave, 1.0)


@dataclass(frozen=True)
class Resolution:
    """Grid of a uniform scene: n points, m steps per half-width R."""

    n: int
    m: int
    smallest_scale: float
    domain_half_width: float

    def coarsened(self) -> "Resolution":
        return Resolution(self.n // 2, self.m // 2, self.smallest_scale, self.domain_half_width)


ERROR_CONSTANT = 0.5
MAX_POINTS = 3 * 2**22


def choose_resolution(sigma: float, kappa: float, half_width: float, tolerance: float,
                      domain_factor: float = 1.0, refine: int = 1) -> Resolution:
    """Grid with relative energy error ~ tolerance for contact half-width ``half_width``.

    ``domain_factor`` and ``refine`` (powers of two) enlarge the domain or refine the spacing when
    an a-posteriori check asks for it.
    """
    if not (0.0 < tolerance < 1.0):
        raise ValueError("tolerance must lie in (0, 1)")
    scale = min(sigma / 2.0, kappa / 2.0, half_width, 1.0)
    dx_target = scale * (tolerance / ERROR_CONSTANT) ** (1.0 / 3.0) / refine
    decay = decay_rate_estimate(sigma)
    half_x = domain_factor * (half_width + math.log(1.0 / tolerance) / decay + 2.0)
    m = max(8, 2 * math.ceil(half_width / dx_target / 2.0))
    dx = half_width / m
    n = fast_size(max(2 * math.ceil(half_x / dx), 4 * m))
    if n > MAX_POINTS:
        raise ValueError(
            f"the scene needs {n} grid points (> {MAX_POINTS}) for tolerance {tolerance:g}: "
            "its elastocapillary length is far below the layer thickness; loosen numerics.tolerance")
    return Resolution(n, m, scale, n * dx / 2.0)
