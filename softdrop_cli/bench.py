"""Micro-benchmarks: ``python -m softdrop_cli.bench`` (``make bench``).

Structure
---------
A small registry of benchmark functions. Each benchmark is a function
``fn(*, quick: bool) -> list[dict]`` returning rows (one dict per table row,
same keys in every row), registered with the :func:`register` decorator::

    @register("name")
    def bench_name(*, quick: bool = False) -> list[dict]:
        '''One-line title shown above the table.'''
        ...
        return rows

:func:`main` runs all benchmarks (or those given with ``--only NAME``) in
registration order and prints each as an aligned table. ``--quick`` asks
every benchmark for a smaller, faster run (fewer sizes / repeats).
``--out FILE.h5`` also writes the tables to HDF5 (:func:`write_tables`; the
work-precision figure of ``softdrop figures`` reads it).

Timing conventions: ``time.perf_counter``, medians over repeats, and the
variants being compared are interleaved in the same loop so that a noisy
shared machine affects all of them alike; where variants are compared the
headline is a *ratio* (median over repeats of the paired per-repeat ratio),
absolute times are reported alongside for reference only.
"""

from __future__ import annotations

import argparse
import dataclasses
import gc
import math
import statistics
import sys
import time
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

Row = dict[str, Any]
BenchFn = Callable[..., list[Row]]

BENCHMARKS: dict[str, BenchFn] = {}


def register(name: str) -> Callable[[BenchFn], BenchFn]:
    """Decorator registering a benchmark ``fn(*, quick: bool) -> list[dict]``."""

    def deco(fn: BenchFn) -> BenchFn:
        if name in BENCHMARKS:
            raise ValueError(f"benchmark {name!r} already registered")
        BENCHMARKS[name] = fn
        return fn

    return deco


# --------------------------------------------------------------------------
# helpers
# --------------------------------------------------------------------------
def _fmt(v: Any) -> str:
    if isinstance(v, bool) or v is None:
        return str(v)
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if isinstance(v, (float, np.floating)):
        v = float(v)
        if v == 0.0:
            return "0"
        if not math.isfinite(v):
            return str(v)
        a = abs(v)
        if 1e-3 <= a < 1e3:
            return f"{v:.4g}"
        if 1e3 <= a < 1e7:
            return f"{v:.0f}"
        return f"{v:.3e}"
    return str(v)


def format_table(rows: Sequence[Row]) -> str:
    """Aligned text table; numbers right-aligned, text left-aligned."""
    if not rows:
        return "(no rows)"
    cols: list[str] = []
    for r in rows:
        for k in r:
            if k not in cols:
                cols.append(k)
    cells = [[_fmt(r.get(c, "")) for c in cols] for r in rows]
    numeric = [
        all(isinstance(r.get(c), (int, float, np.number)) and not isinstance(r.get(c), bool) for r in rows)
        for c in cols
    ]
    widths = [max(len(c), *(len(row[i]) for row in cells)) for i, c in enumerate(cols)]

    def line(vals: Sequence[str]) -> str:
        return "  ".join(
            v.rjust(w) if num else v.ljust(w) for v, w, num in zip(vals, widths, numeric)
        ).rstrip()

    out = [line(cols), line(["-" * w for w in widths])]
    out += [line(row) for row in cells]
    return "\n".join(out)


def _time_once(fn: Callable[[], Any], inner: int) -> float:
    """Seconds per call of ``fn``, averaged over ``inner`` back-to-back calls."""
    t0 = time.perf_counter()
    for _ in range(inner):
        fn()
    return (time.perf_counter() - t0) / inner


def interleaved_timings(
    fns: dict[str, Callable[[], Any]], *, repeats: int, target_s: float
) -> dict[str, list[float]]:
    """Per-call times (s) for each function, interleaved within every repeat.

    The number of inner calls per sample is chosen so that one sample lasts
    about ``target_s`` (same for all variants, from the slowest warm-up), and
    the order of the variants is rotated from one repeat to the next.
    """
    names = list(fns)
    warm = {k: _time_once(f, 1) for k, f in fns.items()}  # warm-up (+ lazy plans)
    warm = {k: _time_once(f, 1) for k, f in fns.items()}
    inner = max(1, int(target_s / max(max(warm.values()), 1e-9)))
    out: dict[str, list[float]] = {k: [] for k in names}
    gc_was_enabled = gc.isenabled()
    gc.disable()
    try:
        for r in range(repeats):
            order = names[r % len(names):] + names[: r % len(names)]
            for k in order:
                out[k].append(_time_once(fns[k], inner))
    finally:
        if gc_was_enabled:
            gc.enable()
    return out


# --------------------------------------------------------------------------
# benchmark: fft
# --------------------------------------------------------------------------
@register("fft")
def bench_fft(*, quick: bool = False) -> list[Row]:
    """Real FFT forward+inverse pair: pyFFTW (estimate, measure) vs scipy.fft, threads=1.

    ratio_* = scipy time / pyFFTW time (median of per-repeat paired ratios;
    > 1 means pyFFTW is faster). t_* in microseconds per forward+inverse
    pair (medians). plan_measure_s = FFTW_MEASURE planning time (both
    directions).
    """
    from softdrop_cli.numerics.fft import RealFFT

    exps = [12, 14, 16] if quick else [12, 14, 16, 18, 20]
    repeats = 7 if quick else 21
    target_s = 0.004 if quick else 0.02
    rng = np.random.default_rng(0)
    rows: list[Row] = []
    for e in exps:
        n = 2**e
        x = rng.standard_normal(n)
        variants = {
            "scipy": RealFFT(n, backend="scipy", threads=1),
            "est": RealFFT(n, backend="pyfftw", effort="estimate", threads=1),
            "meas": RealFFT(n, backend="pyfftw", effort="measure", threads=1),
        }
        # build the plans now so planning is not timed (and time MEASURE planning)
        variants["est"].inverse(variants["est"].forward(x))
        t0 = time.perf_counter()
        variants["meas"].inverse(variants["meas"].forward(x))
        plan_meas = time.perf_counter() - t0
        # sanity: the backends agree
        ref = variants["scipy"].forward(x)
        maxrel = max(
            float(np.max(np.abs(v.forward(x) - ref)) / np.max(np.abs(ref)))
            for v in (variants["est"], variants["meas"])
        )
        fns = {k: (lambda f=f: f.inverse(f.forward(x))) for k, f in variants.items()}
        t = interleaved_timings(fns, repeats=repeats, target_s=target_s)
        ratio_est = [a / b for a, b in zip(t["scipy"], t["est"])]
        ratio_meas = [a / b for a, b in zip(t["scipy"], t["meas"])]
        rows.append(
            {
                "n": f"2^{e}",
                "ratio_scipy/est": statistics.median(ratio_est),
                "ratio_scipy/meas": statistics.median(ratio_meas),
                "t_scipy_us": 1e6 * statistics.median(t["scipy"]),
                "t_est_us": 1e6 * statistics.median(t["est"]),
                "t_meas_us": 1e6 * statistics.median(t["meas"]),
                "plan_measure_s": plan_meas,
                "max_rel_diff": maxrel,
                "repeats": repeats,
            }
        )
    return rows


# --------------------------------------------------------------------------
# benchmark: work-precision of the static solver
# --------------------------------------------------------------------------
@register("static")
def bench_static(*, quick: bool = False) -> list[Row]:
    """Work-precision of the static solver on the paper's default scene (G = 1 kPa).

    One row per numerics.tolerance: grid points, energy evaluations, wall time per equilibrium
    solve, the achieved errors of theta and E_total against a tolerance-1e-10 reference and the
    solver's own error estimates (estimate/achieved should be O(1)).  'time x' is the time
    relative to the loosest tolerance: speed against error in one run on a noisy machine.
    """
    import math

    from .physics.params import StaticScene
    from .physics.statics import solve_equilibrium

    scene = StaticScene(50e-6, 1000.0, 0.04, 1.0, 600 * math.pi * 1e-12, 0.064)
    tols = [1e-4, 1e-6, 1e-8] if quick else [1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9]
    ref = solve_equilibrium(scene, tolerance=1e-10)
    rows, t_first = [], None
    for tol in tols:
        times = []
        for _ in range(1 if quick else 3):
            t0 = time.perf_counter()
            st = solve_equilibrium(scene, tolerance=tol)
            times.append(time.perf_counter() - t0)
        t = float(np.median(times))
        t_first = t_first or t
        err_th = abs(math.degrees(st.theta_left_rad - ref.theta_left_rad))
        err_e = abs(st.energy_total_J_m - ref.energy_total_J_m)
        rows.append({
            "tolerance": tol, "grid_points": st.grid_points, "evaluations": st.n_evaluations,
            "time_s": t, "time x": t / t_first,
            "theta_err_deg": err_th,
            "theta_est_deg": math.degrees(st.error_estimate["theta_left_rad"]),
            "E_err_J_m": err_e, "E_est_J_m": st.error_estimate["energy_total_J_m"],
        })
    return rows


def _graded_scene(rel: float = 0.02):
    import math

    from .physics.params import Gradient, StaticScene

    return StaticScene(50e-6, 1000.0, 0.04, 1.0, 600 * math.pi * 1e-12, 0.064,
                       Gradient("surface_energy", rel * 0.04, 50e-6, "arctan"))


@register("graded")
def bench_graded(*, quick: bool = False) -> list[Row]:
    """Graded equilibria, both models and both gradients: time against the achieved error.

    Rows 'surface energy full/first order': 20 % of 40 mN/m on 1 kPa, Delta theta against the
    full model at tolerance 1e-8; 'stiffness full/first order': 50 % of Gbar = 5 kPa, against
    the converged finite-element value (tests/fe_reference.py, 0.974021 +- 1.4e-5 deg).  The
    first-order rows level off at the expansion's modelling error (its own error estimate
    without it: est).  Rows 'threshold': time per threshold search (surface energy, 2 %).
    Row 'nelder-mead': scipy's Nelder-Mead on the first-order E_total(theta_l, theta_r) (full
    re-solve per evaluation, tolerance 1e-6 grid) run until its Delta theta is as accurate as
    the structured quasi-Newton's; 'time x' is its time over the quasi-Newton's.
    """
    import math

    from scipy.optimize import minimize

    from .physics.asymmetry import threshold_gradient
    from .physics.statics import _Problem, solve_equilibrium

    rows = []
    se = _graded_scene(0.2)
    ref_se = solve_equilibrium(se, tolerance=1e-8, gradient_model="full").delta_theta_rad
    stiff = dataclasses.replace(se, shear_modulus_Pa=5000.0,
                                gradient=dataclasses.replace(se.gradient, property="shear_modulus",
                                                             amplitude=2500.0))
    ref_stiff = math.radians(FE_STIFFNESS_50)
    cases = [("surface energy full", se, "full", ref_se, [1e-4, 1e-6] if quick else [1e-4, 1e-5, 1e-6, 1e-7]),
             ("surface energy first order", se, "first_order", ref_se, [1e-4, 1e-6]),
             ("stiffness full", stiff, "full", ref_stiff, [1e-2] if quick else [1e-2, 3e-3, 1e-3]),
             ("stiffness first order", stiff, "first_order", ref_stiff, [1e-3] if quick else [1e-3, 1e-4])]
    for what, scene, model, ref, tols in cases:
        for tol in tols:
            t0 = time.perf_counter()
            st = solve_equilibrium(scene, tolerance=tol, gradient_model=model, model_error=False)
            t = time.perf_counter() - t0
            est = st.error_estimate["delta_theta_rad"] - st.model_error_estimate.get("delta_theta_rad", 0.0)
            rows.append({"what": what, "tolerance": tol, "grid_points": st.grid_points,
                         "time_s": t, "evaluations": st.n_evaluations,
                         "dtheta_err_deg": abs(math.degrees(st.delta_theta_rad - ref)),
                         "dtheta_est_deg": math.degrees(est), "time x": ""})
    scene = _graded_scene()
    for tol in ([1e-5] if quick else [1e-5, 1e-6]):
        t0 = time.perf_counter()
        res = threshold_gradient(scene, 1.8, tolerance=tol)
        rows.append({"what": "threshold", "tolerance": tol, "grid_points": "",
                     "time_s": time.perf_counter() - t0,
                     "evaluations": res.n_solves, "dtheta_err_deg": "",
                     "dtheta_est_deg": math.degrees(res.error_estimate["delta_theta_at_threshold_rad"]),
                     "time x": ""})
    # structured quasi-Newton vs Nelder-Mead at equal accuracy (first order, tolerance 1e-6);
    # the reference at 1e-9 (--quick 1e-8: 4.8e-10 deg from the 1e-9 one, 1e-3 of the error it
    # measures, in half the time)
    ref = solve_equilibrium(scene, tolerance=1e-8 if quick else 1e-9,
                            gradient_model="first_order", model_error=False)
    t0 = time.perf_counter()
    qn = solve_equilibrium(scene, tolerance=1e-6, gradient_model="first_order", model_error=False)
    t_qn = time.perf_counter() - t0
    target = abs(qn.delta_theta_rad - ref.delta_theta_rad)        # the accuracy to match
    problem = _Problem(scene, 1e-6, None)
    t0 = time.perf_counter()
    nm = minimize(problem.energy, np.array([math.pi / 2, math.pi / 2]), method="Nelder-Mead",
                  options={"xatol": target, "fatol": 1e-18, "maxfev": 2000,
                           "initial_simplex": np.array([[1.5708, 1.5708], [1.62, 1.5708], [1.5708, 1.62]])})
    t_nm = time.perf_counter() - t0
    rows.append({"what": "quasi-newton", "tolerance": 1e-6, "grid_points": qn.grid_points,
                 "time_s": t_qn, "evaluations": qn.n_evaluations,
                 "dtheta_err_deg": abs(math.degrees(qn.delta_theta_rad - ref.delta_theta_rad)),
                 "dtheta_est_deg": math.degrees(qn.error_estimate["delta_theta_rad"]), "time x": 1.0})
    rows.append({"what": "nelder-mead", "tolerance": 1e-6, "grid_points": qn.grid_points,
                 "time_s": t_nm, "evaluations": int(nm.nfev),
                 "dtheta_err_deg": abs(math.degrees((nm.x[1] - nm.x[0]) - ref.delta_theta_rad)),
                 "dtheta_est_deg": "", "time x": t_nm / t_qn})
    return rows


# --------------------------------------------------------------------------
# benchmark: the paper's procedure, and the full model against the uniform layer
# --------------------------------------------------------------------------
def paper_procedure_equilibrium(scene, n: int = 2**14, domain_h: float = 40.0, nz: int = 64):
    """The paper's own procedure for a uniform layer, written plainly (no structure reused):
    numpy's FFT on N = 2^14 points of a fixed domain, the closed-form layer response per mode,
    the volume elastic energy [Eelastic_FT] by Gauss-Legendre quadrature in z of the strains,
    the solid energy [Esurf] by the trapezoid rule of the exact arc length from spectral slopes
    (no treatment of the contact-line kinks), and Nelder-Mead over (theta_l, theta_r) from
    90 deg ([Edef], ``fminsearch``).  Returns (theta_l, theta_r) in rad and the evaluations."""
    from scipy.optimize import minimize

    from .physics import layer
    from .physics.geometry import droplet_arc
    from .physics.loads import ContactLoads

    h, g = scene.thickness_m, scene.shear_modulus_Pa
    sigma = scene.surface_energy_N_m / (g * h)
    kappa = scene.surface_stiffness_k2 * sigma
    gamma, area = scene.surface_tension_N_m / (g * h), scene.area_m2 / h**2
    big_x = 2.0 * domain_h
    dx = big_x / n
    s = 2.0 * np.pi / big_x * np.arange(n // 2 + 1)
    zq, wq = np.polynomial.legendre.leggauss(nz)
    zq, wq = 0.5 * (zq + 1.0), 0.5 * wq
    phase = (-1.0) ** np.arange(s.size)

    def energy(th):
        tl, tr = th
        if not (0.0 < tl < np.pi and 0.0 < tr < np.pi):
            return np.inf
        arc = droplet_arc(tl, tr, area, gamma)
        loads = ContactLoads.from_angles(tl, tr, gamma, arc.pressure, arc.half_width)
        t_hat, n_hat = loads.transforms(s)
        u_hat, w_hat = layer.surface_response(s, t_hat, n_hat, sigma, kappa)
        a_, b_, c_, d_ = layer.interior_coefficients(s[1:], t_hat[1:], n_hat[1:], sigma, kappa)
        sp = s[1:, None]
        zeta, eta = sp * (1.0 - zq), sp * zq
        top = (a_[:, None] - b_[:, None] + b_[:, None] * zeta) * np.exp(-zeta)
        bot = (c_[:, None] - d_[:, None] + d_[:, None] * eta) * np.exp(-eta)
        # int (|eps_zz^|^2 + |eps_xz^|^2) dz = int 2 s^2 (|top|^2 + |bot|^2) dz; s = 0 is simple
        # shear, eps_xz^ = T^(0)/2; E = (2/pi) int_0^inf ds (trapezoid)
        density = 2.0 * sp[:, 0] ** 2 * ((np.abs(top) ** 2 + np.abs(bot) ** 2) @ wq)
        e_el = (2.0 / np.pi) * s[1] * (np.sum(density) + 0.5 * abs(t_hat[0]) ** 2 / 4.0)
        ux = np.fft.irfft(1j * s * u_hat * phase / dx, n)
        wx = np.fft.irfft(1j * s * w_hat * phase / dx, n)
        e_s = sigma * dx * np.sum(np.sqrt((1.0 + ux) ** 2 + wx**2) - 1.0)
        return e_el + e_s + gamma * arc.arc_length

    res = minimize(energy, np.array([np.pi / 2, np.pi / 2]), method="Nelder-Mead",
                   options={"xatol": 1e-7, "fatol": 1e-16, "maxfev": 4000})
    return float(res.x[0]), float(res.x[1]), int(res.nfev)


def _cold_equilibrium(scene, repeats: int = 1, **kw):
    """``solve_equilibrium`` counting everything a call costs in a running process: FFT plans
    dropped first (they are built again), resolution, the search and the error estimates.
    With ``repeats`` > 1 the best of that many such calls (the machine's noise only adds: a
    0.1 s solve measured 0.080 s and 0.131 s in two runs of the same bench)."""
    from .numerics.fft import clear_cache
    from .physics.statics import solve_equilibrium

    best = math.inf
    for _ in range(repeats):
        clear_cache()
        t0 = time.perf_counter()
        st = solve_equilibrium(scene, **kw)
        best = min(best, time.perf_counter() - t0)
    return st, best


#: the first call of a new process, after its imports, as ``softdrop scene FILE --json``
#: makes it (its wall_time_s); printed in seconds
_UNIFORM_FRESH = """
import softdrop_cli as sd, softdrop_cli.physics.statics
print(sd.equilibrium(sd.paper_scene(tolerance=1e-6)).wall_time_s)
"""
_GRADED_FRESH = """
import softdrop_cli as sd, softdrop_cli.physics.statics
scene = sd.paper_scene(tolerance=1e-6, gradient_model="full",
                       gradient=sd.Gradient("surface_energy", relative_variation=0.6))
print(sd.equilibrium(scene).wall_time_s)
"""
_PAPER_FRESH = """
import math, time, scipy.optimize
from softdrop_cli.bench import paper_procedure_equilibrium
from softdrop_cli.physics.params import StaticScene
scene = StaticScene(50e-6, 1000.0, 0.04, 1.0, 600 * math.pi * 1e-12, 0.064)
t0 = time.perf_counter()
paper_procedure_equilibrium(scene)
print(time.perf_counter() - t0)
"""


def _first_call_in_new_process(code: str) -> float:
    """Run ``code`` in a new interpreter (this one's) and return the float it prints last."""
    import subprocess
    import sys

    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True)
    return float(out.stdout.split()[-1])


@register("models")
def bench_models(*, quick: bool = False) -> list[Row]:
    """The full model's cost: against the paper's procedure and against a uniform layer.

    'paper procedure': numpy FFT N = 2^14, z-quadrature energy, Nelder-Mead (written plainly,
    ``paper_procedure_equilibrium``) on the uniform paper scene; 'uniform 1e-6' our uniform
    equilibrium at tolerance 1e-6, everything a call costs (plans rebuilt); 'time x' is the
    paper procedure's time over ours (target >= 40); each the best of three calls (one with
    ``quick``); the rows 'new process' time the first call of a new interpreter after its
    imports, as ``softdrop scene FILE --json`` reports it (its ``wall_time_s``), the paper's
    procedure likewise.  'surface energy 60 %': the full model at
    60 % of 40 mN/m on 1 kPa, tolerance 1e-6 (Delta theta to ~1e-5 deg), 'time x' over the
    uniform equilibrium at the same tolerance (target <= 3; its 'new process' row over the
    uniform one's: there the first call's fixed costs, ~0.1 s, dilute the ratio, so the warm
    row is the one that measures the model).  Errors against tolerance-1e-8
    (uniform: 1e-10) references; est = the solver's own estimate.
    """
    import math

    from .physics.params import Gradient, StaticScene

    uniform = StaticScene(50e-6, 1000.0, 0.04, 1.0, 600 * math.pi * 1e-12, 0.064)
    rows = []
    repeats = 1 if quick else 3          # best of three calls each, the paper's procedure too
    ref_u, _ = _cold_equilibrium(uniform, tolerance=1e-10)
    t_paper = math.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        tl, tr, nfev = paper_procedure_equilibrium(uniform)
        t_paper = min(t_paper, time.perf_counter() - t0)
    ours, t_ours = _cold_equilibrium(uniform, repeats, tolerance=1e-6)
    rows.append({"what": "paper procedure (uniform)", "time_s": t_paper, "evaluations": nfev,
                 "err_deg": abs(math.degrees(tl - ref_u.theta_left_rad)), "est_deg": "",
                 "time x": 1.0})
    rows.append({"what": "uniform 1e-6", "time_s": t_ours, "evaluations": ours.n_evaluations,
                 "err_deg": abs(math.degrees(ours.theta_left_rad - ref_u.theta_left_rad)),
                 "est_deg": math.degrees(ours.error_estimate["theta_left_rad"]),
                 "time x": t_paper / t_ours})
    # as a user calls it: the first call of a new process, its modules imported (both sides)
    t_paper_fresh = min(_first_call_in_new_process(_PAPER_FRESH) for _ in range(repeats))
    t_fresh = min(_first_call_in_new_process(_UNIFORM_FRESH) for _ in range(repeats))
    rows.append({"what": "paper procedure, new process", "time_s": t_paper_fresh,
                 "evaluations": nfev, "err_deg": "", "est_deg": "", "time x": 1.0})
    rows.append({"what": "uniform 1e-6, new process", "time_s": t_fresh,
                 "evaluations": ours.n_evaluations, "err_deg": "", "est_deg": "",
                 "time x": t_paper_fresh / t_fresh})
    graded = dataclasses.replace(uniform, gradient=Gradient("surface_energy", 0.024, 50e-6))
    ref_g, _ = _cold_equilibrium(graded, tolerance=1e-8, gradient_model="full")
    full, t_full = _cold_equilibrium(graded, repeats, tolerance=1e-6, gradient_model="full")
    rows.append({"what": "surface energy 60 % full 1e-6", "time_s": t_full,
                 "evaluations": full.n_evaluations,
                 "err_deg": abs(math.degrees(full.delta_theta_rad - ref_g.delta_theta_rad)),
                 "est_deg": math.degrees(full.error_estimate["delta_theta_rad"]),
                 "time x": t_full / t_ours})
    t_graded_fresh = min(_first_call_in_new_process(_GRADED_FRESH) for _ in range(repeats))
    rows.append({"what": "surface energy 60 % full 1e-6, new process", "time_s": t_graded_fresh,
                 "evaluations": full.n_evaluations, "err_deg": "", "est_deg": "",
                 "time x": t_graded_fresh / t_fresh})
    rows += _stiffness_against_fe(quick)
    return rows


FE_STIFFNESS_50 = 0.974021       # deg: the converged FE value (tests/fe_reference.py), +- 1.4e-5


def _stiffness_against_fe(quick: bool) -> list[Row]:
    """The full stiffness model at 50 % of 5 kPa against the finite-element solution of the
    same problem (tests/fe_reference.py, a test dependency) at the mesh level that reaches
    ~1e-4 deg: 'time x' is the FE's time over ours (target >= 5; ours the best of three
    calls, that FE level the best of two).  Errors against the
    converged FE value.  Without ``quick`` a last row solves at tolerance 1e-5, the loosest
    whose own Delta theta *estimate* is below 1e-4 deg (2.5e-4 at 1e-4, 3.1e-4 at 1e-3,
    measured at a0c0c87): its 'time x' is the finer FE level's time over its own, the
    comparison at equal certified accuracy."""
    import math
    import sys
    from pathlib import Path

    from .physics.params import Gradient, StaticScene

    scene = StaticScene(50e-6, 5000.0, 0.04, 1.0, 600 * math.pi * 1e-12, 0.064,
                        Gradient("shear_modulus", 2500.0, 50e-6))
    rows = []
    # the best of three calls of ours and of two FE solves (one each with ``quick``): both
    # sides' best case, as the paper's procedure against the uniform layer (a shared machine
    # only adds: in two runs of one day ours took 1.0 s and 1.9 s, the FE 5.4 s and 6.6 s)
    repeats = 1 if quick else 3
    ours, t_ours = _cold_equilibrium(scene, repeats, tolerance=1e-3, gradient_model="full")
    rows.append({"what": "stiffness 50 % full 1e-3", "time_s": t_ours,
                 "evaluations": ours.n_evaluations,
                 "err_deg": abs(math.degrees(ours.delta_theta_rad) - FE_STIFFNESS_50),
                 "est_deg": math.degrees(ours.error_estimate["delta_theta_rad"]), "time x": 1.0})
    tests = Path(__file__).resolve().parent.parent / "tests"
    try:
        sys.path.insert(0, str(tests))
        import fe_reference as fr            # noqa: PLC0415
    except ImportError as exc:                # scikit-fem (test extra) absent
        rows.append({"what": f"FE not available ({exc})", "time_s": "", "evaluations": "",
                     "err_deg": "", "est_deg": "", "time x": ""})
        return rows
    finally:
        sys.path.remove(str(tests))
    for level in ([-1] if quick else [-1, 0]):
        t_fe = math.inf
        for _ in range(2 if level == -1 and not quick else 1):
            t0 = time.perf_counter()
            # second-order differences in R: on this scene they move Delta theta by 2e-8 deg
            # (fe_reference), far below the accuracy compared, and cost fewer inner minima
            fe = fr.fe_equilibrium(scene, level=level, order=2)
            t_fe = min(t_fe, time.perf_counter() - t0)
        rows.append({"what": f"stiffness 50 % FE level {level} ({fe.n_dof} dof)", "time_s": t_fe,
                     "evaluations": fe.n_fe_solves,
                     "err_deg": abs(math.degrees(fe.delta_theta_rad) - FE_STIFFNESS_50),
                     "est_deg": "", "time x": t_fe / t_ours})
    if not quick:
        fine, t_fine = _cold_equilibrium(scene, tolerance=1e-5, gradient_model="full")
        rows.append({"what": "stiffness 50 % full 1e-5", "time_s": t_fine,
                     "evaluations": fine.n_evaluations,
                     "err_deg": abs(math.degrees(fine.delta_theta_rad) - FE_STIFFNESS_50),
                     "est_deg": math.degrees(fine.error_estimate["delta_theta_rad"]),
                     "time x": t_fe / t_fine})
    return rows


def _velocity_rows(scene, reference_tolerance: float, tolerances) -> list[Row]:
    """Time per velocity solve (t_v = 0.03 s, n = 2/3) against the achieved error of v (against
    the solve at ``reference_tolerance``) and the solver's estimate, one row per tolerance.
    The first-order moving model (the paper's), its estimate without the modelling-error bound
    (the discretisation error the tolerance controls); the full model: ``velocity_full``."""
    from .physics.dynamics import droplet_velocity

    kw = {"relaxation_time_s": 0.03, "exponent": 2.0 / 3.0, "gradient_model": "first_order",
          "model_error": False}

    def est(r):
        return r.error_estimate["velocity_m_s"] - r.model_error_estimate["velocity_m_s"]

    ref = droplet_velocity(scene, tolerance=reference_tolerance, **kw)
    rows, t_first = [], None
    for tol in tolerances:
        t0 = time.perf_counter()
        res = droplet_velocity(scene, tolerance=tol, **kw)
        t = time.perf_counter() - t0
        t_first = t_first or t
        rows.append({"tolerance": tol, "grid_points": res.static.grid_points if res.static else "",
                     "time_s": t, "time x": t / t_first, "evaluations": res.n_evaluations,
                     "v_um_s": res.velocity_m_s * 1e6,
                     "v_err_rel": abs(res.velocity_m_s / ref.velocity_m_s - 1.0),
                     "v_est_rel": est(res) / res.velocity_m_s,
                     "ref_est_rel": est(ref) / ref.velocity_m_s})
    return rows


@register("velocity_full")
def bench_velocity_full(*, quick: bool = False) -> list[Row]:
    """The full moving model on a stiffness gradient, 90 % of 5 kPa (t_v = 0.03 s, n = 2/3), at
    tolerance 1e-4 and 2e-5 (the loosest whose speed estimate is below 1e-4 relative: 5.2e-5;
    at 5e-5 it is 1.3e-4) (--quick 1e-3), against a full-model static equilibrium of the same
    scene at the same tolerance: ``ratio`` = velocity solve time (its own static state
    included) / static solve time (target <= 10), ``ratio_motion`` the same without the
    velocity's static solve.  The full model's static asymmetry at 90 % is below the paper's
    1.8 deg threshold (it would be pinned), so the threshold is set to 0 to measure the speed.
    ``v_est_rel``: the solver's error estimate of v, relative; the first-order speed beside it
    (``v_first_um_s``)."""
    import math

    from .physics.dynamics import droplet_velocity
    from .physics.params import Gradient, StaticScene
    from .physics.statics import solve_equilibrium

    scene = StaticScene(50e-6, 5000.0, 0.04, 1.0, 600 * math.pi * 1e-12, 0.064,
                        Gradient("shear_modulus", 4500.0, 50e-6, "arctan"))
    rows = []
    for tol in ([1e-3] if quick else [1e-4, 2e-5]):
        kw = {"relaxation_time_s": 0.03, "exponent": 2.0 / 3.0, "threshold_deg": 0.0,
              "tolerance": tol}
        t0 = time.perf_counter()
        st = solve_equilibrium(scene, tolerance=tol, gradient_model="full")
        t_static = time.perf_counter() - t0
        t0 = time.perf_counter()
        res = droplet_velocity(scene, gradient_model="full", static=st, **kw)
        t_motion = time.perf_counter() - t0
        t_velocity = t_static + t_motion        # a velocity solve starts with that static state
        first = droplet_velocity(scene, gradient_model="first_order", model_error=False, **kw)
        rows.append({"tolerance": tol, "model": res.gradient_model_used, "status": res.status,
                     "grid_points": res.static.grid_points if res.static else "",
                     "static_s": t_static, "velocity_s": t_velocity,
                     "ratio": t_velocity / t_static, "ratio_motion": t_motion / t_static,
                     "evaluations": res.n_evaluations, "v_um_s": res.velocity_m_s * 1e6,
                     "v_est_rel": res.error_estimate["velocity_m_s"] / res.velocity_m_s,
                     "dtheta_deg": math.degrees(st.delta_theta_rad),
                     "work_check_rel": res.dissipation_work_rate_W_m / res.dissipation_W_m - 1.0,
                     "v_first_um_s": first.velocity_m_s * 1e6})
    return rows


@register("velocity")
def bench_velocity(*, quick: bool = False) -> list[Row]:
    """Velocity solve (surface-energy gradient, 5 % of 40 mN/m, t_v = 0.03 s, n = 2/3): time
    against the achieved error of v (reference tolerance 1e-9; --quick, whose rows stop at
    1e-6, 1e-8) and the estimated error."""
    # the reference only has to lie well below the smallest error measured: at 1e-8 its
    # estimate is 7.9e-7 relative (5e-7 from the 1e-9 solve), 16x below the 1.3e-5 error of
    # the 1e-6 row, in 6 s instead of 16 s
    return _velocity_rows(_graded_scene(0.05), 1e-8 if quick else 1e-9,
                          [1e-4, 1e-6] if quick else [1e-4, 1e-5, 1e-6, 1e-7, 1e-8])


@register("velocity_stiffness")
def bench_velocity_stiffness(*, quick: bool = False) -> list[Row]:
    """Velocity solve on a stiffness gradient (70 % of 5 kPa, t_v = 0.03 s, n = 2/3): time against
    the achieved error of v (reference tolerance 1e-5, itself estimated to ~1e-5 relative) and
    the estimated error.  Not part of ``make figures`` (the reference alone takes ~80 s)."""
    import math

    from .physics.params import Gradient, StaticScene

    scene = StaticScene(50e-6, 5000.0, 0.04, 1.0, 600 * math.pi * 1e-12, 0.064,
                        Gradient("shear_modulus", 3500.0, 50e-6, "arctan"))
    return _velocity_rows(scene, 1e-5, [1e-3] if quick else [1e-3, 3e-4, 1e-4])


# --------------------------------------------------------------------------
# benchmark: sweep machinery (2-worker speed-up, per-point overhead)
# --------------------------------------------------------------------------
_SWEEP_BENCH_GRID = """\
[sweep]
kind = "scene"
name = "bench"

[substrate]
thickness_um = 50.0
shear_modulus_kPa = {{ start = 0.5, stop = 4.0, num = 5, spacing = "log" }}
surface_energy_mN_m = {{ start = 10, stop = 50, num = 10 }}

[droplet]
area_um2 = 1884.955592153876
surface_tension_mN_m = 64.0

[numerics]
tolerance = {tolerance}
"""


def _spin(n: int) -> float:
    """A pure-Python busy loop (calibration of the machine's parallelism); its duration in s."""
    t0 = time.perf_counter()
    x = 0
    for i in range(n):
        x += i
    return time.perf_counter() - t0


def _machine_parallel_speedup(n: int = 5_000_000) -> float:
    """Throughput of two concurrent busy loops relative to one (2.0 on two idle cores)."""
    from concurrent.futures import ProcessPoolExecutor

    with ProcessPoolExecutor(2) as pool:
        list(pool.map(_spin, [n // 10] * 2))  # start the processes
        one = pool.submit(_spin, n).result()
        t0 = time.perf_counter()
        list(pool.map(_spin, [n, n]))
        two = time.perf_counter() - t0
    return 2.0 * one / two


@register("sweep")
def bench_sweep(*, quick: bool = False) -> list[Row]:
    """Sweep machinery on a 5 x 10 = 50-scene grid (kind "scene"): speed-up and overhead.

    direct = the same 50 solves in a plain loop in this process (no joblib, journal, HDF5).
    sweep_1w / sweep_2w = run_sweep with 1 / 2 loky workers (warm pool), journal fsynced per
    point, HDF5 written at the end. speedup = t(1 worker) / t(2 workers) (target >= 1.7 on
    2 cores); vs_direct = t(direct) / t(variant); overhead_ms = (t(variant) * workers -
    t(direct)) / points, the machinery's cost per point in worker time, and overhead_ratio =
    that / the mean direct solve time (numerics.tolerance 1e-5, --quick 1e-4). solve_ms = mean
    solve time measured inside the workers; machinery_ms = (t(variant) * workers - time in the
    solves) / points: dispatch, IPC, journal and HDF5, i.e. the overhead outside the solver.
    Medians over interleaved repeats. 'cold' = the one-off cost of starting the pool;
    'machine' = the speed-up two busy loops get right now: well below 2 means other processes
    share the cores and the sweep speed-up above is limited by that, not by the machinery.
    """
    import statistics
    import tempfile
    from pathlib import Path

    from .sweep.grid import parse_grid
    from .sweep.kinds import KINDS
    from .sweep.runner import run_sweep

    tolerance = 1e-4 if quick else 1e-5
    repeats = 1 if quick else 3
    grid = parse_grid(_SWEEP_BENCH_GRID.format(tolerance=tolerance), "bench.toml")
    n = grid.size
    points = [grid.point(i) for i in range(n)]
    scene_run = KINDS["scene"].run

    def direct() -> float:
        t0 = time.perf_counter()
        for p in points:
            scene_run(p)
        return time.perf_counter() - t0

    with tempfile.TemporaryDirectory() as tmp:
        count = iter(range(10**6))

        in_worker: dict[int, list[float]] = {1: [], 2: []}

        def sweep(workers: int) -> float:
            import h5py

            out = Path(tmp) / f"bench-{next(count)}.h5"
            t0 = time.perf_counter()
            report = run_sweep(grid, out, workers=workers, checkpoint_s=-1)
            t = time.perf_counter() - t0
            if report.counts["ok"] != n:
                raise RuntimeError(f"bench sweep: {report.counts}")
            with h5py.File(out, "r") as h5:
                in_worker[workers].append(float(np.sum(h5["scene/wall_time_s"][()])))
            return t

        t0 = time.perf_counter()
        small = parse_grid(_SWEEP_BENCH_GRID.format(tolerance=1e-3).replace("num = 10", "num = 1"),
                           "warm.toml")
        run_sweep(small, Path(tmp) / "warm.h5", workers=2, checkpoint_s=-1)  # start the pool
        cold_start = time.perf_counter() - t0
        scene_run(points[0])  # warm this process too (imports, FFT plans)
        t: dict[str, list[float]] = {"direct": [], "sweep_1w": [], "sweep_2w": []}
        for r in range(repeats):
            order = ["direct", "sweep_1w", "sweep_2w"]
            order = order[r % 3:] + order[: r % 3]
            for k in order:
                t[k].append(direct() if k == "direct" else sweep(1 if k == "sweep_1w" else 2))

    machine = _machine_parallel_speedup()
    med = {k: statistics.median(v) for k, v in t.items()}
    speedup = statistics.median(a / b for a, b in zip(t["sweep_1w"], t["sweep_2w"]))
    solve = med["direct"] / n
    rows: list[Row] = []
    for k, workers in (("direct", 1), ("sweep_1w", 1), ("sweep_2w", 2)):
        over = (med[k] * workers - med["direct"]) / n if k != "direct" else 0.0
        solves = statistics.median(in_worker[workers]) if k != "direct" else med["direct"]
        rows.append({
            "variant": k,
            "points": n,
            "workers": workers,
            "time_s": med[k],
            "per_point_ms": 1e3 * med[k] / n,
            "speedup": speedup if k == "sweep_2w" else 1.0 if k == "sweep_1w" else math.nan,
            "vs_direct": med["direct"] / med[k],
            "overhead_ms": 1e3 * over,
            "overhead_ratio": over / solve,
            "solve_ms": 1e3 * solves / n,
            "machinery_ms": 1e3 * (med[k] * workers - solves) / n,
        })
    rows.append({"variant": "cold: pool start + 5-point warm-up sweep",
                 "points": small.size, "workers": 2, "time_s": cold_start, "per_point_ms": math.nan,
                 "speedup": math.nan, "vs_direct": math.nan, "overhead_ms": math.nan,
                 "overhead_ratio": math.nan, "solve_ms": math.nan, "machinery_ms": math.nan})
    rows.append({"variant": "machine: 2 busy loops vs 1 (2 = two idle cores)", "points": 0,
                 "workers": 2, "time_s": math.nan, "per_point_ms": math.nan, "speedup": machine,
                 "vs_direct": math.nan, "overhead_ms": math.nan, "overhead_ratio": math.nan,
                 "solve_ms": math.nan, "machinery_ms": math.nan})
    return rows


# --------------------------------------------------------------------------
# driver
# --------------------------------------------------------------------------
def _header() -> str:
    import platform

    import scipy

    parts = [f"python {platform.python_version()}", f"numpy {np.__version__}", f"scipy {scipy.__version__}"]
    try:
        from softdrop_cli.numerics.fft import backend_info

        info = backend_info()
        if info.get("pyfftw_version"):
            parts.append(f"pyfftw {info['pyfftw_version']} (FFTW {info.get('fftw_version', '?')})")
        else:
            parts.append("pyfftw unavailable")
    except Exception:  # header is informational only
        pass
    parts.append(f"{platform.machine()}, {_ncpu()} CPUs")
    return ", ".join(parts)


def _ncpu() -> int | str:
    import os

    try:
        return len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        return os.cpu_count() or "?"


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m softdrop_cli.bench", description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="smaller, faster runs")
    parser.add_argument(
        "--only",
        metavar="NAME",
        action="append",
        help=f"run only this benchmark (repeatable); one of: {', '.join(BENCHMARKS)}",
    )
    parser.add_argument("--list", action="store_true", help="list benchmarks and exit")
    parser.add_argument("--out", metavar="FILE.h5",
                        help="also write every table to HDF5 (one group per benchmark, one "
                             "dataset per column; read by softdrop figures)")
    args = parser.parse_args(argv)

    if args.list:
        for name, fn in BENCHMARKS.items():
            print(f"{name:12s} {(fn.__doc__ or '').strip().splitlines()[0] if fn.__doc__ else ''}")
        return 0
    names = args.only or list(BENCHMARKS)
    unknown = [n for n in names if n not in BENCHMARKS]
    if unknown:
        parser.error(f"unknown benchmark(s) {', '.join(unknown)}; allowed: {', '.join(BENCHMARKS)}")

    if args.out:
        import os

        parent = os.path.dirname(os.path.abspath(args.out))
        if not os.path.isdir(parent):
            parser.error(f"--out {args.out}: directory {parent} does not exist")
    print(_header())
    tables: dict[str, tuple[list[Row], str, float]] = {}
    for name in names:
        fn = BENCHMARKS[name]
        doc = (fn.__doc__ or "").strip()
        print()
        print(f"== {name}: {doc.splitlines()[0] if doc else ''}")
        t0 = time.perf_counter()
        rows = fn(quick=args.quick)
        print(format_table(rows))
        rest = [ln.strip() for ln in doc.splitlines()[1:] if ln.strip()]
        if rest:
            print("   " + "\n   ".join(rest))
        print(f"   ({time.perf_counter() - t0:.1f} s)")
        tables[name] = (rows, doc, time.perf_counter() - t0)
    if args.out:
        write_tables(args.out, tables, quick=args.quick)
        print(f"\nwrote {args.out}")
    return 0


def write_tables(path: str, tables: dict[str, tuple[list[Row], str, float]], *,
                 quick: bool = False) -> None:
    """The benchmark tables as HDF5 (:func:`softdrop_cli.io.bench_file.write_bench_file`)."""
    from softdrop_cli.io.bench_file import write_bench_file

    write_bench_file(path, tables, header=_header(), quick=quick)


if __name__ == "__main__":
    sys.exit(main())
