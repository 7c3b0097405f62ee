"""Contact-line loads and their Fourier transforms ([flr], [stressBCstatic], docs/model.md 3).

Nondimensional: line forces in units of G h, pressure in units of G, lengths in units of h.
With f^(s) = ∫ f e^{-isx} dx:

    T(x) = f_l delta(x + R) - f_r delta(x - R)
        -> T^(s) = f_l e^{isR} - f_r e^{-isR}
    N(x) = n_l delta(x + R) + n_r delta(x - R) - Pi H(R - |x|) + P1 x H(R - |x|)
        -> N^(s) = n_l e^{isR} + n_r e^{-isR} - Pi F[H] + P1 F[x H]
    F[H] = 2 sin(sR)/s (2R at s = 0),  F[x H] = 2i (R cos(sR)/s - sin(sR)/s^2) (0 at s = 0)

(P1 = ``box_slope`` is zero for a droplet; the first-order graded-tension load has one.)

where f_{l,r} = gamma (cos theta_{l,r} - cos theta_Y) with theta_Y = 90 deg, n_{l,r} = gamma sin theta_{l,r}.
"""

from __future__ import annotations

import hashlib
import weakref
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class ContactLoads:
    """Loads of one droplet state (nondimensional)."""

    f_left: float      # tangential line force at x = -R, positive along +x
    f_right: float     # tangential line force at x = +R, positive along -x
    n_left: float      # normal line force at x = -R, positive upward
    n_right: float     # normal line force at x = +R
    pressure: float    # Laplace pressure under |x| < R, pushing down
    half_width: float  # R
    box_slope: float = 0.0   # P1: extra normal load P1 x on |x| < R

    @classmethod
    def from_angles(cls, theta_left: float, theta_right: float, surface_tension: float,
                    pressure: float, half_width: float) -> "ContactLoads":
        """[flr] with theta_Y = 90 deg, so cos theta_Y = 0."""
        return cls(
            f_left=surface_tension * np.cos(theta_left),
            f_right=surface_tension * np.cos(theta_right),
            n_left=surface_tension * np.sin(theta_left),
            n_right=surface_tension * np.sin(theta_right),
            pressure=pressure,
            half_width=half_width,
        )

    def transforms(self, s: np.ndarray):
        """(T^(s), N^(s)) for s >= 0."""
        s = np.asarray(s, dtype=float)
        r = self.half_width
        e_minus, e_plus = line_phases(s, r)
        # only the loads' nonzero terms (a unit load has one): the sums are bit-identical
        t_hat = _combine(s, ((self.f_left, e_plus), (-self.f_right, e_minus)))
        n_hat = _combine(s, ((self.n_left, e_plus), (self.n_right, e_minus)))
        if self.pressure or self.box_slope:
            box, xbox = box_moment_transforms(s, r)
            if self.pressure:
                n_hat = n_hat - self.pressure * box
            if self.box_slope:
                n_hat = n_hat + self.box_slope * xbox
        return t_hat, n_hat

    def __add__(self, other: "ContactLoads") -> "ContactLoads":
        if other.half_width != self.half_width:
            raise ValueError("loads at different contact lines cannot be added")
        return ContactLoads(self.f_left + other.f_left, self.f_right + other.f_right,
                            self.n_left + other.n_left, self.n_right + other.n_right,
                            self.pressure + other.pressure, self.half_width,
                            self.box_slope + other.box_slope)

    def scaled(self, a: float) -> "ContactLoads":
        return ContactLoads(a * self.f_left, a * self.f_right, a * self.n_left, a * self.n_right,
                            a * self.pressure, self.half_width, a * self.box_slope)


def _combine(s, terms):
    """sum c e over the terms (c, e) with c != 0, as complex arrays of the shape of s."""
    out = None
    for c, e in terms:
        if c:
            out = c * e if out is None else out + c * e
    return np.zeros(s.shape, dtype=complex) if out is None else out


_MEMO: dict = {}                 # key -> (result, bytes), oldest first
_MEMO_SIZE = 64                  # entries at most ...
_MEMO_BYTES = 512 * 2**20        # ... and bytes at most (a grid of millions of points)
_MEMO_HELD = 0


_DIGESTS: dict = {}


def _digest(s: np.ndarray) -> bytes:
    """blake2b of the array's bytes; for a read-only array that owns its data (a grid's
    wavenumbers, ``GridSetup``) remembered per object, so that it is hashed once, not at every
    one of the thousands of calls an equilibrium makes (a weak reference proves the object is
    the same one)."""
    frozen = not s.flags.writeable and s.base is None
    if frozen:
        hit = _DIGESTS.get(id(s))
        if hit is not None and hit[0]() is s:
            return hit[1]
    digest = hashlib.blake2b(np.ascontiguousarray(s).data, digest_size=16).digest()
    if frozen:
        if len(_DIGESTS) >= 4 * _MEMO_SIZE:
            _DIGESTS.clear()
        _DIGESTS[id(s)] = (weakref.ref(s), digest)
    return digest


def memoised(kind: str, s, extra: tuple, compute):
    """``compute()`` for the wavenumber array ``s`` and the numbers ``extra``, remembered for the
    last few keys (a basis evaluates the same transforms of the same grid many times): the key
    holds the array's bytes (a digest: two grids that agree at a few wavenumbers but differ in
    the last bit elsewhere must not share results, or a result would depend on what was computed
    before it) and ``extra``; the results are made read-only.  At most ``_MEMO_SIZE`` entries
    and ``_MEMO_BYTES`` bytes are held (oldest out first).  Non-grid arrays (complex, or not
    1-D) are computed every time."""
    if not (isinstance(s, np.ndarray) and s.ndim == 1 and s.dtype == np.float64 and s.size > 1):
        return compute()
    key = (kind, s.size, _digest(s)) + extra
    hit = _MEMO.get(key)
    if hit is None:
        global _MEMO_HELD
        hit = compute()
        size = 0
        for a in hit:
            if isinstance(a, np.ndarray):
                a.flags.writeable = False
                size += a.nbytes
        while _MEMO and (len(_MEMO) >= _MEMO_SIZE or _MEMO_HELD + size > _MEMO_BYTES):
            _MEMO_HELD -= _MEMO.pop(next(iter(_MEMO)))[1]
        _MEMO[key] = (hit, size)
        _MEMO_HELD += size
        return hit
    return hit[0]


def box_moment_transforms(s, r):
    """(F[H(R-|x|)], F[x H(R-|x|)]) at s >= 0, with series near s = 0 (no cancellation)."""
    return memoised("box", s, (float(r),), lambda: _box_moment_transforms(s, r))


def line_phases(s, x0):
    """(e^{-i s x0}, e^{i s x0}) at the wavenumbers s (remembered per grid, ``memoised``)."""
    def compute():
        e = np.exp(-1j * np.asarray(s) * x0)
        return e, np.conj(e)
    return memoised("phase", s, (float(x0),), compute)


def _box_moment_transforms(s, r):
    s = np.asarray(s, dtype=float)
    sr = s * r
    small = sr < 1e-3
    ss = np.where(small, 1.0, s)
    box = np.where(small, 2.0 * r * (1.0 - sr**2 / 6.0 + sr**4 / 120.0), 2.0 * np.sin(sr) / ss)
    # 2i (R cos(sR)/s - sin(sR)/s^2) = -2i R^2 (sR/3 - (sR)^3/30 + ...)
    xbox = np.where(small, -2j * r * r * (sr / 3.0 - sr**3 / 30.0),
                    2j * (r * np.cos(sr) / ss - np.sin(sr) / ss**2))
    return box, xbox
