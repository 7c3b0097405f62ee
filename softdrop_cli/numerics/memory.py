"""How much memory a solve may take, and how much a grid of a given size needs.

A scene's grid follows from its own length scales and the tolerance (``resolution``), so a
near-rigid layer or a tight tolerance can ask for millions of points; the solvers' memory grows
with the points (load bases, Krylov vectors, the modulus solvers' z nodes), and an operating
system that runs out of it kills the process with everything it held.  ``memory_problem``
compares a solve's estimated need with its share of the machine's available memory before any
work starts, so that such a scene ends with a clear "failed" status instead.

The share: ``memory_available_bytes()`` (MemAvailable, capped by a cgroup limit) divided by the
number of solves that run at once on this machine, ``SOLVES_ENV`` in the environment (the sweep
runner sets it to its number of workers for the worker processes it starts; 1 if unset).
"""

from __future__ import annotations

import os
from pathlib import Path

__all__ = ["SOLVES_ENV", "memory_available_bytes", "concurrent_solves", "human_bytes",
           "memory_problem"]

#: environment variable: the number of solves running at once on this machine
SOLVES_ENV = "SOFTDROP_CONCURRENT_SOLVES"

#: what every solve holds before its grid (the interpreter, numpy, FFTW plans), bytes
BASE_BYTES = 200 * 2**20


def memory_available_bytes() -> int | None:
    """Memory this process may still use: MemAvailable, capped by a cgroup (v2 or v1) limit;
    None if unknown (then nothing is refused on memory grounds)."""
    available = None
    try:
        with open("/proc/meminfo", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    available = int(line.split()[1]) * 1024
                    break
    except (OSError, ValueError, IndexError):
        pass
    for limit_file, usage_file in (("/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory.current"),
                                   ("/sys/fs/cgroup/memory/memory.limit_in_bytes",
                                    "/sys/fs/cgroup/memory/memory.usage_in_bytes")):
        try:
            limit = Path(limit_file).read_text().strip()
            usage = int(Path(usage_file).read_text().strip())
        except (OSError, ValueError):
            continue
        if limit.isdigit() and int(limit) < 2**60:
            room = max(0, int(limit) - usage)
            available = room if available is None else min(available, room)
        break
    return available


def concurrent_solves() -> int:
    """The number of solves running at once on this machine (``SOLVES_ENV``, default 1)."""
    try:
        return max(1, int(os.environ.get(SOLVES_ENV, "1")))
    except ValueError:
        return 1


def human_bytes(n: float) -> str:
    """``n`` bytes as GB (from 1 GB) or MB, three digits."""
    return f"{n / 2**30:.3g} GB" if n >= 2**30 else f"{n / 2**20:.3g} MB"


def memory_problem(points: int, bytes_per_point: float, what: str) -> str | None:
    """Why a solve on ``points`` grid points (about ``bytes_per_point`` each) cannot run in this
    process's share of the available memory, or None.  ``what`` names the solve."""
    available = memory_available_bytes()
    if available is None:
        return None
    solves = concurrent_solves()
    share = available / solves
    need = BASE_BYTES + points * bytes_per_point
    if need <= share:
        return None
    shared = f" shared by {solves} concurrent solves" if solves > 1 else ""
    return (f"{what} needs {points} grid points, about {human_bytes(need)} of memory "
            f"(~{bytes_per_point / 1024:.3g} KB per point), more than the {human_bytes(share)} "
            f"this solve may use ({human_bytes(available)} available{shared}); loosen "
            "numerics.tolerance"
            + (" or run fewer workers" if solves > 1 else ""))
