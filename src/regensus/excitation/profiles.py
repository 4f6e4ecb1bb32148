"""Road profiles on a uniform grid: random realizations of an ISO 8608 spectrum, measured
profiles, and their cubic Hermite evaluation.

- :func:`generate_road`: a seeded random realization of a
  :class:`~regensus.excitation.iso8608.RoadSpectrum` (harmonic superposition evaluated by an
  inverse FFT), one track or two correlated tracks.
- :class:`RoadProfile`: a profile on a uniform grid (generated or measured), evaluated by
  cubic Hermite interpolation of elevation and slope; it is a
  :class:`~regensus.excitation.sine_road.Road`.
- :class:`HermiteWeights`: the interpolation weights at fixed positions, computed once and
  applied to many profiles of one grid (a Monte Carlo study).

Units: distance in m, elevation in m, slope dz/ds dimensionless.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass, field

import numpy as np
import scipy.fft

from regensus import checks
from regensus.errors import InputError, ParameterError
from regensus.excitation.iso8608 import RoadSpectrum
from regensus.excitation.sine_road import road_positions, track_row

__all__ = ["HermiteWeights", "RoadProfile", "generate_road"]

# Deviation from a uniform grid accepted in measured positions, as a fraction of the spacing.
_GRID_RTOL = 1e-3
# The frequency grid of a generated road has at least this many lines per n_min of band,
# so the low end (where most of the variance is) is finely resolved.
_LOW_END_LINES = 50
# Guard against grids that cannot be held in memory (8 bytes per point and array).
_MAX_POINTS = 2**30


def _frozen_array(name: str, value: object) -> np.ndarray:
    """A read-only 2-D float copy of ``value`` (1-D input becomes one track)."""
    arr = np.array(value, dtype=float)
    if arr.ndim == 1:
        arr = arr[np.newaxis, :]
    if arr.ndim != 2 or arr.shape[0] not in (1, 2) or arr.shape[1] < 2:
        raise InputError(
            f"{name} shape = {np.shape(value)}: must be (n_tracks, n_points) with "
            "n_tracks 1 or 2 and n_points >= 2"
        )
    if not np.all(np.isfinite(arr)):
        bad = int(np.flatnonzero(~np.isfinite(arr.ravel()))[0])
        raise checks.invalid(f"{name}[{bad}]", float(arr.ravel()[bad]), "must be a finite number")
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
        object.__setattr__(self, "spacing_m", checks.positive("spacing_m", self.spacing_m,
                                                                   ParameterError))
        elevation = _frozen_array("elevation_m", self.elevation_m)
        slope = _frozen_array("slope", self.slope)
        if slope.shape != elevation.shape:
            raise InputError(
                f"slope shape = {slope.shape}: must equal elevation_m shape "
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
                f"position_m shape = {s.shape}: must be 1-D with at least 3 samples"
            )
        if not np.all(np.isfinite(s)):
            bad = int(np.flatnonzero(~np.isfinite(s))[0])
            raise checks.invalid(f"position_m[{bad}]", float(s[bad]), "must be a finite number")
        spacing = (s[-1] - s[0]) / (s.size - 1)
        if not spacing > 0.0:
            raise InputError(
                f"position_m = [{s[0]!r}, ..., {s[-1]!r}]: must increase"
            )
        deviation = np.abs(s - (s[0] + spacing * np.arange(s.size)))
        worst = int(np.argmax(deviation))
        if deviation[worst] > _GRID_RTOL * spacing:
            raise InputError(
                f"position_m[{worst}] = {s[worst]!r}: must lie on the uniform grid of spacing "
                f"{spacing!r} m (off by {deviation[worst]!r} m; resample the profile first)"
            )
        z = _frozen_array("elevation_m", elevation_m)
        if z.shape[1] != s.size:
            raise InputError(
                f"elevation_m shape = {np.shape(elevation_m)}: must have "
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
        row = track_row(track, self.n_tracks)
        weights = HermiteWeights.at(road_positions(position_m, self.length_m), self.spacing_m,
                                    self.n_points)
        return weights.apply(self.elevation_m[row], self.slope[row])

    def sampler(self, position_m: np.ndarray) -> "HermiteWeights":
        """Interpolation weights at fixed positions, reusable for every profile of this grid.

        A Monte Carlo study drives many road realizations over the same positions; the
        weights are computed once and :meth:`HermiteWeights.apply` then costs a few array
        operations per realization.

        Parameters
        ----------
        position_m : array_like
            Positions [m] in ``[0, length_m]``.

        Returns
        -------
        HermiteWeights
        """
        return HermiteWeights.at(road_positions(position_m, self.length_m), self.spacing_m,
                                 self.n_points)


@dataclass(frozen=True, eq=False)
class HermiteWeights:
    """Cubic Hermite interpolation weights at fixed positions on a uniform grid.

    With ``t`` the position inside cell ``i`` (0..1) and the slope scaled to ``m = z' h``,
    elevation ``= a0 z_i + a1 m_i + a2 z_{i+1} + a3 m_{i+1}`` and slope
    ``= (b0 (z_i - z_{i+1}) + b1 m_i + b2 m_{i+1}) / h``. Build with :meth:`at`.

    Parameters
    ----------
    spacing_m : float
        Grid spacing h [m].
    n_points : int
        Grid points the weights index into.
    index : numpy.ndarray of int
        Cell ``i`` of each position.
    elevation_basis : tuple of numpy.ndarray
        ``(a0, a1, a2, a3)`` at each position.
    slope_basis : tuple of numpy.ndarray
        ``(b0, b1, b2)`` at each position.
    """

    spacing_m: float
    n_points: int
    index: np.ndarray
    elevation_basis: tuple
    slope_basis: tuple

    @classmethod
    def at(cls, position_m: np.ndarray, spacing_m: float, n_points: int) -> "HermiteWeights":
        """Weights at `position_m` on the grid ``j * spacing_m``, j = 0 .. n_points - 1.

        Parameters
        ----------
        position_m : array_like
            Positions [m], already checked to lie on the grid's road.
        spacing_m : float
            Grid spacing [m].
        n_points : int
            Number of grid points (>= 2).

        Returns
        -------
        HermiteWeights
        """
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

        Parameters
        ----------
        elevation_row : numpy.ndarray
            Grid elevations of one track [m], at least ``n_points`` long.
        slope_row : numpy.ndarray
            Grid slopes dz/ds of the same track [-].
        out_elevation, out_slope : numpy.ndarray, optional
            Arrays of the positions' length that receive the results; default new arrays.
        work : dict, optional
            Keeps scratch arrays between calls, so repeated calls allocate nothing; the
            numbers are the same either way.

        Returns
        -------
        elevation_m, slope : numpy.ndarray
            At the positions.
        """
        if elevation_row.shape[-1] < self.n_points:
            raise InputError(f"road profile points = {elevation_row.shape[-1]}: must be at least "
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
        f"rng = {checks.format_value(rng)}: must be a numpy.random.Generator, a non-negative "
        "int seed or None"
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
        raise checks.invalid("spectrum", spectrum, "must be a RoadSpectrum", ParameterError)
    length = checks.positive("length_m", length_m, ParameterError)
    spacing = checks.positive("spacing_m", spacing_m, ParameterError)
    n_max = spectrum.n_max_cycles_per_m
    nyquist_spacing = 1.0 / (2.0 * n_max)
    if spacing > nyquist_spacing:
        raise ParameterError(
            f"spacing_m = {spacing!r}: must be <= 1/(2 n_max) = {nyquist_spacing:.4g} m for "
            f"n_max_cycles_per_m = {n_max!r} (Nyquist); 1/(8 n_max) = "
            f"{1.0 / (8.0 * n_max):.4g} m or less keeps the interpolation error at n_max "
            "under about 1 %"
        )
    if isinstance(n_tracks, bool) or n_tracks not in (1, 2):
        raise checks.invalid("n_tracks", n_tracks, "must be 1 or 2", ParameterError)
    if n_tracks == 2:
        if track_width_m is None:
            raise ParameterError(
                "track_width_m = None: must be given for n_tracks = 2 (the distance between "
                "the left and right tracks [m])"
            )
        width = checks.non_negative("track_width_m", track_width_m, ParameterError)
    generator = _generator(rng)

    n_intervals = _n_intervals(length, spacing)
    n_fft_min = max(
        n_intervals, math.ceil(_LOW_END_LINES / spectrum.n_min_cycles_per_m / spacing)
    )
    if n_intervals + 1 > _MAX_POINTS or n_fft_min > _MAX_POINTS:
        raise checks.invalid("length_m", length, f"must need at most {_MAX_POINTS} grid points "
                             f"at spacing_m = {spacing!r} (it is too large)", ParameterError)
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
