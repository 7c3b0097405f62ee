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
