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
