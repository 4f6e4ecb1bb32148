"""Tests of regensus.studies.cycle: driving cycles over ISO 8608 road realizations.

A short stop-and-go user cycle (written as CSV) carries most checks; a constant-speed cycle
ties the Monte Carlo mean to the constant-speed expected power; the NEDC is a smoke case.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from regensus.excitation.cycles import DrivingCycle, load_cycle
from regensus.errors import InputError, RegensusError
from regensus.model.assembly import build_model
from regensus.studies.montecarlo import confidence_interval, realization_seeds
from regensus.parameters import ParameterSet
from regensus.excitation.iso8608 import RoadSpectrum
from regensus.excitation.profiles import generate_road
from regensus.solvers.stochastic import expected_power
from regensus.studies.cycle import cycle_study, quasi_stationary_power_w
from regensus.studies.specs import DriveSpec, MonteCarloSpec, RoadSpec
from regensus.solvers.timedomain import TimeDomainSimulator
from regensus.excitation.wheel_inputs import wheel_inputs

MODELS = ("quarter", "half", "full")
SCALE = {"quarter": 4, "half": 2, "full": 1}
N = 3
SEED = 5

# Stop 0-2 s, up to 10 m/s, cruise, down to a stop 20-24 s, up to 12 m/s, cruise, down to a
# final stop 44-46 s.
STOP_GO_S = (0, 2, 6, 16, 20, 24, 28, 40, 44, 46)
STOP_GO_M_PER_S = (0, 0, 10, 10, 0, 0, 12, 12, 0, 0)
STOP_GO_STOPS_S = ((0.0, 2.0), (20.0, 24.0), (44.0, 46.0))
GAUSS_X, GAUSS_W = np.polynomial.legendre.leggauss(8)


def write_cycle(path, times, speeds):
    path.write_text("time_s,speed_m_per_s\n" + "".join(f"{t},{v}\n" for t, v in zip(times, speeds)),
                    encoding="utf-8")
    return path


@pytest.fixture(scope="module")
def stop_go_csv(tmp_path_factory):
    return write_cycle(tmp_path_factory.mktemp("cycles") / "stopgo.csv", STOP_GO_S, STOP_GO_M_PER_S)


@pytest.fixture(scope="module")
def stop_go(stop_go_csv):
    return cycle_study([RoadSpec("A"), RoadSpec("E")], DriveSpec(cycle=stop_go_csv),
                       MonteCarloSpec(N, SEED, 0.99, workers=1))


@pytest.fixture(scope="module")
def constant_speed():
    # 300 s at 20 m/s: long enough that the start transient is a small part of the mean.
    cycle = DrivingCycle("const20", [0.0, 300.0], [20.0, 20.0])
    return cycle_study(RoadSpec("C"), DriveSpec(cycle=cycle), MonteCarloSpec(4, 2, 0.99, workers=2))


# --------------------------------------------------------------------------------------------
# Structure and statistics of a case
# --------------------------------------------------------------------------------------------


def test_cases_and_their_statistics(stop_go):
    assert stop_go.cycle_names == ("stopgo",)
    assert stop_go.road_classes == ("A", "E") and stop_go.model_names == MODELS
    assert stop_go.realizations == N and stop_go.seed == SEED and stop_go.confidence == 0.99
    assert set(stop_go.cases) == {(k, "stopgo", m) for k in ("A", "E") for m in MODELS}
    for (letter, cycle, model), case in stop_go.cases.items():
        assert (case.road_class, case.cycle_name, case.model_name) == (letter, cycle, model)
        assert case.vehicle_scale == SCALE[model] and case.confidence == 0.99
        assert case.realizations_w.shape == (N,) and case.realizations_moving_w.shape == (N,)
        assert np.all(case.realizations_w > 0)
        ci = confidence_interval(case.realizations_w, 0.99)
        assert (case.mean_total_power_w, case.ci_low_w, case.ci_high_w) == pytest.approx(
            (ci.mean, ci.low, ci.high), rel=1e-12)
        assert case.ci_low_w < case.mean_total_power_w < case.ci_high_w
        ci_moving = confidence_interval(case.realizations_moving_w, 0.99)
        assert (case.mean_moving_power_w, case.ci_moving_low_w, case.ci_moving_high_w) == pytest.approx(
            (ci_moving.mean, ci_moving.low, ci_moving.high), rel=1e-12)
        d = case.to_dict()
        assert d["realizations"] == N and d["cycle"] == "stopgo" and d["road_class"] == letter


def test_class_scaling_is_exact(stop_go):
    for model in MODELS:
        a, e = stop_go[("A", "stopgo", model)], stop_go[("E", "stopgo", model)]
        np.testing.assert_allclose(e.realizations_w, 256 * a.realizations_w, rtol=1e-12)
        np.testing.assert_allclose(e.realizations_moving_w, 256 * a.realizations_moving_w, rtol=1e-12)
        for attr in ("mean_total_power_w", "ci_low_w", "ci_high_w", "mean_moving_power_w",
                     "expected_total_power_w", "expected_moving_power_w"):
            assert getattr(e, attr) == pytest.approx(256 * getattr(a, attr), rel=1e-12), attr


def test_same_realizations_drive_all_models(stop_go):
    for letter in ("A", "E"):
        half = stop_go[(letter, "stopgo", "half")]
        full = stop_go[(letter, "stopgo", "full")]
        np.testing.assert_allclose(full.realizations_w, 2 * half.realizations_w, rtol=1e-9)
        np.testing.assert_allclose(full.realizations_moving_w, 2 * half.realizations_moving_w, rtol=1e-9)
        quarter = stop_go[(letter, "stopgo", "quarter")]
        # Paired: the realizations of different models rise and fall together.
        assert np.corrcoef(quarter.realizations_w, half.realizations_w)[0, 1] > 0.9


# --------------------------------------------------------------------------------------------
# Stops included vs moving time; an independent reproduction of one realization
# --------------------------------------------------------------------------------------------


def test_stops_included_vs_moving_time(stop_go):
    cycle = stop_go.cycles["stopgo"]
    assert cycle.duration_s == 46.0 and cycle.moving_time_s == 38.0
    for letter in ("A", "E"):
        for model in MODELS:
            case = stop_go[(letter, "stopgo", model)]
            total_j = case.realizations_w * cycle.duration_s
            moving_j = case.realizations_moving_w * cycle.moving_time_s
            stops_j = total_j - moving_j
            assert np.all(stops_j >= -1e-12 * total_j)
            assert np.all(stops_j < 0.1 * total_j)
            # Stops add time but little energy: the moving-time power is the larger.
            assert np.all(case.realizations_moving_w > case.realizations_w)
            assert case.mean_total_power_w * cycle.duration_s == pytest.approx(
                case.mean_moving_power_w * cycle.moving_time_s + stops_j.mean(), rel=1e-12)


@pytest.mark.parametrize("model_name", MODELS)
@pytest.mark.parametrize("r", [0, 2])
def test_realization_reproduced_independently(stop_go, stop_go_csv, model_name, r):
    """Realization r: the road from SeedSequence(seed).spawn(N)[r] at the first class, wheel
    inputs by wheel_inputs (not the study's DriveSampler), and stop windows written here."""
    cycle = load_cycle(stop_go_csv)
    model = build_model(model_name)
    wheelbase = ParameterSet().vehicle.wheelbase_m
    seq = realization_seeds(SEED, N)[r]
    road = generate_road(RoadSpectrum.from_class("A"), cycle.distance_m + wheelbase + 5.0, 0.05,
                         rng=np.random.default_rng(seq))
    step = stop_go.step_s
    time_s = step * np.arange(int(round(46.0 / step)) + 1)
    inputs = wheel_inputs(model, road, cycle, time_s, start_m=wheelbase)
    run = TimeDomainSimulator(model, step).run(inputs, x0="equilibrium", keep_series=False,
                                               harvest_windows_s=STOP_GO_STOPS_S)
    case = stop_go[("A", "stopgo", model_name)]
    assert case.realizations_w[r] * 46.0 == pytest.approx(run.energy.harvested_j, rel=1e-9)
    stops_j = sum(run.window_harvested_j)
    # Rounding may leave an (empty) stop window a hair below zero.
    assert all(w >= -1e-12 * run.energy.harvested_j for w in run.window_harvested_j)
    assert case.realizations_moving_w[r] * 38.0 == pytest.approx(run.energy.harvested_j - stops_j,
                                                                 rel=1e-9)


@pytest.mark.parametrize("model_name", MODELS)
def test_per_rsa_powers_sum_to_the_total_and_match_an_independent_run(stop_go, stop_go_csv,
                                                                        model_name):
    """Each RSA's mean and expected power: they sum to the model's total, and realization 0's
    per-RSA energies are those of an independent run (the simulator's per-RSA means)."""
    model = build_model(model_name)
    for letter in ("A", "E"):
        case = stop_go[(letter, "stopgo", model_name)]
        assert tuple(case.mean_per_rsa_power_w) == model.corner_names
        assert tuple(case.expected_per_rsa_power_w) == model.corner_names
        assert all(p > 0 for p in case.mean_per_rsa_power_w.values())
        assert sum(case.mean_per_rsa_power_w.values()) == pytest.approx(case.mean_total_power_w,
                                                                        rel=1e-9)
        assert sum(case.expected_per_rsa_power_w.values()) == pytest.approx(
            case.expected_total_power_w, rel=1e-12)
        d = case.to_dict()
        assert d["mean_per_rsa_power_w"] == case.mean_per_rsa_power_w
        assert d["expected_per_rsa_power_w"] == case.expected_per_rsa_power_w
    a, e = stop_go[("A", "stopgo", model_name)], stop_go[("E", "stopgo", model_name)]
    for c in model.corner_names:  # a class scales every RSA alike
        assert e.mean_per_rsa_power_w[c] == pytest.approx(256 * a.mean_per_rsa_power_w[c], rel=1e-12)
    # Front and rear RSAs differ (the rear wheel sees the front's road later, through the
    # pitch): the split is not an even share of the total.
    if model_name != "quarter":
        front, rear = (a.mean_per_rsa_power_w[c] for c in model.corner_names[::len(model.corner_names) // 2])
        assert front != pytest.approx(rear, rel=1e-6)


def test_per_rsa_left_and_right_equal_on_one_track(stop_go):
    """A symmetric vehicle on one track (left = right road): left and right RSAs harvest the
    same, in every realization's mean and in the expected value."""
    for letter in ("A", "E"):
        full = stop_go[(letter, "stopgo", "full")]
        half = stop_go[(letter, "stopgo", "half")]
        for axle, single in (("F", "F"), ("R", "R")):
            for powers, half_powers in ((full.mean_per_rsa_power_w, half.mean_per_rsa_power_w),
                                        (full.expected_per_rsa_power_w, half.expected_per_rsa_power_w)):
                left, right = powers[f"{axle}L"], powers[f"{axle}R"]
                assert left == pytest.approx(right, rel=1e-9)
                # ... and each is the half model's RSA of that axle (one track: full = 2 halves).
                assert left == pytest.approx(half_powers[single], rel=1e-9)


def test_no_energy_harvested_while_standing_still_at_the_start():
    # Only one stop, at the start: its energy is the total minus the moving-time energy.
    cycle = DrivingCycle("start_stop", [0.0, 3.0, 7.0, 30.0], [0.0, 0.0, 12.0, 12.0])
    study = cycle_study(RoadSpec("C"), DriveSpec(cycle=cycle), MonteCarloSpec(3, 1, workers=1),
                        models=("quarter",))
    case = study[("C", "start_stop", "quarter")]
    total_j = case.realizations_w * cycle.duration_s
    stop_j = total_j - case.realizations_moving_w * cycle.moving_time_s
    assert np.all(np.abs(stop_j) < 1e-9 * total_j), stop_j / total_j


# --------------------------------------------------------------------------------------------
# Expected values
# --------------------------------------------------------------------------------------------


def test_quasi_stationary_power_of_a_linear_power_law_is_the_mean_speed():
    # With P(v) = v the time average is distance / duration (and / moving time).
    for name in ("NEDC", "HWFET"):
        cycle = load_cycle(name)
        vmax = cycle.max_speed_m_per_s
        total, moving = quasi_stationary_power_w(cycle, [0.0, vmax], [0.0, vmax])
        assert total == pytest.approx(cycle.mean_speed_m_per_s, rel=1e-9)
        assert moving == pytest.approx(cycle.distance_m / cycle.moving_time_s, rel=1e-9)


def ramp_mean_power(power, lo: float, hi: float) -> float:
    """Mean of power(v) over v in [lo, hi]: composite 8-point Gauss-Legendre, panels of
    0.5 m/s below 6 m/s (where the band's top crosses the wheel hop and P(v) bends), one
    above; converged to about 1e-6."""
    edges = np.unique(np.r_[np.arange(lo, min(hi, 6.0) + 1e-9, 0.5), [hi]])
    total = 0.0
    for a, b in zip(edges, edges[1:]):
        v = 0.5 * (a + b) + 0.5 * (b - a) * GAUSS_X
        total += 0.5 * (b - a) * float(GAUSS_W @ [power(x) for x in v])
    return total / (hi - lo)


def test_quasi_stationary_expected_value_of_the_stop_go_cycle(stop_go):
    """Against the time average of expected_power(v(t)) computed piece by piece: exact on the
    cruise and stop pieces, the mean of P over v on the linear ramps."""
    spectrum = RoadSpectrum.from_class("A")
    pieces = list(zip(zip(STOP_GO_S, STOP_GO_M_PER_S), zip(STOP_GO_S[1:], STOP_GO_M_PER_S[1:])))
    for model_name in MODELS:
        model = build_model(model_name)

        def power(v):
            return expected_power(model, spectrum, v, points=1001).total_power_w

        ramps = {}
        energy = 0.0
        for (ta, va), (tb, vb) in pieces:
            if va == vb:
                energy += (tb - ta) * power(va)
            else:
                key = tuple(sorted((va, vb)))
                if key not in ramps:
                    ramps[key] = ramp_mean_power(power, *key)
                energy += (tb - ta) * ramps[key]
        case = stop_go[("A", "stopgo", model_name)]
        # The study interpolates P linearly on an 81-point speed grid: within 1e-3.
        assert case.expected_total_power_w == pytest.approx(energy / 46.0, rel=1e-3)
        assert case.expected_moving_power_w == pytest.approx(energy / 38.0, rel=1e-3)


def test_constant_speed_cycle_expected_value_is_expected_power(constant_speed):
    spectrum = RoadSpectrum.from_class("C")
    for model_name in MODELS:
        case = constant_speed[("C", "const20", model_name)]
        want = expected_power(build_model(model_name), spectrum, 20.0).total_power_w
        assert case.expected_total_power_w == pytest.approx(want, rel=1e-8)
        assert case.expected_moving_power_w == pytest.approx(want, rel=1e-8)
        np.testing.assert_array_equal(case.realizations_moving_w, case.realizations_w)


def test_constant_speed_cycle_monte_carlo_agrees_with_expected_power(constant_speed):
    spectrum = RoadSpectrum.from_class("C")
    for model_name in MODELS:
        case = constant_speed[("C", "const20", model_name)]
        want = expected_power(build_model(model_name), spectrum, 20.0).total_power_w
        assert case.ci_low_w <= want <= case.ci_high_w, (model_name, case.ci_low_w, want, case.ci_high_w)
        assert case.mean_total_power_w == pytest.approx(want, rel=0.02)


def test_nedc_smoke():
    study = cycle_study(RoadSpec("C"), DriveSpec(cycle="NEDC"), MonteCarloSpec(N, 1, workers=2))
    cycle = study.cycles["NEDC"]
    assert cycle.duration_s == 1180.0
    for model_name in MODELS:
        case = study[("C", "NEDC", model_name)]
        assert np.all(np.isfinite(case.realizations_w)) and np.all(case.realizations_w > 0)
        assert case.ci_low_w < case.mean_total_power_w < case.ci_high_w
        stops_j = (case.realizations_w * cycle.duration_s
                   - case.realizations_moving_w * cycle.moving_time_s)
        assert np.all(stops_j >= 0) and np.all(stops_j < 0.02 * case.realizations_w * cycle.duration_s)
        # The quasi-stationary estimate is close to the simulated mean on a real cycle.
        assert case.mean_total_power_w == pytest.approx(case.expected_total_power_w, rel=0.05)
    half, full = study[("C", "NEDC", "half")], study[("C", "NEDC", "full")]
    np.testing.assert_allclose(full.realizations_w, 2 * half.realizations_w, rtol=1e-9)


# --------------------------------------------------------------------------------------------
# Reproducibility and bad arguments
# --------------------------------------------------------------------------------------------


def test_same_seed_same_numbers_on_one_or_two_workers(stop_go, stop_go_csv):
    again = cycle_study([RoadSpec("A"), RoadSpec("E")], DriveSpec(cycle=stop_go_csv),
                        MonteCarloSpec(N, SEED, 0.99, workers=2))
    for key, case in stop_go.cases.items():
        assert np.array_equal(again[key].realizations_w, case.realizations_w), key
        assert np.array_equal(again[key].realizations_moving_w, case.realizations_moving_w), key
    other = cycle_study(RoadSpec("A"), DriveSpec(cycle=stop_go_csv),
                        MonteCarloSpec(N, SEED + 1, workers=2), models=("quarter",))
    assert not np.any(other[("A", "stopgo", "quarter")].realizations_w
                      == stop_go[("A", "stopgo", "quarter")].realizations_w)


@pytest.mark.parametrize("make", [
    lambda csv: MonteCarloSpec(realizations=1), lambda csv: MonteCarloSpec(realizations=0),
    lambda csv: MonteCarloSpec(realizations=-4), lambda csv: MonteCarloSpec(confidence=1.0),
    lambda csv: MonteCarloSpec(confidence=0.0), lambda csv: MonteCarloSpec(confidence=1.5),
    lambda csv: RoadSpec("Z"), lambda csv: RoadSpec(tracks=3), lambda csv: RoadSpec(spacing_m=0.5),
    lambda csv: DriveSpec(cycle=csv, step_s=0.0), lambda csv: DriveSpec(cycle=csv, step_s=math.nan),
    lambda csv: DriveSpec(cycle="NOSUCH"),
    lambda csv: cycle_study((), DriveSpec(cycle=csv), MonteCarloSpec(2)),
    lambda csv: cycle_study(RoadSpec("A"), (), MonteCarloSpec(2)),
    lambda csv: cycle_study(RoadSpec("A"), DriveSpec(cycle=csv), MonteCarloSpec(2), models=()),
])
def test_bad_arguments_raise(stop_go_csv, make):
    with pytest.raises(RegensusError):
        make(stop_go_csv)


@pytest.mark.parametrize("roads, drives, fragment", [
    ((RoadSpec("A"), RoadSpec("E", tracks=2)), None, r"roads\[1\] = .*must differ from roads\[0\] "
                                                     r"only in road_class"),
    ((RoadSpec("A"),), (DriveSpec(speed_m_per_s=10.0),), r"drives\[0\] = .*must be a cycle"),
    ((RoadSpec("A"),), (DriveSpec(cycle="NEDC"), DriveSpec(cycle="HWFET", step_s=1e-3)),
     r"drives\[1\]\.step_s = 0\.001: must equal drives\[0\]\.step_s = None"),
    ((RoadSpec("A"),), (DriveSpec(cycle="NEDC"), DriveSpec(cycle="nedc")),
     r"drives\[1\] = 'NEDC': must be a cycle not driven yet"),
    (("A",), None, r"roads\[0\] = 'A': must be a RoadSpec"),
])
def test_roads_and_drives_that_cannot_share_realizations(stop_go_csv, roads, drives, fragment):
    drives = drives if drives is not None else (DriveSpec(cycle=stop_go_csv),)
    with pytest.raises(InputError, match=fragment) as info:
        cycle_study(roads, drives, MonteCarloSpec(2, workers=1), models=("quarter",))
    assert "\n" not in str(info.value)


def test_unknown_class_lists_the_valid_ones():
    with pytest.raises(InputError, match="road_class = 'Q': must be one of A, B, C, D, E, F, G, H"):
        RoadSpec("Q")
