"""The sweep journal: an append-only JSON-lines file next to the output, and the writer's lock.

``RESULTS.h5.journal`` starts with one header line and gets one line per finished point::

    {"type": "header", "format": "softdrop-sweep-journal/1", "grid_hash": "...", ...}
    {"type": "point", "index": 3, "hash": "...", "status": "ok", "message": "...",
     "values": {...}, "error_estimate": {...}, "wall_time_s": 0.21, "pid": 4242, "attempt": 1}
    {"type": "resume", "utc": "..."}          # each --resume appends one

Every line is written with a single ``write``, flushed and fsynced before the next point is
accepted, so after a crash the journal holds every point that finished, and at most its last
line is torn; :func:`read_journal` drops a torn last line (and :meth:`Journal.resume` truncates
it away) and refuses a journal damaged anywhere else. Floats are written with ``repr`` (exact
round trip; NaN as ``NaN``). The journal is kept after the sweep: it is the audit trail (one line
per computation) and what ``--resume`` continues from.

Each record carries ``"checksum"``: the SHA-256 of the record's canonical JSON without that key
(sorted keys, no spaces, NaN as ``NaN``). :func:`read_journal` verifies it: a point record that
fails it (edited by hand, damaged) is set aside in ``JournalContents.rejected`` with the reason,
and its point is computed again; a header that fails it refuses the journal. Journals of format
``softdrop-sweep-journal/1`` (before checksums) are read with their point records unverified.

``RESULTS.h5.lock`` is held with ``flock`` while a sweep writes; the kernel releases it when the
process dies, so a crash never leaves a stale lock. It is removed on a clean exit.
"""

from __future__ import annotations

import errno
import fcntl
import hashlib
import json
import os
import platform
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

__all__ = [
    "JOURNAL_FORMAT",
    "JournalError",
    "LockError",
    "journal_path",
    "lock_path",
    "Lock",
    "Journal",
    "JournalContents",
    "read_journal",
    "record_checksum",
]

JOURNAL_FORMAT = "softdrop-sweep-journal/2"
READABLE_FORMATS = ("softdrop-sweep-journal/1", JOURNAL_FORMAT)  # /1: no checksums


class JournalError(Exception):
    """The journal cannot be used (damaged, or written for another grid)."""


class LockError(Exception):
    """Another process holds the output's lock."""


def journal_path(out: str | os.PathLike) -> Path:
    out = Path(out)
    return out.with_name(out.name + ".journal")


def lock_path(out: str | os.PathLike) -> Path:
    out = Path(out)
    return out.with_name(out.name + ".lock")


def _fsync_dir(path: Path) -> None:
    try:
        fd = os.open(path.parent if str(path.parent) else ".", os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


class Lock:
    """Exclusive, non-blocking writer lock (``flock``) on ``<output>.lock``."""

    def __init__(self, out: str | os.PathLike):
        self.out = Path(out)
        self.path = lock_path(out)
        self._fd: int | None = None

    def acquire(self) -> "Lock":
        while True:
            fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError as exc:
                owner = ""
                try:
                    owner = os.pread(fd, 200, 0).decode("utf-8", "replace").strip()
                except OSError:
                    pass
                os.close(fd)
                if exc.errno in (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES):
                    raise LockError(
                        f"{self.out}: another softdrop sweep is writing it"
                        + (f" ({owner})" if owner else "")
                        + f"; lock {self.path}") from None
                raise
            # the file we locked must still be the one at the path (a previous holder may have
            # unlinked it between our open and our flock)
            try:
                same = os.stat(self.path).st_ino == os.fstat(fd).st_ino
            except FileNotFoundError:
                same = False
            if same:
                break
            os.close(fd)
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"pid {os.getpid()} on {platform.node()}\n".encode(), 0)
        self._fd = fd
        return self

    def release(self) -> None:
        if self._fd is None:
            return
        try:
            os.unlink(self.path)
        except FileNotFoundError:
            pass
        os.close(self._fd)  # closing releases the flock
        self._fd = None

    def __enter__(self) -> "Lock":
        return self.acquire()

    def __exit__(self, *exc: Any) -> None:
        self.release()


def record_checksum(record: dict[str, Any]) -> str:
    """SHA-256 of the record's canonical JSON, without its own ``checksum`` key."""
    body = {k: v for k, v in record.items() if k != "checksum"}
    text = json.dumps(body, sort_keys=True, separators=(",", ":"), allow_nan=True)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


@dataclass
class JournalContents:
    header: dict[str, Any] | None
    points: list[dict[str, Any]] = field(default_factory=list)  # in file order, checksums good
    point_lines: list[int] = field(default_factory=list)        # their line numbers
    n_resumes: int = 0
    good_size: int = 0       # bytes up to the end of the last complete, valid line
    torn: bool = False       # the last line was incomplete or invalid (dropped)
    # point records that fail their checksum: (line number, record, reason); not in ``points``
    rejected: list[tuple[int, dict[str, Any], str]] = field(default_factory=list)
    checksums: bool = True   # False for a format /1 journal (its records carry none)


def read_journal(path: str | os.PathLike) -> JournalContents:
    """Parse a journal, tolerating a torn last line. Raises ``JournalError`` if damaged."""
    path = Path(path)
    data = path.read_bytes()
    contents = JournalContents(header=None)
    offset = 0
    lines = data.split(b"\n")
    # a file ending in "\n" splits into [..., b""]: the final empty piece is not a line
    if lines and lines[-1] == b"":
        lines.pop()
        complete_last = True
    else:
        complete_last = False
    for number, raw in enumerate(lines, start=1):
        is_last = number == len(lines)
        try:
            record = json.loads(raw.decode("utf-8"))
            if not isinstance(record, dict) or "type" not in record:
                raise ValueError("not a journal record")
            if is_last and not complete_last:
                raise ValueError("no end of line")  # cut off mid-write, even if it parses
        except (ValueError, UnicodeDecodeError):
            if is_last:
                contents.torn = True
                break
            raise JournalError(f"{path}:{number}: damaged journal line (not a JSON record); "
                               "the journal cannot be resumed, use --force to start over") from None
        kind = record["type"]
        if number == 1:
            if kind != "header" or record.get("format") not in READABLE_FORMATS:
                raise JournalError(f"{path}: not a softdrop sweep journal "
                                   f"(first line is not a {JOURNAL_FORMAT} header)")
            contents.checksums = record.get("format") != READABLE_FORMATS[0]
            if contents.checksums and record.get("checksum") != record_checksum(record):
                raise JournalError(f"{path}:1: the journal header fails its checksum (edited or "
                                   "damaged); the journal cannot be resumed, use --force to "
                                   "start over")
            contents.header = record
        elif kind == "point":
            given = record.get("checksum")
            if given is None and not contents.checksums:
                contents.points.append(record)       # format /1: nothing to verify
                contents.point_lines.append(number)
            elif given != record_checksum(record):
                why = ("has no checksum" if given is None
                       else "fails its checksum (edited or damaged)")
                contents.rejected.append((number, record, why))
            else:
                contents.points.append(record)
                contents.point_lines.append(number)
        elif kind == "resume":
            contents.n_resumes += 1
        offset += len(raw) + 1
        contents.good_size = offset
    return contents


class Journal:
    """Appends records to a journal, one fsynced line each."""

    def __init__(self, path: str | os.PathLike, file: Any):
        self.path = Path(path)
        self._file = file

    @classmethod
    def create(cls, path: str | os.PathLike, header: dict[str, Any]) -> "Journal":
        """A new journal (replacing any old one) holding the header line."""
        path = Path(path)
        f = open(path, "wb")
        journal = cls(path, f)
        journal.append({"type": "header", "format": JOURNAL_FORMAT, **header})
        _fsync_dir(path)
        return journal

    @classmethod
    def resume(cls, path: str | os.PathLike, contents: JournalContents,
               note: dict[str, Any]) -> "Journal":
        """Reopen for appending after ``contents`` (a torn tail is cut off first)."""
        path = Path(path)
        f = open(path, "r+b")
        f.truncate(contents.good_size)
        f.seek(contents.good_size)
        journal = cls(path, f)
        journal.append({"type": "resume", **note})
        return journal

    def append(self, record: dict[str, Any]) -> None:
        record = dict(record)
        record["checksum"] = record_checksum(record)
        line = json.dumps(record, allow_nan=True, separators=(",", ":")) + "\n"
        self._file.write(line.encode("utf-8"))
        self._file.flush()
        os.fsync(self._file.fileno())

    def close(self) -> None:
        if not self._file.closed:
            self._file.close()

    def __enter__(self) -> "Journal":
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()
