"""``softdrop sweep --energy``: the functional every point minimises, overriding the grid's
``[model] energy``; checked before any work, recorded in the output, and a journal of another
functional is not resumed (docs/model.md 7.1)."""

from __future__ import annotations

import json

import h5py
import numpy as np
import pytest

import softdrop_cli as sd
from softdrop_cli.schema import ENERGY_FUNCTIONAL_CODES
from softdrop_cli.sweep.grid import load_grid, parse_grid

from robust_common import GRID, grid_dir, invoke, no_run, scene_file  # noqa: F401

TWO_POINTS = GRID.replace("[1.0, 2.0, 4.0]", "[1.0, 2.0]")


def test_a_bad_energy_is_refused_before_any_work(grid_dir, no_run):
    res = invoke("sweep", "grid.toml", "--out", "r.h5", "--energy", "free-energy")
    assert res.exit_code == 2
    assert "--energy free-energy" in res.output
    assert "paper, free_energy, deformed_arc" in res.output
    assert not (grid_dir / "r.h5").exists() and not (grid_dir / "r.h5.journal").exists()
    with pytest.raises(sd.ConfigError, match="--energy nope"):
        load_grid(grid_dir / "grid.toml", energy="nope")


def test_the_option_is_the_grid_files_model_energy():
    """Oracle: a grid file with [model] energy = "deformed_arc" -- the same points (hashes)
    and grid hash as the option on the file without it; a different functional changes both."""
    opt = parse_grid(TWO_POINTS, "g.toml", energy="deformed_arc")
    in_file = parse_grid(TWO_POINTS + '[model]\nenergy = "deformed_arc"\n', "g.toml")
    over = parse_grid(TWO_POINTS + '[model]\nenergy = "free_energy"\n', "g.toml",
                      energy="deformed_arc")
    paper = parse_grid(TWO_POINTS, "g.toml")
    assert opt.hashes == in_file.hashes == over.hashes and opt.grid_hash == in_file.grid_hash
    assert not set(paper.hashes) & set(opt.hashes) and paper.grid_hash != opt.grid_hash
    assert (opt.energy_functional, opt.energy_option) == ("deformed_arc", "deformed_arc")
    assert (in_file.energy_functional, in_file.energy_option) == ("deformed_arc", "")
    assert opt.point(0)["scene"]["model"]["energy"] == "deformed_arc"


def test_sweep_under_the_deformed_arc_is_recorded_and_not_resumed_under_another(grid_dir):
    """The sweep's angles are those of a direct equilibrium under the deformed arc (to the
    solver's error at tolerance 1e-3) and differ from the paper's (93.36 against 96.39 deg at
    1 kPa, docs/model.md 7.1); the file says which functional; resuming with --energy paper is
    refused naming both, and --force starts over under the paper's functional."""
    (grid_dir / "grid.toml").write_text(TWO_POINTS)
    res = invoke("sweep", "grid.toml", "--out", "r.h5", "--workers", "1",
                 "--energy", "deformed_arc")
    assert res.exit_code == 0, res.output
    with h5py.File("r.h5") as f:
        assert f.attrs["energy_functional"] == "deformed_arc"
        assert f.attrs["energy_option"] == "deformed_arc"
        assert json.loads(f.attrs["config_resolved_json"])["scene"]["model"]["energy"] == "deformed_arc"
    assert "energy    deformed_arc (softdrop sweep --energy)" in invoke("show", "r.h5").output
    ds = sd.open_sweep("r.h5")
    assert list(ds["energy_functional"].values) == [ENERGY_FUNCTIONAL_CODES["deformed_arc"]] * 2
    base = sd.load_scene(scene_file(grid_dir))          # the grid's scene, one point
    for i, g in enumerate((1.0, 2.0)):
        direct = sd.equilibrium(base.replace(shear_modulus_kPa=g), energy="deformed_arc")
        got = float(ds["theta_left_deg"].values[i])
        err = float(ds["theta_left_deg_error"].values[i]) + direct.errors()["theta_left_deg"]
        assert abs(got - direct.values()["theta_left_deg"]) <= err + 1e-9
    paper = sd.equilibrium(base, energy="paper").values()["theta_left_deg"]
    assert abs(float(ds["theta_left_deg"].values[0]) - paper) > 1.0

    res = invoke("sweep", "grid.toml", "--out", "r.h5", "--workers", "1", "--resume",
                 "--energy", "paper")
    assert res.exit_code == 2
    assert "'deformed_arc'" in res.output and "'paper'" in res.output and "--force" in res.output
    res = invoke("sweep", "grid.toml", "--out", "r.h5", "--workers", "1", "--force")
    assert res.exit_code == 0, res.output
    with h5py.File("r.h5") as f:
        assert (f.attrs["energy_functional"], f.attrs["energy_option"]) == ("paper", "")
    ds = sd.open_sweep("r.h5")
    assert float(ds["theta_left_deg"].values[0]) == pytest.approx(paper, abs=1e-3)
    assert np.all(ds["energy_functional"].values == ENERGY_FUNCTIONAL_CODES["paper"])
