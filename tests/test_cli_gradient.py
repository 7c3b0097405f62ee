"""`softdrop threshold | asymmetry | velocity` end to end with the real solvers (loose tolerance)."""

import json
import math
from pathlib import Path

import pytest
from typer.testing import CliRunner

from softdrop_cli import cli

ROOT = Path(__file__).resolve().parents[1]
runner = CliRunner()

SCENE = """
[substrate]
thickness_um = 50.0
shear_modulus_kPa = 1.0
surface_energy_mN_m = 40.0
[droplet]
area_um2 = 1884.955592153876
surface_tension_mN_m = 64.0
[gradient]
property = "surface_energy"
amplitude = {amp}
length_um = 50.0
[numerics]
tolerance = 1e-5
"""


@pytest.fixture
def scene_file(tmp_path):
    def make(amp=2.0, extra=""):
        p = tmp_path / f"s{amp}.toml"
        p.write_text(SCENE.format(amp=amp) + extra)
        return str(p)
    return make


def run(*args):
    res = runner.invoke(cli.app, list(args))
    assert "Traceback" not in res.output
    return res


def test_threshold_json(scene_file):
    res = run("threshold", scene_file(), "--json")
    assert res.exit_code == 0, res.output
    d = json.loads(res.stdout)
    assert d["status"] == "ok" and d["threshold_amplitude_unit"] == "mN/m"
    assert d["threshold_slope_unit"] == "mN/m per um"
    assert abs(d["delta_theta_at_threshold_deg"]) == pytest.approx(1.8, abs=1e-4)
    assert d["threshold_relative_variation"] == pytest.approx(d["threshold_amplitude"] / 40.0)
    assert d["threshold_max_slope_per_um"] == pytest.approx(2 * d["threshold_amplitude"] / (math.pi * 50.0))
    for k in ("threshold_amplitude", "threshold_relative_variation", "threshold_max_slope_per_um"):
        assert d["error_estimate"][k] > 0
    assert d["wall_time_s"] > 0


def test_asymmetry_json_is_odd(scene_file):
    res = run("asymmetry", scene_file(), "--relative-variation", "-0.02:0.02:3", "--json")
    assert res.exit_code == 0, res.output
    pts = json.loads(res.stdout)["points"]
    assert [p["relative_variation"] for p in pts] == [-0.02, 0.0, 0.02]
    assert pts[0]["delta_theta_deg"] == pytest.approx(-pts[2]["delta_theta_deg"], abs=1e-5)
    assert abs(pts[1]["delta_theta_deg"]) < 1e-5


def test_velocity_json_moving_and_pinned(scene_file):
    d = json.loads(run("velocity", scene_file(2.0), "--json").stdout)
    assert d["status"] == "moving" and d["direction"] in (1, -1)
    assert d["velocity_um_s"] > 0 and d["dissipation_convention"] == "full"
    assert d["energy_release_rate_W_m"] == pytest.approx(d["dissipation_W_m"], rel=1e-6)
    # auto at 5 % of the mean: the full moving model, no modelling error
    assert d["gradient_model_used"] == "full"
    assert d["model_error_estimate"]["velocity_um_s"] == 0.0
    p = json.loads(run("velocity", scene_file(0.2), "--json").stdout)
    assert p["status"] == "pinned" and p["velocity_um_s"] == 0.0
    text = run("velocity", scene_file(0.2)).stdout
    assert "pinned" in text and "gradient model            full" in text


@pytest.mark.parametrize("args,needle", [
    (["--relative-variation", "0:1.2:3"], "< 1"),
    (["--relative-variation", "0:0.5"], "START:STOP:NUM"),
])
def test_asymmetry_bad_ranges_exit_2(scene_file, args, needle):
    res = run("asymmetry", scene_file(), *args)
    assert res.exit_code == 2 and needle in res.stderr


def test_commands_need_a_gradient():
    for cmd in ("threshold", "velocity"):
        res = run(cmd, str(ROOT / "configs" / "default.toml"))
        assert res.exit_code == 2 and "[gradient]" in res.stderr


def test_velocity_json_on_a_stiffness_gradient(tmp_path):
    """The moving droplet on a stiffness gradient (5 kPa, 70 %) end to end, first order asked
    for (above the threshold there): every field of the issue, release = dissipation, the
    direction toward the stiffer side; the full model's static asymmetry at 70 % is below the
    threshold (0.95 deg), so the first-order speed's modelling error is the whole speed."""
    text = (SCENE.replace("shear_modulus_kPa = 1.0", "shear_modulus_kPa = 5.0")
            .replace('property = "surface_energy"', 'property = "shear_modulus"')
            .replace("tolerance = 1e-5", 'tolerance = 1e-3\ngradient_model = "first_order"')
            .format(amp=3.5))
    path = tmp_path / "stiff.toml"
    path.write_text(text)
    res = run("velocity", str(path), "--json")
    assert res.exit_code == 0, res.output
    d = json.loads(res.stdout)
    for key in ("status", "velocity_um_s", "direction", "energy_release_rate_W_m", "dissipation_W_m",
                "delta_theta_deg", "dissipation_convention", "error_estimate", "wall_time_s"):
        assert key in d, key
    assert d["status"] == "moving" and d["direction"] == 1 and d["velocity_um_s"] > 0
    assert d["delta_theta_deg"] > 1.8
    assert d["energy_release_rate_W_m"] == pytest.approx(d["dissipation_W_m"], rel=1e-6)
    model = d["model_error_estimate"]["velocity_um_s"]
    assert d["gradient_model_used"] == "first_order"
    assert model == pytest.approx(d["velocity_um_s"], rel=1e-12)
    assert 0 < d["error_estimate"]["velocity_um_s"] - model < 1e-2 * d["velocity_um_s"]
    assert "the full model gives pinned" in d["message"]
