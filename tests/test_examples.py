"""The examples in examples/ run, and their numbers are checked against independent values
(so they cannot go stale)."""

from __future__ import annotations

import math
import runpy
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def run(name: str, *args):
    return runpy.run_path(str(EXAMPLES / f"{name}.py"), run_name="example")["main"](*args)


def test_every_example_is_tested():
    tested = {"equilibrium", "asymmetry_curve", "threshold", "velocity", "sweep"}
    assert {p.stem for p in EXAMPLES.glob("*.py")} == tested


def test_equilibrium_example():
    out = run("equilibrium")
    assert out["status"] == "ok"
    # the symmetric equilibrium of the paper's scene (docs/model.md; the FE reference of
    # tests/fe_reference.py agrees to 7e-5 deg)
    assert out["theta_left_deg"] == pytest.approx(96.38723, abs=1e-5)
    assert out["theta_right_deg"] == pytest.approx(out["theta_left_deg"], abs=1e-9)
    assert out["theta_error_deg"] < 1e-5
    assert out["energy_total_J_m"] == pytest.approx(7.5553122e-6, rel=2e-8)
    assert out["record"]["config_file"] == "<paper_scene>"


def test_asymmetry_curve_example_is_odd():
    out = run("asymmetry_curve")
    assert out["status"] == ["ok"] * 3
    minus, zero, plus = out["delta_theta_deg"]
    assert zero == 0.0
    # the mirror image x -> -x: Delta theta(-a) = -Delta theta(a)
    assert minus == pytest.approx(-plus, abs=2 * out["delta_theta_error_deg"][2])
    # ~1 deg per % of the mean on 1 kPa (README), below linear at 5 %
    assert 4.0 < plus < 5.0


def test_threshold_example():
    out = run("threshold")
    assert out["status"] == "ok"
    assert abs(out["delta_theta_at_threshold_deg"]) == pytest.approx(out["threshold_deg"],
                                                                      abs=1e-3)
    # near 2 % of 40 mN/m on 1 kPa (the report: 1.86 %)
    assert 0.017 < out["threshold_relative_variation"] < 0.020
    assert out["threshold_amplitude"] == pytest.approx(40.0 * out["threshold_relative_variation"],
                                                       rel=1e-12)
    # the maximum slope of the arctan profile 2a/(pi L), L = 50 um
    assert out["threshold_max_slope_per_um"] == pytest.approx(
        2 * out["threshold_amplitude"] / (math.pi * 50.0), rel=1e-12)


def test_velocity_example_balances_release_and_dissipation():
    out = run("velocity")
    assert out["status"] == "moving" and out["direction"] == 1
    assert out["velocity_um_s"] > 0 and out["errors"]["velocity_um_s"] < 0.01 * out["velocity_um_s"]
    # the steady speed is where the released power equals the dissipated power
    assert out["energy_release_rate_W_m"] == pytest.approx(out["dissipation_W_m"], rel=1e-5)
    # the full dissipation is the rate of work of the loads (an independent integral)
    assert out["dissipation_work_rate_W_m"] == pytest.approx(out["dissipation_W_m"], rel=1e-4)
    assert out["delta_theta_deg"] > 1.8


def test_sweep_example_reads_back_with_xarray(tmp_path):
    import softdrop_cli as sd

    out = run("sweep", tmp_path)
    assert out["kind"] == "asymmetry" and out["status"] == [1, 1, 1]   # ok
    assert out["relative_variation"] == [-0.04, 0.0, 0.04]
    minus, zero, plus = out["delta_theta_deg"]
    assert zero == 0.0 and minus == pytest.approx(-plus, abs=1e-6) and plus > 3.0
    assert out["figure"].stat().st_size > 1000
    # the sweep's point is the API's equilibrium, bit for bit
    scene = sd.paper_scene(area_um2=1884.955592153876, tolerance=1e-4,
                           gradient=sd.Gradient("surface_energy", relative_variation=0.04))
    assert sd.equilibrium(scene).delta_theta_deg == plus
