"""Figures of merit in the road, cycle and sine studies (issue 10): the expected values are
the solver's, the simulated ones agree with them, and the quasi-stationary average over a
constant-speed cycle is the constant-speed value."""

from __future__ import annotations

import math

import numpy as np
import pytest

from regensus.excitation.cycles import DrivingCycle
from regensus.excitation.sine_road import SineRoad
from regensus.model.assembly import build_model
from regensus.parameters import ParameterSet
from regensus.solvers.merit import expected_merit, sine_road_merit
from regensus.studies.cycle import cycle_study
from regensus.studies.merits import (average_groups, flat_figures, merit_groups, merit_leaves,
                                     merit_vector)
from regensus.studies.road import road_study
from regensus.studies.sine import sine_speed_study
from regensus.studies.specs import DriveSpec, MonteCarloSpec, RoadSpec

# A tight allowed stroke, so the exceedance is a fraction of time a short run can count
# (with 0.1 m it is about 1e-9 on class C).
PARAMS = ParameterSet().updated({"vehicle": {"max_stroke_m": 0.02}})
SEAT = (0.5, 0.3)


def _close(a, b, rel):
    return math.isclose(a, b, rel_tol=rel, abs_tol=1e-12 * max(1.0, abs(b)))


def test_road_study_expected_figures_are_the_solvers():
    road = RoadSpec("D", tracks=2)
    study = road_study(road, DriveSpec(speed_m_per_s=17.0), parameters=PARAMS, seat_m=SEAT)
    assert study.max_stroke_m == 0.02 and study.seat_m == SEAT
    for name, result in study.results.items():
        exact = expected_merit(build_model(name, PARAMS), road.spectrum(), 17.0, 2, seat_m=SEAT,
                               max_stroke_m=0.02)
        assert result.expected_merit == exact
        # Harvested power is the expected power (the same grid and rule).
        assert _close(exact.energy_flow.harvested_w, result.expected_total_power_w, 1e-9)
        assert result.simulated_merit is None


def test_road_monte_carlo_brackets_the_expected_figures():
    """Statistical check (seed 5, 10 realizations of 60 s, 99.9 % intervals): every simulated
    figure's interval holds the exact expected value. Lift-off is left out: its expected
    fraction on class C (4e-6) is below what 600 s of samples can count."""
    runs = MonteCarloSpec(10, seed=5, confidence=0.999, workers=1)
    study = road_study(RoadSpec("C"), DriveSpec(speed_m_per_s=20.0, duration_s=60.0), runs,
                       models="quarter", parameters=PARAMS, seat_m=SEAT)
    result = study["quarter"]
    expected = merit_groups(result.expected_merit)
    estimate = result.simulated_merit
    assert estimate.realizations == 10 and estimate.confidence == 0.999
    checked = 0
    for group, key, corner in merit_leaves(expected):
        if key == "lift_off_probability":
            continue
        value = expected[group][key] if corner is None else expected[group][key][corner]
        ci = estimate.value(group, key, corner)
        assert ci.low <= value <= ci.high, (group, key, corner, value, ci)
        assert ci.low <= ci.mean <= ci.high
        checked += 1
    assert checked == 15
    exceedance = estimate.value("working_space", "stroke_exceedance", "Q")
    assert 0.05 < exceedance.mean < 0.5 and exceedance.high <= 1.0
    # Simulated runs have the dose and crest factor, at the seat too.
    assert estimate.value("comfort", "vibration_dose_value_m_per_s1_75").mean > 0
    assert 2.5 < estimate.value("comfort", "crest_factor").mean < 10
    # The harvested figure is the run's own mean power.
    assert _close(estimate.value("energy_flow_w", "harvested").mean, result.mean_total_power_w, 1e-9)


def test_cycle_quasi_stationary_figures_on_a_constant_speed_equal_the_road_values():
    flat_out = DrivingCycle("steady", [0.0, 30.0], [15.0, 15.0])
    runs = MonteCarloSpec(2, seed=3, workers=1)
    study = cycle_study([RoadSpec("C"), RoadSpec("E")], DriveSpec(cycle=flat_out), runs,
                        models=("quarter", "full"), parameters=PARAMS, seat_m=SEAT)
    road = road_study(RoadSpec("C"), DriveSpec(speed_m_per_s=15.0), models=("quarter", "full"),
                      parameters=PARAMS, seat_m=SEAT)
    for name in ("quarter", "full"):
        case = study[("C", "steady", name)]
        assert case.expected_merit.kind == "quasi-stationary"
        quasi = merit_groups(case.expected_merit)
        expected = merit_groups(road[name].expected_merit)
        for group, key, corner in merit_leaves(expected):
            got = quasi[group][key]
            want = expected[group][key]
            got, want = (got, want) if corner is None else (got[corner], want[corner])
            # 2001 integration points here, 4001 in road: the same integral to 1e-8.
            assert _close(got, want, 1e-8), (name, group, key, corner, got, want)
        assert _close(case.expected_merit.energy_flow.harvested_w, case.expected_total_power_w, 1e-9)
        flat, want = case.expected_merit.flat(), road[name].expected_merit.flat()
        assert {k for k, v in flat.items() if v is None} == {k for k, v in want.items() if v is None}
        assert all(_close(flat[k], v, 1e-8) for k, v in want.items() if v is not None)
        assert case.simulated_merit is not None
        # Class E is 16 x class C's Gd(n0): powers x 16, RMS values x 4; no simulated
        # figures for the class not simulated (a fraction of time does not scale).
        other = study[("E", "steady", name)]
        assert other.simulated_merit is None
        assert _close(other.expected_merit.energy_flow.road_input_w,
                      16 * case.expected_merit.energy_flow.road_input_w, 1e-9)
        assert _close(other.expected_merit.comfort.body_acceleration_rms_m_per_s2,
                      4 * case.expected_merit.comfort.body_acceleration_rms_m_per_s2, 1e-9)


def test_quasi_stationary_average_takes_rms_values_through_their_mean_squares():
    model = build_model("quarter", PARAMS)
    spectrum = RoadSpec("C").spectrum()
    slow, fast = (merit_groups(expected_merit(model, spectrum, v, max_stroke_m=0.02))
                  for v in (5.0, 25.0))
    mixed = average_groups([slow, fast], [0.25, 0.75])
    a, b = (g["road_holding"]["tyre_force_rms_n"]["Q"] for g in (slow, fast))
    assert mixed["road_holding"]["tyre_force_rms_n"]["Q"] == pytest.approx(
        math.sqrt(0.25 * a ** 2 + 0.75 * b ** 2), rel=1e-12)
    p, q = (g["working_space"]["stroke_exceedance"]["Q"] for g in (slow, fast))
    assert mixed["working_space"]["stroke_exceedance"]["Q"] == pytest.approx(0.25 * p + 0.75 * q)
    assert mixed["energy_flow_w"]["harvested"] == pytest.approx(
        0.25 * slow["energy_flow_w"]["harvested"] + 0.75 * fast["energy_flow_w"]["harvested"])
    assert flat_figures(mixed)["stroke_exceedance_max"] == mixed["working_space"]["stroke_exceedance"]["Q"]


def test_merit_vector_holds_mean_squares_in_the_leaf_order():
    model = build_model("half", PARAMS)
    merit = expected_merit(model, RoadSpec("C").spectrum(), 20.0, seat_m=SEAT, max_stroke_m=0.02)
    groups = merit_groups(merit)
    leaves = merit_leaves(groups)
    vector = merit_vector(merit)
    k = leaves.index(("road_holding", "tyre_force_rms_n", "R"))
    assert vector[k] == groups["road_holding"]["tyre_force_rms_n"]["R"] ** 2
    k = leaves.index(("energy_flow_w", "harvested", None))
    assert vector[k] == groups["energy_flow_w"]["harvested"]
    assert all(v == 0.0 for v in vector[len(leaves):])


def test_sine_figures_exact_and_simulated_agree():
    speeds = [5.0, 12.0]
    exact = sine_speed_study("quarter", speeds, method="frequency", parameters=PARAMS,
                             seat_m=SEAT)
    simulated = sine_speed_study("quarter", speeds, method="time", parameters=PARAMS,
                                 seat_m=SEAT)
    model = build_model("quarter", PARAMS)
    road = SineRoad(0.03, 1.0)
    for k, v in enumerate(speeds):
        want = sine_road_merit(model, road, v, SEAT, 0.02)
        assert exact["quarter"].merit[k] == want
        got = simulated["quarter"].merit[k].flat()
        for name, value in want.flat().items():
            if value is None:
                assert got[name] is None
            elif name in ("lift_off_probability_max", "stroke_exceedance_max"):
                # Counted on the samples of whole periods: within a sample per period.
                assert abs(got[name] - value) <= 2 / 200, name
            else:
                assert _close(got[name], value, 2e-3), (name, got[name], value)
    standing = sine_speed_study("quarter", [0.0], method="frequency", parameters=PARAMS)
    assert all(v in (0.0, None) for v in standing["quarter"].merit[0].flat().values())


def test_a_seat_off_the_body_is_refused_by_every_study():
    for call in (lambda: road_study(seat_m=(9.0, 0.0)),
                 lambda: sine_speed_study("quarter", [5.0], method="frequency", seat_m=(0.0, 2.0))):
        with pytest.raises(Exception, match=r"^seat_m = \(.*\): must lie on the body: x in "):
            call()
    assert np.isfinite(road_study(seat_m=(1.6, -0.7)).results["full"].expected_merit.comfort
                       .seat_weighted_acceleration_rms_m_per_s2)


def test_a_cycles_quasi_stationary_efficiency_is_harvested_over_dissipated():
    # Averaging the ratio would count each stop (nothing harvested, nothing dissipated) as 0.
    from regensus.excitation.cycles import DrivingCycle
    from regensus.studies.cycle import cycle_study
    from regensus.studies.merits import merit_groups
    from regensus.studies.specs import DriveSpec, MonteCarloSpec, RoadSpec

    stop_go = DrivingCycle("stop-go", [0.0, 10.0, 20.0, 30.0, 40.0], [0.0, 15.0, 0.0, 15.0, 0.0])
    study = cycle_study(RoadSpec("C"), DriveSpec(cycle=stop_go), MonteCarloSpec(2, workers=1),
                        ("quarter",))
    flow = merit_groups(study.cases[("C", "stop-go", "quarter")].expected_merit)["energy_flow_w"]
    assert flow["efficiency"] == pytest.approx(flow["harvested"] / flow["dissipated"], rel=1e-12)


def test_a_cycle_study_without_simulated_figures_gives_the_same_powers():
    from regensus.excitation.cycles import DrivingCycle
    from regensus.studies.cycle import cycle_study
    from regensus.studies.specs import DriveSpec, MonteCarloSpec, RoadSpec

    cycle = DrivingCycle("ramp", [0.0, 5.0, 15.0, 20.0], [0.0, 12.0, 12.0, 0.0])
    runs = MonteCarloSpec(2, seed=3, workers=1)
    both = [cycle_study(RoadSpec("C"), DriveSpec(cycle=cycle), runs, ("quarter",),
                        simulated_merit=flag).cases[("C", "ramp", "quarter")]
            for flag in (True, False)]
    assert both[0].simulated_merit is not None and both[1].simulated_merit is None
    assert both[1].realizations_w == pytest.approx(both[0].realizations_w, rel=1e-12, abs=0)
    assert both[1].expected_total_power_w == both[0].expected_total_power_w
