"""One set of input checks, one message style.

Every error a user can cause reads ``NAME = VALUE: RULE`` on one line, for example::

    harvester.gear_ratio = -1: must be a finite number > 0
    speed_m_per_s = nan: must be a finite number >= 0
    road class = 'Z': must be one of A, B, C, D, E, F, G, H (case-insensitive)

``NAME`` is what the user typed or the parameter's documented name, ``VALUE`` a short
rendering of the offending value and ``RULE`` what a valid value looks like. The checks
return the cleaned value (a Python float or int) so a caller validates and converts in one
call. They raise :class:`~regensus.errors.InputError` unless told to raise another
:class:`~regensus.errors.RegensusError` type (parameters raise
:class:`~regensus.errors.ParameterError`).
"""

from __future__ import annotations

import math
import numbers
import os
from collections.abc import Iterable
from typing import Any

import numpy as np

from regensus.errors import InputError, RegensusError

__all__ = [
    "format_value",
    "invalid",
    "real",
    "finite",
    "positive",
    "non_negative",
    "in_interval",
    "integer",
    "one_of",
]

_MAX_VALUE_CHARS = 60


def format_value(value: Any) -> str:
    """Short one-line rendering of `value` for an error message.

    Arrays and long sequences are shown by type and shape; other values by ``repr``, cut to
    60 characters. Floats use ``repr`` so the user sees exactly what was read (``nan``,
    ``1e+300``); a path (``os.PathLike``) is shown in full.

    Parameters
    ----------
    value : object
        Any value.

    Returns
    -------
    str
    """
    if isinstance(value, np.ndarray) or (isinstance(value, (list, tuple)) and len(value) > 4):
        return f"<{type(value).__name__} of shape {np.shape(value)}>"
    if isinstance(value, (float, np.floating)):
        return repr(float(value))
    if isinstance(value, os.PathLike):
        return repr(os.fspath(value))  # a path in full: the user needs all of it
    text = " ".join(repr(value).split())
    return text if len(text) <= _MAX_VALUE_CHARS else text[: _MAX_VALUE_CHARS - 3] + "..."


def invalid(name: str, value: Any, rule: str, error: type[RegensusError] = InputError) -> RegensusError:
    """The error for `value` of `name` breaking `rule`, in the one message style.

    Parameters
    ----------
    name : str
        The parameter, option or file the value belongs to.
    value : object
        The offending value (rendered with :func:`format_value`).
    rule : str
        What a valid value looks like, starting with a verb ("must be ...").
    error : type, optional
        Exception class to build, default :class:`~regensus.errors.InputError`.

    Returns
    -------
    RegensusError
        The exception, for the caller to ``raise``.
    """
    return error(f"{name} = {format_value(value)}: {rule}")


def real(name: str, value: Any, error: type[RegensusError] = InputError) -> float:
    """`value` as a float; booleans, strings and other non-numbers are refused.

    Parameters
    ----------
    name : str
        Name used in the error message.
    value : object
        A real number (Python or NumPy scalar).
    error : type, optional
        Exception class raised, default :class:`~regensus.errors.InputError`.

    Returns
    -------
    float
        The value (may be NaN or infinite; see :func:`finite`).
    """
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise invalid(name, value, "must be a number", error)
    return float(value)


def finite(name: str, value: Any, error: type[RegensusError] = InputError) -> float:
    """`value` as a finite float.

    Parameters
    ----------
    name : str
        Name used in the error message.
    value : object
        A real number.
    error : type, optional
        Exception class raised, default :class:`~regensus.errors.InputError`.

    Returns
    -------
    float
    """
    return _real_where(name, value, math.isfinite, "must be a finite number", error)


def positive(name: str, value: Any, error: type[RegensusError] = InputError, unit: str = "") -> float:
    """`value` as a finite float > 0.

    Parameters
    ----------
    name : str
        Name used in the error message.
    value : object
        A real number.
    error : type, optional
        Exception class raised, default :class:`~regensus.errors.InputError`.
    unit : str, optional
        Unit shown after the bound in the rule ("s", "m/s"); default none.

    Returns
    -------
    float
    """
    return _real_where(name, value, lambda x: math.isfinite(x) and x > 0.0,
                       f"must be a finite number > 0{_unit(unit)}", error)


def non_negative(name: str, value: Any, error: type[RegensusError] = InputError,
                 unit: str = "") -> float:
    """`value` as a finite float >= 0.

    Parameters
    ----------
    name : str
        Name used in the error message.
    value : object
        A real number.
    error : type, optional
        Exception class raised, default :class:`~regensus.errors.InputError`.
    unit : str, optional
        Unit shown after the bound in the rule; default none.

    Returns
    -------
    float
    """
    return _real_where(name, value, lambda x: math.isfinite(x) and x >= 0.0,
                       f"must be a finite number >= 0{_unit(unit)}", error)


def in_interval(name: str, value: Any, low: float, high: float, *, closed: str = "both",
                error: type[RegensusError] = InputError, unit: str = "", why: str = "") -> float:
    """`value` as a finite float inside an interval.

    Parameters
    ----------
    name : str
        Name used in the error message.
    value : object
        A real number.
    low, high : float
        Interval ends (``-inf`` / ``inf`` for a half-line).
    closed : {"both", "left", "right", "neither"}, optional
        Which ends belong to the interval; default both.
    error : type, optional
        Exception class raised, default :class:`~regensus.errors.InputError`.
    unit : str, optional
        Unit shown after the interval; default none.
    why : str, optional
        Reason appended to the rule ("the centre of gravity must lie between the axles").

    Returns
    -------
    float
    """
    left_closed = closed in ("both", "left")
    right_closed = closed in ("both", "right")

    def inside(x: float) -> bool:
        return (math.isfinite(x) and (x >= low if left_closed else x > low)
                and (x <= high if right_closed else x < high))

    opening = "[" if left_closed else "("
    closing = "]" if right_closed else ")"
    reason = f" ({why})" if why else ""
    return _real_where(name, value, inside,
                       f"must lie in {opening}{low:g}, {high:g}{closing}{_unit(unit)}{reason}", error)


def integer(name: str, value: Any, minimum: int | None = None, maximum: int | None = None,
            error: type[RegensusError] = InputError) -> int:
    """`value` as an int within optional bounds; floats, even whole ones, are refused.

    Parameters
    ----------
    name : str
        Name used in the error message.
    value : object
        An integer (Python or NumPy).
    minimum, maximum : int, optional
        Inclusive bounds; default none.
    error : type, optional
        Exception class raised, default :class:`~regensus.errors.InputError`.

    Returns
    -------
    int
    """
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Integral):
        raise invalid(name, value, f"must be an integer{_bounds(minimum, maximum)}", error)
    out = int(value)
    if (minimum is not None and out < minimum) or (maximum is not None and out > maximum):
        raise invalid(name, out, f"must be an integer{_bounds(minimum, maximum)}", error)
    return out


def one_of(name: str, value: Any, choices: Iterable[str], error: type[RegensusError] = InputError,
           case_sensitive: bool = True) -> str:
    """`value` if it is one of `choices` (optionally ignoring case and surrounding blanks).

    Parameters
    ----------
    name : str
        Name used in the error message.
    value : object
        The word to check.
    choices : iterable of str
        The valid words; the returned value is spelled as here.
    error : type, optional
        Exception class raised, default :class:`~regensus.errors.InputError`.
    case_sensitive : bool, optional
        If False, match ignoring case and strip blanks; default True.

    Returns
    -------
    str
        The matching choice.
    """
    options = tuple(choices)
    if isinstance(value, str):
        key = value if case_sensitive else value.strip().casefold()
        for choice in options:
            if key == (choice if case_sensitive else choice.casefold()):
                return choice
    suffix = "" if case_sensitive else " (case-insensitive)"
    raise invalid(name, value, f"must be one of {', '.join(options)}{suffix}", error)


def _real_where(name: str, value: Any, holds, rule: str, error: type[RegensusError]) -> float:
    """`value` as a float for which ``holds(value)`` is true, else the error stating `rule`."""
    out = real(name, value, error)
    if not holds(out):
        raise invalid(name, out, rule, error)
    return out


def _unit(unit: str) -> str:
    return f" {unit}" if unit else ""


def _bounds(minimum: int | None, maximum: int | None) -> str:
    if minimum is not None and maximum is not None:
        return f" from {minimum} to {maximum}"
    if minimum is not None:
        return f" >= {minimum}"
    if maximum is not None:
        return f" <= {maximum}"
    return ""
