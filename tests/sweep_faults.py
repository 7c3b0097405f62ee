"""Fault injection for the sweep tests (imported by the tests and, to unpickle the point
function, by the loky workers).

Faults are injected through a registered kind, so the exception handling under test is the one
of the real ``run_point``; a point that is not faulty is computed by the real "scene" kind.
"""

from __future__ import annotations

import functools
import os
import signal
import time
from pathlib import Path
from typing import Any

from softdrop_cli.sweep import kinds
from softdrop_cli.sweep.runner import run_point


def _run(point: dict[str, Any]) -> dict[str, Any]:
    spec, i = point["spec"], point["index"]
    if spec.get("sleep"):
        time.sleep(spec["sleep"])
    if i in spec.get("raise", ()):
        raise ValueError(f"injected failure at point {i}")
    if i in spec.get("kill_always", ()):
        os.kill(os.getpid(), signal.SIGKILL)
    if i in spec.get("kill_once", ()):
        marker = Path(spec["dir"]) / f"killed-{i}"
        if not marker.exists():
            marker.write_text("x")
            os.kill(os.getpid(), signal.SIGKILL)
    result = kinds.KINDS["scene"].run(point)
    if spec.get("report_threads"):
        from threadpoolctl import threadpool_info

        result["message"] = repr({
            "env": {v: os.environ.get(v) for v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS",
                                                   "MKL_NUM_THREADS")},
            "blas": sorted({lib["num_threads"] for lib in threadpool_info()}),
        })
    return result


if "faulty" not in kinds.KINDS:
    kinds.register_kind(kinds.Kind("faulty", "scene, with injected faults", _run,
                                   kinds.KINDS["scene"].schema))


def _faulty_point(spec: dict[str, Any], params: dict[str, Any]) -> dict[str, Any]:
    return run_point(dict(params, kind="faulty", spec=spec))


def faulty(**spec: Any):
    """A point function for ``run_sweep(point_fn=...)`` with the given faults."""
    return functools.partial(_faulty_point, spec)


def synthetic_point(params: dict[str, Any]) -> dict[str, Any]:
    """A point function without physics (for property tests of the sweep machinery): finite,
    deterministic numbers for every field of the point's kind, status ok."""
    kind = kinds.get_kind(params["kind"])
    i = params["index"]
    out: dict[str, Any] = {f.name: 0.5 + i for f in kind.fields}
    out["error_estimate"] = {f.name: 1e-3 for f in kind.fields if f.has_error}
    out.update(status="ok", message=f"synthetic point {i}", wall_time_s=0.0, index=i,
               hash=params["hash"], pid=os.getpid())
    return out
