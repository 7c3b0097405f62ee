"""Crash safety: ``softdrop sweep`` killed with SIGKILL at random points, several times, then
resumed, gives the results of an uninterrupted run, computes no finished point again, and its
output opens after every kill.

The sweep runs as a real subprocess (its own session, so the kill takes its loky workers too,
as a machine crash or the OOM killer would) and writes a checkpoint after every point, so that
kills also land in the middle of HDF5 writes.
"""

from __future__ import annotations

import os
import random
import signal
import subprocess
import sys
import time
from pathlib import Path

import h5py
import pytest
from typer.testing import CliRunner

from softdrop_cli import cli
from softdrop_cli.sweep.journal import read_journal

from test_sweep_run import assert_same_results

GRID = """\
[sweep]
kind = "scene"
name = "kill"

[substrate]
thickness_um = 50.0
shear_modulus_kPa = [0.5, 1.0, 2.0, 4.0]
surface_energy_mN_m = { start = 20, stop = 45, num = 6 }

[droplet]
area_um2 = 1884.9556
surface_tension_mN_m = 64.0

[numerics]
tolerance = 1e-4
"""
N_POINTS = 24
KILLS = 4


def _points_in_journal(path: Path) -> int:
    try:
        return max(0, path.read_bytes().count(b'"type":"point"'))
    except FileNotFoundError:
        return 0


def _check_opens(out: Path) -> None:
    """The output, if there is one, is a whole HDF5 file (never a half-written one)."""
    if not out.exists():
        return
    with h5py.File(out, "r") as h5:
        assert h5.attrs["softdrop_format"] == "softdrop-sweep/1"
        assert h5["scene/theta_left_deg"].shape == (4, 6)
    xr = pytest.importorskip("xarray")
    with xr.open_dataset(out, group="scene", engine="h5netcdf") as ds:
        assert ds.sizes["surface_energy_mN_m"] == 6


def test_sigkill_at_random_points_then_resume(tmp_path):
    seed = int(os.environ.get("SOFTDROP_TEST_SEED", random.randrange(2**32)))
    rng = random.Random(seed)
    note = f"(SOFTDROP_TEST_SEED={seed} reproduces the kill points)"
    grid = tmp_path / "kill.toml"
    grid.write_text(GRID)

    ref = tmp_path / "ref.h5"
    result = CliRunner().invoke(cli.app, ["sweep", str(grid), "--out", str(ref)])
    assert result.exit_code == 0, result.output

    out = tmp_path / "out.h5"
    journal = Path(str(out) + ".journal")
    cmd = [sys.executable, "-m", "softdrop_cli.cli", "sweep", str(grid), "--out", str(out),
           "--checkpoint-every", "0"]
    finished_before: set[str] = set()
    kills = 0
    for attempt in range(KILLS):
        # kill once at least `target` points are in the journal, plus a random few ms
        target = rng.randint(len(finished_before) + 1, N_POINTS - 1) if \
            len(finished_before) + 1 < N_POINTS else N_POINTS
        proc = subprocess.Popen(cmd + (["--resume"] if attempt else []), start_new_session=True,
                                stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        deadline = time.monotonic() + 60
        while proc.poll() is None and _points_in_journal(journal) < target:
            assert time.monotonic() < deadline, f"sweep did not progress {note}"
            time.sleep(0.005)
        time.sleep(rng.uniform(0.0, 0.05))
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            kills += 1
        proc.wait(timeout=30)
        stderr = proc.stderr.read().decode()
        proc.stderr.close()
        assert "Traceback" not in stderr, stderr

        _check_opens(out)
        contents = read_journal(journal)  # a torn last line is tolerated
        hashes = [r["hash"] for r in contents.points]
        assert len(hashes) == len(set(hashes)), f"a finished point was computed again {note}"
        assert finished_before <= set(hashes)
        finished_before = set(hashes)
        if len(finished_before) == N_POINTS:
            break
    assert kills >= 1, note

    proc = subprocess.run(cmd + ["--resume"], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    contents = read_journal(journal)
    hashes = [r["hash"] for r in contents.points]
    assert len(hashes) == N_POINTS and len(set(hashes)) == N_POINTS, note  # nothing twice
    assert set(hashes) >= finished_before
    _check_opens(out)
    assert_same_results(ref, out)
    leftovers = sorted(p.name for p in tmp_path.iterdir()
                       if p.name not in {"kill.toml", "ref.h5", "ref.h5.journal", "out.h5",
                                         "out.h5.journal"})
    assert leftovers == [], f"stale files {leftovers} {note}"
