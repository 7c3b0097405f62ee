"""``softdrop sweep --resume --retry-failed``: points recorded as failed are computed again
(e.g. once a solver that was "not available yet" lands); finished points are not."""

from __future__ import annotations

import h5py
from typer.testing import CliRunner

from softdrop_cli import cli
from softdrop_cli.sweep.grid import parse_grid
from softdrop_cli.sweep.journal import read_journal
from softdrop_cli.sweep.runner import run_sweep

import sweep_faults

GRID = """\
[sweep]
kind = "scene"
name = "retry"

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


def test_retry_failed_recomputes_only_failed_points(tmp_path):
    grid = parse_grid(GRID, "retry.toml")
    out = tmp_path / "r.h5"
    first = run_sweep(grid, out, point_fn=sweep_faults.faulty(**{"raise": [1]}))
    assert first.counts["failed"] == 1 and first.counts["ok"] == 2
    again = run_sweep(grid, out, resume=True)                  # plain resume: nothing to do
    assert again.n_computed == 0 and again.counts["failed"] == 1
    fixed = run_sweep(grid, out, resume=True, retry_failed=True)
    assert fixed.n_computed == 1 and fixed.n_resumed == 2 and fixed.counts["ok"] == 3
    with h5py.File(out, "r") as h5:
        assert (h5["scene/status"][()] == 1).all()
    contents = read_journal(str(out) + ".journal")
    assert [p["status"] for p in contents.points].count("failed") == 1   # both records kept
    # the newest record counts on the next resume
    assert run_sweep(grid, out, resume=True).counts["ok"] == 3


def test_retry_failed_needs_resume(tmp_path):
    (tmp_path / "g.toml").write_text(GRID)
    res = CliRunner().invoke(cli.app, ["sweep", str(tmp_path / "g.toml"), "--out",
                                       str(tmp_path / "o.h5"), "--retry-failed"])
    assert res.exit_code == 2 and "--retry-failed needs --resume" in res.output
