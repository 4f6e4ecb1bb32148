"""Vehicle speed as a function of time: a constant speed, a sampled speed trace, a driving cycle.

Every speed here offers ``speed_at(time_s)`` [m/s] and ``position_at(time_s)`` [m], the
distance travelled since the start (the exact integral of the speed), which is all the
road-to-wheel path (:mod:`regensus.excitation.wheel_inputs`) needs. A
:class:`~regensus.excitation.cycles.DrivingCycle` is such a speed too; :class:`SpeedTrace`
reuses its piecewise-linear arithmetic for unnamed samples.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from regensus import checks
from regensus.errors import InputError, RegensusError
from regensus.excitation.cycle_data import MAX_SPEED_M_PER_S
from regensus.excitation.cycles import DrivingCycle, check_speed_samples

__all__ = ["ConstantSpeed", "SpeedProfile", "SpeedTrace", "as_speed_profile", "check_speed"]

# A constant speed obeys the driving cycles' bound (cycle_data.MAX_SPEED_M_PER_S, 150 m/s =
# 540 km/h, above any road vehicle's top speed): one speed limit wherever a speed is read.
_SPEED_REASON = "a road vehicle's speed, 540 km/h at most, as for driving cycles"


def check_speed(name: str, value, error: type[RegensusError] = InputError) -> float:
    """`value` as a constant vehicle speed [m/s] in [0, :data:`MAX_SPEED_M_PER_S`] (150 m/s).

    Above 150 m/s (540 km/h) no road vehicle drives: such a value is a unit mistake (km/h
    typed for m/s) or junk, and the road's excitation frequencies it gives mean nothing.

    Parameters
    ----------
    name : str
        Name used in the error message (``speed_m_per_s``, ``speeds_m_per_s[2]``).
    value : object
        A real number [m/s].
    error : type, optional
        Exception class raised, default :class:`~regensus.errors.InputError`.

    Returns
    -------
    float
        The speed; -0.0 is returned as 0.0.
    """
    speed = checks.in_interval(name, value, 0.0, MAX_SPEED_M_PER_S, error=error, unit="m/s",
                               why=_SPEED_REASON)
    return speed + 0.0  # -0.0 becomes 0.0, so "-0 m/s" is never echoed


class SpeedProfile(Protocol):
    """Anything with a speed and a travelled distance as functions of time."""

    def speed_at(self, time_s):
        """Speed [m/s] at times [s].

        Parameters
        ----------
        time_s : array_like
            Query times [s].
        """
        ...

    def position_at(self, time_s):
        """Distance travelled since the start [m] at times [s].

        Parameters
        ----------
        time_s : array_like
            Query times [s].
        """
        ...


@dataclass(frozen=True)
class ConstantSpeed:
    """A constant vehicle speed (0 is a stopped vehicle).

    Parameters
    ----------
    speed_m_per_s : float
        The speed [m/s], in [0, 150] (:func:`check_speed`).
    """

    speed_m_per_s: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "speed_m_per_s", check_speed("speed_m_per_s", self.speed_m_per_s))

    @property
    def duration_s(self) -> float:
        """How long the speed lasts [s]: ``math.inf``."""
        return math.inf

    def speed_at(self, time_s):
        """The speed [m/s] at every time.

        Parameters
        ----------
        time_s : array_like
            Query times [s] (any shape).

        Returns
        -------
        numpy.ndarray
            The speed, the shape of ``time_s``.
        """
        return np.full_like(np.asarray(time_s, dtype=float), self.speed_m_per_s)

    def position_at(self, time_s):
        """Distance travelled since t = 0 [m]: speed times time.

        Parameters
        ----------
        time_s : array_like
            Query times [s] (any shape).

        Returns
        -------
        numpy.ndarray
            The distance, the shape of ``time_s``.
        """
        return self.speed_m_per_s * np.asarray(time_s, dtype=float)


@dataclass(frozen=True)
class SpeedTrace:
    """A speed trace v(t), linear between samples; its distance is integrated exactly.

    Parameters
    ----------
    time_s : array_like
        Strictly increasing sample times [s], at least two.
    speed_m_per_s : array_like
        Speeds at those times, finite and >= 0 [m/s].
    """

    time_s: np.ndarray
    speed_m_per_s: np.ndarray

    def __post_init__(self) -> None:
        t, v = check_speed_samples(self.time_s, self.speed_m_per_s, "speed trace")
        object.__setattr__(self, "time_s", t)
        object.__setattr__(self, "speed_m_per_s", v)
        # The piecewise-linear arithmetic (speed, exact distance) is the driving cycle's.
        object.__setattr__(self, "_trace", DrivingCycle("speed trace", t, v))

    @property
    def duration_s(self) -> float:
        """Last sample time minus the first [s]."""
        return float(self.time_s[-1] - self.time_s[0])

    def _inside(self, time_s) -> np.ndarray:
        t = np.asarray(time_s, dtype=float)
        slack = 1e-12 * max(1.0, abs(float(self.time_s[-1])))
        if t.size and (t.min() < self.time_s[0] - slack or t.max() > self.time_s[-1] + slack):
            raise InputError(f"requested time_s = {t.min():g} to {t.max():g} s: must lie inside "
                             f"the speed trace, which covers {self.time_s[0]:g} to "
                             f"{self.time_s[-1]:g} s")
        return np.clip(t, self.time_s[0], self.time_s[-1])

    def speed_at(self, time_s):
        """Speed [m/s], linear between samples.

        Parameters
        ----------
        time_s : array_like
            Query times [s] inside the trace (a rounding overshoot of 1e-12 is clipped).

        Returns
        -------
        float or numpy.ndarray
            The speed, the shape of ``time_s``.
        """
        return self._trace.speed_at(self._inside(time_s))

    def position_at(self, time_s):
        """Distance travelled since the first sample [m] (piecewise quadratic, exact).

        Parameters
        ----------
        time_s : array_like
            Query times [s] inside the trace.

        Returns
        -------
        float or numpy.ndarray
            The distance, the shape of ``time_s``.
        """
        return self._trace.position_at(self._inside(time_s))


def as_speed_profile(speed) -> SpeedProfile:
    """A number becomes :class:`ConstantSpeed`; a profile object is returned as it is.

    Parameters
    ----------
    speed : float or SpeedProfile
        A constant speed [m/s] or anything with ``speed_at`` and ``position_at``.

    Returns
    -------
    SpeedProfile
    """
    if isinstance(speed, (int, float, np.floating, np.integer)):
        return ConstantSpeed(float(speed))
    if hasattr(speed, "speed_at") and hasattr(speed, "position_at"):
        return speed
    raise checks.invalid("speed", speed, "must be a number [m/s] or a speed profile")
