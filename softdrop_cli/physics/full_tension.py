"""Graded surface energy at all orders in the amplitude: the full variable-tension problem.

Nondimensional (lengths / h, stresses / G, tensions / (G h)), as ``layer``.  The layer has a
uniform modulus; the surface tension is Upsilon(x) = sigma + a g~(x) in the surface conditions
exactly as [stressBCstatic] writes them (Upsilon(x) d_xx w normal, k^2 Upsilon(x) d_xx u
tangential; no d_x Upsilon traction).  In Fourier space, with K(s) the bare layer's surface
stiffness and D = diag(k^2 sigma, sigma),

    (K + s^2 D) v^ = L^ + a P[v],      P[v] = F[ g~ (k^2 d_xx u, d_xx w) ],        (1)

v = (u, w) at z = h and L the contact-line loads.  The first-order model keeps one iterate of
(1); here (1) is solved as it stands.

Singular parts.  At a contact line x_l with line force c, force balance fixes the slope jump by
the *local* tension, A = c/Upsilon(x_l), and the xi log xi term next to it is that of a
half-space with the local tension (``surface.SingularParts.from_local_tensions``).  Writing
v = v_K + r with those kink functions v_K, (1) becomes, with R0 = (K + s^2 D)^-1 (the uniform
layer's surface response, ``layer.surface_response``),

    r^ - a R0 P[r] = R0 (L^ + a P[v_K]) - v_K^ =: b.                                 (2)

The large-s parts of R0 L^ and v_K^ cancel by construction (the local jumps and log terms are
exact), so b = O(s^-4) and r has a continuous slope; P[v_K] is split like the first-order loads
(``tension_product``): delta parts at the lines and the l(x) times log/step parts in closed
form, only continuous products sampled.  P[r] is a sampled product (r is smooth).  (2) is solved
by GMRES on the real-packed spectrum of r (the map is real-linear, not complex-linear, because
the fields are real): the operator is a compact perturbation of the identity whose spectrum lies
in the disc |z - 1| <= |a| max|g~| / sigma at large s (the tension dominates there), so GMRES
converges at least geometrically at that rate, much faster in practice.

Elastic energy (Clapeyron, [Eelastic_FT] on the full fields): with a uniform modulus the layer's
elastic energy is (1/2pi) int Re[conj(v^) K(s) v^] ds, K the bare layer's surface stiffness; the
kept modes by the trapezoid rule, beyond them the kink functions on a half-space (K = 2s) in
closed form (``elastic_energy_local``; fourth order in dx).  For a uniform tension this is the
boundary form of ``energy.elastic_energy_boundary`` (tested equal).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from ..numerics.krylov import KrylovNotConverged, gmres_batch
from ..numerics.starts import (carried_modes, coarser_family, domain_ratio, remember,
                               start_across_grids)
from . import layer
from .loads import ContactLoads, box_moment_transforms, line_phases
from .surface import SingularParts, box_kink_fields


def seam_tapered_profile(profile, x, half_width_domain: float, half_width: float):
    """g~ on the periodic grid x, taken smoothly to 0 over the last 2 h before the seam
    (``stiffness.seam_window``).  A profile like arctan jumps at the seam (+1 to -1); with the
    tension Upsilon = sigma + a g~ that jump made E_solid converge only like 1/X in the domain
    width X (1.7e-9 of it between X/2 = 37 h and 73 h at 60 %, against 3e-11 with the taper).
    The taper changes the problem only where the fields have decayed."""
    from .stiffness import seam_window

    taper = seam_taper(half_width_domain, half_width)
    return np.asarray(profile(x), dtype=float) * seam_window(x, half_width_domain, taper)


def seam_energy_weight(profile, slope, x, half_width_domain: float, half_width: float):
    """The weight omega = (g~ w)' - g~' on the grid x (w the seam window of
    ``seam_tapered_profile``; ``slope`` g~', or None: central differences of ``profile``).

    The solid energy's linear part, int Upsilon u_x dx = -int Upsilon' u dx on the periodic
    domain, holds -a int (g~ w)' u: the taper's slope times the far field, linear in the edge
    amplitude (the images' and the decaying fields' alike).  On the infinite line the same term
    is -a int g~' u, which the profile's own decay makes small.  E_solid + a dx sum(omega u)
    is that form (docs/method.md 9): without it the fields had to decay to tolerance^2 at the
    seam, a domain twice as wide (measured at -80 % of 40 mN/m, tanh L = 30 um, tolerance
    1e-6: Delta theta moved 6.9e-3 deg from the rule's domain to half of it; with the weight
    1.2e-7 deg, estimate 7.8e-6 deg)."""
    from .stiffness import seam_window, seam_window_slope

    x = np.asarray(x, dtype=float)
    taper = seam_taper(half_width_domain, half_width)
    w = seam_window(x, half_width_domain, taper)
    dw = seam_window_slope(x, half_width_domain, taper)
    on = w < 1.0                                 # the taper and the seam node
    omega = np.zeros_like(x)
    xs = x[on]
    if slope is not None:
        dg = np.asarray(slope(xs), dtype=float)
    else:
        eps = 1e-4 * max(taper, 1e-3)
        dg = (np.asarray(profile(xs + eps), dtype=float)
              - np.asarray(profile(xs - eps), dtype=float)) / (2.0 * eps)
    omega[on] = np.asarray(profile(xs), dtype=float) * dw[on] + dg * (w[on] - 1.0)
    return omega


def seam_taper(half_width_domain: float, half_width: float) -> float:
    """The width of ``seam_tapered_profile``'s taper: 2 h, at most a tenth of X/2 and half the
    gap between the contact line and the seam."""
    return min(2.0, 0.1 * half_width_domain, 0.5 * (half_width_domain - half_width))


def box_quadratic_transform(s, r):
    """F[x^2 H(R - |x|)](s) = 2 (R^2 sin(sR)/s + 2R cos(sR)/s^2 - 2 sin(sR)/s^3), s >= 0,
    with its series 2 (R^3/3 - s^2 R^5/10 + s^4 R^7/168) near s = 0 (no cancellation)."""
    s = np.asarray(s, dtype=float)
    sr = s * r
    small = sr < 2e-2
    ss = np.where(small, 1.0, s)
    exact = 2.0 * (r * r * np.sin(sr) / ss + 2.0 * r * np.cos(sr) / ss**2 - 2.0 * np.sin(sr) / ss**3)
    series = 2.0 * r**3 * (1.0 / 3.0 - sr**2 / 10.0 + sr**4 / 168.0 - sr**6 / 6480.0)
    return np.where(small, series, exact)


@dataclass(frozen=True)
class TensionProduct:
    """P[v] = F[g~ (k^2 u_xx, w_xx)] of v = kinks + remainder (per unit amplitude).

    ``delta_u``, ``delta_w``: coefficients of delta(x -+ R) at (-R, +R) in g~ k^2 u_xx and
    g~ w_xx; ``t_hat``, ``n_hat``: the transforms of everything else (continuous functions)
    at the grid's wavenumbers; ``log_u``, ``log_w``: the coefficients of K_0(p|x - x_l|) (log
    singular) in those continuous parts at each line, g~(x_l) b k^2 resp. g~(x_l) b.
    """

    delta_u: tuple
    delta_w: tuple
    t_hat: np.ndarray
    n_hat: np.ndarray
    log_u: tuple
    log_w: tuple

    def spectra(self, s, half_width: float):
        """The whole of P[v] at s (delta parts included): (T^, N^)."""
        e_r, e_l = line_phases(s, half_width)           # e^{-isR}, e^{isR}
        return (self.t_hat + self.delta_u[0] * e_l + self.delta_u[1] * e_r,
                self.n_hat + self.delta_w[0] * e_l + self.delta_w[1] * e_r)


def tension_product(x, dx, s, parts: SingularParts, curv_u_rem, curv_w_rem, g, g_lr, k2,
                    forward, cache: dict | None = None, slope_lr=None,
                    kinks=None) -> TensionProduct:
    """F[g~ (k^2 u_xx, w_xx)] for u, w = the kink functions of ``parts`` + remainders.

    ``curv_*_rem``: d_xx of the remainders on the grid x (continuous; None for none); ``g``:
    g~ on the grid, ``g_lr`` = (g~(-R), g~(+R)); ``forward`` the grid's real FFT.  The split
    (as the first-order loads of ``perturbation``): with l(x) the line through the two contact
    values of g~, g~ f = l f + (g~ - l) f; l times the kinks' regular curvatures and times the box
    steps are transformed in closed form, (g~ - l) f vanishes at both lines and is sampled, and
    so are g~ times the smooth curvatures (box kink, remainder).

    ``slope_lr`` = (g~'(-R), g~'(+R)): then the sampled (g~ - l) f loses its leading singular
    parts at the lines before it is sampled.  Next to a line (g~ - l) = mu xi + O(xi^2), mu =
    g~'(x_l) - l', and f holds -b log|xi| (the kink's regular curvature) and the box step, so
    the product holds -mu b xi log|xi| and a slope jump mu c_l xi H: spectra ~ s^-2, whose
    sampling aliases at O(dx^2) (measured: the energy at 60 % converged like dx^1.3 with the
    s^-4 kink term; like dx^4 with the product sampled 4x finer).  They are replaced by
    mu b xi K_0(p|xi|) and -+mu c_l e^{-p|xi|}/(2p), which have the same singularities and closed
    transforms, -i pi s/(s^2+p^2)^{3/2} and 1/(s^2+p^2) (times e^{-isx_l}): what is sampled
    is then O(xi^2 log xi) there (aliasing O(dx^3)), and the transform is unchanged.

    ``kinks``: the profile's slope jumps on the grid (``profile_kinks.ProfileKinks``): the
    products' kinks there are corrected likewise (the multipliers of g~ are smooth there).
    """
    r = parts.half_width
    g_l, g_r = g_lr
    alpha, beta = 0.5 * (g_r + g_l), (g_r - g_l) / (2.0 * r)
    ell = alpha + beta * x
    (fu, xfu), (fw, xfw) = parts.regular_curvature_spectra(s)
    t_an = k2 * (alpha * fu + beta * xfu)
    n_an = alpha * fw + beta * xfw
    # box step of the curvature, -(box0 + box1 x) H, times l: a quadratic on the box
    box, xbox = box_moment_transforms(s, r)
    c0, c1, c2 = parts.box0 * alpha, parts.box0 * beta + parts.box1 * alpha, parts.box1 * beta
    n_an = n_an - (c0 * box + c1 * xbox + (c2 * box_quadratic_transform(s, r) if c2 else 0.0))
    reg_u, reg_w = parts.regular_curvatures(x, cache)
    inside = (np.abs(x) < r).astype(float)
    step = -(parts.box0 + parts.box1 * x) * inside
    box_value = box_kink_fields(x, parts.box0, parts.box1, r, parts.p_normal)[0]
    sampled_w = (g - ell) * (reg_w + step) + g * (parts.p_normal**2 * box_value)
    sampled_u = k2 * ((g - ell) * reg_u)
    if curv_w_rem is not None:
        sampled_w = sampled_w + g * curv_w_rem
    if curv_u_rem is not None:
        sampled_u = sampled_u + k2 * g * curv_u_rem
    if kinks is not None:
        mult_w = reg_w + step + parts.p_normal**2 * box_value
        if curv_w_rem is not None:
            mult_w = mult_w + curv_w_rem
        mult_u = reg_u if curv_u_rem is None else reg_u + curv_u_rem
        corr = kinks.product_correction(np.stack([mult_u, mult_w]), s, forward)
        t_an, n_an = t_an + k2 * corr[0], n_an + corr[1]
    if slope_lr is not None:
        t_sing, n_sing = _subtract_product_singularities(x, s, parts, sampled_u, sampled_w,
                                                         slope_lr, beta, k2, cache)
        t_an, n_an = t_an + t_sing, n_an + n_sing
    phase = (-1.0) ** np.arange(s.size) * dx        # f^(s_k) = dx e^{-i s_k x_0} X_k, x_0 = -X/2
    spec = forward(np.stack([sampled_u, sampled_w])) * phase
    du = tuple(-gv * k2 * k.jump for gv, k in zip(g_lr, parts.u_lines))
    dw = tuple(-gv * k.jump for gv, k in zip(g_lr, parts.w_lines))
    lu = tuple(gv * k2 * k.log for gv, k in zip(g_lr, parts.u_lines))
    lw = tuple(gv * k.log for gv, k in zip(g_lr, parts.w_lines))
    return TensionProduct(du, dw, t_an + spec[0], n_an + spec[1], lu, lw)


def _subtract_product_singularities(x, s, parts: SingularParts, sampled_u, sampled_w, slope_lr,
                                    beta: float, k2: float, cache):
    """Take the leading singular parts of the sampled (g~ - l) f out of ``sampled_u``,
    ``sampled_w`` (in place) and return their transforms (T^, N^) (``tension_product``)."""
    from .surface import _kink_denominators, _shapes

    r = parts.half_width
    box = (parts.box0, parts.box1)
    t_hat = np.zeros(s.size, dtype=complex)
    n_hat = np.zeros(s.size, dtype=complex)
    for side, (x0, mu_slope, ku, kw) in enumerate(zip((-r, r), slope_lr, parts.u_lines,
                                                      parts.w_lines)):
        mu = float(mu_slope) - beta
        if mu == 0.0:
            continue
        sign = 1.0 if side == 0 else -1.0            # the wetted side: xi > 0 at -R, < 0 at +R
        corner = box[0] + box[1] * x0
        phase = line_phases(s, x0)[0]
        for k, p, target, scale in ((kw, parts.p_normal, sampled_w, 1.0),
                                    (ku, parts.p_tangential, sampled_u, k2)):
            lin = mu * k.log * scale                      # coefficient of xi K_0(p|xi|)
            jump = sign * mu * corner if target is sampled_w else 0.0   # of e^{-p|xi|}/(2p)
            if lin == 0.0 and jump == 0.0:
                continue
            sh = _shapes(x, x0, p, cache)
            target[sh[0]] -= lin * sh[4] + jump * sh[1]
            inv1, inv3, _ = _kink_denominators(s, p)     # memoised per grid and width
            spec = phase * (lin * (-1j * np.pi) * s * inv3 + jump * inv1)
            if target is sampled_w:
                n_hat += spec
            else:
                t_hat += spec
    return t_hat, n_hat


@dataclass
class FullTensionField:
    """Solution of (1): kink functions ``parts`` (local tensions) plus the remainder spectra
    ``rem_u``, ``rem_w`` at the grid's wavenumbers; ``iterations`` GMRES iterations,
    ``residual`` the final relative residual of (2).  ``p_u``, ``p_w``: P[v] of the solved
    field per unit amplitude (the graded part of the surface-tension tractions,
    F[g~ (k^2 u_xx, w_xx)], delta parts included) at the modes 0..K-1 (Nyquist 0): the
    travelling layer's work-rate check uses it."""

    parts: SingularParts
    rem_u: np.ndarray
    rem_w: np.ndarray
    iterations: int
    residual: float
    p_u: np.ndarray | None = None
    p_w: np.ndarray | None = None


class _Packing:
    """Real packing of the spectra (u^, w^) at modes 0..K-1 (the Nyquist mode is left out):
    [Re u^, Im u^_1.., Re w^, Im w^_1..] (Im of mode 0 is zero for real fields)."""

    def __init__(self, nk: int):
        self.k = nk - 1
        self.size = 2 * (2 * self.k - 1)

    def pack(self, u, w):
        return self.pack_block(np.stack([u, w])[None])[0]

    def unpack(self, v, nk):
        return list(self.unpack_block(v[None], nk)[0])

    def pack_block(self, uw):
        """``pack`` of a block: (L, 2, nk) spectra (u^, w^) -> (L, size)."""
        k = self.k
        return np.concatenate([uw[:, 0, :k].real, uw[:, 0, 1:k].imag,
                               uw[:, 1, :k].real, uw[:, 1, 1:k].imag], axis=1)

    def unpack_block(self, block, nk):
        """``unpack`` of a block: (L, size) -> (L, 2, nk) spectra (u^, w^)."""
        k = self.k
        half = 2 * k - 1
        out = np.zeros((block.shape[0], 2, nk), dtype=complex)
        for c, part in enumerate((block[:, :half], block[:, half:])):
            out[:, c, :k] = part[:, :k]
            out[:, c, 1:k] += 1j * part[:, k:]
        return out


def solve_full_tension(x, dx, s, loads: ContactLoads, sigma: float, k2: float, g, g_lr,
                       amplitude: float, p_n: float, p_t: float, fft, *,
                       tol: float = 1e-12, cache: dict | None = None,
                       warm: dict | None = None, max_iter: int = 400,
                       modulus=1.0, slope_lr=None, kinks=None) -> FullTensionField:
    """Solve (1)-(2) for Upsilon(x) = sigma + a g~(x) on the grid (nondimensional).

    ``g``: g~ on the grid x; ``g_lr``: g~(-R), g~(+R); ``fft``: the grid's ``RealFFT``;
    ``tol``: GMRES relative residual; ``warm``: a dict holding the previous state's remainder
    (same grid size), used as the initial guess and updated.  ``modulus``: the layer's modulus
    per wavenumber in units of the mean G (1 for the static layer; for the droplet travelling
    at v over the power-law layer the complex g(s)/G = 1 + (-i s tau)^n of
    ``layer.complex_modulus``, [uwhat_moving]): (1) then reads (g K + s^2 D) v^ = L^ + a P[v],
    the bare stiffness scaled per mode, the tensions and the kinks unchanged (the slope jump at
    a line is fixed by its local tension alone; the xi log xi term keeps its static
    coefficient, so on the travelling layer the remainder is O(s^(n-3)) instead of O(s^-4),
    as in the first-order travelling model).  Raises RuntimeError when GMRES does not converge
    (|a| max|g~| >= sigma makes the tension negative somewhere).
    """
    return solve_full_tension_many(x, dx, s, [loads], sigma, k2, g, g_lr, amplitude, p_n, p_t,
                                   fft, tol=tol, cache=cache, warms=[warm],
                                   max_iter=max_iter, modulus=modulus, slope_lr=slope_lr,
                                   kinks=kinks)[0]


def solve_full_tension_many(x, dx, s, loads_list, sigma: float, k2: float, g, g_lr,
                            amplitude: float, p_n: float, p_t: float, fft, *,
                            tol: float = 1e-12, cache: dict | None = None,
                            warms=None, max_iter: int = 400,
                            modulus=1.0, slope_lr=None, kinks=None) -> list[FullTensionField]:
    """``solve_full_tension`` for several loads on one layer at once: one operator, the
    systems solved in lockstep (``krylov.gmres_batch``: one batched pair of transforms per
    iteration for all of them), each with its own residual test and warm start
    (``warms``: one dict or None per load).  ``kinks``: the profile's slope jumps on the grid
    (``profile_kinks.ProfileKinks``, or None), whose products are corrected in every P[.]."""
    a = amplitude
    kappa = k2 * sigma
    nk = s.size
    tensions = (sigma + a * g_lr[0], sigma + a * g_lr[1])
    if min(tensions) <= 0.0 or sigma - abs(a) * np.max(np.abs(g)) <= 0.0:
        raise RuntimeError("the surface tension must stay positive: |a| max|g~| < mean")
    warms = list(warms) if warms is not None else [None] * len(loads_list)
    response = layer.SurfaceResponse(s, sigma, kappa, modulus)
    pack = _Packing(nk)
    setups, rhs = [], []
    for loads in loads_list:
        # with the s^-4 kink term of the local half-space only when the product's sampled
        # singularities are taken out (``slope_lr``): without that its O(dx^2) aliasing was
        # all that the three grids saw, and their Richardson estimate of Delta theta fell
        # 75x short at 20 % (docs/method.md 2)
        parts = SingularParts.from_local_tensions(loads, tensions, k2, p_n, p_t,
                                                  fourth=slope_lr is not None)
        t_hat, n_hat = loads.transforms(s)
        prod = tension_product(x, dx, s, parts, None, None, g, g_lr, k2, fft.forward, cache,
                               slope_lr=slope_lr, kinks=kinks)
        pt, pn = prod.spectra(s, loads.half_width)
        ub, wb = response(t_hat + a * pt, n_hat + a * pn)
        k_u, k_w = parts.spectra(s)
        setups.append((parts, pt, pn))
        rhs.append(pack.pack(ub - k_u, wb - k_w))
    curv_factor = -(s * s) * (-1.0) ** np.arange(nk) / dx     # d_xx, then to the grid
    curv_factor[-1] = 0.0
    back = (-1.0) ** np.arange(nk) * (a * dx)
    gk = np.stack([k2 * g, g])
    kink_rows = np.array([k2, 1.0])[:, None]

    def product(curv, back, scale):
        """``scale`` P[r] of remainders' curvatures (L, 2, n) on the grid (``back`` = (-1)^k
        dx ``scale``), the profile's kinks corrected: (L, 2, nk)."""
        ps = fft.forward(curv * gk) * back
        if kinks is not None:
            ps += kinks.product_correction(curv, s, fft.forward) * (kink_rows * scale)
        return ps

    def apply(block):
        ps = product(fft.inverse(pack.unpack_block(block, nk) * curv_factor), back, a)
        ru, rw = response(ps[:, 0], ps[:, 1])
        return block - pack.pack_block(np.stack([ru, rw], axis=1))

    x0 = None
    family = ("history", pack.size)       # this grid's solutions by R (a basis's searches)

    ds = float(s[1])

    def start(w, loads):
        """The remainder's initial guess: from this grid's solutions at nearby R, else the
        previous solution, carried mode by mode from another grid of the domain (or spread
        onto a domain twice as wide); the kink functions are the same on every grid."""
        if w is None:
            return None
        # the next coarser grid's solutions (fewer modes, same domain)
        coarser = coarser_family(w, family)

        def carry(v, size=coarser[1] if coarser else 0):
            nk_c = (size // 2 + 1) // 2 + 1            # size = 2 (2 (nk - 1) - 1)
            return pack.pack(*carried_modes(np.stack(_Packing(nk_c).unpack(v, nk_c)).T, nk).T)
        guess = start_across_grids(w.get(family, []), w.get(coarser, []),
                                   float(loads.half_width), ds, carry)
        widen = domain_ratio(w.get("ds"), ds)
        if guess is None and "rem" in w and widen is not None:
            old_nk = w["nk"]
            old = np.stack(_Packing(old_nk).unpack(w["rem"], old_nk))     # (2, old_nk)
            guess = pack.pack(*carried_modes(old.T, nk, widen).T)
        return guess

    starts = [start(w, ld) for w, ld in zip(warms, loads_list)]
    if any(g is not None for g in starts):
        x0 = np.stack([g if g is not None else np.zeros(pack.size) for g in starts])
    results = gmres_batch(apply, np.stack(rhs), x0, rtol=tol, max_iter=max_iter)
    out = []
    for res, (parts, pt, pn), warm, loads in zip(results, setups, warms, loads_list):
        if not res.converged:
            raise KrylovNotConverged(f"GMRES for the graded surface tension did not converge "
                                     f"({res.iterations} iterations, residual "
                                     f"{res.residual:.2e} against {tol:.1e})")
        sol = res.x
        if warm is not None:
            warm.update(size=pack.size, rem=sol, nk=nk, ds=ds)
            remember(warm.setdefault(family, []), float(loads.half_width), sol, ds)
        ru, rw = pack.unpack(sol, nk)
        # P[v] of the solution (per unit a): the kinks' product and the remainder's
        ps = product(fft.inverse(np.stack([ru, rw])[None] * curv_factor),
                     (-1.0) ** np.arange(nk) * dx, 1.0)[0]
        p_u, p_w = pt + ps[0], pn + ps[1]
        p_u[-1] = p_w[-1] = 0.0
        out.append(FullTensionField(parts, ru, rw, res.iterations, res.residual, p_u, p_w))
    return out


__all__ = ["TensionProduct", "tension_product", "FullTensionField", "solve_full_tension",
           "solve_full_tension_many", "elastic_energy_local_matrix",
           "box_quadratic_transform", "seam_tapered_profile", "seam_energy_weight"]


def _kink_lines(parts: SingularParts, s):
    """The kink spectra line by line (demodulated): [(x_l, U_l(s), W_l(s))] for l = -R, +R,
    with the pressure box split into its two steps, so that K_u^ = sum_l e^{-i s x_l} U_l and
    likewise for w.  s may be complex (the tails' contour integrals)."""
    r = parts.half_width
    out = []
    for sgn, ku, kw in ((-1.0, parts.u_lines[0], parts.w_lines[0]),
                        (1.0, parts.u_lines[1], parts.w_lines[1])):
        def line(k, p):
            r2 = s * s + p * p
            return k.jump / r2 - np.pi * k.log / (r2 * np.sqrt(r2)) + k.c4 / (r2 * r2)
        # F[H] = (e^{isR} - e^{-isR})/(is),  F[x H] = e^{isR}(iR/s - 1/s^2) + e^{-isR}(iR/s + 1/s^2)
        box = -sgn / (1j * s)
        xbox = 1j * r / s + sgn / (s * s)
        wb = (parts.box0 * box + parts.box1 * xbox) / (s * s + parts.p_normal**2)
        out.append((sgn * r, line(ku, parts.p_tangential), line(kw, parts.p_normal) + wb))
    return out


def elastic_energy_local(ds, s, u_hat, w_hat, parts: SingularParts, n_modes: int) -> float:
    """Elastic energy of the layer from its surface displacement (spectral Clapeyron form).

    E_el = (1/2pi) int_0^inf Re[conj(v^) K(s) v^] ds, K = C^-1 the bare layer's surface
    stiffness (``layer.surface_compliance``; s = 0: simple shear, density |u^(0)|^2/(2pi)).
    The kept modes are summed by the trapezoid rule; beyond the last one the displacement is
    the kink functions of ``parts`` (the remainder is O(s^-4) there) on a half-space, K = 2s,
    integrated analytically (``stiffness._tail``: smooth part by Gauss-Legendre, the
    oscillating cross terms between the lines on complex rays).
    """
    return float(elastic_energy_local_many(ds, s, [u_hat], [w_hat], [parts], n_modes)[0])


def _surface_tractions(s, u_hat, w_hat):
    """The bare layer's surface tractions K(s) v^ of the displacement spectra (u^, w^) at
    s > 0 (K = C^-1, ``layer.surface_compliance``); u^, w^ may carry leading axes."""
    c_tt, c_tn, c_nn = layer.surface_compliance(s)
    det = c_tt * c_nn + c_tn * c_tn
    return (c_nn * u_hat - c_tn * w_hat) / det, (c_tn * u_hat + c_tt * w_hat) / det


def elastic_energy_local_matrix(ds, s, u_hats, w_hats, parts_list, n_modes: int):
    """The quadratic form of ``elastic_energy_local`` over k fields: Q (k x k) with
    E_el(sum_j c_j v_j) = c^T Q c.  The kept modes' sum is bilinear: all pairs in one
    product (its symmetric part); the analytic tails (quadratic in the kink coefficients) by
    polarisation over the k + k(k-1)/2 sums of kink sets in one vectorised pass.  Equal to
    ``basis.polarised`` of ``elastic_energy_local_many`` to round-off (tests/test_full_model.py),
    without its 15 spectra sums and bodies."""
    from .basis import mixed_parts
    from .stiffness import _tail

    s = s[:n_modes]
    u = np.array([np.asarray(v)[:n_modes] for v in u_hats])
    w = np.array([np.asarray(v)[:n_modes] for v in w_hats])
    tu, tw = _surface_tractions(s[1:], u[:, 1:], w[:, 1:])
    body = np.real(np.conj(u[:, 1:]) @ tu.T + np.conj(w[:, 1:]) @ tw.T)
    body += 0.5 * np.real(np.outer(np.conj(u[:, 0]), u[:, 0]))
    body *= ds / (2.0 * np.pi)
    body = 0.5 * (body + body.T)
    k = len(parts_list)
    pairs = [(i, j) for i in range(k) for j in range(i + 1, k)]
    mix = np.zeros((k + len(pairs), k))
    mix[np.arange(k), np.arange(k)] = 1.0
    for row, (i, j) in enumerate(pairs, start=k):
        mix[row, i] = mix[row, j] = 1.0
    stacked = mixed_parts(parts_list, mix)

    def pair(sv):
        return [(x0, (ul, wl), (sv * ul, sv * wl)) for x0, ul, wl in _kink_lines(stacked, sv)]

    values = np.atleast_1d(_tail(pair, s[-1], ds))
    diag = values[:k]
    tails = np.diag(diag)
    for (i, j), v in zip(pairs, values[k:]):
        tails[i, j] = tails[j, i] = 0.5 * (v - diag[i] - diag[j])
    return body + tails


def elastic_energy_local_many(ds, s, u_hats, w_hats, parts_list, n_modes: int):
    """``elastic_energy_local`` of several fields at once (one vectorised tail)."""
    from .basis import stacked_parts
    from .stiffness import _tail

    s = s[:n_modes]
    bodies = []
    for u_hat, w_hat in zip(u_hats, w_hats):
        u_hat, w_hat = u_hat[:n_modes], w_hat[:n_modes]
        tu, tw = _surface_tractions(s[1:], u_hat[1:], w_hat[1:])
        dens = np.real(np.conj(u_hat[1:]) * tu + np.conj(w_hat[1:]) * tw) / (2.0 * np.pi)
        bodies.append(ds * (0.5 * abs(u_hat[0]) ** 2 / (2.0 * np.pi) + np.sum(dens)))
    stacked = stacked_parts(parts_list)

    def pair(sv):
        return [(x0, (ul, wl), (sv * ul, sv * wl)) for x0, ul, wl in _kink_lines(stacked, sv)]

    tails = np.atleast_1d(_tail(pair, s[-1], ds))
    return np.array(bodies) + tails
