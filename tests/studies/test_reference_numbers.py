"""The road and cycle studies (:func:`~regensus.studies.road.road_study`,
:func:`~regensus.studies.cycle.cycle_study`) give, bit for bit, the numbers the studies gave
before they took study specifications and shared one drive set-up.

The numbers below were printed by that earlier code with the same seeds; equality is exact, so any
change to how a drive is set up, a road is drawn or a realization is seeded shows here. The
confidence intervals are the log-scale ones (never below zero) that replaced the plain
Student-t intervals in issue 9: only their ends changed, every realization and mean is the
earlier code's. They hold for this project's pinned numerical stack; a different BLAS may move the last bits, and
then these tests are the place to look first.
"""

from __future__ import annotations

import numpy as np
import pytest

from regensus.excitation.cycles import DrivingCycle
from regensus.parameters import ParameterSet
from regensus.studies.cycle import cycle_study
from regensus.studies.road import road_study
from regensus.studies.specs import DriveSpec, MonteCarloSpec, RoadSpec

# Starts at t = 5 s (the drive is shifted to t = 0), stops twice, ends at rest.
STOP_GO = DrivingCycle("stopgo", [5.0, 8.0, 12.0, 20.0, 24.0, 30.0, 33.0, 40.0],
                       [0.0, 0.0, 8.0, 12.0, 0.0, 0.0, 6.0, 0.0], "test")
RAMP = DrivingCycle("ramp", [0.0, 10.0, 25.0], [0.0, 15.0, 15.0])
PARAMETERS = ParameterSet().with_assignments(["harvester.load_resistance_ohm=20",
                                              "vehicle.wheelbase_m=2.6"])


def test_road_study_two_tracks_band_and_step():
    study = road_study(
        RoadSpec("e", n_min_cycles_per_m=0.02, n_max_cycles_per_m=2.5, waviness=2.2, tracks=2,
                 spacing_m=0.04),
        DriveSpec(speed_m_per_s=12.0, duration_s=5.0, step_s=5e-4, transient_tolerance=1e-5),
        MonteCarloSpec(3, seed=11, confidence=0.95, workers=2), models=("quarter", "full"))
    assert (study.road_class, study.n_tracks, study.realizations) == ("E", 2, 3)
    assert study.duration_s == 5.0 and study.transient_s == 15.990278250164385
    quarter, full = study["quarter"], study["full"]
    assert quarter.realizations_w.tolist() == [1.9102025620451595, 2.0726097837615276,
                                               2.0173176476952657]
    assert (quarter.mean_total_power_w, quarter.ci_low_w, quarter.ci_high_w) == (
        2.000043331167318, 1.80509508528832, 2.2160457690836437)
    assert quarter.expected_total_power_w == 2.1884507064230845
    assert full.realizations_w.tolist() == [8.220393258184103, 9.185579143009182,
                                            7.282890745450517]
    assert (full.mean_total_power_w, full.ci_low_w, full.ci_high_w) == (
        8.229621048881269, 6.175337369799696, 10.967281389257352)
    assert full.expected_per_rsa_power_w == {"FL": 2.0732310112011803, "FR": 2.0732310112011803,
                                             "RL": 2.102377873966251, "RR": 2.1023778739662506}


def test_cycle_study_with_parameters_and_two_tracks():
    study = cycle_study(RoadSpec("B", tracks=2), DriveSpec(cycle=STOP_GO),
                        MonteCarloSpec(2, seed=2, workers=1), models=("full",),
                        parameters=PARAMETERS)
    case = study[("B", "stopgo", "full")]
    assert study.step_s == 0.00125 and study.n_tracks == 2
    assert case.realizations_w.tolist() == [0.05538329542401377, 0.05294534516183946]
    assert case.realizations_moving_w.tolist() == [0.07445761302413954, 0.07114477515808018]
    assert (case.mean_total_power_w, case.ci_low_w, case.ci_high_w) == (
        0.054164320292926615, 0.012928304912438794, 0.22692639233563025)
    assert (case.mean_moving_power_w, case.ci_moving_low_w, case.ci_moving_high_w) == (
        0.07280119409110986, 0.017105051275910277, 0.3098508022922836)
    assert (case.expected_total_power_w, case.expected_moving_power_w) == (
        0.05177718492354813, 0.06970005662785325)


#: (class, cycle, model) -> realizations_w, realizations_moving_w, expected total, moving.
TWO_CYCLES_TWO_CLASSES = {
    ("A", "stopgo", "quarter"): ([0.003727512198276359, 0.003935227576393113],
                                 [0.005000797562245339, 0.005294095910274132],
                                 0.0038171150144313943, 0.005138424057888415),
    ("E", "stopgo", "quarter"): ([0.9542431227587479, 1.007418259556637],
                                 [1.2802041759348068, 1.3552885530301777],
                                 0.9771814436944369, 1.3154365588194343),
    ("A", "ramp", "quarter"): ([0.009850409819750015, 0.010586655195672263],
                               [0.009850409819750015, 0.010586655195672263],
                               0.011264107251260494, 0.011264107251260494),
    ("E", "ramp", "quarter"): ([2.521704913856004, 2.7101837300920995],
                               [2.521704913856004, 2.7101837300920995],
                               2.8836114563226865, 2.8836114563226865),
    ("A", "stopgo", "half"): ([0.007381480629930923, 0.0077912053486722125],
                              [0.009911915493773753, 0.010480141436696806],
                              0.007629878257150387, 0.010270989961548597),
    ("E", "stopgo", "half"): ([1.8896590412623162, 1.9945485692600864],
                              [2.537450366406081, 2.6829162077943822],
                              1.953248833830499, 2.629373430156441),
    ("A", "ramp", "half"): ([0.01972096004199341, 0.02123401160567915],
                            [0.01972096004199341, 0.02123401160567915],
                            0.02255607858227761, 0.02255607858227761),
    ("E", "ramp", "half"): ([5.048565770750313, 5.435906971053862],
                            [5.048565770750313, 5.435906971053862],
                            5.774356117063068, 5.774356117063068),
}


@pytest.mark.parametrize("workers", [1, 2])
def test_cycle_study_two_cycles_two_classes(workers):
    study = cycle_study([RoadSpec("a"), RoadSpec("E")], [DriveSpec(cycle=STOP_GO),
                                                         DriveSpec(cycle=RAMP)],
                        MonteCarloSpec(2, seed=4, confidence=0.95, workers=workers),
                        models=("quarter", "half"))
    assert list(study.cases) == list(TWO_CYCLES_TWO_CLASSES)
    for key, (total, moving, expected, expected_moving) in TWO_CYCLES_TWO_CLASSES.items():
        case = study[key]
        assert case.realizations_w.tolist() == total, key
        assert case.realizations_moving_w.tolist() == moving, key
        assert (case.expected_total_power_w, case.expected_moving_power_w) == (
            expected, expected_moving), key
        assert case.mean_total_power_w == float(np.mean(case.realizations_w))
