"""The Delta theta error estimate against converged solves, on the scenes where the three-grid
rules (``numerics.resolution.richardson_error``, docs/method.md 6) were found short by the
twelfth session's scans (15 chosen scenes and 16 random ones, tolerances 1e-3 ... 1e-5):

* 20 % of 40 mN/m with L = 1 um, tolerance 1e-3: a coarsest grid 61x further off than the last
  step, which had order 0.66; the estimate said 4.0e-6 deg for a true 6.0e-6 while it credited
  that step with order 2 (now order 1: 6.9e-6);
* k^2 = 10 at 50 % of 40 mN/m, tolerance 1e-4: the grids showed order 3.6, the last step had
  2.9; 5.5e-5 for a true 6.25e-5 with the cap 3.5 (now ``GRADED_ORDER_CAP`` = 3: 7.9e-5);
* -10.6 % of 51 mN/m (tanh, L = 180 um) on 1.8 kPa, h = 134 um, k^2 = 0.31, tolerance 1e-4: a
  sign change 492x further off, with an error that stalls between the two finer grids; the
  first-order bound 1.25 |d1| (tried for sign changes too) said 7.2e-5 for a true 1.27e-4,
  |d1| + |d2|/8 says 1.4e-3.

Measured estimate / true error: 1.15, 1.26 and 11 (the rule that would have been 0.56 on the
third); the upper bound 20 x holds each rule to within a factor of two of that.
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
    "thick, stalling": (StaticScene(133.791e-6, 1788.16, 0.0513244, 0.307725, AREA, 0.064,
                                    Gradient("surface_energy", -0.00542793, 179.771e-6, "tanh")),
                        1e-4, 1e-7),
}


@pytest.mark.parametrize("name", list(CASES))
def test_the_delta_theta_estimate_bounds_the_converged_difference(name):
    sc, tol, ref_tol = CASES[name]
    st = solve_equilibrium(sc, tolerance=tol, gradient_model="full")
    ref = solve_equilibrium(sc, tolerance=ref_tol, gradient_model="full")
    assert st.status == ref.status == "ok"
    true = abs(st.delta_theta_rad - ref.delta_theta_rad)
    est = st.error_estimate["delta_theta_rad"]
    assert true > 10 * ref.error_estimate["delta_theta_rad"], "reference not converged enough"
    assert true <= est <= 20 * true, (math.degrees(true), math.degrees(est))
