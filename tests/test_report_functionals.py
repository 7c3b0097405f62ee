"""The report and the figures under each functional (docs/model.md 7.1): files of one
functional never enter another's series or claims; the section "the paper's functional vs the
deformed-arc free energy" reproduces the files' numbers; a functional without any equilibrium
gets "premise fails"; the direction check can fail.  Files are written by the sweep file's own
writer (fake numbers: the oracle is the input)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from softdrop_cli import figdata, report
from softdrop_cli.report_functionals import PREMISE, mirror_rows, render_section, uniform_rows

from test_figures import SCENE, runner, write_fake
from softdrop_cli import cli

MODEL = '[model]\nenergy = "{e}"\n'


def text(kind, e, G="1.0", gs="40.0", gradient="", extra=""):
    body = SCENE.format(G=G, gs=gs, gradient=gradient, diss="full", tol="1e-4")
    return f'[sweep]\nkind = "{kind}"\nname = "t-{kind}-{e}"\n' + body + MODEL.format(e=e) + extra


THR = '[gradient]\nproperty = "surface_energy"\nrelative_variation = 0.1\n'
MIRROR = '[gradient]\nproperty = "surface_energy"\nrelative_variation = [-0.1, 0.1]\n'


def _thr(scale):
    def values(p):
        gs = float(p["scene"]["substrate"]["surface_energy_mN_m"])
        rv = scale * 0.01 * gs / 40.0
        return {"threshold_amplitude_mN_m": rv * gs, "threshold_relative_variation": rv,
                "threshold_max_slope_mN_m_per_um": 2 * rv * gs / (np.pi * 50),
                "delta_theta_at_threshold_deg": 1.8, "n_solves": 4.0}, "ok", ""
    return values


def _mirror(force, dth, v, direction_sign=1):
    def values(p):
        s = np.sign(float(p["scene"]["gradient"]["amplitude"]))
        return {"velocity_um_s": v, "delta_theta_deg": s * dth, "driving_force_N_m": s * force,
                "direction": direction_sign * s * np.sign(force), "energy_release_rate_W_m": 1e-12,
                "dissipation_W_m": 1e-12}, "ok", ""
    return values


def _uniform(theta, status="ok"):
    def values(p):
        g = float(p["scene"]["substrate"]["shear_modulus_kPa"])
        return {"theta_left_deg": theta + 1 / g, "theta_right_deg": theta + 1 / g,
                "delta_theta_deg": 0.0, "contact_half_width_um": 30.0, "pressure_Pa": 1.0,
                "energy_total_J_m": 7e-6, "energy_elastic_J_m": 1e-7 / g,
                "work_of_loads_J_m": 6e-7 / g, "free_energy_model_error_relative": -0.03 / g,
                "ridge_height_left_um": 1.0, "ridge_height_right_um": 1.0, "n_evaluations": 1.0}, status, ""
    return values


@pytest.fixture
def files(tmp_path) -> dict[str, Path]:
    d = tmp_path
    return {
        "thr_paper": write_fake(d / "thr_p.h5", text("threshold", "paper", gs="[20.0, 40.0]", gradient=THR), _thr(1.0)),
        "thr_arc": write_fake(d / "thr_a.h5", text("threshold", "deformed_arc", gs="[20.0, 40.0]", gradient=THR), _thr(1.5)),
        "mir_paper": write_fake(d / "m_p.h5", text("velocity", "paper", gradient=MIRROR), _mirror(2.2e-4, 9.6, 0.044)),
        "mir_arc": write_fake(d / "m_a.h5", text("velocity", "deformed_arc", gradient=MIRROR), _mirror(-4.8e-4, 6.1, 0.14)),
        "uni_paper": write_fake(d / "u_p.h5", text("scene", "paper", G="[1.0, 10.0]"), _uniform(96.0)),
        "uni_arc": write_fake(d / "u_a.h5", text("scene", "deformed_arc", G="[1.0, 10.0]"), _uniform(93.0)),
        "uni_fe": write_fake(d / "u_f.h5", text("scene", "free_energy", G="[1.0, 10.0]"), _uniform(94.0, "unstable")),
    }


def inv_of(paths):
    inv = figdata.load([str(p) for p in paths])
    assert not inv.problems
    return inv


def test_files_of_another_functional_never_enter_the_papers_series_or_claims(files):
    paper_only = inv_of([files["thr_paper"]])
    both = inv_of([files["thr_paper"], files["thr_arc"], files["mir_arc"]])
    s1, s2 = (figdata.threshold_series(i, "surface_energy")[0] for i in (paper_only, both))
    assert np.array_equal(s1.y, s2.y) and s1.sources == s2.sources
    arc = figdata.threshold_series(both.for_energy("deformed_arc"), "surface_energy")[0]
    assert arc.extra["relative_variation"] == pytest.approx(1.5 * s1.extra["relative_variation"])
    assert [c.ours for c in report.claims(paper_only)] == [c.ours for c in report.claims(both)]
    # a signed mirror pair is not a curve of the paper's figures
    assert figdata.velocity_series(both.for_energy("deformed_arc"), "surface_energy", "full")[0] == []


def test_section_reproduces_the_files_and_judges_each_functional(files):
    inv = inv_of(list(files.values()))
    rows = {(r["energy"]): r for r in mirror_rows(inv)}
    assert rows["paper"]["force"] == pytest.approx(2.2e-4) and rows["deformed_arc"]["force"] == pytest.approx(-4.8e-4)
    assert rows["deformed_arc"]["mirror_dtheta"] == 0.0 and rows["deformed_arc"]["mirror_force"] == 0.0
    uni = uniform_rows(inv)
    assert [r["G"] for r in uni] == [1.0, 10.0]
    assert uni[0]["W_over_Eel"] == pytest.approx(6.0) and uni[1]["model_error"] == pytest.approx(-0.003)
    assert uni[0]["free_energy"][2] == "unstable"
    md = "\n".join(render_section(inv))
    line = next(ln for ln in md.splitlines() if "deformed arc |" in ln and "surface energy +10 %" in ln)
    assert "lower γs" in line and "higher γs" not in line
    line = next(ln for ln in md.splitlines() if "| paper |" in ln and "surface energy +10 %" in ln)
    assert line.count("higher γs") == 2                       # the force and the motion
    assert "every moving point (2 of 2): **yes**" in md
    claims = next(ln for ln in md.splitlines() if ln.startswith("| claim |"))
    assert claims.index("paper") < claims.index("deformed arc") < claims.index("free energy")
    more = next(ln for ln in md.splitlines() if "smaller relative variation" in ln)
    assert more.count(f"**{PREMISE}**") == 1                # the free energy only: no equilibrium
    assert "1.5 % at γs = 40" in more and "1 % at γs = 40" in more   # each its own threshold


def test_the_direction_check_can_fail(files, tmp_path):
    bad = write_fake(tmp_path / "bad.h5", text("velocity", "deformed_arc", gradient=MIRROR),
                     _mirror(-4.8e-4, 6.1, 0.14, direction_sign=-1))
    md = "\n".join(render_section(inv_of([files["mir_paper"], bad])))
    assert "**NO**" in md


def test_figures_energy_option(files, tmp_path):
    res = runner.invoke(cli.app, ["figures", str(files["thr_arc"]), "--energy", "deformed",
                                  "--out", str(tmp_path / "f")])
    assert res.exit_code == 2 and "--energy deformed" in res.output
    assert "paper, free_energy, deformed_arc" in res.output
    res = runner.invoke(cli.app, ["figures", str(files["thr_arc"]), "--energy", "deformed_arc",
                                  "--only", "dalpha", "--formats", "png", "--out", str(tmp_path / "f")])
    assert res.exit_code == 0, res.output
    assert sorted(p.name for p in (tmp_path / "f").iterdir()) == ["dalpha_deformed_arc.png"]
