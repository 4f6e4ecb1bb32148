"""Tests of regensus.excitation.iso8608: class values, the class letter, spectra and coherency."""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.integrate
import scipy.special

from regensus.errors import ParameterError
from regensus.excitation.iso8608 import ROAD_CLASSES, RoadSpectrum, class_power_factor, isotropic_coherency

TRACK_WIDTH_M = 1.4  # l_l + l_r of the full model


@pytest.fixture(scope="module")
def class_c() -> RoadSpectrum:
    return RoadSpectrum.from_class("C")


# --------------------------------------------------------------------------------------------
# RoadSpectrum
# --------------------------------------------------------------------------------------------


def test_class_values_are_geometric_means() -> None:
    expected = {"A": 16, "B": 64, "C": 256, "D": 1024, "E": 4096, "F": 16384, "G": 65536,
                "H": 262144}
    assert list(ROAD_CLASSES) == list(expected)
    for letter, value in expected.items():
        assert ROAD_CLASSES[letter] == pytest.approx(value * 1e-6, rel=1e-15)
        assert RoadSpectrum.from_class(letter).gd_n0_m3 == ROAD_CLASSES[letter]
    assert RoadSpectrum.from_class(" c ").gd_n0_m3 == 256e-6
    assert class_power_factor("C") == pytest.approx(16.0)
    assert class_power_factor("e", reference="c") == pytest.approx(16.0)


def test_from_class_band_and_scaled_to() -> None:
    spec = RoadSpectrum.from_class("A", n_min_cycles_per_m=0.02, n_max_cycles_per_m=5.0)
    assert (spec.n_min_cycles_per_m, spec.n_max_cycles_per_m) == (0.02, 5.0)
    scaled = spec.scaled_to("E")
    assert scaled.gd_n0_m3 == 4096e-6
    assert scaled.n_min_cycles_per_m == 0.02 and scaled.n_max_cycles_per_m == 5.0
    assert scaled.variance_m2() == pytest.approx(256.0 * spec.variance_m2(), rel=1e-12)


def test_psd_values_and_band(class_c: RoadSpectrum) -> None:
    n = np.array([0.005, 0.011, 0.1, 0.2, 1.0, 2.83, 3.0, -0.1, 0.0])
    g = class_c.psd(n)
    expected = np.array([0.0, 256e-6 * (0.11) ** -2, 256e-6, 64e-6, 2.56e-6,
                         256e-6 * 28.3**-2, 0.0, 0.0, 0.0])
    np.testing.assert_allclose(g, expected, rtol=1e-12)
    assert class_c.psd(np.ones((2, 3)) * 0.1).shape == (2, 3)


@pytest.mark.parametrize("waviness", [2.0, 1.0, 1.0 + 1e-9, 2.5, 0.7])
def test_variance_is_exact_band_integral(waviness: float) -> None:
    spec = RoadSpectrum(1e-4, waviness=waviness)
    # quad on log n: the integrand n^-w spans decades.
    ref, _ = scipy.integrate.quad(
        lambda u: float(spec.psd(np.exp(u))) * np.exp(u),
        math.log(spec.n_min_cycles_per_m), math.log(spec.n_max_cycles_per_m),
        epsabs=0.0, epsrel=1e-12,
    )
    assert spec.variance_m2() == pytest.approx(ref, rel=1e-10)
    assert spec.rms_m() == pytest.approx(math.sqrt(ref), rel=1e-10)


def test_variance_closed_form_w2(class_c: RoadSpectrum) -> None:
    closed = 256e-6 * 0.1**2 * (1.0 / 0.011 - 1.0 / 2.83)
    assert class_c.variance_m2() == pytest.approx(closed, rel=1e-13)
    # Sub-band integrals add up; intervals outside the band give zero.
    edges = np.geomspace(0.005, 4.0, 40)
    parts = class_c.band_variance_m2(edges[:-1], edges[1:])
    assert parts.sum() == pytest.approx(closed, rel=1e-12)
    assert parts[0] == 0.0 and parts[-1] == 0.0


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"gd_n0_m3": 0.0}, "gd_n0_m3"),
        ({"gd_n0_m3": -1e-6}, "gd_n0_m3"),
        ({"gd_n0_m3": math.nan}, "gd_n0_m3"),
        ({"gd_n0_m3": math.inf}, "gd_n0_m3"),
        ({"gd_n0_m3": 1e-6, "n0_cycles_per_m": 0.0}, "n0_cycles_per_m"),
        ({"gd_n0_m3": 1e-6, "waviness": math.nan}, "waviness"),
        ({"gd_n0_m3": 1e-6, "waviness": -2.0}, "waviness"),
        ({"gd_n0_m3": 1e-6, "n_min_cycles_per_m": 0.0}, "n_min_cycles_per_m"),
        ({"gd_n0_m3": 1e-6, "n_min_cycles_per_m": -0.01}, "n_min_cycles_per_m"),
        ({"gd_n0_m3": 1e-6, "n_min_cycles_per_m": 3.0}, "n_min_cycles_per_m"),
        ({"gd_n0_m3": 1e-6, "n_min_cycles_per_m": 2.83}, "n_max_cycles_per_m"),
        ({"gd_n0_m3": 1e-6, "n_max_cycles_per_m": math.inf}, "n_max_cycles_per_m"),
        ({"gd_n0_m3": "big"}, "gd_n0_m3"),
    ],
)
def test_spectrum_errors(kwargs: dict, name: str) -> None:
    with pytest.raises(ParameterError, match=name) as info:
        RoadSpectrum(**kwargs)
    assert "\n" not in str(info.value)


def test_unknown_class_lists_valid_letters() -> None:
    with pytest.raises(ParameterError, match=r"road class = 'Z'.*A, B, C, D, E, F, G, H"):
        RoadSpectrum.from_class("Z")
    with pytest.raises(ParameterError, match="road class"):
        RoadSpectrum.from_class(3)  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match="road class = 'AB'"):
        class_power_factor("AB")
    with pytest.raises(ParameterError, match="n0_cycles_per_m"):
        RoadSpectrum.from_class("A", n0_cycles_per_m=1.0)
    with pytest.raises(ParameterError, match="n0_cycles_per_m"):
        RoadSpectrum(1e-6, n0_cycles_per_m=1.0).scaled_to("B")


# --------------------------------------------------------------------------------------------
# Coherence
# --------------------------------------------------------------------------------------------


def test_coherence_isotropic_w2(class_c: RoadSpectrum) -> None:
    n = np.array([0.0, 1e-8, 0.01, 0.1, 0.5, 2.0, 200.0])
    rho = class_c.coherence(n, TRACK_WIDTH_M)
    x = 2.0 * math.pi * n * TRACK_WIDTH_M
    expected = np.ones_like(x)
    expected[1:] = x[1:] * scipy.special.k1(x[1:])
    np.testing.assert_allclose(rho, expected, rtol=1e-14, atol=0.0)
    assert rho[0] == 1.0 and rho[1] == pytest.approx(1.0, abs=1e-6)
    assert np.all(np.diff(rho) < 0.0)
    assert rho[-1] == 0.0
    np.testing.assert_array_equal(class_c.coherence(n, 0.0), np.ones_like(n))


def test_coherence_general_waviness() -> None:
    n = np.linspace(0.0, 1.0, 11)
    x = 2.0 * math.pi * n * TRACK_WIDTH_M
    # w = 1: the isotropic model gives exp(-x).
    np.testing.assert_allclose(isotropic_coherency(n, TRACK_WIDTH_M, 1.0), np.exp(-x),
                               rtol=1e-12)
    # The general Bessel formula is continuous in w at w = 2.
    near = isotropic_coherency(n, TRACK_WIDTH_M, 2.0 + 1e-9)
    np.testing.assert_allclose(near, isotropic_coherency(n, TRACK_WIDTH_M, 2.0), rtol=1e-7)
    with pytest.raises(ParameterError, match="track_width_m"):
        isotropic_coherency(n, -1.0)


