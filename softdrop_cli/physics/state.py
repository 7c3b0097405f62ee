"""One droplet state (theta_l, theta_r): fields and energies on one grid.

This is the innermost evaluation, ``E_total(theta_l, theta_r)``, of [Edef].  Everything is
nondimensional (lengths / h, stresses / G, energies / (G h^2)); ``statics`` converts.

Discretisation (docs/model.md 4, 6): a periodic domain of width X = n dx with the contact lines
x = -R, +R on the grid nodes n/2 - m, n/2 + m (dx = R/m, so the grid follows R as the angles
change); wavenumbers s_k = 2 pi k / X, k = 0..n/2.  The fields are the analytic kink functions of
``surface`` plus a spectrally summed smooth remainder.  A graded surface energy adds the O(a)
loads of ``perturbation`` (only when a != 0).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from . import energy, layer
from .full_modulus import (MODULUS_COARSENING, ModulusCorrection, elastic_energy_modulus,
                           full_modulus_correction)
from .full_tension import elastic_energy_local, seam_tapered_profile, solve_full_tension
from .geometry import droplet_arc
from .loads import ContactLoads
from .perturbation import graded_tension_loads
from .stiffness import stiffness_first_order
from .stiffness_moving import moving_stiffness_first_order
from .surface import SingularParts
from .work import box_integral, deformed_liquid_arc, work_of_loads


@dataclass(frozen=True)
class Nondim:
    """The scene in layer units: sigma = Upsilon/(G h), gamma/(G h), A/h^2, k^2."""

    sigma: float
    k2: float
    gamma: float
    area: float

    @property
    def kappa(self) -> float:
        return self.k2 * self.sigma


@dataclass(frozen=True)
class GradedTension:
    """Upsilon(x) = sigma + amplitude g~(x) (nondimensional amplitude, in G h); ``profile(x)``
    returns g~ at positions x (in h), ``slope(x)`` its derivative g~'.  ``model``:
    "first_order" (the paper's O(a) expansion, ``perturbation``) or "full" (all orders,
    ``full_tension``)."""

    amplitude: float
    profile: object
    model: str = "first_order"
    slope: object = None


@dataclass(frozen=True)
class GradedModulus:
    """G(x) = G (1 + amplitude g~(x)) (nondimensional amplitude, in units of the mean G);
    ``profile(x)`` returns g~ at positions x (in h), ``slope(x)`` its derivative.  ``model``:
    "first_order" (``stiffness``) or "full" (all orders)."""

    amplitude: float
    profile: object
    model: str = "first_order"
    slope: object = None


@dataclass(frozen=True)
class Rheology:
    """Travelling droplet on a power-law viscoelastic layer (docs/model.md 9): tau = v t_v / h with
    v > 0 the speed along +x, n the exponent of g = G (1 + (i omega t_v)^n)."""

    tau: float
    exponent: float


@dataclass(frozen=True)
class Grid:
    """n points, m grid steps per contact half-width R (dx = R/m)."""

    n: int
    m: int

    def coarsened(self) -> "Grid":
        return Grid(self.n // 2, self.m // 2)


@dataclass
class StateFields:
    """Energies and surface fields of one state on one grid (nondimensional)."""

    theta_left: float
    theta_right: float
    loads: ContactLoads
    arc_length: float
    grid: Grid
    dx: float
    x: np.ndarray
    u: np.ndarray
    w: np.ndarray
    u_x: np.ndarray
    w_x: np.ndarray
    energy_elastic: float
    energy_elastic_volume: float
    energy_solid: float
    energy_liquid: float
    edge_amplitude: float
    s: np.ndarray | None = None          # wavenumbers and the surface displacement transforms
    u_hat: np.ndarray | None = None      # (continuous-transform normalisation)
    w_hat: np.ndarray | None = None
    drag_paper: float = 0.0              # travelling load: [Psolid2] / (v G h), see ``evaluate``
    drag_work: float = 0.0               # rate of work of the applied loads / (v G h)
    energy_elastic_boundary: float = float("nan")   # Clapeyron form (differs at O(a^2) when
                                                    # the modulus is graded: truncation indicator)
    work_of_loads: float = float("nan")  # W, the droplet's loads times the displacement (``work``)
    energy_liquid_deformed: float = float("nan")   # gamma L_def, the arc on the deformed surface

    def functional(self, name: str = "paper") -> float:
        """The minimised functional (docs/model.md 7.1): "paper" E_total [Edef],
        "free_energy" F = E_total - W, "deformed_arc" E_el + E_solid + gamma L_def."""
        if name == "paper":
            return self.energy_total
        if name == "free_energy":
            return self.energy_total - self.work_of_loads
        if name == "deformed_arc":
            return self.energy_elastic + self.energy_solid + self.energy_liquid_deformed
        raise ValueError(f"energy functional {name!r}: allowed paper, free_energy, deformed_arc")

    @property
    def energy_total(self) -> float:
        return self.energy_elastic + self.energy_solid + self.energy_liquid

    @property
    def line_nodes(self):
        return (self.grid.n // 2 - self.grid.m, self.grid.n // 2 + self.grid.m)


def contact_tensions(nd: Nondim, graded, half_width: float):
    """The surface tensions (sigma(-R), sigma(+R)) the contact lines see at half-width R: the
    mean sigma unless the surface energy is graded (full model)."""
    if isinstance(graded, GradedTension) and graded.amplitude != 0.0:
        g = graded.profile(np.array([-half_width, half_width]))
        return tuple(float(nd.sigma + graded.amplitude * v) for v in g)
    return (nd.sigma, nd.sigma)


def kink_widths(nd: Nondim, domain_half_width: float, half_width: float):
    """Kink regularisation p (normal, tangential): at least q = 2/tension (so the remainder is
    smooth on the inner scale), at least 2/h (so the kink functions are compact on the layer
    scale: a p that moved with the domain would make the discretisation error depend on the
    domain width), and large enough that e^{-p (X/2 - R)} < 1e-20 at the domain edge."""
    p_min = max(2.0, 46.0 / (domain_half_width - half_width))
    return max(2.0 / nd.sigma, p_min), max(2.0 / nd.kappa, p_min)


def evaluate(nd: Nondim, theta_left: float, theta_right: float, grid: Grid, fft_factory,
             volume: bool = False, fields: bool = True,
             graded: GradedTension | GradedModulus | None = None,
             rheology: Rheology | None = None, shift: float = 0.0,
             work_check: bool = True, kink_tension: float | None = None,
             warm: dict | None = None, solver_tol: float = 1e-13) -> StateFields:
    """Fields and energies of one state; ``fft_factory(n)`` returns a ``RealFFT``.

    With ``rheology`` the load travels at speed v along +x over a viscoelastic layer: the layer
    response uses g(s)/G = 1 + (-i s tau)^n ([uwhat_moving]); ``energy_elastic`` is then the
    paper's dynamic elastic energy [Eel_moving], ∫ Re(g/G) D ds with D the |eps|^2 density of the
    volume form, and ``drag_paper`` = ∫ s (s tau)^n sin(n pi/2) D ds is [Psolid2] divided by
    v G h (the full dissipation ∬ tau:eps_dot is twice it); ``drag_work`` is the rate of work of
    the applied loads, -(1/pi) ∫ s Im(T^ conj u^ + N^ conj w^) ds, divided by v G h.
    ``shift`` X moves the droplet relative to the gradient profile: g~(x + X).
    A graded surface energy with ``model = "full"`` is solved at all orders (``full_tension``;
    GMRES to the relative residual ``solver_tol``, warm-started from and saving into ``warm``),
    with ``rheology`` on the travelling layer: [Eel_moving], [Psolid2] and the work rate of the
    loads (the applied ones and the graded part of the tension terms) from the whole surface
    field (``energy.travelling_energy_local``);
    ``kink_tension`` is the smallest tension the kink widths are set from (default sigma).
    On a stiffness
    gradient ``drag_work`` costs a quarter more and is computed only with ``work_check`` (nan
    otherwise).

    A graded modulus (``GradedModulus``) adds the O(a) eigenstress correction of ``stiffness``;
    ``energy_elastic`` is then the paper's volume form with G kept whole (docs/model.md 7) and
    ``energy_elastic_boundary`` the Clapeyron form, which differs at O(a^2).  With ``rheology``
    as well the correction is ``stiffness_moving``'s: [Eel_moving] and [Psolid2] with G~ kept
    (the energy then depends on ``shift``, which is what drives the droplet); with
    ``model = "full"`` at all orders in a (the rest of the series by GMRES to ``solver_tol``,
    warm-started through ``warm``).
    """
    arc = droplet_arc(theta_left, theta_right, nd.area, nd.gamma)
    n, m = grid.n, grid.m
    dx = arc.half_width / m
    # the contact lines must be exactly on the nodes -m, +m (x_j = j dx): use R = m dx, which
    # differs from the arc's R by at most an ulp
    r = m * dx
    loads = ContactLoads.from_angles(theta_left, theta_right, nd.gamma, arc.pressure, r)
    droplet_loads = loads            # the droplet's own loads (W); a graded tension adds to loads
    big_x = n * dx
    ds = 2.0 * np.pi / big_x
    nk = n // 2 + 1
    s = ds * np.arange(nk)
    x = dx * (np.arange(n) - n // 2)
    fft = fft_factory(n)
    phase = (-1.0) ** np.arange(nk) / dx          # x_0 = -X/2, and f(x_j) = inverse(f^ / dx)
    p_n, p_t = kink_widths(nd if kink_tension is None else replace(nd, sigma=kink_tension),
                           0.5 * big_x, r)
    modulus = 1.0 if rheology is None else layer.complex_modulus(s, rheology.tau, rheology.exponent)
    t_hat, n_hat = loads.transforms(s)
    u_hat, w_hat = layer.surface_response(s, t_hat, n_hat, nd.sigma, nd.kappa, modulus)
    parts = SingularParts.from_loads(loads, nd.sigma, nd.kappa, p_n, p_t)

    weights = nd.sigma
    cache: dict = {}                 # kink shapes shared by the O(1) and the corrected fields
    stiff = moving = full = None
    if isinstance(graded, GradedModulus) and graded.amplitude != 0.0 and rheology is not None:
        a = graded.amplitude
        profile = graded.profile
        # first order, or (model "full") all orders: the rest of the series by GMRES
        moving = moving_stiffness_first_order(
            x, dx, s, loads, nd, lambda xx: profile(xx + shift), rheology,
            fft_factory=fft_factory, check=work_check,
            full_amplitude=a if graded.model == "full" else None, tol=solver_tol, warm=warm)
        u_hat = u_hat + a * moving.u_hat
        w_hat = w_hat + a * moving.w_hat
        parts = SingularParts.from_loads(loads, nd.sigma, nd.kappa, p_n, p_t,
                                         extra_log_w=tuple(a * b for b in moving.log_w),
                                         extra_log_u=tuple(a * b for b in moving.log_u))
    elif isinstance(graded, GradedModulus) and graded.amplitude != 0.0 and graded.model == "full":
        a = graded.amplitude
        profile = graded.profile
        shifted = (lambda xx: profile(xx + shift))
        # first order on this grid (surface fields only) ...
        stiff = stiffness_first_order(x, dx, s, loads, nd, shifted, fft.forward, fft.inverse,
                                      interior=False, fft_factory=fft_factory, energies=False)
        u_hat = u_hat + a * stiff.u_hat
        w_hat = w_hat + a * stiff.w_hat
        # ... plus the rest of the series, smooth, on the grid with 1/MODULUS_COARSENING of the
        # points (same domain, same wavenumbers)
        n_c = n // MODULUS_COARSENING
        dx_c = MODULUS_COARSENING * dx
        x_c = dx_c * (np.arange(n_c) - n_c // 2)
        corr = full_modulus_correction(x_c, dx_c, s[: n_c // 2 + 1], loads, nd.sigma, nd.k2,
                                       shifted, a, fft_factory, tol=solver_tol, warm=warm)
        kc = corr.delta_u.size
        u_hat = u_hat.copy()
        w_hat = w_hat.copy()
        u_hat[:kc] += corr.delta_u
        w_hat[:kc] += corr.delta_w
        moduli = tuple(float(1.0 + a * v) for v in shifted(np.array([-r, r])))
        parts = SingularParts.from_local_tensions(loads, (nd.sigma, nd.sigma), nd.k2, p_n, p_t,
                                                  moduli)
        full = corr
    elif isinstance(graded, GradedModulus) and graded.amplitude != 0.0:
        a = graded.amplitude
        profile = graded.profile
        stiff = stiffness_first_order(x, dx, s, loads, nd, lambda xx: profile(xx + shift),
                                      fft.forward, fft.inverse, interior=True,
                                      fft_factory=fft_factory)
        u_hat = u_hat + a * stiff.u_hat
        w_hat = w_hat + a * stiff.w_hat
        parts = SingularParts.from_loads(loads, nd.sigma, nd.kappa, p_n, p_t,
                                         extra_log_w=tuple(a * b for b in stiff.log_w),
                                         extra_log_u=tuple(a * b for b in stiff.log_u))
    elif isinstance(graded, GradedTension) and graded.amplitude != 0.0 and graded.model == "full":
        # all orders in a; with ``rheology`` on the travelling layer (the bare stiffness scaled
        # by g(s)/G per mode, Upsilon(x) unchanged in the surface conditions)
        a = graded.amplitude
        g = seam_tapered_profile(lambda xx: graded.profile(xx + shift), x, 0.5 * big_x, r)
        g_lr = graded.profile(np.array([-r, r]) + shift)
        full = solve_full_tension(x, dx, s, loads, nd.sigma, nd.k2, g, g_lr, a, p_n, p_t, fft,
                                  tol=solver_tol, cache=cache, warm=warm, modulus=modulus)
        parts = full.parts
        k_u, k_w = parts.spectra(s)
        u_hat, w_hat = k_u + full.rem_u, k_w + full.rem_w
        weights = nd.sigma + a * g
    elif graded is not None and graded.amplitude != 0.0:
        a = graded.amplitude
        k_u, k_w = parts.spectra(s)
        curv = np.stack([-(s * s) * (u_hat - k_u), -(s * s) * (w_hat - k_w)]) * phase
        curv[:, -1] = 0.0
        curv_u, curv_w = fft.inverse(curv)
        g = graded.profile(x + shift)
        g_lr = graded.profile(np.array([-r, r]) + shift)
        first = graded_tension_loads(x, dx, s, loads, parts, curv_u, curv_w, g, g_lr[0], g_lr[1],
                                     nd.sigma, nd.k2, fft.forward, cache)
        loads = loads + first.loads.scaled(a)
        t_hat, n_hat = loads.transforms(s)
        t_hat = t_hat + a * first.t_extra
        n_hat = n_hat + a * first.n_extra
        u_hat, w_hat = layer.surface_response(s, t_hat, n_hat, nd.sigma, nd.kappa, modulus)
        parts = SingularParts.from_loads(loads, nd.sigma, nd.kappa, p_n, p_t,
                                         extra_log_w=tuple(a * b for b in first.log_w),
                                         extra_log_u=tuple(a * b for b in first.log_u))
        weights = nd.sigma + a * g

    drag_paper = drag_work = 0.0
    e_boundary = np.nan
    if isinstance(full, ModulusCorrection):
        e_el = elastic_energy_modulus(ds, s, t_hat, n_hat, u_hat, w_hat, nd.sigma, nd.kappa,
                                      parts, moduli, nk - 1)
        e_vol = e_boundary = e_el
    elif full is not None and rheology is not None:
        tensions = (nd.sigma + graded.amplitude * g_lr[0], nd.sigma + graded.amplitude * g_lr[1])
        e_el, drag_paper, drag_work = energy.travelling_energy_local(
            s, u_hat, w_hat, modulus, t_hat, n_hat, graded.amplitude * full.p_u,
            graded.amplitude * full.p_w, loads, tensions, nd.k2, rheology.tau, rheology.exponent,
            nk - 1)
        e_vol = e_boundary = e_el
    elif full is not None:
        e_el = elastic_energy_local(ds, s, u_hat, w_hat, parts, nk - 1)
        e_vol = e_el
        e_boundary = e_el
    elif stiff is not None:
        e_el = stiff.energy(graded.amplitude)
        e_vol = e_el
        e_boundary = stiff.energy_clapeyron(graded.amplitude)
    elif rheology is None:
        e_el = energy.elastic_energy_boundary(ds, s, t_hat, n_hat, u_hat, w_hat,
                                              nd.sigma, nd.kappa, loads, nk)
        e_vol = np.nan
        if volume:
            a_, b_, c_, d_ = layer.interior_coefficients(s[1:], t_hat[1:], n_hat[1:], nd.sigma, nd.kappa)
            dens = layer.volume_energy_density(s[1:], a_, b_, c_, d_)
            e_vol = energy.elastic_energy_volume(ds, s, dens, t_hat[0], loads, nd.sigma, nd.kappa, nk)
    else:
        e_el, drag_paper, drag_work = energy.travelling_energy_and_drag(
            s, t_hat, n_hat, u_hat, w_hat, modulus, loads, nd.sigma, nd.kappa, rheology.tau,
            rheology.exponent)
        if moving is not None:          # the a^0 terms above are the uniform layer's
            a = graded.amplitude
            e_el = moving.energy(a, e_el)
            drag_paper = moving.drag(a, drag_paper)
            # the loads' work rate less the frozen state's non-dissipative rate (stiffness_moving)
            drag_work = (drag_work + a * moving.work_tail - 2.0 * moving.frozen_power_excess(a)
                         if work_check else np.nan)
        e_vol = e_el

    k_u, k_w = parts.spectra(s)
    rem_u, rem_w = u_hat - k_u, w_hat - k_w
    spec = np.stack([rem_u, rem_w, 1j * s * rem_u, 1j * s * rem_w]) * phase
    spec[:, -1] = 0.0                              # Nyquist mode: drop (its real part is ambiguous)
    u_r, w_r, ux_r, wx_r = fft.inverse(spec)
    u_k, w_k, ux_k, wx_k = parts.fields(x, cache)
    u, w, u_x, w_x = u_r + u_k, w_r + w_k, ux_r + ux_k, wx_r + wx_k

    line_nodes = (n // 2 - m, n // 2 + m)
    w_work = work_of_loads(droplet_loads, (u[line_nodes[0]], u[line_nodes[1]]),
                           (w[line_nodes[0]], w[line_nodes[1]]),
                           box_integral(parts, rem_w, s, big_x))
    e_s = energy.solid_surface_energy(dx, u_x, w_x, weights, line_nodes, parts.half_jumps(),
                                      parts.log_coefficients())
    e_liq = nd.gamma * arc.arc_length
    try:
        e_liq_def = nd.gamma * deformed_liquid_arc(x, u, w, line_nodes, nd.area, u_x, parts)[0]
    except ValueError:               # no arc on this deformed surface (far outside linear theory)
        e_liq_def = float("nan")
    edge = max(abs(u[0]), abs(w[0]), abs(u[-1]), abs(w[-1])) / max(np.max(np.abs(w)), 1e-300)
    if not fields:
        x = u = w = u_x = w_x = None
    return StateFields(theta_left, theta_right, loads, arc.arc_length, grid, dx, x, u, w, u_x, w_x,
                       e_el, e_vol, e_s, e_liq, edge, s if fields else None,
                       u_hat if fields else None, w_hat if fields else None, drag_paper, drag_work,
                       e_boundary, w_work, e_liq_def)
