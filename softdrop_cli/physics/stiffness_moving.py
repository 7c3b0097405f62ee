"""O(a) stiffness correction of the travelling droplet ([Eel_moving] with the G~ term, docs/model.md 9).

Nondimensional as ``stiffness`` (lengths / h, stresses / Gbar).  The droplet travels at v along +x
over G(x) = 1 + a g~(x + X); in the droplet's frame the power-law layer answers with the
operator L (symbol g(s)/G = 1 + (-i s tau)^n, tau = v t_v / h, ``layer.complex_modulus``):
the stress is tau = 2 (1 + a g~) L[eps] - p I ([dyn_stress_tensor] with zeta = G(x)(...)).
The position X of the droplet relative to the gradient is held fixed while the state is solved
(the steady travelling state of the frozen profile; X enters only through g~(x + X), which is
what the release rate -v dE/dX differentiates).

O(a) problem.  Expanding, the O(a) field is the travelling uniform layer loaded by the eigenstress
tau* = 2 g~ L[eps0] (trace-free): per wavenumber 2 g eps1^ - p1^ + tau*^ with the top tractions
of the surface tensions.  Dividing by g(s) gives the static eigenstress problem of ``stiffness``
with eigenstress tau*^/g and tensions sigma/g, kappa/g, solved by the same Green's function on
the same z nodes (``stiffness.eigenstress_response`` takes per-s tensions).  tau* is formed in
physical space on a grid twice as dense (no aliasing), as in the static case.

Energies.  [Eel_moving] with G kept whole (the paper's volume form, docs/model.md 7):
    E(a) = 2 ∬ (1 + a g~) eps . S[eps] dx dz,            eps = eps0 + a eps1,
S the storage operator, symbol Re(g/G).  The paper's integrand carries the complex factor
1 + (-i s v t_v)^n; for a uniform layer only its real part survives the s-integral, and with G~
the imaginary (odd) part would pair into the commutator [g~, Im L] -- not a stored energy -- so
we keep the storage symbol (our choice, README).  At a = 0 this is
``energy.travelling_energy_and_drag``'s storage energy and at v = 0 ``stiffness``'s volume form.
Dissipation per unit v, the paper's [Psolid2] convention (the full one is twice it):
    D(a) = 2 ∬ (1 + a g~) eps . Dd[eps] dx dz,           Dd: symbol -s Im(g/G) = s (s tau)^n sin(n pi/2),
a positive operator, which for a uniform layer is all of ∬ tau:eps_dot / (2 v).  With a graded
modulus the whole rate of the frozen travelling state, P(a) = 2 ∬ (1 + a g~) (-d_x eps) . L[eps]
(``frozen_power``), also holds the storage part, 2 ∬ G (-d_x eps) . S[eps] -> ∬ G' |eps|^2 as
v -> 0 (nonzero even for an elastic layer: stored energy carried over the gradient, released, not
dissipated), and the commutator 2 ∬ G' eps . I[eps] of the loss symbol I = i Im(g/G); we exclude
both from the dissipation (our choice, README; the paper keeps only the O(1) dissipation).  The
rate of work of the applied loads equals 2 P(a) in the frozen state (to O(a^2): the forms keep
G whole, the fields are truncated); ``state.evaluate`` reports it less 2 (P - D), which then
equals the full dissipation 2 D: the built-in check (``check``).
Each form is a cubic in a (``MovingStiffnessCorrection``): the a^0 term is the uniform travelling
layer's; the products with g~ are formed in physical space (the a^1 one on the dense grid), the
others by Parseval (one-sided sums over the solved modes, ``stiffness._one_sided``).

Tails beyond the last mode.  The a^0 terms carry the exact analytic tails of ``energy``.  The
O(a^k) ones come from the local modulus: near each contact line the field is the half-space one
with modulus (1 + a g~(x_l)) g(s), so each tail is g~(x_l)^k times an integral of that line's
half-space density (``_line_tails``).  They matter: the drag integrand decays only like
s^(n-2); on a stiff layer with tau s ~ 100 at the cut the a^1 cross terms' tail alone moved D1 by
6 %, and without the a^2, a^3 tails D converged at first order in dx at a = 0.7.  Dropped: the
line-line interference and the O(s^-4) g~' terms that the static solver keeps (in the static
limit they are 1.1e-7 of the energy and 3e-9 of the release rate on the 5 kPa test grid).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import layer
from .loads import ContactLoads
from .stiffness import (DEFAULT_DELTA_SCALE, _CHUNK, _log_increments, _one_sided,
                        _to_x, default_nz, eigenstress_response,
                        layer_strain_at_nodes, seam_window, z_nodes)


@dataclass
class MovingStiffnessCorrection:
    """O(a) correction of one travelling state (per unit a; nondimensional, G h^2 and G h).

    ``u_hat``, ``w_hat``: u1^, w1^ at z = 1 (continuous-transform normalisation, as
    ``state.StateFields.u_hat``); ``log_u``, ``log_w``: increments of the kink coefficients (as
    ``stiffness.StiffnessCorrection``).  ``energy_terms`` (E1, E2, E3) and ``drag_terms``
    (D1, D2, D3): the a^1..a^3 coefficients of E(a) and D(a) (module docstring; the a^0 terms
    are the uniform travelling layer's).  ``work_tail``: the O(a) part of the tail of the rate
    of work of the loads (full convention), per unit a.
    """

    s: np.ndarray
    u_hat: np.ndarray
    w_hat: np.ndarray
    log_u: tuple
    log_w: tuple
    energy_terms: tuple
    drag_terms: tuple
    frozen_power_terms: tuple
    work_tail: float
    nz: int
    delta: float

    def energy(self, a: float, e00: float) -> float:
        """[Eel_moving] with G~: E(a) given the a^0 term ``e00``."""
        e1, e2, e3 = self.energy_terms
        return e00 + a * (e1 + a * (e2 + a * e3))

    def frozen_power_excess(self, a: float) -> float:
        """P(a) - D(a): the frozen state's rate 2 ∬ G (-d_x eps) . L[eps] per unit v beyond the
        dissipation (zero for a uniform layer; module docstring)."""
        (p1, p2, p3), (d1, d2, d3) = self.frozen_power_terms, self.drag_terms
        return a * ((p1 - d1) + a * ((p2 - d2) + a * (p3 - d3)))

    def drag(self, a: float, d00: float) -> float:
        """[Psolid2] / v with G~: D(a) given the a^0 term ``d00``."""
        d1, d2, d3 = self.drag_terms
        return d00 + a * (d1 + a * (d2 + a * d3))


# the quadratic forms 2 ∬ (1 + a g~) P[eps] Q[eps] by their symbols (P, Q)
_FORMS = {"energy": ("eps", "storage"), "dissipation": ("eps", "dissipation"),
          "frozen_power": ("rate", "stress")}


def _symbols(s, modulus, check: bool) -> dict:
    """Fourier symbols at s >= 0: the stress L (g/G), storage Re(g/G), dissipation -s Im(g/G)
    (real and even in s: a positive operator), identity, and (``check``) -d_x."""
    out = {"eps": np.ones(s.size), "stress": modulus, "storage": np.real(modulus),
           "dissipation": -s * np.imag(modulus)}
    if check:
        out["rate"] = -1j * s
    return out


def _pair(f, g, weight, ds) -> float:
    """2 ∬ f g dx dz of two real strain-like fields from their transforms (zz, xz) at the
    nodes, each (modes, nz): Parseval, one-sided."""
    return 2.0 * _one_sided(np.real(f[0] * np.conj(g[0]) + f[1] * np.conj(g[1])) @ weight, ds)


def _graded_product(f_x, g_x, profile, weight, dx) -> float:
    """2 ∬ g~ f g dx dz from physical samples (rows: the nz zz nodes, then the nz xz nodes)."""
    nz = weight.size
    prod = np.einsum("ij,ij,j->i", f_x, g_x, profile, optimize=False)
    return 2.0 * dx * float((prod[:nz] + prod[nz:]) @ weight)


_TAIL_DECADES = 8.0                     # the tails' quadrature runs to 1e8 s0 (as ``energy``)
_TAIL_NODES = np.polynomial.legendre.leggauss(16)


def _line_tails(loads: ContactLoads, s0, sigma, kappa, tau, exponent, moduli=None):
    """Tails of the O(a) terms beyond s0, line by line, from the local modulus.

    Near line l the exact field is the half-space one of the line's loads with the modulus
    mu g(s), mu = 1 + a g~_l: per component c (c = f_l with tension t = kappa; n_l and its
    pressure step P/s with t = sigma) the strain is eps0 phi(mu), phi = (2 g + t s)/(2 mu g + t s),
    and the |eps0|^2 density D_c = c^2 / (pi s |2 g + t s|^2).  The truncated field is
    eps0 (1 + a g~_l phi'), phi' = -2 g/(2 g + t s), so with G kept whole the density of
    2 ∬ (1 + a g~) eps . M[eps] is D_c M (1 + a g~_l)|1 + a g~_l phi'|^2, whose a^k coefficients
    are g~_l^k times
        k = 1: 1 (the graded product, ``direct``) + 2 Re phi' (the cross terms, ``cross``),
        k = 2: 2 Re phi' + |phi'|^2,      k = 3: |phi'|^2.
    Returns, per line, a dict of {direct, cross, a2, a3} -> (storage, drag) integrals over
    (s0, inf): composite Gauss-Legendre in log s up to 1e8 s0 and the power-law far field beyond
    for ``direct`` (the others decay one power faster; their far field is dropped).
    Non-oscillating parts only (the line-line interference averages out) and no trapezoid end
    term: both are below the Richardson estimate of the solver.
    With ``moduli`` = (mu_l, mu_r) (the full model) each line also gets ``all``, the integral of
    D_c M (mu |phi(mu)|^2 - 1) (everything beyond the uniform layer, all orders), and ``full``,
    that less the direct term (mu - 1) D_c M, i.e. all but what the dense grid carries.
    """
    panels = 12
    x, w = _TAIL_NODES
    edges = np.linspace(np.log(s0), np.log(s0) + _TAIL_DECADES * np.log(10.0), panels + 1)
    half = 0.5 * (edges[1:] - edges[:-1])
    t = (0.5 * (edges[1:] + edges[:-1])[:, None] + half[:, None] * x[None, :]).ravel()
    wt = (half[:, None] * w[None, :]).ravel()
    s = np.exp(t)
    g = layer.complex_modulus(s, tau, exponent)
    weights = (np.real(g), -s * np.imag(g))                  # storage, dissipation symbols
    s_far = s0 * 10.0 ** _TAIL_DECADES
    jac = wt * s
    out = []
    for li, (f, nrm) in enumerate(((loads.f_left, loads.n_left), (loads.f_right, loads.n_right))):
        amp_t, amp_n = f * f, nrm * nrm + 0.5 * loads.pressure**2 / (s * s)
        dens = {"direct": 0.0, "cross": 0.0, "a2": 0.0, "a3": 0.0}
        if moduli is not None:
            dens.update({"all": 0.0, "full": 0.0})
        for amp, ten in ((amp_t, kappa), (amp_n, sigma)):
            den = 2.0 * g + ten * s
            d0 = amp / (np.abs(den) ** 2 * np.pi * s)
            dphi = -2.0 * g / den
            re2, sq = 2.0 * np.real(dphi), np.abs(dphi) ** 2
            dens["direct"] = dens["direct"] + d0
            dens["cross"] = dens["cross"] + d0 * re2
            dens["a2"] = dens["a2"] + d0 * (re2 + sq)
            dens["a3"] = dens["a3"] + d0 * sq
            if moduli is not None:
                mu = moduli[li]
                phi = den / (2.0 * mu * g + ten * s)
                rest = mu * np.abs(phi) ** 2 - 1.0
                dens["all"] = dens["all"] + d0 * rest
                dens["full"] = dens["full"] + d0 * (rest - (mu - 1.0))
        far = (f * f / kappa**2 + nrm * nrm / sigma**2) / np.pi * tau**exponent
        far = (far * np.cos(0.5 * np.pi * exponent) * s_far ** (exponent - 2.0) / (2.0 - exponent),
               far * np.sin(0.5 * np.pi * exponent) * s_far ** (exponent - 1.0) / (1.0 - exponent))
        line = {key: tuple(float(np.sum(jac * wm * d)) for wm in weights) for key, d in dens.items()}
        line["direct"] = tuple(v + fp for v, fp in zip(line["direct"], far))
        if moduli is not None:        # (mu - 1) times the direct term's power-law far field
            line["all"] = tuple(v + (moduli[li] - 1.0) * fp for v, fp in zip(line["all"], far))
        out.append(line)
    return out


# the rest of the series beyond first order is solved on the grid with 1/MOVING_COARSENING of the
# points (same domain, so the same wavenumbers up to its Nyquist), as in ``full_modulus``.  On the
# travelling layer the rest is less smooth than at rest (the local half-space's modulus mu g(s)
# grows with s): at 60 / 90 % on 5 kPa, tau = 1e-3, 2^12 points, the drag moved by 2.7e-5 / 6e-5
# with 2 against the uncoarsened solve, by 1.3e-4 / 2.9e-4 with 4, for 0.9x / 0.65x the time
MOVING_COARSENING = 2


@dataclass
class _Remainder:
    """The all-orders rest d2 = eps - eps0 - a eps1 on the first ``kc`` modes: strains at the
    z nodes (kc, nz) and the surface displacement it carries; GMRES ``iterations``."""

    kc: int
    ezz: np.ndarray
    exz: np.ndarray
    u: np.ndarray
    w: np.ndarray
    iterations: int
    residual: float


def _full_remainder(x, dx, s, mod, e1zz, e1xz, g_of, a, sigma, kappa, nodes, fft_factory,
                    tol, warm, max_iter, coarsening=MOVING_COARSENING) -> _Remainder:
    """Solve the full moving modulus problem beyond first order (docs/method.md 14.2).

    With tau = 2 (1 + a g~) L[eps] - p I, L the travelling-wave operator (symbol g(s)/G), the
    strain beyond the uniform layer's, d = eps - eps0, solves d = E_g[2 a g~ L[eps0 + d]] with
    E_g the travelling uniform layer's strain response to an eigenstress (per wavenumber: the
    static response to tau*^/g with the tensions sigma/g, kappa/g, ``eigenstress_response``).
    E_g[2 a g~ L[eps0]] = a eps1 is the first-order field, so d2 = d - a eps1 solves

        d2 - E_g[2 a g~ L[d2]] = E_g[2 a g~ L[a eps1]].

    The rest of the series is smooth: it is solved on the first kc = (modes)/``coarsening``
    modes (the grid with 1/``coarsening`` of the points, same domain), with the products
    g~ L[.] formed in physical space on a grid twice as dense as that one (no aliasing), the
    right-hand side's too (for ``coarsening`` = 2 that is the solution grid: the modes of
    eps1 above kc alias into it at the level of g~'s high modes).  ``g_of``: the seam-windowed
    profile g~(x).  GMRES on the real-packed node transforms (the map is real-linear),
    warm-started from ``warm``.
    """
    from ..numerics.krylov import KrylovNotConverged, gmres
    from .full_modulus import _Packing
    from .stiffness import SweepOperator

    n = x.size
    nk = s.size
    kk = nk - 1
    kc = max(2, kk // coarsening)
    nz = nodes.nz
    ds = s[1]
    # the products g~ L[.] on the grid twice as dense as the coarse one
    n_c = n // coarsening
    n_p = 2 * n_c
    dx_p = dx * n / n_p
    x_p = dx_p * (np.arange(n_p) - n_p // 2)
    fft_p = fft_factory(n_p)
    g_p = g_of(x_p)
    nk_p = n_p // 2 + 1
    sign_p = (-1.0) ** np.arange(kc)
    # right-hand side: 2 a^2 g~ L[eps1] there, its first kc modes, then E_g
    spec = np.zeros((2 * nz, nk_p), dtype=complex)
    kp = min(kk, nk_p - 1)
    spec[:nz, :kp] = (mod[:kp, None] * e1zz[:kp]).T
    spec[nz:, :kp] = (mod[:kp, None] * e1xz[:kp]).T
    prod = _to_x(spec, fft_p.inverse, dx_p) * g_p
    tau1 = fft_p.forward(prod)[:, :kc] * (sign_p * (2.0 * a * a * dx_p))
    gm = mod[:kc]
    key = ("sweeps", kc, nz, nodes.delta, ds)
    if warm is not None and warm.get("sweep_key") == key:
        sweeps = warm["sweeps"]
    else:
        sweeps = SweepOperator(s[1:kc], nodes)
        if warm is not None:
            warm.update(sweep_key=key, sweeps=sweeps)

    def response(t_zz, t_xz, interior=True):
        return eigenstress_response(s[:kc], t_xz / gm[:, None], t_zz / gm[:, None], nodes,
                                    sigma / gm, kappa / gm, interior, sweeps)

    # the operator's products: d2 (kc modes) -> L -> x on the product grid -> times g~
    # there -> back, 2 a times its first kc modes
    def forcing(dzz, dxz):
        spec = np.zeros((2 * nz, nk_p), dtype=complex)
        spec[:nz, :kc] = (gm[:, None] * dzz).T
        spec[nz:, :kc] = (gm[:, None] * dxz).T
        phys = _to_x(spec, fft_p.inverse, dx_p) * g_p
        t = fft_p.forward(phys)[:, :kc] * (sign_p * (2.0 * a * dx_p))
        return t[:nz].T, t[nz:].T

    pack = _Packing(kc, nz)
    r0 = response(tau1[:nz].T, tau1[nz:].T)
    rhs = pack.pack(r0.e_zz, r0.e_xz)

    def apply(v):
        dzz, dxz = pack.unpack(v)
        res = response(*forcing(dzz, dxz))
        return v - pack.pack(res.e_zz, res.e_xz)

    x0 = warm.get("d2") if warm is not None and warm.get("d2_size") == pack.size else None
    sol = gmres(apply, rhs, x0, rtol=tol, max_iter=max_iter, restart=40)
    if not sol.converged:
        raise KrylovNotConverged(f"GMRES for the moving graded modulus did not converge "
                                 f"({sol.iterations} iterations, residual {sol.residual:.2e} "
                                 f"against {tol:.1e})")
    if warm is not None:
        warm.update(d2=sol.x, d2_size=pack.size)
    dzz, dxz = pack.unpack(sol.x)
    # the surface displacement of d2: the response to 2 a g~ L[a eps1 + d2]
    fzz, fxz = forcing(dzz, dxz)
    surf = response(tau1[:nz].T + fzz, tau1[nz:].T + fxz, interior=False)
    return _Remainder(kc, dzz, dxz, surf.u_hat, surf.w_hat, sol.iterations, sol.residual)


def moving_stiffness_first_order(x, dx, s, loads0: ContactLoads, nd, profile, rheology, *,
                                 fft_factory, nz: int | None = None,
                                 delta_scale: float = DEFAULT_DELTA_SCALE,
                                 pad: int = 2, check: bool = False,
                                 full_amplitude: float | None = None, tol: float = 1e-10,
                                 warm: dict | None = None, max_iter: int = 400,
                                 galerkin: bool = False) -> MovingStiffnessCorrection:
    """O(a) correction for G = 1 + a g~(x) under the load travelling at tau = v t_v / h.

    Arguments as ``stiffness.stiffness_first_order`` (``profile`` must be a callable g~(x),
    already shifted by X), plus ``rheology`` (``state.Rheology``: tau, exponent).  ``check``
    also computes P(a) (``frozen_power_terms``) for the work-rate check; about a quarter more.

    ``full_amplitude`` = a: the full moving model instead (all orders in a, docs/model.md 9.1):
    the strain eps = eps0 + a eps1 + d2 with d2 the rest of the series, solved by GMRES (to the
    relative residual ``tol``; ``warm`` a dict carrying the previous solution and the sweep
    operator between calls on the same grid) on the grid with 1/MODULUS_COARSENING of the
    modes (``_full_remainder``).  The returned correction is then "per unit a" in the sense
    that eps0 + a eps1_eff is the whole field, eps1_eff = eps1 + d2/a, and its cubic forms are
    exact at that a; the tails beyond the last mode are those of the local half-spaces with
    the modulus (1 + a g~(x_l)) g(s), to all orders.

    ``galerkin``: the discrete power balance (docs/method.md 14.2), a verification mode. The
    field is kept to the solved modes everywhere (eps0 included), every product is formed on
    the dense grid with the same samples of g~, the rest of the series is solved on all the
    modes, and no tails are added: the forms are then the exact quadratic forms of the
    Galerkin system on the solved modes, so the loads' work rate on the same modes equals
    2 P(a) to the Krylov residual for the full model (and to O(a^2) for first order).
    """
    x = np.asarray(x, dtype=float)
    s = np.asarray(s, dtype=float)
    n, nk = x.size, s.size
    if nk != n // 2 + 1:
        raise ValueError("s must hold the n/2 + 1 rfft wavenumbers of the grid")
    sigma, kappa = nd.sigma, nd.kappa
    tau, expo = rheology.tau, rheology.exponent
    half = 0.5 * n * dx
    taper = min(2.0, 0.1 * half, 0.5 * (half - loads0.half_width))
    def g_of(xx):
        return np.asarray(profile(xx), dtype=float) * seam_window(xx, half, taper)

    g = g_of(x)
    ds = s[1]
    kk = nk - 1                                   # modes 0..kk-1 solved
    r = loads0.half_width
    jl, jr = int(round((-r - x[0]) / dx)), int(round((r - x[0]) / dx))
    g_lines = (float(g[jl]), float(g[jr]))
    if nz is None:
        nz = default_nz(s[-1], delta_scale)
    nodes = z_nodes(int(nz), float(delta_scale / s[-1]))
    wz = nodes.weight

    # O(1) strains at the nodes on the dense grid and the fields the products need, by symbol:
    # eps0, L[eps0] (stress / 2, complex g), S[eps0] (storage, Re g), Dd[eps0] (dissipation,
    # -s Im g) and, for the work-rate check, -d_x eps0
    n_f, dx_f = pad * n, dx / pad
    nk_f = n_f // 2 + 1
    s_f = ds * np.arange(nk_f)
    fft_f = fft_factory(n_f)
    x_f = dx_f * (np.arange(n_f) - n_f // 2)
    g_f = g_of(x_f)
    mod_f = layer.complex_modulus(s_f, tau, expo)
    t_hat_f, n_hat_f = loads0.transforms(s_f)
    e0_f = layer_strain_at_nodes(s_f, t_hat_f / mod_f, n_hat_f / mod_f, sigma / mod_f,
                                 kappa / mod_f, nodes)
    if galerkin:                                   # the field on the solved modes only
        e0_f = tuple(np.concatenate([e[:kk], np.zeros_like(e[kk:])]) for e in e0_f)
    symbols_f = _symbols(s_f, mod_f, check)
    phase = (-1.0) ** np.arange(nk_f) * dx_f

    def physical(symbol):
        spec = np.concatenate([(symbol[:, None] * e0_f[0]).T, (symbol[:, None] * e0_f[1]).T])
        spec[:, -1] = 0.0                          # Nyquist: real part ambiguous, dropped
        return _to_x(spec, fft_f.inverse, dx_f)    # (2 nz, n_f)

    def graded_transform(field_x):
        """F[g~ f] at the solution grid's solved modes, as (zz, xz), each (kk, nz)."""
        out = fft_f.forward(field_x * g_f) * phase
        return out[:nz, :kk].T.copy(), out[nz:, :kk].T.copy()

    fields = {key: physical(sym) for key, sym in symbols_f.items()}
    direct = {key: _graded_product(fields[p], fields[q], g_f, wz, dx_f)
                 for key, (p, q) in _FORMS.items() if p in fields and q in fields}
    g_hat = {key: graded_transform(f) for key, f in fields.items()}
    del fields
    e0 = (e0_f[0][:kk], e0_f[1][:kk])
    del e0_f

    # the O(a) problem: eigenstress tau* = 2 g~ L[eps0], divided by g(s) with the tensions
    mod = layer.complex_modulus(s, tau, expo)
    t_zz, t_xz = 2.0 * g_hat["stress"][0], 2.0 * g_hat["stress"][1]
    u1 = np.zeros(nk, dtype=complex)
    w1 = np.zeros(nk, dtype=complex)
    e1zz = np.zeros((nk, nodes.nz), dtype=complex)
    e1xz = np.zeros((nk, nodes.nz), dtype=complex)
    for lo in range(0, kk, _CHUNK):
        sl = slice(lo, min(kk, lo + _CHUNK))
        gm = mod[sl]
        res = eigenstress_response(s[sl], t_xz[sl] / gm[:, None], t_zz[sl] / gm[:, None], nodes,
                                   sigma / gm, kappa / gm, True)
        u1[sl], w1[sl] = res.u_hat, res.w_hat
        e1zz[sl], e1xz[sl] = res.e_zz, res.e_xz
    # the Nyquist entry stays 0 (unsolved): the work-rate tail below starts at s[kk - 1]

    fft_n = fft_factory(n)
    if full_amplitude is not None:
        a = float(full_amplitude)
        if 1.0 - abs(a) * np.max(np.abs(g)) <= 0.0:
            raise RuntimeError("the shear modulus must stay positive: |a| max|g~| < mean")
        rem = _full_remainder(x, dx, s, mod, e1zz, e1xz, g_of, a, sigma, kappa, nodes,
                              fft_factory, tol, warm, max_iter,
                              coarsening=1 if galerkin else MOVING_COARSENING)
        kc = rem.kc
        u1[:kc] += rem.u / a
        w1[:kc] += rem.w / a
        e1zz[:kc] += rem.ezz / a
        e1xz[:kc] += rem.exz / a

    # the a^1..a^3 coefficients of each form 2 ∬ (1 + a g~) P[eps] Q[eps]
    symbols = {key: sym[:, None] for key, sym in _symbols(s[:kk], mod[:kk], check).items()}
    e1 = (e1zz[:kk], e1xz[:kk])
    p0 = {key: (sym * e0[0], sym * e0[1]) for key, sym in symbols.items()}
    p1 = {key: (sym * e1[0], sym * e1[1]) for key, sym in symbols.items()}

    # the a^3 products on the solution grid (aliased at the level of g~'s high modes), or
    # for ``galerkin`` on the dense one
    fft_3, dx_3, nk_3, g_3 = (fft_f, dx_f, nk_f, g_f) if galerkin else (fft_n, dx, nk, g)

    def physical1(key):
        """M[eps1] in x from its solved modes (``p1``); the Nyquist entry stays 0."""
        spec = np.zeros((2 * nodes.nz, nk_3), dtype=complex)
        spec[:nodes.nz, :kk], spec[nodes.nz:, :kk] = p1[key][0].T, p1[key][1].T
        return _to_x(spec, fft_3.inverse, dx_3)

    s_cut = s[kk - 1] + 0.5 * ds                   # after the last solved mode
    mus = None if full_amplitude is None else tuple(1.0 + full_amplitude * gl for gl in g_lines)
    fine = _line_tails(loads0, s_f[-2] + 0.5 * ds, sigma, kappa, tau, expo)
    coarse = _line_tails(loads0, s_cut, sigma, kappa, tau, expo, mus)
    tail = {}                                     # (a^1, a^2, a^3) tails per form
    for key, j in (("energy", 0), ("dissipation", 1)):
        tail[key] = (sum(gl * (f["direct"][j] + c["cross"][j])
                         for gl, f, c in zip(g_lines, fine, coarse)),
                     sum(gl**2 * c["a2"][j] for gl, c in zip(g_lines, coarse)),
                     sum(gl**3 * c["a3"][j] for gl, c in zip(g_lines, coarse)))
    if full_amplitude is not None:
        # all orders: sum_l of g~_l (direct, from the dense grid's cut) + the rest of
        # mu |phi(mu)|^2 - 1 beyond the solution grid's cut, per unit a (module docstring)
        for key, j in (("energy", 0), ("dissipation", 1)):
            tail[key] = (sum(gl * f["direct"][j] + c["full"][j] / a
                             for gl, f, c in zip(g_lines, fine, coarse)), 0.0, 0.0)
        work_tail = 2.0 * sum(c["all"][1] for c in coarse) / a
    else:
        # the loads' work rate is linear in the field: its O(a) tail is the a^1 one of the
        # full dissipation (the truncated field's work, 2 (direct + cross))
        work_tail = 2.0 * sum(gl * (c["direct"][1] + c["cross"][1])
                              for gl, c in zip(g_lines, coarse))
    tail["frozen_power"] = tail["dissipation"]      # the same leading tails (module docstring)
    if galerkin:
        tail = {key: (0.0, 0.0, 0.0) for key in tail}
        work_tail = 0.0
    coef1 = {}
    phys1 = {}
    for key, (p, q) in _FORMS.items():
        if key not in direct:
            continue
        c1 = (direct[key] + tail[key][0] + _pair(p0[p], p1[q], wz, ds)
              + _pair(p1[p], p0[q], wz, ds))
        c2 = (_pair(p1[p], p1[q], wz, ds) + _pair(g_hat[p], p1[q], wz, ds)
              + _pair(g_hat[q], p1[p], wz, ds) + tail[key][1])
        for k in (p, q):
            if k not in phys1:
                phys1[k] = physical1(k)
        c3 = _graded_product(phys1[p], phys1[q], g_3, wz, dx_3) + tail[key][2]
        coef1[key] = (c1, c2, c3)
    nan3 = (np.nan,) * 3
    log_u, log_w = _log_increments(loads0, *g_lines, sigma, kappa)
    return MovingStiffnessCorrection(s, u1, w1, log_u, log_w, coef1["energy"],
                                     coef1["dissipation"], coef1.get("frozen_power", nan3),
                                     work_tail, nodes.nz, nodes.delta)


__all__ = ["MovingStiffnessCorrection", "moving_stiffness_first_order"]
