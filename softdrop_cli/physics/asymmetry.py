"""Contact-angle asymmetry and the threshold gradient (docs/model.md 8, Fig. "dalpha").

* ``asymmetry_curve``: Delta theta = theta_r - theta_l at equilibrium against the relative
  variation |a|/mean of the graded property (warm-started solves along a).
* ``threshold_gradient``: the smallest amplitude a > 0 with |Delta theta(a)| = Delta theta*
  (on |Delta theta|: its sign is the scene's, e.g. the deformed arc's, and says nothing about
  the direction of the force, which ``statics.driving_force`` gives)
  (``motion.threshold_deg``), found by a safeguarded secant iteration started from the linear
  response Delta theta ~ a dDelta/da at small a.  It is the *smallest* crossing under the
  assumption, checked on every sample, that |Delta theta| grows monotonically with a up to the
  root.  Admissible amplitudes are |a| < mean (the property stays positive); if even
  a = (1 - 1e-3) mean does not reach the threshold the status is "no_threshold_in_range".

The threshold is reported as the amplitude a (graded property's SI unit), the relative variation
|a|/mean, and the maximum slope a max|g~'| of the profile (for arctan 2a/(pi L)); the paper's
axis label "gradient" is not defined, we use the maximum slope and say so.
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass, field

from .params import Gradient, StaticScene
from .profiles import max_slope
from .statics import StaticState, solve_equilibrium


SEARCH_MAX_FULL = 0.95            # threshold search: largest |a|/mean with the full model
SEARCH_MAX_FIRST_ORDER = 1.0 - 1e-3   # ... and with the paper's expansion
#: the threshold search's bracket at MARCHING_FACTOR x the tolerance (when that tolerance is at
#: most MARCHING_MAX_TOLERANCE; the full models): an equilibrium there whose |Delta theta| lies
#: more than twice its estimate from the threshold decides the side (``threshold_gradient``)
MARCHING_FACTOR = 100.0
MARCHING_MAX_TOLERANCE = 1e-5


def mean_of(scene: StaticScene) -> float:
    """Mean value of the graded property (N/m or Pa)."""
    return scene.surface_energy_N_m if scene.gradient.property == "surface_energy" else scene.shear_modulus_Pa


def with_amplitude(scene: StaticScene, amplitude: float) -> StaticScene:
    return dataclasses.replace(scene, gradient=dataclasses.replace(scene.gradient, amplitude=amplitude))


@dataclass
class AsymmetryPoint:
    relative_variation: float
    amplitude: float
    delta_theta_rad: float
    delta_theta_error_rad: float
    state: StaticState = field(repr=False)


def asymmetry_curve(scene: StaticScene, relative_variations, *, tolerance: float = 1e-8,
                    fft_options: dict | None = None,
                    gradient_model: str = "auto") -> list[AsymmetryPoint]:
    """Delta theta at each relative variation a/mean (signed), warm-started along the list;
    ``gradient_model`` as ``statics.solve_equilibrium`` (each point's record says which model
    gave it)."""
    if scene.gradient is None or scene.gradient.property == "none":
        raise ValueError("the scene has no [gradient]: nothing to vary")
    mean = mean_of(scene)
    points, warm = [], {}
    for rel in relative_variations:
        st = solve_equilibrium(with_amplitude(scene, rel * mean), tolerance=tolerance,
                               fft_options=fft_options, gradient_model=gradient_model, **warm)
        points.append(AsymmetryPoint(rel, rel * mean, st.delta_theta_rad,
                                     st.error_estimate.get("delta_theta_rad", math.nan), st))
        if st.status == "ok":
            warm = {"initial": (st.theta_left_rad, st.theta_right_rad), "hessian": st._hessian}
    return points


class _NoEquilibrium(RuntimeError):
    """The functional has no stable equilibrium at a sampled amplitude (status "unstable")."""


@dataclass
class ThresholdResult:
    """Smallest gradient amplitude reaching the motion threshold (SciPy-style record)."""

    status: str                      # "ok" | "no_threshold_in_range" | "unstable" | "failed"
    message: str
    property: str
    threshold_amplitude: float       # SI (N/m or Pa); nan unless status ok
    threshold_relative_variation: float
    threshold_max_slope: float       # SI per m (N/m per m or Pa per m)
    delta_theta_at_threshold_rad: float
    threshold_deg: float
    error_estimate: dict
    samples: list = field(default_factory=list)    # (a, Delta theta) evaluated, for plots/tests
    n_solves: int = 0
    wall_time_s: float = 0.0
    gradient_model_used: str = ""    # the model of the equilibrium that gave the answer
    model_error_estimate: dict = field(default_factory=dict)   # first order: its truncation


def threshold_gradient(scene: StaticScene, threshold_deg: float = 1.8, *, tolerance: float = 1e-8,
                       fft_options: dict | None = None, max_solves: int = 25,
                       amplitude_fraction_max: float | None = None,
                       gradient_model: str = "auto") -> ThresholdResult:
    """Smallest a > 0 with |Delta theta(a)| = threshold (docs/model.md 8).

    ``gradient_model`` as ``statics.solve_equilibrium``, per equilibrium (``auto``: the full
    model; the record's ``gradient_model_used`` is the answer's).  For an explicit "first_order" the
    modelling error of the answer comes from a full-model equilibrium at that amplitude,
    carried to the amplitude through the local slope dDelta theta/da.

    The search goes up to |a| = ``amplitude_fraction_max`` times the mean: by default
    ``SEARCH_MAX_FULL`` = 0.95 with the full model (its Krylov solves need ~(1 - |a|/mean)^(-1/2)
    iterations: ~60 at 95 %, ~500 at 99.9 %) and ``SEARCH_MAX_FIRST_ORDER`` = 0.999 with the
    expansion; "no_threshold_in_range" says which."""
    t0 = time.perf_counter()
    grad = scene.gradient
    nan = math.nan
    if grad is None or grad.property == "none":
        return ThresholdResult("failed", "the scene has no [gradient]", "none", nan, nan, nan, nan,
                               threshold_deg, {})
    if not (math.isfinite(threshold_deg) and 0.0 < threshold_deg < 90.0):
        return ThresholdResult("failed", f"threshold_deg = {threshold_deg!r}: must lie in (0, 90)",
                               grad.property, nan, nan, nan, nan, threshold_deg, {})
    mean = mean_of(scene)
    target = math.radians(threshold_deg)
    if amplitude_fraction_max is None:
        amplitude_fraction_max = (SEARCH_MAX_FIRST_ORDER if gradient_model == "first_order"
                                  else SEARCH_MAX_FULL)
    a_max = amplitude_fraction_max * mean
    slope_factor = max_slope(grad.profile, grad.length_m)
    samples: list[tuple[float, StaticState]] = []
    warm: dict = {}

    # the bracket is found at a looser tolerance where that decides the side (the full models,
    # tight tolerances): only the regula falsi inside it needs the requested one
    loose = (MARCHING_FACTOR * tolerance
             if gradient_model != "first_order" and tolerance <= MARCHING_MAX_TOLERANCE else None)

    def dtheta(a, tol=tolerance):
        nonlocal warm
        st = solve_equilibrium(with_amplitude(scene, a), tolerance=tol, fft_options=fft_options,
                               gradient_model=gradient_model, model_error=False, **warm)
        if st.status == "unstable":      # the functional, not the search: no equilibrium
            raise _NoEquilibrium(f"no equilibrium at a = {a:g}: {st.message}")
        if st.status != "ok":
            raise RuntimeError(f"equilibrium at a = {a:g} failed: {st.message}")
        warm = {"initial": (st.theta_left_rad, st.theta_right_rad), "hessian": st._hessian}
        samples.append((a, st))
        return abs(st.delta_theta_rad) - target, st

    def side(a):
        """``dtheta`` for the bracket: at the looser tolerance when |Delta theta| - target is
        more than its error estimate there (the side is certain), else at the requested one."""
        if loose is None:
            return dtheta(a)
        f, st = dtheta(a, loose)
        if abs(f) > 2.0 * st.error_estimate.get("delta_theta_rad", math.inf):
            return f, st
        return dtheta(a)

    def result(status, message, a=nan, st=None, a_err=nan, model=None):
        dth = st.delta_theta_rad if st else nan
        model = model or {}

        def keyed(v, dth_err):
            return {"threshold_amplitude": v, "threshold_relative_variation": v / mean,
                    "threshold_max_slope": v * slope_factor, "delta_theta_at_threshold_rad": dth_err}

        errors = keyed(a_err, st.error_estimate.get("delta_theta_rad", nan) if st else nan)
        model_err = keyed(model.get("a", 0.0), model.get("dth", 0.0))
        errors = {k: v + model_err[k] for k, v in errors.items()}
        return ThresholdResult(status, message, grad.property, a, a / mean, a * slope_factor, dth,
                               threshold_deg, errors,
                               [(s_a, s.delta_theta_rad) for s_a, s in samples], len(samples),
                               time.perf_counter() - t0,
                               st.gradient_model_used if st else "", model_err)

    try:
        a_lo = 0.01 * mean
        f_lo, st_lo = side(a_lo)
        if f_lo >= 0:        # already above threshold at 1 %: bisect down towards 0
            a_hi, f_hi, st_hi = a_lo, f_lo, st_lo
            a_lo, f_lo = 0.0, -target
        else:
            slope = (f_lo + target) / a_lo                   # |Delta theta| per unit a
            guess = min(target / slope if slope > 0 else a_max, a_max)
            f_g, st_g = side(guess)
            looked_between = False
            while f_g < 0:                                   # not yet: march up (secant, capped)
                a_prev, f_prev = a_lo, f_lo
                a_lo, f_lo = guess, f_g
                if guess >= a_max and a_prev < 0.5 * a_max and not looked_between:
                    # the march jumped to the end of the range: |Delta theta(a)| need not be
                    # monotone (the full modulus model's peaks near 60 % and falls, 1.27 deg
                    # at 60 % and 0.01 deg at 95 % of 10 kPa), so look once half-way before
                    # saying there is no threshold
                    looked_between = True
                    mid = 0.5 * (a_prev + a_max)
                    f_m, st_m = side(mid)
                    if f_m >= 0:                              # a bracket below the jump
                        a_lo, f_lo = a_prev, f_prev
                        guess, f_g, st_g = mid, f_m, st_m
                        break
                if guess >= a_max:
                    between = (f"; {math.degrees(f_m + target):.4g} deg at a = {mid:g}"
                               if looked_between else "")
                    return result("no_threshold_in_range",
                                  f"|Delta theta| = {math.degrees(f_g + target):.4g} deg < "
                                  f"{threshold_deg:g} deg at the largest admissible |a| = {a_max:g} "
                                  f"({amplitude_fraction_max:g} of the mean){between}",
                                  st=st_g)
                slope = (f_g + target) / guess
                step = -f_g / slope if slope > 0 else guess
                guess = min(guess + 1.2 * step + 1e-3 * mean, 2.0 * guess, a_max)
                f_g, st_g = side(guess)
                if len(samples) >= max_solves:
                    return result("failed", f"no bracket after {max_solves} equilibria")
            a_hi, f_hi, st_hi = guess, f_g, st_g
        # safeguarded secant (regula falsi with Illinois step) on the bracket [a_lo, a_hi]
        a_tol = 1e-9 * mean
        best = (a_hi, st_hi, f_hi)
        side = 0
        while len(samples) < max_solves:
            a_new = a_hi - f_hi * (a_hi - a_lo) / (f_hi - f_lo)
            if not (a_lo < a_new < a_hi):
                a_new = 0.5 * (a_lo + a_hi)
            f_new, st_new = dtheta(a_new)
            if abs(f_new) < abs(best[2]):
                best = (a_new, st_new, f_new)
            err_dth = st_new.error_estimate.get("delta_theta_rad", 0.0)
            if abs(f_new) <= max(err_dth, 1e-12) or (a_hi - a_lo) < a_tol:
                break
            if f_new < 0:
                a_lo, f_lo = a_new, f_new
                if side == -1:
                    f_hi *= 0.5
                side = -1
            else:
                a_hi, f_hi = a_new, f_new
                if side == 1:
                    f_lo *= 0.5
                side = 1
        a_star, st_star, f_star = best
        # error: |Delta theta| error and residual, through the local slope dDelta/da
        slope = (f_hi - f_lo) / (a_hi - a_lo) if a_hi > a_lo else nan
        err_dth = st_star.error_estimate.get("delta_theta_rad", nan)
        a_err = (abs(f_star) + err_dth) / abs(slope) if slope else nan
        # (the bracket's samples may be at the looser tolerance: both estimates count)
        monotone = all(abs(s1.delta_theta_rad) <= abs(s2.delta_theta_rad)
                       + s1.error_estimate.get("delta_theta_rad", 0)
                       + s2.error_estimate.get("delta_theta_rad", 0)
                       for (a1, s1), (a2, s2) in zip(sorted(samples, key=lambda p: p[0]),
                                                     sorted(samples, key=lambda p: p[0])[1:]))
        msg = f"|Delta theta| = {threshold_deg:g} deg at a = {a_star:.6g} after {len(samples)} equilibria"
        if not monotone:
            msg += "; warning: |Delta theta| is not monotone in a on the samples"
        model = None
        if gradient_model == "first_order" and st_star.gradient_model_used == "first_order":
            full = solve_equilibrium(with_amplitude(scene, a_star), tolerance=tolerance,
                                     fft_options=fft_options, gradient_model="full",
                                     initial=(st_star.theta_left_rad, st_star.theta_right_rad))
            if full.status == "ok":
                dth_model = (abs(full.delta_theta_rad - st_star.delta_theta_rad)
                             + full.error_estimate.get("delta_theta_rad", 0.0))
                model = {"dth": dth_model, "a": dth_model / abs(slope) if slope else nan}
            else:
                model = {"dth": nan, "a": nan}
                msg += f"; no modelling-error estimate (the full model: {full.message})"
        return result("ok", msg, a_star, st_star, a_err, model)
    except _NoEquilibrium as exc:
        return result("unstable", str(exc))
    except RuntimeError as exc:
        return result("failed", str(exc))
