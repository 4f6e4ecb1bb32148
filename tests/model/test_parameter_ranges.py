"""Every parameter has a physical valid range: inside it every model is finite and sane,
just outside it the user gets one line naming the parameter, the range and the reason.

The sweep is property-style over the whole table: each parameter at each end of its range
(the others at the paper's values) for all three models, then just outside each end.
"""

from __future__ import annotations

import dataclasses
import math
import warnings

import numpy as np
import pytest

from regensus.errors import ParameterError
from regensus.model.assembly import MODEL_NAMES, build_model
from regensus.model.modal import modal_analysis
from regensus.parameters import (
    DERIVED_RANGES,
    VALID_RANGES,
    DerivedHarvester,
    HarvesterParameters,
    ParameterSet,
    VehicleParameters,
    valid_range,
)
from regensus.solvers.frequency import power_transmissibility

FREQUENCIES_HZ = np.geomspace(0.05, 200.0, 60)
#: Lengths and efficiencies are bounded by geometry and by 1, not by the calibrate bracket
#: (the allowed stroke by what a suspension travels).
NOT_SCALED = {"vehicle.wheelbase_m", "vehicle.track_width_m", "harvester.planet_radius_m",
              "harvester.equivalent_radius_m", "harvester.rotor_radius_m",
              "harvester.efficiency_top_plate", "harvester.efficiency_planetary",
              "harvester.efficiency_generator", "vehicle.max_stroke_m"}


def _with(dotted: str, value) -> ParameterSet:
    section, _, key = dotted.partition(".")
    return ParameterSet().updated({section: {key: value}})


def _ends_inside(limits):
    low = (limits.low * (1 + 1e-9) or 1e-9) if limits.low_open else limits.low
    return (low, limits.high)


def _ends_outside(limits):
    below = limits.low if limits.low_open else (
        limits.low * (1 - 1e-6) if limits.low > 0 else -1e-9)
    return (below, limits.high * (1 + 1e-6))


def test_every_parameter_and_derived_value_has_a_range():
    cog = {"cog_to_front_axle_m", "cog_to_left_track_m"}  # bounded by the wheelbase/track
    assert {f"vehicle.{k}" for k in VehicleParameters.keys() if k not in cog} == {
        k for k in VALID_RANGES if k.startswith("vehicle.")}
    words = {"transmission"}  # one of a few words (TRANSMISSIONS), not a number with a range
    assert {f"harvester.{k}" for k in HarvesterParameters.keys() if k not in words} == {
        k for k in VALID_RANGES if k.startswith("harvester.")}
    ranged = {k.partition(".")[2] for k in DERIVED_RANGES}
    unranged = {f.name for f in dataclasses.fields(DerivedHarvester)} - ranged
    assert unranged == {"loss_damping_n_s_per_m", "total_resistance_ohm"}  # ranged as inputs
    for limits in (*VALID_RANGES.values(), *DERIVED_RANGES.values()):
        assert 0 <= limits.low < limits.high < 1e12 and limits.reason


def test_the_paper_and_the_calibrate_bracket_lie_inside():
    paper = ParameterSet().to_dict()
    for dotted, limits in (*VALID_RANGES.items(), *DERIVED_RANGES.items()):
        section, _, key = dotted.partition(".")
        value = paper[section][key]
        assert limits.low < value <= limits.high, dotted
        if dotted in VALID_RANGES and dotted not in NOT_SCALED:
            assert limits.low <= value / 100 and value * 100 <= limits.high, dotted


@pytest.mark.parametrize("dotted", list(VALID_RANGES))
def test_inside_the_range_every_model_is_finite_and_passive(dotted):
    for value in _ends_inside(VALID_RANGES[dotted]):
        params = _with(dotted, value)
        for name in MODEL_NAMES:
            with warnings.catch_warnings():
                warnings.simplefilter("error")  # no overflow or invalid-value warning either
                model = build_model(name, params)
                modes = modal_analysis(model)
                response = power_transmissibility(model, FREQUENCIES_HZ, refine_peaks=False)
            hz = [m.natural_frequency_hz for m in modes.modes]
            assert np.all(np.isfinite(hz)) and min(hz) > 0, (dotted, value, name)
            # A passive system: no mode grows (rounding aside).
            assert min(m.damping_ratio for m in modes.modes) > -1e-9, (dotted, value, name)
            total = np.asarray(response.total_w_per_m2)
            assert np.all(np.isfinite(total)) and np.all(total >= 0), (dotted, value, name)


@pytest.mark.parametrize("dotted", list(VALID_RANGES))
def test_just_outside_the_range_is_one_line_naming_the_range(dotted):
    limits = VALID_RANGES[dotted]
    for value in (*_ends_outside(limits), math.nan, math.inf, 1e300):
        with pytest.raises(ParameterError) as caught:
            _with(dotted, value)
        text = str(caught.value)
        assert "\n" not in text
        assert text.startswith(f"{dotted} = ") and ": must lie in " in text, text
        assert limits.reason in text


def test_a_range_is_looked_up_by_name():
    assert valid_range("harvester.gear_ratio").high == 1e4
    assert valid_range("derived.kappa_v_s_per_m").unit == "V s/m"
    with pytest.raises(ParameterError, match=r"^parameter = 'vehicle\.cog_to_front_axle_m': "):
        valid_range("vehicle.cog_to_front_axle_m")


@pytest.mark.parametrize("values,derived", [
    ({"generator_inertia_kg_m2": 1.0, "gear_ratio": 1e4}, "equivalent_mass_kg"),
    ({"coil_inductance_h": 1e-7, "coil_resistance_ohm": 1e6}, "electrical_pole_1_per_s"),
    ({"generator_constant_v_s_per_rad": 10.0, "gear_ratio": 1e4}, "kappa_v_s_per_m"),
    ({"generator_constant_v_s_per_rad": 10.0, "coil_resistance_ohm": 1e-3,
      "load_resistance_ohm": 1e-3}, "electrical_damping_n_s_per_m"),
])
def test_derived_values_out_of_range_are_refused(values, derived):
    with pytest.raises(ParameterError, match=rf"^derived\.{derived} = .*: must lie in "):
        HarvesterParameters().with_values(**values)


def test_eq3_loss_damping_is_checked_only_when_selected():
    # Tiny efficiencies make Eq. (3)'s c_L huge; harmless while Table 2's c_L is used.
    small = {"efficiency_top_plate": 0.01, "efficiency_planetary": 0.01,
             "efficiency_generator": 0.01, "generator_constant_v_s_per_rad": 0.18}
    assert HarvesterParameters().with_values(**small).derived().eq3_loss_damping_n_s_per_m > 1e6
    with pytest.raises(ParameterError, match=r"^derived\.eq3_loss_damping_n_s_per_m = "):
        HarvesterParameters().with_values(loss_damping_n_s_per_m="eq3", **small)


def test_the_docs_tables_list_every_range_with_its_reason():
    from pathlib import Path

    docs = (Path(__file__).parents[2] / "docs" / "model.md").read_text(encoding="utf-8")
    rows = [line for line in docs.splitlines() if line.startswith("| `")]
    for dotted, limits in (*VALID_RANGES.items(), *DERIVED_RANGES.items()):
        opening = "(" if limits.low_open else "["
        start = f"| `{dotted}` | {opening}{limits.low:g}, {limits.high:g}] | {limits.unit or '-'} | "
        found = [row for row in rows if row.startswith(start)]
        assert len(found) == 1, dotted
        assert found[0].endswith(f" | {limits.reason} |"), found[0]
