"""The moving droplet at all orders in the gradient (docs/model.md 9.1, docs/method.md 14.1).

Oracles, each independent of the code path under test:

* the first-order travelling model (``perturbation`` loads on the travelling layer, a separate
  code path): the full model minus it falls like a^2 in the energies and the drag, and like a^3
  in the release rate (itself O(a)), with the observed order asserted;
* the full static model through load bases (``basis``, ``statics._energy_shifted``): as v -> 0
  the travelling energy and release rate tend to the static ones;
* mirror symmetry: the mirrored gradient moves the droplet the other way at the same speed;
* the rate of work of the tractions equals the full dissipation (to the Krylov residual); for
  a graded modulus, the discrete full model's power balance on its solved modes (to round-off);
* the velocity: auto picks the full model, a first-order request carries its measured
  modelling error, and a hard case at 95 % of the mean gives a speed with an error or a status.
"""

import dataclasses
import math

import numpy as np
import pytest

from softdrop_cli.numerics.fft import real_fft
from softdrop_cli.physics.dynamics import TravellingDroplet, droplet_velocity
from softdrop_cli.physics.geometry import droplet_arc
from softdrop_cli.physics.loads import ContactLoads
from softdrop_cli.physics.params import Gradient, StaticScene
from softdrop_cli.physics.profiles import profile_values
from softdrop_cli.physics.state import (GradedModulus, GradedTension, Grid, GridSetup, Nondim, Rheology,
                                        evaluate, kink_widths)
from softdrop_cli.physics.stiffness import default_nz
from softdrop_cli.physics.stiffness_moving import moving_stiffness_first_order
from softdrop_cli.physics.statics import _energy_shifted, _Problem

H, G, UPS, GAMMA, AREA = 50e-6, 1000.0, 0.04, 0.064, 600 * math.pi * 1e-12
ND = Nondim(UPS / (G * H), 1.0, GAMMA / (G * H), AREA / H**2)
THETA = (math.radians(94.0), math.radians(98.0))
GRID = Grid(2**12, 4 * round(2**12 * 0.66 / 80 / 4))
N = 2.0 / 3.0
SHIFT = 1e-3


def arctan(x):
    return profile_values("arctan", x, 1.0)[0]


def arctan_slope(x):
    return profile_values("arctan", x, 1.0)[1]


def tension_state(rel, model, tau, shift=0.0, theta=THETA, grid=GRID, sign=1.0):
    graded = GradedTension(sign * rel * ND.sigma, arctan, model)
    return evaluate(ND, *theta, grid, real_fft, rheology=Rheology(tau, N), graded=graded,
                    shift=shift, warm={}, solver_tol=1e-13)


def force(rel, model, tau):
    plus, minus = (tension_state(rel, model, tau, sgn * SHIFT) for sgn in (1, -1))
    return -(plus.energy_total - minus.energy_total) / (2 * SHIFT)


def test_full_moving_tension_minus_first_order_is_second_order():
    """Full minus first order, travelling at tau = 1e-3: energy and drag differences ~ a^2,
    release-rate difference ~ a^3 (measured slopes 2.00, 2.00 and 3.0-3.1 over 2-8 %)."""
    rels = np.array([0.02, 0.04, 0.08])
    d_e, d_d, d_f = [], [], []
    for rel in rels:
        full, first = (tension_state(rel, m, 1e-3) for m in ("full", "first_order"))
        d_e.append(abs(full.energy_total - first.energy_total))
        d_d.append(abs(full.drag_paper - first.drag_paper))
        d_f.append(abs(force(rel, "full", 1e-3) - force(rel, "first_order", 1e-3)))
    for diffs, order, band in ((d_e, 2.0, 0.1), (d_d, 2.0, 0.1), (d_f, 3.0, 0.25)):
        slope = np.polyfit(np.log(rels), np.log(diffs), 1)[0]
        assert abs(slope - order) < band, (order, slope, diffs)


def test_full_moving_tension_tends_to_full_static():
    """v -> 0 at 40 %: the travelling storage energy tends to the static full model's elastic
    energy (``elastic_energy_local``: the same body sum, but the kink functions' tail instead
    of the local half-spaces'; the two differ at O(dx^4): 2.5e-6, 1.6e-7, 7.9e-9, 6.8e-10 on
    2^11..2^14 points at tau = 1e-14), and the release rate to the static driving force through
    the load bases (another code path).  With the fourth-order contact-line numerics (the
    profile's slope given) the force's tail difference is 1.7e-6, 6.9e-7, 6.4e-8 relative on
    the grids of tolerance 1e-4, 1e-5, 1e-6 (m = 16, 20, 36: fourth order)."""
    rel = 0.4
    gr = GradedTension(rel * ND.sigma, arctan, "full", arctan_slope)
    static = evaluate(ND, *THETA, GRID, real_fft, graded=gr, solver_tol=1e-13)
    slow = evaluate(ND, *THETA, GRID, real_fft, graded=gr, solver_tol=1e-13,
                    rheology=Rheology(1e-14, N))
    assert slow.energy_elastic == pytest.approx(static.energy_elastic, rel=3e-7)
    scene = StaticScene(H, G, UPS, 1.0, AREA, GAMMA, Gradient("surface_energy", rel * UPS, 50e-6))
    problem = _Problem(scene, 1e-4, None, "full")
    grid = problem.grid
    drop = TravellingDroplet(problem, *THETA, N, 2.0)
    slow = problem.fields(*THETA, rheology=Rheology(1e-14, N))
    f_moving = drop.balance(1e-14)[0]
    e_p, e_m = (_energy_shifted(problem, grid, *THETA, sgn * SHIFT) for sgn in (1, -1))
    f_static = -(e_p - e_m) / (2 * SHIFT)
    # measured 1.7e-6 on this tolerance-1e-4 grid (3.7e-7 with the third-order numerics):
    # the O(dx^4) tail difference
    assert f_moving == pytest.approx(f_static, rel=3e-6)
    # and the travelling excess grows like v^n
    excess = [problem.fields(*THETA, rheology=Rheology(t, N)).energy_elastic - slow.energy_elastic
              for t in (1e-10, 1e-8)]
    assert math.log(excess[1] / excess[0]) / math.log(100.0) == pytest.approx(N, abs=0.01)


@pytest.mark.parametrize("tau", [1e-8, 1e-3, 1.0])
def test_full_moving_tension_work_rate_equals_dissipation(tau):
    """The rate of work of the applied loads and of the graded part of the tension terms
    (which works on a frozen gradient) equals the full dissipation 2 [Psolid2] at 60 %: per
    wavenumber to the Krylov residual (measured 1e-12)."""
    st = tension_state(0.6, "full", tau)
    assert st.drag_work == pytest.approx(2.0 * st.drag_paper, rel=1e-10)


def se_scene(rel):
    return StaticScene(H, G, UPS, 1.0, AREA, GAMMA, Gradient("surface_energy", rel * UPS, 50e-6))


def test_velocity_auto_is_full_and_mirrored():
    """At 20 % surface energy ``auto`` solves the full model (static state and motion); the
    loads' work rate equals the dissipation; the mirrored gradient moves the droplet the other
    way as fast (the mirrored scene's own static equilibrium; the travelling state itself is not
    mirror symmetric, v changes sign with it)."""
    auto = droplet_velocity(se_scene(0.2), relaxation_time_s=0.03, exponent=N, tolerance=1e-3)
    assert auto.status == "moving" and auto.gradient_model_used == "full"
    assert auto.static.gradient_model_used == "full"
    # the full model has no modelling error in any of its values (the record's keys all 0)
    assert set(auto.model_error_estimate) == set(auto.error_estimate)
    assert all(v == 0.0 for v in auto.model_error_estimate.values())
    assert 0 < auto.error_estimate["velocity_m_s"] < 1e-2 * auto.velocity_m_s
    assert auto.dissipation_work_rate_W_m == pytest.approx(auto.dissipation_W_m, rel=1e-9)
    back = droplet_velocity(se_scene(-0.2), relaxation_time_s=0.03, exponent=N, tolerance=1e-3)
    assert back.gradient_model_used == "full" and back.direction == -auto.direction
    assert back.velocity_m_s == pytest.approx(auto.velocity_m_s, rel=1e-6)
    # the paper's convention (half the dissipation): 2^(1/n) faster at small v, as first order
    paper = droplet_velocity(se_scene(0.2), relaxation_time_s=0.03, exponent=N, tolerance=1e-3,
                             dissipation="paper", static=auto.static)
    assert paper.gradient_model_used == "full"
    assert paper.velocity_m_s / auto.velocity_m_s == pytest.approx(2 ** (1 / N), rel=2e-2)


def test_full_moving_tension_dissipation_power_law():
    """At small v the full model's dissipation per unit v grows like v^n (so the dissipation
    like v^(1+n)), at 60 %: fitted exponent within 2e-3 of n over tau = 1e-14..1e-10."""
    taus = np.array([1e-14, 1e-12, 1e-10])
    drags = [tension_state(0.6, "full", t).drag_paper for t in taus]
    slope = np.polyfit(np.log(taus), np.log(drags), 1)[0]
    assert slope == pytest.approx(N, abs=2e-3)


@pytest.mark.slow           # 11 s
def test_velocity_first_order_carries_its_measured_model_error():
    """A first-order request at 20 % surface energy reports |first - full| + the full error as
    its modelling error, which covers the true distance (measured: first order 1.8 % slow)."""
    full = droplet_velocity(se_scene(0.2), relaxation_time_s=0.03, exponent=N, tolerance=1e-4,
                            gradient_model="full")
    first = droplet_velocity(se_scene(0.2), relaxation_time_s=0.03, exponent=N, tolerance=1e-4,
                             gradient_model="first_order")
    assert first.gradient_model_used == "first_order"
    gap = abs(first.velocity_m_s - full.velocity_m_s)
    assert 0.005 * full.velocity_m_s < gap < 0.05 * full.velocity_m_s
    model = first.model_error_estimate["velocity_m_s"]
    assert gap <= model <= gap + 2 * full.error_estimate["velocity_m_s"] + 1e-12
    assert first.error_estimate["velocity_m_s"] >= model
    # the resting values too (measured: Delta theta 0.0501 deg off, model 0.0504 deg; the
    # driving force 8.80e-6 N/m off, model 8.82e-6), replacing the a-priori bound in the
    # estimate (there 0.134 rad and 1.8e-4 N/m)
    for key in ("delta_theta_rad", "driving_force_N_m"):
        off = abs(getattr(first, key) - getattr(full, key))
        assert off <= first.model_error_estimate[key] <= off + 2 * full.error_estimate[key]
        assert first.error_estimate[key] >= first.model_error_estimate[key]
    # the a-priori bound (no full solve) is above the measured distance too
    bound = droplet_velocity(se_scene(0.2), relaxation_time_s=0.03, exponent=N,
                             tolerance=1e-4, gradient_model="first_order", model_error=False,
                             static=first.static)
    assert bound.model_error_estimate["velocity_m_s"] > gap


def test_velocity_hard_case_95_percent_surface_energy():
    """95 % of the mean surface energy (the low side's tension is 5 % of the mean): a speed
    with an error estimate from the full model (measured 1.6968 um/s +- 6e-4 relative at
    tolerance 1e-3; static Delta theta 83.798 deg, the FE reference 83.796 +- 0.001)."""
    res = droplet_velocity(se_scene(0.95), relaxation_time_s=0.03, exponent=N, tolerance=1e-3)
    assert res.status == "moving" and res.gradient_model_used == "full", res.message
    assert 0 < res.error_estimate["velocity_m_s"] < 1e-2 * res.velocity_m_s
    assert math.degrees(res.static.delta_theta_rad) == pytest.approx(83.7961, abs=0.01)


@pytest.mark.slow
@pytest.mark.parametrize("t_v,n", [(1e-6, N), (1e3, N), (0.03, 0.1), (0.03, 0.9)])
def test_velocity_hard_cases_95_percent_surface_energy(t_v, n):
    """95 % surface energy with t_v and n at the ends of their ranges: a finite speed with an
    error estimate, or a pinned / no_root status with a message."""
    res = droplet_velocity(se_scene(0.95), relaxation_time_s=t_v, exponent=n, tolerance=1e-3)
    assert res.status in ("moving", "pinned", "no_root"), res.message
    assert res.gradient_model_used == "full"
    if res.status == "moving":
        assert math.isfinite(res.velocity_m_s) and res.velocity_m_s > 0
        assert 0 < res.error_estimate["velocity_m_s"] < 0.1 * res.velocity_m_s
    else:
        assert res.message


# --------------------------------------------------------------------------------------------
# graded modulus
# --------------------------------------------------------------------------------------------

G_STIFF = 5000.0
ND_STIFF = Nondim(UPS / (G_STIFF * H), 1.0, GAMMA / (G_STIFF * H), AREA / H**2)
THETA_STIFF = (math.radians(95.0), math.radians(97.0))
GRID_STIFF = Grid(2**11, 38)


def modulus_state(rel, model, tau, grid=GRID_STIFF, work=False):
    graded = GradedModulus(rel, arctan, model)
    rheology = None if tau is None else Rheology(tau, N)
    return evaluate(ND_STIFF, *THETA_STIFF, grid, real_fft, rheology=rheology, graded=graded,
                    warm={}, solver_tol=1e-11, work_check=work)


def test_full_moving_modulus_minus_first_order_is_second_order():
    """Full minus first order on a stiffness gradient, travelling at tau = 1e-3: the energy and
    drag differences fall like a^2 (measured slopes 2.00 and 2.00 over 2-8 %); the release-rate
    difference like a^3 for a symmetric droplet (measured 3.17, the a^4 term shows at 8 %; with
    unequal angles an
    O(a^2 Delta theta) term competes: d E_2/dX vanishes only by symmetry)."""
    rels = np.array([0.02, 0.04, 0.08])
    d_e, d_d, d_f = [], [], []
    sym = (math.radians(96.0), math.radians(96.0))
    for rel in rels:
        states = {}
        for m in ("full", "first_order"):
            warm = {}
            states[m] = [evaluate(ND_STIFF, *sym, GRID_STIFF, real_fft,
                                  rheology=Rheology(1e-3, N), graded=GradedModulus(rel, arctan, m),
                                  shift=sgn * SHIFT, warm=warm, solver_tol=1e-12)
                         for sgn in (1, -1)]
        (full, full_m), (first, first_m) = states["full"], states["first_order"]
        d_e.append(abs(full.energy_total - first.energy_total))
        d_d.append(abs(full.drag_paper - first.drag_paper))
        force = [-(p.energy_total - q.energy_total) / (2 * SHIFT)
                 for p, q in ((full, full_m), (first, first_m))]
        d_f.append(abs(force[0] - force[1]))
    for diffs, order, band in ((d_e, 2.0, 0.1), (d_d, 2.0, 0.1), (d_f, 3.0, 0.25)):
        slope = np.polyfit(np.log(rels), np.log(diffs), 1)[0]
        assert abs(slope - order) < band, (order, slope, diffs)


def test_full_moving_modulus_tends_to_full_static():
    """v -> 0 at 60 % stiffness: the travelling total energy (volume forms with G(x) on the
    node strains, ``stiffness_moving``) tends to the static full model's (Clapeyron form,
    ``full_modulus``: another code path).  They differ at the discretisation level, measured
    1.2e-5, 2.0e-6, 2.6e-7 relative on 2^10..2^12 points (order 2.8)."""
    static = modulus_state(0.6, "full", None)
    slow = modulus_state(0.6, "full", 1e-14)
    assert slow.energy_total == pytest.approx(static.energy_total, rel=1e-5)
    coarse = Grid(2**10, 20)
    d_fine = abs(slow.energy_total / static.energy_total - 1)
    d_coarse = abs(modulus_state(0.6, "full", 1e-14, coarse).energy_total
                   / modulus_state(0.6, "full", None, coarse).energy_total - 1)
    assert d_coarse / d_fine > 4.0            # measured 6.1: converging, not a model offset


def moving_modulus_force_limit(tolerance):
    """(release rate at v t_v / h = 1e-14, static driving force -dE/dX) of the full model at
    60 % of 5 kPa, both per unit G h on the tolerance's grid."""
    scene = StaticScene(H, G_STIFF, UPS, 1.0, AREA, GAMMA,
                        Gradient("shear_modulus", 0.6 * G_STIFF, 50e-6))
    problem = _Problem(scene, tolerance, None, "full")
    moving = TravellingDroplet(problem, *THETA_STIFF, N, 2.0).balance(1e-14)[0]
    e_p, e_m = (_energy_shifted(problem, problem.grid, *THETA_STIFF, sgn * SHIFT)
                for sgn in (1, -1))
    return moving, -(e_p - e_m) / (2 * SHIFT)


def test_full_moving_modulus_release_rate_tends_to_the_static_driving_force():
    """v -> 0 at 60 % stiffness: the travelling release rate (``stiffness_moving``, its
    shifted profile) tends to the static full model's driving force through the load bases
    (``full_modulus``, another code path): measured 2.5e-4 relative on the tolerance-1e-3
    grid (2048 points), 2.9e-5 on the tolerance-1e-4 one (6144): the difference falls 8.5x
    (order 2.7 in dx), so it is the two paths' discretisation, not a model difference."""
    coarse_moving, coarse_static = moving_modulus_force_limit(1e-3)
    moving, static = moving_modulus_force_limit(1e-4)
    assert coarse_moving == pytest.approx(coarse_static, rel=5e-4)
    assert moving == pytest.approx(static, rel=6e-5)
    assert abs(coarse_moving - coarse_static) > 4.0 * abs(moving - static)


def test_full_moving_modulus_work_rate():
    """The loads' work rate against the full dissipation plus the frozen state's
    non-dissipative rate (docs/model.md 9, choice 3) at 60 %: the first-order model misses it
    at O(a^2) (1.0e-2 measured on this grid); the full model only by its discretisation
    (1.7e-4 measured on 2^11 points, 1.9e-3 on 2^10)."""
    full = modulus_state(0.6, "full", 1e-3, work=True)
    first = modulus_state(0.6, "first_order", 1e-3, work=True)
    miss_full = abs(full.drag_work / (2 * full.drag_paper) - 1)
    miss_first = abs(first.drag_work / (2 * first.drag_paper) - 1)
    assert miss_full < 5e-4 and miss_full < 0.1 * miss_first


def power_balance(rel, model, tau, profile=arctan, grid=Grid(2**10, 19), extra_nz=0):
    """(work, power): the graded part of the loads' work rate per unit v, over the solved
    modes, from the surface displacement; and 2 P(a) from the solved strains in the bulk, both
    in the Galerkin verification mode (``stiffness_moving``, ``galerkin``); ``extra_nz`` z
    nodes beyond the default."""
    arc = droplet_arc(*THETA_STIFF, ND_STIFF.area, ND_STIFF.gamma)
    dx = arc.half_width / grid.m
    loads = ContactLoads.from_angles(*THETA_STIFF, ND_STIFF.gamma, arc.pressure, grid.m * dx)
    setup = GridSetup(grid.n, grid.m, dx, *kink_widths(ND_STIFF, 0.5 * grid.n * dx, grid.m * dx),
                      real_fft)
    corr = moving_stiffness_first_order(
        setup.x, dx, setup.s, loads, ND_STIFF, profile, Rheology(tau, N), fft_factory=real_fft,
        check=True, full_amplitude=rel if model == "full" else None, tol=1e-13, warm={},
        galerkin=True, nz=default_nz(setup.s[-1]) + extra_nz)
    s = setup.s
    t_hat, n_hat = loads.transforms(s)
    rate = -np.imag(t_hat * np.conj(corr.u_hat) + n_hat * np.conj(corr.w_hat)) * s / np.pi
    p1, p2, p3 = corr.frozen_power_terms
    return rel * s[1] * np.sum(rate[1:-1]), 2.0 * rel * (p1 + rel * (p2 + rel * p3))


def ramp(x):
    return profile_values("linear", x, 1.0)[0]


@pytest.mark.parametrize("rel, tau, profile, extra_nz",
                         [(0.2, 1e-3, arctan, 0), (0.95, 1e-6, arctan, 0),
                          (0.95, 10.0, arctan, 0), (-0.9, 1e-3, ramp, 48)])
def test_full_moving_modulus_discrete_power_balance_to_round_off(rel, tau, profile, extra_nz):
    """Power balance of the discrete full model: on the solved modes (no tails) the loads'
    work rate, from the surface displacement, equals 2 P(a), from the strains in the bulk with
    G(x) kept whole, to round-off at every amplitude (measured 1e-14 relative, GMRES to 1e-13):
    the full model solves its equations at all orders.  The first-order field misses it at
    O(a^2) (next test); the production forms' tails and dense products leave a discretisation
    mismatch that converges with the grid (``test_full_moving_modulus_work_rate``).

    A linear ramp's corners put high modes into the eigenstress whose z structure is that of
    the low ones: there the default z rule leaves 3.0e-9 (16 more nodes: 1.5e-12, 48: 5e-15),
    a z-quadrature error of the forms far below any tolerance; the ramp case adds 48 nodes."""
    work, power = power_balance(rel, "full", tau, profile, extra_nz=extra_nz)
    assert work == pytest.approx(power, rel=1e-11, abs=0.0)


def test_first_order_moving_modulus_power_balance_misses_at_second_order():
    """The same balance with the first-order field: the miss is O(a^2) (measured slope 1.98
    over 5-20 %; 3.2e-5 at 20 %), not round-off."""
    rels = np.array([0.05, 0.1, 0.2])
    miss = np.array([abs(np.subtract(*power_balance(r, "first_order", 1e-3))) for r in rels])
    slope = np.polyfit(np.log(rels), np.log(miss), 1)[0]
    assert slope == pytest.approx(2.0, abs=0.1)
    full = abs(np.subtract(*power_balance(0.2, "full", 1e-3)))
    assert full < 1e-6 * miss[-1]


def stiff_scene(rel):
    return StaticScene(H, G_STIFF, UPS, 1.0, AREA, GAMMA,
                       Gradient("shear_modulus", rel * G_STIFF, 50e-6))


@pytest.mark.slow           # ~5 min
def test_stiffness_velocity_full_model_and_mirror():
    """60 % of 5 kPa, tolerance 1e-3: ``auto`` is the full model (static and motion), the
    mirrored gradient moves the droplet the other way at the same speed, and the first-order
    speed differs from it by more than the full model's error (the expansion's modelling
    error, reported by a first-order request)."""
    auto = droplet_velocity(stiff_scene(0.6), relaxation_time_s=0.03, exponent=N,
                            tolerance=1e-3, threshold_deg=0.0)
    assert auto.status == "moving" and auto.gradient_model_used == "full", auto.message
    assert 0 < auto.error_estimate["velocity_m_s"] < 1e-2 * auto.velocity_m_s
    back = droplet_velocity(stiff_scene(-0.6), relaxation_time_s=0.03, exponent=N,
                            tolerance=1e-3, threshold_deg=0.0)
    assert back.direction == -auto.direction
    assert back.velocity_m_s == pytest.approx(auto.velocity_m_s, rel=1e-6)
    first = droplet_velocity(stiff_scene(0.6), relaxation_time_s=0.03, exponent=N,
                             tolerance=1e-3, threshold_deg=0.0, gradient_model="first_order",
                             model_error=False)
    assert abs(first.velocity_m_s - auto.velocity_m_s) > 3 * auto.error_estimate["velocity_m_s"]


@pytest.mark.slow           # ~5 min
def test_stiffness_velocity_hard_case_95_percent():
    """95 % of 5 kPa (the soft side at 5 % of the mean): the full model's static asymmetry is
    below the threshold (FE: 0.158 deg), so the droplet is pinned with a clear status; with
    the threshold at 0 it gives a speed with an error estimate, or a clear status."""
    pinned = droplet_velocity(stiff_scene(0.95), relaxation_time_s=0.03, exponent=N,
                              tolerance=1e-3)
    assert pinned.status == "pinned" and pinned.gradient_model_used == "full"
    assert pinned.message and pinned.velocity_m_s == 0.0
    res = droplet_velocity(stiff_scene(0.95), relaxation_time_s=0.03, exponent=N,
                           tolerance=1e-3, threshold_deg=0.0, static=pinned.static)
    assert res.status in ("moving", "no_root"), res.message
    if res.status == "moving":
        assert 0 < res.error_estimate["velocity_m_s"] < 0.1 * res.velocity_m_s


@pytest.mark.parametrize("rel", [0.2, pytest.param(0.6, marks=pytest.mark.slow)])
def test_driving_force_from_the_static_solves_krylov_solutions_is_the_same_force(rel):
    """``driving_force(problem=...)`` starts its shifted solves from the static equilibrium's
    Krylov solutions (and -X from 2 x(0) - x(+X)): the same force as from a fresh problem, to
    far below its error estimate (the starts change only the Krylov part; measured 6e-3 and
    3e-3 of the estimate at 20 % and 60 %), and cheaper (GMRES products 52 -> 30 and
    77 -> 45)."""
    from softdrop_cli.physics import full_tension
    from softdrop_cli.physics.statics import driving_force, solve_equilibrium

    counts, on = [], [False]
    real = full_tension.gmres_batch

    def counting(*args, **kwargs):
        out = real(*args, **kwargs)
        if on[0]:                            # the force's products only
            counts[-1] += out[0].iterations
        return out

    sc = se_scene(rel)
    full_tension.gmres_batch = counting
    try:
        forces = []
        for reuse in (False, True):
            kept = {} if reuse else None
            st = solve_equilibrium(sc, tolerance=1e-5, gradient_model="full", keep=kept)
            counts.append(0)
            on[0] = True
            forces.append(driving_force(sc, st, tolerance=1e-5,
                                        problem=(kept or {}).get("problem")))
            on[0] = False
    finally:
        full_tension.gmres_batch = real
    (fresh, err), (reused, _) = forces
    assert abs(reused - fresh) < 2e-2 * err
    assert counts[1] < 0.8 * counts[0]


def test_driving_force_error_covers_the_central_differences_own_error():
    """On a short profile (L = 5 um = 0.1 h) the central difference over X = +-1e-3 h has an
    X^2 error of 4.6e-6 of the force, which no grid refinement sees (2.4x the grids' own
    estimate).  Against the same grid's difference over X/4 (its X^2 error 16x smaller, a
    second discretisation of -dE/dX): within the reported error."""
    from softdrop_cli.physics import statics

    sc = StaticScene(H, G, UPS, 1.0, AREA, GAMMA, Gradient("surface_energy", 0.3 * UPS, 5e-6))
    keep = {}
    st = statics.solve_equilibrium(sc, tolerance=1e-5, gradient_model="full", keep=keep)
    assert st.status == "ok", st.message
    problem = keep["problem"]
    force, err = statics.driving_force(sc, st, tolerance=1e-5, problem=problem)
    x = statics.DRIVING_SHIFT / 4.0
    tl, tr = st.theta_left_rad, st.theta_right_rad
    ref = -(_energy_shifted(problem, problem.grid, tl, tr, x)
            - _energy_shifted(problem, problem.grid, tl, tr, -x)) / (2.0 * x)
    ref *= sc.shear_modulus_Pa * sc.thickness_m
    assert 0.0 < err < 1e-4 * abs(force)
    assert abs(force - ref) <= err, (force, ref, err)
