"""Validity of the linear theory: ``linear_theory`` ("valid" | "strained" | "outside") with its
ratio max(H/h, H/R), in JSON, the scene HDF5 file and sweep files; the status is kept and the
message says so.
"""

from __future__ import annotations

import json
import math

import h5py
import numpy as np
import pytest

from robust_common import N_POINTS, invoke, reference, scene_file  # noqa: F401

def test_linear_theory_thresholds():
    from softdrop_cli.linear_theory import linear_theory

    h, r = 50e-6, 30e-6
    assert linear_theory([2e-6, 1e-6], r, h)["linear_theory"] == "valid"        # 0.067
    strained = linear_theory([1e-6, 6e-6], r, h)                                # 0.2 of R
    assert strained["linear_theory"] == "strained"
    assert strained["linear_theory_ratio"] == pytest.approx(0.2)
    assert "contact half-width R" in strained["note"]
    thin = linear_theory([0.8e-6, 0.8e-6], r, 1e-6)                             # 0.8 of h
    assert thin["linear_theory"] == "outside" and "layer thickness h" in thin["note"]
    assert linear_theory([math.nan, 1e-6], r, h)["linear_theory"] is None


def test_a_scene_far_outside_the_linear_theory_says_so(tmp_path):
    scene = scene_file(tmp_path, surface_tension_mN_m=1e6)
    out = tmp_path / "s.h5"
    result = invoke("scene", str(scene), "--json", "--out", str(out))
    assert result.exit_code == 0, result.output
    assert result.stderr == ""                                   # a clean run: nothing on stderr
    record = json.loads(result.stdout)
    assert record["status"] == "ok"
    assert record["linear_theory"] == "outside" and record["linear_theory_ratio"] > 100
    assert "linear theory outside: ridge height" in record["message"]
    with h5py.File(out, "r") as h5:
        assert h5.attrs["linear_theory"] == "outside"
        assert h5["scene/linear_theory_ratio"][()] == pytest.approx(record["linear_theory_ratio"])
        assert "linear theory outside" in h5.attrs["message"]


def test_sweep_files_carry_the_linear_theory(reference):
    xr = pytest.importorskip("xarray")
    with xr.open_dataset(reference, group="scene", engine="h5netcdf") as ds:
        ratio = ds["linear_theory_ratio"].values
        verdict = ds["linear_theory"].values
        assert ratio.shape == verdict.shape == (N_POINTS,)
        assert np.all(ratio > 0)
        from softdrop_cli.linear_theory import linear_theory_verdict

        assert [str(v) for v in verdict] == [linear_theory_verdict(r) for r in ratio]
        messages = [str(m) for m in ds["message"].values]
        for v, m in zip(verdict, messages):
            assert (f"linear theory {v}" in m) == (str(v) != "valid")
