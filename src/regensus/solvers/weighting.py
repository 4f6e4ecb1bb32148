"""ISO 2631-1 frequency weightings of whole-body acceleration, and the Annex C comfort bands.

ISO 2631-1:1997 (Annex A; the same constants in ISO 8041-1:2017) defines each weighting as
a product of analog factors in s = i 2 pi f, with w_k = 2 pi f_k:

    band limiting     Hh = s^2 / (s^2 + sqrt(2) w1 s + w1^2)         (high pass, f1)
                      Hl = w2^2 / (s^2 + sqrt(2) w2 s + w2^2)        (low pass, f2)
    a-v transition    Ht = (1 + s/w3) / (1 + s/(Q4 w4) + s^2/w4^2)   (1/w3 = 0 for f3 = inf)
    upward step       Hs = (s^2 + s w5/Q5 + w5^2) / (s^2 + s w6/Q6 + w6^2)

    W = Hh Hl Ht Hs,  gain K = 1 for the three weightings here.

========  ====  =====  ====  ====  ====  ======  ====  ====  ====  ====================
name      f1    f2     f3    f4    Q4    f5      Q5    f6    Q6    used for
========  ====  =====  ====  ====  ====  ======  ====  ====  ====  ====================
Wk        0.4   100    12.5  12.5  0.63  2.37    0.91  3.35  0.91  vertical (z), comfort
Wd        0.4   100    2     2     0.63  -       -     -     -     horizontal (x, y)
Wf        0.08  0.63   inf   0.25  0.86  0.0625  0.80  0.10  0.80  motion sickness (z)
========  ====  =====  ====  ====  ====  ======  ====  ====  ====  ====================

(frequencies in Hz; "-" means the factor is 1). :func:`discretize` maps each factor to one
second-order section by the bilinear transform, prewarped at that factor's own natural
frequency, for time series (:func:`weighted_signal`); :func:`weighted_rms_from_psd` gives the
weighted RMS from an acceleration PSD. :func:`comfort_band` names ISO 2631-1 Annex C's band
of a weighted RMS acceleration.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import signal

from regensus import checks

__all__ = [
    "FrequencyWeighting",
    "WEIGHTING_NAMES",
    "MIN_SAMPLES_PER_BAND_LIMIT_PERIOD",
    "MAX_SAMPLES_PER_HIGH_PASS_PERIOD",
    "weighting",
    "discretize",
    "weighted_signal",
    "weighted_rms_from_psd",
    "COMFORT_BANDS",
    "comfort_band",
]

_TWO_PI = 2.0 * math.pi

#: The coarsest step :func:`discretize` accepts is 1 / (this * f2): 8 samples per period of
#: the upper band limit (1.25 ms for Wk and Wd). There the discrete magnitude is within 1 %
#: of the analog one up to f2 / 2 and within 2.5 % (Wk, Wd) or 4.5 % (Wf) up to 0.8 f2
#: (80 Hz, the top of ISO 2631-1's range, for Wk and Wd).
MIN_SAMPLES_PER_BAND_LIMIT_PERIOD = 8
#: The finest step is 1 / (this * f1): finer, the high-pass poles sit so close to z = 1 that
#: rounding of the section coefficients moves the response by more than about 1e-5.
MAX_SAMPLES_PER_HIGH_PASS_PERIOD = 1.0e6


@dataclass(frozen=True)
class FrequencyWeighting:
    """A frequency weighting as an analog transfer function, one factor per section.

    Attributes
    ----------
    name : str
        Short name, e.g. ``"Wk"``.
    description : str
        What it weights (axis and purpose).
    sections : tuple of (tuple of float, tuple of float)
        ``(numerator, denominator)`` of each factor Hh, Hl, Ht[, Hs], polynomial coefficients
        in s (s in rad/s), highest power first (:mod:`scipy.signal` convention).
    prewarp_hz : tuple of float
        Frequency at which :func:`discretize` makes each section's digital response exact
        [Hz]: the factor's natural frequency (the geometric mean of f5 and f6 for Hs).
    low_band_limit_hz : float
        f1, the high-pass corner [Hz].
    high_band_limit_hz : float
        f2, the low-pass corner [Hz].
    """

    name: str
    description: str
    sections: tuple
    prewarp_hz: tuple
    low_band_limit_hz: float
    high_band_limit_hz: float

    @property
    def numerator(self) -> np.ndarray:
        """Numerator of W(s), the product of the sections' numerators, highest power first."""
        return _poly_product(num for num, _ in self.sections)

    @property
    def denominator(self) -> np.ndarray:
        """Denominator of W(s), the product of the sections' denominators, highest power first."""
        return _poly_product(den for _, den in self.sections)

    @property
    def slowest_time_constant_s(self) -> float:
        """1 / (smallest decay rate -Re(pole)) [s]; a filter started at rest forgets its start
        after several of these (0.56 s for Wk, 2.8 s for Wf)."""
        rates = [-np.roots(den).real.max() for _, den in self.sections]
        return float(1.0 / min(rates))

    def response(self, frequency_hz) -> np.ndarray:
        """Complex W(i 2 pi f) at each frequency (dimensionless).

        Evaluated factor by factor in pole-zero form, so very high frequencies underflow to 0
        instead of overflowing.

        Parameters
        ----------
        frequency_hz : float or array_like
            Frequencies f >= 0 [Hz], finite.

        Returns
        -------
        ndarray of complex, the shape of `frequency_hz`
        """
        f = _check_frequencies(frequency_hz)
        s = 1j * _TWO_PI * f
        out = np.ones_like(s)
        for num, den in self.sections:
            zeros, poles, gain = signal.tf2zpk(num, den)
            out = out * gain
            for k, pole in enumerate(poles):
                factor = (s - zeros[k]) if k < len(zeros) else 1.0
                out = out * factor / (s - pole)
        return out

    def magnitude(self, frequency_hz) -> np.ndarray:
        """|W(i 2 pi f)| at each frequency (dimensionless).

        Parameters
        ----------
        frequency_hz : float or array_like
            Frequencies f >= 0 [Hz], finite.

        Returns
        -------
        ndarray of float, the shape of `frequency_hz`
        """
        return np.abs(self.response(frequency_hz))


#: name -> (f1, f2, f3, f4, Q4, f5, Q5, f6, Q6, description): ISO 2631-1:1997 Annex A,
#: ISO 8041-1:2017. None: an infinite frequency, the term (or the factor Hs) absent.
_CONSTANTS = {
    "Wk": (0.4, 100.0, 12.5, 12.5, 0.63, 2.37, 0.91, 3.35, 0.91,
           "vertical (z) whole-body acceleration: health, comfort and perception"),
    "Wd": (0.4, 100.0, 2.0, 2.0, 0.63, None, None, None, None,
           "horizontal (x, y) whole-body acceleration: health, comfort and perception"),
    "Wf": (0.08, 0.63, None, 0.25, 0.86, 0.0625, 0.80, 0.10, 0.80,
           "vertical (z) acceleration: motion sickness"),
}

#: The weightings :func:`weighting` builds.
WEIGHTING_NAMES = tuple(_CONSTANTS)


def weighting(name: str) -> FrequencyWeighting:
    """The ISO 2631-1 weighting of that short name (``"Wk"``, ``"Wd"``, ``"Wf"``).

    Parameters
    ----------
    name : str
        Short name, case-insensitive.

    Returns
    -------
    FrequencyWeighting

    Raises
    ------
    InputError
        If the name is not one of :data:`WEIGHTING_NAMES` (the message lists them).
    """
    key = checks.one_of("weighting", name, WEIGHTING_NAMES, case_sensitive=False)
    f1, f2, f3, f4, q4, f5, q5, f6, q6, description = _CONSTANTS[key]
    w1, w2, w4 = _TWO_PI * f1, _TWO_PI * f2, _TWO_PI * f4
    root2 = math.sqrt(2.0)  # Q1 = Q2 = 1/sqrt(2): Butterworth band limits
    sections = [((1.0, 0.0, 0.0), (1.0, root2 * w1, w1 ** 2)),
                ((w2 ** 2,), (1.0, root2 * w2, w2 ** 2))]
    prewarp = [f1, f2]
    # Ht times w4^2 over w4^2, so every denominator is monic.
    ht_num = (w4 ** 2,) if f3 is None else (w4 ** 2 / (_TWO_PI * f3), w4 ** 2)
    sections.append((ht_num, (1.0, w4 / q4, w4 ** 2)))
    prewarp.append(f4)
    if f5 is not None:
        w5, w6 = _TWO_PI * f5, _TWO_PI * f6
        sections.append(((1.0, w5 / q5, w5 ** 2), (1.0, w6 / q6, w6 ** 2)))
        prewarp.append(math.sqrt(f5 * f6))
    return FrequencyWeighting(name=key, description=description, sections=tuple(sections),
                              prewarp_hz=tuple(prewarp), low_band_limit_hz=f1,
                              high_band_limit_hz=f2)


def discretize(weighting: FrequencyWeighting | str, step_s: float) -> np.ndarray:
    """The weighting as a digital filter in second-order sections, for samples `step_s` apart.

    Each analog factor is mapped by the bilinear transform prewarped at its own natural
    frequency f0, ``s = (w0 / tan(w0 h / 2)) (z - 1) / (z + 1)``. The bilinear transform keeps
    every pole stable and folds no high-frequency response onto low frequencies (the matched
    and impulse-invariant transforms alias the 100 Hz low pass); prewarping each factor puts
    each corner of the standard exactly where it belongs, and the remaining error grows as
    (pi f h)^2 away from it. At the coarsest step accepted (8 samples per period of f2) the
    magnitude is within 1 % of the analog one up to f2 / 2, within 2.5 % (Wk, Wd) or 4.5 %
    (Wf) up to 0.8 f2.

    Parameters
    ----------
    weighting : FrequencyWeighting or str
        The weighting, or its short name (see :func:`weighting`).
    step_s : float
        Sample step h [s]: at most 1 / (8 f2) (1.25 ms for Wk and Wd, 0.198 s for Wf) and at
        least 1 / (1e6 f1) (2.5 us for Wk and Wd, 12.5 us for Wf).

    Returns
    -------
    ndarray, shape (n_sections, 6)
        Second-order sections for :func:`scipy.signal.sosfilt` / :func:`scipy.signal.sosfreqz`
        (``fs = 1 / step_s``).

    Raises
    ------
    InputError
        If the step is not a finite number > 0 or lies outside those limits.
    """
    w = _as_weighting(weighting)
    h = _check_step(w, step_s)
    rows = []
    for (num, den), f0 in zip(w.sections, w.prewarp_hz):
        w0 = _TWO_PI * f0
        # bilinear_zpk uses s = 2 fs (z - 1)/(z + 1); this fs makes digital f0 map to w0.
        fs_warped = w0 / (2.0 * math.tan(w0 * h / 2.0))
        zeros, poles, gain = signal.tf2zpk(num, den)
        rows.append(signal.zpk2sos(*signal.bilinear_zpk(zeros, poles, gain, fs_warped)))
    return np.vstack(rows)


def weighted_signal(acceleration, step_s: float, weighting: FrequencyWeighting | str) -> np.ndarray:
    """The frequency-weighted acceleration of a uniformly sampled time series.

    The filter of :func:`discretize` starts at rest: discard the first several
    :attr:`FrequencyWeighting.slowest_time_constant_s` before taking a steady RMS.

    Parameters
    ----------
    acceleration : array_like
        Acceleration samples, time along the first axis (any unit; the output has the same,
        e.g. m/s^2), finite.
    step_s : float
        Sample step [s], within the limits of :func:`discretize`.
    weighting : FrequencyWeighting or str
        The weighting, or its short name.

    Returns
    -------
    ndarray
        The weighted acceleration, same shape and unit as `acceleration`.

    Raises
    ------
    InputError
        If the samples are empty or not finite, or the step is refused by :func:`discretize`.
    """
    sos = discretize(weighting, step_s)
    try:
        a = np.asarray(acceleration, dtype=float)
    except (TypeError, ValueError) as exc:
        raise checks.invalid("acceleration", acceleration,
                             "must be an array of finite numbers") from exc
    if a.ndim == 0 or a.shape[0] == 0 or not np.all(np.isfinite(a)):
        raise checks.invalid("acceleration", acceleration,
                             "must be a non-empty array of finite numbers, time along axis 0")
    return signal.sosfilt(sos, a, axis=0)


def weighted_rms_from_psd(frequency_hz, psd, weighting: FrequencyWeighting | str) -> float:
    """Weighted RMS acceleration from a one-sided acceleration PSD.

    ``a_w = sqrt(integral |W(f)|^2 G(f) df)`` by the trapezoid rule on the given grid, which
    therefore sets the band (nothing outside it counts).

    Parameters
    ----------
    frequency_hz : array_like
        Strictly increasing frequencies >= 0 [Hz], at least 2, finite.
    psd : array_like
        One-sided PSD G(f) of the acceleration at those frequencies [(m/s^2)^2/Hz], finite
        and >= 0.
    weighting : FrequencyWeighting or str
        The weighting, or its short name.

    Returns
    -------
    float
        The weighted RMS acceleration [m/s^2] (the square root of the PSD's unit times Hz).

    Raises
    ------
    InputError
        If the grid or the PSD breaks its rule.
    """
    w = _as_weighting(weighting)
    f = _check_frequencies(frequency_hz)
    if f.ndim != 1 or f.size < 2 or np.any(np.diff(f) <= 0):
        raise checks.invalid("frequency_hz", frequency_hz,
                             "must be a 1-D array of at least 2 strictly increasing frequencies")
    g = np.asarray(psd, dtype=float)
    if g.shape != f.shape or not np.all(np.isfinite(g)) or np.any(g < 0):
        raise checks.invalid("psd", psd, f"must be {f.size} finite numbers >= 0, one per frequency")
    return float(math.sqrt(np.trapezoid(w.magnitude(f) ** 2 * g, f)))


#: ISO 2631-1:1997 Annex C (public transport comfort): (text, lower, upper) [m/s^2] of the
#: overall weighted RMS acceleration. The standard's bands overlap; each is taken as
#: lower <= a_w < upper.
COMFORT_BANDS = (
    ("not uncomfortable", 0.0, 0.315),
    ("a little uncomfortable", 0.315, 0.63),
    ("fairly uncomfortable", 0.5, 1.0),
    ("uncomfortable", 0.8, 1.6),
    ("very uncomfortable", 1.25, 2.5),
    ("extremely uncomfortable", 2.0, math.inf),
)


def comfort_band(weighted_rms_m_per_s2: float) -> str:
    """ISO 2631-1 Annex C's likely reaction to a weighted RMS acceleration.

    Each band of :data:`COMFORT_BANDS` holds lower <= a_w < upper. Where two bands overlap
    (0.5-0.63, 0.8-1.0, 1.25-1.6 and 2.0-2.5 m/s^2) both are reported, lower first, as
    ``"fairly uncomfortable to uncomfortable"``: the standard gives both for such a value.

    Parameters
    ----------
    weighted_rms_m_per_s2 : float
        Overall frequency-weighted RMS acceleration a_w [m/s^2], finite and >= 0.

    Returns
    -------
    str
        The band's text, or ``"<lower band> to <upper band>"`` in an overlap.

    Raises
    ------
    InputError
        If the value is not a finite number >= 0.
    """
    a = checks.non_negative("weighted_rms_m_per_s2", weighted_rms_m_per_s2, unit="m/s^2")
    texts = [text for text, low, high in COMFORT_BANDS if low <= a < high]
    return " to ".join(texts)


def _as_weighting(value) -> FrequencyWeighting:
    return value if isinstance(value, FrequencyWeighting) else weighting(value)


def _check_step(w: FrequencyWeighting, step_s) -> float:
    h = checks.positive("step_s", step_s, unit="s")
    coarsest = 1.0 / (MIN_SAMPLES_PER_BAND_LIMIT_PERIOD * w.high_band_limit_hz)
    finest = 1.0 / (MAX_SAMPLES_PER_HIGH_PASS_PERIOD * w.low_band_limit_hz)
    if h > coarsest * (1.0 + 1e-12):  # 1e-12: 0.00125 typed for 1/800 passes
        raise checks.invalid("step_s", h, f"must be <= {coarsest:.6g} s for {w.name} "
                             f"({MIN_SAMPLES_PER_BAND_LIMIT_PERIOD} samples per period of its "
                             f"{w.high_band_limit_hz:g} Hz band limit)")
    if h < finest:
        raise checks.invalid("step_s", h, f"must be >= {finest:.6g} s for {w.name} (at most "
                             f"1e6 samples per period of its {w.low_band_limit_hz:g} Hz high pass)")
    return h


def _check_frequencies(frequency_hz) -> np.ndarray:
    try:
        f = np.asarray(frequency_hz, dtype=float)
    except (TypeError, ValueError) as exc:
        raise checks.invalid("frequency_hz", frequency_hz,
                             "must be finite frequencies >= 0 Hz") from exc
    if f.size == 0 or not np.all(np.isfinite(f)) or np.any(f < 0):
        raise checks.invalid("frequency_hz", frequency_hz, "must be finite frequencies >= 0 Hz")
    return f


def _poly_product(polys) -> np.ndarray:
    out = np.array([1.0])
    for p in polys:
        out = np.polymul(out, np.asarray(p, dtype=float))
    return out
