"""Pareto fronts against a brute force: non-dominated, and every dominated point dominated by
a point on the front; ties, duplicates and NaN rows."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from regensus.studies.design import Scenario, sweep
from regensus.studies.pareto import dominates, pareto_front

# Small integers make ties and duplicates common; NaN now and then.
_VALUE = st.one_of(st.integers(-3, 3).map(float), st.just(float("nan")))


def _brute_force(values: np.ndarray, senses) -> list:
    rows = range(len(values))
    usable = [i for i in rows if not np.isnan(values[i]).any()]
    return [i for i in usable if not any(dominates(values[j], values[i], senses)
                                         for j in usable if j != i)]


@given(st.integers(2, 3).flatmap(lambda k: st.tuples(
    st.lists(st.lists(_VALUE, min_size=k, max_size=k), min_size=0, max_size=40),
    st.lists(st.sampled_from(["max", "min"]), min_size=k, max_size=k))))
def test_front_is_exactly_the_non_dominated_rows(case):
    rows, senses = case
    values = np.array(rows, dtype=float).reshape(len(rows), len(senses))
    front = pareto_front(values, senses)
    assert list(front) == _brute_force(values, senses)
    on_front = set(front.tolist())
    for i in range(len(values)):
        if i in on_front or np.isnan(values[i]).any():
            continue
        # A dominated point is dominated by one on the front (dominance is transitive).
        assert any(dominates(values[j], values[i], senses) for j in on_front)


def test_duplicates_are_all_kept_and_nan_never_on_the_front():
    values = [[1.0, 1.0], [1.0, 1.0], [2.0, 0.0], [0.0, 2.0], [0.5, 0.5], [np.nan, 9.0]]
    assert pareto_front(values, ["max", "max"]).tolist() == [0, 1, 2, 3]
    assert pareto_front(values, ["min", "min"]).tolist() == [2, 3, 4]
    assert pareto_front(np.zeros((0, 2)), ["max", "min"]).tolist() == []


def test_bad_senses_are_refused():
    with pytest.raises(Exception, match="senses = .*must give one sense per column"):
        pareto_front([[1.0, 2.0]], ["max"])
    with pytest.raises(Exception, match="sense = 'up': must be one of max, min"):
        pareto_front([[1.0, 2.0]], ["max", "up"])


def test_a_sweeps_power_comfort_front():
    result = sweep(["harvester.load_resistance_ohm=2:60:6", "vehicle.shock_damping_n_s_per_m=0:900:6"],
                   Scenario("random", speed_m_per_s=20.0, road_class="C"), models="quarter")
    front = result.pareto("quarter")
    table = result.table
    power, comfort = "harvested_power_w", "weighted_acceleration_rms_m_per_s2"
    assert 1 < len(front) < len(table)
    # Along the front more power costs comfort: sorted by acceleration, the power rises.
    assert np.all(np.diff(front[comfort].to_numpy()) > 0)
    assert np.all(np.diff(front[power].to_numpy()) > 0)
    for i, row in table.iterrows():
        if i not in front.index:
            assert ((front[power] >= row[power]) & (front[comfort] <= row[comfort])).any()
