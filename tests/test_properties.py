"""Property-based checks (hypothesis) of the kernel's invariants over random inputs."""

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from softdrop_cli.numerics.fft import real_fft
from softdrop_cli.physics import layer
from softdrop_cli.physics.geometry import droplet_arc
from softdrop_cli.physics.state import Grid, Nondim, evaluate

angle = st.floats(0.2, math.pi - 0.2)
tension = st.floats(1e-3, 1e2)


@given(angle, angle, st.floats(1e-3, 1e3), st.floats(1e-3, 1e3))
def test_vertical_force_balance_for_any_arc(tl, tr, area, gamma):
    arc = droplet_arc(tl, tr, area, gamma)
    assert math.isclose(2 * arc.half_width * arc.pressure, gamma * (math.sin(tl) + math.sin(tr)), rel_tol=1e-12)
    assert arc.arc_length > 2 * arc.half_width          # the arc is longer than its chord's projection


@given(st.floats(1e-3, 1e5), tension, tension)
def test_elastic_energy_density_is_positive_and_reciprocal(s, sigma, kappa):
    """Any load stores non-negative energy; the response matrix is reciprocal (Betti):
    u from a unit normal load equals minus w from a unit tangential load (c_tn = -c_nt)."""
    s_arr = np.array([s])
    rng = np.random.default_rng(int(s * 1e3) % 2**32)
    t_hat = rng.normal(size=1) + 1j * rng.normal(size=1)
    n_hat = rng.normal(size=1) + 1j * rng.normal(size=1)
    u, w = layer.surface_response(s_arr, t_hat, n_hat, sigma, kappa)
    dens = np.real((t_hat - kappa * s**2 * u) * np.conj(u) + (n_hat - sigma * s**2 * w) * np.conj(w))
    assert dens[0] >= -1e-14 * (abs(t_hat[0]) + abs(n_hat[0])) ** 2
    u_n, _ = layer.surface_response(s_arr, np.zeros(1), np.ones(1), sigma, kappa)
    _, w_t = layer.surface_response(s_arr, np.ones(1), np.zeros(1), sigma, kappa)
    assert np.allclose(u_n, -w_t, rtol=1e-10, atol=1e-300)


ND = Nondim(sigma=0.8, k2=1.0, gamma=1.28, area=0.754)


@settings(max_examples=15, deadline=None)
@given(st.floats(1.2, 1.95), st.floats(1.2, 1.95))
def test_mirror_symmetry_of_the_uniform_energy(tl, tr):
    """E_total(theta_l, theta_r) = E_total(theta_r, theta_l) on a uniform layer (x -> -x)."""
    grid = Grid(2048, 4 * round(2048 * 0.66 / 60 / 4))
    a = evaluate(ND, tl, tr, grid, real_fft, fields=False)
    b = evaluate(ND, tr, tl, grid, real_fft, fields=False)
    assert math.isclose(a.energy_total, b.energy_total, rel_tol=1e-13)
    assert a.energy_elastic > 0 and a.energy_solid > 0
