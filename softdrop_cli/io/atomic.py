"""The one atomic-write helper: every file softdrop writes goes through :func:`atomic_write`."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path
from typing import Callable

from softdrop_cli.io.paths import OutputPathError, temp_prefix

__all__ = ["atomic_write"]


def atomic_write(path: str | os.PathLike, write: Callable[[Path], None], *,
                 overwrite: bool = True, fsync: bool = False, dry_run: bool = False) -> Path:
    """Write a file under a temporary name in its directory, then rename it into place.

    Parameters
    ----------
    path : str or path-like
        The file to write.
    write : callable
        ``write(tmp)`` writes the whole file to the temporary path ``tmp``
        (``.NAME.XXXXXXXX.tmp`` next to ``path``).
    overwrite : bool
        Replace an existing ``path`` (``os.replace``); False: never replace one, even one that
        appeared meanwhile (a hard link, atomic where the filesystem has them), and raise
        :class:`~softdrop_cli.io.paths.OutputPathError` instead.
    fsync : bool
        Flush the temporary file to disk before the rename.
    dry_run : bool
        Write the whole temporary file, then remove it (the check before a long computation
        that the real write will succeed).

    Returns
    -------
    Path
        ``path``. The file has the usual permissions (0666 less the umask); a failed write
        leaves no temporary file and the old ``path`` untouched.
    """
    out = Path(path)
    parent = out.parent if str(out.parent) else Path(".")
    fd, tmp_name = tempfile.mkstemp(prefix=temp_prefix(out), suffix=".tmp", dir=parent)
    os.close(fd)
    tmp = Path(tmp_name)
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes 0600; give the file the usual permissions
    try:
        write(tmp)
        if fsync:
            with open(tmp, "rb") as fh:
                os.fsync(fh.fileno())
        if not dry_run:
            if overwrite:
                os.replace(tmp, out)
            else:
                _move_no_clobber(tmp, out)
    finally:
        if tmp.exists():
            tmp.unlink()
    return out


def _move_no_clobber(tmp: Path, out: Path) -> None:
    """Move ``tmp`` to ``out`` unless ``out`` exists (atomic where hard links work)."""
    try:
        os.link(tmp, out)  # fails if out exists, atomically
    except FileExistsError:
        raise OutputPathError(f"{out}: file exists; use --force to overwrite it") from None
    except OSError:  # filesystem without hard links
        if out.exists():
            raise OutputPathError(f"{out}: file exists; use --force to overwrite it") from None
        os.replace(tmp, out)
        return
    tmp.unlink()
