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

from .geometry import droplet_arc
from .loads import ContactLoads
from .substrate import GradedModulus, GradedTension, GridSetup, substrate_of
from .energy import solid_surface_energy
from .functionals import energy_functional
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
        return energy_functional(name).value(self.energy_elastic, self.energy_solid,
                                             self.energy_liquid, self.work_of_loads,
                                             self.energy_liquid_deformed)

    @property
    def energy_total(self) -> float:
        return self.energy_elastic + self.energy_solid + self.energy_liquid

    @property
    def line_nodes(self):
        return (self.grid.n // 2 - self.grid.m, self.grid.n // 2 + self.grid.m)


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

    The layer's answer comes from the substrate variant that models ``graded``
    (``substrate``: ``UniformLayer`` for None or a = 0, ``GradedTension``, ``GradedModulus``,
    each first order or full); what is common is done here: the droplet's loads at
    (theta_l, theta_r), the physical-space fields (kink functions plus the spectral
    remainder), the solid surface energy [Esurf] with the variant's Upsilon(x), the liquid
    energy gamma L_drop, W (``work``) and the arc on the deformed surface.

    With ``rheology`` the load travels at speed v along +x over a viscoelastic layer
    ([uwhat_moving]): ``energy_elastic`` is then [Eel_moving], ``drag_paper`` [Psolid2] / (v G h)
    (the full dissipation is twice it) and ``drag_work`` the rate of work of the applied loads
    / (v G h) (on a stiffness gradient computed only with ``work_check``, nan otherwise).
    ``shift`` X moves the droplet relative to the gradient profile: g~(x + X).  The full models
    are solved by GMRES to the relative residual ``solver_tol``, warm-started from and saving
    into ``warm``; ``kink_tension`` is the smallest tension the kink widths are set from
    (default sigma).  ``volume``: also the volume form of the elastic energy (uniform layer).
    """
    arc = droplet_arc(theta_left, theta_right, nd.area, nd.gamma)
    n, m = grid.n, grid.m
    dx = arc.half_width / m
    # the contact lines must be exactly on the nodes -m, +m (x_j = j dx): use R = m dx, which
    # differs from the arc's R by at most an ulp
    r = m * dx
    loads = ContactLoads.from_angles(theta_left, theta_right, nd.gamma, arc.pressure, r)
    p_n, p_t = kink_widths(nd if kink_tension is None else replace(nd, sigma=kink_tension),
                           0.5 * n * dx, r)
    g = GridSetup(n, m, dx, p_n, p_t, fft_factory)
    resp = substrate_of(graded).respond(g, nd, loads, rheology=rheology, shift=shift,
                                        volume=volume, work_check=work_check, warm=warm,
                                        solver_tol=solver_tol)
    s, x, fft, phase, big_x, cache = g.s, g.x, g.fft, g.phase, g.big_x, g.cache
    u_hat, w_hat, parts = resp.u_hat, resp.w_hat, resp.parts

    k_u, k_w = parts.spectra(s)
    rem_u, rem_w = u_hat - k_u, w_hat - k_w
    spec = np.stack([rem_u, rem_w, 1j * s * rem_u, 1j * s * rem_w]) * phase
    spec[:, -1] = 0.0                              # Nyquist mode: drop (its real part is ambiguous)
    u_r, w_r, ux_r, wx_r = fft.inverse(spec)
    u_k, w_k, ux_k, wx_k = parts.fields(x, cache)
    u, w, u_x, w_x = u_r + u_k, w_r + w_k, ux_r + ux_k, wx_r + wx_k

    line_nodes = (n // 2 - m, n // 2 + m)
    w_work = work_of_loads(loads, (u[line_nodes[0]], u[line_nodes[1]]),
                           (w[line_nodes[0]], w[line_nodes[1]]),
                           box_integral(parts, rem_w, s, big_x))
    e_s = solid_surface_energy(dx, u_x, w_x, resp.tension, line_nodes, parts.half_jumps(),
                               parts.log_coefficients(), resp.fourth_order,
                               tension_kinks=resp.tension_kinks)
    if resp.seam_weight is not None:               # the seam taper's linear term, corrected
        e_s += dx * float(resp.seam_weight @ u)
    e_liq = nd.gamma * arc.arc_length
    try:
        e_liq_def = nd.gamma * deformed_liquid_arc(x, u, w, line_nodes, nd.area, u_x, parts)[0]
    except ValueError:               # no arc on this deformed surface (far outside linear theory)
        e_liq_def = float("nan")
    edge = max(abs(u[0]), abs(w[0]), abs(u[-1]), abs(w[-1])) / max(np.max(np.abs(w)), 1e-300)
    if not fields:
        x = u = w = u_x = w_x = None
    return StateFields(theta_left, theta_right, resp.loads, arc.arc_length, grid, dx, x, u, w,
                       u_x, w_x, resp.energy_elastic, resp.energy_elastic_volume, e_s, e_liq, edge,
                       s if fields else None, u_hat if fields else None,
                       w_hat if fields else None, resp.drag_paper, resp.drag_work,
                       resp.energy_elastic_boundary, w_work, e_liq_def)
