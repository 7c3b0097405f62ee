"""Statics of a uniform layer (docs/model.md 2, 7; oracles 3, 5): geometry, symmetry, rigid limit,
unit neutrality, honest error estimates, failure statuses and hard parameter cases."""

import dataclasses
import math

import numpy as np
import pytest
from scipy.optimize import minimize_scalar

from softdrop_cli.physics import reference
from softdrop_cli.physics.geometry import droplet_arc
from softdrop_cli.physics.params import StaticScene
from softdrop_cli.physics.statics import evaluate_state, solve_equilibrium

PAPER = StaticScene(thickness_m=50e-6, shear_modulus_Pa=1000.0, surface_energy_N_m=0.04,
                    surface_stiffness_k2=1.0, area_m2=600 * math.pi * 1e-12, surface_tension_N_m=0.064)


# --- geometry (docs/model.md 2) ---------------------------------------------------------------

def test_half_disc_numbers_of_model_md():
    arc = droplet_arc(math.pi / 2, math.pi / 2, PAPER.area_m2, PAPER.surface_tension_N_m)
    ref = reference.symmetric_droplet_90deg(PAPER.area_m2)
    assert arc.half_width == pytest.approx(34.641e-6, abs=1e-9) == pytest.approx(ref["half_width"])
    assert arc.arc_length == pytest.approx(108.83e-6, abs=1e-8)
    assert arc.pressure == pytest.approx(1847.5, abs=0.1)


@pytest.mark.parametrize("tl,tr", [(0.3, 2.9), (1.2, 1.9), (2.5, 0.4)])
def test_vertical_force_balance(tl, tr):
    arc = droplet_arc(tl, tr, PAPER.area_m2, PAPER.surface_tension_N_m)
    assert 2 * arc.half_width * arc.pressure == pytest.approx(
        PAPER.surface_tension_N_m * (math.sin(tl) + math.sin(tr)), rel=1e-14)


def test_rigid_liquid_energy_minimum_is_half_disc():
    """Minimising gamma L_drop alone at fixed area gives Theta = pi."""
    res = minimize_scalar(lambda t: droplet_arc(t / 2, t / 2, 1.0, 1.0).arc_length,
                          bounds=(2.0, 4.0), method="bounded", options={"xatol": 1e-10})
    assert res.x == pytest.approx(math.pi, abs=1e-7)


# --- equilibrium ------------------------------------------------------------------------

@pytest.fixture(scope="module")
def converged():
    """Converged reference on the paper's scene (tolerance 1e-11: 98304 points, ~3 s)."""
    return solve_equilibrium(PAPER, tolerance=1e-11)


@pytest.mark.parametrize("tol", [1e-6, 1e-8])
def test_error_estimates_within_factor_ten_of_true_error(converged, tol):
    st = solve_equilibrium(PAPER, tolerance=tol)
    assert st.status == "ok"
    for key, attr in [("theta_left_rad", "theta_left_rad"), ("energy_total_J_m", "energy_total_J_m"),
                      ("energy_solid_surface_J_m", "energy_solid_surface_J_m"),
                      ("ridge_height_left_m", "ridge_height_left_m"),
                      ("contact_half_width_m", "contact_half_width_m")]:
        true = abs(getattr(st, attr) - getattr(converged, attr))
        est = st.error_estimate[key]
        ref_err = converged.error_estimate[key]
        assert true > 10 * ref_err, "reference not converged enough to judge"
        assert true / 10 <= est <= 10 * true, (key, true, est)


def test_default_tolerance_gives_angles_to_1e_6_degree(converged):
    st = solve_equilibrium(PAPER)
    assert abs(math.degrees(st.theta_left_rad - converged.theta_left_rad)) < 1e-6
    assert math.degrees(st.error_estimate["theta_left_rad"]) < 1e-6


def test_uniform_layer_is_symmetric(converged):
    """theta_l = theta_r for a uniform substrate, within the stated error."""
    st = solve_equilibrium(PAPER)
    assert abs(st.delta_theta_rad) <= st.error_estimate["delta_theta_rad"]
    assert abs(math.degrees(st.delta_theta_rad)) < 1e-7
    assert st.ridge_height_left_m == pytest.approx(st.ridge_height_right_m, rel=1e-6)
    x, u, w = st.surface_profile()
    assert x.size == st.grid_points
    np.testing.assert_allclose(w, w[::-1][np.r_[-1, 0:x.size - 1]], atol=1e-6 * w.max())


def test_energy_parts_add_up_and_volume_equals_boundary():
    st = evaluate_state(PAPER, 1.6, 1.75)
    assert st.energy_total_J_m == pytest.approx(
        st.energy_elastic_J_m + st.energy_solid_surface_J_m + st.energy_liquid_J_m, rel=1e-15)
    assert st.energy_elastic_volume_J_m == pytest.approx(st.energy_elastic_J_m, rel=1e-12)
    # docs/model.md 7: E_total ~ 7.6e-6 J/m on the paper's defaults
    assert st.energy_total_J_m == pytest.approx(7.6e-6, rel=0.02)


def test_rigid_limit():
    """Oracle 3: G -> infinity: theta -> 90 deg and the deformation energy -> 0 (monotonically
    over 32-128 kPa; the approach is from below, |theta - 90| ~ G^-0.7)."""
    dev, deformation = [], []
    for g in (32e3, 64e3, 128e3):
        st = solve_equilibrium(dataclasses.replace(PAPER, shear_modulus_Pa=g), tolerance=1e-4)
        assert st.status == "ok"
        dev.append(abs(math.degrees(st.theta_left_rad) - 90.0))
        deformation.append(st.energy_elastic_J_m + st.energy_solid_surface_J_m)
    assert dev[0] > dev[1] > dev[2] and dev[2] < 0.02
    assert deformation[0] > deformation[1] > deformation[2]
    assert deformation[2] / deformation[0] < 0.4


def test_unit_neutrality():
    """Oracle 5: lengths x lam, stresses x mu (so line tensions x mu lam): same angles, energies
    per length x mu lam^2, lengths x lam, pressure x mu."""
    lam, mu = 3.7, 0.29
    scaled = StaticScene(PAPER.thickness_m * lam, PAPER.shear_modulus_Pa * mu,
                         PAPER.surface_energy_N_m * mu * lam, PAPER.surface_stiffness_k2,
                         PAPER.area_m2 * lam**2, PAPER.surface_tension_N_m * mu * lam)
    a, b = evaluate_state(PAPER, 1.6, 1.8), evaluate_state(scaled, 1.6, 1.8)
    assert b.energy_total_J_m == pytest.approx(a.energy_total_J_m * mu * lam**2, rel=1e-12)
    assert b.energy_solid_surface_J_m == pytest.approx(a.energy_solid_surface_J_m * mu * lam**2, rel=1e-11)
    assert b.ridge_height_right_m == pytest.approx(a.ridge_height_right_m * lam, rel=1e-11)
    assert b.pressure_Pa == pytest.approx(a.pressure_Pa * mu, rel=1e-12)
    ea, eb = solve_equilibrium(PAPER, tolerance=1e-6), solve_equilibrium(scaled, tolerance=1e-6)
    # round-off in the nondimensional groups (1e-16) passes through finite-difference gradients
    # and the minimiser's stopping rule (last step < 1e-6 deg / 4): equal to that accuracy
    assert eb.theta_left_rad == pytest.approx(ea.theta_left_rad, abs=math.radians(1e-6))


# --- failures and hard cases ------------------------------------------------------------

@pytest.mark.parametrize("field", ["thickness_m", "shear_modulus_Pa", "surface_energy_N_m", "area_m2"])
@pytest.mark.parametrize("bad", [float("nan"), float("inf"), -1.0, 0.0])
def test_bad_parameters_give_failed_status_not_a_hang(field, bad):
    st = solve_equilibrium(dataclasses.replace(PAPER, **{field: bad}))
    assert st.status == "failed" and field in st.message
    assert math.isnan(st.energy_total_J_m)


@pytest.mark.parametrize("angle", [float("nan"), 0.0, math.pi, -0.1])
def test_bad_angles_give_failed_status(angle):
    st = evaluate_state(PAPER, angle, 1.5)
    assert st.status == "failed" and "theta_left_rad" in st.message


@pytest.mark.parametrize("h", [1e-6, 50e-6, 1e-2])
@pytest.mark.parametrize("g", [10.0, 1e3, 1e6])
def test_hard_cases_finite_or_clear_status(h, g):
    """h from 1 um to 10 mm, G from 10 Pa to 1 MPa: finite energies with finite error estimates
    below the energies, or a 'failed' status that says why (grid too large)."""
    st = evaluate_state(dataclasses.replace(PAPER, thickness_m=h, shear_modulus_Pa=g),
                        math.pi / 2, math.pi / 2, tolerance=1e-3)
    if st.status == "failed":
        assert "grid points" in st.message and "tolerance" in st.message
        assert h == 1e-2 and g == 1e6          # only the 20 nm elastocapillary length on 10 mm
        return
    assert st.status == "ok"
    values = [st.energy_total_J_m, st.energy_elastic_J_m, st.energy_solid_surface_J_m,
              st.ridge_height_left_m]
    assert all(math.isfinite(v) for v in values)
    assert all(math.isfinite(v) for v in st.error_estimate.values())
    assert st.error_estimate["energy_total_J_m"] < 1e-3 * st.energy_total_J_m


def test_angles_on_a_curve_of_constant_half_width_match_brentq():
    """The mean angle at given R and asymmetry t (``basis.angles_at``, safeguarded Newton on the
    closed-form dR/dtheta) against scipy's brentq on the same R(theta) to 1e-15: 2000 random
    states over four decades of area and |t| < 2.5 rad agree to a few ulps, and R(theta) hits
    the target to 1e-14 relative."""
    import random

    from scipy.optimize import brentq

    from softdrop_cli.physics.basis import angles_at, half_width_of

    rng = random.Random(7)
    for _ in range(2000):
        area, t = 10 ** rng.uniform(-2, 2), rng.uniform(-2.5, 2.5)
        lo, hi = 0.5 * abs(t) + 1e-12, math.pi - 0.5 * abs(t) - 1e-12
        r = half_width_of(rng.uniform(lo + 1e-6, hi - 1e-6), t, area)
        tl, tr = angles_at(r, t, area)
        ref = brentq(lambda th: half_width_of(th, t, area) - r, lo, hi, xtol=1e-15, rtol=1e-15)
        assert abs(0.5 * (tl + tr) - ref) < 1e-14
        assert tr - tl == pytest.approx(t, abs=1e-14)
        assert half_width_of(0.5 * (tl + tr), t, area) == pytest.approx(r, rel=1e-14)
