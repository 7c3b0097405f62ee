"""The linear ramp's slope jumps (docs/method.md 9, ``physics/profile_kinks``).

The ramp clip(x/L, -1, 1) has slope jumps at x = +-L.  Sampled, the products with it and the
trapezoid of the solid energy alias at O(dx^2), with a constant that depends on where +-L falls
between the nodes (which moves with R = m dx): the equilibrium's Delta theta then converged at
first order and erratically (0.108, 0.063, 0.038, 0.019 deg estimates at tolerance 1e-4 ... 1e-7
on 30 % of 40 mN/m).  The corrections keep both at fourth order; the oracles are quadrature of
the same integrals piece by piece, and the full model's own convergence.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from scipy.integrate import quad

from softdrop_cli.numerics.fft import real_fft
from softdrop_cli.physics.params import Gradient, StaticScene
from softdrop_cli.physics.profile_kinks import ProfileKinks
from softdrop_cli.physics.profiles import profile_values, slope_jumps
from softdrop_cli.physics.state import Grid
from softdrop_cli.physics.statics import solve_equilibrium

L = 1.0
OFFSET = 0.0137          # moves +-L between the nodes differently on every grid


def ramp(x):
    return profile_values("linear", x - OFFSET, L)[0]


def kinks():
    return [(xj + OFFSET, jump) for xj, jump in slope_jumps("linear", L)]


def smooth(x):
    return np.exp(-0.5 * (x - 0.2) ** 2) * (1.0 + 0.3 * x)


def grid(n, half=12.0):
    dx = 2.0 * half / n
    return dx * (np.arange(n) - n // 2), dx


def on_grid(x, dx):
    return ProfileKinks.on_grid(kinks(), x, dx, np.ones_like)


def test_slope_jumps_of_the_profiles():
    assert slope_jumps("linear", 2.0) == ((-2.0, 0.5), (2.0, -0.5))
    assert slope_jumps("arctan", 2.0) == slope_jumps("tanh", 2.0) == ()
    with pytest.raises(ValueError, match="allowed"):
        slope_jumps("cubic", 1.0)


@pytest.mark.filterwarnings("ignore::scipy.integrate.IntegrationWarning")
def test_trapezoid_of_a_ramp_weighted_integrand_is_fourth_order():
    """int (sigma + a ramp) e dx by the trapezoid rule with the kink terms against quad on the
    pieces: errors 3.6e-8, 5.2e-9, 1.3e-10, 4.6e-12 at n = 128 ... 1024 (with the D_1, D_2
    terms only 1.7e-6 ... 2.8e-10, erratic; the plain rule 6.6e-4 ... 8.5e-6, ~dx^2)."""
    sigma, a = 1.0, 0.6

    def f(x):
        return (sigma + a * ramp(x)) * smooth(x)

    cuts = [-12.0, -L + OFFSET, L + OFFSET, 12.0]
    exact = sum(quad(f, lo, hi, epsabs=1e-15, epsrel=1e-15, limit=200)[0]
                for lo, hi in zip(cuts[:-1], cuts[1:]))
    plain, fixed = [], []
    for n in (128, 256, 512, 1024):
        x, dx = grid(n)
        t = dx * np.sum(f(x))
        plain.append(abs(t - exact))
        fixed.append(abs(t + on_grid(x, dx).trapezoid_correction(smooth(x), a) - exact))
    assert max(plain[-2:]) > 1e-7                   # the plain rule: O(dx^2)
    assert fixed[-1] < 1e-10
    assert fixed[0] / fixed[-1] > 0.5 * 8.0**4          # order > 4 over three halvings


@pytest.mark.filterwarnings("ignore::scipy.integrate.IntegrationWarning")
def test_product_transform_with_the_kink_terms_is_fourth_order():
    """The low modes of F[ramp F] (F smooth) from samples plus ``product_correction`` against
    quad of the exact transform on the pieces: errors 2.1e-6, 5.0e-8, 1.6e-9, 7.2e-11 over
    n = 128 ... 1024 (z_1, z_2 alone: 1.8e-5 ... 1.4e-9, erratic); without the correction
    1.3e-3 ... 1.4e-5, like dx^2."""
    cuts = [-12.0, -L + OFFSET, L + OFFSET, 12.0]

    def exact(s):
        re = sum(quad(lambda x: ramp(x) * smooth(x) * math.cos(s * x), lo, hi, epsabs=1e-15,
                      epsrel=1e-15, limit=200)[0] for lo, hi in zip(cuts[:-1], cuts[1:]))
        im = sum(quad(lambda x: -ramp(x) * smooth(x) * math.sin(s * x), lo, hi, epsabs=1e-15,
                      epsrel=1e-15, limit=200)[0] for lo, hi in zip(cuts[:-1], cuts[1:]))
        return re + 1j * im

    modes = [1, 3, 7]
    plain, fixed = [], []
    for n in (128, 256, 512, 1024):
        x, dx = grid(n)
        s = 2.0 * np.pi / (n * dx) * np.arange(n // 2 + 1)
        fft = real_fft(n)
        sampled = fft.forward(ramp(x) * smooth(x)) * (-1.0) ** np.arange(s.size) * dx
        corr = on_grid(x, dx).product_correction(smooth(x), s, fft.forward)
        ref = np.array([exact(s[k]) for k in modes])
        plain.append(np.max(np.abs(sampled[modes] - ref)))
        fixed.append(np.max(np.abs(sampled[modes] + corr[modes] - ref)))
    assert plain[-1] > 1e-7
    assert fixed[-1] < 1e-9
    assert fixed[0] / fixed[-1] > 0.5 * 8.0**4


def _ramp_scene(prop="surface_energy", rel=0.3, length_um=50.0, g_pa=1000.0):
    mean = 0.04 if prop == "surface_energy" else g_pa
    return StaticScene(50e-6, g_pa, 0.04, 1.0, 600 * math.pi * 1e-12, 0.064,
                       Gradient(prop, rel * mean, length_um * 1e-6, "linear"))


def test_full_surface_energy_on_a_ramp_converges_at_fourth_order():
    """E_total at fixed angles on one domain, 30 % of 40 mN/m, L = h, n = 3072 ... 24576:
    measured differences 6.4e-6, 3.9e-7, 2.9e-8 (ratios 16, 14; those of a tanh profile:
    14, 14); without the kink terms 8.9e-6, 1.5e-6, 5.2e-7 (ratios 6, 2.8)."""
    from softdrop_cli.physics.statics import _Problem

    problem = _Problem(_ramp_scene(), 1e-3, None, "full")
    tl, tr = math.radians(62.0), math.radians(90.0)
    e = [problem.fields(tl, tr, Grid(3072 * 2**j, 12 * 2**j)).energy_total for j in range(4)]
    d = np.abs(np.diff(e))
    assert np.all(d[:-1] / d[1:] > 10.0), d


def test_full_surface_energy_equilibrium_on_a_ramp_within_its_estimate():
    """Delta theta at tolerance 1e-6 against tolerance 1e-8, 30 % of 40 mN/m, L = h: measured
    42.9921925 +- 4.3e-5 and 42.9921994 +- 5.2e-7 deg (before the kink terms 42.993 +- 0.038
    and estimates halving with the grid).  The estimate bounds the difference and is within
    the tolerance's reach (below 1e-4 deg)."""
    scene = _ramp_scene()
    coarse = solve_equilibrium(scene, tolerance=1e-6, gradient_model="full")
    fine = solve_equilibrium(scene, tolerance=1e-8, gradient_model="full")
    err = coarse.error_estimate["delta_theta_rad"]
    assert coarse.status == fine.status == "ok"
    assert abs(coarse.delta_theta_rad - fine.delta_theta_rad) <= err
    assert math.degrees(err) < 1e-4
    assert "note:" not in coarse.message


def test_the_kinks_leave_smooth_profiles_alone():
    """A smooth profile has no kink terms: the same numbers as without the machinery."""
    from softdrop_cli.physics.statics import _Problem

    scene = dataclasses.replace(_ramp_scene(), gradient=dataclasses.replace(
        _ramp_scene().gradient, profile="tanh"))
    problem = _Problem(scene, 1e-3, None, "full")
    assert problem.graded.kinks == ()
    assert problem.graded._profile_kinks(None) is None


def test_full_modulus_on_a_ramp_converges_at_third_order_or_better():
    """E_total at fixed angles (85, 90 deg) on one domain, 70 % of 2 kPa, L = 20 um, n = 6144,
    12288, 24576: measured differences 1.04e-5, 6.3e-7 (ratio 16.5; the model is third order,
    docs/method.md 10); without the kink terms 1.09e-5, 1.6e-6 (ratio 6.7).  Equilibria:
    5.9189832 +- 9.7e-6 deg at tolerance 1e-6 against the rounded-corner limit 5.91896-5.91897
    (docs/method.md 9)."""
    from softdrop_cli.physics.statics import _Problem

    problem = _Problem(_ramp_scene("shear_modulus", 0.7, 20.0, 2000.0), 1e-4, None, "full")
    tl, tr = math.radians(85.0), math.radians(90.0)
    e = [problem.fields(tl, tr, Grid(6144 * 2**j, 24 * 2**j)).energy_total for j in range(3)]
    d = np.abs(np.diff(e))
    assert d[0] / d[1] > 10.0, d


def test_a_narrow_ramps_shapes_do_not_follow_the_domain():
    """The shapes' decay rate p is at least 4 over the distance between the jumps (where the
    grid resolves it): on a ramp much narrower than the domain the same p on a domain twice as
    wide (same spacing), so the
    domain check compares the same discretisation (with p = 40/(X/2 - |x_j|) alone it halved,
    and at L = 1 um the tolerance-1e-7 solve widened its domain for a residual, 58 s instead
    of 17 s); on a wide ramp p still makes the shapes vanish at the seam."""
    narrow = [(-0.02, 50.0), (0.02, -50.0)]
    x, dx = grid(65536, half=40.0)
    x2, _ = grid(131072, half=80.0)
    p1 = ProfileKinks.on_grid(narrow, x, dx, np.ones_like).widths
    p2 = ProfileKinks.on_grid(narrow, x2, dx, np.ones_like).widths
    assert np.allclose(p1, 100.0) and np.allclose(p2, 100.0)
    wide = ProfileKinks.on_grid([(-20.0, 0.05), (20.0, -0.05)], x, dx, np.ones_like)
    assert np.all(wide.widths * (40.0 - 20.0) >= 40.0 - 1e-9)
    # and resolved on a coarse grid: p dx <= 0.2 (the shapes must not alias themselves)
    xc, dxc = grid(2048, half=40.0)
    coarse = ProfileKinks.on_grid([(-0.2, 5.0), (0.2, -5.0)], xc, dxc, np.ones_like)
    assert np.all(coarse.widths * dxc <= 0.2 + 1e-12)


def test_first_order_surface_energy_on_a_ramp_converges():
    """The paper's expansion on the ramp (30 % of 40 mN/m, L = h): Delta theta 42.1915338 and
    42.1915267 deg at tolerances 1e-6 and 1e-7 (7.1e-6 apart; 6.3e-5 from 1e-5: its third
    order), against 42.1980 and 42.1937 with the jumps sampled (erratic by 5e-3).  The
    discretisation part of the estimate bounds the change; the modelling error (0.8 deg,
    the full model's 42.99) is reported apart."""
    scene = _ramp_scene()
    runs = [solve_equilibrium(scene, tolerance=t, gradient_model="first_order") for t in
            (1e-6, 1e-7)]
    disc = [r.error_estimate["delta_theta_rad"] - r.model_error_estimate["delta_theta_rad"]
            for r in runs]
    change = abs(runs[0].delta_theta_rad - runs[1].delta_theta_rad)
    assert change <= disc[0]
    assert math.degrees(change) < 5e-5
    assert math.degrees(runs[0].model_error_estimate["delta_theta_rad"]) > 0.5


def test_an_estimate_far_above_the_tolerance_is_solved_again_tighter(monkeypatch):
    """A ramp narrower than the droplet on a strongly wetting side (42.5 % of 59.5 mN/m,
    L = 10.4 um, h = 36.8 um, G = 2.23 kPa, k^2 = 0.54: Delta theta ~157 deg, R ~ 6.8 um, the
    slope jumps next to the contact lines).  At tolerance 1e-3 the coarsest grid cannot
    separate jump and line: measured 154.44 +- 0.80 deg, 2.8 deg from the converged 157.2383
    (its estimate 3.5x short, R 7.56 instead of 6.77 um; with the seam correction's domain
    156.60 +- 0.87).  An estimate above
    COARSE_ESTIMATE_FACTOR x the tolerance makes ``solve_equilibrium`` solve again at a tenth
    of it (157.23755 +- 0.011 deg), which the tolerance-1e-5 solve confirms within the two
    estimates."""
    from softdrop_cli.physics import statics

    scene = StaticScene(36.839e-6, 2226.77, 0.0594587, 0.537962, 600 * math.pi * 1e-12, 0.064,
                        Gradient("surface_energy", 0.425498 * 0.0594587, 10.3677e-6, "linear"))
    refined = solve_equilibrium(scene, tolerance=1e-3)
    reference = solve_equilibrium(scene, tolerance=1e-5)
    assert refined.status == reference.status == "ok"
    assert "solved again at tolerance 0.0001" in refined.message
    assert abs(refined.delta_theta_rad - reference.delta_theta_rad) <= (
        refined.error_estimate["delta_theta_rad"] + reference.error_estimate["delta_theta_rad"])
    assert math.degrees(refined.error_estimate["delta_theta_rad"]) <= (
        statics.COARSE_ESTIMATE_FACTOR * 1e-3)
    # without the second solve the answer is off by hundreds of tolerances (0.64 deg with the
    # seam correction's narrower domain, within its estimate of 0.87; 2.8 deg before it,
    # outside its estimate of 0.80)
    monkeypatch.setattr(statics, "REFINEMENTS", 0)
    once = solve_equilibrium(scene, tolerance=1e-3)
    assert "note: the Delta theta error estimate" in once.message
    assert abs(once.delta_theta_rad - reference.delta_theta_rad) > (
        statics.COARSE_ESTIMATE_FACTOR * math.radians(1e-3))


@pytest.mark.parametrize("kind, g_pa, rel", [("surface_energy", 1000.0, 0.3),
                                             ("shear_modulus", 5000.0, 0.5)])
def test_the_driving_force_on_a_ramp_moves_the_slope_jumps_with_the_profile(kind, g_pa, rel):
    """The driving force -dE/dX moves the droplet by X relative to the profile, g~(x + X):
    the slope jumps go to x_j - X with it.  On the load bases they stayed at x_j, and the
    corrections' own motion was missing from dE/dX: on a ramp of L = 20 um the force was off
    by 22 % (30 % of 40 mN/m on 1 kPa, within its estimate of 40 %), 36 % (50 % of 5 kPa) and
    0.19 % (70 % of 2 kPa, 1.6x its estimate).  Oracle: the same central difference through
    the direct state evaluation (``state.evaluate`` with ``shift``: no load basis, the
    profile and its jumps moved by the substrate itself), both with GMRES to 1e-13 (at the
    modulus' own 1e-7 they differ by 1.2e-6 relative); and for the surface energy the force
    at tolerance 1e-7 within the two estimates."""
    from softdrop_cli.physics.statics import DRIVING_SHIFT, _energy_shifted, driving_force

    mean = 0.04 if kind == "surface_energy" else g_pa
    sc = StaticScene(50e-6, g_pa, 0.04, 1.0, 600 * math.pi * 1e-12, 0.064,
                     Gradient(kind, rel * mean, 20e-6, "linear"))
    keep = {}
    st = solve_equilibrium(sc, tolerance=1e-3 if kind == "shear_modulus" else 1e-5, keep=keep)
    assert st.status == "ok" and st.gradient_model_used == "full"
    problem = keep["problem"]
    tl, tr, x = st.theta_left_rad, st.theta_right_rad, DRIVING_SHIFT
    problem.solver_tol = 1e-13      # both paths' GMRES to the direct evaluation's residual
    problem.warm.clear()
    bases = [_energy_shifted(problem, problem.grid, tl, tr, s) for s in (x, -x)]
    direct = [problem.fields(tl, tr, problem.grid, shift=s).functional(problem.functional)
              for s in (x, -x)]
    f_bases, f_direct = (-(e[0] - e[1]) / (2.0 * x) for e in (bases, direct))
    assert f_bases == pytest.approx(f_direct, rel=1e-8)      # measured 0 and 9e-12
    if kind == "surface_energy":
        f, err = driving_force(sc, st, problem=problem)
        keep = {}
        tight = solve_equilibrium(sc, tolerance=1e-7, keep=keep)
        f_t, err_t = driving_force(sc, tight, problem=keep["problem"])
        assert abs(f - f_t) <= err + err_t
        assert err < 0.1 * abs(f)


@pytest.mark.slow
def test_the_driving_force_estimate_carries_the_angles_error_on_a_hard_ramp():
    """The force is evaluated at the state's angles, not at the exact equilibrium: its error
    holds what the angles' errors carry (``statics._force_angles_error``).  On a ramp whose
    corners sit ~4 um from the contact lines (49.5 % of 54.8 mN/m, 3.63 kPa, h = 74 um,
    k^2 = 0.47, L = 12.8 um) the force at tolerance 1e-3 was 4.15e-5 N/m off the tolerance-1e-6
    value, against a grids' estimate of 2.8e-5; with the angles' term 2.2e-4.  Oracle: the
    tolerance-1e-6 force, and the 1e-3 angles re-evaluated on its numerics (the share of the
    error the angles hold, 4.0e-6 N/m, below the term)."""
    from softdrop_cli.physics.statics import driving_force

    sc = StaticScene(74e-6, 3630.0, 0.0548, 0.47, 600 * math.pi * 1e-12, 0.064,
                     Gradient("surface_energy", 0.495 * 0.0548, 12.8e-6, "linear"))
    loose, tight = {}, {}
    s3 = solve_equilibrium(sc, tolerance=1e-3, keep=loose)
    s6 = solve_equilibrium(sc, tolerance=1e-6, keep=tight)
    f3, e3 = driving_force(sc, s3, problem=loose["problem"])
    f6, e6 = driving_force(sc, s6, problem=tight["problem"])
    assert abs(f3 - f6) <= e3 + e6
    mixed = dataclasses.replace(s6, theta_left_rad=s3.theta_left_rad,
                                theta_right_rad=s3.theta_right_rad)
    fm, _ = driving_force(sc, mixed, problem=tight["problem"])
    assert abs(fm - f6) > e6                   # the angles' share is real ...
    assert abs(fm - f6) <= e3                  # ... and inside the loose estimate


def test_the_note_names_the_corners_only_where_they_are_sampled():
    """A large Delta theta estimate on a linear ramp is put down to its slope jumps only where
    they are within five coarsest-grid spacings of a contact line (or in the modulus'
    expansion).  A random audit: -63.2 % of 54.2 mN/m, L = 70.3 um on 432 Pa, h = 210 um,
    R = 14.7 um, so the corners are 55 um (15 coarse spacings) from the lines; its estimate
    is 2.4e4 x the tolerance for another reason (docs/method.md 17), and the note said the
    corners.  On a ramp whose corner sits next to a line it still names them
    (``test_linear_ramp_estimate_far_above_the_tolerance_is_solved_again_or_named``)."""
    from softdrop_cli.physics.statics import solve_equilibrium

    scene = StaticScene(209.7e-6, 432.0, 0.0542, 0.37, 701e-12, 0.0484,
                        Gradient("surface_energy", -0.632 * 0.0542, 70.3e-6, "linear"))
    st = solve_equilibrium(scene, tolerance=1e-6)
    assert st.status == "ok"
    assert "note: the Delta theta error estimate" in st.message
    assert "slope jumps" not in st.message
    gap = abs(70.3e-6 - st.contact_half_width_m)
    assert gap > 5 * 4.0 * st.domain_width_m / st.grid_points      # the premise


def test_sampled_corners_with_an_estimate_ten_tolerances_high_are_solved_again(monkeypatch):
    """The threshold audit's ramp (docs/method.md 17): 0.84 % of 46.6 mN/m on 697 Pa,
    h = 35.7 um, k^2 = 1.66, L = 21.8 um with the contact lines at 32.2 um, 1.3 coarse
    spacings from the corners at tolerance 1e-5.  There the corners are sampled, not
    corrected, and the grid differences are erratic: measured 1.7999813 +- 9.3e-4 deg
    (93 x the tolerance, below COARSE_ESTIMATE_FACTOR) for a true error of 3.1e-6 deg.  Above
    CORNER_ESTIMATE_FACTOR x the tolerance such a state is solved again at a tenth of it:
    1.7999841 +- 1.6e-5 deg, 3.4e-7 from the tolerance-1e-7 solve."""
    from softdrop_cli.physics import statics

    ups = 0.0466321
    scene = StaticScene(35.6993e-6, 696.868, ups, 1.66297, 600 * math.pi * 1e-12, 0.064,
                        Gradient("surface_energy", 0.0083787 * ups, 21.7959e-6, "linear"))
    refined = solve_equilibrium(scene, tolerance=1e-5)
    reference = solve_equilibrium(scene, tolerance=1e-7)
    assert refined.status == reference.status == "ok"
    assert "solved again at tolerance 1e-06" in refined.message
    est = refined.error_estimate["delta_theta_rad"]
    assert math.degrees(abs(refined.delta_theta_rad - reference.delta_theta_rad)) < 2e-6
    assert abs(refined.delta_theta_rad - reference.delta_theta_rad) <= (
        est + reference.error_estimate["delta_theta_rad"])
    monkeypatch.setattr(statics, "CORNER_ESTIMATE_FACTOR", statics.COARSE_ESTIMATE_FACTOR)
    once = solve_equilibrium(scene, tolerance=1e-5)
    assert "solved again" not in once.message
    assert math.degrees(once.error_estimate["delta_theta_rad"]) > 30 * 1e-5


def test_a_coarsest_grid_that_samples_the_corners_does_not_set_the_order():
    """5 % of 5 kPa, linear ramp L = 25 um (R = 34.4 um), tolerance 1e-3: the coarsest grid
    samples the corners (three spacings from the lines) and the other two agree by accident:
    Delta theta 0.9585238, 0.9536707, 0.9536680 deg (ratio 1787, read as pre-asymptotic:
    3.4e-6 deg, plus the domain's 1.8e-5), against 0.9537286 at tolerance 1e-5, 6.1e-5 off.
    With ``coarsest_sampled`` the estimate is at least |d1| + |d2|/8 and bounds it.  The
    reference here is the tolerance-1e-4 solve (0.9537253 +- 5.5e-5, 3.3e-6 from the 1e-5
    one; 4 s instead of 9 s), its estimate subtracted from the bound."""
    scene = StaticScene(50e-6, 5000.0, 0.04, 1.0, 600 * math.pi * 1e-12, 0.064,
                        Gradient("shear_modulus", 0.05 * 5000.0, 25e-6, "linear"))
    loose = solve_equilibrium(scene, tolerance=1e-3)
    reference = solve_equilibrium(scene, tolerance=1e-4)
    assert loose.status == reference.status == "ok"
    gap = abs(loose.delta_theta_rad - reference.delta_theta_rad)
    assert math.degrees(gap) > 3e-5                    # the accident the rule is for
    assert gap <= loose.error_estimate["delta_theta_rad"] - reference.error_estimate["delta_theta_rad"]
