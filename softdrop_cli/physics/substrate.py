"""The substrate variants behind one interface: a uniform layer, a graded surface energy, a
graded shear modulus.

Every variant answers the same two questions on one grid (``GridSetup``), nondimensional as
``state`` (lengths / h, stresses / G, energies / (G h^2)):

* ``respond(grid, loads, ...)``: the layer's surface response (u^, w^ and their analytic kink
  parts) to the droplet's loads, with the elastic energy in the variant's own form and, on a
  travelling layer (``rheology``), the dissipation and the rate of work of the loads
  (a ``LayerResponse``);
* ``unit_responses(grid, loads, ...)``: the responses to the five unit loads at one contact
  half-width and the elastic energy as a function of a response (a ``UnitResponses``, from
  which ``basis`` builds the quadratic form) -- for the variants that are linear in the loads
  at fixed contact lines (the uniform layer and the full, all-orders models).

``state.evaluate`` does what is common (geometry, loads, physical-space fields, the solid and
liquid energies, W); ``basis.build_basis`` the same for a load basis.  A new variant is one new
class here.  The equations are in docs/model.md (sections 4-10); the discretisation in
docs/method.md.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from . import energy, layer
from .full_modulus import (MODULUS_COARSENING, elastic_energy_modulus,
                           elastic_energy_modulus_many, full_modulus_correction,
                           full_modulus_corrections)
from .full_tension import (elastic_energy_local, elastic_energy_local_many,
                           elastic_energy_local_matrix, seam_energy_weight, seam_taper,
                           seam_tapered_profile, solve_full_tension, solve_full_tension_many)
from .loads import ContactLoads, line_phases
from .perturbation import graded_tension_loads
from .profile_kinks import ProfileKinks
from .stiffness import first_order_surface_fields, seam_window, stiffness_first_order
from .stiffness_moving import moving_stiffness_first_order
from .surface import SingularParts, _kink_denominators


@dataclass
class GridSetup:
    """One periodic grid at one contact half-width R = m dx: the contact lines on the nodes
    n/2 -+ m, wavenumbers s_k = 2 pi k / (n dx), the kink widths (p_n, p_t), the FFT, and a
    cache of kink shapes shared by every field on this grid."""

    n: int
    m: int
    dx: float
    p_normal: float
    p_tangential: float
    fft_factory: object
    cache: dict = field(default_factory=dict)

    def __post_init__(self):
        self.r = self.m * self.dx
        self.big_x = self.n * self.dx
        self.ds = 2.0 * np.pi / self.big_x
        self.nk = self.n // 2 + 1
        self.s = self.ds * np.arange(self.nk)
        self.s.flags.writeable = False        # shared by every transform of the grid (memoised)
        self.x = self.dx * (np.arange(self.n) - self.n // 2)
        self.fft = self.fft_factory(self.n)
        # x_0 = -X/2, and f(x_j) = inverse(f^ / dx)
        self.phase = (-1.0) ** np.arange(self.nk) / self.dx


@dataclass
class LayerResponse:
    """The layer's answer to one state's loads on one grid (nondimensional).

    ``loads``: the loads the layer carries (the droplet's, plus the O(a) loads of a first-order
    graded tension); ``t_hat``, ``n_hat``: their transforms (None where the model has no such
    split); ``tension``: Upsilon on the grid (or the number sigma), the solid energy's weight;
    ``energy_elastic`` the variant's elastic energy, ``energy_elastic_volume`` the volume form
    (nan when not asked for), ``energy_elastic_boundary`` the Clapeyron form (differs at O(a^2)
    on a first-order modulus: a truncation indicator); ``drag_paper``, ``drag_work``: [Psolid2]
    and the loads' work rate, both / (v G h), on a travelling layer (0 in statics)."""

    loads: ContactLoads
    t_hat: np.ndarray | None
    n_hat: np.ndarray | None
    u_hat: np.ndarray
    w_hat: np.ndarray
    parts: SingularParts
    tension: object
    energy_elastic: float
    energy_elastic_volume: float = float("nan")
    energy_elastic_boundary: float = float("nan")
    drag_paper: float = 0.0
    drag_work: float = 0.0
    fourth_order: bool = True     # the solid energy's end terms to xi^2 log^2 xi
    tension_kinks: object = None  # (ProfileKinks, a): the solid energy's kink corrections
    seam_weight: np.ndarray | None = None  # a omega: E_solid += dx sum(a omega u) (seam taper)


#: the graded surface energy's bases take their quadratic form from one Gram product and the
#: tails' polarisation (``full_tension.elastic_energy_local_matrix``) instead of 15 energies of
#: summed responses (``basis.polarised``, kept as the tests' oracle)
GRAM_QUADRATIC = True


@dataclass
class UnitResponses:
    """The five unit-load responses at one R (``items``: tuples (loads, t^, n^, u^, w^, parts)),
    the elastic energy of a response (``energy_of``; ``many`` evaluates a list at once), the
    solid energy's weight ``tension`` and the Krylov iterations spent."""

    items: list
    energy_of: object
    many: object = None
    tension: object = None
    iterations: int = 0
    quadratic: object = None      # () -> Q directly, when the variant has it cheaper
    fourth_order: bool = True
    tension_kinks: object = None  # (ProfileKinks, a): the solid energy's kink corrections
    seam_weight: np.ndarray | None = None  # a omega: E_solid += dx sum(a omega u) (seam taper)


class Substrate:
    """The interface every variant implements (the uniform layer's behaviour is the default).

    A variant has ``amplitude`` (0 for the uniform layer), ``model`` ("first_order" or "full")
    and ``kind`` (the graded property: "uniform", "surface_energy", "shear_modulus")."""

    # ---- what the static search needs to know of the variant ------------------------------
    @property
    def uses_load_bases(self) -> bool:
        """Linear in the loads at fixed contact lines, so solved through load bases."""
        return True

    def contact_tensions(self, nd, half_width: float):
        """(sigma(-R), sigma(+R)): the surface tensions the contact lines see."""
        return (nd.sigma, nd.sigma)

    def tension_range(self, nd, half_width: float):
        """(the smallest tension at the contact lines, the largest tension far away): the inner
        scale of the grid and the decay of the fields (``choose_resolution``), and the tension
        the kink widths follow (None: the mean)."""
        return nd.sigma, nd.sigma, None

    far_field_power = 1.0
    #: an energy linear in the far field (the graded surface energy's int Upsilon' u): the
    #: periodic-image check follows R* too (``statics._domain_shift``)
    far_field_linear = False

    @property
    def solves_single_loads(self) -> bool:
        """A state at fixed angles (the driving force's shifted states) can be solved for its
        own load alone, with the Krylov starts of ``shift_warm``: the full graded models."""
        return False

    def shift_warm(self, warm: dict, r: float | None = None, coefficients=None) -> dict:
        """The Krylov-start dict of the single-load solves of a state's own load (the driving
        force's shifted states, ``statics._energy_shifted``; ``solves_single_loads``); with
        ``r`` and ``coefficients`` it is first seeded with the load basis's solutions at r
        combined (``starts.seed_combination``)."""
        raise NotImplementedError(f"{type(self).__name__} does not solve single loads")

    @property
    def convergence(self):
        """(order, constant) of the discretisation error in dx the grid rule assumes
        (``numerics.resolution``): fourth order for the uniform layer and the first-order
        modulus model, the third-order rule for the full models and the graded surface energy
        (``fourth_order`` off)."""
        from ..numerics.resolution import CONVERGENCE_ORDER, ERROR_CONSTANT, THIRD_ORDER
        if not self.fourth_order or (self.model == "full" and self.amplitude != 0.0):
            return THIRD_ORDER
        return (CONVERGENCE_ORDER, ERROR_CONSTANT)

    #: the fourth-order contact-line numerics (the s^-4 kink term and the xi^2 log^2 xi end
    #: terms, docs/method.md 2-3); off for the graded surface energy
    fourth_order = True

    def solver_tolerance(self, tolerance: float) -> float:
        """Relative residual of the Krylov solves of the full models."""
        return 1e-12

    #: peak memory of an equilibrium per grid point of its finest grid, bytes: a bound with
    #: a margin over the measured peak (uniform layer: 3.8 KB at 262144 points;
    #: ``numerics.memory``, docs/method.md)
    memory_per_point_bytes = 6 * 1024

    # ---- the layer's answer ----------------------------------------------------------------
    def respond(self, g: GridSetup, nd, loads: ContactLoads, *, rheology=None, shift=0.0,
                volume=False, work_check=True, warm=None, solver_tol=1e-13) -> LayerResponse:
        modulus = _modulus(g, rheology)
        t_hat, n_hat = loads.transforms(g.s)
        u_hat, w_hat = layer.surface_response(g.s, t_hat, n_hat, nd.sigma, nd.kappa, modulus)
        parts = SingularParts.from_loads(loads, nd.sigma, nd.kappa, g.p_normal, g.p_tangential)
        return _uniform_energies(g, nd, loads, t_hat, n_hat, u_hat, w_hat, parts, nd.sigma,
                                 rheology, modulus, volume)

    def unit_responses(self, g: GridSetup, nd, loads, *, settings=None, warm=None) -> UnitResponses:
        response = layer.SurfaceResponse(g.s, nd.sigma, nd.kappa)
        items = []
        for ld in loads:
            t_hat, n_hat = ld.transforms(g.s)
            u_hat, w_hat = response(t_hat, n_hat)
            parts = SingularParts.from_loads(ld, nd.sigma, nd.kappa, g.p_normal, g.p_tangential)
            items.append((ld, t_hat, n_hat, u_hat, w_hat, parts))

        def energy_of(p):
            return energy.elastic_energy_boundary(g.ds, g.s, p[1], p[2], p[3], p[4], nd.sigma,
                                                  nd.kappa, p[0], g.nk)

        def quadratic():
            # [Eelastic_FT] is bilinear in (load, response): the body sum of all pairs in one
            # product, the analytic tails (scalar, quadratic in the loads) by polarisation
            s2 = g.s * g.s
            wts = energy.trapezoid_weights(g.nk) * (g.ds / (2.0 * np.pi))
            v = np.array([np.concatenate([it[3], it[4]]) for it in items])
            lv = np.array([np.concatenate([it[1] - nd.kappa * s2 * it[3],
                                           it[2] - nd.sigma * s2 * it[4]]) for it in items])
            w2 = np.concatenate([wts, wts])
            body = np.real((lv * w2) @ np.conj(v).T)
            body = 0.5 * (body + body.T)
            # the analytic tails beyond the last mode: their 5 x 5 matrix in one pass (equal to
            # the polarisation of ``discrete_tail`` to round-off, tests/test_energy)
            tails = energy.discrete_tail_matrix(items[0][0].half_width, g.s[g.nk - 1], g.ds,
                                                nd.sigma, nd.kappa)
            return body + tails
        return UnitResponses(items, energy_of, None, nd.sigma, 0, quadratic)


class UniformLayer(Substrate):
    """A uniform layer (docs/model.md 4-6; on a travelling layer 9): closed form per mode."""

    amplitude = 0.0
    model = "full"          # exact: nothing is expanded
    kind = "uniform"

    def __repr__(self):
        return "UniformLayer()"


UNIFORM = UniformLayer()


@dataclass(frozen=True)
class GradedTension(Substrate):
    """Upsilon(x) = sigma + amplitude g~(x) (nondimensional amplitude, in G h); ``profile(x)``
    returns g~ at positions x (in h), ``slope(x)`` its derivative g~'.  ``model``:
    "first_order" (the paper's O(a) expansion, ``perturbation``) or "full" (all orders,
    ``full_tension``)."""

    amplitude: float
    profile: object
    model: str = "first_order"
    slope: object = None
    kinks: tuple = ()                     # the profile's slope jumps ((x_j, J_j), ...), in h
    kind = "surface_energy"
    # the first-order expansion keeps the third-order numerics (two-term kinks, third-order
    # end terms and grid rule); the full model is fourth order when the profile's slope is
    # known (``full_fourth_order``: the sampled products' singularities are taken out,
    # docs/method.md 2, 9)
    fourth_order = False
    # measured peaks: 5.7 KB per point (first order, 131072 points), 5.1 KB (full)
    memory_per_point_bytes = 8 * 1024

    @property
    def full_fourth_order(self) -> bool:
        """The full model's contact-line numerics are fourth order (the s^-4 kink term, the
        xi^2 log^2 xi end terms, the product's singularities taken out: ``full_tension``)
        when the profile's slope is known."""
        return self.slope is not None

    def _profile_kinks(self, g, shift: float = 0.0):
        """The profile's slope jumps on grid ``g`` (``profile_kinks.ProfileKinks``, or None:
        a smooth profile, or none left to treat), once per grid and shift."""
        if not self.kinks:
            return None
        key = ("profile_kinks", self.kinks, float(shift))
        if key not in g.cache:
            half = 0.5 * g.big_x
            taper = seam_taper(half, g.r)
            g.cache[key] = ProfileKinks.on_grid(
                [(xj - shift, jump) for xj, jump in self.kinks], g.x, g.dx,
                lambda xx: seam_window(xx, half, taper), line_positions=(-g.r, g.r))
        return g.cache[key]

    def _line_slopes(self, r: float, shift: float = 0.0):
        """(g~'(-R), g~'(+R)) of the shifted profile, or None when the slope is unknown."""
        if self.slope is None:
            return None
        return tuple(float(v) for v in self.slope(np.array([-r, r]) + shift))

    @property
    def convergence(self):
        """The fourth-order rule for the full model (``full_fourth_order``), the third-order
        rule for the first-order expansion (docs/method.md 2, 5)."""
        from ..numerics.resolution import CONVERGENCE_ORDER, ERROR_CONSTANT, THIRD_ORDER
        if self.model == "full" and self.full_fourth_order:
            return (CONVERGENCE_ORDER, ERROR_CONSTANT)
        return THIRD_ORDER

    def solver_tolerance(self, tolerance):
        # as the modulus (GradedModulus.solver_tolerance), measured against solves 100x
        # tighter: at 60 % of 40 mN/m (tolerance 1e-5) a residual of 1e-5 x tolerance moves
        # Delta theta by 1e-4 of its error estimate, 1e-4 x tolerance by 5e-3, 1e-3 x by 6e-2
        # (docs/method.md 11); was 1e-12 at every tolerance.  With the fourth-order numerics
        # the estimate fell 6x (fewer points) and 1e-5 x tolerance moved Delta theta by
        # 3.6e-2 of it: now 1e-6 x tolerance
        return max(1e-14, min(1e-9, 1e-6 * tolerance))

    @property
    def uses_load_bases(self) -> bool:
        return self.model == "full"

    def contact_tensions(self, nd, half_width):
        if self.amplitude == 0.0:
            return (nd.sigma, nd.sigma)
        gv = self.profile(np.array([-half_width, half_width]))
        return tuple(float(nd.sigma + self.amplitude * v) for v in gv)

    def tension_range(self, nd, half_width):
        # the full model: the contact lines see their local tensions (the inner scale and the
        # kink widths follow the smaller one), the fields decay on the scale of the larger one
        if self.model != "full":
            return nd.sigma, nd.sigma, None
        fine = min(self.contact_tensions(nd, half_width))
        return fine, nd.sigma + abs(self.amplitude), fine

    # the solid energy holds int Upsilon' u dx, linear in the far field.  The full model's
    # seam taper is corrected (``seam_energy_weight``: the infinite line's -a int g~' u in place
    # of the taper's -a int (g~ w)' u), so its fields need to decay to the tolerance only, as
    # the uniform layer's (measured at -80 % tanh, tolerance 1e-6: Delta theta 1.2e-7 deg from
    # the domain of before, twice as wide; docs/method.md 9).  The first-order expansion keeps
    # the untapered profile, whose seam jump holds the same linear term: decay to
    # tolerance^2 (at 60 % the domain of the tolerance-1e-6 grid moved Delta theta 1.4e-4 deg)
    @property
    def far_field_power(self) -> float:
        return 1.0 if self.model == "full" else 2.0

    far_field_linear = True

    def _seam_weight(self, g, shift: float = 0.0):
        """a omega on the grid (``full_tension.seam_energy_weight``) of the shifted profile."""
        slope = None if self.slope is None else (lambda xx: self.slope(xx + shift))
        return self.amplitude * seam_energy_weight(lambda xx: self.profile(xx + shift), slope,
                                                   g.x, 0.5 * g.big_x, g.r)

    @property
    def solves_single_loads(self) -> bool:
        return self.model == "full"

    def shift_warm(self, warm, r=None, coefficients=None):
        from ..numerics.starts import seed_combination_per_load

        # the loads keep their own dicts (("tension", j)): the combined load gets a dict of
        # its own, whose load 0 is the combined one
        dest = warm.setdefault("combined", {})
        if r is not None:
            seed_combination_per_load([warm.get(("tension", j), {}) for j in range(5)],
                                      dest.setdefault(("tension", 0), {}), r, coefficients)
        return dest

    def respond(self, g, nd, loads, *, rheology=None, shift=0.0, volume=False, work_check=True,
                warm=None, solver_tol=1e-13):
        a = self.amplitude
        modulus = _modulus(g, rheology)
        if self.model == "full":
            # all orders in a; with ``rheology`` on the travelling layer (the bare stiffness
            # scaled by g(s)/G per mode, Upsilon(x) unchanged in the surface conditions)
            gx = seam_tapered_profile(lambda xx: self.profile(xx + shift), g.x, 0.5 * g.big_x, g.r)
            g_lr = self.profile(np.array([-g.r, g.r]) + shift)
            kinks = self._profile_kinks(g, shift)
            t_hat, n_hat = loads.transforms(g.s)
            full = solve_full_tension(g.x, g.dx, g.s, loads, nd.sigma, nd.k2, gx, g_lr, a,
                                      g.p_normal, g.p_tangential, g.fft, tol=solver_tol,
                                      cache=g.cache, warm=warm, modulus=modulus,
                                      slope_lr=self._line_slopes(g.r, shift), kinks=kinks)
            k_u, k_w = full.parts.spectra(g.s)
            u_hat, w_hat = k_u + full.rem_u, k_w + full.rem_w
            out = LayerResponse(loads, t_hat, n_hat, u_hat, w_hat, full.parts, nd.sigma + a * gx,
                                0.0, tension_kinks=None if kinks is None else (kinks, a),
                                seam_weight=self._seam_weight(g, shift))
            if rheology is not None:
                tensions = (nd.sigma + a * g_lr[0], nd.sigma + a * g_lr[1])
                out.energy_elastic, out.drag_paper, out.drag_work = \
                    energy.travelling_energy_local(g.s, u_hat, w_hat, modulus, t_hat, n_hat,
                                                   a * full.p_u, a * full.p_w, loads, tensions,
                                                   nd.k2, rheology.tau, rheology.exponent,
                                                   g.nk - 1)
            else:
                out.energy_elastic = elastic_energy_local(g.ds, g.s, u_hat, w_hat, full.parts,
                                                          g.nk - 1)
            out.energy_elastic_volume = out.energy_elastic_boundary = out.energy_elastic
            out.fourth_order = self.full_fourth_order
            return out
        # first order ([stressBCstatic] expanded in a): the O(1) response's curvatures load the
        # layer at O(a) (``perturbation``)
        t_hat, n_hat = loads.transforms(g.s)
        u_hat, w_hat = layer.surface_response(g.s, t_hat, n_hat, nd.sigma, nd.kappa, modulus)
        parts = SingularParts.from_loads(loads, nd.sigma, nd.kappa, g.p_normal, g.p_tangential,
                                         fourth=False)
        k_u, k_w = parts.spectra(g.s)
        curv = np.stack([-(g.s * g.s) * (u_hat - k_u), -(g.s * g.s) * (w_hat - k_w)]) * g.phase
        curv[:, -1] = 0.0
        curv_u, curv_w = g.fft.inverse(curv)
        gx = self.profile(g.x + shift)
        g_lr = self.profile(np.array([-g.r, g.r]) + shift)
        kinks = self._profile_kinks(g, shift)
        first = graded_tension_loads(g.x, g.dx, g.s, loads, parts, curv_u, curv_w, gx, g_lr[0],
                                     g_lr[1], nd.sigma, nd.k2, g.fft.forward, g.cache,
                                     kinks=kinks)
        loads = loads + first.loads.scaled(a)
        t_hat, n_hat = loads.transforms(g.s)
        t_hat = t_hat + a * first.t_extra
        n_hat = n_hat + a * first.n_extra
        u_hat, w_hat = layer.surface_response(g.s, t_hat, n_hat, nd.sigma, nd.kappa, modulus)
        parts = SingularParts.from_loads(loads, nd.sigma, nd.kappa, g.p_normal, g.p_tangential,
                                         extra_log_w=tuple(a * b for b in first.log_w),
                                         extra_log_u=tuple(a * b for b in first.log_u),
                                         fourth=False)
        out = _uniform_energies(g, nd, loads, t_hat, n_hat, u_hat, w_hat, parts,
                                nd.sigma + a * gx, rheology, modulus, volume)
        out.fourth_order = False
        out.tension_kinks = None if kinks is None else (kinks, a)
        return out

    def unit_responses(self, g, nd, loads, *, settings=None, warm=None):
        if self.model != "full":
            raise ValueError("load bases need the full model (first order is not linear in "
                             "the loads at fixed contact lines)")
        a = self.amplitude
        gx = seam_tapered_profile(self.profile, g.x, 0.5 * g.big_x, g.r)
        g_lr = self.profile(np.array([-g.r, g.r]))
        kinks = self._profile_kinks(g)
        warm = {} if warm is None else warm
        tol = 1e-12 if settings is None else settings.solver_tol
        items, iterations = [], 0
        # the unit loads' systems in lockstep: one batched pair of transforms per iteration
        sols = solve_full_tension_many(
            g.x, g.dx, g.s, list(loads), nd.sigma, nd.k2, gx, g_lr, a, g.p_normal,
            g.p_tangential, g.fft, tol=tol, cache=g.cache,
            warms=[warm.setdefault(("tension", j), {}) for j in range(len(loads))],
            slope_lr=self._line_slopes(g.r), kinks=kinks)
        for ld, sol in zip(loads, sols):
            iterations += sol.iterations        # products with the operator, per system
            k_u, k_w = sol.parts.spectra(g.s)
            items.append((ld, None, None, k_u + sol.rem_u, k_w + sol.rem_w, sol.parts))

        def energy_of(p):
            return elastic_energy_local(g.ds, g.s, p[3], p[4], p[5], g.nk - 1)

        def many(combos):
            return elastic_energy_local_many(g.ds, g.s, [c[3] for c in combos],
                                             [c[4] for c in combos], [c[5] for c in combos],
                                             g.nk - 1)

        def quadratic():
            return elastic_energy_local_matrix(g.ds, g.s, [it[3] for it in items],
                                               [it[4] for it in items], [it[5] for it in items],
                                               g.nk - 1)
        return UnitResponses(items, energy_of, many, nd.sigma + a * gx, iterations,
                             quadratic=quadratic if GRAM_QUADRATIC else None,
                             fourth_order=self.full_fourth_order,
                             tension_kinks=None if kinks is None else (kinks, a),
                             seam_weight=self._seam_weight(g))


#: the full modulus model's grid rule (``numerics.resolution``): third order, with the error
#: constant 0.125 instead of the third-order rule's 0.5 (dx 1.59x larger).  With the O(a^2)
#: s^-4 tail (``_second_order_tail``) its errors on the rule's grid were 4x below what the
#: rule was calibrated for (50 % of 5 kPa, tolerance 1e-3: Delta theta 2.4e-5 deg off on 4096
#: points).  Measured with 0.125, against finite elements or tolerance-1e-4 solves of the
#: rule of before: 50 % of 5 kPa 9e-6 deg off (estimate 3.1e-4) on 2048 points in 2.1 s
#: instead of 3.0 s; 90 % of 10 kPa 7.0e-5 (3.9e-4); 95 % of 5 kPa 1.7e-4 (7.3e-4) at
#: tolerance 1e-3 and 5e-6 (2.9e-5) at 1e-4; 60 % of 10 kPa on 20 mN/m 7.0e-5 (7.9e-4);
#: -40 % tanh on 2 kPa 6.9e-5 (2.3e-3) and 3.6e-5 (6.1e-5) at 1e-4 (docs/method.md 10)
MODULUS_THIRD_ORDER = (3.0, 0.125)


@dataclass(frozen=True)
class GradedModulus(Substrate):
    """G(x) = G (1 + amplitude g~(x)) (nondimensional amplitude, in units of the mean G);
    ``profile(x)`` returns g~ at positions x (in h), ``slope(x)`` its derivative.  ``model``:
    "first_order" (``stiffness``) or "full" (all orders)."""

    amplitude: float
    profile: object
    model: str = "first_order"
    slope: object = None
    kinks: tuple = ()                     # the profile's slope jumps ((x_j, J_j), ...), in h
    kind = "shear_modulus"

    @property
    def uses_load_bases(self) -> bool:
        return self.model == "full"

    @property
    def memory_per_point_bytes(self):
        # the z nodes of the modulus solvers: measured 205 KB per point (first order, 3072
        # points, 38 nodes) and 45 KB (full, 12288 points; its correction on a 4x coarser grid)
        return (64 if self.model == "full" else 300) * 1024

    @property
    def convergence(self):
        """The full model: third order in dx with a quarter of the third-order rule's error
        constant (``MODULUS_THIRD_ORDER``); first order: the fourth-order rule."""
        if self.model == "full" and self.amplitude != 0.0:
            return MODULUS_THIRD_ORDER
        return Substrate.convergence.fget(self)

    @property
    def solves_single_loads(self) -> bool:
        return self.model == "full"

    def shift_warm(self, warm, r=None, coefficients=None):
        from ..numerics.starts import seed_combination

        # one dict for every load set (block families keyed by their size): the combined
        # load's family is the size-1 one of the same dict
        if r is not None:
            seed_combination(warm.setdefault("modulus", {}), r, coefficients)
        return warm

    def solver_tolerance(self, tolerance):
        # the bases' energies enter the R model through differences over 1e-3 R, so the
        # solver's error in them must stay far below what that model resolves.  Measured
        # against solves 100x tighter (docs/method.md 11): at 1e-3 tolerance of the residual
        # Delta theta moves by 5e-5 of its error estimate at 90 % of 10 kPa (tolerance 1e-3)
        # and 3e-3 at 50 % of 5 kPa (1e-4); 1e-2 of it moved Delta theta by 0.1-0.15 of the
        # estimate.  (Was 1e-5 x tolerance: ~8 more GMRES iterations per basis at 90 %.)
        # With the O(a^2) s^-4 tail (``_second_order_tail``) the estimate at 90 % of 10 kPa
        # fell 20x and 1e-3 x tolerance moved Delta theta by 5.4e-2 of it: now 1e-4 x
        # tolerance (13.6 s against 11.8 s there; 2.9-3.7 s against 2.9-3.5 s at 50 % of 5 kPa)
        return max(1e-13, min(1e-7, 1e-4 * tolerance))

    def respond(self, g, nd, loads, *, rheology=None, shift=0.0, volume=False, work_check=True,
                warm=None, solver_tol=1e-13):
        a = self.amplitude
        profile = self.profile
        shifted = (lambda xx: profile(xx + shift))
        modulus = _modulus(g, rheology)
        t_hat, n_hat = loads.transforms(g.s)
        u_hat, w_hat = layer.surface_response(g.s, t_hat, n_hat, nd.sigma, nd.kappa, modulus)
        if rheology is not None:
            # first order, or (model "full") all orders: the rest of the series by GMRES
            moving = moving_stiffness_first_order(
                g.x, g.dx, g.s, loads, nd, shifted, rheology, fft_factory=g.fft_factory,
                check=work_check, full_amplitude=a if self.model == "full" else None,
                tol=solver_tol, warm=warm)
            u_hat = u_hat + a * moving.u_hat
            w_hat = w_hat + a * moving.w_hat
            parts = SingularParts.from_loads(loads, nd.sigma, nd.kappa, g.p_normal,
                                             g.p_tangential,
                                             extra_log_w=tuple(a * b for b in moving.log_w),
                                             extra_log_u=tuple(a * b for b in moving.log_u))
            # the a^0 terms are the uniform layer's
            e_el, drag_paper, drag_work = energy.travelling_energy_and_drag(
                g.s, t_hat, n_hat, u_hat, w_hat, modulus, loads, nd.sigma, nd.kappa,
                rheology.tau, rheology.exponent)
            e_el = moving.energy(a, e_el)
            drag_paper = moving.drag(a, drag_paper)
            # the loads' work rate less the frozen state's non-dissipative rate
            # (stiffness_moving)
            drag_work = (drag_work + a * moving.work_tail - 2.0 * moving.frozen_power_excess(a)
                         if work_check else np.nan)
            return LayerResponse(loads, t_hat, n_hat, u_hat, w_hat, parts, nd.sigma, e_el, e_el,
                                 np.nan, drag_paper, drag_work)
        if self.model == "full":
            # first order on this grid (surface fields only) ...
            kinks = tuple((xj - shift, jump) for xj, jump in self.kinks)
            u1, w1, _ = first_order_surface_fields(g.x, g.dx, g.s, [loads], nd, shifted,
                                                   g.fft_factory, kinks=kinks)
            u_hat = u_hat + a * u1[0]
            w_hat = w_hat + a * w1[0]
            # ... plus the rest of the series, smooth, on the grid with 1/MODULUS_COARSENING of
            # the points (same domain, same wavenumbers)
            n_c = g.n // MODULUS_COARSENING
            dx_c = MODULUS_COARSENING * g.dx
            x_c = dx_c * (np.arange(n_c) - n_c // 2)
            corr = full_modulus_correction(x_c, dx_c, g.s[: n_c // 2 + 1], loads, nd.sigma,
                                           nd.k2, shifted, a, g.fft_factory, tol=solver_tol,
                                           warm=warm, kinks=kinks)
            kc = corr.delta_u.size
            u_hat = u_hat.copy()
            w_hat = w_hat.copy()
            u_hat[:kc] += corr.delta_u
            w_hat[:kc] += corr.delta_w
            moduli = tuple(float(1.0 + a * v) for v in shifted(np.array([-g.r, g.r])))
            tu, tw = _second_order_tail(g, loads, nd, moduli, kc)
            u_hat += tu
            w_hat += tw
            parts = SingularParts.from_local_tensions(loads, (nd.sigma, nd.sigma), nd.k2,
                                                      g.p_normal, g.p_tangential, moduli)
            e_el = elastic_energy_modulus(g.ds, g.s, t_hat, n_hat, u_hat, w_hat, nd.sigma,
                                          nd.kappa, parts, moduli, g.nk - 1)
            return LayerResponse(loads, t_hat, n_hat, u_hat, w_hat, parts, nd.sigma, e_el, e_el,
                                 e_el)
        stiff = stiffness_first_order(g.x, g.dx, g.s, loads, nd, shifted, g.fft.forward,
                                      g.fft.inverse, interior=True, fft_factory=g.fft_factory)
        u_hat = u_hat + a * stiff.u_hat
        w_hat = w_hat + a * stiff.w_hat
        parts = SingularParts.from_loads(loads, nd.sigma, nd.kappa, g.p_normal, g.p_tangential,
                                         extra_log_w=tuple(a * b for b in stiff.log_w),
                                         extra_log_u=tuple(a * b for b in stiff.log_u))
        e_el = stiff.energy(a)
        return LayerResponse(loads, t_hat, n_hat, u_hat, w_hat, parts, nd.sigma, e_el, e_el,
                             stiff.energy_clapeyron(a))

    def unit_responses(self, g, nd, loads, *, settings=None, warm=None):
        if self.model != "full":
            raise ValueError("load bases need the full model (first order is not linear in "
                             "the loads at fixed contact lines)")
        a = self.amplitude
        profile = self.profile
        moduli = tuple(float(1.0 + a * v) for v in profile(np.array([-g.r, g.r])))
        response = layer.SurfaceResponse(g.s, nd.sigma, nd.kappa)
        n_c = g.n // MODULUS_COARSENING
        dx_c = MODULUS_COARSENING * g.dx
        x_c = dx_c * (np.arange(n_c) - n_c // 2)
        nz, delta = (settings.modulus_nodes if settings is not None else None) or (None, None)
        tol = 1e-12 if settings is None else settings.solver_tol
        warm = {} if warm is None else warm
        corrs = full_modulus_corrections(x_c, dx_c, g.s[: n_c // 2 + 1], loads, nd.sigma, nd.k2,
                                         profile, a, g.fft_factory, tol=tol,
                                         warm=warm.setdefault("modulus", {}), nz=nz, delta=delta,
                                         kinks=self.kinks)
        # the first-order part on this grid (surface fields only), the loads in one block
        u1, w1, _ = first_order_surface_fields(g.x, g.dx, g.s, loads, nd, profile,
                                               g.fft_factory, kinks=self.kinks)
        items = []
        for ld, corr, u1_j, w1_j in zip(loads, corrs, u1, w1):
            t_hat, n_hat = ld.transforms(g.s)
            u_hat, w_hat = response(t_hat, n_hat)
            u_hat = u_hat + a * u1_j
            w_hat = w_hat + a * w1_j
            kc = corr.delta_u.size
            u_hat[:kc] += corr.delta_u
            w_hat[:kc] += corr.delta_w
            tu, tw = _second_order_tail(g, ld, nd, moduli, kc)
            u_hat += tu
            w_hat += tw
            parts = SingularParts.from_local_tensions(ld, (nd.sigma, nd.sigma), nd.k2,
                                                      g.p_normal, g.p_tangential, moduli)
            items.append((ld, t_hat, n_hat, u_hat, w_hat, parts))

        def energy_of(p):
            return elastic_energy_modulus(g.ds, g.s, p[1], p[2], p[3], p[4], nd.sigma, nd.kappa,
                                          p[5], moduli, g.nk - 1)

        def many(combos):
            return elastic_energy_modulus_many(g.ds, g.s, [c[1] for c in combos],
                                               [c[2] for c in combos], [c[3] for c in combos],
                                               [c[4] for c in combos], nd.sigma, nd.kappa,
                                               [c[5] for c in combos], moduli, g.nk - 1)
        return UnitResponses(items, energy_of, many, nd.sigma, corrs[0].iterations)


def _second_order_tail(g: GridSetup, ld: ContactLoads, nd, moduli, kc: int):
    """The full modulus model's s^-4 term beyond the correction's ``kc`` modes, (u^, w^).

    Next to a line the layer answers as a half-space of the local modulus G_l: the s^-4
    coefficient of the response is A q_l^2, q_l = 2 G_l / sigma (kappa for u), quadratic in
    G_l.  The first-order field (every mode of the grid) carries its O(a) part, the correction
    beyond first order lives on the first ``kc`` modes only (the grid with 1/MODULUS_COARSENING
    of the points): above them the O(a^2) part A (q_l - q)^2 was missing, an |xi|^3
    singularity cut at the correction's Nyquist wavenumber (third order in dx with a constant
    MODULUS_COARSENING^3 = 64 times the full grid's).  Here it is added in the kinks' form,
    A (q_l - q)^2 / (s^2 + p^2)^2 e^{-isx_l}, so the field's s^-4 term is exact at every mode
    (measured at 50 % of 5 kPa, fixed angles: energy differences between grids 2.3e-6 ...
    3.6e-8 on 4096 ... 16384 points before, 5.0e-7 ... 5.5e-9 with it; Delta theta at
    tolerance 1e-3 2.4e-5 deg off instead of 9.5e-5)."""
    du = np.zeros(g.s.size, dtype=complex)
    dw = np.zeros(g.s.size, dtype=complex)
    for x0, c_n, c_t, mod in ((-g.r, ld.n_left, ld.f_left, moduli[0]),
                              (g.r, ld.n_right, -ld.f_right, moduli[1])):
        phase = line_phases(g.s, x0)[0][kc:]
        for c, tension, p, out in ((c_n, nd.sigma, g.p_normal, dw),
                                   (c_t, nd.kappa, g.p_tangential, du)):
            dq = 2.0 * (mod - 1.0) / tension
            inv4 = _kink_denominators(g.s, p)[2][kc:]     # the kinks' memoised 1/(s^2+p^2)^2
            out[kc:] += phase * (c / tension) * dq * dq * inv4
    return du, dw


def substrate_of(graded) -> Substrate:
    """The variant that models ``graded`` (None or a zero amplitude: the uniform layer -- no
    gradient work when a = 0)."""
    if graded is None or graded.amplitude == 0.0:
        return UNIFORM
    return graded


def _modulus(g: GridSetup, rheology):
    """g(s)/G per mode on a travelling layer ([uwhat_moving]); 1 in statics."""
    return 1.0 if rheology is None else layer.complex_modulus(g.s, rheology.tau,
                                                               rheology.exponent)


def _uniform_energies(g, nd, loads, t_hat, n_hat, u_hat, w_hat, parts, tension, rheology,
                      modulus, volume) -> LayerResponse:
    """The elastic energy of a response on a uniform layer carrying ``loads`` (also the paper's
    first-order graded tension, whose O(a) loads the uniform layer carries): the Clapeyron form
    [Eelastic_FT] (``volume``: also the volume form), or on a travelling layer [Eel_moving] with
    [Psolid2] and the loads' work rate."""
    out = LayerResponse(loads, t_hat, n_hat, u_hat, w_hat, parts, tension, 0.0)
    if rheology is None:
        out.energy_elastic = energy.elastic_energy_boundary(g.ds, g.s, t_hat, n_hat, u_hat, w_hat,
                                                            nd.sigma, nd.kappa, loads, g.nk)
        if volume:
            a_, b_, c_, d_ = layer.interior_coefficients(g.s[1:], t_hat[1:], n_hat[1:], nd.sigma,
                                                         nd.kappa)
            dens = layer.volume_energy_density(g.s[1:], a_, b_, c_, d_)
            out.energy_elastic_volume = energy.elastic_energy_volume(g.ds, g.s, dens, t_hat[0],
                                                                     loads, nd.sigma, nd.kappa,
                                                                     g.nk)
        return out
    out.energy_elastic, out.drag_paper, out.drag_work = energy.travelling_energy_and_drag(
        g.s, t_hat, n_hat, u_hat, w_hat, modulus, loads, nd.sigma, nd.kappa, rheology.tau,
        rheology.exponent)
    out.energy_elastic_volume = out.energy_elastic
    return out


__all__ = ["GridSetup", "LayerResponse", "UnitResponses", "Substrate", "UniformLayer", "UNIFORM",
           "GradedTension", "GradedModulus", "substrate_of"]
