"""Bounded resources and a cluster that fails fast: ``--workers`` capped at the usable cores,
no worker outlives its sweep (even a SIGKILLed one), a dask scheduler address is checked for
its form, an answer and a worker within ``--scheduler-timeout``: exit 2, one line, no hang.
"""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import textwrap
import threading
import time
from pathlib import Path

import h5py
import pytest

from softdrop_cli.sweep.runner import usable_cores

from robust_common import GRID, TESTS, grid_dir, invoke, listing, no_run  # noqa: F401

def test_workers_are_capped_at_the_usable_cores(grid_dir):
    result = invoke("sweep", "grid.toml", "--out", "out.h5", "--workers", "1000")
    assert result.exit_code == 0, result.output
    cores = usable_cores()
    assert f"--workers 1000 capped at the {cores} usable cores" in result.stderr
    with h5py.File("out.h5", "r") as h5:
        assert h5.attrs["workers"] == cores


def _children(pid: int) -> list[int]:
    kids = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                stat = (entry / "stat").read_text()
            except OSError:
                continue
            if int(stat.rsplit(")", 1)[1].split()[1]) == pid:
                kids.append(int(entry.name))
    return kids


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


@pytest.mark.skipif(not Path("/proc").is_dir(), reason="needs /proc (Linux)")
@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGTERM])
def test_workers_die_with_their_parent(tmp_path, sig):
    script = textwrap.dedent(f"""
        import sys
        sys.path.insert(0, {str(TESTS)!r})
        import sweep_faults
        from softdrop_cli.sweep.grid import parse_grid
        from softdrop_cli.sweep.runner import run_sweep
        grid = parse_grid(open({str(tmp_path / 'grid.toml')!r}).read(), "grid.toml")
        run_sweep(grid, {str(tmp_path / 'out.h5')!r}, workers=2,
                  point_fn=sweep_faults.faulty(sleep=60))
    """)
    (tmp_path / "grid.toml").write_text(GRID)
    proc = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + 60
        workers: list[int] = []
        while len(workers) < 2:
            assert time.monotonic() < deadline and proc.poll() is None, "no workers started"
            time.sleep(0.1)
            workers = [k for k in _children(proc.pid)
                       if "popen_loky" in Path(f"/proc/{k}/cmdline").read_text()]
        time.sleep(0.5)                     # the workers are computing (sleeping) now
        proc.send_signal(sig)
        proc.wait(timeout=10)
        deadline = time.monotonic() + 5
        while any(_alive(w) for w in workers) and time.monotonic() < deadline:
            time.sleep(0.05)
        assert not [w for w in workers if _alive(w)], "workers outlived their sweep"
    finally:
        if proc.poll() is None:
            proc.kill()
        for w in _children(proc.pid):      # only if the test failed: our own orphans
            os.kill(w, signal.SIGKILL)


def _sweep_subprocess(tmp_path: Path, *args: str, timeout: float = 60):
    (tmp_path / "grid.toml").write_text(GRID)
    t0 = time.monotonic()
    proc = subprocess.run([sys.executable, "-m", "softdrop_cli.cli", "sweep", "grid.toml",
                           "--out", "out.h5", *args], cwd=tmp_path, capture_output=True,
                          text=True, timeout=timeout)
    return proc, time.monotonic() - t0


@pytest.mark.parametrize("address", ["not an address", "tcp://127.0.0.1", "ftp://host:80",
                                     "tcp://127.0.0.1:99999"])
def test_a_malformed_scheduler_address_is_refused_at_once(grid_dir, no_run, address):
    result = invoke("sweep", "grid.toml", "--out", "out.h5", "--backend", "dask",
                    "--scheduler", address)
    assert result.exit_code == 2
    assert result.stderr.startswith(f"softdrop: error: --scheduler {address!r}:")
    assert listing(grid_dir) == ["grid.toml"]


def test_a_listener_that_never_speaks_dask_fails_fast(tmp_path):
    pytest.importorskip("distributed")
    server = socket.socket()
    server.bind(("127.0.0.1", 0))
    server.listen(8)
    port = server.getsockname()[1]
    held = []
    stop = threading.Event()

    def accept():
        server.settimeout(0.2)
        while not stop.is_set():
            try:
                held.append(server.accept()[0])   # accept, then say nothing
            except OSError:
                pass

    thread = threading.Thread(target=accept, daemon=True)
    thread.start()
    try:
        address = f"tcp://127.0.0.1:{port}"
        proc, elapsed = _sweep_subprocess(tmp_path, "--backend", "dask", "--scheduler", address,
                                          "--scheduler-timeout", "1")
    finally:
        stop.set()
        thread.join()
        for c in held:
            c.close()
        server.close()
    assert proc.returncode == 2, proc.stderr
    assert proc.stderr.count("\n") == 1, proc.stderr         # one line, nothing else
    assert f"cannot connect to the dask scheduler at {address}: no answer within 1 s" in proc.stderr
    assert "Traceback" not in proc.stderr and "Exception ignored" not in proc.stderr
    assert elapsed < 20
    assert listing(tmp_path) == ["grid.toml"]


def test_a_scheduler_without_workers_is_refused(grid_dir):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=0, processes=True, host="127.0.0.1",
                                  dashboard_address=None) as cluster:
        result = invoke("sweep", "grid.toml", "--out", "out.h5", "--backend", "dask",
                        "--scheduler", cluster.scheduler_address, "--scheduler-timeout", "1")
    assert result.exit_code == 2
    assert f"the dask scheduler at {cluster.scheduler_address} has no workers" in result.stderr
    assert listing(grid_dir) == ["grid.toml"]
