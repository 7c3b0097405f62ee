"""The full model against an independent finite-element solution of the same problem.

``fe_reference`` (Taylor-Hood P2/P1 on a mesh graded toward the contact points, scikit-fem,
sharing nothing with softdrop but the scene record) solves the same variable-coefficient
equations, boundary conditions (Upsilon(x) d_xx w as the paper writes it) and energy functional
[Edef].  Its converged values (levels -1, 0, 1; errors from the level differences, order ~3.3)
are in its docstring; the cheap cross-checks here solve it again at level -1/0 and ask that the
full model agree within the two error estimates.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent))

import fe_reference as fr  # noqa: E402
from softdrop_cli.physics.statics import driving_force, solve_equilibrium  # noqa: E402

# converged FE values (fe_reference docstring, domain R + 30 h), deg: (Delta theta, error)
FE_CONVERGED = {
    ("surface_energy", 0.2): (19.225567, 6e-5),
    ("surface_energy", 0.4): (37.920977, 6e-5),
    ("surface_energy", 0.6): (55.664424, 3e-5),
    ("shear_modulus", 0.3): (0.693019, 5e-5),
    ("shear_modulus", 0.5): (0.974021, 1.4e-5),
    ("shear_modulus", 0.7): (0.949170, 9e-5),
    ("shear_modulus", 0.95): (0.157920, 3e-5),
}


def _scene(prop, rel):
    return fr.paper_scene("surface_energy" if prop == "surface_energy" else "stiffness", rel)


@pytest.mark.slow           # ~27 s; test_fe_reference checks the FE's 60 % value by default
def test_full_model_matches_a_fresh_finite_element_solution_at_60_percent_surface_energy():
    """Solved here: FE at levels -1 and 0 (error bar = their difference, which overstates the
    level-0 error ~10x) against the full model at tolerance 1e-6."""
    scene = _scene("surface_energy", 0.6)
    coarse, fine = (fr.fe_equilibrium(scene, level=lv) for lv in (-1, 0))
    fe_err = abs(fine.delta_theta_rad - coarse.delta_theta_rad)
    full = solve_equilibrium(scene, tolerance=1e-6, gradient_model="full")
    assert full.status == "ok", full.message
    assert abs(full.delta_theta_rad - fine.delta_theta_rad) <= (
        fe_err + full.error_estimate["delta_theta_rad"])
    # and the first-order expansion is far outside that: the paper's model is off by ~1 deg
    first = solve_equilibrium(scene, tolerance=1e-6, gradient_model="first_order",
                              model_error=False)
    assert abs(first.delta_theta_rad - fine.delta_theta_rad) > 100 * fe_err


@pytest.mark.parametrize("prop, rel, tol", [
    ("surface_energy", 0.2, 1e-6),
    ("surface_energy", 0.6, 1e-7),
    ("shear_modulus", 0.5, 1e-3),
    pytest.param("shear_modulus", 0.3, 1e-4, marks=pytest.mark.slow),
    pytest.param("shear_modulus", 0.7, 1e-4, marks=pytest.mark.slow),
    pytest.param("shear_modulus", 0.95, 1e-4, marks=pytest.mark.slow),
    pytest.param("surface_energy", 0.4, 1e-6, marks=pytest.mark.slow),
])
def test_full_model_against_converged_finite_elements(prop, rel, tol):
    """The full model's Delta theta against the converged FE values (both gradients, up to
    95 % of the mean): within the FE error bar plus the full model's own estimate."""
    ref, ref_err = FE_CONVERGED[(prop, rel)]
    full = solve_equilibrium(_scene(prop, rel), tolerance=tol, gradient_model="full")
    assert full.status == "ok", full.message
    got = math.degrees(full.delta_theta_rad)
    est = math.degrees(full.error_estimate["delta_theta_rad"])
    assert abs(got - ref) <= ref_err + est, (got, ref, ref_err, est)


def test_full_model_against_finite_elements_where_the_minimum_is_steep_in_r():
    """Surface energy on a stiffer layer (10 kPa, gamma_s = 20 mN/m, 40 %): the asymmetry
    moves fast along the curve of minima (d Delta*/d ln R = -5.9 rad), so the minimiser's
    error in R shows in Delta theta.  Against the converged FE value (fe_reference docstring,
    fourth-order differences in R) within the FE error bar plus the full model's estimate.
    (The quadratic stencil in R of before gave 19.09460 deg, 1.4e-3 deg off, its estimate
    2e-6; the FE with second-order differences in R 19.09322.)"""
    ref, ref_err = 19.093095, 1.7e-5
    from softdrop_cli.physics.params import Gradient, StaticScene
    scene = StaticScene(50e-6, 10000.0, 0.02, 1.0, 600 * math.pi * 1e-12, 0.064,
                        Gradient("surface_energy", 0.008, 50e-6))
    full = solve_equilibrium(scene, tolerance=1e-5, gradient_model="full")
    assert full.status == "ok", full.message
    got = math.degrees(full.delta_theta_rad)
    est = math.degrees(full.error_estimate["delta_theta_rad"])
    assert abs(got - ref) <= ref_err + est, (got, ref, ref_err, est)


@pytest.mark.parametrize("kind", ["stiffness_tanh", "surface_energy_small_drop"])
def test_full_model_against_finite_elements_off_the_papers_axes(kind):
    """Other means, signs, profiles, thicknesses and droplet sizes than the paper's: a
    stiffness gradient of -40 % on 2 kPa with a tanh profile (L = 30 um) on a 30 um layer, and
    a surface-energy gradient of 50 % of 60 mN/m on 500 Pa under a droplet of half the area.
    Against the FE values (fe_reference docstring, levels -1..1) within the FE error bar plus
    the full model's own estimate."""
    from softdrop_cli.physics.params import Gradient, StaticScene
    if kind == "stiffness_tanh":
        scene = StaticScene(30e-6, 2000.0, 0.04, 1.0, 600 * math.pi * 1e-12, 0.064,
                            Gradient("shear_modulus", -800.0, 30e-6, "tanh"))
        ref, ref_err, tol = -0.859909, 4.4e-5, 1e-4
    else:
        scene = StaticScene(50e-6, 500.0, 0.06, 1.0, 300 * math.pi * 1e-12, 0.064,
                            Gradient("surface_energy", 0.030, 50e-6))
        ref, ref_err, tol = 61.531803, 1e-4, 1e-6
    full = solve_equilibrium(scene, tolerance=tol)
    assert full.status == "ok", full.message
    assert full.gradient_model_used == "full"
    got = math.degrees(full.delta_theta_rad)
    est = math.degrees(full.error_estimate["delta_theta_rad"])
    assert abs(got - ref) <= ref_err + est, (got, ref, ref_err, est)


@pytest.mark.slow           # ~30 s: three FE solves and a stiffness equilibrium at 1e-5
def test_a_soft_tensioned_layer_needs_the_wider_finite_element_margin():
    """A threshold state from a random audit (63 % of 295 Pa, 46.7 mN/m, h = 23 um, k^2 = 2.1,
    tanh L = 14 um: the surface tension is 18.5 G h on the soft side, the fields decay over
    ~9 h).  FE levels -1 and 0 with the reference's decay-length margin (166 h) agree with
    the full model within their difference plus its estimate (measured: -1.7992168,
    -1.7999471; the full model -1.8000000 at 1e-5 and 1e-6); the old fixed margin of 30 h
    puts FE level 0 at -1.80340, 4.7x that bar away (3.4e-3 deg against 7.3e-4)."""
    from softdrop_cli.physics.params import Gradient, StaticScene

    scene = StaticScene(2.3222411498519743e-05, 295.12420936069327, 0.04667672499209283,
                        2.1016281134503623, 3.759415301002758e-09, 0.07096695737744632,
                        Gradient("shear_modulus", 186.44626653214112, 1.3656016850547028e-05,
                                 "tanh"))
    assert fr._Nd.of(scene).domain_c > 150.0
    start = (math.radians(94.4411), math.radians(92.6411))
    coarse, fine = (fr.fe_equilibrium(scene, level=lv, start=start) for lv in (-1, 0))
    bar = abs(fine.delta_theta_rad - coarse.delta_theta_rad)
    full = solve_equilibrium(scene, tolerance=1e-5)
    assert full.status == "ok", full.message
    gap = abs(full.delta_theta_rad - fine.delta_theta_rad)
    assert gap <= bar + full.error_estimate["delta_theta_rad"]
    narrow = fr.fe_equilibrium(scene, level=0, spec=fr.MeshSpec(domain_c=30.0), start=start)
    assert abs(full.delta_theta_rad - narrow.delta_theta_rad) > 3.0 * (
        bar + full.error_estimate["delta_theta_rad"])


@pytest.mark.slow           # ~25 s: three FE solves and two equilibria
def test_a_linear_ramp_against_finite_elements_with_vertices_at_its_corners():
    """A random-audit ramp: -84.5 % of 40.2 mN/m, linear L = 86 um, on 110 Pa, h = 11.5 um,
    k^2 = 0.30 (theta_l 125 deg, theta_r 63 deg).  The reference puts element edges on the
    ramp's corners x = +-L (``_Nd.corners``); without them its Gauss rules straddled the
    slope jump of Upsilon and Delta theta went -61.39248, -61.39186, -61.38033, -61.38407
    at levels -1 .. 2, 0.01 deg off.  With them: -61.3707112, -61.3700640, -61.3700093
    (order 3.6), and the full model -61.3700040 +- 1.1e-7 at tolerance 1e-8 (solved again at
    1e-9), -61.3700225 +- 3.8e-3 at 1e-6.  Asserted: FE levels -1 and 0 against the full
    model at tolerance 1e-7 within the FE levels' difference plus its estimate."""
    from softdrop_cli.physics.params import Gradient, StaticScene

    scene = StaticScene(1.1493694669232853e-05, 109.60900524590889, 0.04023130182685631,
                        0.29544362296097215, 1.379965655170089e-09, 0.051342837349166136,
                        Gradient("surface_energy", -0.8450615172635136 * 0.04023130182685631,
                                 8.58715364520645e-05, "linear"))
    nd = fr._Nd.of(scene)
    assert nd.corners(100.0) == (nd.length,)
    start = (math.radians(124.7664), math.radians(63.3964))
    coarse, fine = (fr.fe_equilibrium(scene, level=lv, start=start) for lv in (-1, 0))
    bar = abs(fine.delta_theta_rad - coarse.delta_theta_rad)
    full = solve_equilibrium(scene, tolerance=1e-7)
    assert full.status == "ok", full.message
    assert abs(full.delta_theta_rad - fine.delta_theta_rad) <= (
        bar + full.error_estimate["delta_theta_rad"])


@pytest.mark.parametrize("kind, rel, tol", [
    ("surface_energy", 0.6, 1e-6),
    pytest.param("stiffness", 0.5, 1e-4, marks=pytest.mark.slow),      # ~60 s
])
def test_driving_force_against_finite_elements(kind, rel, tol):
    """The static driving force -dE_total/dX [N/m] at the full model's equilibrium angles (the
    force the velocity's balance starts from, ``statics.driving_force``) against the FE's
    central difference over X = +-1e-3 h at the same angles (``fe_reference.fe_driving_force``:
    the profile moves, the mesh does not), levels -1, 0, 1 and Richardson's extrapolation.
    Measured (eleventh session): 60 % of 40 mN/m, FE 1.5441049, 1.5443026, 1.5443179,
    1.5443190e-3 at levels -1 ... 2 (order 3.7) against softdrop's 1.5443201e-3 +- 1.3e-8 N/m;
    50 % of 5 kPa, FE 8.5470205, 8.5466210, 8.5465779e-4 (order 3.2, -> 8.546573e-4) against
    8.5465718e-4 +- 6.5e-10 (tolerance 1e-5)."""
    scene = fr.paper_scene(kind, rel)
    keep: dict = {}
    state = solve_equilibrium(scene, tolerance=tol, gradient_model="full", keep=keep)
    assert state.status == "ok", state.message
    force, force_err = driving_force(scene, state, tolerance=tol, problem=keep["problem"])
    fe = [fr.fe_driving_force(scene, state.theta_left_rad, state.theta_right_rad, level)
          for level in (-1, 0, 1)]
    order, fe_err, fe_value = fr._richardson(fe, 2.0)
    assert order > 2.5                        # the FE converges at its order (3.2-3.7 seen)
    assert abs(force - fe_value) <= force_err + fe_err
    # a check that can fail: the bars resolve the force to 1e-4 of itself (9e-6 and 2.9e-5
    # measured; the first-order model's force is 15 % and 6 % off here: 1.3109e-3, 8.0098e-4)
    assert force_err + fe_err < 1e-4 * abs(force)
