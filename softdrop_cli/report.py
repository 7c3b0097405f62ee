"""The reproduction report (``softdrop report``): the paper's claims against our numbers.

Reads the same result files as ``softdrop figures`` (HDF5 only, no physics) and writes Markdown:
one row per claim of the paper with our computed number, its error estimate and a verdict,
``holds`` / ``does not hold`` / ``not available`` (no data, or the solver failed). Every verdict
follows a rule stated in the row, fixed in this file; nothing is tuned to the outcome.

Then the modelling choices the paper leaves open (docs/model.md), each with its effect measured from
the small sweeps of ``configs/fig_model_*.toml`` and the dissipation-convention pairs of the
velocity sweeps.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from datetime import datetime, timezone
from pathlib import Path

import numpy as np

import softdrop_cli
from softdrop_cli import figdata as fd
from softdrop_cli.io.atomic import atomic_write
from softdrop_cli.schema import ASYMMETRY_POINT, GRADED_PROPERTIES, THRESHOLD, VELOCITY

__all__ = ["Claim", "Choice", "HOLDS", "FAILS", "NA", "claims", "modelling_choices",
           "render_markdown", "write_report"]

HOLDS, FAILS, NA = "holds", "does not hold", "not available"
B_TOLERANCE = 0.03          # |b - b_paper|: about the difference of the paper's two exponents
UNIVERSAL_TOLERANCE = 0.20  # max/min - 1 of v across means at equal gradient ("largely universal")
ABOUT_1_KPA = (0.7, 1.4)    # "about 1 kPa or lower": the largest reaching mean lies in this range
RV_LIMIT = 0.6              # the paper's |a|/G <= 0.6
LABEL = {name: g.short.capitalize() for name, g in GRADED_PROPERTIES.items()}
PAPER_B = {"surface_energy": 1.48, "shear_modulus": 1.51}


@dataclass
class Claim:
    key: str
    claim: str
    paper: str
    ours: str
    error: str
    verdict: str
    rule: str = ""
    notes: list[str] = field(default_factory=list)


@dataclass
class Choice:
    choice: str
    ours: str
    alternatives: str
    effect: str
    error: str


def _g(x: float, digits: int = 4) -> str:
    return "n/a" if x is None or not math.isfinite(x) else f"{x:.{digits}g}"


def _pct(x: float, digits: int = 3) -> str:
    return "n/a" if not math.isfinite(x) else f"{100 * x:.{digits}g} %"


def _why(files: list[fd.SweepData], what: str) -> str:
    if not files:
        return f"no {what} results among the input files"
    msgs = [m for f in files for m in f.failures()]
    return msgs[0] if msgs else f"no computed {what} points"


def _value_at(series: fd.Series | None, mean: float) -> int | None:
    if series is None:
        return None
    k = np.flatnonzero(np.isclose(series.x, mean))
    return int(k[0]) if k.size else None


def _fixed_other(files: list[fd.SweepData], prop: str) -> float | None:
    other = next(g.mean_key for name, g in GRADED_PROPERTIES.items() if name != prop)
    values = {f.fixed("substrate", other) for f in files} - {None}
    return float(values.pop()) if len(values) == 1 else None


# --------------------------------------------------------------------------------------------
# the claims
# --------------------------------------------------------------------------------------------


def _claim_threshold_input(inv: fd.Inventory) -> Claim:
    c = Claim("threshold", "Motion starts at a contact-angle difference of 1.8° (from its ref. r5)",
              "1.8°", "", "", NA, "input: motion.threshold_deg of every sweep; error = the largest "
              "| |Δθ| at the computed threshold − input |")
    files = [f for f in inv.sweeps if f.kind in ("threshold", "velocity", "asymmetry")]
    values = sorted({float(f.fixed("motion", "threshold_deg")) for f in files
                     if f.fixed("motion", "threshold_deg") is not None})
    if not values:
        c.ours = "no sweep files"
        return c
    c.ours = ", ".join(f"{v:g}°" for v in values) + " (input of every sweep)"
    dev = []
    for f in inv.of("threshold"):
        d = f.data.get("delta_theta_at_threshold_deg")
        if d is not None:
            ok = f.status == "ok"
            dev += list(np.abs(np.abs(d[ok]) - float(f.fixed("motion", "threshold_deg") or 1.8)))
    c.error = f"{max(dev):.1e}°" if dev else "-"
    c.verdict = HOLDS if values == [1.8] else FAILS
    return c


def _thresholds(inv: fd.Inventory):
    se, se_files = fd.threshold_series(inv, "surface_energy")
    st, st_files = fd.threshold_series(inv, "shear_modulus")
    return se, se_files, st, st_files


def _claim_more_effective(inv: fd.Inventory) -> Claim:
    c = Claim("more_effective", "The surface-energy gradient reaches the threshold at a smaller "
              "relative variation |a|/mean than the stiffness gradient (Fig. dalpha)",
              "yes (qualitative)", "", "", NA,
              "compare the threshold |a|/mean of both gradients at the common scene G = 1 kPa, "
              "γs = 40 mN/m (and their ranges over all means)")
    se, se_files, st, st_files = _thresholds(inv)
    if se is None or not np.any(se.ok):
        c.ours = f"surface energy: {NA} ({_why(se_files, 'surface-energy threshold')})"
        return c
    g_se = _fixed_other(se_files, "surface_energy") or 1.0
    gs_st = _fixed_other(st_files, "shear_modulus") or 40.0
    i = _value_at(se, gs_st)
    rv_se = se.extra["relative_variation"][i] if i is not None and se.ok[i] else math.nan
    e_se = se.extra["relative_variation_error"][i] if i is not None else math.nan
    rng_se = se.extra["relative_variation"][se.ok]
    parts = [f"surface energy (G = {g_se:g} kPa): {_pct(rv_se)} at γs = {gs_st:g} mN/m "
             f"({_pct(rng_se.min())}–{_pct(rng_se.max())} over γs = "
             f"{se.x[se.ok].min():g}–{se.x[se.ok].max():g} mN/m)"]
    computed = st is not None and np.any(np.isin(st.status, ["ok", "no_threshold_in_range"]))
    if not computed:
        c.ours = parts[0] + f"; stiffness: {NA}"
        c.error = f"{e_se:.1e} (surface energy)" if math.isfinite(e_se) else "-"
        c.notes.append(f"stiffness: {_why(st_files, 'stiffness threshold')}")
        return c
    j = _value_at(st, g_se)
    if j is None or st.status[j] not in ("ok", "no_threshold_in_range"):
        c.ours = parts[0] + f"; stiffness at G = {g_se:g} kPa: {NA}"
        return c
    if st.status[j] == "no_threshold_in_range":
        rv_st, txt = math.inf, f"no threshold for |a| < G at G = {g_se:g} kPa"
    else:
        rv_st = st.extra["relative_variation"][j]
        txt = f"{_pct(rv_st)} at G = {g_se:g} kPa"
    rng_st = st.extra["relative_variation"][st.ok]
    parts.append(f"stiffness (γs = {gs_st:g} mN/m): {txt}"
                 + (f" ({_pct(rng_st.min())}–{_pct(rng_st.max())} over the means that reach it)"
                    if rng_st.size else ""))
    c.ours = "; ".join(parts)
    e_st = st.extra["relative_variation_error"][j] if math.isfinite(rv_st) else math.nan
    c.error = f"{_g(e_se, 2)} / {_g(e_st, 2)} (absolute, of |a|/mean)"
    c.verdict = HOLDS if rv_se < rv_st else FAILS
    return c


def _claim_stiffness_1kpa(inv: fd.Inventory) -> Claim:
    c = Claim("stiffness_1kPa", "Stiffness gradient (γs = 40 mN/m, L = 50 µm): only means Ḡ of about "
              "1 kPa or lower reach the threshold within |a|/Ḡ ≤ 0.6", "Ḡ ≲ 1 kPa", "", "", NA,
              f"the means whose threshold |a|/Ḡ ≤ {RV_LIMIT} are exactly those below a crossover, "
              f"and the largest of them lies in [{ABOUT_1_KPA[0]:g}, {ABOUT_1_KPA[1]:g}] kPa")
    _, _, st, st_files = _thresholds(inv)
    if st is None or not np.any(np.isin(st.status, ["ok", "no_threshold_in_range"])):
        c.ours = NA
        c.notes.append(_why(st_files, "stiffness threshold"))
        return c
    done = np.isin(st.status, ["ok", "no_threshold_in_range"])
    rv = np.where(st.status == "ok", st.extra["relative_variation"], np.inf)
    reach = done & (rv <= RV_LIMIT)
    means = st.x
    yes, no = means[reach], means[done & ~reach]
    c.ours = (f"reach it: {(', '.join(f'{m:g}' for m in yes) + ' kPa') if yes.size else 'none'}; do not: "
              f"{', '.join(f'{m:g}' for m in no) or 'none'} kPa")
    if (~done).any():
        c.notes.append(f"{(~done).sum()} mean(s) not computed: {', '.join(f'{m:g}' for m in means[~done])} kPa")
    errs = st.extra["relative_variation_error"][reach]
    c.error = f"|a|/Ḡ to {_g(np.nanmax(errs), 2)}" if errs.size else "-"
    monotone = yes.size == 0 or no.size == 0 or yes.max() < no.min()
    c.verdict = HOLDS if (yes.size and monotone and ABOUT_1_KPA[0] <= yes.max() <= ABOUT_1_KPA[1]) else FAILS
    if not monotone:
        c.notes.append("the means that reach the threshold are not all below those that do not")
    return c


def _claim_falls_with_mean(inv: fd.Inventory, prop: str) -> Claim:
    sym = "γs" if prop == "surface_energy" else "Ḡ"
    unit = fd.PROPERTY_UNIT[prop]
    c = Claim(f"falls_{prop}", f"{LABEL[prop]} gradient: the threshold "
              f"gradient falls as the mean {sym} falls (Fig. dalpha c, d)", "falls with the mean",
              "", "", NA, "threshold max slope 2a/(πL) increases with the mean at every step, by "
              "more than the error estimates")
    s, files = fd.threshold_series(inv, prop)
    if s is not None and s.ok.sum() == 0 and s.status.size >= 2 and np.all(
            s.status == "no_threshold_in_range"):
        # the premise fails: no mean has a threshold at all, so none can fall with the mean
        c.ours = (f"no threshold within the searched range at any mean ({', '.join(f'{m:g}' for m in s.x)} "
                  f"{unit})")
        c.verdict = FAILS
        c.notes.append("the threshold search goes to |a| = 0.95 of the mean with the full model")
        return c
    if s is None or s.ok.sum() < 2:
        c.ours = NA
        c.notes.append(_why(files, f"{fd.PROPERTY_LABEL[prop]} threshold"))
        return c
    x, y, e = s.x[s.ok], s.y[s.ok], np.nan_to_num(s.y_err[s.ok])
    rv = s.extra["relative_variation"][s.ok]
    su = fd.PROPERTY_UNIT[prop] + "/µm"
    c.ours = ("max slope " + ", ".join(f"{yy:.4g}" for yy in y) + f" {su} at {sym} = "
              + ", ".join(f"{xx:g}" for xx in x) + f" {unit}; |a|/{sym} = "
              + ", ".join(f"{100 * r:.3g} %" for r in rv))
    c.error = f"≤ {np.max(e):.1e} {su}"
    steps = np.diff(y)
    rising = bool(np.all(steps > (e[1:] + e[:-1])))
    c.verdict = HOLDS if rising else FAILS
    spread = (y.max() - y.min()) / np.mean(y)
    if not rising:
        c.notes.append(f"the threshold slope varies by only {100 * spread:.2g} % over {sym} = "
                       f"{x.min():g}–{x.max():g} {unit} (minimum at {x[np.argmin(y)]:g} {unit}); "
                       f"the threshold relative variation |a|/{sym} rises as the mean falls "
                       f"({100 * rv[np.argmin(x)]:.3g} % at {x.min():g} vs {100 * rv[np.argmax(x)]:.3g} % "
                       f"at {x.max():g} {unit})")
    none = s.status == "no_threshold_in_range"
    if none.any():
        c.notes.append(f"no threshold for |a| < mean at {', '.join(f'{m:g}' for m in s.x[none])} {unit}")
    return c


def velocity_fits(inv: fd.Inventory, prop: str, dissipation: str = "full"):
    """Per-mean and pooled power-law fits v = C slope^b of the moving points."""
    from softdrop_cli.figures import power_law

    series, files = fd.velocity_series(inv, prop, dissipation)
    per = []
    xs, ys = [], []
    for s in series:
        m = s.ok & np.isfinite(s.y) & (s.y > 0)
        fit = power_law(s.x[m], s.y[m])
        if fit is not None:
            per.append((s.mean, *fit, int(m.sum())))
        xs.append(s.x[m])
        ys.append(s.y[m])
    pooled = power_law(np.concatenate(xs), np.concatenate(ys)) if xs else None
    return per, pooled, files


def _all_pinned(inv: fd.Inventory, prop: str) -> str | None:
    """When every computed velocity point of ``prop`` is pinned (|Delta theta| below the
    threshold), the sentence that says so; else None. A speed claim's premise then fails."""
    series, _ = fd.velocity_series(inv, prop, "full")
    status = [s.status for s in series if s.status.size]
    if not status or not all(np.all(st == "pinned") for st in status):
        return None
    n = sum(st.size for st in status)
    means = ", ".join(f"{s.mean:g}" for s in series)
    return (f"every computed point is pinned ({n} points at {fd.PROPERTY_LABEL[prop]} means "
            f"{means} {fd.PROPERTY_UNIT[prop]}): the asymmetry stays below the motion threshold, "
            "so there is no speed to fit")


def _claim_exponent(inv: fd.Inventory, prop: str) -> Claim:
    from softdrop_cli.figures import pm

    b0 = PAPER_B[prop]
    sym = "γs" if prop == "surface_energy" else "Ḡ"
    c = Claim(f"b_{prop}", f"{LABEL[prop]} gradient: power law "
              f"v ∝ (gradient)^b with b ≈ {b0}", f"b ≈ {b0}", "", "", NA,
              f"the median of the per-mean exponents (v ∝ max slope^b fitted to the moving points "
              f"of each mean, full dissipation) within ±{B_TOLERANCE} of {b0}")
    per, pooled, files = velocity_fits(inv, prop)
    pinned = _all_pinned(inv, prop) if not per else None
    if pinned:                         # the premise fails: nothing moves
        c.ours, c.verdict = pinned, FAILS
        return c
    if not per:
        c.ours = NA
        c.notes.append(_why(files, f"{fd.PROPERTY_LABEL[prop]} velocity"))
        return c
    bs = np.array([p[1] for p in per])
    med = float(np.median(bs))
    c.ours = (f"median b = {med:.4f}; per mean: "
              + ", ".join(f"{pm(pb, pe)} at {sym} = {m:g}" for m, pb, pe, _, _ in per))
    if pooled is not None and len(per) > 1:
        if abs(pooled[0] - med) <= 3.0 * max(pooled[1], max(p[2] for p in per)):
            c.ours += f"; one fit over all means: {pm(pooled[0], pooled[1])}"
        else:                  # the curves do not collapse: a pooled exponent means nothing
            c.notes.append(f"the means' curves do not collapse onto one power law (a single fit "
                           f"over all of them gives {pm(pooled[0], pooled[1])}); b is per mean")
    if prop == "shear_modulus":
        c.notes.append("at small gradients (2-8 % on 5 kPa, below the threshold) b = 1.4996 ± "
                       "0.0002 → 1/n (tests/test_dynamics_stiffness.py); over the moving range "
                       "the release rate grows more slowly than a (the a², a³ terms of the "
                       "energy with G kept whole), hence b < 1.5 there")
    c.error = f"fit standard error ≤ {max(p[2] for p in per):.1g} per mean"
    c.verdict = HOLDS if abs(med - b0) <= B_TOLERANCE else FAILS
    if len(per) > 1:
        c.notes.append(f"b depends on the mean: {bs.min():.3f}–{bs.max():.3f} over {sym} = "
                       f"{per[0][0]:g}–{per[-1][0]:g}; small-v theory (docs/model.md 10): b → 1/n = 1.5")
    return c


def _common_amplitude_spread(series: list[fd.Series]):
    """max/min - 1 of v across means at each amplitude where every mean moves."""
    moving = [s for s in series if np.any(s.ok & (s.y > 0))]
    if len(moving) < 2:
        return None
    amps = None
    for s in moving:
        a = {round(float(v), 9) for v, ok, y in zip(s.extra["amplitude"], s.ok, s.y) if ok and y > 0}
        amps = a if amps is None else amps & a
    out = []
    for a in sorted(amps or ()):
        vs, es = [], []
        for s in moving:
            k = np.flatnonzero(np.isclose(s.extra["amplitude"], a))[0]
            vs.append(s.y[k])
            es.append(np.nan_to_num(s.y_err[k]) / s.y[k])
        out.append((a, max(vs) / min(vs) - 1.0, max(es), [s.mean for s in moving], vs))
    return out


def _claim_universal(inv: fd.Inventory) -> Claim:
    c = Claim("universal", "Surface-energy gradient: velocities are (largely) universal in the "
              "mean γs (Fig. velplots)", "universal", "", "", NA,
              f"at every amplitude a (mN/m) computed for all means, max/min − 1 of v across the "
              f"means ≤ {100 * UNIVERSAL_TOLERANCE:.0f} %")
    series, files = fd.velocity_series(inv, "surface_energy", "full")
    spread = _common_amplitude_spread(series)
    if not spread:
        c.ours = NA
        c.notes.append(_why(files, "surface-energy velocity") if not series else
                       "fewer than two means with moving points at a common amplitude")
        return c
    worst = max(spread, key=lambda t: t[1])
    means = worst[3]
    c.ours = (f"spread up to {100 * worst[1]:.0f} % (at a = {worst[0]:g} mN/m, γs = "
              f"{', '.join(f'{m:g}' for m in means)} mN/m)")
    c.error = f"v to ≤ {max(t[2] for t in spread):.1e} relative"
    c.verdict = HOLDS if worst[1] <= UNIVERSAL_TOLERANCE else FAILS
    # the outlier: the mean whose removal shrinks the spread most
    if len(means) > 2:
        best = None
        for drop in means:
            sp = _common_amplitude_spread([s for s in series if s.mean != drop])
            if sp and (best is None or max(t[1] for t in sp) < best[1]):
                best = (drop, max(t[1] for t in sp))
        if best is not None:
            c.notes.append(f"without γs = {best[0]:g} mN/m the spread is ≤ {100 * best[1]:.0f} %; "
                           "per amplitude (mN/m): " + ", ".join(f"{100 * t[1]:.0f} % at a = {t[0]:.3g}"
                                                               for t in spread))
    return c


def _claim_stiffness_speed(inv: fd.Inventory) -> Claim:
    c = Claim("stiffness_speed", "Stiffness gradient: velocities increase as the mean Ḡ decreases "
              "(Fig. velplots)", "faster on softer layers", "", "", NA,
              "the per-mean power-law fits, compared at the geometric middle of the slopes where "
              "every curve has moving points, decrease with Ḡ")
    per, _, files = velocity_fits(inv, "shear_modulus")
    series, _ = fd.velocity_series(inv, "shear_modulus", "full")
    pinned = _all_pinned(inv, "shear_modulus") if not per else None
    if pinned:                         # the premise fails: nothing moves
        c.ours, c.verdict = pinned, FAILS
        return c
    if len(per) < 2:
        c.ours = NA
        c.notes.append(_why(files, "stiffness velocity") if not per else "fewer than two means fitted")
        return c
    ranges = []
    for s in series:
        m = s.ok & (s.y > 0)
        if m.sum() >= 3:
            ranges.append((s.x[m].min(), s.x[m].max()))
    lo, hi = max(r[0] for r in ranges), min(r[1] for r in ranges)
    x0 = math.sqrt(lo * hi) if lo <= hi else math.sqrt(min(r[1] for r in ranges) * max(r[0] for r in ranges))
    if lo > hi:
        c.notes.append("the curves' slope ranges do not overlap: the fits are extrapolated to compare")
    v = [(m, C * x0 ** b) for m, b, _, C, _ in per]
    c.ours = f"at max slope {x0:.3g} kPa/µm: " + ", ".join(f"v = {vv:.3g} µm/s at Ḡ = {m:g} kPa"
                                                         for m, vv in v)
    rel = [float(np.nanmax(s.y_err[m] / s.y[m])) for s in series
           for m in [s.ok & (s.y > 0)] if m.any()]
    c.error = "fit" + (f" (the points' own errors ≤ {max(rel):.1e} relative)" if rel else "")
    speeds = [vv for _, vv in sorted(v)]
    c.verdict = HOLDS if all(a > b for a, b in zip(speeds, speeds[1:])) else FAILS
    return c


def claims(inv: fd.Inventory) -> list[Claim]:
    return [
        _claim_threshold_input(inv),
        _claim_more_effective(inv),
        _claim_stiffness_1kpa(inv),
        _claim_falls_with_mean(inv, "surface_energy"),
        _claim_falls_with_mean(inv, "shear_modulus"),
        _claim_exponent(inv, "surface_energy"),
        _claim_exponent(inv, "shear_modulus"),
        _claim_universal(inv),
        _claim_stiffness_speed(inv),
    ]


# --------------------------------------------------------------------------------------------
# the paper's expansion against the full model
# --------------------------------------------------------------------------------------------

# kind -> (result dataset, its modelling-error dataset, label), from the schema
FO_QUANTITY = {
    "asymmetry": ("delta_theta_deg", ASYMMETRY_POINT.field("delta_theta_deg").model_error,
                  "Δθ (deg)"),
    "threshold": ("threshold_relative_variation",
                  THRESHOLD.field("threshold_relative_variation").model_error,
                  "threshold |a|/mean"),
    "velocity": ("velocity_um_s", VELOCITY.field("velocity_um_s").model_error, "v (µm/s)")}


def _same_motion(a: fd.SweepData, b: fd.SweepData) -> bool:
    """Whether two sweeps share the moving droplet's settings (layer rheology, dissipation
    convention, threshold; a key left out is its default): a first-order speed is compared with
    the full model's under the same ones only (the velplots grids come in both dissipation
    conventions)."""
    from softdrop_cli.config import PARAMETERS

    def settings(s):
        return {(p.section, p.key): s.scene.get(p.section, {}).get(p.key, p.default)
                for p in PARAMETERS if p.section in ("viscoelastic", "motion")}

    return settings(a) == settings(b)
_SE_AMPLITUDE = THRESHOLD.field("threshold_amplitude").dataset("surface_energy")
_SE_SLOPE = THRESHOLD.field("threshold_max_slope_per_um").dataset("surface_energy")


def first_order_vs_full(inv: fd.Inventory) -> list[dict]:
    """Rows pairing each point of a first-order sweep (gradient_model = "first_order") with the
    same point of a full-model sweep (same kind, property, axes and coordinates): the two
    values, their difference and the first-order result's own modelling-error estimate.  Speeds
    pair only under the same motion settings (``_same_motion``)."""
    rows = []
    for kind, (name, model_name, label) in FO_QUANTITY.items():
        for fo in inv.of(kind, model="first_order"):
            for full in inv.of(kind, fo.prop):
                if full.axes != fo.axes or (kind == "velocity" and not _same_motion(fo, full)):
                    continue
                index = {}
                for ax in fo.axes:
                    def find(v, grid=full.coords[ax]):
                        hits = np.flatnonzero(np.isclose(grid, v, rtol=1e-9, atol=1e-12))
                        return int(hits[0]) if hits.size else None
                    index[ax] = [find(float(v)) for v in fo.coords[ax]]
                for pos in np.ndindex(fo.shape):
                    other = tuple(index[ax][i] for ax, i in zip(fo.axes, pos))
                    if None in other:
                        continue
                    a, b = fo.data[name][pos], full.data[name][other]
                    if not (math.isfinite(a) and math.isfinite(b)):
                        continue
                    where_txt = ", ".join(f"{ax} = {_g(fo.coords[ax][i])}" for ax, i in zip(fo.axes, pos))
                    rows.append({"kind": kind, "prop": fo.prop, "where": where_txt, "label": label,
                                 "first_order": a, "full": b, "difference": a - b,
                                 "model_error": fo.data.get(model_name, np.full(fo.shape, np.nan))[pos],
                                 "full_error": full.data.get(name + "_error",
                                                             np.full(full.shape, np.nan))[other]})
                break
    return rows


# --------------------------------------------------------------------------------------------
# modelling choices the paper leaves open
# --------------------------------------------------------------------------------------------


def _k2_choice(inv: fd.Inventory) -> Choice:
    ch = Choice("tangential surface stiffness k² (docs/model.md 3; not in the paper)", "k² = 1",
                "k² = 0.5, 2", NA, "-")
    thr = [f for f in inv.of("threshold", "surface_energy") if f.axes == ["surface_stiffness_k2"]]
    vel = [f for f in inv.of("velocity", "surface_energy") if f.axes == ["surface_stiffness_k2"]]
    effects, errors = [], []
    for f in thr:
        k2 = f.coords["surface_stiffness_k2"]
        a = f.data[_SE_AMPLITUDE]
        e = f.data[_SE_AMPLITUDE + "_error"]
        ok = f.status == "ok"
        if ok.any():
            ref = a[np.isclose(k2, 1.0) & ok]
            rel = "" if not ref.size else " (" + ", ".join(
                f"{100 * (aa / ref[0] - 1):+.0f} %" for aa in a[ok]) + " vs k² = 1)"
            effects.append("threshold amplitude " + ", ".join(
                f"{aa:.4g} mN/m at k² = {kk:g}" for kk, aa in zip(k2[ok], a[ok])) + rel)
            errors.append(f"threshold to {np.nanmax(e[ok]):.1e} mN/m")
        else:
            effects.append(f"threshold: {NA} ({_why([f], 'k² threshold')})")
    for f in vel:
        k2 = f.coords["surface_stiffness_k2"]
        v = f.data["velocity_um_s"]
        e = f.data["velocity_um_s_error"]
        ok = f.status == "ok"
        amp = f.fixed("gradient", "amplitude")
        if ok.any():
            ref = v[np.isclose(k2, 1.0) & ok]
            rel = "" if not ref.size else " (" + ", ".join(
                f"{100 * (vv / ref[0] - 1):+.0f} %" for vv in v[ok]) + ")"
            effects.append(f"speed at a = {amp:g} mN/m: " + ", ".join(
                f"{vv:.4g} µm/s at k² = {kk:g}" for kk, vv in zip(k2[ok], v[ok])) + rel)
            errors.append(f"v to {np.nanmax(e[ok] / v[ok]):.1e} relative")
    if effects:
        ch.effect = "; ".join(effects)
        ch.error = "; ".join(errors) or "-"
    return ch


def _dissipation_choice(inv: fd.Inventory) -> Choice:
    ch = Choice("dissipation convention (docs/model.md 9)", "full ∬τ:ε̇ (= work rate of the loads)",
                "paper's [Psolid2] = ½∬τ:ε̇", NA, "-")
    ratios, errs, db = [], [], []
    n_exp = []
    for prop in ("surface_energy", "shear_modulus"):
        full, ff = fd.velocity_series(inv, prop, "full")
        paper, _ = fd.velocity_series(inv, prop, "paper")
        n_exp += [float(f.fixed("viscoelastic", "exponent")) for f in ff
                  if f.fixed("viscoelastic", "exponent") is not None]
        for p in paper:
            f = next((s for s in full if s.mean == p.mean), None)
            if f is None:
                continue
            for k in range(p.x.size):
                j = np.flatnonzero(np.isclose(f.x, p.x[k]))
                if j.size and p.ok[k] and f.ok[j[0]] and p.y[k] > 0 and f.y[j[0]] > 0:
                    ratios.append(p.y[k] / f.y[j[0]])
                    errs.append(ratios[-1] * (np.nan_to_num(p.y_err[k]) / p.y[k]
                                              + np.nan_to_num(f.y_err[j[0]]) / f.y[j[0]]))
        pf, _, _ = velocity_fits(inv, prop, "full")
        pp, _, _ = velocity_fits(inv, prop, "paper")
        for m, b, *_ in pp:
            q = next((x for x in pf if x[0] == m), None)
            if q is not None:
                db.append(abs(b - q[1]))
    if ratios:
        n = n_exp[0] if n_exp else 2 / 3
        r = np.asarray(ratios)
        ch.effect = (f"v_paper / v_full = {r.min():.4f}–{r.max():.4f} (median {np.median(r):.4f}) over "
                     f"{r.size} points; 2^(1/n) = {2 ** (1 / n):.4f} at n = {n:.4g}; exponent b "
                     f"changes by ≤ {max(db) if db else math.nan:.1e}")
        ch.error = f"ratio to ≤ {max(errs):.1e}"
    return ch


def _profile_choice(inv: fd.Inventory) -> Choice:
    ch = Choice("gradient definition (docs/model.md 8): the paper's axis 'gradient' is undefined",
                "maximum slope a·max|g̃'| = 2a/(πL) of the arctan profile",
                "a/L, total variation 2a; tanh or linear-ramp profiles (same L)", NA, "-")
    ref, _ = fd.threshold_series(inv, "surface_energy")
    variants = [f for f in inv.of("threshold", "surface_energy") if not f.axes
                and f.scene["gradient"].get("profile", "arctan") != "arctan"]
    parts, errs = [], []
    if ref is not None:
        gs = None
        if variants:
            gs = float(variants[0].fixed("substrate", "surface_energy_mN_m"))
        i = _value_at(ref, gs if gs is not None else 40.0)
        if i is not None and ref.ok[i]:
            a = ref.extra["amplitude"][i]
            length = float(next(f for f in inv.of("threshold", "surface_energy")
                                if f.axes == ["surface_energy_mN_m"]).scene["gradient"]["length_um"])
            parts.append(f"arctan at γs = {ref.x[i]:g} mN/m: a = {a:.4g} mN/m, max slope "
                         f"{ref.y[i]:.4g} mN/m/µm; as a/L it would read {a / length:.4g} "
                         f"(× π/2), as 2a {2 * a:.4g} mN/m")
            errs.append(f"{ref.extra['amplitude_error'][i]:.1e} mN/m")
            for f in variants:
                ok = f.status.ravel()[0] == "ok"
                prof = f.scene["gradient"]["profile"]
                if not ok:
                    parts.append(f"{prof}: {NA}")
                    continue
                av = float(f.data[_SE_AMPLITUDE].ravel()[0])
                sv = float(f.data[_SE_SLOPE].ravel()[0])
                parts.append(f"{prof}: a = {av:.4g} mN/m ({100 * (av / a - 1):+.0f} %), max slope "
                             f"{sv:.4g} mN/m/µm ({100 * (sv / ref.y[i] - 1):+.0f} %)")
                errs.append(f"{float(f.data[_SE_AMPLITUDE + '_error'].ravel()[0]):.1e} mN/m")
    if parts:
        ch.effect = "; ".join(parts)
        ch.error = ", ".join(errs)
    return ch


def _functional_choice(inv: fd.Inventory) -> Choice:
    """The energy functional (docs/model.md 7.1): its effect on the uniform angle and on the
    direction of the driving force, from the functionals' sweeps."""
    from softdrop_cli.report_functionals import mirror_rows, uniform_rows

    ch = Choice("energy functional (docs/model.md 7.1): the paper's liquid arc on a flat base "
                "leaves out the work W of the droplet's loads", "the paper's E_total",
                "deformed arc (E_el + E_solid + γ L_def); free energy F = E_total − W (no minimum "
                "in Δθ: a saddle)", NA, "-")
    parts, errs = [], []
    uni = [r for r in uniform_rows(inv) if "paper" in r and "deformed_arc" in r]
    if uni:
        d = [(r["G"], r["deformed_arc"][0] - r["paper"][0]) for r in uni]
        parts.append("θ_eq (deformed arc − paper) on a uniform layer: " + ", ".join(
            f"{dd:+.3g}° at {g:g} kPa" for g, dd in d))
        errs.append(f"angles to ≤ {max(max(r['paper'][1], r['deformed_arc'][1]) for r in uni):.0e}°")
    me = [(r["G"], r["model_error"]) for r in uniform_rows(inv) if math.isfinite(r.get("model_error", math.nan))]
    if me:
        parts.append("F's modelling error (F − deformed arc)/W: " + ", ".join(
            f"{v:.2g} at {g:g} kPa" for g, v in me))
    for r in mirror_rows(inv):
        if r["energy"] == "deformed_arc" and math.isfinite(r["force"]):
            paper = next((q for q in mirror_rows(inv) if q["energy"] == "paper"
                          and q["prop"] == r["prop"] and q["mean"] == r["mean"] and q["rv"] == r["rv"]), None)
            if paper is not None and math.isfinite(paper["force"]):
                parts.append(f"{fd.PROPERTY_LABEL[r['prop']]} +{100 * r['rv']:.3g} %: driving force "
                             f"{paper['force']:+.3g} (paper) vs {r['force']:+.3g} N/m (deformed arc)"
                             + (": reversed" if paper["force"] * r["force"] < 0 else ""))
    if parts:
        ch.effect = "; ".join(parts)
        ch.error = "; ".join(errs) or "-"
    return ch


def modelling_choices(inv: fd.Inventory) -> list[Choice]:
    return [
        _functional_choice(inv),
        _k2_choice(inv),
        _dissipation_choice(inv),
        _profile_choice(inv),
        Choice("Young's angle θY (docs/model.md 1)", "90° (f = γ cos θ)", "-", "not measured here", "-"),
        Choice("contact half-width R (docs/model.md 2)", "R = (ρ/2)(sin θl + sin θr): exact vertical "
               "force balance", "-", "not measured here", "-"),
        Choice("solid surface energy (docs/model.md 7)", "exact square root of the arc length",
               "quadratic expansion", "moves the angles by degrees (docs/model.md 7); not re-measured here",
               "-"),
    ]


# --------------------------------------------------------------------------------------------
# Markdown
# --------------------------------------------------------------------------------------------


def _cell(text: str) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


def render_markdown(inv: fd.Inventory, figure_names: list[str] | None = None) -> str:
    cl = claims(inv)
    ch = modelling_choices(inv)
    now = datetime.now(timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    lines = ["# Reproduction report", "",
             "A. Bardall, S.-Y. Chen, K. E. Daniels, M. Shearer, *Gradient Induced Droplet Motion "
             "Over Soft Solids*, reproduced with softdrop "
             f"{softdrop_cli.__version__} ({now}; `softdrop report`, generated: do not edit). "
             "Numbers come from the HDF5 files listed at the end; the verdict rules are fixed in "
             "`softdrop_cli/report.py` and stated in each row.", "",
             "## The paper's claims", "",
             "Judged on the paper's functional E_total [Edef] (`[model] energy = \"paper\"`); "
             "under the other functionals see the section on the deformed-arc free energy below.",
             "",
             "| claim | paper | ours | error estimate | verdict |", "|---|---|---|---|---|"]
    for c in cl:
        lines.append(f"| {_cell(c.claim)} | {_cell(c.paper)} | {_cell(c.ours)} | {_cell(c.error)} "
                     f"| **{c.verdict}** |")
    lines += ["", "Verdict rules and notes:", ""]
    for n, c in enumerate(cl, 1):
        lines.append(f"{n}. *{c.claim}* — rule: {c.rule}."
                     + "".join(f" Note: {x}." for x in c.notes))
    lines += ["", "## Modelling choices the paper leaves open (docs/model.md), effect measured", "",
              "| choice | ours | alternatives | measured effect | error estimate |",
              "|---|---|---|---|---|"]
    for c in ch:
        lines.append(f"| {_cell(c.choice)} | {_cell(c.ours)} | {_cell(c.alternatives)} | "
                     f"{_cell(c.effect)} | {_cell(c.error)} |")
    from softdrop_cli.report_functionals import render_section

    lines += [""] + render_section(inv)
    fo_rows = first_order_vs_full(inv)
    lines += ["", "## The paper's first-order expansion against the full model", "",
              "Every claim above is judged on the full model (all orders in the gradient "
              "amplitude; `numerics.gradient_model = \"auto\"`).  The paper's method expands in "
              "the amplitude a; here the same points solved both ways, with the expansion's own "
              "modelling-error estimate (from a full-model solve of the same scene).", ""]
    if fo_rows:
        lines += ["| gradient | point | quantity | first order | full model | difference | "
                  "first-order model error (est.) | full-model error (est.) |",
                  "|---|---|---|---|---|---|---|---|"]
        for r in fo_rows:
            lines.append(f"| {LABEL.get(r['prop'], r['prop'])} | {_cell(r['where'])} | {r['label']} | "
                         f"{_g(r['first_order'], 6)} | {_g(r['full'], 6)} | {_g(r['difference'], 3)} | "
                         f"{_g(r['model_error'], 2)} | {_g(r['full_error'], 2)} |")
    else:
        lines.append("not available: no first-order sweep with a full-model counterpart")
    lines.append("")
    if figure_names:
        lines += ["## Figures", ""]
        for name in figure_names:
            lines.append(f"![{name}]({name}.png)")
            lines.append("")
    lines += ["## Input files", "", "| file | kind | gradient | points | status |", "|---|---|---|---|---|"]
    for f in inv.sweeps:
        counts = {k: int(v) for k, v in zip(*np.unique(f.status, return_counts=True))}
        lines.append(f"| `{f.path}` | {f.kind} | {f.prop} | {f.status.size} | "
                     + ", ".join(f"{v} {k}" for k, v in sorted(counts.items())) + " |")
    for s in inv.scenes:
        lines.append(f"| `{s.path}` | scene | {s.prop} | 1 | {s.status} |")
    for b in inv.benches:
        lines.append(f"| `{b.path}` | bench | - | - | {', '.join(b.tables)} |")
    for p in inv.problems:
        lines.append(f"| {_cell(p)} | | | | skipped |")
    return "\n".join(lines) + "\n"


def write_report(inv: fd.Inventory, out: str | Path, figure_names: list[str] | None = None) -> Path:
    """Write the Markdown report, atomically (a failed write leaves nothing behind)."""
    text = render_markdown(inv, figure_names)
    return atomic_write(Path(out), lambda tmp: tmp.write_text(text, encoding="utf-8"))
