"""Scene files: parsing, SI conversion, defaults, and one message per class of bad input."""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from softdrop_cli import config
from softdrop_cli.config import (
    PARAMETERS,
    REQUIRED,
    SECTIONS,
    ConfigError,
    load_scene,
    parse_scene,
    reference_table_markdown,
    validate_angle_deg,
)
from softdrop_cli.physics.params import StaticScene

ROOT = Path(__file__).resolve().parents[1]

GOOD = """\
[substrate]
thickness_um = 50.0
shear_modulus_kPa = 1
surface_energy_mN_m = 40.0
surface_stiffness_k2 = 1.0

[droplet]
area_um2 = 1884.9556
surface_tension_mN_m = 64.0

[gradient]
property = "surface_energy"
amplitude = 10.0
length_um = 50.0
profile = "arctan"

[viscoelastic]
relaxation_time_s = 0.03
exponent = 0.6667

[motion]
threshold_deg = 1.8
dissipation = "full"

[numerics]
tolerance = 1e-8
fft_backend = "pyfftw"
fft_effort = "estimate"
fft_threads = 1
"""

MINIMAL = """\
[substrate]
thickness_um = 50.0
shear_modulus_kPa = 1.0
surface_energy_mN_m = 40.0

[droplet]
area_um2 = 1884.9556
surface_tension_mN_m = 64.0
"""


def _error(text: str, path: str = "scene.toml") -> str:
    with pytest.raises(ConfigError) as info:
        parse_scene(text, path)
    return str(info.value)


# --------------------------------------------------------------------------- good input


def test_good_file_converts_to_si_exactly():
    s = parse_scene(GOOD, "scene.toml")
    assert s.substrate.thickness_m == 5e-5
    assert s.substrate.shear_modulus_Pa == 1000.0
    assert s.substrate.surface_energy_N_m == 0.04
    assert s.substrate.surface_stiffness_k2 == 1.0
    assert s.droplet.area_m2 == pytest.approx(1884.9556e-12, rel=1e-15)
    assert s.droplet.surface_tension_N_m == 0.064
    assert s.gradient == config.GradientRecord("surface_energy", 0.01, 5e-5, "arctan")
    assert s.viscoelastic == config.Viscoelastic(0.03, 0.6667)
    assert s.motion == config.Motion(1.8, "full")
    assert s.numerics == config.Numerics(1e-8, "pyfftw", "estimate", 1)
    assert s.source_path == "scene.toml" and s.source_text == GOOD
    assert isinstance(s.substrate.shear_modulus_Pa, float)  # the int 1 became a float


def test_stiffness_amplitude_is_in_kPa():
    text = MINIMAL + '[gradient]\nproperty = "shear_modulus"\namplitude = -0.3\n'
    assert parse_scene(text).gradient.amplitude_SI == -300.0


def test_defaults_are_the_papers():
    s = parse_scene(MINIMAL)
    assert s.gradient == config.GradientRecord("none", 0.0, 5e-5, "arctan")
    assert s.substrate.surface_stiffness_k2 == 1.0
    assert s.viscoelastic == config.Viscoelastic(0.03, 2.0 / 3.0)
    assert s.motion == config.Motion(1.8, "full")
    assert s.numerics == config.Numerics(1e-8, "pyfftw", "estimate", 1)


def test_records_are_frozen():
    s = parse_scene(MINIMAL)
    with pytest.raises(dataclasses.FrozenInstanceError):
        s.substrate.thickness_m = 1.0  # type: ignore[misc]


def test_static_scene_is_the_kernel_record():
    ss = parse_scene(MINIMAL).static_scene()
    assert ss == StaticScene(5e-5, 1000.0, 0.04, 1.0, 1884.9556e-12, 0.064)


def test_graded_scene_maps_its_gradient_to_the_kernel_in_si():
    st = parse_scene(GOOD, "scene.toml").static_scene()
    assert st.gradient.property == "surface_energy"
    assert st.gradient.amplitude == pytest.approx(0.010)          # 10 mN/m
    assert st.gradient.length_m == pytest.approx(50e-6)
    assert parse_scene(GOOD.replace('property = "surface_energy"', 'property = "none"')
                       .replace("amplitude = 10.0", "amplitude = 0.0")).static_scene().gradient is None


def test_resolved_dict_is_user_units_and_json():
    s = parse_scene(GOOD)
    d = json.loads(json.dumps(s.resolved_dict()))
    assert d["substrate"] == {"thickness_um": 50.0, "shear_modulus_kPa": 1.0,
                              "surface_energy_mN_m": 40.0, "surface_stiffness_k2": 1.0}
    assert d["droplet"]["area_um2"] == 1884.9556
    assert d["gradient"] == {"property": "surface_energy", "amplitude": 10.0,
                             "length_um": 50.0, "profile": "arctan"}
    assert d["numerics"]["fft_threads"] == 1
    assert set(d) == {sec.name for sec in SECTIONS}


def _to_toml(resolved: dict) -> str:
    lines = []
    for section, values in resolved.items():
        lines.append(f"[{section}]")
        for key, v in values.items():
            lines.append(f"{key} = {json.dumps(v) if isinstance(v, str) else repr(v)}")
    return "\n".join(lines) + "\n"


@pytest.mark.parametrize("name", ["default.toml", "example_surface_energy_gradient.toml",
                                  "example_stiffness_gradient.toml"])
def test_shipped_configs_are_valid_and_resolve_round_trip(name):
    s = load_scene(ROOT / "configs" / name)
    again = parse_scene(_to_toml(s.resolved_dict()))
    assert (again.substrate, again.droplet, again.gradient, again.viscoelastic, again.motion,
            again.numerics) == (s.substrate, s.droplet, s.gradient, s.viscoelastic, s.motion,
                                s.numerics)


def test_default_config_is_the_papers_scene():
    s = load_scene(ROOT / "configs" / "default.toml")
    assert s.gradient.property == "none"
    assert s.droplet.area_m2 == pytest.approx(600 * math.pi * 1e-12, rel=1e-15)
    assert s.viscoelastic.exponent == pytest.approx(2 / 3, rel=1e-15)


@settings(max_examples=200, deadline=None)
@given(st.floats(min_value=1e-3, max_value=1e6, allow_nan=False),
       st.floats(min_value=1e-3, max_value=1e6, allow_nan=False))
def test_resolved_values_round_trip(thickness_um, area_um2):
    text = MINIMAL.replace("thickness_um = 50.0", f"thickness_um = {thickness_um!r}")
    text = text.replace("area_um2 = 1884.9556", f"area_um2 = {area_um2!r}")
    s = parse_scene(text)
    again = parse_scene(_to_toml(s.resolved_dict()))
    assert again.substrate == s.substrate and again.droplet == s.droplet


# --------------------------------------------------------------------------- the table


def test_table_covers_every_record_field_once():
    for sec in SECTIONS:
        record = config._RECORDS[sec.name]
        fields = sorted(f.name for f in dataclasses.fields(record))
        assert sorted(p.field for p in PARAMETERS if p.section == sec.name) == fields


def test_defaults_satisfy_their_own_ranges():
    for p in PARAMETERS:
        if p.default is not REQUIRED:
            assert p.check.contains(p.default), p.name


def test_readme_reference_table_matches_the_declarative_table():
    readme = (ROOT / "README.md").read_text()
    for row in reference_table_markdown().splitlines():
        assert row in readme, f"README config table is stale; regenerate row: {row}"


# --------------------------------------------------------------------------- bad input

BAD_CASES = {
    # name: (text, substrings the message must contain)
    "syntax error": (MINIMAL.replace("thickness_um = 50.0", "thickness_um = "),
                     ["scene.toml:2:", "TOML syntax error", "line 2, column 16"]),
    "unknown key": (MINIMAL.replace("thickness_um", "thicknes_um"),
                    ["scene.toml:2:", "unknown key substrate.thicknes_um",
                     "did you mean substrate.thickness_um?"]),
    "key in wrong section": (MINIMAL + "[numerics]\nthreshold_deg = 1.0\n",
                             ["scene.toml:10:", "numerics.threshold_deg",
                              "did you mean motion.threshold_deg?"]),
    "unknown section": (MINIMAL + "[numeric]\ntolerance = 1e-6\n",
                        ["scene.toml:9:", "unknown section [numeric]",
                         "did you mean [numerics]?"]),
    "top-level key": ("tolerance = 1e-6\n" + MINIMAL,
                      ["scene.toml:1:", "unknown top-level key tolerance",
                       "numerics.tolerance"]),
    "string for number": (MINIMAL.replace("= 1.0", '= "1.0"'),
                          ["scene.toml:3:", 'substrate.shear_modulus_kPa = "1.0"',
                           "wrong type", "expected a number", "got a string"]),
    "bool for number": (MINIMAL.replace("= 1.0", "= true"),
                        ["scene.toml:3:", "substrate.shear_modulus_kPa = true", "wrong type",
                         "got a boolean"]),
    "float for integer": (MINIMAL + "[numerics]\nfft_threads = 2.0\n",
                          ["scene.toml:10:", "numerics.fft_threads = 2.0",
                           "expected an integer"]),
    "out of range": (MINIMAL.replace("= 1.0", "= -1.0"),
                     ["scene.toml:3: substrate.shear_modulus_kPa = -1.0 is out of range: "
                      "must be > 0"]),
    "zero where > 0": (MINIMAL.replace("thickness_um = 50.0", "thickness_um = 0"),
                       ["scene.toml:2:", "substrate.thickness_um = 0", "must be > 0"]),
    "nan": (MINIMAL.replace("thickness_um = 50.0", "thickness_um = nan"),
            ["scene.toml:2:", "substrate.thickness_um = nan", "out of range"]),
    "inf": (MINIMAL.replace("thickness_um = 50.0", "thickness_um = inf"),
            ["scene.toml:2:", "substrate.thickness_um = inf", "out of range"]),
    "closed interval": (MINIMAL + "[numerics]\ntolerance = 1e-14\n",
                        ["scene.toml:10:", "numerics.tolerance = 1e-14",
                         "must be in [1e-13, 0.01]"]),
    "open interval": (MINIMAL + "[viscoelastic]\nexponent = 1.0\n",
                      ["scene.toml:10:", "viscoelastic.exponent = 1.0", "must be in (0, 1)"]),
    "bad choice": (MINIMAL + '[motion]\ndissipation = "ful"\n',
                   ["scene.toml:10:", 'motion.dissipation = "ful"', '"full", "paper"',
                    'did you mean "full"?']),
    "amplitude = mean": (MINIMAL + '[gradient]\nproperty = "surface_energy"\namplitude = 40\n',
                         ["scene.toml:11:", "gradient.amplitude = 40", "out of range",
                          "substrate.surface_energy_mN_m = 40 mN/m"]),
    "amplitude beyond -mean": (MINIMAL + '[gradient]\nproperty = "shear_modulus"\n'
                                         "amplitude = -1.5\n",
                               ["scene.toml:11:", "gradient.amplitude = -1.5",
                                "substrate.shear_modulus_kPa = 1 kPa"]),
    "amplitude missing": (MINIMAL + '[gradient]\nproperty = "shear_modulus"\n',
                          ["scene.toml:9:", "gradient.amplitude is missing"]),
    "amplitude without property": (MINIMAL + "[gradient]\namplitude = 5\n",
                                   ["scene.toml:10:", "gradient.amplitude = 5",
                                    'gradient.property = "none"']),
    "missing key": (MINIMAL.replace("surface_tension_mN_m = 64.0\n", ""),
                    ["scene.toml:6:", "droplet.surface_tension_mN_m is missing"]),
    "missing section": (MINIMAL.split("[droplet]")[0],
                        ["scene.toml:", "section [droplet] is missing"]),
    "section not a table": ('droplet = 3\n' + MINIMAL.split("[droplet]")[0],
                            ["scene.toml:1:", "droplet = 3", "expected a table"]),
}


@pytest.mark.parametrize("case", sorted(BAD_CASES))
def test_bad_input_message(case):
    text, expected = BAD_CASES[case]
    message = _error(text)
    for piece in expected:
        assert piece in message, f"{piece!r} not in {message!r}"
    assert "Traceback" not in message


def test_all_problems_are_reported_in_line_order():
    text = MINIMAL.replace("= 1.0", "= -1.0").replace("thickness_um = 50.0", 'thickness_um = "x"')
    lines = _error(text).splitlines()
    assert [line.split(":")[1] for line in lines] == ["2", "3"]


def test_typo_is_not_also_reported_missing():
    assert "missing" not in _error(MINIMAL.replace("thickness_um", "thicknes_um"))
    assert "missing" not in _error(MINIMAL.replace("[droplet]", "[droplets]"))


def test_unreadable_files(tmp_path):
    with pytest.raises(ConfigError, match="nope.toml: no such file"):
        load_scene(tmp_path / "nope.toml")
    with pytest.raises(ConfigError, match="is a directory"):
        load_scene(tmp_path)
    binary = tmp_path / "bin.toml"
    binary.write_bytes(b"[substrate]\n\xff\n")
    with pytest.raises(ConfigError, match=r"bin.toml:2: not valid UTF-8"):
        load_scene(binary)


def test_load_scene_names_the_file_as_given(tmp_path):
    path = tmp_path / "my scene.toml"
    path.write_text(MINIMAL.replace("= 1.0", "= -1.0"))
    with pytest.raises(ConfigError) as info:
        load_scene(path)
    assert str(info.value).startswith(f"{path}:3: substrate.shear_modulus_kPa = -1.0")


# --------------------------------------------------------------------------- CLI angles


@pytest.mark.parametrize("value", [1e-9, 45, 90.0, 179.999])
def test_angle_accepted(value):
    assert validate_angle_deg(value, "--theta-left") == float(value)


@pytest.mark.parametrize("value", [0.0, 180.0, -5.0, 200.0, math.nan, math.inf, True, "90"])
def test_angle_rejected(value):
    with pytest.raises(ConfigError, match="--theta-left"):
        validate_angle_deg(value, "--theta-left")
