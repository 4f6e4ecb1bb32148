"""ISO 8608 road spectra: class values, the class letter, the PSD on a band, left-right coherency.

The displacement PSD of a road class is ``Gd(n) = Gd(n0) (n / n0)^(-w)`` on a band of spatial
frequencies, with the class values of ISO 8608 at ``n0 = 0.1 cycle/m`` and waviness
``w = 2``. Two parallel tracks of an isotropic road are partly coherent (Dodds and Robson
1973, :func:`isotropic_coherency`).

Units: spatial frequency ``n`` in cycle/m, displacement PSD in m^2 / (cycle/m) = m^3
(one-sided: the variance is the integral of the PSD over n > 0), elevation in m.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
import scipy.special

from regensus import checks
from regensus.errors import ParameterError, RegensusError

__all__ = [
    "ISO_N0_CYCLES_PER_M",
    "ROAD_CLASSES",
    "RoadSpectrum",
    "class_power_factor",
    "isotropic_coherency",
    "road_class_letter",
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


def road_class_letter(letter: object, name: str = "road class",
                      error: type[RegensusError] = ParameterError) -> str:
    """The ISO 8608 class letter ``letter`` stands for, in upper case.

    The one place a class letter is read: blanks around it and its case are ignored, so
    ``" c "`` is ``"C"``.

    Parameters
    ----------
    letter : str
        A class letter A to H (case-insensitive).
    name : str, optional
        What the letter is called in the error message; default ``"road class"``.
    error : type, optional
        Exception class raised, default :class:`~regensus.errors.ParameterError`.

    Returns
    -------
    str
        One of the keys of :data:`ROAD_CLASSES`.

    Raises
    ------
    regensus.errors.RegensusError
        (of type `error`) ``letter`` is not a class letter; the message lists the valid ones.
    """
    return checks.one_of(name, letter, ROAD_CLASSES, error, case_sensitive=False)


def class_power_factor(letter: str, reference: str = "A") -> float:
    """Ratio Gd(n0) of class ``letter`` to class ``reference`` [-].

    A linear model's mean power on a road scales with Gd(n0), so this is the factor from a
    result on the reference class to the same result on class ``letter`` (the elevation
    scales with its square root). Example: ``class_power_factor("C") == 16.0``.

    Parameters
    ----------
    letter, reference : str
        ISO 8608 class letters A to H (case-insensitive); ``reference`` defaults to "A".

    Returns
    -------
    float
        ``Gd(n0)`` of ``letter`` over ``Gd(n0)`` of ``reference``.
    """
    return ROAD_CLASSES[road_class_letter(letter)] / ROAD_CLASSES[road_class_letter(reference)]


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
    width = checks.non_negative("track_width_m", track_width_m, ParameterError)
    nu = 0.5 * checks.positive("waviness", waviness, ParameterError)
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
            value = checks.positive(name, getattr(self, name), ParameterError)
            object.__setattr__(self, name, value)
        if self.n_min_cycles_per_m >= self.n_max_cycles_per_m:
            raise checks.invalid("n_min_cycles_per_m", self.n_min_cycles_per_m,
                                 f"must be < n_max_cycles_per_m = {self.n_max_cycles_per_m!r}",
                                 ParameterError)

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

        Returns
        -------
        RoadSpectrum
        """
        allowed = ("waviness", "n_min_cycles_per_m", "n_max_cycles_per_m")
        for key in band:
            if key not in allowed:
                raise checks.invalid(key, band[key], f"must not be given to from_class: give only "
                                     f"{', '.join(allowed)} (class values are defined at "
                                     f"n0 = 0.1 cycle/m)", ParameterError)
        return cls(gd_n0_m3=ROAD_CLASSES[road_class_letter(letter)], **band)

    def scaled_to(self, letter: str) -> RoadSpectrum:
        """The same band and waviness with Gd(n0) of class ``letter``.

        The spectrum must be referenced at n0 = 0.1 cycle/m, where class values are defined.

        Parameters
        ----------
        letter : str
            ISO 8608 class letter A to H (case-insensitive).

        Returns
        -------
        RoadSpectrum
        """
        if self.n0_cycles_per_m != ISO_N0_CYCLES_PER_M:
            raise checks.invalid("n0_cycles_per_m", self.n0_cycles_per_m,
                                 f"must be {ISO_N0_CYCLES_PER_M} cycle/m for scaled_to (class "
                                 "values are defined there)", ParameterError)
        return replace(self, gd_n0_m3=ROAD_CLASSES[road_class_letter(letter)])

    def psd(self, n_cycles_per_m: np.ndarray) -> np.ndarray:
        """One-sided displacement PSD Gd(n) [m^3], zero outside ``[n_min, n_max]``.

        Parameters
        ----------
        n_cycles_per_m : array_like
            Spatial frequencies [cycle/m] (any shape).

        Returns
        -------
        numpy.ndarray
            Gd(n), the shape of ``n_cycles_per_m``.
        """
        n = np.asarray(n_cycles_per_m, dtype=float)
        out = np.zeros_like(n)
        inside = (n >= self.n_min_cycles_per_m) & (n <= self.n_max_cycles_per_m)
        out[inside] = self.gd_n0_m3 * (n[inside] / self.n0_cycles_per_m) ** (-self.waviness)
        return out

    def band_variance_m2(self, n_low: np.ndarray, n_high: np.ndarray) -> np.ndarray:
        """Exact integral of Gd over ``[n_low, n_high]`` intersected with the band [m^2].

        Vectorized over ``n_low`` and ``n_high`` (broadcast); empty intervals give 0.

        Parameters
        ----------
        n_low, n_high : array_like
            Interval ends [cycle/m].

        Returns
        -------
        numpy.ndarray
            The variance in each interval [m^2], the broadcast shape.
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

        Returns
        -------
        numpy.ndarray
            rho(n), the shape of ``n_cycles_per_m``.
        """
        return isotropic_coherency(n_cycles_per_m, track_width_m, self.waviness)
