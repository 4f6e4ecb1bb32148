"""The sine road and constant speeds have physical valid ranges (issue 9, item 1).

Amplitude in [0, 1] m, wavelength in [0.01, 1e4] m, a constant speed in [0, 150] m/s (the
driving cycles' bound). Before these, ``regensus sine --amplitude 1e150 --method frequency``
printed 1e304 W. The edges themselves still give finite powers that obey the model's exact
scaling, so the bounds refuse only nonsense, not a computable corner of the space.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from cli_helpers import run
from regensus.errors import InputError, ParameterError, RegensusError
from regensus.excitation.cycle_data import MAX_SPEED_M_PER_S
from regensus.excitation.sine_road import MAX_SINE_AMPLITUDE_M, SINE_WAVELENGTH_RANGE_M, SineRoad
from regensus.excitation.speed import ConstantSpeed, check_speed
from regensus.studies.sine import sine_speed_study
from regensus.studies.specs import DriveSpec

LOW_WAVE, HIGH_WAVE = SINE_WAVELENGTH_RANGE_M


def above(x: float) -> float:
    return math.nextafter(x, math.inf)


def below(x: float) -> float:
    return math.nextafter(x, -math.inf)


def test_the_bounds_are_the_documented_ones():
    assert (MAX_SINE_AMPLITUDE_M, LOW_WAVE, HIGH_WAVE, MAX_SPEED_M_PER_S) == (1.0, 0.01, 1e4, 150.0)


@pytest.mark.parametrize("amplitude, wavelength", [
    (0.0, 1.0), (MAX_SINE_AMPLITUDE_M, 1.0), (0.03, LOW_WAVE), (0.03, HIGH_WAVE)])
def test_the_edges_are_valid_roads(amplitude, wavelength):
    road = SineRoad(amplitude, wavelength)
    z, slope = road.evaluate(np.array([0.0, wavelength / 4]))
    # z = A sin(2 pi s / L): a crest of height A a quarter wave in, slope 2 pi A / L at 0.
    assert z[1] == pytest.approx(amplitude, rel=1e-12)
    assert slope[0] == pytest.approx(2 * math.pi * amplitude / wavelength, rel=1e-12)


@pytest.mark.parametrize("amplitude, wavelength, name, rule", [
    (above(MAX_SINE_AMPLITUDE_M), 1.0, "amplitude_m", r"must lie in \[0, 1\] m"),
    (1e150, 1.0, "amplitude_m", r"must lie in \[0, 1\] m"),
    (-1e-300, 1.0, "amplitude_m", r"must lie in \[0, 1\] m"),
    (0.03, below(LOW_WAVE), "wavelength_m", r"must lie in \[0\.01, 10000\] m"),
    (0.03, above(HIGH_WAVE), "wavelength_m", r"must lie in \[0\.01, 10000\] m"),
    (0.03, 1e-300, "wavelength_m", r"must lie in \[0\.01, 10000\] m"),
])
def test_just_outside_is_refused_in_one_line(amplitude, wavelength, name, rule):
    with pytest.raises(ParameterError, match=rf"^{name} = .*: {rule} \(.*\)$"):
        SineRoad(amplitude, wavelength)


def test_minus_zero_amplitude_and_speed_are_plain_zero():
    assert math.copysign(1.0, SineRoad(-0.0, 1.0).amplitude_m) == 1.0
    assert math.copysign(1.0, ConstantSpeed(-0.0).speed_m_per_s) == 1.0
    assert math.copysign(1.0, check_speed("v", -0.0)) == 1.0


@pytest.mark.parametrize("speed", [below(0.0), above(MAX_SPEED_M_PER_S), 1e300, math.nan])
def test_a_constant_speed_outside_0_to_150_is_refused_everywhere(speed):
    for make in (ConstantSpeed, lambda v: DriveSpec(speed_m_per_s=v),
                 lambda v: sine_speed_study("quarter", (1.0, v), method="frequency")):
        with pytest.raises(InputError, match=r"speed.* = .*: must lie in \[0, 150\] m/s \(a road vehicle"):
            make(speed)
    assert ConstantSpeed(MAX_SPEED_M_PER_S).speed_m_per_s == MAX_SPEED_M_PER_S


def test_the_largest_valid_amplitude_and_speed_give_finite_power_that_scales_as_a_squared():
    # Linear model: the power at amplitude 1 m is 32^2 that at 1/32 m, at the top speed and
    # at both wavelength edges. A power of two scales every rounding exactly, so anything
    # but an exact factor would be an overflow or underflow at the corner of the ranges.
    for wavelength in (LOW_WAVE, 1.0, HIGH_WAVE):
        speeds = (1.0, MAX_SPEED_M_PER_S)
        big = sine_speed_study("full", speeds, MAX_SINE_AMPLITUDE_M, wavelength, "frequency")
        small = sine_speed_study("full", speeds, 1.0 / 32.0, wavelength, "frequency")
        p_big, p_small = big["full"].total_power_w, small["full"].total_power_w
        assert np.all(np.isfinite(p_big)) and np.all(p_big > 0)
        np.testing.assert_array_equal(p_big, p_small * 32.0 ** 2)


@pytest.mark.parametrize("argv, fragment", [
    (["sine", "--amplitude", "1e150", "--method", "frequency", "--model", "quarter"], "amplitude_m = 1e+150"),
    (["sine", "--wavelength", "1e-300", "--method", "frequency", "--model", "quarter"], "wavelength_m = 1e-300"),
    (["sine", "--speeds", "1,1e6", "--method", "frequency", "--model", "quarter"], "speeds_m_per_s[1] = 1000000.0"),
    (["road", "--speed", "1e6", "--model", "quarter"], "speed_m_per_s = 1000000.0"),
])
def test_the_cli_refuses_them_in_one_line_and_prints_no_number(capsys, argv, fragment):
    code, out, err = run(capsys, *argv)
    assert code != 0 and out == ""
    assert err.count("\n") == 1 and err.startswith(f"regensus: error: {fragment}: must lie in ")


def test_the_study_refuses_a_road_beyond_range_as_a_regensus_error():
    with pytest.raises(RegensusError, match=r"^amplitude_m = 1e\+150: must lie in \[0, 1\] m"):
        sine_speed_study("quarter", (10.0,), 1e150, 1.0, "frequency")
