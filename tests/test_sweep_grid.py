"""Sweep grid files: expansion into points, hashes, and validation before any work.

No solver runs here: bad grids must be refused by validation alone (``run_sweep`` is replaced by
a function that fails the test if it is ever called).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from softdrop_cli import cli, schema
from softdrop_cli.config import ConfigError
from softdrop_cli.sweep import kinds, runner as sweep_runner
from softdrop_cli.sweep.grid import DEFAULT_MAX_POINTS, canonical_json, parse_grid


def _schema(*fields):
    return schema.Schema("test", tuple(fields))

ROOT = Path(__file__).resolve().parents[1]
cli_runner = CliRunner()

GRID = """\
[sweep]
kind = "scene"
name = "test-grid"

[substrate]
thickness_um = 50.0
shear_modulus_kPa = [0.5, 1, 2]
surface_energy_mN_m = { start = 20, stop = 40, num = 3 }

[droplet]
area_um2 = 1884.9556
surface_tension_mN_m = 64.0

[numerics]
tolerance = 1e-4
"""

GRADED = """\
[sweep]
kind = "asymmetry"

[substrate]
thickness_um = 50.0
shear_modulus_kPa = 1.0
surface_energy_mN_m = [30.0, 40.0]

[droplet]
area_um2 = 1884.9556
surface_tension_mN_m = 64.0

[gradient]
property = "surface_energy"
relative_variation = [0.1, 0.2, 0.3]
"""


@pytest.fixture
def fake_asymmetry(monkeypatch):
    """A stand-in 'asymmetry' kind (accepts graded scenes), registered for this test only."""
    kind = kinds.Kind("asymmetry", "test stand-in", lambda point: {"status": "ok"},
                      _schema(schema.Field("x", "1", "x", error_key="x")))
    monkeypatch.setitem(kinds.KINDS, "asymmetry", kind)
    return kind


# --------------------------------------------------------------------------- expansion


def test_lists_and_ranges_expand_in_file_order():
    grid = parse_grid(GRID, "grid.toml")
    assert [a.full_key for a in grid.axes] == ["substrate.shear_modulus_kPa",
                                              "substrate.surface_energy_mN_m"]
    assert grid.shape == (3, 3) and grid.size == 9
    assert grid.axes[0].values == (0.5, 1.0, 2.0)
    assert grid.axes[1].values == (20.0, 30.0, 40.0)
    assert [a.units for a in grid.axes] == ["kPa", "mN/m"]
    # C order: the last axis varies fastest
    p = grid.point(4)
    assert p["kind"] == "scene" and p["index"] == 4
    assert p["scene"]["substrate"]["shear_modulus_kPa"] == 1.0
    assert p["scene"]["substrate"]["surface_energy_mN_m"] == 30.0
    assert p["scene"]["numerics"]["tolerance"] == 1e-4
    assert p["scene"]["motion"]["threshold_deg"] == 1.8  # defaults filled in
    assert grid.describe().startswith("3 x 3 = 9 points over substrate.shear_modulus_kPa (3)")


def test_log_range_and_single_value():
    text = GRID.replace("thickness_um = 50.0",
                        'thickness_um = { start = 10, stop = 1000, num = 3, spacing = "log" }')
    text = text.replace("{ start = 20, stop = 40, num = 3 }", "{ start = 20, stop = 40, num = 1 }")
    grid = parse_grid(text, "grid.toml")
    assert grid.axes[0].values == pytest.approx((10.0, 100.0, 1000.0), rel=1e-15)
    assert grid.axes[0].values[0] == 10.0 and grid.axes[0].values[-1] == 1000.0
    assert grid.axes[2].values == (20.0,)
    assert grid.size == 9


def test_no_axes_is_one_point():
    grid = parse_grid(GRID.replace("[0.5, 1, 2]", "1.0").replace(
        "{ start = 20, stop = 40, num = 3 }", "40.0"), "grid.toml")
    assert grid.axes == () and grid.shape == () and grid.size == 1
    assert len(grid.hashes) == 1


def test_relative_variation_gives_amplitude_from_the_mean(fake_asymmetry):
    grid = parse_grid(GRADED, "graded.toml")
    assert [a.name for a in grid.axes] == ["surface_energy_mN_m", "relative_variation"]
    assert grid.axes[1].units == "1"
    amps = [grid.point(i)["scene"]["gradient"]["amplitude"] for i in range(grid.size)]
    expected = [rv * mean for mean in (30.0, 40.0) for rv in (0.1, 0.2, 0.3)]
    assert amps == pytest.approx(expected, rel=1e-15)
    resolved = grid.resolved_config()
    assert resolved["scene"]["gradient"]["relative_variation"] == [0.1, 0.2, 0.3]
    assert "relative_variation" in resolved["scene"]["gradient"]["amplitude"]


def test_hashes_are_stable_and_follow_the_content():
    a, b = parse_grid(GRID, "grid.toml"), parse_grid("# a comment\n" + GRID, "other.toml")
    assert a.hashes == b.hashes and a.grid_hash == b.grid_hash  # comments, file name: no effect
    assert len(set(a.hashes)) == a.size
    c = parse_grid(GRID.replace("tolerance = 1e-4", "tolerance = 1e-5"), "grid.toml")
    assert not set(c.hashes) & set(a.hashes) and c.grid_hash != a.grid_hash
    d = parse_grid(GRID.replace("[0.5, 1, 2]", "[0.5, 1, 3]"), "grid.toml")
    assert d.hashes[:6] == a.hashes[:6] and d.hashes[6:] != a.hashes[6:]
    assert d.grid_hash != a.grid_hash
    # 1 and 1.0 are the same value
    e = parse_grid(GRID.replace("[0.5, 1, 2]", "[0.5, 1.0, 2.0]"), "grid.toml")
    assert e.grid_hash == a.grid_hash


def test_canonical_json_is_sorted_and_exact():
    assert canonical_json({"b": 0.1, "a": [1, 2.5e-300]}) == '{"a":[1,2.5e-300],"b":0.1}'
    with pytest.raises(ValueError):
        canonical_json({"x": math.nan})


def test_resolved_config_lists_the_axes():
    grid = parse_grid(GRID, "grid.toml")
    cfg = grid.resolved_config()
    assert cfg["scene"]["substrate"]["shear_modulus_kPa"] == [0.5, 1.0, 2.0]
    assert cfg["sweep"] == {"kind": "scene", "name": "test-grid", "max_points": DEFAULT_MAX_POINTS}
    assert cfg["n_points"] == 9 and cfg["grid_hash"] == grid.grid_hash


def test_example_grid_is_valid():
    grid = parse_grid((ROOT / "configs" / "example_sweep.toml").read_text(), "example_sweep.toml")
    assert grid.kind == "scene" and 1 < grid.size <= 50


# --------------------------------------------------------------------------- bad grids

BAD_GRIDS = {
    # name: (grid text, substrings the message must contain)
    "syntax": (GRID.replace("thickness_um = 50.0", "thickness_um = "),
               ["grid.toml:6:", "TOML syntax error"]),
    "unknown key": (GRID.replace("thickness_um", "thicknes_um"),
                    ["grid.toml:6:", "unknown key substrate.thicknes_um",
                     "did you mean substrate.thickness_um?"]),
    "unknown sweep key": (GRID.replace('name = "test-grid"', 'nmae = "x"'),
                          ["grid.toml:3:", "unknown key sweep.nmae", "did you mean sweep.name?"]),
    "empty axis": (GRID.replace("[0.5, 1, 2]", "[]"),
                   ["grid.toml:7:", "substrate.shear_modulus_kPa = [] is an empty axis"]),
    "range num = 0": (GRID.replace("num = 3", "num = 0"),
                      ["grid.toml:8:", "substrate.surface_energy_mN_m.num = 0 is out of range",
                       "must be an integer >= 1"]),
    "range unknown key": (GRID.replace("stop = 40", "stp = 40"),
                          ["grid.toml:8:", "unknown key 'stp' in a range table",
                           "did you mean 'stop'?"]),
    "log range through zero": (GRID.replace("num = 3 }", 'num = 3, spacing = "log" }')
                               .replace("start = 20", "start = 0"),
                               ["grid.toml:8:", 'spacing = "log" needs start > 0']),
    "repeated values": (GRID.replace("[0.5, 1, 2]", "[0.5, 1, 1.0]"),
                        ["grid.toml:7:", "values repeat (1)"]),
    "wrong element type": (GRID.replace("[0.5, 1, 2]", '[0.5, "1"]'),
                           ["grid.toml:7:", "value 2", "wrong type: expected a number"]),
    "string key swept": (GRID + '[gradient]\nprofile = ["arctan", "tanh"]\n',
                         ["grid.toml:17:", "gradient.profile", "cannot be swept"]),
    "value out of range in a list": (GRID.replace("[0.5, 1, 2]", "[0.5, -1, 2]"),
                                     ["grid.toml:7:", "substrate.shear_modulus_kPa = -1.0 is out "
                                      "of range: must be > 0"]),
    "amplitude and relative_variation": (
        GRID + '[gradient]\nproperty = "surface_energy"\namplitude = 4.0\nrelative_variation = 0.1\n',
        ["grid.toml:19:", "gradient.amplitude and gradient.relative_variation are both given",
         "exactly one"]),
    "relative_variation out of range": (
        GRID + '[gradient]\nproperty = "surface_energy"\nrelative_variation = [0.5, 1.5]\n',
        ["grid.toml:18:", "gradient.relative_variation = 1.5 is out of range: must be in (-1, 1)"]),
    "relative_variation without a graded property": (
        GRID + "[gradient]\nrelative_variation = 0.2\n",
        ["grid.toml:17:", 'not allowed with gradient.property = "none"']),
    "neither amplitude nor relative_variation": (
        GRID + '[gradient]\nproperty = "shear_modulus"\n',
        ["grid.toml:16:", "give exactly one of gradient.amplitude or gradient.relative_variation"]),
    "grid too large": (GRID.replace('name = "test-grid"', 'name = "x"\nmax_points = 8'),
                       ["the grid has 9 points (3 x 3), more than the limit of 8"]),
    "kind needs a gradient": (GRID.replace('kind = "scene"', 'kind = "threshold"'),
                              ["grid.toml", "needs a [gradient] section"]),
    "unknown kind": (GRID.replace('kind = "scene"', 'kind = "scenes"'),
                     ["grid.toml:2:", "sweep.kind = 'scenes' is not allowed"]),
    "missing [sweep]": (GRID.split("\n", 4)[4], ["section [sweep] is missing"]),
    "missing required key": (GRID.replace("surface_tension_mN_m = 64.0\n", ""),
                             ["droplet.surface_tension_mN_m is missing"]),
}


@pytest.fixture
def no_run(monkeypatch):
    def forbidden(*args, **kwargs):
        raise AssertionError("run_sweep must not be called for a bad grid")

    monkeypatch.setattr(sweep_runner, "run_sweep", forbidden)


def _invoke(*args: str):
    result = cli_runner.invoke(cli.app, list(args))
    assert "Traceback" not in result.output
    return result


@pytest.mark.parametrize("name", list(BAD_GRIDS))
def test_bad_grid_fails_before_any_work(name, tmp_path, no_run, monkeypatch):
    text, needles = BAD_GRIDS[name]
    monkeypatch.chdir(tmp_path)
    Path("grid.toml").write_text(text)
    result = _invoke("sweep", "grid.toml", "--out", "out.h5")
    assert result.exit_code == 2, result.output
    for needle in needles:
        assert needle in result.stderr, result.stderr
    assert result.stderr.startswith("softdrop: error: ")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["grid.toml"]  # nothing written


def test_a_kinds_own_check_refuses_scenes_before_any_work(tmp_path, no_run, monkeypatch):
    """A kind can refuse scenes it cannot take (Kind.check); every point is checked."""
    def check(scene):
        if scene.substrate.shear_modulus_Pa > 1500.0:
            raise ConfigError("grid.toml:7: substrate.shear_modulus_kPa: the test kind takes "
                              "G <= 1.5 kPa only")

    kind = kinds.Kind("asymmetry", "test stand-in", lambda point: {"status": "ok"},
                      _schema(schema.Field("x", "1", "x", error_key="x")), check=check)
    monkeypatch.setitem(kinds.KINDS, "asymmetry", kind)
    monkeypatch.chdir(tmp_path)
    Path("grid.toml").write_text(GRID.replace('kind = "scene"', 'kind = "asymmetry"'))
    result = _invoke("sweep", "grid.toml", "--out", "out.h5")
    assert result.exit_code == 2
    assert "the test kind takes G <= 1.5 kPa only" in result.stderr
    assert result.stderr.count("test kind") == 1  # the same problem at many points: once
    assert sorted(p.name for p in tmp_path.iterdir()) == ["grid.toml"]


def test_max_points_option_overrides_the_file(tmp_path, no_run, monkeypatch):
    monkeypatch.chdir(tmp_path)
    Path("grid.toml").write_text(GRID)
    result = _invoke("sweep", "grid.toml", "--out", "out.h5", "--max-points", "5")
    assert result.exit_code == 2
    assert "the grid has 9 points (3 x 3), more than the limit of 5" in result.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["grid.toml"]


def test_every_problem_is_reported_at_once():
    text = GRID.replace("[0.5, 1, 2]", "[]").replace("thickness_um", "thicknes_um")
    with pytest.raises(ConfigError) as info:
        parse_grid(text, "grid.toml")
    assert len(info.value.problems) == 2
    assert "empty axis" in str(info.value) and "thicknes_um" in str(info.value)


@pytest.mark.parametrize("args,needle", [
    (["--out", "missing/out.h5"], "output directory missing does not exist"),
    (["--out", "."], "is a directory"),
    (["--out", "out.h5", "--workers", "0"], "--workers 0: must be >= 1"),
    (["--out", "out.h5", "--backend", "ray"], "--backend ray: must be one of loky, dask"),
    (["--out", "out.h5", "--scheduler", "tcp://127.0.0.1:1"], "--scheduler needs --backend dask"),
    (["--out", "out.h5", "--resume", "--force"], "--resume and --force exclude each other"),
    (["--out", "out.h5", "--max-points", "0"], "--max-points 0: must be >= 1"),
])
def test_bad_options_and_output_paths(args, needle, tmp_path, no_run, monkeypatch):
    monkeypatch.chdir(tmp_path)
    Path("grid.toml").write_text(GRID)
    result = _invoke("sweep", "grid.toml", *args)
    assert result.exit_code == 2, result.output
    assert needle in result.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["grid.toml"]


def test_existing_output_or_journal_is_not_overwritten(tmp_path, no_run, monkeypatch):
    monkeypatch.chdir(tmp_path)
    Path("grid.toml").write_text(GRID)
    for existing in ("out.h5", "out.h5.journal"):
        Path(existing).write_text("precious")
        result = _invoke("sweep", "grid.toml", "--out", "out.h5")
        assert result.exit_code == 2
        assert f"{existing}: file exists; use --resume" in result.stderr
        assert Path(existing).read_text() == "precious"
        Path(existing).unlink()
    Path("out.h5").write_text("precious")
    result = _invoke("sweep", "grid.toml", "--out", "out.h5", "--resume")
    assert result.exit_code == 2
    assert "there is no journal out.h5.journal to resume from" in result.stderr


def test_missing_grid_file(tmp_path, no_run):
    result = _invoke("sweep", str(tmp_path / "nope.toml"), "--out", str(tmp_path / "o.h5"))
    assert result.exit_code == 2 and "no such file" in result.stderr


def test_large_grid_validates_quickly():
    text = GRID.replace("[0.5, 1, 2]", "{ start = 0.5, stop = 5, num = 50 }").replace(
        "num = 3", "num = 100")
    grid = parse_grid(text, "grid.toml")
    assert grid.size == 5000 and len(set(grid.hashes)) == 5000
    assert np.all(np.diff(grid.axes[0].values) > 0)


def test_a_kind_cannot_name_a_field_like_an_axis_or_a_dataset():
    for bad in ("shear_modulus_kPa", "relative_variation", "amplitude", "status", "x_error"):
        fields = (schema.Field(bad, "1", "clash", error_key=bad),) + (
            (schema.Field("x", "1", "x", error_key="x"),) if bad == "x_error" else ())
        with pytest.raises(ValueError, match="bad or repeated field names"):
            kinds.register_kind(kinds.Kind("clash", "test", lambda p: {}, _schema(*fields)))
    assert "clash" not in kinds.KINDS
