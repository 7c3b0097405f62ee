"""The paper's figures from result files (``softdrop figures``): matplotlib, Agg, PNG and PDF.

Every function reads an :class:`~softdrop_cli.figdata.Inventory` (HDF5 files already read by
:func:`softdrop_cli.figdata.load`) and never computes physics: it plots the stored numbers (and
fits power laws to them). A panel whose data are missing or failed says "not available" and
why, instead of failing.

* :func:`dalpha`          Fig. "dalpha": Delta theta against |a|/mean (a: surface energy, b:
                          stiffness; 1.8 deg dashed; inset 0-5 %) and the threshold gradient
                          against the mean (c, d);
* :func:`velplots`        Fig. "velplots": speed against the maximum slope, log-log, per mean,
                          both dissipation conventions, thresholds as vertical dashed lines,
                          fitted exponent b in the legend;
* :func:`ridge`           the deformed free surface near the droplet (uniform and graded);
* :func:`work_precision`  time per solve against achieved error, from the benchmark file.

Each returns a :class:`Figure` record (the matplotlib figure, the files written, notes).
"""

from __future__ import annotations

import math
import textwrap
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from softdrop_cli import figdata as fd  # noqa: E402
from softdrop_cli.schema import GRADED_PROPERTIES  # noqa: E402

__all__ = ["Figure", "FIGURES", "dalpha", "velplots", "ridge", "work_precision", "render_all",
           "power_law"]

STYLE = {
    "font.size": 8, "axes.labelsize": 8, "axes.titlesize": 8.5, "legend.fontsize": 6.5,
    "xtick.labelsize": 7, "ytick.labelsize": 7, "lines.linewidth": 1.2, "lines.markersize": 3.5,
    "axes.grid": True, "grid.alpha": 0.25, "grid.linewidth": 0.5, "legend.framealpha": 0.85,
    "savefig.dpi": 200, "figure.dpi": 100, "pdf.fonttype": 42,
}
WIDTH_IN = 7.0                       # a two-column journal page
# labels of the graded properties, from the one table (softdrop_cli.schema.GRADED_PROPERTIES)
SYMBOL = {name: g.symbol for name, g in GRADED_PROPERTIES.items()}
SHORT_LABEL = {name: g.short for name, g in GRADED_PROPERTIES.items()}
SLOPE_LABEL = {name: f"{g.unit} per µm" for name, g in GRADED_PROPERTIES.items()}


@dataclass
class Figure:
    name: str
    fig: Any                                   # matplotlib.figure.Figure
    paths: list[Path] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)


# --------------------------------------------------------------------------------------------
# helpers
# --------------------------------------------------------------------------------------------


def _colors(inv: fd.Inventory, prop: str) -> Callable[[float], Any]:
    """One colour per mean of the graded property, the same in every figure."""
    means: set[float] = set()
    for f in inv.sweeps:
        if f.prop == prop:
            means.update(round(float(m), 12) for m in np.unique(f.mean()))
    ordered = sorted(means)
    if len(ordered) <= 10:      # distinct hues (a sequential map made neighbouring means alike)
        cmap = plt.get_cmap("tab10")
        pos = {m: i for i, m in enumerate(ordered)}
        return lambda m: cmap(pos.get(round(float(m), 12), 7))
    cmap = plt.get_cmap("viridis")
    pos = {m: (0.05 + 0.85 * i / max(len(ordered) - 1, 1)) for i, m in enumerate(ordered)}
    return lambda m: cmap(pos.get(round(float(m), 12), 0.5))


def _mean_label(prop: str, mean: float) -> str:
    return f"${SYMBOL[prop]}$ = {mean:g} {fd.PROPERTY_UNIT[prop]}"


def _short(message: str, width: int = 46, lines: int = 4) -> str:
    return "\n".join(textwrap.wrap(message, width)[:lines])


def _not_available(ax: Any, why: str) -> None:
    ax.text(0.5, 0.5, f"{fd.NOT_AVAILABLE}\n\n{_short(why)}", transform=ax.transAxes,
            ha="center", va="center", fontsize=7, color="0.35",
            bbox={"boxstyle": "round", "fc": "0.96", "ec": "0.7"})
    ax.set_xticks([])
    ax.set_yticks([])
    ax.grid(False)


def _why_missing(files: list[fd.SweepData], what: str) -> str:
    if not files:
        return f"no {what} results among the input files"
    msgs = [m for f in files for m in f.failures()]
    if msgs:
        return msgs[0]
    none = [f for f in files if f.status.size and np.all(f.status == "no_threshold_in_range")]
    if none:
        return (f"no threshold in the searched range at any mean "
                f"({none[0].status.size} means computed; see the report)")
    return f"no computed {what} points"


# the functional the figures being drawn show (``render_all(energy=...)``): figures of another
# functional than the paper's say so and are written as NAME_<functional>.png
_ENERGY = {"name": "paper"}


def _save(fig: Any, name: str, out_dir: Path, formats: tuple[str, ...]) -> list[Path]:
    out_dir.mkdir(parents=True, exist_ok=True)
    energy = _ENERGY["name"]
    if energy != "paper":
        fig.text(0.01, 0.002, f"energy functional: {energy} (docs/model.md 7.1)", fontsize=7,
                 color="0.3", ha="left", va="bottom")
        name = f"{name}_{energy}"
    paths = []
    for ext in formats:
        path = out_dir / f"{name}.{ext}"
        fig.savefig(path, bbox_inches="tight", metadata={"Creator": "softdrop figures"}
                    if ext in ("png", "pdf") else None)
        paths.append(path)
    return paths


def pm(value: float, error: float) -> str:
    """value±error with the error to one significant digit (at least 3 decimals)."""
    if not (math.isfinite(error) and error > 0):
        return f"{value:.3f}"
    digits = max(3, -int(math.floor(math.log10(error))))
    if digits > 4:                       # below the fourth decimal: say so instead
        return f"{value:.4f}±<0.0001"
    return f"{value:.{digits}f}±{error:.{digits}f}"


def power_law(x: np.ndarray, y: np.ndarray) -> tuple[float, float, float] | None:
    """Least-squares v = C x^b on log-log axes: (b, its standard error, C); None if < 3 points."""
    from softdrop_cli.physics.dynamics import power_law_fit  # a polyfit, no physics

    ok = np.isfinite(x) & np.isfinite(y) & (x > 0) & (y > 0)
    if ok.sum() < 3:
        return None
    return power_law_fit(x[ok], y[ok])


def _threshold_deg(files: list[fd.SweepData], default: float = 1.8) -> float:
    for f in files:
        v = f.fixed("motion", "threshold_deg")
        if v is not None:
            return float(v)
    return default


# --------------------------------------------------------------------------------------------
# Fig. dalpha
# --------------------------------------------------------------------------------------------


def _dtheta_panel(ax: Any, inv: fd.Inventory, prop: str, color, notes: list[str],
                  inset_max: float | None) -> None:
    series, files = fd.asymmetry_series(inv, prop)
    series = [s for s in series if np.any(s.ok & (s.extra["amplitude"] != 0))]
    sym = SYMBOL[prop]
    ax.set_xlabel(f"relative variation $|a|/{sym}$ (%)")
    ax.set_ylabel(r"contact-angle asymmetry $\Delta\theta$ (deg)")
    if not series:
        why = _why_missing(files, f"{fd.PROPERTY_LABEL[prop]} asymmetry")
        _not_available(ax, why)
        notes.append(f"dalpha {prop}: {fd.NOT_AVAILABLE}: {why}")
        return
    thr = _threshold_deg(files)
    for s in series:
        ok = s.ok
        ax.plot(100 * s.x[ok], s.y[ok], "o-", color=color(s.mean), label=_mean_label(prop, s.mean))
        if (~ok).any():
            notes.append(f"dalpha {prop} at mean {s.mean:g}: {(~ok).sum()} point(s) not ok "
                         f"({', '.join(sorted(set(s.status[~ok])))})")
    ax.axhline(thr, ls="--", color="k", lw=0.9, label=f"threshold {thr:g}°")
    ax.set_xlim(left=0)
    top = max(np.nanmax(s.y[s.ok]) for s in series)
    ax.set_ylim(0, 1.3 * max(top, thr))      # room for the inset and the legend, top left
    # a zoomed inset where the threshold is crossed at small variation (surface energy)
    crossed = any(np.any(s.ok & (s.x <= inset_max + 1e-12) & (np.abs(s.y) >= thr))
                  for s in series) if inset_max is not None else False
    if crossed and max(s.x.max() for s in series) > 2 * inset_max:
        ins = ax.inset_axes([0.09, 0.5, 0.3, 0.44])
        for s in series:
            m = s.ok & (s.x <= inset_max + 1e-12)
            ins.plot(100 * s.x[m], s.y[m], "o-", ms=2, lw=0.9, color=color(s.mean))
        ins.axhline(thr, ls="--", color="k", lw=0.8)
        ins.set_xlim(0, 100 * inset_max)
        top = max((np.nanmax(s.y[s.ok & (s.x <= inset_max + 1e-12)]) for s in series
                   if np.any(s.ok & (s.x <= inset_max + 1e-12))), default=2 * thr)
        ins.set_ylim(0, max(top * 1.05, 1.5 * thr))
        ins.set_title(f"0-{100 * inset_max:g} %", fontsize=6.5, pad=2)
        ins.tick_params(labelsize=5.5)
        ins.set_xlabel("%", fontsize=6, labelpad=1)
        ins.set_ylabel("deg", fontsize=6, labelpad=1)
        ax.legend(loc="upper left", bbox_to_anchor=(0.44, 1.0))   # right of the inset
    else:                           # curves rising to the right: the top left is free
        ax.legend(loc="upper left")


def _threshold_panel(ax: Any, inv: fd.Inventory, prop: str, color, notes: list[str]) -> None:
    s, files = fd.threshold_series(inv, prop)
    sym = SYMBOL[prop]
    unit = fd.PROPERTY_UNIT[prop]
    ax.set_xlabel(f"mean ${sym}$ ({unit})")
    ax.set_ylabel(f"threshold gradient: max slope $2a/(\\pi L)$\n({SLOPE_LABEL[prop]})")
    if s is None or not np.any(s.ok):
        why = _why_missing(files, f"{fd.PROPERTY_LABEL[prop]} threshold")
        _not_available(ax, why)
        notes.append(f"dalpha threshold {prop}: {fd.NOT_AVAILABLE}: {why}")
        return
    ok = s.ok
    err = np.where(np.isfinite(s.y_err), s.y_err, 0.0)
    ax.errorbar(s.x[ok], s.y[ok], yerr=err[ok], fmt="o-", color="C3", capsize=2,
                label="threshold max slope (left axis)", zorder=3)
    for x in s.x[ok]:
        ax.plot([x], [s.y[ok][list(s.x[ok]).index(x)]], "o", color=color(x), ms=4.5, zorder=4)
    none = s.status == "no_threshold_in_range"
    if none.any():
        top = np.nanmax(s.y[ok]) * 1.15
        ax.plot(s.x[none], np.full(none.sum(), top), "v", color="0.4", ms=5,
                label=f"no threshold for $|a| < {sym}$")
    other = ~(ok | none)
    if other.any():
        notes.append(f"dalpha threshold {prop}: {other.sum()} point(s) "
                     f"{', '.join(sorted(set(s.status[other])))}")
    if prop == "shear_modulus" or s.x.max() / max(s.x.min(), 1e-300) > 20:
        from matplotlib.ticker import FixedLocator, NullLocator

        ax.set_xscale("log")
        ax.xaxis.set_major_locator(FixedLocator(s.x))       # ticks at the means, plain numbers
        ax.xaxis.set_minor_locator(NullLocator())
        ax.set_xticklabels([f"{x:g}" for x in s.x], rotation=45 if len(s.x) > 6 else 0)
    ymax = np.nanmax(s.y[ok])
    ax.set_ylim(0, ymax * 1.45)                             # the legend on top
    twin = ax.twinx()
    twin.plot(s.x[ok], 100 * s.extra["relative_variation"][ok], "s--", color="0.5", ms=3,
              lw=0.9, label=f"threshold $|a|/{sym}$ (right axis)")
    twin.set_ylabel(f"threshold $|a|/{sym}$ (%)", color="0.4")
    twin.tick_params(axis="y", colors="0.4")
    twin.set_ylim(0, 1.45 * np.nanmax(100 * s.extra["relative_variation"][ok]))
    twin.grid(False)
    h1, l1 = ax.get_legend_handles_labels()
    h2, l2 = twin.get_legend_handles_labels()
    # the "no threshold" markers sit along the top: keep the legend off them
    ax.legend(h1 + h2, l1 + l2, loc="lower right" if none.any() else "upper center")


def dalpha(inv: fd.Inventory, out_dir: Path | None = None,
           formats: tuple[str, ...] = ("png", "pdf")) -> Figure:
    """The four panels of the paper's Fig. "dalpha" (plus a 0-5 % inset in a and b)."""
    notes: list[str] = []
    with plt.rc_context(STYLE):
        fig, axes = plt.subplots(2, 2, figsize=(WIDTH_IN, 5.6), constrained_layout=True)
        for col, prop in enumerate(("surface_energy", "shear_modulus")):
            color = _colors(inv, prop)
            fixed = "G = 1 kPa" if prop == "surface_energy" else r"$\gamma_s$ = 40 mN/m"
            fixed = _fixed_label(inv, prop) or fixed
            _dtheta_panel(axes[0, col], inv, prop, color, notes, inset_max=0.05)
            axes[0, col].set_title(f"({'ab'[col]}) {SHORT_LABEL[prop]} gradient, {fixed}")
            _threshold_panel(axes[1, col], inv, prop, color, notes)
            axes[1, col].set_title(f"({'cd'[col]}) threshold (|Δθ| = {_threshold_deg(inv.sweeps):g}°), "
                                   f"{SHORT_LABEL[prop]} gradient")
        paths = _save(fig, "dalpha", out_dir, formats) if out_dir is not None else []
    return Figure("dalpha", fig, paths, notes)


def _fixed_label(inv: fd.Inventory, prop: str) -> str | None:
    """The fixed other property of this gradient's files, e.g. 'G = 1 kPa'."""
    other = next(g.mean_key for name, g in GRADED_PROPERTIES.items() if name != prop)
    values = {f.fixed("substrate", other) for f in inv.sweeps if f.prop == prop
              and f.kind in ("asymmetry", "threshold", "velocity")} - {None}
    if len(values) != 1:
        return None
    v = values.pop()
    return f"G = {v:g} kPa" if prop == "surface_energy" else rf"$\gamma_s$ = {v:g} mN/m"


# --------------------------------------------------------------------------------------------
# Fig. velplots
# --------------------------------------------------------------------------------------------


def _velocity_panel(ax: Any, inv: fd.Inventory, prop: str, color, notes: list[str]) -> list[dict]:
    """Returns the fits drawn: [{mean, dissipation, b, b_err, C, n}]."""
    sym = SYMBOL[prop]
    ax.set_xlabel(f"gradient: max slope $2a/(\\pi L)$ ({SLOPE_LABEL[prop]})")
    ax.set_ylabel("droplet speed $v$ (µm/s)")
    full, files_f = fd.velocity_series(inv, prop, "full")
    paper, files_p = fd.velocity_series(inv, prop, "paper")
    moving = lambda s: s.ok & np.isfinite(s.y) & (s.y > 0)  # noqa: E731
    full = [s for s in full if moving(s).any()]
    paper = [s for s in paper if moving(s).any()]
    if not full and not paper:
        why = _why_missing(files_f + files_p, f"{fd.PROPERTY_LABEL[prop]} velocity")
        _not_available(ax, why)
        notes.append(f"velplots {prop}: {fd.NOT_AVAILABLE}: {why}")
        return []
    fits: list[dict] = []
    labels: dict[float, list[str]] = {}
    handles: dict[float, Any] = {}
    for series, conv, ls, mfc in ((full, "full", "-", None), (paper, "paper", "--", "white")):
        for s in series:
            m = moving(s)
            c = color(s.mean)
            (line,) = ax.plot(s.x[m], s.y[m], ls, marker="o", color=c, mfc=mfc or c)
            handles.setdefault(s.mean, line)
            fit = power_law(s.x[m], s.y[m])
            if fit is not None:
                b, be, C = fit
                fits.append({"mean": s.mean, "dissipation": conv, "b": b, "b_err": be, "C": C,
                             "n": int(m.sum())})
                labels.setdefault(s.mean, []).append(pm(b, be))
            else:
                labels.setdefault(s.mean, []).append("n/a")
            pinned = s.status == "pinned"
            if (~m & ~pinned).any():
                notes.append(f"velplots {prop} ({conv}) at mean {s.mean:g}: {(~m & ~pinned).sum()} "
                             f"point(s) {', '.join(sorted(set(s.status[~m & ~pinned])))}")
    thr, _ = fd.threshold_series(inv, prop)
    means = sorted(set(handles))
    xs = [s.x[moving(s)] for s in full + paper]
    lo, hi = min(x.min() for x in xs), max(x.max() for x in xs)
    if thr is not None:
        for mean in means:
            k = np.flatnonzero(np.isclose(thr.x, mean) & thr.ok)
            if k.size:
                ax.axvline(thr.y[k[0]], ls=":", color=color(mean), lw=1.1)
                lo = min(lo, thr.y[k[0]])
    ax.set_xscale("log")
    ax.set_xlim(lo / 1.15, hi * 1.15)
    ax.set_yscale("log")
    conv_title = " | ".join(c for c, ser in (("full", full), ("paper", paper)) if ser)
    from matplotlib.lines import Line2D

    style = [Line2D([], [], color="0.3", ls="-", marker="o"),
             Line2D([], [], color="0.3", ls="--", marker="o", mfc="white"),
             Line2D([], [], color="0.3", ls=":")]
    style_labels = [r"full dissipation $\iint\tau:\dot\varepsilon$ (docs/model.md 9)",
                    "paper's [Psolid2] (half of it)", "threshold gradient (|Δθ| = 1.8°)"]
    # below the axes: never on the data
    ax.legend([handles[m] for m in means] + style,
              [f"{_mean_label(prop, m)}: b = {' | '.join(labels[m])}" for m in means] + style_labels,
              loc="upper center", bbox_to_anchor=(0.5, -0.18), ncol=1,
              title=f"fitted $v \\propto$ slope$^b$: b ({conv_title}); pinned points (v = 0) not shown",
              title_fontsize=6)
    return fits


def velplots(inv: fd.Inventory, out_dir: Path | None = None,
             formats: tuple[str, ...] = ("png", "pdf")) -> Figure:
    """The paper's Fig. "velplots": speed against the maximum slope, both gradients."""
    notes: list[str] = []
    with plt.rc_context(STYLE):
        fig, axes = plt.subplots(1, 2, figsize=(WIDTH_IN, 4.6), constrained_layout=True)
        fits = {}
        for col, prop in enumerate(("surface_energy", "shear_modulus")):
            fits[prop] = _velocity_panel(axes[col], inv, prop, _colors(inv, prop), notes)
            fixed = _fixed_label(inv, prop) or ""
            axes[col].set_title(f"({'ab'[col]}) {SHORT_LABEL[prop]} gradient"
                                + (f", {fixed}" if fixed else ""))
        paths = _save(fig, "velplots", out_dir, formats) if out_dir is not None else []
    result = Figure("velplots", fig, paths, notes)
    result.fits = fits  # type: ignore[attr-defined]
    return result


# --------------------------------------------------------------------------------------------
# ridge
# --------------------------------------------------------------------------------------------


def _tip(sc: fd.SceneData, side: int) -> tuple[float, float]:
    """Deformed position (x + u, w) of the contact line at reference x = side * R (um)."""
    r = sc.values["contact_half_width_um"]
    i = int(np.argmin(np.abs(sc.x_um - side * r)))
    return float(sc.x_um[i] + sc.u_um[i]), float(sc.w_um[i])


def _liquid(sc: fd.SceneData, side: int, length: float) -> tuple[list[float], list[float]]:
    """A short piece of the liquid surface leaving the contact line at its contact angle
    (measured from the far-field horizontal, docs/model.md 2): shows the angles and their asymmetry."""
    theta = math.radians(sc.values["theta_left_deg" if side < 0 else "theta_right_deg"])
    x0, y0 = _tip(sc, side)
    return [x0, x0 - side * length * math.cos(theta)], [y0, y0 + length * math.sin(theta)]


def _scene_label(sc: fd.SceneData) -> str:
    g = sc.scene.get("gradient", {})
    dth = sc.values.get("delta_theta_deg", math.nan)
    if sc.prop == "none":
        return f"uniform layer (Δθ = {abs(dth):.2f}°)"
    unit = fd.PROPERTY_UNIT[sc.prop]
    mean = float(sc.scene["substrate"][fd.MEAN_KEY[sc.prop]])
    a = float(g["amplitude"])
    return (f"{SHORT_LABEL[sc.prop]} gradient, a = {a:g} {unit} ({100 * abs(a) / mean:.0f} %), "
            f"Δθ = {dth:.2f}°")


def ridge(inv: fd.Inventory, out_dir: Path | None = None,
          formats: tuple[str, ...] = ("png", "pdf")) -> Figure:
    """Deformed free surface (x + u, w) near the droplet: uniform and graded layers."""
    notes: list[str] = []
    order = ("none", "surface_energy", "shear_modulus")
    scenes = sorted([s for s in inv.scenes if s.status == "ok"],
                    key=lambda s: order.index(s.prop) if s.prop in order else 9)
    styles = {"none": "0.15", "surface_energy": "C0", "shear_modulus": "C3"}
    with plt.rc_context(STYLE):
        fig = plt.figure(figsize=(WIDTH_IN, 4.8), constrained_layout=True)
        gs = fig.add_gridspec(2, 2, height_ratios=[1, 1.1])
        ax = fig.add_subplot(gs[0, :])
        zooms = [fig.add_subplot(gs[1, 0]), fig.add_subplot(gs[1, 1])]
        for a in (ax, *zooms):
            a.set_xlabel("deformed position $x + u$ (µm)")
            a.set_ylabel("surface height $w$ (µm)")
        if not scenes:
            for a in (ax, *zooms):
                _not_available(a, "no scene files (softdrop scene --out) among the inputs")
            notes.append(f"ridge: {fd.NOT_AVAILABLE}: no scene files")
        else:
            present = {s.prop for s in scenes}
            for prop in ("surface_energy", "shear_modulus"):
                if prop not in present:
                    notes.append(f"ridge: {fd.PROPERTY_LABEL[prop]} gradient {fd.NOT_AVAILABLE} "
                                 "(no scene file)")
            r_max = max(s.values["contact_half_width_um"] for s in scenes)
            tips = {sc.path: (_tip(sc, -1), _tip(sc, +1)) for sc in scenes}
            for sc in scenes:
                c = styles.get(sc.prop, "C2")
                xd = sc.x_um + sc.u_um
                m = np.abs(sc.x_um) < 3.2 * r_max
                ax.plot(xd[m], sc.w_um[m], "-", color=c, label=_scene_label(sc))
                for side, z in zip((-1, 1), zooms):
                    xt, yt = tips[sc.path][(side + 1) // 2]
                    ax.plot(*_liquid(sc, side, 0.2 * r_max), "--", color=c, lw=0.9)
                    ax.plot([xt], [yt], "v", color=c, ms=5, mec="k", mew=0.4)
                    win = np.abs(xd - xt) < 0.5 * r_max
                    z.plot(xd[win], sc.w_um[win], "-", color=c)
                    z.plot(*_liquid(sc, side, 0.2 * r_max), "--", color=c, lw=0.9)
                    z.plot([xt], [yt], "v", color=c, ms=6, mec="k", mew=0.4)
            if "shear_modulus" not in present:
                ax.plot([], [], color=styles["shear_modulus"],
                        label=f"stiffness gradient: {fd.NOT_AVAILABLE}")
            ax.plot([], [], "--", color="0.4", label="liquid surface at the contact angle")
            ax.plot([], [], "v", color="0.6", mec="k", mew=0.4, label="contact lines")
            ax.set_xlim(-2.6 * r_max, 2.6 * r_max)
            lo = min(np.min(sc.w_um[np.abs(sc.x_um) < 2.6 * r_max]) for sc in scenes)
            hi = max(max(t[1] for t in tips[sc.path]) for sc in scenes)
            ax.set_ylim(lo - 0.15 * (hi - lo), hi + 1.7 * (hi - lo))     # legend on top
            ax.legend(loc="upper right", fontsize=6, ncol=2)
            ax.set_title("(a) wetting ridge and contact angles (vertical scale exaggerated)")
            for side, z in zip((-1, 1), zooms):
                xs = [tips[sc.path][(side + 1) // 2][0] for sc in scenes]
                ys = [tips[sc.path][(side + 1) // 2][1] for sc in scenes]
                half = max(0.22 * r_max, 0.5 * (max(xs) - min(xs)) + 0.1 * r_max)
                z.set_xlim(0.5 * (max(xs) + min(xs)) - half, 0.5 * (max(xs) + min(xs)) + half)
                z.set_ylim(min(ys) - 1.2 * half, min(ys) + 0.8 * half)
                z.set_aspect("equal")
            zooms[0].set_title("(b) left contact line (equal axis scales)")
            zooms[1].set_title("(c) right contact line (equal axis scales)")
        paths = _save(fig, "ridge", out_dir, formats) if out_dir is not None else []
    return Figure("ridge", fig, paths, notes)


# --------------------------------------------------------------------------------------------
# work-precision
# --------------------------------------------------------------------------------------------


def _order(n: np.ndarray, err: np.ndarray) -> float | None:
    """Observed order p of err ~ N^-p (least squares in log-log), None if < 2 points."""
    ok = np.isfinite(n) & np.isfinite(err) & (n > 0) & (err > 0)
    if ok.sum() < 2 or np.unique(n[ok]).size < 2:
        return None
    return float(-np.polyfit(np.log(n[ok]), np.log(err[ok]), 1)[0])


MINIMISER = {"quasi-newton": "graded, our quasi-Newton minimiser",
             "nelder-mead": "graded, Nelder-Mead (the paper's fminsearch)"}


def _wp_curves(bench: fd.BenchData) -> dict[str, list[dict]]:
    """Curves per panel: 'angle' (deg) and 'velocity' (relative)."""
    curves: dict[str, list[dict]] = {"angle": [], "velocity": []}
    t = bench.tables
    if "static" in t:
        s = t["static"]
        curves["angle"].append({"label": r"uniform equilibrium, $\theta$", "time": s["time_s"],
                                "err": s["theta_err_deg"], "est": s.get("theta_est_deg"),
                                "n": s.get("grid_points"), "tol": s["tolerance"], "color": "C0"})
    if "graded" in t:
        g = t["graded"]
        what = np.asarray(g["what"], dtype=object)
        series = [("equilibrium", r"graded equilibrium (2 %), $\Delta\theta$", "C1", "o"),
                  ("surface energy full", r"surface energy 20 %, full model, $\Delta\theta$", "C1", "o"),
                  ("surface energy first order", r"surface energy 20 %, first order", "C1", "s"),
                  ("stiffness full", r"stiffness 50 %, full model (vs FE)", "C3", "o"),
                  ("stiffness first order", r"stiffness 50 %, first order (vs FE)", "C3", "s")]
        for name, label, color, marker in series:
            eq = what == name
            if not eq.any():
                continue
            # the first-order curves level off at the modelling error: no convergence order
            order_n = g["grid_points"][eq] if "grid_points" in g and "first" not in name else None
            curves["angle"].append({"label": label, "time": g["time_s"][eq],
                                    "err": g["dtheta_err_deg"][eq], "est": g["dtheta_est_deg"][eq],
                                    "n": order_n,
                                    "tol": g["tolerance"][eq], "color": color, "marker": marker})
        for name, marker in (("quasi-newton", "D"), ("nelder-mead", "X")):
            k = what == name
            if k.any():
                curves["angle"].append({"label": f"{MINIMISER[name]}, tolerance 1e-6",
                                        "time": g["time_s"][k], "err": g["dtheta_err_deg"][k],
                                        "est": None, "n": None, "tol": g["tolerance"][k],
                                        "color": "C2" if name == "nelder-mead" else "C1",
                                        "marker": marker, "single": True})
    if "velocity" in t:
        v = t["velocity"]
        curves["velocity"].append({"label": "droplet speed (5 %), $v$", "time": v["time_s"],
                                   "err": v["v_err_rel"], "est": v.get("v_est_rel"),
                                   "n": v.get("grid_points"), "tol": v["tolerance"], "color": "C4"})
    return curves


def work_precision(inv: fd.Inventory, out_dir: Path | None = None,
                   formats: tuple[str, ...] = ("png", "pdf")) -> Figure:
    """Time per solve against the achieved error (log-log), one curve per solver setting."""
    notes: list[str] = []
    with plt.rc_context(STYLE):
        fig, axes = plt.subplots(1, 2, figsize=(WIDTH_IN, 4.3), constrained_layout=True)
        ylab = "time per solve (s)"
        axes[0].set_xlabel("achieved error of the angle (deg)")
        axes[1].set_xlabel("achieved relative error of $v$")
        for a in axes:
            a.set_ylabel(ylab)
        if not inv.benches:
            for a in axes:
                _not_available(a, "no benchmark file (python -m softdrop_cli.bench --out FILE.h5)")
            notes.append(f"work_precision: {fd.NOT_AVAILABLE}: no benchmark file")
        else:
            bench = inv.benches[-1]
            curves = _wp_curves(bench)
            orders = {}
            for key, a in zip(("angle", "velocity"), axes):
                if not curves[key]:
                    _not_available(a, f"the benchmark file has no {key} table")
                    notes.append(f"work_precision {key}: {fd.NOT_AVAILABLE}")
                    continue
                for c in curves[key]:
                    err, time_s = np.asarray(c["err"], float), np.asarray(c["time"], float)
                    if c.get("single"):
                        a.plot(err, time_s, c.get("marker", "o"), color=c["color"], ms=6,
                               mec="k", mew=0.5, label=c["label"], ls="none")
                        continue
                    p = _order(np.asarray(c["n"], float), err) if c.get("n") is not None else None
                    orders[c["label"]] = p
                    lab = c["label"] + (f" (order p = {p:.1f})" if p is not None else "")
                    a.plot(err, time_s, c.get("marker", "o") + "-", color=c["color"], label=lab)
                    for e, tt, tol in zip(err, time_s, np.asarray(c["tol"], float)):
                        if np.isfinite(e) and e > 0:
                            a.annotate(f"{tol:.0e}", (e, tt), textcoords="offset points",
                                       xytext=(3, 3), fontsize=5, color=c["color"])
                    if c.get("est") is not None:
                        est = np.asarray(c["est"], float)
                        a.plot(est, time_s, c.get("marker", "o") + ":", color=c["color"],
                               mfc="white", lw=0.8, label="  its a-posteriori error estimate")
                a.set_xscale("log")
                a.set_yscale("log")
                # a range of less than a decade gets minor tick labels that overlap
                from matplotlib.ticker import NullFormatter
                a.xaxis.set_minor_formatter(NullFormatter())
                a.legend(loc="upper center", bbox_to_anchor=(0.5, -0.16), fontsize=6,
                         title="p: error ∝ N$^{-p}$ (N grid points); labels: tolerance",
                         title_fontsize=5.5)
            axes[0].set_title("(a) equilibrium angles (first order: its estimate leaves out "
                              "the modelling error)", fontsize=7)
            axes[1].set_title("(b) droplet speed (t$_v$ = 0.03 s, n = 2/3)")
            fig.work_orders = orders  # type: ignore[attr-defined]
        paths = _save(fig, "work_precision", out_dir, formats) if out_dir is not None else []
    return Figure("work_precision", fig, paths, notes)


FIGURES: dict[str, Callable[..., Figure]] = {
    "dalpha": dalpha, "velplots": velplots, "ridge": ridge, "work_precision": work_precision,
}


def render_all(inv: fd.Inventory, out_dir: Path, names: list[str] | None = None,
               formats: tuple[str, ...] = ("png", "pdf"), energy: str = "paper") -> list[Figure]:
    """Every figure (or those named) into ``out_dir``; figures are closed after saving.

    ``energy``: the functional whose sweeps are drawn (model.energy; default the paper's);
    another functional's figures carry its name and are written as NAME_<functional>.*"""
    out = []
    inv = inv.for_energy(energy)
    _ENERGY["name"] = energy
    try:
        for name in names or list(FIGURES):
            result = FIGURES[name](inv, Path(out_dir), formats)
            plt.close(result.fig)
            out.append(result)
    finally:
        _ENERGY["name"] = "paper"
    return out
