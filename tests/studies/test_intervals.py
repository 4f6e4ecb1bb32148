"""The confidence interval of a non-negative quantity and the separation warning
(regensus.studies.montecarlo): never below zero, near-nominal coverage on skewed samples,
and a number of realizations that does separate two different means."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import stats

from regensus.studies.montecarlo import (
    SAME_POWER_RTOL,
    SEPARATION_POWER,
    ConfidenceInterval,
    confidence_interval,
    realizations_to_separate,
    separation_warnings,
)

# Samples >= 0 over 24 orders of magnitude, zeros included: the spread can be anything.
SAMPLE = st.one_of(st.just(0.0), st.floats(1e-12, 1e12, allow_nan=False, allow_infinity=False))


@settings(deadline=None)
@given(samples=st.lists(SAMPLE, min_size=2, max_size=60),
       confidence=st.floats(0.5, 0.999))
def test_the_interval_never_reaches_below_zero_and_holds_the_mean(samples, confidence):
    ci = confidence_interval(samples, confidence)
    assert 0.0 <= ci.low <= ci.mean <= ci.high
    assert math.isfinite(ci.high)
    assert ci.mean == pytest.approx(float(np.mean(samples)), rel=1e-15, abs=0.0)


@settings(deadline=None)
@given(small=st.floats(1e-9, 1e-3), big=st.floats(1.0, 1e9), n_small=st.integers(1, 20))
def test_a_huge_spread_gives_a_wide_interval_still_above_zero(small, big, n_small):
    ci = confidence_interval([small] * n_small + [big], 0.99)
    assert 0.0 < ci.low < ci.mean < ci.high < math.inf
    # The plain Student-t interval of the same samples reaches below zero.
    half = stats.t.ppf(0.995, n_small) * ci.std / math.sqrt(n_small + 1)
    assert ci.mean - half < 0


def _coverage(draw, true_mean: float, n: int, confidence: float, trials: int, seed: int):
    """Share of `trials` seeded samples of size `n` whose interval holds `true_mean`, and the
    share for which the plain Student-t interval does."""
    rng = np.random.default_rng(seed)
    t = stats.t.ppf(0.5 + confidence / 2, n - 1)
    held = held_t = 0
    for _ in range(trials):
        x = draw(rng, n)
        ci = confidence_interval(x, confidence)
        held += ci.low <= true_mean <= ci.high
        held_t += abs(x.mean() - true_mean) <= t * x.std(ddof=1) / math.sqrt(n)
    return held / trials, held_t / trials


@pytest.mark.parametrize("name, draw, true_mean", [
    ("gamma, shape 2", lambda rng, n: rng.gamma(2.0, 1.5, n), 3.0),
    ("gamma, shape 10", lambda rng, n: rng.gamma(10.0, 0.1, n), 1.0),
    ("lognormal, sigma 0.5", lambda rng, n: rng.lognormal(0.0, 0.5, n), math.exp(0.125)),
])
@pytest.mark.parametrize("n, confidence", [(10, 0.9), (30, 0.99)])
def test_coverage_is_near_nominal_on_skewed_samples(name, draw, true_mean, n, confidence):
    trials = 3000
    covered, covered_t = _coverage(draw, true_mean, n, confidence, trials, seed=n)
    # Seen: 0.88 to 0.90 at 90 %, 0.985 to 0.99 at 99 %; the binomial spread of the estimate
    # is 0.005 and 0.002. At least as good as the plain t interval, which undercovers here.
    assert abs(covered - confidence) < 0.03, (name, covered)
    assert covered >= covered_t - 0.005, (name, covered, covered_t)


def _interval(mean: float, cv: float, n: int, confidence: float = 0.99) -> ConfidenceInterval:
    """The log-scale interval of N samples of mean `mean` and spread `cv * mean`."""
    r = stats.t.ppf(0.5 + confidence / 2, n - 1) * cv / math.sqrt(n)
    return ConfidenceInterval(mean, mean * math.exp(-r), mean * math.exp(r), confidence, n,
                              cv * mean)


def test_the_warning_fires_for_overlapping_intervals_only():
    a, b = _interval(1.0, 0.3, 5), _interval(1.2, 0.3, 5)
    assert a.high > b.low  # they overlap
    (line,) = separation_warnings({"quarter": a, "full": b})
    needed = realizations_to_separate(a, b)
    assert line == (f"the 99 % intervals of 1 x quarter and 1 x full overlap: about {needed} "
                    f"realizations would separate them (5 now)")
    assert needed > 5
    # Apart: no warning. The same power (full = 2 x half on one track): none either.
    far = _interval(6.0, 0.3, 5)
    assert separation_warnings({"quarter": a, "full": far}) == []
    half = _interval(0.5, 0.3, 5)
    assert separation_warnings({"half": half, "full": a}, {"half": 2, "full": 1}) == []
    assert realizations_to_separate(half, a, 2, 1 + SAME_POWER_RTOL / 10) is None
    # Scales: 4 quarters of 0.25 are one full vehicle of 1.0.
    assert separation_warnings({"quarter": _interval(0.25, 0.3, 5), "full": a},
                               {"quarter": 4, "full": 1}) == []


def test_a_number_needed_beyond_the_work_limits_is_said_so_with_the_most_that_fit():
    a, b = _interval(1.0, 0.3, 5), _interval(1.2, 0.3, 5)
    needed = realizations_to_separate(a, b)
    (line,) = separation_warnings({"quarter": a, "full": b}, fits=lambda n: n <= needed // 3)
    assert line.endswith(f"({5} now); more than the work limits allow for this request (at most "
                         f"{needed // 3}): a longer run lowers the spread")
    assert separation_warnings({"quarter": a, "full": b}, fits=lambda n: True) == \
        separation_warnings({"quarter": a, "full": b})


def test_the_needed_realizations_separate_two_different_means():
    """Two gamma populations, means 1.0 and 1.2, spread 30 %: at the N asked for, the
    intervals are apart in about SEPARATION_POWER of the runs; at a quarter of it, rarely."""
    shape = 1 / 0.3 ** 2
    means = (1.0, 1.2)
    needed = realizations_to_separate(_interval(means[0], 0.3, 5), _interval(means[1], 0.3, 5))
    assert 100 < needed < 200
    rng = np.random.default_rng(17)

    def apart_share(n: int, trials: int = 300) -> float:
        apart = 0
        for _ in range(trials):
            a, b = (confidence_interval(rng.gamma(shape, m / shape, n), 0.99) for m in means)
            apart += a.high < b.low
        return apart / trials

    assert apart_share(needed) >= SEPARATION_POWER - 0.1
    assert apart_share(needed // 4) < 0.5


def test_the_needed_realizations_scale_as_one_over_the_distance_squared():
    a = _interval(1.0, 0.2, 4)
    base = realizations_to_separate(a, _interval(1.05, 0.2, 4))
    closer = realizations_to_separate(a, _interval(math.sqrt(1.05), 0.2, 4))  # half the log distance
    assert closer / base == pytest.approx(4.0, rel=0.05)
    spread = realizations_to_separate(_interval(1.0, 0.4, 4), _interval(1.05, 0.4, 4))
    assert spread / base == pytest.approx(4.0, rel=0.05)  # twice the spread, four times N
    # It is the smallest N with (t_{N-1} (cv_a + cv_b) + z_0.9 sqrt(cv_a^2 + cv_b^2)) / sqrt(N)
    # below the log distance: one fewer is not.

    def margin(n: int) -> float:
        return (stats.t.ppf(0.995, n - 1) * 0.4
                + stats.norm.ppf(SEPARATION_POWER) * math.hypot(0.2, 0.2)) / math.sqrt(n)

    assert margin(base) < math.log(1.05) <= margin(base - 1)
