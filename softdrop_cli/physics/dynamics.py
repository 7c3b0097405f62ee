"""Droplet motion on a power-law viscoelastic layer (paper section 3, docs/model.md 9).

The droplet keeps the static equilibrium angles (and R, Pi) found at X = 0 and travels at speed
v; the layer responds with g = G (1 + (i omega t_v)^n), omega = -s v ([complex_gmod],
[uwhat_moving]).  The velocity balances

    release rate  v F(v),  F = -dE/dX           (X the droplet centre relative to the gradient;
                                                 E = E_total [Edef], or the free energy
                                                 E_total - W: ``scene.energy_functional``)
    dissipation   v D(v),  D = c * drag_paper(v)  ([Psolid2] / v; c = 2 for "full" = ∬ tau:eps_dot,
                                                   c = 1 for "paper")

so v drops out of the balance F(v) = D(v), solved for tau = v t_v / h by safeguarded secant steps (``secant_root``)
on log tau over v in [1e-6, 1e4] um/s.  F is a central difference in X of the dynamic total energy
([Eel_moving] + [Esurf]) with the shift applied to the smooth gradient profile g~(x + X) and the
same v on both sides; the paper's one-sided Delta t = 1e-4 s difference [Erelease] is available
(``dt_s``) and tested to agree.  The direction of motion is that of decreasing static energy;
a scene with it along -x is solved as its mirror image.  Below the threshold asymmetry the droplet
is pinned (v = 0, status "pinned"); no balance in the speed range is status "no_root".

Both gradients: a graded surface energy through the O(a) loads of ``perturbation`` on the
travelling layer, a graded modulus through ``stiffness_moving`` ([Eel_moving] and [Psolid2] with
G~ kept; on a stiffness gradient the droplet moves toward the stiffer side in this model).
The bracket: the slow-speed guess tau0 (F / D)^(1/n) +- ``BRACKET`` in log tau when it
brackets the root (the fast end of the range is then never solved), else the whole range;
about 6-8 balances per speed (docs/method.md 14).  The moving fields decay algebraically
beyond the droplet: F and D at the speed found are extrapolated from the coarsest grid with 1,
2 and 4 times its domain to an infinite one, and the speed moved accordingly, where the middle
grid's first doubling agrees that the coarsest grid resolves the change.
"""

from __future__ import annotations

import copy
import dataclasses
import math
import time
from dataclasses import dataclass, field

import numpy as np

from ..numerics.krylov import KrylovNotConverged
from .params import StaticScene
from .state import Grid, Rheology
from .statics import (COARSE_ESTIMATE_FACTOR, MIN_REFINED_TOLERANCE, MODEL_BOUND,
                      REFINE_FACTOR, StaticState, _discretisation_estimate, _Problem,
                      angles_error, driving_force, relative_variation, resolve_gradient_model,
                      solve_equilibrium, state_model_force_error)

DISSIPATION_FACTOR = {"full": 2.0, "paper": 1.0}
SPEED_RANGE_M_S = (1e-12, 1e-2)          # 1e-6 .. 1e4 um/s
SHIFT_STEP = 1e-3                        # central-difference step in X, units of h
BRACKET = 0.2                            # half-width in log tau of the bracket around the guess
# the moving fields' far field decays algebraically (the power-law modulus is |s|^n at s -> 0),
# not exponentially as the domain rule assumes: the balances on the coarsest grid with 2 and 4
# times its domain give the change of F and D per doubling (docs/method.md 14).  A change that
# falls geometrically (ratio below DOMAIN_RATIO_MAX) is extrapolated, its extrapolated tail
# the error; otherwise the 4X value is taken with DOMAIN_TAIL_FACTOR times its last change as
# the error (a tail falling like 1/X).  An extrapolation that would move log v by more than
# DOMAIN_SHIFT_MAX is not made: the whole change is then error
DOMAIN_TAIL_FACTOR = 2.0
DOMAIN_RATIO_MAX = 0.8
DOMAIN_SHIFT_MAX = 0.2
# the coarsest grid's change per doubling is the domain's only where that grid resolves it: on
# a grid of 4 nodes per R the change was 16x the fine grid's (its own discretisation error,
# which moves with the wavenumber spacing), and the extrapolation moved v the wrong way, past
# its estimate.  The middle grid's first doubling checks it: where the two first changes of F
# or D differ by more than DOMAIN_AGREEMENT of the middle grid's, no extrapolation is made
# and the whole change is error (docs/method.md 14)
DOMAIN_AGREEMENT = 0.25


@dataclass
class VelocityResult:
    """Steady droplet speed (SciPy-style record; SI units)."""

    status: str                       # "moving" | "pinned" | "no_root" | "unstable" | "failed"
    message: str
    velocity_m_s: float
    direction: int                    # +1 / -1 along x (0 if pinned or undefined)
    energy_release_rate_W_m: float
    dissipation_W_m: float
    delta_theta_rad: float
    dissipation_convention: str
    error_estimate: dict
    dissipation_work_rate_W_m: float = math.nan   # check: rate of work of the loads = full
    # dissipation (on a stiffness gradient less the frozen state's non-dissipative rate, and to
    # O(a^2): ``stiffness_moving``)
    static: StaticState | None = field(default=None, repr=False)
    n_evaluations: int = 0
    wall_time_s: float = 0.0
    driving_force_N_m: float = math.nan       # -dE_total/dX at rest (statics.driving_force)
    driving_force_error_N_m: float = math.nan
    gradient_model_used: str = "uniform"      # "uniform" | "first_order" | "full"
    model_error_estimate: dict = field(default_factory=dict)   # first order: what the
    # expansion in a neglects (included in error_estimate); zeros for the full model


@dataclass
class RestingState:
    """What a velocity computes at rest, before the droplet moves: the static equilibrium of
    the scene (``model``, the ``gradient_model_used`` of the moving droplet: the two are the
    same model) and its driving force -dE/dX [N/m] with that force's error estimate.  It does
    not depend on the rheology (t_v, n), the dissipation convention or the threshold, so
    velocities that differ only in those share it (``resting_state``;
    ``softdrop_cli.io.static_cache`` stores it between runs)."""

    model: str                        # "uniform" | "first_order" | "full"
    state: StaticState
    driving_force_N_m: float
    driving_force_error_N_m: float


def resting_state(scene: StaticScene, *, model: str, tolerance: float = 1e-8,
                  fft_options: dict | None = None) -> RestingState:
    """The static equilibrium (no modelling error: the moving model's own) and its driving
    force (``statics.driving_force``, whose shifted solves start from the equilibrium's
    Krylov solutions) of ``scene`` with the model ``model`` ("uniform", "first_order" or
    "full", as ``statics.resolve_gradient_model`` gives it)."""
    kept: dict = {}          # the static solve's problem: its Krylov solutions start the force's
    st = solve_equilibrium(scene, tolerance=tolerance, fft_options=fft_options,
                           gradient_model="full" if model == "full" else "first_order",
                           model_error=False, keep=kept)
    force = (math.nan, math.nan)
    if st.status == "ok":
        try:
            force = driving_force(scene, st, tolerance=tolerance, fft_options=fft_options,
                                  problem=kept.pop("problem", None))
        except KrylovNotConverged as exc:     # a status, as the equilibrium's own stall is
            st = copy.copy(st)
            st.status, st.message = "not_converged", f"{st.message}; the driving force: {exc}"
    return RestingState(model, st, float(force[0]), float(force[1]))


def mirrored(scene: StaticScene) -> StaticScene:
    """The mirror image x -> -x: the graded part changes sign (g~ is odd)."""
    grad = scene.gradient
    return dataclasses.replace(scene, gradient=dataclasses.replace(grad, amplitude=-grad.amplitude))


class TravellingDroplet:
    """Force and drag of the droplet at fixed angles as functions of tau = v t_v / h."""

    def __init__(self, problem: _Problem, theta_l: float, theta_r: float, exponent: float,
                 factor: float, shift_step: float = SHIFT_STEP):
        self.problem, self.angles, self.exponent = problem, (theta_l, theta_r), exponent
        self.factor, self.step = factor, shift_step

    def balance(self, tau: float, grid=None, work=False):
        """(F, D): -dE/dX and the dissipation per unit v, nondimensional (units G h); with
        ``work`` also the rate of work of the applied loads per unit v (equal to the full D)."""
        rh = Rheology(tau, self.exponent)
        plus = self.problem.fields(*self.angles, grid, rheology=rh, shift=self.step, work_check=work)
        minus = self.problem.fields(*self.angles, grid, rheology=rh, shift=-self.step, work_check=work)
        fn = self.problem.functional
        force = -(plus.functional(fn) - minus.functional(fn)) / (2.0 * self.step)
        drag = 0.5 * (plus.drag_paper + minus.drag_paper) * self.factor
        if work:
            return force, drag, 0.5 * (plus.drag_work + minus.drag_work)
        return force, drag

    def force_one_sided(self, tau: float, dx: float) -> float:
        """The paper's [Erelease]: -(E(X = v dt) - E(0))/(v dt), same v on both sides."""
        rh = Rheology(tau, self.exponent)
        fn = self.problem.functional
        e0 = self.problem.fields(*self.angles, rheology=rh).functional(fn)
        e1 = self.problem.fields(*self.angles, rheology=rh, shift=dx).functional(fn)
        return -(e1 - e0) / dx


# keys of a velocity record that carry a modelling error (the first-order model)
_MODEL_KEYS = ("velocity_m_s", "energy_release_rate_W_m", "dissipation_W_m")


def _model_bound(used: str, rel: float, exponent: float, value: float) -> float:
    """The a-priori modelling error of a first-order moving result: the release rate and the
    dissipation are O((a/mean)^2) relative off (as the statics, docs/model.md 6.4), and the
    speed, v ~ (F/D)^(1/n) at small v, carries 1/n of it."""
    if used != "first_order":
        return 0.0
    return MODEL_BOUND * rel * rel / exponent * abs(value)


def droplet_velocity(scene: StaticScene, *, relaxation_time_s: float, exponent: float,
                     threshold_deg: float = 1.8, dissipation: str = "full",
                     tolerance: float = 1e-8, fft_options: dict | None = None,
                     static: StaticState | None = None, gradient_model: str = "auto",
                     model_error: bool = True, rest: RestingState | None = None
                     ) -> VelocityResult:
    """Steady speed of the droplet (docs/model.md 9) or its pinned / no_root status.

    Parameters
    ----------
    scene : StaticScene
        The scene (SI units); uniform, or graded in surface energy or shear modulus.
    relaxation_time_s, exponent : float
        t_v and n of the power-law layer, g = G (1 + (i omega t_v)^n) [complex_gmod].
    threshold_deg : float
        |Delta theta| below which the droplet stays pinned.
    dissipation : {"full", "paper"}
        ∬ tau:eps_dot, or the paper's [Psolid2] (half of it).
    tolerance : float
        Requested relative accuracy (grid choice, the root's tolerance in log v).
    static : StaticState, optional
        The static equilibrium to start from; its ``gradient_model_used`` then fixes the model
        of the moving droplet (the two must be the same model).
    gradient_model : {"auto", "first_order", "full"}
        As ``statics.solve_equilibrium``: "auto" (``statics.resolve_gradient_model``) solves a
        graded scene with the full model.  The static state is solved with the same model.
    rest : RestingState, optional
        The static equilibrium and driving force already computed (``resting_state`` with the
        same scene, tolerance and the model this call resolves to); a mismatch of the model
        is status "failed".  Replaces ``static``.
    model_error : bool
        For an explicitly requested first-order result: also solve the full model and report
        |first - full| plus the full result's own error as ``model_error_estimate`` (added to
        ``error_estimate``); with ``model_error=False`` the bound MODEL_BOUND (a/mean)^2 |value|
        (divided by n for the speed).

    Returns
    -------
    VelocityResult
        SI units; ``gradient_model_used`` says which model was solved.
    """
    t0 = time.perf_counter()
    if rest is not None:
        static = rest.state
    if static is not None and static.status == "ok":
        used = static.gradient_model_used
        if gradient_model not in ("auto", used):
            return VelocityResult("failed", f"gradient_model = {gradient_model!r} but the given "
                                  f"static state is {used!r}", math.nan, 0, math.nan, math.nan,
                                  math.nan, dissipation, {}, static=static)
    else:
        try:
            used = resolve_gradient_model(scene, gradient_model, tolerance)
        except ValueError as exc:
            return VelocityResult("failed", str(exc), math.nan, 0, math.nan, math.nan, math.nan,
                                  dissipation, {})
    if rest is not None and rest.model != used:
        return VelocityResult("failed", f"the given resting state is {rest.model!r} but this "
                              f"velocity resolves to {used!r}", math.nan, 0, math.nan, math.nan,
                              math.nan, dissipation, {}, static=rest.state)
    kwargs = dict(relaxation_time_s=relaxation_time_s, exponent=exponent,
                  threshold_deg=threshold_deg, dissipation=dissipation, tolerance=tolerance,
                  fft_options=fft_options)
    res = _velocity_or_failure(scene, used=used, rest=rest, static=static, **kwargs)
    res = _refined_if_coarse(scene, res, used, kwargs)
    res.gradient_model_used = used
    rel = relative_variation(scene)
    reference = None
    if (used == "first_order" and gradient_model == "first_order" and model_error
            and res.status in ("moving", "pinned")):
        reference = _velocity_or_failure(scene, used="full", rest=None, static=None, **kwargs)
        res.wall_time_s = time.perf_counter() - t0
        res.n_evaluations += reference.n_evaluations
    model = {}
    for key in _MODEL_KEYS:
        mine = getattr(res, key)
        if used != "first_order":
            model[key] = 0.0
        elif reference is not None and reference.status == res.status:
            model[key] = abs(mine - getattr(reference, key)) + reference.error_estimate.get(key, 0.0)
        elif reference is not None:
            # the full model disagrees on the status (moving / pinned): the first-order
            # speed is off by at least the whole of it
            other = getattr(reference, key)
            model[key] = abs(mine - other) if math.isfinite(other) else math.nan
        else:
            model[key] = _model_bound(used, rel, exponent, mine)
    if reference is not None and reference.status != res.status:
        res.message += f"; the full model gives {reference.status}: {reference.message}"
    res.error_estimate = {k: v + model.get(k, 0.0) for k, v in res.error_estimate.items()}
    if used != "first_order":        # no expansion: no modelling error in any of its values
        model.update({k: 0.0 for k in res.error_estimate if k not in model})
    else:
        model.update(_resting_model_errors(res, reference))
    res.model_error_estimate = model
    return res


def _refined_if_coarse(scene: StaticScene, res: VelocityResult, used: str,
                       kwargs: dict) -> VelocityResult:
    """A speed whose relative estimate is more than ``statics.COARSE_ESTIMATE_FACTOR`` times the
    tolerance is solved again at ``REFINE_FACTOR`` times it (its resting state too), once and
    not below ``MIN_REFINED_TOLERANCE``, as ``statics.solve_equilibrium`` does for Delta theta;
    the message says so.  ``kwargs`` (``_velocity_model``'s) then holds the finer tolerance,
    for a modelling-error reference solved after it.  Measured (velocity audit, seed 2027):
    a linear ramp of L = 7.7 um inside R = 29 um claimed 29 % of v at tolerance 1e-3 (290x),
    for an error of 0.3 % (docs/method.md 14)."""
    tolerance = kwargs["tolerance"]
    if res.status != "moving" or not (res.velocity_m_s > 0.0):
        return res
    est = res.error_estimate.get("velocity_m_s", 0.0) / res.velocity_m_s
    finer_tolerance = tolerance * REFINE_FACTOR
    if not (est > COARSE_ESTIMATE_FACTOR * tolerance and finer_tolerance >= MIN_REFINED_TOLERANCE):
        return res
    finer = _velocity_or_failure(scene, used=used, rest=None, static=None,
                                 **dict(kwargs, tolerance=finer_tolerance))
    if finer.status != "moving":
        return res
    kwargs["tolerance"] = finer_tolerance
    finer.wall_time_s += res.wall_time_s
    finer.n_evaluations += res.n_evaluations
    finer.message += (f"; solved again at tolerance {finer_tolerance:g}: the speed's estimate "
                      f"at {tolerance:g} was {est:.2g} of it, {est / tolerance:.2g} x the "
                      "tolerance")
    return finer


def _resting_model_errors(res: VelocityResult, reference: VelocityResult | None) -> dict:
    """A first-order velocity's modelling errors of its resting values, Delta theta and the
    driving force (in ``res.error_estimate`` already: the resting state's a-priori bound,
    ``statics.MODEL_BOUND`` and ``statics.state_model_force_error``).  With a full-model
    ``reference`` of the same scene: |first - full| plus the reference's own error, which
    replaces the bound inside ``res.error_estimate`` (in place)."""
    st = res.static
    if st is None or st.status != "ok":
        return {}
    prior = {"delta_theta_rad": float(st.model_error_estimate.get("delta_theta_rad", 0.0)),
             "driving_force_N_m": state_model_force_error(st, res.driving_force_N_m)}
    out = {}
    for key, bound in prior.items():
        if key not in res.error_estimate or not math.isfinite(res.error_estimate[key]):
            continue
        mine = getattr(res, key)
        other = getattr(reference, key) if reference is not None else math.nan
        if (reference is not None and reference.static is not None
                and reference.static.status == "ok" and math.isfinite(other)):
            measured = abs(mine - other) + reference.error_estimate.get(key, 0.0)
            res.error_estimate[key] += measured - bound
            out[key] = measured
        else:
            out[key] = bound
    return out


def _velocity_or_failure(scene: StaticScene, **kwargs) -> VelocityResult:
    """``_velocity_model``, with a Krylov solve that stops short of its residual (static or
    moving, ``krylov.KrylovNotConverged``) as status "failed" and its message."""
    t0 = time.perf_counter()
    try:
        return _velocity_model(scene, **kwargs)
    except KrylovNotConverged as exc:
        return VelocityResult("failed", f"{exc}: the full model's Krylov solve stalls on this "
                              "scene, no speed at this tolerance", math.nan, 0, math.nan,
                              math.nan, math.nan, kwargs["dissipation"], {},
                              wall_time_s=time.perf_counter() - t0)


def _velocity_model(scene: StaticScene, *, used: str, relaxation_time_s: float, exponent: float,
                    threshold_deg: float, dissipation: str, tolerance: float,
                    fft_options: dict | None, static: StaticState | None,
                    rest: RestingState | None) -> VelocityResult:
    """``droplet_velocity`` with the model ``used`` ("uniform", "first_order" or "full") for
    both the static state and the moving droplet; no modelling error.  ``rest``: the resting
    state already computed (else it is, from ``static`` when given)."""
    t0 = time.perf_counter()
    nan = math.nan
    model = "full" if used == "full" else "first_order"

    at_rest = [nan, nan]            # the static driving force and its error

    def out(status, message, v=nan, direction=0, release=nan, diss=nan, dth=nan, errors=None,
            st=None, n=0, work=nan):
        errors = dict(errors or {})
        errors["driving_force_N_m"] = at_rest[1]
        return VelocityResult(status, message, v, direction, release, diss, dth, dissipation,
                              errors, work, st, n, time.perf_counter() - t0, *at_rest)

    if dissipation not in DISSIPATION_FACTOR:
        return out("failed", f"dissipation = {dissipation!r}: allowed full, paper")
    if not (math.isfinite(relaxation_time_s) and relaxation_time_s > 0):
        return out("failed", f"relaxation_time_s = {relaxation_time_s!r}: must be > 0")
    if not (math.isfinite(exponent) and 0.0 < exponent < 1.0):
        return out("failed", f"exponent = {exponent!r}: must lie in (0, 1)")
    # the static equilibrium and the moving droplet are the same model
    if rest is None and static is not None:
        force = driving_force(scene, static, tolerance=tolerance, fft_options=fft_options)
        rest = RestingState(used, static, float(force[0]), float(force[1]))
    elif rest is None:
        rest = resting_state(scene, model=used, tolerance=tolerance, fft_options=fft_options)
    st = rest.state
    if st.status == "unstable":       # the functional has no resting state to start from
        return out("unstable", f"no static equilibrium to move from: {st.message}", st=st)
    if st.status != "ok":
        return out("failed", f"static equilibrium failed: {st.message}", st=st)
    at_rest[:] = rest.driving_force_N_m, rest.driving_force_error_N_m
    dth = st.delta_theta_rad
    if abs(dth) < math.radians(threshold_deg):
        return out("pinned", f"|Delta theta| = {math.degrees(abs(dth)):.4g} deg < threshold "
                   f"{threshold_deg:g} deg: the droplet stays pinned", 0.0, 0, 0.0, 0.0, dth,
                   {"velocity_m_s": 0.0, "delta_theta_rad": st.error_estimate["delta_theta_rad"]}, st)
    problem = _Problem(scene, tolerance, fft_options, model)
    angles = (st.theta_left_rad, st.theta_right_rad)
    h = scene.thickness_m
    taus = [v * relaxation_time_s / h for v in SPEED_RANGE_M_S]
    factor = DISSIPATION_FACTOR[dissipation]
    probe = TravellingDroplet(problem, *angles, exponent, factor)
    f_low, d_low = probe.balance(taus[0])
    direction = 1 if f_low > 0 else -1
    if direction < 0:        # solve the mirror image, which moves along +x
        problem = _Problem(mirrored(scene), tolerance, fft_options, model)
        angles = angles[::-1]
        probe = TravellingDroplet(problem, *angles, exponent, factor)
        f_low, d_low = probe.balance(taus[0])
    drop = probe
    known = {}                                   # log tau -> release - dissipation
    balances = {}                                # log tau -> (F, D, work rate)

    def h_of(log_tau):
        if log_tau not in known:
            # the work rate costs nothing beside the balance: kept for the root's check
            f, d, w = drop.balance(math.exp(log_tau), work=True)
            known[log_tau], balances[log_tau] = f - d, (f, d, w)
        return known[log_tau]

    lo, hi = math.log(taus[0]), math.log(taus[1])
    known[lo] = f_low - d_low
    # a first guess from the slow end (release ~ constant, dissipation ~ tau^n) and a bracket
    # of +-BRACKET around it when it holds (it does unless the speed is far from slow), so the
    # root needs a few balances instead of a dozen; the fast end of the speed range only when
    # the guess does not bracket the root
    guess = min(max(lo + math.log(f_low / d_low) / exponent if d_low > 0 else lo, lo), hi)
    if known[lo] > 0:
        for x in (guess - BRACKET, guess + BRACKET):
            if lo < x < hi:
                h_of(x)
    if not any(v < 0 for v in known.values()):
        h_of(hi)
    h_lo = known[lo]
    if not (h_lo > 0 and any(v < 0 for v in known.values())):
        h_hi = h_of(hi)
        lo_um, hi_um = SPEED_RANGE_M_S[0] * 1e6, SPEED_RANGE_M_S[1] * 1e6
        if h_lo > 0 and h_hi > 0:
            why = (f"the release rate exceeds the dissipation at every speed up to {hi_um:g} "
                   f"um/s: the balance lies above the speed range (v t_v/h = "
                   f"{taus[1]:.3g} there; a longer relaxation time or a smaller exponent "
                   "slows the droplet)")
        elif h_lo <= 0 and h_hi <= 0:
            why = (f"the dissipation exceeds the release rate already at {lo_um:g} um/s: "
                   "the balance lies below the speed range")
        else:
            why = "release - dissipation changes sign the wrong way (it grows with v)"
        return out("no_root", f"no balance for v in [{lo_um:g}, {hi_um:g}] um/s: {why} "
                   f"(release - dissipation at the ends, units G h: {h_lo:.3g}, {h_hi:.3g})",
                   direction=direction, dth=dth, st=st, n=problem.n_evaluations)
    # the first sign change in log tau: the smallest balance below zero and the largest one
    # above zero before it (h_lo > 0 at the slow end, so there is one)
    above = min(x for x, hx in known.items() if hx < 0)
    below = max(x for x, hx in known.items() if hx > 0 and x < above)
    # log tau (the relative error of v) to 1e-2 of the tolerance, far below the error estimate
    try:
        root = secant_root(h_of, below, above, xtol=max(1e-12, 1e-2 * tolerance))
    except RuntimeError as exc:
        return out("failed", f"release = dissipation: {exc}", direction=direction, dth=dth,
                   st=st, n=problem.n_evaluations)
    tau = math.exp(root)
    v = tau * h / relaxation_time_s
    # the root is a balance already solved (the slow end's probe excepted: no work rate there)
    force, drag, work = balances[root] if root in balances else drop.balance(tau, work=True)
    scale = scene.shear_modulus_Pa * h           # F, D in units of G h; power = v * (G h) * F
    # error of tau: the balance on coarser grids, extrapolated, through d(F - D)/d log tau
    grid2 = problem.grid.coarsened()
    coarse = [drop.balance(tau, g) for g in (grid2, grid2.coarsened())]
    err_f = float(problem.three_grid_error(force, coarse[0][0], coarse[1][0]))
    err_d = float(problem.three_grid_error(drag, coarse[0][1], coarse[1][1]))
    # d(F - D)/d log tau and dF/d log tau at the root (the rest of dh is -dD/d log tau, for
    # the domain's shift of the root), from balances already solved
    dh, df = _slopes_at_root(balances, root, h_of)
    # the periodic domain: the moving fields decay algebraically beyond the droplet (the
    # power-law modulus is |s|^n at s -> 0), not exponentially as the domain rule assumes.
    # F and D on the coarsest grid with 2 and 4 times its domain (same spacing) give the
    # change per doubling; a geometric decay of it (ratio r, measured ~2^-(1+n): the images'
    # interaction) is extrapolated, and the root moved by the extrapolated change of F - D
    coarsest = grid2.coarsened()
    base = coarse[1]
    wide = [drop.balance(tau, Grid(k * coarsest.n, coarsest.m)) for k in (2, 4)]
    middle = drop.balance(tau, Grid(2 * grid2.n, grid2.m))      # the check of DOMAIN_AGREEMENT
    # the first doubling's change of F and D from the middle grid (nearer the fine grid's), the
    # rest of the series from the coarsest one; the change's own dependence on the grid (the
    # two grids' first changes apart) is error, for the first step and, in proportion, for
    # the rest
    firsts = [middle[i] - coarse[0][i] for i in (0, 1)]
    spreads = [abs(wide[0][i] - base[i] - firsts[i]) for i in (0, 1)]
    resolved = all(sp <= DOMAIN_AGREEMENT * abs(f) for sp, f in zip(spreads, firsts))
    shift, err_dom, extrapolated = [], [], True
    for i, (first, spread) in enumerate(zip(firsts, spreads)):      # F, D
        d1, d2 = wide[0][i] - base[i], wide[1][i] - wide[0][i]
        ratio = d2 / d1 if d1 != 0.0 else math.nan
        if 0.0 < ratio < DOMAIN_RATIO_MAX:
            rest = d2 / (1.0 - ratio)                # d2 (1 + r + r^2 + ...)
            tail_err = abs(rest) * ratio
        else:                                        # no geometric decay seen: 4X's value
            extrapolated = extrapolated and abs(d1) + abs(d2) < 1e-12 * abs(base[i])
            rest = d2
            tail_err = DOMAIN_TAIL_FACTOR * abs(d2)
        shift.append(first + rest)
        err_dom.append(tail_err + spread * (1.0 + (abs(rest / d1) if d1 != 0.0 else 0.0)))
    d_log_tau = -(shift[0] - shift[1]) / dh
    if abs(d_log_tau) > DOMAIN_SHIFT_MAX or not resolved:   # too far to move the root
        # linearly, or a change the coarsest grid does not resolve
        err_dom = [abs(shift[0]) + err_dom[0], abs(shift[1]) + err_dom[1]]
        shift, d_log_tau, extrapolated = [0.0, 0.0], 0.0, False
    dd = df - dh
    force = force + shift[0] + df * d_log_tau
    drag = drag + shift[1] + dd * d_log_tau
    work = work + shift[1] + dd * d_log_tau          # the identity W = D holds per domain
    v *= math.exp(d_log_tau)
    err_f += err_dom[0]
    err_d += err_dom[1]
    # the droplet moves at the static angles, and their errors move the balance too
    # (sum_i |d(F - D)/d theta_i| err(theta_i) on the coarsest grid, docs/method.md 14)
    errs = [_discretisation_estimate(st, k) for k in ("theta_left_rad", "theta_right_rad")]

    def balance_at(tl, tr):
        f_, d_ = TravellingDroplet(problem, tl, tr, exponent, factor).balance(tau, coarsest)
        return f_ - d_

    err_angles = angles_error(balance_at, drop.angles, errs[::direction], base[0] - base[1])
    err_log_tau = (err_f + err_d + err_angles + problem.edge_amplitude * abs(force)) / abs(dh)
    errors = {"velocity_m_s": v * err_log_tau,
              "energy_release_rate_W_m": v * scale * (err_f + abs(force) * err_log_tau),
              "dissipation_W_m": v * scale * (err_d + abs(drag) * err_log_tau),
              "delta_theta_rad": st.error_estimate["delta_theta_rad"]}
    message = f"release = dissipation at v = {v * 1e6:.6g} um/s ({dissipation} dissipation)"
    if abs(d_log_tau) > err_log_tau:
        message += (f"; extrapolated to an infinite domain (the moving fields decay "
                    f"algebraically beyond the droplet): {100 * math.expm1(d_log_tau):+.2g} %")
    if err_dom[0] + err_dom[1] > 0.5 * (err_f + err_d):
        message += ("; its error is mostly the periodic domain's"
                    + ("" if extrapolated else " (the coarsest grid does not resolve its "
                       "change)" if not resolved else " (no geometric decay to extrapolate)"))
    return out("moving", message,
               v, direction, v * scale * force, v * scale * drag, dth, errors, st,
               problem.n_evaluations, v * scale * work)


#: the balances a slope at the root is taken from lie at least this far apart in log tau: the
#: release rate is a difference quotient in X, whose Krylov noise (~1e-9 of F at tolerance
#: 1e-8) made the secant of the root-finder's last two points (1e-7 apart or less) 2.6x off
#: the slope, and the domain's shift of the root with it (docs/method.md 14)
SLOPE_SPACING = 1e-3


def _slopes_at_root(balances: dict, root: float, h_of) -> tuple[float, float]:
    """d(F - D)/d log tau and dF/d log tau at ``root``: a quadratic through three balances
    within 2 ``BRACKET`` of it and ``SLOPE_SPACING`` apart (the secant of two where only two
    are), else central differences at +-``SLOPE_SPACING`` (two balances more, ``h_of``)."""
    chosen: list[float] = []
    for x in sorted(balances, key=lambda x: abs(x - root)):
        if abs(x - root) > 2.0 * BRACKET:
            break
        if all(abs(x - c) >= SLOPE_SPACING for c in chosen):
            chosen.append(x)
        if len(chosen) == 3:
            break
    if len(chosen) < 2:
        for x in (root - SLOPE_SPACING, root + SLOPE_SPACING):
            h_of(x)
        chosen = [root - SLOPE_SPACING, root + SLOPE_SPACING]
    f, d = np.array([balances[c][:2] for c in chosen]).T
    fit = np.polyfit(np.array(chosen) - root, np.column_stack([f - d, f]), len(chosen) - 1)
    return float(fit[-2, 0]), float(fit[-2, 1])            # the linear coefficients


def secant_root(fun, a: float, b: float, *, xtol: float, max_evaluations: int = 60) -> float:
    """A root of ``fun`` in the bracket [a, b] (fun(a), fun(b) of opposite signs, both known
    to ``fun`` at no cost): secant steps through the two latest points, kept inside the
    bracket, with a bisection after two steps in a row that did not cut the residual tenfold; stops at the first point
    x whose predicted distance to the root, |fun(x) / slope| (a distance for a simple root, as
    the transversal crossing of release and dissipation is), is below ``xtol`` (or when the
    bracket is that narrow) and returns it, so that the root is a point ``fun`` was evaluated
    at.  On the smooth balance of the moving droplet it needs 3 evaluations after the bracket
    where TOMS 748 needed 6 and Brent's method 7: both stop on the bracket's width, not on the
    size of the residual (docs/method.md 14)."""
    fa, fb = fun(a), fun(b)
    if fa == 0.0:
        return a
    if fb == 0.0:
        return b
    if (fa > 0) == (fb > 0):
        raise ValueError("the interval does not bracket a root")
    lo, f_lo, hi, f_hi = (a, fa, b, fb) if a < b else (b, fb, a, fa)
    x_prev, f_prev, x_cur, f_cur = lo, f_lo, hi, f_hi
    stale = 0
    for _ in range(max_evaluations):
        x_new = x_cur - f_cur * (x_cur - x_prev) / (f_cur - f_prev) if f_cur != f_prev else lo
        if stale >= 2 or not (lo < x_new < hi):
            x_new, stale = 0.5 * (lo + hi), 0
        f_new = fun(x_new)
        if f_new == 0.0:
            return x_new
        if (f_new > 0) == (f_lo > 0):
            lo, f_lo = x_new, f_new
        else:
            hi, f_hi = x_new, f_new
        slope = (f_new - f_cur) / (x_new - x_cur)
        # the residual not cut tenfold: a slow (linear) step; two in a row: bisect
        stale = stale + 1 if abs(f_new) > 0.1 * min(abs(f_cur), abs(f_prev)) else 0
        x_prev, f_prev, x_cur, f_cur = x_cur, f_cur, x_new, f_new
        if abs(f_new) <= xtol * abs(slope) or hi - lo <= xtol:
            return x_new
    raise RuntimeError(f"no root to {xtol:g} after {max_evaluations} evaluations (bracket "
                       f"[{lo:.12g}, {hi:.12g}])")


def power_law_fit(slopes, velocities):
    """Fit v = C slope^b over the moving points; returns (b, standard error of b, C)."""
    x, y = np.log(np.asarray(slopes, float)), np.log(np.asarray(velocities, float))
    if x.size < 3:
        raise ValueError("a power-law fit needs at least three moving points")
    coef, cov = np.polyfit(x, y, 1, cov=True)
    return float(coef[0]), float(math.sqrt(cov[0, 0])), float(math.exp(coef[1]))


def single_line_force(c: float, sigma: float, kappa: float, tau: float, exponent: float):
    """A lone normal line force c travelling over the layer (nondimensional, h = G = 1).

    Returns (drag_full, rotation): the full dissipation per unit v, 2∫ s (s tau)^n sin(n pi/2) D ds
    with D the |eps|^2 density of the interior solution, and the ridge rotation phi, minus the
    mean of the one-sided slopes at the line, phi = (1/pi)∫ s Im(w^) ds (the surface response).
    Integrated by adaptive quadrature in log s (docs/model.md 10.6 compares both with Karpitschka et
    al. 2015).
    """
    from scipy.integrate import quad

    from . import layer

    def dens(s):
        s = np.atleast_1d(s)
        g = layer.complex_modulus(s, tau, exponent)
        zero = np.zeros_like(s, dtype=complex)
        coeffs = layer.interior_coefficients(s, zero, np.full_like(zero, c) / g, sigma / g, kappa / g)
        return layer.volume_energy_density(s, *coeffs)

    def drag_integrand(t):
        s = math.exp(t)
        return float(2.0 * s * (s * tau) ** exponent * math.sin(0.5 * math.pi * exponent) * dens(s)[0]) * s

    def rotation_integrand(t):
        s = np.array([math.exp(t)])
        g = layer.complex_modulus(s, tau, exponent)
        _, w_hat = layer.surface_response(s, 0 * s, np.full(1, c, dtype=complex), sigma, kappa, g)
        return float(s[0] * np.imag(w_hat[0]) / math.pi) * s[0]

    top = 1e12 / sigma
    lo, hi = math.log(1e-8), math.log(top)
    # beyond ``top`` the surface tension dominates, D -> c^2/(pi sigma^2 s^3): the integrands
    # decay like s^(n-2) and their tail (2 c^2 tau^n sin(n pi/2)/(pi sigma^2)) top^(n-1)/(1-n)
    # is added in closed form (it is ~1e-4 of the total: never drop it)
    tail = (2.0 * c * c * tau**exponent * math.sin(0.5 * math.pi * exponent) / (math.pi * sigma**2)
            * top ** (exponent - 1.0) / (1.0 - exponent))
    drag = quad(drag_integrand, lo, hi, limit=400, epsabs=0, epsrel=1e-10)[0] + tail
    rot = quad(rotation_integrand, lo, hi, limit=400, epsabs=0, epsrel=1e-10)[0] + tail / c
    return drag, rot
