"""Initial guesses of the full models' Krylov solves (``numerics.starts``) against the functions
they stand for: a smooth family of vectors in the parameter R, its Lagrange starts of the
observed order, the coarser grid's slope, the reflection 2 x(0) - x(+X) of the driving force,
and what a start must never take (another domain, far parameters, wild extrapolation)."""

import numpy as np
import pytest


def _family(r):
    """A smooth vector function of the parameter, as a load basis's solutions are of R."""
    t = np.linspace(0.0, 1.0, 50)
    return np.sin(3.0 * t + r) + r * r * t


def test_a_start_from_three_neighbours_is_third_order_in_their_spacing():
    from softdrop_cli.numerics.starts import remember, start_from_history

    r0, ds = 0.7, 1.0
    errors = []
    for d in (1e-2, 5e-3):
        history: list = []
        for r in (r0 - d, r0, r0 + d):
            remember(history, r, _family(r), ds)
        target = r0 + 0.5 * d                      # the stencil's minimum, inside it
        errors.append(np.max(np.abs(start_from_history(history, target, ds) - _family(target))))
    # the Lagrange quadratic: error O(d^3); halving d cuts it 8x (observed order 3 +- 0.2)
    assert errors[0] / errors[1] == pytest.approx(8.0, rel=0.15)
    one: list = []
    remember(one, r0, _family(r0), ds)
    step = np.max(np.abs(start_from_history(one, r0 + 5e-3, ds) - _family(r0 + 5e-3)))
    assert errors[1] < 1e-4 * step                   # far better than the nearest alone


def test_a_start_ignores_other_domains_far_parameters_and_wild_extrapolation():
    from softdrop_cli.numerics.starts import HISTORY_LENGTH, remember, start_from_history

    history: list = []
    remember(history, 0.70, _family(0.70), 1.0)
    remember(history, 0.70, 10.0 + _family(0.70), 0.5)     # a domain twice as wide, same R
    # the same R on the same domain: that solution, not the wide domain's
    assert np.array_equal(start_from_history(history, 0.70, 1.0), _family(0.70))
    assert np.array_equal(start_from_history(history, 0.70, 0.5), 10.0 + _family(0.70))
    assert start_from_history(history, 0.9, 1.0) is None          # beyond the 5 % window
    # two close points and a target far outside them: the linear extrapolation would weigh
    # ~ (distance / spacing); above MAX_WEIGHT it falls back to the nearest point
    two: list = []
    for r in (0.700, 0.7001):
        remember(two, r, _family(r), 1.0)
    far = 0.72
    assert np.array_equal(start_from_history(two, far, 1.0), _family(0.7001))
    for k in range(5):
        remember(two, 0.70 + 1e-3 * k, _family(0.70 + 1e-3 * k), 1.0)
    assert len(two) == HISTORY_LENGTH


def test_a_start_across_grids_takes_the_coarser_grids_slope():
    """One solution on this grid and two on a coarser one (the same family up to a small,
    smooth discretisation difference): the start x1 + (r - r1) x the coarse secant slope is
    off by O(dR x difference + dR^2), far less than x1 alone (O(dR))."""
    from softdrop_cli.numerics.starts import remember, start_across_grids

    def fine(r):
        return _family(r) + 1e-2 * np.cos(5.0 * r) * np.linspace(0.0, 1.0, 50)

    ds, r1, d = 1.0, 0.7, 1e-3
    coarse: list = []
    for r in (r1 - 0.3 * d, r1 + 0.6 * d, r1 + 1.1 * d):
        remember(coarse, r, _family(r), ds)
    own: list = []
    remember(own, r1, fine(r1), ds)
    target = r1 + d
    start = start_across_grids(own, coarse, target, ds, lambda v: v)
    err = np.max(np.abs(start - fine(target)))
    err_one = np.max(np.abs(fine(r1) - fine(target)))
    assert err < 5e-2 * err_one
    # with a second solution on this grid its own polynomial is used (no coarse slope)
    remember(own, r1 + 0.5 * d, fine(r1 + 0.5 * d), ds)
    both = start_across_grids(own, coarse, target, ds, lambda v: v + np.nan)
    assert np.all(np.isfinite(both)) and np.max(np.abs(both - fine(target))) < 5e-2 * err_one


def test_reflected_starts_are_second_order_in_the_shift():
    """After the solve at +X, the stored solution at r becomes 2 x(0) - x(+X): the start of
    the solve at -X, O(X^2) from x(-X) (halving X cuts its error 4x), where x(+X) alone is
    O(X) off; with no x(0) at r the interpolated start from the neighbours stands for it."""
    from softdrop_cli.numerics.starts import reflect_starts, remember, snapshot

    def x(r, shift):
        return _family(r) + np.sin(shift + r) * np.linspace(1.0, 2.0, 50)

    r, ds = 0.7, 1.0
    errs = []
    for shift in (1e-2, 5e-3):
        warm = {"a": {"history": []}}
        h = warm["a"]["history"]
        for rr in (r - 1e-3, r, r + 1e-3):
            remember(h, rr, x(rr, 0.0), ds)
        before = snapshot(warm)
        remember(h, r, x(r, shift), ds)              # the solve at +X
        reflect_starts(warm, r, before)
        start = [e[1] for e in h if e[0] == r][0]
        errs.append(np.max(np.abs(start - x(r, -shift))))
        assert errs[-1] < 0.1 * np.max(np.abs(x(r, shift) - x(r, -shift)))
    assert errs[0] / errs[1] == pytest.approx(4.0, rel=0.1)
    # no unmoved solution at r itself: the neighbours' interpolation stands for x(0)
    warm = {"history": []}
    for rr in (r - 1e-3, r + 1e-3, r + 2e-3):
        remember(warm["history"], rr, x(rr, 0.0), ds)
    before = snapshot(warm)
    remember(warm["history"], r, x(r, 5e-3), ds)
    reflect_starts(warm, r, before)
    start = [e[1] for e in warm["history"] if e[0] == r][0]
    assert np.max(np.abs(start - x(r, -5e-3))) < 0.1 * np.max(np.abs(x(r, 5e-3) - x(r, -5e-3)))


def test_the_coarser_family_is_the_next_grid_down_of_the_same_problem():
    from softdrop_cli.numerics.starts import coarser_family

    warm = {("history", 100, 7): [], ("history", 200, 7): [], ("history", 150, 9): [],
            ("history", 400, 7): [], "d": None}
    assert coarser_family(warm, ("history", 400, 7)) == ("history", 200, 7)
    assert coarser_family(warm, ("history", 100, 7)) is None
    assert coarser_family({("history", 50): []}, ("history", 100)) == ("history", 50)
