"""Independent finite-element reference solver of the full static model (all orders in a).

(Docstring with the verification numbers: see the end of the development; placeholder.)
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from scipy.optimize import brentq
from skfem import (Basis, BilinearForm, ElementTriP1, ElementTriP2, ElementVector, FacetBasis,
                   LinearForm, MeshTri, asm)
from skfem.helpers import ddot, div, sym_grad

from softdrop_cli.physics.params import StaticScene

# ------------------------------------------------------------------------------------------
# scene in layer units (lengths / h, stresses / G_mean): our own, shares nothing with softdrop
# ------------------------------------------------------------------------------------------


def _profile(name: str, x, length: float):
    """(g(x), g'(x)) of the gradient profile; g odd, g(+-inf) = +-1."""
    x = np.asarray(x, dtype=float)
    t = x / length
    if name == "arctan":
        return (2.0 / np.pi) * np.arctan(t), (2.0 / np.pi) / (length * (1.0 + t * t))
    if name == "tanh":
        th = np.tanh(t)
        return th, (1.0 - th * th) / length
    if name == "linear":
        return np.clip(t, -1.0, 1.0), np.where(np.abs(t) < 1.0, 1.0 / length, 0.0)
    raise ValueError(f"unknown profile {name!r}")


@dataclass(frozen=True)
class _Nd:
    """The scene in layer units: lengths / h, stresses / G_mean, line tensions / (G_mean h)."""

    sigma: float        # mean solid surface energy Upsilon / (G h)
    k2: float
    gamma: float        # liquid surface tension / (G h)
    area: float         # A / h^2
    prop: str           # "none" | "surface_energy" | "shear_modulus"
    amp: float          # a / (G h) or a / G
    length: float       # L / h
    profile: str

    @classmethod
    def of(cls, scene: StaticScene) -> "_Nd":
        h, g = scene.thickness_m, scene.shear_modulus_Pa
        grad = scene.gradient
        prop, amp, length, prof = "none", 0.0, 1.0, "arctan"
        if grad is not None and grad.property != "none" and grad.amplitude != 0.0:
            prop, length, prof = grad.property, grad.length_m / h, grad.profile
            if prop == "surface_energy":
                amp = grad.amplitude / (g * h)
            elif prop == "shear_modulus":
                amp = grad.amplitude / g
            else:
                raise ValueError(f"gradient.property = {prop!r}")
        return cls(scene.surface_energy_N_m / (g * h), scene.surface_stiffness_k2,
                   scene.surface_tension_N_m / (g * h), scene.area_m2 / h**2,
                   prop, amp, length, prof)

    def modulus(self, x):
        """G(x) / G_mean."""
        if self.prop != "shear_modulus":
            return np.ones_like(x)
        return 1.0 + self.amp * _profile(self.profile, x, self.length)[0]

    def tension(self, x):
        """(Upsilon(x), Upsilon'(x)) in units of G h (per h for the derivative)."""
        if self.prop != "surface_energy":
            return np.full_like(x, self.sigma), np.zeros_like(x)
        g, gp = _profile(self.profile, x, self.length)
        return self.sigma + self.amp * g, self.amp * gp

    @property
    def elastocapillary(self) -> float:
        """Smallest elastocapillary length min Upsilon / (2 max G) (layer units)."""
        ymin = self.sigma - (abs(self.amp) if self.prop == "surface_energy" else 0.0)
        gmax = 1.0 + (abs(self.amp) if self.prop == "shear_modulus" else 0.0)
        return ymin / (2.0 * gmax)


def _arc(theta_l, theta_r, area):
    """(rho, Theta, R) of the circular arc (layer units)."""
    big = theta_l + theta_r
    tms = big - math.sin(big) if big > 1e-2 else big**3 / 6.0 * (1 - big * big / 20.0)
    rho = math.sqrt(2.0 * area / tms)
    return rho, big, 0.5 * rho * (math.sin(theta_l) + math.sin(theta_r))


# ------------------------------------------------------------------------------------------
# mesh: mirror-symmetric, graded toward the contact points; one topology for every R
# ------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class MeshSpec:
    """Resolution knobs of the reference mesh (layer units; our choices, measured below).

    Attributes:
        h0: element size in the layer at level 0 [h]; level n uses h0 / 2^n.
        grading: exponent beta of the size h0 2^-n (d/l)^beta within l of a contact point
            (d the distance to it, l = min(1, 2 Upsilon_min / (2 G_max)) / h).  0.5 balances the
            r log r singularity of P2 fields.
        far_cap: largest element size far from the droplet [h].
        domain_c: lateral half-width = R_ref + domain_c * h (u = w = 0 at the lateral ends).
    """

    h0: float = 0.25
    grading: float = 0.5
    far_cap: float = 1.0
    domain_c: float = 20.0


def _graded_nodes(a, b, h_start, growth, h_max):
    """Nodes from a to b (> a) with spacing h_start growing geometrically up to h_max."""
    nodes, x, dx = [a], a, h_start
    while x + dx < b - 0.5 * dx:
        x += dx
        nodes.append(x)
        dx = min(dx * growth, h_max)
    nodes.append(b)
    return np.array(nodes)


def _reference_mesh(r0: float, half_width: float, level: int, nd: _Nd, spec: MeshSpec):
    """Mirror-symmetric graded P1 geometry mesh (points 2 x Np, triangles 3 x Nt).

    Built on the right half [0, X/2] x [0, 1] by red-green-blue refinement of a tensor mesh
    that has a vertex at the contact point (r0, 1), then reflected; vertices on x = 0 merged.
    """
    big_h = spec.h0 / 2.0**level
    ell = min(1.0, 2.0 * nd.elastocapillary)
    h_top = big_h * ell
    n_in = max(2, int(math.ceil(r0 / min(spec.h0, 0.25))))
    x_in = np.linspace(0.0, r0, n_in + 1)
    x_out = _graded_nodes(r0, half_width, min(spec.h0, 0.25), 1.25, spec.far_cap)
    xs = np.concatenate([x_in, x_out[1:]])
    zs = np.linspace(0.0, 1.0, 5)
    mesh = MeshTri.init_tensor(xs, zs)

    def target(x, z):
        d_drop = np.maximum(0.0, np.abs(x) - r0)
        d_top = 1.0 - z
        d_c = np.hypot(np.abs(x) - r0, 1.0 - z)
        grow = 1.0 + d_drop
        size = np.minimum(big_h * grow, h_top * (1.0 + d_top / ell) * grow)
        size = np.minimum(size, h_top * (d_c / ell) ** spec.grading)
        return np.minimum(size, spec.far_cap)

    for _ in range(200):
        p, t = mesh.p, mesh.t
        corners = p[:, t]                                     # 2 x 3 x Nt
        edges = np.stack([corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 1],
                          corners[:, 0] - corners[:, 2]])
        longest = np.sqrt((edges**2).sum(axis=1)).max(axis=0)
        mids = 0.5 * (corners + np.roll(corners, -1, axis=1))
        cen = corners.mean(axis=1)
        tsize = np.minimum(target(cen[0], cen[1]), target(mids[0], mids[1]).min(axis=0))
        marked = np.nonzero(longest > tsize)[0]
        if marked.size == 0:
            break
        mesh = mesh.refined(marked)
    else:
        raise RuntimeError("mesh refinement did not terminate")
    p, t = mesh.p, mesh.t
    on_axis = np.abs(p[0]) < 1e-12
    p[0, on_axis] = 0.0
    n = p.shape[1]
    # reflected copy: axis vertices map to themselves, the others get new indices
    new_index = np.empty(n, dtype=np.int64)
    others = np.nonzero(~on_axis)[0]
    new_index[on_axis] = np.nonzero(on_axis)[0]
    new_index[others] = n + np.arange(others.size)
    p_all = np.concatenate([p, np.stack([-p[0, others], p[1, others]])], axis=1)
    t_mirror = new_index[t][[0, 2, 1]]                       # keep the orientation
    t_all = np.concatenate([t, t_mirror], axis=1)
    return p_all, t_all


def _map_x(xi, r0, r, half_width):
    """Piecewise-linear map of reference abscissae: +-r0 -> +-r, +-X/2 fixed."""
    a = np.abs(xi)
    inner = a <= r0
    out = np.where(inner, a * (r / r0), r + (a - r0) * (half_width - r) / (half_width - r0))
    return np.sign(xi) * out


# ------------------------------------------------------------------------------------------
# the FE problem at one contact half-width R: linear in the five loads
# ------------------------------------------------------------------------------------------

LOAD_NAMES = ("f_left", "f_right", "n_left", "n_right", "pressure")
_SOLID_ORDER = 9            # Gauss order on the top facets for the exact square root (5 points)
_REGULARISATION = 1e-6      # eps of the -eps M_p block used only inside the factorisation
_MASS = BilinearForm(lambda u, v, w: u * v)


class _Response:
    """Taylor-Hood P2/P1 solution at fixed R for the five unit loads, and its quadratic forms.

    Everything in layer units.  ``v`` (n_dof x 5) are the velocity (displacement) fields of the
    unit loads (f_l, f_r, n_l, n_r, Pi); for loads c the field is v @ c.
    """

    def __init__(self, nd: _Nd, p_ref, t, r0: float, r: float, half_width: float):
        t0 = time.perf_counter()
        self.r = r
        p = p_ref.copy()
        p[0] = _map_x(p_ref[0], r0, r, half_width)
        mesh = MeshTri(p, t)
        ev, ep = ElementVector(ElementTriP2()), ElementTriP1()
        order = 2 if nd.prop != "shear_modulus" else 4
        bv, bp = Basis(mesh, ev, intorder=order), Basis(mesh, ep, intorder=order)
        top = mesh.facets_satisfying(lambda x: x[1] > 1.0 - 1e-12)
        tmid = mesh.p[0, mesh.facets[:, top]].mean(axis=0)
        inside = top[np.abs(tmid) < r]
        k2 = nd.k2

        @BilinearForm
        def elastic(u, v, w):
            return 2.0 * nd.modulus(w.x[0]) * ddot(sym_grad(u), sym_grad(v))

        @BilinearForm
        def literal(u, v, w):           # 2 G (eps_zz eps_zz + eps_xz eps_xz), the paper's form
            eu, evv = sym_grad(u), sym_grad(v)
            return 2.0 * nd.modulus(w.x[0]) * (eu[1][1] * evv[1][1] + eu[0][1] * evv[0][1])

        @BilinearForm
        def pressure_div(u, q, w):
            return -q * div(u)

        @BilinearForm
        def surface(u, v, w):
            y, yp = nd.tension(w.x[0])
            ux, wx = u.grad[0][0], u.grad[1][0]
            return (y * (k2 * ux * v.grad[0][0] + wx * v.grad[1][0])
                    + yp * (k2 * ux * v.value[0] + wx * v.value[1]))

        @LinearForm
        def box(v, w):
            return -v.value[1]

        fb_top = FacetBasis(mesh, ev, facets=top, intorder=4)
        fb_in = FacetBasis(mesh, ev, facets=inside, intorder=4)
        a_el = asm(elastic, bv)
        a_lit = asm(literal, bv)
        s_top = asm(surface, fb_top)
        b = asm(pressure_div, bv, bp)
        nv, npr = bv.N, bp.N

        loads = np.zeros((nv, 5))
        jl = int(np.argmin(np.hypot(mesh.p[0] + r, mesh.p[1] - 1.0)))
        jr = int(np.argmin(np.hypot(mesh.p[0] - r, mesh.p[1] - 1.0)))
        for j in (jl, jr):
            if abs(abs(mesh.p[0, j]) - r) > 1e-12 or mesh.p[1, j] != 1.0:
                raise RuntimeError("contact point is not a mesh vertex")
        ul, wl = bv.nodal_dofs[:, jl]
        ur, wr = bv.nodal_dofs[:, jr]
        loads[ul, 0] = 1.0
        loads[ur, 1] = -1.0
        loads[wl, 2] = 1.0
        loads[wr, 3] = 1.0
        loads[:, 4] = asm(box, fb_in)

        fixed = bv.get_dofs(lambda x: (x[1] < 1e-12) | (np.abs(x[0]) > half_width - 1e-9)).all()
        free_v = np.setdiff1d(np.arange(nv), fixed)
        free = np.concatenate([free_v, nv + np.arange(npr)])
        big = sp.bmat([[a_el + s_top, b.T], [b, None]], format="csc")
        kff = big[free][:, free].tocsc()
        # Factorise the saddle-point matrix regularised by -eps M_p (lumped P1 pressure mass) in
        # its zero block: quasi-definite, so a symmetric fill-reducing order (MMD on A^T + A)
        # without pivoting is stable (~2.5x faster, 2.5x less fill than COLAMD with
        # pivoting); iterative refinement against the exact matrix then removes the O(eps)
        # change to round-off.
        mass_p = np.asarray(asm(_MASS, bp).sum(axis=1)).ravel()
        reg = sp.diags(np.concatenate([np.zeros(free_v.size), -_REGULARISATION * mass_p]))
        t1 = time.perf_counter()
        lu = spla.splu((kff + reg).tocsc(), permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0,
                       options=dict(SymmetricMode=True))
        rhs = np.zeros((nv + npr, 5))
        rhs[:nv] = loads
        sol = np.zeros((nv + npr, 5))
        x = lu.solve(rhs[free])
        scale = np.abs(x).max()
        self.refinements = 0
        for _ in range(8):
            dx = lu.solve(rhs[free] - kff @ x)
            x += dx
            self.refinements += 1
            if np.abs(dx).max() < 1e-12 * scale:
                break
        sol[free] = x
        t2 = time.perf_counter()
        self.residual = float(np.abs(rhs[free] - kff @ x).max() / np.abs(rhs).max())
        v = sol[:nv]
        self.v, self.pressure_field = v, sol[nv:]
        self.n_dof = int(free.size)
        self.n_elements = int(t.shape[1])
        # quadratic forms (5 x 5): E = c^T M c
        self.m_el = 0.5 * (v.T @ (a_el @ v))
        self.m_el = 0.5 * (self.m_el + self.m_el.T)
        self.m_lit = v.T @ (a_lit @ v)
        self.m_lit = 0.5 * (self.m_lit + self.m_lit.T)
        work = loads.T @ v                     # F_i(v_j)
        self.m_clap = 0.5 * (work - v.T @ (s_top @ v))
        self.m_clap = 0.5 * (self.m_clap + self.m_clap.T)
        self.w_left, self.w_right = v[wl], v[wr]
        self.u_left, self.u_right = v[ul], v[ur]
        # top slopes at Gauss points of every top facet, per unit load
        fq = FacetBasis(mesh, ev, facets=top, intorder=_SOLID_ORDER)
        xq = fq.global_coordinates().value[0]
        self.solid_weight = (fq.dx * nd.tension(xq)[0]).ravel()
        ux, wx = [], []
        for i in range(5):
            g = fq.interpolate(v[:, i]).grad
            ux.append(g[0][0].ravel())
            wx.append(g[1][0].ravel())
        self.ux, self.wx = np.array(ux), np.array(wx)
        self.mesh = mesh
        self.time_assemble, self.time_factor = t1 - t0, t2 - t1
        self.time_total = time.perf_counter() - t0

    def solid(self, c) -> float:
        """E_solid = int Upsilon (sqrt((1 + u_x)^2 + w_x^2) - 1) dx, no cancellation."""
        ux, wx = c @ self.ux, c @ self.wx
        a = ux * (2.0 + ux) + wx * wx
        return float(np.sum(self.solid_weight * (a / (np.sqrt(1.0 + a) + 1.0))))


def _loads(theta_l, theta_r, nd: _Nd):
    rho = _arc(theta_l, theta_r, nd.area)[0]
    g = nd.gamma
    return np.array([g * math.cos(theta_l), g * math.cos(theta_r), g * math.sin(theta_l),
                     g * math.sin(theta_r), g / rho])
