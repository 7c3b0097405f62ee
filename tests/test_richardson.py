"""The three-grid error estimate (numerics.resolution.richardson_error) on closed-form
sequences: a value with error c dx^p on grids dx, 2 dx, 4 dx (docs/method.md 6)."""

import numpy as np
import pytest

from softdrop_cli.numerics.resolution import (ORDER_CAP, PRE_ASYMPTOTIC_RATIO, SAFETY,
                                              richardson_error)


def grids(exact, c, p_last, p_coarse=None):
    """(fine, coarse, coarser): error c on the fine grid, order p_last on the last step and
    p_coarse (default p_last) between the coarser two."""
    p_coarse = p_last if p_coarse is None else p_coarse
    fine = exact + c
    coarse = exact + c * 2.0**p_last
    coarser = exact + c * 2.0**p_last * 2.0**p_coarse
    return fine, coarse, coarser


@pytest.mark.parametrize("p", [1.5, 2.0, 3.0])
def test_a_clean_sequence_is_estimated_at_its_order_times_the_safety_factor(p):
    err, order = richardson_error(*grids(1.0, 1e-6, p))
    assert order == pytest.approx(p, rel=1e-6)
    assert err == pytest.approx(SAFETY * 1e-6, rel=1e-6)


def test_orders_above_the_cap_are_credited_with_the_cap_only():
    """The coarser pair at order 4 and the last step at 3.5 (as measured at 30 % of 40 mN/m on
    300 Pa): the estimate still bounds the truth, which order 4 itself would not."""
    c = 1e-6
    fine, coarse, coarser = grids(0.0, c, 3.5, 4.0)
    err, order = richardson_error(fine, coarse, coarser)
    assert order == ORDER_CAP
    assert err >= c
    d1 = abs(fine - coarse)
    assert SAFETY * d1 / (2.0**4 - 1.0) < c          # the uncapped order falls short


def test_a_coarsest_grid_far_off_gives_the_last_step_a_low_order():
    """A last step of order 2.5 after a coarsest grid 1700 times further off (k^2 = 10 at 50 %
    of 40 mN/m, tolerance 1e-6): the pair's ratio is beyond any order, and the estimate bounds
    the truth by crediting order 2 only."""
    c = 1e-6
    fine = c
    coarse = c * 2.0**2.5
    coarser = coarse + 1700.0 * (coarse - fine)
    assert (coarser - coarse) / (coarse - fine) > PRE_ASYMPTOTIC_RATIO
    err, order = richardson_error(fine, coarse, coarser)
    assert order == 2.0
    assert c <= err <= 3.0 * c


def test_a_sign_change_is_bounded_by_both_differences():
    err, order = richardson_error(1.0 + 1e-7, 1.0 - 2e-7, 1.0 + 5e-6)
    assert np.isnan(order)
    assert err == pytest.approx(3e-7 + 5.2e-6 / 8.0, rel=1e-9)
