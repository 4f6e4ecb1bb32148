"""Writing results: CSV tables, JSON and figures, each written then renamed into place.

A run that is interrupted never leaves a half-written file under its final name, and a
command's several files are all-or-nothing (:func:`staged_output`): written into a staging
directory inside the output directory and renamed into place only when every one was
written. Inside a command the provenance record (:mod:`regensus.output.provenance`) goes
into every JSON and CSV file.
"""

from __future__ import annotations

import csv
import errno
import io
import json
import math
import os
import re
import shutil
import tempfile
from contextlib import contextmanager, suppress
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np

from regensus import atomic, checks
from regensus.atomic import atomic_write_bytes, atomic_write_text
from regensus.errors import InputError, OutputError
from regensus.output import provenance


__all__ = [
    "check_output_dir",
    "prepare_output_dir",
    "atomic_write_text",
    "atomic_write_bytes",
    "write_csv",
    "read_csv",
    "write_json",
    "save_figure",
    "to_jsonable",
    "check_result",
    "is_non_negative_quantity",
    "staged_output",
    "STAGING_PREFIX",
]

#: Name prefix of the staging directories :func:`staged_output` makes inside ``--out``.
STAGING_PREFIX = ".regensus-staging-"

#: Names of results that cannot be negative: a power (unit W, or W/m^2 for a power
#: transmissibility), a variance or an RMS value.
_NON_NEGATIVE_NAME = re.compile(r"power|(^|_)(variance|rms|std)(_|$)|_w$|_w_per_m2$")


def is_non_negative_quantity(name: str) -> bool:
    """True when the result called `name` is a power, a variance or an RMS (never negative).

    Parameters
    ----------
    name : str
        A JSON key or CSV column name ("total_power_w", "ci_low_w", "frequency_hz").

    Returns
    -------
    bool
        True for names containing ``power``, or the word ``variance``, ``rms`` or ``std``
        (between underscores), or ending in ``_w`` or ``_w_per_m2`` (the unit W).
    """
    return bool(_NON_NEGATIVE_NAME.search(name.lower()))


def check_result(data, label: str = "result") -> None:
    """Refuse a result holding NaN, an infinity, or a negative power, variance or RMS.

    Used before anything is printed (``regensus ... --json`` and text) and by
    :func:`write_json` and :func:`write_csv`, so no such number ever reaches the user.

    Parameters
    ----------
    data : object
        Mappings, lists, tuples, numpy arrays and scalars, nested (as :func:`to_jsonable`);
        a number is checked as non-negative when its nearest key names a power, a variance
        or an RMS (:func:`is_non_negative_quantity`).
    label : str, optional
        What the result is, the start of the ``NAME`` in the message; default ``"result"``.

    Raises
    ------
    InputError
        One line, ``result realizations[2].total_power_w = nan: must be a finite number
        (...)``, for the first offending number.
    """
    _check_value(data, label, False)


def _check_value(value, where: str, non_negative: bool) -> None:
    if isinstance(value, Mapping):
        for key, item in value.items():
            _check_value(item, f"{where}.{key}", is_non_negative_quantity(str(key)) or non_negative)
    elif isinstance(value, (list, tuple, np.ndarray)):
        if isinstance(value, np.ndarray) and value.dtype.kind in "fc":
            _check_array(value, where, non_negative)
            return
        if isinstance(value, np.ndarray) and value.dtype.kind in "iubUS":
            return  # integers, booleans and text are always finite
        for index, item in enumerate(value):
            _check_value(item, f"{where}[{index}]", non_negative)
    elif isinstance(value, (float, np.floating, complex, np.complexfloating)):
        _check_array(np.asarray(value), where, non_negative)


def _check_array(array: np.ndarray, where: str, non_negative: bool) -> None:
    bad = ~np.isfinite(array)
    rule = ("must be a finite number (the inputs are outside what the model can compute: "
            "make the largest ones smaller)")
    if not bad.any() and non_negative and array.dtype.kind == "f":
        bad = array < 0
        rule = ("must be >= 0 (a power, a variance or an RMS value; a negative one means the "
                "run cannot resolve it: run longer or with more realizations)")
    if bad.any():
        index = tuple(int(i) for i in np.argwhere(bad)[0])
        suffix = "".join(f"[{i}]" for i in index)
        raise checks.invalid(f"{where}{suffix}", array[index].item(), rule)


def check_output_dir(path: str | Path) -> Path:
    """Check, without creating anything, that `path` is or can become a writable directory.

    Parameters
    ----------
    path : str or Path
        The output directory (``--out``).

    Returns
    -------
    Path

    Raises
    ------
    InputError
        If `path` is an existing file, or it (or the nearest existing parent it would be
        created in) is not a writable directory.
    """
    out = Path(path)
    if out.is_symlink() and not out.exists():  # exists() follows the link: it leads nowhere
        try:
            os.stat(out)
        except OSError as exc:
            if exc.errno == errno.ELOOP:
                raise _bad_out(out, "must be a directory (it is a loop of symbolic "
                                    "links)") from None
        raise _bad_out(out, "must be a directory (it is a symbolic link to nothing)")
    if out.exists() and not out.is_dir():
        raise _bad_out(out, "must be a directory (it is a file)")
    probe = out
    while not probe.exists():
        if probe.parent == probe:
            break
        probe = probe.parent
    if not probe.is_dir():
        raise _bad_out(out, f"must be a directory that can be created ({probe} is a file)")
    if not os.access(probe, os.W_OK | os.X_OK):
        what = "a writable directory" if probe == out else f"a directory that can be created in {probe}"
        raise _bad_out(out, f"must be {what} (permission denied)")
    return out


def _bad_out(out: Path, rule: str) -> InputError:
    return checks.invalid("--out", out, rule)  # a path is shown in full


# Output directory -> the outermost directory prepare_output_dir made for it, so that a run
# that then writes nothing (a failed write, Ctrl-C) leaves no empty directory behind either.
_CREATED: dict[Path, Path] = {}


def _remove_if_made_and_empty(out: Path) -> None:
    made = _CREATED.pop(out.absolute(), None)
    if made is None:
        return
    here = out.absolute()
    while True:
        try:
            here.rmdir()  # only an empty one: the pieces of an interrupted run stay
        except OSError:
            return
        if here == made:
            return
        here = here.parent


def prepare_output_dir(path: str | Path) -> Path:
    """Create `path` if needed and check that files can be written there.

    Parameters
    ----------
    path : str or Path
        The output directory (``--out``); parents are created too.

    Returns
    -------
    Path

    Raises
    ------
    InputError
        If `path` is an existing file, cannot be created, or is not writable.
    """
    out = check_output_dir(path)
    missing = out
    while not missing.parent.exists() and missing.parent != missing:
        missing = missing.parent
    if not out.exists():
        _CREATED[out.absolute()] = missing.absolute()
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise _bad_out(out, f"must be a directory that can be created ({exc.strerror})") from None
    try:
        with tempfile.NamedTemporaryFile(dir=out, prefix=".write-test-"):
            pass
    except OSError as exc:
        raise _bad_out(out, f"must be a writable directory ({exc.strerror})") from None
    return out


def write_csv(path: str | Path, columns: Mapping[str, Sequence], header_comment: str | None = None) -> Path:
    """Write equal-length columns as CSV (header row of column names), atomically.

    Parameters
    ----------
    path : str or Path
        The CSV file.
    columns : mapping of str to sequence
        Column name to values, all of one length; floats are written exactly (``repr``).
    header_comment : str, optional
        Written first as ``# ...`` lines (what the table is, units); inside a command the
        provenance record follows as one ``# provenance: {...}`` line.

    Returns
    -------
    Path

    Raises
    ------
    InputError
        If the columns differ in length, or a value is not finite or is a negative power,
        variance or RMS (see :func:`check_result`); nothing is written then.
    """
    names = list(columns)
    arrays = [list(np.asarray(columns[name]).ravel()) for name in names]
    lengths = {len(a) for a in arrays}
    if len(lengths) > 1:
        raise checks.invalid(f"CSV {path}, column lengths", sorted(lengths), "must all be equal")
    for name in names:
        _check_value(np.asarray(columns[name]).ravel(), f"CSV {Path(path).name}, column {name}",
                     is_non_negative_quantity(name))
    buffer = io.StringIO()
    if header_comment:
        for line in header_comment.splitlines():
            buffer.write(f"# {line}\n")
    record = provenance.current()
    if record is not None:
        buffer.write(f"# {provenance.comment_line(record)}\n")
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(names)
    for row in zip(*arrays):
        writer.writerow([_cell(v) for v in row])
    return _write(path, buffer.getvalue().encode("utf-8"))


def _cell(value) -> str:
    if isinstance(value, (float, np.floating)):
        return repr(float(value))
    return str(value)


def read_csv(path: str | Path) -> dict[str, list[str]]:
    """Read a CSV written by :func:`write_csv` (``#`` lines skipped) into columns of strings.

    Parameters
    ----------
    path : str or Path
        The CSV file.

    Returns
    -------
    dict of str to list of str
    """
    with open(path, newline="", encoding="utf-8") as handle:
        rows = [row for row in csv.reader(line for line in handle if not line.startswith("#"))]
    header, body = rows[0], rows[1:]
    return {name: [row[i] for row in body] for i, name in enumerate(header)}


def to_jsonable(value):
    """Convert numpy arrays/scalars (recursively) to JSON types; NaN/inf become None.

    Parameters
    ----------
    value : object
        Mappings, lists, tuples, numpy arrays and scalars, nested; other values pass through.
    """
    if isinstance(value, Mapping):
        return {str(k): to_jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [to_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return to_jsonable(value.tolist())
    if isinstance(value, (np.floating, float)):
        value = float(value)
        return value if math.isfinite(value) else None
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, np.bool_):
        return bool(value)
    return value


def write_json(path: str | Path, data) -> Path:
    """Write `data` as indented JSON, atomically.

    Parameters
    ----------
    path : str or Path
        The JSON file.
    data : object
        Anything :func:`to_jsonable` converts. Inside a command a dict gets the
        provenance record under the key ``provenance`` (unless it has one).

    Returns
    -------
    Path

    Raises
    ------
    InputError
        If `data` holds a number that is not finite or a negative power, variance or RMS
        (see :func:`check_result`); nothing is written then.
    """
    check_result(data, f"JSON {Path(path).name}")
    record = provenance.current()
    if record is not None and isinstance(data, Mapping) and "provenance" not in data:
        data = {**data, "provenance": record}
    return _write(path, (json.dumps(to_jsonable(data), indent=2) + "\n").encode("utf-8"))


def save_figure(figure, path: str | Path, **kwargs) -> Path:
    """Save a matplotlib figure atomically; the format follows the file suffix.

    Parameters
    ----------
    figure : matplotlib.figure.Figure
        The figure.
    path : str or Path
        Target file; ``.png``, ``.svg``, ... choose the format.
    **kwargs
        Passed to ``savefig`` (defaults ``dpi=120``, ``bbox_inches="tight"``).

    Returns
    -------
    Path
    """
    target = Path(path)
    buffer = io.BytesIO()
    kwargs.setdefault("dpi", 120)
    kwargs.setdefault("bbox_inches", "tight")
    figure.savefig(buffer, format=target.suffix.lstrip(".") or "png", **kwargs)
    return _write(target, buffer.getvalue())


def _write(path: str | Path, data: bytes) -> Path:
    """:func:`regensus.atomic.atomic_write_bytes`, its OSError naming `path`."""
    try:
        return atomic.atomic_write_bytes(path, data)
    except OSError as exc:
        exc.filename = os.fspath(path)
        raise


@contextmanager
def staged_output(out: str | Path, name: str = "--out"):
    """Write a command's files all-or-nothing: into a staging directory, then into `out`.

    Files are written into a fresh hidden directory inside `out` (same file system, so
    the final renames cannot run out of space). When the block ends normally each is
    renamed into `out`, replacing a file of the same name; if a rename fails, the files
    already moved are taken back and the replaced ones restored. When the block raises
    (a failed write, Ctrl-C), the staging directory is removed: no new file of the run is
    left under a final name.

    Parameters
    ----------
    out : str or Path
        The existing output directory.
    name : str, optional
        What `out` was given as, the ``NAME`` of the message; default ``"--out"``.

    Yields
    ------
    Path
        The staging directory to write into.

    Raises
    ------
    OutputError
        A write or rename failed with an ``OSError`` (disk full, permission, read-only):
        ``--out = 'DIR': must be writable (No space left on device writing road.png);
        nothing was written``.
    """
    target = Path(out)
    try:
        stage = Path(tempfile.mkdtemp(prefix=STAGING_PREFIX, dir=target))
    except OSError as exc:
        _remove_if_made_and_empty(target)
        raise _not_written(name, target, exc) from None
    done = False
    try:
        yield stage
        _promote(stage, target)
        done = True
    except OSError as exc:
        raise _not_written(name, target, exc) from None
    finally:
        shutil.rmtree(stage, ignore_errors=True)
        if done:
            _CREATED.pop(target.absolute(), None)
        else:  # nothing of the run was written: nor is a directory made for it left
            _remove_if_made_and_empty(target)


def _not_written(name: str, target: Path, exc: OSError) -> OutputError:
    what = f" writing {Path(exc.filename).name}" if exc.filename else ""
    reason = exc.strerror or str(exc)
    return checks.invalid(name, target, f"must be writable ({reason}{what}); nothing was written",
                          OutputError)


def _promote(stage: Path, target: Path) -> None:
    """Rename every file of `stage` into `target`, all or none."""
    names = sorted(p.name for p in stage.iterdir() if p.is_file() and not p.name.startswith("."))
    placed, backups = [], []
    try:
        for file_name in names:
            final = target / file_name
            if final.exists() and not final.is_dir():
                backup = stage / f".replaced.{file_name}"
                os.replace(final, backup)
                backups.append((backup, final))
            try:
                os.replace(stage / file_name, final)
            except OSError as exc:
                exc.filename = str(final)
                raise
            placed.append(final)
    except BaseException:
        for final in placed:
            with suppress(OSError):
                os.unlink(final)
        for backup, final in backups:
            with suppress(OSError):
                os.replace(backup, final)
        raise

