"""The report's section "the paper's functional vs the deformed-arc free energy" (docs/model.md 7.1).

Reads sweep files only (no physics), each under the functional it was computed with
(``SweepData.energy_functional``, ``[model] energy`` or ``softdrop sweep --energy``):

* uniform-layer scene sweeps over the shear modulus (``configs/fig_functionals_uniform.toml``
  under each functional): the equilibrium angle, ``W/E_el``, and the free energy's modelling
  error (F - deformed arc)/W at its own stationary state;
* velocity sweeps with a mirror pair of amplitudes +-a (``fig_functionals_*.toml``): Delta theta,
  the driving force -dE/dX, its direction, the speed and the direction of motion, and the
  mirror symmetry Delta theta(-a) = -Delta theta(a), F(-a) = -F(a) as a computed check;
* the threshold series of each functional (``fd.threshold_series`` under it);
* the paper's claims judged under each functional (``report.claims`` on the inventory under
  that functional), with "premise fails" where the functional has no equilibrium at all.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from softdrop_cli import figdata as fd
from softdrop_cli.physics.params import ENERGY_FUNCTIONALS

__all__ = ["PREMISE", "NAMES", "claims_by_functional", "uniform_rows", "mirror_rows",
           "threshold_rows", "no_equilibrium", "render_section"]

PREMISE = "premise fails"
NAMES = {"paper": "the paper's functional E_total", "deformed_arc": "deformed arc",
         "free_energy": "free energy F = E_total − W"}
SHORT = {"paper": "paper", "deformed_arc": "deformed arc", "free_energy": "free energy F"}
#: statuses that are a state of the functional (a resting or moving droplet, or a search result)
HAS_STATE = ("ok", "moving", "pinned", "no_root", "no_threshold_in_range")
ORDER = ("paper", "deformed_arc", "free_energy")      # the columns: F last (it has no minimum)
TOWARD = {"surface_energy": ("higher γs", "lower γs"), "shear_modulus": ("stiffer side", "softer side")}


def _g(x, digits: int = 4) -> str:
    return "n/a" if x is None or not math.isfinite(x) else f"{x:.{digits}g}"


def _e(x) -> str:
    return "n/a" if x is None or not math.isfinite(x) else f"{x:.1e}"


def no_equilibrium(inv: fd.Inventory, energy: str) -> str | None:
    """Why ``energy`` has no equilibrium to judge a claim on, from its sweeps: every computed
    point of every sweep under it is "unstable" (the functional has no minimum in Delta theta);
    None if any point has a state, or there are no such sweeps."""
    files = [f for f in inv.sweeps if f.energy_functional == energy]
    status = np.concatenate([f.status.ravel() for f in files]) if files else np.array([])
    done = status[status != "pending"]
    if not done.size or not np.all(done == "unstable"):
        return None
    return (f"no equilibrium: all {done.size} computed points of its {len(files)} sweep(s) are "
            "unstable (the resting droplet is a saddle of the functional on every layer; "
            "docs/model.md 7.1), so there is no Δθ, threshold or speed to judge")


def claims_by_functional(inv: fd.Inventory) -> dict[str, list]:
    """``report.claims`` under each functional present (the paper's always): a functional
    without any equilibrium gets "premise fails" on every claim that needs one."""
    from softdrop_cli.report import claims

    out = {}
    for energy in ["paper"] + [e for e in ORDER if e != "paper" and e in inv.functionals()]:
        rows = claims(inv.for_energy(energy))
        why = no_equilibrium(inv, energy) if energy != "paper" else None
        if why:
            rows = [r if r.key == "threshold" else replace(r, ours=why, error="-", verdict=PREMISE)
                    for r in rows]
        out[energy] = rows
    return out


def _uniform_files(inv: fd.Inventory, energy: str) -> list[fd.SweepData]:
    return [f for f in inv.of("scene", energy=energy)
            if f.prop == "none" and f.axes == [fd.MEAN_KEY["shear_modulus"]]]


def uniform_rows(inv: fd.Inventory) -> list[dict]:
    """Per shear modulus: each functional's angle (and status), W/E_el at the paper's state,
    and (F - deformed arc)/W at the free energy's state."""
    table: dict[float, dict] = {}
    for energy in ENERGY_FUNCTIONALS:
        for f in _uniform_files(inv, energy):
            g = f.coords[fd.MEAN_KEY["shear_modulus"]]
            for i, gv in enumerate(g):
                row = table.setdefault(round(float(gv), 12), {"G": float(gv)})
                row[energy] = (float(f.data["theta_left_deg"][i]),
                               float(f.data.get("theta_left_deg_error", np.full(g.shape, np.nan))[i]),
                               str(f.status[i]))
                if energy == "paper":
                    row["W_over_Eel"] = float(f.data["work_of_loads_J_m"][i]
                                              / f.data["energy_elastic_J_m"][i])
                    row["W_over_Etotal"] = float(f.data["work_of_loads_J_m"][i]
                                                 / f.data["energy_total_J_m"][i])
                if energy == "free_energy" and "free_energy_model_error_relative" in f.data:
                    row["model_error"] = float(f.data["free_energy_model_error_relative"][i])
                    row["model_error_err"] = float(f.data.get(
                        "free_energy_model_error_relative_error", np.full(g.shape, np.nan))[i])
    return [table[k] for k in sorted(table)]


def mirror_rows(inv: fd.Inventory) -> list[dict]:
    """One row per functional and mirror pair +-a of a velocity sweep: the values at +a, the
    direction of the force and of motion, and |Delta theta(a) + Delta theta(-a)|,
    |F(a) + F(-a)| / |F(a)| (zero by the mirror symmetry x -> -x)."""
    rows = []
    for energy in ORDER:
        for f in inv.of("velocity", energy=energy):
            if f.prop not in TOWARD or len(f.axes) != 1 or f.axes[0] not in fd.AMPLITUDE_AXES:
                continue
            amp = f.amplitude().ravel()
            for i in np.flatnonzero(amp > 0):
                j = np.flatnonzero(np.isclose(amp, -amp[i], rtol=1e-9))
                if not j.size:
                    continue
                j = int(j[0])
                d = {k: f.data.get(k, np.full(f.shape, np.nan)).ravel()
                     for k in ("delta_theta_deg", "delta_theta_deg_error", "driving_force_N_m",
                               "driving_force_N_m_error", "velocity_um_s", "velocity_um_s_error",
                               "direction")}
                force = d["driving_force_N_m"][i]
                rows.append({
                    "energy": energy, "prop": f.prop, "mean": float(f.mean().ravel()[i]),
                    "rv": float(amp[i] / f.mean().ravel()[i]), "status": str(f.status.ravel()[i]),
                    "message": str(f.message.ravel()[i]),
                    "dtheta": d["delta_theta_deg"][i], "dtheta_err": d["delta_theta_deg_error"][i],
                    "force": force, "force_err": d["driving_force_N_m_error"][i],
                    "v": d["velocity_um_s"][i], "v_err": d["velocity_um_s_error"][i],
                    "direction": d["direction"][i],
                    "mirror_dtheta": abs(d["delta_theta_deg"][i] + d["delta_theta_deg"][j]),
                    "mirror_force": (abs(force + d["driving_force_N_m"][j]) / abs(force)
                                     if force else math.nan),
                    "path": f.path})
    return rows


def threshold_rows(inv: fd.Inventory) -> list[dict]:
    """Per graded property and mean present under the paper's functional and another: each
    functional's threshold |a|/mean, the signed Delta theta there, the status."""
    rows = []
    for prop in TOWARD:
        per = {e: fd.threshold_series(inv.for_energy(e), prop)[0] for e in ORDER}
        others = [e for e in ORDER if e != "paper" and per[e] is not None]
        if not others:
            continue
        means = sorted({float(x) for e in others for x in per[e].x})
        for m in means:
            row = {"prop": prop, "mean": m}
            for e, s in per.items():
                if s is None:
                    continue
                k = np.flatnonzero(np.isclose(s.x, m))
                if k.size:
                    k = int(k[0])
                    row[e] = (s.extra["relative_variation"][k], s.extra["relative_variation_error"][k],
                              s.extra["delta_theta"][k], str(s.status[k]))
            rows.append(row)
    return rows


def _cell(text) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


def _angle(v) -> str:
    if v is None:
        return "-"
    theta, err, status = v
    txt = f"{theta:.3f}" if math.isfinite(theta) else "n/a"
    if math.isfinite(err):
        txt += f" ± {err:.0e}"
    return txt + ("" if status == "ok" else f" ({status})")


def render_section(inv: fd.Inventory) -> list[str]:
    """The Markdown lines of the section (empty when no sweep of another functional exists)."""
    if not [e for e in inv.functionals() if e != "paper"]:
        return []
    lines = ["## The paper's functional vs the deformed-arc free energy (docs/model.md 7.1)", "",
             "The paper minimises E_total [Edef], whose liquid arc sits on a flat base, so the work "
             "W of the droplet's loads on the layer never enters.  The deformed arc (E_el + E_solid "
             "+ γ L_def, the liquid arc exactly on the deformed surface) counts it; the free energy "
             "F = E_total − W is that to first order in the displacement.  Each number below comes "
             "from a sweep computed under the functional named (`[model] energy` or `softdrop sweep "
             "--energy`).", ""]
    uni = uniform_rows(inv)
    if uni:
        lines += ["### Uniform layer: the equilibrium angle θ_eq [°]", "",
                  "| Ḡ [kPa] | paper | deformed arc | free energy F (stationary state) | "
                  "W/E_el (paper's state) | W/E_total | (F − deformed arc)/W at F's state |",
                  "|---|---|---|---|---|---|---|"]
        for r in uni:
            me = r.get("model_error", math.nan)
            me_txt = _g(me, 2) + (f" ± {_e(r.get('model_error_err'))}"
                                  if math.isfinite(r.get("model_error_err", math.nan)) else "")
            lines.append(f"| {r['G']:g} | {_angle(r.get('paper'))} | {_angle(r.get('deformed_arc'))} "
                         f"| {_angle(r.get('free_energy'))} | {_g(r.get('W_over_Eel', math.nan), 3)} "
                         f"| {_g(r.get('W_over_Etotal', math.nan), 2)} | {me_txt} |")
        lines += ["", "F's symmetric stationary state is a saddle (status unstable: it curves down "
                  "along the asymmetry), so its angle is not an equilibrium.  (F − deformed arc)/W is "
                  "the free energy's modelling error (`free_energy_model_error_relative`): what its "
                  "linear liquid term −W misses of the exact deformed arc.  It matters where W is "
                  "not small against E_total (soft layers); on stiff layers the functionals agree.", ""]
    mir = mirror_rows(inv)
    if mir:
        lines += ["### Gradients: asymmetry, driving force and motion (+a; the mirror image −a as a check)",
                  "", "| gradient | functional | status | Δθ [°] | driving force −dE/dX [N/m] | "
                  "force toward | speed [µm/s] | motion toward | mirror: \\|Δθ(a)+Δθ(−a)\\| [°], "
                  "\\|F(a)+F(−a)\\|/\\|F\\| |", "|---|---|---|---|---|---|---|---|---|"]
        for r in sorted(mir, key=lambda r: (r["prop"], r["mean"], r["rv"], ORDER.index(r["energy"]))):
            unit = fd.PROPERTY_UNIT[r["prop"]]
            up, down = TOWARD[r["prop"]]
            where = f"{fd.PROPERTY_LABEL[r['prop']]} +{100 * r['rv']:.3g} % of {r['mean']:g} {unit}"
            has = math.isfinite(r["dtheta"])
            toward = (up if r["force"] > 0 else down) if math.isfinite(r["force"]) else "-"
            moving = r["status"] in ("ok", "moving")     # a sweep's "ok" is the solver's moving
            motion = ((up if r["direction"] > 0 else down) if moving else
                      "none (pinned)" if r["status"] == "pinned" else "-")
            lines.append(
                f"| {_cell(where)} | {SHORT[r['energy']]} | {r['status']} | "
                + (f"{r['dtheta']:.4f} ± {_e(r['dtheta_err'])}" if has else "n/a") + " | "
                + (f"{r['force']:+.3e} ± {_e(r['force_err'])}" if math.isfinite(r["force"]) else "n/a")
                + f" | {toward} | "
                + (f"{r['v']:.4g} ± {_e(r['v_err'])}" if moving else "0" if r["status"] == "pinned" else "-")
                + f" | {motion} | "
                + (f"{_e(r['mirror_dtheta'])}, {_e(r['mirror_force'])}" if has else "-") + " |")
        consistent = [r for r in mir if r["status"] in ("ok", "moving")]
        agree = all(int(r["direction"]) == int(math.copysign(1, r["force"])) for r in consistent)
        lines += ["", f"Direction of motion = sign of the driving force at every moving point "
                  f"({len(consistent)} of {len(mir)}): **{'yes' if agree else 'NO'}** (the speed "
                  "solver takes the direction from the release rate; the motion threshold is on "
                  "|Δθ|, which under the deformed arc keeps the paper's sign while the force "
                  "reverses).", ""]
    thr = threshold_rows(inv)
    if thr:
        present = [e for e in ORDER if any(e in r for r in thr)]
        lines += ["### Threshold |a|/mean reaching |Δθ| = 1.8° (signed Δθ there)", "",
                  "| gradient | mean | " + " | ".join(SHORT[e] for e in present) + " |",
                  "|---|---|" + "---|" * len(present)]
        for r in thr:
            cells = []
            for e in present:
                v = r.get(e)
                if v is None:
                    cells.append("-")
                elif v[3] == "ok":
                    cells.append(f"{100 * v[0]:.4g} % ± {_e(100 * v[1])} (Δθ {v[2]:+.3g}°)")
                else:
                    cells.append(v[3])
            lines.append(f"| {fd.PROPERTY_LABEL[r['prop']]} | {r['mean']:g} {fd.PROPERTY_UNIT[r['prop']]} | "
                         + " | ".join(cells) + " |")
        lines.append("")
    by = claims_by_functional(inv)
    order = list(by)
    lines += ["### The paper's claims under each functional", "",
              "The rules are those of the claims table above, applied to each functional's sweeps; "
              f"\"{fd.NOT_AVAILABLE}\" = not computed under that functional, \"{PREMISE}\" = the "
              "functional has no equilibrium, so the claim has nothing to be judged on.", "",
              "| claim | " + " | ".join(NAMES[e] for e in order) + " |",
              "|---|" + "---|" * len(order)]
    for k, c in enumerate(by["paper"]):
        cells = []
        for e in order:
            r = by[e][k]
            cells.append(f"**{r.verdict}**: {_cell(r.ours)}")
        lines.append(f"| {_cell(c.claim)} | " + " | ".join(cells) + " |")
    lines.append("")
    return lines
