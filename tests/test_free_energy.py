"""The work of the droplet's loads and the free energy F = E_total - W (docs/model.md 7.1).

Oracles: Clapeyron's theorem (the loads do twice the stored quadratic energy), the stationarity
of the total potential energy at the solution, the load basis against direct evaluation, the
rigid limit, and an independent scan of F for its minimum.
"""

from __future__ import annotations

import dataclasses
import math
import re

import numpy as np
import pytest

from softdrop_cli.physics import energy, layer
from softdrop_cli.physics.basis import build_basis, BasisSettings, load_coefficients
from softdrop_cli.physics.energy import split_trapezoid
from softdrop_cli.physics.geometry import droplet_arc
from softdrop_cli.physics.params import Gradient, StaticScene
from softdrop_cli.physics.state import GradedModulus, GradedTension, kink_widths
from softdrop_cli.physics.statics import _Problem, solve_equilibrium
from softdrop_cli.physics.surface import SingularParts
from softdrop_cli.physics.work import box_integral, quadratic_surface_energy, work_of_loads

PAPER = StaticScene(thickness_m=50e-6, shear_modulus_Pa=1000.0, surface_energy_N_m=0.04,
                    surface_stiffness_k2=1.0, area_m2=600 * math.pi * 1e-12,
                    surface_tension_N_m=0.064)
ANGLES = (1.6, 1.75)          # an asymmetric state: every load component differs


def _state_parts(problem, st):
    """The kink functions of the state's fields (the jumps the quadrature needs): local
    tensions and moduli at the contact lines for the full models, the mean ones otherwise."""
    nd, graded = problem.nd, problem.graded
    nd_k = nd if problem.kink_tension is None else dataclasses.replace(nd, sigma=problem.kink_tension)
    p_n, p_t = kink_widths(nd_k, 0.5 * st.grid.n * st.dx, st.loads.half_width)
    r = st.loads.half_width
    if graded is None:
        return SingularParts.from_loads(st.loads, nd.sigma, nd.kappa, p_n, p_t)
    g = graded.profile(np.array([-r, r]))
    if isinstance(graded, GradedTension):
        return SingularParts.from_local_tensions(st.loads, tuple(nd.sigma + graded.amplitude * g),
                                                 nd.k2, p_n, p_t)
    return SingularParts.from_local_tensions(st.loads, (nd.sigma, nd.sigma), nd.k2, p_n, p_t,
                                             tuple(1.0 + graded.amplitude * g))


def clapeyron_defect(scene, model, tol, grid_level=0, angles=ANGLES):
    """(W - 2 (E_el + S_q) - X) / W on the problem's grid coarsened ``grid_level`` times.

    X = ∫ Upsilon' (k^2 u u_x + w w_x) dx is the boundary term a graded tension adds (the
    paper's surface operator Upsilon(x) d_xx is not symmetric), zero otherwise."""
    problem = _Problem(scene, tol, None, model)
    grid = problem.grid
    for _ in range(grid_level):
        grid = grid.coarsened()
    st = problem.fields(*angles, grid, keep=True)
    nd = problem.nd
    parts = _state_parts(problem, st)
    ups, extra = nd.sigma, 0.0
    if isinstance(problem.graded, GradedTension):
        a = problem.graded.amplitude
        ups = nd.sigma + a * problem.graded.profile(st.x)
        f = a * problem.graded.slope(st.x) * (nd.k2 * st.u * st.u_x + st.w * st.w_x)
        # u u_x, w w_x jump with the slopes at the contact lines: split there
        limits = [[a * problem.graded.slope(st.x[j]) * (nd.k2 * st.u[j] * (st.u_x[j] + sg * du)
                                                        + st.w[j] * (st.w_x[j] + sg * dw))
                   for sg in (1, -1)]
                  for j, (du, dw) in zip(st.line_nodes, parts.half_jumps())]
        extra = split_trapezoid(st.dx, f, st.line_nodes, limits, [(0.0, 0.0)] * 2)
        extra = float(np.sum(extra))
    s_q = quadratic_surface_energy(st.dx, st.u_x, st.w_x, ups, nd.k2, st.line_nodes, parts)
    w = st.work_of_loads
    return (w - 2.0 * (st.energy_elastic + s_q) - extra) / w


# --- Clapeyron: W = 2 x the stored quadratic energy ------------------------------------------

def test_clapeyron_uniform_layer():
    """Measured (tolerance 1e-9 grids): 2.0e-9 on the fine grid, 1.13e-8 on half the points
    (ratio 5.5: the quadrature of S_q at the kinks, fourth order up to logarithms; on the
    tolerance-1e-8 grids, 8.4e-9 and 2.7e-8, not yet asymptotic)."""
    fine = clapeyron_defect(PAPER, "first_order", 1e-9)
    coarse = clapeyron_defect(PAPER, "first_order", 1e-9, grid_level=1)
    assert abs(fine) < 1e-8
    assert abs(coarse) / abs(fine) > 4.0


@pytest.mark.slow
def test_clapeyron_full_modulus_model():
    """30 % modulus gradient on 5 kPa, full model (a symmetric operator: Clapeyron exact).
    Measured with the O(a^2) s^-4 tail (method.md 10), fine / half / quarter the points:
    -9.5e-7, -3.4e-6, 1.1e-4 at tolerance 1e-4 (pre-asymptotic: ratio 3.6); -7.7e-8,
    -7.9e-7, -3.5e-6 at 1e-5 (ratio 10.3); -4.5e-9, -6.1e-8, -6.4e-7 at 1e-6 (13.6, 10.6:
    third order).  Asserted at 1e-5: below 5e-7 and falling at least at second order."""
    scene = dataclasses.replace(PAPER, shear_modulus_Pa=5000.0,
                                gradient=Gradient("shear_modulus", 1500.0, 50e-6))
    fine = clapeyron_defect(scene, "full", 1e-5)
    coarse = clapeyron_defect(scene, "full", 1e-5, grid_level=1)
    assert abs(fine) < 5e-7
    assert abs(coarse) / abs(fine) > 4.0


@pytest.mark.slow
def test_clapeyron_first_order_modulus_fails_at_second_order():
    """The first-order fields solve the problem to O(a) only: the Clapeyron defect is O(a^2).
    Measured at tolerance 1e-6: 3.12e-3 at 30 %, 3.07e-5 at 3 % (ratio 101.4; 9 s)."""
    def scene(rel):
        return dataclasses.replace(PAPER, shear_modulus_Pa=5000.0,
                                   gradient=Gradient("shear_modulus", rel * 5000.0, 50e-6))
    big = clapeyron_defect(scene(0.3), "first_order", 1e-6)
    small = clapeyron_defect(scene(0.03), "first_order", 1e-6)
    assert 70.0 < big / small < 130.0


def test_generalised_clapeyron_full_tension_model():
    """30 % surface-energy gradient, full model: the paper's Upsilon(x) d_xx adds the boundary
    term ∫ Upsilon' (k^2 u u_x + w w_x) (5e-4 of W); with it the identity holds.  Measured at
    tolerance 1e-8: 9.6e-9 (fine), 4.9e-8 (half the points).  (At tolerance 1e-6, on the
    fourth-order rule's 6x coarser grid, 9.9e-8 and -5.1e-8: the floor of this check's own
    trapezoid for X, whose u u_x holds xi log xi terms it does not correct.)"""
    scene = dataclasses.replace(PAPER, gradient=Gradient("surface_energy", 0.012, 50e-6))
    fine = clapeyron_defect(scene, "full", 1e-8)
    coarse = clapeyron_defect(scene, "full", 1e-8, grid_level=1)
    assert abs(fine) < 1e-7
    assert abs(coarse) / abs(fine) > 4.0


# --- the load basis: W = c^T M c -------------------------------------------------------------

@pytest.mark.parametrize("gradient", [None, Gradient("surface_energy", 0.012, 50e-6),
                                      Gradient("shear_modulus", 300.0, 50e-6)])
def test_basis_work_equals_direct_evaluation(gradient):
    """The basis' quadratic form reproduces the state's W (same grid, same R) to round-off."""
    scene = dataclasses.replace(PAPER, gradient=gradient)
    problem = _Problem(scene, 1e-4, None, "full")
    tl, tr = ANGLES
    nd = problem.nd
    arc = droplet_arc(tl, tr, nd.area, nd.gamma)
    b = problem.basis(arc.half_width)
    direct = problem.fields(tl, tr).work_of_loads
    c = load_coefficients(tl, tr, nd.gamma, arc.pressure)
    assert b.work_of_loads(c) == pytest.approx(direct, rel=1e-10)


def test_box_integral_of_a_closed_form_field():
    """∫_{-R}^{R} w for the kinks of two normal line forces and a pressure box (analytic
    parts only, zero remainder) against adaptive quadrature of the same closed forms."""
    from scipy.integrate import quad

    from softdrop_cli.physics.loads import ContactLoads

    loads = ContactLoads(0.0, 0.0, 1.2, 0.9, 0.7, 0.75)
    parts = SingularParts.from_loads(loads, 0.8, 0.8, 3.0, 3.0)
    exact = quad(lambda xx: parts.fields(np.array([xx]))[1][0], -loads.half_width,
                 loads.half_width, epsabs=1e-14, epsrel=1e-13, limit=200)[0]
    s = np.arange(10) * 0.1
    assert box_integral(parts, np.zeros(s.size), s, 40.0) == pytest.approx(exact, rel=1e-10)


# --- F is the total potential energy: stationary at the computed field ------------------------

def _gaussian_loads(rng, s, centres):
    """Random smooth loads: sums of Gaussians exp(-((x - x_j)/l)^2), l = 0.4 h, transformed."""
    t_hat = np.zeros(s.size, dtype=complex)
    n_hat = np.zeros(s.size, dtype=complex)
    ell = 0.4
    for xc in centres:
        g = ell * math.sqrt(math.pi) * np.exp(-(s * ell) ** 2 / 4.0) * np.exp(-1j * s * xc)
        t_hat += rng.normal() * g
        n_hat += rng.normal() * g
    return t_hat, n_hat


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_free_energy_is_stationary_in_the_displacement(seed):
    """F_q(v) = E_el(v) + S_q(v) - W_0(v) (the droplet's loads held) along v + eps dv, dv a
    random smooth displacement: its first-order change vanishes at the computed field.

    E_el from the volume form (interior fields), S_q by quadrature of the slopes, W_0 from the
    point values and the box integral: three independent evaluations.  Measured: the linear
    coefficient is 1.3e-7 to 4.4e-7 of the size of its three cancelling parts (each ~0.1;
    1e-5 allowed: the discretisation of S_q at tolerance 1e-5), the change quadratic."""
    problem = _Problem(PAPER, 1e-5, None, "first_order")
    nd = problem.nd
    st = problem.fields(*ANGLES, keep=True)
    s = st.s
    n = st.grid.n
    rng = np.random.default_rng(seed)
    dt_hat, dn_hat = _gaussian_loads(rng, s, rng.uniform(-2.0, 2.0, 3))
    du_hat, dw_hat = layer.surface_response(s, dt_hat, dn_hat, nd.sigma, nd.kappa)
    phase = (-1.0) ** np.arange(s.size) / st.dx
    spec = np.stack([du_hat, dw_hat, 1j * s * du_hat, 1j * s * dw_hat]) * phase
    spec[:, -1] = 0.0
    dfields = problem.fft_factory(n).inverse(spec)
    t0_hat, n0_hat = st.loads.transforms(s)
    parts = _state_parts(problem, st)
    ds = s[1]
    nk = s.size

    def pieces(eps):
        t_hat, n_hat = t0_hat + eps * dt_hat, n0_hat + eps * dn_hat
        coef = layer.interior_coefficients(s[1:], t_hat[1:], n_hat[1:], nd.sigma, nd.kappa)
        dens = layer.volume_energy_density(s[1:], *coef)
        e_el = energy.elastic_energy_volume(ds, s, dens, t_hat[0], st.loads, nd.sigma, nd.kappa, nk)
        u, w, u_x, w_x = (f + eps * d for f, d in zip((st.u, st.w, st.u_x, st.w_x), dfields))
        s_q = quadratic_surface_energy(st.dx, u_x, w_x, nd.sigma, nd.k2, st.line_nodes, parts)
        rem_w = st.w_hat - parts.spectra(s)[1] + eps * dw_hat
        j = st.line_nodes
        w_0 = work_of_loads(st.loads, (u[j[0]], u[j[1]]), (w[j[0]], w[j[1]]),
                            box_integral(parts, rem_w, s, n * st.dx))
        return np.array([e_el, s_q, -w_0])

    h = 1e-2
    p0, pp, pm, p2 = pieces(0.0), pieces(h), pieces(-h), pieces(2 * h)
    linear = (pp - pm) / (2 * h)                 # exact for quadratic pieces
    quadratic = (pp + pm - 2 * p0) / h**2
    scale = np.max(np.abs(linear))
    assert abs(linear.sum()) < 1e-5 * scale
    assert quadratic.sum() > 0                  # a minimum, as the potential energy must be
    f = lambda p: p.sum()                       # noqa: E731
    assert (f(p2) - f(p0)) / (f(pp) - f(p0)) == pytest.approx(4.0, rel=1e-4)


# --- statics under the free energy ----------------------------------------------------------

def test_free_energy_minimum_matches_an_independent_scan():
    """The load-basis equilibrium of F against a parabola through F on symmetric states
    evaluated directly (state by state, no basis), uniform 1 kPa layer."""
    scene = dataclasses.replace(PAPER, energy_functional="free_energy")
    st = solve_equilibrium(scene, tolerance=1e-6)
    # F's symmetric stationary state: a minimum in R, a saddle along the asymmetry
    assert st.status == "unstable" and st.energy_functional == "free_energy"
    problem = _Problem(scene, 1e-6, None, "first_order")
    th = np.radians(np.array([93.5, 94.0, 94.5, 95.0, 95.5, 96.0]))
    f = [problem.fields(t, t).functional("free_energy") for t in th]
    coef = np.polyfit(th - th.mean(), f, 4)
    roots = np.roots(np.polyder(coef))
    roots = roots[np.isreal(roots)].real + th.mean()
    scan = roots[np.argmin(np.abs(roots - th.mean()))]
    assert st.theta_left_rad == pytest.approx(scan, abs=math.radians(1e-4))
    paper = solve_equilibrium(PAPER, tolerance=1e-6)
    # the work lowers the free energy more at flatter drops: F's minimum lies below E's
    assert st.theta_left_rad < paper.theta_left_rad - math.radians(1.0)
    assert st.free_energy_J_m == pytest.approx(st.energy_total_J_m - st.work_of_loads_J_m)


def _rigid_sequence(moduli, tol=1e-3):
    out = []
    for g in moduli:
        angles = []
        for fn in ("paper", "free_energy"):
            st = solve_equilibrium(dataclasses.replace(PAPER, shear_modulus_Pa=g,
                                                       energy_functional=fn), tolerance=tol)
            assert st.status == ("ok" if fn == "paper" else "unstable")   # F: a saddle
            angles.append(st.theta_left_rad)
        out.append((st.work_of_loads_J_m / st.energy_total_J_m, abs(angles[0] - angles[1])))
    return out


def test_rigid_limit_work_vanishes_and_functionals_agree():
    """As G grows W/E_total -> 0 and both functionals give the same angles.  Measured
    (tolerance 1e-3, angle errors < 1e-3 deg): W/E_total = 0.0537, 0.0248 at 10, 30 kPa; the
    angle difference 0.2165 deg, 0.1112 deg (and 0.0383 deg, W/E = 0.0097 at 100 kPa: the
    slow test)."""
    (w1, d1), (w2, d2) = _rigid_sequence((1e4, 3e4))
    assert w2 < 0.6 * w1
    assert d2 < 0.7 * d1
    assert d2 < math.radians(0.15)


@pytest.mark.slow
def test_rigid_limit_at_100_kPa():
    (w1, d1), (w2, d2) = _rigid_sequence((3e4, 1e5))
    assert w2 < 0.5 * w1 and d2 < 0.5 * d1 and d2 < math.radians(0.05)


# --- the liquid arc on the deformed surface --------------------------------------------------

def test_deformed_arc_flat_and_rigid_motion():
    """No displacement: the flat-base arc of docs/model.md 2 (symmetric angles; for unequal
    angles the arc on the horizontal chord 2R, i.e. the symmetric droplet of the same R: the
    paper's arc has a tilted chord, whose vertical offset it neglects); a rigid translation of
    the whole surface does not change the arc (the linearised -W does: that is its error)."""
    from softdrop_cli.physics.basis import angles_at
    from softdrop_cli.physics.work import deformed_liquid_arc

    area = 0.754
    m = 400
    for tl, tr in ((1.65, 1.65), ANGLES):
        arc = droplet_arc(tl, tr, area, 1.0)
        x = arc.half_width / m * np.arange(-3 * m, 3 * m + 1)
        nodes = (2 * m, 4 * m)
        zero = np.zeros_like(x)
        sym = droplet_arc(*angles_at(arc.half_width, 0.0, area), area, 1.0)
        flat = deformed_liquid_arc(x, zero, zero, nodes, area)[0]
        assert flat == pytest.approx(sym.arc_length, rel=1e-13)
        shifted = deformed_liquid_arc(x, zero + 0.03, zero - 0.02, nodes, area)[0]
        assert shifted == pytest.approx(flat, rel=1e-13)
    assert sym.arc_length != pytest.approx(arc.arc_length, rel=1e-4)


def test_deformed_arc_to_first_order_is_minus_the_work():
    """d/d eps [gamma L_def(eps v)] at eps = 0 is -W(v) for the computed field v of a
    symmetric state: the free energy's -W is the deformed arc's first-order term.  Measured on
    the tolerance-1e-6 grid (4096 points): relative difference 2e-8 with the corrected quadrature
    of the wetted area (fourth order up to logarithms), 3.1e-4 with the plain polygon area
    (second order)."""
    from softdrop_cli.physics.basis import combine_parts
    from softdrop_cli.physics.work import deformed_liquid_arc

    problem = _Problem(PAPER, 1e-6, None, "first_order")
    nd = problem.nd
    st = problem.fields(1.65, 1.65, keep=True)
    parts = _state_parts(problem, st)
    h = 1e-4

    def arc(eps, corrected=True):
        extra = (eps * st.u_x, combine_parts([parts], (eps,))) if corrected else ()
        return nd.gamma * deformed_liquid_arc(st.x, eps * st.u, eps * st.w, st.line_nodes,
                                              nd.area, *extra)[0]

    slope = (arc(h) - arc(-h)) / (2 * h)
    assert slope == pytest.approx(-st.work_of_loads, rel=1e-7)
    plain = (arc(h, False) - arc(-h, False)) / (2 * h)
    assert plain == pytest.approx(-st.work_of_loads, rel=1e-3)
    assert abs(plain + st.work_of_loads) > 100 * abs(slope + st.work_of_loads)
    # the state's own deformed arc is the corrected one
    assert st.energy_liquid_deformed == pytest.approx(arc(1.0), rel=1e-14)


# --- direction of the driving force under each functional ------------------------------------

def _directions(kind, base, amplitude, tol=1e-3):
    """Per functional and sign of the gradient: (status, Delta theta, force at the paper's
    equilibrium angles, its error); first-order model (cheap, and the signs are what counts)."""
    from softdrop_cli.physics.statics import driving_force

    out = {}
    for sgn in (1, -1):
        ref = None
        for fn in ("paper", "free_energy", "deformed_arc"):
            sc = dataclasses.replace(base, energy_functional=fn,
                                     gradient=Gradient(kind, sgn * amplitude, 50e-6))
            st = solve_equilibrium(sc, tolerance=tol, gradient_model="first_order",
                                   model_error=False)
            ref = ref or st
            force, err = driving_force(sc, ref, tolerance=tol)
            out[fn, sgn] = (st.status, st.delta_theta_rad, force, err, st.message)
    return out


def _check_directions(out):
    signs = {}
    for fn in ("paper", "free_energy", "deformed_arc"):
        (st_p, dth_p, f_p, e_p, _), (st_m, dth_m, f_m, e_m, _) = out[fn, 1], out[fn, -1]
        assert f_m == pytest.approx(-f_p, rel=1e-6)              # mirror symmetry of the force
        assert abs(f_p) > 3.0 * e_p                               # the sign is resolved
        if fn != "free_energy":
            assert st_p == st_m == "ok"
            assert dth_m == pytest.approx(-dth_p, rel=1e-5)      # Delta theta(-a) = -Delta theta(a)
        signs[fn] = math.copysign(1.0, f_p)                       # direction relative to +a
    # the free energy has no equilibrium on a gradient (no minimum along the asymmetry)
    assert out["free_energy", 1][0] == out["free_energy", -1][0] == "unstable"
    # counting the work of the loads reverses the direction the paper's functional gives, and
    # the exact deformed arc agrees with its linearisation about the direction
    assert signs["free_energy"] == signs["deformed_arc"] == -signs["paper"]
    # the paper's force points along its asymmetry (Delta theta stands for the force there)
    assert signs["paper"] == math.copysign(1.0, out["paper", 1][1])
    return signs


def test_direction_on_a_surface_energy_gradient():
    """10 % in gamma_s on 1 kPa.  Measured (forces at the paper's angles, N/m): paper
    +2.20e-4, free energy -6.39e-4, deformed arc -5.32e-4 (errors ~10 % at tolerance 1e-3);
    Delta theta 9.64 deg (paper), 6.12 deg (deformed arc)."""
    _check_directions(_directions("surface_energy", PAPER, 0.004))


@pytest.mark.slow
def test_direction_on_a_stiffness_gradient():
    """10 % in G on 5 kPa (~2 min).  Measured (N/m): paper +1.65e-4 (toward the stiffer side),
    free energy -1.85e-4, deformed arc -1.78e-4 (toward the softer side, as in experiments);
    Delta theta 0.252 deg (paper), 0.071 deg (deformed arc)."""
    _check_directions(_directions("shear_modulus", dataclasses.replace(PAPER, shear_modulus_Pa=5000.0), 500.0))


def test_free_energy_reports_its_saddle_and_its_missing_minimum():
    """Uniform layer: the symmetric stationary state is a saddle of F (status "unstable", the
    message gives the negative curvature along the asymmetry, the values are the stationary
    state's); a gradient (full model): no minimum, status "unstable", not an exception; the
    deformed arc has neither problem."""
    uni = solve_equilibrium(dataclasses.replace(PAPER, energy_functional="free_energy"),
                            tolerance=1e-3)
    assert uni.status == "unstable" and "curves down along the asymmetry" in uni.message
    assert math.isfinite(uni.theta_left_rad) and uni.theta_left_rad == uni.theta_right_rad
    arc = solve_equilibrium(dataclasses.replace(PAPER, energy_functional="deformed_arc"),
                            tolerance=1e-3)
    assert arc.status == "ok" and "curves down" not in arc.message
    graded = dataclasses.replace(PAPER, energy_functional="free_energy",
                                 gradient=Gradient("surface_energy", 0.004, 50e-6))
    st = solve_equilibrium(graded, tolerance=1e-3, gradient_model="full")
    assert st.status == "unstable" and "no minimum in the asymmetry" in st.message


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_free_energy_on_a_graded_modulus_is_unstable_not_a_failure(sign):
    """10 % of 5 kPa (the functionals figure's stiffness grid): F has no minimum in the
    asymmetry, so the R search's curve minima run off with R.  Before the search's steps were
    held inside its trusted window it walked to R = -0.067 h by ever longer steps and failed
    in GMRES on a load basis of negative width (residual 6e9); now: status "unstable" with
    the saddle's negative curvature at the start, and the R where the asymmetry ran away."""
    sc = dataclasses.replace(PAPER, shear_modulus_Pa=5000.0, energy_functional="free_energy",
                             gradient=Gradient("shear_modulus", sign * 500.0, 50e-6))
    st = solve_equilibrium(sc, tolerance=1e-3, gradient_model="full")
    assert st.status == "unstable", st.message
    assert "curves down along the asymmetry" in st.message
    assert "no minimum in the asymmetry at R = " in st.message
    r_away = float(re.search(r"no minimum in the asymmetry at R = (\S+) h", st.message).group(1))
    assert 0.0 < r_away < 0.7


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_free_energy_edge_state_on_a_steep_gradient_is_unstable(sign):
    """60 % in gamma_s on 1 kPa (a = 24 mN/m, L = 50 um), full model: before the guard the search
    ran along the asymmetry to the edge of the droplet states (theta = 4.32, 173.81 deg,
    R = 3.2 um) and called it "ok".  F curves down along the asymmetry at the symmetric state
    of the droplet's R, on the gradient and on the uniform layer of the same means (a saddle),
    so no branch of equilibria leads there from rest: status "unstable", no values.  Which
    way the search ends depends on its path (with the seam taper's correction it runs off to
    R = 0.028 h, Delta theta 175 deg, where no droplet has a minimum along the asymmetry;
    without it, to the edge state above): either is reported with the curvature of the saddle
    it names.

    Oracle for the reported curvature: the second difference of F along t = Delta theta at the
    R the message names, on the layer it names (the uniform one, or the gradient), by direct
    state evaluation (no load basis) at +-1 deg; measured -8.29e-7 (uniform) and -8.52e-7 J/m
    per rad^2 (gradient), the message prints 3 digits, hence the 1e-2 tolerance.  The mirror
    image (-a) says the same."""
    from softdrop_cli.physics.basis import angles_at
    from softdrop_cli.physics.statics import evaluate_state

    sc = dataclasses.replace(PAPER, energy_functional="free_energy",
                             gradient=Gradient("surface_energy", sign * 0.024, 50e-6))
    st = solve_equilibrium(sc, tolerance=1e-3, gradient_model="full")
    assert st.status == "unstable", st.message
    assert math.isnan(st.theta_left_rad) and math.isnan(st.contact_half_width_m)
    assert "curves down along the asymmetry" in st.message
    reported = float(re.search(r"d2E/dDelta_theta2 = (\S+) J/m", st.message).group(1))
    h = PAPER.thickness_m
    uniform = dataclasses.replace(sc, gradient=None)
    if "edge of the droplet states" in st.message:
        assert "uniform layer" in st.message
        saddle = solve_equilibrium(uniform, tolerance=1e-3)
        assert saddle.status == "unstable"
        layer, r = uniform, saddle.contact_half_width_m / h
    else:
        assert "found no minimum along the asymmetry" in st.message
        layer = sc
        r = float(re.search(r"at the symmetric state \(R = (\S+) h\)", st.message).group(1))
    d = math.radians(1.0)
    f = [evaluate_state(layer, *angles_at(r, t, PAPER.area_m2 / h**2),
                        tolerance=1e-3).free_energy_J_m for t in (-d, 0.0, d)]
    direct = (f[0] - 2.0 * f[1] + f[2]) / d**2
    assert direct < 0
    assert reported == pytest.approx(direct, rel=1e-2)


def test_the_guard_leaves_the_other_functionals_alone_on_a_steep_gradient():
    """The same 60 % scene under the paper's functional and the deformed arc: both curve up at
    the symmetric state of their equilibria's R (nondimensional +0.12 and +0.29 per rad^2,
    measured) and have stable uniform layers, so their equilibria stand; the deformed arc's
    Delta theta keeps the paper's sign and the mirror image flips it (Delta theta(-a) =
    -Delta theta(a) to the solver's error).  And the case that needs the uniform layer: the
    deformed arc on gamma_s = 10 mN/m curves down at the 90-degree droplet, but its uniform
    state (73.0 deg) is stable, and a 1 % gradient gives a small Delta theta of a's sign
    (measured 0.664 deg at 1e-3), not "unstable"."""
    for fn in ("paper", "deformed_arc"):
        dth = []
        for sign in (1.0, -1.0):
            sc = dataclasses.replace(PAPER, energy_functional=fn,
                                     gradient=Gradient("surface_energy", sign * 0.024, 50e-6))
            st = solve_equilibrium(sc, tolerance=1e-3, gradient_model="full")
            assert st.status == "ok", (fn, st.message)
            dth.append((st.delta_theta_rad, st.error_estimate["delta_theta_rad"]))
        (p, ep), (m, em) = dth
        assert p > 0
        assert abs(p + m) <= ep + em + 1e-9
    soft = dataclasses.replace(PAPER, surface_energy_N_m=0.01, energy_functional="deformed_arc",
                               gradient=Gradient("surface_energy", 1e-4, 50e-6))
    st = solve_equilibrium(soft, tolerance=1e-3, gradient_model="full")
    assert st.status == "ok", st.message
    assert 0 < math.degrees(st.delta_theta_rad) < 5.0
