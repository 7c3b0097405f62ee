"""Equilibrium of a droplet on a uniform soft layer: minimise E_total(theta_l, theta_r) [Edef].

Public entry points (SI in, SI out):

* ``evaluate_state(scene, theta_left_rad, theta_right_rad)``: energies and surface profile of a
  prescribed state, no minimising;
* ``solve_equilibrium(scene)``: the contact angles that minimise the total energy.

Both return a ``StaticState`` record (SciPy ``OptimizeResult`` style: values plus ``status`` and
``message``), with an ``error_estimate`` dict of absolute errors in the same SI units.

Error estimates are honest a-posteriori ones: every energy is recomputed on grids with half and
a quarter of the points (same domain), and the fine-grid error is extrapolated with the observed
order (``numerics.resolution.richardson_error``; the energies converge at third order); the
periodic-image error is bounded by the relative field amplitude at the domain edge times the
energy.  The angle error is obtained the same way from the Newton corrections that the coarser
grids' energy gradients would make at the fine grid's minimum, plus the minimiser's last step,
plus the move of the minimum on a domain twice as wide (the asymmetry is more sensitive to the
periodic images than the energies are).

Minimiser: quasi-Newton iteration in (theta_l, theta_r): a finite-difference Hessian (2e-3 rad
stencil) at the start, BFGS updates from the central-difference gradients (1e-5 rad) after; the
grid follows R so that E_total is a smooth function of the angles.  About 30 energy evaluations.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from ..numerics.fft import real_fft
from ..numerics.krylov import single_blas_thread
from ..numerics.resolution import choose_resolution, richardson_error
from .geometry import droplet_arc
from .params import StaticScene
from .profiles import PROFILES, profile_values
from .state import (GradedModulus, GradedTension, Grid, Nondim, StateFields, contact_tensions,
                    evaluate)

HESSIAN_STEP = 2e-3            # rad
GRADIENT_STEP = 1e-5           # rad
DEFAULT_ANGLE_TOLERANCE = math.radians(1e-6)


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
    _profile: tuple | None = field(default=None, repr=False)
    _hessian: np.ndarray | None = field(default=None, repr=False)   # nondimensional, for warm starts

    @property
    def delta_theta_rad(self) -> float:
        return self.theta_right_rad - self.theta_left_rad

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
    h, g = scene.thickness_m, scene.shear_modulus_Pa
    return Nondim(sigma=scene.surface_energy_N_m / (g * h), k2=scene.surface_stiffness_k2,
                  gamma=scene.surface_tension_N_m / (g * h), area=scene.area_m2 / h**2)


def _failed(message: str, theta_l=float("nan"), theta_r=float("nan")) -> StaticState:
    nan = float("nan")
    return StaticState(theta_l, theta_r, nan, nan, nan, nan, nan, nan, nan, nan, nan,
                       error_estimate={}, status="failed", message=message)


GRADIENT_MODELS = ("first_order", "full")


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
        return GradedModulus(grad.amplitude / g, profile, model, slope)
    return GradedTension(grad.amplitude / (g * h), profile, model, slope)


class _Problem:
    """E_total(theta_l, theta_r) of one scene on a fixed grid, counting evaluations."""

    def __init__(self, scene: StaticScene, tolerance: float, fft_options: dict | None,
                 gradient_model: str = "first_order"):
        self.scene = scene
        self.nd = nondimensional(scene)
        self.graded = graded_tension(scene, gradient_model)
        self.tolerance = tolerance
        opts = dict(fft_options or {})
        self.fft_factory = lambda n: real_fft(n, **opts)
        self.n_evaluations = 0
        self.warm: dict = {}              # previous state's full-model solution, per grid
        r90 = droplet_arc(math.pi / 2, math.pi / 2, self.nd.area, self.nd.gamma).half_width
        length = scene.gradient.length_m / scene.thickness_m if self.graded else math.inf
        # a full-model graded surface energy: the contact lines see their local tensions (the
        # inner scale and the kink widths follow the smaller one), the fields decay on the
        # scale of the larger tension far away
        self.kink_tension = None
        sig_fine = sig_decay = self.nd.sigma
        if isinstance(self.graded, GradedTension) and self.graded.model == "full":
            self.kink_tension = min(contact_tensions(self.nd, self.graded, r90))
            sig_fine, sig_decay = self.kink_tension, self.nd.sigma + abs(self.graded.amplitude)
        factor = 1.0
        for _ in range(4):
            self.resolution = choose_resolution(sig_fine, self.nd.k2 * sig_fine, r90, tolerance,
                                                domain_factor=factor, profile_length=length,
                                                decay_sigma=sig_decay,
                                                decay_kappa=self.nd.k2 * sig_decay)
            probe = self.fields(math.pi / 2, math.pi / 2)
            if probe.edge_amplitude < tolerance:
                break
            factor *= 2.0
        self.edge_amplitude = probe.edge_amplitude

    @property
    def grid(self) -> Grid:
        return Grid(self.resolution.n, self.resolution.m)

    def fields(self, theta_l, theta_r, grid: Grid | None = None, volume=False, keep=False,
               rheology=None, shift=0.0, work_check=False) -> StateFields:
        self.n_evaluations += 1
        grid = grid or self.grid
        return evaluate(self.nd, theta_l, theta_r, grid, self.fft_factory,
                        volume=volume, fields=keep, graded=self.graded, rheology=rheology,
                        shift=shift, work_check=work_check, kink_tension=self.kink_tension,
                        warm=self.warm.setdefault(grid.n, {}))

    def energy(self, x, grid: Grid | None = None) -> float:
        return self.fields(x[0], x[1], grid).energy_total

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
            status="ok", message="", dtheta_error: float | None = None) -> StaticState:
    """Energies, profile and error estimates of a state on the fine and the coarse grid."""
    scene, nd = problem.scene, problem.nd
    h = scene.thickness_m
    e_scale = scene.shear_modulus_Pa * h * h      # J/m per nondimensional energy
    fine = problem.fields(theta_l, theta_r, volume=True, keep=True)
    grids = (problem.grid.coarsened(), problem.grid.coarsened().coarsened())
    coarse, coarser = (problem.fields(theta_l, theta_r, g, volume=True, keep=True) for g in grids)
    edge = problem.edge_amplitude

    def err(name):
        values = [getattr(f, name) for f in (fine, coarse, coarser)]
        return float(richardson_error(*values)[0] + edge * abs(values[0])) * e_scale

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
    }
    errors["delta_theta_rad"] = (angle_errors[0] + angle_errors[1] if dtheta_error is None
                                 else dtheta_error)
    for side, idx in (("left", 0), ("right", 1)):
        heights = [f.w[f.line_nodes[idx]] for f in (fine, coarse, coarser)]
        errors[f"ridge_height_{side}_m"] = float(richardson_error(*heights)[0]
                                                 + edge * abs(heights[0])) * h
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
        domain_width_m=problem.grid.n * fine.dx * h, _profile=profile)


@single_blas_thread
def evaluate_state(scene: StaticScene, theta_left_rad: float, theta_right_rad: float, *,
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


@single_blas_thread
def solve_equilibrium(scene: StaticScene, *, tolerance: float = 1e-8,
                      angle_tolerance_rad: float = DEFAULT_ANGLE_TOLERANCE,
                      fft_options: dict | None = None, max_iterations: int = 30,
                      initial: tuple | None = None, hessian: np.ndarray | None = None,
                      gradient_model: str = "first_order") -> StaticState:
    """Contact angles minimising E_total(theta_l, theta_r) [Edef], uniform or graded substrate.

    Quasi-Newton iteration from theta_l = theta_r = 90 deg (or ``initial``, with the Hessian of a
    previous solve, ``state._hessian``, as warm start for sweeps along a); converged when the step
    is below ``angle_tolerance_rad`` / 4.  Non-finite or non-positive parameters give status
    "failed"; no convergence within ``max_iterations`` gives "not_converged".
    """
    t0 = time.perf_counter()
    try:
        problem = _Problem(scene, tolerance, fft_options, gradient_model)
    except ValueError as exc:
        return _failed(str(exc))
    x = np.array(initial if initial is not None else (math.pi / 2, math.pi / 2), dtype=float)
    hess = np.array(hessian, dtype=float) if hessian is not None else problem.hessian(x)
    status, message = "not_converged", f"no convergence in {max_iterations} Newton steps"
    step = np.full(2, np.inf)
    g = problem.gradient(x)
    for it in range(max_iterations):
        if not np.all(np.linalg.eigvalsh(hess) > 0):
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
    if status == "failed":
        out = _failed(message, *x)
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
