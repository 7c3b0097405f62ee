"""Equilibrium of a droplet on a soft layer: minimise E_total(theta_l, theta_r) [Edef].

(Or, with ``StaticScene.energy_functional``, the free energy E_total - W or the energy with the
liquid arc on the deformed surface, docs/model.md 7.1: every function here minimises and
differentiates the scene's functional.)

Public entry points (SI in, SI out):

* ``evaluate_state(scene, theta_left_rad, theta_right_rad)``: energies and surface profile of a
  prescribed state, no minimising;
* ``solve_equilibrium(scene)``: the contact angles that minimise the total energy;
* ``resolve_gradient_model``: which model a scene is solved with ("uniform", "first_order" or
  "full"; ``numerics.gradient_model = "auto"`` by default).

Both return a ``StaticState`` record (SciPy ``OptimizeResult`` style: values plus ``status`` and
``message``), with an ``error_estimate`` dict of absolute errors in the same SI units, and for a
first-order result its ``model_error_estimate`` (what the expansion in a neglects, included in
``error_estimate``).

Two searches (the method is in docs/method.md):

* uniform layers and the full models: load bases (``basis``) -- five unit-load solves per
  contact half-width R give every state with that R; the minimum along each curve R = const is
  exact, and R follows from a model with the liquid energy in closed form
  (``_equilibrium_on_bases``); the search runs on the grids with 1/4, 1/2 and all the points,
  whose three minima give the angle errors by Richardson extrapolation;
* the paper's first-order expansion: quasi-Newton iteration on states (finite-difference
  Hessian, BFGS updates, central-difference gradients), with the angle errors from the Newton
  corrections the coarser grids' gradients would make (``_solve_equilibrium_model``).

Energy error estimates are a posteriori in both: every energy on grids with 1/2 and 1/4 of the
points, extrapolated with the observed order (``numerics.resolution.richardson_error``), plus
the periodic-image bound.
"""

from __future__ import annotations

import dataclasses
import math
import time
import warnings
from collections import OrderedDict
from dataclasses import dataclass, field

import numpy as np

from ..numerics.fft import real_fft
from ..numerics.krylov import KrylovNotConverged, single_blas_thread
from ..numerics.starts import reflect_starts, snapshot
from ..numerics.memory import memory_problem
from ..numerics.resolution import (GRADED_ORDER_CAP, GROWING_DIFFERENCE_FACTOR, ORDER_CAP,
                                   SAFETY, choose_resolution, richardson_error,
                                   smallest_scale_name)
from ..numerics.roots import bracketed_root

from .geometry import droplet_arc
from .loads import ContactLoads
from .params import StaticScene
from .profiles import PROFILES, profile_values, slope_jumps
from .basis import (BasisSettings, LoadBasis, angles_at, build_basis, combine_parts,
                    load_coefficients)
from .functionals import energy_functional
from .work import check_functional, deformed_liquid_arc
from .state import Grid, Nondim, StateFields, evaluate
from .substrate import GradedModulus, GradedTension, substrate_of

HESSIAN_STEP = 2e-3            # rad
GRADIENT_STEP = 1e-5           # rad
#: the full modulus model's domain rule doubles the domain only while a doubling changes the
#: probe's elastic energy by more than the tolerance (``_Problem._choose_grid``)
DOMAIN_BY_ENERGY = True
BASES_PER_GRID = 4             # load bases kept per grid (``_Problem.basis``)
DEFAULT_ANGLE_TOLERANCE = math.radians(1e-6)
MAX_WIDENINGS = 2              # domain doublings when the domain check fails (``_solve_equilibrium_model``)


@dataclass
class StaticState:
    """A droplet state and its energies (SI units; per unit length of contact line)."""

    theta_left_rad: float
    theta_right_rad: float
    contact_half_width_m: float
    pressure_Pa: float
    energy_elastic_J_m: float
    energy_elastic_volume_J_m: float
    energy_solid_surface_J_m: float
    energy_liquid_J_m: float
    energy_total_J_m: float
    ridge_height_left_m: float
    ridge_height_right_m: float
    error_estimate: dict
    status: str = "ok"
    message: str = ""
    n_evaluations: int = 0
    grid_points: int = 0
    domain_width_m: float = float("nan")
    wall_time_s: float = 0.0
    gradient_model_used: str = "uniform"   # "uniform" | "first_order" | "full"
    energy_functional: str = "paper"       # minimised: "paper" | "free_energy" | "deformed_arc"
    work_of_loads_J_m: float = float("nan")   # W, the droplet's loads times the displacement
    energy_liquid_deformed_J_m: float = float("nan")   # gamma L_def: the arc on the deformed surface
    model_error_estimate: dict = field(default_factory=dict)   # same keys as error_estimate
    _profile: tuple | None = field(default=None, repr=False)
    _hessian: np.ndarray | None = field(default=None, repr=False)   # nondimensional, for warm starts
    # the periodic images' share of the Delta theta estimate [rad] (load bases: the domain check)
    _domain_dtheta_rad: float = field(default=0.0, repr=False)

    @property
    def delta_theta_rad(self) -> float:
        return self.theta_right_rad - self.theta_left_rad

    @property
    def free_energy_J_m(self) -> float:
        """F = E_total - W [J/m] (docs/model.md 7.1), whichever functional was minimised."""
        return self.energy_total_J_m - self.work_of_loads_J_m

    def surface_profile(self):
        """(x_m, u_m, w_m): reference positions and surface displacements on the uniform grid."""
        if self._profile is None:
            raise ValueError("no surface profile for this state: " + self.message)
        return self._profile


def nondimensional(scene: StaticScene) -> Nondim:
    """Scene in layer units; raises ValueError on non-finite or non-positive parameters."""
    values = {
        "thickness_m": scene.thickness_m, "shear_modulus_Pa": scene.shear_modulus_Pa,
        "surface_energy_N_m": scene.surface_energy_N_m,
        "surface_stiffness_k2": scene.surface_stiffness_k2, "area_m2": scene.area_m2,
        "surface_tension_N_m": scene.surface_tension_N_m,
    }
    for name, v in values.items():
        if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
            raise ValueError(f"{name} = {v!r}: must be finite and > 0")
    check_functional(getattr(scene, "energy_functional", "paper"))
    h, g = scene.thickness_m, scene.shear_modulus_Pa
    return Nondim(sigma=scene.surface_energy_N_m / (g * h), k2=scene.surface_stiffness_k2,
                  gamma=scene.surface_tension_N_m / (g * h), area=scene.area_m2 / h**2)


def _failed(message: str, theta_l=float("nan"), theta_r=float("nan")) -> StaticState:
    nan = float("nan")
    return StaticState(theta_l, theta_r, nan, nan, nan, nan, nan, nan, nan, nan, nan,
                       error_estimate={}, status="failed", message=message)


GRADIENT_MODELS = ("first_order", "full")
GRADIENT_MODEL_CHOICES = ("auto",) + GRADIENT_MODELS
MODEL_BOUND = 10.0           # a first-order result without a full-model reference: its model
                             # error is at most MODEL_BOUND (|a|/mean)^2 |value|


def relative_variation(scene: StaticScene) -> float:
    """|a| / mean of the graded property (0 for a uniform scene)."""
    grad = scene.gradient
    if grad is None or grad.property == "none" or grad.amplitude == 0.0:
        return 0.0
    mean = scene.surface_energy_N_m if grad.property == "surface_energy" else scene.shear_modulus_Pa
    return abs(grad.amplitude) / mean


def resolve_gradient_model(scene: StaticScene, gradient_model: str, tolerance: float) -> str:
    """The model a scene is solved with: "uniform" (no gradient, or a = 0: no gradient work
    at all), "first_order" (the paper's expansion) or "full" (all orders).

    ``auto`` takes the cheapest model whose error meets the tolerance.  The expansion meets it
    only where its truncation, O((a/mean)^2) relative, is two orders below the tolerance
    ((|a|/mean)^2 <= 1e-2 tolerance), and there it is not the cheaper one: its
    quasi-Newton iteration on states (the expansion is not solved through load bases) and its
    lower-order grids cost about as much as the full model or more (docs/model.md 6.4: 1.7x
    at tolerance 1e-3 and within 15 % at 1e-5 on a graded modulus, 1.0-1.2x at 1e-4 and
    3-4x at 1e-6 on a graded surface energy), with a larger error estimate each time.  So
    ``auto`` solves every graded scene with the full model; the expansion is there for
    reproduction (``first_order``, with its modelling error).
    """
    if gradient_model not in GRADIENT_MODEL_CHOICES:
        raise ValueError(f"gradient model {gradient_model!r}: allowed "
                         f"{', '.join(GRADIENT_MODEL_CHOICES)}")
    rel = relative_variation(scene)
    if rel == 0.0:
        return "uniform"
    if gradient_model == "auto":
        return "full"
    return gradient_model


def graded_tension(scene: StaticScene, model: str = "first_order") -> GradedTension | GradedModulus | None:
    """The scene's graded surface energy or modulus in layer units, or None (uniform, or a = 0:
    the gradient work is skipped entirely).  ``model``: "first_order" (the paper's expansion)
    or "full" (all orders in a).  Raises ValueError for inadmissible gradients."""
    if model not in GRADIENT_MODELS:
        raise ValueError(f"gradient model {model!r}: allowed {', '.join(GRADIENT_MODELS)}")
    grad = scene.gradient
    if grad is None or grad.property == "none" or grad.amplitude == 0.0:
        return None
    if grad.property not in ("surface_energy", "shear_modulus"):
        raise ValueError(f"gradient.property = {grad.property!r}: allowed surface_energy, shear_modulus, none")
    if grad.profile not in PROFILES:
        raise ValueError(f"gradient.profile = {grad.profile!r}: allowed {', '.join(PROFILES)}")
    mean = scene.surface_energy_N_m if grad.property == "surface_energy" else scene.shear_modulus_Pa
    if not (math.isfinite(grad.amplitude) and abs(grad.amplitude) < mean):
        raise ValueError(f"gradient amplitude {grad.amplitude!r} must satisfy |a| < mean = {mean!r} "
                         "(the graded property must stay positive)")
    if not (math.isfinite(grad.length_m) and grad.length_m > 0):
        raise ValueError(f"gradient.length_m = {grad.length_m!r}: must be finite and > 0")
    h, g = scene.thickness_m, scene.shear_modulus_Pa
    length, name = grad.length_m / h, grad.profile

    def profile(x):
        return profile_values(name, x, length)[0]

    def slope(x):
        return profile_values(name, x, length)[1]

    if grad.property == "shear_modulus":
        return GradedModulus(grad.amplitude / g, profile, model, slope,
                             kinks=slope_jumps(name, length))
    return GradedTension(grad.amplitude / (g * h), profile, model, slope,
                         kinks=slope_jumps(name, length))


class _Problem:
    """E_total(theta_l, theta_r) of one scene on a fixed grid, counting evaluations."""

    def __init__(self, scene: StaticScene, tolerance: float, fft_options: dict | None,
                 gradient_model: str = "first_order", cold_start: bool = False):
        self.scene = scene
        self.nd = nondimensional(scene)
        self.functional = getattr(scene, "energy_functional", "paper")
        self.graded = graded_tension(scene, gradient_model)
        self.tolerance = tolerance
        opts = dict(fft_options or {})
        self.fft_options = opts
        self.fft_factory = lambda n: real_fft(n, **opts)
        self.n_evaluations = 0
        self.warm: dict = {}              # previous state's full-model solution, per grid
        r90 = droplet_arc(math.pi / 2, math.pi / 2, self.nd.area, self.nd.gamma).half_width
        # what the variant asks of the grid (``substrate``): the inner scale and the kink
        # widths follow the smallest tension at the contact lines, the fields decay on the scale
        # of the largest one far away (``_choose_grid``)
        self.substrate = substrate_of(self.graded)
        self.kink_tension = self.substrate.tension_range(self.nd, r90)[2]
        # uniform layers and the full models go through load bases (``basis``); the paper's
        # first-order expansion state by state
        self.uses_bases = self.substrate.uses_load_bases
        self.bases: OrderedDict = OrderedDict()   # (n, m, R) -> LoadBasis, least recent first
        self.basis_solves = 0
        self.krylov_iterations = 0
        self.solver_tol = self.substrate.solver_tolerance(tolerance)
        self.domain_factor = 1.0
        # ``cold_start``: an equilibrium search from rest on a graded layer (full model) starts
        # at the uniform layer's minimum, where the domain is probed too (``_uniform_start``)
        self.start_half_width = (_uniform_start(scene, tolerance, fft_options)
                                 if cold_start and self.uses_bases
                                 and self.substrate.amplitude != 0.0 else None)
        self._choose_grid(1.0)

    def _choose_grid(self, factor: float) -> None:
        """The grid for a domain ``factor`` times the rule's, doubled while the fields at its
        edge exceed the tolerance (``edge_amplitude``)."""
        nd, tolerance = self.nd, self.tolerance
        r90 = droplet_arc(math.pi / 2, math.pi / 2, nd.area, nd.gamma).half_width
        length = (self.scene.gradient.length_m / self.scene.thickness_m if self.graded
                  else math.inf)
        sig_fine, sig_decay, _ = self.substrate.tension_range(nd, r90)
        far_power = self.substrate.far_field_power
        def rule(tol):
            return choose_resolution(sig_fine, self.nd.k2 * sig_fine, r90, tol,
                                     domain_factor=factor, profile_length=length,
                                     decay_sigma=sig_decay, decay_kappa=self.nd.k2 * sig_decay,
                                     far_field_power=far_power,
                                     convergence=self.substrate.convergence)

        per_point = self.substrate.memory_per_point_bytes
        by_energy = (DOMAIN_BY_ENERGY and isinstance(self.graded, GradedModulus)
                     and self.graded.model == "full")
        previous = None
        for _ in range(4):
            self.resolution = rule(tolerance)
            # before any work: a grid this process cannot hold ends the solve here, clearly,
            # with the tightest tolerance (a power of ten) whose grid it can hold
            memory = memory_problem(self.resolution.n, per_point,
                                    f"the scene (tolerance {tolerance:g})")
            if memory:
                scale = smallest_scale_name(sig_fine, self.nd.k2 * sig_fine, r90, length)
                fits = ""
                for k in range(1, 6):
                    looser = tolerance * 10.0**k
                    if looser >= 0.1:
                        break
                    n_loose = rule(looser).n
                    if memory_problem(n_loose, per_point, "") is None:
                        fits = f"tolerance {looser:.0e} needs {n_loose} grid points, which fit; "
                        break
                raise ValueError(f"{memory} ({fits}the grid's spacing follows {scale}, "
                                 "docs/method.md 5)")
            if self.uses_bases:
                # the periodic images are a property of the domain: probe it on the grid with a
                # quarter of the points (the first grid the minimiser uses anyway)
                self.bases.clear()
                probe = r90 if self.start_half_width is None else self.start_half_width
                b = self.basis(probe, self.grid.coarsened().coarsened())
                c = load_coefficients(math.pi / 2, math.pi / 2, self.nd.gamma,
                                      droplet_arc(math.pi / 2, math.pi / 2, self.nd.area,
                                                  self.nd.gamma).pressure)
                e_el, _, edge = b.energies(c)
                if by_energy and previous is not None:
                    # the full modulus model's fields hold an offset at the seam that falls
                    # only like 1/X (it halves per doubling; the energies and the angles move
                    # far less, docs/method.md 5): the doubling is judged by the probe's
                    # energy, and a change below the tolerance keeps the narrower domain
                    change = abs(e_el - previous[0]) / max(abs(previous[0]), 1e-300)
                    if change <= tolerance:
                        _, self.resolution, factor, self.bases = previous
                        edge = change
                        break
                previous = (e_el, self.resolution, factor, OrderedDict(self.bases))
            else:
                edge = self.fields(math.pi / 2, math.pi / 2).edge_amplitude
            if edge < tolerance:
                break
            factor *= 2.0
        self.edge_amplitude = edge
        self.domain_factor = factor

    def widen(self) -> None:
        """Twice the domain at the same spacing, every basis and Krylov start dropped: the
        a-posteriori domain check found the periodic images above the tolerance
        (``_solve_equilibrium_model``).  Raises ValueError when that grid is beyond the limits."""
        kept = (self.resolution, self.domain_factor, self.edge_amplitude)
        self.bases.clear()
        self.warm.clear()
        try:
            self._choose_grid(2.0 * self.domain_factor)
        except ValueError:
            # the grid the state was solved on stays this problem's (a driving force after it)
            self.bases.clear()
            self.resolution, self.domain_factor, self.edge_amplitude = kept
            raise

    @property
    def grid(self) -> Grid:
        return Grid(self.resolution.n, self.resolution.m)

    @property
    def graded_full(self) -> bool:
        """A graded layer solved with the full model (through load bases)."""
        return self.uses_bases and self.substrate.amplitude != 0.0

    @property
    def order_bounds(self) -> tuple:
        """The orders the three-grid estimates may credit (``richardson_error``): a graded
        full model's at most ``GRADED_ORDER_CAP``."""
        return (1.0, GRADED_ORDER_CAP if self.graded_full else ORDER_CAP)

    def three_grid_error(self, fine, coarse, coarser, coarsest_sampled: bool = False):
        """``richardson_error`` of values on this problem's three grids, with its order bounds
        (``order_bounds``) and, for a graded full model, a pre-asymptotic ratio bounded by
        GROWING_DIFFERENCE_FACTOR |d1| (the first-order bound fell 8 % short on one, the
        uniform layer's orders hold: docs/method.md 6)."""
        return richardson_error(fine, coarse, coarser, self.order_bounds, coarsest_sampled,
                                GROWING_DIFFERENCE_FACTOR if self.graded_full else SAFETY)[0]

    def corners_sampled(self, half_width: float, dx_coarsest: float) -> bool:
        """Whether the profile's slope jumps lie within ``profile_kinks.CLEAR_NODES`` spacings
        of a contact line (at +-``half_width``, in h) on the coarsest grid (spacing
        ``dx_coarsest``, in h), where they are sampled, not corrected: that grid is then not
        consistent with the other two (``richardson_error``'s ``coarsest_sampled``)."""
        kinks = getattr(self.substrate, "kinks", ())
        if not kinks or self.substrate.amplitude == 0.0:
            return False
        return _kinks_near_a_line([xj for xj, _ in kinks], half_width, dx_coarsest)

    def modulus_nodes(self):
        """z nodes of the full modulus model's correction, the same on every grid of this
        problem (so that each grid warm-starts the next): those of the finest grid's
        correction grid at the droplet's 90-degree half-width."""
        if not isinstance(self.graded, GradedModulus) or self.graded.model != "full":
            return None
        from .full_modulus import MODULUS_COARSENING
        from .stiffness import DEFAULT_DELTA_SCALE, default_nz

        r90 = droplet_arc(math.pi / 2, math.pi / 2, self.nd.area, self.nd.gamma).half_width
        s_max = math.pi / (MODULUS_COARSENING * r90 / self.resolution.m)
        return default_nz(s_max), DEFAULT_DELTA_SCALE / s_max

    def basis(self, half_width: float, grid: Grid | None = None) -> LoadBasis:
        """The load basis at R = ``half_width`` on ``grid``, cached per grid and R.

        The cache keeps the ``BASES_PER_GRID`` most recently used bases of each grid (a basis
        holds about 260 bytes per grid point: an equilibrium builds a dozen per grid, and the
        searches only come back to the last few: the final basis of each grid)."""
        grid = grid or self.grid
        key = (grid.n, grid.m, float(half_width))
        if key in self.bases:
            self.bases.move_to_end(key)
            return self.bases[key]
        settings = BasisSettings(grid.n, grid.m, self.kink_tension, self.solver_tol,
                                 self.modulus_nodes())
        b = build_basis(self.nd, self.graded, half_width, settings, self.fft_factory,
                        warm=self.warm)
        self.basis_solves += 1
        self.krylov_iterations += b.iterations
        same_grid = [k for k in self.bases if k[:2] == key[:2]]
        for old in same_grid[:max(0, len(same_grid) + 1 - BASES_PER_GRID)]:
            del self.bases[old]
        self.bases[key] = b
        return b

    def fields(self, theta_l, theta_r, grid: Grid | None = None, volume=False, keep=False,
               rheology=None, shift=0.0, work_check=False) -> StateFields:
        self.n_evaluations += 1
        grid = grid or self.grid
        return evaluate(self.nd, theta_l, theta_r, grid, self.fft_factory,
                        volume=volume, fields=keep, graded=self.graded, rheology=rheology,
                        shift=shift, work_check=work_check, kink_tension=self.kink_tension,
                        warm=self.warm.setdefault(grid.n, {}))

    def energy(self, x, grid: Grid | None = None) -> float:
        """The minimised functional (``functional``: E_total [Edef], F = E_total - W or
        E_el + E_solid + gamma L_def; docs/model.md 7.1)."""
        return self.fields(x[0], x[1], grid).functional(self.functional)

    def gradient(self, x, grid: Grid | None = None, step=GRADIENT_STEP) -> np.ndarray:
        g = np.empty(2)
        for i in range(2):
            e = np.zeros(2)
            e[i] = step
            g[i] = (self.energy(x + e, grid) - self.energy(x - e, grid)) / (2.0 * step)
        return g

    def hessian(self, x, step=HESSIAN_STEP) -> np.ndarray:
        f0 = self.energy(x)
        hm = np.empty((2, 2))
        e = np.eye(2) * step
        for i in range(2):
            hm[i, i] = (self.energy(x + e[i]) - 2.0 * f0 + self.energy(x - e[i])) / step**2
        hm[0, 1] = hm[1, 0] = (self.energy(x + e[0] + e[1]) - self.energy(x + e[0] - e[1])
                               - self.energy(x - e[0] + e[1]) + self.energy(x - e[0] - e[1])) / (4 * step**2)
        return hm


def _record(problem: _Problem, theta_l: float, theta_r: float, angle_errors=(0.0, 0.0),
            status="ok", message="", dtheta_error: float | None = None,
            states: tuple | None = None) -> StaticState:
    """Energies, profile and error estimates of a state on the fine and the coarse grid.

    ``states``: the (fine, coarse, coarser) ``StateFields`` when the caller has them (from load
    bases); otherwise they are evaluated here."""
    scene = problem.scene
    h = scene.thickness_m
    e_scale = scene.shear_modulus_Pa * h * h      # J/m per nondimensional energy
    wide = None
    if states is None:
        fine = problem.fields(theta_l, theta_r, volume=True, keep=True)
        grids = (problem.grid.coarsened(), problem.grid.coarsened().coarsened())
        coarse, coarser = (problem.fields(theta_l, theta_r, g, volume=True, keep=True) for g in grids)
    else:
        fine, coarse, coarser = states[:3]
        if len(states) > 3:
            wide = states[3]
    edge = problem.edge_amplitude

    def domain_error(f_value, name, node=None):
        """The periodic images' share: measured where the caller has the coarsest grid's
        state on a domain twice as wide (``wide``), else bounded by the edge amplitude."""
        if wide is None:
            return edge * abs(f_value)
        if node is None:
            return abs(getattr(wide, name) - getattr(coarser, name))
        return abs(wide.w[wide.line_nodes[node]] - coarser.w[coarser.line_nodes[node]])

    def err(name):
        values = [getattr(f, name) for f in (fine, coarse, coarser)]
        return float(problem.three_grid_error(*values)
                     + domain_error(values[0], name)) * e_scale

    arc = droplet_arc(theta_l, theta_r, scene.area_m2, scene.surface_tension_N_m)
    jl, jr = fine.line_nodes
    errors = {
        "theta_left_rad": angle_errors[0],
        "theta_right_rad": angle_errors[1],
        "energy_elastic_J_m": err("energy_elastic"),
        "energy_elastic_volume_J_m": err("energy_elastic_volume"),
        "energy_solid_surface_J_m": err("energy_solid"),
        "energy_liquid_J_m": 4 * np.finfo(float).eps * fine.energy_liquid * e_scale,
        "energy_total_J_m": err("energy_total"),
        "work_of_loads_J_m": err("work_of_loads"),
        "energy_liquid_deformed_J_m": err("energy_liquid_deformed"),
    }
    errors["delta_theta_rad"] = (angle_errors[0] + angle_errors[1] if dtheta_error is None
                                 else dtheta_error)
    for side, idx in (("left", 0), ("right", 1)):
        heights = [f.w[f.line_nodes[idx]] for f in (fine, coarse, coarser)]
        errors[f"ridge_height_{side}_m"] = float(
            problem.three_grid_error(*heights)
            + domain_error(heights[0], None, idx)) * h
    # R and Pi depend on the angles only: propagate the angle errors (first order)
    d = 1e-7
    for name, attr in (("contact_half_width_m", "half_width"), ("pressure_Pa", "pressure")):
        grad = [(getattr(droplet_arc(theta_l + d * (i == 0), theta_r + d * (i == 1), scene.area_m2,
                                     scene.surface_tension_N_m), attr) - getattr(arc, attr)) / d
                for i in range(2)]
        errors[name] = abs(grad[0]) * angle_errors[0] + abs(grad[1]) * angle_errors[1]
    profile = (fine.x * h, fine.u * h, fine.w * h)
    return StaticState(
        theta_left_rad=float(theta_l), theta_right_rad=float(theta_r),
        contact_half_width_m=arc.half_width, pressure_Pa=arc.pressure,
        energy_elastic_J_m=fine.energy_elastic * e_scale,
        energy_elastic_volume_J_m=fine.energy_elastic_volume * e_scale,
        energy_solid_surface_J_m=fine.energy_solid * e_scale,
        energy_liquid_J_m=fine.energy_liquid * e_scale,
        energy_total_J_m=fine.energy_total * e_scale,
        ridge_height_left_m=float(fine.w[jl] * h), ridge_height_right_m=float(fine.w[jr] * h),
        error_estimate=errors, status=status, message=message,
        n_evaluations=problem.n_evaluations, grid_points=problem.grid.n,
        domain_width_m=problem.grid.n * fine.dx * h, _profile=profile,
        energy_functional=problem.functional,
        work_of_loads_J_m=float(fine.work_of_loads * e_scale),
        energy_liquid_deformed_J_m=float(fine.energy_liquid_deformed * e_scale))


# --------------------------------------------------------------------------------------------
# equilibrium through load bases: exact along each curve R = const, interpolated between them
# --------------------------------------------------------------------------------------------

_T_STEP = 1e-3               # rad: step of the 4th-order differences along a curve R = const


def _liquid(nd: Nondim, half_width: float):
    """Liquid energy gamma L_drop of the symmetric state with half-width R, and dL/dR
    (closed form: R = rho sin(Theta/2), L = gamma rho Theta, rho = sqrt(2A/(Theta - sin Theta)))."""
    return _liquid_at(nd, 2.0 * angles_at(half_width, 0.0, nd.area)[0])[1:]


def _liquid_at(nd: Nondim, big: float):
    """(R, gamma L_drop, dL/dR) of the symmetric state with Theta = theta_l + theta_r = ``big``
    (``_liquid`` in the angle: no root to solve)."""
    tms = big - math.sin(big)
    rho = math.sqrt(2.0 * nd.area / tms)
    drho = -0.5 * rho * (1.0 - math.cos(big)) / tms
    dl = nd.gamma * (rho + big * drho)
    dr = drho * math.sin(0.5 * big) + 0.5 * rho * math.cos(0.5 * big)
    return rho * math.sin(0.5 * big), nd.gamma * rho * big, dl / dr


def _state_on_basis(problem: _Problem, b: LoadBasis, t: float, keep: bool = False):
    """The minimised functional on the curve of ``b`` at asymmetry t: (E, theta_l, theta_r,
    parts...); E = E_total [Edef], F = E_total - W (W = c^T M c) for "free_energy", or
    E_el + E_solid + gamma L_def (the arc on the combined fields) for "deformed_arc"."""
    nd = problem.nd
    tl, tr = angles_at(b.half_width, t, nd.area)
    arc = droplet_arc(tl, tr, nd.area, nd.gamma)
    c = load_coefficients(tl, tr, nd.gamma, arc.pressure)
    problem.n_evaluations += 1
    f = energy_functional(problem.functional)
    out = b.energies(c, keep=keep or f.uses_deformed_arc, edge=keep)
    e_total = f.value(out[0], out[1], nd.gamma * arc.arc_length,
                      b.work_of_loads(c) if f.uses_work else float("nan"),
                      nd.gamma * _basis_arc(b, c, out[3], nd) if f.uses_deformed_arc
                      else float("nan"))
    return e_total, tl, tr, arc, (out if keep else out[:3])


def _basis_arc(b: LoadBasis, c, fields, nd: Nondim, strict: bool = True) -> float:
    """L_def of the load vector c on basis ``b`` (``fields`` its combined u, w, u_x, w_x);
    nan instead of ValueError unless ``strict``."""
    u, w, u_x, _ = fields
    try:
        return deformed_liquid_arc(b.x, u, w, b.line_nodes, nd.area, u_x,
                                   combine_parts(b.parts, c))[0]
    except ValueError:
        if strict:
            raise
        return float("nan")


def _functional_name(problem: _Problem) -> str:
    return energy_functional(problem.functional).description


class _Unstable(Exception):
    """E_total has no minimum along the asymmetry on the curve R = ``half_width``."""

    def __init__(self, message: str, half_width: float):
        super().__init__(message)
        self.half_width = half_width


# the antisymmetric curvature of E_total below which a state counts as unstable: d2E/dt2 is
# resolved to ~eps |E| / _T_STEP^2 (rounding of the differences); a margin of 100 above it
_UNSTABLE_NOISE = 100.0


def _antisymmetric_curvature(problem: _Problem, b: LoadBasis, t: float):
    """(d2E_total/dt2 along the curve R = const at t, its rounding floor), nondimensional."""
    h = _T_STEP
    e = [_state_on_basis(problem, b, t + k * h)[0] for k in (-1, 0, 1)]
    curv = (e[2] - 2.0 * e[1] + e[0]) / (h * h)
    return curv, _UNSTABLE_NOISE * np.finfo(float).eps * abs(e[1]) / (h * h)


def _least_stable(problem: _Problem, grid: Grid, radii) -> tuple:
    """(R, curvature, floor) of the symmetric state at the R of ``radii`` whose curvature along
    the asymmetry lies lowest against its round-off floor (``_antisymmetric_curvature``)."""
    checks = [(r, *_antisymmetric_curvature(problem, problem.basis(r, grid), 0.0))
              for r in radii]
    return min(checks, key=lambda c: c[1] - c[2])


def _unstable_state(problem: _Problem, curvature: float, r: float, why: str) -> StaticState:
    """Status "unstable": the symmetric state at R = ``r`` is a saddle, and ``why`` the search
    stopped."""
    out = _failed(_unstable_message(problem, curvature, r) + f"; and {why}")
    out.status = "unstable"
    return out


def _unstable_message(problem: _Problem, curvature: float, r: float) -> str:
    scale = problem.scene.shear_modulus_Pa * problem.scene.thickness_m**2   # E: units G h^2
    why = ("the paper's functional holds Delta theta only by the elastic and solid-surface "
           "energies, and here the solid surface energy's negative antisymmetric curvature "
           "outweighs the elastic one; docs/model.md 8" if problem.functional == "paper" else
           "the free energy has no minimum along the asymmetry on any layer; docs/model.md 7.1"
           if problem.functional == "free_energy" else "docs/model.md 7.1")
    return (f"no stable equilibrium: at the symmetric state (R = {r:.6g} h) "
            f"{_functional_name(problem)} curves down along the asymmetry, "
            f"d2E/dDelta_theta2 = {curvature * scale:.3g} J/m per rad^2 < 0 ({why})")


_UNIFORM_STATES: dict = {}        # (uniform scene, tolerance) -> its equilibrium, per process


def _uniform_state(problem: _Problem) -> StaticState:
    """The equilibrium of the scene's uniform layer (the means, the same functional and
    tolerance): the a -> 0 limit of a graded scene (cached: a threshold search or an asymmetry
    curve asks for the same one at every amplitude)."""
    scene = dataclasses.replace(problem.scene, gradient=None)
    key = (scene, problem.tolerance, repr(sorted(problem.fft_options.items())))
    if key not in _UNIFORM_STATES:
        if len(_UNIFORM_STATES) > 64:
            _UNIFORM_STATES.clear()
        _UNIFORM_STATES[key] = _solve_equilibrium_model(scene, tolerance=problem.tolerance,
                                                        fft_options=problem.fft_options)
    return _UNIFORM_STATES[key]


def _beyond_a_saddle(problem: _Problem, r: float, t: float, grid: Grid) -> str | None:
    """Why the graded minimum (R = ``r``, asymmetry ``t``) is no equilibrium of a droplet at
    rest, or None if it is one.

    It is not when the functional curves down along the asymmetry at the symmetric state of
    that R *and* the uniform layer of the same means has no stable resting droplet (its
    symmetric state is a saddle): then no branch of equilibria leads from rest (a -> 0) to the
    state found, which lies beyond the saddle (measured: F at 60 % in gamma_s on 1 kPa ran to
    theta = 4.3, 173.8 deg, R = 3.2 um).  Both conditions are needed: the deformed arc on
    gamma_s = 10 mN/m curves down at the 90-degree droplet but has a stable uniform state at
    73 deg (its graded states near it stand), and the paper's functional at k^2 = 10 on 1 kPa
    curves down at the small R of its 30 % state (Delta theta = 116 deg) but up on the uniform
    layer (docs/model.md 8)."""
    curv, floor = _antisymmetric_curvature(problem, problem.basis(r, grid), 0.0)
    if curv >= -floor:
        return None
    uniform = _uniform_state(problem)
    if uniform.status != "unstable":
        return None
    tl, tr = angles_at(r, t, problem.nd.area)
    scale = problem.scene.shear_modulus_Pa * problem.scene.thickness_m**2
    return (f"{uniform.message.split('; the values are')[0]} on the uniform layer of the same "
            "means, so on the gradient no "
            "branch of equilibria leads from rest to the minimum the search found beyond the "
            f"saddle, theta = ({math.degrees(tl):.4g}, {math.degrees(tr):.4g}) deg, R = "
            f"{r * problem.scene.thickness_m * 1e6:.4g} um (the symmetric state of that R "
            f"curves down too, {curv * scale:.3g} J/m per rad^2): at the edge of the droplet "
            "states, not an equilibrium")


def _minimise_on_curve(problem: _Problem, b: LoadBasis, t0: float, symmetric: bool):
    """t* minimising E_total along the curve R = const of basis ``b`` (t = 0 by symmetry on a
    uniform layer).  Returns (t*, E*, an error bound of t*).

    E(t) is exact and smooth; it is sampled on the lattice t = j h (h = ``_T_STEP``), so that
    the samples of successive steps are shared.  Newton steps on the 4th-order differences of
    five lattice points move the centre until the minimum lies within one spacing of it; t*
    is then the minimum of the quartic through those five points (its derivative's error is
    O(h^4 E^(5)), the same as the differences'), and the bound is its distance to the
    minimum of the cubic through the four points nearest t* (an O(h^3) one).  Measured on
    60 % of 40 mN/m (tolerance 1e-6, 20 curves): 394 -> 138 evaluations of E, with Newton
    steps continued to the rounding of the differences before; t* the same to 1e-9 (Delta
    theta to 3e-10 deg)."""
    if symmetric:
        return 0.0, _state_on_basis(problem, b, 0.0)[0], 0.0
    h = _T_STEP
    energy: dict[int, float] = {}

    def e_at(j: int) -> float:
        if j not in energy:
            try:
                energy[j] = _state_on_basis(problem, b, j * h)[0]
            except ValueError:      # t beyond every droplet of this R: E fell all the way
                raise _Unstable(f"{_functional_name(problem)} has no minimum in the asymmetry "
                                f"at R = {b.half_width:.6g} h: it keeps falling up to "
                                f"|Delta theta| = {math.degrees(abs(j * h)):.4g} deg",
                                b.half_width) from None
        return energy[j]

    j = int(round(t0 / h))
    for _ in range(40):
        e = [e_at(j + k) for k in (-2, -1, 0, 1, 2)]
        g = (8.0 * (e[3] - e[1]) - (e[4] - e[0])) / (12.0 * h)
        c = (-e[4] + 16.0 * e[3] - 30.0 * e[2] + 16.0 * e[1] - e[0]) / (12.0 * h * h)
        step = -g / c if c > 0 else -math.copysign(0.05, g)
        if c > 0 and abs(step) <= h:
            break
        step = max(-0.2, min(0.2, step))
        j += int(round(step / h)) or int(math.copysign(1.0, step))
    else:
        return j * h, e_at(j), abs(step)
    nodes = np.arange(-2, 3)
    quartic = np.polyfit(nodes, e, 4)
    xi = _polynomial_minimum(quartic, step / h)
    if not abs(xi) <= 2.0:                 # off the stencil (not convex there): the Newton point
        xi = step / h
    nearest = np.argsort(np.abs(nodes - xi))[:4]
    cubic = np.polyfit(nodes[nearest], np.asarray(e)[nearest], 3)
    bound = abs(_polynomial_minimum(cubic, xi) - xi) * h
    return (j + xi) * h, float(np.polyval(quartic, xi)), bound if bound <= h else h


def _polynomial_minimum(coef, xi: float) -> float:
    """The local minimum of the polynomial ``coef`` nearest ``xi`` (Newton on its derivative
    from ``xi``; the polynomials here are convex there)."""
    d1, d2 = np.polyder(coef), np.polyder(coef, 2)
    for _ in range(50):
        curv = np.polyval(d2, xi)
        if not curv > 0.0:                   # not convex here: no minimum to walk to
            return float("nan")
        dx = np.polyval(d1, xi) / curv
        xi -= dx
        if abs(dx) < 1e-14:
            break
    return float(xi)


def _model_minimum(nd: Nondim, pts, window=None):
    """Minimise L(R) + P(R), P the polynomial through the points' D = E* - L (degree
    len(pts) - 1 <= 3): the liquid part exactly, the layer's part interpolated.  None when the
    model has no minimum near the points.  ``window`` = (lo, hi): where the model is trusted (default: within a factor 1.3
    of the points)."""
    rs = np.array([p[0] for p in pts])
    ds_ = np.array([p[1] for p in pts])
    r0 = rs[-1]
    with warnings.catch_warnings():          # near-coincident samples (a search closing in)
        warnings.simplefilter("ignore", np.exceptions.RankWarning)
        coef = np.polyfit(rs / r0 - 1.0, ds_, len(pts) - 1)
    dcoef = np.polyder(coef)

    def slope(r):
        extra = np.polyval(dcoef, r / r0 - 1.0) / r0 if dcoef.size else 0.0
        return _liquid(nd, r)[1] + extra

    # the model is trusted within a factor 1.3 of the samples: a minimum beyond is approached
    # in steps of that size (a scene far from the 90-degree start, e.g. a huge gamma/G)
    lo, hi = (rs.min() / 1.3, 1.3 * rs.max()) if window is None else window
    s_lo, s_hi = slope(lo), slope(hi)
    if not (np.isfinite(s_lo) and np.isfinite(s_hi)):
        return None
    # the samples' own downhill side: where the model contradicts it (a concave fit that
    # extrapolates uphill of the data, or a root of the slope that is a maximum) step from the
    # best sample by the samples' spread instead (measured: on a 1 MPa layer the curve minima
    # in t move fast with R, D(R) fits concave and the model pointed 30 % the wrong way)
    e_star = np.array([_liquid(nd, rr)[0] for rr in rs]) + ds_
    best = int(np.argmin(e_star))
    spread = max(rs.max() - rs.min(), 1e-3 * r0)
    downhill = 0
    if rs[best] == rs.min():
        downhill = -1
    elif rs[best] == rs.max():
        downhill = 1
    # a step by the spread stays inside the trusted window too: a search whose samples spread
    # as it walks (the free energy on a graded modulus, which has no minimum in the
    # asymmetry: its curve minima ran off with R) walked to R < 0 by ever longer steps and
    # failed in GMRES on a load basis of negative width
    def by_spread():
        return float(min(max(rs[best] + downhill * spread, lo), hi))

    if s_lo * s_hi > 0:
        go = -1 if s_lo > 0 else 1             # E*(R) still falling towards that end
        if downhill and go != downhill:
            return by_spread()
        return lo if go < 0 else hi
    if s_lo > 0 > s_hi:                        # the model's stationary point is a maximum
        return by_spread()                     # the best sample itself when it is inside

    # the root in Theta = 2 x the mean angle (R(Theta) explicit and decreasing): no root for
    # the angle inside each evaluation (``_liquid_at``)
    def slope_at(big):
        r, _, dl = _liquid_at(nd, big)
        extra = np.polyval(dcoef, r / r0 - 1.0) / r0 if dcoef.size else 0.0
        return dl + extra

    big_lo, big_hi = (2.0 * angles_at(r, 0.0, nd.area)[0] for r in (lo, hi))
    big = bracketed_root(slope_at, big_hi, big_lo, xtol=1e-15 * big_lo, rtol=1e-15, maxiter=200)
    return float(min(max(_liquid_at(nd, big)[0], lo), hi))


_STENCIL = 1e-3              # the final stencil's spacing d in R, relative to R
_GOLDEN = 0.381966011250105  # (3 - sqrt 5)/2


def _safeguarded(nd: Nondim, samples, r_new: float) -> float:
    """The search's next R: the model's ``r_new``, unless the samples already bracket the
    minimum of E* (a best sample with samples on both sides) and the model steps outside the
    bracket or back onto an earlier sample: then a golden-section step into the larger side
    of the bracket (so the search cannot cycle; measured on 1 MPa, 30 % surface energy: the
    model's fallback steps cycled between three half-widths for ten bases)."""
    pts = [(p[0], p[1] + _liquid(nd, p[0])[0]) for p in samples]
    r_best = min(pts, key=lambda p: p[1])[0]
    left = [r for r, _ in pts if r < r_best]
    right = [r for r, _ in pts if r > r_best]
    if not (left and right):
        return r_new
    lo, hi = max(left), min(right)
    earlier = [p[0] for p in samples[:-1]]
    revisit = any(abs(r_new - r) < _STENCIL * r for r in earlier)
    if lo < r_new < hi and not revisit:
        return r_new
    if hi - r_best > r_best - lo:
        return r_best + _GOLDEN * (hi - r_best)
    return r_best - _GOLDEN * (r_best - lo)


def _poly_model(pts, base=None, degree: int = 3):
    """D(R) through the samples ``pts`` (R, D, ...): ``base``(R) (a coarser grid's model, or
    none) plus the least-squares polynomial of ``degree`` (at most len - 1) through the rest."""
    rs = np.array([p[0] for p in pts])
    r0 = float(rs.mean())
    rest = np.array([p[1] - (base(p[0]) if base is not None else 0.0) for p in pts])
    coef = np.polyfit(rs / r0 - 1.0, rest, min(degree, len(pts) - 1))
    if base is None:
        return lambda rr: float(np.polyval(coef, rr / r0 - 1.0))
    return lambda rr: base(rr) + float(np.polyval(coef, rr / r0 - 1.0))


def _model_points(model, r: float, d: float):
    """Four points of a cubic ``model`` around r: the cubic through them is the model."""
    return [(rr, model(rr), 0.0, 0.0) for rr in (r - d, r, r + d, r + 2.0 * d)]


def _stencil_minimum(nd: Nondim, model, r: float, d: float):
    """The minimum of L + ``model`` near a stencil at r (half-spacing d): the model is a cubic,
    trusted within 4 d of r only (beyond, its cubic term is extrapolation: the search returns
    the window's end towards the minimum and a new stencil is laid there)."""
    return _model_minimum(nd, _model_points(model, r, d), window=(r - 4.0 * d, r + 4.0 * d))


def _reusable(samples, taken, node: float, d: float):
    """A sample of this grid within d/2 of a stencil ``node`` and at least d/2 from the
    stencil's points so far (``taken``), or None: the search's last bases land next to the
    stencil's nodes (it stops when its step falls below d), and a cubic through points within
    d/2 of the nodes, none closer than d/2, is as good as one through the nodes."""
    free = [p for p in samples if abs(p[0] - node) <= 0.5 * d and
            all(abs(p[0] - q[0]) >= 0.5 * d for q in taken)]
    return min(free, key=lambda p: abs(p[0] - node)) if free else None


def _uniform_start(scene: StaticScene, tolerance: float, fft_options) -> float | None:
    """R* of the scene's uniform layer (the means) from the search on its coarsest grid, to
    the stencil's spacing: where a graded search from rest starts (None if that search
    fails).  On a graded modulus R* moves at O(a^2) only: at 50 % of 5 kPa the uniform
    minimum is 0.19 % from the graded one, the 90-degree droplet 0.76 %; on 60 % of
    40 mN/m (1 kPa) 12 % and 21 %.  It costs a few uniform bases (about 2 ms each on the
    coarsest grid)."""
    try:
        problem = _Problem(dataclasses.replace(scene, gradient=None), tolerance, fft_options)
    except ValueError:
        return None
    nd = problem.nd
    grid = problem.grid.coarsened().coarsened()
    samples: list = []

    def sample(rr):
        _, e, step = _minimise_on_curve(problem, problem.basis(rr, grid), 0.0, True)
        samples.append((rr, e - _liquid(nd, rr)[0], 0.0, step))

    r90 = droplet_arc(math.pi / 2, math.pi / 2, nd.area, nd.gamma).half_width
    try:
        r, status, _ = _search_half_width(nd, sample, samples, r90, _FIRST_STEP_COLD)
    except (ValueError, RuntimeError, FloatingPointError):
        return None
    return r if status == "ok" and math.isfinite(r) and r > 0.0 else None


def _search_half_width(nd: Nondim, sample, samples, r: float, first_step: float,
                       max_outer: int = 20):
    """The search in R from ``r``: ``sample(R)`` appends (R, D, t*, step) to ``samples``;
    steps to the minimum of L + the polynomial through the last three samples' D
    (``_model_minimum``, ``_safeguarded``) until a step is below the stencil's spacing.
    Returns (R, status, message)."""
    sample(r)
    r_next = r * (1.0 - first_step)
    for _ in range(max_outer):
        sample(r_next)
        r_new = _model_minimum(nd, samples[-3:])
        if r_new is None:
            return r, "failed", "no minimum of E(R) near the sampled half-widths"
        r_new = _safeguarded(nd, samples, r_new)
        done = abs(r_new - r_next) < _STENCIL * r_next
        r_next = r_new
        if done:
            return r_next, "ok", ""
    return r_next, "not_converged", f"no convergence with {max_outer} load bases"


def _solve_on_bases(problem: _Problem, grid: Grid, start, search: bool, max_outer: int = 20,
                    coarser_model=None, first_step: float = 0.02):
    """Equilibrium on ``grid`` through load bases.

    Per basis the minimum along its curve R = const is exact (``_minimise_on_curve``); between
    bases E*(R) = L(R) + D(R) with the liquid part L in closed form and the layer's part D
    interpolated.  ``search``: first a Newton-like search from ``start`` = (R, t) to 1e-3 R;
    then four bases at R - d, R, R + d, R + 2d (d = 1e-3 R) give a cubic D whose minimum R*
    gets the final basis.  A cubic, not a quadratic: the quadratic's D' error at the
    stencil's centre, D''' d^2/6, does not fall with the tolerance; at 10 kPa, gamma_s =
    20 mN/m, 40 % (D'' of the size of E*'' and changing by 2.5 % per d, d Delta*/d ln R =
    -5.9 rad) it moved R* by 4.4e-6 R and Delta theta by 1.4e-3 deg (against finite elements
    and against E*(R) sampled on the fine grid).  ``coarser_model``: on a refined grid
    started at the coarser grid's R*, the coarser grid's D model: D on this grid is that model
    plus a line (the discretisation's change of D, smooth in R, whose curvature is the
    discretisation error of D'' and moves R* by that fraction of the step only), fitted to two
    bases at R -+ d: two bases and the final one (the classic stencil, with the coarser
    cubic term and a quadratic of its own, when the minimum lands further than 2 d away).
    The model refitted with the final basis estimates how far R* may still be off.  Returns
    (R*, t*, samples, status, message, R* error, t* bound along its curve, the D model)."""
    nd = problem.nd
    symmetric = problem.substrate.amplitude == 0.0
    samples = []

    def predict_t(rr):
        if symmetric or not samples:
            return 0.0 if symmetric else start[1]
        if len(samples) == 1:
            return samples[-1][2]
        (r1, _, t1, _), (r2, _, t2, _) = sorted(samples[-2:])
        return t2 + (t2 - t1) * (rr - r2) / (r2 - r1) if r2 != r1 else t2

    def sample(rr):
        b = problem.basis(rr, grid)
        tt, e, ts = _minimise_on_curve(problem, b, predict_t(rr), symmetric)
        samples.append((rr, e - _liquid(nd, rr)[0], tt, ts))
        return samples[-1]

    r = start[0]
    if search:
        r, status, message = _search_half_width(nd, sample, samples, r, first_step, max_outer)
        if status != "ok":
            return (r, samples[-1][2] if status == "not_converged" else 0.0, samples, status,
                    message, np.inf, 0.0, None)
    r_star = None
    # the degree of this grid's own part of the model: a cubic on the first grid, a line
    # (two bases) or a quadratic (a stencil) on top of the coarser grid's model
    own_degree = 3 if coarser_model is None else 2
    if coarser_model is not None and not search:
        d = _STENCIL * r
        own = [sample(r - d), sample(r + d)]
        model = _poly_model(own, coarser_model, degree=1)
        r_star = _stencil_minimum(nd, model, r, d)
        if r_star is not None and abs(r_star - r) > 2.0 * d:
            r, r_star = r_star, None          # far off: the classic stencil from there
    if r_star is None:
        own = []
        for _ in range(4):
            d = _STENCIL * r
            nodes = (r - d, r, r + d, r + 2.0 * d) if coarser_model is None else (r - d, r, r + d)
            for rr in nodes:
                near = _reusable(samples, own, rr, d)
                own.append(sample(rr) if near is None else near)
            # every stencil of this loop: a stencil whose minimum left it (a stiff layer, where
            # E* = L + D is a near-cancellation of L'' and D'': the quadratic D overshot to the
            # far side of the minimum and back, 2 d each way, measured on 1 MPa) is fitted
            # together with the next one
            model = _poly_model(own, coarser_model, degree=own_degree)
            r_star = _stencil_minimum(nd, model, r, d)
            if r_star is None:
                return (r, 0.0, samples, "failed", "no minimum of E(R) near the sampled "
                        "half-widths", np.inf, 0.0, None)
            if abs(r_star - r) <= d:
                break
            r = r_star
    final = sample(r_star)
    # the model refitted with R*'s own sample (one degree more of this grid's part on a refined
    # grid): its minimum's distance to R* measures the model error of R*
    check = _poly_model(own + [final], coarser_model, degree=own_degree)
    other = _stencil_minimum(nd, check, r_star, d)
    r_err = abs(other - r_star) if other is not None else d
    return (r_star, final[2], samples, "ok", f"converged with {len(samples)} load bases",
            r_err, final[3], check)


def _basis_fields(problem: _Problem, b: LoadBasis, t: float) -> StateFields:
    """The state at asymmetry t on basis ``b`` as ``StateFields`` (fields kept)."""
    e_total, tl, tr, arc, (e_el, e_s, edge, (u, w, u_x, w_x)) = _state_on_basis(
        problem, b, t, keep=True)
    nd = problem.nd
    loads = ContactLoads.from_angles(tl, tr, nd.gamma, arc.pressure, b.half_width)
    c = load_coefficients(tl, tr, nd.gamma, arc.pressure)
    return StateFields(tl, tr, loads, arc.arc_length, Grid(b.n, b.m), b.dx, b.x, u, w, u_x, w_x,
                       e_el, e_el, e_s, nd.gamma * arc.arc_length, edge, b.s,
                       np.tensordot(c, b.spectra[:, 0], 1), np.tensordot(c, b.spectra[:, 1], 1),
                       energy_elastic_boundary=e_el, work_of_loads=b.work_of_loads(c),
                       energy_liquid_deformed=nd.gamma * _basis_arc(b, c, (u, w, u_x, w_x), nd,
                                                                    strict=False))


#: the search's first step in R, relative: 2 % from the 90-degree start; from a warm start (a
#: neighbouring amplitude's angles, a widened domain) the stencil's spacing, so that the first
#: two samples can serve the stencil.  Measured (load bases, every grid): a surface-energy
#: threshold search 64 -> 60, a stiffness one (10 kPa, to 95 %) 57 -> 54, an asymmetry curve of
#: nine amplitudes on 5 kPa 129 -> 119, on 40 mN/m 152 -> 151; Delta theta within 1e-6 of its
#: value (estimates 4e-4 deg at tolerance 1e-3)
_FIRST_STEP_COLD = 0.02
_FIRST_STEP_WARM = _STENCIL


def _equilibrium_on_bases(problem: _Problem, initial, angle_tolerance_rad: float,
                          warm_start: bool = False,
                          start_half_width: float | None = None) -> StaticState:
    """``solve_equilibrium`` for uniform layers and the full models (load bases).

    The minimum is found on the grids with 1/4, 1/2 and all the points in turn, each starting
    from the coarser one's (so the fine grid needs few bases); the three minima give the
    discretisation error of the angles by Richardson extrapolation (observed order), the same
    curve on a domain twice as wide (the coarsest grid's, same spacing) the periodic-image error."""
    nd = problem.nd
    symmetric = problem.substrate.amplitude == 0.0
    tl0, tr0 = initial
    r0 = (droplet_arc(tl0, tr0, nd.area, nd.gamma).half_width if start_half_width is None
          else start_half_width)
    start = (r0, 0.0 if symmetric else tr0 - tl0)
    fine = problem.grid
    grid1 = fine.coarsened()
    grid2 = grid1.coarsened()
    levels = []
    for grid in (grid2, grid1, fine):
        try:
            r, t, samples, status, message, r_step, t_step, model = _solve_on_bases(
                problem, grid, start, search=not levels,
                coarser_model=levels[-1][6] if levels else None,
                first_step=_FIRST_STEP_WARM if warm_start else _FIRST_STEP_COLD)
        except _Unstable as exc:
            # no minimum along the asymmetry on some curve: the functional's fault only if the
            # symmetric state there is a saddle; else the minimiser's (a clear failure)
            # (checked at the search's start, near the droplet's own R, and where it ran away)
            r_c, curv, floor = _least_stable(problem, grid, (start[0], exc.half_width))
            if curv < floor:
                out = _unstable_state(problem, curv, r_c, "the minimiser found no minimum "
                                      f"along the asymmetry ({exc})")
            else:
                out = _failed(f"{exc}; the symmetric state there is stable (curvature "
                              f"{curv:.3g} G h^2 per rad^2): the minimiser lost the minimum")
            out.n_evaluations = problem.n_evaluations
            return out
        if status != "ok":
            # a search that found no minimum in R on a layer whose symmetric state is a saddle
            # is "unstable", as a runaway of the asymmetry is above (a random audit: -36.7 % of
            # 63.7 mN/m, arctan L = 10.9 um, on 22.9 kPa, h = 13.3 um, k^2 = 2.54, whose
            # uniform layer is unstable, said "no convergence with 20 load bases")
            out = _failed(message)
            out.status = status
            if not symmetric:
                r_c, curv, floor = _least_stable(problem, grid, (start[0],))
                if curv < floor:
                    out = _unstable_state(problem, curv, r_c,
                                          f"the search in R found no minimum ({message})")
            out.n_evaluations = problem.n_evaluations
            return out
        levels.append((grid, r, t, samples, r_step, t_step, model))
        start = (r, t)
    # a minimum, not a saddle: the curvature along the asymmetry at the fine grid's state (on a
    # uniform layer the search is along R only, t = 0 by symmetry, so this is its one check);
    # a saddle keeps its values (a stationary state) under the status "unstable"
    g_f, r_f, t_f = levels[-1][0], levels[-1][1], levels[-1][2]
    curv, floor = _antisymmetric_curvature(problem, problem.basis(r_f, g_f), t_f)
    if not symmetric and curv >= floor:
        # on the coarsest grid at its own minimum (its final basis, no new solve): the check is
        # a sign of the curvature at the symmetric state, far above the grids' differences
        beyond = _beyond_a_saddle(problem, levels[0][1], t_f, grid2)
        if beyond is not None:
            out = _failed(beyond)
            out.status = "unstable"
            out.n_evaluations = problem.n_evaluations
            return out
    states = [_basis_fields(problem, problem.basis(r, g), t) for g, r, t, *_ in levels[::-1]]
    fine_state, c1, c2 = states
    angles = [np.array([st.theta_left, st.theta_right]) for st in states]
    sampled = problem.corners_sampled(levels[0][1], levels[0][1] / levels[0][0].m)
    rich = problem.three_grid_error(angles[0], angles[1], angles[2], sampled)
    dts = [st.theta_right - st.theta_left for st in states]
    dt_rich = float(problem.three_grid_error(dts[0], dts[1], dts[2], sampled))
    # periodic images: the coarsest grid's curve at its minimum on a domain twice as wide, at
    # a quarter of the fine grid's cost (was grid1's, half of it).  Its difference also holds
    # the change of the wavenumber quadrature (ds halves), so it bounds the images' share from
    # above: measured 5-20x grid1's, and still <= 1 % of the Delta theta estimates at 90 % of
    # 10 kPa and 60 % of 40 mN/m, 6 % of the uniform energy's at tolerance 1e-6
    # (docs/method.md 5)
    g2, r2, t2 = levels[0][0], levels[0][1], levels[0][2]
    bw = problem.basis(r2, Grid(2 * g2.n, g2.m))
    domain_t, domain_r = _domain_shift(problem, levels[0], bw, symmetric)
    wide = _basis_fields(problem, bw, t2)        # grid2's state on the wide domain: energies
    _, _, _, samples, r_step, t_step, _ = levels[-1]
    r, t = levels[-1][1], levels[-1][2]
    dmean = abs(0.5 * sum(angles_at(r * (1 + 1e-7), t, nd.area)) -
                0.5 * sum(angles_at(r * (1 - 1e-7), t, nd.area))) / (2e-7 * r)
    domain = domain_t
    # an error of R* moves the asymmetry along the curve of minima too: t*(R) from the fine
    # grid's samples next to R* (on a stiff graded layer dt*/d ln R reaches -6 rad)
    near = sorted(samples, key=lambda p: abs(p[0] - r))[:2]
    dtdr = (abs(near[1][2] - near[0][2]) / abs(near[1][0] - near[0][0])
            if len(near) == 2 and near[1][0] != near[0][0] else 0.0)
    minimiser = (dmean + 0.5 * dtdr) * r_step + 0.5 * t_step
    noise = 0.0
    if not symmetric:
        e_f = fine_state.energy_total
        noise = np.finfo(float).eps * abs(e_f) / _T_STEP / max(
            abs(_curve_curvature(problem, problem.basis(r), t)), 1e-300)
    dtheta_err = dt_rich + domain + t_step + dtdr * r_step + 2.0 * noise
    angle_err = tuple(float(v) + domain + dmean * domain_r + minimiser + noise for v in rich)
    status = "ok"
    message = f"converged with {sum(len(lv[3]) for lv in levels)} load bases on 3 grids"
    if curv < floor:
        status = "unstable"
        message = (_unstable_message(problem, curv, r_f) + "; the values are those of the "
                   "stationary symmetric state")
    out = _record(problem, fine_state.theta_left, fine_state.theta_right, angle_err, status,
                  message, dtheta_err, states=(fine_state, c1, c2, wide))
    out._domain_dtheta_rad = float(domain)
    return out


def _domain_shift(problem: _Problem, level, wide_basis: LoadBasis, symmetric: bool):
    """How far the coarsest grid's minimum moves on a domain twice as wide (same spacing):
    (|shift of t*|, |shift of R*|).

    The curve at the grid's R* gives the shift of t* at fixed R; the minimum in R moves too
    (the domain changes D(R) by a smooth function of R): a second wide basis at one of the
    grid's own samples next to R* gives the change's slope, the grid's D model plus that line
    its minimum.  Measured with the domain halved (far-field power 1) at -80 % of 40 mN/m,
    tanh L = 30 um on 1 kPa: the fine grid's Delta theta moved by 6.9e-3 deg, almost all of it
    through R*, which the shift at fixed R alone missed (estimate 2.1e-5 deg)."""
    nd = problem.nd
    grid, r2, t2, samples, _, _, model = level
    tw, ew, _ = _minimise_on_curve(problem, wide_basis, t2, symmetric)
    d = _STENCIL * r2
    near = [p for p in samples if 0.5 * d <= abs(p[0] - r2) <= 4.0 * d]
    # only where an energy is linear in the far field (the graded surface energy's
    # int Upsilon' u, ``far_field_linear``): elsewhere the fields' images enter quadratically
    # and R* moves with the domain by far less than the grids' error.  Measured: uniform layer,
    # tolerance 1e-6, 2e-9 h (2e-9 rad of theta against an estimate of 1.8e-7); graded modulus
    # at tolerance 1e-3 (L = 15 um on 2 kPa at 50 %, -90 % of 10 kPa on 20 mN/m), the Delta
    # theta estimate changed by -1 % and +4 %; the second basis costs 5-10 % of an equilibrium
    if (symmetric or not problem.substrate.far_field_linear or model is None or not near
            or samples[-1][0] != r2):
        return abs(tw - t2), 0.0
    rb, db, tb, _ = min(near, key=lambda p: abs(abs(p[0] - r2) - d))
    bw2 = problem.basis(rb, Grid(wide_basis.n, wide_basis.m))
    tw2, ew2, _ = _minimise_on_curve(problem, bw2, tb, symmetric)
    delta0 = ew - _liquid(nd, r2)[0] - samples[-1][1]
    delta_b = ew2 - _liquid(nd, rb)[0] - db
    slope = (delta_b - delta0) / (rb - r2)

    def wide_model(rr):
        return model(rr) + delta0 + slope * (rr - r2)

    r_c = _stencil_minimum(nd, model, r2, d)
    r_w = _stencil_minimum(nd, wide_model, r2, d)
    if r_c is None or r_w is None:
        return abs(tw - t2) + abs(tw2 - tb), d
    # t* along R on each domain: the line through the two samples
    t_c = t2 + (tb - t2) * (r_c - r2) / (rb - r2)
    t_w = tw + (tw2 - tw) * (r_w - r2) / (rb - r2)
    return abs(t_w - t_c), abs(r_w - r_c)


def _curve_curvature(problem, b, t):
    h = _T_STEP
    e = [_state_on_basis(problem, b, t + k * h)[0] for k in (-1, 0, 1)]
    return (e[2] - 2.0 * e[1] + e[0]) / (h * h)


def _evaluate_state_model(scene: StaticScene, theta_left_rad: float, theta_right_rad: float, *,
                         tolerance: float = 1e-8, fft_options: dict | None = None,
                         gradient_model: str = "first_order") -> StaticState:
    """Energies and surface profile of the state (theta_l, theta_r) [Edef], no minimising."""
    t0 = time.perf_counter()
    for name, th in (("theta_left_rad", theta_left_rad), ("theta_right_rad", theta_right_rad)):
        if not (math.isfinite(th) and 0.0 < th < math.pi):
            return _failed(f"{name} = {th!r}: must lie in (0, pi)")
    try:
        problem = _Problem(scene, tolerance, fft_options, gradient_model)
    except ValueError as exc:
        return _failed(str(exc))
    state = _record(problem, theta_left_rad, theta_right_rad)
    state.wall_time_s = time.perf_counter() - t0
    return state


#: the largest ratio of two successive domain checks the geometric tail is extrapolated with
#: (``_add_domain_tail``): at or above it the tail is taken as DOMAIN_TAIL_RATIO_MAX's, 9 x the check
DOMAIN_TAIL_RATIO_MAX = 0.9


def _add_domain_tail(state: StaticState, previous: float) -> None:
    """Add the periodic images' geometric tail to a widened state's angle estimates (in place).

    The domain check of a state is the change of its minimum from its domain D to 2 D; the
    error of D against an infinite domain is that change plus all the later ones.  With the
    check before the widening (``previous``, D/2 to D) and the one after (D to 2 D), the
    ratio q of the two gives the rest as a geometric series, check x q / (1 - q).  Measured
    (a random audit, docs/method.md 17): 72 % of 51 mN/m, arctan L = 9.2 um on 2.55 kPa,
    h = 24.6 um (Delta theta 159 deg), tolerance 1e-3: checks 0.096 then 0.038 deg (q = 0.40),
    the estimate 0.0385 deg against a true 0.0389 deg (1 % short); with the tail 0.064 deg."""
    dom = state._domain_dtheta_rad
    if not (dom > 0.0 and previous > 0.0):
        return
    q = min(dom / previous, DOMAIN_TAIL_RATIO_MAX)
    tail = dom * q / (1.0 - q)
    for key in ("theta_left_rad", "theta_right_rad", "delta_theta_rad"):
        if key in state.error_estimate:
            state.error_estimate[key] += tail
    state.message += (f"; the periodic images' tail beyond the checks ({math.degrees(tail):.2g} "
                      f"deg, ratio {dom / previous:.2g} per doubling) is in the estimate")


def _solve_equilibrium_model(scene: StaticScene, *, tolerance: float = 1e-8,
                             angle_tolerance_rad: float = DEFAULT_ANGLE_TOLERANCE,
                             fft_options: dict | None = None, max_iterations: int = 30,
                             initial: tuple | None = None, hessian: np.ndarray | None = None,
                             gradient_model: str = "first_order",
                             problem: "_Problem | None" = None) -> StaticState:
    """Contact angles minimising E_total(theta_l, theta_r) [Edef], uniform or graded substrate.

    Quasi-Newton iteration from theta_l = theta_r = 90 deg (or ``initial``, with the Hessian of a
    previous solve, ``state._hessian``, as warm start for sweeps along a); converged when the step
    is below ``angle_tolerance_rad`` / 4.  Non-finite or non-positive parameters give status
    "failed"; no convergence within ``max_iterations`` gives "not_converged".
    """
    t0 = time.perf_counter()
    if problem is None:
        try:
            problem = _Problem(scene, tolerance, fft_options, gradient_model,
                               cold_start=initial is None)
        except ValueError as exc:
            return _failed(str(exc))
    if problem.uses_bases:
        r0 = problem.start_half_width if initial is None else None
        if r0 is not None:           # from the uniform layer's minimum (``_uniform_start``)
            state = _equilibrium_on_bases(problem, angles_at(r0, 0.0, problem.nd.area),
                                          angle_tolerance_rad, warm_start=True,
                                          start_half_width=r0)
        else:
            start = initial if initial is not None else (math.pi / 2, math.pi / 2)
            state = _equilibrium_on_bases(problem, start, angle_tolerance_rad,
                                          warm_start=initial is not None)
        # the a-posteriori domain check found the periodic images above the tolerance (in
        # degrees) and the largest part of the estimate: the domain rule fell short for this
        # scene, so solve again on a domain twice as wide (``MAX_WIDENINGS`` times at most).
        # Only where the check follows R* (an energy linear in the far field): at fixed R it
        # is dominated by the change of the wavenumber quadrature (ds halves), which falls
        # like 1/X, not like the images: on -40 % of 2 kPa (tanh, h = L = 30 um, tolerance
        # 1e-3) it said 1.6e-3 deg, a domain twice as wide moved Delta theta by 6e-6 and the
        # check only halved, at 2.3x the cost.  For the same reason a widening that does not
        # cut the check by 4 is the last
        previous = math.inf
        for _ in range(MAX_WIDENINGS if problem.substrate.far_field_linear else 0):
            dom = state._domain_dtheta_rad
            if not (state.status == "ok" and dom > math.radians(tolerance)
                    and dom > 0.5 * state.error_estimate["delta_theta_rad"]
                    and dom < 0.25 * previous):
                break
            previous = dom
            try:
                problem.widen()
            except ValueError:
                break
            state = _equilibrium_on_bases(problem, (state.theta_left_rad, state.theta_right_rad),
                                          angle_tolerance_rad, warm_start=True)
            state.message += (f"; on {problem.domain_factor:g} x the domain rule's width (the "
                              f"domain check measured {math.degrees(dom):.2g} deg)")
        if math.isfinite(previous) and state.status == "ok":
            _add_domain_tail(state, previous)
        state.wall_time_s = time.perf_counter() - t0
        return state
    x = np.array(initial if initial is not None else (math.pi / 2, math.pi / 2), dtype=float)
    hess = np.array(hessian, dtype=float) if hessian is not None else problem.hessian(x)
    status, message = "not_converged", f"no convergence in {max_iterations} Newton steps"
    step = np.full(2, np.inf)
    g = problem.gradient(x)
    for it in range(max_iterations):
        eig, vec = np.linalg.eigh(hess)
        if not np.all(eig > 0):
            v = vec[:, 0]
            if abs(v[0] + v[1]) < 0.5 * math.sqrt(2.0):   # mostly along theta_r - theta_l
                status, message = "unstable", (
                    "no stable equilibrium: the energy Hessian at theta = "
                    f"({math.degrees(x[0]):.4g}, {math.degrees(x[1]):.4g}) deg has the "
                    "negative curvature d2E/dDelta_theta2 = "
                    f"{0.5 * eig[0] * problem.scene.shear_modulus_Pa * problem.scene.thickness_m**2:.3g}"
                    " J/m per rad^2 along the asymmetry (" + (
                        "the solid surface energy's antisymmetric curvature outweighs the "
                        "elastic one; docs/model.md 8" if problem.functional == "paper" else
                        "the free energy has no minimum along the asymmetry on any layer; "
                        "docs/model.md 7.1" if problem.functional == "free_energy" else
                        "docs/model.md 7.1") + ")")
            else:
                status, message = "failed", "energy Hessian is not positive definite"
            break
        step = -np.linalg.solve(hess, g)
        big = np.max(np.abs(step))
        if big > 0.1:
            step *= 0.1 / big
        x = x + step
        if not (0.0 < x[0] < math.pi and 0.0 < x[1] < math.pi):
            status, message = "failed", "contact angles left (0, pi) during minimisation"
            break
        g_new = problem.gradient(x)
        y = g_new - g
        g = g_new
        if step @ y > 0:            # BFGS update keeps the Hessian positive definite
            hs = hess @ step
            hess = hess + np.outer(y, y) / (y @ step) - np.outer(hs, hs) / (step @ hs)
        # the Newton correction still due at x is the minimiser's error (not the step just made:
        # near the minimum quasi-Newton converges superlinearly, so that would overstate it)
        residual = -np.linalg.solve(hess, g)
        if np.max(np.abs(residual)) < angle_tolerance_rad / 4.0:
            status, message = "ok", f"converged in {it + 1} quasi-Newton steps"
            step = residual
            break
    if status in ("failed", "unstable"):
        out = _failed(message, *x)
        out.status = status
        out.n_evaluations = problem.n_evaluations
        return out
    # angle error: the minima the coarser grids would give, extrapolated like the energies
    grid2 = problem.grid.coarsened()
    shifts = [np.linalg.solve(hess, problem.gradient(x, g_)) for g_ in (grid2, grid2.coarsened())]
    # periodic images: the minimum on a domain twice as wide (same dx) tells directly how much the
    # angles move with the domain (the asymmetry is far more sensitive to it than the energies)
    wide = Grid(2 * problem.grid.n, problem.grid.m)
    domain_shift = np.linalg.solve(hess, problem.gradient(x, wide))
    angle_err = (richardson_error(np.zeros(2), -shifts[0], -shifts[1])[0] + np.abs(step)
                 + np.abs(domain_shift))
    # Delta theta's own error: the angle errors are correlated (mostly a common shift), so
    # extrapolate the coarse grids' Delta theta rather than adding the two angle errors
    # round-off floor of Delta theta (which is exactly 0 by symmetry on a uniform layer, so only
    # this term remains there): central differences of E (rounding ~eps |E|) over 2e-5 rad,
    # through the Hessian's smallest curvature
    noise = (np.finfo(float).eps * abs(problem.energy(x)) / GRADIENT_STEP
             / max(np.min(np.linalg.eigvalsh(hess)), 1e-300))
    d_shift = [sh[1] - sh[0] for sh in shifts]
    dtheta_err = (float(richardson_error(0.0, -d_shift[0], -d_shift[1])[0]) + abs(step[1] - step[0])
                  + abs(domain_shift[1] - domain_shift[0]) + 2.0 * noise)
    state = _record(problem, x[0], x[1], tuple(angle_err), status, message, dtheta_err)
    state.wall_time_s = time.perf_counter() - t0
    state._hessian = hess
    return state


# --------------------------------------------------------------------------------------------
# public entry points: the model choice and the first-order model's own error
# --------------------------------------------------------------------------------------------

_MODEL_KEYS = ("theta_left_rad", "theta_right_rad", "delta_theta_rad", "contact_half_width_m",
               "pressure_Pa", "energy_elastic_J_m", "energy_elastic_volume_J_m",
               "energy_solid_surface_J_m", "energy_liquid_J_m", "energy_total_J_m",
               "ridge_height_left_m", "ridge_height_right_m", "work_of_loads_J_m")


def _value(state: StaticState, key: str) -> float:
    return state.delta_theta_rad if key == "delta_theta_rad" else getattr(state, key)


def _with_model_error(state: StaticState, reference: StaticState | None, rel: float,
                      used: str) -> StaticState:
    """Add the first-order model's modelling error to ``state`` (in place) and return it.

    With a full-model ``reference`` of the same scene (same tolerance): |first - full| plus
    the reference's own discretisation error, key by key.  Without one (``model_error=False``):
    the bound MODEL_BOUND (|a|/mean)^2 |value| (the truncation is O((a/mean)^2) relative; the
    measured coefficients are below 2, see docs/method.md).
    The estimate is added to ``error_estimate`` and kept on its own in
    ``model_error_estimate`` (same keys)."""
    state.gradient_model_used = used
    if used != "first_order":
        state.model_error_estimate = {k: 0.0 for k in state.error_estimate}
        return state
    model: dict = {}
    for key in _MODEL_KEYS:
        mine = _value(state, key)
        if reference is not None and reference.status == "ok":
            ref = _value(reference, key)
            model[key] = abs(mine - ref) + reference.error_estimate.get(key, 0.0)
        elif reference is not None:
            model[key] = float("nan")
        else:
            model[key] = MODEL_BOUND * rel * rel * abs(mine)
    state.model_error_estimate = model
    state.error_estimate = {k: v + model.get(k, 0.0) for k, v in state.error_estimate.items()}
    if reference is not None and reference.status != "ok":
        state.message += f"; no modelling-error estimate (the full model: {reference.message})"
    return state


def _krylov_failure_as_status(func):
    """``func`` (an entry point returning a ``StaticState``) with a Krylov solve that stops
    short of its residual (``krylov.KrylovNotConverged``) returned as status "not_converged"
    and the solver's message, not raised out of the API.  Found by a random audit: -94.4 %
    linear ramp of 6.1 kPa, h = 261 um, L = 262 um (G down to 0.056 of the mean over the
    whole half of the domain beyond L), where the modulus' GMRES stalls near a residual of
    1e-6 (7e-7 after 400 products, unrestarted too) against the 1e-7 … 1e-8 the tolerance
    asks; the arctan profile of the same scene converges."""
    import functools

    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        t0 = time.perf_counter()
        try:
            return func(*args, **kwargs)
        except KrylovNotConverged as exc:
            out = _failed(f"{exc}: the full model's Krylov solve stalls on this scene, no "
                          "result at this tolerance")
            out.status = "not_converged"
            out.wall_time_s = time.perf_counter() - t0
            return out

    return wrapper


@single_blas_thread
@_krylov_failure_as_status
def solve_equilibrium(scene: StaticScene, *, tolerance: float = 1e-8,
                      angle_tolerance_rad: float = DEFAULT_ANGLE_TOLERANCE,
                      fft_options: dict | None = None, max_iterations: int = 30,
                      initial: tuple | None = None, hessian: np.ndarray | None = None,
                      gradient_model: str = "auto", model_error: bool = True,
                      keep: dict | None = None) -> StaticState:
    """Contact angles minimising E_total(theta_l, theta_r) [Edef], uniform or graded substrate.

    ``gradient_model``: "auto" (default: ``resolve_gradient_model``), "first_order" (the
    paper's expansion) or "full" (all orders in a); the record says which was used
    (``gradient_model_used``).  A first-order result carries its modelling error in
    ``model_error_estimate`` (added to ``error_estimate``): when asked for explicitly, from a
    full-model solve of the same scene; with ``model_error=False`` the
    a-priori bound MODEL_BOUND (|a|/mean)^2 |value| instead, no second solve.
    Uniform layers and the full models go through load bases (``_equilibrium_on_bases``),
    the expansion through the quasi-Newton iteration on states.  ``initial``: angles to start
    from (warm start); ``hessian``: the expansion's previous Hessian.  Non-finite or
    non-positive parameters give status "failed"; no convergence "not_converged".
    ``keep``: a dict that receives the solve's problem as ``keep["problem"]`` (its load bases
    and Krylov solutions), for ``driving_force`` of the same state to start from.
    """
    try:
        used = resolve_gradient_model(scene, gradient_model, tolerance)
    except ValueError as exc:
        return _failed(str(exc))
    options = dict(angle_tolerance_rad=angle_tolerance_rad, fft_options=fft_options,
                   max_iterations=max_iterations, gradient_model=gradient_model,
                   model_error=model_error, used=used)
    state = _solve_at(scene, tolerance, initial=initial, hessian=hessian, keep=keep, **options)
    # a graded equilibrium whose Delta theta estimate is far above what the tolerance asks
    # for is solved again at a tighter one (from its angles), at most REFINEMENTS times
    solved_at = tolerance
    for _ in range(REFINEMENTS):
        est = math.degrees(_discretisation_estimate(state, "delta_theta_rad"))
        factor = (CORNER_ESTIMATE_FACTOR if _corners_sampled(state, scene)
                  else COARSE_ESTIMATE_FACTOR)
        if not (state.status == "ok" and used != "uniform"
                and est > factor * tolerance
                and solved_at * REFINE_FACTOR >= MIN_REFINED_TOLERANCE):
            break
        finer_keep = {} if keep is not None else None
        finer = _solve_at(scene, solved_at * REFINE_FACTOR,
                          initial=(state.theta_left_rad, state.theta_right_rad), hessian=None,
                          keep=finer_keep, **options)
        if finer.status != "ok":
            break
        solved_at *= REFINE_FACTOR
        finer.wall_time_s += state.wall_time_s
        finer.n_evaluations += state.n_evaluations
        finer.message += (f"; solved again at tolerance {solved_at:g}: the Delta theta estimate "
                          f"at {solved_at / REFINE_FACTOR:g} was {est:.2g} deg, "
                          f"{est / tolerance:.2g} x the tolerance")
        if keep is not None:
            keep.update(finer_keep)
        state = finer
    return _note_coarse_estimate(state, scene, tolerance)


def _discretisation_estimate(state: StaticState, key: str) -> float:
    """The error estimate of ``key`` without the first-order modelling part."""
    return (float(state.error_estimate.get(key, 0.0))
            - float(state.model_error_estimate.get(key, 0.0)))


def _solve_at(scene: StaticScene, tolerance: float, *, initial, hessian, keep, used: str,
              gradient_model: str, model_error: bool, **options) -> StaticState:
    """One equilibrium of ``solve_equilibrium`` at one tolerance, with the first-order
    model's modelling error; no refinement."""
    kwargs = dict(options, tolerance=tolerance, initial=initial, hessian=hessian)
    model = "full" if used == "full" else "first_order"
    problem = None
    if keep is not None:
        try:
            problem = keep["problem"] = _Problem(scene, tolerance, options["fft_options"], model,
                                                 cold_start=initial is None)
        except ValueError as exc:
            return _failed(str(exc))
    state = _solve_equilibrium_model(scene, gradient_model=model, problem=problem, **kwargs)
    reference = None
    if used == "first_order" and gradient_model == "first_order" and model_error and state.status == "ok":
        kwargs.update(initial=(state.theta_left_rad, state.theta_right_rad), hessian=None)
        reference = _solve_equilibrium_model(scene, gradient_model="full", **kwargs)
        state.wall_time_s += reference.wall_time_s
        state.n_evaluations += reference.n_evaluations
    return _with_model_error(state, reference, relative_variation(scene), used)


# a graded equilibrium's Delta theta estimate (discretisation part) beyond this many times the
# tolerance (in degrees) is named in the message: on smooth profiles it is 1-20 tol (measured
# from 1e-3 to 1e-8, docs/method.md 17), on the linear ramp up to 3e4 tol before its slope
# jumps were treated (``profile_kinks``), now 36 tol at 1e-6 and up to 5e3 tol at the loose
# tolerances whose coarsest grid cannot treat them
COARSE_ESTIMATE_FACTOR = 100.0
# ... and is then solved again at REFINE_FACTOR x the tolerance, at most REFINEMENTS times and
# not below MIN_REFINED_TOLERANCE (the message says what is left beyond that)
REFINE_FACTOR = 0.1
REFINEMENTS = 1
MIN_REFINED_TOLERANCE = 1e-9
# ... or already above CORNER_ESTIMATE_FACTOR x the tolerance where a linear ramp's corners are
# sampled, not corrected (``_corners_sampled``): their grid differences are erratic, so the
# estimate says little about the error and the next grid is cheap to ask.  A threshold audit
# (docs/method.md 17): 0.84 % of 46.6 mN/m on 697 Pa, L = 21.8 um within 1.3 coarse spacings of
# R = 32.2 um, tolerance 1e-5: 9.3e-4 deg (93 x the tolerance) for a true 3.1e-6 deg
CORNER_ESTIMATE_FACTOR = 10.0


def _kinks_near_a_line(positions, half_width: float, dx: float) -> bool:
    """Whether a slope jump at one of ``positions`` lies within ``profile_kinks.CLEAR_NODES``
    spacings ``dx`` of a contact line at +-``half_width`` (any one length unit), where the
    corrections leave it sampled."""
    from .profile_kinks import CLEAR_NODES

    return any(abs(xj - xl) < CLEAR_NODES * dx for xj in positions
               for xl in (-half_width, half_width))


def _corners_sampled(state: StaticState, scene: StaticScene) -> bool:
    """Whether a linear ramp's slope jumps at x = +-L are sampled rather than corrected on this
    state's grids: within ``profile_kinks.CLEAR_NODES`` spacings of a contact line on the
    coarsest grid (a quarter of the points), or in the modulus' first-order expansion."""
    grad = scene.gradient
    if grad is None or grad.profile != "linear" or grad.amplitude == 0.0:
        return False
    if grad.property == "shear_modulus" and state.gradient_model_used == "first_order":
        return True
    dx_coarse = 4.0 * state.domain_width_m / max(state.grid_points, 1)
    return _kinks_near_a_line((-grad.length_m, grad.length_m), state.contact_half_width_m,
                              dx_coarse)


def _note_coarse_estimate(state: StaticState, scene: StaticScene,
                          tolerance: float) -> StaticState:
    """Say so in the message (in place; the status stays) when the Delta theta estimate is far
    above what the tolerance asks for, with the reason where it is known: the linear ramp's
    slope jumps at x = +-L.  The full models and the surface energy's expansion correct them
    (``profile_kinks``) except on a grid too coarse to separate a jump from a contact line
    (five nodes); the modulus' expansion and its moving model sample them (their products
    have kinks there: the error falls like dx^2 and erratically, with where +-L falls between
    the nodes)."""
    if state.status != "ok" or scene.gradient is None or scene.gradient.amplitude == 0.0:
        return state
    est_deg = math.degrees(_discretisation_estimate(state, "delta_theta_rad"))
    if not est_deg > COARSE_ESTIMATE_FACTOR * tolerance:
        return state
    # elsewhere the ramp's corners are not the reason (a random audit: -63 % of 54.2 mN/m,
    # L = 70 um = 4.8 R, on 432 Pa, h = 210 um, named them with the corners 15 coarse spacings
    # from the lines)
    corners_sampled = _corners_sampled(state, scene)
    why = ("the linear profile's slope jumps at x = +-L: within five grid spacings of a "
           "contact line on the coarser grids, or in the modulus' first-order expansion, they "
           "are sampled, not corrected (erratic O(dx^2) convergence there; a tighter "
           "tolerance, the full model or a smooth profile, arctan or tanh, converges to the "
           "tolerance)"
           if corners_sampled
           else "the grid rule's order of convergence does not hold on this scene's grids")
    state.message += (f"; note: the Delta theta error estimate {est_deg:.2g} deg is "
                      f"{est_deg / tolerance:.2g} x the tolerance: {why}")
    return state


@single_blas_thread
@_krylov_failure_as_status
def evaluate_state(scene: StaticScene, theta_left_rad: float, theta_right_rad: float, *,
                   tolerance: float = 1e-8, fft_options: dict | None = None,
                   gradient_model: str = "auto", model_error: bool = True) -> StaticState:
    """Energies and surface profile of the state (theta_l, theta_r) [Edef], no minimising;
    ``gradient_model`` and the first-order model's error as ``solve_equilibrium``."""
    try:
        used = resolve_gradient_model(scene, gradient_model, tolerance)
    except ValueError as exc:
        return _failed(str(exc))
    kwargs = dict(tolerance=tolerance, fft_options=fft_options)
    state = _evaluate_state_model(scene, theta_left_rad, theta_right_rad,
                                  gradient_model="full" if used == "full" else "first_order",
                                  **kwargs)
    reference = None
    if used == "first_order" and gradient_model == "first_order" and model_error and state.status == "ok":
        reference = _evaluate_state_model(scene, theta_left_rad, theta_right_rad,
                                          gradient_model="full", **kwargs)
        state.wall_time_s += reference.wall_time_s
    return _with_model_error(state, reference, relative_variation(scene), used)


# --------------------------------------------------------------------------------------------
# the static driving force
# --------------------------------------------------------------------------------------------

DRIVING_SHIFT = 1e-3          # central-difference step in X, units of h (as the dynamics)


#: the driving force's shifted states of the full models as single-load solves (the state's
#: load, started from the load basis's solutions combined: ``Substrate.shift_warm``) instead
#: of five-load bases; the five-load path stays as the oracle of the tests
SHIFT_SINGLE_LOAD = True


def _single_load(problem: _Problem) -> bool:
    return SHIFT_SINGLE_LOAD and problem.uses_bases and problem.substrate.solves_single_loads


def _energy_shifted(problem: _Problem, grid: Grid, theta_l: float, theta_r: float,
                    shift: float) -> float:
    """The minimised functional (nondimensional) of the state with the droplet moved by
    X = ``shift`` relative to the gradient (the profile is g~(x + X)), on ``grid``."""
    if not problem.uses_bases:
        return problem.fields(theta_l, theta_r, grid, shift=shift).functional(problem.functional)
    nd = problem.nd
    base, base_slope = problem.graded.profile, problem.graded.slope
    # the profile's slope jumps move with it (g~(x + X) has them at x_j - X)
    graded = dataclasses.replace(
        problem.graded, profile=lambda x: base(np.asarray(x) + shift),
        slope=None if base_slope is None else (lambda x: base_slope(np.asarray(x) + shift)),
        kinks=tuple((xj - shift, jump) for xj, jump in problem.graded.kinks))
    arc = droplet_arc(theta_l, theta_r, nd.area, nd.gamma)
    settings = BasisSettings(grid.n, grid.m, problem.kink_tension, problem.solver_tol,
                             problem.modulus_nodes())
    c = load_coefficients(theta_l, theta_r, nd.gamma, arc.pressure)
    # the angles are held: on the graded modulus one Krylov system, the state's own load,
    # instead of the basis's five (``_single_load``)
    single = _single_load(problem)
    warm = problem.substrate.shift_warm(problem.warm) if single else problem.warm
    b = build_basis(nd, graded, arc.half_width, settings, problem.fft_factory, warm=warm,
                    combination=c if single else None)
    problem.basis_solves += 1
    if single:
        c = np.ones(1)
    e_el, e_s, _, fields = b.energies(c, keep=True)
    f = energy_functional(problem.functional)
    return f.value(e_el, e_s, nd.gamma * arc.arc_length,
                   b.work_of_loads(c) if f.uses_work else float("nan"),
                   nd.gamma * _basis_arc(b, c, fields, nd) if f.uses_deformed_arc
                   else float("nan"))


@single_blas_thread
def driving_force(scene: StaticScene, state: StaticState, *, tolerance: float = 1e-8,
                  fft_options: dict | None = None,
                  problem: "_Problem | None" = None) -> tuple[float, float]:
    """The force along +x on the resting droplet, -dE/dX [N/m] with E the scene's functional
    (E_total [Edef], the free energy E_total - W or the deformed-arc energy:
    ``scene.energy_functional``), at the static
    equilibrium ``state`` (its angles held, the droplet moved by X relative to the gradient),
    with the same model as the state (``state.gradient_model_used``), and its error estimate.

    Central difference over X = +-1e-3 h with the shift on the smooth profile; the error is the
    Richardson extrapolation over the grids with 1/2 and 1/4 of the points, the periodic-image
    bound and the difference's own X^2 error (from the coarsest grid's difference over 2X).
    This is the force the asymmetry stands for, and the slow limit of the moving droplet's
    release rate per unit speed.  A uniform layer has F = 0 exactly.  ``problem``:
    the state's own (``solve_equilibrium(keep=...)``: same scene, tolerance and model), whose
    Krylov solutions at the state's R start the shifted solves (O(X) off; the solve at -X
    from 2 x(0) - x(+X), O(X^2) off: ``starts.reflect_starts``); measured at 90 % of 10 kPa,
    tolerance 1e-3: 87 GMRES products -> 42, 8.1 s -> 4.1 s.  The shifted states of the full
    models are single-load solves of the state's own load (``SHIFT_SINGLE_LOAD``), started
    from the basis's solutions combined (``Substrate.shift_warm``): 2.6-5.7x faster again
    (docs/method.md 11).
    """
    used = state.gradient_model_used
    if used == "uniform" or state.status != "ok":
        return (0.0, 0.0) if used == "uniform" else (float("nan"), float("nan"))
    if problem is None:
        problem = _Problem(scene, tolerance, fft_options, used)
    tl, tr = state.theta_left_rad, state.theta_right_rad
    values = []
    arc = droplet_arc(tl, tr, problem.nd.area, problem.nd.gamma)
    r = arc.half_width
    if _single_load(problem):
        # the unshifted solutions of the state's load: the bases' at R, combined
        c = load_coefficients(tl, tr, problem.nd.gamma, arc.pressure)
        problem.substrate.shift_warm(problem.warm, r, c)
    for grid in (problem.grid, problem.grid.coarsened(), problem.grid.coarsened().coarsened()):
        unmoved = snapshot(problem.warm)
        ep = _energy_shifted(problem, grid, tl, tr, DRIVING_SHIFT)
        reflect_starts(problem.warm, r, unmoved)        # -X starts from 2 x(0) - x(+X)
        em = _energy_shifted(problem, grid, tl, tr, -DRIVING_SHIFT)
        values.append(-(ep - em) / (2.0 * DRIVING_SHIFT))
    # the central difference's own error, F^(3) X^2/6, does not fall with the grid: measured
    # on the coarsest grid from the difference over 2X (a third of F(2X) - F(X)); with a
    # profile of L = 5 um it was 4.6e-6 of F, 2.4x the grids' estimate
    coarsest = problem.grid.coarsened().coarsened()
    wide_step = _force_by_shifts(problem, coarsest, tl, tr, 2.0 * DRIVING_SHIFT)
    step_err = abs(wide_step - values[2]) / 3.0
    angles_err = _force_angles_error(problem, coarsest, state, values[2])
    scale = scene.shear_modulus_Pa * scene.thickness_m       # force per length, units G h
    r = state.contact_half_width_m / scene.thickness_m
    sampled = problem.corners_sampled(r, r / coarsest.m)
    err = (float(problem.three_grid_error(*values, sampled))
           + problem.edge_amplitude * abs(values[0])
           + step_err + angles_err)
    return values[0] * scale, err * scale + abs(state_model_force_error(state, values[0] * scale))


def _force_by_shifts(problem: _Problem, grid: Grid, theta_l: float, theta_r: float,
                     step: float) -> float:
    """-dE/dX by the central difference over X = +-``step`` (nondimensional), angles held."""
    return -(_energy_shifted(problem, grid, theta_l, theta_r, step)
             - _energy_shifted(problem, grid, theta_l, theta_r, -step)) / (2.0 * step)


def _force_angles_error(problem: _Problem, grid: Grid, state: StaticState,
                        force: float) -> float:
    """What the errors of the state's angles carry into its driving force (nondimensional):
    ``angles_error`` of the force by central shifts on the coarsest grid, whose force is
    ``force``.  The force is evaluated at the state's angles, not at the exact equilibrium:
    on a ramp whose corners sit 4 um from the contact lines (49.5 % of 54.8 mN/m, 3.63 kPa,
    tolerance 1e-3) the angles moved the force by 4.0e-6 N/m of the 4.2e-5 it was off, and
    the grids' estimate (2.8e-5) fell 1.5x short without this term (docs/method.md 12)."""
    # the discretisation's share: a first-order state's modelling error reaches the force
    # through ``state_model_force_error``
    errors = [_discretisation_estimate(state, k) for k in ("theta_left_rad", "theta_right_rad")]
    return angles_error(lambda tl, tr: _force_by_shifts(problem, grid, tl, tr, DRIVING_SHIFT),
                        (state.theta_left_rad, state.theta_right_rad), errors, force)


def angles_error(value_at, angles, errors, base: float) -> float:
    """sum_i |d value/d theta_i| err(theta_i) for a quantity computed at the angles
    ``angles`` = (theta_l, theta_r) [rad] whose errors are ``errors``: slopes from one-sided
    differences ``value_at(theta_l', theta_r')`` - ``base`` (``base`` = the value at
    ``angles``) over steps of the angle's own error, held in [``_ANGLE_STEP_MIN``,
    ``_ANGLE_STEP_MAX``] and taken inward next to pi.  The static driving force
    (``_force_angles_error``) and the speed (``dynamics``) are evaluated at the resting
    state's angles and carry their errors this way."""
    err = 0.0
    for i, e in enumerate(errors):
        if not (math.isfinite(e) and e > 0.0):
            continue
        d = min(max(e, _ANGLE_STEP_MIN), _ANGLE_STEP_MAX)
        if angles[i] + d >= math.pi - _ANGLE_STEP_MAX:          # step into the droplet states
            d = -d
        moved = value_at(angles[0] + d * (i == 0), angles[1] + d * (i == 1))
        err += abs(moved - base) / abs(d) * e
    return err


#: the angle steps of ``angles_error`` (rad): below the smallest the difference of two
#: central differences in X would be rounding; the largest keeps the slope local (a larger
#: error is carried by the slope over it)
_ANGLE_STEP_MIN = 1e-5
_ANGLE_STEP_MAX = 1e-2


def state_model_force_error(state: StaticState, force: float) -> float:
    """A first-order state's modelling error carried to its driving force: the force scales
    with the asymmetry it stands for, so its relative modelling error is that of Delta theta."""
    model = state.model_error_estimate.get("delta_theta_rad", 0.0)
    dth = abs(state.delta_theta_rad)
    return abs(force) * model / dth if dth > 0 and model else 0.0
