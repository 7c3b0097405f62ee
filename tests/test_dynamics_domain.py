"""The moving droplet's periodic domain (docs/method.md 14, "The domain's error of v").

The moving fields decay algebraically beyond the droplet (the power-law modulus is |s|^n at
s -> 0), so the static domain rule is not enough for them: ``_velocity_model`` computes the
release rate F and the dissipation D on the coarsest grid with 2 and 4 times its domain and
extrapolates their change per doubling geometrically.  Oracles:

* direct balances on domains up to 16 times wider (same spacing): the change per doubling
  falls geometrically with a ratio near 2^-(1+n) (the basis of the extrapolation), and the
  value extrapolated from 1, 2 and 4 X lies within its claimed error of the 16 X balance;
* the speed at a loose and a tight tolerance agree within the sum of their estimates (before
  the domain was part of the estimate they differed 27x their estimates on this scene).

The scene comes from a random audit: 34.5 % of 42.7 mN/m on 0.42 kPa, h = 92 um, a tanh of
L = 15.6 um, t_v = 2.2e-4 s, n = 0.35.
"""

import math
import re

from softdrop_cli.physics.dynamics import TravellingDroplet, droplet_velocity, resting_state
from softdrop_cli.physics.params import Gradient, StaticScene
from softdrop_cli.physics.state import Grid
from softdrop_cli.physics.statics import _Problem

UPS = 0.0427
N, T_V = 0.35, 2.2e-4
SCENE = StaticScene(92e-6, 420.0, UPS, 1.0, 600 * math.pi * 1e-12, 0.064,
                    Gradient("surface_energy", 0.345 * UPS, 15.6e-6, profile="tanh"))


def test_the_moving_tail_falls_geometrically_and_its_extrapolation_holds():
    """Measured (tolerance 1e-5 problem, the speed's tau): the changes of F per doubling were
    1.65e-5, 6.30e-6, 2.46e-6, 9.7e-7, 3.9e-7 (ratios 0.382 ... 0.398, 2^-(1+n) = 0.392); the
    extrapolation from 1, 2, 4 X lies 1.6e-7 from the 32 X value plus its own tail, its
    claimed error 3.9e-6.  Asserted: each ratio within 10 % of 2^-(1+n), and the 16 X balance
    within a third of the claimed error of the extrapolated value (the 16 X balance's own
    distance to the limit is ~2.5 % of that error)."""
    rest = resting_state(SCENE, model="full", tolerance=1e-4)
    assert rest.state.status == "ok"
    problem = _Problem(SCENE, 1e-4, None, "full")
    drop = TravellingDroplet(problem, rest.state.theta_left_rad, rest.state.theta_right_rad, N, 1.0)
    tau = 51.55e-6 * T_V / SCENE.thickness_m          # the speed found, ~51.55 um/s
    c = problem.grid.coarsened().coarsened()
    forces = [drop.balance(tau, Grid(k * c.n, c.m))[0] for k in (1, 2, 4, 8, 16)]
    steps = [b - a for a, b in zip(forces, forces[1:])]
    expected = 2.0 ** -(1.0 + N)
    for d1, d2 in zip(steps, steps[1:]):
        assert abs(d2 / d1 / expected - 1.0) < 0.1, (steps, expected)
    r = steps[1] / steps[0]
    tail = steps[1] * r / (1.0 - r)
    extrapolated = forces[2] + tail
    assert abs(forces[4] - extrapolated) < abs(tail) / 3.0, (forces, extrapolated, tail)


def test_speeds_at_two_tolerances_agree_within_their_estimates():
    """Measured: 51.5613 +- 0.030, 51.5608 +- 0.022, 51.5507 +- 0.028, 51.5469 +- 0.011,
    51.5463 +- 0.008 um/s at tolerances 1e-3 ... 1e-7 (before the domain's error and its
    extrapolation, v at 1e-6 and 1e-7 differed 27x their estimates on a scene of this kind)."""
    loose, tight = (droplet_velocity(SCENE, relaxation_time_s=T_V, exponent=N, tolerance=tol)
                    for tol in (1e-3, 1e-6))
    assert loose.status == tight.status == "moving"
    assert "extrapolated to an infinite domain" in tight.message
    gap = abs(loose.velocity_m_s - tight.velocity_m_s)
    assert gap <= loose.error_estimate["velocity_m_s"] + tight.error_estimate["velocity_m_s"]
    # the extrapolation is a real correction here (+0.17 %): several times the tight estimate
    shift = float(re.search(r"infinite domain [^:]*: ([+-][0-9.e+-]+) %", tight.message)[1])
    assert abs(shift) / 100 > 3 * tight.error_estimate["velocity_m_s"] / tight.velocity_m_s


#: a second random audit scene (twelfth session's velocity audit, seed 2027, scene 12): 51 % of
#: 58.4 mN/m, tanh L = 220 um, on 2.34 kPa, h = 165 um, k^2 = 0.58, t_v = 6.96 s, n = 0.588
AUDIT = StaticScene(165.05e-6, 2344.0, 0.05835, 0.5761, 600 * math.pi * 1e-12, 0.064,
                    Gradient("surface_energy", 0.5112 * 0.05835, 219.99e-6, profile="tanh"))
AUDIT_N, AUDIT_T_V = 0.588, 6.962


def test_a_domain_change_the_coarsest_grid_does_not_resolve_is_error_not_a_shift():
    """At tolerance 1e-3 the coarsest grid has 4 nodes per R, and its change of F per doubling
    of the domain (2.8e-7 G h) was 16x the middle grid's (1.8e-8) and 140x the fine grid's
    (2.1e-9): its own discretisation error, not the images'.  Extrapolated, it moved v by
    +0.11 %, to 2.52236e-4 +- 2.66e-7 um/s against 2.519229e-4 at tolerance 1e-7: 1.18x its
    estimate.  Now the middle grid's first doubling checks it (``DOMAIN_AGREEMENT``): no shift,
    the change is error, and v = 2.51961e-4 +- 5.6e-7 (3.8e-8 off).  Asserted against the
    tolerance-1e-6 speed (2.519243e-4 +- 3.7e-9): the estimate bounds the error, and the
    message names the reason."""
    loose, tight = (droplet_velocity(AUDIT, relaxation_time_s=AUDIT_T_V, exponent=AUDIT_N,
                                     tolerance=tol) for tol in (1e-3, 1e-6))
    assert loose.status == tight.status == "moving"
    gap = abs(loose.velocity_m_s - tight.velocity_m_s)
    assert gap + tight.error_estimate["velocity_m_s"] <= loose.error_estimate["velocity_m_s"]
    assert "does not resolve" in loose.message and "infinite domain" not in loose.message


#: a third audit scene (seed 2027, scene 8): 15.8 % of 23.7 mN/m, tanh L = 2.49 um, on
#: 1.27 kPa, h = 10.3 um, k^2 = 1.52, t_v = 6.47e-4 s, n = 0.4015
#: (the parameters as the audit drew them: where the root-finder's last points fall, and so
#: whether the old slope failed, depends on the last digits)
SMALL = StaticScene(1.0257461912845313e-05, 1266.7373289176685, 0.023670747405451796,
                    1.523444928648337, 1.884955592153876e-09, 0.064,
                    Gradient("surface_energy", 0.0037422952077466663, 2.4904321069139953e-06,
                             profile="tanh"))
SMALL_N, SMALL_T_V = 0.40153242960059643, 0.0006470974209417185


def test_the_slope_at_the_root_ignores_the_root_finders_last_close_steps():
    """The slope d(F - D)/d log tau divides the domain's shift of the root and the error of v.
    It was the secant of the root-finder's two last points, 1e-7 apart or less in log tau,
    where the release rate's Krylov noise (F is a difference quotient in X) dominates: at
    tolerance 1e-8 it came out -0.0565 instead of -0.0218, the shift of v 2.6x too small, and
    v = 0.1456824766 +- 3.6e-9 um/s against 0.1456824238 +- 2.5e-8 at 1e-7: 1.8x the sum of
    the two estimates apart.  Now 0.1456824287 +- 9.5e-9 (and 0.1456824297 at 1e-9).
    Asserted: the two tolerances agree within their estimates."""
    loose, tight = (droplet_velocity(SMALL, relaxation_time_s=SMALL_T_V, exponent=SMALL_N,
                                     tolerance=tol) for tol in (1e-7, 1e-8))
    assert loose.status == tight.status == "moving"
    gap = abs(loose.velocity_m_s - tight.velocity_m_s)
    assert gap <= loose.error_estimate["velocity_m_s"] + tight.error_estimate["velocity_m_s"]


def test_slopes_at_the_root_from_balances_far_enough_apart():
    """``_slopes_at_root`` on a smooth balance with noise of 1e-9 (the release rate's) at every
    point: from the bracket's ends and the root-finder's points 1e-7 apart it takes three at
    least ``SLOPE_SPACING`` apart, and the slopes are those of the exact function to 1e-3
    (the last secant would be 100 % off); with no two such points it adds two."""
    import numpy as np

    from softdrop_cli.physics.dynamics import SLOPE_SPACING, _slopes_at_root

    rng = np.random.default_rng(0)
    root = -2.3

    def balance(x):
        f = 0.05 + 0.003 * (x - root)
        d = 0.05 * math.exp(0.4 * (x - root))
        return f + 1e-9 * rng.standard_normal(), d + 1e-9 * rng.standard_normal(), 0.0

    exact = (0.003 - 0.02, 0.003)
    xs = [root - 0.2, root + 0.2, root - 0.05, root + 1e-7, root]
    balances = {x: balance(x) for x in xs}
    dh, df = _slopes_at_root(balances, root, None)
    assert abs(dh / exact[0] - 1) < 1e-3 and abs(df / exact[1] - 1) < 1e-3
    near = {x: balance(x) for x in (root, root + 1e-7, root - 2e-7)}

    def h_of(x):
        near[x] = balance(x)
        return near[x][0] - near[x][1]

    dh, df = _slopes_at_root(near, root, h_of)
    assert root + SLOPE_SPACING in near and root - SLOPE_SPACING in near
    assert abs(dh / exact[0] - 1) < 1e-3 and abs(df / exact[1] - 1) < 1e-2
