"""``--json`` prints one JSON object on every exit path (bad input, a solver that raises), and the
solver's numerical warnings never reach stderr raw."""

from __future__ import annotations

import json

import pytest

from robust_common import invoke, scene_file

@pytest.mark.parametrize("values", [{"thickness_um": 1e-300}, {"surface_tension_mN_m": 1e308}])
def test_scene_json_is_printed_when_the_solver_fails(tmp_path, values):
    """Overflowing parameters: the solver raises (h = 1e-300 um) or ends with status "failed"
    (gamma = 1e308: its R model gets no finite slope); either way one JSON object, exit 1,
    the reason in ``message`` and on stderr as one line, no raw warning."""
    result = invoke("scene", str(scene_file(tmp_path, **values)), "--json")
    assert result.exit_code == 1
    record = json.loads(result.stdout)                           # one JSON object
    assert record["status"] == "failed"
    assert record["theta_left_deg"] is None
    if "exit_code" in record:                                    # the solver raised
        assert record["exit_code"] == 1
        # the exception's own text follows (which one depends on where the overflow strikes)
        assert record["message"].startswith("solver failed: ") and len(record["message"]) > 15
        assert result.stderr == f"softdrop: error: {record['message']}\n"   # no raw warning
    else:                                                        # a solver status
        assert len(record["message"]) > 15
        assert result.stderr == (f"softdrop: error: solver status 'failed': "
                                 f"{record['message']}\n")
    assert "Warning" not in result.stderr


def test_json_is_printed_for_bad_input_too(tmp_path):
    scene = scene_file(tmp_path, thickness_um=-1.0)
    result = invoke("scene", str(scene), "--json")
    assert result.exit_code == 2
    record = json.loads(result.stdout)
    assert record["status"] == "bad_input"
    assert "substrate.thickness_um = -1.0 is out of range" in record["message"]
