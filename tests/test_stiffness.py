"""Stiffness gradient G(x) = Gbar + a g~(x): the O(a) correction (docs/model.md 6, 6; oracles 2, 4, 9).

Independent oracles: the uniform modulus change (g~ = 1: the O(a) field is d/dG of the
closed-form uniform solution), closed-form exponential integrals, and an all-orders
Fourier x Chebyshev collocation of the full variable-modulus equations (reference_solvers).
Tolerances are the measured errors (noted at each assert) with a safety factor of about 10.
"""

import math

import numpy as np
import pytest

from reference_solvers import variable_modulus_full
from softdrop_cli.numerics.fft import real_fft
from softdrop_cli.physics import layer, stiffness as st
from softdrop_cli.physics.energy import elastic_energy_boundary
from softdrop_cli.physics.geometry import droplet_arc
from softdrop_cli.physics.loads import ContactLoads
from softdrop_cli.physics.profiles import profile_values
from softdrop_cli.physics.state import Grid, Nondim, evaluate

H, G = 50e-6, 1000.0
ND = Nondim(0.04 / (G * H), 1.0, 0.064 / (G * H), 600 * math.pi * 1e-12 / H**2)   # sigma = 0.8
TH = (math.radians(95.0), math.radians(97.0))
RNG = np.random.default_rng(7)


def arctan(length=1.0):
    return lambda x: profile_values("arctan", x, length)[0]


def grid(n, m, th=TH, nd=ND):
    """The state.evaluate grid: contact lines on the nodes n/2 -+ m."""
    arc = droplet_arc(*th, nd.area, nd.gamma)
    dx = arc.half_width / m
    loads = ContactLoads.from_angles(*th, nd.gamma, arc.pressure, m * dx)
    s = 2 * np.pi / (n * dx) * np.arange(n // 2 + 1)
    return dx * (np.arange(n) - n // 2), dx, s, loads


def correction(n, m, g=None, th=TH, nd=ND, **kw):
    x, dx, s, loads = grid(n, m, th, nd)
    fft = real_fft(n)
    c = st.stiffness_first_order(x, dx, s, loads, nd, arctan() if g is None else g,
                                 fft.forward, fft.inverse, **kw)
    return c, (x, dx, s, loads)


def uniform_modulus_derivative(s, t_hat, n_hat, sigma, kappa):
    """d/dG at G = 1 of the uniform layer's surface displacement: the layer with modulus G is
    the unit layer with loads/G and tensions/G, so du/dG = -u + R[(kappa s^2 u, sigma s^2 w)]."""
    u, w = layer.surface_response(s, t_hat, n_hat, sigma, kappa)
    ur, wr = layer.surface_response(s, kappa * s * s * u, sigma * s * s * w, sigma, kappa)
    return u, w, ur - u, wr - w


# --- (1) the per-wavenumber solver on forcings with closed-form answers ----------------------

def test_solver_reproduces_the_uniform_modulus_change():
    """g~ = 1: tau* = 2 eps0 is a uniform modulus change, whose O(a) response is d/dG of the
    closed-form uniform solution -- at the surface and in the interior, for random loads on
    0 <= s h <= 3000 (the particular solution, the homogeneous fix and the surface tension
    together).  Measured with the default nz (52 here): surface 6e-15 relative, interior 6e-11
    of the strain scale, the sweep's own surface values 8e-15."""
    sigma, kappa = 0.8, 0.3
    s = np.concatenate([[0.0], np.logspace(-2, np.log10(3000.0), 240)])
    t_hat = RNG.normal(size=s.size) + 1j * RNG.normal(size=s.size)
    n_hat = RNG.normal(size=s.size) + 1j * RNG.normal(size=s.size)
    t_hat[0], n_hat[0] = t_hat[0].real, n_hat[0].real
    u0, w0, du, dw = uniform_modulus_derivative(s, t_hat, n_hat, sigma, kappa)
    nodes = st.z_nodes(st.default_nz(s[-1]), st.DEFAULT_DELTA_SCALE / s[-1])
    e0zz, e0xz = st.layer_strain_at_nodes(s, t_hat, n_hat, sigma, kappa, nodes)
    res = st.eigenstress_response(s, 2 * e0xz, 2 * e0zz, nodes, sigma, kappa, interior=True)
    scale = np.abs(u0) + np.abs(w0)
    assert np.max((np.abs(res.u_hat - du) + np.abs(res.w_hat - dw)) / scale) < 1e-13
    # interior: eps1 = -eps0 + eps[response to (kappa s^2 u0, sigma s^2 w0)]
    rzz, rxz = st.layer_strain_at_nodes(s, kappa * s * s * u0, sigma * s * s * w0, sigma, kappa, nodes)
    err = np.abs(res.e_zz - (rzz - e0zz)) + np.abs(res.e_xz - (rxz - e0xz))
    strain = np.max(np.abs(e0zz) + np.abs(e0xz), axis=1, keepdims=True)
    assert np.max(err / strain) < 1e-9
    # the sweep's own surface values agree with the Gauss rule's
    su, sw = res.sweep_surface
    assert np.max((np.abs(su - du) + np.abs(sw - dw)) / scale) < 1e-13


def test_exponential_sweeps_match_closed_forms():
    """f = e^{-mu (1 - z)}: J_0^-(z) = (e^{-mu d} - e^{-s z - mu})/(s + mu),
    J_1^-(z) = s e^{-mu d} (1 - (1 + lam z) e^{-lam z})/lam^2 (lam = s + mu),
    J_0^+(z) = (e^{-mu d} - e^{-s d})/(s - mu), J_1^+(z) = s (e^{-mu d} - (1 + nu d) e^{-s d})/nu^2
    (nu = s - mu), d = 1 - z: the interior product integration (global interpolant in u, exact
    exponential moments) to 6e-10 of max|J| with 40 nodes for s_max = 2000 (~1e-15 for mu ~ 1,
    2e-10 for mu ~ s_max: interpolation of e^{-mu d} in u), the surface value (Gauss rule) to
    4e-13."""
    nodes = st.z_nodes(40, 10.0 / 2000.0)
    z, d = nodes.z, nodes.depth
    for s_, mu in [(0.3, 1.7), (5.0, 40.0), (80.0, 3.0), (700.0, 650.0), (1900.0, 1500.0)]:
        f = np.exp(-mu * d)[None, :, None]
        inner, top, bot = st._sweeps(np.array([s_]), f.astype(complex), nodes)
        lam, nu = s_ + mu, s_ - mu
        exact = [(np.exp(-mu * d) - np.exp(-s_ * z - mu)) / lam,
                 s_ * np.exp(-mu * d) * (1 - (1 + lam * z) * np.exp(-lam * z)) / lam**2,
                 (np.exp(-mu * d) - np.exp(-s_ * d)) / nu,
                 s_ * (np.exp(-mu * d) - (1 + nu * d) * np.exp(-s_ * d)) / nu**2]
        for got, ref in zip(inner, exact):
            assert np.max(np.abs(got[0, :, 0] - ref)) < 6e-9 * np.max(np.abs(ref))
        assert abs(top[0][0, 0] - (1 - np.exp(-s_ - mu)) / lam) < 4e-12 / lam


# --- (2) against the full variable-modulus problem --------------------------------------------

def _tapered_arctan(domain, taper=8.0):
    """arctan(x/h) brought smoothly (C-infinity) to zero over the outer ``taper`` of the periodic
    domain, so that both methods solve the same smooth periodic problem (the untapered profile
    jumps at the seam, where the fields are ~1e-8 of their peak)."""
    def smooth_step(t):
        t = np.clip(t, 0.0, 1.0)
        a = np.where(t > 0, np.exp(-1 / np.where(t > 0, t, 1)), 0.0)
        b = np.where(t < 1, np.exp(-1 / np.where(t < 1, 1 - t, 1)), 0.0)
        return a / (a + b)
    return lambda x: arctan()(x) * smooth_step((0.5 * domain - np.abs(x)) / taper)


def test_first_order_fields_against_full_variable_modulus_solution():
    """Oracle 4: u0 + a u1 against an all-orders Fourier x Chebyshev collocation of the full
    equations with G(x) (no eigenstress, no Green's function, no z quadrature in common), on the
    transforms at s h <= 5.  The difference falls like a^2: measured slope 1.993, successive
    ratios 3.990, 3.981, 2.239 (= 1.5^2 (1 - 0.5%)) for a = 0.005..0.03; the a = 0 problems agree
    to 4e-14 of max|w^|."""
    n, m = 8192, 110                       # domain 48 h: fields at the seam ~1e-8 of the peak
    x, dx, s, loads = grid(n, m)
    domain = n * dx
    prof = _tapered_arctan(domain)
    fft = real_fft(n)
    c = st.stiffness_first_order(x, dx, s, loads, ND, prof, fft.forward, fft.inverse, seam_taper=0.0)
    t_hat, n_hat = loads.transforms(s)
    u0, w0 = layer.surface_response(s, t_hat, n_hat, ND.sigma, ND.kappa)
    k = int(5.0 / s[1]) + 1
    scale = np.max(np.abs(w0[:k]))
    amps = [0.005, 0.01, 0.02, 0.03]
    diffs = []
    for a in [0.0] + amps:
        sr, ur, wr, _ = variable_modulus_full(ND, loads, domain, 384, 28, prof, a)
        assert np.allclose(sr[:k], s[:k], rtol=1e-14)
        diffs.append(np.max(np.abs(ur[:k] - (u0[:k] + a * c.u_hat[:k]))
                            + np.abs(wr[:k] - (w0[:k] + a * c.w_hat[:k]))))
    assert diffs[0] < 1e-12 * scale
    slope = np.polyfit(np.log(amps), np.log(diffs[1:]), 1)[0]
    assert abs(slope - 2.0) < 0.03, (slope, diffs)
    # the O(a) term itself is 200x the residual at the smallest amplitude: the test has teeth
    first = np.max(np.abs(c.u_hat[:k]) + np.abs(c.w_hat[:k]))
    assert diffs[1] < 0.01 * amps[0] * first
    assert diffs[-1] < 1e-4 * scale


# --- (3) z discretisation ---------------------------------------------------------------------

def test_z_discretisation_converges_exponentially():
    """Oracle 9 for nz: errors of u1^, w1^ against nz = 96 fall exponentially, 2.65 decades per
    4 nodes (9e-7, 1e-9, 1e-12, 1e-14 at nz = 12..24; asserted > 1.5); at the default nz
    (9 ln((1 + delta)/delta) = 26 here) u1^, w1^ are at round-off (1e-14) and E1, E2, E3 within
    4e-17 of E00."""
    ref, _ = correction(4096, 34, nz=96)
    scale = np.max(np.abs(ref.w_hat))
    errs = []
    nzs = [12, 16, 20, 24]
    for nz in nzs:
        c, _ = correction(4096, 34, nz=nz)
        errs.append(np.max(np.abs(c.u_hat - ref.u_hat) + np.abs(c.w_hat - ref.w_hat)) / scale)
    rate = -np.polyfit(nzs, np.log10(errs), 1)[0] * 4          # decades per 4 nodes
    assert rate > 1.5, (rate, errs)
    c, _ = correction(4096, 34)
    assert c.nz == st.default_nz(c.s[-1])
    assert np.max(np.abs(c.u_hat - ref.u_hat) + np.abs(c.w_hat - ref.w_hat)) < 1e-13 * scale
    e00 = ref.energy_volume[0]
    assert abs(c.energy_volume[1] - ref.energy_volume[1]) < 1e-13 * e00
    assert abs(c.energy_volume[2] - ref.energy_volume[2]) < 1e-12 * e00
    assert abs(c.energy_volume[3] - ref.energy_volume[3]) < 1e-12 * e00


def test_z_node_floor_is_converged_on_coarse_grids():
    """Where 9 ell < ``NZ_MIN`` (the coarse correction grids of loose tolerances; here 512
    points, ell = 1.59) the floor's 16 nodes against nz = 96: u1^, w1^ within 1.5e-12 of max|w1^|
    and E1, E2 within 1.4e-13 of E00 (measured); 12 nodes are 4000x further off (6e-9), so the
    floor is what converges these grids (docs/method.md 8)."""
    c, (_, _, s, _) = correction(512, 8)
    assert 9.0 * np.log1p(s[-1] / st.DEFAULT_DELTA_SCALE) < st.NZ_MIN == c.nz
    ref, _ = correction(512, 8, nz=96)
    scale, e00 = np.max(np.abs(ref.w_hat)), ref.energy_volume[0]

    def errors(cc):
        return (np.max(np.abs(cc.u_hat - ref.u_hat) + np.abs(cc.w_hat - ref.w_hat)) / scale,
                max(abs(cc.energy_volume[i] - ref.energy_volume[i]) for i in (1, 2)) / e00)

    field, energy = errors(c)
    assert field < 1e-11 and energy < 1e-12
    field_12, _ = errors(correction(512, 8, nz=12)[0])
    assert field_12 > 100.0 * field


def test_x_grid_convergence_is_fourth_order_in_e1():
    """Oracle 9 for dx (same domain): E1 changes by 1.2e-10, 7.6e-12, 4.8e-13 of E00 per halving
    of dx: fourth order (ratios 15.6, 15.9; the analytic tail carries the local g~' terms,
    without them it is third order)."""
    e1 = []
    for n, m in [(2048, 17), (4096, 34), (8192, 68), (16384, 136)]:
        c, _ = correction(n, m, interior=False)
        e1.append(c.energy_volume[1])
    d = np.abs(np.diff(e1))
    assert d[0] / d[1] > 10 and d[1] / d[2] > 10, d
    assert d[-1] < 5e-12 * c.energy_volume[0]                  # measured 4.8e-13


# --- (4) no overflow --------------------------------------------------------------------------

def test_no_overflow_for_any_wavenumber():
    """s h from 1e-6 to 1e7 in the per-wavenumber solver, and a thick layer (s_max h > 1e4) in the
    full correction: finite everywhere, E1 = B1."""
    s = np.logspace(-6, 7, 300)
    nodes = st.z_nodes(64, 10.0 / s[-1])
    f = RNG.normal(size=(2, s.size, nodes.nz)) + 1j * RNG.normal(size=(2, s.size, nodes.nz))
    with np.errstate(over="raise", invalid="raise", divide="raise"):
        res = st.eigenstress_response(s, f[0], f[1], nodes, 0.8, 0.8, interior=True)
        m = st.exp_moments(np.logspace(-8, 9, 100), 8)
    for a in (res.u_hat, res.w_hat, res.e_zz, res.e_xz, m):
        assert np.all(np.isfinite(a))
    h = 5e-3                                                        # 5 mm layer, R = 7e-3 h
    nd = Nondim(0.04 / (G * h), 1.0, 0.064 / (G * h), 600 * math.pi * 1e-12 / h**2)
    c, (x, dx, s, loads) = correction(4096, 24, nd=nd, g=arctan(50e-6 / h))
    assert s[-1] > 1e4
    for v in (*c.energy_volume, *c.energy_boundary, *c.u_hat, *c.w_hat):
        assert np.isfinite(v)
    assert abs(c.checks["E1_minus_B1"]) < 1e-9 * c.energy_volume[0]


# --- (5) energies -----------------------------------------------------------------------------

def test_energy_at_zero_amplitude_is_the_uniform_volume_energy():
    """E(0) = E00 is state.evaluate's volume energy (layer.volume_energy_density, closed-form z
    integral) and B0 its boundary energy, bitwise.  The z nodes integrate the same O(1) strains
    per wavenumber to 1e-12 (measured 4e-14), and in total to the difference of the analytic
    tails cut one mode apart (measured 2e-12)."""
    n, m = 8192, 68
    c, (x, dx, s, loads) = correction(n, m)
    ev = evaluate(ND, *TH, Grid(n, m), real_fft, volume=True)
    assert c.energy(0.0) == ev.energy_elastic_volume
    assert c.energy_clapeyron(0.0) == ev.energy_elastic
    assert abs(c.checks["E00_nodes"] - c.energy_volume[0]) < 1e-11 * c.energy_volume[0]
    t_hat, n_hat = loads.transforms(s)
    nodes = st.z_nodes(c.nz, c.delta)
    e_zz, e_xz = st.layer_strain_at_nodes(s, t_hat, n_hat, ND.sigma, ND.kappa, nodes)
    by_nodes = 2 * (np.abs(e_zz) ** 2 + np.abs(e_xz) ** 2) @ nodes.weight / np.pi
    closed = layer.volume_energy_density(s[1:], *layer.interior_coefficients(
        s[1:], t_hat[1:], n_hat[1:], ND.sigma, ND.kappa))
    assert np.max(np.abs(by_nodes[1:] - closed) / closed) < 1e-12


def test_volume_and_boundary_forms_agree_at_first_order():
    """E1 (volume, with g~ kept in the integrand) = B1 (Clapeyron) by reciprocity, to 1e-11 of
    E00 (measured 3.6e-12 on this grid, falling at fourth order in dx: the dense-grid physical
    product against its reciprocal surface form); the discrete reciprocity
    l0(u1) = -int int tau*:eps0 and the O(a) weak form a(u1, u1) = -int int tau*:eps1 hold to
    round-off (measured 0 and 4e-16); E2 - B2 = -a(u1, u1)/2 < 0 is the truncation measure
    (-4.8e-3 G h^2 here, against E1 = -2.6e-3)."""
    c, _ = correction(8192, 68, th=(math.radians(85.0), math.radians(101.0)))
    e00 = c.energy_volume[0]
    k = c.checks
    assert abs(k["E1_minus_B1"]) < 1e-11 * e00
    assert abs(k["reciprocity"]) < 1e-14 * e00
    assert abs(k["weak_form_11"]) < 1e-12 * abs(k["T1"])
    assert abs(k["X01_minus_surface"]) < 1e-12 * abs(k["X01"])
    assert c.truncation < 0
    assert c.truncation == pytest.approx(-k["X11"] - 0.5 * k["ST11"] + k["tails"]["D"], rel=1e-10)
    a = 0.1
    assert c.energy(a) == pytest.approx(sum(v * a**i for i, v in enumerate(c.energy_volume)))


def test_uniform_modulus_first_order_energy_is_the_modulus_derivative():
    """g~ = 1: E1 = dE/dG of the closed-form uniform energy (Richardson central differences,
    measured agreement 1e-11, the differences' own error), including the analytic tail;
    u1 = du/dG at every wavenumber (measured 1e-15)."""
    n, m = 8192, 68
    c, (x, dx, s, loads) = correction(n, m, g=lambda x: np.ones_like(x), seam_taper=0.0)

    def energy_of(modulus):
        sig, kap = ND.sigma / modulus, ND.kappa / modulus
        lo = loads.scaled(1.0 / modulus)
        t, nn = lo.transforms(s)
        u, w = layer.surface_response(s, t, nn, sig, kap)
        return modulus * elastic_energy_boundary(s[1], s, t, nn, u, w, sig, kap, lo, s.size)

    h = 1e-3
    d1 = (energy_of(1 + h) - energy_of(1 - h)) / (2 * h)
    d2 = (energy_of(1 + 2 * h) - energy_of(1 - 2 * h)) / (4 * h)
    assert c.energy_volume[1] == pytest.approx((4 * d1 - d2) / 3, rel=1e-10)
    t_hat, n_hat = loads.transforms(s)
    u0, w0, du, dw = uniform_modulus_derivative(s, t_hat, n_hat, ND.sigma, ND.kappa)
    sl = slice(0, s.size - 1)
    assert np.max(np.abs(c.u_hat[sl] - du[sl]) + np.abs(c.w_hat[sl] - dw[sl])) < 1e-13 * np.max(np.abs(w0))


def test_mirror_symmetry():
    """Symmetric droplet, odd g~: E(a) = E(-a), so E1 = E3 = 0; u1 is even and w1 odd (the seam
    window makes the sampled g~ exactly odd: g~(-X/2) = 0).  Measured: 1e-17 of E00, 1e-16."""
    c, _ = correction(4096, 34, th=(math.radians(96.0), math.radians(96.0)))
    e00 = c.energy_volume[0]
    assert abs(c.energy_volume[1]) < 1e-15 * e00 and abs(c.energy_volume[3]) < 1e-15 * e00
    assert np.max(np.abs(c.u_hat.imag)) < 1e-14 * np.max(np.abs(c.u_hat))
    assert np.max(np.abs(c.w_hat.real)) < 1e-14 * np.max(np.abs(c.w_hat))


# --- contact-line structure -------------------------------------------------------------------

def test_large_s_form_and_kink_coefficients():
    """The solved u1^, w1^ at large s follow the local-modulus asymptote: leading term
    g~(x_l) dG of the half-space response, i.e. u1^ ~ -pi db e^{-isx_l}/s^3 with
    db = g~(x_l) b_0 (``log_u``, ``log_w``), plus the O(s^-4) g~' terms.  Measured residual of
    w1^ at s h = 100, 200, 400: 1.5e-4, 3.8e-5, 9.9e-6 (falls like s^-2; the leading term alone
    leaves 3e-2, 4e-3, 3e-3); u1^ 5.5e-4, 1.4e-4, 3.2e-5.  The fitted kink coefficients equal
    -pi db to 5e-6 (w) and 1e-5 (u)."""
    c, (x, dx, s, loads) = correction(16384, 136, th=(math.radians(80.0), math.radians(97.0)))
    r = loads.half_width
    g_lines = arctan()(np.array([-r, r]))
    dg_lines = profile_values("arctan", np.array([-r, r]), 1.0)[1]
    resid = []
    for s0, bound in ((100.0, 5e-4), (200.0, 1.5e-4), (400.0, 5e-5)):
        k = int(s0 / s[1])
        ua, wa = st.first_order_asymptote(s[k], loads, g_lines, dg_lines, ND.sigma, ND.kappa)
        resid.append(abs(c.w_hat[k] - wa) / abs(c.w_hat[k]))
        assert resid[-1] < bound
        assert abs(c.u_hat[k] - ua) < 4 * bound * abs(c.u_hat[k])
    assert resid[0] / resid[1] > 3 and resid[1] / resid[2] > 3
    # the kink coefficients: fit s^3 w1^ = sum_l (c_l + d_l/s) e^{-isx_l} on 150 <= s h <= 500
    k = (s > 150) & (s < 500)
    sk = s[k]
    for spec, incr in ((c.w_hat, c.log_w), (c.u_hat, c.log_u)):
        basis = np.stack([np.exp(1j * sk * r), np.exp(-1j * sk * r),
                          np.exp(1j * sk * r) / sk, np.exp(-1j * sk * r) / sk,
                          np.exp(1j * sk * r) / sk**2, np.exp(-1j * sk * r) / sk**2], axis=1)
        coef = np.linalg.lstsq(basis, spec[k] * sk**3, rcond=None)[0]
        np.testing.assert_allclose(coef[:2].real, -np.pi * np.array(incr), rtol=1e-4)
    # and b0 is the uniform kink's coefficient (surface.SingularParts), scaled by g~(x_l)
    b_w0 = np.array([loads.n_left, loads.n_right]) / ND.sigma * (2 / ND.sigma) / np.pi
    np.testing.assert_allclose(c.log_w, g_lines * b_w0, rtol=1e-12)
    assert c.jump_u == (0.0, 0.0) and c.jump_w == (0.0, 0.0)


# --- options ----------------------------------------------------------------------------------

def test_options_agree():
    """interior=False gives the same surface spectra and E1; sampled g~ (no dense product)
    agrees with the callable at low wavenumbers (measured 3e-16: the dense product only removes
    the pollution of the last modes before Nyquist)."""
    full, (x, dx, s, loads) = correction(4096, 34)
    fast, _ = correction(4096, 34, interior=False)
    assert np.array_equal(full.u_hat, fast.u_hat) and np.array_equal(full.w_hat, fast.w_hat)
    assert fast.energy_volume[1] == pytest.approx(full.energy_volume[1], rel=1e-10)
    assert math.isnan(fast.energy_volume[2]) and math.isnan(fast.energy_volume[3])
    sampled, _ = correction(4096, 34, g=arctan()(x))
    k = int(20 / s[1])
    assert np.max(np.abs(sampled.w_hat[:k] - full.w_hat[:k])) < 1e-12 * np.max(np.abs(full.w_hat))
    with pytest.raises(ValueError, match="callable"):
        correction(4096, 34, g=arctan()(x), pad=2)


def test_block_response_in_pieces_is_the_one_source_response():
    """``eigenstress_response_block`` (several sources, the wavenumbers in pieces of
    ``_BLOCK_CHUNK``, with and without a ``SweepOperator``) against ``eigenstress_response``
    one source and one wavenumber chunk at a time: the surface fields and interior strains
    agree to round-off, s = 0 included."""
    nodes = st.z_nodes(30, 0.05)
    rng = np.random.default_rng(7)
    s = np.linspace(0.0, 40.0, 2 * st._BLOCK_CHUNK + 37)          # three pieces, s[0] = 0
    t_xz = rng.standard_normal((3, s.size, nodes.nz)) + 1j * rng.standard_normal((3, s.size, nodes.nz))
    t_zz = rng.standard_normal((3, s.size, nodes.nz)) + 1j * rng.standard_normal((3, s.size, nodes.nz))
    sigma, kappa = 0.8, 0.8
    sweeps = st.SweepOperator(s[1:], nodes)
    for op in (None, sweeps):
        u, w, ezz, exz = st.eigenstress_response_block(s, t_xz, t_zz, nodes, sigma, kappa, op)
        for i in range(3):
            one = st.eigenstress_response(s, t_xz[i], t_zz[i], nodes, sigma, kappa)
            scale = np.max(np.abs(one.e_zz)) + np.max(np.abs(one.e_xz))
            np.testing.assert_allclose(u[i], one.u_hat, rtol=0, atol=1e-12 * np.max(np.abs(one.u_hat)))
            np.testing.assert_allclose(w[i], one.w_hat, rtol=0, atol=1e-12 * np.max(np.abs(one.w_hat)))
            np.testing.assert_allclose(ezz[i], one.e_zz, rtol=0, atol=1e-12 * scale)
            np.testing.assert_allclose(exz[i], one.e_xz, rtol=0, atol=1e-12 * scale)


def test_first_order_surface_fields_of_a_basis_are_the_one_load_ones():
    """``first_order_surface_fields`` (the five unit loads of a load basis in one block)
    against ``stiffness_first_order`` one load at a time (surface fields only): u1^, w1^ and
    the kink increments agree to round-off."""
    from softdrop_cli.physics.basis import unit_loads

    nd = Nondim(0.04 / (5000.0 * 50e-6), 1.0, 0.064 / (5000.0 * 50e-6), 600 * math.pi / 2500.0)
    n, m = 1024, 12
    r = 0.69
    dx = r / m
    x = dx * (np.arange(n) - n // 2)
    s = 2.0 * np.pi / (n * dx) * np.arange(n // 2 + 1)
    prof = lambda xx: profile_values("arctan", xx, 1.0)[0]       # noqa: E731
    fft = real_fft(n)
    loads = unit_loads(m * dx)
    u1, w1, logs = st.first_order_surface_fields(x, dx, s, loads, nd, prof, real_fft)
    for i, ld in enumerate(loads):
        one = st.stiffness_first_order(x, dx, s, ld, nd, prof, fft.forward, fft.inverse,
                                       interior=False)
        for a, b in ((u1[i], one.u_hat), (w1[i], one.w_hat)):
            np.testing.assert_allclose(a, b, rtol=0, atol=1e-13 * (np.max(np.abs(b)) + 1e-300))
        assert np.allclose(logs[i][0], one.log_u, rtol=0, atol=1e-15)
        assert np.allclose(logs[i][1], one.log_w, rtol=0, atol=1e-15)
