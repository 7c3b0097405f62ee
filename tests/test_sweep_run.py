"""Running sweeps with the real static solver: workers, determinism, failures, worker deaths,
the journal and resume, the lock, the HDF5 layout (read back with xarray) and ``softdrop show``.

Grids are small (12 points) and loose (numerics.tolerance = 1e-4, ~0.1-0.3 s per point).
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import h5py
import numpy as np
import pytest
from typer.testing import CliRunner

from softdrop_cli import cli
from softdrop_cli.sweep import kinds
from softdrop_cli.sweep.grid import parse_grid
from softdrop_cli.sweep.journal import Lock, read_journal
from softdrop_cli.sweep.runner import (
    SweepInputError,
    execute,
    open_backend,
    run_point,
    run_sweep,
)

import sweep_faults

cli_runner = CliRunner()

GRID = """\
[sweep]
kind = "scene"
name = "small"

[substrate]
thickness_um = 50.0
shear_modulus_kPa = [0.5, 1.0, 2.0]
surface_energy_mN_m = { start = 20, stop = 50, num = 4 }

[droplet]
area_um2 = 1884.9556
surface_tension_mN_m = 64.0

[numerics]
tolerance = 1e-4
"""
N_POINTS = 12


def invoke(*args: str):
    result = cli_runner.invoke(cli.app, list(args))
    assert "Traceback" not in result.output
    return result


def datasets(path: Path) -> dict[str, np.ndarray]:
    """Everything in the kind's group except the per-point timing."""
    with h5py.File(path, "r") as h5:
        grp = h5["scene"]
        out = {}
        for name, ds in grp.items():
            if name == "wall_time_s":
                continue
            out[name] = ds.asstr()[()] if ds.dtype.kind == "O" else ds[()]
        return out


def assert_same_results(a: Path, b: Path) -> None:
    """Bitwise equal results (NaN == NaN), same statuses and messages."""
    da, db = datasets(a), datasets(b)
    assert da.keys() == db.keys()
    for name in da:
        x, y = np.asarray(da[name]), np.asarray(db[name])
        if x.dtype.kind == "f":
            assert x.shape == y.shape and x.tobytes() == y.tobytes(), name
        else:
            assert np.array_equal(x, y), name


@pytest.fixture(scope="module")
def grid_file(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("grid") / "small.toml"
    path.write_text(GRID)
    return path


@pytest.fixture(scope="module")
def reference(grid_file, tmp_path_factory) -> Path:
    """An uninterrupted run, 2 loky workers (the default)."""
    out = tmp_path_factory.mktemp("ref") / "ref.h5"
    result = invoke("sweep", str(grid_file), "--out", str(out))
    assert result.exit_code == 0, result.output
    return out


# --------------------------------------------------------------------------- basics


def test_sweep_cli_reports_and_writes(reference, grid_file):
    assert reference.is_file()
    journal = read_journal(reference.with_name(reference.name + ".journal"))
    assert journal.header["n_points"] == N_POINTS and not journal.torn
    assert len(journal.points) == N_POINTS
    assert {r["status"] for r in journal.points} == {"ok"}
    assert not reference.with_name(reference.name + ".lock").exists()
    with h5py.File(reference, "r") as h5:
        a = h5.attrs
        assert a["softdrop_format"] == "softdrop-sweep/1"
        assert a["complete"] == 1 and a["n_done"] == N_POINTS and a["n_failed"] == 0
        assert a["grid_text"] == GRID
        assert a["grid_hash"] == parse_grid(GRID, str(grid_file)).grid_hash
        resolved = json.loads(a["config_resolved_json"])
        assert resolved["scene"]["substrate"]["shear_modulus_kPa"] == [0.5, 1.0, 2.0]
        for key in ("softdrop_version", "numpy_version", "scipy_version", "h5py_version",
                    "hdf5_version", "pyfftw_version", "fftw_version", "host", "started_utc",
                    "finished_utc", "fft_backend", "fft_effort"):
            assert str(a[key]), key
        assert a["fft_effort"] == "estimate" and a["workers"] == 2 and a["backend"] == "loky"
        assert a["started_utc"] <= a["finished_utc"]
        grp = h5["scene"]
        assert grp["theta_left_deg"].shape == (3, 4)
        assert grp["theta_left_deg"].attrs["units"] == "deg"
        assert grp["energy_total_J_m_error"].attrs["units"] == "J/m"
        assert np.all(grp["status"][()] == 1)
        assert np.all(np.isfinite(grp["theta_left_deg"][()]))
        assert np.all(grp["wall_time_s"][()] > 0)


def test_xarray_opens_the_file(reference):
    xr = pytest.importorskip("xarray")
    with xr.open_dataset(reference, group="scene", engine="h5netcdf") as ds:
        assert dict(ds.sizes) == {"shear_modulus_kPa": 3, "surface_energy_mN_m": 4}
        assert list(ds["shear_modulus_kPa"].values) == [0.5, 1.0, 2.0]
        assert list(ds["surface_energy_mN_m"].values) == [20.0, 30.0, 40.0, 50.0]
        assert ds["surface_energy_mN_m"].attrs["units"] == "mN/m"
        th = ds["theta_left_deg"]
        assert th.dims == ("shear_modulus_kPa", "surface_energy_mN_m")
        assert th.attrs["units"] == "deg" and th.attrs["long_name"] == "left contact angle"
        assert ds["status"].attrs["flag_meanings"].split()[:4] == ["pending", "ok", "failed",
                                                                   "not_converged"]
        assert str(ds["message"].values[0, 0]).startswith("converged")
        # selection by coordinate value works and matches h5py
        v = float(th.sel(shear_modulus_kPa=1.0, surface_energy_mN_m=30.0))
        with h5py.File(reference, "r") as h5:
            assert v == h5["scene/theta_left_deg"][1, 1]
        # physics sanity (not a physics test): a stiffer layer pulls less, angles stay in (0, 180)
        assert np.all((th.values > 0) & (th.values < 180))


def test_one_worker_gives_bitwise_the_numbers_of_two(reference, grid_file, tmp_path):
    out = tmp_path / "one.h5"
    result = invoke("sweep", str(grid_file), "--out", str(out), "--workers", "1")
    assert result.exit_code == 0, result.output
    assert_same_results(reference, out)


def test_show_summarises(reference):
    result = invoke("show", str(reference))
    assert result.exit_code == 0, result.output
    assert 'sweep "small" (kind scene), complete' in result.stdout
    assert "3 x 4 = 12 points" in result.stdout
    assert "shear_modulus_kPa" in result.stdout and "12 ok" in result.stdout
    result = invoke("show", str(reference), "--json")
    summary = json.loads(result.stdout)
    assert summary["status_counts"]["ok"] == N_POINTS
    assert [a["name"] for a in summary["axes"]] == ["shear_modulus_kPa", "surface_energy_mN_m"]
    assert summary["timing"]["points_timed"] == N_POINTS
    assert invoke("show", str(reference.parent / "none.h5")).exit_code == 2


def test_progress_lines_without_a_terminal(grid_file, tmp_path):
    out = tmp_path / "p.h5"
    result = invoke("sweep", str(grid_file), "--out", str(out), "--progress-every", "0")
    assert result.exit_code == 0
    lines = [ln for ln in result.stderr.splitlines() if "points (" in ln]
    assert len(lines) >= 2 and "points/s" in lines[0]
    assert lines[-1].startswith(f"small: {N_POINTS}/{N_POINTS} points (100 %)")
    assert "\x1b[" not in result.stderr  # no terminal control codes in logs


def test_run_point_is_importable_and_never_raises():
    import pickle

    assert pickle.loads(pickle.dumps(run_point)) is run_point
    grid = parse_grid(GRID, "small.toml")
    res = run_point(grid.point(0))
    assert res["status"] == "ok" and res["index"] == 0 and res["hash"] == grid.hashes[0]
    assert res["wall_time_s"] > 0 and math.isfinite(res["theta_left_deg"])
    bad = dict(grid.point(0), kind="threshold")        # a uniform scene has no threshold
    res = run_point(bad)
    assert res["status"] == "failed" and "needs a [gradient]" in res["message"]
    unknown = dict(grid.point(0), kind="no-such-kind")
    res = run_point(unknown)
    assert res["status"] == "failed" and "not allowed" in res["message"]


def test_workers_run_with_one_blas_thread(tmp_path):
    grid = parse_grid(GRID, "small.toml")
    backend = open_backend("loky", 2, None)
    seen = []
    execute([0, 1], grid.point, backend=backend,
            on_result=lambda res, attempt: seen.append(res) and False,
            point_fn=sweep_faults.faulty(report_threads=True))
    assert len(seen) == 2
    for res in seen:
        info = eval(res["message"])  # noqa: S307 - our own repr
        assert set(info["env"].values()) == {"1"}
        assert info["blas"] in ([], [1])


# --------------------------------------------------------------------------- failures


def test_a_failing_point_is_recorded_and_the_sweep_goes_on(reference, tmp_path):
    grid = parse_grid(GRID, "small.toml")
    out = tmp_path / "f.h5"
    report = run_sweep(grid, out, point_fn=sweep_faults.faulty(**{"raise": [5]}))
    assert report.counts["failed"] == 1 and report.counts["ok"] == N_POINTS - 1
    assert report.exit_code == 1
    with h5py.File(out, "r") as h5:
        status = h5["scene/status"][()].reshape(-1)
        assert status[5] == kinds.STATUS_CODE["failed"]
        assert np.all(np.delete(status, 5) == 1)
        msg = h5["scene/message"].asstr()[()].reshape(-1)[5]
        assert "ValueError: injected failure at point 5" in msg
        assert np.isnan(h5["scene/theta_left_deg"][()].reshape(-1)[5])
        assert h5.attrs["n_failed"] == 1
    # the other points are the reference's numbers
    ref, got = datasets(reference), datasets(out)
    keep = np.arange(N_POINTS) != 5
    for name in ("theta_left_deg", "energy_total_J_m"):
        assert np.array_equal(ref[name].reshape(-1)[keep], got[name].reshape(-1)[keep])


def test_fail_fast_stops_and_resume_continues(tmp_path):
    grid = parse_grid(GRID, "small.toml")
    out = tmp_path / "ff.h5"
    report = run_sweep(grid, out, workers=1, fail_fast=True,
                       point_fn=sweep_faults.faulty(**{"raise": [0]}))
    assert report.stopped_early and report.exit_code == 1
    assert report.counts["failed"] == 1 and report.counts["pending"] > 0
    with h5py.File(out, "r") as h5:
        assert h5.attrs["complete"] == 0 and h5.attrs["finished_utc"] == ""
        assert np.sum(h5["scene/status"][()] == 0) == report.counts["pending"]
    report = run_sweep(grid, out, resume=True)
    assert report.counts["pending"] == 0 and report.counts["failed"] == 1  # not recomputed
    assert report.n_resumed == N_POINTS - report.n_computed


def test_a_dead_worker_costs_only_its_points(tmp_path):
    grid = parse_grid(GRID, "small.toml")
    out = tmp_path / "k.h5"
    report = run_sweep(grid, out, point_fn=sweep_faults.faulty(
        kill_once=[3], kill_always=[8], dir=str(tmp_path)))
    assert any("a worker died" in e for e in report.events)
    assert report.counts["ok"] == N_POINTS - 1 and report.counts["failed"] == 1
    journal = read_journal(out.with_name(out.name + ".journal"))
    by_index = {r["index"]: r for r in journal.points}
    assert len(journal.points) == N_POINTS  # one record per point
    assert by_index[3]["status"] == "ok" and by_index[3]["attempt"] == 2
    assert by_index[8]["status"] == "failed"
    assert "worker process died twice" in by_index[8]["message"]
    assert "SIGKILL" in by_index[8]["message"]


# --------------------------------------------------------------------------- journal, resume, lock


def test_torn_last_journal_line_is_recomputed_only(reference, grid_file, tmp_path):
    out = tmp_path / "t.h5"
    journal_file = out.with_name(out.name + ".journal")
    ref_journal = reference.with_name(reference.name + ".journal").read_bytes()
    lines = ref_journal.splitlines(keepends=True)
    # a crash after 7 points, in the middle of writing the 8th line
    journal_file.write_bytes(b"".join(lines[:8]) + lines[8][: len(lines[8]) // 2])
    result = invoke("sweep", str(grid_file), "--out", str(out), "--resume")
    assert result.exit_code == 0, result.output
    assert "torn last line" in result.stderr
    contents = read_journal(journal_file)
    assert not contents.torn and contents.n_resumes == 1
    assert len(contents.points) == N_POINTS
    assert len({r["hash"] for r in contents.points}) == N_POINTS
    assert_same_results(reference, out)


def test_resume_of_a_finished_sweep_computes_nothing(reference, grid_file, tmp_path):
    out = tmp_path / "r.h5"
    for suffix in ("", ".journal"):
        Path(str(out) + suffix).write_bytes(Path(str(reference) + suffix).read_bytes())
    result = invoke("sweep", str(grid_file), "--out", str(out), "--resume")
    assert result.exit_code == 0, result.output
    assert "computed 0" in result.stdout and f"({N_POINTS} from the journal)" in result.stdout
    assert len(read_journal(Path(str(out) + ".journal")).points) == N_POINTS
    assert_same_results(reference, out)


def test_resume_refuses_another_grid(reference, tmp_path):
    out = tmp_path / "m.h5"
    for suffix in ("", ".journal"):
        Path(str(out) + suffix).write_bytes(Path(str(reference) + suffix).read_bytes())
    other = tmp_path / "other.toml"
    other.write_text(GRID.replace("tolerance = 1e-4", "tolerance = 2e-4"))
    before = Path(str(out) + ".journal").read_bytes()
    result = invoke("sweep", str(other), "--out", str(out), "--resume")
    assert result.exit_code == 2
    assert "recorded for a different grid or configuration" in result.stderr
    assert Path(str(out) + ".journal").read_bytes() == before
    # --force starts over (the old file stays until the new one replaces it)
    grid = parse_grid(other.read_text(), str(other))
    with pytest.raises(SweepInputError, match="exclude each other"):
        run_sweep(grid, out, resume=True, force=True)


def test_a_second_writer_is_refused(grid_file, tmp_path):
    out = tmp_path / "l.h5"
    with Lock(out):
        result = invoke("sweep", str(grid_file), "--out", str(out))
        assert result.exit_code == 2
        assert "another softdrop sweep is writing it" in result.stderr
        assert f"pid {__import__('os').getpid()}" in result.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == []


def test_force_replaces_output_and_journal(reference, grid_file, tmp_path):
    out = tmp_path / "o.h5"
    out.write_text("old")
    Path(str(out) + ".journal").write_text("old")
    result = invoke("sweep", str(grid_file), "--out", str(out), "--force")
    assert result.exit_code == 0, result.output
    assert_same_results(reference, out)
    assert len(read_journal(Path(str(out) + ".journal")).points) == N_POINTS


# --------------------------------------------------------------------------- dask


def test_dask_local_cluster_equals_loky(reference, grid_file, tmp_path):
    pytest.importorskip("distributed")
    out = tmp_path / "dask.h5"
    result = invoke("sweep", str(grid_file), "--out", str(out), "--backend", "dask",
                    "--workers", "2")
    assert result.exit_code == 0, result.output
    assert_same_results(reference, out)
    with h5py.File(out, "r") as h5:
        assert h5.attrs["backend"] == "dask"


def test_dask_scheduler_address(reference, grid_file, tmp_path):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, host="127.0.0.1",
                                  dashboard_address=None, processes=True) as cluster:
        assert cluster.scheduler_address.startswith("tcp://127.0.0.1:")
        out = tmp_path / "sched.h5"
        result = invoke("sweep", str(grid_file), "--out", str(out), "--backend", "dask",
                        "--scheduler", cluster.scheduler_address)
        assert result.exit_code == 0, result.output
    assert_same_results(reference, out)


def test_unreachable_scheduler_is_bad_input(grid_file, tmp_path, monkeypatch):
    pytest.importorskip("distributed")
    out = tmp_path / "x.h5"
    result = invoke("sweep", str(grid_file), "--out", str(out), "--backend", "dask",
                    "--scheduler", "tcp://127.0.0.1:9", "--scheduler-timeout", "1")
    assert result.exit_code == 2
    assert "cannot connect to the dask scheduler at tcp://127.0.0.1:9" in result.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == []


# --------------------------------------------------------------------------- graded grids


def test_relative_variation_sweep_stores_the_amplitudes(tmp_path):
    xr = pytest.importorskip("xarray")
    text = GRID.replace("[0.5, 1.0, 2.0]", "1.0").replace(
        "{ start = 20, stop = 50, num = 4 }", "[30.0, 40.0]") + (
        '\n[gradient]\nproperty = "surface_energy"\nrelative_variation = [0.0, 0.2]\n')
    grid = parse_grid(text, "graded.toml")
    out = tmp_path / "g.h5"
    report = run_sweep(grid, out)
    assert report.counts["ok"] + report.counts["failed"] == 4
    with xr.open_dataset(out, group="scene", engine="h5netcdf") as ds:
        assert ds["amplitude"].dims == ("surface_energy_mN_m", "relative_variation")
        assert ds["amplitude"].attrs["units"] == "mN/m"
        assert ds["amplitude"].values.tolist() == [[0.0, 0.2 * 30.0], [0.0, 0.2 * 40.0]]
        assert ds["relative_variation"].attrs["units"] == "1"
