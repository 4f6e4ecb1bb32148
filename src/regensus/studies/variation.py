"""One varied parameter of a design sweep, read from ``--vary``, and a design's parameters.

A :class:`Variation` is ``section.key=START:STOP:N[:log]`` (N points from START to STOP,
linearly or log-spaced) or ``section.key=v1,v2,...``; its values are exact decimal echoes
(see :class:`Variation`). For the optimizer a variation is a pair of bounds,
``section.key=LOW:HIGH[:log]`` (:meth:`Variation.from_bounds_text`, :func:`check_bounds`).
Only numeric parameters vary (a word such as ``harvester.transmission`` is refused).
:func:`design_parameters` assigns one design's values over the base parameters, so every
range and rule across parameters applies.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from regensus import checks
from regensus.errors import ParameterError
from regensus.parameters import ParameterSet, split_dotted

__all__ = ["MAX_VARIATION_POINTS", "Variation", "check_bounds", "check_variations",
           "design_parameters"]

#: Most points of one variation (a typo such as 1:2:1e9 is refused before any allocation).
MAX_VARIATION_POINTS = 100_000

_FORM = ("must be written section.key=START:STOP:N[:log] or section.key=v1,v2,..., e.g. "
         "harvester.load_resistance_ohm=1:100:12:log")
_BOUNDS_FORM = ("must be written section.key=LOW:HIGH[:log] (the optimizer's bounds), e.g. "
                "harvester.load_resistance_ohm=1:100:log")


def _check_numeric(key: str) -> None:
    """Refuse a parameter that holds a word (``harvester.transmission``): only numbers vary."""
    import dataclasses

    from regensus.parameters import HarvesterParameters, VehicleParameters

    section, name = split_dotted(key, name="--vary")
    cls = VehicleParameters if section == "vehicle" else HarvesterParameters
    kind = next(str(f.type) for f in dataclasses.fields(cls) if f.name == name)
    if "float" not in kind and "int" not in kind:
        raise checks.invalid("--vary", key, f"must name a numeric parameter ({key} is a word: "
                             f"give it with --set {key}=... and vary numbers only)",
                             ParameterError)


@dataclass(frozen=True)
class Variation:
    """One varied parameter and its values.

    Parameters
    ----------
    key : str
        The dotted parameter name, exactly as given (``"harvester.load_resistance_ohm"``).
    values : tuple of float
        Its values, each an exact decimal echo: a range's ends are START and STOP exactly,
        its inner points the nearest floats to the exact decimals (``0.1:0.5:5`` gives 0.2,
        not 0.30000000000000004 for 0.3), a log range's rounded to 15 digits.
    log : bool, optional
        A log-spaced range (``:log``); the optimizer then searches in log space. Default
        False.
    """

    key: str
    values: tuple
    log: bool = False

    def __post_init__(self) -> None:
        _check_numeric(self.key)
        values = tuple(checks.finite(f"{self.key} value", v, ParameterError) + 0.0
                       for v in (self.values if isinstance(self.values, (tuple, list))
                                 else (self.values,)))
        if not values or len(set(values)) != len(values):
            raise checks.invalid("--vary", self.key, "must have distinct values, at least one",
                                 ParameterError)
        if self.log and min(values) <= 0:
            raise checks.invalid("--vary", self.key, "must have values > 0 for a log range",
                                 ParameterError)
        object.__setattr__(self, "values", values)
        object.__setattr__(self, "log", bool(self.log))

    @classmethod
    def from_text(cls, text: str) -> Variation:
        """Read ``section.key=START:STOP:N[:log]`` or ``section.key=v1,v2,...``.

        Parameters
        ----------
        text : str
            The ``--vary`` text. A range has N >= 1 points from START to STOP (START <= STOP,
            START = STOP only for N = 1; START > 0 for ``:log``); a list has distinct values.

        Returns
        -------
        Variation

        Raises
        ------
        ParameterError
            ``--vary = '...': must ...`` in one line: a malformed text, an unknown key (the
            nearest is suggested), a non-number, NaN or infinity, a range with no points.
        """
        if not isinstance(text, str):
            raise checks.invalid("--vary", text, _FORM, ParameterError)
        name, sep, spec = text.partition("=")
        if not sep or not name.strip() or not spec.strip():
            raise checks.invalid("--vary", text, _FORM, ParameterError)
        key = name.strip()
        _check_numeric(key)  # an unknown key (the nearest suggested) or a word
        parts = [p.strip() for p in spec.split(":")]
        if len(parts) == 1:
            return cls(key, _listed(text, parts[0]), False)
        if len(parts) not in (3, 4):
            raise checks.invalid("--vary", text, _FORM, ParameterError)
        log = len(parts) == 4
        if log and parts[3].lower() != "log":
            raise checks.invalid("--vary", text, f"must end in :log for a log range, or "
                                 f"{_FORM[5:]}", ParameterError)
        if parts[2].lower() == "log":
            raise _bad(text, "must give the number of points N before :log "
                       "(START:STOP:N:log; bounds LOW:HIGH:log are for regensus optimize)")
        start, stop = (_number(text, p) for p in parts[:2])
        n = _count(text, parts[2])
        return cls(key, _range(text, start, stop, n, log), log)

    @classmethod
    def from_bounds_text(cls, text: str, warnings: list | None = None) -> Variation:
        """Read the optimizer's bounds ``section.key=LOW:HIGH[:log]``.

        A sweep's ``LOW:HIGH:N[:log]`` is accepted too: N is not used (the optimizer
        chooses its own points) and a warning saying so is appended to `warnings`.

        Parameters
        ----------
        text : str
            The ``--vary`` text: LOW < HIGH, both inside the parameter's valid range
            (:data:`~regensus.parameters.VALID_RANGES`), LOW > 0 for ``:log``.
        warnings : list, optional
            Where the warning about an unused N goes (one line); default: not kept.

        Returns
        -------
        Variation
            Its values the two bounds.

        Raises
        ------
        ParameterError
            ``--vary = '...': must ...`` in one line: a list of values (bounds need a
            range), a malformed text, an unknown key or a word, LOW >= HIGH, a bound
            outside the valid range.
        """
        if not isinstance(text, str):
            raise checks.invalid("--vary", text, _BOUNDS_FORM, ParameterError)
        name, sep, spec = text.partition("=")
        if not sep or not name.strip() or not spec.strip():
            raise checks.invalid("--vary", text, _BOUNDS_FORM, ParameterError)
        key = name.strip()
        _check_numeric(key)
        parts = [p.strip() for p in spec.split(":")]
        if len(parts) == 1:
            raise _bad(text, "must be a range LOW:HIGH[:log] for the optimizer (its bounds; "
                       "a list of values is for regensus sweep)")
        log = parts[-1].lower() == "log"
        numbers = parts[:-1] if log else parts
        if len(numbers) not in (2, 3):
            raise checks.invalid("--vary", text, _BOUNDS_FORM, ParameterError)
        low, high = (_number(text, p) for p in numbers[:2])
        if len(numbers) == 3:
            _count(text, numbers[2], most=None)  # a whole number, but any: it is not used
            if warnings is not None:
                warnings.append(f"--vary {text}: N = {numbers[2]} is not used by the "
                                f"optimizer (it searches between {low!r} and {high!r} at "
                                f"points of its own)")
        if not low < high:
            raise _bad(text, f"must have LOW < HIGH (from {low!r} to {high!r} is no range "
                       f"to optimize over)")
        if log and low <= 0:
            raise _bad(text, f"must have LOW > 0 for a log range (LOW = {low!r})")
        _check_in_valid_range(text, key, low, high)
        return cls(key, (low, high), log)

    @property
    def bounds(self) -> tuple:
        """``(low, high)``: the smallest and largest value, the optimizer's bounds."""
        return (min(self.values), max(self.values))

    def to_dict(self) -> dict:
        """The variation as plain data: ``key``, ``values`` (a list), ``log``.

        Returns
        -------
        dict
        """
        return {"key": self.key, "values": list(self.values), "log": self.log}


def _bad(text: str, rule: str) -> ParameterError:
    return checks.invalid("--vary", text, rule, ParameterError)


def _number(text: str, part: str) -> float:
    try:
        value = float(part)
    except ValueError:
        raise _bad(text, f"must hold numbers ({part!r} is not a number)") from None
    if not math.isfinite(value):
        raise _bad(text, f"must hold finite numbers ({part!r} is not)")
    return value + 0.0  # -0.0 as 0.0


def _check_in_valid_range(text: str, key: str, low: float, high: float) -> None:
    """Refuse bounds outside the parameter's valid range: every design there is invalid."""
    from regensus.parameters import VALID_RANGES

    valid = VALID_RANGES.get(key)
    if valid is None:
        return
    inside = ((valid.low < low if valid.low_open else valid.low <= low) and high <= valid.high)
    if not inside:
        opening = "(" if valid.low_open else "["
        unit = f" {valid.unit}" if valid.unit else ""
        raise _bad(text, f"must have bounds inside the valid range {opening}{valid.low:g}, "
                   f"{valid.high:g}]{unit} of {key} ({valid.reason})")


def _count(text: str, part: str, most: int | None = MAX_VARIATION_POINTS) -> int:
    try:
        number = float(part)
    except ValueError:
        number = math.nan
    if not (math.isfinite(number) and number == int(number)):
        raise _bad(text, f"must have a whole number of points N ({part!r} is not)")
    n = int(number)  # 1e12 is a whole number: refused below as too many points
    if n < 1:
        raise _bad(text, f"must have N >= 1 points (N = {n} gives none)")
    if most is not None and n > most:
        raise _bad(text, f"must have at most {most} points (N = {n})")
    return n


def _listed(text: str, spec: str) -> tuple:
    values = tuple(_number(text, p.strip()) for p in spec.split(","))
    if len(values) > MAX_VARIATION_POINTS:
        raise _bad(text, f"must list at most {MAX_VARIATION_POINTS} values")
    if len(set(values)) != len(values):
        twice = next(v for v in values if values.count(v) > 1)
        raise _bad(text, f"must list each value once ({twice!r} is given twice)")
    return values


def _range(text: str, start: float, stop: float, n: int, log: bool) -> tuple:
    if start > stop:
        raise _bad(text, f"must have START <= STOP (from {start!r} to {stop!r} holds no points)")
    if n == 1 and start != stop:
        raise _bad(text, "must have START = STOP for N = 1 (one point), or list the value "
                   "alone: section.key=VALUE")
    if n > 1 and start == stop:
        raise _bad(text, f"must have START < STOP for N = {n} points (they would all be "
                   f"{start!r})")
    if log and start <= 0:
        raise _bad(text, f"must have START > 0 for a log range (START = {start!r})")
    if n == 1:
        return (start,)
    if log:
        inner = np.geomspace(start, stop, n)[1:-1]
        values = (start, *(float(f"{x:.15g}") for x in inner), stop)
    else:
        a, b = Fraction(repr(start)), Fraction(repr(stop))
        values = tuple(float(a + (b - a) * k / (n - 1)) for k in range(n))
    if any(x >= y for x, y in zip(values, values[1:])):
        raise _bad(text, f"must have points that differ as floats ({n} points between "
                   f"{start!r} and {stop!r} are too close)")
    return values


def check_bounds(variations, fixed_keys: Sequence[str] = (), warnings: list | None = None) -> tuple:
    """The optimizer's variations: texts read as bounds (:meth:`Variation.from_bounds_text`),
    each parameter varied once and not also fixed.

    Parameters
    ----------
    variations : Variation, str or sequence of them
        The variations; a :class:`Variation` given directly is bounded by its smallest and
        largest value.
    fixed_keys : sequence of str, optional
        Parameters also set elsewhere (``--set``); default none.
    warnings : list, optional
        Where a warning about a text's unused N goes; default: not kept.

    Returns
    -------
    tuple of Variation

    Raises
    ------
    ParameterError
        As :meth:`Variation.from_bounds_text` and :func:`check_variations`.
    """
    items = (variations,) if isinstance(variations, (str, Variation)) else tuple(variations)
    read = tuple(v if isinstance(v, Variation) else Variation.from_bounds_text(v, warnings)
                 for v in items)
    return check_variations(read, fixed_keys)


def check_variations(variations, fixed_keys: Sequence[str] = ()) -> tuple:
    """The variations as a tuple, each parameter varied once and not also fixed.

    Parameters
    ----------
    variations : Variation, str or sequence of them
        The variations (a text is read with :meth:`Variation.from_text`).
    fixed_keys : sequence of str, optional
        Parameters also set elsewhere (the ``--set`` names), which a variation must not
        vary; default none.

    Returns
    -------
    tuple of Variation

    Raises
    ------
    ParameterError
        ``--vary = 'key': must vary a parameter once ...`` and the like.
    """
    items = (variations,) if isinstance(variations, (str, Variation)) else tuple(variations)
    if not items:
        raise checks.invalid("--vary", items, "must be given at least once", ParameterError)
    result = tuple(v if isinstance(v, Variation) else Variation.from_text(v) for v in items)
    seen = set()
    fixed = set(fixed_keys)
    for v in result:
        if v.key in seen:
            raise checks.invalid("--vary", v.key, "must vary a parameter once (it is varied "
                                 "twice: which values are meant is ambiguous)", ParameterError)
        if v.key in fixed:
            raise checks.invalid("--vary", v.key, "must vary a parameter not also given to "
                                 "--set (which value is meant is ambiguous)", ParameterError)
        seen.add(v.key)
    return result


def design_parameters(parameters: ParameterSet, keys: Sequence[str], values) -> ParameterSet:
    """The base parameters with one design's values assigned, checked together.

    Parameters
    ----------
    parameters : ParameterSet
        The base parameters.
    keys : sequence of str
        Dotted parameter names.
    values : sequence of float
        One value per key.

    Returns
    -------
    ParameterSet

    Raises
    ------
    ParameterError
        When the values break a parameter's range or a rule across parameters (the message
        names the parameter, ``harvester.load_resistance_ohm = 0.0: must ...``).
    """
    assignments = [f"{key}={float(value)!r}" for key, value in zip(keys, values)]
    try:
        return parameters.with_assignments(assignments)
    except ParameterError as exc:
        message = str(exc)
        raise ParameterError(message.removeprefix("--set ")) from None
