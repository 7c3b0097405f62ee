"""Figures and the reproduction report from small HDF5 fixtures.

Surface-energy files come from tiny real sweeps (numerics.tolerance 1e-4) and real
``softdrop scene --out`` files; stiffness files are written with the sweep file's own writer
(real stiffness sweeps take minutes), once with every graded point failed (the path of a solver
that fails or is not available, as the stiffness one once was) and once with made-up numbers,
so that both paths (not available / available) are tested.
"""

from __future__ import annotations

import math
from pathlib import Path

import h5py
import numpy as np
import pytest
from typer.testing import CliRunner

from softdrop_cli import bench, cli, figdata, figures, report
from softdrop_cli.sweep.grid import parse_grid
from softdrop_cli.sweep.kinds import KINDS
from softdrop_cli.sweep.runner import run_sweep
from softdrop_cli.io.sweep_file import ResultTable, write_sweep_file

runner = CliRunner()

SCENE = """
[substrate]
thickness_um = 50.0
shear_modulus_kPa = {G}
surface_energy_mN_m = {gs}

[droplet]
area_um2 = 1884.955592153876
surface_tension_mN_m = 64.0
{gradient}
[motion]
dissipation = "{diss}"

[numerics]
tolerance = {tol}
"""


def grid_text(kind: str, G="1.0", gs="[20.0, 40.0]", gradient="", diss="full", tol="1e-4") -> str:
    return (f'[sweep]\nkind = "{kind}"\nname = "t-{kind}"\n'
            + SCENE.format(G=G, gs=gs, gradient=gradient, diss=diss, tol=tol))


SE_RV = '[gradient]\nproperty = "surface_energy"\nrelative_variation = [0.0, 0.01, 0.03]\n'
SE_THR = '[gradient]\nproperty = "surface_energy"\nrelative_variation = 0.1\n'
SE_AMP = '[gradient]\nproperty = "surface_energy"\namplitude = [1.0, 2.0, 4.0]\n'
ST_RV = '[gradient]\nproperty = "shear_modulus"\nrelative_variation = [0.0, 0.3, 0.6]\n'
ST_THR = '[gradient]\nproperty = "shear_modulus"\nrelative_variation = 0.1\n'
ST_VEL = '[gradient]\nproperty = "shear_modulus"\nrelative_variation = [0.5, 0.7, 0.9]\n'
META = {"started_utc": "", "finished_utc": "", "workers": 0, "backend": "test", "scheduler": "",
        "fft_backend": "", "fft_effort": "", "fft_threads": ""}
NOT_YET = "stiffness (shear_modulus) gradients are not available yet"


def write_fake(path: Path, text: str, values) -> Path:
    """A sweep file written by the store's own writer; values(point) -> (fields, status, msg)."""
    grid = parse_grid(text, path.with_suffix(".toml").name)
    kind = KINDS[grid.kind]
    table = ResultTable(kind, grid.size)
    for i in range(grid.size):
        point = grid.point(i)
        fields, status, message = values(point)
        table.put(i, {"values": fields, "error_estimate": {k: 1e-6 * abs(v) for k, v in fields.items()},
                      "status": status, "message": message, "wall_time_s": 0.0})
    write_sweep_file(path, grid=grid, table=table, meta=META)
    return path


def _mean_amp(point):
    sub, g = point["scene"]["substrate"], point["scene"]["gradient"]
    return float(sub["shear_modulus_kPa"]), float(g["amplitude"])


def fake_stiffness_ok(d: Path) -> list[Path]:
    """Made-up but plausible stiffness results: thresholds only for G <= 1 kPa, b = 1.51."""
    slope = lambda a: 2 * a / (math.pi * 50.0)  # noqa: E731

    def asym(p):
        G, a = _mean_amp(p)
        return {"delta_theta_deg": 4.0 * (a / G) / G**1.5, "theta_left_deg": 95.0,
                "theta_right_deg": 95.0}, "ok", ""

    def thr(p):
        G = float(p["scene"]["substrate"]["shear_modulus_kPa"])
        rv = 0.45 * G**1.5
        if rv >= 1:
            return {}, "no_threshold_in_range", "not reached"
        return {"threshold_amplitude_kPa": rv * G, "threshold_relative_variation": rv,
                "threshold_max_slope_kPa_per_um": slope(rv * G),
                "delta_theta_at_threshold_deg": 1.8, "n_solves": 5.0}, "ok", ""

    def vel(p):
        G, a = _mean_amp(p)
        return {"velocity_um_s": (5.0 / G) * slope(a) ** 1.51, "delta_theta_deg": 5.0,
                "energy_release_rate_W_m": 1e-12, "dissipation_W_m": 1e-12}, "ok", ""

    return [write_fake(d / "st_asym.h5", grid_text("asymmetry", G="[0.5, 1.0, 2.0]", gs="40.0",
                                                   gradient=ST_RV), asym),
            write_fake(d / "st_thr.h5", grid_text("threshold", G="[0.5, 1.0, 2.0]", gs="40.0",
                                                  gradient=ST_THR), thr),
            write_fake(d / "st_vel.h5", grid_text("velocity", G="[0.5, 1.0]", gs="40.0",
                                                  gradient=ST_VEL), vel)]


def fake_stiffness_failed(d: Path) -> list[Path]:
    """Every graded stiffness point failed (as when its solver was not available; a = 0 is ok)."""
    def asym(p):
        _, a = _mean_amp(p)
        if a == 0:
            return {"delta_theta_deg": 0.0, "theta_left_deg": 96.4, "theta_right_deg": 96.4}, "ok", ""
        return {}, "failed", NOT_YET

    def fail(p):
        return {}, "failed", f"equilibrium at a = 10 failed: {NOT_YET}"

    return [write_fake(d / "st_asym.h5", grid_text("asymmetry", G="[0.5, 1.0]", gs="40.0",
                                                   gradient=ST_RV), asym),
            write_fake(d / "st_thr.h5", grid_text("threshold", G="[0.5, 1.0]", gs="40.0",
                                                  gradient=ST_THR), fail),
            write_fake(d / "st_vel.h5", grid_text("velocity", G="[0.5, 1.0]", gs="40.0",
                                                  gradient=ST_VEL), fail)]


def fake_bench(path: Path) -> Path:
    tols = [1e-4, 1e-5, 1e-6]
    static = [{"tolerance": t, "grid_points": int(1000 / t ** (1 / 3) / 50), "evaluations": 45,
               "time_s": 0.05 * (1e-4 / t) ** 0.4, "time x": 1.0, "theta_err_deg": 4 * t,
               "theta_est_deg": 5 * t, "E_err_J_m": 1e-11, "E_est_J_m": 2e-11} for t in tols]
    graded = [{"what": "equilibrium", "tolerance": t, "grid_points": int(1000 / t ** (1 / 3) / 50),
               "time_s": 0.1 * (1e-4 / t) ** 0.4, "evaluations": 45, "dtheta_err_deg": 3 * t,
               "dtheta_est_deg": 4 * t, "time x": ""} for t in tols]
    graded += [{"what": "threshold", "tolerance": 1e-5, "grid_points": "", "time_s": 0.5,
                "evaluations": 4, "dtheta_err_deg": "", "dtheta_est_deg": 2e-5, "time x": ""},
               {"what": "nelder-mead", "tolerance": 1e-6, "grid_points": 12288, "time_s": 0.9,
                "evaluations": 110, "dtheta_err_deg": 5e-9, "dtheta_est_deg": "", "time x": 2.6}]
    velocity = [{"tolerance": t, "grid_points": int(1000 / t ** (1 / 3) / 50), "time_s": 0.3 * (1e-4 / t) ** 0.3,
                 "time x": 1.0, "evaluations": 43, "v_um_s": 0.0156, "v_err_rel": 3 * t,
                 "v_est_rel": 3.5 * t} for t in tols]
    bench.write_tables(str(path), {"static": (static, "Work-precision of the static solver", 1.0),
                                   "graded": (graded, "Graded equilibrium", 1.0),
                                   "velocity": (velocity, "Velocity solve", 1.0)})
    return path


@pytest.fixture(scope="module")
def real_files(tmp_path_factory) -> dict[str, Path]:
    """Tiny real surface-energy sweeps and scene files (loose tolerance)."""
    d = tmp_path_factory.mktemp("real")
    files = {}
    for key, text in {
        "asym": grid_text("asymmetry", gradient=SE_RV),
        "thr": grid_text("threshold", gradient=SE_THR),
        "vel": grid_text("velocity", gradient=SE_AMP),
        "vel_paper": grid_text("velocity", gs="[40.0]", gradient=SE_AMP, diss="paper"),
    }.items():
        grid = parse_grid(text.replace(f'name = "t-', f'name = "t-{key}-'), f"{key}.toml")
        files[key] = d / f"{key}.h5"
        assert run_sweep(grid, files[key], workers=2).exit_code == 0
    for key, gradient in {"uniform": "", "graded": '[gradient]\nproperty = "surface_energy"\n'
                                                   "amplitude = 4.0\n"}.items():
        scene = d / f"{key}.toml"
        scene.write_text(SCENE.format(G="1.0", gs="40.0", gradient=gradient, diss="full", tol="1e-4"))
        files[key] = d / f"ridge_{key}.h5"
        res = runner.invoke(cli.app, ["scene", str(scene), "--out", str(files[key])])
        assert res.exit_code == 0, res.output
    files["bench"] = fake_bench(d / "bench.h5")
    return files


def inventory(paths) -> figdata.Inventory:
    inv = figdata.load([str(p) for p in paths])
    assert not inv.problems
    return inv


def panel_lines(ax, prefix="$"):
    return [ln for ln in ax.get_lines() if str(ln.get_label()).startswith(prefix)]


def texts(fig) -> str:
    return " ".join(t.get_text() for ax in fig.axes for t in ax.texts)


# --------------------------------------------------------------------------------------------


def test_dalpha_plots_the_files_data_and_says_not_available(real_files, tmp_path):
    failed = fake_stiffness_failed(tmp_path)
    inv = inventory([real_files["asym"], real_files["thr"], *failed])
    res = figures.dalpha(inv, tmp_path / "fig")
    assert [p.name for p in res.paths] == ["dalpha.png", "dalpha.pdf"]
    assert all(p.stat().st_size > 1000 for p in res.paths)
    a, b, c, d = res.fig.axes[:4]
    assert "(%)" in a.get_xlabel() and "(deg)" in a.get_ylabel()
    assert "per µm" in c.get_ylabel() and "2a/(\\pi L)" in c.get_ylabel() and "(mN/m)" in c.get_xlabel()
    assert "(kPa)" in d.get_xlabel()
    # panel a: the plotted lines are the file's data, one per mean
    with h5py.File(real_files["asym"], "r") as h5:
        rv = h5["asymmetry/relative_variation"][()]
        dth = h5["asymmetry/delta_theta_deg"][()]
        means = h5["asymmetry/surface_energy_mN_m"][()]
    lines = panel_lines(a)
    assert len(lines) == len(means)
    for k, line in enumerate(lines):
        np.testing.assert_allclose(line.get_xdata(), 100 * rv)
        np.testing.assert_allclose(line.get_ydata(), dth[k])
    assert any(ln.get_linestyle() == "--" and np.allclose(ln.get_ydata(), 1.8) for ln in a.get_lines())
    # panel c: the threshold max slope of the file
    with h5py.File(real_files["thr"], "r") as h5:
        slope = h5["threshold/threshold_max_slope_mN_m_per_um"][()]
    xy = c.get_lines()[0].get_xydata()
    np.testing.assert_allclose(xy[:, 0], means)
    np.testing.assert_allclose(xy[:, 1], slope)
    # stiffness panels: "not available" and why, no lines
    for ax in (b, d):
        assert ax.texts[0].get_text().startswith("not available\n") and not ax.get_lines()
        assert "not available yet" in " ".join(ax.texts[0].get_text().split())
    assert any("shear_modulus" in n and "not available" in n for n in res.notes)


def test_velplots_log_log_with_fits_thresholds_and_both_conventions(real_files, tmp_path):
    inv = inventory([real_files["vel"], real_files["vel_paper"], real_files["thr"]])
    res = figures.velplots(inv, tmp_path)
    a = res.fig.axes[0]
    assert a.get_xscale() == "log" and a.get_yscale() == "log"
    assert "(µm/s)" in a.get_ylabel() and "mN/m per µm" in a.get_xlabel()
    with h5py.File(real_files["vel"], "r") as h5:
        amp = h5["velocity/amplitude"][()]
        v = h5["velocity/velocity_um_s"][()]
    solid = [ln for ln in a.get_lines() if ln.get_linestyle() == "-" and len(ln.get_xdata()) == 3]
    dashed = [ln for ln in a.get_lines() if ln.get_linestyle() == "--" and len(ln.get_xdata()) == 3]
    assert len(solid) == 2 and len(dashed) == 1
    for k, line in enumerate(solid):
        np.testing.assert_allclose(line.get_xdata(), 2 * amp / (math.pi * 50.0))
        np.testing.assert_allclose(line.get_ydata(), v[k])
    # the paper's [Psolid2] is half the dissipation: faster by about 2^(1/n)
    ratio = dashed[0].get_ydata() / solid[1].get_ydata()
    np.testing.assert_allclose(ratio, 2 ** 1.5, rtol=0.01)
    # thresholds as vertical dotted lines at the threshold file's max slope
    with h5py.File(real_files["thr"], "r") as h5:
        thr = h5["threshold/threshold_max_slope_mN_m_per_um"][()]
    vlines = sorted(ln.get_xdata()[0] for ln in a.get_lines() if ln.get_linestyle() == ":"
                    and len(ln.get_xdata()) == 2)
    np.testing.assert_allclose(vlines, sorted(thr))
    legend = " ".join(t.get_text() for t in a.get_legend().get_texts()) if a.get_legend() else ""
    fits = {f["mean"]: f for f in res.fits["surface_energy"] if f["dissipation"] == "full"}
    assert set(fits) == {20.0, 40.0} and all(1.3 < f["b"] < 1.7 for f in fits.values())
    all_legend = " ".join(t.get_text() for child in a.get_children()
                          if hasattr(child, "get_texts") for t in child.get_texts())
    assert "b = " in all_legend and "±" in all_legend and "paper" in all_legend + legend
    assert "not available" in texts(res.fig)          # no stiffness files


def test_ridge_plots_the_deformed_surface_and_marks_contact_lines(real_files, tmp_path):
    inv = inventory([real_files["uniform"], real_files["graded"]])
    res = figures.ridge(inv, tmp_path)
    top = res.fig.axes[0]
    assert "(µm)" in top.get_xlabel() and "(µm)" in top.get_ylabel()
    with h5py.File(real_files["graded"], "r") as h5:
        x, u, w = (h5[f"profile/{k}"][()] for k in ("x_um", "u_um", "w_um"))
        dth = h5["scene/delta_theta_deg"][()]
    graded = [ln for ln in top.get_lines() if "surface-energy" in str(ln.get_label())]
    assert len(graded) == 1 and f"{dth:.2f}" in graded[0].get_label()
    xd, yd = graded[0].get_xydata().T
    keep = np.isin(xd, x + u)
    assert keep.all()
    np.testing.assert_allclose(yd, w[np.isin(x + u, xd)])
    assert sum(1 for ln in top.get_lines() if ln.get_marker() == "v" and len(ln.get_xdata()) == 1) == 4
    assert any("stiffness" in n for n in res.notes)


def test_work_precision_from_the_bench_file(real_files, tmp_path):
    inv = inventory([real_files["bench"]])
    res = figures.work_precision(inv, tmp_path)
    a, b = res.fig.axes[:2]
    assert a.get_xscale() == "log" and "(s)" in a.get_ylabel() and "(deg)" in a.get_xlabel()
    with h5py.File(real_files["bench"], "r") as h5:
        err, t = h5["static/theta_err_deg"][()], h5["static/time_s"][()]
    line = next(ln for ln in a.get_lines() if str(ln.get_label()).startswith("uniform"))
    np.testing.assert_allclose(line.get_xdata(), err)
    np.testing.assert_allclose(line.get_ydata(), t)
    assert "order p = 3.0" in line.get_label()      # err ~ tol, N ~ tol^(-1/3)
    assert any("Nelder-Mead" in str(ln.get_label()) for ln in a.get_lines())
    assert any(str(ln.get_label()).startswith("droplet speed") for ln in b.get_lines())


def test_missing_everything_is_not_available_not_a_crash(tmp_path):
    inv = figdata.Inventory()
    for name, fn in figures.FIGURES.items():
        res = fn(inv, tmp_path)
        assert res.paths and "not available" in texts(res.fig), name
    text = report.render_markdown(inv)
    assert text.count("**not available**") == len(report.claims(inv))


# --------------------------------------------------------------------------------------------
# the report
# --------------------------------------------------------------------------------------------

VERDICTS = ("**holds**", "**does not hold**", "**not available**")


def claim_rows(text: str) -> dict[str, str]:
    rows = {}
    for c in ("1.8°", "smaller relative variation", "1 kPa or lower", "Surface-energy gradient: the "
              "threshold", "Stiffness gradient: the threshold", "b ≈ 1.48", "b ≈ 1.51", "universal",
              "velocities increase"):
        line = next((ln for ln in text.splitlines() if ln.startswith("|") and c in ln), None)
        assert line is not None, c
        assert sum(v in line for v in VERDICTS) == 1, line
        rows[c] = line
    return rows


def test_report_today_stiffness_not_available(real_files, tmp_path):
    inv = inventory([real_files[k] for k in ("asym", "thr", "vel", "vel_paper")]
                    + fake_stiffness_failed(tmp_path))
    rows = claim_rows(report.render_markdown(inv))
    assert "**holds**" in rows["1.8°"]
    for key in ("smaller relative variation", "1 kPa or lower", "Stiffness gradient: the threshold",
                "b ≈ 1.51", "velocities increase"):
        assert "**not available**" in rows[key], rows[key]
    assert "**not available**" not in rows["b ≈ 1.48"]
    assert "**not available**" not in rows["universal"]


def test_report_with_stiffness_results(real_files, tmp_path):
    inv = inventory([real_files[k] for k in ("asym", "thr", "vel", "vel_paper")]
                    + fake_stiffness_ok(tmp_path))
    by_key = {c.key: c for c in report.claims(inv)}
    assert by_key["more_effective"].verdict == report.HOLDS          # 1.9 % vs 45 % at 1 kPa
    assert by_key["stiffness_1kPa"].verdict == report.HOLDS
    assert "reach it: 0.5, 1 kPa; do not: 2 kPa" in by_key["stiffness_1kPa"].ours
    assert by_key["falls_shear_modulus"].verdict == report.HOLDS
    assert by_key["b_shear_modulus"].verdict == report.HOLDS and "1.510" in by_key["b_shear_modulus"].ours
    assert by_key["stiffness_speed"].verdict == report.HOLDS
    # and the figures draw them
    res = figures.dalpha(inv, None)
    assert len(panel_lines(res.fig.axes[1])) == 3 and "not available" not in texts(res.fig)


def test_report_modelling_choices_and_cli(real_files, tmp_path):
    files = [str(real_files[k]) for k in ("asym", "thr", "vel", "vel_paper", "uniform", "graded",
                                          "bench")]
    out = tmp_path / "figs"
    res = runner.invoke(cli.app, ["figures", *files, "--out", str(out), "--formats", "png"])
    assert res.exit_code == 0, res.output
    assert sorted(p.name for p in out.iterdir()) == sorted(f"{n}.png" for n in figures.FIGURES)
    res = runner.invoke(cli.app, ["report", *files, "--out", str(out / "REPORT.md")])
    assert res.exit_code == 0, res.output
    text = (out / "REPORT.md").read_text()
    claim_rows(text)
    assert "![dalpha](dalpha.png)" in text
    assert "v_paper / v_full = 2.8" in text and "2^(1/n) = 2.8284" in text
    assert "Traceback" not in res.output
    # bad input: exit 2, no traceback
    bad = tmp_path / "bad.h5"
    bad.write_text("not hdf5")
    res = runner.invoke(cli.app, ["report", str(bad), "--out", str(out / "R.md")])
    assert res.exit_code == 2 and "Traceback" not in res.output
    res = runner.invoke(cli.app, ["figures", str(tmp_path / "missing.h5")])
    assert res.exit_code == 2


def test_a_point_in_two_files_prefers_the_ok_result(tmp_path):
    (tmp_path / "old").mkdir()
    (tmp_path / "new").mkdir()
    inv = inventory(fake_stiffness_failed(tmp_path / "old") + fake_stiffness_ok(tmp_path / "new"))
    series, _ = figdata.asymmetry_series(inv, "shear_modulus")
    one = next(s for s in series if s.mean == 1.0)
    assert list(one.status) == ["ok", "ok", "ok"]               # rv 0, 0.3, 0.6: once each
    thr, _ = figdata.threshold_series(inv, "shear_modulus")
    assert list(thr.status) == ["ok", "ok", "no_threshold_in_range"]


def test_report_speed_claims_fail_when_every_point_is_pinned(real_files, tmp_path):
    """The full moving model pins every stiffness point of the velocity grids (|Delta theta|
    below 1.8 deg at 60-95 % of 2-10 kPa): the claims about stiffness speeds then do not hold
    (their premise, a moving droplet, fails); they are not "not available"."""
    def pinned(p):
        return ({"velocity_um_s": 0.0, "delta_theta_deg": 1.0, "energy_release_rate_W_m": 0.0,
                 "dissipation_W_m": 0.0}, "pinned", "the droplet stays pinned")

    inv = inventory([real_files[k] for k in ("asym", "thr", "vel", "vel_paper")]
                    + [write_fake(tmp_path / "st_vel.h5", grid_text(
                        "velocity", G="[0.5, 1.0]", gs="40.0", gradient=ST_VEL), pinned)])
    by_key = {c.key: c for c in report.claims(inv)}
    for key in ("b_shear_modulus", "stiffness_speed"):
        assert by_key[key].verdict == report.FAILS, by_key[key].ours
        assert "every computed point is pinned" in by_key[key].ours
    # a surface-energy claim with moving points is judged as before
    assert by_key["b_surface_energy"].verdict != report.NA


def test_first_order_speeds_pair_with_the_full_model_under_the_same_dissipation(real_files, tmp_path):
    """The report's "first order vs full" table pairs a first-order velocity sweep with the
    full model's points of the same scene, axes and coordinates, and only under the same motion
    settings: the paper-dissipation twin of a velocity grid (same axes, speeds 2^(1/n) higher)
    is not its counterpart even when it comes first."""
    def first_order(point):
        amp = float(point["scene"]["gradient"]["amplitude"])
        return ({"velocity_um_s": 0.01 * amp, "velocity_model_error_um_s": 1e-4 * amp,
                 "delta_theta_deg": 2.0, "energy_release_rate_W_m": 0.0,
                 "dissipation_W_m": 0.0}, "ok", "")

    text = grid_text("velocity", gs="[40.0]", gradient=SE_AMP).replace(
        "tolerance = 1e-4", 'tolerance = 1e-4\ngradient_model = "first_order"')
    fo = write_fake(tmp_path / "fo_vel.h5", text, first_order)
    inv = inventory([real_files["vel_paper"], real_files["vel"], fo])
    rows = [r for r in report.first_order_vs_full(inv) if r["kind"] == "velocity"]
    full = next(s for s in inv.of("velocity", "surface_energy")
                if s.scene["motion"]["dissipation"] == "full")
    at40 = int(np.flatnonzero(np.isclose(full.coords["surface_energy_mN_m"], 40.0))[0])
    assert [r["full"] for r in rows] == pytest.approx(list(full.data["velocity_um_s"][at40]))
    assert [r["first_order"] for r in rows] == pytest.approx([0.01, 0.02, 0.04])
    assert [r["model_error"] for r in rows] == pytest.approx([1e-4, 2e-4, 4e-4])
    assert "v (µm/s)" in report.render_markdown(inv)
