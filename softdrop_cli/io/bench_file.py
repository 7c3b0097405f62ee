"""The HDF5 file of the benchmarks (``python -m softdrop_cli.bench --out``): writer and reader.

``/`` attrs: softdrop_format = "softdrop-bench/1", softdrop_version, header (versions, CPUs),
quick, created_utc. ``/<benchmark>/<column>``: one 1-D dataset per table column (float64, NaN
where a row has no number; a column holding any text is stored as UTF-8 strings); group attrs
title, doc, columns_json (column order), wall_time_s.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from datetime import datetime, timezone
from pathlib import Path
from typing import Any

import numpy as np

from softdrop_cli.io.atomic import atomic_write
from softdrop_cli.io.hdf5 import decode

__all__ = ["BENCH_FORMAT", "write_bench_file", "read_bench_file", "BenchData", "is_bench_file"]

BENCH_FORMAT = "softdrop-bench/1"


def write_bench_file(path: str | os.PathLike, tables: dict[str, tuple[list[dict], str, float]],
                     *, header: str, quick: bool = False) -> Path:
    """Write benchmark tables: name -> (rows, doc, wall time [s]), atomically."""
    import h5py

    import softdrop_cli

    def numeric(v: Any) -> bool:
        return isinstance(v, (int, float, np.number)) and not isinstance(v, bool)

    def write(tmp: Path) -> None:
        with h5py.File(tmp, "w") as h5:
            h5.attrs["softdrop_format"] = BENCH_FORMAT
            h5.attrs["softdrop_version"] = softdrop_cli.__version__
            h5.attrs["header"] = header
            h5.attrs["quick"] = int(quick)
            h5.attrs["created_utc"] = datetime.now(timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")
            for name, (rows, doc, wall) in tables.items():
                grp = h5.create_group(name)
                grp.attrs["title"] = doc.splitlines()[0] if doc else name
                grp.attrs["doc"] = doc
                grp.attrs["wall_time_s"] = wall
                cols: list[str] = []
                for r in rows:
                    cols += [k for k in r if k not in cols]
                grp.attrs["columns_json"] = json.dumps(cols)
                for c in cols:
                    vals = [r.get(c) for r in rows]
                    if all(numeric(v) or v in ("", None) for v in vals):
                        data = np.array([float(v) if numeric(v) else np.nan for v in vals])
                        grp.create_dataset(c, data=data)
                    else:
                        grp.create_dataset(c, data=["" if v is None else str(v) for v in vals],
                                           dtype=h5py.string_dtype("utf-8"))

    return atomic_write(Path(os.path.abspath(path)), write)


@dataclass
class BenchData:
    """One benchmark file, read back: benchmark -> column -> values."""

    path: str
    tables: dict[str, dict[str, np.ndarray]]
    titles: dict[str, str]
    header: str


def is_bench_file(h5: Any) -> bool:
    return decode(h5.attrs.get("softdrop_format", "")) == BENCH_FORMAT


def read_bench_file(path: str | os.PathLike, h5: Any = None) -> BenchData:
    """Read a benchmark file (``h5``: the file already open)."""
    if h5 is None:
        import h5py

        with h5py.File(path, "r") as opened:
            return read_bench_file(path, opened)
    tables, titles = {}, {}
    for name, grp in h5.items():
        cols = json.loads(decode(grp.attrs.get("columns_json", "[]"))) or list(grp)
        table = {}
        for c in cols:
            ds = grp[c]
            table[c] = (np.asarray(ds.asstr()[()], dtype=object) if ds.dtype.kind in "OSU"
                        else np.asarray(ds[()], float))
        tables[name] = table
        titles[name] = decode(grp.attrs.get("title", name))
    return BenchData(str(path), tables, titles, decode(h5.attrs.get("header", "")))
