"""Atomic file writes: a temporary file beside the target, renamed into place.

A run that is interrupted never leaves a half-written file under its final name. This sits
below every layer so that data files (driving cycles) and results share one writer.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

__all__ = ["atomic_write_bytes", "atomic_write_text"]


def _current_umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


_UMASK = _current_umask()


def atomic_write_bytes(path: str | Path, data: bytes) -> Path:
    """Write `data` to a temporary file beside `path`, then rename it to `path`.

    Parameters
    ----------
    path : str or path-like
        The final file name; its directory must exist.
    data : bytes
        The whole content.

    Returns
    -------
    pathlib.Path
        `path`.

    Raises
    ------
    OSError
        The write or the rename failed (disk full, permission); the temporary file is
        removed and the exception's ``filename`` is `path`.
    """
    target = Path(path)
    fd, tmp = tempfile.mkstemp(dir=target.parent, prefix=f".{target.name}.", suffix=".part")
    try:
        with os.fdopen(fd, "wb") as handle:
            handle.write(data)
        # mkstemp makes the file 0600; results get the usual mode under the umask.
        os.chmod(tmp, 0o666 & ~_UMASK)
        os.replace(tmp, target)
    except BaseException as exc:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        if isinstance(exc, OSError):
            # Name the file being written (a failed write() names none, a failed rename
            # the temporary name), so a caller's message can say which file failed.
            exc.filename = os.fspath(target)
        raise
    return target


def atomic_write_text(path: str | Path, text: str) -> Path:
    """Text version of :func:`atomic_write_bytes` (UTF-8).

    Parameters
    ----------
    path : str or path-like
        The final file name.
    text : str
        The whole content.

    Returns
    -------
    pathlib.Path
        `path`.
    """
    return atomic_write_bytes(path, text.encode("utf-8"))
