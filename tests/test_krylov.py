"""The lean GMRES of the full models against dense direct solves: one system (``gmres``) and
systems in lockstep (``gmres_batch``), cold and warm-started, with restarts, and a system that
converges before the others (it stops being updated, the others go on)."""

import numpy as np
import pytest

from softdrop_cli.numerics.krylov import gmres, gmres_batch


def operator(n=120, spread=0.9, seed=1):
    """I - K with ||K|| = spread: the form of the full models' operators (identity minus the
    graded part), non-symmetric."""
    rng = np.random.default_rng(seed)
    k = rng.standard_normal((n, n))
    k *= spread / np.linalg.norm(k, 2)
    return np.eye(n) - k


@pytest.mark.parametrize("restart", [60, 7])
def test_one_system_matches_the_direct_solve(restart):
    a = operator()
    b = np.random.default_rng(2).standard_normal(a.shape[0])
    res = gmres(lambda v: a @ v, b, rtol=1e-12, restart=restart, max_iter=2000)
    exact = np.linalg.solve(a, b)
    assert res.converged and res.residual <= 1e-11
    assert np.linalg.norm(res.x - exact) <= 1e-10 * np.linalg.norm(exact) * np.linalg.cond(a)


@pytest.mark.parametrize("restart", [60, 7])
def test_systems_in_lockstep_match_the_direct_solves(restart):
    a = operator()
    rng = np.random.default_rng(3)
    b = rng.standard_normal((4, a.shape[0]))
    b[2] = 0.0                                   # a zero right-hand side: x = 0 at once
    exact = np.linalg.solve(a, b.T).T
    x0 = exact + 1e-6 * rng.standard_normal(exact.shape)     # warm starts near the answer
    x0[1] = 0.0
    for start in (None, x0):
        res = gmres_batch(lambda blk: blk @ a.T, b, start, rtol=1e-12, restart=restart,
                          max_iter=2000)
        for i, r in enumerate(res):
            assert r.converged, (i, r.residual)
            np.testing.assert_allclose(r.x, exact[i], atol=1e-9 * np.abs(exact).max())
        assert np.all(res[2].x == 0.0)


def test_a_warm_start_near_the_answer_saves_iterations():
    a = operator()
    b = np.random.default_rng(4).standard_normal((2, a.shape[0]))
    exact = np.linalg.solve(a, b.T).T
    cold = gmres_batch(lambda blk: blk @ a.T, b, rtol=1e-12)
    warm = gmres_batch(lambda blk: blk @ a.T, b, exact * (1 + 1e-6), rtol=1e-12)
    assert warm[0].iterations < cold[0].iterations
    single = [gmres(lambda v: a @ v, bi, rtol=1e-12) for bi in b]
    for w_, s_ in zip(cold, single):            # lockstep = one at a time, to the tolerance
        np.testing.assert_allclose(w_.x, s_.x, atol=1e-9 * np.abs(exact).max())



@pytest.mark.parametrize("restart", [60, 7])
@pytest.mark.parametrize("rtol", [1e-7, 1e-12])
def test_the_reported_residual_is_the_true_one(restart, rtol):
    """The residual at the end of a cycle comes from the Arnoldi relation, not from a product
    with A (one product fewer per cycle): it must equal ||b - A x|| / ||b|| to round-off,
    with restarts (each cycle starts from it) and with a system that converges first."""
    a = operator(spread=0.97, seed=5)               # slow: several cycles at restart 7
    rng = np.random.default_rng(6)
    b = rng.standard_normal((3, a.shape[0]))
    x0 = np.zeros_like(b)
    x0[1] = np.linalg.solve(a, b[1]) * (1.0 + 1e-5)  # converges in fewer steps than the others
    out = gmres_batch(lambda blk: blk @ a.T, b, x0, rtol=rtol, restart=restart, max_iter=4000)
    for res, bi in zip(out, b):
        true = np.linalg.norm(bi - a @ res.x) / np.linalg.norm(bi)
        assert res.converged and true <= 10.0 * rtol
        assert abs(res.residual - true) <= 1e-13
    one = gmres(lambda v: a @ v, b[0], rtol=rtol, restart=restart, max_iter=4000)
    true = np.linalg.norm(b[0] - a @ one.x) / np.linalg.norm(b[0])
    assert one.converged and true <= 10.0 * rtol and abs(one.residual - true) <= 1e-13


def test_single_blas_thread_limits_blas_inside_and_restores_it():
    """The solvers run with one BLAS thread (``single_blas_thread``, one process-wide
    controller): inside, every BLAS reports one thread; after, the count of before."""
    import scipy.special  # noqa: F401 - scipy's own BLAS, which the solvers load
    from threadpoolctl import threadpool_info

    from softdrop_cli.numerics.krylov import single_blas_thread

    def blas_threads():
        return [lib["num_threads"] for lib in threadpool_info() if lib["user_api"] == "blas"]

    before = blas_threads()
    inside = single_blas_thread(blas_threads)
    assert inside() == [1] * len(before) and inside() == [1] * len(before)   # twice: reused
    assert blas_threads() == before


def test_blas_controller_made_first_still_limits_scipys_blas():
    """The controller knows only the libraries loaded when it is made: made in a new process
    before any solver module (as the api may, ahead of a call's clock), it must still hold
    scipy's own OpenBLAS, which the solvers load with ``scipy.special``."""
    import subprocess
    import sys

    code = ("from softdrop_cli.numerics.krylov import blas_controller\n"
            "made = len(blas_controller().select(user_api='blas').lib_controllers)\n"
            "import softdrop_cli.physics.statics\n"
            "from threadpoolctl import threadpool_info\n"
            "print(made, sum(l['user_api'] == 'blas' for l in threadpool_info()))\n")
    made, loaded = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                                  check=True).stdout.split()
    assert made == loaded and int(loaded) >= 1


def test_an_operator_far_from_the_identity_takes_the_second_gram_schmidt_pass():
    """Arnoldi orthogonalises K v = v - A v and repeats the pass where the first cancelled
    most of it.  On 3 I + K (non-normal) K v is mostly -2 v, which the basis holds, so the
    first pass cancels most of it: the answer and the reported residual must still be those
    of the direct solve and of ||b - A x||."""
    a = 2.0 * np.eye(120) + operator(spread=0.9, seed=7)
    b = np.random.default_rng(8).standard_normal((2, 120))
    exact = np.linalg.solve(a, b.T).T
    for restart in (60, 7):
        out = gmres_batch(lambda blk: blk @ a.T, b, rtol=1e-12, restart=restart, max_iter=2000)
        for res, bi, xi in zip(out, b, exact):
            true = np.linalg.norm(bi - a @ res.x) / np.linalg.norm(bi)
            assert res.converged and true <= 1e-11 and abs(res.residual - true) <= 1e-13
            np.testing.assert_allclose(res.x, xi, atol=1e-10 * np.abs(xi).max())
