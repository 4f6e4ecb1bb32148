"""Driving cycles: vehicle speed traces that a suspension model is driven over.

A :class:`DrivingCycle` is a piecewise-linear speed trace ``speed_m_per_s(time_s)``. Every
derived quantity (distance, position, moving time) is computed exactly for that
piecewise-linear reading, so that the road position under a wheel, ``s(t) = integral of
v dt``, agrees with the cycle's published distance and never depends on a quadrature step.

Built-in cycles
---------------
``NEDC``
    Built in code from the UN ECE R83 breakpoint table: four ECE-15 urban cycles of 195 s,
    then the EUDC of 400 s from t = 780 s, linear between breakpoints, sampled at 1 Hz
    (1180 s). All breakpoints fall on whole seconds, so the 1 Hz samples reproduce the
    table's trace exactly.
``HWFET``, ``UDDS``
    US EPA dynamometer schedules (public domain, 1 Hz), shipped as package data
    (``data/hwfet.csv``, ``data/udds.csv``); provenance and checksums in
    ``data/CYCLES.md``.
``FTP-75``
    The UDDS (0 to 1369 s) followed by its first 505 s again, shifted to start at 1369 s.
    The 10-minute hot soak between the two is not driven and is not counted (1874 s).

User cycles are CSV files with a header row, a ``time_s`` column and one of
``speed_m_per_s`` or ``speed_km_per_h``; see :meth:`DrivingCycle.from_csv`.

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

import csv
import functools
import math
import os
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Union

import numpy as np

from regensus.errors import DataFileError, InputError

__all__ = [
    "DrivingCycle",
    "builtin_cycle_names",
    "load_cycle",
    "KM_PER_H_PER_M_PER_S",
    "NEDC_ECE15_BREAKPOINTS_S_KM_PER_H",
    "NEDC_EUDC_BREAKPOINTS_S_KM_PER_H",
    "NEDC_EUDC_START_S",
    "FTP75_REPEAT_DURATION_S",
]

#: Speed conversion: 1 m/s is 3.6 km/h.
KM_PER_H_PER_M_PER_S = 3.6

#: UN ECE R83 ECE-15 urban cycle, breakpoints (time s, speed km/h), 195 s.
NEDC_ECE15_BREAKPOINTS_S_KM_PER_H: tuple[tuple[float, float], ...] = (
    (0, 0), (11, 0), (15, 15), (23, 15), (25, 10), (28, 0), (49, 0), (54, 15), (56, 15),
    (61, 32), (85, 32), (93, 10), (96, 0), (117, 0), (122, 15), (124, 15), (133, 35),
    (135, 35), (143, 50), (155, 50), (163, 35), (176, 35), (178, 32), (185, 10), (188, 0),
    (195, 0),
)

#: UN ECE R83 extra-urban driving cycle (EUDC), breakpoints (time s, speed km/h), 400 s.
NEDC_EUDC_BREAKPOINTS_S_KM_PER_H: tuple[tuple[float, float], ...] = (
    (0, 0), (20, 0), (25, 15), (27, 15), (36, 35), (38, 35), (46, 50), (48, 50), (61, 70),
    (111, 70), (119, 50), (188, 50), (201, 70), (251, 70), (286, 100), (316, 100),
    (336, 120), (346, 120), (362, 80), (370, 50), (380, 0), (400, 0),
)

#: Time at which the EUDC starts in the NEDC (after four ECE-15 cycles), s.
NEDC_EUDC_START_S = 780.0

#: Length of the UDDS head that FTP-75 drives again after the (undriven) soak, s.
FTP75_REPEAT_DURATION_S = 505.0

_NEDC_ECE15_COUNT = 4
_NEDC_SAMPLE_PERIOD_S = 1.0

_BUILTIN_NAMES = ("NEDC", "HWFET", "UDDS", "FTP-75")
# Lookup key: upper case without separators, so "ftp-75", "FTP75" and "ftp_75" all match.
_BUILTIN_KEYS = {name.upper().replace("-", ""): name for name in _BUILTIN_NAMES}

_TIME_COLUMN = "time_s"
_SPEED_COLUMNS = ("speed_m_per_s", "speed_km_per_h")

_PathLike = Union[str, "os.PathLike[str]"]


def _readonly_float_array(values, what: str) -> np.ndarray:
    try:
        array = np.array(values, dtype=float)  # a copy: the cycle must not alias the caller
    except (TypeError, ValueError) as exc:
        raise InputError(f"{what}: cannot be read as an array of numbers ({exc})") from None
    if array.ndim != 1:
        raise InputError(f"{what}: shape {array.shape}; must be one-dimensional")
    array.setflags(write=False)
    return array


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
    Two cycles compare equal when name, source and both arrays are equal.
    """

    name: str
    time_s: np.ndarray
    speed_m_per_s: np.ndarray
    source: str = ""
    # Position at each sample [m]; derived once, because every position query needs it.
    _position_m: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name.strip():
            raise InputError(f"cycle name: {self.name!r}; must be a non-empty string")
        if not isinstance(self.source, str):
            raise InputError(f"cycle {self.name!r} source: {self.source!r}; must be a string")
        time_s = _readonly_float_array(self.time_s, f"cycle {self.name!r} time_s")
        speed = _readonly_float_array(self.speed_m_per_s, f"cycle {self.name!r} speed_m_per_s")
        if time_s.size != speed.size:
            raise InputError(
                f"cycle {self.name!r}: time_s has {time_s.size} samples and speed_m_per_s "
                f"{speed.size}; they must have the same length"
            )
        if time_s.size < 2:
            raise InputError(
                f"cycle {self.name!r}: {time_s.size} sample(s); a cycle needs at least two"
            )
        for what, array in (("time_s", time_s), ("speed_m_per_s", speed)):
            bad = np.flatnonzero(~np.isfinite(array))
            if bad.size:
                raise InputError(
                    f"cycle {self.name!r} {what}[{bad[0]}] = {array[bad[0]]!r}; must be finite"
                )
        step = np.diff(time_s)
        bad = np.flatnonzero(step <= 0.0)
        if bad.size:
            i = bad[0] + 1
            raise InputError(
                f"cycle {self.name!r} time_s[{i}] = {time_s[i]!r} after {time_s[i - 1]!r}; "
                "times must increase strictly"
            )
        bad = np.flatnonzero(speed < 0.0)
        if bad.size:
            raise InputError(
                f"cycle {self.name!r} speed_m_per_s[{bad[0]}] = {speed[bad[0]]!r}; "
                "must be >= 0"
            )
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

    __hash__ = None  # type: ignore[assignment]  # equal by value, holds arrays: unhashable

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
            raise InputError(f"{what}: time_s must be finite; got a non-finite value")
        t0, t1 = self.time_s[0], self.time_s[-1]
        outside = (t < t0) | (t > t1)
        if np.any(outside):
            first = t[outside].flat[0]
            raise InputError(
                f"{what}: time_s = {first!r} is outside cycle {self.name!r} "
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
        time_s, speed_m_per_s = _read_cycle_csv(path)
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
        lines = [f"{_TIME_COLUMN},{_SPEED_COLUMNS[0]}"]
        lines += [f"{t!r},{v!r}" for t, v in zip(self.time_s.tolist(), self.speed_m_per_s.tolist())]
        from regensus.atomic import atomic_write_text

        atomic_write_text(path, "\n".join(lines) + "\n")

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
        canonical = _canonical_builtin_name(name)
        if canonical is None:
            raise InputError(
                f"cycle {name!r}: not a built-in cycle; valid names: "
                f"{', '.join(_BUILTIN_NAMES)} (or the path of a CSV file)"
            )
        return _builtin_cycle(canonical)


# -- built-in cycles ----------------------------------------------------------------------


def builtin_cycle_names() -> tuple[str, ...]:
    """Names of the built-in driving cycles.

    Returns
    -------
    tuple of str
        ``("NEDC", "HWFET", "UDDS", "FTP-75")``.
    """
    return _BUILTIN_NAMES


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
        raise InputError(f"cycle '': give a built-in name ({', '.join(builtin_cycle_names())}) "
                         f"or a CSV file")
    if isinstance(name_or_path, str):
        canonical = _canonical_builtin_name(name_or_path)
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
        f"cycle: {name_or_path!r} of type {type(name_or_path).__name__}; give a built-in "
        f"name ({', '.join(_BUILTIN_NAMES)}), a CSV path or a DrivingCycle"
    )


def _canonical_builtin_name(name: object) -> str | None:
    if not isinstance(name, str):
        return None
    key = name.strip().upper().replace("-", "").replace("_", "").replace(" ", "")
    return _BUILTIN_KEYS.get(key)


@functools.lru_cache(maxsize=None)
def _builtin_cycle(name: str) -> DrivingCycle:
    # Cached: the cycles are immutable and the CSVs need parsing only once.
    if name == "NEDC":
        return _nedc()
    if name == "HWFET":
        return _packaged_cycle("HWFET", "hwfet.csv", "US EPA Highway Fuel Economy Test")
    if name == "UDDS":
        return _packaged_cycle("UDDS", "udds.csv", "US EPA Urban Dynamometer Driving Schedule")
    if name == "FTP-75":
        return _ftp75(_builtin_cycle("UDDS"))
    raise AssertionError(f"no builder for built-in cycle {name!r}")  # pragma: no cover


def _nedc() -> DrivingCycle:
    ece = np.array(NEDC_ECE15_BREAKPOINTS_S_KM_PER_H, dtype=float)
    eudc = np.array(NEDC_EUDC_BREAKPOINTS_S_KM_PER_H, dtype=float)
    ece_duration_s = ece[-1, 0]
    pieces = [ece + [k * ece_duration_s, 0.0] for k in range(_NEDC_ECE15_COUNT)]
    pieces.append(eudc + [NEDC_EUDC_START_S, 0.0])
    table = np.concatenate(pieces)
    # Consecutive pieces share their joining breakpoint (same time, speed 0): drop the
    # repeats so that the table's times increase strictly.
    keep = np.concatenate(([True], np.diff(table[:, 0]) > 0.0))
    table = table[keep]
    time_s = np.arange(0.0, table[-1, 0] + 0.5 * _NEDC_SAMPLE_PERIOD_S, _NEDC_SAMPLE_PERIOD_S)
    speed_km_per_h = np.interp(time_s, table[:, 0], table[:, 1])
    return DrivingCycle(
        name="NEDC",
        time_s=time_s,
        speed_m_per_s=speed_km_per_h / KM_PER_H_PER_M_PER_S,
        source="UN ECE R83 NEDC (4 x ECE-15 + EUDC) breakpoint table, built in code, 1 Hz",
    )


def _packaged_cycle(name: str, file_name: str, title: str) -> DrivingCycle:
    data_file = resources.files("regensus") / "data" / file_name
    with resources.as_file(data_file) as path:
        time_s, speed_m_per_s = _read_cycle_csv(path, label=f"regensus data/{file_name}")
    return DrivingCycle(
        name=name,
        time_s=time_s,
        speed_m_per_s=speed_m_per_s,
        source=f"{title} (public domain, 1 Hz), package data data/{file_name} "
               "from fastsim 3.1.0 resources; see data/CYCLES.md",
    )


def _ftp75(udds: DrivingCycle) -> DrivingCycle:
    t0 = udds.time_s[0]
    head = (udds.time_s - t0) <= FTP75_REPEAT_DURATION_S
    end_s = udds.time_s[-1] - t0
    # The UDDS starts and ends at rest, so the repeated head joins the first pass without a
    # jump; the repeat's first sample coincides with the UDDS's last one and is dropped.
    if udds.speed_m_per_s[0] != udds.speed_m_per_s[-1]:
        raise AssertionError("UDDS must start and end at the same speed")  # pragma: no cover
    repeat_time_s = udds.time_s[head][1:] - t0 + end_s
    repeat_speed = udds.speed_m_per_s[head][1:]
    return DrivingCycle(
        name="FTP-75",
        time_s=np.concatenate((udds.time_s - t0, repeat_time_s)),
        speed_m_per_s=np.concatenate((udds.speed_m_per_s, repeat_speed)),
        source="US EPA FTP-75: UDDS then its first 505 s again (hot soak not driven), "
               "from package data data/udds.csv",
    )


# -- CSV reading --------------------------------------------------------------------------


def _read_cycle_csv(path: Path, label: str | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Parse a cycle CSV into (time_s, speed_m_per_s), raising DataFileError on any rule."""
    where = label if label is not None else str(path)

    def fail(message: str) -> DataFileError:
        # One line, whatever the user's file contains.
        return DataFileError(f"cycle file {where}: {message}".replace("\n", " "))

    try:
        # utf-8-sig: spreadsheet programs often write a byte-order mark before the header.
        with open(path, newline="", encoding="utf-8-sig") as handle:
            text = handle.read()
    except FileNotFoundError:
        raise fail("not found") from None
    except IsADirectoryError:
        raise fail("is a directory, not a CSV file") from None
    except UnicodeDecodeError as exc:
        raise fail(f"not UTF-8 text ({exc.reason} at byte {exc.start})") from None
    except OSError as exc:
        raise fail(f"cannot be read ({exc.strerror or exc})") from None

    reader = csv.reader(text.splitlines(keepends=True))
    header: list[str] | None = None
    header_line = 0
    for row in reader:
        if any(cell.strip() for cell in row):
            header = [cell.strip() for cell in row]
            header_line = reader.line_num
            break
    if header is None:
        raise fail(
            f"line 1: no header row; required columns: {_TIME_COLUMN} and one of "
            f"{' or '.join(_SPEED_COLUMNS)}"
        )

    found = ", ".join(repr(h) for h in header)
    duplicates = sorted({h for h in header if header.count(h) > 1 and h in
                         (_TIME_COLUMN, *_SPEED_COLUMNS)})
    if duplicates:
        raise fail(f"line {header_line}: column {duplicates[0]} appears more than once; "
                   f"found columns: {found}")
    speed_columns = [c for c in _SPEED_COLUMNS if c in header]
    missing = []
    if _TIME_COLUMN not in header:
        missing.append(_TIME_COLUMN)
    if not speed_columns:
        missing.append(" or ".join(_SPEED_COLUMNS))
    if missing:
        raise fail(
            f"line {header_line}: missing column {' and '.join(missing)}; required: "
            f"{_TIME_COLUMN} and one of {' or '.join(_SPEED_COLUMNS)}; found: {found}"
        )
    if len(speed_columns) > 1:
        raise fail(
            f"line {header_line}: both {' and '.join(speed_columns)} are present; give "
            "exactly one speed column"
        )
    speed_column = speed_columns[0]
    to_m_per_s = 1.0 / KM_PER_H_PER_M_PER_S if speed_column == "speed_km_per_h" else 1.0
    time_index = header.index(_TIME_COLUMN)
    speed_index = header.index(speed_column)

    def number(row: list[str], index: int, column: str, line: int) -> float:
        if index >= len(row) or not row[index].strip():
            raise fail(f"line {line}, column {index + 1} ({column}): missing value")
        cell = row[index].strip()
        try:
            value = float(cell)
        except ValueError:
            raise fail(
                f"line {line}, column {index + 1} ({column}): {cell[:40]!r} is not a number"
            ) from None
        if not math.isfinite(value):
            raise fail(
                f"line {line}, column {index + 1} ({column}): {cell[:40]!r} is not finite"
            )
        return value

    times: list[float] = []
    speeds: list[float] = []
    previous_line = header_line
    for row in reader:
        if not any(cell.strip() for cell in row):
            continue  # blank lines (often a trailing one) carry no sample
        line = reader.line_num
        t = number(row, time_index, _TIME_COLUMN, line)
        v = number(row, speed_index, speed_column, line)
        if times and not t > times[-1]:
            raise fail(
                f"line {line}, column {time_index + 1} ({_TIME_COLUMN}): {t!r} is not "
                f"greater than {times[-1]!r} at line {previous_line}; times must increase "
                "strictly"
            )
        if v < 0.0:
            raise fail(
                f"line {line}, column {speed_index + 1} ({speed_column}): {v!r} is "
                "negative; speeds must be >= 0"
            )
        times.append(t)
        speeds.append(v * to_m_per_s)
        previous_line = line
    if len(times) < 2:
        raise fail(
            f"line {reader.line_num}: {len(times)} data row(s); a cycle needs at least two"
        )
    return np.array(times), np.array(speeds)
