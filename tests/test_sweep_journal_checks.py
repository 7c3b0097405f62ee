"""A journal that vouches for itself: every record carries a checksum; a record that fails it,
is malformed, or has NaN where status ok promises a number is reported and computed again, and
never reaches the results.
"""

from __future__ import annotations

import json
from pathlib import Path

from softdrop_cli.sweep.journal import read_journal, record_checksum
from softdrop_cli.sweep.kinds import get_kind
from softdrop_cli.sweep.runner import normalize_result

from robust_common import N_POINTS, grid_dir, invoke, reference  # noqa: F401
from test_sweep_run import assert_same_results

def _forge(record: dict) -> dict:
    """What a careful hand-editor would do: fix the checksum after editing."""
    record = {k: v for k, v in record.items() if k != "checksum"}
    record["checksum"] = record_checksum(record)
    return record


def test_a_journal_edited_by_hand_is_reported_and_recomputed(reference, grid_dir):
    out = grid_dir / "out.h5"
    journal = grid_dir / "out.h5.journal"
    lines = Path(str(reference) + ".journal").read_text().splitlines(keepends=True)
    assert json.loads(lines[1])["checksum"] == record_checksum(json.loads(lines[1]))
    edited = json.loads(lines[1])
    edited["values"]["theta_left_deg"] += 1.0                    # checksum now wrong
    lines[1] = json.dumps(edited) + "\n"
    nan_ok = json.loads(lines[2])
    assert nan_ok["status"] == "ok"
    nan_ok["values"]["theta_left_deg"] = float("nan")            # NaN under status ok
    lines[2] = json.dumps(_forge(nan_ok)) + "\n"
    no_values = json.loads(lines[3])
    del no_values["values"]                                      # no values at all
    lines[3] = json.dumps(_forge(no_values)) + "\n"
    journal.write_text("".join(lines))
    out.write_bytes(reference.read_bytes())

    result = invoke("sweep", "grid.toml", "--out", "out.h5", "--resume")
    assert result.exit_code == 0, result.output
    assert "out.h5.journal:2: the record of point" in result.stderr
    assert "fails its checksum" in result.stderr
    assert "out.h5.journal:3:" in result.stderr and "status ok with NaN or inf in theta_left_deg" \
        in result.stderr
    assert "out.h5.journal:4:" in result.stderr and "has no 'values'" in result.stderr
    assert "KeyError" not in result.output
    assert f"computed {N_POINTS} " in result.stdout
    assert_same_results(reference, out)                          # nothing edited got in
    contents = read_journal(journal)
    assert len(contents.rejected) == 1 and len(contents.points) == 2 + N_POINTS  # all kept
    # the recomputed records replace the bad ones: the next resume computes nothing, says nothing
    result = invoke("sweep", "grid.toml", "--out", "out.h5", "--resume")
    assert result.exit_code == 0 and "computed 0" in result.stdout
    assert "the record of point" not in result.stderr


def test_a_damaged_journal_header_is_refused(reference, grid_dir):
    lines = Path(str(reference) + ".journal").read_text().splitlines(keepends=True)
    header = json.loads(lines[0])
    header["grid_hash"] = "0" * 64
    Path("out.h5.journal").write_text(json.dumps(header) + "\n" + "".join(lines[1:]))
    result = invoke("sweep", "grid.toml", "--out", "out.h5", "--resume")
    assert result.exit_code == 2
    assert "out.h5.journal:1: the journal header fails its checksum" in result.stderr


def test_a_format_1_journal_is_still_resumed(reference, grid_dir):
    records = [json.loads(line) for line in Path(str(reference) + ".journal").read_text()
               .splitlines()]
    records[0]["format"] = "softdrop-sweep-journal/1"
    text = "".join(json.dumps({k: v for k, v in r.items() if k != "checksum"}) + "\n"
                   for r in records)
    Path("out.h5.journal").write_text(text)
    result = invoke("sweep", "grid.toml", "--out", "out.h5", "--resume")
    assert result.exit_code == 0, result.output
    assert "computed 0" in result.stdout
    assert_same_results(reference, grid_dir / "out.h5")


def test_a_solver_ok_with_nan_is_recorded_as_failed():
    kind = get_kind("scene")
    raw = {f.name: 1.0 for f in kind.fields}
    raw.update(theta_left_deg=float("nan"), status="ok", message="converged")
    rec = normalize_result(raw, kind, 0, "h")
    assert rec["status"] == "failed"
    assert "status 'ok' with non-finite theta_left_deg" in rec["message"]
    raw["theta_left_deg"] = 90.0
    raw["linear_theory_ratio"] = float("nan")             # not promised finite: stays ok
    assert normalize_result(raw, kind, 0, "h")["status"] == "ok"
