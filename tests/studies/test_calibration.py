"""Physics of :func:`regensus.studies.calibration.calibrate_peak` over a parameter's range.

The main power peak is neither monotonic nor continuous in a parameter (it jumps between the
body and wheel-hop modes), so these tests sample each parameter densely, take the peak each
value really gives as a target, and check the calibration finds that value among its
solutions, that every solution really puts the peak there (recomputed on a fine grid), that
a target lying in a jump is refused and not "solved", and that a parameter that does not
move the peak is named as such.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from regensus.errors import InputError
from regensus.model.assembly import build_model
from regensus.parameters import ParameterSet
from regensus.parameters.ranges import VALID_RANGES, valid_range
from regensus.solvers.frequency import frequency_grid, power_transmissibility
from regensus.studies.calibration import JUMP_WIDTH, RESOLUTION_HZ, calibrate_peak, main_peak_hz

BASE = ParameterSet()


def with_value(parameter: str, value: float) -> ParameterSet:
    section, key = parameter.split(".")
    return BASE.updated({section: {key: float(value)}})


def fine_peak_hz(model_name: str, parameters: ParameterSet) -> float:
    """The main peak on a 1 mHz grid, independent of the calibration's own search."""
    model = build_model(model_name, parameters)
    return power_transmissibility(model, frequency_grid(0.0, 25.0, 25001)).main_peak.frequency_hz


@pytest.mark.parametrize("target,parameter,model_name", [
    (8.6, "harvester.flywheel_inertia_kg_m2", "quarter"),
    (10.0, "vehicle.suspension_stiffness_n_per_m", "quarter"),
    (8.4, "vehicle.tyre_stiffness_n_per_m", "full"),
])
def test_calibrated_value_puts_the_peak_at_the_target(target, parameter, model_name):
    result = calibrate_peak(target, model_name, parameter)
    assert result.value in result.solutions
    for value in result.solutions:
        assert fine_peak_hz(model_name, with_value(parameter, value)) == pytest.approx(target, abs=1e-3)
    assert fine_peak_hz(model_name, result.parameters) == pytest.approx(target, abs=1e-3)


def test_the_issue_target_is_reached_near_the_stiffness_the_user_tried():
    # 160000 N/m gives 9.40 Hz: 9.5 Hz lies a little stiffer.
    assert fine_peak_hz("quarter", with_value("vehicle.tyre_stiffness_n_per_m", 160000.0)) == \
        pytest.approx(9.40, abs=0.01)
    result = calibrate_peak(9.5, parameter="vehicle.tyre_stiffness_n_per_m")
    assert 160000.0 < result.value < 170000.0
    assert result.solutions == (result.value,)
    assert fine_peak_hz("quarter", result.parameters) == pytest.approx(9.5, abs=1e-3)


# Values inside [value / 100, value * 100] on each side of the peak's jumps and turns.
DENSE = [
    ("vehicle.tyre_stiffness_n_per_m", [2.0e3, 2.0e4, 2.0e6]),  # the three stretches of jumps
    ("vehicle.suspension_stiffness_n_per_m", [5.0e2, 6.0e4, 2.0e5]),
    ("vehicle.body_mass_kg", [20.0, 60.0, 5.0e4]),  # falling, at the turn, rising
]


@pytest.mark.parametrize("parameter,value", [(p, v) for p, values in DENSE for v in values])
def test_every_reachable_target_is_found(parameter, value):
    target = main_peak_hz("quarter", with_value(parameter, value))
    result = calibrate_peak(target, parameter=parameter)
    # The value that produced the target is among the solutions (all of them are listed).
    assert any(abs(math.log(s / value)) < 0.02 for s in result.solutions), (target, result.solutions)
    for s in result.solutions:
        assert main_peak_hz("quarter", with_value(parameter, s)) == pytest.approx(target, abs=1e-3)
    chosen = abs(math.log(result.value / result.initial_value))
    assert all(chosen <= abs(math.log(s / result.initial_value)) for s in result.solutions)


def test_several_solutions_the_nearest_is_chosen_and_the_others_listed():
    # The main peak falls with the body mass down to 8.42 Hz, then rises again.
    result = calibrate_peak(8.5, parameter="vehicle.body_mass_kg")
    assert len(result.solutions) == 2
    low, high = result.solutions
    assert low < high
    assert result.value == high  # nearer the 1200 kg initial value on the log scale
    assert result.other_solutions == (low,)
    for s in result.solutions:
        assert fine_peak_hz("quarter", with_value("vehicle.body_mass_kg", s)) == pytest.approx(8.5, abs=1e-3)


def test_a_sign_change_across_a_jump_is_not_a_solution():
    # With the tyre stiffness the main peak jumps from about 1.03 to 4.98 Hz: 3 Hz is never
    # the main peak although the peak lies below 3 Hz on one side and above it on the other.
    with pytest.raises(InputError, match=r"^target_peak_hz = 3.0: must be a peak .*never at the target.*jumps "
                                         r"between modes"):
        calibrate_peak(3.0, parameter="vehicle.tyre_stiffness_n_per_m")


def test_the_reported_jumps_are_real():
    result = calibrate_peak(9.5, parameter="vehicle.tyre_stiffness_n_per_m")
    assert result.jumps
    for jump in result.jumps:
        # The jump lies within JUMP_WIDTH (on the log scale) above the value reported.
        below = main_peak_hz("quarter", with_value("vehicle.tyre_stiffness_n_per_m", jump.value))
        above = main_peak_hz("quarter", with_value("vehicle.tyre_stiffness_n_per_m",
                                                   jump.value * math.exp(2 * JUMP_WIDTH)))
        assert abs(above - below) > RESOLUTION_HZ
        assert below == pytest.approx(jump.below_hz, abs=1e-2)
        assert above == pytest.approx(jump.above_hz, abs=1e-2)


@pytest.mark.parametrize("target", [8.6, 9.0])
def test_a_parameter_that_does_not_move_the_peak_is_named(target):
    # The quarter model has no wheelbase: it cannot move its peak, whatever the target.
    with pytest.raises(InputError, match=r"^parameter = 'vehicle.wheelbase_m': must be a parameter "
                                         r"that moves the peak; it does not move the quarter "
                                         r"model's main peak"):
        calibrate_peak(target, parameter="vehicle.wheelbase_m")


def test_an_unreachable_target_reports_the_real_range():
    with pytest.raises(InputError) as caught:
        calibrate_peak(20.0, parameter="vehicle.body_mass_kg")
    text = str(caught.value)
    assert "only between" in text
    reached = [main_peak_hz("quarter", with_value("vehicle.body_mass_kg", m))
               for m in np.geomspace(12.0, 1.2e5, 41)]
    low, high = (float(x) for x in text.split("only between ")[1].split(" Hz")[0].split(" and "))
    assert low == pytest.approx(min(reached), abs=0.02)
    assert high == pytest.approx(max(reached), abs=0.02)


@pytest.mark.parametrize("kwargs,match", [
    (dict(span=1.0), r"^span = 1.0: must be a finite number > 1"),
    (dict(samples=2), r"^samples = 2: "),
])
def test_search_settings_are_checked(kwargs, match):
    with pytest.raises(InputError, match=match):
        calibrate_peak(8.6, **kwargs)


@settings(max_examples=6, deadline=None)
@given(position=st.floats(min_value=-0.98, max_value=0.98),
       parameter=st.sampled_from(["vehicle.suspension_stiffness_n_per_m", "harvester.gear_ratio"]))
def test_property_the_peak_a_value_gives_is_solved_back_to_that_value(position, parameter):
    # Any value inside the searched range (position -1..1 spans value / 100 .. value * 100).
    value = BASE.get(parameter) * 100.0 ** position
    target = main_peak_hz("quarter", with_value(parameter, value))
    assume(0.0 < target < 24.5)
    result = calibrate_peak(target, parameter=parameter)
    assert any(abs(math.log(s / value)) < 0.02 for s in result.solutions), (value, result.solutions)
    assert fine_peak_hz("quarter", result.parameters) == pytest.approx(target, abs=1e-3)


# --- the search stays inside each parameter's valid range (parameters/ranges.py) ------------

def recording_peaks(monkeypatch):
    """Every parameter set the calibration evaluates, recorded."""
    import regensus.studies.calibration as calibration

    seen = []

    def peak(model_name, parameters, *args, **kwargs):
        seen.append(parameters)
        return main_peak_hz(model_name, parameters, *args, **kwargs)

    monkeypatch.setattr(calibration, "main_peak_hz", peak)
    return seen


@pytest.mark.parametrize("parameter, start, target", [
    ("harvester.gear_ratio", 5000.0, 7.0),  # value x 100 = 5e5, above the 1e4 bound
    ("vehicle.wheel_mass_kg", 9000.0, 1.0),  # 9e5 kg, above 1e4 kg
    ("harvester.efficiency_top_plate", 0.5, 8.6),  # value / 100 below 0.01, x 100 above 1
])
def test_the_search_never_leaves_the_valid_range(monkeypatch, parameter, start, target):
    limits = valid_range(parameter)
    seen = recording_peaks(monkeypatch)
    params = with_value(parameter, start)
    try:
        result = calibrate_peak(target, parameter=parameter, parameters=params)
    except InputError as error:
        result = None
        assert "must be" in str(error)
    tried = [p.get(parameter) for p in seen]
    assert tried and all(limits.low <= v <= limits.high for v in tried)
    # Both ends of the clipped bracket are tried, exactly (not a rounding beyond them).
    assert min(tried) == max(limits.low, start / 100) and max(tried) == min(limits.high, start * 100)
    if result is not None:
        assert all(limits.low <= v <= limits.high for v in result.solutions)


def test_a_target_reachable_only_outside_the_valid_range_is_refused_saying_so(monkeypatch):
    # The quarter model's main peak falls with the wheel mass: 0.564 Hz at the 1e4 kg bound.
    # With the bound moved to 1e6 kg the calibration reaches 0.45 Hz near 1.5e4 kg, so the
    # target exists, but only outside the valid range; with the real range it is refused.
    key, start, target = "vehicle.wheel_mass_kg", 9000.0, 0.45
    limits = valid_range(key)
    monkeypatch.setitem(VALID_RANGES, key, dataclasses.replace(limits, high=1e6))
    beyond = calibrate_peak(target, parameter=key, parameters=with_value(key, start))
    assert beyond.value > limits.high
    monkeypatch.setitem(VALID_RANGES, key, limits)
    with pytest.raises(InputError) as caught:
        calibrate_peak(target, parameter=key, parameters=with_value(key, start))
    text = str(caught.value)
    assert text.startswith("target_peak_hz = 0.45: must be a peak vehicle.wheel_mass_kg can reach; "
                           "in [90, 1e+04] kg")
    assert ("at 1e+04 kg, the end of the valid range (a rig's wheel to a truck axle), the peak "
            "(0.5641 Hz) still moves towards the target: a value above it might reach the target "
            "but is outside the parameter's valid range") in text


def test_a_target_beyond_the_bracket_but_inside_the_range_says_how_to_reach_it():
    # From a flywheel of 50 kg m^2 the bracket 0.5 to 100 misses the paper's 6.8e-3 (8.6 Hz).
    with pytest.raises(InputError, match=r"at 0.5 kg m\^2, the end of the search \(the value / 100\).*"
                                         r"start from another value with --set "
                                         r"harvester.flywheel_inertia_kg_m2=VALUE$"):
        calibrate_peak(8.6, parameters=with_value("harvester.flywheel_inertia_kg_m2", 50.0))


@pytest.mark.parametrize("parameter, value, shown", [
    ("vehicle.tyre_damping_n_s_per_m", 0.0, "0.0"),
    ("harvester.loss_damping_n_s_per_m", "eq3", "'eq3'"),
    ("vehicle.cog_to_front_axle_m", None,
     "not set: the COG distance defaults to half the wheelbase, 1.6 m"),
])
def test_a_start_value_a_log_scale_cannot_hold_is_refused_in_one_line(parameter, value, shown):
    section, key = parameter.split(".")
    params = BASE.updated({section: {key: value}}) if value is not None else BASE
    with pytest.raises(InputError, match=rf"^parameter = '{parameter}': must have a number > 0 as its "
                                         rf"value, .*\(it is {shown}; give one with --set "
                                         rf"{parameter}=VALUE\)$"):
        calibrate_peak(8.6, parameter=parameter, parameters=params)
