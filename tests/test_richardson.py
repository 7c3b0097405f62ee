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


@pytest.mark.parametrize("p_last", [0.85, 1.0, 2.5, 3.0])
def test_a_coarsest_grid_far_off_gives_the_last_step_order_one(p_last):
    """A coarsest grid 1700 times further off than the last step (k^2 = 10 at 50 % of
    40 mN/m, tolerance 1e-6, last step of order 2.5), 61 times (20 % of 40 mN/m with
    L = 1 um, tolerance 1e-3) or 32.9 times (the paper scene's solid energy at 1e-8, last step
    3.0): the pair's ratio is beyond any order and says nothing of the last step, which is
    credited with p = 1: SAFETY |d1|, a bound down to a last-step order of 0.85, within 10x of
    the truth up to order 3.2.  Crediting order 2 (the rule of before) fell short below 1.6."""
    c = 1e-6
    fine = c
    coarse = c * 2.0**p_last
    for ratio in (32.9, 61.0, 1700.0):
        assert ratio > PRE_ASYMPTOTIC_RATIO
        coarser = coarse + ratio * (coarse - fine)
        err, order = richardson_error(fine, coarse, coarser)
        assert order == 1.0
        assert err == pytest.approx(SAFETY * (coarse - fine), rel=1e-12)
        assert c <= err <= 10.0 * c
    if p_last < 1.6:
        assert SAFETY * (coarse - fine) / (2.0**2 - 1.0) < c       # order 2 would fall short


def test_a_sign_change_far_off_keeps_the_coarser_difference():
    """A sign change with the coarsest grid 492 times further off than the last step
    (-10.6 % of 51 mN/m, tanh, on 1.8 kPa, h = 134 um, tolerance 1e-4: grids 9.6e-3, 1.5e-4
    and 1.3e-4 deg off, an error that stalls): the first-order bound SAFETY |d1| would be
    2.7e-5 for a true 1.27e-4, so a sign change keeps |d1| + |d2|/8 however far off."""
    fine, coarse, coarser = -6.805096052, -6.805074517, -6.815663698      # deg
    truth = abs(fine + 6.8052231)
    err, order = richardson_error(fine, coarse, coarser)
    assert np.isnan(order)
    assert err == pytest.approx(abs(fine - coarse) + abs(coarse - coarser) / 8.0, rel=1e-12)
    assert err >= truth > SAFETY * abs(fine - coarse)


def test_a_sign_change_is_bounded_by_both_differences():
    err, order = richardson_error(1.0 + 1e-7, 1.0 - 2e-7, 1.0 + 5e-6)
    assert np.isnan(order)
    assert err == pytest.approx(3e-7 + 5.2e-6 / 8.0, rel=1e-9)


def test_differences_that_grow_with_refinement_are_bounded_by_twice_the_last():
    """The driving force of a velocity audit's resting state (-84 % linear ramp of the modulus
    on 1.5 kPa, L = h = 26 um, tolerance 1e-3), in units G h, on 16, 8, 4 nodes per R, and its
    value at tolerance 1e-5 (-0.069866, +- 1e-6): the differences grow as the grid refines
    (4.7e-4, then 1.12e-3), so the grids are before their asymptotic range, and the fine grid
    is 1.38 |d1| off, where |d1| + |d2|/8 said 1.05 |d1|.  The bound is 2 |d1|."""
    from softdrop_cli.numerics.resolution import GROWING_DIFFERENCE_FACTOR

    fine, coarse, coarser = -0.07140663988458584, -0.0725240881815914, -0.07299305697294756
    truth = abs(fine + 0.069866)
    err, order = richardson_error(fine, coarse, coarser)
    assert np.isnan(order)
    assert err == pytest.approx(GROWING_DIFFERENCE_FACTOR * abs(fine - coarse), rel=1e-12)
    assert err >= truth > abs(fine - coarse) + abs(coarse - coarser) / 8.0


def test_a_coarsest_grid_that_samples_the_corners_keeps_its_difference_when_pre_asymptotic():
    """The measured Delta theta sequence [deg] of 5 % of 5 kPa, linear ramp L = 25 um,
    tolerance 1e-3 (tests/test_profile_kinks.py), whose coarsest grid samples the corners:
    read as pre-asymptotic it gives 1.25 |d1| = 3.4e-6 for a true error of 6.1e-5 (against
    0.9537286 at tolerance 1e-5); flagged, |d1| + |d2|/8 = 6.1e-4 bounds it.  An asymptotic
    ratio is left alone."""
    fine, coarse, coarser, truth = 0.9536679746, 0.9536706902, 0.9585237884, 0.9537286
    plain = float(richardson_error(fine, coarse, coarser)[0])
    flagged = float(richardson_error(fine, coarse, coarser, coarsest_sampled=True)[0])
    assert plain < abs(fine - truth) < flagged
    assert flagged == pytest.approx(abs(fine - coarse) + abs(coarse - coarser) / 8, rel=1e-12)
    asym = (1.0 + 1e-4, 1.0 + 9e-4, 1.0 + 1e-2)      # ratio 10.5: the order rule applies
    assert float(richardson_error(*asym, coarsest_sampled=True)[0]) == float(richardson_error(*asym)[0])
