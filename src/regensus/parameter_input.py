"""Reading parameters: TOML files, ``--set`` assignments, values given as text.

This module holds the reading machinery: the text forms (a TOML file, ``section.key=value``),
the base class :class:`ParameterSection` that turns a mapping of names to values into a
parameter dataclass, and the messages for all of it. What the parameters are, their
presets and valid ranges live in :mod:`regensus.parameters`, which builds on this module.
File errors name the file in the one message style (see :mod:`regensus.checks`)::

    vehicle file = 'v.toml': must exist
    vehicle file v.toml, vehicle.wheel_mass_kg = -1.0: must be a finite number > 0
"""

from __future__ import annotations

import dataclasses
import difflib
import math
import sys
import tomllib
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from regensus import checks
from regensus.errors import DataFileError, ParameterError
from regensus.input_files import UnreadableFile, read_input_bytes

__all__ = [
    "ParameterChanges",
    "ParameterSection",
    "invalid_file",
    "file_label",
    "read_toml",
    "split_assignment",
    "unknown_name",
    "unknown_parameter",
]

_LARGEST_FLOAT = sys.float_info.max

#: How an assignment is written, shown when one is malformed.
ASSIGNMENT_FORM = "must be written section.key=value, e.g. harvester.load_resistance_ohm=20"


def file_label(kind: str, path: str | Path) -> str:
    """The ``NAME`` part naming something inside a parameter file: ``vehicle file v.toml``.

    Parameters
    ----------
    kind : str
        ``"vehicle"`` or ``"harvester"``.
    path : str or path-like
        The file.

    Returns
    -------
    str
    """
    return f"{kind} file {path}"


def invalid_file(name: str, path: str | Path, rule: str, error=DataFileError):
    """``NAME = 'path': RULE`` for a file that cannot be used, the path shown in full.

    :func:`regensus.checks.format_value` shows a path in full.

    Parameters
    ----------
    name : str
        What the file is ("vehicle file", "cycle file").
    path : str or path-like
        The file.
    rule : str
        What a usable file looks like ("must exist").
    error : type, optional
        Exception class, default :class:`~regensus.errors.DataFileError`.

    Returns
    -------
    RegensusError
        For the caller to ``raise``.
    """
    return checks.invalid(name, Path(path), rule, error)


def read_toml(path: str | Path, kind: str) -> dict[str, Any]:
    """The tables of a TOML file (a UTF-8 byte-order mark is accepted).

    Parameters
    ----------
    path : str or path-like
        The file.
    kind : str
        What the file holds (``"vehicle"``, ``"harvester"``), for the messages.

    Returns
    -------
    dict

    Raises
    ------
    DataFileError
        ``vehicle file = 'v.toml': must exist`` and the like: missing, a directory, not
        UTF-8, not valid TOML (nested too deeply, an integer of too many digits) or
        unreadable.
    """
    name = f"{kind} file"
    path = Path(path)
    try:
        return tomllib.loads(read_input_bytes(path, "a TOML file").decode("utf-8-sig"))
    except UnreadableFile as exc:
        raise invalid_file(name, path, exc.rule) from None
    except UnicodeDecodeError:
        raise invalid_file(name, path, "must be UTF-8 text") from None
    except tomllib.TOMLDecodeError as exc:
        raise invalid_file(name, path, f"must be valid TOML ({exc})") from None
    except RecursionError:
        raise invalid_file(name, path, "must be valid TOML (arrays or tables nested too "
                           "deeply to read)") from None
    except ValueError:
        # tomllib lets through Python's limit on the digits of an integer's text.
        raise invalid_file(name, path, "must be valid TOML with integers of at most "
                           f"{sys.get_int_max_str_digits()} digits") from None
    except OSError as exc:
        raise invalid_file(name, path, f"must be readable ({exc.strerror})") from None


def split_assignment(text: str) -> tuple[str, str]:
    """Split ``name=value`` (the CLI's ``--set``) into the stripped name and value.

    Parameters
    ----------
    text : str
        The assignment as typed.

    Returns
    -------
    tuple of str
        ``(name, value)``, the value still as text.

    Raises
    ------
    ParameterError
        ``--set = 'x': must be written section.key=value, ...`` without ``=`` or a value.
    """
    name, sep, value = text.partition("=")
    if not sep or not value.strip() or not name.strip():
        raise checks.invalid("--set", text, ASSIGNMENT_FORM, ParameterError)
    return name.strip(), value.strip()


def unknown_name(label: str, value: str, kind: str, known: Sequence[str],
                 error: type[ParameterError] | type[DataFileError] = ParameterError):
    """The error for a parameter or section name not among `known`, suggesting the nearest.

    Parameters
    ----------
    label : str
        The ``NAME`` part (``"parameter"``, ``"--set"``, ``"vehicle file v.toml, section"``).
    value : str
        The name given.
    kind : str
        What the valid names are ("vehicle parameter", "section").
    known : sequence of str
        The valid names.
    error : type, optional
        Exception class, default :class:`~regensus.errors.ParameterError`.

    Returns
    -------
    RegensusError
        For the caller to ``raise``.
    """
    close = difflib.get_close_matches(value, list(known), n=1, cutoff=0.5)
    if close:
        rule = f"must be a known {kind} (did you mean {close[0]!r}?)"
    else:
        rule = f"must be a known {kind}: one of {', '.join(known)}"
    return checks.invalid(label, value, rule, error)


def _as_float(name: str, value: Any) -> float:
    """A number, or a string that reads as one (TOML and ``--set`` values)."""
    if isinstance(value, str):
        try:
            value = float(value)
        except ValueError:
            raise checks.invalid(name, value, "must be a number", ParameterError) from None
    if isinstance(value, int) and not isinstance(value, bool) and abs(value) > _LARGEST_FLOAT:
        # A TOML integer beyond float range: inf, as the same digits typed to --set give.
        value = math.inf if value > 0 else -math.inf
    # -0.0 is 0: read as 0.0 so that it is echoed (params, JSON) as 0.0.
    return checks.real(name, value, ParameterError) + 0.0


def unknown_parameter(section: str, key: str, known: Sequence[str], label: str = "parameter"):
    """The error for `key` not being a parameter of `section`.

    Parameters
    ----------
    section : str
        ``"vehicle"`` or ``"harvester"``.
    key : str
        The key given.
    known : sequence of str
        The section's keys.
    label : str, optional
        The ``NAME`` part, default ``"parameter"`` (``"--set"`` for an assignment).

    Returns
    -------
    ParameterError
        ``parameter = 'vehicle.nope': must be a known vehicle parameter ...``.
    """
    close = difflib.get_close_matches(key, list(known), n=1, cutoff=0.5)
    if close:
        rule = f"must be a known {section} parameter (did you mean '{section}.{close[0]}'?)"
    else:
        rule = f"must be a known {section} parameter: {section}.<one of {', '.join(known)}>"
    return checks.invalid(label, f"{section}.{key}", rule, ParameterError)


class ParameterSection:
    """Base of the parameter dataclasses of one TOML section: reading and changing values.

    A subclass is a frozen dataclass that sets ``SECTION`` (its TOML section name) and
    defines ``preset()``; it may list keys that accept ``None`` in ``_OPTIONAL`` and keys
    that accept keyword strings in ``_KEYWORDS``. Values given as text (TOML strings,
    ``--set``) are read as numbers here; the subclass's ``__post_init__`` checks ranges.
    """

    SECTION: str = ""
    # Keys whose value may be ``None`` (meaning "use the default rule").
    _OPTIONAL: frozenset[str] = frozenset()
    # Keys that also accept a keyword string.
    _KEYWORDS: Mapping[str, tuple[str, ...]] = {}
    # Keys whose value is one of these words and never a number (case-insensitive).
    _CHOICES: Mapping[str, tuple[str, ...]] = {}

    @classmethod
    def keys(cls) -> list[str]:
        """Names of the parameters of this section, in declaration order.

        Returns
        -------
        list of str
        """
        return [f.name for f in dataclasses.fields(cls)]  # type: ignore[arg-type]

    @classmethod
    def _coerce(cls, key: str, value: Any) -> Any:
        name = f"{cls.SECTION}.{key}"
        if value is None and key in cls._OPTIONAL:
            return None
        if key in cls._CHOICES:
            return checks.one_of(name, value, cls._CHOICES[key], ParameterError,
                                 case_sensitive=False)
        if isinstance(value, str) and key in cls._KEYWORDS:
            word = value.strip().lower()
            if word in cls._KEYWORDS[key]:
                return word
            try:
                return float(word) + 0.0  # -0.0 read as 0.0, as _as_float does
            except ValueError:
                allowed = " or ".join(repr(w) for w in cls._KEYWORDS[key])
                raise ParameterError(f"{name} = {value!r}: must be a number or {allowed}") from None
        return _as_float(name, value)

    @classmethod
    def from_dict(cls, values: Mapping[str, Any], base=None):
        """Build from a mapping of parameter names to values.

        Parameters
        ----------
        values : mapping
            Parameter names (as in the TOML schema) to values. Missing names keep the value
            of `base`.
        base : instance, optional
            Parameters to start from; default the built-in preset.

        Returns
        -------
        instance of the same class

        Raises
        ------
        ParameterError
            On an unknown name (the nearest valid name is suggested) or an invalid value.
        """
        start = base if base is not None else cls.preset()  # type: ignore[attr-defined]
        return dataclasses.replace(start, **cls.coerce_values(values))

    @classmethod
    def coerce_values(cls, values: Mapping[str, Any]) -> dict[str, Any]:
        """Check the names of a mapping and read its values as numbers (or keywords), each
        on its own: the ranges, and rules across parameters, are checked when the values
        are applied together (:meth:`from_dict`).

        Parameters
        ----------
        values : mapping
            Parameter names (as in the TOML schema) to values (numbers, or text that reads
            as one).

        Returns
        -------
        dict
            The same names to floats, ``None`` or keyword strings.

        Raises
        ------
        ParameterError
            On an unknown name (the nearest valid name is suggested) or a value that is not
            a number.
        """
        known = cls.keys()
        coerced = {}
        for key, value in values.items():
            if key not in known:
                raise unknown_parameter(cls.SECTION, key, known)
            coerced[key] = cls._coerce(key, value)
        return coerced

    def with_values(self, **changes: Any):
        """Return a copy with some parameters changed (validated, unknown names rejected).

        Parameters
        ----------
        **changes : float or str or None
            Parameter names (as in the TOML schema) to new values.

        Returns
        -------
        instance of the same class

        Raises
        ------
        ParameterError
            On an unknown name or an invalid value.
        """
        return type(self).from_dict(changes, base=self)

    def to_dict(self) -> dict[str, Any]:
        """Parameters as a plain dictionary (TOML schema names).

        Returns
        -------
        dict
        """
        return dataclasses.asdict(self)  # type: ignore[call-overload]


class ParameterChanges:
    """Parameter values read from files and ``--set`` assignments, each with where it came
    from, applied at once and then checked: the ranges, and rules across parameters (the
    COG inside the wheelbase), are judged on the final values, so the order in which the
    values were given never changes the outcome.

    A later file's value replaces an earlier one's and an assignment replaces a file's;
    a parameter assigned twice is refused as ambiguous.

    Parameters
    ----------
    classes : mapping of str to type
        Section name to its :class:`ParameterSection` subclass.
    """

    def __init__(self, classes: Mapping[str, type[ParameterSection]]) -> None:
        self.classes = dict(classes)
        # section -> key -> (value read, where it came from: the prefix of an error message)
        self.values: dict[str, dict[str, tuple[Any, str]]] = {s: {} for s in self.classes}
        self._assigned: dict[tuple[str, str], str] = {}

    def add_mapping(self, data: Mapping[str, Any], where: str) -> None:
        """Read the sections of a file (or mapping).

        Parameters
        ----------
        data : mapping
            Section name to a mapping of keys to values.
        where : str
            The prefix of its error messages (``"vehicle file v.toml, "``, or ``""``).

        Raises
        ------
        DataFileError
            On an unknown section or one that is not a table.
        ParameterError
            On an unknown key or a value that is not a number.
        """
        for section, values in data.items():
            if section not in self.classes:
                raise unknown_name(f"{where}section", section, "section", tuple(self.classes),
                                   DataFileError)
            if not isinstance(values, Mapping):
                raise checks.invalid(f"{where}{section}", values,
                                     "must be a table of key = value pairs", DataFileError)
            cls = self.classes[section]
            coerced = {}
            for key, value in values.items():  # in the file's order: the first bad one named
                try:
                    if key in cls.keys():
                        _check_typed(cls, key, value, where)
                    coerced.update(cls.coerce_values({key: value}))
                except ParameterError as exc:
                    raise ParameterError(f"{where}{exc}") from None
            self.values[section].update({k: (v, where) for k, v in coerced.items()})

    def add_assignment(self, section: str, key: str, value: str) -> None:
        """Read one ``--set section.key=value`` (its name already checked).

        Parameters
        ----------
        section, key : str
            The parameter.
        value : str
            Its value as typed.

        Raises
        ------
        ParameterError
            ``--set = 'section.key': must set a parameter once ...`` when it is assigned a
            second time; ``--set section.key = 'x': must be a number`` and the like.
        """
        if (section, key) in self._assigned:
            raise checks.invalid("--set", f"{section}.{key}", f"must set a parameter once "
                                 f"(given {self._assigned[(section, key)]!r}, then {value!r}: "
                                 f"which one is meant is ambiguous)", ParameterError)
        self._assigned[(section, key)] = value
        try:
            coerced = self.classes[section].coerce_values({key: value})
        except ParameterError as exc:  # the message already names the parameter
            raise ParameterError(f"--set {exc}") from None
        self.values[section][key] = (coerced[key], "--set ")

    def apply(self, sections: Mapping[str, ParameterSection]) -> dict[str, ParameterSection]:
        """Each section of `sections` with its values replaced at once, then checked.

        Parameters
        ----------
        sections : mapping of str to ParameterSection
            The parameters to start from, by section name.

        Returns
        -------
        dict of str to ParameterSection

        Raises
        ------
        ParameterError
            On a value out of its range or breaking a rule across parameters, the message
            prefixed with where the value it names came from.
        """
        result = dict(sections)
        for section, changed in self.values.items():
            try:
                result[section] = dataclasses.replace(
                    sections[section], **{k: v for k, (v, _) in changed.items()})
            except ParameterError as exc:
                raise ParameterError(f"{_source_of(str(exc), section, changed)}{exc}") from None
        return result


def _check_typed(cls: type[ParameterSection], key: str, value: Any, where: str) -> None:
    """A file's (or mapping's) number is a number: only a keyword may be text there. Text
    that reads as a number is for ``--set``, which is text by nature; in a TOML file
    ``body_mass_kg = "1200"`` is a string, most likely a slip, so it is refused."""
    if not isinstance(value, str) or key in cls._CHOICES:
        return  # a word parameter's value is checked as it is read
    keywords = cls._KEYWORDS.get(key, ())
    if value.strip().lower() in keywords:
        return
    rule = "must be a number (a TOML number, without quotes)" if where else \
        "must be a number, not text"
    if keywords:
        rule += " or " + " or ".join(repr(w) for w in keywords)
    raise checks.invalid(f"{cls.SECTION}.{key}", value, rule, ParameterError)


def _source_of(message: str, section: str, changed: Mapping[str, tuple[Any, str]]) -> str:
    """Where the value an error `message` names came from; for a value none of them is
    named by (a derived value), the one source of them all, else nothing."""
    for key, (_, where) in changed.items():
        if message.startswith(f"{section}.{key} = "):
            return where
    sources = {where for _, where in changed.values()}
    return sources.pop() if len(sources) == 1 else ""
