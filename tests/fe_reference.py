"""Independent finite-element reference solver of the full static model (all orders in a).

What it solves (SI in the API, layer units inside: lengths / h, stresses / G_mean)
-------------------------------------------------------------------------------------
Layer 0 < z < h, |x| < X/2 (X/2 = R_ref + c h, u = w = 0 at the lateral ends and at z = 0),
incompressible linear elasticity tau = 2 G(x) eps(v) - p I, div v = 0, and on z = h

    tau_xz = f_l delta(x+R) - f_r delta(x-R) + k^2 Upsilon(x) u_xx,
    tau_zz = gamma sin(theta_l) delta(x+R) + gamma sin(theta_r) delta(x-R) - Pi H(R-|x|)
             + Upsilon(x) w_xx,

f = gamma cos(theta), with the droplet arc of area A (rho = sqrt(2A/(Theta - sin Theta)),
Pi = gamma/rho, R = rho (sin theta_l + sin theta_r)/2, L_drop = rho Theta).  The surface terms
are the paper's Upsilon w_xx (not d_x(Upsilon w_x)); their weak form is
-int Upsilon w_x phi_x - int Upsilon' w_x phi (non-symmetric for a graded Upsilon).
Energies (J/m): E_el = (1/2) a(v, v) = int G eps:eps (the FE energy; equal to the Clapeyron
form (1/2) int_top (tau_xz u + tau_zz w) to round-off, and to the paper's volume form
2 int G (eps_zz^2 + eps_xz^2) to the discretisation error, both reported),
E_solid = int Upsilon (sqrt((1 + u_x)^2 + w_x^2) - 1) dx over the whole top (exact root, 5 Gauss
points per facet on the piecewise-linear slopes, sqrt(1+a) - 1 = a / (sqrt(1+a) + 1)),
E_liquid = gamma L_drop.  The angles minimise E_total = E_el + E_solid + E_liquid.

Shares nothing with softdrop's numerics: only ``softdrop_cli.physics.params`` (the inputs).

Method
------
* Taylor-Hood P2/P1 (scikit-fem).  Mesh: right half [0, X/2] x [0, h] refined red-green-blue
  from a tensor mesh with a vertex at the contact point, to the size
  h0 2^-level min(1 + d_drop, l (1 + d_top / l) (1 + d_drop), l (d_c / l)^0.5)
  (d_c the distance to the contact point, l = min(h, 2 Upsilon_min / (2 G_max))), then mirrored,
  so the mesh is exactly mirror-symmetric: a -> -a gives Delta theta -> -Delta theta to the
  minimiser's tolerance.  The contact points are vertices; the pressure step ends there.
* One topology for every R: vertex abscissae are mapped piecewise-linearly (+-R_ref -> +-R,
  +-X/2 fixed), so E_total is a smooth function of the angles.  A linear ramp's corners
  x = +-L are a fixed vertical line of element edges too (``_Nd.corners``; a knot of the map),
  so that no quadrature straddles the slope jump of G(x) or Upsilon(x): straddling made the
  ramps converge like the element size and erratically (0.01 deg off at level 2 on a -84.5 %
  surface-energy ramp).
* The lateral margin X/2 - R_ref is 19 of the fields' decay lengths, at least 30 h
  (``_Nd.domain_c``).
* At fixed R the fields are linear in the five loads (f_l, f_r, n_l, n_r, Pi): one
  factorisation (SuperLU, MMD on A^T + A, no pivoting, of the system regularised by -1e-6 M_p in
  its pressure block; iterative refinement against the exact matrix to round-off), five
  solves, then E_el is a 5 x 5 quadratic form and E_solid a sum over Gauss points.
* Minimiser in (R, Delta): the inner minimum along R = const (Theta from
  rho(Theta) sin(Theta/2) cos(Delta/2) = R, monotone) by Newton on 5-point differences (no FE
  solve); the outer Newton in R on F(R) = min E with central differences (dR = 2e-4 h, the
  responses at R +- dR borrow the central factors).  Angles converge to ~1e-9 rad.

API
---
``fe_state(scene, theta_left_rad, theta_right_rad, level)`` -> FeState (energies in J/m,
ridge heights w(-R), w(R) in m, dof count);
``fe_equilibrium(scene, level, start=None)`` -> FeEquilibrium (theta_l, theta_r, Delta theta
in rad, the state, dof, FE solves, wall time);
``fe_convergence(scene, levels)`` -> Richardson error estimate and extrapolation;
``work_precision(levels)`` prints time against achieved error (benchmarks);
``paper_scene(kind, relative)`` builds the paper's scenes.  ``level`` n: sizes h0 2^-n,
dof ~ 3-4x per level (the coarse levels are dominated by the initial tensor mesh).

Verification (2 shared cores, loaded: timings are indicative)
-----------------------------------------------------------
Uniform layer (paper scene, G = 1 kPa) against softdrop's ``evaluate_state`` (tolerance 1e-8,
its own error ~3e-15 J/m); FE - softdrop, J/m:

    state (deg)  level   dof     E_el       E_solid     E_total    w(-R) [m]
    80 / 100     -1     7702   1.73e-10   -3.59e-10   -1.86e-10   -4.2e-09
                  0    17375   1.89e-11   -3.70e-11   -1.82e-11   -4.3e-10
                  1    66071   1.85e-12   -3.50e-12   -1.64e-12   -4.0e-11
                  2   256565   1.70e-13   -3.10e-13                           (domain c = 20)
                  3  1010051   1.47e-14   -2.83e-14
    90 / 90       1    66143   1.82e-12   -3.53e-12   -1.72e-12   -3.9e-11
    100 / 110     1    65441   1.68e-12   -2.61e-12   -9.28e-13   -3.6e-11

Errors fall 10-11x per level: order 3.4 in the element size (1.7 in the dof count).
Clapeyron - (1/2) a(v, v) < 1e-18 J/m; the paper's volume form is within 1.4e-12 at level 1.
Equilibrium (softdrop: theta = 96.38723486 deg, E_total = 7.5553121627e-6 J/m):

    level   dof    theta (deg)    error (deg)   E_total (J/m)       error
      0   20349   96.38647682    -7.6e-4       7.5552967040e-06   -1.55e-11
      1   66143   96.38716546    -6.9e-5       7.5553107496e-06   -1.41e-12   (c = 20)

Observed order 3.4 (angle) and 3.5 (energy).

Large-gradient scenes (outside FE: 55.6644 deg and 0.9740 deg):

    surface energy, G = 1 kPa, gamma_s = 40 mN/m, a = 24 mN/m (60 %), c = 30
    level     dof   time   theta_l (deg)   theta_r (deg)   Delta theta (deg)   E_total (J/m)
     -2      9344    15s   68.02004228     123.66156275    55.64152046      7.3481192963e-06
     -1     13306     6s   68.01993975     123.68187195    55.66193220      7.3483614225e-06
      0     36003     6s   68.01989415     123.68406563    55.66417148      7.3483853223e-06
      1    137119   135s   68.01988667     123.68428497    55.66439831      7.3483874377e-06
    differences 2.04e-2, 2.24e-3, 2.27e-4: order 3.2-3.3; Richardson 55.664424 +- 2.6e-5 deg.
    Energies at level 1: E_el 5.0528271e-7, E_solid -1.3629600e-7, E_liquid 6.9794007e-6.

    stiffness, G = 5 kPa, gamma_s = 40 mN/m, a = 2.5 kPa (50 %), c = 30
    level     dof   time   theta_l (deg)   theta_r (deg)   Delta theta (deg)   E_total (J/m)
     -2     12522     7s   90.18998814     91.16390220     0.97391405       7.2598351880e-06
     -1     30327     8s   90.19116632     91.16510149     0.97393517       7.2599642466e-06
      0    116678    62s   90.19129366     91.16530090     0.97400724       7.2599780476e-06
      1    453931   433s   90.19130526     91.16532601     0.97402075       7.2599794323e-06
    levels -1, 0, 1: differences 7.21e-5, 1.35e-5 (ratio 5.3, order 2.4): Richardson
    0.9740239 +- 3e-6 deg; we quote 0.974021 +- 1.4e-5 (the last difference).
    (c = 20: level -0.5 0.97397754, 0.5 (248745 dof, 187 s) 0.97401705.)  Pre-asymptotic at
    these levels: the differences do not fall regularly, so the error bar is the last
    difference, not Richardson's.  Energies at level 0: E_el 1.8033082e-7 (volume form
    1.8033061e-7), E_solid 1.1446039e-7, E_liquid 6.9651868e-6.

Both agree with the outside FE to its quoted digits.  The weak form matters: with the
conservative d_x(Upsilon d_x w) (``conservative=True``, drops the Upsilon' terms) the 60 %
surface-energy scene gives 54.53722 deg at level -1 instead of 55.66193: 1.1 deg off.

Domain: Delta theta (60 % surface energy, level -1) at c = 10, 14, 20, 28: 55.66052, 55.66184,
55.66194003, 55.66193356 deg (truncation ~exp(-0.63 c)); stiffness -95 %: -0.1580709,
-0.1578940, -0.1578899, -0.1578891 deg.  Default c = 30.

Mirror symmetry: the mesh is mirror-symmetric, so Delta theta(-a) = -Delta theta(a) to ~1e-10
rad (tested at 20 % surface energy and 50 % stiffness).

Oracles (c = 30; "best" = Richardson from the last three levels where they converge
monotonically, else the finest level with the last difference as error bar):

    surface energy, G = 1 kPa, gamma_s = 40 mN/m, levels -1, 0, 1 (dof ~1.1e4 / 2.5e4 / 1e5)
    a/mean   Delta theta on levels -1, 0, 1 (deg)        order   best (deg)
    20 %     19.22260496  19.22515138  19.22550896      2.83    19.225567 +- 6e-5
    40 %     37.91864229  37.92060650  37.92091827      2.66    37.920977 +- 6e-5
    60 %     55.66193220  55.66417148  55.66439831      3.30    55.664424 +- 3e-5
    95 %     levels -2, -1: 83.79511013, 83.79613120 (dof 26928, 92868; level 0 not run)
             best 83.7961 +- 1e-3 (last difference)

    stiffness, G = 5 kPa, gamma_s = 40 mN/m, levels -2, -1, 0 (dof ~1.3e4 / 3.3e4 / 1.2e5)
    a/mean   Delta theta on levels -2, -1, 0 (deg)       best (deg)
    30 %     0.69315592   0.69296934   0.69301856       0.693019 +- 5e-5
    50 %     0.97391405   0.97393517   0.97400724       0.974021 +- 1.4e-5 (level 1: 0.97402075)
    70 %     0.94919228   0.94907982   0.94917037       0.949170 +- 9e-5
    95 %     0.15852647   0.15788895   0.15791964       0.157920 +- 3e-5

    (These with the outer Newton's second-order differences in R; the fourth-order ones of
    ``equilibrium`` move the paper's scenes by <= 7e-7 deg at level -1: se 20/40/60 %
    +3.1e-7, -1.5e-7, -7.0e-7; stiffness 30/50 % +8e-8, +2e-8; uniform theta 9e-7.)

    surface energy on a stiffer layer, G = 10 kPa, gamma_s = 20 mN/m, a = 8 mN/m (40 %),
    L = 50 um (elastocapillary length 2 um = 0.04 h; d Delta*/d ln R = -5.9 rad), fourth-order
    differences: levels -1, 0 (dof 141047, 532126; 55 s, 298 s): 19.09307894, 19.09309543;
    best 19.093095 +- 1.7e-5 (the last difference).  With second-order differences: 19.09320148,
    19.09321827 (level -2 19.09517600): their F''' dr^2/6 moved R by ~4e-7 R.

    Two more scenes off the paper's axes (fourth-order differences), levels -1, 0, 1:
    stiffness -40 % of 2 kPa, tanh profile, L = 30 um, h = 30 um (dof 12036 / 28443 / 110005):
    -0.8596359, -0.8598540, -0.8598980 deg (ratio 5.0): best -0.859909 +- 4.4e-5 (the last
    difference); surface energy 50 % of 60 mN/m on 500 Pa, A = 300 pi um^2 (dof 10133 / 17155 /
    53638): 61.5282285, 61.5313839, 61.5317540 deg (ratio 8.5): Richardson 61.531803 +- 1e-4.

The stiffness asymmetry is not monotone in a (0.69, 0.97, 0.95, 0.16 deg): at 95 % the far
left is 20x softer than the far right.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace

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
    conservative: bool = False   # True: d_x(Upsilon d_x w) instead of the paper's Upsilon w_xx
    shift: float = 0.0           # the droplet moved by X relative to the gradient: g(x + X)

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
        return 1.0 + self.amp * _profile(self.profile, x + self.shift, self.length)[0]

    def tension(self, x):
        """(Upsilon(x), Upsilon'(x)) in units of G h (per h for the derivative)."""
        if self.prop != "surface_energy":
            return np.full_like(x, self.sigma), np.zeros_like(x)
        g, gp = _profile(self.profile, x + self.shift, self.length)
        return self.sigma + self.amp * g, self.amp * gp

    def corners(self, half_width: float) -> tuple:
        """|x| of the profile's slope jumps inside the domain (a linear ramp's L), else ()."""
        if self.prop == "none" or self.profile != "linear" or not 0.0 < self.length < half_width:
            return ()
        if self.shift != 0.0:
            raise ValueError("a shifted linear ramp's corners are not symmetric: not supported")
        return (self.length,)

    @property
    def decay_length(self) -> float:
        """The longest decay length of the fields beyond the droplet (layer units), from the
        thin-layer limits of a tensioned surface on the bonded incompressible layer: the
        tangential mode (shear stiffness G/h against k^2 Upsilon s^2) decays over
        sqrt(k^2 Upsilon / (G h)) h, the normal one (3 G/(h^3 s^2) against Upsilon s^2) over
        sqrt(2) (Upsilon / (3 G h))^(1/4) h; the softest modulus and the largest tension
        anywhere; times 1.4, the ratio of the measured decay (0.63 / h on the 60 %
        surface-energy scene) to that limit there."""
        ymax = self.sigma + (abs(self.amp) if self.prop == "surface_energy" else 0.0)
        gmin = 1.0 - (abs(self.amp) if self.prop == "shear_modulus" else 0.0)
        tension = ymax / gmin
        return 1.4 * max(math.sqrt(self.k2 * tension), math.sqrt(2.0) * (tension / 3.0) ** 0.25)

    @property
    def domain_c(self) -> float:
        """The default lateral margin (``MeshSpec.domain_c``): 30 h, the paper's scenes' value
        (19 decay lengths of 1.6 h there), or 19 decay lengths where they are longer.  Found
        by a random threshold audit: 63 % of 295 Pa, 46.7 mN/m, h = 23 um, k^2 = 2.1 (decay
        length 8.7 h by this rule) gave Delta theta = -1.80340 deg at c = 30 and -1.799948,
        -1.799947 at c = 60 and 120 (level 0); the full model's -1.8000000 was right."""
        return max(30.0, 19.0 * self.decay_length)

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
        domain_c: lateral half-width = R_ref + domain_c * h (u = w = 0 at the lateral ends);
            the truncation error of Delta theta decays like exp(-0.63 c) on the 60 % surface-
            energy scene (1.3e-3 deg at c = 10, 1e-4 at 14, ~3e-6 at 20): c = 30 is ~1e-8 deg.
            None (default): ``_Nd.domain_c``, 30 or, on layers whose surface tension makes
            the fields decay more slowly, 19 of their longest decay lengths.
    """

    h0: float = 0.25
    grading: float = 0.5
    far_cap: float = 1.0
    domain_c: float | None = None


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
    # the profile's corners (a linear ramp's x = L) as a vertical line of element edges, so
    # that no element or top facet straddles a slope jump of G(x) or Upsilon(x): quadrature
    # across a jump converged like the element size (tenth session: Delta theta on a ramp
    # moved by 1e-2 deg from level 1 to 2 and back)
    for xc in nd.corners(half_width):
        gap = 0.3 * np.min(np.diff(xs))
        if abs(xc - r0) < gap:
            continue                     # no room beside the contact point's vertex
        drop = (np.abs(xs - xc) < gap) & (xs != r0) & (xs != 0.0) & (xs != half_width)
        xs = np.sort(np.append(xs[~drop], xc))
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


def _map_x(xi, r0, r, half_width, corners=()):
    """Piecewise-linear map of reference abscissae: +-r0 -> +-r, +-X/2 and the profile's
    ``corners`` (|x| > 0) fixed.  A corner between r0 and r would fold the map: ValueError."""
    for xc in corners:
        if (xc - r0) * (xc - r) <= 0.0:
            raise ValueError(f"the contact line crosses the profile's corner at {xc:g} h "
                             f"(reference R {r0:g} h, R {r:g} h): build the mesh nearer R")
    knots_ref = np.array(sorted([0.0, r0, half_width, *corners]))
    knots = np.array(sorted([0.0, r, half_width, *corners]))
    return np.sign(xi) * np.interp(np.abs(xi), knots_ref, knots)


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

    def __init__(self, nd: _Nd, p_ref, t, r0: float, r: float, half_width: float, lu=None):
        t0 = time.perf_counter()
        self.r = r
        p = p_ref.copy()
        p[0] = _map_x(p_ref[0], r0, r, half_width, nd.corners(half_width))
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
            if nd.conservative:         # the symmetric form of d_x(Upsilon d_x .): diagnostic
                return y * (k2 * ux * v.grad[0][0] + wx * v.grad[1][0])
            return (y * (k2 * ux * v.grad[0][0] + wx * v.grad[1][0])
                    + yp * (k2 * ux * v[0] + wx * v[1]))

        @LinearForm
        def box(v, w):
            return -v[1]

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
        if lu is None or lu.shape != kff.shape:
            lu = self._factorise(kff + reg)
        self.lu = lu
        rhs = np.zeros((nv + npr, 5))
        rhs[:nv] = loads
        sol = np.zeros((nv + npr, 5))
        # (with the factors of a nearby R the same loop converges too: ~|dR|/R per step)
        for attempt in range(2):
            x = self.lu.solve(rhs[free])
            scale = np.abs(x).max()
            self.refinements, last = 0, np.inf
            for _ in range(40):
                dx = self.lu.solve(rhs[free] - kff @ x)
                x += dx
                self.refinements += 1
                step = np.abs(dx).max()
                if step < 1e-12 * scale or (step > 0.5 * last and step < 1e-10 * scale):
                    break
                last = step
            if step < 1e-10 * scale:
                break
            self.lu = self._factorise(kff + reg)        # the borrowed factors were too far off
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
        xq = np.asarray(fq.global_coordinates())[0]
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

    @staticmethod
    def _factorise(matrix):
        return spla.splu(matrix.tocsc(), permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0,
                         options=dict(SymmetricMode=True))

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


# ------------------------------------------------------------------------------------------
# states and equilibria
# ------------------------------------------------------------------------------------------

@dataclass
class FeState:
    """Energies of one droplet state (SI: J/m, m, rad) on one FE mesh."""

    theta_left_rad: float
    theta_right_rad: float
    contact_half_width_m: float
    pressure_Pa: float
    energy_elastic_J_m: float            # (1/2) a(v, v) = int G eps:eps, the FE energy
    energy_elastic_volume_J_m: float     # the paper's 2 int G (eps_zz^2 + eps_xz^2)
    energy_elastic_clapeyron_J_m: float  # (1/2) int_top (tau_xz u + tau_zz w)
    energy_solid_surface_J_m: float
    energy_liquid_J_m: float
    energy_total_J_m: float              # E_el + E_solid + E_liquid
    ridge_height_left_m: float
    ridge_height_right_m: float
    level: float
    n_dof: int
    n_elements: int
    wall_time_s: float = 0.0

    @property
    def delta_theta_rad(self) -> float:
        return self.theta_right_rad - self.theta_left_rad


@dataclass
class FeEquilibrium:
    """Equilibrium contact angles (rad) and energies on one FE mesh."""

    theta_left_rad: float
    theta_right_rad: float
    delta_theta_rad: float
    state: FeState
    level: float
    n_dof: int
    n_fe_solves: int
    n_factorisations: int
    wall_time_s: float
    gradient_norm: float                 # |dE/d(R, Delta)| at the end (layer units)
    history: list = field(default_factory=list, repr=False)


class FeModel:
    """The full model of one scene on one mesh level, E_total as a function of the angles.

    Parameters
    ----------
    scene : softdrop_cli.physics.params.StaticScene
        SI parameters (h, G, Upsilon, k^2, A, gamma, optional gradient).
    level : float
        Mesh level: element sizes h0 / 2^level (dof count ~ 4^level).
    spec : MeshSpec
        Mesh knobs.
    r_ref : float, optional
        Contact half-width [m] the reference mesh is built for; default R at 90/90 deg.  Every
        other R maps the same mesh (contact vertices moved to +-R, the lateral ends fixed), so
        E_total is a smooth function of the angles.
    conservative : bool
        Diagnostic only: replace the paper's surface terms Upsilon w_xx, k^2 Upsilon u_xx by
        d_x(Upsilon w_x), k^2 d_x(Upsilon u_x) (drops the Upsilon' terms of the weak form).
    """

    def __init__(self, scene: StaticScene, level: float = 1, spec: MeshSpec = MeshSpec(),
                 r_ref: float | None = None, conservative: bool = False, shift_m: float = 0.0):
        self.scene, self.level, self.spec = scene, level, spec
        h = scene.thickness_m
        self.nd = replace(_Nd.of(scene), conservative=conservative, shift=shift_m / h)
        self.r_ref = (r_ref / h if r_ref is not None
                      else _arc(math.pi / 2, math.pi / 2, self.nd.area)[2])
        self.half_width = self.r_ref + (spec.domain_c if spec.domain_c is not None
                                        else self.nd.domain_c)
        self.p_ref, self.t = _reference_mesh(self.r_ref, self.half_width, level, self.nd, spec)
        self._cache: dict[float, _Response] = {}
        self._lu_near = None
        self.n_fe_solves = 0
        self.n_factorisations = 0

    # -- the FE response at one R (layer units) ------------------------------------------
    def response(self, r: float, reuse_factors: bool = False) -> _Response:
        """Cached FE response at half-width r (layer units).  With ``reuse_factors``, or when r
        is within 2e-3 h of the last factorised R, that R's factors are borrowed (iterative
        refinement against the exact matrix: the same solution to round-off)."""
        if r in self._cache:
            return self._cache[r]
        near = self._lu_near is not None and abs(r - self._lu_near[0]) < 2e-3
        lu = self._lu_near[1] if (reuse_factors or near) and self._lu_near else None
        resp = _Response(self.nd, self.p_ref, self.t, self.r_ref, r, self.half_width, lu=lu)
        self.n_fe_solves += 1
        if resp.lu is not lu:
            self.n_factorisations += 1
            self._lu_near = (r, resp.lu)
        if len(self._cache) >= 6:
            self._cache.pop(next(iter(self._cache)))
        self._cache[r] = resp
        return resp

    # -- energies -------------------------------------------------------------------------
    def _energy(self, resp: _Response, theta_l: float, theta_r: float) -> float:
        """E_total (layer units) at R = resp.r; the angles must give that R."""
        c = _loads(theta_l, theta_r, self.nd)
        rho, big, _ = _arc(theta_l, theta_r, self.nd.area)
        return float(c @ resp.m_el @ c) + resp.solid(c) + self.nd.gamma * rho * big

    def theta_sum(self, r: float, delta: float) -> float:
        """Theta = theta_l + theta_r with R(theta_l, theta_r) = r and theta_r - theta_l = delta.

        rho(Theta) sin(Theta/2) cos(delta/2) = R, and rho sin(Theta/2) decreases monotonically
        in Theta on (0, 2 pi), so the root is unique."""
        cd = math.cos(0.5 * delta)

        def f(big):
            return math.sqrt(2.0 * self.nd.area / (big - math.sin(big))) * math.sin(0.5 * big) * cd - r

        lo, hi = max(abs(delta) + 1e-12, 1e-3), 2.0 * math.pi - abs(delta) - 1e-12
        return brentq(f, lo, hi, xtol=1e-15, rtol=8.9e-16, maxiter=200)

    def energy_r_delta(self, resp: _Response, delta: float) -> float:
        big = self.theta_sum(resp.r, delta)
        return self._energy(resp, 0.5 * (big - delta), 0.5 * (big + delta))

    def state(self, theta_l: float, theta_r: float) -> FeState:
        """All energies of the state (theta_l, theta_r) (SI)."""
        t0 = time.perf_counter()
        nd, sc = self.nd, self.scene
        rho, big, r = _arc(theta_l, theta_r, nd.area)
        resp = self.response(r)
        c = _loads(theta_l, theta_r, nd)
        e_scale = sc.shear_modulus_Pa * sc.thickness_m**2
        h = sc.thickness_m
        e_el = float(c @ resp.m_el @ c)
        e_solid = resp.solid(c)
        e_liq = nd.gamma * rho * big
        return FeState(
            theta_left_rad=theta_l, theta_right_rad=theta_r, contact_half_width_m=r * h,
            pressure_Pa=sc.surface_tension_N_m / (rho * h),
            energy_elastic_J_m=e_el * e_scale,
            energy_elastic_volume_J_m=float(c @ resp.m_lit @ c) * e_scale,
            energy_elastic_clapeyron_J_m=float(c @ resp.m_clap @ c) * e_scale,
            energy_solid_surface_J_m=e_solid * e_scale, energy_liquid_J_m=e_liq * e_scale,
            energy_total_J_m=(e_el + e_solid + e_liq) * e_scale,
            ridge_height_left_m=float(resp.w_left @ c) * h,
            ridge_height_right_m=float(resp.w_right @ c) * h,
            level=self.level, n_dof=resp.n_dof, n_elements=resp.n_elements,
            wall_time_s=time.perf_counter() - t0)

    # -- minimisation -------------------------------------------------------------------
    def inner_minimum(self, resp: _Response, delta0: float, step: float = 1e-3):
        """(Delta*, E*) minimising E_total along R = resp.r: Newton on a 5-point central
        difference of dE/dDelta (truncation ~step^4, no FE solves: cheap)."""
        e = lambda d: self.energy_r_delta(resp, d)
        d = delta0
        for _ in range(60):
            em2, em1, e0, ep1, ep2 = (e(d + k * step) for k in (-2, -1, 0, 1, 2))
            g = (em2 - 8.0 * em1 + 8.0 * ep1 - ep2) / (12.0 * step)
            hss = (-em2 + 16.0 * em1 - 30.0 * e0 + 16.0 * ep1 - ep2) / (12.0 * step * step)
            if not hss > 0:
                raise RuntimeError("E_total not convex along the R = const curve")
            move = -g / hss
            move = max(-0.2, min(0.2, move))
            d += move
            if abs(move) < 1e-12:
                break
        return d, e(d)

    def equilibrium(self, start: tuple[float, float] | None = None, dr: float = 2e-4,
                    r_tol: float = 1e-9, order: int = 4) -> FeEquilibrium:
        """Minimise E_total over (theta_l, theta_r) in the coordinates (R, Delta).

        Outer: Newton in R on F(R) = min_Delta E(R, Delta), F' and F'' by fourth-order
        central differences on R, R +- dr, R +- 2 dr (step dr in layer units; truncation
        F^(5) dr^4/30, noise ~1e-14/dr); the inner minimum is taken at every R.  The
        responses at R +- dr, R +- 2 dr borrow the factors of the central R.  (Second-order
        differences, F''' dr^2/6 in F', moved R by ~4e-7 R and Delta theta by ~1e-4 deg
        where F'' changes by 2.6 % per 1e-3 R and dDelta*/d ln R = -5.9 rad: 10 kPa,
        gamma_s = 20 mN/m, 40 % surface energy; on the
        paper's scenes by <= 7e-7 deg.)  ``order`` = 2: those second-order differences (two
        inner minima fewer per step, for timings where that is accurate enough).
        """
        t0 = time.perf_counter()
        nd = self.nd
        if start is None:
            start = (math.pi / 2, math.pi / 2)
        _, _, r = _arc(start[0], start[1], nd.area)
        delta = start[1] - start[0]
        history = []
        f2 = None
        for it in range(30):
            centre = self.response(r)
            d0, e0 = self.inner_minimum(centre, delta)
            dm, em = self.inner_minimum(self.response(r - dr, reuse_factors=True), d0)
            dp, ep = self.inner_minimum(self.response(r + dr, reuse_factors=True), d0)
            if order == 4:
                em2 = self.inner_minimum(self.response(r - 2.0 * dr, reuse_factors=True), dm)[1]
                ep2 = self.inner_minimum(self.response(r + 2.0 * dr, reuse_factors=True), dp)[1]
                f1 = (em2 - 8.0 * em + 8.0 * ep - ep2) / (12.0 * dr)
                f2 = (-em2 + 16.0 * em - 30.0 * e0 + 16.0 * ep - ep2) / (12.0 * dr * dr)
            else:
                f1 = (ep - em) / (2.0 * dr)
                f2 = (ep - 2.0 * e0 + em) / (dr * dr)
            if not f2 > 0:
                raise RuntimeError("F(R) not convex")
            move = max(-0.05, min(0.05, -f1 / f2))
            history.append((r, d0, e0, f1, f2))
            delta = d0 + move * (dp - dm) / (2.0 * dr)
            if abs(move) < r_tol:
                break
            r += move
        big = self.theta_sum(r, d0)
        tl, tr = 0.5 * (big - d0), 0.5 * (big + d0)
        st = self.state(tl, tr)
        return FeEquilibrium(tl, tr, tr - tl, st, self.level, st.n_dof, self.n_fe_solves,
                             self.n_factorisations, time.perf_counter() - t0, abs(f1), history)


# ------------------------------------------------------------------------------------------
# public API
# ------------------------------------------------------------------------------------------

def fe_state(scene: StaticScene, theta_left_rad: float, theta_right_rad: float,
             level: float = 1, spec: MeshSpec = MeshSpec()) -> FeState:
    """Energies (J/m) and ridge heights (m) of a prescribed state on mesh ``level``.

    The reference mesh is built for this state's own R, so no mapping is involved.
    """
    t0 = time.perf_counter()
    r = _arc(theta_left_rad, theta_right_rad, scene.area_m2)[2]
    model = FeModel(scene, level, spec, r_ref=r)
    st = model.state(theta_left_rad, theta_right_rad)
    st.wall_time_s = time.perf_counter() - t0
    return st


def fe_driving_force(scene: StaticScene, theta_left_rad: float, theta_right_rad: float,
                     level: float = 1, spec: MeshSpec = MeshSpec(),
                     shift_m: float | None = None) -> float:
    """The force along +x on the droplet at fixed angles [N/m]: -dE_total/dX with the droplet
    moved by X relative to the gradient (the profile evaluated at x + X), by the central
    difference over X = +-``shift_m`` (default 1e-3 h) on one mesh (built for the state's R;
    the profile moves, the mesh does not, so its discretisation error is smooth in X)."""
    shift = 1e-3 * scene.thickness_m if shift_m is None else shift_m
    r_m = _arc(theta_left_rad, theta_right_rad, scene.area_m2)[2]
    e = [FeModel(scene, level, spec, r_ref=r_m, shift_m=sgn * shift)
         .state(theta_left_rad, theta_right_rad).energy_total_J_m for sgn in (1.0, -1.0)]
    return -(e[0] - e[1]) / (2.0 * shift)


def fe_equilibrium(scene: StaticScene, level: float = 1, spec: MeshSpec = MeshSpec(),
                   start: tuple[float, float] | None = None,
                   conservative: bool = False, order: int = 4) -> FeEquilibrium:
    """Contact angles (rad) minimising E_total on mesh ``level``, with energies and cost.

    Parameters
    ----------
    scene : StaticScene
        SI parameters; ``scene.gradient`` None, or a Gradient of surface_energy (amplitude in
        N/m) or shear_modulus (amplitude in Pa).
    level : float
        Mesh level (element sizes h0 / 2^level; fractional levels allowed).
    start : (theta_l, theta_r) in rad, optional
        Starting angles (e.g. a coarser level's result); default 90/90 deg.  The reference
        mesh is built for the start's R, and the minimum is found on the mapped mesh.
    conservative : bool
        Diagnostic: the surface terms as d_x(Upsilon d_x .) instead of the paper's Upsilon d_xx.
    order : {4, 2}
        Order of the central differences of the outer Newton step in R (``equilibrium``).

    Returns
    -------
    FeEquilibrium
        ``theta_left_rad``, ``theta_right_rad``, ``delta_theta_rad``, the ``state`` at the
        minimum (all energies in J/m), ``n_dof``, ``wall_time_s`` (mesh + all solves).
    """
    t0 = time.perf_counter()
    start = start or (math.pi / 2, math.pi / 2)
    r = _arc(start[0], start[1], scene.area_m2)[2]
    model = FeModel(scene, level, spec, r_ref=r, conservative=conservative)
    eq = model.equilibrium(start=start, order=order)
    eq.wall_time_s = time.perf_counter() - t0
    return eq


@dataclass
class Convergence:
    """FE equilibria on successive levels and a Richardson estimate of the finest one's error."""

    levels: list
    results: list                       # FeEquilibrium per level
    observed_order: float               # of Delta theta: p in err ~ H^p (H = element size), from
                                        # the last three levels; nan if not monotone
    error_estimate: dict                # absolute error of the finest level's values
    extrapolated: dict                  # Richardson-extrapolated values


def _richardson(values, ratio):
    """(order, error of the last value, extrapolated value) of a sequence at size ratio 1/ratio."""
    v = np.asarray(values, dtype=float)
    if v.size < 2:
        return float("nan"), float("nan"), float(v[-1])
    if v.size >= 3 and (v[-2] - v[-3]) != 0 and (v[-1] - v[-2]) != 0:
        q = (v[-2] - v[-3]) / (v[-1] - v[-2])
        p = math.log(abs(q)) / math.log(ratio) if q > 0 else float("nan")
    else:
        p = float("nan")
    if p == p and p > 0.5:
        err = (v[-1] - v[-2]) / (ratio**p - 1.0)
        return p, abs(err), float(v[-1] + err)
    # no regular convergence (pre-asymptotic, or two levels only): the last difference itself
    # is the error bar, and the finest value is not extrapolated
    return p, abs(v[-1] - v[-2]), float(v[-1])


def fe_convergence(scene: StaticScene, levels=(-1, 0, 1), spec: MeshSpec = MeshSpec(),
                   warm: bool = True, log=None, start=None) -> Convergence:
    """Equilibria on ``levels`` (equally spaced), each started from the previous result.

    The error estimate of the finest level is Richardson's (v_n - v_{n-1}) / (r^p - 1) with
    the observed order p from the last three levels, r = 2^(level step) the size ratio; where
    the differences do not fall monotonically (p unavailable or below 0.5) it is |v_n - v_{n-1}|
    and the finest value is kept unextrapolated.  ``start``: angles (rad) for the first level.
    """
    results = []
    for lev in levels:
        eq = fe_equilibrium(scene, lev, spec, start=start if warm else None)
        results.append(eq)
        if log:
            log(eq)
        start = (eq.theta_left_rad, eq.theta_right_rad)
    ratio = 2.0 ** (levels[-1] - levels[-2]) if len(levels) > 1 else 2.0
    keys = {
        "theta_left_rad": [r.theta_left_rad for r in results],
        "theta_right_rad": [r.theta_right_rad for r in results],
        "delta_theta_rad": [r.delta_theta_rad for r in results],
        "energy_total_J_m": [r.state.energy_total_J_m for r in results],
        "energy_elastic_J_m": [r.state.energy_elastic_J_m for r in results],
        "energy_solid_surface_J_m": [r.state.energy_solid_surface_J_m for r in results],
    }
    err, extra = {}, {}
    for k, vals in keys.items():
        p, err[k], extra[k] = _richardson(vals, ratio)
        if k == "delta_theta_rad":
            order = p
    return Convergence(list(levels), results, order, err, extra)


def format_result(eq: FeEquilibrium) -> str:
    """One table row: level, dof, time, angles (deg), Delta theta (deg), E_total (J/m)."""
    d = math.degrees
    return (f"{eq.level:5.2f} {eq.n_dof:8d} {eq.wall_time_s:7.1f}s {d(eq.theta_left_rad):13.8f} "
            f"{d(eq.theta_right_rad):13.8f} {d(eq.delta_theta_rad):12.8f} "
            f"{eq.state.energy_total_J_m:.10e}")


PAPER = dict(thickness_m=50e-6, surface_stiffness_k2=1.0, area_m2=600 * math.pi * 1e-12,
             surface_tension_N_m=0.064)


def paper_scene(kind: str = "uniform", relative: float = 0.0, length_m: float = 50e-6,
                profile: str = "arctan", modulus_Pa: float | None = None) -> StaticScene:
    """The paper's scene: 'uniform' (G = 1 kPa, gamma_s = 40 mN/m), 'surface_energy'
    (G = 1 kPa, a = relative * 40 mN/m) or 'stiffness' (G = 5 kPa unless given,
    gamma_s = 40 mN/m, a = relative * G)."""
    from softdrop_cli.physics.params import Gradient
    if kind == "uniform":
        return StaticScene(shear_modulus_Pa=modulus_Pa or 1000.0, surface_energy_N_m=0.040, **PAPER)
    if kind == "surface_energy":
        return StaticScene(shear_modulus_Pa=modulus_Pa or 1000.0, surface_energy_N_m=0.040,
                           gradient=Gradient("surface_energy", relative * 0.040, length_m, profile),
                           **PAPER)
    if kind == "stiffness":
        g = modulus_Pa or 5000.0
        return StaticScene(shear_modulus_Pa=g, surface_energy_N_m=0.040,
                           gradient=Gradient("shear_modulus", relative * g, length_m, profile),
                           **PAPER)
    raise ValueError(kind)


# best converged Delta theta (deg) of the docstring's tables, the benchmarks' error reference
BEST_DELTA_THETA_DEG = {("surface_energy", 0.6): 55.664424, ("stiffness", 0.5): 0.974021}


def work_precision(levels=(-1, 0, 1), cases=(("surface_energy", 0.6), ("stiffness", 0.5)),
                   spec: MeshSpec = MeshSpec(), out=print):
    """Time against achieved error of Delta theta for the two large-gradient scenes.

    For each case the equilibria on ``levels`` (each warm-started from the previous level),
    the error of each level measured against BEST_DELTA_THETA_DEG (+- 3e-5 / 1.4e-5 deg) or,
    for other cases, the Richardson estimate of this run, printed as a table (no pass/fail).
    Returns the rows as dicts.
    """
    rows = []
    for kind, rel in cases:
        conv = fe_convergence(paper_scene(kind, rel), levels, spec)
        best = conv.extrapolated["delta_theta_rad"]
        if (kind, rel) in BEST_DELTA_THETA_DEG:
            best = math.radians(BEST_DELTA_THETA_DEG[(kind, rel)])
        out(f"{kind} a/mean = {rel:+.2f}: Delta theta best {math.degrees(best):.7f} deg"
            f" (order {conv.observed_order:.2f}, finest-level error estimate "
            f"{math.degrees(conv.error_estimate['delta_theta_rad']):.1e} deg)")
        out(" level      dof  time [s]  Delta theta [deg]   error [deg]   E_total [J/m]")
        for r in conv.results:
            err = abs(r.delta_theta_rad - best)
            out(f"{r.level:6.2f} {r.n_dof:8d} {r.wall_time_s:9.1f}  {math.degrees(r.delta_theta_rad):17.8f}"
                f"   {math.degrees(err):.2e}   {r.state.energy_total_J_m:.10e}")
            rows.append(dict(case=kind, relative=rel, level=r.level, n_dof=r.n_dof,
                             wall_time_s=r.wall_time_s, delta_theta_deg=math.degrees(r.delta_theta_rad),
                             error_deg=math.degrees(err), energy_total_J_m=r.state.energy_total_J_m))
    return rows


if __name__ == "__main__":          # python tests/fe_reference.py [levels...]
    import sys
    work_precision(tuple(float(a) for a in sys.argv[1:]) or (-1, 0, 1))
