"""O(a) correction for a stiffness gradient G(x) = Gbar + a g~(x) ([Gvar], [BVP1], docs/model.md 6).

Nondimensional (lengths / h, stresses / Gbar; uniform tensions sigma, kappa = k^2 sigma, as
``layer``).  Writing tau = 2 (1 + a g~) eps - p I and expanding, the O(a) problem is the uniform
layer loaded by the eigenstress tau* = 2 g~ eps0 (eps0 the O(1) strain, trace-free): in [BVP1]
the bulk force div tau* = g~ Lap u0 + g~' (2 d_x u0, d_z u0 + d_x w0) and the top tractions
-tau*.n = (-g~ (d_z u0 + d_x w0), -2 g~ d_z w0); p1 is part of the unknown.

Forcing.  tau* is built in PHYSICAL space (docs/model.md 6): eps0^(s, z_i) in closed form at the z
nodes, inverse FFT, times g~(x), FFT (``eigenstress_forcing``) -- no principal-value
convolution with F[g~']/s.  With g~ given as a callable the product is formed on a grid twice
as dense (eps0^ evaluated up to twice the Nyquist wavenumber): no aliasing, and tau*^ is exact
below the solution grid's Nyquist (g~^ decays like e^{-L s}).  On the solution grid itself the
last ~few/L modes are polluted (convolution cut at Nyquist); that is harmless for u1 and E1 but
made E2 converge only at third order in dx (fourth with the dense product).

Per wavenumber (``eigenstress_response``) the unknowns are Y = (u^, w^, Sigma_xz^, Sigma_zz^),
Sigma = 2 eps - p I + tau* the total O(a) stress.  div Sigma = 0 carries no body force; the
eigenstress enters the constitutive law only, so no derivative of tau* (or of the log-singular
eps0) is ever formed:
    U' = S - i s W - t_xz,  W' = -i s U,  S' = 4 s^2 U - i s Q + 2 i s t_zz,  Q' = -i s S,
base U = W = 0, top S = -kappa s^2 U, Q = -sigma s^2 W ([BVP1_bc1], [BVP1_bc2]).  Particular
solution: the free-space Green's function -- a source at xi makes the jump (-t_xz, 0,
2 i s t_zz, 0) -- is, above xi, the bottom-type mode w^ = D eta e^{-eta}, eta = s(z - xi),
below it the top-type mode B zeta e^{-zeta}, zeta = s(xi - z), with B = (i t_xz + t_zz)/2,
D = (i t_xz - t_zz)/2.  This is the paper's kernel psi(sz)/(2 s^3) of [uwhat1], [Fhat] (psi =
-sinh + xi cosh) rewritten with decaying exponentials only, so nothing overflows for any s h
(tested to 1e7).  A base mode cancelling the particular solution's base values and
``layer.interior_coefficients`` for the residual top tractions (the same 2x2 system with
surface tension as at O(1)) fix the four conditions.  s = 0 is simple shear: U(1) = -int t_xz.

z discretisation.  The product g~ eps0 is pointwise in z, so the forcing exists only on one
z grid shared by all s; the Green's-function integrals are then done per s on that grid.
Nodes: Gauss-Legendre in u = ln(1 - z + delta), delta = 10/s_max (``z_nodes``).  Every
exponential e^{-s(1-z)}, s <= s_max, is smooth in u uniformly in s (analytic in a strip of
half-width pi/2; the linear part of the map at depths < delta keeps the top end regular), so
one graded grid resolves the boundary layers ~1/s of all wavenumbers at once; a grid in
zeta = s(1 - z) per s would need one FFT per (s, node).  Surface values need only the end-point
integrals J_m^-(1) = int_0^1 e^{-s(1-xi)} (s(1-xi))^m f dxi and J_m^+(0) (smooth integrands:
Gauss rule, spectral).  Interior values need the Volterra integrals J_m^-(z), J_m^+(z), whose
kernel is sharper than the grid when s (1 - z) >> 1: product integration per s -- on each
interval the node values' global interpolant (in u) is sampled at 8 Chebyshev points and fitted
by a degree-7 polynomial, and e^{-s t} t^k is integrated exactly (``exp_moments``), then two
recursive sweeps (only decaying factors e^{-s dz}).  For comparison, plain Gauss-Legendre in
z (the same code with delta -> inf) on the manufactured test of the tests (random loads,
uniform modulus change) reaches 5e-7 (s_max h = 661) and 1e-5 (s_max h = 3000) with 128
nodes, and stalls near 1e-6 with 256; the log map gives 2e-14 and 5e-13 with 32 nodes.

Convergence study (scene of docs/model.md 1 unless noted, theta = (93, 99) deg, arctan profile,
errors against nz = 112: max|du1^| + max|dw1^| relative to max|w1^|, E2 relative to E00):
    scene (sigma, s_max h, ell)       nz = 16   24      32      default nz     (E2 there)
    paper, n = 2^14 (0.8, 661, 4.2)        7e-8    9e-13   2e-14   38: 3e-14      (1e-16)
    paper, n = 2^16 (0.8, 3110, 5.7)       2e-6    1e-10   2e-14   52: 8e-15      (6e-17)
    soft, G = 100 Pa (8, 311, 3.5)         1e-9    4e-14   4e-14   32: 4e-14      (4e-16)
    stiff, G = 100 kPa (0.008, 972, 4.6)   6e-7    7e-11   7e-15   42: 5e-15      (2e-16)
    thick, h = 1 mm (0.04, 3888, 6.0)      2e-5    9e-9    3e-12   54: 2e-14      (9e-15)
    sharp, L = 1 um (0.8, 1944, 5.3)       9e-7    4e-11   3e-14   48: 6e-14      (3e-10)
ell = ln((1 + delta)/delta).  Exponential convergence at about 2.6/ell decades per node
(``test_z_discretisation_converges_exponentially`` asserts the rate and the bound); the
default nz = 9 ell (``default_nz``, >= 16) is at round-off for u1^, w1^ and E1 (<= 1e-16 of
E00) in every case.  The interior (E2, E3) converges at half that rate (interpolation rather
than quadrature) and only algebraically (~nz^-4) when tau* has O(1) high-wavenumber content
at the base -- the base boundary layers e^{-s z} are not graded -- as with L << h on a thin
layer (sharp: 3e-10 at the default) or a domain narrower than the layer (its seam).  In dx
(same domain) E1 converges at fourth order (1.2e-10, 7.6e-12, 4.8e-13 of E00 between 2^11 ..
2^14 points on the paper's domain), B2, E2, E3 at fourth order or faster.

Energies (``StiffnessCorrection``).  E(a) = 2 int int (1 + a g~)|eps0 + a eps1|^2 (docs/model.md 7):
E00 = ``state.evaluate``'s volume energy, E1 = 2 int int g~|eps0|^2 (physical space, dense
grid) + 4 int int eps0:eps1, E2 = 2 int int |eps1|^2 + 4 int int g~ eps0:eps1 (the last is
int int tau*:eps1, Parseval), E3 = 2 int int g~|eps1|^2 (physical space), each a Gauss sum over
the nodes; boundary form B(a) = 1/2 int (tau.n).(u0 + a u1).  Reciprocity makes E1 = B1 exactly
(l0(u1) = -int int tau*:eps0, since a(u0, u1) = a(u1, u0)); E2 - B2 = -a(u1, u1)/2 != 0: the
O(a^2) truncation measure (about -3e-3 G h^2 on the paper's scene, 3.6% of E00 per a^2).
Beyond the last solved mode the densities are integrated analytically from the local large-s
form of u1 (``asymptote_lines``: each contact line sees the modulus 1 + a g~(x_l), plus the
O(s^-4) g~'(x_l) terms), which is what makes E1 fourth order (third without the g~' terms).

Contact lines.  The slope jump A = c/tension is set by the tension alone and does not change;
the xi log xi coefficient b = A q/pi, q = 2 G/tension, scales with the local modulus:
db = g~(x_l) b_0 per unit a (``log_u``, ``log_w``; u1^ ~ -pi db e^{-isx_l}/s^3 checked against
the solved spectra in the tests).

Cost (one call, default nz, pyFFTW, 2 cores; the interior sweep, O(ns nz 16 (nz + 1)), and
the 2 nz transforms of the dense product dominate; one BLAS thread): n = 2^14 (nz 38) 0.44 s,
0.12 s with interior=False; n = 2^16 (nz 52) 2.7-3.1 s, 0.85 s (``state.evaluate`` of the
uniform state: 0.008 s and 0.03 s).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field

import numpy as np

from . import energy, layer
from .loads import ContactLoads
from .profile_kinks import ProfileKinks

# --------------------------------------------------------------------------------------------
# z nodes
# --------------------------------------------------------------------------------------------

_Q_LOCAL = 8          # points (polynomial degree + 1) of the local representation per interval


@dataclass(frozen=True)
class ZNodes:
    """Gauss-Legendre nodes in u = ln(1 - z + delta), sorted by z ascending.

    ``z``, ``depth`` = 1 - z and ``weight`` (the GL weights times dz/du, so that
    sum(weight * f(z)) ~ int_0^1 f dz).  For the interior sweep: ``edges`` = [0, z..., 1],
    ``widths`` of the nz + 1 intervals between them, and per interval the maps from the node
    values to the coefficients of the local polynomial in tau = (top - xi)/width (``coef_down``)
    and in tau' = (xi - bottom)/width (``coef_up``), each (nz + 1, q, nz).
    """

    nz: int
    delta: float
    z: np.ndarray
    depth: np.ndarray
    weight: np.ndarray
    edges: np.ndarray
    widths: np.ndarray
    coef_down: np.ndarray
    coef_up: np.ndarray

    @functools.cached_property
    def coef_both(self) -> np.ndarray:
        """(2 (nz + 1) q, nz): both coefficient maps stacked, for one matrix product."""
        return np.concatenate([self.coef_down, self.coef_up]).reshape(-1, self.nz)


def _barycentric_matrix(nodes, weights, targets):
    """Lagrange interpolation matrix from ``nodes`` (barycentric ``weights``) to ``targets``."""
    diff = targets[:, None] - nodes[None, :]
    exact = diff == 0.0
    diff = np.where(exact, 1.0, diff)
    m = weights[None, :] / diff
    m /= m.sum(axis=1, keepdims=True)
    rows = exact.any(axis=1)
    m[rows] = exact[rows].astype(float)
    return m


@functools.lru_cache(maxsize=32)
def z_nodes(nz: int, delta: float, q: int = _Q_LOCAL) -> ZNodes:
    """The z discretisation: nz GL nodes in u = ln(1 - z + delta) on [ln delta, ln(1 + delta)]."""
    t, w = np.polynomial.legendre.leggauss(nz)
    ua, ub = np.log(delta), np.log1p(delta)
    um, uh = 0.5 * (ua + ub), 0.5 * (ub - ua)
    u = um + uh * t
    eu = np.exp(u)
    depth = eu - delta
    weight = w * uh * eu
    # barycentric weights of GL nodes: (-1)^j sqrt((1 - t^2) w)
    bw = (-1.0) ** np.arange(nz) * np.sqrt((1.0 - t * t) * w)
    order = np.argsort(-t)                      # z ascending = depth descending = t descending
    t, depth, weight, bw = t[order], depth[order], weight[order], bw[order]
    z = 1.0 - depth
    edges = np.concatenate([[0.0], z, [1.0]])
    widths = np.diff(edges)
    tau = 0.5 * (1.0 - np.cos((2.0 * np.arange(q) + 1.0) * np.pi / (2.0 * q)))   # (0, 1)
    v_down = tau[:, None] ** np.arange(q)
    v_up = (1.0 - tau[:, None]) ** np.arange(q)
    coef_down = np.empty((nz + 1, q, nz))
    coef_up = np.empty((nz + 1, q, nz))
    for i in range(nz + 1):
        xi = edges[i + 1] - tau * widths[i]
        tt = (np.log(1.0 - xi + delta) - um) / uh
        lag = _barycentric_matrix(t, bw, tt)
        coef_down[i] = np.linalg.solve(v_down, lag)
        coef_up[i] = np.linalg.solve(v_up, lag)
    return ZNodes(nz, delta, z, depth, weight, edges, widths, coef_down, coef_up)


def exp_moments(lam, kmax: int):
    """M_k(lam) = int_0^1 e^{-lam tau} tau^k d tau, k = 0..kmax, for lam >= 0 (last axis k).

    Upward recurrence M_k = (k M_{k-1} - e^{-lam})/lam where lam >= kmax (stable there);
    below, M_kmax from its positive series e^{-lam} sum_j lam^j kmax!/(kmax + j + 1)! and the
    downward recurrence M_{k-1} = (lam M_k + e^{-lam})/k.  Relative accuracy ~ 1e-16 for all lam.
    """
    lam = np.asarray(lam, dtype=float)
    out = np.empty(lam.shape + (kmax + 1,))
    e = np.exp(-lam)
    big = lam >= kmax
    if np.any(big):
        lb, eb = lam[big], e[big]
        m = -np.expm1(-lb) / lb
        out[big, 0] = m
        for k in range(1, kmax + 1):
            m = (k * m - eb) / lb
            out[big, k] = m
    small = ~big
    if np.any(small):
        ls, es = lam[small], e[small]
        term = np.full(ls.shape, 1.0 / (kmax + 1))
        total = term.copy()
        for j in range(1, 200):
            term = term * ls / (kmax + j + 1)
            total += term
            if np.all(term < 1e-17 * total):
                break
        m = es * total
        out[small, kmax] = m
        for k in range(kmax, 0, -1):
            m = (ls * m + es) / k
            out[small, k - 1] = m
    return out


# --------------------------------------------------------------------------------------------
# the uniform layer under an eigenstress, per wavenumber
# --------------------------------------------------------------------------------------------

def _top_bottom_parts(s, a_, b_, c_, d_, zeta, eta, e_zeta=None, e_eta=None):
    """a(zeta) = (A - B + B zeta) e^{-zeta}, b(eta) = (C - D + D eta) e^{-eta} (layer basis);
    ``e_zeta``, ``e_eta``: the exponentials when they are known."""
    top = (a_ - b_ + b_ * zeta) * (np.exp(-zeta) if e_zeta is None else e_zeta)
    bot = (c_ - d_ + d_ * eta) * (np.exp(-eta) if e_eta is None else e_eta)
    return top, bot


def _end_kernels(s1, nodes):
    """(zt, zb, e^{-zt}, e^{-zb}, kt0, kb0, kt1, kb1) at wavenumbers ``s1`` (ns, 1): zt = s(1 - z),
    zb = s z at the nodes, and the Gauss-rule weights of the end-point integrals J_m^-(1),
    J_m^+(0) (``eigenstress_response``)."""
    zt, zb = s1 * nodes.depth, s1 * nodes.z
    ezt, ezb = np.exp(-zt), np.exp(-zb)
    kt0, kb0 = nodes.weight * ezt, nodes.weight * ezb
    return zt, zb, ezt, ezb, kt0, kb0, kt0 * zt, kb0 * zb


def _at(value, mask):
    """A tension given per wavenumber (an array: the travelling layer's sigma/g(s)) restricted
    to ``mask``; a scalar unchanged."""
    return value[mask] if np.ndim(value) else value


def layer_strain_at_nodes(s, t_hat, n_hat, sigma, kappa, nodes: ZNodes):
    """O(1) strains (eps_zz^, eps_xz^) of the uniform layer at the z nodes, shape (ns, nz).
    ``sigma``, ``kappa``: scalars, or arrays (ns,) (a complex modulus divided out per s).

    eps_zz^ = s (a - b), eps_xz^ = i s (a + b) with the interior coefficients of
    ``layer.interior_coefficients``; s = 0 is simple shear, eps_xz^ = T^(0)/2.
    """
    s = np.asarray(s, dtype=float)
    e_zz = np.zeros((s.size, nodes.nz), dtype=complex)
    e_xz = np.zeros((s.size, nodes.nz), dtype=complex)
    pos = s > 0
    sp = s[pos][:, None]
    a_, b_, c_, d_ = (v[:, None] for v in layer.interior_coefficients(
        s[pos], t_hat[pos], n_hat[pos], _at(sigma, pos), _at(kappa, pos)))
    top, bot = _top_bottom_parts(sp, a_, b_, c_, d_, sp * nodes.depth, sp * nodes.z)
    e_zz[pos] = sp * (top - bot)
    e_xz[pos] = 1j * sp * (top + bot)
    e_xz[~pos] = 0.5 * np.asarray(t_hat)[~pos][:, None]
    return e_zz, e_xz


@dataclass
class EigenstressResponse:
    """Response of the uniform layer (G = 1, tensions sigma, kappa, bonded base) to an eigenstress.

    ``u_hat``, ``w_hat``: surface displacement transforms (ns,); ``e_zz``, ``e_xz``: strain
    transforms at the z nodes (ns, nz), or None when the interior was not asked for.
    ``sweep_surface``: (u, w) at z = 1 from the interior sweep, for the consistency check.
    """

    u_hat: np.ndarray
    w_hat: np.ndarray
    e_zz: np.ndarray | None = None
    e_xz: np.ndarray | None = None
    sweep_surface: tuple | None = None


class SweepOperator:
    """The product-integration sweeps of ``_sweeps`` at fixed wavenumbers and nodes, with the
    moments and the node-to-local-polynomial maps contracted once:
    W[s, (dir, m, i), j] = width_i sum_k M_m(lam_is)[k] coef_dir[i, k, j], so that one batched
    matrix product per application gives every interval's local integrals (4x fewer operations
    than contracting per call, for repeated solves at the same wavenumbers)."""

    def __init__(self, s, nodes: ZNodes):
        nint, q = nodes.coef_down.shape[:2]
        self.nint, self.nz = nint, nodes.nz
        lam = nodes.widths[:, None] * s[None, :]                  # (nint, ns)
        mom = np.moveaxis(exp_moments(lam, q), -1, 1)             # (nint, q+1, ns)
        m0 = mom[:, :q]
        m1 = lam[:, None, :] * mom[:, 1:]
        w = nodes.widths[:, None, None]
        blocks = [np.einsum("iks,ikj->sij", mk, coef) * w.reshape(1, -1, 1)
                  for coef in (nodes.coef_down, nodes.coef_up) for mk in (m0, m1)]
        self.weights = np.concatenate(blocks, axis=1)             # (ns, 4 nint, nz)
        self.ex = np.exp(-lam)[..., None]
        self.lam = lam[..., None]
        self.size = s.size
        self._kernels = None
        self._s, self._nodes = s, nodes

    def kernels(self):
        """``_end_kernels`` of this operator's wavenumbers and nodes, formed once."""
        if self._kernels is None:
            self._kernels = _end_kernels(self._s[:, None], self._nodes)
        return self._kernels

    def part(self, lo: int, hi: int) -> "SweepOperator":
        """The operator of the wavenumbers lo..hi-1 of this one's (views, nothing recomputed)."""
        out = object.__new__(SweepOperator)
        out.nint, out.nz = self.nint, self.nz
        out.weights = self.weights[lo:hi]
        out.ex, out.lam = self.ex[:, lo:hi], self.lam[:, lo:hi]
        out.size = hi - lo
        out._s, out._nodes = self._s[lo:hi], self._nodes
        out._kernels = (None if self._kernels is None
                        else tuple(k[lo:hi] for k in self._kernels))
        return out

    def __call__(self, f):
        """``_sweeps`` of f (ns, nz, nc)."""
        ns, nz, nc = f.shape
        nint = self.nint
        fr = np.ascontiguousarray(f).view(np.float64)             # (ns, nz, 2 nc)
        loc = np.matmul(self.weights, fr)                         # (ns, 4 nint, 2 nc)
        loc = loc.view(complex).reshape(ns, 4, nint, nc)
        loc = np.ascontiguousarray(loc.transpose(1, 2, 0, 3))    # (4, nint, ns, nc)
        return _recursions(loc[0], loc[1], loc[2], loc[3], self.ex, self.lam, ns, nz, nc)


def _recursions(l0d, l1d, l0u, l1u, ex, lamc, ns, nz, nc):
    """The two exponential recursions over the intervals (upward J^-, downward J^+).

    ``l*`` (nint, ns, nc) local integrals, ``ex`` = e^{-lam}, ``lamc`` = lam, (nint, ns, 1).
    Edge values are stored interval-major (contiguous writes) and moved to (ns, nz, nc) once.
    """
    nint = ex.shape[0]
    out = np.empty((4, nz + 2, ns, nc), dtype=complex)             # values at the edges
    out[0, 0] = out[1, 0] = 0.0
    out[2, -1] = out[3, -1] = 0.0
    for i in range(nint):                                          # upward: J^-
        out[1, i + 1] = ex[i] * (out[1, i] + lamc[i] * out[0, i]) + l1d[i]
        out[0, i + 1] = ex[i] * out[0, i] + l0d[i]
    for i in range(nint - 1, -1, -1):                              # downward: J^+
        out[3, i] = ex[i] * (out[3, i + 1] + lamc[i] * out[2, i + 1]) + l1u[i]
        out[2, i] = ex[i] * out[2, i + 1] + l0u[i]
    inner = np.moveaxis(out[:, 1:-1], 1, 2)                        # (4, ns, nz, nc)
    return inner, (out[0, -1], out[1, -1]), (out[2, 0], out[3, 0])


def _sweeps(s, f, nodes: ZNodes, operator: SweepOperator | None = None):
    """Exponential-kernel integrals of f (ns, nz, nc) at the nodes:
    J_m^-(z) = int_0^z e^{-s(z-xi)} (s(z-xi))^m f d xi,  J_m^+(z) = int_z^1 e^{-s(xi-z)} (s(xi-z))^m f d xi,
    m = 0, 1.  Product integration: on each interval f is the degree-(q-1) polynomial through the
    global interpolant (in u) at q Chebyshev points; the kernel is integrated exactly
    (``exp_moments``), so the rule is exact for e^{-s t} times polynomials for every s.
    Returns (J0m, J1m, J0p, J1p) at the nodes, each (ns, nz, nc), and (J0m, J1m) at z = 1,
    (J0p, J1p) at z = 0, each (ns, nc).  ``operator``: a ``SweepOperator`` for these s and
    nodes (repeated solves), else the contraction is done here.
    """
    if operator is not None:
        return operator(f)
    ns, nz, nc = f.shape
    nint, q = nodes.coef_down.shape[:2]
    lam = nodes.widths[:, None] * s[None, :]                      # (nint, ns), interval-major
    mom = np.moveaxis(exp_moments(lam, q), -1, 1)                 # (nint, q+1, ns)
    m0 = mom[:, :q]
    m1 = lam[:, None, :] * mom[:, 1:]
    # local coefficients from the node values: one real matrix product per direction
    fr = np.ascontiguousarray(np.moveaxis(f, 1, 0)).reshape(nz, -1).view(np.float64)
    w = nodes.widths[:, None, None]

    c_all = (nodes.coef_both @ fr).reshape(2, nint, q, ns, 2 * nc)

    def local(c, mk):
        return (w * np.einsum("iks,iksr->isr", mk, c)).view(complex)   # (nint, ns, nc)

    l0d, l1d = local(c_all[0], m0), local(c_all[0], m1)
    l0u, l1u = local(c_all[1], m0), local(c_all[1], m1)
    return _recursions(l0d, l1d, l0u, l1u, np.exp(-lam)[..., None], lam[..., None], ns, nz, nc)


def eigenstress_response(s, t_xz, t_zz, nodes: ZNodes, sigma: float, kappa: float,
                         interior: bool = True,
                         sweeps: SweepOperator | None = None) -> EigenstressResponse:
    """Solve the uniform layer loaded by the eigenstress tau* (trace-free) at one set of s.

    Unknowns per wavenumber Y = (U, W, S, Q) = (u^, w^, Sigma_xz^, Sigma_zz^) with Sigma the total
    stress 2 eps - p I + tau*; equilibrium has no body force in terms of Sigma and the eigenstress
    enters only the constitutive law, so no derivative of tau* is needed:
        U' = S - i s W - t_xz,  W' = -i s U,  S' = 4 s^2 U - i s Q + 2 i s t_zz,  Q' = -i s S;
    base U = W = 0; top S = -kappa s^2 U, Q = -sigma s^2 W ([BVP1_bc1], [BVP1_bc2]).
    Particular solution: the free-space Green's function (a delta source at xi makes a jump
    (f1, 0, f3, 0) = (-t_xz, 0, 2 i s t_zz) in Y) is, above xi, the bottom-type mode
    w^ = D eta e^{-eta}, eta = s(z - xi), and below it the top-type mode B zeta e^{-zeta},
    zeta = s(xi - z), with B = (i t_xz + t_zz)/2, D = (i t_xz - t_zz)/2; every exponential
    decays, so nothing overflows.  The homogeneous part (a base mode that cancels the
    particular solution's base values, then ``layer.interior_coefficients`` with the residual
    top tractions) fixes the four boundary conditions.

    ``t_xz``, ``t_zz``: (ns, nz) transforms of tau*_xz, tau*_zz at the nodes; ``sigma``,
    ``kappa`` scalars or (ns,) arrays (``stiffness_moving`` divides a complex modulus out per s).
    Surface values
    use the end-point integrals J^-(1), J^+(0) by the nodes' Gauss rule (smooth integrands in u,
    spectrally accurate); interior strains use the product-integration sweeps (``_sweeps``;
    ``sweeps`` a ``SweepOperator`` for the positive wavenumbers among ``s``, for repeated
    solves).
    """
    s = np.asarray(s, dtype=float)
    t_xz = np.asarray(t_xz, dtype=complex)
    t_zz = np.asarray(t_zz, dtype=complex)
    ns = s.size
    u_hat = np.zeros(ns, dtype=complex)
    w_hat = np.zeros(ns, dtype=complex)
    e_zz = np.zeros((ns, nodes.nz), dtype=complex) if interior else None
    e_xz = np.zeros((ns, nodes.nz), dtype=complex) if interior else None
    sw_u = np.zeros(ns, dtype=complex)
    sw_w = np.zeros(ns, dtype=complex)
    zero = s == 0.0
    if np.any(zero):                      # s = 0: W = S = 0, U' = -t_xz
        u_hat[zero] = -(t_xz[zero] @ nodes.weight)
        sw_u[zero] = u_hat[zero]
        if interior:
            e_xz[zero] = -0.5 * t_xz[zero]
    pos = ~zero
    if not np.any(pos):
        return EigenstressResponse(u_hat, w_hat, e_zz, e_xz, (sw_u, sw_w))
    sp = s[pos]
    s1 = sp[:, None]
    fx, fz = t_xz[pos], t_zz[pos]
    # end-point integrals by the Gauss rule
    zt, zb, ezt, ezb, kt0, kb0, kt1, kb1 = _end_kernels(s1, nodes)

    def bd(jx, jz):
        return 0.5 * (1j * jx + jz), 0.5 * (1j * jx - jz)         # (B, D) combinations

    _, d0 = bd(np.sum(kt0 * fx, 1), np.sum(kt0 * fz, 1))          # J_0^-[D](1)
    _, d1 = bd(np.sum(kt1 * fx, 1), np.sum(kt1 * fz, 1))
    b0, _ = bd(np.sum(kb0 * fx, 1), np.sum(kb0 * fz, 1))          # J_0^+[B](0)
    b1, _ = bd(np.sum(kb1 * fx, 1), np.sum(kb1 * fz, 1))
    sigma, kappa = _at(sigma, pos), _at(kappa, pos)       # per-s tensions (travelling layer)
    u_hat[pos], w_hat[pos], coeffs = _close(sp, d0, d1, b0, b1, sigma, kappa)
    if not interior:
        return EigenstressResponse(u_hat, w_hat)
    a_, b_, c_, d_ = (v[:, None] for v in coeffs)
    inner, top_j, bot_j = _sweeps(sp, np.stack([fx, fz], axis=-1), nodes, sweeps)
    j0m, j1m, j0p, j1p = (bd(v[..., 0], v[..., 1]) for v in inner)   # each (B, D)
    ezz_p = s1 * ((j0m[1] - j1m[1]) - (j0p[0] - j1p[0]))
    s_p = 2j * s1 * (j1m[1] - j0m[1] + j1p[0] - j0p[0])
    top, bot = _top_bottom_parts(s1, a_, b_, c_, d_, zt, zb, ezt, ezb)
    e_zz[pos] = ezz_p + s1 * (top - bot)
    e_xz[pos] = 0.5 * (s_p - fx) + 1j * s1 * (top + bot)
    # the sweep's own surface values (consistency check against the Gauss rule)
    _, sd0 = bd(top_j[0][:, 0], top_j[0][:, 1])
    _, sd1 = bd(top_j[1][:, 0], top_j[1][:, 1])
    sb0, _ = bd(bot_j[0][:, 0], bot_j[0][:, 1])
    sb1, _ = bd(bot_j[1][:, 0], bot_j[1][:, 1])
    sw_u[pos], sw_w[pos], _ = _close(sp, sd0, sd1, sb0, sb1, sigma, kappa)
    return EigenstressResponse(u_hat, w_hat, e_zz, e_xz, (sw_u, sw_w))


#: wavenumbers per piece of ``eigenstress_response_block``: its work arrays (wavenumbers x
#: intervals x loads) stay a few MB instead of hundreds (a basis of 49152 points: 6143
#: wavenumbers, 51 intervals, 5 loads, 200 MB per array, copied and transposed several times
#: per GMRES product)
_BLOCK_CHUNK = 256


def eigenstress_response_block(s, t_xz, t_zz, nodes: ZNodes, sigma: float, kappa: float,
                               sweeps: SweepOperator | None = None, interior: bool = True):
    """``eigenstress_response`` for a block of L eigenstresses at once (static layer, scalar
    tensions): ``t_xz``, ``t_zz`` (L, ns, nz).  The L sources share the wavenumber work and
    ride in the sweeps' column axis; the wavenumbers go in pieces of ``_BLOCK_CHUNK`` (each
    wavenumber is independent).  Returns (u^, w^) (L, ns) and, with ``interior``,
    (e_zz^, e_xz^) (L, ns, nz).
    """
    s = np.asarray(s, dtype=float)
    if s.size <= _BLOCK_CHUNK:
        return _response_block(s, t_xz, t_zz, nodes, sigma, kappa, sweeps, interior)
    t_xz, t_zz = np.asarray(t_xz), np.asarray(t_zz)
    nl, ns = t_xz.shape[:2]
    first = np.cumsum(s > 0.0) - 1            # index among the positive wavenumbers (sweeps')
    out = [np.empty((nl, ns), dtype=complex) for _ in range(2)]
    if interior:
        out += [np.empty((nl, ns, nodes.nz), dtype=complex) for _ in range(2)]
    for lo in range(0, ns, _BLOCK_CHUNK):
        hi = min(ns, lo + _BLOCK_CHUNK)
        part = None
        if sweeps is not None:
            pos = s[lo:hi] > 0.0
            a = int(first[lo:hi][pos][0]) if pos.any() else 0
            part = sweeps.part(a, a + int(pos.sum()))
        res = _response_block(s[lo:hi], t_xz[:, lo:hi], t_zz[:, lo:hi], nodes, sigma, kappa,
                              part, interior)
        for o, r in zip(out, res):
            o[:, lo:hi] = r
    return tuple(out)


def _response_block(s, t_xz, t_zz, nodes: ZNodes, sigma: float, kappa: float,
                    sweeps: SweepOperator | None, interior: bool):
    """``eigenstress_response_block`` on one piece of wavenumbers."""
    fx_all = np.moveaxis(np.asarray(t_xz, dtype=complex), 0, -1)     # (ns, nz, L)
    fz_all = np.moveaxis(np.asarray(t_zz, dtype=complex), 0, -1)
    ns, nz, nl = fx_all.shape
    u_hat = np.zeros((ns, nl), dtype=complex)
    w_hat = np.zeros((ns, nl), dtype=complex)
    e_zz = np.zeros((ns, nz, nl), dtype=complex) if interior else None
    e_xz = np.zeros((ns, nz, nl), dtype=complex) if interior else None
    zero = s == 0.0
    if np.any(zero):                      # s = 0: W = S = 0, U' = -t_xz
        u_hat[zero] = -np.einsum("snl,n->sl", fx_all[zero], nodes.weight)
        if interior:
            e_xz[zero] = -0.5 * fx_all[zero]
    pos = ~zero
    sp = s[pos]
    s1 = sp[:, None]
    fx, fz = fx_all[pos], fz_all[pos]
    if sweeps is not None and sweeps.size == sp.size:
        zt, zb, ezt, ezb, kt0, kb0, kt1, kb1 = sweeps.kernels()
    else:
        zt, zb, ezt, ezb, kt0, kb0, kt1, kb1 = _end_kernels(s1, nodes)

    def bd(jx, jz):
        return 0.5 * (1j * jx + jz), 0.5 * (1j * jx - jz)

    def zsum(k, f):
        return np.einsum("sn,snl->sl", k, f)

    _, d0 = bd(zsum(kt0, fx), zsum(kt0, fz))
    _, d1 = bd(zsum(kt1, fx), zsum(kt1, fz))
    b0, _ = bd(zsum(kb0, fx), zsum(kb0, fz))
    b1, _ = bd(zsum(kb1, fx), zsum(kb1, fz))
    u_p, w_p, coeffs = _close(s1, d0, d1, b0, b1, sigma, kappa)
    u_hat[pos], w_hat[pos] = u_p, w_p
    if not interior:
        return u_hat.T, w_hat.T
    a_, b_, c_, d_ = (v[:, None, :] for v in coeffs)
    f = np.stack([fx, fz], axis=-1).reshape(sp.size, nz, 2 * nl)
    inner, _, _ = _sweeps(sp, f, nodes, sweeps)
    inner = inner.reshape(4, sp.size, nz, nl, 2)
    j0m, j1m, j0p, j1p = (bd(v[..., 0], v[..., 1]) for v in inner)
    s3 = sp[:, None, None]
    ezz_p = s3 * ((j0m[1] - j1m[1]) - (j0p[0] - j1p[0]))
    s_p = 2j * s3 * (j1m[1] - j0m[1] + j1p[0] - j0p[0])
    top, bot = _top_bottom_parts(s3, a_, b_, c_, d_, zt[..., None], zb[..., None],
                                 ezt[..., None], ezb[..., None])
    e_zz[pos] = ezz_p + s3 * (top - bot)
    e_xz[pos] = 0.5 * (s_p - fx) + 1j * s3 * (top + bot)
    return u_hat.T, w_hat.T, np.moveaxis(e_zz, -1, 0), np.moveaxis(e_xz, -1, 0)


def _close(s, d0, d1, b0, b1, sigma, kappa):
    """Surface displacement and homogeneous coefficients from the particular solution's end
    values: d_m = J_m^-[D](1), b_m = J_m^+[B](0)."""
    # particular solution at the top (J^+ = 0) and at the base (J^- = 0)
    u_t = 1j * (d0 - d1)
    w_t = d1
    s_t = 2j * s * (d1 - d0)
    q_t = -2.0 * s * d1
    u_b = -1j * (b0 - b1)
    w_b = b1
    # base mode (C', D') cancelling the base values: U = i(D' - C'), W = C' at eta = 0
    cb = -w_b
    db = cb + 1j * u_b
    e1 = np.exp(-s)
    wb = (cb + db * s) * e1
    wb1 = (db - cb - db * s) * e1
    wb2 = (cb - 2.0 * db + db * s) * e1
    ub_top, sb_top, qb_top = 1j * wb1, 1j * s * (wb2 + wb), -2.0 * s * wb
    s2 = s * s
    t_eff = -(s_t + kappa * s2 * u_t) - (sb_top + kappa * s2 * ub_top)
    n_eff = -(q_t + sigma * s2 * w_t) - (qb_top + sigma * s2 * wb)
    a_, b_, c_, d_ = layer.interior_coefficients(s, t_eff, n_eff, sigma, kappa)
    uh, wh = layer.interior_surface_displacement(s, a_, b_, c_, d_)
    return u_t + ub_top + uh, w_t + wb + wh, (a_, b_, c_ + cb, d_ + db)


# --------------------------------------------------------------------------------------------
# large-s asymptotics: the local modulus at each contact line
# --------------------------------------------------------------------------------------------

def _load_lines(loads: ContactLoads, s):
    """Line-localised loads, demodulated: T^ = sum_l e^{-i s x_l} T_l, N^ = sum_l e^{-i s x_l} N_l
    with the pressure box split into its two steps.  Returns [(x_l, T_l, N_l)] for (-R, +R)."""
    r, pi_ = loads.half_width, loads.pressure
    return [(-r, loads.f_left + 0.0 * s, loads.n_left + 1j * pi_ / s),
            (r, -loads.f_right + 0.0 * s, loads.n_right - 1j * pi_ / s)]


def asymptote_lines(s, loads: ContactLoads, g_lines, dg_lines, sigma: float, kappa: float):
    """Large-s form of (u1^, w1^), line by line (demodulated): [(x_l, u_l, w_l)].

    Near each line the eigenstress is 2 (g_l + g'_l xi) eps0_l, xi = x - x_l, with eps0_l the
    half-space field of the line's loads (nu = N_l, tau = T_l); F[xi f] = i d/ds F[f].  With the
    half-space strains of unit surface tractions (alpha = 1/(2 + sigma s), beta = 1/(2 + kappa s)),
    E_N = alpha (1, i) zeta e^{-zeta},  E_T = i beta (1, i) (zeta - 1) e^{-zeta},
    the reciprocal integrals u1^ . e = -int tau*^ : conj(E_e) dz give in closed form
        w_l = -2 g nu alpha^2/s - i g' (2 nu' alpha^2/s + 2 nu alpha alpha'/s - nu alpha^2/s^2)
              + g' tau alpha beta/s^2,
        u_l = -2 g tau beta^2/s + g' nu alpha beta/s^2 - i g' tau (2 beta beta'/s - beta^2/s^2),
    i.e. the leading terms are g(x_l) times dG of the half-space response (local modulus) and
    the g' terms are O(s^-4); the error is O(g'' s^-5).
    """
    s = np.asarray(s)                      # real, or complex for the tails' contour integrals
    al, be = 1.0 / (2.0 + sigma * s), 1.0 / (2.0 + kappa * s)
    dal, dbe = -sigma * al * al, -kappa * be * be
    out = []
    for (x0, tau, nu), g0, g1, sgn in zip(_load_lines(loads, s), g_lines, dg_lines, (1.0, -1.0)):
        dnu = -sgn * 1j * loads.pressure / (s * s)
        w = (-2.0 * g0 * nu * al * al / s
             - 1j * g1 * (2.0 * dnu * al * al / s + 2.0 * nu * al * dal / s - nu * al * al / (s * s))
             + g1 * tau * al * be / (s * s))
        u = (-2.0 * g0 * tau * be * be / s + g1 * nu * al * be / (s * s)
             - 1j * g1 * tau * (2.0 * be * dbe / s - be * be / (s * s)))
        out.append((x0, u, w))
    return out


def first_order_asymptote(s, loads: ContactLoads, g_lines, dg_lines, sigma: float, kappa: float):
    """(u1^, w1^) for s >> 1 (``asymptote_lines`` summed with their phases)."""
    s = np.asarray(s, dtype=float)
    u = w = 0.0
    for x0, ul, wl in asymptote_lines(s, loads, g_lines, dg_lines, sigma, kappa):
        e = np.exp(-1j * s * x0)
        u, w = u + e * ul, w + e * wl
    return u, w


_GL_T = np.polynomial.legendre.leggauss(40)
_GLAG = np.polynomial.laguerre.laggauss(24)


def _tail(pair, s_last: float, ds: float) -> float:
    """sum_{k > K} f(s_k) ds for f = (1/pi) Re sum_c conj(X_c) Y_c, X, Y line-factored
    (``pair(s)`` returns [(x_l, [X_c], [Y_c])] for both lines, rational in s), beyond
    s_K = ``s_last``: int_{s0}^inf f + (ds^2/24) f'(s0), s0 = s_K + ds/2 (midpoint rule with
    its Euler-Maclaurin end term, as ``energy.discrete_tail``).

    With Xbar(s) = conj(X(conj s)) (analytic), conj(X) Y = F0 + e^{-2isR} P + e^{2isR} Q on the
    real axis, F0 = sum_l Xbar_l Y_l, P = Xbar_l Y_r, Q = Xbar_r Y_l.  The smooth part is
    integrated by Gauss-Legendre in t = s0/s; the oscillating parts on the rays s0 -+ i y, where
    e^{-+2isR} decays (Gauss-Laguerre): the factors' poles lie at Re s <= 0.  Vectorised and
    accurate to round-off for the rational factors here.  The factors may carry leading batch
    axes (several line-factored integrands at once): the result then has those axes.
    """
    s0 = s_last + 0.5 * ds

    def parts(s):
        (xl, xa, ya), (xr, xb, yb) = pair(s)
        (_, xa_c, _), (_, xb_c, _) = pair(np.conj(s))
        bar = lambda v: np.conj(v)                                   # noqa: E731
        f0 = (sum(bar(a) * b for a, b in zip(xa_c, ya))
              + sum(bar(a) * b for a, b in zip(xb_c, yb)))
        p = sum(bar(a) * b for a, b in zip(xa_c, yb))
        q = sum(bar(a) * b for a, b in zip(xb_c, ya))
        return f0, p, q, 0.5 * (xr - xl)

    t, wt = _GL_T
    t = 0.5 * (t + 1.0)
    f0 = parts(s0 / t)[0]
    total = np.real(np.sum(0.5 * wt * f0 * s0 / (t * t), axis=-1))
    y, wy = _GLAG
    r = parts(np.array([s0]))[3]
    om = 2.0 * r
    up, dn = s0 + 1j * y / om, s0 - 1j * y / om
    q = parts(up)[2]                       # int e^{+i om s} Q: s = s0 + i y/om
    p = parts(dn)[1]                       # int e^{-i om s} P: s = s0 - i y/om
    total += np.real(np.exp(1j * om * s0) * (1j / om) * np.sum(wy * q, axis=-1)
                     + np.exp(-1j * om * s0) * (-1j / om) * np.sum(wy * p, axis=-1))
    eps = 1e-3 * s0
    se = np.array([s0 - eps, s0 + eps])
    f0e, pe, qe, _ = parts(se)
    dens = np.real(f0e + np.exp(-1j * om * se) * pe + np.exp(1j * om * se) * qe)
    slope = (dens[..., 1] - dens[..., 0]) / (2.0 * eps)
    out = (total + ds * ds / 24.0 * slope) / np.pi
    return float(out) if np.ndim(out) == 0 else out


def _tails(loads, g_lines, dg_lines, sigma, kappa, s_last, ds, kinds="ABCD"):
    """Analytic large-s tails of the O(a) energy terms (``_tail``), from the local asymptotes:
    A: 2 int int g~|eps0|^2 = -l0(u1)/2; B: 4 int int eps0:eps1 = l0(u1) - ST(u0, u1);
    C = A + B: B1 = l0(u1)/2 - ST(u0, u1); D: B2 = -ST(u1, u1)/2 (half-space u0 = T alpha/s...)."""

    def pair(s):
        # the kinds share the line factors X = (u1_l, w1_l): their Y factors are stacked on a
        # leading axis, and ``_tail`` integrates them all at once
        al, be = 1.0 / (2.0 + sigma * s), 1.0 / (2.0 + kappa * s)
        out = []
        for (x0, tl, nl), (_, ul, wl) in zip(_load_lines(loads, s),
                                            asymptote_lines(s, loads, g_lines, dg_lines,
                                                            sigma, kappa)):
            ys = {"A": (-0.5 * tl, -0.5 * nl),
                  "B": (2.0 * be * tl, 2.0 * al * nl),
                  "C": (0.5 * (2.0 - kappa * s) * be * tl, 0.5 * (2.0 - sigma * s) * al * nl),
                  "D": (-0.5 * kappa * s * s * ul, -0.5 * sigma * s * s * wl)}
            y = tuple(np.stack([np.broadcast_to(ys[k][c], np.shape(s)) for k in kinds])
                      for c in (0, 1))
            out.append((x0, (ul, wl), y))
        return out

    values = np.atleast_1d(_tail(pair, s_last, ds))
    return {k: float(v) for k, v in zip(kinds, values)}


# --------------------------------------------------------------------------------------------
# the O(a) correction of one droplet state
# --------------------------------------------------------------------------------------------

NODES_PER_LOG = 9.0             # default nz = NODES_PER_LOG ln((1 + delta)/delta), at least NZ_MIN
#: the fewest z nodes (``default_nz``); the rule's 9 per unit of ell binds above ell = 1.78.
#: Was 24, which bound on the coarse grids of loose tolerances (ell 0.9-2.7): every product of
#: the full modulus model scales with nz.  Measured at tolerance 1e-3 against nz = 40, Delta
#: theta moved by 1.3e-9 deg with 16 nodes (8.7e-11 with 24; 50 % of 5 kPa, ell = 1.79:
#: 1.5 s -> 0.9 s), 5e-9 (95 % of 5 kPa), 1e-10 (-40 % tanh of 2 kPa, ell = 0.86), 7e-11
#: (100 Pa); with 12 nodes 1.2e-5 deg at 50 % and 8.4e-5 at 90 % of 10 kPa (docs/method.md 8)
NZ_MIN = 16
DEFAULT_DELTA_SCALE = 10.0      # delta = DEFAULT_DELTA_SCALE / s_max
_CHUNK = 512                    # wavenumbers per interior sweep (bounds the work arrays)


def default_nz(s_max: float, delta_scale: float = DEFAULT_DELTA_SCALE) -> int:
    """Gauss nodes for the grid's largest wavenumber: the u interval has length
    ln((1 + delta)/delta), delta = delta_scale/s_max, and the rule converges at a fixed rate per
    node per unit length of it (module docstring)."""
    delta = delta_scale / s_max
    return max(NZ_MIN, int(np.ceil(NODES_PER_LOG * np.log1p(1.0 / delta))))


@dataclass
class StiffnessCorrection:
    """O(a) correction of one state for G(x) = 1 + a g~(x) (nondimensional, per unit a).

    ``s``: the grid's wavenumbers s_k = k ds, k = 0..n/2.  ``u_hat``, ``w_hat``: u1^, w1^ at
    z = 1 in the continuous-transform normalisation f^(s) = int f e^{-isx} dx (as
    ``state.StateFields.u_hat``), so the surface displacement to first order is u0^ + a u1^; the
    Nyquist entry is the large-s asymptote (``first_order_asymptote``), not a solved mode.
    ``log_u``, ``log_w``: increments per unit a of the xi log xi slope coefficients b at
    (-R, +R), to be added (times a) as ``surface.SingularParts.from_loads(...,
    extra_log_u=..., extra_log_w=...)``; the slope jumps (``jump_u``, ``jump_w``) do not change.
    ``energy_volume`` = (E00, E1, E2, E3): the paper's volume form with G kept whole,
        E(a) = 2 int int (1 + a g~) |eps0 + a eps1|^2 dx dz = E00 + a E1 + a^2 E2 + a^3 E3,
    |eps|^2 = eps_zz^2 + eps_xz^2 (``energy(a)``); E00 is exactly ``state.evaluate``'s
    volume energy.  ``energy_boundary`` = (B0, B1, B2): the Clapeyron form
    1/2 int (tau_xz u + tau_zz w)|_{z=1} dx of u0 + a u1 (``energy_clapeyron(a)``); B0 is
    ``state.evaluate``'s boundary energy.  E1 = B1 analytically; E2 - B2 = -(1/2) a(u1, u1)
    (the O(a^2) difference between the truncated forms) is ``truncation``.  ``checks``:
    identities and internal-consistency numbers.  All energies per unit length, in G h^2.
    """

    s: np.ndarray
    u_hat: np.ndarray
    w_hat: np.ndarray
    log_u: tuple
    log_w: tuple
    energy_volume: tuple
    energy_boundary: tuple
    checks: dict = field(default_factory=dict)
    nz: int = 0
    delta: float = 0.0
    jump_u: tuple = (0.0, 0.0)
    jump_w: tuple = (0.0, 0.0)

    def energy(self, a: float) -> float:
        """Volume-form elastic energy E(a) (the default, docs/model.md 7)."""
        e0, e1, e2, e3 = self.energy_volume
        return e0 + a * (e1 + a * (e2 + a * e3))

    def energy_clapeyron(self, a: float) -> float:
        """Boundary-form elastic energy of the truncated field u0 + a u1."""
        b0, b1, b2 = self.energy_boundary
        return b0 + a * (b1 + a * b2)

    @property
    def truncation(self) -> float:
        """E2 - B2: the O(a^2) coefficient of energy(a) - energy_clapeyron(a)."""
        return self.energy_volume[2] - self.energy_boundary[2]


def _one_sided(values, ds):
    """(ds/pi) [f_0/2 + f_1 + ... + f_K]: int dx of a real-field pairing from its s >= 0 half."""
    return ds / np.pi * (np.sum(values) - 0.5 * values[0])


def _to_x(spec, inverse, dx):
    """Physical samples from continuous transforms at s_k (last axis), x_0 = -X/2.  Modifies
    ``spec`` in place (the phase (-1)^k / dx)."""
    spec[..., 1::2] *= -1.0
    spec *= 1.0 / dx
    return inverse(spec)


def _weighted_squares(fields, g):
    """sum_j g_j f_ij^2 for each row i, without temporaries the size of ``fields``."""
    return np.einsum("ij,ij,j->i", fields, fields, g, optimize=False)


def eigenstress_forcing(e0zz, e0xz, nodes: ZNodes, g_fine, dx_fine, fft_fine):
    """tau* = 2 g~ eps0 at the z nodes, built in physical space (docs/model.md 6).

    ``e0zz``, ``e0xz``: eps0^ at the fine grid's wavenumbers (nk_fine, nz), inverse-transformed
    node by node, multiplied by g~ on that grid (spacing dx_fine, same domain) and transformed
    back.  With a fine grid twice as dense as the solution grid the product has no aliasing and
    no truncation error below the solution grid's Nyquist wavenumber (g~^ decays like e^{-L s});
    on the solution grid itself the last few/L wavenumbers would be polluted.
    Returns (t_zz, t_xz), each (nk_fine, nz), and 2 int int g~ |eps0|^2 of the fine-grid field.
    """
    nz = nodes.nz
    spec = np.concatenate([e0zz.T, e0xz.T])
    nk = spec.shape[1]
    spec[:, -1] = 0.0                                  # Nyquist: real part ambiguous, dropped
    e0_x = _to_x(spec, fft_fine.inverse, dx_fine)      # (2 nz, n_fine)
    del spec
    gsq = _weighted_squares(e0_x, g_fine)
    g0 = 2.0 * dx_fine * float((gsq[:nz] + gsq[nz:]) @ nodes.weight)
    e0_x *= g_fine
    tau = fft_fine.forward(e0_x)
    tau *= (-1.0) ** np.arange(nk) * (2.0 * dx_fine)
    return tau[:nz].T, tau[nz:].T, g0


@dataclass(frozen=True)
class _Pair:
    forward: object
    inverse: object


def seam_window(x, half_width: float, width: float):
    """C-infinity window: 1 for |x| <= half_width - width, 0 at |x| = half_width (the seam)."""
    if width <= 0.0:
        return np.ones_like(x)
    t = np.clip((half_width - np.abs(x)) / width, 0.0, 1.0)
    a = np.where(t > 0.0, np.exp(-1.0 / np.where(t > 0.0, t, 1.0)), 0.0)
    b = np.where(t < 1.0, np.exp(-1.0 / np.where(t < 1.0, 1.0 - t, 1.0)), 0.0)
    return a / (a + b)


def seam_window_slope(x, half_width: float, width: float):
    """d/dx of ``seam_window``: nonzero only on the taper, half_width - width < |x| < half_width."""
    x = np.asarray(x, dtype=float)
    if width <= 0.0:
        return np.zeros_like(x)
    t = (half_width - np.abs(x)) / width
    inside = (t > 0.0) & (t < 1.0)
    tt = np.where(inside, t, 0.5)
    a, b = np.exp(-1.0 / tt), np.exp(-1.0 / (1.0 - tt))
    dw_dt = a * b * (1.0 / tt**2 + 1.0 / (1.0 - tt) ** 2) / (a + b) ** 2
    return np.where(inside, -np.sign(x) * dw_dt / width, 0.0)


def stiffness_first_order(x, dx, s, loads0: ContactLoads, nd, g, forward, inverse, *,
                          nz: int | None = None, delta_scale: float = DEFAULT_DELTA_SCALE,
                          interior: bool = True, pad: int | None = None, dg_lines=None,
                          seam_taper: float | None = None,
                          fft_factory=None) -> StiffnessCorrection:
    """O(a) correction for G = 1 + a g~(x) with uniform surface tensions (nondimensional).

    ``x`` (n,), ``dx``: the periodic grid x_j = (j - n/2) dx with the contact lines on nodes;
    ``s`` (n/2 + 1,): s_k = 2 pi k/(n dx); ``loads0``: the O(1) ``ContactLoads``; ``nd``: a
    ``state.Nondim`` (sigma, k2); ``g``: g~ sampled on x, or a callable g~(x) (preferred: the
    eigenstress product is then formed on a grid ``pad`` = 2 times denser, free of aliasing);
    ``forward``, ``inverse``: the grid's real FFT (``numerics.fft.real_fft(n)``); the fine grid's
    comes from ``fft_factory`` (default ``real_fft``).  ``nz`` Gauss nodes in
    u = ln(1 - z + delta), delta = delta_scale/s_max (default ``default_nz``).
    ``interior=False`` skips the interior sweep: u1^, w1^, E1 and B0..B2 only (E1 then uses the
    surface form of 4 int int eps0:eps1), E2 = E3 = nan; about 4x cheaper.  The surface
    fields alone, of one load or several: ``first_order_surface_fields``.
    ``dg_lines``: g~'(-R), g~'(+R) (default: 8th-order differences of the samples), used by
    the large-s asymptote.  ``seam_taper``: width (in h) of the C-infinity window that takes
    g~ to 0 at the periodic seam x = +-X/2 (default min(2, X/20, (X/2 - R)/2); 0: none).  A
    profile like arctan jumps there (from +1 to -1); the fields are negligible at the seam, but
    the ringing of the band-limited eps0 times that jump would put an O(dx^3) error into every
    wavenumber (3e-9 of w1^ at s h < 5 on the paper's n = 2^14 grid, 1e-14 with the window).
    The window changes the problem only where the fields have decayed (the domain must be wide
    enough anyway).
    """
    x = np.asarray(x, dtype=float)
    s = np.asarray(s, dtype=float)
    n, nk = x.size, s.size
    if nk != n // 2 + 1:
        raise ValueError("s must hold the n/2 + 1 rfft wavenumbers of the grid")
    profile = g if callable(g) else None
    g = np.asarray(profile(x) if profile is not None else g, dtype=float)
    half = 0.5 * n * dx
    if seam_taper is None:
        seam_taper = min(2.0, 0.1 * half, 0.5 * (half - loads0.half_width))
    g = g * seam_window(x, half, seam_taper)
    if pad is None:
        pad = 2 if profile is not None else 1
    if pad != 1 and profile is None:
        raise ValueError("pad > 1 needs g~ as a callable (its values between the grid points)")
    sigma, kappa = nd.sigma, nd.kappa
    ds = s[1]
    kk = nk - 1                            # modes 0..kk-1 solved; the Nyquist mode is not
    r = loads0.half_width
    jl, jr = int(round((-r - x[0]) / dx)), int(round((r - x[0]) / dx))
    g_lines = (float(g[jl]), float(g[jr]))
    if dg_lines is None:
        dg_lines = tuple(_derivative(g, j, dx) for j in (jl, jr))
    if nz is None:
        nz = default_nz(s[-1], delta_scale)
    nodes = z_nodes(int(nz), float(delta_scale / s[-1]))
    wz = nodes.weight

    # O(1): surface response and energies (exactly as ``state.evaluate``)
    t_hat, n_hat = loads0.transforms(s)
    u0, w0 = layer.surface_response(s, t_hat, n_hat, sigma, kappa)
    coef0 = layer.interior_coefficients(s[1:], t_hat[1:], n_hat[1:], sigma, kappa)
    e00 = energy.elastic_energy_volume(ds, s, layer.volume_energy_density(s[1:], *coef0),
                                       t_hat[0], loads0, sigma, kappa, nk)
    b00 = energy.elastic_energy_boundary(ds, s, t_hat, n_hat, u0, w0, sigma, kappa, loads0, nk)

    # eigenstress transforms at the nodes
    if pad == 1:
        s_f, fft_f, g_f, dx_f = s, _Pair(forward, inverse), g, dx
    else:
        if fft_factory is None:
            from ..numerics.fft import real_fft as fft_factory
        n_f = pad * n
        dx_f = dx / pad
        s_f = ds * np.arange(n_f // 2 + 1)
        fft_f = fft_factory(n_f)
        x_f = dx_f * (np.arange(n_f) - n_f // 2)
        g_f = np.asarray(profile(x_f), dtype=float) * seam_window(x_f, half, seam_taper)
    e0zz_f, e0xz_f = layer_strain_at_nodes(s_f, *loads0.transforms(s_f), sigma, kappa, nodes)
    e0zz, e0xz = e0zz_f[:nk].copy(), e0xz_f[:nk].copy()
    t_zz, t_xz, g0_fine = eigenstress_forcing(e0zz_f, e0xz_f, nodes, g_f, dx_f, fft_f)
    del e0zz_f, e0xz_f
    t_zz, t_xz = t_zz[:nk].copy(), t_xz[:nk].copy()
    t_zz[kk:], t_xz[kk:] = 0.0, 0.0

    # the O(a) problem, in chunks of wavenumbers
    u1 = np.zeros(nk, dtype=complex)
    w1 = np.zeros(nk, dtype=complex)
    e1zz = np.zeros((nk, nz), dtype=complex) if interior else None
    e1xz = np.zeros((nk, nz), dtype=complex) if interior else None
    sweep_dev = 0.0
    for lo in range(0, kk, _CHUNK):
        sl = slice(lo, min(kk, lo + _CHUNK))
        res = eigenstress_response(s[sl], t_xz[sl], t_zz[sl], nodes, sigma, kappa, interior)
        u1[sl], w1[sl] = res.u_hat, res.w_hat
        if interior:
            e1zz[sl], e1xz[sl] = res.e_zz, res.e_xz
            su, sw = res.sweep_surface
            dev = np.max(np.abs(su - res.u_hat) + np.abs(sw - res.w_hat))
            sweep_dev = max(sweep_dev, float(dev))
    ua, wa = first_order_asymptote(s[-1:], loads0, g_lines, dg_lines, sigma, kappa)
    u1[-1], w1[-1] = ua[0], wa[0]

    # energies: one-sided trapezoid over the solved modes 0..kk-1, analytic tails beyond
    s2 = s[:kk] ** 2
    tails = _tails(loads0, g_lines, dg_lines, sigma, kappa, s[kk - 1], ds)
    tail_a_fine = (tails["A"] if pad == 1 else
                   _tails(loads0, g_lines, dg_lines, sigma, kappa, s_f[-2], ds, kinds="A")["A"])
    g0 = g0_fine + tail_a_fine                        # 2 int int g~ |eps0|^2
    l0u1 = _one_sided(np.real(t_hat[:kk] * np.conj(u1[:kk]) + n_hat[:kk] * np.conj(w1[:kk])), ds)
    st01 = _one_sided(s2 * np.real(kappa * u0[:kk] * np.conj(u1[:kk])
                                   + sigma * w0[:kk] * np.conj(w1[:kk])), ds)
    st11 = _one_sided(s2 * (kappa * np.abs(u1[:kk]) ** 2 + sigma * np.abs(w1[:kk]) ** 2), ds)
    b1 = 0.5 * l0u1 - st01 + tails["C"]
    b2 = -0.5 * st11 + tails["D"]
    # the kept-mode part of 2 int int g~|eps0|^2 by Parseval: l0(u1) = -2 of it (discrete
    # reciprocity of the Green's function, holds to round-off for any z rule)
    g0_kept = _one_sided(np.real(t_zz[:kk] * np.conj(e0zz[:kk])
                                 + t_xz[:kk] * np.conj(e0xz[:kk])) @ wz, ds)
    e00_nodes = 2.0 * _one_sided((np.abs(e0zz[:kk]) ** 2 + np.abs(e0xz[:kk]) ** 2) @ wz, ds) \
        + energy.discrete_tail(loads0, s[kk - 1], ds, sigma, kappa)
    checks = {"tails": tails, "reciprocity": l0u1 + 2.0 * g0_kept, "E00_nodes": e00_nodes,
              "G0": g0, "G0_from_reciprocity": -0.5 * l0u1 + tails["A"], "l0_u1": l0u1,
              "ST01": st01, "ST11": st11, "seam_taper": seam_taper}
    if interior:
        x01 = 4.0 * _one_sided(np.real(e0zz[:kk] * np.conj(e1zz[:kk])
                                       + e0xz[:kk] * np.conj(e1xz[:kk])) @ wz, ds)
        x11 = 2.0 * _one_sided((np.abs(e1zz[:kk]) ** 2 + np.abs(e1xz[:kk]) ** 2) @ wz, ds)
        t1 = 2.0 * _one_sided(np.real(t_zz[:kk] * np.conj(e1zz[:kk])
                                      + t_xz[:kk] * np.conj(e1xz[:kk])) @ wz, ds)
        e1zz[kk:], e1xz[kk:] = 0.0, 0.0
        e1_x = _to_x(np.concatenate([e1zz.T, e1xz.T]), inverse, dx)
        gsq1 = _weighted_squares(e1_x, g)
        e3 = 2.0 * dx * float((gsq1[:nz] + gsq1[nz:]) @ wz)
        e1 = g0 + x01 + tails["B"]
        e2 = x11 + t1 + 2.0 * tails["D"]
        checks.update({"X01": x01, "X11": x11, "T1": t1,
                       "weak_form_11": t1 + 2.0 * x11 + st11,
                       "X01_minus_surface": x01 - (l0u1 - st01), "sweep_surface": sweep_dev})
    else:
        e1 = g0 + (l0u1 - st01) + tails["B"]
        e2 = e3 = np.nan
    checks["E1_minus_B1"] = e1 - b1
    log_u, log_w = _log_increments(loads0, *g_lines, sigma, kappa)
    return StiffnessCorrection(s, u1, w1, log_u, log_w, (e00, e1, e2, e3), (b00, b1, b2),
                               checks, nodes.nz, nodes.delta)


#: bytes of one block of eigenstress transforms in ``first_order_surface_fields`` (loads are
#: grouped below it: all five of a load basis together on the grids of an equilibrium at
#: tolerance 1e-3 to 1e-5, one at a time on the largest)
_BLOCK_BYTES = 32 * 2**20


def first_order_surface_fields(x, dx, s, loads_list, nd, profile, fft_factory, *, kinks=(),
                               delta_scale: float = DEFAULT_DELTA_SCALE):
    """The O(a) surface fields of several loads at once: for each load the (u1^, w1^, log_u,
    log_w) of ``stiffness_first_order(x, dx, s, load, nd, profile, ..., interior=False)``, and
    no energies (the full modulus model's first-order part, ``substrate.GradedModulus``).

    The loads share the grid work: the profile on both grids, the z nodes, and one pair of
    FFTs per block of loads for the eigenstress products (``_BLOCK_BYTES``); the surface
    response of the whole block in one ``eigenstress_response_block`` per chunk of
    wavenumbers.  ``profile``: the callable g~(x) (the product is formed on the grid twice as
    dense, as ``stiffness_first_order`` with ``pad`` = 2).  Returns (u1^ (L, nk), w1^ (L, nk),
    [(log_u, log_w)] per load)."""
    x = np.asarray(x, dtype=float)
    s = np.asarray(s, dtype=float)
    n, nk = x.size, s.size
    if nk != n // 2 + 1:
        raise ValueError("s must hold the n/2 + 1 rfft wavenumbers of the grid")
    half = 0.5 * n * dx
    r = loads_list[0].half_width
    seam_taper = min(2.0, 0.1 * half, 0.5 * (half - r))
    g = np.asarray(profile(x), dtype=float) * seam_window(x, half, seam_taper)
    sigma, kappa = nd.sigma, nd.kappa
    ds = s[1]
    kk = nk - 1
    jl, jr = int(round((-r - x[0]) / dx)), int(round((r - x[0]) / dx))
    g_lines = (float(g[jl]), float(g[jr]))
    dg_lines = tuple(_derivative(g, j, dx) for j in (jl, jr))
    nodes = z_nodes(int(default_nz(s[-1], delta_scale)), float(delta_scale / s[-1]))
    nz = nodes.nz
    n_f = 2 * n
    dx_f = dx / 2
    s_f = ds * np.arange(n_f // 2 + 1)
    nk_f = s_f.size
    fft_f = fft_factory(n_f)
    x_f = dx_f * (np.arange(n_f) - n_f // 2)
    g_f = np.asarray(profile(x_f), dtype=float) * seam_window(x_f, half, seam_taper)
    sign_f = (-1.0) ** np.arange(nk_f) * (2.0 * dx_f)
    profile_kinks = (ProfileKinks.on_grid(kinks, x_f, dx_f,
                                          lambda xx: seam_window(xx, half, seam_taper), (-r, r))
                     if kinks else None)
    nl = len(loads_list)
    u1 = np.zeros((nl, nk), dtype=complex)
    w1 = np.zeros((nl, nk), dtype=complex)
    per_load = 2 * nz * nk_f * 16
    group = max(1, min(nl, _BLOCK_BYTES // per_load))
    for first in range(0, nl, group):
        block = loads_list[first:first + group]
        nb = len(block)
        # eps0 at the nodes on the dense grid, tau* = 2 g~ eps0 there (``eigenstress_forcing``)
        spec = np.empty((nb, 2, nz, nk_f), dtype=complex)
        for i, ld in enumerate(block):
            ezz, exz = layer_strain_at_nodes(s_f, *ld.transforms(s_f), sigma, kappa, nodes)
            spec[i, 0], spec[i, 1] = ezz.T, exz.T
        spec = spec.reshape(nb * 2 * nz, nk_f)
        spec[:, -1] = 0.0                              # Nyquist: real part ambiguous, dropped
        e0_x = _to_x(spec, fft_f.inverse, dx_f)
        del spec
        weights = (profile_kinks.product_coefficients(e0_x)
                   if profile_kinks is not None else None)
        e0_x *= g_f
        tau = fft_f.forward(e0_x)
        del e0_x
        tau *= sign_f
        if weights is not None:              # the profile's kinks (``profile_kinks``)
            profile_kinks.add_product_correction(tau, weights, s_f, fft_f.forward, 2.0)
        tau = tau.reshape(nb, 2, nz, nk_f)[..., :kk]
        t_zz = np.ascontiguousarray(tau[:, 0].transpose(0, 2, 1))       # (nb, kk, nz)
        t_xz = np.ascontiguousarray(tau[:, 1].transpose(0, 2, 1))
        del tau
        for lo in range(0, kk, _CHUNK):
            sl = slice(lo, min(kk, lo + _CHUNK))
            u, w = eigenstress_response_block(s[sl], t_xz[:, sl], t_zz[:, sl], nodes, sigma,
                                              kappa, interior=False)
            u1[first:first + nb, sl], w1[first:first + nb, sl] = u, w
    logs = []
    for i, ld in enumerate(loads_list):
        ua, wa = first_order_asymptote(s[-1:], ld, g_lines, dg_lines, sigma, kappa)
        u1[i, -1], w1[i, -1] = ua[0], wa[0]
        logs.append(_log_increments(ld, *g_lines, sigma, kappa))
    return u1, w1, logs


def _derivative(g, j, dx):
    """g~'(x_j) by the 8th-order central difference (g~ smooth near the contact lines)."""
    c = np.array([1.0 / 280, -4.0 / 105, 1.0 / 5, -4.0 / 5, 0.0, 4.0 / 5, -1.0 / 5, 4.0 / 105, -1.0 / 280])
    return float(c @ g[j - 4:j + 5]) / dx


def _log_increments(loads: ContactLoads, g_l, g_r, sigma, kappa):
    """Increments per unit a of the kink coefficients b at (-R, +R).

    A line force c on a surface of tension t: slope jump A = c/t (set by the tension alone) and
    b = A q/pi, q = 2G/t (``surface``).  Locally the eigenstress 2 g~ eps0 is the uniform modulus
    change g~(x_l) plus a part vanishing at the line (O(s^-4) in u1^), so db = g~(x_l) b_0 and
    dA = 0 (``asymptote_lines``; verified against the solved u1^, w1^ in the tests)."""
    qn, qt = 2.0 / sigma, 2.0 / kappa
    b_w = (loads.n_left / sigma * qn / np.pi, loads.n_right / sigma * qn / np.pi)
    b_u = (loads.f_left / kappa * qt / np.pi, -loads.f_right / kappa * qt / np.pi)
    return (g_l * b_u[0], g_r * b_u[1]), (g_l * b_w[0], g_r * b_w[1])


__all__ = ["StiffnessCorrection", "ZNodes", "EigenstressResponse", "stiffness_first_order",
           "seam_window",
           "eigenstress_response", "layer_strain_at_nodes", "eigenstress_forcing", "z_nodes",
           "default_nz", "exp_moments", "first_order_asymptote", "asymptote_lines",
           "first_order_surface_fields"]
