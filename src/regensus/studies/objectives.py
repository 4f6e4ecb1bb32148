"""What an optimization seeks: an objective (a figure to maximize or minimize) and
constraints (bounds on figures: a number, or the baseline's value), read from
``--objective max:NAME`` and ``--constraint NAME<=VALUE``.

A constraint's violation is relative to its bound (``(value - limit) / |limit|``, the scale 1
for a zero bound), so constraints on figures of different units add up in one penalty.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from regensus import checks
from regensus.studies.scenario import FIGURE_NAMES

__all__ = ["Constraint", "Objective", "violation"]


def _figure(option: str, text: str, name: str) -> str:
    if name not in FIGURE_NAMES:
        raise checks.invalid(option, text, f"must name a figure of merit: one of "
                             f"{', '.join(FIGURE_NAMES)}")
    return name


@dataclass(frozen=True)
class Objective:
    """A figure of merit to maximize or minimize.

    Parameters
    ----------
    sense : {"max", "min"}
        Maximize or minimize.
    name : str
        One of :data:`~regensus.studies.scenario.FIGURE_NAMES`.
    """

    sense: str
    name: str

    def __post_init__(self) -> None:
        checks.one_of("objective sense", self.sense, ("max", "min"))
        _figure("--objective", f"{self.sense}:{self.name}", self.name)

    @classmethod
    def from_text(cls, text: str) -> Objective:
        """Read ``max:NAME`` or ``min:NAME`` (``--objective``).

        Parameters
        ----------
        text : str
            The text.

        Returns
        -------
        Objective

        Raises
        ------
        InputError
            ``--objective = '...': must ...``, naming the valid figures for an unknown one.
        """
        sense, sep, name = str(text).partition(":")
        if not sep or sense.strip().lower() not in ("max", "min"):
            raise checks.invalid("--objective", text, "must be written max:NAME or min:NAME, "
                                 "e.g. max:harvested_power_w")
        return cls(sense.strip().lower(), _figure("--objective", text, name.strip()))

    @property
    def text(self) -> str:
        """``max:harvested_power_w``."""
        return f"{self.sense}:{self.name}"

    def energy(self, value: float) -> float:
        """The value to minimize: the figure, negated for a maximum.

        Parameters
        ----------
        value : float
            The figure.

        Returns
        -------
        float
        """
        return -value if self.sense == "max" else value


@dataclass(frozen=True)
class Constraint:
    """A bound on a figure of merit: a number, or the baseline's value.

    Parameters
    ----------
    name : str
        One of :data:`~regensus.studies.scenario.FIGURE_NAMES`.
    op : {"<=", ">="}
        The figure at most, or at least, the value.
    value : float or "baseline"
        A finite number, or ``"baseline"``: the figure of the unmodified parameters.
    """

    name: str
    op: str
    value: float | str

    def __post_init__(self) -> None:
        _figure("--constraint", self.text, self.name)
        checks.one_of("constraint op", self.op, ("<=", ">="))
        if self.value != "baseline":
            object.__setattr__(self, "value", checks.finite("--constraint value", self.value))

    @classmethod
    def from_text(cls, text: str) -> Constraint:
        """Read ``NAME<=VALUE`` or ``NAME>=VALUE``, VALUE a number or ``baseline``.

        Parameters
        ----------
        text : str
            The ``--constraint`` text.

        Returns
        -------
        Constraint

        Raises
        ------
        InputError
            ``--constraint = '...': must ...``.
        """
        text = str(text)
        form = ("must be written NAME<=VALUE or NAME>=VALUE with VALUE a number or baseline, "
                "e.g. weighted_acceleration_rms_m_per_s2<=baseline")
        ops = [op for op in ("<=", ">=") if op in text]
        if len(ops) != 1 or text.count(ops[0]) != 1:
            raise checks.invalid("--constraint", text, form)
        name, value = (part.strip() for part in text.split(ops[0]))
        _figure("--constraint", text, name)
        if value.lower() == "baseline":
            return cls(name, ops[0], "baseline")
        try:
            number = float(value)
        except ValueError:
            raise checks.invalid("--constraint", text, form) from None
        if not math.isfinite(number):
            raise checks.invalid("--constraint", text, "must bound the figure by a finite "
                                 "number or baseline")
        return cls(name, ops[0], number)

    @property
    def text(self) -> str:
        """``weighted_acceleration_rms_m_per_s2<=baseline``."""
        value = self.value if self.value == "baseline" else repr(self.value)
        return f"{self.name}{self.op}{value}"

    def limit(self, baseline: dict) -> float:
        """The bound's number (the baseline's figure for ``"baseline"``).

        Parameters
        ----------
        baseline : dict
            The baseline's figures.

        Returns
        -------
        float
        """
        return float(baseline[self.name]) if self.value == "baseline" else float(self.value)

    def violation(self, figures: dict, baseline: dict) -> float:
        """How far `figures` break the bound, relative to it (0 when met).

        Parameters
        ----------
        figures : dict
            The design's figures.
        baseline : dict
            The baseline's figures.

        Returns
        -------
        float
            ``(value - limit) / |limit|`` for ``<=`` (the other way for ``>=``), at least 0;
            the scale is 1 for a zero bound.
        """
        limit = self.limit(baseline)
        excess = figures[self.name] - limit if self.op == "<=" else limit - figures[self.name]
        return max(0.0, excess / (abs(limit) if limit != 0 else 1.0))


def violation(constraints, figures: dict, baseline: dict) -> float:
    """The summed relative violation of `constraints` by `figures` (0 when all are met).

    Parameters
    ----------
    constraints : sequence of Constraint
        The bounds.
    figures : dict
        A design's figures.
    baseline : dict
        The baseline's figures (for bounds given as ``"baseline"``).

    Returns
    -------
    float
    """
    return sum(c.violation(figures, baseline) for c in constraints)
