"""Graded shear modulus at all orders in the amplitude: the full variable-modulus problem.

Nondimensional (lengths / h, stresses / Gbar; uniform tensions sigma, kappa = k^2 sigma), as
``stiffness``.  With G(x) = 1 + a g~(x) the stress is tau = 2 G eps - p I = (2 eps - p I) + tau*,
tau* = 2 a g~ eps: the uniform layer loaded by the contact-line loads and by the eigenstress of
the *whole* strain ([inc_stress_tensor], [modeleq] with G(x) kept exactly).  Writing
eps = eps0 + d, eps0 the uniform layer's strain under the loads, the correction d solves

    d - E[2 a g~ d] = E[2 a g~ eps0],                                                 (1)

E the strain of the uniform layer under an eigenstress (``stiffness.eigenstress_response``:
Green's function per wavenumber on the log-graded z nodes).  The right-hand side is a times the
first-order strain eps1 of ``stiffness``; one Jacobi step of (1) is the paper's O(a) model.
(1) is solved by GMRES on the real-packed transforms of d at the z nodes (the map is real-linear:
the product with g~ is formed in physical space).  E[2 a g~ .] is self-adjoint in the energy
inner product of the uniform layer and has norm < |a| max|g~| (the modulus stays positive), so
the iteration converges for |a| < 1, at least like ((sqrt(k) - 1)/(sqrt(k) + 1))^j with
k = (1 + |a|)/(1 - |a|).

Products.  eps0 is known in closed form at every wavenumber: its part of tau* is formed on the
grid twice as dense (no aliasing, as the first-order code does); d lives on the solution grid's
modes and is zero-padded to the dense grid for the product.

Surface fields and energies.  The surface displacement is v0 + (the surface part of the
eigenstress response); with a uniform surface tension the elastic energy of the full field is
the Clapeyron form 1/2 int (tau.n).v dx = (1/2pi) int Re[(L^ - s^2 D v^).conj(v^)] ds, which for
the full model equals the volume form 2 int int G(x) |eps|^2 exactly (nothing is truncated).
Beyond the last mode the displacement is that of a half-space with the *local* modulus
G(x_l) = 1 + a g~(x_l) at each contact line: the kink functions of
``surface.SingularParts.from_local_tensions`` with the local moduli, whose elastic traction is
2 G(x_l) s v^ (``_tail``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..numerics.krylov import KrylovNotConverged, gmres_batch
from ..numerics.starts import (carried_modes, coarser_family, domain_ratio, remember,
                               start_across_grids)
from .loads import ContactLoads
from .profile_kinks import ProfileKinks
from .stiffness import (DEFAULT_DELTA_SCALE, SweepOperator, _tail, default_nz,
                        eigenstress_response_block, layer_strain_at_nodes, seam_window, z_nodes)
from .surface import SingularParts

@dataclass
class ModulusCorrection:
    """The all-orders part of the surface displacement beyond first order on one grid:
    ``delta_u``, ``delta_w`` = (u^, w^)_full - (u^, w^)_first order at the grid's modes
    0..K-1 (the Nyquist mode excluded), with GMRES ``iterations`` and relative ``residual``,
    ``nz`` nodes."""

    delta_u: np.ndarray
    delta_w: np.ndarray
    iterations: int
    residual: float
    nz: int


# the part of the full-model field beyond first order is smooth: it is solved on the grid with
# 1/MODULUS_COARSENING of the points (same domain, so the same wavenumbers up to its Nyquist)
MODULUS_COARSENING = 4


#: bytes per piece of the eigenstress products' transforms (``full_modulus_corrections``)
_FORCING_BYTES = 2 * 2**20


class _Packing:
    """Real packing of complex node transforms (kk, nz) x 2: Re of modes 0..kk-1, Im of 1..kk-1."""

    def __init__(self, kk: int, nz: int):
        self.kk, self.nz = kk, nz
        self.size = 2 * nz * (2 * kk - 1)

    def pack(self, a, b):
        kk = self.kk
        return np.concatenate([a[:kk].real.ravel(), a[1:kk].imag.ravel(),
                               b[:kk].real.ravel(), b[1:kk].imag.ravel()])

    def unpack(self, v):
        kk, nz = self.kk, self.nz
        half = nz * (2 * kk - 1)
        out = []
        for part in (v[:half], v[half:]):
            f = np.zeros((kk, nz), dtype=complex)
            f.real = part[:kk * nz].reshape(kk, nz)
            f[1:].imag = part[kk * nz:].reshape(kk - 1, nz)
            out.append(f)
        return out


def full_modulus_correction(x, dx, s, loads: ContactLoads, sigma: float, k2: float, profile,
                            amplitude: float, fft_factory, *, nz: int | None = None,
                            delta_scale: float = DEFAULT_DELTA_SCALE, tol: float = 1e-10,
                            warm: dict | None = None, max_iter: int = 400,
                            kinks=()) -> ModulusCorrection:
    """Solve (1) for G(x) = 1 + a g~(x) on the grid x (wavenumbers s) and return the surface
    displacement beyond first order, the response to the eigenstress 2 a g~ d (one load set:
    ``full_modulus_corrections``).

    ``profile``: the callable g~(x) (evaluated on the dense grid too); ``fft_factory(n)``: a
    ``RealFFT`` of size n.  The contact lines need not be grid nodes here (no kink functions
    are used).  ``warm``: dict with the previous state's solution (same sizes), used as the
    initial guess and updated.  Raises RuntimeError if GMRES does not converge or the modulus
    is not positive.
    """
    return full_modulus_corrections(x, dx, s, [loads], sigma, k2, profile, amplitude,
                                    fft_factory, nz=nz, delta_scale=delta_scale, tol=tol,
                                    warm=warm, max_iter=max_iter, kinks=kinks)[0]


def full_modulus_corrections(x, dx, s, loads_list, sigma: float, k2: float, profile,
                             amplitude: float, fft_factory, *, nz: int | None = None,
                             delta_scale: float = DEFAULT_DELTA_SCALE, tol: float = 1e-10,
                             warm: dict | None = None, delta: float | None = None,
                             max_iter: int = 400, kinks=()) -> list[ModulusCorrection]:
    """``full_modulus_correction`` for several load sets at once (a load basis): one operator,
    the eigenstress products and responses of all sets in one block per GMRES step
    (``numerics.krylov.gmres_batch``; 1.8x cheaper per set than one at a time).  ``warm``:
    dict with the previous block's solution (same sizes), used as the initial guess and
    updated.  The start (``numerics.starts``): the Lagrange polynomial in R of this grid's
    earlier solutions (``start_across_grids``: with the coarser grid's slope when there is one
    only); else the latest solution on another grid of the same domain (fewer or more modes,
    same z nodes: pass ``nz`` and the absolute ``delta``), carried over mode by mode (spread
    onto a domain twice as wide), so the grids of an equilibrium search warm-start each
    other.  ``kinks``: the profile's slope jumps ((x_j, J_j), ...) in its frame: the
    eigenstress products' kinks there are corrected (``profile_kinks``)."""
    a = amplitude
    kappa = k2 * sigma
    n, nk = x.size, s.size
    kk = nk - 1
    ds = s[1]
    nl = len(loads_list)
    half = 0.5 * n * dx
    taper = min(2.0, 0.1 * half, 0.5 * (half - loads_list[0].half_width))
    if 1.0 - abs(a) * np.max(np.abs(profile(x))) <= 0.0:
        raise RuntimeError("the shear modulus must stay positive: |a| max|g~| < mean")
    if nz is None:
        nz = default_nz(s[-1], delta_scale)
    nodes = z_nodes(int(nz), float(delta_scale / s[-1] if delta is None else delta))
    nzn = nodes.nz
    n_f = 2 * n
    dx_f = dx / 2
    s_f = ds * np.arange(n_f // 2 + 1)
    fft_f = fft_factory(n_f)
    x_f = dx_f * (np.arange(n_f) - n_f // 2)
    g_f = np.asarray(profile(x_f), dtype=float) * seam_window(x_f, half, taper)
    r_lines = float(loads_list[0].half_width)
    profile_kinks = (ProfileKinks.on_grid(kinks, x_f, dx_f,
                                          lambda xx: seam_window(xx, half, taper),
                                          (-r_lines, r_lines))
                     if kinks else None)
    phase_f = (-1.0) ** np.arange(s_f.size)
    pack = _Packing(kk, nzn)
    sweeps = SweepOperator(s[1:kk], nodes)

    fac_out = phase_f[:kk] * (2.0 * dx_f * a)
    rows_per = max(8, _FORCING_BYTES // (16 * s_f.size))

    def forcing(ezz, exz):
        """a 2 g~ eps for a block (L, nk_f or kk, nz) of strains: (t_zz, t_xz) (L, kk, nz).
        The transforms go in pieces of at most ``_FORCING_BYTES`` (rows = loads x nodes x
        the two components): on 49152 points one block of every row was 100 MB per array and
        25 % slower, with the same result bit for bit; a small grid's block is one piece."""
        m = ezz.shape[1]
        fac_in = phase_f[:m] / dx_f
        srcs = (ezz, exz)
        dsts = (np.empty((ezz.shape[0], kk, nzn), dtype=complex),
                np.empty((ezz.shape[0], kk, nzn), dtype=complex))
        rows = [(c, i, lo, min(nzn, lo + rows_per)) for c in (0, 1)
                for i in range(ezz.shape[0]) for lo in range(0, nzn, rows_per)]
        while rows:
            piece, count = [], 0
            while rows and (not piece or count + rows[0][3] - rows[0][2] <= rows_per):
                piece.append(rows.pop(0))
                count += piece[-1][3] - piece[-1][2]
            spec = np.zeros((count, s_f.size), dtype=complex)
            r = 0
            for c, i, lo, hi in piece:
                spec[r:r + hi - lo, :m] = srcs[c][i, :, lo:hi].T * fac_in
                r += hi - lo
            spec[:, -1] = 0.0
            phys = fft_f.inverse(spec)
            weights = (profile_kinks.product_coefficients(phys)
                       if profile_kinks is not None else None)
            phys *= g_f
            tau = fft_f.forward(phys)[:, :kk] * fac_out
            if weights is not None:
                profile_kinks.add_product_correction(tau, weights, s_f, fft_f.forward, 2.0 * a)
            r = 0
            for c, i, lo, hi in piece:
                dsts[c][i, :, lo:hi] = tau[r:r + hi - lo].T
                r += hi - lo
        return dsts

    e0 = [layer_strain_at_nodes(s_f, *ld.transforms(s_f), sigma, kappa, nodes) for ld in loads_list]
    t0zz, t0xz = forcing(np.stack([e[0] for e in e0]), np.stack([e[1] for e in e0]))
    del e0
    _, _, e1zz, e1xz = eigenstress_response_block(s[:kk], t0xz, t0zz, nodes, sigma, kappa, sweeps)
    rhs = np.stack([pack.pack(e1zz[i], e1xz[i]) for i in range(nl)])

    def apply(block):
        dz, dxz = zip(*(pack.unpack(v) for v in block))
        tzz, txz = forcing(np.stack(dz), np.stack(dxz))
        _, _, ezz, exz = eigenstress_response_block(s[:kk], txz, tzz, nodes, sigma, kappa, sweeps)
        return block - np.stack([pack.pack(ezz[i], exz[i]) for i in range(nl)])

    x0 = None
    family = ("history", kk, nzn, nodes.delta, nl)      # this grid's solutions, by R
    if warm is not None:
        # the next coarser grid's solutions (same z nodes and loads, fewer modes)
        coarser = coarser_family(warm, family)

        def carry(block, kc=coarser[1] if coarser else 0):
            old = _Packing(kc, nzn)
            return np.stack([pack.pack(*(carried_modes(f, kk) for f in old.unpack(v)))
                             for v in block])
        x0 = start_across_grids(warm.get(family, []), warm.get(coarser, []), r_lines, ds, carry)
    widen = domain_ratio(warm.get("ds"), ds) if warm is not None else None
    if (x0 is None and warm is not None and warm.get("nodes") == (nzn, nodes.delta) and warm.get("nl") == nl
            and widen is not None):
        old = _Packing(warm["kk"], nzn)
        x0 = np.stack([pack.pack(*(carried_modes(f, kk, widen) for f in old.unpack(v)))
                       for v in warm["d"]])
    sols = gmres_batch(apply, rhs, x0, rtol=tol, max_iter=max_iter, restart=40)
    if not all(r.converged for r in sols):
        worst = max(r.residual for r in sols)
        raise KrylovNotConverged(f"GMRES for the graded modulus did not converge "
                                 f"({sols[0].iterations} iterations, residual {worst:.2e} "
                                 f"against {tol:.1e})")
    block = np.stack([r.x for r in sols])
    if warm is not None:
        warm.update(nodes=(nzn, nodes.delta), nl=nl, kk=kk, d=block, ds=ds)
        remember(warm.setdefault(family, []), r_lines, block, ds)
    dz, dxz = zip(*(pack.unpack(v) for v in block))
    tzz, txz = forcing(np.stack(dz), np.stack(dxz))
    u1, w1 = eigenstress_response_block(s[:kk], txz, tzz, nodes, sigma, kappa, sweeps,
                                        interior=False)
    return [ModulusCorrection(u1[i], w1[i], sols[i].iterations, sols[i].residual, nzn)
            for i in range(nl)]


def elastic_energy_modulus(ds, s, t_hat, n_hat, u_hat, w_hat, sigma, kappa, parts: SingularParts,
                           moduli, n_modes: int) -> float:
    """Clapeyron elastic energy (1/2pi) int Re[(L^ - s^2 D v^).conj(v^)] ds of the full field,
    trapezoid over the first ``n_modes`` modes plus the local half-space tail (traction
    2 G(x_l) s v^ line by line)."""
    return float(elastic_energy_modulus_many(ds, s, [t_hat], [n_hat], [u_hat], [w_hat], sigma,
                                             kappa, [parts], moduli, n_modes)[0])


def elastic_energy_modulus_many(ds, s, t_hats, n_hats, u_hats, w_hats, sigma, kappa, parts_list,
                                moduli, n_modes: int):
    """``elastic_energy_modulus`` of several fields at once (one vectorised tail)."""
    from .basis import stacked_parts
    from .full_tension import _kink_lines

    s_ = s[:n_modes]
    s2 = s_ * s_
    bodies = []
    for t_, n_, u_, w_ in zip(t_hats, n_hats, u_hats, w_hats):
        t_, n_, u_, w_ = t_[:n_modes], n_[:n_modes], u_[:n_modes], w_[:n_modes]
        dens = np.real((t_ - kappa * s2 * u_) * np.conj(u_) + (n_ - sigma * s2 * w_) * np.conj(w_))
        bodies.append(ds * (np.sum(dens) - 0.5 * dens[0]) / (2.0 * np.pi))
    stacked = stacked_parts(parts_list)

    def pair(sv):
        out = []
        for (x0, ul, wl), mod in zip(_kink_lines(stacked, sv), moduli):
            out.append((x0, (ul, wl), (mod * sv * ul, mod * sv * wl)))
        return out

    return np.array(bodies) + np.atleast_1d(_tail(pair, s_[-1], ds))


__all__ = ["ModulusCorrection", "full_modulus_correction", "full_modulus_corrections",
           "elastic_energy_modulus", "elastic_energy_modulus_many"]
