"""Bounded memory per solve: a scene whose grid this process cannot hold ends at once with a
clear "failed" status (the need estimated from its grid points, before any work), the estimate
bounds what a solve really takes, and sweep workers split the machine's memory between them."""

from __future__ import annotations

import json
import math
import re
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from softdrop_cli.numerics import memory
from softdrop_cli.physics.params import Gradient, StaticScene
from softdrop_cli.physics.statics import solve_equilibrium

AREA = 600 * math.pi * 1e-12


def near_rigid():
    """G = 1 MPa with a 30 % surface-energy gradient: 524288 points at tolerance 1e-3 (1.6
    million before the full model's fourth-order contact-line numerics)."""
    return StaticScene(50e-6, 1e6, 0.04, 1.0, AREA, 0.064,
                       Gradient("surface_energy", 0.3 * 0.04, 50e-6))


def test_a_scene_too_large_for_memory_fails_at_once_with_its_need(monkeypatch):
    monkeypatch.setattr(memory, "memory_available_bytes", lambda: 2**30)
    monkeypatch.delenv(memory.SOLVES_ENV, raising=False)
    st = solve_equilibrium(near_rigid(), tolerance=1e-3)
    assert st.status == "failed" and st.n_evaluations == 0
    found = re.search(r"needs (\d+) grid points, about ([\d.]+) GB of memory \(~8 KB per "
                      r"point\)", st.message)
    assert found, st.message
    points, need_gb = int(found.group(1)), float(found.group(2))
    assert points > 2**30 / 8192                   # beyond 1 GB at 8 KB per point
    assert need_gb == pytest.approx((points * 8192 + 200 * 2**20) / 2**30, abs=0.06)
    assert "more than the 1 GB this solve may use" in st.message
    assert "loosen numerics.tolerance" in st.message
    # the tightest tolerance (a power of ten) whose grid fits is named, with its grid: none
    # here (1e-2 does not fit in 1 GB either); with 4 GB, 1e-3 at tolerance 1e-4
    assert "which fit" not in st.message
    monkeypatch.setattr(memory, "memory_available_bytes", lambda: 4 * 2**30)
    st = solve_equilibrium(near_rigid(), tolerance=1e-4)
    looser = re.search(r"\(tolerance (\S+) needs (\d+) grid points, which fit", st.message)
    assert st.status == "failed" and looser, st.message
    tol, n_loose = float(looser.group(1)), int(looser.group(2))
    assert tol == pytest.approx(1e-3) and n_loose == points
    assert memory.memory_problem(n_loose, 8192, "x") is None
    # the scale that sets the spacing: the smaller tension at the contact lines (between 70 %
    # and 100 % of 40 mN/m at 30 %) over 2 G h = 100 N/m
    scale = re.search(r"the grid's spacing follows the elastocapillary length Upsilon/2G = "
                      r"(\S+) h", st.message)
    assert scale and 0.7 * 4e-4 <= float(scale.group(1)) <= 4e-4, st.message


def test_a_memory_failure_names_the_gradients_length_when_it_sets_the_grid(monkeypatch):
    """A stiffness gradient of L = 1 um on h = 50 um: the spacing follows L (0.02 h), not the
    elastocapillary length (Upsilon/2G = 0.08 h on 5 kPa)."""
    monkeypatch.setattr(memory, "memory_available_bytes", lambda: 2**30)
    monkeypatch.delenv(memory.SOLVES_ENV, raising=False)
    sc = StaticScene(50e-6, 5000.0, 0.04, 1.0, AREA, 0.064,
                     Gradient("shear_modulus", 0.3 * 5000.0, 1e-6))
    st = solve_equilibrium(sc, tolerance=1e-6)
    assert st.status == "failed" and st.n_evaluations == 0
    assert "the grid's spacing follows the gradient's length L = 0.02 h" in st.message, \
        st.message


def test_concurrent_solves_share_the_available_memory(monkeypatch):
    monkeypatch.setattr(memory, "memory_available_bytes", lambda: 10 * 2**30)
    need = 4 * 2**30 / 8192                         # points of ~4 GB at 8 KB each
    monkeypatch.setenv(memory.SOLVES_ENV, "2")
    assert memory.memory_problem(int(need), 8192, "x") is None            # 4.2 GB <= 5 GB
    monkeypatch.setenv(memory.SOLVES_ENV, "3")
    msg = memory.memory_problem(int(need), 8192, "x")                     # > 3.33 GB
    assert "shared by 3 concurrent solves" in msg and "run fewer workers" in msg
    monkeypatch.setattr(memory, "memory_available_bytes", lambda: None)
    assert memory.memory_problem(10**12, 8192, "x") is None               # unknown: no refusal


def _worker_solves():
    import os

    return os.environ.get(memory.SOLVES_ENV)


@pytest.mark.parametrize("workers,expected", [(2, "2"), (1, "1")])
def test_sweep_workers_know_how_many_solves_share_the_machine(workers, expected):
    from joblib import delayed

    from softdrop_cli.sweep.runner import _Backend

    cfg, par = _Backend("loky", workers).parallel(None)
    with cfg:
        seen = set(par(delayed(_worker_solves)() for _ in range(4)))
    assert seen == {expected}


# peak resident memory of this process image: VmHWM (ru_maxrss would carry the high-water mark
# of the parent that forked it across exec: a test worker that ran a big solve before)
_PEAK = textwrap.dedent("""
    import json, math, sys

    def hwm():
        with open("/proc/self/status") as fh:
            return next(int(l.split()[1]) * 1024 for l in fh if l.startswith("VmHWM:"))

    from softdrop_cli.physics.params import Gradient, StaticScene
    from softdrop_cli.physics.statics import _Problem, solve_equilibrium
    kind, g_pa, tol = sys.argv[1], float(sys.argv[2]), float(sys.argv[3])
    grad = None if kind == "uniform" else Gradient("surface_energy", 0.3 * 0.04, 50e-6)
    scene = StaticScene(50e-6, g_pa, 0.04, 1.0, 600 * math.pi * 1e-12, 0.064, grad)
    problem = _Problem(scene, tol, None, "full")       # imports, plans: the base
    before = hwm()
    st = solve_equilibrium(scene, tolerance=tol, gradient_model="full")
    peak = hwm()
    print(json.dumps({"status": st.status, "points": st.grid_points, "used": peak - before,
                      "per_point": problem.substrate.memory_per_point_bytes}))
""")


def _peak(kind, g_pa, tol):
    out = subprocess.run([sys.executable, "-c", _PEAK, kind, str(g_pa), str(tol)],
                         capture_output=True, text=True, check=True, timeout=600)
    return json.loads(out.stdout)


@pytest.mark.skipif(not Path("/proc/self/status").exists(), reason="needs /proc (Linux)")
@pytest.mark.parametrize("kind,g_pa,tol", [
    ("uniform", 1e5, 1e-6),                                             # 262144 points
    pytest.param("surface_energy", 1e5, 3e-5, marks=pytest.mark.slow),   # 98304 points, full
])
def test_the_memory_estimate_bounds_what_a_solve_takes(kind, g_pa, tol):
    """Peak resident memory of a solve in a fresh process (above what it held before): below
    the estimate, and not so far below that the check would refuse scenes that fit (> 1/3)."""
    r = _peak(kind, g_pa, tol)
    assert r["status"] == "ok" and r["points"] >= 98304
    estimate = r["points"] * r["per_point"]
    assert estimate / 3 < r["used"] <= estimate, r


def test_the_transform_memo_is_bounded_in_bytes(monkeypatch):
    """``loads.memoised`` keeps at most ``_MEMO_BYTES``: on a grid of millions of points a few
    entries are already hundreds of MB. Evicted entries are computed again, with equal values."""
    import numpy as np

    from softdrop_cli.physics import loads

    monkeypatch.setattr(loads, "_MEMO", {})
    monkeypatch.setattr(loads, "_MEMO_HELD", 0)
    monkeypatch.setattr(loads, "_MEMO_BYTES", 3 * 8 * 1000)          # three arrays of 1000
    s = np.linspace(0.0, 1.0, 1000)
    for x0 in range(10):
        e = loads.memoised("test", s, (float(x0),), lambda: (s * x0,))[0]
        assert np.array_equal(e, s * x0)
        assert loads._MEMO_HELD == sum(v[1] for v in loads._MEMO.values()) <= loads._MEMO_BYTES
    assert len(loads._MEMO) == 3
    again = loads.memoised("test", s, (0.0,), lambda: (s * 0.0,))[0]    # evicted: recomputed
    assert np.array_equal(again, 0.0 * s)
