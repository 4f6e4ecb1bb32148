"""Tests of the constant-speed road study's result object and its ``models`` argument."""

from __future__ import annotations

import dataclasses

import pytest

from regensus.excitation.cycles import DrivingCycle
from regensus.studies.cycle import cycle_study
from regensus.studies.road import RoadStudy, road_study
from regensus.studies.specs import DriveSpec, MonteCarloSpec, RoadSpec

STOP_GO = DriveSpec(cycle=DrivingCycle(
    "stopgo", [0.0, 4.0, 8.0, 12.0], [0.0, 8.0, 8.0, 0.0]), step_s=2e-3)


def test_the_study_reads_its_settings_from_the_specs():
    road = RoadSpec("e", tracks=2)
    drive = DriveSpec(speed_m_per_s=15.0, duration_s=5.0, step_s=2e-3)
    runs = MonteCarloSpec(realizations=2, seed=4, confidence=0.9, workers=1)
    study = road_study(road, drive, runs, models=("quarter",))
    assert (study.road_class, study.speed_m_per_s, study.n_tracks) == ("E", 15.0, 2)
    assert (study.realizations, study.seed, study.confidence) == (2, 4, 0.9)
    # The averaging time is the drive's on the step grid (what was simulated).
    assert study.duration_s == pytest.approx(5.0, abs=2e-3)
    assert study.transient_s > 0
    # Nothing stored twice: the settings are not fields beside the specs.
    fields = {f.name for f in dataclasses.fields(RoadStudy)}
    assert fields.isdisjoint({"road_class", "speed_m_per_s", "n_tracks", "realizations",
                              "seed", "confidence"})


def test_expected_value_only_has_no_monte_carlo_settings():
    study = road_study(RoadSpec("C"), DriveSpec(speed_m_per_s=20.0), models="half")
    assert study.monte_carlo is None
    assert (study.realizations, study.seed, study.confidence) == (0, None, None)
    assert study.duration_s is None and study.transient_s is None


def test_one_model_name_is_one_model():
    # "quarter" is the quarter model, not the models "q", "u", ...; the same numbers as
    # the one-element tuple.
    one = road_study(RoadSpec("C"), DriveSpec(speed_m_per_s=20.0), models="quarter")
    listed = road_study(RoadSpec("C"), DriveSpec(speed_m_per_s=20.0), models=["quarter"])
    assert list(one.results) == ["quarter"]
    assert one["quarter"].expected_total_power_w == listed["quarter"].expected_total_power_w


def test_the_cycle_study_takes_one_model_name_too():
    runs = MonteCarloSpec(realizations=2, seed=1, workers=1)
    one = cycle_study(RoadSpec("C"), STOP_GO, runs, models="quarter")
    listed = cycle_study(RoadSpec("C"), STOP_GO, runs, models=("quarter",))
    assert one.model_names == ("quarter",)
    assert (one.road_classes, one.cycle_names, one.n_tracks) == (("C",), ("stopgo",), 1)
    assert (one.realizations, one.seed, one.confidence) == (2, 1, 0.99)
    case, same = one[("C", "stopgo", "quarter")], listed[("C", "stopgo", "quarter")]
    assert case.realizations_w.tolist() == same.realizations_w.tolist()


def test_per_rsa_powers_sum_to_the_total_and_left_equals_right_on_one_track():
    """The expected and the Monte Carlo per-RSA powers sum to the totals; on one track (left =
    right road) a symmetric vehicle's left and right RSAs harvest the same, and each full-model
    RSA is the half model's of its axle."""
    study = road_study(RoadSpec("C"), DriveSpec(speed_m_per_s=15.0, duration_s=5.0),
                       MonteCarloSpec(2, 3, workers=1), models=("half", "full"))
    for r in study.results.values():
        assert sum(r.expected_per_rsa_power_w.values()) == pytest.approx(r.expected_total_power_w,
                                                                         rel=1e-12)
        assert sum(r.mean_per_rsa_power_w.values()) == pytest.approx(r.mean_total_power_w,
                                                                     rel=1e-12)
    full, half = study["full"], study["half"]
    for powers, half_powers in ((full.expected_per_rsa_power_w, half.expected_per_rsa_power_w),
                                (full.mean_per_rsa_power_w, half.mean_per_rsa_power_w)):
        for axle in "FR":
            assert powers[f"{axle}L"] == pytest.approx(powers[f"{axle}R"], rel=1e-9)
            assert powers[f"{axle}L"] == pytest.approx(half_powers[axle], rel=1e-9)
    assert half.mean_per_rsa_power_w["F"] != pytest.approx(half.mean_per_rsa_power_w["R"], rel=1e-6)
