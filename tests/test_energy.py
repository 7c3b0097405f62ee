"""Energies (docs/model.md 7, oracles 2 and 9): convergence orders of each numerical knob, volume vs
boundary form, analytic tail.  Paper scene at fixed, slightly asymmetric angles."""

import math

import numpy as np
import pytest

from softdrop_cli.numerics.fft import real_fft
from softdrop_cli.physics import energy
from softdrop_cli.physics.geometry import droplet_arc
from softdrop_cli.physics.state import Grid, Nondim, evaluate

H, G, UPS, GAMMA, AREA = 50e-6, 1000.0, 0.04, 0.064, 600 * math.pi * 1e-12
ND = Nondim(sigma=UPS / (G * H), k2=1.0, gamma=GAMMA / (G * H), area=AREA / H**2)
THETA = (math.radians(94.0), math.radians(99.0))
R = droplet_arc(*THETA, ND.area, ND.gamma).half_width


def fft(n):
    return real_fft(n)


def state(n, m, **kw):
    return evaluate(ND, *THETA, Grid(n, m), fft, **kw)


def grid_for(domain, n):
    """(n, m) with m a multiple of 4 and n m-proportional: doubling both keeps X = n R/m fixed."""
    return n, 4 * max(1, round(n * R / domain / 4))


def loglog_slope(h, err):
    return np.polyfit(np.log(h), np.log(err), 1)[0]


@pytest.fixture(scope="module")
def spacing_study():
    """Energies at fixed domain X = 80 h for dx halving 5 times, and a 16x finer reference."""
    n0, m0 = grid_for(80.0, 2**11)
    runs = [state(n0 * 2**j, m0 * 2**j) for j in range(5)]
    ref = state(n0 * 2**8, m0 * 2**8)
    dx = np.array([r.dx for r in runs])
    return dx, runs, ref


@pytest.mark.parametrize("name,first,overall,bound", [("energy_solid", 4.0, 3.2, 1e-9),
                                                        ("energy_elastic", 4.5, 3.5, 1e-12)])
def test_order_of_convergence_in_grid_spacing(spacing_study, name, first, overall, bound):
    """Fourth order in dx: kinks to O(s^-4) and the Navot end-point terms to xi^2 log^2 xi
    (solid surface), the analytic half-space tail (elastic).  Measured: solid 4.5, 4.2 over the
    first three spacings, then 3.0, 2.4 at a floor of ~2e-10 relative (slope 3.53 overall);
    elastic 5.2, 5.4, 3.8 down to 6e-14 (slope 3.95).  With the two-term kinks the solid energy
    was third order (2.5-2.98); plain truncation would be first/second order."""
    dx, runs, ref = spacing_study
    err = np.array([abs(getattr(r, name) - getattr(ref, name)) for r in runs])
    assert loglog_slope(dx[:3], err[:3]) > first, err
    assert loglog_slope(dx, err) > overall, err
    # absolute bound at n = 2^15, dx = 2.4e-3 h
    assert err[-1] / abs(getattr(ref, name)) < bound


def test_order_of_convergence_in_domain_width():
    """Periodic images fall off exponentially with the domain width X: the energy error of the
    periodic problem decays like e^{-2 lambda X/2}, lambda the fields' decay rate.  Asserted on a
    soft layer (G = 50 Pa, slow decay) against the rate that ``choose_resolution`` assumes."""
    from softdrop_cli.numerics.resolution import decay_rate_estimate

    nd = Nondim(sigma=UPS / (50.0 * H), k2=1.0, gamma=GAMMA / (50.0 * H), area=AREA / H**2)
    r = droplet_arc(*THETA, nd.area, nd.gamma).half_width
    m = 4 * round(r / 0.02 / 4)
    widths, energies = [], []
    for n in (2560, 2816, 3072, 3328, 3584):
        st = evaluate(nd, *THETA, Grid(n, m), fft, fields=False)
        widths.append(0.5 * n * st.dx)
        energies.append(st.energy_total)
    ref = evaluate(nd, *THETA, Grid(8192, m), fft, fields=False).energy_total
    err = np.abs(np.array(energies) - ref)
    rate = -np.polyfit(np.array(widths), np.log(err), 1)[0]
    assert rate > 2 * decay_rate_estimate(nd.sigma, nd.kappa), (rate, err)
    assert err[-1] / ref < 1e-8          # observed 2.5e-9 at X/2 = 45 h on this soft layer


def test_volume_and_boundary_elastic_energy_agree():
    """Oracle 2: 2∬G(eps_zz^2 + eps_xz^2) from the interior solution equals the Clapeyron form."""
    n, m = grid_for(80.0, 2**14)
    st = state(n, m, volume=True)
    assert abs(st.energy_elastic_volume - st.energy_elastic) < 1e-13 * st.energy_elastic


def test_analytic_tail_against_brute_force_sum():
    """The closed-form/asymptotic tail replaces 63/64 of a 64x longer spectral sum to 1e-10 of
    the energy (its two-term oscillatory asymptotics at s h = 320 leave ~2e-11)."""
    from softdrop_cli.physics import layer
    from softdrop_cli.physics.loads import ContactLoads

    arc = droplet_arc(*THETA, ND.area, ND.gamma)
    loads = ContactLoads.from_angles(*THETA, ND.gamma, arc.pressure, arc.half_width)
    ds = 2 * math.pi / 80.0
    s = ds * np.arange(64 * 4096 + 1)
    t_hat, n_hat = loads.transforms(s)
    u_hat, w_hat = layer.surface_response(s, t_hat, n_hat, ND.sigma, ND.kappa)
    long = energy.elastic_energy_boundary(ds, s, t_hat, n_hat, u_hat, w_hat, ND.sigma, ND.kappa, loads, s.size)
    short = energy.elastic_energy_boundary(ds, s, t_hat, n_hat, u_hat, w_hat, ND.sigma, ND.kappa, loads, 4097)
    tail = energy.discrete_tail(loads, s[4096], ds, ND.sigma, ND.kappa)
    assert abs(short - long) < 1e-10 * long
    assert tail > 1e3 * abs(short - long)          # the tail matters and is captured


def test_arc_length_excess_is_exact_square_root():
    ux, wx = np.array([0.3, -0.2, 1e-9]), np.array([1.6, 0.5, 1e-9])
    np.testing.assert_allclose(energy.arc_length_excess(ux, wx),
                               np.sqrt((1 + ux) ** 2 + wx**2) - 1, rtol=1e-7)
    assert energy.arc_length_excess(np.array([0.0]), np.array([1e-9]))[0] == pytest.approx(5e-19, rel=1e-12)


@pytest.mark.parametrize("r, s_last, ds, sigma, kappa", [
    (0.64, 500.0, 0.07, 0.8, 0.8), (0.7, 3000.0, 0.02, 0.04, 0.4), (0.3, 80.0, 0.3, 8.0, 0.08)])
def test_discrete_tail_matrix_is_the_tail_as_a_quadratic_form(r, s_last, ds, sigma, kappa):
    """The load basis's tail matrix (one pass) against ``discrete_tail`` evaluated on the
    loads themselves: c^T T c equals the tail of the load c to round-off, for any c."""
    from softdrop_cli.physics.energy import discrete_tail, discrete_tail_matrix
    from softdrop_cli.physics.loads import ContactLoads

    t = discrete_tail_matrix(r, s_last, ds, sigma, kappa)
    rng = np.random.default_rng(7)
    for c in rng.normal(size=(4, 5)):
        loads = ContactLoads(*c, half_width=r)
        want = discrete_tail(loads, s_last, ds, sigma, kappa)
        assert c @ t @ c == pytest.approx(want, rel=1e-13, abs=1e-300)
    assert np.allclose(t, t.T, rtol=0, atol=0)
