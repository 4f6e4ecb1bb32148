"""Reading a user's input file (parameter TOML, cycle CSV, result file) within bounds.

A path may name anything: a FIFO or ``/dev/zero`` would make a plain ``read()`` wait or
fill memory for ever, a symbolic link loop fails deep inside ``open``. Only regular files up
to :data:`MAX_INPUT_FILE_BYTES` are read; everything else is refused with the rule, which the
caller puts after its own ``NAME = PATH:``.
"""

from __future__ import annotations

import errno
import os
import stat
from pathlib import Path

__all__ = ["MAX_INPUT_FILE_BYTES", "UnreadableFile", "read_input_bytes"]

#: Largest input file read [bytes]: 64 MiB holds a cycle of over two million samples,
#: hundreds of times the longest standard cycle, and any parameter file.
MAX_INPUT_FILE_BYTES = 64 * 2**20


class UnreadableFile(Exception):
    """Why a file cannot be read as input.

    Parameters
    ----------
    rule : str
        The rule the file breaks, e.g. ``"must exist"``.
    """

    def __init__(self, rule: str) -> None:
        super().__init__(rule)
        self.rule = rule


def read_input_bytes(path: str | Path, kind: str = "file") -> bytes:
    """The bytes of a regular file of at most :data:`MAX_INPUT_FILE_BYTES`.

    Parameters
    ----------
    path : str or path-like
        The file.
    kind : str, optional
        What the file should be, for the rule on a directory ("a CSV file"); default "file".

    Returns
    -------
    bytes

    Raises
    ------
    UnreadableFile
        Missing, a directory, a device, FIFO or socket, a symbolic link loop, too large or
        unreadable; its ``rule`` says which.
    """
    try:
        info = os.stat(path)
    except FileNotFoundError:
        raise UnreadableFile("must exist") from None
    except OSError as exc:
        if exc.errno == errno.ELOOP:
            raise UnreadableFile("must not be a loop of symbolic links") from None
        raise UnreadableFile(f"must be readable ({exc.strerror or exc})") from None
    if stat.S_ISDIR(info.st_mode):
        raise UnreadableFile(f"must be {kind} (it is a directory)")
    if not stat.S_ISREG(info.st_mode):
        raise UnreadableFile(f"must be {kind} (it is a device, FIFO or socket, which may "
                             "never end)")
    limit = f"must be at most {MAX_INPUT_FILE_BYTES / 2**20:.3g} MiB"
    if info.st_size > MAX_INPUT_FILE_BYTES:
        raise UnreadableFile(f"{limit} (it is {info.st_size / 2**20:.3g} MiB)")
    try:
        with open(path, "rb") as handle:
            data = handle.read(MAX_INPUT_FILE_BYTES + 1)
    except OSError as exc:
        raise UnreadableFile(f"must be readable ({exc.strerror or exc})") from None
    if len(data) > MAX_INPUT_FILE_BYTES:  # it grew after the stat
        raise UnreadableFile(limit)
    return data
