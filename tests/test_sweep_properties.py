"""Property test (hypothesis): any grid file, valid or not, is either refused before any work
(exit 2, one message per problem, nothing written) or swept to a file xarray opens.

The points are computed by a point function without physics (``sweep_faults.synthetic_point``)
on the real runner (loky workers, journal, HDF5), so each example costs milliseconds.
"""

from __future__ import annotations

import json
import math
import os
import tempfile
from pathlib import Path

import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

from softdrop_cli import cli
from softdrop_cli.sweep import runner as sweep_runner

import sweep_faults

xr = pytest.importorskip("xarray")

# key -> a valid scalar (the scene of the paper, loose tolerance)
VALID = {
    ("substrate", "thickness_um"): 50.0,
    ("substrate", "shear_modulus_kPa"): 1.0,
    ("substrate", "surface_energy_mN_m"): 40.0,
    ("droplet", "area_um2"): 1884.9556,
    ("droplet", "surface_tension_mN_m"): 64.0,
    ("numerics", "tolerance"): 1e-3,
}

number = st.one_of(st.floats(0.1, 100.0), st.integers(-5, 100),
                   st.floats(allow_nan=False, allow_infinity=False, width=32))
bad_scalar = st.one_of(st.just("text"), st.booleans(), st.floats(-10.0, 0.0), st.just(1e300))
range_table = st.fixed_dictionaries(
    {"start": number, "stop": number,
     "num": st.one_of(st.integers(1, 3), st.integers(-1, 0), st.just(10**12), st.just(2.5),
                      st.just(True))},
    optional={"spacing": st.sampled_from(["linear", "log", "cubic"]),
              "stpo": st.just(1.0)})


def value_for(valid: float):
    return st.one_of(
        st.just(valid), st.just(valid), st.just(valid),                     # mostly valid
        st.lists(st.sampled_from([valid, valid * 2, valid / 2, valid * 3]), min_size=1,
                 max_size=3, unique=True),                                  # a valid axis
        range_table,                                                        # any range
        st.lists(st.one_of(number, bad_scalar), max_size=3),                # any list
        bad_scalar,
        st.none(),                                                          # key left out
    )


def toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(v) if isinstance(v, int) or math.isfinite(v) else "nan"
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, list):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{k} = {toml_value(x)}" for k, x in v.items()) + " }"
    raise TypeError(v)


def valid_value(valid: float):
    return st.one_of(st.just(valid),
                     st.lists(st.sampled_from([valid, valid * 2, valid / 2]), min_size=1,
                              max_size=3, unique=True),
                     st.fixed_dictionaries({"start": st.just(valid), "stop": st.just(valid * 2),
                                            "num": st.integers(1, 3)},
                                           optional={"spacing": st.sampled_from(["linear",
                                                                                 "log"])}))


@st.composite
def grid_files(draw) -> str:
    """Half of the grids are built from valid pieces only (so that sweeps really run), half
    from anything."""
    careful = draw(st.booleans())
    kinds = ["scene", "asymmetry"] if careful else ["scene", "scene", "asymmetry", "bogus"]
    sweep = {"kind": draw(st.sampled_from(kinds))}
    name = draw(st.one_of(st.none(), st.text(alphabet="abc-_ ", min_size=1, max_size=6))
                if careful else st.one_of(st.none(), st.text(max_size=6)))
    if name is not None:
        sweep["name"] = name
    sweep["max_points"] = 30 if careful else draw(st.sampled_from([30, 30, 1, 10**6]))
    sections: dict[str, dict] = {"sweep": sweep}
    for (section, key), valid in VALID.items():
        v = draw(valid_value(valid) if careful else value_for(valid))
        if v is not None:
            sections.setdefault(section, {})[key] = v
    if (careful and sweep["kind"] == "asymmetry") or (not careful and draw(st.booleans())):
        rv = (st.lists(st.sampled_from([0.0, 0.05, 0.1]), min_size=1, max_size=2, unique=True)
              if careful else st.one_of(st.floats(-0.5, 0.5),
                                        st.lists(st.sampled_from([0.05, 0.1, 1.5]), min_size=1,
                                                 max_size=2, unique=True)))
        sections["gradient"] = {"property": "surface_energy", "relative_variation": draw(rv)}
    lines = []
    for section, values in sections.items():
        lines.append(f"[{section}]")
        lines += [f"{k} = {toml_value(v)}" for k, v in values.items()]
        lines.append("")
    return "\n".join(lines)


@pytest.fixture
def synthetic(monkeypatch):
    real = sweep_runner.run_sweep
    calls = []

    def run(*args, **kwargs):
        calls.append(1)
        return real(*args, point_fn=sweep_faults.synthetic_point, **kwargs)

    monkeypatch.setattr(sweep_runner, "run_sweep", run)
    return calls


@settings(max_examples=25, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(text=grid_files())
def test_any_grid_is_refused_before_work_or_swept_to_a_readable_file(synthetic, text):
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        (d / "grid.toml").write_text(text)
        before = len(synthetic)
        result = CliRunner().invoke(cli.app, ["sweep", str(d / "grid.toml"),
                                              "--out", str(d / "out.h5"), "--workers", "1"])
        assert "Traceback" not in result.output, result.output
        assert result.exit_code in (0, 2), result.output
        event("refused" if result.exit_code == 2 else "swept")
        if result.exit_code == 2:
            assert result.stderr.startswith("softdrop: error: "), result.stderr
            assert len(synthetic) == before          # refused before any work
            assert sorted(os.listdir(d)) == ["grid.toml"], text
            return
        kind = text.split('kind = "', 1)[1].split('"', 1)[0]
        with xr.open_dataset(d / "out.h5", group=kind, engine="h5netcdf") as ds:
            assert int((ds["status"] == 1).sum()) == ds["status"].size
            sizes = [int(n) for n in ds["status"].shape]
        assert math.prod(sizes) >= 1
