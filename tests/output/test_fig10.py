"""Fig. 10 shows the peak: the exact steady-state curve on a dense speed grid, with the paper's
speeds as time-domain markers, in the figure and in fig10.csv.

fig10.csv holds both in one table: first the paper's speeds (``method`` = ``time``, the rows
the file always had), then the dense curve (``method`` = ``frequency``). The run is the
session fixture ``run`` of conftest.py.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from regensus.model.assembly import MODEL_NAMES, VEHICLE_SCALE
from regensus.output import plots
from regensus.output.figures import SINE_CURVE_SPEEDS_M_PER_S
from regensus.output.files import read_csv
from regensus.studies.sine import PAPER_SPEEDS_M_PER_S, sine_speed_study

AMPLITUDE_M, WAVELENGTH_M = 0.03, 1.0  # the paper's sine road, as reproduce runs it
#: The time-domain study's fewest samples per road period (its default samples_per_period).
SAMPLES_PER_PERIOD = 200


@pytest.fixture(scope="module")
def table(run):
    columns = read_csv(run.out / "fig10.csv")
    return {name: (values if name == "method" else np.array([float(v) for v in values]))
            for name, values in columns.items()}


def rows(table, method: str) -> dict:
    pick = [m == method for m in table["method"]]
    return {name: values[pick] if name != "method" else None for name, values in table.items()}


def test_csv_has_the_paper_speeds_first_then_the_dense_curve(table, summary):
    methods = table["method"]
    n = len(PAPER_SPEEDS_M_PER_S)
    assert methods == ["time"] * n + ["frequency"] * (len(methods) - n)
    time_rows, curve = rows(table, "time"), rows(table, "frequency")
    assert time_rows["speed_m_per_s"].tolist() == list(PAPER_SPEEDS_M_PER_S)
    v = curve["speed_m_per_s"]
    assert v.size >= 200
    assert (v[0], v[-1]) == (0.5, 30.0)
    assert np.all(np.diff(v) > 0)
    assert v.tolist() == SINE_CURVE_SPEEDS_M_PER_S.tolist()
    # the paper's speeds lie on the dense grid, so markers and curve compare without interpolation
    assert set(PAPER_SPEEDS_M_PER_S) <= set(v.tolist())
    data = summary["figures"]["10"]["data"]
    for name in MODEL_NAMES:
        assert time_rows[f"{name}_total_power_w"].tolist() == data[name]["total_power_w"]
        for part in (time_rows, curve):
            np.testing.assert_allclose(part[f"{name}_vehicle_scaled_power_w"],
                                       VEHICLE_SCALE[name] * part[f"{name}_total_power_w"], rtol=1e-15)


def test_dense_curve_finds_the_peak_the_paper_speeds_miss(table, summary):
    """Wavelength 1 m: the excitation frequency in Hz is the speed in m/s, so the quarter
    model's power peaks at its main power peak, 8.6 Hz, i.e. 8.6 m/s."""
    curve = rows(table, "frequency")
    v = curve["speed_m_per_s"]
    power = curve["quarter_total_power_w"]
    k = int(np.argmax(power))
    assert 0 < k < v.size - 1, "the maximum is inside the grid, not at an end"
    assert abs(v[k] - 8.6) <= 0.1
    fig7_peaks = summary["figures"]["7"]["data"]["quarter"]["peaks"]
    main_peak_hz = max(fig7_peaks, key=lambda p: p[1])[0]
    grid_step = v[1] - v[0]
    assert abs(v[k] - main_peak_hz * WAVELENGTH_M) <= grid_step  # the grid point nearest the peak
    assert summary["figures"]["10"]["data"]["quarter"]["peak_speed_m_per_s"] == v[k]
    # the paper's speeds miss it: the peak is about twice the largest marker (at 10 m/s)
    markers = rows(table, "time")["quarter_total_power_w"]
    assert power[k] > 1.5 * markers.max()


def test_quarter_curve_is_the_road_amplitude_squared_times_fig7(run, table):
    """One wheel, one harmonic: mean power = A^2 x power transmissibility at f = v / wavelength."""
    curve = rows(table, "frequency")
    fig7 = read_csv(run.out / "fig07.csv")
    transmissibility = dict(zip((round(float(f), 9) for f in fig7["frequency_hz"]),
                                (float(t) for t in fig7["quarter_total_w_per_m2"])))
    checked = 0
    for speed, power in zip(curve["speed_m_per_s"], curve["quarter_total_power_w"]):
        f = round(speed / WAVELENGTH_M, 9)
        if f in transmissibility:
            assert power == pytest.approx(AMPLITUDE_M ** 2 * transmissibility[f], rel=1e-9), speed
            checked += 1
    assert checked >= 100


def foh_power_factor(samples_per_period: int) -> float:
    """Fundamental power kept by first-order-hold sampling of a sinusoid: sinc^4(pi / N).

    The piecewise-linear interpolant of a sine sampled N times per period has a fundamental
    of amplitude sinc^2(pi / N) times the sine's (the triangle kernel's transform); power goes
    with the amplitude squared. Its other harmonics lie at N - 1, N + 1, ... times the road
    frequency, where the suspension harvests nothing measurable.
    """
    x = math.pi / samples_per_period
    return (math.sin(x) / x) ** 4


def test_time_domain_markers_agree_with_the_frequency_domain_curve(table):
    """At the paper's speeds the two methods agree within the first-order-hold loss.

    The time-domain study samples at least 200 times per road period, so it may lose up to
    1 - sinc^4(pi / 200) = 1.6e-4 of the power, never gain (up to the transient, cut at an
    envelope of 1e-6); that bound plus 1e-6 is the tolerance.
    """
    time_rows, curve = rows(table, "time"), rows(table, "frequency")
    index = {s: i for i, s in enumerate(curve["speed_m_per_s"].tolist())}
    loss_bound = 1 - foh_power_factor(SAMPLES_PER_PERIOD)
    assert 1.6e-4 < loss_bound < 1.7e-4
    for name in MODEL_NAMES:
        for speed, p_time in zip(time_rows["speed_m_per_s"], time_rows[f"{name}_total_power_w"]):
            p_exact = curve[f"{name}_total_power_w"][index[speed]]
            loss = 1 - p_time / p_exact
            assert -1e-6 <= loss <= loss_bound + 1e-6, (name, speed, loss)


def test_time_domain_markers_match_the_curve_once_the_sampling_loss_is_removed(table):
    """From 5 m/s up the step is exactly a period / 200 (below it the 1 ms cap samples more
    finely), so the time-domain power is the exact one times sinc^4(pi / 200): checked to 1e-6,
    the transient tolerance; the 1.6e-4 discrepancy is the sampling, nothing else."""
    time_rows, curve = rows(table, "time"), rows(table, "frequency")
    index = {s: i for i, s in enumerate(curve["speed_m_per_s"].tolist())}
    factor = foh_power_factor(SAMPLES_PER_PERIOD)
    checked = 0
    for name in MODEL_NAMES:
        for speed, p_time in zip(time_rows["speed_m_per_s"], time_rows[f"{name}_total_power_w"]):
            if speed / WAVELENGTH_M < 1.0 / (SAMPLES_PER_PERIOD * 1e-3):
                continue
            p_exact = curve[f"{name}_total_power_w"][index[speed]]
            assert p_time == pytest.approx(factor * p_exact, rel=1e-6), (name, speed)
            checked += 1
    assert checked == 3 * 6


def _lines(ax):
    return [(line.get_xdata(), line.get_ydata(), line.get_linestyle(), line.get_marker())
            for line in ax.get_lines()]


def test_plot_draws_curves_and_markers():
    markers = sine_speed_study(method="frequency")
    curve = sine_speed_study(speeds_m_per_s=SINE_CURVE_SPEEDS_M_PER_S, method="frequency")
    fig = plots.plot_fig10(markers, curve)
    try:
        lines = _lines(fig.axes[0])
        dense = [ln for ln in lines if len(ln[0]) == SINE_CURVE_SPEEDS_M_PER_S.size]
        points = [ln for ln in lines if len(ln[0]) == len(PAPER_SPEEDS_M_PER_S)]
        assert len(dense) == len(points) == len(MODEL_NAMES)
        assert all(ls != "None" for _, _, ls, _ in dense)
        assert all(ls == "None" and marker not in ("None", "") for _, _, ls, marker in points)
        full = curve["full"]
        assert any(np.array_equal(y, full.total_power_w) for _, y, _, _ in dense)
        peak = SINE_CURVE_SPEEDS_M_PER_S[int(np.argmax(full.total_power_w))]
        verticals = [x for x, _, _, _ in lines if len(x) == 2 and x[0] == x[1]]
        assert [float(x[0]) for x in verticals] == [peak]
    finally:
        plots.close(fig)


def test_plot_without_a_curve_joins_the_markers_as_before():
    """The ``sine`` command draws one study alone: markers joined by lines."""
    study = sine_speed_study(method="frequency")
    fig = plots.plot_fig10(study)
    try:
        lines = _lines(fig.axes[0])
        assert len(lines) == len(MODEL_NAMES)
        assert all(len(x) == len(PAPER_SPEEDS_M_PER_S) and ls != "None" and marker not in ("None", "")
                   for x, _, ls, marker in lines)
    finally:
        plots.close(fig)
