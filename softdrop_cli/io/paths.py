"""Output paths: checked before any work, so a long computation never ends on a write that
cannot happen."""

from __future__ import annotations

import errno
import os
import tempfile
from pathlib import Path

__all__ = ["OutputPathError", "check_output_path", "temp_prefix", "short_path"]


class OutputPathError(Exception):
    """The output file cannot be written where asked (bad input: checked before solving)."""


def temp_prefix(out: Path) -> str:
    """The prefix of an output's temporary sibling: ``.NAME.`` (then 8 random + ``.tmp``)."""
    return f".{out.name}."


def short_path(path: Path | str) -> str:
    """A path for a message: very long names abbreviated."""
    text = str(path)
    return text if len(text) <= 80 else f"{text[:40]}...{text[-20:]}"


def check_output_path(path: str | os.PathLike, force: bool = False,
                      inputs: tuple[str | os.PathLike, ...] = ()) -> Path:
    """Refuse, before any work, an output that cannot or may not be written.

    Parameters
    ----------
    path : str or path-like
        The output file.
    force : bool
        Allow replacing an existing file.
    inputs : tuple of paths
        The command's input files, which the output may not be.

    Returns
    -------
    Path
        ``path``.

    Raises
    ------
    OutputPathError
        For a directory, a missing or read-only directory, an existing file (without
        ``force``), one of the ``inputs``, or a name whose temporary sibling
        (``.NAME.XXXXXXXX.tmp``, created and removed here) cannot be created.
    """
    out = Path(path)
    parent = out.parent if str(out.parent) else Path(".")
    name_max = 255
    try:
        if out.is_dir():
            raise OutputPathError(f"{out}: is a directory; give a file name such as "
                                  f"{out}/scene.h5")
        if not parent.is_dir():
            raise OutputPathError(f"{out}: output directory {parent} does not exist")
        if not os.access(parent, os.W_OK | os.X_OK):
            raise OutputPathError(f"{out}: output directory {parent} is not writable")
        for given in inputs:
            same = os.path.abspath(out) == os.path.abspath(given)
            if not same and out.exists() and Path(given).exists():
                same = os.path.samefile(out, given)
            if same:
                raise OutputPathError(f"{out}: is an input file of this command ({given}); give "
                                      "the output another name")
        if out.exists() and not force:
            raise OutputPathError(f"{out}: file exists; use --force to overwrite it")
        try:
            name_max = os.pathconf(parent, "PC_NAME_MAX")
        except (OSError, ValueError):
            name_max = 255
        temp_bytes = len(os.fsencode(out.name)) + 14  # ".NAME." + 8 random + ".tmp"
        if temp_bytes > name_max:
            raise OSError(errno.ENAMETOOLONG, "File name too long")
        fd, tmp = tempfile.mkstemp(prefix=temp_prefix(out), suffix=".tmp", dir=parent)
        os.close(fd)
        os.unlink(tmp)
    except OSError as exc:  # a name too long for the filesystem, ...
        if exc.errno == errno.ENAMETOOLONG:
            raise OutputPathError(
                f"{short_path(out)}: file name too long ({len(os.fsencode(out.name))} bytes): the "
                f"temporary name .NAME.XXXXXXXX.tmp written first needs 14 more, the limit in "
                f"{short_path(parent)} is {name_max} bytes; give a shorter name") from None
        raise OutputPathError(f"{short_path(out)}: cannot write there: "
                              f"{exc.strerror or exc}") from None
    return out
