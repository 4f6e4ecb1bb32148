"""Road profiles in space: sine roads, ISO 8608 spectra and random road realizations.

A road is an elevation profile along the distance ``s`` travelled, for one track (the left
and right wheels see the same profile) or two tracks (index 0 = left, 1 = right). Every road
type offers the small :class:`Road` interface, so the module that turns a road and a vehicle
speed into wheel inputs in time does not care where the profile came from:

- :class:`SineRoad`: analytic harmonic road, infinite, exact slope.
- :class:`RoadSpectrum`: ISO 8608 displacement PSD ``Gd(n) = Gd(n0) (n / n0)^(-w)`` on a band
  of spatial frequencies, with the class values of ISO 8608 and the isotropic left-right
  coherency of Dodds and Robson (1973).
- :func:`generate_road`: a seeded random realization of a spectrum (harmonic superposition
  evaluated by an inverse FFT), one track or two correlated tracks.
- :class:`RoadProfile`: a profile on a uniform grid (generated or measured), evaluated by
  cubic Hermite interpolation of elevation and slope.

Units: distance in m, spatial frequency ``n`` in cycle/m, elevation in m, slope dz/ds
dimensionless, displacement PSD in m^2 / (cycle/m) = m^3 (one-sided: the variance is the
integral of the PSD over n > 0).
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass, field, replace
from typing import Protocol, runtime_checkable

import numpy as np
import scipy.fft
import scipy.special

from regensus.errors import InputError, ParameterError

__all__ = [
    "HermiteWeights",
    "ROAD_CLASSES",
    "ISO_N0_CYCLES_PER_M",
    "Road",
    "SineRoad",
    "RoadSpectrum",
    "RoadProfile",
    "class_power_factor",
    "isotropic_coherency",
    "generate_road",
]

#: Reference spatial frequency of ISO 8608 class values [cycle/m].
ISO_N0_CYCLES_PER_M = 0.1

#: ISO 8608 road classes: Gd(n0) at n0 = 0.1 cycle/m [m^3]. These are the geometric means of
#: the classes; the class limits (A: 8e-6 to 32e-6, B: 32e-6 to 128e-6, ...) are not the
#: class values.
ROAD_CLASSES: dict[str, float] = {
    "A": 16e-6,
    "B": 64e-6,
    "C": 256e-6,
    "D": 1024e-6,
    "E": 4096e-6,
    "F": 16384e-6,
    "G": 65536e-6,
    "H": 262144e-6,
}

# Relative tolerance on the road's end: a distance integrated from a speed trace may overshoot
# a road of exactly that length by rounding; beyond this it is a user error.
_END_RTOL = 1e-9
# Deviation from a uniform grid accepted in measured positions, as a fraction of the spacing.
_GRID_RTOL = 1e-3
# The frequency grid of a generated road has at least this many lines per n_min of band,
# so the low end (where most of the variance is) is finely resolved.
_LOW_END_LINES = 50
# Guard against grids that cannot be held in memory (8 bytes per point and array).
_MAX_POINTS = 2**30


# --------------------------------------------------------------------------------------------
# Validation helpers
# --------------------------------------------------------------------------------------------


def _finite_float(name: str, value: object) -> float:
    """Return ``value`` as a float or raise ParameterError naming ``name``."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ParameterError(f"{name} = {value!r} is invalid: must be a real number")
    out = float(value)
    if not math.isfinite(out):
        raise ParameterError(f"{name} = {out!r} is invalid: must be finite")
    return out


def _positive_float(name: str, value: object) -> float:
    out = _finite_float(name, value)
    if out <= 0.0:
        raise ParameterError(f"{name} = {out!r} is invalid: must be > 0")
    return out


def _class_value(letter: object) -> tuple[str, float]:
    """Return the normalized class letter and its Gd(n0) [m^3]."""
    valid = ", ".join(ROAD_CLASSES)
    key = letter.strip().upper() if isinstance(letter, str) else None
    if key not in ROAD_CLASSES:
        raise ParameterError(
            f"road class = {letter!r} is unknown: must be one of {valid} (case-insensitive)"
        )
    return key, ROAD_CLASSES[key]


def _track_index(track: object, n_tracks: int) -> int:
    """Map a track index (0 left, 1 right) to a row of a profile with ``n_tracks`` rows."""
    if isinstance(track, bool) or not isinstance(track, numbers.Integral) or track not in (0, 1):
        raise InputError(f"track = {track!r} is invalid: must be 0 (left) or 1 (right)")
    # A one-track road is the same under both wheels.
    return int(track) if n_tracks == 2 else 0


def _positions(position_m: object, length_m: float) -> np.ndarray:
    """Return positions as a float array, checked to lie on a road of ``length_m``."""
    s = np.asarray(position_m, dtype=float)
    if s.size == 0:
        return s
    if not np.all(np.isfinite(s)):
        bad = s[~np.isfinite(s)].flat[0]
        raise InputError(f"position_m = {bad!r} is invalid: positions must be finite")
    s_min = float(s.min())
    s_max = float(s.max())
    tol = _END_RTOL * max(length_m, 1.0) if math.isfinite(length_m) else 0.0
    if s_min < 0.0 or s_max > length_m + tol:
        bad = s_min if s_min < 0.0 else s_max
        raise InputError(
            f"position_m = {bad!r} m is off the road: positions must lie in "
            f"[0, {length_m!r}] m (road length_m = {length_m!r}); make the road at least as "
            "long as the distance driven"
        )
    return s


# --------------------------------------------------------------------------------------------
# The interface
# --------------------------------------------------------------------------------------------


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
        """
        ...


# --------------------------------------------------------------------------------------------
# Sine road
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class SineRoad:
    """Harmonic road ``z(s) = A sin(2 pi s / wavelength + phase)``, infinite, one track.

    The paper's speed study uses amplitude 0.03 m and wavelength 1 m with left = right.

    Parameters
    ----------
    amplitude_m : float
        Amplitude A [m], finite and >= 0.
    wavelength_m : float
        Wavelength [m], finite and > 0.
    phase_rad : float, optional
        Phase at s = 0 [rad], default 0.0.
    """

    amplitude_m: float
    wavelength_m: float
    phase_rad: float = 0.0

    def __post_init__(self) -> None:
        amplitude = _finite_float("amplitude_m", self.amplitude_m)
        if amplitude < 0.0:
            raise ParameterError(f"amplitude_m = {amplitude!r} is invalid: must be >= 0")
        object.__setattr__(self, "amplitude_m", amplitude)
        wavelength = _positive_float("wavelength_m", self.wavelength_m)
        object.__setattr__(self, "wavelength_m", wavelength)
        object.__setattr__(self, "phase_rad", _finite_float("phase_rad", self.phase_rad))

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
        _track_index(track, 1)
        s = _positions(position_m, math.inf)
        k = 2.0 * math.pi / self.wavelength_m
        arg = k * s + self.phase_rad
        return self.amplitude_m * np.sin(arg), self.amplitude_m * k * np.cos(arg)


# --------------------------------------------------------------------------------------------
# Spectra
# --------------------------------------------------------------------------------------------


def class_power_factor(letter: str, reference: str = "A") -> float:
    """Ratio Gd(n0) of class ``letter`` to class ``reference`` [-].

    A linear model's mean power on a road scales with Gd(n0), so this is the factor from a
    result on the reference class to the same result on class ``letter`` (the elevation
    scales with its square root). Example: ``class_power_factor("C") == 16.0``.

    Parameters
    ----------
    letter, reference : str
        ISO 8608 class letters A to H (case-insensitive); ``reference`` defaults to "A".
    """
    return _class_value(letter)[1] / _class_value(reference)[1]


def isotropic_coherency(
    n_cycles_per_m: np.ndarray, track_width_m: float, waviness: float = 2.0
) -> np.ndarray:
    """Left-right coherency rho(n) of an isotropic road [-] (Dodds and Robson 1973).

    For a road surface whose every straight section has the PSD ``c n^(-w)``, two parallel
    tracks a distance B apart have the cross spectrum ``rho(n) Gd(n)`` with (nu = w / 2,
    x = 2 pi n B, K_nu the modified Bessel function of the second kind)

        rho(n) = 2^(1 - nu) / Gamma(nu) x^nu K_nu(x),     rho(0) = 1,

    which for the ISO waviness w = 2 is ``rho = x K1(x)`` and for w = 1 is ``exp(-x)``.
    rho is the coherency (real, in [0, 1]); the magnitude-squared coherence that
    ``scipy.signal.coherence`` estimates is ``rho**2``. The formula holds for a pure power
    law; on a band-limited spectrum it is the usual approximation.

    Parameters
    ----------
    n_cycles_per_m : array_like
        Spatial frequencies [cycle/m], >= 0 (the sign is ignored: rho is even in n).
    track_width_m : float
        Distance B between the left and right tracks [m], finite and >= 0.
    waviness : float, optional
        Waviness w of the spectrum [-], > 0; default 2.0.

    Returns
    -------
    numpy.ndarray
        rho(n), the shape of ``n_cycles_per_m``.
    """
    width = _finite_float("track_width_m", track_width_m)
    if width < 0.0:
        raise ParameterError(f"track_width_m = {width!r} is invalid: must be >= 0")
    nu = 0.5 * _positive_float("waviness", waviness)
    x = 2.0 * math.pi * width * np.abs(np.asarray(n_cycles_per_m, dtype=float))
    rho = np.ones_like(x)
    pos = x > 0.0
    xp = x[pos]
    if nu == 1.0:
        rho[pos] = xp * scipy.special.k1(xp)
    else:
        # kve = kv * exp(x) keeps the product finite where kv underflows.
        rho[pos] = (
            2.0 ** (1.0 - nu) / math.gamma(nu) * xp**nu * scipy.special.kve(nu, xp) * np.exp(-xp)
        )
    return rho


@dataclass(frozen=True)
class RoadSpectrum:
    """ISO 8608 one-sided displacement PSD ``Gd(n) = Gd(n0) (n / n0)^(-w)`` on a band.

    Outside ``[n_min, n_max]`` the PSD is zero. Build from a class with
    :meth:`from_class` (``RoadSpectrum.from_class("C")``).

    Parameters
    ----------
    gd_n0_m3 : float
        Gd(n0), the PSD at the reference frequency [m^3], finite and > 0.
    n0_cycles_per_m : float, optional
        Reference spatial frequency n0 [cycle/m], default 0.1 (ISO 8608).
    waviness : float, optional
        Waviness w [-], > 0; default 2.0 (ISO 8608).
    n_min_cycles_per_m : float, optional
        Lower band edge [cycle/m], > 0; default 0.011.
    n_max_cycles_per_m : float, optional
        Upper band edge [cycle/m], > n_min; default 2.83.

    Raises
    ------
    regensus.errors.ParameterError
        A value is non-finite or breaks its rule.
    """

    gd_n0_m3: float
    n0_cycles_per_m: float = ISO_N0_CYCLES_PER_M
    waviness: float = 2.0
    n_min_cycles_per_m: float = 0.011
    n_max_cycles_per_m: float = 2.83

    def __post_init__(self) -> None:
        for name in ("gd_n0_m3", "n0_cycles_per_m", "waviness", "n_min_cycles_per_m",
                     "n_max_cycles_per_m"):
            object.__setattr__(self, name, _positive_float(name, getattr(self, name)))
        if self.n_min_cycles_per_m >= self.n_max_cycles_per_m:
            raise ParameterError(
                f"n_min_cycles_per_m = {self.n_min_cycles_per_m!r} is invalid: must be < "
                f"n_max_cycles_per_m = {self.n_max_cycles_per_m!r}"
            )

    @classmethod
    def from_class(cls, letter: str, **band: float) -> RoadSpectrum:
        """Spectrum of ISO 8608 class ``letter`` (A to H, case-insensitive).

        Parameters
        ----------
        letter : str
            Class letter; Gd(n0) is the class value of :data:`ROAD_CLASSES` (the geometric
            mean of the class), at n0 = 0.1 cycle/m.
        **band : float
            Optional ``waviness``, ``n_min_cycles_per_m``, ``n_max_cycles_per_m``. ``n0`` is
            fixed at 0.1 cycle/m because the class values are defined there.
        """
        allowed = ("waviness", "n_min_cycles_per_m", "n_max_cycles_per_m")
        for key in band:
            if key not in allowed:
                raise ParameterError(
                    f"{key} = {band[key]!r} is not accepted by from_class: must be one of "
                    f"{', '.join(allowed)} (class values are defined at n0 = 0.1 cycle/m)"
                )
        return cls(gd_n0_m3=_class_value(letter)[1], **band)

    def scaled_to(self, letter: str) -> RoadSpectrum:
        """The same band and waviness with Gd(n0) of class ``letter``.

        The spectrum must be referenced at n0 = 0.1 cycle/m, where class values are defined.
        """
        if self.n0_cycles_per_m != ISO_N0_CYCLES_PER_M:
            raise ParameterError(
                f"n0_cycles_per_m = {self.n0_cycles_per_m!r} is invalid for scaled_to: class "
                f"values are defined at n0 = {ISO_N0_CYCLES_PER_M} cycle/m"
            )
        return replace(self, gd_n0_m3=_class_value(letter)[1])

    def psd(self, n_cycles_per_m: np.ndarray) -> np.ndarray:
        """One-sided displacement PSD Gd(n) [m^3], zero outside ``[n_min, n_max]``.

        Parameters
        ----------
        n_cycles_per_m : array_like
            Spatial frequencies [cycle/m] (any shape).
        """
        n = np.asarray(n_cycles_per_m, dtype=float)
        out = np.zeros_like(n)
        inside = (n >= self.n_min_cycles_per_m) & (n <= self.n_max_cycles_per_m)
        out[inside] = self.gd_n0_m3 * (n[inside] / self.n0_cycles_per_m) ** (-self.waviness)
        return out

    def band_variance_m2(self, n_low: np.ndarray, n_high: np.ndarray) -> np.ndarray:
        """Exact integral of Gd over ``[n_low, n_high]`` intersected with the band [m^2].

        Vectorized over ``n_low`` and ``n_high`` (broadcast); empty intervals give 0.
        """
        lo = np.maximum(np.asarray(n_low, dtype=float), self.n_min_cycles_per_m)
        hi = np.minimum(np.asarray(n_high, dtype=float), self.n_max_cycles_per_m)
        lo, hi = np.broadcast_arrays(lo, hi)
        out = np.zeros(lo.shape)
        ok = hi > lo
        w = self.waviness
        log_ratio = np.log(hi[ok] / lo[ok])
        # Integral of n^-w from lo to hi = lo^(1-w) L exprel((1-w) L), L = ln(hi/lo): one
        # formula for every w, accurate at and near w = 1.
        out[ok] = (
            self.gd_n0_m3
            * self.n0_cycles_per_m
            * (lo[ok] / self.n0_cycles_per_m) ** (1.0 - w)
            * log_ratio
            * scipy.special.exprel((1.0 - w) * log_ratio)
        )
        return out

    def variance_m2(self) -> float:
        """Elevation variance: the exact integral of Gd over the band [m^2]."""
        return float(self.band_variance_m2(self.n_min_cycles_per_m, self.n_max_cycles_per_m))

    def rms_m(self) -> float:
        """Elevation RMS: sqrt of :meth:`variance_m2` [m]."""
        return math.sqrt(self.variance_m2())

    def coherence(self, n_cycles_per_m: np.ndarray, track_width_m: float) -> np.ndarray:
        """Left-right coherency rho(n) [-] of the isotropic model with this waviness.

        ``rho = x K1(x)``, ``x = 2 pi n B`` for w = 2; see :func:`isotropic_coherency`.
        This is the coherency (cross spectrum / Gd); the magnitude-squared coherence is
        ``rho**2``.

        Parameters
        ----------
        n_cycles_per_m : array_like
            Spatial frequencies [cycle/m].
        track_width_m : float
            Distance B between the left and right tracks [m].
        """
        return isotropic_coherency(n_cycles_per_m, track_width_m, self.waviness)


# --------------------------------------------------------------------------------------------
# Gridded profiles
# --------------------------------------------------------------------------------------------


def _frozen_array(name: str, value: object) -> np.ndarray:
    """A read-only 2-D float copy of ``value`` (1-D input becomes one track)."""
    arr = np.array(value, dtype=float)
    if arr.ndim == 1:
        arr = arr[np.newaxis, :]
    if arr.ndim != 2 or arr.shape[0] not in (1, 2) or arr.shape[1] < 2:
        raise InputError(
            f"{name} shape = {np.shape(value)} is invalid: must be (n_tracks, n_points) with "
            "n_tracks 1 or 2 and n_points >= 2"
        )
    if not np.all(np.isfinite(arr)):
        raise InputError(f"{name} is invalid: contains non-finite values")
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True, eq=False)
class RoadProfile:
    """Road profile on a uniform grid ``s_j = j * spacing_m``, j = 0 .. n_points - 1.

    :meth:`evaluate` interpolates with cubic Hermite polynomials that match elevation and
    slope at the grid points, so the slope it returns is smooth, continuous and the exact
    derivative of the elevation it returns (a wheel's rate input ``dz/ds * v`` is consistent
    with its displacement input). For a profile sampled with ``k`` points per wavelength the
    elevation error is about ``(2 pi / k)^4 / 384`` of the amplitude.

    Parameters
    ----------
    spacing_m : float
        Grid spacing [m], finite and > 0.
    elevation_m : array_like
        Elevation [m], shape (n_tracks, n_points) with n_tracks 1 or 2 (row 0 = left,
        1 = right); a 1-D array is one track. Stored as a read-only float array.
    slope : array_like
        Slope dz/ds [-] at the grid points, the shape of ``elevation_m``.
    max_spatial_frequency_cycles_per_m : float, optional
        Highest spatial frequency of the content, if known (set by :func:`generate_road`).

    Attributes
    ----------
    n_tracks : int
        Number of tracks (rows of ``elevation_m``).
    length_m : float
        ``spacing_m * (n_points - 1)`` [m].
    """

    spacing_m: float
    # Arrays stay out of the repr (a road has hundreds of thousands of points).
    elevation_m: np.ndarray = field(repr=False)
    slope: np.ndarray = field(repr=False)
    # Highest spatial frequency the profile holds, when known (a generated road's band
    # edge); the time-step check uses it, else the grid's Nyquist frequency.
    max_spatial_frequency_cycles_per_m: float | None = None
    n_tracks: int = field(init=False)
    length_m: float = field(init=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "spacing_m", _positive_float("spacing_m", self.spacing_m))
        elevation = _frozen_array("elevation_m", self.elevation_m)
        slope = _frozen_array("slope", self.slope)
        if slope.shape != elevation.shape:
            raise InputError(
                f"slope shape = {slope.shape} is invalid: must equal elevation_m shape "
                f"{elevation.shape}"
            )
        object.__setattr__(self, "elevation_m", elevation)
        object.__setattr__(self, "slope", slope)
        object.__setattr__(self, "n_tracks", int(elevation.shape[0]))
        object.__setattr__(self, "length_m", self.spacing_m * (elevation.shape[1] - 1))

    @property
    def n_points(self) -> int:
        """Number of grid points per track."""
        return int(self.elevation_m.shape[1])

    @property
    def position_m(self) -> np.ndarray:
        """Grid positions [m], shape (n_points,)."""
        return self.spacing_m * np.arange(self.n_points)

    @classmethod
    def from_samples(cls, position_m: np.ndarray, elevation_m: np.ndarray) -> RoadProfile:
        """Profile from measured samples on a uniform grid.

        The slope at the grid points is estimated by second-order finite differences
        (``numpy.gradient`` with ``edge_order=2``: central differences inside, one-sided
        second-order differences at the two ends); its relative error on a component with
        ``k`` samples per wavelength is about ``(2 pi / k)^2 / 6``. Measured data should be
        low-pass filtered (to well below the sampling Nyquist) before this, as noise is
        amplified by differentiation.

        Parameters
        ----------
        position_m : array_like
            Sample positions [m], shape (n_points,), increasing with uniform spacing (each
            within 1e-3 spacing of the uniform grid). The road starts at the first sample:
            positions are measured from ``position_m[0]``.
        elevation_m : array_like
            Elevation [m], shape (n_points,) for one track or (2, n_points) for left, right.

        Raises
        ------
        regensus.errors.InputError
            Non-uniform, non-increasing or non-finite positions, or mismatched shapes.
        """
        s = np.asarray(position_m, dtype=float)
        if s.ndim != 1 or s.size < 3:
            raise InputError(
                f"position_m shape = {s.shape} is invalid: must be 1-D with at least 3 samples"
            )
        if not np.all(np.isfinite(s)):
            raise InputError("position_m is invalid: contains non-finite values")
        spacing = (s[-1] - s[0]) / (s.size - 1)
        if not spacing > 0.0:
            raise InputError(
                f"position_m is invalid: must increase (first {s[0]!r} m, last {s[-1]!r} m)"
            )
        deviation = np.abs(s - (s[0] + spacing * np.arange(s.size)))
        worst = int(np.argmax(deviation))
        if deviation[worst] > _GRID_RTOL * spacing:
            raise InputError(
                f"position_m[{worst}] = {s[worst]!r} m is off the uniform grid of spacing "
                f"{spacing!r} m by {deviation[worst]!r} m: spacing must be uniform (resample "
                "the profile first)"
            )
        z = _frozen_array("elevation_m", elevation_m)
        if z.shape[1] != s.size:
            raise InputError(
                f"elevation_m shape = {np.shape(elevation_m)} is invalid: must have "
                f"{s.size} points, one per position"
            )
        slope = np.gradient(z, spacing, axis=1, edge_order=2)
        return cls(spacing_m=spacing, elevation_m=z, slope=slope)

    def evaluate(self, position_m: np.ndarray, track: int = 0) -> tuple[np.ndarray, np.ndarray]:
        """Elevation [m] and slope dz/ds [-] at positions [m] by cubic Hermite interpolation.

        Parameters
        ----------
        position_m : array_like
            Positions [m] (any shape) in ``[0, length_m]``.
        track : int, optional
            0 (left) or 1 (right); a one-track profile returns its track for both.
            Default 0.

        Returns
        -------
        elevation_m, slope : numpy.ndarray
            Arrays of the shape of ``position_m``.

        Raises
        ------
        regensus.errors.InputError
            A position is off the road or non-finite, or the track index is not 0 or 1.
        """
        row = _track_index(track, self.n_tracks)
        weights = HermiteWeights.at(_positions(position_m, self.length_m), self.spacing_m,
                                    self.n_points)
        return weights.apply(self.elevation_m[row], self.slope[row])

    def sampler(self, position_m: np.ndarray) -> "HermiteWeights":
        """Interpolation weights at fixed positions, reusable for every profile of this grid.

        A Monte Carlo study drives many road realizations over the same positions; the
        weights are computed once and :meth:`HermiteWeights.apply` then costs a few array
        operations per realization.
        """
        return HermiteWeights.at(_positions(position_m, self.length_m), self.spacing_m,
                                 self.n_points)


@dataclass(frozen=True, eq=False)
class HermiteWeights:
    """Cubic Hermite interpolation weights at fixed positions on a uniform grid.

    With ``t`` the position inside cell ``i`` (0..1) and the slope scaled to ``m = z' h``,
    elevation ``= a0 z_i + a1 m_i + a2 z_{i+1} + a3 m_{i+1}`` and slope
    ``= (b0 (z_i - z_{i+1}) + b1 m_i + b2 m_{i+1}) / h``.
    """

    spacing_m: float
    n_points: int
    index: np.ndarray
    elevation_basis: tuple
    slope_basis: tuple

    @classmethod
    def at(cls, position_m: np.ndarray, spacing_m: float, n_points: int) -> "HermiteWeights":
        h = float(spacing_m)
        u = np.asarray(position_m, dtype=float) / h
        # The last cell also takes s == length_m (and the tolerated rounding beyond it).
        i = np.clip(np.floor(u).astype(np.intp), 0, n_points - 2)
        t = u - i
        t2 = t * t
        t3 = t2 * t
        elevation = (2.0 * t3 - 3.0 * t2 + 1.0, t3 - 2.0 * t2 + t, 3.0 * t2 - 2.0 * t3, t3 - t2)
        slope = (6.0 * t2 - 6.0 * t, 3.0 * t2 - 4.0 * t + 1.0, 3.0 * t2 - 2.0 * t)
        return cls(h, int(n_points), i, elevation, slope)

    def apply(self, elevation_row: np.ndarray, slope_row: np.ndarray, out_elevation=None,
              out_slope=None, work: dict | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Elevation [m] and slope [-] of one track's grid values at the positions.

        `out_elevation`, `out_slope` (arrays of the positions' length) receive the results
        and `work` (a dict) keeps scratch arrays between calls, so repeated calls allocate
        nothing; the numbers are the same either way.
        """
        if elevation_row.shape[-1] < self.n_points:
            raise InputError(f"road profile of {elevation_row.shape[-1]} points is shorter than "
                             f"the {self.n_points} points these weights were made for")
        h = self.spacing_m
        n = self.index.shape
        work = {} if work is None else work

        def scratch(name):
            array = work.get(name)
            if array is None or array.shape != n:
                array = work[name] = np.empty(n)
            return array

        z0 = np.take(elevation_row, self.index, out=scratch("z0"))
        z1 = np.take(elevation_row, self.index + 1, out=scratch("z1"))
        m0 = np.take(slope_row, self.index, out=scratch("m0"))
        m0 *= h
        m1 = np.take(slope_row, self.index + 1, out=scratch("m1"))
        m1 *= h
        tmp = scratch("tmp")
        a0, a1, a2, a3 = self.elevation_basis
        b0, b1, b2 = self.slope_basis
        elevation = np.empty(n) if out_elevation is None else out_elevation
        np.multiply(a0, z0, out=elevation)
        for basis, values in ((a1, m0), (a2, z1), (a3, m1)):
            np.multiply(basis, values, out=tmp)
            elevation += tmp
        slope = np.empty(n) if out_slope is None else out_slope
        np.subtract(z0, z1, out=tmp)
        np.multiply(b0, tmp, out=slope)
        for basis, values in ((b1, m0), (b2, m1)):
            np.multiply(basis, values, out=tmp)
            slope += tmp
        slope /= h
        return elevation, slope


# --------------------------------------------------------------------------------------------
# Random road generation
# --------------------------------------------------------------------------------------------


def _generator(rng: object) -> np.random.Generator:
    if isinstance(rng, np.random.Generator):
        return rng
    if rng is None:
        return np.random.default_rng()
    if isinstance(rng, numbers.Integral) and not isinstance(rng, bool) and rng >= 0:
        return np.random.default_rng(int(rng))
    raise ParameterError(
        f"rng = {rng!r} is invalid: must be a numpy.random.Generator, a non-negative int "
        "seed or None"
    )


def _n_intervals(length_m: float, spacing_m: float) -> int:
    """Number of grid intervals covering ``length_m`` (ignoring rounding in the ratio)."""
    ratio = length_m / spacing_m
    nearest = round(ratio)
    if abs(ratio - nearest) <= 1e-9 * max(ratio, 1.0):
        return max(int(nearest), 1)
    return int(math.ceil(ratio))


def generate_road(
    spectrum: RoadSpectrum,
    length_m: float,
    spacing_m: float = 0.05,
    rng: np.random.Generator | int | None = None,
    n_tracks: int = 1,
    track_width_m: float | None = None,
) -> RoadProfile:
    """Random road realizing ``spectrum``: harmonic superposition evaluated by inverse FFT.

    ``z(s) = sum_k a_k cos(2 pi n_k s + phi_k)`` with lines ``n_k = k / L_fft`` and phases
    ``phi_k`` uniform on [0, 2 pi). The classic amplitude is ``a_k = sqrt(2 Gd(n_k) dn)``
    with ``dn = 1 / L_fft``; here ``Gd(n_k) dn`` is replaced by the exact integral of Gd over
    the line's cell ``[n_k - dn/2, n_k + dn/2]`` within the band (the same to first order, but
    without the bias of sampling a steep spectrum at the band's low end). The mean square of
    the realization over one FFT period is therefore exactly :meth:`RoadSpectrum.variance_m2`.
    The slope is the exact derivative of the same sum (spectra times ``2 pi i n_k``).

    The FFT period is ``L_fft = N_fft * spacing_m`` with ``N_fft`` the smallest fast FFT
    size (``scipy.fft.next_fast_len``) such that ``L_fft >= length_m`` and
    ``L_fft >= 50 / n_min``, so there are at least 50 lines per ``n_min`` of band at the low
    end (between n_min and 2 n_min), where most of the variance is. The road is the first
    ``length / spacing + 1`` points of the periodic realization (the end point of a road one
    period long repeats the start).

    Two tracks: the left track is the one-track road of the same seed (its phases are drawn
    first); the right track has per line ``rho_k * left_k + sqrt(1 - rho_k^2) * indep_k``,
    ``indep_k`` a line of the same amplitude and an independent phase, ``rho_k`` the
    coherency :meth:`RoadSpectrum.coherence` at ``n_k``. The cross spectrum is then
    ``rho Gd``, the magnitude-squared coherence ``rho^2``, and the right track's PSD is Gd in
    expectation (its per-line amplitudes vary where ``0 < rho < 1``).

    Parameters
    ----------
    spectrum : RoadSpectrum
        Target displacement PSD.
    length_m : float
        Road length [m], > 0. The profile's ``length_m`` is this rounded up to a whole
        number of ``spacing_m``.
    spacing_m : float, optional
        Grid spacing [m], default 0.05. Must be <= 1 / (2 n_max) (Nyquist: 0.177 m for
        n_max = 2.83 cycle/m); with ``k = 1 / (spacing n_max)`` points per shortest
        wavelength the Hermite interpolation error at n_max is about ``(2 pi / k)^4 / 384``
        of that component (0.16 % at the default).
    rng : numpy.random.Generator or int or None, optional
        Source of the phases: a Generator (used and advanced), an int seed (the same seed
        gives the same road exactly), or None (fresh, non-reproducible). Default None.
    n_tracks : int, optional
        1 (left = right, as in the paper) or 2 (correlated left and right tracks). Default 1.
    track_width_m : float, optional
        Distance between left and right tracks [m]; required for two tracks.

    Returns
    -------
    RoadProfile
        Elevation and slope on the grid, shape (n_tracks, n_points).

    Raises
    ------
    regensus.errors.ParameterError
        Non-positive or non-finite length or spacing, spacing too coarse for n_max, bad
        ``n_tracks``, two tracks without a track width, or a bad ``rng``.
    """
    if not isinstance(spectrum, RoadSpectrum):
        raise ParameterError(f"spectrum = {spectrum!r} is invalid: must be a RoadSpectrum")
    length = _positive_float("length_m", length_m)
    spacing = _positive_float("spacing_m", spacing_m)
    n_max = spectrum.n_max_cycles_per_m
    nyquist_spacing = 1.0 / (2.0 * n_max)
    if spacing > nyquist_spacing:
        raise ParameterError(
            f"spacing_m = {spacing!r} is too coarse for n_max_cycles_per_m = {n_max!r}: must "
            f"be <= 1/(2 n_max) = {nyquist_spacing:.4g} m (Nyquist); 1/(8 n_max) = "
            f"{1.0 / (8.0 * n_max):.4g} m or less keeps the interpolation error at n_max "
            "under about 1 %"
        )
    if isinstance(n_tracks, bool) or n_tracks not in (1, 2):
        raise ParameterError(f"n_tracks = {n_tracks!r} is invalid: must be 1 or 2")
    if n_tracks == 2:
        if track_width_m is None:
            raise ParameterError(
                "track_width_m = None is invalid for n_tracks = 2: give the distance between "
                "the left and right tracks [m]"
            )
        width = _finite_float("track_width_m", track_width_m)
        if width < 0.0:
            raise ParameterError(f"track_width_m = {width!r} is invalid: must be >= 0")
    generator = _generator(rng)

    n_intervals = _n_intervals(length, spacing)
    n_fft_min = max(
        n_intervals, math.ceil(_LOW_END_LINES / spectrum.n_min_cycles_per_m / spacing)
    )
    if n_intervals + 1 > _MAX_POINTS or n_fft_min > _MAX_POINTS:
        raise ParameterError(
            f"length_m = {length!r} with spacing_m = {spacing!r} is too large: needs more "
            f"than {_MAX_POINTS} grid points"
        )
    n_fft = scipy.fft.next_fast_len(n_fft_min, real=True)
    period_m = n_fft * spacing
    dn = 1.0 / period_m

    # Lines strictly below the FFT Nyquist (a sampled cosine there cannot carry a phase)
    # whose cells reach into the band.
    k_low = max(1, math.floor(spectrum.n_min_cycles_per_m / dn + 0.5))
    k_high = min((n_fft - 1) // 2, math.ceil(n_max / dn - 0.5))
    k = np.arange(k_low, k_high + 1)
    n_k = k * dn
    power = spectrum.band_variance_m2(n_k - 0.5 * dn, n_k + 0.5 * dn)
    amplitude = np.sqrt(2.0 * power)

    phases = generator.uniform(0.0, 2.0 * np.pi, size=(n_tracks, k.size))
    lines = amplitude * np.exp(1j * phases)
    if n_tracks == 2:
        rho = spectrum.coherence(n_k, width)
        lines[1] = rho * lines[0] + np.sqrt(np.clip(1.0 - rho * rho, 0.0, None)) * lines[1]

    # irfft(X)[j] = (1/N) sum X_k e^{2 pi i k j / N} + c.c., so X_k = N a_k / 2 e^{i phi_k}.
    spectra = np.zeros((2 * n_tracks, n_fft // 2 + 1), dtype=complex)
    spectra[:n_tracks, k] = 0.5 * n_fft * lines
    spectra[n_tracks:, k] = spectra[:n_tracks, k] * (2j * np.pi * n_k)
    signals = scipy.fft.irfft(spectra, n=n_fft, axis=1, workers=-1)

    # The realization is periodic: index n_fft (a road exactly one period long) wraps to 0.
    idx = np.arange(n_intervals + 1) % n_fft
    signals = signals[:, idx]
    return RoadProfile(
        spacing_m=spacing, elevation_m=signals[:n_tracks], slope=signals[n_tracks:],
        max_spatial_frequency_cycles_per_m=spectrum.n_max_cycles_per_m,
    )
