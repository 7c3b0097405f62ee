"""Sweeps check before the compute whatever could fail after it: the grid's size (from the axis
lengths, before any array exists) and memory, the strings that go into HDF5.
"""

from __future__ import annotations

import time
import tracemalloc
from pathlib import Path

import pytest

from softdrop_cli import cli
from softdrop_cli.sweep import grid as sweep_grid
from softdrop_cli.sweep.grid import parse_grid

from robust_common import GRID, grid_dir, invoke, listing, no_run  # noqa: F401


def test_a_huge_range_is_refused_from_its_num_alone(grid_dir, no_run):
    Path("grid.toml").write_text(GRID.replace("[1.0, 2.0, 4.0]",
                                              "{ start = 0.5, stop = 1, num = 1000000000000 }"))
    tracemalloc.start()
    t0 = time.perf_counter()
    result = invoke("sweep", "grid.toml", "--out", "out.h5")
    elapsed = time.perf_counter() - t0
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert result.exit_code == 2
    assert "grid.toml:1: the grid has 1000000000000 points" in result.stderr
    assert "more than the limit of 100000" in result.stderr
    assert elapsed < 5 and peak < 50 * 2**20  # no axis was expanded
    assert listing(grid_dir) == ["grid.toml"]


@pytest.mark.parametrize("axes,max_points", [
    ('shear_modulus_kPa = { start = 0.5, stop = 1, num = 100000000 }', "1000000000"),
    ('shear_modulus_kPa = { start = 0.5, stop = 1, num = 10000 }\n'
     'surface_energy_mN_m = { start = 20, stop = 60, num = 10000 }', "1000000000"),
])
def test_a_grid_that_cannot_fit_in_memory_is_refused_at_once(grid_dir, no_run, monkeypatch,
                                                              axes, max_points):
    monkeypatch.setattr(sweep_grid, "memory_available_bytes", lambda: 4 * 2**30)
    text = GRID.replace("shear_modulus_kPa = [1.0, 2.0, 4.0]\nsurface_energy_mN_m = 40.0", axes)
    Path("grid.toml").write_text(text)
    t0 = time.perf_counter()
    result = invoke("sweep", "grid.toml", "--out", "out.h5", "--max-points", max_points)
    assert time.perf_counter() - t0 < 5
    assert result.exit_code == 2
    assert "grid.toml:1: the grid has 100000000 points" in result.stderr
    assert "more than the 4 GB of memory available" in result.stderr
    assert "KB per point" in result.stderr
    assert listing(grid_dir) == ["grid.toml"]


def test_big_grids_say_what_they_do_before_validating(grid_dir, no_run, monkeypatch):
    monkeypatch.setattr(cli, "VALIDATION_NOTE_POINTS", 1000)
    seen = []
    text = GRID.replace("[1.0, 2.0, 4.0]", "{ start = 0.5, stop = 5, num = 50 }").replace(
        "surface_energy_mN_m = 40.0", "surface_energy_mN_m = { start = 20, stop = 60, num = 100 }")
    grid = parse_grid(text, "grid.toml", progress=lambda done, total: seen.append((done, total)))
    assert seen[0] == (0, 5000) and seen[1:] == [(2000, 5000), (4000, 5000)]
    assert grid.size == 5000
    Path("grid.toml").write_text(text)
    result = invoke("sweep", "grid.toml", "--out", "out.h5", "--progress-every", "0")
    assert result.stderr.splitlines()[0] == ("grid.toml: 5000 points; validating every point "
                                             "before any work")
    assert "grid.toml: validated 2000/5000 points" in result.stderr


def test_a_nul_in_the_sweep_name_is_refused_before_any_work(grid_dir, no_run):
    Path("grid.toml").write_text(GRID.replace('name = "robust"', 'name = "a\\u0000b"'))
    result = invoke("sweep", "grid.toml", "--out", "out.h5")
    assert result.exit_code == 2
    assert result.stderr.startswith('softdrop: error: grid.toml:3: sweep.name = "a\\u0000b" is '
                                    "not allowed: must not contain control characters")
    assert listing(grid_dir) == ["grid.toml"]
