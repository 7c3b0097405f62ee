"""The speed's error carries the errors of the static angles it moves at (docs/method.md 14,
"The resting angles' error").

The droplet moves at the resting state's angles, so an error of those angles moves the
release rate and with it v.  Oracle: the speed solved again, in full, at angles moved by
their error estimates (``droplet_velocity`` from a resting state whose angles are shifted);
the estimate of the unshifted speed must cover that change.  The angle estimates are set
large here (1e-3 rad, ~0.06 deg: a loose static solve) so that their share dominates.
Measured: the changes were 0.763 um/s (theta_l) and 0.996 um/s (theta_r), the estimates
0.770 and 0.999 um/s; with the grids' and the domain's errors alone 0.0088 um/s.
Scene: the random-audit scene of tests/test_dynamics_domain.py (34.5 % of 42.7 mN/m on
0.42 kPa, h = 92 um, tanh of L = 15.6 um, t_v = 2.2e-4 s, n = 0.35).
"""
import dataclasses

import pytest

from softdrop_cli.physics.dynamics import RestingState, droplet_velocity, resting_state
from test_dynamics_domain import N, SCENE, T_V

TOL = 1e-6
ANGLE_ERROR = 1e-3      # rad


@pytest.fixture(scope="module")
def rest():
    return resting_state(SCENE, model="full", tolerance=TOL)


def _with_angles(rest, dl, dr, errors):
    st = dataclasses.replace(rest.state, theta_left_rad=rest.state.theta_left_rad + dl,
                             theta_right_rad=rest.state.theta_right_rad + dr,
                             error_estimate=dict(rest.state.error_estimate, **errors))
    return RestingState(rest.model, st, rest.driving_force_N_m, rest.driving_force_error_N_m)


def _speed(rest):
    return droplet_velocity(SCENE, relaxation_time_s=T_V, exponent=N, tolerance=TOL, rest=rest)


@pytest.mark.parametrize("side", ["theta_left_rad", "theta_right_rad"])
def test_the_speed_estimate_covers_the_angles_error(rest, side):
    errors = {"theta_left_rad": ANGLE_ERROR * (side == "theta_left_rad"),
              "theta_right_rad": ANGLE_ERROR * (side == "theta_right_rad")}
    base = _speed(_with_angles(rest, 0.0, 0.0, errors))
    moved = [_speed(_with_angles(rest, sign * errors["theta_left_rad"],
                                 sign * errors["theta_right_rad"], {})) for sign in (-1, 1)]
    assert base.status == moved[0].status == moved[1].status == "moving"
    change = max(abs(m.velocity_m_s - base.velocity_m_s) for m in moved)
    est = base.error_estimate["velocity_m_s"]
    # the linearised term is the one-sided slope (coarsest grid) times the error: within a
    # factor 1.5 of the larger of the two re-solved changes (measured 1.003-1.008 of it: the
    # curvature of v in the angles over 1e-3 rad and the coarse grid's slope)
    assert change <= est <= 1.5 * change + 0.02e-6, (change, est)
