"""The substrate variants behind one interface (``physics.substrate``).

A new variant is one class: here a layer whose modulus is c times the mean everywhere, written
only against the interface, must reproduce the uniform layer of modulus c G -- the same scene in
units of c G (tensions and loads divided by c, energies multiplied by c) -- through both
``state.evaluate`` and ``basis.build_basis``, to round-off.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from softdrop_cli.numerics.fft import real_fft
from softdrop_cli.physics import layer
from softdrop_cli.physics.basis import BasisSettings, build_basis, load_coefficients
from softdrop_cli.physics.geometry import droplet_arc
from softdrop_cli.physics.state import Grid, Nondim, evaluate
from softdrop_cli.physics.substrate import (UNIFORM, GradedModulus, GradedTension, LayerResponse,
                                            Substrate, UnitResponses, substrate_of)
from softdrop_cli.physics.surface import SingularParts
from softdrop_cli.physics import energy

C = 0.5                                   # the new variant's modulus, in units of the mean G
ND = Nondim(sigma=0.8, k2=1.0, gamma=1.28, area=0.75)


class UniformlyScaled(Substrate):
    """A uniform layer of modulus C G, written against the interface only."""

    amplitude = C - 1.0
    model = "full"
    kind = "shear_modulus"

    def _scaled(self, nd):
        return replace(nd, sigma=nd.sigma / C, gamma=nd.gamma / C)

    def respond(self, g, nd, loads, *, rheology=None, shift=0.0, volume=False, work_check=True,
                warm=None, solver_tol=1e-13):
        sc = self._scaled(nd)
        ld = loads.scaled(1.0 / C)
        t_hat, n_hat = ld.transforms(g.s)
        u_hat, w_hat = layer.surface_response(g.s, t_hat, n_hat, sc.sigma, sc.kappa)
        parts = SingularParts.from_loads(ld, sc.sigma, sc.kappa, g.p_normal, g.p_tangential)
        e_el = C * energy.elastic_energy_boundary(g.ds, g.s, t_hat, n_hat, u_hat, w_hat,
                                                  sc.sigma, sc.kappa, ld, g.nk)
        return LayerResponse(loads, t_hat * C, n_hat * C, u_hat, w_hat, parts, nd.sigma, e_el)

    def unit_responses(self, g, nd, loads, *, settings=None, warm=None):
        sc = self._scaled(nd)
        base = UNIFORM.unit_responses(g, sc, [ld.scaled(1.0 / C) for ld in loads])
        return UnitResponses(base.items, lambda p: C * base.energy_of(p), None, nd.sigma, 0)


def test_uniform_and_zero_amplitude_are_the_uniform_layer():
    """No gradient work when a = 0: None and a zero amplitude give the uniform variant."""
    prof = np.tanh
    assert substrate_of(None) is UNIFORM
    assert substrate_of(GradedTension(0.0, prof)) is UNIFORM
    assert substrate_of(GradedModulus(0.0, prof)) is UNIFORM
    graded = GradedModulus(0.2, prof, "full")
    assert substrate_of(graded) is graded
    assert graded.uses_load_bases and not GradedTension(0.1, prof).uses_load_bases


def test_a_new_variant_through_evaluate_is_the_rescaled_uniform_layer():
    grid = Grid(2048, 64)
    fac = lambda n: real_fft(n)           # noqa: E731
    new = evaluate(ND, 1.5, 1.7, grid, fac, graded=UniformlyScaled())
    ref = evaluate(replace(ND, sigma=ND.sigma / C, gamma=ND.gamma / C), 1.5, 1.7, grid, fac,
                   kink_tension=ND.sigma)
    assert new.w == pytest.approx(ref.w, rel=1e-12, abs=1e-14 * np.max(np.abs(ref.w)))
    for name in ("energy_elastic", "energy_solid", "energy_liquid", "work_of_loads"):
        assert getattr(new, name) == pytest.approx(C * getattr(ref, name), rel=1e-11), name


def test_a_new_variant_through_a_load_basis_is_the_rescaled_uniform_layer():
    fac = lambda n: real_fft(n)           # noqa: E731
    settings = BasisSettings(1024, 32, None)
    new = build_basis(ND, UniformlyScaled(), 0.9, settings, fac)
    ref = build_basis(replace(ND, sigma=ND.sigma / C, gamma=ND.gamma / C), None, 0.9,
                      replace(settings, kink_tension=ND.sigma), fac)
    arc = droplet_arc(1.5, 1.7, ND.area, ND.gamma)
    c = load_coefficients(1.5, 1.7, ND.gamma, arc.pressure)
    e_new = new.energies(c)
    e_ref = ref.energies(c / C)
    assert e_new[0] == pytest.approx(C * e_ref[0], rel=1e-11)       # E_el
    assert e_new[1] == pytest.approx(C * e_ref[1], rel=1e-11)       # E_solid (tension sigma)


def test_a_new_energy_functional_is_one_row(monkeypatch):
    """A functional added to ``functionals.FUNCTIONALS`` alone is minimised by the static
    solver: E_total - W/2 (the quadratic solid energy's stored part, by Clapeyron) must lie
    between the paper's functional and F = E_total - W at the same state, and its uniform
    stationary symmetric angle between theirs (paper 96.387 deg > F 94.761 deg on 1 kPa); like
    F it curves down along the asymmetry there, which the solver reports in its own words."""
    import math

    from softdrop_cli.physics import functionals
    from softdrop_cli.physics.params import StaticScene
    from softdrop_cli.physics.statics import solve_equilibrium

    row = functionals.Functional("half_work", "E_total - W/2",
                                 lambda el, so, li, w, ld: (el + so + li) - 0.5 * w,
                                 uses_work=True)
    monkeypatch.setitem(functionals.FUNCTIONALS, "half_work", row)
    state = evaluate(ND, 1.6, 1.6, Grid(2048, 64), lambda n: real_fft(n))
    assert state.functional("half_work") == pytest.approx(
        0.5 * (state.functional("paper") + state.functional("free_energy")), rel=1e-14)
    base = StaticScene(50e-6, 1000.0, 0.04, 1.0, 600 * math.pi * 1e-12, 0.064)
    angles = {}
    for name in ("paper", "half_work"):
        st = solve_equilibrium(replace(base, energy_functional=name), tolerance=1e-4)
        assert st.status == ("ok" if name == "paper" else "unstable"), st.message
        angles[name] = math.degrees(st.theta_left_rad)
    assert "E_total - W/2 curves down" in st.message
    assert 94.761 < angles["half_work"] < angles["paper"] - 0.1
