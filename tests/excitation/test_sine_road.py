"""Tests of regensus.excitation.sine_road: the Road interface and the sine road."""

from __future__ import annotations

import math

import numpy as np
import pytest

from regensus.errors import InputError, ParameterError
from regensus.excitation.sine_road import Road, SineRoad

# --------------------------------------------------------------------------------------------
# SineRoad
# --------------------------------------------------------------------------------------------


def test_sine_road_exact_values() -> None:
    road = SineRoad(0.03, 1.0)
    s = np.array([0.0, 0.25, 0.5, 0.75, 10.125])
    z, dz = road.evaluate(s, 0)
    k = 2.0 * math.pi
    np.testing.assert_allclose(z, 0.03 * np.sin(k * s), atol=1e-15)
    np.testing.assert_allclose(dz, 0.03 * k * np.cos(k * s), atol=1e-14)
    assert z[1] == pytest.approx(0.03)
    assert dz[0] == pytest.approx(0.03 * k)
    assert road.n_tracks == 1 and road.length_m == math.inf
    assert isinstance(road, Road)


def test_sine_road_phase_tracks_and_shape() -> None:
    road = SineRoad(0.02, 2.0, phase_rad=math.pi / 2)
    s = np.linspace(0.0, 5.0, 12).reshape(3, 4)
    z0, dz0 = road.evaluate(s, 0)
    z1, dz1 = road.evaluate(s, 1)
    assert z0.shape == (3, 4) and dz0.shape == (3, 4)
    np.testing.assert_array_equal(z0, z1)
    np.testing.assert_array_equal(dz0, dz1)
    np.testing.assert_allclose(z0, 0.02 * np.cos(math.pi * s), atol=1e-15)


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"amplitude_m": -0.01, "wavelength_m": 1.0}, "amplitude_m"),
        ({"amplitude_m": math.nan, "wavelength_m": 1.0}, "amplitude_m"),
        ({"amplitude_m": 0.03, "wavelength_m": 0.0}, "wavelength_m"),
        ({"amplitude_m": 0.03, "wavelength_m": math.inf}, "wavelength_m"),
        ({"amplitude_m": 0.03, "wavelength_m": 1.0, "phase_rad": math.nan}, "phase_rad"),
    ],
)
def test_sine_road_parameter_errors(kwargs: dict, name: str) -> None:
    with pytest.raises(ParameterError, match=name):
        SineRoad(**kwargs)


def test_sine_road_input_errors() -> None:
    road = SineRoad(0.03, 1.0)
    with pytest.raises(InputError, match=r"position_m = -0\.5"):
        road.evaluate(np.array([0.0, -0.5]), 0)
    with pytest.raises(InputError, match="position_m"):
        road.evaluate(np.array([np.nan]), 0)
    with pytest.raises(InputError, match="track = 2"):
        road.evaluate(np.array([0.0]), 2)


