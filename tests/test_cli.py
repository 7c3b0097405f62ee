"""The command line: exit codes, messages, output formats, the HDF5 file.

The ``scene`` tests here exercise the CLI PLUMBING ONLY: the physics solver is replaced by a
fake returning a StaticState-like record, so these tests say nothing about the physics.
The real solver is exercised in tests/test_cli_solver.py.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from types import SimpleNamespace

import h5py
import numpy as np
import pytest
from typer.testing import CliRunner

from softdrop_cli import api, cli, schema
from softdrop_cli.numerics import fft, krylov

# the measured quantities of a state (the fields with an error estimate) and the profile
RESULT_FIELDS = [f for f in schema.STATE if f.json and f.has_error]
PROFILE_FIELDS = schema.PROFILE

ROOT = Path(__file__).resolve().parents[1]
DEFAULT = str(ROOT / "configs" / "default.toml")
runner = CliRunner()

GOOD = """\
[substrate]
thickness_um = 50.0
shear_modulus_kPa = 1.0
surface_energy_mN_m = 40.0

[droplet]
area_um2 = 1884.9556
surface_tension_mN_m = 64.0
"""

JSON_KEYS = {
    "theta_left_deg", "theta_right_deg", "delta_theta_deg", "contact_half_width_um",
    "pressure_Pa", "energy_elastic_J_m", "energy_elastic_volume_J_m",
    "energy_solid_surface_J_m", "energy_liquid_J_m", "energy_total_J_m",
    "ridge_height_left_um", "ridge_height_right_um", "error_estimate", "status", "message",
    "n_evaluations", "wall_time_s", "config_file",
}


def invoke(*args: str):
    result = runner.invoke(cli.app, list(args))
    assert "Traceback" not in result.output
    return result


def write(tmp_path: Path, text: str, name: str = "scene.toml") -> str:
    path = tmp_path / name
    path.write_text(text)
    return str(path)


# --------------------------------------------------------------------------- fake solver


def fake_state(theta_left_rad=1.55, theta_right_rad=1.60, status="ok", **overrides):
    """A StaticState-like record (SI). Test data only: not physics."""
    x = np.linspace(-200e-6, 200e-6, 9)
    fields = dict(
        theta_left_rad=theta_left_rad,
        theta_right_rad=theta_right_rad,
        contact_half_width_m=34.6e-6,
        pressure_Pa=1847.5,
        energy_elastic_J_m=1.0e-6,
        energy_elastic_volume_J_m=1.1e-6,
        energy_solid_surface_J_m=2.0e-6,
        energy_liquid_J_m=7.0e-6,
        energy_total_J_m=7.6e-6,
        ridge_height_left_m=3.0e-6,
        ridge_height_right_m=3.5e-6,
        error_estimate={"theta_left_rad": 1e-7, "theta_right_rad": 2e-7,
                        "contact_half_width_m": 1e-12, "energy_total_J_m": 1e-14},
        status=status,
        message="converged" if status == "ok" else "did not converge",
        n_evaluations=42,
    )
    fields.update(overrides)
    state = SimpleNamespace(**fields)
    state.surface_profile = lambda: (x, 0.1e-6 * np.sin(x / 50e-6), 1e-6 * np.cos(x / 50e-6))
    return state


class FakeStatics:
    """Stands in for softdrop_cli.physics.statics; records its calls."""

    def __init__(self, state=None, exc: Exception | None = None):
        self.state = state if state is not None else fake_state()
        self.exc = exc
        self.calls: list[tuple] = []

    def solve_equilibrium(self, scene, **kwargs):
        self.calls.append(("solve_equilibrium", scene, kwargs))
        if self.exc:
            raise self.exc
        return self.state

    def evaluate_state(self, scene, theta_left_rad, theta_right_rad, **kwargs):
        self.calls.append(("evaluate_state", scene, theta_left_rad, theta_right_rad, kwargs))
        if self.exc:
            raise self.exc
        return self.state


@pytest.fixture
def fake(monkeypatch):
    statics = FakeStatics()
    monkeypatch.setattr(api, "_statics", lambda: statics)
    return statics


@pytest.mark.parametrize("call", ["equilibrium", "evaluate"])
def test_wall_time_counts_the_solve_not_the_solvers_import(monkeypatch, call):
    """``wall_time_s`` starts once the solver module and the process-wide libraries are loaded
    (a fake clock: loading them takes 100 + 2 x 10 ticks, the solve 3), as threshold,
    asymmetry and velocity time themselves."""
    clock = {"t": 0.0}
    statics = FakeStatics()

    def load():
        clock["t"] += 100.0          # the import
        return statics

    def solve(*args, **kwargs):
        clock["t"] += 3.0
        return statics.state

    def library(*args):
        clock["t"] += 10.0           # pyFFTW's import, the BLAS controller's library scan

    statics.solve_equilibrium = statics.evaluate_state = solve
    monkeypatch.setattr(api, "_statics", load)
    monkeypatch.setattr(fft, "load_library", library)
    monkeypatch.setattr(krylov, "blas_controller", library)
    monkeypatch.setattr(api.time, "perf_counter", lambda: clock["t"])
    scene = api.load_scene(DEFAULT)
    rec = api.equilibrium(scene) if call == "equilibrium" else api.evaluate(scene, 80.0, 90.0)
    assert rec.wall_time_s == 3.0


# --------------------------------------------------------------------------- validate


def test_validate_ok():
    result = invoke("validate", DEFAULT)
    assert result.exit_code == 0
    assert result.stdout.startswith(f"{DEFAULT}: ok\n")
    assert "thickness_um = 50 um" in result.stdout
    assert "uniform substrate" in result.stdout


@pytest.mark.parametrize("name", ["example_surface_energy_gradient.toml",
                                  "example_stiffness_gradient.toml"])
def test_validate_examples(name):
    result = invoke("validate", str(ROOT / "configs" / name))
    assert result.exit_code == 0, result.output
    assert "amplitude" in result.stdout


BAD_FILES = {
    "syntax": (GOOD.replace("thickness_um = 50.0", "thickness_um = "), ":2:", "line 2, column 16"),
    "unknown key": (GOOD.replace("thickness_um", "thicknes_um"), ":2:",
                    "did you mean substrate.thickness_um?"),
    "unknown section": (GOOD + "[motions]\n", ":9:", "did you mean [motion]?"),
    "wrong type": (GOOD.replace("= 1.0", '= "soft"'), ":3:", "substrate.shear_modulus_kPa"),
    "bool": (GOOD.replace("= 1.0", "= false"), ":3:", "got a boolean"),
    "range": (GOOD.replace("= 1.0", "= -1.0"), ":3:", "must be > 0"),
    "amplitude": (GOOD + '[gradient]\nproperty = "shear_modulus"\namplitude = 1.0\n', ":11:",
                  "gradient.amplitude = 1.0"),
    "missing key": (GOOD.replace("area_um2 = 1884.9556\n", ""), ":6:", "droplet.area_um2"),
}


@pytest.mark.parametrize("case", sorted(BAD_FILES))
@pytest.mark.parametrize("command", ["validate", "scene"])
def test_bad_file_exit_2(tmp_path, fake, case, command):
    text, line, piece = BAD_FILES[case]
    path = write(tmp_path, text)
    result = invoke(command, path)
    assert result.exit_code == 2, result.output
    assert f"{path}{line}" in result.stderr
    assert piece in result.stderr
    assert result.stdout == ""
    assert fake.calls == []


def test_missing_file_exit_2(tmp_path):
    result = invoke("validate", str(tmp_path / "none.toml"))
    assert result.exit_code == 2
    assert "none.toml: no such file" in result.stderr


def test_no_arguments_is_usage_error():
    assert invoke("validate").exit_code == 2


# --------------------------------------------------------------------------- scene (plumbing)


def test_scene_equilibrium_json(fake):
    result = invoke("scene", DEFAULT, "--json")
    assert result.exit_code == 0, result.output
    record = json.loads(result.stdout)  # exactly one JSON object on stdout
    assert JSON_KEYS <= set(record)
    assert record["config_file"] == DEFAULT
    assert record["mode"] == "equilibrium"
    assert record["theta_left_deg"] == pytest.approx(math.degrees(1.55), rel=1e-14)
    assert record["delta_theta_deg"] == pytest.approx(math.degrees(0.05), rel=1e-12)
    assert record["contact_half_width_um"] == pytest.approx(34.6, rel=1e-14)
    assert record["ridge_height_right_um"] == pytest.approx(3.5, rel=1e-14)
    assert record["energy_total_J_m"] == 7.6e-6
    assert record["status"] == "ok" and record["n_evaluations"] == 42
    assert record["wall_time_s"] >= 0
    err = record["error_estimate"]
    assert set(err) == {f.name for f in RESULT_FIELDS}
    assert err["theta_left_deg"] == pytest.approx(math.degrees(1e-7))
    assert err["delta_theta_deg"] == pytest.approx(math.degrees(3e-7))  # |e_l| + |e_r| bound
    assert err["contact_half_width_um"] == pytest.approx(1e-6)
    assert err["energy_total_J_m"] == 1e-14
    assert err["pressure_Pa"] is None  # the solver gave no estimate

    (name, static_scene, kwargs), = fake.calls
    assert name == "solve_equilibrium"
    assert static_scene.thickness_m == 5e-5 and static_scene.shear_modulus_Pa == 1000.0
    assert kwargs == {"tolerance": 1e-8,
                      "fft_options": {"backend": "pyfftw", "effort": "estimate", "threads": 1},
                      "gradient_model": "auto"}


def test_scene_at_given_angles_passes_radians(fake):
    result = invoke("scene", DEFAULT, "--theta-left", "80", "--theta-right", "100", "--json")
    assert result.exit_code == 0, result.output
    (name, _, left, right, kwargs), = fake.calls
    assert name == "evaluate_state"
    assert left == pytest.approx(math.radians(80)) and right == pytest.approx(math.radians(100))
    assert kwargs["tolerance"] == 1e-8
    assert json.loads(result.stdout)["mode"] == "evaluate"


def test_scene_table_has_units(fake):
    result = invoke("scene", DEFAULT)
    assert result.exit_code == 0, result.output
    for f in RESULT_FIELDS:
        line = next(line for line in result.stdout.splitlines() if line.split()[0] == f.label)
        assert f" {f.unit}" in line
    assert "status" in result.stdout and "ok" in result.stdout


def test_non_finite_results_are_json_null(monkeypatch):
    statics = FakeStatics(fake_state(pressure_Pa=math.nan))
    monkeypatch.setattr(api, "_statics", lambda: statics)
    record = json.loads(invoke("scene", DEFAULT, "--json").stdout)
    assert record["pressure_Pa"] is None


@pytest.mark.parametrize("args", [["--theta-left", "90"], ["--theta-right", "90"]])
def test_one_angle_is_usage_error(fake, args):
    result = invoke("scene", DEFAULT, *args)
    assert result.exit_code == 2
    assert "--theta-left and --theta-right must be given together" in result.stderr
    assert fake.calls == []


@pytest.mark.parametrize("left,right,bad", [("0", "90", "--theta-left"),
                                            ("90", "180", "--theta-right"),
                                            ("-10", "90", "--theta-left"),
                                            ("nan", "90", "--theta-left")])
def test_angle_out_of_range(fake, left, right, bad):
    result = invoke("scene", DEFAULT, "--theta-left", left, "--theta-right", right)
    assert result.exit_code == 2
    assert bad in result.stderr and "(0, 180)" in result.stderr
    assert fake.calls == []


def test_angle_not_a_number(fake):
    result = invoke("scene", DEFAULT, "--theta-left", "abc", "--theta-right", "90")
    assert result.exit_code == 2
    assert fake.calls == []


def test_graded_scene_reaches_the_solver_with_its_gradient_in_si(fake):
    result = invoke("scene", str(ROOT / "configs" / "example_surface_energy_gradient.toml"))
    assert result.exit_code == 0, result.output
    (name, scene, _), = fake.calls
    assert scene.gradient.property == "surface_energy"
    assert scene.gradient.amplitude == pytest.approx(10e-3)      # 10 mN/m
    assert scene.gradient.length_m == pytest.approx(50e-6)
    assert scene.gradient.profile == "arctan"


def test_not_converged_exit_1(monkeypatch, tmp_path):
    statics = FakeStatics(fake_state(status="not_converged"))
    monkeypatch.setattr(api, "_statics", lambda: statics)
    out = tmp_path / "r.h5"
    result = invoke("scene", DEFAULT, "--json", "--out", str(out))
    assert result.exit_code == 1
    assert json.loads(result.stdout)["status"] == "not_converged"
    assert "not_converged" in result.stderr and "not written" in result.stderr
    assert not out.exists()


def test_solver_exception_exit_1_one_line(monkeypatch):
    statics = FakeStatics(exc=FloatingPointError("overflow in cosh\nsecond line"))
    monkeypatch.setattr(api, "_statics", lambda: statics)
    result = invoke("scene", DEFAULT)
    assert result.exit_code == 1
    assert result.stderr == "softdrop: error: solver failed: FloatingPointError: overflow in cosh\n"
    assert result.stdout == ""


def test_missing_solver_exit_1(monkeypatch):
    def missing():
        raise ImportError("no statics")
    monkeypatch.setattr(api, "_statics", missing)
    result = invoke("scene", DEFAULT)
    assert result.exit_code == 1
    assert result.stderr == "softdrop: error: solver failed: ImportError: no statics\n"


# --------------------------------------------------------------------------- --out (plumbing)


def test_out_writes_hdf5_layout(fake, tmp_path):
    out = tmp_path / "scene.h5"
    result = invoke("scene", DEFAULT, "--out", str(out))
    assert result.exit_code == 0, result.output
    with h5py.File(out, "r") as h5:
        attrs = h5.attrs
        assert attrs["config_text"] == Path(DEFAULT).read_text()
        resolved = json.loads(attrs["config_resolved_json"])
        assert resolved["substrate"]["thickness_um"] == 50.0
        for key in ("softdrop_version", "numpy_version", "h5py_version", "hdf5_version",
                    "created_utc", "status", "mode"):
            assert key in attrs, key
        assert attrs["created_utc"].endswith("Z")
        for f in PROFILE_FIELDS:
            ds = h5["profile"][f.name]
            assert ds.attrs["units"] == f.unit and ds.attrs["long_name"]
        x, u, w = fake.state.surface_profile()
        np.testing.assert_allclose(h5["profile/x_um"][()], x * 1e6, rtol=1e-15)
        np.testing.assert_allclose(h5["profile/w_um"][()], w * 1e6, rtol=1e-15)
        for f in RESULT_FIELDS:
            ds = h5["scene"][f.name]
            assert ds.shape == ()
            assert ds.attrs["units"] == f.unit and ds.attrs["long_name"] == f.long_name
        assert h5["scene/theta_right_deg"][()] == pytest.approx(math.degrees(1.60), rel=1e-14)
        assert h5["scene/theta_right_deg"].attrs["error_estimate"] == pytest.approx(
            math.degrees(2e-7))
    assert [p.name for p in tmp_path.iterdir()] == ["scene.h5"]  # no temp file left


def test_out_refuses_overwrite_without_force(fake, tmp_path):
    out = tmp_path / "scene.h5"
    out.write_bytes(b"precious")
    result = invoke("scene", DEFAULT, "--out", str(out))
    assert result.exit_code == 2
    assert "exists" in result.stderr and "--force" in result.stderr
    assert out.read_bytes() == b"precious"
    assert fake.calls == []  # refused before solving

    result = invoke("scene", DEFAULT, "--out", str(out), "--force")
    assert result.exit_code == 0, result.output
    assert h5py.is_hdf5(out)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["scene.h5"]


def test_out_missing_directory_checked_before_solving(fake, tmp_path):
    out = tmp_path / "no" / "such" / "dir" / "scene.h5"
    result = invoke("scene", DEFAULT, "--out", str(out))
    assert result.exit_code == 2
    assert "does not exist" in result.stderr and str(out.parent) in result.stderr
    assert fake.calls == []


def test_out_is_a_directory(fake, tmp_path):
    result = invoke("scene", DEFAULT, "--out", str(tmp_path))
    assert result.exit_code == 2
    assert "is a directory" in result.stderr
    assert fake.calls == []


def test_version():
    result = invoke("--version")
    assert result.exit_code == 0 and result.stdout.startswith("softdrop ")
