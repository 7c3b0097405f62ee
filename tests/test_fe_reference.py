"""The independent finite-element reference (tests/fe_reference.py) against softdrop and itself.

Tolerances come from the convergence study in fe_reference's docstring (errors measured
against softdrop's uniform solver at tolerance 1e-8, whose own error is ~3e-15 J/m):

* energies fall ~10x per level (err ~ H^3.3); at level 0 |dE_el| = 1.9e-11 J/m,
  |dE_solid| = 3.7e-11 J/m, at level 1 1.9e-12 and 3.5e-12 J/m;
* the equilibrium angle falls ~10x per level too (7.6e-4 deg at level 0, 7.0e-5 at level 1);
* Delta theta converges as H^3.2 on integer levels (60 % surface-energy scene).

Default-run cost ~25 s on 2 cores; the deeper checks are marked slow.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent))

import fe_reference as fr  # noqa: E402
from softdrop_cli.physics.statics import evaluate_state, solve_equilibrium  # noqa: E402

UNIFORM = fr.paper_scene("uniform")
THETA_PAPER_DEG = 96.38723        # softdrop's uniform equilibrium, tolerance 1e-8
E_PAPER = 7.5553122e-6            # J/m


@pytest.fixture(scope="module")
def softdrop_80_100():
    return evaluate_state(UNIFORM, math.radians(80), math.radians(100), tolerance=1e-8)


def test_uniform_energies_match_softdrop_within_fe_error(softdrop_80_100):
    """(a) FE energies of the state (80, 100) deg against softdrop's uniform solver."""
    ref = softdrop_80_100
    coarse = fr.fe_state(UNIFORM, math.radians(80), math.radians(100), level=-1)
    fine = fr.fe_state(UNIFORM, math.radians(80), math.radians(100), level=0)
    e_el = [abs(s.energy_elastic_J_m - ref.energy_elastic_J_m) for s in (coarse, fine)]
    e_so = [abs(s.energy_solid_surface_J_m - ref.energy_solid_surface_J_m) for s in (coarse, fine)]
    e_to = [abs(s.energy_total_J_m - ref.energy_total_J_m) for s in (coarse, fine)]
    # measured at levels -1 / 0: 1.73e-10 / 1.89e-11 (elastic), 3.59e-10 / 3.70e-11 (solid),
    # 1.86e-10 / 1.82e-11 (total): bounds 2x that
    assert e_el[0] < 3.5e-10 and e_el[1] < 4e-11
    assert e_so[0] < 7e-10 and e_so[1] < 8e-11
    assert e_to[1] < 4e-11
    # the error falls with refinement (observed 9-10x per level, err ~ H^3.3): order >= 2.5
    assert math.log2(e_el[0] / e_el[1]) > 2.5 and math.log2(e_so[0] / e_so[1]) > 2.5
    # Clapeyron = (1/2) a(v, v) exactly for a Galerkin solution (round-off); the paper's
    # 2 int G (eps_zz^2 + eps_xz^2) differs by int G div(v) (eps_xx - eps_zz) -> 0
    for s in (coarse, fine):
        assert abs(s.energy_elastic_clapeyron_J_m - s.energy_elastic_J_m) < 1e-18
    assert abs(fine.energy_elastic_volume_J_m - ref.energy_elastic_J_m) < 4e-11
    # ridge heights (m): measured 4.2e-9 / 4.3e-10 at levels -1 / 0
    assert abs(fine.ridge_height_left_m - ref.ridge_height_left_m) < 1e-9
    assert abs(fine.ridge_height_right_m - ref.ridge_height_right_m) < 1e-9


def test_uniform_equilibrium_matches_softdrop():
    """(a) Symmetric equilibrium angle: 96.38723 deg (softdrop); FE level 0 is 7.6e-4 deg low."""
    eq = fr.fe_equilibrium(UNIFORM, level=0, start=(math.radians(96.4), math.radians(96.4)))
    assert abs(math.degrees(eq.theta_left_rad) - THETA_PAPER_DEG) < 1.5e-3
    assert abs(eq.delta_theta_rad) < 1e-9            # mirror-symmetric mesh
    assert abs(eq.state.energy_total_J_m - E_PAPER) < 4e-11   # measured 1.55e-11


def test_delta_theta_converges_with_refinement():
    """(b) 60 % surface-energy gradient (G = 1 kPa): Delta theta on levels -2, -1, 0.

    Measured 55.64152, 55.66193, 55.66417 deg: differences fall 9.1x per level (order 3.2 in
    the element size); the outside FE gave 55.6644 deg, our level 1 55.66440.
    """
    conv = fr.fe_convergence(fr.paper_scene("surface_energy", 0.6), levels=(-2, -1, 0),
                             start=(math.radians(68.0), math.radians(123.7)))
    d = [math.degrees(r.delta_theta_rad) for r in conv.results]
    assert abs(d[2] - d[1]) < 0.25 * abs(d[1] - d[0])
    assert 2.5 < conv.observed_order < 4.5
    assert abs(d[2] - 55.6644) < 1e-3
    assert math.degrees(conv.error_estimate["delta_theta_rad"]) < 1e-3


def test_mirror_symmetry():
    """(c) a -> -a gives Delta theta -> -Delta theta (mesh mirror-symmetric: to the minimiser's
    tolerance, not just to the discretisation error)."""
    guess = (math.radians(86.8), math.radians(106.0))
    plus = fr.fe_equilibrium(fr.paper_scene("surface_energy", 0.2), level=-1, start=guess)
    minus = fr.fe_equilibrium(fr.paper_scene("surface_energy", -0.2), level=-1, start=guess[::-1])
    assert plus.delta_theta_rad > math.radians(10)
    assert abs(plus.delta_theta_rad + minus.delta_theta_rad) < 1e-8
    assert abs(plus.theta_left_rad - minus.theta_right_rad) < 1e-8
    assert abs(plus.state.energy_total_J_m - minus.state.energy_total_J_m) < 1e-16


# ------------------------------------------------------------------------------------------
# deeper checks (make test-all)
# ------------------------------------------------------------------------------------------

@pytest.mark.slow
def test_uniform_equilibrium_order():
    """Uniform equilibrium on levels 0, 1 against softdrop's solve_equilibrium."""
    ref = solve_equilibrium(UNIFORM, tolerance=1e-8)
    conv = fr.fe_convergence(UNIFORM, levels=(0, 1))
    err = [abs(r.theta_left_rad - ref.theta_left_rad) for r in conv.results]
    e_err = [abs(r.state.energy_total_J_m - ref.energy_total_J_m) for r in conv.results]
    assert math.log2(err[0] / err[1]) > 2.5             # measured 3.4
    assert math.degrees(err[1]) < 1.5e-4                 # measured 7.0e-5 deg
    assert e_err[1] < 4e-12                             # measured 1.5e-12 J/m


@pytest.mark.slow
def test_stiffness_delta_theta_converges():
    """50 % stiffness gradient, G = 5 kPa: the outside FE gave 0.9740 deg.

    Measured 0.97391405, 0.97393517, 0.97400724 deg on levels -2, -1, 0 (and 0.9740170 at
    0.5, c = 20): pre-asymptotic (the differences do not fall regularly at these levels), so
    only bounds: all within 2e-4 deg of each other and 1e-4 of 0.9740.
    """
    conv = fr.fe_convergence(fr.paper_scene("stiffness", 0.5), levels=(-2, -1, 0),
                             start=(math.radians(90.19), math.radians(91.165)))
    d = [math.degrees(r.delta_theta_rad) for r in conv.results]
    assert max(d) - min(d) < 2e-4
    assert abs(d[2] - 0.9740) < 1e-4


@pytest.mark.slow
def test_stiffness_mirror_symmetry():
    guess = (math.radians(90.19), math.radians(91.165))
    plus = fr.fe_equilibrium(fr.paper_scene("stiffness", 0.5), level=-1, start=guess)
    minus = fr.fe_equilibrium(fr.paper_scene("stiffness", -0.5), level=-1, start=guess[::-1])
    assert abs(plus.delta_theta_rad + minus.delta_theta_rad) < 1e-8


@pytest.mark.slow
def test_domain_width_insensitive():
    """Lateral half-width R + c h: c = 30 (default) and 40 give the same Delta theta.

    Measured at c = 10, 14, 20, 28: 55.66052, 55.66184, 55.66194003, 55.66193356 deg
    (truncation ~exp(-0.63 c)); c = 30 vs 40: 5.2e-6 deg at level -1, where the far mesh
    differs too (the level -1 discretisation error is ~2e-3 deg).
    """
    scene = fr.paper_scene("surface_energy", 0.6)
    guess = (math.radians(68.0), math.radians(123.7))
    a = fr.fe_equilibrium(scene, level=-1, spec=fr.MeshSpec(domain_c=30.0), start=guess)
    b = fr.fe_equilibrium(scene, level=-1, spec=fr.MeshSpec(domain_c=40.0), start=guess)
    assert abs(math.degrees(a.delta_theta_rad - b.delta_theta_rad)) < 2e-5
