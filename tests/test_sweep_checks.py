"""Sweeps check before the compute whatever could fail after it: the grid's size (from the axis
lengths, before any array exists) and memory, the strings that go into HDF5, the output's names
and writability, ``--out`` against the inputs; a final write that fails anyway keeps the journal
and ``--resume --journal`` writes the file elsewhere.
"""

from __future__ import annotations

import errno
import time
import tracemalloc
from pathlib import Path

import pytest

from softdrop_cli import cli
from softdrop_cli.sweep import grid as sweep_grid
from softdrop_cli.sweep import runner as sweep_runner
from softdrop_cli.sweep.grid import parse_grid
from softdrop_cli.sweep.journal import read_journal

from robust_common import GRID, N_POINTS, grid_dir, invoke, listing, no_run, reference, scene_file  # noqa: F401
from test_sweep_run import assert_same_results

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


@pytest.mark.parametrize("length", [242, 250, 300])
def test_an_out_name_too_long_for_the_temporary_name_is_refused(grid_dir, no_run, length):
    name = "x" * length
    result = invoke("sweep", "grid.toml", "--out", name)
    assert result.exit_code == 2
    assert "file name too long" in result.stderr and f"({length} bytes)" in result.stderr
    assert len(result.stderr.splitlines()) == 1
    assert listing(grid_dir) == ["grid.toml"]


@pytest.mark.parametrize("command", [["sweep", "grid.toml", "--out", "grid.toml", "--force"],
                                     ["sweep", "grid.toml", "--out", "./grid.toml", "--resume"],
                                     ["scene", "s.toml", "--out", "s.toml", "--force"]])
def test_out_is_never_an_input(grid_dir, no_run, command):
    scene = scene_file(grid_dir).read_text()
    result = invoke(*command)
    assert result.exit_code == 2
    assert command[1] in result.stderr and "input" in result.stderr
    assert Path("grid.toml").read_text() == GRID and Path("s.toml").read_text() == scene
    assert listing(grid_dir) == ["grid.toml", "s.toml"]


def test_a_failed_final_write_keeps_the_journal_and_resume_writes_elsewhere(reference, grid_dir,
                                                                             monkeypatch):
    real_write = sweep_runner.write_sweep_file
    calls = {"checkpoint": 0}

    def disk_full_at_the_end(path, **kw):
        if not kw.get("dry_run") and kw["meta"]["finished_utc"]:
            raise OSError(errno.ENOSPC, "No space left on device")
        if not kw.get("dry_run"):
            calls["checkpoint"] += 1
            raise OSError(errno.ENOSPC, "No space left on device")
        return real_write(path, **kw)

    monkeypatch.setattr(sweep_runner, "write_sweep_file", disk_full_at_the_end)
    result = invoke("sweep", "grid.toml", "--out", "out.h5", "--checkpoint-every", "0")
    assert result.exit_code == 1
    assert "a checkpoint of out.h5 could not be written" in result.stderr  # a note, once
    assert result.stderr.count("could not be written") == 1 and calls["checkpoint"] >= 1
    assert "cannot write out.h5: OSError: [Errno 28] No space left on device" in result.stderr
    assert (f"all {N_POINTS} finished points are kept in out.h5.journal" in result.stderr)
    assert "--resume --journal out.h5.journal --out OTHER.h5" in result.stderr
    assert listing(grid_dir) == ["grid.toml", "out.h5.journal"]  # no temporary file left
    kept = Path("out.h5.journal").read_bytes()
    assert len(read_journal("out.h5.journal").points) == N_POINTS

    monkeypatch.setattr(sweep_runner, "write_sweep_file", real_write)
    result = invoke("sweep", "grid.toml", "--resume", "--journal", "out.h5.journal",
                    "--out", "elsewhere.h5")
    assert result.exit_code == 0, result.output
    assert "computed 0" in result.stdout and f"({N_POINTS} from the journal)" in result.stdout
    assert_same_results(reference, grid_dir / "elsewhere.h5")
    assert Path("out.h5.journal").read_bytes() == kept           # the old journal is untouched
    assert len(read_journal("elsewhere.h5.journal").points) == N_POINTS
    # the new output continues from its own journal next time
    result = invoke("sweep", "grid.toml", "--resume", "--out", "elsewhere.h5")
    assert result.exit_code == 0 and "computed 0" in result.stdout
    # --journal of another grid is refused (grid hash), and an existing output is not replaced
    result = invoke("sweep", "grid.toml", "--resume", "--journal", "out.h5.journal",
                    "--out", "elsewhere.h5")
    assert result.exit_code == 2 and "elsewhere.h5: file exists" in result.stderr
    Path("other.toml").write_text(GRID.replace("tolerance = 1e-3", "tolerance = 2e-3"))
    result = invoke("sweep", "other.toml", "--resume", "--journal", "out.h5.journal",
                    "--out", "third.h5")
    assert result.exit_code == 2 and "recorded for a different grid" in result.stderr
    assert not Path("third.h5").exists() and not Path("third.h5.journal").exists()


def test_journal_option_needs_resume(grid_dir, no_run):
    result = invoke("sweep", "grid.toml", "--out", "o.h5", "--journal", "x.journal")
    assert result.exit_code == 2 and "--journal needs --resume" in result.stderr


def test_report_out_an_existing_directory_leaves_nothing_behind(grid_dir):
    (grid_dir / "figs").mkdir()
    result = invoke("report", "grid.toml", "--out", "figs")
    assert result.exit_code == 2
    assert result.stderr.startswith("softdrop: error: --out figs: is a directory")
    assert listing(grid_dir / "figs") == []


def test_report_write_failure_removes_its_temporary_file(tmp_path):
    from softdrop_cli import figdata, report

    target = tmp_path / "REPORT.md"
    target.mkdir()                       # os.replace onto a directory fails
    with pytest.raises(OSError):
        report.write_report(figdata.load([]), target)
    assert listing(tmp_path) == ["REPORT.md"]
