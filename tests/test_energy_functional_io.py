"""``[model] energy``: validated like every key, overridable per command (``--energy``) and per
call (``energy=``), and every output says which functional gave the numbers."""

from __future__ import annotations

import json

import h5py
import pytest

import softdrop_cli as sd
from softdrop_cli.config import ConfigError, parse_scene
from softdrop_cli.schema import ENERGY_FUNCTIONAL_CODES, STATE

from robust_common import invoke, scene_file


def test_default_is_the_papers_functional(paper_scene):
    assert paper_scene.model.energy == "paper"
    assert paper_scene.static_scene().energy_functional == "paper"


def test_bad_value_names_file_key_and_allowed_values(tmp_path):
    text = scene_file(tmp_path).read_text() + '[model]\nenergy = "free"\n'
    with pytest.raises(ConfigError) as exc:
        parse_scene(text, "s.toml")
    msg = str(exc.value)
    assert "s.toml:11:" in msg and 'model.energy = "free" is not allowed' in msg
    assert '"paper", "free_energy", "deformed_arc"' in msg


def test_file_value_round_trips(tmp_path):
    text = scene_file(tmp_path).read_text() + '[model]\nenergy = "free_energy"\n'
    scene = parse_scene(text, "s.toml")
    assert scene.model.energy == "free_energy"
    assert parse_scene(scene.to_toml()).model == scene.model
    assert sd.paper_scene(energy="free_energy").model.energy == "free_energy"   # bare keyword


def test_api_keyword_and_records_say_which_functional(paper_scene):
    scene = paper_scene.replace(tolerance=1e-3)
    paper = sd.equilibrium(scene)
    free = sd.equilibrium(scene, energy="free_energy")
    out = free.to_dict()
    assert out["energy_functional"] == "free_energy" and paper.to_dict()["energy_functional"] == "paper"
    # both records carry E_total, W and F, whichever was minimised
    for rec in (paper, free):
        d = rec.to_dict()
        assert d["free_energy_J_m"] == pytest.approx(d["energy_total_J_m"] - d["work_of_loads_J_m"])
        assert d["work_of_loads_J_m"] > 0
    assert free.theta_left_deg < paper.theta_left_deg - 1.0
    assert free.sweep_values()["energy_functional"] == ENERGY_FUNCTIONAL_CODES["free_energy"]
    with pytest.raises(ConfigError, match="model.energy"):
        sd.equilibrium(scene, energy="nope")


def test_cli_option_overrides_the_file_and_hdf5_records_it(tmp_path):
    path = scene_file(tmp_path)
    out = tmp_path / "s.h5"
    # F's symmetric state is a saddle: status "unstable", exit 1, its values in the JSON, no file
    result = invoke("scene", str(path), "--json", "--energy", "free_energy", "--out", str(out))
    assert result.exit_code == 1, result.output
    record = json.loads(result.stdout)
    assert record["energy_functional"] == "free_energy" and record["status"] == "unstable"
    assert record["work_of_loads_J_m"] > 0 and "work_of_loads_J_m" in record["error_estimate"]
    assert not out.exists()
    # the deformed arc has a minimum: exit 0 and the file records the functional
    result = invoke("scene", str(path), "--json", "--energy", "deformed_arc", "--out", str(out))
    assert result.exit_code == 0, result.output
    record = json.loads(result.stdout)
    assert record["energy_functional"] == "deformed_arc"
    with h5py.File(out) as h5:
        assert h5.attrs["energy_functional"] == "deformed_arc"
        assert h5["scene/work_of_loads_J_m"][()] == pytest.approx(record["work_of_loads_J_m"])
    bad = invoke("scene", str(path), "--energy", "bogus")
    assert bad.exit_code == 2 and "model.energy" in bad.stderr


def test_schema_has_the_new_fields_once():
    names = [f.name for f in STATE]
    for name in ("work_of_loads_J_m", "free_energy_J_m", "energy_liquid_deformed_J_m",
                 "energy_functional"):
        assert names.count(name) == 1


@pytest.mark.slow
def test_sweep_file_says_which_functional(tmp_path):
    """A scene sweep under [model] energy: the resolved scene and a dataset per point say it."""
    import h5py
    from typer.testing import CliRunner

    from softdrop_cli import cli

    grid = tmp_path / "g.toml"
    grid.write_text(scene_file(tmp_path).read_text().replace(
        "[substrate]", '[sweep]\nkind = "scene"\nname = "fe"\n[substrate]').replace(
        "shear_modulus_kPa = 1.0", "shear_modulus_kPa = [1.0, 3.0]")
        + '[model]\nenergy = "deformed_arc"\n')
    out = tmp_path / "r.h5"
    res = CliRunner().invoke(cli.app, ["sweep", str(grid), "--out", str(out), "--workers", "1"])
    assert res.exit_code == 0, res.output
    ds = sd.open_sweep(out)
    assert list(ds["energy_functional"].values) == [ENERGY_FUNCTIONAL_CODES["deformed_arc"]] * 2
    assert (ds["work_of_loads_J_m"].values > 0).all()
    with h5py.File(out) as f:
        resolved = json.loads(f.attrs["config_resolved_json"])
    assert resolved["scene"]["model"]["energy"] == "deformed_arc"


def test_free_energy_modelling_error_is_reported_and_of_second_order(tmp_path):
    """(F - deformed-arc energy)/W at the free energy's own (saddle) state, uniform layer: F's
    liquid term -W is the deformed arc to first order in the displacement, so the remainder is
    of second order and, relative to W (first order), falls at least like 1/G.  Measured at
    tolerance 1e-3: -0.0327 at 1 kPa, -0.0083 at 3 kPa (a factor 3.9 for a factor 3 in G;
    docs/model.md 7.1 has -0.033, -0.0083 at 1e-5).  The CLI's JSON carries it."""
    rel = {}
    for g in (1.0, 3.0):
        rec = sd.equilibrium(sd.paper_scene().replace(tolerance=1e-3, shear_modulus_kPa=g),
                             energy="free_energy")
        v, e = rec.values(), rec.errors()
        assert rec.status == "unstable"                        # the saddle, values kept
        assert v["free_energy_model_error_J_m"] == pytest.approx(
            v["energy_liquid_J_m"] - v["work_of_loads_J_m"] - v["energy_liquid_deformed_J_m"],
            rel=1e-12)
        # its own error estimate (the three energies' discretisation errors): 1 % at 1e-3
        assert e["free_energy_model_error_relative"] < 0.05 * abs(v["free_energy_model_error_relative"])
        rel[g] = v["free_energy_model_error_relative"]
    assert -0.1 < rel[1.0] < 0 and -0.1 < rel[3.0] < 0
    assert rel[1.0] / rel[3.0] > 3.0
    from typer.testing import CliRunner

    from softdrop_cli import cli

    res = CliRunner().invoke(cli.app, ["scene", str(scene_file(tmp_path)), "--json",
                                       "--energy", "free_energy"])
    assert res.exit_code == 1                  # the saddle: status "unstable", JSON written
    out = json.JSONDecoder().raw_decode(res.stdout)[0]
    assert out["free_energy_model_error_relative"] == pytest.approx(rel[1.0], rel=1e-2)
    assert out["error_estimate"]["free_energy_model_error_J_m"] > 0
