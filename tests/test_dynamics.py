"""Dynamics on a power-law viscoelastic layer (docs/model.md 9; oracles 6, 7, 8)."""

import dataclasses
import math

import numpy as np
import pytest

from softdrop_cli.numerics.fft import real_fft
from softdrop_cli.physics import reference
from softdrop_cli.physics.dynamics import (TravellingDroplet, droplet_velocity, power_law_fit,
                                           single_line_force)
from softdrop_cli.physics.params import Gradient, StaticScene
from softdrop_cli.physics.state import Grid, Nondim, Rheology, evaluate
from softdrop_cli.physics.statics import _Problem, solve_equilibrium

H, G, UPS, GAMMA, AREA = 50e-6, 1000.0, 0.04, 0.064, 600 * math.pi * 1e-12
ND = Nondim(UPS / (G * H), 1.0, GAMMA / (G * H), AREA / H**2)
THETA = (math.radians(96.0), math.radians(97.0))
GRID = Grid(2**14, 4 * round(2**14 * 0.66 / 80 / 4))
N = 2.0 / 3.0
SCENE = StaticScene(H, G, UPS, 1.0, AREA, GAMMA, Gradient("surface_energy", 0.05 * UPS, 50e-6))
# these tests hold the first-order travelling model (the paper's) against its oracles; the full
# moving model has its own (tests/test_dynamics_full.py)
FO = dict(gradient_model="first_order", model_error=False)


def discretisation_error(res):
    """The speed's discretisation error: its error estimate less the first-order modelling
    bound that it also carries (docs/model.md 9)."""
    return res.error_estimate["velocity_m_s"] - res.model_error_estimate["velocity_m_s"]


def moving(tau, n=N, **kw):
    return evaluate(ND, *THETA, GRID, real_fft, rheology=Rheology(tau, n), **kw)


def test_slow_limit_recovers_static_energy():
    """v -> 0: the dynamic elastic energy [Eel_moving] tends to the static one (two code paths:
    volume form with the complex modulus vs the static boundary form), the excess ~ v^n."""
    static = evaluate(ND, *THETA, GRID, real_fft).energy_elastic
    rest = moving(1e-30).energy_elastic
    assert rest == pytest.approx(static, rel=1e-9)
    taus = np.array([1e-15, 1e-12, 1e-9])
    excess = np.array([moving(t).energy_elastic - rest for t in taus])
    assert np.all(excess > 0)
    slope = np.polyfit(np.log(taus), np.log(excess), 1)[0]
    assert slope == pytest.approx(N, abs=0.01)
    assert excess[0] < 1e-9 * static


def test_dissipation_positive_over_ten_decades_and_small_v_power_law():
    """Dissipation >= 0 for every v, and P = v * drag ~ v^(1+n) at small v (oracle 8)."""
    taus = np.logspace(-14, 2, 17)            # v from 2e-11 to 3e5 um/s with t_v = 0.03 s
    drags = np.array([moving(t, fields=False).drag_paper for t in taus])
    assert np.all(drags > 0) and np.all(np.isfinite(drags))
    small = taus < 1e-9
    slope = np.polyfit(np.log(taus[small]), np.log(drags[small]), 1)[0]
    assert slope == pytest.approx(N, abs=2e-3)


@pytest.mark.parametrize("tau", [1e-10, 1e-6, 1e-3])
def test_full_dissipation_equals_surface_work_rate(tau):
    """Oracle 7: the full dissipation ∬ tau:eps_dot (= 2 x [Psolid2], from the interior strains)
    equals the rate of work of the applied loads on the surface (from the surface response)."""
    st = moving(tau, fields=False)
    assert st.drag_work == pytest.approx(2.0 * st.drag_paper, rel=1e-10)


@pytest.mark.parametrize("n", [0.05, 0.5, 0.95])
def test_exponent_range_ends_are_finite(n):
    for tau in (1e-12, 1e-3, 1e2):
        st = moving(tau, n, fields=False)
        assert math.isfinite(st.energy_elastic) and st.drag_paper > 0


def test_thick_layer_single_line_force_small_v_closed_form():
    """Oracle 6 (Karpitschka et al. 2015): ridge rotation phi = (c/(2 Ups)) (n/cos(n pi/2))
    (2 G t_v v/Ups)^n and full dissipation = c v phi, for a thick layer (Ups/(G h) = 1e-5) at small
    v; the relative correction is O((2 G t_v v/Ups)^n) = 2e-5 here."""
    sigma, tau, c = 1e-5, 1e-12, 1.0
    drag, rot = single_line_force(c, sigma, sigma, tau, N)
    phi = reference.karpitschka_rotation(c, sigma, 1.0, tau, 1.0, N)   # G t_v v/Ups = tau/sigma
    assert rot == pytest.approx(phi, rel=5e-5)
    assert drag == pytest.approx(c * rot, rel=1e-9)


@pytest.mark.parametrize("tau", [1e-9, 1e-6, 1e-4])
def test_thick_layer_single_line_force_exact_integral(tau):
    """Beyond small v the closed form fails (11 % at tau = 1e-6) but the exact half-space
    integral holds: the layer approaches it as h -> infinity."""
    sigma = 1e-5
    drag, _ = single_line_force(1.0, sigma, sigma, tau, N)
    exact = reference.half_space_line_force_drag(1.0, sigma, tau, N)
    assert drag == pytest.approx(exact, rel=1e-4)


def test_release_rate_insensitive_to_the_time_step():
    """The paper's one-sided [Erelease] with Delta t = 1e-4 s (and 1e-3, 1e-2 s) agrees with the
    central difference in X at the same v."""
    st = solve_equilibrium(SCENE, tolerance=1e-6)
    problem = _Problem(SCENE, 1e-6, None)
    drop = TravellingDroplet(problem, st.theta_left_rad, st.theta_right_rad, N, 2.0)
    v = 1e-8                                             # m/s
    tau = v * 0.03 / H
    central, _ = drop.balance(tau)
    for dt in (1e-4, 1e-3, 1e-2):
        one_sided = drop.force_one_sided(tau, v * dt / H)
        assert one_sided == pytest.approx(central, rel=1e-3), dt


def test_velocity_below_threshold_is_pinned():
    weak = dataclasses.replace(SCENE, gradient=dataclasses.replace(SCENE.gradient, amplitude=0.005 * UPS))
    res = droplet_velocity(weak, relaxation_time_s=0.03, exponent=N, tolerance=1e-6, **FO)
    assert res.status == "pinned" and res.velocity_m_s == 0.0


def test_velocity_balances_release_and_dissipation_and_conventions():
    full = droplet_velocity(SCENE, relaxation_time_s=0.03, exponent=N, tolerance=1e-6, **FO)
    paper = droplet_velocity(SCENE, relaxation_time_s=0.03, exponent=N, tolerance=1e-6,
                             dissipation="paper", static=full.static, **FO)
    assert full.status == paper.status == "moving"
    assert full.energy_release_rate_W_m == pytest.approx(full.dissipation_W_m, rel=1e-8)
    # built-in check: the rate of work of the applied loads equals the full dissipation
    assert full.dissipation_work_rate_W_m == pytest.approx(full.dissipation_W_m, rel=1e-9)
    assert paper.dissipation_work_rate_W_m == pytest.approx(2 * paper.dissipation_W_m, rel=1e-9)
    assert full.direction in (1, -1)
    # small v: dissipation ~ v^(1+n), release ~ v: halving the dissipation raises v by 2^(1/n)
    assert paper.velocity_m_s / full.velocity_m_s == pytest.approx(2 ** (1 / N), rel=2e-2)
    assert 0 < discretisation_error(full) < 1e-3 * full.velocity_m_s
    # the mirror image moves the other way at the same speed
    mirror = dataclasses.replace(SCENE, gradient=dataclasses.replace(SCENE.gradient, amplitude=-SCENE.gradient.amplitude))
    back = droplet_velocity(mirror, relaxation_time_s=0.03, exponent=N, tolerance=1e-6, **FO)
    assert back.direction == -full.direction
    assert back.velocity_m_s == pytest.approx(full.velocity_m_s, rel=1e-6)


def test_power_law_exponent_near_one_over_n():
    """Oracle 8: v ~ (max slope)^b with b -> 1/n = 1.5 (paper: 1.48 for the surface energy)."""
    slopes, speeds = [], []
    for rel in (0.03, 0.06, 0.12):
        sc = dataclasses.replace(SCENE, gradient=dataclasses.replace(SCENE.gradient, amplitude=rel * UPS))
        res = droplet_velocity(sc, relaxation_time_s=0.03, exponent=N, tolerance=1e-5, **FO)
        assert res.status == "moving"
        slopes.append(2 * rel * UPS / (math.pi * 50e-6))
        speeds.append(res.velocity_m_s)
    b, b_err, _ = power_law_fit(slopes, speeds)
    assert abs(b - 1.5) < 0.1 and b_err < 0.05


@pytest.mark.parametrize("g_pa,t_v,n", [(100.0, 0.03, N), (20e3, 0.03, N), (1000.0, 1e-6, N),
                                        (1000.0, 1e3, N), (1000.0, 0.03, 0.1), (1000.0, 0.03, 0.9)])
def test_velocity_hard_cases_finite_or_clear_status(g_pa, t_v, n):
    """Very soft and stiff layers, relaxation times and exponents at the ends of their ranges:
    a finite speed with an error estimate, or a pinned / no_root status with a message."""
    sc = dataclasses.replace(SCENE, shear_modulus_Pa=g_pa,
                             gradient=dataclasses.replace(SCENE.gradient, amplitude=0.2 * UPS))
    res = droplet_velocity(sc, relaxation_time_s=t_v, exponent=n, tolerance=1e-4, **FO)
    assert res.status in ("moving", "pinned", "no_root"), res.message
    if res.status == "moving":
        assert math.isfinite(res.velocity_m_s) and res.velocity_m_s > 0
        assert 0 < discretisation_error(res) < 0.1 * res.velocity_m_s
    else:
        assert res.message


def test_a_balance_beyond_the_speed_range_says_which_end():
    """95 % of 40 mN/m, t_v = 1 us, n = 0.9: the release rate still exceeds the dissipation
    at 1e4 um/s, the top of the solved range, so the status is no_root and the message says
    the balance lies above it.  Oracles: the balance at the top of the range, computed
    directly, has release > dissipation; with n = 0.1 the dissipation, ~ (v t_v/h)^n per
    unit v, is far larger at these small v t_v/h (2e-4 at the top), and the speed
    (1279 um/s) lies inside the range."""
    from softdrop_cli.physics.dynamics import SPEED_RANGE_M_S

    sc = dataclasses.replace(SCENE, gradient=dataclasses.replace(SCENE.gradient,
                                                                 amplitude=0.95 * UPS))
    res = droplet_velocity(sc, relaxation_time_s=1e-6, exponent=0.9, tolerance=1e-4)
    assert res.status == "no_root"
    assert "above the speed range" in res.message, res.message
    problem = _Problem(sc, 1e-4, None, "full")
    drop = TravellingDroplet(problem, res.static.theta_left_rad, res.static.theta_right_rad,
                             0.9, 2.0)
    f, d = drop.balance(SPEED_RANGE_M_S[1] * 1e-6 / sc.thickness_m)
    assert f > d > 0
    slow = droplet_velocity(sc, relaxation_time_s=1e-6, exponent=0.1, tolerance=1e-4)
    assert slow.status == "moving" and slow.velocity_m_s < SPEED_RANGE_M_S[1]


def test_static_driving_force_is_the_slow_limit_of_the_release_rate():
    """driving_force_N_m = -dE_total/dX at rest (the force the asymmetry stands for) is the
    limit of the moving droplet's release rate per unit speed as v -> 0 (same model, same
    angles): to 1e-8 relative at v t_v / h = 1e-12 on the tolerance-1e-8 grid (the two code
    paths differ by their discretisation: 9e-8 on the tolerance-1e-6 grid), and it points
    along the motion."""
    import math

    from softdrop_cli.physics.dynamics import TravellingDroplet, droplet_velocity
    from softdrop_cli.physics.params import Gradient, StaticScene
    from softdrop_cli.physics.statics import _Problem

    scene = StaticScene(50e-6, 1e3, 0.04, 1.0, 600 * math.pi * 1e-12, 0.064,
                        Gradient("surface_energy", 0.002, 50e-6))
    res = droplet_velocity(scene, relaxation_time_s=0.03, exponent=2 / 3, tolerance=1e-8, **FO)
    assert res.status == "moving"
    force, err = res.driving_force_N_m, res.error_estimate["driving_force_N_m"]
    assert 0 < err < 0.05 * abs(force)
    assert math.copysign(1, force) == res.direction
    drop = TravellingDroplet(_Problem(scene, 1e-8, None), res.static.theta_left_rad,
                             res.static.theta_right_rad, 2 / 3, 2.0)
    slow = drop.balance(1e-12)[0] * scene.shear_modulus_Pa * scene.thickness_m
    assert slow == pytest.approx(force, rel=1e-8)
    # pinned droplets report it too
    weak = dataclasses.replace(scene, gradient=Gradient("surface_energy", 2e-4, 50e-6))
    pinned = droplet_velocity(weak, relaxation_time_s=0.03, exponent=2 / 3, tolerance=1e-5, **FO)
    assert pinned.status == "pinned" and 0 < pinned.driving_force_N_m < force


@pytest.mark.parametrize("fun,a,b,root,most", [
    (lambda x: math.exp(x) - 2.0, -3.0, 3.0, math.log(2.0), 15),
    (lambda x: x**3 - x - 2.0, 1.0, 2.0, 1.5213797068045676, 12),
    (lambda x: math.tanh(50.0 * (x - 0.3)), -1.0, 1.0, 0.3, 20),    # steep: bisections
    (lambda x: -1.0 if x < 0.3 else 1.0, 0.0, 1.0, 0.3, 60),         # a jump: bisection only
])
def test_the_speed_root_finder_meets_its_tolerance(fun, a, b, root, most):
    """``secant_root`` (the balance's root in log tau) against known simple roots: within xtol
    (the residual test |f / slope| is a distance for a simple root), at an evaluated point; the
    bisection safeguard takes over where secant steps stall."""
    from softdrop_cli.physics.dynamics import secant_root

    seen = []

    def counted(x):
        seen.append(x)
        return fun(x)

    x = secant_root(counted, a, b, xtol=1e-10)
    assert x in seen and len(seen) <= most
    assert abs(x - root) <= 1e-10


def test_the_speed_root_finder_says_when_it_fails():
    from softdrop_cli.physics.dynamics import secant_root

    with pytest.raises(RuntimeError, match="no root to 1e-10 after 5 evaluations"):
        secant_root(lambda x: math.tanh(50.0 * (x - 0.3)), -1.0, 1.0, xtol=1e-10,
                    max_evaluations=5)
    with pytest.raises(ValueError, match="does not bracket"):
        secant_root(lambda x: x * x + 1.0, -1.0, 1.0, xtol=1e-10)


def test_log_gauss_integral_against_closed_forms():
    """The tails' quadrature (composite Gauss-Legendre in log s, panels doubled to 1e-12):
    power laws over five decades, a smooth and a sharp crossover (poles pi/12 off the real
    log s axis: only the doubled panels resolve it), and an integrand that cancels (no stall)."""
    from softdrop_cli.physics.energy import log_gauss_integral

    c = 100.0

    def fun(s):
        return np.stack([s**-2.5, 1.0 / (s * (1.0 + s * s)), 1.0 / (s * (1.0 + (s / c) ** 12)),
                         np.sin(np.log(s)) / s])

    def sharp(s):
        return math.log(s) - math.log1p((s / c) ** 12) / 12.0

    a, b = 1.0, math.exp(4 * math.pi)          # four whole periods of sin(log s)
    got = log_gauss_integral(fun, a, b)
    want = [(1.0 - b**-1.5) / 1.5, 0.5 * math.log(2.0 * b * b / (1.0 + b * b)),
            sharp(b) - sharp(a), 0.0]
    assert got[:3] == pytest.approx(want[:3], rel=1e-12)
    assert abs(got[3]) < 1e-12


@pytest.mark.parametrize("local", [False, True])
def test_dynamic_tails_match_adaptive_quadrature(local):
    """The tails beyond the last mode (storage, drag) against scipy's adaptive quad of the same
    half-space densities to 1e-12 (the method the vectorised rule replaced), on a slow and a
    fast droplet: agreement to 1e-10 relative."""
    from scipy.integrate import quad

    from softdrop_cli.physics import energy
    from softdrop_cli.physics.loads import ContactLoads

    loads = ContactLoads.from_angles(*THETA, ND.gamma, ND.gamma / 5.0, 5.0)
    loads = dataclasses.replace(loads, box_slope=0.02)
    sigma, kappa, s_last, ds = ND.sigma, ND.kappa, 400.0, 0.05
    tensions = (sigma, 1.4 * sigma)
    for tau in (1e-6, 3.0):
        if local:
            got = energy.dynamic_tails_local(loads, s_last, ds, tensions, 1.0, tau, N)
            dens = lambda s: energy._dynamic_half_space_lines(np.atleast_1d(s), loads, tensions,
                                                              1.0, tau, N)
            amp = ((loads.f_left**2 / tensions[0]**2 + loads.f_right**2 / tensions[1]**2)
                   + (loads.n_left**2 / tensions[0]**2 + loads.n_right**2 / tensions[1]**2))
        else:
            got = energy.dynamic_tails(loads, s_last, ds, sigma, kappa, tau, N)
            dens = lambda s: energy._dynamic_half_space(np.atleast_1d(s), loads, sigma, kappa,
                                                        tau, N)
            amp = ((loads.f_left**2 + loads.f_right**2) / kappa**2
                   + (loads.n_left**2 + loads.n_right**2) / sigma**2)
        amp *= tau**N / math.pi
        s0 = s_last + 0.5 * ds
        far = 1e8 * s0
        for k, (weight, tail) in enumerate(((lambda s, g: np.real(g), (2.0 - N, math.cos)),
                                            (lambda s, g: -s * np.imag(g), (1.0 - N, math.sin)))):
            def smooth(t):
                sm, _, g = dens(math.exp(t))
                return float((weight(np.atleast_1d(math.exp(t)), g) * sm)[0]) * math.exp(t)

            ref = quad(smooth, math.log(s0), math.log(far), epsabs=0.0, epsrel=1e-12,
                       limit=400)[0]
            ref += amp * tail[1](0.5 * math.pi * N) * far ** (-tail[0]) / tail[0]
            # the oscillating and end terms are the same closed expressions in both
            om = 2.0 * loads.half_width
            x = np.array([s0 + 0.5 * math.pi / om])
            sm, full, g = dens(x)
            ref += float((weight(x, g) * (full - sm))[0]) / om
            eps = 1e-3 * s0
            x = np.array([s0 - eps, s0 + eps])
            sm, full, g = dens(x)
            f = weight(x, g) * full
            ref += ds * ds / 24.0 * (f[1] - f[0]) / (2.0 * eps)
            assert got[k] == pytest.approx(ref, rel=1e-10)


def test_a_speed_estimated_far_above_its_tolerance_is_solved_again_tighter():
    """As an equilibrium's Delta theta (``statics.COARSE_ESTIMATE_FACTOR``): a speed whose
    relative estimate is over 100x the tolerance is solved again at a tenth of it, once.  The
    scene is the velocity audit's (seed 2027, scene 0): a linear ramp of L = 7.7 um inside
    a droplet of R = 29 um, 21 % of 38 mN/m on 310 Pa.  At tolerance 1e-3 the speed claimed
    29 % of itself (290x) for an error of 0.3 %; solved again at 1e-4: 0.0298994 +- 1.7e-4
    um/s, 5e-6 from the tolerance-1e-5 speed 0.0299045 +- 2.6e-5.  Asserted: the message says
    so, the refined estimate is below 100x the tolerance, and it bounds the distance to the
    tolerance-1e-5 speed; the paper's 10 % scene is left alone."""
    scene = StaticScene(3.1772016067452314e-05, 310.25763946926526, 0.037949825338256984,
                        0.9441105277868703, 1.884955592153876e-09, 0.064,
                        Gradient("surface_energy", 0.008113052859264254, 7.68414205162944e-06,
                                 profile="linear"))
    kw = dict(relaxation_time_s=0.39028531893086155, exponent=0.5487218744131581)
    loose = droplet_velocity(scene, tolerance=1e-3, **kw)
    ref = droplet_velocity(scene, tolerance=1e-5, **kw)
    assert loose.status == ref.status == "moving"
    assert "solved again at tolerance 0.0001" in loose.message
    est = loose.error_estimate["velocity_m_s"]
    assert est < 100 * 1e-3 * loose.velocity_m_s
    assert abs(loose.velocity_m_s - ref.velocity_m_s) + ref.error_estimate["velocity_m_s"] <= est
    paper = droplet_velocity(dataclasses.replace(scene, thickness_m=50e-6, shear_modulus_Pa=1e3,
                                                 surface_energy_N_m=0.04, surface_stiffness_k2=1.0,
                                                 gradient=Gradient("surface_energy", 0.004,
                                                                   50e-6)),
                             relaxation_time_s=0.03, exponent=2 / 3, tolerance=1e-3)
    assert paper.status == "moving" and "solved again" not in paper.message
