"""The CLI with the REAL static solver (softdrop_cli.physics.statics), end to end.

Checks units and wiring against closed forms of docs/model.md 2 (droplet arc), which hold for any
correct solver: these are not tests of the physics kernel's accuracy.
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

ROOT = Path(__file__).resolve().parents[1]
DEFAULT = str(ROOT / "configs" / "default.toml")
GAMMA = 0.064  # N/m, configs/default.toml
runner = CliRunner()


def run_json(*args: str) -> dict:
    result = runner.invoke(cli.app, ["scene", DEFAULT, "--json", *args])
    assert "Traceback" not in result.output
    assert result.exit_code == 0, result.output
    return json.loads(result.stdout)


def test_state_at_90_90_matches_the_arc_closed_form():
    rec = run_json("--theta-left", "90", "--theta-right", "90")
    # docs/model.md 2: theta_l = theta_r = 90 deg gives rho = R = 34.641 um, Pi = 1847.5 Pa
    assert rec["mode"] == "evaluate" and rec["status"] == "ok"
    assert rec["theta_left_deg"] == pytest.approx(90.0, abs=1e-12)
    assert rec["contact_half_width_um"] == pytest.approx(34.641, abs=1e-3)
    assert rec["pressure_Pa"] == pytest.approx(1847.5, abs=0.1)
    assert rec["energy_liquid_J_m"] == pytest.approx(GAMMA * 108.83e-6, rel=1e-4)


def test_equilibrium_json_and_hdf5(tmp_path):
    out = tmp_path / "default.h5"
    rec = run_json("--out", str(out))
    assert rec["status"] == "ok" and rec["mode"] == "equilibrium"
    # uniform substrate: symmetric equilibrium
    assert abs(rec["delta_theta_deg"]) <= max(1e-6, rec["error_estimate"]["delta_theta_deg"])
    # vertical force balance of the arc, 2 R Pi = gamma (sin theta_l + sin theta_r)
    left, right = (math.radians(rec[k]) for k in ("theta_left_deg", "theta_right_deg"))
    assert 2 * rec["contact_half_width_um"] * 1e-6 * rec["pressure_Pa"] == pytest.approx(
        GAMMA * (math.sin(left) + math.sin(right)), rel=1e-10)
    parts = (rec["energy_elastic_J_m"] + rec["energy_solid_surface_J_m"]
             + rec["energy_liquid_J_m"])
    assert rec["energy_total_J_m"] == pytest.approx(parts, rel=1e-12)

    with h5py.File(out, "r") as h5:
        x, u, w = (h5["profile"][k][()] for k in ("x_um", "u_um", "w_um"))
        assert x.shape == u.shape == w.shape and x.ndim == 1 and x.size > 16
        np.testing.assert_allclose(np.diff(x), x[1] - x[0], rtol=1e-9)  # uniform grid
        assert h5["scene/theta_left_deg"][()] == pytest.approx(rec["theta_left_deg"], rel=1e-15)
        assert h5.attrs["status"] == "ok"
        # the ridge height reported is the profile's w at the contact line (x = -R)
        j = int(np.argmin(np.abs(x + rec["contact_half_width_um"])))
        assert w[j] == pytest.approx(rec["ridge_height_left_um"], rel=1e-6)
