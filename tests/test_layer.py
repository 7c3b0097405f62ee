"""Layer response (docs/model.md 4, oracle 1): closed-form kernels, limits, no overflow."""

import numpy as np
import pytest

from softdrop_cli.physics import layer, reference

# s h where the reference's plain cosh/sinh are safe; below 0.05 the reference itself loses
# digits (sinh 2sh - 2sh cancels: relative error ~ 1e-16 * 6/(2sh)^2 = 1e-13 at sh = 0.05)
S_MODERATE = np.logspace(np.log10(0.05), np.log10(300.0), 60)
RNG = np.random.default_rng(1)


def _loads(n):
    return RNG.normal(size=n) + 1j * RNG.normal(size=n), RNG.normal(size=n) + 1j * RNG.normal(size=n)


@pytest.mark.parametrize("sigma", [0.0, 0.04, 0.8, 80.0])
def test_normal_kernel_k2_zero_matches_closed_form(sigma):
    """k^2 = 0, N only: w^ = N^/(Upsilon s^2 + 2G|s|(cosh 2sh + 2s^2h^2 + 1)/(sinh 2sh - 2sh))."""
    n_hat = np.ones_like(S_MODERATE)
    _, w_hat = layer.surface_response(S_MODERATE, 0 * n_hat, n_hat, sigma, 0.0)
    expected = reference.normal_kernel_k2_zero(S_MODERATE, 1.0, 1.0, sigma)
    np.testing.assert_allclose(w_hat.real, expected, rtol=1e-12)
    assert np.max(np.abs(w_hat.imag)) == 0.0


def test_compliance_matches_plain_hyperbolic_form():
    ours = layer.surface_compliance(S_MODERATE)
    c_tt, c_tn, _, c_nn = reference.layer_compliance_plain(S_MODERATE, 1.0, 1.0)
    for a, b in zip(ours, (c_tt, c_tn, c_nn)):
        np.testing.assert_allclose(a, b, rtol=1e-12, atol=0)


@pytest.mark.parametrize("sigma", [0.04, 0.8, 80.0])
def test_half_space_limit(sigma):
    """For s h >= 20 the layer is a half-space to e^{-40}: w^/N^ = 1/(2G|s| + Upsilon s^2)."""
    s = np.logspace(np.log10(20.0), 6, 50)
    _, w_hat = layer.surface_response(s, 0 * s, np.ones_like(s), sigma, 0.0)
    np.testing.assert_allclose(w_hat.real, reference.half_space_normal_kernel(s, 1.0, sigma), rtol=1e-13)


def test_no_overflow_up_to_sh_1e6_and_beyond():
    s = np.logspace(-6, 8, 400)
    t_hat, n_hat = _loads(s.size)
    with np.errstate(over="raise", invalid="raise", divide="raise"):
        for out in (layer.surface_compliance(s), layer.surface_response(s, t_hat, n_hat, 0.8, 0.8),
                    layer.interior_coefficients(s, t_hat, n_hat, 0.8, 0.8)):
            for a in out:
                assert np.all(np.isfinite(a))


def test_zero_wavenumber_is_simple_shear():
    """s -> 0: u^ = T^ h/G, w^ = 0, and the s = 0 value is the limit of small s."""
    c_tt, c_tn, c_nn = layer.surface_compliance(np.array([0.0, 1e-6]))
    assert c_tt[0] == reference.simple_shear_compliance(1.0, 1.0)
    assert c_tn[0] == 0 and c_nn[0] == 0
    np.testing.assert_allclose(c_tt[1], 1.0, rtol=1e-10)
    assert abs(c_nn[1]) < 1e-11 and abs(c_tn[1]) < 1e-5


@pytest.mark.parametrize("sigma,kappa", [(0.0, 0.0), (0.8, 0.8), (3.0, 0.1), (0.01, 0.01)])
def test_interior_solution_reproduces_surface_response(sigma, kappa):
    """Two independent solutions (compliance + surface tension vs the overflow-free interior
    basis with its own 2x2 system) give the same surface displacement."""
    s = np.logspace(-1, 5, 200)
    t_hat, n_hat = _loads(s.size)
    u1, w1 = layer.surface_response(s, t_hat, n_hat, sigma, kappa)
    u2, w2 = layer.interior_surface_displacement(s, *layer.interior_coefficients(s, t_hat, n_hat, sigma, kappa))
    scale = np.abs(u1) + np.abs(w1)
    assert np.max(np.abs(u1 - u2) / scale) < 1e-11
    assert np.max(np.abs(w1 - w2) / scale) < 1e-11


@pytest.mark.parametrize("sigma,kappa", [(0.0, 0.0), (0.8, 0.8), (3.0, 0.1)])
def test_volume_and_boundary_energy_densities_agree(sigma, kappa):
    """Oracle 2 per wavenumber: 2G∫(|eps_zz|^2 + |eps_xz|^2)dz/pi equals the Clapeyron density."""
    s = np.logspace(-1, 4, 200)
    t_hat, n_hat = _loads(s.size)
    u, w = layer.surface_response(s, t_hat, n_hat, sigma, kappa)
    boundary = np.real((t_hat - kappa * s**2 * u) * np.conj(u) + (n_hat - sigma * s**2 * w) * np.conj(w)) / (2 * np.pi)
    volume = layer.volume_energy_density(s, *layer.interior_coefficients(s, t_hat, n_hat, sigma, kappa))
    np.testing.assert_allclose(volume, boundary, rtol=1e-10)


def test_exp_moments_against_quadrature():
    from scipy.integrate import quad

    for big_h in (1e-3, 0.05, 0.7, 5.0, 40.0, 1e4):
        got = layer._exp_moments(np.array([big_h]))
        for m in range(3):
            ref = quad(lambda z: z**m * np.exp(-2 * z), 0, min(big_h, 60.0), epsabs=0, epsrel=1e-13)[0]
            np.testing.assert_allclose(got[m][0], ref, rtol=1e-12)


def test_s_minus_series_matches_direct_form_where_both_are_accurate():
    s = np.linspace(0.1, 0.25, 7)
    direct = -np.expm1(-4 * s) - 4 * s * np.exp(-2 * s)
    np.testing.assert_allclose(layer._s_minus_series(s), direct, rtol=1e-13)
