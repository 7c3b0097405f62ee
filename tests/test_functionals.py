"""The threshold and the moving droplet under each functional (docs/model.md 7.1).

Under the deformed arc the driving force points the other way than under the paper's
functional (toward lower gamma_s), while Delta theta keeps the paper's sign: the threshold is
defined on |Delta theta|, and the direction of motion must follow the force, not Delta theta.
Oracles: an independent equilibrium at the threshold amplitude, the mirror image x -> -x, the
sign of the static driving force (a second quantity: -dE/dX by central differences).
"""

from __future__ import annotations

import dataclasses
import math

import pytest

from softdrop_cli.physics.asymmetry import threshold_gradient
from softdrop_cli.physics.dynamics import droplet_velocity
from softdrop_cli.physics.params import Gradient, StaticScene
from softdrop_cli.physics.statics import driving_force, solve_equilibrium

PAPER = StaticScene(thickness_m=50e-6, shear_modulus_Pa=1000.0, surface_energy_N_m=0.04,
                    surface_stiffness_k2=1.0, area_m2=600 * math.pi * 1e-12,
                    surface_tension_N_m=0.064, gradient=Gradient("surface_energy", 0.004, 50e-6))
TV, N = 0.03, 2.0 / 3.0


def _with(fn, a=0.004):
    return dataclasses.replace(PAPER, energy_functional=fn,
                               gradient=dataclasses.replace(PAPER.gradient, amplitude=a))


def test_deformed_arc_threshold_is_on_the_magnitude_and_checks_out():
    """Threshold search under the deformed arc (gamma_s on 1 kPa, mean 40 mN/m, tolerance 1e-3;
    measured a* = 1.167 mN/m = 2.92 % at 1e-6, the paper's functional 0.745 mN/m): an
    independent equilibrium at a* has |Delta theta| = 1.8 deg to its error, with Delta theta
    of the paper's sign (> 0 for a > 0) and a driving force toward -x (lower gamma_s)."""
    res = threshold_gradient(_with("deformed_arc"), 1.8, tolerance=1e-3)
    assert res.status == "ok", res.message
    assert res.delta_theta_at_threshold_rad > 0
    st = solve_equilibrium(_with("deformed_arc", res.threshold_amplitude), tolerance=1e-3)
    tol = (st.error_estimate["delta_theta_rad"] + res.error_estimate["delta_theta_at_threshold_rad"]
           + abs(res.delta_theta_at_threshold_rad - math.radians(1.8)))
    assert abs(abs(st.delta_theta_rad) - math.radians(1.8)) <= tol + 1e-9
    force, err = driving_force(_with("deformed_arc", res.threshold_amplitude), st, tolerance=1e-3)
    assert force < 0 and abs(force) > err


def test_free_energy_threshold_is_unstable_not_failed():
    """F has no equilibrium on a gradient: the threshold search says so ("unstable", a sweep
    result), it does not fail."""
    res = threshold_gradient(_with("free_energy"), 1.8, tolerance=1e-3)
    assert res.status == "unstable", res.message
    assert math.isnan(res.threshold_amplitude)


@pytest.mark.parametrize("fn, expect", [("paper", 1), ("deformed_arc", -1)])
def test_direction_of_motion_follows_the_force_not_delta_theta(fn, expect):
    """10 % in gamma_s on 1 kPa, first order, tolerance 1e-3.  Measured (docs/model.md 7.1):
    paper 0.0442 um/s along +x, deformed arc 0.144 um/s along -x, both with Delta theta > 0.
    Oracles: direction = sign of the static driving force (computed property), the mirror image
    moves the other way at the same speed (to the speeds' error estimates), and a threshold
    above |Delta theta| pins the droplet whatever the force's sign."""
    out = {}
    for sign in (1.0, -1.0):
        res = droplet_velocity(_with(fn, sign * 0.004), relaxation_time_s=TV, exponent=N,
                               threshold_deg=1.8, tolerance=1e-3, gradient_model="first_order",
                               model_error=False)
        assert res.status == "moving", res.message
        assert res.direction == int(math.copysign(1, res.driving_force_N_m))
        assert abs(res.driving_force_N_m) > res.driving_force_error_N_m
        assert math.copysign(1, res.delta_theta_rad) == sign          # Delta theta: a's sign
        out[sign] = res
    assert out[1.0].direction == expect and out[-1.0].direction == -expect
    v, e = out[1.0].velocity_m_s, out[1.0].error_estimate["velocity_m_s"]
    assert out[-1.0].velocity_m_s == pytest.approx(v, abs=e + out[-1.0].error_estimate["velocity_m_s"] + 1e-12 * v)
    dth = math.degrees(abs(out[1.0].delta_theta_rad))
    pinned = droplet_velocity(_with(fn), relaxation_time_s=TV, exponent=N,
                              threshold_deg=dth * 1.01, tolerance=1e-3,
                              gradient_model="first_order", model_error=False)
    assert pinned.status == "pinned" and pinned.direction == 0 and pinned.velocity_m_s == 0.0
    assert math.copysign(1, pinned.driving_force_N_m) == expect      # the force is still there
