"""What every road offers (the :class:`Road` interface and the checks of its contract), and the
analytic sine road.

A road is an elevation profile along the distance ``s`` travelled, for one track (the left
and right wheels see the same profile) or two tracks (index 0 = left, 1 = right). The module
that turns a road and a vehicle speed into wheel inputs in time
(:mod:`regensus.excitation.wheel_inputs`) needs only this interface, so it does not care
where the profile came from: :class:`SineRoad` here, or a gridded
:class:`~regensus.excitation.profiles.RoadProfile` (generated from an ISO 8608 spectrum or
measured).

Units: distance in m, elevation in m, slope dz/ds dimensionless.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np

from regensus import checks
from regensus.errors import InputError, ParameterError

__all__ = ["Road", "SineRoad", "road_positions", "track_row", "MAX_SINE_AMPLITUDE_M",
           "SINE_WAVELENGTH_RANGE_M"]

#: Largest sine road amplitude [m]. The models are linear about a static equilibrium: a
#: suspension travels about +-0.1 m and a tyre deflects a few cm before it leaves the road,
#: so 1 m (a 2 m crest to trough, the paper uses 0.03 m) is already far past what they can
#: mean; beyond it a result is a number of the equations, not of a vehicle (1e150 m gave
#: 1e304 W).
MAX_SINE_AMPLITUDE_M = 1.0

#: Shortest and longest sine road wavelength [m]. 1 cm is coarse texture, shorter than a
#: tyre's contact patch (about 0.1 m), so the point contact of the models is then already an
#: idealisation; ISO 8608's band is 0.35 to 90 m. 10 km is a long hill: a longer wave is a
#: grade, not a vibration (at 150 m/s it excites below 0.015 Hz).
SINE_WAVELENGTH_RANGE_M = (0.01, 1e4)

# Relative tolerance on the road's end: a distance integrated from a speed trace may overshoot
# a road of exactly that length by rounding; beyond this it is a user error.
_END_RTOL = 1e-9


@runtime_checkable
class Road(Protocol):
    """What every road offers: elevation and slope along the distance travelled.

    Attributes
    ----------
    n_tracks : int
        1 (both sides of the vehicle see the same profile) or 2 (index 0 = left, 1 = right).
    length_m : float
        Length of the road [m]; ``math.inf`` for an analytic infinite road. Positions lie in
        ``[0, length_m]``.
    """

    n_tracks: int
    length_m: float

    def evaluate(self, position_m: np.ndarray, track: int) -> tuple[np.ndarray, np.ndarray]:
        """Elevation [m] and slope dz/ds [-] at positions [m] (any shape).

        For ``n_tracks == 1`` track index 0 or 1 both return the single track. Positions
        outside ``[0, length_m]`` raise :class:`~regensus.errors.InputError`.

        Parameters
        ----------
        position_m : array_like
            Positions along the road [m].
        track : int
            0 (left) or 1 (right).
        """
        ...


def track_row(track: object, n_tracks: int) -> int:
    """The row of a road with ``n_tracks`` tracks that wheel track ``track`` runs on.

    Parameters
    ----------
    track : int
        0 (left) or 1 (right).
    n_tracks : int
        Tracks of the road: 1 (the same profile under both wheels) or 2.

    Returns
    -------
    int
        ``track`` for a two-track road, 0 for a one-track road.

    Raises
    ------
    regensus.errors.InputError
        ``track`` is not 0 or 1.
    """
    if isinstance(track, bool) or not isinstance(track, numbers.Integral) or track not in (0, 1):
        raise checks.invalid("track", track, "must be 0 (left) or 1 (right)")
    # A one-track road is the same under both wheels.
    return int(track) if n_tracks == 2 else 0


def road_positions(position_m: object, length_m: float) -> np.ndarray:
    """Positions as a float array, checked to lie on a road of ``length_m``.

    Parameters
    ----------
    position_m : array_like
        Positions along the road [m] (any shape).
    length_m : float
        Length of the road [m] (``math.inf`` for an infinite road). A rounding overshoot of
        the end by up to 1e-9 of the length is accepted.

    Returns
    -------
    numpy.ndarray
        The positions, the shape of ``position_m``.

    Raises
    ------
    regensus.errors.InputError
        A position is non-finite, negative or beyond the road's end.
    """
    s = np.asarray(position_m, dtype=float)
    if s.size == 0:
        return s
    if not np.all(np.isfinite(s)):
        bad = s[~np.isfinite(s)].flat[0]
        raise checks.invalid("position_m", bad, "must be a finite number")
    s_min = float(s.min())
    s_max = float(s.max())
    tol = _END_RTOL * max(length_m, 1.0) if math.isfinite(length_m) else 0.0
    if s_min < 0.0 or s_max > length_m + tol:
        bad = s_min if s_min < 0.0 else s_max
        raise InputError(
            f"position_m = {bad!r}: must lie on the road, in [0, {length_m!r}] m (road "
            f"length_m = {length_m!r}); make the road at least as long as the distance driven"
        )
    return s


@dataclass(frozen=True)
class SineRoad:
    """Harmonic road ``z(s) = A sin(2 pi s / wavelength + phase)``, infinite, one track.

    The paper's speed study uses amplitude 0.03 m and wavelength 1 m with left = right.

    Parameters
    ----------
    amplitude_m : float
        Amplitude A [m], in [0, 1] (:data:`MAX_SINE_AMPLITUDE_M`).
    wavelength_m : float
        Wavelength [m], in [0.01, 1e4] (:data:`SINE_WAVELENGTH_RANGE_M`).
    phase_rad : float, optional
        Phase at s = 0 [rad], default 0.0.
    """

    amplitude_m: float
    wavelength_m: float
    phase_rad: float = 0.0

    def __post_init__(self) -> None:
        amplitude = checks.in_interval(
            "amplitude_m", self.amplitude_m, 0.0, MAX_SINE_AMPLITUDE_M, error=ParameterError,
            unit="m", why="a suspension travels about 0.1 m; the models are linear about rest")
        wavelength = checks.in_interval(
            "wavelength_m", self.wavelength_m, *SINE_WAVELENGTH_RANGE_M, error=ParameterError,
            unit="m", why="coarse road texture to a long hill")
        object.__setattr__(self, "amplitude_m", amplitude + 0.0)  # -0.0 as 0.0
        object.__setattr__(self, "wavelength_m", wavelength)
        object.__setattr__(self, "phase_rad",
                           checks.finite("phase_rad", self.phase_rad, ParameterError))

    @property
    def n_tracks(self) -> int:
        """Number of tracks: 1 (left = right)."""
        return 1

    @property
    def length_m(self) -> float:
        """Road length [m]: ``math.inf``."""
        return math.inf

    def evaluate(self, position_m: np.ndarray, track: int = 0) -> tuple[np.ndarray, np.ndarray]:
        """Exact elevation [m] and slope dz/ds [-] at positions [m] (any shape, >= 0).

        Parameters
        ----------
        position_m : array_like
            Positions along the road [m], finite and >= 0.
        track : int, optional
            0 (left) or 1 (right); both give the same profile. Default 0.

        Returns
        -------
        elevation_m, slope : numpy.ndarray
            Arrays of the shape of ``position_m``.
        """
        track_row(track, 1)
        s = road_positions(position_m, math.inf)
        k = 2.0 * math.pi / self.wavelength_m
        arg = k * s + self.phase_rad
        return self.amplitude_m * np.sin(arg), self.amplitude_m * k * np.cos(arg)
