"""Shared pieces of the sweep robustness tests: a tiny uniform grid at loose tolerance
(numerics.tolerance = 1e-3: ~0.1 s per point), and fixtures."""

from __future__ import annotations

import textwrap
from pathlib import Path

import pytest
from typer.testing import CliRunner

from softdrop_cli import cli
from softdrop_cli.sweep import runner as sweep_runner

cli_runner = CliRunner()
TESTS = Path(__file__).resolve().parent

GRID = """\
[sweep]
kind = "scene"
name = "robust"

[substrate]
thickness_um = 50.0
shear_modulus_kPa = [1.0, 2.0, 4.0]
surface_energy_mN_m = 40.0

[droplet]
area_um2 = 1884.9556
surface_tension_mN_m = 64.0

[numerics]
tolerance = 1e-3
"""
N_POINTS = 3


def invoke(*args: str):
    result = cli_runner.invoke(cli.app, list(args))
    assert "Traceback" not in result.output
    return result


def listing(path: Path) -> list[str]:
    return sorted(p.name for p in path.iterdir())


def scene_file(directory: Path, **values: float) -> Path:
    """A uniform scene (the paper's, tolerance 1e-3) with some values replaced."""
    base = {"thickness_um": 50.0, "surface_tension_mN_m": 64.0}
    base.update(values)
    path = directory / "s.toml"
    path.write_text(textwrap.dedent(f"""\
        [substrate]
        thickness_um = {base['thickness_um']!r}
        shear_modulus_kPa = 1.0
        surface_energy_mN_m = 40.0
        [droplet]
        area_um2 = 1884.9556
        surface_tension_mN_m = {base['surface_tension_mN_m']!r}
        [numerics]
        tolerance = 1e-3
        """))
    return path


@pytest.fixture
def no_run(monkeypatch):
    def forbidden(*args, **kwargs):
        raise AssertionError("run_sweep must not be called: the input is refused before work")

    monkeypatch.setattr(sweep_runner, "run_sweep", forbidden)


@pytest.fixture
def grid_dir(tmp_path, monkeypatch) -> Path:
    monkeypatch.chdir(tmp_path)
    Path("grid.toml").write_text(GRID)
    return tmp_path


@pytest.fixture(scope="module")
def reference(tmp_path_factory) -> Path:
    """An uninterrupted run of GRID (2 loky workers)."""
    d = tmp_path_factory.mktemp("robust-ref")
    (d / "grid.toml").write_text(GRID)
    out = d / "ref.h5"
    result = invoke("sweep", str(d / "grid.toml"), "--out", str(out))
    assert result.exit_code == 0, result.output
    return out
