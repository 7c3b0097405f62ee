"""Graded substrates (docs/model.md 6, 7; oracles 3, 4, 9): the paper's claims on Delta theta.

Surface-energy gradient gamma_s(x) = mean + a (2/pi) arctan(x/L) on the paper's scene.
"""

import dataclasses
import math

import numpy as np
import pytest

from reference_solvers import graded_tension_full
from softdrop_cli.numerics.fft import real_fft
from softdrop_cli.physics.asymmetry import asymmetry_curve, threshold_gradient, with_amplitude
from softdrop_cli.physics.params import Gradient, StaticScene
from softdrop_cli.physics.profiles import profile_values
from softdrop_cli.physics.state import GradedTension, Grid, Nondim, evaluate
from softdrop_cli.physics.statics import solve_equilibrium

GAMMA_S = 0.04
SCENE = StaticScene(50e-6, 1000.0, GAMMA_S, 1.0, 600 * math.pi * 1e-12, 0.064,
                    Gradient("surface_energy", 0.0, 50e-6, "arctan"))
TOL = 1e-6          # angles to ~1e-5 deg, a few tenths of a second per equilibrium


def dtheta(rel, tol=TOL, scene=SCENE, **kw):
    st = solve_equilibrium(with_amplitude(scene, rel * GAMMA_S), tolerance=tol, **kw)
    assert st.status == "ok", st.message
    return st


def test_zero_amplitude_is_the_uniform_solution_exactly():
    """a = 0 skips the O(a) work: bitwise the uniform equilibrium, Delta theta = 0."""
    graded = dtheta(0.0)
    uniform = solve_equilibrium(dataclasses.replace(SCENE, gradient=None), tolerance=TOL)
    assert graded.theta_left_rad == uniform.theta_left_rad
    assert graded.energy_total_J_m == uniform.energy_total_J_m
    assert abs(graded.delta_theta_rad) <= graded.error_estimate["delta_theta_rad"]


def test_asymmetry_is_odd_in_the_amplitude():
    """Delta theta(-a) = -Delta theta(a): the mirror image of the scene."""
    plus, minus = dtheta(0.02), dtheta(-0.02)
    assert plus.delta_theta_rad > 0
    err = plus.error_estimate["delta_theta_rad"] + minus.error_estimate["delta_theta_rad"]
    assert abs(plus.delta_theta_rad + minus.delta_theta_rad) <= err
    assert plus.theta_left_rad == pytest.approx(minus.theta_right_rad, abs=err)


def test_asymmetry_is_linear_for_small_amplitude_with_a_converging_slope():
    """Delta theta / a tends to a constant as a -> 0: Delta theta is odd in a, so
    Delta theta / a = c1 + c3 a^2 and successive differences at a, 2a, 4a grow by 4; the slope is
    the same at two tolerances to within the error estimates."""
    rels = (0.0025, 0.005, 0.01)
    slopes = [dtheta(r).delta_theta_rad / r for r in rels]
    d1, d2 = slopes[1] - slopes[0], slopes[2] - slopes[1]
    assert abs(d2 / d1 - 4.0) < 0.1                       # cubic deviation from linearity
    assert abs(d1) < 1e-2 * abs(slopes[0])
    fine = dtheta(0.0025, tol=1e-7)
    coarse_st = dtheta(0.0025)
    assert abs(fine.delta_theta_rad - coarse_st.delta_theta_rad) <= 10 * coarse_st.error_estimate["delta_theta_rad"]


def test_first_order_fields_against_full_variable_tension_solution():
    """Oracle 4: the O(1) + O(a) surface displacement against an all-orders solution of the
    variable-tension problem by another method (plain Fourier-Galerkin fixed point, no kink
    treatment, no O(a) formulas); the difference falls like a^2."""
    h, g = SCENE.thickness_m, SCENE.shear_modulus_Pa
    nd = Nondim(GAMMA_S / (g * h), 1.0, SCENE.surface_tension_N_m / (g * h), SCENE.area_m2 / h**2)
    prof = lambda x: profile_values("arctan", x, 1.0)[0]
    th = (math.radians(95.0), math.radians(97.0))
    n, m = 2**14, 4 * round(2**14 * 0.66 / 80 / 4)
    diffs, amps = [], [0.01, 0.02, 0.04, 0.08]
    for a in [0.0] + amps:
        st = evaluate(nd, *th, Grid(n, m), real_fft, graded=GradedTension(a, prof))
        s, u_ref, w_ref = graded_tension_full(nd, *th, n * st.dx, 2**15, prof, a)
        k = int(5.0 / s[1])                               # compare the transforms on s h <= 5
        diffs.append(np.max(np.abs(w_ref[:k] - st.w_hat[:k])) + np.max(np.abs(u_ref[:k] - st.u_hat[:k])))
    assert diffs[0] < 1e-10                               # same uniform problem
    slope = np.polyfit(np.log(amps), np.log(diffs[1:]), 1)[0]
    assert abs(slope - 2.0) < 0.05, (slope, diffs)
    assert diffs[-1] < 1e-3 * np.max(np.abs(w_ref[:k]))


def test_threshold_reaches_the_target_and_reports_units():
    res = threshold_gradient(SCENE, 1.8, tolerance=TOL)
    assert res.status == "ok", res.message
    assert math.degrees(abs(res.delta_theta_at_threshold_rad)) == pytest.approx(1.8, abs=1e-5)
    assert res.threshold_relative_variation == pytest.approx(res.threshold_amplitude / GAMMA_S)
    assert res.threshold_max_slope == pytest.approx(2 * res.threshold_amplitude / (math.pi * 50e-6))
    assert 0 < res.error_estimate["threshold_amplitude"] < 1e-4 * res.threshold_amplitude
    # |Delta theta| below the threshold at every smaller sampled amplitude: the smallest crossing
    below = [abs(d) for a, d in res.samples if a < res.threshold_amplitude * (1 - 1e-6)]
    assert all(d < math.radians(1.8) for d in below)


def test_the_threshold_bracket_at_a_looser_tolerance_finds_the_same_amplitude(monkeypatch):
    """The full model's bracket is found at 100 x the tolerance where an equilibrium's side
    of the threshold is certain there (|Delta theta| - 1.8 deg above twice its estimate):
    only the regula falsi runs at the requested tolerance.  Oracle: the search with every
    equilibrium at the requested tolerance; the two amplitudes agree within their estimates,
    and the bracket's equilibria did run at 1e-4.  (Measured on a soft stiffness layer, 63 %
    of 295 Pa at tolerance 1e-6: 97 s instead of 149 s, the amplitudes 8e-9 Pa apart against
    an estimate of 6.3e-6 Pa.)"""
    from softdrop_cli.physics import asymmetry, statics

    tolerances = []
    solve = statics.solve_equilibrium

    def spy(scene, **kw):
        tolerances.append(kw["tolerance"])
        return solve(scene, **kw)

    monkeypatch.setattr(asymmetry, "solve_equilibrium", spy)
    two = threshold_gradient(SCENE, 1.8, tolerance=TOL)
    assert TOL * asymmetry.MARCHING_FACTOR in tolerances and TOL in tolerances
    monkeypatch.setattr(asymmetry, "MARCHING_FACTOR", 1.0)
    one = threshold_gradient(SCENE, 1.8, tolerance=TOL)
    assert two.status == one.status == "ok"
    assert abs(two.threshold_amplitude - one.threshold_amplitude) <= (
        two.error_estimate["threshold_amplitude"] + one.error_estimate["threshold_amplitude"])
    assert "not monotone" not in two.message


def test_no_threshold_in_range_is_a_status_not_a_nan():
    """A gradient spread over L = 50 mm >> R varies by 4e-4 of a across the droplet: even
    |a| -> mean stays below 1.8 deg."""
    wide = dataclasses.replace(SCENE, gradient=dataclasses.replace(SCENE.gradient, length_m=5e-2))
    res = threshold_gradient(wide, 1.8, tolerance=1e-4)
    assert res.status == "no_threshold_in_range", res.message
    assert "largest admissible" in res.message
    assert math.isnan(res.threshold_amplitude)


def test_linear_ramp_estimate_far_above_the_tolerance_is_solved_again_or_named(monkeypatch):
    """The linear ramp clip(x/L, -1, 1) has slope jumps at x = +-L.  The full model corrects
    them (``profile_kinks``, tests/test_profile_kinks.py), but not on a grid too coarse to
    separate them from a contact line: at 30 % of 40 mN/m, L = 20 um (0.17 h from the line),
    the coarsest grid of tolerance 1e-5 samples them and the Delta theta estimate is 0.047 deg
    (a tanh profile: ~1e-4 deg; tolerance 1e-6: 3.6e-5 deg), 4.7e3 x the tolerance.  So the
    equilibrium is solved again at 1e-6 (the message says so) and agrees with the tolerance-1e-6
    solve.  Without the second solve the message names the ramp, and the large estimate still
    bounds the change."""
    from softdrop_cli.physics import statics

    scene = dataclasses.replace(SCENE, gradient=Gradient("surface_energy", 0.3 * GAMMA_S,
                                                         20e-6, "linear"))
    coarse = solve_equilibrium(scene, tolerance=1e-5)
    fine = solve_equilibrium(scene, tolerance=1e-6)
    assert coarse.status == fine.status == "ok"
    assert "solved again at tolerance 1e-06" in coarse.message
    assert abs(coarse.delta_theta_rad - fine.delta_theta_rad) <= (
        coarse.error_estimate["delta_theta_rad"] + fine.error_estimate["delta_theta_rad"])
    assert math.degrees(coarse.error_estimate["delta_theta_rad"]) < 1e-4
    smooth = solve_equilibrium(dataclasses.replace(
        scene, gradient=dataclasses.replace(scene.gradient, profile="tanh")), tolerance=1e-5)
    assert "note:" not in smooth.message and "solved again" not in smooth.message
    monkeypatch.setattr(statics, "REFINEMENTS", 0)
    once = solve_equilibrium(scene, tolerance=1e-5)
    assert "linear profile's slope jumps" in once.message
    assert abs(once.delta_theta_rad - fine.delta_theta_rad) <= once.error_estimate[
        "delta_theta_rad"]


def _peaked_asymmetry(monkeypatch, peak_deg):
    """The threshold search on a stand-in solver whose asymmetry rises and falls with a,
    Delta theta(rho) = 16 peak rho^2 (1 - rho)^2 (rho = a / mean; maximum ``peak_deg`` at
    rho = 1/2), as the full modulus model's does: the linear guess from 1 % lands beyond the
    range, where Delta theta is small again."""
    from softdrop_cli.physics import asymmetry
    from softdrop_cli.physics.statics import StaticState

    def fake(scene, **kw):
        rho = scene.gradient.amplitude / GAMMA_S
        dth = math.radians(16.0 * peak_deg * rho * rho * (1.0 - rho) ** 2)
        nan = math.nan
        return StaticState(1.5, 1.5 + dth, 30e-6, nan, nan, nan, nan, nan, nan, nan, nan,
                           {"delta_theta_rad": 1e-12}, gradient_model_used="full")

    monkeypatch.setattr(asymmetry, "solve_equilibrium", fake)
    return threshold_gradient(with_amplitude(SCENE, 0.001), 1.8, tolerance=1e-6)


def test_threshold_below_a_peak_the_linear_guess_jumps_over(monkeypatch):
    """A peak of 2.5 deg at 50 %, 0.09 deg at 95 %: the search looks half-way before saying
    there is no threshold, and finds the crossing rho (1 - rho) = sqrt(1.8/40) exactly."""
    res = _peaked_asymmetry(monkeypatch, 2.5)
    assert res.status == "ok", res.message
    want = 0.5 * (1.0 - math.sqrt(1.0 - 4.0 * math.sqrt(1.8 / 40.0)))
    assert res.threshold_relative_variation == pytest.approx(want, rel=1e-6)


def test_no_threshold_under_a_low_peak_names_the_samples(monkeypatch):
    res = _peaked_asymmetry(monkeypatch, 1.5)
    assert res.status == "no_threshold_in_range", res.message
    assert "largest admissible" in res.message and "deg at a = " in res.message.split(")")[-1]


@pytest.mark.parametrize("kw", [
    {"amplitude_rel": 0.95},                              # close to the positivity limit
    {"length_m": 1e-6}, {"length_m": 5e-3},               # L << R, h and L >> R, h
    {"thickness_m": 1e-6},                                # thin layer
    pytest.param({"thickness_m": 1e-2}, marks=pytest.mark.slow),   # thick layer: ~90 s
])
def test_hard_cases_finite_with_error_estimates(kw):
    kw = dict(kw)
    rel = kw.pop("amplitude_rel", 0.05)
    grad = dataclasses.replace(SCENE.gradient, amplitude=rel * GAMMA_S, **{k: v for k, v in kw.items() if k == "length_m"})
    scene = dataclasses.replace(SCENE, gradient=grad, **{k: v for k, v in kw.items() if k != "length_m"})
    st = solve_equilibrium(scene, tolerance=1e-4)
    if st.status == "failed":
        assert "grid points" in st.message
        return
    assert st.status == "ok", st.message
    assert math.isfinite(st.delta_theta_rad)
    assert all(math.isfinite(v) for v in st.error_estimate.values())


def test_inadmissible_amplitude_gives_clear_status():
    st = solve_equilibrium(with_amplitude(SCENE, 1.0 * GAMMA_S))
    assert st.status == "failed" and "|a| < mean" in st.message


STIFF = dataclasses.replace(SCENE, gradient=Gradient("shear_modulus", 0.0, 50e-6))


def stiff(rel, tol=1e-4, model="first_order"):
    st = solve_equilibrium(with_amplitude(STIFF, rel * SCENE.shear_modulus_Pa), tolerance=tol,
                           gradient_model=model, model_error=False)
    assert st.status == "ok", st.message
    return st


def test_stiffness_gradient_asymmetry_is_odd_linear_and_zero_at_zero():
    """The stiffness gradient's O(a) eigenstress solution (the paper's expansion) inside the
    equilibrium: a = 0 is the uniform solution, Delta theta is odd in a and linear for small a
    (cubic correction)."""
    zero = stiff(0.0)
    uniform = solve_equilibrium(dataclasses.replace(SCENE, gradient=None), tolerance=1e-4)
    assert zero.theta_left_rad == uniform.theta_left_rad
    plus, minus, double = stiff(0.05), stiff(-0.05), stiff(0.1)
    err = plus.error_estimate["delta_theta_rad"] + minus.error_estimate["delta_theta_rad"]
    assert plus.delta_theta_rad > 0 and abs(plus.delta_theta_rad + minus.delta_theta_rad) <= err
    assert double.delta_theta_rad / plus.delta_theta_rad == pytest.approx(2.0, rel=2e-3)


def test_stiffness_threshold_out_of_reach_at_one_kpa():
    """The paper's expansion: ~1 deg of asymmetry per 100 % variation at 1 kPa, so 1.8 deg is
    not reached for |a| < G."""
    res = threshold_gradient(with_amplitude(STIFF, 100.0), 1.8, tolerance=1e-4,
                             gradient_model="first_order")
    assert res.status == "no_threshold_in_range", res.message


def test_asymmetry_curve_warm_starts_agree_with_cold_solves():
    pts = asymmetry_curve(SCENE, [0.0, 0.01, 0.02], tolerance=TOL)
    cold = dtheta(0.02)
    assert pts[0].delta_theta_rad == 0.0 or abs(pts[0].delta_theta_rad) < pts[0].delta_theta_error_rad
    assert pts[2].delta_theta_rad == pytest.approx(cold.delta_theta_rad,
                                                   abs=pts[2].delta_theta_error_rad + cold.error_estimate["delta_theta_rad"])


@pytest.fixture(scope="module")
def reference_2_percent():
    """At 2 % and tolerance 1e-8 (its own error ~1e-8 deg, more than 10x below the
    tolerance-1e-6 solve's true error of 3e-7 deg since the fourth-order kinks)."""
    return dtheta(0.02, tol=1e-8, angle_tolerance_rad=math.radians(1e-10))


@pytest.mark.parametrize("tol", [1e-4, pytest.param(1e-6, marks=pytest.mark.slow)])
def test_delta_theta_error_estimate_within_factor_ten(tol, reference_2_percent):
    """The Delta theta error estimate (Richardson over three grids + a twice-wider domain)
    against a tolerance-1e-8 reference: within a factor 10 of the true error."""
    ref = reference_2_percent
    st = dtheta(0.02, tol=tol)
    true = abs(st.delta_theta_rad - ref.delta_theta_rad)
    est = st.error_estimate["delta_theta_rad"]
    assert true > 10 * ref.error_estimate["delta_theta_rad"]
    assert true / 10 <= est <= 10 * true, (true, est)


@pytest.mark.parametrize("case", [
    pytest.param({"amplitude": 950.0}, id="a=0.95G"),
    pytest.param({"length_m": 5e-2}, id="L=50mm"),
    pytest.param({"thickness_m": 1e-6}, id="h=1um"),
    pytest.param({"length_m": 1e-6}, id="L=1um", marks=pytest.mark.slow),      # 26 s
])
def test_stiffness_hard_cases_finite_with_error_estimates(case):
    """Stiffness gradient near the positivity limit, very sharp and very wide profiles, a thin
    layer: finite Delta theta with a finite error estimate.  (h = 10 mm needs 131072 points
    and ~500 s at tolerance 1e-3: not in the suite.)"""
    grad = Gradient("shear_modulus", case.get("amplitude", 50.0), case.get("length_m", 50e-6))
    scene = dataclasses.replace(STIFF, gradient=grad, thickness_m=case.get("thickness_m", 50e-6))
    st = solve_equilibrium(scene, tolerance=1e-3)
    assert st.status == "ok", st.message
    assert math.isfinite(st.delta_theta_rad)
    assert 0 < st.error_estimate["delta_theta_rad"] < 0.1 * max(abs(st.delta_theta_rad), 1e-6)
