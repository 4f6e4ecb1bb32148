"""Provenance: the record of what made a result file, written into the file itself.

Every result file a ``regensus`` command writes (CSV, JSON, the figure tables, the report)
carries one record: the software and its version, the command line, the command and its
resolved options, the resolved vehicle and harvester parameters (in full, so a rerun needs
no TOML file), the models, the seed and realizations, and a UTC timestamp. The command line
layer sets the record once per command (:func:`recording`); :func:`regensus.output.files.write_json`
and :func:`~regensus.output.files.write_csv` pick it up, so no command can forget it:

* JSON: under the top-level key ``provenance``;
* CSV: one comment line ``# provenance: {...}`` (one-line JSON) after the description;
* HTML: a ``<script type="application/json" id="regensus-provenance">`` block
  (:func:`html_block`).

:func:`read_provenance` reads it back (``regensus rerun``).
"""

from __future__ import annotations

import contextlib
import datetime
import html
import json
from collections.abc import Callable, Iterator, Mapping
from pathlib import Path

from regensus import checks
from regensus.errors import InputError
from regensus.input_files import UnreadableFile, read_input_bytes

__all__ = ["CSV_PREFIX", "HTML_ID", "current", "recording", "make_record", "comment_line",
           "html_block", "read_provenance", "request_identity",
           "VOLATILE_OPTIONS"]

#: The CSV comment line holding the record starts with this (after ``# ``).
CSV_PREFIX = "provenance: "
#: ``id`` of the HTML ``<script>`` element holding the record.
HTML_ID = "regensus-provenance"
#: Options that change where or how a run reports, never its numbers: left out of the
#: identity of a run (:func:`request_identity`).
VOLATILE_OPTIONS = ("out", "as_json", "quiet", "resume", "workers", "scheduler")

_state: dict = {"builder": None, "record": None}


@contextlib.contextmanager
def recording(builder: Callable[[], dict]) -> Iterator[None]:
    """Make `builder`'s record the provenance of every file written inside the block.

    Parameters
    ----------
    builder : callable
        Returns the record (:func:`make_record`); called once, when the first file is
        written, so a command that writes nothing never resolves it.
    """
    saved = dict(_state)
    _state.update(builder=builder, record=None)
    try:
        yield
    finally:
        _state.clear()
        _state.update(saved)


def current() -> dict | None:
    """The record of the command running now, or None outside :func:`recording`.

    Returns
    -------
    dict or None
    """
    if _state["record"] is None and _state["builder"] is not None:
        _state["record"] = _state["builder"]()
    return _state["record"]


def make_record(command: str, options: Mapping, argv, parameters: Mapping,
                models, inputs: Mapping | None = None) -> dict:
    """The provenance record of one command.

    Parameters
    ----------
    command : str
        The command's name (``"road"``).
    options : mapping
        Its resolved options, by parameter name (``seed``, ``realizations``, ...).
    argv : sequence of str
        The command line after the program name, as given.
    parameters : mapping
        ``{"vehicle": {...}, "harvester": {...}}``: every resolved value.
    models : sequence of str
        The models the command ran.
    inputs : mapping, optional
        Input files the options name, each ``{"path": ..., "sha256": ...}``; default none.

    Returns
    -------
    dict
        ``software``, ``version``, ``argv``, ``command``, ``options``, ``parameters``,
        ``models``, ``seed``, ``realizations``, ``inputs``, ``created_utc``.
    """
    from regensus import __version__

    options = _plain(dict(options))
    return {
        "software": "regensus", "version": __version__, "argv": [str(a) for a in argv],
        "command": command, "options": options,
        "parameters": {k: dict(parameters[k]) for k in ("vehicle", "harvester")},
        "models": list(models), "seed": options.get("seed"),
        "realizations": options.get("realizations"), "inputs": _plain(dict(inputs or {})),
        "created_utc": datetime.datetime.now(datetime.timezone.utc).strftime(
            "%Y-%m-%dT%H:%M:%SZ"),
    }


def _plain(value):
    """Tuples as lists, paths as text, recursively (JSON-able option values)."""
    if isinstance(value, Mapping):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, Path):
        return str(value)
    return value


def request_identity(record: Mapping) -> dict:
    """What fixes a run's numbers: the record without command line, time and the
    :data:`VOLATILE_OPTIONS`.

    Parameters
    ----------
    record : mapping
        A record of :func:`make_record`.

    Returns
    -------
    dict
    """
    keep = {k: v for k, v in record.items() if k not in ("argv", "created_utc")}
    keep["options"] = {k: v for k, v in record["options"].items() if k not in VOLATILE_OPTIONS}
    return keep


def comment_line(record: Mapping) -> str:
    """The CSV comment of `record`: ``provenance: {...}`` (one line, without the ``# ``).

    Parameters
    ----------
    record : mapping

    Returns
    -------
    str
    """
    return CSV_PREFIX + json.dumps(record, sort_keys=True, separators=(",", ":"))


def html_block(record: Mapping | None) -> str:
    """The record as an HTML ``<script type="application/json">`` element (empty for None).

    Parameters
    ----------
    record : mapping or None

    Returns
    -------
    str
    """
    if record is None:
        return ""
    # Inside <script> only "</" could end the element early; escape it.
    text = json.dumps(record, sort_keys=True).replace("</", "<\\/")
    return (f"<h2>Provenance</h2><pre>{html.escape(json.dumps(record, indent=1))}</pre>"
            f'<script type="application/json" id="{HTML_ID}">{text}</script>')


def read_provenance(path: str | Path, name: str = "RESULT") -> tuple[dict, str]:
    """The provenance record of a result file, and the file's kind.

    Parameters
    ----------
    path : str or Path
        A JSON or CSV file a ``regensus`` command wrote.
    name : str, optional
        What the file was given as, the ``NAME`` of the messages; default ``"RESULT"``.

    Returns
    -------
    record : dict
    kind : {"json", "csv"}

    Raises
    ------
    InputError
        One line: the file cannot be read, is neither JSON nor CSV, holds no record, or
        its record is broken (not JSON, or without its keys).
    """
    target = Path(path)
    kind = target.suffix.lower().lstrip(".")
    if kind not in ("json", "csv"):
        raise checks.invalid(name, target, "must be a .json or .csv result file regensus wrote")
    try:
        text = read_input_bytes(target, f"a .{kind} file").decode("utf-8")
    except UnreadableFile as exc:
        raise checks.invalid(name, target, exc.rule) from None
    except UnicodeDecodeError as exc:
        raise checks.invalid(name, target, f"must be UTF-8 text ({exc.reason} at byte "
                             f"{exc.start})") from None
    raw = _json_record(text, target, name) if kind == "json" else _csv_record(text, target, name)
    if raw is None:
        raise checks.invalid(name, target, "must hold the provenance record regensus "
                             "writes (this file has none: written by hand, or by a version "
                             "before records)")
    record = raw
    if isinstance(raw, str):
        try:
            record = json.loads(raw)
        except json.JSONDecodeError as exc:
            raise _broken(name, target, f"not JSON: {exc.msg}") from None
    missing = [k for k in ("software", "version", "command", "options", "parameters")
               if not isinstance(record, Mapping) or k not in record]
    if missing:
        raise _broken(name, target, f"no {missing[0]!r}")
    if record["software"] != "regensus":
        raise _broken(name, target, f"software {record['software']!r}")
    return dict(record), kind


def _broken(name: str, target: Path, why: str) -> InputError:
    return checks.invalid(name, target, f"must hold a whole provenance record ({why})")


def _json_record(text: str, target: Path, name: str):
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise checks.invalid(name, target, f"must be a JSON file ({exc.msg} at line "
                             f"{exc.lineno})") from None
    return data.get("provenance") if isinstance(data, dict) else None


def _csv_record(text: str, target: Path, name: str):
    for line in text.splitlines():
        if not line.startswith("#"):
            return None
        body = line[1:].strip()
        if body.startswith(CSV_PREFIX.strip()):
            return body[len(CSV_PREFIX.strip()):].strip()
    return None
