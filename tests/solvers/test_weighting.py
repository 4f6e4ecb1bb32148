"""Tests of regensus.solvers.weighting: ISO 2631-1 frequency weightings and comfort bands.

References: ISO 2631-1:1997, Table 3 (|Wk| at the one-third-octave band centres, printed to
three decimals) and Annex C (comfort bands); ISO 8041-1:2017 (the weightings' constants,
and the value of Wd at its reference frequency 100 rad/s, 0.1261). Everything else is
checked against independent code here: the analog magnitude integrated by adaptive
quadrature, steady sines and random series filtered by the digital filter.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import signal
from scipy.integrate import quad

from regensus.errors import InputError
from regensus.solvers.weighting import (
    COMFORT_BANDS, WEIGHTING_NAMES, comfort_band, discretize, weighted_rms_from_psd,
    weighted_signal, weighting,
)

#: ISO 2631-1:1997 Table 3: |Wk| x 1000 at the nominal one-third-octave centres [Hz].
ISO_WK_TABLE = {
    0.5: 418, 0.63: 459, 0.8: 477, 1.0: 482, 1.25: 484, 1.6: 494, 2.0: 531, 2.5: 631,
    3.15: 804, 4.0: 967, 5.0: 1039, 6.3: 1054, 8.0: 1036, 10.0: 988, 12.5: 902, 16.0: 768,
    20.0: 636, 25.0: 513, 31.5: 405, 40.0: 314, 50.0: 246, 63.0: 186, 80.0: 132,
}


# ------------------------------------------------------------------------ analog weightings


def test_wk_matches_the_iso_2631_1_table():
    """Within one unit of the table's last printed digit (1e-3).

    The table is not a strict rounding of the formula: at 1.25 Hz and 16 Hz the formula
    gives 0.48455 and 0.76870, 0.7e-3 from the printed 0.484 and 0.768.
    """
    f = np.array(list(ISO_WK_TABLE))
    expected = np.array(list(ISO_WK_TABLE.values())) / 1000.0
    np.testing.assert_allclose(weighting("Wk").magnitude(f), expected, rtol=0, atol=1.0e-3)


def test_wd_at_its_iso_8041_reference_frequency():
    assert weighting("Wd").magnitude(100.0 / (2 * math.pi)) == pytest.approx(0.1261, abs=5e-5)


def test_wf_peaks_near_one_in_the_motion_sickness_band():
    """ISO 2631-1 weights motion sickness in 0.1-0.5 Hz; Wf peaks there at about 1."""
    w = weighting("Wf")
    f = np.geomspace(0.01, 10.0, 3001)
    m = w.magnitude(f)
    assert 0.125 < f[np.argmax(m)] < 0.25
    assert m.max() == pytest.approx(1.0, abs=0.02)
    assert w.magnitude(1.0) < 0.03  # well below at the body modes a car has


@pytest.mark.parametrize("name, low_slope, high_slope", [("Wk", 2, -3), ("Wd", 2, -3), ("Wf", 2, -4)])
def test_band_limits_send_the_weighting_to_zero_at_both_ends(name, low_slope, high_slope):
    """|W| = 0 at 0 Hz, rises as f^2 far below f1 and falls as f^-3 (Wf: f^-4) far above f2."""
    w = weighting(name)
    assert w.magnitude(0.0) == 0.0
    lo = w.low_band_limit_hz * 1e-4
    hi = w.high_band_limit_hz * 1e4
    assert w.magnitude(lo) < 1e-7 and w.magnitude(hi) < 1e-10
    assert math.log2(w.magnitude(2 * lo) / w.magnitude(lo)) == pytest.approx(low_slope, abs=1e-3)
    assert math.log2(w.magnitude(2 * hi) / w.magnitude(hi)) == pytest.approx(high_slope, abs=1e-3)
    assert w.magnitude(1e300) == 0.0  # underflows, never NaN


@pytest.mark.parametrize("name", WEIGHTING_NAMES)
def test_polynomial_form_is_the_product_of_the_sections(name):
    w = weighting(name)
    f = np.geomspace(0.01, 200.0, 50)
    s = 2j * math.pi * f
    np.testing.assert_allclose(np.polyval(w.numerator, s) / np.polyval(w.denominator, s),
                               w.response(f), rtol=1e-9)
    # Every pole in the left half plane: the filter started at rest forgets its start.
    assert np.all(np.roots(w.denominator).real < 0)


def test_unknown_or_misspelled_names():
    assert weighting("wk").name == "Wk"
    with pytest.raises(InputError, match=r"^weighting = 'Wz': must be one of Wk, Wd, Wf"):
        weighting("Wz")
    with pytest.raises(InputError, match="frequency_hz"):
        weighting("Wk").magnitude([-1.0, 2.0])
    with pytest.raises(InputError, match="frequency_hz"):
        weighting("Wk").response(float("nan"))


# ------------------------------------------------------------------------- digital filters


def _digital_over_analog(name, step_s, f):
    w = weighting(name)
    _, h = signal.sosfreqz(discretize(w, step_s), worN=f, fs=1.0 / step_s)
    return np.abs(h) / w.magnitude(f)


@pytest.mark.parametrize("name, err_half, err_08", [("Wk", 0.01, 0.025), ("Wd", 0.01, 0.025),
                                                    ("Wf", 0.01, 0.045)])
def test_digital_magnitude_at_the_coarsest_step(name, err_half, err_08):
    """At 8 samples per period of f2: within 1 % up to f2/2 (1/8 of Nyquist), and within
    2.5 % (Wf 4.5 %) up to 0.8 f2 (1/5 of Nyquist; 80 Hz for Wk and Wd)."""
    f2 = weighting(name).high_band_limit_hz
    step = 1.0 / (8 * f2)
    f = np.geomspace(f2 * 1e-4, 0.8 * f2, 800)
    ratio = _digital_over_analog(name, step, f)
    assert np.max(np.abs(ratio[f <= f2 / 2] - 1)) < err_half
    assert np.max(np.abs(ratio - 1)) < err_08


def test_digital_wk_converges_as_the_step_squared():
    """The bilinear transform's error at 80 Hz falls as h^2: 1.4 % at 1 ms, 0.014 % at 0.1 ms."""
    f = np.geomspace(0.1, 80.0, 400)
    err_1ms = np.max(np.abs(_digital_over_analog("Wk", 1e-3, f) - 1))
    err_01ms = np.max(np.abs(_digital_over_analog("Wk", 1e-4, f) - 1))
    assert err_1ms < 0.015
    assert err_01ms == pytest.approx(err_1ms / 100, rel=0.1)


def test_steps_outside_the_limits_are_refused_with_the_limit():
    with pytest.raises(InputError, match=r"^step_s = 0\.002: must be <= 0\.00125 s for Wk"):
        discretize("Wk", 0.002)
    with pytest.raises(InputError, match=r"^step_s = 1e-07: must be >= 2\.5e-06 s for Wk"):
        discretize("Wk", 1e-7)
    with pytest.raises(InputError, match=r"^step_s = 0\.0: must be a finite number > 0"):
        discretize("Wk", 0.0)
    assert discretize("Wk", 0.00125).shape == (4, 6)  # the limit itself, typed in decimal
    assert discretize("Wf", 0.1).shape == (4, 6)  # Wf's limit is its own: 0.198 s


@pytest.mark.parametrize("f_hz", [0.5, 1.0, 4.0, 6.3, 16.0, 50.0])
def test_a_steady_sine_is_scaled_by_the_weighting(f_hz):
    """RMS out / RMS in = |Wk(f)| once the start has died away (10 s >> 0.56 s)."""
    step = 5e-4
    t = np.arange(int(round(30.0 / step))) * step
    a = 0.7 * np.sin(2 * math.pi * f_hz * t)
    y = weighted_signal(a, step, "Wk")
    steady = t >= 10.0  # 20 s: a whole number of periods of every f here
    ratio = np.sqrt(np.mean(y[steady] ** 2)) / (0.7 / math.sqrt(2))
    assert ratio == pytest.approx(float(weighting("Wk").magnitude(f_hz)), rel=4e-3)


def test_columns_are_filtered_independently():
    rng = np.random.default_rng(3)
    a = rng.standard_normal((2000, 3))
    y = weighted_signal(a, 1e-3, "Wk")
    np.testing.assert_allclose(y[:, 1], weighted_signal(a[:, 1], 1e-3, "Wk"), rtol=1e-12)
    with pytest.raises(InputError, match="^acceleration = "):
        weighted_signal([0.0, float("nan")], 1e-3, "Wk")
    with pytest.raises(InputError, match="^acceleration = "):
        weighted_signal([], 1e-3, "Wk")


# ------------------------------------------------------------------- weighted RMS from PSD


@pytest.mark.parametrize("name, top_hz", [("Wk", 400.0), ("Wd", 400.0), ("Wf", 5.0)])
def test_white_psd_gives_the_integral_of_w_squared(name, top_hz):
    w = weighting(name)
    g0 = 0.02  # (m/s^2)^2/Hz
    breaks = [w.low_band_limit_hz, *w.prewarp_hz, w.high_band_limit_hz]
    integral, _ = quad(lambda x: float(w.magnitude(x)) ** 2, 0.0, top_hz, points=breaks,
                       limit=400, epsabs=0, epsrel=1e-10)
    f = np.linspace(0.0, top_hz, 200_001)
    rms = weighted_rms_from_psd(f, np.full_like(f, g0), w)
    assert rms == pytest.approx(math.sqrt(g0 * integral), rel=1e-6)


def test_parseval_random_series_and_psd_agree():
    """White noise of variance s^2 sampled at fs has the one-sided PSD 2 s^2 / fs on
    [0, fs/2]. Its weighted RMS from the series and from the PSD agree within 4 standard
    errors of the series estimate (for a Gaussian process var(mean square) = integral G_w^2
    df / T), plus 0.3 % for the digital filter's departure from the analog one near Nyquist
    (-0.2 % at 1 ms)."""
    step, sigma = 1e-3, 1.5
    fs = 1.0 / step
    w = weighting("Wk")
    rng = np.random.default_rng(20261216)
    a = sigma * rng.standard_normal(2 ** 20)
    y = weighted_signal(a, step, w)[int(10.0 / step):]  # drop the start (18 time constants)
    rms_series = float(np.sqrt(np.mean(y ** 2)))
    f = np.linspace(0.0, fs / 2, 100_001)
    g = np.full_like(f, 2 * sigma ** 2 / fs)
    rms_psd = weighted_rms_from_psd(f, g, w)
    gw = w.magnitude(f) ** 2 * g
    duration = y.size * step
    rel_se = 0.5 * math.sqrt(np.trapezoid(gw ** 2, f) / duration) / np.trapezoid(gw, f)
    assert rel_se < 0.004  # so a 2 % error would fail the test
    assert rms_series == pytest.approx(rms_psd, rel=4 * rel_se + 3e-3)


def test_psd_inputs_are_checked():
    f = np.linspace(0.0, 10.0, 11)
    with pytest.raises(InputError, match="^frequency_hz = .*strictly increasing"):
        weighted_rms_from_psd(f[::-1], np.ones(11), "Wk")
    with pytest.raises(InputError, match="^psd = .*>= 0"):
        weighted_rms_from_psd(f, -np.ones(11), "Wk")
    with pytest.raises(InputError, match="^psd = .*one per frequency"):
        weighted_rms_from_psd(f, np.ones(10), "Wk")


# ---------------------------------------------------------------------------- comfort bands


@pytest.mark.parametrize("value, text", [
    (0.0, "not uncomfortable"),
    (0.3149, "not uncomfortable"),
    (0.315, "a little uncomfortable"),
    (0.4999, "a little uncomfortable"),
    (0.5, "a little uncomfortable to fairly uncomfortable"),
    (0.63, "fairly uncomfortable"),
    (0.8, "fairly uncomfortable to uncomfortable"),
    (1.0, "uncomfortable"),
    (1.25, "uncomfortable to very uncomfortable"),
    (1.6, "very uncomfortable"),
    (2.0, "very uncomfortable to extremely uncomfortable"),
    (2.5, "extremely uncomfortable"),
    (1e6, "extremely uncomfortable"),
])
def test_comfort_band_at_the_edges(value, text):
    assert comfort_band(value) == text


def test_every_value_has_one_or_two_neighbouring_bands():
    names = [band[0] for band in COMFORT_BANDS]
    for a in np.linspace(0.0, 3.0, 3001):
        parts = comfort_band(a).split(" to ")
        assert 1 <= len(parts) <= 2
        index = [names.index(p) for p in parts]
        assert index == list(range(index[0], index[0] + len(parts)))  # adjacent, lower first


@pytest.mark.parametrize("bad", [float("nan"), -0.1, float("inf"), "0.5", True])
def test_comfort_band_refuses_what_is_not_a_weighted_rms(bad):
    with pytest.raises(InputError, match=r"^weighted_rms_m_per_s2 = .*: must be a (finite )?number"):
        comfort_band(bad)
