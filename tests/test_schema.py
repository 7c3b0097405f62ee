"""One schema drives every output, and the CLI is the API.

* A field appended to the state table (``schema.STATE``) in one place appears in the record's
  JSON (``to_dict()``, what ``softdrop scene --json`` prints), in the scene HDF5 file and in the
  sweep file, with its units and error companion, and nowhere needs a second edit.
* ``softdrop scene FILE --json`` prints exactly ``sd.equilibrium(sd.load_scene(FILE)).to_dict()``
  (the wall time aside).
"""

from __future__ import annotations

import json

import h5py
import pytest
from typer.testing import CliRunner

import softdrop_cli as sd
from softdrop_cli import cli, schema
from softdrop_cli.io.sweep_file import ResultTable, write_sweep_file
from softdrop_cli.sweep.kinds import KINDS

SCENE = """\
[substrate]
thickness_um = 50.0
shear_modulus_kPa = 1.0
surface_energy_mN_m = 40.0

[droplet]
area_um2 = 1884.955592153876
surface_tension_mN_m = 64.0

[numerics]
tolerance = 1e-3
"""

GRID = """\
[sweep]
kind = "scene"
name = "schema-test"

[substrate]
thickness_um = 50.0
shear_modulus_kPa = [1.0]
surface_energy_mN_m = 40.0

[droplet]
area_um2 = 1884.955592153876
surface_tension_mN_m = 64.0

[numerics]
tolerance = 1e-3
"""

# the example of the schema's docstring: the contact-line width 2R (um) with its error
WIDTH = schema.Field("contact_width_um", "um", "contact-line width 2R",
                     si=lambda r: 2.0 * r.raw.contact_half_width_m, factor=1e6,
                     error_key=lambda r, e: 2.0 * e["contact_half_width_m"])


@pytest.fixture
def scene_file(tmp_path):
    path = tmp_path / "scene.toml"
    path.write_text(SCENE)
    return path


def test_a_field_added_in_one_place_reaches_json_hdf5_and_the_sweep_file(
        monkeypatch, tmp_path, scene_file):
    monkeypatch.setattr(schema.STATE, "fields", schema.STATE.fields + (WIDTH,))
    rec = sd.equilibrium(sd.load_scene(scene_file))
    half_width_um = rec.contact_half_width_um
    half_width_err = rec.errors()["contact_half_width_um"]
    assert half_width_err is not None and half_width_err > 0

    # JSON: the value and its error estimate, in um
    out = rec.to_dict()
    assert out["contact_width_um"] == pytest.approx(2 * half_width_um, rel=1e-15)
    assert out["error_estimate"]["contact_width_um"] == pytest.approx(2 * half_width_err,
                                                                      rel=1e-15)

    # the scene HDF5 file: a dataset with units, long name and error attribute
    path = rec.save(tmp_path / "scene.h5")
    with h5py.File(path, "r") as h5:
        ds = h5["scene/contact_width_um"]
        assert float(ds[()]) == pytest.approx(2 * half_width_um, rel=1e-15)
        assert ds.attrs["units"] == "um" and ds.attrs["long_name"] == "contact-line width 2R"
        assert float(ds.attrs["error_estimate"]) == pytest.approx(2 * half_width_err, rel=1e-15)

    # the sweep file: the kind's columns follow the table; a point's values from the record
    grid_file = tmp_path / "grid.toml"
    grid_file.write_text(GRID)
    grid = sd.load_grid(grid_file)
    kind = KINDS["scene"]
    assert "contact_width_um" in [f.name for f in kind.fields]
    vals = rec.sweep_values()
    table = ResultTable(kind, grid.size)
    table.put(0, {"values": vals, "error_estimate": vals["error_estimate"],
                  "status": rec.status, "message": rec.message, "wall_time_s": 0.0})
    sweep = write_sweep_file(tmp_path / "grid.h5", grid=grid, table=table, meta={})
    ds = sd.open_sweep(sweep)
    assert float(ds["contact_width_um"].values.ravel()[0]) == pytest.approx(2 * half_width_um,
                                                                            rel=1e-15)
    assert ds["contact_width_um"].attrs["units"] == "um"
    assert float(ds["contact_width_um_error"].values.ravel()[0]) == pytest.approx(
        2 * half_width_err, rel=1e-15)


def test_without_the_addition_the_field_is_nowhere(scene_file):
    """The counter-check: the field above exists only through the table."""
    rec = sd.equilibrium(sd.load_scene(scene_file))
    assert "contact_width_um" not in rec.to_dict()
    assert "contact_width_um" not in [f.name for f in KINDS["scene"].fields]


def test_cli_json_is_the_api_record(scene_file):
    result = CliRunner().invoke(cli.app, ["scene", str(scene_file), "--json"])
    assert result.exit_code == 0, result.output
    from_cli = json.loads(result.stdout)
    from_api = sd.equilibrium(sd.load_scene(scene_file)).to_dict()
    for d in (from_cli, from_api):
        d.pop("wall_time_s")
    assert from_cli == from_api
