"""Exception types of regensus.

Every error a user can cause is a :class:`RegensusError`; its message is one line that
names the parameter (or file), the offending value and the rule it broke. The CLI prints
that line and exits non-zero, never a traceback.
"""

from __future__ import annotations

__all__ = ["RegensusError", "ParameterError", "InputError", "DataFileError", "OutputError"]


class RegensusError(Exception):
    """Base class of every error regensus raises on bad input."""


class ParameterError(RegensusError, ValueError):
    """A model or study parameter is invalid (unknown, non-finite, out of range)."""


class InputError(RegensusError, ValueError):
    """A signal, grid or option passed to a solver or study is invalid."""


class DataFileError(RegensusError, ValueError):
    """A data file (TOML parameters, cycle CSV) cannot be read or breaks a rule."""


class OutputError(RegensusError, OSError):
    """A result file or a saved realization cannot be written (disk full, permission): the
    request was sound, the run failed once under way."""
