"""The Delta theta error estimate against converged solves, on the scenes where the three-grid
rules (``numerics.resolution.richardson_error``, docs/method.md 6) were found short or far
too loose by the twelfth session's scan (15 scenes, tolerances 1e-3 ... 1e-5):

* 20 % of 40 mN/m with L = 1 um, tolerance 1e-3: a coarsest grid 61x further off than the last
  step, which had order 0.66; the estimate said 4.0e-6 deg for a true 6.0e-6 while it credited
  that step with order 2 (now order 1: 6.9e-6);
* k^2 = 10 at 50 % of 40 mN/m, tolerance 1e-4: the grids showed order 3.6, the last step had
  2.9; 5.5e-5 for a true 6.25e-5 with the cap 3.5 (now ``GRADED_ORDER_CAP`` = 3: 7.9e-5);
* 50 % of 5 kPa, tolerance 1e-4: a sign change 108x further off; |d1| + |d2|/8 said 2.5e-4
  for a true 1.19e-5 (now 2.4e-5: the tolerance is met by its own estimate).
"""

import math

import pytest

from softdrop_cli.physics.params import Gradient, StaticScene
from softdrop_cli.physics.statics import solve_equilibrium

AREA = 600 * math.pi * 1e-12


def scene(g_pa=1000.0, k2=1.0, gradient=None):
    return StaticScene(50e-6, g_pa, 0.04, k2, AREA, 0.064, gradient)


CASES = {
    "sharp surface energy": (scene(gradient=Gradient("surface_energy", 0.008, 1e-6)), 1e-3, 1e-7),
    "k2 = 10": (scene(k2=10.0, gradient=Gradient("surface_energy", 0.02, 50e-6)), 1e-4, 1e-8),
    "50 % of 5 kPa": (scene(5000.0, gradient=Gradient("shear_modulus", 2500.0, 50e-6)), 1e-4, 1e-6),
}


@pytest.mark.parametrize("name", [
    "sharp surface energy", "k2 = 10",
    pytest.param("50 % of 5 kPa", marks=pytest.mark.slow)])     # its reference: ~1 min
def test_the_delta_theta_estimate_bounds_the_converged_difference(name):
    sc, tol, ref_tol = CASES[name]
    st = solve_equilibrium(sc, tolerance=tol, gradient_model="full")
    ref = solve_equilibrium(sc, tolerance=ref_tol, gradient_model="full")
    assert st.status == ref.status == "ok"
    true = abs(st.delta_theta_rad - ref.delta_theta_rad)
    est = st.error_estimate["delta_theta_rad"]
    assert true > 10 * ref.error_estimate["delta_theta_rad"], "reference not converged enough"
    assert true <= est <= 10 * true, (math.degrees(true), math.degrees(est))
    if name == "50 % of 5 kPa":
        assert math.degrees(est) < tol           # the tolerance met by the estimate itself
