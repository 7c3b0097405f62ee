"""The solver's bracketed root (Brent's method, ``numerics.roots``) against closed-form roots and
against ``scipy.optimize.brentq``, an independent implementation of the same method."""

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import brentq

from softdrop_cli.numerics.roots import bracketed_root

CASES = [  # f, bracket, the exact root
    (lambda x: x**3 - 2.0 * x - 5.0, (2.0, 3.0), None),            # Wallis's cubic
    (lambda x: math.cos(x) - x, (0.0, 1.0), None),
    (lambda x: math.exp(x) - 1e-3, (-20.0, 5.0), math.log(1e-3)),
    (lambda x: (x - 1.0) ** 3, (0.0, 3.0), 1.0),                    # a triple root
    (lambda x: 1e6 * math.atan(x - 0.3), (-50.0, 50.0), 0.3),
    (lambda x: math.tanh(50.0 * (x - 0.123)), (-1.0, 1.0), 0.123),  # a near-step
    (lambda x: x - 1e-9, (0.0, 1.0), 1e-9),
]


@pytest.mark.parametrize("f, bracket, exact", CASES)
def test_root_matches_brentq_and_the_exact_root(f, bracket, exact):
    calls = {"ours": 0, "scipy": 0}

    def counted(key):
        def g(x):
            calls[key] += 1
            return f(x)
        return g

    ours = bracketed_root(counted("ours"), *bracket, xtol=1e-15, rtol=1e-15, maxiter=200)
    ref = brentq(counted("scipy"), *bracket, xtol=1e-15, rtol=1e-15, maxiter=200)
    # both stop once the bracket is below xtol + rtol |x| (2e-15 here at |x| ~ 1)
    assert abs(ours - ref) <= 2e-15 + 2e-15 * abs(ref)
    if exact is not None:
        # the triple root: f is flat there, |f| < 1e-16 over ~5e-6 around it; the others
        # to the stopping rule (plus a few ulp of f's own rounding)
        tol = 1e-5 if bracket == (0.0, 3.0) else 4e-15 * max(1.0, abs(exact))
        assert abs(ours - exact) <= tol
    # the same method: about as many evaluations as scipy's (one more at most, seen 0-1)
    assert calls["ours"] <= calls["scipy"] + 2
    # the bracket's order does not matter
    again = bracketed_root(f, bracket[1], bracket[0], xtol=1e-15, rtol=1e-15, maxiter=200)
    assert abs(again - ours) <= 4e-15 * max(1.0, abs(ours))


@settings(max_examples=60, deadline=None)
@given(root=st.floats(-1e3, 1e3), scale=st.floats(1e-3, 1e3), power=st.sampled_from([1, 3]),
       left=st.floats(1e-3, 1e3), right=st.floats(1e-3, 1e3))
def test_odd_powers_any_bracket(root, scale, power, left, right):
    """f = scale (x - root)^p on [root - left, root + right]: the same root as brentq's, and for
    p = 1 the exact root to the stopping rule.  (A triple root converges linearly: both methods
    take ~150 evaluations to 1e-12.)"""
    def f(x):
        return scale * (x - root) ** power

    x = bracketed_root(f, root - left, root + right, xtol=1e-12, rtol=1e-15, maxiter=500)
    ref = brentq(f, root - left, root + right, xtol=1e-12, rtol=1e-15, maxiter=500)
    stop = 1e-12 + 1e-15 * abs(root)
    assert abs(x - ref) <= 2.0 * stop
    if power == 1:
        assert abs(x - root) <= stop + 4e-16 * (abs(root) + left + right)


def test_no_bracket_and_nan_are_clear_errors():
    with pytest.raises(ValueError, match="do not bracket"):
        bracketed_root(lambda x: x * x + 1.0, -1.0, 1.0)
    with pytest.raises(ValueError, match="not finite"):
        bracketed_root(lambda x: x, -math.inf, 1.0)
    with pytest.raises(RuntimeError, match="NaN"):
        bracketed_root(lambda x: math.nan if abs(x) < 0.9 else x, -1.0, 1.0)
    assert bracketed_root(lambda x: x, 0.0, 1.0) == 0.0           # a root at an end
