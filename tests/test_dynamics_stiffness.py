"""The moving droplet on a stiffness gradient (docs/model.md 9 with G~; ``physics.stiffness_moving``).

Oracles: the static stiffness solver (v -> 0: a separate code path, ``stiffness``), the uniform
travelling layer with a rescaled modulus (a constant g~ is a uniform modulus change, exact to all
orders; the O(a) model must agree to O(a^2)), the rate of work of the applied loads (the full
dissipation, to O(a^2)), the small-v power law (b -> 1/n) and symmetry (the mirror image).
The tolerances come from the convergence runs quoted in each test.
"""

import dataclasses
import math

import numpy as np
import pytest

from softdrop_cli.numerics.fft import real_fft
from softdrop_cli.physics import stiffness_moving as SM
from softdrop_cli.physics.dynamics import TravellingDroplet, droplet_velocity, power_law_fit
from softdrop_cli.physics.params import Gradient, StaticScene
from softdrop_cli.physics.profiles import profile_values
from softdrop_cli.physics.state import GradedModulus, Grid, Nondim, Rheology, evaluate
from softdrop_cli.physics.statics import _Problem, solve_equilibrium

H, G, UPS, GAMMA, AREA = 50e-6, 5000.0, 0.04, 0.064, 600 * math.pi * 1e-12
ND = Nondim(UPS / (G * H), 1.0, GAMMA / (G * H), AREA / H**2)
THETA = (math.radians(95.0), math.radians(97.0))
GRID = Grid(2**13, 152)                 # the tolerance-1e-4 grid of this scene
N = 2.0 / 3.0
# these tests hold the first-order travelling model against its oracles (the full moving model:
# tests/test_dynamics_full.py)
FO = dict(gradient_model="first_order", model_error=False)


def discretisation_error(res):
    """The speed's discretisation error: its error estimate less the first-order modelling
    bound that it also carries (docs/model.md 9)."""
    return res.error_estimate["velocity_m_s"] - res.model_error_estimate["velocity_m_s"]
L_PROFILE = 1.0                         # L = h = 50 um, the paper's


def arctan(x):
    return profile_values("arctan", x, L_PROFILE)[0]


def constant(x):
    return np.ones_like(x)


def state(a, tau=None, profile=arctan, shift=0.0, **kw):
    rh = None if tau is None else Rheology(tau, N)
    return evaluate(ND, *THETA, GRID, real_fft, graded=GradedModulus(a, profile), rheology=rh,
                    shift=shift, fields=False, **kw)


def release(a, tau=None, step=1e-3):
    """-dE_total/dX by the central difference in X (as ``TravellingDroplet``)."""
    return -(state(a, tau, shift=step).energy_total - state(a, tau, shift=-step).energy_total) / (2 * step)


def test_slow_limit_is_the_static_stiffness_state():
    """v -> 0: [Eel_moving] with G~ tends to the static volume form of ``stiffness`` (another code
    path: real modulus, its own tails), and so does the release rate.  What is left at
    tau = 1e-30 is the static solver's O(s^-4) g~' tail terms, which the moving one omits: 1.1e-7
    of the energy on this grid (1.4e-8 on 2^14, third order in dx) and 3e-9 of the release
    rate (they hardly depend on X)."""
    a = 0.6
    static, slow = state(a), state(a, 1e-30)
    assert slow.energy_elastic == pytest.approx(static.energy_elastic, rel=2e-7)
    assert slow.energy_total == pytest.approx(static.energy_total, rel=2e-7)
    assert release(a, 1e-30) == pytest.approx(release(a), rel=1e-8)
    assert 0 < slow.drag_paper < 1e-18


@pytest.mark.parametrize("tau", [1e-3, 0.1])
def test_uniform_modulus_change_agrees_to_second_order(tau):
    """g~ = 1 makes G = (1 + a) G everywhere: exactly the uniform travelling layer in units of
    (1 + a) G (tensions and loads / (1 + a), energies x (1 + a)).  The O(a) model (truncated
    fields, G kept whole) must differ at O(a^2): slope 2 of the log-log fit over a = 0.025..0.2
    (measured 2.01-2.06) for the elastic energy, the dissipation and the solid surface energy,
    with the coefficients measured (1.3, 0.24, 0.85 of a^2) bounded by 2 a^2.  Without the O(a)
    tails of the drag the dissipation's slope was 0.76 at tau = 0.1."""
    amps = np.array([0.025, 0.05, 0.1, 0.2])
    errs = []
    for a in amps:
        st = state(a, tau, constant)
        f = 1.0 + a
        ex = evaluate(Nondim(ND.sigma / f, ND.k2, ND.gamma / f, ND.area), *THETA, GRID, real_fft,
                      rheology=Rheology(tau, N), fields=False)
        errs.append([st.energy_elastic / (f * ex.energy_elastic) - 1,
                     st.drag_paper / (f * ex.drag_paper) - 1,
                     st.energy_solid / (f * ex.energy_solid) - 1])
    errs = np.abs(np.array(errs))
    for j in range(3):
        slope = np.polyfit(np.log(amps), np.log(errs[:, j]), 1)[0]
        assert slope == pytest.approx(2.0, abs=0.15), (j, slope)
        assert np.all(errs[:, j] < 2.0 * amps**2), j


def test_work_rate_of_the_loads_is_the_full_dissipation_to_second_order():
    """Oracle 7 with G~: the rate of work of the loads, less the frozen state's non-dissipative
    part, equals 2 D.  The remainder is the O(a^2) of truncated fields: measured
    0.054 a^2 at tau = 0.1 (a = 0.05 .. 0.4); asserted as slope 2 and a bound of 0.1 a^2."""
    amps = np.array([0.05, 0.1, 0.2, 0.4])
    rel = np.array([abs(s.drag_work / (2 * s.drag_paper) - 1)
                    for s in (state(a, 0.1, work_check=True) for a in amps)])
    slope = np.polyfit(np.log(amps), np.log(rel), 1)[0]
    assert slope == pytest.approx(2.0, abs=0.15)
    assert np.all(rel < 0.1 * amps**2)
    assert math.isnan(state(0.1, 0.1, work_check=False).drag_work)   # only when asked for


def test_graded_dissipation_positive_and_small_v_power_law():
    """D > 0 over 16 decades of v, and ~ v^n at small v (the non-dissipative rate of the frozen
    state, ~ ∬ G'|eps|^2, is excluded: with it the drag tended to a constant)."""
    taus = np.logspace(-14, 2, 9)
    drags = np.array([state(0.6, t).drag_paper for t in taus])
    assert np.all(drags > 0) and np.all(np.isfinite(drags))
    small = taus < 1e-9
    slope = np.polyfit(np.log(taus[small]), np.log(drags[small]), 1)[0]
    assert slope == pytest.approx(N, abs=2e-3)


def test_energy_depends_on_position_only_through_the_gradient():
    """The G~ term is what drives the droplet: release ∝ a at small a (odd in a, the cubic
    correction 1e-3 relative at a = 0.05), and nonzero at every speed."""
    f1, f2, fm = release(0.05, 1e-4), release(0.1, 1e-4), release(-0.05, 1e-4)
    assert fm == pytest.approx(-f1, rel=5e-3)
    assert f2 / f1 == pytest.approx(2.0, rel=2e-2)
    assert release(0.1, 1.0) != 0.0


SCENE = StaticScene(H, G, UPS, 1.0, AREA, GAMMA, Gradient("shear_modulus", 0.7 * G, 50e-6))


def test_release_rate_insensitive_to_the_time_step_on_a_stiffness_gradient():
    """The paper's one-sided [Erelease] with Delta t = 1e-4, 1e-3, 1e-2 s against the central
    difference at the same v (tested bound as for the surface-energy gradient)."""
    problem = _Problem(SCENE, 1e-3, None)
    drop = TravellingDroplet(problem, *THETA, N, 2.0)
    v = 1e-7
    tau = v * 0.03 / H
    central, _ = drop.balance(tau)
    for dt in (1e-4, 1e-3, 1e-2):
        assert drop.force_one_sided(tau, v * dt / H) == pytest.approx(central, rel=1e-3), dt


def test_stiffness_velocity_balance_conventions_and_mirror():
    """Above the threshold the droplet moves: release = dissipation at v, the work-rate check
    within the O(a^2) bound above (0.1 a^2), the paper's convention 2^(1/n) faster at small v,
    and the mirror image (same static state, mirrored) the other way at the same speed."""
    # the moving droplet is the first-order model: its static state too
    st = solve_equilibrium(SCENE, tolerance=1e-3, gradient_model="first_order", model_error=False)
    full = droplet_velocity(SCENE, relaxation_time_s=0.03, exponent=N, tolerance=1e-3, static=st, **FO)
    paper = droplet_velocity(SCENE, relaxation_time_s=0.03, exponent=N, tolerance=1e-3,
                             dissipation="paper", static=st, **FO)
    assert full.status == paper.status == "moving", full.message
    assert full.energy_release_rate_W_m == pytest.approx(full.dissipation_W_m, rel=1e-6)
    assert full.dissipation_work_rate_W_m == pytest.approx(full.dissipation_W_m, rel=0.1 * 0.7**2)
    assert paper.velocity_m_s / full.velocity_m_s == pytest.approx(2 ** (1 / N), rel=2e-2)
    assert 0 < discretisation_error(full) < 1e-2 * full.velocity_m_s
    mirror_scene = dataclasses.replace(SCENE, gradient=dataclasses.replace(SCENE.gradient,
                                                                           amplitude=-0.7 * G))
    mirror_state = dataclasses.replace(st, theta_left_rad=st.theta_right_rad,
                                       theta_right_rad=st.theta_left_rad)
    back = droplet_velocity(mirror_scene, relaxation_time_s=0.03, exponent=N, tolerance=1e-3,
                            static=mirror_state, **FO)
    assert back.direction == -full.direction
    assert back.velocity_m_s == pytest.approx(full.velocity_m_s, rel=1e-6)


@pytest.mark.slow           # 24 s; the surface-energy b -> 1/n runs by default (test_dynamics)
def test_stiffness_exponent_tends_to_one_over_n():
    """Oracle 8 for the stiffness gradient: at small gradients (release ∝ a, dissipation ∝ v^n)
    v ∝ slope^b with b -> 1/n = 1.5 (measured 1.4996 +- 0.0002 at 2-8 % on 5 kPa; the paper's
    1.51 is for its moving range, reported by ``softdrop report``).  The threshold is set to 0 to
    probe below it."""
    slopes, speeds = [], []
    for rel in (0.02, 0.04, 0.08):
        sc = dataclasses.replace(SCENE, gradient=dataclasses.replace(SCENE.gradient, amplitude=rel * G))
        res = droplet_velocity(sc, relaxation_time_s=0.03, exponent=N, tolerance=1e-3,
                               threshold_deg=0.0, **FO)
        assert res.status == "moving" and res.direction == 1, res.message
        slopes.append(2 * rel * G / (math.pi * 50e-6))
        speeds.append(res.velocity_m_s)
    b, b_err, _ = power_law_fit(slopes, speeds)
    assert abs(b - 1.5) < 0.01 and b_err < 0.01


@pytest.mark.parametrize("g_pa,t_v,n", [(2e3, 0.03, N),
                                        pytest.param(20e3, 0.03, N, marks=pytest.mark.slow),  # 42 s
                                        (5e3, 1e-6, N),
                                        pytest.param(5e3, 1e3, N, marks=pytest.mark.slow),
                                        pytest.param(5e3, 0.03, 0.1, marks=pytest.mark.slow),
                                        (5e3, 0.03, 0.9)])
def test_stiffness_velocity_hard_cases(g_pa, t_v, n):
    """Soft and stiff means, relaxation times and exponents at the ends of their ranges: a finite
    speed with an error estimate, or a pinned / no_root status with a message."""
    sc = dataclasses.replace(SCENE, shear_modulus_Pa=g_pa,
                             gradient=dataclasses.replace(SCENE.gradient, amplitude=0.8 * g_pa))
    res = droplet_velocity(sc, relaxation_time_s=t_v, exponent=n, tolerance=1e-3, **FO)
    assert res.status in ("moving", "pinned", "no_root"), res.message
    if res.status == "moving":
        assert math.isfinite(res.velocity_m_s) and res.velocity_m_s > 0
        assert 0 < discretisation_error(res) < 0.1 * res.velocity_m_s
    else:
        assert res.message


def test_observed_order_in_dx_and_z_nodes():
    """Knob convergence (oracle 9) at tau = 1e-3, a = 0.6 on the same domain: successive
    differences over n = 2^11 .. 2^14 give the observed order (measured: release rate 1.84,
    dissipation 1.70, elastic energy 3.3; a difference in X converges like the energy's
    position-dependent error, second order); asserted with margin plus an absolute bound on the
    finest difference."""
    def run(n_pow):
        grid = Grid(2**n_pow, 38 * 2 ** (n_pow - 11))

        def one(shift):
            return evaluate(ND, *THETA, grid, real_fft, graded=GradedModulus(0.6, arctan),
                            rheology=Rheology(1e-3, N), shift=shift, fields=False)
        mid = one(0.0)
        force = -(one(1e-3).energy_total - one(-1e-3).energy_total) / 2e-3
        return np.array([force, mid.drag_paper, mid.energy_elastic])

    vals = np.array([run(p) for p in (11, 12, 13, 14)])
    diffs = np.abs(np.diff(vals, axis=0)) / np.abs(vals[-1])
    orders = -np.polyfit(np.log(2.0) * np.arange(3), np.log(diffs), 1)[0]
    assert orders[0] > 1.6 and orders[1] > 1.5 and orders[2] > 2.8, orders
    # measured 6.5e-5, 7.0e-7, 2.6e-9
    assert diffs[-1, 0] < 1.5e-4 and diffs[-1, 1] < 1.5e-6 and diffs[-1, 2] < 1e-8, diffs[-1]


def test_z_nodes_converged_in_the_moving_correction():
    """16 Gauss nodes more than the default (``stiffness.default_nz``) change the O(a) energy and
    dissipation coefficients by < 1e-12 relative: the log-graded z rule of the static solver
    is at round-off for the travelling layer too (tau = 0.1: (s tau)^n ~ 20 at the cut)."""
    from softdrop_cli.physics.geometry import droplet_arc
    from softdrop_cli.physics.loads import ContactLoads
    from softdrop_cli.physics.stiffness import default_nz

    arc = droplet_arc(*THETA, ND.area, ND.gamma)
    n, m = 2**12, 76
    dx = arc.half_width / m
    loads = ContactLoads.from_angles(*THETA, ND.gamma, arc.pressure, m * dx)
    s = 2 * np.pi / (n * dx) * np.arange(n // 2 + 1)
    x = dx * (np.arange(n) - n // 2)
    rh = Rheology(0.1, N)
    base = SM.moving_stiffness_first_order(x, dx, s, loads, ND, arctan, rh, fft_factory=real_fft)
    more = SM.moving_stiffness_first_order(x, dx, s, loads, ND, arctan, rh, fft_factory=real_fft,
                                           nz=default_nz(s[-1]) + 16)
    for a_, b_ in zip(base.energy_terms + base.drag_terms, more.energy_terms + more.drag_terms):
        assert a_ == pytest.approx(b_, rel=1e-12, abs=1e-14 * abs(base.energy_terms[0]))
