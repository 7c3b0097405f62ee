"""Sweep kinds asymmetry / threshold / velocity run through the sweep machinery to HDF5."""

import math

import h5py
import numpy as np
import pytest
from typer.testing import CliRunner

from softdrop_cli import cli

GRID = """
[sweep]
kind = "{kind}"
name = "k"
[substrate]
thickness_um = 50.0
shear_modulus_kPa = 1.0
surface_energy_mN_m = 40.0
[droplet]
area_um2 = 1884.955592153876
surface_tension_mN_m = 64.0
[gradient]
property = "surface_energy"
relative_variation = {rel}
length_um = 50.0
[numerics]
tolerance = 1e-5
"""


@pytest.mark.parametrize("kind,rel,dataset", [
    ("asymmetry", "[-0.02, 0.02]", "delta_theta_deg"),
    ("threshold", "0.1", "threshold_relative_variation"),
    ("velocity", "[0.01, 0.05]", "velocity_um_s"),
])
def test_kind_sweeps_to_hdf5(tmp_path, kind, rel, dataset):
    grid = tmp_path / "g.toml"
    grid.write_text(GRID.format(kind=kind, rel=rel))
    out = tmp_path / "r.h5"
    res = CliRunner().invoke(cli.app, ["sweep", str(grid), "--out", str(out), "--workers", "1"])
    assert res.exit_code == 0, res.output
    with h5py.File(out, "r") as f:
        group = f[kind]
        data = group[dataset][()]
        assert group[dataset].attrs["units"]
        assert np.all(np.isfinite(data))
        if kind == "asymmetry":
            assert data[0] == pytest.approx(-data[1], abs=1e-5)
        if kind == "threshold":
            assert 0.01 < float(np.ravel(data)[0]) < 0.03
        if kind == "velocity":
            assert data[0] == 0.0 and data[1] > 0          # pinned below threshold, then moving
