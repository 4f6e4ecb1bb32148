"""Driving cycles: vehicle speed traces that a suspension model is driven over.

A :class:`DrivingCycle` is a piecewise-linear speed trace ``speed_m_per_s(time_s)``. Every
derived quantity (distance, position, moving time) is computed exactly for that
piecewise-linear reading, so that the road position under a wheel, ``s(t) = integral of
v dt``, agrees with the cycle's published distance and never depends on a quadrature step.

The built-in cycles are ``NEDC``, ``HWFET``, ``UDDS`` and ``FTP-75``
(:func:`builtin_cycle_names`; where their samples come from is in
:mod:`regensus.excitation.cycle_data`). User cycles are CSV files with a header row, a
``time_s`` column and one of ``speed_m_per_s`` or ``speed_km_per_h``; see
:meth:`DrivingCycle.from_csv`.

Examples
--------
>>> from regensus.excitation.cycles import load_cycle
>>> udds = load_cycle("UDDS")
>>> round(udds.distance_m / 1000.0, 2)
11.99
>>> float(udds.position_at(0.0))
0.0
"""

from __future__ import annotations

import functools
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Union

import numpy as np

from regensus import checks
from regensus.atomic import atomic_write_text
from regensus.errors import InputError
from regensus.excitation.cycle_data import (
    BUILTIN_CYCLE_NAMES,
    MAX_SPEED_M_PER_S,
    builtin_trace,
    canonical_cycle_name,
    format_cycle_csv,
    read_cycle_csv,
)

__all__ = ["DrivingCycle", "builtin_cycle_names", "check_speed_samples", "load_cycle"]

_PathLike = Union[str, "os.PathLike[str]"]


def _readonly_float_array(values, what: str) -> np.ndarray:
    try:
        array = np.array(values, dtype=float)  # a copy: the cycle must not alias the caller
    except (TypeError, ValueError) as exc:
        raise checks.invalid(what, values, "must be an array of numbers") from None
    if array.ndim != 1:
        raise InputError(f"{what} shape = {array.shape}: must be one-dimensional")
    array.setflags(write=False)
    return array


def check_speed_samples(time_s, speed_m_per_s, what: str) -> tuple[np.ndarray, np.ndarray]:
    """The samples of a speed trace, checked, as read-only float copies.

    Parameters
    ----------
    time_s : array_like of float, shape (n,)
        Sample times [s]: finite, strictly increasing, ``n >= 2``.
    speed_m_per_s : array_like of float, shape (n,)
        Speeds at those times [m/s]: finite, >= 0 and at most
        :data:`~regensus.excitation.cycle_data.MAX_SPEED_M_PER_S` (150 m/s).
    what : str
        What the samples belong to, starting each error message (``"cycle 'NEDC'"``,
        ``"speed trace"``).

    Returns
    -------
    time_s, speed_m_per_s : numpy.ndarray
        Read-only copies.

    Raises
    ------
    regensus.errors.InputError
        If a sample breaks a rule; the message names the first offending sample.
    """
    time_s = _readonly_float_array(time_s, f"{what} time_s")
    speed = _readonly_float_array(speed_m_per_s, f"{what} speed_m_per_s")
    if time_s.size != speed.size:
        raise InputError(f"{what} speed_m_per_s length = {speed.size}: must equal the "
                         f"{time_s.size} samples of time_s")
    if time_s.size < 2:
        raise InputError(f"{what} samples = {time_s.size}: must be at least two")
    for name, array in (("time_s", time_s), ("speed_m_per_s", speed)):
        bad = np.flatnonzero(~np.isfinite(array))
        if bad.size:
            raise checks.invalid(f"{what} {name}[{bad[0]}]", array[bad[0]], "must be finite")
    with np.errstate(over="ignore"):  # a step that overflows is > 0; the span is checked below
        bad = np.flatnonzero(np.diff(time_s) <= 0.0)
    if bad.size:
        i = bad[0] + 1
        raise checks.invalid(f"{what} time_s[{i}]", time_s[i], f"must be greater than time_s[{i - 1}] "
                             f"= {checks.format_value(time_s[i - 1])} (times must increase strictly)")
    bad = np.flatnonzero(speed < 0.0)
    if bad.size:
        raise checks.invalid(f"{what} speed_m_per_s[{bad[0]}]", speed[bad[0]], "must be >= 0")
    bad = np.flatnonzero(speed > MAX_SPEED_M_PER_S)
    if bad.size:
        raise checks.invalid(f"{what} speed_m_per_s[{bad[0]}]", speed[bad[0]],
                             f"must be at most {MAX_SPEED_M_PER_S:g} (a road vehicle's speed)")
    duration_s = float(time_s[-1]) - float(time_s[0])  # Python floats: inf, not a warning
    if not np.isfinite(duration_s):
        # Finite times whose span overflows (e.g. -1e308 to 1e308): no distance exists.
        raise checks.invalid(f"{what} duration_s", duration_s, "must be finite")
    return time_s, speed


@dataclass(frozen=True, eq=False)
class DrivingCycle:
    """A vehicle speed trace, linear between samples.

    Parameters
    ----------
    name : str
        Short name of the cycle, e.g. ``"UDDS"``.
    time_s : array_like of float, shape (n,)
        Sample times [s], strictly increasing, finite; ``n >= 2``. The trace need not
        start at 0 s.
    speed_m_per_s : array_like of float, shape (n,)
        Vehicle speed at each sample [m/s], finite and non-negative.
    source : str
        Where the trace comes from (standard, file), for reports.

    Raises
    ------
    regensus.errors.InputError
        If the arrays break one of the rules above.

    Notes
    -----
    The arrays are copied and made read-only, so a cycle is immutable and can be shared.
    Between samples the speed is linear, so distance and position are exact integrals of
    that piecewise-linear speed (the position is piecewise quadratic).
    Two cycles compare equal (and hash alike) when name, source and both arrays are equal.
    """

    name: str
    time_s: np.ndarray
    speed_m_per_s: np.ndarray
    source: str = ""
    # Position at each sample [m]; derived once, because every position query needs it.
    _position_m: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name.strip():
            raise checks.invalid("cycle name", self.name, "must be a non-empty string")
        if not isinstance(self.source, str):
            raise checks.invalid(f"cycle {self.name!r} source", self.source, "must be a string")
        time_s, speed = check_speed_samples(self.time_s, self.speed_m_per_s, f"cycle {self.name!r}")
        step = np.diff(time_s)
        # Trapezoids are exact for a speed linear between samples.
        position = np.concatenate(([0.0], np.cumsum(0.5 * (speed[1:] + speed[:-1]) * step)))
        position.setflags(write=False)
        object.__setattr__(self, "time_s", time_s)
        object.__setattr__(self, "speed_m_per_s", speed)
        object.__setattr__(self, "_position_m", position)

    # -- comparison and display ------------------------------------------------------------

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, DrivingCycle):
            return NotImplemented
        return (
            self.name == other.name
            and self.source == other.source
            and np.array_equal(self.time_s, other.time_s)
            and np.array_equal(self.speed_m_per_s, other.speed_m_per_s)
        )

    def __hash__(self) -> int:
        # By value, like __eq__ (the arrays are read-only); + 0.0 makes -0.0 hash as 0.0.
        return hash((self.name, self.source, (self.time_s + 0.0).tobytes(),
                     (self.speed_m_per_s + 0.0).tobytes()))

    def __reduce__(self):
        # Rebuilt through the constructor, so an unpickled cycle is checked and read-only too.
        return (DrivingCycle, (self.name, self.time_s, self.speed_m_per_s, self.source))

    def __repr__(self) -> str:
        return (
            f"DrivingCycle(name={self.name!r}, samples={self.time_s.size}, "
            f"duration_s={self.duration_s:g}, distance_m={self.distance_m:.1f}, "
            f"source={self.source!r})"
        )

    # -- summary statistics ----------------------------------------------------------------

    @property
    def duration_s(self) -> float:
        """Duration of the trace, last sample time minus first [s]."""
        return float(self.time_s[-1] - self.time_s[0])

    @property
    def distance_m(self) -> float:
        """Distance driven over the whole trace [m] (exact for the linear-between-samples speed)."""
        return float(self._position_m[-1])

    @property
    def mean_speed_m_per_s(self) -> float:
        """Mean speed over the whole duration, stops included [m/s]: distance / duration."""
        return self.distance_m / self.duration_s

    @property
    def max_speed_m_per_s(self) -> float:
        """Highest speed of the trace [m/s]."""
        return float(self.speed_m_per_s.max())

    @property
    def moving_time_s(self) -> float:
        """Time during which the speed is above zero [s].

        Exact for the piecewise-linear trace: speeds are non-negative, so on a segment
        whose ends are not both zero the speed is zero at most at one end point (a set of
        zero duration), and on a segment with both ends zero the vehicle stands still.
        """
        step = np.diff(self.time_s)
        moving = (self.speed_m_per_s[1:] > 0.0) | (self.speed_m_per_s[:-1] > 0.0)
        return float(step[moving].sum())

    # -- evaluation ------------------------------------------------------------------------

    def _segment_index(self, time_s, what: str) -> tuple[np.ndarray, np.ndarray]:
        """Validated query times and the index of the segment holding each."""
        t = np.asarray(time_s, dtype=float)
        if not np.all(np.isfinite(t)):
            bad = t[~np.isfinite(t)].flat[0]
            raise checks.invalid(f"{what} time_s", bad, "must be finite")
        t0, t1 = self.time_s[0], self.time_s[-1]
        outside = (t < t0) | (t > t1)
        if np.any(outside):
            first = t[outside].flat[0]
            raise InputError(
                f"{what} time_s = {first!r}: must lie inside cycle {self.name!r} "
                f"[{t0:g}, {t1:g}] s"
            )
        # side="right" minus one puts a sample time at the start of its segment; the
        # clip puts the last sample time at the end of the last segment.
        index = np.clip(np.searchsorted(self.time_s, t, side="right") - 1, 0,
                        self.time_s.size - 2)
        return t, index

    def _segment(self, time_s, what: str):
        """Query times, their segment, time into it, its start speed and its acceleration."""
        t, index = self._segment_index(time_s, what)
        t_a = self.time_s[index]
        v_a = self.speed_m_per_s[index]
        slope = (self.speed_m_per_s[index + 1] - v_a) / (self.time_s[index + 1] - t_a)
        return t, index, t - t_a, v_a, slope

    def speed_at(self, time_s):
        """Speed at the given time(s), linear between samples.

        Parameters
        ----------
        time_s : float or array_like of float
            Query time(s) [s], inside ``[time_s[0], time_s[-1]]``.

        Returns
        -------
        float or numpy.ndarray
            Speed [m/s]; a float for a scalar query, else an array of the query's shape.

        Raises
        ------
        regensus.errors.InputError
            If a time is non-finite or outside the trace (no extrapolation).
        """
        _, index, tau, v_a, slope = self._segment(time_s, "speed_at")
        speed = v_a + slope * tau
        return float(speed) if speed.ndim == 0 else speed

    def position_at(self, time_s):
        """Distance travelled since the start of the trace at the given time(s).

        The exact integral of the piecewise-linear speed, hence piecewise quadratic in
        time, continuous and non-decreasing.

        Parameters
        ----------
        time_s : float or array_like of float
            Query time(s) [s], inside ``[time_s[0], time_s[-1]]``.

        Returns
        -------
        float or numpy.ndarray
            Position [m], 0 at the first sample; a float for a scalar query, else an array
            of the query's shape.

        Raises
        ------
        regensus.errors.InputError
            If a time is non-finite or outside the trace (no extrapolation).
        """
        _, index, tau, v_a, slope = self._segment(time_s, "position_at")
        position = self._position_m[index] + tau * (v_a + 0.5 * slope * tau)
        # The quadratic never decreases inside a segment (speed >= 0 there), but rounding
        # can leave it a hair past the next sample's position: clip so positions stay
        # monotone across segment boundaries.
        position = np.minimum(position, self._position_m[index + 1])
        return float(position) if position.ndim == 0 else position

    # -- construction and files ------------------------------------------------------------

    @classmethod
    def from_csv(cls, path: _PathLike, name: str | None = None,
                 source: str | None = None) -> "DrivingCycle":
        """Read a cycle from a CSV file.

        The file has a header row, then one row per sample. Required columns: ``time_s``
        [s] and exactly one of ``speed_m_per_s`` [m/s] or ``speed_km_per_h`` [km/h]
        (converted to m/s). Other columns are ignored; blank lines are skipped.

        Parameters
        ----------
        path : str or os.PathLike
            The CSV file.
        name : str, optional
            Name of the cycle; default the file name without its suffix.
        source : str, optional
            Provenance text; default ``"CSV file <file name>"``.

        Returns
        -------
        DrivingCycle

        Raises
        ------
        regensus.errors.DataFileError
            With one line naming the file, the line and column, the value and the rule:
            missing or unreadable file, missing columns, an unparsable number, a negative
            or non-finite speed, a non-finite or non-increasing time, or fewer than two
            data rows.
        """
        path = Path(path)
        time_s, speed_m_per_s = read_cycle_csv(path)
        return cls(
            name=path.stem if name is None else name,
            time_s=time_s,
            speed_m_per_s=speed_m_per_s,
            source=f"CSV file {path.name}" if source is None else source,
        )

    def to_csv(self, path: _PathLike) -> None:
        """Write the cycle as CSV with columns ``time_s,speed_m_per_s``.

        Numbers are written with ``repr``, the shortest text that reads back to the same
        float, so :meth:`from_csv` gives back the same trace.

        Parameters
        ----------
        path : str or os.PathLike
            File to write (overwritten).
        """
        atomic_write_text(path, format_cycle_csv(self.time_s, self.speed_m_per_s))

    @classmethod
    def from_name(cls, name: str) -> "DrivingCycle":
        """A built-in cycle by name.

        Parameters
        ----------
        name : str
            One of :func:`builtin_cycle_names`, case-insensitive; ``"FTP75"`` is accepted
            for ``"FTP-75"``.

        Returns
        -------
        DrivingCycle
            A shared, immutable instance.

        Raises
        ------
        regensus.errors.InputError
            If the name is not a built-in cycle; the message lists the valid names.
        """
        canonical = canonical_cycle_name(name)
        if canonical is None:
            raise InputError(
                f"cycle = {checks.format_value(name)}: must be a built-in cycle, one of "
                f"{', '.join(BUILTIN_CYCLE_NAMES)} (or the path of a CSV file)"
            )
        return _builtin_cycle(canonical)


def builtin_cycle_names() -> tuple[str, ...]:
    """Names of the built-in driving cycles.

    Returns
    -------
    tuple of str
        ``("NEDC", "HWFET", "UDDS", "FTP-75")``.
    """
    return BUILTIN_CYCLE_NAMES


def load_cycle(name_or_path: Union[str, "os.PathLike[str]", DrivingCycle]) -> DrivingCycle:
    """A built-in cycle by name, or a cycle read from a CSV file.

    Parameters
    ----------
    name_or_path : str, os.PathLike or DrivingCycle
        A built-in name (case-insensitive, ``"FTP75"`` accepted), or the path of a CSV file
        (see :meth:`DrivingCycle.from_csv`). A :class:`DrivingCycle` is returned as is.
        A built-in name wins over a file of the same name in the working directory.

    Returns
    -------
    DrivingCycle

    Raises
    ------
    regensus.errors.InputError
        If a string is neither a built-in name nor an existing file and does not look like
        a path; the message lists the valid names.
    regensus.errors.DataFileError
        If the file is missing (for an argument that looks like a path) or breaks a rule.
    """
    if isinstance(name_or_path, DrivingCycle):
        return name_or_path
    if isinstance(name_or_path, str) and not name_or_path.strip():
        raise InputError(f"cycle = '': must be a built-in name "
                         f"({', '.join(BUILTIN_CYCLE_NAMES)}) or a CSV file")
    if isinstance(name_or_path, str):
        canonical = canonical_cycle_name(name_or_path)
        if canonical is not None:
            return _builtin_cycle(canonical)
        looks_like_path = (
            os.sep in name_or_path
            or (os.altsep is not None and os.altsep in name_or_path)
            or Path(name_or_path).suffix != ""
        )
        if not looks_like_path and not Path(name_or_path).exists():
            return DrivingCycle.from_name(name_or_path)  # raises, listing the valid names
        return DrivingCycle.from_csv(name_or_path)
    if isinstance(name_or_path, os.PathLike):
        return DrivingCycle.from_csv(name_or_path)
    raise InputError(
        f"cycle = {checks.format_value(name_or_path)}: must be a built-in name "
        f"({', '.join(BUILTIN_CYCLE_NAMES)}), a CSV path or a DrivingCycle (got a "
        f"{type(name_or_path).__name__})"
    )


@functools.lru_cache(maxsize=None)
def _builtin_cycle(name: str) -> DrivingCycle:
    # Cached: the cycles are immutable and the CSVs need parsing only once.
    time_s, speed_m_per_s, source = builtin_trace(name)
    return DrivingCycle(name=name, time_s=time_s, speed_m_per_s=speed_m_per_s, source=source)
