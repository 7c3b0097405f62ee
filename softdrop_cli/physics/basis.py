"""The layer's response at fixed contact lines: linear in the five contact-line loads.

Nondimensional, as ``state``.  At a fixed contact half-width R (fixed grid, dx = R/m) the layer
answers linearly to the loads c = (f_l, f_r, n_l, n_r, Pi) of [stressBCstatic]: the surface
displacement is v = sum_j c_j v_j with v_j the response to the j-th unit load, for the uniform
layer and for the full models of a graded surface energy or modulus alike (the graded
coefficients do not depend on the loads).  So one set of five solves per R (a ``LoadBasis``)
gives every droplet state whose contact lines are at +-R:

* the elastic energy is a quadratic form, E_el = c^T Q c (Q from the model's own energy
  functional by polarisation, so it is exactly what a direct evaluation gives);
* the solid surface energy needs the combined slopes on the grid, an O(n) sum;
* the liquid energy gamma L_drop is closed form.

The angle pairs with a given R form one curve, parametrised here by t = theta_r - theta_l (the
asymmetry) with the mean angle from the geometry (``angles_at``).  Along it the energy is an
exact, smooth function of t; only moving R needs new solves.  ``statics`` minimises over t per
basis and over R between bases.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from . import energy
from .geometry import _theta_minus_sin
from .loads import ContactLoads
from .surface import LineKink, SingularParts
from .work import box_integral, load_functionals

UNIT_LOADS = ("f_left", "f_right", "n_left", "n_right", "pressure")


def unit_loads(half_width: float) -> list[ContactLoads]:
    """The five unit loads at +-R (each ContactLoads has one component equal to 1)."""
    zero = dict.fromkeys(UNIT_LOADS, 0.0)
    return [ContactLoads(**{**zero, name: 1.0}, half_width=half_width) for name in UNIT_LOADS]


def load_coefficients(theta_left: float, theta_right: float, gamma: float, pressure: float):
    """c = (gamma cos theta_l, gamma cos theta_r, gamma sin theta_l, gamma sin theta_r, Pi)."""
    return np.array([gamma * math.cos(theta_left), gamma * math.cos(theta_right),
                     gamma * math.sin(theta_left), gamma * math.sin(theta_right), pressure])


def combine_parts(parts: list[SingularParts], c) -> SingularParts:
    """The kink functions of sum_j c_j (load j): jumps, log coefficients and box terms add."""
    p0 = parts[0]

    def lines(attr, i):
        ks = [getattr(p, attr)[i] for p in parts]
        return LineKink(ks[0].x0, float(sum(cj * k.jump for cj, k in zip(c, ks))),
                        float(sum(cj * k.log for cj, k in zip(c, ks))),
                        float(sum(cj * k.c4 for cj, k in zip(c, ks))))

    return SingularParts(p0.p_normal, p0.p_tangential,
                         (lines("w_lines", 0), lines("w_lines", 1)),
                         (lines("u_lines", 0), lines("u_lines", 1)), p0.half_width,
                         float(sum(cj * p.box0 for cj, p in zip(c, parts))),
                         float(sum(cj * p.box1 for cj, p in zip(c, parts))))


# --------------------------------------------------------------------------------------------
# geometry of the curve R = const
# --------------------------------------------------------------------------------------------

def half_width_of(theta_mean: float, t: float, area: float) -> float:
    """R = (rho/2)(sin theta_l + sin theta_r) = rho sin(theta_mean) cos(t/2)."""
    big = 2.0 * theta_mean
    return math.sqrt(2.0 * area / _theta_minus_sin(big)) * math.sin(theta_mean) * math.cos(0.5 * t)


def angles_at(half_width: float, t: float, area: float) -> tuple[float, float]:
    """(theta_l, theta_r) with theta_r - theta_l = t and contact half-width R (docs/model.md 2).

    R decreases monotonically with the mean angle at fixed t (from infinity at theta -> 0 to 0
    at theta_l + theta_r -> 2 pi), so the mean angle is the unique root in (|t|/2, pi - |t|/2).
    Raises ValueError when no droplet of this area has that R and t.
    """
    lo, hi = 0.5 * abs(t) + 1e-12, math.pi - 0.5 * abs(t) - 1e-12
    if not lo < hi:
        raise ValueError("asymmetry beyond pi")
    f = lambda th: half_width_of(th, t, area) - half_width    # noqa: E731
    if f(lo) * f(hi) > 0:
        raise ValueError(f"no droplet state with R = {half_width:g} h and asymmetry {t:g} rad")
    th = _mean_angle(half_width, t, area, lo, hi)
    return th - 0.5 * t, th + 0.5 * t


def _mean_angle(half_width: float, t: float, area: float, lo: float, hi: float) -> float:
    """The root of R(theta) = ``half_width`` in the bracket (lo, hi) (R decreasing): Newton
    steps on the closed-form dR/dtheta, a bisection whenever a step leaves the bracket or is
    longer than half of it, to 1e-15 (as brentq at xtol = rtol = 1e-15, in ~5 evaluations where
    brentq took ~14: this root is solved a few hundred times per equilibrium)."""
    c = math.cos(0.5 * t)
    a, b = lo, hi                            # R(a) > half_width > R(b)
    th = 0.5 * (a + b)
    for _ in range(200):
        big = 2.0 * th
        tms = _theta_minus_sin(big)
        rho = math.sqrt(2.0 * area / tms)
        f = rho * math.sin(th) * c - half_width
        if f == 0.0:
            return th
        if f > 0.0:
            a = th
        else:
            b = th
        # dR/dtheta = c rho [cos th - sin th (1 - cos 2th) / (2th - sin 2th)]
        df = c * rho * (math.cos(th) - math.sin(th) * (1.0 - math.cos(big)) / tms)
        step = f / df if df < 0.0 else math.inf
        new = th - step
        if not (a < new < b) or abs(step) > 0.5 * (b - a):
            new = 0.5 * (a + b)
        if abs(new - th) <= 1e-15 * (1.0 + abs(th)) or b - a <= 1e-15 * (1.0 + abs(th)):
            return new
        th = new
    return th


# --------------------------------------------------------------------------------------------
# the basis
# --------------------------------------------------------------------------------------------

@dataclass
class LoadBasis:
    """Responses to the five unit loads at half-width ``half_width`` on one grid (or to one
    combined load, ``build_basis(combination=c)``: then every "5" below is 1, and ``work`` is
    (1, 1)).

    ``fields`` (5, 4, n): u, w, u_x, w_x on the grid x (kink functions + spectral remainder);
    ``spectra`` (5, 2, nk): u^, w^; ``parts``: the unit loads' kink functions; ``quadratic``
    (5, 5): E_el = c^T Q c; ``tension``: Upsilon on the grid (or a number); ``iterations``:
    Krylov iterations spent on the five solves.  Nondimensional.
    """

    half_width: float
    n: int
    m: int
    dx: float
    x: np.ndarray
    s: np.ndarray
    fields: np.ndarray
    spectra: np.ndarray
    parts: list
    quadratic: np.ndarray
    tension: object
    iterations: int = 0
    evaluations: int = field(default=0)
    work: np.ndarray | None = None        # (5, 5): W = c^T M c, M_ij = l_i(v_j) (``work``)
    fourth_order: bool = True             # the solid energy's end terms (``energy``)
    tension_kinks: object = None          # (ProfileKinks, a): the solid energy's kink terms
    seam_linear: np.ndarray | None = None  # (5,): dx sum(a omega u_j), the seam's correction
    _kink_matrix: np.ndarray | None = field(default=None, init=False, repr=False)

    @property
    def line_nodes(self):
        return (self.n // 2 - self.m, self.n // 2 + self.m)

    def work_of_loads(self, c) -> float:
        """W = c^T M c, the work of the loads c on the displacement they make (``work``)."""
        c = np.asarray(c, dtype=float)
        return float(c @ self.work @ c)

    def energies(self, c, keep: bool = False, edge: bool = True):
        """(E_el, E_solid, edge amplitude[, (u, w, u_x, w_x)]) of the load vector c; with
        ``edge`` False (and no ``keep``) the edge amplitude is nan and only the slopes are
        combined (the searches along a curve need the energies alone)."""
        self.evaluations += 1
        c = np.asarray(c, dtype=float)
        e_el = float(c @ self.quadratic @ c)
        whole = keep or edge
        comb = np.tensordot(c, self.fields if whole else self.fields[:, 2:], axes=1)
        u_x, w_x = comb[-2], comb[-1]
        # the kinks' slope jumps and xi log xi coefficients of c at (-R, +R) (``combine_parts``
        # of the parts, as one product with their coefficients)
        ju_l, jw_l, ju_r, jw_r, bu_l, bw_l, bu_r, bw_r = (float(v) for v in c @ self._kinks())
        e_s = energy.solid_surface_energy(
            self.dx, u_x, w_x, self.tension, self.line_nodes,
            [(ju_l / 2.0, jw_l / 2.0), (ju_r / 2.0, jw_r / 2.0)],
            [((bu_l, bw_l), (-bu_l, -bw_l)), ((bu_r, bw_r), (-bu_r, -bw_r))], self.fourth_order,
            tension_kinks=self.tension_kinks)
        if self.seam_linear is not None:
            e_s += float(c @ self.seam_linear)
        if not whole:
            return e_el, e_s, float("nan")
        u, w = comb[0], comb[1]
        amp = max(abs(u[0]), abs(w[0]), abs(u[-1]), abs(w[-1])) / max(np.max(np.abs(w)), 1e-300)
        if keep:
            return e_el, e_s, amp, tuple(comb)
        return e_el, e_s, amp

    def _kinks(self) -> np.ndarray:
        """(loads, 8): per load the slope jumps (u, w at -R, u, w at +R) and the xi log xi
        coefficients in the same order (``SingularParts.half_jumps``, ``log_coefficients``)."""
        if self._kink_matrix is None:
            self._kink_matrix = np.array(
                [[p.u_lines[0].jump, p.w_lines[0].jump, p.u_lines[1].jump, p.w_lines[1].jump,
                  p.u_lines[0].log, p.w_lines[0].log, p.u_lines[1].log, p.w_lines[1].log]
                 for p in self.parts])
        return self._kink_matrix


@dataclass(frozen=True)
class BasisSettings:
    """How a basis is solved: the grid, the kink tension, the Krylov tolerance."""

    n: int
    m: int
    kink_tension: float | None = None
    solver_tol: float = 1e-12
    modulus_nodes: tuple | None = None    # (nz, delta) shared by every grid (warm starts)


def _add(p, q):
    """Sum of two responses (loads, t^, n^, u^, w^, parts); None entries stay None."""
    out = [p[0] + q[0]]
    out += [None if a is None else a + b for a, b in zip(p[1:5], q[1:5])]
    out.append(combine_parts([p[5], q[5]], (1.0, 1.0)))
    return tuple(out)


def polarised(energy_of, items, many=None, add=None, blocks=None):
    """Q with E(sum c_j item_j) = c^T Q c for a quadratic E, from 15 evaluations (``many``:
    a function evaluating a list of items at once, when that is cheaper; ``add``: the sum of
    two items, default ``_add`` of responses; ``blocks``: groups of indices with no cross terms
    between groups, whose cross pairs are not evaluated)."""
    add = _add if add is None else add
    k = len(items)
    group = {i: g for g, idx in enumerate(blocks or [range(k)]) for i in idx}
    pairs = [(i, j) for i in range(k) for j in range(i + 1, k) if group[i] == group[j]]
    combos = list(items) + [add(items[i], items[j]) for i, j in pairs]
    values = many(combos) if many is not None else [energy_of(c) for c in combos]
    diag = values[:k]
    q = np.diag(diag)
    for (i, j), v in zip(pairs, values[k:]):
        q[i, j] = q[j, i] = 0.5 * (v - diag[i] - diag[j])
    return q


def stacked_parts(parts: list[SingularParts]) -> SingularParts:
    """Several kink sets as one with array-valued coefficients (shape (len, 1)), so that their
    spectra broadcast to (len, ns): the tails of many energies in one vectorised pass."""
    return mixed_parts(parts, np.eye(len(parts)))


def mixed_parts(parts: list[SingularParts], mix) -> SingularParts:
    """The kink sets sum_j mix[r, j] parts_j, r = 0..rows-1, as one ``SingularParts`` with
    array-valued coefficients (shape (rows, 1)); ``stacked_parts`` is mix = identity (exact:
    the products with 0 and 1 add nothing)."""
    mix = np.asarray(mix, dtype=float)
    p0 = parts[0]

    def lines(attr, i):
        ks = [getattr(p, attr)[i] for p in parts]
        coef = mix @ np.array([[k.jump, k.log, k.c4] for k in ks], dtype=float)   # (rows, 3)
        return LineKink(ks[0].x0, coef[:, 0:1], coef[:, 1:2], coef[:, 2:3])

    box = mix @ np.array([[p.box0, p.box1] for p in parts], dtype=float)
    return SingularParts(p0.p_normal, p0.p_tangential,
                         (lines("w_lines", 0), lines("w_lines", 1)),
                         (lines("u_lines", 0), lines("u_lines", 1)), p0.half_width,
                         box[:, 0:1], box[:, 1:2])


def build_basis(nd, graded, half_width: float, settings: BasisSettings, fft_factory,
                warm: dict | None = None, combination=None) -> LoadBasis:
    """The five unit-load responses at R = ``half_width`` (nondimensional ``nd``; ``graded`` a
    substrate variant linear in the loads, ``substrate.GradedTension`` / ``GradedModulus``
    with model "full", or None for the uniform layer).

    ``combination``: load coefficients c (five): instead, the basis of the one load
    sum_j c_j (unit load j), whose state is c = (1,) on it (a state at fixed angles, as the
    driving force's shifted ones: one Krylov system instead of five); its ``work`` is that
    load's work on its own displacement."""
    import functools
    import operator
    from dataclasses import replace

    from .state import kink_widths
    from .substrate import GridSetup, substrate_of

    n, m = settings.n, settings.m
    dx = half_width / m
    r = m * dx
    nd_k = nd if settings.kink_tension is None else replace(nd, sigma=settings.kink_tension)
    p_n, p_t = kink_widths(nd_k, 0.5 * n * dx, r)
    g = GridSetup(n, m, dx, p_n, p_t, fft_factory)
    s, x, fft, cache, big_x, nk = g.s, g.x, g.fft, g.cache, g.big_x, g.nk
    warm = {} if warm is None else warm
    loads = unit_loads(r)
    if combination is not None:
        loads = [functools.reduce(operator.add, (ld.scaled(float(cj))
                                                 for ld, cj in zip(loads, combination)))]
    k = len(loads)
    unit = substrate_of(graded).unit_responses(g, nd, loads, settings=settings, warm=warm)
    items, energy_of, many = unit.items, unit.energy_of, unit.many
    tension, iterations = unit.tension, unit.iterations
    quad = unit.quadratic() if unit.quadratic is not None else polarised(energy_of, items, many)
    phase = g.phase                   # (-1)^k / dx: x_0 = -X/2
    fields = np.empty((k, 4, n))
    spectra = np.empty((k, 2, nk), dtype=complex)
    kinks = np.empty((k, 2, nk), dtype=complex)
    for j, (_, _, _, u_hat, w_hat, parts) in enumerate(items):
        spectra[j] = (u_hat, w_hat)
        kinks[j] = parts.spectra(s)   # (K_u^, K_w^); K_w^ again in the work's box integral
    kink_w = kinks[:, 1]
    # the remainders and their slopes, every load in one inverse transform
    specs = np.empty((k, 4, nk), dtype=complex)
    np.subtract(spectra, kinks, out=specs[:, :2])
    specs[:, 2:] = 1j * s * specs[:, :2]
    specs *= phase
    specs[:, :, -1] = 0.0
    rem = fft.inverse(specs.reshape(4 * k, nk)).reshape(k, 4, n)
    line_nodes = (n // 2 - m, n // 2 + m)
    work = np.empty((5, k))
    for j, (_, _, _, _, _, parts) in enumerate(items):
        fields[j] = rem[j] + np.stack(parts.fields(x, cache))
        box = box_integral(parts, spectra[j, 1] - kink_w[j], s, big_x)
        work[:, j] = load_functionals(fields[j, 0], fields[j, 1], line_nodes, box)
    if combination is not None:                  # the combined load's functionals of its field
        work = np.array([[float(np.asarray(combination, dtype=float) @ work[:, 0])]])
    seam = None if unit.seam_weight is None else dx * (fields[:, 0, :] @ unit.seam_weight)
    return LoadBasis(r, n, m, dx, x, s, fields, spectra, [it[5] for it in items], quad,
                     tension, iterations, work=work, fourth_order=unit.fourth_order,
                     tension_kinks=unit.tension_kinks, seam_linear=seam)


__all__ = ["UNIT_LOADS", "unit_loads", "load_coefficients", "combine_parts", "angles_at",
           "half_width_of", "LoadBasis", "BasisSettings", "build_basis"]
