"""Run one fuzz case through the CLI in-process, time-boxed, and judge its outcome.

Every case must end in one of two ways:

* a clean refusal: a non-zero exit and stderr of exactly one line starting
  ``regensus: error: ``;
* a valid result: exit 0, nothing that looks like a traceback, no ``nan``/``inf`` printed,
  and with ``--json`` one parseable JSON object whose numbers are all finite.

A case that runs longer than :data:`CASE_SECONDS` is stopped by an alarm and fails as a
hang: the CLI must refuse an oversized request quickly rather than start it.
"""

from __future__ import annotations

import contextlib
import io
import json
import math
import os
import re
import signal
import warnings
from pathlib import Path

from hypothesis import reject

from regensus.cli import main

__all__ = ["CASE_SECONDS", "SCALE", "CaseTimeout", "check_case", "run_case", "write_input"]

#: Multiplier of every fuzz test's example count: 1 in CI; set REGENSUS_FUZZ_SCALE=20 (say)
#: for a long local hunt.
SCALE = max(1, int(os.environ.get("REGENSUS_FUZZ_SCALE", "1")))

#: Wall-clock limit of one case [s]: far above any cheap run (< 1 s), far below a hang.
CASE_SECONDS = 20.0

ERROR_PREFIX = "regensus: error: "

# A number printed as text that no result may contain (word-bounded: "info" is fine).
_NON_FINITE = re.compile(r"(?<![\w.])[-+]?(nan|inf|infinity)(?![\w])", re.IGNORECASE)


class CaseTimeout(BaseException):
    """Raised by the alarm: the case ran past its time box (a BaseException, so that no
    ``except Exception`` in the code under test can swallow it)."""


def _on_alarm(signum, frame):
    raise CaseTimeout(f"no answer within {CASE_SECONDS} s")


def run_case(argv: list[str], seconds: float = CASE_SECONDS) -> tuple[int, str, str]:
    """Exit code, stdout and stderr of ``regensus ARGV``, stopped after `seconds`.

    An exception escaping :func:`regensus.cli.main` (which would be a traceback for a
    user) propagates, so the failing test shows it with the arguments.
    """
    stdout, stderr = io.StringIO(), io.StringIO()
    previous = signal.signal(signal.SIGALRM, _on_alarm)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        with (contextlib.redirect_stdout(stdout), contextlib.redirect_stderr(stderr),
              warnings.catch_warnings(record=True) as caught):
            # A Python warning reaches a user's terminal as two more stderr lines.
            warnings.simplefilter("always")
            code = main([str(a) for a in argv])
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)
    shown = "".join(f"{w.filename}:{w.lineno}: {w.category.__name__}: {w.message}\n"
                    for w in caught)
    return code, stdout.getvalue(), shown + stderr.getvalue()


def _reject_constant(text: str):
    raise ValueError(f"JSON holds the non-finite number {text}")


def _finite_numbers(value, where: str = "$") -> None:
    if isinstance(value, bool) or value is None or isinstance(value, str):
        return
    if isinstance(value, (int, float)):
        assert math.isfinite(value), f"non-finite number at {where}: {value!r}"
    elif isinstance(value, list):
        for i, item in enumerate(value):
            _finite_numbers(item, f"{where}[{i}]")
    elif isinstance(value, dict):
        for key, item in value.items():
            _finite_numbers(item, f"{where}.{key}")


def _problem(argv: list[str], code: int, out: str, err: str) -> str | None:
    """What is wrong with an outcome, or None when it is a clean refusal or a valid result."""
    if "Traceback" in err + out:
        return "a traceback"
    if code != 0:
        lines = err.strip("\n").split("\n")
        if len(lines) != 1 or not lines[0].startswith(ERROR_PREFIX) or lines[0] == ERROR_PREFIX:
            return "not one 'regensus: error: ' line on stderr"
        return None
    if "Warning: " in err:
        return "a Python warning on stderr"
    if _NON_FINITE.search(out):
        return "a non-finite number printed"
    if "--json" in argv:
        try:
            data = json.loads(out, parse_constant=_reject_constant)
            if not isinstance(data, dict):
                return "JSON output is not one object"
            _finite_numbers(data)
        except (ValueError, AssertionError) as exc:
            return f"bad JSON output ({exc})"
    return None


def check_case(argv: list[str], seconds: float = CASE_SECONDS,
               known_bug=None) -> tuple[int, str, str]:
    """Run `argv` and assert that it ends in a clean refusal or a valid result.

    Parameters
    ----------
    argv : list of str
        The command line after ``regensus``.
    seconds : float
        The time box.
    known_bug : callable, optional
        ``known_bug(argv, code, out, err) -> bool`` (``code`` None and ``err`` the exception
        ``"Type: message"`` when one escaped): whether a failing outcome is a bug
        already reported (in code another part of issue 9 owns, kept as a strict-xfail
        regression); a hypothesis example failing so is rejected, and the search goes on.

    Returns
    -------
    tuple
        ``(code, stdout, stderr)``, for tests that check more.
    """
    command = f"regensus {' '.join(map(str, argv))}"
    try:
        code, out, err = run_case(argv, seconds)
    except CaseTimeout:
        raise AssertionError(f"{command}: hangs (no answer within {seconds} s)") from None
    except Exception as exc:  # a traceback for a user: shown by pytest, unless known
        if known_bug is not None and known_bug(argv, None, "", f"{type(exc).__name__}: {exc}"):
            reject()
        raise
    problem = _problem(argv, code, out, err)
    if problem and known_bug is not None and known_bug(argv, code, out, err):
        reject()
    assert problem is None, (f"{command}: {problem}\nexit {code}\nstdout: {out[:2000]}\n"
                             f"stderr: {err[:2000]}")
    return code, out, err


def write_input(directory: Path, name: str, content: bytes | str) -> Path:
    """Write one input file (bytes as given, text as UTF-8 without newline translation)."""
    path = directory / name
    path.write_bytes(content if isinstance(content, bytes) else content.encode("utf-8"))
    return path
