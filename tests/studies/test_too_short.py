"""Runs shorter than a few of the slowest time constants are refused with the shortest that
would do, and that one is accepted: a constant speed's averaging time, a cycle, the skipped
start transient (road and sine)."""

from __future__ import annotations

import math
import re

import pytest

from regensus.errors import InputError
from regensus.excitation.cycles import DrivingCycle
from regensus.model.assembly import build_model
from regensus.studies.cycle import cycle_study
from regensus.studies.run_length import (
    MIN_TIME_CONSTANTS,
    check_long_enough,
    slowest_decay_rate_1_per_s,
    slowest_time_constant_s,
)
from regensus.studies.road import road_study
from regensus.studies.sine import sine_speed_study
from regensus.studies.specs import DriveSpec, MonteCarloSpec, RoadSpec

RUNS = MonteCarloSpec(2, seed=1, workers=1)
TAU_S = 1.0 / slowest_decay_rate_1_per_s(build_model("quarter"))


def _bound(message: str, unit: str = " s") -> float:
    """The number after 'must last >=' or 'must be <=' in an error message."""
    return float(re.search(r"must (?:last >=|be <=) ([0-9.e+-]+)" + unit, message).group(1))


def test_the_time_constant_is_the_slowest_model_mode():
    tau, name = slowest_time_constant_s([build_model(n) for n in ("quarter", "full")])
    assert tau == pytest.approx(TAU_S, rel=1e-9) and name in ("quarter", "full")
    # The paper's vehicle: the body's slow mode decays at 0.72 /s, 1.39 s.
    assert tau == pytest.approx(1.389, abs=1e-3)


@pytest.mark.parametrize("duration_s", [1e-6, 0.5, 4.0])
def test_a_too_short_averaging_time_is_refused_with_the_shortest_that_does(duration_s):
    drive = DriveSpec(speed_m_per_s=20.0, duration_s=duration_s)
    with pytest.raises(InputError) as caught:
        road_study(RoadSpec("C"), drive, RUNS, models="quarter")
    message = str(caught.value)
    assert "\n" not in message
    assert message.startswith(f"duration_s = {duration_s!r}: must last >= ")
    shortest = _bound(message)
    assert MIN_TIME_CONSTANTS * TAU_S <= shortest < MIN_TIME_CONSTANTS * TAU_S * 1.01
    study = road_study(RoadSpec("C"), DriveSpec(speed_m_per_s=20.0, duration_s=shortest), RUNS,
                       models="quarter")
    r = study["quarter"]
    assert study.duration_s >= shortest and 0 < r.ci_low_w < r.mean_total_power_w < r.ci_high_w


def test_a_cycle_too_short_for_its_model_is_refused_with_the_shortest_that_does():
    def blip(duration_s: float) -> DrivingCycle:
        return DrivingCycle("blip", [0.0, duration_s / 2, duration_s], [5.0, 8.0, 5.0])

    with pytest.raises(InputError) as caught:
        cycle_study(RoadSpec("C"), DriveSpec(cycle=blip(2.0)), RUNS, models="quarter")
    message = str(caught.value)
    assert message.startswith("cycle = 'blip': must last >= ") and "it lasts 2 s" in message
    shortest = _bound(message)
    study = cycle_study(RoadSpec("C"), DriveSpec(cycle=blip(shortest)), RUNS, models="quarter")
    case = study[("C", "blip", "quarter")]
    assert 0 < case.ci_low_w < case.mean_total_power_w < case.ci_high_w


@pytest.mark.parametrize("tolerance", [0.5, 0.06])
def test_a_transient_tolerance_skipping_too_little_is_refused_with_the_largest_that_does(tolerance):
    # ln(1 / tolerance) time constants are skipped: 0.7 and 2.8 of them here.
    with pytest.raises(InputError) as caught:
        road_study(RoadSpec("C"), DriveSpec(speed_m_per_s=20.0, transient_tolerance=tolerance,
                                            duration_s=10.0), RUNS, models="quarter")
    largest = _bound(str(caught.value), unit="")
    assert largest <= math.exp(-MIN_TIME_CONSTANTS) < largest * 1.01
    with pytest.raises(InputError, match=rf"^transient_tolerance = {tolerance}: must be <= "):
        sine_speed_study("quarter", (5.0,), transient_tolerance=tolerance)
    study = sine_speed_study("quarter", (5.0,), transient_tolerance=largest)
    assert study.transient_s["quarter"] >= MIN_TIME_CONSTANTS * TAU_S
    road = road_study(RoadSpec("C"), DriveSpec(speed_m_per_s=20.0, transient_tolerance=largest,
                                               duration_s=10.0), RUNS, models="quarter")
    assert road.transient_s >= MIN_TIME_CONSTANTS * TAU_S


def test_check_long_enough_names_what_it_checks():
    with pytest.raises(InputError, match=r"^cycle = 'x': must last >= 4\.17 s \(3 time "
                                         r"constants of the slowest mode, 1\.39 s in model "
                                         r"quarter; it lasts 1 s\)$"):
        check_long_enough("cycle", "x", 1.0, [build_model("quarter")])
    check_long_enough("duration_s", 4.17, 4.17, [build_model("quarter")])


# --- a crawl that covers too little road, and a run of too many samples ----------------------

def _prepare(speed_m_per_s: float, duration_s: float, step_s=None):
    from regensus.studies.drive import prepare_drive

    return prepare_drive(DriveSpec(speed_m_per_s=speed_m_per_s, duration_s=duration_s,
                                   step_s=step_s), RoadSpec("C"), [build_model("quarter")])


def test_a_crawl_covering_less_than_three_shortest_wavelengths_is_refused_with_what_would_do():
    from regensus.studies.run_length import MIN_ROAD_WAVELENGTHS

    # 1e-4 m/s for 60 s covers 6 mm of a road whose shortest wavelength is 1 / 2.83 m.
    with pytest.raises(InputError) as refused:
        _prepare(1e-4, 60.0)
    message = str(refused.value)
    assert message.startswith("speed_m_per_s = 0.0001: must cover >= 1.07 m of road")
    needed_s = float(re.search(r"a duration_s >= ([0-9.e+-]+) s would do", message).group(1))
    assert needed_s * 1e-4 >= MIN_ROAD_WAVELENGTHS / 2.83
    _prepare(1e-4, needed_s, step_s=0.05)  # the duration named is accepted
    with pytest.raises(InputError, match="must cover"):
        _prepare(1e-4, needed_s * 0.99, step_s=0.05)


def test_a_cycle_that_barely_moves_is_refused():
    crawl = DrivingCycle("crawl", [0.0, 10.0, 20.0], [0.0, 1e-7, 0.0])
    with pytest.raises(InputError, match=r"^cycle = 'crawl': must cover >= 1.07 m of road .*"
                                         r"it covers 1e-06 m\)$"):
        cycle_study(RoadSpec("C"), DriveSpec(cycle=crawl), RUNS, ("quarter",))


def test_too_many_samples_in_one_run_name_a_step_and_a_duration_that_fit():
    from regensus.limits import MAX_SAMPLES

    with pytest.raises(InputError) as refused:
        _prepare(20.0, 1000.0, step_s=1e-5)
    message = str(refused.value)
    step = float(re.search(r"a step_s >= ([0-9.e+-]+) s, or", message).group(1))
    longest = float(re.search(r"a duration_s <= ([0-9.e+-]+) s fits\)", message).group(1))
    assert _prepare(20.0, 1000.0, step_s=step).time_s.size <= MAX_SAMPLES
    assert _prepare(20.0, longest, step_s=1e-5).time_s.size <= MAX_SAMPLES
    with pytest.raises(InputError, match="samples = 7.92e\\+301: must be at most"):
        _prepare(20.0, 60.0, step_s=1e-300)
