"""Helpers shared by the CLI tests: run ``regensus`` in-process and read its output."""

from __future__ import annotations

import json

from regensus.cli import main

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def run(capsys, *args):
    """Exit code, stdout and stderr of ``regensus ARGS`` (arguments turned into strings)."""
    code = main([str(a) for a in args])
    out, err = capsys.readouterr()
    return code, out, err


def run_json(capsys, *args):
    """The JSON object ``regensus ARGS --json`` prints, checking a clean exit."""
    code, out, err = run(capsys, *args, "--json")
    assert code == 0, err
    assert err == ""
    return json.loads(out)


class DiskFullAt:
    """Stands in for ``regensus.atomic.atomic_write_bytes``: the `at`-th write fails with
    ENOSPC (as a full disk would), the others are written."""

    def __init__(self, at: int) -> None:
        import regensus.atomic

        self.at, self.count, self.names = at, 0, []
        self.real = regensus.atomic.atomic_write_bytes

    def __call__(self, path, data):
        import errno
        import os

        self.count += 1
        self.names.append(os.path.basename(path))
        if self.count == self.at:
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        return self.real(path, data)
