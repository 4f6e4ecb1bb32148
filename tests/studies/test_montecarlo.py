"""Tests of regensus.studies.montecarlo (seeds, workers, log-scale Student-t intervals) and of the Monte Carlo
check of the expected power in regensus.studies.road (road_study)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import stats

from regensus.errors import InputError
from regensus.studies.montecarlo import (
    check_confidence,
    check_realizations,
    check_seed,
    confidence_interval,
    realization_seeds,
    run_realizations,
)
from regensus.studies.road import road_study
from regensus.studies.specs import DriveSpec, MonteCarloSpec, RoadSpec

# --------------------------------------------------------------------------------------------
# confidence_interval
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize("confidence", [0.5, 0.9, 0.95, 0.99, 0.999])
@pytest.mark.parametrize("samples", [
    [1.0, 2.0, 3.0, 4.0, 5.0],
    [0.3, 0.31],
    [2.5, 0.0, 7.25, 3.0, 3.0, 0.125, 9.0, 4.5, 1.0, 1.5, 2.0],
])
def test_is_the_student_t_interval_of_the_log_of_the_mean(samples, confidence):
    x = np.array(samples)
    ci = confidence_interval(x, confidence)
    # The t interval of ln(mean), its standard error s / (mean sqrt(N)) by the delta method.
    low, high = stats.t.interval(confidence, x.size - 1, loc=math.log(x.mean()),
                                 scale=stats.sem(x) / x.mean())
    assert ci.low == pytest.approx(math.exp(low), rel=1e-12)
    assert ci.high == pytest.approx(math.exp(high), rel=1e-12)
    assert ci.mean == pytest.approx(x.mean(), rel=1e-15)
    assert ci.std == pytest.approx(x.std(ddof=1), rel=1e-14)
    assert ci.n == x.size and ci.confidence == confidence
    assert 0 < ci.low < ci.mean < ci.high
    # Even in ratio: the mean is the geometric centre of its interval.
    assert ci.mean / ci.low == pytest.approx(ci.high / ci.mean, rel=1e-12)


def test_a_narrow_interval_is_the_plain_student_t_interval():
    x = 100.0 + np.array([-0.3, 0.1, 0.4, -0.2, 0.0, 0.25])
    ci = confidence_interval(x, 0.95)
    low, high = stats.t.interval(0.95, x.size - 1, loc=x.mean(), scale=stats.sem(x))
    # The log-scale ends differ from the t ends by about (half-width)^2 / (2 mean): 0.3 %
    # of the half-width here.
    half = (high - low) / 2
    assert (ci.low, ci.high) == pytest.approx((low, high), abs=half ** 2 / x.mean())
    assert abs(ci.low - low) < 0.005 * half


def test_known_interval_by_hand():
    # mean 3, s = sqrt(2.5), t_{0.975, 4} = 2.776445105: r = t s / (3 sqrt(5))
    ci = confidence_interval([1, 2, 3, 4, 5], 0.95)
    r = 2.7764451051977987 * math.sqrt(2.5) / (3 * math.sqrt(5))
    assert (ci.low, ci.high) == pytest.approx((3 * math.exp(-r), 3 * math.exp(r)), rel=1e-12)
    # Identical samples: a zero-width interval at the value; all zero: [0, 0].
    flat = confidence_interval([0.7, 0.7, 0.7])
    assert (flat.low, flat.mean, flat.high) == pytest.approx((0.7, 0.7, 0.7), rel=1e-14)
    zero = confidence_interval([0.0, 0.0])
    assert (zero.low, zero.mean, zero.high) == (0.0, 0.0, 0.0)
    # A wider confidence gives a wider interval.
    assert confidence_interval([1, 2, 4], 0.99).high > confidence_interval([1, 2, 4], 0.9).high


def test_the_issue_case_two_far_apart_samples_stay_above_zero():
    # Two realizations this far apart gave [-14.9, 15.3] W with the plain t interval.
    ci = confidence_interval([0.2, 2.0], 0.99)
    assert 0 < ci.low < ci.mean < ci.high and math.isfinite(ci.high)


@pytest.mark.parametrize("samples, index", [([1.0, -0.5, 2.0], 1), ([math.nan, 1.0], 0),
                                            ([1.0, math.inf], 1)])
def test_negative_or_non_finite_samples_raise(samples, index):
    with pytest.raises(InputError, match=rf"^samples\[{index}\] = .*: must be a finite number >= 0"):
        confidence_interval(samples)


def test_an_upper_end_beyond_a_float_is_refused():
    # Two samples, one zero, at 99.99 %: exp(t_{1, 0.99995}) is far beyond 1e308.
    with pytest.raises(InputError, match=r"^confidence = 0\.9999: must be lower for 2 samples"):
        confidence_interval([0.0, 1.0], 0.9999)


@pytest.mark.parametrize("samples", [[], [1.0], np.array([3.5])])
def test_fewer_than_two_samples_raise(samples):
    with pytest.raises(InputError, match="at least two"):
        confidence_interval(samples)


@pytest.mark.parametrize("confidence", [0.0, 1.0, 1.5, -0.1, math.nan, math.inf])
def test_confidence_outside_open_unit_interval_raises(confidence):
    with pytest.raises(InputError, match="strictly between 0 and 1"):
        confidence_interval([1.0, 2.0, 3.0], confidence)
    with pytest.raises(InputError):
        check_confidence(confidence)


def test_check_realizations():
    assert check_realizations(2) == 2
    assert check_realizations(np.int64(7)) == 7
    for bad in (1, 0, -3, 2.0, 2.5, True, "3", None):
        with pytest.raises(InputError):
            check_realizations(bad)
    with pytest.raises(InputError, match=r"^realizations = 1: must be an integer >= 2 "
                                         r"\(a confidence interval needs at least two\)$"):
        check_realizations(1)
    # Another minimum gives its own rule, without the confidence-interval reason.
    with pytest.raises(InputError, match=r"^realizations = 0: must be an integer >= 1$"):
        check_realizations(0, minimum=1)


def test_one_seed_rule_for_the_spec_and_the_seeds():
    assert check_seed(np.int64(3)) == 3
    for bad in (-1, 1.5, True):
        with pytest.raises(InputError) as spec_error:
            MonteCarloSpec(seed=bad)
        with pytest.raises(InputError) as seeds_error:
            realization_seeds(bad, 3)
        assert str(spec_error.value) == str(seeds_error.value)
        assert str(seeds_error.value).startswith(f"seed = {bad!r}: must be an integer >= 0")


# --------------------------------------------------------------------------------------------
# Seeds and workers
# --------------------------------------------------------------------------------------------


def test_realization_seeds_are_reproducible_and_independent():
    a = realization_seeds(42, 5)
    b = realization_seeds(42, 5)
    assert len(a) == 5
    states_a = [s.generate_state(4).tolist() for s in a]
    assert states_a == [s.generate_state(4).tolist() for s in b]
    assert len({tuple(s) for s in states_a}) == 5  # different roads per realization
    other = [s.generate_state(4).tolist() for s in realization_seeds(43, 5)]
    assert all(x != y for x, y in zip(states_a, other))
    # More realizations keep the first ones: N = 3 is a prefix of N = 5.
    assert [s.generate_state(4).tolist() for s in realization_seeds(42, 3)] == states_a[:3]
    # The same draws as the documented rule SeedSequence(seed).spawn(N)[r].
    spawned = np.random.SeedSequence(42).spawn(5)
    assert [s.generate_state(4).tolist() for s in spawned] == states_a
    for bad in (-1, 1.5, True, "1"):
        with pytest.raises(InputError):
            realization_seeds(bad, 3)


def _draw(seq):
    return float(np.random.default_rng(seq).standard_normal())


def test_run_realizations_is_ordered_and_independent_of_workers():
    expected = [_draw(s) for s in realization_seeds(9, 7)]
    calls = []
    for workers in (1, 2, 3, 20):
        got = run_realizations(_draw, 9, 7, workers=workers, progress=calls.append)
        assert got == expected, workers
        assert calls[-1] == 7 and calls == sorted(calls)
        calls.clear()
    assert run_realizations(_draw, 10, 7, workers=1) != expected


# --------------------------------------------------------------------------------------------
# Monte Carlo of the constant-speed road study vs the expected value
# --------------------------------------------------------------------------------------------

N = 24
CASES = {
    "C at 20 m/s": (("quarter", "half", "full"), RoadSpec("C"), 20.0),
    "A at 5 m/s": (("quarter",), RoadSpec("A"), 5.0),
    "E at 30 m/s, two tracks": (("quarter", "full"), RoadSpec("E", tracks=2), 30.0),
}


def monte_carlo_road(models, road, speed_m_per_s, realizations, seed, duration_s, workers=None):
    """The road study with a Monte Carlo run at 99 % confidence."""
    return road_study(road, DriveSpec(speed_m_per_s=speed_m_per_s, duration_s=duration_s),
                      MonteCarloSpec(realizations, seed, 0.99, workers), models=models)


@pytest.fixture(scope="module")
def studies():
    return {key: monte_carlo_road(models, road, speed, N, 2024, 20.0, workers=2)
            for key, (models, road, speed) in CASES.items()}


@pytest.mark.parametrize("case", list(CASES))
def test_monte_carlo_agrees_with_expected_power(studies, case):
    study = studies[case]
    assert study.realizations == N and study.confidence == 0.99
    assert study.duration_s == pytest.approx(20.0, abs=2e-3)
    assert study.transient_s > 0
    for name, r in study.results.items():
        x = r.realizations_w
        assert x.shape == (N,) and np.all(x > 0)
        ci = confidence_interval(x, 0.99)
        assert (r.mean_total_power_w, r.ci_low_w, r.ci_high_w) == pytest.approx(
            (ci.mean, ci.low, ci.high), rel=1e-12)
        expected = r.expected_total_power_w
        assert r.ci_low_w <= expected <= r.ci_high_w, (name, r.ci_low_w, expected, r.ci_high_w)
        standard_error = x.std(ddof=1) / math.sqrt(N)
        assert abs(r.mean_total_power_w - expected) < 3.5 * standard_error
        # 20 s at these speeds is 100 to 600 m of road: each realization's time mean is
        # itself within 50 % of the expectation (the spread seen is up to 30 %).
        assert np.all(np.abs(x / expected - 1) < 0.5)


def test_monte_carlo_full_is_two_halves_per_realization(studies):
    r = studies["C at 20 m/s"].results
    np.testing.assert_allclose(r["full"].realizations_w, 2 * r["half"].realizations_w, rtol=1e-9)
    assert r["full"].vehicle_scale == 1 and r["half"].vehicle_scale == 2
    assert r["quarter"].vehicle_scale == 4


def test_monte_carlo_class_scaling_uses_the_same_roads():
    # The same seed gives the same phases, so class E is 16 x class C realization by realization.
    kw = dict(models=("quarter",), speed_m_per_s=12.0, realizations=3, seed=5, duration_s=5.0,
              workers=1)
    c = monte_carlo_road(road=RoadSpec("C"), **kw)["quarter"]
    e = monte_carlo_road(road=RoadSpec("E"), **kw)["quarter"]
    np.testing.assert_allclose(e.realizations_w, 16 * c.realizations_w, rtol=1e-9)
    assert e.expected_total_power_w == pytest.approx(16 * c.expected_total_power_w, rel=1e-12)


def test_same_seed_same_numbers_on_any_workers_and_different_seeds_differ():
    kw = dict(models=("quarter", "full"), road=RoadSpec("C"), speed_m_per_s=15.0, realizations=4,
              duration_s=5.0)
    one = monte_carlo_road(seed=3, workers=1, **kw)
    two = monte_carlo_road(seed=3, workers=2, **kw)
    other = monte_carlo_road(seed=4, workers=2, **kw)
    for name in ("quarter", "full"):
        assert np.array_equal(one[name].realizations_w, two[name].realizations_w)
        assert one[name].ci_low_w == two[name].ci_low_w and one[name].ci_high_w == two[name].ci_high_w
        assert not np.any(one[name].realizations_w == other[name].realizations_w)
        assert one[name].expected_total_power_w == other[name].expected_total_power_w


def test_expected_only_and_bad_arguments():
    study = road_study(RoadSpec("c"), DriveSpec(speed_m_per_s=20.0))
    assert study.road_class == "C" and study.realizations == 0
    assert study.monte_carlo is None and study.road == RoadSpec("C")
    for r in study.results.values():
        assert r.realizations_w is None and r.mean_total_power_w is None
        assert r.expected_total_power_w > 0
    # A stopped vehicle: no power expected, and no Monte Carlo run of it.
    stopped = road_study(RoadSpec("C"), DriveSpec(speed_m_per_s=0.0), models=("quarter",))
    assert stopped["quarter"].expected_total_power_w == 0.0
    with pytest.raises(InputError, match=r"speed_m_per_s = 0\.0: must be > 0"):
        road_study(RoadSpec("C"), DriveSpec(speed_m_per_s=0.0, duration_s=2.0),
                   MonteCarloSpec(2), models=("quarter",))
    for bad in (dict(realizations=1), dict(realizations=-2), dict(realizations=2, confidence=1.0),
                dict(realizations=2, confidence=0.0)):
        with pytest.raises(InputError):
            MonteCarloSpec(**bad)
    for bad in (dict(speed_m_per_s=20.0, duration_s=0.0), dict(speed_m_per_s=20.0, duration_s=math.nan),
                dict(speed_m_per_s=-1.0), dict(speed_m_per_s=math.inf)):
        with pytest.raises(InputError):
            DriveSpec(**bad)
    with pytest.raises(InputError, match="drive = .*must be a DriveSpec of a constant speed"):
        road_study(RoadSpec("C"), DriveSpec(cycle="NEDC"), models=("quarter",))
    with pytest.raises(InputError, match="road = 'C': must be a RoadSpec"):
        road_study("C", models=("quarter",))
    with pytest.raises(InputError, match="models = \\(\\): must name at least one model"):
        road_study(models=())
