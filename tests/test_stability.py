"""The paper's functional can lose its minimum: a clear status, never an exception.

E_total [Edef] holds the asymmetry Delta theta only by the elastic and the solid-surface
energies (gamma L_drop and Pi depend on theta_l + theta_r alone), and the solid surface energy
curves *down* along the asymmetry. With a large tangential surface stiffness k^2 on a stiffer
layer the elastic part no longer outweighs it: at k^2 = 10 on 5 kPa the symmetric state is a
saddle (d2E/dDelta_theta2 = -2.6e-8 J/m per rad^2, converged to 4 digits from tolerance 1e-5 to
1e-7; the finite-element functional of tests/fe_reference.py gives it to 4 digits, slow test
below), at k^2 = 1 it is a minimum. The solver says "unstable" with the curvature, for
uniform and graded layers and both gradient models, instead of a saddle reported as "ok" or a
ValueError from the runaway of the asymmetry.
"""

from __future__ import annotations

import math

import pytest

from softdrop_cli.physics.params import Gradient, StaticScene
from softdrop_cli.physics.statics import evaluate_state, solve_equilibrium

AREA = 600 * math.pi * 1e-12


def scene(k2, g_pa=5e3, gradient=None):
    return StaticScene(50e-6, g_pa, 0.04, k2, AREA, 0.064, gradient)


def antisymmetric_second_difference(sc, theta, d=math.radians(1.0), tol=1e-5):
    """E(theta - d, theta + d) + E(theta + d, theta - d) - 2 E(theta, theta), J/m: direct
    state evaluations (no load basis, no minimiser)."""
    e = [evaluate_state(sc, theta - k * d, theta + k * d, tolerance=tol).energy_total_J_m
         for k in (-1, 0, 1)]
    return e[0] + e[2] - 2.0 * e[1]


def test_a_saddle_of_the_functional_is_reported_unstable():
    sc = scene(10.0)
    st = solve_equilibrium(sc, tolerance=1e-4)
    assert st.status == "unstable"
    assert "no stable equilibrium" in st.message and "J/m per rad^2" in st.message
    # the stationary symmetric state is reported (a saddle, not nothing)
    assert st.theta_left_rad == st.theta_right_rad
    # ... to its own error estimate: against the same solve at tolerance 1e-6 (measured
    # 90.874804 +- 1.5e-4 and 90.874932 +- 1.3e-6 deg; converged 90.8749323 at 1e-8)
    fine = solve_equilibrium(sc, tolerance=1e-6)
    assert fine.status == "unstable"
    assert abs(st.theta_left_rad - fine.theta_left_rad) <= (
        st.error_estimate["theta_left_rad"] + fine.error_estimate["theta_left_rad"])
    # the oracle: direct evaluations curve down along the asymmetry, by the amount the message
    # states (E'' along Delta theta = second difference / (2 d)^2)
    d = math.radians(1.0)
    d2 = antisymmetric_second_difference(sc, fine.theta_left_rad)
    assert d2 < 0
    stated = float(st.message.split("d2E/dDelta_theta2 = ")[1].split()[0])
    assert stated == pytest.approx(d2 / (2 * d) ** 2, rel=0.05)


def test_at_the_default_k2_the_same_layer_has_a_minimum():
    sc = scene(1.0)
    st = solve_equilibrium(sc, tolerance=1e-4)
    assert st.status == "ok"
    assert antisymmetric_second_difference(sc, st.theta_left_rad) > 0


@pytest.mark.parametrize("model", ["full", "first_order"])
def test_a_gradient_on_an_unstable_layer_is_unstable_not_an_exception(model):
    sc = scene(10.0, gradient=Gradient("shear_modulus", 0.3 * 5e3, 50e-6))
    st = solve_equilibrium(sc, tolerance=1e-3, gradient_model=model, model_error=False)
    assert st.status == "unstable", st.message
    assert "minimum" in st.message or "stable" in st.message


@pytest.mark.slow
def test_the_finite_element_functional_has_the_same_saddle():
    """tests/fe_reference.py (Taylor-Hood, an independent discretisation of the same
    functional): the same sign of the antisymmetric curvature at k^2 = 10 and k^2 = 1, and at
    k^2 = 10 the same size (measured on level 0: -3.1913e-11 J/m against our -3.1914e-11 for
    the +-1 deg second difference; level -1 differs from level 0 by 4e-3)."""
    from fe_reference import fe_state

    theta, d = math.radians(90.876), math.radians(1.0)
    for k2, sign in ((10.0, -1.0), (1.0, 1.0)):
        sc = scene(k2)
        e = [fe_state(sc, theta - k * d, theta + k * d, level=0).energy_total_J_m
             for k in (-1, 0, 1)]
        fe = e[0] + e[2] - 2.0 * e[1]
        ours = antisymmetric_second_difference(sc, theta)
        assert math.copysign(1.0, fe) == sign
        assert fe == pytest.approx(ours, rel=0.02)


@pytest.mark.slow
def test_a_near_rigid_layer_ends_with_a_clear_status():
    """G = 1 MPa, 30 % surface-energy gradient (~10 min at tolerance 1e-3 on a busy machine):
    the R model of the load-basis search fits a concave D(R) and pointed to a curve without a
    minimum in the asymmetry (a ValueError before). Now it ends ok (34.81 deg), or, should a
    search still reach such a curve, "failed" naming the minimiser: never "unstable" (the
    symmetric state is stable there) and never an exception."""
    sc = scene(1.0, g_pa=1e6, gradient=Gradient("surface_energy", 0.3 * 0.04, 50e-6))
    st = solve_equilibrium(sc, tolerance=1e-3)
    if st.status != "ok":
        assert st.status == "failed" and "the minimiser lost the minimum" in st.message


def test_no_speed_without_a_resting_state():
    """The moving droplet starts from the static equilibrium: where the functional has none,
    the velocity record says "unstable" (a result in sweeps, not a failure), not "failed"."""
    from softdrop_cli.physics.dynamics import droplet_velocity

    sc = scene(10.0, gradient=Gradient("shear_modulus", 0.3 * 5e3, 50e-6))
    res = droplet_velocity(sc, relaxation_time_s=0.03, exponent=2.0 / 3.0, tolerance=1e-3)
    assert res.status == "unstable", res.message
    assert "no static equilibrium to move from" in res.message and math.isnan(res.velocity_m_s)


def _capped_gmres(monkeypatch, module):
    """The full model's GMRES in ``module`` stopped after one product (a Krylov solve that
    stalls, as the modulus' does at -94 % of a linear ramp on a thick layer, below)."""
    from softdrop_cli.numerics import krylov

    def one_product(apply, b, x0=None, **kwargs):
        kwargs["max_iter"] = 1
        return krylov.gmres_batch(apply, b, x0, **kwargs)

    monkeypatch.setattr(module, "gmres_batch", one_product)


def test_a_stalled_krylov_solve_is_a_status_not_an_exception(monkeypatch):
    """Equilibrium and state evaluation say "not_converged", the speed "failed", each with
    the Krylov solver's message (it was a RuntimeError out of the API)."""
    from softdrop_cli.physics import full_tension
    from softdrop_cli.physics.dynamics import droplet_velocity

    graded = scene(1.0, 1e3, Gradient("surface_energy", 0.024, 50e-6))
    _capped_gmres(monkeypatch, full_tension)
    st = solve_equilibrium(graded, tolerance=1e-3, gradient_model="full")
    assert st.status == "not_converged"
    assert "GMRES for the graded surface tension did not converge" in st.message
    assert math.isnan(st.delta_theta_rad)
    ev = evaluate_state(graded, 1.4, 1.8, tolerance=1e-3, gradient_model="full")
    assert ev.status == "not_converged" and "GMRES" in ev.message
    v = droplet_velocity(graded, relaxation_time_s=0.03, exponent=2 / 3, tolerance=1e-3)
    assert v.status == "failed" and "GMRES" in v.message and math.isnan(v.velocity_m_s)
    # the uniform layer has no Krylov solve: untouched
    assert solve_equilibrium(scene(1.0, 1e3), tolerance=1e-3).status == "ok"


@pytest.mark.slow          # ~60 s
def test_a_stalling_modulus_solve_ends_with_a_clear_status():
    """Found by a random audit (seed 2612): -94.4 % of 6.1 kPa as a linear ramp of L = 262 um
    on h = 261 um, so that G is 0.056 of its mean over the half of the domain beyond L.  The
    modulus' GMRES stalls near a residual of 1e-6 (7e-7 after 400 products without restarts)
    against the 1e-7 the tolerance asks; the arctan profile of the same scene converges
    (-0.0787 deg in 112 s at tolerance 1e-4)."""
    sc = StaticScene(260.7e-6, 6094.0, 0.0314, 0.88, 2198e-12, 0.0453,
                     Gradient("shear_modulus", -0.944 * 6094.0, 262.3e-6, "linear"))
    st = solve_equilibrium(sc, tolerance=1e-3)
    assert st.status == "not_converged"
    assert "GMRES for the graded modulus did not converge" in st.message


def test_a_graded_search_without_a_minimum_on_a_saddle_layer_is_unstable():
    """Found by a random audit (seed 3141): -36.7 % of 63.7 mN/m (arctan, L = 10.9 um) on
    22.9 kPa, h = 13.3 um, k^2 = 2.54.  Its uniform layer is a saddle (d2E/dDelta_theta2 =
    -1.5e-10 J/m per rad^2 at tolerances 1e-3 ... 1e-6); the graded search in R ran out of
    load bases and said only "no convergence with 20 load bases".  Now the symmetric state's
    curvature is checked there too, as after a runaway of the asymmetry."""
    sc = StaticScene(13.3e-6, 22942.0, 0.0637, 2.54, 4010e-12, 0.0632,
                     Gradient("surface_energy", -0.367 * 0.0637, 10.9e-6, "arctan"))
    uniform = solve_equilibrium(StaticScene(13.3e-6, 22942.0, 0.0637, 2.54, 4010e-12, 0.0632),
                                tolerance=1e-6)
    assert uniform.status == "unstable"
    st = solve_equilibrium(sc, tolerance=1e-6)
    assert st.status == "unstable", st.message
    assert "curves down along the asymmetry" in st.message
    assert "search in R found no minimum" in st.message
