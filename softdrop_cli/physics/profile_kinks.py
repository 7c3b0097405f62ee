"""Slope jumps of a gradient profile on one grid (the linear ramp's corners, docs/method.md 9).

A profile whose slope jumps at x_j (g~' right minus left = J_j) makes every sampled product
g~ F a function with a kink there, J_j (F |xi|/2 + F' xi|xi|/2 + F'' |xi|^3/4) + O(xi^3|xi|)
(xi = x - x_j, F and its derivatives at x_j), and the solid energy's integrand Upsilon e a
function whose first three derivatives jump.  Sampled, the kinks alias at O(dx^2) with a constant that depends on where
x_j falls between the nodes, so the error jumps about as the grid moves with R = m dx; the
derivatives in R of the energies then converge at first order only.

``ProfileKinks`` holds, per kink on a grid, the interpolation of a sampled F at x_j (value,
slope and curvature from the eight nearest nodes) and two corrections:

* ``product_correction``: the kink parts of g~ F are replaced by
  J (F z_1 + F' z_2 + (F''/4 - p^2 F/12) z_3) with z_1 = -e^{-p|xi|}/(2p),
  z_2 = -xi e^{-p|xi|}/(2p), z_3 = -xi^2 e^{-p|xi|}/p, whose expansions hold |xi|/2,
  xi|xi|/2 and |xi|^3 (z_1 also p^2 |xi|^3/12) and whose transforms are closed,
  -1/(s^2+p^2), 2is/(s^2+p^2)^2 and 4(3s^2 - p^2)/(s^2+p^2)^3 (times e^{-isx_j}): the
  correction adds (exact - sampled) transforms of those, so what is effectively sampled is
  O(xi^3|xi|) at x_j (aliasing O(dx^5); with the first two alone the aliasing was O(dx^4),
  erratic in x_j's place between the nodes);
* ``trapezoid_correction``: the Euler-Maclaurin terms of interior jumps D_m of the m-th
  derivative at x_j = x_k + theta dx,
  trapezoid - integral = -dx^2 B_2(theta) D_1 / 2 + dx^3 B_3(theta) D_2 / 6
  - dx^4 B_4(theta) D_3 / 24 + O(dx^5).

The sampled F are smooth at x_j (band-limited remainders, closed-form kink functions away
from the contact lines), so plain polynomial interpolation is used.  Kinks inside the seam
taper, or within ``CLEAR_NODES`` nodes of a contact line, are left alone.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

_NODES = 8          # interpolation stencil (nodes nearest x_j)
CLEAR_NODES = 5     # nodes between a kink and a contact line for its corrections (the
                    # stencil of 8 stays on one side of the line)
_DECAY = 40.0       # p (X/2 - |x_j|) >= 40: the shapes e^{-p|xi|} vanish at the seam


@dataclass
class ProfileKinks:
    """The profile's slope jumps on one grid (nondimensional, lengths in h).

    ``positions`` x_j, ``jumps`` J_j (of g~', right minus left, times the seam window there),
    ``index`` (K, 8) the nodes of each stencil, ``w_value`` / ``w_slope`` / ``w_curv`` their
    interpolation weights for F(x_j), F'(x_j) and F''(x_j), ``node`` / ``theta``
    x_j = x[node] + theta dx, ``widths`` the decay rates p of the shapes."""

    positions: np.ndarray
    jumps: np.ndarray
    index: np.ndarray
    w_value: np.ndarray
    w_slope: np.ndarray
    w_curv: np.ndarray
    node: np.ndarray
    theta: np.ndarray
    dx: float
    widths: np.ndarray
    _corrections: dict | None = None

    @classmethod
    def on_grid(cls, kinks, x, dx: float, window, line_positions=()) -> "ProfileKinks | None":
        """The kinks ((x_j, J_j), ...) of the profile as sampled on the grid x (spacing dx,
        x[0] = -X/2); ``window(x)`` the seam taper the profile carries; None when none is
        left to treat."""
        half = 0.5 * x.size * dx
        keep = []
        for xj, jump in kinks:
            wv = float(window(np.array([float(xj)]))[0])
            near_line = any(abs(xj - xl) < CLEAR_NODES * dx for xl in line_positions)
            if abs(xj) < half - 2.0 * _NODES * dx and wv == 1.0 and not near_line:
                keep.append((float(xj), float(jump) * wv))
        if not keep:
            return None
        pos = np.array([k[0] for k in keep])
        jumps = np.array([k[1] for k in keep])
        fidx = (pos - x[0]) / dx
        node = np.floor(fidx).astype(int)
        theta = fidx - node
        offsets = np.arange(-_NODES // 2 + 1, _NODES // 2 + 1)        # -3 .. 4
        index = node[:, None] + offsets[None, :]
        t = offsets[None, :] - theta[:, None]                          # (x_i - x_j) / dx
        w_value = np.empty((len(keep), _NODES))
        w_slope = np.empty((len(keep), _NODES))
        w_curv = np.empty((len(keep), _NODES))
        for j in range(len(keep)):
            vander = np.vander(t[j], _NODES, increasing=True)          # V[i, k] = t_i^k
            inv = np.linalg.inv(vander)                                # coefficients = inv @ f
            w_value[j] = inv[0]
            w_slope[j] = inv[1] / dx
            w_curv[j] = 2.0 * inv[2] / dx**2
        # the shapes' decay rate: fast enough to vanish at the seam, and at least 4 over the
        # distance to the next jump, so that on a narrow ramp p does not follow the domain
        # (on L = 1 um the domain check's wider domain changed p 2x and with it the O(dx^5)
        # residual, which it read as a domain error), but resolved by the grid, p dx <= 0.2:
        # the residual after the three terms is O((p dx)^4 dx^2), and unresolved shapes would
        # alias themselves
        gaps = np.array([min([abs(p - q) for q in pos if q != p] or [np.inf]) for p in pos])
        widths = np.maximum(_DECAY / (half - np.abs(pos)), np.minimum(4.0 / gaps, 0.2 / dx))
        return cls(pos, jumps, index, w_value, w_slope, w_curv, node, theta, dx, widths)

    def at_kinks(self, f):
        """(F(x_j), F'(x_j), F''(x_j)) of samples f (..., n): three arrays (..., K)."""
        stencil = f[..., self.index]                                   # (..., K, 8)
        return tuple(np.einsum("...kj,kj->...k", stencil, w)
                     for w in (self.w_value, self.w_slope, self.w_curv))

    def product_correction(self, f, s, forward):
        """What to add to the sampled transform forward(g~ f) (-1)^k dx of a product with the
        profile, for samples f (..., n) of the smooth multiplier: (..., nk), Nyquist 0."""
        return self.product_coefficients(f) @ self._product_spectra(s, forward)

    def product_coefficients(self, f):
        """The weights of the (K, 3) correction spectra for samples f (..., n): (..., 3K),
        F, F' and F''/4 - p^2 F/12 at each x_j (small: keep them while f is overwritten)."""
        val, slope, curv = self.at_kinks(f)
        return np.concatenate([val, slope, 0.25 * curv - (self.widths**2 / 12.0) * val],
                              axis=-1)

    def add_product_correction(self, out, coefficients, s, forward, scale: float = 1.0,
                               rows: int = 256):
        """``out`` (..., m) += scale x the correction of ``product_coefficients`` on the first m
        modes, in pieces of ``rows`` rows (the dense grids of the modulus model: one block
        of every row was as large as the transform itself)."""
        if not out.flags.c_contiguous:
            raise ValueError("add_product_correction adds in place: out must be C-contiguous")
        spectra = self._product_spectra(s, forward)[:, : out.shape[-1]]
        flat_out = out.reshape(-1, out.shape[-1])
        flat_c = coefficients.reshape(-1, coefficients.shape[-1])
        for lo in range(0, flat_out.shape[0], rows):
            flat_out[lo:lo + rows] += scale * (flat_c[lo:lo + rows] @ spectra)

    def _product_spectra(self, s, forward):
        """J_j (exact - sampled transforms) of z_1, z_2, z_3 at each kink: (3K, nk), the
        three shapes' blocks one after the other."""
        if self._corrections is None:
            n = 2 * (s.size - 1)
            x = self.dx * (np.arange(n) - n // 2)
            phase = (-1.0) ** np.arange(s.size) * self.dx
            out = np.empty((3, self.positions.size, s.size), dtype=complex)
            for j, (xj, jump, p) in enumerate(zip(self.positions, self.jumps, self.widths)):
                xi = x - xj
                e = np.exp(-p * np.abs(xi)) / (2.0 * p)
                sampled = forward(np.stack([-e, -xi * e, -2.0 * xi * xi * e])) * phase
                line = np.exp(-1j * s * xj)
                den = s * s + p * p
                exact = (-line / den, 2j * s * line / den**2, 4.0 * (3.0 * s * s - p * p) * line / den**3)
                for m in range(3):
                    out[m, j] = jump * (exact[m] - sampled[m])
            out[:, :, -1] = 0.0
            self._corrections = {"c": out.reshape(3 * self.positions.size, s.size)}
        return self._corrections["c"]

    def trapezoid_correction(self, excess, amplitude: float) -> float:
        """(integral - trapezoid) of Upsilon e over the grid at the kinks, for Upsilon =
        sigma + a g~ and samples ``excess`` of e (smooth at the kinks): Upsilon's slope jump a J
        makes D_1 = a J e(x_j), D_2 = 2 a J e'(x_j), D_3 = 3 a J e''(x_j)."""
        val, slope, curv = self.at_kinks(excess)
        aj = amplitude * self.jumps
        t = self.theta
        b2 = t * t - t + 1.0 / 6.0
        b3 = t**3 - 1.5 * t * t + 0.5 * t
        b4 = t**4 - 2.0 * t**3 + t * t - 1.0 / 30.0
        h = self.dx
        return float(np.sum(h * h * b2 * aj * val / 2.0 - h**3 * b3 * 2.0 * aj * slope / 6.0
                            + h**4 * b4 * 3.0 * aj * curv / 24.0))


__all__ = ["ProfileKinks", "CLEAR_NODES"]
