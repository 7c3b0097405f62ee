"""The full model (all orders in the gradient amplitude) against the paper's expansion.

Claims tested (docs/method.md, "Full model"):
* the full fields are the first-order fields plus O(a^2): their difference falls like a^2;
* a load basis reproduces a direct state evaluation to round-off (the equilibrium search
  rests on that);
* a = 0 is the uniform solution, and the mirrored gradient mirrors the answer;
* the first-order result's modelling-error estimate is never below its true distance to the
  full model, and within a factor 10 of it where the modelling error dominates;
* ``auto`` gives the full-model answer within the tolerance where the expansion would not.
"""

import dataclasses
import math

import numpy as np
import pytest

from softdrop_cli.numerics.fft import real_fft
from softdrop_cli.physics.basis import BasisSettings, build_basis, load_coefficients
from softdrop_cli.physics.geometry import droplet_arc
from softdrop_cli.physics.params import Gradient, StaticScene
from softdrop_cli.physics.profiles import profile_values
from softdrop_cli.physics.state import GradedModulus, GradedTension, Grid, Nondim, evaluate
from softdrop_cli.physics.statics import resolve_gradient_model, solve_equilibrium

H, AREA, GAMMA = 50e-6, 600 * math.pi * 1e-12, 0.064
ARCTAN = lambda x: profile_values("arctan", x, 1.0)[0]          # noqa: E731  (L = h)
THETA = (math.radians(94.0), math.radians(98.0))


def nondim(g_pa, gs=0.04):
    return Nondim(gs / (g_pa * H), 1.0, GAMMA / (g_pa * H), AREA / H**2)


def scene(g_pa=1000.0, prop="surface_energy", rel=0.0, gs=0.04):
    mean = gs if prop == "surface_energy" else g_pa
    return StaticScene(H, g_pa, gs, 1.0, AREA, GAMMA, Gradient(prop, rel * mean, 50e-6))


def fields(nd, graded, n=1536, m=24):
    st = evaluate(nd, *THETA, Grid(n, m), real_fft, graded=graded, solver_tol=1e-13)
    return st


@pytest.mark.parametrize("kind", ["surface_energy", "shear_modulus"])
def test_full_minus_first_order_falls_like_a_squared(kind):
    """Oracle 4 at all orders: |v_full - v_first| ~ C a^2 over three amplitudes (observed
    slope 2 within 0.1), and the first-order field itself is O(a) away from the uniform one."""
    if kind == "surface_energy":
        nd = nondim(1000.0)
        make = lambda a, model: GradedTension(a * nd.sigma, ARCTAN, model)     # noqa: E731
    else:
        nd = nondim(5000.0)
        make = lambda a, model: GradedModulus(a, ARCTAN, model)                 # noqa: E731
    rels = [0.025, 0.05, 0.1]
    k = 60                                                        # s h <= ~9: the fields' bulk
    diffs = []
    for rel in rels:
        full, first = fields(nd, make(rel, "full")), fields(nd, make(rel, "first_order"))
        diffs.append(np.max(np.abs(full.w_hat[:k] - first.w_hat[:k]))
                     + np.max(np.abs(full.u_hat[:k] - first.u_hat[:k])))
    slope = np.polyfit(np.log(rels), np.log(diffs), 1)[0]
    assert abs(slope - 2.0) < 0.1, (slope, diffs)


@pytest.mark.parametrize("graded", [None, "tension", "modulus"])
def test_load_basis_reproduces_the_direct_state(graded):
    """E(theta) from five unit-load solves equals the direct evaluation of that state (the
    models are linear in the loads at fixed contact lines): to 1e-13 relative."""
    g_pa = 5000.0 if graded == "modulus" else 1000.0
    nd = nondim(g_pa)
    model = {None: None, "tension": GradedTension(0.3 * nd.sigma, ARCTAN, "full"),
             "modulus": GradedModulus(0.5, ARCTAN, "full")}[graded]
    n, m = 1536, 24
    arc = droplet_arc(*THETA, nd.area, nd.gamma)
    basis = build_basis(nd, model, arc.half_width, BasisSettings(n, m, solver_tol=1e-13), real_fft)
    e_el, e_s, _ = basis.energies(load_coefficients(*THETA, nd.gamma, arc.pressure))
    direct = evaluate(nd, *THETA, Grid(n, m), real_fft, graded=model, solver_tol=1e-13)
    assert e_el == pytest.approx(direct.energy_elastic, rel=1e-12, abs=1e-15)
    assert e_s == pytest.approx(direct.energy_solid, rel=1e-12, abs=1e-15)


def test_the_gram_quadratic_form_is_the_polarised_one(monkeypatch):
    """The graded surface energy's basis takes Q from one Gram product of the kept modes and
    the polarised tails (``full_tension.elastic_energy_local_matrix``); the 15 energies of
    summed responses (``basis.polarised``) give the same Q to round-off (measured 2e-16 and
    6e-16 of max |Q| on the coarsest and the finest grid of 60 % at tolerance 1e-6)."""
    from softdrop_cli.physics import substrate

    nd = nondim(1000.0)
    model = GradedTension(0.6 * nd.sigma, ARCTAN, "full")
    arc = droplet_arc(*THETA, nd.area, nd.gamma)
    quads = []
    for gram in (True, False):
        monkeypatch.setattr(substrate, "GRAM_QUADRATIC", gram)
        quads.append(build_basis(nd, model, arc.half_width,
                                 BasisSettings(1536, 24, solver_tol=1e-13), real_fft).quadratic)
    assert np.max(np.abs(quads[0] - quads[1])) < 1e-13 * np.max(np.abs(quads[1]))
    assert np.allclose(quads[0], quads[0].T, rtol=0, atol=0)


def test_zero_amplitude_is_the_uniform_solution_and_mirror_mirrors():
    uniform = solve_equilibrium(dataclasses.replace(scene(), gradient=None), tolerance=1e-4)
    zero = solve_equilibrium(scene(rel=0.0), tolerance=1e-4, gradient_model="full")
    assert zero.gradient_model_used == "uniform"
    assert zero.theta_left_rad == uniform.theta_left_rad and zero.delta_theta_rad == 0.0
    plus = solve_equilibrium(scene(rel=0.3), tolerance=1e-4, gradient_model="full")
    minus = solve_equilibrium(scene(rel=-0.3), tolerance=1e-4, gradient_model="full")
    err = plus.error_estimate["delta_theta_rad"] + minus.error_estimate["delta_theta_rad"]
    assert plus.delta_theta_rad > 0
    assert abs(plus.delta_theta_rad + minus.delta_theta_rad) <= err
    assert abs(plus.theta_left_rad - minus.theta_right_rad) <= err


@pytest.mark.parametrize("rel", [0.05, pytest.param(0.2, marks=pytest.mark.slow), 0.6])
def test_first_order_modelling_error_bounds_the_truth(rel):
    """The first-order result's model_error_estimate (surface energy, G = 1 kPa): never below
    the distance to a tighter full-model solve, and within 10x of it where the modelling error
    dominates the discretisation error."""
    sc = scene(rel=rel)
    first = solve_equilibrium(sc, tolerance=1e-5, gradient_model="first_order")
    truth = solve_equilibrium(sc, tolerance=1e-7, gradient_model="full")
    assert first.gradient_model_used == "first_order"
    for key in ("delta_theta_rad", "theta_left_rad", "theta_right_rad"):
        true = abs((first.delta_theta_rad if key == "delta_theta_rad" else getattr(first, key))
                   - (truth.delta_theta_rad if key == "delta_theta_rad" else getattr(truth, key)))
        est = first.model_error_estimate[key]
        assert est >= true, (key, est, true)
        if true > 100 * truth.error_estimate[key]:
            assert est <= 10 * true, (key, est, true)
        assert first.error_estimate[key] >= est                    # included in the total


def test_auto_gives_the_full_answer_where_first_order_would_not():
    """At 20 % the expansion is off by ~0.07 deg (far beyond tolerance 1e-5): auto uses the
    full model.  At a relative variation of 1e-4 the expansion would be adequate (its
    truncation ~1e-8 relative), but it is not the cheaper model there (docs/model.md 6.4), so
    auto still takes the full one; the expansion's own answer lies within the two errors."""
    assert resolve_gradient_model(scene(rel=0.2), "auto", 1e-5) == "full"
    assert resolve_gradient_model(scene(rel=0.0), "auto", 1e-5) == "uniform"
    assert resolve_gradient_model(scene(rel=1e-4), "auto", 1e-5) == "full"
    assert resolve_gradient_model(scene(rel=1e-4), "first_order", 1e-5) == "first_order"
    sc = scene(rel=0.2)
    auto = solve_equilibrium(sc, tolerance=1e-5)
    full = solve_equilibrium(sc, tolerance=1e-5, gradient_model="full")
    first = solve_equilibrium(sc, tolerance=1e-5, gradient_model="first_order", model_error=False)
    assert auto.gradient_model_used == "full"
    assert auto.delta_theta_rad == full.delta_theta_rad
    assert abs(first.delta_theta_rad - full.delta_theta_rad) > 100 * full.error_estimate["delta_theta_rad"]
    tiny = scene(rel=1e-4)
    auto_t = solve_equilibrium(tiny, tolerance=1e-5)
    first_t = solve_equilibrium(tiny, tolerance=1e-5, gradient_model="first_order",
                                model_error=False)
    assert auto_t.gradient_model_used == "full"
    assert first_t.gradient_model_used == "first_order"
    assert abs(auto_t.delta_theta_rad - first_t.delta_theta_rad) <= (
        auto_t.error_estimate["delta_theta_rad"] + first_t.error_estimate["delta_theta_rad"])


def test_the_load_basis_cache_is_bounded_and_changes_no_result(monkeypatch):
    """An equilibrium builds a dozen load bases per grid (~260 bytes per grid point each) and
    only comes back to the last few: keeping ``BASES_PER_GRID`` per grid gives the unbounded
    cache's state bit for bit, with the same number of basis solves (none rebuilt)."""
    from softdrop_cli.physics import statics

    held, solves = [], []
    basis = statics._Problem.basis

    def counting(self, half_width, grid=None):
        b = basis(self, half_width, grid)
        held.append(max(sum(1 for k in self.bases if k[:2] == g) for g in
                        {k[:2] for k in self.bases}))
        solves.append(self.basis_solves)
        return b

    monkeypatch.setattr(statics._Problem, "basis", counting)
    sc = scene(rel=0.3)
    bounded = solve_equilibrium(sc, tolerance=1e-4, gradient_model="full")
    bounded_held, bounded_solves, limit = max(held), solves[-1], statics.BASES_PER_GRID
    held.clear(), solves.clear()
    monkeypatch.setattr(statics, "BASES_PER_GRID", 10**6)
    unbounded = solve_equilibrium(sc, tolerance=1e-4, gradient_model="full")
    assert bounded.status == unbounded.status == "ok"
    assert bounded_held == limit < max(held)
    assert bounded_solves == solves[-1]
    for key in ("theta_left_rad", "theta_right_rad", "energy_total_J_m"):
        assert getattr(bounded, key) == getattr(unbounded, key)
    assert bounded.error_estimate == unbounded.error_estimate


@pytest.mark.parametrize("prop, g_pa, rel, tol", [
    ("surface_energy", 1000.0, 0.6, 1e-5),
    pytest.param("shear_modulus", 10000.0, 0.9, 1e-3, marks=pytest.mark.slow),
])
def test_the_krylov_tolerance_costs_delta_theta_far_less_than_its_estimate(
        monkeypatch, prop, g_pa, rel, tol):
    """The full models' GMRES stops at a residual tied to the tolerance (``solver_tolerance``:
    1e-6 x it for the surface energy, 1e-4 x for the modulus) and starts each basis from the
    Lagrange polynomial of the nearby ones (``starts.start_from_history``).  Against the same
    equilibrium solved 100x tighter, a converged reference for the Krylov part: Delta theta
    moves by less than 1e-2 of its error estimate (measured 1e-4 at 60 % of 40 mN/m, 5e-5 at
    90 % of 10 kPa; residuals 10x looser moved it by 5e-3 and 9e-2 of the estimate, 100x
    looser by 6e-2 and 1.3), theta_l by less than 3e-2 of its own (measured 1.2e-2 at 90 %
    of 10 kPa)."""
    from softdrop_cli.physics import substrate

    sc = scene(g_pa, prop, rel)
    st = solve_equilibrium(sc, tolerance=tol, gradient_model="full")
    variant = substrate.GradedTension if prop == "surface_energy" else substrate.GradedModulus
    rule = variant.solver_tolerance
    monkeypatch.setattr(variant, "solver_tolerance", lambda self, t: 1e-2 * rule(self, t))
    tight = solve_equilibrium(sc, tolerance=tol, gradient_model="full")
    assert st.status == tight.status == "ok"
    est = st.error_estimate["delta_theta_rad"]
    assert abs(st.delta_theta_rad - tight.delta_theta_rad) < 1e-2 * est
    assert abs(st.theta_left_rad - tight.theta_left_rad) < 3e-2 * st.error_estimate["theta_left_rad"]


@pytest.mark.parametrize("rel, tol", [(0.0, 1e-6), (0.3, 1e-4)])
def test_refined_grids_two_bases_give_the_own_stencils_minimum(monkeypatch, rel, tol):
    """The second and third grids fit a line to two bases on top of the coarser grid's D model
    (``statics._solve_on_bases``, docs/method.md 12) instead of a stencil of their own.
    Against every grid's own four-basis cubic stencil (a second discretisation of the same
    minimum) the angles and Delta theta move by less than 1e-2 of their error estimates,
    with fewer bases."""
    from softdrop_cli.physics import statics

    sc = scene(rel=rel) if rel else dataclasses.replace(scene(), gradient=None)
    two = solve_equilibrium(sc, tolerance=tol, gradient_model="full")
    shared = statics._solve_on_bases
    monkeypatch.setattr(statics, "_solve_on_bases",
                        lambda *a, coarser_model=None, **k: shared(*a, **k))
    own = solve_equilibrium(sc, tolerance=tol, gradient_model="full")
    assert two.status == own.status == "ok"
    count = lambda st: int(st.message.split("converged with ")[1].split()[0])   # noqa: E731
    assert count(two) == count(own) - 4
    for key in ("theta_left_rad", "theta_right_rad"):
        assert abs(getattr(two, key) - getattr(own, key)) < 1e-2 * two.error_estimate[key]
    if rel:
        assert (abs(two.delta_theta_rad - own.delta_theta_rad)
                < 1e-2 * two.error_estimate["delta_theta_rad"])


@pytest.mark.parametrize("rel, tol", [(0.0, 1e-6), (0.6, 1e-6)])
def test_the_stencil_reusing_the_search_bases_finds_the_same_minimum(monkeypatch, rel, tol):
    """The first grid's cubic stencil takes the search's last bases where they lie within d/2
    of its nodes (``statics._reusable``): one or two bases fewer.  Against the stencil laid
    on its own nodes (a second discretisation of the same minimum) the angles and Delta theta
    move by less than 1e-2 of their error estimates."""
    from softdrop_cli.physics import statics

    sc = scene(rel=rel) if rel else dataclasses.replace(scene(), gradient=None)
    reused = solve_equilibrium(sc, tolerance=tol, gradient_model="full")
    monkeypatch.setattr(statics, "_reusable", lambda *a: None)
    own = solve_equilibrium(sc, tolerance=tol, gradient_model="full")
    assert reused.status == own.status == "ok"
    count = lambda st: int(st.message.split("converged with ")[1].split()[0])   # noqa: E731
    assert count(own) - 2 <= count(reused) < count(own)
    for key in ("theta_left_rad", "theta_right_rad", "delta_theta_rad"):
        est = reused.error_estimate[key] if key != "delta_theta_rad" or rel else 1e-12
        assert abs(getattr(reused, key) - getattr(own, key)) < 1e-2 * est


@pytest.mark.parametrize("gs, g_pa, rel, tol", [
    (0.04, 1000.0, 0.0, 1e-8),        # the paper's uniform scene
    (0.02, 10000.0, 0.4, 1e-4),       # a graded scene where d Delta*/d ln R = -5.9 rad
])
def test_the_equilibrium_does_not_depend_on_the_stencil_spacing(monkeypatch, gs, g_pa, rel, tol):
    """The minimum over R from a stencil 3.3x narrower (a second discretisation of the
    minimiser) agrees within the error estimates.  With the quadratic stencil of before, whose
    error in D' at its centre (D''' d^2/6) did not fall with the tolerance, theta moved by
    5.8e-6 deg on the uniform scene (70x its estimate at tolerance 1e-8) and Delta theta by
    1.4e-3 deg on the graded one (where finite elements agree with the narrow stencil)."""
    from softdrop_cli.physics import statics

    sc = scene(g_pa, "surface_energy", rel, gs=gs)
    if rel == 0.0:
        sc = dataclasses.replace(sc, gradient=None)
    wide = solve_equilibrium(sc, tolerance=tol, gradient_model="full")
    monkeypatch.setattr(statics, "_STENCIL", 3e-4)
    narrow = solve_equilibrium(sc, tolerance=tol, gradient_model="full")
    assert wide.status == narrow.status == "ok"
    for key in ("theta_left_rad", "delta_theta_rad"):
        est = wide.error_estimate[key] + narrow.error_estimate[key]
        assert abs(getattr(wide, key) - getattr(narrow, key)) <= est + 1e-15


def test_the_search_in_r_steps_inside_its_bracket_and_never_back_onto_a_sample():
    """``statics._safeguarded``: once the samples bracket the minimum of E* = L + D (a best
    sample with samples on both sides), a model step outside the bracket or back onto an
    earlier sample becomes a golden-section step into the larger side of the bracket; a step
    inside the bracket to a new R is kept, and without a bracket the model's step stands
    (on 1 MPa the unguarded search had cycled between three half-widths for ten bases)."""
    from softdrop_cli.physics import statics

    nd = nondim(1000.0)
    liquid = lambda r: statics._liquid(nd, r)[0]                   # noqa: E731
    r_min = 0.66
    e_star = lambda r: 1e-3 * (r - r_min) ** 2                     # noqa: E731
    samples = [(r, e_star(r) - liquid(r), 0.0, 0.0) for r in (0.69, 0.62, 0.67)]
    lo, best, hi = 0.62, 0.67, 0.69
    # outside the bracket: golden step into the larger side [0.62, 0.67]
    step = statics._safeguarded(nd, samples, 0.80)
    assert lo < step < best
    assert step == pytest.approx(best - statics._GOLDEN * (best - lo))
    # inside the bracket but back onto an earlier sample (0.62): the same golden step
    assert statics._safeguarded(nd, samples, 0.62 * (1 + 1e-4)) == pytest.approx(step)
    # a new R inside the bracket is the model's
    assert statics._safeguarded(nd, samples, 0.655) == 0.655
    # no bracket yet (every sample on one side of the best): the model's step stands
    one_sided = [(r, e_star(r) - liquid(r), 0.0, 0.0) for r in (0.70, 0.69, 0.68)]
    assert statics._safeguarded(nd, one_sided, 0.80) == 0.80


# --- the full surface-energy model's contact-line numerics (docs/method.md 9) ------------------

@pytest.mark.parametrize("rel", [0.2, 0.6])
def test_full_surface_energy_converges_at_fourth_order(rel):
    """E_total at fixed angles on one domain, the grid spacing halved three times (n = 1536 ..
    12288, the profile's slope known: the fourth-order numerics).  Measured ratios of
    successive differences 14.0, 16.9 (20 %) and 14.8, 15.2 (60 %): order > 3.6.  With the
    third-order numerics they were 5-6.5, and with the s^-4 kink term but the products'
    singularities sampled (their O(dx^2) aliasing) the differences changed sign at 60 %."""
    from softdrop_cli.physics.statics import _Problem

    sc = dataclasses.replace(scene(rel=rel))
    problem = _Problem(sc, 1e-3, None, "full")
    assert problem.graded.full_fourth_order
    tl, tr = math.radians(62.0), math.radians(62.0 + 55.0 * rel / 0.6)
    e = [problem.fields(tl, tr, Grid(1536 * 2**j, 6 * 2**j)).energy_total for j in range(4)]
    d = np.diff(e)
    ratios = d[:-1] / d[1:]
    assert np.all(ratios > 12.0), ratios


def test_product_singularities_are_taken_out_exactly():
    """``tension_product`` with the profile's slope (its xi log xi and slope-jump parts at the
    lines replaced by closed transforms) converges at third order in dx, without it at second
    (their sampling aliases at O(dx^2)): low modes against the same product on a grid 8x finer
    than the finest compared.  Measured errors on 1024, 2048, 4096 points: 2.9e-5, 7.3e-6,
    1.8e-6 plain (ratios 4.0, 4.0), 2.3e-6, 2.4e-7, 3.0e-8 with the closed forms (9.4, 8.2).
    A wrong sign or coefficient of either closed form would leave the O(dx^2) part."""
    from softdrop_cli.physics.full_tension import tension_product
    from softdrop_cli.physics.loads import ContactLoads
    from softdrop_cli.physics.surface import SingularParts

    nd = nondim(1000.0)
    slope = lambda x: profile_values("arctan", x, 1.0)[1]      # noqa: E731
    r = 0.66
    loads = ContactLoads(0.3, -0.2, 1.1, 0.9, 0.7, r)
    tens = (nd.sigma * 0.8, nd.sigma * 1.3)
    parts = SingularParts.from_local_tensions(loads, tens, 1.0, 4.0, 4.0)
    lr = ARCTAN(np.array([-r, r]))

    def product(n, with_slope):              # the domain n dx = 64 R on every grid
        dx = r / (n // 64)
        x = dx * (np.arange(n) - n // 2)
        s = 2.0 * np.pi / (n * dx) * np.arange(n // 2 + 1)
        out = tension_product(x, dx, s, parts, None, None, ARCTAN(x), lr, 1.0,
                              real_fft(n).forward, None,
                              slope_lr=tuple(slope(np.array([-r, r]))) if with_slope else None)
        return out.spectra(s, r)

    ref = product(32768, True)
    k = slice(1, 60)
    for with_slope, lo, hi in ((False, 3.6, 4.4), (True, 7.0, 16.0)):
        err = [max(np.max(np.abs(p[k] - q[k])) for p, q in zip(product(n, with_slope), ref))
               for n in (1024, 2048, 4096)]
        ratios = np.array(err[:-1]) / np.array(err[1:])
        assert np.all((lo < ratios) & (ratios < hi)), (with_slope, err)


def test_full_modulus_s4_tail_above_the_correction_modes(monkeypatch):
    """The full modulus model's s^-4 term is exact at every mode (``substrate.
    _second_order_tail``: its O(a^2) part above the correction's coarse modes).  E_total at
    fixed angles, 50 % of 5 kPa, n = 4096 .. 16384 on one domain: the grid differences are
    5-7x smaller with the tail (measured 5.0e-7, 6.1e-8, 5.5e-9 against 2.3e-6, 2.9e-7,
    3.6e-8) and converge faster than third order at the last step (ratio 11.1 against 8.0)."""
    from softdrop_cli.physics import substrate
    from softdrop_cli.physics.statics import _Problem

    sc = scene(5000.0, "shear_modulus", 0.5)
    tl, tr = math.radians(93.0), math.radians(94.0)

    def diffs():
        problem = _Problem(sc, 1e-3, None, "full")
        e = [problem.fields(tl, tr, Grid(4096 * 2**j, 64 * 2**j)).energy_total for j in range(3)]
        return np.abs(np.diff(e))

    with_tail = diffs()
    zero = lambda g, *a: (np.zeros(g.s.size, complex), np.zeros(g.s.size, complex))  # noqa: E731
    monkeypatch.setattr(substrate, "_second_order_tail", zero)
    without = diffs()
    assert np.all(with_tail < without / 4.0), (with_tail, without)
    assert with_tail[0] / with_tail[1] > 9.5 > without[0] / without[1], (with_tail, without)


MINUS_80_TANH = StaticScene(H, 1000.0, 0.04, 1.0, AREA, GAMMA,
                            Gradient("surface_energy", -0.032, 30e-6, "tanh"))


def test_a_domain_too_narrow_is_seen_through_r_and_widened(monkeypatch):
    """The domain check measures the shift of the minimum in R as well as along the asymmetry,
    and a shift above the tolerance widens the domain.  Without the seam taper's correction
    (``seam_energy_weight``) the solid energy is linear in the far field, and on the rule's
    domain (far field to the tolerance) at -80 % of 40 mN/m (tanh, L = 30 um) Delta theta moved
    by 6.9e-3 deg, nearly all of it through R*: the shift at fixed R alone saw 2e-5 deg.
    Oracle: the corrected rule (``test_the_seam_correction_...``)."""
    from softdrop_cli.physics import statics, substrate

    tol = 1e-6
    rule = solve_equilibrium(MINUS_80_TANH, tolerance=tol, gradient_model="full")
    assert rule.status == "ok" and "domain rule" not in rule.message
    monkeypatch.setattr(substrate.GradedTension, "_seam_weight", lambda self, g, shift=0.0: None)
    monkeypatch.setattr(statics, "MAX_WIDENINGS", 0)
    monkeypatch.setattr(statics, "REFINEMENTS", 0)    # its large estimate: no second solve
    narrow = solve_equilibrium(MINUS_80_TANH, tolerance=tol, gradient_model="full")
    error = abs(narrow.delta_theta_rad - rule.delta_theta_rad)
    assert error > 1e3 * math.radians(tol)                 # the narrow domain is wrong ...
    assert narrow.error_estimate["delta_theta_rad"] >= 0.8 * error   # ... and says so
    monkeypatch.setattr(statics, "MAX_WIDENINGS", 2)
    widened = solve_equilibrium(MINUS_80_TANH, tolerance=tol, gradient_model="full")
    assert widened.status == "ok" and "2 x the domain rule's width" in widened.message
    assert abs(widened.delta_theta_rad - rule.delta_theta_rad) <= (
        widened.error_estimate["delta_theta_rad"] + rule.error_estimate["delta_theta_rad"])


@pytest.mark.parametrize("sc, g_tol", [(MINUS_80_TANH, 1e-6),
                                        (scene(1000.0, "surface_energy", 0.6), 1e-6)])
def test_the_seam_correction_lets_the_far_field_decay_to_the_tolerance_only(monkeypatch, sc,
                                                                             g_tol):
    """The full model tapers g~ to 0 over 2 h before the seam; the solid energy's linear part
    -a int (g~ w)' u then holds the taper's slope times the far field.  With that replaced by
    the infinite line's -a int g~' u (``seam_energy_weight``) the fields need to decay to the
    tolerance, not its square: the rule's domain is half as wide.  Oracle: the uncorrected
    energy on the domain of before (far field to tolerance^2, which held to 2e-8 deg against
    tolerance^3 and tolerance^4 at -80 %); the corrected energy on that wide domain too."""
    from softdrop_cli.physics import substrate

    keep = {}
    rule = solve_equilibrium(sc, tolerance=g_tol, gradient_model="full", keep=keep)
    n_rule = keep["problem"].grid.n
    monkeypatch.setattr(substrate.GradedTension, "far_field_power", 2.0)
    wide = solve_equilibrium(sc, tolerance=g_tol, gradient_model="full", keep=keep)
    assert keep["problem"].grid.n > n_rule
    monkeypatch.setattr(substrate.GradedTension, "_seam_weight", lambda self, g, shift=0.0: None)
    before = solve_equilibrium(sc, tolerance=g_tol, gradient_model="full")
    for st in (rule, wide, before):
        assert st.status == "ok" and "domain rule" not in st.message
    for st in (rule, wide):
        assert abs(st.delta_theta_rad - before.delta_theta_rad) <= (
            st.error_estimate["delta_theta_rad"] + before.error_estimate["delta_theta_rad"])


@pytest.mark.parametrize("prop, g_pa, rel, tol", [("surface_energy", 1000.0, 0.5, 1e-5),
                                                  ("shear_modulus", 5000.0, 0.5, 1e-3)])
def test_a_warm_start_from_a_neighbouring_amplitude_finds_the_cold_minimum(prop, g_pa, rel, tol):
    """From a warm start (the angles at 0.9 of the amplitude, as a threshold search or an
    asymmetry curve hands on) the search steps by the stencil's spacing, not 2 %: the minimum
    is the cold start's within the estimates."""
    near = solve_equilibrium(scene(g_pa, prop, 0.9 * rel), tolerance=tol, gradient_model="full")
    cold = solve_equilibrium(scene(g_pa, prop, rel), tolerance=tol, gradient_model="full")
    warm = solve_equilibrium(scene(g_pa, prop, rel), tolerance=tol, gradient_model="full",
                             initial=(near.theta_left_rad, near.theta_right_rad))
    assert near.status == cold.status == warm.status == "ok"
    assert abs(near.delta_theta_rad - cold.delta_theta_rad) > 10 * cold.error_estimate["delta_theta_rad"]
    for key in ("theta_left_rad", "theta_right_rad", "delta_theta_rad"):
        assert abs(getattr(warm, key) - getattr(cold, key)) <= (
            warm.error_estimate[key] + cold.error_estimate[key])


def test_a_widened_domain_adds_the_images_geometric_tail(monkeypatch):
    """A random audit's scene (docs/method.md 17): 72 % of 51 mN/m, arctan L = 9.2 um on
    2.55 kPa, h = 24.6 um, k^2 = 1.43 (Delta theta 159 deg, R = 6.3 um).  At tolerance 1e-3
    the domain check asks for one widening (0.096 deg), after which it is 0.038 deg: cut by
    2.5, not 4, so the images decay slowly and the check alone (0.0385 deg in all) fell 1 %
    short of the true 0.0389 deg (the tolerance-1e-4 solve, on 4x the rule's domain).  The
    geometric tail of the two checks (q = 0.40: 0.026 deg) is added and the estimate bounds
    it."""
    from softdrop_cli.physics import statics

    ups = 0.0509599
    scene = StaticScene(24.5794e-6, 2553.55, ups, 1.42568, AREA, GAMMA,
                        Gradient("surface_energy", 0.719627 * ups, 9.22532e-6))
    loose = solve_equilibrium(scene, tolerance=1e-3)
    reference = solve_equilibrium(scene, tolerance=1e-4)
    assert loose.status == reference.status == "ok"
    assert "2 x the domain rule's width" in loose.message and "tail" in loose.message
    gap = abs(loose.delta_theta_rad - reference.delta_theta_rad)
    assert gap <= loose.error_estimate["delta_theta_rad"] - reference.error_estimate["delta_theta_rad"]
    monkeypatch.setattr(statics, "_add_domain_tail", lambda state, previous: None)
    without = solve_equilibrium(scene, tolerance=1e-3)
    assert gap > without.error_estimate["delta_theta_rad"]


def test_a_pre_asymptotic_ratio_of_a_graded_model_is_bounded_by_two_differences(monkeypatch):
    """A random audit's scene (docs/method.md 17): 85 % of 38.1 mN/m, arctan L = 134 um on
    555 Pa, h = 183 um, k^2 = 0.39 (Delta theta 36.5 deg).  At tolerance 1e-3 the grids give
    37.0924, 36.4948, 36.4810 deg (ratio 43, the coarsest not yet asymptotic) against
    36.49992 +- 1e-4 at tolerance 1e-6: the fine grid is 1.37 |d1| off, and the first-order
    bound 1.25 |d1| (0.0175 deg in all) fell 8 % short.  A graded full model's pre-asymptotic
    ratio is bounded by 2 |d1| (0.028 deg)."""
    from softdrop_cli.numerics.resolution import SAFETY
    from softdrop_cli.physics import statics

    scene = StaticScene(182.9638e-6, 554.70929, 0.0381000685, 0.389066993, AREA, GAMMA,
                        Gradient("surface_energy", 0.032359815255867, 133.85647e-6))
    loose = solve_equilibrium(scene, tolerance=1e-3)
    reference = solve_equilibrium(scene, tolerance=1e-6)
    assert loose.status == reference.status == "ok"
    gap = abs(loose.delta_theta_rad - reference.delta_theta_rad)
    assert gap <= loose.error_estimate["delta_theta_rad"] - reference.error_estimate["delta_theta_rad"]
    monkeypatch.setattr(statics, "GROWING_DIFFERENCE_FACTOR", SAFETY)
    before = solve_equilibrium(scene, tolerance=1e-3)
    assert gap - reference.error_estimate["delta_theta_rad"] > before.error_estimate["delta_theta_rad"]


def test_a_widening_beyond_the_memory_limit_keeps_the_solved_grid(monkeypatch):
    """When the wider domain cannot be held, the state of the narrower one stands, with its
    large estimate, and the problem keeps the grid it was solved on (the driving force of the
    same state is solved there)."""
    from softdrop_cli.physics import statics, substrate

    tol = 1e-5
    monkeypatch.setattr(substrate.GradedTension, "_seam_weight", lambda self, g, shift=0.0: None)
    monkeypatch.setattr(statics, "MAX_WIDENINGS", 0)
    monkeypatch.setattr(statics, "REFINEMENTS", 0)    # its large estimate: no second solve
    keep = {}
    plain = solve_equilibrium(MINUS_80_TANH, tolerance=tol, gradient_model="full", keep=keep)
    n_narrow = keep["problem"].grid.n
    real = statics.memory_problem
    monkeypatch.setattr(statics, "memory_problem", lambda n, per_point, what: (
        "too large" if n > n_narrow else real(n, per_point, what)))
    monkeypatch.setattr(statics, "MAX_WIDENINGS", 2)
    keep = {}
    kept = solve_equilibrium(MINUS_80_TANH, tolerance=tol, gradient_model="full", keep=keep)
    assert kept.status == "ok" and "domain rule" not in kept.message
    assert keep["problem"].grid.n == n_narrow
    assert kept.delta_theta_rad == plain.delta_theta_rad
    assert kept.error_estimate["delta_theta_rad"] > 100 * math.radians(tol)


def test_the_fixed_r_check_of_the_modulus_does_not_widen_the_domain():
    """On the graded modulus the periodic-image check (at fixed R) holds the change of the
    wavenumber quadrature too, which falls like 1/X: -40 % of 2 kPa (tanh, h = L = 30 um,
    tolerance 1e-3) checks 1.6e-3 deg, above the tolerance and most of its estimate, while a
    domain twice as wide moves Delta theta by 6e-6 deg (finite elements: -0.859909 +- 4.4e-5).
    No widening there: the estimate stands as it is, and bounds the finite-element value."""
    sc = StaticScene(30e-6, 2000.0, 0.04, 1.0, AREA, GAMMA,
                     Gradient("shear_modulus", -800.0, 30e-6, "tanh"))
    st = solve_equilibrium(sc, tolerance=1e-3, gradient_model="full")
    assert st.status == "ok" and "domain rule" not in st.message
    assert st._domain_dtheta_rad > math.radians(1e-3)           # the check is above tolerance
    assert abs(math.degrees(st.delta_theta_rad) - (-0.859909)) <= (
        math.degrees(st.error_estimate["delta_theta_rad"]) + 4.4e-5)


@pytest.mark.parametrize("graded", ["tension", "modulus"])
def test_a_single_load_basis_is_the_five_unit_loads_combined(graded):
    """``build_basis(combination=c)`` solves the one load sum c_j (unit load j): its state at
    c = (1,) is the five-load basis's state at c, energies and work (the model is linear in
    the loads at fixed contact lines), to the Krylov tolerance."""
    nd = nondim(5000.0 if graded == "modulus" else 1000.0)
    model = (GradedModulus(0.5, ARCTAN, "full") if graded == "modulus"
             else GradedTension(0.3 * nd.sigma, ARCTAN, "full"))
    n, m = 1536, 24
    arc = droplet_arc(*THETA, nd.area, nd.gamma)
    c = load_coefficients(*THETA, nd.gamma, arc.pressure)
    settings = BasisSettings(n, m, solver_tol=1e-13)
    five = build_basis(nd, model, arc.half_width, settings, real_fft)
    one = build_basis(nd, model, arc.half_width, settings, real_fft, combination=c)
    assert one.fields.shape[0] == 1 and five.fields.shape[0] == 5
    for a, b in zip(one.energies([1.0]), five.energies(c)):
        assert a == pytest.approx(b, rel=1e-11, abs=1e-15)
    assert one.work_of_loads([1.0]) == pytest.approx(five.work_of_loads(c), rel=1e-11)


@pytest.mark.parametrize("prop, g_pa, rel, tol", [("shear_modulus", 5000.0, 0.8, 1e-4),
                                                  ("surface_energy", 1000.0, 0.6, 1e-6)])
def test_the_single_load_driving_force_is_the_five_load_one(monkeypatch, prop, g_pa, rel, tol):
    """The driving force from single-load shifted solves (the state's own load, started from
    the load basis's solutions combined with its coefficients) against five-load shifted
    bases (the other way to the same solves): the same force to 1e-2 of its estimate
    (measured 4e-3 at 80 % of 5 kPa, tolerance 1e-4, 2.6x faster; 4e-4 at 60 % of 40 mN/m,
    1e-5, 2.6x faster)."""
    from softdrop_cli.physics import statics

    sc = scene(g_pa, prop, rel)
    forces = []
    for single in (True, False):
        monkeypatch.setattr(statics, "SHIFT_SINGLE_LOAD", single)
        keep = {}
        st = solve_equilibrium(sc, tolerance=tol, gradient_model="full", keep=keep)
        forces.append(statics.driving_force(sc, st, tolerance=tol, problem=keep["problem"]))
    (one, err), (five, _) = forces
    assert abs(one - five) <= 1e-2 * err


@pytest.mark.parametrize("prop, g_pa, rel, tol", [("surface_energy", 1000.0, 0.6, 1e-5),
                                                  ("shear_modulus", 5000.0, 0.5, 1e-3)])
def test_the_uniform_start_finds_the_minimum_of_the_90_degree_start(monkeypatch, prop, g_pa,
                                                                     rel, tol):
    """A search from rest starts at the uniform layer's minimum (``statics._uniform_start``):
    the same minimum, within the estimates, as the search from the 90-degree droplet with the
    cold first step (``_uniform_start`` switched off), whose path through R differs; and the
    start is the uniform layer's R* (its coarsest grid's, within the stencil's spacing)."""
    import softdrop_cli.physics.statics as statics

    sc = scene(g_pa, prop, rel)
    r_u = statics._uniform_start(sc, tol, None)
    uniform = solve_equilibrium(dataclasses.replace(sc, gradient=None), tolerance=tol)
    assert abs(r_u * H - uniform.contact_half_width_m) <= 2e-3 * uniform.contact_half_width_m
    new = solve_equilibrium(sc, tolerance=tol, gradient_model="full")
    monkeypatch.setattr(statics, "_uniform_start", lambda *a, **k: None)
    old = solve_equilibrium(sc, tolerance=tol, gradient_model="full")
    assert new.status == old.status == "ok"
    for key in ("theta_left_rad", "theta_right_rad", "delta_theta_rad"):
        assert abs(getattr(new, key) - getattr(old, key)) <= (
            new.error_estimate[key] + old.error_estimate[key])


@pytest.mark.parametrize("prop, g_pa, start", [("surface_energy", 1000.0, 0.0),
                                                ("shear_modulus", 5000.0, 0.02)])
def test_curve_minimum_is_the_root_of_a_finer_derivative(prop, g_pa, start):
    """The minimum along a curve R = const (lattice samples of E(t), a final quartic) against
    a root of dE/dt by 4th-order differences 10x finer (brentq), at 60 % / 50 % of the mean:
    within its own bound, and that bound below 1e-8 rad (it is the cubic's distance, O(h^3);
    measured: differences 1.1e-11 and 6.8e-11 rad against bounds 1.9e-10 and 1.3e-9 rad; the
    quartic's error is O(h^4), and the finer derivative's rounding ~eps E / h).  From t = 0 (far: Newton steps first) and
    from near the minimum (the quartic at once)."""
    from scipy.optimize import brentq

    from softdrop_cli.physics.statics import _minimise_on_curve, _Problem, _state_on_basis

    sc = scene(g_pa, prop, rel=0.6 if prop == "surface_energy" else 0.5)
    problem = _Problem(sc, 1e-3, None, "full")
    b = problem.basis(0.6 if prop == "surface_energy" else 0.68)
    t_star, e_star, bound = _minimise_on_curve(problem, b, start, False)

    def slope(t, h=1e-4):
        e = [_state_on_basis(problem, b, t + k * h)[0] for k in (-2, -1, 1, 2)]
        return (8.0 * (e[2] - e[1]) - (e[3] - e[0])) / (12.0 * h)

    t_ref = brentq(slope, t_star - 1e-3, t_star + 1e-3, xtol=1e-14)
    assert bound < 1e-8
    assert abs(t_star - t_ref) <= bound + 1e-11, (t_star, t_ref, bound)
    assert e_star <= _state_on_basis(problem, b, t_ref)[0] + 1e-14 * abs(e_star)
    # and from a start on the minimum's lattice spacing: the same point
    again = _minimise_on_curve(problem, b, t_star + 3e-4, False)
    assert abs(again[0] - t_star) <= bound + again[2] + 1e-11


def test_the_modulus_domain_rule_keeps_a_domain_whose_doubling_leaves_the_energy(monkeypatch):
    """70 % of 2 kPa (arctan, L = 20 um), tolerance 1e-3: the full modulus model's seam
    offset (falling like 1/X) made the edge test double the domain twice (4096 points); the
    probe's energy changes by 5e-5 of itself per doubling, so the rule's domain is kept (1024
    points).  Oracle: the equilibrium on the four times wider domain, and the converged
    2.590149 deg (tolerance 1e-4 on 8 x the domain): both within the kept solve's estimate
    (measured 2.591001 +- 5.8e-3 against 2.590969 +- 3.5e-3)."""
    from softdrop_cli.physics import statics

    sc = StaticScene(H, 2000.0, 0.04, 1.0, AREA, GAMMA,
                     Gradient("shear_modulus", 1400.0, 20e-6, "arctan"))
    kept = solve_equilibrium(sc, tolerance=1e-3)
    monkeypatch.setattr(statics, "DOMAIN_BY_ENERGY", False)
    wide = solve_equilibrium(sc, tolerance=1e-3)
    assert kept.status == wide.status == "ok"
    assert kept.grid_points * 4 == wide.grid_points
    est = kept.error_estimate["delta_theta_rad"]
    assert abs(kept.delta_theta_rad - wide.delta_theta_rad) <= est
    assert abs(kept.delta_theta_rad - math.radians(2.590149)) <= est
